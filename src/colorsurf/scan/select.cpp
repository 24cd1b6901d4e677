// SPDX-License-Identifier: MIT
// Redundant-data deletion (SPEC §2, thesis 3.1). Selection through the view projects every point
// with one 4x4 matrix (view, projection, viewport and the cloud's origin folded together) and
// tests it against the polygon; "visible only" builds the depth buffer from the cloud itself, so
// it needs no OpenGL context and gives the same answer headless and in the viewer.
#include "colorsurf/scan/select.h"

#include "colorsurf/core/cell_index.h"
#include "colorsurf/core/depth_buffer.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/progress_counter.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <span>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>
#include <vector>

namespace colorsurf::scan
{
namespace
{

constexpr std::size_t kGrain = 16'384; // points per TBB task: enough work to beat the overhead

// The largest viewport visible_only takes, so that a camera file with an absurd viewport is an
// error instead of an allocation failure: its buffer holds 20 bytes per pixel of the polygon's
// bounds within the viewport (plus a margin of the point size), 1.25 GiB when the polygon spans
// all of 8192 x 8192.
constexpr std::int64_t kMaxDepthPixels = std::int64_t{8192} * 8192;
constexpr std::size_t kMaxComponentPoints = std::size_t{1} << 29;
// OpenGL implementations cap point sizes around 64 too; larger squares would only cost time.
constexpr int kMaxPointSize = 64;

double cross(const Vec2d& a, const Vec2d& b)
{
    return a.x() * b.y() - a.y() * b.x();
}

// (b - a) × (p - a), the thesis' E × V (eq. 3.3). Every test below uses exactly this expression,
// so the convex and the winding tests agree on which side of an edge a point lies.
double side(const Vec2d& a, const Vec2d& b, const Vec2d& p)
{
    return cross(b - a, p - a);
}

bool within_extent(const Vec2d& a, const Vec2d& b, const Vec2d& p)
{
    return p.x() >= std::min(a.x(), b.x()) && p.x() <= std::max(a.x(), b.x()) &&
           p.y() >= std::min(a.y(), b.y()) && p.y() <= std::max(a.y(), b.y());
}

// The unchecked tests: polygon has >= 3 vertices and p is finite.
bool inside_convex_unchecked(std::span<const Vec2d> polygon, const Vec2d& p)
{
    const std::size_t n = polygon.size();
    bool positive = false;
    bool negative = false;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++)
    {
        const double s = side(polygon[j], polygon[i], p);
        positive = positive || s > 0.0;
        negative = negative || s < 0.0;
        if (positive && negative)
            return false;
    }
    return true;
}

// One edge a -> b of Dan Sunday's winding number: an upward edge counts when p is strictly left
// of it, a downward edge when p is strictly right, with half-open y ranges so that a vertex at
// p's height counts once. Returns true when p lies on the edge (inside, as inside_convex()
// counts it). An edge whose y range misses p.y changes nothing, which EdgeBands relies on.
bool winding_step(const Vec2d& a, const Vec2d& b, const Vec2d& p, int& winding)
{
    const double s = side(a, b, p);
    if (s == 0.0 && within_extent(a, b, p))
        return true;
    if (a.y() <= p.y())
    {
        if (b.y() > p.y() && s > 0.0)
            ++winding;
    }
    else if (b.y() <= p.y() && s < 0.0)
    {
        --winding;
    }
    return false;
}

bool inside_polygon_unchecked(std::span<const Vec2d> polygon, const Vec2d& p)
{
    const std::size_t n = polygon.size();
    int winding = 0;
    for (std::size_t i = 0, j = n - 1; i < n; j = i++)
        if (winding_step(polygon[j], polygon[i], p, winding))
            return true;
    return winding != 0;
}

// The polygon's edges bucketed into horizontal bands, so that a point meets only the edges
// whose y range can hold its y: a lasso of hundreds of vertices costs a few edges per point.
// Bands come from one monotone formula for edge ends and points alike, so an edge whose y range
// holds p.y is always in p's band and the answer is exactly inside_polygon_unchecked()'s.
class EdgeBands
{
public:
    EdgeBands(std::span<const Vec2d> polygon, double y_min, double y_max)
        : y_min_(y_min)
    {
        const std::size_t n = polygon.size();
        // About one band per edge, halved until the copies of long edges stay within 8 n.
        bands_ = std::clamp<std::size_t>(n, 1, 4096);
        for (;; bands_ = std::max<std::size_t>(1, bands_ / 2))
        {
            scale_ = y_max > y_min ? double(bands_) / (y_max - y_min) : 0.0;
            std::size_t total = 0;
            for (std::size_t i = 0, j = n - 1; i < n; j = i++)
                total +=
                    span(polygon[j], polygon[i]).second - span(polygon[j], polygon[i]).first + 1;
            if (total <= 8 * n || bands_ == 1)
                break;
        }
        start_.assign(bands_ + 1, 0);
        for (std::size_t i = 0, j = n - 1; i < n; j = i++)
        {
            const auto [lo, hi] = span(polygon[j], polygon[i]);
            for (std::size_t k = lo; k <= hi; ++k)
                ++start_[k + 1];
        }
        for (std::size_t k = 0; k < bands_; ++k)
            start_[k + 1] += start_[k];
        edges_.resize(start_.back());
        std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
        for (std::size_t i = 0, j = n - 1; i < n; j = i++)
        {
            const auto [lo, hi] = span(polygon[j], polygon[i]);
            for (std::size_t k = lo; k <= hi; ++k)
                edges_[fill[k]++] = {polygon[j], polygon[i]};
        }
    }

