// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/smooth.h"

#include "colorsurf/core/error.h"
#include "colorsurf/mesh/adjacency.h"
#include "colorsurf/mesh/normals.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <type_traits>
#include <vector>

namespace colorsurf::mesh
{

MeshSmoothParams resolve(const MeshSmoothParams& params)
{
    MeshSmoothParams p = params;
    check_param_limits(p, "MeshSmoothParams");
    if (p.method == SmoothMethod::Taubin)
    {
        if (p.mu == 0.0)
        {
            if (!(p.kpb < 1.0 / p.lambda))
                throw InvalidParameter(
                    "MeshSmoothParams.kpb must be < 1/lambda = " + readable_number(1.0 / p.lambda) +
                    ", not " + readable_number(p.kpb));
            p.mu = 1.0 / (p.kpb - 1.0 / p.lambda); // k_PB = 1/λ + 1/μ (4.27)
        }
        if (!(p.mu < -p.lambda))
            throw InvalidParameter(
                params.mu == 0.0
                    ? "MeshSmoothParams.kpb = " + readable_number(p.kpb) +
                          " is too small for lambda = " + readable_number(p.lambda) +
                          ": mu = 1/(kpb - 1/lambda) rounds to -lambda"
                    : "MeshSmoothParams.mu must be < -lambda = " + readable_number(-p.lambda) +
                          ", not " + readable_number(p.mu));
        p.kpb = 1.0 / p.lambda + 1.0 / p.mu;
    }
    if (p.method == SmoothMethod::Desbrun)
    {
        p.weights = SmoothWeights::Cotan;
        if (p.step == 0.0)
            p.step = p.implicit ? 1.0 : 0.1;
    }
    return p;
}

namespace
{

using Vec4f = Eigen::Vector4f; // a position padded to 16 bytes (the uniform passes)

constexpr float kMaxCot = 1e3f; // a corner of ~0.06 degrees; beyond, a cotangent is noise

// The smoothing state shared by every pass: the table, which vertices move, the two buffers.
struct Smoother
{
    const VertexAdjacency& adj;
    std::vector<std::uint8_t> moves; // 0 fixed, 1 free, 2 border (moves along the border)
    std::atomic<std::size_t> clamped{0};

    // cot of the corner at o in triangle (i, j, o), clamped.
    float cot(const std::vector<Vec3f>& x, std::uint32_t i, std::uint32_t j, std::uint32_t o)
    {
        const Vec3f a = x[i] - x[o], b = x[j] - x[o];
        const float cross = a.cross(b).norm();
        const float dot = a.dot(b);
        if (!(cross * kMaxCot > std::abs(dot)))
        {
            clamped.fetch_add(1, std::memory_order_relaxed);
            return dot >= 0 ? kMaxCot : -kMaxCot;
        }
        return dot / cross;
    }

    float weight(const std::vector<Vec3f>& x, SmoothWeights w, std::uint32_t i, std::size_t slot)
    {
        const std::uint32_t j = adj.neighbors[slot];
        switch (w)
        {
        case SmoothWeights::Uniform:
            return 1.0f;
        case SmoothWeights::Fujiwara:
            return 1.0f / std::max((x[j] - x[i]).norm(), 1e-20f);
        case SmoothWeights::Cotan:
        default:
        {
            float c = 0.0f;
            for (int k = 0; k < 2; ++k)
                if (const std::uint32_t o = adj.opposite[2 * slot + k]; o != VertexAdjacency::kNone)
                    c += cot(x, i, j, o);
            return c;
        }
        }
    }

    // The share of slot s (edge i-j) in the area of i's one ring: each face around i shows on
    // two of its slots, so half of each face on the edge (a quarter of its cross product).
    float ring_area(const std::vector<Vec3f>& x, std::uint32_t i, std::size_t slot) const
    {
        const std::uint32_t j = adj.neighbors[slot];
        float area = 0.0f;
        for (int k = 0; k < 2; ++k)
            if (const std::uint32_t o = adj.opposite[2 * slot + k]; o != VertexAdjacency::kNone)
                area += 0.25f * (x[j] - x[i]).cross(x[o] - x[i]).norm();
        return area;
    }

