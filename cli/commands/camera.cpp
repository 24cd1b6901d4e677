// SPDX-License-Identifier: MIT
// colorsurf camera IN OUT.json: a camera fitted to a scan (SPEC §11), in the camera file form
// that `delete --polygon --camera` reads, so a selection needs no viewer.
#include "colorsurf/core/camera.h"

#include "../common.h"
#include "colorsurf/core/error.h"
#include "colorsurf/io/camera_json.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>
#include <optional>

namespace colorsurf::cli
{

void add_camera(CLI::App& app, Context& ctx)
{
    auto* cmd =
        app.add_subcommand("camera", "Write a camera fitted to a scan (for delete --polygon)");
    struct Options
    {
        std::string in, out, view = "front", size = "1024x768";
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Scan or mesh")->required();
    cmd->add_option("OUT", o->out, "Camera JSON")->required();
    cmd->add_option("--view", o->view,
                    "front (from -y, z up: the translating scanner's view), top (from +z, y up), "
                    "iso (from -x -y +z) or sensor (from the scanner of a cloud in its "
                    "scanner's frame, e.g. a depth frame: its image's columns and rows)")
        ->check(CLI::IsMember({"front", "top", "iso", "sensor"}))
        ->capture_default_str();
    cmd->add_option("--size", o->size, "Viewport WxH in pixels")->capture_default_str();
    cmd->footer("The camera file is JSON: {\"view\": [16 numbers], \"projection\": [16 numbers], "
                "\"viewport\": [x, y, width, height]}, 4x4 matrices column-major as OpenGL "
                "takes them. delete --polygon takes window pixels of this view, origin top-left.");
    add_common_flags(*cmd, ctx, false);
    cmd->callback(
        [&ctx, o]
        {
            const std::pair<int, int> size = parse_size(o->size, "--size");
            const int width = size.first, height = size.second;
            const io::Geometry g = read_input(o->in, ctx);
            require_points(g, o->in);
            const BBox box = bounding_box(g.points);
            std::optional<SensorView> sensor;
            auto [camera, ms] = pipeline::timed(
                [&]
                {
                    if (o->view != "sensor")
                    {
                        const ViewAxes axes = view_axes(view_preset_from_string(o->view));
                        return fit_camera(box, width, height, 45.0, axes.direction, axes.up);
                    }
                    sensor = sensor_camera(g.points, width, height);
                    return sensor->camera;
                });
            io::write_camera(camera, o->out);
            nlohmann::json j = counts(g.points.size(), 0, g.faces.size(), 0, ms);
            j["params"] = {{"view", o->view}, {"width", width}, {"height", height}};
            if (sensor)
            {
                auto vec = [](const Vec3d& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
                j["sensor"] = {{"eye", vec(sensor->eye)},
                               {"direction", vec(sensor->direction)},
                               {"up", vec(sensor->up)},
                               {"fov_y", sensor->fov_y_degrees}};
            }
            finish(ctx, j,
                   fmt::format("camera: {} view of {} ({}x{}) -> {}\n", o->view, o->in, width,
                               height, o->out));
        });
}

} // namespace colorsurf::cli
