// SPDX-License-Identifier: MIT
// decimate() in phases over plain arrays, as meshoptimizer's simplifier reads:
//   1. fans      each vertex's faces; non-manifold parts locked, the border found (fans.h)
//   2. zip       cracks narrower than pair_distance zipped from their tips (zip_cracks.h)
//   3. frame     the scales: centre, mean edge length and face area, the color weight
//   4. quadrics  a quadric per face (quadric.h), summed per vertex, with border planes
//   5. rank      every edge's collapse planned (its cost and direction) and sorted
//   6. passes    the cheapest collapses, one per vertex, checked (link condition, turns: fans.h)
//                and made; the merged vertices' edges ranked again
//   7. result    the vertices left, in their order, and the faces left
#include "colorsurf/mesh/decimate.h"

#include "colorsurf/core/channels.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/huge_pages.h"
#include "colorsurf/mesh/fans.h"
#include "colorsurf/mesh/normals.h"
#include "colorsurf/mesh/quadric.h"
#include "colorsurf/mesh/zip_cracks.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <type_traits>
#include <utility>
#include <vector>

namespace colorsurf::mesh
{

DecimateParams resolve(const DecimateParams& params)
{
    DecimateParams p = params;
    check_param_limits(p, "DecimateParams");
    if (p.faces == 0 && p.ratio == 0.0 && p.max_error == 0.0)
        throw InvalidInput("DecimateParams: set faces, ratio or max_error (all are 0: nothing "
                           "says where to stop)");
    if (p.tau == 0.0)
        p.tau = default_threshold(p.color_metric);
    return p;
}

namespace
{

using namespace qem;

constexpr double kBoundaryWeight = 100.0; // a border edge's plane weighs as 200 of its faces

// ---- 3. The frame ---------------------------------------------------------------------------

// The scales the quadrics are built in: coordinates about the centre, face weights in units of
// the mean face area, colors in units of the mean edge length.
struct Frame
{
    Vec3d centre = Vec3d::Zero();
    double mean_area = 1.0;   // of the input's faces
    double color_scale = 0.0; // a color channel's 0..255 as a distance: color_weight edges
    double penalty = 0.0;     // the color-boundary cost: a mean edge length, squared
};

double face_area(std::span<const Vec3f> x, const Face& t)
{
    return 0.5 * double((x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).norm());
}

Frame measure(const TriMesh& mesh, const Fans& fans, const DecimateParams& p)
{
    Frame frame;
    Vec3d lo = Vec3d::Constant(1e300), hi = -lo;
    for (const Vec3f& q : mesh.positions)
    {
        lo = lo.cwiseMin(q.cast<double>());
        hi = hi.cwiseMax(q.cast<double>());
    }
    frame.centre = mesh.vertex_count() == 0 ? Vec3d::Zero() : Vec3d(0.5 * (lo + hi));
    double length = 0.0, area = 0.0;
    std::size_t faces = 0;
    for (const Face& t : fans.faces)
        if (!degenerate(t))
        {
            for (int k = 0; k < 3; ++k)
                length += double((mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]]).norm());
            area += face_area(mesh.positions, t);
            ++faces;
        }
    const double edge = faces > 0 ? length / double(3 * faces) : 1.0;
    frame.penalty = edge * edge;
    frame.mean_area = faces > 0 && area > 0 ? area / double(faces) : 1.0;
    frame.color_scale = p.color_weight * edge / 255.0;
    return frame;
}

// A HugePageAllocator whose resize() constructs nothing (for trivially destructible values that
// are all written after, such as by assign_in_parallel()).
template <class T>
struct UninitAllocator : HugePageAllocator<T>
{
    static_assert(std::is_trivially_destructible_v<T>);
    template <class U>
    struct rebind
    {
        using other = UninitAllocator<U>;
    };
    UninitAllocator() = default;
    template <class U>
    UninitAllocator(const UninitAllocator<U>&) noexcept
    {
    }
    template <class U>
    void construct(U*) noexcept
    {
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

// v = n copies of value, written by all threads: the first touch of a big buffer's pages (the
// kernel zeroing them, slow on a VM) on every core.
template <class T>
void assign_in_parallel(std::vector<T, UninitAllocator<T>>& v, std::size_t n, const T& value)
{
    v.clear();
    v.resize(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16384),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          std::uninitialized_fill(v.data() + r.begin(), v.data() + r.end(), value);
                      });
}

// ---- The decimation's data ------------------------------------------------------------------

// The per-vertex arrays the phases share, with the geometry quadric (N = 3) or Hoppe's color
// quadric (N = 6). Plain data: the phases below read and write it.
template <int N>
struct Decimation
{
    using Q = std::conditional_t<N == 6, ColorQuadric, Quadric<3>>;
    using Vec = typename Q::Vec;

    TriMesh& mesh;
    Fans& fans;
    const std::vector<std::uint8_t>& locked;
    std::vector<std::uint8_t> border; // per vertex: on an open border (a collapse makes none)
    const DecimateParams& p;
    Frame frame;
    TurnLimits turn; // kMinCos, then relaxed; the viewpoint in the mesh's local coordinates
    // With colors in the quadrics the collapses keep color edges already; the cost made them
    // worse there (the sample at 10 %: Hausdorff 1.00 -> 1.67, color error equal).
    bool boundary = false;
    bool flagged = false;                       // some vertex has the scan's color-boundary flag
    std::vector<std::uint8_t> color_boundary;   // per vertex, see find_color_boundary()
    std::vector<Q, UninitAllocator<Q>> quadric; // (the biggest buffer: 184 B a vertex)
    // Per vertex: the sum of the (area-weighted) normals of the input faces it stands for, and
    // of their lengths.
    std::vector<Eigen::Vector4d, UninitAllocator<Eigen::Vector4d>> region;
    std::vector<std::uint8_t> touched; // per vertex: the stamp of the last pass that merged it
    std::vector<std::uint32_t> mark;   // per vertex: link_ok's stamps
    std::vector<std::uint32_t> gone;   // the vertices merged away, in order
    // max_error squared (infinite without): no collapse of a larger Plan::distance2 is ranked.
    double max_distance2 = std::numeric_limits<double>::infinity();

