//! Evidence that the model does what the paper promises, on espeak-ng speech whose phoneme
//! timings come from espeak-ng's own phoneme events (exact ground truth): male and female
//! voices, slow, normal and fast rates. The clips are in `tests/data/speech/`.

use lipsync::analysis::VoiceProfile;
use lipsync::bake::{bake, BakeOptions, Baked, StatsSource};
use lipsync::coarticulation::{Articulation, FastSpeech, Influence};
use lipsync::formats::PhonemeTrack;
use lipsync::rig::Rig;
use lipsync::viseme::{visemes_for, Viseme};
use lipsync_testkit::alignment::{labiodental_dominates_at, lips_closed_at, sources_at, vowel_peak_s, Seg};
use lipsync_testkit::clips::speech_clip;

fn options(voice: VoiceProfile) -> BakeOptions {
    let mut o = BakeOptions::default();
    o.fps = 1000.0; // 1 ms resolution for the measurements
    o.analyzer.stats.voice = voice;
    o
}

fn bake_clip(name: &str, options: &BakeOptions) -> Baked {
    let (samples, rate, track) = speech_clip(name);
    bake(
        &samples,
        rate,
        &track,
        &Rig::preset("paper").expect("preset"),
        options,
    )
    .expect("bake")
}

const CLIPS: [(&str, VoiceProfile); 6] = [
    ("male_slow", VoiceProfile::MALE),
    ("male_normal", VoiceProfile::MALE),
    ("male_fast", VoiceProfile::MALE),
    ("female_slow", VoiceProfile::FEMALE),
    ("female_normal", VoiceProfile::FEMALE),
    ("female_fast", VoiceProfile::FEMALE),
];

/// The bake's phones (pauses left out) as the segments the test kit's checks read: one
/// definition of "closed", "FFF dominates" and "peaks inside" for this test and the aligner's.
fn phone_segments(b: &Baked) -> Vec<Seg> {
    b.units
        .iter()
        .filter_map(|u| match u.what {
            Articulation::Phone(p) => Some(Seg::new(p, u.start_s, u.end_s)),
            _ => None,
        })
        .collect()
}

#[test]
fn bilabials_close_and_labiodentals_dominate_at_their_midpoints() {
    for (name, voice) in CLIPS {
        let b = bake_clip(name, &options(voice));
        let (mut bilabials, mut labiodentals) = (0, 0);
        for s in phone_segments(&b) {
            let mid = 0.5 * (s.start + s.end);
            if s.phone.is_bilabial() {
                bilabials += 1;
                assert!(
                    lips_closed_at(&b, mid),
                    "{name}: {} at {mid:.3} not closed (MMM ≥ 0.9, vowels ≤ 0.1): {:?}",
                    s.phone.ipa(),
                    sources_at(&b, mid)
                );
            }
            if s.phone.is_labiodental() {
                labiodentals += 1;
                assert!(
                    labiodental_dominates_at(&b, mid),
                    "{name}: {} at {mid:.3}: FFF not above every other viseme: {:?}",
                    s.phone.ipa(),
                    sources_at(&b, mid)
                );
            }
        }
        assert!(
            bilabials >= 8 && labiodentals >= 4,
            "{name}: {bilabials} / {labiodentals}"
        );
    }
}

#[test]
fn every_vowel_of_60_ms_or_more_peaks_inside_itself() {
    for (name, voice) in CLIPS {
        let b = bake_clip(name, &options(voice));
        let segments = phone_segments(&b);
        let mut checked = 0;
        for (k, s) in segments.iter().enumerate() {
            if !s.phone.is_vowel() || s.end - s.start < 0.06 {
                continue;
            }
            let peak = vowel_peak_s(&b, &segments, k);
            assert!(
                peak >= s.start - 1e-3 && peak <= s.end + 1e-3,
                "{name}: {} [{:.3}, {:.3}] peaks at {peak:.3}",
                s.phone.ipa(),
                s.start,
                s.end
            );
            checked += 1;
        }
        assert!(checked >= 5, "{name}: {checked} vowels checked");
    }
}

fn spearman(xs: &[f64]) -> f64 {
    // Rank correlation of xs against 1..n (no ties expected).
    let n = xs.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
    let mut rank = vec![0.0; n];
    for (r, &i) in idx.iter().enumerate() {
        rank[i] = r as f64;
    }
    let d2: f64 = rank.iter().enumerate().map(|(i, r)| (i as f64 - r).powi(2)).sum();
    1.0 - 6.0 * d2 / (n as f64 * (n as f64 * n as f64 - 1.0))
}

/// Each vowel's start and its viseme's highest weight inside the vowel.
fn vowel_peaks(b: &Baked) -> Vec<(f64, f64)> {
    let mut peaks = Vec::new();
    for u in &b.units {
        let Articulation::Phone(p) = u.what else { continue };
        if !p.is_vowel() {
            continue;
        }
        let v = visemes_for(&p).first();
        let first = (u.start_s * b.fps).ceil() as usize;
        let last = ((u.end_s * b.fps).floor() as usize).min(b.sources.len() - 1);
        let peak = b.sources[first..=last]
            .iter()
            .map(|s| s[v.index()])
            .fold(0.0f32, f32::max);
        peaks.push((u.start_s, f64::from(peak)));
    }
    peaks
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    sum / n.max(1) as f64
}

/// Mean over the clip's vowels of the vowel viseme's highest weight inside the vowel.
fn mean_vowel_peak(b: &Baked) -> f64 {
    mean(vowel_peaks(b).into_iter().map(|(_, p)| p))
}

