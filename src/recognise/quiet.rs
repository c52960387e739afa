//! The decoder thread's pause detector: 10 ms frame levels against a running noise floor.

use super::FRAME_SAMPLES;

/// Tells pauses from speech by level: a 10 ms frame is quiet when it is within a margin of
/// the noise floor, which follows the quietest frames (down at once, up 2 dB/s so that a
/// louder room is learnt within seconds while speech, whose closures and gaps keep pulling
/// it down, is not taken for noise).
#[derive(Debug)]
pub(super) struct QuietGate {
    noise_db: Option<f32>,
    /// Samples of the frame being summed, and their sum of squares.
    partial: usize,
    energy: f64,
    /// Consecutive quiet frames so far.
    quiet_frames: u32,
}

impl QuietGate {
    /// Below this every frame is quiet (digital silence, a muted microphone).
    const SILENT_DB: f32 = -70.0;
    const RISE_DB_PER_FRAME: f32 = 0.02;

    pub(super) fn new() -> QuietGate {
        QuietGate {
            noise_db: None,
            partial: 0,
            energy: 0.0,
            quiet_frames: 0,
        }
    }

    /// Takes the next 16 kHz samples (16-bit scale) and returns whether any whole frame among
    /// them was not quiet.
    pub(super) fn push(&mut self, pcm: &[i16], margin_db: f32) -> bool {
        let mut heard = false;
        for &x in pcm {
            let x = f64::from(x) / 32768.0;
            self.energy += x * x;
            self.partial += 1;
            if self.partial < FRAME_SAMPLES {
                continue;
            }
            let db = (10.0 * (self.energy / FRAME_SAMPLES as f64 + 1e-12).log10()) as f32;
            self.partial = 0;
            self.energy = 0.0;
            // Digital silence (zeros from a muted device, dropped frames, flush padding) would
            // pin the floor at −120 dB, and at 2 dB/s it would take the floor many seconds to
            // climb back to a room's noise, decoding all of it: the floor stops at SILENT_DB.
            let floor_db = db.max(Self::SILENT_DB);
            let noise = self
                .noise_db
                .map_or(floor_db, |n| (n + Self::RISE_DB_PER_FRAME).min(floor_db));
            self.noise_db = Some(noise);
            if db < Self::SILENT_DB || db <= noise + margin_db {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// 16 kHz PCM of `n` samples: a tone of amplitude `amp` (of full scale) plus a small
    /// deterministic noise of amplitude `noise`.
    fn pcm(n: usize, amp: f32, noise: f32, seed: &mut u32) -> Vec<i16> {
        (0..n)
            .map(|i| {
                *seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let r = (*seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0;
                let x = amp * (i as f32 * 0.07).sin() + noise * r;
                (x * 32767.0) as i16
            })
            .collect()
    }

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
    fn digital_silence_does_not_pin_the_floor_below_a_rooms_noise() {
        let mut seed = 3;
        let mut g = QuietGate::new();
        // Zeros (a muted device, dropped frames), then room noise at about -50 dBFS: quiet
        // within a second (at -120 dB the floor would take ~35 s to climb back).
        g.push(&[0; 16_000], 25.0);
        g.push(&pcm(16_000, 0.0, 0.005, &mut seed), 25.0);
        assert!(
            !g.push(&pcm(1600, 0.0, 0.005, &mut seed), 25.0),
            "room noise after digital silence heard as speech"
        );
        // Speech after it is still heard.
        assert!(g.push(&pcm(1600, 0.2, 0.005, &mut seed), 25.0));
    }
}
