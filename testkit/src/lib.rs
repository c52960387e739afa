//! # lipsync-testkit
//!
//! What the workspace's tests, benches and examples share, as one dev-dependency (never linked
//! into what ships, `publish = false`):
//!
//! - [`synth`]: test signals with known F0 (Rosenberg pulses through formants, glides,
//!   vibrato, noise, silence) and a scorer for pitch tracks.
//! - [`speechlike`]: speech-like voices with exact F0 and voicing truth (onsets and offsets,
//!   breathy, creaky, rough, low and gliding voices, fricatives, pauses, sentences) and the
//!   raw-pitch-accuracy / gross-error / false-voiced scorer.
//! - [`clips`]: the held-out espeak-ng clips of the audio-only mode and how it is scored.
//! - [`harness`]: the repository root, the built library, tool lookup (naming the Debian
//!   package), scratch directories, command runs, and the clip-and-bake fixture of the
//!   cross-language tests.
//! - [`alignment`]: boundary errors of a phone alignment against a reference.
//! - [`alloc`]: the allocation counter around `assert_no_alloc`.
//! - [`Rng`]: a seeded xorshift64* generator, reproducible without a dependency.
//!
//! Everything here allocates and panics on failure, as test code does.

pub mod alignment;
pub mod alloc;
pub mod clips;
pub mod frames;
pub mod harness;
pub mod speechlike;
pub mod synth;

/// A small seeded generator: xorshift64*. The same seed gives the same stream on every
/// platform and with every crate version, so random test cases are reproducible.
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits. A zero state stays zero: seed with a non-zero value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1), 24 bits.
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in `0..n` (`n > 0`; modulo bias is negligible for test-sized `n`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [`lo`, `hi`).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// One of `items` (non-empty), uniformly.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    #[test]
    fn rng_is_the_reference_xorshift64_star() {
        // From seed 1: state 1 ^ 1 << 25 = 0x200_0001, times the xorshift64* multiplier.
        let mut r = Rng(1);
        assert_eq!(r.next_u64(), 0x47E4_CE4B_896C_DD1D);
        assert_eq!(r.0, 0x200_0001);
        let a: Vec<u64> = (0..4).map(|_| Rng(7).next_u64()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]), "same seed, same stream");
        let mut s = Rng(7);
        let b: Vec<u64> = (0..4).map(|_| s.next_u64()).collect();
        assert!(b.windows(2).all(|w| w[0] != w[1]), "the stream moves");
    }
}
