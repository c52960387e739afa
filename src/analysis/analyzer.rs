//! The streaming analyzer: mono blocks of any size in, one [`Frame`] per hop out.

use std::fmt;

use super::filters::PitchFilters;
use super::pitch::{unconfirmed_jump, LagParams, PeriodDetector};
use super::profile::ProfileError;
use super::samples::{is_clean, sanitize, sum_squares};
use super::stats::{RunningStats, StatsConfig, StatsSnapshot};
use super::voicing::{Observation, VoicingParams, VoicingTracker};

/// Lowest and highest input sample rates accepted, in Hz.
pub const SAMPLE_RATE_RANGE: (u32, u32) = (8_000, 192_000);
/// The internal (decimated) pitch rate is at least this, in Hz.
const PITCH_RATE_MIN: u32 = 8_000;
/// Anti-alias and formant-suppression corner before decimation, in Hz.
const PITCH_LOWPASS_HZ: f32 = 2_000.0;
/// The lowest `fmin_hz` allowed: it keeps the lookahead under 30 ms.
pub const FMIN_FLOOR_HZ: f32 = 35.0;
/// The longest lookahead the analyzer takes, seconds: the voicing decision waits for the next
/// frame only where the window's reach plus one hop stays within it.
const MAX_LOOKAHEAD_S: f64 = 0.030;
/// Below this input rate the voicing decision does not ask how much of a frame's power lies
/// under [`PITCH_LOWPASS_HZ`]: the band then ends at 4–8 kHz, where a sibilant carries little
/// of its power and a voice's own upper formants (F2–F4) much of what lies above the corner
/// (the speech-like voices at 8 kHz put most of their power there and would go unvoiced).
const LOW_BAND_SHARE_MIN_RATE: u32 = 16_000;
/// dBFS reported for digital silence (instead of −∞).
pub const RMS_FLOOR_DB: f32 = -120.0;
/// Largest block the analyzer stages on the stack (silence, downmixed interleaved input).
const STAGE: usize = 256;
/// Silence for the pre-roll and [`Analyzer::flush`].
static ZEROS: [f32; STAGE] = [0.0; STAGE];

/// Configuration of an [`Analyzer`]. Defaults: 10 ms hop, F0 55–600 Hz.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct AnalyzerConfig {
    /// Input sample rate in Hz, 8 000–192 000.
    pub sample_rate: u32,
    /// Hop between frames in seconds (default 0.010).
    pub hop_s: f64,
    /// Lowest F0 searched, Hz (≥ 35; it sets the window length and so the lookahead).
    pub fmin_hz: f32,
    /// Highest F0 searched, Hz.
    pub fmax_hz: f32,
    /// Aperiodicity threshold: voicing starts only where YIN's normalised difference at the
    /// period is at most this (a little more is allowed while voicing continues).
    pub yin_threshold: f32,
    /// Strength threshold: voicing starts only where the normalised autocorrelation at the
    /// period is at least this (a little less is enough while voicing continues, and 0.05 less
    /// right before a frame that starts voicing by itself), and the frame is neither silent nor
    /// far below the loudest recent frame.
    pub voicing_threshold: f32,
    /// Frames quieter than this (dBFS RMS) are unvoiced.
    pub silence_db: f32,
    /// Running statistics of the voiced frames.
    pub stats: StatsConfig,
}

impl Default for AnalyzerConfig {
    fn default() -> Self {
        Self {
            sample_rate: 16_000,
            hop_s: 0.010,
            fmin_hz: 55.0,
            fmax_hz: 600.0,
            yin_threshold: 0.6,
            voicing_threshold: 0.6,
            silence_db: -75.0,
            stats: StatsConfig::default(),
        }
    }
}

