//! Running statistics of recent speech: mean and robust low/high of F0 and intensity over a
//! sliding window of voiced frames, blended with a voice profile (a prior worth a few seconds of
//! speech). These replace the paper's whole-clip F̄, F_min, F_max, Ī, I_min, I_max.
//!
//! Percentiles come from fixed histograms (25-cent F0 bins, 0.5 dB intensity bins) read through
//! cursors that move a few bins per push, so a push is O(1) amortised and a snapshot is a copy
//! (it is recomputed on each push, not on each read), with every buffer allocated at creation.

use super::profile::VoiceProfile;

/// Lowest F0 the histogram holds, in Hz.
const F0_BASE_HZ: f32 = 30.0;
/// F0 bins per octave (25 cents each).
const F0_BINS_PER_OCTAVE: f32 = 48.0;
/// F0 bins: 30 Hz to about 1.06 kHz.
const F0_BINS: usize = 248;
/// Lowest intensity the histogram holds, in dBFS.
const DB_BASE: f32 = -120.0;
/// Intensity bins per dB.
const DB_BINS_PER_DB: f32 = 2.0;
/// Intensity bins: −120 to +10 dBFS.
const DB_BINS: usize = 260;

/// How the low/high extremes are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extremes {
    /// The configured low/high percentiles (robust: one octave error does not move them).
    Percentile,
    /// Raw minimum and maximum, as in the paper.
    MinMax,
}

/// Whether old speech leaves the window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StatsMode {
    /// A sliding window of the most recent `window_s` seconds of voiced speech.
    Running,
    /// Everything seen so far stays (the paper's whole-clip statistics when read at the end).
    Unbounded,
}

/// Configuration of [`RunningStats`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct StatsConfig {
    /// Seconds of voiced speech in the window (silence and unvoiced frames do not count).
    pub window_s: f32,
    /// Low extreme percentile, 0–1 (with [`Extremes::Percentile`]).
    pub low_percentile: f32,
    /// High extreme percentile, 0–1 (with [`Extremes::Percentile`]).
    pub high_percentile: f32,
    /// Percentiles or raw min/max.
    pub extremes: Extremes,
    /// Sliding window or unbounded.
    pub mode: StatsMode,
    /// The speaker's profile: the prior that the window blends away from.
    pub voice: VoiceProfile,
}

impl Default for StatsConfig {
    fn default() -> Self {
        Self {
            window_s: 6.0,
            low_percentile: 0.05,
            high_percentile: 0.95,
            extremes: Extremes::Percentile,
            mode: StatsMode::Running,
            voice: VoiceProfile::AUTO,
        }
    }
}

/// The statistics at one moment: what Eq. 1–2 use as F̄, F_min, F_max, Ī, I_min, I_max.
#[derive(Clone, Copy, Debug, PartialEq, Default, serde::Serialize)]
pub struct StatsSnapshot {
    /// Mean F0 of the window (Hz), blended with the profile.
    pub f0_mean_hz: f32,
    /// Low F0 extreme (Hz).
    pub f0_low_hz: f32,
    /// High F0 extreme (Hz).
    pub f0_high_hz: f32,
    /// Mean intensity of voiced frames (dBFS RMS), blended with the profile.
    pub rms_mean_db: f32,
    /// Low intensity extreme (dBFS).
    pub rms_low_db: f32,
    /// High intensity extreme (dBFS).
    pub rms_high_db: f32,
    /// Seconds of voiced speech in the window.
    pub speech_s: f32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    f0_bin: u16,
    db_bin: u16,
    f0_hz: f32,
    rms_db: f32,
}

/// Where one quantile sits in a histogram: a bin and the count of all bins below it, kept
/// current as counts change so a query walks only the few bins the quantile moved.
#[derive(Clone, Copy, Debug, Default)]
struct Cursor {
    bin: usize,
    below: u64,
}

impl Cursor {
    /// Records that `hist[bin]` went up by one.
    fn added(&mut self, bin: usize) {
        if bin < self.bin {
            self.below += 1;
        }
    }

    /// Records that `hist[bin]` went down by one.
    fn removed(&mut self, bin: usize) {
        if bin < self.bin {
            self.below = self.below.saturating_sub(1);
        }
    }

