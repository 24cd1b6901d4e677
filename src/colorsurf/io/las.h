// SPDX-License-Identifier: MIT
// LAS 1.0-1.4 (ASPRS LiDAR exchange format): airborne and terrestrial laser scans (SPEC §1).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/options.h"

#include <cstdint>
#include <filesystem>
#include <string_view>

namespace colorsurf::io
{

/// What a LAS header said, or what write_las wrote (for tests and `info`).
struct LasInfo
{
    int version_minor = 2;           ///< LAS 1.x
    int point_format = 0;            ///< 0-10
    std::uint32_t record_length = 0; ///< bytes per point record (may exceed the format's own)
    std::uint64_t points = 0;        ///< point records the header counts
    Vec3d scale = Vec3d::Zero();
    Vec3d offset = Vec3d::Zero();
};

/// Parses a LAS file (versions 1.0-1.4, point formats 0-10; the waveform packets of formats 4,
/// 5, 9 and 10 and any extra bytes per record are skipped, as are VLRs and EVLRs). World
/// coordinates are X * scale + offset in double; the header offset becomes ScanCloud::origin
/// when the data lies near it (otherwise the usual shift of large coordinates), so a file
/// colorsurf wrote reads back to its own float positions. Kept per point: RGB (16-bit values
/// scaled by >> 8, or taken as they are when no value exceeds 255), intensity (as stored,
/// 0-65535), GPS time (double), scan angle (degrees) and classification; a channel that is 0
/// for every point is left empty. Scan lines: when the scan-direction flag changes anywhere in
/// the file, a line starts wherever it changes; otherwise a line ends at each point whose
/// edge-of-flight-line bit is set; with neither the cloud is one line.
/// LAZ (compressed LAS) is refused with a ParseError that says how to decompress it.
/// \throws ParseError "source: ..." naming the header field or the point (and its byte offset).
ScanCloud read_las(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options = {}, Diagnostics* diagnostics = nullptr,
                   LasInfo* info = nullptr);

/// LAS specifics of write_las.
struct LasWriteOptions
{
    /// -1: chosen from the cloud (LAS 1.2 format 3 with colors and GPS times, 2 with colors, 1
    /// with GPS times, else 0; LAS 1.4 format 7 or 6 when a classification exceeds 31 or a scan
    /// angle is no whole degree in -90..90, which 1.2's records cannot hold). 0-3 write LAS 1.2,
    /// 6-8 LAS 1.4.
    int point_format = -1;
    /// The coordinate step; 0 = las_scale(cloud).
    double scale = 0.0;
};

/// The scale write_las chooses: the smallest power of ten that is at least (the largest
/// |local coordinate|) / 2^30, and at least 1e-9. A coordinate written with it reads back within
/// scale / 2 of its float value (then rounded to float): for the points farthest from the
/// origin that is finer than float's own step, so they come back bit for bit.
double las_scale(const ScanCloud& cloud);

/// Writes LAS: offset = ScanCloud::origin, the scale of LasWriteOptions, every point as a single
/// return. Colors as 16-bit (c * 257), intensity (0..1 values scaled to 0..65535, others
/// rounded and clamped), GPS time, scan angle and classification when the cloud has them. Scan
/// lines: each line's last point has the edge-of-flight-line bit and the scan direction
/// alternates from line to line (a one-line cloud sets neither), so read_las gives the lines
/// back. Normals, sample indices, line breaks and flags are not written.
/// \throws InvalidInput on a point format colorsurf does not write, or a coordinate the scale
/// cannot put in 32 bits.
void write_las(const ScanCloud& cloud, AtomicWriter& out, const WriteOptions& options = {},
               const LasWriteOptions& las = {}, LasInfo* info = nullptr);

} // namespace colorsurf::io
