/*
 * quickstart.c: the lipsync C ABI in one file. A session, an "audio callback" feeding a
 * synthetic vowel-like tone in 256-frame blocks, phonemes pushed ahead of the audio (as a TTS
 * engine would), and the game loop sampling the blendshape weights at 60 fps. No files, no
 * sound card.
 *
 * Build and run (from the repository root, after `cargo build --release`):
 *
 *   cc -std=c99 -Wall -Wextra -Iinclude examples/c/quickstart.c -Ltarget/release -llipsync \
 *      -lpthread -ldl -lm -o quickstart && LD_LIBRARY_PATH=target/release ./quickstart
 *
 * or statically (the native-static-libs list rustc prints for the staticlib on Linux):
 *
 *   cc -std=c99 -Wall -Wextra -Iinclude examples/c/quickstart.c target/release/liblipsync.a \
 *      -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc -o quickstart && ./quickstart
 *
 * Real engines call push_audio from the audio thread, push_phoneme from any thread and
 * sample from the game thread, concurrently (see the thread table in lipsync.h); this
 * example interleaves them on one thread to stay short.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "lipsync.h"

#define RATE 48000
#define BLOCK 256

static int check(lipsync_status s, const char *what) {
    if (s != LIPSYNC_STATUS_OK) {
        fprintf(stderr, "%s: %s: %s\n", what, lipsync_status_str(s), lipsync_last_error());
        return 0;
    }
    return 1;
}

int main(void) {
    printf("lipsync %s\n", lipsync_version());

    lipsync_session *session = NULL;
    if (!check(lipsync_session_new("{\"sample_rate\": 48000, \"rig\": \"oculus\", \"alphabet\": \"arpabet\"}",
                                   &session),
               "lipsync_session_new")) {
        return 1;
    }
    size_t channels = lipsync_session_channel_count(session);
    float *weights = calloc(channels, sizeof(float));

    /* "Hello": HH AH0 L OW1, then silence (times in seconds on the audio clock). */
    const lipsync_phoneme hello[] = {
        {"HH", 0.20, 0.28}, {"AH0", 0.28, 0.36}, {"L", 0.36, 0.44}, {"OW1", 0.44, 0.80}, {"sil", 0.80, 1.20},
    };
    if (!check(lipsync_session_push_phonemes(session, hello, sizeof hello / sizeof hello[0]), "push_phonemes")) {
        return 1;
    }

    /* A voiced tone, 120 Hz with harmonics, during the word. */
    float block[BLOCK];
    size_t pushed = 0;
    int frame = 0;
    const double two_pi = 6.283185307179586;
    while (frame <= 72) { /* 1.2 s at 60 fps */
        for (size_t i = 0; i < BLOCK; i++) {
            double t = (double)(pushed + i) / RATE;
            double voiced = (t > 0.2 && t < 0.8) ? 0.3 : 0.0;
            block[i] = (float)(voiced * (sin(two_pi * 120.0 * t) + 0.5 * sin(two_pi * 240.0 * t)));
        }
        if (!check(lipsync_session_push_audio(session, block, BLOCK), "push_audio")) {
            return 1;
        }
        pushed += BLOCK;
        /* Sample every 60 fps frame the audio has reached. */
        while ((double)frame / 60.0 <= (double)pushed / RATE) {
            if (!check(lipsync_session_sample(session, frame / 60.0, weights, channels), "sample")) {
                return 1;
            }
            if (frame % 6 == 0) {
                size_t best = 0;
                for (size_t c = 1; c < channels; c++) {
                    if (weights[c] > weights[best]) {
                        best = c;
                    }
                }
                printf("t=%.2fs  strongest %-4s %.2f\n", frame / 60.0, lipsync_session_channel_name(session, best),
                       weights[best]);
            }
            frame++;
        }
    }

    free(weights);
    lipsync_session_free(session);
    return 0;
}
