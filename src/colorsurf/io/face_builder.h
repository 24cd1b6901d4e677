// SPDX-License-Identifier: MIT
// Shared pieces of the mesh readers and writers: checked, fanned polygons and the count of
// degenerate faces; the vertex channels of files made of several meshes; a face's color for the
// formats that color faces (STL, IGES, DXF).
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/io/options.h"

#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace colorsurf::io
{

/// The color of face `f` in formats that color faces: the rounded mean of its corners' colors.
inline Rgb8 face_color(std::span<const Rgb8> colors, const Face& f)
{
    unsigned sum[3] = {0, 0, 0};
    for (const std::uint32_t v : f)
    {
        sum[0] += colors[v].r;
        sum[1] += colors[v].g;
        sum[2] += colors[v].b;
    }
    return {std::uint8_t((sum[0] + 1) / 3), std::uint8_t((sum[1] + 1) / 3),
            std::uint8_t((sum[2] + 1) / 3)};
}

/// Turns the polygons of a mesh file into triangles (SPEC §1): indices are checked against the
/// vertex records read so far, polygons are fanned from their first corner, and faces that repeat
/// a vertex are kept but counted (finish() warns once, naming the first). A bad record throws
/// ParseError, or with ReadOptions::lenient is skipped and counted in Diagnostics::skipped.
///
/// Lenient readers may skip a vertex record too. The builder then keeps the file's numbering, so a
/// face that uses a skipped vertex is skipped in turn instead of silently pointing at its
/// neighbour.
class FaceBuilder
{
public:
    FaceBuilder(std::vector<Face>& faces, const std::filesystem::path& source,
                const ReadOptions& options, Diagnostics* diagnostics)
        : faces_(faces)
        , source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
    {
    }

    /// Records the next vertex record of the file: stored as the next point, or skipped.
    void add_vertex(bool kept)
    {
        if (!kept && remap_.empty())
            for (std::uint32_t i = 0; i < file_vertices_; ++i)
                remap_.push_back(i); // numbering diverges from here on
        if (!kept || !remap_.empty())
            remap_.push_back(kept ? stored_ : kSkipped);
        ++file_vertices_;
        stored_ += kept ? 1 : 0;
    }
    std::uint32_t file_vertex_count() const { return file_vertices_; }

    /// A bad record: throws ParseError(source, line, message) or, lenient, counts it as skipped.
    void reject(std::size_t line, const std::string& message) const
    {
        if (!options_.lenient)
            throw ParseError(source_, line, message);
        if (diagnostics_)
            diagnostics_->skip(ParseError(source_, line, message).what());
    }

    /// Adds a polygon given as 0-based file vertex numbers; `where` names the record ("face 12")
    /// for messages and `line` is 0 in binary files. Returns false when the polygon was rejected.
    bool add_polygon(std::span<const std::int64_t> corners, std::size_t line,
                     std::string_view where)
    {
        if (corners.size() < 3)
        {
            reject(line, std::string(where) + ": expected at least 3 vertices, got " +
                             std::to_string(corners.size()));
            return false;
        }
        for (std::int64_t c : corners)
            if (c < 0 || c >= static_cast<std::int64_t>(file_vertices_))
            {
                reject(line, std::string(where) + ": vertex index " + std::to_string(c) +
                                 " is out of range (" + std::to_string(file_vertices_) +
                                 " vertices)");
                return false;
            }
            else if (!remap_.empty() && remap_[static_cast<std::size_t>(c)] == kSkipped)
            {
                reject(line, std::string(where) + ": uses vertex " + std::to_string(c) +
                                 ", which was skipped");
                return false;
            }
        const std::uint32_t v0 = point_of(corners[0]);
        for (std::size_t k = 1; k + 1 < corners.size(); ++k)
            add_triangle({v0, point_of(corners[k]), point_of(corners[k + 1])}, line, where);
        return true;
    }

    /// The stored point of a file vertex number that add_polygon() accepted.
    std::uint32_t point_of(std::int64_t file_vertex) const
    {
        const auto i = static_cast<std::uint32_t>(file_vertex);
        return remap_.empty() ? i : remap_[i];
    }

    /// Adds a triangle of stored point indices the caller has already checked. `where` and, when
    /// given, `index` name it ("triangle 12") should it be the first degenerate one.
    void add_triangle(const Face& f, std::size_t line, std::string_view where,
                      std::size_t index = kNoIndex)
    {
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
        {
            if (degenerate_ == 0)
            {
                std::string name(where);
                if (index != kNoIndex)
                    name += " " + std::to_string(index);
                first_degenerate_ = ParseError(source_, line, name).what();
            }
            ++degenerate_;
        }
        faces_.push_back(f);
    }

    /// Warns once about the faces that repeat a vertex (kept: they are valid indices, and
    /// dropping them would change the mesh's topology behind the user's back).
    void finish() const
    {
        if (degenerate_ > 0)
            warn(diagnostics_, std::to_string(degenerate_) +
                                   " degenerate face(s) with a repeated vertex kept; first: " +
                                   first_degenerate_);
    }
    std::size_t degenerate_count() const { return degenerate_; }

    static constexpr std::size_t kNoIndex = std::numeric_limits<std::size_t>::max();

private:
    static constexpr std::uint32_t kSkipped = std::numeric_limits<std::uint32_t>::max();

    std::vector<Face>& faces_;
    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    std::vector<std::uint32_t> remap_; ///< file vertex -> stored point; empty while identical
    std::uint32_t file_vertices_ = 0;
    std::uint32_t stored_ = 0;
    std::size_t degenerate_ = 0;
    std::string first_degenerate_;
};

/// The vertex colors and normals of a file made of several meshes (glTF primitives, VRML
/// shapes), some with them and some without: from the first colored mesh on, every vertex has
/// a color (white where its mesh has none, the vertices before it too); normals are kept only
/// when every mesh has them.
class MeshChannels
{
public:
    /// Before the vertices of a mesh, with `vertices` stored so far.
    void begin_mesh(bool colored, bool with_normals, std::size_t vertices)
    {
        if (colored && !any_color_)
        {
            any_color_ = true;
            colors_.assign(vertices, kWhite);
        }
        all_normals_ = all_normals_ && with_normals;
    }
    /// Whether add_color() must be called for every vertex stored from now on.
    bool any_color() const { return any_color_; }
    void add_color(Rgb8 c) { colors_.push_back(c); }
    void add_normal(const Vec3f& n) { normals_.push_back(n); }
    /// Moves the channels that every vertex has into the cloud.
    void finish(ScanCloud& points)
    {
        if (any_color_)
            points.colors = std::move(colors_);
        if (all_normals_ && !normals_.empty())
            points.normals = std::move(normals_);
    }

    static constexpr Rgb8 kWhite{255, 255, 255};

private:
    std::vector<Rgb8> colors_;
    std::vector<Vec3f> normals_;
    bool any_color_ = false;
    bool all_normals_ = true;
};

} // namespace colorsurf::io
