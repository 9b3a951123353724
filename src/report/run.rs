//! The plots and `report.html` of an `eyelight run` folder.
//!
//! Plots, each a PNG and an SVG (`crate::plot`), from the run's own rows
//! (`stats.csv`, `timings.csv`) and its adaptation samples:
//! - `adaptation`: stimulus, cone and rod adaptation and threshold (cd/m²,
//!   log axis) against time, the scenario's cuts and light switches marked;
//! - `white`: the displayed adapted white and the estimate (CIE 1931 x, y);
//! - `clipped`: the display frame's clipped and crushed pixels, %;
//! - `frame_times`: the render, measure and display wall times per tick,
//!   ms (log axis where they span more than a decade and a half).

use std::path::{Path, PathBuf};

use eyelight_scene::scenario::lights::Switch;
use eyelight_scene::scenario::Scenario;

use super::{csv_columns, esc, median, Page};
use crate::plot::{self, Plot, Rules, Scale, Series};
use crate::world::visual::PlotSample;

/// What the report says of a run.
pub struct RunReport<'a> {
    pub out_dir: &'a Path,
    pub scenario_file: &'a Path,
    pub scenario: &'a Scenario,
    pub ticks: u64,
    pub every: u64,
    pub width: u32,
    pub height: u32,
    pub step_ns: u64,
    /// `gpu` or `flat`, and the adapter (or "the flat test renderer").
    pub renderer: &'a str,
    pub adapter: &'a str,
    /// The fitted GI settings, as text (None: no indirect light).
    pub gi: Option<String>,
    /// Simulated time of the last tick, ns, and its digests.
    pub last_t_ns: u64,
    pub sim_digest: u64,
    pub world_digest: u64,
    /// This process's wall time, s.
    pub wall_s: f64,
    /// The tick resumed at and the snapshot, for a resumed run.
    pub resumed: Option<(u64, PathBuf)>,
    /// `stats.csv` and `timings.csv`, header included.
    pub stats_csv: &'a str,
    pub timings_csv: &'a str,
    pub samples: &'a [PlotSample],
}

/// The time axis of a run ending at `end_ns`: its unit in ns and label
/// (minutes beyond 10 min, seconds below, as `plot::samples_plot`).
fn time_unit(end_ns: u64) -> (f64, &'static str) {
    if end_ns > 600_000_000_000 {
        (60e9, "time (min)")
    } else {
        (1e9, "time (s)")
    }
}

/// The scenario's cuts and light switches as rules, in `unit` ns.
fn events(scenario: &Scenario, unit: f64) -> Vec<Rules> {
    let cuts: Vec<f64> = scenario
        .cuts
        .times()
        .iter()
        .map(|t| t.0 as f64 / unit)
        .collect();
    let (mut on, mut off) = (Vec::new(), Vec::new());
    for l in &scenario.lights {
        for s in l.events.list() {
            match s {
                Switch::On(t) => on.push(t.0 as f64 / unit),
                Switch::Off(t) => off.push(t.0 as f64 / unit),
            }
        }
    }
    vec![
        Rules {
            label: "camera cut".into(),
            color: plot::style::CUT,
            xs: cuts,
        },
        Rules {
            label: "a light switched on".into(),
            color: plot::style::EVENT,
            xs: on,
        },
        Rules {
            label: "a light switched off".into(),
            color: plot::style::PALETTE[7],
            xs: off,
        },
    ]
}

