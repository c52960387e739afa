// LipsyncDriver: makes a character talk. A thin shell: it reads the engine (AudioSource,
// AudioClip, unscaled time, the DSP buffer size), hands it to the engine-free logic in
// LipsyncPlayback.cs (tested under Mono against simulated engine clocks) and writes the blend
// shapes its mapping names (0-100), nothing else.
//
// Audio, one of:
//   ClipStreaming    PlayClip(clip, alignmentTsv): the driver reads the clip's samples itself
//                    (AudioClip.GetData, main thread) a little ahead of the AudioSource's
//                    playback position. The mouth follows the source's own position
//                    (timeSamples, smoothed with unscaled time), so it holds through Pause,
//                    follows seeks and starts when the sound does. "Decompress On Load" clips.
//   AudioFilterRead  live audio (VoIP, streamed TTS) through this component's OnAudioFilterRead,
//                    on Unity's audio thread: put the driver on the AudioSource's GameObject.
//   Microphone       a player's voice with no phonemes: a LipsyncMicrophone on the same
//                    GameObject records; the session's phonemes come from the phone recogniser
//                    (lipsync_session_new_recogniser) when the native library has it and the
//                    model directory is found, else it runs in "audio_only" mode (the
//                    classifier); the engine-free LipsyncMicReader samples it OutputDelayS
//                    behind the newest audio either way. recogniserCalibration (the start
//                    LipsyncMicCalibration.TryMeasureRecogniserStart measured from the player's
//                    voice, saved with the player's settings) starts the recogniser's cepstral
//                    mean; LipsyncMicRecogniser makes the session (engine-free, tested under Mono).
// VRM 1.0 (UniVRM's com.vrmc.vrm package installed, which defines LIPSYNC_UNIVRM10 through the
// asmdef's versionDefines): with a Vrm10Instance assigned and the VRM character, the five vowels
// go to its expressions (Runtime.Expression.SetWeight(ExpressionKey.Aa, ...)) instead of blend
// shapes; the driver runs before UniVRM's LateUpdate (DefaultExecutionOrder) so they apply this frame.
// Threads: OnAudioFilterRead runs on the audio thread and only calls TryPushAudio (no
// allocation, no lock, no exception). PushPhoneme/ClearAfter may come from any thread (a TTS
// callback). Everything else (PlayClip, Pause, SetVoice, LateUpdate) is the main thread.
// Times: AudioFilterRead's clock is seconds of audio fed since the driver started (continuous
// across SetVoice); PushPhoneme takes such times; AudioClockS tells where the clock is.
using System;
using System.Collections.Generic;
using System.Threading;
using UnityEngine;
#if LIPSYNC_UNIVRM10
using UniVRM10;
#endif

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

    /// <summary>The session's mode: phonemes plus audio, or the audio alone (a microphone).</summary>
    public enum LipsyncMode { Phonemes, AudioOnly }

    [AddComponentMenu("Lipsync/Lipsync Driver")]
    [DisallowMultipleComponent]
    [DefaultExecutionOrder(-100)]
    public sealed class LipsyncDriver : MonoBehaviour
    {
        public enum AudioFeed { ClipStreaming, AudioFilterRead, Microphone }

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
        [Tooltip("AudioOnly: the mouth from the audio alone, OutputDelayS behind it (the Microphone feed always uses it).")]
        [SerializeField] LipsyncMode mode = LipsyncMode.Phonemes;
        [Tooltip("AudioOnly: a player's calibrated profiles (LipsyncMicCalibration.Calibrate); empty: the built-in ones.")]
        [SerializeField, TextArea] string audioOnlyProfilesJson = "";

        [Header("Audio")]
        [SerializeField] AudioFeed feed = AudioFeed.ClipStreaming;
        [SerializeField] AudioSource source;
        [Tooltip("ClipStreaming: seconds of audio analysed ahead of playback (0.3+ gives exact weights).")]
        [SerializeField] float clipLookaheadS = 0.5f;
        [Tooltip("Added to the sampling time: positive shows the mouth later.")]
        [SerializeField] float syncOffsetS = 0f;
        [Tooltip("Microphone feed: the device; empty: the LipsyncMicrophone on this GameObject.")]
        [SerializeField] LipsyncMicrophone microphone;
        [Tooltip("Microphone feed: phonemes from the phone recogniser (human speech) when the native library has it and its model is found; else the audio-only classifier.")]
        [SerializeField] bool useRecogniser = true;
        [Tooltip("The recogniser's model directory (holding en-us/, the acoustic model); empty: StreamingAssets/lipsync/pocketsphinx/en-us.")]
        [SerializeField] string recogniserModelDir = "";
        [Tooltip("Microphone feed: the recogniser's start for this player's voice (the JSON LipsyncMicCalibration.TryMeasureRecogniserStart returns, filled from the player's saved settings); empty: the default start.")]
        [SerializeField, TextArea] string recogniserCalibration = "";
#if LIPSYNC_UNIVRM10
        [Header("VRM 1.0")]
        [Tooltip("VRM character: drive these expressions instead of blend shapes.")]
        [SerializeField] Vrm10Instance vrm;
        readonly ExpressionKey[] vrmKeys = new ExpressionKey[8];
        readonly int[] vrmChannels = new int[8];
        int vrmCount;
#endif

        // Read by the audio thread: swapped only through Interlocked, see SwapSession.
        LipsyncSession session;
        int audioInFlight;
        int audioFailures;
        double clockOffsetS;   // driver clock at the current session's start
        int sampleRate;
        float[] weights = new float[0];
        float[] audioMono = new float[0];   // the audio thread's downmix buffer

        // ClipStreaming: the engine-free player and the clip it plays.
        LipsyncClipPlayer player;
        AudioClip clip;
        ClipData clipData;
        LipsyncPhoneme[] clipPhonemes;       // line-relative
        // AudioFilterRead: the fed clock, smoothed.
        readonly LipsyncInterpolatedClock liveClock = new LipsyncInterpolatedClock();
        // Microphone: the engine-free reader of the device's looping clip.
        LipsyncMicReader micReader;

        // Resolved mapping: only the (mesh, shape) targets a binding names are ever written.
        LipsyncWeightMap weightMap;
        SkinnedMeshRenderer[] targetMesh = new SkinnedMeshRenderer[0];
        int[] targetShape = new int[0];
        float[] targetValue = new float[0];
        bool mappingDirty = true;
        bool warnedSample;

        // AudioClip as the engine-free player reads it.
        sealed class ClipData : ILipsyncClipData
        {
            readonly AudioClip clip;
            public ClipData(AudioClip clip) { this.clip = clip; }
            public int Frequency { get { return clip.frequency; } }
            public int Channels { get { return clip.channels; } }
            public int Frames { get { return clip.samples; } }
            public bool GetData(float[] data, int offsetFrames) { return clip.GetData(data, offsetFrames); }
        }

        public LipsyncSession Session { get { return session; } }
        public LipsyncCharacter Character { get { return character; } }

        /// <summary>The driver clock: seconds of audio fed so far. Any thread.</summary>
        public double AudioClockS
        {
            get
            {
                LipsyncSession s = Volatile.Read(ref session);
                return clockOffsetS + (s != null ? s.AudioClockS : 0.0);
            }
        }

        /// <summary>Microphone feed: the reader (set its Recorder to a LipsyncMicCalibration to
        /// record calibration takes). Null for the other feeds.</summary>
        public LipsyncMicReader MicReader { get { return micReader; } }

        /// <summary>Audio-only mode with a player's calibrated profiles (the JSON
        /// LipsyncMicCalibration.Calibrate returns; null or "" for the built-in ones): re-creates
        /// the session. Main thread.</summary>
        public void SetAudioOnlyProfiles(string profilesJson)
        {
            audioOnlyProfilesJson = profilesJson ?? "";
            SwapSession(sampleRate);
        }

        /// <summary>The recogniser's model directory the Microphone feed uses: recogniserModelDir,
        /// or StreamingAssets/lipsync/pocketsphinx/en-us (holding en-us/). Main thread.</summary>
        public string RecogniserModelDir
        {
            get
            {
                return string.IsNullOrEmpty(recogniserModelDir)
                    ? System.IO.Path.Combine(Application.streamingAssetsPath, "lipsync/pocketsphinx/en-us")
                    : recogniserModelDir;
            }
        }

        /// <summary>The recogniser's start for this player (see SetRecogniserCalibration).</summary>
        public string RecogniserCalibration { get { return recogniserCalibration; } }

        /// <summary>Why the running session does not use RecogniserCalibration (the library
        /// refused it, so the recogniser runs with the default start), or null.</summary>
        public string RecogniserCalibrationProblem { get; private set; }

        /// <summary>True while the Microphone feed's session is the recogniser's (false: the
        /// classifier's, or another feed).</summary>
        public bool IsUsingRecogniser { get; private set; }

        /// <summary>Starts the recogniser from this player's voice: calibrationJson is what
        /// LipsyncMicCalibration.TryMeasureRecogniserStart returned (saved with the player's
        /// settings, e.g. PlayerPrefs), null or "" for the default start. With the Microphone
        /// feed and the recogniser on it re-creates the session (loads the model, ~10–20 ms on the
        /// main thread); the same value again, or the recogniser off (it is stored for when it
        /// is on), re-creates nothing. Main thread.</summary>
        public void SetRecogniserCalibration(string calibrationJson)
        {
            string value = calibrationJson ?? "";
            if (value == recogniserCalibration) return;
            recogniserCalibration = value;
            // Enabled: it has a session. The classifier's session does not use the start.
            if (feed == AudioFeed.Microphone && useRecogniser && session != null) SwapSession(sampleRate);
        }

        /// <summary>Audio blocks the session refused (wrong state, busy); counted, never thrown.</summary>
        public int AudioFailures { get { return Volatile.Read(ref audioFailures); } }

        void OnEnable()
        {
            if (source == null) source = GetComponent<AudioSource>();
            if (microphone == null) microphone = GetComponent<LipsyncMicrophone>();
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
                    if (LipsyncCharacters.Drives(character, channel)) mapping.Add(new LipsyncBlendShapeBinding(channel, LipsyncCharacters.BlendShapeFor(character, channel)));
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
            clipPhonemes = LipsyncAlignment.ParseTsv(alignmentTsv, 0.0);
            clip = audioClip;
            clipData = new ClipData(audioClip);
            if (audioClip.frequency != sampleRate) SwapSession(audioClip.frequency);
            player.Play(clipData, clipPhonemes, Time.unscaledTimeAsDouble);
            if (source != null)
            {
                source.clip = audioClip;
                source.Play();
            }
        }

        /// <summary>Pauses the line (AudioSource.Pause; pausing the source directly works too).</summary>
        public void Pause()
        {
            if (source != null) source.Pause();
            if (player != null) player.Pause();
        }

        /// <summary>Resumes a paused line (AudioSource.UnPause).</summary>
        public void Resume()
        {
            if (source != null) source.UnPause();
            if (player != null) player.Resume();
        }

        /// <summary>Moves the line to positionS seconds from its start (setting the source's
        /// timeSamples directly works too).</summary>
        public void Seek(double positionS)
        {
            if (clip == null || player == null) return;
            if (source != null && source.clip == clip)
                source.timeSamples = Math.Max(0, Math.Min(clip.samples - 1, (int)(positionS * clip.frequency)));
            player.Seek(positionS, Time.unscaledTimeAsDouble);
        }

        /// <summary>Stops the line; the mouth relaxes.</summary>
        public void StopClip()
        {
            if (source != null) source.Stop();
            if (player != null) player.Stop(Time.unscaledTimeAsDouble);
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
        }

        void LateUpdate()
        {
            LipsyncSession s = session;
            if (s == null) return;
            if (mappingDirty) ResolveMapping(s);
            double wall = Time.unscaledTimeAsDouble;
            LipsyncStatus status;
            if (feed == AudioFeed.Microphone)
            {
                ILipsyncClipData mic = microphone != null ? microphone.Clip : null;
                if (mic != null && !micReader.Running)
                {
                    if (mic.Frequency != sampleRate)
                    {
                        SwapSession(mic.Frequency);   // a new session at the device's rate: start next frame
                        return;
                    }
                    micReader.Start(mic, wall);
                }
                else if (mic == null && micReader.Running) micReader.Stop();
                micReader.SyncOffsetS = syncOffsetS;
                status = micReader.Tick(wall, mic != null ? microphone.Position : -1, weights);
            }
            else if (feed == AudioFeed.ClipStreaming)
            {
                bool ours = clip != null && source != null && source.clip == clip;
                player.SyncOffsetS = syncOffsetS;
                player.LookaheadS = clipLookaheadS;
                status = player.Tick(wall, ours && source.isPlaying, ours ? (double)source.timeSamples / clip.frequency : 0.0, weights);
            }
            else
            {
                // The filter runs ahead of the speaker by the DSP buffers in flight.
                int bufferLength, numBuffers;
                AudioSettings.GetDSPBufferSize(out bufferLength, out numBuffers);
                // In audio-only mode (a microphone) the estimate runs OutputDelayS behind the
                // newest audio: never sample closer than that.
                double behind = Math.Max((double)bufferLength * numBuffers / Math.Max(sampleRate, 1), s.OutputDelayS);
                double heard = AudioClockS - behind;
                double smooth = liveClock.Update(heard, wall, true);
                if (s.OutputDelayS > 0) smooth = Math.Min(smooth, AudioClockS - s.OutputDelayS);
                double t = smooth + syncOffsetS - clockOffsetS;
                status = s.TrySample(Math.Max(0.0, t), weights);
            }
            if (status != LipsyncStatus.Ok)
            {
                if (!warnedSample) Debug.LogWarning("lipsync: sample failed: " + LipsyncSession.StatusString(status), this);
                warnedSample = true;
                return;
            }
            weightMap.Apply(weights, fullWeight * intensity, fullWeight, targetValue);
            for (int k = 0; k < targetMesh.Length; k++)
                targetMesh[k].SetBlendShapeWeight(targetShape[k], targetValue[k]);
#if LIPSYNC_UNIVRM10
            if (vrm != null && vrmCount > 0)
            {
                Vrm10RuntimeExpression expression = vrm.Runtime.Expression;
                for (int k = 0; k < vrmCount; k++)
                    expression.SetWeight(vrmKeys[k], Mathf.Clamp01(weights[vrmChannels[k]] * intensity));
            }
#endif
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
                if (s.TryPushAudio(mono, 0, n, 1) != LipsyncStatus.Ok) Interlocked.Increment(ref audioFailures);
                done += n;
            }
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
            if (old != null)
            {
                clockOffsetS += old.AudioClockS;
                old.Dispose();
            }
            sampleRate = rate;
            var config = new LipsyncConfig
            {
                SampleRate = rate,
                Channels = 1,
                RigJson = LipsyncCharacters.RigJson(character),
                Voice = voice.ToString().ToLowerInvariant(),
                Alphabet = alphabet,
                UnknownSymbols = "rest",
                Mode = feed == AudioFeed.Microphone || mode == LipsyncMode.AudioOnly ? "audio_only" : "phonemes",
                AudioOnlyProfilesJson = string.IsNullOrEmpty(audioOnlyProfilesJson) ? null : audioOnlyProfilesJson,
                Extra = extraConfigJson,
            };
            RecogniserCalibrationProblem = null;
            LipsyncSession fresh = feed == AudioFeed.Microphone && useRecogniser ? TryRecogniser(config) : null;
            IsUsingRecogniser = fresh != null;
            if (fresh == null) fresh = new LipsyncSession(config);
            weights = new float[fresh.ChannelCount];
            mappingDirty = true;
            Interlocked.Exchange(ref session, fresh);
            LipsyncMicCalibration recorder = micReader != null ? micReader.Recorder : null;
            micReader = new LipsyncMicReader(fresh) { SyncOffsetS = syncOffsetS, Recorder = recorder };
            // The clip line goes on where it was, in the new session.
            LipsyncClipPlayer old2 = player;
            player = new LipsyncClipPlayer(fresh) { LookaheadS = clipLookaheadS, SyncOffsetS = syncOffsetS };
            if (old2 != null && old2.State != LipsyncPlayState.Stopped && clipData != null)
            {
                double wall = Time.unscaledTimeAsDouble;
                double at = old2.LinePositionS;
                player.Play(clipData, clipPhonemes, wall);
                player.Seek(at, wall);
                if (old2.State == LipsyncPlayState.Paused) player.Pause();
            }
        }

        /// <summary>The microphone's recogniser session, or null (the classifier then runs): the
        /// model directory is missing (on Android StreamingAssets is inside the APK, so give an
        /// extracted path), or the native library was built without the recogniser. Loads the
        /// model (~10–20 ms) on the main thread. A refused recogniserCalibration is logged and
        /// dropped (RecogniserCalibrationProblem): the recogniser runs with the default start.</summary>
        LipsyncSession TryRecogniser(LipsyncConfig audioOnly)
        {
            string dir = RecogniserModelDir;
            if (!System.IO.Directory.Exists(System.IO.Path.Combine(dir, "en-us"))) return null;
            var config = new LipsyncConfig
            {
                SampleRate = audioOnly.SampleRate,
                Channels = 1,
                RigJson = audioOnly.RigJson,
                Voice = audioOnly.Voice,
                Alphabet = "arpabet",
                UnknownSymbols = "rest",
                Mode = "phonemes",
                Extra = audioOnly.Extra,
            };
            string reason, calibrationProblem;
            LipsyncSession s = LipsyncMicRecogniser.TryCreate(config.ToJson(), dir, recogniserCalibration, out reason, out calibrationProblem);
            RecogniserCalibrationProblem = calibrationProblem;
            if (s == null) Debug.LogWarning("lipsync: no recogniser (" + reason + "); the microphone uses the classifier", this);
            else if (calibrationProblem != null)
                Debug.LogWarning("lipsync: the saved voice calibration was refused (" + calibrationProblem + "); the recogniser uses its default start", this);
            return s;
        }

        void ResolveMapping(LipsyncSession s)
        {
            mappingDirty = false;
            var channels = new List<int>();
            var targets = new List<int>();
            var gains = new List<float>();
            var meshOf = new List<SkinnedMeshRenderer>();
            var shapeOf = new List<int>();
#if LIPSYNC_UNIVRM10
            vrmCount = 0;
            if (vrm != null && LipsyncCharacters.RigJson(character) == "\"vrm\"")
            {
                foreach (string channel in s.ChannelNames)
                {
                    ExpressionKey key;
                    if (vrmCount < vrmKeys.Length && VrmKey(LipsyncCharacters.VrmExpressionPreset(channel), out key))
                    {
                        vrmKeys[vrmCount] = key;
                        vrmChannels[vrmCount++] = s.ChannelIndex(channel);
                    }
                }
            }
#endif
            foreach (LipsyncBlendShapeBinding b in mapping)
            {
#if LIPSYNC_UNIVRM10
                if (vrmCount > 0 && LipsyncCharacters.VrmExpressionPreset(b.Channel) != null) continue;   // an expression
#endif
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
            weightMap = new LipsyncWeightMap(channels.ToArray(), targets.ToArray(), gains.ToArray(), meshOf.Count);
            targetMesh = meshOf.ToArray();
            targetShape = shapeOf.ToArray();
            targetValue = new float[targetMesh.Length];
        }

#if LIPSYNC_UNIVRM10
        static bool VrmKey(string preset, out ExpressionKey key)
        {
            switch (preset)
            {
                case "aa": key = ExpressionKey.Aa; return true;
                case "ih": key = ExpressionKey.Ih; return true;
                case "ou": key = ExpressionKey.Ou; return true;
                case "ee": key = ExpressionKey.Ee; return true;
                case "oh": key = ExpressionKey.Oh; return true;
                default: key = default(ExpressionKey); return false;
            }
        }
#endif

        /// <summary>The blend shape called `name`, or one whose name ends with it after '.', '_' or
        /// '__' (exporters prefix it: LipsyncCharacters.ShapeNameMatches); -1 if none.</summary>
        public static int FindBlendShape(Mesh mesh, string name)
        {
            if (string.IsNullOrEmpty(name)) return -1;
            int exact = mesh.GetBlendShapeIndex(name);
            if (exact >= 0) return exact;
            for (int i = 0; i < mesh.blendShapeCount; i++)
                if (LipsyncCharacters.ShapeNameMatches(mesh.GetBlendShapeName(i), name)) return i;
            return -1;
        }
    }
}
