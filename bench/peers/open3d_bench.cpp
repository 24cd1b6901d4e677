// SPDX-License-Identifier: MIT
// colorsurf vs Open3D reading the same files in one process: the ASC/XYZRGB text reader and
// the binary PLY reader (issue 2: text >= 3x, binary PLY >= 2x Open3D's).
#include "bench_data.h"
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/mesh/triangulate.h"
#include "filters.h"
#include "mesh_decimation.h"
#include "mesh_smoothing.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <cmath>
#include <limits>
#include <map>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/PointCloudIO.h>
#include <tbb/global_control.h>

namespace colorsurf::bench
{
namespace
{

constexpr std::uint32_t kPoints = 1'000'000;

void colorsurf_read(benchmark::State& state, const std::string& extension)
{
    const auto path = file_of(kPoints, extension);
    std::size_t n = 0;
    for (auto _ : state)
    {
        const ScanCloud cloud = io::read_scan(path);
        n = cloud.size();
        benchmark::DoNotOptimize(cloud.positions.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
    state.SetBytesProcessed(
        static_cast<int64_t>(state.iterations() * std::filesystem::file_size(path)));
}

void open3d_read(benchmark::State& state, const std::string& extension)
{
    const auto path = file_of(kPoints, extension);
    std::size_t n = 0;
    for (auto _ : state)
    {
        open3d::geometry::PointCloud pcd;
        open3d::io::ReadPointCloudOption option;
        option.print_progress = false;
        if (!open3d::io::ReadPointCloud(path.string(), pcd, option))
            state.SkipWithError("Open3D could not read the file");
        n = pcd.points_.size();
        benchmark::DoNotOptimize(pcd.points_.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
    state.SetBytesProcessed(
        static_cast<int64_t>(state.iterations() * std::filesystem::file_size(path)));
}

// Text: Open3D's xyzrgb reader against ours on the same .xyzrgb file, and ours on the .asc
// (scan lines, 0..255 colors) of the same points.
void BM_Text_Open3D_xyzrgb(benchmark::State& s)
{
    open3d_read(s, ".xyzrgb");
}
void BM_Text_colorsurf_xyzrgb(benchmark::State& s)
{
    colorsurf_read(s, ".xyzrgb");
}
void BM_Text_colorsurf_asc(benchmark::State& s)
{
    colorsurf_read(s, ".asc");
}
void BM_PlyBinary_Open3D(benchmark::State& s)
{
    open3d_read(s, ".ply");
}
void BM_PlyBinary_colorsurf(benchmark::State& s)
{
    colorsurf_read(s, ".ply");
}

BENCHMARK(BM_Text_Open3D_xyzrgb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Text_colorsurf_xyzrgb)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Text_colorsurf_asc)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlyBinary_Open3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlyBinary_colorsurf)->Unit(benchmark::kMillisecond);

// Filters on the same 1M-point cloud with the same parameters. Open3D runs with OpenMP on every
// core; colorsurf with TBB on every core.
open3d::geometry::PointCloud to_open3d(const ScanCloud& cloud)
{
    open3d::geometry::PointCloud pcd;
    pcd.points_.reserve(cloud.size());
    pcd.colors_.reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        pcd.points_.push_back(cloud.positions[i].cast<double>());
        const Rgb8 c = cloud.colors[i];
        pcd.colors_.emplace_back(c.r / 255.0, c.g / 255.0, c.b / 255.0);
    }
    return pcd;
}

void BM_StatisticalOutliers_Open3D(benchmark::State& state)
{
    const auto pcd = to_open3d(scan_of(kPoints));
    std::size_t kept = 0;
    for (auto _ : state)
        kept = std::get<1>(pcd.RemoveStatisticalOutliers(kK, kStd)).size();
    report_filter(state, kept, pcd.points_.size());
}

void BM_VoxelDownsample_Open3D(benchmark::State& state)
{
    const auto pcd = to_open3d(scan_of(kPoints));
    std::size_t kept = 0;
    for (auto _ : state)
        kept = pcd.VoxelDownSample(kVoxel)->points_.size();
    report_filter(state, kept, pcd.points_.size());
}

BENCHMARK(BM_StatisticalOutliers_Open3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StatisticalOutliers_colorsurf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample_Open3D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample_colorsurf)->Unit(benchmark::kMillisecond);

// Mesh smoothing on the same colored scan mesh (triangulated once), 10 iterations, the same
// λ and μ, uniform weights: Open3D's FilterSmoothLaplacian and FilterSmoothTaubin (OpenMP) against
// mesh::smooth_mesh (TBB). Each iteration starts from a fresh copy, outside the timing.
open3d::geometry::TriangleMesh to_open3d(const TriMesh& m)
{
    open3d::geometry::TriangleMesh out;
    out.vertices_.reserve(m.vertex_count());
    for (const Vec3f& p : m.positions)
        out.vertices_.push_back(p.cast<double>());
    for (const Rgb8 c : m.colors)
        out.vertex_colors_.emplace_back(c.r / 255.0, c.g / 255.0, c.b / 255.0);
    for (const Face& f : m.faces)
        out.triangles_.emplace_back(int(f[0]), int(f[1]), int(f[2]));
    return out;
}

void BM_MeshLaplace_Open3D(benchmark::State& state)
{
    const auto o3d = to_open3d(scan_mesh(std::uint32_t(state.range(0))));
    for (auto _ : state)
        benchmark::DoNotOptimize(o3d.FilterSmoothLaplacian(
            kSmoothIterations, kLambda, open3d::geometry::MeshBase::FilterScope::Vertex));
    state.counters["vertices"] = double(o3d.vertices_.size());
}

void BM_MeshTaubin_Open3D(benchmark::State& state)
{
    const auto o3d = to_open3d(scan_mesh(std::uint32_t(state.range(0))));
    for (auto _ : state)
        benchmark::DoNotOptimize(o3d.FilterSmoothTaubin(
            kSmoothIterations, kLambda, kMu, open3d::geometry::MeshBase::FilterScope::Vertex));
    state.counters["vertices"] = double(o3d.vertices_.size());
}

void BM_MeshLaplace_colorsurf(benchmark::State& s)
{
    colorsurf_smooth(s, mesh::SmoothMethod::Laplace);
}
void BM_MeshTaubin_colorsurf(benchmark::State& s)
{
    colorsurf_smooth(s, mesh::SmoothMethod::Taubin);
}

// One Loop subdivision step: Open3D's SubdivideLoop against mesh::subdivide (both blend colors).
void BM_MeshLoop_Open3D(benchmark::State& state)
{
    const auto o3d = to_open3d(scan_mesh(std::uint32_t(state.range(0))));
    std::size_t faces = 0;
    for (auto _ : state)
        faces = o3d.SubdivideLoop(1)->triangles_.size();
    state.counters["faces"] = double(faces);
}
void BM_MeshLoop_colorsurf(benchmark::State& s)
{
    colorsurf_loop(s);
}

// Decimation (issue 13): SimplifyQuadricDecimation (plane quadrics, optimal placement, the two
// colors averaged at each collapse) with no error limit and boundary weight 1, down to the face
// count our ratio stops at, against mesh::decimate. The whole call, which builds its result
// mesh, is timed.
TriMesh from_open3d(const TriMesh& input, const open3d::geometry::TriangleMesh& m)
{
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;
    positions.reserve(m.vertices_.size());
    for (const Eigen::Vector3d& p : m.vertices_)
        positions.push_back(p.cast<float>());
    if (m.HasVertexColors())
        for (const Eigen::Vector3d& c : m.vertex_colors_)
        {
            const auto channel = [](double x)
            { return std::uint8_t(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
            colors.push_back({channel(c.x()), channel(c.y()), channel(c.z())});
        }
    std::vector<Face> faces;
    faces.reserve(m.triangles_.size());
    for (const Eigen::Vector3i& t : m.triangles_)
        faces.push_back({std::uint32_t(t.x()), std::uint32_t(t.y()), std::uint32_t(t.z())});
    return peer_result(input, std::move(positions), std::move(colors), std::move(faces));
}

void BM_Decimate_Open3D(benchmark::State& state)
{
    const TriMesh& input = scan_mesh(std::uint32_t(state.range(0)));
    const auto o3d = to_open3d(input);
    const int target = int(target_faces(input, decimate_ratio(state)));
    std::shared_ptr<open3d::geometry::TriangleMesh> result;
    for (auto _ : state)
    {
        state.PauseTiming();
        result.reset();
        state.ResumeTiming();
        result =
            o3d.SimplifyQuadricDecimation(target, std::numeric_limits<double>::infinity(), 1.0);
    }
    quality_counters(state, input, from_open3d(input, *result));
}

BENCHMARK(BM_Decimate_Open3D)->Apply(decimate_small);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_small);
BENCHMARK(BM_Decimate_Open3D)->Apply(decimate_large);
BENCHMARK(BM_Decimate_colorsurf)->Apply(decimate_large);

BENCHMARK(BM_MeshLaplace_Open3D)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLaplace_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshTaubin_Open3D)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshTaubin_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_Open3D)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MeshLoop_colorsurf)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
