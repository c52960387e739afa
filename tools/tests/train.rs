//! The profile trainer (`lipsync_tools::train::fit`): deterministic, learns its training speech,
//! refuses speechless input, and writes the one profiles JSON format the runtime loads.

use lipsync::audio_only::{AudioOnlyConfig, AudioOnlyError, Label, LabelledRecording, Profiles};
use lipsync_testkit::clips::{labels, load, score, speech_dir, Clip};
use lipsync_tools::train::{fit, fit_grouped};

fn clip(name: &str) -> Clip {
    load(&speech_dir(), name)
}

#[test]
fn fit_is_deterministic_and_learns_its_training_speech() {
    let clips = [clip("male_slow"), clip("female_slow")];
    let labs: Vec<Vec<Label>> = clips.iter().map(labels).collect();
    let recs: Vec<LabelledRecording<'_>> = clips.iter().zip(&labs).map(|(c, l)| c.recording(l)).collect();
    let a = fit(&recs).expect("fit");
    let b = fit(&recs).expect("fit again");
    assert_eq!(a, b, "two fits of the same speech differ");
    assert_ne!(a, Profiles::default());
    // The runtime loads what the trainer fitted, unchanged, through the one JSON format.
    assert_eq!(
        Profiles::from_json(&a.to_json()).expect("fitted profiles parse"),
        a
    );
    let config = {
        let mut c = AudioOnlyConfig::default();
        c.profiles = a;
        c
    };
    let s = score(&clips[0], &config);
    let own = s.speech_agree as f64 / s.speech as f64;
    assert!(own >= 0.75, "agreement on its own training clip {own:.3}");
    let silent = vec![0.0f32; 16_000];
    let none = [LabelledRecording {
        samples: &silent,
        sample_rate: 16_000,
        labels: &labs[0],
    }];
    assert!(matches!(fit(&none), Err(AudioOnlyError::Calibration(_))));
    let bad_rate = [LabelledRecording {
        samples: &silent,
        sample_rate: 1,
        labels: &labs[0],
    }];
    assert!(matches!(fit(&bad_rate), Err(AudioOnlyError::SampleRate(1))));
}

#[test]
fn copies_of_a_recording_in_one_group_are_held_out_together() {
    // Ten clips, each listed twice (a weighted fit): as their own groups (plain `fit`), the
    // trainer holds recordings 0 and 10 out for early stopping while their copies, 1 and 11,
    // are trained on; with one group per clip, both copies of clip 0 are held out instead.
    let names = [
        "male_slow",
        "female_slow",
        "ao_m3_cal",
        "ao_f5_cal",
        "male_fast",
        "female_fast",
        "kids_door",
        "quickstart",
        "sweep_1",
        "sweep_2",
    ];
    let clips: Vec<Clip> = names.iter().map(|n| clip(n)).collect();
    let labs: Vec<Vec<Label>> = clips.iter().map(labels).collect();
    let recs: Vec<LabelledRecording<'_>> = clips
        .iter()
        .zip(&labs)
        .flat_map(|(c, l)| [c.recording(l), c.recording(l)])
        .collect();
    let own: Vec<u32> = (0..recs.len() as u32).collect();
    let by_clip: Vec<u32> = (0..recs.len() as u32).map(|i| i / 2).collect();
    let plain = fit(&recs).expect("fit");
    assert_eq!(fit_grouped(&recs, &own).expect("fit, own groups"), plain);
    assert_ne!(fit_grouped(&recs, &by_clip).expect("fit, by clip"), plain);
}
