// SPDX-License-Identifier: MIT
// colorsurf register SRC DST OUT as a user runs it: the moved scan lies on the target's surface,
// the matrix file holds the motion, both or neither are written.
#include "align/icp_scenes.h"
#include "colorsurf/align/icp.h"
#include "colorsurf/io/io.h"
#include "run_cli.h"
#include "support/test_util.h"

#include <filesystem>
#include <fstream>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;

Mat4d read_matrix(const std::filesystem::path& path)
{
    std::ifstream in(path);
    Mat4d m;
    for (int i = 0; i < 16; ++i)
        if (!(in >> m(i / 4, i % 4)))
            ADD_FAILURE() << path << " holds fewer than 16 numbers";
    return m;
}

/// "tx ty tz qx qy qz qw" with every digit.
std::string fmt_pose(const Vec3d& t, const Eigen::Quaterniond& q)
{
    std::ostringstream out;
    out.precision(17);
    out << t.x() << ' ' << t.y() << ' ' << t.z() << ' ' << q.x() << ' ' << q.y() << ' ' << q.z()
        << ' ' << q.w() << '\n';
    return out.str();
}

/// Distance of a point of the scene of icp_scenes.h (the box, the vase 1.2 sizes along x) to
/// its true surfaces.
double scene_distance(const Vec3d& p)
{
    synth::SynthParams box{.object = synth::SynthObject::Box, .size = test::kSize};
    synth::SynthParams vase = box;
    vase.object = synth::SynthObject::Vase;
    return std::min(synth::surface_distance(box, p),
                    synth::surface_distance(vase, p - Vec3d(1.2 * test::kSize, 0, 0)));
}

TEST(CliRegister, MovesTheSourceOntoTheTargetAndWritesTheMatrix)
{
    test::TempDir dir;
    const Mat4d truth =
        test::motion(10.0, Vec3d(1, 2, 3), 0.05 * test::kSize * Vec3d(1, -1, 0.5).normalized());
    const test::ScanPair c = test::partial_scans(test::Scene::BoxAndVase, 120, 360, 0, 240, truth);
    io::write_scan(c.source, dir / "src.ply");
    io::write_scan(c.target, dir / "dst.ply");
    const test::CliRun r = test::run_cli("register " + test::quoted(dir / "src.ply") + " " +
                                             test::quoted(dir / "dst.ply") + " " +
                                             test::quoted(dir / "out.ply") + " --json",
                                         dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* key : {"input_points", "output_points", "input_faces", "output_faces", "ms",
                            "params", "rms", "overlap", "iterations", "converged", "matrix"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j["converged"].get<bool>());
    EXPECT_NEAR(j["overlap"].get<double>(), 0.5, 0.1);
    EXPECT_EQ(j["input_points"].get<std::size_t>(), c.source.size());

    // The matrix file beside OUT and the JSON hold the motion.
    const Mat4d m = read_matrix(dir / "out_matrix.txt");
    const align::PoseError e = align::pose_error(m, truth);
    EXPECT_LE(e.degrees, 0.01);
    EXPECT_LE(e.translation, 1e-4 * test::kSize);
    for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col)
            EXPECT_NEAR(j["matrix"][row][col].get<double>(), m(row, col), 1e-9);

    // The written scan lies on the true surfaces within the noise (0.02), every channel and
    // line kept.
    const ScanCloud out = io::read_scan(dir / "out.ply");
    ASSERT_EQ(out.size(), c.source.size());
    EXPECT_EQ(out.line_count(), c.source.line_count());
    EXPECT_EQ(out.colors, c.source.colors);
    double squares = 0.0;
    for (std::size_t i = 0; i < out.size(); i += 7)
        squares += std::pow(scene_distance(out.world(i)), 2);
    EXPECT_LT(std::sqrt(squares / double((out.size() + 6) / 7)), 0.03);

    // --init and --matrix: from the found pose it stays there.
    const test::CliRun again = test::run_cli(
        "register " + test::quoted(dir / "src.ply") + " " + test::quoted(dir / "dst.ply") + " " +
            test::quoted(dir / "again.ply") + " --init " + test::quoted(dir / "out_matrix.txt") +
            " --matrix " + test::quoted(dir / "m2.txt") + " -q",
        dir);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_LE(align::pose_error(read_matrix(dir / "m2.txt"), m).degrees, 0.002);

    // A Stanford-style pose (tx ty tz qx qy qz qw) of the truth as --init: the scans are placed
    // already and stay within the noise of each other.
    const Eigen::Quaterniond rotation(Eigen::Matrix3d(truth.topLeftCorner<3, 3>()));
    const Vec3d t = truth.topRightCorner<3, 1>();
    test::write_file(dir / "pose.txt", fmt_pose(t, rotation));
    const test::CliRun stanford =
        test::run_cli("register " + test::quoted(dir / "src.ply") + " " +
                          test::quoted(dir / "dst.ply") + " " + test::quoted(dir / "placed.ply") +
                          " --init " + test::quoted(dir / "pose.txt") + " --json",
                      dir);
    ASSERT_EQ(stanford.exit_code, 0) << stanford.err;
    const auto js = nlohmann::json::parse(stanford.out);
    EXPECT_LT(js["rms"].get<double>(), 3 * 0.02);
    const align::PoseError es = align::pose_error(read_matrix(dir / "placed_matrix.txt"), truth);
    EXPECT_LE(es.degrees, 0.01);
    EXPECT_LE(es.translation, 1e-4 * test::kSize);
}

TEST(CliRegister, TooLittleOverlapWritesNothing)
{
    test::TempDir dir;
    const test::ScanPair c =
        test::partial_scans(test::Scene::BoxAndVase, 120, 360, 0, 240, Mat4d::Identity());
    io::write_scan(c.source, dir / "src.ply");
    io::write_scan(c.target, dir / "dst.ply");
    const test::CliRun r = test::run_cli("register " + test::quoted(dir / "src.ply") + " " +
                                             test::quoted(dir / "dst.ply") + " " +
                                             test::quoted(dir / "out.ply") + " --min-overlap 0.9",
                                         dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_THAT(r.err, HasSubstr("overlap too little"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out.ply"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out_matrix.txt"));
    // A value out of its limits is a usage error naming the flag.
    const test::CliRun u = test::run_cli("register " + test::quoted(dir / "src.ply") + " " +
                                             test::quoted(dir / "dst.ply") + " " +
                                             test::quoted(dir / "out.ply") + " --levels 0",
                                         dir);
    EXPECT_EQ(u.exit_code, 1);
    EXPECT_THAT(u.err, HasSubstr("--levels"));
}

} // namespace
} // namespace colorsurf
