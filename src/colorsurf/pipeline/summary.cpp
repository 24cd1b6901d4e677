// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/summary.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace colorsurf::pipeline
{

CloudSummary summarize(const ScanCloud& cloud)
{
    CloudSummary s;
    s.points = cloud.size();
    s.lines = cloud.empty() ? 0 : cloud.line_count();
    s.unorganized = is_unorganized(cloud);
    s.bbox = bounding_box(cloud);
    s.colors = cloud.has_colors();
    s.intensity = cloud.has_intensity();
    s.normals = cloud.has_normals();
    s.mode = cloud.mode;
    s.origin = cloud.origin;
    if (cloud.empty())
        return s;

    s.min_line_points = cloud.size();
    s.median_spacing = median_spacing(cloud);
    double total_length = 0;
    s.min_line_length = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        s.min_line_points = std::min(s.min_line_points, end - begin);
        s.max_line_points = std::max(s.max_line_points, end - begin);
        double length = 0;
        for (std::size_t i = begin + 1; i < end; ++i)
        {
            length += (cloud.positions[i] - cloud.positions[i - 1]).norm();
        }
        total_length += length;
        s.min_line_length = std::min(s.min_line_length, length);
        s.max_line_length = std::max(s.max_line_length, length);
    }
    s.mean_line_points = double(cloud.size()) / double(s.lines);
    s.mean_line_length = total_length / double(s.lines);
    if (s.colors)
    {
        std::array<double, 3> sum{};
        s.min_color = {255, 255, 255};
        std::unordered_set<std::uint32_t> distinct;
        for (const Rgb8& c : cloud.colors)
        {
            const int v[3] = {c.r, c.g, c.b};
            for (int a = 0; a < 3; ++a)
            {
                sum[a] += v[a];
                s.min_color[a] = std::min(s.min_color[a], v[a]);
                s.max_color[a] = std::max(s.max_color[a], v[a]);
            }
            if (distinct.size() < 65536)
                distinct.insert(std::uint32_t{c.r} << 16 | std::uint32_t{c.g} << 8 | c.b);
        }
        for (int a = 0; a < 3; ++a)
            s.mean_color[a] = sum[a] / double(cloud.size());
        s.distinct_colors = distinct.size();
    }
    return s;
}

nlohmann::json to_json(const CloudSummary& s)
{
    auto vec = [](const Vec3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    nlohmann::json j = {
        {"points", s.points},
        {"lines", s.lines},
        {"unorganized", s.unorganized},
        {"colors", s.colors},
        {"intensity", s.intensity},
        {"normals", s.normals},
        {"mode", std::string(to_string(s.mode))},
        {"origin", vec(s.origin)},
        {"line_points",
         {{"min", s.min_line_points}, {"max", s.max_line_points}, {"mean", s.mean_line_points}}},
        {"line_length",
         {{"min", s.points ? s.min_line_length : 0.0},
          {"max", s.max_line_length},
          {"mean", s.mean_line_length}}},
        {"median_spacing", s.median_spacing},
    };
    j["bbox"] = s.bbox.empty() ? nlohmann::json(nullptr)
                               : nlohmann::json{{"min", vec(s.bbox.min)}, {"max", vec(s.bbox.max)}};
    if (s.colors)
        j["color_stats"] = {{"mean", s.mean_color},
                            {"min", s.min_color},
                            {"max", s.max_color},
                            {"distinct", s.distinct_colors},
                            {"distinct_capped_at", 65536}};
    return j;
}

} // namespace colorsurf::pipeline
