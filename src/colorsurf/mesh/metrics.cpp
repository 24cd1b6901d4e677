// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/metrics.h"

#include "colorsurf/core/color.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/kd_tree.h"
#include "colorsurf/core/memory.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>
#include <vector>

namespace colorsurf::mesh
{
namespace
{

// The bytes a comparison holds per sample at its peak (the samples of both surfaces, one side's
// distances and the color errors): 48 measured on `colorsurf compare --samples 4000000`.
constexpr double kBytesPerSample = 48.0;

// A point on a surface: where, and the blend of the corners that gives its color.
struct SurfacePoint
{
    Vec3f position;
    std::array<std::uint32_t, 3> corner{}; // vertex indices (a point: three times the same)
    Vec3f weight = Vec3f(1, 0, 0);         // barycentric weights of the corners
};

Vec3f color_at(const TriMesh& m, const SurfacePoint& p)
{
    Vec3f c = Vec3f::Zero();
    for (int k = 0; k < 3; ++k)
    {
        const Rgb8 v = m.colors[p.corner[k]];
        c += p.weight[k] * Vec3f(v.r, v.g, v.b);
    }
    return c;
}

// A counter-based generator (splitmix64): sample k's numbers depend on (seed, k) alone, so the
// samples are the same whatever thread draws them.
double uniform(std::uint64_t seed, std::uint64_t k, std::uint64_t stream)
{
    std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + k * 0xBF58476D1CE4E5B9ull + stream;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return double(z >> 11) * 0x1.0p-53;
}

// The vertices of a mesh's surface: every vertex of a cloud, the vertices some face uses of a
// mesh with faces.
std::vector<std::uint8_t> surface_vertices(const TriMesh& m)
{
    std::vector<std::uint8_t> used(m.vertex_count(), m.faces.empty() ? 1 : 0);
    for (const Face& f : m.faces)
        for (const std::uint32_t v : f)
            used[v] = 1;
    return used;
}

// The surface's vertices (surface_vertices), then `count` points spread over the faces by area
// (stratified: sample k falls in the k-th slice of the cumulative area), each at a uniform point
// of its face, computed in double and rounded once to float.
std::vector<SurfacePoint> sample_surface(const TriMesh& m, const std::vector<std::uint8_t>& used,
                                         std::uint32_t count, std::uint64_t seed)
{
    std::vector<SurfacePoint> out;
    out.reserve(std::size_t(std::count(used.begin(), used.end(), std::uint8_t(1))) +
                (m.faces.empty() ? 0 : count));
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
        if (used[i])
        {
            const auto v = static_cast<std::uint32_t>(i);
            out.push_back({m.positions[i], {v, v, v}});
        }
    if (m.faces.empty() || count == 0)
        return out;
    std::vector<double> cumulative(m.face_count() + 1, 0.0);
    for (std::size_t f = 0; f < m.face_count(); ++f)
    {
        const Face& t = m.faces[f];
        const Vec3d a = m.positions[t[0]].cast<double>();
        const double area = (m.positions[t[1]].cast<double>() - a)
                                .cross(m.positions[t[2]].cast<double>() - a)
                                .norm();
        cumulative[f + 1] = cumulative[f] + area;
    }
    const double total = cumulative.back();
    if (!(total > 0.0))
        return out;
    const std::size_t first = out.size();
    out.resize(first + count);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t k = r.begin(); k != r.end(); ++k)
                          {
                              const double at = (double(k) + uniform(seed, k, 0)) / count * total;
                              const auto it =
                                  std::upper_bound(cumulative.begin() + 1, cumulative.end(), at);
                              const auto f = std::min<std::size_t>(
                                  std::size_t(it - cumulative.begin()) - 1, m.face_count() - 1);
                              double u = uniform(seed, k, 1), v = uniform(seed, k, 2);
                              if (u + v > 1.0)
                              {
                                  u = 1.0 - u;
                                  v = 1.0 - v;
                              }
                              const Face& t = m.faces[f];
                              const Vec3d at_uv = (1.0 - u - v) * m.positions[t[0]].cast<double>() +
                                                  u * m.positions[t[1]].cast<double>() +
                                                  v * m.positions[t[2]].cast<double>();
                              out[first + k] = {at_uv.cast<float>(), t,
                                                Vec3f(float(1.0 - u - v), float(u), float(v))};
                          }
                      });
    return out;
}

