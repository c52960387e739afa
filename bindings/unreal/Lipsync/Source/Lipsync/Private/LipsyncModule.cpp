#include "CoreMinimal.h"
#include "HAL/PlatformProcess.h"
#include "Modules/ModuleManager.h"

#if defined(LIPSYNC_DYNAMIC) && PLATFORM_WINDOWS
#include "Interfaces/IPluginManager.h"
#include "Misc/Paths.h"
#endif

// Static linking (the default) needs nothing here. With LIPSYNC_DYNAMIC on Windows, lipsync.dll
// is delay-loaded: load it before the first call resolves it, from where LipsyncLibrary.Build.cs
// stages it ($(BinaryOutputDir): the plugin's Binaries/Win64 in the editor, the game's
// Binaries/Win64 — the executable's directory — in a packaged, monolithic game).
class FLipsyncModule : public IModuleInterface
{
public:
	virtual void StartupModule() override
	{
#if defined(LIPSYNC_DYNAMIC) && PLATFORM_WINDOWS
		TArray<FString> Dirs;
		if (TSharedPtr<IPlugin> Plugin = IPluginManager::Get().FindPlugin(TEXT("Lipsync")))
		{
			Dirs.Add(FPaths::Combine(Plugin->GetBaseDir(), TEXT("Binaries/Win64")));
		}
		Dirs.Add(FPlatformProcess::BaseDir());
		for (const FString& Dir : Dirs)
		{
			Dll = FPlatformProcess::GetDllHandle(*FPaths::Combine(Dir, TEXT("lipsync.dll")));
			if (Dll != nullptr)
			{
				break;
			}
		}
		ensureMsgf(Dll != nullptr, TEXT("lipsync.dll not found in %s"), *FString::Join(Dirs, TEXT(", ")));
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
