// SPDX-License-Identifier: MIT
// Hole filling (issue 31): the boundary loops of a mesh, the holes among them up to a size
// (never an open scan's outer border unless asked), each triangulated by Liepa's dynamic program
// (least worst dihedral angle, then least area), refined to the edge length around it, faired
// (bi-Laplacian, the rim and the ring around it fixed) and given the blend of its rim in every
// vertex channel. Liepa, "Filling holes in meshes", SGP 2003.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstdint>
#include <span>
#include <vector>

namespace colorsurf::mesh
{

/// The holes filled when neither max_edges nor max_area is given: loops of up to this many
/// edges (a dropout of some 25 × 25 samples).
inline constexpr std::uint32_t kDefaultHoleEdges = 100;

/// The longest loop of a face-connected piece is its outer border (an open scan's edge, never
/// filled unless asked) when its bounding box spans at least this share of the piece's.
inline constexpr double kBorderSpan = 0.5;

/// Loops of up to this many edges are triangulated by the O(n³) dynamic program at once;
/// longer ones are first cut by their shortest balanced chords.
inline constexpr std::uint32_t kMaxProgramEdges = 300;

struct FillHolesParams
{
    std::uint32_t max_edges = 0; ///< loops of at most this many edges; 0 = kDefaultHoleEdges
                                 ///< unless max_area is given, then no edge limit
    double max_area = 0.0;       ///< holes whose fill has at most this area; 0 = no area limit
    bool watertight = false;     ///< every loop, whatever its size, the outer border too
    bool keep_border = true;     ///< never a piece's outer border (kBorderSpan)
    bool refine = true;          ///< new vertices inside, at the rim's edge length
    bool fair = true;            ///< the new vertices on a smooth surface (bi-Laplacian)
};

/// The fields of FillHolesParams (core/params.h).
template <class V>
void visit_params(FillHolesParams& p, V&& v)
{
    v(p.max_edges, {.key = "max_edges",
                    .help = "Fill holes of at most this many edges (0: 100 unless --max-area "
                            "is given, then no edge limit)",
                    .min = 0.0,
                    .max = 4e9,
                    .zero_derived = true,
                    .applies = "watertight=false",
                    .unit = Unit::Count,
                    .soft_max = 1000});
    v(p.max_area, {.key = "max_area",
                   .help = "Fill holes whose fill has at most this area, in squared scan units "
                           "(0: no area limit)",
                   .min = 0.0,
                   .applies = "watertight=false",
                   .soft_max = 100});
    v(p.watertight, {.key = "watertight",
                     .help = "Close every hole whatever its size, the outer border too (for 3D "
                             "printing); what cannot be closed is reported"});
    v(p.keep_border,
      {.key = "keep_border",
       .help = "Never fill a piece's outer border (its longest loop, when it spans at least half "
               "the piece)",
       .flag = "--fill-border",
       .applies = "watertight=false",
       .flag_help = "Fill a piece's outer border too when it is within the size"});
    v(p.refine, {.key = "refine",
                 .help = "Add vertices inside a fill, at the edge length around it",
                 .flag = "--no-refine",
                 .flag_help = "Only the triangles between the rim's vertices"});
    v(p.fair, {.key = "fair",
               .help = "Fair a fill: its new vertices on the smoothest surface through the rim "
                       "and the ring around it",
               .flag = "--no-fair",
               .flag_help = "Leave a refined fill flat"});
}

/// Why a loop was left open, or that it was filled.
enum class HoleStatus : std::uint8_t
{
    Filled,
    TooLarge,    ///< over max_edges or max_area
    Border,      ///< a piece's outer border (keep_border)
    NonManifold, ///< its border runs through a non-manifold or inconsistently wound edge
    Failed,      ///< no triangulation without an edge the mesh has already
};

constexpr std::array<EnumWord<HoleStatus>, 5> enum_words(HoleStatus)
{
    return {
        {{HoleStatus::Filled, "filled", "closed"},
         {HoleStatus::TooLarge, "too large", "over --max-edges or --max-area"},
         {HoleStatus::Border, "border", "a piece's outer border"},
         {HoleStatus::NonManifold, "non-manifold",
          "its border runs through a non-manifold or inconsistently wound edge"},
         {HoleStatus::Failed, "failed", "no triangulation without an edge the mesh already has"}}};
}

/// One boundary loop in the hole's orientation: vertices[i] -> vertices[i + 1] runs each border
/// edge against its face, so a fill's faces run it that way. A loop through a vertex twice is
/// cut there into simple loops; a loop whose walk met a non-manifold edge is marked.
struct BoundaryLoop
{
    std::vector<std::uint32_t> vertices;
    bool non_manifold = false;
};

/// What became of one loop.
struct HoleReport
{
    std::uint32_t edges = 0;
    double perimeter = 0.0;
    double area = 0.0; ///< of the fill (its triangulation before refinement); 0 if none was made
    HoleStatus status = HoleStatus::Filled;
    std::uint32_t new_vertices = 0;
    std::uint32_t new_faces = 0;
};

struct FillHolesStats
{
    std::size_t holes = 0;                                               ///< boundary loops found
    std::size_t filled = 0;                                              ///< of which closed
    std::size_t too_large = 0, border = 0, non_manifold = 0, failed = 0; ///< left, by why
    std::size_t new_vertices = 0;
    std::size_t new_faces = 0;
    std::size_t fair_fallbacks = 0; ///< fills whose fairing system had no solution: left flat
    std::size_t left() const { return too_large + border + non_manifold + failed; }
};

struct FillHolesResult
{
    FillHolesParams params; ///< resolved (max_edges)
    FillHolesStats stats;
    std::vector<HoleReport> holes; ///< one per loop, in the order found
};

/// The parameters with max_edges resolved (kDefaultHoleEdges when neither size is given).
/// \throws InvalidParameter naming a field out of range.
FillHolesParams resolve(const FillHolesParams& params);

/// \brief The boundary loops of `faces` over `vertex_count` vertices, in the holes' orientation,
/// each simple (phase 1). Faces repeating a vertex are left out.
[[nodiscard]] std::vector<BoundaryLoop> find_boundary_loops(std::span<const Face> faces,
                                                            std::size_t vertex_count);

/// \brief Fills the holes of `mesh` in place (phases: loops, selection, triangulation,
/// refinement, fairing, channels). The vertices keep their indices; the new ones follow them,
/// each channel the harmonic blend of the rim's values (colors and intensity mixed, normals
/// mixed and made unit, flags the bits the whole rim shares), so a rim of one color gives its
/// fill exactly that color. The new faces run each rim edge against its face (the orientation
/// around them), make no edge the mesh has already and no degenerate face. Deterministic.
/// \throws InvalidInput when the mesh does not validate(); InvalidParameter for a parameter out
/// of range; Cancelled through `progress`, leaving the mesh as it was.
FillHolesResult fill_holes(TriMesh& mesh, const FillHolesParams& params,
                           const Progress* progress = nullptr);

} // namespace colorsurf::mesh
