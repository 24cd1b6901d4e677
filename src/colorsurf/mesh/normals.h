// SPDX-License-Identifier: MIT
// Face and vertex normals of a triangle mesh (SPEC §7, thesis eq. 4.22).
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/tri_mesh.h"

#include <string_view>
#include <vector>

namespace colorsurf::mesh
{

enum class NormalWeighting
{
    Unweighted,
    Area,
    Angle,
};

constexpr std::array<EnumWord<NormalWeighting>, 3> enum_words(NormalWeighting)
{
    return {{{NormalWeighting::Unweighted, "unweighted",
              "the mean of the adjacent unit face normals (thesis 4.22)"},
             {NormalWeighting::Area, "area", "each face by its area: robust on uneven meshes"},
             {NormalWeighting::Angle, "angle",
              "each face by its corner angle at the vertex: independent of tessellation"}}};
}

inline std::string_view to_string(NormalWeighting weighting)
{
    return to_word(weighting);
}

/// Unit normal of each face from the cross product (b - a) × (c - a); zero for a zero-area face.
[[nodiscard]] std::vector<Vec3f> face_normals(const TriMesh& mesh);

/// \brief Unit vertex normals: the normalized weighted sum of the adjacent face normals
/// (SPEC §7). A vertex with no face (or only zero-area ones) keeps its normal from
/// mesh.normals if it has one, else gets zero. O(faces), parallel over vertex blocks.
/// \throws InvalidInput when the mesh does not validate().
[[nodiscard]] std::vector<Vec3f> vertex_normals(const TriMesh& mesh,
                                                NormalWeighting weighting = NormalWeighting::Angle);

/// Sets mesh.normals to vertex_normals(mesh, weighting).
void compute_normals(TriMesh& mesh, NormalWeighting weighting = NormalWeighting::Angle);

} // namespace colorsurf::mesh
