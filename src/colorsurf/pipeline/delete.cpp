// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/delete.h"

#include "colorsurf/core/error.h"

#include <string>
#include <type_traits>

namespace colorsurf::pipeline
{

Selection select(const ScanCloud& cloud, const Selector& selector, const Progress* progress,
                 nlohmann::json* described)
{
    nlohmann::json unused;
    nlohmann::json& p = described ? *described : unused;
    return std::visit(
        [&](const auto& s) -> Selection
        {
            using S = std::decay_t<decltype(s)>;
            if constexpr (std::is_same_v<S, PolygonSelection>)
            {
                std::string polygon; // as --polygon takes it: "x,y x,y ..."
                for (const Vec2d& v : s.polygon)
                    polygon += (polygon.empty() ? "" : " ") + readable_number(v.x()) + "," +
                               readable_number(v.y());
                p = {{"selection", "polygon"},
                     {"polygon", polygon},
                     {"visible_only", s.visible_only}};
                return scan::select_in_polygon(cloud, s.camera, s.polygon,
                                               {.visible_only = s.visible_only}, progress);
            }
            else if constexpr (std::is_same_v<S, LineSelection>)
            {
                p = {{"selection", "lines"}, {"lines", s.lines}};
                return scan::select_lines(cloud, s.lines);
            }
            else if constexpr (std::is_same_v<S, BrokenLineSelection>)
            {
                p = {{"selection", "broken lines"},
                     {"min_line_points", s.min_points},
                     {"min_line_length", s.min_length}};
                // Only the thresholds given: no share of the typical line.
                return scan::select_broken_lines(
                    cloud,
                    {.min_points = s.min_points, .min_length = s.min_length, .min_share = 0.0});
            }
            else if constexpr (std::is_same_v<S, BoxSelection>)
            {
                p = {{"selection", "box"},
                     {"box",
                      {s.box.min.x(), s.box.min.y(), s.box.min.z(), s.box.max.x(), s.box.max.y(),
                       s.box.max.z()}}};
                return scan::select_in_box(cloud, s.box);
            }
            else if constexpr (std::is_same_v<S, HalfspaceSelection>)
            {
                p = {{"selection", "halfspace"},
                     {"halfspace",
                      {s.point.x(), s.point.y(), s.point.z(), s.normal.x(), s.normal.y(),
                       s.normal.z()}}};
                return scan::select_halfspace(cloud, s.point, s.normal);
            }
            else
            {
                p = {{"selection", "components"},
                     {"radius", scan::component_radius(cloud, s)},
                     {"keep_largest", s.keep_largest}};
                return scan::select_small_components(cloud, s, progress);
            }
        },
        selector);
}

StepOutcome delete_points(JobState& state, const DeleteParams& params, const Progress* progress)
{
    const ScanCloud& cloud = state.cloud;
    StepOutcome outcome;
    outcome.name = "delete";
    const Selection selection = select(cloud, params.select, progress, &outcome.params);
    outcome.params["keep_inside"] = params.keep_inside;
    const std::size_t selected = selection.count();
    if (selected == 0)
        if (const auto* polygon = std::get_if<PolygonSelection>(&params.select))
        {
            // A polygon drawn in the wrong window (another camera, another size, pixels from
            // the bottom) selects nothing: say so, with how many points the view sees at all.
            std::size_t in_view = 0;
            const auto& vp = polygon->camera.viewport;
            for (std::size_t i = 0; i < cloud.size(); ++i)
            {
                const Vec3d w = polygon->camera.project(cloud.world(i));
                in_view += w.x() >= vp[0] && w.x() <= vp[0] + vp[2] && w.y() >= vp[1] &&
                           w.y() <= vp[1] + vp[3] && w.z() >= 0.0 && w.z() <= 1.0;
            }
            outcome.warnings.push_back(
                "the polygon selects no point (" + std::to_string(in_view) + " of the " +
                std::to_string(cloud.size()) + " points are in the camera's view): " +
                (params.keep_inside ? "keeping the inside deletes every point"
                                    : "nothing deleted") +
                "; check that the camera is the view the polygon was drawn in and that its "
                "vertices are window pixels from the top-left");
        }
    const std::size_t input_points = cloud.size();
    outcome.kept = params.keep_inside ? inside(selection) : outside(selection);
    delete_selected(state, selection, params.keep_inside);
    outcome.extra = {{"selected", selected}, {"removed", input_points - state.cloud.size()}};
    return outcome;
}

ScanCloud removed_points(const ScanCloud& before, const Keep& kept)
{
    if (kept.size() != before.size())
        throw InvalidInput("removed_points: " + std::to_string(kept.size()) + " flags for " +
                           std::to_string(before.size()) + " points");
    JobState removed;
    removed.cloud = before;
    // Deleting what was kept leaves what was removed, with the breaks a deletion makes.
    delete_selected(removed, Selection(kept.flags()), false);
    return std::move(removed.cloud);
}

void delete_selected(JobState& state, const Selection& selection, bool keep_inside)
{
    if (selection.size() != state.cloud.size())
        throw InvalidInput("delete: a selection of " + std::to_string(selection.size()) +
                           " flags for " + std::to_string(state.cloud.size()) + " points");
    const Keep keep = keep_inside ? inside(selection) : outside(selection);
    if (state.faces)
    {
        // Kept points keep their order (select_points), so a face survives renumbered when
        // all three of its points stay.
        std::vector<std::uint32_t> renumber(keep.size(), kNewVertex);
        std::uint32_t next = 0;
        for (std::size_t i = 0; i < keep.size(); ++i)
            if (keep[i])
                renumber[i] = next++;
        std::vector<Face> faces;
        for (const Face& f : *state.faces)
            if (renumber[f[0]] != kNewVertex && renumber[f[1]] != kNewVertex &&
                renumber[f[2]] != kNewVertex)
                faces.push_back({renumber[f[0]], renumber[f[1]], renumber[f[2]]});
        state.faces = std::move(faces);
    }
    // A run of deleted points inside a line is a gap now, as a missing sample is: the kept
    // point after it starts a new piece of the line, so meshing does not bridge the hole a
    // selection cut (simplification, which thins a line, leaves no such break).
    std::vector<std::uint8_t> cut; // per kept point, in order
    cut.reserve(keep.size());
    const ScanCloud& before = state.cloud;
    for (std::size_t k = 0; k < before.line_count(); ++k)
    {
        const auto [begin, end] = before.line_range(k);
        bool kept_one = false, deleted_since = false;
        for (std::size_t i = begin; i < end; ++i)
        {
            if (!keep[i])
            {
                deleted_since = kept_one;
                continue;
            }
            cut.push_back(deleted_since ? 1 : 0);
            kept_one = true;
            deleted_since = false;
        }
    }
    state.cloud = select_points(before, keep);
    state.fitted.reset(); // fitted to points some of which are gone
    ScanCloud& after = state.cloud;
    // A cloud without line breaks (unorganized: ensure_line_breaks() found none to mark) gets
    // none.
    if (!after.line_break.empty())
        for (std::size_t j = 0; j < cut.size() && j < after.size(); ++j)
            after.line_break[j] |= cut[j];
}

} // namespace colorsurf::pipeline
