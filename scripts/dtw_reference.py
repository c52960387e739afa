#!/usr/bin/env python3
"""A phone-level reference independent of PocketSphinx: espeak-ng speaks the same text, and a
dynamic-time-warping path between the synthesis and the recording (MFCCs) carries espeak-ng's
exact phoneme times over to the recording. This is how aeneas aligns (at word level); no
acoustic model is shared with PocketSphinx. Evaluation tooling only, never the runtime.

Usage: dtw_reference.py ESPEAK_PHONEMES_BIN IN_BASE OUT_PATH [VOICE]

Reads IN_BASE.wav (16-bit mono) and IN_BASE.txt; writes OUT_PATH (`start_s<TAB>end_s<TAB>phone`,
espeak-ng's IPA, `_` for pauses), the format of the espeak-ng references. VOICE (default
`en-us`) is the synthesis voice. Needs numpy and sox.
"""
import os
import subprocess
import sys
import tempfile
import wave

import numpy as np

RATE = 16000
HOP_S = 0.005
WIN_S = 0.025
N_FFT = 512
N_MELS = 40
N_CEPS = 13


def read_pcm(path):
    """Mono float samples at RATE (sox resamples when needed)."""
    w = wave.open(path)
    rate, ch, width = w.getframerate(), w.getnchannels(), w.getsampwidth()
    data = w.readframes(w.getnframes())
    assert width == 2 and ch == 1, path
    if rate != RATE:
        data = subprocess.run(["sox", "-t", "raw", "-r", str(rate), "-e", "signed", "-b", "16",
                               "-c", "1", "-", "-t", "raw", "-r", str(RATE), "-", "rate", "-h"],
                              input=data, capture_output=True, check=True).stdout
    return np.frombuffer(data, dtype="<i2").astype(np.float64) / 32768.0


def mel_bank():
    def mel(f):
        return 2595.0 * np.log10(1.0 + f / 700.0)

    def hz(m):
        return 700.0 * (10.0 ** (m / 2595.0) - 1.0)

    edges = hz(np.linspace(mel(60.0), mel(7600.0), N_MELS + 2))
    bins = np.fft.rfftfreq(N_FFT, 1.0 / RATE)
    bank = np.zeros((N_MELS, bins.size))
    for k in range(N_MELS):
        lo, mid, hi = edges[k:k + 3]
        bank[k] = np.clip(np.minimum((bins - lo) / (mid - lo), (hi - bins) / (hi - mid)), 0, None)
    return bank


def features(x):
    """MFCC 1–12 and their deltas at HOP_S, each normalised over the clip (cepstral mean and
    variance), so speaker and channel differences weigh less than phonetic ones."""
    x = np.append(x[0], x[1:] - 0.97 * x[:-1])
    win, hop = int(WIN_S * RATE), int(HOP_S * RATE)
    n = 1 + max(0, (len(x) - win) // hop)
    idx = np.arange(win)[None, :] + hop * np.arange(n)[:, None]
    frames = np.pad(x, (0, win))[idx] * np.hanning(win)
    power = np.abs(np.fft.rfft(frames, N_FFT)) ** 2
    logmel = np.log(power @ mel_bank().T + 1e-10)
    k = np.arange(N_MELS)
    dct = np.cos(np.pi / N_MELS * (k[None, :] + 0.5) * np.arange(N_CEPS)[:, None])
    ceps = (logmel @ dct.T)[:, 1:]
    delta = np.gradient(ceps, axis=0) * 2.0
    f = np.hstack([ceps, delta])
    return (f - f.mean(0)) / (f.std(0) + 1e-9)


def dtw_path(a, b):
    """The symmetric DTW path (steps (1,1) weighted 2, (1,0), (0,1)) between feature rows a and
    b, computed along anti-diagonals so numpy does the inner loop."""
    n, m = len(a), len(b)
    sq = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * a @ b.T
    cost = np.sqrt(np.maximum(sq, 0.0))
    acc = np.full((n, m), np.inf)
    acc[0, 0] = cost[0, 0]
    for d in range(1, n + m - 1):
        i = np.arange(max(0, d - m + 1), min(n, d + 1))
        j = d - i
        best = np.full(i.size, np.inf)
        ok = (i > 0) & (j > 0)
        best[ok] = acc[i[ok] - 1, j[ok] - 1] + 2.0 * cost[i[ok], j[ok]]
        ok = i > 0
        best[ok] = np.minimum(best[ok], acc[i[ok] - 1, j[ok]] + cost[i[ok], j[ok]])
        ok = j > 0
        best[ok] = np.minimum(best[ok], acc[i[ok], j[ok] - 1] + cost[i[ok], j[ok]])
        acc[i, j] = best
    path = [(n - 1, m - 1)]
    i, j = n - 1, m - 1
    while i > 0 or j > 0:
        options = []
        if i > 0 and j > 0:
            options.append((acc[i - 1, j - 1], i - 1, j - 1))
        if i > 0:
            options.append((acc[i - 1, j], i - 1, j))
        if j > 0:
            options.append((acc[i, j - 1], i, j - 1))
        _, i, j = min(options)
        path.append((i, j))
    return path[::-1]


def warp(path, n_syn):
    """Recording time (s) at which each synthesis frame starts: the first recording frame paired
    with it (a boundary between two synthesis frames falls where the recording's frames stop
    pairing with the one and start pairing with the next)."""
    lo = np.full(n_syn, np.inf)
    hi = np.full(n_syn, -np.inf)
    for i, j in path:
        lo[j] = min(lo[j], i)
        hi[j] = max(hi[j], i)
    return lo * HOP_S


def main():
    binary, base, out = sys.argv[1:4]
    voice = sys.argv[4] if len(sys.argv) > 4 else "en-us"
    text = open(base + ".txt").read().strip()
    rec = read_pcm(base + ".wav")
    with tempfile.TemporaryDirectory() as tmp:
        syn_base = os.path.join(tmp, "syn")
        subprocess.run([binary, text, voice, "175", "50", "100", syn_base], check=True,
                       stderr=subprocess.DEVNULL)
        syn = read_pcm(syn_base + ".wav")
        rows = [l.rstrip("\n").split("\t") for l in open(syn_base + ".tsv") if l.strip()]
    fr, fs = features(rec), features(syn)
    at = warp(dtw_path(fr, fs), len(fs))
    duration = len(rec) / RATE

    def mapped(t):
        return float(at[min(len(at) - 1, max(0, int(round(float(t) / HOP_S))))])

    starts = [mapped(r[0]) for r in rows]
    with open(out, "w") as f:
        for k, r in enumerate(rows):
            a = 0.0 if k == 0 else starts[k]
            b = duration if k + 1 == len(rows) else max(a, starts[k + 1])
            f.write(f"{a:.4f}\t{b:.4f}\t{r[2] if len(r) > 2 and r[2] else '_'}\n")


if __name__ == "__main__":
    main()