    // One umbrella pass for one kind of weights: out = in + f * (weighted mean of the
    // neighbours - in). P is Vec3f, or Vec4f for uniform weights (padded: one aligned load a
    // neighbour, and the plain sum of the neighbours is a third of the general loop's work).
    template <SmoothWeights W, class P>
    void pass(const std::vector<P>& in, std::vector<P>& out, float f)
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.size(), 2048),
                          [&](const tbb::blocked_range<std::size_t>& r)
                          {
                              // Raw pointers: the writes through `out` could alias the
                              // vectors' own pointers, which would be reloaded each time.
                              const std::uint32_t* nbr = adj.neighbors.data();
                              const std::uint32_t* offsets = adj.offsets.data();
                              const std::uint8_t* move = moves.data();
                              const P* from = in.data();
                              P* to = out.data();
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                              {
                                  const P x = from[i];
                                  to[i] = x;
                                  if (move[i] == 0)
                                      continue;
                                  P sum = P::Zero();
                                  float total = 0.0f;
                                  const std::size_t first = offsets[i], last = offsets[i + 1];
                                  if (move[i] == 2)
                                  {
                                      // A border vertex follows its two border neighbours only
                                      // (uniformly): it slides along the border, never off it.
                                      for (std::size_t s = first; s < last; ++s)
                                          if (adj.faces_on_edge[s] == 1)
                                          {
                                              sum += from[nbr[s]] - x;
                                              total += 1.0f;
                                          }
                                  }
                                  else if constexpr (W == SmoothWeights::Uniform)
                                  {
                                      // Two sums, so the additions do not wait on each other.
                                      P odd = P::Zero();
                                      std::size_t s = first;
                                      for (; s + 1 < last; s += 2)
                                      {
                                          sum += from[nbr[s]];
                                          odd += from[nbr[s + 1]];
                                      }
                                      if (s < last)
                                          sum += from[nbr[s]];
                                      total = float(last - first);
                                      sum += odd - total * x;
                                  }
                                  else
                                  {
                                      const auto v = static_cast<std::uint32_t>(i);
                                      for (std::size_t s = first; s < last; ++s)
                                      {
                                          const float wij = weight(in, W, v, s);
                                          sum += wij * (from[nbr[s]] - x);
                                          total += wij;
                                      }
                                  }
                                  if (std::abs(total) > 1e-20f)
                                      to[i] = x + (f / total) * sum;
                              }
                          });
    }

    // Desbrun's explicit step (4.28-4.29): x += dt / (4A) * sum (cot a + cot b)(x_j - x_i).
    void flow(const std::vector<Vec3f>& in, std::vector<Vec3f>& out, float dt)
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.size(), 2048),
                          [&](const tbb::blocked_range<std::size_t>& r)
                          {
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                              {
                                  out[i] = in[i];
                                  if (moves[i] != 1)
                                      continue;
                                  const auto v = static_cast<std::uint32_t>(i);
                                  Vec3f sum = Vec3f::Zero();
                                  float area = 0.0f;
                                  for (std::size_t s = adj.offsets[i]; s < adj.offsets[i + 1]; ++s)
                                  {
                                      const std::uint32_t j = adj.neighbors[s];
                                      sum +=
                                          weight(in, SmoothWeights::Cotan, v, s) * (in[j] - in[i]);
                                      area += ring_area(in, v, s);
                                  }
                                  if (area > 1e-30f)
                                      out[i] = in[i] + (dt / (4.0f * area)) * sum;
                              }
                          });
    }
};

// The sum of term(i) over [0, n) in parallel, split the same way for any thread count (a
// deterministic reduce), so the result does not depend on threads either.
template <class Term, class T = std::invoke_result_t<Term, std::size_t>>
T parallel_sum(std::size_t n, Term term, T zero = T(0))
{
    return tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::size_t>(0, n, 16384), zero,
        [&](const tbb::blocked_range<std::size_t>& r, T acc)
        {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                acc += term(i);
            return acc;
        },
        std::plus<>());
}

