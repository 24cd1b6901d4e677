// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/simplification_comparison.h"

#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/spacing.h"
#include "colorsurf/pipeline/job.h"
#include "colorsurf/pipeline/steps/simplify.h"

#include <cmath>
#include <cstdlib>

namespace colorsurf::pipeline
{

namespace
{

const Step& registered(std::string_view key)
{
    const Step* step = find_step(key);
    if (!step)
        throw InvalidInput("compare_simplifications: no registered step \"" + std::string(key) +
                           "\"");
    return *step;
}

// The scan simplified by the chord rule at `tolerance`, with or without color boundaries.
std::pair<JobState, double> simplify(const JobState& scan, double tolerance, bool color_boundary,
                                     const Progress* progress)
{
    const Step& step = registered("simplify");
    StepParams params = step.defaults();
    auto& p = params.as<SimplifyStepParams>();
    p.method = SimplifyMethod::Chord;
    p.tolerance = tolerance;
    p.color.enabled = color_boundary;
    JobState state = scan;
    const StepReport r = run_step(step, state, params, {progress, pipeline_name});
    return {std::move(state), r.ms};
}

double mesh(JobState& state, const Progress* progress)
{
    const Step& step = registered("mesh");
    return run_step(step, state, step.defaults(), {progress, pipeline_name}).ms;
}

} // namespace

std::vector<ComparedSimplification>
compare_simplifications(const ScanCloud& scan, const SimplificationComparisonParams& params,
                        const Progress* progress)
{
    if (scan.line_count() < 2)
        throw InvalidInput("compare_simplifications: the scan has " +
                           std::to_string(scan.line_count()) + " scan lines, at least 2 needed");
    JobState input{scan, {}, {}};
    ensure_line_breaks(input.cloud);
    const double spacing = median_spacing(input.cloud);
    const double s = params.tolerance_spacings * (spacing > 0 ? spacing : 1.0);

    std::vector<ComparedSimplification> out(3);
    out[0].name = "complete data";
    out[0].state = input;
    out[0].mesh_ms = mesh(out[0].state, progress);

    out[2].name = "color-boundary simplification";
    out[2].tolerance = s;
    std::tie(out[2].state, out[2].simplify_ms) = simplify(input, s, true, progress);
    const double target = static_cast<double>(out[2].state.cloud.size());

    // Plain chord: the kept count falls as S grows; bisect S (geometrically) to the target.
    out[1].name = "plain simplification";
    double lo = s * 1e-3, hi = s;
    auto [state, ms] = simplify(input, hi, false, progress);
    for (int grow = 0; grow < 20 && static_cast<double>(state.cloud.size()) > target; ++grow)
    {
        lo = hi;
        hi *= 2;
        std::tie(state, ms) = simplify(input, hi, false, progress);
    }
    out[1].tolerance = hi;
    out[1].state = std::move(state);
    out[1].simplify_ms = ms;
    for (int search = 0; search < 40; ++search)
    {
        const double kept = static_cast<double>(out[1].state.cloud.size());
        if (std::abs(kept - target) <= params.count_tolerance * target)
            break;
        const double mid = std::sqrt(lo * hi);
        auto [mid_state, mid_ms] = simplify(input, mid, false, progress);
        const double mid_kept = static_cast<double>(mid_state.cloud.size());
        if (mid_kept > target)
            lo = mid;
        else
            hi = mid;
        if (std::abs(mid_kept - target) < std::abs(kept - target))
        {
            out[1].tolerance = mid;
            out[1].state = std::move(mid_state);
            out[1].simplify_ms = mid_ms;
        }
    }
    for (int i = 1; i < 3; ++i)
        out[i].mesh_ms = mesh(out[i].state, progress);

    // Against every k-th of the scan's points (at most reference_points; their positions and
    // colors are all the measures use), as the job's quality is measured. The complete mesh's
    // vertices are those points: not measured.
    const ScanCloud& cloud = input.cloud;
    const std::size_t n = cloud.size(), most = params.reference_points;
    const std::size_t k = most > 0 && n > most ? (n + most - 1) / most : 1;
    TriMesh points;
    points.origin = cloud.origin;
    for (std::size_t i = 0; i < n; i += k)
    {
        points.positions.push_back(cloud.positions[i]);
        if (cloud.has_colors())
            points.colors.push_back(cloud.colors[i]);
    }
    for (int i = 1; i < 3; ++i)
        out[i].error = mesh::compare_surfaces(
            points, to_tri_mesh(out[i].state.cloud, *out[i].state.faces), params.compare, progress);
    return out;
}

} // namespace colorsurf::pipeline
