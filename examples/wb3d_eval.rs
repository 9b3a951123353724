//! White balance in the 3D context: illuminant estimates of rendered frames
//! against the colour of the light that reaches the eye, for BENCHMARKS.md:
//!
//! ```text
//! cargo run --profile test --example wb3d_eval -- [SPP] [EYE_SAMPLES] [one|full] [OUT] [HZ]
//! ```
//!
//! (defaults 256, 4096, one: the eye-centred estimate's bounces; OUT
//! `docs/images`, where the plots and the picture go; HZ 10, the clock of
//! the walkthrough replays). Scenarios: orange_room (a white room under a
//! lamp that turns from 6500 K to 2000 K at 2 s), atrium (sun and sky,
//! red, green and blue drapes), cornell (a warm spot light in a red/green
//! box), bedroom (a lamp and the moon; the lamp goes off at 4 s), corridor
//! (sun, sky and a lamp), each at ticks 2.5 %, 10 %, 50 % and 90 % of the
//! way through. Each frame is the CPU
//! path tracer's render (`eyelight-reference`, 96×54, one bounce — what the
//! LPV renderer models — stand-in lights as the renderer lights). The
//! estimators:
//!
//! - image space, on that frame (`eyelight-whitebalance`, default
//!   parameters): grey world, shades of grey (p = 6), white patch (99th
//!   percentile), each on the whole frame and with the pixels that see an
//!   emitter masked out ([`eyelight_reference::eye::emitter_mask`]);
//! - eye-centred (Gruson, Ribardière & Cozot, Pacific Graphics 2013): the
//!   irradiance at the eye over the hemisphere it faces,
//!   [`eyelight_reference::eye_irradiance`], EYE_SAMPLES cosine-weighted
//!   directions, one bounce, seed 1;
//! - render-based (after Wilkie & Weidlich, EGSR 2009): the mean colour of
//!   the same view rendered with every albedo a neutral 0.5,
//!   [`eyelight_reference::neutral_view_estimate`], same size and SPP.
//!
//! Ground truths: (a) the light reaching the eye — the eye irradiance with
//! every bounce (Russian roulette), 65536 samples, its own seed (2), so the
//! eye-centred estimate's error is its noise plus the missing bounces;
//! (b) the lamp's colour, where the frame has exactly one light (all three
//! scenarios do): the chromaticity of the light as it leaves the source.
//! Error: the recovery angular error, the angle in degrees between the
//! estimated and the true illuminant RGB vectors (linear Rec.709; Hordley &
//! Finlayson 2006). Cost: wall-clock ms of each estimator on this machine
//! (the image-space ones exclude the render they read; the render-based
//! one includes its own render). The errors are deterministic: the program
//! recomputes the first frame's estimates on a one-thread pool and checks
//! the bits.
//!
//! The walkthrough's own estimators, as the GPU renderer gives them
//! (`GpuRenderer`, the scenario's LPV settings, [`GPU_SIZE`]), on the same
//! frames against the same truth (a): `eye-lpv`, `eye-cube` and
//! `surface-irradiance` (the renderer's [`FrameIlluminants`]), and grey
//! world, shades of grey and white patch on the GPU frame, whole and
//! without the pixels of the renderer's emitter mask. Cost of a renderer
//! part: the frame's render time with that part requested minus without
//! (each the fastest of [`TIMING_REPEATS`]).
//!
//! Then each scenario is replayed as a walkthrough (`eyelight::world`) at
//! HZ ticks per second: the GPU frames of every tick rendered once with all
//! the evidence, and one walkthrough per estimator of [`WALKS`] reading
//! them (the frames are the same for every estimator: the simulation does
//! not depend on the eye). Per estimator: the chromaticity change of the
//! displayed (adapted) white per second, `|Δxy| / Δt` between consecutive
//! ticks (CIE 1931 xy; ticks after a camera cut, where the eye snaps on
//! purpose, left out), median, 95th percentile (nearest rank) and largest
//! over every tick of every scenario; and the integrated order against the
//! default for `eye-cube`: the relative difference of the cone adaptation
//! luminance, median and largest per scenario. Written to OUT, each plot with its SVG beside it: `wb3d_errors.png` (the angular
//! error of each estimator per frame), `wb3d_white.png` (the displayed
//! white's x over the atrium's walkthrough per estimator) and
//! `wb3d_side_by_side.png` (the display frame of [`PICTURE`] under no
//! correction, grey world, eye-centred and render-based white balance).
//! The GPU frames and the replays are checked to give the same bits twice.
//!
//! A renderer part the GPU renderer refuses (before it made them) is named
//! in the output, and its rows are marked "not available".

use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use eyelight::plot::{Marks, Plot, Rgb, Series};
use eyelight::reference::{inputs_at, posed_scene, reference_of};
use eyelight::renderer::{
    gi_settings_of, FrameIlluminants, FrameInputs, GpuRenderer, HdrFrame, IlluminantRequest,
    Renderer,
};
use eyelight::tiles::{tile, Layout, Tiled};
use eyelight::world::Walkthrough;
use eyelight_reference::eye::{emitter_mask, eye_irradiance_with};
use eyelight_reference::trace::Tracer;
use eyelight_reference::{neutral_view_estimate, Bounces, Emitters, Options};
use eyelight_scene::scenario::{EstimatorName, OrderName, Scenario};
use eyelight_scene::Scene;
use eyelight_whitebalance::{estimate, Estimate, EstimateOptions, Estimator, ImageView, Scratch};
use glam::Vec3;

