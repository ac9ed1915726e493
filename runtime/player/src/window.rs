//! The window: winit over `grotto-render`. A loading screen with a progress bar while the program
//! runs on its own thread, then the timeline in real time from `--start`; keys pause, seek,
//! restart, toggle fullscreen and quit; with `--watch` a changed file is reloaded while the last
//! good program keeps playing, its error shown on screen if the new one fails.

use std::sync::Arc;
use std::time::Instant;

use grotto_render::overlay::Overlay;
use grotto_render::{Renderer, Tables, TargetViews, msaa_samples, setup, wgpu};
use grotto_runtime::Frame;
use grotto_runtime::scene::font::Align;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Fullscreen, Window, WindowId};

use crate::args::Args;
use crate::clock::Clock;
use crate::session::{Event, Session};
use crate::stats::FrameLog;
use crate::watch::{Watch, watch};

/// What the watcher's thread sends to wake the event loop.
#[derive(Clone, Copy, Debug)]
struct FileChanged;

/// The GPU side of the window.
struct Gpu {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    /// The format drawn in: the surface's, as sRGB.
    view_format: wgpu::TextureFormat,
    device: wgpu::Device,
    queue: wgpu::Queue,
    renderer: Renderer,
    samples: u32,
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

impl Gpu {
    fn new(event_loop: &ActiveEventLoop, args: &Args) -> Result<Gpu, String> {
        let title = format!(
            "Grotto — {}",
            args.path
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
        );
        let attributes = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::PhysicalSize::new(args.size[0], args.size[1]));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let instance = wgpu::Instance::new(setup::instance_descriptor());
        let surface = instance
            .create_surface(Arc::clone(&window))
            .map_err(|e| format!("cannot draw into the window: {e}"))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: setup::power_preference(),
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| setup::SetupError::NoAdapter(e).to_string())?;
        let (device, queue) =
            pollster::block_on(adapter.request_device(&setup::device_descriptor(&adapter)))
                .map_err(|e| setup::SetupError::Device(e).to_string())?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| format!("{} cannot draw into this window", setup::describe(&adapter)))?;
        let caps = surface.get_capabilities(&adapter);
        // An sRGB format, or a plain one viewed as sRGB: the shaders write linear light.
        if let Some(srgb) = caps.formats.iter().find(|f| f.is_srgb()) {
            config.format = *srgb;
        }
        let view_format = config.format.add_srgb_suffix();
        if view_format != config.format {
            config.view_formats = vec![view_format];
        }
        config.present_mode = if args.vsync {
            wgpu::PresentMode::AutoVsync
        } else {
            wgpu::PresentMode::AutoNoVsync
        };
        surface.configure(&device, &config);
        let samples = msaa_samples(&adapter, view_format);
        if samples == 1 {
            warn(&format!(
                "{} has no 4× multisampling for {view_format:?}: drawing without it",
                setup::describe(&adapter)
            ));
        }
        let renderer = Renderer::new(&device, &queue);
        let (msaa, depth) =
            attachments(&device, [config.width, config.height], view_format, samples);
        Ok(Gpu {
            window,
            surface,
            config,
            view_format,
            device,
            queue,
            renderer,
            samples,
            msaa,
            depth,
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return;
        }
        self.config.width = width;
        self.config.height = height;
        self.surface.configure(&self.device, &self.config);
        let (msaa, depth) = attachments(
            &self.device,
            [width, height],
            self.view_format,
            self.samples,
        );
        self.msaa = msaa;
        self.depth = depth;
    }
}

