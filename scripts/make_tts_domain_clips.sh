#!/usr/bin/env bash
# Synthetic speech for measuring a human/synthetic domain gate (examples/domain_features.rs):
# eight sentences (not any evaluation set's text) by eight espeak-ng voices, five flite voices
# and festival's HTS voice cmu_us_slt_arctic_hts, each resampled to 16 kHz mono 16-bit by sox
# (with its default dither, so pauses are not exact zeros), into a gitignored cache.
# Needs Debian espeak-ng, flite, festival, festvox-us-slt-hts, sox.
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
to16k() { sox -q "$1" -r 16000 -c 1 -b 16 "$2"; }
i=0
for s in "${sentences[@]}"; do
    i=$((i + 1))
    for v in kal kal16 awb rms slt; do
        flite -voice "$v" -t "$s" -o "$tmp/x.wav" && to16k "$tmp/x.wav" "$out/flite_${v}_$i.wav"
    done
    echo "$s" >"$tmp/t.txt"
    text2wave -eval '(voice_cmu_us_slt_arctic_hts)' "$tmp/t.txt" -o "$tmp/x.wav" 2>/dev/null \
        && to16k "$tmp/x.wav" "$out/festival_slt_$i.wav"
    for v in en-us+m1 en-us+f2 en-gb en-us+m4 en-us+f4 en-gb-x-rp+m2 en-us+klatt en-029; do
        espeak-ng -v "$v" -w "$tmp/x.wav" "$s" && to16k "$tmp/x.wav" "$out/espeak_${v//+/_}_$i.wav"
    done
done
echo "$out"
