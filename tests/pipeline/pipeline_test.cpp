// SPDX-License-Identifier: MIT
#include "colorsurf/core/camera.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/mesh/smooth.h"
#include "colorsurf/pipeline/delete.h"
#include "colorsurf/pipeline/job_file.h"
#include "colorsurf/pipeline/pipeline.h"
#include "colorsurf/pipeline/steps/decimate.h"
#include "colorsurf/pipeline/steps/mesh.h"
#include "colorsurf/pipeline/steps/outliers.h"
#include "colorsurf/pipeline/steps/simplify.h"
#include "colorsurf/pipeline/steps/steps.h"
#include "colorsurf/pipeline/synth.h"
#include "colorsurf/scan/smooth.h"
#include "colorsurf/synth/synth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <random>

namespace colorsurf
{
namespace
{

TEST(Summarize, CountsLinesLengthsSpacingAndColors)
{
    ScanCloud c;
    // Line 0: 3 points 1 apart (length 2); line 1: 2 points 3 apart (length 3).
    c.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(2, 0, 0), Vec3f(0, 1, 0), Vec3f(3, 1, 0)};
    c.line_offsets = {0, 3, 5};
    c.colors = {{0, 0, 0}, {255, 0, 0}, {255, 0, 0}, {0, 0, 10}, {0, 0, 10}};
    const auto s = pipeline::summarize(c);
    EXPECT_EQ(s.points, 5u);
    EXPECT_EQ(s.lines, 2u);
    EXPECT_EQ(s.min_line_points, 2u);
    EXPECT_EQ(s.max_line_points, 3u);
    EXPECT_DOUBLE_EQ(s.min_line_length, 2.0);
    EXPECT_DOUBLE_EQ(s.max_line_length, 3.0);
    EXPECT_DOUBLE_EQ(s.median_spacing, 1.0);
    EXPECT_EQ(s.distinct_colors, 3u);
    EXPECT_DOUBLE_EQ(s.mean_color[0], 102.0);
    EXPECT_EQ(s.max_color[2], 10);
    const auto j = pipeline::to_json(s);
    EXPECT_EQ(j["points"], 5);
    EXPECT_EQ(j["colors"], true);
    EXPECT_EQ(j["bbox"]["max"][0], 3.0);
}

TEST(Summarize, EmptyCloudHasNoBox)
{
    const auto j = pipeline::to_json(pipeline::summarize(ScanCloud{}));
    EXPECT_EQ(j["points"], 0);
    EXPECT_EQ(j["lines"], 0);
    EXPECT_TRUE(j["bbox"].is_null());
}

TEST(Report, JsonCarriesTheContractKeysOfFirstAndLastStep)
{
    pipeline::Report r;
    r.steps.push_back({.name = "a", .input_points = 10, .output_points = 8, .ms = 1.5});
    r.steps.push_back(
        {.name = "b", .input_points = 8, .output_points = 4, .output_faces = 6, .ms = 2});
    const auto j = pipeline::to_json(r);
    EXPECT_EQ(j["input_points"], 10);
    EXPECT_EQ(j["output_points"], 4);
    EXPECT_EQ(j["output_faces"], 6);
    EXPECT_DOUBLE_EQ(j["ms"].get<double>(), 3.5);
    EXPECT_EQ(j["steps"].size(), 2u);
}

TEST(Timed, ReturnsTheResultAndANonNegativeTime)
{
    auto [value, ms] = pipeline::timed([] { return 42; });
    EXPECT_EQ(value, 42);
    EXPECT_GE(ms, 0.0);
}

using pipeline::JobParams;
using pipeline::JobResult;
using pipeline::parse_job_params;
using pipeline::run_job;
using pipeline::sample_scan_params;
using pipeline::to_json;

TEST(JobFile, RoundTripsEveryParameter)
{
    JobParams p;
    p.enabled("despike") = false;
    p.enabled("smooth") = true;
    auto& smoothing = p.params<scan::SmoothParams>("smooth");
    smoothing.filter = scan::SmoothFilter::Median;
    smoothing.window = 7;
    p.enabled("simplify") = true; // off by default: a disabled step is written as false
    auto& simplify = p.params<pipeline::SimplifyStepParams>("simplify");
    simplify.method = pipeline::SimplifyMethod::Grid;
    simplify.tolerance = 0.25;
    simplify.color.metric = ColorMetric::DeltaE76;
    auto& meshing = p.params<pipeline::MeshStepParams>("mesh");
    meshing.triangulation.closure = mesh::Closure::Closed;
    meshing.triangulation.max_edge = 3.5;
    meshing.normals = pipeline::VertexNormals::Area;
    const nlohmann::json j = to_json(p);
    const JobParams back = parse_job_params(j.dump(), "p.json");
    EXPECT_EQ(to_json(back), j);
    EXPECT_FALSE(back.enabled("despike"));
    EXPECT_EQ(back.params<scan::SmoothParams>("smooth").window, 7u);
    EXPECT_EQ(back.params<pipeline::SimplifyStepParams>("simplify").method,
              pipeline::SimplifyMethod::Grid);
    EXPECT_EQ(back.params<pipeline::MeshStepParams>("mesh").triangulation.closure,
              mesh::Closure::Closed);
    EXPECT_EQ(back.params<pipeline::MeshStepParams>("mesh").normals, pipeline::VertexNormals::Area);
}

TEST(JobFile, OmittedStepsKeepDefaultsAndTrueMeansDefaults)
{
    const JobParams p = parse_job_params(R"({"mesh": true, "smooth": {"iterations": 3}})", "p");
    EXPECT_TRUE(p.enabled("despike") && p.enabled("mesh") && p.enabled("smooth") &&
                p.enabled("decimate"));
    // Issue 26: the job meshes every point and decimates; the chord chain and the smoothing
    // are choices of the file.
    EXPECT_FALSE(p.enabled("simplify") || p.enabled("smooth_mesh"));
    EXPECT_FALSE(JobParams{}.enabled("smooth"));
    EXPECT_EQ(p.params<scan::SmoothParams>("smooth").iterations, 3u);
    EXPECT_EQ(p.params<scan::SmoothParams>("smooth").window,
              JobParams{}.params<scan::SmoothParams>("smooth").window);
}

// Issue 26: a target the file sets replaces the default targets it does not set.
TEST(JobFile, ADecimateTargetReplacesTheDefaultRatio)
{
    const JobParams p = parse_job_params(R"({"decimate": {"faces": 20000}})", "p");
    EXPECT_EQ(p.params<pipeline::DecimateStepParams>("decimate").decimate.faces, 20000u);
    EXPECT_EQ(p.params<pipeline::DecimateStepParams>("decimate").decimate.ratio, 0.0);
    const JobParams e = parse_job_params(R"({"decimate": {"max_error": 0.5}})", "p");
    EXPECT_EQ(e.params<pipeline::DecimateStepParams>("decimate").decimate.ratio, 0.0);
    // No target in the file: the job's default budget, a quarter of the faces.
    const JobParams d = parse_job_params(R"({"decimate": {"color": "mean"}})", "p");
    EXPECT_EQ(d.params<pipeline::DecimateStepParams>("decimate").decimate.ratio,
              pipeline::kJobDecimateRatio);
}

// SPEC 12's chain stays one flag away (process --chain thesis): smoothing, chord simplification,
// the mesh and its smoothing, in that order, no decimation; a pipeline file goes on from it.
TEST(RunJob, TheThesisChainRunsTheChapterSixSteps)
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 60;
    sp.points_per_line = 150;
    const auto sample = synth::synthesize(sp);
    const JobResult job = run_job(sample.cloud, pipeline::thesis_job());
    std::vector<std::string> names;
    for (const auto& s : job.report.steps)
        names.push_back(s.name);
    EXPECT_EQ(names, (std::vector<std::string>{"delete broken lines", "despike", "smooth",
                                               "simplify chord", "mesh", "smooth mesh"}));
    EXPECT_LT(job.cloud.size(), sample.cloud.size() / 2)
        << "the chord simplification made it light";
    const JobParams from =
        parse_job_params(R"({"smooth_mesh": false})", "p.json", pipeline::thesis_job());
    EXPECT_TRUE(from.enabled("simplify"));
    EXPECT_FALSE(from.enabled("smooth_mesh") || from.enabled("decimate"));
}

