// LipsyncDriver: makes a character talk. Owns a LipsyncSession, feeds it audio, accepts
// phonemes, and in LateUpdate writes SkinnedMeshRenderer blend-shape weights (0-100).
//
// Audio, one of:
//   ClipStreaming    PlayClip(clip, alignmentTsv): the driver reads the clip's samples itself
//                    (AudioClip.GetData, main thread) a little ahead of the AudioSource's
//                    playback position, so sampling is exact and never waits for the mixer.
//                    The clip must be "Decompress On Load". Works on WebGL.
//   AudioFilterRead  live audio (VoIP, streamed TTS) through this component's OnAudioFilterRead,
//                    on Unity's audio thread: put the driver on the AudioSource's GameObject.
//                    Not available on WebGL (no audio thread there).
// Threads: OnAudioFilterRead runs on the audio thread and only calls TryPushAudio (no
// allocation, no lock, no exception). PushPhoneme/ClearAfter may come from any thread (a TTS
// callback). Everything else (PlayClip, SetVoice, LateUpdate) is the main thread.
// Times: the driver clock is seconds of audio fed since the driver started (continuous across
// SetVoice); PushPhoneme takes driver-clock times; AudioClockS tells where the clock is.
using System;
using System.Collections.Generic;
using System.Threading;
using UnityEngine;

namespace Lipsync
{
    public enum LipsyncVoice { Auto, Male, Female, Child }

    [Serializable]
    public sealed class LipsyncBlendShapeBinding
    {
        [Tooltip("Session output channel, e.g. jawOpen or viseme_PP.")]
        public string Channel;
        [Tooltip("Blend shape on the meshes; a prefixed name (Head__eCTRLvAA, Body.jawOpen) matches too.")]
        public string BlendShape;
        [Range(0f, 2f)] public float Gain = 1f;

        public LipsyncBlendShapeBinding(string channel, string blendShape)
        {
            Channel = channel;
            BlendShape = blendShape;
        }
    }

    [AddComponentMenu("Lipsync/Lipsync Driver")]
    [DisallowMultipleComponent]
    public sealed class LipsyncDriver : MonoBehaviour
    {
        public enum AudioFeed { ClipStreaming, AudioFilterRead }

        [Header("Character")]
        [Tooltip("Selects the core rig and the default blend-shape names.")]
        [SerializeField] LipsyncCharacter character = LipsyncCharacter.ARKit;
        [Tooltip("Face, teeth and tongue meshes: every binding is applied to each mesh that has the shape.")]
        [SerializeField] SkinnedMeshRenderer[] meshes = new SkinnedMeshRenderer[0];
        [Tooltip("Channel -> blend shape. Empty: filled from the character table (context menu: Reset Mapping).")]
        [SerializeField] List<LipsyncBlendShapeBinding> mapping = new List<LipsyncBlendShapeBinding>();
        [Tooltip("The weight Unity calls fully on (100 for imported blend shapes).")]
        [SerializeField] float fullWeight = 100f;
        [SerializeField, Range(0f, 2f)] float intensity = 1f;

        [Header("Session")]
        [SerializeField] LipsyncVoice voice = LipsyncVoice.Auto;
        [Tooltip("auto, arpabet, sampa or ipa")]
        [SerializeField] string alphabet = "auto";
        [Tooltip("Extra config keys, spliced in: \"weights\": {\"w_max\": 0.9}")]
        [SerializeField] string extraConfigJson = "";

        [Header("Audio")]
        [SerializeField] AudioFeed feed = AudioFeed.ClipStreaming;
        [SerializeField] AudioSource source;
        [Tooltip("ClipStreaming: seconds of audio analysed ahead of playback (0.3+ gives exact weights).")]
        [SerializeField] float clipLookaheadS = 0.5f;
        [Tooltip("Added to the sampling time: positive shows the mouth later.")]
        [SerializeField] float syncOffsetS = 0f;

        // Read by the audio thread: swapped only through Interlocked, see SwapSession.
        LipsyncSession session;
        int audioInFlight;
        long framesPushed;     // into the current session
        int audioFailures;
        double clockOffsetS;   // driver clock at the current session's start
        int sampleRate;
        float[] weights = new float[0];
        float[] audioMono = new float[0];   // the audio thread's downmix buffer
        float[] clipChunk = new float[0];   // the main thread's clip buffer (interleaved)
        float[] clipMono = new float[0];