/// Why a configuration was refused. `Copy`, so it can be returned from any thread cheaply.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The sample rate is outside [`SAMPLE_RATE_RANGE`].
    SampleRate(u32),
    /// The hop is not a positive finite number of seconds of at most 0.1 s.
    Hop(f64),
    /// The F0 range is not `35 ≤ fmin < fmax ≤ rate/4`.
    F0Range {
        /// Requested lowest F0.
        fmin_hz: f32,
        /// Requested highest F0.
        fmax_hz: f32,
    },
    /// A threshold is outside (0, 1].
    Threshold(f32),
    /// The statistics window is not a positive finite duration.
    StatsWindow(f32),
    /// A percentile is outside [0, 1] or low ≥ high.
    Percentiles {
        /// Requested low percentile.
        low: f32,
        /// Requested high percentile.
        high: f32,
    },
    /// The voice profile is inconsistent.
    VoiceProfile(ProfileError),
    /// The silence gate is not finite.
    SilenceDb(f32),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ConfigError::SampleRate(r) => write!(
                f,
                "sample rate {r} Hz is not supported (need {}–{} Hz)",
                SAMPLE_RATE_RANGE.0, SAMPLE_RATE_RANGE.1
            ),
            ConfigError::Hop(h) => write!(f, "hop {h} s is not in (0, 0.1]"),
            ConfigError::F0Range { fmin_hz, fmax_hz } => write!(
                f,
                "F0 range {fmin_hz}–{fmax_hz} Hz is invalid (need {FMIN_FLOOR_HZ} ≤ fmin < fmax ≤ 2000)"
            ),
            ConfigError::Threshold(t) => write!(f, "threshold {t} is not in (0, 1]"),
            ConfigError::StatsWindow(w) => write!(f, "statistics window {w} s is not positive"),
            ConfigError::Percentiles { low, high } => {
                write!(f, "percentiles {low}/{high} must satisfy 0 ≤ low < high ≤ 1")
            }
            ConfigError::VoiceProfile(why) => why.fmt(f),
            ConfigError::SilenceDb(d) => write!(f, "silence gate {d} dB is not finite"),
        }
    }
}

impl std::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ConfigError::VoiceProfile(e) => Some(e),
            _ => None,
        }
    }
}

impl AnalyzerConfig {
    /// Checks every field; [`Analyzer::new`] calls this.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let (lo, hi) = SAMPLE_RATE_RANGE;
        if !(lo..=hi).contains(&self.sample_rate) {
            return Err(ConfigError::SampleRate(self.sample_rate));
        }
        if !(self.hop_s.is_finite() && self.hop_s > 0.0 && self.hop_s <= 0.1)
            || (self.hop_s * f64::from(self.sample_rate)).round() < 1.0
        {
            return Err(ConfigError::Hop(self.hop_s));
        }
        let range_ok = self.fmin_hz.is_finite()
            && self.fmax_hz.is_finite()
            && self.fmin_hz >= FMIN_FLOOR_HZ
            && self.fmin_hz < self.fmax_hz
            && self.fmax_hz <= 2_000.0;
        if !range_ok {
            return Err(ConfigError::F0Range {
                fmin_hz: self.fmin_hz,
                fmax_hz: self.fmax_hz,
            });
        }
        for t in [self.yin_threshold, self.voicing_threshold] {
            if !(t.is_finite() && t > 0.0 && t <= 1.0) {
                return Err(ConfigError::Threshold(t));
            }
        }
        if !self.silence_db.is_finite() {
            return Err(ConfigError::SilenceDb(self.silence_db));
        }
        let s = &self.stats;
        if !(s.window_s.is_finite() && s.window_s > 0.0 && s.window_s <= 3600.0) {
            return Err(ConfigError::StatsWindow(s.window_s));
        }
        let (pl, ph) = (s.low_percentile, s.high_percentile);
        if !(pl.is_finite() && ph.is_finite() && (0.0..=1.0).contains(&pl) && pl < ph && ph <= 1.0) {
            return Err(ConfigError::Percentiles { low: pl, high: ph });
        }
        s.voice.validate().map_err(ConfigError::VoiceProfile)
    }
}

/// One analysis frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Frame number; frame `k` is centred at `k · hop`.
    pub index: u64,
    /// The frame's centre on the input sample clock, in seconds.
    pub time_s: f64,
    /// F0 in Hz, or 0 when unvoiced.
    pub f0_hz: f32,
    /// Whether the frame is voiced.
    pub voiced: bool,
    /// Voicing confidence, 0–1: the normalised autocorrelation on the full analysis window at
    /// the lag the period detector chose there (0 when the frame was silent or invalid). Where
    /// the short-window refinement switched the octave, `f0_hz` is about half or twice that
    /// lag's F0 and the confidence is not recomputed for it; where the next frame undid a jump,
    /// `f0_hz` is the full window's peak near the contour (parabolic interpolation only, no
    /// short-window refinement) and the confidence stays the abandoned lag's.
    pub confidence: f32,
    /// Intensity: RMS of the window in dBFS, floored at −120.
    pub rms_db: f32,
    /// False when the window held NaN or infinite samples; such frames are unvoiced, report the
    /// floor intensity and never reach the statistics.
    pub valid: bool,
    /// The running statistics after this frame.
    pub stats: StatsSnapshot,
}

