// SPDX-License-Identifier: MIT
#include "colorsurf/core/scan_cloud.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

namespace colorsurf
{

std::string_view to_string(ScanMode mode)
{
    switch (mode)
    {
    case ScanMode::Translating:
        return "translating";
    case ScanMode::Rotating:
        return "rotating";
    case ScanMode::Unknown:
        break;
    }
    return "unknown";
}

ScanMode scan_mode_from_string(std::string_view text)
{
    if (text == "translating")
        return ScanMode::Translating;
    if (text == "rotating")
        return ScanMode::Rotating;
    if (text == "unknown")
        return ScanMode::Unknown;
    throw InvalidInput("scan mode must be translating, rotating or unknown, got '" +
                       std::string(text) + "'");
}

void validate(const ScanCloud& cloud)
{
    const std::size_t n = cloud.size();
    check_channel_sizes(cloud, "ScanCloud", "points");
    const auto& off = cloud.line_offsets;
    if (off.empty() || off.front() != 0)
        throw InvalidInput("ScanCloud.line_offsets must start with 0");
    if (off.back() != n)
        throw InvalidInput("ScanCloud.line_offsets ends at " + std::to_string(off.back()) +
                           ", expected the point count " + std::to_string(n));
    for (std::size_t k = 1; k < off.size(); ++k)
        if (off[k] < off[k - 1])
            throw InvalidInput("ScanCloud.line_offsets decreases at line " + std::to_string(k - 1));
    // Blocks of coordinates scanned as bits without a branch (a float is not finite when its
    // exponent bits are all set), searched only on failure.
    const std::size_t values = 3 * n;
    for (std::size_t begin = 0; begin < values; begin += 3 * 4096)
    {
        const std::size_t end = std::min(values, begin + 3 * 4096);
        const float* f = cloud.positions.data()->data();
        std::uint32_t bad = 0;
        for (std::size_t i = begin; i < end; ++i)
        {
            std::uint32_t bits;
            std::memcpy(&bits, f + i, sizeof bits);
            bad |= static_cast<std::uint32_t>((bits & 0x7F800000u) == 0x7F800000u);
        }
        if (bad == 0)
            continue;
        for (std::size_t i = begin / 3; i < end / 3; ++i)
            if (!cloud.positions[i].allFinite())
                throw InvalidInput("ScanCloud.positions[" + std::to_string(i) + "] is not finite");
    }
    if (!cloud.origin.allFinite())
        throw InvalidInput("ScanCloud.origin is not finite");
}

std::uint64_t grid_width(const ScanCloud& cloud, std::string_view written_as)
{
    std::uint64_t width = 0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        width = std::max<std::uint64_t>(width, end - begin);
        if (!cloud.has_sample_index())
            continue;
        for (std::size_t i = begin; i < end; ++i)
        {
            if (i > begin && cloud.sample_index[i] <= cloud.sample_index[i - 1])
                throw InvalidInput("ScanCloud.sample_index must increase along a line to be "
                                   "written as " +
                                   std::string(written_as) + "; line " + std::to_string(k) +
                                   " has " + std::to_string(cloud.sample_index[i]) + " after " +
                                   std::to_string(cloud.sample_index[i - 1]));
            width = std::max<std::uint64_t>(width, std::uint64_t{cloud.sample_index[i]} + 1);
        }
    }
    return width;
}

void require_indexable(std::uint64_t points, std::string_view what)
{
    if (points > kMaxCloudPoints)
        throw InvalidParameter(std::string(what) + " = " + std::to_string(points) +
                               " exceeds the " + std::to_string(kMaxCloudPoints) +
                               " points a ScanCloud can index");
}

ScanCloud select_points(const ScanCloud& cloud, const Keep& keep, SelectStats* stats)
{
    if (keep.size() != cloud.size())
        throw InvalidInput("mask has " + std::to_string(keep.size()) + " flags for " +
                           std::to_string(cloud.size()) + " points");
    std::vector<std::uint32_t> birth;
    birth.reserve(keep.count());
    std::vector<std::uint32_t> offsets{0};
    offsets.reserve(cloud.line_offsets.size());
    std::size_t removed_lines = 0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin; i < end; ++i)
            if (keep[i])
                birth.push_back(static_cast<std::uint32_t>(i));
        if (offsets.back() != birth.size())
            offsets.push_back(static_cast<std::uint32_t>(birth.size()));
        else
            removed_lines += end > begin;
    }

    ScanCloud out;
    out.mode = cloud.mode;
    out.origin = cloud.origin;
    gather_vertices(out, cloud, birth);
    out.line_offsets = std::move(offsets);
    if (cloud.has_line_breaks())
    {
        // A kept point carries the breaks of the points removed just before it on its line;
        // a break before a line's first kept point breaks nothing.
        for (std::size_t k = 0; k < out.line_count(); ++k)
        {
            const auto [begin, end] = out.line_range(k);
            out.line_break[begin] = 0;
            for (std::size_t j = begin + 1; j < end; ++j)
                for (std::uint32_t i = birth[j - 1] + 1; i < birth[j] && !out.line_break[j]; ++i)
                    out.line_break[j] = cloud.line_break[i];
        }
    }
    if (stats)
        *stats = {cloud.size() - birth.size(), removed_lines, std::move(birth)};
    return out;
}

Keep outside(const Selection& selection)
{
    Keep out(selection.size(), 0);
    for (std::size_t i = 0; i < selection.size(); ++i)
        out[i] = selection[i] ? 0 : 1;
    return out;
}

Keep inside(const Selection& selection)
{
    return Keep(selection.flags());
}

BBox bounding_box(const ScanCloud& cloud)
{
    BBox box;
    if (cloud.empty())
        return box;
    Eigen::Vector3f lo = cloud.positions.front(), hi = lo;
    for (const auto& p : cloud.positions)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    box.add(cloud.origin + lo.cast<double>());
    box.add(cloud.origin + hi.cast<double>());
    return box;
}

} // namespace colorsurf
