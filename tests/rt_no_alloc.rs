//! The real-time hot paths never allocate: the analyzer's per-hop path, the running statistics
//! and the frame history run here under an allocation guard.
//!
//! The guard is `assert_no_alloc`'s allocator, installed for this test binary only (never in the
//! shipped library), in its counting mode (debug and release) so that a failure reports the
//! path that allocated instead of aborting the whole run.

use lipsync::analysis::{Analyzer, AnalyzerConfig, FrameHistory, RunningStats, StatsConfig};
use lipsync_testkit::alloc::{allocations_in, AllocDisabler};
use lipsync_testkit::synth::{accuracy_battery, render};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

#[test]
fn the_guard_sees_allocations() {
    let (v, n) = allocations_in(|| std::hint::black_box(vec![1u8; 16]).len());
    assert_eq!(v, 16);
    assert!(n >= 1, "the guard missed an allocation");
}

#[test]
fn analyzer_hop_path_does_not_allocate() {
    for rate in [8_000, 16_000, 44_100, 48_000, 192_000] {
        let signal = render(&accuracy_battery(), rate, 3);
        let config = {
            let mut c = AnalyzerConfig::default();
            c.sample_rate = rate;
            c
        };
        let mut analyzer = Analyzer::new(config).expect("valid config");
        let mut history = FrameHistory::new(analyzer.hop_s(), 4096);
        let mut voiced = 0usize;
        let mut partial = 0usize;
        let (_, n) = allocations_in(|| {
            // Odd block sizes, a 1-sample block, an empty block, NaNs: all on the hot path.
            let mut rest: &[f32] = &signal.samples;
            let mut sizes = [1usize, 0, 64, 441, 256, 4096, 7].into_iter().cycle();
            while !rest.is_empty() {
                let take = sizes.next().unwrap_or(256).min(rest.len());
                let (block, tail) = rest.split_at(take);
                analyzer.process(block, |f| {
                    voiced += usize::from(f.voiced);
                    history.push(f);
                    let m = history.interval(f.time_s - 0.1, f.time_s + 0.05);
                    partial += usize::from(!m.complete);
                    let _ = history.stats_at(f.time_s);
                });
                rest = tail;
            }
            analyzer.process(&[f32::NAN, f32::INFINITY, 0.0], |f| {
                history.push(f);
            });
            analyzer.process_interleaved(&[0.1, -0.1, 0.2, -0.2], 2, |f| {
                history.push(f);
            });
            analyzer.flush(|f| {
                history.push(f);
            });
            analyzer.reset();
        });
        assert_eq!(
            n, 0,
            "{rate} Hz: the analyzer allocated {n} times on its hot path"
        );
        assert!(
            voiced > 1000,
            "{rate} Hz: the run did real work ({voiced} voiced frames)"
        );
        assert!(partial > 0);
    }
}

#[test]
fn running_stats_push_and_snapshot_do_not_allocate() {
    let mut stats = RunningStats::new(StatsConfig::default(), 0.01);
    let (_, n) = allocations_in(|| {
        for i in 0..100_000 {
            stats.push(100.0 + (i % 200) as f32, -30.0 + (i % 20) as f32);
            let _ = stats.snapshot();
        }
        stats.reset();
    });
    assert_eq!(n, 0, "running statistics allocated {n} times");
}

#[test]
fn session_push_audio_update_and_sample_do_not_allocate() {
    use lipsync::stream::{Session, SessionConfig};
    let rate = 48_000;
    let cfg = {
        let mut c = SessionConfig::default();
        c.sample_rate = rate;
        c.channels = 2;
        c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
        c
    };
    let (mut session, mut audio) = Session::new(&cfg).expect("session");
    let input = session.phoneme_input();
    let voice = render(&accuracy_battery(), rate, 5).samples;
    let stereo: Vec<f32> = voice.iter().flat_map(|&x| [x, -x]).collect();
    let mut out = vec![0.0f32; session.channel_count()];
    let phones = ["m", "ɑ", "p", "i", "f", "u", "l", "oʊ", "s", "ə"];
    let mut t = 0.0;
    let mut pushed_phonemes = 0;
    let mut total_allocs = 0;
    for (k, block) in stereo.chunks(2 * 441).enumerate() {
        // Phonemes arrive from "another thread" (here: between blocks, outside the guard: the
        // phoneme path parses and is documented as not real-time).
        if k % 4 == 0 {
            let start = k as f64 * 441.0 / f64::from(rate) + 0.3;
            input
                .push_phoneme(phones[pushed_phonemes % phones.len()], start, start + 0.09)
                .expect("push");
            pushed_phonemes += 1;
        }
        if k % 50 == 25 {
            input.clear_after(t + 0.05).expect("clear");
        }
        let (_, n_audio) = allocations_in(|| audio.push_audio(block));
        let (_, n_sample) = allocations_in(|| {
            session.update();
            session.sample(t, &mut out).expect("sample");
            session.sample(t * 0.5, &mut out).expect("scrub back");
        });
        total_allocs += n_audio + n_sample;
        t += 441.0 / f64::from(rate);
    }
    assert_eq!(
        total_allocs, 0,
        "the session's real-time paths allocated {total_allocs} times"
    );
    assert!(pushed_phonemes > 100);
    assert!(session.last_sources().iter().all(|w| w.is_finite()));
}

#[test]
fn worker_mode_sampling_does_not_allocate() {
    use lipsync::stream::{Session, SessionConfig};
    let rate = 16_000;
    let cfg = {
        let mut c = SessionConfig::default();
        c.sample_rate = rate;
        c.alphabet = Some(lipsync::phoneme::Alphabet::Ipa);
        c
    };
    let (session, mut audio) = Session::new(&cfg).expect("session");
    let input = session.phoneme_input();
    let (worker, mut sampler) = session
        .into_worker(std::time::Duration::from_millis(1))
        .expect("thread");
    let voice = render(&accuracy_battery(), rate, 2).samples;
    let mut out = vec![0.0f32; sampler.channel_count()];
    let mut allocs = 0;
    for (k, block) in voice.chunks(320).enumerate() {
        let t = k as f64 * 0.02;
        if k % 5 == 0 {
            input.push_phoneme("ɑ", t + 0.3, t + 0.4).expect("push");
        }
        let (_, a) = allocations_in(|| audio.push_audio(block));
        let (_, s) = allocations_in(|| sampler.sample(t, &mut out).expect("sample"));
        allocs += a + s;
        if k % 50 == 0 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
    }
    drop(worker);
    assert_eq!(allocs, 0, "worker-mode sampling allocated {allocs} times");
}
