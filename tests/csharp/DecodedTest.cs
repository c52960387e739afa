// LipsyncSession.TryRecogniser (bindings/unity/Runtime/LipsyncSession.cs) under Mono: the
// microphone components' choice between the recogniser and the classifier.
//
//   mono DecodedTest.exe with|without DIR
//
// without: the library was built without the `pocketsphinx` feature, so TryRecogniser returns
// null with a reason naming the feature (the component then makes an "audio_only" session).
// with: a missing model directory gives null with a reason, the default model (Debian
// pocketsphinx-en-us) gives a session that declares the recogniser's 200 ms delay and samples.
// with, too: TryMeasureCepstralMean gives a start that TryRecogniser takes back, a bad
// cepstral_mean and silence give null with a reason; without, it gives null naming the feature.
// Calibration to the player's voice as LipsyncDriver runs it: DIR/voice.f32 (16 kHz mono speech)
// recorded by a simulated looping microphone through LipsyncMicReader into a one-take
// LipsyncMicCalibration, measured by TryMeasureRecogniserStart and given to LipsyncMicRecogniser:
// the start reaches the session (a start far from the default decodes the voice differently,
// the default twice alike), a second of speech is refused with the figures, a damaged saved
// start is dropped with the reason and the recogniser runs with the default start.
// Both: a bad session configuration gives null and a reason. Prints "decoded: ok" when every check passes.
using System;
using System.IO;
using System.Threading;
using Lipsync;

/// <summary>A microphone writing 10 ms blocks of a voice into a 1 s looping clip, as
/// Microphone.Start(..., loop: true, 1, rate) does; GetData wraps like AudioClip's.</summary>
sealed class LoopingMic : ILipsyncClipData
{
    readonly float[] voice;
    readonly float[] ring;
    long written;

    public LoopingMic(float[] voice, int rate)
    {
        this.voice = voice;
        Frequency = rate;
        ring = new float[rate];
    }

    public int Frequency { get; private set; }
    public int Channels { get { return 1; } }
    public int Frames { get { return ring.Length; } }
    public int Position { get { return (int)(written % ring.Length); } }
    public bool Done { get { return written >= voice.Length; } }

    /// <summary>The device records the next `frames` frames of the voice (silence after it).</summary>
    public void Record(int frames)
    {
        for (int i = 0; i < frames; i++, written++) ring[written % ring.Length] = written < voice.Length ? voice[written] : 0f;
    }

    public bool GetData(float[] data, int offsetFrames)
    {
        for (int i = 0; i < data.Length; i++) data[i] = ring[(offsetFrames + i) % ring.Length];
        return true;
    }
}

static class DecodedTest
{
    static int failures;

    static void Check(bool cond, string what)
    {
        if (!cond)
        {
            Console.Error.WriteLine("check failed: " + what);
            failures++;
        }
    }

    const int Rate = 16000;

    /// <summary>Records `voice` through the Unity microphone path (a looping clip read by
    /// LipsyncMicReader at 60 frames a second) into a one-take calibration of takeS.</summary>
    static LipsyncMicCalibration RecordTake(float[] voice, double takeS)
    {
        var cal = new LipsyncMicCalibration(new[] { "Read the sentence on the screen aloud" }, takeS, Rate);
        using (var session = new LipsyncSession(new LipsyncConfig { SampleRate = Rate, Mode = "audio_only" }))
        {
            var reader = new LipsyncMicReader(session) { Recorder = cal };
            var mic = new LoopingMic(voice, Rate);
            var w = new float[session.ChannelCount];
            double wall = 1.0;
            reader.Start(mic, wall);
            cal.Begin();
            for (int frame = 0; frame < 100000 && !cal.IsComplete; frame++)
            {
                wall += 1.0 / 60.0;
                mic.Record(Rate / 60);
                reader.Tick(wall, mic.Position, w);
            }
        }
        return cal;
    }

