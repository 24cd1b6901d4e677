// SPDX-License-Identifier: MIT
// How the job takes an unorganized cloud (issue 31, route_job): organized from its sensor's
// pose when it has one, else reconstructed with the line steps skipped by name; a line step the
// pipeline file chose is still refused.
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/reconstruct.h"
#include "colorsurf/pipeline/job.h"
#include "colorsurf/synth/depth_frame.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <numeric>
#include <random>

namespace colorsurf
{
namespace
{

using pipeline::JobParams;
using testing::HasSubstr;

ScanCloud route_shuffled(const ScanCloud& cloud)
{
    std::vector<std::uint32_t> order(cloud.size());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937_64 rng(17);
    std::shuffle(order.begin(), order.end(), rng);
    ScanCloud out;
    for (const std::uint32_t i : order)
    {
        out.positions.push_back(cloud.positions[i]);
        out.colors.push_back(cloud.colors[i]);
    }
    out.line_offsets = {0, std::uint32_t(out.size())};
    return out;
}

std::vector<std::string> route_step_names(const pipeline::JobResult& job)
{
    std::vector<std::string> out;
    for (const pipeline::StepReport& s : job.report.steps)
        out.push_back(s.name);
    return out;
}

TEST(Route, AnUnorganizedCloudWithoutPoseIsReconstructedAndTheLineStepsNamed)
{
    if (!mesh::have_reconstruction())
        GTEST_SKIP() << "built without CGAL";
    synth::SynthParams sp;
    sp.object = synth::SynthObject::Sphere;
    sp.lines = 120;
    sp.points_per_line = 60;
    const ScanCloud cloud = route_shuffled(synth::synthesize(sp).cloud);
    pipeline::JobRoute route;
    const JobParams routed = pipeline::route_job(cloud, JobParams{}, &route);
    EXPECT_EQ(route.route, "reconstruct");
    EXPECT_THAT(route.reason, HasSubstr("no sensor pose"));
    ASSERT_EQ(route.warnings.size(), 3u);
    EXPECT_THAT(route.warnings[0], HasSubstr("\"delete_broken_lines\" skipped"));
    EXPECT_THAT(route.warnings[1], HasSubstr("\"despike\" skipped"));
    EXPECT_THAT(route.warnings[2], HasSubstr("\"mesh\" replaced by \"reconstruct\""));
    EXPECT_TRUE(routed.enabled("reconstruct"));
    EXPECT_FALSE(routed.enabled("mesh"));

    const pipeline::JobResult job = pipeline::run_job(cloud, JobParams{});
    EXPECT_EQ(job.route.route, "reconstruct");
    EXPECT_EQ(route_step_names(job), (std::vector<std::string>{"reconstruct", "decimate"}));
    EXPECT_GT(job.faces.size(), cloud.size() / 3); // a quarter of ~2 faces a point
    const mesh::MeshStats s = mesh::mesh_stats(to_tri_mesh(job.cloud, job.faces));
    EXPECT_EQ(s.non_manifold_edges, 0u);
}

TEST(Route, AScanWrittenAsOneLineInItsOrderIsReconstructedToo)
{
    if (!mesh::have_reconstruction())
        GTEST_SKIP() << "built without CGAL";
    // A scan exported without its lines (XYZ): one line whose consecutive points are mostly
    // neighbours, so not "unorganized", and still nothing for the mesh step to join.
    synth::SynthParams sp;
    sp.object = synth::SynthObject::Vase;
    sp.lines = 60;
    sp.points_per_line = 80;
    ScanCloud cloud = synth::synthesize(sp).cloud;
    cloud.line_offsets = {0, std::uint32_t(cloud.size())};
    cloud.sample_index.clear();
    ASSERT_FALSE(is_unorganized(cloud));
    pipeline::JobRoute route;
    (void)pipeline::route_job(cloud, JobParams{}, &route);
    EXPECT_EQ(route.route, "reconstruct");
    EXPECT_THAT(route.reason, HasSubstr("one line of " + std::to_string(cloud.size())));
    const pipeline::JobResult job = pipeline::run_job(cloud, JobParams{});
    EXPECT_EQ(route_step_names(job), (std::vector<std::string>{"reconstruct", "decimate"}));
    EXPECT_GT(job.faces.size(), cloud.size() / 3);
}

TEST(Route, AnUnorganizedFrameWithItsViewpointIsOrganizedThenMeshed)
{
    synth::DepthFrameParams dp;
    dp.width = 160;
    dp.height = 120;
    const ScanCloud frame = synth::synthesize_depth_frame(dp).cloud;
    const ScanCloud cloud = route_shuffled(frame);
    ASSERT_TRUE(is_unorganized(cloud));
    JobParams params;
    ASSERT_TRUE(pipeline::set_sensor_pose(params, Vec3d::Zero(), Vec3d::UnitZ()));
    EXPECT_FALSE(pipeline::set_sensor_pose(params, Vec3d::Ones())) << "the first pose stays";
    const pipeline::JobResult job = pipeline::run_job(cloud, params);
    EXPECT_EQ(job.route.route, "organize");
    EXPECT_TRUE(job.route.warnings.empty());
    EXPECT_EQ(route_step_names(job), (std::vector<std::string>{"organize", "delete broken lines",
                                                               "despike", "mesh", "decimate"}));
    EXPECT_EQ(job.report.steps[0].extra["merged"].get<std::size_t>(), 0u);
    EXPECT_EQ(job.report.steps[0].extra["output_lines"].get<std::size_t>(), frame.line_count());
    // As the organized frame's job makes it, face for face.
    const pipeline::JobResult organized = pipeline::run_job(frame, JobParams{});
    EXPECT_EQ(job.faces.size(), organized.faces.size());
}

TEST(Route, AScanWithLinesAndAChosenLineStepAreLeftAsTheyAre)
{
    const ScanCloud frame = synth::synthesize_depth_frame({.width = 64, .height = 48}).cloud;
    pipeline::JobRoute route;
    const JobParams routed = pipeline::route_job(frame, JobParams{}, &route);
    EXPECT_EQ(route.route, "scan lines");
    EXPECT_TRUE(routed.enabled("mesh"));
    EXPECT_FALSE(routed.enabled("reconstruct"));
    // On an unorganized cloud, a mesh step the pipeline file chose is refused, as before.
    JobParams chosen;
    chosen.step("mesh").chosen = true;
    EXPECT_THAT([&] { pipeline::check_job(route_shuffled(frame), chosen); },
                testing::ThrowsMessage<InvalidInput>(HasSubstr("step \"mesh\"")));
}

} // namespace
} // namespace colorsurf
