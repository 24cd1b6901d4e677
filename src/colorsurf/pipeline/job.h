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

/// How a job takes its input (issue 31): along the input's scan lines, organized into its
/// sensor's grid first, or as a surface reconstructed without scan lines.
struct JobRoute
{
    std::string route = "scan lines";  ///< "scan lines", "organize" or "reconstruct"
    std::string reason;                ///< why, in a line
    std::vector<std::string> warnings; ///< each step skipped or replaced, named
};

/// {"route", "reason"}, as report.json's "route".
nlohmann::json to_json(const JobRoute& route);

/// Whether `input` has no scan lines to mesh between (one line, its points in no order or in a
/// scan's order written without its lines): route_job takes it through organize or reconstruct.
bool lacks_lines(const ScanCloud& input);

/// \brief The job as it runs on `input`, the one rule for a cloud without lines (lacks_lines):
/// with a sensor pose (the organize step switched on, or its viewpoint given: a front passes the
/// file's VIEWPOINT there) the organize step runs first and the rest as usual; without one, each
/// step that works along scan lines and that the pipeline file did not choose is skipped (a
/// warning each), and the mesh step's place is taken by the reconstruct step. A line step the
/// file chose stays, and check_job refuses it. A cloud with scan lines runs as given.
JobParams route_job(const ScanCloud& input, const JobParams& params, JobRoute* route = nullptr);

/// Gives the job's organize step (when it has one) a sensor pose where the pipeline gave none:
/// a front passes the file's (a PCD's VIEWPOINT origin, and its view direction when the file
/// turns the sensor). Returns whether the step took it.
bool set_sensor_pose(JobParams& params, const Vec3d& viewpoint,
                     const std::optional<Vec3d>& direction = {});

struct JobResult
{
    ScanCloud cloud;              ///< the processed points; with vertex normals when meshed
    std::vector<Face> faces;      ///< the mesh over `cloud` (empty without a mesh step)
    std::optional<Fitted> fitted; ///< what the fit step made, when it ran
    Report report;                ///< one step per stage that ran
    JobRoute route;               ///< how the job took its input (route_job)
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

/// Throws InvalidInput when the job, as route_job() makes it for `input`, cannot run to its end
/// (a scan-line step the pipeline file chose on a cloud without scan lines; a mesh step needs a
/// mesh step before it), so a front can refuse before any work or output.
void check_job(const ScanCloud& input, const JobParams& params);

/// Whether the job, as it will run (unchosen mesh steps without a mesh skipped), ends with a
/// mesh.
bool ends_with_mesh(const JobParams& params);

/// Called after each step of a job with the step's report and the state it left (a report's
/// pictures of each step are taken here).
using StepObserver =
    std::function<void(const Step& step, const StepReport& report, const JobState& after)>;

/// Runs the enabled steps of the job as route_job() makes it for `input`, in order, each through
/// run_step() (JobResult::route says which route and why). Line breaks
/// are found on `input` first (ensure_line_breaks) and carried through every step. `observe`,
/// when set, sees the state after each step.
/// \throws InvalidInput from check_job() or a step; Cancelled from `progress`; whatever
/// `observe` throws.
JobResult run_job(const ScanCloud& input, const JobParams& params = {},
                  const Progress* progress = nullptr, const StepObserver& observe = {});

} // namespace colorsurf::pipeline