    /// p must lie within the polygon's bounding box.
    bool inside(const Vec2d& p) const
    {
        const std::size_t k = band(p.y());
        int winding = 0;
        for (std::size_t e = start_[k]; e < start_[k + 1]; ++e)
            if (winding_step(edges_[e].first, edges_[e].second, p, winding))
                return true;
        return winding != 0;
    }

private:
    std::size_t band(double y) const
    {
        const double t = std::floor((y - y_min_) * scale_);
        return t > 0.0 ? std::min(static_cast<std::size_t>(std::min(t, 1e18)), bands_ - 1) : 0;
    }
    std::pair<std::size_t, std::size_t> span(const Vec2d& a, const Vec2d& b) const
    {
        return {band(std::min(a.y(), b.y())), band(std::max(a.y(), b.y()))};
    }

    double y_min_ = 0.0;
    double scale_ = 0.0;
    std::size_t bands_ = 1;
    std::vector<std::size_t> start_;
    std::vector<std::pair<Vec2d, Vec2d>> edges_;
};

struct Box2
{
    Vec2d min;
    Vec2d max;
    bool contains(const Vec2d& p) const // false for NaN
    {
        return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
    }
};

void validate_polygon_inputs(const Camera& camera, std::span<const Vec2d> polygon,
                             const PolygonSelectParams& params)
{
    if (polygon.size() < 3)
        throw InvalidInput("select_in_polygon: the polygon needs at least 3 vertices, got " +
                           std::to_string(polygon.size()));
    for (std::size_t i = 0; i < polygon.size(); ++i)
        if (!polygon[i].allFinite())
            throw InvalidInput("select_in_polygon: polygon vertex " + std::to_string(i) +
                               " is not finite");
    if (params.point_size < 1 || params.point_size > kMaxPointSize)
        throw InvalidInput("PolygonSelectParams.point_size must be within 1.." +
                           std::to_string(kMaxPointSize) + ", got " +
                           std::to_string(params.point_size));
    if (!(std::isfinite(params.depth_tolerance) && params.depth_tolerance >= 0.0))
        throw InvalidInput("PolygonSelectParams.depth_tolerance must be finite and >= 0, got " +
                           readable_number(params.depth_tolerance));
    if (!camera.view.allFinite() || !camera.projection.allFinite())
        throw InvalidInput("select_in_polygon: the camera's view or projection is not finite");
    const auto& vp = camera.viewport;
    if (vp[2] <= 0 || vp[3] <= 0)
        throw InvalidInput("Camera.viewport must be at least 1x1 pixels, got " +
                           std::to_string(vp[2]) + "x" + std::to_string(vp[3]));
    if (params.visible_only && std::int64_t{vp[2]} * vp[3] > kMaxDepthPixels)
        throw InvalidInput("Camera.viewport " + std::to_string(vp[2]) + "x" +
                           std::to_string(vp[3]) +
                           " is too large for PolygonSelectParams.visible_only (at most " +
                           std::to_string(kMaxDepthPixels) + " pixels)");
}

// Union-find whose root is always the smallest index of its set (a larger root is linked under
// a smaller one), so component labels do not depend on the order of the unions.
class DisjointSets
{
public:
    explicit DisjointSets(std::size_t n)
        : parent_(n)
    {
        for (std::size_t i = 0; i < n; ++i)
            parent_[i] = static_cast<std::uint32_t>(i);
    }

