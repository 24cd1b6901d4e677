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
    check_channel_sizes(mesh, "TriMesh", "vertices");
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
    copy_shared_channels(mesh, points);
    mesh.faces = std::move(faces);
    mesh.origin = points.origin;
    return mesh;
}

ScanCloud to_scan_cloud(const TriMesh& mesh)
{
    ScanCloud cloud;
    copy_shared_channels(cloud, mesh);
    cloud.origin = mesh.origin;
    cloud.end_line();
    return cloud;
}

} // namespace colorsurf