        // ClipStreaming state.
        AudioClip clip;
        int clipPos;
        double clipStartS;
        LipsyncPhoneme[] clipPhonemes;

        // Resolved mapping: binding i adds weights[bindChannel[i]] * bindGain[i] into target bindTarget[i].
        int[] bindChannel = new int[0];
        int[] bindTarget = new int[0];
        float[] bindGain = new float[0];
        SkinnedMeshRenderer[] targetMesh = new SkinnedMeshRenderer[0];
        int[] targetShape = new int[0];
        float[] targetSum = new float[0];
        bool mappingDirty = true;
        bool warnedSample;

        public LipsyncSession Session { get { return session; } }
        public LipsyncCharacter Character { get { return character; } }

        /// <summary>The driver clock: seconds of audio fed so far. Any thread.</summary>
        public double AudioClockS
        {
            get { return sampleRate > 0 ? clockOffsetS + (double)Interlocked.Read(ref framesPushed) / sampleRate : 0.0; }
        }

        /// <summary>Audio blocks the session refused (wrong state, busy); counted, never thrown.</summary>
        public int AudioFailures { get { return Volatile.Read(ref audioFailures); } }

        void OnEnable()
        {
            if (source == null) source = GetComponent<AudioSource>();
            if (mapping.Count == 0) ResetMapping();
            int rate = feed == AudioFeed.AudioFilterRead ? AudioSettings.outputSampleRate : 48000;
            int bufferLength, numBuffers;
            AudioSettings.GetDSPBufferSize(out bufferLength, out numBuffers);
            audioMono = new float[Math.Max(bufferLength, 1024)];
            SwapSession(rate);
        }

        void OnDisable()
        {
            LipsyncSession old = DetachSession();
            if (old != null) old.Dispose();
        }

        void OnValidate()
        {
            mappingDirty = true;
        }

        /// <summary>Refills the mapping from the character table (channels keep their names
        /// unless the table renames them).</summary>
        [ContextMenu("Reset Mapping")]
        public void ResetMapping()
        {
            mapping.Clear();
            using (var probe = new LipsyncSession("{\"rig\": " + LipsyncCharacters.RigJson(character) + "}"))
            {
                foreach (string channel in probe.ChannelNames)
                    mapping.Add(new LipsyncBlendShapeBinding(channel, LipsyncCharacters.BlendShapeFor(character, channel)));
            }
            mappingDirty = true;
        }

        /// <summary>Switches character: new rig, mapping reset. Main thread.</summary>
        public void SetCharacter(LipsyncCharacter value)
        {
            character = value;
            ResetMapping();
            SwapSession(sampleRate);
        }

        /// <summary>The C ABI has no voice setter: this makes a new session (main thread), keeps
        /// the driver clock and re-schedules the current clip's remaining phonemes. Phonemes pushed
        /// through PushPhoneme for the future are dropped; call it between lines.</summary>
        public void SetVoice(LipsyncVoice value)
        {
            voice = value;
            SwapSession(sampleRate);
        }

        /// <summary>Plays a clip with its phonemes (aligner TSV, times from the clip's start).
        /// Main thread. Allocates (parses, may re-create the session for a new sample rate).</summary>
        public void PlayClip(AudioClip audioClip, string alignmentTsv)
        {
            if (feed != AudioFeed.ClipStreaming) throw new InvalidOperationException("PlayClip needs the ClipStreaming feed");
            clipPhonemes = null;
            if (audioClip.frequency != sampleRate) SwapSession(audioClip.frequency);
            clip = audioClip;
            clipPos = 0;
            clipStartS = AudioClockS;
            int chunkFrames = 4096;
            clipChunk = new float[chunkFrames * Math.Max(audioClip.channels, 1)];
            clipMono = new float[chunkFrames];
            clipPhonemes = LipsyncAlignment.ParseTsv(alignmentTsv, clipStartS);
            PushDriverPhonemes(clipPhonemes);
            StreamClip(clipLookaheadS);
            if (source != null)
            {
                source.clip = audioClip;
                source.Play();
            }
        }

        /// <summary>One phoneme, driver-clock seconds (e.g. AudioClockS + the TTS's offset).
        /// Any thread, except while SetVoice runs. Returns the status; never throws.</summary>
        public LipsyncStatus PushPhoneme(string symbol, double startS, double endS)
        {
            LipsyncSession s = Volatile.Read(ref session);
            if (s == null) return LipsyncStatus.NullArgument;
            return s.TryPushPhoneme(symbol, startS - clockOffsetS, endS - clockOffsetS);
        }

