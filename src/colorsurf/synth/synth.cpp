// SPDX-License-Identifier: MIT
// The synthetic color laser scanner (SPEC §0). Every ray of both scan modes is horizontal, so
// each object is cut by the plane z = const into a 2D shape (a disk, a rectangle, or a rectangle
// split by the hole) and the first hit is found analytically in 2D: exact and cheap.
#include "colorsurf/synth/synth.h"

#include "colorsurf/core/error.h"
#include "colorsurf/synth/random.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>

namespace colorsurf::synth
{
namespace
{

using std::numbers::pi;

// Object dimensions as fractions of SynthParams::size; synth.h documents them for users.
constexpr double kSphereRadius = 0.5;
constexpr double kVaseMean = 0.3; // r(t) = mean + amplitude * cos(pi (t - belly) / half_period)
constexpr double kVaseAmplitude = 0.1;
constexpr double kVaseBelly = 0.35;
constexpr double kVaseHalfPeriod = 0.45;
constexpr double kBoxHalfX = 0.4;
constexpr double kBoxHalfY = 0.25;
constexpr double kBoxTurn = 20.0 * pi / 180.0; // so a translating scan sees two faces and the hole
constexpr double kHoleRadius = 0.15;
constexpr double kHoleHeight = 0.5;
constexpr double kPotBottomRadius = 0.3;
constexpr double kPotTopRadius = 0.4;
constexpr double kLipHeight = 0.85;
constexpr double kLipRadius = 0.45;
constexpr double kPlatformRadius = 0.6;
constexpr double kPlatformThickness = 0.05;

// The translating window is a little wider than the object, so every line sees its silhouette.
constexpr double kWindowMargin = 1.05;
// Ray origins lie this far (in sizes) from the axis: outside every object and the platform.
constexpr double kRayStart = 2.0;
// The vase wall is a polyline of this many segments for surface_distance(); its sagitta is
// below 1e-7 size, far under the float precision of the stored points.
constexpr std::size_t kVaseSegments = 4096;

// Spike placement (SPEC §3 test): each spike has kGuard clean points on each side on a smooth,
// gap-free stretch, and really stands off the surface, so "find >= 99 %" is well-defined.
constexpr std::size_t kGuard = 3;
constexpr double kMaxStepInSpacings = 3.0;          // longer steps are depth jumps (lip, hole wall)
constexpr double kMinTurnCos = 0.86602540378443865; // cos 30°: sharper turns are creases
constexpr double kMinStandOff = 0.75;               // distance to the surface / offset, at least
constexpr double kGrazingSine = 0.7; // below this, a flat surface could not give kMinStandOff
constexpr double kDefaultSpikeHeight = 0.1;

// Independent random streams: changing one feature leaves the others' numbers alone.
constexpr std::uint64_t kNoiseStream = 1;
constexpr std::uint64_t kSpikeStream = 2;
constexpr std::uint64_t kBrokenStream = 3;

constexpr Rgb8 kRed{200, 30, 35};
constexpr Rgb8 kBlue{30, 60, 170};
constexpr Rgb8 kWhite{235, 235, 230};
constexpr Rgb8 kGreen{40, 160, 70};
constexpr Rgb8 kCream{240, 228, 196};
constexpr Rgb8 kYellow{230, 195, 40};
constexpr Rgb8 kGray{90, 90, 95};
constexpr Rgb8 kTerracotta{190, 95, 55};
constexpr Rgb8 kDarkTerracotta{140, 60, 35};
constexpr Rgb8 kPlatformColor{120, 120, 125};

// Which painted surface a ray hit.
enum class Face : std::uint8_t
{
    Wall, // the surface of revolution (sphere, vase, flower pot)
    Platform,
    BoxFront, // local -y
    BoxBack,  // local +y
    BoxLeft,  // local -x
    BoxRight, // local +x
    HoleWall,
};

void validate_params(const SynthParams& params)
{
    switch (params.object)
    {
    case SynthObject::Sphere:
    case SynthObject::Vase:
    case SynthObject::Box:
    case SynthObject::FlowerPot:
        break;
    default:
        throw InvalidInput("SynthParams.object is not a SynthObject, got " +
                           std::to_string(static_cast<int>(params.object)));
    }
    if (params.mode != ScanMode::Translating && params.mode != ScanMode::Rotating)
        throw InvalidInput("SynthParams.mode must be translating or rotating, got " +
                           std::string(to_string(params.mode)));
    SynthParams limits = params;
    check_param_limits(limits, "SynthParams");
    // A broken line has at most 5 points.
    const std::uint64_t grid = std::uint64_t{params.lines} * params.points_per_line;
    require_indexable(grid, "SynthParams.lines * SynthParams.points_per_line");
    require_indexable(grid + 5 * std::uint64_t{params.broken_lines},
                      "the grid + 5 x SynthParams.broken_lines");
}

// ---------------------------------------------------------------------------------------------
// The objects, in units of size (t = z / size).

double vase_radius(double t)
{
    return kVaseMean + kVaseAmplitude * std::cos(pi * (t - kVaseBelly) / kVaseHalfPeriod);
}

double pot_radius(double t)
{
    if (t >= kLipHeight)
        return kLipRadius;
    return kPotBottomRadius + (kPotTopRadius - kPotBottomRadius) * t / kLipHeight;
}

double max_half_width(SynthObject object)
{
    switch (object)
    {
    case SynthObject::Sphere:
        return kSphereRadius;
    case SynthObject::Vase:
        return kVaseMean + kVaseAmplitude;
    case SynthObject::Box:
        return kBoxHalfX * std::cos(kBoxTurn) + kBoxHalfY * std::sin(kBoxTurn);
    case SynthObject::FlowerPot:
        break;
    }
    return kLipRadius;
}

// What one synthesis needs to know about the scene, in scan units.
struct Geometry
{
    SynthObject object = SynthObject::Vase;
    double size = 1.0;
    bool platform = false;
    double z_min = 0.0; // scanned height range: the object, and the platform under it
    double z_max = 0.0;
    double half_width = 0.0; // translating: the x window is [-half_width, half_width]
};

Geometry make_geometry(const SynthParams& params)
{
    Geometry g;
    g.object = params.object;
    g.size = params.size;
    g.platform = params.platform;
    g.z_min = params.platform ? -kPlatformThickness * params.size : 0.0;
    g.z_max = params.size;
    g.half_width = kWindowMargin * max_half_width(params.object) * params.size;
    return g;
}

// The cut of the scene by the plane z: a disk (surface of revolution or platform), the box's
// rectangle (with the hole's slab taken out), or nothing.
struct Section
{
    double z = 0.0;
    double radius = -1.0; // >= 0: a disk of this radius
    bool platform = false;
    bool box = false;
    double hole = 0.0; // box: half-width of the hole's slab in local x; 0 = no hole here
};

Section section_at(const Geometry& g, double z)
{
    Section s;
    s.z = z;
    if (z < 0.0)
    {
        if (g.platform)
        {
            s.radius = kPlatformRadius * g.size;
            s.platform = true;
        }
        return s;
    }
    const double t = z / g.size;
    switch (g.object)
    {
    case SynthObject::Sphere:
    {
        const double dz = t - kSphereRadius;
        if (std::abs(dz) <= kSphereRadius)
            s.radius = std::sqrt(kSphereRadius * kSphereRadius - dz * dz) * g.size;
        break;
    }
    case SynthObject::Vase:
        s.radius = vase_radius(t) * g.size;
        break;
    case SynthObject::FlowerPot:
        s.radius = pot_radius(t) * g.size;
        break;
    case SynthObject::Box:
    {
        s.box = true;
        const double dz = t - kHoleHeight;
        if (std::abs(dz) < kHoleRadius)
            s.hole = std::sqrt(kHoleRadius * kHoleRadius - dz * dz) * g.size;
        break;
    }
    }
    return s;
}

// World xy <-> the box's own frame (turned by kBoxTurn about z).
Vec2d to_box_frame(const Vec2d& p)
{
    const double c = std::cos(kBoxTurn);
    const double s = std::sin(kBoxTurn);
    return {c * p.x() + s * p.y(), -s * p.x() + c * p.y()};
}

struct Rect
{
    Vec2d lo;
    Vec2d hi;
    std::array<Face, 4> faces; // hit through the side x = lo, x = hi, y = lo, y = hi
};

// Slab method: the entry distance of the ray o + t d into the rectangle (all in the box frame).
bool enter_rect(const Rect& rect, const Vec2d& o, const Vec2d& d, double& t, Face& face)
{
    double t_enter = -std::numeric_limits<double>::infinity();
    double t_exit = std::numeric_limits<double>::infinity();
    Face enter_face = rect.faces[0];
    for (int axis = 0; axis < 2; ++axis)
    {
        if (d[axis] == 0.0)
        {
            if (o[axis] < rect.lo[axis] || o[axis] > rect.hi[axis])
                return false;
            continue;
        }
        double t0 = (rect.lo[axis] - o[axis]) / d[axis];
        double t1 = (rect.hi[axis] - o[axis]) / d[axis];
        Face f0 = rect.faces[2 * axis];
        if (t0 > t1)
        {
            std::swap(t0, t1);
            f0 = rect.faces[2 * axis + 1];
        }
        if (t0 > t_enter)
        {
            t_enter = t0;
            enter_face = f0;
        }
        t_exit = std::min(t_exit, t1);
    }
    if (t_enter > t_exit || t_enter < 0.0)
        return false;
    t = t_enter;
    face = enter_face;
    return true;
}

// First hit of a horizontal ray (world origin o, unit direction d) with the box's section.
bool cast_box(const Geometry& g, const Section& s, const Vec2d& o, const Vec2d& d, Vec2d& hit,
              Face& face)
{
    const double a = kBoxHalfX * g.size;
    const double b = kBoxHalfY * g.size;
    const Vec2d lo = to_box_frame(o);
    const Vec2d ld = to_box_frame(d);
    double t = std::numeric_limits<double>::infinity();
    auto try_rect = [&](const Rect& rect)
    {
        double rect_t = 0.0;
        Face rect_face = Face::Wall;
        if (enter_rect(rect, lo, ld, rect_t, rect_face) && rect_t < t)
        {
            t = rect_t;
            face = rect_face;
        }
    };
    if (s.hole > 0.0)
    {
        // The through hole splits the section into two slabs; its walls face each other.
        try_rect({{-a, -b},
                  {-s.hole, b},
                  {Face::BoxLeft, Face::HoleWall, Face::BoxFront, Face::BoxBack}});
        try_rect({{s.hole, -b},
                  {a, b},
                  {Face::HoleWall, Face::BoxRight, Face::BoxFront, Face::BoxBack}});
    }
    else
    {
        try_rect(
            {{-a, -b}, {a, b}, {Face::BoxLeft, Face::BoxRight, Face::BoxFront, Face::BoxBack}});
    }
    if (!std::isfinite(t))
        return false;
    hit = o + t * d;
    return true;
}

// Sectors of 2 pi / count alternate between two paints; offset keeps the sector borders off
// the rotating scan's profile angles.
bool odd_sector(double phi, int count, double offset)
{
    const auto sector =
        static_cast<long>(std::floor((phi + offset) / (2.0 * pi / static_cast<double>(count))));
    return (sector % 2) != 0;
}

Rgb8 paint(const Geometry& g, Face face, double z, double phi)
{
    switch (face)
    {
    case Face::Platform:
        return kPlatformColor;
    case Face::BoxFront:
        return kRed;
    case Face::BoxBack:
        return kGreen;
    case Face::BoxLeft:
        return kYellow;
    case Face::BoxRight:
        return kBlue;
    case Face::HoleWall:
        return kGray;
    case Face::Wall:
        break;
    }
    const double t = z / g.size;
    switch (g.object)
    {
    case SynthObject::Sphere:
        if (t > 0.7)
            return kRed;
        if (t < 0.3)
            return kBlue;
        // A meridian facing the translating scanner (-y), so its lines cross a boundary too.
        if (std::abs(std::remainder(phi + 0.5 * pi, 2.0 * pi)) < 5.0 * pi / 180.0)
            return kGreen;
        return kWhite;
    case SynthObject::Vase:
        if (t > 0.55 && t < 0.65)
            return kRed;
        return odd_sector(phi, 12, 0.1) ? kCream : kBlue;
    case SynthObject::FlowerPot:
        if (t >= kLipHeight)
            return kDarkTerracotta;
        if (t > 0.4 && t < 0.55)
            return odd_sector(phi, 10, 0.05) ? kGreen : kCream;
        return kTerracotta;
    case SynthObject::Box:
        break;
    }
    return kWhite;
}

struct Hit
{
    Vec3d position;
    Rgb8 color;
    bool platform = false;
};

// Translating: the ray comes from y = -infinity along +y at (x, s.z).
bool hit_translating(const Geometry& g, const Section& s, double x, Hit& hit)
{
    Vec2d p;
    Face face = Face::Wall;
    double phi = 0.0;
    if (s.radius >= 0.0)
    {
        if (std::abs(x) > s.radius)
            return false;
        p = {x, -std::sqrt(s.radius * s.radius - x * x)};
        phi = std::atan2(p.y(), p.x());
        face = s.platform ? Face::Platform : Face::Wall;
    }
    else if (s.box)
    {
        if (!cast_box(g, s, {x, -kRayStart * g.size}, {0.0, 1.0}, p, face))
            return false;
    }
    else
    {
        return false;
    }
    hit.position = {p.x(), p.y(), s.z};
    hit.color = paint(g, face, s.z, phi);
    hit.platform = s.platform;
    return true;
}

// Rotating: the ray runs towards the axis from the direction u = (cos theta, sin theta).
bool hit_rotating(const Geometry& g, const Section& s, const Vec2d& u, double theta, Hit& hit)
{
    Vec2d p;
    Face face = Face::Wall;
    if (s.radius >= 0.0)
    {
        p = s.radius * u;
        face = s.platform ? Face::Platform : Face::Wall;
    }
    else if (s.box)
    {
        // Every section is point-symmetric about the axis, so a ray that enters the hole leaves
        // on the far side and the first hit always lies on the scanner's side (s > 0).
        if (!cast_box(g, s, kRayStart * g.size * u, -u, p, face))
            return false;
    }
    else
    {
        return false;
    }
    hit.position = {p.x(), p.y(), s.z};
    hit.color = paint(g, face, s.z, theta);
    hit.platform = s.platform;
    return true;
}

// ---------------------------------------------------------------------------------------------
// Distances to the analytic surface, in units of size.

double segment_distance(const Vec2d& p, const Vec2d& a, const Vec2d& b)
{
    const Vec2d ab = b - a;
    const double length2 = ab.squaredNorm();
    const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
    return (p - (a + t * ab)).norm();
}

double interval_distance(double v, double lo, double hi)
{
    return v < lo ? lo - v : (v > hi ? v - hi : 0.0);
}

const std::vector<double>& vase_table()
{
    static const std::vector<double> table = []
    {
        std::vector<double> radii(kVaseSegments + 1);
        for (std::size_t i = 0; i <= kVaseSegments; ++i)
            radii[i] = vase_radius(static_cast<double>(i) / kVaseSegments);
        return radii;
    }();
    return table;
}

// q = (rho, z) in the half-plane through the axis.
double vase_distance(const Vec2d& q)
{
    const auto& radii = vase_table();
    const double n = static_cast<double>(kVaseSegments);
    double best = std::min(segment_distance(q, {0.0, 0.0}, {radii.front(), 0.0}),
                           segment_distance(q, {0.0, 1.0}, {radii.back(), 1.0}));
    if (q.y() >= 0.0 && q.y() <= 1.0)
        best = std::min(best, std::abs(q.x() - vase_radius(q.y())));
    // The nearest wall point lies within `best` of q, so only wall segments whose z range meets
    // [z - best, z + best] can be nearer; walking outwards from z shrinks that window as `best`
    // drops.
    const double start = std::clamp(std::floor(q.y() * n), 0.0, n - 1.0);
    const auto centre = static_cast<std::size_t>(start);
    auto segment = [&](std::size_t i)
    {
        const Vec2d a{radii[i], static_cast<double>(i) / n};
        const Vec2d b{radii[i + 1], static_cast<double>(i + 1) / n};
        best = std::min(best, segment_distance(q, a, b));
    };
    for (std::size_t i = centre; i < kVaseSegments && static_cast<double>(i) / n < q.y() + best;
         ++i)
        segment(i);
    for (std::size_t i = centre; i-- > 0 && static_cast<double>(i + 1) / n > q.y() - best;)
        segment(i);
    return best;
}

double pot_distance(const Vec2d& q)
{
    static constexpr std::array<std::array<double, 2>, 6> kProfile{{
        {0.0, 0.0},
        {kPotBottomRadius, 0.0},
        {kPotTopRadius, kLipHeight},
        {kLipRadius, kLipHeight},
        {kLipRadius, 1.0},
        {0.0, 1.0},
    }};
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < kProfile.size(); ++i)
        best = std::min(best, segment_distance(q, {kProfile[i][0], kProfile[i][1]},
                                               {kProfile[i + 1][0], kProfile[i + 1][1]}));
    return best;
}

// The boundary of (box minus hole cylinder): the faces outside the hole and the hole's wall.
double box_distance(const Vec3d& p)
{
    const Vec2d l = to_box_frame({p.x(), p.y()});
    const double x = l.x();
    const double y = l.y();
    const double z = p.z();
    const double a = kBoxHalfX;
    const double b = kBoxHalfY;
    const double dz_hole = z - kHoleHeight;

    // faces x = +-a and z = 0, 1: plain rectangles
    const double dy_in = interval_distance(y, -b, b);
    const double dz_in = interval_distance(z, 0.0, 1.0);
    const double dx_in = interval_distance(x, -a, a);
    double best = std::hypot(std::abs(x) - a, dy_in, dz_in);
    best = std::min(best, std::hypot(dx_in, dy_in, std::min(std::abs(z), std::abs(z - 1.0))));
    // faces y = +-b: rectangles with the hole's disk cut out (the disk is inside the rectangle)
    const double plane = std::abs(y) - b;
    const double hole_rho = std::hypot(x, dz_hole);
    const double in_plane = (dx_in > 0.0 || dz_in > 0.0) ? std::hypot(dx_in, dz_in)
                                                         : std::max(kHoleRadius - hole_rho, 0.0);
    best = std::min(best, std::hypot(plane, in_plane));
    // the hole's wall: a cylinder along local y, |y| <= b
    best = std::min(best, std::hypot(hole_rho - kHoleRadius, dy_in));
    return best;
}

double platform_distance(const Vec2d& q)
{
    const double r = kPlatformRadius;
    const double t = kPlatformThickness;
    return std::min({segment_distance(q, {0.0, -t}, {r, -t}),
                     segment_distance(q, {r, -t}, {r, 0.0}),
                     segment_distance(q, {r, 0.0}, {0.0, 0.0})});
}

double distance(const Geometry& g, const Vec3d& world)
{
    const Vec3d p = world / g.size;
    const Vec2d q{std::hypot(p.x(), p.y()), p.z()};
    double d = 0.0;
    switch (g.object)
    {
    case SynthObject::Sphere:
        d = std::abs((p - Vec3d(0.0, 0.0, kSphereRadius)).norm() - kSphereRadius);
        break;
    case SynthObject::Vase:
        d = vase_distance(q);
        break;
    case SynthObject::Box:
        d = box_distance(p);
        break;
    case SynthObject::FlowerPot:
        d = pot_distance(q);
        break;
    }
    if (g.platform)
        d = std::min(d, platform_distance(q));
    return d * g.size;
}

// ---------------------------------------------------------------------------------------------
// The scan.

void push_hit(const Hit& hit, std::uint32_t sample, ScanCloud& cloud, SynthTruth& truth)
{
    cloud.positions.push_back(hit.position.cast<float>());
    cloud.colors.push_back(hit.color);
    cloud.sample_index.push_back(sample);
    truth.platform.push_back(hit.platform ? 1 : 0);
}

// Ends a line; remembers the direction its rays travel (away from the scanner) if it had hits.
void end_line(ScanCloud& cloud, std::vector<Vec3d>& line_ray, const Vec3d& ray)
{
    const std::size_t lines = cloud.line_count();
    cloud.end_line();
    if (cloud.line_count() != lines)
        line_ray.push_back(ray);
}

void scan_translating(const SynthParams& params, const Geometry& g, SynthResult& result,
                      std::vector<Vec3d>& line_ray)
{
    const double dz = (g.z_max - g.z_min) / params.lines;
    const double dx = 2.0 * g.half_width / params.points_per_line;
    result.truth.spacing = dx;
    for (std::uint32_t i = 0; i < params.lines; ++i)
    {
        const Section section = section_at(g, g.z_min + (i + 0.5) * dz);
        for (std::uint32_t j = 0; j < params.points_per_line; ++j)
        {
            Hit hit;
            if (hit_translating(g, section, -g.half_width + (j + 0.5) * dx, hit))
                push_hit(hit, j, result.cloud, result.truth);
        }
        end_line(result.cloud, line_ray, Vec3d::UnitY());
    }
}

void scan_rotating(const SynthParams& params, const Geometry& g, SynthResult& result,
                   std::vector<Vec3d>& line_ray)
{
    const double dz = (g.z_max - g.z_min) / params.points_per_line;
    result.truth.spacing = dz;
    // Every profile samples the same heights, so the sections are cut once.
    std::vector<Section> sections(params.points_per_line);
    for (std::uint32_t j = 0; j < params.points_per_line; ++j)
        sections[j] = section_at(g, g.z_min + (j + 0.5) * dz);
    for (std::uint32_t k = 0; k < params.lines; ++k)
    {
        const double theta = 2.0 * pi * k / params.lines;
        const Vec2d u{std::cos(theta), std::sin(theta)};
        for (std::uint32_t j = 0; j < params.points_per_line; ++j)
        {
            Hit hit;
            if (hit_rotating(g, sections[j], u, theta, hit))
                push_hit(hit, j, result.cloud, result.truth);
        }
        end_line(result.cloud, line_ray, Vec3d(-u.x(), -u.y(), 0.0));
    }
}

// The points [lo, hi) of one line form a smooth, gap-free stretch of the object, free of
// other spikes: the place for a spike the despiker can be fairly asked to find.
bool quiet_stretch(const ScanCloud& cloud, const SynthTruth& truth, std::size_t lo, std::size_t hi)
{
    const double max_step = kMaxStepInSpacings * truth.spacing;
    for (std::size_t j = lo; j < hi; ++j)
    {
        if (truth.platform[j] || truth.spike[j])
            return false;
        if (j == lo)
            continue;
        if (cloud.sample_index[j] != cloud.sample_index[j - 1] + 1)
            return false;
        const Vec3f step = cloud.positions[j] - cloud.positions[j - 1];
        if (step.norm() > max_step)
            return false;
        if (j + 1 < hi)
        {
            const Vec3f next = cloud.positions[j + 1] - cloud.positions[j];
            if (step.dot(next) < kMinTurnCos * step.norm() * next.norm())
                return false;
        }
    }
    return true;
}

// Every point of the block, moved by offset along its ray, lies well off the surface (not
// merely displaced within it, as at grazing incidence) and, rotating, stays in its half-plane.
bool stands_out(const Geometry& g, const ScanCloud& cloud, std::size_t first, std::size_t width,
                const Vec3d& ray, double offset)
{
    const bool rotating = cloud.mode == ScanMode::Rotating;
    for (std::size_t j = first; j < first + width; ++j)
    {
        // Cheap first: where the line runs nearly along the ray (grazing incidence) the offset
        // mostly slides along the surface. The exact distance below has the last word.
        const Vec3d chord = (cloud.positions[j + 1] - cloud.positions[j - 1]).cast<double>();
        if (chord.cross(ray).norm() < kGrazingSine * chord.norm())
            return false;
        const Vec3d clean = cloud.positions[j].cast<double>();
        const Vec3d moved = clean + offset * ray;
        if (rotating && moved.head<2>().dot(clean.head<2>()) <= 0.0)
            return false;
        if (distance(g, moved) < kMinStandOff * std::abs(offset))
            return false;
    }
    return true;
}

void inject_spikes(const SynthParams& params, const Geometry& g, const std::vector<Vec3d>& line_ray,
                   SynthResult& result)
{
    ScanCloud& cloud = result.cloud;
    SynthTruth& truth = result.truth;
    const std::size_t n = cloud.size();
    const auto object_points = static_cast<std::size_t>(
        std::count(truth.platform.begin(), truth.platform.end(), std::uint8_t{0}));
    const auto target = static_cast<std::size_t>(
        std::llround(params.spike_rate * static_cast<double>(object_points)));
    if (target == 0 || n == 0)
        return;
    const double height =
        params.spike_height > 0.0 ? params.spike_height : kDefaultSpikeHeight * params.size;
    Rng rng(stream_seed(params.seed, kSpikeStream));
    // Random draws with rejection: cheap while spikes are sparse; the cap ends the search when
    // the quiet stretches are too few for the requested rate.
    const std::size_t max_attempts = 20 * target + 1000;
    std::size_t placed = 0;
    std::size_t events = 0;
    for (std::size_t attempt = 0; attempt < max_attempts && placed < target; ++attempt)
    {
        const std::size_t width = events % 2 == 0 ? 1 : 2; // alternate single and double spikes
        const std::size_t first = rng.below(n);
        const auto line = static_cast<std::size_t>(
            std::upper_bound(cloud.line_offsets.begin(), cloud.line_offsets.end(), first) -
            cloud.line_offsets.begin() - 1);
        const auto [begin, end] = cloud.line_range(line);
        if (first < begin + kGuard || first + width + kGuard > end)
            continue;
        if (!quiet_stretch(cloud, truth, first - kGuard, first + width + kGuard))
            continue;
        const Vec3d& ray = line_ray[line];
        double offset = height * rng.uniform(0.7, 1.3) * (rng.coin() ? 1.0 : -1.0);
        if (!stands_out(g, cloud, first, width, ray, offset))
        {
            offset = -offset;
            if (!stands_out(g, cloud, first, width, ray, offset))
                continue;
        }
        for (std::size_t j = first; j < first + width; ++j)
        {
            cloud.positions[j] = (cloud.positions[j].cast<double>() + offset * ray).cast<float>();
            truth.spike[j] = 1;
        }
        placed += width;
        ++events;
    }
}

void add_noise(const SynthParams& params, const std::vector<Vec3d>& line_ray, ScanCloud& cloud)
{
    if (params.noise == 0.0)
        return;
    Rng rng(stream_seed(params.seed, kNoiseStream));
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        const Vec3d& ray = line_ray[k];
        for (std::size_t i = begin; i < end; ++i)
        {
            const Vec3d p =
                cloud.positions[i].cast<double>() + params.noise * rng.normal_box_muller() * ray;
            cloud.positions[i] = p.cast<float>();
        }
    }
}

