// Async and AsyncTask (Async/Async.h, UE 5.3-5.5): Async runs a callable on EAsyncExecution's
// threads and returns a TFuture of its result; AsyncTask runs a function on a named thread.
#pragma once
#include "Async/Future.h"
#include "Async/TaskGraphInterfaces.h"
#include "CoreTypes.h"
#include "Templates/Function.h"
#include <utility>
enum class EAsyncExecution
{
    TaskGraph,
    TaskGraphMainThread,
    Thread,
    ThreadIfForkSafe,
    ThreadPool,
    LargeThreadPool,
};
template <typename CallableType>
auto Async(EAsyncExecution Execution, CallableType &&Callable, TUniqueFunction<void()> CompletionCallback = nullptr)
    -> TFuture<decltype(std::forward<CallableType>(Callable)())>
{
    return {};   // a body only because a template called with a lambda must have one
}
void AsyncTask(ENamedThreads::Type Thread, TUniqueFunction<void()> Function);
