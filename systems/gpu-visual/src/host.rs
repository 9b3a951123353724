//! The host-facing API: one [`VisualSystem`] per view, one call per frame.
//!
//! A host gives its own `wgpu::Device` and `Queue` ([`VisualSystem::new`]),
//! its HDR frame (an `Rgba16Float` or `Rgba32Float` texture,
//! [`VisualSystem::bind_texture`], or pixels written to
//! [`VisualSystem::input`]), and each frame calls [`VisualSystem::frame`]
//! with `dt`; the display pixels land in [`VisualSystem::display`] and, when
//! a target format was given, in the host's colour target view. Input is
//! absolute (cd/m²) or relative with an exposure: `PipelineOptions::scale`
//! and `exposure` (EV) take it to cd/m², as on the CPU.
//!
//! Per frame, in order (the order of the CPU pipeline and of the world):
//!
//! 1. white-balance estimate of the input on the device, read back (48
//!    bytes per 65536 pixels; white patch: 3 + 12 KB), then on the CPU the
//!    temporal white-balance state (`eyelight_whitebalance::temporal`) and
//!    the correction matrix;
//! 2. on the device: balance and scale, luminance statistics; 96 bytes back
//!    (and, for mesopic, the scotopic log-average: 48 bytes per chunk);
//! 3. on the CPU: the adaptation model (`eyelight_adapt::Adapter::step`
//!    with `dt`) on those statistics, the operator's per-frame constants or
//!    table;
//! 4. on the device: tone mapping (a local operator's own passes first:
//!    blurs or bilateral filters of the frame, `visual::local`) and display
//!    encoding, and the draw into the target.
//!
//! With [`VisualSystem::set_metering`] the statistics adaptation follows are
//! of the frame as given (before balance and scale; one more statistics
//! pass) and the rods' stimulus is the frame's scotopic adapting luminance:
//! the walkthrough's rules (`eyelight run --visual gpu`). A host's frame
//! buffer ([`VisualSystem::bind_buffer`]) is copied on the device, and an
//! exclusion mask ([`VisualSystem::set_exclusion`]) leaves pixels out of the
//! estimate.
//!
//! Steps 1 and 3 advance one `eyelight_observer::Observer`, the per-tick
//! rules of the CPU world and of `eyelight sequence`: the first frame starts
//! adapted (the model's fixed point; the white of the first estimate, D65
//! when it fell back), a [`VisualSystem::cut`] snaps, any other frame steps
//! by `dt`.
//!
//! Adaptation runs on the CPU as per-frame scalars: the models are a few
//! f64 updates of a handful of state variables per frame (microseconds),
//! they are the specification (moving them to WGSL would give f32 copies
//! that drift from it over thousands of frames), and their state is what a
//! HUD, a save game and the determinism hash read. The price is two waits
//! for the device per frame (after steps 1 and 2); the statistics are of
//! the current frame, as on the CPU, not of the previous one.
//!
//! No globals, no threads: everything lives in the [`VisualSystem`]. Every
//! device buffer and pipeline is made in [`VisualSystem::new`]; per frame
//! only uniforms and the operator table are written (and, for a local
//! operator, its 32 bytes of min/max keys cleared).

use crate::context::new_buffer;
use crate::context::{GpuContext, GpuError};
use crate::local::LocalPass;
use crate::stats::{GpuLuminanceStats, LuminanceStatsPass};
use crate::tonemap::{DisplayEncoding, GpuOperator, ToneMapPass};
use crate::whitebalance::WhiteBalancePass;
use crate::Slot;
use eyelight_adapt::{ModelKind, Readout, Stimulus};
use eyelight_color::{ChromaticAdaptation, Mat3f, Xy};
use eyelight_observer::{Observer, Tick};
use eyelight_tonemap::{
    static_adaptation, AdaptationLuminance, Calibrate, FrameContext, FrameStats, OperatorParams,
    PipelineOptions,
};
use eyelight_whitebalance::{Correction, Estimate, Estimator, Target, TemporalParams};

/// The shader that reads a host's HDR texture.
pub const LOAD_SHADER: &str = include_str!("load.wgsl");
/// The shader that draws the display pixels into a host's target.
pub const PRESENT_SHADER: &str = include_str!("present.wgsl");

/// White balance of the visual system.
#[derive(Clone, Debug, PartialEq)]
pub struct WhiteBalanceSettings {
    /// The estimator (any of `eyelight_whitebalance`'s; the filtered ones
    /// make the filter stage's buffers in [`VisualSystem::new`]).
    pub estimator: Estimator,
    /// Channels `≥ clip` are excluded (saturated); default `f32::INFINITY`.
    pub clip: f32,
    /// Downsampling factor of the filtered estimators (1, 2, 4 or 8; the
    /// `k × k` box means of `eyelight_whitebalance::EstimateOptions::
    /// downsample`); default 1, the full frame. Ignored by the others.
    pub downsample: u32,
    /// The white the estimate is adapted to; default D65.
    pub target: Target,
    /// The chromatic adaptation transform; default CAT16, complete.
    pub cat: ChromaticAdaptation,
    /// Temporal smoothing of the estimate (`None`: each frame's own estimate).
    pub temporal: Option<TemporalParams>,
}

