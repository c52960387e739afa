#!/usr/bin/env bash
# Adapting PocketSphinx's en-us acoustic model to the development speech with Debian's
# sphinxtrain (issue 13): MLLR (one global transform of the means, baked into the means with
# `mllr_transform`, which decodes exactly as PocketSphinx's `-mllr FILE` does) and MAP (means,
# mixture weights), cross-validated: fold A is trained on dev2 (+ the synthetic clips) and
# scored on dev, fold B trained on dev (+ the synthetic clips) and scored on dev2; no set is
# scored with a model trained on it. Measured and not adopted (docs/microphone.md, "Adapting
# the acoustic model: MLLR and MAP, measured cross-validated, not taken"): nothing here is used
# at run time, and nothing is written into the repository or its caches.
#
# Usage: scripts/train_mllr.sh [WORK_DIR [VARIANT...]]   (default /tmp/lipsync-mllr, all variants)
# Each variant writes WORK_DIR/VARIANT/{A,B}/model/en-us/ (the model with adapted means or
# weights; `none`: as it ships, the baseline). With MLLR_EVAL=1 it then scores fold A's model
# on dev and fold B's on dev2 at the declared 200 ms (`mic_eval` with MIC_EVAL_MODEL_DIR) and
# prints their frame-weighted pool; with MLLR_ALL=1 it also trains on dev ∪ dev2
# (WORK_DIR/VARIANT/all) and, with MLLR_EVAL=1, scores the espeak-ng test clips. All variants
# with MLLR_EVAL=1: about 30 minutes here.
# Needs Debian sphinxtrain, sphinxbase-utils (sphinx_fe), sox, pocketsphinx-en-us, Python's
# pocketsphinx 5.1.1 (scripts/label_human_speech.py's import), the labelled cache of
# scripts/fetch_human_speech.sh (HUMAN_SPEECH_CACHE moves it), and for the variants
# with synthetic clips espeak-ng, flite, festival, festvox-us-slt-hts
# (scripts/make_tts_domain_clips.sh writes them into WORK_DIR/tts).
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work=$(mkdir -p "${1:-/tmp/lipsync-mllr}" && cd "${1:-/tmp/lipsync-mllr}" && pwd)
shift || true
ALL="none mllr mllr_tts mllr_rt mllr_rt_tts bias bias_rt map_bayes map_tau30 map_tau100 map_tau300
map_rt_tau100 map_mixw_tau100 ci_mixw_tau1 ci_mixw_tau10 ci_mixw_tau100 ci_map_tau100"
variants=${*:-$ALL}
for v in $variants; do   # every name checked before the first (long) training run
    [[ " ${ALL//$'\n'/ } " == *" $v "* ]] || { echo "train_mllr.sh: unknown variant $v (known: $ALL)" >&2; exit 1; }
done
cache=${HUMAN_SPEECH_CACHE:-"$repo/.cache/human_speech"}
labelled="$cache/labelled"
sdist="$repo/.cache/dev_speech/pocketsphinx-5.1.1.tar.gz"
model=/usr/share/pocketsphinx/model/en-us
dict="$model/cmudict-en-us.dict"
st=/usr/lib/sphinxtrain
prep() { python3 "$repo/scripts/mllr_prepare.py" "$@"; }
for t in "$st/bw" "$st/mllr_solve" "$st/mllr_transform" "$st/map_adapt" "$st/mk_s2sendump"; do
    [[ -x $t ]] || { echo "train_mllr.sh: $t is missing (apt-get install sphinxtrain)" >&2; exit 1; }
done
command -v sphinx_fe >/dev/null || { echo "train_mllr.sh: sphinx_fe is missing (apt-get install sphinxbase-utils)" >&2; exit 1; }
[[ -f $labelled/.complete ]] || { echo "train_mllr.sh: run scripts/fetch_human_speech.sh first" >&2; exit 1; }

