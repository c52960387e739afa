//! Mouth-shape profiles: one mean feature vector per profiled viseme in the normalised MFCC
//! space, a shared precision matrix (linear discriminant), class priors, and the speaker's
//! expected cepstral mean and speech level. Fitting, calibration and classification.

#![allow(
    clippy::needless_range_loop,
    reason = "matrix code reads clearer with explicit indices"
)]

use serde::{Deserialize, Serialize};

use super::defaults;
use super::features::{is_cep, FrontEnd, BASE, CENTRE, DIM, LEVEL_PRIOR_DB};
use super::{AudioOnlyError, CoarseClass, HOP_S, WINDOW_S};
use crate::viseme::Viseme;

/// The visemes that have a profile, in profile order. Tongue-only visemes (TTT, GK, L, N, RRR)
/// have none: the lips follow the neighbouring sounds there.
pub const PROFILED: [Viseme; PROFILE_COUNT] = [
    Viseme::Mmm,
    Viseme::Aaa,
    Viseme::Ahh,
    Viseme::Schwa,
    Viseme::Ehh,
    Viseme::Iee,
    Viseme::Ohh,
    Viseme::Uuu,
    Viseme::Fff,
    Viseme::Th,
    Viseme::Sss,
    Viseme::Ssh,
];

/// Number of profiled visemes.
pub const PROFILE_COUNT: usize = 12;

/// Frames of calibration speech at which a viseme's own measurement and the default profile
/// weigh the same (MAP adaptation of the mean).
const CALIBRATION_TAU_FRAMES: f32 = 8.0;

/// A labelled stretch of a recording: which viseme the speaker says from `start_s` to `end_s`
/// (seconds from the recording's first sample).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Label {
    /// The mouth shape being said. `Rest` and the tongue-only visemes are ignored.
    pub viseme: Viseme,
    /// Start, seconds.
    pub start_s: f64,
    /// End, seconds.
    pub end_s: f64,
}

/// A mono recording with its labels, for [`Profiles::fit`] and [`Profiles::calibrate`].
#[derive(Clone, Copy, Debug)]
pub struct LabelledRecording<'a> {
    /// Mono samples.
    pub samples: &'a [f32],
    /// Their rate, 8–192 kHz.
    pub sample_rate: u32,
    /// Labelled intervals, in any order; frames outside every label are not used.
    pub labels: &'a [Label],
}

/// The JSON form of [`Profiles`] (serde has no impls for arrays longer than 32).
#[derive(Serialize, Deserialize)]
struct Wire {
    means: Vec<Vec<f32>>,
    precision: Vec<Vec<f32>>,
    log_prior: Vec<f32>,
    cepstral_mean: Vec<f32>,
    level_db: f32,
}

fn copy_into(dst: &mut [f32], src: &[f32]) -> Result<(), AudioOnlyError> {
    if dst.len() != src.len() {
        return Err(AudioOnlyError::Profiles(
            "profiles JSON has arrays of the wrong length",
        ));
    }
    dst.copy_from_slice(src);
    Ok(())
}

/// Mouth-shape profiles for [`AudioOnly`](super::AudioOnly): built in ([`Profiles::default`]),
/// fitted from labelled speech ([`Profiles::fit`]), or adapted to one speaker
/// ([`Profiles::calibrate`]). Plain data (`Send + Sync`); save and load with
/// [`Profiles::to_json`] / [`Profiles::from_json`].
#[derive(Clone, Debug, PartialEq)]
pub struct Profiles {
    /// Mean normalised feature vector per [`PROFILED`] viseme.
    pub means: [[f32; DIM]; PROFILE_COUNT],
    /// Shared precision (inverse covariance) matrix of the features.
    pub precision: [[f32; DIM]; DIM],
    /// Natural-log prior per profiled viseme.
    pub log_prior: [f32; PROFILE_COUNT],
    /// The cepstral mean the running normalisation starts from (per-frame vector; the last
    /// entry, the level, is unused).
    pub cepstral_mean: [f32; BASE],
    /// The speech level (dBFS) the running level starts from.
    pub level_db: f32,
}

impl Default for Profiles {
    /// The built-in profiles, fitted on espeak-ng voices disjoint from the test voices
    /// (see `examples/audio_only_eval.rs`).
    fn default() -> Self {
        Profiles {
            means: defaults::MEANS,
            precision: defaults::PRECISION,
            log_prior: defaults::LOG_PRIOR,
            cepstral_mean: defaults::CEPSTRAL_MEAN,
            level_db: defaults::LEVEL_DB,
        }
    }
}

fn profile_index(v: Viseme) -> Option<usize> {
    PROFILED.iter().position(|&p| p == v)
}