// A field that applies to one method selects it from a pipeline file as from the command line
// (issue 28: {"outliers": {"radius": 0.5}} ran the statistical test and ignored the radius);
// setting it against the method the file names is an error naming both.
TEST(JobFile, AFieldOfOneMethodSelectsItAndContradictionsAreRefused)
{
    const JobParams radius = parse_job_params(R"({"outliers": {"radius": 0.5}})", "p.json");
    EXPECT_EQ(radius.params<pipeline::OutlierStepParams>("outliers").method,
              pipeline::OutlierMethod::Radius);
    EXPECT_EQ(radius.params<pipeline::OutlierStepParams>("outliers").radius.radius, 0.5);
    const JobParams desbrun = parse_job_params(R"({"smooth_mesh": {"step": 0.2}})", "p.json");
    EXPECT_EQ(desbrun.params<mesh::MeshSmoothParams>("smooth_mesh").method,
              mesh::SmoothMethod::Desbrun);
    // Named, not bound: the lambda captures them (clang 14 cannot capture bindings).
    for (const auto& bad_case : std::vector<std::pair<std::string, std::string>>{
             {R"({"outliers": {"method": "statistical", "radius": 0.5}})",
              "outliers.radius applies only when method is radius, and outliers.method says "
              "statistical"},
             {R"({"outliers": {"radius": 0.5, "k": 8}})", "give one of them"},
             {R"({"simplify": {"color_boundary": false, "tau": 30}})",
              "simplify.tau applies only when color_boundary is true"},
             {R"({"smooth_mesh": {"method": "laplace", "kpb": 0.05}})",
              "smooth_mesh.kpb applies only when method is taubin"},
             {R"({"smooth": {"window": 7, "degree": 3, "sigma": 2, "filter": "median"}})",
              "smooth.sigma applies only when filter is gaussian"},
         })
        EXPECT_THAT([&] { (void)parse_job_params(bad_case.first, "p.json"); },
                    testing::ThrowsMessage<ParseError>(testing::HasSubstr(bad_case.second)))
            << bad_case.first;
    // What a report writes reads back: only the fields that apply are written.
    JobParams p;
    p.enabled("outliers") = true;
    p.params<pipeline::OutlierStepParams>("outliers").method = pipeline::OutlierMethod::Radius;
    const nlohmann::json j = to_json(p);
    EXPECT_FALSE(j["outliers"].contains("k"));
    EXPECT_TRUE(j["outliers"].contains("radius"));
    EXPECT_EQ(to_json(parse_job_params(j.dump(), "p.json")), j);
}

