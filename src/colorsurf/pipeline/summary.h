// SPDX-License-Identifier: MIT
// What `colorsurf info` says of a cloud: counts, lines, spacing, box, colors.
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>

namespace colorsurf::pipeline
{

/// Summary statistics of a cloud, as `colorsurf info` shows them.
struct CloudSummary
{
    std::size_t points = 0;
    std::size_t lines = 0;
    bool unorganized = false; ///< one line in no scan order (is_unorganized)
    std::size_t min_line_points = 0, max_line_points = 0;
    double mean_line_points = 0;
    double min_line_length = 0, max_line_length = 0, mean_line_length = 0; ///< polyline length
    double median_spacing = 0; ///< median distance between neighbours on a line
    BBox bbox;
    bool colors = false;
    std::array<double, 3> mean_color{}; ///< 0..255
    std::array<int, 3> min_color{}, max_color{};
    std::size_t distinct_colors = 0;
    bool intensity = false, normals = false;
    ScanMode mode = ScanMode::Unknown;
    Vec3d origin = Vec3d::Zero();
};

CloudSummary summarize(const ScanCloud& cloud);
nlohmann::json to_json(const CloudSummary& summary);

} // namespace colorsurf::pipeline
