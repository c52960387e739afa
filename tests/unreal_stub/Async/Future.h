// TFuture (Async/Future.h): the result Async returns; the plugin drops it (fire and forget).
#pragma once
template <typename ResultType> class TFuture {
public:
    bool IsReady() const;
};
