//! The phoneme scheduler: the bounded, sorted store of the phonemes a live session knows, their
//! expressive weights as their audio arrives, and the viseme timeline built around the
//! sampling time.
//!
//! Rules it keeps (each tested in `tests/stream_session.rs`):
//! - **Order**: phonemes may arrive in any order, in chunks, ahead of the audio or late; they
//!   are kept sorted by start, then end, then symbol, so any arrival order gives the same
//!   schedule. A burst of arrivals is sorted once (O(N log N) for any order or overlap).
//! - **Late**: a phoneme whose onset (start − the longest onset) has passed when it arrives
//!   rises from the current weight at arrival, never jumping; it is counted.
//! - **Partial weights**: a phoneme's peak weight comes from the interval means of the frames
//!   that exist, recomputed as audio arrives, and is final once the audio reaches
//!   end + 50 ms + one hop, or once the audio is declared complete ([`Scheduler::set_complete`]).
//! - **Overlaps and duplicates**: overlapping phonemes each get their own curve and the curves
//!   of one viseme combine by maximum; an exact duplicate merges with its twin
//!   (the duplicate-merge habit), so it changes nothing.
//! - **Barge-in** (`cut`): later phonemes go, one spanning the cut ends there (or goes too
//!   when its curve already shows and the cut is within the longest onset of now; further
//!   ahead it is shortened as a late arrival), and what the mouth shows at that moment eases
//!   out over the offset.
//! - **Revisions**: a phoneme that a cut removed and that is added again with the same start
//!   and the same articulation before anything more is sampled (a recogniser or a live aligner
//!   replacing the tail it pushed, the growing last phone with a later end) keeps the arrival
//!   it had and is not counted late again; pushed after a sample, it is late as usual.
//! - **Bounded past, whole future**: the store holds `capacity` phonemes; what is forgotten is
//!   the past (phonemes wholly behind the history horizon). The future is never evicted: the
//!   session refuses a push that does not fit before anything is queued.
//! - **A window, not the whole line**: the viseme timeline is built from the phonemes around
//!   the sampling time ([`WINDOW_PHONEMES`] at most), so a 10-minute line costs no more per
//!   frame than a sentence. Inside the window's exact zone the timeline equals the one built
//!   from every phoneme; sampling outside it rebuilds the window there first.
//!
//! Nothing here allocates after [`Scheduler::new`]. Single-threaded: the session (or its
//! worker) owns it.

use std::cmp::Ordering;

use crate::analysis::{FrameHistory, StatsSnapshot};
use crate::bake::ModelConfig;
use crate::coarticulation::{Articulation, Timeline, Unit};
use crate::expressive::{phoneme_weight, WeightRange};
use crate::rig::SOURCE_COUNT;
use crate::viseme::Viseme;

/// How far around a plosive or fricative its F0 may be taken from (see [`peak_weight`]).
pub const F0_WIDEN_S: f64 = 0.05;

/// Phonemes the timeline is built from at once: the window around the sampling time.
pub const WINDOW_PHONEMES: usize = 256;

/// The window's exact zone reaches this far behind its centre...
const WINDOW_BACK_S: f64 = 2.0;
/// ... and this far ahead.
const WINDOW_AHEAD_S: f64 = 6.0;

/// Set in [`Stored::code`] once the phoneme's weight is final.
const SETTLED: u32 = 1 << 31;

/// The phonemes of the last cut remembered for [`Scheduler::add`]'s revision rule (a
/// recogniser's revision re-pushes one to three; the first ones after the cut are kept).
const REVISED_PHONEMES: usize = 32;

/// A cut this close to a phoneme's start or end is at it (a duration kept in f32 puts the end
/// of the phoneme before a pushed boundary a hair past that boundary).
const CUT_SLACK_S: f64 = 1e-3;

/// The expressive peak weight of one phoneme from the analysis frames (Eq. 1–2): F_p and I_p
/// are the interval means over the phoneme; an unvoiced plosive or fricative takes F_p from
/// the 50 ms around it.
pub fn peak_weight(
    what: &Articulation,
    start_s: f64,
    end_s: f64,
    history: &FrameHistory,
    stats: &StatsSnapshot,
    range: &WeightRange,
) -> f32 {
    let Articulation::Phone(phone) = what else {
        return range.w_neutral;
    };
    let means = history.interval(start_s, end_s);
    let mut f0 = means.f0_hz;
    if f0.is_none() && (phone.is_plosive() || phone.is_fricative()) {
        f0 = history.interval(start_s - F0_WIDEN_S, end_s + F0_WIDEN_S).f0_hz;
    }
    phoneme_weight(phone, f0, means.rms_db, stats, range)
}

