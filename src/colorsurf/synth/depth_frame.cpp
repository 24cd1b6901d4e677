// SPDX-License-Identifier: MIT
// The synthetic depth camera (issue 9). The scene is a handful of analytic parts (bounded planes,
// a box, a capped cylinder, a sphere), so every pixel's first hit and every projector shadow is
// exact; the sensor's faults are then added in the order a structured-light camera makes them:
// range noise, then disparity quantization, with dropout blobs and spikes on top.
#include "colorsurf/synth/depth_frame.h"

#include "colorsurf/core/error.h"
#include "colorsurf/synth/random.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <vector>

namespace colorsurf::synth
{
namespace
{

using std::numbers::pi;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// The office corner, metres, camera coordinates (x right, y down, z forward); depth_frame.h
// describes it for users.

constexpr double kBackWallZ = 3.6;
constexpr double kFloorY = 1.1;
constexpr double kCornerX = -1.6; // where the left wall meets the back wall
// The left wall turns this far from the z axis towards the camera: x = kCornerX + (3.6 - z) T,
// so it spans depths from about 2 m to the corner, seen obliquely.
constexpr double kLeftWallTan = 0.36397023426620234; // tan 20°
constexpr double kDoorX0 = 0.9;
constexpr double kDoorX1 = 1.5;
constexpr double kDoorTopY = -0.95;
constexpr double kDoorFrame = 0.05; // painted frame around the doorway
constexpr double kSkirting = 0.08;  // dark band at the foot of the walls

constexpr double kTableTopY = 0.35;
const Vec3d kTableMin{-0.6, kTableTopY, 0.8}; // a 4 cm thick top
const Vec3d kTableMax{0.35, kTableTopY + 0.04, 1.6};
constexpr double kMugX = 0.15;
constexpr double kMugZ = 1.45;
constexpr double kMugRadius = 0.05;
constexpr double kMugTop = kTableTopY - 0.11; // y; it stands on the table
constexpr double kMugBandTop = 0.275;
constexpr double kMugBandBottom = 0.30;
constexpr double kBallRadius = 0.12;
const Vec3d kBallCentre{-0.25, kTableTopY - kBallRadius, 1.2};

constexpr double kTile = 0.5;
constexpr double kTileSeam = 0.012;

// The poster on the back wall (x, y on the wall) and its "text": lines of dark words.
constexpr double kPosterX0 = -0.45, kPosterX1 = 0.25, kPosterY0 = -1.1, kPosterY1 = -0.1;
constexpr double kTextX0 = -0.40, kTextX1 = 0.20, kTextY0 = -0.48, kTextPitch = 0.045;
constexpr double kTextHeight = 0.014;
constexpr int kTextLines = 8;

constexpr Rgb8 kBeige{226, 214, 190};
constexpr Rgb8 kSage{198, 206, 186};
constexpr Rgb8 kSkirtingColor{92, 88, 84};
constexpr Rgb8 kDoorFrameColor{110, 72, 45};
constexpr Rgb8 kPaper{246, 244, 236};
constexpr Rgb8 kInk{35, 35, 40};
constexpr Rgb8 kRed{200, 30, 35};
constexpr Rgb8 kBlue{30, 60, 170};
constexpr Rgb8 kYellow{230, 195, 40};
constexpr Rgb8 kGreen{40, 160, 70};
constexpr Rgb8 kTileA{132, 116, 98};
constexpr Rgb8 kTileB{146, 130, 110};
constexpr Rgb8 kSeam{82, 72, 62};
constexpr Rgb8 kWood{172, 122, 72};
constexpr Rgb8 kMugRed{190, 25, 30};
constexpr Rgb8 kMugWhite{240, 240, 235};
constexpr Rgb8 kCoffee{62, 36, 20};
constexpr Rgb8 kBallBlue{30, 70, 200};
constexpr Rgb8 kBallYellow{235, 200, 30};

// The scene's smooth pieces: a spike needs one piece under it and its guards.
enum class Surface : std::uint8_t
{
    None,
    BackWall,
    LeftWall,
    Floor,
    TableTop, // the table is a box, but only its top can face the camera
    TableSide,
    MugSide,
    MugCap,
    Ball,
};

// ---------------------------------------------------------------------------------------------
// Sensor model.

constexpr double kMinDepth = 0.05; // nearer than this (noise gone wild) is no return
// A spike moves along its ray by 10..30 units of max(sigma(z), q(z), kSpikeFloor) and ends at
// least kSpikeStandOff units off the scene: beyond what noise and quantization reach (a clean
// point lies within about 3 units), even on a surface seen at grazing incidence, where only
// the larger offsets stand out.
constexpr double kSpikeFloor = 0.003;
constexpr double kSpikeStandOff = 6.0;
constexpr double kMaxDepthJump = 0.05; // relative depth step between guard pixels, at most
constexpr std::size_t kGuard = 3;
constexpr double kMinBlobAxis = 1.0; // dropout blobs' semi-axes, pixels
constexpr double kMaxBlobAxis = 4.0;

// Independent random streams: changing one feature leaves the others' numbers alone.
constexpr std::uint64_t kNoiseStream = 1;
constexpr std::uint64_t kDropoutStream = 2;
constexpr std::uint64_t kSpikeStream = 3;
constexpr std::uint64_t kSharedNoiseStream = 4;

void validate_params(const DepthFrameParams& params)
{
    DepthFrameParams limits = params;
    check_param_limits(limits, "DepthFrameParams");
    require_indexable(std::uint64_t{params.width} * params.height,
                      "DepthFrameParams.width * DepthFrameParams.height");
}

double focal_length(const DepthFrameParams& params)
{
    return 0.5 * params.width / std::tan(0.5 * params.fov_deg * pi / 180.0);
}

// ---------------------------------------------------------------------------------------------
// Membership and distances of the bounded planes.

// The left wall's line in the xz plane: x + T z = c; the room lies where x + T z > c.
constexpr double kLeftWallC = kCornerX + kLeftWallTan * kBackWallZ;
constexpr double kLeftWallNorm = 1.0641777724759121; // sqrt(1 + T^2) = 1 / cos 20°

double room_side(double x, double z) // signed distance (xz) to the left wall's line, room > 0
{
    return (x + kLeftWallTan * z - kLeftWallC) / kLeftWallNorm;
}

bool in_doorway(double x, double y)
{
    return x > kDoorX0 && x < kDoorX1 && y > kDoorTopY;
}

bool on_back_wall(double x, double y)
{
    return x >= kCornerX && y <= kFloorY && !in_doorway(x, y);
}

double segment_distance(const Vec2d& p, const Vec2d& a, const Vec2d& b)
{
    const Vec2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * ab)).norm();
}

