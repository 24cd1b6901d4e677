// SPDX-License-Identifier: MIT
// The synthetic color laser scanner: scans of analytic objects with known ground truth, for
// tests, benchmarks and the built-in sample (SPEC §0).
#pragma once

#include "colorsurf/core/params.h"
#include "colorsurf/core/scan_cloud.h"

#include <cstdint>
#include <string_view>
#include <vector>

namespace colorsurf::synth
{

/// The scanned objects. Each stands on z = 0, is `size` tall and centred on the z axis; they are
/// closed solids (horizontal rays never look into an opening). Dimensions in units of size:
enum class SynthObject
{
    /// Radius 1/2 about (0, 0, 1/2). Red above z = 0.7, blue below 0.3, white between, with a
    /// green meridian (±5°) facing -y, so translating lines cross a color boundary too.
    Sphere,
    /// Surface of revolution r(z) = 0.3 + 0.1 cos(π (z - 0.35) / 0.45): foot 0.22, belly 0.4 at
    /// z = 0.35, neck 0.2 at z = 0.8, lip 0.28. Twelve vertical stripes (blue / cream, crossed
    /// by translating lines) and a red band 0.55 < z < 0.65 (crossed by rotating profiles).
    Vase,
    /// Block 0.8 (local x) by 0.5 (local y) by 1, turned 20° about z so that a translating scan
    /// sees two faces and into the hole; a through hole of radius 0.15 along local y at
    /// z = 0.5 (rays that pass through it leave gaps). Faces: -y red, +y green, -x yellow,
    /// +x blue, hole wall gray.
    Box,
    /// Truncated cone, radius 0.3 at z = 0 to 0.4 at z = 0.85, then a lip of radius 0.45 up to
    /// z = 1 (a step in the profile). Terracotta, a darker lip, and a band 0.4 < z < 0.55 of
    /// alternating cream and green sectors.
    FlowerPot,
};

std::string_view to_string(SynthObject object);
/// "sphere", "vase", "box", "flowerpot"; throws InvalidInput otherwise.
SynthObject synth_object_from_string(std::string_view text);

struct SynthParams
{
    SynthObject object = SynthObject::Vase;
    ScanMode mode = ScanMode::Rotating;  ///< Translating or Rotating (Unknown is rejected)
    std::uint32_t lines = 180;           ///< scan lines (rotating: profiles over 360°), >= 2
    std::uint32_t points_per_line = 400; ///< samples per line (misses leave gaps), >= 2
    double size = 100.0;                 ///< object height in scan units (think mm), > 0
    double noise = 0.0;        ///< sigma of Gaussian noise along the viewing ray, scan units, >= 0
    double spike_rate = 0.0;   ///< fraction of the object (non-platform) points turned into
                               ///< spikes, half of the events single-point, half two-point,
                               ///< 0..0.2; a target: a scan too small or too grazing to hold
                               ///< that many separated spikes gets fewer (truth.spike counts)
    double spike_height = 0.0; ///< spike offset along the ray, times a random 0.7..1.3 and a
                               ///< random sign; 0 = 0.1 * size
    bool platform = false;     ///< also scan the platform under the object: a disc of radius
                               ///< 0.6 size, z in [-0.05 size, 0], gray; the scanned height
                               ///< range grows to include it
    std::uint32_t broken_lines = 0; ///< extra short stray lines (2..5 points) appended at the end
    std::uint64_t seed = 1;         ///< same seed, same scan
};

/// The numeric fields of SynthParams with their limits (core/params.h); object, mode and seed
/// are checked where they are parsed.
template <class V>
void visit_params(SynthParams& p, V&& v)
{
    v(p.lines,
      {.key = "lines", .help = "Scan lines", .min = 2.0, .unit = Unit::Count, .soft_max = 2000});
    v(p.points_per_line, {.key = "points_per_line",
                          .help = "Samples per line",
                          .min = 2.0,
                          .unit = Unit::Samples,
                          .soft_max = 4000});
    v(p.size, {.key = "size",
               .help = "Object height in scan units",
               .min = 0.0,
               .min_open = true,
               .unit = Unit::Length});
    v(p.noise, {.key = "noise",
                .help = "Noise sigma along the ray, scan units",
                .min = 0.0,
                .unit = Unit::Length});
    v(p.spike_rate, {.key = "spike_rate",
                     .help = "Fraction of points made spikes",
                     .min = 0.0,
                     .max = 0.2,
                     .flag = "--spikes",
                     .unit = Unit::Fraction});
    v(p.spike_height, {.key = "spike_height",
                       .help = "Spike offset (0: size / 10)",
                       .min = 0.0,
                       .zero_derived = true,
                       .unit = Unit::Length});
    v(p.broken_lines, {.key = "broken_lines",
                       .help = "Stray short lines appended",
                       .unit = Unit::Count,
                       .soft_max = 50});
}

/// What the scanner knows and an algorithm must find out. Per-point flags are one byte per point.
struct SynthTruth
{
    /// 1 = the point was displaced into a spike. Spikes lie on object points only, never the
    /// first or last point of a line, with at least 3 clean, gap-free points on each side along
    /// a smooth stretch (no crease, no depth jump), and stand off the surface by at least 0.75
    /// of their offset (so none hides in grazing incidence).
    Mask spike;
    Mask platform; ///< 1 = the point lies on the platform, not the object
    /// Indices of the stray short lines (2..5 points, a little in front of the surface; along
    /// x at one z when translating, along z in one half-plane when rotating), the last lines.
    std::vector<std::uint32_t> broken_lines;
    /// Distance between neighbouring sample slots on a line: the x step (translating) or the z
    /// step (rotating); sample j sits at -half_width + (j + 0.5) * spacing, resp.
    /// z_min + (j + 0.5) * spacing.
    double spacing = 0.0;
};

struct SynthResult
{
    ScanCloud cloud;
    SynthTruth truth;
};

/// Scans the object (SPEC §0). Every ray is horizontal and the first hit is exact.
/// Translating: line i lies at z_i = z_min + (i + 0.5) (z_max - z_min) / lines (bottom to top),
/// its samples sweep x over a window 1.05 times the object's width, the ray runs along +y and
/// depth is y; every point of a line has exactly z = z_i and x grows along it. Rotating: the
/// object turns about the z axis; line k is the profile in the half-plane at angle
/// θ_k = 2πk / lines (positions in the object's frame), its samples sweep z upwards, the ray
/// runs towards the axis; the last line neighbours the first. Noise and spikes move points
/// along their ray only. Samples whose ray misses leave gaps (ScanCloud::sample_index keeps the
/// slot); a line without hits is not recorded. Colors are the painted colors at the hit point;
/// no normals; cloud.mode is params.mode, cloud.origin is zero. Broken lines come last.
/// Noise, spikes and broken lines draw from separate streams of a std::mt19937_64 seeded from
/// params.seed, with distributions of its own, so the same params give the same scan on every
/// platform, and adding spikes moves no other point.
/// \throws InvalidInput naming the SynthParams field that is out of range.
[[nodiscard]] SynthResult synthesize(const SynthParams& params = {});

/// Distance from a world point to the object's analytic surface (platform included when
/// params.platform), for checking algorithms against the truth. Exact for the sphere, box, flower
/// pot and platform; within 1e-7 size for the vase (its wall is a dense polyline). NaN for a
/// non-finite point.
/// \throws InvalidInput when params are out of range, as synthesize() does.
double surface_distance(const SynthParams& params, const Vec3d& point);

} // namespace colorsurf::synth
