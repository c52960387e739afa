//! The recogniser path of the microphone mode (feature `pocketsphinx`; needs Debian
//! `libpocketsphinx-dev` and `pocketsphinx-en-us`): the audio thread's push does not allocate,
//! silence rests, recognised phones drive the phoneme-driven model (bilabials close), and bad
//! settings are refused. `examples/mic_eval/` prints the human-speech tables.
#![cfg(feature = "pocketsphinx")]

use std::time::Duration;

use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};
use lipsync::audio_only::CoarseClass;
use lipsync::recognise::{
    calibration_speech_s, cepstral_mean_at, cepstral_mean_of, measure_cepstral_mean, CepstralMean,
    InputLevel, MicSession, RecogniserConfig, RecogniserError, MIN_CALIBRATION_SPEECH_S, TTS_CEPSTRAL_MEAN,
};
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::stream::SessionConfig;
use lipsync::viseme::Viseme;
use lipsync_testkit::clips::{self, speech_dir, FLOOR};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

fn config(rate: u32) -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.rig = Rig::preset("paper").expect("rig");
    c
}

/// Plays `samples` in 256-frame blocks plus 1 s of silence; samples each 10 ms frame
/// `delay` behind the audio clock.
fn play(
    m: &mut MicSession,
    a: &mut lipsync::recognise::MicAudio,
    samples: &[f32],
    rate: u32,
    n: usize,
) -> Vec<[f32; SOURCE_COUNT]> {
    let delay = m.latency().output_delay_s;
    let mut audio = samples.to_vec();
    audio.extend(std::iter::repeat_n(0.0, rate as usize));
    let mut out = [0.0f32; SOURCE_COUNT];
    let mut est = Vec::new();
    let mut pushed = 0u64;
    for block in audio.chunks(256) {
        a.push_audio(block);
        pushed += block.len() as u64;
        assert!(m.wait_decoded(pushed, Duration::from_secs(20)), "decoder stalled");
        while est.len() < n && est.len() as f64 * 0.01 + delay <= pushed as f64 / f64::from(rate) {
            m.sample(est.len() as f64 * 0.01, &mut out).expect("sample");
            est.push(out);
        }
    }
    assert!(m.flush_audio(), "the decoder did not finish the flush");
    while est.len() < n {
        m.sample(est.len() as f64 * 0.01, &mut out).expect("sample");
        est.push(out);
    }
    est
}

#[test]
fn a_flush_decodes_the_last_partial_chunk() {
    let rate = 16_000;
    let (mut m, mut a) = MicSession::new(&config(rate), &RecogniserConfig::default()).expect("session");
    let chunk = (RecogniserConfig::default().chunk_s * f64::from(rate)) as usize;
    // Ten whole chunks and 700 frames more, in 256-frame blocks.
    let samples: Vec<f32> = (0..10 * chunk + 700)
        .map(|i| (i as f32 * 0.05).sin() * 0.1)
        .collect();
    for block in samples.chunks(256) {
        a.push_audio(block);
    }
    assert!(m.flush_audio(), "the decoder did not finish the flush");
    let decoded = (m.decoded_s() * f64::from(rate)).round() as usize;
    assert_eq!(decoded, samples.len(), "the flush left audio undecoded");
}

/// A flush ends a step early, so later steps are off the step grid: waiting for the audio
/// pushed after it still returns (it waited for a grid point the decoder never reached).
#[test]
fn waiting_after_a_flush_does_not_stall() {
    let rate = 16_000;
    let (mut m, mut a) = MicSession::new(&config(rate), &RecogniserConfig::default()).expect("session");
    let chunk = (RecogniserConfig::default().chunk_s * f64::from(rate)) as usize;
    // Five eighths of a chunk, flushed, then as much again: the decoder waits for a whole
    // chunk past the flush, so it stays at the first part, under the step grid's first point
    // (one chunk), and a wait for a grid point would never return.
    let part = chunk * 5 / 8;
    let tone: Vec<f32> = (0..part).map(|i| (i as f32 * 0.05).sin() * 0.1).collect();
    a.push_audio(&tone);
    assert!(m.flush_audio(), "the decoder did not finish the flush");
    assert_eq!((m.decoded_s() * f64::from(rate)).round() as usize, part);
    a.push_audio(&tone);
    assert!(
        m.wait_decoded(2 * part as u64, Duration::from_secs(20)),
        "stalled at {} s",
        m.decoded_s()
    );
}

