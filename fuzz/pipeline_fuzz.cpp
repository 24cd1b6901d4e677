// SPDX-License-Identifier: MIT
// libFuzzer target: the pipeline file parser must only ever throw colorsurf::Error.
#include "colorsurf/core/error.h"
#include "colorsurf/pipeline/job_file.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    try
    {
        const auto params = colorsurf::pipeline::parse_job_params(bytes, "fuzz.json");
        // What was accepted must print back to a file that parses to the same thing.
        const auto again = colorsurf::pipeline::parse_job_params(
            colorsurf::pipeline::to_json(params).dump(), "again.json");
        if (colorsurf::pipeline::to_json(again) != colorsurf::pipeline::to_json(params))
            __builtin_trap();
    }
    catch (const colorsurf::Error&)
    {
    }
    return 0;
}
