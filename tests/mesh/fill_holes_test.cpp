// SPDX-License-Identifier: MIT
// Tests of mesh/fill_holes.h (issue 31): on a unit sphere with caps cut out, every hole under
// the size closes and larger ones stay open, no face flips, no edge becomes non-manifold, no
// face is degenerate, the faired vertices stay on the sphere, colors blend the rim's;
// --watertight closes everything (Euler characteristic 2); an open scan's outer border stays.
#include "colorsurf/core/error.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/fill_holes.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/synth/depth_frame.h"
#include "support/mesh_fixtures.h"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <set>
#include <vector>

namespace colorsurf
{
namespace
{

using mesh::FillHolesParams;
using mesh::HoleStatus;

struct Cap
{
    Vec3d center;  // unit
    double radius; // angle, radians
};

// The unit icosphere of `levels` without the faces whose centroid lies within each cap (the
// vertices inside stay, in no face).
TriMesh sphere_with_holes(std::uint32_t levels, const std::vector<Cap>& caps)
{
    TriMesh m = test::icosphere(levels);
    std::vector<Face> kept;
    for (const Face& f : m.faces)
    {
        const Vec3d c =
            ((m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]) / 3.0f).cast<double>();
        bool cut = false;
        for (const Cap& cap : caps)
            cut = cut ||
                  std::acos(std::clamp(c.normalized().dot(cap.center), -1.0, 1.0)) < cap.radius;
        if (!cut)
            kept.push_back(f);
    }
    m.faces = std::move(kept);
    return m;
}

// Three caps 90 degrees apart: about 14, 27 and 40 edges around on icosphere(4).
const std::vector<Cap> kCaps = {
    {Vec3d(1, 0, 0), 0.15}, {Vec3d(0, 1, 0), 0.3}, {Vec3d(0, 0, 1), 0.45}};

Vec3d face_normal(const TriMesh& m, const Face& f)
{
    const Vec3d a = m.positions[f[0]].cast<double>();
    return (m.positions[f[1]].cast<double>() - a).cross(m.positions[f[2]].cast<double>() - a);
}

double max_radius_error(const TriMesh& m, std::size_t from)
{
    double e = 0.0;
    for (std::size_t i = from; i < m.vertex_count(); ++i)
        e = std::max(e, std::abs(double(m.positions[i].norm()) - 1.0));
    return e;
}

// The edge count of each loop, sorted.
std::vector<std::size_t> loop_sizes(const TriMesh& m)
{
    std::vector<std::size_t> sizes;
    for (const auto& l : mesh::find_boundary_loops(m.faces, m.vertex_count()))
        sizes.push_back(l.vertices.size());
    std::sort(sizes.begin(), sizes.end());
    return sizes;
}

void expect_sound(const TriMesh& m, std::size_t old_faces)
{
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_EQ(s.non_manifold_edges, 0u);
    EXPECT_EQ(s.inconsistent_edges, 0u);
    EXPECT_EQ(s.non_manifold_vertices, 0u);
    EXPECT_EQ(s.degenerate_faces, 0u);
    EXPECT_EQ(test::folds(m), 0u);
    // On the sphere every face faces outwards, the new ones too, with real area.
    for (std::size_t f = old_faces; f < m.face_count(); ++f)
    {
        const Vec3d n = face_normal(m, m.faces[f]);
        const Vec3d c = ((m.positions[m.faces[f][0]] + m.positions[m.faces[f][1]] +
                          m.positions[m.faces[f][2]]) /
                         3.0f)
                            .cast<double>();
        EXPECT_GT(n.normalized().dot(c.normalized()), 0.5) << "face " << f;
        EXPECT_GT(0.5 * n.norm(), 1e-6) << "face " << f;
    }
}

TEST(FillHoles, ClosesTheHolesUnderTheSizeAndLeavesTheLarger)
{
    TriMesh m = sphere_with_holes(4, kCaps);
    const auto before = loop_sizes(m);
    ASSERT_EQ(before.size(), 3u);
    const std::size_t limit = (before[1] + before[2]) / 2; // between the middle and the largest
    const std::size_t old_vertices = m.vertex_count(), old_faces = m.face_count();
    const auto r = mesh::fill_holes(m, {.max_edges = std::uint32_t(limit)});
    EXPECT_EQ(r.stats.holes, 3u);
    EXPECT_EQ(r.stats.filled, 2u);
    EXPECT_EQ(r.stats.too_large, 1u);
    EXPECT_EQ(r.stats.left(), 1u);
    const auto after = loop_sizes(m);
    ASSERT_EQ(after.size(), 1u);
    EXPECT_EQ(after[0], before[2]); // the largest is the one left
    EXPECT_EQ(mesh::mesh_stats(m).boundary_loops, 1u);
    for (const auto& h : r.holes)
        EXPECT_EQ(h.status == HoleStatus::Filled, h.edges <= limit);
    EXPECT_EQ(m.vertex_count(), old_vertices + r.stats.new_vertices);
    EXPECT_EQ(m.face_count(), old_faces + r.stats.new_faces);
    EXPECT_GT(r.stats.new_vertices, 0u); // refined, not only rim triangles
    expect_sound(m, old_faces);
}

TEST(FillHoles, FairedVerticesStayOnTheSphere)
{
    const TriMesh cut = sphere_with_holes(4, {kCaps[0], kCaps[1]});
    TriMesh faired = cut;
    const auto r = mesh::fill_holes(faired, {});
    ASSERT_EQ(r.stats.filled, 2u);
    EXPECT_EQ(r.stats.fair_fallbacks, 0u);
    ASSERT_GT(faired.vertex_count(), cut.vertex_count());
    EXPECT_LT(max_radius_error(faired, cut.vertex_count()), 0.01);
    // Unfaired, the refined fill is flat: its centre lies the cap's sagitta (4.5 %) inside.
    TriMesh flat = cut;
    mesh::fill_holes(flat, {.fair = false});
    EXPECT_GT(max_radius_error(flat, cut.vertex_count()), 0.02);
    expect_sound(faired, cut.face_count());
}

TEST(FillHoles, WithoutRefinementOnlyRimTriangles)
{
    TriMesh m = sphere_with_holes(4, kCaps);
    const std::size_t old_vertices = m.vertex_count(), old_faces = m.face_count();
    const auto r = mesh::fill_holes(m, {.refine = false});
    EXPECT_EQ(r.stats.filled, 3u);
    EXPECT_EQ(m.vertex_count(), old_vertices);
    // A loop of n edges closes with n - 2 triangles.
    std::size_t expected = 0;
    for (const auto& h : r.holes)
        expected += h.edges - 2;
    EXPECT_EQ(m.face_count(), old_faces + expected);
    EXPECT_EQ(mesh::mesh_stats(m).boundary_loops, 0u);
    expect_sound(m, old_faces);
}

TEST(FillHoles, AreaLimit)
{
    // Caps of area about 0.07, 0.28 and 0.63 on the unit sphere.
    TriMesh m = sphere_with_holes(4, kCaps);
    const auto r = mesh::fill_holes(m, {.max_area = 0.45});
    EXPECT_EQ(r.params.max_edges, 0u); // the area alone decides
    EXPECT_EQ(r.stats.filled, 2u);
    EXPECT_EQ(r.stats.too_large, 1u);
    for (const auto& h : r.holes)
        if (h.status == HoleStatus::Filled)
        {
            EXPECT_LE(h.area, 0.45);
        }
}

TEST(FillHoles, ColorsBlendTheRim)
{
    // One color everywhere: the fill has exactly that color.
    TriMesh one = sphere_with_holes(4, kCaps);
    one.colors.assign(one.vertex_count(), Rgb8{200, 31, 47});
    one.intensity.assign(one.vertex_count(), 0.25f);
    one.flags.assign(one.vertex_count(), 3);
    one.normals = one.positions;
    const std::size_t n = one.vertex_count();
    mesh::fill_holes(one, {.watertight = true});
    ASSERT_GT(one.vertex_count(), n);
    ASSERT_EQ(one.colors.size(), one.vertex_count());
    ASSERT_EQ(one.intensity.size(), one.vertex_count());
    ASSERT_EQ(one.normals.size(), one.vertex_count());
    ASSERT_EQ(one.flags.size(), one.vertex_count());
    for (std::size_t v = n; v < one.vertex_count(); ++v)
    {
        EXPECT_EQ(one.colors[v], (Rgb8{200, 31, 47}));
        EXPECT_FLOAT_EQ(one.intensity[v], 0.25f);
        EXPECT_EQ(one.flags[v], 3);
        EXPECT_NEAR(one.normals[v].norm(), 1.0f, 1e-5f);
        // The normals blend the rim's (outwards there), so they point outwards.
        EXPECT_GT(one.normals[v].dot(one.positions[v].normalized()), 0.7f);
    }

    // Red where x > 0, blue elsewhere, a hole across x = 0: between the two, both sides seen.
    TriMesh two = sphere_with_holes(4, {{Vec3d(0, 1, 0), 0.3}});
    for (const Vec3f& p : two.positions)
        two.colors.push_back(p.x() > 0 ? Rgb8{250, 10, 0} : Rgb8{0, 10, 250});
    two.flags.assign(two.vertex_count(), 0);
    for (std::size_t v = 0; v < two.vertex_count(); v += 2)
        two.flags[v] = 1; // the rim shares no bit
    const std::size_t n2 = two.vertex_count();
    mesh::fill_holes(two, {});
    ASSERT_GT(two.vertex_count(), n2);
    int reddish = 0, bluish = 0;
    for (std::size_t v = n2; v < two.vertex_count(); ++v)
    {
        const Rgb8 c = two.colors[v];
        EXPECT_EQ(c.g, 10);
        EXPECT_NEAR(int(c.r) + int(c.b), 250, 1) << "a mix of the two";
        reddish += c.r > 200;
        bluish += c.b > 200;
        // Near the rim the color is the near side's.
        if (two.positions[v].x() > 0.15f)
        {
            EXPECT_GT(c.r, c.b);
        }
        if (two.positions[v].x() < -0.15f)
        {
            EXPECT_GT(c.b, c.r);
        }
        EXPECT_EQ(two.flags[v], 0);
    }
    EXPECT_GT(reddish, 0);
    EXPECT_GT(bluish, 0);
}

TEST(FillHoles, WatertightClosesEverything)
{
    TriMesh m = sphere_with_holes(4, kCaps);
    const std::size_t old_faces = m.face_count();
    const auto r = mesh::fill_holes(m, {.watertight = true});
    EXPECT_EQ(r.stats.filled, 3u);
    EXPECT_EQ(r.stats.left(), 0u);
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_EQ(s.boundary_loops, 0u);
    EXPECT_EQ(s.boundary_edges, 0u);
    EXPECT_EQ(s.components, 1u);
    // Euler characteristic of a sphere, the cut-out vertices (in no face) left out.
    const long long chi =
        (long long)(s.vertices - s.isolated_vertices) - (long long)s.edges + (long long)s.faces;
    EXPECT_EQ(chi, 2);
    expect_sound(m, old_faces);
    EXPECT_LT(max_radius_error(m, test::icosphere(4).vertex_count()), 0.02);
}

TEST(FillHoles, WatertightClosesAHemisphere)
{
    // Half a UV sphere: its rim is its outer border, left by default, closed with watertight
    // (a loop of 320 edges: cut by chords before the program).
    TriMesh m = test::uv_sphere(24, 320);
    std::vector<Face> south;
    for (const Face& f : m.faces)
        if (m.positions[f[0]].z() + m.positions[f[1]].z() + m.positions[f[2]].z() < 0.0f)
            south.push_back(f);
    m.faces = south;
    const auto loops = loop_sizes(m);
    ASSERT_EQ(loops.size(), 1u);
    ASSERT_GT(loops[0], mesh::kMaxProgramEdges);
    TriMesh kept = m;
    const auto r0 = mesh::fill_holes(kept, {.max_edges = 100000});
    EXPECT_EQ(r0.stats.border, 1u);
    EXPECT_EQ(r0.stats.filled, 0u);
    EXPECT_EQ(kept.face_count(), m.face_count());
    const std::size_t old_faces = m.face_count();
    const auto r = mesh::fill_holes(m, {.watertight = true});
    EXPECT_EQ(r.stats.filled, 1u);
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_EQ(s.boundary_loops, 0u);
    EXPECT_EQ(s.non_manifold_edges, 0u);
    EXPECT_EQ(s.inconsistent_edges, 0u);
    EXPECT_EQ(s.degenerate_faces, 0u);
    EXPECT_EQ(test::folds(m), 0u);
    const long long chi =
        (long long)(s.vertices - s.isolated_vertices) - (long long)s.edges + (long long)s.faces;
    EXPECT_EQ(chi, 2);
    (void)old_faces;
}

TEST(FillHoles, TheOuterBorderOfAnOpenGridStays)
{
    // A 20 × 20 grid with a 3 × 3 cell hole in the middle: the hole closes, the border stays,
    // even with a size limit the border is within.
    TriMesh m = test::grid_mesh(20, 20);
    std::vector<Face> kept;
    for (const Face& f : m.faces)
    {
        const Vec3f c = (m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]) / 3.0f;
        if (!(c.x() > 8 && c.x() < 11 && c.y() > 8 && c.y() < 11))
            kept.push_back(f);
    }
    m.faces = kept;
    ASSERT_EQ(mesh::mesh_stats(m).boundary_loops, 2u);
    const std::size_t old_faces = m.face_count();
    const auto r = mesh::fill_holes(m, {.max_edges = 1000});
    EXPECT_EQ(r.stats.filled, 1u);
    EXPECT_EQ(r.stats.border, 1u);
    const auto after = loop_sizes(m);
    ASSERT_EQ(after.size(), 1u);
    EXPECT_EQ(after[0], 4u * 19u);
    // The fill is flat, in the grid's plane, facing +z as the grid does.
    for (std::size_t v = 400; v < m.vertex_count(); ++v)
        EXPECT_NEAR(m.positions[v].z(), 0.0f, 1e-5f);
    for (std::size_t f = old_faces; f < m.face_count(); ++f)
        EXPECT_GT(face_normal(m, m.faces[f]).z(), 0.0);
    // Unless asked.
    TriMesh all = test::grid_mesh(20, 20);
    const auto r2 = mesh::fill_holes(all, {.max_edges = 1000, .keep_border = false});
    EXPECT_EQ(r2.stats.filled, 1u);
    EXPECT_EQ(mesh::mesh_stats(all).boundary_loops, 0u);
}

