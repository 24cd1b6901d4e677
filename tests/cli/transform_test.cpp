// SPDX-License-Identifier: MIT
// colorsurf transform and merge as a user types them: the points land where the matrix, the
// pose file or the .conf says, every line and channel kept, bad poses refused by name.
#include "colorsurf/core/transform.h"
#include "colorsurf/io/io.h"
#include "colorsurf/io/pose.h"
#include "run_cli.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace colorsurf::test
{
namespace
{

using testing::HasSubstr;

Mat4d motion()
{
    return pose_matrix(Vec3d(12.0, -4.5, 30.25),
                       Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Vec3d(1, -2, 0.5).normalized())));
}

std::string matrix_flag(const Mat4d& m)
{
    std::string out;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
        {
            char buffer[40];
            std::snprintf(buffer, sizeof buffer, "%s%.17g", out.empty() ? "" : ",", m(r, c));
            out += buffer;
        }
    return out;
}

class TransformCli : public testing::Test
{
protected:
    void SetUp() override
    {
        const CliRun r = run_cli(
            "synth --object sphere --lines 40 --points-per-line 60 " + quoted(dir / "a.ply"), dir);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        input = io::read(dir / "a.ply").points;
    }
    TempDir dir;
    ScanCloud input;
};

TEST_F(TransformCli, MovesEveryPointByTheMatrixAndKeepsTheLines)
{
    const Mat4d m = motion();
    const CliRun r = run_cli("transform " + quoted(dir / "a.ply") + " " + quoted(dir / "b.ply") +
                                 " --json --matrix " + matrix_flag(m),
                             dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j.at("rigid").get<bool>());
    EXPECT_EQ(j.at("output_points"), input.size());
    const ScanCloud moved = io::read(dir / "b.ply").points;
    ASSERT_EQ(moved.size(), input.size());
    EXPECT_EQ(moved.line_offsets, input.line_offsets);
    EXPECT_EQ(moved.colors, input.colors);
    for (std::size_t i = 0; i < input.size(); ++i)
        ASSERT_LT((moved.world(i) - (m * input.world(i).homogeneous()).head<3>()).norm(), 1e-4)
            << i;
}

