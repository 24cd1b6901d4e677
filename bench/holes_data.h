// SPDX-License-Identifier: MIT
// Hole filling benchmark fixture (issue 31), shared by our benchmark and CGAL's: a unit
// icosphere with six caps cut out of several sizes, and the measures of a fill (the new
// vertices' distance from the sphere, the new triangles' shape).
#pragma once

#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/mesh/checks.h"

#include <algorithm>
#include <array>
#include <benchmark/benchmark.h>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <unordered_map>
#include <vector>

namespace colorsurf::bench
{

/// The caps cut out: centres on the six axes, angular radii 0.1 to 0.35 rad (on icosphere(5)
/// about 18 to 75 edges around, on icosphere(6) twice that).
inline constexpr std::array<double, 6> kHoleRadii = {0.1, 0.15, 0.2, 0.25, 0.3, 0.35};

/// The unit icosphere of `levels` (20 * 4^levels faces) without the faces whose centroid lies in
/// a cap; vertices red where x > 0, blue elsewhere. The cut-out vertices stay, in no face.
inline const TriMesh& holed_sphere(std::uint32_t levels)
{
    static std::map<std::uint32_t, TriMesh> cache;
    auto it = cache.find(levels);
    if (it != cache.end())
        return it->second;
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    TriMesh m;
    for (const auto& p : {Vec3f(-1, t, 0), Vec3f(1, t, 0), Vec3f(-1, -t, 0), Vec3f(1, -t, 0),
                          Vec3f(0, -1, t), Vec3f(0, 1, t), Vec3f(0, -1, -t), Vec3f(0, 1, -t),
                          Vec3f(t, 0, -1), Vec3f(t, 0, 1), Vec3f(-t, 0, -1), Vec3f(-t, 0, 1)})
        m.positions.push_back(p.normalized());
    m.faces = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
               {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
               {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (std::uint32_t level = 0; level < levels; ++level)
    {
        std::unordered_map<std::uint64_t, std::uint32_t> mid;
        auto midpoint = [&](std::uint32_t a, std::uint32_t b)
        {
            const std::uint64_t key =
                (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
            const auto found = mid.find(key);
            if (found != mid.end())
                return found->second;
            m.positions.push_back((m.positions[a] + m.positions[b]).normalized());
            const auto v = std::uint32_t(m.positions.size() - 1);
            mid.emplace(key, v);
            return v;
        };
        std::vector<Face> faces;
        faces.reserve(m.faces.size() * 4);
        for (const Face& f : m.faces)
        {
            const std::uint32_t ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]),
                                ca = midpoint(f[2], f[0]);
            faces.push_back({f[0], ab, ca});
            faces.push_back({f[1], bc, ab});
            faces.push_back({f[2], ca, bc});
            faces.push_back({ab, bc, ca});
        }
        m.faces = std::move(faces);
    }
    const std::array<Vec3d, 6> centres = {Vec3d(1, 0, 0),  Vec3d(-1, 0, 0), Vec3d(0, 1, 0),
                                          Vec3d(0, -1, 0), Vec3d(0, 0, 1),  Vec3d(0, 0, -1)};
    std::vector<Face> kept;
    for (const Face& f : m.faces)
    {
        const Vec3d c =
            ((m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]) / 3.0f).cast<double>();
        bool cut = false;
        for (std::size_t i = 0; i < centres.size(); ++i)
            cut = cut ||
                  std::acos(std::clamp(c.normalized().dot(centres[i]), -1.0, 1.0)) < kHoleRadii[i];
        if (!cut)
            kept.push_back(f);
    }
    m.faces = std::move(kept);
    for (const Vec3f& p : m.positions)
        m.colors.push_back(p.x() > 0 ? Rgb8{230, 20, 20} : Rgb8{20, 20, 230});
    return cache.emplace(levels, std::move(m)).first->second;
}

/// How good a fill of holed_sphere() is: the new vertices (index >= old_vertices) against the
/// unit sphere, the new faces (index >= old_faces) by shape, and what stays open.
struct FillQuality
{
    std::size_t new_vertices = 0, new_faces = 0, loops_left = 0, non_manifold_edges = 0;
    double max_radius_error = 0.0, mean_radius_error = 0.0; ///< | |p| - 1 |, in radii
    double mean_quality = 0.0; ///< 4√3 area / (a² + b² + c²): 1 equilateral, 0 degenerate
    double min_angle_deg = 180.0;
};

inline FillQuality fill_quality(const TriMesh& m, std::size_t old_vertices, std::size_t old_faces)
{
    FillQuality q;
    q.new_vertices = m.vertex_count() - old_vertices;
    q.new_faces = m.face_count() - old_faces;
    for (std::size_t v = old_vertices; v < m.vertex_count(); ++v)
    {
        const double e = std::abs(double(m.positions[v].norm()) - 1.0);
        q.max_radius_error = std::max(q.max_radius_error, e);
        q.mean_radius_error += e;
    }
    if (q.new_vertices)
        q.mean_radius_error /= double(q.new_vertices);
    for (std::size_t f = old_faces; f < m.face_count(); ++f)
    {
        std::array<Vec3d, 3> p;
        for (int k = 0; k < 3; ++k)
            p[k] = m.positions[m.faces[f][k]].cast<double>();
        const double sum =
            (p[1] - p[0]).squaredNorm() + (p[2] - p[1]).squaredNorm() + (p[0] - p[2]).squaredNorm();
        const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
        q.mean_quality += sum > 0.0 ? 4.0 * std::sqrt(3.0) * area / sum : 0.0;
        for (int k = 0; k < 3; ++k)
        {
            const Vec3d u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
            const double angle = std::atan2(u.cross(w).norm(), u.dot(w)) * 180.0 / std::numbers::pi;
            q.min_angle_deg = std::min(q.min_angle_deg, angle);
        }
    }
    if (q.new_faces)
        q.mean_quality /= double(q.new_faces);
    const mesh::MeshStats s = mesh::mesh_stats(m);
    q.loops_left = s.boundary_loops;
    q.non_manifold_edges = s.non_manifold_edges;
    return q;
}

inline void fill_counters(benchmark::State& state, const FillQuality& q)
{
    state.counters["new_vertices"] = double(q.new_vertices);
    state.counters["new_faces"] = double(q.new_faces);
    state.counters["loops_left"] = double(q.loops_left);
    state.counters["nm_edges"] = double(q.non_manifold_edges);
    state.counters["max_r_err_pct"] = 100.0 * q.max_radius_error;
    state.counters["mean_r_err_pct"] = 100.0 * q.mean_radius_error;
    state.counters["quality"] = q.mean_quality;
    state.counters["min_angle"] = q.min_angle_deg;
}

} // namespace colorsurf::bench
