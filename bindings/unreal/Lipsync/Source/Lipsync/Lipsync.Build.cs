using UnrealBuildTool;

public class Lipsync : ModuleRules
{
	public Lipsync(ReadOnlyTargetRules Target) : base(Target)
	{
		PCHUsage = PCHUsageMode.UseExplicitOrSharedPCHs;
		// Every file includes what it uses, so -NoPCH -NoUnity builds compile too
		// (IWYUSupport replaced bEnforceIWYU in UE 5.2).
		IWYUSupport = IWYUSupport.Full;
		// Unreal builds without exceptions by default; the module uses lipsync.hpp's try_* forms.
		bEnableExceptions = false;

		// LipsyncLibrary is public: LipsyncComponent.h includes lipsync.hpp.
		PublicDependencyModuleNames.AddRange(new string[] { "Core", "CoreUObject", "Engine", "AudioMixerCore", "LipsyncLibrary" });
		PrivateDependencyModuleNames.AddRange(new string[] { "AudioMixer", "Projects" });
	}
}
