// SPDX-License-Identifier: MIT
#include "colorsurf/core/tri_mesh.h"

#include "colorsurf/core/error.h"

#include <string>
#include <utility>

namespace colorsurf
{

void validate(const TriMesh& mesh)
{
    const std::size_t n = mesh.vertex_count();
    if (!mesh.colors.empty() && mesh.colors.size() != n)
        throw InvalidInput("TriMesh.colors has " + std::to_string(mesh.colors.size()) +
                           " values for " + std::to_string(n) + " vertices");
    if (!mesh.normals.empty() && mesh.normals.size() != n)
        throw InvalidInput("TriMesh.normals has " + std::to_string(mesh.normals.size()) +
                           " values for " + std::to_string(n) + " vertices");
    for (std::size_t i = 0; i < n; ++i)
        if (!mesh.positions[i].allFinite())
            throw InvalidInput("TriMesh.positions[" + std::to_string(i) + "] is not finite");
    for (std::size_t f = 0; f < mesh.faces.size(); ++f)
        for (auto v : mesh.faces[f])
            if (v >= n)
                throw InvalidInput("TriMesh.faces[" + std::to_string(f) + "] refers to vertex " +
                                   std::to_string(v) + " of " + std::to_string(n));
}

TriMesh to_tri_mesh(const ScanCloud& points, std::vector<Face> faces)
{
    TriMesh mesh;
    mesh.positions = points.positions;
    mesh.colors = points.colors;
    mesh.normals = points.normals;
    mesh.faces = std::move(faces);
    mesh.origin = points.origin;
    return mesh;
}

ScanCloud to_scan_cloud(const TriMesh& mesh)
{
    ScanCloud cloud;
    cloud.positions = mesh.positions;
    cloud.colors = mesh.colors;
    cloud.normals = mesh.normals;
    cloud.origin = mesh.origin;
    cloud.end_line();
    return cloud;
}

} // namespace colorsurf
