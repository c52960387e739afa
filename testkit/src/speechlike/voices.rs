//! The test voices: the conditions (onsets, breathy, creaky, …) and the sentence-like speakers,
//! each a list of [`Part`]s rendered by [`render`].

use super::{
    render, Fricative, Part, Phonation, Speaker, SplitMix64, Voice, Vowel, FRICATIVE_ONSETS, VOWELS,
};

fn pick<T: Copy>(rng: &mut SplitMix64, xs: &[T]) -> T {
    xs[(rng.next_u64() % xs.len() as u64) as usize]
}

fn vowel(rng: &mut SplitMix64) -> Vowel {
    pick(rng, &VOWELS)
}

fn voiced(dur_s: f64, from: Vowel, to: Vowel, f0: (f64, f64), ramps: (f64, f64), ph: Phonation) -> Part {
    Part::Voiced {
        dur_s,
        from,
        to,
        f0_from: f0.0,
        f0_to: f0.1,
        level_db: 0.0,
        ramp_in_s: ramps.0,
        ramp_out_s: ramps.1,
        phonation: ph,
    }
}

fn with_level(mut p: Part, level: f64) -> Part {
    if let Part::Voiced { ref mut level_db, .. } = p {
        *level_db = level;
    }
    p
}

const MALE: Speaker = Speaker {
    formant_scale: 1.0,
    vowel_db: -22.0,
    room_db: -62.0,
};
const FEMALE: Speaker = Speaker {
    formant_scale: 1.17,
    vowel_db: -22.0,
    room_db: -62.0,
};

/// The kind of voice for [`sentences`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// F0 about 160–300 Hz; breathy phrase ends.
    Female,
    /// F0 about 85–160 Hz; some creaky phrase ends.
    Male,
    /// F0 57–87 Hz; creaky phrase ends.
    LowMale,
    /// Large, fast glides anywhere in 60–400 Hz.
    Glides,
}

