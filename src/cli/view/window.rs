//! The viewer's window (winit, X11) and its presentation: the display frame
//! of the last tick uploaded to a texture and drawn over the whole surface
//! (a full-screen triangle, `eyelight_gpu_core::BLIT_WGSL`) by the renderer's own device.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::{anyhow, Context, Result};
use eyelight_gpu_core::{wgpu, GpuContext};
use eyelight_hdr::write_atomic;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use super::script::{Event, InputScript, Key};
use super::{hud, Screenshot, Session, TickClock};

/// The blit's shader.
pub const BLIT_WGSL: &str = eyelight_gpu_core::BLIT_WGSL;

/// What the window is asked to do.
pub struct Options {
    pub file: PathBuf,
    pub ticks: Option<u64>,
    pub screenshot: Option<Screenshot>,
    pub record: Option<PathBuf>,
    pub tick_minimised: bool,
}

/// The surface and what draws the frame onto it.
struct Present {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    pipeline: wgpu::RenderPipeline,
    texture: wgpu::Texture,
    group: wgpu::BindGroup,
}

struct App {
    opts: Options,
    script: Option<InputScript>,
    session: Session,
    instance: wgpu::Instance,
    adapter: wgpu::Adapter,
    device: wgpu::Device,
    queue: wgpu::Queue,
    window: Option<Arc<Window>>,
    present: Option<Present>,
    /// The live clock: when the last frame's ticks were counted, and the
    /// wall time not yet run as ticks.
    clock: Option<Instant>,
    clock_owed: TickClock,
    /// Minimised: a zero-size surface, or the window reported occluded.
    paused: bool,
    zero_size: bool,
    occluded: bool,
    /// Live input waiting for the next tick.
    pending: Vec<Event>,
    cursor: Option<(f64, f64)>,
    dragging: bool,
    error: Option<anyhow::Error>,
    shot_written: bool,
    /// Why the device was lost, once it was (its lost callback).
    lost: Arc<Mutex<Option<String>>>,
}

/// Open the window, make the world on its device (`make`), and run until
/// the ticks are done or the window closes. The recording is written
/// whatever ends the view; an error after it is the view's error.
pub fn show(
    opts: Options,
    script: Option<InputScript>,
    make: impl FnOnce(GpuContext) -> Result<Session>,
) -> Result<ExitCode> {
    // winit's own message for this case names its source file; say it plainly.
    if std::env::var_os("DISPLAY").is_none_or(|d| d.is_empty()) {
        anyhow::bail!(
            "cannot open a window: DISPLAY is not set (an X display is needed: run under \
             xvfb-run, or set DISPLAY)"
        );
    }
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!(
            "cannot open a window on DISPLAY={}: {e}",
            std::env::var("DISPLAY").unwrap_or_default()
        )
    })?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let (ctx, instance, adapter) = GpuContext::with_instance()?;
    let (device, queue) = (ctx.device.clone(), ctx.queue.clone());
    let session = make(ctx)?;
    let lost: Arc<Mutex<Option<String>>> = Arc::default();
    let seen = lost.clone();
    device.set_device_lost_callback(move |reason, message| {
        if let Ok(mut l) = seen.lock() {
            l.get_or_insert(format!("{reason:?}: {message}"));
        }
    });
    let mut app = App {
        opts,
        script,
        session,
        instance,
        adapter,
        device,
        queue,
        window: None,
        present: None,
        clock: None,
        clock_owed: TickClock::default(),
        paused: false,
        zero_size: false,
        occluded: false,
        pending: Vec::new(),
        cursor: None,
        dragging: false,
        error: None,
        shot_written: false,
        lost,
    };
    let ran = event_loop.run_app(&mut app);
    app.finish(ran.map_err(|e| anyhow!("the window's event loop: {e}")))
}

fn key_of(code: KeyCode) -> Option<Key> {
    Some(match code {
        KeyCode::KeyW | KeyCode::ArrowUp => Key::Forward,
        KeyCode::KeyS | KeyCode::ArrowDown => Key::Back,
        KeyCode::KeyA | KeyCode::ArrowLeft => Key::Left,
        KeyCode::KeyD | KeyCode::ArrowRight => Key::Right,
        KeyCode::Space => Key::Up,
        KeyCode::KeyC => Key::Down,
        KeyCode::ShiftLeft | KeyCode::ShiftRight => Key::Run,
        KeyCode::KeyF => Key::Fly,
        KeyCode::KeyH => Key::Hud,
        KeyCode::KeyG => Key::Gi,
        KeyCode::KeyO => Key::Operator,
        KeyCode::KeyB => Key::Estimator,
        KeyCode::KeyP => Key::Freeze,
        _ => return None,
    })
}

