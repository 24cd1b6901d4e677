// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/core/transform.h"
#include "colorsurf/io/pose.h"
#include "colorsurf/synth/synth.h"
#include "support/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace colorsurf::io
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

const std::filesystem::path kSource = "pose.txt";

Mat4d motion(double angle, const Vec3d& axis, const Vec3d& t)
{
    return pose_matrix(t, Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis.normalized())));
}

/// "tx ty tz qx qy qz qw" of a rigid pose, as a Stanford .conf writes it.
std::string conf_numbers(const Mat4d& pose)
{
    const Eigen::Quaterniond q(Eigen::Matrix3d(pose.topLeftCorner<3, 3>()));
    const Vec3d t = pose.topRightCorner<3, 1>();
    std::string out;
    for (const double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()})
    {
        char buffer[40];
        std::snprintf(buffer, sizeof buffer, " %.17g", v);
        out += buffer;
    }
    return out;
}

TEST(Pose, ReadsAMatrixRowByRowInTheFormsToolsWrite)
{
    const Mat4d m = motion(0.3, Vec3d(0, 0, 1), Vec3d(1, 2, 3));
    // As CloudCompare writes it, and with commas and brackets (numpy, Open3D), and a comment.
    EXPECT_EQ(parse_pose(pose_to_text(m), kSource), m);
    std::string bracketed = "# from numpy\n[";
    for (int r = 0; r < 4; ++r)
    {
        bracketed += "[";
        for (int c = 0; c < 4; ++c)
            bracketed += std::to_string(m(r, c)) + (c < 3 ? ", " : "");
        bracketed += r < 3 ? "],\n" : "]]\n";
    }
    EXPECT_LT((parse_pose(bracketed, kSource) - m).cwiseAbs().maxCoeff(), 1e-6);
    // 3x4: the last row implied.
    std::string three_rows = pose_to_text(m);
    three_rows.resize(three_rows.rfind('\n', three_rows.size() - 2) + 1);
    EXPECT_EQ(parse_pose(three_rows, kSource), m);
}

TEST(Pose, WritesWhatReadsBackBitForBit)
{
    const Mat4d m = motion(1.234567890123, Vec3d(0.3, -1, 2), Vec3d(1e6 / 3.0, -2.0 / 7.0, 5e-9));
    EXPECT_EQ(parse_pose(pose_to_text(m), kSource), m);
    test::TempDir dir;
    {
        AtomicWriter out(dir / "m.txt");
        write_pose(m, out);
        out.commit();
    }
    EXPECT_EQ(read_pose(dir / "m.txt"), m);
}