const SIZE: (u32, u32) = (96, 54);
/// The GPU frames' size (the scenarios' 16:9).
const GPU_SIZE: (u32, u32) = (160, 90);
const TRUTH_SAMPLES: u32 = 65536;
const SCENARIOS: [&str; 5] = ["orange_room", "atrium", "cornell", "bedroom", "corridor"];
const FRACTIONS: [f64; 4] = [0.025, 0.1, 0.5, 0.9];
/// Renders per timing; the fastest counts.
const TIMING_REPEATS: usize = 3;
/// The scenario and the fraction of its length of the side-by-side picture.
const PICTURE: (&str, f64) = ("atrium", 0.5);
const NAMES: [&str; 8] = [
    "grey world",
    "shades of grey (p = 6)",
    "white patch (99 %)",
    "grey world, emitters masked",
    "shades of grey, emitters masked",
    "white patch, emitters masked",
    "eye-centred (irradiance at the eye)",
    "render-based (neutral materials)",
];
/// The walkthrough's estimators on the GPU frames.
const GPU_NAMES: [&str; 9] = [
    "GPU frame: grey world",
    "GPU frame: shades of grey",
    "GPU frame: white patch",
    "GPU frame: grey world, renderer mask",
    "GPU frame: shades of grey, renderer mask",
    "GPU frame: white patch, renderer mask",
    "eye-lpv (LPV at the eye)",
    "eye-cube (cube map at the eye)",
    "surface-irradiance (before albedo)",
];
/// The renderer part each of [`GPU_NAMES`] reads.
const GPU_PARTS: [Part; 9] = [
    Part::None,
    Part::None,
    Part::None,
    Part::Mask,
    Part::Mask,
    Part::Mask,
    Part::EyeLpv,
    Part::EyeCube,
    Part::Surface,
];
/// The walkthrough replays: label, scenario estimator (`None`: no white
/// balance), `mask_emitters`.
const WALKS: [(&str, Option<&str>, bool); 11] = [
    ("no correction", None, false),
    ("grey world", Some("grey-world"), false),
    ("grey world, masked", Some("grey-world"), true),
    ("shades of grey, masked", Some("shades-of-grey"), true),
    ("white patch, masked", Some("white-patch"), true),
    (
        "general grey world, masked",
        Some("general-grey-world"),
        true,
    ),
    ("grey edge, masked", Some("grey-edge"), true),
    ("grey edge 2, masked", Some("grey-edge-2"), true),
    ("eye-lpv", Some("eye-lpv"), false),
    ("eye-cube", Some("eye-cube"), false),
    ("surface-irradiance", Some("surface-irradiance"), false),
];
/// The side-by-side picture's panels: indices into [`WALKS`].
const PANELS: [(usize, &str); 4] = [
    (0, "NO CORRECTION"),
    (1, "GREY WORLD"),
    (9, "EYE-CENTRED (CUBE)"),
    (10, "RENDER-BASED (IRRADIANCE)"),
];

/// The GPU estimates of a frame in [`GPU_NAMES`] order (`None`: not
/// available).
type GpuEstimates = [Option<[f64; 3]>; 9];
/// Frames rendered once for the replays, with the inputs they were for.
type Rendered = Rc<Vec<(FrameInputs, HdrFrame)>>;

/// One scenario's replays: its name, the tick in seconds, the walks in
/// [`WALKS`] order (`None`: the part is not available) and the integrated
/// eye-cube walk.
struct Replays {
    name: &'static str,
    dt: f64,
    walks: Vec<Option<Walk>>,
    integrated: Option<Walk>,
}

/// A part of [`FrameIlluminants`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    None,
    Mask,
    EyeLpv,
    EyeCube,
    Surface,
}

impl Part {
    const ALL: [Part; 4] = [Part::Mask, Part::EyeLpv, Part::EyeCube, Part::Surface];

    fn request(self) -> IlluminantRequest {
        let mut r = IlluminantRequest::default();
        match self {
            Part::None => {}
            Part::Mask => r.emitter_mask = true,
            Part::EyeLpv => r.eye_lpv = true,
            Part::EyeCube => r.eye_cube = true,
            Part::Surface => r.surface_irradiance = true,
        }
        r
    }

    fn name(self) -> &'static str {
        match self {
            Part::None => "none",
            Part::Mask => "emitter_mask",
            Part::EyeLpv => "eye_lpv",
            Part::EyeCube => "eye_cube",
            Part::Surface => "surface_irradiance",
        }
    }

    /// The part a scenario estimator reads.
    fn of_walk(estimator: Option<&str>, masked: bool) -> Part {
        match estimator {
            None => Part::None,
            Some("eye-lpv") => Part::EyeLpv,
            Some("eye-cube") => Part::EyeCube,
            Some("surface-irradiance") => Part::Surface,
            Some(_) if masked => Part::Mask,
            Some(_) => Part::None,
        }
    }
}

