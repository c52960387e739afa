//! Live text alignment (feature `pocketsphinx`; Debian `libpocketsphinx-dev` and
//! `pocketsphinx-en-us`): a line's text given as its audio starts drives the phoneme model as
//! the audio arrives. On the committed espeak-ng clips, whose phoneme times are espeak-ng's own
//! events (exact): the sampled mouth agrees with the event-driven bake (the coarse classes of
//! `../shared/reference/mic-metric.md`) and the aligned boundaries are close, the wrong text
//! does worse, the block size does not change the phones, a second line on the same clock
//! (given late) lands in its own span and cuts a line still in progress at its start, waiting
//! for the aligner returns when a line starts between its steps, the audio thread's push does
//! not allocate, and bad input is refused. The figures (agreement, boundary error, how late phones stop changing, the
//! aligner's time per second of audio) are printed with `--nocapture`.
#![cfg(feature = "pocketsphinx")]

use std::path::PathBuf;
use std::time::Duration;

use assert_no_alloc::{assert_no_alloc, reset_violation_count, violation_count, AllocDisabler};
use lipsync::align::live::{LiveAlignError, LiveAlignerConfig, LiveLine, TextAudio, TextSession};
use lipsync::audio_only::CoarseClass;
use lipsync::recognise::CepstralMean;
use lipsync::rig::{Rig, SOURCE_COUNT};
use lipsync::stream::SessionConfig;
use lipsync_testkit::alignment::{boundary_errors, item_starts, percentile};
use lipsync_testkit::clips::{self, coarse_agreement, exact_starts, speech_dir, text_of, FLOOR};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

const TEXT: &str = "Bob brought five big maps of the far valley back home.";

fn session_config(rate: u32) -> SessionConfig {
    let mut c = SessionConfig::default();
    c.sample_rate = rate;
    c.rig = Rig::preset("paper").expect("rig");
    c
}

fn new_session(rate: u32, aligner: &LiveAlignerConfig) -> (TextSession, TextAudio) {
    TextSession::new(&session_config(rate), aligner).expect("Debian pocketsphinx-en-us")
}

/// Pushes `block` as the audio thread would and waits until the aligner has taken everything
/// pushed so far (`pushed`, advanced by the block's frames).
fn push_and_wait(t: &TextSession, audio: &mut TextAudio, block: &[f32], pushed: &mut u64) {
    audio.push_audio(block);
    *pushed += block.len() as u64;
    assert!(
        t.wait_decoded(*pushed, Duration::from_secs(30)),
        "aligner stalled at {pushed}"
    );
}

/// What a live run gives: the sampled sources per 10 ms frame, the finished lines, and the
/// aligner's time.
struct Run {
    sources: Vec<[f32; SOURCE_COUNT]>,
    lines: Vec<LiveLine>,
    busy_s: f64,
    audio_s: f64,
}

/// Gives `text` at 0, then pushes `samples` plus 1 s of silence in `block`-frame blocks, as an
/// audio thread would (waiting for the aligner so the test runs faster than real time without
/// overrunning its ring); samples frame k·10 ms once the audio reaches it plus the declared
/// delay, and flushes at the end.
fn play(samples: &[f32], rate: u32, text: &str, block: usize, frames: usize) -> Run {
    play_with(&LiveAlignerConfig::default(), samples, rate, text, block, frames)
}

/// As [`play`], with `aligner`'s settings.
fn play_with(
    aligner: &LiveAlignerConfig,
    samples: &[f32],
    rate: u32,
    text: &str,
    block: usize,
    frames: usize,
) -> Run {
    let (mut t, mut a) = new_session(rate, aligner);
    t.push_text_at(text, 0.0).expect("text");
    let delay = t.latency().output_delay_s;
    let mut audio = samples.to_vec();
    audio.extend(std::iter::repeat_n(0.0, rate as usize));
    let mut out = [0.0f32; SOURCE_COUNT];
    let mut sources = Vec::with_capacity(frames);
    let mut pushed = 0u64;
    for b in audio.chunks(block) {
        push_and_wait(&t, &mut a, b, &mut pushed);
        while sources.len() < frames && sources.len() as f64 * 0.01 + delay <= pushed as f64 / f64::from(rate)
        {
            t.sample(sources.len() as f64 * 0.01, &mut out).expect("sample");
            sources.push(out);
        }
    }
    assert!(t.flush_audio(), "the aligner did not finish the flush");
    while sources.len() < frames {
        t.sample(sources.len() as f64 * 0.01, &mut out).expect("sample");
        sources.push(out);
    }
    Run {
        sources,
        lines: t.finished_lines(),
        busy_s: t.decoding_busy_s(),
        audio_s: audio.len() as f64 / f64::from(rate),
    }
}