impl Default for WhiteBalanceSettings {
    fn default() -> Self {
        WhiteBalanceSettings {
            estimator: Estimator::default(),
            clip: f32::INFINITY,
            downsample: 1,
            target: Target::D65,
            cat: ChromaticAdaptation::default(),
            temporal: Some(TemporalParams::default()),
        }
    }
}

/// What the visual system does each frame.
#[derive(Clone, Debug, PartialEq)]
pub struct VisualSettings {
    /// The tone-mapping operator's name (`GPU_OPERATORS`); default "reinhard".
    pub operator: String,
    /// Every operator's parameters (the operator reads its own).
    pub params: OperatorParams,
    /// Scale, exposure, δ and colour options, as the CPU pipeline's
    /// (`calibrate` must be `Off`).
    pub pipeline: PipelineOptions,
    /// The temporal adaptation model; `None`: the frame's own log-average
    /// (a still image, `eyelight_tonemap::static_adaptation`).
    pub adaptation: Option<ModelKind>,
    /// White balance; `None`: off.
    pub white_balance: Option<WhiteBalanceSettings>,
    /// How [`VisualSystem::display`] is encoded.
    pub encoding: DisplayEncoding,
    /// The format of the host's colour target, when the system draws into
    /// one (`None`: the display buffer only).
    pub target_format: Option<wgpu::TextureFormat>,
}

impl Default for VisualSettings {
    fn default() -> Self {
        VisualSettings {
            operator: "reinhard".into(),
            params: OperatorParams::default(),
            pipeline: PipelineOptions::default(),
            adaptation: Some(ModelKind::Exponential),
            white_balance: None,
            encoding: DisplayEncoding::Linear,
            target_format: None,
        }
    }
}

/// The state of the last frame, for a HUD.
#[derive(Clone, Debug, PartialEq)]
pub struct VisualState {
    /// Frames processed.
    pub frame: u64,
    /// Statistics of the balanced, scaled frame (cd/m²).
    pub stats: GpuLuminanceStats,
    /// The adaptation luminances the operator saw (cd/m²).
    pub adaptation: AdaptationLuminance,
    /// The adaptation model's readout (`None` without a model).
    pub readout: Option<Readout>,
    /// This frame's white-balance estimate.
    pub estimate: Option<Estimate>,
    /// The (smoothed) white the correction adapted from.
    pub white: Option<Xy>,
    /// The correction matrix applied (the identity without white balance).
    pub balance: Mat3f,
}

/// What the adaptation model meters ([`VisualSystem::set_metering`]); the
/// default is the frame as prepared (white balanced and scaled) with the
/// rods' stimulus from the photopic one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Metering {
    /// Meter the frame as given (before white balance and scale), the
    /// world's default order (`balance-then-tonemap`: adaptation meters the
    /// frame as rendered, only the operator sees the balanced frame); the
    /// operator still reads the statistics of the prepared frame. Costs one
    /// more statistics pass and wait.
    pub as_rendered: bool,
    /// The rods' stimulus is the metered frame's scotopic adapting
    /// luminance (`eyelight_tonemap::pipeline::scotopic_means`, the
    /// world's rule), not the photopic one times the D65 scotopic ratio
    /// (`Stimulus::from_frame_stats`); one more pass and wait when the
    /// operator does not read it anyway.
    pub scotopic: bool,
}

/// What the adaptation model met this frame ([`VisualSystem::metered`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Metered {
    /// Statistics of the metered frame (cd/m²; [`Metering`]).
    pub stats: GpuLuminanceStats,
    /// Its scotopic log-average and adapting luminance (scotopic cd/m²),
    /// when measured.
    pub scotopic: Option<(f64, f64)>,
    /// The frame's white-balance estimate (`None` without white balance).
    pub estimate: Option<Estimate>,
    /// The stimulus the adaptation model steps to.
    pub stimulus: Stimulus,
}

/// What [`VisualSystem::measure`] leaves for the next steps of the frame.
struct Measured {
    /// What adaptation meters.
    metered: Metered,
    /// The statistics of the prepared frame, which the operator reads.
    stats: GpuLuminanceStats,
    /// The scotopic log-average and adapting luminance, for an operator
    /// that reads rods.
    scotopic: Option<(f64, f64)>,
    white: Option<Xy>,
    balance: Mat3f,
    /// The frame's tick for the adaptation model (a cut snaps it).
    tick: Tick,
    adaptation: Option<(AdaptationLuminance, Option<Readout>)>,
}

