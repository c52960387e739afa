//! Parameters of the coarticulation model, each with the paper's value (or the design's) as
//! default, and switches for every rule.

/// Influence coefficients c by phoneme-type pair (§3.4): they scale the onset and offset between
/// neighbours when speech is fast. `c = 1` keeps the raw timings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Influence {
    /// Vowel followed by vowel.
    pub vv: f32,
    /// Vowel followed by consonant.
    pub vc: f32,
    /// Consonant followed by consonant.
    pub cc: f32,
    /// Consonant followed by vowel.
    pub cv: f32,
}

impl Default for Influence {
    fn default() -> Self {
        Self {
            vv: 0.8,
            vc: 0.4,
            cc: 0.2,
            cv: 0.4,
        }
    }
}

impl Influence {
    /// The same coefficient for every pair (the paper's Figure 5 uses 0.1, 0.5 and 1).
    pub const fn uniform(c: f32) -> Self {
        Self {
            vv: c,
            vc: c,
            cc: c,
            cv: c,
        }
    }

    /// The coefficient for a `from` → `to` pair (`true` = vowel).
    pub fn between(&self, from_vowel: bool, to_vowel: bool) -> f32 {
        match (from_vowel, to_vowel) {
            (true, true) => self.vv,
            (true, false) => self.vc,
            (false, false) => self.cc,
            (false, true) => self.cv,
        }
    }

    /// Parses `vv=0.8,vc=0.4,cc=0.2,cv=0.4` (any subset; the rest keep their defaults).
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut out = Self::default();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("influence '{part}' is not KEY=VALUE"))?;
            let v: f32 = value
                .trim()
                .parse()
                .map_err(|_| format!("influence {key}: '{value}' is not a number"))?;
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("influence {key}={v} is outside [0, 1]"));
            }
            match key.trim() {
                "vv" => out.vv = v,
                "vc" => out.vc = v,
                "cc" => out.cc = v,
                "cv" => out.cv = v,
                other => return Err(format!("unknown influence pair '{other}' (use vv, vc, cc, cv)")),
            }
        }
        Ok(out)
    }
}

/// When the influence coefficients apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FastSpeech {
    /// Where the measured speech rate exceeds [`CoarticulationConfig::fast_rate`] (the paper).
    Auto,
    /// Everywhere (as in the paper's Figure 5).
    Always,
    /// Never: raw onsets and offsets.
    Never,
}

/// The shape of each viseme's rise and fall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CurveShape {
    /// Eq. 3: quadratic ease-in `a²` up to the apex, ease-out `1 − b(2 − b)` after it.
    Paper,
    /// Smoothstep on both sides: zero slope at start, apex and end.
    Smooth,
}

/// Every rule can be switched off (each has a test that fails when it is).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Rules {
    /// Constraint: p b m close the lips fully, over their whole closure, winning over any
    /// overlapping open viseme.
    pub bilabial_closure: bool,
    /// Constraint: f v bring lip to teeth, winning over overlapping lip shapes.
    pub labiodental_contact: bool,
    /// Convention: lexically stressed vowels articulate more strongly.
    pub stressed_vowels: bool,
    /// Convention: the mouth relaxes to rest in pauses of at least `pause_min_s`.
    pub pause_relax: bool,
    /// Habit: neighbouring duplicates merge into one long viseme ("pop band" → one MMM).
    pub merge_duplicates: bool,
    /// Habit: tongue-only visemes (GK L N TTT) take their lip shape from their neighbours.
    pub tongue_only_neighbours: bool,
    /// Fast speech: h and t shorter than `reduction_threshold_s` are dropped, shorter vowels
    /// become Schwa.
    pub fast_speech_reduction: bool,
    /// The JALI-style jaw and lip output channels.
    pub jaw_lip: bool,
}

impl Default for Rules {
    fn default() -> Self {
        Self {
            bilabial_closure: true,
            labiodental_contact: true,
            stressed_vowels: true,
            pause_relax: true,
            merge_duplicates: true,
            tongue_only_neighbours: true,
            fast_speech_reduction: true,
            jaw_lip: true,
        }
    }
}

