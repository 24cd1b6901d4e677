// SPDX-License-Identifier: MIT
// The chapter-6 job (SPEC §12) as measured steps, and the summaries the fronts print.
#pragma once

#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/mesh/checks.h"
#include "colorsurf/mesh/normals.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/scan/depth_frame.h"
#include "colorsurf/scan/select.h"
#include "colorsurf/scan/simplify.h"
#include "colorsurf/scan/smooth.h"
#include "colorsurf/scan/spikes.h"
#include "colorsurf/scan/synth.h"

#include <array>
#include <chrono>
#include <cstddef>
#include <nlohmann/json.hpp>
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

/// A cleaning step (broken lines, despike, outliers) that removes more than this share of the
/// points gets a warning: its parameters are probably wrong for the data.
inline constexpr double kRemovalWarningShare = 0.10;

/// The warning for a cleaning step that removed more than kRemovalWarningShare of its input,
/// naming the parameters to check; empty otherwise.
std::string removal_warning(std::string_view step, std::size_t input_points,
                            std::size_t output_points, std::string_view check);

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

/// The built-in sample scan of `colorsurf process` with no input: a rotating scan of the
/// painted vase with noise, spikes, the turntable and a few broken lines, as a real scan has.
scan::SynthParams sample_scan_params();

/// The chapter-6 job's steps (SPEC §12), in order; each can be switched off.
struct JobParams
{
    bool delete_broken_lines = true;
    scan::BrokenLineParams broken_lines;
    bool despike = true;
    scan::SpikeParams spikes;
    bool smooth = true;
    scan::SmoothParams smoothing;
    bool simplify = true;
    scan::ChordParams chord; ///< chord simplification, color boundaries kept
    bool build_mesh = true;
    mesh::TriangulateParams triangulation;
    mesh::NormalWeighting normals = mesh::NormalWeighting::Angle;
};

struct JobResult
{
    ScanCloud cloud;         ///< the processed points; with vertex normals when meshed
    std::vector<Face> faces; ///< the scan-line mesh over `cloud` (empty without the mesh step)
    Report report;           ///< one step per stage that ran
};

/// Throws InvalidInput when the job cannot run to its end on `input` (the scan-line steps and
/// the mesh need scan lines: an unorganized cloud has none), so a front can refuse before any
/// work or output.
void check_job(const ScanCloud& input, const JobParams& params);

/// Runs the stages of the chapter-6 job on `input`, measuring each: the scan-line steps, then
/// the scan-line triangulation with vertex normals. Line breaks are found on `input` first
/// (ensure_line_breaks) and carried through every step.
/// \throws InvalidInput from check_job() or a stage's parameter validation; Cancelled from
/// `progress`.
JobResult run_job(const ScanCloud& input, const JobParams& params = {},
                  const Progress* progress = nullptr);

/// Summary statistics of a cloud, as `colorsurf info` shows them.
struct CloudSummary
{
    std::size_t points = 0;
    std::size_t lines = 0;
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
nlohmann::json to_json(const mesh::TriangulateStats& stats);
/// max_edge, closure and organized, as the job report and `colorsurf mesh --json` print them.
nlohmann::json to_json(const mesh::TriangulateParams& params);

/// Truth of a synthetic scan as JSON: the parameters and, per kind, the indices of the points.
nlohmann::json to_json(const scan::SynthParams& params, const scan::SynthTruth& truth);
/// Truth of a synthetic depth frame in the same shape: "params" (mode "depth", the frame's
/// parameters, focal_length in pixels), spacing (the pixel pitch at 1 m) and the spike indices.
nlohmann::json to_json(const scan::DepthFrameParams& params, const scan::SynthTruth& truth);

} // namespace colorsurf::pipeline
