// SPDX-License-Identifier: MIT
// A nanoflann k-d tree over positions, for the nearest-neighbour queries a uniform grid does
// not suit (clouds of uneven density; the points of a cloud compared with a surface).
#pragma once

#include "colorsurf/core/types.h"

#include <cstdint>
#include <memory>
#include <nanoflann.hpp>
#include <vector>

namespace colorsurf
{

/// nanoflann's view of a vector of positions (which must outlive the tree).
struct PointsAdaptor
{
    const std::vector<Vec3f>& points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][int(dim)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const
    {
        return false;
    }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>,
                                        PointsAdaptor, 3, std::uint32_t>;

/// The tree over the adaptor's points (16 points a leaf), built.
inline std::unique_ptr<KdTree> build_kd_tree(const PointsAdaptor& adaptor)
{
    auto tree = std::make_unique<KdTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree->buildIndex();
    return tree;
}

} // namespace colorsurf
