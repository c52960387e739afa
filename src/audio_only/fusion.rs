//! Fusion of the audio-only classifier with the phone recogniser ([`crate::recognise`], feature
//! `pocketsphinx`), on the recogniser's decoder thread, from the same mono audio.
//!
//! The two see different worlds: the recogniser's acoustic model was trained on human speech,
//! the classifier on synthetic (espeak-ng) speech, and each is poor where the other is good
//! (docs/microphone.md). Two mechanisms combine them, both turning the
//! classifier's frames into phones so that everything still goes through the one
//! phoneme-driven pipeline:
//!
//! * **Confidence gate.** The classifier's own confidence (its strongest viseme's share of
//!   the speech posterior, frame by frame) is averaged over the last seconds of speech.
//!   Where it is high the input is like the speech it was trained on, and its visemes (as
//!   phones) replace the recogniser's; where it is low the recogniser's phones are used. The
//!   choice switches with hysteresis and applies from the time it switched.
//! * **Closures.** Where the recogniser's phones are used and the classifier holds a closed
//!   mouth (`MMM`) for a while over which the recogniser has no p/b/m, an `M` is put there.
//!
//! The classifier's phones (not its closures) are moved [`CLASSIFIER_PHONE_LEAD_S`] earlier
//! than its frames: its class boundaries lag the phones that cause them.
//!
//! Everything here allocates only while an utterance grows (the decoder thread's own vectors),
//! never on the audio thread.

use super::{AudioOnly, AudioOnlyConfig, AudioOnlyError, AudioOnlyFrame, CoarseClass, HOP_S, PROFILED};
use crate::recognise::Phone;
use crate::viseme::Viseme;

/// Which of the two supplies the phones at a time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PhoneSource {
    Recogniser,
    Classifier,
}

/// Settings of the fusion ([`crate::recognise::RecogniserConfig`] carries them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FusionConfig {
    /// Gate thresholds on the averaged confidence: above `gate_high` the classifier's phones
    /// are used, below `gate_low` the recogniser's. `None` switches the gate off.
    pub gate: Option<(f32, f32)>,
    /// Speech frames (10 ms) the confidence is averaged over.
    pub gate_frames: u32,
    /// Closures: a classifier `MMM` at least this long with no recognised p/b/m over it
    /// becomes an `M`. `None` switches this off.
    pub closure_min_s: Option<f64>,
}

/// Speech frames the gate sees before it may choose the classifier.
const GATE_MIN_FRAMES: u64 = 100;

/// Where the gate chose the classifier, its phones are pushed this much earlier than the
/// frames they come from. The classifier was trained to reproduce the phoneme-driven model's
/// *output*, whose classes change some tens of ms after the phones that cause them (each
/// viseme rises from the phone's start); its class boundaries are therefore late as phone
/// boundaries, and pushing them unchanged into the same model delays the mouth a second time.
/// Measured with the classifier forced from the first speech frame (a build without the
/// 1 s wait, the classifier's frames shifted), at 200 ms, on the
/// espeak-ng calibration clips (the choice; docs/microphone.md, "Fusion with the classifier"): lead
/// 0 ms 68.1 %, 20 ms 72.4 %, 30 ms 74.2 %, 40 ms 74.6 %, 50 ms 74.3 %, 60 ms 73.7 %,
/// 80 ms 71.8 %, 120 ms 54.4 %; a lag of 40 ms gives 52.0 %. The phones are still pushed
/// only once their frames are classified: the lead moves them on the timeline, it needs no
/// audio ahead of them.
const CLASSIFIER_PHONE_LEAD_S: f64 = 0.04;

/// The ARPAbet phone a classifier viseme stands for: one of that viseme, but an open `AH` for
/// a schwa (whose viseme takes no part in the mouth classes, so it would show as a neighbour
/// or at rest).
pub(crate) fn phone_of_viseme(v: Viseme) -> Option<&'static str> {
    Some(match v {
        Viseme::Mmm => "M",
        Viseme::Aaa => "AE1",
        Viseme::Ahh | Viseme::Schwa => "AH1",
        Viseme::Ehh => "EH1",
        Viseme::Iee => "IY1",
        Viseme::Ohh => "AO1",
        Viseme::Uuu => "UW1",
        Viseme::Fff => "F",
        Viseme::Th => "TH",
        Viseme::Sss => "S",
        Viseme::Ssh => "SH",
        Viseme::Ttt => "T",
        Viseme::Gk => "K",
        Viseme::L => "L",
        Viseme::N => "N",
        Viseme::Rrr => "R",
        _ => return None,
    })
}

