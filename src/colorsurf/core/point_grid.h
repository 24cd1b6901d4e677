// SPDX-License-Identifier: MIT
// A uniform grid over a cloud's points, cells sorted in memory, for fixed-radius and k-nearest
// neighbour queries that beat a k-d tree on scan data (surfaces of even density).
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <array>
#include <cstdint>
#include <vector>

namespace colorsurf
{

/// Points bucketed into cubic cells of edge `cell`. Cells are stored sorted by key, the points
/// of a cell contiguous in `order`; the 27-cell block around any cell is found with 9 binary
/// searches. Building is O(n) (radix sort).
class PointGrid
{
public:
    PointGrid(const std::vector<Vec3f>& points, double cell);

    double cell() const { return cell_; }
    std::size_t cell_count() const { return starts_.size() - 1; }
    /// Points of cell c: order()[starts()[c] .. starts()[c + 1]).
    const std::vector<std::uint32_t>& order() const { return order_; }
    const std::vector<std::uint32_t>& starts() const { return starts_; }
    /// Calls fn(begin, end) for the ranges of `order()` that hold the 27 cells around cell c
    /// (itself included); at most 9 ranges, each up to 3 cells consecutive in z.
    template <class Fn>
    void for_block(std::size_t c, Fn&& fn) const
    {
        const std::uint64_t key = keys_[c];
        const std::int64_t x = static_cast<std::int64_t>(key / (ny_ * nz_));
        const std::int64_t y = static_cast<std::int64_t>((key / nz_) % ny_);
        const std::int64_t z = static_cast<std::int64_t>(key % nz_);
        for (std::int64_t dx = -1; dx <= 1; ++dx)
            for (std::int64_t dy = -1; dy <= 1; ++dy)
            {
                const std::int64_t xx = x + dx, yy = y + dy;
                if (xx < 0 || yy < 0 || xx >= std::int64_t(nx_) || yy >= std::int64_t(ny_))
                    continue;
                const std::uint64_t row = (std::uint64_t(xx) * ny_ + std::uint64_t(yy)) * nz_;
                const std::uint64_t lo = row + std::uint64_t(z > 0 ? z - 1 : 0);
                const std::uint64_t hi =
                    row + std::uint64_t(std::min<std::int64_t>(z + 1, nz_ - 1));
                const std::size_t a = lower(lo), b = lower(hi + 1);
                if (a < b)
                    fn(starts_[a], starts_[b]);
            }
    }
    /// Cell of each point, as an index into starts().
    const std::vector<std::uint32_t>& cell_of() const { return cell_of_; }

private:
    std::size_t lower(std::uint64_t key) const;

    double cell_;
    std::uint64_t nx_ = 1, ny_ = 1, nz_ = 1;
    std::vector<std::uint64_t> keys_;    // one per non-empty cell, ascending
    std::vector<std::uint32_t> starts_;  // cell_count() + 1 offsets into order_
    std::vector<std::uint32_t> order_;   // point indices grouped by cell
    std::vector<std::uint32_t> cell_of_; // point -> cell
};

/// A grid for k-nearest-neighbour queries with about `per_cell` points per occupied cell: built
/// at a guess (the points sample a surface, as scans do, of area ~ the sum of the bounding box's
/// face areas) and rebuilt once if the measured occupancy is far off. Only speed depends on the
/// cell, never results.
PointGrid make_knn_grid(const std::vector<Vec3f>& points, double per_cell);

} // namespace colorsurf
