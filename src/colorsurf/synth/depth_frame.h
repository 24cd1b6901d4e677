// SPDX-License-Identifier: MIT
// The synthetic depth camera: one RGB-D frame of an analytic office corner, as ugly as a
// structured-light sensor makes it (range noise, disparity quantization, dropouts, projector
// shadows, spikes), with the ground truth (issue 9).
#pragma once

#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/synth/synth.h"

#include <cstdint>

namespace colorsurf::synth
{

/// Range noise at 1 m, metres: sigma(z) = noise * kDepthNoiseAt1m * z^2 (structured light).
inline constexpr double kDepthNoiseAt1m = 1.5e-3;
/// Depth step at 1 m, metres, of 1/8-pixel disparity steps: q(z) = quantization *
/// kDepthStepAt1m * z^2. The stored depths are z = 1 / (n * quantization * kDepthStepAt1m) for
/// integers n >= 1: 1/z lies on a grid of quantization * kDepthStepAt1m per metre.
inline constexpr double kDepthStepAt1m = 2.85e-3;
/// The share of the range noise's sigma that is each pixel's own (white) when
/// DepthFrameParams::noise_correlation > 0; the rest is shared with the neighbours.
inline constexpr double kDepthWhiteNoiseShare = 0.15;
/// Surfaces farther than this depth (z, metres) give no return.
inline constexpr double kDepthFrameMaxDepth = 4.5;
/// The projector sits this far (metres) to the right (+x) of the camera, so that background
/// next to the left side of a foreground edge lies in its shadow (no return).
inline constexpr double kProjectorBaseline = 0.025;

struct DepthFrameParams
{
    std::uint32_t width = 640;  ///< pixels per row, >= 2
    std::uint32_t height = 480; ///< rows, >= 2
    double fov_deg = 58.0;      ///< horizontal field of view, degrees, in (10, 150)
    double noise = 1.0; ///< scale of the range noise, >= 0: Gaussian along the ray with sigma(z)
                        ///< = noise * kDepthNoiseAt1m * z^2 (1.5 mm at 1 m, 19 mm at 3.6 m)
    double noise_correlation = 4.0; ///< pixels, in 0..64: the range error is mostly shared by
                                    ///< neighbours, as block matching makes it (a Gaussian blur of
                                    ///< this sigma, plus a white share kDepthWhiteNoiseShare);
                                    ///< then most neighbours lie on the same disparity level and
                                    ///< quantized depth comes in clean steps of one or two levels,
                                    ///< as in real frames. 0 = white noise (every pixel its own)
    double quantization = 1.0;      ///< scale of the disparity quantization, >= 0 (0 = none): step
                                    ///< q(z) = quantization * kDepthStepAt1m * z^2 (2.9 mm at 1 m,
                                    ///< 37 mm at 3.6 m), applied after the noise
    double dropouts = 0.02;         ///< fraction of the pixels with a return lost in random
                                    ///< elliptical blobs (3 to 50 pixels each), 0..0.5
    double spike_rate = 0.0;        ///< fraction of the stored pixels made spikes, 0..0.05; half of
                                    ///< the events one pixel, half two adjacent pixels of a row; a
                                    ///< target: a frame without room for that many gets fewer
    bool shadow = true;             ///< drop the pixels the projector does not light (see
                                    ///< kProjectorBaseline): bands of a few pixels left of the
                                    ///< foreground's depth edges
    std::uint64_t seed = 1;         ///< same seed, same frame
};

/// The numeric fields of DepthFrameParams with their limits (core/params.h).
template <class V>
void visit_params(DepthFrameParams& p, V&& v)
{
    v(p.width, {.key = "width",
                .help = "Pixels per row",
                .min = 2.0,
                .unit = Unit::Pixels,
                .soft_max = 4096});
    v(p.height,
      {.key = "height", .help = "Rows", .min = 2.0, .unit = Unit::Pixels, .soft_max = 4096});
    v(p.fov_deg, {.key = "fov_deg",
                  .help = "Horizontal field of view, degrees",
                  .min = 10.0,
                  .max = 150.0,
                  .min_open = true,
                  .max_open = true,
                  .flag = "--fov",
                  .unit = Unit::Degrees});
    v(p.noise, {.key = "noise",
                .help = "Scale of the range noise",
                .min = 0.0,
                .unit = Unit::None,
                .soft_max = 10});
    v(p.noise_correlation, {.key = "noise_correlation",
                            .help = "Pixels over which neighbours share their range noise",
                            .min = 0.0,
                            .max = 64.0,
                            .unit = Unit::Pixels});
    v(p.quantization, {.key = "quantization",
                       .help = "Scale of the disparity steps",
                       .min = 0.0,
                       .unit = Unit::None,
                       .soft_max = 10});
    v(p.dropouts, {.key = "dropouts",
                   .help = "Fraction of the returns lost in blobs",
                   .min = 0.0,
                   .max = 0.5,
                   .unit = Unit::Fraction});
    v(p.spike_rate, {.key = "spike_rate",
                     .help = "Fraction of the pixels made spikes",
                     .min = 0.0,
                     .max = 0.05,
                     .flag = "--spikes",
                     .unit = Unit::Fraction});
}

/// \brief One synthetic depth-camera frame of an office corner with its ground truth (SPEC §0,
/// issue 9).
/// \details A pinhole camera at the origin, OpenCV axes (x right, y down, z forward), square
/// pixels, fx = fy = width / 2 / tan(fov / 2), principal point at the image centre
/// ((width - 1) / 2, (height - 1) / 2; pixel (col, row) looks along ((col - cx) / fx,
/// (row - cy) / fy, 1)). The scene, in metres: a back wall z = 3.6 (light beige, a poster of
/// saturated rectangles and thin dark lines of "text", a doorway 0.9 < x < 1.5, y > -0.95 with
/// a dark frame, through which the floor runs on until the range limit), a left wall through
/// (-1.6, *, 3.6) turned 20° towards the camera, the floor y = 1.1 (gray-brown tiles with
/// seams), a table top y = 0.35 over -0.7 < x < 0.6, 0.8 < z < 1.6, a mug on it (closed
/// cylinder r = 0.05, 0.11 tall, at x = 0.25, z = 1.45; red with a white band, coffee on top)
/// and a ball (r = 0.12 at (-0.2, 0.23, 1.2); blue left half, yellow right). Depths run from
/// 0.84 m (the table's front) to 4.5 m.
/// Each pixel's ray is cast exactly; its range gets Gaussian noise sigma(z) (correlated between
/// neighbours, see noise_correlation: a real frame's neighbours share their depth 62-72 % of the
/// time), then its depth is snapped to the disparity levels (the point stays on its pixel's ray: it
/// is the ray direction above times the depth). No return, so no point: beyond kDepthFrameMaxDepth,
/// in the projector's shadow (params.shadow), or in a dropout blob. \post cloud: one scan line per
/// image row that kept a point, top to bottom; pixels left to right, sample_index = column (missing
/// pixels leave gaps); positions in metres in camera coordinates; colors are the painted colors;
/// origin zero; mode Unknown. \post truth.spike marks the spikes: points whose range moved
/// by 10..30 units u(z) = max(sigma(z), q(z), 3 mm), either way, before the quantization (so at
/// least 3 cm), on smooth interior stretches only (3 clean stored pixels of the same surface each
/// side along the row, no depth jump), each ending within the range limit and at least 6 u(z) off
/// the scene (a clean point lies within about 3 u(z); on surfaces seen at grazing incidence only
/// the larger offsets qualify). truth.platform is all zero; truth.broken_lines is empty;
/// truth.spacing = 1 / fx, the pixel pitch at 1 m depth (the pitch at depth z is z / fx). Noise,
/// dropouts and spikes draw from separate streams (noise: one per row) seeded from params.seed, so
/// the same params give the same frame on every platform and thread count, and adding spikes moves
/// no other point. \throws InvalidInput naming the DepthFrameParams field that is out of range.
[[nodiscard]] SynthResult synthesize_depth_frame(const DepthFrameParams& params = {});

/// Distance (metres) from a point in camera coordinates to the surface of the scene of
/// synthesize_depth_frame(), the union of its parts' surfaces; NaN for a non-finite point.
/// \throws InvalidInput when params are out of range, as synthesize_depth_frame() does.
double depth_frame_surface_distance(const DepthFrameParams& params, const Vec3d& point);

/// The focal length fx = fy in pixels.
/// \throws InvalidInput when params are out of range.
double depth_frame_focal_length(const DepthFrameParams& params);

} // namespace colorsurf::synth
