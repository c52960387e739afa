// The Unity driver's timing logic (bindings/unity/Runtime/LipsyncPlayback.cs) against a simulated
// engine: a mixer that plays in DSP buffers, an AudioSource whose timeSamples moves once per buffer
// and whose sound starts at a buffer boundary after Play, and game frames on a jittered clock.
// Each case is its own run (tests/bindings.rs has one #[test] per case):
//
//   mono PlaybackTest.exe DIR CASE     CASE: long-line pause seek stop smooth late-start alloc
//
// DIR holds audio.f32 (16 kHz mono) and phonemes.tsv from tests/bindings.rs. The rig is "paper",
// so a closure is the MMM channel itself. "In sync" compares the line position the mouth shows
// with the position the simulated listener hears.
using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using Lipsync;

sealed class LoopedClip : ILipsyncClipData
{
    readonly float[] audio;
    readonly int frames;
    public LoopedClip(float[] audio, int frames) { this.audio = audio; this.frames = frames; }
    public int Frequency { get { return PlaybackTest.Rate; } }
    public int Channels { get { return 1; } }
    public int Frames { get { return frames; } }
    public bool GetData(float[] data, int offsetFrames)
    {
        for (int i = 0; i < data.Length; i++)
        {
            long f = (long)offsetFrames + i;
            data[i] = f < frames ? audio[f % audio.Length] : 0f;
        }
        return true;
    }
}

/// <summary>An AudioSource on a mixer that renders Buffer frames at a time. The sound starts (and
/// resumes, and continues after a seek) at a buffer boundary, `delayBuffers` boundaries after the
/// request; timeSamples moves once per buffer.</summary>
sealed class SimSource
{
    readonly double bufferS;
    readonly double durationS;
    public bool IsPlaying;    // AudioSource.isPlaying: true from Play (before the sound starts)
    double fromS;             // the position playback (re)starts from
    double startWallS = double.PositiveInfinity;   // when the mixer starts rendering it

    public SimSource(double bufferS, double durationS) { this.bufferS = bufferS; this.durationS = durationS; }

    double Boundary(double wallS, int delayBuffers)
    {
        return (Math.Floor(wallS / bufferS) + 1 + delayBuffers) * bufferS;
    }

    public void Play(double wallS, double positionS, int delayBuffers)
    {
        IsPlaying = true;
        fromS = positionS;
        startWallS = Boundary(wallS, delayBuffers);
    }

    public void Pause(double wallS)
    {
        fromS = Heard(wallS);
        IsPlaying = false;
        startWallS = double.PositiveInfinity;
    }

    public void Stop()
    {
        IsPlaying = false;
        fromS = 0;
        startWallS = double.PositiveInfinity;
    }

    /// <summary>What the listener hears now, line seconds.</summary>
    public double Heard(double wallS)
    {
        if (!IsPlaying || wallS < startWallS) return fromS;
        return Math.Min(durationS, fromS + (wallS - startWallS));
    }

    /// <summary>AudioSource.timeSamples / frequency: the position at the last buffer the mixer took.</summary>
    public double Reported(double wallS)
    {
        if (!IsPlaying || wallS < startWallS) return fromS;
        return Math.Min(durationS, fromS + Math.Floor((wallS - startWallS) / bufferS) * bufferS);
    }
}

static class PlaybackTest
{
    public const int Rate = 16000;
    const double BufferS = 336.0 / Rate;   // 21 ms
    static int failures;
    static float[] audio;
    static LipsyncPhoneme[] phonemes;
    static double clipS;
    static int mmm, jaw, rest;
    static uint rng = 12345;

    static void Expect(bool ok, string what)
    {
        if (!ok)
        {
            Console.Error.WriteLine("FAIL: " + what);
            failures++;
        }
    }

    static double Jitter()
    {
        rng = rng * 1664525u + 1013904223u;
        return ((rng >> 8) / (double)(1 << 24) - 0.5) * 0.2;   // +-10 % of a frame
    }

    static string Config() { return "{\"sample_rate\": 16000, \"alphabet\": \"ipa\", \"rig\": \"paper\", \"ring_s\": 4.0}"; }

    static bool IsBilabial(string s) { return s == "p" || s == "b" || s == "m"; }