/// The coarticulation model's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[non_exhaustive]
pub struct CoarticulationConfig {
    /// Onset before a phoneme (Bailly: 120 ms).
    pub onset_s: f32,
    /// Offset after a phoneme (120 ms).
    pub offset_s: f32,
    /// Onset and offset of lip-heavy visemes (UUU OHH SSH; JALI: 150 ms).
    pub lip_heavy_onset_s: f32,
    /// Offset of lip-heavy visemes.
    pub lip_heavy_offset_s: f32,
    /// Where in the phoneme the apex sits (the text's 75 %, after Ito et al.).
    pub apex_fraction: f32,
    /// Influence coefficients for fast speech.
    pub influence: Influence,
    /// When they apply.
    pub fast_speech: FastSpeech,
    /// Speech faster than this many phonemes per second of speech counts as fast (12/s: ordinary
    /// conversational English runs at 10–12).
    pub fast_rate: f32,
    /// Width of the window the speech rate is measured over, centred on each phoneme.
    pub rate_window_s: f32,
    /// Fast-speech reduction threshold (prototype: 30 ms).
    pub reduction_threshold_s: f32,
    /// Gain on primary-stressed vowels (secondary stress gets half the boost).
    pub stress_gain: f32,
    /// Shortest gap between phonemes treated as a pause.
    pub pause_min_s: f32,
    /// Share of a neighbour's lip shape a tongue-only viseme carries.
    pub tongue_only_lip_share: f32,
    /// Curve shape.
    pub curve: CurveShape,
    /// Rule switches.
    pub rules: Rules,
}

impl Default for CoarticulationConfig {
    fn default() -> Self {
        Self {
            onset_s: 0.12,
            offset_s: 0.12,
            lip_heavy_onset_s: 0.15,
            lip_heavy_offset_s: 0.15,
            apex_fraction: 0.75,
            influence: Influence::default(),
            fast_speech: FastSpeech::Auto,
            fast_rate: 12.0,
            rate_window_s: 2.0,
            reduction_threshold_s: 0.03,
            stress_gain: 1.15,
            pause_min_s: 0.1,
            tongue_only_lip_share: 0.6,
            curve: CurveShape::Paper,
            rules: Rules::default(),
        }
    }
}

impl CoarticulationConfig {
    /// Checks that every duration is finite and non-negative and every fraction in range.
    pub fn validate(&self) -> Result<(), String> {
        let durations = [
            ("onset_s", self.onset_s),
            ("offset_s", self.offset_s),
            ("lip_heavy_onset_s", self.lip_heavy_onset_s),
            ("lip_heavy_offset_s", self.lip_heavy_offset_s),
            ("rate_window_s", self.rate_window_s),
            ("reduction_threshold_s", self.reduction_threshold_s),
            ("pause_min_s", self.pause_min_s),
        ];
        for (name, v) in durations {
            if !(v.is_finite() && (0.0..=2.0).contains(&v)) {
                return Err(format!("{name} = {v} must be within 0–2 s"));
            }
        }
        let i = &self.influence;
        for (name, v) in [("vv", i.vv), ("vc", i.vc), ("cc", i.cc), ("cv", i.cv)] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(format!("influence {name} = {v} must be within [0, 1]"));
            }
        }
        if !(self.apex_fraction.is_finite() && (0.0..=1.0).contains(&self.apex_fraction)) {
            return Err(format!(
                "apex_fraction = {} must be within [0, 1]",
                self.apex_fraction
            ));
        }
        if !(self.fast_rate.is_finite() && self.fast_rate > 0.0) {
            return Err(format!("fast_rate = {} must be positive", self.fast_rate));
        }
        if !(self.stress_gain.is_finite() && (0.5..=2.0).contains(&self.stress_gain)) {
            return Err(format!("stress_gain = {} must be within 0.5–2", self.stress_gain));
        }
        if !(self.tongue_only_lip_share.is_finite() && (0.0..=1.0).contains(&self.tongue_only_lip_share)) {
            return Err(format!(
                "tongue_only_lip_share = {} must be within [0, 1]",
                self.tongue_only_lip_share
            ));
        }
        Ok(())
    }
}