/// Which parts the GPU renderer makes: `Ok` or its refusal.
struct Available(Vec<(Part, std::result::Result<(), String>)>);

impl Available {
    fn has(&self, p: Part) -> bool {
        p == Part::None || self.0.iter().any(|(q, r)| *q == p && r.is_ok())
    }

    fn request(&self) -> IlluminantRequest {
        let mut r = IlluminantRequest::default();
        for (p, ok) in &self.0 {
            if ok.is_ok() {
                let q = p.request();
                r.emitter_mask |= q.emitter_mask;
                r.eye_lpv |= q.eye_lpv;
                r.eye_cube |= q.eye_cube;
                r.surface_irradiance |= q.surface_irradiance;
            }
        }
        r
    }
}

/// Angle in degrees between two RGB vectors.
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let na = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn rgb(e: &Estimate) -> [f64; 3] {
    e.rgb
}

/// One frame's estimates (RGB, any scale) in [`NAMES`] order, their costs
/// in ms, and the two truths; then the GPU estimates in [`GPU_NAMES`] order
/// (`None`: the part is not available).
struct Frame {
    label: String,
    estimates: [[f64; 3]; 8],
    ms: [f64; 8],
    mask_ms: f64,
    eye_truth: [f64; 3],
    lamp: Option<[f64; 3]>,
    gpu: GpuEstimates,
    /// GPU render time without evidence, then the extra of each of
    /// [`Part::ALL`], ms.
    gpu_base_ms: f64,
    gpu_part_ms: [Option<f64>; 4],
}

fn evaluate(
    scene: &Scene,
    inputs: &FrameInputs,
    spp: u32,
    eye_samples: u32,
    eye_bounces: Bounces,
) -> Result<Frame> {
    let one = Options {
        bounces: Bounces::One,
        emitters: Emitters::StandIns,
        seed: 1,
        jitter: true,
    };
    let (w, h) = SIZE;
    let mut r = reference_of(scene, inputs, w, h, one)?;
    r.add_samples(spp);
    let frame = r.mean();
    let view = ImageView::new(w as usize, h as usize, &frame)?;
    let mut scratch = Scratch::default();
    let opts = EstimateOptions::default();
    let image_space = image_space_estimators()?;
    let posed = posed_scene(scene, inputs);
    let t = Instant::now();
    let tracer = Tracer::new(&posed, &inputs.lights, Bounces::One, Emitters::StandIns);
    let mask = emitter_mask(&tracer, &inputs.camera, w, h)?;
    let mask_ms = t.elapsed().as_secs_f64() * 1e3;
    let masked = view.with_exclusion(&mask)?;
    let mut estimates = [[0.0; 3]; 8];
    let mut ms = [0.0; 8];
    for (i, e) in image_space.iter().enumerate() {
        for (j, v) in [(i, &view), (i + 3, &masked)] {
            let t = Instant::now();
            let est = estimate(v, e, &opts, &mut scratch)?;
            ms[j] = t.elapsed().as_secs_f64() * 1e3;
            estimates[j] = rgb(&est);
        }
    }
    let eye = inputs.camera.position;
    let forward = inputs.camera.rotation.normalize() * Vec3::NEG_Z;
    let t = Instant::now();
    let tracer = Tracer::new(&posed, &inputs.lights, eye_bounces, Emitters::StandIns);
    let e = eye_irradiance_with(&tracer, eye, forward, eye_samples, 1)?;
    ms[6] = t.elapsed().as_secs_f64() * 1e3;
    estimates[6] = e.irradiance;
    let t = Instant::now();
    let n = neutral_view_estimate(&posed, &inputs.lights, &inputs.camera, w, h, spp, one)?;
    ms[7] = t.elapsed().as_secs_f64() * 1e3;
    estimates[7] = n.mean;
    let full = Tracer::new(&posed, &inputs.lights, Bounces::Full, Emitters::StandIns);
    let truth = eye_irradiance_with(&full, eye, forward, TRUTH_SAMPLES, 2)?;
    let lamp = match inputs.lights.as_slice() {
        [l] => Some(l.color.map(f64::from)),
        _ => None,
    };
    Ok(Frame {
        label: String::new(),
        estimates,
        ms,
        mask_ms,
        eye_truth: truth.irradiance,
        lamp,
        gpu: [None; 9],
        gpu_base_ms: f64::NAN,
        gpu_part_ms: [None; 4],
    })
}

/// Grey world, shades of grey (p = 6), white patch (99th percentile).
fn image_space_estimators() -> Result<[Estimator; 3]> {
    Ok([
        Estimator::GreyWorld,
        Estimator::from_name("shades-of-grey", Some(6.0), None, None)?,
        Estimator::from_name("white-patch", None, None, None)?,
    ])
}

