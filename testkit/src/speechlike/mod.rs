//! Speech-like test voices with exact F0 and voicing truth, and a scorer for pitch tracks.
//!
//! Seeded by the trainer's SplitMix64 (`lipsync::training::SplitMix`), so a voice is the same
//! on every platform: the tests, examples and benches use it as `lipsync_testkit::speechlike`.
//!
//! A voice is rendered glottal cycle by cycle: each cycle's length comes from an F0 contour with
//! jitter, its amplitude from an envelope with shimmer, its shape is a Rosenberg pulse whose
//! open quotient and spectral tilt set the phonation (modal, breathy, creaky with alternating
//! periods). Aspiration noise (breathy voice, /h/) joins the source before a cascade of four
//! time-varying formant resonators; fricatives and stop bursts are band-shaped noise added after
//! it; pauses carry room noise. The truth is per sample: the F0 of the glottal cycle the sample
//! belongs to (`1 / its period`), or 0 where no cycle sounds (or the voicing envelope is below
//! −20 dB of its part's level: the very first and last milliseconds of a ramped onset or offset).
//!
//! Scoring ([`score`]) follows the usual definitions: raw pitch accuracy is the share of truly
//! voiced frames given an F0 within 50 cents (a frame called unvoiced counts as wrong), the gross
//! error rate the share of truly voiced frames given an F0 more than 20 % off, the false-voiced
//! rate the share of truly unvoiced frames called voiced. Frames centred within [`GUARD_S`] of a
//! voicing change of the truth are not scored (their window straddles the change).

use std::f64::consts::PI;

use lipsync::training::SplitMix;

mod score;
mod voices;

pub use score::{score, Score};
pub use voices::{conditions, sentences, speakers, Kind, CONDITIONS, SPEAKERS};

/// Frames centred closer than this to a truth voicing change are not scored, in seconds.
pub const GUARD_S: f64 = 0.010;

/// The trainer's SplitMix64 with the draws a voice needs (uniform, log-uniform, normal).
#[derive(Clone, Debug)]
pub struct SplitMix64(SplitMix);

impl SplitMix64 {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(SplitMix(seed))
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform in [lo, hi).
    pub fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// Standard normal (Box–Muller).
    pub fn gauss(&mut self) -> f64 {
        let u = self.unit().max(1e-300);
        let v = self.unit();
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

/// Vowel (and nasal) formant targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Vowel {
    /// /a/
    A,
    /// /e/
    E,
    /// /i/
    I,
    /// /o/
    O,
    /// /u/
    U,
    /// /æ/
    Ae,
    /// schwa
    Schwa,
    /// a nasal murmur (/m/, /n/): low F1, weak upper formants
    Nasal,
}

const VOWELS: [Vowel; 7] = [
    Vowel::A,
    Vowel::E,
    Vowel::I,
    Vowel::O,
    Vowel::U,
    Vowel::Ae,
    Vowel::Schwa,
];

impl Vowel {
    /// (frequency, bandwidth) of F1–F4 for an adult male; scaled for other speakers.
    fn formants(self) -> [(f64, f64); 4] {
        match self {
            Vowel::A => [(730.0, 90.0), (1090.0, 110.0), (2440.0, 160.0), (3400.0, 250.0)],
            Vowel::E => [(530.0, 70.0), (1840.0, 100.0), (2480.0, 160.0), (3500.0, 250.0)],
            Vowel::I => [(270.0, 60.0), (2290.0, 100.0), (3010.0, 160.0), (3700.0, 250.0)],
            Vowel::O => [(570.0, 80.0), (840.0, 90.0), (2410.0, 160.0), (3400.0, 250.0)],
            Vowel::U => [(300.0, 60.0), (870.0, 90.0), (2240.0, 160.0), (3300.0, 250.0)],
            Vowel::Ae => [(660.0, 90.0), (1720.0, 110.0), (2410.0, 160.0), (3500.0, 250.0)],
            Vowel::Schwa => [(500.0, 80.0), (1500.0, 100.0), (2500.0, 160.0), (3500.0, 250.0)],
            Vowel::Nasal => [(250.0, 80.0), (1100.0, 300.0), (2300.0, 400.0), (3300.0, 400.0)],
        }
    }
}

/// How the glottis vibrates during a voiced part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phonation {
    /// Cycle-to-cycle period perturbation (standard deviation, relative).
    pub jitter: f64,
    /// Cycle-to-cycle amplitude perturbation (standard deviation, relative).
    pub shimmer: f64,
    /// Aspiration noise relative to the pulse amplitude (0 modal, ~1 very breathy).
    pub breath: f64,
    /// Open quotient of the Rosenberg pulse (0.3 pressed/creaky … 0.8 breathy).
    pub open_quotient: f64,
    /// Extra spectral tilt: one-pole low-pass coefficient on the source (0 none).
    pub tilt: f64,
    /// Alternate long/short periods (and loud/soft cycles) by this fraction (creak,
    /// diplophonia); 0 for none.
    pub alternation: f64,
}