/// Sentence-like speech: syllables with fricative, /h/, stop and nasal onsets and codas,
/// declining phrase intonation with accents, ramped onsets and offsets, pauses between phrases,
/// phrase-final creak or breathiness, about `dur_s` long.
pub fn sentences(kind: Kind, dur_s: f64, rng: &mut SplitMix64) -> (Vec<Part>, Speaker) {
    let (lo, hi, speaker) = match kind {
        Kind::Female => (165.0, 300.0, FEMALE),
        Kind::Male => (85.0, 160.0, MALE),
        Kind::LowMale => (57.0, 87.0, MALE),
        Kind::Glides => (60.0, 400.0, MALE),
    };
    let mut parts = vec![Part::Pause { dur_s: 0.3 }];
    let mut t = 0.3;
    while t < dur_s {
        // One phrase of 3–8 syllables.
        let syllables = 3 + (rng.next_u64() % 6) as usize;
        let base = rng.log_range(lo, (lo * hi).sqrt());
        let span = (hi / lo).ln();
        for s in 0..syllables {
            let last = s + 1 == syllables;
            let progress = s as f64 / syllables as f64;
            // Declination from the top third of the range down to its bottom.
            let decl = (0.5 - 0.6 * progress) * span * 0.5;
            let accent = if rng.chance(0.4) {
                rng.range(0.05, 0.25) * span
            } else {
                0.0
            };
            let mut f_start = (base * (decl + accent).exp()).clamp(lo, hi);
            let mut f_end = (f_start * rng.range(0.85, 1.08)).clamp(lo, hi);
            if kind == Kind::Glides {
                f_start = rng.log_range(lo, hi);
                f_end = rng.log_range(lo, hi);
            }
            let mut ph = Phonation::MODAL;
            if last {
                match kind {
                    Kind::Female if rng.chance(0.6) => ph = Phonation::BREATHY,
                    Kind::Male | Kind::LowMale if rng.chance(0.5) => {
                        ph = Phonation::CREAKY;
                        f_end = (f_end * 0.8).max(if kind == Kind::LowMale { 57.0 } else { 62.0 });
                    }
                    _ => {}
                }
            }
            // Onset consonant.
            let mut prev_voiced = matches!(parts.last(), Some(Part::Voiced { .. }));
            let onset = rng.unit();
            if let Some(f) = FRICATIVE_ONSETS.iter().find(|f| onset < f.below) {
                parts.push(Part::Noise {
                    dur_s: rng.range(f.dur_s.0, f.dur_s.1),
                    kind: f.kind,
                    level_db: rng.range(f.level_db.0, f.level_db.1),
                });
                prev_voiced = false;
            } else if onset < 0.6 {
                // A voiceless stop: closure, burst, aspiration.
                parts.push(Part::Pause {
                    dur_s: rng.range(0.04, 0.08),
                });
                parts.push(Part::Noise {
                    dur_s: rng.range(0.008, 0.015),
                    kind: Fricative::Burst,
                    level_db: rng.range(-14.0, -6.0),
                });
                parts.push(Part::Noise {
                    dur_s: rng.range(0.015, 0.05),
                    kind: Fricative::H,
                    level_db: rng.range(-22.0, -16.0),
                });
                prev_voiced = false;
            } else if onset < 0.75 {
                // A nasal: voiced, weak, continuous into the vowel.
                parts.push(with_level(
                    voiced(
                        rng.range(0.05, 0.09),
                        Vowel::Nasal,
                        Vowel::Nasal,
                        (f_start, f_start),
                        (if prev_voiced { 0.0 } else { rng.range(0.01, 0.03) }, 0.0),
                        Phonation::MODAL,
                    ),
                    rng.range(-10.0, -5.0),
                ));
                prev_voiced = true;
            }
            let ramp_in = if prev_voiced { 0.0 } else { rng.range(0.005, 0.04) };
            let coda = rng.unit();
            let ramp_out = if last || coda < 0.45 {
                rng.range(0.015, 0.06)
            } else {
                0.0
            };
            let v = vowel(rng);
            let w = if rng.chance(0.5) { vowel(rng) } else { v };
            let dur = if kind == Kind::Glides || last {
                rng.range(0.15, 0.3)
            } else {
                rng.range(0.08, 0.2)
            };
            parts.push(with_level(
                voiced(dur, v, w, (f_start, f_end), (ramp_in, ramp_out), ph),
                rng.range(-6.0, 2.0) - if last { 4.0 } else { 0.0 },
            ));
            if ramp_out > 0.0 && !last {
                // A voiceless coda.
                if coda < 0.2 {
                    parts.push(Part::Noise {
                        dur_s: rng.range(0.06, 0.14),
                        kind: pick(rng, &[Fricative::S, Fricative::F, Fricative::Sh]),
                        level_db: rng.range(-20.0, -8.0),
                    });
                } else {
                    parts.push(Part::Pause {
                        dur_s: rng.range(0.03, 0.07),
                    });
                }
            }
        }
        // A pause between phrases, sometimes with an audible breath.
        parts.push(Part::Pause {
            dur_s: rng.range(0.15, 0.4),
        });
        if rng.chance(0.3) {
            parts.push(Part::Noise {
                dur_s: rng.range(0.15, 0.3),
                kind: Fricative::H,
                level_db: rng.range(-34.0, -26.0),
            });
            parts.push(Part::Pause {
                dur_s: rng.range(0.1, 0.2),
            });
        }
        t = parts.iter().map(Part::dur_s).sum();
    }
    (parts, speaker)
}

