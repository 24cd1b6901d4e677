// SPDX-License-Identifier: MIT
// What a job reports: each step's counts, time, parameters and warnings, and the JSON of the
// results the steps measure (mesh statistics, surface comparisons, triangulations).
#pragma once

#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/mesh/triangulate.h"

#include <chrono>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace colorsurf::pipeline
{

/// One step of a job: what went in, what came out, how long the work alone took.
struct StepReport
{
    std::string name;
    std::size_t input_points = 0;
    std::size_t output_points = 0;
    std::size_t input_faces = 0;
    std::size_t output_faces = 0;
    double ms = 0.0;
    nlohmann::json params = nlohmann::json::object(); ///< the parameters used
    nlohmann::json extra = nlohmann::json::object();  ///< step-specific counts and quality
    std::vector<std::string> warnings; ///< what a user should look at (the fronts print them)
};

/// The steps of a job in order.
struct Report
{
    std::vector<StepReport> steps;
    double total_ms() const;
};

nlohmann::json to_json(const StepReport& step);
nlohmann::json to_json(const Report& report);

/// Milliseconds taken by fn() (steady clock), and fn's result.
template <class F>
auto timed(F&& fn)
{
    const auto t0 = std::chrono::steady_clock::now();
    auto result = fn();
    const auto t1 = std::chrono::steady_clock::now();
    return std::pair{std::move(result), std::chrono::duration<double, std::milli>(t1 - t0).count()};
}

nlohmann::json to_json(const mesh::MeshStats& stats);
/// hausdorff, mean_distance, a_to_b and b_to_a ({max, mean, samples}), color_error and
/// color_error_delta_e ({mean, p95}, null without colors): the quality keys of every report.
nlohmann::json to_json(const mesh::CompareResult& result);
nlohmann::json to_json(const mesh::TriangulateStats& stats);

/// max_edge, closure and organized, as the job report and `colorsurf mesh --json` print them.
nlohmann::json to_json(const mesh::TriangulateParams& params);

} // namespace colorsurf::pipeline
