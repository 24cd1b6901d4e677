// SPDX-License-Identifier: MIT
// The main job on data as ugly as real scans (issue 9): depth-camera frames whose spacing and
// noise grow with range, quantized depth, dropouts and spikes; laser scans with dropouts and
// stray lines. Measured as ../shared/tools measures them: coverage = the sum of |solid angle|
// of the faces seen from the sensor, against the raw mesh of the same frame.
#include "colorsurf/core/half_edge_mesh.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/pipeline/job_file.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/pipeline/steps/decimate.h"
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/pipeline/synth.h"
#include "colorsurf/scan/smooth.h"
#include "colorsurf/scan/spikes.h"
#include "colorsurf/synth/depth_frame.h"
#include "colorsurf/synth/synth.h"
#include "support/mesh_fixtures.h"

#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <random>

namespace colorsurf
{
namespace
{

// Σ |solid angle| of the faces seen from `eye` (Van Oosterom & Strackee).
double coverage(const std::vector<Vec3f>& positions, const std::vector<Face>& faces,
                const Vec3d& eye)
{
    double sum = 0.0;
    for (const Face& f : faces)
    {
        const Vec3d a = positions[f[0]].cast<double>() - eye;
        const Vec3d b = positions[f[1]].cast<double>() - eye;
        const Vec3d c = positions[f[2]].cast<double>() - eye;
        const double la = a.norm(), lb = b.norm(), lc = c.norm();
        const double num = a.dot(b.cross(c));
        const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        sum += std::abs(2.0 * std::atan2(num, den));
    }
    return sum;
}

std::size_t boundary_loops(const std::vector<Vec3f>& positions, const std::vector<Face>& faces)
{
    TriMesh m;
    m.positions = positions;
    m.faces = faces;
    return mesh::mesh_stats(m).boundary_loops;
}

// The full grid mesh of a synthetic frame, as ../shared/tools/gridref.py makes it: every cell
// of four valid pixels as two triangles, edges at most `limit` x the range.
std::vector<Face> full_grid_mesh(const ScanCloud& frame, const synth::DepthFrameParams& p,
                                 double limit = 0.05)
{
    const double f = synth::depth_frame_focal_length(p);
    const double cy = 0.5 * (p.height - 1.0);
    std::vector<std::uint32_t> at(std::size_t{p.width} * p.height, kNoIndex);
    for (std::size_t i = 0; i < frame.size(); ++i)
    {
        const Vec3f& q = frame.positions[i];
        const auto row = std::size_t(std::lround(cy + f * q.y() / q.z()));
        at[row * p.width + frame.sample_index[i]] = std::uint32_t(i);
    }
    std::vector<Face> faces;
    auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c)
    {
        if (a == kNoIndex || b == kNoIndex || c == kNoIndex)
            return;
        const Vec3f &pa = frame.positions[a], &pb = frame.positions[b], &pc = frame.positions[c];
        const double range = std::min({pa.norm(), pb.norm(), pc.norm()});
        const double longest = std::max({(pa - pb).norm(), (pb - pc).norm(), (pc - pa).norm()});
        if (longest <= limit * range)
            faces.push_back({a, b, c});
    };
    for (std::size_t row = 0; row + 1 < p.height; ++row)
        for (std::size_t col = 0; col + 1 < p.width; ++col)
        {
            const std::uint32_t a = at[row * p.width + col], b = at[row * p.width + col + 1];
            const std::uint32_t c = at[(row + 1) * p.width + col];
            const std::uint32_t d = at[(row + 1) * p.width + col + 1];
            add(a, c, b);
            add(b, c, d);
        }
    return faces;
}

// Curtains across occluding edges, by the ground truth: faces whose centroid lies in the air,
// farther from the scene than noise and quantization put any point (6 units of
// max(sigma(z), q(z), 3 mm), as the frame's spikes are placed).
double curtain_share(const std::vector<Vec3f>& pos, const std::vector<Face>& faces,
                     const synth::DepthFrameParams& p)
{
    std::size_t n = 0;
    for (const Face& f : faces)
    {
        const Vec3d c = ((pos[f[0]] + pos[f[1]] + pos[f[2]]) / 3.0f).cast<double>();
        const double z = c.z();
        const double unit = std::max({p.noise * synth::kDepthNoiseAt1m * z * z,
                                      p.quantization * synth::kDepthStepAt1m * z * z, 0.003});
        n += synth::depth_frame_surface_distance(p, c) > 6.0 * unit;
    }
    return double(n) / double(std::max<std::size_t>(1, faces.size()));
}

// Issue 26: a depth step of one or two quantization levels is surface, not a break: the mesh of
// a quantized frame covers its full grid mesh with no more hole loops than twice the grid's
// (+ 10), without curtains. Quantization 2: steps of several levels; white noise as before.
TEST(DepthFrame, MeshHasNoHolesAtDepthSteps)
{
    for (const synth::DepthFrameParams& p :
         {synth::DepthFrameParams{.seed = 1},
          synth::DepthFrameParams{.quantization = 2.0, .dropouts = 0.05, .seed = 2},
          synth::DepthFrameParams{.noise_correlation = 0.0, .seed = 3},
          // clean (no noise, no quantization): edges and spikes alone make no depth noise
          synth::DepthFrameParams{.noise = 0.0, .quantization = 0.0, .seed = 4}})
    {
        const ScanCloud frame = synth::synthesize_depth_frame(p).cloud;
        const std::vector<Face> grid = full_grid_mesh(frame, p);
        const std::vector<Face> mesh = mesh::triangulate_scan(frame).mesh.faces;
        const double grid_cover = coverage(frame.positions, grid, Vec3d::Zero());
        EXPECT_GE(coverage(frame.positions, mesh, Vec3d::Zero()), 0.995 * grid_cover)
            << "seed " << p.seed;
        // the measure sees curtains: the grid with no edge limit has them
        EXPECT_GT(curtain_share(frame.positions, full_grid_mesh(frame, p, 1e9), p), 0.001);
        EXPECT_LE(boundary_loops(frame.positions, mesh),
                  2 * boundary_loops(frame.positions, grid) + 10)
            << "seed " << p.seed;
        EXPECT_LE(curtain_share(frame.positions, mesh, p), 0.001)
            << "seed " << p.seed << ", grid's " << curtain_share(frame.positions, grid, p);
    }
}

struct Outcome
{
    double coverage;    ///< of the processed mesh over the raw mesh's
    double loops;       ///< boundary loops, processed over raw
    double points_kept; ///< processed points over input points
};

Outcome process_against_raw(const ScanCloud& scan, const Vec3d& eye)
{
    const mesh::TriangulateResult raw = mesh::triangulate_scan(scan);
    const pipeline::JobResult job = pipeline::run_job(scan);
    const double raw_cover = coverage(scan.positions, raw.mesh.faces, eye);
    const double raw_loops =
        double(std::max<std::size_t>(1, boundary_loops(scan.positions, raw.mesh.faces)));
    return {coverage(job.cloud.positions, job.faces, eye) / raw_cover,
            double(boundary_loops(job.cloud.positions, job.faces)) / raw_loops,
            double(job.cloud.size()) / double(scan.size())};
}

class DepthFrames : public testing::TestWithParam<synth::DepthFrameParams>
{
};

// Issue 9: the default job covers >= 98 % of the raw mesh's view with no more than 1.5 x its
// boundary loops, keeping <= 1/3 of the points.
TEST_P(DepthFrames, DefaultProcessIsWholeLightAndFaithful)
{
    const synth::SynthResult frame = synth::synthesize_depth_frame(GetParam());
    const Outcome o = process_against_raw(frame.cloud, Vec3d::Zero());
    EXPECT_GE(o.coverage, 0.98);
    EXPECT_LE(o.loops, 1.5);
    EXPECT_LE(o.points_kept, 1.0 / 3.0);
}

INSTANTIATE_TEST_SUITE_P(
    Job, DepthFrames,
    testing::Values(
        synth::DepthFrameParams{.spike_rate = 0.002, .seed = 1},
        synth::DepthFrameParams{
            .width = 320, .height = 240, .dropouts = 0.05, .spike_rate = 0.004, .seed = 2},
        synth::DepthFrameParams{.noise = 1.5, .quantization = 1.5, .seed = 3}));

// Faces whose back the sensor at the origin sees.
std::size_t back_facing(const TriMesh& m)
{
    std::size_t n = 0;
    for (const Face& f : m.faces)
    {
        const Vec3f a = m.positions[f[0]];
        n += (m.positions[f[1]] - a).cross(m.positions[f[2]] - a).dot(-a) < 0.0f;
    }
    return n;
}

// Issue 26: the default job's result against the full-resolution mesh of its input: at its own
// face count as faithful as colorsurf's decimation of that mesh (it is that decimation: color
// error no higher, distance no more than 1.25 x), and at the face count of the thesis' chord
// chain (chord simplification, then the mesh) clearly more faithful in color than that chain,
// whose rows streaked (7.64 against 6.87 RGB on a real frame). The budget: a quarter.
TEST(DepthFrame, DefaultJobIsMoreFaithfulThanTheChordChainAtItsSize)
{
    const synth::DepthFrameParams p{.width = 320, .height = 240, .seed = 5};
    const ScanCloud frame = synth::synthesize_depth_frame(p).cloud;
    const TriMesh full = mesh::triangulate_scan(frame).mesh;
    const pipeline::JobResult job = pipeline::run_job(frame);
    EXPECT_NEAR(double(job.faces.size()), pipeline::kJobDecimateRatio * double(full.face_count()),
                2.0);
    TriMesh decimated = full;
    (void)mesh::decimate(decimated, {.faces = std::uint32_t(job.faces.size())});
    const mesh::CompareResult ours =
        mesh::compare_surfaces(full, to_tri_mesh(job.cloud, job.faces));
    const mesh::CompareResult plain = mesh::compare_surfaces(full, decimated);
    ASSERT_TRUE(ours.color_error && plain.color_error);
    EXPECT_LE(ours.color_error->mean, plain.color_error->mean + 1e-6);
    EXPECT_LE(ours.mean_distance, 1.25 * plain.mean_distance + 1e-9);
    // and whole: every hole of the full mesh, no more; every face faces the sensor still
    EXPECT_LE(boundary_loops(job.cloud.positions, job.faces),
              boundary_loops(full.positions, full.faces));
    EXPECT_EQ(back_facing(to_tri_mesh(job.cloud, job.faces)), 0u);

    const pipeline::JobResult chord = pipeline::run_job(
        frame, pipeline::parse_job_params(R"({"simplify": true, "decimate": false})", "p"));
    pipeline::JobParams budget;
    budget.params<pipeline::DecimateStepParams>("decimate") = {
        {.faces = std::uint32_t(chord.faces.size())}, true};
    const pipeline::JobResult same_size = pipeline::run_job(frame, budget);
    ASSERT_NEAR(double(same_size.faces.size()), double(chord.faces.size()), 2.0);
    const mesh::CompareResult chain =
        mesh::compare_surfaces(full, to_tri_mesh(chord.cloud, chord.faces));
    const mesh::CompareResult job_at_chain =
        mesh::compare_surfaces(full, to_tri_mesh(same_size.cloud, same_size.faces));
    EXPECT_LT(job_at_chain.color_error->mean, 0.8 * chain.color_error->mean);
}

// Issue 26: `fit --surface` of a depth frame made one untrimmed surface across every depth jump
// (max error 1.46 m): now a surface per patch, none across a jump.
TEST(DepthFrame, SurfaceFitSpansNoJump)
{
    const ScanCloud frame = synth::synthesize_depth_frame({.width = 320, .height = 240}).cloud;
    pipeline::JobState state;
    state.cloud = frame;
    const pipeline::StepReport r = pipeline::run_step(*pipeline::find_step("fit"), state,
                                                      pipeline::JobParams{}.step("fit").params);
    ASSERT_TRUE(state.fitted);
    EXPECT_GT(state.fitted->surfaces.size(), 3u);
    EXPECT_LT(r.extra["max_error"].get<double>(), 0.1);
    EXPECT_LT(r.extra["mean_error"].get<double>(), 0.01);
    // what is left out is said
    EXPECT_LT(r.extra["skipped_points"].get<double>(), 0.15 * double(frame.size()));
}

// Issue 26: the face budget typed is the one met, on a noisy frame with hundreds of holes too
// (the 60-degree turn limit stopped the default frame at 4.5 % where 2 % was asked): within
// 0.1 %, a clean manifold, no degenerate face.
TEST(DepthFrame, DecimationMeetsASmallFaceBudgetOnAHoleyFrame)
{
    const ScanCloud frame = synth::synthesize_depth_frame({.width = 320, .height = 240}).cloud;
    TriMesh m = mesh::triangulate_scan(frame).mesh;
    const auto target = std::uint32_t(m.face_count() / 100);
    ASSERT_EQ(back_facing(m), 0u);
    // Seen from the sensor at the origin, as the decimate step finds it for a scan.
    const mesh::DecimateResult r = mesh::decimate(m, {.faces = target, .viewpoint = Vec3d::Zero()});
    EXPECT_TRUE(r.stats.reached_target);
    EXPECT_TRUE(r.stats.relaxed) << "the strict turn limit alone stops short here";
    EXPECT_NEAR(double(m.face_count()), double(target), 0.001 * target);
    const mesh::MeshStats st = mesh::mesh_stats(m);
    EXPECT_EQ(st.degenerate_faces, 0u);
    EXPECT_EQ(st.non_manifold_edges, 0u);
    EXPECT_EQ(back_facing(m), 0u) << "a face turned away from the sensor";
}

// Laser scans with dropouts (runs of samples lost along lines) and stray lines.
ScanCloud with_dropouts(const ScanCloud& cloud, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    Keep keep(cloud.size(), 1);
    std::uniform_int_distribution<std::size_t> at(0, cloud.size() - 1), length(2, 12);
    for (std::size_t d = 0; d < cloud.size() / 400; ++d)
    {
        const std::size_t first = at(rng);
        for (std::size_t i = first; i < std::min(cloud.size(), first + length(rng)); ++i)
            keep[i] = 0;
    }
    return select_points(cloud, keep);
}

TEST(LaserScans, DefaultProcessIsWholeAndLightWithDropouts)
{
    for (const ScanMode mode : {ScanMode::Translating, ScanMode::Rotating})
    {
        const synth::SynthParams p{.object = synth::SynthObject::Box,
                                   .mode = mode,
                                   .lines = 160,
                                   .points_per_line = 300,
                                   .noise = 0.05,
                                   .spike_rate = 0.002,
                                   .broken_lines = 3,
                                   .seed = 4};
        const ScanCloud scan = with_dropouts(synth::synthesize(p).cloud, 9);
        // Seen from in front (the translating scanner looks along +y), from outside (rotating).
        const Vec3d eye = mode == ScanMode::Translating ? Vec3d(0, -300, 50) : Vec3d(300, 0, 50);
        const Outcome o = process_against_raw(scan, eye);
        // 0.98 before the default job smoothed its mesh (issue 12): Taubin rounds the box's
        // sharp edges, which costs the rotating view a point of solid angle (0.985 -> 0.975),
        // not holes (the loops below).
        EXPECT_GE(o.coverage, 0.97) << to_string(mode);
        EXPECT_LE(o.loops, 1.5) << to_string(mode);
        EXPECT_LE(o.points_kept, 1.0 / 3.0) << to_string(mode);
    }
}

// Issue 9: the walk (no pixel indices, as from an ASC file) joins lines as completely as grid
// cells do.
TEST(DepthFrame, WalkCoversWhatGridCellsCover)
{
    const synth::SynthResult frame = synth::synthesize_depth_frame({.spike_rate = 0.002});
    const auto grid = mesh::triangulate_scan(frame.cloud);
    const auto walk = mesh::triangulate_scan(frame.cloud, {.organized = false});
    ASSERT_GT(grid.stats.organized_strips, 0u);
    EXPECT_EQ(walk.stats.organized_strips, 0u);
    EXPECT_GE(coverage(frame.cloud.positions, walk.mesh.faces, Vec3d::Zero()),
              0.99 * coverage(frame.cloud.positions, grid.mesh.faces, Vec3d::Zero()));
}

// Issue 9: despike tells depth-quantization steps and range noise from spikes.
TEST(DepthFrame, DespikeFindsSpikesAndSparesQuantizedDepth)
{
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u})
    {
        // seed 3: a clean frame (no noise, no quantization), where only spikes stand out;
        // seed 4: quantization twice as coarse (a level is 7.4 cm at 3.6 m, 12 spacings)
        const synth::SynthResult frame = synth::synthesize_depth_frame(
            seed == 3 ? synth::DepthFrameParams{.noise = 0.0,
                                                .quantization = 0.0,
                                                .spike_rate = 0.005,
                                                .seed = seed}
            : seed == 4
                ? synth::DepthFrameParams{.quantization = 2.0, .spike_rate = 0.005, .seed = seed}
                : synth::DepthFrameParams{.spike_rate = 0.005, .seed = seed});
        const scan::SpikeResult r = scan::remove_spikes(frame.cloud);
        std::size_t spikes = 0, found = 0, clean = 0, lost = 0;
        for (std::size_t i = 0; i < frame.cloud.size(); ++i)
        {
            if (frame.truth.spike[i])
                ++spikes, found += r.keep[i] == 0;
            else
                ++clean, lost += r.keep[i] == 0;
        }
        ASSERT_GT(spikes, 500u);
        EXPECT_GE(double(found), 0.95 * double(spikes)) << found << " of " << spikes;
        EXPECT_LE(double(lost), 0.005 * double(clean)) << lost << " of " << clean;
    }
}

