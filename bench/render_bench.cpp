// SPDX-License-Identifier: MIT
// render/: one frame of 1M points and of a 2M-face mesh at 1024x768, offscreen (EGL), the
// Scene uploaded once, as the viewer redraws while turning; and the upload itself.
#include "bench_data.h"
#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/mesh/triangulate.h"
#include "colorsurf/render/context.h"
#include "colorsurf/render/framebuffer.h"
#include "colorsurf/render/offscreen.h"
#include "colorsurf/render/orbit.h"
#include "colorsurf/render/renderer.h"
#include "colorsurf/render/scene.h"

#include <benchmark/benchmark.h>
#include <memory>

namespace colorsurf::bench
{
namespace
{

struct Gl
{
    render::OffscreenContext context;
    render::Framebuffer target{1024, 768, 0};
    render::Renderer renderer;
};

Gl& gl()
{
    static Gl g;
    g.context.make_current();
    return g;
}

const std::vector<Face>& faces_of(std::uint32_t points)
{
    static std::map<std::uint32_t, std::vector<Face>> cache;
    auto it = cache.find(points);
    if (it == cache.end())
        it = cache.emplace(points, mesh::triangulate_scan(scan_of(points)).mesh.faces).first;
    return it->second;
}

void frame(benchmark::State& state, bool mesh)
{
    const auto points = std::uint32_t(state.range(0));
    Gl& g = gl();
    const ScanCloud& cloud = scan_of(points);
    const std::span<const Face> faces =
        mesh ? std::span<const Face>(faces_of(points)) : std::span<const Face>();
    render::Scene scene;
    const render::SceneData data = render::scene_data(cloud, faces);
    scene.set(data, {.lines = false, .moving = false});
    render::DrawSettings s = render::default_settings(data);
    const Camera cam =
        render::fit_orbit(scene.box(), ViewPreset::Iso, 1024.0 / 768).camera(1024, 768);
    g.target.bind();
    for (auto _ : state)
    {
        g.renderer.draw(scene, cam, s);
        glFinish();
    }
    state.counters["faces"] = double(faces.size());
    state.counters["points"] = double(cloud.size());
}

void BM_RenderPointsFrame(benchmark::State& state)
{
    frame(state, false);
}
BENCHMARK(BM_RenderPointsFrame)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderMeshFrame(benchmark::State& state)
{
    frame(state, true);
}
BENCHMARK(BM_RenderMeshFrame)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderUploadMesh(benchmark::State& state)
{
    const auto points = std::uint32_t(state.range(0));
    gl();
    const ScanCloud& cloud = scan_of(points);
    const render::SceneData data = render::scene_data(cloud, faces_of(points));
    render::Scene scene;
    for (auto _ : state)
    {
        scene.set(data, {.lines = false, .moving = false});
        glFinish();
    }
}
BENCHMARK(BM_RenderUploadMesh)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace
} // namespace colorsurf::bench
