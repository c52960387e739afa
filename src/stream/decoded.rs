//! A phoneme-mode [`Session`] whose phonemes come from a decoder thread (feature
//! `pocketsphinx`): the half that the microphone recogniser ([`crate::recognise::MicSession`])
//! and the live text aligner ([`crate::align::live::TextSession`]) share.
//!
//! ```text
//!  audio thread ──DecodedAudio::push_audio──┬─▶ session's SPSC ring ─▶ pitch/energy analysis ─┐
//!                                           └─▶ decoder's SPSC ring ─▶ Feed (16 kHz) ─▶ loop   │
//!  decoder thread: a DecoderLoop (allphone search, or a line's grammar) ─▶ PhonemeInput        ┤
//!  game thread ──DecodedSession::sample(t)──────────────────────────────────────────────────────┴▶ weights
//! ```
//!
//! [`DecodedSession::new`] owns everything but the search: the session, the decoder's ring,
//! the thread (joined on drop), the counters, the flush hand-shake and the conversion of the
//! input to the model's 16 kHz. A [`DecoderLoop`] is the search: it pulls 16 kHz audio from its
//! [`Feed`] and pushes phonemes.

use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ringbuf::traits::{Consumer, Observer, Producer, Split};
use ringbuf::{HeapCons, HeapProd, HeapRb};

use super::{AudioInput, Latency, PhonemeInput, SampleError, Session, SessionConfig, SessionError};

/// The rate the decoders run at: PocketSphinx's en-us model is trained on 16 kHz audio.
pub(crate) const DECODER_RATE: u32 = 16_000;

/// How long a flush waits for a decoder that makes no progress.
pub(crate) const FLUSH_STALL: Duration = Duration::from_secs(2);

/// The longest a flush waits at all (audio that keeps arriving as fast as the decoder takes it
/// would otherwise hold it forever).
pub(crate) const FLUSH_LIMIT: Duration = Duration::from_secs(10);

/// State shared by the audio half, the decoder thread and the session half.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    /// Mono input frames the decoder has consumed and whose phonemes are queued.
    decoded: AtomicU64,
    /// Mono input frames the decoder had consumed or found waiting when it last went idle
    /// for want of a whole step: everything up to here is decoded but a partial step.
    idle_seen: AtomicU64,
    /// Mono frames the audio thread could not fit into the decoder's ring.
    dropped: AtomicU64,
    /// Flush requests and completions: the thread has served a request when `flush_done`
    /// has caught up with `flush_requested`.
    flush_requested: AtomicU64,
    flush_done: AtomicU64,
    /// Stop the thread.
    stop: AtomicBool,
    /// The thread has stopped on a decoder failure (or a panic).
    failed: AtomicBool,
    /// Time spent decoding, nanoseconds (wall time of the steps, for the cost figure).
    busy_ns: AtomicU64,
}

/// The audio thread's half: feeds the session and the decoder. `Send`.
pub(crate) struct DecodedAudio {
    audio: AudioInput,
    ring: HeapProd<f32>,
    channels: usize,
    shared: Arc<Shared>,
}

