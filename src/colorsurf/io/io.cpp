// SPDX-License-Identifier: MIT
#include "colorsurf/io/io.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/asc.h"
#include "colorsurf/io/dxf.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/gltf.h"
#include "colorsurf/io/iges.h"
#include "colorsurf/io/las.h"
#include "colorsurf/io/obj.h"
#include "colorsurf/io/off.h"
#include "colorsurf/io/pcd.h"
#include "colorsurf/io/ply.h"
#include "colorsurf/io/ptx.h"
#include "colorsurf/io/stl.h"
#include "colorsurf/io/vrml.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace colorsurf::io
{

namespace
{

constexpr std::string_view kAsc[] = {".asc"};
constexpr std::string_view kXyz[] = {".xyz", ".xyzrgb", ".txt", ".pts", ".xyzn"};
constexpr std::string_view kCsv[] = {".csv"};
constexpr std::string_view kPly[] = {".ply"};
constexpr std::string_view kPtx[] = {".ptx"};
constexpr std::string_view kPcd[] = {".pcd"};
constexpr std::string_view kObj[] = {".obj"};
constexpr std::string_view kStl[] = {".stl"};
constexpr std::string_view kOff[] = {".off"};
constexpr std::string_view kWrl[] = {".wrl"};
constexpr std::string_view kGltf[] = {".gltf"};
constexpr std::string_view kGlb[] = {".glb"};
constexpr std::string_view kLas[] = {".las"};
constexpr std::string_view kIges[] = {".igs", ".iges"};
constexpr std::string_view kDxf[] = {".dxf"};

// Readers of formats that hold points only.
template <ScanCloud (*Read)(std::string_view, const std::filesystem::path&, const ReadOptions&,
                            Diagnostics*)>
Geometry read_points(std::string_view data, const std::filesystem::path& source,
                     const ReadOptions& options, Diagnostics* diagnostics)
{
    Geometry g;
    g.points = Read(data, source, options, diagnostics);
    return g;
}

Geometry read_pcd_file(std::string_view data, const std::filesystem::path& source,
                       const ReadOptions& options, Diagnostics* diagnostics)
{
    Geometry g;
    g.points = read_pcd(data, source, options, diagnostics, &g.viewpoint);
    return g;
}

template <TextLayout Layout>
void write_text(const GeometryView& g, AtomicWriter& out, const WriteOptions& options)
{
    write_asc(g.points, out, Layout, options);
}

// The table, in the order of the Format enum (checked by format_info()).
const FormatInfo kFormats[] = {
    {Format::Asc, "asc", kAsc, false, false, false, true, true, read_points<read_asc>,
     write_text<TextLayout::Asc>},
    {Format::Xyz, "xyz", kXyz, false, false, false, false, true, read_points<read_asc>,
     write_text<TextLayout::Xyz>},
    {Format::Csv, "csv", kCsv, false, false, false, false, true, read_points<read_asc>,
     write_text<TextLayout::Csv>},
    {Format::Ply, "ply", kPly, true, false, false, true, false, read_ply,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_ply(g.points, g.faces, out, o); },
     FormatInfo::Encodings::AsciiOrEndians},
    {Format::Ptx, "ptx", kPtx, false, false, false, true, true, read_points<read_ptx>,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_ptx(g.points, out, o); }},
    {Format::Pcd, "pcd", kPcd, false, false, false, true, false, read_pcd_file,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_pcd(g.points, out, o); },
     FormatInfo::Encodings::AsciiOrBinary},
    {Format::Obj, "obj", kObj, true, false, false, false, true, read_obj,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_obj(g.points, g.faces, out, o); }},
    {Format::Stl, "stl", kStl, true, false, false, false, false, read_stl,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_stl(g.points, g.faces, out, o); },
     FormatInfo::Encodings::AsciiOrBinary, FormatInfo::Points::OnlyFaces},
    {Format::Off, "off", kOff, true, false, false, false, true, read_off,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_off(g.points, g.faces, out, o); }},
    {Format::Vrml, "wrl", kWrl, true, false, false, false, true, read_vrml,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_vrml(g.points, g.faces, out, o); }},
    {Format::Gltf, "gltf", kGltf, true, false, false, false, true, read_gltf,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_gltf(g.points, g.faces, out, o); }},
    {Format::Glb, "glb", kGlb, true, false, false, false, false, read_gltf,
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_glb(g.points, g.faces, out, o); }},
    {Format::Las, "las", kLas, false, false, false, true, false,
     [](std::string_view d, const std::filesystem::path& s, const ReadOptions& o, Diagnostics* w)
     { return Geometry{read_las(d, s, o, w)}; },
     [](const GeometryView& g, AtomicWriter& out, const WriteOptions& o)
     { write_las(g.points, out, o); }},
    // Write-only CAD formats: points, faces, curves and surfaces (docs/FORMATS.md).
    {Format::Iges, "iges", kIges, true, true, true, false, true, nullptr, write_iges,
     FormatInfo::Encodings::One, FormatInfo::Points::OfFaces},
    {Format::Dxf, "dxf", kDxf, true, true, true, false, true, nullptr, write_dxf,
     FormatInfo::Encodings::One, FormatInfo::Points::OfFaces},
};