#[test]
fn push_audio_does_not_allocate_and_silence_rests() {
    for (rate, channels) in [(16_000u32, 1u16), (48_000, 2)] {
        let mut c = config(rate);
        c.channels = channels;
        let (mut m, mut a) = MicSession::new(&c, &RecogniserConfig::default()).expect("recogniser");
        let block = vec![0.0f32; 256 * usize::from(channels)];
        reset_violation_count();
        assert_no_alloc(|| {
            for _ in 0..(2 * rate as usize / 256) {
                a.push_audio(&block);
            }
        });
        assert_eq!(violation_count(), 0, "push_audio allocated at {rate} Hz");
        let pushed = 2 * u64::from(rate) / 256 * 256;
        assert!(m.wait_decoded(pushed, Duration::from_secs(20)));
        let mut out = vec![0.0f32; m.channel_count()];
        for k in 0..150 {
            m.sample(k as f64 * 0.01, &mut out).expect("sample");
            let s: [f32; SOURCE_COUNT] = out[..SOURCE_COUNT].try_into().expect("paper rig");
            assert_eq!(
                CoarseClass::of_sources(&s, FLOOR),
                CoarseClass::Rest,
                "frame {k} at {rate} Hz"
            );
        }
    }
}

/// Agreement of the mouth classes over the reference's speech frames of `male_normal` played
/// `copies` times, each followed by 0.5 s of silence, with utterances of at most
/// `max_utterance_s` (the decoder restarts its search after each) and pauses skipped after
/// `skip_pauses_after_s` of quiet.
fn male_normal_through_the_recogniser(
    copies: usize,
    max_utterance_s: f64,
    skip_pauses_after_s: Option<f64>,
) -> (f64, Vec<[f32; SOURCE_COUNT]>) {
    let clip = clips::load(&speech_dir(), "male_normal");
    let frame = clip.rate as usize / 100;
    let copy_frames = clip.reference.len() + 50;
    let mut samples = Vec::new();
    let mut reference = Vec::new();
    for _ in 0..copies {
        samples.extend_from_slice(&clip.samples);
        samples.resize(reference.len() * frame + copy_frames * frame, 0.0);
        reference.extend_from_slice(&clip.reference);
        reference.resize(reference.len() + 50, [0.0; SOURCE_COUNT]);
    }
    let mut r = RecogniserConfig::default();
    r.max_utterance_s = max_utterance_s;
    r.skip_pauses_after_s = skip_pauses_after_s;
    let (mut m, mut a) = MicSession::new(&config(clip.rate), &r).expect("recogniser");
    assert!((m.latency().output_delay_s - 0.2).abs() < 1e-9);
    // The session itself declares it (what the C ABI reports).
    assert!((m.session().latency().output_delay_s - 0.2).abs() < 1e-9);
    let est = play(&mut m, &mut a, &samples, clip.rate, reference.len());
    assert!(m.session().scheduled_phonemes() > 10, "few phonemes recognised");
    let (mut agree, mut n) = (0, 0);
    for (r, e) in reference.iter().zip(&est) {
        let r = CoarseClass::of_sources(r, FLOOR);
        if r != CoarseClass::Rest {
            n += 1;
            agree += usize::from(r.mouth() == CoarseClass::of_sources(e, FLOOR).mouth());
        }
    }
    let agreement = agree as f64 / n as f64;
    eprintln!(
        "espeak-ng male_normal ×{copies} through the recogniser, utterances ≤ \
         {max_utterance_s} s, pauses skipped after {skip_pauses_after_s:?} s: {agreement:.3} \
         over {n} frames"
    );
    (agreement, est)
}

