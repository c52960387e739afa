//! The streaming analyzer: mono blocks of any size in, one [`Frame`] per hop out.

use std::fmt;

use super::filters::{DcBlocker, LowPass4};
use super::pitch::PeriodDetector;
use super::stats::{RunningStats, StatsConfig, StatsSnapshot};

/// Lowest and highest input sample rates accepted, in Hz.
pub const SAMPLE_RATE_RANGE: (u32, u32) = (8_000, 192_000);
/// The internal (decimated) pitch rate is at least this, in Hz.
const PITCH_RATE_MIN: u32 = 8_000;
/// Anti-alias and formant-suppression corner before decimation, in Hz.
const PITCH_LOWPASS_HZ: f32 = 2_000.0;
/// The lowest `fmin_hz` allowed: it keeps the lookahead under 30 ms.
pub const FMIN_FLOOR_HZ: f32 = 35.0;
/// dBFS reported for digital silence (instead of −∞).
pub const RMS_FLOOR_DB: f32 = -120.0;

/// Configuration of an [`Analyzer`]. Defaults: 10 ms hop, F0 55–600 Hz.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnalyzerConfig {
    /// Input sample rate in Hz, 8 000–192 000.
    pub sample_rate: u32,
    /// Hop between frames in seconds (default 0.010).
    pub hop_s: f64,
    /// Lowest F0 searched, Hz (≥ 35; it sets the window length and so the lookahead).
    pub fmin_hz: f32,
    /// Highest F0 searched, Hz.
    pub fmax_hz: f32,
    /// YIN's absolute threshold: the first lag whose normalised difference dips below it wins.
    pub yin_threshold: f32,
    /// A frame is voiced when its normalised difference is below this (and it is not silent).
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
            yin_threshold: 0.15,
            voicing_threshold: 0.35,
            silence_db: -75.0,
            stats: StatsConfig::default(),
        }
    }
}

/// Why a configuration was refused. `Copy`, so it can be returned from any thread cheaply.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    VoiceProfile(&'static str),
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
            ConfigError::VoiceProfile(why) => f.write_str(why),
            ConfigError::SilenceDb(d) => write!(f, "silence gate {d} dB is not finite"),
        }
    }
}

