// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/job.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <variant>

namespace colorsurf::pipeline
{

JobParams::JobParams()
{
    for (const Step& s : pipeline::steps())
        steps.push_back({&s, s.on_by_default, s.job_defaults ? s.job_defaults() : s.defaults()});
}

JobParams thesis_job()
{
    JobParams p;
    for (const std::string_view key : {"smooth", "simplify", "smooth_mesh"})
        p.enabled(key) = true;
    p.enabled("decimate") = false;
    return p;
}

StepConfig& JobParams::step(std::string_view key)
{
    for (StepConfig& c : steps)
        if (c.step->key == key)
            return c;
    std::string list;
    for (const StepConfig& c : steps)
        list += (list.empty() ? "" : ", ") + std::string(c.step->key);
    throw InvalidParameter("JobParams: no step \"" + std::string(key) + "\" (steps: " + list + ")");
}

const StepConfig& JobParams::step(std::string_view key) const
{
    return const_cast<JobParams*>(this)->step(key);
}

namespace
{

// What a line step says of an unorganized cloud (SPEC §0: it never guesses silently), from the
// command and from the job alike.
std::string unorganized_message(const Step& step)
{
    return "step \"" + std::string(step.key) +
           "\" works along scan lines, and this cloud is unorganized: one line whose consecutive "
           "points are not neighbours (the file's order is no scan order), so the step would move "
           "points along it. Read the scan from a format with scan lines (ASC with Sendscan, PTX, "
           "organized PCD, PLY with scan_line or range_grid), give the sensor's viewpoint "
           "(organize.viewpoint) to organize it, or use a step that needs none "
           "(outliers, simplify with method voxel, reconstruct); the mesh needs scan lines too";
}

// The first point a step left at a non-finite place (an overflow the limits could not
// foresee), or npos.
std::size_t first_non_finite(std::span<const Vec3f> positions)
{
    for (std::size_t i = 0; i < positions.size(); ++i)
        if (!positions[i].allFinite())
            return i;
    return std::size_t(-1);
}

// A step's result is one sound geometry: every channel one value per point, lines that cover
// the points, faces within them (a mesh step that did not give back what lend_mesh lent fails
// here). A broken one is the step's bug, named as such.
void check_geometry(const Step& step, const JobState& state)
{
    try
    {
        validate(state.cloud);
        if (state.faces)
            for (const Face& f : *state.faces)
                for (const std::uint32_t v : f)
                    if (v >= state.cloud.size())
                        throw InvalidInput("a face refers to vertex " + std::to_string(v) + " of " +
                                           std::to_string(state.cloud.size()));
    }
    catch (const InvalidInput& e)
    {
        throw Error("internal error: step \"" + std::string(step.key) +
                    "\" left an inconsistent geometry: " + e.what());
    }
}

} // namespace

StepReport run_step(const Step& step, JobState& state, const StepParams& params,
                    const StepContext& ctx, Keep* kept)
{
    StepParams checked = params;
    for (const ParamField& f : checked.fields())
        if (const auto* number = std::get_if<double*>(&f.ref))
            check_limits(f.info, **number, ctx.name(step.key, f.info));
        else if (const auto* count = std::get_if<std::uint32_t*>(&f.ref))
            check_limits(f.info, double(**count), ctx.name(step.key, f.info));
    if (step.needs_mesh && !state.has_mesh())
        throw InvalidInput(std::string(step.title) + " works on a mesh, and there is none yet "
                                                     "(run the mesh step before it, or give a "
                                                     "mesh file)");
    if (needs_lines(step, params) && is_unorganized(state.cloud))
        throw InvalidInput(unorganized_message(step));
    StepReport r;
    r.name = std::string(step.title);
    r.input_points = state.cloud.size();
    r.input_faces = state.face_count();
    const std::size_t input_lines = state.cloud.line_count();
    // A transaction: the step works on a copy, which replaces the state only once the step
    // has finished and its result is sound. An error, a cancel or an exception from the progress
    // callback leaves `state` as it was, bit for bit.
    JobState work = state;
    auto [outcome, ms] = timed(
        [&]
        {
            try
            {
                return step.run(work, params, ctx);
            }
            catch (const TooLarge& e)
            {
                // The algorithm names the field as Struct.key; the user typed --key or step.key.
                for (const ParamField& f : checked.fields())
                    if (f.info.key == e.key())
                        throw e.named(ctx.name(step.key, f.info));
                throw;
            }
            catch (const InvalidParameter& e)
            {
                throw InvalidParameter(front_names(e.what(), checked.fields(),
                                                   [&](const ParamInfo& info)
                                                   { return ctx.name(step.key, info); }));
            }
        });
    if (const std::size_t bad = first_non_finite(work.cloud.positions); bad != std::size_t(-1))
        throw InvalidInput("step \"" + std::string(step.key) + "\" moved point " +
                           std::to_string(bad) +
                           " to a non-finite place: its parameters overflow on this data (" +
                           params_to_json(params).dump() + ")");
    check_geometry(step, work);
    if (step.deletes && (!outcome.kept || outcome.kept->size() != r.input_points ||
                         outcome.kept->count() != work.cloud.size()))
        throw InvalidInput("internal error: step \"" + std::string(step.key) +
                           "\" deletes points and did not say which it kept (" +
                           (outcome.kept ? std::to_string(outcome.kept->count()) + " of " +
                                               std::to_string(outcome.kept->size()) + " flags set"
                                         : std::string("no flags")) +
                           " for " + std::to_string(r.input_points) + " -> " +
                           std::to_string(work.cloud.size()) + " points)");
    if (!step.needs_mesh && !step.makes_mesh && !step.keeps_points && !step.moves_whole)
        work.faces.reset(); // the points changed under them
    state = std::move(work);
    r.ms = ms;
    r.output_points = state.cloud.size();
    r.output_faces = state.face_count();
    if (!outcome.name.empty())
        r.name = std::move(outcome.name);
    r.params = std::move(outcome.params);
    r.extra = {{"input_lines", input_lines}, {"output_lines", state.cloud.line_count()}};
    r.extra.update(outcome.extra);
    r.warnings = std::move(outcome.warnings);
    if (kept)
        *kept = step.deletes ? std::move(*outcome.kept) : Keep();
    return r;
}

namespace
{

// Whether the job has a mesh after `step`, having one (`before`) or not: a mesh step makes one,
// a step that is no mesh step changes the points under it (a step that keeps the points keeps
// it too).
bool mesh_after(const Step& step, bool before)
{
    if (step.makes_mesh)
        return true;
    return before && (step.needs_mesh || step.keeps_points || step.moves_whole);
}

// The steps the job runs, in order: the enabled ones, less the unchosen default mesh steps
// that have no mesh to work on (StepConfig::chosen).
std::vector<const StepConfig*> steps_to_run(const JobParams& params)
{
    std::vector<const StepConfig*> out;
    bool mesh = false;
    for (const StepConfig& c : params.steps)
    {
        if (!c.enabled)
            continue;
        if (c.step->needs_mesh && !mesh && !c.chosen && c.step->on_by_default)
            continue;
        out.push_back(&c);
        mesh = mesh_after(*c.step, mesh);
    }
    return out;
}

} // namespace

bool ends_with_mesh(const JobParams& params)
{
    bool mesh = false;
    for (const StepConfig* c : steps_to_run(params))
        mesh = mesh_after(*c->step, mesh);
    return mesh;
}

namespace
{

// Whether the organize step has a viewpoint: it then gives the cloud scan lines.
bool has_viewpoint(const StepConfig& organize)
{
    StepParams params = organize.params; // fields() views a struct it may write
    for (const ParamField& f : params.fields())
        if (f.info.key == "viewpoint")
            return !vector_values(f.ref).empty();
    return false;
}

} // namespace

nlohmann::json to_json(const JobRoute& route)
{
    return {{"route", route.route}, {"reason", route.reason}};
}

bool lacks_lines(const ScanCloud& input)
{
    // One line has no neighbouring line to triangulate against, whether its points are in no
    // order (unorganized) or in a scan's order written without its lines (an XYZ export).
    return input.line_count() < 2 && input.size() >= 4;
}

JobParams route_job(const ScanCloud& input, const JobParams& params, JobRoute* route)
{
    JobRoute taken;
    JobParams out = params;
    auto find = [&](std::string_view key) -> StepConfig*
    {
        for (StepConfig& c : out.steps)
            if (c.step->key == key)
                return &c;
        return nullptr;
    };
    StepConfig* organize = find("organize");
    const bool posed = organize && has_viewpoint(*organize);
    const bool no_lines = lacks_lines(input);
    const std::string what = is_unorganized(input)
                                 ? "the cloud is unorganized (no scan lines)"
                                 : "the cloud is one line of " + std::to_string(input.size()) +
                                       " points (no scan lines to mesh between)";
    if (!no_lines)
    {
        if (organize && organize->enabled)
            taken = {"organize", "the organize step is switched on", {}};
    }
    else if (posed)
    {
        organize->enabled = true;
        taken = {"organize",
                 what + " and its sensor's viewpoint is given: its points are put into the "
                        "sensor's grid, then the usual steps",
                 {}};
    }
    else
    {
        taken = {"reconstruct",
                 what + " and gives no sensor pose (no VIEWPOINT, no organize.viewpoint): a "
                        "surface is reconstructed through its points, the steps along scan "
                        "lines are skipped",
                 {}};
        StepConfig* reconstruct = find("reconstruct");
        for (StepConfig& c : out.steps)
        {
            if (!c.enabled || c.chosen || !needs_lines(*c.step, c.params))
                continue;
            c.enabled = false;
            if (c.step->makes_mesh && reconstruct && !reconstruct->enabled)
            {
                reconstruct->enabled = true;
                taken.warnings.push_back("step \"" + std::string(c.step->key) +
                                         "\" replaced by \"reconstruct\": the cloud has no scan "
                                         "lines to triangulate between");
            }
            else
                taken.warnings.push_back("step \"" + std::string(c.step->key) +
                                         "\" skipped: it works along scan lines, and the cloud has "
                                         "none");
        }
    }
    if (route)
        *route = std::move(taken);
    return out;
}

bool set_sensor_pose(JobParams& params, const Vec3d& viewpoint,
                     const std::optional<Vec3d>& direction)
{
    for (StepConfig& c : params.steps)
    {
        if (c.step->key != "organize")
            continue;
        const std::vector<ParamField> fields = c.params.fields();
        auto field = [&](std::string_view key)
        {
            return std::find_if(fields.begin(), fields.end(),
                                [&](const ParamField& f) { return f.info.key == key; });
        };
        const auto at = field("viewpoint");
        if (at == fields.end() || !vector_values(at->ref).empty())
            return false;
        set_vector(at->ref, std::array{viewpoint.x(), viewpoint.y(), viewpoint.z()}, "viewpoint");
        const auto towards = field("direction");
        if (direction && towards != fields.end() && vector_values(towards->ref).empty())
            set_vector(towards->ref, std::array{direction->x(), direction->y(), direction->z()},
                       "direction");
        return true;
    }
    return false;
}

void check_job(const ScanCloud& input, const JobParams& unrouted)
{
    const JobParams params = route_job(input, unrouted);
    bool mesh = false;
    bool lines = input.line_count() >= 2; // the organize step makes them
    for (const StepConfig* config : steps_to_run(params))
    {
        const StepConfig& c = *config;
        lines = lines || (c.step->key == "organize" && has_viewpoint(c));
        if (needs_lines(*c.step, c.params) && !lines)
        {
            if (is_unorganized(input))
                throw InvalidInput(unorganized_message(*c.step) +
                                   "; or switch the line steps and the mesh off in the pipeline "
                                   "file");
            throw InvalidInput(
                "the job's steps work along scan lines, and this cloud has " +
                std::to_string(input.line_count()) +
                " (a single profile or an unorganized cloud: read it from a format with lines, "
                "e.g. ASC with Sendscan, PTX, organized PCD, PLY with scan_line or range_grid), or "
                "switch the line steps and the mesh off in the pipeline file");
        }
        if (c.step->needs_mesh && !mesh)
            throw InvalidInput("step \"" + std::string(c.step->key) +
                               "\" works on a mesh: switch the mesh step on before it");
        mesh = mesh_after(*c.step, mesh);
    }
}

JobResult run_job(const ScanCloud& input, const JobParams& unrouted, const Progress* progress,
                  const StepObserver& observe)
{
    JobRoute route;
    const JobParams params = route_job(input, unrouted, &route);
    check_job(input, params);
    JobState state;
    state.cloud = input;
    // Breaks are found on the scan as read: what the steps remove later is no gap.
    ensure_line_breaks(state.cloud);
    const std::vector<const StepConfig*> run = steps_to_run(params);
    const std::size_t stages = run.size();
    JobResult job;
    job.route = std::move(route);
    std::size_t done = 0;
    const StepContext ctx{progress, pipeline_name};
    const Step* previous = nullptr;
    for (const StepConfig* config : run)
    {
        const StepConfig& c = *config;
        report(progress, c.step->title, done++, stages);
        // check_job saw enough lines in the input; an earlier step may have removed them (200
        // one-point lines are all broken lines). Name that step, not "an unorganized cloud".
        if (needs_lines(*c.step, c.params) && state.cloud.line_count() < 2 && previous)
        {
            throw InvalidInput("step \"" + std::string(c.step->key) +
                               "\" needs at least 2 scan lines, and after step \"" +
                               std::string(previous->key) + "\" " +
                               std::to_string(state.cloud.line_count()) + " of the input's " +
                               std::to_string(input.line_count()) + " are left (" +
                               std::to_string(state.cloud.size()) +
                               " points): loosen that step's parameters or switch it off in the "
                               "pipeline file");
        }
        job.report.steps.push_back(run_step(*c.step, state, c.params, ctx));
        if (observe)
            observe(*c.step, job.report.steps.back(), state);
        previous = c.step;
    }
    report(progress, "done", stages, stages);
    job.cloud = std::move(state.cloud);
    if (state.faces)
        job.faces = std::move(*state.faces);
    job.fitted = std::move(state.fitted);
    return job;
}

} // namespace colorsurf::pipeline
