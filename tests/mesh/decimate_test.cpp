// SPDX-License-Identifier: MIT
// Tests of mesh/decimate.h against what QEM decimation promises (SPEC §10): no flipped face,
// manifold output, the border kept, the face count met, error growing as faces fall, colors
// only between input colors and color edges kept sharp by the color quadrics.
#include "colorsurf/core/error.h"
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/metrics.h"
#include "support/mesh_fixtures.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <set>
#include <tbb/global_control.h>

namespace colorsurf
{
namespace
{

using mesh::DecimateColor;
using mesh::DecimateParams;

TriMesh noisy_colored_sphere(std::uint32_t levels)
{
    TriMesh m = test::icosphere(levels);
    std::mt19937 rng(17);
    std::normal_distribution<float> n(0.0f, 0.003f);
    m.colors.resize(m.vertex_count());
    for (std::size_t i = 0; i < m.vertex_count(); ++i)
    {
        m.colors[i] = m.positions[i].z() > 0.3f ? Rgb8{230, 40, 40} : Rgb8{40, 40, 230};
        m.positions[i] *= 1.0f + n(rng);
    }
    return m;
}

// A grid with a bumpy middle (z) and a straight border in z = 0.
TriMesh bumpy_grid(std::uint32_t n)
{
    TriMesh m = test::grid_mesh(n, n);
    for (Vec3f& p : m.positions)
    {
        const float x = p.x() / float(n - 1), y = p.y() / float(n - 1);
        p.z() = 2.0f * std::sin(3.1416f * x) * std::sin(3.1416f * y);
    }
    return m;
}

// The half-edge build takes every face with no bowtie: manifold and oriented, with `loops`
// border loops.
void expect_manifold(const TriMesh& m, std::size_t loops)
{
    HalfEdgeBuildStats st;
    const HalfEdgeMesh he = build_half_edge_mesh(m, &st);
    EXPECT_EQ(st.skipped_faces(), 0u);
    EXPECT_EQ(st.non_manifold_vertices, 0u);
    EXPECT_EQ(check_invariants(he), "");
    EXPECT_EQ(count_boundary_loops(he), loops);
}

// Every face of a closed mesh about the origin faces outward, and it is a closed manifold.
void expect_clean_closed(const TriMesh& m)
{
    for (const Face& f : m.faces)
    {
        const Vec3f a = m.positions[f[0]], b = m.positions[f[1]], c = m.positions[f[2]];
        const Vec3f n = (b - a).cross(c - a);
        ASSERT_GT(n.norm(), 0.0f) << "a degenerate face";
        EXPECT_GT(n.normalized().dot(((a + b + c) / 3.0f).normalized()), 0.2f) << "a flip";
    }
    expect_manifold(m, 0);
}

TEST(Decimate, ASphereMeetsTheFaceCountExactlyWithNoFlipAndStaysClosedAndManifold)
{
    const TriMesh input = noisy_colored_sphere(4); // 5,120 faces
    for (const std::uint32_t faces : {2000u, 500u, 100u})
        for (const DecimateColor color : {DecimateColor::Quadric, DecimateColor::Mean})
        {
            SCOPED_TRACE(std::to_string(faces) + " faces, " + std::string(to_word(color)));
            TriMesh m = input;
            const auto r = mesh::decimate(m, {.faces = faces, .color = color});
            EXPECT_EQ(m.face_count(), faces) << to_word(color);
            EXPECT_TRUE(r.stats.reached_target);
            EXPECT_EQ(m.vertex_count(), faces / 2 + 2) << "Euler: a closed genus-0 mesh";
            expect_clean_closed(m);
        }
}

TEST(Decimate, ErrorGrowsAsTheRatioFallsAndMaxErrorIsRespected)
{
    const TriMesh input = noisy_colored_sphere(4);
    double previous = 0.0;
    for (const double ratio : {0.5, 0.25, 0.1, 0.03})
    {
        TriMesh m = input;
        (void)mesh::decimate(m, {.ratio = ratio});
        // Each collapse on a closed mesh takes two faces; every target here is even.
        EXPECT_EQ(m.face_count(), std::size_t(std::ceil(ratio * double(input.face_count()))));
        const double h = mesh::compare_surfaces(input, m, {.samples = 20'000}).hausdorff;
        EXPECT_GT(h, previous) << ratio;
        previous = h;
    }
    for (const double max_error : {0.002, 0.01})
    {
        TriMesh m = input;
        const auto r = mesh::decimate(m, {.max_error = max_error});
        EXPECT_LE(r.stats.max_error, max_error);
        EXPECT_LT(m.face_count(), input.face_count());
        // The error is the root of the mean squared distance to the planes merged; the surface
        // moves by about that much, never by many times it.
        EXPECT_LT(mesh::compare_surfaces(input, m, {.samples = 20'000}).hausdorff,
                  3.0 * max_error + 0.003);
    }
}

// A flat unit square as an n x n grid with a bump of height h in its middle (a cosine cap of
// radius 0.2), one color or none.
TriMesh bump_plane(std::uint32_t n, float h, bool colored)
{
    TriMesh m = test::grid_mesh(n, n);
    if (colored)
        m.colors.assign(m.vertex_count(), Rgb8{120, 120, 120});
    else
        m.colors.clear();
    for (Vec3f& p : m.positions)
    {
        p.x() /= float(n - 1);
        p.y() /= float(n - 1);
        const float r = std::hypot(p.x() - 0.5f, p.y() - 0.5f);
        const float c = std::cos(1.5707963f * r / 0.2f);
        p.z() = r < 0.2f ? h * c * c : 0.0f;
    }
    return m;
}

float highest(const TriMesh& m)
{
    float z = -1e30f;
    for (const Vec3f& p : m.positions)
        z = std::max(z, p.z());
    return z;
}

// max_error is a distance in the mesh's units, the same at any density (issue 28): a bump of
// height h on a plane, as a 50 x 50 and a 200 x 200 grid, with colors in the quadrics and
// without. At h / 2 the bump stays and the surface moves by about max_error (the root of the
// mean squared distance to the planes merged: a point may move somewhat more); at 2 h it goes.
// (The unnormalised root the limit was before kept the bump at 2 h, and moved the surface by
// 0.085 h at 50 x 50 and 0.035 h at 200 x 200 for h / 2.)
TEST(Decimate, MaxErrorIsADistanceWhateverTheDensity)
{
    const float h = 0.05f;
    for (const bool colored : {true, false})
    {
        double moved[2] = {0, 0};
        for (const std::uint32_t n : {50u, 200u})
        {
            SCOPED_TRACE(std::to_string(n) + (colored ? " colored" : " no colors"));
            const TriMesh input = bump_plane(n, h, colored);
            TriMesh kept = input;
            const auto r = mesh::decimate(kept, {.max_error = 0.5 * h});
            EXPECT_LE(r.stats.max_error, 0.5 * h);
            EXPECT_GT(highest(kept), 0.25f * h) << "the bump stays";
            const double hausdorff =
                mesh::compare_surfaces(input, kept, {.samples = 100'000}).hausdorff;
            EXPECT_LT(hausdorff, 2.0 * 0.5 * h);
            EXPECT_GT(hausdorff, 0.5 * 0.5 * h) << "and the limit is used";
            moved[n == 200] = hausdorff;

            TriMesh flat = input;
            (void)mesh::decimate(flat, {.max_error = 2.0 * h});
            EXPECT_EQ(flat.face_count(), 2u) << "a flat square";
            EXPECT_LT(highest(flat), 0.01f * h) << "the bump is gone";
        }
        EXPECT_LT(std::max(moved[0], moved[1]), 1.5 * std::min(moved[0], moved[1]))
            << "the same distance at both densities: " << moved[0] << ", " << moved[1];
    }
}

TEST(Decimate, AnOpenBorderStaysWhereItIs)
{
    const TriMesh input = bumpy_grid(31); // a 30 x 30 square
    TriMesh m = input;
    (void)mesh::decimate(m, {.ratio = 0.1});
    EXPECT_LE(m.face_count(), input.face_count() / 10 + 1);
    const HalfEdgeMesh he = build_half_edge_mesh(m);
    EXPECT_EQ(count_boundary_loops(he), 1u);
    std::size_t border = 0;
    for (std::uint32_t v = 0; v < he.positions.size(); ++v)
        if (he.is_boundary_vertex(v))
        {
            ++border;
            const Vec3f p = he.positions[v];
            const bool on_side = std::min({std::abs(p.x()), std::abs(p.x() - 30.0f),
                                           std::abs(p.y()), std::abs(p.y() - 30.0f)}) < 1e-3f;
            EXPECT_TRUE(on_side) << p.transpose();
            EXPECT_NEAR(p.z(), 0.0f, 1e-3f);
        }
    EXPECT_GE(border, 4u);
    for (const Vec3f& corner : {Vec3f(0, 0, 0), Vec3f(30, 0, 0), Vec3f(0, 30, 0), Vec3f(30, 30, 0)})
    {
        double nearest = 1e9;
        for (const Vec3f& p : m.positions)
            nearest = std::min(nearest, double((p - corner).norm()));
        EXPECT_LT(nearest, 1e-3) << "corner " << corner.transpose() << " kept";
    }
    for (const Face& f : m.faces) // seen from +z as the input was: no flip
    {
        const Vec3f n =
            (m.positions[f[1]] - m.positions[f[0]]).cross(m.positions[f[2]] - m.positions[f[0]]);
        EXPECT_GT(n.z(), 0.0f);
    }
}

// A flat plane of two colors meeting at x = 15.3: the color quadrics keep the edge where it
// is, the mean rule smears it; colors stay between the two.
TEST(Decimate, ColorQuadricsKeepAStripeEdgeSharpAndInventNoColor)
{
    TriMesh input = test::grid_mesh(41, 41);
    for (std::size_t i = 0; i < input.vertex_count(); ++i)
        input.colors[i] = input.positions[i].x() < 15.3f ? Rgb8{255, 0, 0} : Rgb8{0, 0, 255};
    double error[2] = {0, 0};
    for (const DecimateColor color : {DecimateColor::Quadric, DecimateColor::Mean})
    {
        TriMesh m = input;
        (void)mesh::decimate(m, {.faces = 400, .color = color, .color_boundary = false});
        EXPECT_LE(m.face_count(), 401u);
        for (const Rgb8 c : m.colors)
        {
            EXPECT_EQ(c.g, 0);
            EXPECT_NEAR(int(c.r) + int(c.b), 255, 2) << "between red and blue";
        }
        const auto r = mesh::compare_surfaces(input, m, {.samples = 50'000});
        EXPECT_LT(r.hausdorff, 1e-3) << "a plane stays a plane";
        error[color == DecimateColor::Mean] = r.color_error->mean;
    }
    EXPECT_LT(error[0], 0.5 * error[1]) << "quadric " << error[0] << " vs mean " << error[1];

    TriMesh one = input;
    one.colors.assign(one.vertex_count(), Rgb8{10, 200, 30});
    (void)mesh::decimate(one, {.ratio = 0.05});
    for (const Rgb8 c : one.colors)
        EXPECT_EQ(c, (Rgb8{10, 200, 30}));
}

// The red/blue plane with the thesis' mean color: the color-boundary cost alone keeps the edge.
TEST(Decimate, TheColorBoundaryCostKeepsAColorEdgeWithTheMeanColorRule)
{
    TriMesh input = test::grid_mesh(41, 41);
    for (std::size_t i = 0; i < input.vertex_count(); ++i)
        input.colors[i] = input.positions[i].x() < 15.3f ? Rgb8{255, 0, 0} : Rgb8{0, 0, 255};
    double error[2] = {0, 0};
    for (const bool boundary : {true, false})
    {
        TriMesh m = input;
        const auto r = mesh::decimate(
            m, {.faces = 400, .color = DecimateColor::Mean, .color_boundary = boundary});
        EXPECT_NEAR(double(m.face_count()), 400.0, 1.0);
        if (boundary)
        {
            EXPECT_EQ(r.stats.boundary_collapses, 0u) << "400 faces need no collapse across";
            for (const Rgb8 c : m.colors) // only red with red and blue with blue merged
                EXPECT_TRUE(c == (Rgb8{255, 0, 0}) || c == (Rgb8{0, 0, 255}));
        }
        error[boundary] = mesh::compare_surfaces(input, m, {.samples = 50'000}).color_error->mean;
    }
    EXPECT_LT(error[1], 0.25 * error[0]) << "with " << error[1] << " without " << error[0];
}

// A boundary known only from the scan (the flags): one color, the flagged column x = 20 stays
// where it is, its vertices merge along it but not with their neighbours (the mean color rule,
// which the cost is for).
TEST(Decimate, FlaggedScanBoundaryPointsStayOnTheirLine)
{
    TriMesh input = test::grid_mesh(41, 41);
    input.colors.assign(input.vertex_count(), Rgb8{90, 90, 90});
    input.flags.assign(input.vertex_count(), 0);
    for (std::size_t i = 0; i < input.vertex_count(); ++i)
        if (input.positions[i].x() == 20.0f)
            input.flags[i] = vertex_flag::color_boundary;
    std::size_t flagged[2] = {0, 0}, off_line[2] = {0, 0};
    for (const bool boundary : {true, false})
    {
        TriMesh m = input;
        (void)mesh::decimate(
            m, {.faces = 200, .color = DecimateColor::Mean, .color_boundary = boundary});
        ASSERT_EQ(m.flags.size(), m.vertex_count());
        for (std::size_t i = 0; i < m.vertex_count(); ++i)
            if (m.flags[i] & vertex_flag::color_boundary)
            {
                ++flagged[boundary];
                off_line[boundary] += std::abs(m.positions[i].x() - 20.0f) > 1e-4f;
            }
    }
    EXPECT_GE(flagged[1], 4u) << "the column's two border ends and points between";
    EXPECT_EQ(off_line[1], 0u) << flagged[1] << " flagged";
    EXPECT_GT(off_line[0], 0u) << "without the cost the column's points move off it (" << flagged[0]
                               << " flagged)";
}

TEST(Decimate, TinyDegenerateNonManifoldAndColorlessInputsAreHandled)
{
    TriMesh one;
    one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    one.faces = {{0, 1, 2}};
    TriMesh m = one;
    EXPECT_NO_THROW((void)mesh::decimate(m, {.faces = 1}));
    EXPECT_EQ(m.face_count(), 1u);
    m = one;
    (void)mesh::decimate(m, {.ratio = 0.01});
    EXPECT_EQ(m.face_count(), 1u) << "one face is the least a ratio leaves";

    // A grid with a third face on the inner edge 13-26 (non-manifold), a degenerate face and no
    // colors: the odd faces are kept as they came, their vertices locked.
    TriMesh odd = bumpy_grid(12);
    odd.colors.clear();
    odd.positions.emplace_back(0.5f, -1.0f, 1.0f);
    const auto apex = static_cast<std::uint32_t>(odd.positions.size() - 1);
    odd.faces.push_back({13, 26, apex});
    odd.faces.push_back({5, 5, 6});
    const TriMesh before = odd;
    const auto r = mesh::decimate(odd, {.ratio = 0.2});
    EXPECT_EQ(r.stats.kept_faces, 4u); // the three faces on edge 13-26, and 5-5-6
    EXPECT_GE(r.stats.locked_vertices, 7u);
    bool apex_face = false;
    for (const Face& f : odd.faces)
        for (const std::uint32_t v : f)
            apex_face = apex_face || odd.positions[v] == before.positions[apex];
    EXPECT_TRUE(apex_face) << "the non-manifold face is still there";
    for (const Vec3f& p : odd.positions)
        ASSERT_TRUE(p.allFinite());

    TriMesh none = one;
    EXPECT_THROW((void)mesh::decimate(none, {}), InvalidInput) << "no limit set";
    EXPECT_THROW((void)mesh::decimate(none, {.ratio = 2.0}), InvalidInput);
}

TEST(Decimate, ABowtieVertexAndAFlippedFaceAreLockedAndTheRestDecimated)
{
    // Two bumpy grids touching at one corner vertex (two fans there), and a third grid with one
    // face turned against its neighbours.
    TriMesh a = bumpy_grid(10), b = bumpy_grid(10), c = bumpy_grid(10);
    TriMesh m = a;
    const auto n = static_cast<std::uint32_t>(a.vertex_count());
    const std::uint32_t corner = n - 1; // a's last corner is b's first
    for (const Vec3f& p : b.positions)
        m.positions.push_back(p + a.positions[corner] - b.positions[0]);
    for (const Face& f : b.faces)
    {
        Face g = f;
        for (std::uint32_t& v : g)
            v = v == 0 ? corner : v + n;
        m.faces.push_back(g);
    }
    const auto base = static_cast<std::uint32_t>(m.vertex_count());
    for (const Vec3f& p : c.positions)
        m.positions.push_back(p + Vec3f(0, 30, 0)); // c, away from a and b
    for (const Face& f : c.faces)
        m.faces.push_back({f[0] + base, f[1] + base, f[2] + base});
    const std::size_t flipped = m.face_count() - c.face_count() / 2;
    std::swap(m.faces[flipped][1], m.faces[flipped][2]);
    const Face odd = m.faces[flipped];
    const Vec3f bowtie = m.positions[corner];
    m.colors.assign(m.vertex_count(), Rgb8{90, 160, 40});

    const std::size_t before = m.face_count();
    const auto r = mesh::decimate(m, {.ratio = 0.3});
    EXPECT_EQ(r.stats.kept_faces, 4u) << "the flipped face and the three whose edges it repeats";
    EXPECT_EQ(r.stats.locked_vertices, 7u) << "their six corners and the bowtie";
    EXPECT_LT(m.face_count(), before / 2);
    const Vec3f shift(0, 30, 0);
    const std::array<Vec3f, 3> odd_at{c.positions[odd[0] - base] + shift,
                                      c.positions[odd[1] - base] + shift,
                                      c.positions[odd[2] - base] + shift};
    bool corner_kept = false, odd_kept = false;
    for (const Vec3f& p : m.positions)
        corner_kept = corner_kept || p == bowtie;
    for (const Face& f : m.faces)
        odd_kept = odd_kept || std::array<Vec3f, 3>{m.positions[f[0]], m.positions[f[1]],
                                                    m.positions[f[2]]} == odd_at;
    EXPECT_TRUE(corner_kept) << "the bowtie vertex does not move";
    EXPECT_TRUE(odd_kept) << "the flipped face is still there, as it came";
}

// The edges of a mesh that one face only holds.
std::size_t border_edges(const TriMesh& m)
{
    std::set<std::pair<std::uint32_t, std::uint32_t>> directed;
    for (const Face& f : m.faces)
        for (int k = 0; k < 3; ++k)
            directed.emplace(f[k], f[(k + 1) % 3]);
    std::size_t n = 0;
    for (const auto& [a, b] : directed)
        n += directed.count({b, a}) == 0;
    return n;
}

TEST(Decimate, PairDistanceZipsACrackFromItsTipAndNothingElse)
{
    // A 12 x 12 grid slit along column 6 from row 5 to its top border: the right side's copies
    // of the column, 0.05 to the right, the tip (row 4) shared.
    TriMesh m = test::grid_mesh(12, 12);
    const std::uint32_t cols = 12;
    std::vector<std::uint32_t> copy(m.vertex_count(), kNoIndex);
    for (std::uint32_t r = 5; r < 12; ++r)
    {
        copy[r * cols + 6] = static_cast<std::uint32_t>(m.vertex_count());
        m.positions.push_back(m.positions[r * cols + 6] + Vec3f(0.05f, 0, 0));
        m.colors.push_back(m.colors[r * cols + 6]);
    }
    for (std::size_t f = 0; f < m.face_count(); ++f)
    {
        const bool right = std::max({m.positions[m.faces[f][0]].x(), m.positions[m.faces[f][1]].x(),
                                     m.positions[m.faces[f][2]].x()}) > 6.5f;
        for (std::uint32_t& v : m.faces[f])
            if (right && copy[v] != kNoIndex)
                v = copy[v];
    }
    ASSERT_EQ(border_edges(m), 44u + 14u) << "the square's border and both sides of the slit";

    TriMesh wide = m; // a gap wider than the pair distance stays
    auto r = mesh::decimate(
        wide, {.faces = static_cast<std::uint32_t>(m.face_count()), .pair_distance = 0.04});
    EXPECT_EQ(r.stats.zipped_pairs, 0u);
    EXPECT_EQ(border_edges(wide), 58u);

    TriMesh zipped = m;
    r = mesh::decimate(zipped,
                       {.faces = static_cast<std::uint32_t>(m.face_count()), .pair_distance = 0.1});
    EXPECT_EQ(r.stats.zipped_pairs, 7u);
    EXPECT_EQ(zipped.face_count(), m.face_count()) << "zipping removes no face";
    EXPECT_EQ(zipped.vertex_count(), 144u);
    EXPECT_EQ(border_edges(zipped), 44u) << "the slit is closed";
    expect_manifold(zipped, 1);
    std::size_t midpoints = 0;
    for (const Vec3f& p : zipped.positions)
        midpoints += p.y() >= 5.0f && std::abs(p.x() - 6.025f) < 1e-4f;
    EXPECT_EQ(midpoints, 7u) << "each pair met half way";

    // Then decimated across the closed seam, still one manifold piece with one border.
    TriMesh both = m;
    r = mesh::decimate(both, {.ratio = 0.3, .pair_distance = 0.1});
    EXPECT_EQ(r.stats.zipped_pairs, 7u);
    expect_manifold(both, 1);
}

TEST(Decimate, AnOpenGridCutFarBelowItsBorderStaysAManifoldAndValid)
{
    // 1,800 faces to 20: most border vertices must go by border collapses (one face each).
    TriMesh m = bumpy_grid(31);
    const auto r = mesh::decimate(m, {.faces = 20});
    EXPECT_NO_THROW(validate(m));
    EXPECT_LE(m.face_count(), 200u) << "refusals must not end it early";
    EXPECT_GT(r.stats.collapses, 700u);
    expect_manifold(m, 1);
}

TEST(Decimate, SameResultForAnyThreadCount)
{
    const TriMesh input = noisy_colored_sphere(4);
    TriMesh a = input, b = input;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        (void)mesh::decimate(a, {.ratio = 0.2});
    }
    (void)mesh::decimate(b, {.ratio = 0.2});
    EXPECT_EQ(a.faces, b.faces);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.colors, b.colors);

    // A larger open mesh, the mean rule and crack zipping.
    const TriMesh grid = bumpy_grid(120); // 28,322 faces
    TriMesh c = grid, d = grid;
    const DecimateParams p{.ratio = 0.1, .pair_distance = 0.3, .color = DecimateColor::Mean};
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        (void)mesh::decimate(c, p);
    }
    (void)mesh::decimate(d, p);
    EXPECT_EQ(c.faces, d.faces);
    EXPECT_EQ(c.positions, d.positions);
    EXPECT_EQ(c.colors, d.colors);
}

} // namespace
} // namespace colorsurf
