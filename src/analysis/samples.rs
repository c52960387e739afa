//! The analyzer's first stage, on the raw samples: the input made safe for the filters (NaN,
//! ±∞ and denormals out, a clamp), the check that lets a clean stage skip that copy, the
//! window's sum of squares, and the downmix of interleaved input. All branch-free passes that
//! vectorise; no allocation.

/// Inputs smaller than this become exact zeros, so denormals never enter the filters.
const INPUT_FLUSH: f32 = 1e-30;

/// Copies `input` into `out` as the filters take it: NaN and ±∞ become 0 (so do values below
/// [`INPUT_FLUSH`], which would go denormal), the rest is clamped to ±8. Returns the index of
/// the last non-finite sample, if any. Branch-free, so it vectorises.
pub(super) fn sanitize(input: &[f32], out: &mut [f32]) -> Option<usize> {
    let mut any_bad = false;
    for (o, &raw) in out.iter_mut().zip(input) {
        let magnitude = raw.abs();
        // Both false for NaN; the first also for ±∞.
        let finite = magnitude < f32::INFINITY;
        let kept = finite & (magnitude >= INPUT_FLUSH);
        any_bad |= !finite;
        // `clamp` for the finite values it sees, written as compares so it is one min and
        // one max per lane.
        let high = if raw < 8.0 { raw } else { 8.0 };
        let clamped = if high > -8.0 { high } else { -8.0 };
        *o = if kept { clamped } else { 0.0 };
    }
    if any_bad {
        input.iter().rposition(|x| !x.is_finite())
    } else {
        None
    }
}

/// Whether [`sanitize`] would copy `input` bit for bit: every sample finite, at most 8 in
/// magnitude, and not below [`INPUT_FLUSH`] unless it is +0 (a −0 would become +0). Then the
/// filters can read `input` itself, without the copy (nor the zeroed stage buffer it goes
/// to). Branch-free, so it vectorises.
pub(super) fn is_clean(input: &[f32]) -> bool {
    let mut clean = true;
    for &raw in input {
        let magnitude = raw.abs();
        // Both false for NaN; the second also for ±∞.
        let kept = (INPUT_FLUSH..=8.0).contains(&magnitude);
        clean &= kept | (raw.to_bits() == 0);
    }
    clean
}

/// Σ x² of `xs`, in eight f32 lanes (which vectorise) combined in f64.
pub(super) fn sum_squares(xs: &[f32]) -> f64 {
    let lanes = square_lanes(xs);
    let tail = xs.chunks_exact(8).remainder();
    let tail: f64 = tail.iter().map(|&x| f64::from(x * x)).sum();
    lanes.iter().map(|&l| f64::from(l)).sum::<f64>() + tail
}

/// Lane `i` of the result is Σ x² over `xs[8k + i]`, in order of `k`, the tail left out.
///
/// Chunks are read as arrays and the lanes built by index, so the loop is whole-register
/// multiplies and adds, four chunks per pass (two at a time left two register copies per
/// pass). It stays out of line on purpose: inlined, LLVM fuses it with the f64 conversion of
/// the lanes (two at a time) and splits the lanes 2 + 4 + 1 + 1, half of them scalar. Each
/// lane adds its squares one by one in order of `k` in every variant, so the bits are the same.
#[inline(never)]
fn square_lanes(xs: &[f32]) -> [f32; 8] {
    let mut lanes = [0.0f32; 8];
    let blocks = xs.chunks_exact(32);
    let rest = blocks.remainder();
    for c in blocks {
        let Ok(c) = <&[f32; 32]>::try_from(c) else {
            continue;
        };
        let sq = |j: usize| c[j] * c[j];
        // Left to right: the four chunks in order.
        lanes = std::array::from_fn(|i| lanes[i] + sq(i) + sq(i + 8) + sq(i + 16) + sq(i + 24));
    }
    for c in rest.chunks_exact(8) {
        let Ok(c) = <&[f32; 8]>::try_from(c) else {
            continue;
        };
        lanes = std::array::from_fn(|i| lanes[i] + c[i] * c[i]);
    }
    lanes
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
