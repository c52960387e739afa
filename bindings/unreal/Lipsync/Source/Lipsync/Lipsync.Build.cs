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

		// LipsyncLibrary is public: LipsyncComponent.h includes lipsync.hpp. AudioCaptureCore is
		// public too: LipsyncMicrophoneComponent.h holds an Audio::FAudioCapture (the AudioCapture
		// plugin, enabled in Lipsync.uplugin, brings the platform capture implementations).
		PublicDependencyModuleNames.AddRange(new string[] { "Core", "CoreUObject", "Engine", "AudioMixerCore", "AudioCaptureCore", "LipsyncLibrary" });
		PrivateDependencyModuleNames.AddRange(new string[] { "AudioMixer", "Projects" });
		// The recogniser's model (LIPSYNC_FEATURES=pocketsphinx scripts/package.sh puts it in
		// Resources/pocketsphinx; ULipsyncMicrophoneComponent finds it through IPluginManager):
		// staged as loose files, since the library opens them with the C runtime, not through the
		// pak. The "..." wildcard takes the folder's whole tree.
		string Model = System.IO.Path.Combine(PluginDirectory, "Resources", "pocketsphinx");
		if (System.IO.Directory.Exists(Model))
		{
			RuntimeDependencies.Add(System.IO.Path.Combine(Model, "..."), StagedFileType.NonUFS);
		}
		if (Target.Platform == UnrealTargetPlatform.Android)
		{
			// UAndroidPermissionFunctionLibrary: the RECORD_AUDIO request; the UPL file adds the
			// permission to the manifest.
			PrivateDependencyModuleNames.Add("AndroidPermission");
			AdditionalPropertiesForReceipt.Add("AndroidPlugin", System.IO.Path.Combine(ModuleDirectory, "Lipsync_UPL.xml"));
		}
	}
}
