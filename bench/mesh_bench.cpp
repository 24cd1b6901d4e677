// SPDX-License-Identifier: MIT
// Mesh reconstruction at 1M points: scan-line triangulation (triangles/s), half-edge build,
// vertex normals and the mesh checks; the thesis' Fig 4.8 smoothing case (10 iterations of each
// method on a noisy sphere of ~10k triangles).
#include "bench_data.h"
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/normals.h"
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/mesh/triangulate.h"

#include <benchmark/benchmark.h>
#include <cmath>
#include <random>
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

// The thesis' Fig 4.8: a closed UV sphere of radius 1, 50 rings x 100 segments (9,800
// triangles), each vertex moved along its radius by noise of 1 % of the radius.
const TriMesh& noisy_sphere()
{
    static const TriMesh m = []
    {
        const std::uint32_t rings = 50, segments = 100;
        const double pi = 3.14159265358979323846;
        std::mt19937 rng(48);
        std::normal_distribution<double> noise(1.0, 0.01);
        TriMesh s;
        auto put = [&](double theta, double phi)
        {
            const double r = noise(rng);
            s.positions.emplace_back(float(r * std::sin(theta) * std::cos(phi)),
                                     float(r * std::sin(theta) * std::sin(phi)),
                                     float(r * std::cos(theta)));
        };
        put(0.0, 0.0);
        for (std::uint32_t i = 1; i < rings; ++i)
            for (std::uint32_t j = 0; j < segments; ++j)
                put(pi * i / rings, 2.0 * pi * j / segments);
        put(pi, 0.0);
        const auto south = std::uint32_t(s.positions.size() - 1);
        auto at = [&](std::uint32_t ring, std::uint32_t j)
        { return 1 + (ring - 1) * segments + j % segments; };
        for (std::uint32_t j = 0; j < segments; ++j)
        {
            s.faces.push_back({0, at(1, j), at(1, j + 1)});
            s.faces.push_back({at(rings - 1, j), south, at(rings - 1, j + 1)});
        }
        for (std::uint32_t i = 1; i + 1 < rings; ++i)
            for (std::uint32_t j = 0; j < segments; ++j)
            {
                s.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
                s.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
            }
        s.colors.assign(s.positions.size(), Rgb8{200, 120, 40});
        return s;
    }();
    return m;
}

void BM_Fig48Smooth(benchmark::State& state, mesh::MeshSmoothParams params)
{
    const TriMesh& original = noisy_sphere();
    mesh::MeshSmoothResult r;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh m = original;
        state.ResumeTiming();
        r = mesh::smooth_mesh(m, params);
    }
    state.counters["triangles"] = double(original.face_count());
    state.counters["volume_change_%"] = 100.0 * r.stats.volume_change;
}
mesh::MeshSmoothParams fig48(mesh::SmoothMethod method,
                             mesh::SmoothWeights weights = mesh::SmoothWeights::Uniform,
                             bool implicit = false)
{
    return {.method = method, .weights = weights, .implicit = implicit};
}
BENCHMARK_CAPTURE(BM_Fig48Smooth, laplace, fig48(mesh::SmoothMethod::Laplace))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fig48Smooth, taubin, fig48(mesh::SmoothMethod::Taubin))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fig48Smooth, laplace_cotan,
                  fig48(mesh::SmoothMethod::Laplace, mesh::SmoothWeights::Cotan))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fig48Smooth, desbrun_explicit, fig48(mesh::SmoothMethod::Desbrun))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Fig48Smooth, desbrun_implicit,
                  fig48(mesh::SmoothMethod::Desbrun, mesh::SmoothWeights::Cotan, true))
    ->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
