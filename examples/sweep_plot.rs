//! The sweeps' pictures from their committed tables: the time-against-error
//! plot `eyelight sweep` draws, from a `sweep.csv` (the configurations'
//! means over the ticks, the front as the table marks it, the reference
//! noise's share of the relative MSE averaged over the ticks).
//!
//! Run: `cargo run --profile test --example sweep_plot -- assets/sweeps/cornell.csv
//! cornell.gltf docs/images/sweep_cornell.png` (the SVG is written beside
//! the PNG).

use std::path::PathBuf;

use anyhow::{bail, Context};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [csv, name, out] = &args[..] else {
        bail!("usage: sweep_plot SWEEP.csv INPUT_NAME OUT.png");
    };
    let text = std::fs::read_to_string(csv).with_context(|| format!("{csv}: cannot read it"))?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|h| *h == n)
            .with_context(|| format!("{csv}: no column {n}"))
    };
    let (c, tick, t, e, fl, fr) = (
        col("config")?,
        col("tick")?,
        col("time_min_ms")?,
        col("hdr_rel_mse")?,
        col("reference_mse_floor")?,
        col("front")?,
    );
    // Per configuration, in the table's order: sums and count, on the front.
    let mut rows: Vec<(String, f64, f64, f64, bool)> = Vec::new();
    let mut floors = std::collections::BTreeMap::new();
    for l in lines.filter(|l| !l.is_empty()) {
        let f: Vec<&str> = l.split(',').collect();
        let num = |i: usize| -> anyhow::Result<f64> {
            f.get(i)
                .and_then(|v| v.parse().ok())
                .with_context(|| format!("{csv}: a bad cell in {l}"))
        };
        floors.insert(f[tick].to_owned(), num(fl)?);
        let (time, err, front) = (num(t)?, num(e)?, f.get(fr) == Some(&"true"));
        match rows.iter_mut().find(|r| r.0 == f[c]) {
            Some(r) => {
                r.1 += time;
                r.2 += err;
                r.3 += 1.0;
            }
            None => rows.push((f[c].to_owned(), time, err, 1.0, front)),
        }
    }
    let points: Vec<(String, f64, f64)> = rows
        .iter()
        .map(|r| (r.0.clone(), r.1 / r.3, r.2 / r.3))
        .collect();
    let front: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].4).collect();
    let floor = floors.values().sum::<f64>() / floors.len().max(1) as f64;
    let plot = eyelight::report::sweep::front_plot(name, &points, &front, floor);
    let out = PathBuf::from(out);
    plot.write_png(&out)?;
    println!(
        "{} ({} configurations, {} on the front)",
        out.display(),
        rows.len(),
        front.len()
    );
    Ok(())
}