    /// The value below which `q` (0–1) of the histogram's mass lies, in bin units,
    /// interpolating linearly inside the bin; `total` is the histogram's sum. The answer is the
    /// first bin whose cumulative count is non-zero and reaches `q · total`.
    fn quantile(&mut self, hist: &[u32], total: usize, q: f32) -> f32 {
        let target = (q.clamp(0.0, 1.0) * total as f32).max(0.0);
        let reaches = |cum: u64| cum > 0 && cum as f32 >= target;
        while let Some(&c) = hist.get(self.bin) {
            if reaches(self.below + u64::from(c)) {
                break;
            }
            self.below += u64::from(c);
            self.bin += 1;
        }
        while self.bin > 0 && reaches(self.below) {
            self.bin -= 1;
            let c = hist.get(self.bin).copied().unwrap_or(0);
            self.below = self.below.saturating_sub(u64::from(c));
        }
        match hist.get(self.bin) {
            Some(&c) if c > 0 => {
                let frac = ((target - self.below as f32) / c as f32).clamp(0.0, 1.0);
                self.bin as f32 + frac
            }
            _ => hist.len() as f32,
        }
    }
}

/// Sliding-window statistics of voiced frames. Single-threaded; `push` and `snapshot` never
/// allocate.
#[derive(Clone, Debug)]
pub struct RunningStats {
    config: StatsConfig,
    hop_s: f32,
    ring: Vec<Entry>,
    /// Slot the next entry goes to (the oldest entry once the ring is full).
    next: usize,
    len: usize,
    f0_hist: Vec<u32>,
    db_hist: Vec<u32>,
    f0_sum: f64,
    db_sum: f64,
    // Exact extremes for `Extremes::MinMax` in unbounded mode (a window would need a deque).
    f0_min: f32,
    f0_max: f32,
    db_min: f32,
    db_max: f32,
    /// Low and high quantile cursors of the F0 and the intensity histograms.
    f0_cursors: [Cursor; 2],
    db_cursors: [Cursor; 2],
    /// [`Self::observed`] and [`Self::snapshot`] as of the last push.
    observed: Option<StatsSnapshot>,
    snapshot: StatsSnapshot,
}

// The bins below floor the value, clamp it and cast it. Clamping first and letting the cast
// truncate gives the same bin (truncation is the floor for the non-negative values left, and
// NaN casts to 0 either way) without a call to `floorf` (x86-64's baseline has no rounding
// instruction).
fn f0_bin(f0: f32) -> u16 {
    let b = (f0 / F0_BASE_HZ).log2() * F0_BINS_PER_OCTAVE;
    b.clamp(0.0, (F0_BINS - 1) as f32) as u16
}

fn f0_bin_low_edge(bin: f32) -> f32 {
    F0_BASE_HZ * (bin / F0_BINS_PER_OCTAVE).exp2()
}

fn db_bin(db: f32) -> u16 {
    let b = (db - DB_BASE) * DB_BINS_PER_DB;
    b.clamp(0.0, (DB_BINS - 1) as f32) as u16
}

impl RunningStats {
    /// Creates the window for frames `hop_s` seconds apart, allocating it whole.
    pub fn new(config: StatsConfig, hop_s: f32) -> Self {
        let capacity = match config.mode {
            StatsMode::Running => ((config.window_s / hop_s).ceil() as usize).max(1),
            StatsMode::Unbounded => 0,
        };
        let mut stats = Self {
            config,
            hop_s,
            ring: vec![Entry::default(); capacity],
            next: 0,
            len: 0,
            f0_hist: vec![0; F0_BINS],
            db_hist: vec![0; DB_BINS],
            f0_sum: 0.0,
            db_sum: 0.0,
            f0_min: f32::INFINITY,
            f0_max: f32::NEG_INFINITY,
            db_min: f32::INFINITY,
            db_max: f32::NEG_INFINITY,
            f0_cursors: [Cursor::default(); 2],
            db_cursors: [Cursor::default(); 2],
            observed: None,
            snapshot: StatsSnapshot::default(),
        };
        stats.refresh();
        stats
    }