TEST(JobFile, RejectsWhatItDoesNotKnow)
{
    for (const char* text : {
             R"({"despik": false})",                      // unknown step
             R"({"despike": {"max_angel": 100}})",        // unknown parameter
             R"({"despike": {"max_angle": "wide"}})",     // wrong type
             R"({"smooth": {"window": -3}})",             // negative integer
             R"({"smooth": {"filter": "box"}})",          // unknown choice
             R"({"smooth": {"window": 4}})",              // out of its limits (odd)
             R"({"despike": {"max_run": 9}})",            // out of its limits
             R"({"mesh": 3})",                            // neither bool nor object
             R"([1, 2])",                                 // not an object
             "{\n\"mesh\": {,}\n}",                       // malformed
             R"({"smooth": true, "smooth": false})",      // a step twice (nlohmann: last wins)
             R"({"smooth": {"window": 3, "window": 5}})", // a key twice
         })
    {
        try
        {
            (void)parse_job_params(text, "job.json");
            ADD_FAILURE() << "accepted " << text;
        }
        catch (const ParseError& e)
        {
            EXPECT_THAT(e.what(), testing::HasSubstr("job.json")) << text;
        }
    }
}

// The ordered form runs exactly the steps listed, in their order, as often as listed: decimate
// then smooth the mesh twice, which the object form (one place per step) cannot say (issue 28).
TEST(JobFile, AnOrderedPipelineRunsItsStepsInOrderAndRepeated)
{
    const char* text = R"({"steps": [{"despike": {}}, {"mesh": true},
                           {"decimate": {"ratio": 0.3}},
                           {"smooth_mesh": {"iterations": 2}}, {"smooth_mesh": {"method": "laplace"}}]})";
    const JobParams p = parse_job_params(text, "p.json");
    ASSERT_TRUE(p.ordered);
    ASSERT_EQ(p.steps.size(), 5u);
    EXPECT_EQ(p.steps[3].params.as<mesh::MeshSmoothParams>().iterations, 2u);
    EXPECT_EQ(p.steps[4].params.as<mesh::MeshSmoothParams>().method, mesh::SmoothMethod::Laplace);
    EXPECT_EQ(to_json(parse_job_params(to_json(p).dump(), "p.json")), to_json(p));

    synth::SynthParams sp;
    sp.lines = 40;
    sp.points_per_line = 100;
    const JobResult job = run_job(synth::synthesize(sp).cloud, p);
    std::vector<std::string> ran;
    for (const pipeline::StepReport& r : job.report.steps)
        ran.push_back(r.name);
    EXPECT_EQ(ran, (std::vector<std::string>{"despike", "mesh", "decimate", "smooth mesh",
                                             "smooth mesh"}));
    const pipeline::StepReport& decimated = job.report.steps[2];
    EXPECT_NEAR(double(decimated.output_faces), 0.3 * double(decimated.input_faces),
                0.02 * double(decimated.input_faces));
    EXPECT_EQ(job.report.steps[4].output_faces, decimated.output_faces); // smoothing keeps faces
    EXPECT_EQ(job.faces.size(), decimated.output_faces);

    for (const auto& bad_case : std::vector<std::pair<std::string, std::string>>{
             {R"({"steps": [{"smooth_mesh": {}}]})", "works on a mesh"},
             {R"({"steps": [{"despike": {}, "mesh": {}}]})", "one key, the step's name"},
             {R"({"steps": [{"despik": {}}]})", "steps[0]: unknown step 'despik'"},
             {R"({"steps": [{"mesh": 3}]})", "must be true, false or an object"},
             {R"({"steps": [], "mesh": true})", "and nothing else"},
         })
    {
        EXPECT_THAT(
            [&]
            {
                const JobParams q = parse_job_params(bad_case.first, "p.json");
                (void)run_job(synth::synthesize(sp).cloud, q);
            },
            testing::ThrowsMessage<Error>(testing::HasSubstr(bad_case.second)))
            << bad_case.first;
    }
}

