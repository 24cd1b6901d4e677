// SPDX-License-Identifier: MIT
// Benchmark fixtures: the same synthetic scan written once per format, shared by our benchmarks
// and the peers' so both read the very same bytes.
#pragma once

#include "colorsurf/io/file.h"
#include "colorsurf/io/io.h"
#include "colorsurf/synth/synth.h"

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

namespace colorsurf::bench
{

/// A rotating scan of the color-capped sphere: every ray hits, so lines × points_per_line points.
inline const ScanCloud& scan_of(std::uint32_t points)
{
    static std::map<std::uint32_t, ScanCloud> cache;
    auto it = cache.find(points);
    if (it == cache.end())
    {
        const std::uint32_t per_line = 1000;
        synth::SynthParams p{.object = synth::SynthObject::Sphere,
                             .mode = ScanMode::Rotating,
                             .lines = points / per_line,
                             .points_per_line = per_line,
                             .noise = 0.01};
        it = cache.emplace(points, synth::synthesize(p).cloud).first;
    }
    return it->second;
}

inline std::filesystem::path bench_dir()
{
    const auto dir = std::filesystem::temp_directory_path() / "colorsurf_bench";
    std::filesystem::create_directories(dir);
    return dir;
}

/// The scan of `points` points written as `extension` (".asc", ".xyzrgb", ".ply" binary, ...),
/// written on first use.
inline std::filesystem::path file_of(std::uint32_t points, const std::string& extension)
{
    const auto path = bench_dir() / ("scan_" + std::to_string(points) + extension);
    if (!std::filesystem::exists(path))
    {
        const ScanCloud& cloud = scan_of(points);
        if (extension == ".xyzrgb")
        {
            // Open3D's xyzrgb format holds colors as 0..1 floats: write exactly that, by hand.
            std::string text;
            text.reserve(cloud.size() * 48);
            char buf[160];
            for (std::size_t i = 0; i < cloud.size(); ++i)
            {
                const auto& q = cloud.positions[i];
                const auto& c = cloud.colors[i];
                const int n =
                    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %.6f %.6f %.6f\n", q.x(), q.y(),
                                  q.z(), c.r / 255.0, c.g / 255.0, c.b / 255.0);
                text.append(buf, static_cast<std::size_t>(n));
            }
            io::AtomicWriter out(path);
            out.write(text);
            out.commit();
        }
        else
            io::write_scan(cloud, path);
    }
    return path;
}

} // namespace colorsurf::bench
