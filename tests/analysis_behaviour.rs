//! Analyzer behaviour beyond raw accuracy: causality, bad input, running statistics, interval
//! queries and configuration errors.

use lipsync::analysis::{
    analyze_all, Analyzer, AnalyzerConfig, ConfigError, Frame, FrameHistory, StatsConfig, VoiceProfile,
};
use lipsync_testkit::synth::{render, score, Segment, Vowel};

fn config(rate: u32) -> AnalyzerConfig {
    let mut c = AnalyzerConfig::default();
    c.sample_rate = rate;
    c
}

fn frames(samples: &[f32], cfg: AnalyzerConfig) -> Vec<Frame> {
    analyze_all(samples, cfg).expect("valid config")
}

#[test]
fn frames_use_no_audio_beyond_the_stated_lookahead() {
    // The default F0 floor (the voicing decision waits one hop for the next frame) and the
    // lowest one (it does not: the window alone reaches 28.6 ms).
    for (rate, fmin_hz) in [(8_000, 55.0), (16_000, 55.0), (44_100, 55.0), (16_000, 35.0)] {
        let mut cfg = config(rate);
        cfg.fmin_hz = fmin_hz;
        let analyzer = Analyzer::new(cfg).expect("valid");
        let lookahead = analyzer.lookahead_s();
        let reach = analyzer.window_reach_samples() as f64 / f64::from(rate);
        assert!(lookahead <= 0.030, "{rate}: lookahead {lookahead}");
        let waits = if fmin_hz < 50.0 {
            0.0
        } else {
            analyzer.hop_samples().ceil()
        };
        assert_eq!(
            analyzer.lookahead_samples(),
            analyzer.window_reach_samples() + waits as u64,
            "{rate} Hz, {fmin_hz} Hz floor"
        );
        let base = render(
            &[
                Segment::glide(1.0, 100.0, 250.0, Vowel::A),
                Segment::vowel(1.0, 180.0, Vowel::I, -20.0),
            ],
            rate,
            1,
        );
        let cut = rate as usize; // change everything from 1.0 s on
        let mut changed = base.samples.clone();
        for (i, x) in changed.iter_mut().enumerate().skip(cut) {
            *x = 0.5 * ((i * 7919) % 1000) as f32 / 1000.0 - 0.25;
        }
        let a = frames(&base.samples, cfg);
        let b = frames(&changed, cfg);
        // Flushing emits every frame, the last one decided with the padding after the end.
        assert_eq!(
            a.len(),
            201,
            "{rate} Hz, {fmin_hz} Hz floor: frames at 0, 10 ms, …, 2.00 s"
        );
        let cut_s = cut as f64 / f64::from(rate);
        let mut compared = 0;
        for (fa, fb) in a.iter().zip(&b) {
            if fa.time_s + lookahead < cut_s {
                assert_eq!(fa, fb, "{rate} Hz: frame at {} s saw the future", fa.time_s);
                compared += 1;
            }
        }
        assert!(compared > 90);
        // …and the window's reach is tight: the first frame whose window reaches past the cut
        // does change (its intensity). The decision's wait for the next frame changes a
        // frame only where the next frame decides it (the voicing tests show when).
        let first_after = a
            .iter()
            .zip(&b)
            .find(|(fa, _)| fa.time_s + reach >= cut_s + 0.002)
            .expect("frames after the cut");
        assert_ne!(first_after.0.rms_db, first_after.1.rms_db);
    }
}

#[test]
fn non_finite_samples_mark_frames_invalid_and_never_reach_outputs() {
    let rate = 16_000;
    let mut s = render(&[Segment::vowel(2.0, 150.0, Vowel::A, -20.0)], rate, 1).samples;
    for (i, x) in s.iter_mut().enumerate() {
        if i % 4000 == 17 {
            *x = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][i % 3];
        }
    }
    let fr = frames(&s, config(rate));
    let invalid = fr.iter().filter(|f| !f.valid).count();
    assert!(invalid > 0);
    for f in &fr {
        assert!(f.f0_hz.is_finite() && f.rms_db.is_finite() && f.confidence.is_finite());
        let st = f.stats;
        for v in [
            st.f0_mean_hz,
            st.f0_low_hz,
            st.f0_high_hz,
            st.rms_mean_db,
            st.rms_low_db,
            st.rms_high_db,
        ] {
            assert!(v.is_finite(), "{st:?}");
        }
        if !f.valid {
            assert!(!f.voiced);
        }
    }
    // Valid frames between the bad samples are still tracked.
    let voiced = fr.iter().filter(|f| f.voiced).count();
    assert!(voiced > fr.len() / 2, "{voiced} of {}", fr.len());
    let last = fr.last().expect("frames");
    assert!((last.stats.f0_mean_hz - 150.0).abs() < 10.0, "{:?}", last.stats);
}