TEST(Pose, ReadsAStanfordConfEntryByName)
{
    const Mat4d a = motion(0.5, Vec3d(0, 1, 0), Vec3d(0.1, 0, 0));
    const Mat4d b = motion(-1.0, Vec3d(1, 1, 0), Vec3d(0, -0.2, 0.05));
    const std::string conf = "camera 0 0 1 0 0 0 1\nbmesh scans/a.ply" + conf_numbers(a) +
                             "\nbmesh b.ply" + conf_numbers(b) + "\n";
    EXPECT_LT((parse_pose(conf, kSource, "a.ply") - a).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((parse_pose(conf, kSource, "/data/b.ply") - b).cwiseAbs().maxCoeff(), 1e-12);
    const auto entries = parse_pose_entries(conf, kSource);
    ASSERT_EQ(entries.size(), 2u);
    EXPECT_EQ(entries[0].name, "scans/a.ply");
    EXPECT_THAT([&] { parse_pose(conf, kSource, "c.ply"); },
                ThrowsMessage<ParseError>(HasSubstr("scans/a.ply, b.ply")));
    EXPECT_THAT([&] { parse_pose(conf, kSource); },
                ThrowsMessage<ParseError>(HasSubstr("2 entries")));
    // One entry's numbers alone: tx ty tz qx qy qz qw.
    EXPECT_LT((parse_pose(conf_numbers(b), kSource) - b).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Pose, NamesTheFileAndLineOfWhatIsWrong)
{
    auto fails = [](std::string_view text, std::string_view what, std::size_t line)
    {
        try
        {
            parse_pose(text, kSource);
            ADD_FAILURE() << "no error for: " << text;
        }
        catch (const ParseError& e)
        {
            EXPECT_EQ(e.file(), kSource);
            EXPECT_EQ(e.line(), line) << e.what();
            EXPECT_THAT(e.what(), HasSubstr(what));
        }
    };
    fails("1 0 0\n0 1 0\n0 0 1\n", "not 9 numbers", 1);
    fails("1 0 0 0\n0 1 x 0\n", "\"x\" is not a number", 2);
    fails("1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n", "0 0 0 1", 1);
    fails("1 0 0 0\n0 0 0 0\n0 0 1 0\n0 0 0 1\n", "singular", 1);
    fails("0 0 0 0 0 0 0\n", "quaternion", 1);
    fails("\n\nbmesh a.ply 1 2 3\n", "7 numbers", 3);
    fails("transform 1 2 3\n", "expected numbers", 1);
    fails("1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17\n", "more than 16", 1);
    fails("", "not 0 numbers", 0);
    fails("1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n", "not finite", 1);
}

TEST(Pose, AStanfordConfPlacesTwoPartialScansWithinTheirNoise)
{
    // Two noisy partial scans of a sphere, each given in its own scanner frame, as a scanner
    // delivers them; the .conf's poses put them back where they were taken.
    synth::SynthParams p;
    p.object = synth::SynthObject::Sphere;
    p.lines = 90;
    p.points_per_line = 120;
    p.noise = 0.05;
    const double tolerance = 5 * p.noise; // 5 sigma along the ray
    const Mat4d pose_a = motion(0.4, Vec3d(1, 0, 2), Vec3d(30, -5, 2));
    const Mat4d pose_b = motion(-2.0, Vec3d(0, 1, 1), Vec3d(-10, 40, 7));
    ScanCloud scans[2];
    for (int s = 0; s < 2; ++s)
    {
        p.seed = 1 + static_cast<std::uint64_t>(s);
        ScanCloud whole = synth::synthesize(p).cloud;
        // a: lines 0..59, b: lines 30..89 (a third of each overlaps the other).
        Keep keep(whole.size(), 0);
        const std::size_t first = s == 0 ? 0 : 30, last = s == 0 ? 60 : 90;
        for (std::size_t i = whole.line_offsets[first]; i < whole.line_offsets[last]; ++i)
            keep[i] = 1;
        scans[s] = select_points(whole, keep);
        transform_cloud(scans[s], (s == 0 ? pose_a : pose_b).inverse());
    }
    test::TempDir dir;
    test::write_file(dir / "scans.conf", "camera 0 0 0 0 0 0 1\nbmesh a.ply" +
                                             conf_numbers(pose_a) + "\nbmesh b.ply" +
                                             conf_numbers(pose_b) + "\n");
    const char* names[] = {"a.ply", "b.ply"};
    for (int s = 0; s < 2; ++s)
    {
        const std::size_t off_before = [&]
        {
            std::size_t n = 0;
            for (std::size_t i = 0; i < scans[s].size(); ++i)
                n += synth::surface_distance(p, scans[s].world(i)) > tolerance;
            return n;
        }();
        EXPECT_GT(off_before, scans[s].size() / 2) << "the test needs scans out of place";
        transform_cloud(scans[s], read_pose(dir / "scans.conf", names[s]));
    }
    const ScanCloud merged = merge_clouds(scans);
    double worst = 0.0;
    for (std::size_t i = 0; i < merged.size(); ++i)
        worst = std::max(worst, synth::surface_distance(p, merged.world(i)));
    EXPECT_LT(worst, tolerance);
    EXPECT_EQ(merged.line_count(), 120u);
}

} // namespace
} // namespace colorsurf::io
