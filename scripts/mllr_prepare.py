#!/usr/bin/env python3
"""Inputs for sphinxtrain's `bw` from the pocketsphinx-en-us model and the labelled speech
(scripts/train_mllr.sh runs it; nothing here is used at run time).

  mllr_prepare.py mixw SENDUMP OUT             mixture_weights (s3 float32) from the model's 8-bit sendump
  mllr_prepare.py sendump-check SENDUMP MIXW   the mixw, quantised again as PocketSphinx does, equals the sendump
  mllr_prepare.py mdef BINARY_MDEF OUT         the binary mdef as text (libpocketsphinx's bin_mdef_write_text)
  mllr_prepare.py human SDIST SRC LABELLED SET OUT_DIR
                                               16 kHz WAVs + NAME.transcription/fileids of a labelled set
  mllr_prepare.py tts DIR OUT_DIR              the same for scripts/make_tts_domain_clips.sh's clips
  mllr_prepare.py ci-model MDEF_TXT MIXW OUT_MDEF OUT_MIXW
                                               the context-independent part (the phones the recogniser scores)
  mllr_prepare.py merge-mixw MIXW CI_MIXW OUT   MIXW with its CI senones' weights taken from CI_MIXW
  mllr_prepare.py pool NAME EVAL_A SET_A EVAL_B SET_B
                                               the recogniser's rows of two mic_eval outputs, pooled
  mllr_prepare.py runtime-features DATA_DIR FILEIDS FEAT_PARAMS OUT_DIR
                                               cepstra normalised as the recogniser normalises them

`human` writes each clip's words with `<sil>` where its forced alignment (the set's .tsv) has a
pause between words, so that `bw` does not have to spread a pause over the neighbouring phones:
the words' dictionary pronunciations are matched to the aligned phone sequence.
"""
import ctypes
import ctypes.util
import math
import os
import re
import struct
import subprocess
import sys

DICT = "/usr/share/pocketsphinx/model/en-us/cmudict-en-us.dict"
LOG_BASE = 1.0001  # PocketSphinx's -logbase
SHIFT = 10  # SENSCR_SHIFT: the 8-bit mixture weights are log-probabilities >> 10
MAX_NEG_MIXW = 159


def read_sendump(path):
    """(n_feat, n_density, n_sen, data[feat][density] = bytes of n_sen) of an 8-bit sendump."""
    with open(path, "rb") as f:
        def chunk():
            (n,) = struct.unpack("<i", f.read(4))
            return n, f.read(n)
        chunk()  # title
        chunk()  # header
        n_feat = None
        while True:
            n, s = chunk()
            if n == 0:
                break
            s = s.rstrip(b"\0").decode()
            if s.startswith("feature_count "):
                n_feat = int(s.split()[1])
            if s.startswith("cluster_count "):
                assert int(s.split()[1]) == 0, "clustered sendump not handled"
        rows, cols = struct.unpack("<ii", f.read(8))
        data = [[f.read(cols) for _ in range(rows)] for _ in range(n_feat)]
        assert f.read() == b"", "trailing bytes in sendump"
    return n_feat, rows, cols, data


def write_mixw(path, n_sen, n_feat, n_comp, weight):
    """The s3 mixture_weights file (sphinxtrain's s3mixw_write layout, no checksum)."""
    with open(path, "wb") as f:
        f.write(b"s3\nversion 1.0\nendhdr\n")
        f.write(struct.pack("<I", 0x11223344))
        f.write(struct.pack("<iiii", n_sen, n_feat, n_comp, n_sen * n_feat * n_comp))
        for s in range(n_sen):
            for ft in range(n_feat):
                f.write(struct.pack(f"<{n_comp}f", *weight(s, ft)))


def read_mixw(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"endhdr\n") + len("endhdr\n")
    hdr = data[:end].decode()
    (magic,) = struct.unpack_from("<I", data, end)
    assert magic == 0x11223344
    n_sen, n_feat, n_comp, n = struct.unpack_from("<iiii", data, end + 4)
    vals = struct.unpack_from(f"<{n}f", data, end + 20)
    return hdr, n_sen, n_feat, n_comp, vals


def quantise(p):
    """PocketSphinx's read_mixw: -logmath_log(lmath_8b, p), capped at MAX_NEG_MIXW."""
    if p <= 0:
        return MAX_NEG_MIXW
    q = -(int(math.log(p) / math.log(LOG_BASE)) >> SHIFT)
    return MAX_NEG_MIXW if q > MAX_NEG_MIXW or q < 0 else q


