// SPDX-License-Identifier: MIT
#include "align/icp_scenes.h"
#include "colorsurf/align/icp.h"
#include "colorsurf/core/error.h"
#include "colorsurf/synth/synth.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <random>
#include <tbb/global_control.h>

namespace colorsurf::align
{
namespace
{

using test::kSize;
using test::motion;
using test::partial_scans;
using test::ScanPair;
using test::Scene;

// The promise: from a 10 degree / 5 % start with half of the source overlapping the
// target, the motion is found within 0.01 degree and 1e-4 of the object's size.
TEST(RegisterIcp, RecoversAKnownMotionOfHalfOverlappingScans)
{
    const Mat4d truth = motion(10.0, Vec3d(1, 2, 3), 0.05 * kSize * Vec3d(1, -1, 0.5).normalized());
    // Target: profiles at 0..240 degrees, source 120..360: half of each lies in the other.
    const ScanPair c = partial_scans(Scene::BoxAndVase, 120, 360, 0, 240, truth);
    const IcpResult r = register_icp(c.source, c.target);
    const PoseError e = pose_error(r.transform, c.truth);
    EXPECT_LE(e.degrees, 0.01);
    EXPECT_LE(e.translation, 1e-4 * kSize);
    EXPECT_TRUE(r.converged);
    // Half the source lies over the target (the box's faces are not seen evenly: 0.4..0.6).
    EXPECT_NEAR(r.overlap, 0.5, 0.1);
    EXPECT_LT(r.rms, 3 * 0.02) << "inliers lie on the target within the noise";
    EXPECT_GT(r.correspondences, c.source.size() / 4);
    // The start was 10 degrees off: the result is the registration's, not the start's.
    EXPECT_GT(pose_error(Mat4d::Identity(), c.truth).degrees, 9.9);
}

// The same from an initial pose near the truth: the result is composed with it.
TEST(RegisterIcp, StartsFromTheInitialPose)
{
    const Mat4d truth = motion(40.0, Vec3d(0, 0, 1), Vec3d(30, 0, 0));
    const ScanPair c = partial_scans(Scene::BoxAndVase, 120, 360, 0, 240, truth);
    const Mat4d near = motion(35.0, Vec3d(0.1, 0, 1), Vec3d(28, 2, 0));
    const IcpResult r = register_icp(c.source, c.target, near);
    const PoseError e = pose_error(r.transform, c.truth);
    EXPECT_LE(e.degrees, 0.01);
    EXPECT_LE(e.translation, 1e-4 * kSize);
}

// Far scattered outliers and a stretch of surface the target never saw (a floor under the
// source only) find no pair or are weighed out: the motion is found as without them.
TEST(RegisterIcp, OutliersAndClutterDoNotBiasTheResult)
{
    const Mat4d truth = motion(8.0, Vec3d(-1, 2, 1), Vec3d(2, 3, -2));
    ScanPair c = partial_scans(Scene::BoxAndVase, 120, 360, 0, 240, truth);
    const std::size_t clean = c.source.size();
    const BBox box = bounding_box(c.source);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-0.3, 1.3), f(-60.0, 60.0);
    std::vector<Vec3d> extra;
    for (std::size_t i = 0; i < clean / 10; ++i) // 10 % scattered outliers
        extra.push_back(box.min + (box.max - box.min).cwiseProduct(Vec3d(u(rng), u(rng), u(rng))));
    for (std::size_t i = 0; i < clean / 5; ++i) // a floor 2 units under the box, 20 %
        extra.push_back((c.truth.inverse() * Vec4d(f(rng), f(rng), -2.0, 1.0)).head<3>());
    for (const Vec3d& p : extra)
    {
        c.source.positions.push_back(p.cast<float>());
        c.source.colors.push_back({0, 0, 0});
        c.source.sample_index.push_back(0);
    }
    c.source.end_line();
    if (!c.source.line_break.empty())
        c.source.line_break.resize(c.source.size(), 0);
    if (!c.source.flags.empty())
        c.source.flags.resize(c.source.size(), 0);
    validate(c.source);
    const IcpResult r = register_icp(c.source, c.target);
    const PoseError e = pose_error(r.transform, c.truth);
    EXPECT_LE(e.degrees, 0.01);
    EXPECT_LE(e.translation, 1e-4 * kSize);
    EXPECT_LT(r.overlap, 0.5) << "the clutter has no counterpart";
}

// A surface of revolution leaves the turn about its axis free: point-to-plane stays where it
// started, the vase's stripes hold colored ICP to the truth.
TEST(RegisterIcp, ColoredIcpFixesWhatTheGeometryLeavesFree)
{
    const Mat4d truth = motion(6.0, Vec3d(0, 0, 1), Vec3d(0.5, -0.3, 0.2));
    const ScanPair c = partial_scans(Scene::Vase, 0, 270, 0, 360, truth);
    const PoseError plane = pose_error(
        register_icp(c.source, c.target, Mat4d::Identity(), {.method = IcpMethod::Plane}).transform,
        c.truth);
    EXPECT_GT(plane.degrees, 2.0) << "geometry alone should not tell the turn";
    // The default (auto) takes the colors where both scans have them.
    const IcpResult r = register_icp(c.source, c.target);
    EXPECT_EQ(r.method, IcpMethod::Colored);
    const PoseError colored = pose_error(r.transform, c.truth);
    // Color edges are located to within the target's spacing across its profiles (0.9 at the
    // vase's belly): 0.25 degree is 0.15 there.
    EXPECT_LE(colored.degrees, 0.25);
    EXPECT_LE(colored.translation, 1e-3 * kSize);
    EXPECT_TRUE(r.converged);
}

TEST(RegisterIcp, SameResultForAnyThreadCount)
{
    const ScanPair c = partial_scans(Scene::BoxAndVase, 90, 360, 0, 270,
                                     motion(5.0, Vec3d(1, 0, 1), Vec3d(1, 2, 3)));
    const IcpParams params{.method = IcpMethod::Colored, .levels = 2};
    const IcpResult all = register_icp(c.source, c.target, Mat4d::Identity(), params);
    IcpResult one;
    {
        const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        one = register_icp(c.source, c.target, Mat4d::Identity(), params);
    }
    EXPECT_EQ(all.transform, one.transform);
    EXPECT_EQ(all.rms, one.rms);
    EXPECT_EQ(all.iterations, one.iterations);
}

// Survey coordinates: both scans far from 0 (origin 1e6); the motion, in world coordinates,
// is found as well.
TEST(RegisterIcp, WorksAtSurveyCoordinates)
{
    const Mat4d local = motion(7.0, Vec3d(1, 1, 1), Vec3d(3, -2, 1));
    ScanPair c = partial_scans(Scene::BoxAndVase, 120, 360, 0, 240, local);
    const Vec3d far(1.2e6, -3.4e6, 250.0);
    c.source.origin = far;
    c.target.origin = far;
    Mat4d to_far = Mat4d::Identity();
    to_far.topRightCorner<3, 1>() = far;
    const Mat4d truth = to_far * local * to_far.inverse();
    const IcpResult r = register_icp(c.source, c.target);
    const PoseError e = pose_error(r.transform, truth);
    EXPECT_LE(e.degrees, 0.01);
    // The translation of a motion about a far point carries the rotation's error times 3.6e6:
    // compare where the object's centre goes instead.
    const Vec4d centre = (far + Vec3d(0, 0, 50)).homogeneous();
    EXPECT_LE((r.transform * centre - truth * centre).norm(), 1e-4 * kSize);
}

TEST(RegisterIcp, RefusesWhatItCannotRegister)
{
    const ScanPair c = partial_scans(Scene::BoxAndVase, 120, 360, 0, 240, Mat4d::Identity());
    ScanCloud tiny;
    tiny.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
    tiny.end_line();
    EXPECT_THAT([&] { (void)register_icp(tiny, c.target); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("needs at least 6")));
    ScanCloud gray = c.target;
    gray.colors.clear();
    EXPECT_THAT(
        [&]
        { (void)register_icp(c.source, gray, Mat4d::Identity(), {.method = IcpMethod::Colored}); },
        testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("needs colors")));
    Mat4d sheared = Mat4d::Identity();
    sheared(0, 1) = 0.3;
    EXPECT_THAT([&] { (void)register_icp(c.source, c.target, sheared); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("no rigid motion")));
    EXPECT_THROW((void)register_icp(c.source, c.target, Mat4d::Identity(), {.levels = 0}),
                 InvalidParameter);
    // Scans 10 sizes apart have nothing within reach.
    EXPECT_THAT(
        [&]
        { (void)register_icp(c.source, c.target, motion(0, Vec3d(0, 0, 1), Vec3d(1000, 0, 0))); },
        testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("do the scans overlap")));
    Progress cancelled;
    cancelled.cancel();
    EXPECT_THROW((void)register_icp(c.source, c.target, Mat4d::Identity(), {}, &cancelled),
                 Cancelled);
}

} // namespace
} // namespace colorsurf::align
