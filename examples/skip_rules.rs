//! What each of the GPU renderer's skipping rules saves and costs on the walkthrough scenarios
//! (`assets/scenarios/*.ron`), the table of BENCHMARKS.md:
//!
//! ```text
//! cargo run --release --example skip_rules -- [--ticks N] [--size WxH] [--out FILE.md] [SCENARIO.ron …]
//! ```
//!
//! (default: 24 ticks, 320×180, every committed scenario). For each scenario, N consecutive
//! ticks of its frame inputs (`eyelight::reference::inputs_at`, as the sweep samples them; the
//! renderer snaps its own cascades) are rendered with the scenario's renderer settings by one
//! renderer with every rule on and, beside it, one renderer per rule with that rule forced off;
//! each tick renders on all of them (in an order that rotates every tick, so that the machine's
//! load falls on all alike), after one untimed warm-up frame (the tick before the window, or a
//! copy of its first tick with the first light one ulp brighter, so that the first timed tick
//! is never a static skip a real run would not have). The window is the N ticks with the most
//! ticks whose inputs equal the previous tick's (the static-frame skip's case), the first such
//! window; without any, ticks 0..N.
//!
//! The rules (`systems/gpu/src/gi.rs`, `direct`, `rsm`):
//! - static-frame skip: injection and propagation skipped when nothing they read changed
//!   (`GiSettings::skip_static`; stats.csv `lpv`);
//! - empty cascades not propagated (`GiSettings::skip_empty`; `empty_cascades:N`);
//! - the shadow budget: lights past 24 shadow layers unshadowed (`shadows:N`); off: a budget of
//!   every light's layers (`GpuRenderer::with_shadows`);
//! - the RSM budget: lights past 24 RSM views inject nothing (`rsm:N`); off: `rsm.layers` of
//!   every light's views;
//! - and, to show the measurement sees an inexact rule's error, each budget cut to one layer,
//!   against the full budget.
//!
//! Per rule: on how many ticks it fired; the mean wall clock per tick of `Renderer::render`
//! (encode, submit, wait, read back) with the rule on and off and what it saves; the error it
//! adds, on the HDR frames (every channel of every pixel of every tick, rule off `b` as the
//! truth): relative RMS `√(Σ (a − b)² / Σ b²)` and the largest `max |a − b| / max |b|` of a
//! tick, and whether every frame was bit-identical. The white-balance skip (`white_balance`
//! in stats.csv) is not a renderer rule but a scenario's choice of no estimator, and is not
//! measured here.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use eyelight::reference::inputs_at;
use eyelight::renderer::{gi_settings_of, FrameInputs, GpuRenderer, Renderer};
use eyelight_gpu::{GiSettings, ShadowSettings};
use eyelight_scene::LightKind;

/// A renderer variant: what differs from the scenario's settings.
#[derive(Clone, Copy)]
struct Variant {
    gi: Option<GiSettings>,
    shadows: ShadowSettings,
}

/// One table row: the rule, the renderer with it on and the one with it off.
struct Rule {
    name: &'static str,
    on: usize,
    off: usize,
    fired: fn(&eyelight_gpu::FrameReport) -> bool,
}

#[derive(Default, Clone)]
struct Acc {
    time_on: f64,
    time_off: f64,
    fired: u32,
    sq_diff: f64,
    sq_ref: f64,
    max_rel: f64,
    identical: bool,
}

fn nudged(inputs: &FrameInputs) -> FrameInputs {
    let mut out = inputs.clone();
    match out.lights.first_mut() {
        Some(l) if l.intensity.is_finite() && l.intensity > 0.0 => {
            l.intensity = f32::from_bits(l.intensity.to_bits() + 1)
        }
        _ => out.camera.position.x += 1e-4,
    }
    out
}