    // Vertex v in the quadrics' coordinates: position about the centre (and scaled color).
    Vec point(std::uint32_t v) const
    {
        Vec x;
        x.template head<3>() = mesh.positions[v].cast<double>() - frame.centre;
        if constexpr (N == 6)
        {
            const Rgb8 c = mesh.colors[v];
            x.template tail<3>() = frame.color_scale * Vec3d(c.r, c.g, c.b);
        }
        return x;
    }
    // The two colors are more than tau apart.
    bool crosses_boundary(std::uint32_t u, std::uint32_t v) const
    {
        return boundary && color_distance(mesh.colors[u], mesh.colors[v], p.color_metric) > p.tau;
    }
};

// A vertex is on a color boundary when the scan said so (its flag) or a neighbour's color is
// more than tau away.
template <int N>
void find_color_boundary(Decimation<N>& d)
{
    d.color_boundary.assign(d.mesh.vertex_count(), 0);
    if (!d.boundary)
        return;
    tbb::parallel_for(
        tbb::blocked_range<std::uint32_t>(0, std::uint32_t(d.mesh.vertex_count()), 4096),
        [&](const tbb::blocked_range<std::uint32_t>& r)
        {
            for (std::uint32_t v = r.begin(); v != r.end(); ++v)
            {
                bool on = d.flagged && (d.mesh.flags[v] & vertex_flag::color_boundary);
                for (const std::uint32_t f : d.fans.of(v))
                    for (const std::uint32_t w : Fans::after(d.fans.faces[f], v))
                        on = on || d.crosses_boundary(v, w);
                d.color_boundary[v] = on;
            }
        });
}

// ---- 4. The quadrics ------------------------------------------------------------------------

// Each vertex's quadric: the quadrics of its faces (each face's made once, and added in the
// order of the vertex's face list), then the border planes; and its region.
template <int N>
void build_quadrics(Decimation<N>& d)
{
    using Q = typename Decimation<N>::Q;
    const TriMesh& mesh = d.mesh;
    Fans& fans = d.fans;
    const double mean_area = d.frame.mean_area;
    const std::uint32_t n = static_cast<std::uint32_t>(mesh.vertex_count());
    assign_in_parallel(d.quadric, n, Q{});
    assign_in_parallel(d.region, n, Eigen::Vector4d(Eigen::Vector4d::Zero()));
    // The face lists in face order (a zip appends out of order), so that a block's faces are a
    // run of each list.
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::uint32_t>& r)
                      {
                          for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                          {
                              std::uint32_t* list = fans.pool.data() + fans.first[v];
                              std::sort(list, list + fans.count[v]);
                          }
                      });
    // A block of faces at a time: their quadrics, then added to the vertices the block's faces
    // span. Blocks of 4 grains keep the quadrics in the cache where faces come in about vertex
    // order (scans do) and so span few vertices; elsewhere blocks of 64 grains (fewer rounds
    // over the vertices, a larger buffer).
    constexpr std::size_t kGrain = 4096;
    const std::size_t faces = fans.faces.size(), grains = (faces + kGrain - 1) / kGrain;
    std::vector<std::array<std::uint32_t, 2>> spans(grains); // [lo, hi) of a grain's vertices
    tbb::parallel_for(std::size_t(0), grains,
                      [&](std::size_t g)
                      {
                          std::uint32_t lo = n, hi = 0;
                          for (std::size_t f = g * kGrain; f < std::min(faces, (g + 1) * kGrain);
                               ++f)
                              for (const std::uint32_t v : fans.faces[f])
                              {
                                  lo = std::min(lo, v);
                                  hi = std::max(hi, v + 1);
                              }
                          spans[g] = {lo, std::max(lo, hi)};
                      });
    const auto span = [&](std::size_t g0, std::size_t g1) // of grains [g0, g1)
    {
        std::array<std::uint32_t, 2> out{n, 0};
        for (std::size_t g = g0; g < std::min(g1, grains); ++g)
        {
            out[0] = std::min(out[0], spans[g][0]);
            out[1] = std::max(out[1], spans[g][1]);
        }
        out[1] = std::max(out[0], out[1]);
        return out;
    };
    std::size_t small = 0;
    for (std::size_t g = 0; g < grains; g += 4)
    {
        const auto [lo, hi] = span(g, g + 4);
        small += hi - lo;
    }
    const std::size_t per = small <= 4 * std::size_t(n) ? 4 : 64, block = per * kGrain;
    std::vector<Q, HugePageAllocator<Q>> face_q(std::min(faces, block));
    std::vector<Eigen::Vector4d> face_n(face_q.size()); // a face's normal, and its length
    std::vector<std::uint32_t> cursor(n, 0);
    for (std::size_t g = 0; g < grains; g += per)
    {
        const std::size_t begin = g * kGrain, end = std::min(faces, begin + block);
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(begin, end, 1024),
            [&](const tbb::blocked_range<std::size_t>& r)
            {
                for (std::size_t f = r.begin(); f != r.end(); ++f)
                {
                    const Face& t = fans.faces[f];
                    face_q[f - begin] = face_quadric(d.point(t[0]), d.point(t[1]), d.point(t[2]),
                                                     face_area(mesh.positions, t) / mean_area);
                    const Vec3d normal = face_normal(mesh.positions[t[0]], mesh.positions[t[1]],
                                                     mesh.positions[t[2]]);
                    face_n[f - begin] =
                        Eigen::Vector4d(normal.x(), normal.y(), normal.z(), normal.norm());
                }
            });
        const auto [lo, hi] = span(g, g + per);
        tbb::parallel_for(tbb::blocked_range<std::uint32_t>(lo, hi, 1024),
                          [&](const tbb::blocked_range<std::uint32_t>& r)
                          {
                              for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                              {
                                  const auto list = fans.of(v);
                                  std::uint32_t& i = cursor[v];
                                  for (; i < list.size() && list[i] < end; ++i)
                                  {
                                      d.quadric[v] += face_q[list[i] - begin];
                                      d.region[v] += face_n[list[i] - begin];
                                  }
                              }
                          });
    }
    // The border planes, after the faces' (a locked vertex's quadric is never read).
    tbb::parallel_for(
        tbb::blocked_range<std::uint32_t>(0, n, 1024),
        [&](const tbb::blocked_range<std::uint32_t>& r)
        {
            std::vector<std::uint32_t> nexts, prevs; // round v, face by face
            for (std::uint32_t v = r.begin(); v != r.end(); ++v)
            {
                if (!d.border[v] || d.locked[v])
                    continue;
                Q& q = d.quadric[v];
                fans.around(v, nexts, prevs);
                for (const std::uint32_t f : fans.of(v))
                {
                    const Face& t = fans.faces[f];
                    // Border planes at both ends of each border edge (an edge of this face no
                    // other face of v holds the other way): the border stays.
                    const auto [next, prev] = Fans::after(t, v);
                    const std::uint32_t edges[2][2] = {{v, next}, {prev, v}};
                    for (const auto& edge : edges)
                    {
                        const std::uint32_t a = edge[0], b = edge[1];
                        // (v, next) is inner when a face of v has next as its prev, and
                        // (prev, v) when one has prev as its next.
                        const auto& others = a == v ? prevs : nexts;
                        if (std::find(others.begin(), others.end(), a == v ? b : a) != others.end())
                            continue;
                        const Vec3d normal = face_normal(mesh.positions[t[0]], mesh.positions[t[1]],
                                                         mesh.positions[t[2]]);
                        const Vec3d p0 = mesh.positions[a].cast<double>();
                        const Vec3d e = mesh.positions[b].cast<double>() - p0;
                        const Vec3d side = e.cross(normal);
                        if (side.norm() > 0.0)
                            add_plane(q, p0 - d.frame.centre, side.normalized(),
                                      kBoundaryWeight * e.squaredNorm() / mean_area);
                    }
                }
            }
        });
}

