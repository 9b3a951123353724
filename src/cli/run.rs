//! `eyelight run [SCENARIO] [--out DIR] [--ticks N] [--every K] [--size WxH]
//! [--renderer gpu|flat] [--visual cpu|gpu] [--snapshot-at N] [--resume SNAPSHOT]`:
//! a scripted walkthrough through the world (`crate::world`), rendered on
//! the GPU (or by the flat test renderer) and seen by the adapting eye,
//! whose visual system runs on the GPU renderer's device (`--visual gpu`,
//! the default there when the scenario's stages run on the GPU) or on the
//! CPU from the frame read back (`--visual cpu`, the specification).
//!
//! Writes, every file atomically, into DIR (default `out/run`; on resume
//! the snapshot's folder):
//! - `frame_NNNNN.png` (display frame, 8-bit sRGB) and `frame_NNNNN.exr`
//!   (the HDR frame, linear Rec.709 in cd/m²) for every K-th tick and the
//!   last, by a writer thread so that output never stalls a tick;
//! - `stats.csv`, one row per tick of deterministic columns only (see
//!   [`STATS_HEADER`]): the same bytes on every run and across a resume;
//! - `timings.csv`, one row per tick of the stages' wall times (see
//!   [`TIMINGS_HEADER`]), which differ from run to run;
//! - `contact.png`, up to 12 display frames evenly spread over the run, each
//!   labelled with its time;
//! - `adaptation.png`, the stimulus and the adaptation state over time
//!   (the scenario's cuts and light switches marked), `white.png` (the
//!   displayed white and the estimate), `clipped.png` (the clipped and
//!   crushed fractions) and `frame_times.png` (the stages' wall times per
//!   tick), each with its SVG beside it (`crate::report::run`);
//! - `report.html`, last: the page that ties them together (the scenario,
//!   the preview, the contact sheet, the plots, a table of the run, links to
//!   the frames and the tables; self-contained, no script);
//! - `preview.png`, an animated PNG of the display frames at 10 frames per
//!   second and at most 160 pixels wide (`crate::preview`);
//! - `lpv_auto.txt` for a scenario with `gi: Auto`: the budget and the
//!   configuration chosen from the scene's measured front, and why
//!   (`crate::lpv_auto`; also printed at the start). A resumed run chooses
//!   again from the front as it is then;
//! - with `--snapshot-at N`, `snapshot_NNNNN.eyesnap` after tick N: the
//!   world's state, the run's settings and every output's accumulated
//!   state (`crate::world::snapshot`). `--resume` continues from it, and the
//!   resumed run writes the same bytes as the uninterrupted one (frames
//!   after N, `stats.csv`, `contact.png`, `adaptation.png`, `preview.png`;
//!   not the wall times' `timings.csv`, `frame_times.*` and `report.html`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::Instant;

use anyhow::{bail, Context};
use clap::Args;

use super::render::parse_size;
use crate::preview::Preview;
use crate::renderer::{scenario_gi, GpuRenderer, Renderer};
use crate::world::digest::Fnv1a64;
use crate::world::flat::FlatRenderer;
use crate::world::snapshot::{self, Dec, Enc};
use crate::world::{self, visual, Walkthrough};
use eyelight_hdr::{write_atomic, write_image, Calibration, HdrImage, WriteOptions};

/// The default walkthrough: up out of a lantern-lit crypt into a sunlit
/// cloister and back down (see `docs/walkthrough.md`).
pub const DEFAULT_SCENARIO: &str = "assets/scenarios/cloister.ron";

