#include "LipsyncComponent.h"

#include "Animation/MorphTarget.h"
#include "AudioDevice.h"
#include "Components/AudioComponent.h"
#include "Components/SkeletalMeshComponent.h"
#include "Engine/SkeletalMesh.h"
#include "Engine/World.h"
#include "GameFramework/Actor.h"
#include "HAL/PlatformTime.h"
#include "LipsyncAudioSink.h"
#include "Misc/ScopeLock.h"
#include "LipsyncCharacterTables.h"
#include "Sound/SoundBase.h"
#include "Sound/SoundSubmix.h"

#include <string>
#include <vector>

DEFINE_LOG_CATEGORY_STATIC(LogLipsync, Log, All);

namespace
{
const TCHAR* VoiceName(ELipsyncVoice Voice)
{
	switch (Voice)
	{
	case ELipsyncVoice::Male: return TEXT("male");
	case ELipsyncVoice::Female: return TEXT("female");
	case ELipsyncVoice::Child: return TEXT("child");
	default: return TEXT("auto");
	}
}

// Aligner TSV/CSV lines through the engine-free reader (lipsync::parse_alignment_tsv, tested by
// tests/cpp/playback.cpp "tsv"): comments, a header and malformed lines are skipped.
std::vector<lipsync::LinePhoneme> ParseTsv(const FString& Tsv)
{
	const FTCHARToUTF8 Utf8(*Tsv);
	return lipsync::parse_alignment_tsv(std::string_view(Utf8.Get(), Utf8.Length()));
}

// The morph called Wanted, or one whose name ends in it after '.', '_' or '__' (exporter prefixes).
FName ResolveMorph(const USkeletalMesh* Asset, FName Wanted)
{
	if (Asset == nullptr || Asset->FindMorphTarget(Wanted) != nullptr)
	{
		return Wanted;
	}
	const FTCHARToUTF8 WantedUtf8(*Wanted.ToString());
	for (const UMorphTarget* Morph : Asset->GetMorphTargets())
	{
		if (Morph == nullptr)
		{
			continue;
		}
		const FTCHARToUTF8 Name(*Morph->GetName());
		if (lipsync::characters::shape_name_matches(std::string_view(Name.Get(), Name.Length()), std::string_view(WantedUtf8.Get(), WantedUtf8.Length())))
		{
			return Morph->GetFName();
		}
	}
	return Wanted;
}
}  // namespace

ULipsyncComponent::ULipsyncComponent()
{
	PrimaryComponentTick.bCanEverTick = true;
	// Before the mesh animates (BeginPlay makes the mesh's tick wait for this one), so the morph
	// targets set here and the curves an Animation Blueprint reads are this frame's. (Ticking in
	// TG_PostUpdateWork landed them one frame late.)
	PrimaryComponentTick.TickGroup = TG_PrePhysics;
	// Made here, not in BeginPlay, so a microphone component may hold it whatever the order.
	Sink = MakeShared<FLipsyncAudioSink, ESPMode::ThreadSafe>();
}

ULipsyncComponent::~ULipsyncComponent() = default;

void ULipsyncComponent::BeginPlay()
{
	Super::BeginPlay();
	Mesh = Cast<USkeletalMeshComponent>(TargetMesh.GetComponent(GetOwner()));
	if (!Mesh.IsValid() && GetOwner())
	{
		Mesh = GetOwner()->FindComponentByClass<USkeletalMeshComponent>();
	}
	if (Mesh.IsValid())
	{
		Mesh->AddTickPrerequisiteComponent(this);  // the mesh animates after this tick
	}
	if (MorphMap.Num() == 0)
	{
		ResetMorphMap();
	}
	if (UWorld* World = GetWorld())
	{
		if (FAudioDeviceHandle Device = World->GetAudioDevice())
		{
			if (!bMicrophoneRate)
			{
				SampleRate = FMath::RoundToInt(Device->GetSampleRate());
			}
			if (Capture == ELipsyncCapture::Submix && VoiceSubmix)
			{
				// The TSharedRef overload: UE 5.4+ (the raw-pointer one is deprecated there).
				Device->RegisterSubmixBufferListener(Sink.ToSharedRef(), *VoiceSubmix);
			}
		}
	}
	if (Capture == ELipsyncCapture::AudioComponent)
	{
		Audio = FindVoiceAudio();
		if (Audio.IsValid())
		{
			// Taps this one source (UAudioComponent::SetSourceBufferListener, UE 5.0+), so no
			// submix per character is needed and other sounds do not move the mouth.
			Audio->SetSourceBufferListener(Sink, false);
		}
		else
		{
			UE_LOG(LogLipsync, Warning, TEXT("%s: no UAudioComponent for Lipsync to hear"), *GetNameSafe(GetOwner()));
		}
	}
	CreateSession();
}

