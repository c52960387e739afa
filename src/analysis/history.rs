//! A fixed-capacity history of analysis frames with O(1) interval means, for the per-phoneme
//! F_p and I_p of Eq. 1–2.

use super::analyzer::Frame;
use super::stats::StatsSnapshot;

/// Means of one interval of frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalMeans {
    /// Mean F0 of the voiced frames (Hz), `None` when none is voiced.
    pub f0_hz: Option<f32>,
    /// Mean intensity of the valid frames (dBFS), `None` when there are none.
    pub rms_db: Option<f32>,
    /// Voiced frames counted.
    pub voiced_frames: u32,
    /// Valid frames counted.
    pub frames: u32,
    /// False while frames of the interval are still to arrive (the means are partial).
    pub complete: bool,
}

#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    /// Running totals up to and including this frame.
    cum_f0: f64,
    cum_voiced: u64,
    cum_db: f64,
    cum_valid: u64,
    stats: StatsSnapshot,
    /// This frame's own contribution (0 when unvoiced / invalid).
    own_f0: f32,
    own_db: f32,
    own_voiced: bool,
    own_valid: bool,
}

impl Entry {
    fn without_own(&self) -> Entry {
        Entry {
            cum_f0: self.cum_f0 - f64::from(self.own_f0),
            cum_voiced: self.cum_voiced - u64::from(self.own_voiced),
            cum_db: self.cum_db - f64::from(self.own_db),
            cum_valid: self.cum_valid - u64::from(self.own_valid),
            ..*self
        }
    }
}

/// The most recent `capacity` frames, with prefix sums so that any interval's means cost O(1).
///
/// Single-threaded; [`FrameHistory::push`] and the queries never allocate.
#[derive(Clone, Debug)]
pub struct FrameHistory {
    hop_s: f64,
    ring: Vec<Entry>,
    /// Index of the next frame to arrive (frames `next - len .. next` are held).
    next: u64,
    len: usize,
    totals: Entry,
}

impl FrameHistory {
    /// A history of `capacity` frames spaced `hop_s` seconds apart (frame `k` at `k · hop_s`).
    pub fn new(hop_s: f64, capacity: usize) -> Self {
        Self {
            hop_s,
            ring: vec![Entry::default(); capacity.max(1)],
            next: 0,
            len: 0,
            totals: Entry::default(),
        }
    }

    /// Frames held at most.
    pub fn capacity(&self) -> usize {
        self.ring.len()
    }

    /// Index of the next frame expected; frames arrive in order.
    pub fn next_index(&self) -> u64 {
        self.next
    }

    /// Time of the newest frame held, if any.
    pub fn latest_time_s(&self) -> Option<f64> {
        (self.len > 0).then(|| (self.next - 1) as f64 * self.hop_s)
    }

    /// Empties the history.
    pub fn clear(&mut self) {
        self.next = 0;
        self.len = 0;
        self.totals = Entry::default();
    }

    /// Appends the next frame. Frames must arrive in index order; an out-of-order frame is
    /// ignored and `false` returned. O(1), no allocation.
    pub fn push(&mut self, frame: &Frame) -> bool {
        if frame.index != self.next {
            return false;
        }
        if frame.valid {
            self.totals.cum_valid += 1;
            self.totals.cum_db += f64::from(frame.rms_db);
            if frame.voiced {
                self.totals.cum_voiced += 1;
                self.totals.cum_f0 += f64::from(frame.f0_hz);
            }
        }
        self.totals.stats = frame.stats;
        self.totals.own_valid = frame.valid;
        self.totals.own_voiced = frame.valid && frame.voiced;
        self.totals.own_db = if frame.valid { frame.rms_db } else { 0.0 };
        self.totals.own_f0 = if self.totals.own_voiced { frame.f0_hz } else { 0.0 };
        let cap = self.ring.len();
        let slot = (self.next % cap as u64) as usize;
        if let Some(e) = self.ring.get_mut(slot) {
            *e = self.totals;
        }
        self.next += 1;
        self.len = (self.len + 1).min(cap);
        true
    }

