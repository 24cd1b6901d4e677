// SPDX-License-Identifier: MIT
// colorsurf-view --script FILE: UI actions, one a line, replayed through the same App methods
// the window calls, so the whole UI is testable and scripts and the CLI agree.
#pragma once

#include "app.h"

#include <filesystem>
#include <iosfwd>
#include <string_view>

namespace colorsurf::viewer
{

/// Runs every line of `text` on `app` in order; `status` lines print to `out`.
/// \throws ParseError naming `source` and the line for an unknown action or a malformed
/// argument, with the error of the action itself (a file that does not read, a step's
/// parameter out of range) as its message.
void run_script(App& app, std::string_view text, const std::filesystem::path& source,
                std::ostream& out);

/// The actions run_script() takes, one a line, for --help.
extern const char* const kScriptHelp;

} // namespace colorsurf::viewer