double back_wall_distance(const Vec3d& p)
{
    const Vec2d q{p.x(), p.y()};
    double in_plane = 0.0;
    if (!on_back_wall(q.x(), q.y()))
    {
        // The wall's outline: its left edge and foot, and the doorway's jambs and lintel.
        constexpr double kFar = 1e6;
        in_plane = std::min({segment_distance(q, {kCornerX, -kFar}, {kCornerX, kFloorY}),
                             segment_distance(q, {kCornerX, kFloorY}, {kDoorX0, kFloorY}),
                             segment_distance(q, {kDoorX1, kFloorY}, {kFar, kFloorY}),
                             segment_distance(q, {kDoorX0, kDoorTopY}, {kDoorX0, kFloorY}),
                             segment_distance(q, {kDoorX1, kDoorTopY}, {kDoorX1, kFloorY}),
                             segment_distance(q, {kDoorX0, kDoorTopY}, {kDoorX1, kDoorTopY})});
    }
    return std::hypot(p.z() - kBackWallZ, in_plane);
}

double left_wall_distance(const Vec3d& p)
{
    // s: along the wall from the corner towards the camera; the wall is s >= 0, y <= floor.
    const double s = (kLeftWallTan * (p.x() - kCornerX) - (p.z() - kBackWallZ)) / kLeftWallNorm;
    const double in_plane = std::hypot(std::max(-s, 0.0), std::max(p.y() - kFloorY, 0.0));
    return std::hypot(room_side(p.x(), p.z()), in_plane);
}

double floor_distance(const Vec3d& p)
{
    return std::hypot(p.y() - kFloorY, std::max(-room_side(p.x(), p.z()), 0.0));
}

double box_distance(const Vec3d& p, const Vec3d& lo, const Vec3d& hi)
{
    const Vec3d centre = 0.5 * (lo + hi);
    const Vec3d half = 0.5 * (hi - lo);
    const Vec3d q = (p - centre).cwiseAbs() - half;
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return std::abs(outside + inside);
}

double mug_distance(const Vec3d& p)
{
    const double half_height = 0.5 * (kTableTopY - kMugTop);
    const double rho = std::hypot(p.x() - kMugX, p.z() - kMugZ);
    const Vec2d q{rho - kMugRadius, std::abs(p.y() - 0.5 * (kTableTopY + kMugTop)) - half_height};
    return std::abs(std::min(q.maxCoeff(), 0.0) + q.cwiseMax(0.0).norm());
}

double scene_distance(const Vec3d& p)
{
    return std::min({back_wall_distance(p), left_wall_distance(p), floor_distance(p),
                     box_distance(p, kTableMin, kTableMax), mug_distance(p),
                     std::abs((p - kBallCentre).norm() - kBallRadius)});
}

