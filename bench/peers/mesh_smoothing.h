// SPDX-License-Identifier: MIT
// What the mesh-smoothing peer benchmarks share: the same scan mesh, the same parameters, and
// our side of the comparison, so each peer's binary runs both in one process.
#pragma once

#include "bench_data.h"
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/mesh/triangulate.h"

#include <benchmark/benchmark.h>
#include <map>

namespace colorsurf::bench
{

/// The colored scan mesh of scan_of(points), triangulated once.
inline const TriMesh& scan_mesh(std::uint32_t points)
{
    static std::map<std::uint32_t, TriMesh> cache;
    auto it = cache.find(points);
    if (it == cache.end())
        it = cache.emplace(points, mesh::triangulate_scan(scan_of(points)).mesh).first;
    return it->second;
}

inline constexpr int kSmoothIterations = 10;
inline constexpr double kLambda = 0.5, kMu = -0.53;

/// Ours: smooth_mesh on a fresh copy (the copy outside the timing), normals recomputed.
inline void colorsurf_smooth(benchmark::State& state, mesh::SmoothMethod method)
{
    const TriMesh& m = scan_mesh(std::uint32_t(state.range(0)));
    const mesh::MeshSmoothParams p{
        .method = method, .lambda = kLambda, .mu = kMu, .iterations = kSmoothIterations};
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh copy = m;
        state.ResumeTiming();
        benchmark::DoNotOptimize(mesh::smooth_mesh(copy, p));
    }
    state.counters["vertices"] = double(m.vertex_count());
}

} // namespace colorsurf::bench