/// Streaming pitch and intensity analyzer with running statistics.
///
/// Feed mono blocks of any size with [`Analyzer::process`]; each completed hop calls back with a
/// [`Frame`]. All buffers are allocated in [`Analyzer::new`]; `process` never allocates, locks or
/// panics, so it may run on a real-time thread. The type is `Send` but not shared: one thread
/// drives it at a time.
///
/// Causality: frame `k` (centred at `t = k · hop`) uses input up to `t + lookahead_s()` and
/// nothing later; the filters are causal, the period choice looks back at earlier frames (F0
/// continuity), and the voicing decision at earlier frames (hysteresis, the loudest level of
/// the last second) and, where that keeps the lookahead within 30 ms, at frame `k + 1`: frame
/// `k` is then emitted when frame `k + 1`'s window completes, and its F0 may take frame `k + 1`'s
/// estimate into account too (a jump of the period that frame `k + 1` does not follow is
/// undone).
pub struct Analyzer {
    config: AnalyzerConfig,
    decimation: usize,
    /// Hop in input samples, fractional: frame `k` is centred on sample `round(k · hop)`, so
    /// frame times stay on the exact `hop_s` grid at rates like 22 050 Hz.
    hop_exact: f64,
    half_window: u64,
    /// Virtual samples consumed (the zero pre-roll included).
    clock: u64,
    next_frame: u64,
    next_emit: u64,
    last_bad: Option<u64>,
    filters: PitchFilters,
    /// The DC-blocked input of the current window (a ring; `window_pos` is the oldest slot).
    /// Its sum of squares is taken fresh for each frame, so no rounding accumulates.
    window_ring: Vec<f32>,
    window_pos: usize,
    pitch_ring: Vec<f32>,
    pitch_pos: usize,
    segment: Vec<f32>,
    detector: PeriodDetector,
    voicing: VoicingTracker,
    /// Whether a frame's voicing is decided when the next frame's estimate exists.
    timing: Decision,
    /// In [`Decision::NextFrame`], the frame analysed last, not yet decided nor emitted.
    pending: Option<Pending>,
    stats: RunningStats,
    flushed_until: Option<u64>,
}

/// When the voicing of a frame is decided.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Decision {
    /// As the frame's window completes, from the past alone (where waiting one more hop would
    /// take the lookahead past [`MAX_LOOKAHEAD_S`]: a low `fmin_hz` or a long hop).
    Immediate,
    /// One hop later, with the next frame's estimate (see [`VoicingTracker::decide`]).
    NextFrame,
}

/// A frame analysed but not yet decided: what it will be emitted with besides its voicing
/// and statistics, what the voicing decision takes of it, and the F0 it has from the past
/// alone (the period detector's continuity hint for the next frame).
#[derive(Clone, Copy, Debug)]
struct Pending {
    index: u64,
    confidence: f32,
    rms_db: f32,
    valid: bool,
    observation: Observation,
    provisional_f0_hz: f32,
    /// The F0 of the detector's peak near the hint it was given (the previous frame's F0, or
    /// after a jump the F0 decided before it; 0 when none): the
    /// period this frame takes where its own jumped and the next frame does not follow
    /// ([`unconfirmed_jump`]).
    contour_f0_hz: f32,
}

impl fmt::Debug for Analyzer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Analyzer")
            .field("config", &self.config)
            .field("decimation", &self.decimation)
            .field("samples", &self.samples_seen())
            .finish_non_exhaustive()
    }
}

