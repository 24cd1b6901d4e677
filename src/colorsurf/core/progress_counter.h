// SPDX-License-Identifier: MIT
// Progress of the scan algorithms' parallel loops (DESIGN.md, Conventions). Shared by the parallel
// algorithms of every module.
#pragma once

#include "colorsurf/core/progress.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <mutex>
#include <string_view>

namespace colorsurf::detail
{

/// Counts the items (points, as a rule) that the tasks of a loop have finished and reports them
/// to a possibly null Progress: at most once per kStep items, never two reports at a time (a
/// task that finds another reporting skips its turn) and never a smaller done than before. The
/// count changes nothing but the reports, so results stay the same for any thread count.
/// Cancellation throws Cancelled out of the task that notices it; TBB cancels the loop's other
/// tasks and rethrows it from parallel_for in the calling thread.
class ProgressCounter
{
public:
    static constexpr std::size_t kStep = std::size_t{1} << 16;

    /// Reports (0, total) from the calling thread: a Progress cancelled before the work throws
    /// here.
    ProgressCounter(const Progress* progress, std::string_view stage, std::size_t total)
        : progress_(progress)
        , stage_(stage)
        , total_(total)
    {
        report(progress_, stage_, 0, total_);
    }

    /// Adds n finished items. Call it once per block of work, not per item.
    void add(std::size_t n)
    {
        if (!progress_)
            return;
        const std::size_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
        if (progress_->cancelled())
            throw Cancelled();
        if ((done - n) / kStep == done / kStep)
            return;
        const std::unique_lock lock(mutex_, std::try_to_lock);
        if (!lock.owns_lock())
            return;
        const std::size_t now = std::min(done_.load(std::memory_order_relaxed), total_);
        if (now <= reported_)
            return;
        reported_ = now;
        progress_->update(stage_, now, total_);
    }

    /// Reports (total, total) from the calling thread, once the loops are done.
    void finish() const { report(progress_, stage_, total_, total_); }

private:
    const Progress* progress_;
    std::string_view stage_;
    std::size_t total_;
    std::atomic<std::size_t> done_{0};
    std::mutex mutex_;
    std::size_t reported_ = 0; // under mutex_
};

} // namespace colorsurf::detail
