// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/decimate.h"

#include "colorsurf/core/channels.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/huge_pages.h"
#include "colorsurf/mesh/normals.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <iterator>
#include <queue>
#include <span>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <type_traits>
#include <utility>
#include <vector>

namespace colorsurf::mesh
{

DecimateParams resolve(const DecimateParams& params)
{
    DecimateParams p = params;
    check_param_limits(p, "DecimateParams");
    if (p.faces == 0 && p.ratio == 0.0 && p.max_error == 0.0)
        throw InvalidInput("DecimateParams: set faces, ratio or max_error (all are 0: nothing "
                           "says where to stop)");
    if (p.tau == 0.0)
        p.tau = default_threshold(p.color_metric);
    return p;
}

namespace
{

constexpr double kBoundaryWeight = 100.0; // a border edge's plane weighs as 200 of its faces
// A collapse may turn a face by at most acos(kMinCos) = 60 degrees: a stricter test than "no
// flip", since turns add up over collapses (at 90 degrees, a sphere cut to 100 faces showed a
// face standing on its edge).
constexpr double kMinCos = 0.5;
// When no collapse within that is left and a face target is not reached (a noisy, holey depth
// frame stopped at 4.5 % where 2 % was asked), the rest may turn faces by up to 90 degrees,
// and none may turn its back on the surface its corners stand for (flips()).
constexpr double kRelaxedMinCos = 0.0;
// A region of the input whose normals sum to this fraction of their lengths is about flat.
constexpr double kFlat = 0.5;

// Garland–Heckbert's quadric in N dimensions: error(x) = x'Ax + 2b'x + c, A symmetric and
// kept as its upper triangle. The geometry quadric (N = 3); with colors, ColorQuadric.
template <int N>
struct Quadric
{
    using Vec = Eigen::Matrix<double, N, 1>;
    static constexpr int kPacked = N * (N + 1) / 2;
    std::array<double, kPacked> a{}; // row by row: (0,0) (0,1) .. (0,N-1) (1,1) ..
    Vec b = Vec::Zero();
    double c = 0.0;

    static constexpr int at(int i, int j) { return i * N - i * (i - 1) / 2 + (j - i); } // i <= j

