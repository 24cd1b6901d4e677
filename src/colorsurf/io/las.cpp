// SPDX-License-Identifier: MIT
// LAS reader and writer (ASPRS LAS 1.4 R15 and the 1.2/1.3 specifications; SPEC §1).
#include "colorsurf/io/las.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <ctime>
#include <limits>
#include <string>
#include <vector>

namespace colorsurf::io
{

namespace
{

constexpr std::size_t kProgressPoints = std::size_t{1} << 16;
constexpr std::size_t kHeader12 = 227, kHeader13 = 235, kHeader14 = 375;
constexpr std::size_t kVlrHeader = 54;
/// Bytes of each point format's record (0-10).
constexpr std::array<std::uint32_t, 11> kRecordLength = {20, 28, 26, 34, 57, 63,
                                                         30, 36, 38, 59, 67};
constexpr const char* kLazAdvice =
    "LAZ (compressed LAS) is not supported: decompress it first, e.g. `las2las -i in.laz -o "
    "out.las` (LAStools) or `pdal translate in.laz out.las`";

template <class T>
T load(const char* p)
{
    T v;
    if constexpr (std::endian::native == std::endian::little)
        std::memcpy(&v, p, sizeof v);
    else
    {
        char b[sizeof(T)];
        std::reverse_copy(p, p + sizeof(T), b);
        std::memcpy(&v, b, sizeof v);
    }
    return v;
}

template <class T>
void store(char* p, T v)
{
    std::memcpy(p, &v, sizeof v);
    if constexpr (std::endian::native == std::endian::big)
        std::reverse(p, p + sizeof(T));
}

bool has_gps(int format)
{
    return format == 1 || format >= 3;
}

/// Byte of the RGB triple in a record, or 0 for a format without colors.
std::size_t rgb_at(int format)
{
    switch (format)
    {
    case 2:
        return 20;
    case 3:
    case 5:
        return 28;
    case 7:
    case 8:
    case 10:
        return 30;
    default:
        return 0;
    }
}

class LasReader
{
public:
    LasReader(std::string_view data, const std::filesystem::path& source,
              const ReadOptions& options, Diagnostics* diagnostics)
        : data_(data)
        , source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
    {
    }

    ScanCloud run(LasInfo* info)
    {
        read_header();
        if (info)
            *info = info_;
        read_points();
        return std::move(cloud_);
    }

private:
    [[noreturn]] void fail(const std::string& message) const
    {
        throw ParseError(source_, 0, message);
    }

    // A record the reader can do without: fatal, or counted and skipped when lenient.
    void bad(const std::string& message)
    {
        if (!options_.lenient)
            fail(message);
        if (diagnostics_)
            diagnostics_->skip(ParseError(source_, 0, message).what());
    }

    template <class T>
    T field(std::size_t at) const
    {
        return load<T>(data_.data() + at);
    }

