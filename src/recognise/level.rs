//! The decoder thread's input level: a slow gain that brings speech toward one level before
//! the 16-bit conversion and the acoustic model, so that a quiet or a loud microphone is
//! decoded as a normal one.

use super::quiet::NoiseFloor;

/// How the decoder's input is levelled ([`super::RecogniserConfig::input_level`]). Per
/// 10 ms frame: the peak of the speech frames (those more than the quiet margin above the
/// noise floor; the peak goes up at once and down 2 dB per second of speech, and a pause
/// leaves it alone) is brought to `target_db` by a gain within `max_gain_db` and
/// `max_cut_db`. So the gain falls at once for a voice louder than any before (nothing is
/// clipped for more than a frame), rises by at most 2 dB per second of speech, and does not
/// move in a pause (a silent room is not raised while nobody speaks). All of it on the
/// decoder thread, before the 16-bit conversion and the acoustic model; the pause detector
/// measures the input as it comes, before the gain.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct InputLevel {
    /// The level speech is brought to, dBFS: that of its loudest 10 ms frames (a running
    /// peak over the frames above the pause detector's margin).
    pub target_db: f32,
    /// The most the input is amplified, dB: a microphone quieter than this is decoded this
    /// much louder and no more, so the noise of a silent room is not made speech-loud.
    pub max_gain_db: f32,
    /// The most the input is attenuated, dB.
    pub max_cut_db: f32,
}

impl InputLevel {
    /// Whether the settings are in range: a target from −40 to 0 dBFS, a gain of at most
    /// 60 dB either way.
    pub(crate) fn is_valid(&self) -> bool {
        (-40.0..=0.0).contains(&self.target_db)
            && (0.0..=60.0).contains(&self.max_gain_db)
            && (0.0..=60.0).contains(&self.max_cut_db)
    }
}

impl InputLevel {
    /// [`InputLevel::default`], for constants.
    pub const DEFAULT: InputLevel = InputLevel {
        target_db: -18.0,
        max_gain_db: 40.0,
        max_cut_db: 20.0,
    };
}

impl Default for InputLevel {
    /// Speech peaks at −18 dBFS, at most 40 dB louder (a microphone 40 dB quieter than the
    /// dev recordings is still brought up) and 20 dB quieter (docs/microphone.md, "Input level").
    fn default() -> Self {
        InputLevel::DEFAULT
    }
}

/// The running state of [`InputLevel`]: the noise floor under the input, the peak of its
/// speech frames and the gain applied. Before any speech the peak is taken to be the least
/// level that counts as speech (the floor and the margin), so that the quiet before the first
/// word, which the decoder hears as the first utterance's lead-in, is levelled about as the
/// speech after it will be (measured on dev: at 30 dB under a normal level, 64.5 % with the
/// guess against 62.0 % with the gain starting at 0 dB); the first louder frame cuts it at once.
#[derive(Debug)]
pub(crate) struct Leveller {
    config: InputLevel,
    floor: NoiseFloor,
    /// The peak level of speech frames (dBFS, before the gain): up at once, down
    /// [`Self::PEAK_FALL_DB_PER_FRAME`] per speech frame below it. `None` before speech.
    peak_db: Option<f32>,
    /// The gain applied now, dB, and as a factor.
    gain_db: f32,
    gain: f32,
}

impl Leveller {
    /// A speech frame's peak falls by this per speech frame (2 dB per second of speech), so
    /// that a voice that has become quieter, or a cough, is forgotten within seconds of
    /// speech and a pause changes nothing.
    const PEAK_FALL_DB_PER_FRAME: f32 = 0.02;

    pub(crate) fn new(config: InputLevel) -> Leveller {
        Leveller {
            config,
            floor: NoiseFloor::new(),
            peak_db: None,
            gain_db: 0.0,
            gain: 1.0,
        }
    }

    /// Appends `samples` (16 kHz, full scale 1), levelled, to `out` as 16-bit PCM
    /// (non-finite samples become silence). `margin_db`: a frame this far above the noise
    /// floor is speech (the pause detector's margin). Each frame's gain is the one the frames
    /// before it left.
    pub(crate) fn extend_pcm(&mut self, samples: &[f32], margin_db: f32, out: &mut Vec<i16>) {
        out.reserve(samples.len());
        for &x in samples {
            let x = if x.is_finite() { x } else { 0.0 };
            out.push(self.pcm_of(x));
            self.hear_sample(x, margin_db);
        }
    }

    /// [`Self::extend_pcm`] into an emptied `out`.
    pub(crate) fn levelled_pcm(&mut self, samples: &[f32], margin_db: f32, out: &mut Vec<i16>) {
        out.clear();
        self.extend_pcm(samples, margin_db, out);
    }

