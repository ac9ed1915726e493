//! `cargo run --release -p grotto-editor [project.json]`: the editor, on the embedded rock sample
//! unless a project is named.

use grotto_editor::{Document, EditorApp};

fn main() -> eframe::Result {
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        // The device as grotto-render's setup describes it (shared with the player).
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: grotto_editor::view3d::wgpu_setup(),
            ..Default::default()
        },
        viewport: egui::ViewportBuilder::default()
            .with_title("Grotto")
            .with_inner_size([1280.0, 800.0]),
        ..Default::default()
    };
    let path = std::env::args_os().nth(1).map(std::path::PathBuf::from);
    eframe::run_native(
        "grotto",
        options,
        Box::new(move |cc| {
            let mut app = EditorApp::new(
                Document::starter(),
                grotto_editor::files::Autosave::default_path(),
            );
            app.load_recent(cc.storage);
            if let Some(render_state) = &cc.wgpu_render_state {
                app.attach(render_state);
            }
            if let Some(p) = path {
                app.open(p);
            }
            Ok(Box::new(app))
        }),
    )
}
