#!/usr/bin/env bash
# Builds the release library and lays out both engine bindings, header and library in place:
#
#   scripts/package.sh            # -> dist/unity/com.lipsync.runtime, dist/unreal/Lipsync
#   DIST=/tmp/out scripts/package.sh
#   LIPSYNC_FEATURES=pocketsphinx scripts/package.sh   # with the recogniser and live text modes
#
# With `pocketsphinx` the library links the system PocketSphinx (Debian libpocketsphinx-dev), and
# its model (Debian pocketsphinx-en-us, BSD-2-Clause: en-us/ 6.4 MB, en-us-phone.lm.bin 0.8 MB,
# cmudict-en-us.dict 3.2 MB for live text; from LIPSYNC_MODEL_DIR, default
# /usr/share/pocketsphinx/model/en-us) is copied to Models/pocketsphinx/en-us in both packages,
# with its licence: the microphone components pass that directory as `model_dir`.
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
cp "$root/include/lipsync.h" "$root/include/lipsync.hpp" "$root/include/lipsync_playback.hpp" "$third/include/"
for lib in $ue_libs; do
  cp "$release/$lib" "$third/lib/$ue_platform/"
done

# The recogniser's model beside each plugin (only in a build that has the recogniser).
if [[ ",$features," == *",pocketsphinx,"* ]]; then
  model="${LIPSYNC_MODEL_DIR:-/usr/share/pocketsphinx/model/en-us}"
  for dest in "$unity/Models/pocketsphinx/en-us" "$unreal/Resources/pocketsphinx/en-us"; do
    mkdir -p "$dest"
    cp -R "$model/en-us" "$model/en-us-phone.lm.bin" "$model/cmudict-en-us.dict" "$dest/"
    if [[ -f /usr/share/doc/pocketsphinx-en-us/copyright ]]; then
      cp /usr/share/doc/pocketsphinx-en-us/copyright "$dest/LICENSE-pocketsphinx-en-us"
    fi
  done
fi

cp "$root/bindings/README.md" "$dist/README-bindings.md"
echo "package.sh: wrote $unity and $unreal ($ue_platform)"
find "$dist" -name 'liblipsync*' -o -name 'lipsync*.dll' -o -name 'lipsync*.lib' | sort
