#!/usr/bin/env bash
# The microphone mode on human speech, one command: fetches and labels the dev, dev2 and
# held-out recordings once (scripts/fetch_human_speech.sh, cached in .cache/ or in
# $HUMAN_SPEECH_CACHE), then prints the tables of
# examples/mic_eval/ for both paths (the classifier, and PocketSphinx's recogniser feeding the
# phoneme-driven model) at each delay, and the cost at 48 kHz.
# Needs Debian libpocketsphinx-dev and pocketsphinx-en-us (installed here if missing).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if ! dpkg -s libpocketsphinx-dev pocketsphinx-en-us >/dev/null 2>&1; then
    apt-get install -y -q libpocketsphinx-dev pocketsphinx-en-us >&2 \
        || { apt-get update -q >&2 && apt-get install -y -q libpocketsphinx-dev pocketsphinx-en-us >&2; }
fi
dir=$(bash "$repo/scripts/fetch_human_speech.sh" | tail -n1)
cd "$repo"
exec cargo run --release --features pocketsphinx --example mic_eval -- "$dir"
