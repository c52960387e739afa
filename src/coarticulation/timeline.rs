//! Units (timed phonemes with their expressive weight) → viseme instances → weights at any time.

use crate::phoneme::{Phone, Stress};
use crate::rig::SOURCE_COUNT;
use crate::viseme::{visemes_for, Viseme, VisemeSplit};

use super::config::{CoarticulationConfig, CurveShape, FastSpeech};

/// What a unit articulates: a phoneme, or a viseme given directly (Polly viseme marks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Articulation {
    /// A parsed phoneme.
    Phone(Phone),
    /// A viseme from a source that gives visemes.
    Viseme(Viseme),
}

impl Articulation {
    /// A compact, deterministic code (bit 0 set for a viseme), for the session's phoneme store;
    /// [`Articulation::from_code`] inverts it.
    pub(crate) fn code(&self) -> u32 {
        match self {
            Articulation::Phone(p) => p.code() << 1,
            Articulation::Viseme(v) => ((v.index() as u32) << 1) | 1,
        }
    }

    /// The articulation of an [`Articulation::code`].
    pub(crate) fn from_code(code: u32) -> Option<Articulation> {
        if code & 1 == 1 {
            Viseme::ALL
                .get((code >> 1) as usize)
                .copied()
                .map(Articulation::Viseme)
        } else {
            Phone::from_code(code >> 1).map(Articulation::Phone)
        }
    }
}

/// One timed phoneme (or viseme) with its expressive peak weight (Eq. 1–2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// What is articulated.
    pub what: Articulation,
    /// Start on the audio clock, seconds.
    pub start_s: f64,
    /// End, seconds (> start).
    pub end_s: f64,
    /// Peak weight, 0–1.
    pub weight: f32,
    /// The curve may not rise before this time (a phoneme that arrived late starts from where
    /// the mouth is, without a jump); `f64::NEG_INFINITY` when it arrived in time.
    pub not_before_s: f64,
}

impl Unit {
    /// A unit that arrived in time.
    pub fn new(what: Articulation, start_s: f64, end_s: f64, weight: f32) -> Unit {
        Unit {
            what,
            start_s,
            end_s,
            weight,
            not_before_s: f64::NEG_INFINITY,
        }
    }

    /// Whether this unit is a pause.
    pub fn is_pause(&self) -> bool {
        self.is_silence()
    }

    fn is_vowel(&self) -> bool {
        match self.what {
            Articulation::Phone(p) => p.is_vowel(),
            Articulation::Viseme(v) => v.is_vowel(),
        }
    }

    fn is_silence(&self) -> bool {
        match self.what {
            Articulation::Phone(p) => p.is_silence(),
            Articulation::Viseme(v) => v == Viseme::Rest,
        }
    }

    fn stress(&self) -> Stress {
        match self.what {
            Articulation::Phone(p) => p.stress(),
            Articulation::Viseme(_) => Stress::Unmarked,
        }
    }

    fn is_h_or_t(&self) -> bool {
        match self.what {
            Articulation::Phone(p) => p.is_h() || p.is_t(),
            Articulation::Viseme(_) => false,
        }
    }

    fn split(&self) -> VisemeSplit {
        match self.what {
            Articulation::Phone(p) => visemes_for(&p),
            Articulation::Viseme(v) => VisemeSplit::single(v),
        }
    }
}

/// One viseme's curve: zero at `start`, rising to `peak` at `hold_start`, held until `apex`,
/// falling to zero at `end`. Most instances have no hold (`hold_start == apex`); bilabial and
/// labiodental closures hold from the phoneme's start to its apex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// The viseme.
    pub viseme: Viseme,
    /// Curve start (phoneme start − onset).
    pub start_s: f64,
    /// End of the rise.
    pub hold_start_s: f64,
    /// Apex: start + 75 % of the phoneme's duration.
    pub apex_s: f64,
    /// Curve end (phoneme end + offset).
    pub end_s: f64,
    /// Peak weight.
    pub peak: f32,
    /// A bilabial or labiodental constraint: it suppresses other lip shapes while held.
    pub closure: bool,
    /// The phoneme's own interval.
    pub phone_start_s: f64,
    /// The phoneme's own end.
    pub phone_end_s: f64,
    /// Whether this instance was the phoneme's vowel (for the influence coefficients).
    pub vowel: bool,
}

