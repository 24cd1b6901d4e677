// SPDX-License-Identifier: MIT
// libFuzzer target: the glTF reader (see mesh_reader_fuzz.h for what is checked). The first byte
// picks the path: a file as it is ('{', white space or the GLB magic's 'g': the checked-in .gltf
// and .glb seeds), or, for any other first byte, the rest wrapped in a well-formed GLB container
// (JSON chunk up to the first NUL byte, BIN chunk after it), so mutations reach the accessor and
// buffer checks behind the container instead of dying at its header.
#include "colorsurf/io/gltf.h"
#include "mesh_reader_fuzz.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

namespace
{

void append_u32(std::string& s, std::uint32_t v)
{
    s.append(reinterpret_cast<const char*>(&v), 4);
}

std::string wrap_glb(std::string_view rest)
{
    const std::size_t nul = rest.find('\0');
    std::string json(rest.substr(0, nul));
    std::string bin(nul == std::string_view::npos ? std::string_view() : rest.substr(nul + 1));
    json.resize((json.size() + 3) / 4 * 4, ' ');
    bin.resize((bin.size() + 3) / 4 * 4, '\0');
    std::string out;
    append_u32(out, 0x46546C67);
    append_u32(out, 2);
    append_u32(out, static_cast<std::uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
    append_u32(out, static_cast<std::uint32_t>(json.size()));
    append_u32(out, 0x4E4F534A);
    out += json;
    append_u32(out, static_cast<std::uint32_t>(bin.size()));
    append_u32(out, 0x004E4942);
    out += bin;
    return out;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0)
        return 0;
    const std::string_view all(reinterpret_cast<const char*>(data), size);
    const char c = all.front();
    const bool as_is = c == '{' || c == 'g' || c == ' ' || c == '\n' || c == '\r' || c == '\t';
    const std::string bytes = as_is ? std::string(all) : wrap_glb(all.substr(1));
    // Relative buffer files resolve under a directory that does not exist, so the data comes
    // from data URIs and the BIN chunk (a name climbing out with ".." can reach a real file,
    // which is then only read).
    return colorsurf::fuzz::check_mesh_reader(bytes,
                                              [](std::string_view in, bool lenient) {
                                                  return colorsurf::io::read_gltf(
                                                      in, "/nonexistent-fuzz-dir/fuzz.gltf",
                                                      {.lenient = lenient});
                                              });
}