impl Phonation {
    /// Modal voice with small, natural perturbation.
    pub const MODAL: Phonation = Phonation {
        jitter: 0.006,
        shimmer: 0.04,
        breath: 0.03,
        open_quotient: 0.55,
        tilt: 0.0,
        alternation: 0.0,
    };
    /// Breathy voice: wide-open pulses, steep tilt, strong aspiration.
    pub const BREATHY: Phonation = Phonation {
        jitter: 0.01,
        shimmer: 0.08,
        breath: 0.7,
        open_quotient: 0.75,
        tilt: 0.6,
        alternation: 0.0,
    };
    /// Creaky voice: pressed short pulses, large irregularity, alternating cycles.
    pub const CREAKY: Phonation = Phonation {
        jitter: 0.04,
        shimmer: 0.2,
        breath: 0.02,
        open_quotient: 0.3,
        tilt: 0.0,
        alternation: 0.06,
    };
    /// Rough modal voice: large jitter and shimmer.
    pub const ROUGH: Phonation = Phonation {
        jitter: 0.025,
        shimmer: 0.15,
        breath: 0.05,
        open_quotient: 0.55,
        tilt: 0.0,
        alternation: 0.0,
    };
}

/// A fricative onset of [`sentences`]: taken when the onset draw is below `below`, with a
/// duration (s) and a level (dB) drawn from these ranges.
struct FricativeOnset {
    below: f64,
    kind: Fricative,
    dur_s: (f64, f64),
    level_db: (f64, f64),
}

const FRICATIVE_ONSETS: [FricativeOnset; 4] = [
    FricativeOnset {
        below: 0.15,
        kind: Fricative::S,
        dur_s: (0.08, 0.16),
        level_db: (-16.0, -8.0),
    },
    FricativeOnset {
        below: 0.23,
        kind: Fricative::Sh,
        dur_s: (0.08, 0.15),
        level_db: (-14.0, -8.0),
    },
    FricativeOnset {
        below: 0.31,
        kind: Fricative::F,
        dur_s: (0.06, 0.12),
        level_db: (-26.0, -18.0),
    },
    FricativeOnset {
        below: 0.41,
        kind: Fricative::H,
        dur_s: (0.05, 0.1),
        level_db: (-22.0, -14.0),
    },
];

/// Fricative and burst noise shapes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fricative {
    /// /s/: a resonance near 5 kHz.
    S,
    /// /ʃ/: a resonance near 2.8 kHz.
    Sh,
    /// /f/, /θ/: weak, flat.
    F,
    /// /h/: aspiration through the vocal tract of the neighbouring vowel.
    H,
    /// A stop burst: broadband, short.
    Burst,
}

/// One stretch of a voice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Part {
    /// A pause: room noise only.
    Pause {
        /// Length in seconds.
        dur_s: f64,
    },
    /// Unvoiced noise at `level_db` relative to the voice's vowel level.
    Noise {
        /// Length in seconds.
        dur_s: f64,
        /// The kind of noise.
        kind: Fricative,
        /// Level relative to the vowel level, dB.
        level_db: f64,
    },
    /// A voiced stretch; consecutive voiced parts voice continuously.
    Voiced {
        /// Length in seconds.
        dur_s: f64,
        /// Formants at the start and the end (interpolated linearly).
        from: Vowel,
        /// Formants at the end.
        to: Vowel,
        /// F0 at the start, Hz (the contour is exponential in between).
        f0_from: f64,
        /// F0 at the end, Hz.
        f0_to: f64,
        /// Level relative to the vowel level, dB.
        level_db: f64,
        /// Raised-cosine amplitude ramp at the start, seconds (0: abrupt).
        ramp_in_s: f64,
        /// Raised-cosine amplitude ramp at the end, seconds.
        ramp_out_s: f64,
        /// Phonation.
        phonation: Phonation,
    },
}

impl Part {
    fn dur_s(&self) -> f64 {
        match *self {
            Part::Pause { dur_s } | Part::Noise { dur_s, .. } | Part::Voiced { dur_s, .. } => dur_s,
        }
    }
}

