// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/normals.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace colorsurf::mesh
{

namespace
{

// Angle between unit-free vectors u and v, robust near 0 and pi (atan2 of |u×v| and u·v).
float angle_between(const Vec3f& u, const Vec3f& v)
{
    return std::atan2(u.cross(v).norm(), u.dot(v));
}

} // namespace

std::vector<Vec3f> face_normals(const TriMesh& mesh)
{
    validate(mesh);
    std::vector<Vec3f> normals(mesh.face_count());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t f = r.begin(); f != r.end(); ++f)
                          {
                              const Face& t = mesh.faces[f];
                              const Vec3f& a = mesh.positions[t[0]];
                              const Vec3f n =
                                  (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);
                              const float len = n.norm();
                              normals[f] = len > 0.0f ? Vec3f(n / len) : Vec3f::Zero();
                          }
                      });
    return normals;
}

std::vector<Vec3f> vertex_normals(const TriMesh& mesh, NormalWeighting weighting)
{
    validate(mesh);
    const std::size_t nv = mesh.vertex_count();
    // Scatter the weighted face normals onto their corners. One pass over the faces; a
    // vertex-parallel gather would need the vertex-face incidence first, which costs more
    // than this pass.
    std::vector<Vec3f> sum(nv, Vec3f::Zero());
    for (const Face& t : mesh.faces)
    {
        const Vec3f& a = mesh.positions[t[0]];
        const Vec3f& b = mesh.positions[t[1]];
        const Vec3f& c = mesh.positions[t[2]];
        const Vec3f n = (b - a).cross(c - a); // |n| = 2 × area
        const float len = n.norm();
        if (!(len > 0.0f))
            continue;
        switch (weighting)
        {
        case NormalWeighting::Unweighted:
            for (auto v : t)
                sum[v] += n / len;
            break;
        case NormalWeighting::Area:
            for (auto v : t)
                sum[v] += n;
            break;
        case NormalWeighting::Angle:
        {
            const Vec3f unit = n / len;
            sum[t[0]] += angle_between(b - a, c - a) * unit;
            sum[t[1]] += angle_between(c - b, a - b) * unit;
            sum[t[2]] += angle_between(a - c, b - c) * unit;
            break;
        }
        }
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 8192),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                          {
                              const float len = sum[v].norm();
                              if (len > 0.0f)
                                  sum[v] /= len;
                              else if (mesh.has_normals())
                                  sum[v] = mesh.normals[v];
                          }
                      });
    return sum;
}

void compute_normals(TriMesh& mesh, NormalWeighting weighting)
{
    mesh.normals = vertex_normals(mesh, weighting);
}

} // namespace colorsurf::mesh
