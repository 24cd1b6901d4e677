// SPDX-License-Identifier: MIT
// RANSAC planes side by side (issue 31): colorsurf's find_shapes against Open3D's
// PointCloud::SegmentPlane (COLORSURF_PEER_OPEN3D) or PCL's SACSegmentation + ExtractIndices
// (COLORSURF_PEER_PCL), on the same synthetic depth frames, each finding planes one after the
// other and removing each one's inliers. Time (the best of the runs) and accuracy against the
// frame's known scene: the floor y = 1.1 and the table top y = 0.35 (angle and offset errors,
// inlier precision and recall against the points whose nearest surface is that plane).
//   colorsurf_ransac_open3d [WIDTH HEIGHT [RUNS [THRESHOLD [COUNT]]]]
// Also writes frame_WxH.xyz and frame_WxH_truth.txt (0 other, 1 floor, 2 table) for the
// CloudCompare run of docs/PERFORMANCE.md.
#include "colorsurf/scan/shapes.h"
#include "colorsurf/synth/depth_frame.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#ifdef COLORSURF_PEER_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/utility/Random.h>
#endif
#ifdef COLORSURF_PEER_PCL
#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#endif

namespace
{

using namespace colorsurf;

struct Plane
{
    Vec3d n;
    double d;
    std::vector<std::uint32_t> inliers; // input indices
};

using Method = std::function<std::vector<Plane>(const ScanCloud&)>;

struct TruthPlane
{
    const char* name;
    double y;
    std::vector<std::uint8_t> member;
};

double seconds_since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void evaluate(const char* method, const std::vector<Plane>& planes, double best_s,
              const std::vector<TruthPlane>& truth)
{
    std::printf("%-34s %8.1f ms  planes %zu\n", method, best_s * 1e3, planes.size());
    for (const TruthPlane& t : truth)
    {
        // The found plane nearest the true one (y = t.y facing the camera: n = (0, -1, 0)).
        const Plane* best = nullptr;
        double best_gap = 1e30;
        for (const Plane& p : planes)
        {
            Vec3d n = p.n;
            double d = p.d;
            if (n.y() > 0)
            {
                n = -n;
                d = -d;
            }
            const double angle = std::acos(std::min(1.0, -n.y())) * 180.0 / std::numbers::pi;
            const double gap = std::abs(d - t.y) + angle * 0.01;
            if (angle < 10.0 && std::abs(d - t.y) < 0.1 && gap < best_gap)
            {
                best_gap = gap;
                best = &p;
            }
        }
        if (!best)
        {
            std::printf("    %-6s not found\n", t.name);
            continue;
        }
        Vec3d n = best->n;
        double d = best->d;
        if (n.y() > 0)
        {
            n = -n;
            d = -d;
        }
        std::size_t tp = 0, real = 0;
        for (const std::uint32_t i : best->inliers)
            tp += t.member[i];
        for (const std::uint8_t m : t.member)
            real += m;
        std::printf("    %-6s angle %.3f deg  offset %.2f mm  inliers %zu  precision %.4f  "
                    "recall %.4f\n",
                    t.name, std::acos(std::min(1.0, -n.y())) * 180.0 / std::numbers::pi,
                    std::abs(d - t.y) * 1e3, best->inliers.size(),
                    best->inliers.empty() ? 0.0 : double(tp) / double(best->inliers.size()),
                    real ? double(tp) / double(real) : 0.0);
    }
}

void run(const char* name, const Method& method, const ScanCloud& cloud, int runs,
         const std::vector<TruthPlane>& truth)
{
    double best = 1e30;
    std::vector<Plane> planes;
    for (int r = 0; r < runs; ++r)
    {
        const auto t0 = std::chrono::steady_clock::now();
        planes = method(cloud);
        best = std::min(best, seconds_since(t0));
    }
    evaluate(name, planes, best, truth);
}

Method colorsurf_method(double threshold, std::uint32_t count)
{
    return [=](const ScanCloud& cloud)
    {
        scan::ShapeParams p;
        p.count = count;
        p.threshold = threshold;
        const scan::ShapeResult r = scan::find_shapes(cloud, p);
        std::vector<Plane> out(r.shapes.size());
        for (std::size_t k = 0; k < r.shapes.size(); ++k)
        {
            out[k].n = r.shapes[k].normal;
            out[k].d = r.shapes[k].d;
        }
        for (std::size_t i = 0; i < cloud.size(); ++i)
            if (r.label[i] != scan::ShapeResult::kNoShape)
                out[r.label[i]].inliers.push_back(std::uint32_t(i));
        return out;
    };
}

#ifdef COLORSURF_PEER_OPEN3D
Method open3d_method(double threshold, std::uint32_t count, int iterations)
{
    return [=](const ScanCloud& cloud)
    {
        open3d::utility::random::Seed(1);
        auto pcd = std::make_shared<open3d::geometry::PointCloud>();
        pcd->points_.reserve(cloud.size());
        for (const Vec3f& p : cloud.positions)
            pcd->points_.push_back(p.cast<double>());
        std::vector<std::uint32_t> index(cloud.size()); // current point -> input point
        for (std::size_t i = 0; i < index.size(); ++i)
            index[i] = std::uint32_t(i);
        std::vector<Plane> out;
        for (std::uint32_t k = 0; k < count && pcd->points_.size() >= 3; ++k)
        {
            const auto [model, inliers] = pcd->SegmentPlane(threshold, 3, iterations);
            Plane p;
            const double len = model.head<3>().norm();
            p.n = model.head<3>() / len;
            p.d = model[3] / len;
            for (const std::size_t i : inliers)
                p.inliers.push_back(index[i]);
            out.push_back(std::move(p));
            std::vector<std::uint8_t> in(pcd->points_.size(), 0);
            for (const std::size_t i : inliers)
                in[i] = 1;
            std::vector<std::uint32_t> rest;
            for (std::size_t i = 0; i < in.size(); ++i)
                if (!in[i])
                    rest.push_back(index[i]);
            pcd = pcd->SelectByIndex(inliers, true);
            index.swap(rest);
        }
        return out;
    };
}
#endif

#ifdef COLORSURF_PEER_PCL
Method pcl_method(double threshold, std::uint32_t count, int iterations)
{
    return [=](const ScanCloud& cloud)
    {
        pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
        pc->resize(cloud.size());
        for (std::size_t i = 0; i < cloud.size(); ++i)
            (*pc)[i] = pcl::PointXYZ(cloud.positions[i].x(), cloud.positions[i].y(),
                                     cloud.positions[i].z());
        std::vector<std::uint32_t> index(cloud.size());
        for (std::size_t i = 0; i < index.size(); ++i)
            index[i] = std::uint32_t(i);
        std::vector<Plane> out;
        pcl::SACSegmentation<pcl::PointXYZ> seg;
        seg.setOptimizeCoefficients(true);
        seg.setModelType(pcl::SACMODEL_PLANE);
        seg.setMethodType(pcl::SAC_RANSAC);
        seg.setDistanceThreshold(threshold);
        seg.setMaxIterations(iterations);
        for (std::uint32_t k = 0; k < count && pc->size() >= 3; ++k)
        {
            pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
            pcl::ModelCoefficients coeffs;
            seg.setInputCloud(pc);
            seg.segment(*inliers, coeffs);
            if (inliers->indices.empty())
                break;
            Plane p;
            const Vec3d n(coeffs.values[0], coeffs.values[1], coeffs.values[2]);
            p.n = n.normalized();
            p.d = coeffs.values[3] / n.norm();
            std::vector<std::uint8_t> in(pc->size(), 0);
            for (const int i : inliers->indices)
            {
                p.inliers.push_back(index[std::size_t(i)]);
                in[std::size_t(i)] = 1;
            }
            out.push_back(std::move(p));
            std::vector<std::uint32_t> rest;
            for (std::size_t i = 0; i < in.size(); ++i)
                if (!in[i])
                    rest.push_back(index[i]);
            index.swap(rest);
            pcl::ExtractIndices<pcl::PointXYZ> extract;
            extract.setInputCloud(pc);
            extract.setIndices(inliers);
            extract.setNegative(true);
            pcl::PointCloud<pcl::PointXYZ>::Ptr next(new pcl::PointCloud<pcl::PointXYZ>);
            extract.filter(*next);
            pc = next;
        }
        return out;
    };
}
#endif

} // namespace