// The closest point to p on the three edges of triangle (a, b, c) and its barycentric weights:
// for a face that names a vertex twice (an edge of length 0), where the Voronoi regions below
// divide by that length.
Vec3d closest_on_edges(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c,
                       Vec3d& weight)
{
    const Vec3d corner[3] = {a, b, c};
    double best = std::numeric_limits<double>::infinity();
    Vec3d out = a;
    for (int k = 0; k < 3; ++k)
    {
        const Vec3d& x = corner[k];
        const Vec3d e = corner[(k + 1) % 3] - x;
        const double len = e.squaredNorm();
        const double t = len > 0.0 ? std::clamp((p - x).dot(e) / len, 0.0, 1.0) : 0.0;
        const Vec3d q = x + t * e;
        if (const double d = (q - p).squaredNorm(); d < best)
        {
            best = d;
            out = q;
            weight = Vec3d::Zero();
            weight[k] = 1.0 - t;
            weight[(k + 1) % 3] += t;
        }
    }
    return out;
}

// The closest point to p on triangle (a, b, c) and its barycentric weights, by the Voronoi
// regions of the corners, edges and face (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3d closest_on_triangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c,
                          Vec3d& weight)
{
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0)
        return weight = {1, 0, 0}, a;
    const Vec3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3)
        return weight = {0, 1, 0}, b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    {
        if (!(d1 > d3)) // |ab| = 0
            return closest_on_edges(p, a, b, c, weight);
        const double t = d1 / (d1 - d3);
        return weight = {1 - t, t, 0}, a + t * ab;
    }
    const Vec3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6)
        return weight = {0, 0, 1}, c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    {
        if (!(d2 > d6)) // |ac| = 0
            return closest_on_edges(p, a, b, c, weight);
        const double t = d2 / (d2 - d6);
        return weight = {1 - t, 0, t}, a + t * ac;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    {
        if (!((d4 - d3) + (d5 - d6) > 0.0)) // |bc| = 0
            return closest_on_edges(p, a, b, c, weight);
        const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return weight = {0, 1 - t, t}, b + t * (c - b);
    }
    const double sum = va + vb + vc;
    if (!(sum > 0.0)) // a degenerate triangle that none of the tests above caught
        return closest_on_edges(p, a, b, c, weight);
    const double v = vb / sum, w = vc / sum;
    weight = {1 - v - w, v, w};
    return a + v * ab + w * ac;
}

