//! Instance, adapter and device: acquired once, handed to the work.

use std::sync::{Arc, Mutex};

/// How to pick an adapter.
#[derive(Debug, Clone, Default)]
pub struct AdapterChoice {
    /// Use the first adapter whose name contains this (case-insensitive).
    /// Without it, WGPU_ADAPTER_NAME is honoured, then a hardware GPU is
    /// preferred over a software one.
    pub name: Option<String>,
}

#[derive(Debug, Clone, thiserror::Error)]
/// What went wrong on the device side; never the scene's fault.
pub enum GpuError {
    #[error(
        "no GPU adapter found{detail}. On a machine without a GPU, install Mesa's software Vulkan driver \
         (Debian/Ubuntu: apt-get install mesa-vulkan-drivers libvulkan1)"
    )]
    /// No adapter, or none matching the requested name.
    NoAdapter {
        /// Which adapters exist, when a name was asked for.
        detail: String,
    },
    #[error("cannot open a device on {adapter}: {reason}")]
    /// The adapter refused to open a device.
    Device {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    #[error("the GPU rejected the shader or pipeline: {0}")]
    /// Shader module or pipeline creation failed.
    Pipeline(String),
    #[error("rendering tile at ({x}, {y}) of size {w}×{h} failed: {reason}")]
    /// A tile's dispatch or read-back failed.
    Tile {
        /// Left column of the tile.
        x: u32,
        /// Top row of the tile.
        y: u32,
        /// Tile width.
        w: u32,
        /// Tile height.
        h: u32,
        /// wgpu's reason.
        reason: String,
    },
    #[error("the GPU device was lost: {0}")]
    /// The device was lost.
    Lost(String),
}

/// An open device and what it is.
pub struct Gpu {
    /// The open device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend, type and driver.
    pub info: wgpu::AdapterInfo,
    /// The adapter's limits (tiles are sized within them).
    pub limits: wgpu::Limits,
    /// Errors no scope caught, and device loss; checked after each submit.
    pub(super) failure: Arc<Mutex<Option<String>>>,
}

impl std::fmt::Debug for Gpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gpu").field("adapter", &self.info.name).finish()
    }
}

impl Gpu {
    /// Opens a device on the chosen adapter.
    pub fn new(choice: &AdapterChoice) -> Result<Self, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let backends = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        let wanted = choice.name.clone().or_else(|| std::env::var("WGPU_ADAPTER_NAME").ok());
        let adapter = pick(adapters, wanted.as_deref())?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let mut required_limits = wgpu::Limits::downlevel_defaults().using_resolution(limits.clone());
        // The output buffer, and the generic shader's four scene buffers
        // beside it (WebGPU's default limit is 8).
        required_limits.max_storage_buffers_per_shader_stage = limits.max_storage_buffers_per_shader_stage.min(8);
        // A table in a uniform buffer (abi::TableMemory), and the generic
        // shader's scene arrays.
        required_limits.max_uniform_buffer_binding_size =
            limits.max_uniform_buffer_binding_size.min(crate::abi::UNIFORM_BINDING_BYTES as u64);
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("quadray"),
            required_features: features,
            required_limits,
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| GpuError::Device { adapter: info.name.clone(), reason: e.to_string() })?;
        let failure = Arc::new(Mutex::new(None));
        let on_error = failure.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            let mut slot = on_error.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| error.to_string());
        }));
        let on_lost = failure.clone();
        device.set_device_lost_callback(move |reason, message| {
            let mut slot = on_lost.lock().unwrap_or_else(|p| p.into_inner());
            slot.get_or_insert_with(|| format!("device lost ({reason:?}): {message}"));
        });
        Ok(Self { device, queue, info, limits, failure })
    }

    /// "name (backend, device type)", for messages and benchmark headers.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {})",
            self.info.name, self.info.backend, self.info.device_type, self.info.driver_info
        )
    }

    /// Whether the device writes timestamp queries (used to time frames).
    pub fn has_timestamps(&self) -> bool {
        self.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// An error recorded by the device callbacks since the last call.
    pub(super) fn take_failure(&self) -> Option<String> {
        self.failure.lock().unwrap_or_else(|p| p.into_inner()).take()
    }
}

fn pick(adapters: Vec<wgpu::Adapter>, wanted: Option<&str>) -> Result<wgpu::Adapter, GpuError> {
    let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
    if let Some(wanted) = wanted {
        let needle = wanted.to_lowercase();
        return adapters.into_iter().find(|a| a.get_info().name.to_lowercase().contains(&needle)).ok_or_else(|| {
            GpuError::NoAdapter {
                detail: format!(
                    " named like \"{wanted}\" (adapters: {})",
                    if names.is_empty() { "none".into() } else { names.join(", ") }
                ),
            }
        });
    }
    // Hardware first, then software; Vulkan before GL within a kind.
    let rank = |a: &wgpu::Adapter| {
        let info = a.get_info();
        let kind = match info.device_type {
            wgpu::DeviceType::DiscreteGpu => 0,
            wgpu::DeviceType::IntegratedGpu => 1,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Other => 3,
            wgpu::DeviceType::Cpu => 4,
        };
        let backend = match info.backend {
            wgpu::Backend::Vulkan | wgpu::Backend::Metal | wgpu::Backend::Dx12 => 0,
            _ => 1,
        };
        (kind, backend)
    };
    adapters.into_iter().min_by_key(rank).ok_or(GpuError::NoAdapter { detail: String::new() })
}
