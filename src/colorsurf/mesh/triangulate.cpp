// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/triangulate.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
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
// `metric` is what the walk measures its diagonals on: where the points are seen from the
// scanner, which range noise does not reach (on noisy far points 3D diagonals would choose at
// random and the walk drift off its neighbour line, and a spike would drag it along).
struct LineView
{
    const Vec3f* points;
    const Vec3f* metric;
    const std::uint32_t* order;
    std::uint32_t first;
    std::uint32_t size;
    bool reversed;

    std::uint32_t index(std::uint32_t i) const { return order[reversed ? size - 1 - i : i]; }
    const Vec3f& at(std::uint32_t i) const { return points[index(i)]; }
    const Vec3f& measured(std::uint32_t i) const { return metric[index(i)]; }
};

// Runs of fewer points than this between line breaks (a stray return between two jumps) are
// left out of the shortest-diagonal walk: a lone far point would pull the walk off its
// neighbour line and leave a hole around it. Two points are kept: after simplification they
// may stand for a long run (spikes are no breaks, so they do not make runs).
constexpr std::uint32_t kMinRun = 2;

// A line with fewer points than this share of the median line's (or than kMinLinePoints) is a
// stray line (a few returns off the object): strips skip it, so it is neither stitched to its
// neighbours nor, at a rotating scan's seam, to the first line.
constexpr double kStrayLineShare = 0.05;
constexpr std::uint32_t kMinLinePoints = 3;

// The points of line [b, e) the walk uses, appended to `out`: every point except those in
// runs shorter than kMinRun between line breaks. Returns the count.
std::uint32_t walk_points(const std::uint8_t* breaks, std::uint32_t b, std::uint32_t e,
                          std::uint32_t* out)
{
    std::uint32_t n = 0;
    std::uint32_t run = b;
    for (std::uint32_t i = b + 1; i <= e; ++i)
    {
        if (i < e && !breaks[i])
            continue;
        // [run, i) is a run between breaks (or line ends).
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
        if (const float d = dist2(p.measured(0), q.measured(j)); d < dj)
            dj = d, j0 = j;
    std::uint32_t i0 = 0;
    float di = std::numeric_limits<float>::infinity();
    for (std::uint32_t i = 0; i < std::max(1u, p.size / 2); ++i)
        if (const float d = dist2(q.measured(0), p.measured(i)); d < di)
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
        if (dist2(p.measured(i), q.measured(j + 1)) <= dist2(p.measured(i + 1), q.measured(j)))
            along_q(i, j++);
        else
            along_p(i++, j);
    }
    for (; j + 1 < q.size; ++j)
        along_q(i, j);
    for (; i + 1 < p.size; ++i)
        along_p(i, j);
}

// True when sample indices rise strictly along the line and every step is to the next sample
// or a line break (missing samples): a grid column as scanned. A simplified line keeps its
// points' indices but not the grid (removed points are no gap), and is stitched by the walk.
bool grid_line(const std::vector<std::uint32_t>& sample, const std::uint8_t* breaks,
               std::uint32_t begin, std::uint32_t end)
{
    for (std::uint32_t i = begin + 1; i < end; ++i)
        if (sample[i] <= sample[i - 1] || (sample[i] != sample[i - 1] + 1 && !breaks[i]))
            return false;
    return true;
}

