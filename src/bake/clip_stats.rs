//! The paper's whole-clip statistics (`--stats clip`) as a streaming pre-pass over the audio,
//! holding a few numbers per phoneme instead of every frame.

use crate::analysis::{AnalyzerConfig, ConfigError, Frame, StatsSnapshot};
use crate::coarticulation::Articulation;

/// Running prefix sums of one clip's analysis, as [`crate::analysis::FrameHistory`] keeps them.
#[derive(Clone, Copy, Debug, Default)]
struct Totals {
    f0: f64,
    voiced: u64,
    db: f64,
    valid: u64,
}

/// The paper's whole-clip statistics in one streaming pass, holding a few numbers per phoneme
/// instead of every frame: the prefix sums are kept only at the frames where a phoneme's
/// interval starts or ends, and each phoneme's means are their differences, exactly as
/// [`crate::analysis::FrameHistory::interval`] computes them from a history of the whole clip.
pub(super) struct ClipStats {
    analyzer: crate::analysis::Analyzer,
    acc: ClipTotals,
}

/// What [`ClipStats`] keeps of the frames.
struct ClipTotals {
    hop_s: f64,
    /// Sorted, distinct frame indices whose totals are wanted (each interval's last frame and
    /// the one before its first).
    wanted: Vec<u64>,
    /// The totals at `wanted[..kept.len()]`.
    kept: Vec<Totals>,
    totals: Totals,
    frames: u64,
    voiced_frames: u64,
    /// Lowest and highest F0 and intensity of the voiced frames.
    voiced: Option<[f32; 4]>,
    last: Option<StatsSnapshot>,
}

/// The frames `[first, last]` [`crate::analysis::FrameHistory::interval`] averages for `[t0_s, t1_s]`.
fn interval_frames(hop_s: f64, t0_s: f64, t1_s: f64) -> Option<(u64, u64)> {
    if !(t0_s.is_finite() && t1_s.is_finite()) || hop_s <= 0.0 {
        return None;
    }
    let (t0, t1) = if t0_s <= t1_s { (t0_s, t1_s) } else { (t1_s, t0_s) };
    let mut first = (t0 / hop_s).ceil().max(0.0);
    let mut last = (t1 / hop_s).floor();
    if last < first {
        let mid = ((0.5 * (t0 + t1)) / hop_s).round().max(0.0);
        first = mid;
        last = mid;
    }
    Some((first.min(9.0e15) as u64, last.clamp(0.0, 9.0e15) as u64))
}

fn is_pause(what: &Articulation) -> bool {
    matches!(what, Articulation::Phone(p) if p.is_silence())
}

impl ClipStats {
    pub(super) fn new(
        analyzer: AnalyzerConfig,
        items: &[(Articulation, f64, f64)],
    ) -> Result<Self, ConfigError> {
        let hop_s = analyzer.hop_s;
        let mut wanted = Vec::with_capacity(2 * items.len());
        for (_, s, e) in items.iter().filter(|(w, _, _)| !is_pause(w)) {
            if let Some((first, last)) = interval_frames(hop_s, *s, *e) {
                if let Some(before) = first.checked_sub(1) {
                    wanted.push(before);
                }
                wanted.push(last);
            }
        }
        wanted.sort_unstable();
        wanted.dedup();
        Ok(ClipStats {
            analyzer: crate::analysis::Analyzer::new(analyzer)?,
            acc: ClipTotals {
                hop_s,
                kept: Vec::with_capacity(wanted.len()),
                wanted,
                totals: Totals::default(),
                frames: 0,
                voiced_frames: 0,
                voiced: None,
                last: None,
            },
        })
    }

    pub(super) fn push(&mut self, block: &[f32]) {
        let acc = &mut self.acc;
        self.analyzer.process(block, |f| acc.frame(f));
    }

    pub(super) fn finish(mut self, items: &[(Articulation, f64, f64)]) -> StatsSnapshot {
        let acc = &mut self.acc;
        self.analyzer.flush(|f| acc.frame(f));
        self.acc.snapshot(items)
    }
}

impl ClipTotals {
    fn frame(&mut self, f: &Frame) {
        let t = &mut self.totals;
        if f.valid {
            t.valid += 1;
            t.db += f64::from(f.rms_db);
            if f.voiced {
                t.voiced += 1;
                t.f0 += f64::from(f.f0_hz);
            }
        }
        if f.voiced {
            self.voiced_frames += 1;
            self.voiced = Some(match self.voiced {
                None => [f.f0_hz, f.f0_hz, f.rms_db, f.rms_db],
                Some([f0_lo, f0_hi, db_lo, db_hi]) => [
                    f0_lo.min(f.f0_hz),
                    f0_hi.max(f.f0_hz),
                    db_lo.min(f.rms_db),
                    db_hi.max(f.rms_db),
                ],
            });
        }
        self.last = Some(f.stats);
        if self.wanted.get(self.kept.len()) == Some(&self.frames) {
            self.kept.push(self.totals);
        }
        self.frames += 1;
    }

    /// The totals after frame `index` (< `frames`).
    fn at(&self, index: u64) -> Totals {
        if index + 1 >= self.frames {
            return self.totals;
        }
        match self.wanted.binary_search(&index) {
            Ok(i) => self.kept.get(i).copied().unwrap_or(self.totals),
            Err(_) => self.totals,
        }
    }

    fn snapshot(&self, items: &[(Articulation, f64, f64)]) -> StatsSnapshot {
        let profile = self.last.unwrap_or_default();
        let Some([f0_low, f0_high, db_low, db_high]) = self.voiced else {
            return profile;
        };
        let (mut f0s, mut dbs) = (Vec::new(), Vec::new());
        for (_, s, e) in items.iter().filter(|(w, _, _)| !is_pause(w)) {
            let Some((first, last)) = interval_frames(self.hop_s, *s, *e) else {
                continue;
            };
            if self.frames == 0 || first >= self.frames {
                continue;
            }
            let end = self.at(last.min(self.frames - 1));
            let base = match first.checked_sub(1) {
                Some(before) => self.at(before),
                None => Totals::default(),
            };
            let voiced = end.voiced.saturating_sub(base.voiced);
            let valid = end.valid.saturating_sub(base.valid);
            if voiced > 0 {
                f0s.push(((end.f0 - base.f0) / voiced as f64) as f32);
            }
            if valid > 0 {
                dbs.push(((end.db - base.db) / valid as f64) as f32);
            }
        }
        let mean = |v: &[f32], fallback: f32| {
            if v.is_empty() {
                fallback
            } else {
                v.iter().sum::<f32>() / v.len() as f32
            }
        };
        StatsSnapshot {
            f0_mean_hz: mean(&f0s, profile.f0_mean_hz),
            f0_low_hz: f0_low,
            f0_high_hz: f0_high,
            rms_mean_db: mean(&dbs, profile.rms_mean_db),
            rms_low_db: db_low,
            rms_high_db: db_high,
            speech_s: self.voiced_frames as f32 * 0.01,
        }
    }
}
