// ULipsyncMicrophoneComponent: a player's microphone for a ULipsyncComponent (no phonemes). Its
// session is the phone recogniser's (PocketSphinx's phones into the phoneme-driven model, 200 ms
// behind: human speech) when bUseRecogniser is on, the native library was built with the
// `pocketsphinx` feature and the model directory is found, else the audio-only classifier's
// (82.5 ms); the engine-free lipsync::create_microphone_session (include/lipsync_microphone.hpp,
// tested by tests/cpp/microphone.cpp) chooses, and the Lipsync component logs which it made.
// A thin shell: it asks for the permission on Android
// (UAndroidPermissionFunctionLibrary, android.permission.RECORD_AUDIO), opens the default capture
// device with Audio::FAudioCapture (AudioCaptureCore) and hands every capture callback to
// ULipsyncComponent::PushCapture, where the engine-free lipsync::CaptureInput
// (include/lipsync_playback.hpp, tested by tests/cpp/playback.cpp "capture") keeps the session's
// clock on the device's stream time across dropped buffers and lipsync::TapPlayer samples the
// mouth at least the session's output_delay_s behind the newest audio. The calibration flow
// (BeginCalibration, RecordCalibrationTake, FinishCalibration) records one take per prompted mouth
// shape through lipsync::CalibrationRecorder ("calibration" in the same test). The recogniser's
// calibration (BeginVoiceCalibration, RecordCalibrationTake, FinishVoiceCalibration) records one
// take of the player reading through the same recorder and measures the recogniser's start from
// it with lipsync::measure_voice_calibration on a thread-pool worker (the result comes back on
// the game thread through OnVoiceCalibrationFinished); RecogniserCalibration carries the saved
// start into the session (MicrophoneOptions::cepstral_mean; tests/cpp/microphone.cpp
// "calibrate").
//
// Threads: the capture callback runs on the device's thread and only reaches the component's
// wait-free sink; the voice calibration's measurement runs on a thread-pool worker holding
// copies (the take, its rate, the options), never the component; every UFUNCTION and
// OnVoiceCalibrationFinished is the game thread.
#pragma once

#include "AudioCaptureCore.h"
#include "Components/ActorComponent.h"
#include "CoreMinimal.h"
#include "Engine/EngineTypes.h"
#include "Templates/UniquePtr.h"

THIRD_PARTY_INCLUDES_START
#include "lipsync_microphone.hpp"
#include "lipsync_playback.hpp"
THIRD_PARTY_INCLUDES_END

#include "LipsyncMicrophoneComponent.generated.h"

class ULipsyncComponent;

/** FinishVoiceCalibration's result, on the game thread: bCalibrated with the JSON to save (the
 *  start is applied already), else the Problem and whether a new take can help (bRetryCanHelp:
 *  too little speech was heard, so call BeginVoiceCalibration again; false: no recogniser, the
 *  library built without it, no model, or the take's rate unknown, which another take of the
 *  same kind does not fix). */
DECLARE_DYNAMIC_MULTICAST_DELEGATE_FourParams(FLipsyncVoiceCalibrationFinished, bool, bCalibrated, const FString&, CalibrationJson, const FString&, Problem, bool, bRetryCanHelp);

UCLASS(ClassGroup = (Animation), meta = (BlueprintSpawnableComponent))
class LIPSYNC_API ULipsyncMicrophoneComponent : public UActorComponent
{
	GENERATED_BODY()

public:
	ULipsyncMicrophoneComponent();
	virtual ~ULipsyncMicrophoneComponent() override;

	/** The Lipsync component the voice drives; empty: the owner's first one. Its Mode becomes
	 *  AudioOnly and its session takes the device's sample rate. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Microphone", meta = (UseComponentPicker, AllowedClasses = "/Script/Lipsync.LipsyncComponent"))
	FComponentReference Lipsync;

	/** Start capturing in BeginPlay (after the Android permission is granted). */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Microphone")
	bool bStartOnBeginPlay = true;

	/** Use the phone recogniser when the native library has it and its model is found (else,
	 *  and when off, the audio-only classifier). The recogniser suits human speech; the
	 *  classifier is lighter (about 0.2 % of a core against the recogniser's 2-4 % at 48 kHz) and
	 *  suits synthetic voices. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Microphone")
	bool bUseRecogniser = true;

	/** The recogniser's model directory (holding the acoustic model en-us/). Empty: the
	 *  plugin's Resources/pocketsphinx/en-us (scripts/package.sh puts it there), then the
	 *  project's Content/Lipsync/pocketsphinx/en-us. A relative path is taken from the process's
	 *  base directory. Must be a loose directory on disk (not in a .pak; not on Android, where
	 *  it would have to be extracted from the APK first). */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Microphone")
	FString RecogniserModelDir;

