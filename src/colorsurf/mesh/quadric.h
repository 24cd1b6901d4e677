// SPDX-License-Identifier: MIT
// The quadric math of decimation (mesh/decimate.h, SPEC §10): Garland–Heckbert's quadric of the
// squared distances to planes, and Hoppe's (1999) quadric of position and color; their sums,
// evaluation and minimization. Plain values that know no mesh: decimate() builds one a face and
// sums them a vertex. (One of decimate()'s phases, namespace qem; not an API of its own.)
#pragma once

#include "colorsurf/core/types.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace colorsurf::mesh::qem
{

/// Garland–Heckbert's quadric in N dimensions: error(x) = x'Ax + 2b'x + c, A symmetric and kept
/// as its upper triangle. The geometry quadric is Quadric<3>; with colors, ColorQuadric.
/// `area` is the weight of the faces summed in: error(x) / area is the weighted mean of the
/// squared distances of x to their planes (Quadric::mean_error()), whatever the density.
template <int N>
struct Quadric
{
    using Vec = Eigen::Matrix<double, N, 1>;
    static constexpr int kPacked = N * (N + 1) / 2;
    std::array<double, kPacked> a{}; ///< row by row: (0,0) (0,1) .. (0,N-1) (1,1) ..
    Vec b = Vec::Zero();
    double c = 0.0;
    double area = 0.0; ///< the faces' weights summed (planes added by add_plane() do not count)

    static constexpr int at(int i, int j) { return i * N - i * (i - 1) / 2 + (j - i); } // i <= j

    Quadric& operator+=(const Quadric& o)
    {
        for (int k = 0; k < kPacked; ++k)
            a[k] += o.a[k];
        b += o.b;
        c += o.c;
        area += o.area;
        return *this;
    }
    double trace() const
    {
        double t = 0.0;
        for (int i = 0; i < N; ++i)
            t += a[at(i, i)];
        return t;
    }
    /// error(x), clamped at 0 (rounding may take a sum of squares below it).
    double error(const Vec& x) const
    {
        double e = c;
        for (int i = 0; i < N; ++i)
        {
            double row = 0.5 * a[at(i, i)] * x[i];
            for (int j = i + 1; j < N; ++j)
                row += a[at(i, j)] * x[j];
            e += 2.0 * x[i] * (row + b[i]);
        }
        return std::max(0.0, e);
    }
    /// The minimizer of error(x) + hair |x - pull|^2 by a Cholesky factorization of A + hair I
    /// (positive definite for hair > 0 unless rounding says otherwise: then false).
    bool minimize(double hair, const Vec& pull, Vec& x) const
    {
        double l[N][N], inv[N]; // inv: 1 / l's diagonal (a division each, not each use)
        for (int j = 0; j < N; ++j)
        {
            double d = a[at(j, j)] + hair;
            for (int k = 0; k < j; ++k)
                d -= l[j][k] * l[j][k];
            if (!(d > 0.0))
                return false;
            l[j][j] = std::sqrt(d);
            inv[j] = 1.0 / l[j][j];
            for (int i = j + 1; i < N; ++i)
            {
                double v = a[at(j, i)];
                for (int k = 0; k < j; ++k)
                    v -= l[i][k] * l[j][k];
                l[i][j] = v * inv[j];
            }
        }
        Vec y = hair * pull - b; // L y = rhs, then L' x = y
        for (int i = 0; i < N; ++i)
        {
            for (int k = 0; k < i; ++k)
                y[i] -= l[i][k] * y[k];
            y[i] *= inv[i];
        }
        for (int i = N - 1; i >= 0; --i)
        {
            for (int k = i + 1; k < N; ++k)
                y[i] -= l[k][i] * y[k];
            y[i] *= inv[i];
        }
        x = y;
        return true;
    }
};

/// Hoppe's (1999) quadric of position x and color s (3 + 3): the squared distance of x to a
/// face's plane plus, for each color channel j, (s_j - g_j.x - d_j)^2, the channel's linear
/// interpolation over the face (gradient g_j in the face's plane). Its color block is a multiple
/// of the identity, so it is kept as 23 numbers and minimized by a 3x3 solve (the color at the
/// best position follows), where Garland–Heckbert's 6-D quadric takes 28 numbers and a 6x6 solve.
///   error(x, s) = x'Px + 2x'Gs + area s's + 2 bx.x + 2 bs.s + c, with b = (bx, bs)
struct ColorQuadric
{
    using Vec = Eigen::Matrix<double, 6, 1>;
    static constexpr int at(int i, int j) { return Quadric<3>::at(i, j); }
    std::array<double, 6> a{};                   ///< P, packed as Quadric<3>'s
    Eigen::Matrix3d g = Eigen::Matrix3d::Zero(); ///< G: column j for color channel j
    double area = 0.0;   ///< the color block's scale: the faces' weights summed, as Quadric's
    Vec b = Vec::Zero(); ///< (bx, bs)
    double c = 0.0;

    ColorQuadric& operator+=(const ColorQuadric& o)
    {
        for (int k = 0; k < 6; ++k)
            a[k] += o.a[k];
        g += o.g;
        area += o.area;
        b += o.b;
        c += o.c;
        return *this;
    }
    double trace() const { return a[at(0, 0)] + a[at(1, 1)] + a[at(2, 2)] + 3.0 * area; }
    /// error(z), clamped at 0.
    double error(const Vec& z) const
    {
        const double x0 = z[0], x1 = z[1], x2 = z[2];
        const Vec3d s = z.tail<3>();
        const double px = a[0] * x0 * x0 + a[3] * x1 * x1 + a[5] * x2 * x2 +
                          2.0 * (a[1] * x0 * x1 + a[2] * x0 * x2 + a[4] * x1 * x2);
        const Vec3d gs = g * s;
        const double e = px + 2.0 * (x0 * gs[0] + x1 * gs[1] + x2 * gs[2]) +
                         area * s.squaredNorm() + 2.0 * b.dot(z) + c;
        return std::max(0.0, e);
    }
    /// The minimizer of error(z) + hair |z - pull|^2: the color eliminated (its block is
    /// (area + hair) I), then the 3x3 Schur complement M by an L D L' factorization (false when
    /// M is not positive definite: a pivot of D not > 0). Four divisions, no square root.
    bool minimize(double hair, const Vec& pull, Vec& z) const
    {
        const double w = area + hair;
        if (!(w > 0.0))
            return false;
        const double iw = 1.0 / w;
        const Vec3d bs = b.tail<3>() - hair * pull.tail<3>();
        const Eigen::Matrix3d gw = g * iw;
        const Eigen::Matrix3d ggt = gw * g.transpose();
        const Vec3d r = -(b.head<3>() - hair * pull.head<3>() - gw * bs);
        const double m00 = a[0] + hair - ggt(0, 0), m01 = a[1] - ggt(0, 1), m02 = a[2] - ggt(0, 2),
                     m11 = a[3] + hair - ggt(1, 1), m12 = a[4] - ggt(1, 2),
                     m22 = a[5] + hair - ggt(2, 2);
        if (!(m00 > 0.0))
            return false;
        const double i0 = 1.0 / m00, l10 = m01 * i0, l20 = m02 * i0;
        const double d1 = m11 - l10 * m01;
        if (!(d1 > 0.0))
            return false;
        const double i1 = 1.0 / d1, e21 = m12 - l20 * m01, l21 = e21 * i1;
        const double d2 = m22 - l20 * m02 - l21 * e21;
        if (!(d2 > 0.0))
            return false;
        const double y1 = r[1] - l10 * r[0], y2 = r[2] - l20 * r[0] - l21 * y1;
        const double x2 = y2 / d2, x1 = y1 * i1 - l21 * x2, x0 = r[0] * i0 - l10 * x1 - l20 * x2;
        const Vec3d x(x0, x1, x2);
        if (!x.allFinite())
            return false;
        z.head<3>() = x;
        z.tail<3>() = -(g.transpose() * x + bs) * iw;
        return true;
    }
};

/// An error of quadric q (error(x), summed over its faces with their weights) as the weighted
/// mean of the squared distances to their planes: error / q.area (0 for 0; with no face weight,
/// an error left by the border planes alone is infinite).
template <class Q>
double mean_error(const Q& q, double error)
{
    if (q.area > 0.0)
        return error / q.area;
    return error > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

/// Adds the squared distance to the plane through p with unit normal n (geometry only), times
/// weight, to q (either quadric kind). The plane adds no face weight (`area`).
template <class Q>
void add_plane(Q& q, const Vec3d& p, const Vec3d& n, double weight)
{
    const double d = -n.dot(p);
    for (int i = 0; i < 3; ++i)
        for (int j = i; j < 3; ++j)
            q.a[Q::at(i, j)] += weight * n[i] * n[j];
    q.b.template head<3>() += weight * d * n;
    q.c += weight * d * d;
}

/// The squared distance to the plane of triangle (p, q, r), times weight (0 if degenerate).
Quadric<3> face_quadric(const Vec3d& p, const Vec3d& q, const Vec3d& r, double weight);

/// Hoppe's quadric of triangle (p, q, r), positions and colors (head and tail), times weight
/// (0 if degenerate).
ColorQuadric face_quadric(const ColorQuadric::Vec& p, const ColorQuadric::Vec& q,
                          const ColorQuadric::Vec& r, double weight);

} // namespace colorsurf::mesh::qem
