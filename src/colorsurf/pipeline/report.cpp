// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/report.h"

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

nlohmann::json to_json(const mesh::CompareResult& r)
{
    auto side = [](const mesh::DistanceStats& s)
    {
        return nlohmann::json{{"max", s.max},
                              {"mean", s.mean},
                              {"samples", s.samples},
                              {"unused_vertices", s.unused_vertices}};
    };
    auto color = [](const std::optional<mesh::ColorErrorStats>& c) {
        return c ? nlohmann::json{{"mean", c->mean}, {"p95", c->p95}} : nlohmann::json(nullptr);
    };
    return {{"hausdorff", r.hausdorff},
            {"mean_distance", r.mean_distance},
            {"a_to_b", side(r.a_to_b)},
            {"b_to_a", side(r.b_to_a)},
            {"color_error", color(r.color_error)},
            {"color_error_delta_e", color(r.color_error_delta_e)}};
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
            {"flipped", s.flipped},
            {"orientation", s.orientation}};
}

} // namespace colorsurf::pipeline
