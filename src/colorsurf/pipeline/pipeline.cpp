// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/pipeline.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/scan/spacing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_set>

namespace colorsurf::pipeline
{

double Report::total_ms() const
{
    double sum = 0;
    for (const auto& s : steps)
        sum += s.ms;
    return sum;
}

nlohmann::json to_json(const StepReport& step)
{
    nlohmann::json j = {{"name", step.name},
                        {"input_points", step.input_points},
                        {"output_points", step.output_points},
                        {"input_faces", step.input_faces},
                        {"output_faces", step.output_faces},
                        {"ms", step.ms},
                        {"params", step.params}};
    for (const auto& [key, value] : step.extra.items())
        j[key] = value;
    if (!step.warnings.empty())
        j["warnings"] = step.warnings;
    return j;
}

nlohmann::json to_json(const Report& report)
{
    nlohmann::json steps = nlohmann::json::array();
    for (const auto& s : report.steps)
        steps.push_back(to_json(s));
    nlohmann::json j = {{"steps", steps}, {"ms", report.total_ms()}};
    if (!report.steps.empty())
    {
        j["input_points"] = report.steps.front().input_points;
        j["input_faces"] = report.steps.front().input_faces;
        j["output_points"] = report.steps.back().output_points;
        j["output_faces"] = report.steps.back().output_faces;
    }
    return j;
}

namespace
{

StepReport make_step(std::string name, const ScanCloud& in, const ScanCloud& out, double ms)
{
    StepReport s;
    s.name = std::move(name);
    s.input_points = in.size();
    s.output_points = out.size();
    s.ms = ms;
    s.extra = {{"input_lines", in.line_count()}, {"output_lines", out.line_count()}};
    return s;
}

} // namespace

std::string removal_warning(std::string_view step, std::size_t input_points,
                            std::size_t output_points, std::string_view check)
{
    if (input_points == 0 || output_points >= input_points)
        return {};
    const std::size_t removed = input_points - output_points;
    const double share = double(removed) / double(input_points);
    if (share <= kRemovalWarningShare)
        return {};
    char percent[32];
    std::snprintf(percent, sizeof percent, "%.1f", 100.0 * share);
    return std::string(step) + " removed " + percent + " % of the points (" +
           std::to_string(removed) + " of " + std::to_string(input_points) +
           "): more than cleaning should; check " + std::string(check);
}

void check_job(const ScanCloud& input, const JobParams& params)
{
    const bool line_steps = params.delete_broken_lines || params.despike || params.smooth ||
                            params.simplify || params.build_mesh;
    if (line_steps && input.line_count() < 2)
        throw InvalidInput(
            "the job's steps work along scan lines, and this cloud has " +
            std::to_string(input.line_count()) +
            " (an unorganized cloud: read it from a format with lines, e.g. ASC with Sendscan, "
            "PTX, organized PCD, PLY with scan_line or range_grid), or switch the line steps "
            "and the mesh off in the pipeline file");
}

JobResult run_job(const ScanCloud& input, const JobParams& params, const Progress* progress)
{
    check_job(input, params);
    JobResult job;
    job.cloud = input;
    // Breaks are found on the scan as read: what the steps remove later is no gap.
    ensure_line_breaks(job.cloud);
    const int stages = params.delete_broken_lines + params.despike + params.smooth +
                       params.simplify + params.build_mesh;
    int done = 0;
    auto next = [&](std::string_view stage)
    { report(progress, stage, done++, std::size_t(stages)); };

    if (params.delete_broken_lines)
    {
        next("broken lines");
        auto [out, ms] = timed(
            [&]
            {
                return select_points(
                    job.cloud, inverted(scan::select_broken_lines(job.cloud, params.broken_lines)));
            });
        job.report.steps.push_back(make_step("delete broken lines", job.cloud, out, ms));
        job.report.steps.back().params = {{"min_points", params.broken_lines.min_points},
                                          {"min_length", params.broken_lines.min_length},
                                          {"min_share", params.broken_lines.min_share}};
        if (auto w = removal_warning("delete broken lines", job.cloud.size(), out.size(),
                                     "broken_lines.min_points, min_length, min_share");
            !w.empty())
            job.report.steps.back().warnings.push_back(std::move(w));
        job.cloud = std::move(out);
    }
    if (params.despike)
    {
        next("despike");
        auto [r, ms] = timed([&] { return scan::remove_spikes(job.cloud, params.spikes); });
        ScanCloud out = select_points(job.cloud, r.keep);
        job.report.steps.push_back(make_step("despike", job.cloud, out, ms));
        job.report.steps.back().params = {{"max_angle", r.params.max_angle_deg},
                                          {"max_height", r.params.max_height},
                                          {"max_run", r.params.max_run}};
        job.report.steps.back().extra.update(
            {{"single_spikes", r.single_spikes}, {"run_spikes", r.run_spikes}});
        if (auto w = removal_warning("despike", job.cloud.size(), out.size(),
                                     "despike.max_height, max_angle");
            !w.empty())
            job.report.steps.back().warnings.push_back(std::move(w));
        job.cloud = std::move(out);
    }
    if (params.smooth)
    {
        next("smooth");
        const std::size_t n = job.cloud.size();
        auto [used, ms] = timed([&] { return scan::smooth_lines(job.cloud, params.smoothing); });
        job.report.steps.push_back(make_step("smooth", job.cloud, job.cloud, ms));
        job.report.steps.back().input_points = n;
        const char* filters[] = {"median", "mean", "gaussian"};
        job.report.steps.back().params = {{"filter", filters[static_cast<int>(used.filter)]},
                                          {"window", used.window},
                                          {"iterations", used.iterations},
                                          {"anti_shrink", used.anti_shrink}};
    }
    if (params.simplify)
    {
        next("simplify");
        auto [out, ms] = timed(
            [&]
            { return select_points(job.cloud, scan::simplify_chord(job.cloud, params.chord)); });
        job.report.steps.push_back(make_step("simplify chord", job.cloud, out, ms));
        job.report.steps.back().params = {
            {"tolerance", params.chord.tolerance}, // 0: derived per point (local_chord_tolerance)
            {"tolerance_per_point", params.chord.tolerance == 0.0},
            {"color_boundary", params.chord.color.enabled},
            {"tau", params.chord.color.threshold > 0
                        ? params.chord.color.threshold
                        : scan::default_threshold(params.chord.color.metric)}};
        job.cloud = std::move(out);
    }
    if (params.build_mesh)
    {
        next("mesh");
        auto [r, ms] = timed(
            [&]
            {
                mesh::TriangulateResult t = mesh::triangulate_scan(job.cloud, params.triangulation);
                mesh::compute_normals(t.mesh, params.normals);
                return t;
            });
        StepReport step = make_step("mesh", job.cloud, job.cloud, ms);
        step.output_faces = r.mesh.face_count();
        step.params = to_json(params.triangulation);
        step.params["normals"] = to_string(params.normals);
        step.extra.update(to_json(r.stats));
        if (r.mesh.face_count() == 0)
            step.warnings.push_back("the mesh step made no triangle: the lines are too far apart "
                                    "for the edge limit, or too short; check mesh.max_edge");
        job.report.steps.push_back(std::move(step));
        job.cloud.normals = std::move(r.mesh.normals);
        job.faces = std::move(r.mesh.faces);
    }
    report(progress, "done", std::size_t(stages), std::size_t(stages));
    return job;
}

scan::SynthParams sample_scan_params()
{
    return {.object = scan::SynthObject::Vase,
            .mode = ScanMode::Rotating,
            .lines = 240,
            .points_per_line = 500,
            .size = 100.0,
            .noise = 0.02,
            .spike_rate = 0.002,
            .platform = true,
            .broken_lines = 4,
            .seed = 2026};
}

CloudSummary summarize(const ScanCloud& cloud)
{
    CloudSummary s;
    s.points = cloud.size();
    s.lines = cloud.empty() ? 0 : cloud.line_count();
    s.bbox = bounding_box(cloud);
    s.colors = cloud.has_colors();
    s.intensity = cloud.has_intensity();
    s.normals = cloud.has_normals();
    s.mode = cloud.mode;
    s.origin = cloud.origin;
    if (cloud.empty())
        return s;

    s.min_line_points = cloud.size();
    s.median_spacing = scan::median_spacing(cloud);
    double total_length = 0;
    s.min_line_length = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        s.min_line_points = std::min(s.min_line_points, end - begin);
        s.max_line_points = std::max(s.max_line_points, end - begin);
        double length = 0;
        for (std::size_t i = begin + 1; i < end; ++i)
        {
            length += (cloud.positions[i] - cloud.positions[i - 1]).norm();
        }
        total_length += length;
        s.min_line_length = std::min(s.min_line_length, length);
        s.max_line_length = std::max(s.max_line_length, length);
    }
    s.mean_line_points = double(cloud.size()) / double(s.lines);
    s.mean_line_length = total_length / double(s.lines);
    if (s.colors)
    {
        std::array<double, 3> sum{};
        s.min_color = {255, 255, 255};
        std::unordered_set<std::uint32_t> distinct;
        for (const Rgb8& c : cloud.colors)
        {
            const int v[3] = {c.r, c.g, c.b};
            for (int a = 0; a < 3; ++a)
            {
                sum[a] += v[a];
                s.min_color[a] = std::min(s.min_color[a], v[a]);
                s.max_color[a] = std::max(s.max_color[a], v[a]);
            }
            if (distinct.size() < 65536)
                distinct.insert(std::uint32_t{c.r} << 16 | std::uint32_t{c.g} << 8 | c.b);
        }
        for (int a = 0; a < 3; ++a)
            s.mean_color[a] = sum[a] / double(cloud.size());
        s.distinct_colors = distinct.size();
    }
    return s;
}

