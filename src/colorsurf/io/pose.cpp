// SPDX-License-Identifier: MIT
#include "colorsurf/io/pose.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/transform.h"
#include "colorsurf/io/text.h"

#include <algorithm>
#include <cmath>

namespace colorsurf::io
{

namespace
{

/// A line without its comment, brackets as spaces.
std::string clean_line(std::string_view line)
{
    std::string out(line.substr(0, std::min(line.size(), line.find('#'))));
    for (char& c : out)
        if (c == '[' || c == ']' || c == '(' || c == ')' || c == '{' || c == '}')
            c = ' ';
    return out;
}

/// The pose of "tx ty tz qx qy qz qw".
Mat4d translation_quaternion(const double* v, const std::filesystem::path& source, std::size_t line)
{
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (!(q.norm() > 1e-12))
        throw ParseError(source, line,
                         "pose: the quaternion qx qy qz qw is zero (no rotation is 0 0 0 1)");
    return pose_matrix(Vec3d(v[0], v[1], v[2]), q);
}

/// Throws a ParseError when `pose` moves no scan (not finite, not affine, singular).
Mat4d checked(const Mat4d& pose, const std::filesystem::path& source, std::size_t line)
{
    try
    {
        check_affine(pose, "pose: the matrix");
    }
    catch (const InvalidParameter& e)
    {
        throw ParseError(source, line, e.what());
    }
    return pose;
}

bool names_match(std::string_view written, std::string_view wanted)
{
    auto last = [](std::string_view s)
    {
        const std::size_t slash = s.find_last_of("/\\");
        return slash == std::string_view::npos ? s : s.substr(slash + 1);
    };
    return written == wanted || last(written) == last(wanted);
}

struct Parsed
{
    std::vector<PoseEntry> entries;
    std::vector<double> numbers;
    std::size_t first_number_line = 0;
};

Parsed parse(std::string_view text, const std::filesystem::path& source)
{
    Parsed out;
    LineCursor cursor(text);
    std::string_view raw;
    while (cursor.next(raw))
    {
        const std::string line = clean_line(raw);
        std::string_view rest = line;
        std::string_view word = take_word(rest);
        if (word.empty())
            continue;
        const bool keyword =
            (word[0] >= 'a' && word[0] <= 'z') || (word[0] >= 'A' && word[0] <= 'Z');
        if (keyword && word != "nan" && word != "inf")
        {
            if (word == "camera")
                continue;
            if (word != "bmesh" && word != "mesh")
                throw ParseError(source, cursor.line_no(),
                                 "pose: expected numbers, or a Stanford .conf line \"bmesh NAME "
                                 "tx ty tz qx qy qz qw\", not \"" +
                                     excerpt(raw) + "\"");
            const std::string_view name = take_word(rest);
            double v[7];
            const NumberSplit s = split_numbers(rest, v, 7);
            if (name.empty() || s.count != 7)
                throw ParseError(source, cursor.line_no(),
                                 "pose: a .conf entry is \"" + std::string(word) +
                                     " NAME tx ty tz qx qy qz qw\" (a name and 7 numbers), not \"" +
                                     excerpt(raw) + "\"");
            if (!std::all_of(v, v + 7, [](double x) { return std::isfinite(x); }))
                throw ParseError(source, cursor.line_no(), "pose: a number is not finite");
            out.entries.push_back(
                {std::string(name), translation_quaternion(v, source, cursor.line_no())});
            continue;
        }
        double v[16];
        const NumberSplit s = split_numbers(line, v, 16);
        if (s.count < 0)
            throw ParseError(source, cursor.line_no(),
                             "pose: \"" + std::string(s.bad_token) + "\" is not a number");
        if (s.count > 16 || out.numbers.size() + static_cast<std::size_t>(s.count) > 16)
            throw ParseError(source, cursor.line_no(),
                             "pose: more than 16 numbers (a 4x4 matrix is 16)");
        for (int k = 0; k < s.count; ++k)
        {
            if (!std::isfinite(v[k]))
                throw ParseError(source, cursor.line_no(), "pose: a number is not finite");
            out.numbers.push_back(v[k]);
        }
        if (out.first_number_line == 0)
            out.first_number_line = cursor.line_no();
    }
    if (!out.entries.empty() && !out.numbers.empty())
        throw ParseError(source, out.first_number_line,
                         "pose: numbers outside a .conf entry (a file is a matrix or a .conf, "
                         "not both)");
    return out;
}

} // namespace

std::vector<PoseEntry> parse_pose_entries(std::string_view text,
                                          const std::filesystem::path& source)
{
    return parse(text, source).entries;
}

Mat4d parse_pose(std::string_view text, const std::filesystem::path& source, std::string_view entry)
{
    const Parsed p = parse(text, source);
    if (!p.entries.empty())
    {
        if (entry.empty() && p.entries.size() == 1)
            return p.entries.front().pose;
        std::string names;
        for (const PoseEntry& e : p.entries)
        {
            if (!entry.empty() && names_match(e.name, entry))
                return e.pose;
            names += (names.empty() ? "" : ", ") + e.name;
        }
        throw ParseError(source, 0,
                         entry.empty() ? "pose: the .conf has " + std::to_string(p.entries.size()) +
                                             " entries (" + names + "): say which scan"
                                       : "pose: no entry for \"" + std::string(entry) +
                                             "\" in the .conf (it has " + names + ")");
    }
    const std::size_t n = p.numbers.size();
    const std::size_t line = p.first_number_line;
    if (n == 7)
        return translation_quaternion(p.numbers.data(), source, line);
    if (n == 16 || n == 12)
    {
        Mat4d m = Mat4d::Identity();
        for (std::size_t k = 0; k < n; ++k)
            m(static_cast<Eigen::Index>(k / 4), static_cast<Eigen::Index>(k % 4)) = p.numbers[k];
        return checked(m, source, line);
    }
    throw ParseError(source, line,
                     "pose: expected a 4x4 matrix (16 numbers, row by row), a 3x4 one (12) or "
                     "tx ty tz qx qy qz qw (7), not " +
                         std::to_string(n) + " number" + (n == 1 ? "" : "s"));
}

Mat4d read_pose(const std::filesystem::path& path, std::string_view entry)
{
    const MappedFile file(path);
    return parse_pose(file.data(), path, entry);
}

Mat4d read_pose_of(const std::filesystem::path& path, const std::filesystem::path& scan)
{
    const MappedFile file(path);
    const bool several = parse_pose_entries(file.data(), path).size() > 1;
    return parse_pose(file.data(), path, several ? scan.string() : std::string());
}

std::string pose_to_text(const Mat4d& pose)
{
    std::string out;
    char buffer[40];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
        {
            out.append(buffer, format_number(buffer, pose(r, c)));
            out += c == 3 ? '\n' : ' ';
        }
    return out;
}

void write_pose(const Mat4d& pose, AtomicWriter& out)
{
    out.write(pose_to_text(pose));
}

} // namespace colorsurf::io