// ---- 5. Planning and ranking collapses ------------------------------------------------------

struct Plan
{
    std::uint32_t gone = 0, keep = 0;
    Vec3f position;
    Rgb8 color{};
    double cost = 0.0;   // the quadric error (what the collapses are ordered by)
    bool across = false; // across a color boundary: costs the penalty more
    // The error as a distance, squared: the mean squared distance of the target to the planes
    // of the faces the two vertices stand for (mean_error(), with the cost as a float, as it is
    // ordered), and the penalty when across. What max_error bounds.
    double distance2 = 0.0;
};

// A planned collapse of `gone` into `keep`: collapses across a color boundary come after all
// others, then the cheapest first, then by vertices (a total order: the same list for any
// thread count). The order's first three words are packed in one key: across, the cost's bits
// (a float >= 0 orders as its bits do) and the smaller vertex.
struct Candidate
{
    std::uint64_t key;
    std::uint32_t gone, keep;
    Candidate() = default;
    explicit Candidate(const Plan& p)
        : key(std::uint64_t(p.across) << 63 |
              std::uint64_t(std::bit_cast<std::uint32_t>(float(p.cost))) << 31 |
              std::min(p.gone, p.keep) >> 1)
        , gone(p.gone)
        , keep(p.keep)
    {
    }
    bool across() const { return key >> 63; }
    float cost() const { return std::bit_cast<float>(std::uint32_t(key >> 31) & kCostBits); }
    // By link_ok() or flips() this pass: marked in the cost's sign bit (the cost is >= 0). The
    // mark breaks the list's order, which only the in-order walks of this pass see: refused
    // candidates are erased before the list is merged again.
    bool refused() const { return (key >> 62) & 1; }
    void refuse() { key |= std::uint64_t(1) << 62; }
    static constexpr std::uint32_t kCostBits = 0x7fffffff;
    bool operator<(const Candidate& o) const
    {
        if (key != o.key)
            return key < o.key;
        return std::minmax(gone, keep) < std::minmax(o.gone, o.keep);
    }
};
using Candidates = std::vector<Candidate, UninitAllocator<Candidate>>; // (big: 16 B an edge)

// The closest point to x on segment [a, b] (colors between the two merged ones only).
Vec3d on_segment(const Vec3d& x, const Vec3d& a, const Vec3d& b)
{
    const Vec3d ab = b - a;
    const double len = ab.squaredNorm();
    const double t = len > 0.0 ? std::clamp((x - a).dot(ab) / len, 0.0, 1.0) : 0.0;
    return a + t * ab;
}

// The color of target x of the collapse of u and v: its color coordinates with the color
// quadric, else the mean of the two.
template <int N>
Rgb8 color_of(const Decimation<N>& d, const typename Decimation<N>::Vec& x, std::uint32_t u,
              std::uint32_t v)
{
    const Rgb8 a = d.mesh.colors[u], b = d.mesh.colors[v];
    if constexpr (N == 6)
    {
        if (d.frame.color_scale > 0.0)
        {
            const Vec3d c = x.template tail<3>() / d.frame.color_scale;
            auto channel = [](double value) // rounded half up, as lround (value >= 0)
            {
                const double t = std::clamp(value, 0.0, 255.0);
                const int whole = static_cast<int>(t); // (t + 0.5 rounds 0.5 - 2^-54 up)
                return static_cast<std::uint8_t>(whole + (t - whole >= 0.5));
            };
            return {channel(c[0]), channel(c[1]), channel(c[2])};
        }
    }
    (void)x;
    return mean_color(a, b);
}

