// SPDX-License-Identifier: MIT
// The main job with its report (SPEC §12): run_job, and around it what a person reads it by:
// pictures of the input, the result and every step from one camera, the result's quality
// against the input scan, and the thesis' Fig 6.9 comparison. Fronts write the files.
#pragma once

#include "colorsurf/pipeline/job.h"
#include "colorsurf/pipeline/report_html.h"

#include <string>

namespace colorsurf::pipeline
{

struct ProcessOptions
{
    /// Makes the pictures (the front's renderer); empty: no pictures.
    PictureMaker picture;
    int picture_width = 800;
    int picture_height = 600;
    /// Measure the result against the input scan (mesh/metrics), as report.json's "quality".
    bool quality = true;
    /// Its samples of the result besides the vertices (every input point is taken).
    mesh::CompareParams quality_compare{.samples = 200'000};
    /// The Fig 6.9 comparison on the cleaned scan (the last point state before the first
    /// simplification or mesh, else the job's input); none for a scan without colors.
    bool comparison = true;
};

/// One level of detail of the result (JobParams::lods).
struct LevelOfDetail
{
    double ratio = 0.0; ///< of the result's faces
    JobState state;     ///< the level's points and faces
    double ms = 0.0;    ///< its decimation
    /// Against the input scan, as ProcessResult::quality; null when not measured.
    nlohmann::json quality;
    std::vector<std::string> warnings; ///< the decimation's (a target not reached, ...)
};

/// ratio, output_points, output_faces, ms and quality (when measured), as report.json's "lod"
/// lists each level.
nlohmann::json to_json(const LevelOfDetail& level);

struct ProcessResult
{
    /// The job; its report's steps end with one "level of detail K" per level.
    JobResult job;
    /// The levels of detail, each decimated from the one before (the first from the result)
    /// with the job's decimate parameters (or decimate's defaults), viewpoint from the scan.
    std::vector<LevelOfDetail> lods;
    /// compare_surfaces(the input scan's points, the result) as to_json(CompareResult); null
    /// when not measured.
    nlohmann::json quality;
    /// The pictures and the comparison; StepPictures::step indexes job.report.steps.
    HtmlReportInput report;
    /// What the report's extras took besides the job, in milliseconds: "pictures" (all of them,
    /// the ones taken between the steps too), "quality", "comparison" (its pictures not
    /// included); a key for each that ran. The levels of detail are steps of the job's report.
    nlohmann::json extras_ms = nlohmann::json::object();
};

/// Runs the job on `input` (run_job) and makes what its report shows (ProcessOptions). The
/// pictures come from one camera (report_camera of the input): the input, the state after
/// each step that changes the points or the mesh beside the state before it, the result, and
/// the three columns of the comparison. Then the levels of detail params.lods asks for.
/// \throws InvalidInput when params.lods asks for levels and the job makes no mesh (before
/// any work); what run_job throws; Cancelled from `progress`; what the PictureMaker throws.
ProcessResult process(const ScanCloud& input, const JobParams& params,
                      const ProcessOptions& options = {}, const Progress* progress = nullptr);

} // namespace colorsurf::pipeline
