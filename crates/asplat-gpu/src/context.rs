//! Finding an adapter and opening a device.
//!
//! The instance honours wgpu's environment variables (`WGPU_BACKEND`,
//! `WGPU_ADAPTER_NAME` …), so a machine without a GPU runs the same code on
//! Mesa's lavapipe (`VK_DRIVER_FILES` pointing at its ICD file).
use crate::GpuError;

/// Which adapters are acceptable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdapterChoice {
    /// Any adapter, software rasterisers (lavapipe, llvmpipe) included.
    Any,
    /// Hardware GPUs only (integrated, discrete or virtual).
    Hardware,
}

/// A device, its queue and what the adapter offers.
pub struct GpuContext {
    /// The wgpu instance (the viewer makes its surface from it).
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter name, type and driver.
    pub info: wgpu::AdapterInfo,
}

impl GpuContext {
    /// Opens the best adapter that `choice` allows.
    pub fn new(choice: AdapterChoice) -> Result<Self, GpuError> {
        let instance = wgpu::Instance::new(instance_descriptor());
        Self::with_instance(instance, choice, None)
    }

    /// Opens an adapter of `instance`, one that can present to `surface`
    /// when given.
    pub fn with_instance(
        instance: wgpu::Instance,
        choice: AdapterChoice,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, GpuError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| GpuError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        if choice == AdapterChoice::Hardware && info.device_type == wgpu::DeviceType::Cpu {
            return Err(GpuError::NoAdapter(format!(
                "only a software adapter ({}) is present",
                info.name
            )));
        }
        // timestamps where offered; f32 blending for exact accumulation
        let wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::FLOAT32_BLENDABLE;
        let features = adapter.features() & wanted;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("asplat"),
            required_features: features,
            // big models need the adapter's storage-buffer limits
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            info,
        })
    }

    /// "name (type, backend)".
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.device_type, self.info.backend
        )
    }
}

/// The instance set-up: Vulkan, Metal or DX12 (GL only when `WGPU_BACKEND`
/// asks for it: probing it prints EGL noise on headless machines), with
/// wgpu's environment variables applied.
pub fn instance_descriptor() -> wgpu::InstanceDescriptor {
    wgpu::InstanceDescriptor {
        backends: wgpu::Backends::PRIMARY,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    }
    .with_env()
}
