// SPDX-License-Identifier: MIT
// PCD (Point Cloud Library) reader and writer (SPEC §1).
#include "colorsurf/io/pcd.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/text.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressBytes = std::size_t{1} << 20;
constexpr std::size_t kProgressPoints = std::size_t{1} << 16;
constexpr std::uint64_t kMaxPoints = std::numeric_limits<std::uint32_t>::max();
/// Largest point record accepted; real ones are well under 1 KB (FPFH descriptors are 132 bytes).
constexpr std::uint64_t kMaxStride = std::uint64_t{1} << 30;
/// An LZF back-reference of 3 bytes expands to at most 264 bytes, so no valid stream decompresses
/// to more than 88 times its size: a bigger claim is rejected before anything is allocated.
constexpr std::uint64_t kMaxLzfRatio = 88;
/// The first line of every PCD colorsurf writes. It tells the reader that the VIEWPOINT
/// translation is ScanCloud::origin, not a sensor position (see write_pcd).
constexpr std::string_view kSignature = "# .PCD v0.7 - Point Cloud Data file format (colorsurf)";

enum class DataKind
{
    Ascii,
    Binary,
    Compressed,
};

struct Field
{
    std::string_view name;
    char type = 'F';   // I, U or F
    unsigned size = 4; // bytes: 1, 2, 4 or 8
    std::uint64_t count = 1;
    std::uint64_t offset = 0; // bytes from the start of a point record
    std::uint64_t value = 0;  // index of its first value on an ascii line
};

struct Header
{
    std::vector<Field> fields;
    std::size_t fields_line = 0, size_line = 0, type_line = 0, count_line = 0;
    std::size_t width_line = 0, height_line = 0, points_line = 0, viewpoint_line = 0, data_line = 0;
    std::uint64_t width = 0, height = 1, points = 0;
    double viewpoint[7] = {0, 0, 0, 1, 0, 0, 0}; // tx ty tz qw qx qy qz
    DataKind kind = DataKind::Ascii;
    bool by_colorsurf = false;   // the first line is kSignature
    std::size_t data_offset = 0; // first byte after the DATA line
    std::uint64_t stride = 0;    // bytes per point record
    std::uint64_t values = 0;    // numbers per ascii line
};

bool equals_nocase(std::string_view a, std::string_view b)
{
    return a.size() == b.size() && starts_with_nocase(a, b);
}

void split_tokens(std::string_view line, std::vector<std::string_view>& out)
{
    out.clear();
    std::size_t i = 0;
    while (true)
    {
        while (i < line.size() && is_space(line[i]))
            ++i;
        if (i == line.size())
            return;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i]))
            ++i;
        out.push_back(line.substr(start, i - start));
    }
}

bool parse_uint(std::string_view token, std::uint64_t& value)
{
    const char* end = token.data() + token.size();
    const auto [p, ec] = std::from_chars(token.data(), end, value);
    return ec == std::errc() && p == end;
}

int find_field(const Header& h, std::string_view name)
{
    for (std::size_t f = 0; f < h.fields.size(); ++f)
        if (h.fields[f].name == name)
            return static_cast<int>(f);
    return -1;
}

template <class T>
T load(const char* p)
{
    T v;
    if constexpr (std::endian::native == std::endian::little)
    {
        std::memcpy(&v, p, sizeof v);
    }
    else
    {
        // PCD binary is written little-endian by every known producer (x86 and ARM PCL).
        char bytes[sizeof v];
        for (std::size_t k = 0; k < sizeof v; ++k)
            bytes[k] = p[sizeof v - 1 - k];
        std::memcpy(&v, bytes, sizeof v);
    }
    return v;
}

template <class T>
void store(char* p, T v)
{
    if constexpr (std::endian::native == std::endian::little)
    {
        std::memcpy(p, &v, sizeof v);
    }
    else
    {
        char bytes[sizeof v];
        std::memcpy(bytes, &v, sizeof v);
        for (std::size_t k = 0; k < sizeof v; ++k)
            p[k] = bytes[sizeof v - 1 - k];
    }
}

double load_number(const char* p, const Field& f)
{
    switch (f.type)
    {
    case 'F':
        return f.size == 4 ? double{load<float>(p)} : load<double>(p);
    case 'I':
        switch (f.size)
        {
        case 1:
            return load<std::int8_t>(p);
        case 2:
            return load<std::int16_t>(p);
        case 4:
            return load<std::int32_t>(p);
        default:
            return static_cast<double>(load<std::int64_t>(p));
        }
    default:
        switch (f.size)
        {
        case 1:
            return load<std::uint8_t>(p);
        case 2:
            return load<std::uint16_t>(p);
        case 4:
            return load<std::uint32_t>(p);
        default:
            return static_cast<double>(load<std::uint64_t>(p));
        }
    }
}

