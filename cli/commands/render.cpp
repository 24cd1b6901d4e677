// SPDX-License-Identifier: MIT
// colorsurf render IN OUT.png: a picture of a scan or mesh with no window and no X server
// (render/: EGL on Mesa), through a camera file or a fitted view (SPEC §11).
#include "../common.h"
#include "colorsurf/core/error.h"
#include "colorsurf/io/camera_json.h"
#include "colorsurf/io/image.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/render/offscreen.h"

#include <chrono>
#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_render(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "render", "Render a scan or mesh to a picture (PNG, JPG, BMP) without a window");
    struct Options
    {
        std::string in, out, camera, view = "iso", size = "1024x768", draw = "auto";
        bool wireframe = false, lines = false, axes = false, flat = false, square = false;
        float point_size = 3.0f;
        int samples = -1;
        std::vector<int> background;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Scan or mesh")->required();
    cmd->add_option("OUT", o->out, "Picture: .png, .jpg or .bmp")->required();
    auto* camera = cmd->add_option("--camera", o->camera,
                                   "Camera JSON (colorsurf camera, the viewer's saved camera)");
    cmd->add_option("--view", o->view,
                    "Fitted view when no --camera: front, top, iso or sensor (the scanner's)")
        ->check(CLI::IsMember({"front", "top", "iso", "sensor"}))
        ->capture_default_str()
        ->excludes(camera);
    cmd->add_option("--size", o->size, "Picture WxH in pixels (default: the camera's viewport)");
    cmd->add_option("--draw", o->draw, "auto (faces when there are, else points), points, mesh")
        ->check(CLI::IsMember({"auto", "points", "mesh"}))
        ->capture_default_str();
    cmd->add_flag("--wireframe", o->wireframe, "Edges over the faces");
    cmd->add_flag("--lines", o->lines, "Scan lines as polylines, their breaks marked");
    cmd->add_flag("--axes", o->axes, "Axes with ticks from the box's low corner");
    cmd->add_flag("--flat", o->flat, "Flat shading (default: smooth where the file has normals)");
    cmd->add_flag("--square-points", o->square, "Square points instead of round splats");
    cmd->add_option("--point-size", o->point_size, "Point size in pixels")
        ->check(CLI::Range(1.0f, 64.0f))
        ->capture_default_str();
    cmd->add_option("--samples", o->samples,
                    "Multisampling, 0 = none (default: 4 on a GPU, none on Mesa's llvmpipe)")
        ->check(CLI::Range(0, 16));
    cmd->add_option("--background", o->background, "Background r,g,b in 0..255")
        ->delimiter(',')
        ->expected(3)
        ->check(CLI::Range(0, 255));
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o, camera]
        {
            if (!io::is_image_path(o->out))
                throw CLI::ValidationError(
                    "OUT", "expected a .png, .jpg, .jpeg or .bmp file, got '" + o->out + "'");
            const bool sized = !camera->count() || o->size != "1024x768";
            const std::pair<int, int> size = parse_size(o->size, "--size");
            const int width = size.first, height = size.second;
            const io::Geometry g = read_input(o->in, ctx);
            require_points(g, o->in);
            Camera cam;
            if (camera->count())
            {
                cam = io::read_camera(o->camera);
                if (sized && (cam.viewport[2] != width || cam.viewport[3] != height))
                    throw CLI::ValidationError("--size", "the camera's viewport is " +
                                                             std::to_string(cam.viewport[2]) + "x" +
                                                             std::to_string(cam.viewport[3]) +
                                                             ": leave --size out to use it");
            }
            else if (o->view == "sensor")
                cam = sensor_camera(g.points, width, height).camera;
            else
            {
                const ViewAxes axes = view_axes(view_preset_from_string(o->view));
                cam = fit_camera(bounding_box(g.points), width, height, 45.0, axes.direction,
                                 axes.up);
            }
            const render::SceneData data = render::scene_data(g.points, g.faces);
            render::DrawSettings s = render::default_settings(data);
            if (o->draw == "points")
                s.points = true, s.mesh = false;
            else if (o->draw == "mesh")
            {
                if (g.faces.empty())
                    throw InvalidInput(o->in + ": --draw mesh, but the file has no faces");
                s.points = false, s.mesh = true;
            }
            s.wireframe = o->wireframe;
            s.lines = o->lines;
            s.axes = o->axes;
            s.shading = o->flat ? render::Shading::Flat : render::Shading::Smooth;
            s.round_points = !o->square;
            s.point_size = o->point_size;
            if (!o->background.empty())
                s.background = Rgb8{static_cast<std::uint8_t>(o->background[0]),
                                    static_cast<std::uint8_t>(o->background[1]),
                                    static_cast<std::uint8_t>(o->background[2])};
            const auto start = std::chrono::steady_clock::now();
            render::OffscreenRenderer renderer;
            const double init_ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            auto [picture, ms] =
                pipeline::timed([&] { return renderer.render(data, cam, s, o->samples); });
            io::write_image(picture.image, o->out);
            nlohmann::json j = counts(g.points.size(), 0, g.faces.size(), 0, ms);
            j["params"] = {{"width", picture.image.width},
                           {"height", picture.image.height},
                           {"view", camera->count() ? "camera" : o->view},
                           {"draw", s.mesh && !g.faces.empty() ? "mesh" : "points"},
                           {"samples", picture.samples}};
            j["context_ms"] = init_ms;
            j["renderer"] = renderer.description();
            finish(ctx, j,
                   fmt::format("render: {} ({}x{}) -> {} in {:.0f} ms\n", o->in,
                               picture.image.width, picture.image.height, o->out, ms));
        });
}

} // namespace colorsurf::cli