TEST(FillHoles, TheOuterBorderOfADepthFrameStays)
{
    synth::DepthFrameParams dp;
    dp.width = 160;
    dp.height = 120;
    dp.dropouts = 0.03;
    const ScanCloud cloud = synth::synthesize_depth_frame(dp).cloud;
    TriMesh m = mesh::triangulate_scan(cloud).mesh;
    const std::size_t loops_before = mesh::mesh_stats(m).boundary_loops;
    ASSERT_GT(loops_before, 2u);
    const std::size_t old_faces = m.face_count();
    const auto r = mesh::fill_holes(m, {});
    EXPECT_GT(r.stats.filled, 0u);
    EXPECT_GE(r.stats.border, 1u);
    // Every loop left is a border or over the size; the largest loop is among them.
    std::size_t largest = 0;
    for (const auto& h : r.holes)
        largest = std::max<std::size_t>(largest, h.edges);
    for (const auto& h : r.holes)
    {
        if (h.status == HoleStatus::Filled)
        {
            EXPECT_LE(h.edges, mesh::kDefaultHoleEdges);
        }
        if (h.edges == largest)
        {
            EXPECT_NE(h.status, HoleStatus::Filled);
        }
    }
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_EQ(s.boundary_loops, loops_before - r.stats.filled);
    const mesh::MeshStats s0 = mesh::mesh_stats(mesh::triangulate_scan(cloud).mesh);
    EXPECT_EQ(s.non_manifold_edges, s0.non_manifold_edges);
    EXPECT_EQ(s.inconsistent_edges, s0.inconsistent_edges);
    EXPECT_EQ(s.degenerate_faces, 0u);
    (void)old_faces;
}