impl Analyzer {
    /// Validates `config` and allocates every buffer.
    ///
    /// # Errors
    /// [`ConfigError`] naming the first invalid field.
    pub fn new(config: AnalyzerConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let rate = config.sample_rate;
        let decimation = (rate / PITCH_RATE_MIN).max(1) as usize;
        let pitch_rate = rate as f32 / decimation as f32;
        let mut voicing = VoicingParams {
            onset_strength: config.voicing_threshold,
            onset_aperiodicity: config.yin_threshold,
            ..VoicingParams::DEFAULT
        };
        if rate < LOW_BAND_SHARE_MIN_RATE {
            voicing.min_low_band_share = 0.0;
        }
        let detector = PeriodDetector::new(
            pitch_rate,
            config.fmin_hz,
            config.fmax_hz.min(pitch_rate / 4.0),
            LagParams::DEFAULT,
        );
        let segment_len = detector.segment_len();
        let half_window = (segment_len / 2 * decimation) as u64;
        let hop_exact = config.hop_s * f64::from(rate);
        let reach = half_window as f64 + hop_exact.ceil();
        let timing = if reach <= MAX_LOOKAHEAD_S * f64::from(rate) {
            Decision::NextFrame
        } else {
            Decision::Immediate
        };
        let mut analyzer = Self {
            config,
            decimation,
            hop_exact,
            half_window,
            clock: 0,
            next_frame: 0,
            next_emit: 0,
            last_bad: None,
            filters: PitchFilters::new(rate as f32, PITCH_LOWPASS_HZ, decimation),
            window_ring: vec![0.0; 2 * half_window as usize],
            window_pos: 0,
            pitch_ring: vec![0.0; segment_len],
            pitch_pos: 0,
            segment: vec![0.0; segment_len],
            detector,
            voicing: VoicingTracker::new(voicing, config.hop_s as f32),
            timing,
            pending: None,
            stats: RunningStats::new(config.stats, config.hop_s as f32),
            flushed_until: None,
        };
        analyzer.reset();
        Ok(analyzer)
    }

    /// Returns to the state right after [`Analyzer::new`]: clock at zero, statistics back to the
    /// profile. No allocation.
    pub fn reset(&mut self) {
        self.clock = 0;
        self.next_frame = 0;
        self.next_emit = 2 * self.half_window - 1;
        self.last_bad = None;
        self.filters.reset();
        self.window_ring.fill(0.0);
        self.window_pos = 0;
        self.pitch_ring.fill(0.0);
        self.pitch_pos = 0;
        self.stats.reset();
        self.voicing.reset();
        self.detector.reset();
        self.pending = None;
        self.flushed_until = None;
        // Pre-roll: half a window of silence before the first sample, so frame 0 is centred
        // on t = 0. It emits no frame (the first one completes half a window later).
        let mut left = self.half_window;
        while left > 0 {
            let n = left.min(STAGE as u64) as usize;
            self.feed(&ZEROS[..n], &mut |_| {});
            left -= n as u64;
        }
    }

    /// Copies `other`'s stream state (clock, filters, rings, statistics, the voicing and the
    /// period choice's contour) into this analyzer,
    /// which must have been made with the same configuration: a scratch copy that can be
    /// [`flush`](Analyzer::flush)ed to emit the frames up to the end of the input so far while
    /// `other` goes on with the stream. No allocation.
    pub fn copy_state_from(&mut self, other: &Analyzer) {
        self.clock = other.clock;
        self.next_frame = other.next_frame;
        self.next_emit = other.next_emit;
        self.last_bad = other.last_bad;
        self.filters = other.filters;
        if self.window_ring.len() == other.window_ring.len()
            && self.pitch_ring.len() == other.pitch_ring.len()
        {
            self.window_ring.copy_from_slice(&other.window_ring);
            self.pitch_ring.copy_from_slice(&other.pitch_ring);
        }
        self.window_pos = other.window_pos;
        self.pitch_pos = other.pitch_pos;
        self.stats.copy_from(&other.stats);
        self.voicing = other.voicing;
        self.detector.copy_state_from(&other.detector);
        self.pending = other.pending;
        self.flushed_until = other.flushed_until;
    }

    /// The configuration in use.
    pub fn config(&self) -> &AnalyzerConfig {
        &self.config
    }

    /// How far past a frame's centre the input it depends on reaches, in seconds: the delay
    /// before a frame's values exist. Its window reaches about `1/fmin_hz` past its centre
    /// (18.3 ms at 16 kHz with the default 55 Hz floor); where that plus one hop stays within
    /// 30 ms (`fmin_hz` from about 50 Hz with the 10 ms hop), the voicing decision also
    /// waits for the next frame's window (28.3 ms by default). Never more than 30 ms.
    pub fn lookahead_s(&self) -> f64 {
        self.lookahead_samples() as f64 / f64::from(self.config.sample_rate)
    }

