// SPDX-License-Identifier: MIT
// colorsurf vs meshoptimizer 0.18 on the same colored scan mesh in one process (issue 13):
// meshopt_simplify (edge collapses onto existing vertices, border locked, no error limit) and
// meshopt_simplifySloppy (vertex clustering on a grid, topology not kept) against
// mesh::decimate. meshoptimizer only writes a new index buffer into the input's vertices, so
// its result keeps the input's colors; it takes no colors into account.
#include "mesh_decimation.h"

#include <cfloat>
#include <meshoptimizer.h>

namespace colorsurf::bench
{
namespace
{

template <class Simplify>
void meshopt_decimate(benchmark::State& state, Simplify simplify)
{
    const TriMesh& m = scan_mesh(std::uint32_t(state.range(0)));
    std::vector<unsigned int> indices;
    indices.reserve(3 * m.face_count());
    for (const Face& f : m.faces)
        indices.insert(indices.end(), f.begin(), f.end());
    const std::size_t target_indices = 3 * target_faces(m, decimate_ratio(state));
    std::vector<unsigned int> out(indices.size()); // the worst case, as meshoptimizer asks
    std::size_t count = 0;
    float error = 0.0f;
    for (auto _ : state)
    {
        count = simplify(out.data(), indices.data(), indices.size(), m.positions.data()->data(),
                         m.vertex_count(), sizeof(Vec3f), target_indices, &error);
        benchmark::DoNotOptimize(out.data());
    }
    std::vector<Face> faces(count / 3);
    for (std::size_t i = 0; i < faces.size(); ++i)
        faces[i] = {out[3 * i], out[3 * i + 1], out[3 * i + 2]};
    state.counters["meshopt_error"] = double(error); // relative to the mesh's extent
    quality_counters(state, m, peer_result(m, m.positions, m.colors, std::move(faces)));
}

void BM_Decimate_meshopt(benchmark::State& state)
{
    meshopt_decimate(state,
                     [](unsigned int* dst, const unsigned int* idx, std::size_t n, const float* pos,
                        std::size_t vn, std::size_t stride, std::size_t target, float* err)
                     {
                         return meshopt_simplify(dst, idx, n, pos, vn, stride, target, FLT_MAX,
                                                 meshopt_SimplifyLockBorder, err);
                     });
}

void BM_Decimate_meshoptSloppy(benchmark::State& state)
{
    meshopt_decimate(
        state, [](unsigned int* dst, const unsigned int* idx, std::size_t n, const float* pos,
                  std::size_t vn, std::size_t stride, std::size_t target, float* err)
        { return meshopt_simplifySloppy(dst, idx, n, pos, vn, stride, target, FLT_MAX, err); });
}

BENCHMARK(BM_Decimate_meshopt)->Apply(decimate_small);
BENCHMARK(BM_Decimate_meshoptSloppy)->Apply(decimate_small);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_small);
BENCHMARK(BM_Decimate_meshopt)->Apply(decimate_large);
BENCHMARK(BM_Decimate_meshoptSloppy)->Apply(decimate_large);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_large);

} // namespace
} // namespace colorsurf::bench