/// A GPU renderer for `scenario` at [`GPU_SIZE`] with its LPV settings.
fn gpu_renderer(scenario: &Scenario, scene: &Scene) -> Result<GpuRenderer> {
    let (w, h) = GPU_SIZE;
    // Fitted as the walkthrough fits its cascades (the scene, the camera at tick 0).
    let gi = eyelight::renderer::fit_to_scene(
        gi_settings_of(&scenario.stages.renderer),
        scene,
        scenario.camera_at(0, scene).position,
    )?;
    GpuRenderer::with_gi(scene, w, h, gi).context("the GPU renderer")
}

fn render_with(
    r: &mut GpuRenderer,
    inputs: &FrameInputs,
    req: IlluminantRequest,
) -> Result<HdrFrame> {
    let mut i = inputs.clone();
    i.illuminants = req;
    r.render(&i)
}

/// The fastest of [`TIMING_REPEATS`] renders with `req`, ms.
fn time_render(r: &mut GpuRenderer, inputs: &FrameInputs, req: IlluminantRequest) -> Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..TIMING_REPEATS {
        let t = Instant::now();
        render_with(r, inputs, req)?;
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok(best)
}

/// Which parts the renderer makes, probed on `inputs`.
fn probe(r: &mut GpuRenderer, inputs: &FrameInputs) -> Available {
    Available(
        Part::ALL
            .iter()
            .map(|&p| {
                (
                    p,
                    render_with(r, inputs, p.request())
                        .map(|_| ())
                        .map_err(|e| format!("{e:#}")),
                )
            })
            .collect(),
    )
}

/// The GPU estimates of one frame in [`GPU_NAMES`] order and the frame's
/// bits (pixels and evidence, for the determinism check).
fn gpu_estimates(f: &HdrFrame, avail: &Available) -> Result<(GpuEstimates, Vec<u64>)> {
    let (w, h) = (f.width as usize, f.height as usize);
    let view = ImageView::new(w, h, &f.pixels)?;
    let mut scratch = Scratch::default();
    let opts = EstimateOptions::default();
    let mut out = [None; 9];
    let ev: &FrameIlluminants = &f.illuminants;
    for (i, e) in image_space_estimators()?.iter().enumerate() {
        out[i] = Some(rgb(&estimate(&view, e, &opts, &mut scratch)?));
        if avail.has(Part::Mask) {
            let masked = view.with_exclusion(&ev.emitter_mask)?;
            out[i + 3] = Some(rgb(&estimate(&masked, e, &opts, &mut scratch)?));
        }
    }
    out[6] = ev.eye_lpv;
    out[7] = ev.eye_cube;
    out[8] = ev.surface_irradiance;
    let mut bits: Vec<u64> = f
        .pixels
        .iter()
        .flatten()
        .map(|v| v.to_bits() as u64)
        .collect();
    for v in [ev.eye_lpv, ev.eye_cube, ev.surface_irradiance]
        .into_iter()
        .flatten()
    {
        bits.extend(v.map(f64::to_bits));
    }
    bits.extend(ev.emitter_mask.iter().map(|&m| m as u64));
    Ok((out, bits))
}

/// A renderer that serves frames rendered before, in order, each checked
/// against the inputs the walkthrough extracts (camera, lights, object
/// poses) and for the evidence it requests.
struct Replay {
    frames: Rendered,
    next: usize,
}

impl Renderer for Replay {
    fn render(&mut self, inputs: &FrameInputs) -> Result<HdrFrame> {
        let (want, f) = self
            .frames
            .get(self.next)
            .with_context(|| format!("the replay has no frame {}", self.next))?;
        if want.camera != inputs.camera
            || want.lights != inputs.lights
            || want.objects != inputs.objects
        {
            bail!(
                "replay frame {}: the walkthrough's inputs differ from the rendered ones",
                self.next
            );
        }
        let req = inputs.illuminants;
        let ev = &f.illuminants;
        if (req.eye_lpv && ev.eye_lpv.is_none())
            || (req.eye_cube && ev.eye_cube.is_none())
            || (req.surface_irradiance && ev.surface_irradiance.is_none())
            || (req.emitter_mask && ev.emitter_mask.is_empty())
        {
            bail!("replay frame {}: {req:?} was not rendered", self.next);
        }
        self.next += 1;
        Ok(f.clone())
    }
}

/// One replayed walkthrough: the displayed white per tick, whether the tick
/// follows a cut, the cone adaptation, and the display frame at `picture`.
struct Walk {
    white: Vec<[f64; 2]>,
    cut: Vec<bool>,
    cone: Vec<f64>,
    picture: Option<Vec<[u8; 3]>>,
}

