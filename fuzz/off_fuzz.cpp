// SPDX-License-Identifier: MIT
// libFuzzer target: the OFF reader must only ever throw colorsurf::Error, and what it returns must
// be valid (channels in step, faces in range).
#include "colorsurf/core/error.h"
#include "colorsurf/core/tri_mesh.h"
#include "colorsurf/io/off.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    for (bool lenient : {false, true})
    {
        try
        {
            const auto g = colorsurf::io::read_off(bytes, "fuzz.off", {.lenient = lenient});
            colorsurf::validate(g.points);
            for (const auto& f : g.faces)
                for (auto v : f)
                    if (v >= g.points.size())
                        std::abort();
        }
        catch (const colorsurf::Error&)
        {
        }
    }
    return 0;
}
