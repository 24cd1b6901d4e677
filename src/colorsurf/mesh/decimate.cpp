// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/decimate.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/mesh/adjacency.h"
#include "colorsurf/mesh/normals.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unordered_set>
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

// Garland–Heckbert's quadric in N dimensions: error(x) = x'Ax + 2b'x + c, A symmetric and
// kept as its upper triangle (N = 6: 28 doubles, not 43).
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
        double l[N][N];
        for (int j = 0; j < N; ++j)
        {
            double d = a[at(j, j)] + hair;
            for (int k = 0; k < j; ++k)
                d -= l[j][k] * l[j][k];
            if (!(d > 0.0))
                return false;
            l[j][j] = std::sqrt(d);
            for (int i = j + 1; i < N; ++i)
            {
                double v = a[at(j, i)];
                for (int k = 0; k < j; ++k)
                    v -= l[i][k] * l[j][k];
                l[i][j] = v / l[j][j];
            }
        }
        Vec y = hair * pull - b; // L y = rhs, then L' x = y
        for (int i = 0; i < N; ++i)
        {
            for (int k = 0; k < i; ++k)
                y[i] -= l[i][k] * y[k];
            y[i] /= l[i][i];
        }
        for (int i = N - 1; i >= 0; --i)
        {
            for (int k = i + 1; k < N; ++k)
                y[i] -= l[k][i] * y[k];
            y[i] /= l[i][i];
        }
        x = y;
        return true;
    }
};

// The squared distance to the plane of triangle (p, q, r) in N dimensions (Garland & Heckbert
// 1998: A = I - e1 e1' - e2 e2' for an orthonormal basis e1, e2 of the triangle), times weight.
template <int N>
Quadric<N> face_quadric(const typename Quadric<N>::Vec& p, const typename Quadric<N>::Vec& q,
                        const typename Quadric<N>::Vec& r, double weight)
{
    using Vec = typename Quadric<N>::Vec;
    Quadric<N> out;
    Vec e1 = q - p;
    const double l1 = e1.norm();
    if (!(l1 > 0.0))
        return out;
    e1 /= l1;
    Vec e2 = r - p;
    e2 -= e2.dot(e1) * e1;
    const double l2 = e2.norm();
    if (!(l2 > 0.0))
        return out;
    e2 /= l2;
    const double p1 = p.dot(e1), p2 = p.dot(e2);
    for (int i = 0; i < N; ++i)
        for (int j = i; j < N; ++j)
            out.a[Quadric<N>::at(i, j)] = weight * (double(i == j) - e1[i] * e1[j] - e2[i] * e2[j]);
    out.b = weight * (p1 * e1 + p2 * e2 - p);
    out.c = weight * (p.dot(p) - p1 * p1 - p2 * p2);
    return out;
}

// The squared distance to the plane through p with unit normal n (geometry only), times weight.
template <int N>
Quadric<N> plane_quadric(const Vec3d& p, const Vec3d& n, double weight)
{
    Quadric<N> out;
    const double d = -n.dot(p);
    for (int i = 0; i < 3; ++i)
        for (int j = i; j < 3; ++j)
            out.a[Quadric<N>::at(i, j)] = weight * n[i] * n[j];
    out.b.template head<3>() = weight * d * n;
    out.c = weight * d * d;
    return out;
}

// The decimation of one half-edge mesh with N-dimensional quadrics (3: geometry, 6: with color).
template <int N>
class Decimator
{
public:
    using Q = Quadric<N>;
    using Vec = typename Q::Vec;