// Stray fragments a little in front of the surface, each along its mode's line direction (x at
// one height, translating; z in one half-plane, rotating), as dust or a stray reflection gives.
void add_broken_lines(const SynthParams& params, const Geometry& g, SynthResult& result)
{
    ScanCloud& cloud = result.cloud;
    SynthTruth& truth = result.truth;
    const std::size_t scanned = cloud.size();
    const double spacing = truth.spacing;
    const bool translating = params.mode == ScanMode::Translating;
    const Vec3d along = translating ? Vec3d::UnitX() : Vec3d::UnitZ();
    Rng rng(stream_seed(params.seed, kBrokenStream));
    for (std::uint32_t b = 0; b < params.broken_lines; ++b)
    {
        const std::size_t count = 2 + rng.below(4);
        Vec3d anchor(0.0, -0.5 * g.size, 0.5 * g.size);
        Rgb8 color = kGray;
        for (int tries = 0; tries < 16 && scanned > 0; ++tries)
        {
            const std::size_t i = rng.below(scanned);
            if (!truth.platform[i])
            {
                anchor = cloud.positions[i].cast<double>();
                color = cloud.colors[i];
                break;
            }
        }
        Vec3d ray = Vec3d::UnitY();
        if (!translating && anchor.head<2>().norm() > 0.0)
        {
            const Vec2d u = anchor.head<2>().normalized();
            ray = Vec3d(-u.x(), -u.y(), 0.0);
        }
        const double gap = g.size * rng.uniform(0.02, 0.08);
        const Vec3d start =
            anchor - gap * ray - 0.5 * static_cast<double>(count - 1) * spacing * along;
        for (std::size_t j = 0; j < count; ++j)
        {
            const Vec3d p = start + static_cast<double>(j) * spacing * along +
                            0.25 * spacing * rng.normal_box_muller() * ray;
            cloud.positions.push_back(p.cast<float>());
            cloud.colors.push_back(color);
            cloud.sample_index.push_back(static_cast<std::uint32_t>(j));
            truth.platform.push_back(0);
        }
        truth.broken_lines.push_back(static_cast<std::uint32_t>(cloud.line_count()));
        cloud.end_line();
    }
}

} // namespace

