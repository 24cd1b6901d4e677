// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/spacing.h"
#include "colorsurf/io/io.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/synth/synth.h"
#include "support/mesh_fixtures.h"
#include "support/test_util.h"

#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <tbb/global_control.h>

namespace colorsurf::mesh
{
namespace
{

using test::grid_scan;

double longest_edge(const TriMesh& m)
{
    double longest = 0.0;
    for (const Face& f : m.faces)
        for (int k = 0; k < 3; ++k)
            longest =
                std::max(longest, double((m.positions[f[k]] - m.positions[f[(k + 1) % 3]]).norm()));
    return longest;
}

Vec3d face_normal(const TriMesh& m, const Face& f)
{
    const Vec3d a = m.positions[f[0]].cast<double>();
    return (m.positions[f[1]].cast<double>() - a).cross(m.positions[f[2]].cast<double>() - a);
}

ScanCloud without_sample_index(ScanCloud c)
{
    c.sample_index.clear();
    return c;
}

class FullGrid : public testing::TestWithParam<bool>
{
};

TEST_P(FullGrid, GivesTwoTrianglesPerCellConsistentlyOriented)
{
    const std::uint32_t rows = 37;
    const std::uint32_t cols = 23;
    ScanCloud cloud = grid_scan(cols, rows, /*sample_index=*/GetParam());
    // Jitter depth a little so diagonals are not all ties.
    for (std::size_t i = 0; i < cloud.size(); ++i)
        cloud.positions[i].y() = 0.01f * float((i * 7919) % 13) / 13.0f;
    const TriangulateResult r = triangulate_scan(cloud);
    EXPECT_EQ(r.mesh.face_count(), 2u * (rows - 1) * (cols - 1));
    EXPECT_EQ(r.stats.organized_strips, GetParam() ? cols - 1 : 0u);
    const MeshStats st = mesh_stats(r.mesh);
    EXPECT_TRUE(st.is_clean_manifold());
    EXPECT_EQ(st.boundary_loops, 1u);
    EXPECT_EQ(st.components, 1u);
    EXPECT_LE(longest_edge(r.mesh), std::sqrt(2.0) + 0.02); // cell diagonals
    // Translating: every face looks at the scanner on -y.
    for (const Face& f : r.mesh.faces)
        EXPECT_LT(face_normal(r.mesh, f).y(), 0.0);
    // Colors are the points' colors.
    EXPECT_EQ(r.mesh.colors, cloud.colors);
}

INSTANTIATE_TEST_SUITE_P(Triangulate, FullGrid, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& p)
                         { return p.param ? "Organized" : "Walk"; });

TEST(Triangulate, MissingGridSamplesLeaveHolesNotBridges)
{
    ScanCloud full = grid_scan(20, 30);
    // Drop samples 10..14 of line 8: a hole of 5 points.
    Keep keep(full.size(), 1);
    for (std::uint32_t i = 10; i < 15; ++i)
        keep[8 * 30 + i] = 0;
    const ScanCloud cloud = select_points(full, keep);
    for (bool organized : {true, false})
    {
        const TriangulateResult r = triangulate_scan(
            organized ? cloud : without_sample_index(cloud), {.organized = organized});
        const MeshStats st = mesh_stats(r.mesh);
        EXPECT_TRUE(st.is_clean_manifold()) << organized;
        EXPECT_EQ(st.boundary_loops, 2u) << organized; // the border and the hole
        // Never across the gap (line 8 jumps from sample 9 to 15); a grid cell is exact.
        EXPECT_LT(longest_edge(r.mesh), 6.0 - 1e-3) << organized;
        if (organized)
        {
            EXPECT_LE(longest_edge(r.mesh), std::sqrt(2.0) + 1e-5);
        }
    }
}

TEST(Triangulate, PtxGridWithMissingPointsMeshesCellByCell)
{
    // A 7-column × 9-row PTX scan of the plane y = 5 with some samples missing (0 0 0).
    const int cols = 7;
    const int rows = 9;
    auto missing = [](int c, int r) { return (c == 3 && r >= 2 && r <= 4) || (c == 5 && r == 7); };
    std::string ptx = std::to_string(cols) + "\n" + std::to_string(rows) +
                      "\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
    for (int c = 0; c < cols; ++c)
        for (int r = 0; r < rows; ++r)
            ptx += missing(c, r)
                       ? "0 0 0 0 0 0 0\n"
                       : std::to_string(c) + " 5 " + std::to_string(r) + " 0.5 200 10 10\n";
    test::TempDir dir;
    test::write_file(dir / "grid.ptx", ptx);
    const ScanCloud cloud = io::read_scan(dir / "grid.ptx");
    ASSERT_EQ(cloud.line_count(), std::size_t(cols));
    ASSERT_TRUE(cloud.has_sample_index());

    // Expected: per cell, 2 triangles with all four corners, 1 with three, else none.
    std::size_t expected = 0;
    for (int c = 0; c + 1 < cols; ++c)
        for (int r = 0; r + 1 < rows; ++r)
        {
            const int corners =
                !missing(c, r) + !missing(c, r + 1) + !missing(c + 1, r) + !missing(c + 1, r + 1);
            expected += corners == 4 ? 2 : corners == 3 ? 1 : 0;
        }
    const TriangulateResult r = triangulate_scan(cloud);
    EXPECT_EQ(r.stats.organized_strips, std::size_t(cols - 1));
    EXPECT_EQ(r.mesh.face_count(), expected);
    EXPECT_LE(longest_edge(r.mesh), std::sqrt(2.0) + 1e-5);
    const MeshStats st = mesh_stats(r.mesh);
    EXPECT_EQ(st.degenerate_faces, 0u);
    EXPECT_EQ(st.inconsistent_edges, 0u);
    // The scanner sits at the origin (PTX's own frame), in front of the plane at y = 5.
    for (const Face& f : r.mesh.faces)
        EXPECT_LT(face_normal(r.mesh, f).y(), 0.0);
}

TEST(Triangulate, ExplicitMaxEdgeIsNeverExceeded)
{
    ScanCloud cloud = grid_scan(30, 30, false);
    // Spread the lines unevenly: every fifth gap is wide.
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
        for (std::size_t i = cloud.line_offsets[k]; i < cloud.line_offsets[k + 1]; ++i)
            cloud.positions[i].x() = float(k + 3 * (k / 5));
    const TriangulateResult r = triangulate_scan(cloud, {.max_edge = 2.0});
    EXPECT_LE(longest_edge(r.mesh), 2.0);
    EXPECT_EQ(mesh_stats(r.mesh).components, 6u); // five-line bands, never bridged
}

TEST(Triangulate, ZigzagLinesStayConsistent)
{
    ScanCloud cloud = grid_scan(15, 25, false);
    // Reverse every other line, as a back-and-forth scanner records them.
    for (std::size_t k = 1; k < cloud.line_count(); k += 2)
    {
        std::reverse(cloud.positions.begin() + cloud.line_offsets[k],
                     cloud.positions.begin() + cloud.line_offsets[k + 1]);
        std::reverse(cloud.colors.begin() + cloud.line_offsets[k],
                     cloud.colors.begin() + cloud.line_offsets[k + 1]);
    }
    const TriangulateResult r = triangulate_scan(cloud);
    EXPECT_EQ(r.stats.reversed_lines, 14u);
    EXPECT_EQ(r.mesh.face_count(), 2u * 14 * 24);
    const MeshStats st = mesh_stats(r.mesh);
    EXPECT_TRUE(st.is_clean_manifold());
    for (const Face& f : r.mesh.faces)
        EXPECT_LT(face_normal(r.mesh, f).y(), 0.0);
}

TEST(Triangulate, StartsAtTheClosestPair)
{
    // Line 1 starts four samples later than line 0 and line 2.
    ScanCloud full = grid_scan(3, 20, false);
    Keep keep(full.size(), 1);
    for (std::uint32_t i = 0; i < 4; ++i)
        keep[20 + i] = 0;
    const ScanCloud cloud = select_points(full, keep);
    const TriangulateResult r = triangulate_scan(cloud, {.max_edge = 1.5});
    // Every cell of the shared range (2 × 15 per strip) and the corner triangle at its start
    // (p3, p4, q0) that is within the limit; nothing longer.
    EXPECT_EQ(r.mesh.face_count(), 2u * (2 * 15 + 1));
    EXPECT_LE(longest_edge(r.mesh), 1.5);
    EXPECT_TRUE(mesh_stats(r.mesh).is_clean_manifold());
}

TEST(Triangulate, DuplicatePointsMakeNoDegenerateTriangles)
{
    ScanCloud cloud = grid_scan(6, 10, false);
    // Duplicate some points in place (a scanner repeating a sample).
    ScanCloud dup;
    dup.mode = cloud.mode;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        for (std::size_t i = cloud.line_offsets[k]; i < cloud.line_offsets[k + 1]; ++i)
        {
            const int copies = (i % 4 == 1) ? 2 : 1;
            for (int c = 0; c < copies; ++c)
                dup.positions.push_back(cloud.positions[i]);
        }
        dup.end_line();
    }
    const TriangulateResult r = triangulate_scan(dup);
    const MeshStats st = mesh_stats(r.mesh);
    EXPECT_EQ(st.degenerate_faces, 0u);
    EXPECT_GT(r.stats.degenerate_skipped, 0u);
}

