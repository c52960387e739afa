//! The phoneme scheduler: the bounded, sorted set of phonemes a live session knows, their
//! expressive weights as their audio arrives, and the viseme timeline built from them.
//!
//! Rules it keeps (each tested in `tests/stream_session.rs`):
//! - **Order**: phonemes may arrive in any order, in chunks, ahead of the audio or late; they
//!   are kept sorted by start (then end), so any arrival order gives the same schedule.
//! - **Late**: a phoneme whose onset (start − the longest onset) has passed when it arrives
//!   rises from the current weight at arrival, never jumping; it is counted.
//! - **Partial weights**: a phoneme's peak weight comes from the interval means of the frames
//!   that exist, recomputed as audio arrives, and is final once the audio reaches
//!   end + 50 ms + one hop (plus the analyzer's lookahead before that frame exists).
//! - **Overlaps and duplicates**: overlapping phonemes each get their own curve and the curves
//!   of one viseme combine by maximum; an exact duplicate merges with its twin
//!   (the duplicate-merge habit), so it changes nothing.
//! - **Barge-in** (`cut`): later phonemes go, one spanning the cut ends there, and what the mouth
//!   shows at that moment eases out over the offset.
//! - **Bounded**: at most `capacity` phonemes; beyond it the oldest goes (counted); phonemes
//!   wholly behind the history horizon are forgotten.
//!
//! Nothing here allocates after [`Scheduler::new`]. Single-threaded: the session (or its
//! worker) owns it.

use crate::analysis::FrameHistory;
use crate::bake::{peak_weight, ModelConfig};
use crate::coarticulation::{Articulation, Timeline, Unit};
use crate::rig::SOURCE_COUNT;
use crate::viseme::Viseme;

/// How far around a plosive or fricative its F0 may be taken from (see [`peak_weight`]).
pub const F0_WIDEN_S: f64 = 0.05;

#[derive(Clone, Copy, Debug)]
struct Tracked {
    unit: Unit,
    settled: bool,
}

/// What [`Scheduler::schedule`] did with a phoneme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Scheduled {
    /// It arrived after its onset.
    pub late: bool,
    /// The oldest phoneme was dropped to make room.
    pub evicted: bool,
}

/// The phonemes of a live session and their timeline.
#[derive(Debug)]
pub struct Scheduler {
    model: ModelConfig,
    units: Vec<Tracked>,
    unit_buf: Vec<Unit>,
    timeline: Timeline,
    dirty: bool,
    generation: u64,
}

impl Scheduler {
    /// Room for `capacity` phonemes, all allocated now.
    pub fn new(model: ModelConfig, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            model,
            units: Vec::with_capacity(capacity),
            unit_buf: Vec::with_capacity(capacity),
            timeline: Timeline::with_capacity(&model.coarticulation, capacity),
            dirty: false,
            generation: 0,
        }
    }

    /// The longest onset: a phoneme known less than this before its start is late.
    pub fn max_onset_s(&self) -> f64 {
        let c = &self.model.coarticulation;
        f64::from(c.onset_s.max(c.lip_heavy_onset_s))
    }

    /// Phonemes held.
    pub fn len(&self) -> usize {
        self.units.len()
    }

    /// Whether none is held.
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }

    /// Adds a phoneme; `now_s` is the latest time sampled (−∞ before the first).
    pub fn schedule(&mut self, what: Articulation, start_s: f64, end_s: f64, now_s: f64) -> Scheduled {
        let mut result = Scheduled::default();
        if self.units.len() == self.units.capacity() {
            // Bounded memory: the oldest phoneme goes.
            self.units.remove(0);
            result.evicted = true;
        }
        let mut unit = Unit::new(what, start_s, end_s, self.model.weights.w_neutral);
        if start_s - self.max_onset_s() < now_s {
            unit.not_before_s = now_s;
            result.late = true;
        }
        let at = self
            .units
            .partition_point(|t| (t.unit.start_s, t.unit.end_s) <= (start_s, end_s));
        self.units.insert(at, Tracked { unit, settled: false });
        self.dirty = true;
        result
    }

    /// Barge-in at `t_s`, seen at `now_s`.
    pub fn cut(&mut self, t_s: f64, now_s: f64) {
        if now_s.is_finite() && t_s <= now_s + self.max_onset_s() {
            // What the mouth shows now eases out from there.
            let mut current = [0.0f32; SOURCE_COUNT];
            self.timeline.sample(now_s, &mut current);
            let c = self.model.coarticulation;
            for v in Viseme::ALL.iter().skip(1) {
                let dur = if v.is_lip_heavy() {
                    c.lip_heavy_offset_s
                } else {
                    c.offset_s
                };
                self.timeline
                    .add_release(*v, now_s, current[v.index()], f64::from(dur));
            }
        }
        let first_after = self.units.partition_point(|x| x.unit.start_s < t_s);
        self.units.truncate(first_after);
        if let Some(last) = self.units.last_mut() {
            if last.unit.end_s > t_s {
                if t_s - last.unit.start_s >= 1e-3 {
                    last.unit.end_s = t_s;
                    last.settled = false;
                } else {
                    self.units.pop();
                }
            }
        }
        self.dirty = true;
    }

    /// Forgets phonemes that ended before `horizon_s`.
    pub fn forget_before(&mut self, horizon_s: f64) {
        let old = self.units.partition_point(|t| t.unit.end_s < horizon_s);
        if old > 0 {
            self.units.drain(..old);
            self.dirty = true;
        }
        self.timeline.drop_releases_before(horizon_s);
    }

    /// Recomputes the peak weights whose audio was incomplete, from `history`.
    pub fn settle(&mut self, history: &FrameHistory, hop_s: f64) {
        let Some(latest) = history.latest_time_s() else {
            return;
        };
        let range = self.model.weights;
        for t in self.units.iter_mut().filter(|t| !t.settled) {
            let u = &mut t.unit;
            let stats = history.stats_at(u.end_s).unwrap_or_default();
            let w = peak_weight(&u.what, u.start_s, u.end_s, history, &stats, &range);
            if w != u.weight {
                u.weight = w;
                self.dirty = true;
            }
            t.settled = latest >= u.end_s + F0_WIDEN_S + hop_s;
        }
    }

    /// Rebuilds the timeline if anything changed; returns whether it did.
    pub fn rebuild_if_changed(&mut self) -> bool {
        if !self.dirty {
            return false;
        }
        self.unit_buf.clear();
        self.unit_buf.extend(self.units.iter().map(|t| t.unit));
        self.timeline.rebuild(&self.unit_buf);
        self.dirty = false;
        self.generation += 1;
        true
    }

    /// Bumped at every rebuild.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The current timeline.
    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }
}