UAudioComponent* ULipsyncComponent::FindVoiceAudio() const
{
	UAudioComponent* Found = Cast<UAudioComponent>(VoiceAudio.GetComponent(GetOwner()));
	if (Found == nullptr && GetOwner())
	{
		Found = GetOwner()->FindComponentByClass<UAudioComponent>();
	}
	return Found;
}

void ULipsyncComponent::EndPlay(const EEndPlayReason::Type EndPlayReason)
{
	if (Audio.IsValid())
	{
		Audio->SetSourceBufferListener(nullptr, false);
	}
	if (Sink.IsValid() && Capture == ELipsyncCapture::Submix && VoiceSubmix)
	{
		if (UWorld* World = GetWorld())
		{
			if (FAudioDeviceHandle Device = World->GetAudioDevice())
			{
				Device->UnregisterSubmixBufferListener(Sink.ToSharedRef(), *VoiceSubmix);
			}
		}
	}
	DestroySession();   // the sink stays (holders may still call it) but has no player now
	Super::EndPlay(EndPlayReason);
}

void ULipsyncComponent::CreateSession()
{
	check(IsInGameThread());
	FString ModeJson = Mode == ELipsyncMode::AudioOnly ? TEXT(", \"mode\": \"audio_only\"") : TEXT("");
	if (Mode == ELipsyncMode::AudioOnly && !AudioOnlyProfilesJson.IsEmpty())
	{
		ModeJson += TEXT(", \"audio_only_profiles\": ") + AudioOnlyProfilesJson;
	}
	const FString Config = FString::Printf(
		TEXT("{\"sample_rate\": %d, \"channels\": 1, \"rig\": %s, \"voice\": \"%s\", \"alphabet\": \"%s\", \"unknown_symbols\": \"rest\"%s%s%s}"),
		SampleRate, *FLipsyncCharacters::RigJson(Character), VoiceName(Voice), *Alphabet, *ModeJson,
		ExtraConfigJson.IsEmpty() ? TEXT("") : TEXT(", "), *ExtraConfigJson);
	TUniquePtr<lipsync::Session> Fresh = MakeUnique<lipsync::Session>();
	const std::string ConfigUtf8(TCHAR_TO_UTF8(*Config));
	MicCalibrationProblem = FString();
	if (bMicrophone)
	{
		// The engine-free choice (tests/cpp/microphone.cpp): the recogniser, or the classifier and why.
		const lipsync::MicrophoneChoice Choice = lipsync::create_microphone_session(ConfigUtf8.c_str(), MicOptions, *Fresh);
		if (!Choice.ok())
		{
			UE_LOG(LogLipsync, Error, TEXT("%s: lipsync session: %s"), *GetNameSafe(GetOwner()), UTF8_TO_TCHAR(lipsync::last_error()));
			return;
		}
		MicEngine = Choice.engine;
		MicCalibrationProblem = UTF8_TO_TCHAR(Choice.calibration_problem.c_str());
		UE_LOG(LogLipsync, Log, TEXT("%s: microphone mouth from the %s, %.3f s behind the audio"), *GetNameSafe(GetOwner()),
			UTF8_TO_TCHAR(Choice.describe().c_str()), Fresh->output_delay_s());
		if (!MicCalibrationProblem.IsEmpty())
		{
			UE_LOG(LogLipsync, Warning, TEXT("%s: the saved voice calibration was refused, the recogniser uses its default start: %s"),
				*GetNameSafe(GetOwner()), *MicCalibrationProblem);
		}
	}
	else if (lipsync::Session::try_create(ConfigUtf8.c_str(), *Fresh) != LIPSYNC_STATUS_OK)
	{
		UE_LOG(LogLipsync, Error, TEXT("%s: lipsync session: %s"), *GetNameSafe(GetOwner()), UTF8_TO_TCHAR(lipsync::last_error()));
		return;
	}
	Session = MoveTemp(Fresh);
	Player = MakeUnique<lipsync::TapPlayer>(*Session);
	Player->set_output_latency_s(OutputLatencySeconds);
	CaptureIn = MakeUnique<lipsync::CaptureInput>(*Player, SampleRate);
	CaptureIn->set_recorder(Recorder);
	Weights.SetNumZeroed(static_cast<int32>(Session->channel_count()));
	ResolveMorphs();
	if (Sink.IsValid())
	{
		Sink->Attach(Player.Get(), CaptureIn.Get(), SampleRate);
	}
	// Re-schedule what has not ended yet, on the new session's clock.
	const double Now = GetAudioClockSeconds();
	Scheduled.RemoveAll([Now](const FScheduled& P) { return P.EndSeconds <= Now; });
	for (const FScheduled& P : Scheduled)
	{
		PushToSession(P.Symbol, FMath::Max(P.StartSeconds, ClockOffsetSeconds), P.EndSeconds);
	}
}

