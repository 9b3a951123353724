//! Contract: the world replays bit for bit. Two runs of one scenario in one
//! process give the same digests at every tick; the world digest after a
//! fixed number of ticks of the bedroom scenario with the test renderer
//! equals a committed golden value; the simulation digest does not depend on
//! the renderer or its frame size (the world digest, which covers the eye's
//! state, does).

use eyelight::renderer::Renderer;
use eyelight::world::flat::FlatRenderer;
use eyelight::world::{load, Walkthrough};

fn scenario(name: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios")
        .join(name)
}

fn digests(name: &str, ticks: u64, renderer: Box<dyn Renderer>) -> Vec<(u64, u64)> {
    let (sc, scene) = load(&scenario(name)).unwrap();
    let mut w = Walkthrough::new(sc, scene, renderer).unwrap();
    (0..ticks)
        .map(|_| {
            let r = w.step().unwrap();
            (r.digests.simulation, r.digests.world)
        })
        .collect()
}

fn flat(width: u32, height: u32) -> Box<dyn Renderer> {
    Box::new(FlatRenderer { width, height })
}

#[test]
fn two_runs_give_identical_digests_at_every_tick() {
    for name in ["corridor.ron", "bedroom.ron", "orange_room.ron"] {
        let a = digests(name, 90, flat(16, 9));
        let b = digests(name, 90, flat(16, 9));
        assert_eq!(a, b, "{name}");
        // The state moves: digests are not all alike.
        let distinct: std::collections::BTreeSet<_> = a.iter().map(|d| d.1).collect();
        assert!(distinct.len() > 1, "{name}: the digest never changes");
    }
}

/// Bedroom, 300 ticks at 60 Hz (5 s: the lamp goes off at 4 s), test renderer
/// at 16×9. Re-mint (print `digests(...)` and paste) only when the digest's
/// coverage, the scenario, the test renderer or a model of the eye changes
/// on purpose — and say which in the commit. (Last re-minted when the
/// eye's stimulus became the adapting luminance, the log-average over the
/// pixels at or above the threshold of visibility, instead of the
/// log-average with δ, and the bedroom's operator became `photographic`.)
const GOLDEN: (u64, u64) = (300, 0x333d_39f4_7cf7_2e8a);

#[test]
fn the_bedroom_walkthrough_matches_its_golden_digest() {
    let d = digests("bedroom.ron", GOLDEN.0, flat(16, 9));
    let last = d.last().unwrap().1;
    assert_eq!(
        last, GOLDEN.1,
        "world digest after {} ticks: {last:#018x}",
        GOLDEN.0
    );
}

#[test]
fn the_simulation_digest_does_not_depend_on_the_renderer() {
    let a = digests("corridor.ron", 60, flat(16, 9));
    let b = digests("corridor.ron", 60, flat(40, 7));
    let sim = |v: &[(u64, u64)]| v.iter().map(|d| d.0).collect::<Vec<_>>();
    assert_eq!(sim(&a), sim(&b));
    // The eye sees other frames, so the world digest does differ.
    assert_ne!(a.last().unwrap().1, b.last().unwrap().1);
}