/// The multisampled colour buffer (if any) and the depth buffer of a window of `size`.
fn attachments(
    device: &wgpu::Device,
    size: [u32; 2],
    format: wgpu::TextureFormat,
    samples: u32,
) -> (Option<wgpu::TextureView>, wgpu::TextureView) {
    let texture = |format, label| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size[0],
                    height: size[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    let msaa = (samples > 1).then(|| texture(format, "grotto window colour"));
    let depth = texture(
        grotto_render::pipelines::DEPTH_FORMAT,
        "grotto window depth",
    );
    (msaa, depth)
}

#[allow(clippy::print_stderr)] // reason: the player's warnings go to stderr
fn warn(message: &str) {
    eprintln!("grotto-player: warning: {message}");
}

struct App {
    args: Args,
    gpu: Option<Gpu>,
    session: Session,
    _watch: Option<Watch>,
    clock: Option<Clock>,
    frame: Frame,
    overlay: Overlay,
    empty: Tables,
    started: Instant,
    last_frame: Option<Instant>,
    first_frame_logged: bool,
    log: Option<FrameLog>,
    /// Why the player stops with an error (the first load failed, no GPU, no window).
    failure: Option<String>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, message: String) {
        self.failure = Some(message);
        event_loop.exit();
    }

    fn poll_session(&mut self, event_loop: &ActiveEventLoop) {
        let Some(event) = self.session.poll() else {
            return;
        };
        let now = Instant::now();
        match event {
            Event::Loaded(timings) => {
                let duration = self.session.intro.as_ref().map_or(0.0, |i| i.duration());
                self.clock = Some(Clock::new(
                    f64::from(self.args.start),
                    f64::from(duration),
                    now,
                ));
                if self.log.is_some() {
                    stderr(&format!(
                        "loaded in {:.1} ms (compile/validate {:.1} ms, run {:.1} ms)",
                        self.started.elapsed().as_secs_f64() * 1e3,
                        timings.compile.as_secs_f64() * 1e3,
                        timings.run.as_secs_f64() * 1e3
                    ));
                }
            }
            Event::Failed(message) => self.fail(event_loop, message),
            Event::Reloaded => {
                let duration = self.session.intro.as_ref().map_or(0.0, |i| i.duration());
                if let Some(clock) = &mut self.clock {
                    clock.set_duration(f64::from(duration), now);
                }
                stderr(&format!("reloaded {}", self.session.path().display()));
            }
            Event::ReloadFailed(message) => stderr(&format!("reload failed: {message}")),
        }
    }

    fn redraw(&mut self) {
        let Some(gpu) = &mut self.gpu else {
            return;
        };
        let texture = match gpu.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gpu.surface.configure(&gpu.device, &gpu.config);
                return;
            }
            _ => return,
        };
        let view = texture.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(gpu.view_format),
            ..Default::default()
        });
        let size = [gpu.config.width, gpu.config.height];
        let target = TargetViews {
            colour: gpu.msaa.as_ref().unwrap_or(&view),
            resolve: gpu.msaa.as_ref().map(|_| &view),
            depth: &gpu.depth,
            format: gpu.view_format,
            samples: gpu.samples,
            size,
        };
        self.overlay.clear();
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let now = Instant::now();
        match (&mut self.session.intro, &self.clock) {
            (Some(intro), Some(clock)) => {
                intro.frame_into(clock.time(now) as f32, &mut self.frame);
                if let Some(error) = &self.session.error {
                    message_overlay(&mut self.overlay, error);
                }
                gpu.renderer.draw(
                    &mut encoder,
                    &target,
                    intro,
                    &self.frame,
                    Some(&self.overlay),
                );
            }
            _ => {
                let done = self.session.progress().map_or(0.0, |p| p.fraction());
                loading_overlay(&mut self.overlay, done);
                let blank = Frame::default();
                gpu.renderer.draw(
                    &mut encoder,
                    &target,
                    &mut self.empty,
                    &blank,
                    Some(&self.overlay),
                );
            }
        }
        gpu.queue.submit([encoder.finish()]);
        gpu.window.pre_present_notify();
        gpu.queue.present(texture);
        for w in gpu.renderer.take_warnings() {
            warn(&w);
        }
        let playing = self.session.intro.is_some();
        if playing && !self.first_frame_logged {
            self.first_frame_logged = true;
            if self.log.is_some() {
                stderr(&format!(
                    "start-up: {:.1} ms to the first frame",
                    self.started.elapsed().as_secs_f64() * 1e3
                ));
            }
        }
        if let (Some(log), true) = (&mut self.log, playing) {
            if let Some(last) = self.last_frame {
                let ms = now.duration_since(last).as_secs_f64() * 1e3;
                log.record(self.frame.time, self.frame.scene, ms);
            }
            self.last_frame = Some(now);
        }
        gpu.window.request_redraw();
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: &KeyEvent) {
        if key.state != ElementState::Pressed {
            return;
        }
        let now = Instant::now();
        match &key.logical_key {
            Key::Named(NamedKey::Escape) => event_loop.exit(),
            Key::Named(NamedKey::Space) if !key.repeat => {
                if let Some(c) = &mut self.clock {
                    c.toggle_pause(now);
                }
            }
            Key::Named(NamedKey::ArrowLeft) => {
                if let Some(c) = &mut self.clock {
                    c.seek(-5.0, now);
                }
            }
            Key::Named(NamedKey::ArrowRight) => {
                if let Some(c) = &mut self.clock {
                    c.seek(5.0, now);
                }
            }
            Key::Named(NamedKey::Home) => {
                if let Some(c) = &mut self.clock {
                    c.restart(now);
                }
            }
            Key::Character(c) if c.eq_ignore_ascii_case("f") && !key.repeat => {
                if let Some(gpu) = &self.gpu {
                    let full = gpu.window.fullscreen().is_some();
                    gpu.window
                        .set_fullscreen((!full).then_some(Fullscreen::Borderless(None)));
                }
            }
            _ => {}
        }
    }
}

