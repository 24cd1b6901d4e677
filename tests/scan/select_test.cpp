// SPDX-License-Identifier: MIT
// Redundant-data deletion (SPEC §2): every expectation is computed independently of select.cpp,
// with Camera::project and an even-odd test in mouse pixels, analytic sphere normals, the
// synthetic scanner's truth, or a brute-force union-find.
#include "colorsurf/core/error.h"
#include "colorsurf/core/spacing.h"
#include "colorsurf/scan/select.h"
#include "colorsurf/synth/synth.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <random>
#include <tbb/task_arena.h>
#include <vector>

namespace colorsurf::scan
{
namespace
{

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using Polygon = std::vector<Vec2d>;

std::size_t count(const Selection& mask)
{
    return static_cast<std::size_t>(
        std::count_if(mask.begin(), mask.end(), [](std::uint8_t f) { return f != 0; }));
}

// A jittered grid on a wavy surface, one scan line per row.
ScanCloud wavy_grid(int nx, int ny, double step, std::uint32_t seed = 1)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.3 * step, 0.3 * step);
    ScanCloud cloud;
    for (int j = 0; j < ny; ++j)
    {
        for (int i = 0; i < nx; ++i)
        {
            const double x = i * step + jitter(rng);
            const double y = j * step + jitter(rng);
            const double z = 0.1 * nx * step * std::sin(x / (nx * step) * 5.0);
            cloud.positions.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                         static_cast<float>(z));
        }
        cloud.end_line();
    }
    return cloud;
}

