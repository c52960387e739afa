#!/usr/bin/env bash
# Checks what `LIPSYNC_FEATURES=pocketsphinx scripts/package.sh` laid out: that each packaged
# plugin library loads PocketSphinx from the package and makes a recogniser session from the
# packaged model, with nothing from the system's PocketSphinx, BLAS or LAPACK packages.
#
#   LIPSYNC_FEATURES=pocketsphinx scripts/package.sh && scripts/check_package.sh
#   DIST=/tmp/out scripts/check_package.sh
#
# For the Unity library (Plugins/x86_64/liblipsync.so) and the Unreal ones (lib/Linux: the static
# liblipsync.a with the shipped libpocketsphinx.so/libsphinxbase.so, and liblipsync.so), a C
# program is linked against the packaged files and run with an empty environment (no
# LD_LIBRARY_PATH): `ldd` must resolve libpocketsphinx.so, libsphinxbase.so and
# liblipsync_nolapack.so to the package's directory and load nothing from /usr/lib of
# PocketSphinx, BLAS or LAPACK; the program makes a recogniser session with "model_dir" set to the
# package's copy of the model (Unity Models~/pocketsphinx/en-us, Unreal
# Resources/pocketsphinx/en-us), pushes 0.5 s of silence and 2 s of a tone sweep, waits until the
# decoder thread has decoded it (lipsync_session_decoded_s), and requires the recognised phones to
# move the mouth (a sampled weight above 0.2). Also the licence files, and the sizes. Needs cc.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
dist="${DIST:-$root/dist}"
unity="$dist/unity/com.lipsync.runtime"
unreal="$dist/unreal/Lipsync"
third="$unreal/Source/ThirdParty/LipsyncLibrary"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "check_package.sh: FAIL: $*" >&2; exit 1; }

plugins="$unity/Plugins/x86_64"
ue_lib="$third/lib/Linux"
[[ -f "$plugins/liblipsync.so" && -f "$ue_lib/liblipsync.a" ]] || fail "no packaged libraries: run LIPSYNC_FEATURES=pocketsphinx scripts/package.sh first"
for f in "$plugins"/{libpocketsphinx,libsphinxbase,liblipsync_nolapack}.so{,.meta} "$ue_lib"/{liblipsync,libpocketsphinx,libsphinxbase,liblipsync_nolapack}.so \
         "$unity/Models~/pocketsphinx/en-us/en-us/mdef" "$unity/Models~/pocketsphinx/en-us/cmudict-en-us.dict" \
         "$unreal/Resources/pocketsphinx/en-us/en-us/mdef" "$unreal/Resources/pocketsphinx/en-us/cmudict-en-us.dict" \
         "$unity/Models~/pocketsphinx/en-us/LICENSE-pocketsphinx-en-us" "$unreal/Resources/pocketsphinx/en-us/LICENSE-pocketsphinx-en-us" \
         "$unity/Models~/pocketsphinx/LICENSE-pocketsphinx" "$unity/Models~/pocketsphinx/LICENSE-sphinxbase" \
         "$third/LICENSE-pocketsphinx" "$third/LICENSE-sphinxbase"; do
  [[ -f "$f" ]] || fail "missing $f"
done
# The phone LM is read only by the Rust RecogniserConfig::phone_lm, which no engine can set.
for f in "$unity/Models~/pocketsphinx/en-us/en-us-phone.lm.bin" "$unreal/Resources/pocketsphinx/en-us/en-us-phone.lm.bin"; do
  [[ ! -e "$f" ]] || fail "$f is shipped but nothing in the engines reads it"
