// ULipsyncComponent: makes a skeletal mesh talk. A thin shell over lipsync::TapPlayer
// (include/lipsync_playback.hpp: the timing logic, compiled and tested outside the engine by
// tests/cpp/playback.cpp): it taps the voice audio, hands phonemes over, and each frame, before
// the mesh animates, writes the weights as morph targets and as curves. The curves reach an
// Animation Blueprint through the engine's Curve Source node: the component is an
// ICurveSourceInterface (binding name CurveSourceBindingName), so a MetaHuman face, whose
// RigLogic ignores morph targets set from outside, gets them as animation curves.
//
// Threads: the audio listeners and PushAudio run on the audio thread and only reach the player
// through FLipsyncAudioSink (wait-free, no allocation). Everything else, Blueprint calls
// included, is the game thread. Times given to PushPhoneme are seconds on the component's audio
// clock (GetAudioClockSeconds: audio tapped since BeginPlay); PlayLine takes them from the line's
// start and stamps them on the sound's first buffer.
#pragma once

#include "Animation/CurveSourceInterface.h"
#include "Components/ActorComponent.h"
#include "CoreMinimal.h"
#include "Engine/EngineTypes.h"
#include "HAL/CriticalSection.h"
#include "LipsyncTypes.h"
#include "Templates/SharedPointer.h"
#include "Templates/UniquePtr.h"

// The complete types, so the generated code can destroy the TUniquePtrs.
THIRD_PARTY_INCLUDES_START
#include "lipsync_microphone.hpp"
#include "lipsync_playback.hpp"
THIRD_PARTY_INCLUDES_END

#include "LipsyncComponent.generated.h"

class FLipsyncAudioSink;
class UAudioComponent;
class USkeletalMeshComponent;
class USoundBase;
class USoundSubmix;

UCLASS(ClassGroup = (Animation), meta = (BlueprintSpawnableComponent))
class LIPSYNC_API ULipsyncComponent : public UActorComponent, public ICurveSourceInterface
{
	GENERATED_BODY()

public:
	ULipsyncComponent();
	virtual ~ULipsyncComponent() override;

	/** Selects the core rig and the default morph names. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync")
	ELipsyncCharacter Character = ELipsyncCharacter::ARKit;

	/** The face mesh; empty: the owner's first SkeletalMeshComponent. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync", meta = (UseComponentPicker, AllowedClasses = "/Script/Engine.SkeletalMeshComponent"))
	FComponentReference TargetMesh;

	/** Session channel -> morph target (or curve). Empty: filled from Character (ResetMorphMap).
	 *  Only the channels listed are written; every other morph and curve stays the animator's. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync")
	TMap<FName, FName> MorphMap;

	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync", meta = (ClampMin = "0.0", ClampMax = "2.0"))
	float Intensity = 1.0f;

	/** Write the weights with SetMorphTarget. Off for MetaHumans: add a Curve Source node to the
	 *  face's Animation Blueprint with Source Binding = CurveSourceBindingName instead. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync")
	bool bApplyMorphTargets = true;

	/** The name an Animation Blueprint's Curve Source node binds to (its Source Binding). */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Animation")
	FName CurveSourceBindingName = FName(TEXT("Lipsync"));

	/** This frame's weights by morph/curve name (MorphMap's values), 0-1. */
	UPROPERTY(VisibleInstanceOnly, BlueprintReadOnly, Transient, Category = "Lipsync")
	TMap<FName, float> CurveWeights;

	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	ELipsyncVoice Voice = ELipsyncVoice::Auto;

	/** auto, arpabet, sampa or ipa. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	FString Alphabet = TEXT("auto");

	/** Phonemes (PlayLine, PushPhoneme) or AudioOnly (a microphone: no phonemes). */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	ELipsyncMode Mode = ELipsyncMode::Phonemes;