// Even-odd crossing test, the textbook version, in whatever coordinates it is given.
bool even_odd(const Polygon& poly, const Vec2d& p)
{
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    {
        const Vec2d& a = poly[i];
        const Vec2d& b = poly[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
            in = !in;
    }
    return in;
}

double distance_to_outline(const Polygon& poly, const Vec2d& p)
{
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    {
        const Vec2d ab = poly[i] - poly[j];
        const double t = std::clamp((p - poly[j]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        best = std::min(best, (poly[j] + t * ab - p).norm());
    }
    return best;
}

// Mouse pixel (origin top-left) of a world point, or nothing when it is behind the eye.
std::optional<Vec2d> mouse_pixel(const Camera& camera, const Vec3d& world)
{
    const Vec3d w = camera.project(world);
    if (!std::isfinite(w.z()))
        return std::nullopt;
    return Vec2d(w.x(), camera.viewport[1] + camera.viewport[3] - w.y());
}

// Checks select_in_polygon against the even-odd rule on the projected mouse pixels; returns
// how many points the expectation puts inside.
std::size_t expect_selection_matches_projection(const ScanCloud& cloud, const Camera& camera,
                                                const Polygon& polygon)
{
    const Selection selected = select_in_polygon(cloud, camera, polygon);
    EXPECT_EQ(selected.size(), cloud.size());
    std::size_t inside = 0;
    std::size_t compared = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const auto px = mouse_pixel(camera, cloud.world(i));
        if (!px)
        {
            EXPECT_FALSE(selected[i]) << "point " << i << " is behind the eye";
            continue;
        }
        if (distance_to_outline(polygon, *px) < 1e-6)
            continue; // on the outline: rounding decides, and either answer is right
        ++compared;
        const bool expected = even_odd(polygon, *px);
        inside += expected;
        EXPECT_EQ(selected[i] != 0, expected) << "point " << i << " at pixel " << px->transpose();
    }
    EXPECT_GT(compared, cloud.size() * 9 / 10);
    return inside;
}

Camera oblique_camera(const ScanCloud& cloud, int width = 640, int height = 480)
{
    return fit_camera(bounding_box(cloud), width, height, 45.0, Vec3d(0.3, -0.4, -1.0));
}

// An orthographic camera on the unit square: NDC = world x, y, so pixel positions are obvious.
Camera ortho_camera(int width, int height)
{
    Camera camera;
    camera.viewport = {0, 0, width, height};
    return camera;
}

Polygon regular_polygon(const Vec2d& centre, double radius, int n, double phase, bool clockwise)
{
    Polygon poly;
    for (int k = 0; k < n; ++k)
    {
        const double a = phase + (clockwise ? -1.0 : 1.0) * 2.0 * std::numbers::pi * k / n;
        poly.emplace_back(centre + radius * Vec2d(std::cos(a), std::sin(a)));
    }
    return poly;
}

Polygon star(const Vec2d& centre, double outer, double inner, int spikes)
{
    Polygon poly;
    for (int k = 0; k < 2 * spikes; ++k)
    {
        const double a = std::numbers::pi * k / spikes + 0.1;
        const double r = k % 2 ? inner : outer;
        poly.emplace_back(centre + r * Vec2d(std::cos(a), std::sin(a)));
    }
    return poly;
}

// ------------------------------------------------------------------------------------------
// Point in polygon (thesis 3.1)

TEST(IsConvex, TrueForConvexPolygonsOfEitherOrientation)
{
    const Polygon square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    EXPECT_TRUE(is_convex(square));
    EXPECT_TRUE(is_convex(Polygon(square.rbegin(), square.rend())));
    EXPECT_TRUE(is_convex(regular_polygon({3, 4}, 2, 7, 0.3, false)));
    EXPECT_TRUE(is_convex(regular_polygon({3, 4}, 2, 7, 0.3, true)));
    EXPECT_TRUE(is_convex(Polygon{{0, 0}, {1, 0}, {2, 0}, {2, 2}})) << "collinear vertex";
    EXPECT_TRUE(is_convex(Polygon{{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 0}}))
        << "repeated vertices, closing vertex repeated";
}

TEST(IsConvex, FalseForConcaveStarAndDegeneratePolygons)
{
    EXPECT_FALSE(is_convex(Polygon{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}})) << "L";
    EXPECT_FALSE(is_convex(star({0, 0}, 2, 1, 5)));
    // A pentagram turns the same way at every vertex, yet it is not convex.
    Polygon pentagram;
    for (int k = 0; k < 5; ++k)
        pentagram.emplace_back(std::cos(4 * std::numbers::pi * k / 5),
                               std::sin(4 * std::numbers::pi * k / 5));
    EXPECT_FALSE(is_convex(pentagram));
    EXPECT_FALSE(is_convex(Polygon{{0, 0}, {1, 1}}));
    EXPECT_FALSE(is_convex(Polygon{{0, 0}, {1, 1}, {2, 2}})) << "no area";
    EXPECT_FALSE(is_convex(Polygon{{0, 0}, {2, 0}, {1, 0}, {1, 1}})) << "doubles back";
}

TEST(InsideConvex, CrossProductSignsDecideAndEdgesCountAsInside)
{
    for (const bool clockwise : {false, true})
    {
        Polygon square{{0, 0}, {4, 0}, {4, 4}, {0, 4}};
        if (clockwise)
            std::reverse(square.begin(), square.end());
        EXPECT_TRUE(inside_convex(square, {1, 3}));
        EXPECT_TRUE(inside_convex(square, {4, 2})) << "on an edge";
        EXPECT_TRUE(inside_convex(square, {0, 0})) << "on a vertex";
        EXPECT_FALSE(inside_convex(square, {5, 2}));
        EXPECT_FALSE(inside_convex(square, {-1, -1}));
        EXPECT_FALSE(inside_convex(square, {std::nan(""), 1}));
    }
}

TEST(InsidePolygon, WindingRuleHandlesConcaveAndSelfIntersectingPolygons)
{
    const Polygon ell{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    EXPECT_TRUE(inside_polygon(ell, {0.5, 1.5}));
    EXPECT_TRUE(inside_polygon(ell, {1.5, 0.5}));
    EXPECT_FALSE(inside_polygon(ell, {1.5, 1.5})) << "the notch";
    EXPECT_TRUE(inside_polygon(ell, {1.5, 1.0})) << "on an edge";
    EXPECT_TRUE(inside_polygon(ell, {1.0, 1.0})) << "on the reflex vertex";
    EXPECT_FALSE(inside_polygon(ell, {3, 0.5}));
    // Non-zero rule: the pentagram's centre is wound twice, so it is inside (even-odd: outside).
    Polygon pentagram;
    for (int k = 0; k < 5; ++k)
        pentagram.emplace_back(std::cos(4 * std::numbers::pi * k / 5),
                               std::sin(4 * std::numbers::pi * k / 5));
    EXPECT_TRUE(inside_polygon(pentagram, {0, 0}));
    EXPECT_FALSE(inside_polygon(pentagram, {0.9, 0.9}));
}

TEST(InsidePolygon, AgreesWithConvexTestOnRandomConvexPolygons)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::size_t inside = 0;
    std::size_t total = 0;
    for (int trial = 0; trial < 300; ++trial)
    {
        // Points on a circle in angular order are convex; a random affine map keeps them so.
        const int n = 3 + static_cast<int>(u(rng) * 12);
        std::vector<double> angles(static_cast<std::size_t>(n));
        for (auto& a : angles)
            a = 2.0 * std::numbers::pi * u(rng);
        std::sort(angles.begin(), angles.end());
        Eigen::Matrix2d affine;
        affine << 10 * u(rng) + 0.1, 10 * u(rng) - 5, 10 * u(rng) - 5, 10 * u(rng) + 0.1;
        const Vec2d shift(100 * u(rng), 100 * u(rng));
        Polygon poly;
        for (double a : angles)
            poly.emplace_back(affine * Vec2d(std::cos(a), std::sin(a)) + shift);
        if (u(rng) < 0.5)
            std::reverse(poly.begin(), poly.end());
        if (!is_convex(poly))
            continue; // a near-degenerate draw (two angles almost equal); rare
        ++total;
        const Vec2d lo = poly[0] - Vec2d(15, 15);
        for (int k = 0; k < 200; ++k)
        {
            const Vec2d p =
                lo + 30 * Vec2d(u(rng), u(rng)) + (affine * Vec2d(u(rng) - 0.5, u(rng) - 0.5));
            const bool convex = inside_convex(poly, p);
            inside += convex;
            ASSERT_EQ(convex, inside_polygon(poly, p))
                << "trial " << trial << ", point " << p.transpose();
        }
    }
    EXPECT_GT(total, 250u);
    EXPECT_GT(inside, total * 200 / 20); // the points really probe both sides
}

// ------------------------------------------------------------------------------------------
// Selection through the view

TEST(SelectInPolygon, SelectsPointsProjectingInsideAConvexPolygon)
{
    const ScanCloud cloud = wavy_grid(90, 70, 1.0);
    const Camera camera = oblique_camera(cloud);
    const Polygon hexagon = regular_polygon({300, 250}, 150, 6, 0.2, false);
    ASSERT_TRUE(is_convex(hexagon));
    const std::size_t inside = expect_selection_matches_projection(cloud, camera, hexagon);
    EXPECT_GT(inside, cloud.size() / 10);
    EXPECT_LT(inside, cloud.size() * 9 / 10);
}

TEST(SelectInPolygon, SelectsPointsProjectingInsideConcavePolygons)
{
    const ScanCloud cloud = wavy_grid(90, 70, 1.0);
    const Camera camera = oblique_camera(cloud);
    const Polygon ell{{150, 100}, {450, 100}, {450, 200}, {250, 200}, {250, 400}, {150, 400}};
    const Polygon spiky = star({320, 240}, 220, 80, 7);
    for (const Polygon& poly : {ell, spiky})
    {
        ASSERT_FALSE(is_convex(poly));
        const std::size_t inside = expect_selection_matches_projection(cloud, camera, poly);
        EXPECT_GT(inside, cloud.size() / 10);
        EXPECT_LT(inside, cloud.size() * 9 / 10);
    }
}

TEST(SelectInPolygon, SelectsPointsProjectingInsideAManyVertexLasso)
{
    // A wobbly freehand loop of 400 vertices, as a mouse drag draws it (star-shaped about its
    // centre, so it does not cross itself and even-odd equals non-zero).
    const ScanCloud cloud = wavy_grid(120, 90, 1.0);
    const Camera camera = oblique_camera(cloud);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> wobble(-8.0, 8.0);
    Polygon lasso;
    for (int k = 0; k < 400; ++k)
    {
        const double a = 2.0 * std::numbers::pi * k / 400;
        const double r = 150.0 + 60.0 * std::sin(5 * a) + wobble(rng);
        lasso.emplace_back(Vec2d(320, 240) + r * Vec2d(std::cos(a), std::sin(a)));
    }
    ASSERT_FALSE(is_convex(lasso));
    const std::size_t inside = expect_selection_matches_projection(cloud, camera, lasso);
    EXPECT_GT(inside, cloud.size() / 10);
    EXPECT_LT(inside, cloud.size() * 9 / 10);
}

TEST(SelectInPolygon, HonoursTheCloudOrigin)
{
    ScanCloud cloud = wavy_grid(60, 50, 0.01);
    const Camera camera = [&]
    {
        ScanCloud shifted = cloud;
        shifted.origin = Vec3d(512'345.0, 5'432'100.0, 250.0); // survey coordinates
        return oblique_camera(shifted);
    }();
    cloud.origin = Vec3d(512'345.0, 5'432'100.0, 250.0);
    const std::size_t inside =
        expect_selection_matches_projection(cloud, camera, star({320, 240}, 200, 90, 5));
    EXPECT_GT(inside, cloud.size() / 10);
}

TEST(SelectInPolygon, MousePixelsHaveTheirOriginAtTheTop)
{
    // Orthographic unit-square camera: world y = +0.5 lands at window y = 75 of 100, which is
    // mouse y = 25, the top half of the window.
    ScanCloud cloud;
    cloud.positions = {
        {-0.5f, 0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}};
    cloud.end_line();
    const Camera camera = ortho_camera(200, 100);
    const Polygon top_half{{0, 0}, {200, 0}, {200, 50}, {0, 50}};
    EXPECT_THAT(select_in_polygon(cloud, camera, top_half), ::testing::ElementsAre(1, 1, 0, 0));
    const Polygon bottom_left{{0, 50}, {100, 50}, {100, 100}, {0, 100}};
    EXPECT_THAT(select_in_polygon(cloud, camera, bottom_left), ::testing::ElementsAre(0, 0, 1, 0));
}

TEST(SelectInPolygon, NeverSelectsPointsBehindTheEye)
{
    ScanCloud cloud;
    // In front of the eye at the origin looking down -z, and the same points mirrored behind
    // it, whose naive x/w, y/w would land inside the polygon too.
    for (float z : {-5.0f, 5.0f})
        for (float x : {-0.5f, 0.0f, 0.5f})
            cloud.positions.emplace_back(x, 0.25f, z);
    cloud.end_line();
    Camera camera;
    camera.projection = perspective(60.0, 1.0, 0.1, 100.0);
    camera.viewport = {0, 0, 100, 100};
    const Polygon whole{{-10, -10}, {110, -10}, {110, 110}, {-10, 110}};
    for (const bool visible_only : {false, true})
        EXPECT_THAT(select_in_polygon(cloud, camera, whole, {.visible_only = visible_only}),
                    ::testing::ElementsAre(1, 1, 1, 0, 0, 0));
}

// ------------------------------------------------------------------------------------------
// Visible only (depth test, thesis 5.2.3)

struct SphereView
{
    synth::SynthParams params;
    ScanCloud cloud;
    Camera camera;
    Vec3d eye;
    Vec3d centre;
    double radius = 0.0;

    // Cosine between the outward normal and the direction to the eye: > 0 faces the eye.
    double facing(std::size_t i) const
    {
        const Vec3d p = cloud.world(i);
        return (p - centre).normalized().dot((eye - p).normalized());
    }
};

SphereView sphere_view()
{
    SphereView v;
    v.params.object = synth::SynthObject::Sphere;
    v.params.mode = ScanMode::Rotating;
    v.params.lines = 360;
    v.params.points_per_line = 200;
    v.cloud = synth::synthesize(v.params).cloud;
    v.radius = 0.5 * v.params.size;
    v.centre = Vec3d(0, 0, v.radius);
    v.camera =
        fit_camera(bounding_box(v.cloud), 300, 300, 45.0, Vec3d(0.2, 1.0, -0.3), Vec3d(0, 0, 1));
    v.eye = v.camera.view.inverse().col(3).head<3>();
    return v;
}

TEST(SelectInPolygonVisibleOnly, SelectsTheFrontHemisphereOfASphere)
{
    const SphereView v = sphere_view();
    const Polygon whole{{0, 0}, {300, 0}, {300, 300}, {0, 300}};

    const Selection all = select_in_polygon(v.cloud, v.camera, whole);
    EXPECT_EQ(count(all), v.cloud.size()) << "without visible_only the back is selected too";

    // Every point facing the eye is selected up to about 3 degrees from the silhouette, and
    // none of the hidden side (Issue: a ring of 17 degrees along the silhouette stayed).
    const Selection visible = select_in_polygon(v.cloud, v.camera, whole, {.visible_only = true});
    for (std::size_t i = 0; i < v.cloud.size(); ++i)
    {
        const double f = v.facing(i);
        if (f < -0.05)
        {
            EXPECT_FALSE(visible[i]) << "back point " << i << ", facing " << f;
        }
        if (f > 0.05)
        {
            EXPECT_TRUE(visible[i]) << "front point " << i << ", facing " << f;
        }
    }
}

TEST(SelectInPolygonVisibleOnly, ALargerToleranceReachesTheSilhouette)
{
    const SphereView v = sphere_view();
    const Polygon whole{{0, 0}, {300, 0}, {300, 300}, {0, 300}};
    const Selection visible = select_in_polygon(
        v.cloud, v.camera, whole, {.visible_only = true, .depth_tolerance = 0.1 * v.radius});
    for (std::size_t i = 0; i < v.cloud.size(); ++i)
    {
        const double f = v.facing(i);
        if (f < -0.2)
        {
            EXPECT_FALSE(visible[i]) << "back point " << i << ", facing " << f;
        }
        if (f > 0.25)
        {
            EXPECT_TRUE(visible[i]) << "front point " << i << ", facing " << f;
        }
    }
}

TEST(SelectInPolygonVisibleOnly, AnOrthographicOccluderHidesWhatLiesBehindIt)
{
    // Identity matrices are glOrtho's unit cube, looking down -z: the plane z = +0.5 (eye depth
    // -0.5, a negative depth) covers the left half of the plane z = -0.5.
    ScanCloud cloud;
    for (const float z : {0.5f, -0.5f})
    {
        for (int j = 0; j <= 90; ++j)
        {
            for (int i = 0; i <= 90; ++i)
            {
                const float x = -0.9f + 0.02f * static_cast<float>(i);
                if (z > 0.0f && x > 0.0f)
                    break;
                cloud.positions.emplace_back(x, -0.9f + 0.02f * static_cast<float>(j), z);
            }
            cloud.end_line();
        }
    }
    const Camera camera = ortho_camera(100, 100);
    const Polygon whole{{0, 0}, {100, 0}, {100, 100}, {0, 100}};
    const Selection visible = select_in_polygon(cloud, camera, whole, {.visible_only = true});
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3f& p = cloud.positions[i];
        if (p.z() > 0.0f || p.x() > 0.05f)
        {
            EXPECT_TRUE(visible[i]) << "point " << i << " at " << p.transpose();
        }
        else if (p.x() < -0.05f)
        {
            EXPECT_FALSE(visible[i]) << "point " << i << " at " << p.transpose();
        }
    }
}

TEST(SelectInPolygonVisibleOnly, IsTheSameForAnyThreadCount)
{
    const SphereView v = sphere_view();
    const Polygon lasso = star({150, 150}, 140, 60, 6);
    for (const int point_size : {1, 2, 3, 5})
    {
        const PolygonSelectParams params{.visible_only = true, .point_size = point_size};
        const Selection parallel = select_in_polygon(v.cloud, v.camera, lasso, params);
        tbb::task_arena one(1);
        Selection serial;
        one.execute([&] { serial = select_in_polygon(v.cloud, v.camera, lasso, params); });
        EXPECT_EQ(parallel, serial) << "point_size " << point_size;
        EXPECT_GT(count(serial), 0u);
    }
}

TEST(SelectInPolygonVisibleOnly, OnlyPointsInsideThePolygonAreSelected)
{
    const SphereView v = sphere_view();
    const Polygon lasso = star({150, 150}, 140, 60, 6);
    const Selection inside = select_in_polygon(v.cloud, v.camera, lasso);
    const Selection visible = select_in_polygon(v.cloud, v.camera, lasso, {.visible_only = true});
    std::size_t front_inside = 0;
    for (std::size_t i = 0; i < v.cloud.size(); ++i)
    {
        if (visible[i])
        {
            EXPECT_TRUE(inside[i]) << "point " << i;
        }
        front_inside += inside[i] && v.facing(i) > 0.5;
    }
    EXPECT_GE(count(visible), front_inside);
    EXPECT_LT(count(visible), count(inside));
}

// A sphere of `radius` at the origin sampled on rings of latitude `spacing` apart, each ring's
// points `spacing` apart from a random phase: one scan line per ring, no holes, no crowding at
// the poles.
ScanCloud ring_sphere(double radius, double spacing, std::uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
    ScanCloud cloud;
    const int rings =
        std::max(2, static_cast<int>(std::lround(std::numbers::pi * radius / spacing)));
    for (int k = 0; k <= rings; ++k)
    {
        const double polar = std::numbers::pi * k / rings;
        const double ring = radius * std::sin(polar);
        const int n =
            std::max(1, static_cast<int>(std::lround(2.0 * std::numbers::pi * ring / spacing)));
        const double start = phase(rng);
        for (int j = 0; j < n; ++j)
        {
            const double a = start + 2.0 * std::numbers::pi * j / n;
            cloud.positions.emplace_back(static_cast<float>(ring * std::cos(a)),
                                         static_cast<float>(ring * std::sin(a)),
                                         static_cast<float>(radius * std::cos(polar)));
        }
        cloud.end_line();
    }
    return cloud;
}

// glOrtho with a symmetric box.
Mat4d orthographic(double half_width, double half_height, double z_near, double z_far)
{
    Mat4d m = Mat4d::Identity();
    m(0, 0) = 1.0 / half_width;
    m(1, 1) = 1.0 / half_height;
    m(2, 2) = -2.0 / (z_far - z_near);
    m(2, 3) = -(z_far + z_near) / (z_far - z_near);
    return m;
}

// A camera at `eye` looking at the origin, perspective (fov_y degrees) or orthographic
// (`half_height` of the view at the origin), with a width x width viewport.
struct View
{
    Camera camera;
    Vec3d eye = Vec3d::Zero();
    bool perspective = true;

    /// Unit direction from world point p towards the eye.
    Vec3d to_eye(const Vec3d& p) const
    {
        return perspective ? Vec3d((eye - p).normalized()) : Vec3d(eye.normalized());
    }
    /// Mouse-pixel polygon of the whole viewport.
    Polygon whole() const
    {
        const double w = camera.viewport[2];
        const double h = camera.viewport[3];
        return {{0, 0}, {w, 0}, {w, h}, {0, h}};
    }
};

View make_view(const Vec3d& eye, bool perspective, double fov_y_or_half_height, double z_near,
               double z_far, int width)
{
    View v;
    v.eye = eye;
    v.perspective = perspective;
    const Vec3d forward = -eye.normalized();
    const Vec3d up = std::abs(forward.z()) > 0.9 ? Vec3d(0, 1, 0) : Vec3d(0, 0, 1);
    v.camera.view = look_at(eye, Vec3d::Zero(), up);
    v.camera.projection =
        perspective ? colorsurf::perspective(fov_y_or_half_height, 1.0, z_near, z_far)
                    : orthographic(fov_y_or_half_height, fov_y_or_half_height, z_near, z_far);
    v.camera.viewport = {0, 0, width, width};
    return v;
}

// A view of a sphere of `radius` at the origin from 6 radii along -direction, whose silhouette
// is radius_px pixels in radius on screen.
View view_of_sphere(const Vec3d& direction, bool perspective, double radius, double radius_px,
                    int width)
{
    const double distance = 6.0 * radius;
    const Vec3d eye = -distance * direction.normalized();
    // Perspective: the silhouette's half angle is asin(r / d), on screen tan of it times the
    // projection's cot(fov / 2) times half the viewport.
    const double tan_half = std::tan(std::asin(radius / distance));
    const double fov =
        2.0 * std::atan(tan_half * 0.5 * width / radius_px) * 180.0 / std::numbers::pi;
    return make_view(eye, perspective, perspective ? fov : radius * 0.5 * width / radius_px,
                     distance - 2.0 * radius, distance + 2.0 * radius, width);
}

// The user's rule (the issue: a visible-only delete left a ring within 17 degrees of a sphere's
// silhouette): every point that faces the eye and that nothing else covers is selected, and none
// of the hidden side. Facing is the cosine between the outward normal and the direction to the
// eye; 0.05 is 3 degrees from the silhouette, on this sphere of 120 pixels a seventh of a pixel
// in from its outline. Points finer than a pixel (0.5 pixel apart at the sphere's centre, at most
// 0.6 on its front in perspective: no pixel of the front without a point) and coarser (1.5, with
// squares of 3 and 5 pixels that close the gaps: points of 1 pixel leave holes there, and the
// back shows through them as on screen), seen straight down the axis and obliquely, in
// perspective and orthographic views.
TEST(SelectInPolygonVisibleOnly, SelectsAllOfASpheresFrontUpToNearItsSilhouetteAndNoneOfItsBack)
{
    constexpr double kRadius = 10.0;
    constexpr double kRadiusPx = 120.0;
    constexpr int kWidth = 320;
    for (const double spacing_px : {0.5, 1.5})
    {
        const ScanCloud cloud = ring_sphere(kRadius, spacing_px * kRadius / kRadiusPx, 7);
        for (const Vec3d& direction : {Vec3d(0, 0, -1), Vec3d(0.3, 1.0, -0.4)})
            for (const bool perspective : {true, false})
                for (const int point_size : {1, 3, 5})
                {
                    if (spacing_px > 1.0 && point_size == 1)
                        continue;
                    SCOPED_TRACE(::testing::Message()
                                 << "spacing " << spacing_px << " px, direction "
                                 << direction.transpose() << ", "
                                 << (perspective ? "perspective" : "orthographic")
                                 << ", point_size " << point_size);
                    const View view =
                        view_of_sphere(direction, perspective, kRadius, kRadiusPx, kWidth);
                    const Selection visible =
                        select_in_polygon(cloud, view.camera, view.whole(),
                                          {.visible_only = true, .point_size = point_size});
                    double front_missed = 0.0; // the largest facing of an unselected front point
                    double back_taken = 0.0;   // the largest -facing of a selected back point
                    for (std::size_t i = 0; i < cloud.size(); ++i)
                    {
                        const Vec3d p = cloud.world(i);
                        const double f = p.normalized().dot(view.to_eye(p));
                        if (f > 0.0 && !visible[i])
                            front_missed = std::max(front_missed, f);
                        if (f < 0.0 && visible[i])
                            back_taken = std::max(back_taken, -f);
                    }
                    EXPECT_LE(front_missed, 0.05);
                    // Squares of one pixel: only the nearest point of a pixel the silhouette
                    // crosses judges the others there, so the back reaches a little further in
                    // (0.08: within a quarter pixel of the outline).
                    EXPECT_LE(back_taken, point_size == 1 ? 0.08 : 0.05);
                }
    }
}

// Two planes facing the eye, the front one (label 1) over x < 0 only, `gap` above the back one;
// both reach beyond the view, points `spacing` apart with a jitter.
ScanCloud two_planes(double half, double spacing, double gap, std::vector<int>& label)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> jitter(-0.3 * spacing, 0.3 * spacing);
    ScanCloud cloud;
    for (const int front : {0, 1})
        for (double y = -half; y <= half; y += spacing)
        {
            for (double x = -half; x <= (front ? 0.0 : half); x += spacing)
            {
                const double jx = std::min(x + jitter(rng), front ? 0.0 : half);
                cloud.positions.emplace_back(static_cast<float>(jx),
                                             static_cast<float>(y + jitter(rng)),
                                             static_cast<float>(front ? gap : 0.0));
                label.push_back(front);
            }
            cloud.end_line();
        }
    return cloud;
}

// A genuine occluder hides what lies behind it, down to a gap of 3 point spacings: a flat
// surface tolerates no slope. Beside its edge, within the reach of its squares, the back plane
// is covered on screen too; beyond that it is visible again.
TEST(SelectInPolygonVisibleOnly, APlaneHidesAnotherBehindItDownToAThinGap)
{
    constexpr int kWidth = 200;
    constexpr double kPixel = 0.01; // world units per pixel at z = 0
    const double half_view = 0.5 * kWidth * kPixel;
    for (const double spacing_px : {0.6, 1.5})
        for (const double gap : {3.0, 10.0})
            for (const bool perspective : {true, false})
                for (const int point_size : {1, 3, 5})
                {
                    if (spacing_px > 1.0 && point_size == 1)
                        continue;
                    SCOPED_TRACE(::testing::Message()
                                 << "spacing " << spacing_px << " px, gap " << gap << " spacings, "
                                 << (perspective ? "perspective" : "orthographic")
                                 << ", point_size " << point_size);
                    std::vector<int> label;
                    const double spacing = spacing_px * kPixel;
                    const ScanCloud cloud =
                        two_planes(1.3 * half_view, spacing, gap * spacing, label);
                    const double distance = half_view / std::tan(22.5 * std::numbers::pi / 180.0);
                    const View view = make_view(Vec3d(0, 0, distance), perspective,
                                                perspective ? 45.0 : half_view, 0.5 * distance,
                                                2.0 * distance, kWidth);
                    const Selection visible =
                        select_in_polygon(cloud, view.camera, view.whole(),
                                          {.visible_only = true, .point_size = point_size});
                    // The occluder's edge x = 0 is the viewport's middle column in both views.
                    const double reach = point_size / 2 + 2.0;
                    std::size_t front_missed = 0;
                    std::size_t hidden_taken = 0;
                    std::size_t open_missed = 0;
                    for (std::size_t i = 0; i < cloud.size(); ++i)
                    {
                        const Vec3d w = view.camera.project(cloud.world(i));
                        if (!(w.x() >= 0 && w.x() < kWidth && w.y() >= 0 && w.y() < kWidth))
                            continue;
                        const double from_edge = w.x() - 0.5 * kWidth;
                        if (label[i] == 1)
                            front_missed += !visible[i];
                        else if (from_edge < -reach)
                            hidden_taken += visible[i] != 0;
                        else if (from_edge > reach)
                            open_missed += !visible[i];
                    }
                    EXPECT_EQ(front_missed, 0u) << "points of the occluder not selected";
                    EXPECT_EQ(hidden_taken, 0u) << "points behind the occluder selected";
                    EXPECT_EQ(open_missed, 0u) << "points beside the occluder not selected";
                }
}

// A plane through the origin whose normal lies 80 degrees off the view (tilted about x, rising
// towards the eye with y), points `spacing` apart (in the plane) over u in +-half_u, v in
// [v_lo, v_hi].
ScanCloud tilted_plane(double degrees, double spacing, double half_u, double v_lo, double v_hi)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> jitter(-0.3 * spacing, 0.3 * spacing);
    const double c = std::cos(degrees * std::numbers::pi / 180.0);
    const double s = std::sin(degrees * std::numbers::pi / 180.0);
    ScanCloud cloud;
    for (double v = v_lo; v <= v_hi; v += spacing)
    {
        for (double u = -half_u; u <= half_u; u += spacing)
        {
            const double vv = std::clamp(v + jitter(rng), v_lo, v_hi);
            cloud.positions.emplace_back(static_cast<float>(u + jitter(rng)),
                                         static_cast<float>(vv * c), static_cast<float>(vv * s));
        }
        cloud.end_line();
    }
    return cloud;
}

