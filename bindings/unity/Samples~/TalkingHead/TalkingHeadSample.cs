// Makes a character say one line: a clip and its aligner TSV (start_s, end_s, phoneme).
// Put it beside a LipsyncDriver (feed: ClipStreaming) and an AudioSource; assign the meshes on
// the driver, the clip and the TSV here, press Play.
using Lipsync;
using UnityEngine;

[RequireComponent(typeof(LipsyncDriver))]
public sealed class TalkingHeadSample : MonoBehaviour
{
    [SerializeField] AudioClip line;
    [SerializeField] TextAsset phonemes;
    [SerializeField] LipsyncVoice voice = LipsyncVoice.Auto;

    void Start()
    {
        var driver = GetComponent<LipsyncDriver>();
        driver.SetVoice(voice);
        driver.PlayClip(line, phonemes.text);
    }
}
