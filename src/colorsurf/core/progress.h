// SPDX-License-Identifier: MIT
// Progress reporting and cancellation for long work (DESIGN.md, Conventions).
#pragma once

#include "colorsurf/core/error.h"

#include <atomic>
#include <cstddef>
#include <functional>
#include <string_view>

namespace colorsurf
{

/// Receives (stage, done, total) from long algorithms and readers, and carries a cancel flag.
/// The callback may be called from any thread, but never concurrently by one algorithm.
/// Algorithms call update() at coarse steps (per line block, per MB), never per point.
class Progress
{
public:
    using Callback =
        std::function<void(std::string_view stage, std::size_t done, std::size_t total)>;

    Progress() = default;
    explicit Progress(Callback callback)
        : callback_(std::move(callback))
    {
    }

    void update(std::string_view stage, std::size_t done, std::size_t total) const
    {
        if (callback_)
            callback_(stage, done, total);
        if (cancelled())
            throw Cancelled();
    }
    void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
    bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }

private:
    Callback callback_;
    std::atomic<bool> cancelled_{false};
};

/// update() on a possibly null Progress.
inline void report(const Progress* progress, std::string_view stage, std::size_t done,
                   std::size_t total)
{
    if (progress)
        progress->update(stage, done, total);
}

} // namespace colorsurf
