// SPDX-License-Identifier: MIT
// Progress of the scan algorithms' parallel loops (DESIGN.md, Conventions). Shared by the parallel
// algorithms of every module.
#pragma once

#include "colorsurf/core/progress.h"

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <string_view>
#include <thread>

namespace colorsurf::detail
{

/// Counts the items (points, as a rule) that the tasks of a loop have finished and reports them
/// to a possibly null Progress from the calling thread (the one that made the counter and runs
/// tasks of the loop too), at most once per kStep items and never a smaller done than before.
/// The count changes nothing but the reports, so results stay the same for any thread count.
/// Cancellation throws Cancelled out of the task that notices it, on any thread; TBB cancels
/// the loop's other tasks and rethrows it from parallel_for in the calling thread.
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
        , caller_(std::this_thread::get_id())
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
        if (std::this_thread::get_id() != caller_)
            return; // a worker: the calling thread's next block reports its count
        const std::size_t now = std::min(done, total_);
        if (now < reported_ + kStep)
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
    std::thread::id caller_;
    std::atomic<std::size_t> done_{0};
    std::size_t reported_ = 0; // the calling thread's only
};

} // namespace colorsurf::detail
