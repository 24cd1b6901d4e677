// SPDX-License-Identifier: MIT
#include "app.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/io/camera_json.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/image.h"
#include "colorsurf/render/context.h"
#include "colorsurf/render/framebuffer.h"
#include "colorsurf/render/scene.h"
#include "ui.h"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>

namespace colorsurf::viewer
{

struct App::Gpu
{
    std::unique_ptr<render::OffscreenContext> offscreen; // without a window
    std::unique_ptr<render::Framebuffer> target;         // the frame, without a window
    std::unique_ptr<render::Renderer> renderer;
    std::unique_ptr<render::Scene> scene;
    std::uint64_t geometry_revision = 0;
    std::uint64_t selection_revision = 0;
    bool showing_before = false;
    bool showing_boundaries = false;
    std::uint64_t preview_revision = 0;
};

struct App::Worker
{
    std::thread thread;
    mutable std::mutex mutex;
    StepStatus status;
    Progress* progress = nullptr; // the running step's, while it runs
    std::atomic<bool> finished{false};
    std::optional<pipeline::JobState> result;
    pipeline::StepReport report;
    std::string error;
    bool cancelled = false;
    bool preview = false;
    std::uint64_t geometry = 0; // the session's geometry revision the step started from
};

App::App(const ViewerOptions& options)
    : width_(options.width)
    , height_(options.height)
    , window_(options.window)
    , gpu_(std::make_unique<Gpu>())
{
    if (window_)
        ui_ = std::make_unique<Ui>(*this, width_, height_, options.hidden);
    else
    {
        gpu_->offscreen = std::make_unique<render::OffscreenContext>();
        gpu_->target = std::make_unique<render::Framebuffer>(width_, height_, 0);
    }
    gpu_->renderer = std::make_unique<render::Renderer>();
    gpu_->scene = std::make_unique<render::Scene>();
    orbit_ = render::fit_orbit(BBox{}, ViewPreset::Iso, double(width_) / height_);
}

App::~App()
{
    cancel_step();
    if (worker_ && worker_->thread.joinable())
        worker_->thread.join();
    // GL objects go while their context is current; the window (and its context) last.
    if (gpu_->offscreen)
    {
        try
        {
            gpu_->offscreen->make_current();
        }
        catch (const Error&)
        {
            // The context is gone: the driver frees its objects with it.
        }
    }
    gpu_->scene.reset();
    gpu_->renderer.reset();
    gpu_->target.reset();
    ui_.reset();
    gpu_->offscreen.reset();
}

BBox App::scene_box() const
{
    return bounding_box(session.state().cloud);
}

void App::open(const std::filesystem::path& path)
{
    session.open(path);
    fixed_.reset();
    const pipeline::JobState& s = session.state();
    settings.mesh = s.has_mesh();
    settings.points = !s.has_mesh();
    set_default_view();
}

void App::set_default_view()
{
    set_view(ViewPreset::Iso);
    if (const std::optional<SensorView> sensor =
            scanner_view(session.state().cloud, width_, height_))
    {
        fixed_ = sensor->camera;
        orbit_ = render::orbit_from_camera(*fixed_, scene_box());
    }
}

void App::save_camera(const std::filesystem::path& path) const
{
    io::write_camera(camera(), path);
}

void App::load_camera(const std::filesystem::path& path)
{
    const Camera cam = io::read_camera(path);
    if (cam.viewport[0] != 0 || cam.viewport[1] != 0)
        throw InvalidInput(path.string() + ": the viewer draws cameras whose viewport starts at "
                                           "0,0");
    resize(cam.viewport[2], cam.viewport[3]);
    fixed_ = cam;
    orbit_ = render::orbit_from_camera(cam, scene_box());
}

Camera App::camera() const
{
    if (fixed_)
        return *fixed_;
    return orbit_.camera(width_, height_);
}

void App::set_view(ViewPreset preset)
{
    const bool ortho = orbit_.orthographic;
    orbit_ = render::fit_orbit(scene_box(), preset, double(width_) / height_);
    orbit_.orthographic = ortho;
    fixed_.reset();
}

void App::rotate(double dx, double dy)
{
    fixed_.reset();
    const Vec2d c(0.5 * width_, 0.5 * height_);
    render::arcball(orbit_, c, c + Vec2d(dx, dy), width_, height_);
}

void App::pan_by(double dx, double dy)
{
    fixed_.reset();
    render::pan(orbit_, Vec2d(dx, dy), height_);
}

void App::zoom_by(double factor)
{
    fixed_.reset();
    render::zoom(orbit_, factor);
}

void App::set_orthographic(bool on)
{
    fixed_.reset();
    orbit_.orthographic = on;
}

void App::resize(int width, int height)
{
    if (width < 1 || height < 1 || width > 16384 || height > 16384)
        throw InvalidInput("a frame of " + std::to_string(width) + "x" + std::to_string(height) +
                           " pixels: each side must be 1..16384");
    if (width == width_ && height == height_)
        return;
    width_ = width;
    height_ = height;
    if (ui_)
        ui_->set_size(width, height);
    if (gpu_->target)
        gpu_->target = std::make_unique<render::Framebuffer>(width_, height_, 0);
    fixed_.reset();
}

void App::select_polygon(const std::vector<Vec2d>& polygon, Combine how)
{
    session.select_polygon(camera(), polygon, visible_only, how);
    last_polygon_ = polygon;
    last_polygon_camera_ = camera();
    last_polygon_visible_only_ = visible_only;
}

void App::save_polygon(const std::filesystem::path& path, const std::filesystem::path& camera_file)
{
    if (last_polygon_.empty())
        throw InvalidInput("no polygon selected yet");
    std::string text;
    for (const Vec2d& v : last_polygon_)
        text += (text.empty() ? "" : " ") + fmt::format("{},{}", v.x(), v.y());
    // Both files or neither, and the camera the polygon was drawn in, not today's view.
    io::CommitGroup group;
    io::write_camera(last_polygon_camera_, camera_file);
    io::AtomicWriter out(path);
    out.write(text + "\n");
    out.commit();
    group.commit();
    last_message_ =
        fmt::format("colorsurf delete IN OUT --polygon \"{}\" --camera {}{}", text,
                    camera_file.string(), last_polygon_visible_only_ ? " --visible-only" : "");
    last_failed_ = false;
}

void App::select_rectangle(const Vec2d& a, const Vec2d& b, Combine how)
{
    const std::vector<Vec2d> r{{a.x(), a.y()}, {b.x(), a.y()}, {b.x(), b.y()}, {a.x(), b.y()}};
    select_polygon(r, how);
}

bool App::pick_line(const Vec2d& mouse, Combine how)
{
    const auto line = session.line_at(camera(), mouse, depth_at(mouse));
    if (!line)
        return false;
    const std::uint32_t k = *line;
    session.select_lines(std::span<const std::uint32_t>(&k, 1), how);
    return true;
}

void App::sync_scene()
{
    const pipeline::JobState* shown = &session.state();
    const bool before = show_before && session.before();
    if (before)
        shown = session.before();
    if (gpu_->geometry_revision != session.geometry_revision() || gpu_->showing_before != before)
    {
        gpu_->scene->set(render::scene_data(shown->cloud, shown->face_span()));
        gpu_->geometry_revision = session.geometry_revision();
        gpu_->showing_before = before;
        gpu_->selection_revision = 0;
    }
    if (gpu_->selection_revision != session.selection_revision() ||
        gpu_->showing_boundaries != show_boundaries || gpu_->preview_revision != preview_revision_)
    {
        // Marks in place: the selection (of the shown geometry) and the color boundaries.
        const Selection& sel = session.selection();
        const auto& flags = shown->cloud.flags;
        std::vector<std::uint8_t> marks;
        const bool any_boundary = show_boundaries && !flags.empty();
        const bool any_preview = previewed() > 0;
        if (!before && (session.selected() > 0 || any_boundary || any_preview))
        {
            marks.assign(shown->cloud.size(), 0);
            for (std::size_t i = 0; i < marks.size(); ++i)
                marks[i] = static_cast<std::uint8_t>(
                    (i < sel.size() && sel[i] ? render::mark::selected : 0) |
                    (any_boundary && (flags[i] & vertex_flag::color_boundary)
                         ? render::mark::color_boundary
                         : 0) |
                    (any_preview && preview_[i] ? render::mark::preview : 0));
        }
        gpu_->scene->set_marks(marks);
        gpu_->selection_revision = session.selection_revision();
        gpu_->showing_boundaries = show_boundaries;
        gpu_->preview_revision = preview_revision_;
    }
}

void App::draw_scene(bool moving)
{
    sync_scene();
    render::DrawSettings s = settings;
    if (s.mesh && gpu_->scene->face_count() == 0)
        s.points = true; // a mesh view of points shows the points
    s.moving = moving;
    s.moving_points = moving_budget_;
    gpu_->renderer->draw(*gpu_->scene, camera(), s);
}

void App::adapt_moving_budget(double frame_seconds)
{
    if (!(frame_seconds > 0.0))
        return;
    constexpr double kTarget = 1.0 / 30.0;
    const double factor = std::clamp(kTarget / frame_seconds, 0.5, 1.5);
    moving_budget_ = std::clamp(static_cast<std::size_t>(double(moving_budget_) * factor),
                                std::size_t{20'000}, render::kMovingPoints);
}

float App::depth_at(const Vec2d& mouse)
{
    const int x = static_cast<int>(mouse.x());
    const int y = height_ - 1 - static_cast<int>(mouse.y());
    if (x < 0 || y < 0 || x >= width_ || y >= height_)
        return 1.0f;
    // A frame of its own: a window's buffers are undefined after a swap.
    if (gpu_->offscreen)
        gpu_->offscreen->make_current();
    render::Framebuffer target(width_, height_, 0);
    draw_scene();
    const float depth = render::read_depth_at(x, y);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (gpu_->target)
        gpu_->target->bind();
    return depth;
}

void App::screenshot(const std::filesystem::path& path)
{
    if (!io::is_image_path(path))
        throw InvalidInput(path.string() + ": a screenshot is a .png, .jpg, .jpeg or .bmp file");
    if (gpu_->offscreen)
        gpu_->offscreen->make_current();
    render::Framebuffer target(width_, height_, render::default_samples());
    draw_scene();
    const Image image = target.read_color();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (gpu_->target)
        gpu_->target->bind();
    io::write_image(image, path);
}

double App::turn(int frames, double step)
{
    if (frames < 1)
        throw InvalidInput("turn: at least one frame");
    if (gpu_->offscreen)
        gpu_->offscreen->make_current();
    sync_scene(); // the upload is not part of the turning
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < frames; ++k)
    {
        rotate(step, 0.0);
        if (ui_)
        {
            ui_->turning = true;
            frame();
        }
        else
        {
            const auto t0 = std::chrono::steady_clock::now();
            gpu_->target->bind();
            draw_scene(true);
            glFinish();
            adapt_moving_budget(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
    }
    if (ui_)
        ui_->turning = ui_->moving = false;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double fps = frames / std::max(seconds, 1e-9);
    last_message_ =
        fmt::format("turned {} frames at {:.1f} frames per second ({} points a "
                    "frame while moving)",
                    frames, fps, std::min(moving_budget_, session.state().cloud.size()));
    last_failed_ = false;
    return fps;
}

void App::screenshot_window(const std::filesystem::path& path)
{
    if (!ui_)
        throw InvalidInput("a window screenshot needs the window (not --offscreen)");
    if (!io::is_image_path(path))
        throw InvalidInput(path.string() + ": a screenshot is a .png, .jpg, .jpeg or .bmp file");
    window_shot_ = path;
    // Two frames: ImGui lays new windows out on the first.
    frame();
    window_shot_ = path;
    frame();
}

std::size_t App::previewed() const
{
    if (preview_geometry_ != session.geometry_revision() ||
        preview_.size() != session.state().cloud.size())
        return 0;
    std::size_t n = 0;
    for (const std::uint8_t p : preview_)
        n += p;
    return n;
}

void App::preview_step(const pipeline::Step& step, const pipeline::StepParams& params)
{
    start_step(step, params);
    worker_->preview = true;
}

void App::start_step(const pipeline::Step& step, const pipeline::StepParams& params)
{
    if (worker_ && !worker_->finished)
        throw InvalidInput("a step is running: wait for it or cancel it first");
    finish_step(); // a finished step's result is taken before the next one starts
    worker_ = std::make_unique<Worker>();
    worker_->geometry = session.geometry_revision();
    worker_->status = {true, std::string(step.title), "", 0, 0};
    Worker* w = worker_.get();
    // The step runs on a copy: the frame keeps drawing the geometry meanwhile, and a cancel or
    // a failure leaves it as it was.
    w->thread = std::thread(
        [w, &step, params, state = session.state()]() mutable
        {
            Progress progress(
                [w](std::string_view stage, std::size_t done, std::size_t total)
                {
                    const std::lock_guard lock(w->mutex);
                    w->status.stage.assign(stage);
                    w->status.done = done;
                    w->status.total = total;
                });
            {
                const std::lock_guard lock(w->mutex);
                w->progress = &progress;
                if (w->cancelled)
                    progress.cancel();
            }
            try
            {
                // As the step's CLI command: line breaks found first for a scan-line step.
                if (step.needs_lines)
                    ensure_line_breaks(state.cloud);
                pipeline::StepReport report =
                    pipeline::run_step(step, state, params, {.progress = &progress});
                const std::lock_guard lock(w->mutex);
                w->report = std::move(report);
                w->result = std::move(state);
            }
            catch (const Cancelled&)
            {
                const std::lock_guard lock(w->mutex);
                w->error = "cancelled";
                w->cancelled = true;
            }
            catch (const std::exception& e)
            {
                const std::lock_guard lock(w->mutex);
                w->error = e.what();
            }
            const std::lock_guard lock(w->mutex);
            w->progress = nullptr;
            w->status.running = false;
            w->finished = true;
        });
}

StepStatus App::step_status() const
{
    if (!worker_)
        return {};
    const std::lock_guard lock(worker_->mutex);
    return worker_->status;
}

void App::cancel_step()
{
    if (!worker_)
        return;
    const std::lock_guard lock(worker_->mutex);
    worker_->cancelled = true;
    if (worker_->progress)
        worker_->progress->cancel();
}

void App::finish_step()
{
    if (!worker_ || !worker_->finished)
        return;
    worker_->thread.join();
    Worker& w = *worker_;
    if (w.result && w.geometry != session.geometry_revision())
    {
        // The scan was edited (deleted, undone, another file opened) while the step ran on the
        // copy it started from: its result belongs to a scan that is no longer there.
        last_message_ = w.status.name + ": the scan changed while the step ran; run it again";
        last_failed_ = true;
    }
    else if (w.result && w.preview)
    {
        // The points the step keeps are the input's in order when it only removes points:
        // walk both, and what the output skips is what the step would remove.
        const ScanCloud& in = session.state().cloud;
        const ScanCloud& out = w.result->cloud;
        preview_.assign(in.size(), 0);
        std::size_t j = 0;
        for (std::size_t i = 0; i < in.size(); ++i)
        {
            if (j < out.size() && in.world(i) == out.world(j))
                ++j;
            else
                preview_[i] = 1;
        }
        preview_geometry_ = session.geometry_revision();
        ++preview_revision_;
        if (j != out.size())
        {
            preview_.clear();
            last_message_ = w.status.name + " moves points: run it and compare with \"before "
                                            "the last edit\"";
        }
        else
            last_message_ = fmt::format("{} would remove {} of {} points (marked)", w.status.name,
                                        in.size() - out.size(), in.size());
        last_failed_ = false;
    }
    else if (w.result)
    {
        const pipeline::StepReport& r = w.report;
        last_message_ = fmt::format("{}: {} -> {} points", r.name, r.input_points, r.output_points);
        if (r.input_faces || r.output_faces)
            last_message_ += fmt::format(", {} -> {} faces", r.input_faces, r.output_faces);
        last_message_ += fmt::format(" in {:.0f} ms", r.ms);
        for (const std::string& warning : r.warnings)
            last_message_ += "\nwarning: " + warning;
        last_failed_ = false;
        session.commit(std::move(*w.result), "step " + w.status.name);
        if (session.state().has_mesh() && r.output_faces > 0 && r.input_faces == 0)
            settings.mesh = true, settings.points = false;
    }
    else
    {
        last_message_ = w.status.name + ": " + w.error;
        last_failed_ = true;
    }
    worker_.reset();
}

std::string App::wait_step()
{
    while (worker_ && !worker_->finished)
    {
        if (ui_)
            frame();
        else
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    finish_step();
    return last_message_;
}

} // namespace colorsurf::viewer