        /// <summary>Barge-in at driver-clock time tS (e.g. AudioClockS). Any thread.</summary>
        public void ClearAfter(double tS)
        {
            LipsyncSession s = Volatile.Read(ref session);
            if (s != null) s.ClearAfter(Math.Max(0.0, tS - clockOffsetS));
            clipPhonemes = null;
        }

        void LateUpdate()
        {
            LipsyncSession s = session;
            if (s == null) return;
            if (mappingDirty) ResolveMapping(s);
            if (feed == AudioFeed.ClipStreaming) StreamClip(clipLookaheadS);

            double t = SampleTimeS() + syncOffsetS - clockOffsetS;
            LipsyncStatus status = s.TrySample(Math.Max(0.0, t), weights);
            if (status != LipsyncStatus.Ok)
            {
                if (!warnedSample) Debug.LogWarning("lipsync: sample failed: " + LipsyncSession.StatusString(status), this);
                warnedSample = true;
                return;
            }
            Array.Clear(targetSum, 0, targetSum.Length);
            for (int i = 0; i < bindChannel.Length; i++)
                targetSum[bindTarget[i]] += weights[bindChannel[i]] * bindGain[i];
            float scale = fullWeight * intensity;
            for (int k = 0; k < targetMesh.Length; k++)
                targetMesh[k].SetBlendShapeWeight(targetShape[k], Mathf.Clamp(targetSum[k] * scale, 0f, fullWeight));
        }

        // The audio thread. Touches only the session (through TryPushAudio) and preallocated buffers.
        void OnAudioFilterRead(float[] data, int channels)
        {
            if (feed != AudioFeed.AudioFilterRead || channels <= 0) return;
            Interlocked.Increment(ref audioInFlight);
            try
            {
                LipsyncSession s = Volatile.Read(ref session);
                if (s != null) PushDownmixed(s, data, data.Length / channels, channels, audioMono);
            }
            finally
            {
                Interlocked.Decrement(ref audioInFlight);
            }
        }

        // Downmixes to mono (the session is configured with one channel, so any speaker layout
        // works) in chunks of the preallocated buffer, and pushes.
        void PushDownmixed(LipsyncSession s, float[] data, int frames, int channels, float[] mono)
        {
            float inv = 1f / channels;
            for (int done = 0; done < frames;)
            {
                int n = Math.Min(mono.Length, frames - done);
                for (int f = 0; f < n; f++)
                {
                    float sum = 0f;
                    int at = (done + f) * channels;
                    for (int c = 0; c < channels; c++) sum += data[at + c];
                    mono[f] = sum * inv;
                }
                if (s.TryPushAudio(mono, 0, n, 1) == LipsyncStatus.Ok) Interlocked.Add(ref framesPushed, n);
                else Interlocked.Increment(ref audioFailures);
                done += n;
            }
        }

        // Main thread: reads the clip up to the playback position plus the lookahead, then
        // silence for the lookahead after its end, so the last phonemes settle.
        void StreamClip(double lookaheadS)
        {
            LipsyncSession s = session;
            if (clip == null || s == null) return;
            int playPos = source != null && source.isPlaying && source.clip == clip ? source.timeSamples : clipPos;
            int target = playPos + (int)(lookaheadS * clip.frequency);
            int end = clip.samples + (int)(lookaheadS * clip.frequency);
            int channels = Math.Max(clip.channels, 1);
            int chunk = clipMono.Length;
            while (clipPos < Math.Min(target, end))
            {
                int n = Math.Min(chunk, Math.Min(target, end) - clipPos);
                if (clipPos < clip.samples)
                {
                    n = Math.Min(n, clip.samples - clipPos);
                    clip.GetData(clipChunk, clipPos);
                    PushDownmixed(s, clipChunk, n, channels, clipMono);
                }
                else
                {
                    Array.Clear(clipMono, 0, n);
                    if (s.TryPushAudio(clipMono, 0, n, 1) == LipsyncStatus.Ok) Interlocked.Add(ref framesPushed, n);
                }
                clipPos += n;
            }
            if (clipPos >= end) clip = null;
        }

