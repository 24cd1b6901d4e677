// SPDX-License-Identifier: MIT
// RANSAC shapes (issue 31) against the known scene of the synthetic depth frame: its floor
// y = 1.1 and table top y = 0.35 (camera axes, y down), each point's own surface known.
#include "colorsurf/core/error.h"
#include "colorsurf/scan/shapes.h"
#include "colorsurf/synth/depth_frame.h"
#include "colorsurf/synth/synth.h"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <tbb/global_control.h>

namespace colorsurf::scan::shapes_test
{
namespace
{

constexpr double kFloorY = 1.1;
constexpr double kTableY = 0.35;

const synth::DepthFrameParams kFrame{.width = 320, .height = 240};

const ScanCloud& frame()
{
    static const ScanCloud cloud = synth::synthesize_depth_frame(kFrame).cloud;
    return cloud;
}

// Points whose nearest surface of the scene is the horizontal plane y = `y` (the noise moves
// them along their rays, so this is the surface each came from but where surfaces meet).
Mask on_plane(const ScanCloud& cloud, double y)
{
    Mask m(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d p = cloud.world(i);
        const double to_plane = std::abs(p.y() - y);
        m[i] = to_plane <= synth::depth_frame_surface_distance(kFrame, p) + 1e-9 &&
               (y == kFloorY || (p.x() > -0.7 && p.x() < 0.6 && p.z() > 0.8 && p.z() < 1.6));
    }
    return m;
}

double angle_deg(const Vec3d& a, const Vec3d& b)
{
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 /
           std::numbers::pi;
}

struct Match
{
    double precision = 0.0, recall = 0.0;
};

Match match(const ShapeResult& r, std::uint32_t label, const Mask& truth)
{
    std::size_t tp = 0, found = 0, real = 0;
    for (std::size_t i = 0; i < truth.size(); ++i)
    {
        const bool f = r.label[i] == label;
        found += f;
        real += truth[i] != 0;
        tp += f && truth[i];
    }
    return {found ? double(tp) / double(found) : 0.0, real ? double(tp) / double(real) : 0.0};
}

// The frame's planes by size: the back wall (~65 % of the points), the table top (~19 %), the
// left wall (~8 %), the floor (~4 %: seen at a grazing angle). Facing up (or down), the table
// top is the largest and the floor the next.
TEST(Shapes, FindsTheFloorOfADepthFrame)
{
    const ScanCloud& cloud = frame();
    const ShapeResult r = find_shapes(cloud, {.count = 2, .axis = Vec3d(0, 1, 0)});
    ASSERT_EQ(r.shapes.size(), 2u);
    const Shape& floor = r.shapes[1];
    // Facing the camera at the origin: n = (0, -1, 0), d = 1.1.
    EXPECT_LT(angle_deg(floor.normal, Vec3d(0, -1, 0)), 1.0) << floor.normal.transpose();
    EXPECT_NEAR(floor.d, kFloorY, 0.01); // the range noise: 6 mm at 2 m, 30 mm at 4.5 m
    EXPECT_TRUE(r.by_range) << "a depth frame is seen from its sensor";
    const Match m = match(r, 1, on_plane(cloud, kFloorY));
    EXPECT_GT(m.precision, 0.99);
    EXPECT_GT(m.recall, 0.97);
    EXPECT_EQ(floor.inliers + r.shapes[0].inliers, r.selected.count());
    EXPECT_GT(floor.rms, 0.0);
    EXPECT_LT(floor.rms, 0.02);
}

TEST(Shapes, WithoutAnAxisTheLargestComesFirst)
{
    const ShapeResult r = find_shapes(frame(), {.count = 4});
    ASSERT_EQ(r.shapes.size(), 4u);
    for (std::size_t k = 1; k < r.shapes.size(); ++k)
        EXPECT_GE(r.shapes[k - 1].inliers, r.shapes[k].inliers) << k;
    // The back wall z = 3.6 facing the camera, then the table top, the left wall, the floor.
    EXPECT_LT(angle_deg(r.shapes[0].normal, Vec3d(0, 0, -1)), 1.0)
        << r.shapes[0].normal.transpose();
    EXPECT_NEAR(r.shapes[0].d, 3.6, 0.03);
    EXPECT_NEAR(r.shapes[1].d, kTableY, 0.008);
    EXPECT_NEAR(r.shapes[3].d, kFloorY, 0.01);
    EXPECT_LT(angle_deg(r.shapes[3].normal, Vec3d(0, -1, 0)), 1.0);
}

TEST(Shapes, TwoPlanesAreTheTableTopThenTheFloor)
{
    const ScanCloud& cloud = frame();
    const ShapeResult r = find_shapes(cloud, {.count = 2, .axis = Vec3d(0, -1, 0)});
    ASSERT_EQ(r.shapes.size(), 2u);
    EXPECT_GT(r.shapes[0].inliers, r.shapes[1].inliers) << "largest first";
    EXPECT_NEAR(r.shapes[0].d, kTableY, 0.008);
    EXPECT_NEAR(r.shapes[1].d, kFloorY, 0.01);
    EXPECT_LT(angle_deg(r.shapes[0].normal, Vec3d(0, -1, 0)), 1.0);
    const Match table = match(r, 0, on_plane(cloud, kTableY));
    // The rest: the strips of the walls at the table's height, one spacing wide (no normals to
    // tell them apart).
    EXPECT_GT(table.precision, 0.92);
    EXPECT_GT(table.recall, 0.97);
    // Each point on one shape at most, and the selection is their union.
    std::size_t labelled = 0;
    for (const std::uint32_t l : r.label)
        labelled += l != ShapeResult::kNoShape;
    EXPECT_EQ(labelled, r.shapes[0].inliers + r.shapes[1].inliers);
    EXPECT_EQ(labelled, r.selected.count());
}

TEST(Shapes, AFixedThresholdIsOneDistance)
{
    const ShapeResult r = find_shapes(frame(), {.threshold = 0.01, .axis = Vec3d(0, 1, 0)});
    // The table top.
    ASSERT_EQ(r.shapes.size(), 1u);
    EXPECT_FALSE(r.by_range);
    const ScanCloud& cloud = frame();
    const Shape& s = r.shapes[0];
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        if (r.label[i] == 0)
        {
            ASSERT_LE(std::abs(s.normal.dot(cloud.world(i)) + s.d), 0.01 + 1e-6) << i;
        }
    }
}

TEST(Shapes, ACloudWithoutAPlaneHasNone)
{
    // A laser scan of a sphere: any plane cuts a thin band of it.
    const ScanCloud sphere =
        synth::synthesize(
            {.object = synth::SynthObject::Sphere, .lines = 120, .points_per_line = 200})
            .cloud;
    // A plane through it takes a band about a threshold wide (a few % of the points at the
    // derived threshold, ~3.5 % here): a plane must hold 5 %.
    const ShapeResult r = find_shapes(sphere, {.count = 3, .min_share = 0.05});
    EXPECT_TRUE(r.shapes.empty()) << r.shapes.size() << " planes, the first with "
                                  << (r.shapes.empty() ? 0 : r.shapes[0].inliers) << " of "
                                  << sphere.size() << " points";
    EXPECT_EQ(r.selected.count(), 0u);
}

TEST(Shapes, FindsASphere)
{
    // The synthetic sphere: radius 50 about (0, 0, 50) at size 100.
    const ScanCloud sphere =
        synth::synthesize(
            {.object = synth::SynthObject::Sphere, .lines = 120, .points_per_line = 200})
            .cloud;
    const ShapeResult r = find_shapes(sphere, {.shape = ShapeKind::Sphere});
    ASSERT_EQ(r.shapes.size(), 1u);
    EXPECT_NEAR(r.shapes[0].radius, 50.0, 0.05);
    EXPECT_LT((r.shapes[0].center - Vec3d(0, 0, 50)).norm(), 0.05);
    EXPECT_GT(double(r.shapes[0].inliers), 0.99 * double(sphere.size()));
}

TEST(Shapes, SameSeedSameShapesOnAnyThreadCount)
{
    const ShapeParams p{.count = 2, .seed = 7};
    const ShapeResult a = find_shapes(frame(), p);
    ShapeResult b;
    {
        const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        b = find_shapes(frame(), p);
    }
    ASSERT_EQ(a.shapes.size(), b.shapes.size());
    for (std::size_t k = 0; k < a.shapes.size(); ++k)
    {
        EXPECT_EQ(a.shapes[k].normal, b.shapes[k].normal);
        EXPECT_EQ(a.shapes[k].d, b.shapes[k].d);
        EXPECT_EQ(a.shapes[k].inliers, b.shapes[k].inliers);
    }
    EXPECT_EQ(a.label, b.label);
    // Another seed finds the same floor, give or take the noise.
    const ShapeResult c = find_shapes(frame(), {.count = 2, .seed = 8});
    ASSERT_FALSE(c.shapes.empty());
    EXPECT_LT(angle_deg(a.shapes[0].normal, c.shapes[0].normal), 0.5);
}

TEST(Shapes, RefusesBadParameters)
{
    EXPECT_THROW((void)find_shapes(frame(), {.count = 0}), InvalidParameter);
    EXPECT_THROW((void)find_shapes(frame(), {.threshold = -1}), InvalidParameter);
    EXPECT_THROW((void)find_shapes(frame(), {.axis = Vec3d::Zero()}), InvalidParameter);
    EXPECT_THROW((void)find_shapes(frame(), {.shape = ShapeKind::Sphere, .axis = Vec3d(0, 1, 0)}),
                 InvalidParameter);
    // An empty cloud has no shape, and is no error.
    EXPECT_TRUE(find_shapes(ScanCloud{}).shapes.empty());
}

TEST(Shapes, ACancelledProgressStops)
{
    Progress progress;
    progress.cancel();
    EXPECT_THROW((void)find_shapes(frame(), {}, &progress), Cancelled);
}

} // namespace
} // namespace colorsurf::scan::shapes_test