struct Present {
    pipeline: wgpu::RenderPipeline,
    group: wgpu::BindGroup,
}

/// The visual system of one view (module doc).
pub struct VisualSystem {
    gpu: GpuContext,
    settings: VisualSettings,
    width: u32,
    height: u32,
    input: wgpu::Buffer,
    display: wgpu::Buffer,
    size: wgpu::Buffer,
    stats: LuminanceStatsPass,
    wb: WhiteBalancePass,
    wb_group: wgpu::BindGroup,
    /// The white-balance pass over the prepared frame (the scotopic
    /// log-average of the operators that read it).
    wb_work_group: wgpu::BindGroup,
    tonemap: ToneMapPass,
    prepare_group: wgpu::BindGroup,
    map_group: wgpu::BindGroup,
    operator: GpuOperator,
    /// The passes of a local operator (`None` for the others).
    local: Option<LocalPass>,
    load_layout: wgpu::BindGroupLayout,
    load_pipeline: wgpu::ComputePipeline,
    source: Option<wgpu::BindGroup>,
    /// A host's buffer the frame is copied from ([`VisualSystem::bind_buffer`]).
    source_buffer: Option<wgpu::Buffer>,
    present: Option<Present>,
    /// The temporal state and its rules (first frame adapted, a cut
    /// snaps): the world's and `eyelight sequence`'s observer.
    observer: Observer,
    /// [`VisualSystem::cut`] was called: the next frame is a cut.
    cut: bool,
    metering: Metering,
    /// The exclusion mask of the white-balance estimate (one bit per
    /// pixel, `None`: none) and the masked copy of the input it reads.
    mask: Option<MaskPass>,
    /// The count of [`VisualSystem::count_dark`], made at its first call.
    dark: Option<DarkPass>,
    measured: Option<Measured>,
    state: Option<VisualState>,
}

fn unsupported(s: String) -> GpuError {
    GpuError::Unsupported(s)
}

