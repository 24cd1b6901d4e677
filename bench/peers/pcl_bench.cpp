// SPDX-License-Identifier: MIT
// colorsurf vs PCL on the same 1M-point cloud with the same parameters: statistical outlier
// removal and voxel-grid downsampling (issue 3: colorsurf must be faster).
#include "bench_data.h"
#include "filters.h"

#include <algorithm>
#include <benchmark/benchmark.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace colorsurf::bench
{
namespace
{

pcl::PointCloud<pcl::PointXYZRGB>::Ptr to_pcl(const ScanCloud& cloud)
{
    auto pc = pcl::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
    pc->reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        pcl::PointXYZRGB p;
        p.x = cloud.positions[i].x();
        p.y = cloud.positions[i].y();
        p.z = cloud.positions[i].z();
        p.r = cloud.colors[i].r;
        p.g = cloud.colors[i].g;
        p.b = cloud.colors[i].b;
        pc->push_back(p);
    }
    return pc;
}

void BM_StatisticalOutliers_PCL(benchmark::State& state)
{
    const auto pc = to_pcl(scan_of(kFilterPoints));
    std::size_t kept = 0;
    for (auto _ : state)
    {
        pcl::PointCloud<pcl::PointXYZRGB> out;
        pcl::StatisticalOutlierRemoval<pcl::PointXYZRGB> sor;
        sor.setInputCloud(pc);
        sor.setMeanK(kK);
        sor.setStddevMulThresh(kStd);
        sor.filter(out);
        kept = out.size();
    }
    report_filter(state, kept, pc->size());
}

void BM_VoxelDownsample_PCL(benchmark::State& state)
{
    const auto pc = to_pcl(scan_of(kFilterPoints));
    std::size_t kept = 0;
    for (auto _ : state)
    {
        pcl::PointCloud<pcl::PointXYZRGB> out;
        pcl::VoxelGrid<pcl::PointXYZRGB> grid;
        grid.setInputCloud(pc);
        grid.setLeafSize(float(kVoxel), float(kVoxel), float(kVoxel));
        grid.filter(out);
        kept = out.size();
    }
    report_filter(state, kept, pc->size());
}

BENCHMARK(BM_StatisticalOutliers_PCL)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StatisticalOutliers_colorsurf)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample_PCL)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VoxelDownsample_colorsurf)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
