// SPDX-License-Identifier: MIT
// The parameters of the "decimate" step: the decimator's own, and whether to measure the result.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/pipeline/step.h"

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace colorsurf::pipeline
{

struct DecimateStepParams
{
    mesh::DecimateParams decimate;
    /// Also compare the result with the input (Hausdorff, mean distance, color error): on a
    /// large mesh that costs about as much as the decimation itself, so it is asked for
    /// (`colorsurf compare` measures any two meshes).
    bool quality = false;
};

template <class V>
void visit_params(DecimateStepParams& p, V&& v)
{
    visit_params(p.decimate, v);
    v(p.quality, {.key = "quality",
                  .help = "Also measure the result against the input (Hausdorff, mean "
                          "distance, color error; costs about as much as the decimation)"});
}

/// What the decimate step reports of one decimation.
struct DecimateReport
{
    mesh::DecimateResult result;
    std::optional<mesh::CompareResult> compare; ///< against the reference; none when one is empty
    std::vector<std::string> warnings;
};

/// Decimates `mesh` in place (mesh::decimate) and, with `quality`, compares it with
/// `reference`: the step's input, or for the further levels of an LOD chain the chain's input.
DecimateReport decimate_against(TriMesh& mesh, const TriMesh& reference,
                                const mesh::DecimateParams& params,
                                const Progress* progress = nullptr, bool quality = true);

/// One level of a chain of levels of detail (decimate_levels).
struct DecimatedLevel
{
    JobState state;                             ///< the level's points and faces
    double ms = 0.0;                            ///< its decimation alone
    std::optional<mesh::CompareResult> compare; ///< against the reference, when given
    std::vector<std::string> warnings;
};

/// \brief A chain of levels of detail: `from`'s mesh decimated to faces[0], that to faces[1],
/// and so on (each count below the one before), with `params` (its targets replaced by the
/// count, the viewpoint the scan's: scan_viewpoint), each compared with `reference` when one is
/// given. The one chain of `decimate --lod` and the job's "lod".
/// \throws InvalidInput when `from` has no mesh; Cancelled from `progress`.
std::vector<DecimatedLevel>
decimate_levels(const JobState& from, std::span<const std::uint32_t> faces,
                mesh::DecimateParams params, const TriMesh* reference = nullptr,
                const mesh::CompareParams& compare = {}, const Progress* progress = nullptr);

/// A mesh is seen from its scan's sensor when at least this share of its area faces it.
inline constexpr double kSeenShare = 0.9;
/// The sensor a job's mesh was seen from, in world coordinates (DecimateParams::viewpoint):
/// the points' sensor_position() when kSeenShare of the mesh's area faces it; none otherwise.
std::optional<Vec3d> scan_viewpoint(const JobState& state);

} // namespace colorsurf::pipeline
