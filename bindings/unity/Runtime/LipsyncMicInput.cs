// LipsyncMicInput: the microphone path of the Unity binding with no UnityEngine type, so Mono
// runs it here against a simulated microphone (tests/csharp/MicTest.cs). LipsyncMicrophone (the
// MonoBehaviour) only asks for the permission, starts the device and hands this class the
// looping clip and Microphone.GetPosition once per frame.
//
//   LipsyncMicReader       reads what the device wrote into its looping clip since the last frame
//                          (the position wraps at the clip's end; a stall longer than the clip
//                          loses whole laps, which go in as silence so the session's clock stays
//                          on the device's), pushes it into an "audio_only" session and samples
//                          the mouth at least the session's OutputDelayS behind the newest audio
//   LipsyncMicCalibration  the calibration flow: one take per prompted mouth shape, recorded from
//                          the same reads, then LipsyncSession.CalibrateAudioOnly; or one take of
//                          the player reading aloud, then TryMeasureRecogniserStart (the
//                          recogniser's start for the player's voice and microphone)
//   LipsyncMicRecogniser   the recogniser's session for a microphone, from a saved start (a
//                          refused one is dropped with the reason: the recogniser still runs)
//
// Threads: the main thread (LateUpdate), except Calibrate and TryMeasureRecogniserStart (a
// loading thread, once the takes are in). Tick and Append do not allocate.
using System;

namespace Lipsync
{
    /// <summary>Reads a looping microphone clip into a session: see the file header. Main thread.</summary>
    public sealed class LipsyncMicReader
    {
        const int ChunkFrames = 1024;

        readonly LipsyncSession session;
        readonly LipsyncInterpolatedClock clock = new LipsyncInterpolatedClock();
        readonly float[] mono = new float[ChunkFrames];
        float[] chunk = new float[ChunkFrames];
        ILipsyncClipData clip;
        bool started;       // the device has written its first frames
        int lastPosition;   // the clip frame the last read ended at
        double lastWallS;
        double lastNewestS;
        double largestReadS;
        const double MaxReadS = 0.1;   // a longer read is a stall catching up, not the read size

        /// <summary>Added to the sampling time (positive shows the mouth later); the mouth is
        /// still never sampled closer than OutputDelayS to the newest audio.</summary>
        public double SyncOffsetS;
        /// <summary>The longest stall filled with silence, seconds; a longer one is cut to it.</summary>
        public double MaxGapS = 2.0;
        /// <summary>After a stall, never read closer than this fraction of the clip to the write
        /// head (the device is overwriting it).</summary>
        public double GuardFraction = 0.125;
        /// <summary>Set to record calibration takes from the frames read (null: none).</summary>
        public LipsyncMicCalibration Recorder;

        public LipsyncMicReader(LipsyncSession session)
        {
            if (session == null) throw new ArgumentNullException("session");
            this.session = session;
        }

        /// <summary>The session time the mouth was last sampled at.</summary>
        public double MouthTimeS { get; private set; }
        /// <summary>The newest audio pushed (the session's audio clock), seconds.</summary>
        public double NewestS { get { return session.AudioClockS; } }
        /// <summary>Stalls that lost whole laps of the clip (filled with silence).</summary>
        public int Gaps { get; private set; }
        /// <summary>Frames of silence pushed for lost laps.</summary>
        public long SilenceFrames { get; private set; }
        /// <summary>Audio blocks the session refused (counted, never thrown).</summary>
        public int FeedFailures { get; private set; }
        public bool Running { get { return clip != null; } }

        /// <summary>The device was started (Microphone.Start) and records into micClip, a looping
        /// clip. Its position stays 0 until the device delivers its first frames. Allocates only
        /// when the clip has more channels than the last one.</summary>
        public void Start(ILipsyncClipData micClip, double wallS)
        {
            if (micClip == null) throw new ArgumentNullException("micClip");
            if (micClip.Frequency <= 0 || micClip.Frames <= 0) throw new ArgumentException("the clip has no frames");
            int want = ChunkFrames * Math.Max(1, micClip.Channels);
            if (chunk.Length < want) chunk = new float[want];
            clip = micClip;
            started = false;
            lastPosition = 0;
            lastWallS = wallS;
        }

