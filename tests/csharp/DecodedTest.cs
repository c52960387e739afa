// LipsyncSession.TryRecogniser (bindings/unity/Runtime/LipsyncSession.cs) under Mono: the
// microphone components' choice between the recogniser and the classifier.
//
//   mono DecodedTest.exe with|without
//
// without: the library was built without the `pocketsphinx` feature, so TryRecogniser returns
// null with a reason naming the feature (the component then makes an "audio_only" session).
// with: a missing model directory gives null with a reason, the default model (Debian
// pocketsphinx-en-us) gives a session that declares the recogniser's 200 ms delay and samples.
// with, too: TryMeasureCepstralMean gives a start that TryRecogniser takes back, a bad
// cepstral_mean and silence give null with a reason; without, it gives null naming the feature.
// Both: a bad session configuration gives null and a reason. Prints "decoded: ok" when every check passes.
using System;
using Lipsync;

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

    static int Main(string[] args)
    {
        bool with = args.Length > 0 && args[0] == "with";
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
        var voice = new float[32000];
        for (int i = 0; i < voice.Length; i++) voice[i] = 0.3f * (float)(Math.Sin(i * 0.07) + 0.5 * Math.Sin(i * 0.31));
        string mean = LipsyncSession.TryMeasureCepstralMean(voice, 16000, null, out reason);
        if (with)
        {
            Check(mean != null && mean.Contains("\"start\"") && mean.Contains("\"prior_frames\""), "a measured start: " + mean + " (" + reason + ")");
            LipsyncSession calibrated = LipsyncSession.TryRecogniser(config, null, mean, out reason);
            Check(calibrated != null, "the measured start gives a session (" + reason + ")");
            if (calibrated != null) calibrated.Dispose();
            LipsyncSession refused = LipsyncSession.TryRecogniser(config, null, "\"fixed\"", out reason);
            Check(refused == null && reason != null && reason.Contains("cepstral_mean"), "a bad cepstral_mean gives null and a reason: " + reason);
            string none = LipsyncSession.TryMeasureCepstralMean(new float[16000], 16000, null, out reason);
            Check(none == null && reason != null && reason.Contains("no frame"), "silence gives null and a reason: " + reason);
        }
        else
        {
            Check(mean == null && reason != null && reason.Contains("pocketsphinx"), "without the feature no start, and the reason names it: " + reason);
        }
        LipsyncSession bad = LipsyncSession.TryRecogniser("{\"sample_rate\": 1}", null, out reason);
        Check(bad == null && !string.IsNullOrEmpty(reason), "a bad config gives null and a reason");
        Console.WriteLine(failures == 0 ? "decoded: ok" : "decoded: FAILED");
        return failures == 0 ? 0 : 1;
    }
}
