// SPDX-License-Identifier: MIT
// A program built on colorsurf: reads a scan, runs three registered steps on it (despike, mesh,
// decimate to a quarter of the faces) as `colorsurf process` runs them, and writes the mesh.
//   consumer IN OUT        any format colorsurf reads and writes (scan.ply mesh.glb)
#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/job.h"
#include "colorsurf/pipeline/step.h"
#include "colorsurf/pipeline/steps/decimate.h"

#include <cstdio>
#include <string>
#include <string_view>
#include <utility>

using namespace colorsurf;

namespace
{

const pipeline::Step& registered(std::string_view key)
{
    if (const pipeline::Step* step = pipeline::find_step(key))
        return *step;
    throw InvalidInput("no step named " + std::string(key));
}

// Checks the parameters against their limits, runs the step on the job and measures it; on an
// error the job is left as it was.
void run(pipeline::JobState& job, std::string_view key, const pipeline::StepParams& params)
{
    const pipeline::StepReport r = pipeline::run_step(registered(key), job, params);
    std::printf("%s: %zu -> %zu points, %zu -> %zu faces (%.1f ms)\n", r.name.c_str(),
                r.input_points, r.output_points, r.input_faces, r.output_faces, r.ms);
    for (const std::string& warning : r.warnings)
        std::fprintf(stderr, "warning: %s\n", warning.c_str());
}

} // namespace

int main(int argc, char** argv)
{
    if (argc != 3)
    {
        std::fprintf(stderr, "usage: %s IN OUT\n", argv[0]);
        return 1;
    }
    try
    {
        pipeline::JobState job;
        job.cloud = io::read(argv[1]).points;
        // Where the scan lines truly break is found before any point is removed, so that the
        // mesh bridges what despike removed but never a real gap.
        ensure_line_breaks(job.cloud);
        std::printf("%s: %zu points in %zu scan lines\n", argv[1], job.cloud.size(),
                    job.cloud.line_count());

        run(job, "despike", registered("despike").defaults());
        run(job, "mesh", registered("mesh").defaults());
        pipeline::StepParams decimate = registered("decimate").defaults();
        decimate.as<pipeline::DecimateStepParams>().decimate.ratio = 0.25;
        run(job, "decimate", decimate);

        const io::WriteSummary written = io::write(job.cloud, *job.faces, argv[2]);
        std::printf("%s: %zu points, %zu faces\n", argv[2], written.points, written.faces);
        return 0;
    }
    catch (const Error& e) // every error colorsurf throws: unreadable input, a bad parameter...
    {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    }
}