#[test]
fn recognised_phones_drive_the_phoneme_model() {
    let d = RecogniserConfig::default();
    let (agreement, est) = male_normal_through_the_recogniser(1, d.max_utterance_s, d.skip_pauses_after_s);
    // Measured: 0.524 with the defaults (phone loop without the LM, every frame, `-topn 2`,
    // 50 ms steps, a 19 dB quiet margin, the adaptive cepstral mean; 0.534 with `-topn 1` and
    // 25 dB, 0.412 then with the library's mean, 0.361 with the earlier `-ds 2`, `-topn 4`,
    // 100 ms steps). espeak-ng is
    // outside the acoustic model's training data, so this is a floor against a broken
    // pipeline (an all-closed mouth scores about 0.3).
    assert!(agreement >= 0.34, "agreement {agreement:.3}");
    // The model's rules apply to recognised phones: some frame shows a full closure.
    assert!(
        est.iter().any(|s| s[Viseme::Mmm.index()] > 0.5),
        "no bilabial closure"
    );
}

/// Three copies of the clip (10 s) with utterances ended after 1–2 s: phones decoded after
/// each restart must stay on the audio clock. The Debian library numbers a new utterance's
/// frames after the last one's, so reading them as utterance-relative put every later phone
/// seconds late, and the mouth at rest where there was speech.
#[test]
fn utterance_restarts_keep_the_clock() {
    let (whole, _) = male_normal_through_the_recogniser(3, 100.0, None);
    let (restarted, _) = male_normal_through_the_recogniser(3, 1.0, None);
    assert!(
        restarted >= whole - 0.1 && restarted >= 0.45,
        "agreement {restarted:.3} with restarts against {whole:.3} without"
    );
}

/// The same three copies with the decoder resting in the 0.5 s pauses between them (the
/// utterance ends after 0.2 s of quiet, and the next starts with the last 100 ms of quiet as
/// its lead-in): the phones after each pause stay on the audio clock.
#[test]
fn skipped_pauses_keep_the_clock() {
    let (whole, whole_est) = male_normal_through_the_recogniser(3, 100.0, None);
    let (skipped, skipped_est) = male_normal_through_the_recogniser(3, 100.0, Some(0.2));
    // Measured with a one-step lead-in: 0.390 without skipping, 0.432 with (0.360 and 0.456
    // with the earlier `-ds 2`, `-topn 4` and 100 ms steps).
    assert!(
        skipped >= whole - 0.1 && skipped >= 0.40,
        "agreement {skipped:.3} with pauses skipped against {whole:.3} without"
    );
    // The mouth opens for the second and third copies when it does without skipping: a lead-in
    // taken from the wrong chunk would move that onset by a whole chunk (50 ms, 5 frames).
    let copy_frames = clips::load(&speech_dir(), "male_normal").reference.len() + 50;
    let onset = |est: &[[f32; SOURCE_COUNT]], k: usize| {
        (k * copy_frames..((k + 1) * copy_frames).min(est.len()))
            .find(|&i| CoarseClass::of_sources(&est[i], FLOOR) != CoarseClass::Rest)
    };
    for k in 1..3 {
        let (a, b) = (onset(&whole_est, k), onset(&skipped_est, k));
        eprintln!("copy {k}: mouth opens at frame {a:?} decoding every pause, {b:?} skipping them");
        let (Some(a), Some(b)) = (a, b) else {
            panic!("copy {k}: the mouth never opened ({a:?}, {b:?})")
        };
        assert!(
            a.abs_diff(b) <= 3,
            "copy {k}: onset at frame {b} with pauses skipped, {a} without"
        );
    }
}

/// Agreement of the mouth classes over the reference's speech frames of the clip `name`
/// through a fresh recogniser with `r`.
fn agreement_of(name: &str, r: &RecogniserConfig) -> f64 {
    agreement_at(name, r, 1.0)
}

