// SPDX-License-Identifier: MIT
// A scan split into patches that each make one surface: no patch spans a line break (missing
// samples, a depth jump along a line) or a jump between lines (issue 26: one surface over a
// depth frame bridged every jump, max error 1.46 m).
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <cstdint>
#include <vector>

namespace colorsurf::fit
{

/// Runs of neighbouring lines further apart than this many times the scan's typical distance
/// between neighbouring lines (the median over all pairs of runs) lie on different surfaces;
/// seen from a sensor (surface_steps), further apart across the ray than this many spacings
/// there, or seen edge-on (a step no surface at up to kMaxIncidenceDeg makes).
inline constexpr double kPatchJumpFactor = 3.0;

/// In an organized scan the ends of a patch's runs lie within this share of its first run's
/// sample range from that run's ends: the patch is resampled by sample index over one range, and
/// a shorter row repeats its end point over the columns it misses.
inline constexpr double kPatchEndShare = 0.05;
/// In a scan without sample indices a patch's runs have at most this many times as many points
/// as its first run, or a this-many-th (short lines, an object's ears, make a patch of their own).
inline constexpr double kPatchLengthRatio = 2.0;

/// An organized scan's line break over at most this many missing samples, whose ends lie about
/// as far apart as the samples around them step, is bridged (a dropout, not a jump).
inline constexpr std::uint32_t kPatchBridgeSamples = 12;

/// One patch: a run of each of consecutive lines, [begin, end) point ranges in line order.
struct ScanPatch
{
    std::vector<std::pair<std::uint32_t, std::uint32_t>> runs;
    std::size_t points() const
    {
        std::size_t n = 0;
        for (const auto& [b, e] : runs)
            n += e - b;
        return n;
    }
};

struct ScanPatches
{
    std::vector<ScanPatch> patches;  ///< in the order of their first line
    std::size_t skipped_points = 0;  ///< in runs or patches too small for a surface
    std::size_t skipped_patches = 0; ///< patches of fewer than min_runs runs
    double across = 0.0; ///< the typical distance between neighbouring lines (seen from a
                         ///< sensor: across the ray, in spacings)
};

/// \brief Splits a scan into patches (SPEC §6 beyond the thesis): each line is cut at its line
/// breaks (ScanCloud::line_break, found when absent; dropouts bridged, kPatchBridgeSamples) into
/// runs; runs of fewer than `min_run`
/// points are left out. A run joins the patch of the run of the line before that it overlaps
/// most (the same sample indices for an organized scan, else the nearest points), unless the
/// two lie more than kPatchJumpFactor × the typical distance between lines apart (a depth jump
/// between lines), that patch already took a run of this line, or (organized) the run's sample
/// range's ends lie off the patch's (kPatchEndShare; else its length differs, kPatchLengthRatio);
/// otherwise it starts a patch, so short lines (an object's ears) make a patch of their own.
/// Patches of fewer than `min_runs` runs are left out. Deterministic.
ScanPatches scan_patches(const ScanCloud& cloud, std::size_t min_run, std::size_t min_runs);

} // namespace colorsurf::fit