std::size_t missed_in_view(const ScanCloud& cloud, const View& view, const Selection& visible)
{
    std::size_t missed = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d w = view.camera.project(cloud.world(i));
        const auto& vp = view.camera.viewport;
        missed += w.x() >= 0 && w.x() < vp[2] && w.y() >= 0 && w.y() < vp[3] && w.z() >= 0 &&
                  w.z() <= 1 && !visible[i];
    }
    return missed;
}

// Seen at a grazing 80 degrees a plane is steep on screen (5.7 pixel widths of depth per pixel),
// and its own squares stood in front of its points; now all of it is visible, at any density
// and point size. The plane reaches past the view on its near side (beyond the top edge).
TEST(SelectInPolygonVisibleOnly, APlaneSeenAtAGrazing80DegreesIsVisibleAllOver)
{
    constexpr int kWidth = 120;
    constexpr double kPixel = 0.01;
    const double half_view = 0.5 * kWidth * kPixel;
    const double cos80 = std::cos(80.0 * std::numbers::pi / 180.0);
    for (const double spacing_px : {0.6, 1.5})
        for (const bool perspective : {true, false})
            for (const int point_size : {1, 3, 5})
            {
                if (spacing_px > 1.0 && point_size == 1)
                    continue;
                SCOPED_TRACE(::testing::Message() << "spacing " << spacing_px << " px, "
                                                  << (perspective ? "perspective" : "orthographic")
                                                  << ", point_size " << point_size);
                // Perspective, eye at 2.4 half views: the plane leaves the view's top edge 0.7
                // eye distances up its slope, recedes downwards to its far edge, and stops short
                // of the eye. Orthographic, eye at 10: v spans the view's height / cos 80 and more.
                const double distance =
                    perspective ? half_view / std::tan(22.5 * std::numbers::pi / 180.0) : 10.0;
                const double v_hi = perspective ? 0.9 * distance : 1.2 * half_view / cos80;
                const ScanCloud cloud =
                    tilted_plane(80.0, spacing_px * kPixel, 1.2 * half_view, -v_hi, v_hi);
                const View view =
                    make_view(Vec3d(0, 0, distance), perspective, perspective ? 45.0 : half_view,
                              0.05 * distance, 4.0 * distance, kWidth);
                const Selection visible =
                    select_in_polygon(cloud, view.camera, view.whole(),
                                      {.visible_only = true, .point_size = point_size});
                EXPECT_GT(count(visible), cloud.size() / 4);
                EXPECT_EQ(missed_in_view(cloud, view, visible), 0u);
            }
}

