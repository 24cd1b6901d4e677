// SPDX-License-Identifier: MIT
// The job of `colorsurf process` as the chain of Open3D 0.16 calls a user of Open3D would write
// (issue 30): read the colored cloud, statistical outlier removal (20 neighbours, 2 sigma),
// voxel downsample, normals, Poisson (depth 9, the 5 % lowest-density vertices removed as
// Open3D's tutorial does) or ball pivoting, Taubin (10 iterations), quadric decimation to the
// given face count (then its unreferenced vertices removed), write a PLY with colors. Prints one
// JSON object: wall ms per step and in all.
//
//   colorsurf_open3d_chain IN.ply OUT.ply --faces N [--voxel V] [--surface poisson|ball-pivoting]
//                          [--orient camera|away|tangent|none] [--camera X,Y,Z] [--depth D]
//                          [--taubin-scope all|vertex]
//
// --voxel: default the median nearest-neighbour distance of the filtered cloud
// (ComputeNearestNeighborDistance, timed as its own step), the finest voxel that still merges
// duplicates and the denser direction of a scan grid, so the downsample keeps the scan's detail.
// --orient camera (default): OrientNormalsTowardsCameraLocation(--camera, default the origin: a
// depth frame's sensor); away: the same towards --camera (default the bounding box's center),
// then every normal reversed, for a turntable scan (its scanner circles the object, which no
// single camera location describes, but every ray comes from outside); tangent:
// OrientNormalsConsistentTangentPlane(20), Open3D's answer when nothing is known of the sensor.
// --taubin-scope all (default, Open3D's own default): FilterSmoothTaubin smooths the vertex colors
// and normals with the positions; vertex: the positions only.
// Only Open3D's API runs the algorithms; this file times them and picks their parameters.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <open3d/geometry/BoundingVolume.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/io/PointCloudIO.h>
#include <open3d/io/TriangleMeshIO.h>
#include <open3d/utility/Logging.h>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace
{

using Clock = std::chrono::steady_clock;

struct Step
{
    std::string name;
    double ms;
    std::size_t points; // vertices for a mesh
    std::size_t faces;
};

struct Options
{
    std::string in;
    std::string out;
    long faces = -1;
    double voxel = 0.0;
    std::string surface = "poisson";
    std::string orient = "camera";
    Eigen::Vector3d camera = Eigen::Vector3d::Zero();
    bool camera_given = false;
    int depth = 9;
    std::string taubin_scope = "all";
};

[[noreturn]] void usage(const std::string& why)
{
    std::fprintf(stderr,
                 "%s\nusage: colorsurf_open3d_chain IN.ply OUT.ply --faces N [--voxel V] "
                 "[--surface poisson|ball-pivoting] [--orient camera|away|tangent|none] "
                 "[--camera X,Y,Z] [--depth D] [--taubin-scope all|vertex]\n",
                 why.c_str());
    std::exit(2);
}

Options parse(int argc, char** argv)
{
    Options o;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i)
    {
        const std::string_view a = argv[i];
        const auto value = [&]() -> std::string
        {
            if (i + 1 >= argc)
                usage(std::string(a) + " needs a value");
            return argv[++i];
        };
        if (a == "--faces")
            o.faces = std::stol(value());
        else if (a == "--voxel")
            o.voxel = std::stod(value());
        else if (a == "--surface")
            o.surface = value();
        else if (a == "--orient")
            o.orient = value();
        else if (a == "--taubin-scope")
            o.taubin_scope = value();
        else if (a == "--depth")
            o.depth = std::stoi(value());
        else if (a == "--camera")
        {
            std::string v = value();
            std::replace(v.begin(), v.end(), ',', ' ');
            std::istringstream s(v);
            if (!(s >> o.camera.x() >> o.camera.y() >> o.camera.z()))
                usage("--camera takes X,Y,Z");
            o.camera_given = true;
        }
        else if (a.starts_with("--"))
            usage("unknown option " + std::string(a));
        else
            positional.emplace_back(a);
    }
    if (positional.size() != 2 || o.faces <= 0)
        usage("IN, OUT and --faces N > 0 are required");
    if (o.surface != "poisson" && o.surface != "ball-pivoting")
        usage("--surface is poisson or ball-pivoting");
    if (o.orient != "camera" && o.orient != "away" && o.orient != "tangent" && o.orient != "none")
        usage("--orient is camera, away, tangent or none");
    if (o.taubin_scope != "all" && o.taubin_scope != "vertex")
        usage("--taubin-scope is all or vertex");
    o.in = positional[0];
    o.out = positional[1];
    return o;
}