TEST_F(TransformCli, APoseFileATranslationAndQuaternionAndAConfAgree)
{
    const Mat4d m = motion();
    write_file(dir / "m.txt", io::pose_to_text(m));
    const Eigen::Quaterniond q(Eigen::Matrix3d(m.topLeftCorner<3, 3>()));
    char conf[512];
    std::snprintf(conf, sizeof conf,
                  "camera 0 0 0 0 0 0 1\nbmesh other.ply 0 0 0 0 0 0 1\n"
                  "bmesh a.ply %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                  m(0, 3), m(1, 3), m(2, 3), q.x(), q.y(), q.z(), q.w());
    write_file(dir / "scans.conf", conf);
    char tq[256];
    std::snprintf(tq, sizeof tq,
                  " --translation %.17g,%.17g,%.17g --quaternion %.17g,%.17g,%.17g,%.17g", m(0, 3),
                  m(1, 3), m(2, 3), q.w(), q.x(), q.y(), q.z());
    const std::string a = quoted(dir / "a.ply");
    for (const std::string& how : {" --pose " + quoted(dir / "m.txt"),
                                   " --pose " + quoted(dir / "scans.conf"), std::string(tq)})
    {
        const CliRun r = run_cli("transform " + a + " " + quoted(dir / "c.ply") + how, dir);
        ASSERT_EQ(r.exit_code, 0) << how << ": " << r.err;
        const ScanCloud moved = io::read(dir / "c.ply").points;
        ASSERT_EQ(moved.size(), input.size());
        for (std::size_t i = 0; i < input.size(); ++i)
            ASSERT_LT((moved.world(i) - (m * input.world(i).homogeneous()).head<3>()).norm(), 1e-4)
                << how << " point " << i;
    }
    // --invert undoes the move.
    ASSERT_EQ(run_cli("transform " + quoted(dir / "c.ply") + " " + quoted(dir / "d.ply") +
                          " --invert --pose " + quoted(dir / "m.txt"),
                      dir)
                  .exit_code,
              0);
    const ScanCloud back = io::read(dir / "d.ply").points;
    for (std::size_t i = 0; i < input.size(); ++i)
        ASSERT_LT((back.world(i) - input.world(i)).norm(), 1e-4) << i;
}

TEST_F(TransformCli, AMeshMovesWithItsFacesAndAMirrorKeepsThemFacingOut)
{
    ASSERT_EQ(run_cli("mesh " + quoted(dir / "a.ply") + " " + quoted(dir / "m.ply"), dir).exit_code,
              0);
    const io::Geometry mesh = io::read(dir / "m.ply");
    ASSERT_FALSE(mesh.faces.empty());
    Mat4d mirror = Mat4d::Identity();
    mirror(0, 0) = -1.0;
    const CliRun r = run_cli("transform " + quoted(dir / "m.ply") + " " + quoted(dir / "n.ply") +
                                 " --matrix " + matrix_flag(mirror),
                             dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT(r.err, testing::Not(HasSubstr("faces dropped")));
    const io::Geometry moved = io::read(dir / "n.ply");
    ASSERT_EQ(moved.faces.size(), mesh.faces.size());
    // The sphere (centred on the z axis) faces out before and after: each face's normal points
    // away from the axis as much as before.
    auto outward = [](const io::Geometry& g)
    {
        std::size_t out = 0;
        for (const Face& f : g.faces)
        {
            const Vec3d a = g.points.world(f[0]), b = g.points.world(f[1]),
                        c = g.points.world(f[2]);
            const Vec3d n = (b - a).cross(c - a);
            Vec3d radial = (a + b + c) / 3.0;
            radial.z() = 0.0;
            out += n.dot(radial) > 0.0;
        }
        return out;
    };
    EXPECT_EQ(outward(moved), outward(mesh));
    EXPECT_GT(outward(mesh), mesh.faces.size() * 9 / 10);
}

TEST_F(TransformCli, RefusesAMatrixThatMovesNoScanNamingIt)
{
    const std::string a = quoted(dir / "a.ply"), b = quoted(dir / "b.ply");
    CliRun r = run_cli("transform " + a + " " + b + " --matrix 1,2,3", dir);
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_THAT(r.err, HasSubstr("--matrix"));
    r = run_cli("transform " + a + " " + b + " --matrix 1,0,0,0,0,1,0,0,0,0,1,0,0,0,1,1", dir);
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("0 0 0 1"));
    write_file(dir / "bad.txt", "1 0 0 0\n0 1 0 0\n0 0 one 0\n0 0 0 1\n");
    r = run_cli("transform " + a + " " + b + " --pose " + quoted(dir / "bad.txt"), dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("bad.txt"));
    EXPECT_THAT(r.err, HasSubstr("3"));
    EXPECT_FALSE(std::filesystem::exists(dir / "b.ply"));
}

TEST_F(TransformCli, MergePlacesScansByTheirConfEntriesAndKeepsEachScansLines)
{
    const Mat4d pose_b = motion();
    // b.ply: the same scan, delivered in its own frame (moved by the inverse of its pose).
    ASSERT_EQ(run_cli("transform " + quoted(dir / "a.ply") + " " + quoted(dir / "b.ply") +
                          " --matrix " + matrix_flag(pose_b.inverse()),
                      dir)
                  .exit_code,
              0);
    const Eigen::Quaterniond q(Eigen::Matrix3d(pose_b.topLeftCorner<3, 3>()));
    char conf[512];
    std::snprintf(conf, sizeof conf,
                  "bmesh a.ply 0 0 0 0 0 0 1\nbmesh b.ply %.17g %.17g %.17g %.17g %.17g %.17g "
                  "%.17g\n",
                  pose_b(0, 3), pose_b(1, 3), pose_b(2, 3), q.x(), q.y(), q.z(), q.w());
    write_file(dir / "scans.conf", conf);
    const CliRun r =
        run_cli("merge " + quoted(dir / "a.ply") + " " + quoted(dir / "b.ply") + " " +
                    quoted(dir / "ab.ply") + " --json --conf " + quoted(dir / "scans.conf"),
                dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out).at("lines"), 2 * input.line_count());
    const ScanCloud merged = io::read(dir / "ab.ply").points;
    ASSERT_EQ(merged.size(), 2 * input.size());
    ASSERT_EQ(merged.line_count(), 2 * input.line_count());
    for (std::size_t i = 0; i < input.size(); ++i)
    {
        ASSERT_LT((merged.world(i) - input.world(i)).norm(), 1e-4) << i;
        ASSERT_LT((merged.world(input.size() + i) - input.world(i)).norm(), 1e-4) << i;
    }
    EXPECT_EQ(merged.line_size(input.line_count()), input.line_size(0));
    // An entry missing from the .conf is named before anything is written.
    const CliRun missing =
        run_cli("merge " + quoted(dir / "a.ply") + " " + quoted(dir / "ab.ply") + " " +
                    quoted(dir / "x.ply") + " --conf " + quoted(dir / "scans.conf"),
                dir);
    EXPECT_EQ(missing.exit_code, 2);
    EXPECT_THAT(missing.err, HasSubstr("ab.ply"));
    EXPECT_FALSE(std::filesystem::exists(dir / "x.ply"));
    // The output may not replace an input.
    const CliRun same = run_cli("merge " + quoted(dir / "a.ply") + " " + quoted(dir / "b.ply") +
                                    " " + quoted(dir / "b.ply"),
                                dir);
    EXPECT_NE(same.exit_code, 0);
}

} // namespace
} // namespace colorsurf::test