    std::uint32_t find(std::uint32_t i)
    {
        while (parent_[i] != i)
        {
            parent_[i] = parent_[parent_[i]]; // path halving
            i = parent_[i];
        }
        return i;
    }

    void unite(std::uint32_t a, std::uint32_t b)
    {
        a = find(a);
        b = find(b);
        if (a == b)
            return;
        if (a < b)
            parent_[b] = a;
        else
            parent_[a] = b;
    }

private:
    std::vector<std::uint32_t> parent_;
};

// A uniform grid of cubic cells of side `radius`, each split into 8 octants of side radius / 2.
// An octant's diagonal is 0.87 radius, so its points are pairwise connected: a clique that needs
// no distance test, and one close pair joins two whole octants. Cells are numbered in
// lexicographic (x, y, z) order, so the neighbours of successive cells are found by cursors
// that only move forward (a merge join, no hash lookups). CSR form: octant o of cell c holds
// order[start[8c + o] .. start[8c + o + 1]).
class OctantGrid
{
public:
    OctantGrid(const std::vector<Vec3f>& positions, double radius)
    {
        const std::size_t n = positions.size();
        const double inv = 1.0 / radius;
        std::vector<std::uint32_t> bucket_of(n);
        CellIndex index;
        for (std::size_t i = 0; i < n; ++i)
        {
            const Eigen::Vector3d t = positions[i].cast<double>() * inv;
            const Eigen::Vector3d f = t.array().floor();
            // 2t is exact, so floor(2t) - 2 floor(t) is 0 or 1 without rounding surprises.
            const Eigen::Vector3d half = (2.0 * t).array().floor() - 2.0 * f.array();
            const std::uint32_t id =
                index.insert({static_cast<std::int64_t>(f.x()), static_cast<std::int64_t>(f.y()),
                              static_cast<std::int64_t>(f.z())});
            bucket_of[i] =
                8 * id + static_cast<std::uint32_t>(half.x() + 2.0 * half.y() + 4.0 * half.z());
        }
        std::vector<std::uint32_t> sorted(index.cells.size());
        std::iota(sorted.begin(), sorted.end(), 0u);
        std::sort(sorted.begin(), sorted.end(),
                  [&](std::uint32_t a, std::uint32_t b)
                  { return index.cells[a] < index.cells[b]; });
        std::vector<std::uint32_t> rank(sorted.size());
        cells_.resize(sorted.size());
        for (std::size_t k = 0; k < sorted.size(); ++k)
        {
            rank[sorted[k]] = static_cast<std::uint32_t>(k);
            cells_[k] = index.cells[sorted[k]];
        }
        start_.assign(8 * cells_.size() + 1, 0);
        for (auto& k : bucket_of)
        {
            k = 8 * rank[k / 8] + k % 8;
            ++start_[k + 1];
        }
        for (std::size_t k = 0; k + 1 < start_.size(); ++k)
            start_[k + 1] += start_[k];
        order_.resize(n);
        std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
        for (std::size_t i = 0; i < n; ++i)
            order_[fill[bucket_of[i]]++] = static_cast<std::uint32_t>(i);
        occupied_.assign(cells_.size(), 0);
        for (std::size_t k = 0; k + 1 < start_.size(); ++k)
            if (start_[k + 1] > start_[k])
                occupied_[k / 8] |= static_cast<std::uint8_t>(1u << (k % 8));
    }

