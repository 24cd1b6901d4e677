// SPDX-License-Identifier: MIT
// The ICP benchmark's input (issue 31), shared by ours and the peers': a turntable scan of the
// box with the vase beside it (each alone leaves a motion free: see tests/align/icp_test.cpp),
// about 200k points, cut into two partial scans of which 60 % of each lies in the other, sampled
// apart (other profiles, other noise); the source moved off by 10 degrees and 5 % of the size.
// Accuracy is measured the same way for every registration: the rotation and translation error
// against the truth, and the RMS distance of the moved source to the true surfaces.
#pragma once

#include "colorsurf/align/icp.h"
#include "colorsurf/io/io.h"
#include "colorsurf/synth/synth.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace colorsurf::bench
{

struct IcpCase
{
    ScanCloud source, target;
    Mat4d truth; ///< maps the source onto the target
    synth::SynthParams box, vase;
    Vec3d vase_offset;
    double size = 100.0;
    /// The schedule every registration runs: correspondence distances from coarse to fine, and
    /// the voxel of each level (0 = every point).
    std::vector<double> distances, voxels;
};

inline Mat4d icp_motion(double degrees, const Vec3d& axis, const Vec3d& translation)
{
    Mat4d m = Mat4d::Identity();
    m.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
    m.topRightCorner<3, 1>() = translation;
    return m;
}

namespace detail
{
inline void append_profiles(ScanCloud& out, const synth::SynthParams& params, double from,
                            double to, const Vec3d& offset)
{
    const ScanCloud cloud = synth::synthesize(params).cloud;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const double angle = 360.0 * double(k) / double(params.lines);
        if (angle < from || angle >= to)
            continue;
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
        {
            out.positions.push_back(cloud.positions[i] + offset.cast<float>());
            out.colors.push_back(cloud.colors[i]);
        }
        out.end_line();
    }
}
} // namespace detail

inline const IcpCase& icp_case()
{
    static const IcpCase c = []
    {
        IcpCase r;
        // Each part covers A degrees with 2A - 360 = 0.6 A: A = 257.1, the overlap 154.3.
        const double a = 360.0 / 1.4;
        r.box = {.object = synth::SynthObject::Box,
                 .lines = 353,
                 .points_per_line = 330,
                 .size = r.size,
                 .noise = 0.02,
                 .seed = 3};
        r.vase = r.box;
        r.vase.object = synth::SynthObject::Vase;
        r.vase_offset = Vec3d(1.2 * r.size, 0, 0);
        synth::SynthParams sb = r.box, sv = r.vase;
        sb.lines = sv.lines = 347;
        sb.points_per_line = sv.points_per_line = 320;
        sb.seed = sv.seed = 11;
        detail::append_profiles(r.target, r.box, 0, a, Vec3d::Zero());
        detail::append_profiles(r.target, r.vase, 0, a, r.vase_offset);
        detail::append_profiles(r.source, sb, 360 - a, 360, Vec3d::Zero());
        detail::append_profiles(r.source, sv, 360 - a, 360, r.vase_offset);
        r.truth = icp_motion(10.0, Vec3d(1, 2, 3), 0.05 * r.size * Vec3d(1, -1, 0.5).normalized());
        const Mat4d inverse = r.truth.inverse();
        for (Vec3f& p : r.source.positions)
            p = (inverse * p.cast<double>().homogeneous()).head<3>().cast<float>();
        // Our defaults on this input, written out for the peers.
        const align::IcpResult ours = align::register_icp(r.source, r.target);
        for (const align::IcpLevel& l : ours.levels)
        {
            r.distances.push_back(l.distance);
            r.voxels.push_back(&l == &ours.levels.back() ? 0.0 : l.voxel);
        }
        return r;
    }();
    return c;
}

struct IcpAccuracy
{
    double degrees = 0.0, translation = 0.0, rms = 0.0;
};

/// How far `estimate` is from the truth, and the RMS distance of the source it moves to the true
/// surfaces (every 8th point).
inline IcpAccuracy icp_accuracy(const Mat4d& estimate)
{
    const IcpCase& c = icp_case();
    const align::PoseError e = align::pose_error(estimate, c.truth);
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < c.source.size(); i += 8)
    {
        const Vec3d p = (estimate * c.source.positions[i].cast<double>().homogeneous()).head<3>();
        const double d = std::min(synth::surface_distance(c.box, p),
                                  synth::surface_distance(c.vase, p - c.vase_offset));
        sum += d * d;
        ++n;
    }
    return {e.degrees, e.translation, std::sqrt(sum / double(n))};
}

/// The two scans as binary PLY files (for the peers' readers and command lines) and the truth as
/// a 4x4 text matrix, written once into `dir`.
inline void write_icp_case(const std::filesystem::path& dir)
{
    std::filesystem::create_directories(dir);
    const IcpCase& c = icp_case();
    io::write_scan(c.source, dir / "icp_source.ply");
    io::write_scan(c.target, dir / "icp_target.ply");
    std::ofstream truth(dir / "icp_truth.txt");
    truth.precision(17);
    for (int r = 0; r < 4; ++r)
        truth << c.truth(r, 0) << ' ' << c.truth(r, 1) << ' ' << c.truth(r, 2) << ' '
              << c.truth(r, 3) << '\n';
}

} // namespace colorsurf::bench