def cmd_mixw(sendump, out):
    n_feat, n_density, n_sen, data = read_sendump(sendump)
    # Each byte q is -log(p) in units of 1024 × log(1.0001), rounded down as PocketSphinx's
    # read_mixw rounds: the middle of its bin is p = 1.0001^(-(q - 0.5) × 1024). Each
    # senone's weights are then normalised per stream.
    cache = {q: LOG_BASE ** (-(q - 0.5) * (1 << SHIFT)) for q in range(256)}

    def weight(s, ft):
        w = [cache[data[ft][d][s]] for d in range(n_density)]
        t = sum(w)
        return [x / t for x in w]

    write_mixw(out, n_sen, n_feat, n_density, weight)
    print(f"{out}: {n_sen} senones, {n_feat} streams, {n_density} densities", file=sys.stderr)


def cmd_sendump_check(sendump, mixw):
    n_feat, n_density, n_sen, data = read_sendump(sendump)
    _, ms, mf, mc, vals = read_mixw(mixw)
    assert (ms, mf, mc) == (n_sen, n_feat, n_density)
    diff = 0
    worst = 0
    for s in range(n_sen):
        for ft in range(n_feat):
            base = (s * n_feat + ft) * n_density
            for d in range(n_density):
                q = quantise(vals[base + d])
                orig = data[ft][d][s]
                if q != min(orig, MAX_NEG_MIXW):
                    diff += 1
                    worst = max(worst, abs(q - orig))
    total = n_sen * n_feat * n_density
    print(f"{total - diff} of {total} weights quantise back to the sendump's byte "
          f"(the rest within {worst})")
    return 0 if worst <= 1 else 1


def cmd_mdef(binary, out):
    lib = ctypes.CDLL(ctypes.util.find_library("pocketsphinx") or "libpocketsphinx.so.3")
    lib.bin_mdef_read.restype = ctypes.c_void_p
    lib.bin_mdef_read.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    lib.bin_mdef_write_text.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
    m = lib.bin_mdef_read(None, binary.encode())
    if not m:
        sys.exit(f"cannot read {binary}")
    if lib.bin_mdef_write_text(ctypes.c_void_p(m), out.encode()) != 0:
        sys.exit(f"cannot write {out}")


def load_dict():
    prons = {}
    for line in open(DICT):
        parts = line.split()
        if not parts:
            continue
        word = re.sub(r"\(\d+\)$", "", parts[0])
        prons.setdefault(word, []).append(parts[1:])
    return prons


def words_with_pauses(words, rows, prons):
    """The words with `<sil>` where the aligned phones (rows) have a pause between them."""
    phones = []
    pause_before = set()  # indices into phones before which a pause lies
    for _, _, p in rows:
        if p == "sil":
            pause_before.add(len(phones))
        else:
            phones.append(p)
    # Dynamic programme over (word i, phone j): can words[:i] cover phones[:j]?
    n = len(words)
    reach = [dict() for _ in range(n + 1)]  # j -> back-pointer (prev j)
    reach[0][0] = None
    for i, w in enumerate(words):
        for j in reach[i]:
            for pron in prons.get(w, []):
                if phones[j:j + len(pron)] == pron and j + len(pron) not in reach[i + 1]:
                    reach[i + 1][j + len(pron)] = j
    if len(phones) not in reach[n]:
        return None
    ends = []
    j = len(phones)
    for i in range(n, 0, -1):
        ends.append(j)
        j = reach[i][j]
    ends.reverse()
    out = []
    start = 0
    for w, end in zip(words, ends):
        if start in pause_before and out:
            out.append("<sil>")
        out.append(w)
        start = end
    return out


def to_16k_wav(src, dst):
    subprocess.run(["sox", "-D", "-q", src, "-r", "16000", "-c", "1", "-b", "16", dst], check=True)


def write_lists(out_dir, name, items):
    """items: (utterance id, 16 kHz wav path, words)."""
    with open(os.path.join(out_dir, f"{name}.fileids"), "w") as f:
        for uid, _, _ in items:
            f.write(f"{uid}\n")
    with open(os.path.join(out_dir, f"{name}.transcription"), "w") as f:
        for uid, _, words in items:
            f.write(f"<s> {' '.join(words)} </s> ({uid})\n")


def cmd_human(sdist, src, labelled, set_, out_dir):
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import label_human_speech as lhs
    items = lhs.dev_items(sdist) if set_ == "dev" else lhs.dev2_items(src)
    prons = load_dict()
    os.makedirs(os.path.join(out_dir, "wav"), exist_ok=True)
    rows_out = []
    pauses = 0
    for _, name, _, text in items:
        wav = os.path.join(labelled, set_, f"{name}.wav")
        tsv = os.path.join(labelled, set_, f"{name}.tsv")
        rows = [(float(a), float(b), p) for a, b, p in (l.split("\t") for l in open(tsv).read().split("\n") if l)]
        words = text.split()
        ws = words_with_pauses(words, rows, prons)
        if ws is None:
            print(f"{name}: the words do not cover its aligned phones; no <sil> inserted", file=sys.stderr)
            ws = words
        pauses += ws.count("<sil>")
        uid = f"{set_}_{name}"
        to_16k_wav(wav, os.path.join(out_dir, "wav", f"{uid}.wav"))
        rows_out.append((uid, wav, ws))
    write_lists(out_dir, set_, rows_out)
    print(f"{set_}: {len(rows_out)} clips, {pauses} pauses between words", file=sys.stderr)