TEST(RunJob, EndsWithACleanColoredMeshOverTheKeptPoints)
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 90;
    sp.points_per_line = 200;
    const auto sample = synth::synthesize(sp);
    const JobResult job = run_job(sample.cloud);
    ASSERT_FALSE(job.faces.empty());
    EXPECT_EQ(job.cloud.normals.size(), job.cloud.size());
    EXPECT_EQ(job.report.steps.back().name, "decimate"); // the mesh, then the face budget
    EXPECT_EQ(job.report.steps.back().output_faces, job.faces.size());
    const mesh::MeshStats st = mesh::mesh_stats(to_tri_mesh(job.cloud, job.faces));
    EXPECT_TRUE(st.is_clean_manifold());
    EXPECT_EQ(st.isolated_vertices, 0u);
    // Rotating: closed around, so only the rims (object top and bottom, platform) stay open.
    EXPECT_LE(st.boundary_loops, 4u);

    JobParams no_mesh;
    no_mesh.enabled("mesh") = false;
    EXPECT_TRUE(run_job(sample.cloud, no_mesh).faces.empty());
}

// A step registered in one file (pipeline/steps/flip_normals.cpp) runs in the job when the
// pipeline file switches it on, is reported, and does what it says: every face reversed.
TEST(RunJob, ARegisteredStepRunsFromThePipelineFileAndIsReported)
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 40;
    sp.points_per_line = 80;
    const auto sample = synth::synthesize(sp);
    const JobResult plain = run_job(sample.cloud);
    const JobResult flipped =
        run_job(sample.cloud, parse_job_params(R"({"flip_normals": true})", "p.json"));
    ASSERT_EQ(flipped.report.steps.back().name, "flip normals");
    EXPECT_EQ(flipped.report.steps.back().output_faces, plain.faces.size());
    ASSERT_EQ(flipped.faces.size(), plain.faces.size());
    ASSERT_FALSE(plain.faces.empty());
    for (std::size_t f = 0; f < plain.faces.size(); ++f)
    {
        const Face& a = plain.faces[f];
        const Face& b = flipped.faces[f];
        EXPECT_TRUE(a[0] == b[0] && a[1] == b[2] && a[2] == b[1]) << "face " << f;
    }
    for (std::size_t i = 0; i < plain.cloud.size(); i += 97)
        EXPECT_EQ(flipped.cloud.normals[i], -plain.cloud.normals[i]);
    // Without a mesh before it, the job is refused before it runs.
    EXPECT_THROW(
        run_job(sample.cloud, parse_job_params(R"({"mesh": false, "flip_normals": true})", "p")),
        InvalidInput);
}

// The fit step (SPEC §6) in a job: a surface over the cleaned, smoothed sample, reported with
// its errors, the points and the mesh after it as without it; all lines as curves too.
TEST(RunJob, TheFitStepAddsBSplinesAndLeavesThePointsAndTheMesh)
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 60;
    sp.points_per_line = 150;
    const auto sample = synth::synthesize(sp);
    const JobResult plain = run_job(sample.cloud);
    const JobResult fitted =
        run_job(sample.cloud, parse_job_params(R"({"fit": {"control_points": 40}})", "p.json"));
    ASSERT_TRUE(fitted.fitted);
    // The vase and its turntable: a surface each (issue 26: no surface spans the jump).
    ASSERT_EQ(fitted.fitted->surfaces.size(), 2u);
    for (const BSplineSurface& s : fitted.fitted->surfaces)
        EXPECT_NO_THROW(validate(s));
    EXPECT_EQ(fitted.faces, plain.faces);
    EXPECT_EQ(fitted.cloud.positions, plain.cloud.positions);
    const auto fit_report =
        std::find_if(fitted.report.steps.begin(), fitted.report.steps.end(),
                     [](const pipeline::StepReport& r) { return r.name == "fit"; });
    ASSERT_NE(fit_report, fitted.report.steps.end());
    // Despiked first: the surface stays within a few noise sigmas (0.02) of the grid on average.
    EXPECT_LT(fit_report->extra["mean_error"].get<double>(), 0.1);
    EXPECT_EQ(fit_report->params["control_points"], 40.0);
    EXPECT_TRUE(fit_report->extra["closed"].get<bool>());
    EXPECT_FALSE(plain.fitted);

    const JobResult lines =
        run_job(sample.cloud, parse_job_params(R"({"fit": {"target": "all_lines"}})", "p.json"));
    ASSERT_TRUE(lines.fitted);
    EXPECT_GE(lines.fitted->curves.size(), 60u - 2u); // less broken lines left out
    for (const BSplineCurve& c : lines.fitted->curves)
        EXPECT_TRUE(c.color.has_value());
}