/// One voice of the [`conditions`] battery.
fn condition(name: &'static str, rate: u32, seed: u64) -> Voice {
    let mut rng = SplitMix64::new(seed ^ 0x5EED_0000);
    let mut parts = vec![Part::Pause { dur_s: 0.2 }];
    let mut speaker = MALE;
    let gap = |rng: &mut SplitMix64| Part::Pause {
        dur_s: rng.range(0.12, 0.3),
    };
    match name {
        "onsets_offsets" => {
            // Isolated syllables: ramps from abrupt to 60 ms, falling and rising F0.
            for i in 0..24 {
                let f0 = rng.log_range(90.0, 260.0);
                let ramp_in = [0.0, 0.005, 0.015, 0.03, 0.06][i % 5];
                let ramp_out = [0.06, 0.0, 0.03, 0.01, 0.045, 0.02][i % 6];
                let dur = rng.range(0.12, 0.25);
                let v = vowel(&mut rng);
                let w = vowel(&mut rng);
                parts.push(voiced(
                    dur,
                    v,
                    w,
                    (f0, f0 * rng.range(0.8, 1.15)),
                    (ramp_in, ramp_out),
                    Phonation::MODAL,
                ));
                parts.push(gap(&mut rng));
            }
        }
        "breathy" => {
            speaker = FEMALE;
            for _ in 0..20 {
                let f0 = rng.log_range(150.0, 290.0);
                if rng.chance(0.5) {
                    parts.push(Part::Noise {
                        dur_s: rng.range(0.05, 0.1),
                        kind: Fricative::H,
                        level_db: -18.0,
                    });
                }
                let mut ph = Phonation::BREATHY;
                ph.breath = rng.range(0.5, 1.0);
                parts.push(voiced(
                    rng.range(0.15, 0.3),
                    vowel(&mut rng),
                    vowel(&mut rng),
                    (f0, f0 * rng.range(0.85, 1.1)),
                    (rng.range(0.01, 0.04), rng.range(0.02, 0.06)),
                    ph,
                ));
                parts.push(gap(&mut rng));
            }
        }
        "creaky" => {
            for _ in 0..20 {
                let f0 = rng.range(58.0, 80.0);
                let mut ph = Phonation::CREAKY;
                ph.jitter = rng.range(0.03, 0.06);
                // A modal start falling into creak, as at the end of a phrase.
                parts.push(voiced(
                    rng.range(0.08, 0.15),
                    Vowel::Schwa,
                    Vowel::A,
                    (f0 * 1.5, f0 * 1.2),
                    (0.02, 0.0),
                    Phonation::MODAL,
                ));
                parts.push(voiced(
                    rng.range(0.15, 0.3),
                    Vowel::A,
                    vowel(&mut rng),
                    (f0 * 1.1, f0),
                    (0.0, rng.range(0.02, 0.06)),
                    ph,
                ));
                parts.push(gap(&mut rng));
            }
        }
        "jitter_shimmer" => {
            for _ in 0..20 {
                let f0 = rng.log_range(95.0, 230.0);
                let mut ph = Phonation::ROUGH;
                ph.jitter = rng.range(0.015, 0.03);
                ph.shimmer = rng.range(0.1, 0.2);
                parts.push(voiced(
                    rng.range(0.2, 0.35),
                    vowel(&mut rng),
                    vowel(&mut rng),
                    (f0, f0 * rng.range(0.85, 1.15)),
                    (0.02, 0.03),
                    ph,
                ));
                parts.push(gap(&mut rng));
            }
        }
        "low_male" => {
            for _ in 0..20 {
                let f0 = rng.range(58.0, 87.0);
                parts.push(voiced(
                    rng.range(0.2, 0.35),
                    vowel(&mut rng),
                    vowel(&mut rng),
                    (f0, (f0 * rng.range(0.9, 1.1)).clamp(55.0, 87.0)),
                    (0.02, 0.04),
                    Phonation::MODAL,
                ));
                parts.push(gap(&mut rng));
            }
        }
        "fast_glides" => {
            for _ in 0..16 {
                // One octave or more in 100–200 ms, continuing through two or three glides.
                let mut f = rng.log_range(60.0, 400.0);
                let n = 2 + (rng.next_u64() % 2) as usize;
                for g in 0..n {
                    let up = f < 155.0 || (f < 250.0 && rng.chance(0.5));
                    let target = if up {
                        (f * rng.range(2.0, 2.6)).min(400.0)
                    } else {
                        (f / rng.range(2.0, 2.6)).max(60.0)
                    };
                    parts.push(voiced(
                        rng.range(0.1, 0.2),
                        vowel(&mut rng),
                        vowel(&mut rng),
                        (f, target),
                        (
                            if g == 0 { 0.02 } else { 0.0 },
                            if g + 1 == n { 0.03 } else { 0.0 },
                        ),
                        Phonation::MODAL,
                    ));
                    f = target;
                }
                parts.push(gap(&mut rng));
            }
        }
        "fricatives" => {
            for _ in 0..20 {
                let kind = pick(
                    &mut rng,
                    &[
                        Fricative::S,
                        Fricative::Sh,
                        Fricative::F,
                        Fricative::H,
                        Fricative::Burst,
                    ],
                );
                let (dur, level) = match kind {
                    Fricative::S => (rng.range(0.1, 0.2), rng.range(-14.0, -4.0)),
                    Fricative::Sh => (rng.range(0.1, 0.2), rng.range(-12.0, -4.0)),
                    Fricative::F => (rng.range(0.08, 0.15), rng.range(-26.0, -16.0)),
                    Fricative::H => (rng.range(0.06, 0.12), rng.range(-20.0, -12.0)),
                    Fricative::Burst => (rng.range(0.01, 0.02), rng.range(-10.0, -2.0)),
                };
                parts.push(Part::Noise {
                    dur_s: dur,
                    kind,
                    level_db: level,
                });
                let f0 = rng.log_range(90.0, 260.0);
                parts.push(voiced(
                    rng.range(0.12, 0.22),
                    vowel(&mut rng),
                    vowel(&mut rng),
                    (f0, f0 * rng.range(0.85, 1.1)),
                    (0.01, 0.02),
                    Phonation::MODAL,
                ));
                parts.push(Part::Noise {
                    dur_s: rng.range(0.1, 0.2),
                    kind: pick(&mut rng, &[Fricative::S, Fricative::Sh, Fricative::F]),
                    level_db: rng.range(-16.0, -6.0),
                });
                parts.push(Part::Pause {
                    dur_s: rng.range(0.04, 0.1),
                });
            }
        }
        "pauses" => {
            // Vowels from −12 to −45 dBFS between pauses with room noise at −50 dBFS and breaths.
            speaker.room_db = -50.0;
            for i in 0..20 {
                let f0 = rng.log_range(90.0, 260.0);
                let level = [0.0, -8.0, -16.0, -23.0][i % 4] + 10.0;
                parts.push(with_level(
                    voiced(
                        rng.range(0.15, 0.3),
                        vowel(&mut rng),
                        vowel(&mut rng),
                        (f0, f0 * rng.range(0.85, 1.1)),
                        (0.02, 0.04),
                        Phonation::MODAL,
                    ),
                    level,
                ));
                parts.push(Part::Pause {
                    dur_s: rng.range(0.2, 0.5),
                });
                if i % 3 == 0 {
                    parts.push(Part::Noise {
                        dur_s: rng.range(0.2, 0.35),
                        kind: Fricative::H,
                        level_db: -30.0,
                    });
                    parts.push(Part::Pause { dur_s: 0.15 });
                }
            }
        }
        _ => {}
    }
    parts.push(Part::Pause { dur_s: 0.2 });
    render(name, &parts, speaker, rate, seed)
}

