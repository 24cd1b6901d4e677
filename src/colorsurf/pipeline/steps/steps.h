// SPDX-License-Identifier: MIT
// The registered steps (pipeline/step.cpp lists them), one file each in pipeline/steps/.
#pragma once

#include "colorsurf/pipeline/step.h"

#include <initializer_list>

namespace colorsurf::pipeline
{

Step organize_step();            ///< steps/organize.cpp
Step transform_step();           ///< steps/transform.cpp
Step delete_region_step();       ///< steps/delete_region.cpp
Step delete_broken_lines_step(); ///< steps/delete_broken_lines.cpp
Step despike_step();             ///< steps/despike.cpp
Step smooth_step();              ///< steps/smooth.cpp
Step fit_step();                 ///< steps/fit.cpp
Step simplify_step();            ///< steps/simplify.cpp
Step mesh_step();                ///< steps/mesh.cpp
Step reconstruct_step();         ///< steps/reconstruct.cpp
Step smooth_mesh_step();         ///< steps/smooth_mesh.cpp
Step subdivide_step();           ///< steps/subdivide.cpp
Step decimate_step();            ///< steps/decimate.cpp
/// decimate's target where none is given: the command halves a mesh (as MeshLab does), the job
/// keeps a quarter of the full-resolution mesh's faces.
inline constexpr double kDecimateRatio = 0.5;
inline constexpr double kJobDecimateRatio = 0.25;
Step fill_holes_step();   ///< steps/fill_holes.cpp
Step flip_normals_step(); ///< steps/flip_normals.cpp
Step outliers_step();     ///< steps/outliers.cpp
Step planes_step();       ///< steps/planes.cpp

/// "--max-height, --max-angle" / "despike.max_height, despike.max_angle": the names of some of
/// a step's parameters as the front spells them, for a warning that says what to check.
std::string param_names(const StepContext& ctx, std::string_view step, StepParams params,
                        std::initializer_list<std::string_view> keys);

} // namespace colorsurf::pipeline
