// SPDX-License-Identifier: MIT
#include "colorsurf/core/camera.h"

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

} // namespace
} // namespace colorsurf
