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

/// unit_scale() leaves a cloud whose median spacing is within 2^±kUnitScaleBand as it is.
inline constexpr int kUnitScaleBand = 30;

/// The power of two that brings `length` (a typical distance in some data) to within [1, 2)
/// when it lies beyond 2^±kUnitScaleBand; else 1 (for 0 and a non-finite length too).
double unit_scale(double length);

/// \brief The power of two that brings the cloud's median spacing to within [1, 2), when it lies
/// beyond 2^±kUnitScaleBand (~1e-9 to ~1e9); else 1.
/// \details The scan-line algorithms square distances in float and multiply squares (areas,
/// angles), which leave float's range for spacings far from 1: below ~1e-10 a product of squares
/// is 0, beyond ~1e9 infinite, and every triangle looks degenerate, every limit passes or none
/// does. Run on the cloud scaled by this (scaled(): a power of two, exact in float), such an
/// algorithm sees the scan as at unit scale, and its faces and flags are those of the scan at any
/// unit.
double unit_scale(const ScanCloud& cloud);

/// `cloud` with its positions and origin multiplied by `scale` (a power of two: exact, while
/// the products stay within float's range), every other channel as it is; the world scales
/// with it, so a scanner's position in the world (scanner_position()) scales too.
[[nodiscard]] ScanCloud scaled(const ScanCloud& cloud, double scale);

} // namespace colorsurf