float point_segment_dist2(const Vec3f& c, const Vec3f& a, const Vec3f& b)
{
    const Vec3f ab = b - a;
    const float len2 = ab.squaredNorm();
    const float t = len2 > 0.0f ? std::clamp((c - a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
    return dist2(c, a + t * ab);
}

// Squared distance from x to the polyline of a line [lo, hi) around its point c: the segments
// on either side of c, unless a line break is there (then c itself).
float polyline_dist2(const Vec3f* pos, const std::uint8_t* breaks, const Vec3f& x, std::uint32_t c,
                     std::uint32_t lo, std::uint32_t hi)
{
    const bool before = c > lo && !breaks[c];
    const bool after = c + 1 < hi && !breaks[c + 1];
    float d2 = before || after ? std::numeric_limits<float>::infinity() : dist2(x, pos[c]);
    if (before)
        d2 = point_segment_dist2(x, pos[c - 1], pos[c]);
    if (after)
        d2 = std::min(d2, point_segment_dist2(x, pos[c], pos[c + 1]));
    return d2;
}

// How far a triangle (a, b on one line [alo, ahi), c on the other [clo, chi)) reaches across,
// squared: the corner c from the polyline around its edge a-b, or the edge's ends from the
// polyline around c, whichever is nearer. The second measure follows a fan over a simplified
// line's long chord, which the first would take for a gap; a gap in either line is no part of
// its polyline, so a fan over a hole stays long by both.
float across_dist2(const Vec3f* pos, const std::uint8_t* breaks, std::uint32_t a, std::uint32_t b,
                   std::uint32_t c, std::uint32_t alo, std::uint32_t ahi, std::uint32_t clo,
                   std::uint32_t chi, bool corner_only = false)
{
    const float corner = std::min(polyline_dist2(pos, breaks, pos[c], a, alo, ahi),
                                  polyline_dist2(pos, breaks, pos[c], b, alo, ahi));
    if (corner_only)
        return corner;
    const float edge = std::max(polyline_dist2(pos, breaks, pos[a], c, clo, chi),
                                polyline_dist2(pos, breaks, pos[b], c, clo, chi));
    return std::min(corner, edge);
}

// When a triangle is too long across: either every edge against absolute limits (a max_edge the
// user gave), or the apex's distance to the edge along its neighbour line against
// kMaxEdgeSpacingFactor × the spacing across lines at the apex (grows with range when the scan
// is in its scanner's frame), measured by across_dist2(). The edge along a line is never limited by
// length: only a line break stops it (a simplified run is not a gap).
struct Limits
{
    bool absolute;
    float along2;
    float across2;
    RangeProfile across; // relative limits: the spacing across lines by range
    std::optional<Vec3f> scanner;
    // In a scanner's frame: a corner not seen edge-on from its edge (a curtain over an occluding
    // edge) may also be measured against the limit across the ray.
    std::optional<SurfaceSteps> surface;

    float constant2 = -1.0f; // the limit when it does not vary with range (no scanner), else < 0

    void fix_constant()
    {
        if (across.value.empty())
            constant2 = std::numeric_limits<float>::infinity();
        else if (!scanner || across.range.empty())
            constant2 = float(kMaxEdgeSpacingFactor * across.value.front()) *
                        float(kMaxEdgeSpacingFactor * across.value.front());
    }

    float across_limit2(const Vec3f& apex) const
    {
        if (constant2 >= 0.0f)
            return constant2;
        const float l = float(kMaxEdgeSpacingFactor * across.at((apex - *scanner).norm()));
        return l * l;
    }
};

// Emits triangles into a strip's slot of the output, skipping those across a line break, over
// the limits or of zero area, and winding them the strip's way.
struct StripWriter
{
    const Vec3f* pos;
    const std::uint8_t* breaks;
    const Limits& limits;
    bool flip;
    Face* out;
    std::array<std::uint32_t, 4> lines; // the strip's two lines: [lines[0], lines[1]), [2], [3])
    std::size_t count = 0;
    std::size_t long_edges = 0;
    std::size_t broken = 0;
    std::size_t degenerate = 0;

    // Triangle (a, b, c) whose edge a-b runs along a line (a and b neighbours in walking
    // order, maybe with a dropped stray run between) and c lies on the other line.
    void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c)
    {
        for (std::uint32_t i = std::min(a, b) + 1; i <= std::max(a, b); ++i)
            if (breaks[i])
            {
                ++broken;
                return;
            }
        const Vec3f& pa = pos[a];
        const Vec3f& pb = pos[b];
        const Vec3f& pc = pos[c];
        const Vec3f ab = pb - pa;
        const Vec3f ac = pc - pa;
        const float lab = ab.squaredNorm();
        const float lac = ac.squaredNorm();
        const bool fits = limits.absolute ? lab <= limits.along2 && lac <= limits.across2 &&
                                                dist2(pb, pc) <= limits.across2
                                          : fits_across(a, b, c, lac);
        if (!fits)
        {
            ++long_edges;
            return;
        }
        // sin² of the angle at a below 1e-12: collinear or coincident points. In double: the
        // fourth powers of the edges leave float's range for edges below ~1e-10 or above ~1e9
        // (a scan in metres of a cell, or in nanometres of a building), which would call every
        // triangle degenerate.
        const Vec3d abd = ab.cast<double>(), acd = ac.cast<double>();
        if (abd.cross(acd).squaredNorm() <= 1e-12 * abd.squaredNorm() * acd.squaredNorm())
        {
            ++degenerate;
            return;
        }
        out[count++] = flip ? Face{a, c, b} : Face{a, b, c};
    }

    // The distance of c to an end of its edge, then to the edge, bound across_dist2() from
    // above: nearly every triangle passes on the first, without the polylines.
    bool fits_across(std::uint32_t a, std::uint32_t b, std::uint32_t c, float ac2) const
    {
        const float limit2 = limits.across_limit2(pos[c]);
        if (ac2 <= limit2 || dist2(pos[b], pos[c]) <= limit2 ||
            point_segment_dist2(pos[c], pos[a], pos[b]) <= limit2)
            return true; // nearly every triangle: no ray or polyline to look at
        if (limits.surface)
        {
            // A step of one or two depth levels between lines is surface however long in 3D:
            // unless seen edge-on, its corner is measured across the ray.
            const SurfaceSteps& surface = *limits.surface;
            const RayStep ca = surface.split(pos[c], pos[a]);
            const RayStep cb = surface.split(pos[c], pos[b]);
            const float across = std::min(ca.across, cb.across);
            if (across * across <= limit2 &&
                ca.along <= surface.allowed_along(pos[c], pos[a], ca.across) &&
                cb.along <= surface.allowed_along(pos[c], pos[b], cb.across))
                return true;
        }
        return across(a, b, c) <= limit2;
    }

    float across(std::uint32_t a, std::uint32_t b, std::uint32_t c, bool corner_only = false) const
    {
        const bool c_first = c >= lines[0] && c < lines[1];
        const std::uint32_t clo = c_first ? lines[0] : lines[2];
        const std::uint32_t chi = c_first ? lines[1] : lines[3];
        const std::uint32_t alo = c_first ? lines[2] : lines[0];
        const std::uint32_t ahi = c_first ? lines[3] : lines[1];
        return across_dist2(pos, breaks, a, b, c, alo, ahi, clo, chi, corner_only);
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

LineView line_view(const ScanCloud& cloud, const Vec3f* metric,
                   const std::vector<std::uint32_t>& order, std::size_t k, bool reversed,
                   std::uint32_t size = kNoIndex)
{
    const auto [b, e] = cloud.line_range(k);
    return {cloud.positions.data(),
            metric,
            order.data() + b,
            static_cast<std::uint32_t>(b),
            size == kNoIndex ? static_cast<std::uint32_t>(e - b) : size,
            reversed};
}

Vec3f line_direction(const ScanCloud& cloud, std::size_t k)
{
    const auto [b, e] = cloud.line_range(k);
    const Vec3f d = cloud.positions[e - 1] - cloud.positions[b];
    // A line that ends where it starts: its first half says where it goes.
    if (e - b > 2 &&
        d.cast<double>().squaredNorm() <
            1e-12 *
                (cloud.positions[(b + e) / 2] - cloud.positions[b]).cast<double>().squaredNorm())
        return cloud.positions[(b + e) / 2] - cloud.positions[b];
    return d;
}

// Distance across lines, from a triangle's corner to its edge on the other line, over the
// triangles of the walk (by range from the scanner when there is one) of up to 64 strips spread
// evenly over the scan. Simplified lines do not change it: the distance to a chord is that to the
// points it replaced, within the tolerance.
RangeProfile across_spacing(const ScanCloud& cloud, const Vec3f* metric, const std::uint8_t* breaks,
                            const std::vector<std::size_t>& lattice,
                            const std::vector<std::uint8_t>& reversed, std::size_t strips,
                            const std::optional<Vec3f>& scanner)
{
    std::vector<std::pair<float, float>> across;
    const std::size_t lines = lattice.size();
    const std::size_t step = std::max<std::size_t>(1, strips / 64);
    std::vector<std::uint32_t> order(cloud.size());
    std::iota(order.begin(), order.end(), 0u);
    for (std::size_t s = 0; s < strips; s += step)
    {
        const LineView p = line_view(cloud, metric, order, lattice[s], false);
        const LineView q = line_view(cloud, metric, order, lattice[(s + 1) % lines], reversed[s]);
        const std::uint32_t stride = std::max(1u, (p.size + q.size) / 512);
        std::uint32_t n = 0;
        // What the limit is tested on: a triangle's corner against the other line there.
        const Limits none{};
        const auto [pb, pe] = cloud.line_range(lattice[s]);
        const auto [qb, qe] = cloud.line_range(lattice[(s + 1) % lines]);
        const StripWriter measure{
            cloud.positions.data(),
            breaks,
            none,
            false,
            nullptr,
            {std::uint32_t(pb), std::uint32_t(pe), std::uint32_t(qb), std::uint32_t(qe)}};
        auto sample = [&](std::uint32_t c, std::uint32_t a, std::uint32_t b)
        {
            if (n++ % stride == 0)
                across.emplace_back(scanner ? (cloud.positions[c] - *scanner).norm() : 0.0f,
                                    std::sqrt(measure.across(a, b, c, true)));
        };
        walk(
            p, q,
            [&](std::uint32_t i, std::uint32_t j)
            { sample(p.index(i), q.index(j), q.index(j + 1)); },
            [&](std::uint32_t i, std::uint32_t j)
            { sample(q.index(j), p.index(i), p.index(i + 1)); });
    }
    return make_range_profile(std::move(across), bool(scanner), kAcrossQuantile);
}

// The direction faces should face at a point (local coordinates), by the rule documented on
// triangulate_scan, and the name of the rule for the report.
struct Facing
{
    enum Kind
    {
        Towards, // the point `at`
        Away,    // from the point `at`
        Direction,
    } kind;
    Vec3d at;
    const char* rule;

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

// The grid's own handedness: the sum over an evenly spread sample of its full cells of (step to
// the next column) x (step to the next line), with the share of it that agrees (|sum| over the
// sum of the magnitudes: 1 when every cell turns the same way, as a range image's do).
std::pair<Vec3d, double> grid_handedness(const ScanCloud& cloud)
{
    Vec3d sum = Vec3d::Zero();
    double magnitude = 0.0;
    const std::size_t lines = cloud.line_count();
    const std::size_t stride = std::max<std::size_t>(1, lines / 256);
    const auto& index = cloud.sample_index;
    for (std::size_t k = 0; k + 1 < lines; k += stride)
    {
        const auto [b0, e0] = cloud.line_range(k);
        const auto [b1, e1] = cloud.line_range(k + 1);
        std::size_t j = b1;
        for (std::size_t i = b0; i + 1 < e0 && j < e1; ++i)
        {
            if (index[i + 1] != index[i] + 1)
                continue;
            while (j < e1 && index[j] < index[i])
                ++j;
            if (j == e1 || index[j] != index[i])
                continue;
            const Vec3d p = cloud.positions[i].cast<double>();
            const Vec3d n = (cloud.positions[i + 1].cast<double>() - p)
                                .cross(cloud.positions[j].cast<double>() - p);
            sum += n;
            magnitude += n.norm();
        }
    }
    return {sum, magnitude > 0.0 ? sum.norm() / magnitude : 0.0};
}

// A grid whose cells turn one way this consistently is one range image, not a surface folded
// around (a cylinder scanned all round sums to nothing).
constexpr double kGridHandednessAgreement = 0.5;

Facing facing_of(const ScanCloud& cloud, const TriangulateParams& params)
{
    if (params.viewpoint)
        return {Facing::Towards, *params.viewpoint - cloud.origin, "viewpoint"};
    if (cloud.mode == ScanMode::Translating)
        return {Facing::Direction, Vec3d(0.0, -1.0, 0.0), "translating: the scanner at -y"};
    if (const auto scanner = scanner_position(cloud))
        return {Facing::Towards, *scanner, "scanner: the origin of its frame"};
    Vec3d centroid = Vec3d::Zero();
    const std::size_t step = std::max<std::size_t>(1, cloud.size() / 4096);
    std::size_t n = 0;
    for (std::size_t i = 0; i < cloud.size(); i += step, ++n)
    {
        centroid += cloud.positions[i].cast<double>();
    }
    centroid /= double(std::max<std::size_t>(n, 1));
    if (cloud.mode == ScanMode::Rotating)
        return {Facing::Away, centroid, "rotating: outwards"};
    if (cloud.has_sample_index())
    {
        // A range image without a viewpoint (a Stanford range_grid in the object's frame): rows
        // run upwards and columns rightwards as the scanner saw them, so its cells turn
        // towards it (column step x row step), as trimesh2 and the Stanford tools mesh them.
        const auto [handedness, agreement] = grid_handedness(cloud);
        if (agreement >= kGridHandednessAgreement)
            return {Facing::Direction, handedness.normalized(),
                    "guess: the grid's handedness (rows up, columns right as the scanner saw "
                    "them)"};
    }
    return {Facing::Away, centroid, "guess: outwards from the centroid"};
}

} // namespace

namespace
{

// triangulate_scan on a cloud near unit scale (its checks made).
TriangulateResult triangulate_checked(const ScanCloud& cloud, const TriangulateParams& params,
                                      const Progress* progress)
{
    const std::size_t lines = cloud.line_count();
    TriangulateResult result;
    TriangulateStats& st = result.stats;

    // The lattice: every line but the stray ones, in order.
    std::vector<std::uint32_t> sizes(lines);
    for (std::size_t k = 0; k < lines; ++k)
        sizes[k] = std::uint32_t(cloud.line_size(k));
    std::vector<std::uint32_t> sorted = sizes;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(lines / 2), sorted.end());
    const double stray_below =
        std::max<double>(kMinLinePoints, kStrayLineShare * sorted[lines / 2]);
    std::vector<std::size_t> lattice;
    for (std::size_t k = 0; k < lines; ++k)
        if (sizes[k] >= stray_below)
            lattice.push_back(k);
    st.stray_lines = lines - lattice.size();
    const std::size_t lat = lattice.size();

    st.closed = params.closure == Closure::Closed ||
                (params.closure == Closure::Auto && cloud.mode == ScanMode::Rotating);
    if (lat <= 2)
        st.closed = false; // the "seam" would be the same strip again
    const std::size_t strips = lat < 2 ? 0 : st.closed ? lat : lat - 1;
    st.strips = strips;
    auto first_line = [&](std::size_t s) { return lattice[s]; };
    auto second_line = [&](std::size_t s) { return lattice[(s + 1) % lat]; };

    // Where lines truly break: carried from the raw scan, else found now.
    std::vector<std::uint8_t> found;
    if (!cloud.has_line_breaks())
        found = find_line_breaks(cloud);
    const std::uint8_t* breaks = cloud.has_line_breaks() ? cloud.line_break.data() : found.data();

    const bool grid = params.organized && cloud.has_sample_index();
    std::vector<std::uint8_t> grid_ok(lines, 0);
    if (grid)
        tbb::parallel_for(std::size_t(0), lines,
                          [&](std::size_t k)
                          {
                              const auto [b, e] = cloud.line_range(k);
                              grid_ok[k] = grid_line(cloud.sample_index, breaks, std::uint32_t(b),
                                                     std::uint32_t(e));
                          });

    auto organized_strip = [&](std::size_t s)
    { return grid && grid_ok[first_line(s)] && grid_ok[second_line(s)]; };

    // Walking direction of each strip's second line, and each strip's winding so neighbouring
    // strips agree (a shared line must be walked in opposite directions by its two strips).
    // Grid strips follow the sample indices, never reversed.
    std::vector<std::uint8_t> reversed(strips, 0);
    std::vector<std::uint8_t> flip(strips, 0);
    for (std::size_t s = 0; s < strips; ++s)
    {
        reversed[s] =
            !organized_strip(s) &&
            line_direction(cloud, first_line(s)).dot(line_direction(cloud, second_line(s))) < 0.0f;
        st.reversed_lines += reversed[s];
        if (s > 0)
            flip[s] = flip[s - 1] ^ reversed[s - 1];
    }

    // The walk's metric: where a point is seen, not how far (range noise, spikes and steps lie
    // along the ray): directions from the scanner when there is one, and the coordinates across
    // the ray for the scan modes of SPEC §0 (x and z for translating scans, which look along y;
    // z along a rotating scan's profiles, which look at the axis).
    const std::optional<Vec3d> scanner = scanner_position(cloud);
    std::vector<Vec3f> seen;
    if (scanner || cloud.mode != ScanMode::Unknown)
    {
        seen.resize(cloud.size());
        const Vec3f origin = scanner ? Vec3f(scanner->cast<float>()) : Vec3f(Vec3f::Zero());
        const bool from_scanner = bool(scanner);
        const bool translating = cloud.mode == ScanMode::Translating;
        tbb::parallel_for(std::size_t(0), cloud.size(),
                          [&](std::size_t i)
                          {
                              const Vec3f& p = cloud.positions[i];
                              if (from_scanner)
                              {
                                  const Vec3f d = p - origin;
                                  const float len = d.norm();
                                  seen[i] = len > 0.0f ? Vec3f(d / len) : d;
                              }
                              else
                                  seen[i] = Vec3f(translating ? p.x() : 0.0f, 0.0f, p.z());
                          });
    }
    const Vec3f* metric = seen.empty() ? cloud.positions.data() : seen.data();

    Limits limits{};
    const double inf = std::numeric_limits<double>::infinity();
    if (params.max_edge > 0.0)
    {
        st.max_edge_along = st.max_edge_across = params.max_edge;
        const float l2 = float(params.max_edge * params.max_edge);
        limits = {true, l2, l2, {}, std::nullopt};
    }
    else
    {
        if (scanner)
        {
            limits.scanner = scanner->cast<float>();
            limits.surface = surface_steps(cloud);
        }
        limits.across =
            across_spacing(cloud, metric, breaks, lattice, reversed, strips, limits.scanner);
        limits.absolute = false;
        limits.fix_constant();
        st.max_edge_along = inf;
        // Reported: the limit at the middle of the ranges (the only one without a scanner).
        const auto& v = limits.across.value;
        st.max_edge_across = v.empty() || !(v[v.size() / 2] > 0.0f)
                                 ? inf
                                 : kMaxEdgeSpacingFactor * double(v[v.size() / 2]);
        st.across_by_range = v.size() > 1;
        for (std::size_t k = 0; k < v.size(); ++k)
            st.across_limits.emplace_back(
                limits.across.range.empty() ? 0.0 : double(limits.across.range[k]),
                kMaxEdgeSpacingFactor * double(v[k]));
    }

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
                              walk_size[k] = walk_points(breaks, std::uint32_t(b), std::uint32_t(e),
                                                         order.data() + b);
                      });

    // Each strip writes into its own slot (a strip makes at most |p| + |q| triangles), then the
    // slots are packed in strip order: the same faces for any thread count.
    std::vector<std::size_t> slot(strips + 1, 0);
    for (std::size_t s = 0; s < strips; ++s)
        slot[s + 1] = slot[s] + sizes[first_line(s)] + sizes[second_line(s)];
    std::vector<Face>& faces = result.mesh.faces;
    faces.resize(slot[strips]);
    struct Counts
    {
        std::size_t count, long_edges, broken, degenerate;
        bool organized;
    };
    std::vector<Counts> counts(strips);
    auto stitch = [&](std::size_t s)
    {
        const std::size_t j = first_line(s);
        const std::size_t k = second_line(s);
        const bool organized = organized_strip(s);
        const LineView p =
            line_view(cloud, metric, order, j, false, organized ? kNoIndex : walk_size[j]);
        const LineView q = line_view(cloud, metric, order, k, bool(reversed[s]),
                                     organized ? kNoIndex : walk_size[k]);
        const auto [pb, pe] = cloud.line_range(j);
        const auto [qb, qe] = cloud.line_range(k);
        StripWriter w{cloud.positions.data(),
                      breaks,
                      limits,
                      bool(flip[s]),
                      faces.data() + slot[s],
                      {std::uint32_t(pb), std::uint32_t(pe), std::uint32_t(qb), std::uint32_t(qe)}};
        if (organized)
            stitch_grid(p, q, cloud.sample_index.data(), w);
        else
            stitch_walk(p, q, w);
        counts[s] = {w.count, w.long_edges, w.broken, w.degenerate, organized};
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
        st.break_skipped += counts[s].broken;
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
    st.orientation = facing.rule;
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

} // namespace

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
    const double s = unit_scale(cloud);
    if (s == 1.0)
        return triangulate_checked(cloud, params, progress);
    // Far from unit scale float's squares are 0 or infinite: the faces of the scan seen at unit
    // scale (a power of two, exact), which are those of the scan in any unit, and the limits
    // back in its own.
    TriangulateParams p = params;
    p.max_edge *= s;
    if (p.viewpoint)
        *p.viewpoint *= s;
    TriangulateResult r = triangulate_checked(scaled(cloud, s), p, progress);
    r.mesh.positions = cloud.positions;
    r.mesh.origin = cloud.origin;
    TriangulateStats& st = r.stats;
    st.max_edge_along /= s;
    st.max_edge_across /= s;
    for (auto& [range, limit] : st.across_limits)
    {
        range /= s;
        limit /= s;
    }
    return r;
}

} // namespace colorsurf::mesh
