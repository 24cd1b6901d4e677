// SPDX-License-Identifier: MIT
// The memory one command may take, and the refusal of what would not fit in it. A parameter that
// multiplies the output (subdivide's steps, fit's columns, compare's samples) is checked against
// an estimate of the bytes its run would hold before the run starts, so that it fails at once
// with the estimate (TooLarge) instead of running for minutes into the allocator or the kernel's
// out-of-memory killer.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace colorsurf
{

/// What one process may hold.
struct MemoryLimit
{
    std::uint64_t bytes = 0;
    /// Set by the process's own limit (`ulimit -v`, `ulimit -d`), below the machine's memory.
    bool process_limit = false;
};

/// The machine's physical memory (sysconf), or the process's address-space or data limit
/// (RLIMIT_AS: `ulimit -v`; RLIMIT_DATA: `ulimit -d`) when it is lower. Fixed for a machine and
/// a limit: not what happens to be free at the moment, so the same command is refused or not
/// whatever else runs (what the others hold shows as "out of memory", exit 2).
MemoryLimit memory_limit();

/// The most vertices a mesh can index (32-bit indices, one value kept for "none").
inline constexpr double kMaxVertices = 4294967295.0;

/// "18.6 GB", "640 MB", "12 kB", "512 bytes": decimal units, 3 significant digits.
std::string readable_bytes(double bytes);

/// "232 million", "1.31 billion", "35,400": a count for a message.
std::string readable_count(double count);

/// \brief Refuses an output estimated at `bytes` that would not fit in memory_limit().
/// \details `what` says what the value would make ("8 would make 232 million faces"); the
/// detail of the error adds the estimate and the limit ("(about 14.9 GB); at most 2.1 GB fit
/// in this process's limit (ulimit -v)").
/// \throws TooLarge naming `name` (the field as `Struct.key`) and `key`.
void require_memory(double bytes, std::string_view name, std::string_view key,
                    std::string_view what);

/// \brief Refuses a mesh of more than kMaxVertices vertices.
/// \throws TooLarge naming `name` and `key`: "`what`; a mesh indexes at most 4,294,967,295
/// (32-bit indices)".
void require_vertices(double vertices, std::string_view name, std::string_view key,
                      std::string_view what);

} // namespace colorsurf
