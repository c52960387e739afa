//! The aligner thread: each line's grammar searched over the audio as it arrives, the live
//! text aligner's [`DecoderLoop`].

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender};

use super::path::{read_path, Phone};
use super::{Control, Line, LiveAlignerConfig, LiveLine};
use crate::align::{AlignedPhone, AlignedWord, Alignment};
use crate::ffi::pocketsphinx::{Decoder, DecoderError, Segment};
use crate::recognise::{CepstralMean, Leveller};
use crate::stream::decoded::{to_pcm, DecoderLoop, Feed, DECODER_RATE};
use crate::stream::PhonemeInput;

/// A line being aligned.
struct Active {
    line: Line,
    /// Its utterance's first sample, at the decoder's rate (sample `k` is at `k / 16 kHz`).
    start: u64,
    /// Decoder-rate samples still to pass before the line's start (the converter's lag: the
    /// line started at input the converter has not yet handed out).
    skip: u64,
    pushed: Vec<Phone>,
    settled_s: Vec<f64>,
}

pub(super) struct Worker {
    pub decoder: Decoder,
    pub phonemes: PhonemeInput,
    pub lines: Receiver<Control>,
    pub done: Sender<LiveLine>,
    /// Feature frames per second.
    pub frate: f64,
    /// Input frames per step.
    pub chunk: usize,
    /// The audio consumed most recently (at the decoder's rate), for a line whose text comes
    /// after its start.
    pub history: VecDeque<f32>,
    pub history_cap: usize,
    /// The input level (the recogniser's), which follows all the audio, searched or not.
    pub level: Option<Leveller>,
    pub config: LiveAlignerConfig,
}

/// A 10 ms frame this far above the noise floor is speech, for the input level. The
/// recogniser's pause detector used 25 dB too until its margin was chosen again on dev ∪ dev2
/// (19 dB, `RecogniserConfig::quiet_margin_db`); the aligner's has not been measured at 19 dB,
/// so it keeps 25 (docs/alignment.md, "The input level" under "Live").
const SPEECH_MARGIN_DB: f32 = 25.0;

const RATE: f64 = DECODER_RATE as f64;

impl DecoderLoop for Worker {
    fn run(mut self, mut feed: Feed) {
        let mut pcm: Vec<i16> = Vec::with_capacity(self.history_cap.max(self.chunk));
        let mut segs: Vec<Segment> = Vec::new();
        let mut waiting: VecDeque<Line> = VecDeque::new();
        let mut active: Option<Active> = None;
        let in_rate = f64::from(feed.input_rate());
        while !feed.stopped() {
            // The flush request is read before the lines: a line sent before a flush is then
            // seen by the pass that serves it (the ticket's Acquire orders the send before it).
            let flush = feed.flush_ticket();
            for c in self.lines.try_iter() {
                match c {
                    Control::Line(l) => waiting.push_back(l),
                    Control::Cancel(t) => {
                        waiting.clear();
                        if active.take().is_some() {
                            let _ = self.decoder.end_utt();
                        }
                        let _ = self.phonemes.clear_after(t);
                    }
                }
            }
            // A line whose start has come ends the one in progress there and starts.
            if waiting.front().is_some_and(|l| l.start_frame <= feed.frames_in()) {
                if let Some(a) = active.take() {
                    // A line given late starts in audio the one in progress has searched:
                    // that one's phones end where the new line's search starts (its start,
                    // or as far back as the history reaches).
                    let history_from_s =
                        feed.frames_out().saturating_sub(self.history.len() as u64) as f64 / RATE;
                    let next_s = waiting
                        .front()
                        .map(|l| (l.start_frame as f64 / in_rate).max(history_from_s));
                    self.finish(a, &mut segs, &feed, next_s);
                }
                if let Some(line) = waiting.pop_front() {
                    match self.start(line, &mut pcm, &feed) {
                        Ok(a) => active = Some(a),
                        Err(_) => return feed.fail(),
                    }
                }
                continue;
            }
            let started = Instant::now();
            let avail = feed.available();
            // Stop at the next line's start, so that it starts there exactly.
            let want = match waiting.front() {
                Some(l) => self.chunk.min((l.start_frame - feed.frames_in()) as usize),
                None => self.chunk,
            };
            if avail < want && !(flush.is_some() && avail > 0) {
                if let Some(ticket) = flush {
                    // Everything pushed has been consumed: what the converter holds is heard,
                    // and the line in progress ends here.
                    let tail = feed.drain();
                    if self.hear(tail, active.as_mut(), &mut pcm).is_err() {
                        return feed.fail();
                    }
                    if let Some(a) = active.take() {
                        self.finish(a, &mut segs, &feed, None);
                    }
                    feed.step_done(started);
                    feed.flush_served(ticket);
                } else {
                    feed.waiting_for_audio(avail);
                }
                std::thread::sleep(Duration::from_millis(2));
                continue;
            }
            let block = feed.take(avail.min(want));
            if self.hear(block, active.as_mut(), &mut pcm).is_err() {
                return feed.fail();
            }
            if let Some(a) = active.as_mut() {
                self.decoder.segments(&mut segs);
                let partial = read_path(&a.line.words, &segs, self.frate, a.start as f64 / RATE);
                let now_s = feed.frames_in() as f64 / in_rate;
                self.publish(a, &partial.phones, now_s);
                let line_s = feed.frames_out().saturating_sub(a.start) as f64 / RATE;
                let heard_all = partial.all_words && partial.trailing_silence_s >= self.config.end_pause_s;
                if heard_all || line_s >= self.config.max_line_s {
                    if let Some(a) = active.take() {
                        self.finish(a, &mut segs, &feed, None);
                    }
                }
            }
            feed.step_done(started);
        }
        if active.is_some() {
            let _ = self.decoder.end_utt();
        }
    }
}