// The same plane ending inside the view on its near side: the nearest squares have no nearer
// neighbour to tell their slope, and take it from the rise behind them, since nothing lies
// beyond them. Points finer than a pixel: all visible; coarser: all but a few within the reach
// of the squares of the edge.
TEST(SelectInPolygonVisibleOnly, AGrazingPlanesNearEdgeDoesNotHideItsNextRows)
{
    constexpr int kWidth = 120;
    constexpr double kPixel = 0.01;
    const double half_view = 0.5 * kWidth * kPixel;
    const double cos80 = std::cos(80.0 * std::numbers::pi / 180.0);
    for (const double spacing_px : {0.6, 1.5})
        for (const int point_size : {1, 3, 5})
        {
            if (spacing_px > 1.0 && point_size == 1)
                continue;
            SCOPED_TRACE(::testing::Message()
                         << "spacing " << spacing_px << " px, point_size " << point_size);
            // Its near edge 20 pixels below the view's top edge.
            const double v_hi = (half_view - 20 * kPixel) / cos80;
            const double sin80 = std::sin(80.0 * std::numbers::pi / 180.0);
            const ScanCloud cloud =
                tilted_plane(80.0, spacing_px * kPixel, 1.3 * half_view, -2.0 * v_hi, v_hi);
            const View view = make_view(Vec3d(0, 0, 10.0), false, half_view, 1.0, 30.0, kWidth);
            const Selection visible = select_in_polygon(
                cloud, view.camera, view.whole(), {.visible_only = true, .point_size = point_size});
            const double edge_y = view.camera.project(Vec3d(0, v_hi * cos80, v_hi * sin80)).y();
            std::size_t missed = 0;
            std::size_t missed_by_edge = 0;
            for (std::size_t i = 0; i < cloud.size(); ++i)
            {
                const Vec3d w = view.camera.project(cloud.world(i));
                if (!(w.x() >= 0 && w.x() < kWidth && w.y() >= 0 && w.y() < kWidth) || visible[i])
                    continue;
                ++missed;
                missed_by_edge += edge_y - w.y() < point_size / 2 + 2.0;
            }
            if (spacing_px < 1.0)
            {
                EXPECT_EQ(missed, 0u);
            }
            else
            {
                EXPECT_EQ(missed, missed_by_edge) << "only next to the edge";
                EXPECT_LT(missed, cloud.size() / 1000);
            }
        }
}