    Quadric& operator+=(const Quadric& o)
    {
        for (int k = 0; k < kPacked; ++k)
            a[k] += o.a[k];
        b += o.b;
        c += o.c;
        return *this;
    }
    double trace() const
    {
        double t = 0.0;
        for (int i = 0; i < N; ++i)
            t += a[at(i, i)];
        return t;
    }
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
    // The minimizer of error(x) + hair |x - pull|^2 by a Cholesky factorization of A + hair I
    // (positive definite for hair > 0 unless rounding says otherwise: then false).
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

// The squared distance to the plane through p with unit normal n (geometry only), times weight,
// added to q (either quadric kind).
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

// The squared distance to the plane of triangle (p, q, r), times weight.
Quadric<3> face_quadric(const Vec3d& p, const Vec3d& q, const Vec3d& r, double weight)
{
    Quadric<3> out;
    const Vec3d n = (q - p).cross(r - p);
    if (n.norm() > 0.0)
        add_plane(out, p, n.normalized(), weight);
    return out;
}

// Hoppe's (1999) quadric of position x and color s (3 + 3): the squared distance of x to a
// face's plane plus, for each color channel j, (s_j - g_j.x - d_j)^2, the channel's linear
// interpolation over the face (gradient g_j in the face's plane). Its color block is a multiple
// of the identity, so it is kept as 23 numbers and minimized by a 3x3 solve (the color at the
// best position follows), where Garland-Heckbert's 6-D quadric takes 28 numbers and a 6x6 solve.
//   error(x, s) = x'Px + 2x'Gs + area s's + 2 bx.x + 2 bs.s + c, with b = (bx, bs)
struct ColorQuadric
{
    using Vec = Eigen::Matrix<double, 6, 1>;
    static constexpr int at(int i, int j) { return Quadric<3>::at(i, j); }
    std::array<double, 6> a{};                   // P, packed as Quadric<3>'s
    Eigen::Matrix3d g = Eigen::Matrix3d::Zero(); // G: column j for color channel j
    double area = 0.0;                           // the color block's scale
    Vec b = Vec::Zero();                         // (bx, bs)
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
    // The minimizer of error(z) + hair |z - pull|^2: the color eliminated (its block is
    // (area + hair) I), then the 3x3 Schur complement M by an L D L' factorization (false when
    // M is not positive definite: a pivot of D not > 0). Four divisions, no square root.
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

// Hoppe's quadric of triangle (p, q, r), positions and colors (head and tail), times weight.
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

// A face naming one vertex twice (the input's: decimation makes none).
bool degenerate(const Face& t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

// The mean of two colors, rounded half up (the thesis' rule for a merged vertex).
Rgb8 mean_color(const Rgb8& a, const Rgb8& b)
{
    auto mean = [](std::uint8_t p, std::uint8_t q)
    { return static_cast<std::uint8_t>((unsigned(p) + unsigned(q) + 1) / 2); };
    return {mean(a.r, b.r), mean(a.g, b.g), mean(a.b, b.b)};
}

// Twice the area of triangle (a, b, c) along its normal, in double.
Vec3d face_normal(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    const Vec3d p = a.cast<double>();
    return (b.cast<double>() - p).cross(c.cast<double>() - p);
}

// The faces of a decimation and, for each vertex, the list of its live faces (in `pool`, from
// first[v], count[v] long). A merged vertex's new list goes to the end of the pool (or to the part
// of it set aside for a run of collapses side by side); the pool is compacted between passes when
// it holds more than three times the live entries.
struct Fans
{
    std::vector<Face, HugePageAllocator<Face>> faces; // a collapsed face has faces[f][0] == kDead
    std::vector<std::uint32_t> first, count;
    std::vector<std::uint32_t, HugePageAllocator<std::uint32_t>> pool;
    std::size_t live_entries = 0; // sum of count

    static constexpr std::uint32_t kDead = ~std::uint32_t(0);

    std::span<const std::uint32_t> of(std::uint32_t v) const
    {
        return {pool.data() + first[v], count[v]};
    }
    static bool has(const Face& t, std::uint32_t v) { return t[0] == v || t[1] == v || t[2] == v; }
    // The two vertices after v in face t, counter-clockwise: t = (v, next, prev).
    static std::array<std::uint32_t, 2> after(const Face& t, std::uint32_t v)
    {
        const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        return {t[(k + 1) % 3], t[(k + 2) % 3]};
    }
    // The next and prev vertices of v's faces, face by face (into the caller's scratch).
    void around(std::uint32_t v, std::vector<std::uint32_t>& nexts,
                std::vector<std::uint32_t>& prevs) const
    {
        nexts.clear();
        prevs.clear();
        for (const std::uint32_t f : of(v))
        {
            const auto [next, prev] = after(faces[f], v);
            nexts.push_back(next);
            prevs.push_back(prev);
        }
    }
    // How many of a's faces hold b (two on an inner edge, one on a border edge).
    std::uint32_t edge_faces(std::uint32_t a, std::uint32_t b) const
    {
        std::uint32_t n = 0;
        for (const std::uint32_t f : of(a))
            n += has(faces[f], b);
        return n;
    }
    // Takes face f from v's list (live_entries is the caller's to keep).
    void remove(std::uint32_t v, std::uint32_t f)
    {
        std::uint32_t* list = pool.data() + first[v];
        for (std::uint32_t i = 0; i < count[v]; ++i)
            if (list[i] == f)
            {
                list[i] = list[--count[v]];
                return;
            }
    }
    void compact()
    {
        decltype(pool) fresh;
        fresh.reserve(live_entries + live_entries / 2);
        for (std::size_t v = 0; v < first.size(); ++v)
        {
            const auto list = of(std::uint32_t(v));
            first[v] = static_cast<std::uint32_t>(fresh.size());
            fresh.insert(fresh.end(), list.begin(), list.end());
        }
        pool = std::move(fresh);
    }
};

// Each vertex's faces (degenerate faces in none: they are kept as they came).
Fans build_fans(const std::vector<Face>& faces, std::size_t vertices)
{
    Fans fans;
    fans.faces.assign(faces.begin(), faces.end());
    fans.first.assign(vertices + 1, 0);
    fans.count.assign(vertices, 0);
    for (const Face& t : faces)
        if (!degenerate(t))
            for (const std::uint32_t v : t)
                ++fans.first[v + 1];
    for (std::size_t v = 0; v < vertices; ++v)
        fans.first[v + 1] += fans.first[v];
    fans.pool.resize(fans.first[vertices]);
    fans.live_entries = fans.pool.size();
    for (std::size_t f = 0; f < faces.size(); ++f)
        if (!degenerate(faces[f]))
            for (const std::uint32_t v : faces[f])
                fans.pool[fans.first[v] + fans.count[v]++] = static_cast<std::uint32_t>(f);
    fans.first.pop_back();
    return fans;
}

// Faces the collapses leave alone: degenerate ones, and those on an edge with more than two
// faces or whose direction another face of the edge repeats (orientations that disagree).
std::vector<std::uint8_t> faces_to_keep(const Fans& fans)
{
    // A vertex none of whose faces' next vertices repeat, nor prev vertices, has no such edge:
    // a third face on edge (a, b), or a repeated direction a -> b, would repeat b as a next
    // or a prev of a. Its edges need no count.
    const std::size_t n = fans.first.size();
    std::vector<std::uint8_t> clean(n, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          std::vector<std::uint32_t> nexts, prevs;
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                          {
                              fans.around(std::uint32_t(v), nexts, prevs);
                              std::sort(nexts.begin(), nexts.end());
                              std::sort(prevs.begin(), prevs.end());
                              clean[v] =
                                  std::adjacent_find(nexts.begin(), nexts.end()) == nexts.end() &&
                                  std::adjacent_find(prevs.begin(), prevs.end()) == prevs.end();
                          }
                      });
    std::vector<std::uint8_t> keep(fans.faces.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, fans.faces.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t f = r.begin(); f != r.end(); ++f)
                          {
                              const Face& t = fans.faces[f];
                              if (degenerate(t))
                              {
                                  keep[f] = 1;
                                  continue;
                              }
                              for (int k = 0; k < 3 && !keep[f]; ++k)
                              {
                                  const std::uint32_t a = t[k], b = t[(k + 1) % 3];
                                  if (clean[a])
                                      continue;
                                  std::uint32_t on_edge = 0, same_way = 0;
                                  for (const std::uint32_t g : fans.of(a))
                                  {
                                      const Face& s = fans.faces[g];
                                      if (Fans::has(s, b))
                                      {
                                          ++on_edge;
                                          same_way += Fans::after(s, a)[0] == b;
                                      }
                                  }
                                  keep[f] = on_edge > 2 || same_way > 1;
                              }
                          }
                      });
    return keep;
}

// v's faces form one fan (a disk, or a half-disk at a border), and whether it is on a border.
// v's edges are known to be manifold (faces_to_keep). `by_next` and `by_prev` are scratch.
struct FanShape
{
    bool single = true;
    bool border = false;
};
using FaceAt = std::pair<std::uint32_t, std::uint32_t>; // (a vertex, a face's place in v's list)
FanShape fan_shape(const Fans& fans, std::uint32_t v, std::vector<FaceAt>& by_next,
                   std::vector<FaceAt>& by_prev)
{
    const auto list = fans.of(v);
    FanShape shape;
    if (list.empty())
        return shape;
    by_next.clear();
    by_prev.clear();
    for (std::uint32_t i = 0; i < list.size(); ++i)
    {
        const auto [next, prev] = Fans::after(fans.faces[list[i]], v);
        by_next.emplace_back(next, i);
        by_prev.emplace_back(prev, i);
    }
    // (Each vertex is the next of one face at most, and the prev of one: faces_to_keep.) A
    // small fan is searched through, a large one sorted first.
    constexpr std::size_t kSmall = 16;
    if (list.size() > kSmall)
    {
        std::sort(by_next.begin(), by_next.end());
        std::sort(by_prev.begin(), by_prev.end());
    }
    auto find = [&](const std::vector<FaceAt>& in, std::uint32_t w)
    {
        if (list.size() <= kSmall)
        {
            for (const FaceAt& at : in)
                if (at.first == w)
                    return at.second;
            return Fans::kDead;
        }
        const auto it = std::lower_bound(in.begin(), in.end(), FaceAt(w, 0));
        return it != in.end() && it->first == w ? it->second : Fans::kDead;
    };
    // The face across face i's edge (v, prev): the one whose next vertex that is.
    auto across = [&](std::uint32_t i)
    { return find(by_next, Fans::after(fans.faces[list[i]], v)[1]); };
    std::uint32_t ends = 0, start = 0;
    for (std::uint32_t i = 0; i < list.size(); ++i)
        ends += across(i) == Fans::kDead;
    shape.border = ends > 0;
    if (ends > 1)
    {
        shape.single = false; // two border runs meet at v
        return shape;
    }
    if (ends == 1) // start where the run begins: the face whose next edge is on the border
        for (std::uint32_t i = 0; i < list.size(); ++i)
            if (find(by_prev, Fans::after(fans.faces[list[i]], v)[0]) == Fans::kDead)
                start = i;
    std::uint32_t at = start, steps = 0;
    do
    {
        ++steps;
        at = across(at);
    } while (at != Fans::kDead && at != start && steps <= list.size());
    shape.single = steps == list.size();
    return shape;
}

// The two border neighbours of border vertex a, its border edges being (a, next) and
// (prev, a); false unless a has exactly those two (one fan, on one border).
bool border_neighbours(const Fans& fans, std::uint32_t a, std::uint32_t& next, std::uint32_t& prev)
{
    std::uint32_t outs = 0, ins = 0;
    const auto list = fans.of(a);
    for (const std::uint32_t f : list)
    {
        const auto [n, p] = Fans::after(fans.faces[f], a);
        bool n_inner = false, p_inner = false;
        for (const std::uint32_t g : list)
        {
            const auto [gn, gp] = Fans::after(fans.faces[g], a);
            n_inner = n_inner || gp == n;
            p_inner = p_inner || gn == p;
        }
        if (!n_inner)
        {
            next = n;
            ++outs;
        }
        if (!p_inner)
        {
            prev = p;
            ++ins;
        }
    }
    return outs == 1 && ins == 1 && next != prev;
}

// Garland–Heckbert's virtual pairs in the one form that keeps the mesh a manifold: cracks
// narrower than `distance` zipped from their tips. Where border vertex a has its two border
// neighbours within `distance` of each other, sharing no neighbour but a and no edge, they
// merge at their midpoint (the mean color): the border edges on either side of a become one
// inner edge, and the merged vertex is the tip of what is left of the crack. The nearest
// pairs first. Faces must not turn by more than acos(kMinCos). Returns the vertices merged
// away; `border` follows.
std::vector<std::uint32_t> zip_cracks(TriMesh& mesh, Fans& fans,
                                      const std::vector<std::uint8_t>& locked,
                                      std::vector<std::uint8_t>& border, double distance)
{
    std::vector<std::uint32_t> gone;
    const double limit = distance * distance;
    using Tip = std::pair<double, std::uint32_t>; // (squared gap, tip vertex)
    std::priority_queue<Tip, std::vector<Tip>, std::greater<Tip>> tips;
    auto gap = [&](std::uint32_t a, std::uint32_t& next, std::uint32_t& prev)
    {
        if (!border[a] || locked[a] || !border_neighbours(fans, a, next, prev) || locked[next] ||
            locked[prev])
            return std::numeric_limits<double>::infinity();
        return double((mesh.positions[next] - mesh.positions[prev]).squaredNorm());
    };
    for (std::uint32_t a = 0; a < mesh.vertex_count(); ++a)
    {
        std::uint32_t next = 0, prev = 0;
        if (const double g = gap(a, next, prev); g <= limit)
            tips.emplace(g, a);
    }
    std::vector<std::uint32_t> mark(mesh.vertex_count(), 0);
    std::uint32_t stamp = 0;
    std::vector<std::uint32_t> merged_list;
    while (!tips.empty())
    {
        const auto [queued, a] = tips.top();
        tips.pop();
        std::uint32_t next = 0, prev = 0;
        const double g = gap(a, next, prev);
        if (g > limit)
            continue;
        if (g > queued)
        {
            tips.emplace(g, a); // the crack moved on since: in line again
            continue;
        }
        // Their neighbours: a must be the only one they share, and they no edge.
        ++stamp;
        for (const std::uint32_t f : fans.of(next))
            for (const std::uint32_t w : Fans::after(fans.faces[f], next))
                mark[w] = stamp;
        bool ok = mark[prev] != stamp;
        for (const std::uint32_t f : fans.of(prev))
            for (const std::uint32_t w : Fans::after(fans.faces[f], prev))
                ok = ok && (w == a || mark[w] != stamp);
        if (!ok)
            continue;
        const Vec3f mid = 0.5f * (mesh.positions[next] + mesh.positions[prev]);
        for (const std::uint32_t moved : {next, prev})
            for (const std::uint32_t f : fans.of(moved))
            {
                const Face& t = fans.faces[f];
                Vec3f q[3];
                for (int k = 0; k < 3; ++k)
                    q[k] = t[k] == moved ? mid : mesh.positions[t[k]];
                const Vec3d before =
                    face_normal(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
                const Vec3d after = face_normal(q[0], q[1], q[2]);
                const double len = before.norm() * after.norm();
                ok = ok && len > 0.0 && before.dot(after) >= kMinCos * len;
            }
        if (!ok)
            continue;
        // next merges into prev.
        merged_list.clear();
        merged_list.insert(merged_list.end(), fans.of(prev).begin(), fans.of(prev).end());
        for (const std::uint32_t f : fans.of(next))
        {
            for (std::uint32_t& w : fans.faces[f])
                w = w == next ? prev : w;
            merged_list.push_back(f);
        }
        fans.first[prev] = static_cast<std::uint32_t>(fans.pool.size());
        fans.count[prev] = static_cast<std::uint32_t>(merged_list.size());
        fans.count[next] = 0;
        fans.pool.insert(fans.pool.end(), merged_list.begin(), merged_list.end());
        mesh.positions[prev] = mid;
        if (mesh.has_colors())
            mesh.colors[prev] = mean_color(mesh.colors[prev], mesh.colors[next]);
        if (mesh.has_flags())
            mesh.flags[prev] |= mesh.flags[next] & vertex_flag::color_boundary;
        gone.push_back(next);
        border[a] = 0; // its two border edges are one inner edge now
        std::uint32_t n2 = 0, p2 = 0;
        if (const double g2 = gap(prev, n2, p2); g2 <= limit)
            tips.emplace(g2, prev); // the crack goes on from the merged vertex
    }
    return gone;
}

// The decimation with the geometry quadric (N = 3) or Hoppe's color quadric (N = 6), in
// passes: every pass takes the cheapest collapses in order, at most one per vertex (a collapse
// changes the cost of its merged vertex's edges only), as many as would reach the target (two
// faces each) and none dearer than 1.5 times the last of those, then checks each against the
// mesh as it is and makes it; the edges round the merged vertices are planned again for the
// next pass (Garland–Heckbert's order, a pass at a time, as meshoptimizer does).
template <int N>
class Decimator
{
public:
    using Q = std::conditional_t<N == 6, ColorQuadric, Quadric<3>>;
    using Vec = typename Q::Vec;

    Decimator(TriMesh& mesh, Fans& fans, const std::vector<std::uint8_t>& locked,
              const std::vector<std::uint8_t>& border, const DecimateParams& p,
              DecimateStats& stats)
        : mesh_(mesh)
        , fans_(fans)
        , locked_(locked)
        , border_(border)
        , p_(p)
        , stats_(stats)
    {
        if (p.viewpoint)
            viewpoint_ = *p.viewpoint - mesh.origin;
        const std::size_t n = mesh.vertex_count();
        // Coordinates about the centre, colors in units of the mean edge length.
        Vec3d lo = Vec3d::Constant(1e300), hi = -lo;
        for (const Vec3f& q : mesh.positions)
        {
            lo = lo.cwiseMin(q.cast<double>());
            hi = hi.cwiseMax(q.cast<double>());
        }
        centre_ = n == 0 ? Vec3d::Zero() : Vec3d(0.5 * (lo + hi));
        double length = 0.0, area = 0.0;
        std::size_t faces = 0;
        for (const Face& t : fans.faces)
            if (!degenerate(t))
            {
                for (int k = 0; k < 3; ++k)
                    length +=
                        double((mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]]).norm());
                area += face_area(t);
                ++faces;
            }
        const double edge = faces > 0 ? length / double(3 * faces) : 1.0;
        penalty_ = edge * edge;
        // With colors in the quadrics the collapses keep color edges already; the cost made
        // them worse there (the sample at 10 %: Hausdorff 1.00 -> 1.67, color error equal).
        boundary_ = p.color_boundary && p.color == DecimateColor::Mean && mesh.has_colors();
        flagged_ = std::any_of(mesh.flags.begin(), mesh.flags.end(),
                               [](std::uint8_t f) { return f & vertex_flag::color_boundary; });
        mean_area_ = faces > 0 && area > 0 ? area / double(faces) : 1.0;
        color_scale_ = p.color_weight * edge / 255.0;
        touched_.assign(n, 0);
        mark_.assign(n, 0);
        find_color_boundary();
        build_quadrics();
    }

