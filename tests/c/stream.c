/*
 * Streams a clip through the C ABI from three threads and compares with the offline bake.
 *
 *   audio thread:   pushes the clip in 256-frame blocks (then silence), like an engine's
 *                   audio callback: lipsync_session_push_audio only;
 *   phoneme thread: pushes the phonemes ahead of the audio, like a TTS engine, alternating
 *                   lipsync_session_push_phoneme and 3-item lipsync_session_push_phonemes;
 *   main thread:    samples every 60 fps frame once the audio and phonemes lead it by the
 *                   session's latency figures, and compares each frame with the reference.
 *
 * With a second argument the pattern changes:
 *   tts            a TTS's pattern: every phoneme pushed first, in one call; the audio thread
 *                  pushes as fast as the ring allows (far faster than real time), staying at
 *                  most AHEAD_S ahead of the sampling time; the main thread samples each frame
 *                  once the audio head is LAG_S past it (more lead than lipsync_latency asks);
 *   tts-worker     the same with lipsync_session_start_worker (sampling only reads).
 * In every pattern the audio ends with the clip: once the audio thread is done the main
 * thread calls lipsync_session_flush_audio, and the clip's last frames must match too.
 *
 * Usage: stream DIR [tts|tts-worker], where DIR holds (written by tests/c_abi.rs)
 *   config.json    the session configuration
 *   audio.f32      mono float32 samples, native endianness
 *   phonemes.tsv   start_s TAB end_s TAB symbol, one per line
 *   reference.csv  a header line of channel names, then one line of weights per 60 fps frame
 * Exit status 0 when every frame matches within 1e-4 and nothing was dropped or late.
 *
 * The threads synchronise through a mutex and a condition variable only to pace themselves,
 * as real time would: the audio runs at most the audio lead plus 0.25 s ahead of the sampling
 * time (an engine's callback runs just ahead of playback; audio more than the config's
 * `history_s` ahead of the sampling time would make the session forget what is being
 * sampled), and the phonemes run ahead of the audio like a TTS engine's. The lipsync calls
 * themselves run outside the lock, concurrently.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lipsync.h"

#define BLOCK 256
#define FPS 60.0
#define TOLERANCE 1e-4
#define MAX_PHONEMES 4096
#define MAX_SYMBOL 32
#define LAG_S 1.0
#define AHEAD_S 1.5

typedef struct {
    double start_s, end_s;
    char symbol[MAX_SYMBOL];
} phoneme;

typedef struct {
    lipsync_session *session;
    unsigned sample_rate;
    const float *audio;
    size_t audio_len;
    const phoneme *phonemes;
    size_t phoneme_count;
    double phoneme_lead_s; /* phonemes are pushed this far ahead of the audio */
    size_t ahead_frames;   /* frames the audio may run ahead of the sampling time */

    pthread_mutex_t mu;
    pthread_cond_t cv;
    size_t audio_pushed;      /* frames pushed */
    int audio_done;           /* the whole clip is pushed */
    size_t sampled_frames;    /* the last sampling time, in frames */
    double phonemes_known_s;  /* start of the first phoneme not yet pushed (or HUGE_VAL) */
    int done;
    int failed;
} shared_state;

static void fail(shared_state *st, const char *what, lipsync_status s) {
    fprintf(stderr, "%s: %s (%u): %s\n", what, lipsync_status_str(s), (unsigned)s, lipsync_last_error());
    pthread_mutex_lock(&st->mu);
    st->failed = 1;
    st->done = 1;
    pthread_cond_broadcast(&st->cv);
    pthread_mutex_unlock(&st->mu);
}

static void *audio_thread(void *arg) {
    shared_state *st = arg;
    size_t pos = 0;
    while (pos < st->audio_len) {
        pthread_mutex_lock(&st->mu);
        while (!st->done && st->audio_pushed + BLOCK > st->sampled_frames + st->ahead_frames) {
            pthread_cond_wait(&st->cv, &st->mu);
        }
        int done = st->done;
        pthread_mutex_unlock(&st->mu);
        if (done) {
            return NULL;
        }
        const float *block = st->audio + pos;
        size_t n = st->audio_len - pos < BLOCK ? st->audio_len - pos : BLOCK;
        lipsync_status s = lipsync_session_push_audio(st->session, block, n);
        if (s != LIPSYNC_STATUS_OK) {
            fail(st, "push_audio", s);
            return NULL;
        }
        pos += n;
        pthread_mutex_lock(&st->mu);
        st->audio_pushed += n;
        st->audio_done = pos >= st->audio_len;
        pthread_cond_broadcast(&st->cv);
        pthread_mutex_unlock(&st->mu);
    }
    return NULL;
}

