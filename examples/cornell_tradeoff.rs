//! The README's picture of the speed-against-error trade-off on the Cornell box: the path
//! tracer's reference (direct light and one indirect bounce, what an LPV models; stand-in
//! emitters, pixel centres, as `eyelight sweep` renders it), the LPV configuration `--lpv auto`
//! chooses from the committed front `assets/sweeps/cornell.csv` at the default budget (the
//! front's knee: the cheapest configuration keeping 90 % of the best one's error reduction over no
//! GI), and `gi off`, side by side (8 black columns between) in one linear EXR in cd/m², so that
//! one tone mapping shows all three:
//!
//! ```text
//! cargo run --release --example cornell_tradeoff -- target/cornell_tradeoff.exr 320x240 512
//! cargo run --release -- tonemap --op agx --scale 0.003 --exposure -2 target/cornell_tradeoff.exr docs/images/cornell_tradeoff.png
//! ```
//!
//! (arguments: output, frame size, the reference's samples per pixel). Prints each panel's
//! HDR relative MSE against the reference (luminance, as the sweep computes it).

use std::path::Path;

use anyhow::{Context, Result};
use eyelight::lpv_auto::metrics::errors;
use eyelight::lpv_auto::{choose, front_path_for_scene, read_front, DEFAULT_BUDGET};
use eyelight::reference::reference_of;
use eyelight::renderer::{FrameInputs, GpuRenderer, Renderer};
use eyelight_hdr::{write_image, Calibration, HdrImage, WriteOptions};
use eyelight_reference::{Bounces, Emitters, Options};
use eyelight_scene::scenario::ObjectPose;
use eyelight_scene::{load_gltf, LoadOptions};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "target/cornell_tradeoff.exr".into());
    let (w, h) = args
        .get(1)
        .map(|s| eyelight::renderer::parse_size(s).map_err(anyhow::Error::msg))
        .transpose()?
        .unwrap_or((320, 240));
    let spp: u32 = args
        .get(2)
        .map(|s| s.parse().context("samples per pixel: a whole number"))
        .transpose()?
        .unwrap_or(512);
    let path = Path::new("assets/scenes/cornell.gltf");
    let scene = load_gltf(path, &LoadOptions::default())
        .with_context(|| path.display().to_string())?
        .scene;
    let choice = choose(
        read_front(&front_path_for_scene(path), "assets/scenes/cornell.gltf")?,
        DEFAULT_BUDGET,
    )?;
    println!("{}", choice.explain());
    let knee = choice.config().clone();
    let inputs = |r: &GpuRenderer| FrameInputs {
        camera: scene.cameras[0].clone(),
        lights: scene.lights.clone(),
        objects: vec![ObjectPose::IDENTITY; r.objects().names.len()],
        cascades: Vec::new(),
        illuminants: Default::default(),
    };
    let mut gpu = Vec::new();
    for gi in [knee.gi, None] {
        let mut r = GpuRenderer::with_gi(&scene, w, h, gi)?;
        let i = inputs(&r);
        gpu.push(r.render(&i)?.pixels);
    }
    let probe = GpuRenderer::with_gi(&scene, 1, 1, None)?;
    let mut reference = reference_of(
        &scene,
        &inputs(&probe),
        w,
        h,
        Options {
            bounces: Bounces::One,
            emitters: Emitters::StandIns,
            seed: 1,
            jitter: false,
        },
    )?;
    while reference.samples() < spp {
        reference.add_samples((spp - reference.samples()).min(8));
    }
    let r = reference.mean();
    for (name, f) in [(knee.name.as_str(), &gpu[0]), ("off", &gpu[1])] {
        let (mse, _) = errors(f, &r);
        println!("{name}: HDR relative MSE against the reference {mse:.3e}");
    }
    let panels = [&r, &gpu[0], &gpu[1]];
    let gap = 8usize;
    let (w, h) = (w as usize, h as usize);
    let width = 3 * w + 2 * gap;
    let mut pixels = vec![[0.0f32; 3]; width * h];
    for (k, p) in panels.iter().enumerate() {
        for y in 0..h {
            for x in 0..w {
                pixels[y * width + k * (w + gap) + x] = p[y * w + x];
            }
        }
    }
    let mut img = HdrImage::from_pixels(width as u32, h as u32, pixels);
    img.calibration = Calibration::Absolute;
    write_image(Path::new(&out), &img, WriteOptions::default())
        .with_context(|| format!("{out}: cannot write"))?;
    println!(
        "{out}: {width}×{h} (reference, {spp} spp | {} | gi off)",
        knee.name
    );
    Ok(())
}
