// SPDX-License-Identifier: MIT
// colorsurf-view [FILE]: the interactive viewer (SPEC §11, thesis chapters 5 and 6.1), and its
// scriptable form: --screenshot renders one frame and exits, --script replays UI actions.
#include "app.h"
#include "colorsurf/core/error.h"
#include "colorsurf/io/file.h"
#include "colorsurf/pipeline/synth.h"
#include "script.h"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace
{

std::pair<int, int> parse_size(const std::string& text)
{
    int width = 0, height = 0;
    char x = 0;
    std::istringstream in(text);
    if (!(in >> width >> x >> height) || x != 'x' || !in.eof() || width < 1 || height < 1 ||
        width > 16384 || height > 16384)
        throw CLI::ValidationError("--size", "expected WxH in 1..16384, got '" + text + "'");
    return {width, height};
}

} // namespace

int main(int argc, char** argv)
{
    colorsurf::io::use_huge_pages(argv);
    using namespace colorsurf;
    CLI::App cli("colorsurf-view: look at scans and meshes in true color, select and delete by "
                 "hand with undo, run every step from a panel, save pictures");
    std::string file, screenshot, camera, size = "1280x800", view = "auto", script;
    bool offscreen = false, hidden = false;
    cli.add_option("FILE", file,
                   "A scan or mesh in any format colorsurf reads (default: the "
                   "built-in sample scan)");
    cli.add_option("--screenshot", screenshot, "Render one frame to PNG, JPG or BMP and exit");
    cli.add_option("--camera", camera,
                   "Camera JSON to see through (colorsurf camera, the "
                   "viewer's saved camera); its viewport is the size");
    cli.add_option("--size", size, "Window or picture WxH")->capture_default_str();
    cli.add_option("--view", view,
                   "Fitted view: front, top, iso, or auto (the scanner's view of a cloud in its "
                   "scanner's frame, a depth frame's image; else iso)")
        ->check(CLI::IsMember({"auto", "front", "top", "iso"}))
        ->capture_default_str();
    cli.add_option("--script", script, "Replay UI actions from a file, one a line, then exit");
    cli.add_flag("--offscreen", offscreen,
                 "No window even when there is a display (EGL): for --screenshot and --script");
    cli.add_flag("--hidden", hidden, "A window that is not shown (tests under Xvfb)");
    cli.footer(viewer::kScriptHelp);
    try
    {
        cli.parse(argc, argv);
    }
    catch (const CLI::ParseError& e)
    {
        return cli.exit(e) == 0 ? 0 : 1;
    }
    io::install_signal_handlers();
    const bool batch = !screenshot.empty() || !script.empty();
    try
    {
        const auto [width, height] = parse_size(size);
        viewer::ViewerOptions options;
        options.width = width;
        options.height = height;
        // A batch run needs no display: a window only where one is (and not refused).
        const char* display = std::getenv("DISPLAY");
        options.window = !batch || (!offscreen && display && *display);
        options.hidden = hidden || batch;
        viewer::App app(options);
        if (!file.empty())
            app.open(file);
        else
        {
            pipeline::JobState sample;
            sample.cloud = pipeline::sample_scan().cloud;
            app.session.reset(std::move(sample), "sample");
            app.settings.points = true;
            app.settings.mesh = false;
        }
        if (view == "auto")
            app.set_default_view();
        else
            app.set_view(view_preset_from_string(view));
        if (!camera.empty())
            app.load_camera(camera);
        if (!script.empty())
        {
            const io::MappedFile text(script);
            viewer::run_script(app, text.data(), script, std::cout);
        }
        if (!screenshot.empty())
            app.screenshot(screenshot);
        if (!batch)
            app.run();
        return 0;
    }
    catch (const CLI::ParseError& e)
    {
        return cli.exit(e) == 0 ? 0 : 1;
    }
    catch (const InvalidParameter& e)
    {
        std::cerr << "colorsurf-view: error: " << e.what() << "\n";
        return 1;
    }
    catch (const Error& e)
    {
        std::cerr << "colorsurf-view: error: " << e.what() << "\n";
        return 2;
    }
    catch (const std::exception& e)
    {
        std::cerr << "colorsurf-view: internal error: " << e.what() << "\n";
        return 3;
    }
}
