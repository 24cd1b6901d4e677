// SPDX-License-Identifier: MIT
// Partial turntable scans with a known motion between them, for the ICP tests (align, cli).
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/synth/synth.h"

#include <cmath>

namespace colorsurf::test
{

inline constexpr double kSize = 100.0;

inline Mat4d motion(double degrees, const Vec3d& axis, const Vec3d& translation)
{
    Mat4d m = Mat4d::Identity();
    m.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
    m.topRightCorner<3, 1>() = translation;
    return m;
}

/// The profiles of a turntable scan whose angle lies in [from, to) degrees.
inline ScanCloud profiles(const synth::SynthParams& params, double from, double to)
{
    const ScanCloud cloud = synth::synthesize(params).cloud;
    Keep keep(cloud.size(), 0);
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const double angle = 360.0 * double(k) / double(params.lines);
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
            keep[i] = angle >= from && angle < to;
    }
    return select_points(cloud, keep);
}

inline void place(ScanCloud& cloud, const Mat4d& m)
{
    for (Vec3f& p : cloud.positions)
        p = (m * (cloud.origin + p.cast<double>()).homogeneous()).head<3>().cast<float>() -
            cloud.origin.cast<float>();
}

/// `b`'s lines appended to `a`, moved by `offset`.
inline void append(ScanCloud& a, const ScanCloud& b, const Vec3d& offset)
{
    for (std::size_t k = 0; k < b.line_count(); ++k)
    {
        const auto [begin, end] = b.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
        {
            a.positions.push_back(b.positions[i] + offset.cast<float>());
            a.colors.push_back(b.colors[i]);
            a.sample_index.push_back(b.sample_index[i]);
        }
        a.end_line();
    }
}

/// A target and a source scan, sampled apart (other profiles, other noise), the source moved off
/// by the inverse of `truth`: registering it onto the target finds `truth`.
struct ScanPair
{
    ScanCloud source, target;
    Mat4d truth;
};

/// A turntable scans only vertical rays: the box alone leaves z free (its faces are vertical),
/// the vase alone its turn about z. The box with the vase beside it holds every motion.
enum class Scene
{
    BoxAndVase,
    Vase,
};

inline ScanPair partial_scans(Scene scene, double source_from, double source_to, double target_from,
                              double target_to, const Mat4d& truth)
{
    // 241 target profiles: no multiple of the vase's 12 stripes, so its color edges fall
    // anywhere between two profiles, not all at the same place.
    synth::SynthParams t{.object = synth::SynthObject::Box,
                         .lines = 241,
                         .points_per_line = 200,
                         .size = kSize,
                         .noise = 0.02,
                         .seed = 3};
    synth::SynthParams s = t;
    s.lines = 229; // other profiles, other samples
    s.points_per_line = 190;
    s.seed = 11;
    ScanPair c{{}, {}, truth};
    for (const synth::SynthObject object : {synth::SynthObject::Box, synth::SynthObject::Vase})
    {
        if (scene == Scene::Vase && object == synth::SynthObject::Box)
            continue;
        t.object = s.object = object;
        const Vec3d offset(
            object == synth::SynthObject::Vase && scene != Scene::Vase ? 1.2 * kSize : 0.0, 0, 0);
        append(c.source, profiles(s, source_from, source_to), offset);
        append(c.target, profiles(t, target_from, target_to), offset);
    }
    place(c.source, truth.inverse());
    return c;
}

} // namespace colorsurf::test
