//! The wgpu instance, adapter, device and queue. Honours `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`; a missing adapter
//! is an error with the install hint, never a silent fallback.

use std::sync::{Arc, Mutex};

/// Errors of the GPU layer.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter (or none matching `WGPU_ADAPTER_NAME`).
    #[error("{message}")]
    NoAdapter {
        /// What was looked for and what was found.
        message: String,
    },
    /// The device could not be created.
    #[error("cannot create a device on {adapter}: {reason}")]
    Device {
        /// Adapter name.
        adapter: String,
        /// wgpu's reason.
        reason: String,
    },
    /// wgpu validation rejected an object the plan asked for.
    #[error("GPU validation failed while creating {what}: {reason}")]
    Validation {
        /// Which object (its label).
        what: String,
        /// wgpu's message.
        reason: String,
    },
    /// wgpu rejected what a pass recorded while a frame ran (found by recording each pass alone in an error scope
    /// once the frame failed).
    #[error("GPU validation failed in pass `{pass}` (shader {shader}): {reason}")]
    Pass {
        /// The pass's name.
        pass: String,
        /// Its shader file.
        shader: String,
        /// wgpu's message.
        reason: String,
    },
    /// wgpu (or the shader backend it runs) panicked while creating an object; the panic's text.
    #[error("the GPU layer failed while creating {what} (a panic inside wgpu or naga, caught: a bug there): {message}")]
    Panicked {
        /// Which object (its label: the pass and its shader).
        what: String,
        /// The panic's message.
        message: String,
    },
    /// Something the plan needs that this device cannot do.
    #[error("{0}")]
    Unsupported(String),
    /// A window's surface could not be created or configured (live mode).
    #[error("{what}: {reason}")]
    Surface {
        /// What failed, as the user reads it.
        what: &'static str,
        /// wgpu's reason, or the adapter that cannot present.
        reason: String,
    },
    /// Reading a texture back failed.
    #[error("readback of `{texture}` failed: {reason}")]
    Readback {
        /// Texture label.
        texture: String,
        /// Why.
        reason: String,
    },
    /// The device went away (a driver timeout on a runaway shader, a GPU reset, `Device::destroy`): nothing on it
    /// runs any more.
    #[error("the GPU device was lost ({reason}); nothing more can run on it")]
    DeviceLost {
        /// What wgpu said: the reason and its message.
        reason: String,
    },
}

/// The install hint printed with a missing adapter.
pub const INSTALL_HINT: &str = "no GPU adapter: install a Vulkan driver. Without a GPU, Mesa's lavapipe runs Vulkan on the CPU: \
`sudo apt-get install mesa-vulkan-drivers libvulkan1` (Debian/Ubuntu; `bash .ci/install-lavapipe` in this \
repository takes Mesa >= 23.1, from bookworm-backports on Debian 12), then pin it with \
`WGPU_BACKEND=vulkan WGPU_ADAPTER_NAME=llvmpipe`";

/// Live objects and memory on a device, as wgpu-hal counts them (see [`Gpu::counters`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeviceCounters {
    /// Textures.
    pub textures: isize,
    /// Buffers.
    pub buffers: isize,
    /// Bind groups.
    pub bind_groups: isize,
    /// Render pipelines.
    pub render_pipelines: isize,
    /// Compute pipelines.
    pub compute_pipelines: isize,
    /// Shader modules.
    pub shader_modules: isize,
    /// Texture views.
    pub texture_views: isize,
    /// Samplers.
    pub samplers: isize,
    /// Bind group layouts.
    pub bind_group_layouts: isize,
    /// Pipeline layouts.
    pub pipeline_layouts: isize,
    /// Query sets.
    pub query_sets: isize,
    /// Command encoders (wgpu keeps finished ones in a pool for reuse: a queue that once held N frames leaves at
    /// least N behind).
    pub command_encoders: isize,
    /// Fences.
    pub fences: isize,
    /// Bytes of device memory allocated for textures.
    pub texture_memory: isize,
    /// Bytes of device memory allocated for buffers.
    pub buffer_memory: isize,
    /// Device memory allocations (blocks of the allocator).
    pub memory_allocations: isize,
}