impl Worker {
    /// Remembers a block of decoder-rate audio and, when a line is being aligned, searches it.
    fn hear(
        &mut self,
        block: &[f32],
        active: Option<&mut Active>,
        pcm: &mut Vec<i16>,
    ) -> Result<(), DecoderError> {
        self.remember(block);
        if let Some(a) = active {
            let skip = (a.skip as usize).min(block.len());
            a.skip -= skip as u64;
            match self.level.as_mut() {
                Some(l) => {
                    l.hear(&block[..skip], SPEECH_MARGIN_DB);
                    l.levelled_pcm(&block[skip..], SPEECH_MARGIN_DB, pcm);
                }
                None => to_pcm(&block[skip..], pcm),
            }
            if !pcm.is_empty() {
                self.decode(pcm)?;
            }
        } else if let Some(l) = self.level.as_mut() {
            l.hear(block, SPEECH_MARGIN_DB);
        }
        Ok(())
    }

    /// Searches `pcm`; with [`CepstralMean::Adaptive`] the cepstral mean then moves to the
    /// running mean of what was heard, including it, for the next step.
    fn decode(&mut self, pcm: &[i16]) -> Result<(), DecoderError> {
        self.decoder.process(pcm)?;
        if matches!(self.config.cepstral_mean, CepstralMean::Adaptive { .. }) {
            self.decoder.update_cepstral_mean();
        }
        Ok(())
    }

    /// Keeps the last `history_cap` samples consumed.
    fn remember(&mut self, samples: &[f32]) {
        if self.history_cap == 0 {
            return;
        }
        let over = (self.history.len() + samples.len()).saturating_sub(self.history_cap);
        self.history.drain(..over.min(self.history.len()));
        let skip = samples.len().saturating_sub(self.history_cap);
        self.history.extend(&samples[skip..]);
    }

    /// Starts the line's utterance, searching first the audio already passed since its start
    /// (as much as the history holds).
    fn start(&mut self, line: Line, pcm: &mut Vec<i16>, feed: &Feed) -> Result<Active, DecoderError> {
        let start = line.start_frame * u64::from(DECODER_RATE) / u64::from(feed.input_rate());
        let now = feed.frames_out();
        let back = ((now - start.min(now)) as usize).min(self.history.len());
        self.decoder.set_jsgf_search("live", &line.grammar)?;
        self.decoder.start_utt()?;
        if back > 0 {
            let from = self.history.len() - back;
            self.history.make_contiguous();
            let past = &self.history.as_slices().0[from..];
            // Heard by the input level already: at the gain of now.
            match self.level.as_ref() {
                Some(l) => l.pcm_as_now(past, pcm),
                None => to_pcm(past, pcm),
            }
            self.decode(pcm)?;
        }
        let skip = start.saturating_sub(now);
        Ok(Active {
            line,
            start: if skip > 0 { start } else { now - back as u64 },
            skip,
            pushed: Vec::new(),
            settled_s: Vec::new(),
        })
    }