impl App {
    fn fail(&mut self, el: &ActiveEventLoop, e: anyhow::Error) {
        self.error.get_or_insert(e);
        el.exit();
    }

    fn frame_size(&self) -> (u32, u32) {
        let r = self.session.walk.scenario().resolution;
        (r.width, r.height)
    }

    fn make_present(&self, window: Arc<Window>) -> Result<Present> {
        let size = window.inner_size();
        let surface = self
            .instance
            .create_surface(window)
            .context("cannot make a surface for the window")?;
        let (w, h) = (size.width.max(1), size.height.max(1));
        let mut config = surface
            .get_default_config(&self.adapter, w, h)
            .context("the renderer's adapter cannot present to this window")?;
        let caps = surface.get_capabilities(&self.adapter);
        if let Some(f) = caps.formats.iter().copied().find(|f| f.is_srgb()) {
            config.format = f;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&self.device, &config);
        // The display frame is sRGB-encoded: an sRGB texture decodes it when
        // sampled and an sRGB surface encodes it again (a plain one takes
        // the codes as they are).
        let tex_format = if config.format.is_srgb() {
            wgpu::TextureFormat::Rgba8UnormSrgb
        } else {
            wgpu::TextureFormat::Rgba8Unorm
        };
        let (fw, fh) = self.frame_size();
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("view frame"),
            size: wgpu::Extent3d {
                width: fw,
                height: fh,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: tex_format,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("view blit"),
                source: wgpu::ShaderSource::Wgsl(BLIT_WGSL.into()),
            });
        let sampler = self.device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("view blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let layout = self
            .device
            .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("view blit"),
                entries: &[
                    wgpu::BindGroupLayoutEntry {
                        binding: 0,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Texture {
                            sample_type: wgpu::TextureSampleType::Float { filterable: true },
                            view_dimension: wgpu::TextureViewDimension::D2,
                            multisampled: false,
                        },
                        count: None,
                    },
                    wgpu::BindGroupLayoutEntry {
                        binding: 1,
                        visibility: wgpu::ShaderStages::FRAGMENT,
                        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                        count: None,
                    },
                ],
            });
        let view = texture.create_view(&Default::default());
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view blit"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        let pl = self
            .device
            .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("view blit"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
        let pipeline = self
            .device
            .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("view blit"),
                layout: Some(&pl),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: config.format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            });
        Ok(Present {
            surface,
            config,
            pipeline,
            texture,
            group,
        })
    }

    /// Ticks this frame runs (see the module docs of `view`).
    fn ticks_due(&mut self) -> u64 {
        if self.script.is_some() {
            return 1;
        }
        let now = Instant::now();
        let last = self.clock.replace(now).unwrap_or(now);
        if self.paused && !self.opts.tick_minimised {
            return 0;
        }
        let step = self.session.walk.scenario().clock().step_ns;
        if self.session.next_tick == 0 {
            return 1;
        }
        let elapsed = u64::try_from((now - last).as_nanos()).unwrap_or(u64::MAX);
        self.clock_owed.due(elapsed, step)
    }

    /// The picture the window shows: the display frame, the HUD over it.
    fn picture(&self) -> Vec<[u8; 3]> {
        let d = self.session.walk.displayed();
        let mut px = d.pixels.clone();
        if self.session.walker.hud {
            hud::draw(&self.session, &mut px, d.width, d.height);
        }
        px
    }

    fn frame(&mut self, el: &ActiveEventLoop) -> Result<()> {
        if let Some(why) = self.lost.lock().ok().and_then(|l| l.clone()) {
            return Err(anyhow!("the GPU device was lost ({why})"));
        }
        for _ in 0..self.ticks_due() {
            let tick = self.session.next_tick;
            let events: Vec<Event> = match &self.script {
                Some(s) => s.at(tick).collect(),
                None => std::mem::take(&mut self.pending),
            };
            self.session.tick(events)?;
            if let Some(s) = &self.opts.screenshot {
                if s.tick == tick {
                    let (w, h) = self.frame_size();
                    let png = crate::plot::png_rgb8(w, h, self.picture().as_flattened())?;
                    write_atomic(&s.path, &png)?;
                    self.shot_written = true;
                }
            }
            if self.opts.ticks.is_some_and(|n| tick + 1 >= n) {
                el.exit();
                break;
            }
        }
        if !self.paused && self.session.last.is_some() {
            self.show()?;
        }
        Ok(())
    }

    fn show(&mut self) -> Result<()> {
        let (w, h) = self.frame_size();
        let rgba: Vec<u8> = self
            .picture()
            .iter()
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let Some(p) = &mut self.present else {
            return Ok(());
        };
        self.queue.write_texture(
            p.texture.as_image_copy(),
            &rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * w),
                rows_per_image: Some(h),
            },
            p.texture.size(),
        );
        let frame = match p.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => t,
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // Presented now, reconfigured for the next frame.
                p.surface.configure(&self.device, &p.config);
                t
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(())
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                p.surface.configure(&self.device, &p.config);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                return Err(anyhow!("the window's surface was lost"))
            }
            other => return Err(anyhow!("the window's surface failed: {other:?}")),
        };
        let view = frame.texture.create_view(&Default::default());
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("view blit"),
            });
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("view blit"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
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
        self.queue.submit([enc.finish()]);
        self.queue.present(frame);
        Ok(())
    }

    /// Write the recording and the screenshot's check, whatever ended the
    /// view; the first error is the result.
    fn finish(self, ran: Result<()>) -> Result<ExitCode> {
        let err = self.error.or(ran.err());
        if let Some(path) = &self.opts.record {
            if let Err(e) = self.session.write_recording(path) {
                // The view's own error, if any, is the one reported; this
                // one is printed as well.
                match &err {
                    Some(_) => eprintln!("error: {}", super::super::error_line(&e)),
                    None => return Err(e),
                }
            }
        }
        if let Some(e) = err {
            return Err(e.context(self.opts.file.display().to_string()));
        }
        if let Some(s) = &self.opts.screenshot {
            if !self.shot_written {
                anyhow::bail!(
                    "--screenshot-at {}: the view ended after {} ticks",
                    s.tick,
                    self.session.next_tick
                );
            }
        }
        Ok(ExitCode::SUCCESS)
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let (w, h) = self.frame_size();
        let title = format!("eyelight view: {}", self.opts.file.display());
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(PhysicalSize::new(w, h));
        let made = el
            .create_window(attrs)
            .map_err(|e| anyhow!("cannot open a window: {e}"))
            .map(Arc::new)
            .and_then(|win| Ok((win.clone(), self.make_present(win)?)));
        match made {
            Ok((win, p)) => {
                self.present = Some(p);
                win.request_redraw();
                self.window = Some(win);
            }
            Err(e) => self.fail(el, e),
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Occluded(o) => {
                self.occluded = o;
                self.paused = self.zero_size || self.occluded;
            }
            WindowEvent::Resized(size) => {
                self.zero_size = size.width == 0 || size.height == 0;
                self.paused = self.zero_size || self.occluded;
                if let (false, Some(p)) = (self.zero_size, &mut self.present) {
                    p.config.width = size.width;
                    p.config.height = size.height;
                    p.surface.configure(&self.device, &p.config);
                }
            }
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else {
                    return;
                };
                if code == KeyCode::Escape {
                    el.exit();
                    return;
                }
                if self.script.is_some() || event.repeat {
                    return; // a script's view takes only the script's input
                }
                if let Some(k) = key_of(code) {
                    self.pending.push(match event.state {
                        ElementState::Pressed => Event::Down(k),
                        ElementState::Released => Event::Up(k),
                    });
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                self.dragging = state == ElementState::Pressed;
            }
            WindowEvent::CursorMoved { position, .. } => {
                let now = (position.x, position.y);
                if let (Some(was), true, None) = (self.cursor, self.dragging, &self.script) {
                    self.pending
                        .push(Event::Mouse(now.0 - was.0, now.1 - was.1));
                }
                self.cursor = Some(now);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame(el) {
                    self.fail(el, e);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _: &ActiveEventLoop) {
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }
}