impl DeviceCounters {
    /// Every counter with its name, in declaration order (for reports and for comparing two readings).
    pub fn named(&self) -> [(&'static str, isize); 16] {
        [
            ("textures", self.textures),
            ("buffers", self.buffers),
            ("bind groups", self.bind_groups),
            ("render pipelines", self.render_pipelines),
            ("compute pipelines", self.compute_pipelines),
            ("shader modules", self.shader_modules),
            ("texture views", self.texture_views),
            ("samplers", self.samplers),
            ("bind group layouts", self.bind_group_layouts),
            ("pipeline layouts", self.pipeline_layouts),
            ("query sets", self.query_sets),
            ("command encoders", self.command_encoders),
            ("fences", self.fences),
            ("texture memory", self.texture_memory),
            ("buffer memory", self.buffer_memory),
            ("memory allocations", self.memory_allocations),
        ]
    }
}

/// A device ready to run plans.
pub struct Gpu {
    /// The instance the adapter came from, held as long as the device.
    _instance: wgpu::Instance,
    /// The adapter (read by the window's surface configuration, feature `live`).
    #[cfg_attr(not(feature = "live"), allow(dead_code))]
    pub(super) adapter: wgpu::Adapter,
    /// The device; only `gpu/` creates objects on it (see [`Gpu::device`] for code outside the crate).
    pub(super) device: wgpu::Device,
    /// Its queue.
    pub(super) queue: wgpu::Queue,
    /// What the adapter says it is.
    pub info: wgpu::AdapterInfo,
    /// Whether per-pass GPU timestamps are available.
    pub timestamps: bool,
    /// Validation errors that escaped every error scope (logged, kept for the next check).
    pub uncaptured: Arc<Mutex<Vec<String>>>,
    /// Whether uniform blocks are bound as read-only storage buffers (a lavapipe workaround, see
    /// [`super::workaround`]).
    pub storage_uniforms: bool,
    /// Pipelines reused across executor builds (see [`super::pipeline_cache`]).
    pub(crate) pipelines: super::pipeline_cache::PipelineCache,
    /// Why the device was lost, once wgpu reported it (its device-lost callback).
    lost: Arc<Mutex<Option<String>>>,
}

impl Gpu {
    /// A headless device on the adapter the environment picks.
    pub fn new() -> Result<Self, GpuError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Self::with_instance(instance, None)
    }

