/*
 * espeak_phonemes.c - synthesize speech with espeak-ng and write the audio
 * together with sample-exact phoneme (and word) timings.
 *
 * Build:
 *   cc -std=c99 -O2 -Wall -Wextra -Werror scripts/espeak_phonemes.c -lespeak-ng -o /tmp/espeak_phonemes
 *
 * Usage:
 *   espeak_phonemes TEXT VOICE RATE PITCH AMPLITUDE OUTBASE [--range N] [--dump-events]
 *
 *   TEXT       UTF-8 text to speak
 *   VOICE      espeak-ng voice name, optionally with a variant: en-us, en-us+f3, ...
 *   RATE       words per minute (espeak accepts 80..450)
 *   PITCH      base pitch 0..100 (50 = voice default)
 *   AMPLITUDE  0..200 (100 = default)
 *   OUTBASE    writes OUTBASE.wav, OUTBASE.tsv and OUTBASE.words.tsv
 *   --range N  pitch range 0..100 (default: leave the voice's default, 50)
 *   --dump-events  print every callback and event to stderr (debugging)
 *
 * Outputs (all times in seconds, printed with 6 decimals = sample exact at 22050 Hz):
 *   OUTBASE.wav        mono 16-bit PCM at espeak's native rate (22050 Hz)
 *   OUTBASE.tsv        start_s<TAB>end_s<TAB>phoneme   (IPA, as espeak-ng names it)
 *   OUTBASE.words.tsv  start_s<TAB>end_s<TAB>word
 *
 * How espeak-ng 1.51 delivers events (observed with --dump-events):
 *   - The synth callback is called once per audio chunk (~1081 samples); the
 *     events of that chunk follow in an array terminated by
 *     espeakEVENT_LIST_TERMINATED. A final call with 0 samples carries
 *     espeakEVENT_MSG_TERMINATED.
 *   - event->sample is an ABSOLUTE sample index from the start of the message
 *     (audio_position is the same, truncated to ms). We use `sample`.
 *   - Each espeakEVENT_PHONEME has the IPA name in id.string (8 bytes, NUL
 *     terminated only when shorter than 8). Stress marks are not included;
 *     several IPA symbols may share one event (e.g. "ɑːɹ", "oʊ", "aɪ").
 *   - Pauses are reported as PHONEME events with an EMPTY name: one at the
 *     start of a clause-final pause and another one at the clause end, at the
 *     same sample as espeakEVENT_END. Commas produce the same pair.
 *   - espeakEVENT_WORD arrives at or slightly before the first phoneme of the
 *     word (before a word-initial stop, the preceding phoneme still runs until
 *     the stop's event). Phoneme events carry the text_position of their word.
 *   - After the last espeakEVENT_END there may be a few more samples of audio.
 *
 * Decisions for the TSV:
 *   - A phoneme runs from its event's sample to the next phoneme event's sample.
 *   - Empty-name (pause) events become rows labelled "_". Audio before the
 *     first phoneme event is also a "_" row, and the last row ends at the end
 *     of the audio. So rows tile [0, duration] exactly, without gaps.
 *   - Consecutive "_" rows are merged; zero-length rows are dropped.
 *   - Word rows span the phoneme rows that carry the word's text position
 *     (so word boundaries coincide with phoneme boundaries); pauses are not
 *     part of any word. espeak may fold a short word into the previous one
 *     ("I am" gives one WORD event); the label is then "I am".
 */

#include <espeak-ng/speak_lib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_EV 100000

typedef struct {
	long sample;
	int text_pos;
	char name[9];
} Phon;

typedef struct {
	long sample;
	int text_pos;
	int length;
} Word;

static short *g_audio = NULL;
static long g_nsamples = 0, g_cap = 0;
static Phon g_ph[MAX_EV];
static int g_nph = 0;
static Word g_wd[MAX_EV];
static int g_nwd = 0;
static int g_dump = 0;
static int g_overflow = 0;

static const char *ev_name(int t)
{
	switch (t) {
	case espeakEVENT_WORD: return "WORD";
	case espeakEVENT_SENTENCE: return "SENTENCE";
	case espeakEVENT_MARK: return "MARK";
	case espeakEVENT_PLAY: return "PLAY";
	case espeakEVENT_END: return "END";
	case espeakEVENT_MSG_TERMINATED: return "MSG_TERMINATED";
	case espeakEVENT_PHONEME: return "PHONEME";
	case espeakEVENT_SAMPLERATE: return "SAMPLERATE";
	default: return "?";
	}
}

