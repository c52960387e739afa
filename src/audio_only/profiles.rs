//! Mouth-shape profiles: the classifier over the normalised MFCC features (see [`super::mlp`]),
//! class priors, each viseme's mean frame, and the speaker's expected cepstral mean and speech
//! level. Calibration and the JSON form; fitting from scratch is `lipsync_tools::train::fit`,
//! built on [`crate::training`].

#![allow(
    clippy::needless_range_loop,
    reason = "matrix code reads clearer with explicit indices"
)]

use std::fmt;
use std::sync::OnceLock;

use serde::{Deserialize, Serialize};

use super::features::{is_cep, FrontEnd, BASE, CENTRE, DIM};
use super::mlp::{train, Network, TrainOptions, HIDDEN};
use super::{AudioOnlyError, CalibrationProblem, CoarseClass, ProfilesProblem, HOP_S, WINDOW_S};
use crate::training::{label_at, labelled_frames, Frame, Normalisation};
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

/// A mono recording with its labels, for [`Profiles::calibrate`] (and the trainer in
/// `lipsync-tools`).
#[derive(Clone, Copy, Debug)]
pub struct LabelledRecording<'a> {
    /// Mono samples.
    pub samples: &'a [f32],
    /// Their rate, 8–192 kHz.
    pub sample_rate: u32,
    /// Labelled intervals, in any order; frames outside every label are not used.
    pub labels: &'a [Label],
}

/// The JSON form of [`Profiles`].
#[derive(Serialize, Deserialize)]
struct Wire {
    /// [`FORMAT`]: refuses profiles of another model.
    format: String,
    nets: Vec<Network>,
    log_prior: Vec<f32>,
    class_means: Vec<Vec<f32>>,
    cepstral_mean: Vec<f32>,
    level_db: f32,
}

/// The model the JSON describes (features, stacking, network shape).
const FORMAT: &str = "lipsync-audio-only/2 mfcc12+level x5 mlp128";

/// Most networks accepted in profiles JSON.
const MAX_NETWORKS: usize = 8;

/// The built-in profiles: `cargo run --release --example audio_only_eval -- --fit TRAIN EXTRA
/// MORE WARP` over the training sets of `scripts/make_audio_only_clips.sh` (980 espeak-ng clips
/// of 56 voices, none of them a test voice, and 1960 speed-perturbed copies). Generated; do not
/// edit.
const DEFAULT_JSON: &str = include_str!("default_profiles.json");

fn to_array<const N: usize>(v: &[f32]) -> Result<[f32; N], AudioOnlyError> {
    v.try_into()
        .map_err(|_| AudioOnlyError::Profiles(ProfilesProblem::WrongLength))
}

/// Mouth-shape profiles for [`AudioOnly`](super::AudioOnly): built in ([`Profiles::default`]),
/// fitted from labelled speech (`lipsync_tools::train::fit`), or adapted to one speaker
/// ([`Profiles::calibrate`]).
///
/// They hold a small classifier (three perceptrons, each with one hidden layer of 128 units
/// over the stacked features and a softmax over the [`PROFILED`] visemes, their posteriors
/// averaged), the class priors, each viseme's mean per-frame features (for calibration), and
/// the speaker's expected cepstral mean and speech level. Plain data (`Send + Sync`); save and
/// load with [`Profiles::to_json`] / [`Profiles::from_json`].
#[derive(Clone, PartialEq)]
pub struct Profiles {
    pub(crate) nets: Vec<Network>,
    /// Natural-log prior per profiled viseme.
    pub(crate) log_prior: [f32; PROFILE_COUNT],
    /// Mean raw per-frame features (c1…c12, level) per profiled viseme over the training speech.
    pub(crate) class_means: [[f32; BASE]; PROFILE_COUNT],
    /// The cepstral mean the running normalisation starts from (per-frame vector; the last
    /// entry, the level, is unused).
    pub(crate) cepstral_mean: [f32; BASE],
    /// The speech level (dBFS) the running level starts from.
    pub(crate) level_db: f32,
}

impl fmt::Debug for Profiles {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Profiles")
            .field("networks", &self.nets.len())
            .field("log_prior", &self.log_prior)
            .field("cepstral_mean", &self.cepstral_mean)
            .field("level_db", &self.level_db)
            .finish_non_exhaustive()
    }
}

impl Default for Profiles {
    /// The built-in profiles, fitted on espeak-ng voices disjoint from the test voices
    /// (see `examples/audio_only_eval.rs`). Parsed once per process, then cloned.
    fn default() -> Self {
        static DEFAULT: OnceLock<Profiles> = OnceLock::new();
        DEFAULT
            .get_or_init(|| Profiles::from_json(DEFAULT_JSON).expect("the built-in profiles parse"))
            .clone()
    }
}

fn check(rec: &LabelledRecording<'_>) -> Result<(), AudioOnlyError> {
    if !super::SAMPLE_RATE_RANGE.contains(&rec.sample_rate) {
        return Err(AudioOnlyError::SampleRate(rec.sample_rate));
    }
    Ok(())
}

