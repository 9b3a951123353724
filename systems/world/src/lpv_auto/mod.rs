//! `--lpv auto` (`eyelight render`) and `gi: Auto` (scenarios): the
//! cheapest configuration on a scene's measured speed-against-error front
//! within an error budget. With its parts, the library side of the LPV
//! trade-off that `eyelight sweep` measures: [`config`], the grammar of
//! configurations and the sets swept; [`metrics`], the error metrics of a
//! frame against its reference and the Pareto front.
//!
//! **The fronts.** A front is the `sweep.csv` that `eyelight sweep` writes
//! for a scene, committed as `assets/sweeps/<scene>.csv` (`<scene>` the
//! glTF file's stem); a scene at `DIR/<scene>.gltf` finds its front at
//! `DIR/../sweeps/<scene>.csv` ([`front_path_for_scene`]), and
//! `eyelight render --lpv-front FILE` names another. Each configuration's
//! time is the mean over the file's ticks of its `time_min_ms` (the minimum
//! wall clock of its timed frames), its error the mean of `hdr_rel_mse`
//! (the HDR frame's relative MSE against the path tracer), as the sweep's
//! own front; the front is recomputed from those means
//! ([`metrics::pareto_front`]: no other configuration at most as
//! slow and at most as wrong, and better in one), so the file's `front`
//! column is not trusted. A missing file, or one that is not such a table
//! (a missing column, a number that does not parse or is negative or not
//! finite, an unknown configuration name, a configuration without a row
//! for every tick, no `off` row), is refused with one line naming the file
//! (and the line).
//!
//! **The budget.** With `E_best` the smallest error of the file (the most
//! accurate configuration) and `E_off` the error of `gi off`, a
//! configuration is within the budget `f` when its error is at most
//!
//! `E_max = E_best + f · max(E_off − E_best, 0)`,
//!
//! i.e. it keeps at least `1 − f` of the error reduction the most accurate
//! measured configuration achieves over no indirect light. Default
//! `f = 0.1` ([`DEFAULT_BUDGET`]); `f = 0` asks for the most accurate
//! configuration, `f = 1` accepts anything as good as `gi off` (then `off`
//! itself, the cheapest). The budget is relative so that it means the same
//! on a scene whose errors are 10⁻⁴ (the Cornell box) as on one whose are
//! 10⁻² (the corridor); the error is the front's own axis, so the cheapest
//! configuration within it is on the front.
//!
//! **The choice.** Among the front's configurations within `E_max`, the one
//! of the smallest time; equal times: the smaller error; then the name in
//! byte order (deterministic for any file). [`Choice::explain`] states the
//! budget and the choice: the configuration, its time and error, and the
//! next cheaper configuration on the front with its error above `E_max`.
//!
//! The times are those of the machine and frame size the sweep ran on
//! (its `sweep.md` says which; the committed ones sit beside the CSVs);
//! the choice is only as good as that measurement is for the run at hand.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

pub mod config;
pub mod metrics;

use config::Config;
use eyelight_scene::scenario::{Gi, RendererSettings, Scenario};
use metrics::pareto_front;

/// The default budget `f`: give up at most 10 % of the error reduction
/// the most accurate measured configuration achieves over `gi off`.
pub const DEFAULT_BUDGET: f64 = 0.1;

/// Larger front files are refused (a sweep's CSV is a few kB).
const MAX_FRONT_BYTES: u64 = 4 << 20;

/// One configuration of a front file: its means over the file's ticks.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    pub config: Config,
    /// Mean over the ticks of the minimum wall clock per frame, ms.
    pub time_ms: f64,
    /// Mean over the ticks of the HDR relative MSE.
    pub hdr_rel_mse: f64,
    /// Mean over the ticks of the display frame's ΔE*ab (CIE76), when the
    /// file has the column.
    pub delta_e: Option<f64>,
}

