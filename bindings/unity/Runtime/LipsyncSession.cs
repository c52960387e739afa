// LipsyncSession: the C# face of a lipsync_session, mirroring the Rust Session.
//
// Threads (the C header's rules):
//   TryPushAudio / PushAudio     the one audio thread (OnAudioFilterRead): wait-free, no allocation
//   PushPhoneme(s), ClearAfter   any thread (a TTS callback, a loader)
//   Sample, Update, Counters     one thread at a time: the main thread (LateUpdate)
//   ChannelCount/Names, Latency  any thread
//   CalibrateAudioOnly           any thread but the audio thread (a loading thread: ~50 ms for a few seconds of takes)
//   TryMeasureCepstralMean       any thread but the audio thread (a loading thread: loads the model, decodes the takes)
//   AudioClockS, DecodedS        any thread
//   Dispose                      once no other call runs (the SafeHandle defers the free anyway)
// Failures throw LipsyncException with lipsync_last_error's message, read on the failing thread;
// the Try* forms return the status instead, for the audio thread, where throwing would allocate.
using System;
using System.Collections.Generic;
using System.Runtime.InteropServices;
using System.Text;

namespace Lipsync
{
    public sealed class LipsyncException : Exception
    {
        public readonly LipsyncStatus Status;

        public LipsyncException(LipsyncStatus status, string message) : base(message) { Status = status; }

        /// <summary>Builds the exception for a failed call; call it on the failing thread.</summary>
        internal static LipsyncException FromLastError(LipsyncStatus status)
        {
            return new LipsyncException(status, LipsyncSession.StatusString(status) + ": " +
                LipsyncNative.Utf8ToString(LipsyncNative.lipsync_last_error()));
        }
    }

    /// <summary>One phoneme for PushPhonemes, seconds on the audio clock.</summary>
    public struct LipsyncPhoneme
    {
        public string Symbol;
        public double StartS;
        public double EndS;

        public LipsyncPhoneme(string symbol, double startS, double endS)
        {
            Symbol = symbol;
            StartS = startS;
            EndS = endS;
        }
    }

    /// <summary>One audio-only calibration take: the speaker holding one mouth shape (Viseme:
    /// "AAA", "IEE", "UUU", "MMM", "SSS"; any of MMM AAA AHH Schwa EHH IEE OHH UUU FFF TH SSS
    /// SSH) for a second or two, as mono samples.</summary>
    public struct LipsyncCalibrationTake
    {
        public string Viseme;
        public float[] Samples;

        public LipsyncCalibrationTake(string viseme, float[] samples)
        {
            Viseme = viseme;
            Samples = samples;
        }
    }

    public sealed unsafe class LipsyncSession : IDisposable
    {
        readonly LipsyncSessionHandle handle;
        readonly string[] channelNames;
        readonly Dictionary<string, int> channelIndex;

        // UTF-8 scratch for symbols, one per calling thread (phonemes may come from any thread).
        [ThreadStatic] static byte[] utf8Scratch;
        [ThreadStatic] static LipsyncNativePhoneme[] batchScratch;

        public static string Version { get { return LipsyncNative.Utf8ToString(LipsyncNative.lipsync_version()); } }

        public static string StatusString(LipsyncStatus status)
        {
            return LipsyncNative.Utf8ToString(LipsyncNative.lipsync_status_str(status));
        }

