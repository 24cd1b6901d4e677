// SPDX-License-Identifier: MIT
// Progress as a guest in its host's program (issue 28): reports reach the callback on the
// thread that made the Progress only, never on a parallel loop's worker, at most once per
// interval (the first of a stage and the last always); a cancel is seen on every thread.
#include "colorsurf/core/progress.h"
#include "colorsurf/core/progress_counter.h"
#include "colorsurf/scan/simplify.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <chrono>
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <thread>
#include <vector>

namespace colorsurf
{
namespace
{

struct Delivery
{
    std::thread::id thread;
    std::size_t done = 0;
    std::size_t total = 0;
};

TEST(Progress, AParallelLoopReportsOnTheCallingThreadOnly)
{
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    std::vector<Delivery> seen;
    const Progress progress(
        [&](std::string_view, std::size_t done, std::size_t total) {
            seen.push_back({std::this_thread::get_id(), done, total});
        },
        Progress::Clock::duration::zero());
    constexpr std::size_t n = 64 * detail::ProgressCounter::kStep;
    detail::ProgressCounter counter(&progress, "loop", n);
    std::vector<std::thread::id> workers(n / 1024);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n / 1024, 1),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t b = r.begin(); b != r.end(); ++b)
                          {
                              workers[b] = std::this_thread::get_id();
                              // Work enough that the other thread wakes up and takes blocks.
                              std::this_thread::sleep_for(std::chrono::microseconds(20));
                              counter.add(1024);
                          }
                      });
    counter.finish();
    ASSERT_GE(seen.size(), 3u) << "the calling thread runs blocks too, and reports them";
    for (const Delivery& d : seen)
        EXPECT_EQ(d.thread, std::this_thread::get_id());
    for (std::size_t k = 1; k < seen.size(); ++k)
        EXPECT_GE(seen[k].done, seen[k - 1].done);
    EXPECT_EQ(seen.back().done, n);
    // The loop did run on another thread as well, so the test tells something.
    EXPECT_TRUE(std::any_of(workers.begin(), workers.end(),
                            [](std::thread::id t) { return t != std::this_thread::get_id(); }));
}

TEST(Progress, ARealAlgorithmReportsOnTheCallingThreadOnly)
{
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    synth::SynthParams p;
    p.lines = 400;
    p.points_per_line = 1000;
    const ScanCloud cloud = synth::synthesize(p).cloud;
    const std::thread::id caller = std::this_thread::get_id();
    std::size_t calls = 0, elsewhere = 0;
    const Progress progress(
        [&](std::string_view, std::size_t, std::size_t)
        {
            ++calls;
            elsewhere += std::this_thread::get_id() != caller;
        },
        Progress::Clock::duration::zero());
    (void)scan::simplify_chord(cloud, {}, &progress);
    EXPECT_GE(calls, 2u);
    EXPECT_EQ(elsewhere, 0u);
}

TEST(Progress, ReportsCloserThanTheIntervalAreDroppedButNotTheFirstOrTheLast)
{
    std::vector<std::pair<std::string, std::size_t>> seen;
    const Progress progress([&](std::string_view stage, std::size_t done, std::size_t)
                            { seen.emplace_back(std::string(stage), done); },
                            std::chrono::hours(1));
    for (std::size_t i = 0; i <= 1000; ++i)
        progress.update("read", i, 1000);
    for (std::size_t i = 0; i < 10; ++i)
        progress.update("mesh", i, 100);
    const std::vector<std::pair<std::string, std::size_t>> expected = {
        {"read", 0}, {"read", 1000}, {"mesh", 0}};
    EXPECT_EQ(seen, expected);
}

TEST(Progress, ACancelIsSeenOnEveryThreadAndACallbackOnAnotherThreadIsNotCalled)
{
    std::size_t calls = 0;
    Progress progress([&](std::string_view, std::size_t, std::size_t) { ++calls; },
                      Progress::Clock::duration::zero());
    bool threw = false;
    std::thread other(
        [&]
        {
            progress.update("elsewhere", 1, 2); // not the calling thread: not delivered
            progress.cancel();
            try
            {
                progress.update("elsewhere", 1, 2);
            }
            catch (const Cancelled&)
            {
                threw = true;
            }
        });
    other.join();
    EXPECT_TRUE(threw);
    EXPECT_EQ(calls, 0u);
    EXPECT_THROW(progress.update("here", 0, 1), Cancelled);
    EXPECT_EQ(calls, 1u) << "delivered, then the cancel seen";
}

} // namespace
} // namespace colorsurf
