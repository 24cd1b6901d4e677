// SPDX-License-Identifier: MIT
// render/: the orbit camera against fit_camera and the arcball's promise; offscreen pictures of
// synthetic scans checked against where the camera puts each colored point.
#include "colorsurf/core/camera.h"
#include "colorsurf/io/image.h"
#include "colorsurf/render/framebuffer.h"
#include "colorsurf/render/offscreen.h"
#include "colorsurf/render/orbit.h"
#include "colorsurf/synth/synth.h"
#include "support/test_util.h"

#include <Eigen/LU>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace colorsurf::render
{
namespace
{

ScanCloud sphere_scan()
{
    synth::SynthParams p;
    p.object = synth::SynthObject::Sphere;
    p.mode = ScanMode::Rotating;
    p.lines = 180;
    p.points_per_line = 200;
    return synth::synthesize(p).cloud;
}

int color_distance(const Rgb8& a, const Rgb8& b)
{
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

std::vector<Vec3d> corners(const BBox& b)
{
    std::vector<Vec3d> out;
    for (int k = 0; k < 8; ++k)
        out.emplace_back(k & 1 ? b.max.x() : b.min.x(), k & 2 ? b.max.y() : b.min.y(),
                         k & 4 ? b.max.z() : b.min.z());
    return out;
}

TEST(Orbit, AFittedOrbitIsFitCamera)
{
    const BBox box = bounding_box(sphere_scan());
    for (const ViewPreset preset : {ViewPreset::Front, ViewPreset::Top, ViewPreset::Iso})
    {
        const ViewAxes axes = view_axes(preset);
        const Camera expected = fit_camera(box, 800, 600, 45.0, axes.direction, axes.up);
        const Camera got = fit_orbit(box, preset, 800.0 / 600).camera(800, 600);
        EXPECT_TRUE(got.view.isApprox(expected.view, 1e-12)) << got.view << "\n" << expected.view;
        EXPECT_TRUE(got.projection.isApprox(expected.projection, 1e-12));
        EXPECT_EQ(got.viewport, expected.viewport);
    }
}

TEST(Orbit, TheFittedCameraFramesTheWholeBox)
{
    // d = (h/2) cot(θ/2) with h the box's diagonal: every corner of the box is in the picture,
    // for boxes of any shape.
    for (const Vec3d& extent : {Vec3d(1, 1, 1), Vec3d(10, 1, 1), Vec3d(1, 1, 10), Vec3d(3, 5, 0.1)})
    {
        BBox box;
        box.add(Vec3d(-2, 3, 7));
        box.add(Vec3d(-2, 3, 7) + extent);
        for (const ViewPreset preset : {ViewPreset::Front, ViewPreset::Top, ViewPreset::Iso})
        {
            const Camera cam = fit_orbit(box, preset, 1024.0 / 768).camera(1024, 768);
            for (const Vec3d& c : corners(box))
            {
                const Vec3d w = cam.project(c);
                EXPECT_GE(w.x(), 0.0);
                EXPECT_LE(w.x(), 1024.0);
                EXPECT_GE(w.y(), 0.0);
                EXPECT_LE(w.y(), 768.0);
                EXPECT_GT(w.z(), 0.0) << "in front of the near plane";
                EXPECT_LT(w.z(), 1.0) << "before the far plane";
            }
        }
    }
}

TEST(Orbit, TheArcballMovesThePointUnderTheMouseWithIt)
{
    BBox box;
    box.add(Vec3d(-1, -1, -1));
    box.add(Vec3d(1, 1, 1));
    OrbitCamera o = fit_orbit(box, ViewPreset::Front, 1.0);
    const int w = 800, h = 800;
    // The front point of the unit sphere about the center under the mouse: after a drag it is
    // under the mouse's new position (a drag within the ball).
    const Camera before = o.camera(w, h);
    const Vec2d from(400, 400), to(470, 360);
    arcball(o, from, to, w, h);
    const Camera after = o.camera(w, h);
    // The world point on the ball's radius toward the eye through `from`.
    const Vec3d eye = before.view.inverse().col(3).head<3>();
    const Vec3d front = o.center + (eye - o.center).normalized() * 1.0;
    const Vec3d a = before.project(front);
    EXPECT_NEAR(a.x(), 400, 1e-6);
    const Vec3d b = after.project(front);
    // Dragged right and up (mouse y down): the point moved right and up on screen.
    EXPECT_GT(b.x(), a.x() + 10);
    EXPECT_GT(b.y(), a.y() + 5);
    // A pure turn: the distance to the center and the view's orthonormality are kept.
    EXPECT_NEAR((o.eye() - o.center).norm(), o.distance, 1e-9);
    EXPECT_TRUE((o.rotation * o.rotation.transpose()).isIdentity(1e-12));
    // And a drag back returns the view.
    arcball(o, to, from, w, h);
    EXPECT_TRUE(o.camera(w, h).view.isApprox(before.view, 1e-9));
}

TEST(Orbit, ACameraFileComesBackAsTheSameView)
{
    const BBox box = bounding_box(sphere_scan());
    const Camera cam = fit_camera(box, 640, 480, 50.0, Vec3d(0.3, 1, -0.2), Vec3d(0, 0, 1));
    const OrbitCamera o = orbit_from_camera(cam, box);
    const Camera back = o.camera(640, 480);
    EXPECT_TRUE(back.view.isApprox(cam.view, 1e-9));
    EXPECT_NEAR(o.fov_y_degrees, 50.0, 1e-9);
    EXPECT_TRUE(back.projection.isApprox(cam.projection, 1e-9));
}

TEST(Orbit, PanMovesTheSceneWithTheMouseAndZoomNears)
{
    BBox box;
    box.add(Vec3d(0, 0, 0));
    box.add(Vec3d(2, 2, 2));
    OrbitCamera o = fit_orbit(box, ViewPreset::Top, 1.0);
    const Vec3d center = box.center();
    const Vec3d a = o.camera(600, 600).project(center);
    pan(o, Vec2d(30, 20), 600);
    const Vec3d b = o.camera(600, 600).project(center);
    EXPECT_NEAR(b.x() - a.x(), 30, 1e-6);
    EXPECT_NEAR(b.y() - a.y(), -20, 1e-6) << "mouse y points down, window y up";
    const double d = o.distance;
    zoom(o, 2.0);
    EXPECT_NEAR(o.distance, d / 2, 1e-12);
}

class Offscreen : public ::testing::Test
{
protected:
    static void SetUpTestSuite() { renderer_ = std::make_unique<OffscreenRenderer>(); }
    static void TearDownTestSuite() { renderer_.reset(); }
    static std::unique_ptr<OffscreenRenderer> renderer_;
};
std::unique_ptr<OffscreenRenderer> Offscreen::renderer_;

TEST_F(Offscreen, ASphereShowsItsBandsWhereTheCameraPutsThem)
{
    const ScanCloud cloud = sphere_scan();
    const Camera cam = fit_orbit(bounding_box(cloud), ViewPreset::Front, 1.0).camera(400, 400);
    const SceneData data = scene_data(cloud);
    DrawSettings s = default_settings(data);
    s.point_size = 4;
    const Picture pic = renderer_->render(data, cam, s, 0, true);
    ASSERT_EQ(pic.image.width, 400);
    ASSERT_EQ(pic.image.height, 400);
    const double size = 100.0; // synth's default object height: radius 50 about (0, 0, 50)
    // Points on the front (facing -y, the eye's side), 40° off the green meridian: red above
    // z = 0.7 size, white between, blue below 0.3.
    struct Probe
    {
        double z;
        Rgb8 color;
    };
    for (const Probe probe :
         {Probe{0.85, {255, 0, 0}}, Probe{0.5, {255, 255, 255}}, Probe{0.15, {0, 0, 255}}})
    {
        const double z = probe.z * size;
        const double r = std::sqrt(0.25 * size * size - (z - 0.5 * size) * (z - 0.5 * size));
        const double angle = -std::numbers::pi / 2 + 40.0 * std::numbers::pi / 180.0;
        const Vec3d world(r * std::cos(angle), r * std::sin(angle), z);
        const Vec3d w = cam.project(world);
        const int px = static_cast<int>(w.x());
        const int row = 399 - static_cast<int>(w.y()); // the picture's rows go down
        const Rgb8 got = pic.image.at(px, row);
        // The band's color as synth painted it: the nearest point's.
        std::size_t nearest = 0;
        for (std::size_t i = 1; i < cloud.size(); ++i)
            if ((cloud.world(i) - world).squaredNorm() <
                (cloud.world(nearest) - world).squaredNorm())
                nearest = i;
        EXPECT_LT(color_distance(cloud.colors[nearest], probe.color), 200) << "the band's hue";
        EXPECT_LT(color_distance(got, cloud.colors[nearest]), 12)
            << "z = " << probe.z << " at pixel " << px << "," << row << ": got " << int(got.r)
            << "," << int(got.g) << "," << int(got.b);
    }
    // Not blank, and the sphere stays within its projected outline: background around it.
    std::size_t drawn = 0;
    for (int y = 0; y < 400; ++y)
        for (int x = 0; x < 400; ++x)
            drawn += pic.image.at(x, y) != s.background;
    EXPECT_GT(drawn, 400u * 400u / 10);
    EXPECT_EQ(pic.image.at(2, 2), s.background);
    EXPECT_EQ(pic.image.at(397, 397), s.background);
}

TEST_F(Offscreen, EveryVisiblePointShowsItsOwnColor)
{
    // Points are drawn unlit: where a point is the nearest thing on screen (its depth is the
    // depth buffer's), its pixel has its color, or a neighbour's of the same color band.
    synth::SynthParams p;
    p.object = synth::SynthObject::Vase;
    p.lines = 120;
    p.points_per_line = 200;
    const ScanCloud cloud = synth::synthesize(p).cloud;
    const Camera cam =
        fit_orbit(bounding_box(cloud), ViewPreset::Iso, 640.0 / 480).camera(640, 480);
    const SceneData data = scene_data(cloud);
    DrawSettings s = default_settings(data);
    s.point_size = 2;
    s.round_points = false;
    const Picture pic = renderer_->render(data, cam, s, 0, true);
    std::size_t visible = 0, matching = 0;
    for (std::size_t i = 0; i < cloud.size(); i += 7)
    {
        const Vec3d w = cam.project(cloud.world(i));
        const int x = static_cast<int>(w.x()), y = static_cast<int>(w.y());
        if (x < 0 || y < 0 || x >= 640 || y >= 480)
            continue;
        const float depth = pic.depth[static_cast<std::size_t>(y) * 640 + x];
        if (std::abs(depth - w.z()) > 1e-4)
            continue; // hidden behind another point
        ++visible;
        matching += color_distance(pic.image.at(x, 479 - y), cloud.colors[i]) <= 12;
    }
    EXPECT_GT(visible, cloud.size() / 7 / 5);
    EXPECT_GT(matching, visible * 9 / 10) << matching << " of " << visible;
}

TEST_F(Offscreen, TheDepthBufferGivesTheWorldPointUnderAPixel)
{
    const ScanCloud cloud = sphere_scan();
    const Camera cam = fit_orbit(bounding_box(cloud), ViewPreset::Iso, 1.0).camera(300, 300);
    const SceneData data = scene_data(cloud);
    const Picture pic = renderer_->render(data, cam, default_settings(data), 0, true);
    int probed = 0;
    for (int y = 20; y < 300; y += 37)
        for (int x = 20; x < 300; x += 37)
        {
            const float depth = pic.depth[static_cast<std::size_t>(y) * 300 + x];
            if (depth >= 1.0f)
                continue;
            ++probed;
            const Vec3d world = cam.unproject(Vec3d(x + 0.5, y + 0.5, depth));
            // On the sphere of radius 50 about (0, 0, 50), within a few point spacings.
            EXPECT_NEAR((world - Vec3d(0, 0, 50)).norm(), 50.0, 2.5) << x << "," << y;
        }
    EXPECT_GT(probed, 10);
}

TEST_F(Offscreen, AMeshIsLitInItsTrueColorsAndTheWireframeDrawsOverIt)
{
    // A square facing the camera, red and green halves: a face turned to the eye shows its
    // color at full strength (color material under a white headlight).
    ScanCloud cloud;
    std::vector<Face> faces;
    const int n = 20;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
        {
            cloud.positions.emplace_back(float(i) / n, float(j) / n, 0.0f);
            cloud.colors.push_back(i < n / 2 ? Rgb8{220, 30, 30} : Rgb8{30, 200, 30});
        }
    cloud.line_offsets = {0, static_cast<std::uint32_t>(cloud.size())};
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
        {
            const auto v = [&](int a, int b) { return std::uint32_t(b * (n + 1) + a); };
            faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
            faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
        }
    const SceneData data = scene_data(cloud, faces);
    Camera cam;
    cam.view = look_at(Vec3d(0.5, 0.5, 3), Vec3d(0.5, 0.5, 0), Vec3d(0, 1, 0));
    cam.projection = perspective(30, 1.0, 0.1, 10);
    cam.viewport = {0, 0, 200, 200};
    DrawSettings s = default_settings(data);
    s.shading = Shading::Flat;
    const Picture lit = renderer_->render(data, cam, s, 0);
    const Vec3d left = cam.project(Vec3d(0.2, 0.5, 0));
    const Vec3d right = cam.project(Vec3d(0.8, 0.5, 0));
    const Rgb8 l = lit.image.at(int(left.x()), 199 - int(left.y()));
    const Rgb8 r = lit.image.at(int(right.x()), 199 - int(right.y()));
    EXPECT_LT(color_distance(l, {220, 30, 30}), 40)
        << int(l.r) << "," << int(l.g) << "," << int(l.b);
    EXPECT_LT(color_distance(r, {30, 200, 30}), 40)
        << int(r.r) << "," << int(r.g) << "," << int(r.b);
    s.wireframe = true;
    const Picture wire = renderer_->render(data, cam, s, 0);
    std::size_t dark = 0;
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 200; ++x)
            dark += color_distance(wire.image.at(x, y), s.wire_color) < 30;
    EXPECT_GT(dark, 500u) << "the edges are drawn";
}

TEST_F(Offscreen, MarkedPointsTakeTheirMarkColor)
{
    const ScanCloud cloud = sphere_scan();
    const Camera cam = fit_orbit(bounding_box(cloud), ViewPreset::Front, 1.0).camera(200, 200);
    const SceneData data = scene_data(cloud);
    // A Scene of our own, with every point marked selected.
    OffscreenRenderer& r = *renderer_;
    DrawSettings s = default_settings(data);
    const Picture plain = r.render(data, cam, s, 0);
    Picture marked;
    {
        // render() uploads its own Scene; marks go through a Scene directly.
        Framebuffer target(200, 200, 0);
        Scene scene;
        scene.set(data);
        scene.set_marks(std::vector<std::uint8_t>(cloud.size(), mark::selected));
        Renderer renderer;
        renderer.draw(scene, cam, s);
        marked.image = target.read_color();
    }
    const Vec3d c = cam.project(Vec3d(30, -40, 40));
    const Rgb8 m = marked.image.at(int(c.x()), 199 - int(c.y()));
    EXPECT_LT(color_distance(m, s.marks[0]), 40);
    EXPECT_GT(color_distance(plain.image.at(int(c.x()), 199 - int(c.y())), s.marks[0]), 100);
}

TEST(Images, EveryFormatReadsBackInStb)
{
    const test::TempDir dir;
    Image image(37, 21);
    for (int y = 0; y < 21; ++y)
        for (int x = 0; x < 37; ++x)
        {
            const std::size_t i = (static_cast<std::size_t>(y) * 37 + x) * 3;
            image.rgb[i] = static_cast<std::uint8_t>(x * 6);
            image.rgb[i + 1] = static_cast<std::uint8_t>(y * 12);
            image.rgb[i + 2] = 128;
        }
    for (const char* name : {"a.png", "a.bmp", "a.jpg", "a.JPEG"})
    {
        io::write_image(image, dir / name);
        const Image back = io::read_image(dir / name);
        ASSERT_EQ(back.width, 37) << name;
        ASSERT_EQ(back.height, 21) << name;
        const bool lossy = std::string(name).find('j') != std::string::npos ||
                           std::string(name).find('J') != std::string::npos;
        int worst = 0;
        for (std::size_t i = 0; i < image.rgb.size(); ++i)
            worst = std::max(worst, std::abs(int(image.rgb[i]) - int(back.rgb[i])));
        EXPECT_LE(worst, lossy ? 24 : 0) << name;
    }
    EXPECT_THROW(io::write_image(image, dir / "a.tif"), InvalidInput);
    test::write_file(dir / "bad.png", "not a picture");
    EXPECT_THROW(io::read_image(dir / "bad.png"), ParseError);
}

} // namespace
} // namespace colorsurf::render
