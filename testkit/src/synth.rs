//! Test signals with known F0 and a scorer for pitch tracks: for tests, benchmarks and
//! calibration. Allocating; not for the audio thread.
//!
//! A voiced segment is a Rosenberg glottal pulse train (differentiated, as radiated from the
//! lips) through three formant resonators, with any F0 contour (steady, exponential glide,
//! vibrato) at a set RMS level. Unvoiced segments are white-noise bursts or silence.

/// Vowel formants (F1–F3, Hz) for the synthetic voice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Vowel {
    /// /a/: 730, 1090, 2440 Hz.
    A,
    /// /i/: 270, 2290, 3010 Hz.
    I,
    /// /u/: 300, 870, 2240 Hz.
    U,
}

impl Vowel {
    fn formants(self) -> [(f32, f32); 3] {
        match self {
            Vowel::A => [(730.0, 80.0), (1090.0, 90.0), (2440.0, 120.0)],
            Vowel::I => [(270.0, 60.0), (2290.0, 100.0), (3010.0, 120.0)],
            Vowel::U => [(300.0, 60.0), (870.0, 90.0), (2240.0, 120.0)],
        }
    }
}

/// One piece of a test signal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    /// A voiced vowel whose F0 moves exponentially from `f0_start_hz` to `f0_end_hz`, with
    /// optional sinusoidal vibrato, at `level_db` dBFS RMS.
    Voiced {
        /// Length in seconds.
        dur_s: f32,
        /// F0 at the start (Hz).
        f0_start_hz: f32,
        /// F0 at the end (Hz).
        f0_end_hz: f32,
        /// Vibrato depth in cents (0 for none).
        vibrato_cents: f32,
        /// Vibrato rate in Hz.
        vibrato_hz: f32,
        /// Formant set.
        vowel: Vowel,
        /// RMS level in dBFS.
        level_db: f32,
    },
    /// White noise at `level_db` dBFS RMS (a fricative or breath: unvoiced).
    Noise {
        /// Length in seconds.
        dur_s: f32,
        /// RMS level in dBFS.
        level_db: f32,
    },
    /// Digital silence.
    Silence {
        /// Length in seconds.
        dur_s: f32,
    },
}

impl Segment {
    /// A steady vowel.
    pub fn vowel(dur_s: f32, f0_hz: f32, vowel: Vowel, level_db: f32) -> Segment {
        Segment::Voiced {
            dur_s,
            f0_start_hz: f0_hz,
            f0_end_hz: f0_hz,
            vibrato_cents: 0.0,
            vibrato_hz: 0.0,
            vowel,
            level_db,
        }
    }

    /// An exponential glide.
    pub fn glide(dur_s: f32, from_hz: f32, to_hz: f32, vowel: Vowel) -> Segment {
        Segment::Voiced {
            dur_s,
            f0_start_hz: from_hz,
            f0_end_hz: to_hz,
            vibrato_cents: 0.0,
            vibrato_hz: 0.0,
            vowel,
            level_db: -20.0,
        }
    }

    fn dur_s(&self) -> f32 {
        match *self {
            Segment::Voiced { dur_s, .. } | Segment::Noise { dur_s, .. } | Segment::Silence { dur_s } => {
                dur_s
            }
        }
    }
}

/// A rendered signal with its per-sample ground truth.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// Sample rate in Hz.
    pub sample_rate: u32,
    /// Mono samples.
    pub samples: Vec<f32>,
    /// True F0 per sample (0 where unvoiced).
    pub f0_hz: Vec<f32>,
    /// Segment boundaries in seconds (where voicing may change).
    pub boundaries_s: Vec<f64>,
}

impl Rendered {
    /// True F0 at time `t` (0 when unvoiced or outside the signal).
    pub fn f0_at(&self, t_s: f64) -> f32 {
        let i = (t_s * f64::from(self.sample_rate)).round();
        if i < 0.0 {
            return 0.0;
        }
        self.f0_hz.get(i as usize).copied().unwrap_or(0.0)
    }

    /// Distance from `t` to the nearest segment boundary, in seconds.
    pub fn boundary_distance_s(&self, t_s: f64) -> f64 {
        self.boundaries_s
            .iter()
            .map(|b| (b - t_s).abs())
            .fold(f64::INFINITY, f64::min)
    }
}

struct Resonator {
    a1: f32,
    a2: f32,
    gain: f32,
    y1: f32,
    y2: f32,
}

