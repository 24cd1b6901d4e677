// SPDX-License-Identifier: MIT
// Scan-line algorithms at 100k and 1M points (points/s): despike, smoothing, outliers,
// simplifiers.
#include "bench_data.h"
#include "colorsurf/scan/outliers.h"
#include "colorsurf/scan/simplify.h"
#include "colorsurf/scan/smooth.h"
#include "colorsurf/scan/spikes.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

namespace colorsurf::bench
{
namespace
{

// A noisy scan with spikes, as despike and smoothing see it.
const ScanCloud& spiky_scan(std::uint32_t points)
{
    static std::map<std::uint32_t, ScanCloud> cache;
    auto it = cache.find(points);
    if (it == cache.end())
    {
        const std::uint32_t per_line = 1000;
        it = cache
                 .emplace(points, synth::synthesize({.object = synth::SynthObject::Vase,
                                                     .mode = ScanMode::Rotating,
                                                     .lines = points / per_line,
                                                     .points_per_line = per_line,
                                                     .noise = 0.02,
                                                     .spike_rate = 0.005})
                                      .cloud)
                 .first;
    }
    return it->second;
}

// state.range(1) = threads (1 = the single-core figure the targets are stated in).
void threads_label(benchmark::State& state)
{
    state.SetLabel(std::to_string(state.range(1)) + " thread(s)");
}

void BM_Despike(benchmark::State& state)
{
    const ScanCloud& cloud = spiky_scan(static_cast<std::uint32_t>(state.range(0)));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(state.range(1)));
    const scan::SpikeParams params = scan::resolve(scan::SpikeParams{}, cloud);
    for (auto _ : state)
        benchmark::DoNotOptimize(scan::remove_spikes(cloud, params).keep.data());
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
    threads_label(state);
}

void BM_SmoothLines(benchmark::State& state, scan::SmoothFilter filter)
{
    const ScanCloud& cloud = spiky_scan(static_cast<std::uint32_t>(state.range(0)));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(state.range(1)));
    const scan::SmoothParams params = scan::resolve(scan::SmoothParams{.filter = filter}, cloud);
    ScanCloud work = cloud;
    for (auto _ : state)
    {
        state.PauseTiming();
        work.positions = cloud.positions;
        state.ResumeTiming();
        scan::smooth_lines(work, params);
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
    threads_label(state);
}

void BM_StatisticalOutliers(benchmark::State& state)
{
    const ScanCloud& cloud = scan_of(static_cast<std::uint32_t>(state.range(0)));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(state.range(1)));
    for (auto _ : state)
        benchmark::DoNotOptimize(scan::remove_statistical_outliers(cloud, {.k = 20}).keep.data());
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
    threads_label(state);
}

void BM_RadiusOutliers(benchmark::State& state)
{
    const ScanCloud& cloud = scan_of(static_cast<std::uint32_t>(state.range(0)));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(state.range(1)));
    for (auto _ : state)
        benchmark::DoNotOptimize(scan::remove_radius_outliers(cloud).keep.data());
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
    threads_label(state);
}

// The simplifiers on the painted vase (color boundaries on, defaults from the data's spacing).
template <class Fn>
void simplifier(benchmark::State& state, Fn&& fn)
{
    const ScanCloud& cloud = spiky_scan(static_cast<std::uint32_t>(state.range(0)));
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                static_cast<std::size_t>(state.range(1)));
    for (auto _ : state)
        fn(cloud);
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
    threads_label(state);
}

void BM_SimplifyFactor(benchmark::State& state)
{
    simplifier(state, [](const ScanCloud& c)
               { benchmark::DoNotOptimize(scan::simplify_factor(c, {.n = 3}).data()); });
}
void BM_SimplifySpatial(benchmark::State& state)
{
    simplifier(state, [](const ScanCloud& c)
               { benchmark::DoNotOptimize(scan::simplify_spatial(c, {.distance = 0.5}).data()); });
}
void BM_SimplifyHeight(benchmark::State& state)
{
    simplifier(state, [](const ScanCloud& c)
               { benchmark::DoNotOptimize(scan::simplify_height(c, {.step = 0.5}).cloud.size()); });
}
void BM_SimplifyChord(benchmark::State& state)
{
    simplifier(state, [](const ScanCloud& c)
               { benchmark::DoNotOptimize(scan::simplify_chord(c, {.tolerance = 0.05}).data()); });
}
// S = 0: derived from the median spacing (0.5 s), so this includes median_spacing().
void BM_SimplifyChordDefault(benchmark::State& state)
{
    simplifier(state, [](const ScanCloud& c)
               { benchmark::DoNotOptimize(scan::simplify_chord(c).data()); });
}
// With a Progress whose callback does nothing: the cost of reporting.
void BM_SimplifyChordProgress(benchmark::State& state)
{
    static const Progress progress([](std::string_view, std::size_t, std::size_t) {});
    simplifier(state,
               [](const ScanCloud& c) {
                   benchmark::DoNotOptimize(
                       scan::simplify_chord(c, {.tolerance = 0.05}, &progress).data());
               });
}
void BM_SimplifyGridColor(benchmark::State& state)
{
    simplifier(state, [](const ScanCloud& c)
               { benchmark::DoNotOptimize(scan::simplify_grid(c, {.cell = 0.8}).size()); });
}

void sizes_and_threads(benchmark::internal::Benchmark* b)
{
    for (int points : {100'000, 1'000'000})
        for (int threads : {1, 2})
            b->Args({points, threads});
    b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_Despike)->Apply(sizes_and_threads);
BENCHMARK_CAPTURE(BM_SmoothLines, median, scan::SmoothFilter::Median)->Apply(sizes_and_threads);
BENCHMARK_CAPTURE(BM_SmoothLines, mean, scan::SmoothFilter::Mean)->Apply(sizes_and_threads);
BENCHMARK_CAPTURE(BM_SmoothLines, gaussian_taubin, scan::SmoothFilter::Gaussian)
    ->Apply(sizes_and_threads);
BENCHMARK(BM_StatisticalOutliers)->Apply(sizes_and_threads);
BENCHMARK(BM_RadiusOutliers)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifyFactor)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifySpatial)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifyHeight)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifyChord)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifyChordDefault)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifyChordProgress)->Apply(sizes_and_threads);
BENCHMARK(BM_SimplifyGridColor)->Apply(sizes_and_threads);

} // namespace
} // namespace colorsurf::bench