/// [`agreement_of`] with the clip's audio scaled by `gain` (the reference stays the clip's).
fn agreement_at(name: &str, r: &RecogniserConfig, gain: f32) -> f64 {
    let clip = clips::load(&speech_dir(), name);
    let samples: Vec<f32> = clip.samples.iter().map(|x| x * gain).collect();
    let (mut m, mut a) = MicSession::new(&config(clip.rate), r).expect("recogniser");
    let est = play(&mut m, &mut a, &samples, clip.rate, clip.reference.len());
    let (mut agree, mut n) = (0, 0);
    for (r, e) in clip.reference.iter().zip(&est) {
        let r = CoarseClass::of_sources(r, FLOOR);
        if r != CoarseClass::Rest {
            n += 1;
            agree += usize::from(r.mouth() == CoarseClass::of_sources(e, FLOOR).mouth());
        }
    }
    agree as f64 / n as f64
}

/// `-cmninit` of the en-us model's `feat.params`.
const MODEL_CMNINIT: [f32; 13] = [
    41.00, -5.29, -0.12, 5.09, 2.48, -4.07, -1.37, -1.78, -5.08, -2.05, -6.45, -1.42, 1.17,
];

/// The adaptive cepstral mean (the default) against the library's own, on an espeak-ng
/// calibration clip (2.4 s of speech, one utterance): the library decodes a session's first
/// utterance with the model's start (c0 41, where espeak-ng measures about 61), so the acoustic
/// model hears the wrong spectrum throughout.
#[test]
fn the_cepstral_mean_adapts_within_the_first_utterance() {
    // All three without the input level, which moves the clip's level and so its c0
    // (`a_quiet_or_a_loud_microphone_is_decoded_as_a_normal_one`).
    let mut plain = RecogniserConfig::default();
    plain.input_level = None;
    let adaptive = agreement_of("female_slow", &plain);
    let mut r = plain.clone();
    r.cepstral_mean = CepstralMean::Library;
    let library = agreement_of("female_slow", &r);
    // The model's own start (`feat.params`' `-cmninit`), moved after every step.
    r.cepstral_mean = CepstralMean::Adaptive {
        start: MODEL_CMNINIT,
        prior_frames: 500,
    };
    let moved = agreement_of("female_slow", &r);
    eprintln!(
        "female_slow: {adaptive:.3} with the adaptive cepstral mean, {moved:.3} from the model's \
         start, {library:.3} with the library's"
    );
    // Measured: 0.566, 0.470 and 0.377; 0.536, 0.445 and 0.391 since the pause detector's
    // floor goes below -70 dBFS (this clip's pauses are near digital silence). Moving the mean after every step pays (without it, the
    // model's start with any weight is the library's for a one-utterance clip), and so does
    // starting from synthetic speech's mean.
    assert!(
        moved >= library + 0.05,
        "the model's start moved every step {moved:.3}, the library's mean {library:.3}"
    );
    assert!(
        adaptive >= moved + 0.05,
        "adaptive cepstral mean {adaptive:.3}, from the model's start {moved:.3}"
    );
}

/// `cepstral_mean_of` measures the clip: as recorded (`input_level: None`) louder audio has a
/// larger c0 (log energy) and the same spectral shape, and the mean is not the model's start;
/// levelled as a session levels its input (the default), the level no longer matters, so a
/// start measured from a calibration sentence suits the session that hears that microphone.
#[test]
fn the_cepstral_mean_of_a_clip_follows_its_level() {
    let clip = clips::load(&speech_dir(), "female_slow");
    // To 16 kHz by taking the nearest sample (the spectrum's shape is what is compared).
    let n = clip.samples.len() * 16_000 / clip.rate as usize;
    let x: Vec<f32> = (0..n)
        .map(|i| clip.samples[i * clip.rate as usize / 16_000])
        .collect();
    let quiet: Vec<f32> = x.iter().map(|v| 0.25 * v).collect();
    let levelled = RecogniserConfig::default();
    let levelled_loud = cepstral_mean_of(&x, &levelled).expect("mean");
    let levelled_soft = cepstral_mean_of(&quiet, &levelled).expect("mean");
    let mut r = RecogniserConfig::default();
    r.input_level = None;
    let loud = cepstral_mean_of(&x, &r).expect("mean");
    let soft = cepstral_mean_of(&quiet, &r).expect("mean");
    eprintln!(
        "c0 {:.2} at full level, {:.2} at a quarter; levelled {:.2} and {:.2}",
        loud[0], soft[0], levelled_loud[0], levelled_soft[0]
    );
    assert!(
        (levelled_loud[0] - levelled_soft[0]).abs() < 0.25 * (loud[0] - soft[0]),
        "levelled c0 {} against {}",
        levelled_loud[0],
        levelled_soft[0]
    );
    assert!(loud[0] > soft[0] + 1.0, "c0 {} against {}", loud[0], soft[0]);
    assert!(
        (loud[0] - 41.0).abs() > 5.0,
        "c0 {} is the model's start",
        loud[0]
    );
    let shape: f32 = loud[1..].iter().zip(&soft[1..]).map(|(a, b)| (a - b).abs()).sum();
    let spread: f32 = loud[1..]
        .iter()
        .zip(&TTS_CEPSTRAL_MEAN[1..])
        .map(|(a, b)| (a - b).abs())
        .sum();
    assert!(shape < 0.5 * spread, "c1..c12 moved by {shape} with the level");
}

