// SPDX-License-Identifier: MIT
#include "session.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/delete.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace colorsurf::viewer
{

namespace
{

std::size_t bytes_of(const pipeline::JobState& state)
{
    std::size_t bytes = state.cloud.line_offsets.size() * sizeof(std::uint32_t);
    visit_channels([&](auto, const auto& values) { bytes += values.size() * sizeof(values[0]); },
                   state.cloud);
    return bytes + state.face_count() * sizeof(Face);
}

} // namespace

void Session::open(const std::filesystem::path& path)
{
    io::Geometry g = io::read(path);
    pipeline::JobState state;
    state.cloud = std::move(g.points);
    if (!g.faces.empty())
        state.faces = std::move(g.faces);
    reset(std::move(state), path);
}

void Session::reset(pipeline::JobState state, std::filesystem::path name)
{
    state_ = std::move(state);
    path_ = std::move(name);
    undo_.clear();
    redo_.clear();
    select_none();
    changed_geometry();
}

void Session::export_to(const std::filesystem::path& path) const
{
    const std::span<const Face> faces = state_.face_span();
    if (!state_.fitted)
    {
        io::write(state_.cloud, faces, path);
        return;
    }
    // After a fit, what `colorsurf fit` writes: the B-splines in a CAD format, else the
    // surfaces and curves as evaluated.
    const pipeline::Fitted& f = *state_.fitted;
    const io::FormatInfo& format = io::format_info(io::format_of(path));
    if (format.curves || format.surfaces)
        io::write(io::GeometryView(ScanCloud{}, {}, f.curves, f.surfaces), path);
    else
        io::write(to_scan_cloud(f.sampled), f.sampled.faces, path);
}

void Session::combine(Selection s, Combine how)
{
    if (how == Combine::Replace || selection_.size() != s.size())
        selection_ = std::move(s);
    else
        for (std::size_t i = 0; i < s.size(); ++i)
            if (s[i])
                selection_[i] = how == Combine::Add ? 1 : 0;
    selected_ = selection_.count();
    ++selection_revision_;
}

void Session::select_polygon(const Camera& camera, std::span<const Vec2d> polygon,
                             bool visible_only, Combine how)
{
    pipeline::PolygonSelection p{camera, {polygon.begin(), polygon.end()}, visible_only};
    combine(pipeline::select(state_.cloud, p), how);
}

void Session::select_lines(std::span<const std::uint32_t> lines, Combine how)
{
    combine(pipeline::select(state_.cloud, pipeline::LineSelection{{lines.begin(), lines.end()}}),
            how);
}

void Session::select_broken_lines(Combine how)
{
    combine(pipeline::select(state_.cloud, pipeline::BrokenLineSelection{5, 0.0}), how);
}

void Session::select_box(const BBox& box, Combine how)
{
    combine(pipeline::select(state_.cloud, pipeline::BoxSelection{box}), how);
}

void Session::select_all()
{
    combine(Selection(state_.cloud.size(), 1), Combine::Replace);
}

void Session::select_none()
{
    combine(Selection(state_.cloud.size(), 0), Combine::Replace);
}

void Session::invert_selection()
{
    Selection s(state_.cloud.size(), 0);
    for (std::size_t i = 0; i < s.size(); ++i)
        s[i] = selection_.size() == s.size() && selection_[i] ? 0 : 1;
    combine(std::move(s), Combine::Replace);
}

std::optional<std::uint32_t> Session::line_at(const Camera& camera, const Vec2d& mouse,
                                              float window_depth, double radius) const
{
    const ScanCloud& cloud = state_.cloud;
    if (cloud.empty())
        return std::nullopt;
    std::size_t best = cloud.size();
    const Vec2d w = camera.mouse_to_window(mouse.x(), mouse.y());
    if (window_depth < 1.0f)
    {
        // The surface under the mouse (thesis 5.2.3): the point nearest to it in the world.
        const Vec3d world = camera.unproject(Vec3d(w.x(), w.y(), window_depth));
        double nearest = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < cloud.size(); ++i)
        {
            const double d = (cloud.world(i) - world).squaredNorm();
            if (d < nearest)
                nearest = d, best = i;
        }
    }
    else
    {
        double nearest = radius * radius;
        for (std::size_t i = 0; i < cloud.size(); ++i)
        {
            const Vec3d p = camera.project(cloud.world(i));
            if (!std::isfinite(p.z()) || p.z() < 0.0 || p.z() > 1.0)
                continue;
            const double d = (p.head<2>() - w).squaredNorm();
            if (d <= nearest)
                nearest = d, best = i;
        }
    }
    if (best == cloud.size())
        return std::nullopt;
    const auto it = std::upper_bound(cloud.line_offsets.begin(), cloud.line_offsets.end(),
                                     static_cast<std::uint32_t>(best));
    return static_cast<std::uint32_t>(it - cloud.line_offsets.begin() - 1);
}

std::size_t Session::delete_selected(bool keep)
{
    const std::size_t before = state_.cloud.size();
    if (selection_.size() != before || selected_ == 0)
        return 0; // nothing selected: keep would delete everything, delete nothing
    pipeline::JobState next = state_;
    // As `colorsurf delete` does: the raw scan's line breaks found before any point goes, so
    // the mesh later tells a deletion from a real gap.
    ensure_line_breaks(next.cloud);
    pipeline::delete_selected(next, selection_, keep);
    const std::size_t removed = before - next.cloud.size();
    commit(std::move(next), (keep ? "keep " : "delete ") +
                                std::to_string(keep ? state_.cloud.size() - removed : removed) +
                                " points");
    return removed;
}

void Session::commit(pipeline::JobState state, std::string what)
{
    push_undo(std::move(what));
    state_ = std::move(state);
    redo_.clear();
    select_none();
    changed_geometry();
}

void Session::push_undo(std::string what)
{
    undo_.push_back({state_, std::move(what)});
    std::size_t bytes = 0;
    for (const Snapshot& s : undo_)
        bytes += bytes_of(s.state);
    while (undo_.size() > kMaxHistory || (undo_.size() > 1 && bytes > kMaxHistoryBytes))
    {
        bytes -= bytes_of(undo_.front().state);
        undo_.erase(undo_.begin());
    }
}

bool Session::undo()
{
    if (undo_.empty())
        return false;
    redo_.push_back({std::move(state_), undo_.back().what});
    state_ = std::move(undo_.back().state);
    undo_.pop_back();
    select_none();
    changed_geometry();
    return true;
}

bool Session::redo()
{
    if (redo_.empty())
        return false;
    undo_.push_back({std::move(state_), redo_.back().what});
    state_ = std::move(redo_.back().state);
    redo_.pop_back();
    select_none();
    changed_geometry();
    return true;
}

void Session::changed_geometry()
{
    ++geometry_revision_;
    if (selection_.size() != state_.cloud.size())
        select_none();
}

} // namespace colorsurf::viewer