TEST(FillHoles, LoopsThroughAVertexTwiceAreCut)
{
    // Two cells of a grid that touch at one corner: one border walk would pass the corner
    // twice; it is two simple loops, and both close, leaving the corner manifold.
    TriMesh m = test::grid_mesh(6, 6);
    std::vector<Face> kept;
    for (const Face& f : m.faces)
    {
        const Vec3f c = (m.positions[f[0]] + m.positions[f[1]] + m.positions[f[2]]) / 3.0f;
        const bool a = c.x() > 1 && c.x() < 2 && c.y() > 1 && c.y() < 2;
        const bool b = c.x() > 2 && c.x() < 3 && c.y() > 2 && c.y() < 3;
        if (!a && !b)
            kept.push_back(f);
    }
    m.faces = kept;
    ASSERT_EQ(mesh::mesh_stats(m).non_manifold_vertices, 1u);
    const auto loops = mesh::find_boundary_loops(m.faces, m.vertex_count());
    std::size_t fours = 0;
    for (const auto& l : loops)
    {
        EXPECT_FALSE(l.non_manifold);
        std::set<std::uint32_t> distinct(l.vertices.begin(), l.vertices.end());
        EXPECT_EQ(distinct.size(), l.vertices.size()) << "a simple loop";
        fours += l.vertices.size() == 4;
    }
    EXPECT_EQ(fours, 2u);
    const auto r = mesh::fill_holes(m, {});
    EXPECT_EQ(r.stats.filled, 2u);
    const mesh::MeshStats s = mesh::mesh_stats(m);
    EXPECT_EQ(s.non_manifold_vertices, 0u);
    EXPECT_EQ(s.non_manifold_edges, 0u);
    EXPECT_EQ(s.boundary_loops, 1u);
}

