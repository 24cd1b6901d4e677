// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/checks.h"

#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/mesh/adjacency.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <vector>

namespace colorsurf::mesh
{

MeshStats mesh_stats(const TriMesh& mesh)
{
    validate(mesh);
    MeshStats st;
    st.vertices = mesh.vertex_count();
    st.faces = mesh.face_count();

    // Every face side as (undirected edge key, direction), sorted so the faces of an edge meet.
    std::vector<std::uint64_t> sides;
    sides.reserve(3 * st.faces);
    std::vector<std::uint8_t> used(st.vertices, 0);
    for (const Face& t : mesh.faces)
    {
        for (int k = 0; k < 3; ++k)
        {
            std::uint64_t a = t[k];
            std::uint64_t b = t[(k + 1) % 3];
            used[a] = 1;
            if (a == b)
                continue;
            const std::uint64_t forward = a < b ? 0 : 1;
            if (a > b)
                std::swap(a, b);
            // 31 bits for the smaller index and 32 for the larger leave one bit for the
            // direction (2^31 vertices would not fit in memory as a TriMesh anyway).
            sides.push_back((a << 33) | (b << 1) | forward);
        }
        const Vec3f& a = mesh.positions[t[0]];
        const Vec3f n = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
        const double area = 0.5 * double(n.norm());
        st.area += area;
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0] || !(area > 0.0))
            ++st.degenerate_faces;
    }
    st.isolated_vertices = std::size_t(std::count(used.begin(), used.end(), 0));
    std::sort(sides.begin(), sides.end());

    double sum = 0.0;
    st.edge_min = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < sides.size();)
    {
        const std::uint64_t key = sides[i] >> 1;
        std::size_t j = i;
        std::size_t forward = 0;
        while (j < sides.size() && (sides[j] >> 1) == key)
            forward += (sides[j++] & 1) == 0;
        const std::size_t count = j - i;
        ++st.edges;
        if (count == 1)
            ++st.boundary_edges;
        else if (count > 2)
            ++st.non_manifold_edges;
        else if (forward != 1)
            ++st.inconsistent_edges;
        const auto a = static_cast<std::uint32_t>(key >> 32);
        const auto b = static_cast<std::uint32_t>(key & 0xffffffffu);
        const double len = double((mesh.positions[a] - mesh.positions[b]).norm());
        st.edge_min = std::min(st.edge_min, len);
        st.edge_max = std::max(st.edge_max, len);
        sum += len;
        i = j;
    }
    if (st.edges == 0)
        st.edge_min = 0.0;
    else
        st.edge_mean = sum / double(st.edges);

    // Fans and loops from the half-edge build, which repairs what it cannot represent.
    HalfEdgeBuildStats build;
    const HalfEdgeMesh he = build_half_edge_mesh(mesh, &build);
    st.non_manifold_vertices = build.non_manifold_vertices;
    st.boundary_loops = count_boundary_loops(he);

    // Components: union-find over the vertices of each face.
    std::vector<std::uint32_t> parent(st.vertices);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t v)
    {
        while (parent[v] != v)
            v = parent[v] = parent[parent[v]];
        return v;
    };
    for (const Face& t : mesh.faces)
        for (int k = 1; k < 3; ++k)
        {
            const std::uint32_t a = find(t[0]);
            const std::uint32_t b = find(t[k]);
            if (a != b)
                parent[std::max(a, b)] = std::min(a, b);
        }
    for (std::uint32_t v = 0; v < st.vertices; ++v)
        st.components += used[v] && find(v) == v;
    return st;
}

FoldStats count_folds(const TriMesh& mesh)
{
    validate(mesh);
    const VertexAdjacency adj = build_adjacency(mesh.faces, mesh.vertex_count());
    const double cos_fold = std::cos(kFoldAngleDeg * std::numbers::pi / 180.0);
    // Parallel over vertices; the counts are sums, the same for any thread count.
    return tbb::parallel_reduce(
        tbb::blocked_range<std::uint32_t>(0, std::uint32_t(adj.vertex_count()), 4096), FoldStats{},
        [&](const tbb::blocked_range<std::uint32_t>& vertices, FoldStats st)
        {
            for (std::uint32_t v = vertices.begin(); v != vertices.end(); ++v)
            {
                const Vec3d p = mesh.positions[v].cast<double>();
                for (std::uint32_t slot = adj.offsets[v]; slot < adj.offsets[v + 1]; ++slot)
                {
                    const std::uint32_t u = adj.neighbors[slot];
                    const std::uint32_t c1 = adj.opposite[2 * slot];
                    const std::uint32_t c2 = adj.opposite[2 * slot + 1];
                    if (u < v || adj.faces_on_edge[slot] != 2 || c1 == VertexAdjacency::kNone ||
                        c2 == VertexAdjacency::kNone)
                        continue; // each edge once; border and non-manifold edges are no fold
                    // The corners lie on either side of the edge: a flat pair's normals agree.
                    const Vec3d e = mesh.positions[u].cast<double>() - p;
                    const Vec3d n1 = e.cross(mesh.positions[c1].cast<double>() - p);
                    const Vec3d n2 = -e.cross(mesh.positions[c2].cast<double>() - p);
                    const double norms = n1.norm() * n2.norm();
                    if (!(norms > 0.0))
                        continue;
                    ++st.interior_edges;
                    st.folded_edges += n1.dot(n2) < cos_fold * norms;
                }
            }
            return st;
        },
        [](FoldStats a, const FoldStats& b)
        {
            a.interior_edges += b.interior_edges;
            a.folded_edges += b.folded_edges;
            return a;
        });
}

} // namespace colorsurf::mesh
