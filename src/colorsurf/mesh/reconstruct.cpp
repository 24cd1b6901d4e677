// SPDX-License-Identifier: MIT
// The one translation unit that includes CGAL (compile time: the templates are instantiated once).
#include "colorsurf/mesh/reconstruct.h"

#include "colorsurf/core/spacing.h"

#include <Eigen/Eigenvalues>

#ifdef COLORSURF_WITH_CGAL
#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_data_structure_3.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <tuple>
#include <utility>

namespace colorsurf::mesh
{

bool have_reconstruction()
{
#ifdef COLORSURF_WITH_CGAL
    return true;
#else
    return false;
#endif
}

#ifdef COLORSURF_WITH_CGAL
namespace
{

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Advancing_front_surface_reconstruction_vertex_base_3<Kernel>;
using CellBase = CGAL::Advancing_front_surface_reconstruction_cell_base_3<Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<VertexBase, CellBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;
using Point = Kernel::Point_3;

// CGAL's plausibility (the smallest Delaunay sphere through the facet), with facets longer
// round than the bound refused outright.
struct BoundedPerimeter
{
    double bound = 0.0;

    template <class Front, class Cell>
    double operator()(const Front& front, Cell& cell, const int& index) const
    {
        const Point& a = cell->vertex((index + 1) % 4)->point();
        const Point& b = cell->vertex((index + 2) % 4)->point();
        const Point& c = cell->vertex((index + 3) % 4)->point();
        const double perimeter = std::sqrt(CGAL::squared_distance(a, b)) +
                                 std::sqrt(CGAL::squared_distance(b, c)) +
                                 std::sqrt(CGAL::squared_distance(c, a));
        if (perimeter > bound)
            return front.infinity();
        return front.smallest_radius_delaunay_sphere(cell, index);
    }
};

using Reconstruction = CGAL::Advancing_front_surface_reconstruction<Delaunay, BoundedPerimeter>;

} // namespace

namespace
{

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t v)
{
    while (parent[v] != v)
        v = parent[v] = parent[parent[v]];
    return v;
}

// Turns each vertex-connected piece as reconstruct_surface() says; returns (pieces, turned).
std::pair<std::size_t, std::size_t> orient(std::span<const Vec3f> points, std::vector<Face>& faces,
                                           const std::optional<Vec3f>& sensor)
{
    std::vector<std::uint32_t> parent(points.size());
    for (std::uint32_t v = 0; v < parent.size(); ++v)
        parent[v] = v;
    for (const Face& f : faces)
        for (int k = 1; k < 3; ++k)
            parent[find(parent, f[std::size_t(k)])] = find(parent, f[0]);
    // Per piece: its signed volume (times 6), its directed edges' balance (0 when closed), and
    // how much its faces face the sensor.
    struct Piece
    {
        double volume = 0.0, facing = 0.0;
        std::size_t index = 0;
    };
    std::vector<std::uint32_t> piece_of(points.size(), UINT32_MAX);
    std::vector<Piece> pieces;
    std::vector<std::pair<std::uint64_t, int>> edges; // undirected key, +1 / -1 by direction
    edges.reserve(3 * faces.size());
    std::vector<std::uint32_t> face_piece(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
        const Face& f = faces[i];
        const std::uint32_t root = find(parent, f[0]);
        if (piece_of[root] == UINT32_MAX)
        {
            piece_of[root] = std::uint32_t(pieces.size());
            pieces.push_back({});
        }
        Piece& piece = pieces[piece_of[root]];
        face_piece[i] = piece_of[root];
        const Vec3d a = points[f[0]].cast<double>(), b = points[f[1]].cast<double>(),
                    c = points[f[2]].cast<double>();
        piece.volume += a.dot(b.cross(c));
        if (sensor)
            piece.facing += (b - a).cross(c - a).dot(sensor->cast<double>() - (a + b + c) / 3.0);
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t u = f[std::size_t(k)], v = f[std::size_t((k + 1) % 3)];
            edges.push_back({std::uint64_t(std::min(u, v)) << 32 | std::max(u, v), u < v ? 1 : -1});
        }
    }
    // A piece is closed when every edge has two faces running it both ways.
    std::sort(edges.begin(), edges.end());
    std::vector<std::uint8_t> open(pieces.size(), 0);
    for (std::size_t i = 0; i < edges.size();)
    {
        std::size_t j = i;
        int balance = 0;
        while (j < edges.size() && edges[j].first == edges[i].first)
            balance += edges[j++].second;
        if (balance != 0 || j - i != 2)
            open[piece_of[find(parent, std::uint32_t(edges[i].first >> 32))]] = 1;
        i = j;
    }
    std::vector<std::uint8_t> turn(pieces.size(), 0);
    std::size_t turned = 0;
    for (std::size_t k = 0; k < pieces.size(); ++k)
    {
        turn[k] = open[k] && sensor ? pieces[k].facing < 0.0 : pieces[k].volume < 0.0;
        turned += turn[k];
    }
    for (std::size_t i = 0; i < faces.size(); ++i)
        if (turn[face_piece[i]])
            std::swap(faces[i][1], faces[i][2]);
    return {pieces.size(), turned};
}

} // namespace
#endif

