//! A minimal host engine that embeds eyelight's visual system.
//!
//! The host owns its device, renders its own HDR frame on the GPU (a
//! procedural sky in absolute cd/m² whose sun sets over the run) into an
//! `Rgba16Float` texture, and hands it to [`VisualSystem`] once per frame
//! with `dt`; the visual system adapts, white-balances, tone maps and draws
//! into the host's `Rgba8UnormSrgb` target. Only the public API is used.
//!
//! Run: `cargo run -p eyelight-gpu --example embed -- [frames]` (default
//! 240 frames at 30 Hz; lavapipe is enough).

use eyelight_gpu_visual::{
    DisplayEncoding, ModelKind, VisualSettings, VisualSystem, WhiteBalanceSettings,
};

/// The host's own HDR renderer: a sky whose sun sets. Luminances in cd/m²:
/// a clear sky of up to 4000 cd/m² at the zenith, the sun's disc capped at
/// 1e5 cd/m² (a render target would clip it somewhere anyway), falling by
/// over two decades towards dusk, reddening as it goes.
const SKY: &str = r#"
struct Sun { elevation: f32, width: f32, height: f32, _pad: f32 }
@group(0) @binding(0) var<uniform> sun: Sun;

@vertex
fn vs(@builtin(vertex_index) v: u32) -> @builtin(position) vec4<f32> {
    let x = f32((v << 1u) & 2u);
    let y = f32(v & 2u);
    return vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
}

@fragment
fn fs(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let u = p.x / sun.width;
    let v = 1.0 - p.y / sun.height;           // 0 at the horizon row, 1 at the top
    let e = sun.elevation;                    // radians
    let day = clamp(sin(e) + 0.02, 0.003, 1.0);
    let warm = clamp(1.0 - sin(e) * 3.0, 0.0, 1.0);
    let tint = mix(vec3<f32>(0.55, 0.75, 1.0), vec3<f32>(1.0, 0.55, 0.3), warm);
    var l = 4000.0 * day * (0.35 + 0.65 * v) * tint;
    if (v < 0.25) {
        l = vec3<f32>(0.08, 0.07, 0.05) * 4000.0 * day; // the ground
    }
    let sy = 0.25 + e / 1.2;
    let d = distance(vec2<f32>(u * sun.width / sun.height, v), vec2<f32>(0.6, sy));
    if (d < 0.03 && sy > 0.25) {
        l = vec3<f32>(1e5) * mix(vec3<f32>(1.0), vec3<f32>(1.0, 0.6, 0.35), warm) * day;
    }
    return vec4<f32>(l, 1.0);
}
"#;

/// What the host reads back for its HUD each frame.
#[derive(Clone, Debug)]
pub struct Hud {
    pub frame: u64,
    pub sun_elevation: f64,
    pub log_average: f64,
    pub cone_adaptation: f64,
    pub white_x: f64,
    /// Mean of the target's first row of pixels (8-bit sRGB), read back at
    /// the end only.
    pub top_row_mean: Option<f64>,
}

