// SPDX-License-Identifier: MIT
#include "colorsurf/io/camera_json.h"

#include "colorsurf/core/error.h"

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

namespace colorsurf::io
{

namespace
{

Mat4d matrix(const nlohmann::json& j, const char* key, const std::filesystem::path& source)
{
    if (!j.contains(key) || !j[key].is_array() || j[key].size() != 16)
        throw ParseError(source, 0,
                         std::string("camera: expected \"") + key +
                             "\": an array of 16 numbers (column-major 4x4)");
    Mat4d m;
    for (int i = 0; i < 16; ++i)
    {
        const auto& v = j[key][i];
        if (!v.is_number() || !std::isfinite(v.get<double>()))
            throw ParseError(source, 0,
                             std::string("camera: \"") + key + "\"[" + std::to_string(i) +
                                 "] is not a finite number");
        m(i % 4, i / 4) = v.get<double>();
    }
    // A camera sees through both matrices and back (picking unprojects): each must invert.
    const double det = m.determinant();
    if (!(std::isfinite(det) && std::abs(det) > 1e-300))
        throw ParseError(source, 0,
                         std::string("camera: \"") + key + "\" is singular (determinant " +
                             readable_number(det) + "): no point can be seen through it");
    return m;
}

} // namespace

Camera parse_camera(std::string_view json, const std::filesystem::path& source)
{
    nlohmann::json j;
    try
    {
        j = nlohmann::json::parse(json);
    }
    catch (const nlohmann::json::parse_error& e)
    {
        throw ParseError(source, line_of_offset(json, e.byte),
                         std::string("camera: malformed JSON (") + e.what() + ")");
    }
    catch (const nlohmann::json::exception& e) // e.g. a number too large for a double
    {
        throw ParseError(source, 0, std::string("camera: unreadable JSON (") + e.what() + ")");
    }
    if (!j.is_object())
        throw ParseError(source, 1, "camera: expected a JSON object");
    Camera cam;
    cam.view = matrix(j, "view", source);
    cam.projection = matrix(j, "projection", source);
    if (!j.contains("viewport") || !j["viewport"].is_array() || j["viewport"].size() != 4)
        throw ParseError(source, 0, "camera: expected \"viewport\": [x, y, width, height]");
    for (int i = 0; i < 4; ++i)
    {
        const auto& v = j["viewport"][i];
        // Pixels: a window's origin and size, far below int's range (4294967297 must not wrap
        // to 1).
        constexpr std::int64_t kMaxPixels = 1 << 20;
        if (!v.is_number_integer() || v.get<double>() < -static_cast<double>(kMaxPixels) ||
            v.get<double>() > static_cast<double>(kMaxPixels))
            throw ParseError(source, 0,
                             "camera: \"viewport\" values must be whole numbers of pixels "
                             "within +-1048576, got " +
                                 excerpt(v.dump()));
        cam.viewport[static_cast<std::size_t>(i)] = static_cast<int>(v.get<std::int64_t>());
    }
    if (cam.viewport[2] <= 0 || cam.viewport[3] <= 0)
        throw ParseError(source, 0, "camera: viewport width and height must be positive");
    return cam;
}

std::string camera_to_json(const Camera& camera)
{
    nlohmann::json j;
    auto flat = [](const Mat4d& m)
    {
        std::vector<double> v(16);
        for (int i = 0; i < 16; ++i)
            v[static_cast<std::size_t>(i)] = m(i % 4, i / 4);
        return v;
    };
    j["view"] = flat(camera.view);
    j["projection"] = flat(camera.projection);
    j["viewport"] = camera.viewport;
    return j.dump(2) + "\n";
}

Camera read_camera(const std::filesystem::path& path)
{
    const MappedFile file(path);
    return parse_camera(file.data(), path);
}

void write_camera(const Camera& camera, const std::filesystem::path& path)
{
    AtomicWriter out(path);
    out.write(camera_to_json(camera));
    out.commit();
}

} // namespace colorsurf::io
