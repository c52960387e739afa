#!/usr/bin/env bash
# Builds the release library and lays out both engine bindings, header and library in place:
#
#   scripts/package.sh            # -> dist/unity/com.lipsync.runtime, dist/unreal/Lipsync
#   DIST=/tmp/out scripts/package.sh
#   LIPSYNC_FEATURES=pocketsphinx scripts/package.sh   # with the recogniser and live text modes
#
# With `pocketsphinx` (Linux) the library links PocketSphinx and sphinxbase (Debian
# libpocketsphinx-dev/libsphinxbase-dev; their .a files are not position-independent, so they
# cannot go into liblipsync.so or an Unreal editor module), and the packages carry them:
# - libpocketsphinx.so and libsphinxbase.so (renamed, SONAMEs to match, so Unity takes them as
#   native plugins) beside liblipsync.so, every copy with RUNPATH $ORIGIN (patchelf), so they are
#   found there and never in /usr/lib;
# - liblipsync_nolapack.so in place of BLAS/LAPACK: Debian's sphinxbase needs them only for its
#   matrix routines (matrix.o: sposv_, spotrf_, ssymm_), which no PocketSphinx object calls
#   (`nm` on the .a files), so three stubs that abort with a message stand in for 11 MB of
#   reference BLAS/LAPACK plus libgfortran;
# - their licences (BSD-2-Clause, a few files under BSD-3 and other permissive notices: see the
#   files), beside the libraries;
# - the model (Debian pocketsphinx-en-us, BSD-2-Clause: en-us/ 6.4 MB, cmudict-en-us.dict 3.2 MB for
#   live text; not the phone LM en-us-phone.lm.bin, which only RecogniserConfig::phone_lm reads and
#   neither the C ABI nor the engines can turn on; from LIPSYNC_MODEL_DIR, default
#   /usr/share/pocketsphinx/model/en-us) with its licence, in Models~/pocketsphinx/en-us of the
#   Unity package (a `~` folder Unity does not import: copy it to
#   Assets/StreamingAssets/lipsync/pocketsphinx/en-us, where LipsyncDriver looks) and in
#   Resources/pocketsphinx/en-us of the Unreal plugin (where ULipsyncMicrophoneComponent looks;
#   Lipsync.Build.cs stages it as loose files).
# scripts/check_package.sh checks the result. Needs cc and patchelf (Debian `patchelf`).
#
# Only the current platform's library is built; the other platforms' slots are listed in
# dist/unity/com.lipsync.runtime/Plugins/README.md and the Unreal ThirdParty Build.cs, and are
# filled by running this script (or copying the library) on/for those targets.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
dist="${DIST:-$root/dist}"
target_dir="${CARGO_TARGET_DIR:-$root/target}"

# The runtime only (`-p lipsync`): the tools crate is not shipped to the engines.
features="${LIPSYNC_FEATURES:-}"
cargo build --release -p lipsync --lib --manifest-path "$root/Cargo.toml" ${features:+--features "$features"}
release="$target_dir/release"

case "$(uname -s)-$(uname -m)" in
  Linux-x86_64)  unity_slot="x86_64";  unity_lib="liblipsync.so";    ue_platform="Linux"; ue_libs="liblipsync.a liblipsync.so" ;;
  Linux-aarch64) unity_slot="arm64";   unity_lib="liblipsync.so";    ue_platform="LinuxArm64"; ue_libs="liblipsync.a liblipsync.so" ;;
  Darwin-*)      unity_slot="macOS";   unity_lib="liblipsync.dylib"; ue_platform="Mac";   ue_libs="liblipsync.a liblipsync.dylib" ;;
  MINGW*|MSYS*|CYGWIN*) unity_slot="x86_64"; unity_lib="lipsync.dll"; ue_platform="Win64"; ue_libs="lipsync.lib lipsync.dll lipsync.dll.lib" ;;
  *) echo "package.sh: unknown platform $(uname -s)-$(uname -m)" >&2; exit 1 ;;
esac

rm -rf "$dist/unity" "$dist/unreal"

# Unity: the package as is, plus the native library in its Plugins slot.
unity="$dist/unity/com.lipsync.runtime"
mkdir -p "$unity"
cp -R "$root/bindings/unity/." "$unity/"
mkdir -p "$unity/Plugins/$unity_slot"
cp "$release/$unity_lib" "$unity/Plugins/$unity_slot/"

# Unreal: the plugin, plus headers and libraries in the ThirdParty module.
unreal="$dist/unreal/Lipsync"
mkdir -p "$unreal"
cp -R "$root/bindings/unreal/Lipsync/." "$unreal/"
third="$unreal/Source/ThirdParty/LipsyncLibrary"
mkdir -p "$third/include" "$third/lib/$ue_platform"
cp "$root/include/lipsync.h" "$root/include/lipsync.hpp" "$root/include/lipsync_playback.hpp" \
  "$root/include/lipsync_microphone.hpp" "$third/include/"
for lib in $ue_libs; do
  cp "$release/$lib" "$third/lib/$ue_platform/"
done