    /// Pushes what is new in `current` against what the session holds of this line: the first
    /// difference and everything after it is cut and pushed again.
    fn publish(&mut self, a: &mut Active, current: &[Phone], now_s: f64) {
        let same = a.pushed.iter().zip(current).take_while(|(x, y)| x == y).count();
        if same < a.pushed.len() {
            // If the session's queue is full, nothing is cut: the next step tries again.
            if self.phonemes.clear_after(a.pushed[same].start_s).is_err() {
                return;
            }
            a.pushed.truncate(same);
            a.settled_s.truncate(same);
        }
        for p in &current[same..] {
            if self.phonemes.push_phoneme(&p.symbol, p.start_s, p.end_s).is_ok() {
                a.pushed.push(p.clone());
                a.settled_s.push(now_s);
            }
        }
    }

    /// Ends the line's utterance: the final pass's path replaces the partial one where it
    /// found one, and the line is reported. With `until_s` (the next line's start, when that
    /// lies in audio this line has searched) the line ends there: its phones after it are cut,
    /// in the session too.
    fn finish(&mut self, mut a: Active, segs: &mut Vec<Segment>, feed: &Feed, until_s: Option<f64>) {
        let mut now_s = feed.frames_in() as f64 / f64::from(feed.input_rate());
        let offset_s = a.start as f64 / RATE;
        let ended = self.decoder.end_utt().is_ok();
        self.decoder.segments(segs);
        let mut last = read_path(&a.line.words, segs, self.frate, offset_s);
        let cut = until_s.filter(|&t| t < now_s);
        if let Some(cut_s) = cut {
            // The final path's phones after the cut are not pushed only to be cut.
            last.phones.retain(|p| p.start_s < cut_s);
        }
        let mut complete = ended && last.all_words;
        if complete {
            self.publish(&mut a, &last.phones, now_s);
            // A publish the session's full queue stopped leaves partial phones in place.
            complete = a.pushed == last.phones;
        }
        if let Some(cut_s) = cut {
            complete &= self.phonemes.clear_after(cut_s).is_ok();
            let kept = a.pushed.iter().take_while(|p| p.start_s < cut_s).count();
            complete &= kept == a.pushed.len();
            a.pushed.truncate(kept);
            a.settled_s.truncate(kept);
            if let Some(p) = a.pushed.last_mut() {
                p.end_s = p.end_s.min(cut_s);
            }
            now_s = cut_s.max(offset_s);
        }
        let mut words: Vec<AlignedWord> = Vec::new();
        let mut last_word = None;
        for p in &a.pushed {
            match words.last_mut() {
                Some(w) if last_word == Some(p.word) => w.end_s = p.end_s,
                _ => {
                    let w = &a.line.words[p.word];
                    words.push(AlignedWord {
                        word: w.word.clone(),
                        start_s: p.start_s,
                        end_s: p.end_s,
                        source: w.source,
                    });
                    last_word = Some(p.word);
                }
            }
        }
        let all_heard = words.len() == a.line.words.len();
        let line = LiveLine {
            id: a.line.id,
            start_s: offset_s,
            end_s: now_s,
            alignment: Alignment {
                phones: a
                    .pushed
                    .iter()
                    .map(|p| AlignedPhone {
                        symbol: p.symbol.clone(),
                        start_s: p.start_s,
                        end_s: p.end_s,
                        word: p.word,
                    })
                    .collect(),
                words,
                duration_s: now_s,
            },
            settled_s: a.settled_s,
            complete: complete && all_heard,
        };
        let _ = self.done.send(line);
    }
}

pub(super) fn decoder_args(a: &LiveAlignerConfig, rate: u32) -> Vec<(&'static str, String)> {
    let nfft = (0.025625 * f64::from(rate)).ceil() as u32;
    vec![
        ("-hmm", a.model_dir.join("en-us").to_string_lossy().into_owned()),
        // The decoder's dictionary holds only the phone words (as the offline aligner's).
        ("-dict", "/dev/null".into()),
        ("-samprate", rate.to_string()),
        ("-nfft", nfft.next_power_of_two().to_string()),
        ("-frate", a.frame_rate.to_string()),
        // Live, the mean can only be causal; it carries over from line to line.
        ("-cmn", "live".into()),
        // Every frame keeps its time (the front end's voice-activity detection drops frames).
        ("-remove_silence", "no".into()),
        // Acoustic scores of one frame in `score_every` (the rest reuse them): at 2, half the
        // cost for the same stability.
        ("-ds", a.score_every.to_string()),
        ("-topn", a.top_gaussians.to_string()),
        ("-fsgusefiller", "no".into()),
        ("-fsgusealtpron", "no".into()),
        ("-bestpath", "no".into()),
        ("-beam", format!("{:e}", a.beam)),
        ("-pbeam", format!("{:e}", a.beam)),
        ("-wbeam", format!("{:e}", a.beam.sqrt())),
        ("-backtrace", "no".into()),
    ]
}
