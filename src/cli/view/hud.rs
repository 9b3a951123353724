//! The heads-up display: the eye's state, white balance, GI settings and
//! the last tick's stage times, drawn into the displayed picture (top left,
//! over a darkened box) in the project's font (DejaVu Sans through
//! ab_glyph, `crate::plot::caption`).

use super::Session;

/// Text height, pixels, and the line pitch.
const TEXT_PX: u32 = 11;
const LINE_PX: u32 = 13;

/// The HUD's lines for the session's last tick (empty before the first).
pub fn lines(s: &Session) -> Vec<String> {
    let Some(r) = &s.last else {
        return Vec::new();
    };
    let e = &r.eye;
    let m = &r.measurement;
    let st = &s.walk.scenario().stages;
    let g = &st.renderer;
    let sw = s.walk.scenario().switches_at(r.t_ns);
    let gi = match g.gi {
        eyelight_scene::scenario::Gi::Off => "GI off (the scenario's renderer has none)".to_owned(),
        _ => format!(
            "GI {}: LPV {} cascades of {}³, {} iterations, RSM {}²",
            if sw.gi { "on" } else { "off" },
            g.cascades,
            g.grid,
            g.iterations,
            g.rsm_size
        ),
    };
    let t = &r.timings;
    let mut times = format!(
        "ms: render {:.1}, measure {:.1}, display {:.1}",
        t.render_s * 1e3,
        t.measure_s * 1e3,
        t.display_s * 1e3
    );
    if let Some(f) = s.walk.rendered().filter(|f| f.report.gpu.measured) {
        let gpu: Vec<String> = f
            .report
            .gpu
            .stages_ms()
            .iter()
            .map(|(n, v)| format!("{n} {v:.1}"))
            .collect();
        times = format!("{times}; GPU {}", gpu.join(", "));
    }
    let w = &s.walker;
    vec![
        format!(
            "tick {} ({:.2} s), {} at ({:.2}, {:.2}, {:.2}) m",
            r.tick,
            r.t_ns as f64 * 1e-9,
            if w.fly { "flying" } else { "walking" },
            w.position[0],
            w.position[1],
            w.position[2]
        ),
        format!(
            "cone {:.3e} cd/m², rod {:.3e} scot. cd/m², threshold {:.3e} cd/m²",
            e.cone, e.rod, e.threshold
        ),
        format!(
            "white estimate ({:.4}, {:.4}), displayed ({:.4}, {:.4})",
            m.white_estimate[0], m.white_estimate[1], e.white[0], e.white[1]
        ),
        format!(
            "adaptation {}{}, operator {}, estimator {}",
            st.adaptation.model.as_str(),
            if sw.freeze_adaptation {
                " (frozen)"
            } else {
                ""
            },
            sw.operator,
            sw.estimator.as_deref().unwrap_or("none")
        ),
        gi,
        times,
    ]
}

/// Draw the HUD over `pixels` (`width × height`, sRGB): the lines' box at
/// half brightness, the text in light grey. Lines that do not fit are cut.
pub fn draw(s: &Session, pixels: &mut [[u8; 3]], width: u32, height: u32) {
    let lines = lines(s);
    let box_h = (lines.len() as u32 * LINE_PX + 6).min(height);
    for y in 0..box_h {
        for p in &mut pixels[(y * width) as usize..((y + 1) * width) as usize] {
            *p = p.map(|c| c / 2);
        }
    }
    let texts: Vec<(i32, i32, &str, crate::plot::Rgb)> = lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            (
                4,
                3 + (i as u32 * LINE_PX) as i32,
                l.as_str(),
                [235, 235, 235],
            )
        })
        .collect();
    let flat = pixels.as_flattened_mut();
    // The font is committed and parses (a test draws with it); a failure
    // here leaves the picture without text rather than ending the view.
    let _ = crate::plot::caption(flat, width, height, TEXT_PX, &texts);
}
