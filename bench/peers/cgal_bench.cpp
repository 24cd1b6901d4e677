// SPDX-License-Identifier: MIT
// colorsurf vs CGAL 5.5 on the same colored scan mesh in one process (issue 12):
// - 10 implicit mean-curvature-flow steps: CGAL's Polygon_mesh_processing::smooth_shape (cotangent
//   Laplacian, BiCGSTAB with an incomplete LU, volume kept) against our implicit Desbrun steps
//   (cotangent Laplacian, warm-started conjugate gradients, volume kept);
// - one Loop subdivision step: Subdivision_method_3::Loop_subdivision against ours;
// - decimation (issue 13): Surface_mesh_simplification::edge_collapse with
//   GarlandHeckbert_plane_policies (plane quadrics, optimal placement, border edges weighted by
//   its default 100) down to the face count our ratio stops at, against mesh::decimate. Colors
//   ride in a vertex property map: the vertex a collapse keeps keeps its own color.
//
// The same time step on both sides: ours solves (4A_i + dt L) x' = 4A_i x with A_i the area of
// the faces around i and L the sum of (cot a + cot b); CGAL solves (A_i/6 + t L/2) x' = A_i/6 x
// (its mass matrix, its half cotangent weights), so t = dt / 12 takes the very same step.
#define CGAL_EIGEN3_ENABLED 1

#include "colorsurf/mesh/checks.h"
#include "mesh_decimation.h"
#include "mesh_smoothing.h"

#include <CGAL/IO/Color.h>
#include <CGAL/Polygon_mesh_processing/smooth_shape.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/subdivision_method_3.h>

namespace colorsurf::bench
{
namespace
{

using Kernel = CGAL::Simple_cartesian<double>;
using SMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = SMesh::Vertex_index;

SMesh to_cgal(const TriMesh& m)
{
    SMesh out;
    auto color = out.add_property_map<VertexIndex, CGAL::IO::Color>("v:color").first;
    std::vector<VertexIndex> v;
    v.reserve(m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
    {
        const Vec3f& p = m.positions[i];
        v.push_back(out.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
        if (m.has_colors())
            color[v.back()] = CGAL::IO::Color(m.colors[i].r, m.colors[i].g, m.colors[i].b);
    }
    for (const Face& f : m.faces)
        out.add_face(v[f[0]], v[f[1]], v[f[2]]);
    return out;
}

void BM_MeshImplicitMCF_CGAL(benchmark::State& state)
{
    const TriMesh& m = scan_mesh(std::uint32_t(state.range(0)));
    const SMesh original = to_cgal(m);
    const double edge = mesh::mesh_stats(m).edge_mean;
    const double time = kImplicitStep * edge * edge / 12.0;
    for (auto _ : state)
    {
        state.PauseTiming();
        SMesh copy = original;
        state.ResumeTiming();
        CGAL::Polygon_mesh_processing::smooth_shape(
            copy, time, CGAL::parameters::number_of_iterations(kSmoothIterations));
        benchmark::DoNotOptimize(copy.point(*copy.vertices().begin()));
    }
    state.counters["vertices"] = double(original.number_of_vertices());
}

void BM_MeshImplicitMCF_colorsurf(benchmark::State& s)
{
    colorsurf_implicit_mcf(s);
}

void BM_MeshLoop_CGAL(benchmark::State& state)
{
    const SMesh original = to_cgal(scan_mesh(std::uint32_t(state.range(0))));
    std::size_t faces = 0;
    for (auto _ : state)
    {
        state.PauseTiming();
        SMesh copy = original;
        state.ResumeTiming();
        CGAL::Subdivision_method_3::Loop_subdivision(copy,
                                                     CGAL::parameters::number_of_iterations(1));
        faces = copy.number_of_faces();
    }
    state.counters["faces"] = double(faces);
}

void BM_MeshLoop_colorsurf(benchmark::State& s)
{
    colorsurf_loop(s);
}

TriMesh from_cgal(const TriMesh& input, const SMesh& m)
{
    const auto [color, has_color] = m.property_map<VertexIndex, CGAL::IO::Color>("v:color");
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;
    positions.reserve(m.number_of_vertices());
    for (const VertexIndex v : m.vertices())
    {
        const Kernel::Point_3& p = m.point(v);
        positions.emplace_back(float(p.x()), float(p.y()), float(p.z()));
        if (has_color)
        {
            const CGAL::IO::Color& c = color[v];
            colors.push_back({c.red(), c.green(), c.blue()});
        }
    }
    std::vector<Face> faces;
    faces.reserve(m.number_of_faces());
    for (const SMesh::Face_index f : m.faces())
    {
        Face face{};
        int i = 0;
        for (const VertexIndex v : CGAL::vertices_around_face(m.halfedge(f), m))
            face[i++] = std::uint32_t(v.idx());
        faces.push_back(face);
    }
    return peer_result(input, std::move(positions), std::move(colors), std::move(faces));
}

/// Stops once the mesh has no more than `target` faces (CGAL 5.5 counts only edges).
struct FaceCountStop
{
    const SMesh* mesh;
    std::size_t target;

    template <class F, class Profile>
    bool operator()(const F&, const Profile&, std::size_t, std::size_t) const
    {
        return mesh->number_of_faces() <= target;
    }
};

// The quadrics (the policies' initialize), the queue, the collapses and the garbage collection
// are timed; the copy of the mesh is not.
void BM_Decimate_CGAL(benchmark::State& state)
{
    namespace SMS = CGAL::Surface_mesh_simplification;
    const TriMesh& input = scan_mesh(std::uint32_t(state.range(0)));
    const SMesh original = to_cgal(input);
    const std::size_t target = target_faces(input, decimate_ratio(state));
    SMesh result;
    for (auto _ : state)
    {
        state.PauseTiming();
        SMesh m = original;
        state.ResumeTiming();
        SMS::GarlandHeckbert_plane_policies<SMesh, Kernel> policies(m);
        SMS::edge_collapse(m, FaceCountStop{&m, target},
                           CGAL::parameters::get_cost(policies.get_cost())
                               .get_placement(policies.get_placement()));
        m.collect_garbage();
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    quality_counters(state, input, from_cgal(input, result));
}

BENCHMARK(BM_Decimate_CGAL)->Apply(decimate_small);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_small);
BENCHMARK(BM_Decimate_CGAL)->Apply(decimate_large);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_large);

BENCHMARK(BM_MeshImplicitMCF_CGAL)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshImplicitMCF_colorsurf)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_CGAL)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