void ULipsyncComponent::DestroySession()
{
	check(IsInGameThread());
	if (Sink.IsValid())
	{
		// After Detach no audio push can be inside the session (freeing it here is safe) and the
		// frame count is final.
		Sink->Detach();
	}
	if (Session)
	{
		ClockOffsetSeconds += Session->audio_clock_s();
	}
	CaptureIn.Reset();
	Player.Reset();
	Session.Reset();
}

void ULipsyncComponent::ResolveMorphs()
{
	MorphNames.Reset();
	ChannelToMorph.Init(INDEX_NONE, Weights.Num());
	const USkeletalMesh* Asset = Mesh.IsValid() ? Mesh->GetSkeletalMeshAsset() : nullptr;
	for (int32 C = 0; C < Weights.Num(); ++C)
	{
		const FName Channel(UTF8_TO_TCHAR(Session->channel_name(static_cast<size_t>(C))));
		const FName* Mapped = MorphMap.Find(Channel);
		if (Mapped == nullptr || Mapped->IsNone())
		{
			continue;  // not in the map: the animator's
		}
		const FName Morph = *Mapped;
		ChannelToMorph[C] = MorphNames.AddUnique(ResolveMorph(Asset, Morph));
	}
	MorphSums.SetNumZeroed(MorphNames.Num());
	CurveWeights.Reset();
	for (const FName& Name : MorphNames)
	{
		CurveWeights.Add(Name, 0.0f);
	}
	FScopeLock Lock(&CurveLock);
	CurveSnapshot.Reset(MorphNames.Num());
	for (const FName& Name : MorphNames)
	{
		FNamedCurveValue Value;
		Value.Name = Name;
		Value.Value = 0.0f;
		CurveSnapshot.Add(Value);
	}
}

double ULipsyncComponent::SmoothClockSeconds() const
{
	// The smooth clock the player interpolates the tap's audio clock with (lipsync::TapPlayer:
	// the audio clock counts tapped frames and moves once per mixer callback; the estimate runs at
	// this clock's rate between callbacks and eases onto each, so it follows the audio device even
	// when its crystal drifts from the CPU's: tests/cpp/playback.cpp "drift"). Not
	// FAudioDevice::GetInterpolatedAudioClock: it restarts from each callback at the time the
	// render thread recorded it, so its frame-to-frame steps carry that thread's wake-up jitter.
	return FPlatformTime::Seconds();
}

