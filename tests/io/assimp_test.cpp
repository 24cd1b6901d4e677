// SPDX-License-Identifier: MIT
// Our mesh files must load in another library (assimp), with the counts and colors we wrote.
#include "colorsurf/io/io.h"
#include "io/mesh_fixture.h"
#include "support/test_util.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <string>

namespace colorsurf
{
namespace
{

struct Case
{
    const char* extension;
    io::Encoding encoding;
    bool colors; // assimp reads the colors this format stores
};

class AssimpLoads : public testing::TestWithParam<Case>
{
};

TEST_P(AssimpLoads, OurFileWithItsCountsAndColors)
{
    const Case c = GetParam();
    test::TempDir dir;
    const io::Geometry g = test::grid_mesh();
    const auto path = dir / (std::string("m.") + c.extension);
    io::write(g.points, g.faces, path, {.encoding = c.encoding});

    Assimp::Importer importer;
    // Joining identical vertices undoes the per-corner copies some importers make (OBJ, STL).
    const aiScene* scene = importer.ReadFile(path.string(), aiProcess_JoinIdenticalVertices);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    std::size_t vertices = 0, faces = 0;
    bool colored = true;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
    {
        const aiMesh* mesh = scene->mMeshes[m];
        vertices += mesh->mNumVertices;
        faces += mesh->mNumFaces;
        colored = colored && mesh->HasVertexColors(0);
        for (unsigned f = 0; f < mesh->mNumFaces; ++f)
            ASSERT_EQ(mesh->mFaces[f].mNumIndices, 3u);
    }
    EXPECT_EQ(faces, g.faces.size());
    if (std::string(c.extension) == "stl")
    {
        // assimp gives each corner its face's normal (and color): corners of faces that differ
        // stay apart.
        EXPECT_GE(vertices, g.points.size());
        EXPECT_LE(vertices, 3 * g.faces.size());
    }
    else
        EXPECT_EQ(vertices, g.points.size());
    EXPECT_EQ(colored, c.colors);
}

INSTANTIATE_TEST_SUITE_P(Formats, AssimpLoads,
                         testing::Values(Case{"ply", io::Encoding::Default, true},
                                         Case{"ply", io::Encoding::Ascii, true},
                                         Case{"obj", io::Encoding::Default, true},
                                         Case{"stl", io::Encoding::Default, true},
                                         Case{"stl", io::Encoding::Ascii, false},
                                         Case{"off", io::Encoding::Default, true},
                                         Case{"gltf", io::Encoding::Default, true},
                                         Case{"glb", io::Encoding::Default, true}),
                         [](const auto& param_info)
                         {
                             return std::string(param_info.param.extension) +
                                    (param_info.param.encoding == io::Encoding::Ascii ? "_ascii"
                                                                                      : "");
                         });

} // namespace
} // namespace colorsurf