    // Collapses until the face count reaches `target` or the cheapest collapse left costs more
    // than max_error (as a distance). `live_faces` counts every face of the result.
    void run(std::size_t live_faces, std::size_t target, const Progress* progress)
    {
        const std::size_t start = live_faces;
        const double max_cost = p_.max_error > 0 ? p_.max_error * p_.max_error
                                                 : std::numeric_limits<double>::infinity();
        // Every edge of the vertices that may move, planned.
        auto plan_all = [&]
        {
            std::vector<std::uint32_t> all;
            all.reserve(mesh_.vertex_count());
            for (std::uint32_t v = 0; v < mesh_.vertex_count(); ++v)
                if (!locked_[v] && fans_.count[v] > 0)
                    all.push_back(v);
            return candidates(all, /*now=*/0);
        };
        Candidates list = plan_all(), next;
        std::vector<std::uint32_t> merged;   // the vertices merged into in this pass
        std::vector<std::uint32_t> selected; // the pass's collapses, as places in the list
        std::uint32_t pass = 0;
        std::size_t strict_collapses = 0; // made before the turn limit was relaxed
        while (live_faces > target && !list.empty())
        {
            ++pass;
            // This pass's stamp in touched_, 1 to 255 (a byte a vertex keeps the list's
            // lookups in the cache); touched_ is cleared when the stamps come round again.
            const std::uint8_t now = std::uint8_t((pass - 1) % 255 + 1);
            if (now == 1 && pass > 1)
                std::fill(touched_.begin(), touched_.end(), std::uint8_t(0));
            merged.clear();
            const std::size_t goal = std::max<std::size_t>(1, (live_faces - target + 1) / 2);
            const Candidate limit = list[std::min(goal, list.size() - 1)];
            const bool bounded = goal < list.size();
            // The pass's collapses: the cheapest in order, one per vertex (a cost stays exact
            // whatever merges round it), then checked and made in vertex order, where memory is
            // near (each check sees the mesh as it is then; side by side in runs over ranges of
            // vertices, see collapse_in_slices). A refused one is out of the list
            // until a pass merges into one of its vertices (then its edges are planned again),
            // as a heap drops what it refuses.
            selected.clear();
            for (std::size_t i = 0; i < list.size() && selected.size() < goal; ++i)
            {
                const Candidate& c = list[i];
                if (total_cost(c.cost(), c.across()) > max_cost)
                    break;
                if (bounded && (c.across() > limit.across() ||
                                (c.across() == limit.across() && c.cost() > 1.5f * limit.cost())))
                    break;
                if (c.refused() || touched_[c.gone] == now || touched_[c.keep] == now)
                    continue;
                touched_[c.gone] = touched_[c.keep] = now;
                selected.push_back(static_cast<std::uint32_t>(i));
            }
            std::sort(selected.begin(), selected.end(),
                      [&](std::uint32_t x, std::uint32_t y)
                      { return list[x].keep < list[y].keep; });
            if (selected.size() >= kSliceMin && live_faces - target >= 2 * selected.size())
                collapse_in_slices(list, selected);
            else
                for (const std::uint32_t k : selected)
                {
                    Candidate& c = list[k];
                    if (live_faces - main_.faces_removed <= target || !try_collapse(c, main_))
                        touched_[c.gone] = touched_[c.keep] = 0; // not merged: kept as listed
                }
            flush(main_, merged, live_faces);
            // All refused: on in cost order, one at a time, until one collapses (as a heap
            // would), so that refusals never end the decimation while a collapse is left.
            for (std::size_t i = 0; i < list.size() && merged.empty(); ++i)
            {
                Candidate& c = list[i];
                if (live_faces <= target || total_cost(c.cost(), c.across()) > max_cost)
                    break;
                if (c.refused() || touched_[c.gone] == now || touched_[c.keep] == now)
                    continue;
                if (try_collapse(c, main_))
                    touched_[c.gone] = touched_[c.keep] = now;
                flush(main_, merged, live_faces);
            }
            if (merged.empty() && min_cos_ > kRelaxedMinCos && target > 0 &&
                max_cost == std::numeric_limits<double>::infinity())
            {
                // Every collapse left turns a face too far for the strict limit: plan every
                // edge again under the relaxed one.
                min_cos_ = kRelaxedMinCos;
                strict_collapses = stats_.collapses;
                std::fill(touched_.begin(), touched_.end(), std::uint8_t(0));
                list = plan_all();
                continue;
            }
            if (merged.empty())
                break; // nothing within the limits can collapse
            // Next pass: the edges of the merged vertices planned again, the others as they were.
            std::erase_if(
                list, [&](const Candidate& c)
                { return c.refused() || touched_[c.gone] == now || touched_[c.keep] == now; });
            Candidates fresh = candidates(merged, now);
            next.clear(); // two buffers in turn: no new pages each pass
            next.reserve(list.size() + fresh.size());
            std::merge(list.begin(), list.end(), fresh.begin(), fresh.end(),
                       std::back_inserter(next));
            std::swap(list, next);
            if (fans_.pool.size() > 3 * fans_.live_entries + 1024)
                fans_.compact();
            report(progress, "decimate", start - live_faces, start - target);
        }
        stats_.reached_target = target == 0 || live_faces <= target; // 0: max_error alone
        stats_.relaxed = min_cos_ < kMinCos && stats_.collapses > strict_collapses;
    }

private:
    struct Candidate;
    using Candidates = std::vector<Candidate, HugePageAllocator<Candidate>>; // (big: 16 B an edge)
    // What a run of collapses changes besides the mesh: counts, the vertices merged into and
    // away, the pool's live entries; where it puts the new face lists (the pool's end, or a
    // run of it set aside); the stamps it takes for collapse_ok() (from `stamp`, `step` apart:
    // runs side by side take different ones).
    struct alignas(64) Worker // (apart in memory: runs side by side write their own)
    {
        DecimateStats stats;
        std::vector<std::uint32_t> merged, gone;
        std::size_t faces_removed = 0;
        std::ptrdiff_t entries = 0;
        bool append = true;
        std::size_t pool_at = 0;
        std::uint32_t stamp = 0, step = 1; // (wrapped after 2^32: an old mark only refuses)
        std::vector<std::uint32_t> scratch;
    };