    Decimator(HalfEdgeMesh& m, const std::vector<std::uint8_t>& locked, const DecimateParams& p,
              DecimateStats& stats)
        : m_(m)
        , locked_(locked)
        , p_(p)
        , stats_(stats)
    {
        // Coordinates about the centre, colors in units of the mean edge length.
        Vec3d lo = Vec3d::Constant(1e300), hi = -lo;
        for (std::size_t v = 0; v < m.positions.size(); ++v)
            if (!m.vertex_deleted[v])
            {
                lo = lo.cwiseMin(m.positions[v].cast<double>());
                hi = hi.cwiseMax(m.positions[v].cast<double>());
            }
        centre_ = m.positions.empty() ? Vec3d::Zero() : Vec3d(0.5 * (lo + hi));
        double edges = 0.0, length = 0.0, area = 0.0;
        std::size_t faces = 0;
        for (std::size_t h = 0; h < m.to.size(); ++h)
            if (!m.halfedge_deleted[h])
            {
                length += double((m.positions[m.to[h]] - m.positions[m.from(h)]).norm());
                edges += 1.0;
            }
        for (std::size_t f = 0; f < m.face_halfedge.size(); ++f)
            if (!m.face_deleted[f])
            {
                area += face_area(std::uint32_t(f));
                ++faces;
            }
        const double edge = edges > 0 ? length / edges : 1.0;
        penalty_ = edge * edge;
        // With colors in the quadrics the collapses keep color edges already; the cost made
        // them worse there (the sample at 10 %: Hausdorff 1.00 -> 1.67, color error equal).
        boundary_ = p.color_boundary && p.color == DecimateColor::Mean && !m.colors.empty();
        flagged_ = std::any_of(m.flags.begin(), m.flags.end(),
                               [](std::uint8_t f) { return f & vertex_flag::color_boundary; });
        border_.assign(m.positions.size(), 0);
        tbb::parallel_for(tbb::blocked_range<std::uint32_t>(
                              0, static_cast<std::uint32_t>(m.positions.size()), 4096),
                          [&](const tbb::blocked_range<std::uint32_t>& r)
                          {
                              for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                                  border_[v] = !m.vertex_deleted[v] && m.is_boundary_vertex(v);
                          });
        find_color_boundary();
        mean_area_ = faces > 0 && area > 0 ? area / double(faces) : 1.0;
        color_scale_ = p.color_weight * edge / 255.0;
        build_quadrics();
    }

    // Collapses until the face count reaches `target` or the cheapest collapse costs more
    // than max_error (as a distance). `live_faces` counts every face of the result.
    //
    // The heap is lazy: a collapse does not re-plan the edges round the merged vertex, it marks
    // them stale. Their queued costs are lower bounds (a merged quadric is the sum of two, each
    // >= 0), so a stale edge popped is planned again and either is still the cheapest (collapsed)
    // or goes back with its new cost: the same order as re-planning every edge at once, for a
    // fraction of the plans. Where a cost can fall (a merge takes an edge off a color boundary)
    // the edges are re-planned at once instead, and before stopping at max_error every stale edge
    // is, so that none cheaper than the limit is left.
    void run(std::size_t live_faces, std::size_t target, const Progress* progress)
    {
        if (m_.to.size() >= (std::size_t(1) << 31))
            throw InvalidInput("decimate: more than 2^31 half-edges");
        // Every edge's first plan, in parallel (each reads the mesh only), then one heap.
        std::vector<Entry> first(m_.to.size(), Entry{-1.0f, 0, 0});
        tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, std::uint32_t(m_.to.size()), 4096),
                          [&](const tbb::blocked_range<std::uint32_t>& r)
                          {
                              for (std::uint32_t h = r.begin(); h != r.end(); ++h)
                              {
                                  Plan plan;
                                  if (h < m_.opposite[h] && !m_.halfedge_deleted[h] &&
                                      planned(h, plan))
                                      first[h] = entry(h, plan);
                              }
                          });
        std::erase_if(first, [](const Entry& e) { return e.cost < 0.0f; });
        state_.assign(m_.to.size(), 0);
        // An edge has more than one heap entry only where costs can fall (the boundary cost) or
        // stale edges are refreshed (max_error): then the live entry is told by its cost.
        track_ = boundary_ || p_.max_error > 0;
        if (track_)
            cost_.assign(m_.to.size(), 0.0f);
        for (const Entry& e : first)
        {
            state_[e.edge] = kQueued | (e.across ? kAcross : 0);
            if (track_)
                cost_[e.edge] = e.cost;
        }
        heap_ = std::priority_queue<Entry>(std::less<Entry>(), std::move(first));
        const std::size_t start = live_faces;
        const double max_cost = p_.max_error > 0 ? p_.max_error * p_.max_error
                                                 : std::numeric_limits<double>::infinity();
        while (live_faces > target && !heap_.empty())
        {
            const Entry e = heap_.top();
            const std::uint32_t h = e.edge;
            if (!(state_[h] & kQueued) ||
                (track_ && (e.cost != cost_[h] || e.across != bool(state_[h] & kAcross))))
            {
                heap_.pop(); // replaced by a later entry of the same edge
                continue;
            }
            if (total_cost(e.cost, e.across) > max_cost)
            {
                if (stale_.empty())
                    break; // every other cost is at least this
                refresh(); // stale costs are lower bounds only: know them before stopping
                continue;
            }
            heap_.pop();
            state_[h] = 0;
            if (m_.halfedge_deleted[h] || m_.opposite[h] < h)
                continue; // gone, or no longer the edge's key (its key was queued instead)
            Plan plan;
            if (!planned(h, plan))
                continue;
            if (const Entry now = entry(h, plan); now < e && !heap_.empty() && now < heap_.top())
            {
                queue(h, plan); // dearer than it was: back in line
                continue;
            }
            if (total_cost(plan.cost, plan.across) > max_cost)
                continue;
            if (!is_collapse_ok(m_, plan.h))
            {
                ++stats_.rejected_topology;
                continue;
            }
            if (collapse_flips(m_, plan.h, plan.position, kMinCos))
            {
                ++stats_.rejected_flip;
                continue;
            }
            const std::uint32_t keep = m_.to[plan.h], gone = m_.from(plan.h);
            const std::size_t removed = std::size_t(!m_.is_boundary(plan.h)) +
                                        std::size_t(!m_.is_boundary(m_.opposite[plan.h]));
            collapse_edge(m_, plan.h);
            m_.positions[keep] = plan.position;
            if (!m_.colors.empty())
                m_.colors[keep] = plan.color;
            quadric_[keep] += quadric_[gone];
            color_boundary_[keep] |= color_boundary_[gone];
            if (flagged_)
                m_.flags[keep] |= m_.flags[gone] & vertex_flag::color_boundary;
            border_[keep] |= border_[gone]; // a collapse makes no new border vertex
            live_faces -= removed;
            ++stats_.collapses;
            stats_.boundary_collapses += plan.across;
            stats_.max_error = std::max(stats_.max_error, std::sqrt(plan.cost));
            m_.for_each_outgoing(keep, [&](std::uint32_t g) { touch(g); });
            if ((stats_.collapses & 4095) == 0)
                report(progress, "decimate", start - live_faces, start - target);
        }
        stats_.reached_target = target == 0 || live_faces <= target; // 0: max_error alone
    }

