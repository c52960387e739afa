use super::*;

#[test]
fn finds_the_period_of_a_harmonic_tone() {
    let rate = 8000.0;
    let mut det = PeriodDetector::new(rate, 55.0, 600.0, LagParams::DEFAULT);
    for f0 in [60.0f32, 110.0, 220.0, 400.0, 590.0] {
        let seg: Vec<f32> = (0..det.segment_len())
            .map(|i| {
                let t = i as f32 / rate;
                (1..6)
                    .map(|h| (2.0 * std::f32::consts::PI * f0 * h as f32 * t).sin() / h as f32)
                    .sum()
            })
            .collect();
        let est = det.estimate(&seg, 0.0);
        let cents = 1200.0 * (est.f0_hz / f0).log2();
        assert!(cents.abs() < 10.0, "f0 {f0}: got {} ({cents} cents)", est.f0_hz);
        assert!(est.aperiodicity < 0.1);
    }
}

#[test]
fn the_contour_run_counts_steady_calls_and_restarts_on_a_break() {
    let rate = 8000.0;
    let mut det = PeriodDetector::new(rate, 55.0, 600.0, LagParams::DEFAULT);
    let tone = |f0: f32, len: usize| -> Vec<f32> {
        (0..len)
            .map(|i| {
                let t = i as f32 / rate;
                (1..6)
                    .map(|h| (2.0 * std::f32::consts::PI * f0 * h as f32 * t).sin() / h as f32)
                    .sum()
            })
            .collect()
    };
    let seg = tone(150.0, det.segment_len());
    // A call without a previous F0 starts no run; each call near the previous F0 adds one.
    det.estimate(&seg, 0.0);
    assert_eq!(det.contour_run, 0);
    for k in 1..=3 {
        det.estimate(&seg, 151.0);
        assert_eq!(det.contour_run, k);
    }
    // A previous F0 an octave away breaks the run, and so does a call without one.
    det.estimate(&seg, 300.0);
    assert_eq!(det.contour_run, 0);
    det.estimate(&seg, 151.0);
    det.estimate(&seg, 151.0);
    assert_eq!(det.contour_run, 2);
    det.estimate(&seg, 0.0);
    assert_eq!(det.contour_run, 0);
    // A segment too short to analyse returns early and breaks it too.
    det.estimate(&seg, 151.0);
    assert_eq!(det.contour_run, 1);
    det.estimate(&seg[..10], 151.0);
    assert_eq!(det.contour_run, 0);
    // Copied into a scratch detector, and cleared by a reset.
    det.estimate(&seg, 151.0);
    let mut scratch = PeriodDetector::new(rate, 55.0, 600.0, LagParams::DEFAULT);
    det.run_before = 4;
    scratch.copy_state_from(&det);
    assert_eq!(scratch.contour_run, 1);
    assert_eq!(scratch.run_before, 4, "the run the last call started from");
    scratch.reset();
    assert_eq!(scratch.contour_run, 0);
    assert_eq!(scratch.run_before, 0);
}

#[test]
fn an_onsets_rise_in_level_is_divided_out_of_its_strength() {
    // A 64 Hz voice starting 4 ms into the window, its amplitude rising as the square of a
    // 25 ms ramp (as at `voicing_eval`'s low male onsets, seed 1, 8.74 s): periodic, but
    // its level differs between the parts that its 125-lag period compares (0.43 as
    // measured, 0.91 with the rise divided out).
    let rate = 8000.0;
    let mut det = PeriodDetector::new(rate, 55.0, 600.0, LagParams::DEFAULT);
    let f0 = 64.0f32;
    let ramp = |i: usize| ((i as f32 - 30.0) / 200.0).clamp(0.0, 1.0).powi(2);
    let seg: Vec<f32> = (0..det.segment_len())
        .map(|i| {
            let t = i as f32 / rate;
            let tone: f32 = (1..6)
                .map(|h| (2.0 * std::f32::consts::PI * f0 * h as f32 * t).sin() / h as f32)
                .sum();
            ramp(i) * tone
        })
        .collect();
    let est = det.estimate(&seg, 0.0);
    assert!((1200.0 * (est.f0_hz / f0).log2()).abs() < 50.0, "{est:?}");
    assert!(est.strength < 0.6, "{est:?}");
    assert!(
        est.rising_strength >= 0.6 && est.rising_strength > est.strength + 0.1,
        "{est:?}"
    );
    // Not where a previous F0 was given (voicing continues), nor where the level falls.
    assert_eq!(det.estimate(&seg, 64.0).rising_strength, 0.0);
    let falling: Vec<f32> = seg.iter().rev().copied().collect();
    assert_eq!(det.estimate(&falling, 0.0).rising_strength, 0.0);
}

