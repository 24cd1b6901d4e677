// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/smooth.h"

#include "colorsurf/core/error.h"
#include "colorsurf/mesh/adjacency.h"
#include "colorsurf/mesh/normals.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <atomic>
#include <cmath>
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
                throw InvalidInput(
                    "MeshSmoothParams.kpb must be < 1/lambda = " + readable_number(1.0 / p.lambda) +
                    ", not " + readable_number(p.kpb));
            p.mu = 1.0 / (p.kpb - 1.0 / p.lambda); // k_PB = 1/λ + 1/μ (4.27)
        }
        if (!(p.mu < -p.lambda))
            throw InvalidInput("MeshSmoothParams.mu must be < -lambda = " +
                               readable_number(-p.lambda) + ", not " + readable_number(p.mu));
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

    // One umbrella pass: out = in + f * (weighted mean of the neighbours - in).
    void pass(const std::vector<Vec3f>& in, std::vector<Vec3f>& out, SmoothWeights w, float f)
    {
        switch (w)
        {
        case SmoothWeights::Uniform:
            return pass_with<SmoothWeights::Uniform>(in, out, f);
        case SmoothWeights::Fujiwara:
            return pass_with<SmoothWeights::Fujiwara>(in, out, f);
        case SmoothWeights::Cotan:
            return pass_with<SmoothWeights::Cotan>(in, out, f);
        }
    }

    // The pass for one kind of weights, so the uniform one (the default) is a plain sum of the
    // neighbours: a third of the instructions of the general loop.
    template <SmoothWeights W>
    void pass_with(const std::vector<Vec3f>& in, std::vector<Vec3f>& out, float f)
    {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.size(), 2048),
                          [&](const tbb::blocked_range<std::size_t>& r)
                          {
                              const std::uint32_t* nbr = adj.neighbors.data();
                              for (std::size_t i = r.begin(); i != r.end(); ++i)
                              {
                                  const Vec3f x = in[i];
                                  out[i] = x;
                                  if (moves[i] == 0)
                                      continue;
                                  Vec3f sum = Vec3f::Zero();
                                  float total = 0.0f;
                                  const std::size_t first = adj.offsets[i],
                                                    last = adj.offsets[i + 1];
                                  if (moves[i] == 2)
                                  {
                                      // A border vertex follows its two border neighbours only
                                      // (uniformly): it slides along the border, never off it.
                                      for (std::size_t s = first; s < last; ++s)
                                          if (adj.faces_on_edge[s] == 1)
                                          {
                                              sum += in[nbr[s]] - x;
                                              total += 1.0f;
                                          }
                                  }
                                  else if constexpr (W == SmoothWeights::Uniform)
                                  {
                                      for (std::size_t s = first; s < last; ++s)
                                          sum += in[nbr[s]];
                                      total = float(last - first);
                                      sum -= total * x;
                                  }
                                  else
                                  {
                                      const auto v = static_cast<std::uint32_t>(i);
                                      for (std::size_t s = first; s < last; ++s)
                                      {
                                          const float wij = weight(in, W, v, s);
                                          sum += wij * (in[nbr[s]] - x);
                                          total += wij;
                                      }
                                  }
                                  if (std::abs(total) > 1e-20f)
                                      out[i] = x + (f / total) * sum;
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

// Desbrun's implicit step: (D + dt L) x' = D x with D = diag(4 A_i) and L the cotangent
// Laplacian (negative cotangent sums clamped to 0, so the matrix is symmetric positive definite).
// Fixed vertices are known values moved to the right-hand side. Conjugate gradients with a
// diagonal preconditioner, warm started from the current positions.
std::size_t implicit_step(Smoother& sm, std::vector<Vec3f>& x, double dt)
{
    const VertexAdjacency& adj = sm.adj;
    const std::size_t n = x.size();
    std::vector<std::int64_t> index(n, -1);
    std::int64_t unknowns = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (sm.moves[i] == 1)
            index[i] = unknowns++;
    if (unknowns == 0)
        return 0;
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(adj.neighbors.size() + static_cast<std::size_t>(unknowns));
    Eigen::MatrixXd rhs(unknowns, 3), guess(unknowns, 3);
    for (std::size_t i = 0; i < n; ++i)
    {
        if (index[i] < 0)
            continue;
        const auto v = static_cast<std::uint32_t>(i);
        double area = 0.0, diagonal = 0.0;
        Eigen::RowVector3d known = Eigen::RowVector3d::Zero();
        for (std::size_t s = adj.offsets[i]; s < adj.offsets[i + 1]; ++s)
        {
            const std::uint32_t j = adj.neighbors[s];
            const double w = std::max(0.0, double(sm.weight(x, SmoothWeights::Cotan, v, s)));
            area += double(sm.ring_area(x, v, s));
            diagonal += dt * w;
            if (index[j] >= 0)
                triplets.emplace_back(index[i], index[j], -dt * w);
            else
                known += dt * w * x[j].cast<double>().transpose();
        }
        const double d = 4.0 * std::max(area, 1e-30);
        triplets.emplace_back(index[i], index[i], d + diagonal);
        rhs.row(index[i]) = d * x[i].cast<double>().transpose() + known;
        guess.row(index[i]) = x[i].cast<double>().transpose();
    }
    Eigen::SparseMatrix<double> m(unknowns, unknowns);
    m.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
    cg.setTolerance(1e-10);
    cg.setMaxIterations(2000);
    cg.compute(m);
    std::size_t iterations = 0;
    Eigen::MatrixXd solved(unknowns, 3);
    for (int c = 0; c < 3; ++c)
    {
        solved.col(c) = cg.solveWithGuess(rhs.col(c), guess.col(c));
        iterations += static_cast<std::size_t>(cg.iterations());
    }
    for (std::size_t i = 0; i < n; ++i)
        if (index[i] >= 0 && solved.row(index[i]).allFinite())
            x[i] = solved.row(index[i]).transpose().cast<float>();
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
    double v = 0.0;
    for (const Face& f : faces)
        v += x[f[0]].cast<double>().dot(x[f[1]].cast<double>().cross(x[f[2]].cast<double>()));
    return v / 6.0;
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
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t s = adj.offsets[i]; s < adj.offsets[i + 1]; ++s)
        {
            sum += double((x[adj.neighbors[s]] - x[i]).norm());
            ++count;
        }
    return count ? sum / double(count) : 0.0;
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
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
    {
        switch (adj.kind[i])
        {
        case VertexKind::Interior:
            sm.moves[i] = 1;
            ++st.moved;
            break;
        case VertexKind::Boundary:
            // Desbrun's flow has no border rule: its border vertices stay; so do corners of
            // the border (a turn of more than 60 degrees), which smoothing would round off.
            if (p.smooth_boundary && p.method != SmoothMethod::Desbrun &&
                !border_corner(adj, mesh.positions, i))
            {
                sm.moves[i] = 2;
                ++st.moved;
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

    const bool closed = st.fixed_boundary == 0 && st.fixed_non_manifold == 0 && st.moved > 0 &&
                        adj.degenerate_faces == 0;
    const std::vector<Vec3f> original = mesh.positions;
    const double volume_before = enclosed_volume(mesh);
    std::vector<Vec3f> a = mesh.positions, b(a.size());
    const double edge = mean_edge_length(adj, a);
    const auto dt = static_cast<float>(p.step * edge * edge);
    for (std::uint32_t it = 0; it < p.iterations; ++it)
    {
        report(progress, "smooth mesh", it, p.iterations);
        switch (p.method)
        {
        case SmoothMethod::Laplace:
            sm.pass(a, b, p.weights, static_cast<float>(p.lambda));
            a.swap(b);
            break;
        case SmoothMethod::Taubin:
            sm.pass(a, b, p.weights, static_cast<float>(p.lambda));
            sm.pass(b, a, p.weights, static_cast<float>(p.mu));
            break;
        case SmoothMethod::Desbrun:
            if (p.implicit)
                st.solver_iterations += implicit_step(sm, a, double(p.step) * edge * edge);
            else
            {
                sm.flow(a, b, dt);
                a.swap(b);
            }
            // Desbrun et al. 1999: a closed mesh is scaled back to its volume after each step,
            // so the flow removes noise without the shrink of mean-curvature flow.
            if (closed && volume_before != 0.0)
                rescale_volume(a, mesh.faces, volume_before);
            break;
        }
    }
    report(progress, "smooth mesh", p.iterations, p.iterations);
    // An explicit step past its stability limit grows without bound; say so rather than
    // hand on infinite coordinates (the mesh is left as it was).
    for (const Vec3f& x : a)
        if (!x.allFinite())
            throw InvalidInput("MeshSmoothParams.step " + readable_number(p.step) +
                               " diverged (positions became infinite): take a smaller step or "
                               "the implicit one");
    mesh.positions = std::move(a);
    st.clamped_cotangents = sm.clamped.load();

    double sq = 0.0;
    for (std::size_t i = 0; i < original.size(); ++i)
        sq += double((mesh.positions[i] - original[i]).squaredNorm());
    st.rms_displacement = original.empty() ? 0.0 : std::sqrt(sq / double(original.size()));
    const double volume_after = enclosed_volume(mesh);
    st.volume_change =
        volume_before != 0.0 ? (volume_after - volume_before) / std::abs(volume_before) : 0.0;
    if (mesh.has_normals())
        compute_normals(mesh);
    return result;
}

} // namespace colorsurf::mesh