/// The columns of `stats.csv`, all deterministic: tick, time (s, exact from
/// ns), whether the tick follows a cut, the HDR frame's photopic and
/// scotopic log-averages and 1/50/99 % luminance percentiles (cd/m²; of
/// the white-balanced frame in the scenario's `integrated` order), its
/// adapting luminance (the eye's photopic stimulus: the log-average over the
/// pixels at or above the threshold of visibility, cd/m²), the adaptation
/// luminances (cone cd/m², rod scotopic cd/m²) and the state's detection
/// threshold (cd/m²), the white estimate and the displayed adapted white
/// (CIE x, y), the display frame's `clipped` and `crushed` fractions
/// (`crate::world::visual::extremes`: every channel ≥ 254; every channel ≤ 1
/// where the HDR pixel is at or above the threshold), what the tick
/// skipped (`-` for nothing, else `;`-separated: `white_balance` when the
/// scenario has no estimator, `shadows:N` for N lights the shadow budget
/// left unshadowed, `rsm:N` for N lights the RSM budget left without
/// indirect light, `lpv` when injection and propagation were skipped because
/// nothing they read changed — an exact skip —, `empty_cascades:N` for N
/// cascades not propagated because nothing was injected into them), and the
/// simulation and world digests (hex, see
/// `crate::world::digest`), and the VPLs in the light propagation volumes
/// the frame looked up (0 without indirect light; a frame whose lights'
/// VPLs all fell outside the cascades also gets a warning on stderr, once
/// per run). Wall times are in `timings.csv`.
pub const STATS_HEADER: &str = "tick,time_s,cut,log_average_cd_m2,scotopic_log_average,p01_cd_m2,p50_cd_m2,p99_cd_m2,adapting_cd_m2,cone_cd_m2,rod_scotopic_cd_m2,threshold_cd_m2,estimate_x,estimate_y,white_x,white_y,clipped,crushed,skipped,sim_digest,world_digest,vpls";

/// The columns of `timings.csv`: tick and the render, measure and display
/// wall times of this process (ms; a resumed run keeps the rows of the run
/// it resumes), then the GPU renderer's time per stage from timestamp
/// queries (ms, `eyelight_gpu::PassTimes`; empty without timestamps or for
/// the flat renderer; 0 for a stage the frame skipped).
pub const TIMINGS_HEADER: &str = "tick,render_ms,measure_ms,display_ms,gpu_direct_ms,gpu_rsm_ms,gpu_injection_ms,gpu_propagation_ms,gpu_lookup_ms";

/// Frames on the contact sheet at most.
const SHEET_FRAMES: u64 = 12;

/// The tag that opens the payload of `eyelight run`'s snapshots.
const SNAPSHOT_TAG: &str = "eyelight run";

/// Which renderer makes the HDR frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RendererKind {
    /// The GPU renderer (wgpu; lavapipe without a GPU).
    Gpu,
    /// The analytic flat test renderer (`crate::world::flat`): no GPU, a
    /// grey Lambertian surface lit by every light; for replays and tests.
    Flat,
}

/// Where the eye's visual system runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum VisualKind {
    /// On the CPU from the frame read back: the specification.
    Cpu,
    /// On the GPU renderer's device from its frame buffer
    /// (`eyelight-gpu-visual`, the same observer): only the display frame
    /// and a few numbers come back, the HDR frame only when written.
    Gpu,
}

#[derive(Debug, Args)]
#[command(
    after_help = "stats.csv holds only deterministic columns (the same bytes on every run of \
the same settings, and across --snapshot-at/--resume); the stages' wall times go to timings.csv. \
--resume takes the scenario, --ticks, --every, --size and --renderer from the snapshot."
)]
pub struct RunArgs {
    /// The scenario (RON) [default: assets/scenarios/cloister.ron]. With
    /// --resume: the snapshot's (given, it must be the same file, unchanged).
    pub scenario: Option<PathBuf>,
    /// Output directory, created if missing [default: out/run; with
    /// --resume, the snapshot's folder].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only the first N ticks (default: the whole scenario).
    #[arg(long, conflicts_with = "resume")]
    pub ticks: Option<u64>,
    /// Write every K-th frame (and the last) [default: 30].
    #[arg(long, conflicts_with = "resume")]
    pub every: Option<u64>,
    /// Frame size in pixels, WIDTHxHEIGHT (replaces the scenario's
    /// resolution; the camera's aspect follows it) [default: the scenario's
    /// resolution].
    #[arg(long, value_parser = parse_size, conflicts_with = "resume")]
    pub size: Option<(u32, u32)>,
    /// The renderer [default: gpu].
    #[arg(long, value_enum, conflicts_with = "resume")]
    pub renderer: Option<RendererKind>,
    /// Where the visual system (metering, adaptation and white-balance
    /// steps, tone mapping) runs [default: gpu with the GPU renderer when
    /// the scenario's stages run there, else cpu].
    #[arg(long, value_enum, conflicts_with = "resume")]
    pub visual: Option<VisualKind>,
    /// After tick N, write snapshot_NNNNN.eyesnap (the world, the settings
    /// and the outputs so far) into the output directory; the run goes on.
    #[arg(long, value_name = "N")]
    pub snapshot_at: Option<u64>,
    /// Continue the run a snapshot was taken of, from the tick after it;
    /// the result equals the uninterrupted run's, byte for byte.
    #[arg(long, value_name = "SNAPSHOT")]
    pub resume: Option<PathBuf>,
}