TEST(FillHoles, ANonManifoldRimIsReportedNotClosed)
{
    // A fin on an edge of the hole: that edge has three faces' worth of sides; watertight
    // leaves that loop and says so, and makes no new non-manifold edge.
    TriMesh m = sphere_with_holes(3, {{Vec3d(1, 0, 0), 0.4}});
    const auto loops = mesh::find_boundary_loops(m.faces, m.vertex_count());
    ASSERT_EQ(loops.size(), 1u);
    const std::uint32_t a = loops[0].vertices[0], b = loops[0].vertices[1];
    // The mesh face on the rim runs b -> a; a fin running b -> a too makes the edge
    // non-manifold.
    m.positions.push_back(Vec3f(2, 0, 0));
    m.faces.push_back({b, a, std::uint32_t(m.vertex_count() - 1)});
    const std::size_t nm_before = mesh::mesh_stats(m).non_manifold_edges;
    const auto r = mesh::fill_holes(m, {.watertight = true});
    EXPECT_GE(r.stats.non_manifold, 1u);
    EXPECT_EQ(mesh::mesh_stats(m).non_manifold_edges, nm_before);
}

TEST(FillHoles, CancelLeavesTheMesh)
{
    TriMesh m = sphere_with_holes(4, kCaps);
    const TriMesh before = m;
    int calls = 0;
    Progress progress(
        [&](std::string_view, std::size_t done, std::size_t total)
        {
            if (++calls == 2 && done < total)
                throw Cancelled();
        },
        std::chrono::milliseconds(0));
    EXPECT_THROW(mesh::fill_holes(m, {}, &progress), Cancelled);
    EXPECT_EQ(m.positions, before.positions);
    EXPECT_EQ(m.faces, before.faces);
}

TEST(FillHoles, Parameters)
{
    const auto p = mesh::resolve(FillHolesParams{});
    EXPECT_EQ(p.max_edges, mesh::kDefaultHoleEdges);
    EXPECT_EQ(mesh::resolve({.max_area = 2.0}).max_edges, 0u);
    EXPECT_THROW(mesh::resolve({.max_area = -1.0}), InvalidParameter);
    TriMesh empty;
    const auto r = mesh::fill_holes(empty, {});
    EXPECT_EQ(r.stats.holes, 0u);
}

} // namespace
} // namespace colorsurf