/// A phoneme on its way to the scheduler: 16 bytes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Item {
    pub start_s: f64,
    pub dur_s: f32,
    /// [`Articulation::code`].
    pub code: u32,
}

impl Item {
    /// The item for `what` over `[start_s, end_s)`.
    pub fn new(what: Articulation, start_s: f64, end_s: f64) -> Item {
        Item {
            start_s,
            dur_s: (end_s - start_s) as f32,
            code: what.code(),
        }
    }

    /// The order the scheduler keeps phonemes in: start, then end, then symbol.
    pub fn order(a: &Item, b: &Item) -> Ordering {
        a.start_s
            .total_cmp(&b.start_s)
            .then(a.dur_s.total_cmp(&b.dur_s))
            .then(a.code.cmp(&b.code))
    }
}

/// A phoneme as the scheduler keeps it: 24 bytes, so a long line fits in little memory.
#[derive(Clone, Copy, Debug)]
struct Stored {
    start_s: f64,
    dur_s: f32,
    /// [`Articulation::code`], with [`SETTLED`] once the weight is final.
    code: u32,
    weight: f32,
    /// The curve may not rise before `start_s + late_s` (a late arrival); −∞ when in time.
    late_s: f32,
}

impl Stored {
    fn end_s(&self) -> f64 {
        self.start_s + f64::from(self.dur_s)
    }

    fn what(&self) -> Articulation {
        Articulation::from_code(self.code & !SETTLED).unwrap_or(Articulation::Viseme(Viseme::Rest))
    }

    fn settled(&self) -> bool {
        self.code & SETTLED != 0
    }

    fn set_settled(&mut self, settled: bool) {
        if settled {
            self.code |= SETTLED;
        } else {
            self.code &= !SETTLED;
        }
    }

    fn is_silence(&self) -> bool {
        match self.what() {
            Articulation::Phone(p) => p.is_silence(),
            Articulation::Viseme(v) => v == Viseme::Rest,
        }
    }

    fn unit(&self) -> Unit {
        let mut u = Unit::new(self.what(), self.start_s, self.end_s(), self.weight);
        if self.late_s.is_finite() {
            u.not_before_s = self.start_s + f64::from(self.late_s);
        }
        u
    }

    /// The store's order: start, then end, then symbol (never arrival order).
    fn order(a: &Stored, b: &Stored) -> Ordering {
        a.start_s
            .total_cmp(&b.start_s)
            .then(a.dur_s.total_cmp(&b.dur_s))
            .then((a.code & !SETTLED).cmp(&(b.code & !SETTLED)))
    }
}

/// What [`Scheduler::add`] did with a phoneme.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Added {
    /// Scheduled in time.
    InTime,
    /// Scheduled, but its onset had passed: it rises from the current weight.
    Late,
    /// A revision of a phoneme the last cut removed (the same start and articulation, before
    /// anything was sampled since the cut): scheduled with that phoneme's arrival, not counted
    /// as late.
    Revised,
    /// The store was full (the session's reservation prevents this).
    Full,
}

/// The phonemes of a live session and their timeline.
#[derive(Debug)]
pub struct Scheduler {
    model: ModelConfig,
    store: Vec<Stored>,
    /// Phonemes appended since the store was last sorted.
    unsorted: usize,
    /// Every phoneme before this index is settled.
    settled_upto: usize,
    /// The longest non-silent phoneme held (for the window's reach).
    max_dur_s: f64,
    window: Vec<Unit>,
    timeline: Timeline,
    /// Times at which the timeline equals the one built from every phoneme.
    zone: (f64, f64),
    dirty: bool,
    generation: u64,
    /// The audio is complete: partial weights are final.
    complete: bool,
    /// Whole-clip statistics in place of the running ones (the offline `--stats clip` mode).
    fixed_stats: Option<StatsSnapshot>,
    /// The history's `next_index` at the last [`Scheduler::settle`] that ran, while nothing
    /// else it reads has changed since (every mutation clears it): a settle with the same
    /// frames and the same phonemes computes the same weights, so it is skipped. Sampling
    /// between two drains (every bake frame, a game sampling faster than the hop) then costs
    /// nothing here.
    settled_for: Option<u64>,
    /// The phonemes the last [`Scheduler::cut`] removed: start, articulation code (without
    /// [`SETTLED`]) and `late_s`. One added again with the same start and code, before anything
    /// is sampled after the cut, is the same phoneme revised and keeps its `late_s`.
    revised: Vec<(f64, u32, f32)>,
    /// The `now_s` of the last cut: `revised` applies while nothing later has been sampled.
    revised_at: f64,
}

