// SPDX-License-Identifier: MIT
// Outlier removal for unorganized clouds (SPEC §3, "beyond the thesis"): statistical and radius.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace colorsurf::scan
{

struct StatisticalOutlierParams
{
    std::uint32_t k = 20;   ///< neighbours whose mean distance is judged, 1..256
    double std_ratio = 2.0; ///< n: outlier when mean distance > mean + n·sigma (over all points)
};

struct RadiusOutlierParams
{
    double radius = 0.0;             ///< 0 = 4 × the median nearest-neighbour distance
    std::uint32_t min_neighbors = 4; ///< outlier when fewer other points lie within radius
};

struct OutlierResult
{
    Keep keep; ///< one flag per point, 0 = outlier
    std::size_t removed = 0;
    double mean_distance = 0.0; ///< statistical: mean of the per-point mean k-NN distances
    double sigma = 0.0;         ///< statistical: their standard deviation
    double threshold = 0.0;     ///< statistical: mean + n·sigma; radius: the radius used
};

/// \brief Statistical outlier removal (as PCL's StatisticalOutlierRemoval): the mean distance of
/// each point to its k nearest neighbours is compared with mean + std_ratio·sigma of all of them.
/// Neighbours come from a uniform grid (exact: a point whose k-th neighbour might lie outside
/// its 27-cell block is answered by a nanoflann k-d tree); parallel over cells, results do not
/// depend on the thread count. Reports to `progress` per block of cells.
/// \throws InvalidInput naming the field that is out of range; Cancelled once `progress` is
/// cancelled.
[[nodiscard]] OutlierResult remove_statistical_outliers(const ScanCloud& cloud,
                                                        const StatisticalOutlierParams& params = {},
                                                        const Progress* progress = nullptr);

/// \brief Radius outlier removal: a point with fewer than min_neighbors other points within
/// radius is an outlier. Reports to `progress` per block of cells.
/// \throws Cancelled once `progress` is cancelled.
[[nodiscard]] OutlierResult remove_radius_outliers(const ScanCloud& cloud,
                                                   const RadiusOutlierParams& params = {},
                                                   const Progress* progress = nullptr);

} // namespace colorsurf::scan
