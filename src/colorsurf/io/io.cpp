// SPDX-License-Identifier: MIT
#include "colorsurf/io/io.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/asc.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/gltf.h"
#include "colorsurf/io/obj.h"
#include "colorsurf/io/off.h"
#include "colorsurf/io/pcd.h"
#include "colorsurf/io/ply.h"
#include "colorsurf/io/ptx.h"
#include "colorsurf/io/stl.h"
#include "colorsurf/io/vrml.h"

#include <algorithm>
#include <string>

namespace colorsurf::io
{

std::string_view to_string(Format format)
{
    switch (format)
    {
    case Format::Asc:
        return "asc";
    case Format::Xyz:
        return "xyz";
    case Format::Csv:
        return "csv";
    case Format::Ply:
        return "ply";
    case Format::Ptx:
        return "ptx";
    case Format::Pcd:
        return "pcd";
    case Format::Obj:
        return "obj";
    case Format::Stl:
        return "stl";
    case Format::Off:
        return "off";
    case Format::Vrml:
        return "wrl";
    case Format::Gltf:
        return "gltf";
    case Format::Glb:
        return "glb";
    }
    return "?";
}

Format format_of(const std::filesystem::path& path)
{
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".asc")
        return Format::Asc;
    if (ext == ".xyz" || ext == ".xyzrgb" || ext == ".txt" || ext == ".pts" || ext == ".xyzn")
        return Format::Xyz;
    if (ext == ".csv")
        return Format::Csv;
    if (ext == ".ply")
        return Format::Ply;
    if (ext == ".ptx")
        return Format::Ptx;
    if (ext == ".pcd")
        return Format::Pcd;
    if (ext == ".obj")
        return Format::Obj;
    if (ext == ".stl")
        return Format::Stl;
    if (ext == ".off")
        return Format::Off;
    if (ext == ".wrl")
        return Format::Vrml;
    if (ext == ".gltf")
        return Format::Gltf;
    if (ext == ".glb")
        return Format::Glb;
    throw InvalidInput(path.string() + ": unsupported file type '" + ext +
                       "' (supported: .asc .xyz .xyzrgb .txt .pts .csv .ply .ptx .pcd .obj .stl "
                       ".off .wrl .gltf .glb)");
}

bool has_faces(Format format)
{
    switch (format)
    {
    case Format::Ply:
    case Format::Obj:
    case Format::Stl:
    case Format::Off:
    case Format::Vrml:
    case Format::Gltf:
    case Format::Glb:
        return true;
    case Format::Asc:
    case Format::Xyz:
    case Format::Csv:
    case Format::Ptx:
    case Format::Pcd:
        return false;
    }
    return false;
}

Geometry read(const std::filesystem::path& path, const ReadOptions& options,
              Diagnostics* diagnostics)
{
    const Format format = format_of(path);
    const MappedFile file(path);
    const std::string_view data = file.data();
    Geometry g;
    switch (format)
    {
    case Format::Asc:
    case Format::Xyz:
    case Format::Csv:
        g.points = read_asc(data, path, options, diagnostics);
        break;
    case Format::Ply:
        g = read_ply(data, path, options, diagnostics);
        break;
    case Format::Ptx:
        g.points = read_ptx(data, path, options, diagnostics);
        break;
    case Format::Pcd:
        g.points = read_pcd(data, path, options, diagnostics, &g.viewpoint);
        break;
    case Format::Obj:
        g = read_obj(data, path, options, diagnostics);
        break;
    case Format::Stl:
        g = read_stl(data, path, options, diagnostics);
        break;
    case Format::Off:
        g = read_off(data, path, options, diagnostics);
        break;
    case Format::Vrml:
        g = read_vrml(data, path, options, diagnostics);
        break;
    case Format::Gltf:
    case Format::Glb:
        g = read_gltf(data, path, options, diagnostics);
        break;
    }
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

void write(const ScanCloud& points, std::span<const Face> faces, const std::filesystem::path& path,
           const WriteOptions& options, Diagnostics* diagnostics)
{
    const Format format = format_of(path);
    validate(points);
    for (std::size_t f = 0; f < faces.size(); ++f)
        for (auto v : faces[f])
            if (v >= points.size())
                throw InvalidInput("face " + std::to_string(f) + " refers to vertex " +
                                   std::to_string(v) + " of " + std::to_string(points.size()));
    if (!faces.empty() && !has_faces(format))
        warn(diagnostics, path.string() + ": " + std::string(to_string(format)) +
                              " stores no faces; " + std::to_string(faces.size()) +
                              " faces not written");
    if (format == Format::Stl)
    {
        // STL holds triangles only (DESIGN: a writer that cannot store a channel says so).
        if (faces.empty() && !points.empty())
            warn(diagnostics, path.string() + ": stl stores only triangles; " +
                                  std::to_string(points.size()) + " points not written");
        if (points.has_colors() && options.encoding == Encoding::Ascii)
            warn(diagnostics, path.string() + ": ascii stl stores no colors (binary stl does)");
    }
    AtomicWriter out(path);
    switch (format)
    {
    case Format::Asc:
        write_asc(points, out, TextLayout::Asc, options);
        break;
    case Format::Xyz:
        write_asc(points, out, TextLayout::Xyz, options);
        break;
    case Format::Csv:
        write_asc(points, out, TextLayout::Csv, options);
        break;
    case Format::Ply:
        write_ply(points, faces, out, options);
        break;
    case Format::Ptx:
        write_ptx(points, out, options);
        break;
    case Format::Pcd:
        write_pcd(points, out, options);
        break;
    case Format::Obj:
        write_obj(points, faces, out, options);
        break;
    case Format::Stl:
        write_stl(points, faces, out, options);
        break;
    case Format::Off:
        write_off(points, faces, out, options);
        break;
    case Format::Vrml:
        write_vrml(points, faces, out, options);
        break;
    case Format::Gltf:
        write_gltf(points, faces, out, options);
        break;
    case Format::Glb:
        write_glb(points, faces, out, options);
        break;
    }
    out.commit();
}

} // namespace colorsurf::io