#[test]
fn push_audio_does_not_allocate_and_audio_without_text_rests() {
    for (rate, channels) in [(16_000u32, 1u16), (48_000, 2)] {
        let mut c = session_config(rate);
        c.channels = channels;
        let (mut t, mut a) = TextSession::new(&c, &LiveAlignerConfig::default()).expect("aligner");
        // Speech-like noise, no text: nothing to align, so the mouth rests.
        let mut rng = lipsync_testkit::Rng(7);
        let block: Vec<f32> = (0..256 * usize::from(channels))
            .map(|_| 0.3 * (rng.next_f32() - 0.5))
            .collect();
        let blocks = 2 * rate as usize / 256;
        reset_violation_count();
        assert_no_alloc(|| {
            for _ in 0..blocks {
                a.push_audio(&block);
            }
        });
        assert_eq!(violation_count(), 0, "push_audio allocated at {rate} Hz");
        assert!(t.wait_decoded((blocks * 256) as u64, Duration::from_secs(20)));
        let mut out = vec![0.0f32; t.channel_count()];
        for k in 0..150 {
            t.sample(k as f64 * 0.01, &mut out).expect("sample");
            let s: [f32; SOURCE_COUNT] = out[..SOURCE_COUNT].try_into().expect("paper rig");
            assert_eq!(
                CoarseClass::of_sources(&s, FLOOR),
                CoarseClass::Rest,
                "frame {k} at {rate} Hz"
            );
        }
        assert!(t.finished_lines().is_empty());
    }
}

const CLIPS: [&str; 6] = [
    "male_normal",
    "male_fast",
    "male_slow",
    "female_normal",
    "female_fast",
    "kids_door",
];

#[test]
fn live_alignment_in_10_ms_blocks_follows_the_espeak_ng_events() {
    let (mut agree, mut n) = (0, 0);
    let mut errors = Vec::new();
    let mut late = Vec::new();
    let (mut busy, mut audio) = (0.0, 0.0);
    for name in CLIPS {
        let clip = clips::load(&speech_dir(), name);
        let run = play(
            &clip.samples,
            clip.rate,
            &text_of(name).expect("words"),
            clip.rate as usize / 100,
            clip.reference.len(),
        );
        let (a, m) = coarse_agreement(&clip.reference, &run.sources);
        assert_eq!(run.lines.len(), 1, "{name}: one line");
        let line = &run.lines[0];
        let e = boundary_errors(
            &exact_starts(name, 0.0).expect("tsv"),
            &item_starts(&line.alignment.to_track()),
        );
        let lags: Vec<f64> = line
            .settled_s
            .iter()
            .zip(&line.alignment.phones)
            .map(|(s, p)| s - p.end_s)
            .collect();
        eprintln!(
            "{name}: agreement {:.3} ({a}/{m}), boundary median {:.1} ms over {} phones, complete {}, \
             settled after the phone's end: median {:.0} ms, 90th percentile {:.0} ms; busy {:.1} ms per s",
            a as f64 / m as f64,
            1000.0 * percentile(&e, 0.5),
            e.len(),
            line.complete,
            1000.0 * percentile(&lags, 0.5),
            1000.0 * percentile(&lags, 0.9),
            1000.0 * run.busy_s / run.audio_s,
        );
        assert!(e.len() >= 15, "{name}: only {} phones matched", e.len());
        agree += a;
        n += m;
        errors.extend(e);
        late.extend(lags);
        busy += run.busy_s;
        audio += run.audio_s;
    }
    let overall = agree as f64 / n as f64;
    let med = percentile(&errors, 0.5);
    let within = errors.iter().filter(|&&x| x <= 0.05).count() as f64 / errors.len() as f64;
    eprintln!(
        "all: agreement {overall:.3} over {n} frames; boundary median {:.1} ms, {:.1} % within 50 ms; \
         settled: median {:.0} ms, 90th percentile {:.0} ms after the phone's end; busy {:.1} ms per s of audio",
        1000.0 * med,
        100.0 * within,
        1000.0 * percentile(&late, 0.5),
        1000.0 * percentile(&late, 0.9),
        1000.0 * busy / audio
    );
    assert!(overall >= 0.6, "agreement {overall:.3}");
    assert!(
        med <= 0.03 && within >= 0.75,
        "boundaries: median {med:.3} s, {within:.2} within 50 ms"
    );
}