	/** AudioOnly: a player's calibrated profiles (ULipsyncMicrophoneComponent::FinishCalibration);
	 *  empty: the built-in ones. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	FString AudioOnlyProfilesJson;

	/** Extra session config keys, spliced in, e.g. "weights": {"w_max": 0.9}. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	FString ExtraConfigJson;

	/** Where the voice is heard: the character's own audio component (default), a submix, or
	 *  PushAudio. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Audio")
	ELipsyncCapture Capture = ELipsyncCapture::AudioComponent;

	/** Capture = AudioComponent: the component that plays the voice; empty: the owner's first
	 *  UAudioComponent. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Audio", meta = (UseComponentPicker, AllowedClasses = "/Script/Engine.AudioComponent"))
	FComponentReference VoiceAudio;

	/** Capture = Submix: the submix carrying this character's voice. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Audio")
	TObjectPtr<USoundSubmix> VoiceSubmix;

	/** Seconds from the end of a tapped buffer to the speaker: (the mixer's queued buffers + 1)
	 *  x callback frames / sample rate; 0.064 is 1024 frames x 3 at 48 kHz. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Audio", meta = (ClampMin = "0.0"))
	float OutputLatencySeconds = 0.064f;

	/** Added to the sampling time: positive shows the mouth later. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Audio")
	float SyncOffsetSeconds = 0.0f;

	/** Plays a line on VoiceAudio with its aligner TSV (start_s, end_s, phoneme per line, times
	 *  from the sound's start), from StartTime seconds in. The phonemes are stamped on the
	 *  sound's first buffer, so a late start stays in sync. Capture = AudioComponent. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	bool PlayLine(USoundBase* Sound, const FString& AlignmentTsv, float StartTime = 0.0f);

	/** Moves the current line to Seconds (restarts VoiceAudio there). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void SeekLine(float Seconds);

	/** Stops the line (barge-in): the rest is cancelled and the mouth relaxes. Pausing needs
	 *  nothing here: UAudioComponent::SetPaused stops the tap and the mouth holds. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void StopLine();

	/** Schedules one phoneme (ARPAbet, SAMPA or IPA) on the audio clock. False if refused. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	bool PushPhoneme(const FString& Symbol, double StartSeconds, double EndSeconds);

	/** Schedules an aligner TSV offset by OffsetSeconds on the audio clock (live audio pushed
	 *  with PushAudio or through a submix). Returns the phonemes queued. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	int32 PushAlignmentTsv(const FString& Tsv, double OffsetSeconds);

	/** Barge-in on the audio clock: cancels every phoneme after Seconds. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void ClearAfter(double Seconds);

	/** Re-creates the session with another voice profile (the C ABI has no setter). Call it
	 *  between lines: a line playing now loses its remaining phonemes. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void SetVoiceProfile(ELipsyncVoice NewVoice);

	/** New rig and morph map (re-creates the session like SetVoiceProfile). */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void SetCharacter(ELipsyncCharacter NewCharacter);

	/** Refills MorphMap from the Character table. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void ResetMorphMap();

	UFUNCTION(BlueprintPure, Category = "Lipsync")
	double GetAudioClockSeconds() const;

	/** How far the mouth runs behind the audio by design: the session's output_delay_s (82.5 ms
	 *  in AudioOnly mode, 200 ms with the microphone's recogniser, 0 with phonemes). The mouth is
	 *  sampled at least this far behind. */
	UFUNCTION(BlueprintPure, Category = "Lipsync")
	double GetOutputDelaySeconds() const;

	/** AudioOnly mode with a player's calibrated profiles (empty: the built-in ones); re-creates
	 *  the session like SetVoiceProfile. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void SetAudioOnlyProfiles(const FString& ProfilesJson);

	/** CurveWeights, for Blueprint logic (an Animation Blueprint takes the curves through the
	 *  Curve Source node, see CurveSourceBindingName). */
	UFUNCTION(BlueprintPure, Category = "Lipsync")
	TMap<FName, float> GetCurveWeights() const { return CurveWeights; }

	UFUNCTION(BlueprintPure, Category = "Lipsync")
	static TMap<FName, FName> GetCharacterMorphMap(ELipsyncCharacter InCharacter);

	//~ Begin ICurveSourceInterface (Animation/CurveSourceInterface.h): read by the Curve Source
	//~ anim node, on an animation worker thread; served from a copy taken in TickComponent.
	//~ UE 5.3+: the node writes the curves by name (FCurveUtils::BuildUnsorted); before 5.3 it
	//~ looked each one up on the skeleton (SmartName UIDs) and skipped names not registered there.
	virtual FName GetBindingName_Implementation() const override;
	virtual float GetCurveValue_Implementation(FName CurveName) const override;
	virtual void GetCurves_Implementation(TArray<FNamedCurveValue>& OutCurve) const override;
	//~ End ICurveSourceInterface

