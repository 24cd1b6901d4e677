// SPDX-License-Identifier: MIT
#include "colorsurf/core/transform.h"

#include "colorsurf/core/error.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>

namespace colorsurf
{

Mat4d pose_matrix(const Vec3d& translation, const Eigen::Quaterniond& rotation)
{
    Mat4d m = Mat4d::Identity();
    m.topLeftCorner<3, 3>() = rotation.normalized().toRotationMatrix();
    m.topRightCorner<3, 1>() = translation;
    return m;
}

bool is_rigid(const Mat4d& m, double tolerance)
{
    if (!m.allFinite() || m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
        return false;
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= tolerance &&
           std::abs(r.determinant() - 1.0) <= tolerance;
}

void check_affine(const Mat4d& m, std::string_view what)
{
    if (!m.allFinite())
        throw InvalidParameter(std::string(what) + " holds a number that is not finite");
    if (m.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
        throw InvalidParameter(std::string(what) +
                               " must end with the row 0 0 0 1 (an affine map; a projective "
                               "matrix does not move a scan)");
    const double det = m.topLeftCorner<3, 3>().determinant();
    if (!(std::abs(det) > 1e-12))
        throw InvalidParameter(std::string(what) + " is singular (determinant of its 3x3 part " +
                               std::to_string(det) + "): it would flatten the scan");
}

namespace
{

/// world' = A·world + t for points stored relative to `origin`; normals by the inverse
/// transpose.
void move_points(std::vector<Vec3f>& positions, std::vector<Vec3f>& normals, Vec3d& origin,
                 const Mat4d& m)
{
    check_affine(m, "the transform");
    const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
    origin = a * origin + m.topRightCorner<3, 1>();
    const Eigen::Matrix3d normal_map = a.inverse().transpose();
    const bool has_normals = !normals.empty();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, positions.size(), 1 << 14),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t i = r.begin(); i != r.end(); ++i)
                          {
                              positions[i] = (a * positions[i].cast<double>()).cast<float>();
                              if (!has_normals)
                                  continue;
                              const Vec3d n = normal_map * normals[i].cast<double>();
                              const double len = n.norm();
                              if (len > 0.0)
                                  normals[i] = (n / len).cast<float>();
                          }
                      });
}

} // namespace

void transform_cloud(ScanCloud& cloud, const Mat4d& m)
{
    move_points(cloud.positions, cloud.normals, cloud.origin, m);
}

void transform_mesh(TriMesh& mesh, const Mat4d& m)
{
    move_points(mesh.positions, mesh.normals, mesh.origin, m);
    if (m.topLeftCorner<3, 3>().determinant() < 0.0)
        for (Face& f : mesh.faces)
            std::swap(f[1], f[2]);
}

ScanCloud merge_clouds(std::span<const ScanCloud> clouds, MergeStats* stats)
{
    ScanCloud out;
    if (clouds.empty())
        return out;
    std::uint64_t total = 0;
    for (const ScanCloud& c : clouds)
        total += c.size();
    require_indexable(total, "the merged clouds' points");

    // A channel is kept when every cloud with points has it.
    constexpr std::size_t kChannels = 256; // every ChannelId (a byte)
    std::array<bool, kChannels> held{}, lacking{};
    std::array<std::string_view, kChannels> names{};
    for (const ScanCloud& c : clouds)
        if (!c.empty())
            visit_channels(
                [&](const ChannelInfo& info, const auto& values)
                {
                    const auto id = static_cast<std::size_t>(info.id);
                    names[id] = info.name;
                    (values.empty() ? lacking : held)[id] = true;
                },
                c);
    auto kept = [&](const ChannelInfo& info)
    {
        const auto id = static_cast<std::size_t>(info.id);
        return held[id] && !lacking[id];
    };
    if (stats)
    {
        stats->dropped_channels.clear();
        for (std::size_t id = 0; id < kChannels; ++id)
            if (held[id] && lacking[id])
                stats->dropped_channels.emplace_back(names[id]);
    }

    out.origin = clouds.front().origin;
    out.mode = clouds.front().mode;
    out.positions.reserve(total);
    for (const ScanCloud& c : clouds)
    {
        if (c.mode != out.mode || (clouds.size() > 1 && c.mode == ScanMode::Rotating))
            out.mode = ScanMode::Unknown;
        if (c.empty())
            continue;
        const auto base = static_cast<std::uint32_t>(out.size());
        const Vec3d shift = c.origin - out.origin;
        for (const Vec3f& p : c.positions)
            out.positions.push_back((shift + p.cast<double>()).cast<float>());
        visit_channels(
            [&](const ChannelInfo& info, auto& to, const auto& from)
            {
                if (info.id != ChannelId::Position && kept(info))
                    to.insert(to.end(), from.begin(), from.end());
            },
            out, c);
        for (std::size_t k = 1; k < c.line_offsets.size(); ++k)
            out.line_offsets.push_back(base + c.line_offsets[k]);
    }
    return out;
}

} // namespace colorsurf