/// The input level ([`InputLevel`], the default): a microphone 30 dB quieter or 10 dB louder
/// than the clip is decoded about as the clip is. Without it the quiet clip's speech is far
/// below the level of the speech the cepstral mean starts from (its c0 is the log energy), and
/// the loud one is clipped by the 16-bit conversion.
#[test]
fn a_quiet_or_a_loud_microphone_is_decoded_as_a_normal_one() {
    let levelled = RecogniserConfig::default();
    let mut raw = RecogniserConfig::default();
    raw.input_level = None;
    let normal = agreement_at("female_slow", &levelled, 1.0);
    let quiet = agreement_at("female_slow", &levelled, 0.03);
    let loud = agreement_at("female_slow", &levelled, 3.0);
    let quiet_raw = agreement_at("female_slow", &raw, 0.03);
    let loud_raw = agreement_at("female_slow", &raw, 3.0);
    eprintln!(
        "female_slow: {normal:.3} as recorded; x0.03 {quiet:.3} levelled, {quiet_raw:.3} not; \
         x3 {loud:.3} levelled, {loud_raw:.3} not"
    );
    assert!(quiet >= normal - 0.05, "x0.03 {quiet:.3} against {normal:.3}");
    assert!(loud >= normal - 0.05, "x3 {loud:.3} against {normal:.3}");
    // Since the quiet margin is 19 dB (it was 25), the pause detector hears this clip's quiet
    // speech without the level too (0.506 levelled against 0.491 at x0.03), so here the level
    // only must not cost; on human dev ∪ dev2 speech at x0.01 it is 53.0 % against 37.8 %
    // (docs/microphone.md, "A second development set, and the defaults chosen on both").
    assert!(
        quiet >= quiet_raw,
        "x0.03: levelled {quiet:.3}, not {quiet_raw:.3}"
    );
    assert!(
        loud >= loud_raw + 0.05,
        "x3: levelled {loud:.3}, not {loud_raw:.3}"
    );
}

