//! The audio-only mode (`lipsync::audio_only`): agreement of coarse mouth classes with the
//! phoneme-driven output on held-out espeak-ng voices (default and calibrated profiles), real-time
//! safety under an allocation guard, hostile input, interpolation, configuration and JSON.
//! `examples/audio_only_eval.rs` prints the per-voice table these thresholds sit under.

use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};
use lipsync::audio_only::{
    AudioOnly, AudioOnlyConfig, AudioOnlyError, CoarseClass, Label, Profiles, ProfilesProblem,
};
use lipsync::stream::Session;
use lipsync::viseme::Viseme;

use lipsync_testkit::clips::{self, cut, labels, speech_dir, take, Clip, VOICES};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

fn load(name: &str) -> Clip {
    clips::load(&speech_dir(), name)
}

/// (agreeing frames, frames) over frames whose reference is not rest; estimated rest = closed.
fn score(clip: &Clip, config: &AudioOnlyConfig) -> (usize, usize) {
    let s = clips::score(clip, config);
    (s.speech_agree, s.speech)
}

type Measured = ((usize, usize), (usize, usize), Vec<(f64, f64)>);

fn measure() -> Measured {
    let base = AudioOnlyConfig::default();
    let (mut d, mut c) = ((0, 0), (0, 0));
    let mut per_voice = Vec::new();
    for (_, tests, cal) in VOICES {
        let cal_clip = load(cal);
        let l = labels(&cal_clip);
        let profiles = base
            .profiles
            .calibrate(&[cal_clip.recording(&l)])
            .expect("calibrate");
        let cal_config = {
            let mut c = base.clone();
            c.profiles = profiles;
            c
        };
        let (mut vd, mut vc) = ((0, 0), (0, 0));
        for t in tests {
            let clip = load(t);
            let a = score(&clip, &base);
            let b = score(&clip, &cal_config);
            vd = (vd.0 + a.0, vd.1 + a.1);
            vc = (vc.0 + b.0, vc.1 + b.1);
        }
        per_voice.push((vd.0 as f64 / vd.1 as f64, vc.0 as f64 / vc.1 as f64));
        d = (d.0 + vd.0, d.1 + vd.1);
        c = (c.0 + vc.0, c.1 + vc.1);
    }
    (d, c, per_voice)
}

#[test]
fn coarse_classes_agree_with_the_phoneme_driven_output_on_held_out_voices() {
    let (d, c, per_voice) = measure();
    let default = d.0 as f64 / d.1 as f64;
    let calibrated = c.0 as f64 / c.1 as f64;
    eprintln!("default {default:.3}, calibrated {calibrated:.3}, per voice {per_voice:?}");
    // Measured: default 75.2 %, calibrated 78.8 % (speech frames, five classes); the target
    // is 70 % with the default profiles.
    assert!(default >= 0.70, "default agreement {default:.3}");
    assert!(calibrated >= 0.76, "calibrated agreement {calibrated:.3}");
    assert!(
        calibrated > default,
        "calibration did not help: {calibrated:.3} vs {default:.3}"
    );
    for (v, (dv, _)) in per_voice.iter().enumerate() {
        assert!(*dv >= 0.66, "voice {v}: default agreement {dv:.3}");
    }
}

#[test]
fn process_does_not_allocate() {
    let clip = load("quickstart");
    for rate in [8_000u32, 16_000, 48_000] {
        let mut ao = AudioOnly::new({
            let mut c = AudioOnlyConfig::default();
            c.sample_rate = rate;
            c.lookahead_frames = 3;
            c
        })
        .expect("config");
        let mut frames = 0usize;
        reset_violation_count();
        assert_no_alloc(|| {
            let mut rest: &[f32] = &clip.samples;
            let mut sizes = [1usize, 0, 64, 441, 256, 4096, 7].into_iter().cycle();
            while !rest.is_empty() {
                let take = sizes.next().unwrap_or(256).min(rest.len());
                let (block, tail) = rest.split_at(take);
                ao.process(block, |f| {
                    frames += 1;
                    std::hint::black_box(f.sources);
                });
                rest = tail;
            }
            ao.process(&[f32::NAN, f32::INFINITY, 5.0, -5.0], |_| {});
            ao.process_interleaved(&[0.1, -0.1, 0.2, 0.3], 2, |_| {});
            std::hint::black_box(ao.sources_at(1.0));
            std::hint::black_box(ao.latest());
            ao.reset();
        });
        assert_eq!(violation_count(), 0, "allocated on the hot path at {rate} Hz");
        assert!(frames > 100, "{frames} frames at {rate} Hz");
    }
}