	/** The recogniser's start measured from this player's voice and microphone: the JSON
	 *  FinishVoiceCalibration returned, saved with the player's settings (empty: the default
	 *  start). A value the library refuses (a damaged save) is logged and the recogniser runs
	 *  with the default start (GetRecogniserCalibrationProblem says why). Set it before
	 *  StartCapture, or with SetRecogniserCalibration (a Blueprint's Set goes through it). */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, BlueprintSetter = SetRecogniserCalibration, Category = "Lipsync|Microphone")
	FString RecogniserCalibration;

	/** Frames per capture callback the device is asked for (it may choose another). */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Microphone", meta = (ClampMin = "64"))
	int32 FramesPerCallback = 480;

	/** Asks for the permission if needed, opens the default device and starts it. False if the
	 *  device could not be opened (on Android: true while the permission request is pending). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Microphone")
	bool StartCapture();

	UFUNCTION(BlueprintCallable, Category = "Lipsync|Microphone")
	void StopCapture();

	UFUNCTION(BlueprintPure, Category = "Lipsync|Microphone")
	bool IsCapturing() const;

	/** True while the Lipsync component's session is the recogniser's (false: the classifier's,
	 *  or capture has not started). */
	UFUNCTION(BlueprintPure, Category = "Lipsync|Microphone")
	bool IsUsingRecogniser() const;

	/** The recogniser model directory StartCapture uses: RecogniserModelDir, or the first default
	 *  that exists (empty when none does). */
	UFUNCTION(BlueprintPure, Category = "Lipsync|Microphone")
	FString GetRecogniserModelDir() const;

	/** Sets RecogniserCalibration (empty: the default start) and, while capturing, re-creates
	 *  the recogniser's session with it (loads the model, ~0.2 s on the game thread). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Microphone")
	void SetRecogniserCalibration(const FString& CalibrationJson);

	/** Why RecogniserCalibration was not used by the running session (the library refused it;
	 *  the recogniser runs with the default start), or empty. */
	UFUNCTION(BlueprintPure, Category = "Lipsync|Microphone")
	FString GetRecogniserCalibrationProblem() const;

	/** Starts the recogniser's calibration: one take of TakeSeconds of the player reading aloud
	 *  (Prompt: the text to show, e.g. a few sentences to read; at least 3 s of speech are
	 *  needed and about 55 % of a reading's time counts, so give 8 s). Call RecordCalibrationTake when the player starts, then
	 *  FinishVoiceCalibration once IsCalibrationComplete. Needs capture running. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Calibration")
	void BeginVoiceCalibration(const FString& Prompt, float TakeSeconds = 8.0f);

	/** Starts measuring the recogniser's start from the take on a thread-pool worker (it loads
	 *  the model and decodes: ~0.2 s for 8 s of take, off the game thread) and returns at once;
	 *  OnVoiceCalibrationFinished brings the result to the game thread. On success it sets
	 *  RecogniserCalibration (SetRecogniserCalibration), which while capturing re-creates the
	 *  recogniser's session with the start: that still loads the model on the game thread
	 *  (~0.2 s), so keep the calibration screen up until the event. On failure the Problem (for
	 *  too little speech: how much was heard and how much is needed) and bRetryCanHelp (true:
	 *  too little speech, call BeginVoiceCalibration again for a new take). False, with the
	 *  reason in OutProblem and no event, before the take is in, while a measurement is running,
	 *  or when the take's rate is unknown (it was not recorded while capturing). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Calibration")
	bool FinishVoiceCalibration(FString& OutProblem);

	/** FinishVoiceCalibration's result, on the game thread (see FLipsyncVoiceCalibrationFinished). */
	UPROPERTY(BlueprintAssignable, Category = "Lipsync|Calibration")
	FLipsyncVoiceCalibrationFinished OnVoiceCalibrationFinished;

	/** True from FinishVoiceCalibration's start until OnVoiceCalibrationFinished. */
	UFUNCTION(BlueprintPure, Category = "Lipsync|Calibration")
	bool IsMeasuringVoiceCalibration() const;

	/** Starts the calibration flow: one take of TakeSeconds per mouth shape in Visemes (e.g.
	 *  AAA IEE UUU MMM; see lipsync_calibration_take). Show GetCalibrationPrompt, then call
	 *  RecordCalibrationTake while the player holds it. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Calibration")
	void BeginCalibration(const TArray<FString>& Visemes, float TakeSeconds = 1.5f);

	/** Records the prompted take from now on (it stops by itself when full), noting the
	 *  device's rate the take is fed at. Needs capture running (else nothing is recorded). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Calibration")
	void RecordCalibrationTake();

	/** The shape to show the player; empty when every take is in. */
	UFUNCTION(BlueprintPure, Category = "Lipsync|Calibration")
	FString GetCalibrationPrompt() const;

	UFUNCTION(BlueprintPure, Category = "Lipsync|Calibration")
	bool IsRecordingCalibrationTake() const;

	UFUNCTION(BlueprintPure, Category = "Lipsync|Calibration")
	bool IsCalibrationComplete() const;

	/** Calibrates from the takes (tens of milliseconds, on the game thread: call it behind a
	 *  loading screen), applies the profiles to the Lipsync component and returns their JSON in
	 *  OutProfilesJson (save it for the player's next session). False before every take is in,
	 *  when a take holds no speech, or when the takes were recorded at two sample rates (the
	 *  capture device changed between them: record them again); the log says which. The profiles are the classifier's: a recogniser session
	 *  keeps running unchanged, holding them for when the classifier runs (turn bUseRecogniser
	 *  off to use them). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync|Calibration")
	bool FinishCalibration(FString& OutProfilesJson);

protected:
	virtual void BeginPlay() override;
	virtual void EndPlay(const EEndPlayReason::Type EndPlayReason) override;

private:
	bool OpenAndStart();
	/** The microphone's engine options from the properties (resolves the model directory). */
	lipsync::MicrophoneOptions MakeMicrophoneOptions() const;
	void OnPermissionsGranted(const TArray<FString>& Permissions, const TArray<bool>& GrantResults);
	ULipsyncComponent* FindLipsync() const;
	/** FinishVoiceCalibration's worker result, back on the game thread. */
	void OnVoiceCalibrationMeasured(int32 Status, const FString& CalibrationJson, const FString& Problem);

	Audio::FAudioCapture Capture;
	TWeakObjectPtr<ULipsyncComponent> Target;
	TUniquePtr<lipsync::CalibrationRecorder> Recorder;
	bool bVoiceCalibration = false;   // Recorder holds the recogniser's take, not mouth shapes
	bool bMeasuringVoice = false;     // FinishVoiceCalibration's worker has not reported yet
	bool bWanted = false;
};
