// SPDX-License-Identifier: MIT
#include "colorsurf/scan/organize.h"

#include "colorsurf/core/kd_tree.h"
#include "colorsurf/core/line_breaks.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <vector>

namespace colorsurf::scan
{

namespace
{

constexpr double kPi = std::numbers::pi;
constexpr std::size_t kSpacingSamples = 20'000;
constexpr std::size_t kNeighbours = 8;

Vec3d unit_or_throw(const Vec3d& v, const char* key)
{
    const double n = v.norm();
    if (!(n > 0.0) || !std::isfinite(n))
        throw InvalidParameter(std::string("OrganizeParams.") + key +
                               " must be a finite non-zero "
                               "vector");
    return v / n;
}

// The grid coordinates of one visible point: s along the samples of a line, l across the lines.
struct GridPoint
{
    double s, l;
    float range;
    std::uint32_t index;
};

// The median of the nearest neighbour's offset mostly along each coordinate (|ds| > 2 |dl| for
// s), over an evenly spread sample: the lattice pitch of a regular grid, the typical spacing of
// any other. 0 for a coordinate no neighbour runs along.
std::array<double, 2> pitches(const std::vector<GridPoint>& points, const Progress* progress)
{
    // Centred floats: the tree's coordinates keep the offsets' precision.
    double cs = 0.0, cl = 0.0;
    for (const GridPoint& p : points)
    {
        cs += p.s;
        cl += p.l;
    }
    cs /= double(points.size());
    cl /= double(points.size());
    std::vector<Vec3f> xy(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
        xy[i] = Vec3f(float(points[i].s - cs), float(points[i].l - cl), 0.0f);
    const PointsAdaptor adaptor{xy};
    const auto tree = build_kd_tree(adaptor);
    report(progress, "organize", 1, 4);
    const std::size_t n = std::min(points.size(), kSpacingSamples);
    std::vector<double> along_s(n, -1.0), along_l(n, -1.0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          std::array<std::uint32_t, kNeighbours + 1> idx{};
                          std::array<float, kNeighbours + 1> d2{};
                          for (std::size_t k = r.begin(); k != r.end(); ++k)
                          {
                              const std::size_t i = k * points.size() / n;
                              const std::size_t found = tree->knnSearch(
                                  xy[i].data(), kNeighbours + 1, idx.data(), d2.data());
                              for (std::size_t j = 0; j < found; ++j)
                              {
                                  const double ds = std::abs(points[idx[j]].s - points[i].s);
                                  const double dl = std::abs(points[idx[j]].l - points[i].l);
                                  if (ds > 2.0 * dl && along_s[k] < 0.0)
                                      along_s[k] = ds;
                                  if (dl > 2.0 * ds && along_l[k] < 0.0)
                                      along_l[k] = dl;
                              }
                          }
                      });
    std::array<double, 2> out{0.0, 0.0};
    for (int axis = 0; axis < 2; ++axis)
    {
        std::vector<double>& v = axis == 0 ? along_s : along_l;
        v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !(x > 0.0); }), v.end());
        if (v.empty())
            continue;
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
        out[std::size_t(axis)] = v[v.size() / 2];
    }
    return out;
}

// The offset that puts a lattice of this pitch on the cells' centres: the circular mean of the
// coordinates' phases.
double phase(const std::vector<GridPoint>& points, double pitch, bool along_s)
{
    double c = 0.0, s = 0.0;
    const std::size_t step = std::max<std::size_t>(1, points.size() / (4 * kSpacingSamples));
    for (std::size_t i = 0; i < points.size(); i += step)
    {
        const double x = along_s ? points[i].s : points[i].l;
        const double a = 2.0 * kPi * (x / pitch - std::floor(x / pitch));
        c += std::cos(a);
        s += std::sin(a);
    }
    return std::atan2(s, c) / (2.0 * kPi) * pitch;
}

// Which world axis is least aligned with `axis`, made perpendicular to it.
Vec3d perpendicular(const Vec3d& axis)
{
    Vec3d best = Vec3d::UnitX();
    for (const Vec3d& e : std::array<Vec3d, 3>{Vec3d::UnitX(), Vec3d::UnitY(), Vec3d::UnitZ()})
        if (std::abs(e.dot(axis)) < std::abs(best.dot(axis)))
            best = e;
    return (best - best.dot(axis) * axis).normalized();
}

} // namespace