done
for so in "$plugins"/*.so "$ue_lib"/*.so; do
  readelf -d "$so" | grep -q 'RUNPATH.*\[\$ORIGIN\]' || fail "$so has no RUNPATH \$ORIGIN"
  readelf -d "$so" | grep -q "SONAME.*\[$(basename "$so")\]" || fail "$so: its SONAME is not its name"
done

cat >"$work/recognise.c" <<'EOF'
/* A recogniser session from the packaged model: argv[1] is the model directory. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include "lipsync.h"

int main(int argc, char **argv) {
    if (argc != 2) return 2;
    char rec[4096];
    snprintf(rec, sizeof rec, "{\"model_dir\": \"%s\"}", argv[1]);
    lipsync_session *s = NULL;
    if (lipsync_session_new_recogniser("{\"sample_rate\": 16000, \"rig\": \"arkit\"}", rec, &s) != LIPSYNC_STATUS_OK) {
        fprintf(stderr, "recogniser: %s\n", lipsync_last_error());
        return 1;
    }
    /* 0.5 s of silence (the pause gate learns its floor from it), then a 2 s sweep: the sweep
     * must be decoded into phones that move the mouth, which runs the whole PocketSphinx search
     * (and would reach a stubbed BLAS/LAPACK routine if the search called one). */
    float block[160];
    for (int b = 0; b < 250; b++) {
        for (int i = 0; i < 160; i++) {
            double t = (b * 160 + i) / 16000.0 - 0.5;
            block[i] = t < 0 ? 0.0f : (float)(0.3 * sin(2 * 3.14159265358979 * (200 + 300 * t) * t));
        }
        if (lipsync_session_push_audio(s, block, 160) != LIPSYNC_STATUS_OK) return 1;
    }
    struct timespec ten_ms = {0, 10000000};
    for (int i = 0; i < 1000 && lipsync_session_decoded_s(s) < 2.4; i++) nanosleep(&ten_ms, NULL);
    double decoded = lipsync_session_decoded_s(s), delay = lipsync_session_output_delay_s(s);
    float w[64], peak = 0.0f;
    size_t n = lipsync_session_channel_count(s);
    for (double t = 0.5; t < decoded - delay && n <= 64; t += 1.0 / 60.0) {
        if (lipsync_session_sample(s, t, w, n) != LIPSYNC_STATUS_OK) return 1;
        for (size_t c = 0; c < n; c++) peak = w[c] > peak ? w[c] : peak;
    }
    lipsync_session_free(s);
    printf("recogniser from %s: decoded %.2f s of 2.5 s, output_delay_s %.3f, peak weight %.2f\n", argv[1], decoded,
           delay, peak);
    return decoded >= 2.4 && fabs(delay - 0.2) < 1e-9 && peak > 0.2f ? 0 : 1;
}
EOF
inc="$third/include"
cc -std=c99 -O1 -I"$inc" "$work/recognise.c" -L"$plugins" -Wl,-rpath,"$plugins" -llipsync -lm -o "$work/unity"
cc -std=c99 -O1 -I"$inc" "$work/recognise.c" "$ue_lib/liblipsync.a" -L"$ue_lib" -Wl,-rpath,"$ue_lib" \
  -lpocketsphinx -lsphinxbase -llipsync_nolapack -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc -o "$work/unreal"
cc -std=c99 -O1 -I"$inc" "$work/recognise.c" -L"$ue_lib" -Wl,-rpath,"$ue_lib" -llipsync -lm -o "$work/unreal-dynamic"
check_deps() {  # exe, the directory its PocketSphinx must come from
  local deps
  deps="$(env -i ldd "$1")"
  for name in libpocketsphinx.so libsphinxbase.so liblipsync_nolapack.so; do
    grep -q "^[[:space:]]*$name => $2/$name " <<<"$deps" || fail "$1: $name not from $2:"$'\n'"$deps"
  done
  if grep -Eq 'libpocketsphinx\.so\.3|libsphinxbase\.so\.3|libblas|liblapack|libgfortran' <<<"$deps"; then
    fail "$1 loads a system library it should not:"$'\n'"$deps"
  fi
}
check_deps "$work/unity" "$plugins"
check_deps "$work/unreal" "$ue_lib"
check_deps "$work/unreal-dynamic" "$ue_lib"
env -i "$work/unity" "$unity/Models~/pocketsphinx/en-us" || fail "the Unity library's recogniser"
env -i "$work/unreal" "$unreal/Resources/pocketsphinx/en-us" || fail "the Unreal static library's recogniser"
env -i "$work/unreal-dynamic" "$unreal/Resources/pocketsphinx/en-us" || fail "the Unreal shared library's recogniser"

du -sh "$plugins"/*.so "$ue_lib"/liblipsync.a "$unity/Models~/pocketsphinx" "$unreal/Resources/pocketsphinx" | sed 's/^/check_package.sh: /'
echo "check_package.sh: ok"
