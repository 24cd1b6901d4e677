// SPDX-License-Identifier: MIT
// What the viewer edits, without a window: the job's geometry, the selection, and the undo and
// redo of every edit and step (each a whole JobState, as run_step's transactions leave it).
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/pipeline/pipeline.h"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace colorsurf::viewer
{

/// How a new selection meets the one there is.
enum class Combine
{
    Replace,
    Add,
    Remove,
};

class Session
{
public:
    /// Reads any format colorsurf reads; the history starts anew.
    void open(const std::filesystem::path& path);
    /// Replaces the geometry (the built-in sample, a test's scan); the history starts anew.
    void reset(pipeline::JobState state, std::filesystem::path name = {});
    /// Writes the geometry in the format of the extension (any colorsurf writes).
    void export_to(const std::filesystem::path& path) const;

    const pipeline::JobState& state() const { return state_; }
    const std::filesystem::path& path() const { return path_; }
    const Selection& selection() const { return selection_; }
    std::size_t selected() const { return selected_; }

    /// The points inside a polygon of mouse pixels through `camera`, as `colorsurf delete
    /// --polygon --camera [--visible-only]` selects them (scan::select_in_polygon).
    void select_polygon(const Camera& camera, std::span<const Vec2d> polygon, bool visible_only,
                        Combine combine = Combine::Replace);
    void select_lines(std::span<const std::uint32_t> lines, Combine combine = Combine::Replace);
    /// Lines too short to keep (scan::select_broken_lines with its defaults).
    void select_broken_lines(Combine combine = Combine::Replace);
    void select_box(const BBox& box, Combine combine = Combine::Replace);
    void select_all();
    void select_none();
    void invert_selection();

    /// The scan line of the point nearest to a click: the world point under it when the depth
    /// buffer gives one (window depth < 1), else the nearest point on screen within `radius`
    /// pixels. Empty when no point is near.
    std::optional<std::uint32_t> line_at(const Camera& camera, const Vec2d& mouse,
                                         float window_depth, double radius = 8.0) const;

    /// Deletes the selection (keep = false) or everything else (keep = true), undoably.
    /// Returns the points removed.
    std::size_t delete_selected(bool keep);
    /// Takes the result of a step run on a copy of state() (run_step), undoably.
    void commit(pipeline::JobState state, std::string what);

    bool can_undo() const { return !undo_.empty(); }
    bool can_redo() const { return !redo_.empty(); }
    bool undo();
    bool redo();
    /// What the last undo() would undo ("delete 1,024 points", "step despike").
    std::string undo_label() const { return undo_.empty() ? "" : undo_.back().what; }
    std::string redo_label() const { return redo_.empty() ? "" : redo_.back().what; }
    /// The geometry before the last edit (the before/after toggle), or null.
    const pipeline::JobState* before() const
    {
        return undo_.empty() ? nullptr : &undo_.back().state;
    }

    /// Grows on every change of the geometry (the renderer re-uploads) and of the selection.
    std::uint64_t geometry_revision() const { return geometry_revision_; }
    std::uint64_t selection_revision() const { return selection_revision_; }

    /// The history keeps at most this many edits and as many bytes (the oldest go first).
    static constexpr std::size_t kMaxHistory = 32;
    static constexpr std::size_t kMaxHistoryBytes = std::size_t{4} << 30;

private:
    struct Snapshot
    {
        pipeline::JobState state;
        std::string what;
    };
    void combine(Selection s, Combine how);
    void changed_geometry();
    void push_undo(std::string what);

    pipeline::JobState state_;
    std::filesystem::path path_;
    Selection selection_;
    std::size_t selected_ = 0;
    std::vector<Snapshot> undo_, redo_;
    std::uint64_t geometry_revision_ = 1;
    std::uint64_t selection_revision_ = 1;
};

} // namespace colorsurf::viewer