def cmd_tts(tts_dir, out_dir):
    # The sentences of make_tts_domain_clips.sh, numbered as its files are.
    script = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "make_tts_domain_clips.sh")).read()
    block = script.split("sentences=(", 1)[1].split(")", 1)[0]
    sentences = re.findall(r'"([^"]*)"', block)
    prons = load_dict()
    os.makedirs(os.path.join(out_dir, "wav"), exist_ok=True)
    items = []
    for fn in sorted(os.listdir(tts_dir)):
        m = re.match(r"(.*)_(\d+)\.wav$", fn)
        if not m:
            continue
        text = sentences[int(m.group(2)) - 1].lower()
        words = re.sub(r"[^a-z' ]", " ", text).split()
        missing = [w for w in words if w not in prons]
        assert not missing, missing
        uid = f"tts_{fn[:-4]}"
        to_16k_wav(os.path.join(tts_dir, fn), os.path.join(out_dir, "wav", f"{uid}.wav"))
        items.append((uid, fn, words))
    write_lists(out_dir, "tts", items)
    print(f"tts: {len(items)} clips", file=sys.stderr)


def cmd_ci_model(mdef_txt, mixw, out_mdef, out_mixw):
    lines = open(mdef_txt).read().split("\n")
    n_base = int(next(l for l in lines if l.endswith(" n_base")).split()[0])
    n_ci_sen = int(next(l for l in lines if l.endswith(" n_tied_ci_state")).split()[0])
    n_tmat = int(next(l for l in lines if l.endswith(" n_tied_tmat")).split()[0])
    first = next(i for i, l in enumerate(lines) if l.startswith("#base"))
    base = [l for l in lines[first + 1:] if l.strip() and not l.startswith("#")][:n_base]
    assert all(l.split()[1:4] == ["-", "-", "-"] for l in base), "the CI phones come first"
    n_state = sum(len(l.split()) - 6 for l in base)
    with open(out_mdef, "w") as f:
        f.write(f"0.3\n{n_base} n_base\n0 n_tri\n{n_state} n_state_map\n{n_ci_sen} n_tied_state\n"
                f"{n_ci_sen} n_tied_ci_state\n{n_tmat} n_tied_tmat\n#\n# Columns definitions\n"
                "#base lft  rt p attrib tmat      ... state id's ...\n")
        f.write("\n".join(base) + "\n")
    _, n_sen, n_feat, n_comp, vals = read_mixw(mixw)
    per = n_feat * n_comp
    write_mixw(out_mixw, n_ci_sen, n_feat, n_comp,
               lambda s_, ft: vals[s_ * per + ft * n_comp:s_ * per + (ft + 1) * n_comp])


def cmd_merge_mixw(mixw, ci_mixw, out):
    _, n_sen, n_feat, n_comp, vals = read_mixw(mixw)
    _, n_ci, f2, c2, ci = read_mixw(ci_mixw)
    assert (f2, c2) == (n_feat, n_comp)
    per = n_feat * n_comp
    src = lambda s_: ci if s_ < n_ci else vals
    write_mixw(out, n_sen, n_feat, n_comp,
               lambda s_, ft: src(s_)[s_ * per + ft * n_comp:s_ * per + (ft + 1) * n_comp])


def cmd_pool(name, eval_a, set_a, eval_b, set_b):
    """Frame-weighted agreement, p/b/m closed and pause frames at rest over two folds."""
    frames = agree = closed = bilabials = rest = pauses = 0
    rows = []
    for path, set_ in ((eval_a, set_a), (eval_b, set_b)):
        txt = open(path).read().split("\nrecogniser", 1)[1]
        row = next(l for l in txt.splitlines() if l.startswith(f"| **{set_}** | **all**"))
        c = [x.strip() for x in row.split("|")]
        n, a = int(c[3]), float(c[4].split()[0])
        cl, cn = map(int, re.search(r"\((\d+)/(\d+)\)", c[7]).groups())
        pr, pn = map(int, re.search(r"\((\d+)/(\d+)\)", c[8]).groups())
        cpu = re.search(r"decoder thread CPU ([\d.]+) % of one core", txt).group(1)
        rows.append(f"{set_} {a:.1f} % / {cl} of {cn} / {100 * pr / pn:.1f} % (decoder {cpu} % at 48 kHz)")
        frames += n
        agree += a * n / 100
        closed, bilabials, rest, pauses = closed + cl, bilabials + cn, rest + pr, pauses + pn
    print(f"{name}: pooled {100 * agree / frames:.2f} % / {closed} of {bilabials} closed / "
          f"{100 * rest / pauses:.1f} % of pauses at rest | " + " | ".join(rows))