// ---------------------------------------------------------------------------------------------
// Ray casting: first hits of rays from the camera, and segments towards the projector.

// Parameter interval [t0, t1] of the line o + t v inside the solid; empty when t0 > t1.
struct Span
{
    double t0 = kInf;
    double t1 = -kInf;
    int axis = 0; // the slab whose entry is t0 (boxes, cylinders: 1 = a cap)
};

// inv = 1 / v per component (inf where v is 0), shared by the slabs of a ray's tests.
Span box_span(const Vec3d& o, const Vec3d& v, const Vec3d& inv, const Vec3d& lo, const Vec3d& hi)
{
    Span span{-kInf, kInf, 0};
    for (int axis = 0; axis < 3; ++axis)
    {
        if (v[axis] == 0.0)
        {
            if (o[axis] < lo[axis] || o[axis] > hi[axis])
                return {};
            continue;
        }
        double t0 = (lo[axis] - o[axis]) * inv[axis];
        double t1 = (hi[axis] - o[axis]) * inv[axis];
        if (t0 > t1)
            std::swap(t0, t1);
        if (t0 > span.t0)
        {
            span.t0 = t0;
            span.axis = axis;
        }
        span.t1 = std::min(span.t1, t1);
        if (span.t0 > span.t1)
            return {};
    }
    return span;
}

Span mug_span(const Vec3d& o, const Vec3d& v, const Vec3d& inv)
{
    // the infinite cylinder about the vertical axis, then the slab between the caps
    const double ox = o.x() - kMugX;
    const double oz = o.z() - kMugZ;
    const double a = v.x() * v.x() + v.z() * v.z();
    const double b = ox * v.x() + oz * v.z();
    const double c = ox * ox + oz * oz - kMugRadius * kMugRadius;
    Span span{-kInf, kInf, 0};
    if (a == 0.0)
    {
        if (c > 0.0)
            return {};
    }
    else
    {
        const double disc = b * b - a * c;
        if (disc < 0.0)
            return {};
        const double root = std::sqrt(disc);
        span.t0 = (-b - root) / a;
        span.t1 = (-b + root) / a;
    }
    if (v.y() == 0.0)
    {
        if (o.y() < kMugTop || o.y() > kTableTopY)
            return {};
        return span;
    }
    double t0 = (kMugTop - o.y()) * inv.y();
    double t1 = (kTableTopY - o.y()) * inv.y();
    if (t0 > t1)
        std::swap(t0, t1);
    if (t0 > span.t0)
    {
        span.t0 = t0;
        span.axis = 1;
    }
    span.t1 = std::min(span.t1, t1);
    return span;
}

Span ball_span(const Vec3d& o, const Vec3d& v)
{
    const Vec3d oc = o - kBallCentre;
    const double a = v.squaredNorm();
    const double b = oc.dot(v);
    const double c = oc.squaredNorm() - kBallRadius * kBallRadius;
    const double disc = b * b - a * c;
    if (disc < 0.0)
        return {};
    const double root = std::sqrt(disc);
    return {(-b - root) / a, (-b + root) / a, 0};
}

// Parameter where the line o + t v meets each plane (inf when parallel).
double plane_t(double o, double v, double level)
{
    return v == 0.0 ? kInf : (level - o) / v;
}

double left_wall_t(const Vec3d& o, const Vec3d& v)
{
    const double dv = v.x() + kLeftWallTan * v.z();
    return dv == 0.0 ? kInf : (kLeftWallC - o.x() - kLeftWallTan * o.z()) / dv;
}

bool on_left_wall(const Vec3d& p)
{
    return p.z() <= kBackWallZ && p.y() <= kFloorY;
}
bool on_floor(const Vec3d& p)
{
    return room_side(p.x(), p.z()) >= 0.0;
}

struct Hit
{
    double t = kInf; // along the pixel's ray (x / z, y / z, 1): the depth z
    Surface surface = Surface::None;
};

// The solids' bounding boxes, and the range of x / z and y / z they cover seen from the camera
// (they lie at z > 0), so most rays skip them after four comparisons.
struct Bounds
{
    Vec3d lo;
    Vec3d hi;
    double x0, x1, y0, y1; // x / z and y / z over the box