static int synth_cb(short *wav, int numsamples, espeak_EVENT *ev)
{
	if (g_dump)
		fprintf(stderr, "callback: %d samples (audio so far %ld)\n", numsamples, g_nsamples);
	if (wav && numsamples > 0) {
		if (g_nsamples + numsamples > g_cap) {
			long ncap = g_cap ? g_cap * 2 : 1 << 16;
			while (ncap < g_nsamples + numsamples) ncap *= 2;
			short *p = realloc(g_audio, (size_t)ncap * sizeof(short));
			if (!p) { fprintf(stderr, "out of memory\n"); return 1; }
			g_audio = p;
			g_cap = ncap;
		}
		memcpy(g_audio + g_nsamples, wav, (size_t)numsamples * sizeof(short));
		g_nsamples += numsamples;
	}
	for (; ev && ev->type != espeakEVENT_LIST_TERMINATED; ev++) {
		if (ev->type == espeakEVENT_PHONEME) {
			if (g_nph >= MAX_EV) { g_overflow = 1; continue; }
			Phon *p = &g_ph[g_nph++];
			p->sample = ev->sample;
			p->text_pos = ev->text_position;
			memcpy(p->name, ev->id.string, 8); /* may lack a NUL when full */
			p->name[8] = '\0';
		} else if (ev->type == espeakEVENT_WORD) {
			if (g_nwd >= MAX_EV) { g_overflow = 1; continue; }
			Word *w = &g_wd[g_nwd++];
			w->sample = ev->sample;
			w->text_pos = ev->text_position;
			w->length = ev->length;
		}
		if (g_dump) {
			if (ev->type == espeakEVENT_PHONEME) {
				char s[9];
				memcpy(s, ev->id.string, 8);
				s[8] = '\0';
				fprintf(stderr, "  %-10s sample=%-7d ms=%-5d text_pos=%-3d name='%s'\n",
				        ev_name(ev->type), ev->sample, ev->audio_position, ev->text_position, s);
			} else {
				fprintf(stderr, "  %-10s sample=%-7d ms=%-5d text_pos=%-3d len=%-2d number=%d\n",
				        ev_name(ev->type), ev->sample, ev->audio_position, ev->text_position,
				        ev->length, ev->id.number);
			}
		}
	}
	return 0;
}

static void put_le(FILE *f, unsigned long v, int nbytes)
{
	for (int i = 0; i < nbytes; i++) fputc((int)((v >> (8 * i)) & 0xff), f);
}

static int write_wav(const char *path, const short *s, long n, int rate)
{
	FILE *f = fopen(path, "wb");
	if (!f) { perror(path); return -1; }
	unsigned long data = (unsigned long)n * 2;
	fwrite("RIFF", 1, 4, f); put_le(f, 36 + data, 4);
	fwrite("WAVE", 1, 4, f);
	fwrite("fmt ", 1, 4, f); put_le(f, 16, 4);
	put_le(f, 1, 2);                      /* PCM */
	put_le(f, 1, 2);                      /* mono */
	put_le(f, (unsigned long)rate, 4);
	put_le(f, (unsigned long)rate * 2, 4); /* byte rate */
	put_le(f, 2, 2);                      /* block align */
	put_le(f, 16, 2);                     /* bits */
	fwrite("data", 1, 4, f); put_le(f, data, 4);
	for (long i = 0; i < n; i++) put_le(f, (unsigned long)(unsigned short)s[i], 2);
	if (fclose(f) != 0) { perror(path); return -1; }
	return 0;
}

typedef struct {
	long start, end;
	int text_pos; /* -1 for pauses */
	char name[9];
} Row;

static Row g_rows[MAX_EV + 2];

static int cmp_phon(const void *a, const void *b)
{
	const Phon *x = a, *y = b;
	if (x->sample != y->sample) return x->sample < y->sample ? -1 : 1;
	return 0;
}