// The best target of the collapse of edge (a, b) and its cost, with the direction it takes
// (plan.gone into plan.keep); false when the edge may not collapse. The border never moves: a
// border vertex merged with an inner one stays where it is, and two border vertices merge at a
// point of their edge. Without `with_target`, the cost and direction only (not position, color).
template <int N>
bool plan_collapse(const Decimation<N>& d, std::uint32_t a, std::uint32_t b, Plan& plan,
                   bool with_target = true)
{
    using Q = typename Decimation<N>::Q;
    using Vec = typename Decimation<N>::Vec;
    std::uint32_t u = a, v = b;
    if (d.locked[u] || d.locked[v] || u == v)
        return false;
    if (d.border[u] && !d.border[v])
        std::swap(u, v); // keep the border vertex
    const bool border_u = d.border[u], border_v = d.border[v];
    if (border_u && border_v && d.fans.edge_faces(u, v) != 1)
        return false; // an inner edge between two borders: link_ok() refuses it
    // A color-boundary vertex merged with one off the boundary stays as it is (position and
    // color), as a border vertex does; the collapse costs the penalty.
    bool color_u = d.color_boundary[u], color_v = d.color_boundary[v]; // 0 without boundary
    if (!border_u && !border_v && color_u && !color_v)
    {
        std::swap(u, v);
        std::swap(color_u, color_v);
    }
    const bool snap = !border_u && !border_v && color_v && !color_u;
    Q q = d.quadric[u];
    q += d.quadric[v];
    const Vec xu = d.point(u), xv = d.point(v), mid = 0.5 * (xu + xv);
    Vec best = mid;
    double cost = std::numeric_limits<double>::infinity();
    bool moved = false; // the border moved the optimum: the fallbacks may be better
    const auto consider = [&](Vec x)
    {
        if constexpr (N == 6)
            x.template tail<3>() =
                on_segment(x.template tail<3>(), xu.template tail<3>(), xv.template tail<3>());
        const Vec free = x; // a color kept between the two calls no fallback: none won
        if (border_v && !border_u)
            x.template head<3>() = xv.template head<3>();
        else if (border_u && border_v)
            x.template head<3>() =
                on_segment(x.template head<3>(), xu.template head<3>(), xv.template head<3>());
        moved = moved || x != free;
        if (const double c = q.error(x); x.allFinite() && c < cost)
        {
            best = x;
            cost = c;
        }
    };
    // A is symmetric positive semi-definite: a Cholesky factorization of A + a hair of the
    // identity, pulling towards the midpoint, so that where A is singular (a flat patch of one
    // color) the optimum is the minimizer nearest the midpoint; much cheaper than a pivoting
    // factorization.
    const double hair = 1e-9 * (q.trace() / N) + 1e-300;
    if (snap)
    {
        best = xv;
        cost = q.error(xv);
    }
    else if (Vec x; q.minimize(hair, mid, x))
    {
        // Far from the edge the optimum is an artefact of a near-singular quadric.
        const double reach2 = 4.0 * (xu - xv).template head<3>().squaredNorm(); // twice it
        if ((x.template head<3>() - mid.template head<3>()).squaredNorm() <= reach2)
            consider(x);
        else
            moved = true;
    }
    else
        moved = true;
    if (!snap && (moved || !std::isfinite(cost)))
        for (const Vec& x : {xu, xv, mid}) // the thesis' fallback: best of v1, v2, midpoint
            consider(x);
    if (!std::isfinite(cost))
        return false;
    plan.gone = u;
    plan.keep = v;
    plan.across = color_u != color_v || d.crosses_boundary(u, v);
    plan.cost = cost;
    plan.distance2 = mean_error(q, double(float(cost))) + (plan.across ? d.frame.penalty : 0.0);
    if (!with_target) // (ranking needs the cost only)
        return true;
    plan.position = (best.template head<3>() + d.frame.centre).template cast<float>();
    if (d.mesh.has_colors())
        plan.color = snap ? d.mesh.colors[v] : color_of(d, best, u, v);
    return true;
}

// Puts [first, last) in the order of the digit (key >> shift) & (digits - 1) of each candidate,
// in place (American flag sort: each candidate swapped into its digit's next place); ends[d] is
// then the end of digit d's run (`next` and `ends` hold `digits` each).
void flag_pass(Candidate* first, Candidate* last, int shift, std::size_t digits,
               std::uint32_t* next, std::uint32_t* ends)
{
    const auto digit = [&](const Candidate& c)
    { return std::size_t(c.key >> shift) & (digits - 1); };
    std::fill(ends, ends + digits, 0u);
    for (const Candidate* c = first; c != last; ++c)
        ++ends[digit(*c)];
    std::uint32_t at = 0;
    for (std::size_t d = 0; d < digits; ++d)
    {
        next[d] = at;
        at += ends[d];
        ends[d] = at;
    }
    for (std::size_t d = 0; d < digits; ++d)
        while (next[d] < ends[d])
        {
            Candidate x = first[next[d]];
            for (std::size_t e = digit(x); e != d; e = digit(x))
                std::swap(x, first[next[e]++]);
            first[next[d]++] = x;
        }
}

// Sorts candidates as operator< orders them, in place: by the top 16 bits of the key (across
// and the cost's exponent and first mantissa bits), then in parallel each run of those by the
// next 8 bits, then each run of those by std::sort. No buffer (the sorts of a decimation of the
// 1M-vertex benchmark mesh: 0.6 s with tbb::parallel_sort, 0.27 s so). The order is total: the
// same result as any sort.
void sort_candidates(Candidates& v)
{
    constexpr std::size_t kTop = std::size_t(1) << 16, kNext = 256;
    std::vector<std::uint32_t> next(kTop), ends(kTop);
    Candidate* const data = v.data();
    flag_pass(data, data + v.size(), 48, kTop, next.data(), ends.data());
    std::vector<std::uint32_t> runs; // the runs of two or more
    for (std::size_t d = 0; d < kTop; ++d)
        if (ends[d] - (d == 0 ? 0 : ends[d - 1]) > 1)
            runs.push_back(static_cast<std::uint32_t>(d));
    tbb::parallel_for(std::size_t(0), runs.size(),
                      [&](std::size_t i)
                      {
                          const std::uint32_t d = runs[i];
                          Candidate* const from = data + (d == 0 ? 0 : ends[d - 1]);
                          Candidate* const to = data + ends[d];
                          if (to - from <= 32)
                          {
                              std::sort(from, to);
                              return;
                          }
                          std::array<std::uint32_t, kNext> at, end;
                          flag_pass(from, to, 40, kNext, at.data(), end.data());
                          for (std::size_t e = 0; e < kNext; ++e)
                              std::sort(from + (e == 0 ? 0 : end[e - 1]), from + end[e]);
                      });
}

