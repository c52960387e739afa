//! Speed and accuracy of the lipsync pitch analyzer against peer crates, on the same audio with
//! the same window and hop.
//!
//! Run: `CARGO_TARGET_DIR=/tmp/tgt-bench cargo bench --bench analyzer`
//!
//! What it measures, at 16 kHz and at 48 kHz:
//! - Audio: `synth::render(&synth::accuracy_battery(), rate, seed)`, concatenated (new seed per
//!   copy) until it is at least 10 s long (one battery is 16.6 s).
//! - lipsync: `Analyzer::new` + `process` + `flush` over the whole clip, default configuration
//!   (10 ms hop, F0 55–600 Hz). Its window is `2 · window_reach_samples()` input samples.
//! - Peers: `pitch-detection` 0.3 (YIN and McLeod) and `pitch-estimate` 0.1 (MPM and YIN) get the
//!   same samples, a window of the same length (584 samples at 16 kHz, 1752 at 48 kHz: two periods
//!   of 55 Hz, rounded as lipsync rounds them; neither crate needs power-of-two sizes), the same
//!   10 ms hop, frame `k` centred at `k · 10 ms`, with the clip padded by zeros at both edges. A
//!   peer frame is voiced when it returns `Some(pitch)` with the pitch within 55–600 Hz.
//! - Peer settings: each peer's thresholds are swept over the values its docs recommend; the
//!   setting with the best merit (within-50-cents share − gross-error share − unvoiced-called-voiced
//!   share) is timed and reported, and the whole sweep is printed.
//! - Speed: wall time of analysing the whole clip (setup included), 15 rounds after one warm-up
//!   round, each round running every analyzer once (so load changes hit all alike); the table
//!   reports each analyzer's median, scaled to milliseconds per 10 s of audio. The bench is
//!   single-threaded and no crate involved spawns threads, so this is the time of one core.
//!   The machine may be shared: medians only.
//! - Accuracy: `synth::score` with a 0.03 s guard around segment boundaries.
//!
//! `ANALYZER_BENCH_LIPSYNC_ONLY=RATE` (16000, 48000, or anything else for both) runs lipsync
//! alone, once, at that rate (no peers, no timing rounds), for instruction counts:
//! `ANALYZER_BENCH_LIPSYNC_ONLY=16000 valgrind --tool=callgrind --dump-instr=no target/release/deps/analyzer-*`.

use std::hint::black_box;
use std::time::Instant;

use lipsync::analysis::{Analyzer, AnalyzerConfig};
use lipsync_testkit::synth::{accuracy_battery, render, score, PitchScore, Rendered};

/// Timed runs per analyzer and rate.
const RUNS: usize = 15;
/// Minimum clip length in seconds.
const MIN_CLIP_S: f64 = 10.0;
/// Hop in seconds, for every analyzer.
const HOP_S: f64 = 0.010;
/// F0 range, for every analyzer.
const FMIN_HZ: f32 = 55.0;
const FMAX_HZ: f32 = 600.0;
/// Boundary guard for scoring, in seconds.
const GUARD_S: f64 = 0.03;
/// The speed target at 16 kHz, in ms of one core per 10 s of audio.
const TARGET_MS_PER_10S: f64 = 5.0;

/// A pitch track: `(time_s, f0_hz or 0)` per frame.
type Track = Vec<(f64, f32)>;

/// The battery rendered and concatenated to at least [`MIN_CLIP_S`].
fn clip(rate: u32) -> Rendered {
    let mut out = Rendered {
        sample_rate: rate,
        samples: Vec::new(),
        f0_hz: Vec::new(),
        boundaries_s: Vec::new(),
    };
    let mut seed = 1;
    while (out.samples.len() as f64) < MIN_CLIP_S * f64::from(rate) {
        let part = render(&accuracy_battery(), rate, seed);
        let offset_s = out.samples.len() as f64 / f64::from(rate);
        out.samples.extend_from_slice(&part.samples);
        out.f0_hz.extend_from_slice(&part.f0_hz);
        out.boundaries_s
            .extend(part.boundaries_s.iter().map(|b| b + offset_s));
        seed += 1;
    }
    out
}

fn lipsync_config(rate: u32) -> AnalyzerConfig {
    let mut c = AnalyzerConfig::default();
    c.sample_rate = rate;
    c.hop_s = HOP_S;
    c.fmin_hz = FMIN_HZ;
    c.fmax_hz = FMAX_HZ;
    c
}

