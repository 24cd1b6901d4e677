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
    return {{{VertexNormals::Angle, "angle"},
             {VertexNormals::Area, "area"},
             {VertexNormals::Unweighted, "unweighted"},
             {VertexNormals::None, "none"}}};
}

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