// An explicit tolerance is taken as is, without the squares' slope: the grazing plane's own
// squares hide most of it again.
TEST(SelectInPolygonVisibleOnly, AnExplicitToleranceIsTakenAsIs)
{
    constexpr int kWidth = 120;
    constexpr double kPixel = 0.01;
    const double half_view = 0.5 * kWidth * kPixel;
    const double v_hi = 1.2 * half_view / std::cos(80.0 * std::numbers::pi / 180.0);
    const ScanCloud cloud = tilted_plane(80.0, 0.6 * kPixel, 1.3 * half_view, -v_hi, v_hi);
    const View view = make_view(Vec3d(0, 0, 10.0), false, half_view, 1.0, 40.0, kWidth);
    const Selection derived =
        select_in_polygon(cloud, view.camera, view.whole(), {.visible_only = true});
    EXPECT_EQ(missed_in_view(cloud, view, derived), 0u);
    // A tenth of a pixel width: the depth across a pixel of this plane is 5.7 of them.
    const Selection tight = select_in_polygon(
        cloud, view.camera, view.whole(), {.visible_only = true, .depth_tolerance = 0.1 * kPixel});
    EXPECT_GT(missed_in_view(cloud, view, tight), cloud.size() / 4);
}

// ------------------------------------------------------------------------------------------
// Line-selected deletion (thesis 6.2, Fig 6.6b)