    /// Copies `other` into this window, which must have been made with the same
    /// configuration. No allocation (a derived `clone_from` would allocate).
    pub fn copy_from(&mut self, other: &RunningStats) {
        if self.ring.len() == other.ring.len() {
            self.ring.copy_from_slice(&other.ring);
        }
        self.f0_hist.copy_from_slice(&other.f0_hist);
        self.db_hist.copy_from_slice(&other.db_hist);
        self.config = other.config;
        self.hop_s = other.hop_s;
        self.next = other.next;
        self.len = other.len;
        self.f0_sum = other.f0_sum;
        self.db_sum = other.db_sum;
        self.f0_min = other.f0_min;
        self.f0_max = other.f0_max;
        self.db_min = other.db_min;
        self.db_max = other.db_max;
        self.f0_cursors = other.f0_cursors;
        self.db_cursors = other.db_cursors;
        self.observed = other.observed;
        self.snapshot = other.snapshot;
    }

    /// The configuration this window was made with.
    pub fn config(&self) -> &StatsConfig {
        &self.config
    }

    /// Forgets everything seen (the profile prior remains). No allocation.
    pub fn reset(&mut self) {
        self.next = 0;
        self.len = 0;
        self.f0_hist.fill(0);
        self.db_hist.fill(0);
        self.f0_sum = 0.0;
        self.db_sum = 0.0;
        self.f0_min = f32::INFINITY;
        self.f0_max = f32::NEG_INFINITY;
        self.db_min = f32::INFINITY;
        self.db_max = f32::NEG_INFINITY;
        self.f0_cursors = [Cursor::default(); 2];
        self.db_cursors = [Cursor::default(); 2];
        self.refresh();
    }

    /// Adds one voiced frame. Non-finite values are ignored. O(1), no allocation.
    pub fn push(&mut self, f0_hz: f32, rms_db: f32) {
        if !(f0_hz.is_finite() && f0_hz > 0.0 && rms_db.is_finite()) {
            return;
        }
        let entry = Entry {
            f0_bin: f0_bin(f0_hz),
            db_bin: db_bin(rms_db),
            f0_hz,
            rms_db,
        };
        let cap = self.ring.len();
        if cap > 0 {
            // Running mode: overwrite the oldest entry once the window is full.
            if self.len == cap {
                let old = self.ring[self.next];
                self.remove(old);
            } else {
                self.len += 1;
            }
            self.ring[self.next] = entry;
            self.next = (self.next + 1) % cap;
        } else {
            self.len += 1;
        }
        let (fb, db) = (usize::from(entry.f0_bin), usize::from(entry.db_bin));
        self.f0_hist[fb] += 1;
        self.db_hist[db] += 1;
        self.f0_cursors.iter_mut().for_each(|c| c.added(fb));
        self.db_cursors.iter_mut().for_each(|c| c.added(db));
        self.f0_sum += f64::from(f0_hz);
        self.db_sum += f64::from(rms_db);
        self.f0_min = self.f0_min.min(f0_hz);
        self.f0_max = self.f0_max.max(f0_hz);
        self.db_min = self.db_min.min(rms_db);
        self.db_max = self.db_max.max(rms_db);
        self.refresh();
    }

    fn remove(&mut self, old: Entry) {
        let (fb, db) = (usize::from(old.f0_bin), usize::from(old.db_bin));
        let f = &mut self.f0_hist[fb];
        if *f > 0 {
            *f -= 1;
            self.f0_cursors.iter_mut().for_each(|c| c.removed(fb));
        }
        let d = &mut self.db_hist[db];
        if *d > 0 {
            *d -= 1;
            self.db_cursors.iter_mut().for_each(|c| c.removed(db));
        }
        self.f0_sum -= f64::from(old.f0_hz);
        self.db_sum -= f64::from(old.rms_db);
    }

    /// Seconds of voiced speech currently in the window.
    pub fn speech_s(&self) -> f32 {
        self.len as f32 * self.hop_s
    }

    /// The statistics observed in the window alone, without the profile prior (`None` before any
    /// voiced frame).
    pub fn observed(&self) -> Option<StatsSnapshot> {
        self.observed
    }

