//! The Rust API's one error style: every public error is an enum with fields that implements
//! `std::error::Error`, and each validation names what it refused in those fields.

use std::error::Error;

use lipsync::analysis::{AnalyzerConfig, ConfigError as AnalyzerConfigError, ProfileError, VoiceProfile};
use lipsync::audio_only::AudioOnlyError;
use lipsync::bake::{BakeError, ModelConfig, ModelError};
use lipsync::coarticulation::{CoarticulationConfig, CoarticulationError, Influence};
use lipsync::expressive::{WeightRange, WeightRangeError};
use lipsync::formats::FormatError;
use lipsync::phoneme::{parse_symbol, Alphabet, PhonemeError};
use lipsync::rig::{Rig, RigError};
use lipsync::stream::{ConfigError, PushError, SampleError, SessionError};

#[test]
fn every_public_error_is_a_thread_safe_std_error() {
    fn check<E: Error + Send + Sync + 'static>() {}
    check::<AnalyzerConfigError>();
    check::<ProfileError>();
    check::<AudioOnlyError>();
    check::<BakeError>();
    check::<ModelError>();
    check::<CoarticulationError>();
    check::<WeightRangeError>();
    check::<FormatError>();
    check::<PhonemeError>();
    check::<RigError>();
    check::<ConfigError>();
    check::<PushError>();
    check::<SampleError>();
    check::<SessionError>();
}

#[test]
fn coarticulation_validation_names_the_parameter_and_its_range() {
    let mut c = CoarticulationConfig::default();
    c.offset_s = -0.5;
    match c.validate() {
        Err(CoarticulationError::OutOfRange {
            parameter,
            value,
            range,
        }) => {
            assert_eq!(parameter, "offset_s");
            assert_eq!(value, -0.5);
            assert_eq!(range, "0–2 s");
        }
        other => panic!("expected OutOfRange, got {other:?}"),
    }
    let mut c = CoarticulationConfig::default();
    c.influence.cc = f32::NAN;
    assert!(matches!(
        c.validate(),
        Err(CoarticulationError::OutOfRange {
            parameter: "influence cc",
            ..
        })
    ));
    assert_eq!(CoarticulationConfig::default().validate(), Ok(()));
}

#[test]
fn influence_parse_errors_say_which_part_is_wrong() {
    assert_eq!(
        Influence::parse("vv=0.5,zz=1"),
        Err(CoarticulationError::UnknownPair { key: "zz".into() })
    );
    assert_eq!(
        Influence::parse("vc"),
        Err(CoarticulationError::NotKeyValue { part: "vc".into() })
    );
    assert_eq!(
        Influence::parse("cv=much"),
        Err(CoarticulationError::NotANumber {
            key: "cv".into(),
            value: "much".into()
        })
    );
    let e = Influence::parse("vv=1.5").unwrap_err();
    assert!(matches!(
        e,
        CoarticulationError::OutOfRange { parameter: "influence vv", value, .. } if value == 1.5
    ));
    assert_eq!(e.to_string(), "influence vv = 1.5 must be within [0, 1]");
    let ok = Influence::parse("vv=0.1, cc=0.9").unwrap();
    assert_eq!((ok.vv, ok.cc), (0.1, 0.9));
}

#[test]
fn weight_and_profile_errors_carry_the_values() {
    let w = WeightRange {
        w_min: 0.8,
        w_neutral: 0.5,
        w_max: 1.0,
    };
    assert_eq!(
        w.validate(),
        Err(WeightRangeError::NotOrdered {
            w_min: 0.8,
            w_neutral: 0.5,
            w_max: 1.0
        })
    );
    let mut p = VoiceProfile::MALE;
    p.rms_high_db = f32::INFINITY;
    assert!(matches!(
        p.validate(),
        Err(ProfileError::NotFinite {
            field: "rms_high_db",
            ..
        })
    ));
    let mut p = VoiceProfile::FEMALE;
    p.f0_low_hz = p.f0_high_hz;
    assert!(matches!(p.validate(), Err(ProfileError::PitchOrder { .. })));
    // The analyzer keeps the profile's error as its source.
    let mut config = AnalyzerConfig::default();
    config.stats.voice = p;
    let e = config.validate().unwrap_err();
    assert!(matches!(
        e,
        AnalyzerConfigError::VoiceProfile(ProfileError::PitchOrder { .. })
    ));
    assert!(e.source().is_some_and(|s| s.is::<ProfileError>()));
}

#[test]
fn model_errors_wrap_their_cause() {
    let mut model = ModelConfig::default();
    model.coarticulation.stress_gain = 3.0;
    let e = model.validate().unwrap_err();
    assert!(matches!(
        e,
        ModelError::Coarticulation(CoarticulationError::OutOfRange {
            parameter: "stress_gain",
            ..
        })
    ));
    assert!(e.source().is_some_and(|s| s.is::<CoarticulationError>()));
}

#[test]
fn rig_errors_say_which_step_failed() {
    assert!(matches!(
        Rig::preset("arkit52x"),
        Err(RigError::UnknownPreset { name }) if name == "arkit52x"
    ));
    let e = Rig::from_json("{ not json").unwrap_err();
    assert!(matches!(e, RigError::Json { .. }), "{e:?}");
    assert!(e.at().starts_with("line 1 column"), "{e}");
    let e = Rig::from_json(r#"{"channels": ["a"], "map": {"AAA": [["b", 1.0]]}}"#).unwrap_err();
    assert!(matches!(e, RigError::Invalid { .. }), "{e:?}");
    let missing = "/nonexistent/lipsync/rig.json";
    assert!(matches!(
        Rig::from_preset_or_file(missing),
        Err(RigError::NotFound { arg }) if arg == missing
    ));
}

#[test]
fn phoneme_errors_locate_the_symbol() {
    let e = parse_symbol("QQ", Alphabet::Arpabet).unwrap_err();
    let PhonemeError::UnknownSymbol(u) = e else {
        panic!("expected UnknownSymbol, got {e:?}")
    };
    assert_eq!(u.symbol(), "QQ");
    assert_eq!(e.at(7).position(), 7);
    assert_eq!(e.alphabet(), Some(Alphabet::Arpabet));
}

#[test]
fn audio_only_errors_name_the_field_or_the_problem() {
    let mut config = lipsync::audio_only::AudioOnlyConfig::default();
    config.temperature = f32::NAN;
    assert!(matches!(
        config.validate(),
        Err(AudioOnlyError::Config {
            parameter: "temperature",
            ..
        })
    ));
    assert_eq!(
        lipsync::audio_only::Profiles::from_json("{").unwrap_err(),
        AudioOnlyError::Profiles(lipsync::audio_only::ProfilesProblem::Malformed)
    );
}

#[test]
fn a_rig_path_that_is_not_a_regular_file_is_refused_without_reading_it() {
    // /dev/zero would read forever; a directory is not a table.
    for special in ["/dev/zero", "/tmp"] {
        match Rig::from_preset_or_file(special) {
            Err(RigError::Read { path, message }) => {
                assert_eq!(path, special);
                assert!(message.contains("not a regular file"), "{message}");
            }
            other => panic!("{special}: expected a Read error, got {other:?}"),
        }
    }
}
