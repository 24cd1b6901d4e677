// SPDX-License-Identifier: MIT
// A job: registered steps switched on or off with their parameters (JobParams, the pipeline
// file's content), run one after the other through run_step, each a measured transaction.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/pipeline/report.h"
#include "colorsurf/pipeline/step.h"

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace colorsurf::pipeline
{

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
    /// The file formats the job's result is written in, as extensions without the dot
    /// ({"export": ["ply", "glb"]} in a pipeline file); empty: the front's default. The front
    /// checks them (io knows the formats).
    std::vector<std::string> exports;
    /// Levels of detail made from the result ({"lod": [0.5, 0.25]}): each a fraction of the
    /// result's faces, each decimated from the level before (pipeline/process.h).
    std::vector<double> lods;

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
/// on a copy. `kept`, when given, receives for a step that deletes points (Step::deletes) which
/// of the input points it kept (StepOutcome::kept), and is emptied for any other step.
StepReport run_step(const Step& step, JobState& state, const StepParams& params,
                    const StepContext& ctx = {}, Keep* kept = nullptr);

/// Throws InvalidInput when the job cannot run to its end on `input` (the scan-line steps and
/// the mesh need scan lines: an unorganized cloud has none; a mesh step needs a mesh step
/// before it), so a front can refuse before any work or output.
void check_job(const ScanCloud& input, const JobParams& params);

/// Whether the job, as it will run (unchosen mesh steps without a mesh skipped), ends with a
/// mesh.
bool ends_with_mesh(const JobParams& params);

/// Called after each step of a job with the step's report and the state it left (a report's
/// pictures of each step are taken here).
using StepObserver =
    std::function<void(const Step& step, const StepReport& report, const JobState& after)>;

/// Runs the enabled steps of the job on `input`, in order, each through run_step(). Line breaks
/// are found on `input` first (ensure_line_breaks) and carried through every step. `observe`,
/// when set, sees the state after each step.
/// \throws InvalidInput from check_job() or a step; Cancelled from `progress`; whatever
/// `observe` throws.
JobResult run_job(const ScanCloud& input, const JobParams& params = {},
                  const Progress* progress = nullptr, const StepObserver& observe = {});

} // namespace colorsurf::pipeline