fn is_bilabial(symbol: &str) -> bool {
    matches!(symbol, "P" | "B" | "M")
}

/// The classifier's side: its phones and the gate, fed frame by frame.
#[derive(Debug)]
struct Track {
    config: FusionConfig,
    /// The classifier's phones since the open utterance began; the last one may still grow.
    phones: Vec<Phone>,
    /// The viseme of the last phone while it grows (`None` after a pause).
    growing: Option<Viseme>,
    /// The averaged confidence and the speech frames it has seen.
    confidence: f32,
    speech_frames: u64,
    source: PhoneSource,
    /// The source at the open utterance's start, and where it changed since.
    initial: PhoneSource,
    switches: Vec<(f64, PhoneSource)>,
}

/// The fusion state of one decoder thread.
#[derive(Debug)]
pub(crate) struct Fusion {
    estimator: AudioOnly,
    track: Track,
    utterance_start_s: f64,
}

impl Fusion {
    /// A classifier for audio at `sample_rate` with `profiles` (the session's, so a
    /// calibration applies here too).
    pub(crate) fn new(
        sample_rate: u32,
        profiles: Option<super::Profiles>,
        config: FusionConfig,
    ) -> Result<Fusion, AudioOnlyError> {
        let mut c = AudioOnlyConfig {
            sample_rate,
            ..AudioOnlyConfig::default()
        };
        if let Some(p) = profiles {
            c.profiles = p;
        }
        Ok(Fusion {
            estimator: AudioOnly::new(c)?,
            track: Track {
                config,
                phones: Vec::new(),
                growing: None,
                confidence: 0.0,
                speech_frames: 0,
                source: PhoneSource::Recogniser,
                initial: PhoneSource::Recogniser,
                switches: Vec::new(),
            },
            utterance_start_s: 0.0,
        })
    }

    /// Whether the classifier is needed at all.
    pub(crate) fn enabled(&self) -> bool {
        self.track.config.gate.is_some() || self.track.config.closure_min_s.is_some()
    }

    /// Feeds the decoder's mono audio (the same samples, on the same clock).
    pub(crate) fn push_audio(&mut self, mono: &[f32]) {
        if !self.enabled() {
            return;
        }
        let track = &mut self.track;
        self.estimator.process(mono, |f| track.frame(f));
    }

    /// A new utterance begins at `start_s`: the classifier's older phones are the last
    /// utterance's (already pushed).
    pub(crate) fn start_utterance(&mut self, start_s: f64) {
        self.utterance_start_s = start_s;
        let t = &mut self.track;
        t.phones.retain(|p| p.start_s >= start_s);
        t.initial = t.source;
        t.switches.clear();
    }

    /// Where the classifier's phones have replaced the recogniser's so far in this utterance.
    #[cfg(test)]
    fn source(&self) -> PhoneSource {
        self.track.source
    }

    /// Rewrites the open utterance's recognised phones `phones` (in time order) into the
    /// fused ones: the classifier's where the gate chose it, closures added elsewhere.
    pub(crate) fn fuse(&self, phones: &mut Vec<Phone>) {
        let t = &self.track;
        let source_at = |time: f64| {
            t.switches
                .iter()
                .take_while(|(at, _)| *at <= time)
                .last()
                .map_or(t.initial, |(_, s)| *s)
        };
        let mid = |p: &Phone| 0.5 * (p.start_s + p.end_s);
        if t.initial == PhoneSource::Classifier || !t.switches.is_empty() {
            phones.retain(|p| source_at(mid(p)) == PhoneSource::Recogniser);
            let start = self.utterance_start_s;
            phones.extend(
                t.phones
                    .iter()
                    .filter(|p| p.start_s >= start && source_at(mid(p)) == PhoneSource::Classifier)
                    .map(|p| Phone {
                        symbol: p.symbol.clone(),
                        start_s: (p.start_s - CLASSIFIER_PHONE_LEAD_S).max(start),
                        end_s: (p.end_s - CLASSIFIER_PHONE_LEAD_S).max(start),
                    })
                    .filter(|p| p.end_s > p.start_s),
            );
            phones.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
            // At a switch the recogniser's last phone (kept by its midpoint) can run past the
            // classifier's first, which the lead moves earlier still. Overlapping phones would
            // make `publish`'s `clear_after` cut a pushed phone that is never pushed again.
            end_before_next(phones);
        }
        if let Some(min_s) = t.config.closure_min_s {
            for c in t.phones.iter().filter(|p| {
                p.symbol == "M"
                    && p.end_s - p.start_s >= min_s
                    && source_at(mid(p)) == PhoneSource::Recogniser
            }) {
                insert_closure(phones, c);
            }
        }
    }
}

