#!/usr/bin/env bash
# Speech clips for the audio-only mode (src/audio_only): held-out test voices, committed, and a
# larger training set for the default profiles, not committed.
#
#   scripts/make_audio_only_clips.sh              write the held-out clips ao_*.{wav,tsv,words.tsv}
#                                                 into tests/data/speech/
#   scripts/make_audio_only_clips.sh --train DIR  write the training clips into DIR (voices and
#                                                 texts disjoint from every committed clip)
#   scripts/make_audio_only_clips.sh --train-extra DIR
#                                                 more training voices (en-us+m5 m8, en+m2 m4 f1
#                                                 f4; 150/175/200 wpm), and the --train voices at
#                                                 pitch 25 and 75 (175 wpm)
#   scripts/make_audio_only_clips.sh --train-more DIR
#                                                 40 more espeak-ng voice variants (en-us+Adam …
#                                                 en-us+klatt3), ten more texts, 150/200 wpm
#   scripts/make_audio_only_clips.sh --train-warp DEST SRC...
#                                                 speed-perturbed copies of the clips in each SRC
#                                                 (sox speed 1.12 and 0.92: formants, pitch and
#                                                 tempo scaled together, timings rescaled), as
#                                                 speech recognisers train (Ko et al. 2015)
#
# Needs: a C compiler, espeak-ng + libespeak-ng-dev, sox. Same pipeline as make_test_clips.sh:
# scripts/espeak_phonemes.c at 22050 Hz with phoneme events, sox to 16 kHz mono 16-bit.
# The built-in profiles: the three training sets (980 clips, 56 voices) and their warped copies
# (1960 clips) feed `cargo run --release --example audio_only_eval -- --fit TRAIN EXTRA MORE WARP`,
# which regenerates src/audio_only/default_profiles.json (about 6 minutes on 2 cores):
#   for s in train train-extra train-more; do scripts/make_audio_only_clips.sh --$s /tmp/ao/$s; done
#   scripts/make_audio_only_clips.sh --train-warp /tmp/ao/warp /tmp/ao/train /tmp/ao/train-extra /tmp/ao/train-more
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MODE=test
DEST="$ROOT/tests/data/speech"
case "${1:-}" in
  "") ;;
  --train) MODE=train; DEST="${2:?usage: $0 --train DIR}" ;;
  --train-extra) MODE=extra; DEST="${2:?usage: $0 --train-extra DIR}" ;;
  --train-more) MODE=more; DEST="${2:?usage: $0 --train-more DIR}" ;;
  --train-warp) MODE=warp; DEST="${2:?usage: $0 --train-warp DEST SRC...}"; shift 2
    [[ $# -gt 0 ]] || { echo "usage: $0 --train-warp DEST SRC..." >&2; exit 2; } ;;
  -h|--help) sed -n '2,29p' "${BASH_SOURCE[0]}"; exit 0 ;;
  *) echo "usage: $0 [--train DIR | --train-extra DIR | --train-more DIR | --train-warp DEST SRC...]" >&2; exit 2 ;;
