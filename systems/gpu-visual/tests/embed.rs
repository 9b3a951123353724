//! Contract: `examples/embed.rs`, a host with its own device and its own
//! HDR renderer that uses only the public API, runs for a few frames on the
//! adapter the environment selects (lavapipe in CI): every frame's state is
//! finite, the sky darkens as the sun sets (the frame's log-average falls by
//! over a decade), the temporal adaptation follows it from behind (it lags
//! the frame: above the last frame's log-average), and the drawn target is
//! neither black nor white.

#[path = "../examples/embed.rs"]
mod embed;

#[test]
fn the_embedding_example_runs_and_adapts_to_the_sunset() {
    let hud = embed::run(12, 96, 54).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(hud.len(), 12);
    for h in &hud {
        assert!(
            h.log_average.is_finite() && h.cone_adaptation.is_finite(),
            "{h:?}"
        );
        assert!(
            h.white_x.is_finite() && h.white_x > 0.2 && h.white_x < 0.6,
            "{h:?}"
        );
    }
    let (first, last) = (&hud[0], &hud[11]);
    assert!(
        last.log_average < first.log_average / 10.0,
        "{first:?} → {last:?}"
    );
    assert!(last.cone_adaptation > last.log_average, "{last:?}");
    assert!(
        last.cone_adaptation < first.cone_adaptation,
        "{first:?} → {last:?}"
    );
    let top = last.top_row_mean.expect("read back");
    assert!(top > 2.0 && top < 253.0, "top row mean {top}");
}