/// The settings of a run, as a snapshot carries them.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Plan {
    scenario: PathBuf,
    /// FNV-1a 64 of the scenario's and the scene's file bytes.
    scenario_digest: u64,
    scene_digest: u64,
    ticks: u64,
    every: u64,
    width: u32,
    height: u32,
    renderer: RendererKind,
    visual: VisualKind,
}

impl Plan {
    fn save(&self, e: &mut Enc) {
        e.str(&self.scenario.to_string_lossy())
            .u64(self.scenario_digest)
            .u64(self.scene_digest)
            .u64(self.ticks)
            .u64(self.every)
            .u64(self.width as u64)
            .u64(self.height as u64)
            .u8(match self.renderer {
                RendererKind::Gpu => 0,
                RendererKind::Flat => 1,
            })
            .u8(match self.visual {
                VisualKind::Cpu => 0,
                VisualKind::Gpu => 1,
            });
    }

    fn restore(d: &mut Dec) -> anyhow::Result<Plan> {
        let scenario = PathBuf::from(d.str("scenario")?);
        let scenario_digest = d.u64("scenario digest")?;
        let scene_digest = d.u64("scene digest")?;
        let ticks = d.u64("ticks")?;
        let every = d.u64("--every")?;
        let size = |v: u64| u32::try_from(v).ok().filter(|v| (1..=16384).contains(v));
        let (w, h) = (d.u64("width")?, d.u64("height")?);
        let (Some(width), Some(height)) = (size(w), size(h)) else {
            bail!("its frame size {w}×{h} is not 1 to 16384 pixels");
        };
        let renderer = match d.u8("renderer")? {
            0 => RendererKind::Gpu,
            1 => RendererKind::Flat,
            r => bail!("its renderer is {r}"),
        };
        let visual = match d.u8("visual system")? {
            0 => VisualKind::Cpu,
            1 => VisualKind::Gpu,
            v => bail!("its visual system is {v}"),
        };
        if every == 0 || ticks == 0 {
            bail!("its plan has --every {every}, {ticks} ticks");
        }
        Ok(Plan {
            scenario,
            scenario_digest,
            scene_digest,
            ticks,
            every,
            width,
            height,
            renderer,
            visual,
        })
    }
}

/// FNV-1a 64 of a file's bytes.
fn file_digest(path: &Path) -> anyhow::Result<u64> {
    let bytes =
        std::fs::read(path).with_context(|| format!("{}: cannot read it", path.display()))?;
    Ok(Fnv1a64::default().bytes(&bytes).finish())
}

/// What the run accumulates for the outputs it writes at its end.
struct Outputs {
    /// The rows of `stats.csv` and `timings.csv` so far (no header).
    stats: String,
    timings: String,
    /// The contact sheet's frames so far: time (ns) and display pixels.
    sheet: Vec<(u64, Vec<[u8; 3]>)>,
    plot: Vec<visual::PlotSample>,
    preview: Preview,
}

impl Outputs {
    fn save(&self, e: &mut Enc) {
        e.str(&self.stats).str(&self.timings);
        e.u64(self.sheet.len() as u64);
        for (t, px) in &self.sheet {
            e.u64(*t);
            let flat: Vec<u8> = px.iter().flatten().copied().collect();
            e.bytes(&flat);
        }
        e.u64(self.plot.len() as u64);
        for p in &self.plot {
            p.save(e);
        }
        self.preview.save(e);
    }

