// SPDX-License-Identifier: MIT
#include "colorsurf/render/scene.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

namespace colorsurf::render
{

namespace
{

// The attribute locations the shaders of renderer.cpp declare.
constexpr GLuint kPositionAttribute = 0;
constexpr GLuint kColorAttribute = 1;
constexpr GLuint kNormalAttribute = 2;
constexpr GLuint kMarkAttribute = 3;

// The index that ends a line strip (glPrimitiveRestartIndex in the renderer).
constexpr std::uint32_t kRestart = std::numeric_limits<std::uint32_t>::max();

template <class T>
void upload(GLenum target, GLuint buffer, std::span<const T> values)
{
    glBindBuffer(target, buffer);
    glBufferData(target, static_cast<GLsizeiptr>(values.size_bytes()), values.data(),
                 GL_STATIC_DRAW);
}

void check(const SceneData& d)
{
    const std::size_t n = d.positions.size();
    if (n >= kRestart)
        throw InvalidInput("a scene of " + std::to_string(n) +
                           " points is more than 32-bit "
                           "indices draw");
    const auto sized = [n](std::size_t size, const char* what)
    {
        if (size != 0 && size != n)
            throw InvalidInput(std::string("a scene's ") + what + " (" + std::to_string(size) +
                               ") are not one per point (" + std::to_string(n) + ")");
    };
    sized(d.colors.size(), "colors");
    sized(d.normals.size(), "normals");
    sized(d.line_break.size(), "line breaks");
    for (const Face& f : d.faces)
        if (f[0] >= n || f[1] >= n || f[2] >= n)
            throw InvalidInput("a scene's face names a point beyond its " + std::to_string(n));
    if (!d.line_offsets.empty() && (d.line_offsets.front() != 0 || d.line_offsets.back() != n))
        throw InvalidInput("a scene's scan lines do not cover its points");
}

// The scan lines as line strips: each line's points in order, cut at every line break.
std::vector<std::uint32_t> line_strips(const SceneData& d)
{
    std::vector<std::uint32_t> out;
    if (d.line_offsets.size() < 3) // one line or none: an unorganized cloud has no lines to draw
        return out;
    out.reserve(d.positions.size() + 2 * (d.line_offsets.size() - 1));
    for (std::size_t k = 0; k + 1 < d.line_offsets.size(); ++k)
    {
        const std::uint32_t begin = d.line_offsets[k];
        const std::uint32_t end = d.line_offsets[k + 1];
        if (begin >= end)
            continue;
        for (std::uint32_t i = begin; i < end; ++i)
        {
            if (i > begin && !d.line_break.empty() && d.line_break[i])
                out.push_back(kRestart);
            out.push_back(i);
        }
        out.push_back(kRestart);
    }
    return out;
}

} // namespace

SceneData scene_data(const ScanCloud& cloud, std::span<const Face> faces)
{
    return {cloud.positions,    cloud.colors,     cloud.normals, faces,
            cloud.line_offsets, cloud.line_break, cloud.origin};
}

SceneData scene_data(const TriMesh& mesh)
{
    return {mesh.positions, mesh.colors, mesh.normals, mesh.faces, {}, {}, mesh.origin};
}

Scene::Scene()
{
    glGenVertexArrays(1, &vao_);
    glGenVertexArrays(1, &moving_vao_);
    glGenBuffers(kBufferCount, buffers_);
    glBindVertexArray(moving_vao_);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[kMovingPositions]);
    glVertexAttribPointer(kPositionAttribute, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[kMovingColors]);
    glVertexAttribPointer(kColorAttribute, 3, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
    glEnableVertexAttribArray(kPositionAttribute);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[kPositions]);
    glVertexAttribPointer(kPositionAttribute, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[kColors]);
    glVertexAttribPointer(kColorAttribute, 3, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[kNormals]);
    glVertexAttribPointer(kNormalAttribute, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, buffers_[kMarks]);
    glVertexAttribIPointer(kMarkAttribute, 1, GL_UNSIGNED_BYTE, 0, nullptr);
    glEnableVertexAttribArray(kPositionAttribute);
    glBindVertexArray(0);
}

Scene::~Scene()
{
    glDeleteBuffers(kBufferCount, buffers_);
    glDeleteVertexArrays(1, &vao_);
    glDeleteVertexArrays(1, &moving_vao_);
}

