// SPDX-License-Identifier: MIT
// Mesh subdivision (SPEC §9, thesis 4.3.4): the curved edge split from the Volino/Phong vertex
// normals, Loop, and plain midpoints; colors of new vertices interpolated, no T-junctions.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstdint>

namespace colorsurf::mesh
{

enum class SubdivideMethod
{
    Curved,
    Loop,
    Midpoint,
};

constexpr std::array<EnumWord<SubdivideMethod>, 3> enum_words(SubdivideMethod)
{
    return {{{SubdivideMethod::Curved, "curved",
              "a split edge gets a point on the curve its end normals describe"},
             {SubdivideMethod::Loop, "loop",
              "Loop's scheme: every edge split, old vertices moved by Loop's weights"},
             {SubdivideMethod::Midpoint, "midpoint", "a split edge gets its midpoint (flat)"}}};
}

struct SubdivideParams
{
    SubdivideMethod method = SubdivideMethod::Curved;
    double min_edge = 0.0;   ///< split only edges longer than this; 0 = every edge (x4 faces)
    std::uint32_t steps = 1; ///< rounds of splitting
};

/// The fields of SubdivideParams (core/params.h).
template <class V>
void visit_params(SubdivideParams& p, V&& v)
{
    v(p.method, {.key = "method",
                 .help = "Subdivision (curved: on the surface the vertex normals describe)"});
    v(p.min_edge, {.key = "min_edge",
                   .help = "Split only edges longer than this (0: every edge; loop: must be 0)",
                   .min = 0.0,
                   .unit = Unit::Length,
                   .soft_max = 20});
    v(p.steps, {.key = "steps",
                .help = "Rounds of splitting",
                .min = 1.0,
                .max = 8.0,
                .unit = Unit::Count,
                .soft_max = 4});
}

struct SubdivideStats
{
    std::size_t split_edges = 0; ///< in all steps
    std::size_t faces_1to2 = 0, faces_1to3 = 0, faces_1to4 = 0;
    std::size_t border_edges = 0;       ///< of the input: split at their (curved) midpoint too
    std::size_t non_manifold_edges = 0; ///< of the input: split like any edge, counted
};

struct SubdivideResult
{
    SubdivideParams params;
    SubdivideStats stats;
};

/// \throws InvalidInput naming the field out of range (loop with min_edge > 0).
SubdivideParams resolve(const SubdivideParams& params);

/// \brief Subdivides `mesh` in place. A new vertex takes the blend of its edge's ends in every
/// channel (colors and intensity the mean, or Loop's weights for Loop; flags the AND) and lies
/// on no scan line; normals are recomputed when the mesh has them (curved subdivision computes
/// its own from the faces when it has none). Faces are split 1->2, 1->3 or 1->4 by how many of
/// their edges split, so no T-junction is made and closed stays closed. Deterministic.
/// \throws InvalidInput when the mesh does not validate() or a parameter is out of range;
/// TooLarge (naming `steps`) before a step allocates, when the run would make more than
/// kMaxVertices vertices or more faces than memory_limit() holds (core/memory.h; about 64 bytes
/// a face at the peak): with min_edge 0 the whole run is known before the first step.
SubdivideResult subdivide(TriMesh& mesh, const SubdivideParams& params,
                          const Progress* progress = nullptr);

} // namespace colorsurf::mesh
