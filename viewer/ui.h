// SPDX-License-Identifier: MIT
// The window of colorsurf-view (GLFW + Dear ImGui): internal to the viewer, shared by app.cpp
// (which makes it) and ui.cpp (which draws it).
#pragma once

#include "app.h"

#include <chrono>
#include <functional>
#include <set>
#include <string>
#include <vector>

struct GLFWwindow;

namespace colorsurf::viewer
{

/// One registered step's panel: its parameters as the user left them.
struct StepPanel
{
    const pipeline::Step* step = nullptr;
    pipeline::StepParams params;
    std::set<std::string> edited; ///< the fields the user changed (the CLI's "given" flags)
};

struct App::Ui
{
    /// Opens the window (hidden when asked) with an OpenGL 3.3 core context, current.
    /// \throws Error when GLFW finds no display or no OpenGL 3.3.
    Ui(App& app, int width, int height, bool hidden);
    ~Ui();
    Ui(const Ui&) = delete;
    Ui& operator=(const Ui&) = delete;

    /// Draws the UI over the frame drawn; handles the mouse where the UI does not.
    void draw();
    /// Sets the window's framebuffer to width x height pixels (a script's `size`, a camera's
    /// viewport).
    void set_size(int width, int height);

    App& app;
    GLFWwindow* window = nullptr;
    Tool tool = Tool::Orbit;
    Combine combine = Combine::Replace;
    std::vector<Vec2d> outline; // the polygon, lasso or rectangle being drawn
    bool dragging = false;
    bool moving = false;  // the camera moves: draw fewer points
    bool turning = false; // a scripted turn (App::turn)
    std::chrono::steady_clock::time_point last_frame{};
    Vec2d last_mouse = Vec2d::Zero();
    int drag_button = -1;
    std::vector<StepPanel> panels;
    std::string path_text;   // the file dialog's path
    std::string export_text; // the export and screenshot paths
    std::string camera_text = "camera.json";
    std::string polygon_text = "polygon.txt";
    std::vector<std::string> dropped; // files dropped on the window
    bool show_axes_labels = true;
    bool open_dialog = false;

private:
    /// Runs a user's action; its error, or `done` when it worked, goes to the status line.
    void attempt(const std::function<void()>& action, std::string done = {});
    void handle_mouse();
    void menu();
    void display_panel();
    void selection_panel();
    void steps_panel();
    void file_dialog();
    void overlays();
};

} // namespace colorsurf::viewer
