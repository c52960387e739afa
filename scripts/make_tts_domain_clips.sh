#!/usr/bin/env bash
# Synthetic speech for measuring a human/synthetic domain gate (examples/domain_features.rs):
# eight sentences (not any evaluation set's text; they are among the audio-only classifier's
# training sentences, and five of the espeak-ng voices, +m1 +f2 +m4 +f4 +klatt, are among its
# training voices) by eight espeak-ng voices, five flite voices and festival's HTS voice
# cmu_us_slt_arctic_hts, each resampled to 16 kHz mono 16-bit by sox (exact digital silence
# stays zero through the conversion; no dither, so every run writes the same clips), into a
# gitignored cache.
# Needs Debian espeak-ng, flite, festival, festvox-us-slt-hts, sox. Every synthesis is checked to
# have written audio: flite and espeak-ng fall back to another voice for a name they do not
# know, and text2wave exits 0 without writing when the festival voice is not installed.
#
# Usage: scripts/make_tts_domain_clips.sh [DIR]   (default <repo>/.cache/tts_domain)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${1:-"$repo/.cache/tts_domain"}
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sentences=(
    "The birch canoe slid on the smooth planks, and we watched it drift away."
    "Glue the sheet to the dark blue background before the paint dries."
    "It's easy to tell the depth of a well when you drop a stone into it."
    "These days a chicken leg is a rare dish, my friend told me yesterday."
    "Rice is often served in round bowls, with a little fish on the side."
    "The juice of lemons makes fine punch, but please do not spill it."
    "The box was thrown beside the parked truck, and nobody moved it for weeks."
    "Four hours of steady work faced us, so we started early in the morning."
)
to16k() { sox -D -q "$1" -r 16000 -c 1 -b 16 "$2"; }  # -D: no dither, so a clip is the same on every run
fail() { echo "make_tts_domain_clips.sh: $*" >&2; exit 1; }
# The voices, up front (the fallbacks would otherwise give another voice under this name).
flite_voices=$(flite -lv)
for v in kal kal16 awb rms slt; do
    grep -qw "$v" <<<"$flite_voices" || fail "flite has no voice $v (flite -lv: $flite_voices)"
done
[[ -d /usr/share/festival/voices/us/cmu_us_slt_arctic_hts ]] \
    || fail "festival's voice cmu_us_slt_arctic_hts is missing (apt-get install festvox-us-slt-hts)"
for v in m1 f2 m4 f4 klatt; do
    espeak-ng --voices=variant | grep -qw "$v" || fail "espeak-ng has no variant $v"
done
# Runs the synthesis command "$@" (which writes $tmp/x.wav) and converts its output to $1.
synth() {
    local dest=$1
    shift
    rm -f "$tmp/x.wav"
    "$@"
    [[ -s "$tmp/x.wav" ]] || fail "$* wrote no audio"
    to16k "$tmp/x.wav" "$dest"
}
i=0
for s in "${sentences[@]}"; do
    i=$((i + 1))
    for v in kal kal16 awb rms slt; do
        synth "$out/flite_${v}_$i.wav" flite -voice "$v" -t "$s" -o "$tmp/x.wav"
    done
    echo "$s" >"$tmp/t.txt"
    synth "$out/festival_slt_$i.wav" text2wave -eval '(voice_cmu_us_slt_arctic_hts)' "$tmp/t.txt" -o "$tmp/x.wav"
    for v in en-us+m1 en-us+f2 en-gb en-us+m4 en-us+f4 en-gb-x-rp+m2 en-us+klatt en-029; do
        synth "$out/espeak_${v//+/_}_$i.wav" espeak-ng -v "$v" -w "$tmp/x.wav" "$s"
    done
done
echo "$out"
