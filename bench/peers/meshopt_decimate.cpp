// SPDX-License-Identifier: MIT
// colorsurf_meshopt_decimate IN OUT FACES: meshoptimizer 0.18's meshopt_simplify (border locked,
// no error limit) of a mesh file to FACES faces, for the side-by-side fidelity runs
// (scripts/fidelity.sh, docs/FIDELITY.md). meshoptimizer only picks new indices into the input's
// vertices, so the result keeps the input's colors; unused vertices are dropped on write.
#include "colorsurf/io/file.h"
#include "colorsurf/io/io.h"

#include <cfloat>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <meshoptimizer.h>
#include <vector>

int main(int argc, char** argv)
{
    using namespace colorsurf;
    if (argc != 4)
    {
        std::fprintf(stderr, "usage: %s IN OUT FACES\n", argv[0]);
        return 1;
    }
    io::install_signal_handlers(); // a tool, as colorsurf's CLI: files are mapped, not copied
    try
    {
        TriMesh m = io::read_mesh(argv[1]);
        const std::size_t target = std::strtoull(argv[3], nullptr, 10);
        std::vector<unsigned int> indices;
        indices.reserve(3 * m.face_count());
        for (const Face& f : m.faces)
            indices.insert(indices.end(), f.begin(), f.end());
        std::vector<unsigned int> out(indices.size());
        float error = 0.0f;
        const std::size_t count =
            meshopt_simplify(out.data(), indices.data(), indices.size(), m.positions.data()->data(),
                             m.vertex_count(), sizeof(Vec3f), 3 * target, FLT_MAX,
                             meshopt_SimplifyLockBorder, &error);
        m.faces.resize(count / 3);
        for (std::size_t i = 0; i < m.faces.size(); ++i)
            m.faces[i] = {out[3 * i], out[3 * i + 1], out[3 * i + 2]};
        // Keep only the vertices the faces use.
        std::vector<std::uint32_t> remap(m.vertex_count(), 0xffffffffu);
        TriMesh r;
        for (Face& f : m.faces)
            for (std::uint32_t& v : f)
            {
                if (remap[v] == 0xffffffffu)
                {
                    remap[v] = std::uint32_t(r.positions.size());
                    r.positions.push_back(m.positions[v]);
                    if (m.has_colors())
                        r.colors.push_back(m.colors[v]);
                }
                v = remap[v];
            }
        r.faces = std::move(m.faces);
        io::write_mesh(r, argv[2]);
        std::printf("{\"output_faces\": %zu, \"meshopt_error\": %g}\n", r.faces.size(),
                    double(error));
        return 0;
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "colorsurf_meshopt_decimate: %s\n", e.what());
        return 2;
    }
}