// A bounding-volume tree over the faces of a mesh, for exact closest-point queries.
class FaceTree
{
public:
    explicit FaceTree(const TriMesh& m)
        : mesh_(m)
    {
        // A face much longer than the mean edge (a depth frame's fringe across a depth jump)
        // has a box that reaches most queries: such a face goes into the tree as the boxes of
        // its pieces (each piece a quarter of the one before, as often as halves its longest
        // edge to about two mean edges, at most 4^5 pieces), all naming the face.
        const std::size_t faces = m.face_count();
        auto longest = [&](const Face& t)
        {
            double l = 0.0;
            for (int k = 0; k < 3; ++k)
                l = std::max(l, double((m.positions[t[(k + 1) % 3]] - m.positions[t[k]]).norm()));
            return l;
        };
        double sum = 0.0;
        for (const Face& t : m.faces)
            sum += longest(t);
        const double piece = faces > 0 ? 2.0 * sum / double(faces) : 0.0;
        std::vector<std::uint8_t> level(faces, 0);
        std::vector<std::size_t> first(faces + 1, 0);
        const std::size_t budget = 4 * faces + 4096; // pieces in all, the tree's index is 32-bit
        for (std::size_t f = 0; f < faces; ++f)
        {
            const double l = longest(m.faces[f]);
            while (level[f] < 5 && l > piece * double(1u << level[f]) &&
                   first[f] + (std::size_t(1) << (2 * level[f] + 2)) + (faces - f) <= budget)
                ++level[f];
            first[f + 1] = first[f] + (std::size_t(1) << (2 * level[f]));
        }
        if (first[faces] >= (std::size_t(1) << 31))
            throw InvalidInput("compare: a mesh too large for the face tree (2^31 face pieces)");
        items_.resize(first[faces]);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces, 4096),
                          [&](const tbb::blocked_range<std::size_t>& r)
                          {
                              for (std::size_t f = r.begin(); f != r.end(); ++f)
                              {
                                  const Face& t = m.faces[f];
                                  Item* out = items_.data() + first[f];
                                  add_pieces(m.positions[t[0]], m.positions[t[1]],
                                             m.positions[t[2]], level[f],
                                             static_cast<std::uint32_t>(f), out);
                              }
                          });
        const auto n = static_cast<std::uint32_t>(items_.size());
        nodes_.resize(1 + descendants(n));
        build(0, 0, n, 1);
    }

    // The closest point of the surface to p.
    SurfacePoint closest(const Vec3f& p) const
    {
        const Vec3d q = p.cast<double>();
        double best = std::numeric_limits<double>::infinity();
        SurfacePoint out;
        std::uint32_t stack[128];
        int top = 0;
        stack[top++] = 0;
        while (top > 0)
        {
            const Node& n = nodes_[stack[--top]];
            if (box_distance(n.lo, n.hi, p) >= best)
                continue;
            if (n.count > 0)
            {
                for (std::uint32_t i = n.first; i < n.first + n.count; ++i)
                {
                    const Face& t = mesh_.faces[items_[i].face];
                    Vec3d w;
                    const Vec3d c = closest_on_triangle(q, mesh_.positions[t[0]].cast<double>(),
                                                        mesh_.positions[t[1]].cast<double>(),
                                                        mesh_.positions[t[2]].cast<double>(), w);
                    const double d = (c - q).squaredNorm();
                    if (d < best)
                    {
                        best = d;
                        out = {c.cast<float>(), t, w.cast<float>()};
                    }
                }
                continue;
            }
            // The nearer child last, so it is searched first.
            const std::uint32_t l = n.first, r = n.first + 1;
            const bool left_nearer = box_distance(nodes_[l].lo, nodes_[l].hi, p) <=
                                     box_distance(nodes_[r].lo, nodes_[r].hi, p);
            if (top + 2 > 128)
                continue; // cannot happen: the tree is balanced, depth ~log2(faces / 4)
            stack[top++] = left_nearer ? r : l;
            stack[top++] = left_nearer ? l : r;
        }
        return out;
    }

