// LipsyncPlayback: the timing and playback logic of the Unity driver, with no UnityEngine type,
// so Mono runs it here against simulated engine clocks (tests/csharp/PlaybackTest.cs). The
// MonoBehaviour (LipsyncDriver) only reads the engine (AudioSource.isPlaying, timeSamples,
// Time.unscaledTimeAsDouble, AudioClip.GetData) and writes blend shapes.
//
//   LipsyncInterpolatedClock  a stepping clock (an audio position that moves once per DSP
//                             buffer, ~21 ms) made smooth and monotonic between steps with a
//                             smooth clock (unscaled game time)
//   LipsyncClipPlayer         one clip line: feeds the clip's samples into the session a little
//                             ahead of playback, stamps the line's phonemes on the clip's own
//                             position (so a sound that starts buffers after Play stays in sync),
//                             holds through pause, re-schedules on seek, relaxes on stop
//
// Threads: all of it is the main thread (LateUpdate). Nothing here allocates after Play.
using System;

namespace Lipsync
{
    /// <summary>Makes a clock that moves in steps (an audio position read once per frame that
    /// changes once per DSP buffer) smooth and monotonic, by extrapolating from the last step
    /// with a smooth clock and easing the estimate towards the steps. A jump larger than
    /// <see cref="SnapS"/> (a seek, a restart) is followed at once.</summary>
    public sealed class LipsyncInterpolatedClock
    {
        /// <summary>An estimate this far from the stepping clock is a jump: follow it at once.</summary>
        public double SnapS = 0.15;
        /// <summary>Extrapolate at most this far past the last step (a stalled source stops the clock).</summary>
        public double MaxExtrapolationS = 0.2;
        /// <summary>The fraction of the error corrected per frame (bounded to [-0.5, +0.25] frames).</summary>
        public double Gain = 0.1;

        bool started;   // Reset has been called
        bool moving;    // a step has been seen since the clock last ran
        bool wasStalled; // the last frame was past MaxExtrapolationS
        bool rejoining;  // stepping again after a stall, not caught up yet
        double raw;     // the last reading
        double stepAt;  // the smooth clock at the last step (mid-frame estimate)
        double value;
        double lastWall;

        /// <summary>The current estimate (the stepping clock's units, seconds).</summary>
        public double Value { get { return value; } }

        /// <summary>Restarts at a known reading (a seek, a new line): the estimate is rawS.</summary>
        public void Reset(double rawS, double wallS)
        {
            started = true;
            moving = false;
            wasStalled = false;
            rejoining = false;
            raw = rawS;
            value = rawS;
            stepAt = wallS;
            lastWall = wallS;
        }

        /// <summary>One frame: rawS is the stepping clock's reading, wallS the smooth clock,
        /// running whether the source plays now (false while paused, stopped or not started: the
        /// estimate holds). Returns the estimate.</summary>
        public double Update(double rawS, double wallS, bool running)
        {
            if (!started)
            {
                Reset(rawS, wallS);
                return value;
            }
            double dt = Math.Max(0.0, wallS - lastWall);
            double frameStart = lastWall;
            lastWall = wallS;
            bool stepped = rawS != raw;
            raw = rawS;
            if (!running)
            {
                // Holding: the source does not move. A reading that moved anyway (a seek while
                // paused) is taken as it is.
                moving = false;
                if (stepped) value = rawS;
                return value;
            }
            if (!moving)
            {
                // (Re)started: the position does not move until the first buffer is played, so
                // hold until the first step, then take it (it happened within the last frame).
                if (!stepped) return value;
                moving = true;
                wasStalled = false;
                stepAt = frameStart + dt * 0.5;
                value = rawS + (wallS - stepAt);
                return value;
            }
            if (stepped) stepAt = frameStart + dt * 0.5;
            double since = wallS - stepAt;
            bool stalled = since > MaxExtrapolationS;
            double target = rawS + Math.Min(since, MaxExtrapolationS);
            double predicted = value + dt;
            double error = target - predicted;
            if (stepped && wasStalled) rejoining = true;
            if (rejoining)
            {
                // Steps again after a stall (the source resumed): hold until the new steps catch
                // up, never go back.
                if (target >= value) rejoining = false;
                value = Math.Max(value, target);
            }
            else if (Math.Abs(error) > SnapS) value = target;
            else if (stalled) value = Math.Max(value, Math.Min(predicted, target));
            else value = predicted + Math.Max(-0.5 * dt, Math.Min(0.25 * dt, error * Gain));
            wasStalled = stalled;
            return value;
        }
    }