TEST(Triangulate, RotatingScanClosesIntoABandFacingOutwards)
{
    synth::SynthParams p;
    p.object = synth::SynthObject::Sphere;
    p.lines = 60;
    p.points_per_line = 80;
    const ScanCloud cloud = synth::synthesize(p).cloud;
    const TriangulateResult closed = triangulate_scan(cloud);
    const TriangulateResult open = triangulate_scan(cloud, {.closure = Closure::Open});
    EXPECT_TRUE(closed.stats.closed);
    EXPECT_FALSE(open.stats.closed);
    const MeshStats c = mesh_stats(closed.mesh);
    const MeshStats o = mesh_stats(open.mesh);
    EXPECT_TRUE(c.is_clean_manifold());
    EXPECT_TRUE(o.is_clean_manifold());
    // Closed: only the rims at the poles stay open; the seam strip adds the missing faces.
    EXPECT_EQ(c.boundary_loops, 2u);
    EXPECT_EQ(o.boundary_loops, 1u);
    EXPECT_GT(closed.mesh.face_count(), open.mesh.face_count());
    EXPECT_LT(c.boundary_edges, o.boundary_edges);
    // Outward: the sphere's centre is on the z axis at half its height.
    double centre_z = 0.0;
    for (const auto& q : cloud.positions)
        centre_z += q.z();
    centre_z /= double(cloud.size());
    for (const Face& f : closed.mesh.faces)
    {
        Vec3d centroid = Vec3d::Zero();
        for (auto v : f)
            centroid += closed.mesh.positions[v].cast<double>() / 3.0;
        centroid.z() -= centre_z;
        EXPECT_GT(face_normal(closed.mesh, f).dot(centroid), 0.0);
    }
}