static void *phoneme_thread(void *arg) {
    shared_state *st = arg;
    size_t next = 0;
    int batch = 0;
    while (next < st->phoneme_count) {
        pthread_mutex_lock(&st->mu);
        while (!st->done &&
               st->phonemes[next].start_s >= (double)st->audio_pushed / st->sample_rate + st->phoneme_lead_s) {
            pthread_cond_wait(&st->cv, &st->mu);
        }
        int done = st->done;
        pthread_mutex_unlock(&st->mu);
        if (done) {
            return NULL;
        }
        size_t end = next + (batch ? 3 : 1);
        if (end > st->phoneme_count) {
            end = st->phoneme_count;
        }
        lipsync_status s;
        if (batch) {
            lipsync_phoneme items[3];
            for (size_t i = next; i < end; i++) {
                items[i - next].symbol = st->phonemes[i].symbol;
                items[i - next].start_s = st->phonemes[i].start_s;
                items[i - next].end_s = st->phonemes[i].end_s;
            }
            s = lipsync_session_push_phonemes(st->session, items, end - next);
        } else {
            const phoneme *p = &st->phonemes[next];
            s = lipsync_session_push_phoneme(st->session, p->symbol, p->start_s, p->end_s);
        }
        if (s != LIPSYNC_STATUS_OK) {
            fail(st, "push_phoneme(s)", s);
            return NULL;
        }
        next = end;
        batch = !batch;
        pthread_mutex_lock(&st->mu);
        st->phonemes_known_s = next < st->phoneme_count ? st->phonemes[next].start_s : HUGE_VAL;
        pthread_cond_broadcast(&st->cv);
        pthread_mutex_unlock(&st->mu);
    }
    return NULL;
}

static char *read_file(const char *dir, const char *name, size_t *len) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        return NULL;
    }
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)size + 1);
    if (!buf || fread(buf, 1, (size_t)size, f) != (size_t)size) {
        fprintf(stderr, "cannot read %s\n", path);
        free(buf);
        fclose(f);
        return NULL;
    }
    fclose(f);
    buf[size] = '\0';
    *len = (size_t)size;
    return buf;
}

