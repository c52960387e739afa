/*
 * The recogniser and live text modes through the C ABI (feature `pocketsphinx`):
 * lipsync_session_new_recogniser / lipsync_session_new_live_text make an ordinary
 * lipsync_session that the usual calls drive. Run by tests/c_decoded.rs as
 *   decoded DIR MODE
 * with DIR holding clip.f32 (mono float samples), rate.txt and, for MODE "text", text.txt; it
 * pushes the clip in 160-frame blocks (waiting for the decoder to keep up, as a live stream
 * would), flushes, samples every 10 ms and writes the weights to DIR/out.f32 for the test to
 * compare with the Rust MicSession / TextSession. MODE "calibrated" is the recogniser with its
 * cepstral mean started from the clip itself: lipsync_recogniser_cepstral_mean's JSON passed
 * back as "cepstral_mean" (the JSON also goes to DIR/mean.json). Also checks the documented
 * statuses. Exit status 0 when every check passes.
 */
#define _POSIX_C_SOURCE 199309L /* nanosleep under -std=c99 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lipsync.h"
#include "check.h"

static float *read_floats(const char *path, size_t *count) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long bytes = ftell(f);
    fseek(f, 0, SEEK_SET);
    float *data = malloc((size_t)bytes);
    *count = fread(data, sizeof(float), (size_t)bytes / sizeof(float), f);
    fclose(f);
    return data;
}

static void read_text(const char *path, char *out, size_t cap) {
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(out, 1, cap - 1, f) : 0;
    out[n] = '\0';
    if (f) fclose(f);
}

static void pause_ms(long ms) {
    struct timespec t = {0, ms * 1000000L};
    nanosleep(&t, NULL);
}

/* The documented failures: nothing written to out on failure, text calls refused on a
 * session that takes no text. */