    /// Bit o set when octant o of cell c holds a point.
    std::uint8_t occupied(std::size_t c) const { return occupied_[c]; }

    std::size_t cell_count() const { return cells_.size(); }
    const Cell& cell(std::size_t c) const { return cells_[c]; }
    std::span<const std::uint32_t> octant(std::size_t c, int o) const
    {
        const std::size_t k = 8 * c + static_cast<std::size_t>(o);
        return {order_.data() + start_[k], order_.data() + start_[k + 1]};
    }

    // Calls f(c, d, offset) once for every unordered pair of occupied neighbouring cells, with
    // d the cell at c + offset and offset lexicographically positive (13 of the 26).
    template <class F>
    void for_each_neighbour_pair(F&& f) const
    {
        // One cursor per row (dx, dy) of forward neighbours; row (0, 0) only holds z + 1.
        constexpr std::array<std::array<int, 2>, 5> kRows{
            {{0, 0}, {0, 1}, {1, -1}, {1, 0}, {1, 1}}};
        std::array<std::size_t, 5> cursor{};
        for (std::size_t c = 0; c < cells_.size(); ++c)
        {
            const Cell& cc = cells_[c];
            for (std::size_t r = 0; r < kRows.size(); ++r)
            {
                const auto [dx, dy] = kRows[r];
                const int dz_min = r == 0 ? 1 : -1;
                const Cell first{cc[0] + dx, cc[1] + dy, cc[2] + dz_min};
                const Cell last{cc[0] + dx, cc[1] + dy, cc[2] + 1};
                std::size_t& k = cursor[r];
                while (k < cells_.size() && cells_[k] < first)
                    ++k;
                for (std::size_t j = k; j < cells_.size() && cells_[j] <= last; ++j)
                    f(c, j, Cell{dx, dy, cells_[j][2] - cc[2]});
            }
        }
    }

private:
    std::vector<Cell> cells_; // sorted
    std::vector<std::uint32_t> start_;
    std::vector<std::uint32_t> order_;
    std::vector<std::uint8_t> occupied_;
};

// near[offset][o]: bit q set when octant q of the cell at `offset` (index (dx+1)*9 + (dy+1)*3 +
// (dz+1)) can hold a point closer than radius to octant o of this cell: the boxes' gap, in
// half cells along each axis max(|2 d + q - o| - 1, 0), is below 2 in length.
std::array<std::array<std::uint8_t, 8>, 27> near_octants()
{
    std::array<std::array<std::uint8_t, 8>, 27> near{};
    for (int off = 0; off < 27; ++off)
    {
        const std::array<int, 3> d{off / 9 - 1, off / 3 % 3 - 1, off % 3 - 1};
        for (int o = 0; o < 8; ++o)
            for (int q = 0; q < 8; ++q)
            {
                int gap2 = 0;
                for (std::size_t axis = 0; axis < 3; ++axis)
                {
                    const int g = std::abs(2 * d[axis] + ((q >> axis) & 1) - ((o >> axis) & 1)) - 1;
                    gap2 += g > 0 ? g * g : 0;
                }
                if (gap2 < 4)
                    near[static_cast<std::size_t>(off)][static_cast<std::size_t>(o)] |=
                        static_cast<std::uint8_t>(1u << q);
            }
    }
    return near;
}

} // namespace

