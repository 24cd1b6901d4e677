// SPDX-License-Identifier: MIT
// A scan or mesh on the GPU (thesis 5.2.5: vertex buffers, uploaded once, updated in place
// after an edit): positions, true colors, normals, per-point marks, faces, scan lines.
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/core/types.h"
#include "colorsurf/render/gl.h"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace colorsurf::render
{

/// The bits of the per-point marks a Scene draws in their own colors (DrawSettings::marks).
namespace mark
{
inline constexpr std::uint8_t selected = 1;       ///< the viewer's selection
inline constexpr std::uint8_t color_boundary = 2; ///< on a color boundary (vertex_flag)
inline constexpr std::uint8_t preview = 4;        ///< what a step would remove (spikes)
} // namespace mark

/// What a Scene draws, as the job holds it: positions relative to `origin`, and optional
/// colors, normals (one per point, or empty), faces, scan lines (line_offsets as ScanCloud
/// has them, line_break one per point or empty).
struct SceneData
{
    std::span<const Vec3f> positions;
    std::span<const Rgb8> colors;
    std::span<const Vec3f> normals;
    std::span<const Face> faces;
    std::span<const std::uint32_t> line_offsets;
    std::span<const std::uint8_t> line_break;
    Vec3d origin = Vec3d::Zero();
};

/// A cloud's points (and `faces` over them) as SceneData: views, valid while the cloud lives.
SceneData scene_data(const ScanCloud& cloud, std::span<const Face> faces = {});
/// A mesh's vertices and faces as SceneData.
SceneData scene_data(const TriMesh& mesh);

/// The most points a Scene keeps for drawing while the camera moves (DrawSettings::moving):
/// the first N of a spread-out order of the points, N as the frame time allows.
inline constexpr std::size_t kMovingPoints = 4'000'000;

/// GPU buffers of one SceneData. Needs a current OpenGL 3.3 context; its objects belong to it.
class Scene
{
public:
    Scene();
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    /// What set() prepares besides the points and faces: a single picture needs neither.
    struct Parts
    {
        bool lines = true;  ///< the scan lines' strips and breaks (DrawSettings::lines)
        bool moving = true; ///< the sample drawn while moving (DrawSettings::moving)
    };
    /// Uploads everything (the buffers are reused, grown when needed).
    /// \throws InvalidInput when a channel's size is not the point count, a face names a point
    /// that does not exist, or the line offsets do not cover the points.
    void set(const SceneData& data, Parts parts);
    void set(const SceneData& data) { set(data, Parts{}); }
    /// Replaces the colors in place (empty: the default gray).
    void set_colors(std::span<const Rgb8> colors);
    /// Replaces the per-point mark bits in place (empty: none).
    void set_marks(std::span<const std::uint8_t> marks);

    std::size_t point_count() const { return points_; }
    std::size_t face_count() const { return faces_; }
    bool has_colors() const { return has_colors_; }
    bool has_normals() const { return has_normals_; }
    bool has_lines() const { return line_indices_ > 0; }
    const Vec3d& origin() const { return origin_; }
    /// The world box of the points.
    const BBox& box() const { return box_; }

    // For the Renderer.
    GLuint vertex_array() const { return vao_; }
    GLuint face_buffer() const { return buffers_[kFaces]; }
    GLuint line_buffer() const { return buffers_[kLines]; }
    std::size_t line_index_count() const { return line_indices_; }
    GLuint break_buffer() const { return buffers_[kBreaks]; }
    std::size_t break_count() const { return breaks_; }
    /// The points in a spread-out order (every prefix an even sample of the scene), positions
    /// and colors of their own so that a prefix is drawn from contiguous memory.
    GLuint moving_vertex_array() const { return moving_vao_; }
    std::size_t moving_count() const { return order_.size(); }

private:
    enum Buffer
    {
        kPositions,
        kColors,
        kNormals,
        kMarks,
        kFaces,
        kLines,
        kBreaks,
        kMovingPositions,
        kMovingColors,
        kBufferCount
    };

    GLuint vao_ = 0;
    GLuint buffers_[kBufferCount] = {};
    std::size_t points_ = 0;
    std::size_t faces_ = 0;
    std::size_t line_indices_ = 0;
    std::size_t breaks_ = 0;
    GLuint moving_vao_ = 0;
    std::vector<std::uint32_t> order_; // the moving sample's points, in their order
    bool has_colors_ = false;
    bool has_normals_ = false;
    bool has_marks_ = false;
    Vec3d origin_ = Vec3d::Zero();
    BBox box_;
};

} // namespace colorsurf::render