    Bounds(const Vec3d& lo_, const Vec3d& hi_)
        : lo(lo_)
        , hi(hi_)
        , x0(std::min(lo.x() / lo.z(), lo.x() / hi.z()))
        , x1(std::max(hi.x() / lo.z(), hi.x() / hi.z()))
        , y0(std::min(lo.y() / lo.z(), lo.y() / hi.z()))
        , y1(std::max(hi.y() / lo.z(), hi.y() / hi.z()))
    {
    }
    bool seen_along(const Vec3d& d) const // a pixel's ray (x / z, y / z, 1)
    {
        return d.x() >= x0 && d.x() <= x1 && d.y() >= y0 && d.y() <= y1;
    }
    bool meets(const Vec3d& a, const Vec3d& b) const // the box of the segment ab overlaps
    {
        return (a.cwiseMax(b).array() >= lo.array()).all() &&
               (a.cwiseMin(b).array() <= hi.array()).all();
    }
};

const Bounds kTableBounds(kTableMin, kTableMax);
const Bounds kMugBounds({kMugX - kMugRadius, kMugTop, kMugZ - kMugRadius},
                        {kMugX + kMugRadius, kTableTopY, kMugZ + kMugRadius});
const Bounds kBallBounds(kBallCentre - Vec3d::Constant(kBallRadius),
                         kBallCentre + Vec3d::Constant(kBallRadius));

// First hit of a pixel's ray d = (x / z, y / z, 1) from the camera.
Hit cast_ray(const Vec3d& d)
{
    const Vec3d o = Vec3d::Zero();
    Hit hit;
    auto consider = [&](double t, Surface surface)
    {
        if (t > 0.0 && t < hit.t)
        {
            hit.t = t;
            hit.surface = surface;
        }
    };
    if (on_back_wall(kBackWallZ * d.x(), kBackWallZ * d.y()))
        consider(kBackWallZ, Surface::BackWall);
    const double t_left = left_wall_t(o, d);
    if (std::isfinite(t_left) && on_left_wall(t_left * d))
        consider(t_left, Surface::LeftWall);
    const double t_floor = plane_t(0.0, d.y(), kFloorY);
    if (std::isfinite(t_floor) && on_floor(t_floor * d))
        consider(t_floor, Surface::Floor);
    const bool table = kTableBounds.seen_along(d);
    const bool mug = kMugBounds.seen_along(d);
    const bool ball = kBallBounds.seen_along(d);
    if (!(table || mug || ball))
        return hit;
    const Vec3d inv = d.cwiseInverse();
    if (table)
    {
        const Span span = box_span(o, d, inv, kTableMin, kTableMax);
        if (span.t0 <= span.t1)
            consider(span.t0, span.axis == 1 ? Surface::TableTop : Surface::TableSide);
    }
    if (mug)
    {
        const Span span = mug_span(o, d, inv);
        if (span.t0 <= span.t1)
            consider(span.t0, span.axis == 1 ? Surface::MugCap : Surface::MugSide);
    }
    if (ball)
    {
        const Span span = ball_span(o, d);
        if (span.t0 <= span.t1)
            consider(span.t0, Surface::Ball);
    }
    return hit;
}

// Whether the segment from the surface point p (on `surface`) to the projector crosses the
// scene. The projector lies in front of the back wall, above the floor, on the room's side of
// the left wall, so the segment can cross a plane only from a point beyond it; a plane cannot
// block its own points. The solids are convex, so a segment that leaves a solid's surface
// outwards meets it nowhere else, and one that runs into it is blocked.
bool in_shadow(const Vec3d& p, Surface surface)
{
    const Vec3d projector(kProjectorBaseline, 0.0, 0.0);
    const Vec3d v = projector - p;
    constexpr double kLo = 1e-9;
    constexpr double kHi = 1.0 - 1e-9;
    auto crosses = [&](double t) { return t > kLo && t < kHi; };
    auto through = [&](const Span& span)
    { return std::max(span.t0, kLo) < std::min(span.t1, kHi) - 1e-9; };
    if (surface != Surface::BackWall && p.z() > kBackWallZ)
    {
        const double t = plane_t(p.z(), v.z(), kBackWallZ);
        if (crosses(t))
        {
            const Vec3d q = p + t * v;
            if (on_back_wall(q.x(), q.y()))
                return true;
        }
    }
    if (surface != Surface::LeftWall && room_side(p.x(), p.z()) < 0.0)
    {
        const double t = left_wall_t(p, v);
        if (crosses(t) && on_left_wall(p + t * v))
            return true;
    }
    if (surface != Surface::Floor && p.y() > kFloorY)
    {
        const double t = plane_t(p.y(), v.y(), kFloorY);
        if (crosses(t) && on_floor(p + t * v))
            return true;
    }
    const Vec3d inv = v.cwiseInverse();
    return (kTableBounds.meets(p, projector) &&
            through(box_span(p, v, inv, kTableMin, kTableMax))) ||
           (kMugBounds.meets(p, projector) && through(mug_span(p, v, inv))) ||
           (kBallBounds.meets(p, projector) && through(ball_span(p, v)));
}