static void statuses(void) {
    lipsync_session *s = NULL;
    CHECK(lipsync_session_new_recogniser(NULL, NULL, NULL) == LIPSYNC_STATUS_NULL_ARGUMENT);
    CHECK(lipsync_session_new_recogniser(NULL, "{\"no_such_key\": 1}", &s) == LIPSYNC_STATUS_INVALID_CONFIG);
    CHECK(error_mentions("no_such_key"));
    CHECK(lipsync_session_new_recogniser(NULL, "{\"model_dir\": \"/nonexistent\"}", &s) ==
          LIPSYNC_STATUS_INVALID_CONFIG);
    CHECK(lipsync_session_new_live_text("{\"sample_rate\": 1}", NULL, &s) == LIPSYNC_STATUS_INVALID_CONFIG);
    CHECK(s == NULL);
    CHECK(lipsync_session_push_text(NULL, "hello", NULL) == LIPSYNC_STATUS_NULL_ARGUMENT);
    CHECK(lipsync_session_decoded_s(NULL) == 0.0);

    lipsync_session *plain = NULL;
    CHECK(lipsync_session_new("{\"sample_rate\": 16000}", &plain) == LIPSYNC_STATUS_OK);
    uint64_t id = 77;
    CHECK(lipsync_session_push_text(plain, "hello", &id) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(id == 77);
    CHECK(lipsync_session_clear_text_after(plain, 0.0) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(lipsync_session_decoded_s(plain) == 0.0);
    lipsync_session_free(plain);

    lipsync_session *text = NULL;
    CHECK(lipsync_session_new_live_text("{\"sample_rate\": 16000}", "{\"output_delay_s\": 0.25}", &text) ==
          LIPSYNC_STATUS_OK);
    CHECK(fabs(lipsync_session_output_delay_s(text) - 0.25) < 1e-12);
    CHECK(lipsync_session_push_text(text, "?!", &id) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(lipsync_session_push_text_at(text, "hello", -1.0, &id) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(lipsync_session_push_text(text, NULL, &id) == LIPSYNC_STATUS_NULL_ARGUMENT);
    CHECK(id == 77);
    CHECK(lipsync_session_push_text(text, "hello", &id) == LIPSYNC_STATUS_OK);
    CHECK(id == 0);
    CHECK(lipsync_session_push_text(text, "again", NULL) == LIPSYNC_STATUS_OK);
    CHECK(lipsync_session_clear_text_after(text, NAN) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(lipsync_session_clear_text_after(text, 0.0) == LIPSYNC_STATUS_OK);
    lipsync_session_free(text);
}

/* A recogniser_json with `mean` (a JSON value) as its "cepstral_mean". */
static int recogniser_with(const char *mean, lipsync_session **out) {
    char json[2048];
    snprintf(json, sizeof json, "{\"cepstral_mean\": %s}", mean);
    return lipsync_session_new_recogniser(NULL, json, out);
}

/* lipsync_recogniser_cepstral_mean's statuses, and "cepstral_mean" validated by both
 * constructors. `clip` is speech at `rate`. */
static void calibration_statuses(const float *clip, size_t count, unsigned rate) {
    char *json = NULL;
    CHECK(lipsync_recogniser_cepstral_mean(clip, count, rate, NULL, NULL) == LIPSYNC_STATUS_NULL_ARGUMENT);
    CHECK(lipsync_recogniser_cepstral_mean(NULL, 10, rate, NULL, &json) == LIPSYNC_STATUS_NULL_ARGUMENT);
    CHECK(lipsync_recogniser_cepstral_mean(clip, count, 1, NULL, &json) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(error_mentions("sample_rate"));
    float silence[16000] = {0};
    CHECK(lipsync_recogniser_cepstral_mean(silence, 16000, 16000, NULL, &json) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(error_mentions("no speech"));
    CHECK(lipsync_recogniser_cepstral_mean(NULL, 0, 16000, NULL, &json) == LIPSYNC_STATUS_INVALID_ARGUMENT);
    /* The clip's first second: less speech than a calibration needs, and the message says so. */
    CHECK(lipsync_recogniser_cepstral_mean(clip, count < rate ? count : rate, rate, NULL, &json) ==
          LIPSYNC_STATUS_INVALID_ARGUMENT);
    CHECK(error_mentions("s of speech; a calibration needs at least 3.00 s"));
    CHECK(lipsync_recogniser_cepstral_mean(clip, count, rate, "{\"no_such_key\": 1}", &json) ==
          LIPSYNC_STATUS_INVALID_CONFIG);
    CHECK(lipsync_recogniser_cepstral_mean(clip, count, rate, "{\"model_dir\": \"/nonexistent\"}", &json) ==
          LIPSYNC_STATUS_INVALID_CONFIG);
    CHECK(json == NULL);
    lipsync_string_free(NULL);

    lipsync_session *s = NULL;
    const char *bad[] = {
        "\"fixed\"",
        "7",
        "{\"start\": [1, 2, 3], \"prior_frames\": 500}",
        "{\"start\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]}",
        "{\"start\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13], \"prior_frames\": 0}",
        "{\"start\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13], \"prior_frames\": 2000}",
        "{\"start\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13], \"prior_frames\": 500, \"x\": 1}",
        "{\"start\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, \"a\"], \"prior_frames\": 500}",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        CHECK(recogniser_with(bad[i], &s) == LIPSYNC_STATUS_INVALID_CONFIG);
        CHECK(error_mentions("cepstral_mean"));
        char aligner[2048];
        snprintf(aligner, sizeof aligner, "{\"cepstral_mean\": %s}", bad[i]);
        CHECK(lipsync_session_new_live_text(NULL, aligner, &s) == LIPSYNC_STATUS_INVALID_CONFIG);
        CHECK(error_mentions("cepstral_mean"));
    }
    CHECK(s == NULL);
    CHECK(error_mentions("cepstral_mean"));
    const char *good[] = {"\"library\"", "\"adaptive\"",
                          "{\"prior_frames\": 1, \"start\": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]}"};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
        CHECK(recogniser_with(good[i], &s) == LIPSYNC_STATUS_OK);
        lipsync_session_free(s);
        s = NULL;
    }
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: decoded DIR recogniser|text|calibrated\n");
        return 2;
    }
    statuses();
    char path[4096], text[4096], config[256];
    snprintf(path, sizeof path, "%s/rate.txt", argv[1]);
    read_text(path, text, sizeof text);
    unsigned rate = (unsigned)strtoul(text, NULL, 10);
    snprintf(path, sizeof path, "%s/clip.f32", argv[1]);
    size_t count = 0;
    float *clip = read_floats(path, &count);
    CHECK(clip != NULL && count > 0 && rate > 0);
    if (!clip) return 1;
    snprintf(config, sizeof config, "{\"sample_rate\": %u, \"rig\": \"paper\"}", rate);
    int text_mode = strcmp(argv[2], "text") == 0;
    lipsync_session *s = NULL;
    double step_s;
    if (strcmp(argv[2], "calibrated") == 0) {
        calibration_statuses(clip, count, rate);
        char *mean = NULL;
        CHECK(lipsync_recogniser_cepstral_mean(clip, count, rate, NULL, &mean) == LIPSYNC_STATUS_OK);
        if (!mean) return 1;
        CHECK(strstr(mean, "\"start\":[") != NULL && strstr(mean, "\"prior_frames\":500") != NULL);
        snprintf(path, sizeof path, "%s/mean.json", argv[1]);
        FILE *m = fopen(path, "wb");
        CHECK(m != NULL);
        if (m) {
            fputs(mean, m);
            fclose(m);
        }
        char recogniser[2048];
        snprintf(recogniser, sizeof recogniser, "{\"cepstral_mean\": %s}", mean);
        /* The live text aligner takes the same value. */
        CHECK(lipsync_session_new_live_text(config, recogniser, &s) == LIPSYNC_STATUS_OK);
        lipsync_session_free(s);
        s = NULL;
        CHECK(lipsync_session_new_recogniser(config, recogniser, &s) == LIPSYNC_STATUS_OK);
        lipsync_string_free(mean);
        step_s = 0.05;
    } else if (text_mode) {
        CHECK(lipsync_session_new_live_text(config, NULL, &s) == LIPSYNC_STATUS_OK);
        snprintf(path, sizeof path, "%s/text.txt", argv[1]);
        read_text(path, text, sizeof text);
        CHECK(lipsync_session_push_text_at(s, text, 0.0, NULL) == LIPSYNC_STATUS_OK);
        step_s = 0.05;
        CHECK(fabs(lipsync_session_output_delay_s(s) - 0.15) < 1e-12);
    } else {
        CHECK(lipsync_session_new_recogniser(config, NULL, &s) == LIPSYNC_STATUS_OK);
        CHECK(lipsync_session_push_text(s, "hello", NULL) == LIPSYNC_STATUS_INVALID_ARGUMENT);
        step_s = 0.05;
        CHECK(fabs(lipsync_session_output_delay_s(s) - 0.2) < 1e-12);
    }
    if (!s) return 1;
    size_t step = (size_t)(step_s * rate);
    size_t pushed = 0;
    while (pushed < count) {
        size_t n = count - pushed < 160 ? count - pushed : 160;
        CHECK(lipsync_session_push_audio(s, clip + pushed, n) == LIPSYNC_STATUS_OK);
        pushed += n;
        CHECK(lipsync_session_update(s) == LIPSYNC_STATUS_OK);
        /* All but a partial step (the decoder takes whole steps; as MicSession::wait_decoded
           waits, a flush or a line's start may end one early). */
        double want = pushed >= step ? (double)(pushed - step + 1) / rate : 0.0;
        for (int spin = 0; lipsync_session_decoded_s(s) < want - 1e-9 && spin < 100000; spin++) pause_ms(1);
        CHECK(lipsync_session_decoded_s(s) >= want - 1e-9);
    }
    CHECK(lipsync_session_flush_audio(s) == LIPSYNC_STATUS_OK);
    size_t channels = lipsync_session_channel_count(s);
    size_t frames = (size_t)((double)count / rate * 100.0);
    float *out = calloc(frames * channels, sizeof(float));
    for (size_t k = 0; k < frames; k++) {
        CHECK(lipsync_session_sample(s, (double)k * 0.01, out + k * channels, channels) == LIPSYNC_STATUS_OK);
    }
    snprintf(path, sizeof path, "%s/out.f32", argv[1]);
    FILE *f = fopen(path, "wb");
    CHECK(f != NULL);
    if (f) {
        fwrite(out, sizeof(float), frames * channels, f);
        fclose(f);
    }
    lipsync_session_free(s);
    free(out);
    free(clip);
    printf("decoded %s: %zu frames x %zu channels: %s\n", argv[2], frames, channels, failures ? "FAILED" : "ok");
    return failures ? 1 : 0;
}
