// SPDX-License-Identifier: MIT
// Open3D 0.16's ICP on the input of bench/align_bench.cpp (bench/icp_case.h): point-to-plane
// (pipelines::registration::RegistrationICP) and colored (RegistrationColoredICP), each run coarse
// to fine over the same correspondence distances and voxels as ours (Open3D's multi-scale recipe:
// VoxelDownSample, EstimateNormals on 16 neighbours, ICP per level), the time including the down
// sampling and the normals, as ours does.
#include "icp_case.h"

#include <benchmark/benchmark.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/ColoredICP.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

namespace colorsurf::bench
{
namespace
{

open3d::geometry::PointCloud to_open3d(const ScanCloud& cloud)
{
    open3d::geometry::PointCloud pcd;
    pcd.points_.reserve(cloud.size());
    pcd.colors_.reserve(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        pcd.points_.push_back(cloud.world(i));
        const Rgb8 c = cloud.colors[i];
        pcd.colors_.emplace_back(c.r / 255.0, c.g / 255.0, c.b / 255.0);
    }
    return pcd;
}

void BM_Open3dIcp(benchmark::State& state, bool colored)
{
    namespace reg = open3d::pipelines::registration;
    const IcpCase& c = icp_case();
    const open3d::geometry::PointCloud source = to_open3d(c.source), target = to_open3d(c.target);
    Mat4d m = Mat4d::Identity();
    reg::RegistrationResult last;
    for (auto _ : state)
    {
        m = Mat4d::Identity();
        for (std::size_t level = 0; level < c.distances.size(); ++level)
        {
            const double voxel = c.voxels[level];
            auto src = voxel > 0 ? source.VoxelDownSample(voxel)
                                 : std::make_shared<open3d::geometry::PointCloud>(source);
            auto dst = voxel > 0 ? target.VoxelDownSample(voxel)
                                 : std::make_shared<open3d::geometry::PointCloud>(target);
            dst->EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(16));
            const reg::ICPConvergenceCriteria criteria(1e-7, 1e-7, 40);
            if (colored)
            {
                src->EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(16));
                last = reg::RegistrationColoredICP(*src, *dst, c.distances[level], m,
                                                   reg::TransformationEstimationForColoredICP(),
                                                   criteria);
            }
            else
                last = reg::RegistrationICP(*src, *dst, c.distances[level], m,
                                            reg::TransformationEstimationPointToPlane(), criteria);
            m = last.transformation_;
        }
        benchmark::DoNotOptimize(m.data());
    }
    const IcpAccuracy a = icp_accuracy(m);
    state.counters["deg_err"] = a.degrees;
    state.counters["trans_err"] = a.translation;
    state.counters["true_rms"] = a.rms;
    state.counters["rms"] = last.inlier_rmse_;
    state.counters["overlap"] = last.fitness_;
}
BENCHMARK_CAPTURE(BM_Open3dIcp, plane, false)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_Open3dIcp, colored, true)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

} // namespace
} // namespace colorsurf::bench