/// Speaker-wide settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speaker {
    /// Formant frequency scale (1 adult male, ~1.17 female).
    pub formant_scale: f64,
    /// RMS of the voiced samples, dBFS.
    pub vowel_db: f64,
    /// RMS of the room noise, dBFS (everywhere, under the speech too).
    pub room_db: f64,
}

/// A rendered voice with its truth.
#[derive(Clone, Debug)]
pub struct Voice {
    /// What it exercises.
    pub name: &'static str,
    /// Sample rate in Hz.
    pub sample_rate: u32,
    /// Mono samples.
    pub samples: Vec<f32>,
    /// True F0 per sample, 0 where unvoiced.
    pub f0_hz: Vec<f32>,
    /// Times (s) where the truth changes between voiced and unvoiced.
    pub transitions_s: Vec<f64>,
}

impl Voice {
    /// True F0 at `t_s` (0 when unvoiced or outside).
    pub fn f0_at(&self, t_s: f64) -> f32 {
        let i = (t_s * f64::from(self.sample_rate)).round();
        if i < 0.0 {
            return 0.0;
        }
        self.f0_hz.get(i as usize).copied().unwrap_or(0.0)
    }

    /// Whether the frame at `t_s` is scored (not within [`GUARD_S`] of a voicing change).
    pub fn scored(&self, t_s: f64) -> bool {
        let i = self.transitions_s.partition_point(|&b| b < t_s);
        let near = |j: usize| {
            self.transitions_s
                .get(j)
                .is_some_and(|&b| (b - t_s).abs() < GUARD_S)
        };
        !(near(i) || (i > 0 && near(i - 1)))
    }

    /// Length in seconds.
    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 / f64::from(self.sample_rate)
    }
}

/// A two-pole resonator with unity gain at DC scaled by `1 − r` (as in `lipsync::synth`),
/// retunable per sample.
#[derive(Clone, Copy, Debug, Default)]
struct Resonator {
    y1: f64,
    y2: f64,
}

impl Resonator {
    fn process(&mut self, x: f64, freq: f64, bw: f64, rate: f64) -> f64 {
        let r = (-PI * bw / rate).exp();
        let theta = 2.0 * PI * freq.min(0.45 * rate) / rate;
        let y = (1.0 - r) * x + 2.0 * r * theta.cos() * self.y1 - r * r * self.y2;
        self.y2 = self.y1;
        self.y1 = y;
        y
    }
}

/// Rosenberg glottal flow at phase `p` in [0, 1) with open quotient `oq` (opening 70 % of it).
fn rosenberg(p: f64, oq: f64) -> f64 {
    let open = 0.7 * oq;
    let close = 0.3 * oq;
    if p < open {
        0.5 * (1.0 - (PI * p / open).cos())
    } else if p < open + close {
        (0.5 * PI * (p - open) / close).cos()
    } else {
        0.0
    }
}

fn rms(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt()
}

fn db(x: f64) -> f64 {
    10f64.powf(x / 20.0)
}

