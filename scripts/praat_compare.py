#!/usr/bin/env python3
"""Compare lipsync's pitch tracker with Praat on espeak-ng speech.

For each voice (male en-us, female en-us+f3 by default) the script synthesizes ~10 s of
speech with the espeak-ng CLI into a temp dir, runs Praat's autocorrelation pitch tracker
through parselmouth and `lipsync analyze IN.wav -o OUT.csv`, puts both tracks on a common
10 ms grid (our frame centres when our hop is 10 ms, else k * 10 ms) and prints a markdown table per voice:

  - voicing agreement: share of grid frames where both say voiced or both say unvoiced
    (plus the two kinds of disagreement)
  - on frames both call voiced: share within 50 cents, gross error rate (|ratio - 1| > 20 %),
    median absolute difference in cents

The CSV from `lipsync analyze` must start with the columns time_s,f0_hz,voiced,rms_db
(time_s = frame centre; f0_hz = 0 when unvoiced; voiced = 0/1 or true/false).

Exit status: 0 when the comparison ran, whatever the agreement; 1 when a tool is missing
or fails or the CSV is malformed; 2 for usage errors.

Usage:
  scripts/praat_compare.py [--lipsync PATH] [--keep DIR] [--resample HZ] [--fake]

  --lipsync PATH  analyzer binary (default: $CARGO_TARGET_DIR or <repo>/target, /release/lipsync;
                  built with `cargo build --release --bin lipsync` if the default is missing)
  --keep DIR      write the wavs, CSVs and Praat tracks to DIR instead of a temp dir
  --resample HZ   resample the espeak output (22050 Hz) with sox before analysis (e.g. 16000)
  --fake          do not run lipsync; make a CSV from Praat's own track with known errors
                  (tests this script: expect ~95 % voicing agreement, ~3 % gross errors,
                  ~96 % within 50 cents)

Needs: espeak-ng, python3 with praat-parselmouth and numpy (pip install praat-parselmouth numpy),
sox only with --resample.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent

# ~10 s each at espeak's default 175 wpm; statements, a question and an exclamation
# for some intonation movement.
TEXT = (
    "The old lighthouse keeper walked slowly along the rocky shore, watching the grey waves "
    "roll in. Would the supply boat arrive before the storm? "
    "He hoped so, because winter was coming fast!"
)

VOICES = [("male", "en-us"), ("female", "en-us+f3")]

GRID_S = 0.01
PRAAT_FLOOR = 55.0
PRAAT_CEILING = 600.0


def die(msg: str, code: int = 1) -> "NoReturn":  # noqa: F821
    print(f"error: {msg}", file=sys.stderr)
    sys.exit(code)


def need(tool: str) -> str:
    path = shutil.which(tool)
    if not path:
        die(f"{tool} not found in PATH")
    return path


def run(cmd: list[str], what: str) -> None:
    try:
        res = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        die(f"{what}: cannot run {cmd[0]}: {e}")
    if res.returncode != 0:
        die(f"{what} failed (exit {res.returncode}): {' '.join(cmd)}\n{res.stderr.strip()}")


def default_lipsync() -> Path:
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "lipsync"


def praat_track(wav: Path):
    import numpy as np
    import parselmouth

    snd = parselmouth.Sound(str(wav))
    pitch = snd.to_pitch_ac(time_step=GRID_S, pitch_floor=PRAAT_FLOOR, pitch_ceiling=PRAAT_CEILING)
    times = np.asarray(pitch.xs(), dtype=float)
    f0 = np.asarray(pitch.selected_array["frequency"], dtype=float)  # 0 = unvoiced
    return times, f0, snd.get_total_duration()


def sample_praat(times, f0, t):
    """Praat's track at times t: voicing from the nearest Praat frame; F0 linearly
    interpolated between the two neighbouring frames when both are voiced, else the
    nearest frame's value. NaN outside Praat's frame range."""
    import numpy as np

    dt = times[1] - times[0] if len(times) > 1 else GRID_S
    pos = (t - times[0]) / dt
    out = np.full(t.shape, np.nan)
    inside = (pos >= -0.5) & (pos <= len(times) - 0.5)
    near = np.clip(np.rint(pos).astype(int), 0, len(times) - 1)
    lo = np.clip(np.floor(pos).astype(int), 0, len(times) - 1)
    hi = np.clip(lo + 1, 0, len(times) - 1)
    frac = np.clip(pos - lo, 0.0, 1.0)
    both = (f0[lo] > 0) & (f0[hi] > 0)
    interp = f0[lo] * (1 - frac) + f0[hi] * frac
    val = np.where(f0[near] > 0, np.where(both, interp, f0[near]), 0.0)
    out[inside] = val[inside]
    return out


def read_csv(path: Path):
    import numpy as np

    try:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as e:
        die(f"cannot read {path}: {e}")
    if not rows:
        die(f"{path} is empty")
    header = [h.strip() for h in rows[0]]
    want = ["time_s", "f0_hz", "voiced", "rms_db"]
    if header[:4] != want:
        die(f"{path}: header starts {header[:4]}, expected {want}")
    t, f, v = [], [], []
    for n, r in enumerate(rows[1:], start=2):
        if not r or all(not c.strip() for c in r):
            continue
        try:
            t.append(float(r[0]))
            f.append(float(r[1]))
            s = r[2].strip().lower()
            if s in ("1", "true", "yes"):
                v.append(True)
            elif s in ("0", "false", "no"):
                v.append(False)
            else:
                v.append(float(s) != 0.0)
        except (ValueError, IndexError):
            die(f"{path}:{n}: cannot parse row {r}")
    if len(t) < 2:
        die(f"{path}: fewer than two frames")
    return np.array(t), np.array(f), np.array(v, dtype=bool)


def sample_ours(t_ours, f_ours, v_ours, t):
    """Nearest of our frames to each grid time (our hop is expected to be 10 ms)."""
    import numpy as np

    idx = np.clip(np.searchsorted(t_ours, t), 1, len(t_ours) - 1)
    left = t_ours[idx - 1]
    right = t_ours[idx]
    idx = np.where(np.abs(t - left) <= np.abs(right - t), idx - 1, idx)
    hop = np.median(np.diff(t_ours))
    inside = (t >= t_ours[0] - hop / 2) & (t <= t_ours[-1] + hop / 2)
    voiced = v_ours[idx] & (f_ours[idx] > 0)
    return np.where(voiced, f_ours[idx], 0.0), voiced, inside


def fake_csv(times, f0, duration: float, path: Path) -> None:
    """A CSV in our format made from Praat's track with known damage: every 20th frame's
    voicing flipped, every 33rd voiced frame an octave error, and 0-30 cents jitter."""
    import numpy as np

    rng = np.random.default_rng(1)
    t = np.arange(0.005, duration, GRID_S)
    p = sample_praat(times, f0, t)
    p = np.nan_to_num(p, nan=0.0)
    voiced = p > 0
    flip = np.zeros(len(t), dtype=bool)
    flip[::20] = True
    f = p * 2.0 ** (rng.uniform(-30, 30, len(t)) / 1200)
    vidx = np.flatnonzero(voiced)
    f[vidx[::33]] *= 2.0
    voiced_out = voiced ^ flip
    f = np.where(voiced_out, np.where(f > 0, f, 150.0), 0.0)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s", "f0_hz", "voiced", "rms_db"])
        for ti, fi, vi in zip(t, f, voiced_out):
            w.writerow([f"{ti:.3f}", f"{fi:.2f}", int(vi), "-30.0"])


def compare(wav: Path, our_csv: Path, praat) -> dict:
    import numpy as np

    times, f0, duration = praat
    t_o, f_o, v_o = read_csv(our_csv)
    hop = float(np.median(np.diff(t_o)))
    if abs(hop - GRID_S) <= 0.0005:
        # Our frames are the 10 ms grid: evaluate Praat at our frame centres.
        grid = t_o[(t_o >= times[0] - GRID_S / 2) & (t_o <= times[-1] + GRID_S / 2)]
    else:
        # Other hop: a k * 10 ms grid, nearest of our frames.
        start = max(times[0], t_o[0])
        end = min(times[-1], t_o[-1])
        k0 = math.ceil(start / GRID_S - 1e-9)
        k1 = math.floor(end / GRID_S + 1e-9)
        grid = np.arange(k0, k1 + 1) * GRID_S
    p = sample_praat(times, f0, grid)
    o, ov, inside = sample_ours(t_o, f_o, v_o, grid)
    keep = inside & ~np.isnan(p)
    p, o, ov = p[keep], o[keep], ov[keep]
    pv = p > 0
    n = len(p)
    both = pv & ov
    cents = 1200 * np.log2(o[both] / p[both]) if both.any() else np.array([])
    ratio_err = np.abs(o[both] / p[both] - 1) if both.any() else np.array([])
    return {
        "frames": n,
        "grid": (grid[keep][0] if n else 0.0, grid[keep][-1] if n else 0.0),
        "hop_ms": 1000 * hop,
        "praat_voiced": pv.mean() if n else float("nan"),
        "ours_voiced": ov.mean() if n else float("nan"),
        "agree": (pv == ov).mean() if n else float("nan"),
        "miss": (pv & ~ov).mean() if n else float("nan"),
        "false_alarm": (~pv & ov).mean() if n else float("nan"),
        "both": int(both.sum()),
        "within50": (np.abs(cents) <= 50).mean() if len(cents) else float("nan"),
        "gross": (ratio_err > 0.2).mean() if len(cents) else float("nan"),
        "median_cents": float(np.median(np.abs(cents))) if len(cents) else float("nan"),
        "bias_cents": float(np.median(cents)) if len(cents) else float("nan"),
        "praat_median_f0": float(np.median(p[pv])) if pv.any() else float("nan"),
        "ours_median_f0": float(np.median(o[ov])) if ov.any() else float("nan"),
        "duration": duration,
    }


def pct(x: float) -> str:
    return "n/a" if math.isnan(x) else f"{100 * x:.1f} %"


def table(label: str, voice: str, m: dict) -> str:
    lines = [
        f"### {label} (`{voice}`, {m['duration']:.1f} s; our hop {m['hop_ms']:.1f} ms; {m['frames']} "
        f"frames compared, {m['grid'][0]:.3f}–{m['grid'][1]:.3f} s)",
        "",
        "| metric | value |",
        "|---|---|",
        f"| voicing agreement | {pct(m['agree'])} |",
        f"| Praat voiced, ours unvoiced | {pct(m['miss'])} |",
        f"| Praat unvoiced, ours voiced | {pct(m['false_alarm'])} |",
        f"| voiced share (Praat / ours) | {pct(m['praat_voiced'])} / {pct(m['ours_voiced'])} |",
        f"| frames both voiced | {m['both']} |",
        f"| within 50 cents | {pct(m['within50'])} |",
        f"| gross errors (>20 %) | {pct(m['gross'])} |",
        f"| median abs. difference | {m['median_cents']:.1f} cents |",
        f"| median difference (ours − Praat) | {m['bias_cents']:+.1f} cents |",
        f"| median F0 (Praat / ours) | {m['praat_median_f0']:.1f} / {m['ours_median_f0']:.1f} Hz |",
    ]
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lipsync", type=Path, help="path to the lipsync binary")
    ap.add_argument("--keep", type=Path, help="keep intermediate files in this directory")
    ap.add_argument("--resample", type=int, help="resample espeak output to this rate with sox")
    ap.add_argument("--fake", action="store_true", help="test mode: fake analyzer CSV from Praat")
    args = ap.parse_args()

    try:
        import numpy  # noqa: F401
        import parselmouth  # noqa: F401
    except ImportError as e:
        die(f"{e}; install with: pip install praat-parselmouth numpy")
    espeak = need("espeak-ng")
    sox = need("sox") if args.resample else None

    lipsync = None
    if not args.fake:
        lipsync = args.lipsync or default_lipsync()
        if not lipsync.exists():
            if args.lipsync:
                die(f"{lipsync} does not exist")
            print(f"{lipsync} missing; running cargo build --release --bin lipsync", file=sys.stderr)
            need("cargo")
            res = subprocess.run(["cargo", "build", "--release", "--bin", "lipsync"], cwd=REPO)
            if res.returncode != 0 or not lipsync.exists():
                die("cargo build --release failed")

    tmp = None
    if args.keep:
        work = args.keep
        work.mkdir(parents=True, exist_ok=True)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="praat_compare_")
        work = Path(tmp.name)

    print("# Pitch: lipsync vs Praat\n")
    print(
        f"Praat: `to_pitch_ac(time_step={GRID_S}, pitch_floor={PRAAT_FLOOR:g}, "
        f"pitch_ceiling={PRAAT_CEILING:g})`, sampled at our frame times (voicing of the nearest "
        "Praat frame, F0 linearly interpolated between voiced neighbours). Analyzer: "
        + ("**fake CSV** (Praat + known errors)" if args.fake else f"`{lipsync} analyze`")
        + (f"; input resampled to {args.resample} Hz" if args.resample else "; input 22050 Hz")
        + ".\n"
    )
    for label, voice in VOICES:
        raw = work / f"{label}_22k.wav"
        run([espeak, "-v", voice, "-w", str(raw), TEXT], f"espeak-ng -v {voice}")
        wav = raw
        if args.resample:
            wav = work / f"{label}_{args.resample}.wav"
            run([sox, "-R", "-D", str(raw), "-r", str(args.resample), "-b", "16", str(wav), "rate", "-h"],
                "sox resample")
        praat = praat_track(wav)
        out = work / f"{label}.csv"
        if args.fake:
            fake_csv(praat[0], praat[1], praat[2], out)
        else:
            run([str(lipsync), "analyze", str(wav), "-o", str(out)], "lipsync analyze")
            if not out.exists():
                die(f"lipsync analyze did not write {out}")
        if args.keep:
            with open(work / f"{label}_praat.csv", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["time_s", "f0_hz"])
                for ti, fi in zip(*praat[:2]):
                    w.writerow([f"{ti:.4f}", f"{fi:.2f}"])
        print(table(label, voice, compare(wav, out, praat)))
        print()
    if tmp:
        tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
