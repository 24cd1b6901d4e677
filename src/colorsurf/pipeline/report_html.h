// SPDX-License-Identifier: MIT
// report.html: a job's report as one self-contained page (SPEC §12): the steps, pictures of
// the input, the result and each step, the thesis' Fig 6.9 comparison, an interactive 3D view
// of the result and plots of the per-step counts and times. Pictures come from a PictureMaker
// the front hands over (render/ offscreen in the CLI), so the library needs no OpenGL.
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/core/image.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/pipeline/simplification_comparison.h"

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace colorsurf::pipeline
{

/// A picture as a file holds it: PNG or JPEG bytes.
struct EncodedPicture
{
    std::string mime = "image/png";
    std::vector<std::uint8_t> bytes;
};

/// Draws `points` (and `faces` over them, a lit mesh) through `camera`, encoded: what a front
/// hands a report.
using PictureMaker = std::function<EncodedPicture(
    const ScanCloud& points, std::span<const Face> faces, const Camera& camera)>;

/// The camera every picture of a report is taken from: the scanner's own view when the scan
/// is in its scanner's frame (a depth frame: its image), else the iso view fitted to the
/// scan's box.
Camera report_camera(const ScanCloud& scan, int width, int height);

/// One picture of a report with what it shows.
struct ReportPicture
{
    std::string title;
    std::string caption;
    EncodedPicture picture;
};

/// The pictures of one step of report["steps"], before and after it.
struct StepPictures
{
    std::size_t step = 0; ///< index into report["steps"]
    ReportPicture before, after;
};

/// Everything a report page shows.
struct HtmlReportInput
{
    std::string title = "colorsurf process";
    nlohmann::json report; ///< report.json's content: "steps", "quality", "pipeline", ...
    std::optional<ReportPicture> input_picture, result_picture;
    std::vector<StepPictures> step_pictures;
    /// Fig 6.9: the columns, and their pictures in the same order (none without pictures).
    std::vector<ComparedSimplification> comparison;
    std::vector<ReportPicture> comparison_pictures;
    /// Why there are no pictures (--no-pictures, no OpenGL), said on the page; empty when there
    /// are pictures.
    std::string no_pictures_reason;
    /// The pictures' camera: the 3D view starts from it (else an iso view of the result).
    std::optional<Camera> camera;
    /// The result for the 3D view (nothing to show when null or empty).
    const ScanCloud* result = nullptr;
    std::span<const Face> result_faces;
    /// The 3D view holds at most this many faces (about 17 bytes a face in the file); a larger
    /// result is shown by its points, every k-th of them up to as many.
    std::size_t view_max_faces = 2'000'000;
};

/// The report page: one HTML file with every picture, script and datum embedded (no network),
/// opening in any browser; the 3D view needs WebGL and a library built with three.js
/// (report_assets.h). Opened with "#selftest", the page writes what it checked (pictures
/// loaded, the 3D view drawn, script errors, fetched resources) as JSON into the element with
/// id "selftest", for tests in a headless browser.
std::string report_html(const HtmlReportInput& input);

/// The JSON of the Fig 6.9 columns, as report.json holds them under "comparison".
nlohmann::json to_json(const std::vector<ComparedSimplification>& columns);

/// `bytes` in base64 (RFC 4648, with padding).
std::string base64(std::span<const std::uint8_t> bytes);

} // namespace colorsurf::pipeline