impl Instance {
    /// The curve's value at `t` (0 outside `[start, end]`).
    pub fn weight_at(&self, t: f64, shape: CurveShape) -> f32 {
        if !(t > self.start_s && t < self.end_s) {
            return 0.0;
        }
        let ease = |x: f64| -> f64 {
            let x = x.clamp(0.0, 1.0);
            match shape {
                CurveShape::Paper => x * x,
                CurveShape::Smooth => x * x * (3.0 - 2.0 * x),
            }
        };
        let unit = if t < self.hold_start_s {
            ease((t - self.start_s) / (self.hold_start_s - self.start_s))
        } else if t <= self.apex_s {
            1.0
        } else {
            // Eq. 3's ease-out b(2 − b) read from the apex down: 1 − b(2 − b) = (1 − b)².
            let b = ((t - self.apex_s) / (self.end_s - self.apex_s)).clamp(0.0, 1.0);
            match shape {
                CurveShape::Paper => 1.0 - b * (2.0 - b),
                CurveShape::Smooth => 1.0 - b * b * (3.0 - 2.0 * b),
            }
        };
        (unit * f64::from(self.peak)) as f32
    }
}

/// The shortest rise or fall of any curve.
const MIN_RAMP_S: f64 = 0.06;

/// The shortest rise a late phoneme gets.
const LATE_RISE_S: f64 = 0.04;

/// How shut a closure instance holds the lips at `t`: 1 over its held part, ramping over
/// `MIN_RAMP_S` either side.
fn closure_level(inst: &Instance, t: f64) -> f32 {
    const RAMP_S: f64 = MIN_RAMP_S;
    let level = if t < inst.hold_start_s {
        1.0 - (inst.hold_start_s - t) / RAMP_S
    } else if t <= inst.apex_s {
        1.0
    } else {
        1.0 - (t - inst.apex_s) / RAMP_S
    };
    level.clamp(0.0, 1.0) as f32
}

/// Jaw opening of each viseme for the JALI-style `jaw` channel (0 closed – 1 wide).
const JAW: [f32; Viseme::COUNT] = [
    0.0,  // Rest
    1.0,  // AAA
    0.8,  // AHH
    0.55, // EHH
    0.3,  // IEE
    0.6,  // OHH
    0.3,  // UUU
    0.4,  // Schwa
    0.0,  // MMM
    0.1,  // FFF
    0.2,  // TH
    0.2,  // TTT
    0.1,  // SSS
    0.15, // SSH
    0.25, // GK
    0.25, // L
    0.2,  // N
    0.25, // RRR
];

/// Lip articulation of each viseme for the JALI-style `lip` channel (rounding, closure, contact).
const LIP: [f32; Viseme::COUNT] = [
    0.0, // Rest
    0.3, // AAA
    0.2, // AHH
    0.3, // EHH
    0.6, // IEE (spread)
    0.8, // OHH
    1.0, // UUU
    0.1, // Schwa
    1.0, // MMM
    0.9, // FFF
    0.3, // TH
    0.1, // TTT
    0.5, // SSS
    0.9, // SSH
    0.0, // GK
    0.0, // L
    0.0, // N
    0.6, // RRR
];

/// The scheduled viseme instances of an utterance, sorted by start, and the rules that apply
/// when sampling. `sample` is O(active instances) and never allocates.
#[derive(Debug)]
pub struct Timeline {
    config: CoarticulationConfig,
    instances: Vec<Instance>,
    max_span_s: f64,
    /// Decays of visemes cut off by a barge-in, kept across rebuilds.
    releases: Vec<Instance>,
    scratch: Scratch,
}

impl Clone for Timeline {
    /// Clones with the same capacities (a derived clone would shrink them to the lengths, and
    /// the copy would then allocate when it is refilled).
    fn clone(&self) -> Self {
        let mut t = Timeline::with_capacity(&self.config, self.scratch.units.capacity());
        t.copy_from(self);
        t.releases.extend_from_slice(&self.releases);
        t
    }
}