std::string_view to_string(SynthObject object)
{
    switch (object)
    {
    case SynthObject::Sphere:
        return "sphere";
    case SynthObject::Vase:
        return "vase";
    case SynthObject::Box:
        return "box";
    case SynthObject::FlowerPot:
        return "flowerpot";
    }
    return "unknown";
}

SynthObject synth_object_from_string(std::string_view text)
{
    for (auto object :
         {SynthObject::Sphere, SynthObject::Vase, SynthObject::Box, SynthObject::FlowerPot})
        if (text == to_string(object))
            return object;
    throw InvalidInput("synthetic object must be sphere, vase, box or flowerpot, got " +
                       excerpt(text));
}

SynthResult synthesize(const SynthParams& params)
{
    validate_params(params);
    const Geometry g = make_geometry(params);

    SynthResult result;
    ScanCloud& cloud = result.cloud;
    SynthTruth& truth = result.truth;
    cloud.mode = params.mode;
    const std::size_t capacity =
        std::size_t{params.lines} * params.points_per_line + 5 * std::size_t{params.broken_lines};
    cloud.positions.reserve(capacity);
    cloud.colors.reserve(capacity);
    cloud.sample_index.reserve(capacity);
    cloud.line_offsets.reserve(std::size_t{params.lines} + params.broken_lines + 1);
    truth.platform.reserve(capacity);
    truth.broken_lines.reserve(params.broken_lines);
    std::vector<Vec3d> line_ray; // per recorded line: the direction its rays travel
    line_ray.reserve(params.lines);

    if (params.mode == ScanMode::Translating)
        scan_translating(params, g, result, line_ray);
    else
        scan_rotating(params, g, result, line_ray);

    // Spikes are placed on the clean scan, so "smooth stretch" and "off the surface" are judged
    // on the truth; the noise then moves spikes and clean points alike.
    truth.spike.assign(cloud.size(), 0);
    inject_spikes(params, g, line_ray, result);
    add_noise(params, line_ray, cloud);
    add_broken_lines(params, g, result);
    truth.spike.resize(cloud.size(), 0);
    return result;
}

double surface_distance(const SynthParams& params, const Vec3d& point)
{
    validate_params(params);
    if (!point.allFinite())
        return std::numeric_limits<double>::quiet_NaN();
    return distance(make_geometry(params), point);
}

} // namespace colorsurf::synth