/// liblzf decompression (the codec of PCL's binary_compressed). Every read and write is bounds
/// checked: the stream comes from an untrusted file.
void lzf_decompress(const unsigned char* in, std::size_t in_size, unsigned char* out,
                    std::size_t out_size, const std::filesystem::path& source)
{
    auto corrupt = [&](std::size_t at, const char* what)
    {
        throw ParseError(source, 0,
                         "binary_compressed data: corrupt LZF stream at byte " +
                             std::to_string(at) + " (" + what + ")");
    };
    std::size_t ip = 0, op = 0;
    while (ip < in_size)
    {
        const std::size_t token = ip;
        const std::size_t ctrl = in[ip++];
        if (ctrl < 32)
        {
            const std::size_t len = ctrl + 1;
            if (len > in_size - ip)
                corrupt(token, "literal run past the end of the input");
            if (len > out_size - op)
                corrupt(token, "output longer than the uncompressed size");
            std::memcpy(out + op, in + ip, len);
            ip += len;
            op += len;
        }
        else
        {
            std::size_t len = ctrl >> 5;
            if (len == 7)
            {
                if (ip >= in_size)
                    corrupt(token, "back-reference cut short");
                len += in[ip++];
            }
            if (ip >= in_size)
                corrupt(token, "back-reference cut short");
            const std::size_t distance = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
            len += 2;
            if (distance > op)
                corrupt(token, "back-reference before the start of the output");
            if (len > out_size - op)
                corrupt(token, "output longer than the uncompressed size");
            // Byte by byte: the source may overlap the bytes being written (runs).
            const unsigned char* ref = out + op - distance;
            for (std::size_t k = 0; k < len; ++k)
                out[op + k] = ref[k];
            op += len;
        }
    }
    if (op != out_size)
        throw ParseError(source, 0,
                         "binary_compressed data: decompresses to " + std::to_string(op) +
                             " bytes, expected " + std::to_string(out_size));
}

class PcdReader
{
public:
    PcdReader(std::string_view data, const std::filesystem::path& source,
              const ReadOptions& options, Diagnostics* diagnostics)
        : data_(data)
        , source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
    {
    }

    const std::optional<Viewpoint>& viewpoint() const { return viewpoint_; }

    ScanCloud run()
    {
        if (data_.find_first_not_of(" \t\r\n\f\v") == std::string_view::npos)
        {
            warn(diagnostics_, source_.string() + ": empty PCD file, no points");
            return {};
        }
        read_header();
        check_header();
        prepare();
        switch (h_.kind)
        {
        case DataKind::Ascii:
            read_ascii();
            break;
        case DataKind::Binary:
            read_binary();
            break;
        case DataKind::Compressed:
            read_compressed();
            break;
        }
        finish();
        return std::move(cloud_);
    }

private:
    [[noreturn]] void fail(std::size_t line_no, const std::string& message) const
    {
        throw ParseError(source_, line_no, message);
    }

    // ---- header ---------------------------------------------------------------------------