int main(int argc, char** argv)
{
    synth::DepthFrameParams frame;
    if (argc > 2)
    {
        frame.width = std::uint32_t(std::atoi(argv[1]));
        frame.height = std::uint32_t(std::atoi(argv[2]));
    }
    const int runs = argc > 3 ? std::atoi(argv[3]) : 5;
    const double threshold = argc > 4 ? std::atof(argv[4]) : 0.02;
    const std::uint32_t count = argc > 5 ? std::uint32_t(std::atoi(argv[5])) : 4;
    const int iterations = 1000;
    const ScanCloud cloud = synth::synthesize_depth_frame(frame).cloud;
    std::vector<TruthPlane> truth{{"floor", 1.1, {}}, {"table", 0.35, {}}};
    for (TruthPlane& t : truth)
    {
        t.member.assign(cloud.size(), 0);
        for (std::size_t i = 0; i < cloud.size(); ++i)
        {
            const Vec3d p = cloud.world(i);
            const bool on_table = p.x() > -0.7 && p.x() < 0.6 && p.z() > 0.8 && p.z() < 1.6;
            t.member[i] =
                std::abs(p.y() - t.y) <= synth::depth_frame_surface_distance(frame, p) + 1e-9 &&
                (t.y > 1.0 || on_table);
        }
    }
    const std::string stem =
        "frame_" + std::to_string(frame.width) + "x" + std::to_string(frame.height);
    {
        std::ofstream xyz(stem + ".xyz"), labels(stem + "_truth.txt");
        char line[96];
        for (std::size_t i = 0; i < cloud.size(); ++i)
        {
            std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", cloud.positions[i].x(),
                          cloud.positions[i].y(), cloud.positions[i].z());
            xyz << line;
            labels << (truth[0].member[i] ? 1 : truth[1].member[i] ? 2 : 0) << '\n';
        }
    }
    std::printf("depth frame %ux%u: %zu points; %u planes one after the other; fixed threshold "
                "%.3f m; best of %d runs\n",
                frame.width, frame.height, cloud.size(), count, threshold, runs);
    run("colorsurf (derived threshold)", colorsurf_method(0.0, count), cloud, runs, truth);
    run("colorsurf (fixed threshold)", colorsurf_method(threshold, count), cloud, runs, truth);
#ifdef COLORSURF_PEER_OPEN3D
    run("Open3D SegmentPlane (1000 it.)", open3d_method(threshold, count, iterations), cloud, runs,
        truth);
#endif
#ifdef COLORSURF_PEER_PCL
    run("PCL SACSegmentation (1000 it.)", pcl_method(threshold, count, iterations), cloud, runs,
        truth);
#endif
    return 0;
}
