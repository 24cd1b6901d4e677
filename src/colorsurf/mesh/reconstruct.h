// SPDX-License-Identifier: MIT
// A surface through an unorganized cloud (issue 31): CGAL's advancing-front surface
// reconstruction (Cohen-Steiner and Da, 2004) behind colorsurf's plain data. The mesh's vertices
// are the input points themselves, so colors and every channel are carried exactly.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace colorsurf::mesh
{

/// The derived perimeter bound: this many times the points' median nearest-neighbour distance.
/// A triangle of neighbouring samples has a perimeter of 3 to 6 of them; a gap the scanner left
/// (a dropout, an occlusion) is wider and stays open.
inline constexpr double kPerimeterSpacingFactor = 12.0;

struct ReconstructParams
{
    /// Candidate triangles outside the beta wedge whose circumradius exceeds this many times the
    /// surface triangle's are refused (CGAL's radius_ratio_bound): larger fills more, smaller
    /// leaves more boundary.
    double radius_ratio = 5.0;
    double beta_deg = 30.0; ///< half the wedge in which only the radius counts (CGAL's beta, 0.52)
    /// No triangle with a longer perimeter (scan units); 0 = kPerimeterSpacingFactor times the
    /// median nearest-neighbour distance.
    double max_perimeter = 0.0;
};

template <class V>
void visit_params(ReconstructParams& p, V&& v)
{
    v(p.radius_ratio, {.key = "radius_ratio",
                       .help = "Refuse candidates whose radius exceeds this many times their "
                               "neighbour's",
                       .min = 0.0,
                       .min_open = true,
                       .unit = Unit::None,
                       .soft_max = 20});
    v(p.beta_deg, {.key = "beta_deg",
                   .help = "Half the wedge where only the radius counts, degrees",
                   .min = 0.0,
                   .max = 90.0,
                   .min_open = true,
                   .max_open = true,
                   .unit = Unit::Degrees});
    v(p.max_perimeter, {.key = "max_perimeter",
                        .help = "No triangle with a longer perimeter (0: 12 x the spacing)",
                        .min = 0.0,
                        .zero_derived = true,
                        .unit = Unit::Length,
                        .soft_max = 30});
}

struct ReconstructResult
{
    std::vector<Face> faces;     ///< over the input points' indices
    double max_perimeter = 0.0;  ///< the bound used
    std::size_t used_points = 0; ///< points in some face (the rest are left as they are)
    std::size_t components = 0;  ///< vertex-connected pieces of the surface
    std::size_t flipped = 0;     ///< of which were turned to face outwards or the sensor
    bool flat = false;           ///< the points span no volume (all on one plane): no faces
};

/// Whether this build has CGAL, which reconstruct_surface() needs.
bool have_reconstruction();

/// \brief The advancing-front surface through `points` (CGAL 5.5): a 3D Delaunay triangulation
/// of the points, then its facets grown from the most plausible one, a candidate taken when its
/// dihedral angle to the front is within the beta wedge or its radius within radius_ratio of its
/// neighbour's, none longer than max_perimeter round. An orientable surface, possibly with
/// boundary; points it does not reach (outliers, a gap) stay in no face. Duplicate points are
/// one vertex (the first). Points on one plane (no volume) give no face and `flat`. Each piece
/// is turned so that its faces run counter-clockwise seen from outside: a closed piece by the sign
/// of its volume, an open one, when `sensor` is given (local coordinates), by facing it (its
/// area-weighted normals towards the sensor), else by its volume as if it were closed (right for
/// a scan of a solid with a few holes). The faces come sorted, each from its smallest index.
/// \throws InvalidParameter naming ReconstructParams.KEY for a value out of its limits;
/// InvalidInput when built without CGAL (have_reconstruction()); Cancelled from `progress`
/// (between the phases: triangulation, front, faces).
[[nodiscard]] ReconstructResult reconstruct_surface(std::span<const Vec3f> points,
                                                    const ReconstructParams& params = {},
                                                    const Progress* progress = nullptr,
                                                    const std::optional<Vec3f>& sensor = {});

} // namespace colorsurf::mesh
