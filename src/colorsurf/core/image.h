// SPDX-License-Identifier: MIT
// Image: a picture as 8-bit RGB rows, top row first (what a screenshot or a report holds).
#pragma once

#include "colorsurf/core/types.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace colorsurf
{

/// An 8-bit RGB picture, rows top to bottom, pixels left to right, no padding.
struct Image
{
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb; ///< width * height * 3 bytes

    Image() = default;
    Image(int w, int h)
        : width(w)
        , height(h)
        , rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3, 0)
    {
    }
    bool empty() const { return width <= 0 || height <= 0; }
    /// The pixel at column x, row y (row 0 at the top).
    Rgb8 at(int x, int y) const
    {
        const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

} // namespace colorsurf
