#include "LipsyncMicrophoneComponent.h"

#include "Async/Async.h"
#include "GameFramework/Actor.h"
#include "Interfaces/IPluginManager.h"
#include "LipsyncAudioSink.h"
#include "LipsyncComponent.h"
#include "Misc/Paths.h"

#include <string>
#include <utility>
#include <vector>

#if PLATFORM_ANDROID
#include "AndroidPermissionCallbackProxy.h"
#include "AndroidPermissionFunctionLibrary.h"
#endif

DEFINE_LOG_CATEGORY_STATIC(LogLipsyncMicrophone, Log, All);

namespace
{
const TCHAR* const RecordAudioPermission = TEXT("android.permission.RECORD_AUDIO");
}

ULipsyncMicrophoneComponent::ULipsyncMicrophoneComponent()
{
	PrimaryComponentTick.bCanEverTick = false;
}

ULipsyncMicrophoneComponent::~ULipsyncMicrophoneComponent() = default;

ULipsyncComponent* ULipsyncMicrophoneComponent::FindLipsync() const
{
	ULipsyncComponent* Found = Cast<ULipsyncComponent>(Lipsync.GetComponent(GetOwner()));
	if (Found == nullptr && GetOwner())
	{
		Found = GetOwner()->FindComponentByClass<ULipsyncComponent>();
	}
	return Found;
}

void ULipsyncMicrophoneComponent::BeginPlay()
{
	Super::BeginPlay();
	Target = FindLipsync();
	if (!Target.IsValid())
	{
		UE_LOG(LogLipsyncMicrophone, Warning, TEXT("%s: no Lipsync component for the microphone to drive"), *GetNameSafe(GetOwner()));
	}
	if (bStartOnBeginPlay)
	{
		StartCapture();
	}
}

void ULipsyncMicrophoneComponent::EndPlay(const EEndPlayReason::Type EndPlayReason)
{
	StopCapture();
	if (Target.IsValid())
	{
		Target->SetCalibrationRecorder(nullptr);
	}
	Recorder.Reset();
	Super::EndPlay(EndPlayReason);
}

bool ULipsyncMicrophoneComponent::StartCapture()
{
	check(IsInGameThread());
	bWanted = true;
#if PLATFORM_ANDROID
	if (!UAndroidPermissionFunctionLibrary::CheckPermission(RecordAudioPermission))
	{
		TArray<FString> Permissions;
		Permissions.Add(RecordAudioPermission);
		// The callback proxy broadcasts on the game thread once the player has answered.
		if (UAndroidPermissionCallbackProxy* Proxy = UAndroidPermissionFunctionLibrary::AcquirePermissions(Permissions))
		{
			Proxy->OnPermissionsGrantedDelegate.AddUObject(this, &ULipsyncMicrophoneComponent::OnPermissionsGranted);
			return true;
		}
		return false;
	}
#endif
	return OpenAndStart();
}

void ULipsyncMicrophoneComponent::OnPermissionsGranted(const TArray<FString>& Permissions, const TArray<bool>& GrantResults)
{
	for (int32 I = 0; I < Permissions.Num() && I < GrantResults.Num(); ++I)
	{
		if (Permissions[I] == RecordAudioPermission && GrantResults[I] && bWanted)
		{
			OpenAndStart();
			return;
		}
	}
	UE_LOG(LogLipsyncMicrophone, Warning, TEXT("%s: microphone permission not granted"), *GetNameSafe(GetOwner()));
}