    fn restore(&mut self, d: &mut Dec, pixels: usize) -> anyhow::Result<()> {
        self.stats = d.str("stats rows")?.to_owned();
        self.timings = d.str("timings rows")?.to_owned();
        let n = d.count(16, "contact-sheet frames")?;
        self.sheet.clear();
        for _ in 0..n {
            let t = d.u64("contact-sheet time")?;
            let b = d.bytes("contact-sheet frame")?;
            if b.len() != pixels * 3 {
                bail!(
                    "its contact-sheet frame has {} bytes, not {}",
                    b.len(),
                    pixels * 3
                );
            }
            self.sheet
                .push((t, b.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()));
        }
        let n = d.count(80, "plot samples")?;
        self.plot = (0..n)
            .map(|_| visual::PlotSample::restore(d))
            .collect::<anyhow::Result<_>>()?;
        self.preview.restore(d)
    }
}

/// A frame for the writer thread.
struct FrameJob {
    tick: u64,
    width: u32,
    height: u32,
    display: Vec<[u8; 3]>,
    hdr: Vec<[f32; 3]>,
}

fn png_of(width: u32, height: u32, pixels: &[[u8; 3]]) -> anyhow::Result<Vec<u8>> {
    crate::plot::png_rgb8(width, height, pixels.as_flattened())
}

fn write_frame(out: &Path, job: &FrameJob) -> anyhow::Result<()> {
    let name = format!("frame_{:05}", job.tick);
    let png = png_of(job.width, job.height, &job.display)?;
    write_atomic(&out.join(format!("{name}.png")), &png)?;
    let mut img = HdrImage::from_pixels(job.width, job.height, job.hdr.clone());
    img.calibration = Calibration::Absolute;
    write_image(
        &out.join(format!("{name}.exr")),
        &img,
        WriteOptions::default(),
    )?;
    Ok(())
}

fn time_s(t_ns: u64) -> String {
    format!("{}.{:09}", t_ns / 1_000_000_000, t_ns % 1_000_000_000)
}

/// The ticks shown on the contact sheet: `SHEET_FRAMES` evenly spread over
/// `0..ticks` (all when fewer), first and last included.
pub fn sheet_ticks(ticks: u64) -> Vec<u64> {
    if ticks <= SHEET_FRAMES {
        return (0..ticks).collect();
    }
    (0..SHEET_FRAMES)
        .map(|i| i * (ticks - 1) / (SHEET_FRAMES - 1))
        .collect()
}

/// A sheet of frames in 4 columns, each with its time below it.
fn contact_sheet(
    w: u32,
    h: u32,
    frames: &[(u64, Vec<[u8; 3]>)],
) -> anyhow::Result<crate::tiles::Tiled> {
    let layout = crate::tiles::Layout {
        width: w,
        height: h,
        scale: 1,
        columns: 4,
        gap: 6,
        caption: 20,
        caption_above: false,
        background: [24, 24, 24],
        ink: [220, 220, 220],
    };
    let tiles: Vec<(String, &[[u8; 3]])> = frames
        .iter()
        .map(|(t_ns, px)| (format!("{:.2} s", *t_ns as f64 * 1e-9), &px[..]))
        .collect();
    crate::tiles::tile(&layout, &tiles)
}

/// The snapshot's payload: its tag, the plan, the world, the outputs.
fn snapshot_payload(plan: &Plan, walk: &mut Walkthrough, outputs: &Outputs) -> Vec<u8> {
    let mut e = Enc::default();
    e.str(SNAPSHOT_TAG);
    plan.save(&mut e);
    walk.save_state(&mut e);
    outputs.save(&mut e);
    e.0
}