/// Names of the [`conditions`], in order.
pub const CONDITIONS: [&str; 8] = [
    "onsets_offsets",
    "breathy",
    "creaky",
    "jitter_shimmer",
    "low_male",
    "fast_glides",
    "fricatives",
    "pauses",
];

/// One clip per condition (each 5–9 s): voicing onsets and offsets with ramps of 0–60 ms;
/// breathy, creaky and rough (jitter and shimmer) phonation; a low male voice 58–87 Hz; fast
/// octave glides within 60–400 Hz; fricatives, bursts and /h/ at speech levels; quiet vowels
/// between pauses with room noise and breaths.
pub fn conditions(rate: u32, seed: u64) -> Vec<Voice> {
    CONDITIONS
        .iter()
        .enumerate()
        .map(|(i, &name)| condition(name, rate, seed.wrapping_add(i as u64 * 7919)))
        .collect()
}

/// Names of the [`speakers`], in order.
pub const SPEAKERS: [(&str, Kind); 4] = [
    ("speech_female", Kind::Female),
    ("speech_male", Kind::Male),
    ("speech_low_male", Kind::LowMale),
    ("speech_glides", Kind::Glides),
];

/// Sentence-like speech ([`sentences`]) of about `dur_s` per kind: female, male, low male
/// (57–87 Hz) and glides (60–400 Hz).
pub fn speakers(rate: u32, seed: u64, dur_s: f64) -> Vec<Voice> {
    SPEAKERS
        .iter()
        .enumerate()
        .map(|(i, &(name, kind))| {
            let mut rng = SplitMix64::new(seed.wrapping_mul(31).wrapping_add(i as u64));
            let (parts, speaker) = sentences(kind, dur_s, &mut rng);
            render(name, &parts, speaker, rate, seed.wrapping_add(100 + i as u64))
        })
        .collect()
}