        /// <summary>Adapts the audio-only mode's profiles to one speaker from takes (mono at
        /// sampleRate), starting from baseProfilesJson (a saved calibration) or, when null, the
        /// built-in profiles. Returns the JSON to put in a config as "audio_only_profiles" (save
        /// it for the player's next session). Takes ~50 ms for a few seconds of takes: call it from a
        /// loading thread, never the audio thread. Throws LipsyncException for a bad take (an
        /// unknown viseme, no speech) or a bad base.</summary>
        public static string CalibrateAudioOnly(LipsyncCalibrationTake[] takes, int sampleRate, string baseProfilesJson)
        {
            if (takes == null) throw new ArgumentNullException("takes");
            if (sampleRate <= 0) throw new ArgumentOutOfRangeException("sampleRate");
            var pins = new List<GCHandle>();
            var native = new LipsyncNativeCalibrationTake[Math.Max(takes.Length, 1)];
            try
            {
                for (int i = 0; i < takes.Length; i++)
                {
                    if (takes[i].Viseme == null) throw new ArgumentNullException("takes", "take " + i + " has no viseme");
                    float[] samples = takes[i].Samples ?? new float[0];
                    GCHandle name = GCHandle.Alloc(NulTerminated(takes[i].Viseme), GCHandleType.Pinned);
                    pins.Add(name);
                    GCHandle audio = GCHandle.Alloc(samples, GCHandleType.Pinned);
                    pins.Add(audio);
                    native[i].Viseme = name.AddrOfPinnedObject();
                    native[i].Samples = samples.Length == 0 ? IntPtr.Zero : audio.AddrOfPinnedObject();
                    native[i].SampleCount = (UIntPtr)(uint)samples.Length;
                }
                LipsyncStatus status;
                IntPtr profiles;
                byte[] baseJson = baseProfilesJson == null ? null : NulTerminated(baseProfilesJson);
                fixed (byte* b = baseJson)
                fixed (LipsyncNativeCalibrationTake* t = native)
                {
                    status = LipsyncNative.lipsync_audio_only_calibrate(b, t, (UIntPtr)(uint)takes.Length, (uint)sampleRate, out profiles);
                }
                if (status != LipsyncStatus.Ok) throw LipsyncException.FromLastError(status);
                try
                {
                    return LipsyncNative.Utf8ToString(LipsyncNative.lipsync_profiles_json(profiles));
                }
                finally
                {
                    LipsyncNative.lipsync_profiles_free(profiles);
                }
            }
            finally
            {
                foreach (GCHandle h in pins) h.Free();
            }
        }

        /// <summary>Makes a session from JSON (null or "" for the defaults; keys as in
        /// lipsync_session_new). Allocates everything the session needs. Throws on a bad config.</summary>
        public LipsyncSession(string configJson)
        {
            LipsyncStatus status;
            LipsyncSessionHandle h;
            byte[] config = NulTerminated(configJson ?? string.Empty);
            fixed (byte* p = config)
            {
                status = LipsyncNative.lipsync_session_new(p, out h);
            }
            if (status != LipsyncStatus.Ok)
            {
                if (h != null) h.Dispose();
                throw LipsyncException.FromLastError(status);
            }
            handle = h;
            channelNames = ReadChannelNames(h, out channelIndex);
        }

        LipsyncSession(LipsyncSessionHandle h)
        {
            handle = h;
            channelNames = ReadChannelNames(h, out channelIndex);
        }

        /// <summary>A session whose phonemes come from the phone recogniser listening to the
        /// pushed audio (the microphone mode on human speech; lipsync_session_new_recogniser),
        /// driven like any session (OutputDelayS is its declared delay). modelDir holds the
        /// PocketSphinx model (its acoustic model en-us/; null: the library's default,
        /// Debian's /usr/share/pocketsphinx/model/en-us). Returns null, with the reason, when
        /// the library was built without the recogniser, the model is missing or a setting is
        /// refused (LIPSYNC_STATUS_INVALID_CONFIG): fall back to an "audio_only" session. Loads
        /// the model (~0.2 s): a loading or the main thread, never the audio thread. Throws for
        /// any other failure.</summary>
        public static LipsyncSession TryRecogniser(string configJson, string modelDir, out string reason)
        {
            return TryRecogniser(configJson, modelDir, null, out reason);
        }

