// SPDX-License-Identifier: MIT
// colorsurf vs CGAL 5.5 hole filling on the same mesh in one process (issue 31): the six holes
// of holed_sphere() closed by Polygon_mesh_processing::triangulate_refine_and_fair_hole (Liepa's
// triangulation in its Delaunay search space, Liepa's refinement at its default density √2,
// fairing with cotangent weights and C1 continuity, SparseLU) against mesh::fill_holes
// (Liepa's program, refinement at √2, uniform bi-Laplacian fairing, SparseLU, every channel
// blended). Both fill every loop; the copy of the mesh is not timed (nor, for CGAL, the
// conversion to its Surface_mesh and the search for the border halfedges: their time is ours).
#define CGAL_EIGEN3_ENABLED 1

#include "colorsurf/mesh/fill_holes.h"
#include "holes_data.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <iterator>

namespace colorsurf::bench
{
namespace
{

// Exact predicates: with Simple_cartesian the 3D Delaunay search space of a hole whose rim lies
// on a sphere (cospherical points) never ends.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = SMesh::Vertex_index;

// Every vertex (the cut-out ones too, so indices match) and face, in order.
SMesh to_cgal(const TriMesh& m)
{
    SMesh out;
    std::vector<VertexIndex> v;
    v.reserve(m.vertex_count());
    for (const Vec3f& p : m.positions)
        v.push_back(out.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
    for (const Face& f : m.faces)
        out.add_face(v[f[0]], v[f[1]], v[f[2]]);
    return out;
}

TriMesh from_cgal(const SMesh& m)
{
    TriMesh out;
    for (const VertexIndex v : m.vertices())
    {
        const Kernel::Point_3& p = m.point(v);
        out.positions.emplace_back(float(p.x()), float(p.y()), float(p.z()));
    }
    for (const SMesh::Face_index f : m.faces())
    {
        Face face{};
        int i = 0;
        for (const VertexIndex v : CGAL::vertices_around_face(m.halfedge(f), m))
            face[i++] = std::uint32_t(v.idx());
        out.faces.push_back(face);
    }
    return out;
}

void BM_FillHoles_CGAL(benchmark::State& state)
{
    namespace PMP = CGAL::Polygon_mesh_processing;
    const TriMesh& input = holed_sphere(std::uint32_t(state.range(0)));
    const SMesh original = to_cgal(input);
    SMesh result;
    std::size_t unfaired = 0;
    for (auto _ : state)
    {
        state.PauseTiming();
        SMesh m = original;
        state.ResumeTiming();
        std::vector<SMesh::Halfedge_index> borders;
        PMP::extract_boundary_cycles(m, std::back_inserter(borders));
        unfaired = 0;
        for (const SMesh::Halfedge_index h : borders)
        {
            std::vector<SMesh::Face_index> faces;
            std::vector<VertexIndex> vertices;
            const bool faired = std::get<0>(PMP::triangulate_refine_and_fair_hole(
                m, h, std::back_inserter(faces), std::back_inserter(vertices)));
            unfaired += !faired;
        }
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    fill_counters(state, fill_quality(from_cgal(result), input.vertex_count(), input.face_count()));
    state.counters["unfaired"] = double(unfaired);
}

void BM_FillHoles_colorsurf(benchmark::State& state)
{
    const TriMesh& input = holed_sphere(std::uint32_t(state.range(0)));
    TriMesh result;
    std::size_t unfaired = 0;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh m = input;
        state.ResumeTiming();
        unfaired = mesh::fill_holes(m, {.watertight = true}).stats.fair_fallbacks;
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    fill_counters(state, fill_quality(result, input.vertex_count(), input.face_count()));
    state.counters["unfaired"] = double(unfaired);
}

BENCHMARK(BM_FillHoles_CGAL)->Arg(5)->Arg(6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FillHoles_colorsurf)->Arg(5)->Arg(6)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
