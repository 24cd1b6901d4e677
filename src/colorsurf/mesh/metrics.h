// SPDX-License-Identifier: MIT
// How far apart two surfaces are, in shape and in color: the symmetric Hausdorff and mean
// distances by dense surface sampling with exact closest points, and the color error at the
// closest point (RGB and CIE ΔE76). Every quality figure of decimation, smoothing and the
// report uses these.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/tri_mesh.h"

#include <cstdint>
#include <optional>

namespace colorsurf::mesh
{

struct CompareParams
{
    /// Random surface samples per mesh, spread by area, besides every vertex of its surface; 0 =
    /// four a face, at least 20,000 and at most 500,000. A mesh without faces (a cloud) is
    /// sampled at its points only.
    std::uint32_t samples = 0;
    std::uint32_t seed = 1; ///< the same seed, the same samples and the same figures
};

/// The fields of CompareParams (core/params.h).
template <class V>
void visit_params(CompareParams& p, V&& v)
{
    v(p.samples, {.key = "samples",
                  .help = "Random surface samples per mesh, besides its vertices (0: 4 a face, "
                          "20,000..500,000)",
                  .max = 100'000'000.0,
                  .zero_derived = true,
                  .unit = Unit::Count,
                  .soft_max = 1e6});
    v(p.seed, {.key = "seed", .help = "Seed of the surface samples"});
}

/// The distances from the samples of one surface to the other surface.
struct DistanceStats
{
    double max = 0.0;
    double mean = 0.0;
    std::size_t samples = 0;
    /// Vertices of the sampled mesh that no face uses: no part of its surface, neither sampled
    /// nor measured to (0 for a cloud, whose points are its surface).
    std::size_t unused_vertices = 0;
};

/// A color difference over the samples of the reference: mean and 95th percentile.
struct ColorErrorStats
{
    double mean = 0.0;
    double p95 = 0.0;
};

struct CompareResult
{
    double hausdorff = 0.0;     ///< max(a_to_b.max, b_to_a.max)
    double mean_distance = 0.0; ///< the mean over the samples of both sides
    DistanceStats a_to_b, b_to_a;
    /// For each sample of the reference, |its color - the color interpolated on the other
    /// surface at its closest point|: RGB L2 on 0..255, and CIE76 ΔE (sRGB, D65). Only when
    /// both have colors.
    std::optional<ColorErrorStats> color_error, color_error_delta_e;
};

/// \brief Compares `other` with `reference`. Faces make a surface (samples by area, closest
/// points on triangles): its vertices are those its faces use, and a vertex no face uses (a scan
/// point the mesh step left out) is neither sampled nor measured to, only counted
/// (DistanceStats::unused_vertices). Without faces a mesh is its points (closest points are
/// points). A distance below the float resolution of the sample's coordinates (2·FLT_EPSILON of
/// the largest) is 0: a sample, rounded once to float, lies that near the surface it was drawn
/// from, and the meshes' floats hold no smaller difference.
/// \post compare_surfaces(m, m) has hausdorff and mean_distance 0, whatever vertices no face
/// uses.
/// Deterministic for a seed, whatever the thread count.
/// \throws InvalidInput when a mesh does not validate() or has no vertices; TooLarge (naming
/// `samples`) when the samples would take more than memory_limit() (core/memory.h; about 48
/// bytes a sample).
CompareResult compare_surfaces(const TriMesh& reference, const TriMesh& other,
                               const CompareParams& params = {},
                               const Progress* progress = nullptr);

} // namespace colorsurf::mesh
