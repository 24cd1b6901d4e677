// SPDX-License-Identifier: MIT
// An unorganized cloud seen from its sensor made an organized one (issue 31): the points
// projected into the sensor's grid, rows its scan lines and columns its samples, as an organized
// frame comes from the scanner.
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"

#include <array>
#include <cstddef>
#include <optional>

namespace colorsurf::scan
{

/// How the sensor sees: a frame through a lens, or a scanner turning all round.
enum class SensorModel
{
    Auto,      ///< pinhole when every point lies within kMaxFrameAngleDeg of the view direction
    Pinhole,   ///< a camera's frame: rows and columns of the image plane (x/z, y/z)
    Spherical, ///< a terrestrial scanner: a vertical profile per azimuth step, samples by elevation
};

constexpr std::array<EnumWord<SensorModel>, 3> enum_words(SensorModel)
{
    return {{{SensorModel::Auto, "auto",
              "pinhole when every point lies within 75 degrees of the view direction, else "
              "spherical"},
             {SensorModel::Pinhole, "pinhole", "a camera's frame: image rows and columns"},
             {SensorModel::Spherical, "spherical",
              "a scanner turning about its up axis: a profile per azimuth step"}}};
}

/// A frame sees every point within this angle of its view direction (core/line_breaks.h's
/// kMaxViewAngleDeg for a sensor); farther ones make SensorModel::Auto spherical.
inline constexpr double kMaxFrameAngleDeg = 75.0;

struct OrganizeParams
{
    /// The sensor's position, world coordinates (a PCD's VIEWPOINT origin). Required.
    std::optional<Vec3d> viewpoint;
    /// The pinhole's optical axis (a PCD's orientation times +z); unset: the points' mean
    /// direction from the viewpoint (exact pixel rows need the true axis).
    std::optional<Vec3d> direction;
    /// Up: a spherical scanner's turning axis (unset: +z), a frame's image up (unset: +z, or -y,
    /// the camera convention, when the axis is within 45 degrees of z).
    std::optional<Vec3d> up;
    SensorModel model = SensorModel::Auto;
    double step_deg = 0.0; ///< the grid's cell, degrees; 0 = the points' angular spacing (each
                           ///< axis its own)
};

template <class V>
void visit_params(OrganizeParams& p, V&& v)
{
    v(p.viewpoint, {.key = "viewpoint",
                    .help = "The sensor's position x,y,z (default: the file's VIEWPOINT)",
                    .unit = Unit::Length});
    v(p.direction, {.key = "direction",
                    .help = "A frame's view direction (default: the file's, else the points' "
                            "mean direction)"});
    v(p.up, {.key = "up", .help = "The sensor's up: a scanner's turning axis (default: +z)"});
    v(p.model, {.key = "model", .help = "How the sensor sees: pinhole frame or spherical scan"});
    v(p.step_deg, {.key = "step_deg",
                   .help = "Grid cell, degrees (0: the points' angular spacing)",
                   .min = 0.0,
                   .max = 90.0,
                   .zero_derived = true,
                   .unit = Unit::Degrees});
}

struct OrganizeStats
{
    SensorModel model = SensorModel::Auto; ///< the model used (never Auto)
    double step_deg[2] = {0.0, 0.0};       ///< the cell along the samples and across the lines
    std::size_t rows = 0;                  ///< grid rows spanned (scan lines, with empty ones)
    std::size_t columns = 0;               ///< grid columns spanned (samples per line)
    std::size_t cells = 0;                 ///< cells holding a point
    std::size_t merged = 0; ///< points dropped because a nearer one fell in their cell
    std::size_t unseen = 0; ///< points the sensor cannot see: at the viewpoint, or behind a frame
    std::size_t lines = 0;  ///< lines of the result
    Vec3d direction;        ///< the view direction used (pinhole) or the up axis (spherical)
};

struct OrganizeResult
{
    ScanCloud cloud; ///< one line per grid row with points; sample_index the column; every
                     ///< channel carried; line breaks found on it as seen from the
                     ///< viewpoint (find_line_breaks with the sensor at the origin; later steps
                     ///< take the world origin for the scanner, core scanner_position)
    OrganizeStats stats;
};

/// \brief Projects the points into the grid their sensor saw them on (issue 31): for a pinhole
/// the image plane's (x/z, y/z) of the sensor's frame (forward = direction, down = -up made
/// perpendicular), lines the image rows top to bottom, samples left to right; for a spherical
/// scanner (azimuth about `up`, elevation), lines the azimuth steps starting after the widest
/// empty sector, samples the elevation upwards. The cell is the points' own spacing in each
/// coordinate (the median distance to the nearest neighbour mostly along it, over an evenly
/// spread sample) unless step_deg gives it, placed so that a regular lattice of samples falls on
/// the cell centres (the circular mean of the phases). Several points in one cell: the nearest
/// to the sensor is kept (stats.merged counts the others). The result is organized as a frame
/// read from an organized file: the same channels in grid order, the scan mode Unknown, the
/// origin kept.
/// \throws InvalidParameter naming OrganizeParams.viewpoint when it is unset, direction or up
/// when zero or parallel; InvalidInput when no point is visible; TooLarge when the grid would
/// span more columns than a sample index holds; Cancelled from `progress`.
[[nodiscard]] OrganizeResult organize(const ScanCloud& cloud, const OrganizeParams& params,
                                      const Progress* progress = nullptr);

} // namespace colorsurf::scan