    // A pass of at least this many collapses makes them in kSlices runs side by side.
    static constexpr std::size_t kSliceMin = 4096, kSlices = 4;

    // The counts a collapse keeps, of `from` added to `into`.
    static void add_counts(DecimateStats& into, const DecimateStats& from)
    {
        into.collapses += from.collapses;
        into.rejected_topology += from.rejected_topology;
        into.rejected_flip += from.rejected_flip;
        into.boundary_collapses += from.boundary_collapses;
        into.max_error = std::max(into.max_error, from.max_error);
    }

    // Adds what worker `from` did to worker `into`.
    static void absorb(Worker& into, const Worker& from)
    {
        add_counts(into.stats, from.stats);
        into.merged.insert(into.merged.end(), from.merged.begin(), from.merged.end());
        into.gone.insert(into.gone.end(), from.gone.begin(), from.gone.end());
        into.faces_removed += from.faces_removed;
        into.entries += from.entries;
        into.stamp = std::max(into.stamp, from.stamp);
    }

    // Moves what worker w did into the decimation (its counts, gone_, `merged`, `live_faces`
    // and the pool's live entries), leaving w empty but for its stamps.
    void flush(Worker& w, std::vector<std::uint32_t>& merged, std::size_t& live_faces)
    {
        add_counts(stats_, w.stats);
        merged.insert(merged.end(), w.merged.begin(), w.merged.end());
        gone_.insert(gone_.end(), w.gone.begin(), w.gone.end());
        live_faces -= w.faces_removed;
        fans_.live_entries = std::size_t(std::ptrdiff_t(fans_.live_entries) + w.entries);
        w.stats = {};
        w.merged.clear();
        w.gone.clear();
        w.faces_removed = 0;
        w.entries = 0;
    }