/// Shadow (and RSM) layers every light of `inputs` needs: six per point light, one otherwise.
fn layers_needed(inputs: &FrameInputs) -> u32 {
    inputs
        .lights
        .iter()
        .map(|l| if l.kind == LightKind::Point { 6 } else { 1 })
        .sum::<u32>()
        .max(1)
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut ticks, mut size, mut out, mut files) = (24u64, (320u32, 180u32), None, Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--ticks" => {
                ticks = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|&n| n >= 2)
                    .context("--ticks: a whole number ≥ 2")?
            }
            "--size" => {
                size = eyelight::renderer::parse_size(&args.next().unwrap_or_default())
                    .map_err(|e| anyhow::anyhow!("--size: {e}"))?
            }
            "--out" => out = Some(PathBuf::from(args.next().context("--out: a file")?)),
            _ => files.push(PathBuf::from(a)),
        }
    }
    if files.is_empty() {
        let mut v: Vec<PathBuf> = std::fs::read_dir("assets/scenarios")
            .context("assets/scenarios: run from the repository's root")?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "ron"))
            .collect();
        v.sort();
        files = v;
    }
    let mut md = String::new();
    let mut adapter = String::new();
    for file in &files {
        let (table, a) = measure(file, ticks, size)?;
        md.push_str(&table);
        adapter = a;
    }
    let md = format!(
        "{md}\n{} ticks per scenario at {}×{}, adapter {adapter}.\n",
        ticks, size.0, size.1
    );
    print!("{md}");
    if let Some(path) = out {
        eyelight_hdr::write_atomic(&path, md.as_bytes())
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    Ok(())
}