        /// <summary>TryRecogniser with the recogniser's cepstral mean started from the player's
        /// voice: cepstralMeanJson is what TryMeasureCepstralMean returned (saved with the
        /// player's settings), or "\"adaptive\"" / "\"library\"", or null for the default.
        /// A value the library refuses gives null with the reason, like a missing
        /// model.</summary>
        public static LipsyncSession TryRecogniser(string configJson, string modelDir, string cepstralMeanJson, out string reason)
        {
            string decoder = RecogniserJson(modelDir, cepstralMeanJson);
            LipsyncStatus status;
            LipsyncSessionHandle h;
            byte[] config = NulTerminated(configJson ?? string.Empty);
            byte[] rec = NulTerminated(decoder);
            fixed (byte* c = config)
            fixed (byte* r = rec)
            {
                status = LipsyncNative.lipsync_session_new_recogniser(c, r, out h);
            }
            if (status != LipsyncStatus.Ok)
            {
                if (h != null) h.Dispose();
                reason = LipsyncNative.Utf8ToString(LipsyncNative.lipsync_last_error());
                if (status == LipsyncStatus.InvalidConfig) return null;
                throw new LipsyncException(status, reason);
            }
            reason = null;
            return new LipsyncSession(h);
        }

        /// <summary>The recogniser_json for a model directory and a "cepstral_mean" value (either
        /// null: the library's default).</summary>
        static string RecogniserJson(string modelDir, string cepstralMeanJson)
        {
            var parts = new List<string>();
            if (modelDir != null) parts.Add("\"model_dir\": " + JsonString(modelDir));
            if (cepstralMeanJson != null) parts.Add("\"cepstral_mean\": " + cepstralMeanJson);
            return "{" + string.Join(", ", parts.ToArray()) + "}";
        }

        /// <summary>Measures the recogniser's start from a player's voice and microphone (a
        /// "say a sentence to set up your microphone" screen; lipsync_recogniser_cepstral_mean):
        /// samples mono at sampleRate, the player reading aloud, at least 3 s of speech (a
        /// recording of 8 s: 61–73 % of a reading's time counts). Returns the JSON to pass to TryRecogniser as cepstralMeanJson
        /// (and to save), or null with the reason when the library was built without the
        /// recogniser, the model is missing, or the audio holds too little speech (the reason
        /// says how much was heard and how much is needed: ask the player to read again) or none
        /// (LIPSYNC_STATUS_INVALID_CONFIG / _INVALID_ARGUMENT): keep the default then. Loads the
        /// model and decodes (0.18 s of CPU for 7 s of speech): a loading thread, never the audio
        /// thread. Throws for any other failure.</summary>
        public static string TryMeasureCepstralMean(float[] samples, int sampleRate, string modelDir, out string reason)
        {
            LipsyncStatus status;
            return TryMeasureCepstralMean(samples, sampleRate, modelDir, out reason, out status);
        }

        /// <summary>TryMeasureCepstralMean, also giving the status, to tell a failure a new
        /// recording can fix from one it cannot: LipsyncStatus.InvalidArgument, too little speech
        /// (ask the player to read again); LipsyncStatus.InvalidConfig, no recogniser (the
        /// library built without it, no model: another recording fails alike, keep the default
        /// start); LipsyncStatus.Ok with the JSON.</summary>
        public static string TryMeasureCepstralMean(float[] samples, int sampleRate, string modelDir, out string reason,
            out LipsyncStatus status)
        {
            if (samples == null) throw new ArgumentNullException("samples");
            if (sampleRate <= 0) throw new ArgumentOutOfRangeException("sampleRate");
            byte[] rec = NulTerminated(RecogniserJson(modelDir, null));
            IntPtr json;
            fixed (float* p = samples)
            fixed (byte* r = rec)
            {
                status = LipsyncNative.lipsync_recogniser_cepstral_mean(p, (UIntPtr)(uint)samples.Length, (uint)sampleRate, r, out json);
            }
            if (status != LipsyncStatus.Ok)
            {
                reason = LipsyncNative.Utf8ToString(LipsyncNative.lipsync_last_error());
                if (status == LipsyncStatus.InvalidConfig || status == LipsyncStatus.InvalidArgument) return null;
                throw new LipsyncException(status, reason);
            }
            try
            {
                reason = null;
                return LipsyncNative.Utf8ToString(json);
            }
            finally
            {
                LipsyncNative.lipsync_string_free(json);
            }
        }

