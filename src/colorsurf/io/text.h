// SPDX-License-Identifier: MIT
// Locale-independent, allocation-free text scanning and number formatting for the text formats.
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

namespace colorsurf::io
{

/// Walks a buffer line by line, counting line numbers from 1. Lines exclude '\n' and a trailing
/// '\r'.
class LineCursor
{
public:
    explicit LineCursor(std::string_view data)
        : data_(data)
    {
    }

    bool next(std::string_view& line)
    {
        if (pos_ >= data_.size())
            return false;
        const char* begin = data_.data() + pos_;
        const void* nl = std::memchr(begin, '\n', data_.size() - pos_);
        const std::size_t len = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - begin)
                                   : data_.size() - pos_;
        pos_ += len + (nl ? 1 : 0);
        ++line_no_;
        line = std::string_view(begin, len);
        if (!line.empty() && line.back() == '\r')
            line.remove_suffix(1);
        return true;
    }
    std::size_t line_no() const { return line_no_; } ///< number of the line last returned
    std::size_t offset() const { return pos_; }      ///< bytes consumed so far
    std::string_view rest() const { return data_.substr(pos_); }

private:
    std::string_view data_;
    std::size_t pos_ = 0;
    std::size_t line_no_ = 0;
};

inline bool is_separator(char c)
{
    return c == ' ' || c == '\t' || c == ',' || c == ';' || c == '\r' || c == '\f' || c == '\v';
}
inline bool is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Strips leading and trailing whitespace.
/// Splits off the first word of `line` (words are separated by runs of is_space()).
inline std::string_view take_word(std::string_view& line)
{
    std::size_t i = 0;
    while (i < line.size() && is_space(line[i]))
        ++i;
    std::size_t j = i;
    while (j < line.size() && !is_space(line[j]))
        ++j;
    const std::string_view word = line.substr(i, j - i);
    line.remove_prefix(j);
    return word;
}

/// The words of `line` into `out` (cleared first); returns how many.
inline std::size_t split_words(std::string_view line, std::vector<std::string_view>& out)
{
    out.clear();
    for (std::string_view word = take_word(line); !word.empty(); word = take_word(line))
        out.push_back(word);
    return out.size();
}

inline std::string_view trim(std::string_view s)
{
    while (!s.empty() && is_space(s.front()))
        s.remove_prefix(1);
    while (!s.empty() && is_space(s.back()))
        s.remove_suffix(1);
    return s;
}

/// True when `s` starts with `prefix`, ignoring ASCII case.
inline bool starts_with_nocase(std::string_view s, std::string_view prefix)
{
    if (s.size() < prefix.size())
        return false;
    for (std::size_t i = 0; i < prefix.size(); ++i)
    {
        char a = s[i], b = prefix[i];
        if (a >= 'A' && a <= 'Z')
            a = static_cast<char>(a - 'A' + 'a');
        if (b >= 'A' && b <= 'Z')
            b = static_cast<char>(b - 'A' + 'a');
        if (a != b)
            return false;
    }
    return true;
}

/// Result of split_numbers: how many numbers were read, or -1 when a token is not a number
/// (then `bad_token` is that token), or max + 1 when there were more than max.
struct NumberSplit
{
    int count = 0;
    std::string_view bad_token;
};

/// Reads up to `max` numbers separated by spaces, tabs, commas or semicolons.
/// Accepts what std::from_chars accepts plus a leading '+' (so "nan" and "inf" parse;
/// callers check finiteness). Never allocates.
///
/// `decimal_comma`: the European CSV convention ("1,5;2,5;3,5"), which the CSV-family reader
/// (ASC, XYZ, CSV) takes when the file's first data line holds a semicolon: a comma between two
/// digits is a decimal comma; any other comma (" 7 , 8 ; 9") still separates.
template <bool decimal_comma>
NumberSplit split_numbers_as(std::string_view line, double* out, int max)
{
    const char* p = line.data();
    const char* end = p + line.size();
    auto digit = [](char c) { return c >= '0' && c <= '9'; };
    auto separator_at = [&](const char* q)
    {
        if (!is_separator(*q))
            return false;
        if constexpr (decimal_comma)
            return !(*q == ',' && q > line.data() && q + 1 < end && digit(q[-1]) && digit(q[1]));
        else
            return true;
    };
    NumberSplit r;
    while (true)
    {
        while (p < end && separator_at(p))
            ++p;
        if (p == end)
            return r;
        const char* start = p;
        if (*p == '+')
            ++p;
        double v = 0;
        bool ok = false;
        const char* tok_end = p;
        if constexpr (!decimal_comma)
        {
            const auto [q, ec] = std::from_chars(p, end, v);
            tok_end = q;
            ok = ec == std::errc() && (q == end || separator_at(q));
        }
        else
        {
            while (tok_end < end && !separator_at(tok_end))
                ++tok_end;
            char buffer[64]; // a longer field is no number anyway
            const auto n = static_cast<std::size_t>(tok_end - p);
            if (n < sizeof buffer)
            {
                std::memcpy(buffer, p, n);
                std::replace(buffer, buffer + n, ',', '.');
                const auto [q, ec] = std::from_chars(buffer, buffer + n, v);
                ok = ec == std::errc() && q == buffer + n;
            }
        }
        if (!ok)
        {
            tok_end = start;
            while (tok_end < end && !separator_at(tok_end))
                ++tok_end;
            r.count = -1;
            r.bad_token = std::string_view(start, static_cast<std::size_t>(tok_end - start));
            return r;
        }
        p = tok_end;
        if (r.count == max)
        {
            r.count = max + 1;
            return r;
        }
        out[r.count++] = v;
    }
}

inline NumberSplit split_numbers(std::string_view line, double* out, int max,
                                 bool decimal_comma = false)
{
    return decimal_comma ? split_numbers_as<true>(line, out, max)
                         : split_numbers_as<false>(line, out, max);
}

/// Shortest text that reads back as exactly `v` (std::to_chars). `p` needs 32 bytes of room.
inline char* format_number(char* p, float v)
{
    return std::to_chars(p, p + 32, v).ptr;
}
inline char* format_number(char* p, double v)
{
    return std::to_chars(p, p + 32, v).ptr;
}
/// Integers: `p` needs 24 bytes of room.
inline char* format_number(char* p, std::uint64_t v)
{
    return std::to_chars(p, p + 24, v).ptr;
}
inline char* format_number(char* p, unsigned v)
{
    return std::to_chars(p, p + 24, v).ptr;
}
inline char* format_number(char* p, int v)
{
    return std::to_chars(p, p + 24, v).ptr;
}

/// An 8-bit color channel as a 0..1 float in text: the shortest text of float(c / 255), which
/// reads back to c exactly (OBJ and VRML store colors this way), formatted once for all 256.
struct UnitColorText
{
    std::array<std::array<char, 16>, 256> text{};
    std::array<std::uint8_t, 256> size{};

    UnitColorText()
    {
        for (unsigned c = 0; c < 256; ++c)
        {
            char* const start = text[c].data();
            const float v = static_cast<float>(c) / 255.0f;
            size[c] = static_cast<std::uint8_t>(
                std::to_chars(start, start + text[c].size(), v).ptr - start);
        }
    }
    char* put(char* p, std::uint8_t c) const
    {
        std::memcpy(p, text[c].data(), size[c]);
        return p + size[c];
    }
};

/// The table, built on first use.
inline const UnitColorText& unit_color_text()
{
    static const UnitColorText table;
    return table;
}

} // namespace colorsurf::io
