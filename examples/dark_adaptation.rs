//! The README's dark-adaptation figure: `ledda` and `pattanaik` after 10 min
//! of 1000 cd/m², log10 threshold against minutes of darkness, beside the
//! classic curve's landmarks (shaded: cone plateau after a few minutes,
//! rod-cone break at 7-10 min, full adaptation at 30-40 min).
//!
//! Run: `cargo run --release --example dark_adaptation [-- OUT.png]`
//! (default `docs/images/dark_adaptation.png`; its SVG beside it). The runs are the same
//! simulation as `eyelight adapt --stimulus 0:1000,600:0,3300:0 --hz 10`.

use std::path::PathBuf;

use eyelight::adapt::curve::{landmarks, DarkAdaptation};
use eyelight::adapt::ModelKind;
use eyelight::plot::{style, Band, Plot, Scale, Series};

fn main() -> anyhow::Result<()> {
    let out = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("docs/images/dark_adaptation.png"));
    let run = DarkAdaptation::default();
    let mut series = Vec::new();
    for (kind, color, dashed) in [
        (ModelKind::Ledda, style::CONE, false),
        (ModelKind::Pattanaik, style::ROD, true),
    ] {
        let samples = run.run(kind);
        let dark = run.dark_part(&samples);
        let before = samples
            .iter()
            .rev()
            .find(|s| s.t_ns < 600_000_000_000)
            .map(|s| s.readout.threshold.log10())
            .unwrap_or(f64::NAN);
        let l = landmarks(&dark, before);
        let fmt = |v: Option<f64>| v.map_or("-".to_owned(), |m| format!("{m:.1}"));
        println!(
            "{}: cone plateau {} min, rod-cone break {} min, full adaptation {} min; log10 threshold {:.2} → {:.2}",
            kind.name(),
            fmt(l.cone_plateau),
            fmt(l.rod_cone_break),
            fmt(l.full_adaptation),
            l.initial_log,
            l.final_log
        );
        let mut points = vec![(0.0, 10f64.powf(before))];
        points.extend(dark.iter().map(|(m, s)| (*m, s.readout.threshold)));
        series.push(Series {
            label: format!(
                "{} ({} / {} / {} min)",
                kind.name(),
                fmt(l.cone_plateau),
                fmt(l.rod_cone_break),
                fmt(l.full_adaptation)
            ),
            color,
            dashed,
            points,
        });
    }
    let band = |x0: f64, x1: f64, label: &str| Band {
        x0,
        x1,
        color: style::BAND,
        label: label.into(),
    };
    let mut plot = Plot::new(
        "Dark adaptation after 10 min at 1000 cd/m² (plateau / break / full)",
        "time in the dark (min)",
        "threshold (cd/m², log scale)",
    );
    plot.x_range = Some((0.0, 45.0));
    plot.y_scale = Scale::Log;
    plot.y_range = Some((1e-3, 1e3));
    plot.series = series;
    plot.bands = vec![
        band(2.0, 5.0, "cone plateau"),
        band(7.0, 10.0, "rod-cone break"),
        band(30.0, 40.0, "full"),
    ];
    plot.write_png(&out)?;
    println!("{}", out.display());
    Ok(())
}
