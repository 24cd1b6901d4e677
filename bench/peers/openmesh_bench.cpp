// SPDX-License-Identifier: MIT
// colorsurf vs OpenMesh on the same scan mesh in one process (issue 12): 10 iterations of
// uniform Laplace smoothing, OpenMesh's JacobiLaplaceSmootherT (C0, tangential and normal:
// uniform weights, step 0.5) against mesh::smooth_mesh with λ 0.5; one step of Loop subdivision,
// OpenMesh's LoopT (positions only: its new vertices have no color) against mesh::subdivide.
#include "mesh_smoothing.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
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

BENCHMARK(BM_MeshLaplace_OpenMesh)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLaplace_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_OpenMesh)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
