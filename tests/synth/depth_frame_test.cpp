// SPDX-License-Identifier: MIT
// The synthetic depth camera is the ground truth of tests on RGB-D data (issue 9), so these check
// that it is honest: pixels where the pinhole model puts them, points on the analytic scene,
// noise and quantization as the sensor model says, dropouts and spikes as asked, and the same
// frame for the same seed whatever the thread count.
#include "colorsurf/core/error.h"
#include "colorsurf/synth/depth_frame.h"
#include "support/test_util.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <tbb/task_arena.h>
#include <vector>

namespace colorsurf::synth
{
namespace
{

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

double sigma_at(const DepthFrameParams& p, double z)
{
    return p.noise * kDepthNoiseAt1m * z * z;
}
double step_at(const DepthFrameParams& p, double z)
{
    return p.quantization * kDepthStepAt1m * z * z;
}

double z_of(const ScanCloud& cloud, std::size_t i)
{
    return cloud.positions[i].z();
}

// The stored point of pixel (col, row), or nullptr when the frame has none there.
const Vec3f* pixel(const ScanCloud& cloud, const DepthFrameParams& p, std::uint32_t col,
                   std::uint32_t row)
{
    // every row of these frames holds points, so line k is row k (checked below)
    if (cloud.line_count() != p.height)
        return nullptr;
    const auto [begin, end] = cloud.line_range(row);
    const auto first = cloud.sample_index.begin();
    const auto it = std::lower_bound(first + static_cast<std::ptrdiff_t>(begin),
                                     first + static_cast<std::ptrdiff_t>(end), col);
    if (it == first + static_cast<std::ptrdiff_t>(end) || *it != col)
        return nullptr;
    return &cloud.positions[static_cast<std::size_t>(it - first)];
}

double median(std::vector<double> values)
{
    if (values.empty())
        return std::numeric_limits<double>::quiet_NaN();
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
}

TEST(SynthesizeDepthFrame, RowsAreScanLinesAndEachPointLiesOnItsPixelsRay)
{
    const DepthFrameParams p;
    const SynthResult r = synthesize_depth_frame(p);
    const ScanCloud& cloud = r.cloud;
    validate(cloud);
    ASSERT_EQ(cloud.line_count(), p.height); // the back wall is in every row
    ASSERT_EQ(cloud.sample_index.size(), cloud.size());
    ASSERT_EQ(cloud.colors.size(), cloud.size());
    ASSERT_EQ(r.truth.spike.size(), cloud.size());
    EXPECT_EQ(cloud.mode, ScanMode::Unknown);
    EXPECT_EQ(cloud.origin, Vec3d::Zero());
    const double fx = depth_frame_focal_length(p);
    EXPECT_NEAR(fx, 320.0 / std::tan(29.0 * std::numbers::pi / 180.0), 1e-9);
    const double cx = 0.5 * (p.width - 1.0);
    const double cy = 0.5 * (p.height - 1.0);
    double worst = 0.0;
    for (std::size_t row = 0; row < cloud.line_count(); ++row)
    {
        const auto [begin, end] = cloud.line_range(row);
        ASSERT_LT(begin, end);
        for (std::size_t i = begin; i < end; ++i)
        {
            ASSERT_LT(cloud.sample_index[i], p.width) << "point " << i;
            if (i > begin)
            {
                ASSERT_LT(cloud.sample_index[i - 1], cloud.sample_index[i]) << "point " << i;
            }
            const Vec3d q = cloud.positions[i].cast<double>();
            worst = std::max({worst, std::abs(fx * q.x() / q.z() + cx - cloud.sample_index[i]),
                              std::abs(fx * q.y() / q.z() + cy - static_cast<double>(row))});
        }
    }
    EXPECT_LT(worst, 1e-3) << "pixels off their ray";
}

TEST(SynthesizeDepthFrame, NoNonFinitePointsEvenWithEverythingTurnedUp)
{
    const SynthResult r = synthesize_depth_frame(
        {.noise = 5.0, .quantization = 4.0, .dropouts = 0.5, .spike_rate = 0.05, .seed = 3});
    ASSERT_GT(r.cloud.size(), 0u);
    for (std::size_t i = 0; i < r.cloud.size(); ++i)
    {
        ASSERT_TRUE(r.cloud.positions[i].allFinite()) << "point " << i;
        ASSERT_GT(r.cloud.positions[i].z(), 0.0f) << "point " << i;
    }
}

TEST(SynthesizeDepthFrame, CoverageIsTheReturnsLessTheDropouts)
{
    const DepthFrameParams clean{.dropouts = 0.0, .shadow = false};
    const auto pixels = static_cast<double>(clean.width * clean.height);
    const std::size_t returns = synthesize_depth_frame(clean).cloud.size();
    // the doorway (beyond the range limit) is about 9 % of the frame
    EXPECT_GT(returns / pixels, 0.88);
    EXPECT_LT(returns / pixels, 0.93);
    for (double dropouts : {0.02, 0.1, 0.5})
    {
        DepthFrameParams p = clean;
        p.dropouts = dropouts;
        const double kept = static_cast<double>(synthesize_depth_frame(p).cloud.size()) /
                            static_cast<double>(returns);
        EXPECT_NEAR(kept, 1.0 - dropouts, 1e-3) << "dropouts " << dropouts;
    }
    // The projector's shadow takes a little more: bands beside the foreground's edges.
    DepthFrameParams shadowed = clean;
    shadowed.shadow = true;
    const double lit = static_cast<double>(synthesize_depth_frame(shadowed).cloud.size()) /
                       static_cast<double>(returns);
    EXPECT_LT(lit, 0.999);
    EXPECT_GT(lit, 0.98);
}

TEST(SynthesizeDepthFrame, DoorwayAndProjectorShadowHaveNoReturn)
{
    const DepthFrameParams p{.dropouts = 0.0};
    const ScanCloud cloud = synthesize_depth_frame(p).cloud;
    ASSERT_EQ(cloud.line_count(), p.height);
    const double fx = depth_frame_focal_length(p);
    const auto to_pixel = [&](double x, double y, double z)
    {
        return std::pair<std::uint32_t, std::uint32_t>(
            static_cast<std::uint32_t>(std::lround(fx * x / z + 0.5 * (p.width - 1.0))),
            static_cast<std::uint32_t>(std::lround(fx * y / z + 0.5 * (p.height - 1.0))));
    };
    // through the doorway, above the floor: nothing within range
    const auto [door_col, door_row] = to_pixel(1.2, -0.5, 3.6);
    EXPECT_EQ(pixel(cloud, p, door_col, door_row), nullptr);
    EXPECT_NE(pixel(cloud, p, door_col - 60, door_row), nullptr); // the wall beside it
    // The projector sits right of the camera, so the background just left of the ball lies in
    // its shadow: walking out of the ball along its centre's row, a gap of a few pixels opens
    // on the left side, none on the right, and none without the shadow.
    const auto ball = to_pixel(-0.25, 0.23, 1.2); // not a binding: clang 14 cannot capture one
    const auto ball_col = ball.first, ball_row = ball.second;
    const auto gap_beside_ball = [&](const ScanCloud& frame, int direction)
    {
        auto col = static_cast<int>(ball_col);
        while (const Vec3f* q = pixel(frame, p, static_cast<std::uint32_t>(col), ball_row))
        {
            if (q->z() > 1.5f)
                return 0; // the background right after the ball
            col += direction;
        }
        int gap = 0;
        for (; !pixel(frame, p, static_cast<std::uint32_t>(col), ball_row); col += direction)
            ++gap;
        return gap;
    };
    EXPECT_GE(gap_beside_ball(cloud, -1), 4);
    EXPECT_LE(gap_beside_ball(cloud, -1), 12);
    EXPECT_EQ(gap_beside_ball(cloud, +1), 0);
    DepthFrameParams unshadowed = p;
    unshadowed.shadow = false;
    EXPECT_EQ(gap_beside_ball(synthesize_depth_frame(unshadowed).cloud, -1), 0);
}

TEST(SynthesizeDepthFrame, PointsLieOnTheSceneAndSpikesFarOff)
{
    const DepthFrameParams p{.spike_rate = 0.01};
    const SynthResult r = synthesize_depth_frame(p);
    // the same frame without spikes: the depth each spike would have had (within the noise)
    const ScanCloud plain = synthesize_depth_frame({}).cloud;
    ASSERT_EQ(plain.size(), r.cloud.size());
    std::size_t spikes = 0;
    std::size_t near_spikes = 0;
    double worst_clean = 0.0; // distance / allowance
    double worst_spike = std::numeric_limits<double>::infinity();
    double mean_clean = 0.0;
    for (std::size_t i = 0; i < r.cloud.size(); ++i)
    {
        const double z = z_of(r.cloud, i);
        const double d = depth_frame_surface_distance(p, r.cloud.positions[i].cast<double>());
        if (r.truth.spike[i])
        {
            ++spikes;
            const double z0 = z_of(plain, i);
            near_spikes += z0 < 1.0;
            const double unit = std::max({sigma_at(p, z0), step_at(p, z0), 0.003});
            worst_spike = std::min(worst_spike, d / (5.0 * unit));
            continue;
        }
        worst_clean = std::max(worst_clean, d / (6.0 * sigma_at(p, z) + step_at(p, z)));
        mean_clean += d / (sigma_at(p, z) + step_at(p, z));
    }
    ASSERT_GT(spikes, 0u);
    EXPECT_LE(worst_clean, 1.0) << "a clean point lies off the scene";
    EXPECT_GE(worst_spike, 1.0) << "a spike hides in the surface";
    EXPECT_GT(near_spikes, 0u) << "no spike on the table top, seen at grazing incidence";
    // and the noise is really there
    mean_clean /= static_cast<double>(r.cloud.size() - spikes);
    EXPECT_GT(mean_clean, 0.1);
}

TEST(SynthesizeDepthFrame, PixelPitchGrowsWithDepth)
{
    const DepthFrameParams p{.noise = 0.0, .quantization = 0.0, .dropouts = 0.0};
    const SynthResult r = synthesize_depth_frame(p);
    EXPECT_DOUBLE_EQ(r.truth.spacing, 1.0 / depth_frame_focal_length(p));
    std::vector<double> near;
    std::vector<double> far;
    double worst_wall = 0.0;
    for (std::size_t k = 0; k < r.cloud.line_count(); ++k)
    {
        const auto [begin, end] = r.cloud.line_range(k);
        for (std::size_t i = begin + 1; i < end; ++i)
        {
            if (r.cloud.sample_index[i] != r.cloud.sample_index[i - 1] + 1)
                continue;
            const double z0 = z_of(r.cloud, i - 1);
            const double z1 = z_of(r.cloud, i);
            if (std::abs(z1 - z0) > 0.01 * z1)
                continue; // a depth jump, not a pitch
            const double step = (r.cloud.positions[i] - r.cloud.positions[i - 1]).norm();
            if (z1 < 1.0)
                near.push_back(step);
            if (z1 > 3.3)
                far.push_back(step);
            if (std::abs(z0 - 3.6) < 1e-5 && std::abs(z1 - 3.6) < 1e-5) // the back wall
                worst_wall = std::max(worst_wall, std::abs(step / (z1 * r.truth.spacing) - 1.0));
        }
    }
    ASSERT_GT(near.size(), 1000u);
    ASSERT_GT(far.size(), 1000u);
    EXPECT_GE(median(far) / median(near), 3.0);
    EXPECT_LT(worst_wall, 1e-4) << "the pitch at depth z is z / fx";
}

TEST(SynthesizeDepthFrame, DepthsLieOnTheDisparityLevels)
{
    const DepthFrameParams p{.dropouts = 0.0};
    const ScanCloud cloud = synthesize_depth_frame(p).cloud;
    const double s = p.quantization * kDepthStepAt1m; // 1/z grid per metre
    double worst = 0.0;
    std::set<long> wall_levels; // on the flat back wall above the poster
    for (std::uint32_t row = 0; row < 50; ++row)
    {
        const auto [begin, end] = cloud.line_range(row);
        for (std::size_t i = begin; i < end; ++i)
            if (cloud.sample_index[i] >= 120 && cloud.sample_index[i] < 440)
                wall_levels.insert(std::lround(1.0 / (z_of(cloud, i) * s)));
    }
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const double n = 1.0 / (z_of(cloud, i) * s);
        worst = std::max(worst, std::abs(n - std::round(n)));
    }
    EXPECT_LT(worst, 1e-3) << "a depth between disparity levels";
    // noise of sigma(3.6) = 19 mm over steps of q(3.6) = 37 mm: a few neighbouring levels, no gap
    EXPECT_GE(wall_levels.size(), 3u);
    EXPECT_LE(wall_levels.size(), 12u);
    EXPECT_EQ(static_cast<std::size_t>(*wall_levels.rbegin() - *wall_levels.begin() + 1),
              wall_levels.size());
    // and without quantization, the same wall has a continuum of depths
    DepthFrameParams smooth = p;
    smooth.quantization = 0.0;
    const ScanCloud plain = synthesize_depth_frame(smooth).cloud;
    std::set<float> depths;
    for (std::size_t i = 0; i < plain.line_size(0); ++i)
        depths.insert(plain.positions[i].z());
    EXPECT_GT(depths.size(), plain.line_size(0) / 2);
}

// Issue 26: in a real structured-light frame 62-72 % of horizontal neighbours share their
// depth and the other steps are one disparity level (their median is q(z)): block matching
// gives neighbours the same range error. White noise of the same sigma gives about half that
// share and steps of several levels, and so could not show holes at depth steps.
TEST(SynthesizeDepthFrame, NeighboursShareTheirDepthAsInARealFrame)
{
    auto steps_on_the_back_wall = [](const DepthFrameParams& p)
    {
        const ScanCloud cloud = synthesize_depth_frame(p).cloud;
        std::size_t same = 0, pairs = 0;
        std::vector<double> levels;                  // nonzero steps in units of q(z)
        for (std::uint32_t row = 0; row < 50; ++row) // the flat wall above the poster
        {
            const auto [begin, end] = cloud.line_range(row);
            for (std::size_t i = begin + 1; i < end; ++i)
            {
                if (cloud.sample_index[i] < 120 || cloud.sample_index[i] >= 440 ||
                    cloud.sample_index[i] != cloud.sample_index[i - 1] + 1)
                    continue;
                const double dz = std::abs(z_of(cloud, i) - z_of(cloud, i - 1));
                ++pairs;
                if (dz == 0.0)
                    ++same;
                else
                    levels.push_back(dz / step_at(p, z_of(cloud, i)));
            }
        }
        return std::pair{double(same) / double(pairs), median(levels)};
    };
    const auto [shared, level] = steps_on_the_back_wall({});
    EXPECT_GE(shared, 0.62);
    EXPECT_NEAR(level, 1.0, 0.1) << "steps of one level";
    const auto [white_shared, white_level] = steps_on_the_back_wall({.noise_correlation = 0.0});
    EXPECT_LT(white_shared, 0.55);
    // and the noise keeps its sigma: a correlated field of unit variance per pixel
    DepthFrameParams unquantized{.quantization = 0.0, .dropouts = 0.0};
    const ScanCloud cloud = synthesize_depth_frame(unquantized).cloud;
    double sum2 = 0.0;
    std::size_t n = 0;
    for (std::uint32_t row = 0; row < 50; ++row)
    {
        const auto [begin, end] = cloud.line_range(row);
        for (std::size_t i = begin; i < end; ++i)
            if (cloud.sample_index[i] >= 120 && cloud.sample_index[i] < 440)
            {
                const Vec3d q = cloud.positions[i].cast<double>();
                const double t = 3.6 / q.normalized().z();
                sum2 += std::pow((q.norm() - t) / sigma_at(unquantized, 3.6), 2);
                ++n;
            }
    }
    EXPECT_NEAR(std::sqrt(sum2 / double(n)), 1.0, 0.15);
}

TEST(SynthesizeDepthFrame, NoiseAlongTheRayHasTheModelSigma)
{
    // Unquantized, the range error over sigma(z) is a unit normal, near (table) and far (wall);
    // white, so that the sample's pixels are independent and its moments settle.
    const DepthFrameParams p{.noise_correlation = 0.0, .quantization = 0.0, .dropouts = 0.0};
    const ScanCloud cloud = synthesize_depth_frame(p).cloud;
    const auto normalized_std = [&](std::uint32_t row0, std::uint32_t row1, auto true_range)
    {
        double sum = 0.0;
        double sum2 = 0.0;
        std::size_t n = 0;
        for (std::uint32_t row = row0; row < row1; ++row)
        {
            const auto [begin, end] = cloud.line_range(row);
            for (std::size_t i = begin; i < end; ++i)
            {
                if (cloud.sample_index[i] < 150 || cloud.sample_index[i] >= 350)
                    continue;
                const Vec3d q = cloud.positions[i].cast<double>();
                const Vec3d u = q.normalized();
                const double t = true_range(u);
                const double e = (q.norm() - t) / sigma_at(p, t * u.z());
                sum += e;
                sum2 += e * e;
                ++n;
            }
        }
        const double mean = sum / static_cast<double>(n);
        EXPECT_LT(std::abs(mean), 0.05);
        return std::sqrt(sum2 / static_cast<double>(n) - mean * mean);
    };
    // rows 0..49: the back wall z = 3.6; rows 440..479: the table top y = 0.35
    EXPECT_NEAR(normalized_std(0, 50, [](const Vec3d& u) { return 3.6 / u.z(); }), 1.0, 0.05);
    EXPECT_NEAR(normalized_std(440, 480, [](const Vec3d& u) { return 0.35 / u.y(); }), 1.0, 0.05);
}

TEST(SynthesizeDepthFrame, SpikesComeAtTheRateOnQuietStretches)
{
    const DepthFrameParams p{.spike_rate = 0.02};
    const SynthResult r = synthesize_depth_frame(p);
    const ScanCloud& cloud = r.cloud;
    std::size_t spikes = 0;
    std::size_t singles = 0;
    std::size_t doubles = 0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin; i < end;)
        {
            if (!r.truth.spike[i])
            {
                ++i;
                continue;
            }
            std::size_t j = i;
            while (j < end && r.truth.spike[j])
                ++j;
            const std::size_t width = j - i;
            spikes += width;
            singles += width == 1;
            doubles += width == 2;
            EXPECT_LE(width, 2u) << "point " << i;
            // three clean neighbours on each side, without gaps
            ASSERT_GE(i, begin + 3) << "point " << i;
            ASSERT_LE(j + 3, end) << "point " << i;
            EXPECT_EQ(cloud.sample_index[j + 2] - cloud.sample_index[i - 3], width + 5)
                << "point " << i;
            i = j;
        }
    }
    EXPECT_NEAR(static_cast<double>(spikes) / static_cast<double>(cloud.size()), p.spike_rate,
                0.05 * p.spike_rate);
    EXPECT_LE(std::max(singles, doubles) - std::min(singles, doubles), 1u);
    EXPECT_EQ(std::count(r.truth.platform.begin(), r.truth.platform.end(), 1), 0);
    EXPECT_TRUE(r.truth.broken_lines.empty());

    const SynthResult none = synthesize_depth_frame({});
    EXPECT_EQ(std::count(none.truth.spike.begin(), none.truth.spike.end(), 1), 0);
}