// Desbrun's implicit step: (D + dt L) x' = D x with D = diag(4 A_i) and L the cotangent
// Laplacian (negative cotangent sums clamped to 0, so the matrix is symmetric positive definite).
// Fixed vertices are known values moved to the right-hand side. Conjugate gradients with a
// diagonal preconditioner, warm started from the current positions, the three coordinates
// together: one parallel pass over the CSR table serves all three (Eigen's ConjugateGradient,
// one column at a time on one core, took 5.2 s for 10 steps on 100k vertices).
// Returns the iterations.
std::size_t implicit_step(Smoother& sm, std::vector<Vec3f>& x, double dt)
{
    using Col = Eigen::Array3d; // one value per coordinate
    const VertexAdjacency& adj = sm.adj;
    const std::uint32_t* nbr = adj.neighbors.data();
    const std::size_t n = x.size();
    std::vector<double> off(adj.neighbors.size(), 0.0); // dt w_ij between two free vertices
    std::vector<double> diag(n, 1.0), inverse(n, 1.0);  // the preconditioner: 1 / diag
    std::vector<Vec3d> u(n), b(n, Vec3d::Zero()), r(n, Vec3d::Zero()), z(n), p(n), q(n);
    const auto free = [&](std::size_t i) { return sm.moves[i] == 1; };
    const auto each = [&](auto&& f)
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                          [&](const tbb::blocked_range<std::size_t>& range)
                          {
                              for (std::size_t i = range.begin(); i != range.end(); ++i)
                                  f(i);
                          });
    };
    each(
        [&](std::size_t i)
        {
            u[i] = x[i].cast<double>();
            if (!free(i))
                return;
            const auto v = static_cast<std::uint32_t>(i);
            double area = 0.0, diagonal = 0.0;
            Vec3d known = Vec3d::Zero();
            for (std::size_t s = adj.offsets[i]; s < adj.offsets[i + 1]; ++s)
            {
                const double w =
                    dt * std::max(0.0, double(sm.weight(x, SmoothWeights::Cotan, v, s)));
                area += double(sm.ring_area(x, v, s));
                diagonal += w;
                if (free(nbr[s]))
                    off[s] = w;
                else
                    known += w * x[nbr[s]].cast<double>();
            }
            const double d = 4.0 * std::max(area, 1e-30);
            diag[i] = d + diagonal;
            inverse[i] = 1.0 / diag[i];
            b[i] = d * x[i].cast<double>() + known;
        });
    // (A y)_i for a free vertex; 0 for a fixed one (its row is out of the system).
    const auto times = [&](const std::vector<Vec3d>& y, std::size_t i)
    {
        if (!free(i))
            return Vec3d(Vec3d::Zero());
        Vec3d sum = diag[i] * y[i];
        for (std::size_t s = adj.offsets[i]; s < adj.offsets[i + 1]; ++s)
            sum -= off[s] * y[nbr[s]];
        return sum;
    };
    const Col zero = Col::Zero();
    Eigen::Array<double, 6, 1> start = parallel_sum(
        n,
        [&](std::size_t i)
        {
            r[i] = b[i] - times(u, i);
            z[i] = inverse[i] * r[i];
            p[i] = z[i];
            Eigen::Array<double, 6, 1> out;
            out.head<3>() = r[i].array().square();
            out.tail<3>() = r[i].array() * z[i].array();
            return out;
        },
        Eigen::Array<double, 6, 1>::Zero().eval());
    // The residual relative to the first one, which is the size of the step (dt L x): relative
    // to |b| (about |D x|) it would stop early on scans far from the origin, whose |x| is large.
    const Col r0 = start.head<3>();
    Col rz = start.tail<3>();
    constexpr double kTolerance = 1e-5;
    constexpr std::size_t kMaxIterations = 2000;
    std::size_t iterations = 0;
    while (iterations < kMaxIterations)
    {
        const Col pq = parallel_sum(
            n,
            [&](std::size_t i)
            {
                q[i] = times(p, i);
                return Col(p[i].array() * q[i].array());
            },
            zero);
        const Col alpha = (pq > 0.0).select(rz / pq, 0.0);
        const Eigen::Array<double, 6, 1> sums = parallel_sum(
            n,
            [&](std::size_t i)
            {
                u[i].array() += alpha * p[i].array();
                r[i].array() -= alpha * q[i].array();
                z[i] = inverse[i] * r[i];
                Eigen::Array<double, 6, 1> out;
                out.head<3>() = r[i].array().square();
                out.tail<3>() = r[i].array() * z[i].array();
                return out;
            },
            Eigen::Array<double, 6, 1>::Zero().eval());
        const Col rr = sums.head<3>(), rz_next = sums.tail<3>();
        ++iterations;
        if ((rr <= kTolerance * kTolerance * r0).all())
            break;
        const Col beta = (rz > 0.0).select(rz_next / rz, 0.0);
        each([&](std::size_t i) { p[i] = (z[i].array() + beta * p[i].array()).matrix(); });
        rz = rz_next;
    }
    each(
        [&](std::size_t i)
        {
            if (free(i) && u[i].allFinite())
                x[i] = u[i].cast<float>();
        });
    return iterations;
}

