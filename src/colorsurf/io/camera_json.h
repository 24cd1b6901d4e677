// SPDX-License-Identifier: MIT
// Camera files: {"view": [16], "projection": [16], "viewport": [x, y, w, h]} (DESIGN.md, CLI).
#pragma once

#include "colorsurf/core/camera.h"
#include "colorsurf/io/file.h"

#include <filesystem>
#include <string>
#include <string_view>

namespace colorsurf::io
{

/// Parses a camera from JSON text (matrices column-major as OpenGL takes them).
/// \throws ParseError naming `source` and what is missing or malformed.
Camera parse_camera(std::string_view json, const std::filesystem::path& source);
/// The JSON text of a camera, in the form parse_camera() reads.
std::string camera_to_json(const Camera& camera);

Camera read_camera(const std::filesystem::path& path);
void write_camera(const Camera& camera, const std::filesystem::path& path);

} // namespace colorsurf::io