    /// <summary>A session fed the whole clip (repeated to lineS) and its phonemes, flushed: the
    /// mouth an offline bake shows, sampled at line times.</summary>
    static LipsyncSession Reference(LipsyncPhoneme[] line, double lineS)
    {
        var s = new LipsyncSession(Config());
        s.PushPhonemes(line, 0, line.Length);
        var clip = new LoopedClip(audio, (int)(lineS * Rate));
        float[] chunk = new float[4096];
        for (int f = 0; f < clip.Frames + Rate / 2; f += chunk.Length)
        {
            clip.GetData(chunk, f);
            s.PushAudio(chunk, 0, chunk.Length, 1);
        }
        s.FlushAudio();
        return s;
    }

    static int Main(string[] args)
    {
        if (args.Length != 2)
        {
            Console.Error.WriteLine("usage: PlaybackTest.exe DIR CASE");
            return 2;
        }
        byte[] raw = File.ReadAllBytes(Path.Combine(args[0], "audio.f32"));
        audio = new float[raw.Length / 4];
        Buffer.BlockCopy(raw, 0, audio, 0, audio.Length * 4);
        phonemes = LipsyncAlignment.ParseTsv(File.ReadAllText(Path.Combine(args[0], "phonemes.tsv")), 0.0);
        clipS = (double)audio.Length / Rate;
        using (var probe = new LipsyncSession(Config()))
        {
            mmm = probe.ChannelIndex("MMM");
            jaw = probe.ChannelIndex("jaw");
            rest = probe.ChannelIndex("Rest");
        }
        Expect(mmm >= 0 && jaw >= 0, "the paper rig has MMM and jaw");
        string name = args[1];
        switch (name)
        {
            case "long-line": LongLine(); break;
            case "pause": Pause(); break;
            case "seek": Seek(); break;
            case "stop": Stop(); break;
            case "smooth": Smooth(); break;
            case "late-start": LateStart(1); LateStart(3); break;
            case "alloc": Alloc(); break;
            default: Console.Error.WriteLine("unknown case " + name); return 2;
        }
        Console.WriteLine("playback " + name + " (C#): " + (failures == 0 ? "ok" : "FAIL"));
        return failures == 0 ? 0 : 1;
    }

    /// <summary>A frame loop: the engine and the player, one frame at a time.</summary>
    sealed class Rig
    {
        public readonly LipsyncSession Session = new LipsyncSession(Config());
        public readonly LipsyncClipPlayer Player;
        public readonly SimSource Source;
        public readonly float[] Weights;
        public readonly double Fps;
        public double Wall = 1.0;
        public double WorstSync;    // over frames marked as counted
        public LoopedClip Clip;

        public Rig(double lineS, double fps)
        {
            Player = new LipsyncClipPlayer(Session);
            Source = new SimSource(BufferS, lineS);
            Weights = new float[Session.ChannelCount];
            Fps = fps;
            Clip = new LoopedClip(audio, (int)(lineS * Rate));
        }

        public void Play(LipsyncPhoneme[] line, int delayBuffers)
        {
            Player.Play(Clip, line, Wall);
            Source.Play(Wall, 0.0, delayBuffers);
        }

        /// <summary>Advances one frame and ticks; returns the sync error (mouth - heard).</summary>
        public double Frame()
        {
            Wall += (1.0 + Jitter()) / Fps;
            LipsyncStatus st = Player.Tick(Wall, Source.IsPlaying, Source.Reported(Wall), Weights);
            if (st != LipsyncStatus.Ok) Expect(false, "tick " + st);
            return Player.LinePositionS - Source.Heard(Wall);
        }

        /// <summary>Runs until the heard position reaches untilS (or maxFrames), tracking the worst
        /// sync error once the position moves after the last (re)start.</summary>
        public void RunTo(double untilS, int maxFrames = 1000000)
        {
            bool moved = false;
            double lastReported = Source.Reported(Wall);
            for (int k = 0; k < maxFrames && Source.Heard(Wall) < untilS; k++)
            {
                double err = Frame();
                double r = Source.Reported(Wall);
                if (r != lastReported) moved = true;
                lastReported = r;
                if (moved) WorstSync = Math.Max(WorstSync, Math.Abs(err));
            }
        }
    }

    static LipsyncPhoneme[] Line(double lineS)
    {
        var line = new List<LipsyncPhoneme>();
        for (double at = 0; at + clipS <= lineS + 1e-9; at += clipS)
            foreach (LipsyncPhoneme p in phonemes)
                line.Add(new LipsyncPhoneme(p.Symbol, p.StartS + at, p.EndS + at));
        return line.ToArray();
    }

    static LipsyncPhoneme FirstBilabialAfter(LipsyncPhoneme[] line, double t)
    {
        foreach (LipsyncPhoneme p in line)
            if (IsBilabial(p.Symbol) && p.StartS >= t && p.EndS - p.StartS >= 0.04) return p;
        throw new InvalidOperationException("no bilabial after " + t);
    }

