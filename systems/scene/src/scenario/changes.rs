//! Changes of the stages' switches during a walk (what `eyelight view`'s
//! keys record): indirect light on or off, the tone-mapping operator, the
//! white-balance estimator, adaptation frozen or running.
//!
//! Each change holds from its time until a later change of the same
//! switch; before the first, the scenario's `stages` hold. The switches at a
//! time are a pure function of the integer time ([`Scenario::switches_at`]),
//! so a replay and a resumed run see them at the same ticks.

use serde::{Deserialize, Serialize};

use super::stages::{EstimatorName, Gi, OperatorName};
use super::time::Seconds;
use super::Scenario;

/// One change: the switches it names, from time `t` on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageChange {
    pub t: Seconds,
    /// Indirect light (the LPV) on or off; a scenario with `gi: Off` has
    /// none to turn on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gi: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operator: Option<OperatorName>,
    /// Another estimator of the white balance (its temporal state goes on);
    /// a scenario without white balance has none to change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<EstimatorName>,
    /// Adaptation frozen (the state holds) or running.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub freeze_adaptation: Option<bool>,
}

/// The switches in force at a time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StageSwitches {
    pub gi: bool,
    pub operator: String,
    /// `None`: no white balance.
    pub estimator: Option<String>,
    pub freeze_adaptation: bool,
}

impl StageChange {
    /// Whether the change names no switch.
    pub fn is_empty(&self) -> bool {
        self.gi.is_none()
            && self.operator.is_none()
            && self.estimator.is_none()
            && self.freeze_adaptation.is_none()
    }
}

impl Scenario {
    /// The switches at `t_ns`: the scenario's stages, then every change at
    /// or before `t_ns` in order.
    pub fn switches_at(&self, t_ns: u64) -> StageSwitches {
        let st = &self.stages;
        let mut s = StageSwitches {
            gi: st.renderer.gi != Gi::Off,
            operator: st.tonemap.operator.as_str().to_owned(),
            estimator: st
                .white_balance
                .estimator
                .as_ref()
                .map(|e| e.as_str().to_owned()),
            freeze_adaptation: false,
        };
        for c in self.changes.iter().take_while(|c| c.t.ns() <= t_ns) {
            if let Some(g) = c.gi {
                s.gi = g;
            }
            if let Some(o) = &c.operator {
                s.operator = o.as_str().to_owned();
            }
            if let Some(e) = &c.estimator {
                s.estimator = Some(e.as_str().to_owned());
            }
            if let Some(f) = c.freeze_adaptation {
                s.freeze_adaptation = f;
            }
        }
        s
    }
}