// Issue 9: smoothing lowers a flat wall's deviation from its plane on the far half too. White
// range noise: what neighbours share (noise_correlation) no window of 5 samples can remove.
TEST(DepthFrame, SmoothingLowersTheFarWallsDeviation)
{
    const synth::DepthFrameParams params{.noise_correlation = 0.0, .dropouts = 0.02};
    const synth::SynthResult frame = synth::synthesize_depth_frame(params);
    ScanCloud cloud = frame.cloud;
    ensure_line_breaks(cloud);
    (void)scan::smooth_lines(cloud);
    // The back wall z = 3.6 (the far half of the frame's range): the RMS of z - 3.6 over the
    // points that lie on it before and after.
    double before = 0.0, after = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3f& p = frame.cloud.positions[i];
        if (std::abs(p.z() - 3.6f) > 0.15f || std::abs(p.x()) > 0.8f || p.y() > 0.3f)
            continue;
        before += std::pow(double(p.z()) - 3.6, 2);
        after += std::pow(double(cloud.positions[i].z()) - 3.6, 2);
        ++n;
    }
    ASSERT_GT(n, 10000u);
    EXPECT_LT(std::sqrt(after / double(n)), 0.95 * std::sqrt(before / double(n)));
}

// Issue 9: the built-in sample's mesh has no folded fin at its seam (nor anywhere).
TEST(Sample, MeshHasNoFolds)
{
    const synth::SynthResult sample = synth::synthesize(pipeline::sample_scan_params());
    const pipeline::JobResult job = pipeline::run_job(sample.cloud);
    ASSERT_GT(job.faces.size(), 1000u);
    EXPECT_EQ(test::folds(job.cloud.positions, job.faces), 0u);
}

} // namespace
} // namespace colorsurf
