// SPDX-License-Identifier: MIT
#include "colorsurf/scan/outliers.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/kd_tree.h"
#include "colorsurf/core/point_grid.h"
#include "colorsurf/core/progress_counter.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <vector>

namespace colorsurf::scan
{

OutlierResult remove_statistical_outliers(const ScanCloud& cloud,
                                          const StatisticalOutlierParams& params,
                                          const Progress* progress)
{
    if (params.k < 1 || params.k > 256)
        throw InvalidInput("StatisticalOutlierParams.k must be in 1..256, got " +
                           std::to_string(params.k));
    if (!(params.std_ratio >= 0.0) || !std::isfinite(params.std_ratio))
        throw InvalidInput("StatisticalOutlierParams.std_ratio must be >= 0, got " +
                           std::to_string(params.std_ratio));
    OutlierResult r;
    const std::size_t n = cloud.size();
    r.keep = Keep(n, 1);
    if (n <= params.k)
        return r; // too few points to judge: nothing is an outlier

    // k-NN from the 27 cells around each point's cell: exact whenever the k-th distance is at
    // most one cell (nothing outside the block can be closer); otherwise the k-d tree answers.
    const std::size_t k = params.k;
    const PointGrid grid = make_knn_grid(cloud.positions, 0.6 * double(k + 1));
    const float cell2 = static_cast<float>(grid.cell() * grid.cell());
    // The grid's points, then those the k-d tree answers (counted as points again).
    detail::ProgressCounter counter(progress, "remove_statistical_outliers", 2 * n);
    std::vector<float> mean_distance(n);
    Mask fallback(n, 0);
    auto mean_of_smallest = [k](std::vector<float>& d2)
    {
        std::nth_element(d2.begin(), d2.begin() + static_cast<std::ptrdiff_t>(k - 1), d2.end());
        std::sort(d2.begin(), d2.begin() + static_cast<std::ptrdiff_t>(k)); // fixed sum order
        double sum = 0;
        for (std::size_t j = 0; j < k; ++j)
            sum += std::sqrt(d2[j]);
        return std::pair{static_cast<float>(sum / double(k)), d2[k - 1]};
    };
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, grid.cell_count(), 64),
        [&](const tbb::blocked_range<std::size_t>& cells)
        {
            std::vector<Vec3f> candidates;
            std::vector<std::uint32_t> ids;
            std::vector<float> d2;
            const auto& order = grid.order();
            for (std::size_t c = cells.begin(); c != cells.end(); ++c)
            {
                candidates.clear();
                ids.clear();
                grid.for_block(c,
                               [&](std::uint32_t a, std::uint32_t b)
                               {
                                   for (std::uint32_t j = a; j < b; ++j)
                                   {
                                       ids.push_back(order[j]);
                                       candidates.push_back(cloud.positions[order[j]]);
                                   }
                               });
                for (std::uint32_t s = grid.starts()[c]; s < grid.starts()[c + 1]; ++s)
                {
                    const std::uint32_t i = order[s];
                    const Vec3f p = cloud.positions[i];
                    // Only candidates within one cell can be among the k nearest when the answer
                    // is exact, so the selection runs on a few dozen values, not the whole block.
                    // k copies of the point (distance 0) are its k nearest: a cell of a million
                    // copies is then not scanned once per copy.
                    d2.clear();
                    std::size_t copies = 0;
                    for (std::size_t j = 0; j < candidates.size(); ++j)
                    {
                        const float dd = (candidates[j] - p).squaredNorm();
                        if (dd <= cell2 && ids[j] != i)
                        {
                            d2.push_back(dd);
                            if (dd == 0.0f && ++copies == k)
                                break;
                        }
                    }
                    if (d2.size() < k)
                        fallback[i] = 1;
                    else
                        mean_distance[i] = mean_of_smallest(d2).first;
                }
            }
            counter.add(grid.starts()[cells.end()] - grid.starts()[cells.begin()]);
        });
    std::vector<std::uint32_t> rest;
    for (std::size_t i = 0; i < n; ++i)
        if (fallback[i])
            rest.push_back(static_cast<std::uint32_t>(i));
    if (!rest.empty())
    {
        const PointsAdaptor adaptor{cloud.positions};
        const auto tree = build_kd_tree(adaptor);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rest.size(), 256),
                          [&](const tbb::blocked_range<std::size_t>& range)
                          {
                              std::array<std::uint32_t, 257> idx{};
                              std::array<float, 257> dist{};
                              std::vector<float> d2;
                              for (std::size_t t = range.begin(); t != range.end(); ++t)
                              {
                                  const std::uint32_t i = rest[t];
                                  const std::size_t found = tree->knnSearch(
                                      cloud.positions[i].data(), k + 1, idx.data(), dist.data());
                                  d2.clear();
                                  for (std::size_t j = 0; j < found; ++j)
                                      if (idx[j] != i)
                                          d2.push_back(dist[j]);
                                  d2.resize(k, d2.empty() ? 0.0f : d2.back());
                                  mean_distance[i] = mean_of_smallest(d2).first;
                              }
                              counter.add(range.size() * n / rest.size());
                          });
    }
    // Sums in a fixed order, so the threshold does not depend on the thread count.
    double sum = 0, sum2 = 0;
    for (float d : mean_distance)
    {
        sum += d;
        sum2 += double(d) * d;
    }
    r.mean_distance = sum / double(n);
    r.sigma = std::sqrt(std::max(0.0, sum2 / double(n) - r.mean_distance * r.mean_distance));
    r.threshold = r.mean_distance + params.std_ratio * r.sigma;
    for (std::size_t i = 0; i < n; ++i)
        if (mean_distance[i] > r.threshold)
        {
            r.keep[i] = 0;
            ++r.removed;
        }
    counter.finish();
    return r;
}