private:
    // A queued collapse, 8 bytes (the heap of a 1M-vertex mesh holds 3M): collapses across a
    // color boundary come after all others, then the cheapest first.
    struct Entry
    {
        float cost;
        std::uint32_t edge : 31;
        std::uint32_t across : 1;
        bool operator<(const Entry& o) const // std::priority_queue is a max-heap: "pops later"
        {
            if (across != o.across)
                return across > o.across;
            return cost != o.cost ? cost > o.cost : edge > o.edge;
        }
    };
    struct Plan
    {
        std::uint32_t h = 0; // collapse from(h) into to[h]
        Vec3f position;
        Rgb8 color{};
        double cost = 0.0;   // the quadric error
        bool across = false; // across a color boundary: costs penalty_ more
    };

    static Entry entry(std::uint32_t key, const Plan& plan)
    {
        return {float(plan.cost), key, plan.across ? 1u : 0u};
    }
    // The cost counted against max_error: the quadric error, and the penalty when across.
    double total_cost(double cost, bool across) const { return cost + (across ? penalty_ : 0.0); }

    // The two colors are more than tau apart.
    bool crosses_boundary(std::uint32_t u, std::uint32_t v) const
    {
        return boundary_ && color_distance(m_.colors[u], m_.colors[v], p_.color_metric) > p_.tau;
    }

    // A vertex is on a color boundary when the scan said so (its flag) or a neighbour's color
    // is more than tau away.
    void find_color_boundary()
    {
        color_boundary_.assign(m_.positions.size(), 0);
        if (!boundary_)
            return;
        tbb::parallel_for(
            tbb::blocked_range<std::uint32_t>(0, static_cast<std::uint32_t>(m_.positions.size()),
                                              4096),
            [&](const tbb::blocked_range<std::uint32_t>& r)
            {
                for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                {
                    if (m_.vertex_deleted[v] || m_.is_isolated(v))
                        continue;
                    bool on = m_.flags[v] & vertex_flag::color_boundary;
                    m_.for_each_outgoing(v, [&](std::uint32_t g)
                                         { on = on || crosses_boundary(v, m_.to[g]); });
                    color_boundary_[v] = on;
                }
            });
    }

    double face_area(std::uint32_t f) const
    {
        const auto t = m_.face_vertices(f);
        return 0.5 * double((m_.positions[t[1]] - m_.positions[t[0]])
                                .cross(m_.positions[t[2]] - m_.positions[t[0]])
                                .norm());
    }

    Vec point(std::uint32_t v) const
    {
        Vec x;
        x.template head<3>() = m_.positions[v].cast<double>() - centre_;
        if constexpr (N == 6)
        {
            const Rgb8 c = m_.colors[v];
            x.template tail<3>() = color_scale_ * Vec3d(c.r, c.g, c.b);
        }
        return x;
    }

    void build_quadrics()
    {
        quadric_.assign(m_.positions.size(), Q{});
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, m_.positions.size(), 1024),
            [&](const tbb::blocked_range<std::size_t>& r)
            {
                for (std::size_t i = r.begin(); i != r.end(); ++i)
                {
                    const auto v = static_cast<std::uint32_t>(i);
                    if (m_.vertex_deleted[v] || m_.is_isolated(v))
                        continue;
                    Q q;
                    m_.for_each_outgoing(
                        v,
                        [&](std::uint32_t h)
                        {
                            if (!m_.is_boundary(h))
                            {
                                const std::uint32_t f = m_.face[h];
                                const auto t = m_.face_vertices(f);
                                q += face_quadric<N>(point(t[0]), point(t[1]), point(t[2]),
                                                     face_area(f) / mean_area_);
                            }
                            // Border planes at both ends of each border edge: the border
                            // stays where it is.
                            for (const std::uint32_t b : {h, m_.opposite[h]})
                                if (m_.is_boundary(b))
                                {
                                    const std::uint32_t inside = m_.opposite[b];
                                    const auto t = m_.face_vertices(m_.face[inside]);
                                    const Vec3d a = m_.positions[t[0]].cast<double>();
                                    const Vec3d n =
                                        (m_.positions[t[1]].cast<double>() - a)
                                            .cross(m_.positions[t[2]].cast<double>() - a);
                                    const Vec3d p0 = m_.positions[m_.from(b)].cast<double>();
                                    const Vec3d e = m_.positions[m_.to[b]].cast<double>() - p0;
                                    const Vec3d side = e.cross(n);
                                    if (side.norm() > 0.0)
                                        q += plane_quadric<N>(p0 - centre_, side.normalized(),
                                                              kBoundaryWeight * e.squaredNorm() /
                                                                  mean_area_);
                                }
                        });
                    quadric_[v] = q;
                }
            });
    }

    // The best target of edge h's collapse and its cost; false when the edge may not collapse.
    // The border never moves: a border vertex merged with an inner one stays where it is, and
    // two border vertices merge at a point of their border edge.
    bool planned(std::uint32_t edge, Plan& plan) const
    {
        std::uint32_t h = edge;
        std::uint32_t u = m_.from(h), v = m_.to[h];
        if (locked_[u] || locked_[v] || u == v)
            return false;
        if (border_[u] && !border_[v])
        {
            h = m_.opposite[h]; // keep the border vertex
            std::swap(u, v);
        }
        const bool border_u = border_[u], border_v = border_[v];
        // A color-boundary vertex merged with one off the boundary stays as it is (position and
        // color), as a border vertex does; the collapse costs the penalty.
        bool color_u = color_boundary_[u], color_v = color_boundary_[v]; // all 0 without boundary_
        if (!border_u && !border_v && color_u && !color_v)
        {
            h = m_.opposite[h];
            std::swap(u, v);
            std::swap(color_u, color_v);
        }
        const bool snap = !border_u && !border_v && color_v && !color_u;
        Q q = quadric_[u];
        q += quadric_[v];
        const Vec xu = point(u), xv = point(v), mid = 0.5 * (xu + xv);
        Vec best = mid;
        double cost = std::numeric_limits<double>::infinity();
        const auto consider = [&](Vec x)
        {
            if constexpr (N == 6)
                x.template tail<3>() =
                    on_segment(x.template tail<3>(), xu.template tail<3>(), xv.template tail<3>());
            if (border_v && !border_u)
                x.template head<3>() = xv.template head<3>();
            else if (border_u && border_v)
                x.template head<3>() =
                    on_segment(x.template head<3>(), xu.template head<3>(), xv.template head<3>());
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
            const double reach = 2.0 * (xu - xv).template head<3>().norm();
            if ((x.template head<3>() - mid.template head<3>()).norm() <= reach)
                consider(x);
        }
        if (!snap)
            for (const Vec& x : {xu, xv, mid}) // the thesis' fallback: best of v1, v2, midpoint
                consider(x);
        if (!std::isfinite(cost))
            return false;
        plan.h = h;
        plan.across = color_u != color_v || crosses_boundary(u, v);
        plan.cost = cost;
        plan.position = (best.template head<3>() + centre_).template cast<float>();
        if (!m_.colors.empty())
            plan.color = snap ? m_.colors[v] : color_of(best, u, v);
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
        const Rgb8 a = m_.colors[u], b = m_.colors[v];
        if constexpr (N == 6)
        {
            if (color_scale_ > 0.0)
            {
                const Vec3d c = x.template tail<3>() / color_scale_;
                auto channel = [](double value)
                { return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 255.0))); };
                return {channel(c[0]), channel(c[1]), channel(c[2])};
            }
        }
        (void)x;
        auto mean = [](std::uint8_t p, std::uint8_t q)
        { return static_cast<std::uint8_t>((unsigned(p) + unsigned(q) + 1) / 2); };
        return {mean(a.r, b.r), mean(a.g, b.g), mean(a.b, b.b)};
    }

    // Edge h's neighbourhood changed: a queued edge is marked stale (planned again when it
    // comes up), one not queued (refused before, or a new key) is planned and queued. With the
    // color-boundary cost an edge's cost can fall (a merged color off the boundary): planned now.
    void touch(std::uint32_t h)
    {
        const std::uint32_t key = std::min(h, m_.opposite[h]);
        if ((state_[key] & kQueued) && !boundary_)
        {
            if (!(state_[key] & kStale))
            {
                state_[key] |= kStale;
                stale_.push_back(key);
            }
            return;
        }
        Plan plan;
        if (planned(key, plan))
            queue(key, plan);
        else
            state_[key] = 0; // an entry left in the heap is skipped
    }

    // A fresh entry for the key; an older one in the heap no longer matches cost_ and is skipped.
    void queue(std::uint32_t key, const Plan& plan)
    {
        const Entry e = entry(key, plan);
        heap_.push(e);
        if (track_)
            cost_[key] = e.cost;
        state_[key] = kQueued | (plan.across ? kAcross : 0);
    }

    // Every stale edge planned again and queued with its cost now.
    void refresh()
    {
        for (const std::uint32_t key : stale_)
        {
            if (!(state_[key] & kStale))
                continue; // popped since
            Plan plan;
            if (!m_.halfedge_deleted[key] && m_.opposite[key] > key && planned(key, plan))
                queue(key, plan);
            else
                state_[key] = 0;
        }
        stale_.clear();
    }

    HalfEdgeMesh& m_;
    const std::vector<std::uint8_t>& locked_;
    const DecimateParams& p_;
    DecimateStats& stats_;
    Vec3d centre_ = Vec3d::Zero();
    double mean_area_ = 1.0, color_scale_ = 0.0, penalty_ = 0.0;
    bool boundary_ = false;
    std::vector<std::uint8_t> color_boundary_; // per vertex, see find_color_boundary()
    std::vector<std::uint8_t> border_;         // per vertex: on an open border
    std::vector<Q> quadric_;
    static constexpr std::uint8_t kQueued = 1, kStale = 2, kAcross = 4;
    std::vector<std::uint8_t> state_; // per edge key: in the heap, planned on an old state, across
    std::vector<float> cost_;         // per edge key: the cost of its live heap entry (when track_)
    bool track_ = false;              // an edge may have more than one entry (see run())
    bool flagged_ = false;            // some vertex has the scan's color-boundary flag
    std::vector<std::uint32_t> stale_; // keys marked stale since the last refresh()
    std::priority_queue<Entry> heap_;
};