#[test]
fn silence_is_unvoiced_and_reports_the_floor() {
    let fr = frames(&vec![0.0; 32_000], config(16_000));
    assert!(fr
        .iter()
        .all(|f| !f.voiced && f.rms_db == lipsync::analysis::RMS_FLOOR_DB));
    assert_eq!(fr.len(), 201, "frames at 0, 10 ms, …, 2.00 s");
    assert_eq!(
        fr.last().map(|f| f.stats.f0_mean_hz),
        Some(VoiceProfile::AUTO.f0_mean_hz)
    );
}

#[test]
fn dc_offset_clipping_and_quiet_speech_are_tracked() {
    let rate = 16_000;
    let segs = [
        Segment::vowel(0.6, 120.0, Vowel::A, -20.0),
        Segment::vowel(0.6, 240.0, Vowel::I, -20.0),
    ];
    let sig = render(&segs, rate, 1);
    let guard = 0.03;
    let check = |samples: &[f32], what: &str| {
        let fr = frames(samples, config(rate));
        let est: Vec<(f64, f32)> = fr.iter().map(|f| (f.time_s, f.f0_hz)).collect();
        let s = score(&est, &sig, guard);
        assert!(s.within_50_cents >= 0.98, "{what}: {s:?}");
    };
    let dc: Vec<f32> = sig.samples.iter().map(|x| x + 0.4).collect();
    check(&dc, "DC offset");
    let clipped: Vec<f32> = sig.samples.iter().map(|x| (x * 40.0).clamp(-1.0, 1.0)).collect();
    check(&clipped, "clipped");
    let quiet: Vec<f32> = sig.samples.iter().map(|x| x * 0.01).collect(); // −60 dBFS RMS
    check(&quiet, "quiet (−60 dBFS)");
    let denormal: Vec<f32> = sig.samples.iter().map(|x| x + 1e-39).collect();
    check(&denormal, "denormal noise");
}

#[test]
fn white_noise_is_unvoiced() {
    let rate = 16_000;
    let sig = render(
        &[Segment::Noise {
            dur_s: 3.0,
            level_db: -12.0,
        }],
        rate,
        9,
    );
    let fr = frames(&sig.samples, config(rate));
    let voiced = fr.iter().filter(|f| f.voiced).count() as f64 / fr.len() as f64;
    assert!(voiced <= 0.05, "{voiced}");
}

#[test]
fn running_statistics_follow_the_speaker_and_start_from_the_profile() {
    let rate = 16_000;
    let cfg = {
        let mut c = AnalyzerConfig::default();
        c.sample_rate = rate;
        c.stats = {
            let mut c = StatsConfig::default();
            c.window_s = 3.0;
            c.voice = VoiceProfile::MALE;
            c
        };
        c
    };
    let sig = render(
        &[
            Segment::Silence { dur_s: 0.5 },
            Segment::vowel(4.0, 110.0, Vowel::A, -25.0),
            Segment::vowel(4.0, 220.0, Vowel::A, -15.0),
        ],
        rate,
        1,
    );
    let fr = frames(&sig.samples, cfg);
    let at = |t: f64| fr.iter().find(|f| f.time_s >= t).map(|f| f.stats).expect("frame");
    // Before any speech: exactly the profile.
    assert_eq!(at(0.2).f0_mean_hz, VoiceProfile::MALE.f0_mean_hz);
    assert_eq!(at(0.2).speech_s, 0.0);
    // After 4 s at 110 Hz (window 3 s, prior 3 s): half way between 120 and 110.
    let s1 = at(4.45);
    assert!((s1.f0_mean_hz - 115.0).abs() < 1.5, "{s1:?}");
    assert!((s1.speech_s - 3.0).abs() < 0.05);
    // After 4 s at 220 Hz the window holds only the new voice: (120·3 + 220·3)/6 = 170.
    let s2 = at(8.45);
    assert!((s2.f0_mean_hz - 170.0).abs() < 2.0, "{s2:?}");
    assert!(
        (s2.rms_mean_db - (-24.0 * 0.5 + -15.0 * 0.5)).abs() < 1.0,
        "{s2:?}"
    );
}

