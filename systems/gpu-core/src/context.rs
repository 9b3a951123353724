//! The wgpu device every pass runs on, chosen from the environment.
//!
//! Adapter choice follows wgpu's variables: `WGPU_BACKEND` (a comma list such
//! as `vulkan` or `gl`; default: every backend compiled in, Vulkan and GL),
//! `WGPU_ADAPTER_NAME` (a case-insensitive substring of the adapter's name,
//! e.g. `llvmpipe`), `WGPU_POWER_PREF` (`low`, `high`, `none`). Without a
//! GPU, Mesa's lavapipe (Debian package `mesa-vulkan-drivers`) provides a
//! Vulkan adapter on the CPU; that is what CI runs on.
//!
//! No adapter is never a silent skip: [`GpuContext::new`] returns
//! [`GpuError::NoAdapter`], whose message names the package to install.

use std::fmt;

/// Why no device could be had.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter on the backends allowed by `WGPU_BACKEND`.
    #[error(
        "no GPU adapter found on backends {backends}: install Mesa's lavapipe \
         (Debian package mesa-vulkan-drivers) or set WGPU_BACKEND / WGPU_ADAPTER_NAME"
    )]
    NoAdapter { backends: String },
    /// `WGPU_ADAPTER_NAME` matched none of the adapters found.
    #[error("WGPU_ADAPTER_NAME={wanted:?} matches none of the adapters found: {found}")]
    NoMatchingAdapter { wanted: String, found: String },
    /// The adapter refused the device (features or limits it lacks). The
    /// message includes `error`'s text and returns no `source()` (a message
    /// is whole; its cause is printed once).
    #[error("the adapter {adapter:?} refused a device: {error}")]
    Device {
        adapter: String,
        error: wgpu::RequestDeviceError,
    },
    /// A request the pass cannot serve (size, parameter), with what it was.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A buffer could not be mapped for reading back.
    #[error("reading back a GPU buffer failed: {0}")]
    Readback(String),
    /// The device reported a validation or out-of-memory error.
    #[error("the GPU device reported an error: {0}")]
    Reported(String),
}

/// A device and its queue, with what the adapter is.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Whether the device was created with timestamp queries (used for
    /// per-pass timings; wall clock otherwise).
    pub timestamps: bool,
}

impl fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.info.name)
            .field("backend", &self.info.backend)
            .field("timestamps", &self.timestamps)
            .finish()
    }
}

impl GpuContext {
    /// The adapter chosen by the environment (see the module docs) and a
    /// device on it with the adapter's own limits and, where present, the
    /// `TIMESTAMP_QUERY` feature.
    pub fn new() -> Result<GpuContext, GpuError> {
        Self::with_instance().map(|(ctx, ..)| ctx)
    }

    /// As [`GpuContext::new`], with the instance and the adapter the device
    /// was made from: what a window's surface needs to be presented by this
    /// device (`wgpu::Instance::create_surface`, `Surface::get_capabilities`).
    pub fn with_instance() -> Result<(GpuContext, wgpu::Instance, wgpu::Adapter), GpuError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<(GpuContext, wgpu::Instance, wgpu::Adapter), GpuError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = match std::env::var("WGPU_ADAPTER_NAME") {
            Ok(wanted) if !wanted.is_empty() => {
                let adapters = instance.enumerate_adapters(backends).await;
                let needle = wanted.to_lowercase();
                let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
                match adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&needle))
                {
                    Some(a) => a,
                    None if names.is_empty() => {
                        return Err(GpuError::NoAdapter {
                            backends: format!("{backends:?}"),
                        })
                    }
                    None => {
                        return Err(GpuError::NoMatchingAdapter {
                            wanted,
                            found: names.join(", "),
                        })
                    }
                }
            }
            _ => instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
                    compatible_surface: None,
                    ..Default::default()
                })
                .await
                .map_err(|_| GpuError::NoAdapter {
                    backends: format!("{backends:?}"),
                })?,
        };
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mut required_features = wgpu::Features::empty();
        if timestamps {
            required_features |= wgpu::Features::TIMESTAMP_QUERY;
            // Timestamps between passes (`CommandEncoder::write_timestamp`), for per-pass
            // GPU times without touching each pass's descriptor (lavapipe has it).
            let inside = wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
            if adapter.features().contains(inside) {
                required_features |= inside;
            }
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("eyelight"),
                required_features,
                required_limits: adapter.limits(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|error| GpuError::Device {
                adapter: info.name.clone(),
                error,
            })?;
        let ctx = GpuContext {
            device,
            queue,
            info,
            timestamps,
        };
        Ok((ctx, instance, adapter))
    }

    /// One line naming the adapter, its backend and driver, for reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            self.info.name,
            self.info.backend,
            self.info.device_type,
            self.info.driver,
            self.info.driver_info
        )
    }

    /// Waits for all submitted work.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Reported(e.to_string()))
    }

    /// Copies `size` bytes of `src` (which needs `COPY_SRC`) back to the
    /// CPU, waiting for the GPU.
    pub fn read_buffer(&self, src: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(src, 0, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        self.read_mapped(&staging, size)
    }

    /// Waits for the GPU, maps the first `size` bytes of `staging` (a
    /// `MAP_READ` buffer the caller keeps from frame to frame), copies them
    /// out and unmaps it.
    pub fn read_mapped(&self, staging: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, ..size, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let bytes = staging
            .get_mapped_range(..size)
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .to_vec();
        staging.unmap();
        Ok(bytes)
    }

    /// Runs `f` inside validation, internal and out-of-memory error scopes
    /// and turns a reported error into [`GpuError::Reported`], its message on
    /// one line. (An internal error — a shader the backend cannot translate,
    /// such as a depth `textureLoad` on GL — outside an `Internal` scope goes
    /// to wgpu's default handler, which panics.)
    pub fn checked<T>(&self, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let val = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let v = pollster::block_on(val.pop());
        let i = pollster::block_on(internal.pop());
        let o = pollster::block_on(oom.pop());
        match v.or(i).or(o) {
            Some(e) => Err(GpuError::Reported(one_line(&e.to_string()))),
            None => Ok(out),
        }
    }
}

/// wgpu's multi-line error text ("Validation Error\n\nCaused by:\n  In …")
/// as one line: its lines trimmed and joined by ": ", "Caused by:" left out.
fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && *l != "Caused by:")
        .collect::<Vec<_>>()
        .join(": ")
}

/// A buffer of `size` bytes for `usage`, not mapped at creation: the one
/// descriptor every pass of the GPU crates allocates its buffers with (once, at
/// setup).
pub fn new_buffer(
    device: &wgpu::Device,
    label: &str,
    size: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage,
        mapped_at_creation: false,
    })
}
