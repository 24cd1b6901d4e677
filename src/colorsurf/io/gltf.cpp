// SPDX-License-Identifier: MIT
#include "colorsurf/io/gltf.h"

#include "colorsurf/core/error.h"
#include "colorsurf/io/cloud_builder.h"
#include "colorsurf/io/face_builder.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace colorsurf::io
{

namespace
{

using Json = nlohmann::json;
static_assert(std::endian::native == std::endian::little, "glTF binary data is little endian");

constexpr std::uint32_t kGlbMagic = 0x46546C67; // "glTF"
constexpr std::uint32_t kJsonChunk = 0x4E4F534A;
constexpr std::uint32_t kBinChunk = 0x004E4942;
constexpr std::uint32_t kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123,
                        kUnsignedInt = 5125, kFloat = 5126;
constexpr std::uint32_t kArrayBuffer = 34962, kElementArrayBuffer = 34963;

// sRGB transfer function (IEC 61966-2-1): glTF vertex colors are linear.
double srgb_to_linear(double c)
{
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double linear_to_srgb(double l)
{
    return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

constexpr char kBase64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

std::string base64_encode(std::string_view bytes)
{
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < bytes.size(); i += 3)
    {
        const std::uint32_t v = (std::uint32_t{static_cast<unsigned char>(bytes[i])} << 16) |
                                (std::uint32_t{static_cast<unsigned char>(bytes[i + 1])} << 8) |
                                static_cast<unsigned char>(bytes[i + 2]);
        for (int s = 18; s >= 0; s -= 6)
            out += kBase64[(v >> s) & 63];
    }
    if (i < bytes.size())
    {
        std::uint32_t v = std::uint32_t{static_cast<unsigned char>(bytes[i])} << 16;
        if (i + 1 < bytes.size())
            v |= std::uint32_t{static_cast<unsigned char>(bytes[i + 1])} << 8;
        out += kBase64[(v >> 18) & 63];
        out += kBase64[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? kBase64[(v >> 6) & 63] : '=';
        out += '=';
    }
    return out;
}

// False on a character outside the alphabet (white space is skipped; '=' ends the data).
bool base64_decode(std::string_view text, std::string& out)
{
    std::array<int, 256> value{};
    value.fill(-1);
    for (int k = 0; k < 64; ++k)
        value[static_cast<unsigned char>(kBase64[k])] = k;
    out.clear();
    out.reserve(text.size() / 4 * 3);
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : text)
    {
        if (c == '=')
            break;
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t')
            continue;
        const int v = value[static_cast<unsigned char>(c)];
        if (v < 0)
            return false;
        acc = (acc << 6) | static_cast<std::uint32_t>(v);
        bits += 6;
        if (bits >= 8)
        {
            bits -= 8;
            out += static_cast<char>((acc >> bits) & 0xFF);
        }
    }
    return true;
}

std::uint32_t load_u32(const char* p)
{
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}

std::string percent_decode(std::string_view s)
{
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i)
    {
        auto hex = [](char c) -> int
        {
            if (c >= '0' && c <= '9')
                return c - '0';
            if (c >= 'a' && c <= 'f')
                return c - 'a' + 10;
            if (c >= 'A' && c <= 'F')
                return c - 'A' + 10;
            return -1;
        };
        if (s[i] == '%' && i + 2 < s.size() && hex(s[i + 1]) >= 0 && hex(s[i + 2]) >= 0)
        {
            out += static_cast<char>(hex(s[i + 1]) * 16 + hex(s[i + 2]));
            i += 2;
        }
        else
            out += s[i];
    }
    return out;
}

std::size_t component_size(std::uint32_t type)
{
    switch (type)
    {
    case kByte:
    case kUnsignedByte:
        return 1;
    case kShort:
    case kUnsignedShort:
        return 2;
    case kUnsignedInt:
    case kFloat:
        return 4;
    default:
        return 0;
    }
}

int component_count(std::string_view type)
{
    if (type == "SCALAR")
        return 1;
    if (type == "VEC2")
        return 2;
    if (type == "VEC3")
        return 3;
    if (type == "VEC4" || type == "MAT2")
        return 4;
    if (type == "MAT3")
        return 9;
    if (type == "MAT4")
        return 16;
    return 0;
}

// A checked view of an accessor's elements: element i, component c is at
// base + i * stride + c * component_size, every byte of which lies inside its buffer view.
struct Accessor
{
    std::string name;           // "accessor 3", for messages
    const char* base = nullptr; // null: no bufferView, all zeros
    std::size_t stride = 0;
    std::size_t count = 0;
    int components = 0;
    std::uint32_t component_type = kFloat;
    bool normalized = false;

    // The value as glTF defines it (normalized integers mapped to 0..1 or -1..1).
    double get(std::size_t i, int c) const
    {
        if (!base)
            return 0;
        const char* p =
            base + i * stride + static_cast<std::size_t>(c) * component_size(component_type);
        switch (component_type)
        {
        case kByte:
        {
            const auto v = static_cast<std::int8_t>(*p);
            return normalized ? std::fmax(v / 127.0, -1.0) : v;
        }
        case kUnsignedByte:
        {
            const auto v = static_cast<std::uint8_t>(*p);
            return normalized ? v / 255.0 : v;
        }
        case kShort:
        {
            std::int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::fmax(v / 32767.0, -1.0) : v;
        }
        case kUnsignedShort:
        {
            std::uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? v / 65535.0 : v;
        }
        case kUnsignedInt:
            return load_u32(p);
        default:
        {
            float v;
            std::memcpy(&v, p, 4);
            return v;
        }
        }
    }
};

class Reader
{
public:
    Reader(const std::filesystem::path& source, const ReadOptions& options,
           Diagnostics* diagnostics)
        : source_(source)
        , options_(options)
        , diagnostics_(diagnostics)
        , faces_(g_.faces, source, options, diagnostics)
    {
    }

    Geometry run(std::string_view data)
    {
        std::string_view json_text = data;
        if (data.size() >= 4 && load_u32(data.data()) == kGlbMagic)
            json_text = split_glb(data);
        parse_json(json_text);
        check_header();
        const auto instances = mesh_instances();
        check_instanced_size(instances, data.size());
        for (std::size_t k = 0; k < instances.size(); ++k)
        {
            report(options_.progress, "read", k, instances.size());
            add_mesh(instances[k].first, instances[k].second);
        }
        faces_.finish();
        ScanCloud& pts = g_.points;
        pts.end_line();
        channels_.finish(pts);
        if (pts.empty())
            warn(diagnostics_, source_.string() + ": holds no points");
        return std::move(g_);
    }

private:
    [[noreturn]] void fail(const std::string& message) const
    {
        throw ParseError(source_, 0, message);
    }

    // GLB: 12-byte header, then chunks of (length, type, data); the first is JSON.
    std::string_view split_glb(std::string_view data)
    {
        if (data.size() < 12)
            fail("GLB: expected a 12-byte header, the file has " + std::to_string(data.size()) +
                 " bytes");
        const std::uint32_t version = load_u32(data.data() + 4);
        if (version != 2)
            fail("GLB: version " + std::to_string(version) + ", expected 2");
        const std::uint32_t length = load_u32(data.data() + 8);
        if (length > data.size())
            fail("GLB: the header claims " + std::to_string(length) + " bytes, the file has " +
                 std::to_string(data.size()));
        if (length < data.size())
            warn(diagnostics_, source_.string() + ": " + std::to_string(data.size() - length) +
                                   " bytes after the GLB ignored");
        data = data.substr(0, length);
        std::string_view json;
        std::size_t at = 12;
        for (int chunk = 0; at < data.size(); ++chunk)
        {
            if (data.size() - at < 8)
                fail("GLB: chunk " + std::to_string(chunk) + " at byte " + std::to_string(at) +
                     ": expected an 8-byte chunk header");
            const std::uint32_t size = load_u32(data.data() + at);
            const std::uint32_t type = load_u32(data.data() + at + 4);
            at += 8;
            if (size > data.size() - at)
                fail("GLB: chunk " + std::to_string(chunk) + " claims " + std::to_string(size) +
                     " bytes, " + std::to_string(data.size() - at) + " remain");
            const std::string_view body = data.substr(at, size);
            at += size;
            if (chunk == 0)
            {
                if (type != kJsonChunk)
                    fail("GLB: chunk 0: expected the JSON chunk");
                json = body;
            }
            else if (type == kBinChunk && chunk == 1)
                bin_ = body;
        }
        if (json.data() == nullptr)
            fail("GLB: no JSON chunk");
        return json;
    }

    void parse_json(std::string_view text)
    {
        try
        {
            doc_ = Json::parse(text);
        }
        catch (const Json::parse_error& e)
        {
            std::size_t line = 1;
            for (std::size_t i = 0; i < std::min<std::size_t>(e.byte, text.size()); ++i)
                line += text[i] == '\n';
            throw ParseError(source_, line, std::string("malformed JSON (") + e.what() + ")");
        }
        catch (const Json::exception& e)
        {
            fail(std::string("unreadable JSON (") + e.what() + ")");
        }
        if (!doc_.is_object())
            fail("expected a JSON object at the top level");
    }

    void check_header()
    {
        const Json* asset = find(doc_, "asset");
        const Json* version = asset && asset->is_object() ? find(*asset, "version") : nullptr;
        if (!version || !version->is_string())
            fail("asset: expected \"version\": \"2.0\"");
        const std::string& v = version->get_ref<const std::string&>();
        if (v.substr(0, 2) != "2.")
            fail("asset: version " + excerpt(v) + " is not supported (glTF 2.0 only)");
        if (const Json* required = find(doc_, "extensionsRequired");
            required && required->is_array())
            for (const Json& e : *required)
                if (e.is_string() &&
                    (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression" ||
                     e == "KHR_meshopt_compression"))
                    fail("requires extension " + e.get<std::string>() +
                         ", whose compressed data colorsurf cannot decode");
    }

    static const Json* find(const Json& object, const char* key)
    {
        if (!object.is_object())
            return nullptr;
        const auto it = object.find(key);
        return it == object.end() ? nullptr : &*it;
    }

    // doc_[array][i] as an object, or fail naming it.
    const Json& element(const char* array, std::uint64_t i, const std::string& user) const
    {
        const Json* a = find(doc_, array);
        if (!a || !a->is_array() || i >= a->size())
            fail(user + ": refers to " + std::string(array) + " " + std::to_string(i) +
                 ", which does not exist");
        const Json& e = (*a)[static_cast<std::size_t>(i)];
        if (!e.is_object())
            fail(std::string(array) + " " + std::to_string(i) + ": expected a JSON object");
        return e;
    }

    std::uint64_t uint_field(const Json& object, const char* key, const std::string& where,
                             std::optional<std::uint64_t> fallback = std::nullopt) const
    {
        const Json* v = find(object, key);
        if (!v)
        {
            if (!fallback)
                fail(where + ": expected \"" + key + "\"");
            return *fallback;
        }
        if (!v->is_number_unsigned())
            fail(where + ": \"" + key + "\" must be a non-negative integer");
        return v->get<std::uint64_t>();
    }

    std::string_view buffer(std::uint64_t i, const std::string& user)
    {
        if (buffers_.size() <= i)
        {
            const Json* all = find(doc_, "buffers");
            if (!all || !all->is_array() || i >= all->size())
                fail(user + ": refers to buffer " + std::to_string(i) + ", which does not exist");
            buffers_.resize(all->size());
        }
        if (buffers_[i])
            return *buffers_[i];
        const Json& b = element("buffers", i, user);
        const std::string where = "buffer " + std::to_string(i);
        const std::uint64_t length = uint_field(b, "byteLength", where);
        std::string_view bytes;
        const Json* uri = find(b, "uri");
        if (!uri)
        {
            if (i != 0 || bin_.data() == nullptr)
                fail(where + ": no \"uri\" and no GLB BIN chunk to stand for it");
            bytes = bin_;
        }
        else if (!uri->is_string())
            fail(where + ": \"uri\" must be a string");
        else if (const std::string& text = uri->get_ref<const std::string&>();
                 text.rfind("data:", 0) == 0)
        {
            const std::size_t comma = text.find(',');
            if (comma == std::string::npos ||
                text.substr(0, comma).find(";base64") == std::string::npos)
                fail(where + ": expected a base64 data URI");
            owned_.push_back(std::make_unique<std::string>());
            if (!base64_decode(std::string_view(text).substr(comma + 1), *owned_.back()))
                fail(where + ": malformed base64 in the data URI");
            bytes = *owned_.back();
        }
        else
        {
            const std::string name = percent_decode(text);
            const std::filesystem::path relative(name);
            if (name.find("://") != std::string::npos || relative.is_absolute() ||
                relative.has_root_name())
                fail(where + ": only data URIs and relative file names are read, got " +
                     excerpt(text));
            for (const auto& part : relative)
                if (part == "..")
                    fail(where +
                         ": a buffer file must lie in the glTF file's folder or below "
                         "it, got " +
                         excerpt(text));
            const std::filesystem::path file = source_.parent_path() / relative;
            std::error_code ec;
            if (!std::filesystem::is_regular_file(file, ec))
                throw IoError(file.string() + ": " + where + " of " + source_.string() +
                              ": not found or not a regular file");
            files_.push_back(std::make_unique<MappedFile>(file));
            bytes = files_.back()->data();
        }
        if (bytes.size() < length)
            fail(where + ": byteLength is " + std::to_string(length) + ", the data holds " +
                 std::to_string(bytes.size()) + " bytes");
        buffers_[i] = bytes.substr(0, static_cast<std::size_t>(length));
        return *buffers_[i];
    }

    Accessor accessor(std::uint64_t i, const std::string& user)
    {
        const Json& a = element("accessors", i, user);
        Accessor acc;
        acc.name = "accessor " + std::to_string(i);
        if (find(a, "sparse"))
            fail(acc.name + ": sparse accessors are not supported");
        acc.component_type = static_cast<std::uint32_t>(
            std::min<std::uint64_t>(uint_field(a, "componentType", acc.name), 0xFFFFFFFFu));
        const std::size_t csize = component_size(acc.component_type);
        if (csize == 0)
            fail(acc.name + ": unknown componentType " + std::to_string(acc.component_type));
        const Json* type = find(a, "type");
        acc.components = type && type->is_string() ? component_count(type->get<std::string>()) : 0;
        if (acc.components == 0)
            fail(acc.name + ": expected \"type\" SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4");
        const std::uint64_t count = uint_field(a, "count", acc.name);
        if (count == 0)
            fail(acc.name + ": count must be at least 1");
        const Json* normalized = find(a, "normalized");
        acc.normalized = normalized && normalized->is_boolean() && normalized->get<bool>();
        const std::size_t element_size = csize * static_cast<std::size_t>(acc.components);
        acc.stride = element_size;
        if (!find(a, "bufferView"))
        {
            // No data: all zeros, as the specification says; bounded like real data.
            if (count > (std::uint64_t{1} << 16))
                fail(acc.name + ": count " + std::to_string(count) + " without data is too large");
            acc.count = static_cast<std::size_t>(count);
            return acc;
        }
        const std::uint64_t view_index = uint_field(a, "bufferView", acc.name);
        const Json& view = element("bufferViews", view_index, acc.name);
        const std::string vname = "bufferView " + std::to_string(view_index);
        const std::string_view data = buffer(uint_field(view, "buffer", vname), vname);
        const std::uint64_t view_offset = uint_field(view, "byteOffset", vname, 0);
        const std::uint64_t view_length = uint_field(view, "byteLength", vname);
        if (view_offset > data.size() || view_length > data.size() - view_offset)
            fail(vname + ": bytes " + std::to_string(view_offset) + " + " +
                 std::to_string(view_length) + " exceed its buffer of " +
                 std::to_string(data.size()) + " bytes");
        if (const Json* stride = find(view, "byteStride"))
        {
            const std::uint64_t s = uint_field(view, "byteStride", vname);
            if (!stride->is_number_unsigned() || s < 4 || s > 252 || s % 4 != 0)
                fail(vname + ": byteStride must be a multiple of 4 in 4..252, got " +
                     std::to_string(s));
            if (s < element_size)
                fail(vname + ": byteStride " + std::to_string(s) + " is less than " + acc.name +
                     "'s element size " + std::to_string(element_size));
            acc.stride = static_cast<std::size_t>(s);
        }
        const std::uint64_t offset = uint_field(a, "byteOffset", acc.name, 0);
        // The last element must end inside the view: offset + (count - 1) * stride + size.
        if (offset > view_length || element_size > view_length - offset ||
            (count - 1) > (view_length - offset - element_size) / acc.stride)
            fail(acc.name + ": " + std::to_string(count) + " elements of " +
                 std::to_string(element_size) + " bytes (stride " + std::to_string(acc.stride) +
                 ") from byte " + std::to_string(offset) + " exceed " + vname + "'s " +
                 std::to_string(view_length) + " bytes");
        acc.base = data.data() + view_offset + offset;
        acc.count = static_cast<std::size_t>(count);
        return acc;
    }

    // Meshes instanced by many nodes decode to many copies: refuse, before decoding, a file
    // that would grow past ReadOptions::max_expansion (counts read from the JSON alone; a
    // malformed entry counts 0 here and fails when it is decoded).
    void check_instanced_size(const std::vector<std::pair<std::uint64_t, Mat4d>>& instances,
                              std::size_t file_bytes) const
    {
        const Json* meshes = find(doc_, "meshes");
        const Json* accessors = find(doc_, "accessors");
        if (!meshes || !meshes->is_array() || !accessors || !accessors->is_array())
            return;
        auto vertices = [&](std::uint64_t m) -> std::uint64_t
        {
            std::uint64_t n = 0;
            if (m >= meshes->size())
                return 0;
            const Json* prims = find((*meshes)[m], "primitives");
            if (!prims || !prims->is_array())
                return 0;
            for (const Json& p : *prims)
            {
                const Json* attributes = find(p, "attributes");
                const Json* position = attributes ? find(*attributes, "POSITION") : nullptr;
                if (!position || !position->is_number_unsigned() ||
                    position->get<std::uint64_t>() >= accessors->size())
                    continue;
                const Json* count = find((*accessors)[position->get<std::size_t>()], "count");
                if (count && count->is_number_unsigned())
                    n += std::min<std::uint64_t>(count->get<std::uint64_t>(), 1ull << 40);
            }
            return n;
        };
        std::uint64_t total = 0;
        for (const auto& instance : instances)
            total += vertices(instance.first);
        // Buffers in files of their own count as part of the file.
        std::uint64_t bytes = file_bytes;
        if (const Json* buffers = find(doc_, "buffers"); buffers && buffers->is_array())
            for (const Json& b : *buffers)
                if (const Json* uri = find(b, "uri");
                    uri && uri->is_string() &&
                    uri->get_ref<const std::string&>().rfind("data:", 0) != 0)
                    if (const Json* length = find(b, "byteLength");
                        length && length->is_number_unsigned())
                        bytes += std::min<std::uint64_t>(length->get<std::uint64_t>(), 1ull << 40);
        constexpr std::uint64_t kBytesPerVertex = 12; // a float position, the least a vertex takes
        if (total * kBytesPerVertex > decoded_size_limit(bytes, options_))
            fail(std::to_string(instances.size()) + " mesh instances decode to " +
                 std::to_string(total) + " vertices, more than " +
                 readable_number(options_.max_expansion) + "x the " + std::to_string(bytes) +
                 " bytes of the file (raise the limit with --max-expansion)");
    }

    // The node hierarchy of the default scene flattened into (mesh, world matrix) pairs.
    std::vector<std::pair<std::uint64_t, Mat4d>> mesh_instances()
    {
        std::vector<std::pair<std::uint64_t, Mat4d>> out;
        const Json* nodes = find(doc_, "nodes");
        const Json* meshes = find(doc_, "meshes");
        const std::size_t mesh_count = meshes && meshes->is_array() ? meshes->size() : 0;
        if (!nodes || !nodes->is_array() || nodes->empty())
        {
            for (std::size_t m = 0; m < mesh_count; ++m)
                out.emplace_back(m, Mat4d::Identity());
            return out;
        }
        const std::size_t node_count = nodes->size();
        std::vector<std::uint64_t> roots;
        const Json* scenes = find(doc_, "scenes");
        if (scenes && scenes->is_array() && !scenes->empty())
        {
            const std::uint64_t s = uint_field(doc_, "scene", "the document", 0);
            const Json& scene = element("scenes", s, "\"scene\"");
            if (const Json* list = find(scene, "nodes"); list && list->is_array())
                for (const Json& n : *list)
                    roots.push_back(n.is_number_unsigned() ? n.get<std::uint64_t>() : node_count);
        }
        else
        {
            std::vector<bool> child(node_count, false);
            for (std::size_t n = 0; n < node_count; ++n)
                if (const Json* c = find((*nodes)[n], "children"); c && c->is_array())
                    for (const Json& k : *c)
                        if (k.is_number_unsigned() && k.get<std::uint64_t>() < node_count)
                            child[k.get<std::size_t>()] = true;
            for (std::size_t n = 0; n < node_count; ++n)
                if (!child[n])
                    roots.push_back(n);
        }
        std::vector<bool> visited(node_count, false);
        std::vector<std::pair<std::uint64_t, Mat4d>> stack;
        for (auto it = roots.rbegin(); it != roots.rend(); ++it)
            stack.emplace_back(*it, Mat4d::Identity());
        while (!stack.empty())
        {
            const auto [n, parent] = stack.back();
            stack.pop_back();
            const std::string name = "node " + std::to_string(n);
            const Json& node = element("nodes", n, "a scene");
            if (visited[static_cast<std::size_t>(n)])
                fail(name + ": appears twice in the node hierarchy");
            visited[static_cast<std::size_t>(n)] = true;
            const Mat4d world = parent * local_matrix(node, name);
            if (find(node, "mesh"))
            {
                if (!(std::abs(world.topLeftCorner<3, 3>().determinant()) > 1e-30))
                    fail(name +
                         ": its transform (with its parents') is singular, a zero scale or "
                         "matrix: every point of its mesh would collapse onto a plane or a point");
                out.emplace_back(uint_field(node, "mesh", name), world);
            }
            if (const Json* c = find(node, "children"); c && c->is_array())
                for (auto k = c->rbegin(); k != c->rend(); ++k)
                    stack.emplace_back(
                        k->is_number_unsigned() ? k->get<std::uint64_t>() : node_count, world);
        }
        return out;
    }

    std::vector<double> numbers(const Json& node, const char* key, std::size_t count,
                                const std::string& where) const
    {
        const Json* v = find(node, key);
        if (!v)
            return {};
        if (!v->is_array() || v->size() != count)
            fail(where + ": \"" + key + "\" must hold " + std::to_string(count) + " numbers");
        std::vector<double> out;
        for (const Json& x : *v)
        {
            if (!x.is_number() || !std::isfinite(x.get<double>()))
                fail(where + ": \"" + key + "\" must hold finite numbers");
            out.push_back(x.get<double>());
        }
        return out;
    }

    Mat4d local_matrix(const Json& node, const std::string& where) const
    {
        Mat4d m = Mat4d::Identity();
        if (const auto v = numbers(node, "matrix", 16, where); !v.empty())
        {
            for (int k = 0; k < 16; ++k)
                m(k % 4, k / 4) = v[static_cast<std::size_t>(k)]; // column-major
            return m;
        }
        const auto t = numbers(node, "translation", 3, where);
        const auto r = numbers(node, "rotation", 4, where);
        const auto s = numbers(node, "scale", 3, where);
        if (!r.empty())
        {
            Eigen::Quaterniond q(r[3], r[0], r[1], r[2]); // glTF stores x y z w
            if (q.norm() > 0)
                m.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
        }
        if (!s.empty())
            m.topLeftCorner<3, 3>() *= Vec3d(s[0], s[1], s[2]).asDiagonal();
        if (!t.empty())
            m.topRightCorner<3, 1>() = Vec3d(t[0], t[1], t[2]);
        return m;
    }

    void add_mesh(std::uint64_t mesh_index, const Mat4d& world)
    {
        const std::string name = "mesh " + std::to_string(mesh_index);
        const Json& mesh = element("meshes", mesh_index, "a node");
        const Json* primitives = find(mesh, "primitives");
        if (!primitives || !primitives->is_array())
            fail(name + ": expected \"primitives\"");
        for (std::size_t p = 0; p < primitives->size(); ++p)
            add_primitive((*primitives)[p], name + " primitive " + std::to_string(p), world);
    }

    void add_primitive(const Json& prim, const std::string& where, const Mat4d& world)
    {
        const Json* attributes = find(prim, "attributes");
        if (!attributes || !attributes->is_object() || !find(*attributes, "POSITION"))
        {
            warn(diagnostics_, source_.string() + ": " + where + " has no POSITION; skipped");
            return;
        }
        const std::uint64_t mode = uint_field(prim, "mode", where, 4);
        if (mode == 1 || mode == 2 || mode == 3)
        {
            warn(diagnostics_, source_.string() + ": " + where + " holds lines; skipped");
            return;
        }
        if (mode > 6)
            fail(where + ": unknown mode " + std::to_string(mode));

        const Accessor pos = accessor(uint_field(*attributes, "POSITION", where), where);
        if (pos.components != 3)
            fail(pos.name + " (POSITION): expected VEC3");
        std::optional<Accessor> color, normal;
        if (find(*attributes, "COLOR_0"))
        {
            color = accessor(uint_field(*attributes, "COLOR_0", where), where);
            if (color->components != 3 && color->components != 4)
                fail(color->name + " (COLOR_0): expected VEC3 or VEC4");
            if (color->count != pos.count)
                fail(color->name + " (COLOR_0): " + std::to_string(color->count) + " colors for " +
                     std::to_string(pos.count) + " positions");
        }
        if (find(*attributes, "NORMAL"))
        {
            normal = accessor(uint_field(*attributes, "NORMAL", where), where);
            if (normal->components != 3 || normal->count != pos.count)
                fail(normal->name + " (NORMAL): expected one VEC3 per position");
        }
        std::optional<Accessor> indices;
        if (find(prim, "indices"))
        {
            indices = accessor(uint_field(prim, "indices", where), where);
            if (indices->components != 1 || !(indices->component_type == kUnsignedByte ||
                                              indices->component_type == kUnsignedShort ||
                                              indices->component_type == kUnsignedInt))
                fail(indices->name + " (indices): expected SCALAR unsigned byte, short or int");
        }

        ScanCloud& pts = g_.points;
        if (pts.size() + pos.count > 0xFFFFFFF0u)
            fail(where + ": more than 2^32 vertices in all");
        if (!frame_)
        {
            // The first instance's large translation becomes the origin (see read_gltf).
            const Vec3d t = world.topRightCorner<3, 1>();
            if (options_.shift_large_coordinates && t.cwiseAbs().maxCoeff() > kShiftThreshold)
                pts.origin = t;
            frame_.emplace(pts, options_.shift_large_coordinates);
        }
        const bool colored = color.has_value();
        channels_.begin_mesh(colored, normal.has_value(), pts.size());
        const Eigen::Matrix3d linear = world.topLeftCorner<3, 3>();
        const bool untransformed = linear.isIdentity(0);
        const Eigen::Matrix3d normal_matrix = untransformed
                                                  ? Eigen::Matrix3d::Identity()
                                                  : Eigen::Matrix3d(linear.inverse().transpose());
        const std::int64_t base = faces_.file_vertex_count();
        pts.positions.reserve(pts.size() + pos.count);
        for (std::size_t i = 0; i < pos.count; ++i)
        {
            const Vec3d local(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2));
            const Vec3d w = untransformed ? Vec3d(local + world.topRightCorner<3, 1>())
                                          : Vec3d((world * local.homogeneous()).head<3>());
            if (!frame_->fits(w.x(), w.y(), w.z()))
            {
                faces_.reject(0, pos.name + " (POSITION): element " + std::to_string(i) +
                                     " is not finite");
                faces_.add_vertex(false);
                continue;
            }
            pts.positions.push_back((*frame_)(w.x(), w.y(), w.z()));
            faces_.add_vertex(true);
            if (channels_.any_color())
            {
                Rgb8 c = MeshChannels::kWhite;
                if (colored)
                {
                    auto byte = [&](int k)
                    {
                        const double l = color->get(i, k);
                        const double s = linear_to_srgb(std::fmin(std::fmax(l, 0.0), 1.0));
                        return static_cast<std::uint8_t>(std::lround(s * 255.0));
                    };
                    c = {byte(0), byte(1), byte(2)};
                }
                channels_.add_color(c);
            }
            if (normal)
            {
                // Normals are unit by the specification: kept as stored unless transformed.
                Vec3d n(normal->get(i, 0), normal->get(i, 1), normal->get(i, 2));
                if (!untransformed)
                    n = normal_matrix * n;
                if (!n.allFinite())
                    n.setZero();
                else if (!untransformed && n.norm() > 0)
                    n.normalize();
                channels_.add_normal(n.cast<float>());
            }
        }
        if (mode == 0)
            return;
        const std::size_t corner_count = indices ? indices->count : pos.count;
        auto corner = [&](std::size_t k) -> std::int64_t {
            return indices ? static_cast<std::int64_t>(indices->get(k, 0))
                           : static_cast<std::int64_t>(k);
        };
        std::size_t triangles = 0;
        if (mode == 4)
        {
            triangles = corner_count / 3;
            if (corner_count % 3 != 0)
                warn(diagnostics_, source_.string() + ": " + where + ": " +
                                       std::to_string(corner_count % 3) +
                                       " indices after the last triangle ignored");
        }
        else
            triangles = corner_count >= 3 ? corner_count - 2 : 0;
        const std::string what = where + " triangle";
        for (std::size_t t = 0; t < triangles; ++t)
        {
            std::array<std::int64_t, 3> v{};
            if (mode == 4)
                v = {corner(3 * t), corner(3 * t + 1), corner(3 * t + 2)};
            else if (mode == 5) // strip: every other triangle reversed to keep the winding
                v = t % 2 == 0
                        ? std::array<std::int64_t, 3>{corner(t), corner(t + 1), corner(t + 2)}
                        : std::array<std::int64_t, 3>{corner(t + 1), corner(t), corner(t + 2)};
            else
                v = {corner(0), corner(t + 1), corner(t + 2)};
            bool ok = true;
            for (std::int64_t& c : v)
            {
                if (c >= static_cast<std::int64_t>(pos.count))
                {
                    faces_.reject(0, what + " " + std::to_string(t) + ": vertex index " +
                                         std::to_string(c) + " is out of range (" +
                                         std::to_string(pos.count) + " positions)");
                    ok = false;
                    break;
                }
                c += base;
            }
            if (ok)
                faces_.add_polygon(v, 0, what + " " + std::to_string(t));
        }
    }

    const std::filesystem::path& source_;
    const ReadOptions& options_;
    Diagnostics* diagnostics_;
    Geometry g_;
    FaceBuilder faces_;
    std::optional<LocalFrame> frame_;
    Json doc_;
    std::string_view bin_;
    std::vector<std::optional<std::string_view>> buffers_;
    std::vector<std::unique_ptr<std::string>> owned_;
    std::vector<std::unique_ptr<MappedFile>> files_;
    MeshChannels channels_;

public:
    /// Throws when a buffer file shrank while it was read (MappedFile::changed()).
    void check_buffer_files() const
    {
        for (const auto& file : files_)
            file->check_unchanged();
    }
};

// The JSON and the binary buffer of one file; the JSON's buffer 0 has no uri yet.
struct Document
{
    nlohmann::ordered_json json;
    std::string bin;
};

template <class T>
void append(std::string& bin, const T& value)
{
    bin.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// One mesh's accessors and views appended to d (its BIN data at the end of d.bin); returns the
// primitive.
nlohmann::ordered_json add_mesh(Document& d, nlohmann::ordered_json& views,
                                nlohmann::ordered_json& accessors, const ScanCloud& points,
                                std::span<const Face> faces, const WriteOptions& options)
{
    using OJson = nlohmann::ordered_json;
    const std::size_t n = points.size();
    const std::size_t total = n * 12 + (points.has_colors() ? n * 8 : 0) +
                              (points.has_normals() ? n * 12 : 0) + faces.size() * 12;
    d.bin.reserve(d.bin.size() + total);
    OJson attributes = OJson::object();
    auto add_view = [&](std::size_t offset, std::uint32_t target)
    {
        views.push_back({{"buffer", 0},
                         {"byteOffset", offset},
                         {"byteLength", d.bin.size() - offset},
                         {"target", target}});
        return views.size() - 1;
    };

    std::size_t offset = d.bin.size();
    Vec3f lo = points.positions[0], hi = points.positions[0];
    for (const Vec3f& p : points.positions)
    {
        for (int a = 0; a < 3; ++a)
            append(d.bin, p[a]);
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    report(options.progress, "write", n / 2, n);
    accessors.push_back({{"bufferView", add_view(offset, kArrayBuffer)},
                         {"componentType", kFloat},
                         {"count", n},
                         {"type", "VEC3"},
                         {"min", {lo.x(), lo.y(), lo.z()}},
                         {"max", {hi.x(), hi.y(), hi.z()}}});
    attributes["POSITION"] = accessors.size() - 1;

    if (points.has_colors())
    {
        // 16-bit linear values: enough that every 8-bit sRGB value comes back exactly.
        std::array<std::uint16_t, 256> linear{};
        for (unsigned c = 0; c < 256; ++c)
            linear[c] = static_cast<std::uint16_t>(std::lround(srgb_to_linear(c / 255.0) * 65535));
        offset = d.bin.size();
        for (const Rgb8& c : points.colors)
        {
            append(d.bin, linear[c.r]);
            append(d.bin, linear[c.g]);
            append(d.bin, linear[c.b]);
            append(d.bin, std::uint16_t{65535});
        }
        accessors.push_back({{"bufferView", add_view(offset, kArrayBuffer)},
                             {"componentType", kUnsignedShort},
                             {"normalized", true},
                             {"count", n},
                             {"type", "VEC4"}});
        attributes["COLOR_0"] = accessors.size() - 1;
    }
    if (points.has_normals())
    {
        offset = d.bin.size();
        for (const Vec3f& v : points.normals)
            for (int a = 0; a < 3; ++a)
                append(d.bin, v[a]);
        accessors.push_back({{"bufferView", add_view(offset, kArrayBuffer)},
                             {"componentType", kFloat},
                             {"count", n},
                             {"type", "VEC3"}});
        attributes["NORMAL"] = accessors.size() - 1;
    }
    // One matte, non-metallic material for every primitive: without one a viewer uses the
    // specification's default (metallic 1), which shows vertex colors dark and mirror-like. Its
    // base color is white, so COLOR_0 is the surface color; double sided, since scans are open
    // surfaces seen from both sides. Points without normals are drawn unlit in that color.
    OJson primitive = {
        {"attributes", attributes}, {"mode", faces.empty() ? 0 : 4}, {"material", 0}};
    if (!faces.empty())
    {
        offset = d.bin.size();
        for (const Face& f : faces)
            for (std::uint32_t v : f)
                append(d.bin, v);
        accessors.push_back({{"bufferView", add_view(offset, kElementArrayBuffer)},
                             {"componentType", kUnsignedInt},
                             {"count", faces.size() * 3},
                             {"type", "SCALAR"}});
        primitive["indices"] = accessors.size() - 1;
    }
    return primitive;
}

Document build(std::span<const GltfMesh> meshes, const WriteOptions& options)
{
    using OJson = nlohmann::ordered_json;
    Document d;
    d.json["asset"] = {{"version", "2.0"}, {"generator", "colorsurf"}};
    OJson views = OJson::array(), accessors = OJson::array(), nodes = OJson::array(),
          mesh_list = OJson::array();
    for (const GltfMesh& m : meshes)
    {
        if (m.points.size() == 0)
            continue;
        mesh_list.push_back({{"primitives", OJson::array({add_mesh(d, views, accessors, m.points,
                                                                   m.faces, options)})}});
        OJson node = {{"mesh", mesh_list.size() - 1}};
        if (!m.name.empty())
            node["name"] = m.name;
        if (!m.points.origin.isZero())
            node["translation"] = {m.points.origin.x(), m.points.origin.y(), m.points.origin.z()};
        nodes.push_back(std::move(node));
    }
    if (nodes.empty())
        return d;
    if (nodes.size() > 1)
    {
        // Levels of detail (MSFT_lod): the scene shows the first node, which lists the coarser
        // ones; a viewer without the extension shows the first.
        OJson ids = OJson::array();
        for (std::size_t i = 1; i < nodes.size(); ++i)
            ids.push_back(i);
        nodes[0]["extensions"] = {{"MSFT_lod", {{"ids", ids}}}};
        d.json["extensionsUsed"] = OJson::array({"MSFT_lod"});
    }
    d.json["scene"] = 0;
    d.json["scenes"] = OJson::array({{{"nodes", {0}}}});
    d.json["nodes"] = std::move(nodes);
    d.json["meshes"] = std::move(mesh_list);
    d.json["materials"] = OJson::array({{{"name", "colorsurf matte"},
                                         {"pbrMetallicRoughness",
                                          {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
                                           {"metallicFactor", 0.0},
                                           {"roughnessFactor", 1.0}}},
                                         {"doubleSided", true}}});
    d.json["buffers"] = OJson::array({{{"byteLength", d.bin.size()}}});
    d.json["bufferViews"] = std::move(views);
    d.json["accessors"] = std::move(accessors);
    return d;
}

} // namespace

Geometry read_gltf(std::string_view data, const std::filesystem::path& source,
                   const ReadOptions& options, Diagnostics* diagnostics)
{
    Reader reader(source, options, diagnostics);
    Geometry g = reader.run(data);
    reader.check_buffer_files();
    report(options.progress, "read", data.size(), data.size());
    return g;
}

namespace
{

std::size_t point_count(std::span<const GltfMesh> meshes)
{
    std::size_t n = 0;
    for (const GltfMesh& m : meshes)
        n += m.points.size();
    return n;
}

} // namespace

void write_gltf(std::span<const GltfMesh> meshes, AtomicWriter& out, const WriteOptions& options)
{
    Document d = build(meshes, options);
    if (!d.bin.empty())
        d.json["buffers"][0]["uri"] =
            "data:application/octet-stream;base64," + base64_encode(d.bin);
    out.write(d.json.dump(1));
    out.write("\n");
    report(options.progress, "write", point_count(meshes), point_count(meshes));
}

void write_glb(std::span<const GltfMesh> meshes, AtomicWriter& out, const WriteOptions& options)
{
    const Document d = build(meshes, options);
    std::string json = d.json.dump();
    json.resize((json.size() + 3) / 4 * 4, ' ');
    const std::size_t bin_size = (d.bin.size() + 3) / 4 * 4;
    const std::size_t total = 12 + 8 + json.size() + (d.bin.empty() ? 0 : 8 + bin_size);
    if (total > 0xFFFFFFFFu)
        throw InvalidInput("GLB: " + std::to_string(total) +
                           " bytes exceed the format's 4 GiB limit");
    const std::uint32_t header[3] = {kGlbMagic, 2, static_cast<std::uint32_t>(total)};
    out.write(header, sizeof header);
    const std::uint32_t json_chunk[2] = {static_cast<std::uint32_t>(json.size()), kJsonChunk};
    out.write(json_chunk, sizeof json_chunk);
    out.write(json);
    if (!d.bin.empty())
    {
        const std::uint32_t bin_chunk[2] = {static_cast<std::uint32_t>(bin_size), kBinChunk};
        out.write(bin_chunk, sizeof bin_chunk);
        out.write(d.bin);
        out.write(std::string(bin_size - d.bin.size(), '\0'));
    }
    report(options.progress, "write", point_count(meshes), point_count(meshes));
}

void write_gltf(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
                const WriteOptions& options)
{
    const GltfMesh mesh{points, faces, {}};
    write_gltf(std::span<const GltfMesh>(&mesh, 1), out, options);
}

void write_glb(const ScanCloud& points, std::span<const Face> faces, AtomicWriter& out,
               const WriteOptions& options)
{
    const GltfMesh mesh{points, faces, {}};
    write_glb(std::span<const GltfMesh>(&mesh, 1), out, options);
}

} // namespace colorsurf::io