// The neighbours w of v whose edges rank() plans (once an edge, the smaller vertex's, when both
// are in its `from` — told by touched == now, or all when now is 0), into `near`.
template <int N>
void edges_of(const Decimation<N>& d, std::uint32_t v, std::uint8_t now,
              std::vector<std::uint32_t>& near)
{
    // v's fan is one disk or one open fan (v is not locked): each neighbour is the next vertex
    // of one face, but the border edge's end, a prev only.
    near.clear();
    for (const std::uint32_t t : d.fans.of(v))
        near.push_back(Fans::after(d.fans.faces[t], v)[0]);
    if (d.border[v])
        for (const std::uint32_t t : d.fans.of(v))
            if (const std::uint32_t w = Fans::after(d.fans.faces[t], v)[1];
                std::find(near.begin(), near.end(), w) == near.end())
                near.push_back(w);
    std::erase_if(near,
                  [&](std::uint32_t w)
                  {
                      const bool both = now == 0 ? !d.locked[w] : d.touched[w] == now;
                      return both && w < v;
                  });
}

// Asks for the cache lines of x (a quadric: most of a plan's time is waiting for them).
template <class T>
void prefetch(const T& x)
{
    const char* p = reinterpret_cast<const char*>(&x);
    for (std::size_t line = 0; line < sizeof(T); line += 64)
        __builtin_prefetch(p + line);
}

// The collapses of the edges of `from` (see edges_of), planned in parallel and sorted, into
// `out`: the edges counted first, so that each block of `from` plans into its own place of out
// (no copies, no buffer besides out). The quadrics of a vertex's neighbours are asked for while
// the vertex before is planned.
template <int N>
void rank(const Decimation<N>& d, const std::vector<std::uint32_t>& from, std::uint8_t now,
          Candidates& out)
{
    constexpr std::size_t kChunk = 2048;
    const std::size_t chunks = (from.size() + kChunk - 1) / kChunk;
    std::vector<std::size_t> at(chunks + 1, 0), made(chunks, 0);
    const auto chunk = [&](std::size_t c)
    { return std::pair(c * kChunk, std::min(from.size(), (c + 1) * kChunk)); };
    tbb::parallel_for(std::size_t(0), chunks,
                      [&](std::size_t c)
                      {
                          std::vector<std::uint32_t> near;
                          std::size_t edges = 0;
                          for (auto [i, end] = chunk(c); i < end; ++i)
                          {
                              edges_of(d, from[i], now, near);
                              edges += near.size();
                          }
                          at[c + 1] = edges;
                      });
    for (std::size_t c = 0; c < chunks; ++c)
        at[c + 1] += at[c];
    out.resize(at[chunks]);
    tbb::parallel_for(std::size_t(0), chunks,
                      [&](std::size_t c)
                      {
                          std::vector<std::uint32_t> near[2];
                          Candidate* o = out.data() + at[c];
                          const auto [begin, end] = chunk(c);
                          const auto ask = [&](std::size_t i)
                          {
                              edges_of(d, from[i], now, near[i & 1]);
                              prefetch(d.quadric[from[i]]);
                              for (const std::uint32_t w : near[i & 1])
                                  prefetch(d.quadric[w]);
                          };
                          ask(begin);
                          for (std::size_t i = begin; i < end; ++i)
                          {
                              if (i + 1 < end)
                                  ask(i + 1);
                              for (const std::uint32_t w : near[i & 1])
                                  if (Plan plan; plan_collapse(d, from[i], w, plan, false) &&
                                                 plan.distance2 <= d.max_distance2)
                                      *o++ = Candidate(plan);
                          }
                          made[c] = std::size_t(o - (out.data() + at[c]));
                      });
    std::size_t size = made.empty() ? 0 : made[0]; // the blocks moved together (an edge that
    for (std::size_t c = 1; c < chunks; ++c)       // may not collapse leaves a gap)
    {
        std::copy(out.begin() + std::ptrdiff_t(at[c]),
                  out.begin() + std::ptrdiff_t(at[c] + made[c]),
                  out.begin() + std::ptrdiff_t(size));
        size += made[c];
    }
    out.resize(size);
    sort_candidates(out);
}

// list = the merge of sorted `list` and sorted `fresh` (no candidate in both), in place: from
// the back (list keeps its capacity from pass to pass: the lists get shorter).
void merge_into(Candidates& list, const Candidates& fresh)
{
    std::size_t i = list.size(), j = fresh.size(), k = i + j;
    list.resize(k);
    while (j > 0)
        list[--k] = i > 0 && fresh[j - 1] < list[i - 1] ? list[--i] : fresh[--j];
}

// ---- 6. Collapsing --------------------------------------------------------------------------

// What a run of collapses changes besides the mesh: counts, the vertices merged into and away,
// the pool's live entries; where it puts the new face lists (the pool's end, or a run of it set
// aside); the stamps it takes for link_ok() (runs side by side take different ones).
struct alignas(64) Worker // (apart in memory: runs side by side write their own)
{
    DecimateStats stats;
    std::vector<std::uint32_t> merged, gone;
    std::size_t faces_removed = 0;
    std::ptrdiff_t entries = 0;
    bool append = true;
    std::size_t pool_at = 0;
    LinkMarks marks;
    std::vector<std::uint32_t> scratch;
};

// The counts a collapse keeps, of `from` added to `into`.
void add_counts(DecimateStats& into, const DecimateStats& from)
{
    into.collapses += from.collapses;
    into.rejected_topology += from.rejected_topology;
    into.rejected_flip += from.rejected_flip;
    into.boundary_collapses += from.boundary_collapses;
    into.max_error = std::max(into.max_error, from.max_error);
}

// Adds what worker `from` did to worker `into`.
void absorb(Worker& into, const Worker& from)
{
    add_counts(into.stats, from.stats);
    into.merged.insert(into.merged.end(), from.merged.begin(), from.merged.end());
    into.gone.insert(into.gone.end(), from.gone.begin(), from.gone.end());
    into.faces_removed += from.faces_removed;
    into.entries += from.entries;
    into.marks.stamp = std::max(into.marks.stamp, from.marks.stamp);
}