/// Buffers reused by [`Timeline::rebuild`], so that rescheduling allocates nothing once they
/// have grown to the largest utterance seen (or the capacity given up front).
#[derive(Clone, Debug, Default)]
struct Scratch {
    units: Vec<Unit>,
    speech: Vec<(f64, f64, f64)>,
    rates: Vec<f32>,
    parts: Vec<Part>,
}

#[derive(Clone, Copy, Debug)]
struct Part {
    viseme: Viseme,
    start: f64,
    end: f64,
    weight: f32,
    vowel: bool,
    closure: bool,
    fast: bool,
    not_before: f64,
}

/// Windows of up to this many phonemes are summed one by one (bit-identical to a plain fold);
/// larger ones (only overlapping phonemes make them) from prefix sums, so a pile of N
/// overlapping phonemes costs O(N log N), not O(N²).
const RATE_FOLD_MAX: usize = 64;

/// Phonemes per second of speech around each unit (silence excluded), into `rates`: the
/// speech units whose midpoints lie within `window_s` around the unit's midpoint, over their
/// total duration. `speech` holds (midpoint, duration, running total of durations). O(N log N)
/// for any overlap; no allocation within the capacities.
fn speech_rates(units: &[Unit], window_s: f64, speech: &mut Vec<(f64, f64, f64)>, rates: &mut Vec<f32>) {
    speech.clear();
    speech.extend(
        units
            .iter()
            .filter(|u| !u.is_silence())
            .map(|u| (0.5 * (u.start_s + u.end_s), u.end_s - u.start_s, 0.0)),
    );
    // By midpoint (already so unless phonemes overlap), so each window is one run.
    speech.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut total = 0.0f64;
    for s in speech.iter_mut() {
        total += s.1;
        s.2 = total;
    }
    let total_before = |i: usize| i.checked_sub(1).and_then(|j| speech.get(j)).map_or(0.0, |s| s.2);
    rates.clear();
    rates.extend(units.iter().map(|u| {
        let mid = 0.5 * (u.start_s + u.end_s);
        let (lo, hi) = (mid - 0.5 * window_s, mid + 0.5 * window_s);
        let first = speech.partition_point(|s| s.0 < lo);
        let end = first + speech[first..].partition_point(|s| s.0 <= hi);
        let count = end - first;
        let dur = if count <= RATE_FOLD_MAX {
            speech[first..end].iter().fold(0.0f64, |d, s| d + s.1)
        } else {
            total_before(end) - total_before(first)
        };
        if dur > 0.0 {
            (count as f64 / dur) as f32
        } else {
            0.0
        }
    }));
}

impl Timeline {
    /// Schedules `units` (any order; sorted here). Units with non-finite times or
    /// `end ≤ start` are skipped. Allocating convenience for [`Timeline::with_capacity`] +
    /// [`Timeline::rebuild`].
    pub fn build(units: &[Unit], config: &CoarticulationConfig) -> Timeline {
        let mut t = Timeline::with_capacity(config, units.len());
        t.rebuild(units);
        t
    }

    /// An empty timeline with room for `max_units` phonemes: [`Timeline::rebuild`] with at
    /// most that many units allocates nothing.
    pub fn with_capacity(config: &CoarticulationConfig, max_units: usize) -> Timeline {
        // A unit yields at most three viseme parts (triphthongs), each with one lip carry-over.
        let parts = max_units * 3;
        Timeline {
            config: *config,
            instances: Vec::with_capacity(parts * 2 + Viseme::COUNT),
            max_span_s: 0.0,
            releases: Vec::with_capacity(Viseme::COUNT),
            scratch: Scratch {
                units: Vec::with_capacity(max_units),
                speech: Vec::with_capacity(max_units),
                rates: Vec::with_capacity(max_units),
                parts: Vec::with_capacity(parts),
            },
        }
    }