impl Scheduler {
    /// Room for `capacity` phonemes, all allocated now, and a timeline for
    /// [`WINDOW_PHONEMES`] of them.
    pub fn new(model: ModelConfig, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        let window = WINDOW_PHONEMES.min(capacity);
        Self {
            model,
            store: Vec::with_capacity(capacity),
            unsorted: 0,
            settled_upto: 0,
            max_dur_s: 0.0,
            window: Vec::with_capacity(window),
            timeline: Timeline::with_capacity(&model.coarticulation, window),
            zone: (f64::INFINITY, f64::NEG_INFINITY),
            dirty: false,
            generation: 0,
            complete: false,
            fixed_stats: None,
            settled_for: None,
            revised: Vec::with_capacity(REVISED_PHONEMES),
            revised_at: f64::NEG_INFINITY,
        }
    }

    /// The longest onset: a phoneme known less than this before its start is late.
    pub fn max_onset_s(&self) -> f64 {
        let c = &self.model.coarticulation;
        f64::from(c.onset_s.max(c.lip_heavy_onset_s))
    }

    fn max_offset_s(&self) -> f64 {
        let c = &self.model.coarticulation;
        f64::from(c.offset_s.max(c.lip_heavy_offset_s))
    }

    /// How far beyond the exact zone the window's phonemes must reach: a curve's onset and
    /// offset, the speech-rate window around a phoneme, the longest phoneme, and neighbours.
    fn reach_s(&self) -> f64 {
        0.5 * f64::from(self.model.coarticulation.rate_window_s)
            + self.max_onset_s()
            + self.max_offset_s()
            + self.max_dur_s
            + 0.25
    }

    /// Phonemes held.
    pub fn len(&self) -> usize {
        self.store.len()
    }

    /// Whether none is held.
    pub fn is_empty(&self) -> bool {
        self.store.is_empty()
    }

    /// Phonemes it can hold.
    pub fn capacity(&self) -> usize {
        self.store.capacity()
    }

    /// Adds a phoneme; `now_s` is the latest time sampled (−∞ before the first). Call
    /// [`Scheduler::sort`] after a burst of arrivals (the session does, once per drain).
    pub(crate) fn add(&mut self, item: Item, now_s: f64) -> Added {
        if self.store.len() == self.store.capacity() {
            return Added::Full;
        }
        let code = item.code & !SETTLED;
        let mut late_s = f32::NEG_INFINITY;
        let mut added = Added::InTime;
        if item.start_s - self.max_onset_s() < now_s {
            late_s = (now_s - item.start_s) as f32;
            added = Added::Late;
            // A revision (a cut, then the same phoneme pushed again, before anything more was
            // sampled) keeps the arrival of the phoneme it replaces: cut and pushed again at
            // every decoder step, a recogniser's growing last phone would otherwise rise again
            // from the current weight at each step (on human dev speech at 200 ms that cost 4
            // points of agreement). Of exact twins, the earliest arrival, as their merge shows.
            if now_s <= self.revised_at {
                let earliest = self
                    .revised
                    .iter()
                    .filter(|r| r.0 == item.start_s && r.1 == code)
                    .map(|r| r.2)
                    .reduce(f32::min);
                if let Some(earliest) = earliest {
                    late_s = late_s.min(earliest);
                    added = Added::Revised;
                }
            }
        }
        // Neutral until its audio arrives ([`Scheduler::settle`]).
        let stored = Stored {
            start_s: item.start_s,
            dur_s: item.dur_s,
            code,
            weight: self.model.weights.w_neutral,
            late_s,
        };
        if !stored.is_silence() {
            self.max_dur_s = self.max_dur_s.max(f64::from(item.dur_s));
        }
        self.store.push(stored);
        self.unsorted += 1;
        self.dirty = true;
        self.settled_for = None;
        added
    }

    /// Puts the phonemes added since the last call in order: one insertion for a single
    /// arrival, one in-place sort for a burst. No allocation.
    pub fn sort(&mut self) {
        match self.unsorted {
            0 => return,
            1 => {
                if let Some(last) = self.store.pop() {
                    let at = self
                        .store
                        .partition_point(|s| Stored::order(s, &last) != Ordering::Greater);
                    self.store.insert(at, last);
                    self.settled_upto = self.settled_upto.min(at);
                }
            }
            _ => {
                self.store.sort_unstable_by(Stored::order);
                self.settled_upto = 0;
            }
        }
        self.unsorted = 0;
    }