OutlierResult remove_radius_outliers(const ScanCloud& cloud, const RadiusOutlierParams& params,
                                     const Progress* progress)
{
    if (!(params.radius >= 0.0) || !std::isfinite(params.radius))
        throw InvalidInput("RadiusOutlierParams.radius must be >= 0, got " +
                           std::to_string(params.radius));
    if (params.min_neighbors < 1)
        throw InvalidInput("RadiusOutlierParams.min_neighbors must be >= 1");
    OutlierResult r;
    const std::size_t n = cloud.size();
    r.keep = Keep(n, 1);
    if (n == 0)
        return r;
    double radius = params.radius;
    if (radius == 0.0)
        radius = 4.0 * median_nearest_distance(cloud.positions);
    if (!(radius > 0.0))
        return r; // all points coincide: none is isolated
    r.threshold = radius;
    // With cells as large as the radius, every neighbour lies in the 27-cell block: exact.
    const PointGrid grid(cloud.positions, radius);
    const auto radius2 = static_cast<float>(radius * radius);
    detail::ProgressCounter counter(progress, "remove_radius_outliers", n);
    r.removed = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, grid.cell_count(), 64), std::size_t{0},
        [&](const tbb::blocked_range<std::size_t>& cells, std::size_t removed)
        {
            std::vector<Vec3f> candidates;
            const auto& order = grid.order();
            for (std::size_t c = cells.begin(); c != cells.end(); ++c)
            {
                candidates.clear();
                grid.for_block(c,
                               [&](std::uint32_t a, std::uint32_t b)
                               {
                                   for (std::uint32_t j = a; j < b; ++j)
                                       candidates.push_back(cloud.positions[order[j]]);
                               });
                for (std::uint32_t s = grid.starts()[c]; s < grid.starts()[c + 1]; ++s)
                {
                    const std::uint32_t i = order[s];
                    const Vec3f p = cloud.positions[i];
                    std::size_t count = 0; // includes the point itself
                    for (std::size_t j = 0; j < candidates.size() && count <= params.min_neighbors;
                         ++j)
                        count += (candidates[j] - p).squaredNorm() <= radius2;
                    if (count <= params.min_neighbors)
                    {
                        r.keep[i] = 0;
                        ++removed;
                    }
                }
            }
            counter.add(grid.starts()[cells.end()] - grid.starts()[cells.begin()]);
            return removed;
        },
        std::plus<>());
    counter.finish();
    return r;
}

} // namespace colorsurf::scan
