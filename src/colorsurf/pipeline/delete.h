// SPDX-License-Identifier: MIT
// Redundant-data deletion as the fronts run it (SPEC §2): one of the selections of scan/select.h,
// then the selection (or the rest) deleted, with the parameters used for the report.
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/pipeline/step.h"
#include "colorsurf/scan/select.h"

#include <cstdint>
#include <variant>
#include <vector>

namespace colorsurf::pipeline
{

/// Points inside a screen polygon (window pixels, origin top-left) seen through a camera.
struct PolygonSelection
{
    Camera camera;
    std::vector<Vec2d> polygon;
    bool visible_only = false; ///< only points not occluded in the view
};
/// Whole scan lines by index.
struct LineSelection
{
    std::vector<std::uint32_t> lines;
};
/// Lines with fewer points or shorter than the thresholds given (0 = that test off).
struct BrokenLineSelection
{
    std::uint32_t min_points = 0;
    double min_length = 0.0;
};
/// Points inside a world box.
struct BoxSelection
{
    BBox box;
};
/// Points on the positive side of a plane.
struct HalfspaceSelection
{
    Vec3d point = Vec3d::Zero();
    Vec3d normal = Vec3d::UnitZ();
};
/// Points outside the largest connected component(s).
using ComponentSelection = scan::ComponentParams;

using Selector = std::variant<PolygonSelection, LineSelection, BrokenLineSelection, BoxSelection,
                              HalfspaceSelection, ComponentSelection>;

struct DeleteParams
{
    Selector select;
    bool keep_inside = false; ///< keep the selection, delete the rest
};

/// The points a selector selects (scan/select.h), as every front selects them. `described`,
/// when given, receives the selection's name and the values used (the component radius
/// resolved), as the report prints them.
[[nodiscard]] Selection select(const ScanCloud& cloud, const Selector& selector,
                               const Progress* progress = nullptr,
                               nlohmann::json* described = nullptr);

/// Deletes the selected points of state.cloud (or all others, keep_inside), every channel and
/// the line structure kept in step; outcome.params names the selection and the values used
/// (the component radius resolved), outcome.extra counts the points `selected` and `removed`,
/// and a polygon that selects no point is a warning (with how many points the camera sees);
/// outcome.kept says which points stayed.
StepOutcome delete_points(JobState& state, const DeleteParams& params,
                          const Progress* progress = nullptr);

/// The points of `before` that `kept` does not keep (what a deleting step removed: its
/// StepOutcome::kept), with every channel and their scan lines; a run of kept points inside a
/// line is a line break of the removed points, as a deletion makes one. Kept and removed points
/// add up to `before`.
/// \throws InvalidInput when `kept` is not one flag per point.
[[nodiscard]] ScanCloud removed_points(const ScanCloud& before, const Keep& kept);

/// Deletes the selected points of state.cloud (or all others, keep_inside), every channel and
/// the line structure kept in step (select_points). A mesh keeps the faces whose three points
/// stay, renumbered. The one deletion of every front: delete_points() and the viewer's delete
/// and keep.
/// \throws InvalidInput when the selection is not one flag per point.
void delete_selected(JobState& state, const Selection& selection, bool keep_inside);

} // namespace colorsurf::pipeline
