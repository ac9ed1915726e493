//! The one place that says how a wgpu device for Grotto is made: the instance, adapter and device
//! descriptors that the editor (eframe's `WgpuSetupCreateNew`), the player and the headless tests
//! share. The renderer itself never creates a device ([`crate::Renderer::new`] takes one); only
//! [`headless`] here does, for tests and the player's `--frames`.
//!
//! Backends come from `WGPU_BACKEND` (default: every native backend), the power preference from
//! `WGPU_POWER_PREF` (default: high performance). On a machine without a GPU, Mesa's lavapipe is a
//! Vulkan adapter of type `Cpu` and is picked like any other.

/// The instance descriptor: backends and flags from the environment, no display handle (a
/// window's surface is made from the window itself; eframe fills in its own display handle).
pub fn instance_descriptor() -> wgpu::InstanceDescriptor {
    wgpu::InstanceDescriptor::new_without_display_handle_from_env()
}

/// The power preference: `WGPU_POWER_PREF`, else high performance.
pub fn power_preference() -> wgpu::PowerPreference {
    wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance)
}

/// Largest texture side requested (4K screens and their depth buffers fit; a 8192² texture of the
/// program is refused by the runtime's own limits long before).
pub const MAX_TEXTURE_SIDE: u32 = 8192;

/// The limits Grotto asks of an adapter: WebGPU's defaults (the downlevel WebGL2 set on a GL
/// adapter), with the largest 2D texture raised to what the adapter offers up to
/// [`MAX_TEXTURE_SIDE`]. Everything the renderer needs fits the WebGPU defaults: 4 bind groups,
/// 10 sampled textures in one stage (the cave material), 256-byte uniform offsets.
pub fn limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    let supported = adapter.limits();
    let base = if adapter.get_info().backend == wgpu::Backend::Gl {
        wgpu::Limits::downlevel_webgl2_defaults()
    } else {
        wgpu::Limits::default()
    };
    wgpu::Limits {
        max_texture_dimension_2d: supported
            .max_texture_dimension_2d
            .clamp(base.max_texture_dimension_2d, MAX_TEXTURE_SIDE),
        ..base
    }
}

/// The device descriptor for `adapter` (no optional features: every one the renderer could use
/// is a nicety it degrades without).
pub fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    wgpu::DeviceDescriptor {
        label: Some("grotto"),
        required_features: wgpu::Features::empty(),
        required_limits: limits(adapter),
        ..Default::default()
    }
}

/// Why no device could be made.
#[derive(Debug)]
pub enum SetupError {
    /// No adapter: no GPU driver and no software Vulkan (install `mesa-vulkan-drivers`).
    NoAdapter(wgpu::RequestAdapterError),
    /// The adapter refused the device (its limits are below WebGPU's).
    Device(wgpu::RequestDeviceError),
}

impl core::fmt::Display for SetupError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SetupError::NoAdapter(e) => write!(
                f,
                "no GPU adapter ({e}); without a GPU, install Mesa's lavapipe (mesa-vulkan-drivers)"
            ),
            SetupError::Device(e) => write!(f, "the GPU refused a device: {e}"),
        }
    }
}

impl std::error::Error for SetupError {}

/// A device made without a window.
#[derive(Debug)]
pub struct Gpu {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// "lavapipe (Vulkan, Cpu)": the adapter for messages and reports.
    pub fn describe(&self) -> String {
        describe(&self.adapter)
    }
}

/// The adapter's name, backend and type, for messages and reports.
pub fn describe(adapter: &wgpu::Adapter) -> String {
    let info = adapter.get_info();
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// A device without a window (tests, `--frames`, thumbnails): blocks until it is ready.
pub fn headless() -> Result<Gpu, SetupError> {
    pollster::block_on(async {
        let instance = wgpu::Instance::new(instance_descriptor());
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: power_preference(),
                force_fallback_adapter: false,
                compatible_surface: None,
                ..Default::default()
            })
            .await
            .map_err(SetupError::NoAdapter)?;
        let (device, queue) = adapter
            .request_device(&device_descriptor(&adapter))
            .await
            .map_err(SetupError::Device)?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    })
}
