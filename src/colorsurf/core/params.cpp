// SPDX-License-Identifier: MIT
#include "colorsurf/core/params.h"

namespace colorsurf
{

std::string describe_limits(const ParamInfo& info)
{
    const bool low = std::isfinite(info.min);
    const bool high = std::isfinite(info.max);
    std::string out = info.odd ? "odd, " : "";
    if (low && high)
        return out + "in " + (info.min_open ? "(" : "[") + readable_number(info.min) + ", " +
               readable_number(info.max) + (info.max_open ? ")" : "]");
    if (low)
        return out + (info.min_open ? "> " : ">= ") + readable_number(info.min);
    if (high)
        return out + (info.max_open ? "< " : "<= ") + readable_number(info.max);
    return out + "finite";
}

bool within_limits(const ParamInfo& info, double value)
{
    if (!std::isfinite(value))
        return false;
    if (info.min_open ? !(value > info.min) : !(value >= info.min))
        return false;
    if (info.max_open ? !(value < info.max) : !(value <= info.max))
        return false;
    return !info.odd || std::fmod(value, 2.0) == 1.0;
}

void check_limits(const ParamInfo& info, double value, std::string_view name)
{
    if (!within_limits(info, value))
        throw InvalidParameter(std::string(name) + " must be " + describe_limits(info) + ", not " +
                               readable_number(value));
}

} // namespace colorsurf