impl fmt::Debug for DecodedAudio {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DecodedAudio")
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl DecodedAudio {
    /// Pushes an interleaved block (the session's `channels` per frame). Wait-free: two ring
    /// copies and at most one atomic add; no allocation, lock or log. What does not fit the
    /// decoder's ring is dropped and counted (the decoder hears silence in its place, so its
    /// clock stays the session's).
    pub(crate) fn push_audio(&mut self, interleaved: &[f32]) {
        self.audio.push_audio(interleaved);
        let dropped = push_mono(&mut self.ring, self.channels, interleaved);
        if dropped > 0 {
            self.shared.dropped.fetch_add(dropped, Ordering::Relaxed);
        }
    }

    /// Interleaved channels per frame.
    pub(crate) fn channels(&self) -> usize {
        self.channels
    }
}

/// Copies an interleaved block of `channels` into a decoder's mono ring (the mean of each
/// frame), wait-free and without allocating; returns the frames that did not fit.
fn push_mono(ring: &mut HeapProd<f32>, channels: usize, interleaved: &[f32]) -> u64 {
    let ch = channels.max(1);
    if ch == 1 {
        let n = ring.push_slice(interleaved);
        return (interleaved.len() - n) as u64;
    }
    let mut dropped = 0u64;
    for frame in interleaved.chunks_exact(ch) {
        let mono = frame.iter().sum::<f32>() / ch as f32;
        if ring.try_push(mono).is_err() {
            dropped += 1;
        }
    }
    dropped
}

/// A search that turns 16 kHz audio into phonemes: the body of the decoder thread. It runs
/// until [`Feed::stopped`], pulling audio with [`Feed::take`], serving flushes
/// ([`Feed::flush_ticket`], [`Feed::flush_served`]) and reporting its progress
/// ([`Feed::step_done`]); on a decoder failure it calls [`Feed::fail`] and returns.
pub(crate) trait DecoderLoop: Send + 'static {
    /// The thread's body.
    fn run(self, feed: Feed);
}

/// The decoder thread's view of the audio: the mono input ring, converted to
/// [`DECODER_RATE`], and the counters it reports to.
pub(crate) struct Feed {
    consumer: HeapCons<f32>,
    shared: Arc<Shared>,
    seen_dropped: u64,
    block: Vec<f32>,
    converter: Converter,
    out: Vec<f32>,
    /// Input frames consumed.
    frames_in: u64,
    /// Decoder-rate samples handed out.
    frames_out: u64,
    rate: u32,
}

impl Feed {
    /// A feed over `consumer` at input `rate`, stepping `chunk` input frames.
    fn new(consumer: HeapCons<f32>, shared: Arc<Shared>, chunk: usize, rate: u32) -> Feed {
        Feed {
            consumer,
            shared,
            seen_dropped: 0,
            block: vec![0.0; chunk],
            converter: Converter::for_rate(rate),
            // The converter's output for a chunk, with room for its rounding.
            out: Vec::with_capacity(chunk + 64),
            frames_in: 0,
            frames_out: 0,
            rate,
        }
    }

    /// The input rate.
    pub(crate) fn input_rate(&self) -> u32 {
        self.rate
    }

    /// Input frames consumed so far: the decoder's audio clock on the input's scale.
    pub(crate) fn frames_in(&self) -> u64 {
        self.frames_in
    }

    /// Decoder-rate samples handed out so far: sample `k` is at `k / DECODER_RATE` seconds
    /// on the audio clock.
    pub(crate) fn frames_out(&self) -> u64 {
        self.frames_out
    }

    /// Input frames waiting (the audio thread's drops included).
    pub(crate) fn available(&self) -> usize {
        let dropped = self.shared.dropped.load(Ordering::Relaxed);
        self.consumer.occupied_len() + (dropped - self.seen_dropped) as usize
    }

    /// The loop goes idle: fewer than a whole step of the `available` frames are waiting
    /// (and no flush asks for them), so everything before them is decoded.
    pub(crate) fn waiting_for_audio(&self, available: usize) {
        self.shared
            .idle_seen
            .store(self.frames_in + available as u64, Ordering::Release);
    }

    /// Whether the session is being dropped.
    pub(crate) fn stopped(&self) -> bool {
        self.shared.stop.load(Ordering::Acquire)
    }

    /// The newest flush request not yet served, if any.
    pub(crate) fn flush_ticket(&self) -> Option<u64> {
        let requested = self.shared.flush_requested.load(Ordering::Acquire);
        (self.shared.flush_done.load(Ordering::Acquire) < requested).then_some(requested)
    }

    /// The flush `ticket` is served: everything pushed before it is decoded and its
    /// phonemes are queued.
    pub(crate) fn flush_served(&self, ticket: u64) {
        self.shared.flush_done.store(ticket, Ordering::Release);
    }