// Issue 27: a value that multiplies the output (subdivide's steps, fit's columns) is refused up
// front with its estimate, named as the pipeline file spells it; beyond 4,294,967,295 vertices
// (32-bit indices) on any machine.
TEST(RunJob, Issue27_AValueThatWouldOutgrowWhatAMeshHoldsIsRefusedNamingItsKey)
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 4400; // x 1,000,000 columns: about 4.4 billion grid points
    sp.points_per_line = 10;
    sp.platform = false;
    const ScanCloud tall = synth::synthesize(sp).cloud;
    EXPECT_THAT(
        [&]
        { (void)run_job(tall, parse_job_params(R"({"fit": {"columns": 1000000}})", "p.json")); },
        testing::ThrowsMessage<TooLarge>(
            testing::AllOf(testing::StartsWith("fit.columns: 1000000 would make grids of 4.3"),
                           testing::HasSubstr("billion points; a mesh indexes at most "
                                              "4,294,967,295 vertices (32-bit indices)"))));
    sp = sample_scan_params(); // about 160,000 faces: x65,536, about 5 billion vertices
    sp.lines = 400;
    sp.points_per_line = 200;
    const ScanCloud scan = synth::synthesize(sp).cloud;
    EXPECT_THAT(
        [&] { (void)run_job(scan, parse_job_params(R"({"subdivide": {"steps": 8}})", "p.json")); },
        testing::ThrowsMessage<TooLarge>(testing::StartsWith("subdivide.steps: 8 would make")));
}

// A synthetic scan whose points are stored in no scan order (an XYZ file of a scan, shuffled),
// and one line of the same scan in its own order (a single profile).
ScanCloud shuffled_scan()
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 40;
    sp.points_per_line = 100;
    ScanCloud cloud = synth::synthesize(sp).cloud;
    std::vector<std::uint32_t> order(cloud.size());
    for (std::uint32_t i = 0; i < order.size(); ++i)
        order[i] = (i * 7919u) % std::uint32_t(order.size()); // 7919 is prime to 4000-odd sizes
    ScanCloud out;
    out.mode = cloud.mode;
    for (const std::uint32_t i : order)
    {
        out.positions.push_back(cloud.positions[i]);
        out.colors.push_back(cloud.colors[i]);
    }
    out.end_line();
    return out;
}

ScanCloud one_profile()
{
    synth::SynthParams sp = sample_scan_params();
    sp.lines = 2;
    sp.points_per_line = 300;
    sp.platform = false;
    sp.broken_lines = 0;
    ScanCloud cloud = synth::synthesize(sp).cloud;
    Keep keep(cloud.size(), 0);
    for (std::size_t i = 0; i < cloud.line_size(0); ++i)
        keep[i] = 1;
    ScanCloud profile = select_points(cloud, keep);
    profile.sample_index.clear();
    return profile;
}

TEST(RunStep, ALineStepRefusesAnUnorganizedCloudAndRunsOnAProfile)
{
    const ScanCloud shuffled = shuffled_scan();
    ASSERT_TRUE(is_unorganized(shuffled));
    for (const char* key : {"smooth", "despike", "delete_broken_lines", "simplify", "mesh"})
    {
        const pipeline::Step& step = *pipeline::find_step(key);
        pipeline::JobState state{shuffled, {}, {}};
        EXPECT_THAT([&] { (void)pipeline::run_step(step, state, step.defaults()); },
                    testing::ThrowsMessage<InvalidInput>(
                        testing::AllOf(testing::HasSubstr("step \"" + std::string(key) + "\""),
                                       testing::HasSubstr("unorganized"),
                                       testing::HasSubstr("format with scan lines"),
                                       testing::HasSubstr("outliers"))))
            << key;
        EXPECT_EQ(state.cloud.positions, shuffled.positions) << key << ": nothing moved";
    }
    // The steps that need no lines run on it: outliers, and simplify's voxel method.
    for (const char* key : {"outliers", "simplify"})
    {
        const pipeline::Step& step = *pipeline::find_step(key);
        pipeline::StepParams params = step.defaults();
        if (std::string(key) == "simplify")
            params.as<pipeline::SimplifyStepParams>().method = pipeline::SimplifyMethod::Voxel;
        pipeline::JobState state{shuffled, {}, {}};
        EXPECT_NO_THROW((void)pipeline::run_step(step, state, params)) << key;
    }

    // A single profile in its own order is a scan line: smoothing runs along it.
    const ScanCloud profile = one_profile();
    ASSERT_EQ(profile.line_count(), 1u);
    ASSERT_FALSE(is_unorganized(profile));
    pipeline::JobState state{profile, {}, {}};
    const pipeline::Step& smooth = *pipeline::find_step("smooth");
    const pipeline::StepReport r = pipeline::run_step(smooth, state, smooth.defaults());
    EXPECT_EQ(r.output_points, profile.size());
}