    /// <summary>Plays on until the heard position passes the bilabial's middle; returns the MMM
    /// weight on the frame closest to it.</summary>
    static float ClosureAt(Rig rig, LipsyncPhoneme p)
    {
        double mid = (p.StartS + p.EndS) / 2;
        float best = 0;
        double bestDist = double.MaxValue;
        for (int k = 0; k < 100000 && rig.Source.Heard(rig.Wall) < mid + 0.05; k++)
        {
            rig.Frame();
            double d = Math.Abs(rig.Source.Heard(rig.Wall) - mid);
            if (d < bestDist) { bestDist = d; best = rig.Weights[mmm]; }
        }
        return best;
    }

    // A 10-minute line, all its phonemes pushed at Play: it plays from its first phoneme (the
    // first p/b/m closes the mouth), and its last bilabial closes too (nothing was dropped).
    static void LongLine()
    {
        double lineS = 600.0;
        LipsyncPhoneme[] line = Line(lineS);
        Expect(line.Length >= 5000, "a 10-minute line has thousands of phonemes (" + line.Length + ")");
        var rig = new Rig(lineS, 60.0);
        rig.Play(line, 1);
        LipsyncPhoneme first = FirstBilabialAfter(line, 0.0);
        float close = ClosureAt(rig, first);
        Expect(close >= 0.9, "the first p/b/m closes the mouth (MMM " + close + ")");
        LipsyncCounters c = rig.Session.Counters;
        Expect(c.RejectedPhonemes == 0, "no phoneme refused (" + c.RejectedPhonemes + ")");
        // Near the end: seek there, and the last bilabial closes.
        LipsyncPhoneme last = line[0];
        foreach (LipsyncPhoneme p in line) if (IsBilabial(p.Symbol) && p.EndS - p.StartS >= 0.04) last = p;
        double to = last.StartS - 1.0;
        rig.Player.Seek(to, rig.Wall);
        rig.Source.Play(rig.Wall, to, 0);
        float closeLast = ClosureAt(rig, last);
        Expect(closeLast >= 0.9, "the last p/b/m of the line closes the mouth (MMM " + closeLast + " at " + last.StartS + " s)");
        Console.WriteLine(string.Format(CultureInfo.InvariantCulture,
            "long line: {0} phonemes over {1} s; first closure {2:F3} at {3:F3} s, last {4:F3} at {5:F1} s",
            line.Length, lineS, close, first.StartS, closeLast, last.StartS));
    }

    // Pause 2 s mid-line: the mouth holds (same time, same weights, no audio fed); after resume it
    // is back in sync within one frame, and the next closure closes.
    static void Pause()
    {
        double lineS = clipS;
        var rig = new Rig(lineS, 60.0);
        rig.Play(phonemes, 1);
        rig.RunTo(lineS * 0.4);
        rig.Source.Pause(rig.Wall);
        rig.Player.Pause();
        rig.Frame();
        double heldAt = rig.Player.MouthTimeS;
        float[] held = (float[])rig.Weights.Clone();
        double fed = rig.Session.AudioClockS;
        double drift = 0, weightDrift = 0;
        for (double until = rig.Wall + 2.0; rig.Wall < until;)
        {
            rig.Frame();
            drift = Math.Max(drift, Math.Abs(rig.Player.MouthTimeS - heldAt));
            for (int i = 0; i < held.Length; i++) weightDrift = Math.Max(weightDrift, Math.Abs(rig.Weights[i] - held[i]));
        }
        Expect(drift == 0, "the mouth time holds through the pause (moved " + drift + " s)");
        Expect(weightDrift < 1e-6, "the mouth holds through the pause (weights moved " + weightDrift + ")");
        Expect(rig.Session.AudioClockS == fed, "no audio is fed while paused (" + (rig.Session.AudioClockS - fed) + " s more)");
        rig.Source.Play(rig.Wall, rig.Source.Heard(rig.Wall), 1);
        rig.Player.Resume();
        rig.WorstSync = 0;
        LipsyncPhoneme next = FirstBilabialAfter(phonemes, rig.Source.Heard(rig.Wall) + 0.2);
        rig.RunTo(next.StartS);
        float close = ClosureAt(rig, next);
        Expect(rig.WorstSync <= 1.0 / rig.Fps, "in sync within one frame after resume (worst " + rig.WorstSync * 1000 + " ms)");
        Expect(close >= 0.9, "the first closure after resume closes (MMM " + close + ")");
        Console.WriteLine(string.Format(CultureInfo.InvariantCulture,
            "pause: held {0} s, weights moved {1:G2}; after resume worst sync {2:F2} ms, next closure {3:F3}",
            drift, weightDrift, rig.WorstSync * 1000, close));
    }

