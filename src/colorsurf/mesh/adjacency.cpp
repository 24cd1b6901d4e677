// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/adjacency.h"

#include <algorithm>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace colorsurf::mesh
{

VertexAdjacency build_adjacency(std::span<const Face> faces, std::size_t vertex_count)
{
    VertexAdjacency adj;
    adj.kind.assign(vertex_count, VertexKind::Isolated);
    // Each face gives each of its corners two entries: (neighbour, the face's third corner).
    std::vector<std::uint32_t> count(vertex_count + 1, 0);
    for (const Face& f : faces)
    {
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
        {
            ++adj.degenerate_faces;
            continue;
        }
        for (const std::uint32_t v : f)
            count[v] += 2;
    }
    std::vector<std::uint32_t> start(vertex_count + 1, 0);
    for (std::size_t v = 0; v < vertex_count; ++v)
        start[v + 1] = start[v] + count[v];
    struct Entry
    {
        std::uint32_t neighbor, opposite;
    };
    std::vector<Entry> entries(start[vertex_count]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const Face& f : faces)
    {
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
            continue;
        for (int k = 0; k < 3; ++k)
        {
            const std::uint32_t a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
            entries[fill[a]++] = {b, c};
            entries[fill[a]++] = {c, b};
        }
    }
    // Per vertex: sort by neighbour and merge the copies of each edge (one per face on it).
    std::vector<std::uint32_t> unique(vertex_count, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertex_count, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                          {
                              Entry* b = entries.data() + start[v];
                              Entry* e = entries.data() + start[v + 1];
                              std::sort(b, e,
                                        [](const Entry& x, const Entry& y) {
                                            return x.neighbor != y.neighbor
                                                       ? x.neighbor < y.neighbor
                                                       : x.opposite < y.opposite;
                                        });
                              std::uint32_t n = 0;
                              for (Entry* p = b; p != e; ++p)
                                  n += p == b || p->neighbor != (p - 1)->neighbor;
                              unique[v] = n;
                          }
                      });
    adj.offsets.assign(vertex_count + 1, 0);
    for (std::size_t v = 0; v < vertex_count; ++v)
        adj.offsets[v + 1] = adj.offsets[v] + unique[v];
    const std::size_t slots = adj.offsets[vertex_count];
    adj.neighbors.resize(slots);
    adj.opposite.assign(2 * slots, VertexAdjacency::kNone);
    adj.faces_on_edge.assign(slots, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertex_count, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                          {
                              std::uint32_t slot = adj.offsets[v];
                              std::uint32_t border = 0;
                              bool non_manifold = false;
                              const Entry* b = entries.data() + start[v];
                              const Entry* e = entries.data() + start[v + 1];
                              for (const Entry* p = b; p != e;)
                              {
                                  const Entry* q = p;
                                  while (q != e && q->neighbor == p->neighbor)
                                      ++q;
                                  const auto copies = static_cast<std::size_t>(q - p);
                                  adj.neighbors[slot] = p->neighbor;
                                  adj.faces_on_edge[slot] =
                                      static_cast<std::uint8_t>(std::min<std::size_t>(copies, 255));
                                  adj.opposite[2 * slot] = p->opposite;
                                  if (copies >= 2)
                                      adj.opposite[2 * slot + 1] = (p + 1)->opposite;
                                  border += copies == 1;
                                  non_manifold = non_manifold || copies > 2;
                                  ++slot;
                                  p = q;
                              }
                              if (b == e)
                                  adj.kind[v] = VertexKind::Isolated;
                              else if (non_manifold || border > 2)
                                  adj.kind[v] = VertexKind::NonManifold;
                              else
                                  adj.kind[v] =
                                      border > 0 ? VertexKind::Boundary : VertexKind::Interior;
                          }
                      });
    return adj;
}

} // namespace colorsurf::mesh