// Merges plan.gone into plan.keep; returns the faces removed.
template <int N>
std::size_t collapse(Decimation<N>& d, const Plan& plan, Worker& w)
{
    Fans& fans = d.fans;
    TriMesh& mesh = d.mesh;
    const std::uint32_t u = plan.gone, v = plan.keep;
    std::vector<std::uint32_t>& list = w.scratch;
    list.clear();
    for (const std::uint32_t f : fans.of(v))
        if (!Fans::has(fans.faces[f], u))
            list.push_back(f);
    std::size_t removed = 0;
    for (const std::uint32_t f : fans.of(u))
    {
        Face& t = fans.faces[f];
        if (Fans::has(t, v))
        {
            for (const std::uint32_t x : t)
                if (x != u && x != v)
                {
                    fans.remove(x, f);
                    --w.entries;
                }
            t[0] = Fans::kDead;
            ++removed;
            continue;
        }
        for (std::uint32_t& x : t)
            x = x == u ? v : x;
        list.push_back(f);
    }
    w.entries += std::ptrdiff_t(list.size()) - std::ptrdiff_t(fans.count[u] + fans.count[v]);
    fans.count[u] = 0;
    if (w.append)
    {
        fans.first[v] = static_cast<std::uint32_t>(fans.pool.size());
        fans.pool.insert(fans.pool.end(), list.begin(), list.end());
    }
    else
    {
        fans.first[v] = static_cast<std::uint32_t>(w.pool_at);
        std::copy(list.begin(), list.end(), fans.pool.begin() + std::ptrdiff_t(w.pool_at));
        w.pool_at += list.size();
    }
    fans.count[v] = static_cast<std::uint32_t>(list.size());
    mesh.positions[v] = plan.position;
    if (mesh.has_colors())
        mesh.colors[v] = plan.color;
    d.quadric[v] += d.quadric[u];
    d.region[v] += d.region[u];
    d.color_boundary[v] |= d.color_boundary[u];
    if (d.flagged)
        mesh.flags[v] |= mesh.flags[u] & vertex_flag::color_boundary;
    d.border[v] |= d.border[u]; // a collapse makes no new border vertex
    w.gone.push_back(u);
    ++w.stats.collapses;
    w.stats.boundary_collapses += plan.across;
    w.stats.max_error = std::max(w.stats.max_error, std::sqrt(plan.distance2));
    return removed;
}

// Checks candidate c against the mesh as it is and makes it (in worker w), or marks it
// refused. Its plan is made again (the same: its vertices are as they were when it was planned,
// or it would be out of the list), so that the list holds 16 bytes a candidate.
template <int N>
bool try_collapse(Decimation<N>& d, Candidate& c, Worker& w)
{
    if (!link_ok(d.fans, d.border, c.gone, c.keep, d.mark, w.marks))
    {
        ++w.stats.rejected_topology;
        c.refuse();
        return false;
    }
    Plan plan;
    if (!plan_collapse(d, c.gone, c.keep, plan) ||
        flips(d.fans, d.mesh.positions, d.region, plan.gone, plan.keep, plan.position, d.turn))
    {
        ++w.stats.rejected_flip;
        c.refuse();
        return false;
    }
    w.faces_removed += collapse(d, plan, w);
    w.merged.push_back(plan.keep);
    return true;
}

// The vertices of u's and v's faces are all in [lo, hi). Then collapse (u, v) writes only faces
// with all three vertices in the range (so a face with a vertex outside is written by no run)
// and data of vertices in it; it reads faces holding a vertex of the range (u's, v's, the
// apexes'), which no other run writes. (u's and v's lists are read only after they are known to
// be the range's.)
bool within(const Fans& fans, std::uint32_t u, std::uint32_t v, std::uint32_t lo, std::uint32_t hi)
{
    const auto in = [&](std::uint32_t x) { return x >= lo && x < hi; };
    if (!in(u) || !in(v))
        return false;
    for (const std::uint32_t end : {u, v})
        for (const std::uint32_t f : fans.of(end))
        {
            const Face& t = fans.faces[f];
            if (!in(t[0]) || !in(t[1]) || !in(t[2]))
                return false;
        }
    return true;
}

// Asks for what the collapses a few places after place i of `selected` (up to end) read first:
// their candidates, then their quadrics.
template <int N>
void ask_ahead(const Decimation<N>& d, const Candidates& list,
               const std::vector<std::uint32_t>& selected, std::size_t i, std::size_t end)
{
    if (i + 8 < end)
        prefetch(list[selected[i + 8]]);
    if (i + 4 < end)
    {
        const Candidate& c = list[selected[i + 4]];
        prefetch(d.quadric[c.gone]);
        prefetch(d.quadric[c.keep]);
    }
}

// A pass of at least this many collapses makes them in kSlices runs side by side.
constexpr std::size_t kSliceMin = 4096, kSlices = 4;

// The pass's collapses (places in the list, in vertex order) in kSlices runs side by side, each
// over the collapses whose merged vertices fall in its range of vertices: a run makes those
// whose faces have all their vertices in its range (see within(): no two runs write the same
// vertex or face), the others are made one by one after, by `main`. The runs are fixed by the
// collapses, not by the threads: the same result for any thread count. The caller makes sure
// that they cannot overshoot the target (two faces a collapse at most).
template <int N>
void collapse_in_slices(Decimation<N>& d, Candidates& list,
                        const std::vector<std::uint32_t>& selected, Worker& main)
{
    Fans& fans = d.fans;
    const std::size_t n = selected.size();
    // Run s: the collapses whose merged vertex is in [from[s], from[s + 1]).
    std::array<std::uint32_t, kSlices + 1> from{};
    from[kSlices] = static_cast<std::uint32_t>(d.mesh.vertex_count());
    for (std::size_t s = 1; s < kSlices; ++s)
        from[s] = list[selected[s * n / kSlices]].keep;
    // Each run's new face lists go to a run of the pool set aside for it: at most the two
    // merged vertices' lists a collapse (they only shrink before it).
    std::array<Worker, kSlices> runs;
    std::size_t at = fans.pool.size();
    for (std::size_t s = 0; s < kSlices; ++s)
    {
        runs[s].append = false;
        runs[s].pool_at = at;
        runs[s].marks.stamp = main.marks.stamp + std::uint32_t(s);
        runs[s].marks.step = kSlices;
        for (std::size_t i = s * n / kSlices; i < (s + 1) * n / kSlices; ++i)
            at += fans.count[list[selected[i]].gone] + fans.count[list[selected[i]].keep];
    }
    fans.pool.resize(at);
    std::array<std::vector<std::uint32_t>, kSlices> later;
    tbb::parallel_for(std::size_t(0), kSlices,
                      [&](std::size_t s)
                      {
                          const std::size_t end = (s + 1) * n / kSlices;
                          for (std::size_t i = s * n / kSlices; i < end; ++i)
                          {
                              ask_ahead(d, list, selected, i, end);
                              Candidate& c = list[selected[i]];
                              if (!within(fans, c.gone, c.keep, from[s], from[s + 1]))
                                  later[s].push_back(selected[i]);
                              else if (!try_collapse(d, c, runs[s]))
                                  d.touched[c.gone] = d.touched[c.keep] = 0;
                          }
                      });
    for (Worker& w : runs)
        absorb(main, w);
    for (const auto& run : later)
        for (const std::uint32_t k : run)
            if (Candidate& c = list[k]; !try_collapse(d, c, main))
                d.touched[c.gone] = d.touched[c.keep] = 0;
}