impl std::error::Error for ConfigError {}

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
    /// Voicing confidence, 0–1 (1 − YIN's normalised difference at the chosen lag).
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
/// nothing later; the filters are causal and there is no smoothing across frames.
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
    dc: DcBlocker,
    lowpass: LowPass4,
    decimate_phase: usize,
    energy_ring: Vec<f32>,
    energy_pos: usize,
    energy_sum: f64,
    pitch_ring: Vec<f32>,
    pitch_pos: usize,
    segment: Vec<f32>,
    detector: PeriodDetector,
    stats: RunningStats,
    flushed_until: Option<u64>,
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
        let detector = PeriodDetector::new(
            pitch_rate,
            config.fmin_hz,
            config.fmax_hz.min(pitch_rate / 4.0),
            config.yin_threshold,
        );
        let segment_len = detector.segment_len();
        let half_window = (segment_len / 2 * decimation) as u64;
        let hop_exact = config.hop_s * f64::from(rate);
        let mut analyzer = Self {
            config,
            decimation,
            hop_exact,
            half_window,
            clock: 0,
            next_frame: 0,
            next_emit: 0,
            last_bad: None,
            dc: DcBlocker::new(rate as f32),
            lowpass: LowPass4::new(rate as f32, PITCH_LOWPASS_HZ),
            decimate_phase: 0,
            energy_ring: vec![0.0; 2 * half_window as usize],
            energy_pos: 0,
            energy_sum: 0.0,
            pitch_ring: vec![0.0; segment_len],
            pitch_pos: 0,
            segment: vec![0.0; segment_len],
            detector,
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
        self.dc.reset();
        self.lowpass.reset();
        self.decimate_phase = 0;
        self.energy_ring.fill(0.0);
        self.energy_pos = 0;
        self.energy_sum = 0.0;
        self.pitch_ring.fill(0.0);
        self.pitch_pos = 0;
        self.stats.reset();
        self.flushed_until = None;
        // Pre-roll: half a window of silence before the first sample, so frame 0 is centred
        // on t = 0. It emits no frame (the first one completes half a window later).
        for _ in 0..self.half_window {
            self.step(0.0, &mut |_| {});
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &AnalyzerConfig {
        &self.config
    }

    /// How far past a frame's centre its window reaches, in seconds: the delay before a frame's
    /// values exist. About `1/fmin_hz` (18.3 ms at 16 kHz with the default 55 Hz floor, never
    /// more than 30 ms).
    pub fn lookahead_s(&self) -> f64 {
        self.half_window as f64 / f64::from(self.config.sample_rate)
    }

    /// [`Analyzer::lookahead_s`] in input samples.
    pub fn lookahead_samples(&self) -> u64 {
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

    /// Virtual sample index at which frame `k` completes.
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
        for &x in block {
            self.step(x, &mut on_frame);
        }
    }

    /// Downmixes an interleaved block (`channels` ≥ 1) and processes it. Never allocates.
    pub fn process_interleaved<F: FnMut(&Frame)>(&mut self, block: &[f32], channels: usize, mut on_frame: F) {
        let channels = channels.max(1);
        let scale = 1.0 / channels as f32;
        for frame in block.chunks_exact(channels) {
            let sum: f32 = frame.iter().sum();
            self.step(sum * scale, &mut on_frame);
        }
    }

    /// Ends the stream: pads with silence so every frame centred at or before the end of the input
    /// is emitted. Call [`Analyzer::reset`] before reusing the analyzer for a new stream.
    pub fn flush<F: FnMut(&Frame)>(&mut self, mut on_frame: F) {
        let end = self.clock;
        if self.flushed_until.is_some() {
            return;
        }
        // The last frame centred at or before the last sample (virtual index end − 1).
        let last_centre = end.saturating_sub(1);
        while self.next_emit - self.half_window <= last_centre {
            self.step(0.0, &mut on_frame);
        }
        self.flushed_until = Some(end);
    }

    #[inline]
    fn step<F: FnMut(&Frame)>(&mut self, x: f32, on_frame: &mut F) {
        let v = self.clock;
        self.clock += 1;
        let x = if x.is_finite() {
            // Inputs near the denormal range become exact zeros.
            if x.abs() < 1e-30 {
                0.0
            } else {
                x.clamp(-8.0, 8.0)
            }
        } else {
            self.last_bad = Some(v);
            0.0
        };
        let y = self.dc.process(x);

        // Sum of squares over the last `2·half_window` samples (the frame's window).
        let sq = y * y;
        let len = self.energy_ring.len();
        if let Some(slot) = self.energy_ring.get_mut(self.energy_pos) {
            self.energy_sum += f64::from(sq) - f64::from(*slot);
            *slot = sq;
        }
        self.energy_pos += 1;
        if self.energy_pos >= len {
            self.energy_pos = 0;
            // Re-sum once per lap so rounding never accumulates over long streams.
            self.energy_sum = self.energy_ring.iter().map(|&e| f64::from(e)).sum();
        }

        let lp = self.lowpass.process(y);
        if self.decimate_phase == 0 {
            if let Some(slot) = self.pitch_ring.get_mut(self.pitch_pos) {
                *slot = lp;
            }
            self.pitch_pos += 1;
            if self.pitch_pos >= self.pitch_ring.len() {
                self.pitch_pos = 0;
            }
        }
        self.decimate_phase += 1;
        if self.decimate_phase >= self.decimation {
            self.decimate_phase = 0;
        }

        if v == self.next_emit {
            let frame = self.analyse_frame(v);
            on_frame(&frame);
            self.next_frame += 1;
            self.next_emit = self.emit_index(self.next_frame);
        }
    }

    fn analyse_frame(&mut self, v: u64) -> Frame {
        let window_start = v + 1 - 2 * self.half_window;
        let valid = self.last_bad.is_none_or(|bad| bad < window_start);
        let n = self.energy_ring.len().max(1) as f64;
        let mean_sq = (self.energy_sum / n).max(0.0);
        let rms_db = if valid && mean_sq > 0.0 {
            ((10.0 * mean_sq.log10()) as f32).max(RMS_FLOOR_DB)
        } else {
            RMS_FLOOR_DB
        };

        // Unroll the pitch ring (oldest first) into the contiguous segment.
        let (newer, older) = self.pitch_ring.split_at(self.pitch_pos);
        let split = older.len();
        let at = split.min(self.segment.len());
        let (a, b) = self.segment.split_at_mut(at);
        if a.len() == older.len() && b.len() == newer.len() {
            a.copy_from_slice(older);
            b.copy_from_slice(newer);
        }
        let mut f0_hz = 0.0;
        let mut confidence = 0.0;
        let mut voiced = false;
        if valid && rms_db > self.config.silence_db {
            let est = self.detector.estimate(&self.segment);
            confidence = (1.0 - est.aperiodicity).clamp(0.0, 1.0);
            let in_range = est.f0_hz >= self.config.fmin_hz * 0.97 && est.f0_hz <= self.config.fmax_hz * 1.03;
            if est.aperiodicity < self.config.voicing_threshold && in_range && est.f0_hz.is_finite() {
                voiced = true;
                f0_hz = est.f0_hz;
            }
        }
        if voiced {
            self.stats.push(f0_hz, rms_db);
        }
        Frame {
            index: self.next_frame,
            time_s: self.next_frame as f64 * self.config.hop_s,
            f0_hz,
            voiced,
            confidence,
            rms_db,
            valid,
            stats: self.stats.snapshot(),
        }
    }
}

/// Downmixes interleaved samples into `out` (one value per frame, the channel mean); returns the
/// number of frames written, `min(out.len(), interleaved.len() / channels)`. No allocation.
pub fn downmix_into(interleaved: &[f32], channels: usize, out: &mut [f32]) -> usize {
    let channels = channels.max(1);
    let mut n = 0;
    for (o, frame) in out.iter_mut().zip(interleaved.chunks_exact(channels)) {
        *o = frame.iter().sum::<f32>() / channels as f32;
        n += 1;
    }
    n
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
