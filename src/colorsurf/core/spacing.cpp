// SPDX-License-Identifier: MIT
#include "colorsurf/core/spacing.h"

#include "colorsurf/core/point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace colorsurf
{

double median_spacing(const ScanCloud& cloud)
{
    if (cloud.line_count() == 1)
        return median_nearest_distance(cloud.positions);
    constexpr std::size_t kMaxSamples = 200'000;
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kMaxSamples);
    std::vector<float> gaps;
    gaps.reserve(std::min(cloud.size(), kMaxSamples + cloud.line_count()));
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin + 1; i < end; i += stride)
            // In double: a float norm squares first, and the square of a gap below ~1e-19 or
            // above ~1e19 is 0 or infinite in float.
            gaps.push_back(
                float((cloud.positions[i] - cloud.positions[i - 1]).cast<double>().norm()));
    }
    if (gaps.empty())
        return 0.0;
    const auto mid = gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2);
    std::nth_element(gaps.begin(), mid, gaps.end());
    return *mid;
}

double median_nearest_distance(const std::vector<Vec3f>& points)
{
    if (points.size() < 2)
        return 0.0;
    const std::size_t step = std::max<std::size_t>(1, points.size() / 20000);
    const std::size_t samples = (points.size() + step - 1) / step;
    // The grid's cell is sized for points spread over a surface. Points along a line (or a
    // handful of them) are sparser than that, and most samples find no neighbour within the
    // 3x3x3 block: then a grid of 4x coarser cells is tried, until half of them do.
    PointGrid grid = make_knn_grid(points, 4.0);
    std::vector<float> nn;
    for (int attempt = 0;; ++attempt)
    {
        // Squares in double: in float they are 0 or infinite for distances far from 1.
        const double cell2 = grid.cell() * grid.cell();
        const auto& order = grid.order();
        nn.clear();
        for (std::size_t i = 0; i < points.size(); i += step)
        {
            double best = std::numeric_limits<double>::infinity();
            // A copy of the point (distance 0) ends the search: nothing is nearer, and a cell
            // of a million copies would otherwise be scanned once per sample.
            grid.for_block(
                grid.cell_of()[i],
                [&](std::uint32_t a, std::uint32_t b)
                {
                    for (std::uint32_t j = a; j < b && best > 0.0; ++j)
                        if (order[j] != i)
                            best = std::min(
                                best, (points[order[j]] - points[i]).cast<double>().squaredNorm());
                });
            if (best <= cell2)
                nn.push_back(float(std::sqrt(best)));
        }
        if (2 * nn.size() >= samples || attempt == 12 || grid.cell_count() == 1)
            break;
        grid = PointGrid(points, grid.cell() * 4.0);
    }
    if (nn.empty())
        return grid.cell();
    const auto mid = nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2);
    std::nth_element(nn.begin(), mid, nn.end());
    return *mid;
}

double unit_scale(double length)
{
    if (!(length > 0.0) || !std::isfinite(length))
        return 1.0;
    const int exponent = std::ilogb(length);
    if (exponent >= -kUnitScaleBand && exponent <= kUnitScaleBand)
        return 1.0;
    return std::ldexp(1.0, -exponent);
}

double unit_scale(const ScanCloud& cloud)
{
    return unit_scale(median_spacing(cloud));
}

ScanCloud scaled(const ScanCloud& cloud, double scale)
{
    ScanCloud out = cloud;
    // In double: 2^k itself may lie beyond float (a spacing among the subnormals).
    for (Vec3f& p : out.positions)
        p = (p.cast<double>() * scale).cast<float>();
    out.origin *= scale;
    return out;
}

} // namespace colorsurf
