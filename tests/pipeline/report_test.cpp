// SPDX-License-Identifier: MIT
// The main job's report (pipeline/process.h, report_html.h, simplification_comparison.h): the
// Fig 6.9 comparison keeps what it promises, process() takes every picture from one camera
// through the front's PictureMaker, and the page holds every step with nothing fetched.
#include "colorsurf/pipeline/process.h"
#include "colorsurf/pipeline/report_assets.h"
#include "colorsurf/pipeline/report_html.h"
#include "colorsurf/pipeline/simplification_comparison.h"
#include "colorsurf/synth/synth.h"

#include <algorithm>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <regex>
#include <string>
#include <vector>

namespace colorsurf::pipeline
{
namespace
{

using testing::HasSubstr;

std::vector<std::uint8_t> bytes_of(std::string_view s)
{
    return {s.begin(), s.end()};
}

TEST(Base64, MatchesTheTestVectorsOfRfc4648)
{
    EXPECT_EQ(base64(bytes_of("")), "");
    EXPECT_EQ(base64(bytes_of("f")), "Zg==");
    EXPECT_EQ(base64(bytes_of("fo")), "Zm8=");
    EXPECT_EQ(base64(bytes_of("foo")), "Zm9v");
    EXPECT_EQ(base64(bytes_of("foob")), "Zm9vYg==");
    EXPECT_EQ(base64(bytes_of("fooba")), "Zm9vYmE=");
    EXPECT_EQ(base64(bytes_of("foobar")), "Zm9vYmFy");
    const std::vector<std::uint8_t> high{0xFF, 0xFE, 0xFD, 0x00};
    EXPECT_EQ(base64(high), "//79AA==");
}

// A striped vase: sharp color edges across the lines, which a plain simplification blurs.
ScanCloud striped_scan()
{
    synth::SynthParams p;
    p.lines = 90;
    p.points_per_line = 300;
    p.noise = 0.02;
    return synth::synthesize(p).cloud;
}

TEST(SimplificationComparison, KeepsTheSameCountAndTheColorBoundariesKeepTheColors)
{
    const ScanCloud scan = striped_scan();
    const auto columns = compare_simplifications(scan);
    ASSERT_EQ(columns.size(), 3u);
    EXPECT_EQ(columns[0].state.cloud.size(), scan.size()); // the complete data: every point
    const double plain = double(columns[1].state.cloud.size());
    const double bounded = double(columns[2].state.cloud.size());
    EXPECT_LT(bounded, 0.5 * double(scan.size()));
    EXPECT_NEAR(plain / bounded, 1.0, 0.005);
    for (const auto& c : columns)
    {
        ASSERT_TRUE(c.state.has_mesh()) << c.name;
        EXPECT_GT(c.state.face_count(), c.state.cloud.size()) << c.name;
    }
    // What the figure shows: at the same count, the color edges kept keep the colors.
    ASSERT_TRUE(columns[1].error.color_error && columns[2].error.color_error);
    EXPECT_LT(columns[2].error.color_error->mean, 0.5 * columns[1].error.color_error->mean);
    // And the shape stays within a few chord tolerances of the scan.
    for (int i = 1; i < 3; ++i)
        EXPECT_LT(columns[i].error.a_to_b.max, 4 * columns[2].tolerance) << columns[i].name;
}

TEST(SimplificationComparison, RefusesAScanWithoutLines)
{
    ScanCloud one_line = striped_scan();
    one_line.line_offsets = {0, static_cast<std::uint32_t>(one_line.size())};
    EXPECT_THROW(compare_simplifications(one_line), InvalidInput);
}

// A PictureMaker that records what it was asked to draw.
struct Drawn
{
    std::size_t points = 0, faces = 0;
    Mat4d view;
};

TEST(ProcessJob, TakesEveryPictureFromOneCameraThroughTheFrontsMaker)
{
    const ScanCloud scan = striped_scan();
    std::vector<Drawn> drawn;
    ProcessOptions options;
    options.picture = [&](const ScanCloud& points, std::span<const Face> faces, const Camera& c)
    {
        drawn.push_back({points.size(), faces.size(), c.view});
        return EncodedPicture{"image/png", bytes_of("picture " + std::to_string(drawn.size()))};
    };
    std::vector<std::string> stages;
    const Progress progress([&](std::string_view stage, std::size_t, std::size_t)
                            { stages.emplace_back(stage); },
                            Progress::Clock::duration::zero());
    const ProcessResult r = process(scan, JobParams{}, options, &progress);
    const auto& steps = r.job.report.steps;
    ASSERT_GE(steps.size(), 4u); // delete broken lines, despike, mesh, decimate

    // The input, one "after" per step (each the next one's "before"), the 3 columns of the
    // comparison; the result is the last step's picture, not drawn again.
    ASSERT_EQ(drawn.size(), 1 + steps.size() + 3);
    for (const Drawn& d : drawn)
        EXPECT_TRUE(d.view.isApprox(drawn.front().view));
    EXPECT_EQ(drawn.front().points, scan.size());
    EXPECT_EQ(drawn.front().faces, 0u);
    ASSERT_EQ(r.report.step_pictures.size(), steps.size());
    for (std::size_t i = 0; i < steps.size(); ++i)
    {
        const StepPictures& p = r.report.step_pictures[i];
        EXPECT_EQ(p.step, i);
        EXPECT_EQ(drawn[i + 1].points, steps[i].output_points);
        EXPECT_EQ(drawn[i + 1].faces, steps[i].output_faces);
        // "before" is what the step before it left (the input for the first).
        EXPECT_EQ(p.before.picture.bytes, bytes_of("picture " + std::to_string(i + 1)));
        EXPECT_EQ(p.after.picture.bytes, bytes_of("picture " + std::to_string(i + 2)));
    }
    ASSERT_TRUE(r.report.result_picture);
    EXPECT_EQ(r.report.result_picture->picture.bytes,
              r.report.step_pictures.back().after.picture.bytes);
    EXPECT_EQ(drawn[steps.size()].faces, r.job.faces.size());

    // The quality is the result against the input scan, and the comparison starts from the
    // cleaned scan (what the mesh step started from).
    ASSERT_TRUE(r.quality.is_object());
    EXPECT_EQ(r.quality["a_to_b"]["samples"].get<std::size_t>(), scan.size());
    ASSERT_EQ(r.report.comparison.size(), 3u);
    const auto mesh = std::find_if(steps.begin(), steps.end(),
                                   [](const StepReport& s) { return s.name == "mesh"; });
    ASSERT_NE(mesh, steps.end());
    EXPECT_EQ(r.report.comparison[0].state.cloud.size(), mesh->input_points);
    EXPECT_THAT(stages, testing::IsSupersetOf({"mesh", "decimate", "quality"}));

    // Without a maker: no pictures, the same job.
    const ProcessResult bare = process(scan, JobParams{}, {.comparison = false});
    EXPECT_FALSE(bare.report.input_picture || bare.report.result_picture);
    EXPECT_TRUE(bare.report.step_pictures.empty() && bare.report.comparison.empty());
    EXPECT_EQ(bare.job.faces, r.job.faces);
}

// The comparison starts from the cleaned scan, never from a simplified one (the thesis' chain
// simplifies before it meshes), and is left out for a scan without colors (both columns would
// be the same).
TEST(ProcessJob, ComparesTheCleanedScanAndOnlyWithColors)
{
    const ScanCloud scan = striped_scan();
    const ProcessResult thesis = process(scan, thesis_job(), {.quality = false});
    const auto& steps = thesis.job.report.steps;
    const auto simplify =
        std::find_if(steps.begin(), steps.end(),
                     [](const StepReport& s) { return s.name.rfind("simplify", 0) == 0; });
    ASSERT_NE(simplify, steps.end());
    ASSERT_EQ(thesis.report.comparison.size(), 3u);
    EXPECT_EQ(thesis.report.comparison[0].state.cloud.size(), simplify->input_points);
    EXPECT_GT(simplify->input_points, simplify->output_points);

    ScanCloud gray = scan;
    gray.colors.clear();
    const ProcessResult plain = process(gray, JobParams{}, {.quality = false});
    EXPECT_TRUE(plain.report.comparison.empty());
    EXPECT_FALSE(plain.job.faces.empty());
}

// Text from the report (step names, warnings, parameters, the title) is escaped: a name with
// markup shows as text and adds no element.
TEST(ReportHtml, EscapesEveryText)
{
    HtmlReportInput in;
    in.title = "<b>scan</b>";
    in.report = {{"steps",
                  {{{"name", "<script>alert(1)</script>"},
                    {"params", {{"file", "a\"b&c"}}},
                    {"warnings", {"<img src=x onerror=alert(1)>", 42}}}}},
                 {"warnings", {"<i>top</i>"}}};
    const std::string html = report_html(in);
    EXPECT_THAT(html, testing::Not(HasSubstr("<script>alert")));
    EXPECT_THAT(html, testing::Not(HasSubstr("<img src=x")));
    EXPECT_THAT(html, testing::Not(HasSubstr("<b>scan")));
    EXPECT_THAT(html, testing::Not(HasSubstr("<i>top")));
    EXPECT_THAT(html, HasSubstr("&lt;script&gt;alert(1)&lt;/script&gt;"));
    EXPECT_THAT(html, HasSubstr("file=a&quot;b&amp;c"));
    EXPECT_THAT(html, HasSubstr("<div class=\"warning\">42</div>"));
}

// A result of one point: its camera is degenerate, and the 3D view starts from the iso view
// instead of writing NaN into the page's script; a view that holds no face shows the point.
TEST(ReportHtml, ADegenerateCameraWritesNoStart)
{
    if (three_js().empty())
        GTEST_SKIP() << "built without three.js: no 3D view";
    ScanCloud one;
    one.positions = {Vec3f(1, 2, 3)};
    one.line_offsets = {0, 1};
    HtmlReportInput in;
    in.result = &one;
    in.camera = report_camera(one, 640, 480);
    in.view_max_faces = 0;
    const std::string html = report_html(in);
    EXPECT_THAT(html, HasSubstr("var colorsurfViewStart = null;"));
    EXPECT_THAT(html, HasSubstr("id=\"view-positions\""));
}

TEST(ReportHtml, HoldsEveryStepAndPictureAndFetchesNothing)
{
    const ScanCloud scan = striped_scan();
    ProcessOptions options;
    options.picture = [&](const ScanCloud&, std::span<const Face>, const Camera&) {
        return EncodedPicture{"image/png", bytes_of("\x89PNG not really")};
    };
    ProcessResult r = process(scan, JobParams{}, options);
    HtmlReportInput& in = r.report;
    in.title = "a <test> & its report";
    in.report = to_json(r.job.report);
    in.report["quality"] = r.quality;
    in.result = &r.job.cloud;
    in.result_faces = r.job.faces;
    const std::string html = report_html(in);

    EXPECT_THAT(html, HasSubstr("<title>a &lt;test&gt; &amp; its report</title>"));
    for (const StepReport& s : r.job.report.steps)
        EXPECT_THAT(html, HasSubstr("<td class=\"name\">" + s.name + "</td>"));
    const std::size_t images = 2 + 2 * r.report.step_pictures.size() + 3;
    std::size_t found = 0;
    for (std::size_t at = html.find("<img"); at != std::string::npos;
         at = html.find("<img", at + 1))
        ++found;
    EXPECT_EQ(found, images);
    // Nothing is fetched: every src and href is data or a fragment.
    const std::regex attribute(R"((src|href)\s*=\s*"([^"]*)\")");
    for (auto it = std::sregex_iterator(html.begin(), html.end(), attribute);
         it != std::sregex_iterator(); ++it)
    {
        const std::string url = (*it)[2];
        EXPECT_TRUE(url.rfind("data:", 0) == 0 || url.rfind("#", 0) == 0) << url;
    }
    EXPECT_THAT(html, HasSubstr("id=\"selftest\""));
    if (!three_js().empty())
    {
        EXPECT_THAT(html, HasSubstr("id=\"view3d\""));
        EXPECT_THAT(html, HasSubstr("REVISION")); // three.js itself, embedded
        // The faces of the 3D view are the result's: 12 bytes a face, in base64.
        const std::string open = "<script type=\"application/octet-stream\" id=\"view-faces\">";
        const std::size_t at = html.find(open);
        ASSERT_NE(at, std::string::npos);
        const std::size_t end = html.find("</script>", at);
        EXPECT_EQ(end - at - open.size(), (r.job.faces.size() * 12 + 2) / 3 * 4);
    }
    // A result larger than the view holds shows a sample of its points instead.
    in.view_max_faces = 100;
    const std::string points_only = report_html(in);
    EXPECT_THAT(points_only, testing::Not(HasSubstr("id=\"view-faces\"")));
    EXPECT_THAT(points_only, HasSubstr("more than the view holds"));
}

} // namespace
} // namespace colorsurf::pipeline