/// The run's plots, by file stem, with a caption each.
pub fn plots(r: &RunReport) -> Vec<(&'static str, Plot, String)> {
    let name = r
        .scenario_file
        .file_name()
        .map_or(String::new(), |s| s.to_string_lossy().into_owned());
    let (unit, t_label) = time_unit(r.last_t_ns);
    let rules = events(r.scenario, unit);
    let mut out = Vec::new();

    let mut a = adaptation_plot(&format!("eyelight run {name}"), r.samples, r.step_ns);
    a.rules = rules.clone();
    out.push((
        "adaptation",
        a,
        "The eye's stimulus (the frame's adapting luminance) and its state: cone and rod \
         adaptation luminances and the detection threshold, cd/m² on a log axis."
            .to_owned(),
    ));

    let s = csv_columns(
        r.stats_csv,
        &[
            "time_s",
            "white_x",
            "white_y",
            "estimate_x",
            "estimate_y",
            "clipped",
            "crushed",
        ],
    );
    let t: Vec<f64> = s[0].iter().map(|v| v * 1e9 / unit).collect();
    let line = |label: &str, color, dashed, ys: &[f64], k: f64| Series {
        label: label.into(),
        color,
        dashed,
        points: t.iter().zip(ys).map(|(&x, &y)| (x, y * k)).collect(),
    };
    let pal = plot::style::PALETTE;
    let mut w = Plot::new(
        &format!("{name}: white over time"),
        t_label,
        "CIE 1931 chromaticity",
    );
    w.series = vec![
        line("displayed white x", pal[3], false, &s[1], 1.0),
        line("displayed white y", pal[4], false, &s[2], 1.0),
        line("estimate x", pal[0], true, &s[3], 1.0),
        line("estimate y", pal[1], true, &s[4], 1.0),
    ];
    w.rules = rules.clone();
    out.push((
        "white",
        w,
        "The adapted white the display balances to and the estimator's white, CIE 1931 x and y."
            .to_owned(),
    ));

    let mut c = Plot::new(
        &format!("{name}: clipped and crushed pixels"),
        t_label,
        "display pixels (%)",
    );
    c.series = vec![
        line("clipped (every channel ≥ 254)", pal[3], false, &s[5], 100.0),
        line(
            "crushed (every channel ≤ 1, visible)",
            pal[4],
            true,
            &s[6],
            100.0,
        ),
    ];
    let top = s[5]
        .iter()
        .chain(&s[6])
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    c.y_range = Some((0.0, (top * 110.0).max(1.0)));
    c.rules = rules;
    out.push((
        "clipped",
        c,
        "The share of display pixels clipped to white and crushed to black (of those at or \
         above the threshold of visibility), per tick."
            .to_owned(),
    ));

    let tm = csv_columns(
        r.timings_csv,
        &["tick", "render_ms", "measure_ms", "display_ms"],
    );
    let mut f = Plot::new(
        &format!("{name}: wall time per tick"),
        "tick",
        "wall time (ms)",
    );
    let pos = tm[1..]
        .iter()
        .flatten()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0);
    let (lo, hi) = pos.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if hi > 0.0 && hi / lo > 10f64.powf(1.5) {
        f.y_scale = Scale::Log;
        f.y_label = "wall time (ms, log scale)".into();
    }
    for (k, (label, color)) in [("render", pal[0]), ("measure", pal[2]), ("display", pal[4])]
        .into_iter()
        .enumerate()
    {
        f.series.push(Series {
            label: label.into(),
            color,
            dashed: false,
            points: tm[0]
                .iter()
                .zip(&tm[k + 1])
                .map(|(&a, &b)| (a, b))
                .collect(),
        });
    }
    out.push((
        "frame_times",
        f,
        "The stages' wall times of each tick in this process (timings.csv); they differ \
         from run to run."
            .to_owned(),
    ));
    out
}

/// Writes the plots and `report.html` into the run's folder (each file
/// atomically; the page last).
pub fn write(r: &RunReport) -> anyhow::Result<PathBuf> {
    let plots = plots(r);
    for (stem, p, _) in &plots {
        p.write_png(&r.out_dir.join(format!("{stem}.png")))?;
    }
    let page = html(r, &plots);
    let path = r.out_dir.join("report.html");
    eyelight_hdr::write_atomic(&path, page.as_bytes())?;
    Ok(path)
}

fn time_s(t_ns: u64) -> String {
    format!("{}.{:09}", t_ns / 1_000_000_000, t_ns % 1_000_000_000)
}

fn png_size(path: &Path) -> Option<(u32, u32)> {
    let bytes = std::fs::read(path).ok()?;
    let d = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .ok()?;
    let i = d.info();
    Some((i.width, i.height))
}