bool is_convex(std::span<const Vec2d> polygon)
{
    // Consecutive duplicates (a double click, or the first vertex repeated at the end) are not
    // edges; drop them so they neither count as turns nor break the sign test.
    std::vector<Vec2d> v;
    v.reserve(polygon.size());
    for (const Vec2d& p : polygon)
    {
        if (!p.allFinite())
            return false;
        if (v.empty() || p != v.back())
            v.push_back(p);
    }
    while (v.size() > 1 && v.back() == v.front())
        v.pop_back();
    const std::size_t n = v.size();
    if (n < 3)
        return false;
    int sign = 0;
    double turning = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
        const Vec2d e1 = v[(i + 1) % n] - v[i];
        const Vec2d e2 = v[(i + 2) % n] - v[(i + 1) % n];
        const double turn = cross(e1, e2);
        if (turn == 0.0)
        {
            if (e1.dot(e2) < 0.0)
                return false; // the outline doubles back on itself
            continue;         // collinear vertex: allowed
        }
        const int s = turn > 0.0 ? 1 : -1;
        if (sign == 0)
            sign = s;
        else if (s != sign)
            return false;
        turning += std::atan2(turn, e1.dot(e2));
    }
    // Same-signed turns alone also admit star polygons (a pentagram turns by 4π): a convex
    // outline winds exactly once, 2π, and the next possible total is 4π.
    return sign != 0 && std::abs(turning) < 3.0 * std::numbers::pi;
}

bool inside_convex(std::span<const Vec2d> polygon, const Vec2d& p)
{
    if (polygon.size() < 3 || !p.allFinite())
        return false;
    return inside_convex_unchecked(polygon, p);
}

bool inside_polygon(std::span<const Vec2d> polygon, const Vec2d& p)
{
    if (polygon.size() < 3 || !p.allFinite())
        return false;
    return inside_polygon_unchecked(polygon, p);
}

Selection select_in_polygon(const ScanCloud& cloud, const Camera& camera,
                            std::span<const Vec2d> polygon_pixels,
                            const PolygonSelectParams& params, const Progress* progress)
{
    validate_polygon_inputs(camera, polygon_pixels, params);
    validate(cloud);

    std::vector<Vec2d> polygon;
    polygon.reserve(polygon_pixels.size());
    Box2 bounds{Vec2d::Constant(std::numeric_limits<double>::infinity()),
                Vec2d::Constant(-std::numeric_limits<double>::infinity())};
    for (const Vec2d& px : polygon_pixels)
    {
        polygon.push_back(camera.mouse_to_window(px.x(), px.y()));
        bounds.min = bounds.min.cwiseMin(polygon.back());
        bounds.max = bounds.max.cwiseMax(polygon.back());
    }
    const bool convex = is_convex(polygon);
    std::optional<EdgeBands> bands;
    if (!convex)
        bands.emplace(polygon, bounds.min.y(), bounds.max.y());
    const Projector projector(camera, cloud.origin);
    const std::size_t n = cloud.size();
    Selection selected(n, 0);
    // One pass over the points, two with the depth buffer.
    detail::ProgressCounter counter(progress, "select_in_polygon", params.visible_only ? 2 * n : n);

    auto inside = [&](const Projected& q)
    {
        if (!q.front || !bounds.contains(q.window))
            return false;
        return convex ? inside_convex_unchecked(polygon, q.window) : bands->inside(q.window);
    };

    if (!params.visible_only)
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                          [&](const tbb::blocked_range<std::size_t>& range)
                          {
                              for (std::size_t i = range.begin(); i < range.end(); ++i)
                                  selected[i] = inside(project(projector, cloud.positions[i]));
                              counter.add(range.size());
                          });
        counter.finish();
        return selected;
    }

    // Only points in the viewport can be selected, inside the polygon's bounds: the buffer
    // covers those pixels, the squares that can cover them (size / 2 pixels on) and the points
    // that shape those squares' slopes (size / 2 + 1 more).
    const auto& vp = camera.viewport;
    const double lo_x = std::max(0.0, std::floor(bounds.min.x() - vp[0]));
    const double lo_y = std::max(0.0, std::floor(bounds.min.y() - vp[1]));
    const double hi_x = std::min(double(vp[2] - 1), std::floor(bounds.max.x() - vp[0]));
    const double hi_y = std::min(double(vp[3] - 1), std::floor(bounds.max.y() - vp[1]));
    if (!(lo_x <= hi_x && lo_y <= hi_y))
    {
        counter.finish();
        return selected; // the polygon misses the viewport
    }
    const int margin = 2 * (params.point_size / 2) + 2;
    const PixelRect rect{static_cast<int>(lo_x) - margin, static_cast<int>(lo_y) - margin,
                         static_cast<int>(hi_x - lo_x) + 1 + 2 * margin,
                         static_cast<int>(hi_y - lo_y) + 1 + 2 * margin};
    // The default tolerance is 2 s plus each square's own slope (VisibilityBuffer): a surface
    // seen at a grazing angle tolerates its own steepness up to its silhouette, while a flat
    // surface hides what lies more than 2 s behind it. An explicit tolerance is taken as is.
    const bool explicit_tolerance = params.depth_tolerance > 0.0;
    const VisibilityBuffer::Tolerance tolerance{
        .base = explicit_tolerance ? params.depth_tolerance : 2.0 * median_spacing(cloud),
        .follow_slope = !explicit_tolerance};
    VisibilityBuffer buffer(camera, params.point_size, rect, tolerance);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t i = range.begin(); i < range.end(); ++i)
                          {
                              const Projected q = project(projector, cloud.positions[i]);
                              if (q.front && q.in_depth)
                                  buffer.add(q.window, static_cast<float>(q.depth));
                          }
                          counter.add(range.size());
                      });
    buffer.finish();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t i = range.begin(); i < range.end(); ++i)
                          {
                              const Projected q = project(projector, cloud.positions[i]);
                              // The point's depth goes through float as it did into the buffer,
                              // so the nearest point of a pixel always passes.
                              selected[i] = q.in_depth && inside(q) && q.window.x() >= vp[0] &&
                                            q.window.x() < vp[0] + vp[2] && q.window.y() >= vp[1] &&
                                            q.window.y() < vp[1] + vp[3] &&
                                            buffer.visible(q.window, static_cast<float>(q.depth));
                          }
                          counter.add(range.size());
                      });
    counter.finish();
    return selected;
}

