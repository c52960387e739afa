#pragma once
#include <functional>
template <typename F> class TFunction : public std::function<F> {
public:
    using std::function<F>::function;
};
// TUniqueFunction: a move-only TFunction in the engine; here a std::function (so the stub also
// takes copyable callables only, which the plugin's are).
template <typename F> class TUniqueFunction : public std::function<F> {
public:
    using std::function<F>::function;
};
