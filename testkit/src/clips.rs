//! The held-out speech clips of the audio-only mode and how it is scored against the
//! phoneme-driven output. One copy, used by `tests/audio_only.rs` (the thresholds) and
//! `examples/audio_only_eval.rs` (the table they sit under).

use std::path::{Path, PathBuf};

use lipsync::audio_only::{AudioOnly, AudioOnlyConfig, CoarseClass, Label, LabelledRecording, PROFILED};
use lipsync::bake::{bake, BakeOptions};
use lipsync::formats::{parse_phoneme_file, read_wav, ParseOptions, PhonemeFormat, PhonemeTrack};
use lipsync::phoneme::UnknownPolicy;
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::viseme::Viseme;

/// A reference weight below this is rest.
pub const FLOOR: f32 = 0.15;

/// Held-out voices (none is in the training set): name, test clips, calibration clip.
pub const VOICES: [(&str, &[&str], &str); 4] = [
    (
        "en-us (male)",
        &["male_normal", "male_fast", "kids_door", "sweep_3"],
        "male_slow",
    ),
    (
        "en-us+f3 (female)",
        &["female_normal", "female_fast", "quickstart"],
        "female_slow",
    ),
    ("en-us+m3 (male)", &["ao_m3_test"], "ao_m3_cal"),
    ("en-us+f5 (female)", &["ao_f5_test"], "ao_f5_cal"),
];

/// A clip and its phoneme-driven reference, one source vector per 10 ms frame.
pub struct Clip {
    /// Mono samples.
    pub samples: Vec<f32>,
    /// Their rate, Hz.
    pub rate: u32,
    /// The phoneme-driven source weights per 10 ms frame.
    pub reference: Vec<[f32; SOURCE_COUNT]>,
}

impl Clip {
    /// The clip with `labels`, for fitting or calibration.
    pub fn recording<'a>(&'a self, labels: &'a [Label]) -> LabelledRecording<'a> {
        LabelledRecording {
            samples: &self.samples,
            sample_rate: self.rate,
            labels,
        }
    }
}

/// The committed clips: `tests/data/speech`.
pub fn speech_dir() -> PathBuf {
    crate::harness::root().join("tests/data/speech")
}

/// `dir/name.wav` and its reference: `bake` of `dir/name.tsv` at 100 fps on the paper rig.
pub fn load(dir: &Path, name: &str) -> Clip {
    load_with_track(dir, name).0
}

/// `dir/name.wav` as mono samples with its rate, and the phoneme track `dir/name.tsv`.
pub fn read_clip(dir: &Path, name: &str) -> (Vec<f32>, u32, PhonemeTrack) {
    let audio = read_wav(dir.join(format!("{name}.wav"))).expect("wav");
    let track = parse_phoneme_file(
        dir.join(format!("{name}.tsv")),
        PhonemeFormat::Tsv,
        &ParseOptions::default(),
    )
    .expect("tsv");
    (audio.to_mono(), audio.sample_rate, track)
}

/// A committed espeak-ng clip ([`speech_dir`]): its samples, rate, and espeak-ng's own phoneme
/// events as the track (exact timings).
pub fn speech_clip(name: &str) -> (Vec<f32>, u32, PhonemeTrack) {
    read_clip(&speech_dir(), name)
}

/// [`load`], with the phoneme track the reference was baked from.
pub fn load_with_track(dir: &Path, name: &str) -> (Clip, PhonemeTrack) {
    let (samples, rate, track) = read_clip(dir, name);
    let options = {
        let mut c = BakeOptions::default();
        c.fps = 100.0;
        c.unknown = UnknownPolicy::Rest;
        c
    };
    let baked = bake(
        &samples,
        rate,
        &track,
        &Rig::preset("paper").expect("rig"),
        &options,
    )
    .expect("bake");
    let clip = Clip {
        samples,
        rate,
        reference: baked.sources,
    };
    (clip, track)
}

/// Per-frame training/calibration labels: the dominant profiled viseme of the reference.
pub fn labels(clip: &Clip) -> Vec<Label> {
    clip.reference
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let (v, w) = PROFILED.iter().map(|&v| (v, s[v.index()])).fold(
                (Viseme::Rest, f32::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
            let t = i as f64 * 0.01;
            (w >= FLOOR).then_some(Label {
                viseme: v,
                start_s: t - 0.005,
                end_s: t + 0.005,
            })
        })
        .collect()
}

/// Agreeing and counted frames: over the speech frames (the reference is not rest; five
/// classes, an estimated rest counts as closed) and over every frame (rest merged into closed).
#[derive(Clone, Copy, Debug, Default)]
pub struct Score {
    /// Speech frames whose coarse class agrees.
    pub speech_agree: usize,
    /// Speech frames.
    pub speech: usize,
    /// Frames that agree, rest merged into closed.
    pub all_agree: usize,
    /// Frames.
    pub all: usize,
}