// An algorithm names its struct's fields ("SmoothParams.mu"); the step runner renames every
// field of the step's parameters into the front's words, so a CLI user reads "--mu" and a
// pipeline file's author "smooth.mu" (issue 27).
TEST(RunStep, AnAlgorithmsFieldNamesBecomeTheFrontsNames)
{
    const pipeline::Step& smooth = *pipeline::find_step("smooth");
    pipeline::StepParams params = smooth.defaults();
    params.as<scan::SmoothParams>().lambda = 0.9; // and mu -0.53: not below -lambda
    pipeline::JobState state{one_profile(), {}, {}};
    EXPECT_THAT([&] { (void)pipeline::run_step(smooth, state, params); },
                testing::ThrowsMessage<InvalidParameter>(
                    testing::AllOf(testing::HasSubstr("smooth.mu must be < -lambda"),
                                   testing::Not(testing::HasSubstr("SmoothParams")))));
    pipeline::StepContext cli;
    cli.name = [](std::string_view, const ParamInfo& info) { return "--" + std::string(info.key); };
    EXPECT_THAT([&] { (void)pipeline::run_step(smooth, state, params, cli); },
                testing::ThrowsMessage<InvalidParameter>(testing::HasSubstr("--mu must be")));
}

// A step whose arithmetic overflows on the data leaves no non-finite point to be found later
// as "ScanCloud.positions[6] is not finite": the runner names the step (issue 27).
TEST(RunStep, AStepThatLeavesANonFinitePointIsNamed)
{
    pipeline::Step overflowing = *pipeline::find_step("smooth");
    overflowing.run =
        [](pipeline::JobState& state, const pipeline::StepParams&, const pipeline::StepContext&)
    {
        state.cloud.positions[6].x() = std::numeric_limits<float>::infinity();
        return pipeline::StepOutcome{};
    };
    pipeline::JobState state{one_profile(), {}, {}};
    EXPECT_THAT([&] { (void)pipeline::run_step(overflowing, state, overflowing.defaults()); },
                testing::ThrowsMessage<InvalidInput>(testing::AllOf(
                    testing::HasSubstr("step \"smooth\" moved point 6 to a non-finite place"),
                    testing::HasSubstr("\"window\":5"))));
}

// Decimation keeps vertices of the scan: they keep their scan lines, sample indices and line
// breaks (birth indices; issue 28: they used to become one line without them).
TEST(RunStep, DecimatedVerticesKeepTheirScanChannels)
{
    synth::SynthParams sp;
    sp.lines = 30;
    sp.points_per_line = 120;
    pipeline::JobState state{synth::synthesize(sp).cloud, {}, {}};
    ensure_line_breaks(state.cloud);
    const pipeline::Step& mesh = *pipeline::find_step("mesh");
    const pipeline::Step& decimate = *pipeline::find_step("decimate");
    (void)pipeline::run_step(mesh, state, mesh.defaults());
    const ScanCloud before = state.cloud;
    (void)pipeline::run_step(decimate, state, decimate.defaults());
    const ScanCloud& after = state.cloud;
    ASSERT_LT(after.size(), before.size());
    ASSERT_TRUE(state.has_mesh());
    EXPECT_GT(after.line_count(), sp.lines / 2);
    ASSERT_EQ(after.sample_index.size(), after.size());
    ASSERT_EQ(after.line_break.size(), after.size());
    // The decimator's own birth indices (it is deterministic): each kept point has the sample
    // index it had, and two points of one line now were of one line before.
    pipeline::JobState redo{before, {}, {}};
    (void)pipeline::run_step(mesh, redo, mesh.defaults());
    TriMesh m = to_tri_mesh(redo.cloud, *redo.faces);
    const mesh::DecimateResult r =
        mesh::decimate(m, decimate.defaults().as<pipeline::DecimateStepParams>().decimate);
    ASSERT_EQ(r.kept.size(), after.size());
    std::vector<std::size_t> line_of(before.size());
    for (std::size_t l = 0; l < before.line_count(); ++l)
        for (std::size_t j = before.line_range(l).first; j < before.line_range(l).second; ++j)
            line_of[j] = l;
    for (std::size_t k = 0; k < after.line_count(); ++k)
    {
        const auto [b, e] = after.line_range(k);
        for (std::size_t i = b; i < e; ++i)
        {
            EXPECT_EQ(after.sample_index[i], before.sample_index[r.kept[i]]) << i;
            if (i > b)
            {
                EXPECT_EQ(line_of[r.kept[i]], line_of[r.kept[i - 1]]) << i;
            }
        }
    }
}

