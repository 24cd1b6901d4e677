// SPDX-License-Identifier: MIT
// The topology of decimation (mesh/decimate.h, SPEC §10): the faces and each vertex's fan of
// faces as plain arrays, which faces and vertices are left alone (non-manifold parts), the border,
// and the two checks of a collapse: the link condition (the result stays a manifold) and the turn
// check (no face flips or turns too far). One of decimate()'s phases, namespace qem; not an API of
// its own.
#pragma once

#include "colorsurf/core/huge_pages.h"
#include "colorsurf/core/tri_mesh.h"

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace colorsurf::mesh::qem
{

/// A collapse may turn a face by at most acos(kMinCos) = 60 degrees: a stricter test than "no
/// flip", since turns add up over collapses (at 90 degrees, a sphere cut to 100 faces showed a
/// face standing on its edge).
constexpr double kMinCos = 0.5;
/// When no collapse within that is left and a face target is not reached (a noisy, holey depth
/// frame stopped at 4.5 % where 2 % was asked), the rest may turn faces by up to 90 degrees,
/// and none may turn its back on the surface its corners stand for (flips()).
constexpr double kRelaxedMinCos = 0.0;
/// A region of the input whose normals sum to this fraction of their lengths is about flat.
constexpr double kFlat = 0.5;

/// A face naming one vertex twice (the input's: decimation makes none).
inline bool degenerate(const Face& t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

/// Twice the area of triangle (a, b, c) along its normal, in double.
inline Vec3d face_normal(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    const Vec3d p = a.cast<double>();
    return (b.cast<double>() - p).cross(c.cast<double>() - p);
}

/// The mean of two colors, rounded half up (the thesis' rule for a merged vertex).
inline Rgb8 mean_color(const Rgb8& a, const Rgb8& b)
{
    auto mean = [](std::uint8_t p, std::uint8_t q)
    { return static_cast<std::uint8_t>((unsigned(p) + unsigned(q) + 1) / 2); };
    return {mean(a.r, b.r), mean(a.g, b.g), mean(a.b, b.b)};
}

/// The faces of a decimation and, for each vertex, the list of its live faces (in `pool`, from
/// first[v], count[v] long). A merged vertex's new list goes to the end of the pool (or to the
/// part of it set aside for a run of collapses side by side); the pool is compacted between
/// passes when it holds more than three times the live entries.
struct Fans
{
    std::vector<Face> faces; ///< the mesh's (moved in); a collapsed face has [0] == kDead
    std::vector<std::uint32_t> first, count;
    std::vector<std::uint32_t, HugePageAllocator<std::uint32_t>> pool;
    std::size_t live_entries = 0; ///< sum of count
    /// Where compact() puts the lists (then the old pool): two buffers in turn, no new pages.
    std::vector<std::uint32_t, HugePageAllocator<std::uint32_t>> spare;

    static constexpr std::uint32_t kDead = ~std::uint32_t(0);

    std::span<const std::uint32_t> of(std::uint32_t v) const
    {
        return {pool.data() + first[v], count[v]};
    }
    static bool has(const Face& t, std::uint32_t v) { return t[0] == v || t[1] == v || t[2] == v; }
    /// The two vertices after v in face t, counter-clockwise: t = (v, next, prev).
    static std::array<std::uint32_t, 2> after(const Face& t, std::uint32_t v)
    {
        const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        return {t[(k + 1) % 3], t[(k + 2) % 3]};
    }
    /// The next and prev vertices of v's faces, face by face (into the caller's scratch).
    void around(std::uint32_t v, std::vector<std::uint32_t>& nexts,
                std::vector<std::uint32_t>& prevs) const
    {
        nexts.clear();
        prevs.clear();
        for (const std::uint32_t f : of(v))
        {
            const auto [next, prev] = after(faces[f], v);
            nexts.push_back(next);
            prevs.push_back(prev);
        }
    }
    /// How many of a's faces hold b (two on an inner edge, one on a border edge).
    std::uint32_t edge_faces(std::uint32_t a, std::uint32_t b) const
    {
        std::uint32_t n = 0;
        for (const std::uint32_t f : of(a))
            n += has(faces[f], b);
        return n;
    }
    /// Takes face f from v's list (live_entries is the caller's to keep).
    void remove(std::uint32_t v, std::uint32_t f)
    {
        std::uint32_t* list = pool.data() + first[v];
        for (std::uint32_t i = 0; i < count[v]; ++i)
            if (list[i] == f)
            {
                list[i] = list[--count[v]];
                return;
            }
    }
    /// The lists moved to a fresh pool, each vertex's in turn.
    void compact();
};

/// Each vertex's faces (degenerate faces in none: they are kept as they came). The pool has room
/// for what the collapses append before it is first compacted.
Fans build_fans(std::vector<Face> faces, std::size_t vertices);

/// What decimation leaves alone, and where the border is.
struct FanClasses
{
    /// Per vertex: never moved. The vertices of faces on an edge with more than two faces or
    /// whose direction another face of the edge repeats (orientations that disagree), of
    /// degenerate faces, and vertices whose faces make more than one fan (a bowtie).
    std::vector<std::uint8_t> locked;
    std::vector<std::uint8_t> border; ///< per vertex not locked: its fan is open
    std::size_t kept_faces = 0;       ///< the faces on such edges and the degenerate ones
    std::size_t locked_vertices = 0;
};

/// Finds the non-manifold parts and the border (in parallel over faces and vertices).
FanClasses classify_fans(const Fans& fans);

/// The two border neighbours of border vertex a, its border edges being (a, next) and
/// (prev, a); false unless a has exactly those two (one fan, on one border).
bool border_neighbours(const Fans& fans, std::uint32_t a, std::uint32_t& next, std::uint32_t& prev);

/// The marks link_ok() stamps vertices with (one a vertex; runs side by side take stamps `step`
/// apart from different starts, so that each sees only its own).
struct LinkMarks
{
    std::uint32_t stamp = 0, step = 1; ///< (wrapped after 2^32: an old mark only refuses)
};

/// The collapse of u into v keeps the mesh a manifold: the edge has one or two faces with
/// different apexes, an inner edge does not join two borders, no face is left hanging by one
/// vertex, each apex keeps a valence (3 inside, 2 on a border), and the link condition: u's and
/// v's only common neighbours are the apexes. `mark` holds a stamp per vertex.
bool link_ok(const Fans& fans, std::span<const std::uint8_t> border, std::uint32_t u,
             std::uint32_t v, std::span<std::uint32_t> mark, LinkMarks& marks);

/// How far a collapse may turn the faces round it.
struct TurnLimits
{
    double min_cos = kMinCos;       ///< no face turns by more than acos(min_cos)
    std::optional<Vec3d> viewpoint; ///< a face seen from here stays seen from it (local coords)
};

/// A face round u or v (other than the edge's) would turn by more than acos(limits.min_cos) or
/// lose its area with the merged vertex at `position`, turn away from the viewpoint, or turn
/// away from the surface its corners stand for where that is about flat (`region`: per vertex,
/// the sum of the area-weighted normals of the input faces it stands for, and of their lengths).
bool flips(const Fans& fans, std::span<const Vec3f> positions,
           std::span<const Eigen::Vector4d> region, std::uint32_t u, std::uint32_t v,
           const Vec3f& position, const TurnLimits& limits);

} // namespace colorsurf::mesh::qem
