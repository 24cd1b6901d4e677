// SPDX-License-Identifier: MIT
// Color boundaries along scan lines: the points every simplifier must keep (SPEC §5, thesis 3.4).
#pragma once

#include "colorsurf/core/color.h"
#include "colorsurf/core/params.h"
#include "colorsurf/core/scan_cloud.h"

#include <array>

namespace colorsurf::scan
{

struct ColorBoundaryParams
{
    bool enabled = true;
    ColorMetric metric = ColorMetric::L1;
    double threshold = 0.0;    ///< tau, finite, >= 0; 0 = the metric's default_threshold()
    bool across_lines = false; ///< also compare each point with the nearest sample of the
                               ///< neighbouring lines (see color_boundaries())
};

/// The fields of ColorBoundaryParams (core/params.h), as simplify's flags and keys spell them.
template <class V>
void visit_params(ColorBoundaryParams& p, V&& v)
{
    visit_color_boundary(p.enabled, p.metric, p.threshold, v);
    v(p.across_lines, {.key = "across_lines",
                       .help = "Also find boundaries between lines",
                       .applies = "color_boundary=true"});
}

/// \brief Marks color-boundary points (SPEC §5, thesis 3.4.1).
/// \details Adjacent points on a line whose color distance exceeds tau (strictly) are both
/// boundary points; the last point of a line and the first of the next are not adjacent.
/// With across_lines, each point is also paired with its nearest point of the previous and of
/// the next line (for rotating scans with >= 3 lines the last line neighbours the first), and
/// each point of those lines with its nearest point here; both points of a pair whose colors
/// differ by more than tau are boundary points. "Nearest" is by sample_index when both lines
/// have non-decreasing indices, else by proportional position (point j of n pairs with
/// round(j (m - 1) / (n - 1)) of m). Lines run in parallel; the mask is the same for any thread
/// count. O(n) (ΔE: one Lab conversion per run of equal colors).
/// \return One flag per point, 1 = boundary (all zeros when disabled or the cloud has no colors).
/// \throws InvalidInput on a negative or non-finite threshold (naming
/// `ColorBoundaryParams.threshold`), an unknown metric, or a cloud that fails validate().
[[nodiscard]] Mask color_boundaries(const ScanCloud& cloud, const ColorBoundaryParams& params = {});

} // namespace colorsurf::scan
