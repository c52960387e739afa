#!/usr/bin/env python3
"""Praat's pitch track (and its time) for WAV files, for examples/voicing_eval.rs and
benches/analyzer.rs.

For each WAV, runs Praat's autocorrelation tracker through parselmouth,
`to_pitch_ac(time_step=0.01, pitch_floor=55, pitch_ceiling=600)` (Praat's defaults otherwise),
and writes WAV.praat.csv with one line per Praat frame: `time_s,f0_hz` (0 = unvoiced). Then prints
one JSON line to stdout: {"files": N, "audio_s": total seconds, "praat_s": median over --runs of
the total time spent in to_pitch_ac (file loading excluded), "runs": R}.

Usage:
  scripts/praat_voicing.py [--runs R] [--no-tracks] WAV...

Exit status: 0 on success; 1 when parselmouth is missing or a file cannot be read.
Needs: python3 with praat-parselmouth and numpy (pip install praat-parselmouth numpy).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

TIME_STEP = 0.01
FLOOR = 55.0
CEILING = 600.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=1, help="timed repetitions (median reported)")
    ap.add_argument("--no-tracks", action="store_true", help="only time, write no CSV")
    ap.add_argument("wavs", nargs="+")
    args = ap.parse_args()
    try:
        import parselmouth
    except ImportError as e:
        print(f"error: {e}; install with: pip install praat-parselmouth numpy", file=sys.stderr)
        return 1

    sounds = []
    for w in args.wavs:
        try:
            sounds.append((w, parselmouth.Sound(w)))
        except Exception as e:  # parselmouth raises its own PraatError
            print(f"error: cannot read {w}: {e}", file=sys.stderr)
            return 1

    totals = []
    pitches = {}
    for _ in range(max(1, args.runs)):
        total = 0.0
        for w, snd in sounds:
            t0 = time.perf_counter()
            pitch = snd.to_pitch_ac(time_step=TIME_STEP, pitch_floor=FLOOR, pitch_ceiling=CEILING)
            total += time.perf_counter() - t0
            pitches[w] = pitch
        totals.append(total)

    if not args.no_tracks:
        for w, pitch in pitches.items():
            f0 = pitch.selected_array["frequency"]
            with open(w + ".praat.csv", "w") as fh:
                fh.write("time_s,f0_hz\n")
                for t, f in zip(pitch.xs(), f0):
                    fh.write(f"{t:.6f},{f:.4f}\n")

    audio = sum(snd.get_total_duration() for _, snd in sounds)
    print(json.dumps({"files": len(sounds), "audio_s": audio, "praat_s": statistics.median(totals),
                      "runs": len(totals)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