#[test]
fn the_wrong_text_does_worse() {
    // The mutation check of the test above: another sentence of similar length.
    let clip = clips::load(&speech_dir(), "male_normal");
    let frames = clip.reference.len();
    let right = play(&clip.samples, clip.rate, TEXT, 160, frames);
    let wrong = play(
        &clip.samples,
        clip.rate,
        "Kids are talking by the door of the small green house.",
        160,
        frames,
    );
    let (ra, rn) = coarse_agreement(&clip.reference, &right.sources);
    let (wa, wn) = coarse_agreement(&clip.reference, &wrong.sources);
    let (r, w) = (ra as f64 / rn as f64, wa as f64 / wn as f64);
    eprintln!("male_normal: right text {r:.3}, wrong text {w:.3}");
    assert!(r >= w + 0.1, "right text {r:.3}, wrong text {w:.3}");
}

/// The agreement over `names`, the boundary median and the share of boundaries within 50 ms,
/// each clip a fresh session and one line, in 10 ms blocks.
fn score(aligner: &LiveAlignerConfig, names: &[&str], gain: f32) -> (f64, f64, f64) {
    let (mut agree, mut n) = (0, 0);
    let mut errors = Vec::new();
    for name in names {
        let clip = clips::load(&speech_dir(), name);
        let text = text_of(name).expect("words");
        let samples: Vec<f32> = clip.samples.iter().map(|x| x * gain).collect();
        let run = play_with(
            aligner,
            &samples,
            clip.rate,
            &text,
            clip.rate as usize / 100,
            clip.reference.len(),
        );
        let (a, m) = coarse_agreement(&clip.reference, &run.sources);
        agree += a;
        n += m;
        let line = run.lines.first().expect("one line");
        errors.extend(boundary_errors(
            &exact_starts(name, 0.0).expect("tsv"),
            &item_starts(&line.alignment.to_track()),
        ));
    }
    let within = errors.iter().filter(|&&x| x <= 0.05).count() as f64 / errors.len() as f64;
    (agree as f64 / n as f64, percentile(&errors, 0.5), within)
}

#[test]
fn the_cepstral_mean_adapts_within_the_first_line() {
    // A fresh session's first line: the library's mean holds the model's start (c0 41.0, far
    // from speech through this front end) for the whole clip; the default starts from
    // synthetic training speech and moves after every step.
    // At the clips' level the start is most of the gain; 30 dB quieter the start is far off
    // (c0 is the log energy) and only moving the mean every step recovers within the line.
    // Both without the input level, which brings the quiet clips to a normal level first
    // (`a_quiet_microphone_is_aligned_as_a_normal_one`).
    let mut default = LiveAlignerConfig::default();
    default.input_level = None;
    let mut library = default.clone();
    library.cepstral_mean = CepstralMean::Library;
    for (gain, more, more_within) in [(1.0, 0.04, 0.04), (0.03, 0.08, -0.05)] {
        let (da, dm, dw) = score(&default, &CLIPS, gain);
        let (la, lm, lw) = score(&library, &CLIPS, gain);
        eprintln!(
            "gain {gain}: default mean: agreement {da:.3}, boundary median {:.1} ms, {:.1} % within \
             50 ms; library mean: {la:.3}, {:.1} ms, {:.1} %",
            1000.0 * dm,
            100.0 * dw,
            1000.0 * lm,
            100.0 * lw
        );
        assert!(
            da >= la + more,
            "gain {gain}: agreement: default {da:.3}, library {la:.3}"
        );
        assert!(
            dw >= lw + more_within,
            "gain {gain}: within 50 ms: default {dw:.3}, library {lw:.3}"
        );
    }
}

