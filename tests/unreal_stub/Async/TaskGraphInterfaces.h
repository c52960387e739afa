// ENamedThreads (Async/TaskGraphInterfaces.h): the named threads AsyncTask runs a function on (the
// two the plugin names; the values are not the engine's).
#pragma once
namespace ENamedThreads
{
enum Type
{
    AnyThread = -1,
    GameThread = 2,
};
}