/// lipsync over the whole clip, into `track`.
fn run_lipsync(samples: &[f32], rate: u32, track: &mut Track) {
    track.clear();
    let mut analyzer =
        Analyzer::new(lipsync_config(rate)).expect("the default config with this rate is valid");
    analyzer.process(samples, |f| track.push((f.time_s, f.f0_hz)));
    analyzer.flush(|f| track.push((f.time_s, f.f0_hz)));
}

/// The peers, in table order.
const PEERS: [PeerKind; 4] = [
    PeerKind::PdYin,
    PeerKind::PdMcLeod,
    PeerKind::PeMpm,
    PeerKind::PeYin,
];

/// Which peer detector.
#[derive(Clone, Copy, Debug, PartialEq)]
enum PeerKind {
    PdYin,
    PdMcLeod,
    PeMpm,
    PeYin,
}

impl PeerKind {
    fn name(self) -> &'static str {
        match self {
            PeerKind::PdYin => "pitch-detection 0.3 YIN",
            PeerKind::PdMcLeod => "pitch-detection 0.3 McLeod",
            PeerKind::PeMpm => "pitch-estimate 0.1 MPM",
            PeerKind::PeYin => "pitch-estimate 0.1 YIN",
        }
    }

    /// The settings swept: (power threshold, clarity threshold). pitch-detection's power
    /// threshold is a sum of squares over the window (its README uses 5 with clarity 0.7);
    /// pitch-estimate's is a mean square (default 0; clarity default 0.6 for MPM, YIN's
    /// absolute threshold default 0.15 = clarity 0.85).
    fn settings(self) -> Vec<(f32, f32)> {
        let (powers, clarities): (&[f32], &[f32]) = match self {
            PeerKind::PdYin | PeerKind::PdMcLeod => (&[5.0, 0.5, 0.0], &[0.7, 0.6, 0.8, 0.9, 0.95]),
            PeerKind::PeMpm => (&[0.0, 1e-6], &[0.6, 0.5, 0.7, 0.8, 0.9]),
            PeerKind::PeYin => (&[0.0, 1e-6], &[0.85, 0.6, 0.7, 0.8, 0.9, 0.95]),
        };
        powers
            .iter()
            .flat_map(|&p| clarities.iter().map(move |&c| (p, c)))
            .collect()
    }
}

/// One constructed peer detector.
enum Peer {
    PdYin(pitch_detection::detector::yin::YINDetector<f32>),
    PdMcLeod(pitch_detection::detector::mcleod::McLeodDetector<f32>),
    PeMpm(pitch_estimate::McLeodDetector<f32>),
    PeYin(pitch_estimate::YinDetector<f32>),
}

impl Peer {
    fn new(kind: PeerKind, window: usize, power: f32, clarity: f32) -> Peer {
        match kind {
            // Padding half the window, as pitch-detection's README does.
            PeerKind::PdYin => Peer::PdYin(pitch_detection::detector::yin::YINDetector::new(
                window,
                window / 2,
            )),
            PeerKind::PdMcLeod => Peer::PdMcLeod(pitch_detection::detector::mcleod::McLeodDetector::new(
                window,
                window / 2,
            )),
            // Lags up to half the window (the 55 Hz period plus a sample or two).
            PeerKind::PeMpm => Peer::PeMpm(
                pitch_estimate::McLeodDetector::new(window, window / 2)
                    .expect("window/2 ≤ window is a valid MPM lag range")
                    .with_power_threshold(power)
                    .with_clarity_threshold(clarity),
            ),
            // Integration window of half the frame: lags up to half the window.
            PeerKind::PeYin => Peer::PeYin(
                pitch_estimate::YinDetector::new(window, window - window / 2)
                    .expect("a half-frame integration window is valid")
                    .with_power_threshold(power)
                    .with_clarity_threshold(clarity),
            ),
        }
    }

    /// F0 of one frame, or `None`.
    fn detect(&mut self, frame: &[f32], rate: u32, power: f32, clarity: f32) -> Option<f32> {
        use pitch_detection::detector::PitchDetector as _;
        use pitch_estimate::PitchDetector as _;
        match self {
            Peer::PdYin(d) => d
                .get_pitch(frame, rate as usize, power, clarity)
                .map(|p| p.frequency),
            Peer::PdMcLeod(d) => d
                .get_pitch(frame, rate as usize, power, clarity)
                .map(|p| p.frequency),
            Peer::PeMpm(d) => d.detect(frame, rate).map(|p| p.frequency),
            Peer::PeYin(d) => d.detect(frame, rate).map(|p| p.frequency),
        }
    }
}

