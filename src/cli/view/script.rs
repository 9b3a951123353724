//! The viewer's input: key and mouse events per tick (from the window, or
//! from an input script), and the walker that turns them into a camera pose.
//!
//! Input script format (text, one event per line, `#` starts a comment):
//!
//! ```text
//! # TICK EVENT
//! 0 down W        # key W held from tick 0
//! 8 up W          # released before tick 8
//! 8 mouse 40 -10  # look: 40 px right, 10 px up (0.1° per px)
//! 9 press F       # down and up within the tick (a switch)
//! ```
//!
//! Ticks are in non-decreasing order; the events of tick k apply before
//! tick k runs. Keys: `W A S D` and `Up Down Left Right` (move), `Space`
//! and `C` (up and down in fly mode), `Shift` (run), `F` (fly mode on/off),
//! `H` (the HUD on/off), `G` (indirect light on/off), `O` (the next
//! tone-mapping operator), `B` (the next white-balance estimator), `P`
//! (adaptation frozen/running).

use std::path::Path;

use anyhow::{bail, Context, Result};

/// Walking speed, m/s: a comfortable adult walk (Bohannon 1997, "Comfortable
/// and maximum walking speed of adults aged 20-79 years", Age and Ageing 26:
/// 1.27-1.46 m/s by age and sex).
pub const WALK_M_S: f64 = 1.4;
/// `Shift` multiplies the speed by this.
pub const RUN_FACTOR: f64 = 3.0;
/// Mouse look, degrees per pixel of mouse motion.
pub const DEG_PER_PX: f64 = 0.1;
/// The pitch limit, degrees (the scenario format's ±89.9° keeps yaw defined).
pub const MAX_PITCH_DEG: f64 = 89.0;

/// A key the viewer reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Key {
    Forward,
    Back,
    Left,
    Right,
    Up,
    Down,
    Run,
    Fly,
    Hud,
    /// Switches that become the scenario's `changes`: indirect light on or
    /// off, the next tone-mapping operator, the next white-balance
    /// estimator, adaptation frozen or running.
    Gi,
    Operator,
    Estimator,
    Freeze,
}

impl Key {
    /// The key of a script's name (case-insensitive).
    pub fn parse(name: &str) -> Option<Key> {
        Some(match name.to_ascii_lowercase().as_str() {
            "w" | "up" => Key::Forward,
            "s" | "down" => Key::Back,
            "a" | "left" => Key::Left,
            "d" | "right" => Key::Right,
            "space" => Key::Up,
            "c" => Key::Down,
            "shift" => Key::Run,
            "f" => Key::Fly,
            "h" => Key::Hud,
            "g" => Key::Gi,
            "o" => Key::Operator,
            "b" => Key::Estimator,
            "p" => Key::Freeze,
            _ => return None,
        })
    }
}

/// One input event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    Down(Key),
    Up(Key),
    /// Down and up within one tick.
    Press(Key),
    /// Mouse motion, pixels (x right, y down).
    Mouse(f64, f64),
}

/// An input script: events by tick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InputScript {
    pub events: Vec<(u64, Event)>,
}

