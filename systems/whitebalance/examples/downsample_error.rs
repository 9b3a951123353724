//! The angular error of the downsampled filtered estimators against the
//! full frame: for every committed photograph (`assets/hdr/*.exr`, the
//! test charts Rec709.exr and XYZ.exr left out, and any the reader does not
//! decode) and the three filtered
//! estimators at their defaults (σ in downsampled pixels), the angle
//! between the white RGB of `EstimateOptions::downsample = k` and that of
//! k = 1, for k = 2, 4, 8; prints the mean, median and maximum over the
//! photographs as a Markdown table.
//!
//! `cargo run --profile test -p eyelight-whitebalance --example downsample_error`

use eyelight_hdr::{read_image, ReadOptions};
use eyelight_whitebalance::{estimate, EstimateOptions, Estimator, ImageView, Scratch};

fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    let dot: f64 = (0..3).map(|c| a[c] * b[c]).sum();
    let na = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nb = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    (dot / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hdr");
    let mut names: Vec<String> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".exr") && n != "Rec709.exr" && n != "XYZ.exr")
        .collect();
    names.sort();
    let all = Estimator::all_defaults();
    let filtered = [all[3], all[4], all[5]];
    let ks = [2u32, 4, 8];
    // errors[estimator][k] over the photographs.
    let mut errors = vec![vec![Vec::new(); ks.len()]; filtered.len()];
    let mut scratch = Scratch::default();
    let mut used = Vec::new();
    for name in &names {
        // Photographs the reader does not decode (MtTamNorth.exr: 2×2
        // subsampled chroma) are named and left out.
        let img = match read_image(&dir.join(name), &ReadOptions::default()) {
            Ok(img) => img,
            Err(e) => {
                eprintln!("{name}: left out ({e})");
                continue;
            }
        };
        used.push(name.as_str());
        let view = ImageView::new(img.width as usize, img.height as usize, &img.pixels)?;
        for (ei, est) in filtered.iter().enumerate() {
            let full = estimate(&view, est, &EstimateOptions::default(), &mut scratch)?;
            for (ki, &k) in ks.iter().enumerate() {
                let opts = EstimateOptions {
                    downsample: k,
                    ..EstimateOptions::default()
                };
                let down = estimate(&view, est, &opts, &mut scratch)?;
                let a = angle(full.rgb, down.rgb);
                eprintln!("{name} {} k = {k}: {a:.3}°", est.name());
                errors[ei][ki].push(a);
            }
        }
    }
    println!(
        "Angular error against k = 1, degrees, over {} photographs of assets/hdr ({}):\n",
        used.len(),
        used.join(", ")
    );
    println!("| estimator | k | mean | median | max |\n|---|---|---|---|---|");
    for (ei, est) in filtered.iter().enumerate() {
        for (ki, k) in ks.iter().enumerate() {
            let mut e = errors[ei][ki].clone();
            e.sort_by(f64::total_cmp);
            let mean = e.iter().sum::<f64>() / e.len() as f64;
            let median = if e.len() % 2 == 1 {
                e[e.len() / 2]
            } else {
                0.5 * (e[e.len() / 2 - 1] + e[e.len() / 2])
            };
            println!(
                "| {} | {k} | {mean:.3} | {median:.3} | {:.3} |",
                est.name(),
                e[e.len() - 1]
            );
        }
    }
    Ok(())
}