impl VisualSystem {
    /// The visual system of `width × height` frames on the host's device.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        width: u32,
        height: u32,
        settings: VisualSettings,
    ) -> Result<VisualSystem, GpuError> {
        let gpu = GpuContext {
            device: device.clone(),
            queue: queue.clone(),
            info: device.adapter_info(),
            timestamps: false,
        };
        let pixels = width
            .checked_mul(height)
            .filter(|&n| n > 0)
            .ok_or_else(|| unsupported(format!("a {width}×{height} frame")))?;
        if settings.pipeline.calibrate != Calibrate::Off {
            return Err(unsupported(
                "automatic calibration on the GPU: give the scale or exposure instead".into(),
            ));
        }
        let o = settings.pipeline;
        let k = o.scale * o.exposure.exp2();
        if !(k.is_finite() && k > 0.0 && (k as f32) > 0.0 && (k as f32).is_finite()) {
            return Err(unsupported(format!(
                "the input scale {} × 2^{} is not a finite number > 0",
                o.scale, o.exposure
            )));
        }
        if let Some(wb) = &settings.white_balance {
            if !crate::whitebalance::supported(&wb.estimator) {
                return Err(unsupported(format!(
                    "white-balance estimator '{}' does not run on the GPU",
                    wb.estimator.name()
                )));
            }
            wb.estimator
                .validate()
                .map_err(|e| unsupported(format!("white balance: {e}")))?;
            eyelight_whitebalance::check_downsample(wb.downsample)
                .map_err(|e| unsupported(format!("white balance: {e}")))?;
            wb.target
                .xyz()
                .map_err(|e| unsupported(format!("white-balance target: {e}")))?;
        }
        let operator = GpuOperator::new(&settings.operator, &settings.params)?;
        let stats = LuminanceStatsPass::new(&gpu, pixels)?;
        let mut wb = WhiteBalancePass::new(&gpu, pixels)?;
        if let Some(s) = &settings.white_balance {
            if crate::whitebalance::filtered(&s.estimator) {
                wb.enable_filters(&gpu)?;
            }
        }
        let tonemap = ToneMapPass::new(&gpu, pixels)?;
        let d = &gpu.device;
        let (input, display, size) = gpu.checked(|| {
            use wgpu::BufferUsages as U;
            let buf = |label, size, usage| new_buffer(d, label, size, usage);
            let bytes = pixels as u64 * 12;
            (
                buf("visual input", bytes, U::STORAGE | U::COPY_DST),
                buf("visual display", bytes, U::STORAGE | U::COPY_SRC),
                buf("visual size", 16, U::UNIFORM | U::COPY_DST),
            )
        })?;
        queue.write_buffer(&size, 0, bytemuck::cast_slice(&[width, height, 0, 0]));
        let wb_group = wb.bind(&gpu, &input);
        let wb_work_group = wb.bind(&gpu, stats.input());
        let prepare_group = tonemap.bind_prepare(&gpu, &input, stats.input());
        let local = if operator.is_local() {
            Some(LocalPass::new(
                &gpu,
                operator.name(),
                &settings.params,
                width,
                height,
                stats.input(),
            )?)
        } else {
            None
        };
        let map_group = tonemap.bind_map_local(
            &gpu,
            stats.input(),
            &display,
            local.as_ref().map(LocalPass::output),
        );
        let (load_layout, load_pipeline, present) = gpu.checked(|| {
            let load_layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("load"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: false },
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Uniform,
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 2,
                        visibility: wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: wgpu::BufferBindingType::Storage { read_only: false },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    },
                ],
            });
            let load_pipeline =
                super::pipeline_from_source(d, &load_layout, "load.wgsl", LOAD_SHADER, "load");
            let present = settings.target_format.map(|format| {
                let layout = super::layout_for(
                    d,
                    "present",
                    &[Slot::Uniform, Slot::Read],
                    wgpu::ShaderStages::FRAGMENT,
                );
                let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some("present"),
                    bind_group_layouts: &[Some(&layout)],
                    immediate_size: 0,
                });
                let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("present.wgsl"),
                    source: wgpu::ShaderSource::Wgsl(PRESENT_SHADER.into()),
                });
                let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                    label: Some("present"),
                    layout: Some(&pl),
                    vertex: wgpu::VertexState {
                        module: &module,
                        entry_point: Some("vs"),
                        compilation_options: Default::default(),
                        buffers: &[],
                    },
                    fragment: Some(wgpu::FragmentState {
                        module: &module,
                        entry_point: Some("fs"),
                        compilation_options: Default::default(),
                        targets: &[Some(wgpu::ColorTargetState {
                            format,
                            blend: None,
                            write_mask: wgpu::ColorWrites::ALL,
                        })],
                    }),
                    primitive: wgpu::PrimitiveState::default(),
                    depth_stencil: None,
                    multisample: wgpu::MultisampleState::default(),
                    multiview_mask: None,
                    cache: None,
                });
                let group = super::bind_buffers(d, &layout, "present", &[&size, &display]);
                Present { pipeline, group }
            });
            (load_layout, load_pipeline, present)
        })?;
        let observer = Observer::new(
            settings.adaptation,
            settings.white_balance.as_ref().and_then(|w| w.temporal),
        );
        Ok(VisualSystem {
            gpu,
            settings,
            width,
            height,
            input,
            display,
            size,
            stats,
            wb,
            wb_group,
            wb_work_group,
            tonemap,
            prepare_group,
            map_group,
            operator,
            local,
            load_layout,
            load_pipeline,
            source: None,
            source_buffer: None,
            present,
            observer,
            cut: false,
            metering: Metering::default(),
            mask: None,
            dark: None,
            measured: None,
            state: None,
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &VisualSettings {
        &self.settings
    }

    /// The frame size.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The device buffer of input pixels (`3·w·h` f32, linear Rec.709,
    /// row-major): a host may render or copy into it instead of binding a
    /// texture.
    pub fn input(&self) -> &wgpu::Buffer {
        &self.input
    }

    /// The device buffer of display pixels (`3·w·h` f32 in [0, 1], in the
    /// settings' encoding), written by [`VisualSystem::frame`].
    pub fn display(&self) -> &wgpu::Buffer {
        &self.display
    }

    /// Reads the HDR frame from `view` (an `Rgba16Float` or `Rgba32Float`
    /// texture of the frame's size, with `TEXTURE_BINDING` usage) from the
    /// next frame on. Made once per texture, not per frame.
    pub fn bind_texture(&mut self, view: &wgpu::TextureView) -> Result<(), GpuError> {
        let group = self.gpu.checked(|| {
            self.gpu
                .device
                .create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("load"),
                    layout: &self.load_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: self.size.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: self.input.as_entire_binding(),
                        },
                    ],
                })
        })?;
        self.source = Some(group);
        self.source_buffer = None;
        Ok(())
    }

    /// Reads the HDR frame from `buffer` (a host's buffer on the same
    /// device of `3·w·h` f32, linear Rec.709, row-major, with `COPY_SRC`
    /// usage: e.g. a renderer's frame) from the next frame on: each frame
    /// copies it into [`VisualSystem::input`] on the device (no read-back).
    pub fn bind_buffer(&mut self, buffer: &wgpu::Buffer) -> Result<(), GpuError> {
        let bytes = (self.width * self.height) as u64 * 12;
        if buffer.size() < bytes {
            return Err(unsupported(format!(
                "a frame buffer of {} bytes for a {}×{} visual system ({bytes} bytes)",
                buffer.size(),
                self.width,
                self.height
            )));
        }
        if !buffer.usage().contains(wgpu::BufferUsages::COPY_SRC) {
            return Err(unsupported("a frame buffer without COPY_SRC usage".into()));
        }
        self.source = None;
        self.source_buffer = Some(buffer.clone());
        Ok(())
    }

    /// Uploads CPU pixels (`w·h` of them) as the next frame's input.
    pub fn upload(&mut self, pixels: &[[f32; 3]]) -> Result<(), GpuError> {
        if pixels.len() != (self.width * self.height) as usize {
            return Err(unsupported(format!(
                "{} pixels for a {}×{} visual system",
                pixels.len(),
                self.width,
                self.height
            )));
        }
        self.source = None;
        self.source_buffer = None;
        self.gpu
            .queue
            .write_buffer(&self.input, 0, bytemuck::cast_slice(pixels));
        Ok(())
    }

    /// A camera cut at the next frame: the adaptation and white-balance
    /// state snap to it (`eyelight_observer`'s cut rule: the adaptation to
    /// the frame's fixed point, the white to its estimate unless the
    /// estimator fell back, which keeps the adapted white).
    pub fn cut(&mut self) {
        self.cut = true;
    }

    /// The temporal state (adaptation and white balance) of the last frame.
    pub fn observer(&self) -> &Observer {
        &self.observer
    }

    /// The temporal state, to set (a host's snapshot restore:
    /// `Observer::set_state`).
    pub fn observer_mut(&mut self) -> &mut Observer {
        &mut self.observer
    }

    /// What adaptation meters from the next frame on ([`Metering`]).
    pub fn set_metering(&mut self, metering: Metering) {
        self.metering = metering;
    }

    /// What adaptation met in the frame being made (after
    /// [`VisualSystem::measure`], until [`VisualSystem::present`]).
    pub fn metered(&self) -> Option<&Metered> {
        self.measured.as_ref().map(|m| &m.metered)
    }

    /// The pixels the next white-balance estimates leave out (`true`: left
    /// out, one per pixel, row-major: e.g. a renderer's emitter mask), as
    /// `eyelight_whitebalance::ImageView::with_exclusion` does on the CPU;
    /// `None`: none. The estimate reads a copy of the input with NaN at
    /// those pixels (the estimators' own rule for an unusable pixel, so
    /// `used` and `total` count as on the CPU); the operator reads the
    /// input. Uploads one bit per pixel.
    pub fn set_exclusion(&mut self, mask: Option<&[bool]>) -> Result<(), GpuError> {
        let n = (self.width * self.height) as usize;
        let Some(mask) = mask else {
            if let Some(m) = &mut self.mask {
                m.on = false;
            }
            return Ok(());
        };
        if mask.len() != n {
            return Err(unsupported(format!(
                "an exclusion mask of {} entries for a {}×{} visual system",
                mask.len(),
                self.width,
                self.height
            )));
        }
        if self.mask.is_none() {
            self.mask = Some(MaskPass::new(
                &self.gpu,
                &mut self.wb,
                &self.input,
                &self.size,
                n as u32,
            )?);
        }
        let m = self.mask.as_mut().expect("just made");
        let mut words = vec![0u32; n.div_ceil(32)];
        for (i, _) in mask.iter().enumerate().filter(|(_, &b)| b) {
            words[i / 32] |= 1 << (i % 32);
        }
        self.gpu
            .queue
            .write_buffer(&m.bits, 0, bytemuck::cast_slice(&words));
        m.on = true;
        Ok(())
    }

    /// The state of the last frame (`None` before the first).
    pub fn state(&self) -> Option<&VisualState> {
        self.state.as_ref()
    }

    /// One frame `dt` seconds after the last (module doc): reads the bound
    /// texture (or the uploaded pixels), writes [`VisualSystem::display`]
    /// and, when given, draws into `target` (a view of the settings'
    /// `target_format`, the frame's size). Waits for the device twice.
    /// The same as [`VisualSystem::measure`], [`VisualSystem::adapt`] and
    /// [`VisualSystem::present`] in turn.
    pub fn frame(
        &mut self,
        dt: f64,
        target: Option<&wgpu::TextureView>,
    ) -> Result<&VisualState, GpuError> {
        self.measure(dt)?;
        self.adapt(dt)?;
        self.present(target)
    }

    /// Steps 1-2 of a frame (module doc): white balance (estimate, temporal
    /// state, matrix), balance and scale, statistics.
    pub fn measure(&mut self, dt: f64) -> Result<(), GpuError> {
        let n = self.width * self.height;
        let tick = Tick {
            dt,
            cut: std::mem::take(&mut self.cut),
        };
        if let Some(buffer) = &self.source_buffer {
            let mut enc = self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            enc.copy_buffer_to_buffer(buffer, 0, &self.input, 0, n as u64 * 12);
            self.gpu.queue.submit([enc.finish()]);
        }
        if let Some(group) = &self.source {
            let mut enc = self
                .gpu
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("load"),
                    timestamp_writes: None,
                });
                pass.set_bind_group(0, group, &[]);
                pass.set_pipeline(&self.load_pipeline);
                pass.dispatch_workgroups(self.width.div_ceil(16), self.height.div_ceil(16), 1);
            }
            self.gpu.queue.submit([enc.finish()]);
        }
        let (estimate, white, correction) = match &self.settings.white_balance {
            None => (None, None, Correction::identity(None)),
            Some(wb) => {
                let size = (self.width, self.height);
                let opts = eyelight_whitebalance::EstimateOptions {
                    clip: wb.clip,
                    downsample: wb.downsample,
                };
                let group = match &self.mask {
                    Some(m) if m.on => {
                        m.encode(&self.gpu, n);
                        &m.wb_group
                    }
                    _ => &self.wb_group,
                };
                let e = self
                    .wb
                    .estimate(&self.gpu, group, size, &wb.estimator, &opts)?;
                let target_xyz = wb
                    .target
                    .xyz()
                    .map_err(|e| unsupported(format!("white-balance target: {e}")))?;
                match wb.temporal {
                    None => (
                        Some(e),
                        (e.fallback.is_none()).then_some(e.xy),
                        eyelight_whitebalance::correction(&e, target_xyz, &wb.cat),
                    ),
                    Some(_) => {
                        self.observer.balance(&e, tick);
                        let white = self.observer.white_state().map(|s| s.white());
                        let c = self
                            .observer
                            .correction(target_xyz, &wb.cat)
                            .unwrap_or_else(|| Correction::identity(None));
                        (Some(e), white, c)
                    }
                }
            }
        };
        let o = self.settings.pipeline;
        let k = (o.scale * o.exposure.exp2()) as f32;
        let adapts = self.settings.adaptation.is_some();
        let metering = self.metering;
        let rendered = if metering.as_rendered {
            // The frame as given: no balance, no scale.
            let (stats, scotopic) =
                self.prepare_and_measure(n, None, 1.0, adapts && metering.scotopic)?;
            Some((stats, scotopic))
        } else {
            None
        };
        let operator_scotopic = self.operator.needs_scotopic();
        let want_scotopic =
            operator_scotopic || (rendered.is_none() && adapts && metering.scotopic);
        let (stats, scotopic) =
            self.prepare_and_measure(n, Some(&correction.matrix_f32), k, want_scotopic)?;
        let (met_stats, met_scotopic) = rendered.unwrap_or_else(|| (stats.clone(), scotopic));
        let mut fs = frame_stats(&met_stats);
        if metering.scotopic {
            fs.scotopic_log_average = met_scotopic.map(|s| s.0);
            fs.scotopic_adapting = met_scotopic.map(|s| s.1);
        }
        let metered = Metered {
            stats: met_stats,
            scotopic: met_scotopic,
            estimate,
            stimulus: Stimulus::from_frame_stats(&fs),
        };
        self.measured = Some(Measured {
            metered,
            stats,
            scotopic: scotopic.filter(|_| operator_scotopic),
            white,
            balance: correction.matrix_f32,
            tick,
            adaptation: None,
        });
        Ok(())
    }

    /// Step 3 of a frame: the adaptation model advanced by `dt` on the
    /// measured statistics (CPU, per-frame scalars; module doc).
    pub fn adapt(&mut self, dt: f64) -> Result<(), GpuError> {
        let m = self
            .measured
            .as_mut()
            .ok_or_else(|| unsupported("adapt before measure in a frame".into()))?;
        let tick = Tick { dt, ..m.tick };
        let stim = m.metered.stimulus;
        m.adaptation = Some(match self.observer.adapt(&stim, tick) {
            None => {
                let mut fs = frame_stats(&m.stats);
                fs.scotopic_log_average = m.scotopic.map(|s| s.0);
                fs.scotopic_adapting = m.scotopic.map(|s| s.1);
                (static_adaptation(&fs), None)
            }
            Some(a) => (a.adaptation(), Some(a.readout())),
        });
        Ok(())
    }

    /// Step 3 of a frame with an adaptation state the host made itself
    /// instead of [`VisualSystem::adapt`] (its own model, or a model
    /// stepped on statistics of its own): the operator sees `adaptation`
    /// (cd/m²), and the state reports `readout`.
    pub fn adapt_with(
        &mut self,
        adaptation: AdaptationLuminance,
        readout: Option<Readout>,
    ) -> Result<(), GpuError> {
        let m = self
            .measured
            .as_mut()
            .ok_or_else(|| unsupported("adapt before measure in a frame".into()))?;
        m.adaptation = Some((adaptation, readout));
        Ok(())
    }

    /// Step 4 of a frame: tone mapping and display encoding into
    /// [`VisualSystem::display`], and the draw into `target` when given.
    pub fn present(
        &mut self,
        target: Option<&wgpu::TextureView>,
    ) -> Result<&VisualState, GpuError> {
        let n = self.width * self.height;
        let m = self
            .measured
            .take()
            .ok_or_else(|| unsupported("present before measure in a frame".into()))?;
        let Some((adaptation, readout)) = m.adaptation else {
            return Err(unsupported("present before adapt in a frame".into()));
        };
        let mut stats = frame_stats(&m.stats);
        stats.scotopic_log_average = m.scotopic.map(|s| s.0);
        stats.scotopic_adapting = m.scotopic.map(|s| s.1);
        let ctx = FrameContext {
            stats,
            adaptation,
            color: self.settings.pipeline.color,
        };
        let mut enc = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        if let Some(local) = &mut self.local {
            local.encode(&self.gpu, &mut enc, &ctx);
        }
        self.tonemap.encode_map(
            &self.gpu,
            &mut enc,
            &self.map_group,
            n,
            &mut self.operator,
            &ctx,
            self.settings.encoding,
        )?;
        if let Some(view) = target {
            let Some(p) = &self.present else {
                return Err(unsupported(
                    "a target view for a visual system made without a target_format".into(),
                ));
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("present"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&p.pipeline);
            pass.set_bind_group(0, &p.group, &[]);
            pass.draw(0..3, 0..1);
        }
        self.gpu.queue.submit([enc.finish()]);
        let frame = self.state.as_ref().map_or(0, |s| s.frame) + 1;
        self.state = Some(VisualState {
            frame,
            stats: m.stats,
            adaptation,
            readout,
            estimate: m.metered.estimate,
            white: m.white,
            balance: m.balance,
        });
        Ok(self.state.as_ref().expect("just set"))
    }

    /// The pixels of the last frame whose input luminance (cd/m², the
    /// frame as given, Rec.709 weights in f32) is at or above `threshold`
    /// and whose display channels are all below `display_max` (in the
    /// settings' encoding): the display's black where the eye could see.
    /// Reads back 4 bytes; waits for the device.
    pub fn count_dark(&mut self, threshold: f32, display_max: f32) -> Result<u64, GpuError> {
        if self.dark.is_none() {
            self.dark = Some(DarkPass::new(&self.gpu, &self.input, &self.display)?);
        }
        let n = self.width * self.height;
        let d = self.dark.as_ref().expect("just made");
        d.count(&self.gpu, n, threshold, display_max)
    }

    /// Waits for the last frame and reads the display pixels back (for
    /// tests and the command line; a real-time host draws into its target).
    pub fn read_display(&self) -> Result<Vec<[f32; 3]>, GpuError> {
        let n = (self.width * self.height) as u64;
        let bytes = self.gpu.read_buffer(&self.display, n * 12)?;
        Ok(bytes
            .chunks_exact(12)
            .map(|c| {
                let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
                [f(0), f(4), f(8)]
            })
            .collect())
    }
}