impl Resonator {
    fn new(rate: f32, freq: f32, bandwidth: f32) -> Self {
        let r = (-std::f32::consts::PI * bandwidth / rate).exp();
        let theta = 2.0 * std::f32::consts::PI * freq / rate;
        Self {
            a1: 2.0 * r * theta.cos(),
            a2: -r * r,
            gain: 1.0 - r,
            y1: 0.0,
            y2: 0.0,
        }
    }

    fn process(&mut self, x: f32) -> f32 {
        let y = self.gain * x + self.a1 * self.y1 + self.a2 * self.y2;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }
}

/// Rosenberg glottal flow at phase `p` in [0, 1): 40 % opening, 16 % closing.
fn rosenberg(p: f32) -> f32 {
    const OPEN: f32 = 0.40;
    const CLOSE: f32 = 0.16;
    if p < OPEN {
        0.5 * (1.0 - (std::f32::consts::PI * p / OPEN).cos())
    } else if p < OPEN + CLOSE {
        (std::f32::consts::FRAC_PI_2 * (p - OPEN) / CLOSE).cos()
    } else {
        0.0
    }
}

/// A small deterministic PRNG (xorshift32) for noise.
struct Noise(u32);

impl Noise {
    fn next(&mut self) -> f32 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.0 = x;
        (x as f32 / u32::MAX as f32) * 2.0 - 1.0
    }
}

fn scale_to_rms(buf: &mut [f32], level_db: f32) {
    let n = buf.len().max(1) as f64;
    let rms = (buf.iter().map(|&x| f64::from(x) * f64::from(x)).sum::<f64>() / n).sqrt();
    if rms > 0.0 {
        let gain = (10f64.powf(f64::from(level_db) / 20.0) / rms) as f32;
        buf.iter_mut().for_each(|x| *x *= gain);
    }
}

/// Renders `segments` back to back at `sample_rate`; `seed` drives the noise.
pub fn render(segments: &[Segment], sample_rate: u32, seed: u32) -> Rendered {
    let rate = sample_rate as f32;
    let mut samples = Vec::new();
    let mut truth = Vec::new();
    let mut boundaries = Vec::new();
    let mut noise = Noise(seed.max(1));
    for seg in segments {
        boundaries.push(samples.len() as f64 / f64::from(sample_rate));
        let n = (seg.dur_s() * rate).round() as usize;
        let mut buf = vec![0.0f32; n];
        match *seg {
            Segment::Voiced {
                f0_start_hz,
                f0_end_hz,
                vibrato_cents,
                vibrato_hz,
                vowel,
                level_db,
                ..
            } => {
                let mut res: Vec<Resonator> = vowel
                    .formants()
                    .iter()
                    .map(|&(f, b)| Resonator::new(rate, f, b))
                    .collect();
                let mut phase = 0.0f32;
                let mut prev = 0.0f32;
                let ratio = (f0_end_hz / f0_start_hz).ln();
                for (i, out) in buf.iter_mut().enumerate() {
                    let frac = i as f32 / n.max(1) as f32;
                    let t = i as f32 / rate;
                    let vib = vibrato_cents / 1200.0 * (2.0 * std::f32::consts::PI * vibrato_hz * t).sin();
                    let f0 = f0_start_hz * (ratio * frac).exp() * vib.exp2();
                    truth.push(f0);
                    let flow = rosenberg(phase);
                    let mut x = flow - prev; // lip radiation: a first difference
                    prev = flow;
                    for r in &mut res {
                        x = r.process(x);
                    }
                    *out = x;
                    phase += f0 / rate;
                    if phase >= 1.0 {
                        phase -= 1.0;
                    }
                }
                scale_to_rms(&mut buf, level_db);
            }
            Segment::Noise { level_db, .. } => {
                buf.iter_mut().for_each(|x| *x = noise.next());
                scale_to_rms(&mut buf, level_db);
                truth.extend(std::iter::repeat_n(0.0, n));
            }
            Segment::Silence { .. } => truth.extend(std::iter::repeat_n(0.0, n)),
        }
        samples.extend_from_slice(&buf);
    }
    boundaries.push(samples.len() as f64 / f64::from(sample_rate));
    Rendered {
        sample_rate,
        samples,
        f0_hz: truth,
        boundaries_s: boundaries,
    }
}