    void read_header()
    {
        if (data_.size() < 4 || data_.substr(0, 4) != "LASF")
            fail("not a LAS file: it does not start with the signature \"LASF\"");
        if (data_.size() < kHeader12)
            fail("header cut short: the file has " + std::to_string(data_.size()) +
                 " bytes, a LAS header at least " + std::to_string(kHeader12));
        const int major = static_cast<unsigned char>(data_[24]);
        int minor = static_cast<unsigned char>(data_[25]);
        if (major != 1)
            fail("LAS version " + std::to_string(major) + "." + std::to_string(minor) +
                 " (byte 24): only 1.x is known");
        if (minor > 4)
        {
            warn(diagnostics_,
                 source_.string() + ": LAS 1." + std::to_string(minor) + " read as LAS 1.4");
            minor = 4;
        }
        info_.version_minor = minor;
        const std::size_t header_size = field<std::uint16_t>(94);
        const std::size_t needed = minor <= 2 ? kHeader12 : minor == 3 ? kHeader13 : kHeader14;
        if (header_size < needed)
            fail("header size " + std::to_string(header_size) + " (byte 94) is less than the " +
                 std::to_string(needed) + " bytes of a LAS 1." + std::to_string(minor) + " header");
        if (header_size > data_.size())
            fail("header size " + std::to_string(header_size) + " (byte 94) exceeds the file's " +
                 std::to_string(data_.size()) + " bytes");
        point_offset_ = field<std::uint32_t>(96);
        if (point_offset_ < header_size)
            fail("offset to point data " + std::to_string(point_offset_) +
                 " (byte 96) lies inside the " + std::to_string(header_size) + "-byte header");
        if (point_offset_ > data_.size())
            fail("offset to point data " + std::to_string(point_offset_) +
                 " (byte 96) is beyond the file's " + std::to_string(data_.size()) + " bytes");
        const unsigned raw_format = static_cast<unsigned char>(data_[104]);
        // LASzip marks compressed points by setting bit 7 (and 6) of the format byte.
        if (raw_format & 0xC0u)
            fail("point data format byte " + std::to_string(raw_format) + ": " + kLazAdvice);
        if (raw_format > 10)
            fail("point data format " + std::to_string(raw_format) +
                 " (byte 104) is not one of 0-10");
        format_ = static_cast<int>(raw_format);
        info_.point_format = format_;
        record_ = field<std::uint16_t>(105);
        info_.record_length = record_;
        if (record_ < kRecordLength[format_])
            fail("point record length " + std::to_string(record_) +
                 " (byte 105) is less than the " + std::to_string(kRecordLength[format_]) +
                 " bytes of point format " + std::to_string(format_));
        skip_vlrs(header_size, field<std::uint32_t>(100));

        const std::uint64_t legacy = field<std::uint32_t>(107);
        std::uint64_t count = legacy;
        if (minor >= 4)
        {
            const std::uint64_t count64 = field<std::uint64_t>(247);
            if (count64 != 0)
            {
                if (legacy != 0 && legacy != count64)
                    warn(diagnostics_, source_.string() + ": the legacy point count " +
                                           std::to_string(legacy) + " differs from the count " +
                                           std::to_string(count64) + "; the latter is read");
                count = count64;
            }
        }
        info_.points = count;
        if (count > kMaxCloudPoints)
            fail(std::to_string(count) + " points exceed the " + std::to_string(kMaxCloudPoints) +
                 " a ScanCloud can index");
        const std::uint64_t room = (data_.size() - point_offset_) / record_;
        points_ = count;
        if (count > room)
        {
            bad(std::to_string(count) + " points of " + std::to_string(record_) +
                " bytes from byte " + std::to_string(point_offset_) + " need " +
                std::to_string(count * record_) + " bytes, the file has " +
                std::to_string(data_.size() - point_offset_) + " after the offset" +
                (options_.lenient ? "; the " + std::to_string(room) + " complete points are read"
                                  : std::string()));
            points_ = room;
        }
        for (int k = 0; k < 3; ++k)
        {
            info_.scale[k] = field<double>(131 + 8 * std::size_t(k));
            info_.offset[k] = field<double>(155 + 8 * std::size_t(k));
            const char axis = static_cast<char>('X' + k);
            if (!std::isfinite(info_.scale[k]) || info_.scale[k] == 0.0)
                fail(std::string(1, axis) + " scale factor " + readable_number(info_.scale[k]) +
                     " (byte " + std::to_string(131 + 8 * k) + ") is not a finite nonzero number");
            if (!std::isfinite(info_.offset[k]))
                fail(std::string(1, axis) + " offset " + readable_number(info_.offset[k]) +
                     " (byte " + std::to_string(155 + 8 * k) + ") is not finite");
        }
        // Max X, Min X, Max Y, ... (bytes 179-226).
        for (int k = 0; k < 3; ++k)
        {
            bounds_max_[k] = field<double>(179 + 16 * std::size_t(k));
            bounds_min_[k] = field<double>(187 + 16 * std::size_t(k));
        }
    }