    /// The decoder failed: the thread stops and the session no longer decodes.
    pub(crate) fn fail(&self) {
        self.shared.failed.store(true, Ordering::Release);
    }

    /// A step that began at `started` is done and its phonemes are queued.
    pub(crate) fn step_done(&self, started: Instant) {
        self.shared
            .busy_ns
            .fetch_add(started.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.shared.decoded.store(self.frames_in, Ordering::Release);
    }

    /// Consumes up to `max_in` input frames (the ring's, then as silence the frames the
    /// audio thread dropped: they came after what filled the ring, and the session's own
    /// drain orders them so too) and returns them at [`DECODER_RATE`] (the converter may hold
    /// a few back for its filter: [`Feed::drain`] releases them). It takes `max_in` whenever
    /// [`Feed::available`] said that many were waiting, so the loops' steps stay whole chunks.
    pub(crate) fn take(&mut self, max_in: usize) -> &[f32] {
        let max_in = max_in.min(self.block.len());
        let from_ring = self.consumer.pop_slice(&mut self.block[..max_in]);
        let dropped = self.shared.dropped.load(Ordering::Relaxed);
        let silence = ((dropped - self.seen_dropped) as usize).min(max_in - from_ring);
        self.seen_dropped += silence as u64;
        self.block[from_ring..from_ring + silence].fill(0.0);
        let n = from_ring + silence;
        self.frames_in += n as u64;
        self.out.clear();
        self.converter.process(&self.block[..n], &mut self.out);
        self.frames_out += self.out.len() as u64;
        &self.out
    }

    /// The end of the audio so far (a flush): returns what the converter still holds, padded
    /// with silence to the input's end, and starts the converter afresh, so the decoder's
    /// clock equals the input's again.
    pub(crate) fn drain(&mut self) -> &[f32] {
        self.out.clear();
        let target = self.frames_in * u64::from(DECODER_RATE) / u64::from(self.rate);
        if target > self.frames_out {
            let missing = (target - self.frames_out) as usize;
            let silence = [0.0f32; 256];
            let mut guard = 0;
            while self.out.len() < missing && guard < 1 << 16 {
                self.converter.process(&silence, &mut self.out);
                guard += 1;
            }
            self.out.resize(missing, 0.0);
        }
        self.converter.reset();
        self.frames_out += self.out.len() as u64;
        &self.out
    }
}

/// Float samples to the decoder's 16-bit PCM (non-finite samples become silence).
pub(crate) fn to_pcm(samples: &[f32], out: &mut Vec<i16>) {
    out.clear();
    extend_pcm(samples, out);
}

/// [`to_pcm`] appending to `out`.
pub(crate) fn extend_pcm(samples: &[f32], out: &mut Vec<i16>) {
    out.extend(
        samples
            .iter()
            .map(|x| (if x.is_finite() { *x } else { 0.0 }.clamp(-1.0, 1.0) * 32767.0) as i16),
    );
}

/// `samples` (mono, at `rate`) at [`DECODER_RATE`], through the converter a live session uses
/// for that rate (the resampler's last partial chunk, under 20 ms, is left out). Allocates:
/// not for the audio thread.
pub(crate) fn to_decoder_rate(samples: &[f32], rate: u32) -> Vec<f32> {
    let mut out = Vec::with_capacity(samples.len() * DECODER_RATE as usize / rate.max(1) as usize + 1);
    Converter::for_rate(rate).process(samples, &mut out);
    out
}

/// How the input reaches [`DECODER_RATE`].
enum Converter {
    /// The input is at 16 kHz.
    Identity,
    /// A whole multiple of 16 kHz.
    Decimate(Decimator),
    /// Any other rate (22.05, 44.1 kHz …).
    Resample(Box<Resampler>),
}

impl Converter {
    fn for_rate(rate: u32) -> Converter {
        if rate == DECODER_RATE {
            Converter::Identity
        } else if rate % DECODER_RATE == 0 {
            Converter::Decimate(Decimator::new((rate / DECODER_RATE) as usize))
        } else {
            match Resampler::new(rate) {
                Some(r) => Converter::Resample(Box::new(r)),
                // Unreachable for the session's 8–192 kHz; the decoder would hear the input
                // at the wrong rate rather than nothing.
                None => Converter::Identity,
            }
        }
    }