    /// A device on `instance`, compatible with `surface` when one is given.
    pub fn with_instance(instance: wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Self, GpuError> {
        let adapter = pollster::block_on(pick_adapter(&instance, surface))?;
        let info = adapter.get_info();
        let timestamp_features = wgpu::Features::TIMESTAMP_QUERY;
        let timestamps = adapter.features().contains(timestamp_features);
        let mut required_features = wgpu::Features::empty();
        if timestamps {
            required_features |= timestamp_features;
        }
        let adapter_limits = adapter.limits();
        let override_value = std::env::var(super::workaround::STORAGE_UNIFORMS_ENV).ok();
        let storage_uniforms =
            super::workaround::storage_uniforms_needed(&info.driver, &info.driver_info, override_value.as_deref());
        let mut required_limits = wgpu::Limits {
            max_texture_dimension_2d: adapter_limits.max_texture_dimension_2d,
            max_bind_groups: adapter_limits.max_bind_groups,
            ..wgpu::Limits::default()
        };
        if storage_uniforms {
            // Uniform blocks bound as storage count against the storage limits: take what the adapter offers.
            required_limits.max_dynamic_storage_buffers_per_pipeline_layout =
                adapter_limits.max_dynamic_storage_buffers_per_pipeline_layout;
            required_limits.max_storage_buffers_per_shader_stage = adapter_limits.max_storage_buffers_per_shader_stage;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("pipewright"),
            required_features,
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::default(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| GpuError::Device { adapter: info.name.clone(), reason: e.to_string() })?;
        // wgpu's default handler panics; every creation runs in an error scope, so anything landing here is a bug
        // worth a log line, not an abort.
        let uncaptured = Arc::new(Mutex::new(Vec::new()));
        let sink = uncaptured.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            log::error!("uncaptured wgpu error: {error}");
            if let Ok(mut list) = sink.lock() {
                list.push(error.to_string());
            }
        }));
        let lost = Arc::new(Mutex::new(None));
        let lost_sink = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            log::error!("GPU device lost: {reason:?}: {message}");
            if let Ok(mut slot) = lost_sink.lock() {
                *slot = Some(format!("{reason:?}: {message}"));
            }
        });
        Ok(Self {
            lost,
            _instance: instance,
            adapter,
            device,
            queue,
            info,
            timestamps,
            uncaptured,
            storage_uniforms,
            pipelines: Default::default(),
        })
    }

    /// The device, for hand-written GPU code beside the harness (`benches/handwritten.rs` times the paper's
    /// pipeline written directly against it). Nothing in the library outside `gpu/` uses it.
    pub fn device(&self) -> &wgpu::Device {
        &self.device
    }

    /// The queue, for the same hand-written code as [`Gpu::device`].
    pub fn queue(&self) -> &wgpu::Queue {
        &self.queue
    }

    /// The device's limits as plain data, to compile and load against ([`crate::graph::CompileOptions::limits`]).
    pub fn device_limits(&self) -> crate::limits::DeviceLimits {
        let device = self.device.limits();
        crate::limits::DeviceLimits {
            max_texture_side: device.max_texture_dimension_2d,
            max_texture_layers: device.max_texture_array_layers,
            max_texture_3d_side: device.max_texture_dimension_3d,
            max_buffer_bytes: device.max_buffer_size,
            max_color_attachments: device.max_color_attachments,
            max_sampled_textures: device.max_sampled_textures_per_shader_stage,
            max_storage_textures: device.max_storage_textures_per_shader_stage,
            max_samplers: device.max_samplers_per_shader_stage,
            max_uniform_blocks: device.max_dynamic_uniform_buffers_per_pipeline_layout,
            max_bind_groups: device.max_bind_groups,
            max_storage_buffers: device.max_storage_buffers_per_shader_stage,
            max_storage_buffer_binding_size: device.max_storage_buffer_binding_size,
            max_workgroup_size: [
                device.max_compute_workgroup_size_x,
                device.max_compute_workgroup_size_y,
                device.max_compute_workgroup_size_z,
            ],
            max_workgroup_invocations: device.max_compute_invocations_per_workgroup,
            max_workgroups_per_dimension: device.max_compute_workgroups_per_dimension,
            max_bindings_per_bind_group: device.max_bindings_per_bind_group,
            max_vertex_attributes: device.max_vertex_attributes,
            max_inter_stage_variables: device.max_inter_stage_shader_variables,
            max_color_attachment_bytes_per_sample: device.max_color_attachment_bytes_per_sample,
            source: crate::limits::LimitsSource::Adapter(self.info.name.clone()),
        }
    }

    /// Why the device was lost, once wgpu has said so (`None` while it is usable).
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok().and_then(|slot| slot.clone())
    }

    /// Destroys the device, as a driver reset would (live mode's `lose-device` script step, tests): everything on
    /// it fails from now on with [`GpuError::DeviceLost`].
    pub fn destroy_device(&self) {
        self.device.destroy();
        if let Ok(mut slot) = self.lost.lock() {
            slot.get_or_insert_with(|| "Destroyed: destroy_device".to_owned());
        }
    }

    /// [`GpuError::DeviceLost`] once the device is lost. Polls the device first without waiting: wgpu reports a
    /// loss from its maintenance, and a destroyed device says so only there.
    pub fn check_lost(&self) -> Result<(), GpuError> {
        let _ = self.device.poll(wgpu::PollType::Poll);
        match self.lost() {
            Some(reason) => Err(GpuError::DeviceLost { reason }),
            None => Ok(()),
        }
    }

    /// Waits until the device is idle (objects dropped before are released then).
    pub fn wait_idle(&self) {
        // A poll error means the device is lost; the next submission reports that.
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// Submits an empty batch and waits for the device: resources dropped since (and buffers written through the
    /// queue) are freed at the next submission the device sees complete, so counters read after this are settled.
    pub fn settle(&self) {
        self.queue.submit([]);
        self.wait_idle();
    }

    /// Submits nothing, without waiting: what a frame does for a new executor's uploads, without a frame.
    pub fn submit_nothing(&self) {
        self.queue.submit([]);
    }

    /// Drops every cached pipeline (for measurements that must start from a cold device).
    pub fn clear_pipeline_cache(&self) {
        self.pipelines.clear();
    }

    /// One line naming the adapter, backend, driver version, uniform binding and build profile: the conditions every
    /// timing here is taken under ([`super::TimingConditions`]), logged with every image made, checked or timed.
    pub fn describe(&self) -> String {
        self.timing_conditions().line()
    }

    /// Whether the adapter is the CPU itself (lavapipe, SwiftShader, WARP): its "GPU" work runs on this process's
    /// threads, so process CPU time measures it.
    pub fn is_cpu(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// What the driver layer (wgpu-hal) counts as alive on this device now: objects by kind and the bytes of
    /// memory it allocated for textures and buffers (with the driver's padding). wgpu is built with its `counters`
    /// feature for this; the numbers are process-wide for this device, so compare before and after.
    pub fn counters(&self) -> DeviceCounters {
        let hal = self.device.get_internal_counters().hal;
        DeviceCounters {
            textures: hal.textures.read(),
            buffers: hal.buffers.read(),
            bind_groups: hal.bind_groups.read(),
            render_pipelines: hal.render_pipelines.read(),
            compute_pipelines: hal.compute_pipelines.read(),
            shader_modules: hal.shader_modules.read(),
            texture_views: hal.texture_views.read(),
            samplers: hal.samplers.read(),
            bind_group_layouts: hal.bind_group_layouts.read(),
            pipeline_layouts: hal.pipeline_layouts.read(),
            query_sets: hal.query_sets.read(),
            command_encoders: hal.command_encoders.read(),
            fences: hal.fences.read(),
            texture_memory: hal.texture_memory.read(),
            buffer_memory: hal.buffer_memory.read(),
            memory_allocations: hal.memory_allocations.read(),
        }
    }

    /// A shader module from WGSL the runner itself ships (the fullscreen triangle, the live viewer). Parsed by naga,
    /// like every user shader: wgpu is built without its own WGSL front end.
    pub fn builtin_shader(&self, label: &str, wgsl: &str) -> Result<wgpu::ShaderModule, GpuError> {
        let module = naga::front::wgsl::parse_str(wgsl)
            .map_err(|e| GpuError::Unsupported(format!("built-in shader `{label}`: {e}")))?;
        self.scoped(label, |d| {
            d.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module)),
            })
        })
    }

    /// Runs `create` inside a validation error scope; a validation failure becomes [`GpuError::Validation`], and a
    /// panic inside wgpu or its shader backend (naga's SPIR-V writer runs at pipeline creation) [`GpuError::Panicked`].
    pub fn scoped<T>(&self, what: &str, create: impl FnOnce(&wgpu::Device) -> T) -> Result<T, GpuError> {
        self.check_lost()?;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = crate::process::catch_panic(|| create(&self.device));
        let popped = pollster::block_on(scope.pop());
        let value = value.map_err(|message| GpuError::Panicked { what: what.to_owned(), message })?;
        match popped {
            None => Ok(value),
            Some(error) => Err(GpuError::Validation { what: what.to_owned(), reason: error_text(&error) }),
        }
    }
}

