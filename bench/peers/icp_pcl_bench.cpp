// SPDX-License-Identifier: MIT
// PCL 1.13's IterativeClosestPointWithNormals (point-to-plane, linear least squares) on the input
// of bench/align_bench.cpp (bench/icp_case.h), coarse to fine over the same distances and voxels
// as ours (VoxelGrid, NormalEstimationOMP on 16 neighbours, ICP per level); the time includes the
// down sampling and the normals, as ours does.
#include "icp_case.h"

#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

namespace colorsurf::bench
{
namespace
{

using Point = pcl::PointXYZRGBNormal;
using Cloud = pcl::PointCloud<Point>;

Cloud::Ptr to_pcl(const ScanCloud& cloud)
{
    Cloud::Ptr out(new Cloud);
    out->reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        Point p;
        p.x = cloud.positions[i].x();
        p.y = cloud.positions[i].y();
        p.z = cloud.positions[i].z();
        p.r = cloud.colors[i].r;
        p.g = cloud.colors[i].g;
        p.b = cloud.colors[i].b;
        out->push_back(p);
    }
    return out;
}

Cloud::Ptr level_cloud(const Cloud::Ptr& full, double voxel, bool normals)
{
    Cloud::Ptr out(new Cloud);
    if (voxel > 0)
    {
        pcl::VoxelGrid<Point> grid;
        grid.setInputCloud(full);
        grid.setLeafSize(float(voxel), float(voxel), float(voxel));
        grid.filter(*out);
    }
    else
        *out = *full;
    if (normals)
    {
        pcl::NormalEstimationOMP<Point, Point> ne;
        ne.setInputCloud(out);
        ne.setKSearch(16);
        ne.compute(*out); // writes the normal fields of the same points
    }
    return out;
}

void BM_PclIcpWithNormals(benchmark::State& state)
{
    const IcpCase& c = icp_case();
    const Cloud::Ptr source = to_pcl(c.source), target = to_pcl(c.target);
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    double fitness = 0.0;
    for (auto _ : state)
    {
        m = Eigen::Matrix4f::Identity();
        for (std::size_t level = 0; level < c.distances.size(); ++level)
        {
            const Cloud::Ptr src = level_cloud(source, c.voxels[level], true);
            const Cloud::Ptr dst = level_cloud(target, c.voxels[level], true);
            pcl::IterativeClosestPointWithNormals<Point, Point> icp;
            icp.setInputSource(src);
            icp.setInputTarget(dst);
            icp.setMaxCorrespondenceDistance(c.distances[level]);
            icp.setMaximumIterations(40);
            icp.setTransformationEpsilon(1e-12);
            icp.setEuclideanFitnessEpsilon(1e-12);
            Cloud aligned;
            icp.align(aligned, m);
            m = icp.getFinalTransformation();
            fitness = icp.getFitnessScore(c.distances[level]);
        }
        benchmark::DoNotOptimize(m.data());
    }
    const IcpAccuracy a = icp_accuracy(m.cast<double>());
    state.counters["deg_err"] = a.degrees;
    state.counters["trans_err"] = a.translation;
    state.counters["true_rms"] = a.rms;
    state.counters["rms"] = std::sqrt(fitness);
}
BENCHMARK(BM_PclIcpWithNormals)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

} // namespace
} // namespace colorsurf::bench