    fn process(&mut self, input: &[f32], out: &mut Vec<f32>) {
        match self {
            Converter::Identity => out.extend_from_slice(input),
            Converter::Decimate(d) => d.process(input, out),
            Converter::Resample(r) => r.process(input, out),
        }
    }

    fn reset(&mut self) {
        match self {
            Converter::Identity => {}
            Converter::Decimate(d) => d.reset(),
            Converter::Resample(r) => r.reset(),
        }
    }
}

/// rubato's synchronous FFT resampler to 16 kHz, fed in its fixed chunks, with its delay
/// trimmed after every reset so output sample `k` is at `k / 16 kHz` on the input's clock.
struct Resampler {
    fft: rubato::Fft<f32>,
    /// Input waiting for a whole chunk.
    pending: Vec<f32>,
    chunk_out: Vec<f32>,
    /// Output samples still to trim (the resampler's delay).
    skip: usize,
}

impl Resampler {
    fn new(rate: u32) -> Option<Resampler> {
        use rubato::Resampler as _;
        // About 20 ms per chunk (FixedSync::Both rounds it to the rates' common block: 441
        // input frames for 22.05 and 44.1 kHz), a delay of half an FFT block.
        let hint = (rate / 50).max(1) as usize;
        let fft = rubato::Fft::<f32>::new(
            rate as usize,
            DECODER_RATE as usize,
            hint,
            1,
            rubato::FixedSync::Both,
        )
        .ok()?;
        let pending = Vec::with_capacity(fft.input_frames_max());
        let chunk_out = vec![0.0; fft.output_frames_max()];
        let skip = fft.output_delay();
        Some(Resampler {
            fft,
            pending,
            chunk_out,
            skip,
        })
    }

    fn reset(&mut self) {
        use rubato::Resampler as _;
        self.fft.reset();
        self.pending.clear();
        self.skip = self.fft.output_delay();
    }

    fn process(&mut self, mut input: &[f32], out: &mut Vec<f32>) {
        use rubato::audioadapter_buffers::direct::InterleavedSlice;
        use rubato::Resampler as _;
        while !input.is_empty() {
            let need = self.fft.input_frames_next();
            let take = (need - self.pending.len()).min(input.len());
            self.pending.extend_from_slice(&input[..take]);
            input = &input[take..];
            if self.pending.len() < need {
                break;
            }
            let frames_out = self.chunk_out.len();
            let written = match (
                InterleavedSlice::new(&self.pending[..], 1, need),
                InterleavedSlice::new_mut(&mut self.chunk_out[..], 1, frames_out),
            ) {
                (Ok(i), Ok(mut o)) => self
                    .fft
                    .process_into_buffer(&i, &mut o, None)
                    .map_or(0, |(_, n)| n),
                _ => 0,
            };
            self.pending.clear();
            let trim = self.skip.min(written);
            self.skip -= trim;
            out.extend_from_slice(&self.chunk_out[trim..written]);
        }
    }
}

/// A windowed-sinc low-pass (7.2 kHz) evaluated at every `factor`-th input sample. Its state
/// starts with half the filter's length of zeros, so output sample `k` is centred on input
/// sample `k * factor`: the decimated audio keeps the input's times.
struct Decimator {
    factor: usize,
    taps: Vec<f32>,
    buf: Vec<f32>,
}

impl Decimator {
    fn new(factor: usize) -> Decimator {
        let n = 16 * factor + 1;
        let mid = (n / 2) as f64;
        let fc = 7200.0 / (16_000.0 * factor as f64);
        let pi = std::f64::consts::PI;
        let mut t: Vec<f64> = (0..n)
            .map(|i| {
                let x = i as f64 - mid;
                let sinc = if x == 0.0 {
                    2.0 * fc
                } else {
                    (2.0 * pi * fc * x).sin() / (pi * x)
                };
                let phase = i as f64 / (n - 1) as f64;
                let w = 0.42 - 0.5 * (2.0 * pi * phase).cos() + 0.08 * (4.0 * pi * phase).cos();
                sinc * w
            })
            .collect();
        let sum: f64 = t.iter().sum();
        t.iter_mut().for_each(|x| *x /= sum);
        let mut d = Decimator {
            factor: factor.max(1),
            buf: Vec::new(),
            taps: t.into_iter().map(|x| x as f32).collect(),
        };
        d.reset();
        d
    }