    void read_header()
    {
        LineCursor cursor(data_);
        std::string_view line;
        std::vector<std::string_view> tok;
        bool have_size = false, have_type = false, have_count = false, have_width = false,
             have_points = false;
        std::vector<unsigned> sizes;
        std::vector<char> types;
        std::vector<std::uint64_t> counts;
        while (true)
        {
            if (!cursor.next(line))
                fail(cursor.line_no() + 1,
                     "expected a DATA line ending the header, got the end of the file");
            const std::string_view t = trim(line);
            if (cursor.line_no() == 1 && t == kSignature)
                h_.by_colorsurf = true;
            if (t.empty() || t.front() == '#')
                continue;
            split_tokens(t, tok);
            const std::string_view key = tok[0];
            const std::size_t n = tok.size() - 1;
            const std::size_t no = cursor.line_no();
            auto reject = [&](const std::string& expected)
            { fail(no, "expected " + expected + ", got " + excerpt(line)); };
            if (equals_nocase(key, "VERSION"))
                continue; // 0.5 .. 0.7 differ only in what the other lines may hold
            if (equals_nocase(key, "FIELDS") || equals_nocase(key, "COLUMNS"))
            {
                if (n == 0)
                    reject("FIELDS followed by field names");
                h_.fields.assign(n, Field{});
                for (std::size_t f = 0; f < n; ++f)
                    h_.fields[f].name = tok[f + 1];
                h_.fields_line = no;
            }
            else if (equals_nocase(key, "SIZE"))
            {
                sizes.clear();
                for (std::size_t f = 1; f <= n; ++f)
                {
                    std::uint64_t s = 0;
                    if (!parse_uint(tok[f], s) || (s != 1 && s != 2 && s != 4 && s != 8))
                        reject("sizes of 1, 2, 4 or 8 bytes");
                    sizes.push_back(static_cast<unsigned>(s));
                }
                have_size = true;
                h_.size_line = no;
            }
            else if (equals_nocase(key, "TYPE"))
            {
                types.clear();
                for (std::size_t f = 1; f <= n; ++f)
                {
                    const std::string_view ty = tok[f];
                    if (ty.size() != 1 || (ty[0] != 'I' && ty[0] != 'U' && ty[0] != 'F' &&
                                           ty[0] != 'i' && ty[0] != 'u' && ty[0] != 'f'))
                        reject("types I, U or F");
                    types.push_back(static_cast<char>(ty[0] & ~0x20));
                }
                have_type = true;
                h_.type_line = no;
            }
            else if (equals_nocase(key, "COUNT"))
            {
                counts.clear();
                for (std::size_t f = 1; f <= n; ++f)
                {
                    std::uint64_t c = 0;
                    if (!parse_uint(tok[f], c) || c == 0 || c > kMaxStride)
                        reject("counts of at least 1");
                    counts.push_back(c);
                }
                have_count = true;
                h_.count_line = no;
            }
            else if (equals_nocase(key, "WIDTH") || equals_nocase(key, "HEIGHT") ||
                     equals_nocase(key, "POINTS"))
            {
                std::uint64_t v = 0;
                if (n != 1 || !parse_uint(tok[1], v) || v > kMaxPoints)
                    reject(std::string(key) + " and one whole number up to 4294967295");
                if (equals_nocase(key, "WIDTH"))
                {
                    h_.width = v;
                    h_.width_line = no;
                    have_width = true;
                }
                else if (equals_nocase(key, "HEIGHT"))
                {
                    h_.height = v;
                    h_.height_line = no;
                }
                else
                {
                    h_.points = v;
                    h_.points_line = no;
                    have_points = true;
                }
            }
            else if (equals_nocase(key, "VIEWPOINT"))
            {
                const NumberSplit s = split_numbers(t.substr(key.size()), h_.viewpoint, 7);
                bool finite = s.count == 7;
                for (int k = 0; finite && k < 7; ++k)
                    finite = std::isfinite(h_.viewpoint[k]);
                if (!finite)
                    reject("VIEWPOINT tx ty tz qw qx qy qz (7 numbers)");
                h_.viewpoint_line = no;
                viewpoint_text_ = line;
            }
            else if (equals_nocase(key, "DATA"))
            {
                if (n == 1 && equals_nocase(tok[1], "ascii"))
                    h_.kind = DataKind::Ascii;
                else if (n == 1 && equals_nocase(tok[1], "binary"))
                    h_.kind = DataKind::Binary;
                else if (n == 1 && equals_nocase(tok[1], "binary_compressed"))
                    h_.kind = DataKind::Compressed;
                else
                    reject("DATA ascii, binary or binary_compressed");
                h_.data_line = no;
                h_.data_offset = cursor.offset();
                break;
            }
            else
            {
                reject("a PCD header line (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, "
                       "VIEWPOINT, POINTS or DATA)");
            }
        }

        const std::size_t nf = h_.fields.size();
        auto missing = [&](const char* key)
        { fail(h_.data_line, std::string("expected a ") + key + " line before DATA"); };
        if (nf == 0)
            missing("FIELDS");
        if (!have_size)
            missing("SIZE");
        if (!have_type)
            missing("TYPE");
        if (!have_width)
            missing("WIDTH");
        auto mismatch = [&](std::size_t line_no, const char* key, std::size_t got)
        {
            fail(line_no, "expected " + std::to_string(nf) + " " + key +
                              " values (one per field in FIELDS, line " +
                              std::to_string(h_.fields_line) + "), got " + std::to_string(got));
        };
        if (sizes.size() != nf)
            mismatch(h_.size_line, "SIZE", sizes.size());
        if (types.size() != nf)
            mismatch(h_.type_line, "TYPE", types.size());
        if (have_count && counts.size() != nf)
            mismatch(h_.count_line, "COUNT", counts.size());
        std::uint64_t offset = 0, value = 0;
        for (std::size_t f = 0; f < nf; ++f)
        {
            Field& field = h_.fields[f];
            field.size = sizes[f];
            field.type = types[f];
            field.count = have_count ? counts[f] : 1;
            if (field.type == 'F' && field.size != 4 && field.size != 8)
                fail(h_.type_line, "expected TYPE F fields of SIZE 4 or 8, got F with SIZE " +
                                       std::to_string(field.size) + " for field '" +
                                       std::string(field.name) + "'");
            field.offset = offset;
            field.value = value;
            offset += field.size * field.count;
            value += field.count;
            if (offset > kMaxStride)
                fail(have_count ? h_.count_line : h_.size_line,
                     "expected a point record of at most " + std::to_string(kMaxStride) +
                         " bytes, got more");
        }
        h_.stride = offset;
        h_.values = value;
        if (h_.width * h_.height > kMaxPoints)
            fail(h_.height_line ? h_.height_line : h_.width_line,
                 "expected WIDTH x HEIGHT of at most 4294967295 points, got " +
                     std::to_string(h_.width * h_.height));
        if (!have_points)
            h_.points = h_.width * h_.height;
        else if (h_.points != h_.width * h_.height)
            fail(h_.points_line,
                 "expected POINTS = WIDTH x HEIGHT = " + std::to_string(h_.width * h_.height) +
                     ", got " + std::to_string(h_.points));
    }

