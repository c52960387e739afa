//! Comparing per-frame weights: the bake that streaming tests compare against, and the largest
//! difference between two runs of frames.

use lipsync::bake::{bake, BakeOptions, Baked};
use lipsync::formats::PhonemeTrack;
use lipsync::phoneme::Alphabet;
use lipsync::rig::Rig;

/// The offline bake of a clip with IPA phonemes for the ARKit rig at 60 fps: the reference the
/// streaming tests compare with.
pub fn bake_ipa_arkit(samples: &[f32], rate: u32, track: &PhonemeTrack) -> Baked {
    let mut options = BakeOptions::default();
    options.alphabet = Some(Alphabet::Ipa);
    bake(
        samples,
        rate,
        track,
        &Rig::preset("arkit").expect("rig"),
        &options,
    )
    .expect("bake")
}

/// The largest absolute difference between two runs of frames, and the frame where it is (a NaN
/// on either side counts as infinite). Panics when the runs differ in length.
pub fn max_diff(a: &[Vec<f32>], b: &[Vec<f32>]) -> (f32, usize) {
    assert_eq!(a.len(), b.len(), "frame counts");
    let mut worst = (0.0f32, 0usize);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        for (p, q) in x.iter().zip(y) {
            let d = (p - q).abs();
            if d > worst.0 || d.is_nan() {
                worst = (if d.is_nan() { f32::INFINITY } else { d }, i);
            }
        }
    }
    worst
}
