// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/fill_holes.h"

#include "colorsurf/core/channels.h"
#include "colorsurf/core/error.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

namespace colorsurf::mesh
{

FillHolesParams resolve(const FillHolesParams& params)
{
    FillHolesParams p = params;
    check_param_limits(p, "FillHolesParams");
    if (p.watertight)
    {
        p.max_edges = 0;
        p.max_area = 0.0;
        p.keep_border = false;
    }
    else if (p.max_edges == 0 && p.max_area == 0.0)
        p.max_edges = kDefaultHoleEdges;
    return p;
}

namespace
{

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

using Tri = std::array<std::uint32_t, 3>;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b)
{
    return (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
}

bool degenerate(const Face& f)
{
    return f[0] == f[1] || f[1] == f[2] || f[0] == f[2];
}

// ---------------------------------------------------------------------------------------------
// The directed sides of the faces, grouped by the vertex they leave (CSR) and sorted by the
// vertex they reach, each with its face: which face runs a -> b, and how many do.

struct HalfEdges
{
    std::vector<std::uint32_t> offsets; ///< vertex_count + 1
    std::vector<std::uint32_t> target;
    std::vector<std::uint32_t> face;

    // The slots of the sides a -> b: [first, last).
    std::pair<std::uint32_t, std::uint32_t> find(std::uint32_t a, std::uint32_t b) const
    {
        const auto first = target.begin() + offsets[a], last = target.begin() + offsets[a + 1];
        const auto lo = std::lower_bound(first, last, b);
        auto hi = lo;
        while (hi != last && *hi == b)
            ++hi;
        return {std::uint32_t(lo - target.begin()), std::uint32_t(hi - target.begin())};
    }
    std::uint32_t count(std::uint32_t a, std::uint32_t b) const
    {
        const auto r = find(a, b);
        return r.second - r.first;
    }
    bool has_edge(std::uint32_t a, std::uint32_t b) const { return count(a, b) + count(b, a) > 0; }
};

HalfEdges build_half_edges(std::span<const Face> faces, std::size_t vertex_count)
{
    HalfEdges he;
    he.offsets.assign(vertex_count + 1, 0);
    for (const Face& f : faces)
        if (!degenerate(f))
            for (int k = 0; k < 3; ++k)
                ++he.offsets[f[k] + 1];
    std::partial_sum(he.offsets.begin(), he.offsets.end(), he.offsets.begin());
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sides(he.offsets.back());
    std::vector<std::uint32_t> fill(he.offsets.begin(), he.offsets.end() - 1);
    for (std::uint32_t i = 0; i < faces.size(); ++i)
        if (!degenerate(faces[i]))
            for (int k = 0; k < 3; ++k)
                sides[fill[faces[i][k]]++] = {faces[i][(k + 1) % 3], i};
    he.target.resize(sides.size());
    he.face.resize(sides.size());
    for (std::size_t v = 0; v < vertex_count; ++v)
    {
        std::sort(sides.begin() + he.offsets[v], sides.begin() + he.offsets[v + 1]);
        for (std::uint32_t s = he.offsets[v]; s < he.offsets[v + 1]; ++s)
        {
            he.target[s] = sides[s].first;
            he.face[s] = sides[s].second;
        }
    }
    return he;
}

// The corner of v in face f.
int corner_of(const Face& f, std::uint32_t v)
{
    return f[0] == v ? 0 : f[1] == v ? 1 : 2;
}

// The vertices sharing a face with v, sorted, each once.
std::vector<std::uint32_t> mesh_neighbors(const HalfEdges& he, std::span<const Face> faces,
                                          std::uint32_t v)
{
    std::vector<std::uint32_t> out;
    for (std::uint32_t s = he.offsets[v]; s < he.offsets[v + 1]; ++s)
    {
        const Face& f = faces[he.face[s]];
        out.push_back(he.target[s]);
        out.push_back(f[(corner_of(f, v) + 2) % 3]);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

// ---------------------------------------------------------------------------------------------
// Phase 1: the boundary loops. A border side is a face side a -> b that no other face runs
// either way; its hole side runs b -> a. The hole side after it leaves a, found by turning about
// a through the faces from the border side's own face to the next border side (so where two
// holes touch at a vertex each loop takes its own gap).

std::vector<BoundaryLoop> trace_loops(std::span<const Face> faces, const HalfEdges& he)
{
    // Hole side id = 3 * face + corner of the border side's start.
    auto border = [&](std::uint32_t a, std::uint32_t b)
    { return he.count(a, b) == 1 && he.count(b, a) == 0; };
    std::vector<std::uint32_t> holes;
    for (std::uint32_t f = 0; f < faces.size(); ++f)
        if (!degenerate(faces[f]))
            for (std::uint32_t k = 0; k < 3; ++k)
                if (border(faces[f][k], faces[f][(k + 1) % 3]))
                    holes.push_back(3 * f + k);
    // The hole side after h (kNone where the turn meets a non-manifold or mis-wound edge).
    auto next = [&](std::uint32_t h)
    {
        std::uint32_t f = h / 3;
        const std::uint32_t v = faces[f][h % 3];
        int k = int(h % 3);
        const std::uint32_t limit = he.offsets[v + 1] - he.offsets[v] + 2;
        for (std::uint32_t step = 0; step < limit; ++step)
        {
            const int in = (k + 2) % 3; // the side w -> v of face f
            const std::uint32_t w = faces[f][in];
            const std::uint32_t into = he.count(w, v), out = he.count(v, w);
            if (into == 1 && out == 0)
                return 3 * f + std::uint32_t(in);
            if (into != 1 || out != 1)
                return kNone;
            f = he.face[he.find(v, w).first];
            k = corner_of(faces[f], v);
        }
        return kNone;
    };
    std::unordered_map<std::uint32_t, std::uint32_t> index; // hole side -> position in holes
    index.reserve(holes.size());
    for (std::uint32_t i = 0; i < holes.size(); ++i)
        index.emplace(holes[i], i);
    std::vector<std::uint8_t> seen(holes.size(), 0);
    std::vector<BoundaryLoop> loops;
    for (std::uint32_t start = 0; start < holes.size(); ++start)
    {
        if (seen[start])
            continue;
        BoundaryLoop loop;
        std::uint32_t i = start;
        for (;;)
        {
            seen[i] = 1;
            const std::uint32_t h = holes[i];
            loop.vertices.push_back(faces[h / 3][(h % 3 + 1) % 3]); // the hole side's start
            const std::uint32_t n = next(h);
            const auto it = n == kNone ? index.end() : index.find(n);
            if (it == index.end())
            {
                loop.non_manifold = true;
                break;
            }
            if (it->second == start)
                break;
            if (seen[it->second])
            {
                loop.non_manifold = true;
                break;
            }
            i = it->second;
        }
        if (loop.non_manifold)
        {
            loops.push_back(std::move(loop));
            continue;
        }
        // Cut at each vertex met twice: the loop from its first visit back to it is simple.
        std::vector<std::uint32_t> stack;
        std::unordered_map<std::uint32_t, std::size_t> at;
        auto emit = [&](std::size_t from)
        {
            BoundaryLoop simple;
            simple.vertices.assign(stack.begin() + std::ptrdiff_t(from), stack.end());
            simple.non_manifold = simple.vertices.size() < 3;
            loops.push_back(std::move(simple));
        };
        for (const std::uint32_t v : loop.vertices)
        {
            const auto it = at.find(v);
            if (it == at.end())
            {
                at.emplace(v, stack.size());
                stack.push_back(v);
                continue;
            }
            const std::size_t p = it->second;
            emit(p);
            for (std::size_t q = p + 1; q < stack.size(); ++q)
                at.erase(stack[q]);
            stack.resize(p + 1);
        }
        emit(0);
    }
    return loops;
}

// ---------------------------------------------------------------------------------------------
// Phase 3: triangulation. Liepa's program over polygon q: W(i, k), the best triangulation of
// q_i..q_k closed by the chord (i, k), minimizes first the worst bend between adjacent faces
// (1 - cos of the dihedral angle, the mesh faces on the rim included), then the area.

struct Cost
{
    double bend = kInf;
    double area = kInf;
    bool operator<(const Cost& o) const
    {
        return bend < o.bend || (bend == o.bend && area < o.area);
    }
};

// 1 - cos of the angle between unit normal n and m (0 where m is unknown, zero).
double bend(const Vec3d& n, const Vec3d& m)
{
    return m.isZero() ? 0.0 : 1.0 - n.dot(m);
}

// The bend a nearly degenerate triangle counts: worse than any real fold, so chosen only when
// nothing else closes the polygon.
constexpr double kDegenerateBend = 4.0;

bool is_sliver(const Vec3d& cross, const Vec3d& e1, const Vec3d& e2)
{
    return !(cross.norm() > 1e-6 * (e1.squaredNorm() + e2.squaredNorm()));
}

// Forbidden(a, b) for two local vertices of the fill: the chord would be an edge the mesh has.
template <class Forbidden>
bool triangulate_program(std::span<const std::uint32_t> q, std::span<const Vec3d> outside,
                         std::span<const Vec3d> pos, const Forbidden& forbidden,
                         std::vector<Tri>& tris)
{
    const std::size_t s = q.size();
    if (s < 3)
        return false;
    if (s == 3)
    {
        tris.push_back({q[0], q[1], q[2]});
        return true;
    }
    std::vector<Cost> w(s * s);
    std::vector<std::uint32_t> best(s * s, kNone);
    std::vector<Vec3d> normal(s * s, Vec3d::Zero());
    auto at = [s](std::size_t i, std::size_t k) { return i * s + k; };
    for (std::size_t i = 0; i + 1 < s; ++i)
    {
        w[at(i, i + 1)] = {0.0, 0.0};
        normal[at(i, i + 1)] = outside[i];
    }
    for (std::size_t len = 2; len < s; ++len)
        for (std::size_t i = 0; i + len < s; ++i)
        {
            const std::size_t k = i + len;
            const bool closing = i == 0 && k == s - 1;
            if (!closing && forbidden(q[i], q[k]))
                continue;
            Cost c_best;
            std::uint32_t m_best = kNone;
            Vec3d n_best = Vec3d::Zero();
            const Vec3d& pi = pos[q[i]];
            const Vec3d& pk = pos[q[k]];
            for (std::size_t m = i + 1; m < k; ++m)
            {
                const Cost& left = w[at(i, m)];
                const Cost& right = w[at(m, k)];
                // No triangle can make the worst bend of its sides' solutions better.
                if (left.bend == kInf || right.bend == kInf ||
                    std::max(left.bend, right.bend) > c_best.bend)
                    continue;
                const Vec3d e1 = pos[q[m]] - pi, e2 = pk - pi;
                const Vec3d cr = e1.cross(e2);
                double local = kDegenerateBend;
                Vec3d n = Vec3d::Zero();
                if (!is_sliver(cr, e1, e2))
                {
                    n = cr.normalized();
                    local = std::max(bend(n, normal[at(i, m)]), bend(n, normal[at(m, k)]));
                    if (closing)
                        local = std::max(local, bend(n, outside[s - 1]));
                }
                const Cost c{std::max({local, left.bend, right.bend}),
                             0.5 * cr.norm() + left.area + right.area};
                if (c < c_best)
                {
                    c_best = c;
                    m_best = std::uint32_t(m);
                    n_best = n;
                }
            }
            w[at(i, k)] = c_best;
            best[at(i, k)] = m_best;
            normal[at(i, k)] = n_best;
        }
    if (best[at(0, s - 1)] == kNone)
        return false;
    std::vector<std::pair<std::size_t, std::size_t>> todo{{0, s - 1}};
    while (!todo.empty())
    {
        const auto [i, k] = todo.back();
        todo.pop_back();
        const std::size_t m = best[at(i, k)];
        tris.push_back({q[i], q[m], q[k]});
        if (m - i >= 2)
            todo.emplace_back(i, m);
        if (k - m >= 2)
            todo.emplace_back(m, k);
    }
    return true;
}

// The program for up to kMaxProgramEdges sides; a longer polygon is first cut by its shortest
// chord between vertices at least a quarter of the polygon apart (a balanced cut: log depth).
template <class Forbidden>
bool triangulate_polygon(std::span<const std::uint32_t> q, std::span<const Vec3d> outside,
                         std::span<const Vec3d> pos, const Forbidden& forbidden,
                         std::vector<Tri>& tris)
{
    const std::size_t s = q.size();
    if (s <= kMaxProgramEdges)
        return triangulate_program(q, outside, pos, forbidden, tris);
    const std::size_t gap = s / 4;
    double d_best = kInf;
    std::size_t a = 0, b = 0;
    for (std::size_t i = 0; i < s; ++i)
        for (std::size_t j = i + gap; j + gap <= i + s && j < s; ++j)
        {
            const double d = (pos[q[i]] - pos[q[j]]).squaredNorm();
            if (d < d_best && !forbidden(q[i], q[j]))
            {
                d_best = d;
                a = i;
                b = j;
            }
        }
    if (d_best == kInf)
        return false;
    // q_a..q_b closed by b -> a, and q_b..q_a (wrapping) closed by a -> b.
    std::vector<std::uint32_t> first(q.begin() + std::ptrdiff_t(a),
                                     q.begin() + std::ptrdiff_t(b) + 1);
    std::vector<Vec3d> first_out(outside.begin() + std::ptrdiff_t(a),
                                 outside.begin() + std::ptrdiff_t(b));
    first_out.push_back(Vec3d::Zero());
    std::vector<std::uint32_t> second;
    std::vector<Vec3d> second_out;
    for (std::size_t t = b; t != a; t = (t + 1) % s)
    {
        second.push_back(q[t]);
        second_out.push_back(outside[t]);
    }
    second.push_back(q[a]);
    second_out.push_back(Vec3d::Zero());
    return triangulate_polygon(first, first_out, pos, forbidden, tris) &&
           triangulate_polygon(second, second_out, pos, forbidden, tris);
}

// ---------------------------------------------------------------------------------------------
// A fill under construction: local vertices (the rim's first, in loop order, then the new
// ones) and its triangles, with the faces on each of its edges.

struct Fill
{
    std::uint32_t rim = 0;
    std::vector<Vec3d> pos;
    std::vector<double> scale; ///< Liepa's σ: the edge length the vertex should have around it
    std::vector<Tri> tris;
    std::vector<Vec3d> outside; ///< per rim edge i -> i + 1: the mesh face's unit normal
};

struct EdgeFaces
{
    std::uint32_t t[2] = {kNone, kNone};
};

class EdgeMap
{
public:
    explicit EdgeMap(const std::vector<Tri>& tris)
    {
        map_.reserve(tris.size() * 2);
        for (std::uint32_t t = 0; t < tris.size(); ++t)
            add(tris[t], t);
    }
    void add(const Tri& tri, std::uint32_t t)
    {
        for (int k = 0; k < 3; ++k)
        {
            EdgeFaces& e = map_[edge_key(tri[k], tri[(k + 1) % 3])];
            (e.t[0] == kNone ? e.t[0] : e.t[1]) = t;
        }
    }
    void remove(const Tri& tri, std::uint32_t t)
    {
        for (int k = 0; k < 3; ++k)
        {
            const auto it = map_.find(edge_key(tri[k], tri[(k + 1) % 3]));
            if (it == map_.end())
                continue;
            EdgeFaces& e = it->second;
            if (e.t[0] == t)
            {
                e.t[0] = e.t[1];
                e.t[1] = kNone;
            }
            else if (e.t[1] == t)
                e.t[1] = kNone;
            if (e.t[0] == kNone)
                map_.erase(it);
        }
    }
    const EdgeFaces* find(std::uint32_t a, std::uint32_t b) const
    {
        const auto it = map_.find(edge_key(a, b));
        return it == map_.end() ? nullptr : &it->second;
    }
    std::vector<std::uint64_t> keys() const
    {
        std::vector<std::uint64_t> out;
        out.reserve(map_.size());
        for (const auto& kv : map_)
            out.push_back(kv.first);
        std::sort(out.begin(), out.end()); // deterministic sweeps
        return out;
    }

private:
    std::unordered_map<std::uint64_t, EdgeFaces> map_;
};

double corner_angle(const Vec3d& at, const Vec3d& a, const Vec3d& b)
{
    const Vec3d u = a - at, v = b - at;
    return std::atan2(u.cross(v).norm(), u.dot(v));
}

Vec3d tri_cross(const Fill& fill, const Tri& t)
{
    const Vec3d& a = fill.pos[t[0]];
    return (fill.pos[t[1]] - a).cross(fill.pos[t[2]] - a);
}

// Swaps edge (a, b) for (c, d) when the angles facing it add up to more than π (it is not
// locally Delaunay) and the swap makes no sliver, no fold and no edge that exists.
template <class Forbidden>
bool relax_edge(Fill& fill, EdgeMap& edges, std::uint32_t a, std::uint32_t b,
                const Forbidden& forbidden, std::uint32_t* c_out = nullptr,
                std::uint32_t* d_out = nullptr)
{
    const EdgeFaces* e = edges.find(a, b);
    if (!e || e->t[1] == kNone)
        return false;
    std::uint32_t t1 = e->t[0], t2 = e->t[1];
    // t1 runs a -> b, t2 b -> a.
    auto runs = [&](const Tri& t, std::uint32_t x, std::uint32_t y)
    {
        for (int k = 0; k < 3; ++k)
            if (t[k] == x && t[(k + 1) % 3] == y)
                return true;
        return false;
    };
    if (!runs(fill.tris[t1], a, b))
        std::swap(t1, t2);
    if (!runs(fill.tris[t1], a, b) || !runs(fill.tris[t2], b, a))
        return false;
    auto third = [](const Tri& t, std::uint32_t x, std::uint32_t y)
    {
        for (const std::uint32_t v : t)
            if (v != x && v != y)
                return v;
        return kNone;
    };
    const std::uint32_t c = third(fill.tris[t1], a, b), d = third(fill.tris[t2], a, b);
    if (c == kNone || d == kNone || c == d)
        return false;
    const auto& p = fill.pos;
    if (corner_angle(p[c], p[a], p[b]) + corner_angle(p[d], p[a], p[b]) <= std::numbers::pi + 1e-9)
        return false;
    if (edges.find(c, d) || (c < fill.rim && d < fill.rim && forbidden(c, d)))
        return false;
    const Tri n1{c, a, d}, n2{d, b, c};
    const Vec3d x1 = tri_cross(fill, n1), x2 = tri_cross(fill, n2);
    const Vec3d old = tri_cross(fill, fill.tris[t1]) + tri_cross(fill, fill.tris[t2]);
    if (is_sliver(x1, p[a] - p[c], p[d] - p[c]) || is_sliver(x2, p[b] - p[d], p[c] - p[d]) ||
        !(x1.dot(x2) > 0.0) || !(x1.dot(old) > 0.0) || !(x2.dot(old) > 0.0))
        return false;
    edges.remove(fill.tris[t1], t1);
    edges.remove(fill.tris[t2], t2);
    fill.tris[t1] = n1;
    fill.tris[t2] = n2;
    edges.add(n1, t1);
    edges.add(n2, t2);
    if (c_out)
        *c_out = c;
    if (d_out)
        *d_out = d;
    return true;
}

// Lawson's flips: every edge once, then the four sides of each quad flipped, until none is
// left (at most 16 flips an edge: on a non-planar fill the criterion may cycle).
template <class Forbidden>
void relax_all(Fill& fill, EdgeMap& edges, const Forbidden& forbidden)
{
    std::vector<std::uint64_t> queue = edges.keys();
    std::unordered_set<std::uint64_t> queued(queue.begin(), queue.end());
    std::size_t budget = 16 * queue.size();
    for (std::size_t i = 0; i < queue.size() && budget > 0; ++i)
    {
        const std::uint64_t key = queue[i];
        queued.erase(key);
        const auto a = std::uint32_t(key >> 32), b = std::uint32_t(key);
        std::uint32_t c = kNone, d = kNone;
        if (!relax_edge(fill, edges, a, b, forbidden, &c, &d))
            continue;
        --budget;
        for (const std::uint64_t side :
             {edge_key(a, c), edge_key(c, b), edge_key(b, d), edge_key(d, a)})
            if (queued.insert(side).second)
                queue.push_back(side);
    }
}

// Phase 4: Liepa's refinement. A triangle whose centroid lies farther than σ/√2 from each
// corner (σ the larger of the corner's and the centroid's scale) is split at its centroid, and
// its sides relaxed; rounds until no triangle splits, each closed by relaxing every edge.
template <class Forbidden>
void refine_fill(Fill& fill, const Forbidden& forbidden, std::size_t max_vertices)
{
    constexpr double kAlpha = 1.4142135623730951;
    EdgeMap edges(fill.tris);
    relax_all(fill, edges, forbidden);
    for (int round = 0; round < 200; ++round)
    {
        bool split = false;
        const std::size_t count = fill.tris.size();
        for (std::uint32_t t = 0; t < count; ++t)
        {
            if (fill.pos.size() >= max_vertices)
                break;
            const Tri tri = fill.tris[t];
            const Vec3d c = (fill.pos[tri[0]] + fill.pos[tri[1]] + fill.pos[tri[2]]) / 3.0;
            const double sc = (fill.scale[tri[0]] + fill.scale[tri[1]] + fill.scale[tri[2]]) / 3.0;
            bool big = true;
            for (const std::uint32_t v : tri)
            {
                const double d = kAlpha * (c - fill.pos[v]).norm();
                big = big && d > sc && d > fill.scale[v];
            }
            if (!big)
                continue;
            const auto v = std::uint32_t(fill.pos.size());
            fill.pos.push_back(c);
            fill.scale.push_back(sc);
            edges.remove(tri, t);
            const Tri t0{tri[0], tri[1], v}, t1{tri[1], tri[2], v}, t2{tri[2], tri[0], v};
            fill.tris[t] = t0;
            fill.tris.push_back(t1);
            fill.tris.push_back(t2);
            edges.add(t0, t);
            edges.add(t1, std::uint32_t(fill.tris.size() - 2));
            edges.add(t2, std::uint32_t(fill.tris.size() - 1));
            for (int k = 0; k < 3; ++k)
                relax_edge(fill, edges, tri[k], tri[(k + 1) % 3], forbidden);
            split = true;
        }
        if (!split)
            break;
        relax_all(fill, edges, forbidden);
    }
}

// ---------------------------------------------------------------------------------------------
// Phase 5: fairing. The new vertices solve Δ²x = 0 with the rim and the ring of mesh vertices
// around it fixed: the surface joins its surroundings with their tangent plane (C1), as Liepa's
// and CGAL's fairing do. Δ is the cotangent Laplacian over the barycentric areas, on the
// refined (flat) fill; where its system has no solution, the uniform one (umbrella weights).

enum class FairWeights
{
    Cotan,
    Uniform,
};

std::vector<std::vector<std::uint32_t>> patch_neighbors(const Fill& fill)
{
    std::vector<std::vector<std::uint32_t>> nb(fill.pos.size());
    for (const Tri& t : fill.tris)
        for (int k = 0; k < 3; ++k)
        {
            nb[t[k]].push_back(t[(k + 1) % 3]);
            nb[t[k]].push_back(t[(k + 2) % 3]);
        }
    for (auto& list : nb)
    {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    return nb;
}

// The fill and the mesh around its rim with one numbering: the fill's own vertices (rim, then
// new), then the ring of mesh vertices around the rim; the fill's faces and the mesh faces at
// the rim.
struct FairPatch
{
    std::vector<Vec3d> pos;
    std::vector<Tri> faces;
};

FairPatch fair_patch(const Fill& fill, std::span<const std::uint32_t> loop,
                     std::span<const Vec3f> positions, const HalfEdges& he,
                     std::span<const Face> faces)
{
    FairPatch patch{fill.pos, fill.tris};
    std::unordered_map<std::uint32_t, std::uint32_t> local;
    for (std::uint32_t i = 0; i < fill.rim; ++i)
        local.emplace(loop[i], i);
    std::vector<std::uint32_t> around;
    for (std::uint32_t i = 0; i < fill.rim; ++i)
        for (std::uint32_t s = he.offsets[loop[i]]; s < he.offsets[loop[i] + 1]; ++s)
            around.push_back(he.face[s]);
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    for (const std::uint32_t f : around)
    {
        Tri t;
        for (int k = 0; k < 3; ++k)
        {
            const auto it = local.find(faces[f][k]);
            if (it != local.end())
                t[k] = it->second;
            else
            {
                t[k] = std::uint32_t(patch.pos.size());
                local.emplace(faces[f][k], t[k]);
                patch.pos.push_back(positions[faces[f][k]].cast<double>());
            }
        }
        patch.faces.push_back(t);
    }
    return patch;
}

// Per vertex of the patch, its neighbours with their weights and its own 1 / area (sorted by
// neighbour): complete for the fill's vertices, partial for the ring (never used).
struct Laplacian
{
    std::vector<std::vector<std::pair<std::uint32_t, double>>> weights;
    std::vector<double> inverse_area;
};

Laplacian laplacian(const FairPatch& patch, FairWeights kind)
{
    const std::size_t n = patch.pos.size();
    Laplacian lap;
    lap.weights.resize(n);
    lap.inverse_area.assign(n, 0.0);
    std::vector<double> area(n, 0.0);
    for (const Tri& t : patch.faces)
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t c = t[k], a = t[(k + 1) % 3], b = t[(k + 2) % 3];
            double w = 1.0;
            if (kind == FairWeights::Cotan)
            {
                const Vec3d u = patch.pos[a] - patch.pos[c], v = patch.pos[b] - patch.pos[c];
                const double cr = u.cross(v).norm();
                // the cotangent of the corner facing edge (a, b), kept within ±100 (a corner
                // of 0.6 degrees) so that no sliver outweighs its neighbours
                w = 0.5 * std::clamp(cr > 0.0 ? u.dot(v) / cr : 0.0, -100.0, 100.0);
                area[c] += cr / 6.0;
            }
            else
                area[c] += 1.0;
            lap.weights[a].emplace_back(b, w);
            lap.weights[b].emplace_back(a, w);
        }
    for (std::size_t v = 0; v < n; ++v)
    {
        auto& list = lap.weights[v];
        std::sort(list.begin(), list.end());
        std::size_t out = 0;
        for (std::size_t i = 0; i < list.size(); ++i)
        {
            if (out > 0 && list[out - 1].first == list[i].first)
                list[out - 1].second += list[i].second;
            else
                list[out++] = list[i];
        }
        list.resize(out);
        if (kind == FairWeights::Uniform)
        {
            // the umbrella: every neighbour 1 / valence
            for (auto& e : list)
                e.second = 1.0;
            area[v] = double(list.size());
        }
        lap.inverse_area[v] = area[v] > 0.0 ? 1.0 / area[v] : 0.0;
    }
    return lap;
}

bool fair_fill(Fill& fill, const FairPatch& patch, FairWeights kind)
{
    const std::uint32_t n = fill.rim;
    const std::size_t free = fill.pos.size() - n;
    if (free == 0)
        return true;
    const Laplacian lap = laplacian(patch, kind);
    auto is_free = [&](std::uint32_t v) { return v >= n && v < fill.pos.size(); };
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(Eigen::Index(free), 3);
    std::unordered_map<std::uint32_t, double> row;
    for (std::size_t r = 0; r < free; ++r)
    {
        row.clear();
        const auto self = std::uint32_t(n + r);
        // A_i (L²x)_i = Σ_j w_ij ((Lx)_j - (Lx)_i), (Lx)_j = 1/A_j Σ_k w_jk (x_k - x_j).
        auto add_laplacian = [&](std::uint32_t j, double scale)
        {
            const double s = scale * lap.inverse_area[j];
            for (const auto& e : lap.weights[j])
            {
                row[e.first] += s * e.second;
                row[j] -= s * e.second;
            }
        };
        for (const auto& e : lap.weights[self])
        {
            add_laplacian(e.first, e.second);
            add_laplacian(self, -e.second);
        }
        for (const auto& kv : row)
        {
            if (is_free(kv.first))
                triplets.emplace_back(Eigen::Index(r), Eigen::Index(kv.first - n), kv.second);
            else
                rhs.row(Eigen::Index(r)) -= kv.second * patch.pos[kv.first].transpose();
        }
    }
    const auto size = Eigen::Index(free);
    Eigen::SparseMatrix<double> a(size, size);
    a.setFromTriplets(triplets.begin(), triplets.end());
    a.makeCompressed();
    // The rows are L M⁻¹ L (L the symmetric weights, M the areas) on the free vertices: a
    // symmetric positive semi-definite matrix, so LDLᵀ; LU where that fails.
    Eigen::MatrixXd x;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
    if (ldlt.info() == Eigen::Success)
        x = ldlt.solve(rhs);
    if (ldlt.info() != Eigen::Success || !x.allFinite())
    {
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.analyzePattern(a);
        lu.factorize(a);
        if (lu.info() != Eigen::Success)
            return false;
        x = lu.solve(rhs);
        if (lu.info() != Eigen::Success || !x.allFinite())
            return false;
    }
    for (std::size_t r = 0; r < free; ++r)
        fill.pos[n + r] = x.row(Eigen::Index(r)).transpose();
    return true;
}

// Moves each new vertex towards the centroid of its neighbours within its tangent plane (the
// normal from its faces): evens the triangles without leaving the faired surface by more than
// the square of the step over the curvature radius.
constexpr int kTangentialSteps = 5;

void tangential_smooth(Fill& fill, int iterations)
{
    const auto nb = patch_neighbors(fill);
    std::vector<Vec3d> normal(fill.pos.size(), Vec3d::Zero());
    for (int it = 0; it < iterations; ++it)
    {
        std::fill(normal.begin(), normal.end(), Vec3d::Zero());
        for (const Tri& t : fill.tris)
        {
            const Vec3d c = tri_cross(fill, t);
            for (const std::uint32_t v : t)
                normal[v] += c;
        }
        std::vector<Vec3d> next = fill.pos;
        for (std::size_t v = fill.rim; v < fill.pos.size(); ++v)
        {
            Vec3d c = Vec3d::Zero();
            for (const std::uint32_t j : nb[v])
                c += fill.pos[j];
            c /= double(nb[v].size());
            const Vec3d nv = normal[v].normalized();
            const Vec3d d = c - fill.pos[v];
            next[v] = fill.pos[v] + 0.5 * (d - d.dot(nv) * nv);
        }
        fill.pos = std::move(next);
    }
}

// Interior edges of the fill whose faces fold back (normals more than 120 degrees apart), and
// rim edges whose fill face folds back against the mesh face.
std::size_t fill_folds(const Fill& fill)
{
    std::vector<Vec3d> normal(fill.tris.size());
    for (std::size_t t = 0; t < fill.tris.size(); ++t)
        normal[t] = tri_cross(fill, fill.tris[t]).normalized();
    const EdgeMap edges(fill.tris);
    std::size_t folds = 0;
    constexpr double kCos = -0.5;
    for (const std::uint64_t key : edges.keys())
    {
        const EdgeFaces& e = *edges.find(std::uint32_t(key >> 32), std::uint32_t(key));
        if (e.t[1] != kNone)
            folds += !(normal[e.t[0]].dot(normal[e.t[1]]) > kCos);
    }
    for (std::size_t t = 0; t < fill.tris.size(); ++t)
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t a = fill.tris[t][k], b = fill.tris[t][(k + 1) % 3];
            if (a < fill.rim && b == (a + 1) % fill.rim && !fill.outside[a].isZero())
                folds += !(normal[t].dot(fill.outside[a]) > kCos);
        }
    return folds;
}

// ---------------------------------------------------------------------------------------------
// Phase 6: channels. Each new vertex takes the harmonic blend of the rim (the mean of its fill
// neighbours, the rim fixed): within the rim's range, exactly the rim's value where the rim has
// one.

class Blender
{
public:
    explicit Blender(const Fill& fill)
        : pos_(&fill.pos)
        , rim_(fill.rim)
        , free_(fill.pos.size() - fill.rim)
    {
        if (free_ == 0)
            return;
        const auto nb = patch_neighbors(fill);
        std::vector<Eigen::Triplet<double>> triplets;
        rim_weights_.resize(free_);
        for (std::size_t r = 0; r < free_; ++r)
        {
            const auto& ring = nb[rim_ + r];
            triplets.emplace_back(Eigen::Index(r), Eigen::Index(r), double(ring.size()));
            for (const std::uint32_t j : ring)
            {
                if (j >= rim_)
                    triplets.emplace_back(Eigen::Index(r), Eigen::Index(j - rim_), -1.0);
                else
                    rim_weights_[r].push_back(j);
            }
        }
        const auto size = Eigen::Index(free_);
        Eigen::SparseMatrix<double> a(size, size);
        a.setFromTriplets(triplets.begin(), triplets.end());
        solver_.compute(a);
        ok_ = solver_.info() == Eigen::Success;
    }

    /// The new vertices' values of `channels` columns given each rim vertex's (rim × columns);
    /// the nearest rim vertex's where the system failed.
    Eigen::MatrixXd blend(const Eigen::MatrixXd& rim) const
    {
        Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(Eigen::Index(free_), rim.cols());
        for (std::size_t r = 0; r < free_; ++r)
            for (const std::uint32_t j : rim_weights_[r])
                rhs.row(Eigen::Index(r)) += rim.row(Eigen::Index(j));
        if (ok_)
        {
            Eigen::MatrixXd x = solver_.solve(rhs);
            if (solver_.info() == Eigen::Success && x.allFinite())
                return x;
        }
        Eigen::MatrixXd x(Eigen::Index(free_), rim.cols());
        for (std::size_t r = 0; r < free_; ++r)
            x.row(Eigen::Index(r)) = rim.row(Eigen::Index(nearest(r)));
        return x;
    }
    /// The rim vertex nearest new vertex r (found on the first call: only a fallback asks).
    std::uint32_t nearest(std::size_t r) const
    {
        if (nearest_.empty())
        {
            const std::vector<Vec3d>& pos = *pos_;
            nearest_.assign(free_, 0);
            for (std::size_t k = 0; k < free_; ++k)
            {
                double best = kInf;
                for (std::uint32_t j = 0; j < rim_; ++j)
                {
                    const double d = (pos[rim_ + k] - pos[j]).squaredNorm();
                    if (d < best)
                    {
                        best = d;
                        nearest_[k] = j;
                    }
                }
            }
        }
        return nearest_[r];
    }
    std::size_t free() const { return free_; }

private:
    const std::vector<Vec3d>* pos_;
    std::uint32_t rim_;
    std::size_t free_;
    std::vector<std::vector<std::uint32_t>> rim_weights_;
    mutable std::vector<std::uint32_t> nearest_;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver_;
    bool ok_ = false;
};

// Appends the fill's new vertices to every channel of `mesh` but positions.
void blend_channels(TriMesh& mesh, const Fill& fill, std::span<const std::uint32_t> loop)
{
    const Blender blender(fill);
    const std::size_t free = blender.free();
    const std::uint32_t n = fill.rim;
    visit_channels(
        [&](const ChannelInfo& info, auto& values)
        {
            using T = typename std::decay_t<decltype(values)>::value_type;
            if (info.id == ChannelId::Position || values.empty())
                return;
            if constexpr (std::is_same_v<T, Rgb8> || std::is_same_v<T, Vec3f> ||
                          std::is_floating_point_v<T>)
            {
                constexpr int cols = std::is_floating_point_v<T> ? 1 : 3;
                Eigen::MatrixXd rim(Eigen::Index(n), cols);
                for (std::uint32_t i = 0; i < n; ++i)
                {
                    const T& v = values[loop[i]];
                    if constexpr (std::is_same_v<T, Rgb8>)
                        rim.row(i) << v.r, v.g, v.b;
                    else if constexpr (std::is_same_v<T, Vec3f>)
                        rim.row(i) = v.template cast<double>().transpose();
                    else
                        rim(i, 0) = double(v);
                }
                const Eigen::MatrixXd x = blender.blend(rim);
                for (std::size_t r = 0; r < free; ++r)
                {
                    const auto row = x.row(Eigen::Index(r));
                    if constexpr (std::is_same_v<T, Rgb8>)
                        values.push_back({detail::round_color(row(0)), detail::round_color(row(1)),
                                          detail::round_color(row(2))});
                    else if constexpr (std::is_same_v<T, Vec3f>)
                    {
                        const Vec3d d = row.transpose();
                        if (info.blend == Blend::Direction)
                            values.push_back(d.norm() > 1e-12 ? Vec3f(d.normalized().cast<float>())
                                                              : values[loop[blender.nearest(r)]]);
                        else
                            values.push_back(d.cast<float>());
                    }
                    else
                        values.push_back(static_cast<T>(row(0)));
                }
            }
            else
            {
                // Bits: those the whole rim shares; other integers: the nearest rim vertex's.
                T shared = values[loop[0]];
                for (std::uint32_t i = 1; i < n; ++i)
                    shared = static_cast<T>(shared & values[loop[i]]);
                for (std::size_t r = 0; r < free; ++r)
                    values.push_back(info.blend == Blend::Flags ? shared
                                                                : values[loop[blender.nearest(r)]]);
            }
        },
        mesh);
}

// Union-find over vertices: the face-connected pieces.
std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t v)
{
    while (parent[v] != v)
    {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}

struct Box
{
    Vec3d lo = Vec3d::Constant(kInf), hi = Vec3d::Constant(-kInf);
    void add(const Vec3d& p)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    double diagonal() const { return lo.x() <= hi.x() ? (hi - lo).norm() : 0.0; }
};

} // namespace

std::vector<BoundaryLoop> find_boundary_loops(std::span<const Face> faces, std::size_t vertex_count)
{
    for (const Face& f : faces)
        for (const std::uint32_t v : f)
            if (v >= vertex_count)
                throw InvalidInput("find_boundary_loops: a face indexes vertex " +
                                   std::to_string(v) + " of " + std::to_string(vertex_count));
    return trace_loops(faces, build_half_edges(faces, vertex_count));
}

FillHolesResult fill_holes(TriMesh& mesh, const FillHolesParams& params, const Progress* progress)
{
    validate(mesh);
    FillHolesResult result;
    result.params = resolve(params);
    const FillHolesParams& p = result.params;
    FillHolesStats& st = result.stats;
    const std::size_t vertex_count = mesh.vertex_count();
    report(progress, "fill holes", 0, 1);

    // Phase 1: the loops.
    const HalfEdges he = build_half_edges(mesh.faces, vertex_count);
    const std::vector<BoundaryLoop> loops = trace_loops(mesh.faces, he);
    st.holes = loops.size();
    result.holes.resize(loops.size());
    auto pos = [&](std::uint32_t v) { return mesh.positions[v].cast<double>(); };

    // Phase 2: which to fill. Each piece's longest loop is its outer border when it spans the
    // piece.
    std::vector<std::uint32_t> parent(vertex_count);
    std::iota(parent.begin(), parent.end(), 0u);
    for (const Face& f : mesh.faces)
        for (int k = 1; k < 3; ++k)
        {
            const std::uint32_t a = find_root(parent, f[0]), b = find_root(parent, f[k]);
            if (a != b)
                parent[std::max(a, b)] = std::min(a, b);
        }
    std::unordered_map<std::uint32_t, Box> piece_box;
    std::unordered_map<std::uint32_t, std::size_t> longest; // piece -> loop
    for (std::size_t l = 0; l < loops.size(); ++l)
    {
        const auto& v = loops[l].vertices;
        HoleReport& h = result.holes[l];
        h.edges = std::uint32_t(v.size());
        for (std::size_t i = 0; i < v.size(); ++i)
            h.perimeter += (pos(v[i]) - pos(v[(i + 1) % v.size()])).norm();
        const std::uint32_t piece = find_root(parent, v[0]);
        piece_box.emplace(piece, Box{});
        const auto it = longest.find(piece);
        if (it == longest.end() || result.holes[it->second].perimeter < h.perimeter)
            longest[piece] = l;
    }
    if (p.keep_border && !piece_box.empty())
    {
        for (const Face& f : mesh.faces)
        {
            const auto it = piece_box.find(find_root(parent, f[0]));
            if (it != piece_box.end())
                for (const std::uint32_t v : f)
                    it->second.add(pos(v));
        }
    }
    std::vector<std::size_t> chosen;
    for (std::size_t l = 0; l < loops.size(); ++l)
    {
        HoleReport& h = result.holes[l];
        const auto& v = loops[l].vertices;
        if (loops[l].non_manifold)
        {
            h.status = HoleStatus::NonManifold;
            continue;
        }
        if (p.keep_border)
        {
            const std::uint32_t piece = find_root(parent, v[0]);
            if (longest.at(piece) == l)
            {
                Box box;
                for (const std::uint32_t x : v)
                    box.add(pos(x));
                if (box.diagonal() >= kBorderSpan * piece_box.at(piece).diagonal())
                {
                    h.status = HoleStatus::Border;
                    continue;
                }
            }
        }
        if (p.max_edges > 0 && h.edges > p.max_edges)
        {
            h.status = HoleStatus::TooLarge;
            continue;
        }
        if (p.max_area > 0.0)
        {
            // Any surface spanning the loop has at least its vector area.
            Vec3d vector_area = Vec3d::Zero();
            for (std::size_t i = 0; i < v.size(); ++i)
                vector_area += pos(v[i]).cross(pos(v[(i + 1) % v.size()]));
            if (0.5 * vector_area.norm() > p.max_area)
            {
                h.status = HoleStatus::TooLarge;
                continue;
            }
        }
        chosen.push_back(l);
    }

    // Phases 3 to 5, hole by hole; the mesh changes only once every hole is done.
    std::vector<Fill> fills;
    std::vector<std::size_t> filled;
    std::unordered_set<std::uint64_t> added; // edges between mesh vertices the fills made
    for (std::size_t c = 0; c < chosen.size(); ++c)
    {
        report(progress, "fill holes", c, chosen.size());
        const std::size_t l = chosen[c];
        const auto& loop = loops[l].vertices;
        HoleReport& h = result.holes[l];
        Fill fill;
        fill.rim = std::uint32_t(loop.size());
        for (const std::uint32_t v : loop)
        {
            fill.pos.push_back(pos(v));
            const auto ring = mesh_neighbors(he, mesh.faces, v);
            double sum = 0.0;
            for (const std::uint32_t w : ring)
                sum += (pos(w) - pos(v)).norm();
            fill.scale.push_back(ring.empty() ? 0.0 : sum / double(ring.size()));
        }
        // The mesh face on each rim edge i -> i + 1 runs i + 1 -> i.
        for (std::uint32_t i = 0; i < fill.rim; ++i)
        {
            const std::uint32_t a = loop[(i + 1) % fill.rim], b = loop[i];
            const Face& f = mesh.faces[he.face[he.find(a, b).first]];
            const Vec3d cr = (pos(f[1]) - pos(f[0])).cross(pos(f[2]) - pos(f[0]));
            fill.outside.push_back(cr.norm() > 0.0 ? Vec3d(cr.normalized()) : Vec3d::Zero());
        }
        auto forbidden = [&](std::uint32_t a, std::uint32_t b)
        { return he.has_edge(loop[a], loop[b]) || added.count(edge_key(loop[a], loop[b])) > 0; };
        std::vector<std::uint32_t> q(fill.rim);
        std::iota(q.begin(), q.end(), 0u);
        if (!triangulate_polygon(q, fill.outside, fill.pos, forbidden, fill.tris))
        {
            h.status = HoleStatus::Failed;
            continue;
        }
        for (const Tri& t : fill.tris)
            h.area += 0.5 * tri_cross(fill, t).norm();
        if (p.max_area > 0.0 && h.area > p.max_area)
        {
            h.status = HoleStatus::TooLarge;
            continue;
        }
        if (p.refine)
        {
            // No more new vertices than the fill's area holds at the rim's finest edge length
            // (with room), nor than the vertex indices hold.
            double smallest = kInf;
            for (const double s : fill.scale)
                if (s > 0.0)
                    smallest = std::min(smallest, s);
            const double room = smallest < kInf ? 8.0 * h.area / (smallest * smallest) : 0.0;
            const double cap = std::min(room + 4.0 * fill.rim, 1e8);
            refine_fill(fill, forbidden, fill.rim + std::size_t(cap));
        }
        if (p.fair && fill.pos.size() > fill.rim)
        {
            // Cotangent weights, else the umbrella, else the fill stays flat: whichever first
            // solves without folding a face the flat fill did not.
            const std::vector<Vec3d> flat = fill.pos;
            const std::size_t folds_before = fill_folds(fill);
            const FairPatch patch = fair_patch(fill, loop, mesh.positions, he, mesh.faces);
            bool faired = false;
            for (const FairWeights kind : {FairWeights::Cotan, FairWeights::Uniform})
            {
                if (fair_fill(fill, patch, kind) && fill_folds(fill) <= folds_before)
                {
                    faired = true;
                    break;
                }
                fill.pos = flat;
            }
            st.fair_fallbacks += !faired;
        }
        if (fill.pos.size() > fill.rim)
        {
            // Phase 5b: even the triangles out (cotangent fairing keeps the flat fill's
            // tangential spacing): a few tangential steps, then the edges relaxed again.
            const std::vector<Vec3d> before = fill.pos;
            const std::size_t folds_before = fill_folds(fill);
            tangential_smooth(fill, kTangentialSteps);
            if (fill_folds(fill) > folds_before)
                fill.pos = before;
            EdgeMap edges(fill.tris);
            relax_all(fill, edges, forbidden);
        }
        for (const Tri& t : fill.tris)
            for (int k = 0; k < 3; ++k)
                if (t[k] < fill.rim && t[(k + 1) % 3] < fill.rim)
                    added.insert(edge_key(loop[t[k]], loop[t[(k + 1) % 3]]));
        h.status = HoleStatus::Filled;
        h.new_vertices = std::uint32_t(fill.pos.size() - fill.rim);
        h.new_faces = std::uint32_t(fill.tris.size());
        fills.push_back(std::move(fill));
        filled.push_back(l);
    }
    report(progress, "fill holes", chosen.size(), chosen.size());

    // Phase 6: the new vertices and faces, every channel blended.
    std::size_t added_vertices = 0, added_faces = 0;
    for (const Fill& f : fills)
    {
        added_vertices += f.pos.size() - f.rim;
        added_faces += f.tris.size();
    }
    if (vertex_count + added_vertices > std::size_t(kNone))
        throw TooLarge("FillHolesParams.max_edges", "max_edges",
                       "the fills would make more vertices than 32-bit indices hold");
    visit_channels(
        [&](const ChannelInfo&, auto& values)
        {
            if (!values.empty())
                values.reserve(vertex_count + added_vertices);
        },
        mesh);
    mesh.faces.reserve(mesh.faces.size() + added_faces);
    for (std::size_t i = 0; i < fills.size(); ++i)
    {
        const Fill& f = fills[i];
        const auto& loop = loops[filled[i]].vertices;
        const auto base = std::uint32_t(mesh.vertex_count());
        blend_channels(mesh, f, loop);
        for (std::size_t v = f.rim; v < f.pos.size(); ++v)
            mesh.positions.push_back(f.pos[v].cast<float>());
        for (const Tri& t : f.tris)
        {
            Face face;
            for (int k = 0; k < 3; ++k)
                face[k] = t[k] < f.rim ? loop[t[k]] : base + (t[k] - f.rim);
            mesh.faces.push_back(face);
        }
    }
    for (const HoleReport& h : result.holes)
        switch (h.status)
        {
        case HoleStatus::Filled:
            ++st.filled;
            break;
        case HoleStatus::TooLarge:
            ++st.too_large;
            break;
        case HoleStatus::Border:
            ++st.border;
            break;
        case HoleStatus::NonManifold:
            ++st.non_manifold;
            break;
        case HoleStatus::Failed:
            ++st.failed;
            break;
        }
    st.new_vertices = added_vertices;
    st.new_faces = added_faces;
    return result;
}

} // namespace colorsurf::mesh