#[test]
fn rising_pitch_and_loudness_give_rising_vowel_peaks() {
    let mut means = Vec::new();
    for i in 1..=5 {
        let b = bake_clip(&format!("sweep_{i}"), &options(VoiceProfile::MALE));
        // The model's own output, before the rig clamps (and would map a NaN to 0).
        for src in &b.sources {
            assert!(
                src.iter().all(|w| w.is_finite() && (0.0..=1.0).contains(w)),
                "{src:?}"
            );
        }
        means.push(mean_vowel_peak(&b));
    }
    let rho = spearman(&means);
    println!("sweep mean vowel peaks {means:?}, Spearman ρ = {rho:.3}");
    assert!(rho >= 0.9, "ρ = {rho}: {means:?}");
    assert!(means[4] - means[0] > 0.1, "{means:?}");
}

/// Total overlap between consecutive viseme instances, in seconds.
fn overlap_s(b: &Baked) -> f64 {
    let inst = b.timeline.instances();
    inst.windows(2)
        .map(|w| (w[0].end_s - w[1].start_s).max(0.0))
        .sum()
}

#[test]
fn figure_5_overlap_grows_with_the_influence_coefficient() {
    let mut overlaps = Vec::new();
    for c in [0.1f32, 0.5, 1.0] {
        let mut o = options(VoiceProfile::MALE);
        o.model.coarticulation.influence = Influence::uniform(c);
        o.model.coarticulation.fast_speech = FastSpeech::Always;
        overlaps.push(overlap_s(&bake_clip("kids_door", &o)));
    }
    println!("Figure 5 overlaps (c = 0.1, 0.5, 1): {overlaps:?}");
    assert!(
        overlaps[0] < overlaps[1] && overlaps[1] < overlaps[2],
        "{overlaps:?}"
    );
    assert!(overlaps[0] < 0.5 * overlaps[2]);
}

/// A long clip whose loudness drops 20 dB half way: `male_normal` four times loud, then four
/// times quiet.
fn loud_then_quiet() -> (Vec<f32>, u32, PhonemeTrack) {
    let (samples, rate, track) = speech_clip("male_normal");
    let dur = samples.len() as f64 / f64::from(rate);
    let mut all = Vec::new();
    let mut items = Vec::new();
    for k in 0..8 {
        let gain = if k < 4 { 1.0 } else { 0.1 };
        all.extend(samples.iter().map(|x| x * gain));
        for it in &track.items {
            let mut it = it.clone();
            it.start_s += dur * f64::from(k);
            it.end_s += dur * f64::from(k);
            items.push(it);
        }
    }
    (all, rate, PhonemeTrack::from_items(items))
}

fn half_means(b: &Baked, split_s: f64) -> (f64, f64) {
    let peaks = vowel_peaks(b);
    (
        mean(peaks.iter().filter(|(t, _)| *t < split_s).map(|(_, p)| *p)),
        mean(peaks.iter().filter(|(t, _)| *t >= split_s).map(|(_, p)| *p)),
    )
}

#[test]
fn running_statistics_keep_both_halves_articulated_where_whole_clip_flattens_one() {
    let (samples, rate, track) = loud_then_quiet();
    let split = samples.len() as f64 / f64::from(rate) / 2.0;
    let rig = Rig::preset("paper").expect("preset");
    let mut running = options(VoiceProfile::AUTO);
    running.fps = 100.0;
    let mut clip = running;
    clip.stats = StatsSource::Clip;
    let r = bake(&samples, rate, &track, &rig, &running).expect("bake");
    let c = bake(&samples, rate, &track, &rig, &clip).expect("bake");
    let (r_loud, r_quiet) = half_means(&r, split);
    let (c_loud, c_quiet) = half_means(&c, split);
    println!("running: loud {r_loud:.3} quiet {r_quiet:.3}; whole clip: loud {c_loud:.3} quiet {c_quiet:.3}");
    let running_gap = (r_loud - r_quiet).abs();
    let clip_gap = c_loud - c_quiet;
    assert!(
        running_gap < 0.05,
        "running mode should articulate both halves alike"
    );
    assert!(clip_gap > 0.07, "whole-clip mode should flatten the quiet half");
    assert!(clip_gap > 2.0 * running_gap);
}

#[test]
fn curves_have_no_pops_at_60_fps() {
    // The largest change of any viseme channel between consecutive 60 fps frames: a jump
    // shows on a character as a pop. Measured on every clip, including the paper's c = 0.1.
    let mut worst = 0.0f32;
    let mut cases: Vec<(String, BakeOptions)> =
        CLIPS.iter().map(|(n, v)| (n.to_string(), options(*v))).collect();
    let mut fig5 = options(VoiceProfile::MALE);
    fig5.model.coarticulation.influence = Influence::uniform(0.1);
    fig5.model.coarticulation.fast_speech = FastSpeech::Always;
    cases.push(("kids_door".into(), fig5));
    for (name, mut o) in cases {
        o.fps = 60.0;
        let b = bake_clip(&name, &o);
        for pair in b.sources.windows(2) {
            for (v, (a, b)) in Viseme::ALL.iter().zip(pair[0].iter().zip(&pair[1])).skip(1) {
                let d = (b - a).abs();
                worst = worst.max(d);
                assert!(d <= 0.5, "{name}: {v} jumps by {d}");
            }
        }
    }
    println!("largest 60 fps step: {worst:.3}");
}