    /// Appends `frame`, or, when its index is already held, replaces that frame and every later
    /// one (frames a provisional end-of-audio analysis emitted, now superseded by real audio).
    /// Returns the index of the first replaced frame. O(1), no allocation.
    pub fn push_or_replace(&mut self, frame: &Frame) -> Option<u64> {
        let mut replaced = None;
        if frame.index < self.next {
            let entry = self.entry(frame.index).copied()?;
            self.totals = entry.without_own();
            self.len -= (self.next - frame.index) as usize;
            self.next = frame.index;
            replaced = Some(frame.index);
        }
        self.push(frame);
        replaced
    }

    fn oldest(&self) -> u64 {
        self.next - self.len as u64
    }

    fn entry(&self, index: u64) -> Option<&Entry> {
        if self.len == 0 || index < self.oldest() || index >= self.next {
            return None;
        }
        self.ring.get((index % self.ring.len() as u64) as usize)
    }

    /// Means over the frames centred in `[t0_s, t1_s]` (or the single frame nearest the middle
    /// when the interval is shorter than a hop). Frames not yet arrived make the result
    /// partial (`complete == false`); frames older than the history are left out. O(1).
    pub fn interval(&self, t0_s: f64, t1_s: f64) -> IntervalMeans {
        let empty = IntervalMeans {
            f0_hz: None,
            rms_db: None,
            voiced_frames: 0,
            frames: 0,
            complete: false,
        };
        if !(t0_s.is_finite() && t1_s.is_finite()) || self.hop_s <= 0.0 {
            return empty;
        }
        let (t0, t1) = if t0_s <= t1_s { (t0_s, t1_s) } else { (t1_s, t0_s) };
        let mut first = (t0 / self.hop_s).ceil().max(0.0);
        let mut last = (t1 / self.hop_s).floor();
        if last < first {
            let mid = ((0.5 * (t0 + t1)) / self.hop_s).round().max(0.0);
            first = mid;
            last = mid;
        }
        // Clamp to 2^53 so the casts below stay exact for absurd times.
        let first = first.min(9.0e15) as u64;
        let last = last.clamp(0.0, 9.0e15) as u64;
        let complete = last < self.next;
        if self.len == 0 || first >= self.next {
            return IntervalMeans { complete, ..empty };
        }
        let first = first.max(self.oldest());
        let last = last.min(self.next - 1);
        let (Some(end), before) = (self.entry(last), first.checked_sub(1).and_then(|i| self.entry(i))) else {
            return IntervalMeans { complete, ..empty };
        };
        // The totals just before `first`: the previous entry's, or (when that one has left
        // the ring) `first`'s own totals minus its own contribution.
        let base = match before {
            Some(b) => *b,
            None => match self.entry(first) {
                Some(f) => f.without_own(),
                None => return IntervalMeans { complete, ..empty },
            },
        };
        means(&base, end, complete)
    }

    /// The running statistics as of the frame nearest `t_s` (clamped to the frames held), or
    /// `None` when the history is empty.
    pub fn stats_at(&self, t_s: f64) -> Option<StatsSnapshot> {
        if self.len == 0 || !t_s.is_finite() {
            return self.entry(self.next.wrapping_sub(1)).map(|e| e.stats);
        }
        let k = (t_s / self.hop_s).round().clamp(0.0, 9.0e15) as u64;
        let k = k.clamp(self.oldest(), self.next - 1);
        self.entry(k).map(|e| e.stats)
    }
}

fn means(base: &Entry, end: &Entry, complete: bool) -> IntervalMeans {
    let voiced = end.cum_voiced.saturating_sub(base.cum_voiced);
    let valid = end.cum_valid.saturating_sub(base.cum_valid);
    IntervalMeans {
        f0_hz: (voiced > 0).then(|| ((end.cum_f0 - base.cum_f0) / voiced as f64) as f32),
        rms_db: (valid > 0).then(|| ((end.cum_db - base.cum_db) / valid as f64) as f32),
        voiced_frames: voiced.min(u64::from(u32::MAX)) as u32,
        frames: valid.min(u64::from(u32::MAX)) as u32,
        complete,
    }
}
