//! Per-pass GPU times of a frame from timestamp queries: a timestamp is written into the
//! command encoder between the frame's stages (`CommandEncoder::write_timestamp`, wgpu's
//! `TIMESTAMP_QUERY` + `TIMESTAMP_QUERY_INSIDE_ENCODERS`), resolved with the frame's readback
//! and read after it. A stage's time is the difference of the timestamps around it times the
//! queue's timestamp period (ns per tick, `Queue::get_timestamp_period`): the GPU's time for
//! the stage's commands, without the CPU's encoding and submission. An adapter without those
//! features gets no timer ([`PassTimer::new`] returns `None`) and a frame's
//! [`PassTimes::measured`] stays false; callers then time whole submits by wall clock.
//!
//! A stage split across two submits (the injection's counts are read between them,
//! `crate::gi`) is marked on both sides of the gap, and the gap (the device idle while the CPU
//! reads) is counted in no stage.

use std::sync::{Arc, Mutex};

use crate::context::{new_buffer, GpuContext, GpuError};

/// Most timestamps per frame.
const CAPACITY: u32 = 16;

/// The stages of a frame a timestamp closes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The frame's first timestamp (closes nothing).
    Start,
    /// Shadow maps, G-buffer and direct shading.
    Direct,
    /// Reflective shadow maps and camera surfels (or surface samples).
    Rsm,
    /// VPL and geometry-volume injection.
    Injection,
    /// The device idle between two submits of one frame (counted in no stage).
    Gap,
    /// LPV propagation.
    Propagation,
    /// Repacking of the volumes, the lookup and the composition into the HDR frame.
    Lookup,
}

/// GPU time per stage of one frame, ns (0 for a stage the frame skipped).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassTimes {
    /// Whether the times come from timestamp queries (false: the adapter has none, or the
    /// frame was not timed; every time is then 0).
    pub measured: bool,
    /// Shadow maps, G-buffer and direct shading.
    pub direct_ns: u64,
    /// Reflective shadow maps and camera surfels.
    pub rsm_ns: u64,
    /// Injection.
    pub injection_ns: u64,
    /// Propagation.
    pub propagation_ns: u64,
    /// Lookup and composition.
    pub lookup_ns: u64,
}

impl PassTimes {
    /// The sum of the stages, ns.
    pub fn total_ns(&self) -> u64 {
        self.direct_ns + self.rsm_ns + self.injection_ns + self.propagation_ns + self.lookup_ns
    }

    /// `(name, ms)` per stage, in frame order, for reports and CSV columns.
    pub fn stages_ms(&self) -> [(&'static str, f64); 5] {
        let ms = |ns: u64| ns as f64 * 1e-6;
        [
            ("direct", ms(self.direct_ns)),
            ("rsm", ms(self.rsm_ns)),
            ("injection", ms(self.injection_ns)),
            ("propagation", ms(self.propagation_ns)),
            ("lookup", ms(self.lookup_ns)),
        ]
    }

    /// Adds the time between two timestamps to the stage the second one closes.
    fn add(&mut self, stage: Stage, ns: u64) {
        match stage {
            Stage::Start | Stage::Gap => {}
            Stage::Direct => self.direct_ns += ns,
            Stage::Rsm => self.rsm_ns += ns,
            Stage::Injection => self.injection_ns += ns,
            Stage::Propagation => self.propagation_ns += ns,
            Stage::Lookup => self.lookup_ns += ns,
        }
    }
}

struct State {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// The stage each written timestamp closes, in order.
    marks: Vec<Stage>,
    /// Marks resolved into `readback` by the last [`PassTimer::resolve`].
    resolved: usize,
}

/// The timestamps of a frame, shared by the renderer's passes (a clone is the same timer).
#[derive(Clone)]
pub struct PassTimer {
    state: Arc<Mutex<State>>,
    /// ns per timestamp tick.
    period: f32,
}

impl PassTimer {
    /// A timer on `ctx`'s device, or `None` when the device cannot write timestamps between
    /// passes.
    pub fn new(ctx: &GpuContext) -> Option<PassTimer> {
        let need =
            wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        if !ctx.device.features().contains(need) {
            return None;
        }
        let d = &ctx.device;
        let set = d.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            // The last one is the scratch of `write`.
            count: CAPACITY + 1,
        });
        use wgpu::BufferUsages as U;
        let bytes = CAPACITY as u64 * 8;
        let resolve = new_buffer(d, "pass timestamps", bytes, U::QUERY_RESOLVE | U::COPY_SRC);
        let readback = new_buffer(d, "pass timestamps read", bytes, U::MAP_READ | U::COPY_DST);
        Some(PassTimer {
            state: Arc::new(Mutex::new(State {
                set,
                resolve,
                readback,
                marks: Vec::new(),
                resolved: 0,
            })),
            period: ctx.queue.get_timestamp_period(),
        })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        // A panic while holding the lock leaves plain data behind: keep using it.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Starts a frame: forgets the previous marks and writes the first timestamp.
    pub fn begin(&self, enc: &mut wgpu::CommandEncoder) {
        let mut s = self.lock();
        s.marks.clear();
        s.resolved = 0;
        write(enc, &s.set, 0);
        s.marks.push(Stage::Start);
    }