    // VLRs hold projections and descriptions, which colorsurf does not keep; they are walked
    // only to find LASzip's, which tells a compressed file whatever its format byte says.
    void skip_vlrs(std::size_t at, std::uint32_t count)
    {
        for (std::uint32_t k = 0; k < count; ++k)
        {
            if (at + kVlrHeader > point_offset_)
            {
                warn(diagnostics_, source_.string() + ": VLR " + std::to_string(k) + " of " +
                                       std::to_string(count) + " at byte " + std::to_string(at) +
                                       " runs into the point data; the rest are ignored");
                return;
            }
            const std::string_view user(data_.data() + at + 2, 16);
            if (user.substr(0, user.find('\0')) == "laszip encoded")
                fail(std::string("a LASzip VLR at byte ") + std::to_string(at) + ": " + kLazAdvice);
            at += kVlrHeader + field<std::uint16_t>(at + 20);
        }
    }

    // The origin: the header offset when the points lie near it (a file colorsurf wrote, or one
    // whose writer chose the offset for that), so the local floats are the stored integers times
    // the scale with no further rounding; otherwise LocalFrame's rule.
    void choose_origin()
    {
        if (!options_.shift_large_coordinates)
            return;
        const Vec3d& o = info_.offset;
        if (o.isZero())
            return;
        double far = 0.0, extent = 0.0;
        for (int k = 0; k < 3; ++k)
        {
            const double lo = bounds_min_[k], hi = bounds_max_[k];
            if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
                return;
            far = std::max({far, std::fabs(lo - o[k]), std::fabs(hi - o[k])});
            extent = std::max(extent, hi - lo);
        }
        if (far <= std::max(kShiftThreshold, 2.0 * extent + 1.0))
        {
            cloud_.origin = o;
            direct_ = true;
        }
    }

    void read_points()
    {
        choose_origin();
        LocalFrame frame(cloud_, options_.shift_large_coordinates);
        const std::size_t n = static_cast<std::size_t>(points_);
        const bool gps = has_gps(format_);
        const std::size_t rgb = rgb_at(format_);
        const bool legacy = format_ < 6;
        const std::size_t gps_at = legacy ? 20 : 22;
        const char* const base = data_.data() + point_offset_;

        // Colors: 8-bit values when no value exceeds 255 (writers that do not scale), else 16.
        int color_shift = 0;
        if (rgb)
        {
            std::uint16_t top = 0;
            for (std::size_t i = 0; i < n; ++i)
            {
                const char* p = base + i * record_ + rgb;
                top = std::max({top, load<std::uint16_t>(p), load<std::uint16_t>(p + 2),
                                load<std::uint16_t>(p + 4)});
            }
            color_shift = top > 255 ? 8 : 0;
            cloud_.colors.resize(n);
        }
        cloud_.positions.resize(n);
        cloud_.intensity.resize(n);
        cloud_.scan_angle.resize(n);
        cloud_.classification.resize(n);
        if (gps)
            cloud_.gps_time.resize(n);
        std::vector<std::uint8_t> scan_bits(n); // bit 0 direction, bit 1 edge of flight line

        const Vec3d scale = info_.scale, offset = info_.offset;
        std::size_t kept = 0;
        bool any_intensity = false, any_angle = false, any_class = false, any_gps = false;
        for (std::size_t i = 0; i < n; ++i)
        {
            const char* p = base + i * record_;
            const std::int32_t q[3] = {load<std::int32_t>(p), load<std::int32_t>(p + 4),
                                       load<std::int32_t>(p + 8)};
            Vec3f local;
            bool ok = true;
            if (direct_)
            {
                for (int k = 0; k < 3; ++k)
                {
                    const double v = q[k] * scale[k];
                    ok = ok && float_holds(v);
                    local[k] = static_cast<float>(v);
                }
            }
            else
            {
                const double x = q[0] * scale[0] + offset[0], y = q[1] * scale[1] + offset[1],
                             z = q[2] * scale[2] + offset[2];
                ok = frame.fits(x, y, z);
                if (ok)
                    local = frame(x, y, z);
            }
            if (!ok)
            {
                bad("point " + std::to_string(i) + " (byte " +
                    std::to_string(point_offset_ + i * record_) + "): its coordinates (" +
                    std::to_string(q[0]) + ", " + std::to_string(q[1]) + ", " +
                    std::to_string(q[2]) + ") x scale + offset are beyond float's range");
                continue;
            }
            cloud_.positions[kept] = local;
            const std::uint16_t intensity = load<std::uint16_t>(p + 12);
            cloud_.intensity[kept] = intensity;
            any_intensity |= intensity != 0;
            std::uint8_t bits, cls;
            float angle;
            if (legacy)
            {
                bits = static_cast<std::uint8_t>(static_cast<unsigned char>(p[14]) >> 6);
                cls = static_cast<std::uint8_t>(static_cast<unsigned char>(p[15]) & 31u);
                angle = static_cast<float>(static_cast<signed char>(p[16]));
            }
            else
            {
                bits = static_cast<std::uint8_t>(static_cast<unsigned char>(p[15]) >> 6);
                cls = static_cast<unsigned char>(p[16]);
                angle = static_cast<float>(load<std::int16_t>(p + 18) * 0.006);
            }
            scan_bits[kept] = bits;
            cloud_.classification[kept] = cls;
            any_class |= cls != 0;
            cloud_.scan_angle[kept] = angle;
            any_angle |= angle != 0.0f;
            if (gps)
            {
                const double t = load<double>(p + gps_at);
                cloud_.gps_time[kept] = std::isfinite(t) ? t : 0.0;
                any_gps |= t != 0.0;
            }
            if (rgb)
            {
                const char* c = p + rgb;
                cloud_.colors[kept] = {
                    static_cast<std::uint8_t>(load<std::uint16_t>(c) >> color_shift),
                    static_cast<std::uint8_t>(load<std::uint16_t>(c + 2) >> color_shift),
                    static_cast<std::uint8_t>(load<std::uint16_t>(c + 4) >> color_shift)};
            }
            ++kept;
            if (kept % kProgressPoints == 0)
                report(options_.progress, "read las", i, n);
        }
        auto fit = [&](auto& channel, bool any)
        {
            if (any)
                channel.resize(kept);
            else
                channel = {};
        };
        cloud_.positions.resize(kept);
        fit(cloud_.colors, rgb != 0);
        fit(cloud_.intensity, any_intensity);
        fit(cloud_.scan_angle, any_angle);
        fit(cloud_.classification, any_class);
        fit(cloud_.gps_time, any_gps);
        scan_bits.resize(kept);
        make_lines(scan_bits);
        report(options_.progress, "read las", n, n);
    }