Selection select_lines(const ScanCloud& cloud, std::span<const std::uint32_t> lines)
{
    validate(cloud);
    for (std::uint32_t k : lines)
        if (k >= cloud.line_count())
            throw InvalidInput("select_lines: line index " + std::to_string(k) +
                               " is out of range, the cloud has " +
                               std::to_string(cloud.line_count()) + " lines");
    Selection selected(cloud.size(), 0);
    for (std::uint32_t k : lines)
    {
        const auto [begin, end] = cloud.line_range(k);
        std::fill(selected.begin() + static_cast<std::ptrdiff_t>(begin),
                  selected.begin() + static_cast<std::ptrdiff_t>(end), std::uint8_t{1});
    }
    return selected;
}

Selection select_broken_lines(const ScanCloud& cloud, const BrokenLineParams& params)
{
    if (!(std::isfinite(params.min_length) && params.min_length >= 0.0))
        throw InvalidInput("BrokenLineParams.min_length must be finite and >= 0, got " +
                           readable_number(params.min_length));
    if (!(params.min_share >= 0.0 && params.min_share < 1.0))
        throw InvalidInput("BrokenLineParams.min_share must be in [0, 1), got " +
                           readable_number(params.min_share));
    validate(cloud);
    const std::size_t lines = cloud.line_count();
    std::vector<double> length(lines, 0.0);
    std::vector<std::size_t> points(lines);
    for (std::size_t k = 0; k < lines; ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        points[k] = end - begin;
        for (std::size_t i = begin + 1; i < end; ++i)
            length[k] += (cloud.positions[i] - cloud.positions[i - 1]).cast<double>().norm();
    }
    auto median_of = [](auto values)
    {
        const auto mid = values.begin() + std::ptrdiff_t(values.size() / 2);
        std::nth_element(values.begin(), mid, values.end());
        return double(*mid);
    };
    double min_points = params.min_points;
    double min_length = params.min_length;
    if (params.min_share > 0.0 && lines > 1)
    {
        min_points = std::max(min_points, params.min_share * median_of(points));
        min_length = std::max(min_length, params.min_share * median_of(length));
    }
    Selection selected(cloud.size(), 0);
    for (std::size_t k = 0; k < lines; ++k)
        if (double(points[k]) < min_points || length[k] < min_length)
        {
            const auto [begin, end] = cloud.line_range(k);
            std::fill(selected.begin() + static_cast<std::ptrdiff_t>(begin),
                      selected.begin() + static_cast<std::ptrdiff_t>(end), std::uint8_t{1});
        }
    return selected;
}