        /// <summary>A JSON string literal (quotes and backslashes escaped).</summary>
        static string JsonString(string s)
        {
            var b = new StringBuilder("\"");
            foreach (char ch in s)
            {
                if (ch == '"' || ch == '\\') b.Append('\\').Append(ch);
                else if (ch < ' ') b.Append("\\u").Append(((int)ch).ToString("x4"));
                else b.Append(ch);
            }
            return b.Append('"').ToString();
        }

        static string[] ReadChannelNames(LipsyncSessionHandle h, out Dictionary<string, int> index)
        {
            int n = (int)LipsyncNative.lipsync_session_channel_count(h);
            var names = new string[n];
            index = new Dictionary<string, int>(n, StringComparer.Ordinal);
            for (int i = 0; i < n; i++)
            {
                names[i] = LipsyncNative.Utf8ToString(LipsyncNative.lipsync_session_channel_name(h, (UIntPtr)(uint)i));
                index[names[i]] = i;
            }
            return names;
        }

        public LipsyncSession(LipsyncConfig config) : this(config.ToJson()) { }

        public int ChannelCount { get { return channelNames.Length; } }

        /// <summary>The output channels, in Sample order (copied once at construction).</summary>
        public IList<string> ChannelNames { get { return Array.AsReadOnly(channelNames); } }

        /// <summary>The index of a channel, or -1.</summary>
        public int ChannelIndex(string name)
        {
            int i;
            return name != null && channelIndex.TryGetValue(name, out i) ? i : -1;
        }

        public bool IsDisposed { get { return handle.IsClosed; } }

        // ---- audio thread -----------------------------------------------------------------

        /// <summary>Pushes `frames` interleaved frames from data[offset..]. Never throws and never
        /// allocates: a disposed session gives NullArgument, a short array InvalidArgument.</summary>
        public LipsyncStatus TryPushAudio(float[] data, int offset, int frames, int channels)
        {
            if (data == null || offset < 0 || frames < 0 || channels <= 0 ||
                (long)offset + (long)frames * channels > data.Length)
                return LipsyncStatus.InvalidArgument;
            bool added = false;
            try
            {
                try { handle.DangerousAddRef(ref added); }
                catch (ObjectDisposedException) { return LipsyncStatus.NullArgument; }
                fixed (float* p = data)
                {
                    // A zero-length array pins to null; the library wants a pointer even for 0 frames.
                    float dummy = 0f;
                    float* src = data.Length == 0 ? &dummy : p + offset;
                    return LipsyncNative.lipsync_session_push_audio(handle.DangerousGetHandle(), src, (UIntPtr)(uint)frames);
                }
            }
            finally
            {
                if (added) handle.DangerousRelease();
            }
        }

        public void PushAudio(float[] data, int offset, int frames, int channels)
        {
            Check(TryPushAudio(data, offset, frames, channels));
        }

        // ---- any thread -------------------------------------------------------------------

        /// <summary>Schedules one phoneme on the audio clock. No allocation once this thread's
        /// scratch buffer has grown to the longest symbol.</summary>
        public LipsyncStatus TryPushPhoneme(string symbol, double startS, double endS)
        {
            if (symbol == null) return LipsyncStatus.NullArgument;
            byte[] buf = Scratch(symbol);
            int len = Encoding.UTF8.GetBytes(symbol, 0, symbol.Length, buf, 0);
            buf[len] = 0;
            fixed (byte* p = buf)
            {
                return LipsyncNative.lipsync_session_push_phoneme(handle, p, startS, endS);
            }
        }