// Points that are no scan grid (random positions, grid indices) mesh into a crumpled sheet:
// the mesh step counts the folds and warns; a scan, even a very noisy one, is no such sheet.
TEST(MeshStep, WarnsWhenThePointsDoNotLookLikeAScanGrid)
{
    ScanCloud random_grid;
    std::mt19937 rng(26);
    std::uniform_real_distribution<float> across(-1000.0f, 1000.0f), height(-20.0f, 20.0f);
    for (std::uint32_t r = 0; r < 40; ++r)
    {
        for (std::uint32_t c = 0; c < 50; ++c)
        {
            random_grid.positions.emplace_back(across(rng), across(rng), height(rng));
            random_grid.sample_index.push_back(c);
        }
        random_grid.end_line();
    }
    const pipeline::Step& mesh = *pipeline::find_step("mesh");
    pipeline::JobState state{random_grid, {}, {}};
    const pipeline::StepReport r = pipeline::run_step(mesh, state, mesh.defaults());
    ASSERT_GT(r.extra["interior_edges"].get<std::size_t>(), 1000u);
    EXPECT_GT(r.extra["folded_edges"].get<double>(),
              0.35 * r.extra["interior_edges"].get<double>());
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_THAT(r.warnings[0], testing::HasSubstr("the points do not look like a scan grid"));
    EXPECT_THAT(r.warnings[0], testing::HasSubstr("is this file a scan?"));

    // Noise of twice the spacing (1.3) folds ~19 % of the edges, of eight times ~26 %.
    for (const double noise : {0.0, 2.6, 10.0})
    {
        synth::SynthParams sp;
        sp.mode = ScanMode::Translating;
        sp.lines = 60;
        sp.points_per_line = 120;
        sp.noise = noise;
        pipeline::JobState scan{synth::synthesize(sp).cloud, {}, {}};
        const pipeline::StepReport s = pipeline::run_step(mesh, scan, mesh.defaults());
        EXPECT_TRUE(s.warnings.empty()) << noise << ": " << s.warnings.front();
        EXPECT_GT(s.extra["interior_edges"].get<std::size_t>(), 10000u);
        if (noise == 0.0)
        {
            EXPECT_LT(s.extra["folded_edges"].get<double>(),
                      0.01 * s.extra["interior_edges"].get<double>());
        }
    }
}

TEST(CheckJob, AnUnorganizedCloudIsRefusedInTheWordsOfTheLineSteps)
{
    // A line step the pipeline file chose (the default job routes around the line steps:
    // route_job, tests/pipeline/route_test.cpp).
    JobParams chosen;
    chosen.step("despike").chosen = true;
    EXPECT_THAT([&] { pipeline::check_job(shuffled_scan(), chosen); },
                testing::ThrowsMessage<InvalidInput>(
                    testing::AllOf(testing::HasSubstr("this cloud is unorganized"),
                                   testing::HasSubstr("format with scan lines"),
                                   testing::HasSubstr("switch the line steps and the mesh off"))));
    // A job of voxel simplification alone needs no lines.
    JobParams voxel;
    for (pipeline::StepConfig& c : voxel.steps)
        c.enabled = false;
    voxel.enabled("simplify") = true;
    voxel.params<pipeline::SimplifyStepParams>("simplify").method = pipeline::SimplifyMethod::Voxel;
    EXPECT_NO_THROW(pipeline::check_job(shuffled_scan(), voxel));
}

TEST(Delete, AHoleCutByASelectionIsNotBridgedByTheMesh)
{
    // A depth frame, a rectangle of its image deleted: the mesh leaves the hole open. Before,
    // each row's cut was taken for a simplified run and bridged by long faces across it.
    pipeline::JobState state;
    state.cloud = pipeline::synthesize(synth::DepthFrameParams{}).cloud;
    ensure_line_breaks(state.cloud);
    const SensorView sensor = sensor_camera(state.cloud, 640, 480);
    const std::vector<Vec2d> rect{{200, 150}, {440, 150}, {440, 330}, {200, 330}};
    const pipeline::StepOutcome out = pipeline::delete_points(
        state, {.select = pipeline::PolygonSelection{sensor.camera, rect, false}});
    ASSERT_GT(out.extra["removed"].get<std::size_t>(), 10000u);
    const pipeline::Step& mesh = *pipeline::find_step("mesh");
    pipeline::run_step(mesh, state, mesh.defaults());
    ASSERT_TRUE(state.has_mesh());
    std::size_t bridging = 0;
    for (const Face& f : *state.faces)
    {
        const Vec3d c =
            (state.cloud.world(f[0]) + state.cloud.world(f[1]) + state.cloud.world(f[2])) / 3.0;
        const Vec3d w = sensor.camera.project(c);
        const Vec2d mouse(w.x(), sensor.camera.viewport[3] - w.y());
        bridging += mouse.x() > 205 && mouse.x() < 435 && mouse.y() > 155 && mouse.y() < 325;
    }
    EXPECT_EQ(bridging, 0u) << "faces across the deleted rectangle";
}