// ---------------------------------------------------------------------------------------------
// Paint.

double fraction(std::uint64_t a, std::uint64_t b) // a fixed pseudo-random number in [0, 1)
{
    return static_cast<double>(stream_seed(a, b) >> 11) * 0x1.0p-53;
}

bool in_text(double x, double y)
{
    const double line_pos = (y - kTextY0) / kTextPitch;
    const double line = std::floor(line_pos);
    if (line < 0.0 || line >= kTextLines || (line_pos - line) * kTextPitch > kTextHeight)
        return false;
    if (x < kTextX0 || x > kTextX1)
        return false;
    // words of 3..9 cm with 2 cm gaps; each line ends at a random length
    const auto index = static_cast<std::uint64_t>(line);
    const double end = kTextX1 - 0.25 * (kTextX1 - kTextX0) * fraction(index, 1000);
    double start = kTextX0;
    for (std::uint64_t word = 0; start < std::min(x, end) + 1e-12; ++word)
    {
        const double length = 0.03 + 0.06 * fraction(index, word);
        if (x < start + length)
            return x <= end;
        start += length + 0.02;
    }
    return false;
}

bool in_rect(double x, double y, double x0, double x1, double y0, double y1)
{
    return x >= x0 && x <= x1 && y >= y0 && y <= y1;
}

Rgb8 paint_back_wall(double x, double y)
{
    if (y > kFloorY - kSkirting)
        return kSkirtingColor;
    if (x > kDoorX0 - kDoorFrame && x < kDoorX1 + kDoorFrame && y > kDoorTopY - kDoorFrame)
        return kDoorFrameColor;
    if (!in_rect(x, y, kPosterX0, kPosterX1, kPosterY0, kPosterY1))
        return kBeige;
    if (in_rect(x, y, -0.40, 0.20, -1.05, -0.93))
        return kRed;
    if (in_rect(x, y, -0.40, -0.10, -0.87, -0.55))
        return kBlue;
    if (in_rect(x, y, -0.05, 0.20, -0.87, -0.72))
        return kYellow;
    if (in_rect(x, y, -0.05, 0.20, -0.67, -0.55))
        return kGreen;
    return in_text(x, y) ? kInk : kPaper;
}

Rgb8 paint_floor(double x, double z)
{
    const double u = x / kTile;
    const double v = z / kTile;
    const double half_seam = 0.5 * kTileSeam / kTile;
    if (std::abs(u - std::round(u)) < half_seam || std::abs(v - std::round(v)) < half_seam)
        return kSeam;
    return (static_cast<long>(std::floor(u)) + static_cast<long>(std::floor(v))) % 2 == 0 ? kTileA
                                                                                          : kTileB;
}

Rgb8 paint(const Vec3d& p, Surface surface)
{
    switch (surface)
    {
    case Surface::BackWall:
        return paint_back_wall(p.x(), p.y());
    case Surface::LeftWall:
        return p.y() > kFloorY - kSkirting ? kSkirtingColor : kSage;
    case Surface::Floor:
        return paint_floor(p.x(), p.z());
    case Surface::TableTop:
    case Surface::TableSide:
        return kWood;
    case Surface::MugSide:
        return p.y() > kMugBandTop && p.y() < kMugBandBottom ? kMugWhite : kMugRed;
    case Surface::MugCap:
        return kCoffee;
    case Surface::Ball:
        return p.x() < kBallCentre.x() ? kBallBlue : kBallYellow;
    case Surface::None:
        break;
    }
    return {};
}

// ---------------------------------------------------------------------------------------------
// The frame.

enum class Pixel : std::uint8_t
{
    NoReturn, // nothing within range, or the projector does not light it
    Valid,
    Dropped, // lost in a dropout blob
};

// Everything the later stages need to know per pixel, row-major.
struct Frame
{
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    double fx = 0.0;
    double sigma_scale = 0.0;  // noise * kDepthNoiseAt1m
    double step = 0.0;         // quantization * kDepthStepAt1m: the grid of 1/z, per metre
    std::vector<double> ray_x; // per column: x / z of its rays
    std::vector<double> ray_y; // per row: y / z of its rays
    std::vector<Pixel> state;
    std::vector<Surface> surface;
    std::vector<Rgb8> color;
    std::vector<double> depth; // true z
    std::vector<double> range; // noisy range along the unit ray