        public void PushPhoneme(string symbol, double startS, double endS)
        {
            Check(TryPushPhoneme(symbol, startS, endS));
        }

        /// <summary>Schedules items[offset .. offset+count) all or nothing.</summary>
        public void PushPhonemes(LipsyncPhoneme[] items, int offset, int count)
        {
            if (items == null || offset < 0 || count < 0 || offset + count > items.Length)
                throw new ArgumentOutOfRangeException("count");
            int bytes = 0;
            for (int i = 0; i < count; i++)
            {
                string s = items[offset + i].Symbol;
                if (s == null) throw new ArgumentNullException("items", "item " + i + " has no symbol");
                bytes += Encoding.UTF8.GetMaxByteCount(s.Length) + 1;
            }
            byte[] buf = ScratchBytes(bytes);
            if (batchScratch == null || batchScratch.Length < Math.Max(count, 1))
                batchScratch = new LipsyncNativePhoneme[Math.Max(count, 16)];
            LipsyncStatus status;
            fixed (byte* text = buf)
            fixed (LipsyncNativePhoneme* native = batchScratch)
            {
                int at = 0;
                for (int i = 0; i < count; i++)
                {
                    LipsyncPhoneme item = items[offset + i];
                    native[i].Symbol = (IntPtr)(text + at);
                    native[i].StartS = item.StartS;
                    native[i].EndS = item.EndS;
                    at += Encoding.UTF8.GetBytes(item.Symbol, 0, item.Symbol.Length, buf, at);
                    buf[at++] = 0;
                }
                status = LipsyncNative.lipsync_session_push_phonemes(handle, native, (UIntPtr)(uint)count);
            }
            Check(status);
        }

        /// <summary>Barge-in: cancels every phoneme after tS; the mouth relaxes smoothly.</summary>
        public void ClearAfter(double tS)
        {
            Check(LipsyncNative.lipsync_session_clear_after(handle, tS));
        }

        /// <summary>How far the output runs behind the audio clock, seconds: in "audio_only"
        /// mode the estimator's declared delay (82.5 ms at 16 or 48 kHz with the default
        /// smoothing), 0 with phonemes. Any thread.</summary>
        public double OutputDelayS { get { return LipsyncNative.lipsync_session_output_delay_s(handle); } }

        /// <summary>The audio clock: frames pushed so far / sample rate, seconds. Any thread.</summary>
        public double AudioClockS { get { return LipsyncNative.lipsync_session_audio_clock_s(handle); } }

        /// <summary>Seconds of audio a recogniser session's decoder has decoded (0 for other
        /// sessions; lipsync_session_decoded_s). Any thread.</summary>
        public double DecodedS { get { return LipsyncNative.lipsync_session_decoded_s(handle); } }

        public LipsyncLatency Latency
        {
            get
            {
                LipsyncLatency l;
                Check(LipsyncNative.lipsync_session_latency(handle, out l));
                return l;
            }
        }

        // ---- one thread at a time (the main thread) ---------------------------------------

        /// <summary>Writes the 0-1 weights at tS into weights[0 .. ChannelCount). No allocation.</summary>
        public LipsyncStatus TrySample(double tS, float[] weights)
        {
            if (weights == null) return LipsyncStatus.NullArgument;
            float dummy = 0f;
            fixed (float* p = weights)
            {
                return LipsyncNative.lipsync_session_sample(handle, tS, weights.Length == 0 ? &dummy : p, (UIntPtr)(uint)weights.Length);
            }
        }

        public void Sample(double tS, float[] weights)
        {
            Check(TrySample(tS, weights));
        }

        /// <summary>Drains pending audio and phonemes without sampling (Sample does it too).</summary>
        public void Update()
        {
            Check(LipsyncNative.lipsync_session_update(handle));
        }

