// SPDX-License-Identifier: MIT
// Scan-line triangulation: a mesh stitched between neighbouring scan lines (SPEC §7,
// thesis 4.2.1).
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstddef>
#include <optional>
#include <string_view>

namespace colorsurf::mesh
{

/// The derived edge limits are this many spacings (see TriangulateParams::max_edge): a wider
/// step is a gap, never bridged.
inline constexpr double kMaxEdgeSpacingFactor = 5.0;

enum class Closure
{
    Auto,   ///< closed when the scan is rotating (ScanCloud::mode), else open
    Open,   ///< the first and last lines are not joined
    Closed, ///< the last line is stitched to the first (a rotating scan's seam)
};

std::string_view to_string(Closure closure);

struct TriangulateParams
{
    double max_edge = 0.0; ///< no triangle gets an edge longer than this, finite, >= 0; 0 =
                           ///< derived: kMaxEdgeSpacingFactor × the spacing along lines (its
                           ///< 90th percentile, so a simplified line's long chords are not
                           ///< gaps) for edges along a line, and × the median spacing across
                           ///< lines (at least 2 × the along spacing) for the others
    Closure closure = Closure::Auto;
    bool organized = true; ///< lines with sample indices (PTX/PCD grids) are stitched by grid
                           ///< cell, so missing samples leave holes
    std::optional<Vec3d> viewpoint; ///< world position the faces should face; unset = the scan
                                    ///< mode's scanner (see triangulate_scan)
};

struct TriangulateStats
{
    std::size_t triangles = 0;
    std::size_t strips = 0;             ///< pairs of neighbouring lines stitched
    std::size_t organized_strips = 0;   ///< of which stitched by grid cell
    std::size_t long_edge_skipped = 0;  ///< triangles not made: an edge over the limit (a gap)
    std::size_t degenerate_skipped = 0; ///< triangles not made: zero area
    std::size_t reversed_lines = 0;     ///< lines running against their predecessor (zigzag)
    double max_edge_along = 0.0;        ///< limits used (infinity = none)
    double max_edge_across = 0.0;
    bool closed = false;
    bool flipped = false; ///< the whole mesh was turned to face the viewpoint
};

struct TriangulateResult
{
    TriMesh mesh; ///< vertex i is point i of the cloud (color, normal, origin); unused points stay
    TriangulateStats stats;
};

/// \brief Triangulates a scan between each pair of neighbouring scan lines (SPEC §7).
/// \details Between lines p and q the shortest diagonal advances: from (p_i, q_j) the triangle
/// (p_i, q_j+1, q_j) is made when |p_i q_j+1| <= |p_i+1 q_j|, else (p_i, p_i+1, q_j); the ends
/// close with fans. Beyond the thesis: the walk starts at the closest pair of the lines' starts
/// (points before it fan into it); no triangle with an edge over the limit is made, so gaps
/// and line ends stay open; zero-area triangles are skipped; a line running against its
/// predecessor is walked backwards; rotating scans are closed last-to-first. Lines with
/// strictly increasing sample indices, most of them consecutive (a grid column, not a simplified
/// line), are stitched cell by cell of the scanner grid (two
/// triangles on the shorter diagonal of each full cell, one for a cell missing one corner), so
/// an R × C grid gives 2 (R-1)(C-1) triangles. No edge is shared by more than two faces; a
/// point where skipped triangles meet from both of its strips may join two fans (a
/// non-manifold vertex; build_half_edge_mesh() splits it, mesh_stats() counts it). All faces are
/// oriented consistently and, as a whole, towards the viewpoint: the parameter, else for
/// translating scans the scanner at -y (SPEC §0), for rotating scans outwards, for others the world
/// origin when it lies outside the scan (a scanner's own frame) and outwards otherwise. Strips run
/// in parallel; the result does not depend on the thread count. \throws InvalidInput for a cloud of
/// one line (an unorganized cloud has no lines to stitch) or bad parameters; Cancelled from
/// `progress`.
[[nodiscard]] TriangulateResult triangulate_scan(const ScanCloud& cloud,
                                                 const TriangulateParams& params = {},
                                                 const Progress* progress = nullptr);

} // namespace colorsurf::mesh
