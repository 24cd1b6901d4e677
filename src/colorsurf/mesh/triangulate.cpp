// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/triangulate.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/half_edge_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace colorsurf::mesh
{

namespace
{

float dist2(const Vec3f& a, const Vec3f& b)
{
    return (a - b).squaredNorm();
}

// One line of a strip as the walk sees it: its points in walking order. `order` lists the
// global indices of the points the walk uses (all of the line's points, or those left after
// dropping stray runs), `first` is the line's first point (grid cells index from it).
struct LineView
{
    const Vec3f* points;
    const std::uint32_t* order;
    std::uint32_t first;
    std::uint32_t size;
    bool reversed;

    std::uint32_t index(std::uint32_t i) const { return order[reversed ? size - 1 - i : i]; }
    const Vec3f& at(std::uint32_t i) const { return points[index(i)]; }
};

// Runs of fewer points than this between gaps along a line (spikes, stray returns) are left out
// of the shortest-diagonal walk: a far point would pull the walk off its neighbour line and
// leave a hole around it.
constexpr std::uint32_t kMinRun = 3;

// The points of line [b, e) the walk uses, appended to `out`: every point except those in
// runs shorter than kMinRun between steps longer than `limit2` (squared). Returns the count.
std::uint32_t walk_points(const Vec3f* pos, std::uint32_t b, std::uint32_t e, float limit2,
                          std::uint32_t* out)
{
    std::uint32_t n = 0;
    std::uint32_t run = b;
    for (std::uint32_t i = b + 1; i <= e; ++i)
    {
        if (i < e && dist2(pos[i - 1], pos[i]) <= limit2)
            continue;
        // [run, i) is a run between gaps (or line ends).
        if (i - run >= kMinRun || (run == b && i == e))
            for (std::uint32_t k = run; k < i; ++k)
                out[n++] = k;
        run = i;
    }
    return n;
}

// The shortest-diagonal walk between lines p and q (SPEC §7). Calls along_q(i, j) for the
// triangle (p_i, q_j+1, q_j) and along_p(i, j) for (p_i, p_i+1, q_j), in walking order.
template <class AlongQ, class AlongP>
void walk(const LineView& p, const LineView& q, AlongQ&& along_q, AlongP&& along_p)
{
    if (p.size == 0 || q.size == 0)
        return;
    // Start at the closest pair of the two lines' starts; search the first half of each line
    // only, so a line that ends where it began (a closed profile) does not start at its end.
    std::uint32_t j0 = 0;
    float dj = std::numeric_limits<float>::infinity();
    for (std::uint32_t j = 0; j < std::max(1u, q.size / 2); ++j)
        if (const float d = dist2(p.at(0), q.at(j)); d < dj)
            dj = d, j0 = j;
    std::uint32_t i0 = 0;
    float di = std::numeric_limits<float>::infinity();
    for (std::uint32_t i = 0; i < std::max(1u, p.size / 2); ++i)
        if (const float d = dist2(q.at(0), p.at(i)); d < di)
            di = d, i0 = i;
    std::uint32_t i = 0;
    std::uint32_t j = 0;
    if (dj <= di)
        for (; j < j0; ++j)
            along_q(i, j);
    else
        for (; i < i0; ++i)
            along_p(i, j);
    while (i + 1 < p.size && j + 1 < q.size)
    {
        if (dist2(p.at(i), q.at(j + 1)) <= dist2(p.at(i + 1), q.at(j)))
            along_q(i, j++);
        else
            along_p(i++, j);
    }
    for (; j + 1 < q.size; ++j)
        along_q(i, j);
    for (; i + 1 < p.size; ++i)
        along_p(i, j);
}

// True when sample indices rise strictly along the line and most steps are to the next sample:
// a usable grid column. A simplified line keeps its points' indices but not the grid (its
// neighbours are many samples apart), and is stitched by the walk instead.
bool grid_line(const std::vector<std::uint32_t>& sample, std::uint32_t begin, std::uint32_t end)
{
    std::uint32_t unit_steps = 0;
    for (std::uint32_t i = begin + 1; i < end; ++i)
    {
        if (sample[i] <= sample[i - 1])
            return false;
        unit_steps += sample[i] == sample[i - 1] + 1;
    }
    return end - begin < 2 || 2 * unit_steps >= end - begin - 1;
}

struct Limits
{
    float along2;
    float across2;
};

// Emits triangles into a strip's slot of the output, skipping those over the limits or of zero
// area, and winding them the strip's way.
struct StripWriter
{
    const Vec3f* pos;
    Limits limits;
    bool flip;
    Face* out;
    std::size_t count = 0;
    std::size_t long_edges = 0;
    std::size_t degenerate = 0;

    // Triangle (a, b, c) whose edge a-b runs along a line and b-c, c-a across.
    void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c)
    {
        const Vec3f& pa = pos[a];
        const Vec3f& pb = pos[b];
        const Vec3f& pc = pos[c];
        const Vec3f ab = pb - pa;
        const Vec3f ac = pc - pa;
        const float lab = ab.squaredNorm();
        const float lac = ac.squaredNorm();
        const float lbc = dist2(pb, pc);
        if (!(lab <= limits.along2 && lac <= limits.across2 && lbc <= limits.across2))
        {
            ++long_edges;
            return;
        }
        // sin² of the angle at a below 1e-12: collinear or coincident points.
        if (ab.cross(ac).squaredNorm() <= 1e-12f * lab * lac)
        {
            ++degenerate;
            return;
        }
        out[count++] = flip ? Face{a, c, b} : Face{a, b, c};
    }
};

// A strip between two lines walked by shortest diagonal.
void stitch_walk(const LineView& p, const LineView& q, StripWriter& w)
{
    walk(
        p, q,
        // (p_i, q_j+1, q_j): the edge along q is q_j+1 -> q_j.
        [&](std::uint32_t i, std::uint32_t j) { w.emit(q.index(j + 1), q.index(j), p.index(i)); },
        [&](std::uint32_t i, std::uint32_t j) { w.emit(p.index(i), p.index(i + 1), q.index(j)); });
}

// A strip between two grid columns, cell by cell of the scanner's grid (SPEC §7).
void stitch_grid(const LineView& p, const LineView& q, const std::uint32_t* sample, StripWriter& w)
{
    const Vec3f* pos = w.pos;
    std::uint32_t i = 0;
    std::uint32_t j = 0;
    constexpr std::uint32_t none = 0xffffffffu;
    auto corner = [&](const LineView& l, std::uint32_t k, std::uint32_t r)
    { return k < l.size && sample[l.first + k] == r ? l.first + k : none; };
    while (i < p.size && j < q.size)
    {
        const std::uint32_t r = std::min(sample[p.first + i], sample[q.first + j]);
        const std::uint32_t a = corner(p, i, r);
        const std::uint32_t c = corner(q, j, r);
        const std::uint32_t b = corner(p, a != none ? i + 1 : i, r + 1);
        const std::uint32_t d = corner(q, c != none ? j + 1 : j, r + 1);
        const int corners = (a != none) + (b != none) + (c != none) + (d != none);
        if (corners == 4)
        {
            if (dist2(pos[a], pos[d]) <= dist2(pos[b], pos[c]))
            {
                w.emit(d, c, a);
                w.emit(a, b, d);
            }
            else
            {
                w.emit(a, b, c);
                w.emit(d, c, b);
            }
        }
        else if (corners == 3)
        {
            if (a == none)
                w.emit(d, c, b);
            else if (b == none)
                w.emit(d, c, a);
            else if (c == none)
                w.emit(a, b, d);
            else
                w.emit(a, b, c);
        }
        i += a != none;
        j += c != none;
    }
}

// Median of a sample, 0 when empty.
float median(std::vector<float>& v)
{
    if (v.empty())
        return 0.0f;
    auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

LineView line_view(const ScanCloud& cloud, const std::vector<std::uint32_t>& order, std::size_t k,
                   bool reversed, std::uint32_t size = kNoIndex)
{
    const auto [b, e] = cloud.line_range(k);
    return {cloud.positions.data(), order.data() + b, static_cast<std::uint32_t>(b),
            size == kNoIndex ? static_cast<std::uint32_t>(e - b) : size, reversed};
}

Vec3f line_direction(const ScanCloud& cloud, std::size_t k)
{
    const auto [b, e] = cloud.line_range(k);
    const Vec3f d = cloud.positions[e - 1] - cloud.positions[b];
    // A line that ends where it starts: its first half says where it goes.
    if (e - b > 2 &&
        d.squaredNorm() < 1e-12f * dist2(cloud.positions[(b + e) / 2], cloud.positions[b]))
        return cloud.positions[(b + e) / 2] - cloud.positions[b];
    return d;
}

// Median spacing along lines and across them (the rungs of the walk), from up to 64 strips
// spread evenly over the scan.
std::pair<double, double>
strip_spacing(const ScanCloud& cloud, const std::vector<std::uint8_t>& reversed, std::size_t strips)
{
    std::vector<float> along;
    std::vector<float> across;
    const std::size_t lines = cloud.line_count();
    const std::size_t step = std::max<std::size_t>(1, strips / 64);
    std::vector<std::uint32_t> order(cloud.size());
    std::iota(order.begin(), order.end(), 0u);
    for (std::size_t s = 0; s < strips; s += step)
    {
        const LineView p = line_view(cloud, order, s, false);
        const LineView q = line_view(cloud, order, (s + 1) % lines, reversed[s]);
        const std::uint32_t stride = std::max(1u, (p.size + q.size) / 512);
        std::uint32_t n = 0;
        auto rung = [&](std::uint32_t i, std::uint32_t j)
        {
            if (n++ % stride == 0)
                across.push_back(dist2(p.at(i), q.at(j)));
        };
        walk(p, q, rung, rung);
        for (std::uint32_t i = 0; i + 1 < p.size; i += stride)
            along.push_back(dist2(p.at(i), p.at(i + 1)));
    }
    // Along a line the 90th percentile: simplified lines have long chords by design, and
    // those are not gaps.
    float along90 = 0.0f;
    if (!along.empty())
    {
        auto at = along.begin() + std::ptrdiff_t(along.size() * 9 / 10);
        std::nth_element(along.begin(), at, along.end());
        along90 = *at;
    }
    return {std::sqrt(double(along90)), std::sqrt(double(median(across)))};
}

// The direction faces should face at a point (local coordinates), by the rule documented on
// triangulate_scan.
struct Facing
{
    enum Kind
    {
        Towards, // the point `at`
        Away,    // from the point `at`
        Direction,
    } kind;
    Vec3d at;

    Vec3d wanted(const Vec3d& p) const
    {
        switch (kind)
        {
        case Towards:
            return at - p;
        case Away:
            return p - at;
        case Direction:
            break;
        }
        return at;
    }
};

Facing facing_of(const ScanCloud& cloud, const TriangulateParams& params)
{
    if (params.viewpoint)
        return {Facing::Towards, *params.viewpoint - cloud.origin};
    Vec3d centroid = Vec3d::Zero();
    BBox box;
    const std::size_t step = std::max<std::size_t>(1, cloud.size() / 4096);
    std::size_t n = 0;
    for (std::size_t i = 0; i < cloud.size(); i += step, ++n)
    {
        centroid += cloud.positions[i].cast<double>();
        box.add(cloud.positions[i].cast<double>());
    }
    centroid /= double(std::max<std::size_t>(n, 1));
    if (cloud.mode == ScanMode::Translating)
        return {Facing::Direction, Vec3d(0.0, -1.0, 0.0)};
    const Vec3d world_origin = -cloud.origin;
    if (cloud.mode == ScanMode::Unknown &&
        (world_origin.array() < box.min.array() || world_origin.array() > box.max.array()).any())
        return {Facing::Towards, world_origin};
    return {Facing::Away, centroid};
}

} // namespace

std::string_view to_string(Closure closure)
{
    switch (closure)
    {
    case Closure::Open:
        return "open";
    case Closure::Closed:
        return "closed";
    case Closure::Auto:
        break;
    }
    return "auto";
}

TriangulateResult triangulate_scan(const ScanCloud& cloud, const TriangulateParams& params,
                                   const Progress* progress)
{
    validate(cloud);
    if (!std::isfinite(params.max_edge) || params.max_edge < 0.0)
        throw InvalidInput("TriangulateParams.max_edge must be finite and >= 0, not " +
                           std::to_string(params.max_edge));
    const std::size_t lines = cloud.line_count();
    if (lines < 2)
        throw InvalidInput("triangulation needs scan lines, and this cloud has " +
                           std::to_string(lines) +
                           " (an unorganized cloud: read it from a format with lines, e.g. ASC "
                           "with Sendscan, PTX, organized PCD, PLY with scan_line)");

    TriangulateResult result;
    TriangulateStats& st = result.stats;
    st.closed = params.closure == Closure::Closed ||
                (params.closure == Closure::Auto && cloud.mode == ScanMode::Rotating);
    if (lines == 2)
        st.closed = false; // the "seam" would be the same strip again
    const std::size_t strips = st.closed ? lines : lines - 1;
    st.strips = strips;

    const bool grid = params.organized && cloud.has_sample_index();
    std::vector<std::uint8_t> grid_ok(lines, 0);
    if (grid)
        tbb::parallel_for(std::size_t(0), lines,
                          [&](std::size_t k)
                          {
                              const auto [b, e] = cloud.line_range(k);
                              grid_ok[k] =
                                  grid_line(cloud.sample_index, std::uint32_t(b), std::uint32_t(e));
                          });

    auto organized_strip = [&](std::size_t s)
    { return grid && grid_ok[s] && grid_ok[(s + 1) % lines]; };

    // Walking direction of each strip's second line, and each strip's winding so neighbouring
    // strips agree (a shared line must be walked in opposite directions by its two strips).
    // Grid strips follow the sample indices, never reversed.
    std::vector<std::uint8_t> reversed(strips, 0);
    std::vector<std::uint8_t> flip(strips, 0);
    for (std::size_t s = 0; s < strips; ++s)
    {
        const std::size_t k = (s + 1) % lines;
        reversed[s] =
            !organized_strip(s) && line_direction(cloud, s).dot(line_direction(cloud, k)) < 0.0f;
        st.reversed_lines += reversed[s];
        if (s > 0)
            flip[s] = flip[s - 1] ^ reversed[s - 1];
    }

    if (params.max_edge > 0.0)
    {
        st.max_edge_along = st.max_edge_across = params.max_edge;
    }
    else
    {
        const auto [along, across] = strip_spacing(cloud, reversed, strips);
        const double inf = std::numeric_limits<double>::infinity();
        st.max_edge_along = along > 0.0 ? kMaxEdgeSpacingFactor * along : inf;
        // A rung reaches along the neighbour line too: on simplified lines (long chords) it
        // is as long as half a chord, so the limit across is never below two chords.
        st.max_edge_across =
            across > 0.0 ? std::max(kMaxEdgeSpacingFactor * across, 2.0 * along) : inf;
    }
    auto square = [](double v)
    { return std::isinf(v) ? std::numeric_limits<float>::infinity() : float(v * v); };
    const Limits limits{square(st.max_edge_along), square(st.max_edge_across)};

    // The points each line offers the walk (all of them for grid lines, which index by cell).
    std::vector<std::uint32_t> order(cloud.size());
    std::vector<std::uint32_t> walk_size(lines);
    tbb::parallel_for(std::size_t(0), lines,
                      [&](std::size_t k)
                      {
                          const auto [b, e] = cloud.line_range(k);
                          if (grid && grid_ok[k])
                          {
                              std::iota(order.begin() + std::ptrdiff_t(b),
                                        order.begin() + std::ptrdiff_t(e), std::uint32_t(b));
                              walk_size[k] = std::uint32_t(e - b);
                          }
                          else
                              walk_size[k] =
                                  walk_points(cloud.positions.data(), std::uint32_t(b),
                                              std::uint32_t(e), limits.along2, order.data() + b);
                      });

    // Each strip writes into its own slot (a strip makes at most |p| + |q| triangles), then the
    // slots are packed in strip order: the same faces for any thread count.
    std::vector<std::size_t> slot(strips + 1, 0);
    for (std::size_t s = 0; s < strips; ++s)
        slot[s + 1] = slot[s] + cloud.line_size(s) + cloud.line_size((s + 1) % lines);
    std::vector<Face>& faces = result.mesh.faces;
    faces.resize(slot[strips]);
    struct Counts
    {
        std::size_t count, long_edges, degenerate;
        bool organized;
    };
    std::vector<Counts> counts(strips);
    auto stitch = [&](std::size_t s)
    {
        const std::size_t k = (s + 1) % lines;
        const bool organized = organized_strip(s);
        const LineView p = line_view(cloud, order, s, false, organized ? kNoIndex : walk_size[s]);
        const LineView q =
            line_view(cloud, order, k, bool(reversed[s]), organized ? kNoIndex : walk_size[k]);
        StripWriter w{cloud.positions.data(), limits, bool(flip[s]), faces.data() + slot[s]};
        if (organized)
            stitch_grid(p, q, cloud.sample_index.data(), w);
        else
            stitch_walk(p, q, w);
        counts[s] = {w.count, w.long_edges, w.degenerate, organized};
    };
    // Batches of about a million points between progress reports (and cancellation checks).
    std::size_t s0 = 0;
    while (s0 < strips)
    {
        report(progress, "triangulate", slot[s0], slot[strips]);
        std::size_t s1 = s0 + 1;
        while (s1 < strips && slot[s1] - slot[s0] < (std::size_t(1) << 21))
            ++s1;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(s0, s1, 8),
                          [&](const tbb::blocked_range<std::size_t>& r)
                          {
                              for (std::size_t s = r.begin(); s != r.end(); ++s)
                                  stitch(s);
                          });
        s0 = s1;
    }
    std::size_t n = 0;
    for (std::size_t s = 0; s < strips; ++s)
    {
        if (n != slot[s] && counts[s].count > 0)
            std::memmove(static_cast<void*>(faces.data() + n), faces.data() + slot[s],
                         counts[s].count * sizeof(Face));
        n += counts[s].count;
        st.long_edge_skipped += counts[s].long_edges;
        st.degenerate_skipped += counts[s].degenerate;
        st.organized_strips += counts[s].organized;
    }
    faces.resize(n);
    st.triangles = n;

    // Turn the whole mesh towards the viewpoint if most of its area faces away.
    const Facing facing = facing_of(cloud, params);
    double score = 0.0;
    const std::size_t step = std::max<std::size_t>(1, n / 8192);
    for (std::size_t f = 0; f < n; f += step)
    {
        const Vec3d a = cloud.positions[faces[f][0]].cast<double>();
        const Vec3d b = cloud.positions[faces[f][1]].cast<double>();
        const Vec3d c = cloud.positions[faces[f][2]].cast<double>();
        const Vec3d normal = (b - a).cross(c - a);
        const Vec3d wanted = facing.wanted((a + b + c) / 3.0);
        const double len = wanted.norm();
        if (len > 0.0)
            score += normal.dot(wanted) / len;
    }
    if (score < 0.0)
    {
        st.flipped = true;
        tbb::parallel_for(std::size_t(0), n,
                          [&](std::size_t f) { std::swap(faces[f][1], faces[f][2]); });
    }

    result.mesh = to_tri_mesh(cloud, std::move(faces));
    report(progress, "triangulate", slot[strips], slot[strips]);
    return result;
}

} // namespace colorsurf::mesh
