// SPDX-License-Identifier: MIT
// colorsurf vs OpenMesh on the same scan mesh in one process (issue 12): 10 iterations of
// uniform Laplace smoothing, OpenMesh's JacobiLaplaceSmootherT (C0, tangential and normal:
// uniform weights, step 0.5) against mesh::smooth_mesh with λ 0.5; one step of Loop subdivision,
// OpenMesh's LoopT (positions only: its new vertices have no color) against mesh::subdivide.
// Decimation (issue 13): DecimaterT with ModQuadricT alone (no error limit: geometry only, the
// collapsed vertex goes onto the one kept, which keeps its color) against mesh::decimate.
#include "mesh_decimation.h"
#include "mesh_smoothing.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <OpenMesh/Tools/Smoother/JacobiLaplaceSmootherT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

namespace colorsurf::bench
{
namespace
{

using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

OMesh to_openmesh(const TriMesh& m)
{
    OMesh out;
    out.request_vertex_colors();
    std::vector<OMesh::VertexHandle> v;
    v.reserve(m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
    {
        const Vec3f& p = m.positions[i];
        v.push_back(out.add_vertex(OMesh::Point(p.x(), p.y(), p.z())));
        if (m.has_colors())
            out.set_color(v.back(), OMesh::Color(m.colors[i].r, m.colors[i].g, m.colors[i].b));
    }
    for (const Face& f : m.faces)
        out.add_face(v[f[0]], v[f[1]], v[f[2]]);
    return out;
}

void BM_MeshLaplace_OpenMesh(benchmark::State& state)
{
    const OMesh original = to_openmesh(scan_mesh(std::uint32_t(state.range(0))));
    for (auto _ : state)
    {
        state.PauseTiming();
        OMesh m = original;
        m.request_face_normals();
        m.request_vertex_normals();
        m.update_normals();
        state.ResumeTiming();
        OpenMesh::Smoother::JacobiLaplaceSmootherT<OMesh> smoother(m);
        smoother.initialize(smoother.Tangential_and_Normal, smoother.C0);
        smoother.smooth(kSmoothIterations);
        benchmark::DoNotOptimize(m.point(*m.vertices_begin()));
    }
    state.counters["vertices"] = double(original.n_vertices());
}

void BM_MeshLaplace_colorsurf(benchmark::State& s)
{
    colorsurf_smooth(s, mesh::SmoothMethod::Laplace);
}

void BM_MeshLoop_OpenMesh(benchmark::State& state)
{
    const OMesh original = to_openmesh(scan_mesh(std::uint32_t(state.range(0))));
    std::size_t faces = 0;
    for (auto _ : state)
    {
        state.PauseTiming();
        OMesh m = original;
        state.ResumeTiming();
        OpenMesh::Subdivider::Uniform::LoopT<OMesh> loop;
        loop.attach(m);
        loop(1);
        loop.detach();
        faces = m.n_faces();
    }
    state.counters["faces"] = double(faces);
}

void BM_MeshLoop_colorsurf(benchmark::State& s)
{
    colorsurf_loop(s);
}

TriMesh from_openmesh(const TriMesh& input, const OMesh& m)
{
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;
    positions.reserve(m.n_vertices());
    for (const auto v : m.vertices())
    {
        const OMesh::Point& p = m.point(v);
        positions.emplace_back(p[0], p[1], p[2]);
        if (m.has_vertex_colors())
        {
            const OMesh::Color& c = m.color(v);
            colors.push_back({c[0], c[1], c[2]});
        }
    }
    std::vector<Face> faces;
    faces.reserve(m.n_faces());
    for (const auto f : m.faces())
    {
        Face face{};
        int i = 0;
        for (const auto v : m.fv_range(f))
            face[i++] = std::uint32_t(v.idx());
        faces.push_back(face);
    }
    return peer_result(input, std::move(positions), std::move(colors), std::move(faces));
}

// The status flags the decimater needs are requested outside the timing (its own request is
// then a reference count); the quadrics, the heap, the collapses and the garbage collection
// are timed.
void BM_Decimate_OpenMesh(benchmark::State& state)
{
    const TriMesh& input = scan_mesh(std::uint32_t(state.range(0)));
    const OMesh original = to_openmesh(input);
    const std::size_t target = target_faces(input, decimate_ratio(state));
    OMesh result;
    for (auto _ : state)
    {
        state.PauseTiming();
        OMesh m = original;
        m.request_vertex_status();
        m.request_edge_status();
        m.request_face_status();
        state.ResumeTiming();
        {
            OpenMesh::Decimater::DecimaterT<OMesh> decimater(m);
            OpenMesh::Decimater::ModQuadricT<OMesh>::Handle quadric;
            decimater.add(quadric);
            decimater.module(quadric).unset_max_err();
            decimater.initialize();
            decimater.decimate_to_faces(0, target);
        }
        m.garbage_collection();
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    quality_counters(state, input, from_openmesh(input, result));
}

BENCHMARK(BM_Decimate_OpenMesh)->Apply(decimate_small);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_small);
BENCHMARK(BM_Decimate_OpenMesh)->Apply(decimate_large);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_large);

BENCHMARK(BM_MeshLaplace_OpenMesh)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLaplace_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_OpenMesh)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
