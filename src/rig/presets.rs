//! Built-in retarget tables. Names and orders from `reference/rigs.md`.
//!
//! The mappings are hand-tuned starting points: each viseme already carries its typical jaw
//! opening, and the `jaw`/`lip` controls add to it. `Rest` maps to nothing (the neutral pose)
//! except where the rig has a rest/silence channel.

use super::{Builder, Rig, RigError, Source};
use crate::viseme::Viseme;

/// Preset names, as [`Rig::preset_names`] returns them.
pub(crate) const NAMES: &[&str] = &[
    "paper",
    "arkit",
    "oculus",
    "rpm",
    "vrm",
    "rhubarb",
    "preston-blair",
];

/// The 52 ARKit blendshapes in Unreal's `EARFaceBlendShape` order (0–51).
pub(crate) const ARKIT: [&str; 52] = [
    "eyeBlinkLeft",
    "eyeLookDownLeft",
    "eyeLookInLeft",
    "eyeLookOutLeft",
    "eyeLookUpLeft",
    "eyeSquintLeft",
    "eyeWideLeft",
    "eyeBlinkRight",
    "eyeLookDownRight",
    "eyeLookInRight",
    "eyeLookOutRight",
    "eyeLookUpRight",
    "eyeSquintRight",
    "eyeWideRight",
    "jawForward",
    "jawLeft",
    "jawRight",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthLeft",
    "mouthRight",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthShrugLower",
    "mouthShrugUpper",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
    "tongueOut",
];

/// Oculus/OpenXR 15, index order.
pub(crate) const OCULUS: [&str; 15] = [
    "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou",
];

/// Ready Player Me spellings of [`OCULUS`], same order.
pub(crate) const RPM: [&str; 15] = [
    "viseme_sil",
    "viseme_PP",
    "viseme_FF",
    "viseme_TH",
    "viseme_DD",
    "viseme_kk",
    "viseme_CH",
    "viseme_SS",
    "viseme_nn",
    "viseme_RR",
    "viseme_aa",
    "viseme_E",
    "viseme_I",
    "viseme_O",
    "viseme_U",
];

pub(crate) const VRM: [&str; 5] = ["aa", "ih", "ou", "ee", "oh"];

pub(crate) const RHUBARB: [&str; 9] = ["A", "B", "C", "D", "E", "F", "G", "H", "X"];

pub(crate) const PRESTON_BLAIR: [&str; 10] = ["AI", "E", "O", "U", "MBP", "FV", "L", "WQ", "etc", "rest"];

use Viseme as V;

const fn v(x: Viseme) -> Source {
    Source::Viseme(x)
}