/// Runs the host for `frames` frames of `width × height`; returns the HUD
/// of every frame (the last with the target's read-back).
pub fn run(frames: u32, width: u32, height: u32) -> Result<Vec<Hud>, String> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter =
        pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .map_err(|e| {
                format!("no GPU adapter (install mesa-vulkan-drivers for lavapipe): {e}")
            })?;
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
            .map_err(|e| format!("the adapter refused a device: {e}"))?;
    let size = wgpu::Extent3d {
        width,
        height,
        depth_or_array_layers: 1,
    };
    let texture = |format, usage| {
        device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage,
            view_formats: &[],
        })
    };
    use wgpu::TextureUsages as T;
    let hdr = texture(
        wgpu::TextureFormat::Rgba16Float,
        T::RENDER_ATTACHMENT | T::TEXTURE_BINDING,
    );
    let target = texture(
        wgpu::TextureFormat::Rgba8UnormSrgb,
        T::RENDER_ATTACHMENT | T::COPY_SRC,
    );
    let (hdr_view, target_view) = (
        hdr.create_view(&Default::default()),
        target.create_view(&Default::default()),
    );

    // The host's sky pass.
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("sky"),
        source: wgpu::ShaderSource::Wgsl(SKY.into()),
    });
    let sun = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("sun"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let sky = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("sky"),
        layout: None,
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
            targets: &[Some(wgpu::TextureFormat::Rgba16Float.into())],
        }),
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    });
    let sky_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("sky"),
        layout: &sky.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: sun.as_entire_binding(),
        }],
    });

    // The visual system: Pattanaik's temporal adaptation, shades-of-grey
    // white balance with temporal smoothing, AgX, drawn into the sRGB target
    // (the target's format encodes, so the display buffer stays linear).
    let settings = VisualSettings {
        operator: "agx".into(),
        adaptation: Some(ModelKind::Pattanaik),
        white_balance: Some(WhiteBalanceSettings::default()),
        encoding: DisplayEncoding::Linear,
        target_format: Some(wgpu::TextureFormat::Rgba8UnormSrgb),
        ..Default::default()
    };
    let mut visual =
        VisualSystem::new(&device, &queue, width, height, settings).map_err(|e| e.to_string())?;
    visual.bind_texture(&hdr_view).map_err(|e| e.to_string())?;

    let dt = 1.0 / 30.0;
    let mut hud = Vec::new();
    for f in 0..frames {
        // The sun sets from 35° to 4° below the horizon over the run.
        let t = f as f64 / frames.max(2).saturating_sub(1) as f64;
        let elevation = (35.0 - 39.0 * t).to_radians();
        queue.write_buffer(
            &sun,
            0,
            bytemuck::cast_slice(&[elevation as f32, width as f32, height as f32, 0.0]),
        );
        let mut enc = device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("sky"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &hdr_view,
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
            pass.set_pipeline(&sky);
            pass.set_bind_group(0, &sky_group, &[]);
            pass.draw(0..3, 0..1);
        }
        queue.submit([enc.finish()]);
        let s = visual
            .frame(dt, Some(&target_view))
            .map_err(|e| e.to_string())?;
        hud.push(Hud {
            frame: s.frame,
            sun_elevation: elevation.to_degrees(),
            log_average: s.stats.log_average,
            cone_adaptation: s.adaptation.cone,
            white_x: s.white.map_or(f64::NAN, |w| w.x),
            top_row_mean: None,
        });
    }
    // The host reads its target back once, at the end (a HUD check).
    let row = (width * 4).div_ceil(256) * 256;
    let buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: None,
        size: (row * height) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        target.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buf,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        size,
    );
    queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| e.to_string())?;
    rx.recv()
        .map_err(|e| e.to_string())?
        .map_err(|e| e.to_string())?;
    let bytes = buf
        .get_mapped_range(..)
        .map_err(|e| e.to_string())?
        .to_vec();
    let top: f64 = bytes[..(width * 4) as usize]
        .chunks_exact(4)
        .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
        .sum::<f64>()
        / width as f64;
    if let Some(last) = hud.last_mut() {
        last.top_row_mean = Some(top);
    }
    Ok(hud)
}

#[allow(dead_code)]
fn main() {
    let frames = std::env::args()
        .nth(1)
        .map_or(Ok(240), |s| s.parse::<u32>());
    let frames = match frames {
        Ok(n) if n > 0 => n,
        _ => {
            eprintln!("embed: the frame count must be a whole number > 0");
            std::process::exit(2);
        }
    };
    match run(frames, 320, 180) {
        Ok(hud) => {
            for h in hud
                .iter()
                .step_by((frames as usize / 12).max(1))
                .chain(hud.last())
            {
                println!(
                    "frame {:4}  sun {:6.1}°  log-average {:10.3} cd/m²  adapted {:10.3} cd/m²  white x {:.4}",
                    h.frame, h.sun_elevation, h.log_average, h.cone_adaptation, h.white_x
                );
            }
            if let Some(t) = hud.last().and_then(|h| h.top_row_mean) {
                println!("last frame: mean 8-bit value of the top row {t:.1}");
            }
        }
        Err(e) => {
            eprintln!("embed: {e}");
            std::process::exit(1);
        }
    }
}