TEST(SynthesizeDepthFrame, SpikesMoveNoOtherPoint)
{
    const SynthResult plain = synthesize_depth_frame({});
    const SynthResult spiked = synthesize_depth_frame({.spike_rate = 0.03});
    ASSERT_EQ(plain.cloud.size(), spiked.cloud.size());
    std::size_t moved = 0;
    for (std::size_t i = 0; i < plain.cloud.size(); ++i)
    {
        EXPECT_EQ(plain.cloud.colors[i], spiked.cloud.colors[i]);
        if (spiked.truth.spike[i])
            moved += plain.cloud.positions[i] != spiked.cloud.positions[i];
        else
            ASSERT_EQ(plain.cloud.positions[i], spiked.cloud.positions[i]) << "point " << i;
    }
    EXPECT_GT(moved, 0u);
}

TEST(SynthesizeDepthFrame, SameSeedSameFrameOtherSeedOtherFrame)
{
    const DepthFrameParams p{.spike_rate = 0.01, .seed = 7};
    const SynthResult a = synthesize_depth_frame(p);
    const SynthResult b = synthesize_depth_frame(p);
    EXPECT_EQ(a.cloud.positions, b.cloud.positions);
    EXPECT_EQ(a.cloud.colors, b.cloud.colors);
    EXPECT_EQ(a.cloud.sample_index, b.cloud.sample_index);
    EXPECT_EQ(a.cloud.line_offsets, b.cloud.line_offsets);
    EXPECT_EQ(a.truth.spike, b.truth.spike);

    DepthFrameParams other = p;
    other.seed = 8;
    const SynthResult c = synthesize_depth_frame(other);
    EXPECT_NE(a.cloud.sample_index, c.cloud.sample_index); // other dropouts
    EXPECT_NE(a.truth.spike, c.truth.spike);
    // other noise: compare the noisy depths of the pixels both frames kept in row 0
    const DepthFrameParams no_dropouts{.dropouts = 0.0, .seed = 7};
    DepthFrameParams no_dropouts_other = no_dropouts;
    no_dropouts_other.seed = 8;
    const ScanCloud d = synthesize_depth_frame(no_dropouts).cloud;
    const ScanCloud e = synthesize_depth_frame(no_dropouts_other).cloud;
    ASSERT_EQ(d.sample_index, e.sample_index);
    std::size_t different = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
        different += d.positions[i] != e.positions[i];
    EXPECT_GT(different, d.size() / 2);
}