nlohmann::json to_json(const CloudSummary& s)
{
    auto vec = [](const Vec3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    nlohmann::json j = {
        {"points", s.points},
        {"lines", s.lines},
        {"colors", s.colors},
        {"intensity", s.intensity},
        {"normals", s.normals},
        {"mode", std::string(to_string(s.mode))},
        {"origin", vec(s.origin)},
        {"line_points",
         {{"min", s.min_line_points}, {"max", s.max_line_points}, {"mean", s.mean_line_points}}},
        {"line_length",
         {{"min", s.points ? s.min_line_length : 0.0},
          {"max", s.max_line_length},
          {"mean", s.mean_line_length}}},
        {"median_spacing", s.median_spacing},
    };
    j["bbox"] = s.bbox.empty() ? nlohmann::json(nullptr)
                               : nlohmann::json{{"min", vec(s.bbox.min)}, {"max", vec(s.bbox.max)}};
    if (s.colors)
        j["color_stats"] = {{"mean", s.mean_color},
                            {"min", s.min_color},
                            {"max", s.max_color},
                            {"distinct", s.distinct_colors},
                            {"distinct_capped_at", 65536}};
    return j;
}

nlohmann::json to_json(const mesh::MeshStats& s)
{
    return {{"vertices", s.vertices},
            {"faces", s.faces},
            {"edges", s.edges},
            {"boundary_edges", s.boundary_edges},
            {"boundary_loops", s.boundary_loops},
            {"non_manifold_edges", s.non_manifold_edges},
            {"inconsistent_edges", s.inconsistent_edges},
            {"non_manifold_vertices", s.non_manifold_vertices},
            {"degenerate_faces", s.degenerate_faces},
            {"isolated_vertices", s.isolated_vertices},
            {"components", s.components},
            {"edge_min", s.edge_min},
            {"edge_mean", s.edge_mean},
            {"edge_max", s.edge_max},
            {"area", s.area},
            {"clean_manifold", s.is_clean_manifold()}};
}

nlohmann::json to_json(const mesh::TriangulateParams& p)
{
    return {{"max_edge", p.max_edge},
            {"closure", mesh::to_string(p.closure)},
            {"organized", p.organized}};
}

nlohmann::json to_json(const mesh::TriangulateStats& s)
{
    auto limit = [](double v)
    { return std::isinf(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    return {{"triangles", s.triangles},
            {"strips", s.strips},
            {"organized_strips", s.organized_strips},
            {"long_edge_skipped", s.long_edge_skipped},
            {"break_skipped", s.break_skipped},
            {"stray_lines", s.stray_lines},
            {"across_by_range", s.across_by_range},
            {"across_limits", s.across_limits},
            {"degenerate_skipped", s.degenerate_skipped},
            {"reversed_lines", s.reversed_lines},
            {"max_edge_along", limit(s.max_edge_along)},
            {"max_edge_across", limit(s.max_edge_across)},
            {"closed", s.closed},
            {"flipped", s.flipped}};
}

nlohmann::json to_json(const scan::SynthParams& p, const scan::SynthTruth& truth)
{
    auto indices = [](const Mask& m)
    {
        std::vector<std::size_t> out;
        for (std::size_t i = 0; i < m.size(); ++i)
            if (m[i])
                out.push_back(i);
        return out;
    };
    return {{"params",
             {{"object", std::string(scan::to_string(p.object))},
              {"mode", std::string(to_string(p.mode))},
              {"lines", p.lines},
              {"points_per_line", p.points_per_line},
              {"size", p.size},
              {"noise", p.noise},
              {"spike_rate", p.spike_rate},
              {"spike_height", p.spike_height},
              {"platform", p.platform},
              {"broken_lines", p.broken_lines},
              {"seed", p.seed}}},
            {"spacing", truth.spacing},
            {"spikes", indices(truth.spike)},
            {"platform", indices(truth.platform)},
            {"broken_lines", truth.broken_lines}};
}

nlohmann::json to_json(const scan::DepthFrameParams& p, const scan::SynthTruth& truth)
{
    nlohmann::json spikes = nlohmann::json::array();
    for (std::size_t i = 0; i < truth.spike.size(); ++i)
        if (truth.spike[i])
            spikes.push_back(i);
    return {{"params",
             {{"mode", "depth"},
              {"width", p.width},
              {"height", p.height},
              {"fov_deg", p.fov_deg},
              {"focal_length", scan::depth_frame_focal_length(p)},
              {"noise", p.noise},
              {"quantization", p.quantization},
              {"dropouts", p.dropouts},
              {"spike_rate", p.spike_rate},
              {"shadow", p.shadow},
              {"seed", p.seed}}},
            {"spacing", truth.spacing},
            {"spikes", std::move(spikes)},
            {"platform", nlohmann::json::array()},
            {"broken_lines", truth.broken_lines}};
}

} // namespace colorsurf::pipeline