    /// <summary>Decodes `voice` through `s` as tests/c/decoded.c does (160-frame blocks, the
    /// decoder's whole 50 ms steps waited for, a flush), then samples every 10 ms.</summary>
    static float[] DecodeAndSample(LipsyncSession s, float[] voice)
    {
        const int step = Rate / 20;
        for (int pushed = 0; pushed < voice.Length;)
        {
            int n = Math.Min(160, voice.Length - pushed);
            var block = new float[n];
            Array.Copy(voice, pushed, block, 0, n);
            s.PushAudio(block, 0, n, 1);
            pushed += n;
            s.Update();
            double want = pushed >= step ? (double)(pushed - step + 1) / Rate : 0.0;
            for (int spin = 0; s.DecodedS < want - 1e-9 && spin < 60000; spin++) Thread.Sleep(1);
        }
        s.FlushAudio();
        int frames = (int)(voice.Length / (double)Rate * 100.0);
        var w = new float[s.ChannelCount];
        var all = new float[frames * w.Length];
        for (int k = 0; k < frames; k++)
        {
            s.Sample(k * 0.01, w);
            Array.Copy(w, 0, all, k * w.Length, w.Length);
        }
        return all;
    }

    static double LargestDifference(float[] a, float[] b)
    {
        if (a == null || b == null || a.Length != b.Length) return 1e9;
        double worst = 0;
        for (int i = 0; i < a.Length; i++) worst = Math.Max(worst, Math.Abs(a[i] - b[i]));
        return worst;
    }

    static float[] Decoded(string config, float[] voice, string calibration, out string problem)
    {
        string reason;
        LipsyncSession s = LipsyncMicRecogniser.TryCreate(config, null, calibration, out reason, out problem);
        Check(s != null, "a recogniser session (" + reason + ")");
        if (s == null) return null;
        try { return DecodeAndSample(s, voice); }
        finally { s.Dispose(); }
    }

    static void VoiceCalibration(bool with, string config, float[] voice)
    {
        LipsyncMicCalibration cal = RecordTake(voice, voice.Length / (double)Rate);
        Check(cal.IsComplete, "the take is recorded");
        // The take is the voice fed, sample for sample (mono: nothing mixed).
        float[] recorded = cal.Takes()[0].Samples;
        bool fed = recorded.Length == voice.Length;
        for (int i = 0; fed && i < recorded.Length; i++) fed = recorded[i] == voice[i];
        Check(fed, "the take is the voice fed (" + recorded.Length + " of " + voice.Length + " samples)");
        string reason;
        LipsyncStatus status;
        string mean = cal.TryMeasureRecogniserStart(null, out reason, out status);
        LipsyncMicCalibration second = RecordTake(voice, 1.0);
        string shortReason;
        LipsyncStatus shortStatus;
        string shortMean = second.TryMeasureRecogniserStart(null, out shortReason, out shortStatus);
        string notYetReason;
        LipsyncStatus notYetStatus;
        var pending = new LipsyncMicCalibration(new[] { "read" }, 5.0, Rate);
        Check(pending.TryMeasureRecogniserStart(null, out notYetReason, out notYetStatus) == null && notYetReason.Contains("take") &&
            notYetStatus == LipsyncStatus.InvalidArgument, "no take yet: null, a reason, and a retry can help: " + notYetStatus + " " + notYetReason);
        if (!with)
        {
            Check(mean == null && reason != null && reason.Contains("pocketsphinx"), "without the feature no start: " + reason);
            Check(status == LipsyncStatus.InvalidConfig, "without the feature a retry cannot help: " + status);
            string problem;
            LipsyncSession none = LipsyncMicRecogniser.TryCreate(config, null, "{\"start\": [1]}", out reason, out problem);
            Check(none == null && reason != null && reason.Contains("pocketsphinx") && problem == null,
                "without the feature no recogniser, and the reason names it: " + reason);
            Console.WriteLine("voice calibration: " + reason);
            return;
        }
        Check(mean != null && mean.Contains("\"start\"") && mean.Contains("\"prior_frames\":500"), "a measured start: " + mean + " (" + reason + ")");
        Check(status == LipsyncStatus.Ok, "measured: " + status);
        Check(shortMean == null && shortReason != null && shortReason.Contains("s of speech") && shortReason.Contains("at least 3.00 s"),
            "a second of speech is refused with the figures: " + shortReason);
        Check(shortStatus == LipsyncStatus.InvalidArgument, "too little speech: a retry can help: " + shortStatus);
        string missingReason;
        LipsyncStatus missingStatus;
        Check(cal.TryMeasureRecogniserStart("/nonexistent/lipsync-model", out missingReason, out missingStatus) == null &&
            missingStatus == LipsyncStatus.InvalidConfig, "no model: a retry cannot help: " + missingStatus + " " + missingReason);
        string p1, p2, p3, p4, p5;
        float[] plain = Decoded(config, voice, null, out p1);
        float[] plain2 = Decoded(config, voice, "", out p2);
        float[] mine = Decoded(config, voice, mean, out p3);
        float[] far = Decoded(config, voice, "{\"start\": [75, -18, -5, -3, -3, -6, -1, -7, -8, -3, -3, -2, -3], \"prior_frames\": 500}", out p4);
        float[] damaged = Decoded(config, voice, "{\"start\": [1, 2], \"prior_frames\": 500}", out p5);
        Check(p1 == null && p2 == null && p3 == null && p4 == null, "the starts given are used");
        Check(p5 != null && p5.Contains("cepstral_mean"), "a damaged start is dropped with the reason: " + p5);
        double same = LargestDifference(plain, plain2), moved = LargestDifference(plain, far), dropped = LargestDifference(plain, damaged);
        Check(same < 1e-6, "the default start twice decodes alike (" + same + ")");
        Check(moved > 0.1, "a far start decodes differently (" + moved + ")");
        Check(dropped < 1e-6, "a damaged start decodes as the default (" + dropped + ")");
        Console.WriteLine("voice calibration: default twice " + same + ", far start " + moved + ", measured start " +
            LargestDifference(plain, mine) + " from the default; short take: " + shortReason + "; damaged: " + p5);
    }