fn walk(
    scenario: &Scenario,
    scene: &Scene,
    frames: &Rendered,
    estimator: Option<&str>,
    masked: bool,
    order: &str,
    picture: Option<u64>,
) -> Result<Walk> {
    let mut sc = scenario.clone();
    let wb = &mut sc.stages.white_balance;
    wb.estimator = estimator
        .map(EstimatorName::new)
        .transpose()
        .map_err(anyhow::Error::msg)?;
    // Only the image-space estimators read `mask_emitters`; the scenario
    // refuses a setting that nothing reads, so the others keep the default.
    let renders = matches!(
        estimator,
        None | Some("eye-lpv" | "eye-cube" | "surface-irradiance")
    );
    if !renders {
        wb.mask_emitters = masked;
    }
    wb.order = OrderName::new(order).map_err(anyhow::Error::msg)?;
    let mut w = Walkthrough::new(
        sc,
        scene.clone(),
        Box::new(Replay {
            frames: frames.clone(),
            next: 0,
        }),
    )?;
    let mut out = Walk {
        white: Vec::new(),
        cut: Vec::new(),
        cone: Vec::new(),
        picture: None,
    };
    for k in 0..frames.len() as u64 {
        let r = w.step()?;
        out.white.push(r.eye.white);
        out.cut.push(r.cut);
        out.cone.push(r.eye.cone);
        if picture == Some(k) {
            out.picture = Some(w.displayed().pixels.clone());
        }
    }
    Ok(out)
}