/// (source, [(channel, weight)]) rows; a bilateral name `mouthSmile_` expands to
/// `mouthSmileLeft` and `mouthSmileRight`.
type Rows = &'static [(Source, &'static [(&'static str, f32)])];

const ARKIT_MAP: Rows = &[
    (
        v(V::Aaa),
        &[("jawOpen", 0.7), ("mouthLowerDown_", 0.3), ("mouthStretch_", 0.1)],
    ),
    (
        v(V::Ahh),
        &[
            ("jawOpen", 0.5),
            ("mouthLowerDown_", 0.25),
            ("mouthStretch_", 0.25),
        ],
    ),
    (
        v(V::Ehh),
        &[
            ("jawOpen", 0.35),
            ("mouthStretch_", 0.4),
            ("mouthSmile_", 0.15),
            ("mouthLowerDown_", 0.2),
        ],
    ),
    (
        v(V::Iee),
        &[
            ("jawOpen", 0.15),
            ("mouthSmile_", 0.5),
            ("mouthStretch_", 0.4),
            ("mouthUpperUp_", 0.1),
        ],
    ),
    (
        v(V::Ohh),
        &[("jawOpen", 0.4), ("mouthFunnel", 0.6), ("mouthPucker", 0.3)],
    ),
    (
        v(V::Uuu),
        &[("jawOpen", 0.15), ("mouthPucker", 0.8), ("mouthFunnel", 0.4)],
    ),
    (
        v(V::Schwa),
        &[("jawOpen", 0.3), ("mouthLowerDown_", 0.1), ("mouthStretch_", 0.1)],
    ),
    // Bilabial closure: lips pressed over a jaw that is nearly shut. ARKit's `mouthClose`
    // closes the lips *relative to the jaw* (Apple: "closure of the lips independent of jaw
    // position"): on a conforming rig it only cancels `jawOpen`, and above it the lips pass
    // through each other. So it comes with the same `jawOpen`, and the press and roll shapes
    // carry the seal. Every row keeps `mouthClose <= jawOpen`, so any blend of rows does
    // (`tests/rig_conventions.rs`).
    (
        v(V::Mmm),
        &[
            ("jawOpen", 0.15),
            ("mouthClose", 0.15),
            ("mouthPress_", 0.6),
            ("mouthRollLower", 0.15),
            ("mouthRollUpper", 0.15),
        ],
    ),
    // Labiodental: lower lip rolled under the upper teeth, upper lip raised.
    (
        v(V::Fff),
        &[
            ("jawOpen", 0.05),
            ("mouthRollLower", 0.6),
            ("mouthUpperUp_", 0.35),
            ("mouthShrugLower", 0.15),
        ],
    ),
    (
        v(V::Th),
        &[("jawOpen", 0.15), ("tongueOut", 0.5), ("mouthLowerDown_", 0.15)],
    ),
    (v(V::Ttt), &[("jawOpen", 0.15), ("mouthStretch_", 0.15)]),
    (
        v(V::Sss),
        &[
            ("jawOpen", 0.05),
            ("mouthStretch_", 0.35),
            ("mouthSmile_", 0.2),
            ("mouthUpperUp_", 0.15),
            ("mouthLowerDown_", 0.15),
        ],
    ),
    (
        v(V::Ssh),
        &[
            ("jawOpen", 0.1),
            ("mouthFunnel", 0.5),
            ("mouthPucker", 0.2),
            ("mouthShrugUpper", 0.2),
            ("mouthUpperUp_", 0.2),
            ("mouthLowerDown_", 0.2),
        ],
    ),
    (v(V::Gk), &[("jawOpen", 0.25), ("mouthStretch_", 0.1)]),
    (
        v(V::L),
        &[("jawOpen", 0.25), ("tongueOut", 0.1), ("mouthLowerDown_", 0.1)],
    ),
    (v(V::N), &[("jawOpen", 0.1), ("mouthStretch_", 0.1)]),
    (
        v(V::Rrr),
        &[("jawOpen", 0.15), ("mouthFunnel", 0.3), ("mouthPucker", 0.3)],
    ),
    (Source::Jaw, &[("jawOpen", 1.0)]),
    // No row for the JALI lip channel: it is lip *activity* (1 at a bilabial closure), which the
    // viseme rows already carry; as mouthUpperUp/mouthLowerDown it parted the lips at every
    // p/b/m (`tests/rig_conventions.rs`).
];

/// Oculus names; the RPM preset reuses it by index.
const OCULUS_MAP: Rows = &[
    (v(V::Rest), &[("sil", 1.0)]),
    (v(V::Aaa), &[("aa", 1.0)]),
    (v(V::Ahh), &[("aa", 0.7), ("E", 0.3)]),
    (v(V::Ehh), &[("E", 1.0)]),
    (v(V::Iee), &[("ih", 1.0)]),
    (v(V::Ohh), &[("oh", 1.0)]),
    (v(V::Uuu), &[("ou", 1.0)]),
    (v(V::Schwa), &[("E", 0.5), ("aa", 0.2)]),
    (v(V::Mmm), &[("PP", 1.0)]),
    (v(V::Fff), &[("FF", 1.0)]),
    (v(V::Th), &[("TH", 1.0)]),
    (v(V::Ttt), &[("DD", 1.0)]),
    (v(V::Sss), &[("SS", 1.0)]),
    (v(V::Ssh), &[("CH", 1.0)]),
    (v(V::Gk), &[("kk", 1.0)]),
    (v(V::L), &[("nn", 1.0)]),
    (v(V::N), &[("nn", 1.0)]),
    (v(V::Rrr), &[("RR", 1.0)]),
    (Source::Jaw, &[("aa", 0.4)]),
];

const VRM_MAP: Rows = &[
    (v(V::Aaa), &[("aa", 1.0)]),
    (v(V::Ahh), &[("aa", 0.7), ("ee", 0.2)]),
    (v(V::Ehh), &[("ee", 0.8), ("aa", 0.1)]),
    (v(V::Iee), &[("ih", 0.9)]),
    (v(V::Ohh), &[("oh", 0.9)]),
    (v(V::Uuu), &[("ou", 0.9)]),
    (v(V::Schwa), &[("aa", 0.3), ("ee", 0.2)]),
    (v(V::Fff), &[("ih", 0.2), ("ou", 0.1)]),
    (v(V::Th), &[("ih", 0.2), ("aa", 0.1)]),
    (v(V::Ttt), &[("ih", 0.25)]),
    (v(V::Sss), &[("ih", 0.4)]),
    (v(V::Ssh), &[("ou", 0.5), ("ih", 0.1)]),
    (v(V::Gk), &[("aa", 0.25)]),
    (v(V::L), &[("aa", 0.25)]),
    (v(V::N), &[("ih", 0.15)]),
    (v(V::Rrr), &[("ou", 0.4)]),
    (Source::Jaw, &[("aa", 0.4)]),
];

/// Rhubarb's shape table: A closed (P B M), B clenched (most consonants, EE), C open (EH AE),
/// D wide (AA), E slightly rounded (AO ER), F puckered (UW OW W), G F/V, H long L, X idle.
const RHUBARB_MAP: Rows = &[
    (v(V::Rest), &[("X", 1.0)]),
    (v(V::Aaa), &[("D", 1.0)]),
    (v(V::Ahh), &[("C", 1.0)]),
    (v(V::Ehh), &[("C", 1.0)]),
    (v(V::Iee), &[("B", 1.0)]),
    (v(V::Ohh), &[("E", 1.0)]),
    (v(V::Uuu), &[("F", 1.0)]),
    (v(V::Schwa), &[("C", 0.6)]),
    (v(V::Mmm), &[("A", 1.0)]),
    (v(V::Fff), &[("G", 1.0)]),
    (v(V::Th), &[("B", 1.0)]),
    (v(V::Ttt), &[("B", 1.0)]),
    (v(V::Sss), &[("B", 1.0)]),
    (v(V::Ssh), &[("B", 1.0), ("F", 0.3)]),
    (v(V::Gk), &[("B", 1.0)]),
    (v(V::L), &[("H", 1.0)]),
    (v(V::N), &[("B", 1.0)]),
    (v(V::Rrr), &[("E", 1.0)]),
    (Source::Jaw, &[("C", 0.3)]),
];

/// Papagayo-style Preston Blair: vowels by openness, W and rounded vowels share U/WQ.
const PRESTON_BLAIR_MAP: Rows = &[
    (v(V::Rest), &[("rest", 1.0)]),
    (v(V::Aaa), &[("AI", 1.0)]),
    (v(V::Ahh), &[("AI", 0.8)]),
    (v(V::Ehh), &[("E", 1.0)]),
    (v(V::Iee), &[("E", 0.8)]),
    (v(V::Ohh), &[("O", 1.0)]),
    (v(V::Uuu), &[("U", 0.7), ("WQ", 0.5)]),
    (v(V::Schwa), &[("etc", 0.5), ("AI", 0.3)]),
    (v(V::Mmm), &[("MBP", 1.0)]),
    (v(V::Fff), &[("FV", 1.0)]),
    (v(V::Th), &[("L", 0.6), ("etc", 0.4)]),
    (v(V::Ttt), &[("etc", 1.0)]),
    (v(V::Sss), &[("etc", 1.0)]),
    (v(V::Ssh), &[("etc", 0.7), ("WQ", 0.3)]),
    (v(V::Gk), &[("etc", 1.0)]),
    (v(V::L), &[("L", 1.0)]),
    (v(V::N), &[("etc", 1.0)]),
    (v(V::Rrr), &[("etc", 0.6), ("WQ", 0.4)]),
    (Source::Jaw, &[("AI", 0.3)]),
];

fn from_rows(name: &str, channels: &[&str], rows: Rows, rename: Option<&[&str]>) -> Result<Rig, RigError> {
    let mut b = Builder::new(name, channels.iter().map(|c| c.to_string()).collect())?;
    for (source, pairs) in rows {
        for (k, &(ch, w)) in pairs.iter().enumerate() {
            let at = format!("{name}.{source}[{k}]");
            let ch = match rename {
                // Same order, different spelling: map through the Oculus index.
                Some(names) => OCULUS
                    .iter()
                    .position(|o| *o == ch)
                    .and_then(|i| names.get(i).copied())
                    .unwrap_or(ch),
                None => ch,
            };
            if let Some(stem) = ch.strip_suffix('_') {
                b.add(&at, *source, &format!("{stem}Left"), w)?;
                b.add(&at, *source, &format!("{stem}Right"), w)?;
            } else {
                b.add(&at, *source, ch, w)?;
            }
        }
    }
    b.finish()
}

fn paper() -> Result<Rig, RigError> {
    let channels: Vec<&str> = super::Source::ALL.iter().map(|s| s.name()).collect();
    let entries: Vec<(Source, &str, f32)> = super::Source::ALL.iter().map(|s| (*s, s.name(), 1.0)).collect();
    Rig::from_table("paper", &channels, &entries)
}

pub(crate) fn build(name: &str) -> Result<Rig, RigError> {
    match name.to_ascii_lowercase().as_str() {
        "paper" => paper(),
        "arkit" => from_rows("arkit", &ARKIT, ARKIT_MAP, None),
        "oculus" | "openxr" => from_rows("oculus", &OCULUS, OCULUS_MAP, None),
        "rpm" | "readyplayerme" => from_rows("rpm", &RPM, OCULUS_MAP, Some(&RPM)),
        "vrm" => from_rows("vrm", &VRM, VRM_MAP, None),
        "rhubarb" => from_rows("rhubarb", &RHUBARB, RHUBARB_MAP, None),
        "preston-blair" | "prestonblair" | "preston_blair" => {
            from_rows("preston-blair", &PRESTON_BLAIR, PRESTON_BLAIR_MAP, None)
        }
        _ => Err(RigError::UnknownPreset {
            name: name.to_string(),
        }),
    }
}