    /// Copies `other`'s schedule (not its scratch buffers) for sampling elsewhere, e.g. a
    /// worker thread's hand-off. Allocates nothing while `other` fits this timeline's capacity.
    pub fn copy_from(&mut self, other: &Timeline) {
        self.config = other.config;
        self.instances.clear();
        self.instances.extend_from_slice(&other.instances);
        self.max_span_s = other.max_span_s;
    }

    /// The configuration in use.
    pub fn config(&self) -> &CoarticulationConfig {
        &self.config
    }

    /// Reschedules from `units` (any order), keeping the barge-in releases. Allocates nothing
    /// while `units.len()` is within the capacity given at creation.
    pub fn rebuild(&mut self, units: &[Unit]) {
        let config = self.config;
        let rules = config.rules;
        let Scratch {
            units: sorted,
            speech,
            rates,
            parts,
        } = &mut self.scratch;
        sorted.clear();
        sorted.extend(
            units
                .iter()
                .copied()
                .filter(|u| u.start_s.is_finite() && u.end_s.is_finite() && u.end_s > u.start_s),
        );
        // In place (no allocation); ties broken by end so any arrival order gives one result.
        sorted.sort_unstable_by(|a, b| a.start_s.total_cmp(&b.start_s).then(a.end_s.total_cmp(&b.end_s)));
        speech_rates(sorted, f64::from(config.rate_window_s), speech, rates);

        // 1. Units → viseme parts, with the fast-speech reductions and weight rules.
        parts.clear();
        for (u, &rate) in sorted.iter().zip(rates.iter()) {
            if u.is_silence() {
                continue;
            }
            let dur = u.end_s - u.start_s;
            let short = dur < f64::from(config.reduction_threshold_s);
            if rules.fast_speech_reduction && short && u.is_h_or_t() {
                continue;
            }
            let is_fast = match config.fast_speech {
                FastSpeech::Always => true,
                FastSpeech::Never => false,
                FastSpeech::Auto => rate > config.fast_rate,
            };
            let vowel = u.is_vowel();
            let mut weight = u.weight.clamp(0.0, 1.0);
            if rules.stressed_vowels && vowel {
                let gain = match u.stress() {
                    Stress::Primary => config.stress_gain,
                    Stress::Secondary => 1.0 + 0.5 * (config.stress_gain - 1.0),
                    _ => 1.0,
                };
                weight = (weight * gain).min(1.0);
            }
            let split = if rules.fast_speech_reduction && short && vowel {
                VisemeSplit::single(Viseme::Schwa)
            } else {
                u.split()
            };
            for (viseme, start, end) in split.spans(u.start_s, u.end_s) {
                let closure = (rules.bilabial_closure && viseme == Viseme::Mmm)
                    || (rules.labiodental_contact && viseme == Viseme::Fff);
                let part = Part {
                    viseme,
                    start,
                    end,
                    weight: if closure { 1.0 } else { weight },
                    vowel,
                    closure,
                    fast: is_fast,
                    not_before: u.not_before_s,
                };
                // 2. Habit: neighbouring duplicates merge into one long viseme.
                if rules.merge_duplicates {
                    if let Some(last) = parts.last_mut() {
                        if last.viseme == viseme && start - last.end < f64::from(config.pause_min_s) {
                            last.end = last.end.max(end);
                            last.weight = last.weight.max(part.weight);
                            // The merged curve rises where the first part does, so a later
                            // part's arrival does not hold it back; of exact twins, the one
                            // known first shows (a late twin changes nothing).
                            if part.start <= last.start {
                                last.not_before = last.not_before.min(part.not_before);
                            }
                            continue;
                        }
                    }
                }
                parts.push(part);
            }
        }

        self.instances.clear();
        let instances = &mut self.instances;
        // 3. Timing: onset/offset, scaled by the influence coefficients in fast speech, cut
        //    short in pauses so the mouth relaxes.
        for i in 0..parts.len() {
            let p = &parts[i];
            let first_new = instances.len();
            let prev = i.checked_sub(1).and_then(|j| parts.get(j));
            let next = parts.get(i + 1);
            let lip_heavy = p.viseme.is_lip_heavy();
            let mut onset = f64::from(if lip_heavy {
                config.lip_heavy_onset_s
            } else {
                config.onset_s
            });
            let mut offset = f64::from(if lip_heavy {
                config.lip_heavy_offset_s
            } else {
                config.offset_s
            });
            if p.fast {
                if let Some(q) = prev {
                    onset *= f64::from(config.influence.between(q.vowel, p.vowel));
                }
                if let Some(q) = next {
                    offset *= f64::from(config.influence.between(p.vowel, q.vowel));
                }
            }
            if rules.pause_relax {
                let pause = f64::from(config.pause_min_s);
                if let Some(q) = prev {
                    let gap = p.start - q.end;
                    if gap >= pause {
                        onset = onset.min(0.5 * gap);
                    }
                }
                if let Some(q) = next {
                    let gap = q.start - p.end;
                    if gap >= pause {
                        offset = offset.min(0.5 * gap);
                    }
                }
            }
            let dur = p.end - p.start;
            let apex = p.start + f64::from(config.apex_fraction) * dur;
            let start = p.start - onset;
            // Closures hold the lips shut over the whole phoneme, until the release at its end.
            let (hold_start, apex) = if p.closure { (p.start, p.end) } else { (apex, apex) };
            // However fast the speech, no curve rises or falls in less than MIN_RAMP_S: a
            // shorter ramp pops at 60 fps.
            instances.push(Instance {
                viseme: p.viseme,
                start_s: start.min(hold_start - MIN_RAMP_S),
                hold_start_s: hold_start,
                apex_s: apex,
                closure: p.closure,
                end_s: (p.end + offset).max(apex + MIN_RAMP_S),
                peak: p.weight,
                phone_start_s: p.start,
                phone_end_s: p.end,
                vowel: p.vowel,
            });

            // Habit: a tongue-only viseme keeps the lip shape of the vowel beside it, preferring
            // the one it runs into (anticipatory coarticulation). The carried shape holds over
            // the tongue-only phoneme and hands over to the vowel's own curve.
            if rules.tongue_only_neighbours && p.viseme.is_tongue_only() {
                let adjacent = |q: &&Part| (q.start - p.end).abs() < 0.02 || (p.start - q.end).abs() < 0.02;
                let lip_vowel = |q: &&Part| q.vowel && !q.viseme.is_tongue_only() && adjacent(q);
                let carried = next
                    .filter(lip_vowel)
                    .map(|q| (q, true))
                    .or_else(|| prev.filter(lip_vowel).map(|q| (q, false)));
                if let Some((q, ahead)) = carried {
                    let q_apex = q.start + f64::from(config.apex_fraction) * (q.end - q.start);
                    let end = if ahead {
                        q_apex.max(p.end + MIN_RAMP_S)
                    } else {
                        p.end + offset.max(MIN_RAMP_S)
                    };
                    instances.push(Instance {
                        viseme: q.viseme,
                        start_s: start.min(p.start - MIN_RAMP_S),
                        hold_start_s: p.start,
                        apex_s: p.end,
                        end_s: end,
                        peak: q.weight * config.tongue_only_lip_share,
                        closure: false,
                        phone_start_s: p.start,
                        phone_end_s: p.end,
                        vowel: q.vowel,
                    });
                }
            }
            // A late phoneme rises from where the mouth is when it arrives, never before.
            let nb = p.not_before;
            for inst in instances[first_new..].iter_mut() {
                if nb > inst.start_s {
                    inst.start_s = nb;
                    inst.hold_start_s = inst.hold_start_s.max(nb + LATE_RISE_S);
                    inst.apex_s = inst.apex_s.max(inst.hold_start_s);
                    inst.end_s = inst.end_s.max(inst.apex_s + LATE_RISE_S);
                }
            }
        }
        instances.extend(self.releases.iter().copied());
        instances.sort_unstable_by(|a, b| {
            a.start_s
                .total_cmp(&b.start_s)
                .then(a.end_s.total_cmp(&b.end_s))
                .then(a.viseme.cmp(&b.viseme))
                .then(a.peak.total_cmp(&b.peak))
        });
        self.max_span_s = instances.iter().map(|i| i.end_s - i.start_s).fold(0.0, f64::max);
    }

