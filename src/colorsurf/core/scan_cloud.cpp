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
    auto check_channel = [n](std::size_t size, const char* name)
    {
        if (size != 0 && size != n)
            throw InvalidInput(std::string("ScanCloud.") + name + " has " + std::to_string(size) +
                               " values for " + std::to_string(n) + " points");
    };
    check_channel(cloud.colors.size(), "colors");
    check_channel(cloud.normals.size(), "normals");
    check_channel(cloud.intensity.size(), "intensity");
    check_channel(cloud.sample_index.size(), "sample_index");
    check_channel(cloud.line_break.size(), "line_break");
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

ScanCloud select_points(const ScanCloud& cloud, const Keep& mask, SelectStats* stats)
{
    if (mask.size() != cloud.size())
        throw InvalidInput("mask has " + std::to_string(mask.size()) + " flags for " +
                           std::to_string(cloud.size()) + " points");
    std::size_t kept = 0;
    for (auto flag : mask)
        kept += flag != 0;

    ScanCloud out;
    out.mode = cloud.mode;
    out.origin = cloud.origin;
    out.positions.reserve(kept);
    if (cloud.has_colors())
        out.colors.reserve(kept);
    if (cloud.has_normals())
        out.normals.reserve(kept);
    if (cloud.has_intensity())
        out.intensity.reserve(kept);
    if (cloud.has_sample_index())
        out.sample_index.reserve(kept);
    if (cloud.has_line_breaks())
        out.line_break.reserve(kept);
    out.line_offsets.reserve(cloud.line_offsets.size());

    std::size_t removed_lines = 0;
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        std::uint8_t pending_break = 0; // of removed points since the last kept one
        for (std::size_t i = begin; i < end; ++i)
        {
            if (!mask[i])
            {
                if (cloud.has_line_breaks())
                    pending_break |= cloud.line_break[i];
                continue;
            }
            if (cloud.has_line_breaks())
            {
                // A break before the line's first kept point breaks nothing.
                const bool first = out.line_offsets.back() == out.positions.size();
                out.line_break.push_back(first ? 0
                                               : std::uint8_t(pending_break | cloud.line_break[i]));
                pending_break = 0;
            }
            out.positions.push_back(cloud.positions[i]);
            if (cloud.has_colors())
                out.colors.push_back(cloud.colors[i]);
            if (cloud.has_normals())
                out.normals.push_back(cloud.normals[i]);
            if (cloud.has_intensity())
                out.intensity.push_back(cloud.intensity[i]);
            if (cloud.has_sample_index())
                out.sample_index.push_back(cloud.sample_index[i]);
        }
        if (out.line_offsets.back() == out.positions.size())
            removed_lines += end > begin;
        out.end_line();
    }
    if (stats)
        *stats = {cloud.size() - kept, removed_lines};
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