    std::size_t size() const { return state.size(); }
    Vec3d ray(std::size_t col, std::size_t row) const { return {ray_x[col], ray_y[row], 1.0}; }
    double sigma(double z) const { return sigma_scale * z * z; }
    double quantum(double z) const { return step * z * z; }
    // The stored point for a range along the pixel's ray; NaN when no return comes of it.
    Vec3d point(std::size_t col, std::size_t row, double r) const
    {
        const Vec3d d = ray(col, row);
        double z = r / d.norm();
        if (!(z > kMinDepth))
            return Vec3d::Constant(kNaN);
        // the nearest level n >= 1 of 1/z = n step; steps too fine for an integer leave z be
        const double level = 1.0 / (z * step);
        if (step > 0.0 && level < 0x1.0p52)
        {
            const auto n = static_cast<std::int64_t>(level + 0.5); // positive: truncation rounds
            z = 1.0 / (static_cast<double>(std::max<std::int64_t>(n, 1)) * step);
        }
        return z * d;
    }
};

// The shared part of the range noise, one unit-variance value per pixel (row-major): white
// noise over the frame padded by the kernel's reach, blurred along rows then columns by a
// Gaussian of sigma noise_correlation pixels whose squares sum to one, so every pixel's value
// is a unit normal and neighbours' values are close. Each padded row draws from its own
// stream. Empty when noise_correlation is 0.
std::vector<double> shared_noise(const DepthFrameParams& params)
{
    if (params.noise_correlation <= 0.0)
        return {};
    const double s = params.noise_correlation;
    const auto reach = static_cast<std::size_t>(std::ceil(3.0 * s));
    std::vector<double> kernel(2 * reach + 1);
    double sum2 = 0.0;
    for (std::size_t t = 0; t < kernel.size(); ++t)
    {
        const double d = static_cast<double>(t) - static_cast<double>(reach);
        kernel[t] = std::exp(-0.5 * d * d / (s * s));
        sum2 += kernel[t] * kernel[t];
    }
    for (double& k : kernel)
        k /= std::sqrt(sum2);
    const std::size_t w = params.width;
    const std::size_t h = params.height;
    const std::size_t pw = w + 2 * reach;
    const std::size_t ph = h + 2 * reach;
    const std::uint64_t seed = stream_seed(params.seed, kSharedNoiseStream);
    std::vector<double> rows(ph * w); // white noise blurred along each padded row
    tbb::parallel_for(std::size_t(0), ph,
                      [&](std::size_t row)
                      {
                          Rng rng(stream_seed(seed, row));
                          std::vector<double> white(pw);
                          for (double& v : white)
                              v = rng.normal_polar();
                          for (std::size_t col = 0; col < w; ++col)
                          {
                              double v = 0.0;
                              for (std::size_t t = 0; t < kernel.size(); ++t)
                                  v += kernel[t] * white[col + t];
                              rows[row * w + col] = v;
                          }
                      });
    std::vector<double> field(h * w);
    tbb::parallel_for(std::size_t(0), h,
                      [&](std::size_t row)
                      {
                          for (std::size_t col = 0; col < w; ++col)
                          {
                              double v = 0.0;
                              for (std::size_t t = 0; t < kernel.size(); ++t)
                                  v += kernel[t] * rows[(row + t) * w + col];
                              field[row * w + col] = v;
                          }
                      });
    return field;
}

Frame cast_frame(const DepthFrameParams& params)
{
    Frame f;
    f.width = params.width;
    f.height = params.height;
    f.fx = focal_length(params);
    f.sigma_scale = params.noise * kDepthNoiseAt1m;
    f.step = params.quantization * kDepthStepAt1m;
    const double cx = 0.5 * (params.width - 1.0);
    const double cy = 0.5 * (params.height - 1.0);
    f.ray_x.resize(params.width);
    for (std::uint32_t col = 0; col < params.width; ++col)
        f.ray_x[col] = (col - cx) / f.fx;
    f.ray_y.resize(params.height);
    for (std::uint32_t row = 0; row < params.height; ++row)
        f.ray_y[row] = (row - cy) / f.fx;
    const std::size_t n = std::size_t{params.width} * params.height;
    f.state.assign(n, Pixel::NoReturn);
    f.surface.assign(n, Surface::None);
    f.color.assign(n, Rgb8{});
    f.depth.assign(n, kNaN);
    f.range.assign(n, kNaN);
    const std::uint64_t noise_seed = stream_seed(params.seed, kNoiseStream);
    const std::vector<double> shared = shared_noise(params);
    const double own = shared.empty() ? 1.0 : kDepthWhiteNoiseShare;
    const double common = std::sqrt(1.0 - own * own); // the two parts' variances sum to one
    // Each row draws its noise from its own stream, so rows can be cast in any order.
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, params.height),
                      [&](const tbb::blocked_range<std::uint32_t>& rows)
                      {
                          for (std::uint32_t row = rows.begin(); row != rows.end(); ++row)
                          {
                              Rng rng(stream_seed(noise_seed, row));
                              for (std::uint32_t col = 0; col < params.width; ++col)
                              {
                                  const std::size_t i = std::size_t{row} * params.width + col;
                                  // drawn for every pixel: no stream shift
                                  const double e = own * rng.normal_polar() +
                                                   (shared.empty() ? 0.0 : common * shared[i]);
                                  const Vec3d d = f.ray(col, row);
                                  const Hit hit = cast_ray(d);
                                  if (hit.surface == Surface::None || hit.t > kDepthFrameMaxDepth)
                                      continue;
                                  const Vec3d p = hit.t * d;
                                  const double length = d.norm();
                                  f.surface[i] = hit.surface;
                                  f.color[i] = paint(p, hit.surface);
                                  f.depth[i] = hit.t;
                                  f.range[i] = hit.t * length + f.sigma(hit.t) * e;
                                  if (f.range[i] / length > kMinDepth &&
                                      !(params.shadow && in_shadow(p, hit.surface)))
                                      f.state[i] = Pixel::Valid;
                              }
                          }
                      });
    return f;
}