TEST(Triangulate, TranslatingSynthScanFacesTheScanner)
{
    synth::SynthParams p;
    p.object = synth::SynthObject::Vase;
    p.mode = ScanMode::Translating;
    p.lines = 50;
    p.points_per_line = 120;
    const ScanCloud cloud = synth::synthesize(p).cloud;
    const TriangulateResult r = triangulate_scan(cloud);
    EXPECT_FALSE(r.stats.closed);
    const MeshStats st = mesh_stats(r.mesh);
    EXPECT_EQ(st.non_manifold_edges, 0u);
    EXPECT_EQ(st.inconsistent_edges, 0u);
    EXPECT_EQ(st.degenerate_faces, 0u);
    // Where the silhouette's gaps meet a point from both sides it may join two fans.
    EXPECT_LE(st.non_manifold_vertices, cloud.size() / 1000);
    double facing = 0.0;
    for (const Face& f : r.mesh.faces)
        facing += face_normal(r.mesh, f).normalized().y();
    EXPECT_LT(facing, -0.5 * double(r.mesh.face_count()));
}

// A laser range grid without a viewpoint (a Stanford range_grid in the object's frame) of a
// bowl seen from +z: outwards from the centroid is -z at the bowl's bottom, but the grid's own
// handedness knows the scanner's side.
TEST(Triangulate, ARangeGridWithoutAViewpointFacesItsScannerByItsHandedness)
{
    test::TempDir dir;
    test::write_file(dir / "bowl.ply", test::bowl_range_grid_ply(30, 40));
    const ScanCloud cloud = io::read_scan(dir / "bowl.ply");
    ASSERT_TRUE(cloud.has_sample_index());
    ASSERT_FALSE(scanner_position(cloud)) << "the object is about the origin";
    const TriangulateResult r = triangulate_scan(cloud);
    ASSERT_GT(r.mesh.face_count(), 1500u);
    double towards = 0.0, total = 0.0;
    for (const Face& f : r.mesh.faces)
    {
        const Vec3d n = face_normal(r.mesh, f); // twice the area
        total += n.norm();
        if (n.z() > 0.0)
            towards += n.norm();
    }
    EXPECT_GE(towards, 0.95 * total) << "share of the area facing the scanner at +z";
    EXPECT_EQ(r.stats.orientation.rfind("guess: ", 0), 0u) << r.stats.orientation;
    EXPECT_NE(r.stats.orientation.find("handedness"), std::string::npos) << r.stats.orientation;

    // The rules that know the scanner's side say so, without "guess".
    EXPECT_EQ(triangulate_scan(cloud, {.viewpoint = Vec3d(0, 0, 5)}).stats.orientation,
              "viewpoint");
    synth::SynthParams p;
    p.mode = ScanMode::Translating;
    p.lines = 10;
    p.points_per_line = 20;
    EXPECT_EQ(
        triangulate_scan(synth::synthesize(p).cloud).stats.orientation.rfind("translating", 0), 0u);
    p.mode = ScanMode::Rotating;
    EXPECT_EQ(triangulate_scan(synth::synthesize(p).cloud).stats.orientation.rfind("rotating", 0),
              0u);
    // Without sample indices there is no grid to ask: outwards, a guess.
    EXPECT_EQ(
        triangulate_scan(without_sample_index(cloud)).stats.orientation.rfind("guess: out", 0), 0u);
}