impl VisualSystem {
    /// The prepare pass (balance by `balance`, scale by `k`) into the
    /// statistics' input, the statistics of it, and with `scotopic` its
    /// scotopic means; waits for the device (twice with `scotopic`).
    fn prepare_and_measure(
        &mut self,
        n: u32,
        balance: Option<&Mat3f>,
        k: f32,
        scotopic: bool,
    ) -> Result<(GpuLuminanceStats, Option<(f64, f64)>), GpuError> {
        let delta = self.settings.pipeline.delta;
        let mut enc = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.tonemap
            .encode_prepare(&self.gpu, &mut enc, &self.prepare_group, n, balance, k)?;
        self.stats.encode(&self.gpu, &mut enc, n, delta)?;
        self.gpu.queue.submit([enc.finish()]);
        let stats = self.stats.read(&self.gpu, n, delta)?;
        let scotopic = if scotopic {
            Some(
                self.wb
                    .scotopic_means(&self.gpu, &self.wb_work_group, n, delta)?,
            )
        } else {
            None
        };
        Ok((stats, scotopic))
    }
}

/// The shader that writes the white-balance estimate's masked input.
pub const MASK_SHADER: &str = include_str!("mask.wgsl");

/// The masked copy of the input for the white-balance estimate
/// ([`VisualSystem::set_exclusion`]).
struct MaskPass {
    on: bool,
    bits: wgpu::Buffer,
    group: wgpu::BindGroup,
    pipeline: wgpu::ComputePipeline,
    /// The white-balance pass bound to the masked copy.
    wb_group: wgpu::BindGroup,
}

