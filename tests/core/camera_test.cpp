// SPDX-License-Identifier: MIT
#include "colorsurf/core/camera.h"
#include "colorsurf/core/depth_buffer.h"
#include "colorsurf/core/error.h"

#include <gtest/gtest.h>
#include <random>

namespace colorsurf
{
namespace
{

TEST(Camera, ProjectThenUnprojectReturnsThePoint)
{
    BBox box;
    box.add(Vec3d(-1, -2, -3));
    box.add(Vec3d(4, 5, 6));
    const Camera cam = fit_camera(box, 800, 600, 50.0, Vec3d(1, -1, -2));
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 100; ++i)
    {
        const Vec3d p = box.min + (box.max - box.min).cwiseProduct(Vec3d(u(rng), u(rng), u(rng)));
        const Vec3d w = cam.project(p);
        EXPECT_LT((cam.unproject(w) - p).norm(), 1e-6 * box.diagonal());
    }
}

TEST(Camera, FitCameraSeesTheWholeBoxCentred)
{
    BBox box;
    box.add(Vec3d(10, 10, 10));
    box.add(Vec3d(12, 13, 11));
    const Camera cam = fit_camera(box, 640, 480);
    const Vec3d c = cam.project(box.center());
    EXPECT_NEAR(c.x(), 320, 1e-6);
    EXPECT_NEAR(c.y(), 240, 1e-6);
    for (int corner = 0; corner < 8; ++corner)
    {
        const Vec3d p((corner & 1) ? box.max.x() : box.min.x(),
                      (corner & 2) ? box.max.y() : box.min.y(),
                      (corner & 4) ? box.max.z() : box.min.z());
        const Vec3d w = cam.project(p);
        EXPECT_GE(w.x(), 0);
        EXPECT_LE(w.x(), 640);
        EXPECT_GE(w.y(), 0);
        EXPECT_LE(w.y(), 480);
        EXPECT_GT(w.z(), 0);
        EXPECT_LT(w.z(), 1);
    }
}

TEST(Camera, IdentityMatricesMapNdcToTheViewport)
{
    Camera cam;
    cam.viewport = {10, 20, 200, 100};
    const Vec3d w = cam.project(Vec3d(0.5, -0.5, 0.0)); // gluProject on identity matrices
    EXPECT_DOUBLE_EQ(w.x(), 10 + 200 * 0.75);
    EXPECT_DOUBLE_EQ(w.y(), 20 + 100 * 0.25);
    EXPECT_DOUBLE_EQ(w.z(), 0.5);
    // Mouse y grows downwards from the top of the window.
    EXPECT_DOUBLE_EQ(cam.mouse_to_window(5, 0).y(), 120);
    EXPECT_DOUBLE_EQ(cam.mouse_to_window(5, 120).y(), 0);
}

TEST(Camera, PointsBehindTheEyeHaveNoWindowPosition)
{
    BBox box;
    box.add(Vec3d(0, 0, 0));
    box.add(Vec3d(1, 1, 1));
    const Camera cam = fit_camera(box, 100, 100); // looks along -z from +z
    EXPECT_TRUE(std::isinf(cam.project(Vec3d(0.5, 0.5, 1000)).z()));
}

// A depth frame in OpenCV axes (x right, y down, z forward; rows are the lines, columns the
// sample indices), of a plane tilted away to the right and off the axis to the left and up.
ScanCloud depth_frame(std::uint32_t rows, std::uint32_t cols)
{
    ScanCloud cloud;
    const double f = 100.0;
    for (std::uint32_t r = 0; r < rows; ++r)
    {
        for (std::uint32_t c = 0; c < cols; ++c)
        {
            const Vec3d ray((c - 0.3 * cols) / f, (r - 0.4 * rows) / f, 1.0);
            const double z = 2.0 + 0.5 * ray.x();
            cloud.positions.push_back((z * ray).cast<float>());
            cloud.sample_index.push_back(c);
        }
        cloud.end_line();
    }
    return cloud;
}

TEST(SensorCamera, ADepthFrameIsSeenAsItsImageFillingTheView)
{
    const ScanCloud frame = depth_frame(60, 80);
    const SensorView v = sensor_camera(frame, 400, 300);
    EXPECT_LT(v.eye.norm(), 1e-12) << "the scanner of a depth frame is its origin";
    EXPECT_GT(v.direction.z(), 0.95);
    EXPECT_GT(-v.up.y(), 0.99) << "image y runs down";
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (std::uint32_t r = 0; r < 60; ++r)
        for (std::uint32_t c = 0; c < 80; ++c)
        {
            const std::size_t i = r * 80 + c;
            const Vec3d w = v.camera.project(frame.world(i));
            ASSERT_GT(w.z(), 0.0);
            ASSERT_LT(w.z(), 1.0);
            const double px = w.x();
            const double py = 300.0 - w.y(); // mouse pixels, from the top-left
            x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py),
            y1 = std::max(y1, py);
            // Columns run left to right, rows top to bottom, as in the image.
            if (c > 0)
            {
                EXPECT_GT(px, v.camera.project(frame.world(i - 1)).x()) << r << " " << c;
            }
            if (r > 0)
            {
                EXPECT_GT(py, 300.0 - v.camera.project(frame.world(i - 80)).y()) << r << " " << c;
            }
        }
    EXPECT_GE(x0, 0.0);
    EXPECT_LE(x1, 400.0);
    EXPECT_GE(y0, 0.0);
    EXPECT_LE(y1, 300.0);
    // Fitted: the frame (4:3 like the viewport) spans most of the window both ways, centred.
    EXPECT_GT(x1 - x0, 0.85 * 400.0);
    EXPECT_GT(y1 - y0, 0.85 * 300.0);
    EXPECT_NEAR(0.5 * (x0 + x1), 200.0, 0.05 * 400.0);
    EXPECT_NEAR(0.5 * (y0 + y1), 150.0, 0.05 * 300.0);
}