Selection select_in_box(const ScanCloud& cloud, const BBox& box)
{
    if (box.min.hasNaN() || box.max.hasNaN())
        throw InvalidInput("select_in_box: the box has a NaN coordinate");
    validate(cloud);
    Selection selected(cloud.size(), 0);
    if (box.empty())
        return selected;
    // Shift the box into the stored frame once instead of adding the origin to every point.
    const Vec3d lo = box.min - cloud.origin;
    const Vec3d hi = box.max - cloud.origin;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), kGrain),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t i = range.begin(); i < range.end(); ++i)
                          {
                              const Vec3d p = cloud.positions[i].cast<double>();
                              selected[i] = (p.array() >= lo.array()).all() &&
                                            (p.array() <= hi.array()).all();
                          }
                      });
    return selected;
}

Selection select_halfspace(const ScanCloud& cloud, const Vec3d& point, const Vec3d& normal)
{
    if (!point.allFinite())
        throw InvalidInput("select_halfspace: the plane's point is not finite");
    if (!normal.allFinite() || normal.isZero(0.0))
        throw InvalidInput(
            "select_halfspace: the plane's normal must be finite and non-zero, got (" +
            readable_number(normal.x()) + ", " + readable_number(normal.y()) + ", " +
            readable_number(normal.z()) + ")");
    validate(cloud);
    // n · (origin + p - point) > 0  <=>  n · p > n · (point - origin), computed once.
    const double offset = normal.dot(point - cloud.origin);
    Selection selected(cloud.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.size(), kGrain),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t i = range.begin(); i < range.end(); ++i)
                              selected[i] = normal.dot(cloud.positions[i].cast<double>()) > offset;
                      });
    return selected;
}

double component_radius(const ScanCloud& cloud, const ComponentParams& params)
{
    if (params.radius > 0.0)
        return params.radius;
    const SamplingScale scale = cloud.line_count() > 1 ? sampling_scale(cloud) : SamplingScale{};
    if (!scale.scanner || cloud.empty())
        return 3.0 * median_spacing(cloud);
    const std::size_t step = std::max<std::size_t>(1, cloud.size() / 20000);
    std::vector<float> ranges;
    for (std::size_t i = 0; i < cloud.size(); i += step)
        ranges.push_back((cloud.positions[i] - *scale.scanner).norm());
    const auto at = ranges.begin() + std::ptrdiff_t(ranges.size() * 95 / 100);
    std::nth_element(ranges.begin(), at, ranges.end());
    return 3.0 * scale.along.at(*at);
}

