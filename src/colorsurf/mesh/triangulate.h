// SPDX-License-Identifier: MIT
// Scan-line triangulation: a mesh stitched between neighbouring scan lines (SPEC §7,
// thesis 4.2.1).
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace colorsurf::mesh
{

/// The derived limit across lines is this many times the 90th percentile of the distance between
/// neighbouring lines (see TriangulateParams::max_edge): a wider step is a gap, never bridged.
/// The percentile, not the median: quantized depth makes that distance bimodal (one level or
/// the next), and a whole level is no gap.
inline constexpr double kMaxEdgeSpacingFactor = 3.0;
inline constexpr double kAcrossQuantile = 0.9;

enum class Closure
{
    Auto,
    Open,
    Closed,
};

constexpr std::array<EnumWord<Closure>, 3> enum_words(Closure)
{
    return {{{Closure::Auto, "auto", "closed when the scan is rotating, else open"},
             {Closure::Open, "open", "the first and last lines are not joined"},
             {Closure::Closed, "closed",
              "the last line is stitched to the first (a rotating scan's seam)"}}};
}

inline std::string_view to_string(Closure closure)
{
    return to_word(closure);
}

struct TriangulateParams
{
    double max_edge = 0.0; ///< no triangle gets an edge longer than this, finite, >= 0; 0 =
                           ///< derived from the data where the points are: along a line only
                           ///< line breaks stop the mesh (however long a simplified chord is),
                           ///< and across, a triangle's corner on one line may lie at most
                           ///< kMaxEdgeSpacingFactor × the spacing between lines (its
                           ///< kAcrossQuantile) from its edge on the other; in a scanner's
                           ///< frame, that at the corner's range (spacing and noise grow with
                           ///< range)
    Closure closure = Closure::Auto;
    bool organized = true; ///< lines with sample indices (PTX/PCD grids) are stitched by grid
                           ///< cell, so missing samples leave holes
    std::optional<Vec3d> viewpoint; ///< world position the faces should face; unset = the scan
                                    ///< mode's scanner (see triangulate_scan)
};

/// The fields of TriangulateParams (core/params.h).
template <class V>
void visit_params(TriangulateParams& p, V&& v)
{
    v(p.max_edge, {.key = "max_edge",
                   .help = "No edge longer than this (0: along lines only real line breaks stop "
                           "the mesh; across, 3 x the spacing between lines where the points are)",
                   .min = 0.0,
                   .zero_derived = true,
                   .unit = Unit::Length,
                   .soft_max = 20});
    v(p.closure, {.key = "closure",
                  .help = "Join the last line to the first: auto (rotating scans), open, closed"});
    v(p.organized,
      {.key = "organized",
       .help = "Stitch lines with sample indices (PTX/PCD grids) by grid cell, so missing samples "
               "leave holes",
       .flag = "--no-grid",
       .flag_help = "Ignore sample indices (PTX/PCD grids): stitch by shortest diagonal"});
    v(p.viewpoint, {.key = "viewpoint",
                    .help = "World position the faces should face (unset: the scanner the scan "
                            "mode or the file implies)",
                    .unit = Unit::Length});
}

struct TriangulateStats
{
    std::size_t triangles = 0;
    std::size_t strips = 0;             ///< pairs of neighbouring lines stitched
    std::size_t organized_strips = 0;   ///< of which stitched by grid cell
    std::size_t long_edge_skipped = 0;  ///< triangles not made: too long across (a gap)
    std::size_t break_skipped = 0;      ///< triangles not made: across a line break
    std::size_t stray_lines = 0;        ///< lines left out of the strips (see triangulate_scan)
    std::size_t degenerate_skipped = 0; ///< triangles not made: zero area
    std::size_t reversed_lines = 0;     ///< lines running against their predecessor (zigzag)
    double max_edge_along = 0.0;        ///< limits used (infinity = none: only line breaks stop it)
    double max_edge_across = 0.0; ///< at the middle range from the scanner when across_by_range
    bool across_by_range = false; ///< the limit across follows the range (a scanner's frame)
    std::vector<std::pair<double, double>> across_limits; ///< (range, limit) where it changes
    bool closed = false;
    bool flipped = false; ///< the whole mesh was turned to face the viewpoint
    /// How the side the faces face was chosen (see triangulate_scan): "viewpoint",
    /// "translating: ...", "rotating: ...", "scanner: ...", or a rule starting "guess: " when
    /// nothing in the data says where the scanner was
    std::string orientation;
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
/// (points before it fan into it); no triangle spans a line break (ScanCloud::line_break, found
/// with find_line_breaks() when the cloud has none) or is too long across (see max_edge), so
/// gaps and line ends stay open while a simplified run is bridged; runs of fewer than 3 points
/// between breaks are left out; zero-area triangles are skipped; a line running against its
/// predecessor is walked backwards; stray lines (fewer than 3 points, or than 5 % of the median
/// line's) are skipped, so strips join the lines around them; rotating scans are closed
/// last-to-first. Lines whose sample indices rise by one at every step but line breaks (a grid
/// column as scanned, not a simplified line) are stitched cell by cell of the scanner grid (two
/// triangles on the shorter diagonal of each full cell, one for a cell missing one corner), so
/// an R × C grid gives 2 (R-1)(C-1) triangles. No edge is shared by more than two faces; a
/// point where skipped triangles meet from both of its strips may join two fans (a
/// non-manifold vertex; build_half_edge_mesh() splits it, mesh_stats() counts it). All faces are
/// oriented consistently and, as a whole, towards the viewpoint: the parameter, else for
/// translating scans the scanner at -y (SPEC §0), for rotating scans outwards, for others the world
/// origin when it lies outside the scan (a scanner's own frame); else, for a grid with sample
/// indices whose cells turn one way (a range image in the object's frame, as Stanford range_grid
/// files are), the side its column step × row step points to (the range_grid convention: rows
/// run upwards as the scanner saw them; a grid stored with rows downwards, as images are, comes
/// out facing away), and outwards from the centroid otherwise (TriangulateStats::orientation
/// names the rule). Strips run
/// in parallel; the result does not depend on the thread count. \throws InvalidInput for a cloud of
/// one line (an unorganized cloud has no lines to stitch) or bad parameters; Cancelled from
/// `progress`.
[[nodiscard]] TriangulateResult triangulate_scan(const ScanCloud& cloud,
                                                 const TriangulateParams& params = {},
                                                 const Progress* progress = nullptr);

} // namespace colorsurf::mesh