    void check_header()
    {
        for (const char* axis : {"x", "y", "z"})
        {
            const int f = find_field(h_, axis);
            if (f < 0)
                fail(h_.fields_line,
                     std::string("expected fields x, y and z, found no '") + axis + "'");
            const Field& field = h_.fields[static_cast<std::size_t>(f)];
            if (field.type != 'F' || field.count != 1)
                fail(field.type != 'F' ? h_.type_line : h_.count_line,
                     std::string("expected field '") + axis + "' of TYPE F and COUNT 1");
        }
        x_ = find_field(h_, "x");
        y_ = find_field(h_, "y");
        z_ = find_field(h_, "z");
        rgb_ = find_field(h_, "rgb");
        if (rgb_ < 0)
            rgb_ = find_field(h_, "rgba");
        if (rgb_ >= 0 && (field(rgb_).size != 4 || field(rgb_).count != 1))
            fail(field(rgb_).size != 4 ? h_.size_line : h_.count_line,
                 "expected field '" + std::string(field(rgb_).name) +
                     "' of SIZE 4 and COUNT 1 (packed 0xAARRGGBB)");
        intensity_ = find_field(h_, "intensity");
        normal_[0] = find_field(h_, "normal_x");
        normal_[1] = find_field(h_, "normal_y");
        normal_[2] = find_field(h_, "normal_z");
        const int normal_fields = (normal_[0] >= 0) + (normal_[1] >= 0) + (normal_[2] >= 0);
        if (normal_fields > 0 && normal_fields < 3)
        {
            warn(diagnostics_,
                 source_.string() + ":" + std::to_string(h_.fields_line) +
                     ": normals ignored: not all of normal_x, normal_y, normal_z present");
            normal_[0] = normal_[1] = normal_[2] = -1;
        }

        const double* vp = h_.viewpoint;
        const Eigen::Quaterniond q(vp[3], vp[4], vp[5], vp[6]);
        const double norm = q.norm();
        if (!(norm > 1e-12) || !std::isfinite(norm))
            fail(h_.viewpoint_line,
                 "expected a VIEWPOINT rotation quaternion qw qx qy qz of non-zero "
                 "length, got " +
                     excerpt(viewpoint_text_));
        rotation_ = q.normalized().toRotationMatrix();
        rotated_ = rotation_ != Eigen::Matrix3d::Identity();
        translation_ = Vec3d(vp[0], vp[1], vp[2]);
        const bool posed = rotated_ || translation_ != Vec3d::Zero();
        // colorsurf stores its global shift as the VIEWPOINT translation: that is where its
        // points belong, not a sensor pose.
        const bool shift = h_.by_colorsurf && !rotated_;
        if (posed && !shift)
            viewpoint_ = Viewpoint{translation_, q.normalized(), options_.apply_viewpoint};
        if (!shift && !options_.apply_viewpoint)
        {
            // Points as stored (PCL and CloudCompare keep them so); the pose is only reported.
            rotation_.setIdentity();
            rotated_ = false;
            translation_.setZero();
        }
    }

    const Field& field(int f) const { return h_.fields[static_cast<std::size_t>(f)]; }

    void prepare()
    {
        organized_ = h_.height > 1;
        // A float file translated by its VIEWPOINT (colorsurf writes the global shift there) keeps
        // its floats as they are, with the translation as ScanCloud::origin: adding it in double
        // and shifting again would round them.
        if (options_.shift_large_coordinates && translation_ != Vec3d::Zero() &&
            field(x_).size == 4 && field(y_).size == 4 && field(z_).size == 4)
        {
            cloud_.origin = translation_;
            viewpoint_is_origin_ = true;
        }
        frame_.emplace(cloud_, options_.shift_large_coordinates && !viewpoint_is_origin_);
    }

    /// Room for `expected` points, but never more than `room` (what the data can hold), so a
    /// header claiming billions of points allocates nothing before the data proves it.
    void reserve(std::uint64_t expected, std::uint64_t room)
    {
        const auto n = static_cast<std::size_t>(std::min(expected, room));
        cloud_.positions.reserve(n);
        if (rgb_ >= 0)
            cloud_.colors.reserve(n);
        if (intensity_ >= 0)
            cloud_.intensity.reserve(n);
        if (normal_[0] >= 0)
            cloud_.normals.reserve(n);
        if (organized_)
            cloud_.sample_index.reserve(n);
    }