    // Seek forwards and backwards on the AudioSource (noticed by the player, as when a script sets
    // timeSamples): in sync within one frame once the new position plays; closures after each
    // seek close.
    static void Seek()
    {
        double lineS = clipS * 4;
        LipsyncPhoneme[] line = Line(lineS);
        var rig = new Rig(lineS, 60.0);
        rig.Play(line, 1);
        rig.RunTo(1.0);
        foreach (double to in new[] { clipS * 2.5, clipS * 0.6, clipS * 3.1, 0.2 })
        {
            rig.Source.Play(rig.Wall, to, 0);   // the engine jumps; the player notices
            rig.WorstSync = 0;
            LipsyncPhoneme next = FirstBilabialAfter(line, to + 0.15);
            rig.RunTo(next.StartS);
            float close = ClosureAt(rig, next);
            Expect(rig.WorstSync <= 1.0 / rig.Fps, "in sync within one frame after a seek to " + to + " s (worst " + rig.WorstSync * 1000 + " ms)");
            Expect(close >= 0.9, "the closure after a seek to " + to + " s closes (MMM " + close + ")");
            Console.WriteLine(string.Format(CultureInfo.InvariantCulture,
                "seek to {0:F2} s: worst sync {1:F2} ms, closure at {2:F2} s: {3:F3}", to, rig.WorstSync * 1000, next.StartS, close));
        }
    }

    // Stop in the middle of an open vowel: the mouth was open, and 0.4 s later it is at rest.
    static void Stop()
    {
        var rig = new Rig(clipS, 60.0);
        rig.Play(phonemes, 1);
        LipsyncPhoneme vowel = phonemes[0];
        foreach (LipsyncPhoneme p in phonemes)
            if (p.Symbol == "ɑː" && p.StartS > 0.5) { vowel = p; break; }
        rig.RunTo((vowel.StartS + vowel.EndS) / 2);
        float openJaw = 0;
        for (int i = 0; i < rig.Weights.Length; i++) if (i != rest) openJaw = Math.Max(openJaw, rig.Weights[i]);
        rig.Source.Stop();
        rig.Player.Stop(rig.Wall);
        double until = rig.Wall + 0.45;
        while (rig.Wall < until) rig.Frame();
        float most = 0;
        for (int i = 0; i < rig.Weights.Length; i++) if (i != rest) most = Math.Max(most, rig.Weights[i]);
        Expect(openJaw > 0.5, "the mouth is open before the stop (largest weight " + openJaw + ")");
        Expect(most <= 0.02, "0.45 s after the stop the mouth is at rest (largest weight " + most + ")");
        Console.WriteLine(string.Format(CultureInfo.InvariantCulture, "stop: largest weight {0:F3} before, {1:F4} after", openJaw, most));
    }

    // The AudioSource's position advances in 21 ms steps; at 120 Hz the mouth time is monotonic,
    // no step is over 1.5 frames, and it stays within one frame of the heard position.
    static void Smooth()
    {
        double lineS = clipS * 3;
        var rig = new Rig(lineS, 120.0);
        rig.Play(Line(lineS), 1);
        double frame = 1.0 / 120.0, worstStep = 0, smallestStep = double.MaxValue, worstRawStep = 0;
        double prev = double.NaN, prevRaw = double.NaN;
        int counted = 0;
        rig.RunTo(0.3);
        rig.WorstSync = 0;
        while (rig.Source.Heard(rig.Wall) < lineS - 0.5)
        {
            double err = Math.Abs(rig.Frame());
            rig.WorstSync = Math.Max(rig.WorstSync, err);
            double t = rig.Player.LinePositionS, r = rig.Source.Reported(rig.Wall);
            if (!double.IsNaN(prev))
            {
                worstStep = Math.Max(worstStep, t - prev);
                smallestStep = Math.Min(smallestStep, t - prev);
                worstRawStep = Math.Max(worstRawStep, r - prevRaw);
                counted++;
            }
            prev = t;
            prevRaw = r;
        }
        Expect(counted > 500, "frames counted " + counted);
        Expect(smallestStep > 0, "the mouth time is monotonic (smallest step " + smallestStep * 1000 + " ms)");
        Expect(worstStep <= 1.5 * frame, "no step over 1.5 frames (largest " + worstStep / frame + " frames)");
        Expect(worstRawStep > 1.5 * frame, "the raw position does step (" + worstRawStep / frame + " frames): the test can fail");
        Expect(rig.WorstSync <= frame, "within one frame of the heard position (worst " + rig.WorstSync * 1000 + " ms)");
        Console.WriteLine(string.Format(CultureInfo.InvariantCulture,
            "smooth: {0} frames at 120 Hz, steps {1:F2}..{2:F2} frames (raw up to {3:F2}), worst sync {4:F2} ms",
            counted, smallestStep / frame, worstStep / frame, worstRawStep / frame, rig.WorstSync * 1000));
    }

