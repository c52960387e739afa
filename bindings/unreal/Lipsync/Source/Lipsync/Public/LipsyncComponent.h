// ULipsyncComponent: makes a skeletal mesh talk. Owns a lipsync session, takes the voice audio
// from a submix (or a capture callback through PushAudio) and phoneme events (Blueprint or C++),
// and each tick writes the session's weights to morph targets with SetMorphTarget.
//
// Threads: PushAudio / the submix listener run on the audio thread and only reach the session
// through FLipsyncAudioSink (wait-free, no allocation). Everything else, Blueprint calls
// included, is the game thread. Times are seconds on the component's audio clock: audio fed
// since BeginPlay (GetAudioClockSeconds), continuous across SetVoiceProfile.
#pragma once

#include "Components/ActorComponent.h"
#include "CoreMinimal.h"
#include "Engine/EngineTypes.h"
#include "LipsyncTypes.h"
#include "Templates/SharedPointer.h"
#include "Templates/UniquePtr.h"

// The complete type, so the generated code can destroy the TUniquePtr<lipsync::Session>.
THIRD_PARTY_INCLUDES_START
#include "lipsync.hpp"
THIRD_PARTY_INCLUDES_END

#include "LipsyncComponent.generated.h"

class FLipsyncAudioSink;
class USkeletalMeshComponent;
class USoundSubmix;

UCLASS(ClassGroup = (Animation), meta = (BlueprintSpawnableComponent))
class LIPSYNC_API ULipsyncComponent : public UActorComponent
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

	/** Session channel -> morph target. Empty: filled from Character (ResetMorphMap).
	 *  Channels without an entry drive the morph of the same name. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync")
	TMap<FName, FName> MorphMap;

	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync", meta = (ClampMin = "0.0", ClampMax = "2.0"))
	float Intensity = 1.0f;

	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	ELipsyncVoice Voice = ELipsyncVoice::Auto;

	/** auto, arpabet, sampa or ipa. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	FString Alphabet = TEXT("auto");

	/** Extra session config keys, spliced in, e.g. "weights": {"w_max": 0.9}. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Session")
	FString ExtraConfigJson;

	/** The submix carrying this character's voice (route its sounds there). None: no listener;
	 *  feed audio with PushAudio from a capture callback instead. */
	UPROPERTY(EditAnywhere, BlueprintReadOnly, Category = "Lipsync|Audio")
	TObjectPtr<USoundSubmix> VoiceSubmix;

	/** How far the submix runs ahead of the speakers (mixer buffers in flight). */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Audio", meta = (ClampMin = "0.0"))
	float OutputLatencySeconds = 0.04f;

	/** Added to the sampling time: positive shows the mouth later. */
	UPROPERTY(EditAnywhere, BlueprintReadWrite, Category = "Lipsync|Audio")
	float SyncOffsetSeconds = 0.0f;

	/** Schedules one phoneme (ARPAbet, SAMPA or IPA) on the audio clock. False if refused. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	bool PushPhoneme(const FString& Symbol, double StartSeconds, double EndSeconds);

	/** Schedules an aligner TSV (start_s, end_s, phoneme per line), offset by OffsetSeconds
	 *  (usually GetAudioClockSeconds() when its audio starts). Returns the phonemes queued. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	int32 PushAlignmentTsv(const FString& Tsv, double OffsetSeconds);

	/** Barge-in: cancels every phoneme after Seconds; the mouth relaxes smoothly. */
	UFUNCTION(BlueprintCallable, Category = "Lipsync")
	void ClearAfter(double Seconds);

	/** The C ABI has no voice setter, so this re-creates the session on the game thread (the
	 *  audio thread is detached first), keeps the audio clock and re-schedules the phonemes
	 *  pushed here that have not ended. Analysis statistics restart: call it between lines. */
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

	UFUNCTION(BlueprintPure, Category = "Lipsync")
	static TMap<FName, FName> GetCharacterMorphMap(ELipsyncCharacter InCharacter);

	/** C++, from one audio thread (e.g. an Audio::FAudioCapture callback): interleaved float
	 *  audio at the mixer's sample rate. Wait-free; never touches UObjects. Stop the callback
	 *  before EndPlay (the sink it reaches is released there). */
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

	TUniquePtr<lipsync::Session> Session;
	TSharedPtr<FLipsyncAudioSink, ESPMode::ThreadSafe> Sink;
	TWeakObjectPtr<USkeletalMeshComponent> Mesh;
	int32 SampleRate = 48000;
	double ClockOffsetSeconds = 0.0;  // the audio clock at the current session's start
	TArray<float> Weights;
	TArray<int32> ChannelToMorph;     // per channel: index into MorphNames, or INDEX_NONE
	TArray<FName> MorphNames;
	TArray<float> MorphSums;
	TArray<FScheduled> Scheduled;     // pushed here and not ended: re-pushed on a new session
	bool bWarned = false;
};
