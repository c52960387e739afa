//! The period of a frame with the next frame's known ([`unconfirmed_jump`]): the voicing
//! decision waits one hop for the next frame's estimate, so the period choice may use it too
//! without more lookahead.

use super::{PeriodDetector, NEAR_OCTAVES};

/// The F0 a frame gets instead of its own estimate's, or `None` to keep that: where the
/// estimate (`f0_hz`) jumped more than a quarter octave away from the previous frame's F0
/// (`prev_f0_hz`, as decided; 0 when unvoiced) and the next frame's estimate (`next_f0_hz`)
/// lies within a quarter octave of the previous F0 and not of the jump, the jump is not
/// confirmed and the frame takes the peak its detector found near the previous F0
/// (`contour_f0_hz`, [`super::PeriodDetector::contour_f0_hz`]; 0 when there was none). A
/// voice does not leave its contour by an octave for one frame; a period choice does, where
/// aspiration lifts a multiple of the period or a formant's ringing a fraction of it for one
/// window.
pub(crate) fn unconfirmed_jump(
    prev_f0_hz: f32,
    f0_hz: f32,
    contour_f0_hz: f32,
    next_f0_hz: f32,
) -> Option<f32> {
    let near = |a: f32, b: f32| a > 0.0 && b > 0.0 && (a / b).log2().abs() <= NEAR_OCTAVES;
    let jumped = prev_f0_hz > 0.0 && f0_hz > 0.0 && !near(f0_hz, prev_f0_hz);
    (jumped && near(next_f0_hz, prev_f0_hz) && !near(next_f0_hz, f0_hz) && near(contour_f0_hz, prev_f0_hz))
        .then_some(contour_f0_hz)
}

impl PeriodDetector {
    /// The previous F0 to give the next call ([`Self::estimate`]'s `prev_f0_hz`), where the
    /// last call's frame is not decided yet: its F0 so far (`pending_f0_hz`), or, where that
    /// jumped more than a quarter octave from the F0 decided before it (`decided_f0_hz`) and
    /// that contour had lasted [`LagParams::resume_run`] steady frames, the decided F0, with
    /// the contour's run as it was before the jump (so the jump costs of
    /// [`Self::choose_lag`] apply to the next frame as to the jump). The decided F0 is
    /// whatever the frame before kept, itself a jump where no peak near its own previous F0
    /// could undo it; resuming only from a decided F0 near the hint the pending frame was
    /// given was measured and lost (the speech-like voices' gross errors 38.5 → 40.4 points
    /// summed over three runs, breathy on seed 1 4.7 → 6.2 %). Given the jump instead,
    /// the next frame would follow it by continuity, and [`unconfirmed_jump`] would find it
    /// confirmed.
    ///
    /// [`LagParams::resume_run`]: super::LagParams::resume_run
    pub(crate) fn continuity_hint(&mut self, decided_f0_hz: f32, pending_f0_hz: f32) -> f32 {
        let jumped = decided_f0_hz > 0.0
            && pending_f0_hz > 0.0
            && (pending_f0_hz / decided_f0_hz).log2().abs() > NEAR_OCTAVES;
        if jumped && self.run_before >= self.lag_params.resume_run {
            self.contour_run = self.run_before;
            decided_f0_hz
        } else {
            pending_f0_hz
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{LagParams, PeriodDetector};
    use super::unconfirmed_jump;

    #[test]
    fn a_jump_that_the_next_frame_does_not_follow_is_undone() {
        // Breathy voice at 252 Hz, one frame at two periods (`voicing_eval`, breathy, seed 1,
        // 2.65 s): the next frame is back at 250 Hz.
        assert_eq!(unconfirmed_jump(256.0, 127.1, 253.0, 250.0), Some(253.0));
        // A low male voice, one frame on a formant's ringing (555 Hz for 58 Hz).
        assert_eq!(unconfirmed_jump(65.0, 554.9, 61.0, 60.0), Some(61.0));
        // Kept: the next frame follows the jump; the next frame is near neither; the frame
        // did not jump (within a quarter octave); no previous F0; no peak near it.
        assert_eq!(unconfirmed_jump(256.0, 127.1, 253.0, 126.0), None);
        assert_eq!(unconfirmed_jump(256.0, 127.1, 253.0, 180.0), None);
        assert_eq!(unconfirmed_jump(256.0, 230.0, 253.0, 250.0), None);
        assert_eq!(unconfirmed_jump(0.0, 127.1, 253.0, 250.0), None);
        assert_eq!(unconfirmed_jump(256.0, 127.1, 0.0, 250.0), None);
    }

    #[test]
    fn the_frame_after_a_jump_from_a_steady_contour_is_hinted_with_the_contour() {
        let mut det = PeriodDetector::new(8000.0, 55.0, 600.0, LagParams::DEFAULT);
        // The last call jumped (its own run restarted) from a contour steady for three calls.
        det.run_before = 3;
        det.contour_run = 0;
        assert_eq!(det.continuity_hint(150.0, 300.0), 150.0);
        assert_eq!(det.contour_run, 3, "the contour's run resumes");
        // A contour of two calls, a step within a quarter octave, or no decided F0: the
        // pending frame's F0, and the run untouched.
        for (run, decided, pending) in [(2, 150.0, 300.0), (3, 150.0, 170.0), (3, 0.0, 300.0)] {
            det.run_before = run;
            det.contour_run = 0;
            assert_eq!(det.continuity_hint(decided, pending), pending);
            assert_eq!(det.contour_run, 0);
        }
    }
}