    /// <summary>A clip's samples, as Unity's AudioClip gives them (an adapter in the driver;
    /// a test implements it over an array).</summary>
    public interface ILipsyncClipData
    {
        int Frequency { get; }
        int Channels { get; }
        /// <summary>Length in frames (samples per channel).</summary>
        int Frames { get; }
        /// <summary>Fills data (interleaved) with the frames from offsetFrames on.</summary>
        bool GetData(float[] data, int offsetFrames);
    }

    public enum LipsyncPlayState { Stopped, Starting, Playing, Paused }

    /// <summary>One clip line at a time through a session: call Play, then Tick once per frame
    /// with what the engine says about the clip's sound; Tick samples the mouth. See the file
    /// header. Main thread.</summary>
    public sealed class LipsyncClipPlayer
    {
        readonly LipsyncSession session;
        readonly LipsyncInterpolatedClock clock = new LipsyncInterpolatedClock();
        const int ChunkFrames = 4096;

        ILipsyncClipData clip;
        LipsyncPhoneme[] line = new LipsyncPhoneme[0];   // line-relative seconds
        LipsyncPhoneme[] rebased = new LipsyncPhoneme[0];
        float[] chunk = new float[0];
        float[] mono = new float[ChunkFrames];
        int feedFrame;           // the next clip frame to feed (may run past the end: silence)
        double originS;          // session time of the clip's frame 0
        double lastPositionS;    // the position the clock gave last frame (line seconds)
        double stopLineS;        // where the line was when it stopped
        double stopWallS = double.PositiveInfinity;   // no stop yet: the mouth does not run on
        double lastWallS;
        int feedFailures;

        /// <summary>Seconds of audio fed ahead of playback (0.3+ gives offline-exact weights).</summary>
        public double LookaheadS = 0.5;
        /// <summary>After Stop, the mouth time runs on this long so the mouth relaxes, then holds.</summary>
        public double RelaxS = 0.4;
        /// <summary>Added to the sampling time: positive shows the mouth later.</summary>
        public double SyncOffsetS;

        public LipsyncClipPlayer(LipsyncSession session)
        {
            if (session == null) throw new ArgumentNullException("session");
            this.session = session;
        }

        public LipsyncPlayState State { get; private set; }
        public LipsyncInterpolatedClock Clock { get { return clock; } }
        /// <summary>The session time the mouth was last sampled at.</summary>
        public double MouthTimeS { get; private set; }
        /// <summary>The line position the mouth shows (seconds from the clip's start).</summary>
        public double LinePositionS { get { return MouthTimeS - originS - SyncOffsetS; } }
        /// <summary>Audio blocks the session refused (counted, never thrown).</summary>
        public int FeedFailures { get { return feedFailures; } }

        /// <summary>Starts a line: the clip and its phonemes (seconds from the clip's start).
        /// Call it when the engine is told to play; the mouth waits at the line's start until the
        /// clip's position moves. Allocates (the phonemes are copied and pushed in one batch).</summary>
        public void Play(ILipsyncClipData data, LipsyncPhoneme[] phonemes, double wallS)
        {
            if (data == null) throw new ArgumentNullException("data");
            if (State != LipsyncPlayState.Stopped) session.ClearAfter(Math.Max(0.0, MouthTimeS));
            clip = data;
            line = phonemes == null ? new LipsyncPhoneme[0] : (LipsyncPhoneme[])phonemes.Clone();
            if (rebased.Length < line.Length) rebased = new LipsyncPhoneme[line.Length];
            int want = ChunkFrames * Math.Max(1, data.Channels);
            if (chunk.Length != want) chunk = new float[want];
            State = LipsyncPlayState.Starting;
            Reorigin(0.0, wallS);
        }