    // The pass's collapses (places in the list, in vertex order) in kSlices runs side by side,
    // each over the collapses whose merged vertices fall in its range of vertices: a run makes
    // those whose faces have all their vertices in its range (see within(): no two runs write
    // the same vertex or face), the others are made one by one after. The runs are fixed by the
    // collapses, not by the threads: the same result for any thread count. The caller makes sure
    // that they cannot overshoot the target (two faces a collapse at most).
    void collapse_in_slices(Candidates& list, const std::vector<std::uint32_t>& selected)
    {
        const std::size_t n = selected.size();
        // Run s: the collapses whose merged vertex is in [from[s], from[s + 1]).
        std::array<std::uint32_t, kSlices + 1> from{};
        from[kSlices] = static_cast<std::uint32_t>(mesh_.vertex_count());
        for (std::size_t s = 1; s < kSlices; ++s)
            from[s] = list[selected[s * n / kSlices]].keep;
        // Each run's new face lists go to a run of the pool set aside for it: at most the two
        // merged vertices' lists a collapse (they only shrink before it).
        std::array<Worker, kSlices> runs;
        std::size_t at = fans_.pool.size();
        for (std::size_t s = 0; s < kSlices; ++s)
        {
            runs[s].append = false;
            runs[s].pool_at = at;
            runs[s].stamp = main_.stamp + std::uint32_t(s);
            runs[s].step = kSlices;
            for (std::size_t i = s * n / kSlices; i < (s + 1) * n / kSlices; ++i)
                at += fans_.count[list[selected[i]].gone] + fans_.count[list[selected[i]].keep];
        }
        fans_.pool.resize(at);
        std::array<std::vector<std::uint32_t>, kSlices> later;
        tbb::parallel_for(std::size_t(0), kSlices,
                          [&](std::size_t s)
                          {
                              for (std::size_t i = s * n / kSlices; i < (s + 1) * n / kSlices; ++i)
                              {
                                  Candidate& c = list[selected[i]];
                                  if (!within(c.gone, c.keep, from[s], from[s + 1]))
                                      later[s].push_back(selected[i]);
                                  else if (!try_collapse(c, runs[s]))
                                      touched_[c.gone] = touched_[c.keep] = 0;
                              }
                          });
        for (Worker& w : runs)
            absorb(main_, w);
        for (const auto& run : later)
            for (const std::uint32_t k : run)
                if (Candidate& c = list[k]; !try_collapse(c, main_))
                    touched_[c.gone] = touched_[c.keep] = 0;
    }

    // The vertices of u's and v's faces are all in [lo, hi). Then collapse (u, v) writes only
    // faces with all three vertices in the range (so a face with a vertex outside is written by
    // no run) and data of vertices in it; it reads faces holding a vertex of the range (u's,
    // v's, the apexes'), which no other run writes. (u's and v's lists are read only
    // after they are known to be the range's.)
    bool within(std::uint32_t u, std::uint32_t v, std::uint32_t lo, std::uint32_t hi) const
    {
        const auto in = [&](std::uint32_t x) { return x >= lo && x < hi; };
        if (!in(u) || !in(v))
            return false;
        for (const std::uint32_t end : {u, v})
            for (const std::uint32_t f : fans_.of(end))
            {
                const Face& t = fans_.faces[f];
                if (!in(t[0]) || !in(t[1]) || !in(t[2]))
                    return false;
            }
        return true;
    }

    // Checks candidate c against the mesh as it is and makes it (in worker w), or marks it
    // refused. Its plan is made again (the same: its vertices are as they were when it was
    // planned, or it would be out of the list), so that the list holds 16 bytes a candidate.
    bool try_collapse(Candidate& c, Worker& w)
    {
        if (!collapse_ok(c.gone, c.keep, w))
        {
            ++w.stats.rejected_topology;
            c.refuse();
            return false;
        }
        Plan plan;
        if (!planned(c.gone, c.keep, plan) || flips(plan.gone, plan.keep, plan.position))
        {
            ++w.stats.rejected_flip;
            c.refuse();
            return false;
        }
        plan.cost = c.cost(); // the cost it was ordered and stopped by (a float): the error made
        w.faces_removed += collapse(plan, w);
        w.merged.push_back(plan.keep);
        return true;
    }

    struct Plan
    {
        std::uint32_t gone = 0, keep = 0;
        Vec3f position;
        Rgb8 color{};
        double cost = 0.0;   // the quadric error
        bool across = false; // across a color boundary: costs penalty_ more
    };
    // A planned collapse of `gone` into `keep`: collapses across a color boundary come after all
    // others, then the cheapest first, then by vertices (a total order: the same list for any
    // thread count). The order's first three words are packed in one key: across, the cost's
    // bits (a float >= 0 orders as its bits do) and the smaller vertex.
    struct Candidate
    {
        std::uint64_t key;
        std::uint32_t gone, keep;
        Candidate() = default;
        explicit Candidate(const Plan& p)
            : key(std::uint64_t(p.across) << 63 |
                  std::uint64_t(std::bit_cast<std::uint32_t>(float(p.cost))) << 31 |
                  std::min(p.gone, p.keep) >> 1)
            , gone(p.gone)
            , keep(p.keep)
        {
        }
        bool across() const { return key >> 63; }
        float cost() const { return std::bit_cast<float>(std::uint32_t(key >> 31) & kCostBits); }
        // By collapse_ok() or flips() this pass: marked in the cost's sign bit (the cost is
        // >= 0). The mark breaks the list's order, which only the in-order walks of this pass
        // see: refused candidates are erased before the list is merged again.
        bool refused() const { return (key >> 62) & 1; }
        void refuse() { key |= std::uint64_t(1) << 62; }
        static constexpr std::uint32_t kCostBits = 0x7fffffff;
        bool operator<(const Candidate& o) const
        {
            if (key != o.key)
                return key < o.key;
            return std::minmax(gone, keep) < std::minmax(o.gone, o.keep);
        }
    };

    // The cost counted against max_error: the quadric error, and the penalty when across.
    double total_cost(double cost, bool across) const { return cost + (across ? penalty_ : 0.0); }

    // The collapses of the edges of `from` (vertex v to each neighbour w; once an edge, the
    // smaller vertex's, when both are in `from` — told by touched_ == now, or all when now is 0),
    // planned in parallel and sorted.
    Candidates candidates(const std::vector<std::uint32_t>& from, std::uint8_t now)
    {
        constexpr std::size_t kChunk = 2048;
        const std::size_t chunks = (from.size() + kChunk - 1) / kChunk;
        std::vector<std::vector<Candidate>> parts(chunks);
        tbb::parallel_for(
            std::size_t(0), chunks,
            [&](std::size_t c)
            {
                std::vector<std::uint32_t> near;
                auto& out = parts[c];
                for (std::size_t i = c * kChunk; i < std::min(from.size(), (c + 1) * kChunk); ++i)
                {
                    const std::uint32_t v = from[i];
                    // v's fan is one disk or one open fan (v is not locked): each neighbour
                    // is the next vertex of one face, but the border edge's end, a prev only.
                    near.clear();
                    for (const std::uint32_t f : fans_.of(v))
                        near.push_back(Fans::after(fans_.faces[f], v)[0]);
                    if (border_[v])
                        for (const std::uint32_t f : fans_.of(v))
                            if (const std::uint32_t w = Fans::after(fans_.faces[f], v)[1];
                                std::find(near.begin(), near.end(), w) == near.end())
                                near.push_back(w);
                    for (const std::uint32_t w : near)
                    {
                        const bool both = now == 0 ? !locked_[w] : touched_[w] == now;
                        if (both && w < v)
                            continue;
                        Plan plan;
                        if (planned(v, w, plan))
                            out.emplace_back(plan);
                    }
                }
            });
        std::size_t total = 0;
        for (const auto& part : parts)
            total += part.size();
        Candidates out;
        out.reserve(total);
        for (const auto& part : parts)
            out.insert(out.end(), part.begin(), part.end());
        tbb::parallel_sort(out.begin(), out.end());
        return out;
    }

    // The two colors are more than tau apart.
    bool crosses_boundary(std::uint32_t u, std::uint32_t v) const
    {
        return boundary_ &&
               color_distance(mesh_.colors[u], mesh_.colors[v], p_.color_metric) > p_.tau;
    }