// Faces the collapses must leave alone: those on an edge with more than two faces, and those
// whose orientation disagrees with an earlier neighbour's (the half-edge structure cannot hold
// either), and degenerate ones. keep[f] is set for each.
std::vector<std::uint8_t> faces_to_keep(const TriMesh& mesh, const VertexAdjacency& adj)
{
    std::vector<std::uint8_t> keep(mesh.face_count(), 0);
    // Non-manifold edges, from the adjacency table.
    auto edge_faces = [&](std::uint32_t a, std::uint32_t b)
    {
        const auto n = adj.neighbors_of(a);
        const auto it = std::lower_bound(n.begin(), n.end(), b);
        return it != n.end() && *it == b
                   ? adj.faces_on_edge[adj.offsets[a] + std::size_t(it - n.begin())]
                   : std::uint8_t(0);
    };
    // Directed edges used twice: the later face disagrees on orientation.
    std::vector<std::uint64_t> directed;
    directed.reserve(3 * mesh.face_count());
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        const Face& t = mesh.faces[f];
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        {
            keep[f] = 1; // a degenerate face stays as it came (the input's, not ours)
            continue;
        }
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t a = t[k], b = t[(k + 1) % 3];
            if (edge_faces(a, b) > 2)
                keep[f] = 1;
        }
        if (!keep[f])
            for (int k = 0; k < 3; ++k)
                directed.push_back(std::uint64_t(t[k]) << 32 | t[(k + 1) % 3]);
    }
    std::sort(directed.begin(), directed.end());
    if (std::adjacent_find(directed.begin(), directed.end()) == directed.end())
        return keep; // every directed edge once: nothing else to keep
    // Rare: replay the faces in order and keep those reusing a directed edge.
    std::unordered_set<std::uint64_t> used;
    used.reserve(directed.size());
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        if (keep[f])
            continue;
        const Face& t = mesh.faces[f];
        std::uint64_t e[3];
        bool clash = false;
        for (int k = 0; k < 3; ++k)
        {
            e[k] = std::uint64_t(t[k]) << 32 | t[(k + 1) % 3];
            clash = clash || used.count(e[k]) > 0;
        }
        if (clash)
            keep[f] = 1;
        else
            used.insert(e, e + 3);
    }
    return keep;
}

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

    // Non-manifold parts are kept as they are, their vertices locked.
    const VertexAdjacency adj = build_adjacency(mesh.faces, mesh.vertex_count());
    const std::vector<std::uint8_t> keep = faces_to_keep(mesh, adj);
    std::vector<std::uint8_t> locked(mesh.vertex_count(), 0);
    TriMesh work = mesh; // every channel; the faces are sorted into work's and kept ones
    work.faces.clear();
    std::vector<Face> kept;
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
        if (keep[f])
        {
            kept.push_back(mesh.faces[f]);
            for (const std::uint32_t v : mesh.faces[f])
                locked[v] = 1;
        }
        else
            work.faces.push_back(mesh.faces[f]);
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
        if (adj.kind[v] == VertexKind::NonManifold)
            locked[v] = 1; // a bowtie: the half-edge build splits it into one vertex per fan
    HalfEdgeMesh he = build_half_edge_mesh(work);
    locked.resize(he.positions.size(), 1); // the fans' copies of a bowtie vertex stay too
    st.kept_faces = kept.size();
    for (const std::uint8_t l : locked)
        st.locked_vertices += l;

    const std::size_t live = he.face_halfedge.size() + kept.size();
    if (p.color == DecimateColor::Quadric && mesh.has_colors())
        Decimator<6>(he, locked, p, st).run(live, target, progress);
    else
        Decimator<3>(he, locked, p, st).run(live, target, progress);
    report(progress, "decimate", 1, 1);

    std::vector<std::uint32_t> birth;
    TriMesh out = to_tri_mesh(he, &birth);
    if (!kept.empty())
    {
        std::vector<std::uint32_t> index(he.positions.size(), kNoIndex);
        for (std::size_t i = 0; i < birth.size(); ++i)
            index[birth[i]] = static_cast<std::uint32_t>(i);
        for (const Face& f : kept)
            out.faces.push_back({index[f[0]], index[f[1]], index[f[2]]});
    }
    out.origin = mesh.origin;
    if (out.has_normals())
        compute_normals(out);
    mesh = std::move(out);
    return result;
}

} // namespace colorsurf::mesh
