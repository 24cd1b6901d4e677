// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/adjacency.h"

#include <algorithm>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace colorsurf::mesh
{
namespace
{

// Whether the faces around v form one fan: walking from face to face across v's edges (from a
// border edge, if v has one) reaches every neighbour. Two closed fans that share only v (a
// bowtie of two cones) have no edge with three faces, so only this walk finds them.
bool one_fan(const VertexAdjacency& adj, std::size_t v)
{
    const std::uint32_t first = adj.offsets[v], last = adj.offsets[v + 1];
    const std::uint32_t* nbr = adj.neighbors.data();
    std::uint32_t start = first;
    for (std::uint32_t s = first; s < last; ++s)
        if (adj.faces_on_edge[s] == 1)
        {
            start = s;
            break;
        }
    std::uint32_t prev = VertexAdjacency::kNone, slot = start, seen = 1;
    while (seen < last - first)
    {
        const std::uint32_t a = adj.opposite[2 * slot], b = adj.opposite[2 * slot + 1];
        const std::uint32_t next = a != prev ? a : b;
        if (next == VertexAdjacency::kNone || a == b)
            break;
        const std::uint32_t* at = std::lower_bound(nbr + first, nbr + last, next);
        if (at == nbr + last || *at != next || std::uint32_t(at - nbr) == start)
            break;
        prev = nbr[slot];
        slot = std::uint32_t(at - nbr);
        ++seen;
    }
    return seen == last - first;
}

} // namespace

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
    // An entry is (neighbour << 32 | opposite corner): sorting the words sorts by neighbour,
    // then corner, and the copies of an edge (one per face on it) end up side by side.
    std::vector<std::uint64_t> entries(start[vertex_count]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const Face& f : faces)
    {
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2])
            continue;
        for (int k = 0; k < 3; ++k)
        {
            const std::uint64_t a = f[k], b = f[(k + 1) % 3], c = f[(k + 2) % 3];
            entries[fill[a]++] = b << 32 | c;
            entries[fill[a]++] = c << 32 | b;
        }
    }
    const auto neighbor = [](std::uint64_t e) { return std::uint32_t(e >> 32); };
    const auto corner = [](std::uint64_t e) { return std::uint32_t(e); };
    // Per vertex: sort and count the edges.
    std::vector<std::uint32_t> unique(vertex_count, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertex_count, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                          {
                              std::uint64_t* b = entries.data() + start[v];
                              std::uint64_t* e = entries.data() + start[v + 1];
                              std::sort(b, e);
                              std::uint32_t n = 0;
                              for (std::uint64_t* p = b; p != e; ++p)
                                  n += p == b || neighbor(*p) != neighbor(*(p - 1));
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
                              const std::uint64_t* b = entries.data() + start[v];
                              const std::uint64_t* e = entries.data() + start[v + 1];
                              for (const std::uint64_t* p = b; p != e;)
                              {
                                  const std::uint64_t* q = p;
                                  while (q != e && neighbor(*q) == neighbor(*p))
                                      ++q;
                                  const auto copies = static_cast<std::size_t>(q - p);
                                  adj.neighbors[slot] = neighbor(*p);
                                  adj.faces_on_edge[slot] =
                                      static_cast<std::uint8_t>(std::min<std::size_t>(copies, 255));
                                  adj.opposite[2 * slot] = corner(*p);
                                  if (copies >= 2)
                                      adj.opposite[2 * slot + 1] = corner(*(p + 1));
                                  border += copies == 1;
                                  non_manifold = non_manifold || copies > 2;
                                  ++slot;
                                  p = q;
                              }
                              if (b == e)
                                  adj.kind[v] = VertexKind::Isolated;
                              else if (non_manifold || border > 2 || !one_fan(adj, v))
                                  adj.kind[v] = VertexKind::NonManifold;
                              else
                                  adj.kind[v] =
                                      border > 0 ? VertexKind::Boundary : VertexKind::Interior;
                          }
                      });
    return adj;
}

} // namespace colorsurf::mesh