/// Speaker adaptation in [`Profiles::calibrate`]: a fixed number of gentle steps, whatever the
/// length of the takes, pulled towards the profiles being adapted, with the loss over the
/// recorded visemes only, so that a few takes cannot unlearn the rest.
const CALIBRATION_STEPS: usize = 40;
const CALIBRATION_LEARNING_RATE: f32 = 3e-4;
const CALIBRATION_DECAY: f32 = 1e-2;

impl Profiles {
    /// The front end over one recording, for [`crate::training::frames`] (which is the
    /// documented way in: the front end is private to the audio-only mode).
    ///
    /// # Errors
    /// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz.
    #[doc(hidden)]
    pub fn training_frames(
        rec: &LabelledRecording<'_>,
        prior: &[f32; BASE],
        level_db: f32,
        normalisation: Normalisation,
        mut f: impl FnMut(&Frame),
    ) -> Result<(), AudioOnlyError> {
        check(rec)?;
        let mut fe = FrontEnd::new(rec.sample_rate, WINDOW_S, HOP_S, prior, level_db);
        if normalisation == Normalisation::Fixed {
            fe.freeze_mean();
        }
        let cmn = normalisation != Normalisation::Off;
        let mut k = 0u64;
        for &x in rec.samples {
            if let Some(feat) = fe.push(x, cmn) {
                let mut raw = [0.0; BASE];
                raw.copy_from_slice(&feat.raw[CENTRE..CENTRE + BASE]);
                f(&Frame {
                    time_s: k as f64 * f64::from(HOP_S),
                    speech: feat.speech,
                    level_db: feat.level_db,
                    raw,
                    normalised: feat.normalised,
                });
                k += 1;
            }
        }
        Ok(())
    }