int main(int argc, char **argv) {
    if (argc < 2 || argc > 3) {
        fprintf(stderr, "usage: %s DIR [tts|tts-worker]\n", argv[0]);
        return 2;
    }
    const char *dir = argv[1];
    const char *pattern = argc == 3 ? argv[2] : "paced";
    int tts = strcmp(pattern, "tts") == 0 || strcmp(pattern, "tts-worker") == 0;
    int worker = strcmp(pattern, "tts-worker") == 0;
    if (!tts && strcmp(pattern, "paced") != 0) {
        fprintf(stderr, "unknown pattern %s\n", pattern);
        return 2;
    }
    size_t len = 0, audio_bytes = 0, tsv_len = 0, csv_len = 0;
    char *config = read_file(dir, "config.json", &len);
    char *audio = read_file(dir, "audio.f32", &audio_bytes);
    char *tsv = read_file(dir, "phonemes.tsv", &tsv_len);
    char *csv = read_file(dir, "reference.csv", &csv_len);
    if (!config || !audio || !tsv || !csv) {
        return 2;
    }

    static phoneme phonemes[MAX_PHONEMES];
    size_t phoneme_count = 0;
    double longest = 0.0;
    for (char *line = strtok(tsv, "\n"); line; line = strtok(NULL, "\n")) {
        phoneme *p = &phonemes[phoneme_count];
        if (phoneme_count == MAX_PHONEMES || sscanf(line, "%lf\t%lf\t%31s", &p->start_s, &p->end_s, p->symbol) != 3) {
            fprintf(stderr, "bad phoneme line: %s\n", line);
            return 2;
        }
        if (p->end_s - p->start_s > longest) {
            longest = p->end_s - p->start_s;
        }
        phoneme_count++;
    }

    lipsync_session *session = NULL;
    lipsync_status s = lipsync_session_new(config, &session);
    if (s != LIPSYNC_STATUS_OK) {
        fprintf(stderr, "lipsync_session_new: %s: %s\n", lipsync_status_str(s), lipsync_last_error());
        return 1;
    }
    if (worker && (s = lipsync_session_start_worker(session, 0.001)) != LIPSYNC_STATUS_OK) {
        fprintf(stderr, "lipsync_session_start_worker: %s: %s\n", lipsync_status_str(s), lipsync_last_error());
        return 1;
    }
    size_t channels = lipsync_session_channel_count(session);
    lipsync_latency lat;
    if (lipsync_session_latency(session, &lat) != LIPSYNC_STATUS_OK) {
        return 1;
    }

    /* The reference: a header of channel names, then frames. */
    char *save = NULL;
    char *header = strtok_r(csv, "\n", &save);
    size_t ch = 0;
    for (char *name = strtok(header, ","); name; name = strtok(NULL, ","), ch++) {
        const char *ours = lipsync_session_channel_name(session, ch);
        if (!ours || strcmp(ours, name) != 0) {
            fprintf(stderr, "channel %zu: reference %s, session %s\n", ch, name, ours ? ours : "(null)");
            return 1;
        }
    }
    if (ch != channels || lipsync_session_channel_name(session, channels) != NULL) {
        fprintf(stderr, "channel count: reference %zu, session %zu\n", ch, channels);
        return 1;
    }
    size_t frame_cap = 1 << 16, frame_count = 0;
    float *reference = malloc(frame_cap * channels * sizeof(float));
    for (char *line = strtok_r(NULL, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        char *p = line;
        for (size_t c = 0; c < channels; c++) {
            char *endp;
            reference[frame_count * channels + c] = strtof(p, &endp);
            if (endp == p) {
                fprintf(stderr, "bad reference line %zu\n", frame_count);
                return 2;
            }
            p = *endp == ',' ? endp + 1 : endp;
        }
        if (++frame_count == frame_cap) {
            fprintf(stderr, "reference too long\n");
            return 2;
        }
    }

    shared_state st;
    memset(&st, 0, sizeof st);
    st.session = session;
    st.sample_rate = 16000;
    {
        const char *rate = strstr(config, "\"sample_rate\":");
        if (rate) {
            st.sample_rate = (unsigned)strtoul(rate + strlen("\"sample_rate\":"), NULL, 10);
        }
    }
    st.audio = (const float *)(const void *)audio;
    st.audio_len = audio_bytes / sizeof(float);
    st.phonemes = phonemes;
    st.phoneme_count = phoneme_count;
    double phoneme_lead = lat.phoneme_lead_s + longest;
    double audio_lead = lat.max_onset_s + longest + lat.weight_settle_s;
    st.phoneme_lead_s = phoneme_lead;
    /* Like an engine's audio callback, the audio runs a little ahead of playback (the
     * sampling time), never seconds ahead; the ring (4 s in the config) never fills. A TTS
     * runs further ahead, as fast as it can. */
    st.ahead_frames = (size_t)((tts ? AHEAD_S : audio_lead + 0.25) * st.sample_rate);
    st.phonemes_known_s = phoneme_count ? phonemes[0].start_s : HUGE_VAL;
    if (tts) {
        /* Every phoneme first, in one call, before any audio. */
        lipsync_phoneme *items = malloc((phoneme_count ? phoneme_count : 1) * sizeof *items);
        for (size_t i = 0; i < phoneme_count; i++) {
            items[i].symbol = phonemes[i].symbol;
            items[i].start_s = phonemes[i].start_s;
            items[i].end_s = phonemes[i].end_s;
        }
        s = lipsync_session_push_phonemes(session, items, phoneme_count);
        free(items);
        if (s != LIPSYNC_STATUS_OK) {
            fprintf(stderr, "push_phonemes: %s: %s\n", lipsync_status_str(s), lipsync_last_error());
            return 1;
        }
        st.phoneme_count = 0; /* the phoneme thread has nothing left to do */
        st.phonemes_known_s = HUGE_VAL;
        audio_lead = LAG_S;
    }
    pthread_mutex_init(&st.mu, NULL);
    pthread_cond_init(&st.cv, NULL);

    pthread_t audio_tid, phoneme_tid;
    if (pthread_create(&audio_tid, NULL, audio_thread, &st) != 0 ||
        pthread_create(&phoneme_tid, NULL, phoneme_thread, &st) != 0) {
        fprintf(stderr, "pthread_create failed\n");
        return 1;
    }

    float *row = malloc(channels * sizeof(float));
    double worst = 0.0;
    size_t worst_frame = 0, worst_channel = 0, sampled = 0;
    int flushed = 0;
    for (size_t i = 0; i < frame_count; i++) {
        double t = (double)i / FPS;
        pthread_mutex_lock(&st.mu);
        while (!st.failed && !st.audio_done &&
               ((double)st.audio_pushed / st.sample_rate < t + audio_lead || st.phonemes_known_s < t + phoneme_lead)) {
            pthread_cond_wait(&st.cv, &st.mu);
        }
        int failed = st.failed;
        int audio_done = st.audio_done;
        pthread_mutex_unlock(&st.mu);
        if (failed) {
            break;
        }
        /* A worker analyses on its own thread: wait until what it published covers t. */
        while (worker && !audio_done && lipsync_session_analysed_s(session) < t + lat.max_onset_s + longest + lat.weight_settle_s) {
            struct timespec pause = {0, 200000};
            nanosleep(&pause, NULL);
        }
        if (audio_done && !flushed) {
            /* The utterance is complete: analyse it to its end, as the bake does. */
            s = lipsync_session_flush_audio(session);
            if (s != LIPSYNC_STATUS_OK) {
                fail(&st, "flush_audio", s);
                break;
            }
            flushed = 1;
        }
        s = lipsync_session_sample(session, t, row, channels);
        if (s != LIPSYNC_STATUS_OK) {
            fail(&st, "sample", s);
            break;
        }
        sampled++;
        for (size_t c = 0; c < channels; c++) {
            double d = fabs((double)row[c] - (double)reference[i * channels + c]);
            if (d > worst) {
                worst = d;
                worst_frame = i;
                worst_channel = c;
            }
        }
        pthread_mutex_lock(&st.mu);
        st.sampled_frames = (size_t)(t * st.sample_rate);
        pthread_cond_broadcast(&st.cv);
        pthread_mutex_unlock(&st.mu);
    }
    pthread_mutex_lock(&st.mu);
    st.done = 1;
    pthread_cond_broadcast(&st.cv);
    pthread_mutex_unlock(&st.mu);
    pthread_join(audio_tid, NULL);
    pthread_join(phoneme_tid, NULL);

    lipsync_counters counters;
    memset(&counters, 0, sizeof counters);
    s = lipsync_session_counters(session, &counters);
    int ok = !st.failed && s == LIPSYNC_STATUS_OK && sampled == frame_count && worst <= TOLERANCE &&
             counters.dropped_frames == 0 && counters.late_phonemes == 0 && counters.rejected_phonemes == 0;
    printf("%s: frames %zu/%zu, channels %zu, phonemes %zu, max diff %.3g at frame %zu channel %s; "
           "dropped %llu, late %llu, rejected %llu: %s\n",
           pattern, sampled, frame_count, channels, phoneme_count, worst, worst_frame,
           lipsync_session_channel_name(session, worst_channel), (unsigned long long)counters.dropped_frames,
           (unsigned long long)counters.late_phonemes, (unsigned long long)counters.rejected_phonemes,
           ok ? "ok" : "FAIL");

    lipsync_session_free(session);
    pthread_mutex_destroy(&st.mu);
    pthread_cond_destroy(&st.cv);
    free(row);
    free(reference);
    free(config);
    free(audio);
    free(tsv);
    free(csv);
    return ok ? 0 : 1;
}