# The recogniser: its libraries beside each plugin library, their licences, and the model (only
# in a build that has it).
if [[ ",$features," == *",pocketsphinx,"* ]]; then
  [[ "$(uname -s)" == Linux ]] || { echo "package.sh: shipping PocketSphinx is done for Linux only" >&2; exit 1; }
  command -v patchelf >/dev/null || { echo "package.sh: needs patchelf (apt-get install patchelf)" >&2; exit 1; }
  model="${LIPSYNC_MODEL_DIR:-/usr/share/pocketsphinx/model/en-us}"
  for f in en-us/mdef cmudict-en-us.dict; do
    [[ -e "$model/$f" ]] || { echo "package.sh: no $model/$f (Debian pocketsphinx-en-us, or set LIPSYNC_MODEL_DIR)" >&2; exit 1; }
  done
  licences=(/usr/share/doc/libpocketsphinx3/copyright /usr/share/doc/libsphinxbase3/copyright
            /usr/share/doc/pocketsphinx-en-us/copyright)
  for f in "${licences[@]}"; do
    [[ -f "$f" ]] || { echo "package.sh: no $f (the Debian packages' licence files)" >&2; exit 1; }
  done
  # The system's copies, by the SONAMEs liblipsync.so records.
  system_lib() { ldd "$release/liblipsync.so" | awk -v n="$1" '$1 == n { print $3 }'; }
  ps_so="$(system_lib libpocketsphinx.so.3)"
  sb_so="$(system_lib libsphinxbase.so.3)"
  [[ -f "$ps_so" && -f "$sb_so" ]] || { echo "package.sh: liblipsync.so does not load libpocketsphinx.so.3/libsphinxbase.so.3" >&2; exit 1; }
  libs="$(mktemp -d)"
  printf '%s\n' \
    '/* Stand-ins for the three BLAS/LAPACK routines Debian'"'"'s libsphinxbase links for its matrix' \
    ' * functions (matrix.c), which PocketSphinx never calls (scripts/package.sh). */' \
    '#include <stdio.h>' \
    '#include <stdlib.h>' \
    'static void unused(const char *name) {' \
    '    fprintf(stderr, "liblipsync_nolapack: %s called: sphinxbase'"'"'s matrix routines are not shipped\n", name);' \
    '    abort();' \
    '}' \
    'void sposv_(void) { unused("sposv_"); }' \
    'void spotrf_(void) { unused("spotrf_"); }' \
    'void ssymm_(void) { unused("ssymm_"); }' >"$libs/nolapack.c"
  cc -shared -fPIC -O2 -Wl,-soname,liblipsync_nolapack.so -o "$libs/liblipsync_nolapack.so" "$libs/nolapack.c"
  rm "$libs/nolapack.c"
  cp "$ps_so" "$libs/libpocketsphinx.so"
  cp "$sb_so" "$libs/libsphinxbase.so"
  cp "$release/liblipsync.so" "$libs/liblipsync.so"
  chmod u+w "$libs"/*.so
  # One change per patchelf call: patchelf 0.14 given --set-soname with --replace-needed wrote
  # the replacement as the SONAME.
  patchelf --set-soname libpocketsphinx.so "$libs/libpocketsphinx.so"
  patchelf --replace-needed libsphinxbase.so.3 libsphinxbase.so "$libs/libpocketsphinx.so"
  patchelf --set-soname libsphinxbase.so "$libs/libsphinxbase.so"
  patchelf --replace-needed libblas.so.3 liblipsync_nolapack.so "$libs/libsphinxbase.so"
  patchelf --remove-needed liblapack.so.3 "$libs/libsphinxbase.so"
  patchelf --replace-needed libpocketsphinx.so.3 libpocketsphinx.so "$libs/liblipsync.so"
  patchelf --replace-needed libsphinxbase.so.3 libsphinxbase.so "$libs/liblipsync.so"
  for so in "$libs"/*.so; do
    patchelf --set-rpath '$ORIGIN' "$so"
  done
  # Unity: the patched library and its three companions, each with a .meta like liblipsync.so's
  # (Linux x86_64 editor and player) and a fixed GUID.
  slot="$unity/Plugins/$unity_slot"
  for so in "$libs"/*.so; do
    name="$(basename "$so")"
    cp "$so" "$slot/$name"
    if [[ "$name" != liblipsync.so ]]; then
      guid="$(printf 'com.lipsync.runtime/Plugins/%s/%s' "$unity_slot" "$name" | md5sum | cut -c1-32)"
      sed "s/^guid: .*/guid: $guid/" "$slot/liblipsync.so.meta" >"$slot/$name.meta"
    fi
  done
  # Unreal: the companions beside the libraries (LipsyncLibrary.Build.cs links and stages them
  # when present), and the patched liblipsync.so for LIPSYNC_DYNAMIC=1.
  cp "$libs"/*.so "$third/lib/$ue_platform/"
  rm -r "$libs"
  for dest in "$unity/Models~/pocketsphinx/en-us" "$unreal/Resources/pocketsphinx/en-us"; do
    mkdir -p "$dest"
    cp -R "$model/en-us" "$model/cmudict-en-us.dict" "$dest/"
    cp /usr/share/doc/pocketsphinx-en-us/copyright "$dest/LICENSE-pocketsphinx-en-us"
  done
  for dest in "$unity/Models~/pocketsphinx" "$third"; do
    cp /usr/share/doc/libpocketsphinx3/copyright "$dest/LICENSE-pocketsphinx"
    cp /usr/share/doc/libsphinxbase3/copyright "$dest/LICENSE-sphinxbase"
  done
fi

cp "$root/bindings/README.md" "$dist/README-bindings.md"
echo "package.sh: wrote $unity and $unreal ($ue_platform)"
find "$dist" -name 'liblipsync*' -o -name 'lipsync*.dll' -o -name 'lipsync*.lib' -o -name 'libpocketsphinx.so' -o -name 'libsphinxbase.so' | sort
