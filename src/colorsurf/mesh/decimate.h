// SPDX-License-Identifier: MIT
// Mesh decimation (SPEC §10, thesis 4.4): Garland–Heckbert edge collapses ordered by quadric
// error, with colors in the quadrics (Hoppe 1999) or the thesis' mean color, and
// never a flipped face, a non-manifold result, a moved border or a degenerate face.
#pragma once

#include "colorsurf/core/color.h"
#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstdint>
#include <optional>

namespace colorsurf::mesh
{

enum class DecimateColor
{
    Quadric,
    Mean,
};

constexpr std::array<EnumWord<DecimateColor>, 2> enum_words(DecimateColor)
{
    return {{{DecimateColor::Quadric, "quadric",
              "position and color in one quadric (Hoppe 1999): color edges stay sharp"},
             {DecimateColor::Mean, "mean",
              "the thesis' rule: geometry alone decides, the merged vertex takes the mean color"}}};
}

struct DecimateParams
{
    std::uint32_t faces = 0; ///< stop at this many faces (0: not a limit)
    double ratio = 0.0;      ///< stop at this fraction of the input's faces (0: not a limit)
    /// No collapse whose error is larger than this, in the mesh's units (0: not a limit). A
    /// collapse's error is the root of the mean squared distance of its target to the planes of
    /// the input faces its two vertices stand for, weighted by their area (their quadric's error
    /// over its area): the same at any density. Where the surface is smooth it moves about that
    /// far (the Hausdorff distance to the input was 1-2.5 times it on a bump, the sample and a
    /// noisy synthetic flowerpot scan); a spike or a fringe, whose faces' planes pass near its
    /// foot, can go for far less than its height. With the color quadrics a color difference counts
    /// as a distance (`color_weight`); a collapse across a color boundary adds the mean rule's
    /// penalty (in squares). Decimation stops when no collapse within it is left, or at
    /// `faces`/`ratio`, whichever comes first.
    double max_error = 0.0;
    /// Garland–Heckbert's virtual pairs, in the one form that keeps the mesh a manifold:
    /// before the collapses, cracks narrower than this are zipped from their tips (a border
    /// vertex's two border neighbours within this distance merge at their midpoint, again from
    /// the merged vertex, nearest first). 0: none. The only change of a border decimation makes.
    double pair_distance = 0.0;
    DecimateColor color = DecimateColor::Quadric;
    /// How much a color difference counts against a distance: a full RGB swing (0..1 a
    /// channel) weighs as this many mean edge lengths.
    double color_weight = 1.0;
    /// With the mean color (`color` Mean), a collapse across a color boundary costs one mean
    /// edge length more (as a distance, added in squares, and counted against `max_error`): it
    /// comes after every collapse that does not, and a boundary vertex merged with one off the
    /// boundary stays as it is. Across = the two colors differ by more than tau in
    /// color_metric (SPEC §5), or only one of the two is on a boundary (a neighbour more than
    /// tau away, or vertex_flag::color_boundary from the scan). The color quadrics keep color
    /// edges without it (with it, they lost geometry for no color), so Quadric ignores it.
    bool color_boundary = true;
    ColorMetric color_metric = ColorMetric::L1;
    double tau = 0.0; ///< 0: default_threshold(color_metric)
    /// World position the mesh was seen from (a scan's sensor): no collapse turns a face that
    /// faces it away from it. Unset: none. No parameter of a file (the step sets it for a scan
    /// seen from its sensor, see pipeline::scan_viewpoint).
    std::optional<Vec3d> viewpoint;
};

/// The fields of DecimateParams (core/params.h).
template <class V>
void visit_params(DecimateParams& p, V&& v)
{
    v(p.faces, {.key = "faces",
                .help = "Target face count (0: none)",
                .max = 4e9,
                .target = true,
                .unit = Unit::Count});
    v(p.ratio, {.key = "ratio",
                .help = "Target fraction of the faces (0: none)",
                .min = 0.0,
                .max = 1.0,
                .target = true,
                .unit = Unit::Fraction});
    v(p.max_error, {.key = "max_error",
                    .help = "Largest error a collapse may make: the root mean squared distance "
                            "to the planes of the faces it merges, in scan units (0: none)",
                    .min = 0.0,
                    .target = true,
                    .unit = Unit::Length,
                    .soft_max = 10});
    v(p.pair_distance,
      {.key = "pair_distance",
       .help = "Zip cracks narrower than this from their tips first (virtual pairs; 0: none)",
       .min = 0.0,
       .unit = Unit::Length,
       .soft_max = 10});
    v(p.color, {.key = "color", .help = "Colors in the quadrics, or the mean of the two"});
    v(p.color_weight, {.key = "color_weight",
                       .help = "Weight of color against geometry, in mean edge lengths",
                       .min = 0.0,
                       .max = 1000.0,
                       .unit = Unit::EdgeLengths,
                       .soft_max = 10});
    visit_color_boundary(p.color_boundary, p.color_metric, p.tau, v);
}

struct DecimateStats
{
    std::size_t collapses = 0;
    std::size_t rejected_topology = 0;  ///< collapses refused by the link condition
    std::size_t rejected_flip = 0;      ///< collapses refused because a face would flip
    std::size_t boundary_collapses = 0; ///< collapses made across a color boundary
    std::size_t locked_vertices = 0;    ///< vertices of non-manifold parts, never moved
    std::size_t kept_faces = 0;         ///< faces of non-manifold parts, kept as they are
    std::size_t zipped_pairs = 0;       ///< crack vertex pairs merged (pair_distance)
    /// The largest error of a collapse made, as DecimateParams::max_error measures it (a
    /// distance; at most max_error when that is set).
    double max_error = 0.0;
    bool reached_target = false; ///< the face target was met (or no target was set)
    /// No collapse turning faces by at most 60 degrees was left before the face target: the
    /// rest turned them by up to 90, none against the surface its corners stand for.
    bool relaxed = false;
};

struct DecimateResult
{
    DecimateParams params;
    DecimateStats stats;
    /// The input vertex each output vertex is, ascending: the birth indices that let every
    /// channel of the kept vertices follow (a scan's lines, sample indices, line breaks).
    std::vector<std::uint32_t> kept;
};

/// The parameters with tau resolved (0: the metric's default).
/// \throws InvalidInput naming the field when no limit is set (faces, ratio and max_error all 0).
DecimateParams resolve(const DecimateParams& params);

/// \brief Decimates `mesh` in place by edge collapses, cheapest first, a pass at a time (each
/// pass takes the cheapest collapses in order, one per vertex, up to as many as would reach the
/// target and 1.5 times the cost of the last of those). Degenerate faces, faces on an edge with
/// more than two faces or oriented against a neighbour are kept unchanged and their vertices
/// locked, as are vertices whose faces make more than one fan. New colors always lie between the
/// colors of the two merged vertices. Vertex channels other than position and color (normals,
/// intensity, flags) are taken from the surviving vertex; normals are recomputed when present.
/// Deterministic. \throws InvalidInput when the mesh does not validate() or a parameter is out of
/// range.
DecimateResult decimate(TriMesh& mesh, const DecimateParams& params,
                        const Progress* progress = nullptr);

} // namespace colorsurf::mesh
