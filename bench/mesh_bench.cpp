// SPDX-License-Identifier: MIT
// Mesh reconstruction at 1M points: scan-line triangulation (triangles/s), half-edge build,
// vertex normals and the mesh checks.
#include "bench_data.h"
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/normals.h"
#include "colorsurf/mesh/triangulate.h"

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

namespace colorsurf::bench
{
namespace
{

// state.range(0) = points, state.range(1) = threads.
void BM_Triangulate(benchmark::State& state, bool grid)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                std::size_t(state.range(1)));
    ScanCloud cloud = scan_of(std::uint32_t(state.range(0)));
    if (!grid)
        cloud.sample_index.clear(); // the shortest-diagonal walk
    std::size_t triangles = 0;
    for (auto _ : state)
    {
        const mesh::TriangulateResult r = mesh::triangulate_scan(cloud);
        triangles = r.mesh.face_count();
        benchmark::DoNotOptimize(r.mesh.faces.data());
    }
    state.counters["triangles"] = double(triangles);
    state.counters["triangles/s"] =
        benchmark::Counter(double(triangles), benchmark::Counter::kIsIterationInvariantRate);
    state.SetItemsProcessed(int64_t(state.iterations()) * state.range(0));
}
BENCHMARK_CAPTURE(BM_Triangulate, grid, true)
    ->ArgsProduct({{100'000, 1'000'000}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Triangulate, walk, false)
    ->ArgsProduct({{100'000, 1'000'000}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

const TriMesh& mesh_of(std::uint32_t points)
{
    static std::map<std::uint32_t, TriMesh> cache;
    auto it = cache.find(points);
    if (it == cache.end())
        it = cache.emplace(points, mesh::triangulate_scan(scan_of(points)).mesh).first;
    return it->second;
}

void BM_HalfEdgeBuild(benchmark::State& state)
{
    const TriMesh& m = mesh_of(std::uint32_t(state.range(0)));
    for (auto _ : state)
    {
        HalfEdgeMesh he = build_half_edge_mesh(m);
        benchmark::DoNotOptimize(he.to.data());
    }
    state.counters["faces/s"] =
        benchmark::Counter(double(m.face_count()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_HalfEdgeBuild)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

void BM_VertexNormals(benchmark::State& state, mesh::NormalWeighting weighting)
{
    const TriMesh& m = mesh_of(std::uint32_t(state.range(0)));
    for (auto _ : state)
    {
        auto n = mesh::vertex_normals(m, weighting);
        benchmark::DoNotOptimize(n.data());
    }
    state.counters["faces/s"] =
        benchmark::Counter(double(m.face_count()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_VertexNormals, unweighted, mesh::NormalWeighting::Unweighted)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VertexNormals, area, mesh::NormalWeighting::Area)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VertexNormals, angle, mesh::NormalWeighting::Angle)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

void BM_MeshStats(benchmark::State& state)
{
    const TriMesh& m = mesh_of(std::uint32_t(state.range(0)));
    for (auto _ : state)
        benchmark::DoNotOptimize(mesh::mesh_stats(m).edges);
}
BENCHMARK(BM_MeshStats)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
