//! `report.html` of an `eyelight sweep` folder: the time-against-error
//! plot (its SVG, with the PNG linked), the configurations as a plain
//! table (the front first, then by time) and links to the tables.

use std::path::Path;

use super::Page;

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
