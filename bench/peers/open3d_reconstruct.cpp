// SPDX-License-Identifier: MIT
// Unorganized clouds (issue 31): colorsurf's reconstruct step (CGAL's advancing front) against
// Open3D 0.16's Poisson (depth 9, the 5 % lowest-density vertices removed, as Open3D's tutorial
// does) and ball pivoting (radii r and 2r, r = 3 x the mean nearest-neighbour distance), on the
// same cloud: a synthetic laser scan (known surface) with its points shuffled into one line and
// no normals. Open3D's two need normals: EstimateNormals(KNN 30), then
// OrientNormalsConsistentTangentPlane(20), its answer when nothing is known of the sensor, timed
// with them. Prints one JSON object per method: wall ms, faces, the mean and max distance from
// the result's surface to the true surface (synth::surface_distance at 200,000 area-spread
// samples), the input points' mean distance to the result (coverage: a hole shows here), the
// color error at the input points (mesh::compare_surfaces: RGB L2 0..255), non-manifold edges and
// boundary loops.
//
//   colorsurf_open3d_reconstruct [--object vase|sphere|box|flowerpot] [--lines N] [--points N]
//                                [--noise SIGMA]
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/pipeline/job.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/utility/Logging.h>
#include <random>
#include <string>
#include <string_view>
#include <sys/resource.h>

using namespace colorsurf;