        double SampleTimeS()
        {
            if (feed == AudioFeed.AudioFilterRead)
            {
                // The filter runs ahead of the speaker by the DSP buffers in flight.
                int bufferLength, numBuffers;
                AudioSettings.GetDSPBufferSize(out bufferLength, out numBuffers);
                return AudioClockS - (double)bufferLength * numBuffers / Math.Max(sampleRate, 1);
            }
            if (clip != null && source != null && source.isPlaying && source.clip == clip)
                return clipStartS + (double)source.timeSamples / clip.frequency;
            return AudioClockS;
        }

        void PushDriverPhonemes(LipsyncPhoneme[] items)
        {
            LipsyncSession s = session;
            if (items == null || s == null) return;
            var rebased = new List<LipsyncPhoneme>(items.Length);
            foreach (LipsyncPhoneme p in items)
            {
                double start = Math.Max(p.StartS, clockOffsetS) - clockOffsetS, end = p.EndS - clockOffsetS;
                if (end > start) rebased.Add(new LipsyncPhoneme(p.Symbol, start, end));
            }
            s.PushPhonemes(rebased.ToArray(), 0, rebased.Count);
        }

        // Takes the session away from the audio thread and waits until no push is running, so
        // the caller may free it here on the main thread (never on the audio thread).
        LipsyncSession DetachSession()
        {
            LipsyncSession old = Interlocked.Exchange(ref session, null);
            var spin = new SpinWait();
            while (Volatile.Read(ref audioInFlight) != 0) spin.SpinOnce();
            return old;
        }

        void SwapSession(int rate)
        {
            LipsyncSession old = DetachSession();
            if (old != null) old.Dispose();
            if (sampleRate > 0) clockOffsetS += (double)Interlocked.Exchange(ref framesPushed, 0) / sampleRate;
            sampleRate = rate;
            var config = new LipsyncConfig
            {
                SampleRate = rate,
                Channels = 1,
                RigJson = LipsyncCharacters.RigJson(character),
                Voice = voice.ToString().ToLowerInvariant(),
                Alphabet = alphabet,
                UnknownSymbols = "rest",
                Extra = extraConfigJson,
            };
            var fresh = new LipsyncSession(config);
            weights = new float[fresh.ChannelCount];
            mappingDirty = true;
            Interlocked.Exchange(ref session, fresh);
            PushDriverPhonemes(clipPhonemes);
        }

        void ResolveMapping(LipsyncSession s)
        {
            mappingDirty = false;
            var channels = new List<int>();
            var targets = new List<int>();
            var gains = new List<float>();
            var meshOf = new List<SkinnedMeshRenderer>();
            var shapeOf = new List<int>();
            foreach (LipsyncBlendShapeBinding b in mapping)
            {
                int ci = s.ChannelIndex(b.Channel);
                if (ci < 0)
                {
                    Debug.LogWarning("lipsync: no channel '" + b.Channel + "' in the " + character + " rig", this);
                    continue;
                }
                foreach (SkinnedMeshRenderer m in meshes)
                {
                    if (m == null || m.sharedMesh == null) continue;
                    int shape = FindBlendShape(m.sharedMesh, b.BlendShape);
                    if (shape < 0) continue;
                    int k = 0;
                    while (k < meshOf.Count && !(meshOf[k] == m && shapeOf[k] == shape)) k++;
                    if (k == meshOf.Count)
                    {
                        meshOf.Add(m);
                        shapeOf.Add(shape);
                    }
                    channels.Add(ci);
                    targets.Add(k);
                    gains.Add(b.Gain);
                }
            }
            bindChannel = channels.ToArray();
            bindTarget = targets.ToArray();
            bindGain = gains.ToArray();
            targetMesh = meshOf.ToArray();
            targetShape = shapeOf.ToArray();
            targetSum = new float[targetMesh.Length];
        }

        /// <summary>The blend shape called `name`, or one whose name ends with "__name" or
        /// ".name" (DCC exports prefix the mesh name); -1 if none.</summary>
        public static int FindBlendShape(Mesh mesh, string name)
        {
            if (string.IsNullOrEmpty(name)) return -1;
            int exact = mesh.GetBlendShapeIndex(name);
            if (exact >= 0) return exact;
            for (int i = 0; i < mesh.blendShapeCount; i++)
            {
                string n = mesh.GetBlendShapeName(i);
                if (n.Length > name.Length && n.EndsWith(name, StringComparison.Ordinal))
                {
                    char sep = n[n.Length - name.Length - 1];
                    if (sep == '.' || (sep == '_' && n.Length > name.Length + 1 && n[n.Length - name.Length - 2] == '_'))
                        return i;
                }
            }
            return -1;
        }
    }
}