        /// <summary>The device stopped (Microphone.End): nothing more is read; the mouth runs out
        /// the audio in flight and holds.</summary>
        public void Stop()
        {
            clip = null;
        }

        /// <summary>One frame. wallS: a smooth clock (Time.unscaledTimeAsDouble); position:
        /// Microphone.GetPosition (frames into the clip, wraps). Reads the new frames, then samples
        /// the mouth into weights. No allocation.</summary>
        public LipsyncStatus Tick(double wallS, int position, float[] weights)
        {
            if (clip != null && position >= 0 && position < clip.Frames) Read(wallS, position);
            double newest = session.AudioClockS;
            if (newest > lastNewestS)
            {
                // The largest read so far (a stall's catch-up aside): reads vary by a device block
                // from frame to frame, and a lag that followed them would make the mouth judder.
                double read = newest - lastNewestS;
                if (read <= MaxReadS) largestReadS = Math.Max(largestReadS, read);
                lastNewestS = newest;
            }
            // The estimate runs OutputDelayS behind the newest audio, and the newest audio moves in
            // reads: sample the largest read further behind, on a clock smoothed between reads,
            // and never closer than OutputDelayS.
            double delay = session.OutputDelayS;
            double behind = delay + largestReadS;
            clock.MaxExtrapolationS = behind;
            double t = clock.Update(newest, wallS, clip != null) - behind + SyncOffsetS;
            t = Math.Min(t, newest - delay);
            MouthTimeS = Math.Max(0.0, t);
            if (weights == null) return LipsyncStatus.NullArgument;
            return session.TrySample(MouthTimeS, weights);
        }

        void Read(double wallS, int position)
        {
            int frames = clip.Frames;
            int rate = clip.Frequency;
            if (!started)
            {
                // Device start delay: the position stays 0 until the first frames arrive.
                if (position == 0)
                {
                    lastWallS = wallS;
                    return;
                }
                started = true;
                lastPosition = 0;
                lastWallS = wallS;
            }
            long delta = position - lastPosition;
            if (delta < 0) delta += frames;   // wrapped at the clip's end
            // The position only tells where in the clip the device is: a stall of more than a lap
            // is seen from the smooth clock (rounded to whole laps, so drift does not matter).
            double elapsed = (wallS - lastWallS) * rate;
            long laps = Math.Max(0L, (long)Math.Floor((elapsed - delta) / frames + 0.5));
            long total = delta + laps * frames;
            long guard = laps > 0 ? (long)(frames * GuardFraction) : 0;
            long readable = Math.Min(total, frames - guard);
            long silence = total - readable;
            if (silence > 0)
            {
                Gaps++;
                PushSilence(Math.Min(silence, (long)(MaxGapS * rate)));
            }
            int offset = (int)(((position - readable) % frames + frames) % frames);
            int channels = Math.Max(1, clip.Channels);
            float inv = 1f / channels;
            for (long done = 0; done < readable;)
            {
                int n = (int)Math.Min(ChunkFrames, readable - done);
                clip.GetData(chunk, offset);   // wraps at the clip's end (AudioClip.GetData)
                for (int f = 0; f < n; f++)
                {
                    float sum = 0f;
                    for (int c = 0; c < channels; c++) sum += chunk[f * channels + c];
                    mono[f] = sum * inv;
                }
                Push(n);
                if (Recorder != null) Recorder.Append(mono, 0, n);
                offset = (offset + n) % frames;
                done += n;
            }
            lastPosition = position;
            lastWallS = wallS;
        }

        void PushSilence(long frames)
        {
            Array.Clear(mono, 0, mono.Length);
            SilenceFrames += frames;
            for (long done = 0; done < frames;)
            {
                int n = (int)Math.Min(ChunkFrames, frames - done);
                Push(n);
                done += n;
            }
        }