// One policy for every text reader (docs/FORMATS.md): a UTF-8 byte-order mark at the start is
// skipped (an STL only when "solid" follows, so a binary header that happens to start with those
// bytes is left alone), and a NUL byte in a format that is always text is a ParseError at its
// line: binary data under a text extension.
std::string_view text_of(std::string_view data, const FormatInfo& format,
                         const std::filesystem::path& path)
{
    constexpr std::string_view kBom = "\xEF\xBB\xBF";
    if (format.format != Format::Glb && data.starts_with(kBom) &&
        (format.format != Format::Stl || data.substr(kBom.size()).starts_with("solid")))
        data.remove_prefix(kBom.size());
    // A .gltf may hold GLB (the reader goes by the magic, whatever the extension).
    const bool glb = format.format == Format::Gltf && data.starts_with("glTF");
    if (format.text && !glb)
        if (const void* nul = std::memchr(data.data(), 0, data.size()))
        {
            const auto at = static_cast<std::size_t>(static_cast<const char*>(nul) - data.data());
            const auto line =
                1 + static_cast<std::size_t>(std::count(data.begin(), data.begin() + at, '\n'));
            throw ParseError(path, line,
                             "binary data (a NUL byte at offset " + std::to_string(at) + ") in a " +
                                 std::string(format.name) +
                                 " file, which is text: is this the right file or extension?");
        }
    return data;
}

std::string count_of(std::size_t n, const char* what)
{
    return std::to_string(n) + " " + what;
}

} // namespace

std::span<const FormatInfo> formats()
{
    return kFormats;
}

const FormatInfo& format_info(Format format)
{
    const FormatInfo& info = kFormats[static_cast<std::size_t>(format)];
    if (info.format != format)
        throw Error("io: the format table is out of the enum's order");
    return info;
}

std::string_view to_string(Format format)
{
    return format_info(format).name;
}

Format format_of(const std::filesystem::path& path)
{
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".laz") // no Debian package decompresses it (docs/FORMATS.md)
        throw InvalidInput(path.string() +
                           ": LAZ (compressed LAS) is not supported: decompress it to .las "
                           "first, e.g. `las2las -i in.laz -o out.las` or `pdal translate "
                           "in.laz out.las`");
    std::string known;
    for (const FormatInfo& f : kFormats)
        for (const std::string_view e : f.extensions)
        {
            if (ext == e)
                return f.format;
            known += (known.empty() ? "" : " ") + std::string(e);
        }
    throw InvalidInput(path.string() + ": unsupported file type '" + ext +
                       "' (supported: " + known + ")");
}

bool has_faces(Format format)
{
    return format_info(format).faces;
}

Geometry read(const std::filesystem::path& path, const ReadOptions& options,
              Diagnostics* diagnostics)
{
    const FormatInfo& format = format_info(format_of(path));
    if (!format.read)
        throw InvalidInput(path.string() + ": colorsurf writes " + std::string(format.name) +
                           " files but does not read them");
    const MappedFile file(path);
    const std::string_view data = text_of(file.data(), format, path);
    Geometry g;
    try
    {
        g = format.read(data, path, options, diagnostics);
    }
    catch (const Error&)
    {
        file.check_unchanged(); // the real cause of a parse error on vanished pages
        throw;
    }
    file.check_unchanged();
    return g;
}

