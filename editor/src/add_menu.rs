//! The searchable add-node menu: type a few letters, arrows to choose, Enter to add. Used by the
//! Space/Tab popup, the canvas's right-click menu and the "dragged a wire into empty space" menu
//! (which offers only operators compatible with the pin). Everything comes from the registry.

use egui::{Key, Ui};
use grotto_graph::{OperatorInfo, registry};
use grotto_runtime::Kind;

/// Which operators the menu may offer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    All,
    /// Operators whose output has this kind (the wire came from an input pin).
    Producing(Kind),
    /// Operators with an input of this kind (the wire came from an output pin).
    Consuming(Kind),
}

/// The menu's state between frames.
#[derive(Clone, Debug)]
pub struct AddMenu {
    pub query: String,
    pub selected: usize,
    pub filter: Filter,
    focus_requested: bool,
}

impl AddMenu {
    pub fn new(filter: Filter) -> Self {
        AddMenu {
            query: String::new(),
            selected: 0,
            filter,
            focus_requested: false,
        }
    }

    /// The operators matching the query and the filter, best first.
    pub fn hits(&self) -> Vec<&'static OperatorInfo> {
        registry()
            .search(&self.query)
            .into_iter()
            .filter(|o| match self.filter {
                Filter::All => true,
                Filter::Producing(k) => o.output == k,
                Filter::Consuming(k) => o.inputs.iter().any(|i| i.kind == k),
            })
            .collect()
    }

    /// Shows the search field and the list; returns the operator picked this frame.
    pub fn ui(&mut self, ui: &mut Ui) -> Option<&'static str> {
        let field = ui.add(
            egui::TextEdit::singleline(&mut self.query)
                .hint_text("Search operators…")
                .id_salt("add-node-search")
                .desired_width(220.0),
        );
        if !self.focus_requested {
            field.request_focus();
            self.focus_requested = true;
        }
        if field.changed() {
            self.selected = 0;
        }
        let hits = self.hits();
        let (down, up, enter) = ui.input_mut(|i| {
            (
                i.consume_key(egui::Modifiers::NONE, Key::ArrowDown),
                i.consume_key(egui::Modifiers::NONE, Key::ArrowUp),
                i.key_pressed(Key::Enter),
            )
        });
        if down {
            self.selected = (self.selected + 1).min(hits.len().saturating_sub(1));
        }
        if up {
            self.selected = self.selected.saturating_sub(1);
        }
        let mut picked = None;
        if enter && let Some(o) = hits.get(self.selected) {
            picked = Some(o.name);
        }
        egui::ScrollArea::vertical()
            .max_height(260.0)
            .id_salt("add-node-list")
            .show(ui, |ui| {
                if hits.is_empty() {
                    ui.weak("No operator matches");
                }
                for (i, o) in hits.iter().enumerate() {
                    let text = format!("{}  ·  {:?}", o.label, o.category);
                    let r = ui
                        .selectable_label(i == self.selected, text)
                        .on_hover_text(o.doc);
                    if i == self.selected && (down || up) {
                        r.scroll_to_me(None);
                    }
                    if r.clicked() {
                        picked = Some(o.name);
                    }
                }
            });
        picked
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_keep_only_compatible_operators() {
        let m = AddMenu::new(Filter::Consuming(Kind::Cube));
        assert!(!m.hits().is_empty());
        assert!(
            m.hits()
                .iter()
                .all(|o| o.inputs.iter().any(|i| i.kind == Kind::Cube))
        );
        let m = AddMenu::new(Filter::Producing(Kind::Mesh));
        assert!(m.hits().iter().all(|o| o.output == Kind::Mesh));
        let mut m = AddMenu::new(Filter::All);
        m.query = "perl".into();
        assert_eq!(m.hits().first().map(|o| o.name), Some("perlin"));
    }
}