#[test]
fn hostile_input_gives_finite_bounded_sources_and_silence_is_rest() {
    let mut ao = AudioOnly::new(AudioOnlyConfig::default()).expect("config");
    let mut frames = Vec::new();
    let n = 16_000;
    let mut input: Vec<f32> = vec![0.0; n];
    input.extend((0..n).map(|i| if i % 7 == 0 { f32::NAN } else { f32::INFINITY }));
    input.extend((0..n).map(|i| if (i / 20) % 2 == 0 { 1.0 } else { -1.0 })); // full-scale clipping
    input.extend(vec![0.0; n]);
    ao.process(&input, |f| frames.push(*f));
    assert!(frames.len() > 390);
    for f in &frames {
        assert!(
            f.sources.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{f:?}"
        );
        assert!(f.class_probs.iter().all(|v| v.is_finite()));
    }
    assert!(frames[10..90]
        .iter()
        .all(|f| f.class == CoarseClass::Rest && f.viseme == Viseme::Rest));
    assert!(frames.iter().rev().take(50).all(|f| f.class == CoarseClass::Rest));
}

#[test]
fn delay_and_interpolation() {
    let ao = AudioOnly::new(AudioOnlyConfig::default()).expect("config");
    assert!((ao.delay_s() - 0.0825).abs() < 1e-6, "{}", ao.delay_s());
    assert_eq!(ao.sources_at(0.3)[Viseme::Rest.index()], 1.0);
    let mut ao = AudioOnly::new({
        let mut c = AudioOnlyConfig::default();
        c.lookahead_frames = 2;
        c
    })
    .expect("config");
    assert!((ao.delay_s() - 0.1025).abs() < 1e-6);
    let clip = load("male_normal");
    let mut frames = Vec::new();
    // Frame k appears once the input reaches k·10 ms + delay.
    let mut fed = 0usize;
    for block in clip.samples.chunks(160) {
        fed += block.len();
        ao.process(block, |f| {
            let need = f.time_s + 0.1025;
            assert!(
                fed as f64 / 16_000.0 + 1e-9 >= need,
                "frame {} too early",
                f.index
            );
            frames.push(*f);
        });
    }
    let n = frames.len();
    let (a, b) = (&frames[n - 20], &frames[n - 19]);
    let mid = ao.sources_at(0.5 * (a.time_s + b.time_s));
    for ((m, x), y) in mid.iter().zip(&a.sources).zip(&b.sources) {
        assert!((m - 0.5 * (x + y)).abs() < 1e-5);
    }
    assert_eq!(ao.sources_at(1e9), frames.last().expect("frames").sources);
    assert_eq!(ao.sources_at(f64::NAN), frames.last().expect("frames").sources);
}

#[test]
fn config_profiles_and_calibration_errors() {
    let bad = |c: AudioOnlyConfig| AudioOnly::new(c).is_err();
    assert!(bad({
        let mut c = AudioOnlyConfig::default();
        c.sample_rate = 4_000;
        c
    }));
    assert!(bad({
        let mut c = AudioOnlyConfig::default();
        c.lookahead_frames = 9;
        c
    }));
    assert!(bad({
        let mut c = AudioOnlyConfig::default();
        c.temperature = f32::NAN;
        c
    }));
    let p = Profiles::default();
    let back = Profiles::from_json(&p.to_json()).expect("round trip");
    assert_eq!(back, p);
    assert!(Profiles::from_json("{}").is_err());
    let silent = vec![0.0f32; 16_000];
    assert!(matches!(
        p.calibrate_takes(&[(Viseme::Aaa, &silent)], 16_000),
        Err(AudioOnlyError::Calibration(_))
    ));
    assert!(matches!(
        p.calibrate_takes(&[(Viseme::Aaa, &silent)], 1),
        Err(AudioOnlyError::SampleRate(1))
    ));
    // "Say aaa, mmm": takes cut from a labelled clip.
    let clip = load("male_slow");
    let l = labels(&clip);
    let (aaa, mmm) = (cut(&clip, &l, Viseme::Ahh), cut(&clip, &l, Viseme::Mmm));
    let cal = p
        .calibrate_takes(&[(Viseme::Ahh, &aaa), (Viseme::Mmm, &mmm)], 16_000)
        .expect("calibrate");
    assert!(cal.validate().is_ok());
    assert_ne!(cal, p);
}

#[test]
fn profiles_json_of_another_model_is_refused_with_a_clear_error() {
    let json = Profiles::default().to_json();
    let old = json.replacen("lipsync-audio-only/2", "lipsync-audio-only/1", 1);
    match Profiles::from_json(&old) {
        Err(AudioOnlyError::Profiles(ProfilesProblem::OtherModel { format })) => {
            assert!(format.starts_with("lipsync-audio-only/1 "), "{format}")
        }
        other => panic!("accepted profiles of another model: {other:?}"),
    }
    let short = json.replacen("\"b2\":[", "\"b2\":[0.5,", 1);
    assert!(matches!(
        Profiles::from_json(&short),
        Err(AudioOnlyError::Profiles(_))
    ));
    let nan = json.replacen("\"level_db\":", "\"level_db\":1e999,\"x\":", 1);
    assert!(Profiles::from_json(&nan).is_err());
}

