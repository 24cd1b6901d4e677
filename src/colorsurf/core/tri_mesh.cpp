// SPDX-License-Identifier: MIT
#include "colorsurf/core/tri_mesh.h"

#include "colorsurf/core/error.h"

#include <string>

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

} // namespace colorsurf