ScanCloud lines_of(const std::vector<std::uint32_t>& sizes, double step = 1.0)
{
    ScanCloud cloud;
    for (std::size_t k = 0; k < sizes.size(); ++k)
    {
        for (std::uint32_t j = 0; j < sizes[k]; ++j)
            cloud.positions.emplace_back(static_cast<float>(j * step), static_cast<float>(k), 0.0f);
        cloud.end_line();
    }
    return cloud;
}

std::vector<std::uint32_t> line_of_each_point(const ScanCloud& cloud)
{
    std::vector<std::uint32_t> line(cloud.size());
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        std::fill(line.begin() + static_cast<std::ptrdiff_t>(begin),
                  line.begin() + static_cast<std::ptrdiff_t>(end), static_cast<std::uint32_t>(k));
    }
    return line;
}

TEST(SelectLines, SelectsEveryPointOfTheListedLinesAndNothingElse)
{
    const ScanCloud cloud = lines_of({4, 7, 3, 9, 5});
    const std::vector<std::uint32_t> wanted{3, 1, 3};
    const Selection selected = select_lines(cloud, wanted);
    const auto line = line_of_each_point(cloud);
    for (std::size_t i = 0; i < cloud.size(); ++i)
        EXPECT_EQ(selected[i] != 0, line[i] == 1 || line[i] == 3) << "point " << i;
    EXPECT_EQ(count(select_lines(cloud, {})), 0u);
}

