//! The 3D viewer in a real eframe window: a runtime terrain (a height map) or, with `--ball`, a
//! lumpy marching-cubes ball, or with `--big` a 512k-triangle sphere, textured with a
//! checkerboard. For looking at it by hand: `cargo run --example view3d [-- --ball|--big]`
//! (under Xvfb: see ENVIRONMENT.md). `--stats` prints the viewer's upload and frame timings
//! after a few frames and quits.

#![allow(clippy::print_stderr)] // reason: `--stats` reports timings on stderr

use std::sync::Arc;

use grotto_editor::view3d::{View3d, lumpy_ball, uv_sphere};
use grotto_runtime::{Field, Shape};

struct App {
    view: View3d,
    /// With `--stats`: frames drawn so far and when the first began.
    stats: Option<(u32, std::time::Instant)>,
}

impl eframe::App for App {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::CentralPanel::default().show(ui, |ui| {
            self.view.ui(ui);
        });
        if let Some((frames, start)) = &mut self.stats {
            *frames += 1;
            // Keep drawing: orbit a little each frame.
            self.view.camera_mut().orbit(2.0, 0.0);
            ui.ctx().request_repaint();
            if *frames == 30 {
                let s = self.view.stats();
                eprintln!(
                    "{} triangles: upload {:?}, 30 frames in {:?} ({:?} per frame)",
                    s.triangles,
                    s.last_upload,
                    start.elapsed(),
                    start.elapsed() / 30
                );
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }
}

fn height_map() -> Option<Field> {
    let (w, h) = (128u32, 128u32);
    let data = (0..w * h).map(|i| {
        let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
        let t = std::f32::consts::TAU;
        0.5 + 0.3 * (t * x).sin() * (t * y).cos() + 0.1 * (3.0 * t * x).cos() * (2.0 * t * y).sin()
    });
    Field::from_vec(Shape::d2(w, h, 1), data.collect())
}

fn checkerboard() -> (u32, u32, Vec<u8>) {
    let px = (0..64 * 64).flat_map(|i| {
        let v = if ((i % 64) / 8 + (i / 64) / 8) % 2 == 0 {
            230
        } else {
            40
        };
        [v, v, v, 255]
    });
    (64, 64, px.collect())
}

fn main() -> eframe::Result {
    let flag = |name: &str| std::env::args().any(|a| a == name);
    let (use_ball, use_big, print_stats) = (flag("--ball"), flag("--big"), flag("--stats"));
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: egui_wgpu::WgpuConfiguration {
            wgpu_setup: grotto_editor::view3d::wgpu_setup(),
            ..Default::default()
        },
        viewport: egui::ViewportBuilder::default().with_inner_size([800.0, 600.0]),
        ..Default::default()
    };
    eframe::run_native(
        "Grotto view3d",
        options,
        Box::new(move |cc| {
            let render_state = cc
                .wgpu_render_state
                .as_ref()
                .ok_or("no wgpu render state")?;
            let mut view = View3d::new(render_state);
            if use_big {
                view.set_mesh(Arc::new(uv_sphere(512, 500)));
            } else if use_ball {
                if let Some(mesh) = lumpy_ball(96) {
                    view.set_mesh(Arc::new(mesh));
                }
            } else if let Some(map) = height_map() {
                view.set_height_map(&map)?;
            }
            view.set_texture(Some(checkerboard()));
            view.options_mut().texture_scale = 4.0;
            let stats = print_stats.then(|| (0, std::time::Instant::now()));
            Ok(Box::new(App { view, stats }))
        }),
    )
}
