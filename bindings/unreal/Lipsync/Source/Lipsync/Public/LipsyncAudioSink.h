// The audio-thread half of ULipsyncComponent: not a UObject, so the audio mixer thread may call
// it while the game thread runs. It forwards audio to the current session through
// lipsync::Session::try_push_audio (wait-free, no allocation) and lets the game thread swap or
// free the session safely (Detach waits until no push is running).
#pragma once

#include "CoreMinimal.h"
#include "ISubmixBufferListener.h"

#include <atomic>

namespace lipsync { class Session; }

class LIPSYNC_API FLipsyncAudioSink : public ISubmixBufferListener
{
public:
	/** Game thread: publishes a session configured for mono audio at SampleRate. */
	void Attach(lipsync::Session* InSession, int32 InSampleRate);

	/** Game thread: unpublishes the session and returns once no audio push uses it. */
	void Detach();

	/** Any single audio thread (submix or capture callback): downmixes to mono and pushes.
	 *  Buffers at another sample rate are dropped and counted (no resampling here). */
	void PushInterleaved(const float* Data, int32 NumFrames, int32 NumChannels, int32 SampleRate);

	/** Frames pushed into the current session (its audio clock times SampleRate). Any thread. */
	int64 FramesPushed() const { return Frames.load(std::memory_order_acquire); }
	int64 DroppedBuffers() const { return Dropped.load(std::memory_order_relaxed); }

	//~ Begin ISubmixBufferListener
	virtual void OnNewSubmixBuffer(const USoundSubmix* OwningSubmix, float* AudioData, int32 NumSamples, int32 NumChannels, const int32 SampleRate, double AudioClock) override;
	virtual const FString& GetListenerName() const override;
	//~ End ISubmixBufferListener

private:
	std::atomic<lipsync::Session*> Session{nullptr};
	std::atomic<int32> InFlight{0};
	std::atomic<int32> Rate{0};
	std::atomic<int64> Frames{0};
	std::atomic<int64> Dropped{0};
	float Mono[1024];  // the audio thread's downmix buffer
};
