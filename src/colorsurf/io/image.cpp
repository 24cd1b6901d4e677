// SPDX-License-Identifier: MIT
#include "colorsurf/io/image.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/file.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdlib>
#include <exception>
#include <functional>
#include <memory>
#include <stb_image.h> // the implementation is Debian's libstb: no STB_*_IMPLEMENTATION here
#include <stb_image_write.h>
#include <string>

namespace colorsurf::io
{

namespace
{

enum class Kind
{
    None,
    Png,
    Jpeg,
    Bmp
};

Kind kind_of(const std::filesystem::path& path)
{
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".png")
        return Kind::Png;
    if (ext == ".jpg" || ext == ".jpeg")
        return Kind::Jpeg;
    if (ext == ".bmp")
        return Kind::Bmp;
    return Kind::None;
}

// stb hands the encoded bytes over in pieces; they go straight to `put`. No exception may
// cross stb's C frames: a failed write is kept and thrown after the encode.
struct Sink
{
    std::function<void(const void*, std::size_t)> put;
    std::exception_ptr error;
};

void append(void* context, void* data, int size)
{
    auto* sink = static_cast<Sink*>(context);
    if (sink->error)
        return;
    try
    {
        sink->put(data, static_cast<std::size_t>(size));
    }
    catch (...)
    {
        sink->error = std::current_exception();
    }
}

// Encodes `image` as `kind` into `put`; `name` names the picture in errors.
void encode(const Image& image, Kind kind, const std::string& name,
            std::function<void(const void*, std::size_t)> put)
{
    if (image.empty() ||
        image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
        throw InvalidInput(name + ": the picture is empty or its size is inconsistent");
    Sink sink{std::move(put), nullptr};
    int ok = 0;
    switch (kind)
    {
    case Kind::Png:
        ok = stbi_write_png_to_func(append, &sink, image.width, image.height, 3, image.rgb.data(),
                                    image.width * 3);
        break;
    case Kind::Jpeg:
        ok = stbi_write_jpg_to_func(append, &sink, image.width, image.height, 3, image.rgb.data(),
                                    92);
        break;
    case Kind::Bmp:
        ok = stbi_write_bmp_to_func(append, &sink, image.width, image.height, 3, image.rgb.data());
        break;
    case Kind::None:
        break;
    }
    if (sink.error)
        std::rethrow_exception(sink.error);
    if (!ok)
        throw IoError(name + ": could not encode the picture");
}

} // namespace

bool is_image_path(const std::filesystem::path& path)
{
    return kind_of(path) != Kind::None;
}

void write_image(const Image& image, const std::filesystem::path& path)
{
    const Kind kind = kind_of(path);
    if (kind == Kind::None)
        throw InvalidInput(path.string() + ": not a picture format (.png, .jpg, .jpeg or .bmp)");
    AtomicWriter out(path);
    encode(image, kind, path.string(),
           [&](const void* data, std::size_t size) { out.write(data, size); });
    out.commit();
}

std::vector<std::uint8_t> encode_image(const Image& image, std::string_view format)
{
    const Kind kind = kind_of(std::filesystem::path("x." + std::string(format)));
    if (kind == Kind::None)
        throw InvalidInput("encode_image: not a picture format: " + std::string(format) +
                           " (png, jpg, jpeg or bmp)");
    std::vector<std::uint8_t> bytes;
    encode(image, kind, "the " + std::string(format) + " picture",
           [&](const void* data, std::size_t size)
           {
               const auto* b = static_cast<const std::uint8_t*>(data);
               bytes.insert(bytes.end(), b, b + size);
           });
    return bytes;
}

Image read_image(const std::filesystem::path& path)
{
    const MappedFile file(path);
    const std::string_view bytes = file.data();
    if (bytes.size() > static_cast<std::size_t>(INT_MAX))
        throw ParseError(path, 0, "too large for a picture");
    int w = 0, h = 0, channels = 0;
    std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
        stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                              static_cast<int>(bytes.size()), &w, &h, &channels, 3),
        stbi_image_free);
    file.check_unchanged();
    if (!pixels)
        throw ParseError(
            path, 0,
            "not a picture stb can read (" +
                std::string(stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
    Image image(w, h);
    std::copy_n(pixels.get(), image.rgb.size(), image.rgb.begin());
    return image;
}

} // namespace colorsurf::io
