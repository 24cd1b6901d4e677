// SPDX-License-Identifier: MIT
// The data's own scale: scale-dependent defaults (chord height, spacing, radii) derive from it,
// so algorithms do the right thing on scans in any unit.
#pragma once

#include "colorsurf/core/scan_cloud.h"

#include <vector>

namespace colorsurf
{

/// Median distance between consecutive points of the same scan line; 0 when no line has two
/// points. Samples at most ~200k gaps spread over the cloud, so it is cheap on any size.
/// A cloud of one line may be unorganized (file order means nothing): its spacing is the
/// median nearest-neighbour distance instead.
double median_spacing(const ScanCloud& cloud);

/// Median distance from a point to its nearest neighbour, over an evenly spread sample of up to
/// ~20k points.
double median_nearest_distance(const std::vector<Vec3f>& points);

} // namespace colorsurf
