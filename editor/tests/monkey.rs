//! The monkey test: thousands of random UI actions (clicks, drags, keys, text, scrolls) from a
//! seeded PRNG on the rock sample. Nothing may panic, every edit goes through the history, and
//! undoing everything gives back the original graph exactly.
//!
//! It runs in its own test binary because it moves the process into a temporary folder: a random
//! click can reach "Save As" or "Export", and those files must not land in the repository.

mod common;

use common::*;
use egui::{Event, Key, Modifiers, PointerButton, Pos2, pos2, vec2};
use grotto_editor::EditorApp;

/// SplitMix64: small, deterministic, good enough to choose actions.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }

    fn pos(&mut self) -> Pos2 {
        pos2(
            self.below(SIZE[0] as u64) as f32,
            self.below(SIZE[1] as u64) as f32,
        )
    }
}

const KEYS: [Key; 14] = [
    Key::Space,
    Key::Tab,
    Key::Enter,
    Key::Escape,
    Key::Delete,
    Key::F,
    Key::ArrowDown,
    Key::ArrowUp,
    Key::ArrowLeft,
    Key::ArrowRight,
    Key::A,
    Key::Z,
    Key::D,
    Key::Backspace,
];

#[test]
fn thousands_of_random_actions_then_undo_everything() {
    let dir = std::env::temp_dir().join(format!("grotto-monkey-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::env::set_current_dir(&dir).unwrap();
    let actions: usize = std::env::var("MONKEY_ACTIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3000);
    let app = EditorApp::starter();
    let original = app.doc.graph.clone();
    let mut h = harness_no_render(app);
    settle(&mut h);
    let mut rng = Rng(0x6772_6f74_746f);
    let mut edits_seen = 0u64;
    for step in 0..actions {
        let action = rng.below(100);
        match action {
            0..=29 => {
                let p = rng.pos();
                h.hover_at(p);
                h.step();
                h.event(Event::PointerButton {
                    pos: p,
                    button: if rng.below(8) == 0 {
                        PointerButton::Secondary
                    } else {
                        PointerButton::Primary
                    },
                    pressed: true,
                    modifiers: Modifiers::NONE,
                });
                h.step();
                h.event(Event::PointerButton {
                    pos: p,
                    button: PointerButton::Primary,
                    pressed: false,
                    modifiers: Modifiers::NONE,
                });
                h.event(Event::PointerButton {
                    pos: p,
                    button: PointerButton::Secondary,
                    pressed: false,
                    modifiers: Modifiers::NONE,
                });
            }
            30..=49 => {
                // A drag, sometimes with shift (box select).
                let from = rng.pos();
                let to = from + vec2(rng.below(400) as f32 - 200.0, rng.below(400) as f32 - 200.0);
                let modifiers = if rng.below(4) == 0 {
                    Modifiers::SHIFT
                } else {
                    Modifiers::NONE
                };
                h.hover_at(from);
                h.step();
                h.event(Event::PointerButton {
                    pos: from,
                    button: PointerButton::Primary,
                    pressed: true,
                    modifiers,
                });
                for i in 1..=4 {
                    h.hover_at(from + (to - from) * (i as f32 / 4.0));
                    h.step();
                }
                h.event(Event::PointerButton {
                    pos: to,
                    button: PointerButton::Primary,
                    pressed: false,
                    modifiers,
                });
            }
            50..=69 => {
                let key = KEYS[rng.below(KEYS.len() as u64) as usize];
                // Undo, redo and duplicate with the command key; never save or open (no dialogs
                // typed into by chance: they are reachable through menus anyway).
                let modifiers = match (key, rng.below(3)) {
                    (Key::Z, 0) => Modifiers::COMMAND | Modifiers::SHIFT,
                    (Key::Z | Key::D, _) => Modifiers::COMMAND,
                    _ => Modifiers::NONE,
                };
                h.key_press_modifiers(modifiers, key);
            }
            70..=84 => {
                let words = [
                    "per", "blur", "vor", "a", "x", "1", "0.5", "mesh", "sky", "z",
                ];
                h.event(Event::Text(
                    words[rng.below(words.len() as u64) as usize].into(),
                ));
            }
            85..=94 => {
                let p = rng.pos();
                h.hover_at(p);
                h.event(Event::MouseWheel {
                    unit: egui::MouseWheelUnit::Point,
                    delta: vec2(0.0, rng.below(200) as f32 - 100.0),
                    modifiers: if rng.below(2) == 0 {
                        Modifiers::COMMAND
                    } else {
                        Modifiers::NONE
                    },
                    phase: egui::TouchPhase::Move,
                });
            }
            _ => {
                // Paste some project text, as a user sharing graphs would.
                let text =
                    grotto_editor::clipboard::copy_text(&h.state().doc.graph, &h.state().selection);
                h.event(Event::Paste(text));
            }
        }
        h.step();
        if step % 25 == 0 {
            settle(&mut h);
        }
        edits_seen = edits_seen.max(h.state().doc.revision());
    }
    // Let go of everything, close menus and dialogs.
    h.remove_cursor();
    for _ in 0..3 {
        h.key_press(Key::Escape);
        h.step();
    }
    {
        let app = h.state_mut();
        app.dialog = None;
        app.pending = None;
        app.add_popup = None;
    }
    h.step();
    h.step();
    settle(&mut h);
    assert!(
        edits_seen > 20,
        "the monkey edited the graph ({edits_seen} revisions)"
    );
    let app = h.state_mut();
    let mut undone = 0;
    while app.doc.undo() {
        undone += 1;
    }
    assert!(undone > 0);
    assert_eq!(
        app.doc.graph, original,
        "undoing {undone} steps restores the sample"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
