#pragma once
#include "CoreMinimal.h"
struct FPaths {
    template <typename... A> static FString Combine(A &&...Parts);
    static FString ConvertRelativePathToFull(const FString &InPath);
    static bool DirectoryExists(const FString &InPath);
    static FString ProjectContentDir();
};