esac
if [[ $MODE == warp ]]; then
  command -v sox >/dev/null || { echo "error: sox not found" >&2; exit 1; }
  mkdir -p "$DEST"
  i=0
  for src in "$@"; do
    [[ -d $src ]] || { echo "error: $src is not a directory" >&2; exit 1; }
    for wav in "$src"/*.wav; do
      name="$(basename "$wav" .wav)" # train_*, extra_*, more_*: unique across the sets
      for f in 1.12 0.92; do
        out="$DEST/${name}_$f"
        sox -D "$wav" -r 16000 "$out.wav" speed "$f" rate -h 2>/dev/null
        for tsv in "${wav%.wav}.tsv" "${wav%.wav}.words.tsv"; do
          [[ -f $tsv ]] || continue
          awk -v f="$f" 'BEGIN { FS = OFS = "\t" } { $1 = sprintf("%.6f", $1 / f); $2 = sprintf("%.6f", $2 / f); print }' \
            "$tsv" >"$out${tsv#"${wav%.wav}"}"
        done
        i=$((i + 1))
      done
    done
  done
  echo "wrote $i warped training clips to $DEST"
  exit 0
fi
for tool in cc espeak-ng sox; do
  command -v "$tool" >/dev/null || { echo "error: $tool not found" >&2; exit 1; }
done
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
cc -std=c99 -O2 -Wall -Wextra -Werror "$ROOT/scripts/espeak_phonemes.c" -lespeak-ng -o "$TMP/espeak_phonemes"
mkdir -p "$DEST"

clip() { # name text voice rate [pitch]
  "$TMP/espeak_phonemes" "$2" "$3" "$4" "${5:-50}" 100 "$TMP/$1" 2>/dev/null
  sox -R -D "$TMP/$1.wav" -r 16000 -c 1 -b 16 -e signed-integer "$DEST/$1.wav" rate -h
  mv "$TMP/$1.tsv" "$TMP/$1.words.tsv" "$DEST/"
}

if [[ $MODE == test ]]; then
  # Held-out voices (never in the training set): a calibration clip and a test clip each.
  CAL_TEXT="Mom, see two fish on the wide shore."
  TEST_TEXT="Sue said the cheap red boat will float."
  for v in "m3|en-us+m3" "f5|en-us+f5"; do
    IFS='|' read -r tag voice <<<"$v"
    clip "ao_${tag}_cal" "$CAL_TEXT" "$voice" 175
    clip "ao_${tag}_test" "$TEST_TEXT" "$voice" 175
  done
  du -cb "$DEST"/ao_* | tail -1
  exit 0
fi

TEXTS=(
  "The quick brown fox jumps over the lazy dog."
  "She sells sea shells by the sea shore."
  "We will meet at noon near the old oak tree."
  "My father thought the water was too cold to swim."
  "Please pass the cheese and the fresh fish to me."
  "I feel happy when you move that heavy box."
  "Five wise owls sat on a roof in June."
  "Judge the beauty of the moon at night, Ruth."
  "Happy people seem to laugh at every joke."
  "Put the cup on the shelf above the map."
)
VOICES=(en-us+m1 en-us+m2 en-us+m4 en-us+m6 en-us+m7 en-us+f1 en-us+f2 en-us+f4 en+m1 en+f2)
RATES=(150 200)
PREFIX=train
if [[ $MODE == extra ]]; then
  # Never a variant of a test voice (en-us, en-us+f3, en-us+m3, en-us+f5).
  VOICES=(en-us+m5 en-us+m8 en+m2 en+m4 en+f1 en+f4)
  RATES=(150 175 200)
  PREFIX=extra
fi
if [[ $MODE == more ]]; then
  # Voice variants with other formants and pitch; none is a test voice, whisper or robot.
  TEXTS=(
    "The birch canoe slid on the smooth planks."
    "Glue the sheet to the dark blue background."
    "These days a chicken leg is a rare dish."
    "Rice is often served in round bowls."
    "The juice of lemons makes fine punch."
    "The box was thrown beside the parked truck."
    "Four hours of steady work faced us."
    "A large size in stockings is hard to sell."
    "Wipe the grease off his dirty face."
    "Mend the coat before you go out."
  )
  VOICES=()
  for v in Adam Alex Alicia Andrea Andy Annie aunty belinda benjamin boris caleb david Denis ed \
    edward Gene Henrique Hugo iven Jacky john Lee linda Marco max Michael Mike paul pedro quincy \
    rob robert steph Storm zac anika grandpa klatt klatt2 klatt3; do
    VOICES+=("en-us+$v")
  done
  PREFIX=more
fi
i=0
if [[ $MODE == more ]]; then
  for voice in "${VOICES[@]}"; do
    for t in "${TEXTS[@]}"; do
      rate=$((150 + 50 * (i % 2)))
      clip "${PREFIX}_$(printf %03d $i)" "$t" "$voice" "$rate"
      i=$((i + 1))
    done
  done
  echo "wrote $i training clips to $DEST"
  exit 0
fi
for voice in "${VOICES[@]}"; do
  for rate in "${RATES[@]}"; do
    for t in "${TEXTS[@]}"; do
      clip "${PREFIX}_$(printf %03d $i)" "$t" "$voice" "$rate"
      i=$((i + 1))
    done
  done
done
if [[ $MODE == extra ]]; then
  for voice in en-us+m1 en-us+m2 en-us+m4 en-us+m6 en-us+m7 en-us+f1 en-us+f2 en-us+f4 en+m1 en+f2; do
    for pitch in 25 75; do
      for t in "${TEXTS[@]}"; do
        clip "${PREFIX}_$(printf %03d $i)" "$t" "$voice" 175 "$pitch"
        i=$((i + 1))
      done
    done
  done
fi
echo "wrote $i training clips to $DEST"
