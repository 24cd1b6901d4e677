// SPDX-License-Identifier: MIT
#include "colorsurf/render/renderer.h"

#include "colorsurf/core/error.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

namespace colorsurf::render
{

namespace
{

// One vertex shader for every program: the attributes of Scene, marks and an override color.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_color;
layout(location = 2) in vec3 a_normal;
layout(location = 3) in uint a_mark;
uniform mat4 u_model_view;
uniform mat4 u_projection;
uniform mat3 u_normal_matrix;
uniform vec3 u_marks[3];
uniform vec4 u_override; // alpha > 0: every vertex this color
uniform float u_point_size;
out vec3 v_eye;
out vec3 v_color;
out vec3 v_normal;
void main()
{
    vec4 eye = u_model_view * vec4(a_position, 1.0);
    v_eye = eye.xyz;
    v_normal = u_normal_matrix * a_normal;
    vec3 c = a_color;
    if ((a_mark & 1u) != 0u) c = u_marks[0];
    else if ((a_mark & 4u) != 0u) c = u_marks[2];
    else if ((a_mark & 2u) != 0u) c = u_marks[1];
    if (u_override.a > 0.0) c = u_override.rgb;
    v_color = c;
    gl_PointSize = u_point_size;
    gl_Position = u_projection * eye;
}
)";

// Faces: color material under a white headlight (thesis 5.2.4), diffuse only, so a face turned
// to the eye shows exactly its true color; two-sided, since scans are open surfaces seen from
// either side.
constexpr const char* kLitFragmentShader = R"(#version 330 core
in vec3 v_eye;
in vec3 v_color;
in vec3 v_normal;
uniform bool u_smooth;
uniform bool u_orthographic;
out vec4 o_color;
void main()
{
    vec3 n = u_smooth ? v_normal : cross(dFdx(v_eye), dFdy(v_eye));
    n = length(n) > 0.0 ? normalize(n) : vec3(0.0, 0.0, 1.0);
    vec3 to_eye = u_orthographic ? vec3(0.0, 0.0, 1.0) : normalize(-v_eye);
    float d = abs(dot(n, to_eye));
    o_color = vec4(v_color * (0.25 + 0.75 * d), 1.0);
}
)";

// Points, lines, wireframe, axes: the color as it is; points as round splats when asked.
constexpr const char* kUnlitFragmentShader = R"(#version 330 core
in vec3 v_color;
uniform bool u_round;
out vec4 o_color;
void main()
{
    if (u_round)
    {
        vec2 p = gl_PointCoord * 2.0 - 1.0;
        if (dot(p, p) > 1.0)
            discard;
    }
    o_color = vec4(v_color, 1.0);
}
)";

constexpr std::uint32_t kRestart = 0xFFFFFFFFu;

// Throws the driver's log when a shader or a program was not built (its status 0), deleting it.
template <class GetStatus, class GetLog, class Delete>
void check_built(GLuint object, GLenum status, GetStatus get_status, GetLog get_log, Delete destroy,
                 const char* what)
{
    GLint ok = 0;
    get_status(object, status, &ok);
    if (ok)
        return;
    char log[2048] = {};
    get_log(object, sizeof log, nullptr, log);
    destroy(object);
    throw Error(std::string("rendering: ") + what + ": " + log);
}

GLuint compile(GLenum type, const char* source)
{
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    check_built(shader, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog, glDeleteShader,
                "a shader does not compile (needs GLSL 3.30)");
    return shader;
}

GLuint link(const char* fragment_source)
{
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    GLuint fs = 0;
    try
    {
        fs = compile(GL_FRAGMENT_SHADER, fragment_source);
    }
    catch (...)
    {
        glDeleteShader(vs);
        throw;
    }
    const GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    check_built(program, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog, glDeleteProgram,
                "the shaders do not link");
    return program;
}

GLint at(GLuint program, const char* name)
{
    return glGetUniformLocation(program, name);
}

void set_color(GLuint program, const char* name, const Rgb8& c, float alpha)
{
    glUniform4f(at(program, name), c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, alpha);
}

