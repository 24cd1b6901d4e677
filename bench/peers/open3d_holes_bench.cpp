// SPDX-License-Identifier: MIT
// colorsurf vs Open3D 0.16 hole filling on the same mesh in one process (issue 31): the six
// holes of holed_sphere() closed by t::geometry::TriangleMesh::FillHoles (VTK's
// vtkFillHolesFilter: each loop triangulated, no new vertex, no fairing) against
// mesh::fill_holes with and without its refinement and fairing. The conversions to and from
// Open3D's tensor mesh are timed with it (they are part of calling it on a legacy mesh).
#include "colorsurf/mesh/fill_holes.h"
#include "holes_data.h"

#include <open3d/geometry/TriangleMesh.h>
#include <open3d/t/geometry/TriangleMesh.h>

namespace colorsurf::bench
{
namespace
{

open3d::geometry::TriangleMesh to_open3d(const TriMesh& m)
{
    open3d::geometry::TriangleMesh out;
    for (const Vec3f& p : m.positions)
        out.vertices_.emplace_back(p.x(), p.y(), p.z());
    for (const Face& f : m.faces)
        out.triangles_.emplace_back(int(f[0]), int(f[1]), int(f[2]));
    return out;
}

TriMesh from_open3d(const open3d::geometry::TriangleMesh& m)
{
    TriMesh out;
    for (const auto& p : m.vertices_)
        out.positions.emplace_back(float(p.x()), float(p.y()), float(p.z()));
    for (const auto& t : m.triangles_)
        out.faces.push_back({std::uint32_t(t.x()), std::uint32_t(t.y()), std::uint32_t(t.z())});
    return out;
}

void BM_FillHoles_Open3D(benchmark::State& state)
{
    const TriMesh& input = holed_sphere(std::uint32_t(state.range(0)));
    const open3d::geometry::TriangleMesh legacy = to_open3d(input);
    open3d::geometry::TriangleMesh result;
    for (auto _ : state)
    {
        const auto t = open3d::t::geometry::TriangleMesh::FromLegacy(legacy);
        result = t.FillHoles(1e6).ToLegacy();
    }
    fill_counters(state,
                  fill_quality(from_open3d(result), input.vertex_count(), input.face_count()));
}

void BM_FillHoles_colorsurf(benchmark::State& state, bool refine_and_fair)
{
    const TriMesh& input = holed_sphere(std::uint32_t(state.range(0)));
    TriMesh result;
    for (auto _ : state)
    {
        state.PauseTiming();
        TriMesh m = input;
        state.ResumeTiming();
        mesh::fill_holes(m,
                         {.watertight = true, .refine = refine_and_fair, .fair = refine_and_fair});
        state.PauseTiming();
        result = std::move(m);
        state.ResumeTiming();
    }
    fill_counters(state, fill_quality(result, input.vertex_count(), input.face_count()));
}

BENCHMARK(BM_FillHoles_Open3D)->Arg(5)->Arg(6)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FillHoles_colorsurf, triangulated, false)
    ->Arg(5)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_FillHoles_colorsurf, faired, true)
    ->Arg(5)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