fn html(r: &RunReport, plots: &[(&'static str, Plot, String)]) -> String {
    let name = r
        .scenario_file
        .file_name()
        .map_or(String::new(), |s| s.to_string_lossy().into_owned());
    let mut pg = Page::new(&format!("eyelight run: {name}"));
    if !r.scenario.description.is_empty() {
        pg.p(&r.scenario.description);
    }
    pg.raw(
        "<nav><a href=\"#pictures\">pictures</a><a href=\"#plots\">plots</a>\
         <a href=\"#run\">the run</a><a href=\"#settings\">settings</a>\
         <a href=\"#files\">files</a></nav>\n",
    );
    pg.h2("pictures", "Preview and contact sheet");
    if let Some((w, h)) = png_size(&r.out_dir.join("preview.png")) {
        pg.figure(
            "preview.png",
            w,
            h,
            "animated preview of the run",
            "The display frames as an animated PNG (10 frames per second).",
            &[],
        );
    }
    if let Some((w, h)) = png_size(&r.out_dir.join("contact.png")) {
        pg.figure(
            "contact.png",
            w,
            h,
            "contact sheet: display frames spread over the run",
            "Up to 12 display frames spread evenly over the run, each with its time.",
            &[],
        );
    }
    pg.h2("plots", "Plots");
    for (stem, p, caption) in plots {
        pg.figure(
            &format!("{stem}.svg"),
            p.width,
            p.height,
            &p.title,
            caption,
            &[
                (&format!("{stem}.png"), "PNG"),
                (&format!("{stem}.svg"), "SVG"),
            ],
        );
    }
    pg.h2("run", "The run");
    let tm = csv_columns(r.timings_csv, &["render_ms", "measure_ms", "display_ms"]);
    let ms = |k: usize| format!("{:.3}", median(tm[k].clone()));
    let mut facts = vec![
        ("scenario", r.scenario_file.display().to_string()),
        (
            "ticks",
            format!("{} (0 to {})", r.ticks, r.ticks.saturating_sub(1)),
        ),
        ("step", format!("{} ns", r.step_ns)),
        (
            "simulated time of the last tick",
            format!("{} s", time_s(r.last_t_ns)),
        ),
        ("frame size", format!("{}×{} pixels", r.width, r.height)),
        (
            "frames written",
            format!("every {} ticks and the last", r.every),
        ),
        ("renderer", format!("{} ({})", r.renderer, r.adapter)),
        (
            "GI settings",
            r.gi.clone()
                .unwrap_or_else(|| "none (no indirect light)".into()),
        ),
        ("final simulation digest", format!("{:016x}", r.sim_digest)),
        ("final world digest", format!("{:016x}", r.world_digest)),
        ("wall time of this process", format!("{:.1} s", r.wall_s)),
        ("median render time per tick", format!("{} ms", ms(0))),
        ("median measure time per tick", format!("{} ms", ms(1))),
        ("median display time per tick", format!("{} ms", ms(2))),
    ];
    if let Some((tick, snap)) = &r.resumed {
        facts.push(("resumed", format!("at tick {tick} from {}", snap.display())));
    }
    pg.facts(&facts);
    pg.h2("settings", "Scenario settings");
    let sc = r.scenario;
    let mut rows = vec![
        ("scene", sc.scene.display().to_string()),
        ("duration", format!("{} s", time_s(sc.duration.0))),
        (
            "resolution (scenario)",
            format!("{}×{}", sc.resolution.width, sc.resolution.height),
        ),
        (
            "camera cuts",
            if sc.cuts.times().is_empty() {
                "none".into()
            } else {
                sc.cuts
                    .times()
                    .iter()
                    .map(|t| format!("{} s", time_s(t.0)))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        ),
        ("light tracks", sc.lights.len().to_string()),
        ("object tracks", sc.objects.len().to_string()),
    ];
    let stages = serde_json::to_value(&sc.stages).unwrap_or_default();
    let mut flat = Vec::new();
    flatten("stages", &stages, &mut flat);
    let flat: Vec<(String, String)> = flat;
    for (k, v) in &flat {
        rows.push((k.as_str(), v.clone()));
    }
    pg.facts(&rows);
    if let Ok(text) = std::fs::read_to_string(r.scenario_file) {
        pg.raw(&format!(
            "<details><summary>The scenario file</summary><pre>{}</pre></details>\n",
            esc(&text)
        ));
    }
    pg.h2("files", "Files");
    pg.p("The run's tables and notes:");
    pg.file_list(r.out_dir, |n| {
        n.ends_with(".csv") || n.ends_with(".txt") || n.ends_with(".eyesnap")
    });
    pg.p("Display frames (PNG, sRGB) and HDR frames (OpenEXR, linear Rec.709, cd/m²):");
    pg.file_list(r.out_dir, |n| n.starts_with("frame_"));
    pg.finish()
}

/// `(path, value)` rows of a JSON value's leaves.
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                flatten(&format!("{prefix}.{k}"), x, out);
            }
        }
        serde_json::Value::String(s) => out.push((prefix.to_owned(), s.clone())),
        serde_json::Value::Null => out.push((prefix.to_owned(), "none".into())),
        x => out.push((prefix.to_owned(), x.to_string())),
    }
}

/// The plot of the stimulus and the adaptation state over time, as
/// `eyelight adapt` draws it; `step_ns` holds each stimulus for one tick.
fn adaptation_plot(title: &str, samples: &[PlotSample], step_ns: u64) -> crate::plot::Plot {
    let mut stimulus = Vec::with_capacity(samples.len() * 2);
    for s in samples {
        stimulus.push((s.0.t_ns, s.0.stimulus));
        stimulus.push((s.0.t_ns.saturating_add(step_ns), s.0.stimulus));
    }
    let plain: Vec<eyelight_adapt::Sample> = samples.iter().map(|s| s.0).collect();
    crate::plot::samples_plot(title, &stimulus, &plain)
}