/// The loading screen: a bar that fills as the program runs.
pub fn loading_overlay(overlay: &mut Overlay, done: f32) {
    let grey = [0.25, 0.25, 0.25, 1.0];
    let white = [0.9, 0.9, 0.9, 1.0];
    overlay.rect([0.3, 0.49], [0.7, 0.51], grey);
    overlay.rect([0.3, 0.49], [0.3 + 0.4 * done.clamp(0.0, 1.0), 0.51], white);
    overlay.text("LOADING", [0.5, 0.44], 0.03, Align::Centre, white);
}

/// A message over the picture (a failed reload), wrapped at 60 characters.
pub fn message_overlay(overlay: &mut Overlay, message: &str) {
    let lines = wrap(message, 60);
    let height = 0.03 * (lines.len() as f32 + 1.0);
    overlay.rect([0.02, 0.02], [0.98, 0.03 + height], [0.0, 0.0, 0.0, 0.75]);
    for (i, line) in lines.iter().enumerate() {
        overlay.text(
            line,
            [0.04, 0.05 + 0.03 * i as f32],
            0.018,
            Align::Left,
            [1.0, 0.45, 0.35, 1.0],
        );
    }
}

/// `text` in lines of at most `width` characters, broken at spaces where it can be.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let mut word = word.to_string();
        while word.chars().count() > width {
            let head: String = word.chars().take(width).collect();
            word = word.chars().skip(width).collect();
            if !line.is_empty() {
                lines.push(std::mem::take(&mut line));
            }
            lines.push(head);
        }
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[allow(clippy::print_stderr)] // reason: the player reports reloads and timings on stderr
fn stderr(message: &str) {
    eprintln!("grotto-player: {message}");
}

impl ApplicationHandler<FileChanged> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gpu.is_some() {
            return;
        }
        match Gpu::new(event_loop, &self.args) {
            Ok(gpu) => {
                gpu.window.request_redraw();
                self.gpu = Some(gpu);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: FileChanged) {
        self.session.request_reload();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(gpu) = &mut self.gpu {
                    gpu.resize(size.width, size.height);
                }
            }
            WindowEvent::KeyboardInput { event, .. } => self.key(event_loop, &event),
            WindowEvent::RedrawRequested => {
                self.poll_session(event_loop);
                self.redraw();
            }
            _ => {}
        }
    }
}

/// Opens the window and plays until it is closed; returns the frame log of `--stats`. An error
/// is one line for stderr.
pub fn run(args: &Args) -> Result<Option<FrameLog>, String> {
    let event_loop = EventLoop::<FileChanged>::with_user_event()
        .build()
        .map_err(|e| {
            format!("cannot open a window ({e}); without a display, render with --frames DIR")
        })?;
    let proxy: EventLoopProxy<FileChanged> = event_loop.create_proxy();
    let session = Session::new(&args.path);
    let watch = if args.watch {
        Some(watch(&args.path, move || {
            let _ = proxy.send_event(FileChanged);
        })?)
    } else {
        None
    };
    let mut app = App {
        args: args.clone(),
        gpu: None,
        session,
        _watch: watch,
        clock: None,
        frame: Frame::default(),
        overlay: Overlay::default(),
        empty: Tables::default(),
        started: Instant::now(),
        last_frame: None,
        first_frame_logged: false,
        log: args.stats.as_ref().map(|_| FrameLog::default()),
        failure: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| format!("the window stopped: {e}"))?;
    match app.failure {
        Some(e) => Err(e),
        None => Ok(app.log),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_messages_wrap_at_spaces() {
        let lines = wrap(
            "a.json: node 3 (blur): the input is a mesh, not a field",
            20,
        );
        assert!(lines.iter().all(|l| l.chars().count() <= 20), "{lines:?}");
        assert_eq!(
            lines.join(" "),
            "a.json: node 3 (blur): the input is a mesh, not a field"
        );
        assert_eq!(wrap(&"x".repeat(45), 20).len(), 3);
        assert!(wrap("", 10).is_empty());
    }

    #[test]
    fn the_loading_bar_fills_with_progress() {
        let mut o = Overlay::default();
        loading_overlay(&mut o, 0.5);
        let fill = o
            .quads
            .iter()
            .filter_map(|q| match q {
                grotto_render::ScreenQuad::Rect { min, max, .. } => Some(max[0] - min[0]),
                _ => None,
            })
            .collect::<Vec<_>>();
        assert_eq!(fill.len(), 2);
        assert!((fill[1] - 0.2).abs() < 1e-6 && (fill[0] - 0.4).abs() < 1e-6);
    }
}