TEST(SelectLines, OutOfRangeIndexIsAnErrorNamingIndexAndLineCount)
{
    const ScanCloud cloud = lines_of({4, 7, 3, 9, 5});
    const std::vector<std::uint32_t> wanted{1, 5};
    EXPECT_THAT(
        [&] { (void)select_lines(cloud, wanted); },
        ThrowsMessage<InvalidInput>(AllOf(HasSubstr("line index 5"), HasSubstr("5 lines"))));
}

TEST(SelectBrokenLines, SelectsTheSynthesizedStrayLinesAndNoRegularLine)
{
    for (const ScanMode mode : {ScanMode::Rotating, ScanMode::Translating})
    {
        synth::SynthParams params;
        params.object = synth::SynthObject::Vase;
        params.mode = mode;
        params.lines = 60;
        params.points_per_line = 120;
        params.broken_lines = 6;
        const synth::SynthResult scan = synth::synthesize(params);
        ASSERT_EQ(scan.truth.broken_lines.size(), 6u);
        const Selection selected = select_broken_lines(scan.cloud, {.min_points = 6});
        std::vector<bool> stray(scan.cloud.line_count(), false);
        for (auto k : scan.truth.broken_lines)
            stray[k] = true;
        for (std::size_t k = 0; k < scan.cloud.line_count(); ++k)
        {
            const auto [begin, end] = scan.cloud.line_range(k);
            for (std::size_t i = begin; i < end; ++i)
                ASSERT_EQ(selected[i] != 0, stray[k]) << to_string(mode) << " line " << k;
        }
    }
}

TEST(SelectBrokenLines, ShortLinesAreBrokenWhenMinLengthIsSet)
{
    // Three lines of 10 points; the middle one spans 0.9 instead of 9.
    ScanCloud cloud = lines_of({10, 10, 10});
    for (std::size_t i = 10; i < 20; ++i)
        cloud.positions[i].x() *= 0.1f;
    EXPECT_EQ(count(select_broken_lines(cloud, {.min_points = 5})), 0u);
    const Selection selected = select_broken_lines(cloud, {.min_points = 5, .min_length = 2.0});
    const auto line = line_of_each_point(cloud);
    for (std::size_t i = 0; i < cloud.size(); ++i)
        EXPECT_EQ(selected[i] != 0, line[i] == 1) << "point " << i;
    EXPECT_EQ(count(select_broken_lines(cloud, {.min_points = 11})), cloud.size());
}

// ------------------------------------------------------------------------------------------
// Partition deletion (Fig 6.6c)

ScanCloud shifted_cloud()
{
    ScanCloud cloud = wavy_grid(40, 30, 0.5, 3);
    cloud.origin = Vec3d(1.0e6, -2.0e6, 300.0);
    return cloud;
}

TEST(SelectInBox, ComparesWorldCoordinates)
{
    const ScanCloud cloud = shifted_cloud();
    BBox box;
    box.add(cloud.origin + Vec3d(3.2, 4.1, -100));
    box.add(cloud.origin + Vec3d(11.7, 9.3, 100));
    const Selection selected = select_in_box(cloud, box);
    std::size_t expected = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const Vec3d w = cloud.world(i);
        const bool in =
            (w.array() >= box.min.array()).all() && (w.array() <= box.max.array()).all();
        expected += in;
        EXPECT_EQ(selected[i] != 0, in) << "point " << i;
    }
    EXPECT_GT(expected, 0u);
    EXPECT_LT(expected, cloud.size());

    BBox stored; // the same box in stored coordinates lies far from the world cloud
    stored.add(Vec3d(3.2, 4.1, -100));
    stored.add(Vec3d(11.7, 9.3, 100));
    EXPECT_EQ(count(select_in_box(cloud, stored)), 0u);
    EXPECT_EQ(count(select_in_box(cloud, BBox{})), 0u) << "an empty box holds nothing";
}

TEST(SelectHalfspace, SelectsThePositiveSideInWorldCoordinates)
{
    const ScanCloud cloud = shifted_cloud();
    const Vec3d point = cloud.origin + Vec3d(10, 7, 0);
    const Vec3d normal(1.0, -2.0, 0.5);
    const Selection selected = select_halfspace(cloud, point, normal);
    std::size_t expected = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i)
    {
        const bool positive = normal.dot(cloud.world(i) - point) > 0.0;
        expected += positive;
        EXPECT_EQ(selected[i] != 0, positive) << "point " << i;
    }
    EXPECT_GT(expected, cloud.size() / 10);
    EXPECT_LT(expected, cloud.size() * 9 / 10);
    EXPECT_EQ(count(select_halfspace(cloud, point, -normal)), cloud.size() - expected);
}

void add_blob(ScanCloud& cloud, const Vec3d& corner, int n, double step)
{
    for (int j = 0; j < n; ++j)
    {
        for (int i = 0; i < n; ++i)
            cloud.positions.emplace_back((corner + Vec3d(i * step, j * step, 0)).cast<float>());
        cloud.end_line();
    }
}

TEST(SelectSmallComponents, SelectsTheSmallBlobAndKeepsTheLargest)
{
    ScanCloud cloud;
    add_blob(cloud, Vec3d(50, 50, 5), 6, 1.0); // small, first in index order
    add_blob(cloud, Vec3d(0, 0, 0), 20, 1.0);
    const std::size_t small = 36;
    for (const double radius : {0.0, 1.5}) // 0 = 3 x median spacing = 3
    {
        const Selection selected = select_small_components(cloud, {.radius = radius});
        for (std::size_t i = 0; i < cloud.size(); ++i)
            EXPECT_EQ(selected[i] != 0, i < small) << "point " << i << ", radius " << radius;
    }
    EXPECT_EQ(count(select_small_components(cloud, {.keep_largest = 2})), 0u);
    EXPECT_EQ(count(select_small_components(cloud, {.keep_largest = 0})), cloud.size());
    // Points exactly one step apart are not closer than a radius of one step.
    EXPECT_EQ(count(select_small_components(cloud, {.radius = 1.0})), cloud.size() - 1);
}

TEST(SelectSmallComponents, TiesGoToTheComponentWithTheSmallestIndex)
{
    ScanCloud cloud;
    add_blob(cloud, Vec3d(50, 0, 0), 5, 1.0);
    add_blob(cloud, Vec3d(0, 0, 0), 5, 1.0);
    const Selection selected = select_small_components(cloud, {.radius = 1.5});
    for (std::size_t i = 0; i < cloud.size(); ++i)
        EXPECT_EQ(selected[i] != 0, i >= 25) << "point " << i;
}