OrganizeResult organize(const ScanCloud& cloud, const OrganizeParams& params,
                        const Progress* progress)
{
    OrganizeParams p = params;
    check_param_limits(p, "OrganizeParams");
    if (!p.viewpoint)
        throw InvalidParameter("OrganizeParams.viewpoint is needed: the sensor's position (a "
                               "PCD's VIEWPOINT, or given)");
    if (!p.viewpoint->allFinite())
        throw InvalidParameter("OrganizeParams.viewpoint must be finite");
    validate(cloud);
    report(progress, "organize", 0, 4);
    const Vec3d eye = *p.viewpoint - cloud.origin;
    OrganizeResult out;
    OrganizeStats& st = out.stats;

    // The rays, and the view direction.
    const std::size_t n = cloud.size();
    std::vector<Vec3d> ray(n);
    Vec3d mean = Vec3d::Zero();
    for (std::size_t i = 0; i < n; ++i)
    {
        ray[i] = cloud.positions[i].cast<double>() - eye;
        const double r = ray[i].norm();
        if (r > 0.0)
            mean += ray[i] / r;
    }
    const bool all_round = !(mean.norm() > 1e-9 * double(std::max<std::size_t>(n, 1)));
    const Vec3d forward = p.direction ? unit_or_throw(*p.direction, "direction")
                          : all_round ? Vec3d::UnitZ()
                                      : Vec3d(mean.normalized());
    SensorModel model = p.model;
    if (model == SensorModel::Auto)
    {
        const double cos_max = std::cos(kMaxFrameAngleDeg * kPi / 180.0);
        bool frame = !all_round;
        for (std::size_t i = 0; i < n && frame; ++i)
        {
            const double r = ray[i].norm();
            frame = !(r > 0.0) || ray[i].dot(forward) >= cos_max * r;
        }
        model = frame ? SensorModel::Pinhole : SensorModel::Spherical;
    }
    st.model = model;

    // The grid coordinates of each visible point.
    std::vector<GridPoint> grid;
    grid.reserve(n);
    if (model == SensorModel::Pinhole)
    {
        Vec3d up = p.up ? unit_or_throw(*p.up, "up")
                        : (std::abs(forward.z()) > std::cos(kPi / 4) ? Vec3d(-Vec3d::UnitY())
                                                                     : Vec3d::UnitZ());
        Vec3d down = -(up - up.dot(forward) * forward);
        if (!(down.norm() > 1e-6))
            throw InvalidParameter("OrganizeParams.up must not be parallel to the view direction");
        down.normalize();
        const Vec3d right = down.cross(forward);
        st.direction = forward;
        for (std::size_t i = 0; i < n; ++i)
        {
            const double z = ray[i].dot(forward);
            if (!(z > 1e-12 * ray[i].norm()) || !std::isfinite(z))
            {
                ++st.unseen;
                continue;
            }
            grid.push_back({ray[i].dot(right) / z, ray[i].dot(down) / z, float(ray[i].norm()),
                            std::uint32_t(i)});
        }
    }
    else
    {
        const Vec3d axis = p.up ? unit_or_throw(*p.up, "up") : Vec3d::UnitZ();
        const Vec3d e1 = perpendicular(axis);
        const Vec3d e2 = axis.cross(e1);
        st.direction = axis;
        for (std::size_t i = 0; i < n; ++i)
        {
            const double r = ray[i].norm();
            if (!(r > 0.0) || !std::isfinite(r))
            {
                ++st.unseen;
                continue;
            }
            const double x = ray[i].dot(e1), y = ray[i].dot(e2);
            // Samples go up a profile (elevation), lines round the axis (azimuth).
            grid.push_back({std::atan2(ray[i].dot(axis), std::hypot(x, y)), std::atan2(y, x),
                            float(r), std::uint32_t(i)});
        }
        // The seam in the middle of the widest empty sector, so a part scan is not cut in two.
        if (grid.size() > 1)
        {
            std::vector<double> az(grid.size());
            for (std::size_t i = 0; i < grid.size(); ++i)
                az[i] = grid[i].l;
            std::sort(az.begin(), az.end());
            double gap = az.front() + 2.0 * kPi - az.back(), seam = az.back() + 0.5 * gap;
            for (std::size_t i = 1; i < az.size(); ++i)
                if (az[i] - az[i - 1] > gap)
                {
                    gap = az[i] - az[i - 1];
                    seam = az[i - 1] + 0.5 * gap;
                }
            for (GridPoint& g : grid)
            {
                g.l -= seam;
                g.l -= 2.0 * kPi * std::floor(g.l / (2.0 * kPi));
            }
        }
    }
    if (grid.empty())
        throw InvalidInput("organize: no point is visible from the viewpoint (" +
                           std::to_string(st.unseen) + " at it or behind the frame)");

    // The cell of each coordinate: given, or the points' spacing along it.
    std::array<double, 2> pitch{0.0, 0.0};
    if (p.step_deg > 0.0)
    {
        const double a = p.step_deg * kPi / 180.0;
        pitch[0] = pitch[1] = model == SensorModel::Pinhole ? std::tan(a) : a;
    }
    else
    {
        pitch = pitches(grid, progress);
        if (!(pitch[0] > 0.0))
            pitch[0] = pitch[1];
        if (!(pitch[1] > 0.0))
            pitch[1] = pitch[0];
        if (!(pitch[0] > 0.0))
            throw InvalidInput("organize: the points show no angular spacing from the viewpoint "
                               "(all on one ray?); give OrganizeParams.step_deg");
    }
    for (int k = 0; k < 2; ++k)
        st.step_deg[k] = (model == SensorModel::Pinhole ? std::atan(pitch[std::size_t(k)])
                                                        : pitch[std::size_t(k)]) *
                         180.0 / kPi;
    report(progress, "organize", 2, 4);

    // Cell indices; the grid spans them from their minimum.
    const double phase_s = phase(grid, pitch[0], true);
    const double phase_l = phase(grid, pitch[1], false);
    std::vector<std::int64_t> col(n), row(n);
    std::int64_t col_min = INT64_MAX, col_max = INT64_MIN, row_min = INT64_MAX, row_max = INT64_MIN;
    for (const GridPoint& g : grid)
    {
        const double c = std::floor((g.s - phase_s) / pitch[0] + 0.5);
        const double r = std::floor((g.l - phase_l) / pitch[1] + 0.5);
        if (!(std::abs(c) < 4e18 && std::abs(r) < 4e18))
            throw TooLarge("OrganizeParams.step_deg", "step_deg",
                           "the grid would span more cells than can be indexed");
        col[g.index] = std::int64_t(c);
        row[g.index] = std::int64_t(r);
        col_min = std::min(col_min, col[g.index]);
        col_max = std::max(col_max, col[g.index]);
        row_min = std::min(row_min, row[g.index]);
        row_max = std::max(row_max, row[g.index]);
    }
    st.columns = std::size_t(col_max - col_min + 1);
    st.rows = std::size_t(row_max - row_min + 1);
    if (col_max - col_min >= std::int64_t(kMaxCloudPoints))
        throw TooLarge("OrganizeParams.step_deg", "step_deg",
                       std::to_string(st.columns) +
                           " columns are more than a sample index holds: the cell is too small "
                           "for the points' spread");

    // Grid order: by row, column, then range; the first of each cell is kept.
    tbb::parallel_sort(grid.begin(), grid.end(),
                       [&](const GridPoint& a, const GridPoint& b)
                       {
                           if (row[a.index] != row[b.index])
                               return row[a.index] < row[b.index];
                           if (col[a.index] != col[b.index])
                               return col[a.index] < col[b.index];
                           if (a.range != b.range)
                               return a.range < b.range;
                           return a.index < b.index;
                       });
    report(progress, "organize", 3, 4);
    std::vector<std::uint32_t> order;
    order.reserve(grid.size());
    ScanCloud& o = out.cloud;
    o.line_offsets.clear();
    o.line_offsets.push_back(0);
    for (std::size_t k = 0; k < grid.size(); ++k)
    {
        const std::uint32_t i = grid[k].index;
        if (k > 0)
        {
            const std::uint32_t prev = grid[k - 1].index;
            if (row[prev] == row[i] && col[prev] == col[i])
            {
                ++st.merged;
                continue;
            }
            if (row[prev] != row[i])
                o.line_offsets.push_back(std::uint32_t(order.size()));
        }
        order.push_back(i);
    }
    o.line_offsets.push_back(std::uint32_t(order.size()));
    gather_vertices(o, cloud, order);
    o.sample_index.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        o.sample_index[k] = std::uint32_t(col[order[k]] - col_min);
    o.mode = ScanMode::Unknown;
    o.origin = cloud.origin;
    // The breaks found on the organized points, as a reader's frame has them, seen from the
    // sensor: judged in a copy whose world origin is the viewpoint (core scanner_position).
    o.line_break.clear();
    {
        ScanCloud seen;
        seen.positions.resize(o.size());
        for (std::size_t k = 0; k < o.size(); ++k)
            seen.positions[k] = (o.positions[k].cast<double>() - eye).cast<float>();
        seen.sample_index = o.sample_index;
        seen.line_offsets = o.line_offsets;
        o.line_break = find_line_breaks(seen);
    }
    st.cells = order.size();
    st.lines = o.line_count();
    report(progress, "organize", 4, 4);
    return out;
}

} // namespace colorsurf::scan