TEST(Triangulate, SameFacesForAnyThreadCount)
{
    synth::SynthParams p;
    p.lines = 200;
    p.points_per_line = 300;
    p.noise = 0.05;
    const ScanCloud cloud = synth::synthesize(p).cloud;
    std::vector<Face> one;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = triangulate_scan(cloud).mesh.faces;
    }
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    EXPECT_EQ(triangulate_scan(cloud).mesh.faces, one);
}

TEST(Triangulate, RejectsUnorganizedCloudsAndBadParams)
{
    ScanCloud one = grid_scan(1, 10, false);
    EXPECT_THROW((void)triangulate_scan(one), InvalidInput);
    EXPECT_THROW((void)triangulate_scan(grid_scan(3, 3), {.max_edge = -1.0}), InvalidInput);
    EXPECT_THROW((void)triangulate_scan(grid_scan(3, 3), {.max_edge = NAN}), InvalidInput);
}

TEST(Triangulate, CancelStops)
{
    const ScanCloud cloud = grid_scan(10, 10);
    Progress progress;
    progress.cancel();
    EXPECT_THROW((void)triangulate_scan(cloud, {}, &progress), Cancelled);
}

// Issue 27: "any unit". The same scan meshed to the same faces at sizes 1e-9 to 1e12 but to none
// at 1e-12 and 1e15 (every triangle "degenerate": fourth powers of its edges out of float's
// range), with a warning that blamed the edge limit; at 1e±25 the line breaks and the edge limit
// failed the same way. The faces at sizes across float's range are those at size 1.
TEST(Triangulate, Issue27_TheSameScanMeshesToTheSameFacesInAnyUnit)
{
    synth::SynthParams sp;
    sp.object = synth::SynthObject::FlowerPot; // a step in the profile: line breaks
    sp.lines = 40;
    sp.points_per_line = 200;
    sp.platform = true; // a jump between the object and the platform
    sp.spike_rate = 0.01;
    sp.broken_lines = 3;
    sp.size = 1.0;
    const TriangulateResult unit = triangulate_scan(synth::synthesize(sp).cloud);
    ASSERT_GT(unit.stats.break_skipped, 0u);
    ASSERT_GT(unit.mesh.face_count(), 10'000u);
    // The scan synthesized at each size (its floats round differently, so a diagonal between
    // two nearly equal ones may go the other way: the counts agree).
    for (const double size : {1e-35, 1e-25, 1e-12, 1e-9, 1e12, 1e15, 1e25, 1e35})
    {
        SCOPED_TRACE(size);
        sp.size = size;
        const ScanCloud cloud = synth::synthesize(sp).cloud;
        const TriangulateResult r = triangulate_scan(cloud);
        EXPECT_EQ(r.mesh.face_count(), unit.mesh.face_count());
        EXPECT_EQ(r.stats.break_skipped, unit.stats.break_skipped);
        EXPECT_EQ(r.stats.long_edge_skipped, unit.stats.long_edge_skipped);
        EXPECT_EQ(r.stats.degenerate_skipped, unit.stats.degenerate_skipped);
        EXPECT_EQ(r.mesh.positions, cloud.positions) << "vertex i is point i, as it was";
        EXPECT_NEAR(r.stats.max_edge_across / size, unit.stats.max_edge_across, 1e-4);
        // An edge limit in the scan's unit works in it.
        const TriangulateResult tight = triangulate_scan(cloud, {.max_edge = 1e-3 * size});
        EXPECT_EQ(tight.mesh.face_count(), 0u);
    }
    // The same floats times a power of two: the same faces, one for one.
    sp.size = 1.0;
    const ScanCloud one = synth::synthesize(sp).cloud;
    for (const int exponent : {-100, -40, 40, 100})
    {
        SCOPED_TRACE(exponent);
        const ScanCloud cloud = scaled(one, std::ldexp(1.0, exponent));
        EXPECT_EQ(triangulate_scan(cloud).mesh.faces, unit.mesh.faces);
    }
}

} // namespace
} // namespace colorsurf::mesh

