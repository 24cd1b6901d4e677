// SPDX-License-Identifier: MIT
// Noise (spike) deletion along scan lines by system judgment (SPEC §3, thesis 3.2.1).
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"

#include <cstddef>
#include <cstdint>

namespace colorsurf::scan
{

struct SpikeParams
{
    double max_angle_deg = 120.0; ///< curvature-angle limit θ_max, degrees in (0, 180]; a spike
                                  ///< that goes out and comes back turns by ~180°
    double max_height = 0.0;      ///< chord-height limit h_max, scan units; 0 = derived where
                                  ///< each point is: the larger of 3 × the local sampling
                                  ///< spacing (sampling_scale: grows with range in a scanner's
                                  ///< frame) and 6 × the mean chord height of the 8 points on
                                  ///< each side (the line's own noise and depth quantization)
                                  ///< and, in a scanner's frame, kDepthNoiseLevels × the typical
                                  ///< depth step there (surface_steps: one disparity level)
    std::uint32_t max_run = 2;    ///< longest run of consecutive spike points judged as one, 1..8
    double return_factor = 2.0;   ///< a run is a spike only if the line comes back: the chord
                                  ///< over it is at most return_factor·(run+1)·local spacing long
};

/// The fields of SpikeParams (core/params.h): keys, help and limits for flags, files, reports.
template <class V>
void visit_params(SpikeParams& p, V&& v)
{
    v(p.max_angle_deg, {.key = "max_angle",
                        .help = "Curvature-angle limit, degrees",
                        .min = 0.0,
                        .max = 180.0,
                        .min_open = true,
                        .unit = Unit::Degrees});
    v(p.max_height, {.key = "max_height",
                     .help = "Chord-height limit, scan units (0: derived per point, see below)",
                     .min = 0.0,
                     .zero_derived = true,
                     .unit = Unit::Length,
                     .soft_max = 20});
    v(p.max_run, {.key = "max_run",
                  .help = "Longest run of spike points judged as one",
                  .min = 1.0,
                  .max = 8.0,
                  .unit = Unit::Count});
    v(p.return_factor, {.key = "return_factor",
                        .help = "The line must come back: the chord over a run of r points is "
                                "at most this x (r + 1) local spacings",
                        .min = 0.0,
                        .min_open = true,
                        .unit = Unit::None,
                        .soft_max = 10});
}

/// The parameters with the data-derived defaults filled in (what remove_spikes() uses).
/// \throws InvalidInput naming the SpikeParams field that is out of range.
SpikeParams resolve(const SpikeParams& params, const ScanCloud& cloud);

struct SpikeResult
{
    Keep keep;                     ///< one flag per point, 0 = spike
    std::size_t single_spikes = 0; ///< runs of one point removed
    std::size_t run_spikes = 0;    ///< runs of two or more points removed
    std::size_t removed = 0;       ///< points removed
    SpikeParams params;            ///< the resolved parameters used
};

/// \brief Finds spikes along each scan line (SPEC §3, thesis 3.2.1).
/// \details With P0 the nearest *kept* predecessor, a run of r <= max_run points P1..Pr before Q
/// is a spike when every point of the run has both a chord height h (distance to the line P0 Q)
/// above h_max and a curvature angle (between P_j - P0 and Q - P_j) above θ_max, and the line
/// comes back (|P0 Q| <= return_factor·(r+1)·local spacing + h_max). r = 1 is the thesis'
/// three-point test; longer runs catch two-point spikes. Both tests must hold (the thesis
/// allows either): a sharp turn within the noise (a zigzag of range noise, one step of quantized
/// depth and back) is no spike, nor is a smooth bump; the return condition keeps real steps and
/// gaps. End points are kept.
/// Lines are independent and judged in parallel; results do not depend on the thread count.
/// Reports to `progress` per block of lines; throws Cancelled once it is cancelled.
[[nodiscard]] SpikeResult remove_spikes(const ScanCloud& cloud, const SpikeParams& params = {},
                                        const Progress* progress = nullptr);

} // namespace colorsurf::scan
