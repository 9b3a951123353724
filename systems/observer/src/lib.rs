//! One observer: the per-tick rules of an adapting eye, written once for
//! every host (the CPU world of `eyelight run`, `eyelight sequence`, the
//! GPU visual system `eyelight-gpu-visual`).
//!
//! An [`Observer`] holds the temporal state of one eye: the luminance
//! adaptation (an `eyelight_adapt::Adapter` of one model) and the temporal
//! white balance (an `eyelight_whitebalance::WhiteBalanceState`). Each tick
//! a host measures its frame (the stimulus: adapting luminances and the
//! metered histogram; the illuminant estimate) and calls
//! [`Observer::balance`] and [`Observer::adapt`] with the tick's [`Tick`];
//! the display step then reads the state: [`Observer::correction`] (the
//! von Kries matrix adapted white → target, applied to the HDR frame) and
//! [`Observer::adaptation`] (the cone and rod luminances the operator maps
//! with). [`Observer::display`] is that step on the CPU; the GPU visual
//! system runs the same two inputs through its shaders.
//!
//! The rules, the same for adaptation and white balance:
//!
//! - **first tick**: the state starts adapted to the first stimulus (the
//!   model's fixed point, `Adapter::new`; the white adapted to the
//!   estimate, or to D65 when the estimator fell back — no usable white),
//!   whatever `dt` and `cut` say: an eye that opens on a scene has no
//!   earlier scene to adapt from;
//! - **cut** (a camera cut): the state snaps to the new stimulus (the
//!   model's fixed point, `Adapter::cut`; the white to the estimate,
//!   `WhiteBalanceState::reset`, which keeps the adapted white when the
//!   estimate fell back);
//! - **otherwise**: one step of `dt` seconds (`Adapter::step`,
//!   `WhiteBalanceState::update`: a fallback estimate holds the white).
//!
//! `dt` is the tick's length in seconds; the models are frame-rate
//! independent (each solves its equations over `dt`).

use eyelight_adapt::{Adapter, ModelKind, Stimulus};
use eyelight_color::{ChromaticAdaptation, Vec3};
use eyelight_tonemap::{AdaptationLuminance, Frame, FrameContext, Pipeline};
use eyelight_whitebalance::{apply, Correction, Estimate, TemporalParams, WhiteBalanceState};

#[cfg(test)]
mod tests;

/// One tick of a host's clock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// Seconds since the last tick (ignored at the first tick and at a cut).
    pub dt: f64,
    /// A camera cut happens at this tick: the state snaps.
    pub cut: bool,
}

impl Tick {
    /// A tick `dt` seconds after the last, without a cut.
    pub fn step(dt: f64) -> Tick {
        Tick { dt, cut: false }
    }

    /// A camera cut.
    pub fn cut() -> Tick {
        Tick { dt: 0.0, cut: true }
    }
}

/// The temporal state of one eye and its rules (module doc).
#[derive(Clone, Debug)]
pub struct Observer {
    /// The adaptation model (`None`: the host adapts without one).
    model: Option<ModelKind>,
    /// The temporal white balance's parameters (`None`: no white balance).
    white_balance: Option<TemporalParams>,
    adapter: Option<Adapter>,
    white: Option<WhiteBalanceState>,
}

impl Observer {
    /// An eye that adapts with `model` (default parameters) and, with
    /// `white_balance`, balances with those temporal parameters; no state
    /// before the first tick.
    pub fn new(model: Option<ModelKind>, white_balance: Option<TemporalParams>) -> Observer {
        Observer {
            model,
            white_balance,
            adapter: None,
            white: None,
        }
    }

    /// The adaptation model.
    pub fn model(&self) -> Option<ModelKind> {
        self.model
    }

    /// The temporal white balance's parameters (`None`: no white balance).
    pub fn white_balance(&self) -> Option<&TemporalParams> {
        self.white_balance.as_ref()
    }

    /// The luminance adaptation advanced to `stimulus` by the rules of
    /// `tick` (module doc); `None` without a model.
    pub fn adapt(&mut self, stimulus: &Stimulus, tick: Tick) -> Option<&Adapter> {
        let kind = self.model?;
        self.adapter = Some(match self.adapter.take() {
            None => Adapter::new(kind, stimulus),
            Some(a) if tick.cut => a.cut(stimulus),
            Some(a) => a.step(stimulus, tick.dt),
        });
        self.adapter.as_ref()
    }