        void Push(int n)
        {
            if (session.TryPushAudio(mono, 0, n, 1) != LipsyncStatus.Ok) FeedFailures++;
        }
    }

    /// <summary>The calibration flows, recorded from the microphone reads (LipsyncMicReader calls
    /// Append) once Begin is called. The classifier's: one mouth shape at a time (Prompt), TakeS
    /// seconds each, then Calibrate. The recogniser's (the voice): one take of the player reading
    /// aloud (the prompt: the text; 8 s), then TryMeasureRecogniserStart and
    /// LipsyncDriver.SetRecogniserCalibration; when it reports too little speech
    /// (LipsyncStatus.InvalidArgument), Restart and Begin for a new take. Threads: Begin, Restart
    /// and Append the main thread, no allocation; Calibrate and TryMeasureRecogniserStart a
    /// worker (a Task: they take tens of milliseconds and ~0.2 s), never the audio thread.</summary>
    public sealed class LipsyncMicCalibration
    {
        readonly string[] visemes;
        readonly float[][] takes;
        int current;
        int filled;

        /// <summary>visemes: the shapes to prompt, e.g. AAA IEE UUU MMM (see LipsyncCalibrationTake).</summary>
        public LipsyncMicCalibration(string[] visemes, double takeS, int sampleRate)
        {
            if (visemes == null || visemes.Length == 0) throw new ArgumentException("no visemes");
            if (takeS <= 0 || sampleRate <= 0) throw new ArgumentOutOfRangeException("takeS");
            this.visemes = (string[])visemes.Clone();
            SampleRate = sampleRate;
            takes = new float[visemes.Length][];
            int n = (int)Math.Round(takeS * sampleRate);
            for (int i = 0; i < takes.Length; i++) takes[i] = new float[n];
        }

        public int SampleRate { get; private set; }
        public int Count { get { return visemes.Length; } }
        /// <summary>The take being prompted or recorded (Count when done).</summary>
        public int Current { get { return current; } }
        /// <summary>The shape to show the player, or null when every take is in.</summary>
        public string Prompt { get { return current < visemes.Length ? visemes[current] : null; } }
        /// <summary>Whether the current take is recording (Begin was called and it is not full).</summary>
        public bool Recording { get; private set; }
        public bool IsComplete { get { return current >= visemes.Length; } }
        /// <summary>How much of the current take is in, 0-1.</summary>
        public double Progress { get { return IsComplete ? 1.0 : (double)filled / takes[current].Length; } }

        /// <summary>Starts recording the current take (the player holds the prompted shape).</summary>
        public void Begin()
        {
            if (IsComplete) return;
            filled = 0;
            Recording = true;
        }

        /// <summary>Starts over from the first take.</summary>
        public void Restart()
        {
            current = 0;
            filled = 0;
            Recording = false;
        }

        /// <summary>Mono frames read from the microphone (LipsyncMicReader calls it). When the take
        /// is full it stops recording and moves to the next prompt.</summary>
        public void Append(float[] data, int offset, int count)
        {
            if (!Recording) return;
            float[] take = takes[current];
            int n = Math.Min(count, take.Length - filled);
            Array.Copy(data, offset, take, filled, n);
            filled += n;
            if (filled == take.Length)
            {
                Recording = false;
                current++;
            }
        }

        /// <summary>The recorded takes (copies; allocates).</summary>
        public LipsyncCalibrationTake[] Takes()
        {
            int n = Math.Min(current, visemes.Length);
            var result = new LipsyncCalibrationTake[n];
            for (int i = 0; i < n; i++) result[i] = new LipsyncCalibrationTake(visemes[i], (float[])takes[i].Clone());
            return result;
        }