std::size_t count_valid(const Frame& f)
{
    return static_cast<std::size_t>(std::count(f.state.begin(), f.state.end(), Pixel::Valid));
}

// Random elliptical blobs until the requested fraction of the returns is gone.
void drop_blobs(const DepthFrameParams& params, Frame& f)
{
    const auto target = static_cast<std::size_t>(
        std::llround(params.dropouts * static_cast<double>(count_valid(f))));
    if (target == 0)
        return;
    Rng rng(stream_seed(params.seed, kDropoutStream));
    const double w = f.width;
    const double h = f.height;
    std::size_t dropped = 0;
    // Blobs that land on gaps remove nothing; the cap only guards against an endless loop.
    const std::size_t max_blobs = 200 * target + 1000;
    for (std::size_t blob = 0; blob < max_blobs && dropped < target; ++blob)
    {
        const double cx = rng.uniform(-0.5, w - 0.5);
        const double cy = rng.uniform(-0.5, h - 0.5);
        const double a = rng.uniform(kMinBlobAxis, kMaxBlobAxis);
        const double b = rng.uniform(kMinBlobAxis, kMaxBlobAxis);
        const double angle = rng.uniform(0.0, pi);
        const double c = std::cos(angle);
        const double s = std::sin(angle);
        const double reach = std::max(a, b);
        const auto col0 = static_cast<long>(std::max(0.0, std::ceil(cx - reach)));
        const auto col1 = static_cast<long>(std::min(w - 1.0, std::floor(cx + reach)));
        const auto row0 = static_cast<long>(std::max(0.0, std::ceil(cy - reach)));
        const auto row1 = static_cast<long>(std::min(h - 1.0, std::floor(cy + reach)));
        for (long row = row0; row <= row1 && dropped < target; ++row)
            for (long col = col0; col <= col1 && dropped < target; ++col)
            {
                const double dx = static_cast<double>(col) - cx;
                const double dy = static_cast<double>(row) - cy;
                const double along = (c * dx + s * dy) / a;
                const double across = (-s * dx + c * dy) / b;
                const std::size_t i =
                    static_cast<std::size_t>(row) * f.width + static_cast<std::size_t>(col);
                if (along * along + across * across <= 1.0 && f.state[i] == Pixel::Valid)
                {
                    f.state[i] = Pixel::Dropped;
                    ++dropped;
                }
            }
    }
}

// Pixels [first - kGuard, first + width + kGuard) of one row: stored, not spikes, one surface,
// no depth jump. The place for a spike a despiker can fairly be asked to find.
bool quiet_stretch(const Frame& f, const Mask& spike, std::size_t first, std::size_t width)
{
    const std::size_t lo = first - kGuard;
    const std::size_t hi = first + width + kGuard;
    const Surface surface = f.surface[first];
    for (std::size_t j = lo; j < hi; ++j)
    {
        if (f.state[j] != Pixel::Valid || spike[j] || f.surface[j] != surface)
            return false;
        if (j > lo && std::abs(f.depth[j] - f.depth[j - 1]) > kMaxDepthJump * f.depth[j])
            return false;
    }
    return true;
}

double spike_unit(const Frame& f, double z)
{
    return std::max({f.sigma(z), f.quantum(z), kSpikeFloor});
}