	/** C++, game thread (ULipsyncMicrophoneComponent): a microphone at InSampleRate feeds this
	 *  component from now on: Mode becomes AudioOnly, the session takes that rate (the audio
	 *  device's rate no longer applies) and is made by lipsync::create_microphone_session with
	 *  Options: the recogniser's when it is wanted, built in and its model found, else the
	 *  classifier's; the log says which and why (and a refused Options.cepstral_mean, as a
	 *  warning). Re-created if any of these changed (loading the recogniser's model takes
	 *  ~0.2 s). */
	void SetMicrophoneInput(int32 InSampleRate, const lipsync::MicrophoneOptions& Options);

	/** True while the session is the microphone's recogniser (see SetMicrophoneInput). */
	bool IsUsingRecogniser() const { return Session && MicEngine == lipsync::MicrophoneEngine::Recogniser; }

	/** Why the session does not use SetMicrophoneInput's cepstral_mean (the library refused it;
	 *  the recogniser runs with the default start), or empty. Game thread. */
	FString GetMicrophoneCalibrationProblem() const { return MicCalibrationProblem; }

	/** C++, the capture thread: one Audio::FAudioCapture callback. Wait-free; never touches
	 *  UObjects. (ULipsyncMicrophoneComponent calls the sink itself, see GetAudioSink.) */
	void PushCapture(const float* Interleaved, int32 NumFrames, int32 NumChannels, int32 InSampleRate, double StreamTime, bool bOverflow);

	/** C++: the audio-thread half, for a capture callback to hold (it lives as long as any
	 *  holder; once this component's session is gone it drops what it is given). */
	TSharedPtr<FLipsyncAudioSink, ESPMode::ThreadSafe> GetAudioSink() const { return Sink; }

	/** C++, game thread: records calibration takes from PushCapture's audio (nullptr: none). */
	void SetCalibrationRecorder(lipsync::CalibrationRecorder* Recorder);

	/** C++, from one audio thread (Capture = Manual, e.g. an Audio::FAudioCapture callback):
	 *  interleaved float audio at the mixer's sample rate. Wait-free; never touches UObjects.
	 *  Stop the callback before EndPlay (the sink it reaches is released there). */
	void PushAudio(const float* Interleaved, int32 NumFrames, int32 NumChannels, int32 SampleRate);

protected:
	virtual void BeginPlay() override;
	virtual void EndPlay(const EEndPlayReason::Type EndPlayReason) override;
	virtual void TickComponent(float DeltaTime, ELevelTick TickType, FActorComponentTickFunction* ThisTickFunction) override;

private:
	struct FScheduled
	{
		FString Symbol;
		double StartSeconds;
		double EndSeconds;
	};

	void CreateSession();
	void DestroySession();
	void ResolveMorphs();
	bool PushToSession(const FString& Symbol, double StartSeconds, double EndSeconds);
	double SmoothClockSeconds() const;
	UAudioComponent* FindVoiceAudio() const;

	TUniquePtr<lipsync::Session> Session;
	TUniquePtr<lipsync::TapPlayer> Player;
	TUniquePtr<lipsync::CaptureInput> CaptureIn;
	lipsync::CalibrationRecorder* Recorder = nullptr;
	mutable FCriticalSection CurveLock;          // guards CurveSnapshot (game thread vs animation worker)
	TArray<FNamedCurveValue> CurveSnapshot;
	TSharedPtr<FLipsyncAudioSink, ESPMode::ThreadSafe> Sink;
	TWeakObjectPtr<USkeletalMeshComponent> Mesh;
	TWeakObjectPtr<UAudioComponent> Audio;
	int32 SampleRate = 48000;
	bool bMicrophoneRate = false;     // SampleRate is the microphone's, not the audio device's
	bool bMicrophone = false;         // a microphone feeds it: create_microphone_session makes the session
	lipsync::MicrophoneOptions MicOptions;
	lipsync::MicrophoneEngine MicEngine = lipsync::MicrophoneEngine::Classifier;
	FString MicCalibrationProblem;    // the current session's MicrophoneChoice::calibration_problem
	double ClockOffsetSeconds = 0.0;  // the audio clock at the current session's start
	TArray<float> Weights;
	TArray<int32> ChannelToMorph;     // per channel: index into MorphNames, or INDEX_NONE
	TArray<FName> MorphNames;
	TArray<float> MorphSums;
	TArray<FScheduled> Scheduled;     // pushed with PushPhoneme and not ended: re-pushed on a new session
	bool bWarned = false;
};