    /// [`Analyzer::lookahead_s`] in input samples.
    pub fn lookahead_samples(&self) -> u64 {
        match self.timing {
            Decision::Immediate => self.half_window,
            Decision::NextFrame => self.half_window + self.hop_exact.ceil() as u64,
        }
    }

    /// Half the analysis window in input samples: how far a frame's own window reaches past
    /// its centre.
    pub fn window_reach_samples(&self) -> u64 {
        self.half_window
    }

    /// The hop in input samples (fractional when `hop_s · rate` is not whole).
    pub fn hop_samples(&self) -> f64 {
        self.hop_exact
    }

    /// The hop in seconds: frame `k` is centred at `k · hop_s` (within half a sample).
    pub fn hop_s(&self) -> f64 {
        self.config.hop_s
    }

    /// Virtual sample index of frame `k`'s centre.
    fn centre_sample(&self, k: u64) -> u64 {
        (k as f64 * self.hop_exact).round() as u64 + self.half_window
    }

    /// Virtual sample index at which frame `k`'s window completes.
    fn emit_index(&self, k: u64) -> u64 {
        (k as f64 * self.hop_exact).round() as u64 + 2 * self.half_window - 1
    }

    /// Input samples consumed so far (on the input clock).
    pub fn samples_seen(&self) -> u64 {
        self.clock.saturating_sub(self.half_window)
    }

    /// The running statistics as of the last frame.
    pub fn stats(&self) -> StatsSnapshot {
        self.stats.snapshot()
    }

    /// Consumes a mono block and calls `on_frame` for each frame it completes, in order.
    /// NaN and infinite samples are treated as silence and mark the frames that contain them
    /// invalid. Never allocates, locks or panics.
    pub fn process<F: FnMut(&Frame)>(&mut self, block: &[f32], mut on_frame: F) {
        self.feed(block, &mut on_frame);
    }

    /// Downmixes an interleaved block (`channels` ≥ 1) and processes it. Never allocates.
    pub fn process_interleaved<F: FnMut(&Frame)>(&mut self, block: &[f32], channels: usize, mut on_frame: F) {
        let channels = channels.max(1);
        let scale = 1.0 / channels as f32;
        let mut mono = [0.0f32; STAGE];
        for part in block.chunks(STAGE * channels) {
            let mut n = 0;
            for (m, frame) in mono.iter_mut().zip(part.chunks_exact(channels)) {
                *m = frame.iter().sum::<f32>() * scale;
                n += 1;
            }
            self.feed(&mono[..n], &mut on_frame);
        }
    }

    /// Ends the stream: pads with silence so every frame centred at or before the end of the input
    /// is emitted. Call [`Analyzer::reset`] before reusing the analyzer for a new stream.
    pub fn flush<F: FnMut(&Frame)>(&mut self, mut on_frame: F) {
        let end = self.clock;
        if self.flushed_until.is_some() {
            return;
        }
        // Up to the last frame centred at or before the end. The next frame to be emitted is
        // the pending one, if any (it is emitted when the one after it is analysed).
        while self.centre_sample(self.pending.map_or(self.next_frame, |p| p.index)) <= end {
            // Silence up to (at most) the next emission, which moves `next_emit` on.
            let n = (self.next_emit - self.clock + 1).min(STAGE as u64) as usize;
            self.feed(&ZEROS[..n], &mut on_frame);
        }
        self.flushed_until = Some(end);
    }

    /// Runs `block` through the filters in runs that end at frame emissions, emitting each
    /// frame as its last sample arrives.
    fn feed<F: FnMut(&Frame)>(&mut self, block: &[f32], on_frame: &mut F) {
        let mut rest = block;
        while !rest.is_empty() {
            // `next_emit ≥ clock` always: the run ends at the emission sample at the latest.
            let to_emit = self.next_emit - self.clock + 1;
            let n = to_emit.min(rest.len() as u64) as usize;
            let (run, later) = rest.split_at(n);
            self.filter_run(run);
            rest = later;
            if self.clock == self.next_emit + 1 {
                if let Some(frame) = self.analyse_frame(self.next_emit) {
                    on_frame(&frame);
                }
                self.next_frame += 1;
                self.next_emit = self.emit_index(self.next_frame);
            }
        }
    }