    // ---- points ---------------------------------------------------------------------------

    /// One decoded record. Returns false when it must be reported as bad (message in why_).
    struct Record
    {
        double x, y, z;
        std::uint32_t rgb = 0;
        double intensity = 0;
        double normal[3] = {0, 0, 0};
    };

    /// Advances the grid position by one sample (kept or not).
    void advance()
    {
        if (++column_ == h_.width)
        {
            column_ = 0;
            cloud_.end_line();
        }
    }

    enum class Verdict
    {
        Kept,
        Missing,
        Bad,
    };

    Verdict add(const Record& r, const char*& why)
    {
        if (std::isnan(r.x) || std::isnan(r.y) || std::isnan(r.z))
        {
            ++nan_points_;
            advance();
            return Verdict::Missing;
        }
        if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z))
        {
            why = "an infinite coordinate (expected finite or NaN)";
            advance();
            return Verdict::Bad;
        }
        Vec3d p(r.x, r.y, r.z);
        if (rotated_)
            p = rotation_ * p;
        if (!viewpoint_is_origin_)
            p += translation_;
        // Beyond FLT_MAX or below float's smallest (it would be 0): a value float cannot hold.
        if (viewpoint_is_origin_ ? !(float_holds(p.x()) && float_holds(p.y()) && float_holds(p.z()))
                                 : !frame_->fits(p.x(), p.y(), p.z()))
        {
            why = "coordinates outside the float range";
            advance();
            return Verdict::Bad;
        }
        const Vec3f local =
            viewpoint_is_origin_ ? Vec3f(p.cast<float>()) : (*frame_)(p.x(), p.y(), p.z());
        cloud_.positions.push_back(local);
        if (rgb_ >= 0)
            cloud_.colors.push_back({static_cast<std::uint8_t>(r.rgb >> 16),
                                     static_cast<std::uint8_t>(r.rgb >> 8),
                                     static_cast<std::uint8_t>(r.rgb)});
        if (intensity_ >= 0)
        {
            float v = static_cast<float>(r.intensity);
            if (!std::isfinite(v))
            {
                v = 0;
                ++sanitized_;
            }
            cloud_.intensity.push_back(v);
        }
        if (normal_[0] >= 0)
        {
            Vec3d n(r.normal[0], r.normal[1], r.normal[2]);
            if (rotated_)
                n = rotation_ * n;
            Vec3f nf = n.cast<float>();
            if (!nf.allFinite())
            {
                nf = Vec3f::Zero();
                ++sanitized_;
            }
            cloud_.normals.push_back(nf);
        }
        if (organized_)
            cloud_.sample_index.push_back(static_cast<std::uint32_t>(column_));
        advance();
        return Verdict::Kept;
    }

    /// Bad record: fatal unless lenient; when lenient the sample is a gap, so the columns of the
    /// following points stay right.
    void bad(std::size_t line_no, const std::string& message)
    {
        if (!options_.lenient)
            fail(line_no, message);
        if (diagnostics_)
            diagnostics_->skip(ParseError(source_, line_no, message).what());
    }

    void read_ascii()
    {
        LineCursor cursor(data_.substr(h_.data_offset));
        const std::size_t first_line = h_.data_line;
        const std::uint64_t room = cursor.rest().size() / (2 * h_.values) + 1;
        reserve(h_.points, room);
        if (h_.points > 0 && h_.values > cursor.rest().size())
            fail(first_line + 1, "expected " + std::to_string(h_.points) + " points of " +
                                     std::to_string(h_.values) +
                                     " values each, got too little data for one");
        std::vector<double> v(h_.points > 0 ? h_.values : 0);
        const int max = static_cast<int>(std::min<std::uint64_t>(h_.values, 1u << 30));
        const std::string expected = "expected " + std::to_string(h_.values) +
                                     " numbers per point (FIELDS with their COUNT), got ";
        std::string_view line;
        std::uint64_t done = 0;
        std::size_t next_report = kProgressBytes;
        while (done < h_.points)
        {
            if (!cursor.next(line))
                fail(first_line + cursor.line_no() + 1,
                     "expected " + std::to_string(h_.points) + " points (POINTS, line " +
                         std::to_string(h_.points_line ? h_.points_line : h_.width_line) +
                         "), got " + std::to_string(done));
            if (trim(line).empty())
                continue;
            const std::size_t line_no = first_line + cursor.line_no();
            if (cursor.offset() >= next_report)
            {
                report(options_.progress, "read pcd", h_.data_offset + cursor.offset(),
                       data_.size());
                next_report = cursor.offset() + kProgressBytes;
            }
            ++done;
            const NumberSplit s = split_numbers(line, v.data(), max);
            if (s.count < 0 || static_cast<std::uint64_t>(s.count) != h_.values)
            {
                bad(line_no, expected + excerpt(line));
                advance();
                continue;
            }
            Record r{v[field(x_).value], v[field(y_).value], v[field(z_).value]};
            if (rgb_ >= 0 && !ascii_rgb(v[field(rgb_).value], field(rgb_).type, r.rgb))
            {
                bad(line_no, "expected a packed color (an integer 0..4294967295 or a float) for '" +
                                 std::string(field(rgb_).name) + "', got " + excerpt(line));
                advance();
                continue;
            }
            if (intensity_ >= 0)
                r.intensity = v[field(intensity_).value];
            if (normal_[0] >= 0)
                for (int k = 0; k < 3; ++k)
                    r.normal[k] = v[field(normal_[k]).value];
            const char* why = nullptr;
            if (add(r, why) == Verdict::Bad)
                bad(line_no, std::string("expected finite coordinates, got ") + why + " in " +
                                 excerpt(line));
        }
        std::size_t extra = 0;
        while (cursor.next(line))
            extra += !trim(line).empty();
        if (extra > 0)
            warn(diagnostics_, source_.string() + ":" +
                                   std::to_string(first_line + cursor.line_no()) + ": " +
                                   std::to_string(extra) + " lines after the last point ignored");
    }

    /// PCL writes packed colors in ascii as the uint32 even for TYPE F, because opaque colors are
    /// NaN as floats; a non-integral value is the float itself, reinterpreted.
    static bool ascii_rgb(double v, char type, std::uint32_t& rgb)
    {
        if (v >= 0 && v <= 4294967295.0 && v == std::floor(v))
        {
            rgb = static_cast<std::uint32_t>(v);
            return true;
        }
        if (type != 'F')
            return false;
        rgb = std::bit_cast<std::uint32_t>(static_cast<float>(v));
        return true;
    }

    double load_coordinate(const char* p, std::size_t f) const
    {
        return h_.fields[f].size == 4 ? double{load<float>(p)} : load<double>(p);
    }

    /// Decodes points from per-field base pointers and strides: binary is a record per point
    /// (stride = record size), binary_compressed a block per field (stride = field size).
    void decode(const char* const* base, const std::uint64_t* step, std::uint64_t points)
    {
        reserve(points, points);
        const bool has_rgb = rgb_ >= 0, has_intensity = intensity_ >= 0,
                   has_normals = normal_[0] >= 0;
        const std::size_t fx = static_cast<std::size_t>(x_), fy = static_cast<std::size_t>(y_),
                          fz = static_cast<std::size_t>(z_);
        const std::uint64_t report_every = std::max<std::uint64_t>(1, kProgressBytes / h_.stride);
        std::uint64_t countdown = report_every;
        for (std::uint64_t i = 0; i < points; ++i)
        {
            if (--countdown == 0)
            {
                countdown = report_every;
                report(options_.progress, "read pcd", static_cast<std::size_t>(i * h_.stride),
                       static_cast<std::size_t>(points * h_.stride));
            }
            Record r;
            r.x = load_coordinate(base[fx] + i * step[fx], fx);
            r.y = load_coordinate(base[fy] + i * step[fy], fy);
            r.z = load_coordinate(base[fz] + i * step[fz], fz);
            if (has_rgb)
                r.rgb = load<std::uint32_t>(base[rgb_] + i * step[rgb_]);
            if (has_intensity)
                r.intensity =
                    load_number(base[intensity_] + i * step[intensity_], field(intensity_));
            if (has_normals)
                for (int k = 0; k < 3; ++k)
                    r.normal[k] =
                        load_number(base[normal_[k]] + i * step[normal_[k]], field(normal_[k]));
            const char* why = nullptr;
            if (add(r, why) == Verdict::Bad)
                bad(0, "point " + std::to_string(i) + ": " + why);
        }
    }

    /// Bytes after the header, for binary data.
    std::string_view body() const { return data_.substr(h_.data_offset); }

    void read_binary()
    {
        const std::string_view bytes = body();
        std::uint64_t needed = h_.points * h_.stride;
        std::uint64_t points = h_.points;
        if (bytes.size() < needed)
        {
            // Fatal, or with --lenient the complete points are kept.
            points = bytes.size() / h_.stride;
            bad(0, "point " + std::to_string(points) + ": binary data ends after " +
                       std::to_string(bytes.size()) + " bytes, expected " + std::to_string(needed) +
                       " (" + std::to_string(h_.points) + " points x " + std::to_string(h_.stride) +
                       " bytes); the complete points before it are kept");
            needed = points * h_.stride;
        }
        // Older PCL versions stretch the file to a page beyond the data (lseek + a zero byte),
        // so zero bytes after the points are padding; anything else may be a wrong header.
        const std::string_view rest = bytes.substr(needed);
        if (rest.find_first_not_of('\0') != std::string_view::npos)
            warn(diagnostics_, source_.string() + ": " + std::to_string(rest.size()) +
                                   " bytes after the last point ignored");
        std::vector<const char*> base(h_.fields.size());
        std::vector<std::uint64_t> step(h_.fields.size(), h_.stride);
        for (std::size_t f = 0; f < base.size(); ++f)
            base[f] = bytes.data() + h_.fields[f].offset;
        decode(base.data(), step.data(), points);
    }

    void read_compressed()
    {
        const std::string_view bytes = body();
        if (bytes.size() < 8)
        {
            if (h_.points == 0)
                return;
            fail(0, "binary_compressed data: expected the 8-byte size header, got " +
                        std::to_string(bytes.size()) + " bytes");
        }
        const std::uint64_t compressed = load<std::uint32_t>(bytes.data());
        const std::uint64_t uncompressed = load<std::uint32_t>(bytes.data() + 4);
        const std::uint64_t needed = h_.points * h_.stride;
        if (compressed > bytes.size() - 8)
            fail(0, "binary_compressed data: compressed size " + std::to_string(compressed) +
                        " exceeds the " + std::to_string(bytes.size() - 8) +
                        " bytes after the header");
        if (uncompressed != needed)
            fail(0, "binary_compressed data: uncompressed size " + std::to_string(uncompressed) +
                        " does not match POINTS x point size = " + std::to_string(needed));
        if (uncompressed > compressed * kMaxLzfRatio)
            fail(0, "binary_compressed data: " + std::to_string(compressed) +
                        " compressed bytes cannot hold " + std::to_string(uncompressed) + " bytes");
        if (uncompressed > decoded_size_limit(data_.size(), options_))
            fail(0, "binary_compressed data: " + std::to_string(compressed) +
                        " compressed bytes decode to " + std::to_string(uncompressed) +
                        " bytes, more than " + readable_number(options_.max_expansion) +
                        "x the file (raise the limit with --max-expansion)");
        // Bytes after the compressed block are normal: older PCL versions stretch the file to a
        // page beyond the data, and the block's own sizes, checked by decompressing it, say
        // where the data ends.
        std::vector<unsigned char> raw(static_cast<std::size_t>(uncompressed));
        lzf_decompress(reinterpret_cast<const unsigned char*>(bytes.data() + 8),
                       static_cast<std::size_t>(compressed), raw.data(), raw.size(), source_);
        std::vector<const char*> base(h_.fields.size());
        std::vector<std::uint64_t> step(h_.fields.size());
        const char* start = reinterpret_cast<const char*>(raw.data());
        for (std::size_t f = 0; f < base.size(); ++f)
        {
            base[f] = start + h_.points * h_.fields[f].offset;
            step[f] = h_.fields[f].size * h_.fields[f].count;
        }
        decode(base.data(), step.data(), h_.points);
    }

    void finish()
    {
        cloud_.end_line();
        if (!organized_ && nan_points_ > 0)
            warn(diagnostics_, source_.string() + ": " + std::to_string(nan_points_) +
                                   " points with NaN coordinates dropped");
        if (sanitized_ > 0)
            warn(diagnostics_, source_.string() + ": " + std::to_string(sanitized_) +
                                   " non-finite intensity or normal values set to 0");
        report(options_.progress, "read pcd", data_.size(), data_.size());
    }

    std::string_view data_;
    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    Header h_;
    ScanCloud cloud_;
    std::optional<LocalFrame> frame_;
    std::string_view viewpoint_text_;
    std::optional<Viewpoint> viewpoint_;
    int x_ = -1, y_ = -1, z_ = -1, rgb_ = -1, intensity_ = -1;
    int normal_[3] = {-1, -1, -1};
    Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
    Vec3d translation_ = Vec3d::Zero();
    bool rotated_ = false;
    bool viewpoint_is_origin_ = false;
    bool organized_ = false;
    std::uint64_t column_ = 0;
    std::size_t nan_points_ = 0;
    std::size_t sanitized_ = 0;
};