    /// The statistics to use now: the window blended with the voice profile, each weighted by
    /// its seconds of speech (the profile counts as `prior_weight_s`). No allocation.
    pub fn snapshot(&self) -> StatsSnapshot {
        self.snapshot
    }

    /// Recomputes the cached [`Self::observed`] and [`Self::snapshot`] (after a push or reset).
    fn refresh(&mut self) {
        self.observed = self.compute_observed();
        self.snapshot = self.compute_snapshot();
    }

    fn compute_observed(&mut self) -> Option<StatsSnapshot> {
        if self.len == 0 {
            return None;
        }
        let n = self.len;
        let (q_low, q_high) = match self.config.extremes {
            Extremes::Percentile => (self.config.low_percentile, self.config.high_percentile),
            Extremes::MinMax => (0.0, 1.0),
        };
        let (f0_low, f0_high, db_low, db_high) =
            if self.config.extremes == Extremes::MinMax && self.config.mode == StatsMode::Unbounded {
                (self.f0_min, self.f0_max, self.db_min, self.db_max)
            } else {
                let [fl, fh] = &mut self.f0_cursors;
                let [dl, dh] = &mut self.db_cursors;
                (
                    f0_bin_low_edge(fl.quantile(&self.f0_hist, n, q_low)),
                    f0_bin_low_edge(fh.quantile(&self.f0_hist, n, q_high)),
                    DB_BASE + dl.quantile(&self.db_hist, n, q_low) / DB_BINS_PER_DB,
                    DB_BASE + dh.quantile(&self.db_hist, n, q_high) / DB_BINS_PER_DB,
                )
            };
        Some(StatsSnapshot {
            f0_mean_hz: (self.f0_sum / n as f64) as f32,
            f0_low_hz: f0_low,
            f0_high_hz: f0_high,
            rms_mean_db: (self.db_sum / n as f64) as f32,
            rms_low_db: db_low,
            rms_high_db: db_high,
            speech_s: self.speech_s(),
        })
    }