bool ULipsyncMicrophoneComponent::OpenAndStart()
{
	if (Capture.IsStreamOpen())
	{
		return Capture.IsCapturing() || Capture.StartStream();
	}
	ULipsyncComponent* Lips = Target.Get();
	if (Lips == nullptr)
	{
		return false;
	}
	Audio::FAudioCaptureDeviceParams Params;   // the default device (DeviceIndex INDEX_NONE)
	// The lambda runs on the capture thread: it holds the component's wait-free sink (shared, so
	// it outlives either component; after the Lipsync component's EndPlay it drops the audio),
	// never a UObject. FOnAudioCaptureFunction hands const void* (UE 5.3+: OpenCaptureStream with
	// FOnCaptureFunction's const float* is deprecated since 5.3): float samples, the default format.
	TSharedPtr<FLipsyncAudioSink, ESPMode::ThreadSafe> Sink = Lips->GetAudioSink();
	Audio::FOnAudioCaptureFunction OnCapture = [Sink](const void* InAudio, int32 NumFrames, int32 NumChannels, int32 InSampleRate, double StreamTime, bool bOverflow)
	{
		Sink->PushCapture(static_cast<const float*>(InAudio), NumFrames, NumChannels, InSampleRate, StreamTime, bOverflow);
	};
	if (!Capture.OpenAudioCaptureStream(Params, MoveTemp(OnCapture), static_cast<uint32>(FramesPerCallback)))
	{
		UE_LOG(LogLipsyncMicrophone, Warning, TEXT("%s: no capture device"), *GetNameSafe(GetOwner()));
		return false;
	}
	// The microphone's session at the device's rate, before the first callback can arrive: the
	// recogniser's if it is wanted and its model found, else the classifier's.
	Lips->SetMicrophoneInput(Capture.GetSampleRate(), MakeMicrophoneOptions());
	return Capture.StartStream();
}

lipsync::MicrophoneOptions ULipsyncMicrophoneComponent::MakeMicrophoneOptions() const
{
	lipsync::MicrophoneOptions Options;
	Options.use_recogniser = bUseRecogniser;
	const FString ModelDir = GetRecogniserModelDir();
	Options.model_found = !ModelDir.IsEmpty();
	const FString Named = !ModelDir.IsEmpty() ? ModelDir
		: !RecogniserModelDir.IsEmpty() ? RecogniserModelDir
		: FString(TEXT("the plugin's Resources/pocketsphinx/en-us or Content/Lipsync/pocketsphinx/en-us"));
	Options.model_dir = std::string(TCHAR_TO_UTF8(*Named));
	Options.cepstral_mean = std::string(TCHAR_TO_UTF8(*RecogniserCalibration));
	return Options;
}

void ULipsyncMicrophoneComponent::SetRecogniserCalibration(const FString& CalibrationJson)
{
	check(IsInGameThread());
	RecogniserCalibration = CalibrationJson;
	// SetMicrophoneInput re-creates the session only when an option changed.
	if (Capture.IsStreamOpen() && Target.IsValid())
	{
		Target->SetMicrophoneInput(Capture.GetSampleRate(), MakeMicrophoneOptions());
	}
}

FString ULipsyncMicrophoneComponent::GetRecogniserCalibrationProblem() const
{
	return Target.IsValid() ? Target->GetMicrophoneCalibrationProblem() : FString();
}

void ULipsyncMicrophoneComponent::BeginVoiceCalibration(const FString& Prompt, float TakeSeconds)
{
	TArray<FString> Prompts;
	Prompts.Add(Prompt);
	BeginCalibration(Prompts, TakeSeconds);
	bVoiceCalibration = true;
}