impl MaskPass {
    fn new(
        gpu: &GpuContext,
        wb: &mut WhiteBalancePass,
        input: &wgpu::Buffer,
        size: &wgpu::Buffer,
        pixels: u32,
    ) -> Result<MaskPass, GpuError> {
        let d = &gpu.device;
        let (bits, masked, group, pipeline) = gpu.checked(|| {
            use wgpu::BufferUsages as U;
            let bits = new_buffer(
                d,
                "visual exclusion mask",
                pixels.div_ceil(32) as u64 * 4,
                U::STORAGE | U::COPY_DST,
            );
            let masked = new_buffer(d, "visual masked input", pixels as u64 * 12, U::STORAGE);
            let layout = super::layout(
                d,
                "mask",
                &[Slot::Uniform, Slot::Read, Slot::Read, Slot::Write],
            );
            let pipeline =
                super::pipeline_from_source(d, &layout, "mask.wgsl", MASK_SHADER, "mask");
            let group = super::bind_buffers(d, &layout, "mask", &[size, input, &bits, &masked]);
            (bits, masked, group, pipeline)
        })?;
        let wb_group = wb.bind(gpu, &masked);
        Ok(MaskPass {
            on: false,
            bits,
            group,
            pipeline,
            wb_group,
        })
    }

    /// Writes the masked copy of the input (`n` pixels).
    fn encode(&self, gpu: &GpuContext, n: u32) {
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("mask"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.group, &[]);
            pass.set_pipeline(&self.pipeline);
            let (x, y) = crate::tonemap::grid(n);
            pass.dispatch_workgroups(x, y, 1);
        }
        gpu.queue.submit([enc.finish()]);
    }
}

