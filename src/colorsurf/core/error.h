// SPDX-License-Identifier: MIT
// The exceptions colorsurf throws. The library throws only these; front-ends catch them once.
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace colorsurf
{

/// Base of every error the library reports to a user.
class Error : public std::runtime_error
{
public:
    using std::runtime_error::runtime_error;
};

/// A violated precondition: bad parameters or data an algorithm cannot work on.
/// Messages name `Struct.field` and the value.
class InvalidInput : public Error
{
public:
    using Error::Error;
};

/// A parameter outside its limits, or a value the data cannot take (a line index beyond the
/// scan's lines). what() names the parameter as the user gave it (`--window`, `smooth.window`,
/// `SmoothParams.window` from the library); fronts report it as a usage error (CLI: exit 1).
class InvalidParameter : public InvalidInput
{
public:
    using InvalidInput::InvalidInput;
};

/// A parameter whose value would make more than this machine can hold (subdivide's steps, fit's
/// columns, compare's samples), refused before the work by its estimate (core/memory.h).
/// what() is "NAME: DETAIL", NAME the field as `Struct.key` until a front names it as the user
/// typed it (`--steps` on the command line, `subdivide.steps` in a pipeline file) with named().
class TooLarge : public InvalidParameter
{
public:
    TooLarge(std::string_view name, std::string_view key, std::string detail);
    /// The field's key ("steps"), as ParamInfo::key spells it.
    const std::string& key() const { return key_; }
    /// What the value would make and what fits ("8 would make 232 million faces ...").
    const std::string& detail() const { return detail_; }
    /// The same error, the field named `name`.
    TooLarge named(std::string_view name) const { return TooLarge(name, key_, detail_); }

private:
    std::string key_, detail_;
};

/// A malformed file. what() is "path:line: message" (or "path: message" when line is 0,
/// as in binary files, where the message names the element instead).
class ParseError : public Error
{
public:
    ParseError(const std::filesystem::path& file, std::size_t line, const std::string& message);
    const std::filesystem::path& file() const { return file_; }
    std::size_t line() const { return line_; }

private:
    std::filesystem::path file_;
    std::size_t line_ = 0;
};

/// A file that cannot be opened, read, written or renamed (carries strerror text).
class IoError : public Error
{
public:
    using Error::Error;
};

/// Thrown when a Progress was cancelled; work stops at a consistent state.
class Cancelled : public Error
{
public:
    Cancelled()
        : Error("cancelled")
    {
    }
};

/// Up to `max_chars` of `text` in quotes, for messages ("got '1 2 oops'").
std::string excerpt(std::string_view text, std::size_t max_chars = 60);

/// The 1-based line of byte `offset` in `text` (for parsers that report byte offsets, such as
/// nlohmann::json's parse errors).
std::size_t line_of_offset(std::string_view text, std::size_t offset);

/// A number for a message: the shortest text that reads back as `value` ("0.5", "1e-09"),
/// "infinity" or "nan"; std::to_string's six fixed decimals would print 1e-9 as 0.000000.
std::string readable_number(double value);

/// "1 scan line", "2 scan lines": a count and a noun that takes a plain "s".
std::string counted(std::size_t n, std::string_view noun);

} // namespace colorsurf