// ---- writing ------------------------------------------------------------------------------

} // namespace

ScanCloud read_pcd(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options, Diagnostics* diagnostics,
                   std::optional<Viewpoint>* viewpoint)
{
    PcdReader reader(data, source, options, diagnostics);
    ScanCloud cloud = reader.run();
    if (viewpoint)
        *viewpoint = reader.viewpoint();
    return cloud;
}

void write_pcd(const ScanCloud& cloud, AtomicWriter& out, const WriteOptions& options)
{
    validate(cloud);
    if (options.encoding == Encoding::BinaryBigEndian)
        throw InvalidInput("WriteOptions.encoding: PCD binary data is little-endian only");
    const bool ascii = options.encoding == Encoding::Ascii;
    const bool organized = cloud.line_count() > 1;
    std::uint64_t width = cloud.size(), height = 1;
    if (organized)
    {
        width = grid_width(cloud, "an organized PCD");
        height = cloud.line_count();
    }
    if (width * height > kMaxPoints)
        throw InvalidInput("an organized PCD of " + std::to_string(width) + " x " +
                           std::to_string(height) + " samples exceeds 4294967295 points");

    const bool rgb = cloud.has_colors(), intensity = cloud.has_intensity(),
               normals = cloud.has_normals();
    std::string header = std::string(kSignature) + "\nVERSION 0.7\n";
    std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
    auto add_field = [&](const char* name)
    {
        fields += ' ';
        fields += name;
        sizes += " 4";
        types += " F";
        counts += " 1";
    };
    if (rgb)
        add_field("rgb");
    if (intensity)
        add_field("intensity");
    if (normals)
    {
        add_field("normal_x");
        add_field("normal_y");
        add_field("normal_z");
    }
    // PCD positions are float32. A shifted cloud keeps its local floats and stores the shift as
    // the VIEWPOINT translation, so nothing is rounded: read_pcd knows colorsurf's files by their
    // first line (kSignature) and turns it back into ScanCloud::origin; PCL keeps the local
    // points with the shift as the sensor origin, from which the world points can be had.
    char number[32];
    std::string viewpoint = "VIEWPOINT";
    for (int k = 0; k < 3; ++k)
    {
        viewpoint += ' ';
        viewpoint.append(number, format_number(number, cloud.origin[k]));
    }
    viewpoint += " 1 0 0 0\n";
    header += "FIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " + types + "\nCOUNT " + counts +
              "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) + "\n" +
              viewpoint + "POINTS " + std::to_string(width * height) + "\nDATA " +
              (ascii ? "ascii" : "binary") + "\n";
    out.write(header);

    const std::size_t stride = 12 + 4 * (rgb + intensity + 3 * normals);
    constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
    std::size_t since_report = 0;

    // Writes point i, or a missing sample (NaN position, zero channels) when i is npos.
    constexpr std::size_t npos = static_cast<std::size_t>(-1);
    auto put = [&](std::size_t i)
    {
        float v[9];
        int n = 0;
        const bool real = i != npos;
        const Vec3f p = real ? cloud.positions[i] : Vec3f::Constant(kNan);
        v[n++] = p.x();
        v[n++] = p.y();
        v[n++] = p.z();
        std::uint32_t packed = 0;
        const int rgb_at = n;
        if (rgb)
        {
            if (real)
            {
                const Rgb8 c = cloud.colors[i];
                packed = std::uint32_t{c.r} << 16 | std::uint32_t{c.g} << 8 | c.b;
            }
            v[n++] = std::bit_cast<float>(packed);
        }
        if (intensity)
            v[n++] = real ? cloud.intensity[i] : 0.0f;
        if (normals)
        {
            const Vec3f nv = real ? cloud.normals[i] : Vec3f::Constant(kNan);
            v[n++] = nv.x();
            v[n++] = nv.y();
            v[n++] = nv.z();
        }
        if (ascii)
        {
            char* const start = out.reserve(9 * 33 + 1);
            char* q = start;
            for (int k = 0; k < n; ++k)
            {
                if (k > 0)
                    *q++ = ' ';
                // PCL's convention: packed colors in ascii are the integer, not the float
                // (opaque colors would be NaN).
                q = (rgb && k == rgb_at) ? format_number(q, packed) : format_number(q, v[k]);
            }
            *q++ = '\n';
            out.commit_bytes(static_cast<std::size_t>(q - start));
        }
        else
        {
            char* const start = out.reserve(stride);
            for (int k = 0; k < n; ++k)
                store(start + 4 * k, v[k]);
            out.commit_bytes(stride);
        }
        if (real && ++since_report == kProgressPoints)
        {
            since_report = 0;
            report(options.progress, "write pcd", i + 1, cloud.size());
        }
    };

    if (!organized)
    {
        for (std::size_t i = 0; i < cloud.size(); ++i)
            put(i);
    }
    else
    {
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [begin, end] = cloud.line_range(k);
            std::uint64_t column = 0;
            for (std::size_t i = begin; i < end; ++i)
            {
                const std::uint64_t target =
                    cloud.has_sample_index() ? cloud.sample_index[i] : i - begin;
                for (; column < target; ++column)
                    put(npos);
                put(i);
                ++column;
            }
            for (; column < width; ++column)
                put(npos);
        }
    }
    report(options.progress, "write pcd", cloud.size(), cloud.size());
}

} // namespace colorsurf::io
