// SPDX-License-Identifier: MIT
#include "colorsurf/core/camera.h"
#include "colorsurf/core/depth_buffer.h"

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
