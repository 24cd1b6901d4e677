// SPDX-License-Identifier: MIT
// Hole filling (issue 31): the six holes of holed_sphere() closed (triangulation, refinement,
// fairing, colors), with the fill's accuracy as counters. bench/peers/cgal_holes_bench.cpp
// runs CGAL's triangulate_refine_and_fair_hole on the same mesh.
#include "colorsurf/mesh/fill_holes.h"
#include "holes_data.h"

#include <benchmark/benchmark.h>

namespace colorsurf::bench
{
namespace
{

// state.range(0) = icosphere level.
void BM_FillHoles(benchmark::State& state)
{
    const TriMesh& input = holed_sphere(std::uint32_t(state.range(0)));
    TriMesh result;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh m = input;
        state.ResumeTiming();
        mesh::fill_holes(m, {.watertight = true});
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    fill_counters(state, fill_quality(result, input.vertex_count(), input.face_count()));
}
BENCHMARK(BM_FillHoles)->Arg(5)->Arg(6)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
