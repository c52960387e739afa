// LipsyncSession.TryRecogniser (bindings/unity/Runtime/LipsyncSession.cs) under Mono: the
// microphone components' choice between the recogniser and the classifier.
//
//   mono DecodedTest.exe with|without
//
// without: the library was built without the `pocketsphinx` feature, so TryRecogniser returns
// null with a reason naming the feature (the component then makes an "audio_only" session).
// with: a missing model directory gives null with a reason, the default model (Debian
// pocketsphinx-en-us) gives a session that declares the recogniser's 200 ms delay and samples.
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
        LipsyncSession bad = LipsyncSession.TryRecogniser("{\"sample_rate\": 1}", null, out reason);
        Check(bad == null && !string.IsNullOrEmpty(reason), "a bad config gives null and a reason");
        Console.WriteLine(failures == 0 ? "decoded: ok" : "decoded: FAILED");
        return failures == 0 ? 0 : 1;
    }
}
