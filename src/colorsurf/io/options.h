// SPDX-License-Identifier: MIT
// Options and results shared by every reader and writer.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <vector>

namespace colorsurf::io
{

struct ReadOptions
{
    bool lenient = false; ///< skip bad records (counted in Diagnostics) instead of failing
    bool shift_large_coordinates = true; ///< choose ScanCloud::origin when coordinates are large
    const Progress* progress = nullptr;  ///< bytes done / total
};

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

/// What a file holds: points (with lines and channels) and, for mesh formats, triangles
/// indexing those points.
struct Geometry
{
    ScanCloud points;
    std::vector<Face> faces;
};

} // namespace colorsurf::io