private:
    static constexpr std::uint32_t kLeaf = 4;
    struct Item // a face's box: the tree sorts these, not indices into the mesh
    {
        Vec3f lo, hi;
        std::uint32_t face;
    };
    // The boxes of the 4^level pieces of triangle (a, b, c) (midpoint splits), at out.
    static void add_pieces(const Vec3f& a, const Vec3f& b, const Vec3f& c, int level,
                           std::uint32_t face, Item*& out)
    {
        if (level == 0)
        {
            *out++ = {a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c), face};
            return;
        }
        const Vec3f ab = 0.5f * (a + b), bc = 0.5f * (b + c), ca = 0.5f * (c + a);
        add_pieces(a, ab, ca, level - 1, face, out);
        add_pieces(ab, b, bc, level - 1, face, out);
        add_pieces(ca, bc, c, level - 1, face, out);
        add_pieces(ab, bc, ca, level - 1, face, out);
    }

    struct Node
    {
        Vec3f lo, hi;
        std::uint32_t first = 0; // leaf: first index into items_; inner: the left child
        std::uint32_t count = 0; // leaf: faces; inner: 0
    };

    static double box_distance(const Vec3f& lo, const Vec3f& hi, const Vec3f& p)
    {
        const Vec3f d = (lo - p).cwiseMax(p - hi).cwiseMax(Vec3f::Zero());
        return double(d.squaredNorm());
    }

    // Fills node `index` with items_[begin, end): their box, then either a leaf or a split at
    // the median box centre along the longest side of the centres (children side by side).
    void build(std::uint32_t index, std::uint32_t begin, std::uint32_t end, std::uint32_t next)
    {
        Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
        Vec3f clo = lo, chi = hi;
        for (std::uint32_t i = begin; i < end; ++i)
        {
            lo = lo.cwiseMin(items_[i].lo);
            hi = hi.cwiseMax(items_[i].hi);
            const Vec3f c = items_[i].lo + items_[i].hi; // twice the centre: only compared
            clo = clo.cwiseMin(c);
            chi = chi.cwiseMax(c);
        }
        nodes_[index].lo = lo;
        nodes_[index].hi = hi;
        if (end - begin <= kLeaf)
        {
            nodes_[index].first = begin;
            nodes_[index].count = end - begin;
            return;
        }
        int axis = 0;
        (chi - clo).maxCoeff(&axis);
        const std::uint32_t mid = begin + (end - begin) / 2;
        std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                         [axis](const Item& x, const Item& y)
                         { return x.lo[axis] + x.hi[axis] < y.lo[axis] + y.hi[axis]; });
        // The children side by side at `next`, then the left one's descendants, then the
        // right one's: a layout fixed by the counts, so the halves build in parallel and the
        // tree is the same for any thread count.
        nodes_[index].first = next;
        const std::uint32_t right_next = next + 2 + descendants(mid - begin);
        auto left = [&] { build(next, begin, mid, next + 2); };
        auto right = [&] { build(next + 1, mid, end, right_next); };
        if (end - begin > 65536)
            tbb::parallel_invoke(left, right);
        else
        {
            left();
            right();
        }
    }

    // The nodes below the node of n faces: D(n) = 0 for a leaf, else 2 + D(n / 2) +
    // D(n - n / 2). Children of n and n + 1 faces have sizes in {n / 2, n / 2 + 1}, so the pair
    // (D(n), D(n + 1)) follows from the pair at n / 2: O(log n).
    static std::uint32_t descendants(std::uint32_t n) { return descendant_pair(n)[0]; }
    static std::array<std::uint32_t, 2> descendant_pair(std::uint32_t n)
    {
        if (n + 1 <= kLeaf)
            return {0, 0};
        if (n <= kLeaf)
            return {0, 2};                          // n + 1 splits into two leaves
        const auto [a, b] = descendant_pair(n / 2); // D(m), D(m + 1) for m = n / 2
        return n % 2 == 0 ? std::array<std::uint32_t, 2>{2 + 2 * a, 2 + a + b}
                          : std::array<std::uint32_t, 2>{2 + a + b, 2 + 2 * b};
    }

    const TriMesh& mesh_;
    std::vector<Item> items_;
    std::vector<Node> nodes_;
};

// The closest-point query on a surface: the face tree, or the point tree of a cloud.
class Surface
{
public:
    explicit Surface(const TriMesh& m)
        : mesh_(m)
        , adaptor_{m.positions}
    {
        if (!m.faces.empty())
            faces_ = std::make_unique<FaceTree>(m);
        else
            points_ = build_kd_tree(adaptor_);
    }

    SurfacePoint closest(const Vec3f& p) const
    {
        if (faces_)
            return faces_->closest(p);
        std::uint32_t index = 0;
        float d2 = 0.0f;
        nanoflann::KNNResultSet<float, std::uint32_t> result(1);
        result.init(&index, &d2);
        points_->findNeighbors(result, p.data(), nanoflann::SearchParams());
        return {mesh_.positions[index], {index, index, index}};
    }

private:
    const TriMesh& mesh_;
    PointsAdaptor adaptor_;
    std::unique_ptr<FaceTree> faces_;
    std::unique_ptr<KdTree> points_; // a cloud: closest points are points
};

ColorErrorStats stats_of(std::vector<double> values)
{
    ColorErrorStats s;
    if (values.empty())
        return s;
    double sum = 0.0;
    for (const double v : values)
        sum += v;
    s.mean = sum / double(values.size());
    const auto at = static_cast<std::size_t>(std::ceil(0.95 * double(values.size()))) - 1;
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(at), values.end());
    s.p95 = values[at];
    return s;
}

// A distance from the float sample p, 0 when below what its coordinates resolve. A sample is
// rounded once to float (at most half a float step, 2^-24 of each coordinate: under
// FLT_EPSILON·√3/2 of its largest in all), and the closest point is exact in double: a sample
// of a surface measured to that same surface is nearer than 2·FLT_EPSILON of its largest
// coordinate, and such a distance is no difference the floats of a mesh can hold.
double resolved(double distance, const Vec3f& p)
{
    const double resolution =
        2.0 * double(std::numeric_limits<float>::epsilon()) * double(p.cwiseAbs().maxCoeff());
    return distance <= resolution ? 0.0 : distance;
}