    void make_lines(const std::vector<std::uint8_t>& bits)
    {
        const std::size_t n = bits.size();
        bool flips = false;
        for (std::size_t i = 1; i < n && !flips; ++i)
            flips = ((bits[i] ^ bits[i - 1]) & 1u) != 0;
        cloud_.line_offsets.assign(1, 0);
        for (std::size_t i = 1; i < n; ++i)
        {
            const bool starts =
                flips ? ((bits[i] ^ bits[i - 1]) & 1u) != 0 : (bits[i - 1] & 2u) != 0;
            if (starts)
                cloud_.line_offsets.push_back(static_cast<std::uint32_t>(i));
        }
        if (n > 0)
            cloud_.line_offsets.push_back(static_cast<std::uint32_t>(n));
    }

    std::string_view data_;
    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    LasInfo info_;
    ScanCloud cloud_;
    std::uint64_t point_offset_ = 0;
    std::uint64_t points_ = 0;
    std::uint32_t record_ = 0;
    int format_ = 0;
    Vec3d bounds_min_ = Vec3d::Zero(), bounds_max_ = Vec3d::Zero();
    bool direct_ = false;
};

// The point format write_las uses for `cloud` when none is asked for.
int auto_format(const ScanCloud& cloud)
{
    bool needs_14 = false;
    for (const std::uint8_t c : cloud.classification)
        needs_14 |= c > 31;
    for (const float a : cloud.scan_angle)
        needs_14 |= std::isfinite(a) && (!(a >= -90.0f && a <= 90.0f) || a != std::round(a));
    const bool colors = cloud.has_colors(), gps = !cloud.gps_time.empty();
    if (needs_14)
        return colors ? 7 : 6;
    return colors ? (gps ? 3 : 2) : (gps ? 1 : 0);
}

void put_text(char* p, std::string_view text, std::size_t size)
{
    std::memcpy(p, text.data(), std::min(text.size(), size));
}

} // namespace

ScanCloud read_las(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options, Diagnostics* diagnostics, LasInfo* info)
{
    LasReader reader(data, source, options, diagnostics);
    return reader.run(info);
}

double las_scale(const ScanCloud& cloud)
{
    float largest = 0.0f;
    for (const Vec3f& p : cloud.positions)
        largest = std::max(largest, p.cwiseAbs().maxCoeff());
    const double wanted = double(largest) / double(1u << 30);
    if (!(wanted > 1e-9))
        return 1e-9;
    double scale = std::pow(10.0, std::ceil(std::log10(wanted)));
    if (scale < wanted) // log10 rounded down
        scale *= 10.0;
    return scale;
}

void write_las(const ScanCloud& cloud, AtomicWriter& out, const WriteOptions& options,
               const LasWriteOptions& las, LasInfo* info)
{
    validate(cloud);
    const int format = las.point_format < 0 ? auto_format(cloud) : las.point_format;
    if (!(format <= 3 || (format >= 6 && format <= 8)))
        throw InvalidInput("LasWriteOptions.point_format = " + std::to_string(las.point_format) +
                           ": colorsurf writes point formats 0-3 (LAS 1.2) and 6-8 (LAS 1.4)");
    const double s = las.scale == 0.0 ? las_scale(cloud) : las.scale;
    if (!(std::isfinite(s) && s > 0.0))
        throw InvalidInput("LasWriteOptions.scale = " + readable_number(las.scale) +
                           ": must be a positive number");
    const bool v14 = format >= 6;
    const std::size_t header_size = v14 ? kHeader14 : kHeader12;
    const std::uint32_t record = kRecordLength[static_cast<std::size_t>(format)];
    const std::size_t n = cloud.size();

    // The integers, and the bounds of what they stand for.
    std::vector<std::int32_t> q(3 * n);
    Vec3d lo = Vec3d::Zero(), hi = Vec3d::Zero();
    if (n > 0)
    {
        lo = Vec3d::Constant(std::numeric_limits<double>::infinity());
        hi = -lo;
    }
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k)
        {
            const double v = std::round(double(cloud.positions[i][k]) / s);
            if (!(std::fabs(v) <= double(std::numeric_limits<std::int32_t>::max())))
                throw InvalidInput("LasWriteOptions.scale = " + readable_number(s) + ": point " +
                                   std::to_string(i) + "'s coordinate " +
                                   readable_number(cloud.positions[i][k]) +
                                   " needs more than 32 bits at that scale");
            q[3 * i + std::size_t(k)] = static_cast<std::int32_t>(v);
            const double world = cloud.origin[k] + v * s;
            lo[k] = std::min(lo[k], world);
            hi[k] = std::max(hi[k], world);
        }