impl InputScript {
    /// Read a script file; errors name the file and the line.
    pub fn load(path: &Path) -> Result<InputScript> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read it", path.display()))?;
        InputScript::parse(&text).with_context(|| path.display().to_string())
    }

    /// Parse script text (see the module docs).
    pub fn parse(text: &str) -> Result<InputScript> {
        let mut events = Vec::new();
        let mut last = 0;
        for (i, raw) in text.lines().enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let n = i + 1;
            let words: Vec<&str> = line.split_whitespace().collect();
            let tick: u64 = words[0]
                .parse()
                .map_err(|_| anyhow::anyhow!("line {n}: '{}' is not a tick number", words[0]))?;
            if tick < last {
                bail!("line {n}: tick {tick} comes after tick {last} (ticks must not decrease)");
            }
            last = tick;
            let key = |w: Option<&&str>| -> Result<Key> {
                let w = w.ok_or_else(|| anyhow::anyhow!("line {n}: the event names no key"))?;
                Key::parse(w).ok_or_else(|| anyhow::anyhow!("line {n}: unknown key '{w}'"))
            };
            let event = match words.get(1).map(|w| w.to_ascii_lowercase()) {
                Some(w) if w == "down" => Event::Down(key(words.get(2))?),
                Some(w) if w == "up" => Event::Up(key(words.get(2))?),
                Some(w) if w == "press" => Event::Press(key(words.get(2))?),
                Some(w) if w == "mouse" => {
                    let num = |k: usize| -> Result<f64> {
                        words
                            .get(k)
                            .and_then(|s| s.parse::<f64>().ok())
                            .filter(|v| v.is_finite())
                            .ok_or_else(|| {
                                anyhow::anyhow!("line {n}: mouse takes two finite numbers (pixels)")
                            })
                    };
                    Event::Mouse(num(2)?, num(3)?)
                }
                Some(w) => bail!("line {n}: unknown event '{w}' (down, up, press or mouse)"),
                None => bail!("line {n}: a tick without an event"),
            };
            let extra = match event {
                Event::Mouse(..) => 4,
                _ => 3,
            };
            if words.len() > extra {
                bail!("line {n}: unexpected '{}'", words[extra]);
            }
            events.push((tick, event));
        }
        Ok(InputScript { events })
    }

    /// The events of `tick`, in file order.
    pub fn at(&self, tick: u64) -> impl Iterator<Item = Event> + '_ {
        let lo = self.events.partition_point(|(t, _)| *t < tick);
        self.events[lo..]
            .iter()
            .take_while(move |(t, _)| *t == tick)
            .map(|(_, e)| *e)
    }

    /// The last tick with an event (0 for an empty script).
    pub fn last_tick(&self) -> u64 {
        self.events.last().map_or(0, |(t, _)| *t)
    }
}

/// The walker: position, yaw and pitch (degrees, as the scenario's
/// `YawPitch` keys), the keys held, and the switches the keys toggle.
#[derive(Clone, Debug, PartialEq)]
pub struct Walker {
    /// Metres.
    pub position: [f64; 3],
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    /// Fly mode: move along the view direction, `Space`/`C` up and down;
    /// off: move in the horizontal plane at the eye height.
    pub fly: bool,
    pub hud: bool,
    held: Vec<Key>,
}

