//! The shards of a sweep (`eyelight sweep … --shard I/N`) and their merge
//! (`eyelight sweep --merge DIR...`).
//!
//! A shard file, `shard-I-of-N.csv`, is UTF-8 text: a first line
//! `eyelight-sweep-shard 1` (the format version); `key=value` lines for the
//! eyelight version, the shard, the settings ([`Settings`]) and the adapter;
//! `rows=K` and a CSV header; K rows `item,config,tick,` then the twelve
//! numbers of [`Row`], each in Rust's shortest round-trip form (so the
//! merge gets the very `f64`s the shard measured); and a last line
//! `digest=` FNV-1a 64 (hex) of every byte before it. Files over 64 MiB
//! are refused before they are read.
//!
//! The merge reads every `shard-*-of-*.csv` of the folders, refuses shards
//! of another sweep (any setting, the scene digest or the eyelight version
//! differing), a shard given twice, a missing shard, or rows that are not
//! their shard's items, and returns the rows in item order with the
//! settings: [`super::sweep::finish`] of them writes what the unsharded run
//! writes from the same measurements.

use std::fmt::Write as _;
use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Context};

use super::sweep::{Row, Settings};
use crate::partial::Fnv;

const FIRST_LINE: &str = "eyelight-sweep-shard 1";
const MAX_BYTES: u64 = 64 << 20;
const COLUMNS: &str = "item,config,tick,time_ms,time_min_ms,cpu_propagate_ms,hdr_rel_mse,hdr_mean_rel,indirect_rel_mse,indirect_mean_rel,delta_e,reference_rse,reference_mse_floor";

/// Parse `I/N` (0 ≤ I < N).
pub fn parse_shard(s: &str) -> Result<(u32, u32), String> {
    let err = || format!("'{s}' is not a shard I/N with 0 <= I < N (e.g. 0/4)");
    let (i, n) = s.split_once('/').ok_or_else(err)?;
    let i: u32 = i.trim().parse().map_err(|_| err())?;
    let n: u32 = n.trim().parse().map_err(|_| err())?;
    if i >= n {
        return Err(err());
    }
    Ok((i, n))
}

/// The file a shard writes into its --out folder.
pub fn file_name(shard: u32, shards: u32) -> String {
    format!("shard-{shard}-of-{shards}.csv")
}

fn settings_lines(s: &Settings) -> String {
    format!(
        "input={}\nsize={}x{}\nspp={}\njitter={}\nrepeats={}\nconfigs={}\nticks={}\nscene={}\n",
        s.input.replace('\n', " "),
        s.size.0,
        s.size.1,
        s.spp,
        s.jitter,
        s.repeats,
        s.configs.join(","),
        s.ticks
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join(","),
        s.scene
    )
}

/// The text of shard `shard` (I, N) with its rows (item, row).
pub fn encode(
    settings: &Settings,
    shard: (u32, u32),
    adapter: &str,
    rows: &[(usize, Row)],
) -> String {
    let mut s = format!(
        "{FIRST_LINE}\neyelight={}\nshard={}/{}\n{}adapter={}\nrows={}\n{COLUMNS}\n",
        env!("CARGO_PKG_VERSION"),
        shard.0,
        shard.1,
        settings_lines(settings),
        adapter.replace('\n', " "),
        rows.len()
    );
    for (k, r) in rows {
        let _ = writeln!(
            s,
            "{k},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.config,
            r.tick,
            r.time_ms,
            r.time_min_ms,
            r.cpu_propagate_ms,
            r.hdr_rel_mse,
            r.hdr_mean_rel,
            r.indirect_rel_mse,
            r.indirect_mean_rel,
            r.delta_e,
            r.reference_rse,
            r.reference_mse_floor
        );
    }
    let mut f = Fnv::default();
    f.bytes(s.as_bytes());
    let _ = writeln!(s, "digest={:016x}", f.finish());
    s
}

/// One shard read back.
struct Shard {
    path: PathBuf,
    /// Everything the shards of one sweep share (settings and version).
    common: String,
    settings: Settings,
    shard: (u32, u32),
    adapter: String,
    rows: Vec<(usize, Row)>,
}