    // Intensity: a 0..1 channel (PTX) is scaled to the 16 bits, others kept as numbers.
    float intensity_scale = 1.0f;
    if (cloud.has_intensity())
    {
        bool unit = true, fraction = false;
        for (const float v : cloud.intensity)
        {
            unit = unit && v >= 0.0f && v <= 1.0f;
            fraction = fraction || v != std::floor(v);
        }
        if (unit && fraction)
            intensity_scale = 65535.0f;
    }

    std::string header(header_size, '\0');
    char* h = header.data();
    put_text(h, "LASF", 4);
    header[24] = 1;
    header[25] = static_cast<char>(v14 ? 4 : 2);
    put_text(h + 26, "colorsurf", 32);
    put_text(h + 58, "colorsurf", 32);
    {
        const std::time_t now = std::time(nullptr);
        std::tm utc{};
        gmtime_r(&now, &utc);
        store<std::uint16_t>(h + 90, static_cast<std::uint16_t>(utc.tm_yday + 1));
        store<std::uint16_t>(h + 92, static_cast<std::uint16_t>(utc.tm_year + 1900));
    }
    store<std::uint16_t>(h + 94, static_cast<std::uint16_t>(header_size));
    store<std::uint32_t>(h + 96, static_cast<std::uint32_t>(header_size));
    store<std::uint32_t>(h + 100, 0); // no VLRs
    header[104] = static_cast<char>(format);
    store<std::uint16_t>(h + 105, static_cast<std::uint16_t>(record));
    // Every point is a single first return. LAS 1.4 keeps the 32-bit legacy counts at 0 for
    // formats 6-10.
    const auto n32 = static_cast<std::uint32_t>(n);
    store<std::uint32_t>(h + 107, v14 ? 0 : n32);
    store<std::uint32_t>(h + 111, v14 ? 0 : n32);
    for (int k = 0; k < 3; ++k)
    {
        store<double>(h + 131 + 8 * k, s);
        store<double>(h + 155 + 8 * k, cloud.origin[k]);
        store<double>(h + 179 + 16 * k, hi[k]);
        store<double>(h + 187 + 16 * k, lo[k]);
    }
    if (v14)
    {
        store<std::uint64_t>(h + 247, n);
        store<std::uint64_t>(h + 255, n);
    }
    out.write(header);