    /// Adds a release: `viseme` held at `weight` at `t_s`, then easing out to zero over
    /// `duration_s` — how a barge-in lets the mouth relax from wherever it is. Releases stay
    /// until [`Timeline::drop_releases_before`]; the next [`Timeline::rebuild`] schedules them.
    pub fn add_release(&mut self, viseme: Viseme, t_s: f64, weight: f32, duration_s: f64) {
        if weight <= 0.0 || !t_s.is_finite() || self.releases.len() >= self.releases.capacity() {
            return;
        }
        self.releases.push(Instance {
            viseme,
            start_s: t_s - 1e-4,
            hold_start_s: t_s,
            apex_s: t_s,
            end_s: t_s + duration_s.max(1e-3),
            peak: weight.clamp(0.0, 1.0),
            closure: false,
            phone_start_s: t_s,
            phone_end_s: t_s,
            vowel: viseme.is_vowel(),
        });
    }

    /// Forgets releases that ended before `t_s`.
    pub fn drop_releases_before(&mut self, t_s: f64) {
        self.releases.retain(|r| r.end_s >= t_s);
    }

    /// The scheduled instances, sorted by start.
    pub fn instances(&self) -> &[Instance] {
        &self.instances
    }

    /// Source weights (the 18 visemes in [`Viseme::ALL`] order, then `jaw` and `lip`) at time
    /// `t`, written into `out`. Overlapping instances of one viseme combine by maximum; then the
    /// constraint rules apply: lips closed (MMM) or at the teeth (FFF) scale every other lip
    /// shape down by that much. `Rest` is what the rest leave: `1 − max(others)`. Pure: any `t`,
    /// in any order. No allocation.
    pub fn sample(&self, t: f64, out: &mut [f32; SOURCE_COUNT]) {
        out.fill(0.0);
        // Constraints: while the lips are shut (MMM) or at the teeth (FFF) — the held part of a
        // closure, with `MIN_RAMP_S` ramps — every other lip shape gives way. Their levels are
        // gathered in the same pass over the active instances as the weights.
        let (mut bilabial, mut labiodental) = (0.0f32, 0.0f32);
        if t.is_finite() {
            let upto = self.instances.partition_point(|i| i.start_s < t);
            let from_t = t - self.max_span_s;
            let curve = self.config.curve;
            for inst in self.instances.get(..upto).unwrap_or_default().iter().rev() {
                if inst.start_s < from_t {
                    break;
                }
                let w = inst.weight_at(t, curve);
                if let Some(slot) = out.get_mut(inst.viseme.index()) {
                    *slot = slot.max(w);
                }
                if inst.closure {
                    let c = closure_level(inst, t);
                    if inst.viseme == Viseme::Mmm {
                        bilabial = bilabial.max(c);
                    } else {
                        labiodental = labiodental.max(c);
                    }
                }
            }
        }
        let mmm = Viseme::Mmm.index();
        let fff = Viseme::Fff.index();
        if bilabial > 0.0 {
            for (i, w) in out.iter_mut().enumerate().take(Viseme::COUNT) {
                if i != mmm {
                    *w *= 1.0 - bilabial;
                }
            }
        }
        if labiodental > 0.0 {
            for (i, w) in out.iter_mut().enumerate().take(Viseme::COUNT) {
                if i != fff && i != mmm {
                    *w *= 1.0 - labiodental;
                }
            }
        }
        let rules = self.config.rules;
        let mouth = out[1..Viseme::COUNT].iter().copied().fold(0.0f32, f32::max);
        out[Viseme::Rest.index()] = 1.0 - mouth.clamp(0.0, 1.0);
        if rules.jaw_lip {
            let mut jaw = 0.0f32;
            let mut lip = 0.0f32;
            for ((w, j), l) in out[..Viseme::COUNT].iter().zip(JAW).zip(LIP) {
                jaw = jaw.max(w * j);
                lip = lip.max(w * l);
            }
            out[Viseme::COUNT] = jaw;
            out[Viseme::COUNT + 1] = lip;
        }
    }
}