void ULipsyncComponent::TickComponent(float DeltaTime, ELevelTick TickType, FActorComponentTickFunction* ThisTickFunction)
{
	Super::TickComponent(DeltaTime, TickType, ThisTickFunction);
	if (!Player)
	{
		return;
	}
	Player->set_output_latency_s(OutputLatencySeconds);
	Player->sync_offset_s = SyncOffsetSeconds;
	const lipsync_status Status = Player->tick(SmoothClockSeconds(), Weights.GetData(), static_cast<size_t>(Weights.Num()));
	if (Status != LIPSYNC_STATUS_OK)
	{
		if (!bWarned)
		{
			UE_LOG(LogLipsync, Warning, TEXT("lipsync sample: %s"), UTF8_TO_TCHAR(lipsync::last_error()));
			bWarned = true;
		}
		return;
	}
	FMemory::Memzero(MorphSums.GetData(), MorphSums.Num() * sizeof(float));
	for (int32 C = 0; C < Weights.Num(); ++C)
	{
		if (ChannelToMorph[C] != INDEX_NONE)
		{
			MorphSums[ChannelToMorph[C]] += Weights[C];
		}
	}
	USkeletalMeshComponent* Target = Mesh.Get();
	FScopeLock Lock(&CurveLock);   // the Curve Source node may read on an animation worker
	for (int32 M = 0; M < MorphNames.Num(); ++M)
	{
		const float W = FMath::Clamp(MorphSums[M] * Intensity, 0.0f, 1.0f);
		CurveWeights.FindOrAdd(MorphNames[M]) = W;
		CurveSnapshot[M].Value = W;
		if (bApplyMorphTargets && Target != nullptr)
		{
			Target->SetMorphTarget(MorphNames[M], W);
		}
	}
}

FName ULipsyncComponent::GetBindingName_Implementation() const
{
	return CurveSourceBindingName;
}

float ULipsyncComponent::GetCurveValue_Implementation(FName CurveName) const
{
	FScopeLock Lock(&CurveLock);
	for (const FNamedCurveValue& Value : CurveSnapshot)
	{
		if (Value.Name == CurveName)
		{
			return Value.Value;
		}
	}
	return 0.0f;
}

void ULipsyncComponent::GetCurves_Implementation(TArray<FNamedCurveValue>& OutCurve) const
{
	FScopeLock Lock(&CurveLock);
	OutCurve.Append(CurveSnapshot);
}

bool ULipsyncComponent::PlayLine(USoundBase* Sound, const FString& AlignmentTsv, float StartTime)
{
	check(IsInGameThread());
	if (!Player || !Audio.IsValid() || Sound == nullptr)
	{
		return false;
	}
	const std::vector<lipsync::LinePhoneme> Line = ParseTsv(AlignmentTsv);
	Player->play(Line.data(), Line.size(), StartTime);
	Audio->SetSound(Sound);
	Audio->Play(StartTime);
	return true;
}

void ULipsyncComponent::SeekLine(float Seconds)
{
	check(IsInGameThread());
	if (Player && Audio.IsValid())
	{
		Player->seek(Seconds);
		Audio->Play(Seconds);
	}
}

void ULipsyncComponent::StopLine()
{
	check(IsInGameThread());
	if (Audio.IsValid())
	{
		Audio->Stop();
	}
	if (Player)
	{
		Player->stop(SmoothClockSeconds());
	}
}

bool ULipsyncComponent::PushToSession(const FString& Symbol, double StartSeconds, double EndSeconds)
{
	if (!Session)
	{
		return false;
	}
	// FTCHARToUTF8 converts into an inline buffer; try_push_phoneme NUL-terminates a copy.
	const FTCHARToUTF8 Utf8(*Symbol);
	const lipsync_status Status = Session->try_push_phoneme(std::string_view(Utf8.Get(), Utf8.Length()),
		StartSeconds - ClockOffsetSeconds, EndSeconds - ClockOffsetSeconds);
	if (Status != LIPSYNC_STATUS_OK)
	{
		UE_LOG(LogLipsync, Warning, TEXT("phoneme '%s' [%f, %f): %s"), *Symbol, StartSeconds, EndSeconds, UTF8_TO_TCHAR(lipsync::last_error()));
	}
	return Status == LIPSYNC_STATUS_OK;
}

bool ULipsyncComponent::PushPhoneme(const FString& Symbol, double StartSeconds, double EndSeconds)
{
	check(IsInGameThread());
	const bool bOk = PushToSession(Symbol, StartSeconds, EndSeconds);
	if (bOk)
	{
		Scheduled.Add({Symbol, StartSeconds, EndSeconds});
	}
	return bOk;
}

int32 ULipsyncComponent::PushAlignmentTsv(const FString& Tsv, double OffsetSeconds)
{
	int32 Queued = 0;
	for (const lipsync::LinePhoneme& P : ParseTsv(Tsv))
	{
		Queued += PushPhoneme(UTF8_TO_TCHAR(P.symbol.c_str()), OffsetSeconds + P.start_s, OffsetSeconds + P.end_s) ? 1 : 0;
	}
	return Queued;
}

