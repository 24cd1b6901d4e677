// SPDX-License-Identifier: MIT
// The window: GLFW events, Dear ImGui panels (one generated per registered step), mouse tools.
#include "ui.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/image.h"
#include "colorsurf/render/framebuffer.h"
#include "colorsurf/render/gl.h"

#include <GLFW/glfw3.h>
#include <algorithm>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <set>

namespace colorsurf::viewer
{

namespace
{

void drop_callback(GLFWwindow* window, int count, const char** paths)
{
    auto* ui = static_cast<App::Ui*>(glfwGetWindowUserPointer(window));
    for (int i = 0; i < count; ++i)
        ui->dropped.emplace_back(paths[i]);
}

ImU32 rgba(const Rgb8& c, int alpha = 255)
{
    return IM_COL32(c.r, c.g, c.b, alpha);
}

void tooltip(std::string_view text)
{
    if (!text.empty() && ImGui::IsItemHovered())
        ImGui::SetTooltip("%.*s", static_cast<int>(text.size()), text.data());
}

// One field of a step's parameters as a widget; true when the user changed it.
bool field_widget(const ParamField& f)
{
    const ParamInfo& info = f.info;
    std::string label(info.key);
    if (info.unit != Unit::None)
        label += " (" + std::string(to_word(info.unit)) + ")";
    bool changed = false;
    std::visit(
        [&](const auto& ref)
        {
            using R = std::decay_t<decltype(ref)>;
            if constexpr (std::is_same_v<R, double*>)
            {
                changed = ImGui::InputDouble(label.c_str(), ref, 0.0, 0.0, "%.6g");
                if (changed && std::isfinite(info.min))
                    *ref = std::max(*ref, info.min);
                if (changed && std::isfinite(info.max))
                    *ref = std::min(*ref, info.max);
            }
            else if constexpr (std::is_same_v<R, std::uint32_t*>)
            {
                changed = ImGui::InputScalar(label.c_str(), ImGuiDataType_U32, ref);
                if (changed && std::isfinite(info.min))
                    *ref = static_cast<std::uint32_t>(std::max(double(*ref), info.min));
                if (changed && std::isfinite(info.max))
                    *ref = static_cast<std::uint32_t>(std::min(double(*ref), info.max));
            }
            else if constexpr (std::is_same_v<R, bool*>)
                changed = ImGui::Checkbox(label.c_str(), ref);
            else if constexpr (std::is_same_v<R, ChoiceRef>)
            {
                const std::size_t current = ref.get();
                const std::string shown(ref.words[current]);
                if (ImGui::BeginCombo(label.c_str(), shown.c_str()))
                {
                    for (std::size_t i = 0; i < ref.words.size(); ++i)
                    {
                        const std::string word(ref.words[i]);
                        if (ImGui::Selectable(word.c_str(), i == current))
                            ref.set(i), changed = true;
                        if (i < ref.help.size())
                            tooltip(ref.help[i]);
                    }
                    ImGui::EndCombo();
                }
            }
            else
            {
                // A point, box, quaternion or matrix: unset (derived) until given, then a
                // start that is valid (a unit box, no rotation, the identity).
                const std::size_t n = vector_size(f.ref);
                std::vector<double> values = vector_values(f.ref);
                bool set = !values.empty();
                if (ImGui::Checkbox(("##set" + label).c_str(), &set))
                {
                    values.assign(n, 0.0);
                    if (set && n == 6)
                        values = {-1, -1, -1, 1, 1, 1};
                    if (set && n == 4)
                        values[0] = 1.0;
                    if (set && n == 16)
                        for (std::size_t d = 0; d < 16; d += 5)
                            values[d] = 1.0;
                    set_vector(f.ref, set ? values : std::vector<double>{}, info.key);
                    changed = true;
                }
                ImGui::SameLine();
                if (set)
                {
                    if (ImGui::InputScalarN(label.c_str(), ImGuiDataType_Double, values.data(),
                                            static_cast<int>(n)))
                    {
                        try
                        {
                            set_vector(f.ref, values, info.key);
                            changed = true;
                        }
                        catch (const InvalidParameter&)
                        {
                        }
                    }
                }
                else
                    ImGui::TextDisabled("%s: unset", label.c_str());
            }
        },
        f.ref);
    tooltip(info.help);
    return changed;
}

} // namespace

App::Ui::Ui(App& owner, int width, int height, bool hidden)
    : app(owner)
{
    if (!glfwInit())
        throw Error("colorsurf-view: no display (GLFW cannot start): run it on a desktop or under "
                    "xvfb-run, or use --screenshot/--script, which need none");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_VISIBLE, hidden ? GLFW_FALSE : GLFW_TRUE);
    window = glfwCreateWindow(width, height, "colorsurf-view", nullptr, nullptr);
    if (!window)
    {
        glfwTerminate();
        throw Error("colorsurf-view: no window with OpenGL 3.3 core (Debian: libgl1-mesa-dri)");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(hidden ? 0 : 1);
    glfwSetWindowUserPointer(window, this);
    glfwSetDropCallback(window, drop_callback);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    for (const pipeline::Step& step : pipeline::steps())
        panels.push_back({&step, step.defaults(), {}});
}

App::Ui::~Ui()
{
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
}

void App::Ui::set_size(int width, int height)
{
    // Window units are framebuffer pixels over the content scale (1 but on HiDPI screens).
    float sx = 1.0f, sy = 1.0f;
    glfwGetWindowContentScale(window, &sx, &sy);
    glfwSetWindowSize(window, std::max(1, static_cast<int>(width / std::max(sx, 1.0f))),
                      std::max(1, static_cast<int>(height / std::max(sy, 1.0f))));
}

bool App::frame()
{
    Ui& ui = *ui_;
    glfwPollEvents();
    if (glfwWindowShouldClose(ui.window))
        return false;
    finish_step();
    for (const std::string& path : std::exchange(ui.dropped, {}))
    {
        try
        {
            open(path);
            last_message_ = "opened " + path;
            last_failed_ = false;
        }
        catch (const std::exception& e)
        {
            last_message_ = e.what();
            last_failed_ = true;
        }
    }
    int fb_width = 0, fb_height = 0;
    glfwGetFramebufferSize(ui.window, &fb_width, &fb_height);
    if (fixed_ && (fb_width != width_ || fb_height != height_))
        ui.set_size(width_, height_); // a loaded camera's viewport
    else if (fb_width > 0 && fb_height > 0 && (fb_width != width_ || fb_height != height_))
        resize(fb_width, fb_height);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    ui.draw();
    ImGui::Render();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    draw_scene(ui.moving);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    // While moving, the frame's time sets how many points the next one draws.
    const auto now = std::chrono::steady_clock::now();
    if (ui.moving && ui.last_frame.time_since_epoch().count() != 0)
        adapt_moving_budget(std::chrono::duration<double>(now - ui.last_frame).count());
    ui.last_frame = now;
    if (!window_shot_.empty())
    {
        glReadBuffer(GL_BACK);
        const Image image = render::read_pixels(0, 0, width_, height_);
        io::write_image(image, std::exchange(window_shot_, {}));
    }
    glfwSwapBuffers(ui.window);
    return true;
}

void App::run()
{
    while (frame())
    {
    }
}

void App::Ui::attempt(const std::function<void()>& action, std::string done)
{
    try
    {
        action();
        if (!done.empty())
            app.last_message_ = std::move(done), app.last_failed_ = false;
    }
    catch (const std::exception& e)
    {
        app.last_message_ = e.what(), app.last_failed_ = true;
    }
}

void App::Ui::draw()
{
    menu();
    display_panel();
    selection_panel();
    steps_panel();
    file_dialog();
    handle_mouse();
    overlays();
}

void App::Ui::menu()
{
    if (!ImGui::BeginMainMenuBar())
        return;
    if (ImGui::BeginMenu("File"))
    {
        if (ImGui::MenuItem("Open..."))
        {
            if (path_text.empty())
                path_text = std::filesystem::current_path().string();
            open_dialog = true;
        }
        if (ImGui::MenuItem("Quit"))
            glfwSetWindowShouldClose(window, GLFW_TRUE);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Edit"))
    {
        const std::string u = "Undo " + app.session.undo_label();
        const std::string r = "Redo " + app.session.redo_label();
        if (ImGui::MenuItem(u.c_str(), "Ctrl+Z", false, app.session.can_undo()))
            app.session.undo();
        if (ImGui::MenuItem(r.c_str(), "Ctrl+Y", false, app.session.can_redo()))
            app.session.redo();
        ImGui::Separator();
        if (ImGui::MenuItem("Delete selected", "Del", false, app.session.selected() > 0))
            app.session.delete_selected(false);
        if (ImGui::MenuItem("Keep selected", "K", false, app.session.selected() > 0))
            app.session.delete_selected(true);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View"))
    {
        if (ImGui::MenuItem("Front"))
            app.set_view(ViewPreset::Front);
        if (ImGui::MenuItem("Top"))
            app.set_view(ViewPreset::Top);
        if (ImGui::MenuItem("Iso"))
            app.set_view(ViewPreset::Iso);
        if (ImGui::MenuItem("Default (the scanner's when known)", "R"))
            app.set_default_view();
        bool ortho = app.orbit_.orthographic;
        if (ImGui::MenuItem("Orthographic", nullptr, &ortho))
            app.set_orthographic(ortho);
        ImGui::EndMenu();
    }
    const pipeline::JobState& s = app.session.state();
    ImGui::Text("  %s | %zu points, %zu faces, %zu lines, %zu selected | %.0f fps",
                app.session.path().filename().string().c_str(), s.cloud.size(), s.face_count(),
                s.cloud.line_count(), app.session.selected(), ImGui::GetIO().Framerate);
    ImGui::EndMainMenuBar();
}

void App::Ui::file_dialog()
{
    if (std::exchange(open_dialog, false))
        ImGui::OpenPopup("open");
    if (ImGui::BeginPopupModal("open", nullptr, ImGuiWindowFlags_AlwaysAutoResize))
    {
        namespace fs = std::filesystem;
        ImGui::SetNextItemWidth(500);
        ImGui::InputText("path", &path_text);
        std::error_code ec;
        fs::path dir = fs::is_directory(path_text, ec) ? fs::path(path_text)
                                                       : fs::path(path_text).parent_path();
        if (ImGui::BeginListBox("##files", ImVec2(500, 300)))
        {
            if (ImGui::Selectable(".."))
                path_text = dir.parent_path().string();
            std::vector<fs::directory_entry> entries;
            for (const auto& e : fs::directory_iterator(dir, ec))
                entries.push_back(e);
            std::sort(entries.begin(), entries.end());
            for (const auto& e : entries)
            {
                const std::string name =
                    e.path().filename().string() + (e.is_directory(ec) ? "/" : "");
                if (ImGui::Selectable(name.c_str()))
                    path_text = e.path().string();
            }
            ImGui::EndListBox();
        }
        if (ImGui::Button("Open") && !fs::is_directory(path_text, ec))
        {
            attempt([&] { app.open(path_text); }, "opened " + path_text);
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel"))
            ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
}

void App::Ui::display_panel()
{
    ImGui::SetNextWindowPos(ImVec2(10, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowCollapsed(true, ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Display"))
    {
        ImGui::End();
        return;
    }
    render::DrawSettings& s = app.settings;
    ImGui::Checkbox("points", &s.points);
    ImGui::SameLine();
    ImGui::Checkbox("mesh", &s.mesh);
    ImGui::SameLine();
    ImGui::Checkbox("wireframe", &s.wireframe);
    ImGui::Checkbox("scan lines", &s.lines);
    ImGui::SameLine();
    ImGui::Checkbox("axes", &s.axes);
    ImGui::SameLine();
    ImGui::Checkbox("color boundaries", &app.show_boundaries);
    bool smooth = s.shading == render::Shading::Smooth;
    if (ImGui::Checkbox("smooth shading", &smooth))
        s.shading = smooth ? render::Shading::Smooth : render::Shading::Flat;
    ImGui::SameLine();
    ImGui::Checkbox("round points", &s.round_points);
    ImGui::SliderFloat("point size", &s.point_size, 1.0f, 16.0f, "%.0f px");
    float bg[3] = {s.background.r / 255.0f, s.background.g / 255.0f, s.background.b / 255.0f};
    if (ImGui::ColorEdit3("background", bg))
        s.background =
            Rgb8{static_cast<std::uint8_t>(bg[0] * 255), static_cast<std::uint8_t>(bg[1] * 255),
                 static_cast<std::uint8_t>(bg[2] * 255)};
    ImGui::Checkbox("before the last edit", &app.show_before);
    tooltip("Shows the geometry as it was before the last edit or step (before/after)");
    ImGui::Separator();
    ImGui::InputText("file", &export_text);
    if (ImGui::Button("Export"))
        attempt([&] { app.export_to(export_text); }, "exported " + export_text);
    ImGui::SameLine();
    if (ImGui::Button("Screenshot"))
        attempt([&] { app.screenshot(export_text); }, "wrote " + export_text);
    tooltip("Any format colorsurf writes (export), .png/.jpg/.bmp (screenshot)");
    ImGui::InputText("camera", &camera_text);
    if (ImGui::Button("Save camera"))
        attempt([&] { app.save_camera(camera_text); }, "saved " + camera_text);
    ImGui::SameLine();
    if (ImGui::Button("Load camera"))
        attempt([&] { app.load_camera(camera_text); });
    ImGui::End();
}

void App::Ui::selection_panel()
{
    ImGui::SetNextWindowPos(ImVec2(10, 60), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Selection"))
    {
        ImGui::End();
        return;
    }
    int t = static_cast<int>(tool);
    ImGui::RadioButton("orbit", &t, int(Tool::Orbit));
    ImGui::SameLine();
    ImGui::RadioButton("rectangle", &t, int(Tool::Rectangle));
    ImGui::SameLine();
    ImGui::RadioButton("polygon", &t, int(Tool::Polygon));
    ImGui::SameLine();
    ImGui::RadioButton("lasso", &t, int(Tool::Lasso));
    ImGui::SameLine();
    ImGui::RadioButton("line", &t, int(Tool::PickLine));
    if (t != int(tool))
        outline.clear(), dragging = false;
    tool = static_cast<Tool>(t);
    int c = static_cast<int>(combine);
    ImGui::RadioButton("replace", &c, int(Combine::Replace));
    ImGui::SameLine();
    ImGui::RadioButton("add (shift)", &c, int(Combine::Add));
    ImGui::SameLine();
    ImGui::RadioButton("remove (ctrl)", &c, int(Combine::Remove));
    combine = static_cast<Combine>(c);
    ImGui::Checkbox("visible only", &app.visible_only);
    tooltip("Select only the points not hidden behind the surface (depth test)");
    ImGui::Text("%zu of %zu points selected", app.session.selected(),
                app.session.state().cloud.size());
    if (ImGui::Button("delete"))
        app.session.delete_selected(false);
    ImGui::SameLine();
    if (ImGui::Button("keep"))
        app.session.delete_selected(true);
    ImGui::SameLine();
    if (ImGui::Button("none"))
        app.session.select_none();
    ImGui::SameLine();
    if (ImGui::Button("all"))
        app.session.select_all();
    ImGui::SameLine();
    if (ImGui::Button("invert"))
        app.session.invert_selection();
    if (ImGui::Button("broken lines"))
        app.session.select_broken_lines(combine);
    tooltip("Every scan line with fewer than 5 points");
    static double box[6] = {0, 0, 0, 0, 0, 0};
    ImGui::InputScalarN("box min", ImGuiDataType_Double, box, 3);
    ImGui::InputScalarN("box max", ImGuiDataType_Double, box + 3, 3);
    if (ImGui::Button("scene box"))
    {
        const BBox b = app.scene_box();
        for (int k = 0; k < 3; ++k)
            box[k] = b.min[k], box[k + 3] = b.max[k];
    }
    ImGui::SameLine();
    if (ImGui::Button("select in box"))
    {
        BBox b;
        b.add(Vec3d(box[0], box[1], box[2]));
        b.add(Vec3d(box[3], box[4], box[5]));
        app.session.select_box(b, combine);
    }
    tooltip("A partition of space: every point inside the box");
    ImGui::InputText("polygon file", &polygon_text);
    if (ImGui::Button("Save polygon and camera"))
        attempt(
            [&]
            { app.save_polygon(polygon_text, camera_text.empty() ? "camera.json" : camera_text); });
    tooltip("The last polygon (and the view, to the camera file of the Display panel): the "
            "status line shows the colorsurf delete command that removes the same points");
    ImGui::End();
}

void App::Ui::steps_panel()
{
    ImGui::SetNextWindowPos(ImVec2(app.width_ - 380.0f, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(370, 500), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Steps"))
    {
        ImGui::End();
        return;
    }
    const StepStatus status = app.step_status();
    if (status.running)
    {
        const float share = status.total ? float(status.done) / float(status.total) : 0.0f;
        ImGui::Text("%s: %s", status.name.c_str(), status.stage.c_str());
        ImGui::ProgressBar(share);
        if (ImGui::Button("Cancel"))
            app.cancel_step();
    }
    if (!app.last_message_.empty())
    {
        if (app.last_failed_)
            ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", app.last_message_.c_str());
        else
            ImGui::TextWrapped("%s", app.last_message_.c_str());
    }
    ImGui::Separator();
    for (StepPanel& panel : panels)
    {
        const pipeline::Step& step = *panel.step;
        const std::string title(step.title);
        if (!ImGui::CollapsingHeader(title.c_str()))
            continue;
        ImGui::PushID(title.c_str());
        ImGui::TextWrapped("%.*s", static_cast<int>(step.summary.size()), step.summary.data());
        std::vector<ParamField> fields = panel.params.fields();
        for (const ParamField& f : fields)
        {
            if (!condition_holds(fields, f))
                continue; // shown only while it applies
            if (field_widget(f))
                panel.edited.insert(std::string(f.info.key));
        }
        const bool can = !status.running && !app.session.state().cloud.empty() &&
                         (!step.needs_mesh || app.session.state().has_mesh());
        ImGui::BeginDisabled(!can);
        const bool run = ImGui::Button("Run");
        ImGui::SameLine();
        const bool preview = ImGui::Button("Preview");
        tooltip("Marks what the step would remove, changing nothing");
        if (run || preview)
        {
            // The CLI's rules for what the user set: a target given replaces the default ones.
            pipeline::StepParams params = panel.params;
            std::vector<ParamField> run_fields = params.fields();
            const auto edited = [&](const ParamInfo& info)
            { return panel.edited.count(std::string(info.key)) > 0; };
            drop_default_targets(run_fields, edited);
            try
            {
                apply_conditions(run_fields, edited,
                                 [&](const ParamInfo& info)
                                 { return pipeline::pipeline_name(step.key, info); });
                if (preview)
                    app.preview_step(step, params);
                else
                    app.start_step(step, params);
            }
            catch (const std::exception& e)
            {
                app.last_message_ = e.what(), app.last_failed_ = true;
            }
        }
        ImGui::EndDisabled();
        ImGui::SameLine();
        if (ImGui::Button("Defaults"))
            panel.params = step.defaults(), panel.edited.clear();
        ImGui::PopID();
    }
    ImGui::End();
}

void App::Ui::handle_mouse()
{
    ImGuiIO& io = ImGui::GetIO();
    // Mouse positions in framebuffer pixels, as the camera's viewport (HiDPI: scaled).
    const Vec2d scale(io.DisplayFramebufferScale.x, io.DisplayFramebufferScale.y);
    const Vec2d mouse(io.MousePos.x * scale.x(), io.MousePos.y * scale.y());
    const Combine how = io.KeyShift
                            ? Combine::Add
                            : (io.KeyCtrl && tool != Tool::Orbit ? Combine::Remove : combine);
    if (!io.WantCaptureKeyboard)
    {
        if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z))
            io.KeyShift ? app.session.redo() : app.session.undo();
        if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Y))
            app.session.redo();
        if (ImGui::IsKeyPressed(GLFW_KEY_DELETE))
            app.session.delete_selected(false);
        if (ImGui::IsKeyPressed(GLFW_KEY_K))
            app.session.delete_selected(true);
        if (ImGui::IsKeyPressed(GLFW_KEY_R))
            app.set_default_view();
        if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE))
            outline.clear();
        if (tool == Tool::Polygon && ImGui::IsKeyPressed(GLFW_KEY_ENTER) && outline.size() >= 3)
            app.select_polygon(outline, how), outline.clear();
    }
    moving = turning; // a scripted turn moves without the mouse
    if (io.WantCaptureMouse)
        return;
    if (io.MouseWheel != 0.0f)
        app.zoom_by(std::pow(1.15, io.MouseWheel));
    const Vec2d delta(io.MouseDelta.x * scale.x(), io.MouseDelta.y * scale.y());
    // Right or middle drag pans with every tool.
    if ((ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
         ImGui::IsMouseDragging(ImGuiMouseButton_Middle)) &&
        delta.squaredNorm() > 0)
    {
        app.pan_by(delta.x(), delta.y());
        moving = true;
    }
    switch (tool)
    {
    case Tool::Orbit:
        if (ImGui::IsMouseDown(ImGuiMouseButton_Left) && delta.squaredNorm() > 0)
        {
            app.fixed_.reset();
            render::arcball(app.orbit_, mouse - delta, mouse, app.width_, app.height_);
            moving = true;
        }
        break;
    case Tool::Rectangle:
    case Tool::Lasso:
        if (ImGui::IsMouseClicked(ImGuiMouseButton_Left))
            outline = {mouse}, dragging = true;
        else if (dragging && ImGui::IsMouseDown(ImGuiMouseButton_Left))
        {
            if (tool == Tool::Rectangle)
                outline.resize(1), outline.push_back(mouse);
            else if ((mouse - outline.back()).norm() > 2.0)
                outline.push_back(mouse);
        }
        else if (dragging && ImGui::IsMouseReleased(ImGuiMouseButton_Left))
        {
            dragging = false;
            if (tool == Tool::Rectangle && outline.size() == 2)
                app.select_rectangle(outline[0], outline[1], how);
            else if (tool == Tool::Lasso && outline.size() >= 3)
                app.select_polygon(outline, how);
            outline.clear();
        }
        break;
    case Tool::Polygon:
        if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && outline.size() >= 3)
            app.select_polygon(outline, how), outline.clear();
        else if (ImGui::IsMouseClicked(ImGuiMouseButton_Left))
            outline.push_back(mouse);
        break;
    case Tool::PickLine:
        if (ImGui::IsMouseClicked(ImGuiMouseButton_Left))
            app.pick_line(mouse, how);
        break;
    }
}

void App::Ui::overlays()
{
    ImDrawList* draw = ImGui::GetForegroundDrawList();
    // Framebuffer pixels to ImGui's window units.
    const ImVec2 scale = ImGui::GetIO().DisplayFramebufferScale;
    const auto at = [&](double x, double y)
    { return ImVec2(float(x) / scale.x, float(y) / scale.y); };
    const ImU32 color = rgba(app.settings.marks[0]);
    if (tool == Tool::Rectangle && outline.size() == 2)
        draw->AddRect(at(outline[0].x(), outline[0].y()), at(outline[1].x(), outline[1].y()), color,
                      0, 0, 1.5f);
    else if (outline.size() >= 2)
    {
        std::vector<ImVec2> pts;
        for (const Vec2d& p : outline)
            pts.push_back(at(p.x(), p.y()));
        if (tool == Tool::Polygon)
            pts.push_back(ImGui::GetIO().MousePos);
        draw->AddPolyline(pts.data(), static_cast<int>(pts.size()), color, ImDrawFlags_Closed,
                          1.5f);
    }
    if (app.settings.axes && show_axes_labels)
    {
        const Camera cam = app.camera();
        const ImU32 text =
            app.settings.background.r + app.settings.background.g + app.settings.background.b > 384
                ? IM_COL32(20, 20, 20, 255)
                : IM_COL32(230, 230, 230, 255);
        for (const render::AxisTick& t : render::axis_ticks(app.scene_box()))
        {
            const Vec3d w = cam.project(t.position);
            if (!std::isfinite(w.z()) || w.z() < 0 || w.z() > 1)
                continue;
            const std::string label = fmt::format("{}{:g}", "xyz"[t.axis], t.value);
            draw->AddText(at(w.x() + 3, app.height_ - w.y() + 2), text, label.c_str());
        }
    }
}

} // namespace colorsurf::viewer