fn error_text(error: &wgpu::Error) -> String {
    // wgpu's Display gives the top line; the source chain says which binding or format was wrong.
    let mut text = error.to_string();
    let mut source = std::error::Error::source(error);
    while let Some(next) = source {
        let line = next.to_string();
        if !text.contains(&line) {
            text.push_str(": ");
            text.push_str(&line);
        }
        source = next.source();
    }
    text
}

async fn pick_adapter(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, GpuError> {
    let adapters = instance.enumerate_adapters(wgpu::Backends::all()).await;
    let found: Vec<String> =
        adapters.iter().map(|a| format!("{} ({:?})", a.get_info().name, a.get_info().backend)).collect();
    let usable = |a: &wgpu::Adapter| surface.is_none_or(|s| a.is_surface_supported(s));
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let wanted_lower = wanted.to_lowercase();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&wanted_lower) && usable(a))
            .ok_or_else(|| GpuError::NoAdapter {
                message: format!(
                    "WGPU_ADAPTER_NAME={wanted} matches no adapter (found: {}). {INSTALL_HINT}",
                    if found.is_empty() { "none".to_owned() } else { found.join(", ") }
                ),
            });
    }
    instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::from_env().unwrap_or(wgpu::PowerPreference::HighPerformance),
            force_fallback_adapter: false,
            compatible_surface: surface,
            apply_limit_buckets: false,
        })
        .await
        .map_err(|e| GpuError::NoAdapter { message: format!("{e}. {INSTALL_HINT}") })
}
