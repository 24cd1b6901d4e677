// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/gltf.h"
#include "colorsurf/io/io.h"
#include "io/mesh_fixture.h"
#include "support/test_util.h"

#include <cstring>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

class GltfFlavour : public testing::TestWithParam<const char*>
{
};

TEST_P(GltfFlavour, RoundTripKeepsPositionsColorsNormalsAndFacesExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.normals = true});
    const auto path = dir / (std::string("m.") + GetParam());
    io::write(g.points, g.faces, path);
    Diagnostics d;
    const io::Geometry back = io::read(path, {}, &d);
    EXPECT_EQ(d.warning_count, 0u);
    EXPECT_EQ(back.points.positions, g.points.positions);
    EXPECT_EQ(back.points.colors, g.points.colors);
    EXPECT_EQ(back.points.normals, g.points.normals);
    EXPECT_EQ(back.faces, g.faces);
}

TEST_P(GltfFlavour, EveryEightBitColorComesBackExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::color_ramp();
    const auto path = dir / (std::string("ramp.") + GetParam());
    io::write(g.points, g.faces, path);
    EXPECT_EQ(io::read(path).points.colors, g.points.colors);
}

TEST_P(GltfFlavour, SurveyOriginIsTheNodeTranslationAndComesBackExactly)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.origin = Vec3d(512345.25, 6123456.5, 300)});
    const auto path = dir / (std::string("s.") + GetParam());
    io::write(g.points, g.faces, path);
    const io::Geometry back = io::read(path);
    EXPECT_EQ(back.points.origin, g.points.origin);
    EXPECT_EQ(back.points.positions, g.points.positions);
}

TEST_P(GltfFlavour, PointsAreModeZeroAndAnEmptyCloudIsAValidFile)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh();
    const auto path = dir / (std::string("p.") + GetParam());
    io::write_scan(g.points, path);
    const io::Geometry back = io::read(path);
    EXPECT_TRUE(back.faces.empty());
    EXPECT_EQ(back.points.positions, g.points.positions);

    io::write_scan(ScanCloud{}, path);
    Diagnostics d;
    EXPECT_TRUE(io::read(path, {}, &d).points.empty());
    EXPECT_EQ(d.warning_count, 1u);
}

INSTANTIATE_TEST_SUITE_P(All, GltfFlavour, testing::Values("gltf", "glb"));

TEST(WriteGltf, JsonFollowsTheSpecification)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh({.origin = Vec3d(1e6, 0, 0)});
    io::write(g.points, g.faces, dir / "m.gltf");
    const auto j = nlohmann::json::parse(test::read_file(dir / "m.gltf"));
    EXPECT_EQ(j["asset"]["version"], "2.0");
    EXPECT_EQ(j["asset"]["generator"], "colorsurf");
    EXPECT_EQ(j["nodes"][0]["translation"][0], 1e6);
    const auto& prim = j["meshes"][0]["primitives"][0];
    EXPECT_EQ(prim["mode"], 4);
    const auto& pos = j["accessors"][prim["attributes"]["POSITION"].get<int>()];
    EXPECT_EQ(pos["componentType"], 5126);
    ASSERT_TRUE(pos.contains("min") && pos.contains("max"));
    EXPECT_EQ(pos["max"][0].get<double>(), static_cast<double>(g.points.positions.back().x()));
    const auto& color = j["accessors"][prim["attributes"]["COLOR_0"].get<int>()];
    EXPECT_EQ(color["componentType"], 5123);
    EXPECT_EQ(color["normalized"], true);
    EXPECT_EQ(color["type"], "VEC4");
    const auto& indices = j["accessors"][prim["indices"].get<int>()];
    EXPECT_EQ(indices["componentType"], 5125);
    EXPECT_EQ(j["bufferViews"][indices["bufferView"].get<int>()]["target"], 34963);
    for (const auto& view : j["bufferViews"])
        EXPECT_EQ(view["byteOffset"].get<int>() % 4, 0);
}

TEST(WriteGltf, EveryPrimitiveUsesOneMatteNonMetallicMaterial)
{
    // Without a material, viewers use glTF's default (metallic 1): colors show dark.
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh();
    io::write(g.points, g.faces, dir / "m.gltf");
    io::write_scan(g.points, dir / "p.gltf");
    for (const char* name : {"m.gltf", "p.gltf"})
    {
        SCOPED_TRACE(name);
        const auto j = nlohmann::json::parse(test::read_file(dir / name));
        ASSERT_EQ(j["materials"].size(), 1u);
        const auto& m = j["materials"][0];
        EXPECT_TRUE(m.contains("name"));
        EXPECT_EQ(m["pbrMetallicRoughness"]["baseColorFactor"],
                  nlohmann::json({1.0, 1.0, 1.0, 1.0}));
        EXPECT_EQ(m["pbrMetallicRoughness"]["metallicFactor"], 0.0);
        EXPECT_EQ(m["pbrMetallicRoughness"]["roughnessFactor"], 1.0);
        EXPECT_EQ(m["doubleSided"], true);
        for (const auto& mesh : j["meshes"])
            for (const auto& prim : mesh["primitives"])
                EXPECT_EQ(prim["material"], 0);
    }
    const io::Geometry back = io::read(dir / "m.gltf");
    EXPECT_EQ(back.faces, g.faces);
}