        /// <summary>The engine paused the sound (the driver calls it; an external pause is
        /// noticed by Tick too).</summary>
        public void Pause()
        {
            if (State == LipsyncPlayState.Playing || State == LipsyncPlayState.Starting) State = LipsyncPlayState.Paused;
        }

        /// <summary>The engine resumed the sound.</summary>
        public void Resume()
        {
            if (State == LipsyncPlayState.Paused) State = LipsyncPlayState.Starting;
        }

        /// <summary>The engine moved the sound to positionS (line seconds): re-schedules the rest of
        /// the line from there. Tick also notices a jump in the engine's position.</summary>
        public void Seek(double positionS, double wallS)
        {
            if (clip == null || State == LipsyncPlayState.Stopped) return;
            session.ClearAfter(Math.Max(0.0, MouthTimeS));
            if (State == LipsyncPlayState.Playing) State = LipsyncPlayState.Starting;
            Reorigin(Math.Max(0.0, positionS), wallS);
        }

        /// <summary>The sound stopped: the line's rest is cancelled and the mouth relaxes.</summary>
        public void Stop(double wallS)
        {
            if (State == LipsyncPlayState.Stopped) return;
            stopLineS = clock.Value;
            stopWallS = wallS;
            session.ClearAfter(Math.Max(0.0, MouthTimeS));
            State = LipsyncPlayState.Stopped;
        }

        /// <summary>One frame. wallS: a smooth clock (Unity: Time.unscaledTimeAsDouble);
        /// sourcePlaying: the engine plays the clip (AudioSource.isPlaying); positionS: its
        /// playback position (timeSamples / frequency), moving in DSP-buffer steps. Feeds the clip
        /// ahead of playback and samples the mouth into weights. No allocation.</summary>
        public LipsyncStatus Tick(double wallS, bool sourcePlaying, double positionS, float[] weights)
        {
            lastWallS = wallS;
            double duration = clip == null ? 0.0 : (double)clip.Frames / clip.Frequency;
            switch (State)
            {
                case LipsyncPlayState.Starting:
                case LipsyncPlayState.Playing:
                    if (State == LipsyncPlayState.Playing && !sourcePlaying)
                    {
                        // Unity keeps timeSamples on Pause and resets it to 0 on Stop and at the end.
                        if (positionS > 0.0 && positionS < duration)
                        {
                            State = LipsyncPlayState.Paused;
                            clock.Update(positionS, wallS, false);
                        }
                        else Stop(wallS);
                        break;
                    }
                    if (positionS < lastPositionS - 1e-9 ||
                        (positionS != lastPositionS && Math.Abs(positionS - clock.Value) > clock.SnapS))
                    {
                        // The engine's position jumped (a seek on the AudioSource).
                        session.ClearAfter(Math.Max(0.0, MouthTimeS));
                        Reorigin(positionS, wallS);
                        State = LipsyncPlayState.Starting;
                        break;
                    }
                    clock.Update(positionS, wallS, sourcePlaying);
                    if (sourcePlaying && positionS != lastPositionS) State = LipsyncPlayState.Playing;
                    break;
                case LipsyncPlayState.Paused:
                    if (positionS > 0.0 && Math.Abs(positionS - clock.Value) > clock.SnapS)
                    {
                        // Moved while paused (a seek): take the new place.
                        session.ClearAfter(Math.Max(0.0, MouthTimeS));
                        Reorigin(positionS, wallS);
                    }
                    if (sourcePlaying) State = LipsyncPlayState.Starting;
                    clock.Update(positionS, wallS, false);
                    break;
            }
            lastPositionS = positionS;
            double lineS = State == LipsyncPlayState.Stopped
                ? stopLineS + Math.Min(Math.Max(0.0, wallS - stopWallS), RelaxS)
                : clock.Value;
            if (State != LipsyncPlayState.Paused) Feed(lineS + LookaheadS);
            MouthTimeS = originS + lineS + SyncOffsetS;
            if (weights == null) return LipsyncStatus.NullArgument;
            return session.TrySample(Math.Max(0.0, MouthTimeS), weights);
        }