    // A vertex is on a color boundary when the scan said so (its flag) or a neighbour's color
    // is more than tau away.
    void find_color_boundary()
    {
        color_boundary_.assign(mesh_.vertex_count(), 0);
        if (!boundary_)
            return;
        tbb::parallel_for(
            tbb::blocked_range<std::uint32_t>(0, std::uint32_t(mesh_.vertex_count()), 4096),
            [&](const tbb::blocked_range<std::uint32_t>& r)
            {
                for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                {
                    bool on = flagged_ && (mesh_.flags[v] & vertex_flag::color_boundary);
                    for (const std::uint32_t f : fans_.of(v))
                        for (const std::uint32_t w : Fans::after(fans_.faces[f], v))
                            on = on || crosses_boundary(v, w);
                    color_boundary_[v] = on;
                }
            });
    }

    double face_area(const Face& t) const
    {
        const auto& x = mesh_.positions;
        return 0.5 * double((x[t[1]] - x[t[0]]).cross(x[t[2]] - x[t[0]]).norm());
    }

    Vec point(std::uint32_t v) const
    {
        Vec x;
        x.template head<3>() = mesh_.positions[v].cast<double>() - centre_;
        if constexpr (N == 6)
        {
            const Rgb8 c = mesh_.colors[v];
            x.template tail<3>() = color_scale_ * Vec3d(c.r, c.g, c.b);
        }
        return x;
    }