    /// Writes a timestamp that closes `stage` (ignored before [`Self::begin`] or when the
    /// frame's capacity is used up).
    pub fn mark(&self, enc: &mut wgpu::CommandEncoder, stage: Stage) {
        let mut s = self.lock();
        let i = s.marks.len() as u32;
        if i == 0 || i >= CAPACITY {
            return;
        }
        write(enc, &s.set, i);
        s.marks.push(stage);
    }

    /// Records the resolution of the frame's timestamps into `enc` (before its submit).
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        let mut s = self.lock();
        let count = s.marks.len() as u32;
        if count < 2 {
            s.resolved = 0;
            return;
        }
        enc.resolve_query_set(&s.set, 0..count, &s.resolve, 0);
        enc.copy_buffer_to_buffer(&s.resolve, 0, &s.readback, 0, count as u64 * 8);
        s.resolved = count as usize;
    }

    /// The stage times of the last resolved frame (waits for the GPU); unmeasured when
    /// nothing was resolved since the last read.
    pub fn read(&self, ctx: &GpuContext) -> Result<PassTimes, GpuError> {
        let mut s = self.lock();
        let count = s.resolved;
        if count < 2 {
            return Ok(PassTimes::default());
        }
        let bytes = ctx.read_mapped(&s.readback, count as u64 * 8)?;
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&bytes);
        s.resolved = 0;
        Ok(times_of(&ticks, &s.marks[..count], self.period))
    }
}

/// Writes timestamp `index`, then a scratch one that is never read: lavapipe takes a
/// timestamp's value only when its rasterizer next flushes (the flush a later timestamp
/// triggers), so without the second write a mark would read the time at the next mark and
/// move a stage's time into its neighbour. On other devices the extra write costs one query.
fn write(enc: &mut wgpu::CommandEncoder, set: &wgpu::QuerySet, index: u32) {
    enc.write_timestamp(set, index);
    enc.write_timestamp(set, CAPACITY);
}

/// The stage times from timestamps `ticks` (one per mark) at `period` ns per tick; a
/// timestamp earlier than the one before it (a counter that wrapped or a device that
/// reorders) gives that stage 0.
fn times_of(ticks: &[u64], marks: &[Stage], period: f32) -> PassTimes {
    let mut t = PassTimes {
        measured: true,
        ..PassTimes::default()
    };
    for i in 1..ticks.len().min(marks.len()) {
        let dt = ticks[i].saturating_sub(ticks[i - 1]);
        t.add(marks[i], (dt as f64 * period as f64).round() as u64);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stages_take_the_difference_to_the_previous_timestamp_and_gaps_count_nowhere() {
        let marks = [
            Stage::Start,
            Stage::Direct,
            Stage::Injection,
            Stage::Gap,
            Stage::Propagation,
            Stage::Lookup,
        ];
        // 2 ns per tick.
        let t = times_of(&[100, 110, 130, 1130, 1135, 1136], &marks, 2.0);
        assert!(t.measured);
        assert_eq!(
            (t.direct_ns, t.injection_ns, t.propagation_ns, t.lookup_ns),
            (20, 40, 10, 2)
        );
        assert_eq!(t.rsm_ns, 0);
        assert_eq!(t.total_ns(), 72);
        // A counter that went backwards gives 0, not a wrapped u64.
        let t = times_of(&[100, 90], &marks[..2], 1.0);
        assert_eq!(t.direct_ns, 0);
    }
}