TEST(Delete, AMeshKeepsItsFacesAmongTheKeptPoints)
{
    pipeline::JobState state;
    state.cloud = pipeline::sample_scan().cloud;
    ensure_line_breaks(state.cloud);
    const pipeline::Step& mesh = *pipeline::find_step("mesh");
    pipeline::run_step(mesh, state, mesh.defaults());
    const std::vector<Face> before = *state.faces;
    const ScanCloud points = state.cloud;
    BBox upper = bounding_box(points);
    upper.min.z() = upper.center().z();
    const auto in_upper = [&](const Vec3d& p)
    { return (p.array() >= upper.min.array()).all() && (p.array() <= upper.max.array()).all(); };
    pipeline::delete_points(state, {.select = pipeline::BoxSelection{upper}});
    ASSERT_TRUE(state.has_mesh());
    // Every face left is a face of before over three kept points, and every such face is left.
    std::size_t expected = 0;
    for (const Face& f : before)
        expected += !in_upper(points.world(f[0])) && !in_upper(points.world(f[1])) &&
                    !in_upper(points.world(f[2]));
    EXPECT_EQ(state.faces->size(), expected);
    for (const Face& f : *state.faces)
        for (const std::uint32_t v : f)
            EXPECT_FALSE(in_upper(state.cloud.world(v)));
}

// The job's region deletion from a pipeline file: exactly the points in the box go, or all
// but them, before the cleaning steps, and the rest of the job runs on what is left.
TEST(Delete, APipelineFilesRegionDeletesExactlyThePointsInIt)
{
    const ScanCloud scan = pipeline::sample_scan().cloud;
    BBox box = bounding_box(scan);
    box.max.z() = box.center().z();
    auto in_box = [&](const Vec3d& p)
    { return (p.array() >= box.min.array()).all() && (p.array() <= box.max.array()).all(); };
    std::size_t inside = 0;
    for (std::size_t i = 0; i < scan.size(); ++i)
        inside += in_box(scan.world(i));
    ASSERT_GT(inside, scan.size() / 4);
    ASSERT_LT(inside, scan.size());
    const nlohmann::json region = {box.min.x(), box.min.y(), box.min.z(),
                                   box.max.x(), box.max.y(), box.max.z()};
    for (const bool keep : {false, true})
    {
        const nlohmann::json file = {
            {"steps",
             {{{"delete_region", {{"box", region}, {"keep_inside", keep}}}},
              {{"despike", nlohmann::json::object()}}}}};
        const JobParams p = parse_job_params(file.dump(), "region.json");
        const JobResult job = run_job(scan, p);
        ASSERT_EQ(job.report.steps.size(), 2u);
        const auto& step = job.report.steps[0];
        EXPECT_EQ(step.name, "delete region");
        EXPECT_EQ(step.output_points, keep ? inside : scan.size() - inside);
        EXPECT_EQ(step.extra["removed"].get<std::size_t>(), scan.size() - step.output_points);
        for (std::size_t i = 0; i < job.cloud.size(); ++i)
            ASSERT_EQ(in_box(job.cloud.world(i)), keep) << i;
        EXPECT_GT(job.cloud.line_count(), 100u); // the scan lines of what is left
    }
    // A plane: the points on its normal's side go.
    const nlohmann::json plane = {
        {"steps",
         {{{"delete_region",
            {{"plane_point", {0, 0, box.max.z()}}, {"plane_normal", {0, 0, 1}}}}}}}};
    const JobResult upper = run_job(scan, parse_job_params(plane.dump(), "plane.json"));
    for (std::size_t i = 0; i < upper.cloud.size(); ++i)
        ASSERT_LE(upper.cloud.world(i).z(), box.max.z() + 1e-4) << i;
    EXPECT_EQ(upper.cloud.size(), inside);
    // Half a plane, or a box and a plane, is the file's error naming the keys.
    const nlohmann::json half = {{"delete_region", {{"plane_point", {0, 0, 1}}}}};
    EXPECT_THAT([&] { run_job(scan, parse_job_params(half.dump(), "half.json")); },
                testing::ThrowsMessage<InvalidParameter>(
                    testing::HasSubstr("delete_region.plane_normal is needed")));
    const nlohmann::json both = {
        {"delete_region",
         {{"box", region}, {"plane_point", {0, 0, 1}}, {"plane_normal", {0, 0, 1}}}}};
    EXPECT_THAT([&] { run_job(scan, parse_job_params(both.dump(), "both.json")); },
                testing::ThrowsMessage<InvalidParameter>(testing::HasSubstr("not both")));
    const nlohmann::json flat = {
        {"delete_region", {{"plane_point", {0, 0, 1}}, {"plane_normal", {0, 0, 0}}}}};
    EXPECT_THAT([&] { run_job(scan, parse_job_params(flat.dump(), "flat.json")); },
                testing::ThrowsMessage<InvalidParameter>(testing::HasSubstr("must not be 0,0,0")));
    // No region: nothing deleted, said.
    const nlohmann::json none = {{"steps", {{{"delete_region", nlohmann::json::object()}}}}};
    const JobResult same = run_job(scan, parse_job_params(none.dump(), "none.json"));
    EXPECT_EQ(same.cloud.size(), scan.size());
    ASSERT_EQ(same.report.steps[0].warnings.size(), 1u);
    EXPECT_THAT(same.report.steps[0].warnings[0], testing::HasSubstr("nothing deleted"));
}

} // namespace
} // namespace colorsurf