fn read_shard(path: &Path) -> anyhow::Result<Shard> {
    let mut file = std::fs::File::open(path)?;
    let len = file.metadata()?.len();
    if len > MAX_BYTES {
        bail!("{len} bytes: larger than a sweep shard can be ({MAX_BYTES})");
    }
    let mut bytes = Vec::with_capacity(len as usize);
    file.read_to_end(&mut bytes)?;
    let text =
        String::from_utf8(bytes).map_err(|_| anyhow!("not an eyelight sweep shard (not text)"))?;
    if !text.starts_with(&format!("{FIRST_LINE}\n")) {
        bail!("not an eyelight sweep shard (it does not start with '{FIRST_LINE}')");
    }
    let body_end = text
        .trim_end_matches('\n')
        .rfind('\n')
        .map(|i| i + 1)
        .ok_or_else(|| anyhow!("truncated: no digest line"))?;
    let (body, last) = text.split_at(body_end);
    let Some(digest) = last.trim_end().strip_prefix("digest=") else {
        bail!("truncated: its last line is not its digest");
    };
    let mut f = Fnv::default();
    f.bytes(body.as_bytes());
    if format!("{:016x}", f.finish()) != digest {
        bail!("damaged: its digest does not match its contents");
    }
    let mut lines = body.lines().skip(1);
    let mut kv = |key: &str| -> anyhow::Result<String> {
        let l = lines
            .next()
            .ok_or_else(|| anyhow!("truncated: no '{key}' line"))?;
        l.strip_prefix(key)
            .and_then(|r| r.strip_prefix('='))
            .map(str::to_owned)
            .ok_or_else(|| anyhow!("damaged: '{l}' where '{key}=' belongs"))
    };
    let version = kv("eyelight")?;
    let shard = parse_shard(&kv("shard")?).map_err(|e| anyhow!("damaged: shard {e}"))?;
    let input = kv("input")?;
    let size = kv("size")?;
    let spp = kv("spp")?;
    let jitter = kv("jitter")?;
    let repeats = kv("repeats")?;
    let configs = kv("configs")?;
    let ticks = kv("ticks")?;
    let scene = kv("scene")?;
    let adapter = kv("adapter")?;
    let count = kv("rows")?;
    let bad = |what: &str| anyhow!("damaged: its {what} does not parse");
    let (w, h) = size.split_once('x').ok_or_else(|| bad("size"))?;
    let settings = Settings {
        input,
        size: (
            w.parse().map_err(|_| bad("size"))?,
            h.parse().map_err(|_| bad("size"))?,
        ),
        spp: spp.parse().map_err(|_| bad("spp"))?,
        jitter: jitter == "true",
        repeats: repeats.parse().map_err(|_| bad("repeats"))?,
        configs: configs.split(',').map(str::to_owned).collect(),
        ticks: ticks
            .split(',')
            .map(|t| t.parse().map_err(|_| bad("ticks")))
            .collect::<anyhow::Result<_>>()?,
        scene,
    };
    let count: usize = count.parse().map_err(|_| bad("row count"))?;
    if lines.next() != Some(COLUMNS) {
        bail!("damaged: its column header is not the sweep shard's");
    }
    let mut rows = Vec::new();
    for (n, l) in lines.enumerate() {
        let row = parse_row(l).ok_or_else(|| anyhow!("damaged: row {} does not parse", n + 1))?;
        rows.push(row);
    }
    if rows.len() != count {
        bail!("truncated: {} rows of {count}", rows.len());
    }
    Ok(Shard {
        path: path.to_owned(),
        common: format!("eyelight={version}\n{}", settings_lines(&settings)),
        settings,
        shard,
        adapter,
        rows,
    })
}