/// Ends each of `phones` (sorted by start) no later than the next one starts, and drops the
/// phones that are left empty.
fn end_before_next(phones: &mut Vec<Phone>) {
    let mut next_start = f64::INFINITY;
    for p in phones.iter_mut().rev() {
        p.end_s = p.end_s.min(next_start);
        next_start = p.start_s;
    }
    phones.retain(|p| p.end_s > p.start_s);
}

/// Puts the closure `c` into `phones` unless a p/b/m already overlaps it; the phones it
/// covers are trimmed or dropped.
fn insert_closure(phones: &mut Vec<Phone>, c: &Phone) {
    let overlaps = |p: &Phone| p.start_s < c.end_s && p.end_s > c.start_s;
    if phones.iter().any(|p| overlaps(p) && is_bilabial(&p.symbol)) {
        return;
    }
    phones.retain(|p| !(p.start_s >= c.start_s && p.end_s <= c.end_s));
    for p in phones.iter_mut().filter(|p| overlaps(p)) {
        if p.start_s < c.start_s {
            p.end_s = c.start_s;
        } else {
            p.start_s = c.end_s;
        }
    }
    let at = phones.partition_point(|p| p.start_s < c.start_s);
    phones.insert(at, c.clone());
}

impl Track {
    fn frame(&mut self, f: &AudioOnlyFrame) {
        let half = 0.5 * f64::from(HOP_S);
        let speech = f.class != CoarseClass::Rest;
        if speech {
            self.gate(f);
        }
        // The frame's class decides (the classifier's figures are of its classes), and the
        // strongest viseme of that class shows it.
        let viseme = PROFILED
            .iter()
            .filter(|v| CoarseClass::of(**v) == Some(f.class))
            .max_by(|a, b| f.sources[a.index()].total_cmp(&f.sources[b.index()]))
            .copied();
        let symbol = viseme.filter(|_| speech).and_then(phone_of_viseme);
        match (symbol, viseme, self.phones.last_mut()) {
            (Some(s), Some(v), last) => match last {
                Some(last) if self.growing == Some(v) => last.end_s = f.time_s + half,
                _ => {
                    self.phones.push(Phone {
                        symbol: s.to_string(),
                        // Frame 0 is centred on the first sample: nothing starts before it.
                        start_s: (f.time_s - half).max(0.0),
                        end_s: f.time_s + half,
                    });
                    self.growing = Some(v);
                }
            },
            _ => self.growing = None,
        }
    }