    /// A new stretch of audio: the filter forgets the audio before it.
    fn reset(&mut self) {
        self.buf.clear();
        self.buf.resize(self.taps.len() / 2, 0.0);
    }

    fn process(&mut self, input: &[f32], out: &mut Vec<f32>) {
        self.buf
            .extend(input.iter().map(|x| if x.is_finite() { *x } else { 0.0 }));
        let n = self.taps.len();
        let mut pos = 0;
        while pos + n <= self.buf.len() {
            let y: f32 = self
                .taps
                .iter()
                .zip(&self.buf[pos..pos + n])
                .map(|(a, b)| a * b)
                .sum();
            out.push(y);
            pos += self.factor;
        }
        self.buf.drain(..pos);
    }
}

/// Why a decoded session could not be made.
#[derive(Debug)]
pub(crate) enum DecodedError {
    /// The session refused its configuration.
    Session(SessionError),
    /// The decoder thread could not be spawned.
    Thread,
}

/// The decoder thread and its counters: the part of a decoded session that is not the
/// [`Session`]. Dropping it stops and joins the thread.
pub(crate) struct DecoderThread {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    rate: u32,
    /// Input frames per step of the loop.
    chunk: u64,
}

impl fmt::Debug for DecoderThread {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DecoderThread")
            .field("rate", &self.rate)
            .field("chunk", &self.chunk)
            .finish_non_exhaustive()
    }
}

/// A cheap, cloneable view of whether the decoder thread has failed (for the text input).
#[derive(Clone, Debug)]
pub(crate) struct DecoderStatus(Arc<Shared>);

impl DecoderStatus {
    /// Whether the thread has stopped on a decoder failure.
    pub(crate) fn failed(&self) -> bool {
        self.0.failed.load(Ordering::Acquire)
    }
}

impl DecoderThread {
    /// A view of the thread's failure flag.
    pub(crate) fn status(&self) -> DecoderStatus {
        DecoderStatus(Arc::clone(&self.shared))
    }

    /// Seconds of audio the decoder has consumed and queued the phonemes of.
    pub(crate) fn decoded_s(&self) -> f64 {
        self.shared.decoded.load(Ordering::Acquire) as f64 / f64::from(self.rate)
    }

    /// Seconds the decoder thread has spent decoding (wall time of its steps).
    pub(crate) fn busy_s(&self) -> f64 {
        self.shared.busy_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }

    /// Whether the thread has stopped on a decoder failure.
    pub(crate) fn failed(&self) -> bool {
        self.shared.failed.load(Ordering::Acquire)
    }

