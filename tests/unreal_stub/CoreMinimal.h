// The stub's CoreMinimal: the Core headers the engine's CoreMinimal.h includes, of those the
// plugin uses (types, assertions, math, memory, strings, names, containers, smart pointers,
// TFunction, string conversion, CoreGlobals, logging, delegates). Not HAL/PlatformProcess.h or
// HAL/PlatformTime.h, which the engine's does not include either.
#pragma once
#include "CoreTypes.h"
#include "Misc/AssertionMacros.h"
#include "Math/UnrealMathUtility.h"
#include "HAL/UnrealMemory.h"
#include "Templates/UnrealTemplate.h"
#include "Containers/Array.h"
#include "Containers/UnrealString.h"
#include "UObject/NameTypes.h"
#include "Containers/Map.h"
#include "Templates/SharedPointer.h"
#include "Templates/UniquePtr.h"
#include "Templates/Function.h"
#include "Containers/StringConv.h"
#include "CoreGlobals.h"
#include "Logging/LogMacros.h"
#include "Delegates/Delegate.h"
