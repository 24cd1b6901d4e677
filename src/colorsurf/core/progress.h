// SPDX-License-Identifier: MIT
// Progress reporting and cancellation for long work (DESIGN.md, Conventions).
#pragma once

#include "colorsurf/core/error.h"

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <thread>

namespace colorsurf
{

/// Receives (stage, done, total) from long algorithms and readers, and carries a cancel flag.
///
/// A guest in its host's program: the callback runs only on the thread that made the Progress
/// (the thread that runs the work: a CLI's main thread, a viewer's worker), never on a worker
/// thread of a parallel loop, and at most once per `interval` (the first report of each stage
/// and every done == total are always delivered). A report made elsewhere or too soon is
/// dropped; the next one carries its count. Cancellation is seen on every thread: update()
/// throws Cancelled once cancel() was called, from any thread. An exception the callback
/// throws leaves the algorithm as Cancelled does. Algorithms call update() at coarse steps (per
/// line block, per MB), never per point.
class Progress
{
public:
    using Callback =
        std::function<void(std::string_view stage, std::size_t done, std::size_t total)>;
    using Clock = std::chrono::steady_clock;
    /// Reports closer together than this are not delivered: a terminal bar or a panel redraws
    /// ten times a second at most.
    static constexpr Clock::duration kInterval = std::chrono::milliseconds(100);

    Progress() = default;
    explicit Progress(Callback callback, Clock::duration interval = kInterval)
        : callback_(std::move(callback))
        , interval_(interval)
    {
    }
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    void update(std::string_view stage, std::size_t done, std::size_t total) const
    {
        if (callback_ && on_calling_thread() && due(stage, done, total))
            callback_(stage, done, total);
        if (cancelled())
            throw Cancelled();
    }
    void cancel() { cancelled_.store(true, std::memory_order_relaxed); }
    bool cancelled() const { return cancelled_.load(std::memory_order_relaxed); }
    /// Whether this thread is the one that receives the reports.
    bool on_calling_thread() const { return std::this_thread::get_id() == owner_; }

private:
    // Only the calling thread gets here, so the last delivery needs no lock.
    bool due(std::string_view stage, std::size_t done, std::size_t total) const
    {
        const Clock::time_point now = Clock::now();
        if (stage == last_stage_ && done != total && now - last_ < interval_)
            return false;
        if (stage != last_stage_)
            last_stage_.assign(stage);
        last_ = now;
        return true;
    }

    Callback callback_;
    Clock::duration interval_ = kInterval;
    std::thread::id owner_ = std::this_thread::get_id();
    std::atomic<bool> cancelled_{false};
    mutable std::string last_stage_;
    mutable Clock::time_point last_{};
};

/// update() on a possibly null Progress.
inline void report(const Progress* progress, std::string_view stage, std::size_t done,
                   std::size_t total)
{
    if (progress)
        progress->update(stage, done, total);
}

} // namespace colorsurf
