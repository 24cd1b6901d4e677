// SPDX-License-Identifier: MIT
// Pictures as files: PNG, JPEG and BMP (stb), written atomically like every output.
#pragma once

#include "colorsurf/core/image.h"

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace colorsurf::io
{

/// Whether `path` names a picture format write_image() writes (.png, .jpg, .jpeg, .bmp, any
/// case).
bool is_image_path(const std::filesystem::path& path);

/// Writes `image` as the file's extension says: PNG (lossless), JPEG (quality 92) or BMP,
/// through AtomicWriter (no partial file, the target replaced at once).
/// \throws InvalidInput for an empty image or another extension; IoError when writing fails.
void write_image(const Image& image, const std::filesystem::path& path);

/// The bytes of `image` encoded as `format` says ("png", "jpg", "jpeg" or "bmp"), as
/// write_image() would write them: for pictures embedded in another file (a report).
/// \throws InvalidInput for an empty image or another format.
std::vector<std::uint8_t> encode_image(const Image& image, std::string_view format);

/// Reads a PNG, JPEG or BMP file (whatever its extension) as 8-bit RGB.
/// \throws ParseError naming the file when stb cannot decode it; IoError when it cannot be read.
Image read_image(const std::filesystem::path& path);

} // namespace colorsurf::io
