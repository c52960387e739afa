//! The decoder thread's pause detector: 10 ms frame levels against a running noise floor.

use super::FRAME_SAMPLES;

/// Level of 10 ms frames (dBFS) and the noise floor under them: the floor follows the
/// quietest frames (down at once, up 2 dB/s so that a louder room is learnt within seconds
/// while speech, whose closures and gaps keep pulling it down, is not taken for noise).
/// Frames below [`NoiseFloor::SILENT_DB`] (digital silence: zeros from a muted device, dropped
/// frames, flush padding) leave the floor where it was: counted, they would pin it at −120 dB,
/// and at 2 dB/s it would take the floor many seconds to climb back to a room's noise.
#[derive(Debug)]
pub(super) struct NoiseFloor {
    noise_db: Option<f32>,
    /// Samples of the frame being summed, and their sum of squares.
    partial: usize,
    energy: f64,
}

impl NoiseFloor {
    /// Below this a frame is digital silence: about the level of 16-bit PCM's last bit
    /// (−90.3 dBFS for a frame of ±1), so that a microphone 40 dB quieter than a normal one,
    /// whose room noise lies near −90 dBFS, still has a floor under its speech.
    pub(super) const SILENT_DB: f32 = -100.0;
    const RISE_DB_PER_FRAME: f32 = 0.02;
    /// The floor of a stream that opens on digital silence (a muted device, a TTS's leading
    /// zeros), until a frame above it is heard: without it the first such frame, speech, would
    /// be the floor and the speech after it quiet. A room's noise lowers it at once; −70 dBFS
    /// is where the floor stopped before 2026-12-18 (docs/microphone.md, "The input level").
    const SILENT_START_DB: f32 = -70.0;

    pub(super) fn new() -> NoiseFloor {
        NoiseFloor {
            noise_db: None,
            partial: 0,
            energy: 0.0,
        }
    }

    /// Adds one sample (full scale 1); at the end of a frame returns its level and the floor
    /// (`None` before the first frame).
    #[inline]
    pub(super) fn push(&mut self, x: f32) -> Option<(f32, Option<f32>)> {
        let x = if x.is_finite() { f64::from(x) } else { 0.0 };
        self.energy += x * x;
        self.partial += 1;
        if self.partial < FRAME_SAMPLES {
            return None;
        }
        let db = (10.0 * (self.energy / FRAME_SAMPLES as f64 + 1e-12).log10()) as f32;
        self.partial = 0;
        self.energy = 0.0;
        if db >= Self::SILENT_DB {
            let noise = self
                .noise_db
                .map_or(db, |n| (n + Self::RISE_DB_PER_FRAME).min(db));
            self.noise_db = Some(noise);
        } else if self.noise_db.is_none() {
            self.noise_db = Some(Self::SILENT_START_DB);
        }
        Some((db, self.noise_db))
    }
}

/// Tells pauses from speech by level: a 10 ms frame is quiet when it is digital silence or
/// within a margin of the noise floor ([`NoiseFloor`]).
#[derive(Debug)]
pub(super) struct QuietGate {
    floor: NoiseFloor,
    /// Consecutive quiet frames so far.
    quiet_frames: u32,
}

impl QuietGate {
    pub(super) fn new() -> QuietGate {
        QuietGate {
            floor: NoiseFloor::new(),
            quiet_frames: 0,
        }
    }

    /// Takes the next 16 kHz samples (full scale 1, as they come before the 16-bit
    /// conversion, so that a quiet input keeps its resolution) and returns whether any whole
    /// frame among them was not quiet.
    pub(super) fn push(&mut self, samples: &[f32], margin_db: f32) -> bool {
        let mut heard = false;
        for &x in samples {
            let Some((db, noise)) = self.floor.push(x) else {
                continue;
            };
            if noise.is_none_or(|n| db < NoiseFloor::SILENT_DB || db <= n + margin_db) {
                self.quiet_frames = self.quiet_frames.saturating_add(1);
            } else {
                self.quiet_frames = 0;
                heard = true;
            }
        }
        heard
    }

    /// Seconds the input has been quiet for, up to now.
    pub(super) fn quiet_s(&self) -> f64 {
        f64::from(self.quiet_frames) * 0.01
    }
}