/// A scene's measured configurations.
#[derive(Clone, Debug, PartialEq)]
pub struct Front {
    /// The file they were read from.
    pub path: PathBuf,
    /// The ticks every configuration was measured at, in file order.
    pub ticks: Vec<u64>,
    /// The configurations, in file order.
    pub configs: Vec<Measured>,
    /// Indices into `configs` of the Pareto front, by increasing time.
    pub front: Vec<usize>,
}

/// `DIR/../sweeps/<stem>.csv` for a scene at `DIR/<stem>.gltf`.
pub fn front_path_for_scene(scene_file: &Path) -> PathBuf {
    let stem = scene_file
        .file_stem()
        .map_or_else(|| "scene".into(), |s| s.to_string_lossy().into_owned());
    let dir = scene_file.parent().unwrap_or(Path::new(""));
    // `a/scenes` → `a/sweeps` (written without `..` where the folder has a
    // name), else `DIR/../sweeps`.
    let sweeps = match (dir.file_name(), dir.parent()) {
        (Some(_), Some(up)) => up.join("sweeps"),
        _ => dir.join("..").join("sweeps"),
    };
    sweeps.join(format!("{stem}.csv"))
}

/// Reads and checks a front file (module documentation).
pub fn read_front(path: &Path, scene: &str) -> Result<Front> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(_) => bail!(
            "{}: no measured front for the scene '{scene}' (make one with `eyelight sweep {scene} --out DIR` and copy DIR/sweep.csv there; `eyelight render --lpv-front FILE` names another)",
            path.display()
        ),
    };
    if meta.len() > MAX_FRONT_BYTES {
        bail!(
            "{}: {} bytes, more than a sweep's table can be ({MAX_FRONT_BYTES})",
            path.display(),
            meta.len()
        );
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read the front", path.display()))?;
    parse_front(path, &text)
}

/// One row's tick, minimum time (ms), HDR relative MSE and ΔE (NaN without the column).
type RowValues = (u64, f64, f64, f64);

/// Parses a front file's text (`path` only names it in errors).
pub fn parse_front(path: &Path, text: &str) -> Result<Front> {
    let p = path.display();
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        bail!("{p}: empty (a front is the sweep.csv of `eyelight sweep`)");
    };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| -> Result<usize> {
        cols.iter().position(|c| *c == name).with_context(|| {
            format!(
                "{p}: line 1: no column '{name}' (a front is the sweep.csv of `eyelight sweep`)"
            )
        })
    };
    let (c_config, c_tick, c_time, c_err) = (
        col("config")?,
        col("tick")?,
        col("time_min_ms")?,
        col("hdr_rel_mse")?,
    );
    let c_de = cols.iter().position(|c| *c == "delta_e76");
    // (config, its rows (tick, time, error, ΔE)) in first-appearance order.
    let mut by_config: Vec<(Config, Vec<RowValues>)> = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            bail!(
                "{p}: line {n}: {} fields, the header has {}",
                f.len(),
                cols.len()
            );
        }
        let config =
            Config::parse(f[c_config]).map_err(|e| anyhow::anyhow!("{p}: line {n}: {e}"))?;
        let tick: u64 = f[c_tick].parse().map_err(|_| {
            anyhow::anyhow!("{p}: line {n}: tick '{}' is not a whole number", f[c_tick])
        })?;
        let num = |c: usize, what: &str| -> Result<f64> {
            match f[c].parse::<f64>() {
                Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
                _ => bail!(
                    "{p}: line {n}: {what} '{}' is not a finite number ≥ 0",
                    f[c]
                ),
            }
        };
        let time = num(c_time, "time_min_ms")?;
        let err = num(c_err, "hdr_rel_mse")?;
        let de = match c_de {
            Some(c) => num(c, "delta_e76")?,
            None => f64::NAN,
        };
        match by_config.iter_mut().find(|(c, _)| c.name == config.name) {
            Some((_, rows)) => {
                if rows.iter().any(|r| r.0 == tick) {
                    bail!(
                        "{p}: line {n}: a second row of {} at tick {tick}",
                        config.name
                    );
                }
                rows.push((tick, time, err, de));
            }
            None => by_config.push((config, vec![(tick, time, err, de)])),
        }
    }
    let Some((first, rows0)) = by_config.first() else {
        bail!("{p}: no configuration rows");
    };
    let mut ticks: Vec<u64> = rows0.iter().map(|r| r.0).collect();
    ticks.sort_unstable();
    for (c, rows) in &by_config {
        let mut t: Vec<u64> = rows.iter().map(|r| r.0).collect();
        t.sort_unstable();
        if t != ticks {
            bail!(
                "{p}: {} is measured at ticks {t:?}, {} at {ticks:?} (every configuration needs the same ticks)",
                c.name,
                first.name
            );
        }
    }
    let file_ticks: Vec<u64> = rows0.iter().map(|r| r.0).collect();
    if !by_config.iter().any(|(c, _)| c.gi.is_none()) {
        bail!("{p}: no 'off' row (the budget is relative to gi off's error)");
    }
    let configs: Vec<Measured> = by_config
        .into_iter()
        .map(|(config, rows)| {
            let k = rows.len() as f64;
            let mean = |g: fn(&RowValues) -> f64| rows.iter().map(g).sum::<f64>() / k;
            let de = mean(|r| r.3);
            Measured {
                config,
                time_ms: mean(|r| r.1),
                hdr_rel_mse: mean(|r| r.2),
                delta_e: de.is_finite().then_some(de),
            }
        })
        .collect();
    let points: Vec<(f64, f64)> = configs.iter().map(|m| (m.time_ms, m.hdr_rel_mse)).collect();
    let mut front = pareto_front(&points);
    front.sort_by(|&a, &b| order(&configs[a], &configs[b]));
    Ok(Front {
        path: path.to_path_buf(),
        ticks: file_ticks,
        configs,
        front,
    })
}