TEST(WriteGlb, ContainerIsAlignedAndPadded)
{
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh();
    io::write(g.points, g.faces, dir / "m.glb");
    const std::string b = test::read_file(dir / "m.glb");
    std::uint32_t header[5];
    ASSERT_GE(b.size(), sizeof header);
    std::memcpy(header, b.data(), sizeof header);
    EXPECT_EQ(header[0], 0x46546C67u);
    EXPECT_EQ(header[1], 2u);
    EXPECT_EQ(header[2], b.size());
    EXPECT_EQ(header[3] % 4, 0u);
    EXPECT_EQ(header[4], 0x4E4F534Au);
    const std::string json = b.substr(20, header[3]);
    const std::size_t last = json.find_last_not_of(' '); // only spaces pad the JSON chunk
    ASSERT_NE(last, std::string::npos);
    EXPECT_EQ(json[last], '}');
    std::uint32_t bin[2];
    std::memcpy(bin, b.data() + 20 + header[3], sizeof bin);
    EXPECT_EQ(bin[1], 0x004E4942u);
    EXPECT_EQ(bin[0] % 4, 0u);
    EXPECT_EQ(20 + header[3] + 8 + bin[0], b.size());
}

// A file as other tools write them: an external .bin, interleaved attributes with byteStride,
// ubyte VEC3 colors, ushort indices, a node hierarchy with scale and translation.
TEST(ReadGltf, ForeignLayoutsAreUnderstood)
{
    test::TempDir dir;
    std::string bin;
    auto put = [&bin](const auto& v) { bin.append(reinterpret_cast<const char*>(&v), sizeof v); };
    const float pos[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (int i = 0; i < 3; ++i)
    {
        for (float c : pos[i])
            put(c);
        const std::uint8_t color[4] = {255, static_cast<std::uint8_t>(i == 1 ? 255 : 0), 0, 0};
        put(color);
    }
    const std::uint16_t idx[4] = {0, 1, 2, 0}; // padded to 4 bytes
    put(idx);
    test::write_file(dir / "my data.bin", bin);
    const nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes",
         {{{"children", {1}}, {"translation", {10, 0, 0}}}, {{"mesh", 0}, {"scale", {2, 2, 2}}}}},
        {"meshes",
         {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}}}, {"indices", 2}}}}}}},
        {"buffers", {{{"byteLength", bin.size()}, {"uri", "my%20data.bin"}}}},
        {"bufferViews",
         {{{"buffer", 0}, {"byteLength", 48}, {"byteStride", 16}},
          {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 6}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
          {{"bufferView", 0},
           {"byteOffset", 12},
           {"componentType", 5121},
           {"normalized", true},
           {"count", 3},
           {"type", "VEC3"}},
          {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}}}};
    test::write_file(dir / "foreign.gltf", j.dump());
    const auto g = io::read(dir / "foreign.gltf");
    ASSERT_EQ(g.points.size(), 3u);
    EXPECT_EQ(g.points.world(1), Vec3d(12, 0, 0));
    EXPECT_EQ(g.points.world(2), Vec3d(10, 2, 0));
    EXPECT_EQ(g.points.colors[1], (Rgb8{255, 255, 0}));
    ASSERT_EQ(g.faces.size(), 1u);
    EXPECT_EQ(g.faces[0], (Face{0, 1, 2}));
}

struct BadGltfFile
{
    const char* name;
    const char* where;
    const char* says;
};

class ReadGltfBadFile : public testing::TestWithParam<BadGltfFile>
{
};

TEST_P(ReadGltfBadFile, IsAnErrorNamingFileAndElement)
{
    const BadGltfFile bad = GetParam();
    EXPECT_THAT(
        [&] { (void)io::read(test::data_dir() / "bad" / bad.name); },
        ThrowsMessage<ParseError>(testing::AllOf(HasSubstr(bad.where), HasSubstr(bad.says))));
}

