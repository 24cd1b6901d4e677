// SPDX-License-Identifier: MIT
// Options and results shared by every reader and writer.
#pragma once

#include "colorsurf/core/bspline.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace colorsurf::io
{

struct ReadOptions
{
    bool lenient = false; ///< skip bad records (counted in Diagnostics) instead of failing
    bool shift_large_coordinates = true; ///< choose ScanCloud::origin when coordinates are large
    const Progress* progress = nullptr;  ///< bytes done / total
    /// PCD: move the points by the file's VIEWPOINT (rotate, then translate), as colorsurf did
    /// before. By default points stay as stored, as PCL and CloudCompare keep them, and the
    /// VIEWPOINT is only reported (Geometry::viewpoint).
    bool apply_viewpoint = false;
    /// Data that a file stores in fewer bytes than it decodes to (PCD binary_compressed, glTF
    /// meshes instanced by several nodes) may decode to this many times the file's bytes, or
    /// to decoded_bytes_floor, whichever is more; beyond that the read fails before allocating
    /// (a decompression bomb). CLI: --max-expansion.
    double max_expansion = 32;
    std::uint64_t decoded_bytes_floor = std::uint64_t{256} << 20; ///< any file may decode to this
};

/// The decoded bytes a file of `file_bytes` may produce under `options`.
inline std::uint64_t decoded_size_limit(std::uint64_t file_bytes, const ReadOptions& options)
{
    const double limit = options.max_expansion * static_cast<double>(file_bytes);
    return limit >= 1.8e19
               ? UINT64_MAX
               : std::max(options.decoded_bytes_floor, static_cast<std::uint64_t>(limit));
}

enum class Encoding
{
    Default, ///< the format's best: binary where it has one
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
};

struct WriteOptions
{
    Encoding encoding = Encoding::Default;
    const Progress* progress = nullptr; ///< points done / total
};

/// The pose of the sensor that took a scan, as a file stores it (PCD VIEWPOINT): sensor frame to
/// the points' frame, rotation first.
struct Viewpoint
{
    Vec3d origin = Vec3d::Zero();                                    ///< sensor position
    Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity(); ///< unit length
    bool applied = false; ///< the points were moved by it (ReadOptions::apply_viewpoint)
};

/// What a file holds: points (with lines and channels) and, for mesh formats, triangles
/// indexing those points; for CAD formats, curves and surfaces.
struct Geometry
{
    ScanCloud points;
    std::vector<Face> faces;
    std::vector<BSplineCurve> curves;
    std::vector<BSplineSurface> surfaces;
    std::optional<Viewpoint> viewpoint; ///< a sensor pose other than the identity, when the file
                                        ///< has one
};

/// What a writer is given, borrowed: the points, the faces over them, curves and surfaces.
struct GeometryView
{
    const ScanCloud& points;
    std::span<const Face> faces = {};
    std::span<const BSplineCurve> curves = {};
    std::span<const BSplineSurface> surfaces = {};

    GeometryView(const ScanCloud& p, std::span<const Face> f = {},
                 std::span<const BSplineCurve> c = {}, std::span<const BSplineSurface> s = {})
        : points(p)
        , faces(f)
        , curves(c)
        , surfaces(s)
    {
    }
    GeometryView(const Geometry& g) // NOLINT: a Geometry is written as what it holds
        : GeometryView(g.points, g.faces, g.curves, g.surfaces)
    {
    }
};

} // namespace colorsurf::io