TEST(SynthesizeDepthFrame, ThreadCountDoesNotChangeTheFrame)
{
    const DepthFrameParams p{.spike_rate = 0.01, .seed = 11};
    const SynthResult many = synthesize_depth_frame(p);
    SynthResult one;
    tbb::task_arena arena(1);
    arena.execute([&] { one = synthesize_depth_frame(p); });
    EXPECT_EQ(many.cloud.positions, one.cloud.positions);
    EXPECT_EQ(many.cloud.sample_index, one.cloud.sample_index);
    EXPECT_EQ(many.truth.spike, one.truth.spike);
}

TEST(SynthesizeDepthFrame, PosterAndObjectsGiveColorBoundariesAlongRows)
{
    const DepthFrameParams p{.dropouts = 0.0};
    const ScanCloud cloud = synthesize_depth_frame(p).cloud;
    const double fx = depth_frame_focal_length(p);
    const auto boundaries = [&](double y_on_wall)
    {
        const auto row = static_cast<std::size_t>(std::lround(fx * y_on_wall / 3.6 + 239.5));
        const auto [begin, end] = cloud.line_range(row);
        std::size_t count = 0;
        for (std::size_t i = begin + 1; i < end; ++i)
            count += test::color_l1(cloud.colors[i - 1], cloud.colors[i]) > 75;
        return count;
    };
    // the blue and yellow rectangles, the doorway's frame
    EXPECT_GE(boundaries(-0.8), 6u);
    // a line of "text": many dark words
    EXPECT_GE(boundaries(-0.48 + 0.007), 10u);
}

