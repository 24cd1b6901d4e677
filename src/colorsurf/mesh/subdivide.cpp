// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/subdivide.h"

#include "colorsurf/core/channels.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/memory.h"
#include "colorsurf/mesh/adjacency.h"
#include "colorsurf/mesh/normals.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <string_view>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <type_traits>

namespace colorsurf::mesh
{

SubdivideParams resolve(const SubdivideParams& params)
{
    SubdivideParams p = params;
    check_param_limits(p, "SubdivideParams");
    if (p.method == SubdivideMethod::Loop && p.min_edge != 0.0)
        throw InvalidInput("SubdivideParams.min_edge must be 0 for loop (Loop's weights assume "
                           "every edge is split), not " +
                           readable_number(p.min_edge));
    return p;
}

namespace
{

constexpr std::uint32_t kNone = VertexAdjacency::kNone;

// The curved point of edge (p1, p2) (SPEC §9, Volino/Phong), or its midpoint where the lift
// would invent surface: the normals say nothing (parallel, opposite, or edge-on), the two ends'
// lifts disagree in sign (noisy normals: one end says the surface bulges out, the other in), or
// the lift bends away from the edge's own faces (a convex edge, whose opposite corners lie below
// it, is lifted out, a concave one in); and no higher than the arc the normals' turn allows.
// `opposite` holds the edge's opposite corners (two on an inner edge, one on a border).
Vec3f curved_point(const Vec3f& p1, const Vec3f& p2, const Vec3f& n1, const Vec3f& n2,
                   std::span<const Vec3f> opposite)
{
    const Vec3d a = p1.cast<double>(), b = p2.cast<double>();
    const Vec3d mid = 0.5 * (a + b);
    const Vec3d na = n1.cast<double>(), nb = n2.cast<double>();
    const Vec3d sum = na + nb;
    // Normals more than 90 degrees apart describe a crease (or a flipped normal), not a curve
    // through both ends: the midpoint.
    if (!(sum.norm() > 1e-6) || !(na.norm() > 0.5) || !(nb.norm() > 0.5) || !(na.dot(nb) > 0.0))
        return mid.cast<float>();
    const Vec3d nq = sum.normalized();
    const double chord = (a - b).norm();
    // q_i = p'_i + h_i Nq from each end, p'_i = p + ((p_i - p) . Nq) Nq; the two p' lie
    // symmetrically about the midpoint p, so q = (q1 + q2) / 2 = p + (h1 + h2) / 2 Nq.
    auto lift = [&](const Vec3d& end, const Vec3d& n)
    {
        const Vec3d base = mid + (end - mid).dot(nq) * nq; // p'_i
        const Vec3d d = end - base;
        const double along = d.dot(n);
        if (!(std::abs(along) > 1e-12 * std::max(1.0, d.squaredNorm())))
            return 0.0; // the normal is edge-on: no curvature to follow
        const double r = d.squaredNorm() / along;
        // A circular arc between normals up to 90 degrees apart rises at most tan(22.5°)/2
        // ≈ 0.21 of its chord: beyond a quarter, the normals disagree with the edge.
        return std::clamp(r * (1.0 - n.dot(nq)), -0.25 * chord, 0.25 * chord);
    };
    const double ha = lift(a, na), hb = lift(b, nb);
    if (ha * hb < 0.0)
        return mid.cast<float>();
    double h = 0.5 * (ha + hb);
    double below = 0.0;
    for (const Vec3f& c : opposite)
        below += (c.cast<double>() - mid).dot(nq);
    if (h * below > 0.0) // lifted towards the side the faces bend to: away from them
        return mid.cast<float>();
    // No higher than the circular arc whose end tangents turn as the two normals do: its
    // sagitta is chord/2 tan(alpha/4), alpha the angle between them (on a sphere, exactly the
    // lift); an edge tilted against nearly parallel normals (noise) is no curvature.
    const double alpha = std::acos(std::clamp(na.normalized().dot(nb.normalized()), -1.0, 1.0));
    const double cap = 0.5 * chord * std::tan(0.25 * alpha);
    h = std::clamp(h, -cap, cap);
    const Vec3d q = mid + h * nq;
    return q.allFinite() ? q.cast<float>() : mid.cast<float>();
}

// The slot of neighbour `b` in `a`'s sorted list.
std::size_t slot_of(const VertexAdjacency& adj, std::uint32_t a, std::uint32_t b)
{
    const auto first = adj.neighbors.begin() + adj.offsets[a];
    const auto last = adj.neighbors.begin() + adj.offsets[a + 1];
    return static_cast<std::size_t>(std::lower_bound(first, last, b) - adj.neighbors.begin());
}

// The bytes a run holds at its peak, per face of its output (the mesh before and after a step,
// the adjacency and the output's copy for the writer): 56 to 71 measured on `colorsurf
// subdivide` of 16 and 4 million faces.
constexpr double kBytesPerFace = 64.0;

// Refuses the run before step `step` (from 0) allocates when its output would not fit: the
// output of every remaining step when every edge splits (min_edge 0: each step makes V + E
// vertices, 2E + 3F edges and 4F faces), else this step's own (which edges later steps split
// depends on this one's points). The counts of this step are exact; faces_out is the faces
// after it.
void check_size(std::size_t vertices, std::size_t edges, std::size_t faces, std::size_t added,
                std::size_t faces_out, const SubdivideParams& p, std::uint32_t step)
{
    double v = double(vertices + added), f = double(faces_out);
    if (p.min_edge == 0.0)
    {
        double e = 2.0 * double(edges) + 3.0 * double(faces);
        for (std::uint32_t s = step + 1; s < p.steps; ++s)
        {
            v += e;
            e = 2.0 * e + 3.0 * f;
            f *= 4.0;
        }
    }
    const bool whole = p.min_edge == 0.0 || step + 1 == p.steps;
    const std::string what = std::to_string(p.steps) +
                             (whole ? "" : " (at step " + std::to_string(step + 1) + ")") +
                             " would make ";
    constexpr std::string_view name = "SubdivideParams.steps";
    require_vertices(v, name, "steps", what + readable_count(v) + " vertices");
    require_memory(f * kBytesPerFace, name, "steps", what + readable_count(f) + " faces");
}

void one_step(TriMesh& mesh, const SubdivideParams& p, SubdivideStats& st, std::uint32_t step)
{
    const bool count_input = step == 0;
    const std::size_t n = mesh.vertex_count();
    const VertexAdjacency adj = build_adjacency(mesh.faces, n);
    // Edges: the slots (a, b) with a < b, numbered in slot order (deterministic).
    std::vector<std::uint32_t> edge_of_slot(adj.neighbors.size(), kNone);
    std::vector<std::uint32_t> edge_a, edge_slot;
    for (std::uint32_t a = 0; a < n; ++a)
        for (std::size_t s = adj.offsets[a]; s < adj.offsets[a + 1]; ++s)
            if (adj.neighbors[s] > a)
            {
                edge_of_slot[s] = static_cast<std::uint32_t>(edge_a.size());
                edge_a.push_back(a);
                edge_slot.push_back(static_cast<std::uint32_t>(s));
            }
    const std::size_t edges = edge_a.size();
    if (count_input)
        for (std::size_t e = 0; e < edges; ++e)
        {
            st.border_edges += adj.faces_on_edge[edge_slot[e]] == 1;
            st.non_manifold_edges += adj.faces_on_edge[edge_slot[e]] > 2;
        }

    // Which edges split, and the index of each new vertex.
    const double min2 = p.min_edge * p.min_edge;
    std::vector<std::uint32_t> new_vertex(edges, kNone);
    std::size_t added = 0, faces_out = mesh.face_count();
    for (std::size_t e = 0; e < edges; ++e)
    {
        const std::uint32_t a = edge_a[e], b = adj.neighbors[edge_slot[e]];
        if (p.min_edge == 0.0 ||
            double((mesh.positions[a] - mesh.positions[b]).squaredNorm()) > min2)
        {
            new_vertex[e] = kNone - 1; // numbered below, once the sizes are known to fit
            ++added;
            faces_out += adj.faces_on_edge[edge_slot[e]]; // each face on it gains one
        }
    }
    if (added == 0)
        return;
    check_size(n, edges, mesh.face_count(), added, faces_out, p, step);
    std::uint32_t next = static_cast<std::uint32_t>(n);
    for (std::uint32_t& v : new_vertex)
        if (v != kNone)
            v = next++;
    st.split_edges += added;

    std::vector<Vec3f> normals;
    if (p.method == SubdivideMethod::Curved)
        normals = mesh.has_normals() ? mesh.normals : vertex_normals(mesh);

    TriMesh out;
    resize_channels(out, mesh, n + added);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                              set_vertex(out, v, mesh, v);
                      });
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, edges, 4096),
        [&](const tbb::blocked_range<std::size_t>& r)
        {
            for (std::size_t e = r.begin(); e != r.end(); ++e)
            {
                const std::uint32_t v = new_vertex[e];
                if (v == kNone)
                    continue;
                const std::uint32_t a = edge_a[e], b = adj.neighbors[edge_slot[e]];
                set_lerp(out, v, mesh, a, b, 0.5); // every channel: the ends' blend
                const Vec3f& pa = mesh.positions[a];
                const Vec3f& pb = mesh.positions[b];
                if (p.method == SubdivideMethod::Curved)
                {
                    std::array<Vec3f, 2> opposite;
                    std::size_t corners = 0;
                    const std::size_t slot = edge_slot[e];
                    if (adj.faces_on_edge[slot] <= 2)
                        for (std::size_t k = 0; k < adj.faces_on_edge[slot]; ++k)
                            if (const std::uint32_t c = adj.opposite[2 * slot + k]; c != kNone)
                                opposite[corners++] = mesh.positions[c];
                    out.positions[v] = curved_point(pa, pb, normals[a], normals[b],
                                                    std::span(opposite.data(), corners));
                }
                else if (p.method == SubdivideMethod::Loop && adj.faces_on_edge[edge_slot[e]] == 2)
                {
                    // Loop's edge rule: 3/8 of each end, 1/8 of each opposite corner.
                    const std::uint32_t c = adj.opposite[2 * edge_slot[e]];
                    const std::uint32_t d = adj.opposite[2 * edge_slot[e] + 1];
                    out.positions[v] =
                        0.375f * (pa + pb) + 0.125f * (mesh.positions[c] + mesh.positions[d]);
                    if (mesh.has_colors())
                    {
                        const Rgb8 &ca = mesh.colors[a], &cb = mesh.colors[b], &cc = mesh.colors[c],
                                   &cd = mesh.colors[d];
                        auto mix = [](int x, int y, int z, int w)
                        { return detail::round_color(0.375 * (x + y) + 0.125 * (z + w)); };
                        out.colors[v] = {mix(ca.r, cb.r, cc.r, cd.r), mix(ca.g, cb.g, cc.g, cd.g),
                                         mix(ca.b, cb.b, cc.b, cd.b)};
                    }
                }
            }
        });
    if (p.method == SubdivideMethod::Loop)
    {
        // Loop's vertex rule on the old vertices (positions only: a color sample stays).
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, n, 4096),
            [&](const tbb::blocked_range<std::size_t>& r)
            {
                for (std::size_t v = r.begin(); v != r.end(); ++v)
                {
                    const Vec3f& x = mesh.positions[v];
                    if (adj.kind[v] == VertexKind::Interior)
                    {
                        const auto nb = adj.neighbors_of(v);
                        const double k = double(nb.size());
                        const double c = 0.375 + 0.25 * std::cos(2.0 * std::numbers::pi / k);
                        const auto beta = static_cast<float>((0.625 - c * c) / k);
                        Vec3f sum = Vec3f::Zero();
                        for (const std::uint32_t u : nb)
                            sum += mesh.positions[u];
                        out.positions[v] = (1.0f - float(k) * beta) * x + beta * sum;
                    }
                    else if (adj.kind[v] == VertexKind::Boundary)
                    {
                        Vec3f sum = Vec3f::Zero();
                        int ends = 0;
                        for (std::size_t s = adj.offsets[v]; s < adj.offsets[v + 1]; ++s)
                            if (adj.faces_on_edge[s] == 1)
                            {
                                sum += mesh.positions[adj.neighbors[s]];
                                ++ends;
                            }
                        if (ends == 2)
                            out.positions[v] = 0.75f * x + 0.125f * sum;
                    }
                }
            });
    }

    // Faces: 1 -> 1, 2, 3 or 4 by how many of their edges split; orientation kept.
    auto mid = [&](std::uint32_t a, std::uint32_t b)
    {
        const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
        return new_vertex[edge_of_slot[slot_of(adj, lo, hi)]];
    };
    out.faces.reserve(mesh.faces.size() * 4);
    for (const Face& f : mesh.faces)
    {
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
        {
            out.faces.push_back(f); // degenerate: not in the table, kept as it was
            continue;
        }
        const std::uint32_t m[3] = {mid(f[0], f[1]), mid(f[1], f[2]), mid(f[2], f[0])};
        const int split = (m[0] != kNone) + (m[1] != kNone) + (m[2] != kNone);
        if (split == 0)
        {
            out.faces.push_back(f);
            continue;
        }
        if (split == 3)
        {
            out.faces.push_back({f[0], m[0], m[2]});
            out.faces.push_back({f[1], m[1], m[0]});
            out.faces.push_back({f[2], m[2], m[1]});
            out.faces.push_back({m[0], m[1], m[2]});
            ++st.faces_1to4;
            continue;
        }
        // Rotate the corners so that edge 0 (a, b) splits and, with two splits, edge 1 (b, c)
        // too.
        int k = 0;
        if (split == 1)
            k = m[0] != kNone ? 0 : m[1] != kNone ? 1 : 2;
        else
            k = m[2] == kNone ? 0 : m[0] == kNone ? 1 : 2;
        const std::uint32_t a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
        const std::uint32_t mab = m[k], mbc = m[(k + 1) % 3];
        if (split == 1)
        {
            out.faces.push_back({a, mab, c});
            out.faces.push_back({mab, b, c});
            ++st.faces_1to2;
            continue;
        }
        out.faces.push_back({mab, b, mbc});
        // The quad (a, mab, mbc, c) by its shorter diagonal.
        const auto& x = out.positions;
        if ((x[a] - x[mbc]).squaredNorm() <= (x[mab] - x[c]).squaredNorm())
        {
            out.faces.push_back({a, mab, mbc});
            out.faces.push_back({a, mbc, c});
        }
        else
        {
            out.faces.push_back({a, mab, c});
            out.faces.push_back({mab, mbc, c});
        }
        ++st.faces_1to3;
    }
    out.origin = mesh.origin;
    mesh = std::move(out);
}

} // namespace

SubdivideResult subdivide(TriMesh& mesh, const SubdivideParams& params, const Progress* progress)
{
    validate(mesh);
    SubdivideResult result;
    result.params = resolve(params);
    const bool had_normals = mesh.has_normals();
    // On a copy (a quarter of the first step's output at most): a step refused as too large, or
    // cancelled, leaves the mesh as it was.
    TriMesh work = mesh;
    for (std::uint32_t s = 0; s < result.params.steps; ++s)
    {
        report(progress, "subdivide", s, result.params.steps);
        one_step(work, result.params, result.stats, s);
    }
    report(progress, "subdivide", result.params.steps, result.params.steps);
    if (had_normals)
        compute_normals(work);
    mesh = std::move(work);
    return result;
}

} // namespace colorsurf::mesh