    /// Follows `samples` as [`Self::extend_pcm`] does, without converting them (audio that is
    /// not decoded now).
    pub(crate) fn hear(&mut self, samples: &[f32], margin_db: f32) {
        for &x in samples {
            self.hear_sample(if x.is_finite() { x } else { 0.0 }, margin_db);
        }
    }

    /// `samples` as 16-bit PCM at the gain of now, into an emptied `out`, without following
    /// them (audio [`Self::hear`] has followed already, decoded later).
    pub(crate) fn pcm_as_now(&self, samples: &[f32], out: &mut Vec<i16>) {
        out.clear();
        out.extend(
            samples
                .iter()
                .map(|&x| self.pcm_of(if x.is_finite() { x } else { 0.0 })),
        );
    }

    #[inline]
    fn pcm_of(&self, x: f32) -> i16 {
        ((x * self.gain).clamp(-1.0, 1.0) * 32767.0) as i16
    }

    #[inline]
    fn hear_sample(&mut self, x: f32, margin_db: f32) {
        if let Some((db, Some(noise))) = self.floor.push(x) {
            if db >= NoiseFloor::SILENT_DB && db > noise + margin_db {
                self.speech_frame(db);
            } else if self.peak_db.is_none() {
                // Before any speech, its peak is taken to be the least level that counts as
                // speech (the room's noise and the margin), and never cut: a session opened
                // while someone speaks takes that speech for the room at first, and would
                // otherwise decode it at the full cut until the first quieter frame.
                self.set_gain(self.want_db(noise + margin_db).max(0.0));
            }
        }
    }

    fn speech_frame(&mut self, db: f32) {
        let peak = match self.peak_db {
            Some(p) if db <= p => (p - Self::PEAK_FALL_DB_PER_FRAME).max(db),
            _ => db,
        };
        self.peak_db = Some(peak);
        self.set_gain(self.want_db(peak));
    }

    /// The gain that brings a peak of `peak_db` to the target, within the caps.
    fn want_db(&self, peak_db: f32) -> f32 {
        let c = &self.config;
        (c.target_db - peak_db).clamp(-c.max_cut_db, c.max_gain_db)
    }

    fn set_gain(&mut self, gain_db: f32) {
        if gain_db != self.gain_db {
            self.gain_db = gain_db;
            self.gain = 10f32.powf(gain_db / 20.0);
        }
    }