// The uniforms both programs share.
void set_common(GLuint program, const Mat4d& model_view, const Mat4d& projection,
                const DrawSettings& s)
{
    glUseProgram(program);
    const Eigen::Matrix4f mv = model_view.cast<float>();
    const Eigen::Matrix4f p = projection.cast<float>();
    const Eigen::Matrix3f normal = model_view.block<3, 3>(0, 0).inverse().transpose().cast<float>();
    glUniformMatrix4fv(at(program, "u_model_view"), 1, GL_FALSE, mv.data());
    glUniformMatrix4fv(at(program, "u_projection"), 1, GL_FALSE, p.data());
    glUniformMatrix3fv(at(program, "u_normal_matrix"), 1, GL_FALSE, normal.data());
    float marks[9];
    for (int k = 0; k < 3; ++k)
    {
        marks[3 * k] = s.marks[k].r / 255.0f;
        marks[3 * k + 1] = s.marks[k].g / 255.0f;
        marks[3 * k + 2] = s.marks[k].b / 255.0f;
    }
    glUniform3fv(at(program, "u_marks"), 3, marks);
    glUniform4f(at(program, "u_override"), 0, 0, 0, 0);
    glUniform1f(at(program, "u_point_size"), s.point_size);
}

Mat4d translation(const Vec3d& t)
{
    Mat4d m = Mat4d::Identity();
    m.block<3, 1>(0, 3) = t;
    return m;
}

double round_step(double length)
{
    if (!(length > 0.0) || !std::isfinite(length))
        return 0.0;
    const double raw = length / 6.0;
    const double power = std::pow(10.0, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 5.0})
        if (m * power >= raw)
            return m * power;
    return 10.0 * power;
}

} // namespace

std::vector<AxisTick> axis_ticks(const BBox& box)
{
    std::vector<AxisTick> ticks;
    if (box.empty())
        return ticks;
    for (int axis = 0; axis < 3; ++axis)
    {
        const double lo = box.min[axis];
        const double hi = box.max[axis];
        const double step = round_step(hi - lo);
        if (step == 0.0)
            continue;
        for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
        {
            AxisTick t;
            t.axis = axis;
            t.position = box.min;
            t.position[axis] = v;
            t.value = std::abs(v) < 1e-9 * step ? 0.0 : v;
            ticks.push_back(t);
        }
    }
    return ticks;
}

Renderer::Renderer()
{
    lit_ = link(kLitFragmentShader);
    try
    {
        unlit_ = link(kUnlitFragmentShader);
    }
    catch (...)
    {
        glDeleteProgram(lit_);
        throw;
    }
    glGenVertexArrays(1, &axes_vao_);
    glGenBuffers(2, axes_buffers_);
    glBindVertexArray(axes_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, axes_buffers_[0]);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glEnableVertexAttribArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, axes_buffers_[1]);
    glVertexAttribPointer(1, 3, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
    glEnableVertexAttribArray(1);
    glBindVertexArray(0);
}

Renderer::~Renderer()
{
    glDeleteBuffers(2, axes_buffers_);
    glDeleteVertexArrays(1, &axes_vao_);
    glDeleteProgram(lit_);
    glDeleteProgram(unlit_);
}