/// The tie rule: time, then error, then name.
fn order(a: &Measured, b: &Measured) -> std::cmp::Ordering {
    a.time_ms
        .total_cmp(&b.time_ms)
        .then(a.hdr_rel_mse.total_cmp(&b.hdr_rel_mse))
        .then_with(|| a.config.name.cmp(&b.config.name))
}

/// The configuration chosen from a front, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    pub front: Front,
    /// The budget `f`.
    pub budget: f64,
    /// `E_best`, `E_off` and `E_max` (module documentation).
    pub best_error: f64,
    pub off_error: f64,
    pub max_error: f64,
    /// Index into `front.configs` of the most accurate configuration.
    pub best: usize,
    /// Index into `front.configs` of the choice.
    pub chosen: usize,
    /// Index into `front.configs` of the next cheaper configuration on the
    /// front (its error is above `max_error`), if any.
    pub rejected: Option<usize>,
}

/// The cheapest configuration of `front` within the budget `f` (module
/// documentation). `f` must be in 0..=1.
pub fn choose(front: Front, budget: f64) -> Result<Choice> {
    if !(0.0..=1.0).contains(&budget) {
        bail!("--lpv-budget {budget}: must be in 0..=1 (the share of the error reduction of the most accurate configuration that may be given up)");
    }
    let c = &front.configs;
    let best = (0..c.len())
        .min_by(|&a, &b| {
            c[a].hdr_rel_mse
                .total_cmp(&c[b].hdr_rel_mse)
                .then(order(&c[a], &c[b]))
        })
        .context("a front without configurations")?;
    let off = c
        .iter()
        .position(|m| m.config.gi.is_none())
        .context("a front without 'off'")?;
    let (e_best, e_off) = (c[best].hdr_rel_mse, c[off].hdr_rel_mse);
    let max_error = e_best + budget * (e_off - e_best).max(0.0);
    // The front is sorted by the tie rule; its first member within the
    // budget is the choice (the most accurate configuration is on the
    // front and within it, so one exists).
    let pos = front
        .front
        .iter()
        .position(|&i| c[i].hdr_rel_mse <= max_error)
        .context("no configuration of the front within the budget")?;
    let chosen = front.front[pos];
    let rejected = pos.checked_sub(1).map(|p| front.front[p]);
    Ok(Choice {
        budget,
        best_error: e_best,
        off_error: e_off,
        max_error,
        best,
        chosen,
        rejected,
        front,
    })
}

