// SPDX-License-Identifier: MIT
// The parameters of the "mesh" step: the scan-line triangulation and the vertex normals.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/mesh/normals.h"
#include "colorsurf/mesh/triangulate.h"

namespace colorsurf::pipeline
{

/// Which vertex normals the mesh step computes: a weighting of mesh::compute_normals, or none.
enum class VertexNormals
{
    Angle,
    Area,
    Unweighted,
    None,
};

constexpr std::array<EnumWord<VertexNormals>, 4> enum_words(VertexNormals)
{
    return {{{VertexNormals::Angle, "angle", "normals weighted by corner angle"},
             {VertexNormals::Area, "area", "normals weighted by face area"},
             {VertexNormals::Unweighted, "unweighted", "the mean of the face normals"},
             {VertexNormals::None, "none", "no vertex normals"}}};
}

/// The mesh step warns when more than this share of the mesh's interior edges fold
/// (mesh::count_folds): the points do not look like a scan grid. Not less: range noise alone
/// folds a scan's mesh at 16 % of its edges when its sigma is the spacing, and at no more than
/// 28 % however large it grows (measured on synth scans), while points in no grid order (random
/// positions with grid indices, a PTX of points spread over kilometres) fold at 54-55 %.
inline constexpr double kFoldWarningShare = 0.35;

struct MeshStepParams
{
    mesh::TriangulateParams triangulation;
    VertexNormals normals = VertexNormals::Angle;
};

template <class V>
void visit_params(MeshStepParams& p, V&& v)
{
    visit_params(p.triangulation, v);
    v(p.normals, {.key = "normals", .help = "Vertex normal weighting"});
}

} // namespace colorsurf::pipeline