    /// Waits (up to `timeout`) until the decoder has consumed the first `frames` mono input
    /// frames pushed and queued their phonemes, or all of them but a partial step, which
    /// waits for more audio or a flush (steps need not start on a multiple of the step: a
    /// flush or a line's start ends one early). Returns whether it got there (false at once
    /// when the thread failed).
    pub(crate) fn wait_decoded(&self, frames: u64, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        while self.shared.decoded.load(Ordering::Acquire) < frames
            && self.shared.idle_seen.load(Ordering::Acquire) < frames
        {
            if Instant::now() > until || self.failed() {
                return false;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        true
    }

    /// Asks the decoder to decode everything pushed so far and end what it is decoding (its
    /// final pass), and waits until it has while it keeps decoding: it gives up after
    /// [`FLUSH_STALL`] without progress or [`FLUSH_LIMIT`] in all. Returns whether it finished
    /// (a request given up on is still served later, ending the utterance in progress where
    /// the decoder then is).
    pub(crate) fn flush(&self) -> bool {
        let ticket = self.shared.flush_requested.fetch_add(1, Ordering::AcqRel) + 1;
        let mut progress = self.shared.decoded.load(Ordering::Acquire);
        let limit = Instant::now() + FLUSH_LIMIT;
        let mut until = Instant::now() + FLUSH_STALL;
        while self.shared.flush_done.load(Ordering::Acquire) < ticket {
            let decoded = self.shared.decoded.load(Ordering::Acquire);
            if decoded != progress {
                progress = decoded;
                until = (Instant::now() + FLUSH_STALL).min(limit);
            }
            if Instant::now() > until || self.failed() {
                return false;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        true
    }
}

impl Drop for DecoderThread {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Marks the decoder thread failed if its body panics, so that waits and flushes return at
/// once instead of running to their timeouts.
struct FailOnPanic(Arc<Shared>);

impl Drop for FailOnPanic {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.failed.store(true, Ordering::Release);
        }
    }
}

/// What [`DecodedSession::new`] needs besides the session's configuration.
pub(crate) struct DecodedSettings {
    /// Input audio per step of the loop, seconds.
    pub chunk_s: f64,
    /// How far behind the newest audio the output is sampled (declared on the session).
    pub output_delay_s: f64,
    /// The decoder thread's name.
    pub thread_name: &'static str,
}

impl DecodedSettings {
    /// Input frames per step at input `rate` (at least one): what the feed hands the loop.
    pub(crate) fn chunk_frames(&self, rate: u32) -> usize {
        ((self.chunk_s * f64::from(rate)) as usize).max(1)
    }
}

/// A phoneme-mode session fed by a decoder thread. The game thread's half.
pub(crate) struct DecodedSession {
    session: Session,
    decoder: DecoderThread,
}

impl fmt::Debug for DecodedSession {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DecodedSession")
            .field("session", &self.session)
            .field("decoder", &self.decoder)
            .finish()
    }
}

impl DecodedSession {
    /// Makes the session from `config` (whose mode, alphabet and unknown-symbol policy the
    /// caller has set), declares `settings.output_delay_s` on it, and spawns the decoder
    /// thread running the loop `build` makes from the session's phoneme input. Allocates
    /// everything: the decoder's ring holds the session's `ring_s` of audio.
    pub(crate) fn new<L: DecoderLoop>(
        config: &SessionConfig,
        settings: &DecodedSettings,
        build: impl FnOnce(PhonemeInput) -> L,
    ) -> Result<(DecodedSession, DecodedAudio), DecodedError> {
        let rate = config.sample_rate;
        let (mut session, audio) = Session::new(config).map_err(DecodedError::Session)?;
        // The phonemes arrive behind the audio: the session itself declares the delay, so a
        // caller that only sees the `Session` (the C ABI) samples far enough behind.
        session.declare_output_delay(settings.output_delay_s);
        let ring_frames = ((f64::from(config.ring_s) * f64::from(rate)) as usize).max(4096);
        let (producer, consumer) = HeapRb::<f32>::new(ring_frames).split();
        let shared = Arc::new(Shared::default());
        let chunk = settings.chunk_frames(rate);
        let feed = Feed::new(consumer, Arc::clone(&shared), chunk, rate);
        let body = build(session.phoneme_input());
        let on_panic = FailOnPanic(Arc::clone(&shared));
        let thread = std::thread::Builder::new()
            .name(settings.thread_name.into())
            .spawn(move || {
                let _on_panic = on_panic;
                body.run(feed);
            })
            .map_err(|_| DecodedError::Thread)?;
        let audio = DecodedAudio {
            audio,
            ring: producer,
            channels: usize::from(config.channels),
            shared: Arc::clone(&shared),
        };
        let decoder = DecoderThread {
            shared,
            thread: Some(thread),
            rate,
            chunk: chunk as u64,
        };
        Ok((DecodedSession { session, decoder }, audio))
    }

    /// The underlying phoneme-mode session.
    pub(crate) fn session(&self) -> &Session {
        &self.session
    }

    /// The decoder thread.
    pub(crate) fn decoder(&self) -> &DecoderThread {
        &self.decoder
    }

    /// The session (for the C ABI's handle, which may move it onto a worker thread) and the
    /// decoder thread that feeds it.
    pub(crate) fn into_parts(self) -> (Session, DecoderThread) {
        (self.session, self.decoder)
    }

    /// The session's delays, with the decoder's declared `output_delay_s`.
    pub(crate) fn latency(&self) -> Latency {
        self.session.latency()
    }

    /// Channels `sample` writes.
    pub(crate) fn channel_count(&self) -> usize {
        self.session.channel_count()
    }

    /// Drains audio and the decoded phonemes, then samples at `t` (see [`Session::sample`]).
    pub(crate) fn sample(&mut self, t: f64, out: &mut [f32]) -> Result<usize, SampleError> {
        self.session.sample(t, out)
    }

    /// Drains audio and phonemes without sampling.
    pub(crate) fn update(&mut self) {
        self.session.update();
    }

    /// The audio so far is complete: the decoder decodes what it holds and queues its final
    /// phonemes (waiting while it progresses: [`DecoderThread::flush`]), then the session
    /// analyses its audio to the end. Returns whether the decoder finished.
    pub(crate) fn flush_audio(&mut self) -> bool {
        let finished = self.decoder.flush();
        self.session.flush_audio();
        finished
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A feed over a ring of `capacity` mono frames at 16 kHz, stepping `chunk` frames.
    fn feed(capacity: usize, chunk: usize) -> (HeapProd<f32>, Arc<Shared>, Feed) {
        let (producer, consumer) = HeapRb::<f32>::new(capacity).split();
        let shared = Arc::new(Shared::default());
        let feed = Feed::new(consumer, Arc::clone(&shared), chunk, DECODER_RATE);
        (producer, shared, feed)
    }

    /// Pushes as the audio half does: what does not fit is counted as dropped.
    fn push(ring: &mut HeapProd<f32>, shared: &Shared, samples: &[f32]) {
        let dropped = push_mono(ring, 1, samples);
        shared.dropped.fetch_add(dropped, Ordering::Relaxed);
    }

    #[test]
    fn dropped_frames_do_not_break_the_steps_into_partial_chunks() {
        // 1000 frames overflow a 4096-frame ring; the loops step 1600 frames at a time.
        let (mut ring, shared, mut feed) = feed(4096, 1600);
        push(&mut ring, &shared, &[0.5; 5096]);
        assert_eq!(feed.available(), 5096);
        for _ in 0..2 {
            let step = feed.take(1600);
            assert!(
                step.len() == 1600 && step.iter().all(|&x| x == 0.5),
                "the ring's audio first"
            );
        }
        let third = feed.take(1600).to_vec();
        assert_eq!(
            third.len(),
            1600,
            "a whole chunk: the ring's last 896 frames, then the dropped"
        );
        assert!(
            third[..896].iter().all(|&x| x == 0.5),
            "the ring's audio, in order"
        );
        assert!(
            third[896..].iter().all(|&x| x == 0.0),
            "then the dropped frames, as silence"
        );
        // 296 dropped frames are left; 1304 more fit the ring.
        push(&mut ring, &shared, &[0.25; 1304]);
        assert_eq!(feed.available(), 1600);
        let fourth = feed.take(1600).to_vec();
        assert_eq!(fourth.len(), 1600);
        assert!(fourth[..1304].iter().all(|&x| x == 0.25) && fourth[1304..].iter().all(|&x| x == 0.0));
        assert_eq!(
            (feed.available(), feed.frames_in()),
            (0, 6400),
            "4 whole chunks, none left"
        );
    }
}