namespace colorsurf::mesh
{
namespace
{

class SimplifiedRuns : public testing::TestWithParam<bool>
{
};

TEST_P(SimplifiedRuns, AreBridgedWhileRealGapsStayOpen)
{
    // A plane scanned in 20 lines of 60 samples; line 8 misses samples 20..29 (a real hole).
    const bool organized = GetParam();
    ScanCloud full = grid_scan(20, 60, organized);
    Keep holes(full.size(), 1);
    for (std::uint32_t i = 20; i < 30; ++i)
        holes[8 * 60 + i] = 0;
    ScanCloud raw = select_points(full, holes);
    ensure_line_breaks(raw);
    // What a simplifier does on a plane: it keeps a few points of each line, the ends, and
    // here none of those next to the hole.
    Keep keep(raw.size(), 0);
    for (std::size_t k = 0; k < raw.line_count(); ++k)
    {
        const auto [b, e] = raw.line_range(k);
        for (std::size_t i = b; i < e; ++i)
            keep[i] = i == b || i + 1 == e || (i - b) % (7 + k % 5) == 0;
    }
    const ScanCloud simplified = select_points(raw, keep);
    ASSERT_LT(simplified.size(), raw.size() / 4);

    const TriangulateResult r = triangulate_scan(simplified);
    const MeshStats st = mesh_stats(r.mesh);
    EXPECT_TRUE(st.is_clean_manifold());
    EXPECT_EQ(st.boundary_loops, 2u) << "the border and the real hole, no other";
    EXPECT_EQ(r.stats.organized_strips, 0u) << "simplified lines are no grid columns";
    // The plane is 19 × 59; the hole takes at most the two strips of line 8 over the missing
    // samples (11) and the runs the simplifier removed beside them (< 12 each side), and some
    // area of them stays open.
    EXPECT_GT(st.area, 19.0 * 59.0 - 2.0 * (11.0 + 2.0 * 12.0));
    EXPECT_LT(st.area, 19.0 * 59.0 - 1.0);
    EXPECT_EQ(test::folds(r.mesh), 0u);
}

INSTANTIATE_TEST_SUITE_P(Triangulate, SimplifiedRuns, testing::Bool(),
                         [](const testing::TestParamInfo<bool>& p)
                         { return p.param ? "SampleIndex" : "Geometry"; });

TEST(Triangulate, RawGridWithBreaksIsStitchedByCell)
{
    ScanCloud full = grid_scan(10, 30);
    Keep keep(full.size(), 1);
    for (std::uint32_t i = 5; i < 8; ++i)
        keep[4 * 30 + i] = 0;
    ScanCloud cloud = select_points(full, keep);
    ensure_line_breaks(cloud);
    const TriangulateResult r = triangulate_scan(cloud);
    EXPECT_EQ(r.stats.organized_strips, 9u) << "a missing run is a break, not a simplification";
    EXPECT_LE(longest_edge(r.mesh), std::sqrt(2.0) + 1e-5);
}

TEST(Triangulate, StrayLinesAreNotStitchedNorClosedOnTheSeam)
{
    // The built-in sample's shape: a rotating scan with short stray lines appended last.
    synth::SynthParams p{.object = synth::SynthObject::Vase,
                         .mode = ScanMode::Rotating,
                         .lines = 90,
                         .points_per_line = 120,
                         .noise = 0.02,
                         .broken_lines = 4,
                         .seed = 7};
    const synth::SynthResult s = synth::synthesize(p);
    const TriangulateResult r = triangulate_scan(s.cloud);
    EXPECT_TRUE(r.stats.closed);
    EXPECT_EQ(r.stats.stray_lines, s.truth.broken_lines.size());
    EXPECT_EQ(r.stats.strips, std::size_t(p.lines));
    for (std::uint32_t k : s.truth.broken_lines)
    {
        const auto [b, e] = s.cloud.line_range(k);
        for (const Face& f : r.mesh.faces)
            for (std::uint32_t v : f)
                ASSERT_FALSE(v >= b && v < e) << "stray line " << k << " stitched";
    }
    EXPECT_EQ(test::folds(r.mesh), 0u);
}

} // namespace
} // namespace colorsurf::mesh