/// `|Δxy| / Δt` of the displayed white between consecutive ticks (not
/// across a cut; NaN whites, without white balance, left out).
fn white_rates(w: &Walk, dt: f64) -> Vec<f64> {
    (1..w.white.len())
        .filter(|&k| !w.cut[k])
        .filter_map(|k| {
            let (a, b) = (w.white[k - 1], w.white[k]);
            let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt() / dt;
            d.is_finite().then_some(d)
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The `q` quantile (nearest rank: the value at rank `⌈q·n⌉`), NaN of none.
fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let rank = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[rank - 1]
}

fn worst(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

fn xy(c: [f64; 3]) -> String {
    let e = Estimate::from_rgb(c, 1, 1);
    format!("({:.4}, {:.4})", e.xy.x, e.xy.y)
}

/// Distinct plot colours.
const COLORS: [Rgb; 12] = [
    [90, 90, 90],
    [230, 120, 20],
    [200, 60, 60],
    [150, 60, 170],
    [60, 120, 200],
    [40, 160, 160],
    [120, 170, 40],
    [200, 170, 20],
    [20, 60, 140],
    [0, 150, 70],
    [170, 30, 110],
    [0, 0, 0],
];

/// The side-by-side picture: one panel per entry (`w × h` pixels, each
/// drawn as a 2×2 block), a label above each.
fn side_by_side(panels: &[(&str, &[[u8; 3]])], w: u32, h: u32) -> Result<Tiled> {
    let layout = Layout {
        width: w,
        height: h,
        scale: 2,
        columns: panels.len().max(1) as u32,
        gap: 8,
        caption: 18,
        caption_above: true,
        background: [255, 255, 255],
        ink: [40, 40, 40],
    };
    let tiles: Vec<(String, &[[u8; 3]])> =
        panels.iter().map(|(l, p)| (l.to_string(), *p)).collect();
    tile(&layout, &tiles)
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parse = |i: usize, default: u32, what: &str| -> Result<u32> {
        match args.get(i) {
            None => Ok(default),
            Some(s) => match s.parse::<u32>() {
                Ok(v) if v >= 1 => Ok(v),
                _ => bail!("{what} '{s}': must be a whole number ≥ 1"),
            },
        }
    };
    let spp = parse(0, 256, "SPP")?;
    let eye_samples = parse(1, 4096, "EYE_SAMPLES")?;
    let eye_bounces = match args.get(2).map(String::as_str) {
        None | Some("one") => Bounces::One,
        Some("full") => Bounces::Full,
        Some(s) => bail!("bounces '{s}': must be one or full"),
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out_dir = args
        .get(3)
        .map_or_else(|| root.join("docs/images"), PathBuf::from);
    if !out_dir.is_dir() {
        bail!("OUT '{}': not a folder", out_dir.display());
    }
    let hz = parse(4, 10, "HZ")?;
    let step_ns = eyelight_scene::scenario::step_for_hz(hz as f64)
        .with_context(|| format!("HZ {hz}: no tick of whole nanoseconds"))?;

    let mut frames = Vec::new();
    let mut check: Option<(Scene, FrameInputs)> = None;
    let mut avail: Option<Available> = None;
    let mut gpu_check: Option<(Scenario, Scene, FrameInputs, Vec<u64>)> = None;
    let mut adapter = String::new();
    // Per scenario, the replays: (name, dt, walks in WALKS order, integrated eye-cube walk).
    let mut replays: Vec<Replays> = Vec::new();
    let mut picture: Option<Vec<Option<Vec<[u8; 3]>>>> = None;
    let mut replay_check: Option<(Scenario, Scene, Rendered, Vec<u64>)> = None;
    for name in SCENARIOS {
        let path = root.join(format!("assets/scenarios/{name}.ron"));
        let (scenario, scene) =
            eyelight::world::load(&path).with_context(|| format!("{}", path.display()))?;
        let mut gpu = gpu_renderer(&scenario, &scene)?;
        adapter = gpu.adapter();
        for f in FRACTIONS {
            let tick = (f * scenario.ticks() as f64) as u64;
            let inputs = inputs_at(&scenario, &scene, tick)
                .with_context(|| format!("{name}: tick {tick} is past the end"))?;
            let mut frame = evaluate(&scene, &inputs, spp, eye_samples, eye_bounces)?;
            frame.label = format!("{name} tick {tick}");
            let av = avail.get_or_insert_with(|| probe(&mut gpu, &inputs));
            let full = render_with(&mut gpu, &inputs, av.request())
                .with_context(|| format!("{}: GPU render", frame.label))?;
            let (est, bits) = gpu_estimates(&full, av)?;
            frame.gpu = est;
            frame.gpu_base_ms = time_render(&mut gpu, &inputs, IlluminantRequest::default())?;
            for (k, p) in Part::ALL.iter().enumerate() {
                if av.has(*p) {
                    let t = time_render(&mut gpu, &inputs, p.request())?;
                    frame.gpu_part_ms[k] = Some(t - frame.gpu_base_ms);
                }
            }
            eprintln!(
                "{}: truth at the eye {}, lamp {}",
                frame.label,
                xy(frame.eye_truth),
                frame.lamp.map_or("—".into(), xy)
            );
            if check.is_none() {
                check = Some((scene.clone(), inputs.clone()));
                gpu_check = Some((scenario.clone(), scene.clone(), inputs, bits));
            }
            frames.push(frame);
        }
        // The walkthrough replay at HZ.
        let av = avail.as_ref().context("no frame")?;
        let mut sc = scenario.clone();
        sc.step_ns = eyelight_scene::scenario::StepNs(step_ns);
        sc.resolution.width = GPU_SIZE.0;
        sc.resolution.height = GPU_SIZE.1;
        let ticks = sc.ticks();
        let mut rendered = Vec::with_capacity(ticks as usize);
        for k in 0..ticks {
            let inputs = inputs_at(&sc, &scene, k).context("a replay tick past the end")?;
            let f = render_with(&mut gpu, &inputs, av.request())
                .with_context(|| format!("{name}: replay tick {k}"))?;
            rendered.push((inputs, f));
        }
        let rendered = Rc::new(rendered);
        let pic_tick = (name == PICTURE.0).then_some((PICTURE.1 * ticks as f64) as u64);
        let dt = step_ns as f64 * 1e-9;
        let mut walks = Vec::new();
        for (_, est, masked) in WALKS {
            walks.push(if av.has(Part::of_walk(est, masked)) {
                Some(walk(
                    &sc,
                    &scene,
                    &rendered,
                    est,
                    masked,
                    "balance-then-tonemap",
                    pic_tick,
                )?)
            } else {
                None
            });
        }
        let integrated = if av.has(Part::EyeCube) {
            Some(walk(
                &sc,
                &scene,
                &rendered,
                Some("eye-cube"),
                false,
                "integrated",
                None,
            )?)
        } else {
            None
        };
        if pic_tick.is_some() {
            picture = Some(
                walks
                    .iter()
                    .map(|w| w.as_ref().and_then(|w| w.picture.clone()))
                    .collect(),
            );
        }
        if replay_check.is_none() {
            let bits = walks[1]
                .as_ref()
                .map(|w| w.white.iter().flatten().map(|v| v.to_bits()).collect())
                .unwrap_or_default();
            replay_check = Some((sc.clone(), scene.clone(), rendered.clone(), bits));
        }
        eprintln!("{name}: replayed {ticks} ticks at {hz} Hz");
        replays.push(Replays {
            name,
            dt,
            walks,
            integrated,
        });
    }
    // Determinism: the first frame again on one thread, the same bits.
    let (scene, inputs) = check.context("no frame")?;
    let again = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(|| evaluate(&scene, &inputs, spp, eye_samples, eye_bounces))?;
    let first = &frames[0];
    let bits = |f: &Frame| {
        let mut v: Vec<u64> = f.estimates.iter().flatten().map(|x| x.to_bits()).collect();
        v.extend(f.eye_truth.map(f64::to_bits));
        v
    };
    let identical = bits(first) == bits(&again);
    // The GPU frame again, from a fresh renderer; a replay again.
    let av = avail.as_ref().context("no frame")?;
    let (sc, scene, inputs, want) = gpu_check.context("no frame")?;
    let mut gpu = gpu_renderer(&sc, &scene)?;
    let f = render_with(&mut gpu, &inputs, av.request())?;
    let gpu_identical = gpu_estimates(&f, av)?.1 == want;
    let (sc, scene, rendered, want) = replay_check.context("no replay")?;
    let (_, est, masked) = WALKS[1];
    let w = walk(
        &sc,
        &scene,
        &rendered,
        est,
        masked,
        "balance-then-tonemap",
        None,
    )?;
    let replay_identical = w
        .white
        .iter()
        .flatten()
        .map(|v| v.to_bits())
        .collect::<Vec<u64>>()
        == want;

    println!(
        "Recovery angular error (degrees) over {} frames ({} scenarios × {} ticks), {}×{} frames, {spp} spp, eye-centred {eye_samples} directions; truth (a): eye irradiance, every bounce, {TRUTH_SAMPLES} directions; truth (b): the lamp's colour.\n",
        frames.len(),
        SCENARIOS.len(),
        FRACTIONS.len(),
        SIZE.0,
        SIZE.1
    );
    println!("| estimator | median (a) | worst (a) | median (b) | worst (b) | cost, ms (median) |");
    println!("|---|---:|---:|---:|---:|---:|");
    for (i, name) in NAMES.iter().enumerate() {
        let a: Vec<f64> = frames
            .iter()
            .map(|f| angle(f.estimates[i], f.eye_truth))
            .collect();
        let b: Vec<f64> = frames
            .iter()
            .filter_map(|f| f.lamp.map(|l| angle(f.estimates[i], l)))
            .collect();
        let ms: Vec<f64> = frames.iter().map(|f| f.ms[i]).collect();
        println!(
            "| {name} | {:.2} | {:.2} | {:.2} | {:.2} | {:.1} |",
            median(a.clone()),
            worst(&a),
            median(b.clone()),
            worst(&b),
            median(ms)
        );
    }
    println!(
        "\nThe emitter mask (5 rays per pixel, including its BVH build): {:.1} ms (median).",
        median(frames.iter().map(|f| f.mask_ms).collect())
    );
    println!("\nPer frame, error against (a), degrees:\n");
    println!("| frame | truth (a) xy | lamp xy | grey world | shades of grey | white patch | grey world, masked | shades of grey, masked | white patch, masked | eye-centred | render-based |");
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for f in &frames {
        let e: Vec<String> = (0..8)
            .map(|i| format!("{:.2}", angle(f.estimates[i], f.eye_truth)))
            .collect();
        println!(
            "| {} | {} | {} | {} |",
            f.label,
            xy(f.eye_truth),
            f.lamp.map_or("—".into(), xy),
            e.join(" | ")
        );
    }

    // The walkthrough's estimators on the GPU frames.
    println!(
        "\nThe walkthrough's estimators on the GPU renderer's frames ({}×{}, {adapter}), same frames and truth (a); cost: the render's extra time for the part the estimator reads (fastest of {TIMING_REPEATS}; the image-space estimators' own time is in the table above); render without evidence {:.1} ms (median).\n",
        GPU_SIZE.0,
        GPU_SIZE.1,
        median(frames.iter().map(|f| f.gpu_base_ms).collect())
    );
    for (p, r) in &av.0 {
        if let Err(e) = r {
            println!("Not available from the GPU renderer: {} ({e}).\n", p.name());
        }
    }
    println!("| estimator | median (a) | worst (a) | median (b) | worst (b) | extra render cost, ms (median) |");
    println!("|---|---:|---:|---:|---:|---:|");
    let mut error_series = Vec::new();
    for (i, name) in GPU_NAMES.iter().enumerate() {
        let part = GPU_PARTS[i];
        if !av.has(part) {
            println!("| {name} | not available | | | | |");
            continue;
        }
        let a: Vec<f64> = frames
            .iter()
            .filter_map(|f| f.gpu[i].map(|e| angle(e, f.eye_truth)))
            .collect();
        let b: Vec<f64> = frames
            .iter()
            .filter_map(|f| Some(angle(f.gpu[i]?, f.lamp?)))
            .collect();
        let cost = match Part::ALL.iter().position(|&p| p == part) {
            Some(k) => format!(
                "{:.1}",
                median(frames.iter().filter_map(|f| f.gpu_part_ms[k]).collect())
            ),
            None => "0 (the frame)".into(),
        };
        println!(
            "| {name} | {:.2} | {:.2} | {:.2} | {:.2} | {cost} |",
            median(a.clone()),
            worst(&a),
            median(b.clone()),
            worst(&b),
        );
        error_series.push((name.to_string(), a));
    }
    println!("\nPer frame, GPU estimators' error against (a), degrees:\n");
    let shown: Vec<usize> = (0..9).filter(|&i| av.has(GPU_PARTS[i])).collect();
    println!(
        "| frame | {} |",
        shown
            .iter()
            .map(|&i| GPU_NAMES[i])
            .collect::<Vec<_>>()
            .join(" | ")
    );
    println!("|---|{}", "---:|".repeat(shown.len()));
    for f in &frames {
        let e: Vec<String> = shown
            .iter()
            .map(|&i| f.gpu[i].map_or("—".into(), |g| format!("{:.2}", angle(g, f.eye_truth))))
            .collect();
        println!("| {} | {} |", f.label, e.join(" | "));
    }

    // The displayed white over the replays.
    println!(
        "\nThe displayed white in the walkthrough replays ({hz} Hz, every tick of every scenario, GPU frames, the temporal white balance's defaults): |Δxy|/Δt, CIE 1931 xy per second (ticks after a cut left out).\n"
    );
    println!(
        "| estimator | median | 95th percentile | largest | largest per scenario ({}) |",
        SCENARIOS.join(", ")
    );
    println!("|---|---:|---:|---:|---|");
    for (j, (label, est, masked)) in WALKS.iter().enumerate() {
        if est.is_none() {
            continue;
        }
        if !av.has(Part::of_walk(*est, *masked)) {
            println!("| {label} | not available | | | |");
            continue;
        }
        let mut all = Vec::new();
        let mut per = Vec::new();
        for rp in &replays {
            let r = rp.walks[j]
                .as_ref()
                .map(|w| white_rates(w, rp.dt))
                .unwrap_or_default();
            per.push(format!("{:.4}", worst(&r)));
            all.extend(r);
        }
        println!(
            "| {label} | {:.4} | {:.4} | {:.4} | {} |",
            median(all.clone()),
            percentile(all.clone(), 0.95),
            worst(&all),
            per.join(", ")
        );
    }
    println!("\nThe integrated order against the default, eye-cube: relative difference of the cone adaptation luminance per tick.\n");
    println!("| scenario | median | largest |");
    println!("|---|---:|---:|");
    for rp in &replays {
        let name = rp.name;
        match (&rp.walks[9], &rp.integrated) {
            (Some(d), Some(i)) => {
                let rel: Vec<f64> = d
                    .cone
                    .iter()
                    .zip(&i.cone)
                    .map(|(a, b)| (b / a - 1.0).abs())
                    .filter(|v| v.is_finite())
                    .collect();
                println!(
                    "| {name} | {:.2} % | {:.2} % |",
                    100.0 * median(rel.clone()),
                    100.0 * worst(&rel)
                );
            }
            _ => println!("| {name} | not available | |"),
        }
    }

    // The plots and the picture.
    for i in [6, 7] {
        error_series.push((
            format!("path tracer: {}", NAMES[i]),
            frames
                .iter()
                .map(|f| angle(f.estimates[i], f.eye_truth))
                .collect(),
        ));
    }
    let marks: Vec<Marks> = error_series
        .iter()
        .enumerate()
        .map(|(k, (label, a))| Marks {
            label: label.clone(),
            color: COLORS[(k + 1) % COLORS.len()],
            radius: 4,
            points: a
                .iter()
                .enumerate()
                .map(|(i, &e)| (i as f64 + 1.0, e))
                .collect(),
            labels: Vec::new(),
        })
        .collect();
    let mut errors = Plot::new(
        "Recovery angular error per frame against the light reaching the eye",
        "frame (5 scenarios × 4 ticks, in table order)",
        "angular error (degrees)",
    );
    errors.width = 1200;
    errors.height = 640;
    errors.x_range = Some((0.0, frames.len() as f64 + 1.0));
    errors.y_range = Some((
        0.0,
        1.05 * worst(
            &error_series
                .iter()
                .flat_map(|s| s.1.clone())
                .collect::<Vec<_>>(),
        ),
    ));
    errors.marks = marks;
    errors.write_png(&out_dir.join("wb3d_errors.png"))?;
    let rp = replays
        .iter()
        .find(|r| r.name == PICTURE.0)
        .context("the picture's scenario")?;
    let (dt, walks) = (rp.dt, &rp.walks);
    let series: Vec<Series> = WALKS
        .iter()
        .enumerate()
        .filter_map(|(j, (label, est, _))| {
            let w = walks[j].as_ref()?;
            est.as_ref()?;
            Some(Series {
                label: label.to_string(),
                color: COLORS[j % COLORS.len()],
                dashed: label.contains("masked"),
                points: w
                    .white
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (k as f64 * dt, p[0]))
                    .collect(),
            })
        })
        .collect();
    let mut white = Plot::new(
        &format!("Displayed white, {} walkthrough, per estimator", PICTURE.0),
        "time (s)",
        "adapted white x (CIE 1931)",
    );
    white.width = 1200;
    white.height = 640;
    white.series = series;
    white.write_png(&out_dir.join("wb3d_white.png"))?;
    let picture = picture.context("the picture's scenario")?;
    let panels: Vec<(&str, &[[u8; 3]])> = PANELS
        .iter()
        .filter_map(|&(j, label)| Some((label, picture[j].as_deref()?)))
        .collect();
    let pic = side_by_side(&panels, GPU_SIZE.0, GPU_SIZE.1)?.png()?;
    eyelight_hdr::write_atomic(&out_dir.join("wb3d_side_by_side.png"), &pic)?;
    println!(
        "\nWritten: {} (angular error per frame), {} (the {} walkthrough's displayed white), {} ({} panels at {:.0} % of the {} walkthrough).",
        out_dir.join("wb3d_errors.png").display(),
        out_dir.join("wb3d_white.png").display(),
        PICTURE.0,
        out_dir.join("wb3d_side_by_side.png").display(),
        panels.len(),
        100.0 * PICTURE.1,
        PICTURE.0
    );
    println!(
        "\nBit-identical on one thread (first frame's estimates and truth): {}; GPU frame from a fresh renderer: {}; a replay run twice: {}",
        if identical { "yes" } else { "NO" },
        if gpu_identical { "yes" } else { "NO" },
        if replay_identical { "yes" } else { "NO" }
    );
    if !(identical && gpu_identical && replay_identical) {
        bail!("the estimates differ between runs");
    }
    Ok(())
}