        /// <summary>The audio pushed so far is complete (an utterance's last block is in): analyse
        /// it to its end, so the line's last phonemes settle as in an offline bake. Later audio
        /// continues on the same clock. Throws a LipsyncException with LIPSYNC_STATUS_BUSY when
        /// a recogniser or live text session's decoder (or the worker) did not finish in time:
        /// the audio is flushed all the same, and the decoder ends its utterance later.</summary>
        public void FlushAudio()
        {
            Check(LipsyncNative.lipsync_session_flush_audio(handle));
        }

        /// <summary>Moves draining and analysis onto a worker thread polling every
        /// <paramref name="pollS"/> seconds; Sample then only reads what it published.</summary>
        public void StartWorker(double pollS = 0.002)
        {
            Check(LipsyncNative.lipsync_session_start_worker(handle, pollS));
        }

        public LipsyncCounters Counters
        {
            get
            {
                LipsyncCounters c;
                Check(LipsyncNative.lipsync_session_counters(handle, out c));
                return c;
            }
        }

        public void Dispose()
        {
            handle.Dispose();
        }

        // ---- helpers ----------------------------------------------------------------------

        static void Check(LipsyncStatus status)
        {
            if (status != LipsyncStatus.Ok) throw LipsyncException.FromLastError(status);
        }

        static byte[] Scratch(string s)
        {
            return ScratchBytes(Encoding.UTF8.GetMaxByteCount(s.Length) + 1);
        }

        static byte[] ScratchBytes(int needed)
        {
            if (utf8Scratch == null || utf8Scratch.Length < needed)
                utf8Scratch = new byte[Math.Max(needed, 256)];
            return utf8Scratch;
        }

        static byte[] NulTerminated(string s)
        {
            byte[] b = new byte[Encoding.UTF8.GetByteCount(s) + 1];
            Encoding.UTF8.GetBytes(s, 0, s.Length, b, 0);
            return b;
        }
    }

    /// <summary>The common keys of the session configuration; Extra is spliced in verbatim
    /// (e.g. "\"weights\": {\"w_max\": 0.9}") for the model parameters.</summary>
    public sealed class LipsyncConfig
    {
        public int SampleRate = 48000;
        public int Channels = 1;
        /// <summary>A JSON value: a quoted preset name ("\"arkit\"") or an inline rig object.</summary>
        public string RigJson = "\"arkit\"";
        /// <summary>auto, male, female, child, or a profile object as JSON.</summary>
        public string Voice = "auto";
        public string Alphabet = "auto";
        public string UnknownSymbols = "rest";
        /// <summary>"phonemes" (audio plus timed phonemes) or "audio_only" (a microphone: the
        /// mouth from the audio alone, OutputDelayS behind it).</summary>
        public string Mode = "phonemes";
        /// <summary>audio_only: a speaker's calibrated profiles (the JSON CalibrateAudioOnly
        /// returns), or null for the built-in ones.</summary>
        public string AudioOnlyProfilesJson;
        public string Extra;

        public string ToJson()
        {
            var sb = new StringBuilder(256);
            sb.Append("{\"sample_rate\": ").Append(SampleRate)
              .Append(", \"channels\": ").Append(Channels)
              .Append(", \"rig\": ").Append(RigJson)
              .Append(", \"voice\": ");
            // A profile name, or a profile object ({"f0_mean_hz": ...}) spliced in as is.
            if (Voice.StartsWith("{", StringComparison.Ordinal)) sb.Append(Voice);
            else sb.Append('"').Append(Voice).Append('"');
            sb
              .Append(", \"alphabet\": \"").Append(Alphabet).Append('"')
              .Append(", \"unknown_symbols\": \"").Append(UnknownSymbols).Append('"')
              .Append(", \"mode\": \"").Append(Mode).Append('"');
            if (!string.IsNullOrEmpty(AudioOnlyProfilesJson)) sb.Append(", \"audio_only_profiles\": ").Append(AudioOnlyProfilesJson);
            if (!string.IsNullOrEmpty(Extra)) sb.Append(", ").Append(Extra);
            return sb.Append('}').ToString();
        }
    }
}