/// A fresh run's plan from the command line.
/// `gpu_unsupported`: why the scenario's visual stages cannot run on the
/// GPU (`None`: they can; `crate::world::visual::Eye::gpu_unsupported`).
fn fresh_plan(
    args: &RunArgs,
    scenario_file: &Path,
    scenario_ticks: u64,
    resolution: eyelight_scene::scenario::Resolution,
    gpu_unsupported: Option<String>,
) -> anyhow::Result<Plan> {
    let every = args.every.unwrap_or(30);
    if every == 0 {
        bail!("--every 0: write every K-th frame with K ≥ 1");
    }
    let ticks = match args.ticks {
        None => scenario_ticks,
        Some(0) => bail!("--ticks 0: run at least one tick"),
        Some(n) if n > scenario_ticks => bail!(
            "--ticks {n}: {} has {scenario_ticks} ticks",
            scenario_file.display()
        ),
        Some(n) => n,
    };
    // The scenario's resolution unless --size replaces it.
    let (width, height) = args.size.unwrap_or((resolution.width, resolution.height));
    let renderer = args.renderer.unwrap_or(RendererKind::Gpu);
    let visual = match (args.visual, renderer, gpu_unsupported) {
        (Some(VisualKind::Gpu), RendererKind::Flat, _) => {
            bail!("--visual gpu needs the GPU renderer (--renderer gpu)")
        }
        (Some(VisualKind::Gpu), _, Some(why)) => {
            bail!("--visual gpu: {}: {why}", scenario_file.display())
        }
        (Some(v), ..) => v,
        (None, RendererKind::Gpu, None) => VisualKind::Gpu,
        (None, ..) => VisualKind::Cpu,
    };
    Ok(Plan {
        scenario: scenario_file.to_path_buf(),
        scenario_digest: 0,
        scene_digest: 0,
        ticks,
        every,
        width,
        height,
        renderer,
        visual,
    })
}

