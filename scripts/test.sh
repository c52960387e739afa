#!/usr/bin/env bash
# The README's test command: on a fresh Debian machine with only Rust, installs the Debian
# packages the tests need (once; as root, or through sudo) and runs every test of the workspace:
# first on the default features, then the tests of the PocketSphinx recogniser and aligner and of
# the CLI's `align`, which need the `pocketsphinx` (and the tools' `espeak`) features.
#
#   bash scripts/test.sh              # install what is missing, then both test runs
#   bash scripts/test.sh --install    # only install the packages (what .ci/run does before its gates)
#   bash scripts/test.sh -- ARGS…     # only cargo test --workspace --release ARGS (e.g. -- --test c_abi)
#   bash scripts/test.sh --feature-set   # prints the feature set of the second run
#
# The second run builds one feature set for both crates (FEATURE_SET: the recogniser and aligner,
# the devices, the tools' espeak-ng binding); .ci/run builds its demos with the same set
# (`-p lipsync -p lipsync-tools --features "$(bash scripts/test.sh --feature-set)"`), so that the
# runtime is compiled once for all of them.
# Packages: ALSA headers (the cpal feature), espeak-ng and its headers (test clips, the TTS
# example), sox (clip resampling), valgrind, gcc and g++ (the C ABI and C++ wrapper tests), Mono
# (the Unity binding's tests), Chromium (the browser preview test), PocketSphinx and its en-us
# model (the `pocketsphinx` feature: clippy and doc with --all-features link it, tests/recognise.rs),
# patchelf (scripts/package.sh gives the shipped PocketSphinx libraries RUNPATH $ORIGIN),
# pkg-config (the second run's `cpal` feature builds alsa-sys, whose build script asks it).
set -euo pipefail
cd "$(dirname "$0")/.."

FEATURE_SET=lipsync/pocketsphinx,lipsync/cpal,lipsync-tools/espeak,lipsync-tools/pocketsphinx
if [[ ${1:-} == --feature-set ]]; then
  echo "$FEATURE_SET"
  exit 0
fi

PACKAGES=(libasound2-dev libespeak-ng-dev espeak-ng sox valgrind gcc g++ mono-mcs mono-runtime chromium
  libpocketsphinx-dev pocketsphinx-en-us patchelf pkg-config)

install_packages() {
  local missing=() pkg
  for pkg in "${PACKAGES[@]}"; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
  done
  ((${#missing[@]})) || return 0
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    if ! command -v sudo >/dev/null 2>&1; then
      echo "scripts/test.sh: the tests need the Debian packages ${missing[*]}; installing them" >&2
      echo "  needs root, and this is not root and has no sudo. Run as root, or install them:" >&2
      echo "  apt-get install ${missing[*]}" >&2
      exit 1
    fi
    sudo=(sudo)
  fi
  echo "==> apt-get install ${missing[*]}"
  if ! "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq ||
    ! "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null; then
    echo "scripts/test.sh: could not install ${missing[*]} (root or sudo rights needed)" >&2
    exit 1
  fi
}

install_packages
if [[ ${1:-} == --install ]]; then
  exit 0
fi
if [[ ${1:-} == -- ]]; then
  shift
  echo "==> cargo test --workspace --release $*"
  exec cargo test --workspace --release "$@"
fi
echo "==> cargo test --workspace --release"
cargo test --workspace --release
# The tests that need PocketSphinx (Debian libpocketsphinx-dev, pocketsphinx-en-us): the
# recogniser, forced alignment, live text alignment, their C ABI (plain and under ASan+UBSan),
# the C++ microphone's engine choice, the CLI's `align` and `bake --text`, and the unit tests of
# both libraries that only exist with these features (--lib).
echo "==> cargo test --release -p lipsync -p lipsync-tools --features $FEATURE_SET (the recogniser and aligner tests)"
cargo test --release -p lipsync -p lipsync-tools --features "$FEATURE_SET" --lib \
  --test recognise --test align --test align_live --test c_decoded --test bindings_recogniser \
  --test cli_align
