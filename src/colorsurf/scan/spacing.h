// SPDX-License-Identifier: MIT
// The data's own scale: scale-dependent defaults (chord height, spacing, radii) derive from it,
// so algorithms do the right thing on scans in any unit.
#pragma once

#include "colorsurf/core/scan_cloud.h"

namespace colorsurf::scan
{

/// Median distance between consecutive points of the same scan line; 0 when no line has two
/// points. Samples at most ~200k gaps spread over the cloud, so it is cheap on any size.
double median_spacing(const ScanCloud& cloud);

} // namespace colorsurf::scan