// Moves what worker w did into the decimation (its counts, gone, `merged`, `live_faces` and the
// pool's live entries), leaving w empty but for its stamps.
template <int N>
void flush(Decimation<N>& d, DecimateStats& stats, Worker& w, std::vector<std::uint32_t>& merged,
           std::size_t& live_faces)
{
    add_counts(stats, w.stats);
    merged.insert(merged.end(), w.merged.begin(), w.merged.end());
    d.gone.insert(d.gone.end(), w.gone.begin(), w.gone.end());
    live_faces -= w.faces_removed;
    d.fans.live_entries = std::size_t(std::ptrdiff_t(d.fans.live_entries) + w.entries);
    w.stats = {};
    w.merged.clear();
    w.gone.clear();
    w.faces_removed = 0;
    w.entries = 0;
}

// Collapses until the face count reaches `target` or no collapse is left (one whose error is beyond
// max_error is never ranked: Plan::distance2), in passes: every pass takes the cheapest collapses
// (by quadric error) in order, at most one per vertex (a collapse changes the cost of its merged
// vertex's edges only), as many as would reach the target (two faces each) and none dearer than 1.5
// times the last of those, then checks each against the mesh as it is and makes it; the edges round
// the merged vertices are ranked again for the next pass (Garland–Heckbert's order, a pass at a
// time, as meshoptimizer does). `live_faces` counts every face of the result.
template <int N>
void run_passes(Decimation<N>& d, DecimateStats& stats, std::size_t live_faces, std::size_t target,
                const Progress* progress)
{
    const std::size_t start = live_faces;
    const std::uint32_t vertices = static_cast<std::uint32_t>(d.mesh.vertex_count());
    // Every edge of the vertices that may move, ranked.
    auto rank_all = [&]
    {
        std::vector<std::uint32_t> all;
        all.reserve(vertices);
        for (std::uint32_t v = 0; v < vertices; ++v)
            if (!d.locked[v] && d.fans.count[v] > 0)
                all.push_back(v);
        Candidates out;
        rank(d, all, /*now=*/0, out);
        return out;
    };
    std::vector<std::uint8_t>& touched = d.touched;
    Worker main; // the collapses made one by one
    Candidates list = rank_all(), fresh;
    std::vector<std::uint32_t> merged;   // the vertices merged into in this pass
    std::vector<std::uint32_t> selected; // the pass's collapses, as places in the list
    std::vector<std::uint64_t> keyed;    // (scratch)
    std::uint32_t pass = 0;
    std::size_t strict_collapses = 0; // made before the turn limit was relaxed
    while (live_faces > target && !list.empty())
    {
        ++pass;
        // This pass's stamp in touched, 1 to 255 (a byte a vertex keeps the list's lookups in
        // the cache); touched is cleared when the stamps come round again.
        const std::uint8_t now = std::uint8_t((pass - 1) % 255 + 1);
        if (now == 1 && pass > 1)
            std::fill(touched.begin(), touched.end(), std::uint8_t(0));
        merged.clear();
        const std::size_t goal = std::max<std::size_t>(1, (live_faces - target + 1) / 2);
        const Candidate limit = list[std::min(goal, list.size() - 1)];
        const bool bounded = goal < list.size();
        // The pass's collapses: the cheapest in order, one per vertex (a cost stays exact
        // whatever merges round it), then checked and made in vertex order, where memory is
        // near (each check sees the mesh as it is then; side by side in runs over ranges of
        // vertices, see collapse_in_slices). A refused one is out of the list until a pass
        // merges into one of its vertices (then its edges are ranked again), as a heap drops
        // what it refuses.
        selected.clear();
        for (std::size_t i = 0; i < list.size() && selected.size() < goal; ++i)
        {
            const Candidate& c = list[i];
            if (bounded && (c.across() > limit.across() ||
                            (c.across() == limit.across() && c.cost() > 1.5f * limit.cost())))
                break;
            if (c.refused() || touched[c.gone] == now || touched[c.keep] == now)
                continue;
            touched[c.gone] = touched[c.keep] = now;
            selected.push_back(static_cast<std::uint32_t>(i));
        }
        // In vertex order (a vertex is the merged one of one collapse at most): sorted as
        // (merged vertex, place) words, not through the list.
        keyed.clear();
        for (const std::uint32_t k : selected)
            keyed.push_back(std::uint64_t(list[k].keep) << 32 | k);
        std::sort(keyed.begin(), keyed.end());
        for (std::size_t i = 0; i < keyed.size(); ++i)
            selected[i] = static_cast<std::uint32_t>(keyed[i]);
        if (selected.size() >= kSliceMin && live_faces - target >= 2 * selected.size())
            collapse_in_slices(d, list, selected, main);
        else
            for (std::size_t i = 0; i < selected.size(); ++i)
            {
                ask_ahead(d, list, selected, i, selected.size());
                Candidate& c = list[selected[i]];
                if (live_faces - main.faces_removed <= target || !try_collapse(d, c, main))
                    touched[c.gone] = touched[c.keep] = 0; // not merged: kept as listed
            }
        flush(d, stats, main, merged, live_faces);
        // All refused: on in cost order, one at a time, until one collapses (as a heap would),
        // so that refusals never end the decimation while a collapse is left.
        for (std::size_t i = 0; i < list.size() && merged.empty(); ++i)
        {
            Candidate& c = list[i];
            if (live_faces <= target)
                break;
            if (c.refused() || touched[c.gone] == now || touched[c.keep] == now)
                continue;
            if (try_collapse(d, c, main))
                touched[c.gone] = touched[c.keep] = now;
            flush(d, stats, main, merged, live_faces);
        }
        if (merged.empty() && d.turn.min_cos > kRelaxedMinCos && target > 0 &&
            d.max_distance2 == std::numeric_limits<double>::infinity())
        {
            // Every collapse left turns a face too far for the strict limit: rank every edge
            // again under the relaxed one.
            d.turn.min_cos = kRelaxedMinCos;
            strict_collapses = stats.collapses;
            std::fill(touched.begin(), touched.end(), std::uint8_t(0));
            list = rank_all();
            continue;
        }
        if (merged.empty())
            break; // nothing within the limits can collapse
        // Next pass (if any): the edges of the merged vertices ranked again, the others as they
        // were.
        if (live_faces > target)
        {
            std::erase_if(
                list, [&](const Candidate& c)
                { return c.refused() || touched[c.gone] == now || touched[c.keep] == now; });
            rank(d, merged, now, fresh); // (into the buffer of the pass before: no new pages)
            merge_into(list, fresh);
            if (d.fans.pool.size() > 3 * d.fans.live_entries + 1024)
                d.fans.compact();
        }
        report(progress, "decimate", start - live_faces, start - target);
    }
    stats.reached_target = target == 0 || live_faces <= target; // 0: max_error alone
    stats.relaxed = d.turn.min_cos < kMinCos && stats.collapses > strict_collapses;
}

