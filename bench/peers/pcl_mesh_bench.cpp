// SPDX-License-Identifier: MIT
// colorsurf vs PCL's OrganizedFastMesh on the same organized 1M-point scan (issue 4: colorsurf
// must be faster). The scan is the rotating sphere of bench_data.h, every ray a hit: a
// 1000 × 1000 grid, rows = scan lines.
#include "bench_data.h"
#include "colorsurf/mesh/triangulate.h"

#include <benchmark/benchmark.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>
#include <tbb/global_control.h>

namespace colorsurf::bench
{
namespace
{

constexpr std::uint32_t kPoints = 1'000'000;

// The scan as PCL's organized cloud: one row per scan line, one column per sample slot,
// missing samples NaN (there are none in this scan, but the layout would hold them).
pcl::PointCloud<pcl::PointXYZRGB>::Ptr to_organized(const ScanCloud& cloud)
{
    std::uint32_t width = 0;
    for (auto s : cloud.sample_index)
        width = std::max(width, s + 1);
    auto pc = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
    pcl::PointXYZRGB nan;
    nan.x = nan.y = nan.z = std::numeric_limits<float>::quiet_NaN();
    pc->resize(std::size_t(width) * cloud.line_count(), nan);
    pc->width = width;
    pc->height = std::uint32_t(cloud.line_count());
    pc->is_dense = false;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
        for (std::size_t i = cloud.line_offsets[k]; i < cloud.line_offsets[k + 1]; ++i)
        {
            pcl::PointXYZRGB& p = (*pc)[k * width + cloud.sample_index[i]];
            p.x = cloud.positions[i].x();
            p.y = cloud.positions[i].y();
            p.z = cloud.positions[i].z();
            p.r = cloud.colors[i].r;
            p.g = cloud.colors[i].g;
            p.b = cloud.colors[i].b;
        }
    return pc;
}

void report(benchmark::State& state, std::size_t triangles)
{
    state.counters["triangles"] = double(triangles);
    state.counters["triangles/s"] =
        benchmark::Counter(double(triangles), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_OrganizedMesh_PCL(benchmark::State& state)
{
    const auto pc = to_organized(scan_of(kPoints));
    std::size_t triangles = 0;
    for (auto _ : state)
    {
        pcl::OrganizedFastMesh<pcl::PointXYZRGB> ofm;
        ofm.setInputCloud(pc);
        ofm.setTrianglePixelSize(1);
        // The closer diagonal of each cell, as colorsurf's grid path chooses.
        ofm.setTriangulationType(pcl::OrganizedFastMesh<pcl::PointXYZRGB>::TRIANGLE_ADAPTIVE_CUT);
        std::vector<pcl::Vertices> polygons;
        ofm.reconstruct(polygons);
        triangles = polygons.size();
        benchmark::DoNotOptimize(polygons.data());
    }
    report(state, triangles);
}
BENCHMARK(BM_OrganizedMesh_PCL)->Unit(benchmark::kMillisecond);

// state.range(0) = threads.
void BM_OrganizedMesh_colorsurf(benchmark::State& state)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                std::size_t(state.range(0)));
    const ScanCloud& cloud = scan_of(kPoints);
    std::size_t triangles = 0;
    for (auto _ : state)
    {
        const auto r = mesh::triangulate_scan(cloud, {.closure = mesh::Closure::Open});
        triangles = r.mesh.face_count();
        benchmark::DoNotOptimize(r.mesh.faces.data());
    }
    report(state, triangles);
}
BENCHMARK(BM_OrganizedMesh_colorsurf)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