fn parse_row(l: &str) -> Option<(usize, Row)> {
    let f: Vec<&str> = l.split(',').collect();
    if f.len() != 13 {
        return None;
    }
    let x = |i: usize| f[i].parse::<f64>().ok();
    Some((
        f[0].parse().ok()?,
        Row {
            config: f[1].to_owned(),
            tick: f[2].parse().ok()?,
            time_ms: x(3)?,
            time_min_ms: x(4)?,
            cpu_propagate_ms: x(5)?,
            hdr_rel_mse: x(6)?,
            hdr_mean_rel: x(7)?,
            indirect_rel_mse: x(8)?,
            indirect_mean_rel: x(9)?,
            delta_e: x(10)?,
            reference_rse: x(11)?,
            reference_mse_floor: x(12)?,
        },
    ))
}

/// The shard files of `dirs`: each folder's `shard-*-of-*.csv`, by name.
fn shard_files(dirs: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for d in dirs {
        let mut mine: Vec<PathBuf> = std::fs::read_dir(d)
            .with_context(|| d.display().to_string())?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".csv"))
            })
            .collect();
        if mine.is_empty() {
            bail!(
                "{}: no sweep shard (shard-I-of-N.csv) in the folder",
                d.display()
            );
        }
        mine.sort();
        out.extend(mine);
    }
    Ok(out)
}

/// The settings, adapter(s) and rows, in item order, of the shards in
/// `dirs`.
pub fn merge(dirs: &[PathBuf]) -> anyhow::Result<(Settings, String, Vec<Row>)> {
    let mut shards = Vec::new();
    for p in shard_files(dirs)? {
        shards.push(read_shard(&p).with_context(|| p.display().to_string())?);
    }
    let Some(first) = shards.first() else {
        bail!("no sweep shard to merge");
    };
    let n = first.shard.1;
    for s in &shards[1..] {
        if s.common != first.common {
            bail!(
                "{}: a shard of another sweep than {} (settings, scene or eyelight version differ)",
                s.path.display(),
                first.path.display()
            );
        }
        if s.shard.1 != n {
            bail!(
                "{}: shard {}/{} of a sweep split {} ways ({} is of {n})",
                s.path.display(),
                s.shard.0,
                s.shard.1,
                s.shard.1,
                first.path.display()
            );
        }
    }
    let mut seen: Vec<Option<&Path>> = vec![None; n as usize];
    for s in &shards {
        if let Some(p) = seen[s.shard.0 as usize] {
            bail!(
                "{}: shard {}/{n} given twice (also {})",
                s.path.display(),
                s.shard.0,
                p.display()
            );
        }
        seen[s.shard.0 as usize] = Some(&s.path);
    }
    let missing: Vec<String> = (0..n)
        .filter(|&i| seen[i as usize].is_none())
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() {
        bail!(
            "shard(s) {} of the sweep of {} missing",
            missing.join(", "),
            first.settings.input
        );
    }
    let settings = first.settings.clone();
    let t = settings.ticks.len();
    let total = settings.configs.len() * t;
    let mut rows: Vec<Option<Row>> = vec![None; total];
    for s in &shards {
        let want = (0..total).filter(|k| k % n as usize == s.shard.0 as usize);
        let got: Vec<usize> = s.rows.iter().map(|r| r.0).collect();
        if !got.iter().copied().eq(want) {
            bail!(
                "{}: its rows are not the work items of shard {}/{n}",
                s.path.display(),
                s.shard.0
            );
        }
        for (k, r) in &s.rows {
            if r.config != settings.configs[k / t] || r.tick != settings.ticks[k % t] {
                bail!(
                    "{}: work item {k} is configuration {} tick {}, not {} tick {}",
                    s.path.display(),
                    r.config,
                    r.tick,
                    settings.configs[k / t],
                    settings.ticks[k % t]
                );
            }
            rows[*k] = Some(r.clone());
        }
    }
    // Each shard's adapter once, in shard order (one machine: one adapter).
    let mut adapters: Vec<&str> = Vec::new();
    let mut by_index: Vec<&Shard> = shards.iter().collect();
    by_index.sort_by_key(|s| s.shard.0);
    for s in by_index {
        if !s.adapter.is_empty() && !adapters.contains(&s.adapter.as_str()) {
            adapters.push(&s.adapter);
        }
    }
    let adapter = adapters.join(" / ");
    Ok((settings, adapter, rows.into_iter().flatten().collect()))
}