bool ULipsyncMicrophoneComponent::FinishVoiceCalibration(FString& OutProblem)
{
	check(IsInGameThread());
	if (bMeasuringVoice)
	{
		OutProblem = TEXT("the take is being measured: wait for OnVoiceCalibrationFinished");
		return false;
	}
	if (!Recorder || !bVoiceCalibration || !Recorder->complete())
	{
		OutProblem = TEXT("no complete take: call BeginVoiceCalibration, then RecordCalibrationTake, and wait for IsCalibrationComplete");
		return false;
	}
	// The rate the take was fed at (RecordCalibrationTake notes the device's), not the device's
	// now: after StopCapture there is none, and another device may have been opened since.
	const int Rate = Recorder->sample_rate();
	if (Rate <= 0)
	{
		OutProblem = TEXT("the take's sample rate is unknown (it was not recorded while capturing): record it again while capturing");
		return false;
	}
	// The engine-free measurement (tests/cpp/microphone.cpp "calibrate") with the model the
	// session uses, on a worker: it holds copies of the take, its rate and the options (resolved
	// here: the model directory's lookup is the game thread's), never the component, which comes
	// back through the weak pointer on the game thread (gone by then: the result is dropped).
	bMeasuringVoice = true;
	std::vector<float> Take = Recorder->take(0);
	lipsync::MicrophoneOptions Options = MakeMicrophoneOptions();
	TWeakObjectPtr<ULipsyncMicrophoneComponent> Self(this);
	Async(EAsyncExecution::ThreadPool, [Self, Take = std::move(Take), Rate, Options = std::move(Options)]()
	{
		std::string Json;
		std::string Problem;
		const lipsync_status Status = lipsync::measure_voice_calibration(Take.data(), Take.size(), Rate, Options, Json, Problem);
		const FString JsonText = UTF8_TO_TCHAR(Json.c_str());
		const FString ProblemText = UTF8_TO_TCHAR(Problem.c_str());
		AsyncTask(ENamedThreads::GameThread, [Self, Status, JsonText, ProblemText]()
		{
			if (ULipsyncMicrophoneComponent* Component = Self.Get())
			{
				Component->OnVoiceCalibrationMeasured(static_cast<int32>(Status), JsonText, ProblemText);
			}
		});
	});
	return true;
}

void ULipsyncMicrophoneComponent::OnVoiceCalibrationMeasured(int32 Status, const FString& CalibrationJson, const FString& Problem)
{
	check(IsInGameThread());
	bMeasuringVoice = false;
	if (Status != LIPSYNC_STATUS_OK)
	{
		// Too little speech (INVALID_ARGUMENT) is the take's: another can succeed. Anything else
		// (INVALID_CONFIG: the library built without the recogniser, no model) is not.
		const bool bRetryCanHelp = Status == LIPSYNC_STATUS_INVALID_ARGUMENT;
		UE_LOG(LogLipsyncMicrophone, Warning, TEXT("%s: voice calibration: %s"), *GetNameSafe(GetOwner()), *Problem);
		OnVoiceCalibrationFinished.Broadcast(false, FString(), Problem, bRetryCanHelp);
		return;
	}
	if (Target.IsValid())
	{
		Target->SetCalibrationRecorder(nullptr);
	}
	Recorder.Reset();
	bVoiceCalibration = false;
	// Re-creates the recogniser's session with the start while capturing: ~0.2 s on the game
	// thread (the model loads again).
	SetRecogniserCalibration(CalibrationJson);
	OnVoiceCalibrationFinished.Broadcast(true, CalibrationJson, FString(), false);
}

bool ULipsyncMicrophoneComponent::IsMeasuringVoiceCalibration() const
{
	return bMeasuringVoice;
}

void ULipsyncMicrophoneComponent::StopCapture()
{
	bWanted = false;
	if (Capture.IsStreamOpen())
	{
		// Stops the callbacks before the component (and the sink they reach) can go away.
		Capture.StopStream();
		Capture.CloseStream();
	}
}

bool ULipsyncMicrophoneComponent::IsCapturing() const
{
	return Capture.IsCapturing();
}

bool ULipsyncMicrophoneComponent::IsUsingRecogniser() const
{
	return Target.IsValid() && Target->IsUsingRecogniser();
}

