#!/usr/bin/env bash
# Builds the release library and lays out both engine bindings, header and library in place:
#
#   scripts/package.sh            # -> dist/unity/com.lipsync.runtime, dist/unreal/Lipsync
#   DIST=/tmp/out scripts/package.sh
#
# Only the current platform's library is built; the other platforms' slots are listed in
# dist/unity/com.lipsync.runtime/Plugins/README.md and the Unreal ThirdParty Build.cs, and are
# filled by running this script (or copying the library) on/for those targets.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
dist="${DIST:-$root/dist}"
target_dir="${CARGO_TARGET_DIR:-$root/target}"

# The runtime only (`-p lipsync`): the tools crate is not shipped to the engines.
cargo build --release -p lipsync --lib --manifest-path "$root/Cargo.toml"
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

cp "$root/bindings/README.md" "$dist/README-bindings.md"
echo "package.sh: wrote $unity and $unreal ($ue_platform)"
find "$dist" -name 'liblipsync*' -o -name 'lipsync*.dll' -o -name 'lipsync*.lib' | sort
