// SPDX-License-Identifier: MIT
// organize (issue 31): an organized frame shuffled into one line comes back as the same grid
// from its viewpoint, for a depth camera (pinhole) and a terrestrial scanner (spherical).
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/scan/organize.h"
#include "colorsurf/synth/depth_frame.h"

#include <algorithm>
#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <numeric>
#include <random>

namespace colorsurf
{
namespace
{

// The cloud's points in a random order, as one line without scan channels.
ScanCloud organize_shuffled(const ScanCloud& cloud, std::uint64_t seed = 7)
{
    std::vector<std::uint32_t> order(cloud.size());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937_64 rng(seed);
    std::shuffle(order.begin(), order.end(), rng);
    ScanCloud out;
    for (const std::uint32_t i : order)
    {
        out.positions.push_back(cloud.positions[i]);
        if (cloud.has_colors())
            out.colors.push_back(cloud.colors[i]);
    }
    out.line_offsets = {0, std::uint32_t(out.size())};
    out.origin = cloud.origin;
    return out;
}

// Sum of the faces' solid angles seen from `eye`: how much of the view the mesh covers.
double organize_solid_angle(const ScanCloud& cloud, const std::vector<Face>& faces,
                            const Vec3d& eye)
{
    double total = 0.0;
    for (const Face& f : faces)
    {
        const Vec3d a = cloud.world(f[0]) - eye, b = cloud.world(f[1]) - eye,
                    c = cloud.world(f[2]) - eye;
        const double la = a.norm(), lb = b.norm(), lc = c.norm();
        const double num = a.dot(b.cross(c));
        const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        total += std::abs(2.0 * std::atan2(num, den));
    }
    return total;
}

synth::DepthFrameParams organize_small_frame()
{
    synth::DepthFrameParams p;
    p.width = 160;
    p.height = 120;
    return p;
}

TEST(Organize, AShuffledDepthFrameComesBackAsItsGrid)
{
    ScanCloud frame = synth::synthesize_depth_frame(organize_small_frame()).cloud;
    ensure_line_breaks(frame);
    const ScanCloud cloud = organize_shuffled(frame);
    ASSERT_TRUE(is_unorganized(cloud));
    scan::OrganizeParams p;
    p.viewpoint = Vec3d::Zero();
    p.direction = Vec3d::UnitZ();
    const scan::OrganizeResult r = scan::organize(cloud, p);
    EXPECT_EQ(r.stats.model, scan::SensorModel::Pinhole);
    EXPECT_EQ(r.stats.merged, 0u);
    EXPECT_EQ(r.stats.unseen, 0u);
    // The pitch is the pixel's: atan(1 / fx).
    const double fx = synth::depth_frame_focal_length(organize_small_frame());
    EXPECT_NEAR(r.stats.step_deg[0], std::atan(1.0 / fx) * 180.0 / std::numbers::pi, 1e-4);
    EXPECT_NEAR(r.stats.step_deg[1], std::atan(1.0 / fx) * 180.0 / std::numbers::pi, 1e-4);
    // The same rows, each with the same points in the same order at the same columns (up to
    // the first column the frame uses).
    const ScanCloud& o = r.cloud;
    ASSERT_EQ(o.line_offsets, frame.line_offsets);
    ASSERT_EQ(o.positions, frame.positions);
    EXPECT_EQ(o.colors, frame.colors);
    const std::uint32_t first =
        *std::min_element(frame.sample_index.begin(), frame.sample_index.end());
    ASSERT_EQ(o.sample_index.size(), frame.size());
    for (std::size_t i = 0; i < frame.size(); ++i)
        ASSERT_EQ(o.sample_index[i] + first, frame.sample_index[i]) << i;
    EXPECT_EQ(o.line_break, frame.line_break);
    EXPECT_FALSE(is_unorganized(o));

    // Its mesh covers what the frame's does, seen from the camera.
    const mesh::TriangulateResult a = mesh::triangulate_scan(frame);
    const mesh::TriangulateResult b = mesh::triangulate_scan(o);
    const double covered = organize_solid_angle(frame, a.mesh.faces, Vec3d::Zero());
    ASSERT_GT(covered, 0.5);
    EXPECT_NEAR(organize_solid_angle(o, b.mesh.faces, Vec3d::Zero()), covered, 1e-3 * covered);
}

TEST(Organize, APosedFrameOrganizesFromItsViewpointAndTheNearestPointWinsACell)
{
    // The frame moved to (2, -1, 5): the sensor with it.
    ScanCloud frame = synth::synthesize_depth_frame(organize_small_frame()).cloud;
    const Vec3f shift(2.0f, -1.0f, 5.0f);
    for (Vec3f& q : frame.positions)
        q += shift;
    ScanCloud cloud = organize_shuffled(frame);
    // A second point behind the first one's on the same ray: the same cell, farther.
    cloud.positions.push_back(shift + 1.5f * (cloud.positions[0] - shift));
    cloud.colors.push_back({1, 2, 3});
    cloud.line_offsets.back() = std::uint32_t(cloud.size());
    scan::OrganizeParams p;
    p.viewpoint = shift.cast<double>();
    const scan::OrganizeResult r = scan::organize(cloud, p); // the direction: the mean ray
    EXPECT_EQ(r.stats.model, scan::SensorModel::Pinhole);
    // The mean ray is not the camera's axis: the grid is a tilted camera's, nearly the frame's.
    EXPECT_GE(r.stats.merged, 1u);
    EXPECT_LT(r.stats.merged, frame.size() / 50);
    EXPECT_EQ(std::count(r.cloud.colors.begin(), r.cloud.colors.end(), Rgb8{1, 2, 3}), 0);
    EXPECT_GT(r.cloud.line_count(), 100u);
    EXPECT_EQ(r.cloud.size() + r.stats.merged, cloud.size());
}

TEST(Organize, ATerrestrialScanComesBackAsItsProfiles)
{
    // A scanner at (0.3, -0.2, 1.5) in a room [-3, 3] x [-2, 2] x [0, 3], one profile per
    // degree of azimuth over 270 degrees, one sample per degree of elevation in [-60, 60].
    const Vec3d eye(0.3, -0.2, 1.5);
    const Vec3d lo(-3, -2, 0), hi(3, 2, 3);
    ScanCloud scan;
    for (int a = 0; a < 270; ++a)
    {
        for (int e = 0; e <= 120; ++e)
        {
            const double az = (a + 0.5 - 135.0) * std::numbers::pi / 180.0;
            const double el = (e - 60.0) * std::numbers::pi / 180.0;
            const Vec3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
            double t = 1e9;
            for (int k = 0; k < 3; ++k)
                if (d[k] != 0.0)
                    t = std::min(t, ((d[k] > 0 ? hi[k] : lo[k]) - eye[k]) / d[k]);
            scan.positions.push_back((eye + t * d).cast<float>());
            scan.colors.push_back({std::uint8_t(a & 255), std::uint8_t(e), std::uint8_t(a >> 8)});
        }
    }
    scan.line_offsets = {0, std::uint32_t(scan.size())};
    const ScanCloud cloud = organize_shuffled(scan, 3);
    scan::OrganizeParams p;
    p.viewpoint = eye;
    const scan::OrganizeResult r = scan::organize(cloud, p);
    EXPECT_EQ(r.stats.model, scan::SensorModel::Spherical);
    EXPECT_EQ(r.stats.merged, 0u);
    EXPECT_NEAR(r.stats.step_deg[0], 1.0, 1e-3);
    EXPECT_NEAR(r.stats.step_deg[1], 1.0, 1e-3);
    // One line per azimuth step, the samples up the profile: every point at its own cell.
    ASSERT_EQ(r.cloud.line_count(), 270u);
    ASSERT_EQ(r.cloud.size(), scan.size());
    // The lines start after the empty sector, in either turning sense; colors name the cell.
    auto azimuth = [&](std::size_t i) { return r.cloud.colors[i].r | r.cloud.colors[i].b << 8; };
    const int first = azimuth(0);
    const int sense = azimuth(r.cloud.line_offsets[1]) - first;
    ASSERT_EQ(std::abs(sense), 1);
    for (std::size_t k = 0; k < r.cloud.line_count(); ++k)
        for (std::size_t i = r.cloud.line_offsets[k]; i < r.cloud.line_offsets[k + 1]; ++i)
        {
            ASSERT_EQ(azimuth(i), first + sense * int(k)) << i;
            ASSERT_EQ(int(r.cloud.colors[i].g), int(r.cloud.sample_index[i])) << i;
        }
}

TEST(Organize, ItNeedsAViewpoint)
{
    const ScanCloud cloud =
        organize_shuffled(synth::synthesize_depth_frame(organize_small_frame()).cloud);
    EXPECT_THAT(
        [&] { (void)scan::organize(cloud, {}); },
        testing::ThrowsMessage<InvalidParameter>(testing::HasSubstr("OrganizeParams.viewpoint")));
}

} // namespace
} // namespace colorsurf