/// Accuracy of a pitch track against the truth.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PitchScore {
    /// Truly voiced frames scored (away from segment boundaries).
    pub voiced_frames: usize,
    /// Truly unvoiced frames scored.
    pub unvoiced_frames: usize,
    /// Share of truly voiced frames reported voiced and within 50 cents.
    pub within_50_cents: f64,
    /// Share of truly voiced frames reported voiced but more than 20 % off (gross errors).
    pub gross_errors: f64,
    /// Share of truly voiced frames reported unvoiced.
    pub voiced_missed: f64,
    /// Share of truly unvoiced frames reported voiced.
    pub unvoiced_as_voiced: f64,
    /// Median absolute error in cents over voiced frames reported voiced.
    pub median_abs_cents: f64,
}

/// Scores `(time_s, f0_hz or 0)` estimates against `truth`, skipping frames within `guard_s`
/// of a segment boundary (their windows straddle two segments).
pub fn score(estimates: &[(f64, f32)], truth: &Rendered, guard_s: f64) -> PitchScore {
    let mut s = PitchScore::default();
    let (mut ok, mut gross, mut missed, mut false_voiced) = (0usize, 0usize, 0usize, 0usize);
    let mut cents = Vec::new();
    for &(t, f0) in estimates {
        if truth.boundary_distance_s(t) < guard_s {
            continue;
        }
        let true_f0 = truth.f0_at(t);
        if true_f0 > 0.0 {
            s.voiced_frames += 1;
            if f0 <= 0.0 {
                missed += 1;
                continue;
            }
            let c = 1200.0 * f64::from(f0 / true_f0).log2();
            cents.push(c.abs());
            if c.abs() <= 50.0 {
                ok += 1;
            }
            if (f64::from(f0) / f64::from(true_f0) - 1.0).abs() > 0.2 {
                gross += 1;
            }
        } else {
            s.unvoiced_frames += 1;
            if f0 > 0.0 {
                false_voiced += 1;
            }
        }
    }
    let v = s.voiced_frames.max(1) as f64;
    s.within_50_cents = ok as f64 / v;
    s.gross_errors = gross as f64 / v;
    s.voiced_missed = missed as f64 / v;
    s.unvoiced_as_voiced = false_voiced as f64 / s.unvoiced_frames.max(1) as f64;
    cents.sort_by(f64::total_cmp);
    s.median_abs_cents = cents.get(cents.len() / 2).copied().unwrap_or(0.0);
    s
}

/// The accuracy battery used by the tests and the benchmark: steady vowels from 60 to 400 Hz,
/// glides 60→400→60 Hz, vibrato, level changes from −6 to −45 dBFS, noise bursts and silence.
pub fn accuracy_battery() -> Vec<Segment> {
    let mut segs = Vec::new();
    let vowels = [Vowel::A, Vowel::I, Vowel::U];
    for (i, f0) in [60.0, 80.0, 100.0, 120.0, 150.0, 200.0, 250.0, 300.0, 350.0, 400.0]
        .into_iter()
        .enumerate()
    {
        segs.push(Segment::vowel(0.4, f0, vowels[i % 3], -20.0));
        segs.push(if i % 2 == 0 {
            Segment::Noise {
                dur_s: 0.15,
                level_db: -30.0,
            }
        } else {
            Segment::Silence { dur_s: 0.15 }
        });
    }
    segs.push(Segment::glide(1.5, 60.0, 400.0, Vowel::A));
    segs.push(Segment::glide(1.5, 400.0, 60.0, Vowel::A));
    segs.push(Segment::Silence { dur_s: 0.2 });
    for (f0, vowel) in [(110.0, Vowel::A), (220.0, Vowel::I), (330.0, Vowel::U)] {
        segs.push(Segment::Voiced {
            dur_s: 1.0,
            f0_start_hz: f0,
            f0_end_hz: f0,
            vibrato_cents: 100.0,
            vibrato_hz: 5.5,
            vowel,
            level_db: -18.0,
        });
        segs.push(Segment::Noise {
            dur_s: 0.2,
            level_db: -35.0,
        });
    }
    for level in [-6.0, -20.0, -35.0, -45.0] {
        segs.push(Segment::vowel(0.5, 140.0, Vowel::A, level));
        segs.push(Segment::vowel(0.5, 240.0, Vowel::I, level));
    }
    segs.push(Segment::Silence { dur_s: 0.3 });
    segs
}
