// SPDX-License-Identifier: MIT
// The chapter-6 job (SPEC §12) as measured steps, and the summaries the fronts print.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/decimate.h"
#include "colorsurf/mesh/metrics.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/pipeline/step.h"
#include "colorsurf/pipeline/steps/decimate.h"

#include <array>
#include <chrono>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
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

/// A registered step of a job, switched on or off, with its parameters.
struct StepConfig
{
    const Step* step = nullptr;
    bool enabled = true;
    StepParams params;
    /// Named by the pipeline file (or the caller). A mesh step that is on by default and not
    /// chosen follows the mesh: it is skipped when no mesh is made before it (a job with the
    /// mesh switched off), where a chosen one is an error.
    bool chosen = false;
};

/// The chapter-6 job (SPEC §12): every registered step in order, each with its switch (the
/// step's on_by_default) and its parameters (the step's defaults).
struct JobParams
{
    JobParams();
    std::vector<StepConfig> steps;
    /// The steps as a pipeline file listed them ({"steps": [...]}): only these, in this order,
    /// each as often as listed; to_json writes the list back. Otherwise `steps` holds every
    /// registered step once, in the registry's order.
    bool ordered = false;

    /// The (first) step registered as `key`; throws InvalidParameter for a key no step of the
    /// job has.
    StepConfig& step(std::string_view key);
    const StepConfig& step(std::string_view key) const;
    bool& enabled(std::string_view key) { return step(key).enabled; }
    bool enabled(std::string_view key) const { return step(key).enabled; }
    /// The parameters of step `key` as their struct.
    template <class P>
    P& params(std::string_view key)
    {
        return step(key).params.as<P>();
    }
    template <class P>
    const P& params(std::string_view key) const
    {
        return step(key).params.as<P>();
    }
};

/// The chapter-6 chain as SPEC §12 and the thesis run it: delete broken lines → despike →
/// smooth → chord simplification with color boundaries → triangulate → smooth the mesh (no
/// decimation: the simplification made it light). `process --chain thesis`; the default job
/// (JobParams{}) meshes every point and decimates instead, which measured closer to the input
/// (docs/FIDELITY.md).
JobParams thesis_job();

struct JobResult
{
    ScanCloud cloud;              ///< the processed points; with vertex normals when meshed
    std::vector<Face> faces;      ///< the mesh over `cloud` (empty without a mesh step)
    std::optional<Fitted> fitted; ///< what the fit step made, when it ran
    Report report;                ///< one step per stage that ran
};

/// Checks `params` against the limits of its fields (ParamInfo), naming a field by ctx.name,
/// then runs `step` on `state`, measuring it: points and faces before and after, lines, the
/// milliseconds of the work alone, the resolved parameters, the step's counts and warnings.
/// \throws InvalidInput for a parameter out of its limits, a state the step cannot work on (no
/// scan lines, no mesh), or from the step; TooLarge from the step (a value that would make
/// more than memory holds) naming the field as ctx.name does; Cancelled from ctx.progress. On
/// any exception (one from the progress callback too) `state` is left as it was: the step runs
/// on a copy.
StepReport run_step(const Step& step, JobState& state, const StepParams& params,
                    const StepContext& ctx = {});

/// Throws InvalidInput when the job cannot run to its end on `input` (the scan-line steps and
/// the mesh need scan lines: an unorganized cloud has none; a mesh step needs a mesh step
/// before it), so a front can refuse before any work or output.
void check_job(const ScanCloud& input, const JobParams& params);

/// Runs the enabled steps of the job on `input`, in order, each through run_step(). Line breaks
/// are found on `input` first (ensure_line_breaks) and carried through every step.
/// \throws InvalidInput from check_job() or a step; Cancelled from `progress`.
JobResult run_job(const ScanCloud& input, const JobParams& params = {},
                  const Progress* progress = nullptr);

/// Summary statistics of a cloud, as `colorsurf info` shows them.
struct CloudSummary
{
    std::size_t points = 0;
    std::size_t lines = 0;
    bool unorganized = false; ///< one line in no scan order (is_unorganized)
    std::size_t min_line_points = 0, max_line_points = 0;
    double mean_line_points = 0;
    double min_line_length = 0, max_line_length = 0, mean_line_length = 0; ///< polyline length
    double median_spacing = 0; ///< median distance between neighbours on a line
    BBox bbox;
    bool colors = false;
    std::array<double, 3> mean_color{}; ///< 0..255
    std::array<int, 3> min_color{}, max_color{};
    std::size_t distinct_colors = 0;
    bool intensity = false, normals = false;
    ScanMode mode = ScanMode::Unknown;
    Vec3d origin = Vec3d::Zero();
};

CloudSummary summarize(const ScanCloud& cloud);
nlohmann::json to_json(const CloudSummary& summary);

nlohmann::json to_json(const mesh::MeshStats& stats);
/// hausdorff, mean_distance, a_to_b and b_to_a ({max, mean, samples}), color_error and
/// color_error_delta_e ({mean, p95}, null without colors): the quality keys of every report.
nlohmann::json to_json(const mesh::CompareResult& result);
nlohmann::json to_json(const mesh::TriangulateStats& stats);

/// What the decimate step reports of one decimation.
struct DecimateReport
{
    mesh::DecimateResult result;
    std::optional<mesh::CompareResult> compare; ///< against the reference; none when one is empty
    std::vector<std::string> warnings;
};

/// Decimates `mesh` in place (mesh::decimate) and, with `quality`, compares it with
/// `reference`: the step's input, or for the further levels of an LOD chain the chain's input.
DecimateReport decimate_against(TriMesh& mesh, const TriMesh& reference,
                                const mesh::DecimateParams& params,
                                const Progress* progress = nullptr, bool quality = true);

/// max_edge, closure and organized, as the job report and `colorsurf mesh --json` print them.
nlohmann::json to_json(const mesh::TriangulateParams& params);

} // namespace colorsurf::pipeline
