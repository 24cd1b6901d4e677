// SPDX-License-Identifier: MIT
// What the mesh decimation peer benchmarks share (issue 13): the same colored scan mesh, the same
// face targets, our side of the comparison, and one quality report, so that every peer's binary
// runs both in one process and every row's quality figures come from the same comparison.
//
// Rows take (points, percent): the mesh of scan_mesh(points), decimated to ceil(percent / 100 ×
// its faces) faces, the target our ratio sets.
#pragma once

#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/metrics.h"
#include "mesh_smoothing.h"

#include <benchmark/benchmark.h>
#include <cmath>
#include <cstdint>
#include <vector>

namespace colorsurf::bench
{

inline double decimate_ratio(const benchmark::State& state)
{
    return double(state.range(1)) / 100.0;
}

/// The face count a peer is asked for: the one our `ratio` stops at.
inline std::size_t target_faces(const TriMesh& input, double ratio)
{
    return static_cast<std::size_t>(std::ceil(ratio * double(input.face_count())));
}

/// A peer's result as a TriMesh in the input's frame: its positions, its colors (or none),
/// its faces, with the vertices no face uses dropped.
inline TriMesh peer_result(const TriMesh& input, std::vector<Vec3f> positions,
                           std::vector<Rgb8> colors, std::vector<Face> faces)
{
    constexpr std::uint32_t kUnused = ~std::uint32_t(0);
    std::vector<std::uint32_t> index(positions.size(), kUnused);
    TriMesh out;
    out.origin = input.origin;
    for (Face& f : faces)
        for (std::uint32_t& v : f)
        {
            if (index[v] == kUnused)
            {
                index[v] = static_cast<std::uint32_t>(out.positions.size());
                out.positions.push_back(positions[v]);
                if (!colors.empty())
                    out.colors.push_back(colors[v]);
            }
            v = index[v];
        }
    out.faces = std::move(faces);
    return out;
}

/// The one quality report of every row, ours and the peers': `result` compared with `input` by
/// compare_surfaces (default samples, the same seed), once, after the timed loop.
inline void quality_counters(benchmark::State& state, const TriMesh& input, const TriMesh& result)
{
    const mesh::CompareResult c = mesh::compare_surfaces(input, result);
    state.counters["faces_in"] = double(input.face_count());
    state.counters["faces_out"] = double(result.face_count());
    state.counters["hausdorff"] = c.hausdorff;
    state.counters["mean_distance"] = c.mean_distance;
    state.counters["color_err"] = c.color_error ? c.color_error->mean : -1.0;
}

/// Ours: mesh::decimate with default parameters (6-D color quadrics) on a fresh copy, the copy
/// outside the timing.
inline void colorsurf_decimate(benchmark::State& state, double ratio)
{
    const TriMesh& m = scan_mesh(std::uint32_t(state.range(0)));
    TriMesh result;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh copy = m;
        state.ResumeTiming();
        mesh::decimate(copy, {.ratio = ratio});
        state.PauseTiming();
        result = std::move(copy);
        state.ResumeTiming();
    }
    quality_counters(state, m, result);
}

/// The rows: the 100k-point mesh three times, the 1M-point mesh once (fixed iterations, so the
/// comparison after the loop runs once a row).
inline void decimate_small(benchmark::internal::Benchmark* b)
{
    b->Args({100'000, 50})->Args({100'000, 10})->Iterations(3)->Unit(benchmark::kMillisecond);
}
inline void decimate_large(benchmark::internal::Benchmark* b)
{
    b->Args({1'000'000, 50})->Args({1'000'000, 10})->Iterations(1)->Unit(benchmark::kMillisecond);
}

inline void BM_Decimate_colorsurf(benchmark::State& state)
{
    colorsurf_decimate(state, decimate_ratio(state));
}

} // namespace colorsurf::bench
