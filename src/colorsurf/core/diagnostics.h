// SPDX-License-Identifier: MIT
// What a reader or algorithm noticed but did not fail on (skipped lines, ignored trailing data).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace colorsurf
{

/// Warnings collected while working. Only the first kMaxKept messages are stored; all are counted.
struct Diagnostics
{
    static constexpr std::size_t kMaxKept = 50;
    std::vector<std::string> warnings; ///< first kMaxKept messages, in order
    std::size_t warning_count = 0;     ///< all warnings, including those not stored
    std::size_t skipped = 0;           ///< input records skipped (lenient reading)

    void warn(std::string message)
    {
        ++warning_count;
        if (warnings.size() < kMaxKept)
            warnings.push_back(std::move(message));
    }
    void skip(std::string message)
    {
        ++skipped;
        warn(std::move(message));
    }
};

/// warn() on a possibly null Diagnostics.
inline void warn(Diagnostics* diagnostics, std::string message)
{
    if (diagnostics)
        diagnostics->warn(std::move(message));
}

} // namespace colorsurf