/// The shader of [`VisualSystem::count_dark`].
pub const DARK_SHADER: &str = include_str!("dark.wgsl");

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct DarkParams {
    pixels: u32,
    threshold: f32,
    display_max: f32,
    _pad: u32,
    weights: [f32; 4],
}

/// [`VisualSystem::count_dark`]'s pass.
struct DarkPass {
    params: wgpu::Buffer,
    count: wgpu::Buffer,
    group: wgpu::BindGroup,
    pipeline: wgpu::ComputePipeline,
}

impl DarkPass {
    fn new(
        gpu: &GpuContext,
        input: &wgpu::Buffer,
        display: &wgpu::Buffer,
    ) -> Result<DarkPass, GpuError> {
        let d = &gpu.device;
        gpu.checked(|| {
            use wgpu::BufferUsages as U;
            let params = new_buffer(d, "dark params", 32, U::UNIFORM | U::COPY_DST);
            let count = new_buffer(d, "dark count", 4, U::STORAGE | U::COPY_SRC | U::COPY_DST);
            let layout = super::layout(
                d,
                "dark",
                &[Slot::Uniform, Slot::Read, Slot::Read, Slot::Write],
            );
            let pipeline =
                super::pipeline_from_source(d, &layout, "dark.wgsl", DARK_SHADER, "dark");
            let group = super::bind_buffers(d, &layout, "dark", &[&params, input, display, &count]);
            DarkPass {
                params,
                count,
                group,
                pipeline,
            }
        })
    }