double median(std::vector<double> v)
{
    const auto mid = v.begin() + std::ptrdiff_t(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

double mean(const std::vector<double>& v)
{
    double sum = 0.0;
    for (const double x : v)
        sum += x;
    return v.empty() ? 0.0 : sum / double(v.size());
}

} // namespace

int main(int argc, char** argv)
{
    const Options o = parse(argc, argv);
    open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);
    std::vector<Step> steps;
    auto last = Clock::now();
    const auto start = last;
    const auto lap = [&](std::string name, std::size_t points, std::size_t faces)
    {
        const auto now = Clock::now();
        steps.push_back({std::move(name),
                         std::chrono::duration<double, std::milli>(now - last).count(), points,
                         faces});
        last = now;
    };

    auto cloud = std::make_shared<open3d::geometry::PointCloud>();
    open3d::io::ReadPointCloudOption read_option;
    read_option.print_progress = false;
    if (!open3d::io::ReadPointCloud(o.in, *cloud, read_option) || cloud->IsEmpty())
    {
        std::fprintf(stderr, "Open3D could not read %s\n", o.in.c_str());
        return 1;
    }
    const std::size_t input_points = cloud->points_.size();
    const bool input_colors = cloud->HasColors();
    lap("read", input_points, 0);

    cloud = std::get<0>(cloud->RemoveStatisticalOutliers(20, 2.0));
    lap("statistical outliers", cloud->points_.size(), 0);

    double voxel = o.voxel;
    if (voxel <= 0.0)
    {
        voxel = median(cloud->ComputeNearestNeighborDistance());
        lap("spacing (median NN distance)", cloud->points_.size(), 0);
    }
    cloud = cloud->VoxelDownSample(voxel);
    lap("voxel downsample", cloud->points_.size(), 0);

    cloud->EstimateNormals(open3d::geometry::KDTreeSearchParamKNN(30));
    if (o.orient == "camera")
        cloud->OrientNormalsTowardsCameraLocation(o.camera);
    else if (o.orient == "away")
    {
        const Eigen::Vector3d center =
            o.camera_given ? o.camera : cloud->GetAxisAlignedBoundingBox().GetCenter();
        cloud->OrientNormalsTowardsCameraLocation(center);
        for (Eigen::Vector3d& n : cloud->normals_)
            n = -n;
    }
    else if (o.orient == "tangent")
        cloud->OrientNormalsConsistentTangentPlane(20);
    lap("normals", cloud->points_.size(), 0);

    std::shared_ptr<open3d::geometry::TriangleMesh> mesh;
    std::vector<double> radii;
    if (o.surface == "poisson")
    {
        std::vector<double> density;
        std::tie(mesh, density) = open3d::geometry::TriangleMesh::CreateFromPointCloudPoisson(
            *cloud, std::size_t(o.depth));
        lap("poisson", mesh->vertices_.size(), mesh->triangles_.size());
        // As Open3D's tutorial: drop the vertices whose density is below the 5 % quantile.
        std::vector<double> sorted = density;
        const auto q = sorted.begin() + std::ptrdiff_t(double(sorted.size()) * 0.05);
        std::nth_element(sorted.begin(), q, sorted.end());
        std::vector<bool> low(density.size());
        for (std::size_t i = 0; i < density.size(); ++i)
            low[i] = density[i] < *q;
        mesh->RemoveVerticesByMask(low);
        lap("remove low density", mesh->vertices_.size(), mesh->triangles_.size());
    }
    else
    {
        // The common recipe: r = 3 x the mean nearest-neighbour distance, radii {r, 2r}.
        const double r = 3.0 * mean(cloud->ComputeNearestNeighborDistance());
        radii = {r, 2.0 * r};
        mesh = open3d::geometry::TriangleMesh::CreateFromPointCloudBallPivoting(*cloud, radii);
        lap("ball pivoting", mesh->vertices_.size(), mesh->triangles_.size());
    }
    const std::size_t surface_faces = mesh->triangles_.size();
    cloud.reset();

    using Scope = open3d::geometry::MeshBase::FilterScope;
    mesh = mesh->FilterSmoothTaubin(10, 0.5, -0.53,
                                    o.taubin_scope == "all" ? Scope::All : Scope::Vertex);
    lap("taubin", mesh->vertices_.size(), mesh->triangles_.size());

    mesh =
        mesh->SimplifyQuadricDecimation(int(o.faces), std::numeric_limits<double>::infinity(), 1.0);
    lap("quadric decimation", mesh->vertices_.size(), mesh->triangles_.size());

    // The decimation leaves its collapsed vertices in place as NaN, used by no face: a file
    // with them is no valid mesh for most readers (ours refuses non-finite coordinates).
    mesh->RemoveUnreferencedVertices();
    lap("remove unreferenced vertices", mesh->vertices_.size(), mesh->triangles_.size());

    mesh->ComputeVertexNormals();
    if (!open3d::io::WriteTriangleMesh(o.out, *mesh, false, false, true, true, false, false))
    {
        std::fprintf(stderr, "Open3D could not write %s\n", o.out.c_str());
        return 1;
    }
    lap("write ply", mesh->vertices_.size(), mesh->triangles_.size());

    const double total = std::chrono::duration<double, std::milli>(last - start).count();
    std::printf("{\n  \"input\": \"%s\",\n  \"input_points\": %zu,\n  \"input_colors\": %s,\n",
                o.in.c_str(), input_points, input_colors ? "true" : "false");
    std::printf("  \"surface\": \"%s\",\n  \"orient\": \"%s\",\n  \"taubin_scope\": \"%s\",\n",
                o.surface.c_str(), o.orient.c_str(), o.taubin_scope.c_str());
    std::printf("  \"voxel\": %.9g,\n", voxel);
    if (!radii.empty())
        std::printf("  \"radii\": [%.9g, %.9g],\n", radii[0], radii[1]);
    std::printf("  \"surface_faces\": %zu,\n  \"target_faces\": %ld,\n", surface_faces, o.faces);
    std::printf("  \"output_points\": %zu,\n  \"output_faces\": %zu,\n  \"output_colors\": %s,\n",
                mesh->vertices_.size(), mesh->triangles_.size(),
                mesh->HasVertexColors() ? "true" : "false");
    std::printf("  \"steps\": [\n");
    for (std::size_t i = 0; i < steps.size(); ++i)
        std::printf("    {\"name\": \"%s\", \"ms\": %.3f, \"points\": %zu, \"faces\": %zu}%s\n",
                    steps[i].name.c_str(), steps[i].ms, steps[i].points, steps[i].faces,
                    i + 1 < steps.size() ? "," : "");
    std::printf("  ],\n  \"ms\": %.3f\n}\n", total);
    return 0;
}