ScanCloud read_scan(const std::filesystem::path& path, const ReadOptions& options,
                    Diagnostics* diagnostics)
{
    Geometry g = read(path, options, diagnostics);
    if (!g.faces.empty())
        warn(diagnostics, path.string() + ": " + std::to_string(g.faces.size()) +
                              " faces ignored (read as a point cloud)");
    return std::move(g.points);
}

TriMesh read_mesh(const std::filesystem::path& path, const ReadOptions& options,
                  Diagnostics* diagnostics)
{
    Geometry g = read(path, options, diagnostics);
    return to_tri_mesh(g.points, std::move(g.faces));
}

WriteSummary write(const GeometryView& g, const std::filesystem::path& path,
                   const WriteOptions& options, Diagnostics* diagnostics)
{
    const FormatInfo& format = format_info(format_of(path));
    const ScanCloud& points = g.points;
    validate(points);
    for (std::size_t f = 0; f < g.faces.size(); ++f)
        for (auto v : g.faces[f])
            if (v >= points.size())
                throw InvalidInput("face " + std::to_string(f) + " refers to vertex " +
                                   std::to_string(v) + " of " + std::to_string(points.size()));
    for (const BSplineCurve& c : g.curves)
        validate(c);
    for (const BSplineSurface& s : g.surfaces)
        validate(s);
    auto dropped = [&](bool holds, std::size_t n, const char* what)
    {
        if (n > 0 && !holds)
            warn(diagnostics, path.string() + ": " + std::string(format.name) + " stores no " +
                                  what + "; " + count_of(n, what) + " not written");
    };
    dropped(format.faces, g.faces.size(), "faces");
    dropped(format.curves, g.curves.size(), "curves");
    dropped(format.surfaces, g.surfaces.size(), "surfaces");
    WriteSummary summary{points.size(), format.faces ? g.faces.size() : 0};
    using Points = FormatInfo::Points;
    if (format.points == Points::OnlyFaces && g.faces.empty())
    {
        // STL holds triangles only (DESIGN: a writer that cannot store a channel says so).
        if (!points.empty())
            warn(diagnostics, path.string() + ": " + std::string(format.name) +
                                  " stores only triangles; " + std::to_string(points.size()) +
                                  " points not written");
        summary.points = 0;
    }
    else if (format.points != Points::All && !g.faces.empty())
    {
        std::vector<std::uint8_t> used(points.size(), 0);
        for (const Face& f : g.faces)
            for (const std::uint32_t v : f)
                used[v] = 1;
        summary.points = std::size_t(std::count(used.begin(), used.end(), std::uint8_t(1)));
        if (const std::size_t unused = points.size() - summary.points; unused > 0)
            warn(diagnostics,
                 path.string() + ": " + std::to_string(unused) +
                     (unused == 1 ? " vertex" : " vertices") + " used by no face not written (" +
                     std::string(format.name) +
                     (format.points == Points::OnlyFaces ? " holds triangles only)"
                                                         : " writes a mesh as its faces alone)"));
    }
    if (format.format == Format::Stl && points.has_colors() && options.encoding == Encoding::Ascii)
        warn(diagnostics, path.string() + ": ascii stl stores no colors (binary stl does)");
    using Encodings = FormatInfo::Encodings;
    if (options.encoding == Encoding::BinaryBigEndian &&
        format.encodings != Encodings::AsciiOrEndians)
        throw InvalidInput(path.string() + ": " + std::string(format.name) +
                           " has no big-endian encoding");
    if (options.encoding != Encoding::Default && format.encodings == Encodings::One)
        warn(diagnostics, path.string() + ": " + std::string(format.name) +
                              " has one encoding; the encoding asked for is ignored");
    AtomicWriter out(path);
    format.write(g, out, options);
    out.commit();
    return summary;
}

void write_mesh(const TriMesh& mesh, const std::filesystem::path& path, const WriteOptions& options,
                Diagnostics* diagnostics)
{
    validate(mesh);
    write(GeometryView(to_scan_cloud(mesh), mesh.faces), path, options, diagnostics);
}

} // namespace colorsurf::io