fn label_at(labels: &[Label], t: f64) -> Option<usize> {
    labels
        .iter()
        .find(|l| t >= l.start_s && t < l.end_s)
        .and_then(|l| profile_index(l.viseme))
}

fn check(rec: &LabelledRecording<'_>) -> Result<(), AudioOnlyError> {
    if !super::SAMPLE_RATE_RANGE.contains(&rec.sample_rate) {
        return Err(AudioOnlyError::SampleRate(rec.sample_rate));
    }
    Ok(())
}

/// Runs the front end over a recording; calls `f(frame_time_s, features)` per frame.
fn frames(
    rec: &LabelledRecording<'_>,
    prior: &[f32; BASE],
    level_db: f32,
    cmn: bool,
    mut f: impl FnMut(f64, &super::features::Features),
) {
    let mut fe = FrontEnd::new(rec.sample_rate, WINDOW_S, HOP_S, prior, level_db);
    let mut k = 0u64;
    for &x in rec.samples {
        if let Some(feat) = fe.push(x, cmn) {
            f(k as f64 * f64::from(HOP_S), &feat);
            k += 1;
        }
    }
}

/// Inverts a symmetric positive-definite matrix (Gauss–Jordan with partial pivoting).
fn invert(m: &[[f64; DIM]; DIM]) -> Option<[[f64; DIM]; DIM]> {
    let mut a = *m;
    let mut inv = [[0.0f64; DIM]; DIM];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..DIM {
        let pivot = (col..DIM).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let p = a[col][col];
        for j in 0..DIM {
            a[col][j] /= p;
            inv[col][j] /= p;
        }
        for r in 0..DIM {
            if r != col {
                let f = a[r][col];
                if f != 0.0 {
                    for j in 0..DIM {
                        a[r][j] -= f * a[col][j];
                        inv[r][j] -= f * inv[col][j];
                    }
                }
            }
        }
    }
    Some(inv)
}

