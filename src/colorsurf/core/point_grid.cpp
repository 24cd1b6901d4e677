// SPDX-License-Identifier: MIT
#include "colorsurf/core/point_grid.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>

namespace colorsurf
{

PointGrid::PointGrid(const std::vector<Vec3f>& points, double cell)
    : cell_(cell)
{
    if (!(cell > 0.0) || !std::isfinite(cell))
        throw InvalidInput("PointGrid: cell must be > 0");
    const std::size_t n = points.size();
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(0), hi = lo;
    if (n > 0)
    {
        lo = hi = points.front();
        for (const auto& p : points)
        {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
    // Grow the cell until the key space fits 62 bits (a huge extent with a tiny cell).
    auto dims = [&](double c)
    {
        return std::array<double, 3>{std::floor((hi.x() - lo.x()) / c) + 1,
                                     std::floor((hi.y() - lo.y()) / c) + 1,
                                     std::floor((hi.z() - lo.z()) / c) + 1};
    };
    auto d = dims(cell_);
    while (d[0] * d[1] * d[2] > 4.0e18)
    {
        cell_ *= 2;
        d = dims(cell_);
    }
    nx_ = std::uint64_t(d[0]);
    ny_ = std::uint64_t(d[1]);
    nz_ = std::uint64_t(d[2]);

    // (key, point) records, radix-sorted by key 16 bits a pass, only the passes the keys need;
    // records rather than an index permutation so every pass streams memory.
    struct Record
    {
        std::uint64_t key;
        std::uint32_t point;
    };
    std::vector<Record> rec(n), tmp(n);
    const double inv = 1.0 / cell_;
    for (std::size_t i = 0; i < n; ++i)
    {
        const auto cx = std::uint64_t((points[i].x() - lo.x()) * inv);
        const auto cy = std::uint64_t((points[i].y() - lo.y()) * inv);
        const auto cz = std::uint64_t((points[i].z() - lo.z()) * inv);
        rec[i] = {(std::min(cx, nx_ - 1) * ny_ + std::min(cy, ny_ - 1)) * nz_ +
                      std::min(cz, nz_ - 1),
                  static_cast<std::uint32_t>(i)};
    }
    const std::uint64_t max_key = nx_ * ny_ * nz_ - 1;
    std::vector<std::uint32_t> count(1 << 16);
    for (int shift = 0; shift < 64 && (max_key >> shift) != 0; shift += 16)
    {
        std::fill(count.begin(), count.end(), 0);
        for (const Record& r : rec)
            ++count[(r.key >> shift) & 0xFFFF];
        std::uint32_t sum = 0;
        for (auto& c : count)
        {
            const std::uint32_t t = c;
            c = sum;
            sum += t;
        }
        for (const Record& r : rec)
            tmp[count[(r.key >> shift) & 0xFFFF]++] = r;
        rec.swap(tmp);
    }
    order_.resize(n);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        const std::uint64_t k = rec[i].key;
        if (keys_.empty() || keys_.back() != k)
        {
            keys_.push_back(k);
            starts_.push_back(static_cast<std::uint32_t>(i));
        }
        order_[i] = rec[i].point;
        cell_of_[rec[i].point] = static_cast<std::uint32_t>(keys_.size() - 1);
    }
    starts_.push_back(static_cast<std::uint32_t>(n));
}

std::size_t PointGrid::lower(std::uint64_t key) const
{
    return static_cast<std::size_t>(std::lower_bound(keys_.begin(), keys_.end(), key) -
                                    keys_.begin());
}

PointGrid make_knn_grid(const std::vector<Vec3f>& points, double per_cell)
{
    if (points.size() < 2)
        return PointGrid(points, 1.0);
    Eigen::Vector3f lo = points.front(), hi = lo;
    for (const auto& p : points)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3d e = (hi - lo).cast<double>().cwiseMax(1e-9);
    const double area = e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
    PointGrid grid(points, std::sqrt(area * per_cell / double(points.size())));
    const double occupancy = double(points.size()) / double(grid.cell_count());
    // On a surface the occupancy grows with cell^2: one correction lands close enough.
    const double factor = std::sqrt(per_cell / occupancy);
    if (factor > 0.7 && factor < 1.4)
        return grid;
    return PointGrid(points, grid.cell() * std::clamp(factor, 0.1, 10.0));
}

} // namespace colorsurf
