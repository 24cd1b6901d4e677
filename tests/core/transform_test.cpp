// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/core/transform.h"
#include "colorsurf/synth/synth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

Mat4d some_motion()
{
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vec3d(1, 2, 3).normalized()));
    return pose_matrix(Vec3d(10.5, -3.25, 7.0), q);
}

ScanCloud small_scan()
{
    synth::SynthParams p;
    p.object = synth::SynthObject::Sphere;
    p.lines = 12;
    p.points_per_line = 20;
    return synth::synthesize(p).cloud;
}

TEST(TransformCloud, MovesEveryPointAsTheMatrixSaysAndKeepsTheRest)
{
    ScanCloud cloud = small_scan();
    cloud.normals.assign(cloud.size(), Vec3f(0, 0, 1));
    cloud.intensity.assign(cloud.size(), 0.5f);
    const ScanCloud before = cloud;
    const Mat4d m = some_motion();
    transform_cloud(cloud, m);
    ASSERT_EQ(cloud.size(), before.size());
    EXPECT_EQ(cloud.line_offsets, before.line_offsets);
    EXPECT_EQ(cloud.colors, before.colors);
    EXPECT_EQ(cloud.intensity, before.intensity);
    EXPECT_EQ(cloud.sample_index, before.sample_index);
    const Vec3d n = m.topLeftCorner<3, 3>() * Vec3d(0, 0, 1);
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d want = (m * before.world(i).homogeneous()).head<3>();
        EXPECT_LT((cloud.world(i) - want).norm(), 1e-4) << i;
        EXPECT_LT((cloud.normals[i].cast<double>() - n).norm(), 1e-6) << i;
    }
}

TEST(TransformCloud, KeepsFloatPrecisionAtSurveyCoordinates)
{
    ScanCloud cloud = small_scan();
    cloud.origin = Vec3d(4.5e6, 5.5e6, 300.0); // a scan in UTM coordinates
    const ScanCloud before = cloud;
    const Mat4d m = some_motion();
    transform_cloud(cloud, m);
    // Stored as floats in world coordinates the points would be off by ~0.25 m; relative to the
    // origin they stay within the float precision of the object (size 100).
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d want = (m * before.world(i).homogeneous()).head<3>();
        EXPECT_LT((cloud.world(i) - want).norm(), 1e-4) << i;
    }
}

TEST(TransformCloud, NormalsStayPerpendicularUnderScaleAndShear)
{
    ScanCloud plane;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j)
        {
            plane.positions.emplace_back(float(i), float(j), 0.0f);
            plane.normals.emplace_back(0.0f, 0.0f, 1.0f);
        }
    plane.end_line();
    Mat4d m = Mat4d::Identity();
    m(0, 0) = 3.0; // scale x
    m(2, 0) = 0.5; // shear: z grows with x, the plane tilts
    m(1, 2) = 2.0;
    transform_cloud(plane, m);
    const Vec3d u = plane.world(5) - plane.world(0); // along the moved plane
    const Vec3d v = plane.world(1) - plane.world(0);
    for (const Vec3f& n : plane.normals)
    {
        EXPECT_NEAR(n.norm(), 1.0f, 1e-6f);
        EXPECT_NEAR(n.cast<double>().dot(u.normalized()), 0.0, 1e-6);
        EXPECT_NEAR(n.cast<double>().dot(v.normalized()), 0.0, 1e-6);
    }
}

TEST(TransformCloud, RefusesWhatMovesNoScan)
{
    ScanCloud cloud = small_scan();
    const ScanCloud before = cloud;
    Mat4d projective = Mat4d::Identity();
    projective(3, 2) = 1.0;
    EXPECT_THAT([&] { transform_cloud(cloud, projective); },
                ThrowsMessage<InvalidParameter>(HasSubstr("0 0 0 1")));
    Mat4d flat = Mat4d::Identity();
    flat(2, 2) = 0.0;
    EXPECT_THAT([&] { transform_cloud(cloud, flat); },
                ThrowsMessage<InvalidParameter>(HasSubstr("singular")));
    Mat4d nan = Mat4d::Identity();
    nan(0, 3) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(transform_cloud(cloud, nan), InvalidParameter);
    EXPECT_EQ(cloud.positions, before.positions); // untouched by a refused matrix
}

TEST(PoseMatrix, IsRigidAndInvertsItsQuaternion)
{
    const Mat4d m = some_motion();
    EXPECT_TRUE(is_rigid(m));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.7, Vec3d(1, 2, 3).normalized()));
    // An unnormalized quaternion is the same rotation.
    const Mat4d scaled = pose_matrix(Vec3d(10.5, -3.25, 7.0), Eigen::Quaterniond(q.coeffs() * 3));
    EXPECT_LT((scaled - m).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((m.inverse() * m - Mat4d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    Mat4d scaled_down = m;
    scaled_down.topLeftCorner<3, 3>() *= 0.5;
    EXPECT_FALSE(is_rigid(scaled_down));
}

TEST(MergeClouds, KeepsEachScansLinesAndWorldPositions)
{
    ScanCloud a = small_scan();
    ScanCloud b = small_scan();
    transform_cloud(b, some_motion());
    b.origin += Vec3d(1e5, 0, 0);
    a.intensity.assign(a.size(), 1.0f);
    b.intensity.assign(b.size(), 2.0f);
    a.normals.assign(a.size(), Vec3f(1, 0, 0)); // b has none: dropped
    const ScanCloud clouds[] = {a, b};
    MergeStats stats;
    const ScanCloud m = merge_clouds(clouds, &stats);
    validate(m);
    ASSERT_EQ(m.size(), a.size() + b.size());
    EXPECT_EQ(m.line_count(), a.line_count() + b.line_count());
    EXPECT_EQ(m.origin, a.origin);
    for (std::size_t k = 0; k < a.line_count(); ++k)
        EXPECT_EQ(m.line_range(k), a.line_range(k));
    for (std::size_t k = 0; k < b.line_count(); ++k)
    {
        const auto [s, e] = b.line_range(k);
        EXPECT_EQ(m.line_range(a.line_count() + k), std::make_pair(s + a.size(), e + a.size()));
    }
    for (std::size_t i = 0; i < b.size(); ++i)
        EXPECT_LT((m.world(a.size() + i) - b.world(i)).norm(), 2e-2) << i; // float at 1e5
    EXPECT_EQ(m.colors.size(), m.size());
    EXPECT_EQ(m.intensity.size(), m.size());
    EXPECT_EQ(m.intensity[a.size()], 2.0f);
    EXPECT_TRUE(m.normals.empty());
    EXPECT_THAT(stats.dropped_channels, testing::ElementsAre("normals"));
    EXPECT_EQ(m.mode, ScanMode::Unknown); // two rotating scans do not wrap into one turn
    const ScanCloud one[] = {a};
    EXPECT_EQ(merge_clouds(one).mode, ScanMode::Rotating);
}

} // namespace
} // namespace colorsurf