impl Profiles {
    /// Fits profiles from labelled speech of one or more speakers: the cepstral mean prior
    /// (pass 1), then per-viseme means of the normalised features and their pooled covariance
    /// (pass 2, through the same causal front end the runtime uses). This is how the built-in
    /// profiles were made. Allocates; not for the audio thread.
    ///
    /// # Errors
    /// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz,
    /// [`AudioOnlyError::Calibration`] when no labelled speech frame was found or the
    /// covariance is singular.
    pub fn fit(recordings: &[LabelledRecording<'_>]) -> Result<Profiles, AudioOnlyError> {
        let mut prior = [0.0f64; BASE];
        let mut level = 0.0f64;
        let mut n_prior = 0usize;
        for rec in recordings {
            check(rec)?;
            frames(rec, &[0.0; BASE], LEVEL_PRIOR_DB, false, |_, f| {
                if f.speech {
                    for (p, r) in prior.iter_mut().zip(&f.raw[CENTRE..]).take(BASE - 1) {
                        *p += f64::from(*r);
                    }
                    level += f64::from(f.level_db);
                    n_prior += 1;
                }
            });
        }
        if n_prior == 0 {
            return Err(AudioOnlyError::Calibration("no speech in the recordings"));
        }
        let mut cepstral_mean = [0.0f32; BASE];
        for (c, p) in cepstral_mean.iter_mut().zip(&prior) {
            *c = (p / n_prior as f64) as f32;
        }
        let level_db = (level / n_prior as f64) as f32;
        let mut sums = [[0.0f64; DIM]; PROFILE_COUNT];
        let mut counts = [0usize; PROFILE_COUNT];
        let mut outer = vec![[0.0f64; DIM]; DIM];
        for rec in recordings {
            frames(rec, &cepstral_mean, level_db, true, |t, f| {
                if let (true, Some(k)) = (f.speech, label_at(rec.labels, t)) {
                    counts[k] += 1;
                    for i in 0..DIM {
                        let xi = f64::from(f.normalised[i]);
                        sums[k][i] += xi;
                        for j in 0..DIM {
                            outer[i][j] += xi * f64::from(f.normalised[j]);
                        }
                    }
                }
            });
        }
        let total: usize = counts.iter().sum();
        if total < DIM * 4 {
            return Err(AudioOnlyError::Calibration("too few labelled speech frames"));
        }
        // Pooled within-class covariance: Σ x xᵀ − Σ_k n_k μ_k μ_kᵀ, over N.
        let mut means = [[0.0f32; DIM]; PROFILE_COUNT];
        let mut cov = [[0.0f64; DIM]; DIM];
        for (c, o) in cov.iter_mut().zip(&outer) {
            *c = *o;
        }
        for k in 0..PROFILE_COUNT {
            if counts[k] == 0 {
                continue;
            }
            let n = counts[k] as f64;
            for i in 0..DIM {
                means[k][i] = (sums[k][i] / n) as f32;
                for j in 0..DIM {
                    cov[i][j] -= sums[k][i] * sums[k][j] / n;
                }
            }
        }
        let mut trace = 0.0;
        for (i, row) in cov.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v /= total as f64;
            }
            trace += row[i];
        }
        for (i, row) in cov.iter_mut().enumerate() {
            row[i] += 1e-3 * trace / DIM as f64;
        }
        let inv = invert(&cov).ok_or(AudioOnlyError::Calibration("singular feature covariance"))?;
        let mut precision = [[0.0f32; DIM]; DIM];
        for (p, r) in precision.iter_mut().zip(&inv) {
            for (a, b) in p.iter_mut().zip(r) {
                *a = *b as f32;
            }
        }
        let mut log_prior = [0.0f32; PROFILE_COUNT];
        for (lp, &c) in log_prior.iter_mut().zip(&counts) {
            *lp = ((c as f32 + 1.0) / (total as f32 + PROFILE_COUNT as f32)).ln();
        }
        // A viseme never seen keeps the mean of all speech (it then rarely wins).
        for k in 0..PROFILE_COUNT {
            if counts[k] == 0 {
                means[k] = [0.0; DIM];
            }
        }
        Ok(Profiles {
            means,
            precision,
            log_prior,
            cepstral_mean,
            level_db,
        })
    }

    /// Adapts these profiles to one speaker from a short labelled recording ("say aaa, eee,
    /// ooo, mmm, sss … for a second or two each", or a read sentence with its phoneme labels).
    ///
    /// The speaker's raw feature mean per labelled viseme is measured; their cepstral offset
    /// is the frame-weighted mean difference from these profiles; each measured viseme's
    /// profile moves towards the speaker's (offset-corrected) mean in proportion to
    /// `n / (n + 8)` for `n` frames; unmeasured visemes keep their position relative to the
    /// offset. The running normalisation and speech level then start from the speaker's values.
    /// Allocates; not for the audio thread.
    ///
    /// # Errors
    /// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz;
    /// [`AudioOnlyError::Calibration`] when no labelled frame is speech.
    pub fn calibrate(&self, recordings: &[LabelledRecording<'_>]) -> Result<Profiles, AudioOnlyError> {
        let mut sums = [[0.0f64; DIM]; PROFILE_COUNT];
        let mut counts = [0usize; PROFILE_COUNT];
        let mut level = 0.0f64;
        let mut n_level = 0usize;
        for rec in recordings {
            check(rec)?;
            frames(rec, &self.cepstral_mean, self.level_db, false, |t, f| {
                if f.speech {
                    level += f64::from(f.level_db);
                    n_level += 1;
                    if let Some(k) = label_at(rec.labels, t) {
                        counts[k] += 1;
                        for (s, r) in sums[k].iter_mut().zip(&f.raw) {
                            *s += f64::from(*r);
                        }
                    }
                }
            });
        }
        let total: usize = counts.iter().sum();
        if total == 0 {
            return Err(AudioOnlyError::Calibration(
                "no labelled speech frames in the calibration recording",
            ));
        }
        // The speaker's cepstral offset (where their running mean will sit).
        let mut offset = [0.0f64; DIM];
        for k in 0..PROFILE_COUNT {
            for i in (0..DIM).filter(|&i| is_cep(i)) {
                offset[i] += sums[k][i] - counts[k] as f64 * f64::from(self.means[k][i]);
            }
        }
        for o in offset.iter_mut() {
            *o /= total as f64;
        }
        let mut out = self.clone();
        for k in 0..PROFILE_COUNT {
            if counts[k] == 0 {
                continue;
            }
            let n = counts[k] as f64;
            let w = n / (n + f64::from(CALIBRATION_TAU_FRAMES));
            for i in 0..DIM {
                let measured = sums[k][i] / n - offset[i];
                let d = f64::from(self.means[k][i]);
                out.means[k][i] = (d + w * (measured - d)) as f32;
            }
        }
        for i in 0..BASE - 1 {
            out.cepstral_mean[i] = offset[CENTRE + i] as f32;
        }
        if n_level > 0 {
            out.level_db = (level / n_level as f64) as f32;
        }
        Ok(out)
    }

    /// [`Profiles::calibrate`] from separate takes, one per viseme: `(Viseme::Aaa, &aaa)`,
    /// `(Viseme::Iee, &eee)`, `(Viseme::Uuu, &ooo)`, `(Viseme::Mmm, &mmm)`,
    /// `(Viseme::Sss, &sss)` … Each take is analysed on its own and labelled whole.
    ///
    /// # Errors
    /// As [`Profiles::calibrate`].
    pub fn calibrate_takes(
        &self,
        takes: &[(Viseme, &[f32])],
        sample_rate: u32,
    ) -> Result<Profiles, AudioOnlyError> {
        let labels: Vec<[Label; 1]> = takes
            .iter()
            .map(|(v, s)| {
                [Label {
                    viseme: *v,
                    start_s: 0.0,
                    end_s: s.len() as f64 / f64::from(sample_rate.max(1)),
                }]
            })
            .collect();
        let recs: Vec<LabelledRecording<'_>> = takes
            .iter()
            .zip(&labels)
            .map(|((_, s), l)| LabelledRecording {
                samples: s,
                sample_rate,
                labels: l,
            })
            .collect();
        self.calibrate(&recs)
    }

    /// Serialises to JSON (to store a player's calibration).
    pub fn to_json(&self) -> String {
        let wire = Wire {
            means: self.means.iter().map(|m| m.to_vec()).collect(),
            precision: self.precision.iter().map(|m| m.to_vec()).collect(),
            log_prior: self.log_prior.to_vec(),
            cepstral_mean: self.cepstral_mean.to_vec(),
            level_db: self.level_db,
        };
        serde_json::to_string(&wire).unwrap_or_default()
    }

    /// Parses [`Profiles::to_json`] output.
    ///
    /// # Errors
    /// [`AudioOnlyError::Profiles`] for malformed JSON or non-finite numbers.
    pub fn from_json(json: &str) -> Result<Profiles, AudioOnlyError> {
        let w: Wire =
            serde_json::from_str(json).map_err(|_| AudioOnlyError::Profiles("malformed profiles JSON"))?;
        let mut p = Profiles::default();
        if w.means.len() != PROFILE_COUNT || w.precision.len() != DIM {
            return Err(AudioOnlyError::Profiles(
                "profiles JSON has arrays of the wrong length",
            ));
        }
        for (d, s) in p.means.iter_mut().zip(&w.means) {
            copy_into(d, s)?;
        }
        for (d, s) in p.precision.iter_mut().zip(&w.precision) {
            copy_into(d, s)?;
        }
        copy_into(&mut p.log_prior, &w.log_prior)?;
        copy_into(&mut p.cepstral_mean, &w.cepstral_mean)?;
        p.level_db = w.level_db;
        p.validate()?;
        Ok(p)
    }

    /// Checks that every number is finite.
    ///
    /// # Errors
    /// [`AudioOnlyError::Profiles`] naming the problem.
    pub fn validate(&self) -> Result<(), AudioOnlyError> {
        let finite = self.means.iter().flatten().all(|v| v.is_finite())
            && self.precision.iter().flatten().all(|v| v.is_finite())
            && self.log_prior.iter().all(|v| v.is_finite())
            && self.cepstral_mean.iter().all(|v| v.is_finite())
            && self.level_db.is_finite();
        if finite {
            Ok(())
        } else {
            Err(AudioOnlyError::Profiles("profiles contain a non-finite number"))
        }
    }

    /// The discriminant in linear form for [`AudioOnly`](super::AudioOnly): per viseme,
    /// `w_k = P μ_k` and `b_k = −½ μ_kᵀ P μ_k + prior_weight · log π_k` (the quadratic term
    /// `−½ xᵀ P x` is common to every viseme and cancels in the softmax). Allocates.
    pub(crate) fn linear(&self, prior_weight: f32) -> Linear {
        let mut w = vec![[0.0f32; DIM]; PROFILE_COUNT];
        let mut b = [0.0f32; PROFILE_COUNT];
        for k in 0..PROFILE_COUNT {
            let mut q = 0.0f64;
            for i in 0..DIM {
                let s: f64 = (0..DIM)
                    .map(|j| f64::from(self.precision[i][j]) * f64::from(self.means[k][j]))
                    .sum();
                w[k][i] = s as f32;
                q += s * f64::from(self.means[k][i]);
            }
            b[k] = (-0.5 * q) as f32 + prior_weight * self.log_prior[k];
        }
        Linear { w, b }
    }

    /// The coarse class of profile `k`.
    pub(crate) fn class_of(k: usize) -> CoarseClass {
        CoarseClass::of(PROFILED[k]).unwrap_or(CoarseClass::Open)
    }
}

/// The linear discriminant of [`Profiles::linear`].
pub(crate) struct Linear {
    w: Vec<[f32; DIM]>,
    b: [f32; PROFILE_COUNT],
}

impl Linear {
    /// Score (log-posterior up to a common constant) per profiled viseme. Never allocates.
    pub(crate) fn scores(&self, x: &[f32; DIM], out: &mut [f32; PROFILE_COUNT]) {
        for ((o, w), b) in out.iter_mut().zip(&self.w).zip(&self.b) {
            *o = b + w.iter().zip(x).map(|(a, v)| a * v).sum::<f32>();
            if !o.is_finite() {
                *o = -1e30;
            }
        }
    }
}