    /// Filters `run` (which emits no frame before its last sample) into the window and pitch
    /// rings. Filter state is flushed of denormals once at the run's end.
    ///
    /// Over stages of at most [`STAGE`] samples, up to the window ring's end: [`sanitize`]
    /// cleans the input (it vectorises; a stage [`is_clean`] already is read as it is), then
    /// [`PitchFilters::process_into`] writes the DC blocker's output straight into the window
    /// ring and hands over the low-passed samples the decimation keeps (the only ones it
    /// computes) for the pitch ring. Any split of the input gives the same bits.
    fn filter_run(&mut self, run: &[f32]) {
        let filters = &mut self.filters;
        let mut pitch_pos = self.pitch_pos;
        let mut window_pos = self.window_pos;
        let mut last_bad = None;
        let pitch = self.pitch_ring.as_mut_slice();
        let window = self.window_ring.as_mut_slice();
        let mut done = 0;
        let mut rest = run;
        while !rest.is_empty() {
            // Up to the end of the window ring, so the inner loop has no wrap check.
            if window_pos >= window.len() {
                window_pos = 0;
            }
            let slots = window.get_mut(window_pos..).unwrap_or_default();
            let n = slots.len().min(rest.len()).min(STAGE);
            if n == 0 {
                break;
            }
            let (chunk, later) = rest.split_at(n);
            let Some(slots) = slots.get_mut(..n) else {
                break;
            };
            let mut keep = |kept: &[f32]| {
                // Into the ring, in at most two copies (the ring outlasts a stage's output).
                let mut rest = kept;
                while !rest.is_empty() {
                    if pitch_pos >= pitch.len() {
                        pitch_pos = 0;
                    }
                    let room = pitch.get_mut(pitch_pos..).unwrap_or_default();
                    let k = room.len().min(rest.len());
                    if k == 0 {
                        break;
                    }
                    let (now, later) = rest.split_at(k);
                    if let Some(dst) = room.get_mut(..k) {
                        dst.copy_from_slice(now);
                    }
                    pitch_pos += k;
                    rest = later;
                }
                if pitch_pos >= pitch.len() {
                    pitch_pos = 0;
                }
            };
            if is_clean(chunk) {
                // `sanitize` would copy it unchanged.
                filters.process_into(chunk, slots, &mut keep);
            } else {
                let mut clean = [0.0f32; STAGE];
                let Some(clean) = clean.get_mut(..n) else {
                    break;
                };
                if let Some(i) = sanitize(chunk, clean) {
                    last_bad = Some(done + i);
                }
                filters.process_into(clean, slots, &mut keep);
            }
            done += n;
            window_pos += n;
            rest = later;
        }
        filters.flush_denormals();
        self.pitch_pos = pitch_pos;
        self.window_pos = window_pos;
        if let Some(i) = last_bad {
            self.last_bad = Some(self.clock + i as u64);
        }
        self.clock += run.len() as u64;
    }

