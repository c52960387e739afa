// ENamedThreads (Async/TaskGraphInterfaces.h): the named threads AsyncTask runs a function on.
#pragma once
namespace ENamedThreads
{
enum Type
{
    AnyThread = -1,
    GameThread = 2,
};
}