int main(int argc, char **argv)
{
	if (argc < 7) {
		fprintf(stderr,
		        "usage: %s TEXT VOICE RATE PITCH AMPLITUDE OUTBASE [--range N] [--dump-events]\n",
		        argv[0]);
		return 2;
	}
	const char *text = argv[1], *voice = argv[2], *outbase = argv[6];
	int rate = atoi(argv[3]), pitch = atoi(argv[4]), amp = atoi(argv[5]);
	int range = -1;
	for (int i = 7; i < argc; i++) {
		if (!strcmp(argv[i], "--dump-events")) g_dump = 1;
		else if (!strcmp(argv[i], "--range") && i + 1 < argc) range = atoi(argv[++i]);
		else { fprintf(stderr, "unknown option %s\n", argv[i]); return 2; }
	}

	int sr = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, NULL,
	                           espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_PHONEME_IPA);
	if (sr <= 0) { fprintf(stderr, "espeak_Initialize failed\n"); return 1; }
	espeak_SetSynthCallback(synth_cb);
	if (espeak_SetVoiceByName(voice) != EE_OK) {
		fprintf(stderr, "unknown voice '%s'\n", voice);
		return 1;
	}
	/* Parameters after the voice: selecting a voice resets them. */
	if (espeak_SetParameter(espeakRATE, rate, 0) != EE_OK ||
	    espeak_SetParameter(espeakPITCH, pitch, 0) != EE_OK ||
	    espeak_SetParameter(espeakVOLUME, amp, 0) != EE_OK ||
	    (range >= 0 && espeak_SetParameter(espeakRANGE, range, 0) != EE_OK)) {
		fprintf(stderr, "espeak_SetParameter failed\n");
		return 1;
	}
	if (espeak_Synth(text, strlen(text) + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8, NULL, NULL) != EE_OK ||
	    espeak_Synchronize() != EE_OK) {
		fprintf(stderr, "espeak_Synth failed\n");
		return 1;
	}
	espeak_Terminate();
	if (g_overflow) { fprintf(stderr, "too many events\n"); return 1; }
	if (g_nsamples == 0 || g_nph == 0) { fprintf(stderr, "no audio or no phoneme events\n"); return 1; }

	/* Events should already be in order; make sure (stable enough: equal samples keep
	   relative order only if qsort is stable, so only sort when needed). */
	int sorted = 1;
	for (int i = 1; i < g_nph; i++)
		if (g_ph[i].sample < g_ph[i - 1].sample) sorted = 0;
	if (!sorted) qsort(g_ph, (size_t)g_nph, sizeof(Phon), cmp_phon);

	/* Build rows tiling [0, nsamples]. */
	int nr = 0;
	long first = g_ph[0].sample;
	if (first > 0) {
		g_rows[nr].start = 0; g_rows[nr].end = first; g_rows[nr].text_pos = -1;
		strcpy(g_rows[nr].name, "_");
		nr++;
	}
	for (int i = 0; i < g_nph; i++) {
		long s = g_ph[i].sample;
		long e = i + 1 < g_nph ? g_ph[i + 1].sample : g_nsamples;
		if (s > g_nsamples) s = g_nsamples;
		if (e > g_nsamples) e = g_nsamples;
		if (e <= s) continue; /* zero length */
		int pause = g_ph[i].name[0] == '\0';
		if (pause && nr > 0 && g_rows[nr - 1].text_pos == -1) { /* merge pauses */
			g_rows[nr - 1].end = e;
			continue;
		}
		g_rows[nr].start = s;
		g_rows[nr].end = e;
		g_rows[nr].text_pos = pause ? -1 : g_ph[i].text_pos;
		strcpy(g_rows[nr].name, pause ? "_" : g_ph[i].name);
		nr++;
	}
	/* The tail after the last event belongs to the last row (already ends at nsamples). */

	char path[4096];
	snprintf(path, sizeof path, "%s.wav", outbase);
	if (write_wav(path, g_audio, g_nsamples, sr) != 0) return 1;

	snprintf(path, sizeof path, "%s.tsv", outbase);
	FILE *f = fopen(path, "w");
	if (!f) { perror(path); return 1; }
	for (int i = 0; i < nr; i++)
		fprintf(f, "%.6f\t%.6f\t%s\n", (double)g_rows[i].start / sr, (double)g_rows[i].end / sr,
		        g_rows[i].name);
	if (fclose(f) != 0) { perror(path); return 1; }

	/* Words: text_position is 1-based and counts characters; we slice by bytes,
	   which is exact for ASCII text (all our test clips). */
	snprintf(path, sizeof path, "%s.words.tsv", outbase);
	f = fopen(path, "w");
	if (!f) { perror(path); return 1; }
	size_t tlen = strlen(text);
	for (int w = 0; w < g_nwd; w++) {
		long ws = -1, we = -1;
		for (int i = 0; i < nr; i++) {
			if (g_rows[i].text_pos != g_wd[w].text_pos) continue;
			if (ws < 0) ws = g_rows[i].start;
			we = g_rows[i].end;
		}
		if (ws < 0) continue; /* word without phonemes */
		/* espeak sometimes merges words ("I am" -> one WORD event whose phonemes
		   all carry the first word's text position), so the label is the text up
		   to the next WORD event, without trailing spaces and punctuation. */
		size_t off = g_wd[w].text_pos > 0 ? (size_t)g_wd[w].text_pos - 1 : 0;
		size_t stop = w + 1 < g_nwd && g_wd[w + 1].text_pos > 0 ? (size_t)g_wd[w + 1].text_pos - 1 : tlen;
		if (off > tlen) off = tlen;
		if (stop > tlen) stop = tlen;
		if (stop < off + (size_t)(g_wd[w].length > 0 ? g_wd[w].length : 0))
			stop = off + (size_t)g_wd[w].length;
		if (stop > tlen) stop = tlen;
		while (stop > off && strchr(" \t\n.,;:!?\"", text[stop - 1])) stop--;
		size_t len = stop - off;
		fprintf(f, "%.6f\t%.6f\t%.*s\n", (double)ws / sr, (double)we / sr, (int)len, text + off);
	}
	if (fclose(f) != 0) { perror(path); return 1; }

	fprintf(stderr, "%s: %ld samples at %d Hz (%.3f s), %d phoneme rows, %d words\n", outbase,
	        g_nsamples, sr, (double)g_nsamples / sr, nr, g_nwd);
	free(g_audio);
	return 0;
}