TEST(SensorCamera, AZUpScanLooksOutWithZUpAndAViewWithoutAScannerIsRefused)
{
    // A terrestrial scanner at (0, 0, 0) stored in its own frame (z up), looking along +x.
    ScanCloud wall;
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j)
            wall.positions.emplace_back(10.0f, float(i - 10), float(j - 5));
    wall.end_line();
    const SensorView v = sensor_camera(wall, 200, 200);
    EXPECT_GT(v.direction.x(), 0.95);
    EXPECT_GT(v.up.z(), 0.95);
    const Vec3d low = v.camera.project(Vec3d(10, 0, -5));
    const Vec3d high = v.camera.project(Vec3d(10, 0, 9));
    EXPECT_GT(high.y(), low.y()) << "z up on the screen";

    // The origin inside the box: no scanner, no view from it.
    ScanCloud around = wall;
    around.origin = Vec3d(-10, 0, 0);
    EXPECT_THROW((void)sensor_camera(around, 200, 200), InvalidInput);
    // A ring all around its scanner, just above it: no single view sees it.
    ScanCloud ring;
    for (int i = 0; i < 36; ++i)
        ring.positions.emplace_back(float(5 * std::cos(i * 0.1745)),
                                    float(5 * std::sin(i * 0.1745)), 0.5f);
    ring.end_line();
    EXPECT_THROW((void)sensor_camera(ring, 200, 200), InvalidInput);
}

// The first view of the viewer and the report: the scanner's where there is one view from it,
// none for a cloud with no scanner, a panorama or an empty viewport.
TEST(ScannerView, IsTheSensorsViewWhereThereIsOneAndNoneElsewhere)
{
    const ScanCloud frame = depth_frame(60, 80);
    const std::optional<SensorView> v = scanner_view(frame, 400, 300);
    ASSERT_TRUE(v.has_value());
    EXPECT_TRUE(v->camera.view.isApprox(sensor_camera(frame, 400, 300).camera.view));
    EXPECT_FALSE(scanner_view(frame, 0, 300).has_value());
    ScanCloud around; // a wall with the origin inside its box: no scanner
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j)
            around.positions.emplace_back(10.0f, float(i - 10), float(j - 5));
    around.end_line();
    around.origin = Vec3d(-10, 0, 0);
    EXPECT_FALSE(scanner_view(around, 200, 200).has_value());
    ScanCloud ring;
    for (int i = 0; i < 36; ++i)
        ring.positions.emplace_back(float(5 * std::cos(i * 0.1745)),
                                    float(5 * std::sin(i * 0.1745)), 0.5f);
    ring.end_line();
    EXPECT_FALSE(scanner_view(ring, 200, 200).has_value());
}

TEST(DepthBuffer, ProjectorAgreesWithGluProjectAndTheBufferKeepsTheNearestDepth)
{
    BBox box;
    box.add(Vec3d(100, 100, 100));
    box.add(Vec3d(101, 101, 101));
    const Camera cam = fit_camera(box, 64, 48);
    const Vec3d origin(100, 100, 100);
    const Projector projector(cam, origin);
    const Vec3f near_point(0.5f, 0.5f, 0.9f), far_point(0.5f, 0.5f, 0.1f);
    const Projected a = project(projector, near_point);
    const Vec3d expected = cam.project(origin + near_point.cast<double>());
    ASSERT_TRUE(a.front && a.in_depth);
    EXPECT_NEAR(a.window.x(), expected.x(), 1e-9);
    EXPECT_NEAR(a.window.y(), expected.y(), 1e-9);
    const Projected b = project(projector, far_point);
    EXPECT_GT(b.depth, a.depth) << "eye depth grows away from the camera";

    DepthBuffer buffer(cam, 3);
    buffer.splat(b.window, float(b.depth));
    buffer.splat(a.window, float(a.depth));
    buffer.splat(b.window, float(b.depth)); // drawn again after: the nearer one stays
    const std::int64_t centre = buffer.pixel(a.window);
    ASSERT_GE(centre, 0);
    EXPECT_EQ(buffer.depth(centre), float(a.depth));
    // A 3 x 3 square: one pixel to the side is covered, two are not.
    EXPECT_EQ(buffer.depth(buffer.pixel(a.window + Vec2d(1, 0))), float(a.depth));
    EXPECT_TRUE(std::isnan(buffer.depth(buffer.pixel(a.window + Vec2d(3, 0)))))
        << "an empty pixel reads as NaN: no depth passes a test against it";
    EXPECT_EQ(buffer.pixel(Vec2d(-1, 5)), -1);
}

} // namespace
} // namespace colorsurf
