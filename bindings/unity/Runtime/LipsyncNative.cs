// The P/Invoke layer: one declaration per export of include/lipsync.h, nothing else.
// Blittable signatures only (pointers, size_t as UIntPtr, uint statuses), so no call marshals,
// copies or allocates. iOS and tvOS link the static library into the player
// ("__Internal"); every other platform loads liblipsync.{so,dylib} / lipsync.dll.
using System;
using System.Runtime.InteropServices;

namespace Lipsync
{
    /// <summary>lipsync_status. The values are the C ABI's and are never renumbered.</summary>
    public enum LipsyncStatus : uint
    {
        Ok = 0,
        NullArgument = 1,
        InvalidArgument = 2,
        InvalidConfig = 3,
        UnknownPhoneme = 4,
        BufferTooSmall = 5,
        QueueFull = 6,
        Panic = 7,
        Poisoned = 8,
        Busy = 9,
        InvalidTiming = 10,
        NoPronouncer = 11,
    }

    /// <summary>lipsync_timing_format: the document format of lipsync_session_push_timing.</summary>
    public enum LipsyncTimingFormat : uint
    {
        Auto = 0,
        TextGrid = 1,
        PocketSphinx = 2,
        Polly = 3,
        Tsv = 4,
        Azure = 5,
        ElevenLabs = 6,
        Words = 7,
    }

    /// <summary>lipsync_phoneme: the symbol is a pointer to NUL-terminated UTF-8.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct LipsyncNativePhoneme
    {
        public IntPtr Symbol;
        public double StartS;
        public double EndS;
    }

    /// <summary>lipsync_calibration_take: a viseme name (NUL-terminated UTF-8) and mono samples.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct LipsyncNativeCalibrationTake
    {
        public IntPtr Viseme;
        public IntPtr Samples;
        public UIntPtr SampleCount;
    }

    /// <summary>lipsync_counters (monotonic since the session was made).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct LipsyncCounters
    {
        public ulong DroppedFrames;
        public ulong LatePhonemes;
        public ulong UnknownSymbols;
        public ulong RejectedPhonemes;
        public ulong EvictedPhonemes;
    }

    /// <summary>lipsync_latency, seconds (see the README's latency section).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct LipsyncLatency
    {
        public double AnalysisLookaheadS;
        public double WeightSettleS;
        public double MaxOnsetS;
        public double PhonemeLeadS;
    }

    /// <summary>Owns a lipsync_session*. The runtime's reference count keeps the handle alive
    /// while a call on another thread uses it, so Dispose never frees under a running call.</summary>
    public sealed class LipsyncSessionHandle : SafeHandle
    {
        public LipsyncSessionHandle() : base(IntPtr.Zero, true) { }

        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }

        protected override bool ReleaseHandle()
        {
            LipsyncNative.lipsync_session_free(handle);
            return true;
        }
    }

    public static unsafe class LipsyncNative
    {
#if (UNITY_IOS || UNITY_TVOS) && !UNITY_EDITOR
        public const string Library = "__Internal";
#else
        public const string Library = "lipsync";
#endif

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lipsync_version();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lipsync_status_str(LipsyncStatus status);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lipsync_last_error();

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_new(byte* configJson, out LipsyncSessionHandle session);

        // IntPtr, not the SafeHandle: it is called from ReleaseHandle.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void lipsync_session_free(IntPtr session);

        // IntPtr: the audio thread takes the SafeHandle reference itself, so it never throws.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_push_audio(IntPtr session, float* interleaved, UIntPtr frames);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_push_phoneme(LipsyncSessionHandle session, byte* symbol, double startS, double endS);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_push_phonemes(LipsyncSessionHandle session, LipsyncNativePhoneme* items, UIntPtr count);

        // A TTS's timing document (Azure visemes, ElevenLabs characters, word timestamps, ...)
        // in memory; format is a LipsyncTimingFormat. Not for the audio thread.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_push_timing(LipsyncSessionHandle session, uint format, byte* data, UIntPtr len, double offsetS);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_clear_after(LipsyncSessionHandle session, double tS);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_sample(LipsyncSessionHandle session, double tS, float* output, UIntPtr len);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_update(LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_flush_audio(LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_start_worker(LipsyncSessionHandle session, double pollS);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern double lipsync_session_analysed_s(LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_counters(LipsyncSessionHandle session, out LipsyncCounters counters);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_latency(LipsyncSessionHandle session, out LipsyncLatency latency);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern double lipsync_session_output_delay_s(LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern double lipsync_session_audio_clock_s(LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern UIntPtr lipsync_session_channel_count(LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lipsync_session_channel_name(LipsyncSessionHandle session, UIntPtr index);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_audio_only_calibrate(byte* baseProfilesJson, LipsyncNativeCalibrationTake* takes, UIntPtr takeCount, uint sampleRate, out IntPtr profiles);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lipsync_profiles_json(IntPtr profiles);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void lipsync_profiles_free(IntPtr profiles);

        // Sessions whose phonemes come from a decoder thread (builds with the `pocketsphinx`
        // feature; without it the constructors return LIPSYNC_STATUS_INVALID_CONFIG, the cue to
        // fall back to the audio-only classifier). The handle is an ordinary session: push_audio,
        // sample, update, flush_audio, output_delay_s and free work on it unchanged. The
        // constructors load the model (the recogniser ~10-20 ms; the live text aligner ~0.1-0.25 s,
        // most of it the dictionary): a loading thread, never the audio thread.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_new_recogniser(byte* configJson, byte* recogniserJson, out LipsyncSessionHandle session);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_new_live_text(byte* configJson, byte* alignerJson, out LipsyncSessionHandle session);

        // The recogniser calibrated to a player's voice and microphone: the JSON to pass back
        // as "cepstral_mean", owned by the caller and released by lipsync_string_free. A
        // loading thread (loads the model), never the audio thread.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_recogniser_cepstral_mean(float* samples, UIntPtr sampleCount, uint sampleRate, byte* recogniserJson, out IntPtr json);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void lipsync_string_free(IntPtr str);

        // Live text sessions only; any thread but the audio thread (they pronounce and allocate).
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_push_text(LipsyncSessionHandle session, byte* text, out ulong lineId);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_push_text_at(LipsyncSessionHandle session, byte* text, double startS, out ulong lineId);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_session_clear_text_after(LipsyncSessionHandle session, double tS);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern double lipsync_session_decoded_s(LipsyncSessionHandle session);

        // Forced alignment (audio + text -> phonemes; builds with the `pocketsphinx` feature):
        // a loading thread's calls, never the audio thread's. Handles are IntPtr, freed by the
        // matching _free.
        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_aligner_new(byte* configJson, out IntPtr aligner);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncStatus lipsync_aligner_align(IntPtr aligner, float* samples, UIntPtr frameCount, uint sampleRate, byte* text, out IntPtr alignment);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern UIntPtr lipsync_alignment_phoneme_count(IntPtr alignment);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern LipsyncNativePhoneme* lipsync_alignment_phonemes(IntPtr alignment);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern UIntPtr lipsync_alignment_unknown_word_count(IntPtr alignment);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void lipsync_alignment_free(IntPtr alignment);

        [DllImport(Library, CallingConvention = CallingConvention.Cdecl)]
        public static extern void lipsync_aligner_free(IntPtr aligner);

        /// <summary>Decodes a NUL-terminated UTF-8 string (Marshal.PtrToStringUTF8 is missing
        /// from older Mono/Unity profiles). Allocates the string: not for the audio thread.</summary>
        public static string Utf8ToString(IntPtr ptr)
        {
            if (ptr == IntPtr.Zero) return null;
            byte* p = (byte*)ptr;
            int len = 0;
            while (p[len] != 0) len++;
            return len == 0 ? string.Empty : new string((sbyte*)p, 0, len, System.Text.Encoding.UTF8);
        }
    }
}