/// Renders `parts` back to back for `speaker` at `sample_rate`.
pub fn render(name: &'static str, parts: &[Part], speaker: Speaker, sample_rate: u32, seed: u64) -> Voice {
    let rate = f64::from(sample_rate);
    let mut rng = SplitMix64::new(seed);
    // Part boundaries in samples.
    let mut starts = Vec::with_capacity(parts.len() + 1);
    let mut total = 0usize;
    for p in parts {
        starts.push(total);
        total += (p.dur_s() * rate).round() as usize;
    }
    starts.push(total);

    let mut tract_in = vec![0.0f64; total]; // glottal source + aspiration, before the tract
    let mut voiced_mask = vec![false; total];
    let mut truth = vec![0.0f32; total];
    let mut fric = vec![0.0f64; total]; // after the tract, unit level per part (scaled later)
    let mut fric_level = vec![0.0f64; total];
    // Formant targets per sample (male scale; speaker scale applied in the tract).
    let mut formants = vec![Vowel::Schwa.formants(); total];

    // Formants: voiced parts interpolate; other parts hold the nearest voiced part's formants
    // (the next one for onsets, so /h/ is coloured by its vowel).
    let mut last = Vowel::Schwa.formants();
    let mut part_formants = Vec::with_capacity(parts.len());
    for p in parts {
        part_formants.push(match *p {
            Part::Voiced { from, to, .. } => {
                last = to.formants();
                Some((from.formants(), to.formants()))
            }
            _ => None,
        });
    }
    for k in 0..parts.len() {
        let (s, e) = (starts[k], starts[k + 1]);
        let (a, b) = match part_formants[k] {
            Some(ab) => ab,
            None => {
                let next = part_formants[k..].iter().flatten().next().map(|&(f, _)| f);
                let prev = part_formants[..k].iter().flatten().last().map(|&(_, t)| t);
                let f = next.or(prev).unwrap_or(last);
                (f, f)
            }
        };
        let n = (e - s).max(1) as f64;
        for (i, slot) in formants[s..e].iter_mut().enumerate() {
            let u = i as f64 / n;
            for (j, out) in slot.iter_mut().enumerate() {
                out.0 = a[j].0 + (b[j].0 - a[j].0) * u;
                out.1 = a[j].1 + (b[j].1 - a[j].1) * u;
            }
        }
    }

    // No formant jumps between parts (a retuned resonator would ring loudly): a 10 ms glide.
    let a = (-1.0 / (10e-3 * rate)).exp();
    let mut state = formants.first().copied().unwrap_or(last);
    for f in &mut formants {
        for (s, t) in state.iter_mut().zip(f.iter_mut()) {
            s.0 = a * s.0 + (1.0 - a) * t.0;
            s.1 = a * s.1 + (1.0 - a) * t.1;
            *t = *s;
        }
    }

    // Glottal source, cycle by cycle across runs of consecutive voiced parts.
    let mut k = 0;
    let mut cycle_index = 0u64;
    let mut tilt_state = 0.0f64;
    while k < parts.len() {
        let Part::Voiced { .. } = parts[k] else {
            k += 1;
            continue;
        };
        let run_start = k;
        while k < parts.len() && matches!(parts[k], Part::Voiced { .. }) {
            k += 1;
        }
        let (s0, s1) = (starts[run_start], starts[k]);
        let part_at = |i: usize| -> usize {
            let mut j = run_start;
            while j + 1 < k && starts[j + 1] <= i {
                j += 1;
            }
            j
        };
        let mut t = s0 as f64; // cycle start, in samples (fractional)
        let mut prev_flow = 0.0;
        while (t as usize) < s1 {
            let i0 = t as usize;
            let j = part_at(i0);
            let Part::Voiced {
                f0_from,
                f0_to,
                phonation: ph,
                ..
            } = parts[j]
            else {
                break;
            };
            let (ps, pe) = (starts[j], starts[j + 1]);
            let u = ((t - ps as f64) / (pe - ps).max(1) as f64).clamp(0.0, 1.0);
            let f0 = f0_from * (f0_to / f0_from).powf(u);
            let alt = if cycle_index % 2 == 0 { 1.0 } else { -1.0 } * ph.alternation;
            let period_s = (1.0 + ph.jitter * rng.gauss().clamp(-3.0, 3.0) + alt) / f0;
            let period = (period_s * rate).max(2.0);
            let amp = (1.0 + ph.shimmer * rng.gauss().clamp(-3.0, 3.0) - 2.0 * alt).max(0.05);
            let cycle_f0 = (1.0 / period_s) as f32;
            let end = ((t + period).ceil() as usize).min(s1);
            for i in i0..end {
                let jj = if i >= pe { part_at(i) } else { j };
                let Part::Voiced {
                    dur_s: d2,
                    ramp_in_s: ri,
                    ramp_out_s: ro,
                    ..
                } = parts[jj]
                else {
                    break;
                };
                let (ps2, _) = (starts[jj], starts[jj + 1]);
                let tin = (i - ps2) as f64 / rate;
                let tout = d2 - tin;
                let ramp = |x: f64, r: f64| {
                    if r <= 0.0 || x >= r {
                        1.0
                    } else {
                        0.5 * (1.0 - (PI * (x / r).max(0.0)).cos())
                    }
                };
                let env = ramp(tin, ri) * ramp(tout, ro);
                let p = ((i as f64 - t) / period).clamp(0.0, 0.999_999);
                let flow = rosenberg(p, ph.open_quotient) * amp * env;
                let mut x = flow - prev_flow; // lip radiation
                prev_flow = flow;
                x = (1.0 - ph.tilt) * x + ph.tilt * tilt_state;
                tilt_state = x;
                // Aspiration: noise gated by the flow (pulsed), scaled to the pulse derivative.
                let asp = ph.breath * rng.gauss() * 0.12 * amp * env * (0.3 + rosenberg(p, ph.open_quotient));
                tract_in[i] += x + asp * 0.25;
                if env >= 0.1 {
                    voiced_mask[i] = true;
                    truth[i] = cycle_f0;
                }
            }
            t += period;
            cycle_index += 1;
        }
    }

    // Fricatives, /h/ and bursts.
    let mut shape = [Resonator::default(); 2];
    for (k, p) in parts.iter().enumerate() {
        let Part::Noise { kind, level_db, .. } = *p else {
            continue;
        };
        let (s, e) = (starts[k], starts[k + 1]);
        let n = e - s;
        let mut buf = vec![0.0f64; n];
        for (i, b) in buf.iter_mut().enumerate() {
            let w = rng.gauss();
            // A short raised-cosine ramp (5 ms) at each end, so noise does not click.
            let edge = (5e-3 * rate).max(1.0);
            let g = ((i as f64 + 0.5) / edge).min((n - i) as f64 / edge).min(1.0);
            *b = g * match kind {
                Fricative::S => shape[0].process(w, 5000.0, 1500.0, rate) + 0.1 * w,
                Fricative::Sh => shape[1].process(w, 2800.0, 900.0, rate) + 0.1 * w,
                Fricative::F | Fricative::Burst | Fricative::H => w,
            };
        }
        let r = rms(&buf).max(1e-12);
        if kind == Fricative::H {
            // Through the tract, like aspiration; levelled after the tract below.
            for (i, b) in buf.iter().enumerate() {
                tract_in[s + i] += b / r * 0.05;
            }
        } else {
            for (i, b) in buf.iter().enumerate() {
                fric[s + i] = b / r;
                fric_level[s + i] = db(level_db);
            }
        }
    }

    // The vocal tract: four resonators, formants scaled for the speaker.
    let mut tract = [Resonator::default(); 4];
    let mut out = vec![0.0f64; total];
    for (i, (o, &x)) in out.iter_mut().zip(&tract_in).enumerate() {
        let mut y = x;
        for (r, &(f, b)) in tract.iter_mut().zip(&formants[i]) {
            y = r.process(y, f * speaker.formant_scale, b * speaker.formant_scale, rate) * 4.0;
        }
        *o = y;
    }
    // Levels. Each voiced part is scaled to its own level (its voiced samples' RMS), each /h/
    // part likewise; pauses and fricatives keep the gain of the voiced part before them (the
    // tract's ringing), and the gain is smoothed over about 5 ms so that no step clicks.
    let mut gain = vec![f64::NAN; total];
    for (k, p) in parts.iter().enumerate() {
        let (s, e) = (starts[k], starts[k + 1]);
        let target = match *p {
            Part::Voiced { level_db, .. } => {
                let v: Vec<f64> = (s..e).filter(|&i| voiced_mask[i]).map(|i| out[i]).collect();
                Some((db(speaker.vowel_db + level_db), rms(&v)))
            }
            Part::Noise {
                kind: Fricative::H,
                level_db,
                ..
            } => Some((db(speaker.vowel_db + level_db), rms(&out[s..e]))),
            _ => None,
        };
        if let Some((target, r)) = target {
            if r > 0.0 {
                gain[s..e].fill(target / r);
            }
        }
    }
    let mut held = gain.iter().copied().find(|g| !g.is_nan()).unwrap_or(1.0);
    for g in &mut gain {
        if g.is_nan() {
            *g = held;
        } else {
            held = *g;
        }
    }
    let a = (-1.0 / (2.5e-3 * rate)).exp();
    for pass in 0..2 {
        let mut state = if pass == 0 {
            gain[0]
        } else {
            gain[total.saturating_sub(1)]
        };
        let mut smooth = |g: &mut f64| {
            state = a * state + (1.0 - a) * *g;
            *g = state;
        };
        if pass == 0 {
            gain.iter_mut().for_each(&mut smooth);
        } else {
            gain.iter_mut().rev().for_each(&mut smooth);
        }
    }
    let room_scale = db(speaker.room_db);
    let mut room_lp = 0.0f64;
    let samples: Vec<f32> = (0..total)
        .map(|i| {
            // Room noise: white noise through a gentle one-pole low-pass (unit RMS, then scaled).
            let w = rng.gauss();
            room_lp = 0.7 * room_lp + 0.3 * w;
            let room = room_lp * room_scale * 2.38;
            let f = fric[i] * fric_level[i] * db(speaker.vowel_db);
            (out[i] * gain[i] + f + room) as f32
        })
        .collect();

    let mut transitions = Vec::new();
    for i in 1..total {
        if (truth[i] > 0.0) != (truth[i - 1] > 0.0) {
            transitions.push(i as f64 / rate);
        }
    }
    Voice {
        name,
        sample_rate,
        samples,
        f0_hz: truth,
        transitions_s: transitions,
    }
}
