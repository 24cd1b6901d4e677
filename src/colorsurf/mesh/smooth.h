// SPDX-License-Identifier: MIT
// Mesh smoothing (SPEC §8, thesis 4.3): Laplace, Taubin λ|μ and Desbrun's mean-curvature flow
// (explicit and implicit), positions only: colors, faces and every other channel stay.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstdint>

namespace colorsurf::mesh
{

enum class SmoothMethod
{
    Laplace,
    Taubin,
    Desbrun,
};

constexpr std::array<EnumWord<SmoothMethod>, 3> enum_words(SmoothMethod)
{
    return {
        {{SmoothMethod::Laplace, "laplace", "v' = v + λ Δv (thesis 4.23): smooths and shrinks"},
         {SmoothMethod::Taubin, "taubin",
          "a λ step then a μ step (4.24-4.27): smooths without shrinking"},
         {SmoothMethod::Desbrun, "desbrun",
          "mean-curvature flow, cotangent weights (4.28-4.29); a closed mesh keeps its volume"}}};
}

enum class SmoothWeights
{
    Uniform,
    Fujiwara,
    Cotan,
};

constexpr std::array<EnumWord<SmoothWeights>, 3> enum_words(SmoothWeights)
{
    return {
        {{SmoothWeights::Uniform, "uniform", "1 / valence: every neighbour alike"},
         {SmoothWeights::Fujiwara, "fujiwara",
          "1 / edge length, normalized: near neighbours count more"},
         {SmoothWeights::Cotan, "cotan", "cot α + cot β of the two opposite corners, normalized"}}};
}

struct MeshSmoothParams
{
    SmoothMethod method = SmoothMethod::Taubin;
    SmoothWeights weights = SmoothWeights::Uniform; ///< Laplace and Taubin (Desbrun: cotan)
    double lambda = 0.5;           ///< Laplace/Taubin step, 0 < λ < 1 (the thesis' Fig 4.8)
    double mu = 0.0;               ///< Taubin's μ < -λ; 0 = from λ and k_PB
    double kpb = 0.1;              ///< Taubin's pass-band k_PB = 1/λ + 1/μ, 1e-6 <= k_PB < 1/λ
    std::uint32_t iterations = 10; ///< >= 1
    bool implicit = false;         ///< Desbrun: backward Euler (a sparse solve per step)
    /// Desbrun's time step in units of the squared mean edge length; 0 = 0.1 explicit (stable
    /// on uneven meshes; it diverges from about 0.5), 1 implicit (stable at any step; a sphere
    /// shrinks under the flow, as mean-curvature flow does).
    double step = 0.0;
    bool smooth_boundary = false; ///< border vertices move, along the border only
};

/// The fields of MeshSmoothParams (core/params.h).
template <class V>
void visit_params(MeshSmoothParams& p, V&& v)
{
    v(p.method, {.key = "method", .help = "Smoothing method (desbrun: mean-curvature flow)"});
    v(p.weights,
      {.key = "weights", .help = "Laplace/Taubin weights", .applies = "method=laplace|taubin"});
    v(p.lambda, {.key = "lambda",
                 .help = "Laplace/Taubin step lambda",
                 .min = 0.0,
                 .max = 1.0,
                 .min_open = true,
                 .applies = "method=laplace|taubin"});
    v(p.mu, {.key = "mu",
             .help = "Taubin mu (< -lambda; 0: from lambda and kpb)",
             .min = -10.0, // beyond, every pass amplifies the rough part tenfold
             .max = 0.0,
             .zero_derived = true,
             .applies = "method=taubin"});
    v(p.kpb, {.key = "kpb",
              .help = "Taubin pass-band k_PB = 1/lambda + 1/mu (0.01..0.1 is good)",
              .min = 1e-6, // below, mu = 1/(kpb - 1/lambda) is -lambda in rounding
              .max = 1.0,
              .applies = "method=taubin"});
    v(p.iterations, {.key = "iterations",
                     .help = "Iterations",
                     .min = 1.0,
                     .max = 100000.0,
                     .unit = Unit::Count,
                     .soft_max = 100});
    v(p.implicit, {.key = "implicit",
                   .help = "Desbrun: implicit (backward Euler) steps",
                   .applies = "method=desbrun"});
    v(p.step, {.key = "step",
               .help = "Desbrun time step, in squared mean edge lengths (0: 0.1, implicit 1)",
               .min = 0.0,
               // an implicit step of a million squared edges has flattened any scan; beyond,
               // the weights overflow and nothing moves
               .max = 1e6,
               .zero_derived = true,
               .applies = "method=desbrun",
               .unit = Unit::EdgeLengths,
               .soft_max = 10});
    v(p.smooth_boundary,
      {.key = "smooth_boundary", .help = "Move border vertices along the border"});
}

struct MeshSmoothStats
{
    std::size_t moved = 0;          ///< vertices whose position changed
    std::size_t fixed_boundary = 0; ///< border vertices kept in place
    std::size_t fixed_non_manifold = 0;
    std::size_t isolated = 0;
    std::size_t degenerate_faces = 0;   ///< faces repeating a vertex (ignored)
    std::size_t clamped_cotangents = 0; ///< near-degenerate corners whose cotangent was clamped
    std::size_t solver_iterations = 0;  ///< implicit: conjugate-gradient iterations in all steps
    double volume_change = 0.0;         ///< (V' - V) / |V| of the enclosed volume (closed meshes)
    double rms_displacement = 0.0;      ///< root mean square of |v' - v|
};

struct MeshSmoothResult
{
    MeshSmoothParams params; ///< resolved (μ, step)
    MeshSmoothStats stats;
};

/// The parameters with the derived defaults filled in (μ from λ and k_PB, Desbrun's step).
/// \throws InvalidParameter naming the field out of range (μ >= -λ, k_PB >= 1/λ).
MeshSmoothParams resolve(const MeshSmoothParams& params);

/// \brief Smooths the positions of `mesh` in place; normals, when present, are recomputed.
/// Border vertices stay unless smooth_boundary; non-manifold and isolated vertices stay and are
/// counted. Deterministic for any thread count (each pass reads one buffer and writes another).
/// Divergence (a vertex ends farther outside the input's bounding box than the box's diagonal)
/// is an error, and the mesh is left as it was.
/// \throws InvalidInput when the mesh does not validate(); InvalidParameter for a parameter out
/// of range, or a divergence its parameters caused (naming the step or λ to lower).
MeshSmoothResult smooth_mesh(TriMesh& mesh, const MeshSmoothParams& params,
                             const Progress* progress = nullptr);

/// The volume enclosed by a closed mesh (divergence theorem; signed by orientation).
double enclosed_volume(const TriMesh& mesh);

} // namespace colorsurf::mesh