# The recogniser's start of the adaptive cepstral mean (src/recognise/cepstral.rs), weighted as
# 500 frames, moved to the running mean after every 50 ms step, the library's window of 500
# frames kept once it holds 800 (cmn_live_update); and its input level's target (-18 dBFS for
# the loudest 10 ms frame, at most 40 dB up and 20 dB down: src/recognise/level.rs), taken here
# as one gain per clip.
TTS_CEPSTRAL_MEAN = [52.49, 5.39, 1.71, 17.83, -7.08, 0.63, -2.78, -8.69, -0.47, -2.77, 3.42, -0.67, 1.76]
PRIOR_FRAMES, STEP_FRAMES, WIN, WIN_HWM = 500, 5, 500, 800
TARGET_DB, MAX_GAIN_DB, MAX_CUT_DB = -18.0, 40.0, 20.0


def read_mfc(path):
    data = open(path, "rb").read()
    (n,) = struct.unpack("<i", data[:4])
    order = "<"
    if n * 4 + 4 != len(data):
        (n,) = struct.unpack(">i", data[:4])
        order = ">"
        assert n * 4 + 4 == len(data), path
    return order, list(struct.unpack(f"{order}{n}f", data[4:]))


def write_mfc(path, order, vals):
    with open(path, "wb") as f:
        f.write(struct.pack(f"{order}i", len(vals)))
        f.write(struct.pack(f"{order}{len(vals)}f", *vals))


def cmd_runtime_features(data_dir, fileids, feat_params, out_dir):
    import array
    import tempfile
    import wave
    ids = [l.strip() for l in open(fileids) if l.strip()]
    os.makedirs(out_dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for uid in ids:
            w = wave.open(os.path.join(data_dir, "wav", f"{uid}.wav"))
            a = array.array("h", w.readframes(w.getnframes()))
            peak = max((10 * math.log10(max(sum(x * x for x in a[i:i + 160]) / 160, 1e-10) / 32768.0 ** 2)
                        for i in range(0, len(a) - 159, 160)), default=-100.0)
            gain = 10 ** (max(-MAX_CUT_DB, min(MAX_GAIN_DB, TARGET_DB - peak)) / 20)
            b = array.array("h", (max(-32768, min(32767, int(x * gain))) for x in a))
            with wave.open(os.path.join(tmp, f"{uid}.wav"), "wb") as o:
                o.setnchannels(1)
                o.setsampwidth(2)
                o.setframerate(16000)
                o.writeframes(b.tobytes())
        subprocess.run(["sphinx_fe", "-argfile", feat_params, "-samprate", "16000",
                        "-remove_silence", "no", "-c", fileids, "-di", tmp, "-do", tmp,
                        "-ei", "wav", "-eo", "mfc", "-mswav", "yes"], check=True,
                       capture_output=True)
        for uid in ids:
            order, c = read_mfc(os.path.join(tmp, f"{uid}.mfc"))
            n = len(TTS_CEPSTRAL_MEAN)
            mean = list(TTS_CEPSTRAL_MEAN)
            total = [m * PRIOR_FRAMES for m in mean]
            frames = PRIOR_FRAMES
            out = []
            for t in range(len(c) // n):
                frame = c[t * n:(t + 1) * n]
                out.extend(x - m for x, m in zip(frame, mean))
                total = [s + x for s, x in zip(total, frame)]
                frames += 1
                if (t + 1) % STEP_FRAMES == 0:
                    mean = [s / frames for s in total]
                    if frames >= WIN_HWM:
                        total = [s * WIN / frames for s in total]
                        frames = WIN
            write_mfc(os.path.join(out_dir, f"{uid}.mfc"), order, out)
    print(f"{len(ids)} clips normalised as the recogniser does", file=sys.stderr)


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    if cmd == "mixw":
        cmd_mixw(*args)
    elif cmd == "sendump-check":
        sys.exit(cmd_sendump_check(*args))
    elif cmd == "mdef":
        cmd_mdef(*args)
    elif cmd == "human":
        cmd_human(*args)
    elif cmd == "tts":
        cmd_tts(*args)
    elif cmd == "ci-model":
        cmd_ci_model(*args)
    elif cmd == "merge-mixw":
        cmd_merge_mixw(*args)
    elif cmd == "pool":
        cmd_pool(*args)
    elif cmd == "runtime-features":
        cmd_runtime_features(*args)
    else:
        sys.exit(__doc__)