// Components by brute force: union-find over every pair closer than radius.
std::vector<std::size_t> brute_force_roots(const ScanCloud& cloud, double radius)
{
    std::vector<std::size_t> parent(cloud.size());
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    std::function<std::size_t(std::size_t)> find = [&](std::size_t i)
    { return parent[i] == i ? i : parent[i] = find(parent[i]); };
    for (std::size_t i = 0; i < cloud.size(); ++i)
        for (std::size_t j = i + 1; j < cloud.size(); ++j)
            if ((cloud.positions[i] - cloud.positions[j]).cast<double>().norm() < radius)
            {
                const std::size_t a = find(i);
                const std::size_t b = find(j);
                parent[std::max(a, b)] = std::min(a, b);
            }
    std::vector<std::size_t> root(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
        root[i] = find(i);
    return root;
}

TEST(SelectSmallComponents, MatchesBruteForceOnRandomClouds)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f);
    // From sparse (about one point per cell) to dense clusters (dozens of points per cell, so
    // that octant cliques and early exits are exercised).
    struct Trial
    {
        int points;
        float flatten;
        int clusters;
        double radius;
    };
    for (const Trial t :
         {Trial{1500, 0.2f, 0, 0.6}, Trial{1500, 0.2f, 0, 1.0}, Trial{1500, 1.0f, 0, 1.3},
          Trial{2000, 0.05f, 12, 0.9}, Trial{2000, 1.0f, 25, 2.5}})
    {
        ScanCloud cloud;
        std::vector<Vec3f> centres;
        for (int k = 0; k < t.clusters; ++k)
            centres.emplace_back(u(rng), u(rng), t.flatten * u(rng));
        std::normal_distribution<float> spread(0.0f, 0.4f);
        for (int i = 0; i < t.points; ++i)
        {
            if (centres.empty())
                cloud.positions.emplace_back(u(rng), u(rng), t.flatten * u(rng));
            else
                cloud.positions.push_back(centres[static_cast<std::size_t>(i) % centres.size()] +
                                          Vec3f(spread(rng), spread(rng), spread(rng)));
        }
        cloud.end_line();
        const auto root = brute_force_roots(cloud, t.radius);
        std::vector<std::size_t> size(cloud.size(), 0);
        for (auto r : root)
            ++size[r];
        std::vector<std::size_t> roots;
        for (std::size_t i = 0; i < cloud.size(); ++i)
            if (root[i] == i)
                roots.push_back(i);
        std::sort(roots.begin(), roots.end(),
                  [&](std::size_t a, std::size_t b)
                  { return size[a] != size[b] ? size[a] > size[b] : a < b; });
        for (const std::uint32_t keep : {1u, 3u})
        {
            ASSERT_GT(roots.size(), keep + 1) << "radius " << t.radius;
            const std::vector<std::size_t> kept(roots.begin(), roots.begin() + keep);
            const Selection selected =
                select_small_components(cloud, {.radius = t.radius, .keep_largest = keep});
            for (std::size_t i = 0; i < cloud.size(); ++i)
            {
                const bool in_kept = std::find(kept.begin(), kept.end(), root[i]) != kept.end();
                ASSERT_EQ(selected[i] != 0, !in_kept) << "radius " << t.radius << ", point " << i;
            }
        }
    }
}

TEST(SelectSmallComponents, IsTheSameForAnyThreadCount)
{
    synth::SynthParams params;
    params.object = synth::SynthObject::Box;
    params.mode = ScanMode::Translating;
    params.lines = 120;
    params.points_per_line = 300;
    params.platform = true;
    params.broken_lines = 5;
    const ScanCloud cloud = synth::synthesize(params).cloud;
    const ComponentParams cp{.keep_largest = 2};
    const Selection parallel = select_small_components(cloud, cp);
    tbb::task_arena one(1);
    Selection serial;
    one.execute([&] { serial = select_small_components(cloud, cp); });
    EXPECT_EQ(parallel, serial);
}

// ------------------------------------------------------------------------------------------
// Parameters are validated on entry, with messages that name Struct.field and the value.

TEST(SelectParams, InvalidParametersAreErrorsNamingTheField)
{
    const ScanCloud cloud = lines_of({4, 4});
    const Camera camera = ortho_camera(100, 100);
    const Polygon tri{{0, 0}, {50, 0}, {0, 50}};
    EXPECT_THAT([&] { (void)select_in_polygon(cloud, camera, tri, {.point_size = 0}); },
                ThrowsMessage<InvalidInput>(
                    AllOf(HasSubstr("PolygonSelectParams.point_size"), HasSubstr("0"))));
    EXPECT_THAT([&] { (void)select_in_polygon(cloud, camera, tri, {.depth_tolerance = -1.0}); },
                ThrowsMessage<InvalidInput>(
                    AllOf(HasSubstr("PolygonSelectParams.depth_tolerance"), HasSubstr("-1"))));
    EXPECT_THAT(
        [&] {
            (void)select_in_polygon(cloud, camera, Polygon{{0, 0}, {5, 5}});
        },
        ThrowsMessage<InvalidInput>(HasSubstr("at least 3 vertices, got 2")));
    Camera flat = camera;
    flat.viewport = {0, 0, 100, 0};
    EXPECT_THAT([&] { (void)select_in_polygon(cloud, flat, tri); },
                ThrowsMessage<InvalidInput>(HasSubstr("Camera.viewport")));
    EXPECT_THAT(
        [&] { (void)select_small_components(cloud, {.radius = -2.0}); },
        ThrowsMessage<InvalidInput>(AllOf(HasSubstr("ComponentParams.radius"), HasSubstr("-2"))));
    EXPECT_THAT([&] { (void)select_small_components(cloud, {.radius = std::nan("")}); },
                ThrowsMessage<InvalidInput>(HasSubstr("ComponentParams.radius")));
    EXPECT_THAT([&] { (void)select_broken_lines(cloud, {.min_length = -1.0}); },
                ThrowsMessage<InvalidInput>(HasSubstr("BrokenLineParams.min_length")));
    EXPECT_THAT([&] { (void)select_halfspace(cloud, Vec3d::Zero(), Vec3d::Zero()); },
                ThrowsMessage<InvalidInput>(HasSubstr("normal")));
}

TEST(SelectParams, EmptyCloudSelectsNothing)
{
    const ScanCloud cloud;
    const Polygon tri{{0, 0}, {50, 0}, {0, 50}};
    EXPECT_TRUE(
        select_in_polygon(cloud, ortho_camera(10, 10), tri, {.visible_only = true}).empty());
    EXPECT_TRUE(select_broken_lines(cloud).empty());
    EXPECT_TRUE(select_small_components(cloud).empty());
    EXPECT_TRUE(select_halfspace(cloud, Vec3d::Zero(), Vec3d::UnitZ()).empty());
}

} // namespace
} // namespace colorsurf::scan
