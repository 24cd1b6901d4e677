// SPDX-License-Identifier: MIT
// colorsurf-view's application: a Session on screen. Every action a user takes in the window is
// a method here, and scripts (script.h) call the same methods, so the UI is testable end to end.
// A window (GLFW + Dear ImGui) or, for screenshots and scripts on a machine without a display,
// an offscreen EGL context with no UI.
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/render/orbit.h"
#include "colorsurf/render/renderer.h"
#include "session.h"

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace colorsurf::viewer
{

struct ViewerOptions
{
    int width = 1280;
    int height = 800;
    bool window = true;  ///< false: an offscreen context, no UI (screenshots, scripts)
    bool hidden = false; ///< a window that is not shown (tests under Xvfb)
};

/// Selection tools of the window.
enum class Tool
{
    Orbit,     ///< left drag turns, right drag pans, wheel zooms
    Rectangle, ///< drag a rectangle
    Polygon,   ///< click vertices, double-click or Enter closes (convex or not)
    Lasso,     ///< drag a free outline
    PickLine,  ///< click near a scan line
};

/// A step running on the worker thread: what the panel shows.
struct StepStatus
{
    bool running = false;
    std::string name;
    std::string stage;
    std::size_t done = 0;
    std::size_t total = 0;
};

class App
{
public:
    /// \throws Error when no window or context can be made (no display, no OpenGL 3.3).
    explicit App(const ViewerOptions& options);
    ~App();
    App(const App&) = delete;
    App& operator=(const App&) = delete;

    Session session;
    render::DrawSettings settings;
    bool visible_only = false;    ///< selections by polygon see only unoccluded points
    bool show_boundaries = false; ///< mark the mesh step's color-boundary points
    bool show_before = false;     ///< draw the geometry before the last edit

    // Files.
    void open(const std::filesystem::path& path);
    void export_to(const std::filesystem::path& path) { session.export_to(path); }
    /// The current frame without the UI, as PNG, JPG or BMP.
    void screenshot(const std::filesystem::path& path);
    /// The window as the user sees it, panels included (a window only).
    void screenshot_window(const std::filesystem::path& path);
    /// The camera file of the current view (colorsurf delete --camera reads it).
    void save_camera(const std::filesystem::path& path) const;
    /// Sees through a camera file exactly (its viewport becomes the frame's size) until the
    /// view is turned, panned or zoomed.
    void load_camera(const std::filesystem::path& path);

    // The view.
    Camera camera() const;
    void set_view(ViewPreset preset);
    /// The view from the scanner when the cloud is in its scanner's frame (a depth frame: its
    /// image), else the iso view. What opening a file shows.
    void set_default_view();
    void rotate(double dx, double dy); ///< an arcball drag of dx, dy pixels from the center
    void pan_by(double dx, double dy);
    void zoom_by(double factor);
    void set_orthographic(bool on);
    int width() const { return width_; }
    int height() const { return height_; }
    void resize(int width, int height);

    // Selection: polygons in mouse pixels of the current frame.
    void select_polygon(const std::vector<Vec2d>& polygon, Combine how = Combine::Replace);
    void select_rectangle(const Vec2d& a, const Vec2d& b, Combine how = Combine::Replace);
    /// The last polygon selected (mouse pixels), as `colorsurf delete --polygon` takes it, with
    /// the command that deletes the same points through the camera file `camera_file` (the
    /// current view is saved there too).
    void save_polygon(const std::filesystem::path& path, const std::filesystem::path& camera_file);
    /// Selects the scan line nearest to the pixel (depth buffer first); false if none.
    bool pick_line(const Vec2d& mouse, Combine how = Combine::Replace);

    // Steps, on the worker thread: the same run_step as the CLI's command.
    void start_step(const pipeline::Step& step, const pipeline::StepParams& params);
    /// Runs the step on a copy and marks (mark::preview) the points it would remove, leaving
    /// the geometry as it is; a step that moves points instead says so.
    void preview_step(const pipeline::Step& step, const pipeline::StepParams& params);
    /// Points the last preview marks (0 when none or the geometry changed since).
    std::size_t previewed() const;
    StepStatus step_status() const;
    void cancel_step();
    /// Waits for the running step (drawing frames meanwhile in a window); returns its message.
    std::string wait_step();
    /// The outcome of the last step ("despike: 271,985 -> 271,602 points in 41 ms").
    const std::string& last_message() const { return last_message_; }
    bool last_failed() const { return last_failed_; }

    bool has_window() const { return window_; }
    /// Turns the view by `step` pixels a frame for `frames` frames, drawing each (in the window,
    /// or offscreen), as a user dragging the mouse; returns the frames per second.
    double turn(int frames, double step = 4.0);
    /// One frame in a window: events, UI, drawing. False once the window is closed.
    bool frame();
    /// The window's loop until it is closed.
    void run();

    struct Ui; ///< the window (ui.h), when there is one

private:
    struct Gpu;
    struct Worker;
    void sync_scene();
    /// The frame, everything drawn, or the moving sample while the view moves.
    void draw_scene(bool moving = false);
    void finish_step();
    float depth_at(const Vec2d& mouse);
    /// Points drawn while moving, adapted to the frame time measured (30 frames a second).
    void adapt_moving_budget(double frame_seconds);
    BBox scene_box() const;

    int width_ = 0;
    int height_ = 0;
    bool window_ = false;
    render::OrbitCamera orbit_;
    std::optional<Camera> fixed_; // a loaded camera, seen exactly
    std::unique_ptr<Gpu> gpu_;
    std::unique_ptr<Worker> worker_;
    std::unique_ptr<Ui> ui_;
    std::string last_message_;
    std::filesystem::path window_shot_; // written by the next frame()
    std::size_t moving_budget_ = 1'000'000;
    std::vector<Vec2d> last_polygon_;
    Camera last_polygon_camera_; // the view it was drawn in
    bool last_polygon_visible_only_ = false;
    std::vector<std::uint8_t> preview_;  // 1 = the previewed step removes the point
    std::uint64_t preview_geometry_ = 0; // the geometry revision it was made for
    std::uint64_t preview_revision_ = 0;
    bool last_failed_ = false;
};

} // namespace colorsurf::viewer