fn measure(file: &Path, n: u64, (w, h): (u32, u32)) -> Result<(String, String)> {
    let (scenario, scene) = eyelight::world::load(file)?;
    let start = scenario.camera_at(0, &scene).position;
    let fitted =
        eyelight::renderer::fit_to_scene(gi_settings_of(&scenario.stages.renderer), &scene, start)?;
    let Some(base) = fitted else {
        bail!("{}: gi off, no LPV rule to measure", file.display());
    };
    let total = scenario.ticks();
    let all: Vec<FrameInputs> = (0..total)
        .map(|t| inputs_at(&scenario, &scene, t).context("a tick of the scenario"))
        .collect::<Result<_>>()?;
    let n = n.min(total);
    // The window with the most static ticks (inputs equal to the previous tick's).
    let is_static: Vec<u32> = (0..total as usize)
        .map(|t| u32::from(t > 0 && all[t] == all[t - 1]))
        .collect();
    let (mut best, mut start) = (0u32, 0usize);
    let mut run: u32 = is_static[..n as usize].iter().sum();
    if run > best {
        best = run;
    }
    for s in 1..=(total - n) as usize {
        run = run + is_static[s + n as usize - 1] - is_static[s - 1];
        if run > best {
            (best, start) = (run, s);
        }
    }
    let window = start..start + n as usize;
    let need = window
        .clone()
        .map(|t| layers_needed(&all[t]))
        .max()
        .unwrap_or(1);
    let full = ShadowSettings {
        layers: need.max(ShadowSettings::default().layers),
        ..ShadowSettings::default()
    };
    let mut rsm_full = base;
    rsm_full.rsm.layers = need.max(base.rsm.layers);
    let default_shadows = ShadowSettings::default();
    let mut variants = vec![Variant {
        gi: Some(base),
        shadows: default_shadows,
    }];
    let mut push = |v: Variant| {
        variants.push(v);
        variants.len() - 1
    };
    let static_off = push(Variant {
        gi: Some(GiSettings {
            skip_static: false,
            ..base
        }),
        shadows: default_shadows,
    });
    let empty_off = push(Variant {
        gi: Some(GiSettings {
            skip_empty: false,
            ..base
        }),
        shadows: default_shadows,
    });
    let shadows_off = push(Variant {
        gi: Some(base),
        shadows: full,
    });
    let rsm_off = push(Variant {
        gi: Some(rsm_full),
        shadows: default_shadows,
    });
    let shadow_cut = push(Variant {
        gi: Some(base),
        shadows: ShadowSettings { layers: 1, ..full },
    });
    let mut rsm_one = rsm_full;
    rsm_one.rsm.layers = 1;
    let rsm_cut = push(Variant {
        gi: Some(rsm_one),
        shadows: default_shadows,
    });
    let rules = [
        Rule {
            name: "static-frame skip of injection + propagation (`lpv`)",
            on: 0,
            off: static_off,
            fired: |r| r.lpv_skips > 0,
        },
        Rule {
            name: "empty cascades not propagated (`empty_cascades:N`)",
            on: 0,
            off: empty_off,
            fired: |r| r.lpv_empty_cascades > 0,
        },
        Rule {
            name: "shadow budget, 24 layers (`shadows:N`)",
            on: 0,
            off: shadows_off,
            fired: |r| r.unshadowed > 0,
        },
        Rule {
            name: "RSM budget, 24 views (`rsm:N`)",
            on: 0,
            off: rsm_off,
            fired: |r| r.without_rsm > 0,
        },
        Rule {
            name: "(check) shadow budget cut to 1 layer",
            on: shadow_cut,
            off: shadows_off,
            fired: |r| r.unshadowed > 0,
        },
        Rule {
            name: "(check) RSM budget cut to 1 view",
            on: rsm_cut,
            off: rsm_off,
            fired: |r| r.without_rsm > 0,
        },
    ];
    let mut renderers = Vec::new();
    for v in &variants {
        renderers.push(
            GpuRenderer::with_shadows(&scene, w, h, v.gi, v.shadows)
                .with_context(|| format!("{}: a renderer", file.display()))?,
        );
    }
    let adapter = renderers[0].adapter();
    let warm = if start > 0 {
        all[start - 1].clone()
    } else {
        nudged(&all[0])
    };
    for r in &mut renderers {
        r.render(&warm)?;
    }
    let k = renderers.len();
    let mut acc = vec![
        Acc {
            identical: true,
            ..Acc::default()
        };
        rules.len()
    ];
    for (j, t) in window.clone().enumerate() {
        let mut times = vec![0.0; k];
        let mut frames = Vec::with_capacity(k);
        frames.resize_with(k, || None);
        for i in 0..k {
            let v = (i + j) % k;
            let t0 = Instant::now();
            let f = renderers[v].render(&all[t])?;
            times[v] = t0.elapsed().as_secs_f64() * 1e3;
            frames[v] = Some(f);
        }
        for (rule, a) in rules.iter().zip(acc.iter_mut()) {
            let (on, off) = (
                frames[rule.on].as_ref().unwrap(),
                frames[rule.off].as_ref().unwrap(),
            );
            a.time_on += times[rule.on];
            a.time_off += times[rule.off];
            a.fired += u32::from((rule.fired)(&on.report));
            let (mut d2, mut b2, mut dmax, mut bmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for (p, q) in on.pixels.iter().zip(&off.pixels) {
                for c in 0..3 {
                    let (x, y) = (f64::from(p[c]), f64::from(q[c]));
                    d2 += (x - y) * (x - y);
                    b2 += y * y;
                    dmax = dmax.max((x - y).abs());
                    bmax = bmax.max(y.abs());
                    if p[c].to_bits() != q[c].to_bits() {
                        a.identical = false;
                    }
                }
            }
            a.sq_diff += d2;
            a.sq_ref += b2;
            if bmax > 0.0 {
                a.max_rel = a.max_rel.max(dmax / bmax);
            }
        }
    }
    let r = &scenario.stages.renderer;
    let mut s = format!(
        "\n**{}** (LPV {} × {}³, {} iterations; ticks {}..{}, {} of them static):\n\n\
         | rule | fired (ticks) | ms/tick, rule on | ms/tick, rule off | saved ms/tick | relative RMS added | max added (of the frame's peak) | bit-identical |\n\
         |---|---:|---:|---:|---:|---:|---:|---|\n",
        file.file_name().unwrap_or_default().to_string_lossy(),
        r.cascades,
        r.grid,
        r.iterations,
        window.start,
        window.end - 1,
        best
    );
    for (rule, a) in rules.iter().zip(&acc) {
        let m = n as f64;
        let (on, off) = (a.time_on / m, a.time_off / m);
        let rms = if a.sq_ref > 0.0 {
            (a.sq_diff / a.sq_ref).sqrt()
        } else {
            0.0
        };
        s.push_str(&format!(
            "| {} | {} of {n} | {on:.1} | {off:.1} | {:.1} ({:+.0} %) | {rms:.2e} | {:.2e} | {} |\n",
            rule.name,
            a.fired,
            off - on,
            100.0 * (off - on) / off,
            a.max_rel,
            if a.identical { "yes" } else { "no" }
        ));
    }
    eprintln!("{}: done", file.display());
    Ok((s, adapter))
}