pub fn run(args: &RunArgs) -> anyhow::Result<ExitCode> {
    // The payload of the snapshot to resume, and its plan.
    let resumed = match &args.resume {
        Some(snap) => {
            let payload = snapshot::read(snap)?;
            let mut d = Dec::new(&payload);
            let tag = d
                .str("tag")
                .map_err(|e| anyhow::anyhow!("{}: {e:#}", snap.display()))?;
            if tag != SNAPSHOT_TAG {
                bail!(
                    "{}: a snapshot of '{tag}', not of eyelight run",
                    snap.display()
                );
            }
            let plan =
                Plan::restore(&mut d).map_err(|e| anyhow::anyhow!("{}: {e:#}", snap.display()))?;
            let rest = d.rest_len();
            Some((snap.clone(), plan, payload.len() - rest, payload))
        }
        None => None,
    };
    let scenario_file = match (&args.scenario, &resumed) {
        (Some(s), _) => s.clone(),
        (None, Some((_, plan, _, _))) => plan.scenario.clone(),
        (None, None) => PathBuf::from(DEFAULT_SCENARIO),
    };
    let (mut scenario, scene) = world::load(&scenario_file)?;
    if !scenario.description.is_empty() {
        println!("{}: {}", scenario_file.display(), scenario.description);
    }
    // `gi: Auto`: the scene's measured front decides the renderer settings.
    let auto = crate::lpv_auto::resolve_scenario(&scenario_file, &mut scenario)?;
    if let Some(c) = &auto {
        println!("{}", c.explain());
    }
    let scenario_digest = file_digest(&scenario_file)?;
    let scene_digest = file_digest(&scenario.scene_path(&scenario_file))?;
    let plan = match &resumed {
        Some((snap, plan, _, _)) => {
            if plan.scenario_digest != scenario_digest || plan.scene_digest != scene_digest {
                bail!(
                    "{}: made from {} and its scene as they were then, not from {} as it is now",
                    snap.display(),
                    plan.scenario.display(),
                    scenario_file.display()
                );
            }
            if plan.ticks > scenario.ticks() {
                bail!(
                    "{}: a run of {} ticks; {} has {}",
                    snap.display(),
                    plan.ticks,
                    scenario_file.display(),
                    scenario.ticks()
                );
            }
            Plan {
                scenario: scenario_file.clone(),
                ..plan.clone()
            }
        }
        None => Plan {
            scenario_digest,
            scene_digest,
            ..fresh_plan(
                args,
                &scenario_file,
                scenario.ticks(),
                scenario.resolution,
                world::gpu_unsupported(&scenario)?,
            )?
        },
    };
    // A snapshot names its scenario for a later run from anywhere.
    let plan = Plan {
        scenario: std::fs::canonicalize(&plan.scenario).unwrap_or(plan.scenario.clone()),
        ..plan
    };
    let (w, h) = (plan.width, plan.height);
    let ticks = plan.ticks;
    scenario.resolution.width = w;
    scenario.resolution.height = h;
    let out_dir = match (&args.out, &resumed) {
        (Some(o), _) => o.clone(),
        (None, Some((snap, ..))) => snap
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or(PathBuf::from("."), Path::to_path_buf),
        (None, None) => PathBuf::from("out/run"),
    };
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("{}: cannot create the directory", out_dir.display()))?;
    let auto_report = match &auto {
        Some(c) => {
            let path = out_dir.join("lpv_auto.txt");
            write_atomic(&path, format!("{}\n", c.explain()).as_bytes())?;
            format!(
                "\n  {} (gi: Auto, the budget and the choice)",
                path.display()
            )
        }
        None => String::new(),
    };
    let started = Instant::now();
    let mut gi_text = None;
    let (renderer, adapter): (Box<dyn Renderer>, String) = match plan.renderer {
        RendererKind::Gpu => {
            let gi = scenario_gi(&scenario, &scene)?;
            gi_text = gi
                .as_ref()
                .map(|g| format!("{:?}; {:?}", g.config, g.propagation));
            if let Some(g) = &gi {
                g.config
                    .validate()
                    .and(g.propagation.validate())
                    .with_context(|| format!("{}: stages.renderer", scenario_file.display()))?;
            }
            let r = GpuRenderer::with_gi(&scene, w, h, gi).with_context(|| {
                format!("{}: cannot set up the renderer", scenario_file.display())
            })?;
            let name = r.adapter().to_string();
            (Box::new(r), name)
        }
        RendererKind::Flat => (
            Box::new(FlatRenderer {
                width: w,
                height: h,
            }),
            "the flat test renderer".to_owned(),
        ),
    };
    let step_ns = scenario.clock().step_ns;
    let report_scenario = scenario.clone();
    let path = match plan.visual {
        VisualKind::Cpu => visual::VisualPath::Cpu,
        VisualKind::Gpu => visual::VisualPath::Gpu,
    };
    let mut walk = Walkthrough::with_visual(scenario, scene, renderer, path)
        .with_context(|| format!("{}: the visual system", scenario_file.display()))?;
    let mut outputs = Outputs {
        stats: String::new(),
        timings: String::new(),
        sheet: Vec::new(),
        plot: Vec::with_capacity(ticks as usize),
        preview: Preview::new(w, h, step_ns),
    };
    let first = match &resumed {
        Some((snap, _, at, payload)) => {
            let mut d = Dec::new(&payload[*at..]);
            walk.restore_state(&mut d)
                .and_then(|_| outputs.restore(&mut d, (w as usize) * (h as usize)))
                .and_then(|_| d.finish())
                .map_err(|e| anyhow::anyhow!("{}: {e:#}", snap.display()))?;
            let r = walk.world.resource::<world::clock::SimClock>();
            if !r.started || r.tick + 1 >= ticks {
                bail!(
                    "{}: taken after tick {} of a run of {ticks} ticks: nothing is left to run",
                    snap.display(),
                    r.tick
                );
            }
            r.tick + 1
        }
        None => 0,
    };
    if let Some(n) = args.snapshot_at {
        if n < first || n + 1 >= ticks {
            bail!(
                "--snapshot-at {n}: snapshot a tick from {first} to {} (the run has {ticks} ticks; the last needs no snapshot)",
                ticks.saturating_sub(2)
            );
        }
    }

    // Frames go to a writer thread; a bounded queue keeps memory bounded.
    let (tx, rx) = mpsc::sync_channel::<FrameJob>(8);
    let writer_dir = out_dir.clone();
    let writer = std::thread::spawn(move || -> anyhow::Result<u64> {
        let mut n = 0;
        for job in rx {
            write_frame(&writer_dir, &job)?;
            n += 1;
        }
        Ok(n)
    });

    let sheet_at = sheet_ticks(ticks);
    let mut last = None;
    let mut snapshot_file = None;
    // On a terminal only (indicatif draws nothing when stderr is not one).
    let bar = indicatif::ProgressBar::new(ticks);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} ticks, {elapsed} (eta {eta})",
        )
        .context("the progress bar's template")?,
    );
    bar.set_position(first);
    let mut warned_vpls = false;
    for tick in first..ticks {
        // The HDR frame comes back to the CPU only for a tick that writes it
        // (the CPU visual system reads every frame).
        walk.set_read_back(tick.is_multiple_of(plan.every) || tick + 1 == ticks);
        let r = walk.step()?;
        bar.inc(1);
        let m = &r.measurement;
        let tm = &r.timings;
        let mut skipped = Vec::new();
        if !walk.eye().balances() {
            skipped.push("white_balance".to_owned());
        }
        if let Some(f) = walk.rendered() {
            let r = &f.report;
            if r.unshadowed > 0 {
                skipped.push(format!("shadows:{}", r.unshadowed));
            }
            if r.without_rsm > 0 {
                skipped.push(format!("rsm:{}", r.without_rsm));
            }
            if r.lpv_skips > 0 {
                skipped.push("lpv".to_owned());
            }
            if r.lpv_empty_cascades > 0 {
                skipped.push(format!("empty_cascades:{}", r.lpv_empty_cascades));
            }
        }
        let skipped = if skipped.is_empty() {
            "-".to_owned()
        } else {
            skipped.join(";")
        };
        let d = walk.displayed();
        let x = walk.eye().extremes().unwrap_or_else(|| {
            visual::extremes(
                &d.pixels,
                walk.rendered().map_or(&[][..], |f| &f.pixels[..]),
                r.eye.threshold,
            )
        });
        let _ = writeln!(
            outputs.stats,
            "{},{},{},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e},{:.9e},{:.9e},{:.9e},{:.6e},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{:016x},{:016x},{}",
            r.tick,
            time_s(r.t_ns),
            r.cut as u8,
            m.log_average,
            m.scotopic,
            m.p01,
            m.p50,
            m.p99,
            m.adapting,
            r.eye.cone,
            r.eye.rod,
            r.eye.threshold,
            m.white_estimate[0],
            m.white_estimate[1],
            r.eye.white[0],
            r.eye.white[1],
            x.clipped,
            x.crushed,
            skipped,
            r.digests.simulation,
            r.digests.world,
            walk.rendered().map_or(0, |f| f.report.vpls),
        );
        if let Some(w) = walk
            .rendered()
            .and_then(|f| crate::renderer::vpl_warning(&f.report))
        {
            if !std::mem::replace(&mut warned_vpls, true) {
                eprintln!("warning: tick {}: {w}", r.tick);
            }
        }
        let gpu = walk
            .rendered()
            .map(|f| f.report.gpu)
            .filter(|g| g.measured)
            .map_or_else(
                || ",,,,".to_owned(),
                |g| {
                    let ms: Vec<String> = g
                        .stages_ms()
                        .iter()
                        .map(|(_, v)| format!("{v:.3}"))
                        .collect();
                    ms.join(",")
                },
            );
        let _ = writeln!(
            outputs.timings,
            "{},{:.3},{:.3},{:.3},{gpu}",
            r.tick,
            tm.render_s * 1e3,
            tm.measure_s * 1e3,
            tm.display_s * 1e3,
        );
        if let Some(p) = walk.eye().plot_sample(r.t_ns, m) {
            outputs.plot.push(p);
        }
        let d = walk.displayed();
        if sheet_at.contains(&r.tick) {
            outputs.sheet.push((r.t_ns, d.pixels.clone()));
        }
        outputs.preview.offer(r.tick, d.width, &d.pixels);
        if r.tick.is_multiple_of(plan.every) || r.tick + 1 == ticks {
            let hdr = walk
                .rendered()
                .map(|f| f.pixels.clone())
                .unwrap_or_default();
            let job = FrameJob {
                tick: r.tick,
                width: d.width,
                height: d.height,
                display: d.pixels.clone(),
                hdr,
            };
            if tx.send(job).is_err() {
                break; // the writer failed: its error is reported below
            }
        }
        if args.snapshot_at == Some(r.tick) {
            let path = out_dir.join(format!("snapshot_{:05}.eyesnap", r.tick));
            snapshot::write(&path, &snapshot_payload(&plan, &mut walk, &outputs))?;
            snapshot_file = Some(path);
        }
        last = Some(r);
    }
    bar.finish_and_clear();
    drop(tx);
    let written = writer
        .join()
        .map_err(|_| anyhow::anyhow!("the frame writer panicked"))??;
    let last = last.context("no tick ran")?;
    let stats = out_dir.join("stats.csv");
    write_atomic(
        &stats,
        format!("{STATS_HEADER}\n{}", outputs.stats).as_bytes(),
    )?;
    let timings = out_dir.join("timings.csv");
    write_atomic(
        &timings,
        format!("{TIMINGS_HEADER}\n{}", outputs.timings).as_bytes(),
    )?;
    let contact = out_dir.join("contact.png");
    write_atomic(&contact, &contact_sheet(w, h, &outputs.sheet)?.png()?)?;
    let adaptation = out_dir.join("adaptation.png");
    let preview = out_dir.join("preview.png");
    let p = &outputs.preview;
    if let Some(bytes) = p.apng()? {
        write_atomic(&preview, &bytes)?;
    }
    // The plots (adaptation.png among them) and the page, last.
    let report = crate::report::run::write(&crate::report::run::RunReport {
        out_dir: &out_dir,
        scenario_file: &scenario_file,
        scenario: &report_scenario,
        ticks,
        every: plan.every,
        width: w,
        height: h,
        step_ns,
        renderer: match plan.renderer {
            RendererKind::Gpu => "gpu",
            RendererKind::Flat => "flat",
        },
        adapter: &adapter,
        gi: gi_text,
        last_t_ns: last.t_ns,
        sim_digest: last.digests.simulation,
        world_digest: last.digests.world,
        wall_s: started.elapsed().as_secs_f64(),
        resumed: resumed.as_ref().map(|(snap, ..)| (first, snap.clone())),
        stats_csv: &format!("{STATS_HEADER}\n{}", outputs.stats),
        timings_csv: &format!("{TIMINGS_HEADER}\n{}", outputs.timings),
        samples: &outputs.plot,
    })?;
    let resumed_note = match &resumed {
        Some((snap, ..)) => format!(" (resumed at tick {first} from {})", snap.display()),
        None => String::new(),
    };
    let snapshot_note = match &snapshot_file {
        Some(f) => format!(
            "\n  {} (snapshot after tick {})",
            f.display(),
            args.snapshot_at.unwrap_or(0)
        ),
        None => String::new(),
    };
    println!(
        "{}: {ticks} ticks ({} s) at {w}×{h} on {adapter}, visual system on the {} in {:.1} s{resumed_note}\n  {written} frames: frame_NNNNN.png (display, sRGB) and frame_NNNNN.exr (HDR, cd/m²), every {} ticks and the last\n  {} (deterministic per-tick rows)\n  {} (wall times)\n  {}\n  {} (with white, clipped and frame_times: PNG and SVG)\n  {} (animated PNG, {} frames of {}×{} at {} ms){snapshot_note}{auto_report}\n  {} (the report)\n  final digests: simulation {:016x}, world {:016x}",
        out_dir.display(),
        time_s(last.t_ns),
        match plan.visual {
            VisualKind::Cpu => "CPU",
            VisualKind::Gpu => "GPU",
        },
        started.elapsed().as_secs_f64(),
        plan.every,
        stats.display(),
        timings.display(),
        contact.display(),
        adaptation.display(),
        preview.display(),
        p.frames.len(),
        p.width,
        p.height,
        p.delay_ms,
        report.display(),
        last.digests.simulation,
        last.digests.world,
    );
    Ok(ExitCode::SUCCESS)
}