    // Each vertex's quadric: the quadrics of its faces (each face's made once, and added in the
    // order of the vertex's face list), then the border planes; and its region (see region_).
    void build_quadrics()
    {
        const std::uint32_t n = static_cast<std::uint32_t>(mesh_.vertex_count());
        quadric_.assign(n, Q{});
        region_.assign(n, Eigen::Vector4d::Zero());
        // The face lists in face order (a zip appends out of order), so that a block's faces
        // are a run of each list.
        tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, n, 4096),
                          [&](const tbb::blocked_range<std::uint32_t>& r)
                          {
                              for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                              {
                                  std::uint32_t* list = fans_.pool.data() + fans_.first[v];
                                  std::sort(list, list + fans_.count[v]);
                              }
                          });
        // A block of faces at a time: their quadrics, then added to the vertices the block's
        // faces span. Blocks of 4 grains keep the quadrics in the cache where faces come in
        // about vertex order (scans do) and so span few vertices; elsewhere blocks of 64 grains
        // (fewer rounds over the vertices, a larger buffer).
        constexpr std::size_t kGrain = 4096;
        const std::size_t faces = fans_.faces.size(), grains = (faces + kGrain - 1) / kGrain;
        std::vector<std::array<std::uint32_t, 2>> spans(grains); // [lo, hi) of a grain's vertices
        tbb::parallel_for(std::size_t(0), grains,
                          [&](std::size_t g)
                          {
                              std::uint32_t lo = n, hi = 0;
                              for (std::size_t f = g * kGrain;
                                   f < std::min(faces, (g + 1) * kGrain); ++f)
                                  for (const std::uint32_t v : fans_.faces[f])
                                  {
                                      lo = std::min(lo, v);
                                      hi = std::max(hi, v + 1);
                                  }
                              spans[g] = {lo, std::max(lo, hi)};
                          });
        const auto span = [&](std::size_t g0, std::size_t g1) // of grains [g0, g1)
        {
            std::array<std::uint32_t, 2> out{n, 0};
            for (std::size_t g = g0; g < std::min(g1, grains); ++g)
            {
                out[0] = std::min(out[0], spans[g][0]);
                out[1] = std::max(out[1], spans[g][1]);
            }
            out[1] = std::max(out[0], out[1]);
            return out;
        };
        std::size_t small = 0;
        for (std::size_t g = 0; g < grains; g += 4)
        {
            const auto [lo, hi] = span(g, g + 4);
            small += hi - lo;
        }
        const std::size_t per = small <= 4 * std::size_t(n) ? 4 : 64, block = per * kGrain;
        std::vector<Q, HugePageAllocator<Q>> face_q(std::min(faces, block));
        std::vector<std::uint32_t> cursor(n, 0);
        for (std::size_t g = 0; g < grains; g += per)
        {
            const std::size_t begin = g * kGrain, end = std::min(faces, begin + block);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, 1024),
                              [&](const tbb::blocked_range<std::size_t>& r)
                              {
                                  for (std::size_t f = r.begin(); f != r.end(); ++f)
                                  {
                                      const Face& t = fans_.faces[f];
                                      face_q[f - begin] =
                                          face_quadric(point(t[0]), point(t[1]), point(t[2]),
                                                       face_area(t) / mean_area_);
                                  }
                              });
            const auto [lo, hi] = span(g, g + per);
            tbb::parallel_for(tbb::blocked_range<std::uint32_t>(lo, hi, 1024),
                              [&](const tbb::blocked_range<std::uint32_t>& r)
                              {
                                  for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                                  {
                                      const auto list = fans_.of(v);
                                      std::uint32_t& i = cursor[v];
                                      for (; i < list.size() && list[i] < end; ++i)
                                          quadric_[v] += face_q[list[i] - begin];
                                  }
                              });
        }
        tbb::parallel_for(
            tbb::blocked_range<std::uint32_t>(0, n, 1024),
            [&](const tbb::blocked_range<std::uint32_t>& r)
            {
                std::vector<std::uint32_t> nexts, prevs; // round v, face by face
                for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                {
                    Q& q = quadric_[v];
                    const auto list = fans_.of(v);
                    fans_.around(v, nexts, prevs);
                    Eigen::Vector4d region = Eigen::Vector4d::Zero();
                    for (const std::uint32_t f : list)
                    {
                        const Face& t = fans_.faces[f];
                        const Vec3d normal = face_normal(
                            mesh_.positions[t[0]], mesh_.positions[t[1]], mesh_.positions[t[2]]);
                        region +=
                            Eigen::Vector4d(normal.x(), normal.y(), normal.z(), normal.norm());
                        // Border planes at both ends of each border edge (an edge of this face
                        // no other face of v holds the other way): the border stays.
                        const auto [next, prev] = Fans::after(t, v);
                        const std::uint32_t edges[2][2] = {{v, next}, {prev, v}};
                        for (const auto& edge : edges)
                        {
                            const std::uint32_t a = edge[0], b = edge[1];
                            // (v, next) is inner when a face of v has next as its prev, and
                            // (prev, v) when one has prev as its next.
                            const auto& others = a == v ? prevs : nexts;
                            if (std::find(others.begin(), others.end(), a == v ? b : a) !=
                                others.end())
                                continue;
                            const Vec3d p0 = mesh_.positions[a].cast<double>();
                            const Vec3d e = mesh_.positions[b].cast<double>() - p0;
                            const Vec3d side = e.cross(normal);
                            if (side.norm() > 0.0)
                                add_plane(q, p0 - centre_, side.normalized(),
                                          kBoundaryWeight * e.squaredNorm() / mean_area_);
                        }
                    }
                    region_[v] = region;
                }
            });
    }

    // The best target of the collapse of edge (a, b) and its cost, with the direction it takes
    // (plan.gone into plan.keep); false when the edge may not collapse. The border never moves:
    // a border vertex merged with an inner one stays where it is, and two border vertices merge
    // at a point of their edge.
    bool planned(std::uint32_t a, std::uint32_t b, Plan& plan) const
    {
        std::uint32_t u = a, v = b;
        if (locked_[u] || locked_[v] || u == v)
            return false;
        if (border_[u] && !border_[v])
            std::swap(u, v); // keep the border vertex
        const bool border_u = border_[u], border_v = border_[v];
        if (border_u && border_v && fans_.edge_faces(u, v) != 1)
            return false; // an inner edge between two borders: collapse_ok() refuses it
        // A color-boundary vertex merged with one off the boundary stays as it is (position and
        // color), as a border vertex does; the collapse costs the penalty.
        bool color_u = color_boundary_[u], color_v = color_boundary_[v]; // all 0 without boundary_
        if (!border_u && !border_v && color_u && !color_v)
        {
            std::swap(u, v);
            std::swap(color_u, color_v);
        }
        const bool snap = !border_u && !border_v && color_v && !color_u;
        Q q = quadric_[u];
        q += quadric_[v];
        const Vec xu = point(u), xv = point(v), mid = 0.5 * (xu + xv);
        Vec best = mid;
        double cost = std::numeric_limits<double>::infinity();
        bool moved = false; // the border moved the optimum: the fallbacks may be better
        const auto consider = [&](Vec x)
        {
            if constexpr (N == 6)
                x.template tail<3>() =
                    on_segment(x.template tail<3>(), xu.template tail<3>(), xv.template tail<3>());
            const Vec free = x; // a color kept between the two calls no fallback: none won
            if (border_v && !border_u)
                x.template head<3>() = xv.template head<3>();
            else if (border_u && border_v)
                x.template head<3>() =
                    on_segment(x.template head<3>(), xu.template head<3>(), xv.template head<3>());
            moved = moved || x != free;
            if (const double c = q.error(x); x.allFinite() && c < cost)
            {
                best = x;
                cost = c;
            }
        };
        // A is symmetric positive semi-definite: a Cholesky factorization of A + a hair of the
        // identity, pulling towards the midpoint, so that where A is singular (a flat patch of
        // one color) the optimum is the minimizer nearest the midpoint; much cheaper than a
        // pivoting factorization.
        const double hair = 1e-9 * (q.trace() / N) + 1e-300;
        if (snap)
        {
            best = xv;
            cost = q.error(xv);
        }
        else if (Vec x; q.minimize(hair, mid, x))
        {
            // Far from the edge the optimum is an artefact of a near-singular quadric.
            const double reach2 = 4.0 * (xu - xv).template head<3>().squaredNorm(); // twice it
            if ((x.template head<3>() - mid.template head<3>()).squaredNorm() <= reach2)
                consider(x);
            else
                moved = true;
        }
        else
            moved = true;
        if (!snap && (moved || !std::isfinite(cost)))
            for (const Vec& x : {xu, xv, mid}) // the thesis' fallback: best of v1, v2, midpoint
                consider(x);
        if (!std::isfinite(cost))
            return false;
        plan.gone = u;
        plan.keep = v;
        plan.across = color_u != color_v || crosses_boundary(u, v);
        plan.cost = cost;
        plan.position = (best.template head<3>() + centre_).template cast<float>();
        if (mesh_.has_colors())
            plan.color = snap ? mesh_.colors[v] : color_of(best, u, v);
        return true;
    }

    // The closest point to x on segment [a, b] (colors between the two merged ones only).
    static Vec3d on_segment(const Vec3d& x, const Vec3d& a, const Vec3d& b)
    {
        const Vec3d ab = b - a;
        const double len = ab.squaredNorm();
        const double t = len > 0.0 ? std::clamp((x - a).dot(ab) / len, 0.0, 1.0) : 0.0;
        return a + t * ab;
    }

    Rgb8 color_of(const Vec& x, std::uint32_t u, std::uint32_t v) const
    {
        const Rgb8 a = mesh_.colors[u], b = mesh_.colors[v];
        if constexpr (N == 6)
        {
            if (color_scale_ > 0.0)
            {
                const Vec3d c = x.template tail<3>() / color_scale_;
                auto channel = [](double value) // rounded half up, as lround (value >= 0)
                {
                    const double t = std::clamp(value, 0.0, 255.0);
                    const int whole = static_cast<int>(t); // (t + 0.5 rounds 0.5 - 2^-54 up)
                    return static_cast<std::uint8_t>(whole + (t - whole >= 0.5));
                };
                return {channel(c[0]), channel(c[1]), channel(c[2])};
            }
        }
        (void)x;
        return mean_color(a, b);
    }

    // The collapse of u into v keeps the mesh a manifold: the edge has one or two faces with
    // different apexes, an inner edge does not join two borders, no face is left hanging by
    // one vertex, each apex keeps a valence (3 inside, 2 on a border), and the link condition:
    // u's and v's only common neighbours are the apexes.
    bool collapse_ok(std::uint32_t u, std::uint32_t v, Worker& worker)
    {
        std::uint32_t n = 0, apex[2] = {0, 0};
        for (const std::uint32_t f : fans_.of(u))
        {
            const Face& t = fans_.faces[f];
            if (!Fans::has(t, v))
                continue;
            if (n == 2)
                return false;
            apex[n++] = t[0] != u && t[0] != v ? t[0] : t[1] != u && t[1] != v ? t[1] : t[2];
        }
        if (n == 0 || (n == 2 && apex[0] == apex[1]))
            return false;
        if (n == 2 && border_[u] && border_[v])
            return false;
        for (std::uint32_t i = 0; i < n; ++i)
        {
            const std::uint32_t w = apex[i];
            if (fans_.edge_faces(w, u) == 1 && fans_.edge_faces(w, v) == 1)
                return false; // the face's other two edges are on the border
            const std::uint32_t valence = fans_.count[w] + std::uint32_t(border_[w]);
            if (valence <= (border_[w] ? 2u : 3u))
                return false;
        }
        const std::uint32_t around_u = worker.stamp += worker.step,
                            common = worker.stamp += worker.step;
        for (const std::uint32_t f : fans_.of(u))
            for (const std::uint32_t w : Fans::after(fans_.faces[f], u))
                mark_[w] = around_u;
        std::uint32_t shared = 0;
        for (const std::uint32_t f : fans_.of(v))
            for (const std::uint32_t w : Fans::after(fans_.faces[f], v))
                if (w != u && mark_[w] == around_u)
                {
                    mark_[w] = common;
                    ++shared;
                }
        return shared == n;
    }

    // A face round u or v (other than the edge's) would turn by more than acos(min_cos_) or
    // lose its area with the merged vertex at `position`.
    bool flips(std::uint32_t u, std::uint32_t v, const Vec3f& position) const
    {
        const auto& x = mesh_.positions;
        for (const std::uint32_t moved : {u, v})
            for (const std::uint32_t f : fans_.of(moved))
            {
                const Face& t = fans_.faces[f];
                if (Fans::has(t, u) && Fans::has(t, v))
                    continue;
                const Vec3d before = face_normal(x[t[0]], x[t[1]], x[t[2]]);
                Vec3f q[3];
                for (int k = 0; k < 3; ++k)
                    q[k] = t[k] == moved ? position : x[t[k]];
                const Vec3d after = face_normal(q[0], q[1], q[2]);
                const double len = before.norm() * after.norm();
                if (!(len > 0.0) || before.dot(after) < min_cos_ * len)
                    return true;
                // A face seen from the sensor stays seen from it.
                if (viewpoint_ && before.dot(*viewpoint_ - x[t[0]].cast<double>()) > 0.0 &&
                    !(after.dot(*viewpoint_ - q[0].cast<double>()) > 0.0))
                    return true;
                // Turns add up over collapses: where the input surface the face's corners stand
                // for is about flat (its normals sum to at least half their lengths), the face
                // must also face its way. (Not where it folds: fringes, noise, sharp edges.)
                Eigen::Vector4d region = Eigen::Vector4d::Zero();
                for (const std::uint32_t w : t)
                    region += w == u || w == v ? (region_[u] + region_[v]).eval() : region_[w];
                const Vec3d mean = region.head<3>();
                if (mean.norm() >= kFlat * region[3] &&
                    after.dot(mean) < min_cos_ * after.norm() * mean.norm())
                    return true;
                // Past the strict limit, no face may turn its back on the surface it stands
                // for, flat or not.
                if (min_cos_ < kMinCos && !(after.dot(mean) > 0.0))
                    return true;
            }
        return false;
    }

    // Merges plan.gone into plan.keep; returns the faces removed.
    std::size_t collapse(const Plan& plan, Worker& w)
    {
        const std::uint32_t u = plan.gone, v = plan.keep;
        std::vector<std::uint32_t>& list = w.scratch;
        list.clear();
        for (const std::uint32_t f : fans_.of(v))
            if (!Fans::has(fans_.faces[f], u))
                list.push_back(f);
        std::size_t removed = 0;
        for (const std::uint32_t f : fans_.of(u))
        {
            Face& t = fans_.faces[f];
            if (Fans::has(t, v))
            {
                for (const std::uint32_t x : t)
                    if (x != u && x != v)
                    {
                        fans_.remove(x, f);
                        --w.entries;
                    }
                t[0] = Fans::kDead;
                ++removed;
                continue;
            }
            for (std::uint32_t& x : t)
                x = x == u ? v : x;
            list.push_back(f);
        }
        w.entries += std::ptrdiff_t(list.size()) - std::ptrdiff_t(fans_.count[u] + fans_.count[v]);
        fans_.count[u] = 0;
        if (w.append)
        {
            fans_.first[v] = static_cast<std::uint32_t>(fans_.pool.size());
            fans_.pool.insert(fans_.pool.end(), list.begin(), list.end());
        }
        else
        {
            fans_.first[v] = static_cast<std::uint32_t>(w.pool_at);
            std::copy(list.begin(), list.end(), fans_.pool.begin() + std::ptrdiff_t(w.pool_at));
            w.pool_at += list.size();
        }
        fans_.count[v] = static_cast<std::uint32_t>(list.size());
        mesh_.positions[v] = plan.position;
        if (mesh_.has_colors())
            mesh_.colors[v] = plan.color;
        quadric_[v] += quadric_[u];
        region_[v] += region_[u];
        color_boundary_[v] |= color_boundary_[u];
        if (flagged_)
            mesh_.flags[v] |= mesh_.flags[u] & vertex_flag::color_boundary;
        border_[v] |= border_[u]; // a collapse makes no new border vertex
        w.gone.push_back(u);
        ++w.stats.collapses;
        w.stats.boundary_collapses += plan.across;
        w.stats.max_error = std::max(w.stats.max_error, std::sqrt(plan.cost));
        return removed;
    }