void ULipsyncComponent::ClearAfter(double Seconds)
{
	check(IsInGameThread());
	Scheduled.RemoveAll([Seconds](const FScheduled& P) { return P.StartSeconds >= Seconds; });
	if (Session && Session->try_clear_after(FMath::Max(0.0, Seconds - ClockOffsetSeconds)) != LIPSYNC_STATUS_OK)
	{
		UE_LOG(LogLipsync, Warning, TEXT("clear_after: %s"), UTF8_TO_TCHAR(lipsync::last_error()));
	}
}

void ULipsyncComponent::SetVoiceProfile(ELipsyncVoice NewVoice)
{
	Voice = NewVoice;
	if (HasBegunPlay())
	{
		DestroySession();
		CreateSession();
	}
}

void ULipsyncComponent::SetCharacter(ELipsyncCharacter NewCharacter)
{
	Character = NewCharacter;
	ResetMorphMap();
	if (HasBegunPlay())
	{
		DestroySession();
		CreateSession();
	}
}

void ULipsyncComponent::ResetMorphMap()
{
	MorphMap = FLipsyncCharacters::MorphMap(Character);
	if (Session)
	{
		ResolveMorphs();
	}
}

double ULipsyncComponent::GetAudioClockSeconds() const
{
	return ClockOffsetSeconds + (Session ? Session->audio_clock_s() : 0.0);
}

double ULipsyncComponent::GetOutputDelaySeconds() const
{
	return Session ? Session->output_delay_s() : 0.0;
}

void ULipsyncComponent::SetAudioOnlyProfiles(const FString& ProfilesJson)
{
	Mode = ELipsyncMode::AudioOnly;
	AudioOnlyProfilesJson = ProfilesJson;
	// The profiles are the classifier's: a running recogniser does not use them, and re-creating
	// it would reload its model on the game thread and restart its decoder and audio clock.
	if (HasBegunPlay() && !IsUsingRecogniser())
	{
		DestroySession();
		CreateSession();
	}
}

void ULipsyncComponent::SetMicrophoneInput(int32 InSampleRate, const lipsync::MicrophoneOptions& Options)
{
	check(IsInGameThread());
	const bool bChanged = Mode != ELipsyncMode::AudioOnly || (InSampleRate > 0 && InSampleRate != SampleRate) || !bMicrophone
		|| Options.use_recogniser != MicOptions.use_recogniser || Options.model_found != MicOptions.model_found
		|| Options.model_dir != MicOptions.model_dir || Options.recogniser_delay_s != MicOptions.recogniser_delay_s
		|| Options.cepstral_mean != MicOptions.cepstral_mean;
	Mode = ELipsyncMode::AudioOnly;
	bMicrophone = true;
	MicOptions = Options;
	if (InSampleRate > 0)
	{
		SampleRate = InSampleRate;
		bMicrophoneRate = true;
	}
	if (bChanged && HasBegunPlay())
	{
		DestroySession();
		CreateSession();
	}
}

void ULipsyncComponent::PushCapture(const float* Interleaved, int32 NumFrames, int32 NumChannels, int32 InSampleRate, double StreamTime, bool bOverflow)
{
	if (Sink.IsValid())
	{
		Sink->PushCapture(Interleaved, NumFrames, NumChannels, InSampleRate, StreamTime, bOverflow);
	}
}

void ULipsyncComponent::SetCalibrationRecorder(lipsync::CalibrationRecorder* InRecorder)
{
	check(IsInGameThread());
	Recorder = InRecorder;
	if (CaptureIn)
	{
		CaptureIn->set_recorder(InRecorder);
	}
}

TMap<FName, FName> ULipsyncComponent::GetCharacterMorphMap(ELipsyncCharacter InCharacter)
{
	return FLipsyncCharacters::MorphMap(InCharacter);
}

void ULipsyncComponent::PushAudio(const float* Interleaved, int32 NumFrames, int32 NumChannels, int32 InSampleRate)
{
	if (Sink.IsValid())
	{
		Sink->PushInterleaved(Interleaved, NumFrames, NumChannels, InSampleRate);
	}
}