// Whether border vertex v turns by more than 60 degrees between its two border neighbours.
bool border_corner(const VertexAdjacency& adj, const std::vector<Vec3f>& x, std::size_t v)
{
    std::uint32_t ends[2];
    int n = 0;
    for (std::size_t s = adj.offsets[v]; s < adj.offsets[v + 1] && n < 2; ++s)
        if (adj.faces_on_edge[s] == 1)
            ends[n++] = adj.neighbors[s];
    if (n < 2)
        return true;
    const Vec3f in = (x[v] - x[ends[0]]).normalized(), out = (x[ends[1]] - x[v]).normalized();
    return !(in.dot(out) >= 0.5f); // the same either way round the border
}

double volume_of(const std::vector<Vec3f>& x, const std::vector<Face>& faces)
{
    return parallel_sum(faces.size(),
                        [&](std::size_t i)
                        {
                            const Face& f = faces[i];
                            return x[f[0]].cast<double>().dot(
                                x[f[1]].cast<double>().cross(x[f[2]].cast<double>()));
                        }) /
           6.0;
}

// Scales x about its centroid so that the enclosed volume is `volume` again.
void rescale_volume(std::vector<Vec3f>& x, const std::vector<Face>& faces, double volume)
{
    const double now = volume_of(x, faces);
    if (!(now != 0.0) || (now > 0) != (volume > 0))
        return;
    const double scale = std::cbrt(volume / now);
    Vec3d centroid = Vec3d::Zero();
    for (const Vec3f& p : x)
        centroid += p.cast<double>();
    centroid /= double(x.size());
    for (Vec3f& p : x)
        p = (centroid + scale * (p.cast<double>() - centroid)).cast<float>();
}

double mean_edge_length(const VertexAdjacency& adj, const std::vector<Vec3f>& x)
{
    const double sum = parallel_sum(x.size(),
                                    [&](std::size_t i)
                                    {
                                        double s = 0.0;
                                        for (const std::uint32_t j : adj.neighbors_of(i))
                                            s += double((x[j] - x[i]).norm());
                                        return s;
                                    });
    return adj.neighbors.empty() ? 0.0 : sum / double(adj.neighbors.size());
}

// Laplace (a λ pass an iteration) or Taubin (a λ pass, then a μ pass) on positions x.
template <SmoothWeights W, class P>
void umbrella(Smoother& sm, std::vector<P>& x, const MeshSmoothParams& p, const Progress* progress)
{
    std::vector<P> y(x.size());
    for (std::uint32_t it = 0; it < p.iterations; ++it)
    {
        report(progress, "smooth mesh", it, p.iterations);
        sm.pass<W>(x, y, static_cast<float>(p.lambda));
        if (p.method == SmoothMethod::Taubin)
            sm.pass<W>(y, x, static_cast<float>(p.mu));
        else
            x.swap(y);
    }
}

} // namespace

