use super::*;

fn run(samples: &[f32], block: usize) -> Vec<Frame> {
    let mut a = Analyzer::new(AnalyzerConfig {
        sample_rate: 48_000,
        ..AnalyzerConfig::default()
    })
    .expect("valid");
    let mut out = Vec::new();
    for b in samples.chunks(block) {
        a.process(b, |f| out.push(*f));
    }
    a.flush(|f| out.push(*f));
    out
}

#[test]
fn a_scratch_copy_flushes_the_frames_the_analyzer_itself_would() {
    // A steady 140 Hz contour (the period choice's jump costs depend on how long it has
    // been steady) whose last 10-50 ms gain a 70 Hz or a 56 Hz component: the frames the
    // flush decides must be the same from the analyzer and from a scratch copy of it
    // (`Engine::flush`). (At 70 Hz the octave-low cost holds the 140 Hz peak off a steady
    // contour too, so only 56 Hz, two and a half periods, tells a copy that forgot the
    // contour.)
    let cfg = AnalyzerConfig {
        sample_rate: 16_000,
        ..AnalyzerConfig::default()
    };
    let mut differed_without_the_contour = 0;
    for (tail_ms, low_hz) in [10usize, 20, 30, 40, 50]
        .into_iter()
        .flat_map(|ms| [(ms, 70.0f32), (ms, 56.0)])
    {
        for w in [0.2f32, 0.3, 0.4, 0.5, 0.7, 1.0] {
            let n = 16_000;
            let cut = n - tail_ms * 16;
            let tau = 2.0 * std::f32::consts::PI;
            let samples: Vec<f32> = (0..n)
                .map(|i| {
                    let t = i as f32 / 16_000.0;
                    let base: f32 = (1..6)
                        .map(|h| (tau * 140.0 * h as f32 * t).sin() / h as f32)
                        .sum();
                    let low = if i >= cut {
                        w * (tau * low_hz * t).sin() + w * 0.5 * (tau * 3.0 * low_hz * t).sin()
                    } else {
                        0.0
                    };
                    (base + low) * 0.2
                })
                .collect();
            let mut a = Analyzer::new(cfg).expect("valid");
            a.process(&samples, |_| {});
            let mut scratch = Analyzer::new(cfg).expect("valid");
            scratch.copy_state_from(&a);
            let mut fresh = Analyzer::new(cfg).expect("valid");
            fresh.copy_state_from(&a);
            fresh.detector.reset();
            let (mut own, mut copied, mut forgot) = (Vec::new(), Vec::new(), Vec::new());
            a.flush(|f| own.push(*f));
            scratch.flush(|f| copied.push(*f));
            fresh.flush(|f| forgot.push(*f));
            assert_eq!(own, copied, "tail {tail_ms} ms at {low_hz} Hz, weight {w}");
            differed_without_the_contour += usize::from(own != forgot);
        }
    }
    // The case matters: without the contour some of these endings come out otherwise.
    assert!(differed_without_the_contour > 0);
}

#[test]
fn block_size_does_not_change_frames() {
    // Runs split at frame emissions and ring wraps; any block size must give the same bits.
    let samples: Vec<f32> = (0..48_000)
        .map(|i| {
            let t = i as f32 / 48_000.0;
            let x = (2.0 * std::f32::consts::PI * 140.0 * t).sin() * 0.3;
            if i == 20_011 {
                f32::NAN
            } else {
                x
            }
        })
        .collect();
    let whole = run(&samples, samples.len());
    assert!(whole.iter().any(|f| f.voiced) && whole.iter().any(|f| !f.valid));
    for block in [1, 7, 480, 1751, 4096] {
        assert_eq!(run(&samples, block), whole, "block {block}");
    }
    let stereo: Vec<f32> = samples.iter().flat_map(|&x| [x, x]).collect();
    let mut a = Analyzer::new(AnalyzerConfig {
        sample_rate: 48_000,
        ..AnalyzerConfig::default()
    })
    .expect("valid");
    let mut out = Vec::new();
    for b in stereo.chunks(998) {
        a.process_interleaved(b, 2, |f| out.push(*f));
    }
    a.flush(|f| out.push(*f));
    assert_eq!(out, whole);
}

#[test]
fn at_8_khz_a_voice_with_most_of_its_power_above_the_low_pass_is_voiced() {
    // Partials at 150 Hz under 1.5 kHz, and about eight times their power at 2.4-3.6 kHz (the
    // upper formants, as the speech-like voices have them at 8 kHz): the band-share rule
    // is off under 16 kHz.
    let rate = 8_000.0f32;
    let tau = 2.0 * std::f32::consts::PI;
    let samples: Vec<f32> = (0..8_000)
        .map(|i| {
            let t = i as f32 / rate;
            let low: f32 = (1..=10)
                .map(|k| 0.1 / k as f32 * (tau * 150.0 * k as f32 * t).sin())
                .sum();
            let high: f32 = (16..=24).map(|k| 0.12 * (tau * 150.0 * k as f32 * t).sin()).sum();
            low + high
        })
        .collect();
    let config = AnalyzerConfig {
        sample_rate: 8_000,
        ..AnalyzerConfig::default()
    };
    let frames = analyze_all(&samples, config).expect("valid");
    let inner = frames.get(10..90).unwrap_or_default();
    assert!(!inner.is_empty() && inner.iter().all(|f| f.voiced));
}

#[test]
fn a_voice_under_louder_power_above_the_low_pass_is_not_voiced() {
    // A 150 Hz voice with harmonics under 1.5 kHz (mean square 0.5·Σ a²), plus
    // `hf_power` times its power in 40 partials between 3 and 7 kHz at frequencies that
    // share no period with it (a sibilant's band, which the low-pass removes).
    let rate = 16_000.0f32;
    let tau = 2.0 * std::f32::consts::PI;
    let voice_amps = [0.2f32, 0.15, 0.1, 0.08, 0.05, 0.04, 0.03, 0.02, 0.02, 0.01];
    let voice_power: f32 = voice_amps.iter().map(|a| 0.5 * a * a).sum();
    let voiced_share = |hf_power: f32| {
        let hf_amp = (2.0 * hf_power * voice_power / 40.0).sqrt();
        let samples: Vec<f32> = (0..16_000)
            .map(|i| {
                let t = i as f32 / rate;
                let voice: f32 = voice_amps
                    .iter()
                    .enumerate()
                    .map(|(k, a)| a * (tau * 150.0 * (k + 1) as f32 * t).sin())
                    .sum();
                let hf: f32 = (0..40)
                    .map(|k| {
                        let f = 3_000.0 + 101.3 * k as f32 + 7.7 * (k * k % 13) as f32;
                        hf_amp * (tau * f * t + 0.37 * (k * k) as f32).sin()
                    })
                    .sum();
                voice + hf
            })
            .collect();
        let frames = analyze_all(&samples, AnalyzerConfig::default()).expect("valid");
        let inner = frames.get(10..90).unwrap_or_default();
        inner.iter().filter(|f| f.voiced).count() as f32 / inner.len().max(1) as f32
    };
    // At most half the power above 2 kHz: voiced throughout…
    assert_eq!(voiced_share(0.0), 1.0);
    assert_eq!(voiced_share(1.0), 1.0);
    // …three quarters of it there (a share of 0.25 under the low-pass, under 0.35): not.
    assert_eq!(voiced_share(3.0), 0.0);
}
