// SPDX-License-Identifier: MIT
// The pipeline file of `colorsurf process --pipeline PIPELINE.json`: which steps of the job run,
// with which parameters (DESIGN.md, CLI contract).
#pragma once

#include "colorsurf/pipeline/job.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string_view>

namespace colorsurf::pipeline
{

/// \brief Parses a pipeline file: a JSON object with one key per registered step (steps()),
/// in any order. A step's value is false (skip it), true (run it with the defaults) or an
/// object of parameters (run it with them; omitted ones keep their defaults). Steps left out
/// keep their default switch (Step::on_by_default). The parameter names are the keys of each
/// step's fields (visit_params beside its parameter struct), the same the job's report prints
/// under each step's "params", so a report's values can be pasted back. docs/PIPELINE.md lists
/// them. Scale parameters at 0 keep their data-derived defaults.
/// \throws ParseError naming `source` (and the line for malformed JSON) for malformed JSON, an
/// unknown step or parameter, a value of the wrong type or out of its limits.
/// `base`: the switches and parameters of the steps the file leaves out (the default job, or
/// another chain such as thesis_job()).
/// The ordered form {"steps": [{"despike": {}}, {"mesh": {}}, {"decimate": {"ratio": 0.2}},
/// {"smooth_mesh": {}}]} runs exactly the steps listed, in that order, as often as listed
/// (JobParams::ordered; `base` is not used); each entry is an object with one key, the step's
/// name, whose value is read as above.
JobParams parse_job_params(std::string_view json, const std::filesystem::path& source,
                           JobParams base = {});

/// Reads one step's parameters from a JSON object as a pipeline file gives them ({"ratio":
/// 0.2}) into `params`, with the rules of parse_job_params(): unknown keys, wrong types and
/// values out of their limits refused naming `source`, default targets dropped when one is
/// given, conditions applied. For fronts that take a step's parameters one by one (the
/// viewer's scripts).
/// \throws ParseError naming `source`.
void read_step_params(const nlohmann::json& j, const Step& step, StepParams& params,
                      const std::filesystem::path& source);

/// The job's parameters in the pipeline-file form (what parse_job_params() reads back).
nlohmann::json to_json(const JobParams& params);

} // namespace colorsurf::pipeline