    fn count(
        &self,
        gpu: &GpuContext,
        n: u32,
        threshold: f32,
        display_max: f32,
    ) -> Result<u64, GpuError> {
        let w = eyelight_color::luminance::REC709_LUMINANCE;
        let p = DarkParams {
            pixels: n,
            threshold,
            display_max,
            _pad: 0,
            weights: [w[0] as f32, w[1] as f32, w[2] as f32, 0.0],
        };
        gpu.queue
            .write_buffer(&self.params, 0, bytemuck::bytes_of(&p));
        gpu.queue.write_buffer(&self.count, 0, &[0u8; 4]);
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("dark"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.group, &[]);
            pass.set_pipeline(&self.pipeline);
            let (x, y) = crate::tonemap::grid(n);
            pass.dispatch_workgroups(x, y, 1);
        }
        gpu.queue.submit([enc.finish()]);
        let bytes = gpu.read_buffer(&self.count, 4)?;
        Ok(super::word(&bytes, 0) as u64)
    }
}

/// The operator's summary of the GPU statistics (the CPU's
/// `FrameStats::from_luminance`: p1 and p99 are the 1st and 99th of
/// `stats::PERCENTILES`).
pub fn frame_stats(s: &GpuLuminanceStats) -> FrameStats {
    FrameStats {
        log_average: s.log_average,
        min: s.min,
        max: s.max,
        p1: s.percentiles[0],
        p99: s.percentiles[6],
        min_positive: s.min_positive,
        delta: s.delta,
        scotopic_log_average: None,
        adapting: s.adapting,
        scotopic_adapting: None,
    }
}

/// Tone maps one still image on the GPU with `settings` (adaptation to the
/// image itself unless a model is set, then one frame of it): the call the
/// command line makes for `--gpu`. Returns display pixels (linear or sRGB
/// by `settings.encoding`) and the frame's state.
pub fn map_image(
    gpu: &GpuContext,
    width: u32,
    height: u32,
    pixels: &[[f32; 3]],
    settings: VisualSettings,
) -> Result<(Vec<[f32; 3]>, VisualState), GpuError> {
    let mut v = VisualSystem::new(&gpu.device, &gpu.queue, width, height, settings)?;
    v.upload(pixels)?;
    let state = v.frame(0.0, None)?.clone();
    Ok((v.read_display()?, state))
}