    /// The temporal white balance advanced to `estimate` by the rules of
    /// `tick` (module doc); `None` without white balance.
    pub fn balance(&mut self, estimate: &Estimate, tick: Tick) -> Option<&WhiteBalanceState> {
        let p = self.white_balance?;
        self.white = Some(match self.white.take() {
            None => WhiteBalanceState::adapted_to(estimate.xyz, &p)
                .filter(|_| estimate.fallback.is_none())
                .unwrap_or_else(|| WhiteBalanceState::d65(&p)),
            Some(s) if tick.cut => s.reset(estimate, &p),
            Some(s) => s.update(estimate, tick.dt, &p),
        });
        self.white.as_ref()
    }

    /// The adaptation state (`None` before the first tick or without a model).
    pub fn adapter(&self) -> Option<&Adapter> {
        self.adapter.as_ref()
    }

    /// The white-balance state (`None` before the first tick or without
    /// white balance).
    pub fn white_state(&self) -> Option<&WhiteBalanceState> {
        self.white.as_ref()
    }

    /// The cone and rod adaptation luminances the operator maps with, cd/m²
    /// (`None` before the first tick: the operator then adapts to the frame).
    pub fn adaptation(&self) -> Option<AdaptationLuminance> {
        self.adapter.as_ref().map(Adapter::adaptation)
    }

    /// The display step's white-balance correction: the von Kries matrix
    /// from the adapted white to `target` (XYZ) in `cat`
    /// (`WhiteBalanceState::correction`); `None` before the first tick or
    /// without white balance.
    pub fn correction(&self, target: Vec3, cat: &ChromaticAdaptation) -> Option<Correction> {
        self.white.as_ref().map(|w| w.correction(target, cat))
    }

    /// `pixels` (linear Rec.709) balanced in place by the correction to D65
    /// in the default CAT (`ChromaticAdaptation::default()`), the display
    /// step of the CPU hosts; `false` (pixels untouched) before the white
    /// balance has a state.
    pub fn correct_to_d65(&self, pixels: &mut [[f32; 3]]) -> bool {
        let d65 = eyelight_color::white::D65
            .to_xyz()
            .expect("D65 has a positive luminance");
        match self.correction(d65, &ChromaticAdaptation::default()) {
            Some(c) => {
                apply(&c.matrix_f32, pixels);
                true
            }
            None => false,
        }
    }

    /// The display step on the CPU, the specification of the GPU's:
    /// `pixels` (a `width × height` frame, cd/m²) balanced in place
    /// ([`Observer::correct_to_d65`]), then tone mapped by `pipeline` with
    /// the adaptation state into `out` (display values, linear; `alpha`:
    /// premultiplied colour, mapped as its straight colour and premultiplied
    /// again). `None` (nothing written) when the size does not match the
    /// pixels or `out`.
    pub fn display(
        &self,
        pipeline: &mut Pipeline,
        (width, height): (usize, usize),
        pixels: &mut [[f32; 3]],
        alpha: Option<&[f32]>,
        out: &mut [[f32; 3]],
    ) -> Option<FrameContext> {
        if Frame::new(width, height, pixels).is_none() || out.len() != pixels.len() {
            return None;
        }
        self.correct_to_d65(pixels);
        let frame = Frame::new(width, height, pixels)?;
        let adaptation = self.adaptation();
        Some(match alpha {
            Some(a) => pipeline.run_premultiplied(&frame, a, adaptation, out),
            None => pipeline.run(&frame, adaptation, out),
        })
    }

    /// The bits of the state for a digest: the adaptation model's state
    /// floats, then the white balance's (`WhiteBalanceState::state_bits`);
    /// empty parts before the first tick.
    pub fn state_bits(&self) -> Vec<u64> {
        let mut bits = self.adapter.as_ref().map_or(Vec::new(), |a| a.state_bits());
        if let Some(w) = &self.white {
            bits.extend(w.state_bits());
        }
        bits
    }

    /// Sets the state (a snapshot's restore); `None`: before the first tick.
    pub fn set_state(&mut self, adapter: Option<Adapter>, white: Option<WhiteBalanceState>) {
        self.adapter = adapter;
        self.white = white;
    }
}
