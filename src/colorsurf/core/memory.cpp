// SPDX-License-Identifier: MIT
#include "colorsurf/core/memory.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sys/resource.h>
#include <unistd.h>

namespace colorsurf
{

MemoryLimit memory_limit()
{
    MemoryLimit limit;
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    limit.bytes =
        pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : std::uint64_t(-1);
    for (const int resource : {RLIMIT_AS, RLIMIT_DATA})
    {
        rlimit r{};
        if (getrlimit(resource, &r) == 0 && r.rlim_cur != RLIM_INFINITY &&
            std::uint64_t(r.rlim_cur) < limit.bytes)
        {
            limit.bytes = std::uint64_t(r.rlim_cur);
            limit.process_limit = true;
        }
    }
    return limit;
}

namespace
{

std::string three_digits(double value, const char* unit)
{
    char text[64];
    std::snprintf(text, sizeof text, "%.3g %s", value, unit);
    return text;
}

// "4,294,967,295"
std::string grouped(std::uint64_t n)
{
    std::string digits = std::to_string(n);
    for (std::size_t at = digits.size(); at > 3; at -= 3)
        digits.insert(at - 3, ",");
    return digits;
}

} // namespace

std::string readable_bytes(double bytes)
{
    if (bytes >= 1e12)
        return three_digits(bytes / 1e12, "TB");
    if (bytes >= 1e9)
        return three_digits(bytes / 1e9, "GB");
    if (bytes >= 1e6)
        return three_digits(bytes / 1e6, "MB");
    if (bytes >= 1e3)
        return three_digits(bytes / 1e3, "kB");
    return three_digits(bytes, "bytes");
}

std::string readable_count(double count)
{
    if (count >= 1e12)
        return three_digits(count / 1e12, "trillion");
    if (count >= 1e9)
        return three_digits(count / 1e9, "billion");
    if (count >= 1e6)
        return three_digits(count / 1e6, "million");
    return grouped(static_cast<std::uint64_t>(std::max(0.0, count)));
}

void require_memory(double bytes, std::string_view name, std::string_view key,
                    std::string_view what)
{
    const MemoryLimit limit = memory_limit();
    if (!(bytes > double(limit.bytes)))
        return;
    throw TooLarge(name, key,
                   std::string(what) + " (about " + readable_bytes(bytes) + "); at most " +
                       readable_bytes(double(limit.bytes)) +
                       (limit.process_limit ? " fit in this process's limit (ulimit -v)"
                                            : " fit in this machine's memory"));
}

void require_vertices(double vertices, std::string_view name, std::string_view key,
                      std::string_view what)
{
    if (!(vertices > kMaxVertices))
        return;
    throw TooLarge(name, key,
                   std::string(what) + "; a mesh indexes at most " +
                       grouped(std::uint64_t(kMaxVertices)) + " vertices (32-bit indices)");
}

} // namespace colorsurf