TEST(DepthFrameSurfaceDistance, MeasuresToTheAnalyticScene)
{
    const DepthFrameParams p;
    EXPECT_NEAR(depth_frame_surface_distance(p, {0.0, 0.0, 3.6}), 0.0, 1e-12);
    EXPECT_NEAR(depth_frame_surface_distance(p, {0.0, -0.5, 3.0}), 0.6, 1e-12);
    // in the doorway's opening, the nearest wall is its jamb 0.3 m away
    EXPECT_NEAR(depth_frame_surface_distance(p, {1.2, -0.5, 3.6}), 0.3, 1e-12);
    // the ball's centre is its radius from its surface
    EXPECT_NEAR(depth_frame_surface_distance(p, {-0.25, 0.23, 1.2}), 0.12, 1e-12);
    // a point above the table top: its height over it
    EXPECT_NEAR(depth_frame_surface_distance(p, {-0.5, 0.30, 1.0}), 0.05, 1e-12);
    EXPECT_TRUE(std::isnan(
        depth_frame_surface_distance(p, {std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0})));
}

TEST(SynthesizeDepthFrame, BadParametersThrowNamingTheField)
{
    const auto expect_throw = [](const DepthFrameParams& p, const std::string& field)
    {
        EXPECT_THAT([&] { (void)synthesize_depth_frame(p); },
                    ThrowsMessage<InvalidInput>(HasSubstr("DepthFrameParams." + field)));
        EXPECT_THAT([&] { (void)depth_frame_surface_distance(p, Vec3d::Zero()); },
                    ThrowsMessage<InvalidInput>(HasSubstr("DepthFrameParams." + field)));
    };
    expect_throw({.width = 1}, "width");
    expect_throw({.height = 0}, "height");
    expect_throw({.width = 70000, .height = 70000}, "width");
    expect_throw({.fov_deg = 10.0}, "fov_deg");
    expect_throw({.fov_deg = 150.0}, "fov_deg");
    expect_throw({.fov_deg = std::numeric_limits<double>::quiet_NaN()}, "fov_deg");
    expect_throw({.noise = -0.1}, "noise");
    expect_throw({.noise = std::numeric_limits<double>::infinity()}, "noise");
    expect_throw({.quantization = -1.0}, "quantization");
    expect_throw({.dropouts = 0.51}, "dropouts");
    expect_throw({.dropouts = -0.01}, "dropouts");
    expect_throw({.spike_rate = 0.06}, "spike_rate");
    expect_throw({.spike_rate = std::numeric_limits<double>::quiet_NaN()}, "spike_rate");
}

TEST(SynthesizeDepthFrame, SmallAndWideFramesWork)
{
    // the scene is unbounded upwards and sideways, so a wide lens still sees walls everywhere
    const SynthResult small = synthesize_depth_frame({.width = 2, .height = 2});
    validate(small.cloud);
    const SynthResult wide = synthesize_depth_frame({.width = 160, .height = 120, .fov_deg = 140});
    validate(wide.cloud);
    EXPECT_GT(wide.cloud.size(), 160u * 120u / 2);
}

} // namespace
} // namespace colorsurf::synth