impl Walker {
    pub fn new(position: [f64; 3], yaw_deg: f64, pitch_deg: f64) -> Walker {
        Walker {
            position,
            yaw_deg,
            pitch_deg: pitch_deg.clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG),
            fly: false,
            hud: false,
            held: Vec::new(),
        }
    }

    fn toggle(&mut self, k: Key) {
        match k {
            Key::Fly => self.fly = !self.fly,
            Key::Hud => self.hud = !self.hud,
            _ => {}
        }
    }

    /// Apply one event: keys held or released, switches toggled on a key's
    /// press, mouse motion turning the view. Returns the key pressed (down
    /// when it was not, or pressed), for the switches the walker does not
    /// hold itself.
    pub fn apply(&mut self, e: Event) -> Option<Key> {
        match e {
            Event::Down(k) => {
                if !self.held.contains(&k) {
                    self.held.push(k);
                    self.toggle(k);
                    return Some(k);
                }
            }
            Event::Up(k) => self.held.retain(|h| *h != k),
            Event::Press(k) => {
                self.toggle(k);
                return Some(k);
            }
            Event::Mouse(dx, dy) => {
                // Mouse right turns right (yaw positive turns left).
                self.yaw_deg -= dx * DEG_PER_PX;
                self.pitch_deg =
                    (self.pitch_deg - dy * DEG_PER_PX).clamp(-MAX_PITCH_DEG, MAX_PITCH_DEG);
            }
        }
        None
    }

    fn holds(&self, k: Key) -> bool {
        self.held.contains(&k)
    }

    /// Move for `dt_s` seconds with the keys held: speed [`WALK_M_S`]
    /// (× [`RUN_FACTOR`] with `Shift`) along the sum of the held directions,
    /// normalised. Forward is `(−sin yaw, 0, −cos yaw)` walking and
    /// `(−sin yaw · cos pitch, sin pitch, −cos yaw · cos pitch)` flying
    /// (the scenario's convention, `eyelight_scene::scenario::camera`);
    /// right is `(cos yaw, 0, −sin yaw)`. No collision: the walker passes
    /// through walls. (The platform's `sin`/`cos`: the walk is replayed
    /// from the positions it recorded, never recomputed.)
    pub fn advance(&mut self, dt_s: f64) {
        let (yaw, pitch) = (self.yaw_deg.to_radians(), self.pitch_deg.to_radians());
        let (sy, cy) = yaw.sin_cos();
        let (sp, cp) = if self.fly {
            pitch.sin_cos()
        } else {
            (0.0, 1.0)
        };
        let fwd = [-sy * cp, sp, -cy * cp];
        let right = [cy, 0.0, -sy];
        let axis =
            |pos: Key, neg: Key| self.holds(pos) as i32 as f64 - self.holds(neg) as i32 as f64;
        let f = axis(Key::Forward, Key::Back);
        let r = axis(Key::Right, Key::Left);
        let u = if self.fly {
            axis(Key::Up, Key::Down)
        } else {
            0.0
        };
        let mut d: [f64; 3] = std::array::from_fn(|i| f * fwd[i] + r * right[i]);
        d[1] += u;
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len == 0.0 {
            return;
        }
        let speed = WALK_M_S
            * if self.holds(Key::Run) {
                RUN_FACTOR
            } else {
                1.0
            };
        for (p, d) in self.position.iter_mut().zip(d) {
            *p += d / len * speed * dt_s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_reads_its_events_in_order() {
        let s = InputScript::parse("# walk\n0 down W\n2 mouse 10 -5 # look\n2 up w\n3 press F\n")
            .unwrap();
        assert_eq!(
            s.events,
            vec![
                (0, Event::Down(Key::Forward)),
                (2, Event::Mouse(10.0, -5.0)),
                (2, Event::Up(Key::Forward)),
                (3, Event::Press(Key::Fly)),
            ]
        );
        assert_eq!(s.at(2).count(), 2);
        assert_eq!(s.at(1).count(), 0);
        assert_eq!(s.last_tick(), 3);
    }

    #[test]
    fn bad_lines_are_named() {
        for (text, needle) in [
            ("x down W", "line 1: 'x' is not a tick number"),
            ("3 down W\n1 up W", "line 2: tick 1 comes after tick 3"),
            ("0 down Q", "line 1: unknown key 'Q'"),
            ("0 jump", "line 1: unknown event 'jump'"),
            ("0 mouse 1", "line 1: mouse takes two finite numbers"),
            ("0 down W now", "line 1: unexpected 'now'"),
        ] {
            let e = InputScript::parse(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text:?}: {e}");
        }
    }

    #[test]
    fn walking_forward_for_one_second_covers_the_walking_speed() {
        // Yaw 90° looks along −X (the scenario's convention).
        let mut w = Walker::new([0.0, 1.6, 0.0], 90.0, 30.0);
        w.apply(Event::Down(Key::Forward));
        for _ in 0..4 {
            w.advance(0.25);
        }
        assert!((w.position[0] + 1.4).abs() < 1e-12, "{:?}", w.position);
        assert!(w.position[2].abs() < 1e-12 && w.position[1] == 1.6);
        // Diagonal: the same speed, not √2 times it.
        let mut w = Walker::new([0.0; 3], 0.0, 0.0);
        w.apply(Event::Down(Key::Forward));
        w.apply(Event::Down(Key::Right));
        w.advance(1.0);
        let d = (w.position[0].powi(2) + w.position[2].powi(2)).sqrt();
        assert!((d - WALK_M_S).abs() < 1e-12 && w.position[0] > 0.0 && w.position[2] < 0.0);
    }

    #[test]
    fn flying_follows_the_pitch_and_walking_keeps_the_height() {
        let mut w = Walker::new([0.0; 3], 0.0, 30.0);
        w.apply(Event::Press(Key::Fly));
        w.apply(Event::Down(Key::Forward));
        w.advance(1.0);
        assert!(
            (w.position[1] - 1.4 * 0.5).abs() < 1e-12,
            "{:?}",
            w.position
        );
        w.apply(Event::Press(Key::Fly));
        w.apply(Event::Down(Key::Up));
        let y = w.position[1];
        w.advance(1.0);
        assert_eq!(w.position[1], y);
    }

    #[test]
    fn the_mouse_turns_and_the_pitch_stops_at_its_limit() {
        let mut w = Walker::new([0.0; 3], 0.0, 0.0);
        w.apply(Event::Mouse(100.0, -2000.0));
        assert!((w.yaw_deg + 10.0).abs() < 1e-12);
        assert_eq!(w.pitch_deg, MAX_PITCH_DEG);
    }
}
