// SPDX-License-Identifier: MIT
// The filter comparison shared by every peer benchmark: one cloud, one set of parameters, and
// colorsurf's side of it, so each peer file holds only the peer's code.
#pragma once

#include "bench_data.h"
#include "colorsurf/scan/outliers.h"
#include "colorsurf/scan/simplify.h"

#include <algorithm>
#include <benchmark/benchmark.h>

namespace colorsurf::bench
{

inline constexpr std::uint32_t kFilterPoints = 1'000'000;
inline constexpr int kK = 20;         // statistical outliers: neighbours
inline constexpr double kStd = 2.0;   // statistical outliers: sigmas
inline constexpr double kVoxel = 0.5; // scan units; the sphere scan has 0.1..0.3 spacing

/// Reports the peer's kept count and throughput the way colorsurf's side does.
inline void report_filter(benchmark::State& state, std::size_t kept, std::size_t points)
{
    state.counters["kept"] = double(kept);
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * points));
}

inline void BM_StatisticalOutliers_colorsurf(benchmark::State& state)
{
    const ScanCloud& cloud = scan_of(kFilterPoints);
    std::size_t kept = 0;
    for (auto _ : state)
        kept = cloud.size() -
               scan::remove_statistical_outliers(cloud, {.k = kK, .std_ratio = kStd}).removed;
    report_filter(state, kept, cloud.size());
}

inline void BM_VoxelDownsample_colorsurf(benchmark::State& state)
{
    const ScanCloud& cloud = scan_of(kFilterPoints);
    std::size_t kept = 0;
    for (auto _ : state)
    {
        const Keep keep = scan::downsample_voxel(cloud, {.voxel = kVoxel});
        kept = std::size_t(std::count(keep.begin(), keep.end(), 1));
    }
    report_filter(state, kept, cloud.size());
}

} // namespace colorsurf::bench
