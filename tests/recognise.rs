//! The recogniser path of the microphone mode (feature `pocketsphinx`; needs Debian
//! `libpocketsphinx-dev` and `pocketsphinx-en-us`): the audio thread's push does not allocate,
//! silence rests, recognised phones drive the phoneme-driven model (bilabials close), and bad
//! settings are refused. `examples/mic_eval.rs` prints the human-speech tables.
#![cfg(feature = "pocketsphinx")]

use std::time::Duration;

use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};
use lipsync::audio_only::CoarseClass;
use lipsync::recognise::{MicSession, RecogniserConfig, RecogniserError};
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
    m.flush_audio();
    while est.len() < n {
        m.sample(est.len() as f64 * 0.01, &mut out).expect("sample");
        est.push(out);
    }
    est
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

#[test]
fn recognised_phones_drive_the_phoneme_model() {
    let clip = clips::load(&speech_dir(), "male_normal");
    let (mut m, mut a) =
        MicSession::new(&config(clip.rate), &RecogniserConfig::default()).expect("recogniser");
    assert!((m.latency().output_delay_s - 0.2).abs() < 1e-9);
    let est = play(&mut m, &mut a, &clip.samples, clip.rate, clip.reference.len());
    assert!(m.session().scheduled_phonemes() > 10, "few phonemes recognised");
    let (mut agree, mut n) = (0, 0);
    for (r, e) in clip.reference.iter().zip(&est) {
        let r = CoarseClass::of_sources(r, FLOOR);
        if r != CoarseClass::Rest {
            n += 1;
            agree += usize::from(r.mouth() == CoarseClass::of_sources(e, FLOOR).mouth());
        }
    }
    let agreement = agree as f64 / n as f64;
    eprintln!("espeak-ng male_normal through the recogniser: {agreement:.3} over {n} frames");
    // Measured: see the figure above; espeak-ng is outside the acoustic model's training data,
    // so this is a floor against a broken pipeline (an all-closed mouth scores about 0.3).
    assert!(agreement >= 0.45, "agreement {agreement:.3}");
    // The model's rules apply to recognised phones: some frame shows a full closure.
    assert!(
        est.iter().any(|s| s[Viseme::Mmm.index()] > 0.5),
        "no bilabial closure"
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
    let mut r = RecogniserConfig::default();
    r.model_dir = "/nonexistent".into();
    let err = MicSession::new(&c, &r).expect_err("a missing model was accepted");
    assert!(matches!(err, RecogniserError::Decoder(_)), "{err}");
}
