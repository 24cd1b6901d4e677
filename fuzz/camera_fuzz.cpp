// SPDX-License-Identifier: MIT
// libFuzzer target: camera JSON files must only ever throw colorsurf::Error.
#include "colorsurf/core/error.h"
#include "colorsurf/io/camera_json.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    try
    {
        const auto cam = colorsurf::io::parse_camera(
            std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
        (void)cam.project(colorsurf::Vec3d(1, 2, 3));
    }
    catch (const colorsurf::Error&)
    {
    }
    return 0;
}
