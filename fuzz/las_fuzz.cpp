// SPDX-License-Identifier: MIT
// libFuzzer target for read_las: any input either parses to a valid cloud or throws
// colorsurf::Error. Anything else (another exception, a crash, a sanitizer report) is a bug.
#include "colorsurf/core/error.h"
#include "colorsurf/io/las.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    colorsurf::ScanCloud cloud;
    for (const bool lenient : {false, true})
    {
        colorsurf::Diagnostics diagnostics;
        try
        {
            cloud = colorsurf::io::read_las(bytes, "fuzz.las", {.lenient = lenient}, &diagnostics);
        }
        catch (const colorsurf::Error&)
        {
            continue;
        }
        // A cloud the reader returns must be valid: validate() throwing here escapes the
        // fuzzer as an uncaught exception, which it reports.
        colorsurf::validate(cloud);
    }
    return 0;
}