// Phases 3 to 6 with quadric dimension N; returns the vertices merged away, in order.
template <int N>
std::vector<std::uint32_t>
collapse_edges(TriMesh& mesh, Fans& fans, const std::vector<std::uint8_t>& locked,
               const std::vector<std::uint8_t>& border, const DecimateParams& p,
               DecimateStats& stats, std::size_t live_faces, std::size_t target,
               const Progress* progress)
{
    Decimation<N> d{.mesh = mesh, .fans = fans, .locked = locked, .border = border, .p = p};
    if (p.viewpoint)
        d.turn.viewpoint = *p.viewpoint - mesh.origin;
    d.frame = measure(mesh, fans, p);
    if (p.max_error > 0.0)
        d.max_distance2 = p.max_error * p.max_error;
    d.boundary = p.color_boundary && p.color == DecimateColor::Mean && mesh.has_colors();
    d.flagged = std::any_of(mesh.flags.begin(), mesh.flags.end(),
                            [](std::uint8_t f) { return f & vertex_flag::color_boundary; });
    d.touched.assign(mesh.vertex_count(), 0);
    d.mark.assign(mesh.vertex_count(), 0);
    find_color_boundary(d);
    build_quadrics(d);
    run_passes(d, stats, live_faces, target, progress);
    return std::move(d.gone);
}

} // namespace

DecimateResult decimate(TriMesh& mesh, const DecimateParams& params, const Progress* progress)
{
    validate(mesh);
    DecimateResult result;
    result.params = resolve(params);
    const DecimateParams& p = result.params;
    DecimateStats& st = result.stats;
    const std::size_t input_faces = mesh.face_count();
    std::size_t target = 0;
    if (p.faces > 0)
        target = p.faces;
    if (p.ratio > 0.0)
        target =
            std::max(target, static_cast<std::size_t>(std::ceil(p.ratio * double(input_faces))));

    // Vertex face lists hold 32-bit places: 3 a face, and what a pass appends or sets aside
    // (at most twice as much again) before the pool is compacted.
    if (input_faces > (std::size_t(1) << 27))
        throw InvalidInput("decimate: more than 2^27 (134M) faces");
    // 1. Non-manifold parts are kept as they are: the faces on a bad edge, their vertices, and
    // vertices whose faces make more than one fan (a bowtie) are locked.
    Fans fans = build_fans(std::move(mesh.faces), mesh.vertex_count());
    FanClasses classes = classify_fans(fans);
    st.kept_faces = classes.kept_faces;
    st.locked_vertices = classes.locked_vertices;

    TriMesh work = std::move(mesh);
    // 2. Cracks zipped.
    std::vector<std::uint32_t> gone;
    if (p.pair_distance > 0.0)
    {
        gone = zip_cracks(work, fans, classes.locked, classes.border, p.pair_distance);
        st.zipped_pairs = gone.size();
    }
    // 3 to 6.
    const std::vector<std::uint32_t> collapsed =
        p.color == DecimateColor::Quadric && work.has_colors()
            ? collapse_edges<6>(work, fans, classes.locked, classes.border, p, st, input_faces,
                                target, progress)
            : collapse_edges<3>(work, fans, classes.locked, classes.border, p, st, input_faces,
                                target, progress);
    gone.insert(gone.end(), collapsed.begin(), collapsed.end());
    report(progress, "decimate", 1, 1);

    // 7. The result: the vertices not merged away, in their order, and the faces left.
    std::vector<std::uint8_t> dead(work.vertex_count(), 0);
    for (const std::uint32_t v : gone)
        dead[v] = 1;
    std::vector<std::uint32_t> order, index(work.vertex_count(), Fans::kDead);
    order.reserve(work.vertex_count() - gone.size());
    for (std::uint32_t v = 0; v < work.vertex_count(); ++v)
        if (!dead[v])
        {
            index[v] = static_cast<std::uint32_t>(order.size());
            order.push_back(v);
        }
    TriMesh out;
    gather_vertices(out, work, order);
    out.origin = work.origin;
    out.faces.reserve(input_faces); // at most (a collapse removes one face or two, a zip none)
    for (const Face& t : fans.faces)
        if (t[0] != Fans::kDead)
            out.faces.push_back({index[t[0]], index[t[1]], index[t[2]]});
    if (out.has_normals())
        compute_normals(out);
    mesh = std::move(out);
    result.kept = std::move(order);
    return result;
}

} // namespace colorsurf::mesh
