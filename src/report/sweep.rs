//! `report.html` of an `eyelight sweep` folder: the time-against-error
//! plot (its SVG, with the PNG linked), the configurations as a plain
//! table (the front first, then by time) and links to the tables.

use std::path::Path;

use super::Page;
use crate::plot::{style, Marks, Plot, Scale, Series};

/// The time-against-error plot of a sweep of `input` (a file name): the
/// `(configuration, minimum time per frame ms, HDR relative MSE)` points on
/// log axes, the Pareto front (indices into `points`) joined and labelled,
/// the reference noise's share `floor` of the relative MSE dashed.
pub fn front_plot(input: &str, points: &[(String, f64, f64)], front: &[usize], floor: f64) -> Plot {
    let all: Vec<(f64, f64)> = points.iter().map(|p| (p.1, p.2.max(1e-12))).collect();
    let mut on: Vec<(f64, f64, String)> = front
        .iter()
        .map(|&i| (all[i].0, all[i].1, points[i].0.clone()))
        .collect();
    on.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (on, labels): (Vec<(f64, f64)>, Vec<String>) =
        on.into_iter().map(|(x, y, l)| ((x, y), l)).unzip();
    let off: Vec<(f64, f64)> = (0..all.len())
        .filter(|i| !front.contains(i))
        .map(|i| all[i])
        .collect();
    let (x0, x1) = all.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let mut plot = Plot::new(
        &format!("eyelight sweep {input}: time against error"),
        "time per frame, minimum (ms, log scale)",
        "HDR relative MSE (log scale)",
    );
    plot.width = 1000;
    plot.height = 600;
    plot.x_scale = Scale::Log;
    plot.y_scale = Scale::Log;
    let floor = floor.max(1e-12);
    plot.series = vec![
        Series {
            label: "Pareto front".into(),
            color: style::PALETTE[3],
            dashed: false,
            points: on.clone(),
        },
        Series {
            label: "reference noise".into(),
            color: style::MUTED,
            dashed: true,
            points: vec![(x0 * 0.5, floor), (x1 * 2.0, floor)],
        },
    ];
    plot.marks = vec![
        Marks {
            label: "on the front".into(),
            color: style::PALETTE[3],
            radius: 4,
            points: on,
            labels,
        },
        Marks {
            label: "dominated".into(),
            color: style::PALETTE[4],
            radius: 3,
            points: off,
            labels: vec![],
        },
    ];
    plot
}

/// One configuration's row: its name, whether it is on the Pareto front,
/// and its cells in the order of `head`.
pub struct SweepRow {
    pub config: String,
    pub front: bool,
    pub time_min_ms: f64,
    pub cells: Vec<String>,
}

/// Writes `report.html` into `dir` (atomically): `title` and `note` at the
/// top, the plot `sweep.svg` (`w × h` pixels), the rows under `head`.
pub fn write(
    dir: &Path,
    title: &str,
    note: &str,
    (w, h): (u32, u32),
    head: &[&str],
    rows: &[SweepRow],
) -> anyhow::Result<()> {
    let mut pg = Page::new(title);
    pg.p(note);
    pg.figure(
        "sweep.svg",
        w,
        h,
        "time per frame against HDR relative MSE, the Pareto front joined",
        "Minimum time per frame against the HDR relative MSE (means over the ticks), log axes; \
         the front's configurations labelled (a label with no room is numbered and listed).",
        &[("sweep.png", "PNG"), ("sweep.svg", "SVG")],
    );
    let mut order: Vec<&SweepRow> = rows.iter().collect();
    order.sort_by(|a, b| {
        b.front
            .cmp(&a.front)
            .then(a.time_min_ms.total_cmp(&b.time_min_ms))
    });
    let mut head_all = vec!["configuration", "on the front"];
    head_all.extend_from_slice(head);
    let cells: Vec<Vec<String>> = order
        .iter()
        .map(|r| {
            let mut c = vec![r.config.clone(), if r.front { "yes" } else { "no" }.into()];
            c.extend(r.cells.iter().cloned());
            c
        })
        .collect();
    pg.h2("table", "Configurations");
    pg.table(&head_all, &cells);
    pg.h2("files", "Files");
    // The command writes these four (the table last, after this page).
    pg.raw(
        "<ul><li><a href=\"sweep.csv\">sweep.csv</a>: one row per configuration and tick</li>\
         <li><a href=\"sweep.md\">sweep.md</a>: the front's table in Markdown</li>\
         <li><a href=\"sweep.png\">sweep.png</a>, <a href=\"sweep.svg\">sweep.svg</a>: \
         the plot</li></ul>\n",
    );
    eyelight_hdr::write_atomic(&dir.join("report.html"), pg.finish().as_bytes())?;
    Ok(())
}