void Scene::set(const SceneData& d, Parts parts)
{
    check(d);
    points_ = d.positions.size();
    faces_ = d.faces.size();
    origin_ = d.origin;
    box_ = BBox{};
    for (const Vec3f& p : d.positions)
        box_.add(d.origin + p.cast<double>());

    glBindVertexArray(vao_);
    upload(GL_ARRAY_BUFFER, buffers_[kPositions], d.positions);
    has_normals_ = !d.normals.empty();
    if (has_normals_)
    {
        upload(GL_ARRAY_BUFFER, buffers_[kNormals], d.normals);
        glEnableVertexAttribArray(kNormalAttribute);
    }
    else
        glDisableVertexAttribArray(kNormalAttribute);
    // Faces, lines, breaks and the moving subset are index buffers drawn with glDrawElements.
    upload(GL_ELEMENT_ARRAY_BUFFER, buffers_[kFaces], d.faces);
    const std::vector<std::uint32_t> strips =
        parts.lines ? line_strips(d) : std::vector<std::uint32_t>{};
    line_indices_ = strips.size();
    upload(GL_ELEMENT_ARRAY_BUFFER, buffers_[kLines], std::span<const std::uint32_t>(strips));
    std::vector<std::uint32_t> breaks;
    for (std::size_t i = 0; parts.lines && i < d.line_break.size(); ++i)
        if (d.line_break[i])
            breaks.push_back(static_cast<std::uint32_t>(i));
    breaks_ = breaks.size();
    upload(GL_ELEMENT_ARRAY_BUFFER, buffers_[kBreaks], std::span<const std::uint32_t>(breaks));
    // Points in an order whose every prefix is spread over the whole scan: i * step mod n with
    // step near n / golden ratio and coprime to n, so the first N drawn while moving are a thin
    // but even sample (any N).
    order_.clear();
    if (parts.moving && points_ > 1)
    {
        std::uint64_t step = static_cast<std::uint64_t>(double(points_) * 0.6180339887498949);
        while (std::gcd(step, static_cast<std::uint64_t>(points_)) != 1)
            ++step;
        order_.resize(std::min(points_, kMovingPoints));
        std::uint64_t at = 0;
        for (std::uint32_t& v : order_)
        {
            v = static_cast<std::uint32_t>(at);
            at = (at + step) % points_;
        }
    }
    std::vector<Vec3f> sample(order_.size());
    for (std::size_t k = 0; k < order_.size(); ++k)
        sample[k] = d.positions[order_[k]];
    glBindVertexArray(moving_vao_);
    upload(GL_ARRAY_BUFFER, buffers_[kMovingPositions], std::span<const Vec3f>(sample));
    glBindVertexArray(0);
    set_colors(d.colors);
    set_marks({});
}

void Scene::set_colors(std::span<const Rgb8> colors)
{
    if (!colors.empty() && colors.size() != points_)
        throw InvalidInput("Scene::set_colors: " + std::to_string(colors.size()) + " colors for " +
                           std::to_string(points_) + " points");
    has_colors_ = !colors.empty();
    std::vector<Rgb8> sample;
    if (has_colors_)
    {
        sample.resize(order_.size());
        for (std::size_t k = 0; k < order_.size(); ++k)
            sample[k] = colors[order_[k]];
    }
    const GLuint arrays[2] = {vao_, moving_vao_};
    const GLuint buffers[2] = {buffers_[kColors], buffers_[kMovingColors]};
    for (int a = 0; a < 2; ++a)
    {
        glBindVertexArray(arrays[a]);
        if (has_colors_)
        {
            upload(GL_ARRAY_BUFFER, buffers[a], a == 0 ? colors : std::span<const Rgb8>(sample));
            glEnableVertexAttribArray(kColorAttribute);
        }
        else
            glDisableVertexAttribArray(kColorAttribute);
    }
    glBindVertexArray(0);
}

void Scene::set_marks(std::span<const std::uint8_t> marks)
{
    if (!marks.empty() && marks.size() != points_)
        throw InvalidInput("Scene::set_marks: " + std::to_string(marks.size()) + " marks for " +
                           std::to_string(points_) + " points");
    glBindVertexArray(vao_);
    if (!marks.empty())
    {
        glBindBuffer(GL_ARRAY_BUFFER, buffers_[kMarks]);
        if (has_marks_)
            glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(marks.size()),
                            marks.data());
        else
            glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(marks.size()), marks.data(),
                         GL_DYNAMIC_DRAW);
        glEnableVertexAttribArray(kMarkAttribute);
        has_marks_ = true;
    }
    else
    {
        glDisableVertexAttribArray(kMarkAttribute);
        has_marks_ = false;
    }
    glBindVertexArray(0);
}

} // namespace colorsurf::render