ReconstructResult reconstruct_surface(std::span<const Vec3f> points,
                                      const ReconstructParams& params, const Progress* progress,
                                      const std::optional<Vec3f>& sensor)
{
    ReconstructParams p = params;
    check_param_limits(p, "ReconstructParams");
#ifndef COLORSURF_WITH_CGAL
    (void)points;
    (void)progress;
    (void)sensor;
    throw InvalidInput("surface reconstruction needs CGAL, and this colorsurf was built without "
                       "it (Debian: libcgal-dev)");
#else
    ReconstructResult out;
    report(progress, "reconstruct", 0, 3);
    out.max_perimeter = p.max_perimeter;
    if (out.max_perimeter == 0.0)
        out.max_perimeter =
            kPerimeterSpacingFactor *
            median_nearest_distance(std::vector<Vec3f>(points.begin(), points.end()));
    if (points.size() < 4)
    {
        out.flat = true;
        return out;
    }
    // Each point with its index: the triangulation's vertex keeps it as its id. CGAL breaks
    // ties between equal priorities and angles (a regular grid has many) by the addresses of its
    // edges, which differ from run to run; moved by a billionth of the extent, each point by its
    // own fixed amount, the points have no ties, and the surface is the same on every run. The
    // faces index the points as given.
    BBox box;
    Vec3d mean = Vec3d::Zero();
    for (const Vec3f& q : points)
    {
        box.add(q.cast<double>());
        mean += q.cast<double>();
    }
    mean /= double(points.size());
    // Points on one plane span no volume (checked before the wiggle would lift them off it).
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Vec3f& q : points)
        scatter += (q.cast<double>() - mean) * (q.cast<double>() - mean).transpose();
    const double thinnest = std::sqrt(std::max(
        0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter, Eigen::EigenvaluesOnly)
                     .eigenvalues()(0) /
                 double(points.size())));
    if (!(thinnest > 1e-7 * box.diagonal()))
    {
        out.flat = true;
        return out;
    }
    const double wiggle = 1e-9 * box.diagonal();
    // Duplicates are one vertex, the first (the wiggle would part them into slivers).
    std::vector<std::uint32_t> unique(points.size());
    for (std::uint32_t i = 0; i < unique.size(); ++i)
        unique[i] = i;
    auto before = [&](std::uint32_t a, std::uint32_t b)
    {
        const Vec3f& u = points[a];
        const Vec3f& w = points[b];
        if (u.x() != w.x())
            return u.x() < w.x();
        if (u.y() != w.y())
            return u.y() < w.y();
        if (u.z() != w.z())
            return u.z() < w.z();
        return a < b;
    };
    std::sort(unique.begin(), unique.end(), before);
    unique.erase(std::unique(unique.begin(), unique.end(),
                             [&](std::uint32_t a, std::uint32_t b)
                             { return points[a] == points[b]; }),
                 unique.end());
    std::sort(unique.begin(), unique.end());
    std::vector<std::pair<Point, std::size_t>> indexed(unique.size());
    for (std::size_t j = 0; j < unique.size(); ++j)
    {
        const std::size_t i = unique[j];
        std::array<double, 3> at{};
        for (std::size_t k = 0; k < 3; ++k)
        {
            std::uint64_t h = (std::uint64_t(i) * 3 + k + 1) * 0x9E3779B97F4A7C15ull;
            h ^= h >> 30;
            h *= 0xBF58476D1CE4E5B9ull;
            h ^= h >> 27;
            at[k] = double(points[i][int(k)]) + wiggle * (double(h >> 11) * 0x1.0p-52 - 1.0);
        }
        indexed[j] = {Point(at[0], at[1], at[2]), i};
    }
    Delaunay triangulation(indexed.begin(), indexed.end());
    std::vector<std::pair<Point, std::size_t>>().swap(indexed);
    report(progress, "reconstruct", 1, 3);
    if (triangulation.dimension() < 3)
    {
        out.flat = true;
        return out;
    }
    Reconstruction front(triangulation, BoundedPerimeter{out.max_perimeter});
    front.run(p.radius_ratio, p.beta_deg * std::numbers::pi / 180.0);
    report(progress, "reconstruct", 2, 3);
    std::vector<std::uint8_t> used(points.size(), 0);
    const auto& surface = front.triangulation_data_structure_2();
    for (auto f = surface.faces_begin(); f != surface.faces_end(); ++f)
    {
        if (!f->is_on_surface())
            continue;
        Face face{};
        for (int k = 0; k < 3; ++k)
        {
            face[std::size_t(k)] = static_cast<std::uint32_t>(f->vertex(k)->vertex_3()->id());
            used[face[std::size_t(k)]] = 1;
        }
        out.faces.push_back(face);
    }
    for (const std::uint8_t u : used)
        out.used_points += u;
    std::tie(out.components, out.flipped) = orient(points, out.faces, sensor);
    // In a fixed order (CGAL's follows its cells' addresses): each face from its smallest
    // index, the faces sorted.
    for (Face& f : out.faces)
        std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    std::sort(out.faces.begin(), out.faces.end());
    report(progress, "reconstruct", 3, 3);
    return out;
#endif
}

} // namespace colorsurf::mesh
