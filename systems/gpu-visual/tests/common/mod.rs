//! Helpers shared by the GPU parity tests: the device, the committed
//! photographs point-sampled small, an input buffer, the display error
//! measure and the CPU pipeline that is the specification.
#![allow(dead_code)] // each test binary uses its own subset

use eyelight_gpu_visual::{GpuContext, VisualSettings};
use eyelight_hdr::{read_image, ReadOptions};
use eyelight_tonemap::{
    build, AdaptationLuminance, Frame, OperatorParams, Pipeline, PipelineOptions,
};
use std::path::Path;

/// The device; a missing adapter fails the test with its one-line error.
pub fn ctx() -> GpuContext {
    GpuContext::new().unwrap_or_else(|e| panic!("{e}"))
}

/// A photograph of `assets/hdr` downscaled by taking every `step`-th pixel
/// of every `step`-th row (point sampling keeps the values' range).
pub fn photo(name: &str, step: usize) -> (usize, usize, Vec<[f32; 3]>) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/hdr")
        .join(name);
    let img = read_image(&p, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (img.width as usize, img.height as usize);
    let (sw, sh) = (w / step, h / step);
    let mut out = Vec::with_capacity(sw * sh);
    for y in 0..sh {
        for x in 0..sw {
            out.push(img.pixels[y * step * w + x * step]);
        }
    }
    (sw, sh, out)
}

/// A photograph point-sampled to at most `max` px on its larger side.
pub fn photo_at_most(name: &str, max: usize) -> (usize, usize, Vec<[f32; 3]>) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/hdr")
        .join(name);
    let img = read_image(&p, &ReadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    let step = (img.width as usize).max(img.height as usize).div_ceil(max);
    photo(name, step)
}

/// A storage buffer holding `px` (three f32 per pixel).
pub fn upload(ctx: &GpuContext, px: &[[f32; 3]]) -> wgpu::Buffer {
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test input"),
        size: (px.len() * 12) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    ctx.queue.write_buffer(&buf, 0, bytemuck::cast_slice(px));
    buf
}

/// PSNR (peak 1) and the largest absolute difference.
pub fn error(cpu: &[[f32; 3]], gpu: &[[f32; 3]]) -> (f64, f64) {
    let mut se = 0.0f64;
    let mut max = 0.0f64;
    for (a, b) in cpu.iter().zip(gpu) {
        for c in 0..3 {
            let d = (a[c] as f64 - b[c] as f64).abs();
            se += d * d;
            max = max.max(d);
        }
    }
    let mse = se / (3 * cpu.len()) as f64;
    let psnr = if mse == 0.0 {
        f64::INFINITY
    } else {
        -10.0 * mse.log10()
    };
    (psnr, max)
}

/// The CPU pipeline's display frame (the specification), at `adaptation`
/// or adapted to the frame itself.
pub fn cpu_map(
    name: &str,
    params: &OperatorParams,
    options: PipelineOptions,
    w: usize,
    h: usize,
    px: &[[f32; 3]],
    adaptation: Option<AdaptationLuminance>,
) -> Vec<[f32; 3]> {
    let mut p = Pipeline::new(build(name, params).unwrap(), options);
    let mut out = vec![[0.0; 3]; px.len()];
    p.run(&Frame::new(w, h, px).unwrap(), adaptation, &mut out);
    out
}

/// The GPU visual system's settings for one operator, without adaptation.
pub fn settings(name: &str, params: &OperatorParams, options: PipelineOptions) -> VisualSettings {
    VisualSettings {
        operator: name.into(),
        params: params.clone(),
        pipeline: options,
        adaptation: None,
        ..Default::default()
    }
}