FString ULipsyncMicrophoneComponent::GetRecogniserModelDir() const
{
	TArray<FString> Candidates;
	if (!RecogniserModelDir.IsEmpty())
	{
		Candidates.Add(RecogniserModelDir);
	}
	else
	{
		// IPlugin::GetBaseDir (Projects module): the plugin's folder, relative in a packaged game;
		// Lipsync.Build.cs stages Resources/pocketsphinx there as loose (NonUFS) files.
		if (TSharedPtr<IPlugin> Plugin = IPluginManager::Get().FindPlugin(TEXT("Lipsync")))
		{
			Candidates.Add(FPaths::Combine(Plugin->GetBaseDir(), TEXT("Resources/pocketsphinx/en-us")));
		}
		Candidates.Add(FPaths::Combine(FPaths::ProjectContentDir(), TEXT("Lipsync/pocketsphinx/en-us")));
	}
	for (const FString& Dir : Candidates)
	{
		// The library opens the model with the C runtime: give it a full path.
		const FString Full = FPaths::ConvertRelativePathToFull(Dir);
		if (FPaths::DirectoryExists(FPaths::Combine(Full, TEXT("en-us"))))
		{
			return Full;
		}
	}
	return FString();
}

void ULipsyncMicrophoneComponent::BeginCalibration(const TArray<FString>& Visemes, float TakeSeconds)
{
	check(IsInGameThread());
	if (bMeasuringVoice)
	{
		// The measurement's result drops the recorder it finishes: wait for it.
		UE_LOG(LogLipsyncMicrophone, Warning, TEXT("%s: a voice calibration is being measured: begin again after OnVoiceCalibrationFinished"), *GetNameSafe(GetOwner()));
		return;
	}
	std::vector<std::string> Names;
	for (const FString& V : Visemes)
	{
		Names.push_back(std::string(TCHAR_TO_UTF8(*V)));
	}
	// Sizes the takes only: with capture closed the rate is a guess, and the takes are measured
	// at the rate RecordCalibrationTake notes (CalibrationRecorder::calibrate).
	const int32 Rate = Capture.IsStreamOpen() ? Capture.GetSampleRate() : 48000;
	if (Target.IsValid())
	{
		Target->SetCalibrationRecorder(nullptr);   // the old recorder is not used once this returns
	}
	Recorder = MakeUnique<lipsync::CalibrationRecorder>(std::move(Names), TakeSeconds, Rate);
	bVoiceCalibration = false;
	if (Target.IsValid())
	{
		Target->SetCalibrationRecorder(Recorder.Get());
	}
}

void ULipsyncMicrophoneComponent::RecordCalibrationTake()
{
	if (Recorder)
	{
		// The rate the take is fed at, kept for FinishVoiceCalibration (0: not capturing, unknown).
		Recorder->begin(Capture.IsStreamOpen() ? static_cast<int>(Capture.GetSampleRate()) : 0);
	}
}

FString ULipsyncMicrophoneComponent::GetCalibrationPrompt() const
{
	const char* Prompt = Recorder ? Recorder->prompt() : nullptr;
	return Prompt != nullptr ? FString(UTF8_TO_TCHAR(Prompt)) : FString();
}

bool ULipsyncMicrophoneComponent::IsRecordingCalibrationTake() const
{
	return Recorder && Recorder->recording();
}

bool ULipsyncMicrophoneComponent::IsCalibrationComplete() const
{
	return Recorder && Recorder->complete();
}

bool ULipsyncMicrophoneComponent::FinishCalibration(FString& OutProfilesJson)
{
	check(IsInGameThread());
	if (!Recorder || bVoiceCalibration || !Recorder->complete())
	{
		return false;
	}
	std::string Json;
	if (Recorder->calibrate(Json) != LIPSYNC_STATUS_OK)
	{
		// A refusal before the library is called (takes at two rates) leaves last_error unset.
		const char* Refusal = Recorder->refusal();
		UE_LOG(LogLipsyncMicrophone, Warning, TEXT("calibration: %s"), UTF8_TO_TCHAR(Refusal != nullptr ? Refusal : lipsync::last_error()));
		return false;
	}
	OutProfilesJson = UTF8_TO_TCHAR(Json.c_str());
	if (Target.IsValid())
	{
		Target->SetCalibrationRecorder(nullptr);
		Target->SetAudioOnlyProfiles(OutProfilesJson);
	}
	Recorder.Reset();
	return true;
}
