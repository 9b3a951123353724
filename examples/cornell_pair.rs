//! The README's picture of the Cornell box without and with LPV indirect light: renders
//! `assets/scenes/cornell.gltf` from camera 0 with `--gi off` and `--gi lpv` and writes the two
//! frames side by side (off left, lpv right, 8 black columns between) as one linear EXR in
//! cd/m², so that one tone mapping (one adaptation luminance) shows both:
//!
//! ```text
//! cargo run --profile test --example cornell_pair -- target/cornell_pair.exr 480x360
//! cargo run --profile test -- tonemap --op agx --scale 0.003 target/cornell_pair.exr docs/images/cornell_gi.png
//! ```

use anyhow::{Context, Result};
use eyelight::renderer::{FrameInputs, GpuRenderer, Renderer};
use eyelight_gpu::GiSettings;
use eyelight_hdr::{write_image, Calibration, HdrImage, WriteOptions};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "target/cornell_pair.exr".into());
    let (w, h) = args
        .get(1)
        .map(|s| eyelight::renderer::parse_size(s).map_err(anyhow::Error::msg))
        .transpose()?
        .unwrap_or((480, 360));
    let path = std::path::Path::new("assets/scenes/cornell.gltf");
    let scene = load_gltf(path, &LoadOptions::default())
        .with_context(|| path.display().to_string())?
        .scene;
    let mut frames = Vec::new();
    for gi in [None, Some(GiSettings::default())] {
        let mut r = GpuRenderer::with_gi(&scene, w, h, gi)?;
        let inputs = FrameInputs {
            camera: scene.cameras[0].clone(),
            lights: scene.lights.clone(),
            objects: vec![ObjectPose::IDENTITY; r.objects().names.len()],
            cascades: Vec::new(),
            illuminants: Default::default(),
        };
        frames.push(r.render(&inputs)?.pixels);
    }
    let gap = 8usize;
    let (w, h) = (w as usize, h as usize);
    let width = 2 * w + gap;
    let mut pixels = vec![[0.0f32; 3]; width * h];
    for y in 0..h {
        for x in 0..w {
            pixels[y * width + x] = frames[0][y * w + x];
            pixels[y * width + w + gap + x] = frames[1][y * w + x];
        }
    }
    let mut img = HdrImage::from_pixels(width as u32, h as u32, pixels);
    img.calibration = Calibration::Absolute;
    write_image(std::path::Path::new(&out), &img, WriteOptions::default())
        .with_context(|| format!("{out}: cannot write"))?;
    println!("{out}: {width}×{h} (gi off | gi lpv)");
    Ok(())
}