INSTANTIATE_TEST_SUITE_P(
    FailureModes, ReadGltfBadFile,
    testing::Values(
        BadGltfFile{"gltf_malformed_json.gltf", "gltf_malformed_json.gltf:4: ", "malformed JSON"},
        BadGltfFile{"gltf_version_1.gltf", "gltf_version_1.gltf: ", "asset: version '1.0'"},
        BadGltfFile{
            "gltf_accessor_exceeds_view.gltf", "gltf_accessor_exceeds_view.gltf: accessor 0: ",
            "4 elements of 12 bytes (stride 12) from byte 0 exceed bufferView 0's 36 bytes"},
        BadGltfFile{
            "gltf_view_exceeds_buffer.gltf",
            "gltf_view_exceeds_buffer.gltf: bufferView 1: ", "exceed its buffer of 48 bytes"},
        BadGltfFile{"gltf_index_out_of_range.gltf", "gltf_index_out_of_range.gltf: mesh 0 ",
                    "primitive 0 triangle 0: vertex index 5 is out of range (3 positions)"},
        BadGltfFile{"gltf_missing_accessor.gltf",
                    "gltf_missing_accessor.gltf: ", "refers to accessors 7, which does not exist"},
        BadGltfFile{"gltf_sparse.gltf", "gltf_sparse.gltf: accessor 0: ", "sparse accessors"},
        BadGltfFile{"gltf_bad_base64.gltf", "gltf_bad_base64.gltf: buffer 0: ", "malformed base64"},
        BadGltfFile{"gltf_absolute_uri.gltf",
                    "gltf_absolute_uri.gltf: buffer 0: ", "only data URIs and relative file names"},
        BadGltfFile{"gltf_parent_uri.gltf", "gltf_parent_uri.gltf: buffer 0: ",
                    "must lie in the glTF file's folder or below it"},
        BadGltfFile{"gltf_bad_component_type.gltf",
                    "gltf_bad_component_type.gltf: accessor 0: ", "unknown componentType 5130"},
        BadGltfFile{"gltf_node_cycle.gltf", "gltf_node_cycle.gltf: node 0: ", "appears twice"},
        BadGltfFile{"glb_truncated.glb", "glb_truncated.glb: GLB: ", "the header claims"},
        BadGltfFile{"glb_version_1.glb", "glb_version_1.glb: GLB: ", "version 1, expected 2"},
        BadGltfFile{"glb_first_chunk_not_json.glb",
                    "glb_first_chunk_not_json.glb: GLB: ", "chunk 0: expected the JSON chunk"},
        BadGltfFile{"glb_chunk_too_long.glb", "glb_chunk_too_long.glb: GLB: ", "chunk 0 claims"},
        BadGltfFile{"glb_no_bin_chunk.glb",
                    "glb_no_bin_chunk.glb: buffer 0: ", "no \"uri\" and no GLB BIN chunk"}),
    [](const auto& param_info)
    {
        std::string n = param_info.param.name;
        return n.substr(0, n.find('.'));
    });

// One triangle in a data URI, drawn by `nodes` (the scene's roots, all naming mesh 0).
nlohmann::json instanced_triangle(const nlohmann::json& nodes)
{
    const std::string bin_base64 = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"; // 3 x VEC3
    nlohmann::json roots = nlohmann::json::array();
    for (std::size_t i = 0; i < nodes.size(); ++i)
        roots.push_back(i);
    return {{"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", roots}}}},
            {"nodes", nodes},
            {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
            {"buffers",
             {{{"byteLength", 36}, {"uri", "data:application/octet-stream;base64," + bin_base64}}}},
            {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
            {"accessors",
             {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}}}};
}

TEST(ReadGltf, ASingularNodeTransformIsAnErrorNotACollapsedMesh)
{
    test::TempDir dir;
    const auto path = dir / "flat.gltf";
    test::write_file(path, instanced_triangle({{{"mesh", 0}, {"scale", {1, 0, 1}}}}).dump());
    EXPECT_THAT([&] { (void)io::read(path); },
                ThrowsMessage<ParseError>(HasSubstr("node 0: its transform")));
    test::write_file(
        path, instanced_triangle({{{"mesh", 0}, {"matrix", std::vector<double>(16, 0.0)}}}).dump());
    EXPECT_THAT([&] { (void)io::read(path); }, ThrowsMessage<ParseError>(HasSubstr("is singular")));
    test::write_file(path, instanced_triangle({{{"mesh", 0}, {"scale", {2, 2, 2}}}}).dump());
    EXPECT_EQ(io::read(path).points.size(), 3u);
}

TEST(ReadGltf, InstancingBeyondTheExpansionLimitIsRefusedBeforeDecoding)
{
    test::TempDir dir;
    const auto path = dir / "many.gltf";
    nlohmann::json nodes = nlohmann::json::array();
    for (int i = 0; i < 200; ++i)
        nodes.push_back({{"mesh", 0}, {"translation", {i, 0, 0}}});
    test::write_file(path, instanced_triangle(nodes).dump());
    // 200 x 3 vertices x 12 bytes = 7200 decoded bytes from a file of some 6 KB.
    EXPECT_EQ(io::read(path, {.max_expansion = 4, .decoded_bytes_floor = 0}).points.size(), 600u);
    EXPECT_THAT([&] { (void)io::read(path, {.max_expansion = 0.5, .decoded_bytes_floor = 0}); },
                ThrowsMessage<ParseError>(AllOf(HasSubstr("200 mesh instances decode to 600 "
                                                          "vertices"),
                                                HasSubstr("--max-expansion"))));
}

TEST(ReadGltf, LenientSkipsTrianglesWithBadIndices)
{
    Diagnostics d;
    const auto g =
        io::read(test::data_dir() / "bad" / "gltf_index_out_of_range.gltf", {.lenient = true}, &d);
    EXPECT_EQ(d.skipped, 1u);
    EXPECT_EQ(g.points.size(), 3u);
    EXPECT_TRUE(g.faces.empty());
}

} // namespace
} // namespace colorsurf