// Every pixel of the block, its range moved by offset, gives a point well off the scene (not
// merely displaced within it, as at grazing incidence) that the sensor could report (within
// its range).
bool stands_out(const Frame& f, std::size_t first, std::size_t width, double offset)
{
    const std::size_t row = first / f.width;
    for (std::size_t j = first; j < first + width; ++j)
    {
        const Vec3d p = f.point(j % f.width, row, f.range[j] + offset);
        if (!(p.z() <= kDepthFrameMaxDepth) ||
            scene_distance(p) < kSpikeStandOff * spike_unit(f, f.depth[j]))
            return false;
    }
    return true;
}

// Returns the range offset of each pixel (0 for all but spikes) and marks the spikes.
std::vector<double> place_spikes(const DepthFrameParams& params, const Frame& f, Mask& spike)
{
    std::vector<double> offsets(f.size(), 0.0);
    const auto target = static_cast<std::size_t>(
        std::llround(params.spike_rate * static_cast<double>(count_valid(f))));
    if (target == 0)
        return offsets;
    Rng rng(stream_seed(params.seed, kSpikeStream));
    // Random draws with rejection: cheap while spikes are sparse; the cap ends the search when
    // the quiet stretches are too few for the requested rate.
    const std::size_t max_attempts = 20 * target + 1000;
    std::size_t placed = 0;
    std::size_t events = 0;
    for (std::size_t attempt = 0; attempt < max_attempts && placed < target; ++attempt)
    {
        const std::size_t width = events % 2 == 0 ? 1 : 2; // alternate single and double spikes
        const std::size_t i = rng.below(f.size());
        const std::size_t col = i % f.width;
        const double magnitude = rng.uniform(10.0, 30.0);
        const bool farther = rng.coin();
        if (col < kGuard || col + width + kGuard > f.width || !quiet_stretch(f, spike, i, width))
            continue;
        double offset = magnitude * spike_unit(f, f.depth[i]) * (farther ? 1.0 : -1.0);
        if (!stands_out(f, i, width, offset))
        {
            offset = -offset;
            if (!stands_out(f, i, width, offset))
                continue;
        }
        for (std::size_t j = i; j < i + width; ++j)
        {
            offsets[j] = offset;
            spike[j] = 1;
        }
        placed += width;
        ++events;
    }
    return offsets;
}

} // namespace

SynthResult synthesize_depth_frame(const DepthFrameParams& params)
{
    validate_params(params);
    Frame f = cast_frame(params);
    drop_blobs(params, f);
    Mask spike(f.size(), 0);
    const std::vector<double> offsets = place_spikes(params, f, spike);

    // Rows are written in parallel, each to its own slice: where it starts is known first.
    std::vector<std::size_t> row_start(std::size_t{params.height} + 1, 0);
    for (std::uint32_t row = 0; row < params.height; ++row)
    {
        const auto first = f.state.begin() + static_cast<std::ptrdiff_t>(row) * params.width;
        row_start[row + 1] =
            row_start[row] +
            static_cast<std::size_t>(std::count(first, first + params.width, Pixel::Valid));
    }
    const std::size_t stored = row_start.back();
    SynthResult result;
    ScanCloud& cloud = result.cloud;
    SynthTruth& truth = result.truth;
    cloud.positions.resize(stored);
    cloud.colors.resize(stored);
    cloud.sample_index.resize(stored);
    truth.spike.resize(stored);
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, params.height),
                      [&](const tbb::blocked_range<std::uint32_t>& rows)
                      {
                          for (std::uint32_t row = rows.begin(); row != rows.end(); ++row)
                          {
                              std::size_t out = row_start[row];
                              for (std::uint32_t col = 0; col < params.width; ++col)
                              {
                                  const std::size_t i = std::size_t{row} * params.width + col;
                                  if (f.state[i] != Pixel::Valid)
                                      continue;
                                  cloud.positions[out] =
                                      f.point(col, row, f.range[i] + offsets[i]).cast<float>();
                                  cloud.colors[out] = f.color[i];
                                  cloud.sample_index[out] = col;
                                  truth.spike[out] = spike[i];
                                  ++out;
                              }
                          }
                      });
    cloud.line_offsets.reserve(std::size_t{params.height} + 1);
    for (std::uint32_t row = 0; row < params.height; ++row)
        if (row_start[row + 1] != row_start[row]) // a row without a return is no line
            cloud.line_offsets.push_back(static_cast<std::uint32_t>(row_start[row + 1]));
    truth.platform.assign(cloud.size(), 0);
    truth.spacing = 1.0 / f.fx;
    return result;
}

double depth_frame_surface_distance(const DepthFrameParams& params, const Vec3d& point)
{
    validate_params(params);
    if (!point.allFinite())
        return kNaN;
    return scene_distance(point);
}

double depth_frame_focal_length(const DepthFrameParams& params)
{
    validate_params(params);
    return focal_length(params);
}

} // namespace colorsurf::synth