namespace
{

// Three significant digits, for a message.
std::string about(double v)
{
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return text;
}

// The roughness a smoother lowers: the sum over the vertices that move of their squared
// distance from the mean of their neighbours (the uniform Laplacian).
double roughness(const Smoother& sm, std::span<const Vec3f> x)
{
    return parallel_sum(x.size(),
                        [&](std::size_t i)
                        {
                            const auto ring = sm.adj.neighbors_of(i);
                            if (sm.moves[i] == 0 || ring.empty())
                                return 0.0;
                            Vec3d mean = Vec3d::Zero();
                            for (const std::uint32_t j : ring)
                                mean += x[j].cast<double>();
                            return (x[i].cast<double>() - mean / double(ring.size())).squaredNorm();
                        });
}

// Divergence: a vertex ends farther outside the input's box than the box's size, or the mesh
// ends rougher than it began (by kRougher: a smoothing lowers the roughness, an unstable one
// raises it each pass). Throws naming the parameter to change.
void check_divergence(const Smoother& sm, std::span<const Vec3f> before,
                      std::span<const Vec3f> after, const MeshSmoothParams& p)
{
    constexpr double kRougher = 4.0;
    BBox box;
    for (const Vec3f& x : before)
        box.add(x.cast<double>());
    const double reach = box.empty() ? 0.0 : box.diagonal();
    std::size_t worst = 0;
    double far = 0.0;
    for (std::size_t i = 0; i < after.size(); ++i)
    {
        const Vec3d x = after[i].cast<double>();
        const double out = x.allFinite() ? (x - x.cwiseMax(box.min).cwiseMin(box.max)).norm()
                                         : std::numeric_limits<double>::infinity();
        if (out > far)
        {
            far = out;
            worst = i;
        }
    }
    std::string what;
    if (far > reach)
        what = "smoothing diverged: vertex " + std::to_string(worst) +
               (std::isfinite(far)
                    ? " moved " + about(far) + " outside the mesh's box of size " + about(reach)
                    : " became infinite");
    else
    {
        // The floor: float rounding of a mesh that was already smooth is no divergence.
        const double floor = double(after.size()) * std::pow(1e-6 * reach, 2);
        const double rough_before = roughness(sm, before), rough_after = roughness(sm, after);
        if (!(rough_after > kRougher * rough_before + floor))
            return;
        what = "smoothing diverged: the mesh ended " +
               about(std::sqrt(rough_after / std::max(rough_before, floor))) +
               " times rougher than it began";
    }
    if (p.method == SmoothMethod::Desbrun && !p.implicit)
        throw InvalidParameter(what + ": MeshSmoothParams.step " + readable_number(p.step) +
                               " is past the explicit flow's stability limit; take a smaller "
                               "step or the implicit one (MeshSmoothParams.implicit)");
    if (p.method == SmoothMethod::Desbrun)
        throw InvalidInput(what + " in the implicit flow (degenerate faces?)");
    throw InvalidParameter(
        what + ": take a smaller MeshSmoothParams.lambda" +
        (p.method == SmoothMethod::Taubin ? " or a MeshSmoothParams.mu closer to -lambda" : "") +
        (p.weights == SmoothWeights::Uniform
             ? std::string()
             : " or MeshSmoothParams.weights uniform (cotangent and Fujiwara weights of thin "
               "faces can overshoot)"));
}

} // namespace

double enclosed_volume(const TriMesh& mesh)
{
    return volume_of(mesh.positions, mesh.faces);
}