// Distances from the samples of `from` to `to` (and, when wanted, the color errors).
DistanceStats distances(const std::vector<SurfacePoint>& samples, const TriMesh& from,
                        const Surface& to, const TriMesh& to_mesh, std::vector<double>* rgb,
                        std::vector<double>* lab, const Progress* progress, std::string_view stage)
{
    std::vector<double> d(samples.size());
    if (rgb)
    {
        rgb->resize(samples.size());
        lab->resize(samples.size());
    }
    std::atomic<std::size_t> done{0};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                          {
                              const Vec3f& p = samples[i].position;
                              const SurfacePoint c = to.closest(p);
                              d[i] = resolved(double((c.position - p).norm()), p);
                              if (rgb)
                              {
                                  const Vec3d a = color_at(from, samples[i]).cast<double>();
                                  const Vec3d b = color_at(to_mesh, c).cast<double>();
                                  (*rgb)[i] = (a - b).norm();
                                  (*lab)[i] = (to_lab(a) - to_lab(b)).norm();
                              }
                          }
                          const std::size_t now = done.fetch_add(r.size()) + r.size();
                          report(progress, stage, now, samples.size());
                      });
    DistanceStats s;
    s.samples = d.size();
    double sum = 0.0;
    for (const double v : d)
    {
        s.max = std::max(s.max, v);
        sum += v;
    }
    s.mean = d.empty() ? 0.0 : sum / double(d.size());
    return s;
}

} // namespace

CompareResult compare_surfaces(const TriMesh& reference, const TriMesh& other,
                               const CompareParams& params, const Progress* progress)
{
    validate(reference);
    validate(other);
    if (reference.vertex_count() == 0 || other.vertex_count() == 0)
        throw InvalidInput("compare: a mesh without vertices has no surface to compare");
    const Surface ref_surface(reference), other_surface(other);
    const auto count = [&](const TriMesh& m)
    {
        if (params.samples > 0)
            return params.samples;
        return static_cast<std::uint32_t>(
            std::clamp<std::size_t>(4 * m.face_count(), 20'000, 500'000));
    };
    const std::vector<std::uint8_t> used_a = surface_vertices(reference),
                                    used_b = surface_vertices(other);
    // Area samples only where there is area to spread them over (sample_surface).
    const auto area_samples = [&](const TriMesh& m)
    { return m.faces.empty() ? 0.0 : double(count(m)); };
    const double samples = double(reference.vertex_count() + other.vertex_count()) +
                           area_samples(reference) + area_samples(other);
    require_memory(samples * kBytesPerSample, "CompareParams.samples", "samples",
                   std::to_string(params.samples) + " would make " + readable_count(samples) +
                       " samples of the two surfaces");
    const auto a = sample_surface(reference, used_a, count(reference), params.seed);
    const auto b = sample_surface(other, used_b, count(other), params.seed + 1);
    const bool colors = reference.has_colors() && other.has_colors();
    std::vector<double> rgb, lab;
    CompareResult r;
    r.a_to_b = distances(a, reference, other_surface, other, colors ? &rgb : nullptr, &lab,
                         progress, "compare: reference to other");
    r.b_to_a = distances(b, other, ref_surface, reference, nullptr, nullptr, progress,
                         "compare: other to reference");
    r.a_to_b.unused_vertices =
        reference.vertex_count() - std::size_t(std::count(used_a.begin(), used_a.end(), 1));
    r.b_to_a.unused_vertices =
        other.vertex_count() - std::size_t(std::count(used_b.begin(), used_b.end(), 1));
    r.hausdorff = std::max(r.a_to_b.max, r.b_to_a.max);
    r.mean_distance =
        (r.a_to_b.mean * double(r.a_to_b.samples) + r.b_to_a.mean * double(r.b_to_a.samples)) /
        double(r.a_to_b.samples + r.b_to_a.samples);
    if (colors)
    {
        r.color_error = stats_of(std::move(rgb));
        r.color_error_delta_e = stats_of(std::move(lab));
    }
    return r;
}

} // namespace colorsurf::mesh