    /// Barge-in at `t_s`, seen at `now_s`: phonemes starting at or after `t_s` go, ones spanning
    /// it end there, and the mouth eases out from what it shows at `now_s`. The first
    /// `REVISED_PHONEMES` removed are remembered until the next cut (the revision rule of
    /// `Scheduler::add`). Returns how many phonemes were removed.
    pub fn cut(&mut self, t_s: f64, now_s: f64) -> usize {
        self.sort();
        if now_s.is_finite() && t_s <= now_s + self.max_onset_s() {
            // What the mouth shows now eases out from there.
            self.ensure_exact(now_s);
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
        let before = self.store.len();
        // A phoneme that spans the cut and whose curve may already show would jump where
        // shortening moves its apex: with the cut this close it goes (the release above eases
        // out what the mouth shows); with the cut further ahead it is shortened as if it
        // arrived now, so it rises from where the mouth is.
        let showing_before = now_s + self.max_onset_s();
        let cut_is_near = now_s.is_finite() && t_s <= showing_before;
        let revised = &mut self.revised;
        revised.clear();
        self.revised_at = now_s;
        let mut remember = |s: &Stored| {
            if revised.len() < REVISED_PHONEMES {
                revised.push((s.start_s, s.code & !SETTLED, s.late_s));
            }
        };
        self.store.retain_mut(|s| {
            if s.start_s >= t_s {
                remember(s);
                return false;
            }
            if s.end_s() > t_s + CUT_SLACK_S {
                let showing = now_s.is_finite() && s.start_s < showing_before;
                if t_s - s.start_s < CUT_SLACK_S || (showing && cut_is_near) {
                    remember(s);
                    return false;
                }
                s.dur_s = (t_s - s.start_s) as f32;
                s.set_settled(false);
                if showing {
                    s.late_s = s.late_s.max((now_s - s.start_s) as f32);
                }
            }
            true
        });
        self.store.sort_unstable_by(Stored::order);
        self.settled_upto = 0;
        self.dirty = true;
        self.settled_for = None;
        before - self.store.len()
    }

    /// Forgets phonemes that ended before `horizon_s`; returns how many. The work is batched:
    /// nothing moves until a few phonemes are due (or the store is nearly full).
    pub fn forget_before(&mut self, horizon_s: f64) -> usize {
        self.sort();
        self.timeline.drop_releases_before(horizon_s);
        let prefix = self.store.partition_point(|s| s.start_s < horizon_s);
        let nearly_full = self.store.len() + 16 >= self.store.capacity();
        if prefix < 32 && !nearly_full {
            return 0;
        }
        let before = self.store.len();
        let mut kept = 0;
        for i in 0..prefix {
            if let Some(&s) = self.store.get(i) {
                if s.end_s() >= horizon_s {
                    self.store[kept] = s;
                    kept += 1;
                }
            }
        }
        self.store.copy_within(prefix.., kept);
        self.store.truncate(before - (prefix - kept));
        let removed = before - self.store.len();
        if removed > 0 {
            self.settled_upto = self.settled_upto.saturating_sub(removed);
            self.max_dur_s = self
                .store
                .iter()
                .filter(|s| !s.is_silence())
                .map(|s| f64::from(s.dur_s))
                .fold(0.0, f64::max);
            self.dirty = true;
            self.settled_for = None;
        }
        removed
    }

    /// Declares the audio complete (`true`: every weight is final with the frames that exist)
    /// or continuing (`false`).
    pub fn set_complete(&mut self, complete: bool) {
        if complete != self.complete {
            self.settled_for = None;
        }
        self.complete = complete;
    }

    /// Whether the audio is declared complete.
    pub fn is_complete(&self) -> bool {
        self.complete
    }

    /// Uses fixed statistics for every weight (the paper's whole-clip mode), or the running
    /// ones again with `None`; every weight is recomputed.
    pub fn set_fixed_stats(&mut self, stats: Option<StatsSnapshot>) {
        self.fixed_stats = stats;
        self.unsettle_from(f64::NEG_INFINITY);
    }

    /// Marks the weights whose audio reaches `t_s` or later as not final (their frames were
    /// replaced).
    pub fn unsettle_from(&mut self, t_s: f64) {
        self.sort();
        let from = self
            .store
            .partition_point(|s| s.start_s < t_s - self.max_dur_s - 1.0);
        let reach = F0_WIDEN_S + 0.1;
        for s in self.store.iter_mut().skip(from) {
            if s.end_s() + reach >= t_s {
                s.set_settled(false);
            }
        }
        self.settled_upto = self.settled_upto.min(from);
        self.settled_for = None;
    }

    /// Recomputes the peak weights whose audio was incomplete, from `history`.
    pub fn settle(&mut self, history: &FrameHistory, hop_s: f64) {
        self.sort();
        if self.settled_for == Some(history.next_index()) {
            return;
        }
        let Some(latest) = history.latest_time_s() else {
            return;
        };
        let range = self.model.weights;
        let upto = self.store.partition_point(|s| s.start_s - F0_WIDEN_S <= latest);
        let (lo, hi) = (self.zone.0 - self.reach_s(), self.zone.1 + self.reach_s());
        let mut changed = false;
        let first = self.settled_upto.min(upto);
        let (fixed, complete) = (self.fixed_stats, self.complete);
        for s in self.store[first..upto].iter_mut().filter(|s| !s.settled()) {
            let what = s.what();
            let end = s.end_s();
            let stats = fixed.or_else(|| history.stats_at(end)).unwrap_or_default();
            let w = peak_weight(&what, s.start_s, end, history, &stats, &range);
            if w != s.weight {
                s.weight = w;
                if end >= lo && s.start_s <= hi {
                    changed = true;
                }
            }
            s.set_settled(complete || latest >= end + F0_WIDEN_S + hop_s);
        }
        while self.store.get(self.settled_upto).is_some_and(Stored::settled) {
            self.settled_upto += 1;
        }
        self.dirty |= changed;
        self.settled_for = Some(history.next_index());
    }

    /// Rebuilds the timeline if anything changed or `now_s` nears the edge of the window;
    /// returns whether it did.
    pub fn refresh(&mut self, now_s: f64) -> bool {
        self.sort();
        let centre = if now_s.is_finite() {
            now_s
        } else {
            self.store.first().map_or(0.0, |s| s.start_s)
        };
        let (lo, hi) = self.zone;
        let inside = centre >= lo && centre + 0.5 * WINDOW_AHEAD_S <= hi;
        if !self.dirty && inside {
            return false;
        }
        self.rebuild_window(centre);
        true
    }

    /// Makes the timeline exact at `t_s`, rebuilding the window around it if needed.
    pub fn ensure_exact(&mut self, t_s: f64) {
        self.sort();
        if self.dirty || !(t_s >= self.zone.0 && t_s <= self.zone.1) {
            self.rebuild_window(t_s);
        }
    }

    fn rebuild_window(&mut self, centre_s: f64) {
        let reach = self.reach_s();
        let mut lo = centre_s - WINDOW_BACK_S;
        let mut hi = centre_s + WINDOW_AHEAD_S;
        let first = self
            .store
            .partition_point(|s| s.start_s < lo - reach - self.max_dur_s);
        self.window.clear();
        for s in &self.store[first..] {
            if s.start_s > hi + reach {
                break;
            }
            if s.end_s() < lo - reach || s.is_silence() {
                continue;
            }
            if self.window.len() == self.window.capacity() {
                // More phonemes than the window holds: the exact zone ends before this one.
                hi = hi.min(s.start_s - reach);
                lo = lo.min(hi);
                break;
            }
            self.window.push(s.unit());
        }
        self.timeline.rebuild(&self.window);
        self.zone = (lo, hi);
        self.dirty = false;
        self.generation += 1;
    }

    /// Source weights at `t_s`: rebuilds the window there first when `t_s` is outside it.
    pub fn sample(&mut self, t_s: f64, out: &mut [f32; SOURCE_COUNT]) {
        if t_s.is_finite() && !(t_s >= self.zone.0 && t_s <= self.zone.1) {
            self.rebuild_window(t_s);
        }
        self.timeline.sample(t_s, out);
    }

    /// Bumped at every rebuild.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The current timeline (exact within [`Scheduler::zone`]).
    pub fn timeline(&self) -> &Timeline {
        &self.timeline
    }

    /// The times at which [`Scheduler::timeline`] is exact.
    pub fn zone(&self) -> (f64, f64) {
        self.zone
    }

    /// Every phoneme held, in order, as units with their current weights (allocating; for the
    /// offline bake's report).
    pub fn units(&self) -> Vec<Unit> {
        let mut sorted: Vec<Stored> = self.store.clone();
        sorted.sort_unstable_by(Stored::order);
        sorted.iter().map(Stored::unit).collect()
    }
}
