// SPDX-License-Identifier: MIT
// What the mesh smoothing and subdivision peer benchmarks share: the same scan mesh, the same
// parameters, and our side of the comparison, so each peer's binary runs both in one process.
#pragma once

#include "bench_data.h"
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/mesh/subdivide.h"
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

/// The implicit mean-curvature flow steps: ours in squared mean edge lengths (our default).
inline constexpr double kImplicitStep = 1.0;

/// Ours: smooth_mesh on a fresh copy (the copy outside the timing), normals recomputed.
inline void colorsurf_smooth(benchmark::State& state, const mesh::MeshSmoothParams& p)
{
    const TriMesh& m = scan_mesh(std::uint32_t(state.range(0)));
    mesh::MeshSmoothStats stats;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh copy = m;
        state.ResumeTiming();
        stats = mesh::smooth_mesh(copy, p).stats;
    }
    state.counters["vertices"] = double(m.vertex_count());
    if (p.implicit)
        state.counters["cg_iterations"] = double(stats.solver_iterations);
}

inline void colorsurf_smooth(benchmark::State& state, mesh::SmoothMethod method)
{
    colorsurf_smooth(
        state, {.method = method, .lambda = kLambda, .mu = kMu, .iterations = kSmoothIterations});
}

/// Ours: 10 implicit Desbrun steps (cotangent weights, volume kept), on a fresh copy.
inline void colorsurf_implicit_mcf(benchmark::State& state)
{
    colorsurf_smooth(state, {.method = mesh::SmoothMethod::Desbrun,
                             .iterations = kSmoothIterations,
                             .implicit = true,
                             .step = kImplicitStep});
}

/// Ours: one step of Loop subdivision on a fresh copy, colors blended by Loop's weights.
inline void colorsurf_loop(benchmark::State& state)
{
    const TriMesh& m = scan_mesh(std::uint32_t(state.range(0)));
    std::size_t faces = 0;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh copy = m;
        state.ResumeTiming();
        benchmark::DoNotOptimize(
            mesh::subdivide(copy, {.method = mesh::SubdivideMethod::Loop, .steps = 1}));
        faces = copy.face_count();
    }
    state.counters["faces"] = double(faces);
}

} // namespace colorsurf::bench
