// SPDX-License-Identifier: MIT
#include "script.h"

#include "colorsurf/core/error.h"
#include "colorsurf/pipeline/job_file.h"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace colorsurf::viewer
{

const char* const kScriptHelp = R"(Script actions, one a line (# starts a comment):
  open FILE                      any format colorsurf reads
  size W H                       the frame's size in pixels
  camera CAM.json                see through a camera file exactly (its viewport is the size)
  save-camera CAM.json           the current view, as colorsurf delete --camera reads it
  view front|top|iso             a fitted view;  ortho on|off
  rotate DX DY | pan DX DY | zoom F    as a mouse drag of DX, DY pixels; F > 1 nearer
  turn N                         N frames turning (status' message: frames per second)
  select [add|remove] polygon x,y x,y ...   mouse pixels, origin top-left (delete --polygon)
  select [add|remove] rect x,y x,y | lasso x,y ... | lines K,K,... | line-at x,y | broken
  select [add|remove] box x0,y0,z0,x1,y1,z1 | all | none | invert
  select visible-only on|off     polygon selections see only unoccluded points
  delete | keep | undo | redo    the selection deleted or kept; every edit and step undoes
  step NAME key=value ...        a registered step (colorsurf steps), run and waited for
  start NAME key=value ... | cancel | wait    the same without waiting; cancel; wait for it
  preview NAME key=value ...     marks what the step would remove, changing nothing
  save-polygon FILE CAM.json     the last polygon and the view, for colorsurf delete
  show points|mesh|wireframe|lines|axes|boundaries|before on|off
  point-size N | background r,g,b
  export FILE | screenshot FILE.png|jpg|bmp   the frame without the panels
  screenshot-window FILE         the window as the user sees it, panels included
  status                         prints {"points", "faces", "lines", "selected", "undo", "redo"}
)";

namespace
{

std::vector<std::string> words_of(const std::string& line)
{
    std::vector<std::string> out;
    std::istringstream in(line);
    std::string w;
    while (in >> w)
        out.push_back(w);
    return out;
}

std::vector<double> numbers(const std::string& text, std::size_t expected = 0)
{
    std::vector<double> out;
    std::string item;
    std::istringstream in(text);
    while (std::getline(in, item, ','))
    {
        // Decimal numbers only (no hex, no inf or nan), each item whole.
        double v = 0;
        const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
        if (item.empty() || ec != std::errc() || end != item.data() + item.size() ||
            !std::isfinite(v))
            throw InvalidInput("expected numbers separated by commas, got " + excerpt(text));
        out.push_back(v);
    }
    if (text.empty() || text.back() == ',')
        throw InvalidInput("expected numbers separated by commas, got " + excerpt(text));
    if (expected && out.size() != expected)
        throw InvalidInput("expected " + std::to_string(expected) + " numbers, got " +
                           excerpt(text));
    return out;
}

// A whole number in [lo, hi], for sizes and counts.
int whole(double v, int lo, int hi, const char* what)
{
    if (v != std::floor(v) || v < lo || v > hi)
        throw InvalidInput(std::string(what) + " must be a whole number in " + std::to_string(lo) +
                           ".." + std::to_string(hi));
    return static_cast<int>(v);
}

Vec2d pixel(const std::string& text)
{
    const std::vector<double> v = numbers(text, 2);
    return {v[0], v[1]};
}

bool on_off(const std::vector<std::string>& w, std::size_t i)
{
    if (i >= w.size() || (w[i] != "on" && w[i] != "off"))
        throw InvalidInput("expected on or off");
    return w[i] == "on";
}

double number(const std::vector<std::string>& w, std::size_t i)
{
    if (i >= w.size())
        throw InvalidInput("a number is missing");
    return numbers(w[i], 1)[0];
}

const std::string& arg(const std::vector<std::string>& w, std::size_t i, const char* what)
{
    if (i >= w.size())
        throw InvalidInput(std::string(what) + " is missing");
    return w[i];
}

// key=value: a number, true/false, a comma list of numbers (a point or box), else a word.
nlohmann::json value_of(const std::string& text)
{
    if (text == "true" || text == "false")
        return text == "true";
    if (text == "null")
        return nullptr;
    try
    {
        const std::vector<double> v = numbers(text);
        if (text.find(',') != std::string::npos)
            return v;
        // Integers stay integers, for the count fields.
        if (text.find_first_of(".eE") == std::string::npos)
            return std::stoll(text);
        return v[0];
    }
    catch (const std::exception&)
    {
        return text;
    }
}

enum class StepRun
{
    Wait,
    Start,
    Preview,
};

void run_step_line(App& app, const std::vector<std::string>& w, StepRun how,
                   const std::filesystem::path& source, std::size_t line_number)
{
    std::string name = arg(w, 1, "the step's name");
    for (char& c : name)
        if (c == '-')
            c = '_'; // the CLI's command name or the pipeline key
    const pipeline::Step* step = pipeline::find_step(name);
    if (!step)
    {
        std::string known;
        for (const pipeline::Step& s : pipeline::steps())
            known += (known.empty() ? "" : ", ") + std::string(s.key);
        throw InvalidInput("no step '" + w[1] + "' (the steps: " + known + ")");
    }
    nlohmann::json j = nlohmann::json::object();
    for (std::size_t i = 2; i < w.size(); ++i)
    {
        const std::size_t eq = w[i].find('=');
        if (eq == std::string::npos || eq == 0)
            throw InvalidInput("expected key=value, got '" + w[i] + "'");
        j[w[i].substr(0, eq)] = value_of(w[i].substr(eq + 1));
    }
    pipeline::StepParams params = step->defaults();
    pipeline::read_step_params(j, *step, params,
                               source.string() + ":" + std::to_string(line_number));
    if (how == StepRun::Preview)
        app.preview_step(*step, params);
    else
        app.start_step(*step, params);
    if (how != StepRun::Start)
    {
        app.wait_step();
        if (app.last_failed())
            throw InvalidInput(app.last_message());
    }
}

void select_line(App& app, std::vector<std::string> w)
{
    Combine how = Combine::Replace;
    if (w.size() > 1 && (w[1] == "add" || w[1] == "remove"))
    {
        how = w[1] == "add" ? Combine::Add : Combine::Remove;
        w.erase(w.begin() + 1);
    }
    const std::string& what = arg(w, 1, "what to select");
    Session& s = app.session;
    if (what == "visible-only")
        app.visible_only = on_off(w, 2);
    else if (what == "polygon" || what == "lasso")
    {
        std::vector<Vec2d> polygon;
        for (std::size_t i = 2; i < w.size(); ++i)
            polygon.push_back(pixel(w[i]));
        if (polygon.size() < 3)
            throw InvalidInput("a polygon needs at least 3 vertices x,y");
        app.select_polygon(polygon, how);
    }
    else if (what == "rect")
        app.select_rectangle(pixel(arg(w, 2, "a corner")), pixel(arg(w, 3, "a corner")), how);
    else if (what == "lines")
    {
        std::vector<std::uint32_t> lines;
        for (const double v : numbers(arg(w, 2, "the lines")))
        {
            if (v < 0 || v != std::floor(v) || v >= double(s.state().cloud.line_count()))
                throw InvalidInput("line " + std::to_string(v) + " is not one of the " +
                                   std::to_string(s.state().cloud.line_count()) + " scan lines");
            lines.push_back(static_cast<std::uint32_t>(v));
        }
        s.select_lines(lines, how);
    }
    else if (what == "line-at")
    {
        if (!app.pick_line(pixel(arg(w, 2, "the pixel")), how))
            throw InvalidInput("no scan line near " + w[2]);
    }
    else if (what == "broken")
        s.select_broken_lines(how);
    else if (what == "box")
    {
        const std::vector<double> v = numbers(arg(w, 2, "the box"), 6);
        BBox box;
        box.add(Vec3d(v[0], v[1], v[2]));
        box.add(Vec3d(v[3], v[4], v[5]));
        s.select_box(box, how);
    }
    else if (what == "all")
        s.select_all();
    else if (what == "none")
        s.select_none();
    else if (what == "invert")
        s.invert_selection();
    else
        throw InvalidInput("select what? '" + what + "'");
}

void show_line(App& app, const std::vector<std::string>& w)
{
    const std::string& what = arg(w, 1, "what to show");
    const bool on = on_off(w, 2);
    render::DrawSettings& d = app.settings;
    if (what == "points")
        d.points = on;
    else if (what == "mesh")
        d.mesh = on;
    else if (what == "wireframe")
        d.wireframe = on;
    else if (what == "lines")
        d.lines = on;
    else if (what == "axes")
        d.axes = on;
    else if (what == "boundaries")
        app.show_boundaries = on;
    else if (what == "before")
        app.show_before = on;
    else
        throw InvalidInput("show what? '" + what + "'");
}

void run_line(App& app, const std::vector<std::string>& w, const std::filesystem::path& source,
              std::size_t line_number, std::ostream& out)
{
    const std::string& a = w[0];
    if (a == "open")
        app.open(arg(w, 1, "the file"));
    else if (a == "size")
    {
        if (w.size() == 2 && w[1].find('x') != std::string::npos)
        {
            const std::size_t x = w[1].find('x');
            app.resize(whole(numbers(w[1].substr(0, x), 1)[0], 1, 16384, "a width"),
                       whole(numbers(w[1].substr(x + 1), 1)[0], 1, 16384, "a height"));
        }
        else
            app.resize(whole(number(w, 1), 1, 16384, "a width"),
                       whole(number(w, 2), 1, 16384, "a height"));
    }
    else if (a == "camera")
        app.load_camera(arg(w, 1, "the camera file"));
    else if (a == "save-camera")
        app.save_camera(arg(w, 1, "the camera file"));
    else if (a == "view")
        app.set_view(view_preset_from_string(arg(w, 1, "the view")));
    else if (a == "ortho")
        app.set_orthographic(on_off(w, 1));
    else if (a == "rotate")
        app.rotate(number(w, 1), number(w, 2));
    else if (a == "pan")
        app.pan_by(number(w, 1), number(w, 2));
    else if (a == "zoom")
        app.zoom_by(number(w, 1));
    else if (a == "turn")
        app.turn(whole(number(w, 1), 1, 100000, "turn's frame count"));
    else if (a == "select")
        select_line(app, w);
    else if (a == "delete" || a == "keep")
        app.session.delete_selected(a == "keep");
    else if (a == "undo")
    {
        if (!app.session.undo())
            throw InvalidInput("nothing to undo");
    }
    else if (a == "redo")
    {
        if (!app.session.redo())
            throw InvalidInput("nothing to redo");
    }
    else if (a == "step" || a == "start" || a == "preview")
        run_step_line(app, w,
                      a == "step"    ? StepRun::Wait
                      : a == "start" ? StepRun::Start
                                     : StepRun::Preview,
                      source, line_number);
    else if (a == "save-polygon")
        app.save_polygon(arg(w, 1, "the polygon file"), arg(w, 2, "the camera file"));
    else if (a == "cancel")
        app.cancel_step();
    else if (a == "wait")
        app.wait_step();
    else if (a == "show")
        show_line(app, w);
    else if (a == "point-size")
    {
        const double size = number(w, 1);
        if (!(size >= 1.0 && size <= 64.0))
            throw InvalidInput("a point size is 1..64 pixels");
        app.settings.point_size = static_cast<float>(size);
    }
    else if (a == "background")
    {
        const std::vector<double> c = numbers(arg(w, 1, "the color r,g,b"), 3);
        for (const double v : c)
            if (v < 0 || v > 255)
                throw InvalidInput("a color is r,g,b in 0..255");
        app.settings.background =
            Rgb8{static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
                 static_cast<std::uint8_t>(c[2])};
    }
    else if (a == "export")
        app.export_to(arg(w, 1, "the file"));
    else if (a == "screenshot")
        app.screenshot(arg(w, 1, "the picture file"));
    else if (a == "screenshot-window")
        app.screenshot_window(arg(w, 1, "the picture file"));
    else if (a == "status")
    {
        const pipeline::JobState& s = app.session.state();
        out << nlohmann::json{{"points", s.cloud.size()},
                              {"faces", s.face_count()},
                              {"lines", s.cloud.line_count()},
                              {"selected", app.session.selected()},
                              {"undo", app.session.undo_label()},
                              {"redo", app.session.redo_label()},
                              {"message", app.last_message()},
                              {"window", app.has_window()},
                              {"previewed", app.previewed()}}
                   .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
            << "\n";
    }
    else
        throw InvalidInput("unknown action '" + a + "' (colorsurf-view --help lists them)");
}

} // namespace

void run_script(App& app, std::string_view text, const std::filesystem::path& source,
                std::ostream& out)
{
    std::istringstream in{std::string(text)};
    std::string line;
    std::size_t number = 0;
    while (std::getline(in, line))
    {
        ++number;
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos)
            line.resize(hash);
        const std::vector<std::string> w = words_of(line);
        if (w.empty())
            continue;
        try
        {
            run_line(app, w, source, number, out);
            if (app.has_window())
                app.frame(); // the UI draws every action, as a user would see it
        }
        catch (const ParseError&)
        {
            throw;
        }
        catch (const Error& e)
        {
            throw ParseError(source, number, e.what());
        }
    }
    app.wait_step();
}

} // namespace colorsurf::viewer