    const bool gps = has_gps(format);
    const std::size_t rgb = rgb_at(format);
    const bool legacy = format < 6;
    const bool lines = cloud.line_count() > 1;
    std::size_t line = 0, parity = 0;
    std::size_t line_end = cloud.line_count() > 0 ? cloud.line_offsets[1] : 0;
    constexpr std::size_t kChunk = 4096;
    for (std::size_t begin = 0; begin < n; begin += kChunk)
    {
        const std::size_t end = std::min(n, begin + kChunk);
        char* const chunk = out.reserve((end - begin) * record);
        std::memset(chunk, 0, (end - begin) * record);
        for (std::size_t i = begin; i < end; ++i)
        {
            if (i >= line_end) // the next line that has points: the direction turns
            {
                while (i >= line_end)
                    line_end = cloud.line_offsets[++line + 1];
                ++parity;
            }
            char* p = chunk + (i - begin) * record;
            store<std::int32_t>(p, q[3 * i]);
            store<std::int32_t>(p + 4, q[3 * i + 1]);
            store<std::int32_t>(p + 8, q[3 * i + 2]);
            if (cloud.has_intensity())
            {
                const float v = std::round(cloud.intensity[i] * intensity_scale);
                store<std::uint16_t>(
                    p + 12, static_cast<std::uint16_t>(v >= 0.0f ? std::min(v, 65535.0f) : 0.0f));
            }
            unsigned scan = 0;
            if (lines)
                scan = (parity & 1u ? 1u << 6 : 0u) | (i + 1 == line_end ? 1u << 7 : 0u);
            const std::uint8_t cls = cloud.classification.empty() ? 0 : cloud.classification[i];
            float angle = cloud.scan_angle.empty() ? 0.0f : cloud.scan_angle[i];
            if (!std::isfinite(angle)) // no angle LAS can hold
                angle = 0.0f;
            if (legacy)
            {
                p[14] = static_cast<char>(1u | 1u << 3 | scan); // return 1 of 1
                p[15] = static_cast<char>(cls & 31u);
                p[16] = static_cast<char>(
                    static_cast<signed char>(std::clamp(std::round(angle), -128.0f, 127.0f)));
            }
            else
            {
                p[14] = static_cast<char>(1u | 1u << 4); // return 1 of 1
                p[15] = static_cast<char>(scan);
                p[16] = static_cast<char>(cls);
                store<std::int16_t>(
                    p + 18, static_cast<std::int16_t>(
                                std::clamp(std::round(double(angle) / 0.006), -32768.0, 32767.0)));
            }
            if (gps && !cloud.gps_time.empty())
                store<double>(p + (legacy ? 20 : 22), cloud.gps_time[i]);
            if (rgb && cloud.has_colors())
            {
                const Rgb8 c = cloud.colors[i];
                store<std::uint16_t>(p + rgb, static_cast<std::uint16_t>(c.r * 257));
                store<std::uint16_t>(p + rgb + 2, static_cast<std::uint16_t>(c.g * 257));
                store<std::uint16_t>(p + rgb + 4, static_cast<std::uint16_t>(c.b * 257));
            }
        }
        out.commit_bytes((end - begin) * record);
        report(options.progress, "write las", end, n);
    }
    if (info)
        *info = {v14 ? 4 : 2, format, record, n, Vec3d::Constant(s), cloud.origin};
}

} // namespace colorsurf::io