    fn compute_snapshot(&self) -> StatsSnapshot {
        let p = &self.config.voice;
        let prior = StatsSnapshot {
            f0_mean_hz: p.f0_mean_hz,
            f0_low_hz: p.f0_low_hz,
            f0_high_hz: p.f0_high_hz,
            rms_mean_db: p.rms_mean_db,
            rms_low_db: p.rms_low_db,
            rms_high_db: p.rms_high_db,
            speech_s: 0.0,
        };
        let Some(obs) = self.observed else {
            return prior;
        };
        let w_obs = obs.speech_s;
        let w_prior = p.prior_weight_s.max(0.0);
        let total = w_obs + w_prior;
        if total <= 0.0 {
            return obs;
        }
        let mix = |a: f32, b: f32| (a * w_prior + b * w_obs) / total;
        StatsSnapshot {
            f0_mean_hz: mix(prior.f0_mean_hz, obs.f0_mean_hz),
            f0_low_hz: mix(prior.f0_low_hz, obs.f0_low_hz),
            f0_high_hz: mix(prior.f0_high_hz, obs.f0_high_hz),
            rms_mean_db: mix(prior.rms_mean_db, obs.rms_mean_db),
            rms_low_db: mix(prior.rms_low_db, obs.rms_low_db),
            rms_high_db: mix(prior.rms_high_db, obs.rms_high_db),
            speech_s: w_obs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(window_s: f32, prior_weight_s: f32) -> StatsConfig {
        StatsConfig {
            window_s,
            voice: VoiceProfile {
                prior_weight_s,
                ..VoiceProfile::MALE
            },
            ..StatsConfig::default()
        }
    }

    #[test]
    fn starts_at_the_profile_and_blends_toward_observation() {
        let mut s = RunningStats::new(cfg(4.0, 2.0), 0.01);
        assert_eq!(s.snapshot().f0_mean_hz, VoiceProfile::MALE.f0_mean_hz);
        for _ in 0..200 {
            s.push(200.0, -20.0);
        }
        // 2 s observed at 200 Hz against a 2 s prior at 120 Hz: half way.
        let m = s.snapshot().f0_mean_hz;
        assert!((m - 160.0).abs() < 0.5, "{m}");
        assert!((s.observed().map(|o| o.f0_mean_hz).unwrap_or(0.0) - 200.0).abs() < 1e-3);
    }

    #[test]
    fn window_forgets_old_speech() {
        let mut s = RunningStats::new(cfg(1.0, 0.0), 0.01);
        for _ in 0..500 {
            s.push(100.0, -30.0);
        }
        for _ in 0..100 {
            s.push(300.0, -10.0);
        }
        let o = s.snapshot();
        assert!((o.f0_mean_hz - 300.0).abs() < 1e-3, "{o:?}");
        assert!((o.rms_mean_db + 10.0).abs() < 1e-3);
        assert!((o.speech_s - 1.0).abs() < 1e-4);
    }

    #[test]
    fn percentiles_resist_outliers_where_min_max_does_not() {
        let mut robust = RunningStats::new(cfg(10.0, 0.0), 0.01);
        let mut raw = RunningStats::new(
            StatsConfig {
                extremes: Extremes::MinMax,
                ..cfg(10.0, 0.0)
            },
            0.01,
        );
        for i in 0..1000 {
            // 150–250 Hz speech with 1 % octave errors at 2× the pitch.
            let f = 150.0 + (i % 100) as f32;
            let f = if i % 100 == 7 { 2.0 * f } else { f };
            robust.push(f, -20.0);
            raw.push(f, -20.0);
        }
        let r = robust.snapshot();
        let m = raw.snapshot();
        assert!(r.f0_high_hz < 260.0 && r.f0_high_hz > 235.0, "{r:?}");
        assert!(m.f0_high_hz > 300.0, "{m:?}");
        assert!(r.f0_low_hz > 150.0 && r.f0_low_hz < 160.0, "{r:?}");
    }

    /// The plain scan the cursors replace.
    fn quantile_scan(hist: &[u32], total: usize, q: f32) -> f32 {
        let target = (q.clamp(0.0, 1.0) * total as f32).max(0.0);
        let mut below = 0.0f32;
        for (i, &c) in hist.iter().enumerate() {
            let c = c as f32;
            if c > 0.0 && below + c >= target {
                return i as f32 + ((target - below) / c).clamp(0.0, 1.0);
            }
            below += c;
        }
        hist.len() as f32
    }

    #[test]
    fn cursors_match_a_full_scan() {
        for extremes in [Extremes::Percentile, Extremes::MinMax] {
            let config = StatsConfig {
                extremes,
                ..cfg(0.5, 0.0)
            };
            let mut s = RunningStats::new(config, 0.01);
            let mut seed = 12_345u32;
            for i in 0..3_000 {
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let u = (seed >> 8) as f32 / (1u32 << 24) as f32;
                // Slow drifts plus jumps, so the quantiles move both ways by many bins.
                let f0 = 80.0 + 300.0 * u * if (i / 400) % 2 == 0 { 0.3 } else { 1.0 };
                let db = -70.0 + 60.0 * u;
                s.push(f0, db);
                let o = s.observed().expect("pushed");
                let (ql, qh) = match extremes {
                    Extremes::Percentile => (0.05, 0.95),
                    Extremes::MinMax => (0.0, 1.0),
                };
                let n = s.len;
                assert_eq!(o.f0_low_hz, f0_bin_low_edge(quantile_scan(&s.f0_hist, n, ql)));
                assert_eq!(o.f0_high_hz, f0_bin_low_edge(quantile_scan(&s.f0_hist, n, qh)));
                assert_eq!(
                    o.rms_low_db,
                    DB_BASE + quantile_scan(&s.db_hist, n, ql) / DB_BINS_PER_DB
                );
                assert_eq!(
                    o.rms_high_db,
                    DB_BASE + quantile_scan(&s.db_hist, n, qh) / DB_BINS_PER_DB
                );
            }
        }
    }

    #[test]
    fn ignores_non_finite_frames() {
        let mut s = RunningStats::new(cfg(1.0, 0.0), 0.01);
        s.push(f32::NAN, -20.0);
        s.push(120.0, f32::INFINITY);
        assert!(s.observed().is_none());
        s.push(120.0, -20.0);
        assert!(s.snapshot().f0_mean_hz.is_finite());
    }
}
