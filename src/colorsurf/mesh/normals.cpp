// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/normals.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace colorsurf::mesh
{

namespace
{

// The angle between two vectors, in [0, pi], from y = |u x v| >= 0 and x = u . v, within 1e-5
// rad: atan on [0, 1] by the polynomial of Abramowitz & Stegun 4.4.49, folded by octant.
// Branch-free, so the face loop vectorizes; std::atan2 took half of the vertex normals' time.
float angle_from(float y, float x)
{
    const float ax = std::abs(x);
    const float lo = std::min(ax, y), hi = std::max(ax, y);
    const float t = hi > 0.0f ? lo / hi : 0.0f;
    const float t2 = t * t;
    float a = t * (0.9998660f +
                   t2 * (-0.3302995f + t2 * (0.1801410f + t2 * (-0.0851330f + t2 * 0.0208351f))));
    a = y > ax ? 1.57079633f - a : a;
    return x < 0.0f ? 3.14159265f - a : a;
}

float angle_between(const Vec3f& u, const Vec3f& v)
{
    return angle_from(u.cross(v).norm(), u.dot(v));
}

// A face's unit normal and the weight of each of its corners (0 for a face without area).
struct WeightedFace
{
    Vec3f unit;
    std::array<float, 3> weight;
};

// The power of two that brings the mesh's median edge to about 1 when it lies far from it
// (core/spacing.h, unit_scale): the float squares of the cross products below are 0 or infinite
// for edges below ~1e-10 or above ~1e9. From the first edge of up to 1024 faces spread evenly.
double mesh_unit_scale(const TriMesh& mesh)
{
    const std::size_t step = std::max<std::size_t>(1, mesh.face_count() / 1024);
    std::vector<double> edges;
    for (std::size_t f = 0; f < mesh.face_count(); f += step)
    {
        const Face& t = mesh.faces[f];
        const double l = (mesh.positions[t[1]] - mesh.positions[t[0]]).cast<double>().norm();
        if (l > 0.0)
            edges.push_back(l);
    }
    if (edges.empty())
        return 1.0;
    const auto mid = edges.begin() + std::ptrdiff_t(edges.size() / 2);
    std::nth_element(edges.begin(), mid, edges.end());
    return unit_scale(*mid);
}

// The mesh's positions scaled by `scale` with its faces and normals (what normals are made of).
TriMesh scaled_shape(const TriMesh& mesh, double scale)
{
    TriMesh out;
    out.positions.reserve(mesh.vertex_count());
    for (const Vec3f& p : mesh.positions)
        out.positions.push_back((p.cast<double>() * scale).cast<float>());
    out.faces = mesh.faces;
    out.normals = mesh.normals;
    return out;
}

} // namespace

std::vector<Vec3f> face_normals(const TriMesh& mesh)
{
    validate(mesh);
    // Far from unit scale, those of the mesh seen at unit scale (exact: a power of two).
    if (const double s = mesh_unit_scale(mesh); s != 1.0)
        return face_normals(scaled_shape(mesh, s));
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
    // Far from unit scale, those of the mesh seen at unit scale (exact: a power of two).
    if (const double s = mesh_unit_scale(mesh); s != 1.0)
        return vertex_normals(scaled_shape(mesh, s), weighting);
    const std::size_t nv = mesh.vertex_count();
    // The weights in parallel over the faces (the costly part: a square root and three angles
    // a face), then one ordered pass that adds them up, so the sums do not depend on threads.
    std::vector<WeightedFace> weighted(mesh.face_count());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.face_count(), 8192),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t f = r.begin(); f != r.end(); ++f)
                          {
                              const Face& t = mesh.faces[f];
                              const Vec3f& a = mesh.positions[t[0]];
                              const Vec3f& b = mesh.positions[t[1]];
                              const Vec3f& c = mesh.positions[t[2]];
                              const Vec3f n = (b - a).cross(c - a); // |n| = 2 x area
                              const float len = n.norm();
                              WeightedFace& w = weighted[f];
                              w.unit = len > 0.0f ? Vec3f(n / len) : Vec3f::Zero();
                              switch (weighting)
                              {
                              case NormalWeighting::Unweighted:
                                  w.weight = {1.0f, 1.0f, 1.0f};
                                  break;
                              case NormalWeighting::Area:
                                  w.weight = {len, len, len};
                                  break;
                              case NormalWeighting::Angle:
                                  w.weight = {angle_between(b - a, c - a),
                                              angle_between(c - b, a - b),
                                              angle_between(a - c, b - c)};
                                  break;
                              }
                          }
                      });
    std::vector<Vec3f> sum(nv, Vec3f::Zero());
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        const WeightedFace& w = weighted[f];
        for (int k = 0; k < 3; ++k)
            sum[mesh.faces[f][k]] += w.weight[k] * w.unit;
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