#[test]
fn interval_means_are_partial_while_arriving_and_settle() {
    let rate = 16_000;
    let sig = render(
        &[
            Segment::vowel(0.5, 100.0, Vowel::A, -20.0),
            Segment::vowel(0.5, 200.0, Vowel::A, -20.0),
        ],
        rate,
        1,
    );
    let mut analyzer = Analyzer::new(config(rate)).expect("valid");
    let mut hist = FrameHistory::new(analyzer.hop_s(), 1000);
    // Interval [0.2, 0.8] straddles both pitches; feed up to 0.6 s first.
    analyzer.process(&sig.samples[..9_600], |f| {
        hist.push(f);
    });
    let partial = hist.interval(0.2, 0.8);
    assert!(!partial.complete);
    let p = partial.f0_hz.expect("voiced frames so far");
    analyzer.process(&sig.samples[9_600..], |f| {
        hist.push(f);
    });
    analyzer.flush(|f| {
        hist.push(f);
    });
    let full = hist.interval(0.2, 0.8);
    assert!(full.complete);
    let f = full.f0_hz.expect("voiced");
    assert!(p < f, "partial {p} should lean to the 100 Hz part, full {f}");
    assert!((f - 150.0).abs() < 8.0, "{f}");
    // A sub-hop interval takes the nearest frame.
    assert_eq!(hist.interval(0.301, 0.302).frames, 1);
}

#[test]
fn history_evicts_old_frames_but_keeps_exact_means_for_what_it_holds() {
    let rate = 16_000;
    let sig = render(&[Segment::glide(3.0, 100.0, 300.0, Vowel::A)], rate, 1);
    let all = frames(&sig.samples, config(rate));
    let mut hist = FrameHistory::new(0.01, 50);
    for f in &all {
        hist.push(f);
    }
    let (t0, t1) = (2.7, 2.9);
    let expected: Vec<f32> = all
        .iter()
        .filter(|f| f.time_s >= t0 - 1e-9 && f.time_s <= t1 + 1e-9 && f.voiced)
        .map(|f| f.f0_hz)
        .collect();
    let mean = expected.iter().sum::<f32>() / expected.len() as f32;
    let got = hist.interval(t0, t1);
    assert!(
        (got.f0_hz.unwrap_or(0.0) - mean).abs() < 0.01,
        "{got:?} vs {mean}"
    );
    // An interval reaching before the held frames only counts what is held.
    let clipped = hist.interval(0.0, 2.6);
    assert!(clipped.frames <= 50);
}

#[test]
fn bad_configurations_are_refused_with_the_reason() {
    for rate in [0, 1, 7_999, 192_001, 1_000_000_000] {
        let err = Analyzer::new(config(rate)).expect_err("refused");
        assert_eq!(err, ConfigError::SampleRate(rate));
        assert!(err.to_string().contains(&rate.to_string()));
    }
    let bad = [
        {
            let mut c = AnalyzerConfig::default();
            c.fmin_hz = 20.0;
            c
        },
        {
            let mut c = AnalyzerConfig::default();
            c.fmin_hz = 300.0;
            c.fmax_hz = 200.0;
            c
        },
        {
            let mut c = AnalyzerConfig::default();
            c.hop_s = f64::NAN;
            c
        },
        {
            let mut c = AnalyzerConfig::default();
            c.hop_s = 0.0;
            c
        },
    ];
    for cfg in bad {
        assert!(Analyzer::new(cfg).is_err(), "{cfg:?}");
    }
    // Any valid F0 floor keeps the lookahead within 30 ms.
    for rate in [8_000, 11_025, 16_000, 22_050, 44_100, 48_000, 96_000, 192_000] {
        let a = Analyzer::new({
            let mut c = AnalyzerConfig::default();
            c.sample_rate = rate;
            c.fmin_hz = 35.0;
            c
        })
        .expect("valid");
        assert!(a.lookahead_s() <= 0.030, "{rate}: {}", a.lookahead_s());
        // There the voicing decision does not wait for the next frame: the window alone
        // reaches 28.6 ms.
        assert_eq!(a.lookahead_samples(), a.window_reach_samples(), "{rate}");
    }
}

#[test]
fn interleaved_input_is_downmixed() {
    let rate = 16_000;
    let mono = render(&[Segment::vowel(1.0, 200.0, Vowel::A, -20.0)], rate, 1).samples;
    let stereo: Vec<f32> = mono.iter().flat_map(|&x| [x, x]).collect();
    let mut a = Analyzer::new(config(rate)).expect("valid");
    let mut from_stereo = Vec::new();
    a.process_interleaved(&stereo, 2, |f| from_stereo.push(*f));
    let mut b = Analyzer::new(config(rate)).expect("valid");
    let mut from_mono = Vec::new();
    b.process(&mono, |f| from_mono.push(*f));
    assert_eq!(from_stereo, from_mono);
}