/// A peer over the whole clip, into `track`: frames of `window` samples every hop, frame `k`
/// centred at `k · hop`, the clip zero-padded by half a window at both ends.
fn run_peer(
    kind: PeerKind,
    samples: &[f32],
    rate: u32,
    window: usize,
    setting: (f32, f32),
    track: &mut Track,
) {
    track.clear();
    let (power, clarity) = setting;
    let mut peer = Peer::new(kind, window, power, clarity);
    let half = window / 2;
    let mut padded = vec![0.0f32; samples.len() + window];
    padded[half..half + samples.len()].copy_from_slice(samples);
    let hop = HOP_S * f64::from(rate);
    for k in 0u64.. {
        let centre = (k as f64 * hop).round() as usize;
        if centre >= samples.len() {
            break;
        }
        // Padded index `centre + half` is input sample `centre`, so this window is centred on it.
        let frame = &padded[centre..centre + window];
        let f0 = match peer.detect(frame, rate, power, clarity) {
            Some(f) if (FMIN_HZ..=FMAX_HZ).contains(&f) => f,
            _ => 0.0,
        };
        track.push((k as f64 * HOP_S, f0));
    }
}

/// Median of `times` (sorted in place).
fn median(times: &mut [f64]) -> f64 {
    times.sort_by(f64::total_cmp);
    times.get(times.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Figure of merit used to pick each peer's setting.
fn merit(s: &PitchScore) -> f64 {
    s.within_50_cents - s.gross_errors - s.unvoiced_as_voiced
}

/// One table row.
struct Row {
    name: String,
    rate: u32,
    ms_per_10s: f64,
    score: PitchScore,
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

fn bench_rate(rate: u32, rows: &mut Vec<Row>, settings_note: &mut Vec<String>) {
    let truth = clip(rate);
    let samples = black_box(&truth.samples);
    let seconds = samples.len() as f64 / f64::from(rate);
    let per_10s = 10.0 / seconds;
    let mut track = Track::with_capacity((seconds / HOP_S) as usize + 4);

    let window = {
        let a = Analyzer::new(lipsync_config(rate)).expect("valid config");
        2 * a.window_reach_samples() as usize
    };
    println!(
        "\n{rate} Hz: {seconds:.2} s clip, {} samples; window {window} samples ({:.1} ms), hop {} samples",
        samples.len(),
        1e3 * window as f64 / f64::from(rate),
        HOP_S * f64::from(rate)
    );

    run_lipsync(samples, rate, &mut track);
    let ours = score(&track, &truth, GUARD_S);

    // Accuracy sweep (deterministic, untimed): each peer's best setting.
    let mut chosen = Vec::new();
    for kind in PEERS {
        println!(
            "  sweep {} (power, clarity → within 50 c / gross / unvoiced→voiced):",
            kind.name()
        );
        let mut best: Option<((f32, f32), PitchScore)> = None;
        for setting in kind.settings() {
            run_peer(kind, samples, rate, window, setting, &mut track);
            let s = score(&track, &truth, GUARD_S);
            println!(
                "    power {:<8} clarity {:<4} → {} / {} / {}  (merit {:.3})",
                setting.0,
                setting.1,
                pct(s.within_50_cents),
                pct(s.gross_errors),
                pct(s.unvoiced_as_voiced),
                merit(&s)
            );
            // Strictly better only: ties keep the earlier setting (each list starts at the
            // crate's documented default).
            if best.as_ref().is_none_or(|(_, b)| merit(&s) > merit(b)) {
                best = Some((setting, s));
            }
        }
        let (setting, s) = best.expect("every peer has at least one setting");
        settings_note.push(format!(
            "{} at {} kHz: power threshold {}, clarity threshold {}",
            kind.name(),
            rate / 1000,
            setting.0,
            setting.1
        ));
        chosen.push((kind, setting, s));
    }

    // Timing: one warm-up each, then RUNS rounds that run every analyzer once, so load changes
    // on a shared machine hit all of them alike; the median per analyzer is reported.
    let mut times: Vec<Vec<f64>> = vec![Vec::with_capacity(RUNS); chosen.len() + 1];
    for round in 0..=RUNS {
        let t = Instant::now();
        run_lipsync(samples, rate, &mut track);
        black_box(&track);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if round > 0 {
            times[0].push(ms);
        }
        for (i, &(kind, setting, _)) in chosen.iter().enumerate() {
            let t = Instant::now();
            run_peer(kind, samples, rate, window, setting, &mut track);
            black_box(&track);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            if round > 0 {
                times[i + 1].push(ms);
            }
        }
    }
    rows.push(Row {
        name: "lipsync".into(),
        rate,
        ms_per_10s: median(&mut times[0]) * per_10s,
        score: ours,
    });
    for (i, &(kind, _, s)) in chosen.iter().enumerate() {
        rows.push(Row {
            name: kind.name().into(),
            rate,
            ms_per_10s: median(&mut times[i + 1]) * per_10s,
            score: s,
        });
    }
}

fn main() {
    if let Ok(only) = std::env::var("ANALYZER_BENCH_LIPSYNC_ONLY") {
        let rates: &[u32] = match only.parse::<u32>() {
            Ok(r) if [16_000, 48_000].contains(&r) => &[r],
            _ => &[16_000, 48_000],
        };
        for &rate in rates {
            let truth = clip(rate);
            let mut track = Track::new();
            run_lipsync(black_box(&truth.samples), rate, &mut track);
            let s = score(&track, &truth, GUARD_S);
            // FNV-1a over every frame's F0 and confidence bits: equal digests, equal output.
            let mut digest = 0xcbf2_9ce4_8422_2325u64;
            let mut analyzer = Analyzer::new(lipsync_config(rate)).expect("valid config");
            let mut fold = |f: &lipsync::analysis::Frame| {
                for word in [f.f0_hz.to_bits(), f.confidence.to_bits()] {
                    digest = (digest ^ u64::from(word)).wrapping_mul(0x0100_0000_01b3);
                }
            };
            analyzer.process(&truth.samples, &mut fold);
            analyzer.flush(&mut fold);
            println!(
                "{rate} Hz: {} frames, within 50 c {}, output digest {digest:016x}",
                track.len(),
                pct(s.within_50_cents)
            );
        }
        return;
    }
    let mut rows = Vec::new();
    let mut settings = Vec::new();
    for rate in [16_000, 48_000] {
        bench_rate(rate, &mut rows, &mut settings);
    }

    println!("\n| analyzer | rate | ms per 10 s (median) | ratio vs lipsync | within 50 c | gross | unvoiced→voiced |");
    println!("|---|---|---|---|---|---|---|");
    for row in &rows {
        let ours = rows
            .iter()
            .find(|r| r.rate == row.rate && r.name == "lipsync")
            .map_or(f64::NAN, |r| r.ms_per_10s);
        println!(
            "| {} | {} kHz | {:.2} | {:.2}× | {} | {} | {} |",
            row.name,
            row.rate / 1000,
            row.ms_per_10s,
            row.ms_per_10s / ours,
            pct(row.score.within_50_cents),
            pct(row.score.gross_errors),
            pct(row.score.unvoiced_as_voiced)
        );
    }
    println!(
        "\nRatio = that analyzer's time / lipsync's time at the same rate (> 1 means lipsync is faster)."
    );
    println!(
        "Single core: the bench runs on one thread and none of the crates spawns threads, so \
         'ms per 10 s' is milliseconds of one core per 10 s of audio (median of {RUNS} runs, wall time)."
    );
    println!("Peer settings (best merit = within 50 c − gross − unvoiced→voiced):");
    for s in &settings {
        println!("  - {s}");
    }

    for rate in [16_000u32, 48_000] {
        let Some(ours) = rows.iter().find(|r| r.rate == rate && r.name == "lipsync") else {
            continue;
        };
        let slower_peers: Vec<&str> = rows
            .iter()
            .filter(|r| r.rate == rate && r.name != "lipsync" && r.ms_per_10s <= ours.ms_per_10s)
            .map(|r| r.name.as_str())
            .collect();
        let less_accurate: Vec<&str> = rows
            .iter()
            .filter(|r| r.rate == rate && r.name != "lipsync" && merit(&r.score) > merit(&ours.score))
            .map(|r| r.name.as_str())
            .collect();
        println!(
            "{} kHz: lipsync {:.2} ms per 10 s{}; faster than every peer: {}; accuracy (merit) at least every peer's: {}",
            rate / 1000,
            ours.ms_per_10s,
            if rate == 16_000 {
                if ours.ms_per_10s <= TARGET_MS_PER_10S {
                    format!(" (target ≤ {TARGET_MS_PER_10S} ms: met)")
                } else {
                    format!(" (target ≤ {TARGET_MS_PER_10S} ms: MISSED)")
                }
            } else {
                String::new()
            },
            if slower_peers.is_empty() {
                "yes".to_string()
            } else {
                format!("no ({})", slower_peers.join(", "))
            },
            if less_accurate.is_empty() {
                "yes".to_string()
            } else {
                format!("no ({})", less_accurate.join(", "))
            },
        );
    }
}
