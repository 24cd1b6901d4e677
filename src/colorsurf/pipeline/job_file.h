// SPDX-License-Identifier: MIT
// The pipeline file of `colorsurf process --pipeline PIPELINE.json`: which steps of the job run,
// with which parameters (DESIGN.md, CLI contract).
#pragma once

#include "colorsurf/pipeline/pipeline.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>

namespace colorsurf::pipeline
{

/// \brief Parses a pipeline file: a JSON object with one key per step of the job, in any
/// order: "delete_broken_lines", "despike", "smooth", "simplify", "mesh". A step's value is
/// false (skip it), true (run it with the defaults) or an object of parameters (run it with
/// them; omitted ones keep their defaults). Steps left out run with their defaults. The
/// parameter names are those the job's report prints under each step's "params", so a
/// report's values can be pasted back:
///   delete_broken_lines: min_points, min_length
///   despike: max_angle, max_height, max_run, return_factor
///   smooth: filter (median|mean|gaussian), window, iterations, sigma, anti_shrink, lambda, mu,
///           max_gap
///   simplify: tolerance, color_boundary, color_metric (l1|l2|deltae76), tau, across_lines
///   mesh: max_edge, closure (auto|open|closed), organized, normals (unweighted|area|angle)
/// Scale parameters at 0 keep their data-derived defaults. Values are checked by the steps
/// themselves when the job runs.
/// \throws ParseError naming `source` (and the line for malformed JSON) for malformed JSON, an
/// unknown step or parameter, or a value of the wrong type.
JobParams parse_job_params(std::string_view json, const std::filesystem::path& source);

/// The job's parameters in the pipeline-file form (what parse_job_params() reads back).
nlohmann::json to_json(const JobParams& params);

} // namespace colorsurf::pipeline