#[test]
fn bad_settings_and_a_missing_model_are_refused() {
    let c = config(16_000);
    let mut r = RecogniserConfig::default();
    r.chunk_s = 0.0;
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("chunk_s"))
    ));
    // A step longer than the pause skip's wait (0.12 s by default) could never see it.
    let mut r = RecogniserConfig::default();
    r.chunk_s = 0.2;
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("skip_pauses_after_s"))
    ));
    r.skip_pauses_after_s = None;
    assert!(MicSession::new(&c, &r).is_ok());
    for beam in [0.0, 1.0, f64::NAN] {
        let mut r = RecogniserConfig::default();
        r.phone_beam = Some(beam);
        assert!(matches!(
            MicSession::new(&c, &r),
            Err(RecogniserError::Config("phone_beam"))
        ));
    }
    for shift in [0.2, -0.2, f64::NAN] {
        let mut r = RecogniserConfig::default();
        r.phone_time_shift_s = shift;
        assert!(matches!(
            MicSession::new(&c, &r),
            Err(RecogniserError::Config("phone_time_shift_s"))
        ));
    }
    let mut r = RecogniserConfig::default();
    r.frame_downsampling = 0;
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("frame_downsampling"))
    ));
    let mut r = RecogniserConfig::default();
    r.classifier_gate = Some((0.7, 0.6));
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("classifier_gate"))
    ));
    let mut r = RecogniserConfig::default();
    r.classifier_closure_s = Some(0.0);
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("classifier_closure_s"))
    ));
    let mut r = RecogniserConfig::default();
    r.skip_pauses_after_s = Some(0.0);
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("skip_pauses_after_s"))
    ));
    let mut r = RecogniserConfig::default();
    r.phone_insertion_penalty = 0.0;
    assert!(matches!(
        MicSession::new(&c, &r),
        Err(RecogniserError::Config("phone_insertion_penalty"))
    ));
    for (start, prior_frames) in [
        (TTS_CEPSTRAL_MEAN, 0),
        (TTS_CEPSTRAL_MEAN, 501),
        ([f32::NAN; 13], 500),
    ] {
        let mut r = RecogniserConfig::default();
        r.cepstral_mean = CepstralMean::Adaptive { start, prior_frames };
        assert!(matches!(
            MicSession::new(&c, &r),
            Err(RecogniserError::Config("cepstral_mean"))
        ));
    }
    for bad in 0..4 {
        let mut level = InputLevel::default();
        match bad {
            0 => level.target_db = f32::NAN,
            1 => level.target_db = 3.0,
            2 => level.max_gain_db = 70.0,
            _ => level.max_cut_db = -1.0,
        }
        let mut r = RecogniserConfig::default();
        r.input_level = Some(level);
        assert!(matches!(
            MicSession::new(&c, &r),
            Err(RecogniserError::Config("input_level"))
        ));
    }
    let mut r = RecogniserConfig::default();
    r.model_dir = "/nonexistent".into();
    let err = MicSession::new(&c, &r).expect_err("a missing model was accepted");
    assert!(matches!(err, RecogniserError::Decoder(_)), "{err}");
}

/// `cepstral_mean_at` (a calibration screen's measurement) converts the rate as a session does:
/// the clip taken to 48 kHz (the decimator) and to 44.1 kHz (the resampler) measures close to
/// the clip itself, and far from the same samples misread as 16 kHz; at 16 kHz it is
/// `cepstral_mean_of`. Silence, a rate out of range and settings out of range are refused.
#[test]
fn cepstral_mean_at_converts_the_rate_and_refuses_silence() {
    let clip = clips::load(&speech_dir(), "female_slow");
    assert_eq!(clip.rate, 16_000);
    let r = RecogniserConfig::default();
    let x = &clip.samples;
    let at_16k = cepstral_mean_of(x, &r).expect("mean");
    assert_eq!(cepstral_mean_at(x, 16_000, &r).expect("mean"), at_16k);
    let distance = |a: &[f32; 13]| -> f32 { a.iter().zip(&at_16k).map(|(p, q)| (p - q).abs()).sum() };
    for rate in [48_000u32, 44_100] {
        // Linear interpolation to `rate`.
        let n = x.len() * rate as usize / 16_000;
        let up: Vec<f32> = (0..n)
            .map(|k| {
                let t = k as f64 * 16_000.0 / f64::from(rate);
                let (i, f) = (t as usize, (t - t.floor()) as f32);
                let b = x.get(i + 1).copied().unwrap_or(x[i]);
                x[i] + (b - x[i]) * f
            })
            .collect();
        let converted = cepstral_mean_at(&up, rate, &r).expect("mean");
        let misread = cepstral_mean_of(&up, &r).expect("mean");
        eprintln!(
            "{rate} Hz: converted {:.2} from the clip's mean, misread {:.2}",
            distance(&converted),
            distance(&misread)
        );
        assert!(
            distance(&converted) * 3.0 < distance(&misread),
            "{rate} Hz: converted {} against misread {}",
            distance(&converted),
            distance(&misread)
        );
    }
    assert!(matches!(
        cepstral_mean_at(&vec![0.0; 32_000], 16_000, &r),
        Err(RecogniserError::NoSpeech)
    ));
    assert!(matches!(
        cepstral_mean_at(&[], 16_000, &r),
        Err(RecogniserError::NoSpeech)
    ));
    assert!(matches!(
        cepstral_mean_at(x, 1, &r),
        Err(RecogniserError::Config("sample_rate"))
    ));
    // The settings a session would refuse are refused here too.
    let mut bad = RecogniserConfig::default();
    bad.output_delay_s = 99.0;
    assert!(matches!(
        cepstral_mean_of(x, &bad),
        Err(RecogniserError::Config("output_delay_s"))
    ));
}