    /// Analyses the frame whose window ends at virtual sample `v` and returns the frame decided
    /// now: this one, or in [`Decision::NextFrame`] the one before it (none at the first).
    fn analyse_frame(&mut self, v: u64) -> Option<Frame> {
        let window_start = v + 1 - 2 * self.half_window;
        let valid = self.last_bad.is_none_or(|bad| bad < window_start);
        let n = self.window_ring.len().max(1) as f64;
        let mean_sq = sum_squares(&self.window_ring) / n;
        let rms_db = if valid && mean_sq > 0.0 {
            ((10.0 * mean_sq.log10()) as f32).max(RMS_FLOOR_DB)
        } else {
            RMS_FLOOR_DB
        };

        let mut confidence = 0.0;
        let mut est = None;
        let mut contour_f0_hz = 0.0;
        let mut free = None;
        let mut low_share = 1.0;
        // Frames that cannot be voiced (silent, invalid, or far below the recent speech) skip
        // the period detector.
        let audible = self.voicing.push_level(rms_db);
        if valid && rms_db > self.config.silence_db && audible {
            // Unroll the pitch ring (oldest first) into the contiguous segment.
            let (newer, older) = self.pitch_ring.split_at(self.pitch_pos);
            let at = older.len().min(self.segment.len());
            let (a, b) = self.segment.split_at_mut(at);
            if a.len() == older.len() && b.len() == newer.len() {
                a.copy_from_slice(older);
                b.copy_from_slice(newer);
            }
            // The F0 the previous frame has so far (its final one unless it is pending), or
            // where that jumped away from a steady contour, the one decided before it
            // ([`PeriodDetector::continuity_hint`]; [`unconfirmed_jump`] then undoes the jump
            // if this frame does not follow it).
            let decided = self.voicing.prev_f0_hz();
            let hint = match self.pending {
                Some(p) => self.detector.continuity_hint(decided, p.provisional_f0_hz),
                None => decided,
            };
            let e = self.detector.estimate(&self.segment, hint);
            contour_f0_hz = self.detector.contour_f0_hz();
            free = self.detector.free_estimate();
            confidence = e.strength;
            est = Some(e);
            // The share of the window's power under the low-pass corner: the segment is the
            // same span low-passed (and decimated; both are mean squares).
            if self.voicing.asks_low_band_share() {
                let low_mean_sq = sum_squares(&self.segment) / self.segment.len().max(1) as f64;
                // A silent window (only with `silence_db` under about -120) gives NaN, which
                // fails the share test: unvoiced, and the share reaches no `Frame`.
                low_share = (low_mean_sq / mean_sq) as f32;
            }
        }
        let in_range = est.is_some_and(|e| self.in_range(e.f0_hz));
        let observation = self
            .voicing
            .observe(est, rms_db, in_range, low_share)
            .with_free(free);
        let this = Pending {
            index: self.next_frame,
            confidence,
            rms_db,
            valid,
            observation,
            provisional_f0_hz: 0.0,
            contour_f0_hz,
        };
        match self.timing {
            Decision::Immediate => {
                let decided = self.voicing.decide(&observation, None);
                Some(self.finish(&this, decided))
            }
            Decision::NextFrame => {
                let done = self.pending.map(|p| {
                    // A jump of the period that the next frame does not follow is undone.
                    let frame = unconfirmed_jump(
                        self.voicing.prev_f0_hz(),
                        p.observation.f0_hz(),
                        p.contour_f0_hz,
                        observation.f0_hz(),
                    )
                    .map_or(p.observation, |f0| p.observation.with_f0(f0, self.in_range(f0)));
                    let decided = self.voicing.decide(&frame, Some(&observation));
                    self.finish(&p, decided)
                });
                self.pending = Some(Pending {
                    provisional_f0_hz: self.voicing.provisional(&observation).unwrap_or(0.0),
                    ..this
                });
                done
            }
        }
    }

    /// Whether an estimated F0 lies in the configured range (3 % slack).
    fn in_range(&self, f0_hz: f32) -> bool {
        f0_hz.is_finite() && f0_hz >= self.config.fmin_hz * 0.97 && f0_hz <= self.config.fmax_hz * 1.03
    }

    /// Frame `p` with its voicing decision, which goes into the statistics.
    fn finish(&mut self, p: &Pending, decided: Option<f32>) -> Frame {
        if let Some(f0_hz) = decided {
            self.stats.push(f0_hz, p.rms_db);
        }
        Frame {
            index: p.index,
            time_s: p.index as f64 * self.config.hop_s,
            f0_hz: decided.unwrap_or(0.0),
            voiced: decided.is_some(),
            confidence: p.confidence,
            rms_db: p.rms_db,
            valid: p.valid,
            stats: self.stats.snapshot(),
        }
    }
}

/// Analyses a whole mono signal and returns every frame whose centre lies within it (an
/// allocating convenience for offline use).
///
/// # Errors
/// [`ConfigError`] when the configuration is invalid.
pub fn analyze_all(samples: &[f32], config: AnalyzerConfig) -> Result<Vec<Frame>, ConfigError> {
    let mut analyzer = Analyzer::new(config)?;
    let mut frames = Vec::with_capacity((samples.len() as f64 / analyzer.hop_samples()) as usize + 2);
    analyzer.process(samples, |f| frames.push(*f));
    analyzer.flush(|f| frames.push(*f));
    Ok(frames)
}

#[cfg(test)]
mod tests;