/// Agreement over the held-out voices with the profiles `calibrate` makes from each voice's
/// calibration clip and its labels.
fn agreement_with(calibrate: impl Fn(&Clip, &[Label]) -> Profiles) -> f64 {
    let (mut agree, mut n) = (0, 0);
    for (_, tests, cal) in VOICES {
        let cal_clip = load(cal);
        let config = {
            let mut c = AudioOnlyConfig::default();
            c.profiles = calibrate(&cal_clip, &labels(&cal_clip));
            c
        };
        for t in tests {
            let (a, m) = score(&load(t), &config);
            agree += a;
            n += m;
        }
    }
    agree as f64 / n as f64
}

#[test]
fn calibrating_a_saved_calibration_again_does_not_drift() {
    let once = agreement_with(|c, l| Profiles::default().calibrate(&[c.recording(l)]).expect("once"));
    let thrice = agreement_with(|c, l| {
        let rec = [c.recording(l)];
        let p = Profiles::default().calibrate(&rec).expect("once");
        p.calibrate(&rec).and_then(|p| p.calibrate(&rec)).expect("again")
    });
    // Measured: 78.8 % once, 79.6 % three times (the speaker offset is not applied twice).
    eprintln!("calibrated once {once:.3}, three times {thrice:.3}");
    assert!(
        thrice >= once - 0.01,
        "three calibrations {thrice:.3} vs one {once:.3}"
    );
}

#[test]
fn calibration_from_single_shape_takes_does_not_hurt_however_long_they_are() {
    let default = agreement_with(|_, _| Profiles::default());
    for seconds in [0.5, 20.0] {
        let from_takes = agreement_with(|c, l| {
            // One take per shape, cut from the labelled clip and looped ("say aaa …").
            let takes: Vec<(Viseme, Vec<f32>)> =
                [Viseme::Ahh, Viseme::Iee, Viseme::Uuu, Viseme::Mmm, Viseme::Sss]
                    .iter()
                    .filter_map(|v| take(c, l, std::slice::from_ref(v), seconds))
                    .collect();
            assert!(takes.len() >= 4, "the clip has takes for {} shapes", takes.len());
            let borrowed: Vec<(Viseme, &[f32])> = takes.iter().map(|(v, t)| (*v, t.as_slice())).collect();
            Profiles::default()
                .calibrate_takes(&borrowed, c.rate)
                .expect("takes")
        });
        // Measured: 75.2 % default; 76.1 % (0.5 s takes) and 75.6 % (20 s). Before the fixed
        // step budget and the frozen normalisation, long takes lowered it (73 % at 20 s).
        eprintln!("{seconds} s takes: {from_takes:.3} (default {default:.3})");
        assert!(
            from_takes >= default - 0.01,
            "{seconds} s takes: {from_takes:.3} vs default {default:.3}"
        );
    }
}

#[test]
fn session_config_takes_the_profiles_as_an_object_or_as_a_string() {
    let json = Profiles::default().to_json();
    let quoted = serde_json::to_string(&json).expect("quote");
    for value in [&json, &quoted] {
        let config =
            format!("{{\"mode\": \"audio_only\", \"sample_rate\": 16000, \"audio_only_profiles\": {value}}}");
        let (session, _audio) = Session::from_json(&config).expect("audio-only session");
        assert!((session.latency().output_delay_s - 0.0825).abs() < 1e-6);
    }
    let bad = r#"{"mode": "audio_only", "audio_only_profiles": "{not json"}"#;
    let Err(err) = Session::from_json(bad) else {
        panic!("a malformed profiles string was accepted");
    };
    let err = err.to_string();
    assert!(err.contains("audio_only_profiles"), "{err}");
}

#[test]
fn an_extreme_temperature_still_picks_the_best_viseme() {
    // A tiny temperature sharpens the posteriors to the argmax; overflow must not invert it.
    let clip = load("male_normal");
    let normal = score(&clip, &AudioOnlyConfig::default());
    let sharp = score(&clip, &{
        let mut c = AudioOnlyConfig::default();
        c.temperature = 1e-38;
        c
    });
    let (a, b) = (normal.0 as f64 / normal.1 as f64, sharp.0 as f64 / sharp.1 as f64);
    assert!(b >= a - 0.05, "temperature 1e-38: {b:.3} vs {a:.3} at 1");
}