# The model as sphinxtrain reads it: a text mdef, and the mixture weights written back from the
# 8-bit sendump (checked to quantise back to every byte of it, and through mk_s2sendump).
base="$work/model/en-us"
if [[ ! -f $base/.complete ]]; then
    rm -rf "$base" && mkdir -p "$base"
    cp "$model"/en-us/* "$base/"
    prep mdef "$base/mdef" "$base/mdef.txt"
    prep mixw "$base/sendump" "$base/mixture_weights"
    prep sendump-check "$base/sendump" "$base/mixture_weights"
    "$st/mk_s2sendump" -pocketsphinx yes -mwfloor 1e-30 -moddeffn "$base/mdef.txt" \
        -mixwfn "$base/mixture_weights" -sendumpfn "$work/sendump.roundtrip" >/dev/null 2>&1
    cmp "$work/sendump.roundtrip" "$base/sendump" || { echo "train_mllr.sh: the sendump does not round-trip" >&2; exit 1; }
    # The context-independent part: the phones the recogniser's allphone search scores.
    prep ci-model "$base/mdef.txt" "$base/mixture_weights" "$work/model/ci_mdef.txt" "$work/model/ci_mixture_weights"
    touch "$base/.complete"
fi

# The speech: 16 kHz WAVs and transcripts (the words, with <sil> where the forced alignment has a
# pause), cepstra as sphinx_fe makes them from feat.params (mfc: bw subtracts each clip's mean,
# as the model was trained) and as the recogniser normalises them (mfc_rt: its input level and
# its adaptive cepstral mean from TTS_CEPSTRAL_MEAN, bw with -cmn none).
data="$work/data"
if [[ ! -f $data/.complete ]]; then
    rm -rf "$data" && mkdir -p "$data"
    prep human "$sdist" "$cache/src" "$labelled" dev "$data"
    prep human "$sdist" "$cache/src" "$labelled" dev2 "$data"
    touch "$data/.complete"
fi
need_tts() {
    [[ -f $data/.tts ]] && return
    bash "$repo/scripts/make_tts_domain_clips.sh" "$work/tts" >/dev/null
    prep tts "$work/tts" "$data"
    touch "$data/.tts"
}
features() { # fileids: both kinds of cepstra for its clips
    sphinx_fe -argfile "$base/feat.params" -samprate 16000 -remove_silence no -c "$1" \
        -di "$data/wav" -do "$data/mfc" -ei wav -eo mfc -mswav yes >/dev/null 2>&1
    prep runtime-features "$data" "$1" "$base/feat.params" "$data/mfc_rt"
}

# bw's statistics for OUT from the sets named (dev, dev2, tts); KIND: batch or rt; MDEF: full or ci.
stats() {
    local out=$1 kind=$2 mdef=$3
    shift 3
    mkdir -p "$out/acc"
    : >"$out/ctl" && : >"$out/lsn"
    for s in "$@"; do cat "$data/$s.fileids" >>"$out/ctl"; cat "$data/$s.transcription" >>"$out/lsn"; done
    features "$out/ctl"
    local cmn=batch cep=mfc md="$base/mdef.txt" mw="$base/mixture_weights"
    [[ $kind == rt ]] && cmn=none cep=mfc_rt
    [[ $mdef == ci ]] && md="$work/model/ci_mdef.txt" mw="$work/model/ci_mixture_weights"
    "$st/bw" -hmmdir "$base" -moddeffn "$md" -mixwfn "$mw" -ts2cbfn .ptm. -feat 1s_c_d_dd \
        -svspec 0-12/13-25/26-38 -cmn "$cmn" -agc none -dictfn "$dict" -fdictfn "$base/noisedict" \
        -ctlfn "$out/ctl" -lsnfn "$out/lsn" -cepdir "$data/$cep" -accumdir "$out/acc" >"$out/bw.log" 2>&1
    local n
    n=$(grep -c 'utt>' "$out/bw.log")
    [[ $n -eq $(wc -l <"$out/ctl") ]] || { echo "train_mllr.sh: bw took $n of $(wc -l <"$out/ctl") clips ($out/bw.log)" >&2; exit 1; }
}
# A model directory OUT/model/en-us: the shipped files, with MEANS and SENDUMP when given.
model_dir() {
    local out=$1 means=${2:-} sendump=${3:-}
    mkdir -p "$out/model/en-us"
    cp "$model"/en-us/* "$out/model/en-us/"
    [[ -n $means ]] && cp "$means" "$out/model/en-us/means"
    [[ -n $sendump ]] && cp "$sendump" "$out/model/en-us/sendump"
    return 0
}
mllr() { # OUT [mllr_solve options]
    local out=$1
    shift
    "$st/mllr_solve" -meanfn "$base/means" -varfn "$base/variances" -outmllrfn "$out/mllr_matrix" \
        -accumdir "$out/acc" "$@" >"$out/solve.log" 2>&1
    "$st/mllr_transform" -inmeanfn "$base/means" -mllrmat "$out/mllr_matrix" -outmeanfn "$out/means" >"$out/bake.log" 2>&1
    model_dir "$out" "$out/means"
}
map() { # OUT WEIGHTS(means|mixw|both) MDEF(full|ci) [map_adapt options]
    local out=$1 what=$2 mdef=$3
    shift 3
    local md="$base/mdef.txt" mw="$base/mixture_weights"
    [[ $mdef == ci ]] && md="$work/model/ci_mdef.txt" mw="$work/model/ci_mixture_weights"
    "$st/map_adapt" -moddeffn "$md" -ts2cbfn .ptm. -meanfn "$base/means" -varfn "$base/variances" \
        -mixwfn "$mw" -tmatfn "$base/transition_matrices" -accumdir "$out/acc" -mapmeanfn "$out/means" \
        -mapvarfn "$out/variances.unused" -mapmixwfn "$out/mixw" -maptmatfn "$out/tmat.unused" "$@" >"$out/map.log" 2>&1
    local means="" sendump=""
    [[ $what != mixw ]] && means="$out/means"
    if [[ $what != means ]]; then
        local full="$out/mixw"
        if [[ $mdef == ci ]]; then
            prep merge-mixw "$base/mixture_weights" "$out/mixw" "$out/mixw.full"
            full="$out/mixw.full"
        fi
        "$st/mk_s2sendump" -pocketsphinx yes -mwfloor 1e-30 -moddeffn "$base/mdef.txt" -mixwfn "$full" \
            -sendumpfn "$out/sendump" >"$out/s2.log" 2>&1
        sendump="$out/sendump"
    fi
    model_dir "$out" "$means" "$sendump"
}
tau() { echo -bayesmean no -fixedtau yes -tau "$1"; }

train() { # VARIANT FOLD TRAIN_SETS...
    local v=$1 out="$work/$1/$2"
    shift 2
    rm -rf "$out" && mkdir -p "$out"
    local kind=batch mdef=full
    [[ $v == *_rt* ]] && kind=rt
    [[ $v == ci_* ]] && mdef=ci
    if [[ $v == none ]]; then # the model as it ships: the baseline of the same pool
        model_dir "$out"
        return
    fi
    stats "$out" "$kind" "$mdef" "$@"
    case $v in
        mllr | mllr_tts | mllr_rt | mllr_rt_tts) mllr "$out" ;;
        bias | bias_rt) mllr "$out" -mllrmult no ;;
        map_bayes) map "$out" means full ;;
        map_tau* | map_rt_tau*) map "$out" means full $(tau "${v##*tau}") ;;
        map_mixw_tau*) map "$out" both full $(tau "${v##*tau}") ;;
        ci_mixw_tau*) map "$out" mixw ci $(tau "${v##*tau}") ;;
        ci_map_tau*) map "$out" both ci $(tau "${v##*tau}") ;;
        *) echo "train_mllr.sh: unknown variant $v (known: $ALL)" >&2; exit 1 ;;
    esac
}

if [[ ${MLLR_EVAL:-} == 1 ]]; then
    (cd "$repo" && nice -n 10 cargo build --release --features pocketsphinx --example mic_eval >&2)
fi
for v in $variants; do
    tts=""
    if [[ $v == *_tts ]]; then need_tts; tts=tts; fi
    train "$v" A dev2 $tts
    train "$v" B dev $tts
    echo "$v: $work/$v/A/model (trained on dev2 $tts, scored on dev), $work/$v/B/model (trained on dev $tts, scored on dev2)" >&2
    if [[ ${MLLR_EVAL:-} == 1 ]]; then
        for f in A:dev B:dev2; do
            MIC_EVAL_MODEL_DIR="$work/$v/${f%%:*}/model" MIC_EVAL_SETS=${f#*:} MIC_EVAL_DELAYS=0.2 \
                "$repo/target/release/examples/mic_eval" "$labelled" >"$work/$v/${f%%:*}/eval.txt" 2>&1 \
                || { echo "train_mllr.sh: mic_eval failed on $v ${f%%:*}:" >&2; tail -5 "$work/$v/${f%%:*}/eval.txt" >&2; exit 1; }
        done
        prep pool "$v" "$work/$v/A/eval.txt" dev "$work/$v/B/eval.txt" dev2
    fi
    # MLLR_ALL=1: also the model that would ship, trained on dev ∪ dev2 (+ the synthetic
    # clips), scored (with MLLR_EVAL=1) on the espeak-ng test clips, which no variant trains on.
    if [[ ${MLLR_ALL:-} == 1 ]]; then
        train "$v" all dev dev2 $tts
        if [[ ${MLLR_EVAL:-} == 1 ]]; then
            MIC_EVAL_MODEL_DIR="$work/$v/all/model" MIC_EVAL_SETS=espeak-ng MIC_EVAL_DELAYS=0.2 \
                "$repo/target/release/examples/mic_eval" "$labelled" >"$work/$v/all/eval.txt" 2>&1 \
                || { echo "train_mllr.sh: mic_eval failed on $v all:" >&2; tail -5 "$work/$v/all/eval.txt" >&2; exit 1; }
            echo "$v, trained on dev ∪ dev2 $tts: $(sed -n '/^recogniser/,$p' "$work/$v/all/eval.txt" | grep '^| \*\*espeak-ng\*\* | \*\*all')"
        fi
    fi
done
