#include "Modules/ModuleManager.h"

#if defined(LIPSYNC_DYNAMIC) && PLATFORM_WINDOWS
#include "HAL/PlatformProcess.h"
#include "Interfaces/IPluginManager.h"
#include "Misc/Paths.h"
#endif

// Static linking (the default) needs nothing here. With LIPSYNC_DYNAMIC on Windows, lipsync.dll
// is delay-loaded: load it from the plugin's binaries before the first call resolves it.
class FLipsyncModule : public IModuleInterface
{
public:
	virtual void StartupModule() override
	{
#if defined(LIPSYNC_DYNAMIC) && PLATFORM_WINDOWS
		const FString Dir = FPaths::Combine(IPluginManager::Get().FindPlugin(TEXT("Lipsync"))->GetBaseDir(), TEXT("Binaries/Win64"));
		Dll = FPlatformProcess::GetDllHandle(*FPaths::Combine(Dir, TEXT("lipsync.dll")));
		ensureMsgf(Dll != nullptr, TEXT("lipsync.dll not found in %s"), *Dir);
#endif
	}

	virtual void ShutdownModule() override
	{
		if (Dll != nullptr)
		{
			FPlatformProcess::FreeDllHandle(Dll);
			Dll = nullptr;
		}
	}

private:
	void* Dll = nullptr;
};

IMPLEMENT_MODULE(FLipsyncModule, Lipsync)
