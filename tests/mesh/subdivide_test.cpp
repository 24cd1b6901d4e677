// SPDX-License-Identifier: MIT
// Tests of mesh/subdivide.h (SPEC §9): curved points on the sphere the normals describe, flat
// stays flat, x4 faces, one new vertex per edge, colors interpolated, closed and manifold kept.
#include "colorsurf/core/error.h"
#include "colorsurf/mesh/adjacency.h"
#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/subdivide.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/synth/synth.h"
#include "support/mesh_fixtures.h"

#include <cmath>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <vector>

namespace colorsurf
{
namespace
{

using mesh::SubdivideMethod;

// The coarse icosphere with its exact normals and a color per vertex from its position.
TriMesh coarse_sphere()
{
    TriMesh m = test::icosphere(1);
    m.normals = m.positions;
    for (const Vec3f& p : m.positions)
        m.colors.push_back({std::uint8_t(128 + 100 * p.x()), std::uint8_t(128 + 100 * p.y()),
                            std::uint8_t(128 + 100 * p.z())});
    return m;
}

double area(const TriMesh& m)
{
    double sum = 0.0;
    for (const Face& f : m.faces)
        sum += 0.5 * double((m.positions[f[1]] - m.positions[f[0]])
                                .cross(m.positions[f[2]] - m.positions[f[0]])
                                .norm());
    return sum;
}

double max_radius_error(const TriMesh& m, std::size_t from)
{
    double e = 0.0;
    for (std::size_t i = from; i < m.vertex_count(); ++i)
        e = std::max(e, std::abs(double(m.positions[i].norm()) - 1.0));
    return e;
}

std::size_t border_and_bad_edges(const TriMesh& m)
{
    const auto adj = mesh::build_adjacency(m.faces, m.vertex_count());
    std::size_t bad = 0;
    for (const auto c : adj.faces_on_edge)
        bad += c != 2;
    return bad;
}

TEST(Subdivide, CurvedPointsLieOnTheSphereFarCloserThanMidpoints)
{
    const TriMesh sphere = coarse_sphere();
    TriMesh curved = sphere, midpoint = sphere;
    (void)mesh::subdivide(curved, {.method = SubdivideMethod::Curved});
    (void)mesh::subdivide(midpoint, {.method = SubdivideMethod::Midpoint});
    const double curved_error = max_radius_error(curved, sphere.vertex_count());
    const double midpoint_error = max_radius_error(midpoint, sphere.vertex_count());
    EXPECT_LT(curved_error, 1e-5);
    EXPECT_GT(midpoint_error, 0.02);
    EXPECT_LT(curved_error, 0.01 * midpoint_error);
}

// Scan normals are noisy: a curved point must stay near its edge whatever they say (the first
// sample processed mesh showed spikes where normals disagreed with their edge).
// Issue 26: on a decimated noisy scan the vertex normals are noisy, and the curved lift must not
// invent surface (it added 11 % to the area and 70 % more folds than the midpoints): no more
// than 5 % more area than midpoint subdivision, no more than 1.5 x its folds.
TEST(Subdivide, CurvedInventsNoSurfaceWhereNormalsAreNoisy)
{
    const synth::SynthParams sp{
        .object = synth::SynthObject::Vase, .mode = ScanMode::Rotating, .noise = 0.3};
    TriMesh decimated = mesh::triangulate_scan(synth::synthesize(sp).cloud).mesh;
    (void)mesh::decimate(decimated, {.ratio = 0.1});
    decimated.normals.clear(); // the ones subdivide computes, as from a file without normals
    TriMesh curved = decimated, midpoint = decimated;
    (void)mesh::subdivide(curved, {.method = SubdivideMethod::Curved});
    (void)mesh::subdivide(midpoint, {.method = SubdivideMethod::Midpoint});
    ASSERT_GT(test::folds(midpoint), 50u) << "noisy enough to fold";
    EXPECT_LE(area(curved), 1.05 * area(midpoint));
    EXPECT_LE(double(test::folds(curved)), 1.5 * double(test::folds(midpoint)));
}

TEST(Subdivide, CurvedPointsStayNearTheirEdgeWhenNormalsDisagree)
{
    TriMesh m;
    m.positions = {Vec3f(0, 0, 0), Vec3f(2, 0, 0), Vec3f(1, 1, 0)};
    m.faces = {{0, 1, 2}};
    const float c = std::cos(1.2f), s = std::sin(1.2f); // normals ~137 degrees apart
    for (const auto& normals :
         {std::vector<Vec3f>{{-s, 0, c}, {s, 0, c}, {0, 0, 1}},              // a crease: midpoint
          std::vector<Vec3f>{{-0.6f, 0, 0.8f}, {0.6f, 0, 0.8f}, {0, 0, 1}},  // 74 degrees
          std::vector<Vec3f>{{0, 0.8f, 0.6f}, {0, -0.8f, 0.6f}, {0, 0, 1}}}) // twisted
    {
        TriMesh t = m;
        t.normals = normals;
        (void)mesh::subdivide(t, {.method = SubdivideMethod::Curved});
        for (std::size_t i = 3; i < t.vertex_count(); ++i)
        {
            // Within a quarter of the longest edge (2.83) of the face's plane.
            EXPECT_LE(std::abs(t.positions[i].z()), 0.25f * 2.83f) << i;
            ASSERT_TRUE(t.positions[i].allFinite());
        }
    }
}

TEST(Subdivide, EveryEdgeStepMultipliesFacesByFourWithOneVertexPerEdgeClosedStaysClosed)
{
    for (const SubdivideMethod method :
         {SubdivideMethod::Curved, SubdivideMethod::Loop, SubdivideMethod::Midpoint})
    {
        TriMesh m = coarse_sphere();
        const std::size_t faces = m.face_count(), vertices = m.vertex_count();
        const std::size_t edges = faces * 3 / 2;
        const auto r = mesh::subdivide(m, {.method = method, .steps = 2});
        EXPECT_EQ(m.face_count(), faces * 16) << to_word(method);
        // Step 1 adds one vertex per edge (an edge shared by two faces gets one), step 2 the
        // edges of the 4x mesh: V + E + (2E + 3F).
        EXPECT_EQ(m.vertex_count(), vertices + edges + (2 * edges + 3 * faces)) << to_word(method);
        EXPECT_EQ(border_and_bad_edges(m), 0u) << "closed and manifold";
        EXPECT_EQ(r.stats.faces_1to4, faces + 4 * faces);
        EXPECT_EQ(m.colors.size(), m.vertex_count());
        EXPECT_EQ(m.normals.size(), m.vertex_count());
        for (const Vec3f& p : m.positions)
            ASSERT_TRUE(p.allFinite());
    }
}

TEST(Subdivide, NewColorsAreTheEndpointMeansOrLoopsWeights)
{
    TriMesh m;
    // Two triangles sharing edge 0-1; opposite corners 2 and 3.
    m.positions = {Vec3f(0, 0, 0), Vec3f(2, 0, 0), Vec3f(1, 1, 0), Vec3f(1, -1, 0)};
    m.colors = {{0, 0, 0}, {200, 100, 40}, {80, 0, 0}, {0, 80, 0}};
    m.faces = {{0, 1, 2}, {1, 0, 3}};
    for (const SubdivideMethod method :
         {SubdivideMethod::Curved, SubdivideMethod::Midpoint, SubdivideMethod::Loop})
    {
        TriMesh s = m;
        (void)mesh::subdivide(s, {.method = method});
        // The new vertex of edge 0-1 is the one at x = 1, y = 0 (flat mesh: every method).
        std::size_t found = 0;
        for (std::size_t i = 4; i < s.vertex_count(); ++i)
            if (std::abs(s.positions[i].y()) < 1e-6f)
            {
                ++found;
                EXPECT_NEAR(s.positions[i].x(), 1.0f, 1e-6f);
                EXPECT_EQ(s.positions[i].z(), 0.0f); // flat stays flat
                const Rgb8 c = s.colors[i];
                if (method == SubdivideMethod::Loop)
                    EXPECT_EQ(c, (Rgb8{85, 48, 15})) // 3/8 (a+b) + 1/8 (c+d)
                        << int(c.r) << " " << int(c.g) << " " << int(c.b);
                else
                    EXPECT_EQ(c, (Rgb8{100, 50, 20}));
            }
        EXPECT_EQ(found, 1u) << to_word(method);
        for (const Vec3f& p : s.positions)
            EXPECT_EQ(p.z(), 0.0f);
    }
}

TEST(Subdivide, MinEdgeSplitsOnlyLongEdgesWithoutTJunctions)
{
    TriMesh m = test::grid_mesh(4, 4);
    m.positions[15] = Vec3f(6, 6, 0); // stretch one corner: only its edges are long
    const std::size_t faces = m.face_count();
    const auto r = mesh::subdivide(m, {.method = SubdivideMethod::Midpoint, .min_edge = 1.5});
    EXPECT_GT(r.stats.split_edges, 0u);
    EXPECT_LT(r.stats.split_edges, 33u);
    EXPECT_GT(m.face_count(), faces);
    EXPECT_GT(r.stats.faces_1to2 + r.stats.faces_1to3, 0u);
    // No T-junction: every edge still has one or two faces and the border is one loop.
    const auto adj = mesh::build_adjacency(m.faces, m.vertex_count());
    for (const auto c : adj.faces_on_edge)
        EXPECT_TRUE(c == 1 || c == 2);
    std::size_t border = 0;
    for (const auto c : adj.faces_on_edge)
        border += c == 1;
    // Border edges split in two count twice; each undirected edge shows on two slots.
    EXPECT_EQ(border % 2, 0u);
}

TEST(Subdivide, DegenerateNonManifoldColorlessAndBadParameters)
{
    TriMesh m = test::grid_mesh(3, 3);
    m.colors.clear();
    m.positions.emplace_back(1.0f, 1.0f, 0.0f); // a copy: zero-area faces
    m.faces.push_back({4, 9, 5});
    m.faces.push_back({4, 4, 5});
    m.faces.push_back({0, 1, 4}); // edge 0-1 on two faces now, 0-4 on three
    for (const SubdivideMethod method :
         {SubdivideMethod::Curved, SubdivideMethod::Loop, SubdivideMethod::Midpoint})
    {
        TriMesh s = m;
        const auto r = mesh::subdivide(s, {.method = method});
        for (const Vec3f& p : s.positions)
            ASSERT_TRUE(p.allFinite()) << to_word(method);
        EXPECT_GE(r.stats.non_manifold_edges, 1u);
        EXPECT_TRUE(s.colors.empty());
    }
    EXPECT_THAT([] { (void)mesh::resolve({.method = SubdivideMethod::Loop, .min_edge = 1}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("min_edge")));
    EXPECT_THAT([] { (void)mesh::resolve({.steps = 0}); },
                testing::ThrowsMessage<InvalidInput>(testing::HasSubstr("SubdivideParams.steps")));
    TriMesh empty;
    EXPECT_NO_THROW((void)mesh::subdivide(empty, {}));
}

// Issue 27: `--steps 5` of a million faces, or `--steps 8` of a few thousand, ran into the
// allocator (exit 3) after minutes. The output is known before the first step: refused at once,
// naming the field, the mesh as it was.
TEST(Subdivide, Issue27_StepsThatWouldOutgrowWhatAMeshHoldsAreRefusedBeforeAnyWork)
{
    TriMesh m = test::grid_mesh(300, 300); // 178,802 faces: x65,536 is 5.9 billion vertices
    const TriMesh before = m;
    try
    {
        (void)mesh::subdivide(m, {.method = SubdivideMethod::Midpoint, .steps = 8});
        FAIL() << "no error";
    }
    catch (const TooLarge& e)
    {
        EXPECT_EQ(e.key(), "steps");
        EXPECT_THAT(e.what(), testing::StartsWith("SubdivideParams.steps: 8 would make 5.86 "
                                                  "billion vertices; a mesh indexes at most "
                                                  "4,294,967,295"));
    }
    EXPECT_EQ(m.positions, before.positions);
    EXPECT_EQ(m.faces, before.faces);
    // What fits is made: the same mesh, 4^2 as many faces.
    (void)mesh::subdivide(m, {.method = SubdivideMethod::Midpoint, .steps = 2});
    EXPECT_EQ(m.face_count(), 16 * before.face_count());
}

} // namespace
} // namespace colorsurf