MeshSmoothResult smooth_mesh(TriMesh& mesh, const MeshSmoothParams& params,
                             const Progress* progress)
{
    validate(mesh);
    MeshSmoothResult result;
    result.params = resolve(params);
    const MeshSmoothParams& p = result.params;
    MeshSmoothStats& st = result.stats;

    const VertexAdjacency adj = build_adjacency(mesh.faces, mesh.vertex_count());
    st.degenerate_faces = adj.degenerate_faces;
    Smoother sm{adj, std::vector<std::uint8_t>(mesh.vertex_count(), 0)};
    std::size_t free_count = 0;
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
    {
        switch (adj.kind[i])
        {
        case VertexKind::Interior:
            sm.moves[i] = 1;
            ++free_count;
            break;
        case VertexKind::Boundary:
            // Desbrun's flow has no border rule: its border vertices stay; so do corners of
            // the border (a turn of more than 60 degrees), which smoothing would round off.
            if (p.smooth_boundary && p.method != SmoothMethod::Desbrun &&
                !border_corner(adj, mesh.positions, i))
            {
                sm.moves[i] = 2;
                ++free_count;
            }
            else
                ++st.fixed_boundary;
            break;
        case VertexKind::NonManifold:
            ++st.fixed_non_manifold;
            break;
        case VertexKind::Isolated:
            ++st.isolated;
            break;
        }
    }

    const bool closed = st.fixed_boundary == 0 && st.fixed_non_manifold == 0 && free_count > 0 &&
                        adj.degenerate_faces == 0;
    const std::vector<Vec3f> original = mesh.positions;
    const double volume_before = enclosed_volume(mesh);
    std::vector<Vec3f> a = mesh.positions;
    switch (p.method == SmoothMethod::Desbrun ? SmoothWeights::Cotan : p.weights)
    {
    case SmoothWeights::Uniform:
    {
        std::vector<Vec4f> padded(a.size());
        for (std::size_t i = 0; i < a.size(); ++i)
            padded[i] << a[i], 0.0f;
        umbrella<SmoothWeights::Uniform>(sm, padded, p, progress);
        for (std::size_t i = 0; i < a.size(); ++i)
            a[i] = padded[i].head<3>();
        break;
    }
    case SmoothWeights::Fujiwara:
        umbrella<SmoothWeights::Fujiwara>(sm, a, p, progress);
        break;
    case SmoothWeights::Cotan:
    {
        if (p.method != SmoothMethod::Desbrun)
        {
            umbrella<SmoothWeights::Cotan>(sm, a, p, progress);
            break;
        }
        // Desbrun's step is in squared mean edge lengths.
        const double edge = mean_edge_length(adj, a);
        std::vector<Vec3f> b(a.size());
        for (std::uint32_t it = 0; it < p.iterations; ++it)
        {
            report(progress, "smooth mesh", it, p.iterations);
            if (p.implicit)
                st.solver_iterations += implicit_step(sm, a, p.step * edge * edge);
            else
            {
                sm.flow(a, b, static_cast<float>(p.step * edge * edge));
                a.swap(b);
            }
            // Desbrun et al. 1999: a closed mesh is scaled back to its volume after each step,
            // so the flow removes noise without the shrink of mean-curvature flow.
            if (closed && volume_before != 0.0)
                rescale_volume(a, mesh.faces, volume_before);
        }
        break;
    }
    }
    report(progress, "smooth mesh", p.iterations, p.iterations);
    // A stable smoothing keeps every vertex within reach of its neighbours, so near the input's
    // box; an explicit step past its stability limit (or weights that turn negative) grows
    // without bound. Say so rather than hand on an exploded mesh (which is left as it was).
    check_divergence(sm, original, a, p);
    mesh.positions = std::move(a);
    st.clamped_cotangents = sm.clamped.load();

    const double sq =
        parallel_sum(original.size(), [&](std::size_t i)
                     { return double((mesh.positions[i] - original[i]).squaredNorm()); });
    st.moved = parallel_sum(original.size(), [&](std::size_t i)
                            { return std::size_t(mesh.positions[i] != original[i]); });
    st.rms_displacement = original.empty() ? 0.0 : std::sqrt(sq / double(original.size()));
    const double volume_after = enclosed_volume(mesh);
    st.volume_change =
        volume_before != 0.0 ? (volume_after - volume_before) / std::abs(volume_before) : 0.0;
    if (mesh.has_normals())
        compute_normals(mesh);
    return result;
}

} // namespace colorsurf::mesh
