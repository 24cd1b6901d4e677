// SPDX-License-Identifier: MIT
// The registered steps (pipeline/step.cpp lists them), one file each in pipeline/steps/.
#pragma once

#include "colorsurf/pipeline/step.h"

#include <initializer_list>
#include <optional>
#include <span>

namespace colorsurf::pipeline
{

Step delete_broken_lines_step(); ///< steps/delete_broken_lines.cpp
Step despike_step();             ///< steps/despike.cpp
Step smooth_step();              ///< steps/smooth.cpp
Step fit_step();                 ///< steps/fit.cpp
Step simplify_step();            ///< steps/simplify.cpp
Step mesh_step();                ///< steps/mesh.cpp
Step smooth_mesh_step();         ///< steps/smooth_mesh.cpp
Step subdivide_step();           ///< steps/subdivide.cpp
Step decimate_step();            ///< steps/decimate.cpp
/// decimate's target where none is given: the command halves a mesh (as MeshLab does), the job
/// keeps a quarter of the full-resolution mesh's faces.
inline constexpr double kDecimateRatio = 0.5;
inline constexpr double kJobDecimateRatio = 0.25;
/// A mesh is seen from its scan's sensor when at least this share of its area faces it.
inline constexpr double kSeenShare = 0.9;
/// The sensor a mesh of a scan was seen from, in world coordinates (DecimateParams::viewpoint):
/// the cloud's sensor_position() when kSeenShare of the mesh's area faces it; none otherwise.
std::optional<Vec3d> scan_viewpoint(const ScanCloud& cloud, const TriMesh& mesh);
Step flip_normals_step(); ///< steps/flip_normals.cpp
Step outliers_step();     ///< steps/outliers.cpp

/// "--max-height, --max-angle" / "despike.max_height, despike.max_angle": the names of some of
/// a step's parameters as the front spells them, for a warning that says what to check.
std::string param_names(const StepContext& ctx, std::string_view step, StepParams params,
                        std::initializer_list<std::string_view> keys);

/// After a step that adds mesh vertices (subdivide): the cloud becomes the
/// mesh's vertices, one line, without scan-line attributes (sample indices, line breaks), as
/// those vertices are on no scan line; the scan mode stays.
void cloud_from_mesh(JobState& state);
/// The same after a step that kept some of the cloud's points as the mesh's vertices, in order
/// (`kept`: the cloud index of each vertex): the points keep their lines, sample indices and
/// line breaks, and take the mesh's positions, colors, normals and intensity.
void cloud_from_kept(JobState& state, std::span<const std::uint32_t> kept);

} // namespace colorsurf::pipeline
