// SPDX-License-Identifier: MIT
// The scripts a report's 3D view runs, built into the library (three.js from Debian's
// libjs-three, embedded at build time), so a report is one file that needs no network.
#pragma once

#include <string_view>

namespace colorsurf::pipeline
{

/// three.min.js and its OrbitControls, empty when the library was built without them
/// (COLORSURF_THREE_JS_DIR not found): the report then has no 3D view.
std::string_view three_js();
std::string_view orbit_controls_js();

} // namespace colorsurf::pipeline
