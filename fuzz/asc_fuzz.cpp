// SPDX-License-Identifier: MIT
// libFuzzer target: the ASC/XYZ/CSV reader, strict and lenient, must only ever throw
// colorsurf::Error.
#include "colorsurf/core/error.h"
#include "colorsurf/io/asc.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    for (bool lenient : {false, true})
    {
        try
        {
            colorsurf::Diagnostics diagnostics;
            const auto cloud =
                colorsurf::io::read_asc(text, "fuzz.asc", {.lenient = lenient}, &diagnostics);
            colorsurf::validate(cloud);
        }
        catch (const colorsurf::Error&)
        {
        }
    }
    return 0;
}