#[test]
fn packed_autocorrelation_equals_the_direct_sum() {
    // The two-for-one FFT path against Σ x[j]·x[j+τ] computed directly, on a segment
    // with an odd-harmonic tone, an offset and a deterministic pseudo-random part, at
    // settings that give a power-of-two length (8 kHz: n = 512, even `tau_max`), mixed
    // radices with an odd `tau_max` (11.025 kHz: 640, `tau_max` 201) and a long one (a
    // 35 Hz floor at 15.999 kHz: 1440).
    for (rate, fmin, n) in [(8000.0, 55.0, 512), (11025.0, 55.0, 640), (15999.0, 35.0, 1440)] {
        let mut det = PeriodDetector::new(rate, fmin, 600.0, LagParams::DEFAULT);
        assert_eq!(det.packed.len() * 2, n, "{rate} Hz, {fmin} Hz floor");
        let len = det.segment_len();
        let mut state = 0x2545_f491u32;
        let seg: Vec<f32> = (0..len)
            .map(|i| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                let noise = (state as f32 / u32::MAX as f32) - 0.5;
                (0.37 * i as f32).sin() + 0.2 * (1.3 * i as f32).sin() + 0.1 + 0.3 * noise
            })
            .collect();
        det.autocorrelate(&seg);
        let peak: f64 = seg.iter().map(|&x| f64::from(x) * f64::from(x)).sum();
        for tau in 0..=det.tau_max {
            let direct: f64 = (0..len - tau)
                .map(|j| f64::from(seg[j]) * f64::from(seg[j + tau]))
                .sum();
            let packed = f64::from(det.autocorr[tau]) * det.scale;
            assert!(
                (packed - direct).abs() < 1e-5 * peak,
                "{rate} Hz, lag {tau}: {packed} vs {direct}"
            );
        }
    }
}

#[test]
fn silence_is_aperiodic() {
    let mut det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
    let seg = vec![0.0; det.segment_len()];
    assert_eq!(det.estimate(&seg, 0.0).aperiodicity, 1.0);
}

#[test]
fn fft_lengths_prefer_a_power_of_two_only_when_it_is_close() {
    // 16 kHz (decimated to 8 kHz, 55 Hz floor): 439 points.
    assert_eq!(fft_len(439), 512);
    // 22.05 kHz decimated to 11.025 kHz: 604 points; 1024 would be 60 % more than 640.
    assert_eq!(fft_len(604), 640);
    assert_eq!(fft_len(481), 512);
    assert_eq!(fft_len(700), 720);
}

#[test]
fn fft_sizes_are_smooth() {
    assert_eq!(fft_friendly(7), 16);
    assert_eq!(fft_friendly(439), 480);
    assert_eq!(fft_friendly(481), 512);
    assert_eq!(fft_friendly(720), 720);
    assert_eq!(fft_friendly(721), 768);
}

#[test]
fn a_halved_onset_marks_the_next_call_only_and_is_carried_with_the_state() {
    let rate = 8000.0;
    let mut det = PeriodDetector::new(rate, 55.0, 600.0, LagParams::DEFAULT);
    let seg: Vec<f32> = (0..det.segment_len())
        .map(|i| (2.0 * std::f32::consts::PI * 150.0 * i as f32 / rate).sin())
        .collect();
    // The mark the last call left (`halved_before`) is what the next call's choice reads…
    det.halved_before = true;
    det.estimate(&seg, 150.0);
    assert!(det.after_half);
    // …for that call only: a tone's choice halves nothing, so the call after reads none.
    assert!(!det.halved_before);
    det.estimate(&seg, 150.0);
    assert!(!det.after_half);
    // A call that returns early (silence) clears it too.
    det.halved_before = true;
    det.estimate(&vec![0.0; det.segment_len()], 150.0);
    assert!(!det.halved_before);
    // A scratch detector takes it over with the rest of the state, and a reset forgets it.
    det.halved_before = true;
    let mut scratch = PeriodDetector::new(rate, 55.0, 600.0, LagParams::DEFAULT);
    scratch.copy_state_from(&det);
    assert!(scratch.halved_before);
    det.reset();
    assert!(!det.halved_before);
}