/// `n` samples of a 50 ms click (a loud deterministic noise burst) at `at` in `room`'s noise
/// (uniform in ±`room`; 0: digital silence), at 16 kHz.
fn click_in(n: usize, at: usize, room: f32) -> Vec<f32> {
    let mut seed = 11u32;
    let mut noise = move || {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
    };
    (0..n)
        .map(|i| {
            let r = noise();
            if (at..at + 800).contains(&i) {
                0.8 * r
            } else {
                room * r
            }
        })
        .collect()
}

/// A calibration needs `MIN_CALIBRATION_SPEECH_S` of speech (`docs/microphone.md`,
/// "How much speech a calibration needs"): a 50 ms click in 3 s of digital silence or of a quiet
/// room's noise (−70 dBFS) gives a start far from any voice's (`measure_cepstral_mean`, without
/// the minimum: c0 75.1 and 28.9, against the dev voices' 48–61), and is refused with the speech heard and needed; a clip of speech
/// (espeak-ng, 4.8 s) is accepted, at 48 kHz too, with the mean `measure_cepstral_mean` gives.
#[test]
fn a_click_does_not_calibrate_and_a_clip_of_speech_does() {
    let r = RecogniserConfig::default();
    for room in [0.0, 0.0005] {
        let click = click_in(48_000, 16_000, room);
        let heard = calibration_speech_s(&click, 16_000, &r).expect("speech");
        let measured = measure_cepstral_mean(&click, 16_000, &r).expect("a click is measured");
        assert_eq!(measured.speech_s, heard);
        eprintln!("a click in a room of {room}: c0 {:.1}", measured.mean[0]);
        assert!(
            !(40.0..70.0).contains(&measured.mean[0]),
            "a click's c0 {}",
            measured.mean[0]
        );
        let err = cepstral_mean_at(&click, 16_000, &r).expect_err("a click calibrated");
        eprintln!("a click in a room of {room}: {err}");
        match err {
            RecogniserError::TooLittleSpeech { heard_s, needed_s } => {
                assert!(
                    heard_s <= 0.06 && heard_s == heard,
                    "heard {heard_s} s of a 50 ms click"
                );
                assert_eq!(needed_s, MIN_CALIBRATION_SPEECH_S);
            }
            e => panic!("a click: {e}"),
        }
        assert!(
            err.to_string().contains(&format!("{heard:.2} s of speech"))
                && err.to_string().contains("at least 3.00 s"),
            "the message says how much was heard and needed: {err}"
        );
    }
    let clip = clips::load(&speech_dir(), "female_slow");
    let heard = calibration_speech_s(&clip.samples, clip.rate, &r).expect("speech");
    assert!(
        heard >= MIN_CALIBRATION_SPEECH_S,
        "female_slow holds {heard} s of speech"
    );
    let measured = measure_cepstral_mean(&clip.samples, clip.rate, &r).expect("measured");
    assert_eq!(measured.speech_s, heard);
    assert_eq!(
        cepstral_mean_at(&clip.samples, clip.rate, &r).expect("accepted"),
        measured.mean
    );
    let up: Vec<f32> = clip.samples.iter().flat_map(|&x| [x; 3]).collect();
    let heard_48k = calibration_speech_s(&up, 48_000, &r).expect("speech");
    assert!(
        (heard_48k - heard).abs() <= 0.05,
        "48 kHz: {heard_48k} s against {heard} s"
    );
    assert!(cepstral_mean_at(&up, 48_000, &r).is_ok());
    assert!(matches!(
        calibration_speech_s(&clip.samples, 1, &r),
        Err(RecogniserError::Config("sample_rate"))
    ));
}