impl std::ops::AddAssign for Score {
    fn add_assign(&mut self, o: Score) {
        self.speech_agree += o.speech_agree;
        self.speech += o.speech;
        self.all_agree += o.all_agree;
        self.all += o.all;
    }
}

/// Runs the audio-only mode over `clip` and scores its coarse classes against the reference.
/// `AO_DEBUG=1` prints `frame reference estimate` per frame on stderr.
pub fn score(clip: &Clip, config: &AudioOnlyConfig) -> Score {
    let mut est = Vec::new();
    let mut ao = AudioOnly::new(config.clone()).expect("config");
    ao.process(&clip.samples, |f| est.push(f.class));
    // Flush the lookahead with silence so every frame of the clip is estimated.
    let pad = vec![0.0f32; (ao.delay_s() * f64::from(clip.rate)) as usize + 1];
    ao.process(&pad, |f| est.push(f.class));
    let mut s = Score::default();
    let debug = std::env::var("AO_DEBUG").is_ok();
    for (i, (r, e)) in clip.reference.iter().zip(&est).enumerate() {
        let r = CoarseClass::of_sources(r, FLOOR);
        if debug {
            eprintln!("{i}\t{r}\t{e}");
        }
        let ok = usize::from(r.mouth() == e.mouth());
        s.all += 1;
        s.all_agree += ok;
        if r != CoarseClass::Rest {
            s.speech += 1;
            s.speech_agree += ok;
        }
    }
    s
}

/// The samples of the frames labelled `viseme`, in order.
pub fn cut(clip: &Clip, labels: &[Label], viseme: Viseme) -> Vec<f32> {
    let rate = f64::from(clip.rate);
    labels
        .iter()
        .filter(|l| l.viseme == viseme)
        .flat_map(|l| {
            let a = (l.start_s.max(0.0) * rate) as usize;
            let b = ((l.end_s * rate) as usize).min(clip.samples.len());
            clip.samples[a.min(b)..b].iter().copied()
        })
        .collect()
}

/// A calibration take ("say aaa …"): the first of `choices` with at least 50 ms of labelled
/// frames in the clip, looped to `seconds`.
pub fn take(clip: &Clip, labels: &[Label], choices: &[Viseme], seconds: f64) -> Option<(Viseme, Vec<f32>)> {
    let rate = f64::from(clip.rate);
    choices.iter().find_map(|&v| {
        let cut = cut(clip, labels, v);
        (cut.len() >= (0.05 * rate) as usize).then(|| {
            (
                v,
                cut.iter()
                    .copied()
                    .cycle()
                    .take((seconds * rate) as usize)
                    .collect(),
            )
        })
    })
}

/// mic-metric.md's agreement of two runs sampled on the same frames: over the reference's
/// speech frames, `(agreeing, speech frames)`, where a frame agrees when its coarse class
/// (rest counted as closed) is the reference's.
pub fn coarse_agreement(
    reference: &[[f32; SOURCE_COUNT]],
    estimate: &[[f32; SOURCE_COUNT]],
) -> (usize, usize) {
    let (mut agree, mut n) = (0, 0);
    for (r, e) in reference.iter().zip(estimate) {
        let r = CoarseClass::of_sources(r, FLOOR);
        if r != CoarseClass::Rest {
            n += 1;
            agree += usize::from(r.mouth() == CoarseClass::of_sources(e, FLOOR).mouth());
        }
    }
    (agree, n)
}

/// The text a committed clip speaks: the words of its `name.words.tsv` (third column), joined
/// by spaces.
pub fn text_of(name: &str) -> std::io::Result<String> {
    let words = std::fs::read_to_string(speech_dir().join(format!("{name}.words.tsv")))?;
    Ok(words
        .lines()
        .filter_map(|l| l.split('\t').nth(2))
        .collect::<Vec<_>>()
        .join(" "))
}

/// The exact phone starts of a committed clip (espeak-ng's events in `name.tsv`), shifted by
/// `offset_s`, as [`crate::alignment::boundary_errors`] takes them.
pub fn exact_starts(
    name: &str,
    offset_s: f64,
) -> Result<Vec<(lipsync::phoneme::Phone, f64)>, lipsync::formats::FormatError> {
    let track = parse_phoneme_file(
        speech_dir().join(format!("{name}.tsv")),
        PhonemeFormat::Tsv,
        &ParseOptions::default(),
    )?;
    Ok(crate::alignment::item_starts(&track)
        .into_iter()
        .map(|(p, t)| (p, t + offset_s))
        .collect())
}