namespace
{

// The process's CPU time (all threads): on a shared machine wall time says little.
double cpu_ms()
{
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double now_ms()
{
    return std::chrono::duration<double, std::milli>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

struct Measured
{
    double truth_mean = 0.0, truth_max = 0.0;
};

// The distance from area-spread samples of the mesh to the true surface.
Measured to_truth(const TriMesh& m, const synth::SynthParams& sp)
{
    std::vector<double> area(m.faces.size());
    for (std::size_t i = 0; i < m.faces.size(); ++i)
    {
        const Face& f = m.faces[i];
        const Vec3d a = m.positions[f[0]].cast<double>(), b = m.positions[f[1]].cast<double>(),
                    c = m.positions[f[2]].cast<double>();
        area[i] = 0.5 * (b - a).cross(c - a).norm();
    }
    std::partial_sum(area.begin(), area.end(), area.begin());
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Measured out;
    const int n = 200'000;
    for (int k = 0; k < n && !area.empty(); ++k)
    {
        const std::size_t i = std::size_t(
            std::lower_bound(area.begin(), area.end(), u(rng) * area.back()) - area.begin());
        const Face& f = m.faces[std::min(i, m.faces.size() - 1)];
        double s = u(rng), t = u(rng);
        if (s + t > 1.0)
        {
            s = 1.0 - s;
            t = 1.0 - t;
        }
        const Vec3d p = m.origin + (1.0 - s - t) * m.positions[f[0]].cast<double>() +
                        s * m.positions[f[1]].cast<double>() + t * m.positions[f[2]].cast<double>();
        const double d = synth::surface_distance(sp, p);
        out.truth_mean += d / n;
        out.truth_max = std::max(out.truth_max, d);
    }
    return out;
}

void print(std::string_view method, double ms, double cpu, const TriMesh& result,
           const TriMesh& input, const synth::SynthParams& sp, bool last)
{
    const Measured t = to_truth(result, sp);
    const mesh::CompareResult c = mesh::compare_surfaces(input, result, {.samples = 200'000});
    const mesh::MeshStats s = mesh::mesh_stats(result);
    std::printf("  {\"method\": \"%s\", \"ms\": %.0f, \"cpu_ms\": %.0f, \"faces\": %zu, "
                "\"truth_mean\": %.4f, "
                "\"truth_max\": %.4f, \"input_to_result_mean\": %.4f, \"input_to_result_max\": "
                "%.4f, \"color_error\": %.2f, \"non_manifold_edges\": %zu, \"boundary_loops\": "
                "%zu}%s\n",
                std::string(method).c_str(), ms, cpu, s.faces, t.truth_mean, t.truth_max,
                c.a_to_b.mean, c.a_to_b.max, c.color_error ? c.color_error->mean : -1.0,
                s.non_manifold_edges, s.boundary_loops, last ? "" : ",");
}

TriMesh from_open3d(const open3d::geometry::TriangleMesh& m)
{
    TriMesh out;
    for (const Eigen::Vector3d& v : m.vertices_)
        out.positions.push_back(v.cast<float>());
    for (const Eigen::Vector3d& c : m.vertex_colors_)
        out.colors.push_back({std::uint8_t(std::clamp(c.x() * 255.0 + 0.5, 0.0, 255.0)),
                              std::uint8_t(std::clamp(c.y() * 255.0 + 0.5, 0.0, 255.0)),
                              std::uint8_t(std::clamp(c.z() * 255.0 + 0.5, 0.0, 255.0))});
    for (const Eigen::Vector3i& f : m.triangles_)
        out.faces.push_back({std::uint32_t(f.x()), std::uint32_t(f.y()), std::uint32_t(f.z())});
    return out;
}

} // namespace

int main(int argc, char** argv)
{
    synth::SynthParams sp;
    sp.object = synth::SynthObject::Vase;
    sp.lines = 360;
    sp.points_per_line = 400;
    for (int i = 1; i + 1 < argc; i += 2)
    {
        const std::string_view key = argv[i];
        if (key == "--object")
            sp.object = synth::synth_object_from_string(argv[i + 1]);
        else if (key == "--lines")
            sp.lines = std::uint32_t(std::atoi(argv[i + 1]));
        else if (key == "--points")
            sp.points_per_line = std::uint32_t(std::atoi(argv[i + 1]));
        else if (key == "--noise")
            sp.noise = std::atof(argv[i + 1]);
        else
        {
            std::fprintf(stderr, "unknown option %s\n", argv[i]);
            return 2;
        }
    }
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
    const ScanCloud scan = synth::synthesize(sp).cloud;
    std::vector<std::uint32_t> order(scan.size());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937_64 rng(1);
    std::shuffle(order.begin(), order.end(), rng);
    ScanCloud cloud;
    for (const std::uint32_t i : order)
    {
        cloud.positions.push_back(scan.positions[i]);
        cloud.colors.push_back(scan.colors[i]);
    }
    cloud.line_offsets = {0, std::uint32_t(cloud.size())};
    const TriMesh input = to_tri_mesh(cloud, {});
    std::printf("{\"object\": \"%s\", \"points\": %zu, \"noise\": %g, \"results\": [\n",
                std::string(synth::to_string(sp.object)).c_str(), cloud.size(), sp.noise);

    {
        const pipeline::Step& step = *pipeline::find_step("reconstruct");
        pipeline::JobState state{cloud, {}, {}};
        const double t0 = now_ms(), c0 = cpu_ms();
        (void)pipeline::run_step(step, state, step.defaults());
        const double ms = now_ms() - t0, cpu = cpu_ms() - c0;
        print("colorsurf reconstruct (CGAL AFSR)", ms, cpu, to_tri_mesh(state.cloud, *state.faces),
              input, sp, false);
    }
    open3d::geometry::PointCloud o3d;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        o3d.points_.push_back(cloud.positions[i].cast<double>());
        o3d.colors_.push_back(
            Eigen::Vector3d(cloud.colors[i].r, cloud.colors[i].g, cloud.colors[i].b) / 255.0);
    }
    double t0 = now_ms(), c0 = cpu_ms();
    open3d::geometry::PointCloud with_normals = o3d;
    with_normals.EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(30));
    with_normals.OrientNormalsConsistentTangentPlane(20);
    const double normals_ms = now_ms() - t0, normals_cpu = cpu_ms() - c0;
    {
        t0 = now_ms();
        c0 = cpu_ms();
        auto [mesh, density] =
            open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(with_normals, 9);
        std::vector<double> sorted = density;
        const auto q = sorted.begin() + std::ptrdiff_t(double(sorted.size()) * 0.05);
        std::nth_element(sorted.begin(), q, sorted.end());
        std::vector<bool> low(density.size());
        for (std::size_t i = 0; i < density.size(); ++i)
            low[i] = density[i] < *q;
        mesh->RemoveVerticesByMask(low);
        const double ms = now_ms() - t0 + normals_ms, cpu = cpu_ms() - c0 + normals_cpu;
        print("Open3D Poisson depth 9 (+ normals)", ms, cpu, from_open3d(*mesh), input, sp, false);
    }
    {
        t0 = now_ms();
        c0 = cpu_ms();
        const std::vector<double> nn = with_normals.ComputeNearestNeighborDistance();
        const double r = 3.0 * std::accumulate(nn.begin(), nn.end(), 0.0) / double(nn.size());
        auto mesh = open3d::geometry::TriangleMesh::CreateFromPointCloudBallPivoting(with_normals,
                                                                                     {r, 2.0 * r});
        const double ms = now_ms() - t0 + normals_ms, cpu = cpu_ms() - c0 + normals_cpu;
        print("Open3D ball pivoting (+ normals)", ms, cpu, from_open3d(*mesh), input, sp, true);
    }
    std::printf("], \"open3d_normals_ms\": %.0f, \"open3d_normals_cpu_ms\": %.0f}\n", normals_ms,
                normals_cpu);
    return 0;
}