void Renderer::draw(const Scene& scene, const Camera& camera, const DrawSettings& s)
{
    const auto& vp = camera.viewport;
    glViewport(vp[0], vp[1], vp[2], vp[3]);
    glEnable(GL_SCISSOR_TEST);
    glScissor(vp[0], vp[1], vp[2], vp[3]);
    glClearColor(s.background.r / 255.0f, s.background.g / 255.0f, s.background.b / 255.0f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_SCISSOR_TEST);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glEnable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_PRIMITIVE_RESTART);
    glPrimitiveRestartIndex(kRestart);

    // Positions are stored relative to the scene's origin; the shift goes into the model-view
    // in double, so survey coordinates keep their precision in float.
    const Mat4d model_view = camera.view * translation(scene.origin());
    const bool orthographic = camera.projection(3, 3) != 0.0;
    glBindVertexArray(scene.vertex_array());
    // The values of the attributes a scene lacks.
    glVertexAttrib3f(1, s.default_color.r / 255.0f, s.default_color.g / 255.0f,
                     s.default_color.b / 255.0f);
    glVertexAttrib3f(2, 0.0f, 0.0f, 1.0f);
    glVertexAttribI4ui(3, 0, 0, 0, 0);

    const GLsizei faces = static_cast<GLsizei>(3 * scene.face_count());
    // While moving, a mesh heavier than the budget shows as its points' sample.
    const bool sample_mesh = s.moving && scene.face_count() > s.moving_points;
    if (s.mesh && faces > 0 && !sample_mesh)
    {
        set_common(lit_, model_view, camera.projection, s);
        glUniform1i(at(lit_, "u_smooth"), s.shading == Shading::Smooth && scene.has_normals());
        glUniform1i(at(lit_, "u_orthographic"), orthographic);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, scene.face_buffer());
        // Faces a little behind, so the wireframe, lines and points on them win the depth test.
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(1.0f, 1.0f);
        glDrawElements(GL_TRIANGLES, faces, GL_UNSIGNED_INT, nullptr);
        glDisable(GL_POLYGON_OFFSET_FILL);
        if (s.wireframe)
        {
            set_common(unlit_, model_view, camera.projection, s);
            glUniform1i(at(unlit_, "u_round"), 0);
            set_color(unlit_, "u_override", s.wire_color, 1.0f);
            glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
            glDrawElements(GL_TRIANGLES, faces, GL_UNSIGNED_INT, nullptr);
            glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
        }
    }
    set_common(unlit_, model_view, camera.projection, s);
    if (s.lines && scene.has_lines())
    {
        glUniform1i(at(unlit_, "u_round"), 0);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, scene.line_buffer());
        glDrawElements(GL_LINE_STRIP, static_cast<GLsizei>(scene.line_index_count()),
                       GL_UNSIGNED_INT, nullptr);
        if (scene.break_count() > 0)
        {
            glUniform1i(at(unlit_, "u_round"), 1);
            glUniform1f(at(unlit_, "u_point_size"), s.point_size + 4.0f);
            set_color(unlit_, "u_override", s.break_color, 1.0f);
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, scene.break_buffer());
            glDrawElements(GL_POINTS, static_cast<GLsizei>(scene.break_count()), GL_UNSIGNED_INT,
                           nullptr);
            glUniform1f(at(unlit_, "u_point_size"), s.point_size);
            glUniform4f(at(unlit_, "u_override"), 0, 0, 0, 0);
        }
    }
    if ((s.points || (s.mesh && sample_mesh)) && scene.point_count() > 0)
    {
        glUniform1i(at(unlit_, "u_round"), s.round_points && s.point_size > 1.5f);
        const std::size_t sample = std::min(s.moving_points, scene.moving_count());
        if (s.moving && sample < scene.point_count())
        {
            glBindVertexArray(scene.moving_vertex_array());
            glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(sample));
        }
        else
            glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(scene.point_count()));
    }
    glBindVertexArray(0);
    if (s.axes)
        draw_axes(scene, model_view, camera.projection);
    glUseProgram(0);
}

void Renderer::draw_axes(const Scene& scene, const Mat4d& model_view, const Mat4d& projection)
{
    const BBox& box = scene.box();
    if (box.empty())
        return;
    const Vec3d o = scene.origin();
    std::vector<Vec3f> positions;
    std::vector<Rgb8> colors;
    const Rgb8 axis_colors[3] = {{200, 30, 30}, {20, 150, 20}, {30, 60, 220}};
    const auto segment = [&](const Vec3d& a, const Vec3d& b, int axis)
    {
        positions.push_back((a - o).cast<float>());
        positions.push_back((b - o).cast<float>());
        colors.push_back(axis_colors[axis]);
        colors.push_back(axis_colors[axis]);
    };
    for (int axis = 0; axis < 3; ++axis)
    {
        Vec3d end = box.min;
        end[axis] = box.max[axis];
        segment(box.min, end, axis);
    }
    const double tick = 0.015 * box.diagonal();
    for (const AxisTick& t : axis_ticks(box))
    {
        // Ticks stand off the axis along the next axis (x ticks along -y, y along -x, z along -x).
        Vec3d off = Vec3d::Zero();
        off[t.axis == 0 ? 1 : 0] = -tick;
        segment(t.position, t.position + off, t.axis);
    }
    glBindVertexArray(axes_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, axes_buffers_[0]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(positions.size() * sizeof(Vec3f)),
                 positions.data(), GL_STREAM_DRAW);
    glBindBuffer(GL_ARRAY_BUFFER, axes_buffers_[1]);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(colors.size() * sizeof(Rgb8)),
                 colors.data(), GL_STREAM_DRAW);
    glVertexAttribI4ui(3, 0, 0, 0, 0);
    glUseProgram(unlit_);
    glUniform1i(at(unlit_, "u_round"), 0);
    glUniform4f(at(unlit_, "u_override"), 0, 0, 0, 0);
    const Eigen::Matrix4f mv = model_view.cast<float>();
    const Eigen::Matrix4f p = projection.cast<float>();
    glUniformMatrix4fv(at(unlit_, "u_model_view"), 1, GL_FALSE, mv.data());
    glUniformMatrix4fv(at(unlit_, "u_projection"), 1, GL_FALSE, p.data());
    glDrawArrays(GL_LINES, 0, static_cast<GLsizei>(positions.size()));
    glBindVertexArray(0);
}

} // namespace colorsurf::render