public:
    std::vector<std::uint32_t> gone_; // the vertices merged away, in order

private:
    TriMesh& mesh_;
    Fans& fans_;
    const std::vector<std::uint8_t>& locked_;
    std::vector<std::uint8_t> border_; // per vertex: on an open border
    const DecimateParams& p_;
    DecimateStats& stats_;
    double min_cos_ = kMinCos;       // how far a collapse may turn a face: kMinCos, then relaxed
    std::optional<Vec3d> viewpoint_; // the mesh's local coordinates (DecimateParams::viewpoint)
    Vec3d centre_ = Vec3d::Zero();
    double mean_area_ = 1.0, color_scale_ = 0.0, penalty_ = 0.0;
    bool boundary_ = false;
    bool flagged_ = false;                         // some vertex has the scan's color-boundary flag
    std::vector<std::uint8_t> color_boundary_;     // per vertex, see find_color_boundary()
    std::vector<Q, HugePageAllocator<Q>> quadric_; // (the biggest buffer: 184 B a vertex)
    // Per vertex: the sum of the (area-weighted) normals of the input faces it stands for, and
    // of their lengths.
    std::vector<Eigen::Vector4d, HugePageAllocator<Eigen::Vector4d>> region_;
    std::vector<std::uint8_t> touched_; // per vertex: the stamp of the last pass that merged it
    std::vector<std::uint32_t> mark_;   // per vertex: collapse_ok's stamps
    Worker main_;                       // the collapses made one by one
};

} // namespace

DecimateResult decimate(TriMesh& mesh, const DecimateParams& params, const Progress* progress)
{
    validate(mesh);
    DecimateResult result;
    result.params = resolve(params);
    const DecimateParams& p = result.params;
    DecimateStats& st = result.stats;
    const std::size_t input_faces = mesh.face_count();
    std::size_t target = 0;
    if (p.faces > 0)
        target = p.faces;
    if (p.ratio > 0.0)
        target =
            std::max(target, static_cast<std::size_t>(std::ceil(p.ratio * double(input_faces))));

    // Vertex face lists hold 32-bit places: 3 a face, and what a pass appends or sets aside
    // (at most twice as much again) before the pool is compacted.
    if (input_faces > (std::size_t(1) << 27))
        throw InvalidInput("decimate: more than 2^27 (134M) faces");
    // Non-manifold parts are kept as they are: the faces on a bad edge, their vertices, and
    // vertices whose faces make more than one fan (a bowtie) are locked.
    Fans fans = build_fans(mesh.faces, mesh.vertex_count());
    const std::vector<std::uint8_t> keep = faces_to_keep(fans);
    std::vector<std::uint8_t> locked(mesh.vertex_count(), 0), border(mesh.vertex_count(), 0);
    for (std::size_t f = 0; f < keep.size(); ++f)
        if (keep[f])
        {
            ++st.kept_faces;
            for (const std::uint32_t v : mesh.faces[f])
                locked[v] = 1;
        }
    tbb::parallel_for(
        tbb::blocked_range<std::uint32_t>(0, std::uint32_t(mesh.vertex_count()), 4096),
        [&](const tbb::blocked_range<std::uint32_t>& r)
        {
            std::vector<FaceAt> by_next, by_prev;
            for (std::uint32_t v = r.begin(); v != r.end(); ++v)
            {
                if (locked[v])
                    continue;
                const FanShape shape = fan_shape(fans, v, by_next, by_prev);
                locked[v] = !shape.single;
                border[v] = shape.border;
            }
        });
    for (const std::uint8_t l : locked)
        st.locked_vertices += l;

    TriMesh work = std::move(mesh);
    std::vector<std::uint32_t> gone;
    if (p.pair_distance > 0.0)
    {
        gone = zip_cracks(work, fans, locked, border, p.pair_distance);
        st.zipped_pairs = gone.size();
    }
    if (p.color == DecimateColor::Quadric && work.has_colors())
    {
        Decimator<6> d(work, fans, locked, border, p, st);
        d.run(input_faces, target, progress);
        gone.insert(gone.end(), d.gone_.begin(), d.gone_.end());
    }
    else
    {
        Decimator<3> d(work, fans, locked, border, p, st);
        d.run(input_faces, target, progress);
        gone.insert(gone.end(), d.gone_.begin(), d.gone_.end());
    }
    report(progress, "decimate", 1, 1);

    // The result: the vertices not merged away, in their order, and the faces left.
    std::vector<std::uint8_t> dead(work.vertex_count(), 0);
    for (const std::uint32_t v : gone)
        dead[v] = 1;
    std::vector<std::uint32_t> order, index(work.vertex_count(), Fans::kDead);
    order.reserve(work.vertex_count() - gone.size());
    for (std::uint32_t v = 0; v < work.vertex_count(); ++v)
        if (!dead[v])
        {
            index[v] = static_cast<std::uint32_t>(order.size());
            order.push_back(v);
        }
    TriMesh out;
    gather_vertices(out, work, order);
    out.origin = work.origin;
    out.faces.reserve(input_faces); // at most (a collapse removes one face or two, a zip none)
    for (const Face& t : fans.faces)
        if (t[0] != Fans::kDead)
            out.faces.push_back({index[t[0]], index[t[1]], index[t[2]]});
    if (out.has_normals())
        compute_normals(out);
    mesh = std::move(out);
    result.kept = std::move(order);
    return result;
}

} // namespace colorsurf::mesh
