// SPDX-License-Identifier: MIT
// The thesis' Fig 6.9 comparison (SPEC §12): the complete data meshed, a plain chord
// simplification and a color-boundary one at the same kept count, each meshed, each measured
// against the scan.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/pipeline/step.h"

#include <string>
#include <vector>

namespace colorsurf::pipeline
{

struct SimplificationComparisonParams
{
    /// The chord tolerance S of the color-boundary simplification, in median point spacings
    /// (the plain one's S is searched for to keep as many points).
    double tolerance_spacings = 0.5;
    /// The kept counts of the two simplifications may differ by this share.
    double count_tolerance = 0.005;
    /// The samples of each simplified mesh besides its vertices (the scan's points are all
    /// taken): enough for the means to three digits.
    mesh::CompareParams compare{.samples = 20'000};
    /// The scan's points the columns are measured against: every k-th, at most this many (the
    /// means and the 95th percentile to about two digits; 0 = all).
    std::uint32_t reference_points = 50'000;
};

/// One column of the figure.
struct ComparedSimplification
{
    std::string name;         ///< "complete data", "plain simplification", ...
    JobState state;           ///< the points kept, meshed
    double tolerance = 0.0;   ///< the chord tolerance S (0 for the complete data)
    double simplify_ms = 0.0; ///< the simplification alone
    double mesh_ms = 0.0;     ///< the triangulation alone
    /// Against the scan's points; not measured for the complete data (its vertices are them).
    /// a_to_b and the color error are the scan's points to the mesh; b_to_a (and so the mean
    /// and Hausdorff distances) go to the nearest of the sampled points, so they grow with
    /// the sampling: compare columns by a_to_b.
    mesh::CompareResult error;
};

/// \brief The three columns of Fig 6.9 on `scan` (a cleaned scan with lines): every point
/// meshed; chord simplification with color boundaries at S = tolerance_spacings × the median
/// spacing; plain chord simplification (no color boundary) at the S, found by bisection, that
/// keeps the same count (within count_tolerance). Each is triangulated by the job's mesh step
/// at its defaults and compared with the scan's points (mesh/metrics: distances and the color
/// error at the closest point).
/// \throws InvalidInput for a scan without lines; Cancelled from `progress`.
std::vector<ComparedSimplification>
compare_simplifications(const ScanCloud& scan, const SimplificationComparisonParams& params = {},
                        const Progress* progress = nullptr);

} // namespace colorsurf::pipeline
