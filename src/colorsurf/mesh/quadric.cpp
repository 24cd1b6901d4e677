// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/quadric.h"

namespace colorsurf::mesh::qem
{

Quadric<3> face_quadric(const Vec3d& p, const Vec3d& q, const Vec3d& r, double weight)
{
    Quadric<3> out;
    const Vec3d n = (q - p).cross(r - p);
    if (n.norm() > 0.0)
    {
        add_plane(out, p, n.normalized(), weight);
        out.area = weight;
    }
    return out;
}

ColorQuadric face_quadric(const ColorQuadric::Vec& p, const ColorQuadric::Vec& q,
                          const ColorQuadric::Vec& r, double weight)
{
    ColorQuadric out;
    const Vec3d x0 = p.head<3>(), e1 = q.head<3>() - x0, e2 = r.head<3>() - x0;
    const Vec3d n = e1.cross(e2);
    const double nn = n.squaredNorm();
    if (!(nn > 0.0))
        return out;
    add_plane(out, x0, n / std::sqrt(nn), weight);
    const Vec3d along1 = e2.cross(n) / nn, along2 = n.cross(e1) / nn; // g = ds1 along1 + ds2 along2
    for (int j = 0; j < 3; ++j)
    {
        const double s0 = p[3 + j];
        const Vec3d grad = (q[3 + j] - s0) * along1 + (r[3 + j] - s0) * along2;
        const double d = s0 - grad.dot(x0);
        for (int i = 0; i < 3; ++i)
            for (int k = i; k < 3; ++k)
                out.a[ColorQuadric::at(i, k)] += weight * grad[i] * grad[k];
        out.g.col(j) = -weight * grad;
        out.b.head<3>() += weight * d * grad;
        out.b[3 + j] = -weight * d;
        out.c += weight * d * d;
    }
    out.area = weight;
    return out;
}

} // namespace colorsurf::mesh::qem