    /// Adapts these profiles to one speaker from a short labelled recording ("say aaa, eee,
    /// ooo, mmm, sss … for a second or two each", or a read sentence with its phoneme labels).
    ///
    /// The speaker's cepstral offset is measured as the frame-weighted difference between their
    /// frames and each labelled viseme's mean frame in these profiles, so it does not depend on
    /// which visemes were recorded; the running normalisation, the mean frames and the speech
    /// level then move to the speaker's values (so calibrating a calibration again from the
    /// same speaker finds no further offset). The classifier is then trained for a fixed 40
    /// steps on the labelled frames, normalised by the speaker's mean, with the loss over the
    /// recorded visemes only and every weight pulled towards these profiles', so that long
    /// takes of a few shapes cannot unlearn the others. Deterministic. A read sentence with its
    /// phoneme labels helps most (75.2 → 78.8 % on the held-out voices); five single-shape takes
    /// help a little (76.1 %). Allocates, about 50 ms; not for the audio thread.
    ///
    /// # Errors
    /// [`AudioOnlyError::SampleRate`] for a rate outside 8–192 kHz;
    /// [`AudioOnlyError::Calibration`] when no labelled frame is speech.
    pub fn calibrate(&self, recordings: &[LabelledRecording<'_>]) -> Result<Profiles, AudioOnlyError> {
        let mut offset = [0.0f64; BASE];
        let mut n = 0usize;
        let mut level = 0.0f64;
        let mut n_level = 0usize;
        for rec in recordings {
            crate::training::frames(rec, &self.cepstral_mean, self.level_db, Normalisation::Off, |f| {
                if f.speech {
                    level += f64::from(f.level_db);
                    n_level += 1;
                    if let Some(k) = label_at(rec.labels, f.time_s) {
                        n += 1;
                        for i in (0..BASE).filter(|&i| is_cep(i)) {
                            offset[i] += f64::from(f.raw[i] - self.class_means[k][i]);
                        }
                    }
                }
            })?;
        }
        if n == 0 {
            return Err(AudioOnlyError::Calibration(CalibrationProblem::NoLabelledSpeech));
        }
        // The speaker's frames sit `offset` away from these profiles' mean frames; move both the
        // normalisation's start and the mean frames, so that calibrating again from the same
        // speaker finds no further offset.
        let mut out = self.clone();
        for i in (0..BASE).filter(|&i| is_cep(i)) {
            let o = (offset[i] / n as f64) as f32;
            out.cepstral_mean[i] += o;
            for m in out.class_means.iter_mut() {
                m[i] += o;
            }
        }
        if n_level > 0 {
            out.level_db = (level / n_level as f64) as f32;
        }
        // Normalised by the speaker's mean, fixed: a take of one held shape must not become its
        // own mean.
        let samples = labelled_frames(
            recordings,
            &out.cepstral_mean,
            out.level_db,
            Normalisation::Fixed,
            |_, _| {},
        )?;
        let recorded = samples.iter().fold(0u32, |m, s| m | 1 << s.label);
        let options = TrainOptions {
            max_epochs: usize::MAX,
            learning_rate: CALIBRATION_LEARNING_RATE,
            batch: 64,
            decay: CALIBRATION_DECAY,
            anchor: None,
            max_steps: Some(CALIBRATION_STEPS),
            classes: Some(recorded),
            seed: 2,
        };
        out.nets = self
            .nets
            .iter()
            .map(|net| {
                train(
                    net.clone(),
                    &samples,
                    &TrainOptions {
                        anchor: Some(net),
                        ..options
                    },
                )
            })
            .collect();
        out.validate()?;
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

    /// Serialises to JSON (to store a player's calibration; about 355 KB).
    pub fn to_json(&self) -> String {
        let wire = Wire {
            format: FORMAT.to_string(),
            nets: self.nets.clone(),
            log_prior: self.log_prior.to_vec(),
            class_means: self.class_means.iter().map(|m| m.to_vec()).collect(),
            cepstral_mean: self.cepstral_mean.to_vec(),
            level_db: self.level_db,
        };
        serde_json::to_string(&wire).unwrap_or_default()
    }

    /// Parses [`Profiles::to_json`] output.
    ///
    /// # Errors
    /// [`AudioOnlyError::Profiles`] for malformed JSON, profiles of another model (an older
    /// `lipsync`), arrays of the wrong length or non-finite numbers.
    pub fn from_json(json: &str) -> Result<Profiles, AudioOnlyError> {
        let w: Wire =
            serde_json::from_str(json).map_err(|_| AudioOnlyError::Profiles(ProfilesProblem::Malformed))?;
        if w.format != FORMAT {
            return Err(AudioOnlyError::Profiles(ProfilesProblem::OtherModel {
                format: w.format,
            }));
        }
        if w.class_means.len() != PROFILE_COUNT {
            return Err(AudioOnlyError::Profiles(ProfilesProblem::WrongLength));
        }
        let mut class_means = [[0.0f32; BASE]; PROFILE_COUNT];
        for (d, s) in class_means.iter_mut().zip(&w.class_means) {
            *d = to_array(s)?;
        }
        let p = Profiles {
            nets: w.nets,
            log_prior: to_array(&w.log_prior)?,
            class_means,
            cepstral_mean: to_array(&w.cepstral_mean)?,
            level_db: w.level_db,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks that every array has its length and every number is finite.
    ///
    /// # Errors
    /// [`AudioOnlyError::Profiles`] naming the problem.
    pub fn validate(&self) -> Result<(), AudioOnlyError> {
        if self.nets.is_empty() || self.nets.len() > MAX_NETWORKS {
            return Err(AudioOnlyError::Profiles(ProfilesProblem::NetworkCount(
                self.nets.len(),
            )));
        }
        if !self.nets.iter().all(Network::is_valid) {
            return Err(AudioOnlyError::Profiles(ProfilesProblem::NetworkShape));
        }
        let finite = self.log_prior.iter().all(|v| v.is_finite())
            && self.class_means.iter().flatten().all(|v| v.is_finite())
            && self.cepstral_mean.iter().all(|v| v.is_finite())
            && self.level_db.is_finite();
        if finite {
            Ok(())
        } else {
            Err(AudioOnlyError::Profiles(ProfilesProblem::NonFinite))
        }
    }

    /// Natural-log prior of each [`PROFILED`] viseme (its share of the training frames).
    pub fn log_priors(&self) -> &[f32; PROFILE_COUNT] {
        &self.log_prior
    }

    /// Posterior per profiled viseme: each network's softmax of (logits + `prior_weight` ·
    /// log prior) / `temperature`, averaged. Never allocates.
    pub(crate) fn posteriors(
        &self,
        x: &[f32; DIM],
        temperature: f32,
        prior_weight: f32,
        out: &mut [f32; PROFILE_COUNT],
    ) {
        let (mut z, mut h, mut logits) = ([0.0; DIM], [0.0; HIDDEN], [0.0; PROFILE_COUNT]);
        out.iter_mut().for_each(|o| *o = 0.0);
        for net in &self.nets {
            net.forward(x, &mut z, &mut h, &mut logits);
            let mut max = f32::NEG_INFINITY;
            for (l, p) in logits.iter_mut().zip(&self.log_prior) {
                let v = *l + prior_weight * p;
                // Overflow keeps its sign (a huge score still wins); NaN loses.
                *l = if v.is_nan() { -1e30 } else { v.clamp(-1e30, 1e30) };
                max = max.max(*l);
            }
            // Temperature after subtracting the maximum: a tiny one gives the argmax, not NaN.
            let mut sum = 0.0;
            for l in logits.iter_mut() {
                *l = ((*l - max) / temperature).exp();
                sum += *l;
            }
            let scale = if sum.is_finite() && sum > 0.0 {
                1.0 / (sum * self.nets.len() as f32)
            } else {
                0.0
            };
            for (o, l) in out.iter_mut().zip(&logits) {
                *o += l * scale;
            }
        }
    }

    /// The coarse class of profile `k`.
    pub(crate) fn class_of(k: usize) -> CoarseClass {
        CoarseClass::of(PROFILED[k]).unwrap_or(CoarseClass::Open)
    }
}