Selection select_small_components(const ScanCloud& cloud, const ComponentParams& params,
                                  const Progress* progress)
{
    if (!(std::isfinite(params.radius) && params.radius >= 0.0))
        throw InvalidInput("ComponentParams.radius must be finite and >= 0, got " +
                           readable_number(params.radius));
    validate(cloud);
    const std::size_t n = cloud.size();
    if (n > kMaxComponentPoints) // the grid numbers octants 8 * cell + o in 32 bits
        throw InvalidInput("select_small_components: at most " +
                           std::to_string(kMaxComponentPoints) + " points, got " +
                           std::to_string(n));
    Selection selected(n, 0);
    if (n <= params.keep_largest)
        return selected; // every point is in one of the kept components
    const double radius = component_radius(cloud, params);
    if (!(radius > 0.0))
        throw InvalidInput("ComponentParams.radius = 0 asks for 3 x the point spacing, "
                           "which is 0 for this cloud; give a radius");
    BBox box;
    for (const Vec3f& p : cloud.positions)
        box.add(p.cast<double>());
    const double reach = std::max(box.min.cwiseAbs().maxCoeff(), box.max.cwiseAbs().maxCoeff());
    if (reach / radius > 1e15) // grid coordinates must stay exact in double and fit int64
        throw InvalidInput("ComponentParams.radius = " + readable_number(radius) +
                           " is too small for coordinates as large as " + readable_number(reach));

    const OctantGrid grid(cloud.positions, radius);
    // Cells (counted by cell), then the joins between cells (reported when done), then labels.
    const std::size_t cells = grid.cell_count();
    detail::ProgressCounter counter(progress, "select_small_components", 3 * cells);
    const double r2 = radius * radius;
    DisjointSets sets(n);
    // Joins two octants, each a clique in one set: nothing to do when they share it already,
    // and the first close pair suffices otherwise.
    auto join = [&](std::span<const std::uint32_t> a, std::span<const std::uint32_t> b)
    {
        if (sets.find(a[0]) == sets.find(b[0]))
            return;
        for (const std::uint32_t i : a)
        {
            const Vec3d pa = cloud.positions[i].cast<double>();
            for (const std::uint32_t j : b)
                if ((cloud.positions[j].cast<double>() - pa).squaredNorm() < r2)
                {
                    sets.unite(i, j);
                    return;
                }
        }
    };
    // Within a cell: unions touch only the cell's own points, so cells run in parallel, and
    // the partition (hence every label, the smallest index of its set) cannot depend on order.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, grid.cell_count(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t c = range.begin(); c < range.end(); ++c)
                          {
                              for (int o = 0; o < 8; ++o)
                              {
                                  const auto pts = grid.octant(c, o);
                                  for (std::size_t k = 1; k < pts.size(); ++k)
                                      sets.unite(pts[0], pts[k]);
                              }
                              // Octants of one cell are at most a cell diagonal apart: test all.
                              const unsigned occupied = grid.occupied(c);
                              for (unsigned a = occupied; a != 0; a &= a - 1)
                                  for (unsigned b = a & (a - 1); b != 0; b &= b - 1)
                                      join(grid.octant(c, std::countr_zero(a)),
                                           grid.octant(c, std::countr_zero(b)));
                          }
                          counter.add(range.size());
                      });
    // Between cells, serially: only octant pairs that can hold points closer than radius.
    const auto near = near_octants();
    grid.for_each_neighbour_pair(
        [&](std::size_t c, std::size_t d, const Cell& offset)
        {
            const auto& near_of = near[static_cast<std::size_t>(
                (offset[0] + 1) * 9 + (offset[1] + 1) * 3 + (offset[2] + 1))];
            const unsigned there = grid.occupied(d);
            for (unsigned here = grid.occupied(c); here != 0; here &= here - 1)
            {
                const int o = std::countr_zero(here);
                for (unsigned q = near_of[static_cast<std::size_t>(o)] & there; q != 0; q &= q - 1)
                    join(grid.octant(c, o), grid.octant(d, std::countr_zero(q)));
            }
        });

    report(progress, "select_small_components", 2 * cells, 3 * cells);
    // Components by size, ties to the one holding the smaller index (its root).
    std::vector<std::uint32_t> root(n);
    std::vector<std::uint32_t> size(n, 0);
    for (std::size_t i = 0; i < n; ++i)
    {
        root[i] = sets.find(static_cast<std::uint32_t>(i));
        ++size[root[i]];
    }
    std::vector<std::uint32_t> roots;
    for (std::size_t i = 0; i < n; ++i)
        if (root[i] == i)
            roots.push_back(static_cast<std::uint32_t>(i));
    const std::size_t kept = std::min<std::size_t>(params.keep_largest, roots.size());
    std::partial_sort(roots.begin(), roots.begin() + static_cast<std::ptrdiff_t>(kept), roots.end(),
                      [&](std::uint32_t a, std::uint32_t b)
                      { return size[a] != size[b] ? size[a] > size[b] : a < b; });
    std::vector<std::uint8_t> keep(n, 0);
    for (std::size_t k = 0; k < kept; ++k)
        keep[roots[k]] = 1;
    for (std::size_t i = 0; i < n; ++i)
        selected[i] = !keep[root[i]];
    counter.finish();
    return selected;
}

} // namespace colorsurf::scan
