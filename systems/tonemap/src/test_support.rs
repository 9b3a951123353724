//! Helpers of the operators' unit tests: a context for a given eye state,
//! the hostile pixels every operator must survive, and one map call.

use crate::color::ColorOptions;
use crate::frame::{AdaptationLuminance, Frame, FrameContext, FrameStats};
use crate::ToneMapper;

pub(crate) fn context(cone: f64, rod: f64) -> FrameContext {
    FrameContext {
        stats: FrameStats {
            log_average: cone,
            min: 0.0,
            max: 1.0,
            p1: 0.0,
            p99: 1.0,
            min_positive: 0.0,
            delta: 1e-6,
            scotopic_log_average: Some(rod),
            adapting: cone,
            scotopic_adapting: Some(rod),
        },
        adaptation: AdaptationLuminance { cone, rod },
        color: ColorOptions::default(),
    }
}

/// Every hard case of the brief in one frame.
pub(crate) fn hostile_pixels() -> Vec<[f32; 3]> {
    let mut px = vec![
        [0.0; 3],
        [f32::NAN, 1.0, 1.0],
        [f32::INFINITY; 3],
        [f32::NEG_INFINITY; 3],
        [1.0, f32::INFINITY, 0.0],
        [-1.0, -2.0, -3.0],
        [-5.0, 1.0, 1.0],
        [1e-41, 1e-41, 1e-41],
        [f32::MIN_POSITIVE; 3],
        [f32::MAX, f32::MAX, f32::MAX],
        [3e38, 0.0, 0.0],
        [0.0, 0.0, 1e20],
    ];
    for e in -6..=8 {
        let l = 10f32.powi(e);
        px.push([l, l, l]);
        px.push([l * 0.9, l * 0.2, l * 0.05]);
        px.push([l * 1e20, l * 1e20, l * 1e20]);
    }
    px
}

pub(crate) fn map_with(
    op: &mut dyn ToneMapper,
    w: usize,
    h: usize,
    px: &[[f32; 3]],
    ctx: &FrameContext,
) -> Vec<[f32; 3]> {
    let frame = Frame::new(w, h, px).unwrap();
    let mut out = vec![[f32::NAN; 3]; px.len()];
    op.map(&frame, ctx, &mut out);
    out
}