    /// The confidence gate: a running mean over the first `gate_frames` speech frames (the
    /// choice from the start), then an exponential average with hysteresis.
    fn gate(&mut self, f: &AudioOnlyFrame) {
        let Some((low, high)) = self.config.gate else {
            return;
        };
        let silence = f.class_probs[0];
        let strongest = PROFILED
            .iter()
            .map(|v| f.sources[v.index()])
            .fold(0.0f32, f32::max);
        let c = strongest / (1.0 - silence).max(1e-3);
        self.speech_frames += 1;
        let n = self.config.gate_frames.max(1) as f32;
        let k = (self.speech_frames as f32).min(n);
        self.confidence += (c - self.confidence) / k;
        let want = match self.source {
            _ if self.speech_frames < GATE_MIN_FRAMES => PhoneSource::Recogniser,
            PhoneSource::Recogniser if self.confidence > high => PhoneSource::Classifier,
            PhoneSource::Classifier if self.confidence < low => PhoneSource::Recogniser,
            s => s,
        };
        if want != self.source {
            self.source = want;
            if self.speech_frames <= u64::from(self.config.gate_frames) && self.switches.is_empty() {
                // Still the first average: the choice holds from the start of the utterance.
                self.initial = want;
            } else {
                self.switches.push((f.time_s, want));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phoneme::{parse_symbol, Alphabet};
    use crate::viseme::viseme_for;

    #[test]
    fn each_classifier_viseme_stands_for_a_phone_of_that_viseme() {
        for v in PROFILED {
            let s = phone_of_viseme(v).expect("a phone");
            let phone = parse_symbol(s, Alphabet::Arpabet).expect("ARPAbet");
            let shown = if v == Viseme::Schwa { Viseme::Ahh } else { v };
            assert_eq!(viseme_for(&phone), shown, "{s}");
        }
    }

    fn phone(symbol: &str, start_s: f64, end_s: f64) -> Phone {
        Phone {
            symbol: symbol.into(),
            start_s,
            end_s,
        }
    }

    #[test]
    fn a_closure_replaces_what_it_covers_unless_a_bilabial_is_there() {
        let mut p = vec![
            phone("AA", 0.0, 0.2),
            phone("T", 0.2, 0.25),
            phone("IY", 0.25, 0.5),
        ];
        insert_closure(&mut p, &phone("M", 0.18, 0.3));
        assert_eq!(
            p,
            vec![
                phone("AA", 0.0, 0.18),
                phone("M", 0.18, 0.3),
                phone("IY", 0.3, 0.5)
            ]
        );
        let mut q = vec![
            phone("AA", 0.0, 0.2),
            phone("B", 0.2, 0.25),
            phone("IY", 0.25, 0.5),
        ];
        let before = q.clone();
        insert_closure(&mut q, &phone("M", 0.18, 0.3));
        assert_eq!(q, before);
    }

    fn frames_of(mono: &[f32], config: FusionConfig) -> Fusion {
        let mut f = Fusion::new(16_000, None, config).expect("fusion");
        f.push_audio(mono);
        f
    }

    #[test]
    fn the_gate_follows_the_classifier_confidence() {
        // The committed espeak-ng calibration clip: the classifier's own kind of speech.
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/speech/ao_f5_cal.wav");
        let audio = crate::formats::read_wav(path).expect("wav");
        assert_eq!(audio.sample_rate, 16_000);
        let gate = |low, high| FusionConfig {
            gate: Some((low, high)),
            gate_frames: 200,
            closure_min_s: None,
        };
        let f = frames_of(&audio.samples, gate(0.5, 0.6));
        assert_eq!(f.source(), PhoneSource::Classifier);
        assert!(f.track.phones.len() > 5, "{:?}", f.track.phones);
        let mut recognised = vec![phone("AA", 0.5, 0.6)];
        f.fuse(&mut recognised);
        // The classifier's phones, each moved earlier by the lead (none starts before the
        // utterance).
        let led: Vec<Phone> = f
            .track
            .phones
            .iter()
            .map(|p| {
                let at = |t: f64| (t - CLASSIFIER_PHONE_LEAD_S).max(0.0);
                phone(&p.symbol, at(p.start_s), at(p.end_s))
            })
            .collect();
        assert!(led.iter().any(|p| p.start_s > 0.0), "{led:?}");
        assert_eq!(recognised, led);
        // A lead, not a lag: every phone starts before its frames did, unless clamped at the
        // utterance's start.
        for (fused, source) in recognised.iter().zip(&f.track.phones) {
            assert!(
                fused.start_s < source.start_s || fused.start_s == 0.0,
                "{fused:?} from {source:?}"
            );
        }
        // A threshold it cannot reach keeps the recogniser's phones as they are.
        let f = frames_of(&audio.samples, gate(1.5, 1.6));
        assert_eq!(f.source(), PhoneSource::Recogniser);
        let mut recognised = vec![phone("AA", 0.5, 0.6)];
        f.fuse(&mut recognised);
        assert_eq!(recognised, vec![phone("AA", 0.5, 0.6)]);
    }

    #[test]
    fn phones_at_a_switch_end_before_the_next_starts() {
        // The recogniser's AA and T kept by their midpoints before a switch at 1.0 s, and the
        // classifier's T led to 0.95 s: it started inside AA and before the recogniser's T.
        let mut phones = vec![
            phone("AA", 0.90, 0.98),
            phone("T", 0.95, 1.01),
            phone("T", 0.98, 1.01),
        ];
        end_before_next(&mut phones);
        assert_eq!(
            phones,
            vec![
                phone("AA", 0.90, 0.95),
                phone("T", 0.95, 0.98),
                phone("T", 0.98, 1.01)
            ]
        );
        // A phone left empty goes.
        let mut phones = vec![phone("AA", 0.5, 0.7), phone("M", 0.5, 0.6)];
        end_before_next(&mut phones);
        assert_eq!(phones, vec![phone("M", 0.5, 0.6)]);
    }
}