    /// The gain applied now, dB.
    #[cfg(test)]
    fn gain_db(&self) -> f32 {
        self.gain_db
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MARGIN_DB: f32 = 25.0;

    /// `n` samples at 16 kHz: a tone whose 10 ms frames are at `tone_db` dBFS (none: no tone)
    /// over a deterministic noise of frames near `noise_db`.
    fn signal(n: usize, tone_db: Option<f32>, noise_db: f32, seed: &mut u32) -> Vec<f32> {
        // A sine of amplitude a has a level of 20 log10(a / √2); uniform noise in ±b, of b / √3.
        let amp = tone_db.map_or(0.0, |db| 10f32.powf(db / 20.0) * std::f32::consts::SQRT_2);
        let noise = 10f32.powf(noise_db / 20.0) * 3f32.sqrt();
        super::super::quiet::tone_over_noise(n, amp, noise, seed)
    }

    #[test]
    fn a_session_opened_mid_word_is_not_cut_before_its_first_speech_frame() {
        // A −20 dBFS voice from the first sample: the floor starts on it, so until a quieter
        // frame nothing counts as speech; the guess must not cut it by the full 20 dB.
        let mut seed = 7;
        let voice = signal(16_000, Some(-20.0), -80.0, &mut seed);
        let mut level = Leveller::new(InputLevel::default());
        let mut pcm = Vec::new();
        level.levelled_pcm(&voice, MARGIN_DB, &mut pcm);
        assert!(level.gain_db() >= 0.0, "gain {} dB", level.gain_db());
        assert!(
            level_db(&pcm[8_000..]) > -21.0,
            "{} dBFS",
            level_db(&pcm[8_000..])
        );
    }

    /// The level of 16-bit PCM, dBFS.
    fn level_db(pcm: &[i16]) -> f32 {
        let e: f64 = pcm.iter().map(|&x| (f64::from(x) / 32768.0).powi(2)).sum();
        (10.0 * (e / pcm.len() as f64 + 1e-12).log10()) as f32
    }

    fn run(l: &mut Leveller, x: &[f32]) -> Vec<i16> {
        let mut out = Vec::new();
        for step in x.chunks(800) {
            l.extend_pcm(step, MARGIN_DB, &mut out);
        }
        out
    }

    #[test]
    fn a_quiet_voice_is_brought_to_the_target_level() {
        let mut seed = 1;
        let target = InputLevel::default().target_db;
        let mut l = Leveller::new(InputLevel::default());
        // A voice at −50 dBFS over a room at −85, far below the target.
        run(&mut l, &signal(8000, None, -85.0, &mut seed));
        // Before any speech its peak is guessed at the margin above the room's noise.
        let guess = (target + 85.0 - MARGIN_DB).min(40.0);
        assert!(
            (l.gain_db() - guess).abs() < 1.0,
            "gain {} dB before speech",
            l.gain_db()
        );
        let out = run(&mut l, &signal(48_000, Some(-50.0), -85.0, &mut seed));
        assert!(
            (l.gain_db() - (target + 50.0)).abs() < 0.5,
            "gain {} dB",
            l.gain_db()
        );
        let last = level_db(&out[out.len() - 1600..]);
        assert!((last - target).abs() < 0.5, "levelled to {last} dBFS");
        // A voice that becomes quieter is followed slowly: the peak falls 2 dB per second of
        // speech, and the gain rises with it.
        let mut l = Leveller::new(InputLevel::default());
        run(&mut l, &signal(8000, None, -85.0, &mut seed));
        run(&mut l, &signal(16_000, Some(-30.0), -85.0, &mut seed));
        assert!(
            (l.gain_db() - (target + 30.0)).abs() < 0.5,
            "gain {} dB",
            l.gain_db()
        );
        run(&mut l, &signal(32_000, Some(-50.0), -85.0, &mut seed));
        let followed = target + 34.0;
        assert!(
            (l.gain_db() - followed).abs() < 0.5,
            "gain {} dB after 2 s",
            l.gain_db()
        );
        // A loud voice is cut.
        let mut l = Leveller::new(InputLevel::default());
        run(&mut l, &signal(8000, None, -40.0, &mut seed));
        run(&mut l, &signal(1600, Some(-3.0), -40.0, &mut seed));
        assert!(
            (l.gain_db() - (target + 3.0)).abs() < 0.5,
            "gain {} dB",
            l.gain_db()
        );
    }

    #[test]
    fn the_gain_stops_at_its_cap() {
        let mut seed = 2;
        let mut l = Leveller::new(InputLevel::default());
        // A voice at −70 dBFS over a room at −99 (just above digital silence) would need 58 dB.
        run(&mut l, &signal(8000, None, -99.0, &mut seed));
        run(&mut l, &signal(64_000, Some(-70.0), -99.0, &mut seed));
        assert_eq!(l.gain_db(), 40.0);
        let cut = InputLevel {
            max_cut_db: 3.0,
            ..InputLevel::default()
        };
        let mut l = Leveller::new(cut);
        run(&mut l, &signal(8000, None, -40.0, &mut seed));
        run(&mut l, &signal(16_000, Some(-3.0), -40.0, &mut seed));
        assert_eq!(l.gain_db(), -3.0);
    }

    #[test]
    fn a_louder_voice_is_cut_at_once_and_a_pause_changes_nothing() {
        let mut seed = 3;
        let target = InputLevel::default().target_db;
        let mut l = Leveller::new(InputLevel::default());
        run(&mut l, &signal(8000, None, -80.0, &mut seed));
        run(&mut l, &signal(48_000, Some(-42.0), -80.0, &mut seed));
        assert!(
            (l.gain_db() - (target + 42.0)).abs() < 0.5,
            "gain {} dB",
            l.gain_db()
        );
        // Ten seconds of the room: the gain holds (the noise is not raised).
        run(&mut l, &signal(160_000, None, -80.0, &mut seed));
        let held = target + 42.0;
        assert!(
            (l.gain_db() - held).abs() < 0.5,
            "gain {} dB after a pause",
            l.gain_db()
        );
        // Then a voice 30 dB louder: cut within a frame, so the PCM is clipped for at most
        // the first 10 ms.
        let out = run(&mut l, &signal(16_000, Some(-12.0), -80.0, &mut seed));
        assert!(
            (l.gain_db() - (target + 12.0)).abs() < 0.5,
            "gain {} dB",
            l.gain_db()
        );
        let clipped = out
            .iter()
            .position(|&x| x.unsigned_abs() >= 32_767)
            .map_or(0, |_| {
                out.iter().rposition(|&x| x.unsigned_abs() >= 32_767).unwrap_or(0) + 1
            });
        assert!(clipped <= 160, "clipped for {clipped} samples");
    }
}