/// The input level (`LiveAlignerConfig::input_level`, the default): 40 dB quieter the six
/// clips align about as at their own level. Without it the cepstral mean's start (c0 is the
/// log energy) is far from such speech, and the 16-bit conversion leaves it a few bits.
#[test]
fn a_quiet_microphone_is_aligned_as_a_normal_one() {
    let levelled = LiveAlignerConfig::default();
    let mut raw = LiveAlignerConfig::default();
    raw.input_level = None;
    let (na, _, nw) = score(&levelled, &CLIPS, 1.0);
    let (qa, _, qw) = score(&levelled, &CLIPS, 0.01);
    let (ra, _, rw) = score(&raw, &CLIPS, 0.01);
    eprintln!(
        "agreement / within 50 ms: {na:.3} / {nw:.3} as recorded; x0.01 {qa:.3} / {qw:.3} \
         levelled, {ra:.3} / {rw:.3} not"
    );
    assert!(qa >= na - 0.03, "x0.01: agreement {qa:.3} against {na:.3}");
    assert!(qw >= nw - 0.05, "x0.01: within 50 ms {qw:.3} against {nw:.3}");
    assert!(qa >= ra + 0.1, "x0.01: levelled {qa:.3}, not {ra:.3}");
}

#[test]
fn the_block_size_does_not_change_the_phones() {
    let clip = clips::load(&speech_dir(), "female_normal");
    let frames = clip.reference.len();
    let runs: Vec<Run> = [160usize, 256, 1000, 4096]
        .iter()
        .map(|&b| play(&clip.samples, clip.rate, TEXT, b, frames))
        .collect();
    let first = &runs[0].lines[0].alignment;
    assert!(first.phones.len() >= 30, "{} phones", first.phones.len());
    for r in &runs[1..] {
        assert_eq!(&r.lines[0].alignment, first);
    }
}

/// male_normal, `gap_s` of silence, kids_door, each line's text given at its start, the
/// second's `late_s` after its audio started (pushed in 10 ms blocks, waiting for the
/// aligner), then a flush: the finished lines, the second's id and its start.
fn two_lines(gap_s: f64, late_s: f64) -> (Vec<LiveLine>, u64, f64) {
    let a = clips::load(&speech_dir(), "male_normal");
    let b = clips::load(&speech_dir(), "kids_door");
    let rate = a.rate;
    let (mut t, mut audio) = new_session(rate, &LiveAlignerConfig::default());
    t.push_text_at(TEXT, 0.0).expect("text");
    let second_start = a.samples.len() + (gap_s * f64::from(rate)) as usize;
    let offset = second_start as f64 / f64::from(rate);
    let mut all = a.samples.clone();
    all.resize(second_start, 0.0);
    all.extend(&b.samples);
    all.extend(std::iter::repeat_n(0.0, rate as usize));
    let given_at = second_start + (late_s * f64::from(rate)) as usize;
    let mut pushed = 0u64;
    let mut id = None;
    for block in all.chunks(160) {
        push_and_wait(&t, &mut audio, block, &mut pushed);
        if id.is_none() && pushed >= given_at as u64 {
            id = Some(
                t.push_text_at(&text_of("kids_door").expect("words"), offset)
                    .expect("text"),
            );
        }
    }
    assert!(t.flush_audio(), "the aligner did not finish the flush");
    (t.finished_lines(), id.expect("second line given"), offset)
}

#[test]
fn a_second_line_given_late_lands_in_its_own_span() {
    // The second text is given 0.3 s after its audio started (the aligner still has that
    // audio); the first line ends at its pause, in the 0.6 s before the second.
    let (lines, id, offset) = two_lines(0.6, 0.3);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0].complete, "the first line ends at its pause, complete");
    assert!(lines[0].end_s < offset);
    assert_eq!(lines[1].id, id);
    assert!(
        (lines[1].start_s - offset).abs() < 1e-9,
        "starts at its audio: {}",
        lines[1].start_s
    );
    let e = boundary_errors(
        &exact_starts("kids_door", offset).expect("tsv"),
        &item_starts(&lines[1].alignment.to_track()),
    );
    let med = percentile(&e, 0.5);
    eprintln!(
        "second line, given 0.3 s late: boundary median {:.1} ms",
        1000.0 * med
    );
    assert!(
        e.len() >= 10 && med <= 0.03,
        "{} phones, median {med:.3}",
        e.len()
    );
    assert!(lines[1].alignment.phones[0].start_s >= offset - 0.02);
}

