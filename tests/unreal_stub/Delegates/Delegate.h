// The dynamic multicast delegate the plugin declares (Delegates/DelegateCombinations.h, through
// Delegates/Delegate.h, which CoreMinimal.h includes): a type with Broadcast(params) and IsBound.
// UnrealHeaderTool's generated glue is not stubbed.
#pragma once
#define DECLARE_DYNAMIC_MULTICAST_DELEGATE_FourParams(Name, T1, N1, T2, N2, T3, N3, T4, N4) \
    class Name {                                                                            \
    public:                                                                                 \
        void Broadcast(T1 N1, T2 N2, T3 N3, T4 N4) const;                                   \
        bool IsBound() const;                                                               \
    };