        // The line restarts at positionS: the clip's frame at positionS goes in at the session's
        // current clock, the phonemes after it are pushed rebased on it, the clock restarts there.
        void Reorigin(double positionS, double wallS)
        {
            double now = session.AudioClockS;
            originS = now - positionS;
            feedFrame = clip == null ? 0 : (int)Math.Round(positionS * clip.Frequency);
            int n = 0;
            for (int i = 0; i < line.Length; i++)
            {
                if (line[i].EndS <= positionS) continue;
                rebased[n++] = new LipsyncPhoneme(line[i].Symbol, originS + Math.Max(line[i].StartS, positionS), originS + line[i].EndS);
            }
            if (n > 0) session.PushPhonemes(rebased, 0, n);
            clock.Reset(positionS, wallS);
            lastPositionS = positionS;
            MouthTimeS = originS + positionS + SyncOffsetS;
            Feed(positionS + LookaheadS);
        }

        // Feeds the clip (then silence) up to line time untilS.
        void Feed(double untilS)
        {
            if (clip == null) return;
            long until = (long)(untilS * clip.Frequency);
            int channels = Math.Max(1, clip.Channels);
            float inv = 1f / channels;
            while (feedFrame < until)
            {
                int n = (int)Math.Min(ChunkFrames, until - feedFrame);
                if (feedFrame < clip.Frames)
                {
                    n = Math.Min(n, clip.Frames - feedFrame);
                    clip.GetData(chunk, feedFrame);
                    for (int f = 0; f < n; f++)
                    {
                        float sum = 0f;
                        for (int c = 0; c < channels; c++) sum += chunk[f * channels + c];
                        mono[f] = sum * inv;
                    }
                }
                else Array.Clear(mono, 0, n);
                if (session.TryPushAudio(mono, 0, n, 1) != LipsyncStatus.Ok) feedFailures++;
                feedFrame += n;
            }
        }

        /// <summary>The smooth clock of the last Tick.</summary>
        public double LastWallS { get { return lastWallS; } }
    }
}

namespace Lipsync
{
    /// <summary>Channel weights to blend-shape targets: target t gets the sum of
    /// weights[channel[i]] * gain[i] over the bindings i with target[i] == t, times a scale,
    /// clamped to [0, full]. Only the targets a binding names are written, so every other blend
    /// shape stays the animator's. Built once per mapping change (allocates); Apply does not.</summary>
    public sealed class LipsyncWeightMap
    {
        readonly int[] channel;
        readonly int[] target;
        readonly float[] gain;
        readonly float[] sum;

        public LipsyncWeightMap(int[] channel, int[] target, float[] gain, int targetCount)
        {
            if (channel == null || target == null || gain == null) throw new ArgumentNullException("channel");
            if (channel.Length != target.Length || channel.Length != gain.Length) throw new ArgumentException("channel, target and gain differ in length");
            for (int i = 0; i < target.Length; i++)
                if (target[i] < 0 || target[i] >= targetCount) throw new ArgumentOutOfRangeException("target");
            this.channel = (int[])channel.Clone();
            this.target = (int[])target.Clone();
            this.gain = (float[])gain.Clone();
            sum = new float[targetCount];
        }

        public int TargetCount { get { return sum.Length; } }

        /// <summary>Fills output[0 .. TargetCount) from weights. No allocation.</summary>
        public void Apply(float[] weights, float scale, float full, float[] output)
        {
            Array.Clear(sum, 0, sum.Length);
            for (int i = 0; i < channel.Length; i++)
                sum[target[i]] += weights[channel[i]] * gain[i];
            for (int t = 0; t < sum.Length; t++)
            {
                float v = sum[t] * scale;
                output[t] = v < 0f ? 0f : v > full ? full : v;
            }
        }
    }
}
