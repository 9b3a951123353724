//! The fixed-timestep clock of the world.

use bevy_ecs::prelude::Resource;
use eyelight_scene::scenario::Clock;

/// Integer ticks with an integer-nanosecond step (the scenario's `step_ns`;
/// default 1/60 s rounded to 16 666 667 ns): the time of tick `n` is
/// `n · step`, never a sum of floats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Resource)]
pub struct SimClock {
    /// The tick the world is at; meaningful once `started`.
    pub tick: u64,
    pub clock: Clock,
    /// Whether the first tick (tick 0) has run.
    pub started: bool,
}

impl SimClock {
    pub fn new(clock: Clock) -> SimClock {
        SimClock {
            tick: 0,
            clock,
            started: false,
        }
    }

    /// Move to the next tick: the first advance goes to tick 0.
    pub fn advance(&mut self) {
        if self.started {
            self.tick += 1;
        } else {
            self.started = true;
        }
    }

    /// The time of the current tick, ns (saturating past `u64`, which a
    /// scenario of at most 86 400 s never reaches).
    pub fn t_ns(&self) -> u64 {
        self.clock.time_ns(self.tick).unwrap_or(u64::MAX)
    }

    /// The time of the previous tick, ns (`None` at tick 0).
    pub fn prev_t_ns(&self) -> Option<u64> {
        self.tick
            .checked_sub(1)
            .map(|p| self.clock.time_ns(p).unwrap_or(u64::MAX))
    }

    /// The step, seconds.
    pub fn dt_s(&self) -> f64 {
        self.clock.step_ns as f64 * 1e-9
    }
}
