// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

namespace colorsurf
{

namespace
{
std::string locate(const std::filesystem::path& file, std::size_t line, const std::string& message)
{
    std::string where = file.string();
    if (line > 0)
    {
        where += ':';
        where += std::to_string(line);
    }
    where += ": ";
    where += message;
    return where;
}
} // namespace

ParseError::ParseError(const std::filesystem::path& file, std::size_t line,
                       const std::string& message)
    : Error(locate(file, line, message))
    , file_(file)
    , line_(line)
{
}

TooLarge::TooLarge(std::string_view name, std::string_view key, std::string detail)
    : InvalidParameter(std::string(name) + ": " + detail)
    , key_(key)
    , detail_(std::move(detail))
{
}

std::size_t line_of_offset(std::string_view text, std::size_t offset)
{
    const std::string_view before = text.substr(0, std::min(offset, text.size()));
    return 1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n'));
}

std::string excerpt(std::string_view text, std::size_t max_chars)
{
    while (!text.empty() && (text.back() == '\r' || text.back() == '\n'))
        text.remove_suffix(1);
    std::string out = "'";
    for (char c : text.substr(0, max_chars))
        out +=
            (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) ? '?' : c;
    if (text.size() > max_chars)
        out += "...";
    return out + "'";
}

std::string counted(std::size_t n, std::string_view noun)
{
    return std::to_string(n) + " " + std::string(noun) + (n == 1 ? "" : "s");
}

std::string readable_number(double value)
{
    if (std::isnan(value))
        return "nan";
    if (std::isinf(value))
        return value > 0 ? "infinity" : "-infinity";
    char buffer[32];
    const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
    return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

} // namespace colorsurf
