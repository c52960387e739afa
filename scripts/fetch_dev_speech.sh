#!/usr/bin/env bash
# Fetches the development speech for the voicing work: the recordings under test/data/ in the
# PocketSphinx 5.1.1 source distribution on PyPI (real human speech, 16 kHz mono; one 8 kHz
# clip), checked against a pinned sha256, extracted, and the headerless .raw files (16 kHz s16le
# mono) converted to WAV. Nothing is committed: the cache is gitignored.
#
# These recordings are the only real speech the analyzer's voicing may be tuned on; see the
# README's "The analyzer" section and docs/analyzer.md for the held-out sets that are never tuned on.
#
# Usage: scripts/fetch_dev_speech.sh [CACHE_DIR]    (default: <repo>/.cache/dev_speech)
# Prints the directory holding the WAVs (CACHE_DIR/wav) on the last line.
# Needs: pip (PyPI), sha256sum, tar, sox (for the .raw files).
set -euo pipefail

VERSION=5.1.1
SDIST="pocketsphinx-${VERSION}.tar.gz"
SHA256=675778b309a22dfc9b7d37f7621976bba491d2a5f8c59696bd77fd6d07271355

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cache=${1:-"$repo/.cache/dev_speech"}
wav="$cache/wav"
mkdir -p "$cache"

if [[ ! -f "$cache/$SDIST" ]] || ! echo "$SHA256  $cache/$SDIST" | sha256sum -c --status; then
    rm -f "$cache/$SDIST"
    # `--no-binary pocketsphinx` (not `:all:`): the sdist of pocketsphinx itself, while the
    # build tools pip runs to read its metadata may come as wheels (`:all:` would compile
    # Cython from source first, for minutes).
    pip download --quiet --no-deps --no-binary pocketsphinx "pocketsphinx==${VERSION}" -d "$cache" >&2
fi
echo "$SHA256  $cache/$SDIST" | sha256sum -c --status || {
    echo "error: $cache/$SDIST does not match sha256 $SHA256" >&2
    exit 1
}

if [[ ! -f "$wav/.complete" ]]; then
    rm -rf "$wav" "$cache/extract"
    mkdir -p "$wav" "$cache/extract"
    tar -xzf "$cache/$SDIST" -C "$cache/extract" "pocketsphinx-${VERSION}/test/data"
    data="$cache/extract/pocketsphinx-${VERSION}/test/data"
    # Speech only: bad.wav, evil.wav, awful.wav and null.wav are broken-file fixtures.
    while IFS= read -r f; do
        rel=${f#"$data"/}
        name=${rel//\//_}
        case "$f" in
            *.wav) cp "$f" "$wav/$name" ;;
            *.raw) sox -t raw -r 16000 -e signed -b 16 -c 1 "$f" "$wav/${name%.raw}.wav" ;;
        esac
    done < <(find "$data" \( -name '*.wav' -o -name '*.raw' \) \
        ! -name bad.wav ! -name evil.wav ! -name awful.wav ! -name null.wav | sort)
    rm -rf "$cache/extract"
    touch "$wav/.complete"
fi
echo "$wav"
