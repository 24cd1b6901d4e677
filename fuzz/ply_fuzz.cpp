// SPDX-License-Identifier: MIT
// libFuzzer target: the PLY (ascii and binary) reader (see mesh_reader_fuzz.h for what is checked).
#include "colorsurf/io/ply.h"
#include "mesh_reader_fuzz.h"

#include <cstddef>
#include <cstdint>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    return colorsurf::fuzz::check_mesh_reader(
        std::string_view(reinterpret_cast<const char*>(data), size),
        [](std::string_view bytes, bool lenient)
        { return colorsurf::io::read_ply(bytes, "fuzz.ply", {.lenient = lenient}); });
}
