// SPDX-License-Identifier: MIT
// What every mesh reader's fuzz target checks: strict and lenient, the reader may only throw
// colorsurf::Error, and the geometry it returns must be valid (validate() throwing here escapes
// the fuzzer as an uncaught exception, which it reports) with every face index in range.
#pragma once

#include "colorsurf/core/error.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/io/options.h"

#include <cstddef>
#include <cstdlib>
#include <optional>
#include <string_view>

namespace colorsurf::fuzz
{

/// read(bytes, lenient) -> io::Geometry.
template <typename Read>
int check_mesh_reader(std::string_view bytes, Read&& read)
{
    for (const bool lenient : {false, true})
    {
        std::optional<io::Geometry> g;
        try
        {
            g.emplace(read(bytes, lenient));
        }
        catch (const Error&)
        {
            continue;
        }
        validate(g->points);
        for (const auto& face : g->faces)
            for (const auto v : face)
                if (v >= g->points.size())
                    std::abort();
    }
    return 0;
}

} // namespace colorsurf::fuzz