    static int Main(string[] args)
    {
        bool with = args.Length > 0 && args[0] == "with";
        byte[] raw = File.ReadAllBytes(Path.Combine(args[1], "voice.f32"));
        var speech = new float[raw.Length / 4];
        Buffer.BlockCopy(raw, 0, speech, 0, speech.Length * 4);
        const string config = "{\"sample_rate\": 16000, \"rig\": \"paper\"}";
        string reason;
        LipsyncSession missing = LipsyncSession.TryRecogniser(config, "/nonexistent/model", out reason);
        Check(missing == null, "a missing model gives null");
        Check(!string.IsNullOrEmpty(reason), "a missing model gives a reason");
        LipsyncSession s = LipsyncSession.TryRecogniser(config, null, out reason);
        if (with)
        {
            Check(s != null, "the default model gives a session (" + reason + ")");
            if (s != null)
            {
                Check(Math.Abs(s.OutputDelayS - 0.2) < 1e-12, "the declared delay is 200 ms: " + s.OutputDelayS);
                var silence = new float[1600];
                for (int i = 0; i < 10; i++) Check(s.TryPushAudio(silence, 0, silence.Length, 1) == LipsyncStatus.Ok, "push");
                var w = new float[s.ChannelCount];
                s.Sample(0.5, w);
                s.Dispose();
            }
        }
        else
        {
            Check(s == null, "without the feature there is no recogniser");
            Check(reason != null && reason.Contains("pocketsphinx"), "the reason names the feature: " + reason);
        }
        // Calibration to a player's voice: a measured start round-trips into a session; a bad
        // value and silence are refused with the reason.
        string mean = LipsyncSession.TryMeasureCepstralMean(speech, Rate, null, out reason);
        if (with)
        {
            Check(mean != null && mean.Contains("\"start\"") && mean.Contains("\"prior_frames\""), "a measured start: " + mean + " (" + reason + ")");
            LipsyncSession calibrated = LipsyncSession.TryRecogniser(config, null, mean, out reason);
            Check(calibrated != null, "the measured start gives a session (" + reason + ")");
            if (calibrated != null) calibrated.Dispose();
            LipsyncSession refused = LipsyncSession.TryRecogniser(config, null, "\"fixed\"", out reason);
            Check(refused == null && reason != null && reason.Contains("cepstral_mean"), "a bad cepstral_mean gives null and a reason: " + reason);
            string none = LipsyncSession.TryMeasureCepstralMean(new float[16000], 16000, null, out reason);
            Check(none == null && reason != null && reason.Contains("no speech"), "silence gives null and a reason: " + reason);
        }
        else
        {
            Check(mean == null && reason != null && reason.Contains("pocketsphinx"), "without the feature no start, and the reason names it: " + reason);
        }
        VoiceCalibration(with, config, speech);
        LipsyncSession bad = LipsyncSession.TryRecogniser("{\"sample_rate\": 1}", null, out reason);
        Check(bad == null && !string.IsNullOrEmpty(reason), "a bad config gives null and a reason");
        Console.WriteLine(failures == 0 ? "decoded: ok" : "decoded: FAILED");
        return failures == 0 ? 0 : 1;
    }
}