/// A line still being aligned when the next line's text comes late (its audio started 0.1 s
/// before, 0.05 s after the first line's words, before the first line ends at its 0.3 s
/// pause; to the first line's grammar the second's speech is that pause): the first line
/// ends where the second starts, its report and its phones, which the second's then follow.
#[test]
fn a_line_given_late_cuts_the_one_in_progress_at_its_start() {
    let (lines, _, offset) = two_lines(0.05, 0.1);
    assert_eq!(lines.len(), 2, "{lines:?}");
    // Cut there exactly (a line that ended at its own pause would end at its decision time).
    assert!(
        (lines[0].end_s - offset).abs() < 1e-9,
        "first line ends at {}",
        lines[0].end_s
    );
    let last = lines[0].alignment.phones.last().expect("phones");
    assert!(
        last.end_s <= offset + 1e-9,
        "first line's last phone ends at {}",
        last.end_s
    );
    assert!(lines[1].complete, "the second line is aligned whole");
    let e = boundary_errors(
        &exact_starts("kids_door", offset).expect("tsv"),
        &item_starts(&lines[1].alignment.to_track()),
    );
    let med = percentile(&e, 0.5);
    assert!(
        e.len() >= 10 && med <= 0.03,
        "{} phones, median {med:.3}",
        e.len()
    );
}

/// A line whose start falls between two of the aligner's steps ends a step early there; the
/// steps after it are off the step grid, and waiting for the audio pushed still returns.
#[test]
fn a_line_starting_between_steps_does_not_stall_the_wait() {
    let a = clips::load(&speech_dir(), "male_normal");
    let rate = a.rate;
    let (mut t, mut audio) = new_session(rate, &LiveAlignerConfig::default());
    let lead = (0.1234 * f64::from(rate)) as usize;
    t.push_text_at(TEXT, lead as f64 / f64::from(rate)).expect("text");
    let mut all = vec![0.0f32; lead];
    all.extend(&a.samples);
    all.extend(std::iter::repeat_n(0.0, rate as usize));
    let mut pushed = 0u64;
    for block in all.chunks(160) {
        push_and_wait(&t, &mut audio, block, &mut pushed);
    }
    assert!(t.flush_audio(), "the aligner did not finish the flush");
    let lines = t.finished_lines();
    assert!(lines.len() == 1 && lines[0].complete, "{lines:?}");
}

#[test]
fn bad_input_is_refused() {
    let (t, _a) = new_session(16_000, &LiveAlignerConfig::default());
    assert!(matches!(t.push_text("?! ... —"), Err(LiveAlignError::NoWords)));
    assert!(matches!(
        t.push_text_at("hello", -1.0),
        Err(LiveAlignError::InvalidTime { .. })
    ));
    assert!(matches!(
        t.push_text_at("hello", f64::NAN),
        Err(LiveAlignError::InvalidTime { .. })
    ));
    let c = session_config(16_000);
    let mut r = LiveAlignerConfig::default();
    r.chunk_s = 0.0;
    assert!(matches!(
        TextSession::new(&c, &r),
        Err(LiveAlignError::Config("chunk_s"))
    ));
    let mut r = LiveAlignerConfig::default();
    r.model_dir = PathBuf::from("/nonexistent");
    let err = TextSession::new(&c, &r).expect_err("a missing model was accepted");
    assert!(
        matches!(err, LiveAlignError::Dictionary(_) | LiveAlignError::Decoder(_)),
        "{err}"
    );
    let mut r = LiveAlignerConfig::default();
    r.dictionary = Some(PathBuf::from(
        "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict",
    ));
    r.model_dir = PathBuf::from("/nonexistent");
    let err = TextSession::new(&c, &r).expect_err("a missing model was accepted");
    assert!(matches!(err, LiveAlignError::Decoder(_)), "{err}");
}