    // The sound starts `buffers` DSP buffers after Play: the mouth's first closure is within one
    // frame of the closure an offline bake shows at the heard position. Stamping the phonemes on
    // the game thread's clock at Play instead would be `buffers` x 21 ms early (also computed).
    static void LateStart(int buffers)
    {
        var rig = new Rig(clipS, 60.0);
        using (LipsyncSession reference = Reference(phonemes, clipS))
        {
            float[] ideal = new float[reference.ChannelCount], naive = new float[reference.ChannelCount];
            double playWall = rig.Wall;
            rig.Play(phonemes, buffers);
            int mouthFrame = -1, idealFrame = -1, naiveFrame = -1;
            for (int k = 0; k < 600 && (mouthFrame < 0 || idealFrame < 0 || naiveFrame < 0); k++)
            {
                rig.Frame();
                reference.Sample(rig.Source.Heard(rig.Wall), ideal);
                reference.Sample(rig.Wall - playWall, naive);
                if (mouthFrame < 0 && rig.Weights[mmm] >= 0.9) mouthFrame = k;
                if (idealFrame < 0 && ideal[mmm] >= 0.9) idealFrame = k;
                if (naiveFrame < 0 && naive[mmm] >= 0.9) naiveFrame = k;
            }
            Expect(mouthFrame >= 0 && idealFrame >= 0, "both close");
            Expect(Math.Abs(mouthFrame - idealFrame) <= 1, buffers + " buffers late: first closure at frame " + mouthFrame + ", the audio's at " + idealFrame);
            if (buffers >= 3) Expect(idealFrame - naiveFrame >= 2, "stamping at Play would be early (frame " + naiveFrame + " vs " + idealFrame + "): the test can fail");
            Console.WriteLine(string.Format(CultureInfo.InvariantCulture,
                "late start by {0} buffers: first closure at frame {1}, the audio's at {2}, stamped-at-Play at {3}",
                buffers, mouthFrame, idealFrame, naiveFrame));
        }
    }

    // Per frame (Tick: feed + sample, then the weight map) allocates nothing, playing and paused.
    static void Alloc()
    {
        double lineS = clipS * 2;
        var rig = new Rig(lineS, 60.0);
        rig.Play(Line(lineS), 1);
        var map = new LipsyncWeightMap(new[] { mmm, jaw, jaw }, new[] { 0, 1, 1 }, new[] { 1f, 0.5f, 0.5f }, 2);
        float[] targets = new float[map.TargetCount];
        for (int k = 0; k < 30; k++) { rig.Frame(); map.Apply(rig.Weights, 100f, 100f, targets); }
        long before = GC.GetAllocatedBytesForCurrentThread();
        int frames = 0;
        for (; frames < 300; frames++) { rig.Frame(); map.Apply(rig.Weights, 100f, 100f, targets); }
        rig.Source.Pause(rig.Wall);
        rig.Player.Pause();
        for (int k = 0; k < 60; k++, frames++) { rig.Frame(); map.Apply(rig.Weights, 100f, 100f, targets); }
        rig.Source.Play(rig.Wall, rig.Source.Heard(rig.Wall), 1);
        rig.Player.Resume();
        for (int k = 0; k < 120; k++, frames++) { rig.Frame(); map.Apply(rig.Weights, 100f, 100f, targets); }
        long allocated = GC.GetAllocatedBytesForCurrentThread() - before;
        // The measurement itself sees allocation (so a zero is not an artefact).
        long probe = GC.GetAllocatedBytesForCurrentThread();
        float[] garbage = new float[64];
        long seen = GC.GetAllocatedBytesForCurrentThread() - probe;
        Expect(seen >= 256 && garbage.Length == 64, "the allocation counter works (" + seen + " B for 64 floats)");
        Expect(allocated == 0, "per-frame allocation " + allocated + " B over " + frames + " frames");
        Console.WriteLine("alloc: " + allocated + " B over " + frames + " frames (a 64-float array reads " + seen + " B)");
    }
}