impl Choice {
    /// The chosen configuration.
    pub fn config(&self) -> &Config {
        &self.front.configs[self.chosen].config
    }

    /// The budget and the choice, in a few lines (for stdout and the run's
    /// report).
    pub fn explain(&self) -> String {
        let c = &self.front.configs;
        let de = |m: &Measured| {
            m.delta_e
                .map_or(String::new(), |d| format!(", display ΔE*ab {d:.2}"))
        };
        let ticks: Vec<String> = self.front.ticks.iter().map(u64::to_string).collect();
        let on: Vec<&str> = self
            .front
            .front
            .iter()
            .map(|&i| c[i].config.name.as_str())
            .collect();
        let mut s = format!(
            "lpv auto: the measured front {} ({} configurations at tick(s) {}; front by time: {})\n",
            self.front.path.display(),
            c.len(),
            ticks.join(", "),
            on.join(", ")
        );
        let _ = writeln!(
            s,
            "  budget: HDR relative MSE ≤ E_best + f·(E_off − E_best) = {:.4e} + {}·({:.4e} − {:.4e}) = {:.4e} (f = {}: keep at least {:.0} % of the error reduction of the most accurate configuration, {}, over gi off)",
            self.best_error,
            self.budget,
            self.off_error,
            self.best_error,
            self.max_error,
            self.budget,
            100.0 * (1.0 - self.budget),
            c[self.best].config.name
        );
        let m = &c[self.chosen];
        let _ = writeln!(
            s,
            "  chosen: {}, {:.2} ms per frame (minimum, as measured), HDR relative MSE {:.4e}{} — the cheapest configuration of the front within the budget",
            m.config.name,
            m.time_ms,
            m.hdr_rel_mse,
            de(m)
        );
        match self.rejected {
            Some(r) => {
                let m = &c[r];
                let _ = write!(
                    s,
                    "  next cheaper on the front: {}, {:.2} ms per frame, HDR relative MSE {:.4e}{}: rejected, its error is above the budget's {:.4e}",
                    m.config.name,
                    m.time_ms,
                    m.hdr_rel_mse,
                    de(m),
                    self.max_error
                );
            }
            None => {
                let _ = write!(s, "  nothing on the front is cheaper");
            }
        }
        s
    }

    /// `settings` with gi, cascades, grid, iterations, occlusion and
    /// dampening of the choice (the RSM size stays: the sweep does not vary
    /// it).
    pub fn apply(&self, settings: &mut RendererSettings) {
        match &self.config().gi {
            None => settings.gi = Gi::Off,
            Some(g) => {
                settings.gi = Gi::Lpv;
                settings.cascades = g.config.cascades;
                settings.grid = g.config.resolution;
                settings.iterations = g.propagation.iterations;
                settings.occlusion = g.propagation.occlusion;
                settings.dampening = g.lookup.dampen;
            }
        }
        settings.lpv_budget = None;
    }
}

/// A scenario's `gi: Auto` resolved against its scene's front: the
/// renderer settings replaced by the choice's (so that everything after
/// sees `Lpv` or `Off`), and the choice; `None` (and nothing changed) for
/// `Lpv` and `Off`.
pub fn resolve_scenario(scenario_file: &Path, scenario: &mut Scenario) -> Result<Option<Choice>> {
    let r = &scenario.stages.renderer;
    if r.gi != Gi::Auto {
        return Ok(None);
    }
    let budget = r.lpv_budget.unwrap_or(DEFAULT_BUDGET);
    let scene = scenario.scene_path(scenario_file);
    let path = front_path_for_scene(&scene);
    let front = read_front(&path, &scene.display().to_string())
        .with_context(|| format!("{}: stages.renderer gi: Auto", scenario_file.display()))?;
    let choice = choose(front, budget)
        .with_context(|| format!("{}: stages.renderer", scenario_file.display()))?;
    choice.apply(&mut scenario.stages.renderer);
    Ok(Some(choice))
}