        /// <summary>The recogniser's start measured from every take back to back
        /// (LipsyncSession.TryMeasureCepstralMean): for a flow of one take of the player reading
        /// aloud (the prompt: the text to read; 8 s: at least 3 s of speech are needed, and
        /// 61–73 % of a reading's time counts). modelDir: the recogniser's model directory (LipsyncDriver.RecogniserModelDir;
        /// null: the library's default). Returns the JSON for LipsyncDriver.SetRecogniserCalibration
        /// (save it with the player's settings), or null with the reason: before the take is in,
        /// too little speech (how much was heard and how much is needed), no recogniser (the
        /// overload with the status tells which). Loads the model and decodes (~0.2 s for 8 s):
        /// on the main thread that stalls a frame by ~0.2 s, so call it once IsComplete from a
        /// Task (Task.Run, as bindings/README.md shows) and apply the result on the main thread;
        /// never the audio thread.</summary>
        public string TryMeasureRecogniserStart(string modelDir, out string reason)
        {
            LipsyncStatus status;
            return TryMeasureRecogniserStart(modelDir, out reason, out status);
        }

        /// <summary>TryMeasureRecogniserStart with the status: LipsyncStatus.InvalidArgument
        /// when a new take can help (too little speech, or the take not in yet: Restart, then
        /// Begin), LipsyncStatus.InvalidConfig when it cannot (no recogniser: keep the default
        /// start), LipsyncStatus.Ok with the JSON.</summary>
        public string TryMeasureRecogniserStart(string modelDir, out string reason, out LipsyncStatus status)
        {
            if (!IsComplete)
            {
                reason = "the recogniser's calibration needs its take (" + current + " of " + visemes.Length + " in)";
                status = LipsyncStatus.InvalidArgument;
                return null;
            }
            int n = 0;
            foreach (float[] t in takes) n += t.Length;
            var all = new float[n];
            int at = 0;
            foreach (float[] t in takes)
            {
                Array.Copy(t, 0, all, at, t.Length);
                at += t.Length;
            }
            return LipsyncSession.TryMeasureCepstralMean(all, SampleRate, modelDir, out reason, out status);
        }

        /// <summary>Calibrates from the takes (LipsyncSession.CalibrateAudioOnly): returns the
        /// profiles JSON for LipsyncConfig.AudioOnlyProfilesJson. Tens of milliseconds: call it
        /// from a loading thread. Throws when the flow is not complete or a take has no speech.</summary>
        public string Calibrate(string baseProfilesJson)
        {
            if (!IsComplete) throw new InvalidOperationException("calibration needs every take (" + current + " of " + visemes.Length + ")");
            return LipsyncSession.CalibrateAudioOnly(Takes(), SampleRate, baseProfilesJson);
        }
    }

    /// <summary>The recogniser's session for a microphone (what LipsyncDriver makes for its
    /// Microphone feed).</summary>
    public static class LipsyncMicRecogniser
    {
        /// <summary>A recogniser session (LipsyncSession.TryRecogniser) started from
        /// calibrationJson, the start TryMeasureRecogniserStart measured for this player (null or
        /// empty: the default start). A start the library refuses (a damaged save) is dropped:
        /// the session is made with the default start and calibrationProblem says why (null
        /// when the start was used or none was given). Null, with the reason, when there is no
        /// recogniser (the library built without it, no model): run the classifier then. Loads
        /// the model (~10–20 ms): a loading or the main thread, never the audio thread.</summary>
        public static LipsyncSession TryCreate(string configJson, string modelDir, string calibrationJson,
            out string reason, out string calibrationProblem)
        {
            calibrationProblem = null;
            bool calibrated = !string.IsNullOrEmpty(calibrationJson);
            LipsyncSession s = LipsyncSession.TryRecogniser(configJson, modelDir, calibrated ? calibrationJson : null, out reason);
            // Only a refusal of the start (its message names cepstral_mean) is retried without it;
            // no recogniser (no model, the library built without it) fails alike without it.
            if (s != null || !calibrated || reason == null || reason.IndexOf("cepstral_mean", StringComparison.Ordinal) < 0) return s;
            // The start is what was refused: once more without it.
            string refused = reason;
            s = LipsyncSession.TryRecogniser(configJson, modelDir, null, out reason);
            if (s != null) calibrationProblem = refused;
            return s;
        }
    }
}