/// `n` samples at 16 kHz: a tone of amplitude `amp` (of full scale) plus a small
/// deterministic noise of amplitude `noise` (uniform in ±`noise`); for the tests of the pause
/// detector and of the input level.
#[cfg(test)]
pub(super) fn tone_over_noise(n: usize, amp: f32, noise: f32, seed: &mut u32) -> Vec<f32> {
    (0..n)
        .map(|i| {
            *seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let r = (*seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0;
            amp * (i as f32 * 0.07).sin() + noise * r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    use super::tone_over_noise as pcm;

    #[test]
    fn the_quiet_gate_hears_speech_and_learns_the_noise_floor() {
        let mut seed = 1;
        let mut g = QuietGate::new();
        // Noise at about -50 dBFS, then a tone 30 dB above it, then the noise again.
        assert!(
            !g.push(&pcm(1600, 0.0, 0.005, &mut seed), 25.0),
            "noise heard as speech"
        );
        assert!(g.quiet_s() >= 0.09);
        assert!(
            g.push(&pcm(1600, 0.2, 0.005, &mut seed), 25.0),
            "the tone was not heard"
        );
        assert_eq!(g.quiet_s(), 0.0);
        for _ in 0..3 {
            assert!(!g.push(&pcm(1600, 0.0, 0.005, &mut seed), 25.0));
        }
        assert!((g.quiet_s() - 0.3).abs() < 1e-9, "quiet for {} s", g.quiet_s());
        // The same tone with a margin wider than its distance from the floor is quiet.
        assert!(!g.push(&pcm(1600, 0.2, 0.005, &mut seed), 60.0));
    }

    #[test]
    fn a_louder_room_becomes_the_floor() {
        let mut seed = 7;
        let mut g = QuietGate::new();
        g.push(&pcm(1600, 0.0, 0.001, &mut seed), 25.0);
        // Noise 26 dB louder than the first: heard at first, quiet once the floor has risen
        // (2 dB/s: about 13 s).
        assert!(g.push(&pcm(1600, 0.0, 0.02, &mut seed), 25.0));
        for _ in 0..140 {
            g.push(&pcm(1600, 0.0, 0.02, &mut seed), 25.0);
        }
        assert!(
            !g.push(&pcm(1600, 0.0, 0.02, &mut seed), 25.0),
            "the floor did not rise"
        );
    }

    #[test]
    fn a_quiet_microphone_has_a_floor_under_its_speech() {
        let mut seed = 5;
        let mut g = QuietGate::new();
        // A microphone 35 dB quieter than a normal one: its room at about -85 dBFS, its
        // speech at about -50. A floor that stopped at -70 dBFS held such speech within the
        // margin: never heard, never decoded.
        assert!(!g.push(&pcm(16_000, 0.0, 0.0001, &mut seed), 25.0));
        assert!(
            g.push(&pcm(1600, 0.0045, 0.0001, &mut seed), 25.0),
            "quiet speech not heard"
        );
        // Digital silence between its words is quiet and leaves the floor in place.
        assert!(!g.push(&[0.0; 16_000], 25.0));
        assert!(g.push(&pcm(1600, 0.0045, 0.0001, &mut seed), 25.0));
        assert!(!g.push(&pcm(1600, 0.0, 0.0001, &mut seed), 25.0));
    }

    #[test]
    fn digital_silence_does_not_pin_the_floor_below_a_rooms_noise() {
        let mut seed = 3;
        let mut g = QuietGate::new();
        // Zeros (a muted device, dropped frames), then room noise at about -50 dBFS: quiet
        // within a second (at -120 dB the floor would take ~35 s to climb back).
        g.push(&[0.0; 16_000], 25.0);
        g.push(&pcm(16_000, 0.0, 0.005, &mut seed), 25.0);
        assert!(
            !g.push(&pcm(1600, 0.0, 0.005, &mut seed), 25.0),
            "room noise after digital silence heard as speech"
        );
        // Speech after it is still heard.
        assert!(g.push(&pcm(1600, 0.2, 0.005, &mut seed), 25.0));
    }

    #[test]
    fn speech_right_after_digital_silence_is_heard() {
        // A stream that opens on zeros and then speaks with no room noise at all (a TTS's
        // leading silence, `scripts/check_package.sh`'s sweep): its first frame is not the floor.
        let mut seed = 5;
        let mut g = QuietGate::new();
        g.push(&[0.0; 8_000], 25.0);
        assert!(
            g.push(&pcm(1600, 0.3, 0.0, &mut seed), 25.0),
            "speech after zeros not heard"
        );
        assert!(g.push(&pcm(1600, 0.3, 0.0, &mut seed), 25.0));
    }
}
