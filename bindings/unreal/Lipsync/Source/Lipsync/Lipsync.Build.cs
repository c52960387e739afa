using UnrealBuildTool;

public class Lipsync : ModuleRules
{
	public Lipsync(ReadOnlyTargetRules Target) : base(Target)
	{
		PCHUsage = PCHUsageMode.UseExplicitOrSharedPCHs;
		// Unreal builds without exceptions by default; the module uses lipsync.hpp's try_* forms.
		bEnableExceptions = false;

		// LipsyncLibrary is public: LipsyncComponent.h includes lipsync.hpp.
		PublicDependencyModuleNames.AddRange(new string[] { "Core", "CoreUObject", "Engine", "AudioMixerCore", "LipsyncLibrary" });
		PrivateDependencyModuleNames.AddRange(new string[] { "AudioMixer", "Projects" });
	}
}
