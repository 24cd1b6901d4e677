// SPDX-License-Identifier: MIT
#include "colorsurf/core/half_edge_mesh.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <cmath>

namespace colorsurf
{

namespace
{

constexpr std::uint32_t kNone = kNoIndex;

std::uint32_t new_halfedge(HalfEdgeMesh& m, std::uint32_t target)
{
    const auto h = static_cast<std::uint32_t>(m.to.size());
    m.to.push_back(target);
    m.next.push_back(kNone);
    m.prev.push_back(kNone);
    m.opposite.push_back(kNone);
    m.face.push_back(kNone);
    return h;
}

void link(HalfEdgeMesh& m, std::uint32_t a, std::uint32_t b)
{
    m.next[a] = b;
    m.prev[b] = a;
}

void pair(HalfEdgeMesh& m, std::uint32_t a, std::uint32_t b)
{
    m.opposite[a] = b;
    m.opposite[b] = a;
}

// Copies vertex v's channels into a new vertex and returns it.
std::uint32_t copy_vertex(HalfEdgeMesh& m, std::uint32_t v)
{
    const auto w = static_cast<std::uint32_t>(m.positions.size());
    append_vertex(m, m, v);
    m.vertex_halfedge.push_back(kNone);
    return w;
}

} // namespace

std::size_t HalfEdgeMesh::valence(std::uint32_t v) const
{
    std::size_t n = 0;
    for_each_outgoing(v, [&](std::uint32_t) { ++n; });
    return n;
}

std::uint32_t HalfEdgeMesh::find_halfedge(std::uint32_t a, std::uint32_t b) const
{
    std::uint32_t found = kNone;
    for_each_outgoing(a,
                      [&](std::uint32_t h)
                      {
                          if (to[h] == b)
                              found = h;
                      });
    return found;
}

HalfEdgeMesh build_half_edge_mesh(const TriMesh& mesh, HalfEdgeBuildStats* stats)
{
    validate(mesh);
    HalfEdgeBuildStats local;
    HalfEdgeBuildStats& st = stats ? *stats : local;
    st = {};
    const auto n = static_cast<std::uint32_t>(mesh.vertex_count());
    const std::size_t nf = mesh.face_count();

    // The accepted half-edges (3f + k runs face[k] -> face[k+1]) bucketed by their start vertex:
    // vertex a's are accepted[begin[a] .. begin[a] + count[a]), in face order. Only accepted
    // ones are listed, so "is there an edge a -> b" costs O(accepted valence of a): a face
    // repeated 200,000 times is rejected in O(1) each time, not by walking every copy.
    std::vector<std::uint32_t> begin(std::size_t(n) + 1, 0);
    std::vector<std::uint8_t> degenerate(nf, 0);
    for (std::size_t f = 0; f < nf; ++f)
    {
        const Face& t = mesh.faces[f];
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
        {
            degenerate[f] = 1;
            continue;
        }
        for (auto v : t)
            ++begin[v + 1];
    }
    for (std::uint32_t v = 0; v < n; ++v)
        begin[v + 1] += begin[v];
    std::vector<std::uint32_t> accepted(begin[n]);
    std::vector<std::uint32_t> count(n, 0);
    auto target = [&](std::uint32_t c) { return mesh.faces[c / 3][(c % 3 + 1) % 3]; };

    // Accept faces in order; new_index[f] = its index in the result or kNone.
    std::vector<std::uint32_t> new_index(nf, kNone);
    auto accepted_edge = [&](std::uint32_t a, std::uint32_t b)
    {
        for (std::uint32_t i = begin[a], e = begin[a] + count[a]; i < e; ++i)
            if (target(accepted[i]) == b)
                return accepted[i];
        return kNone;
    };
    std::uint32_t faces = 0;
    for (std::size_t f = 0; f < nf; ++f)
    {
        if (degenerate[f])
        {
            ++st.degenerate_faces;
            continue;
        }
        const Face& t = mesh.faces[f];
        bool ok = true;
        for (int k = 0; k < 3 && ok; ++k)
        {
            const std::uint32_t a = t[k];
            const std::uint32_t b = t[(k + 1) % 3];
            if (accepted_edge(a, b) != kNone)
            {
                ok = false;
                if (accepted_edge(b, a) != kNone)
                    ++st.non_manifold_edge_faces;
                else
                    ++st.inconsistent_faces;
            }
        }
        if (ok)
        {
            new_index[f] = faces++;
            for (std::uint32_t k = 0; k < 3; ++k)
                accepted[begin[t[k]] + count[t[k]]++] = static_cast<std::uint32_t>(3 * f + k);
        }
    }

    HalfEdgeMesh m;
    copy_shared_channels(m, mesh);
    if (m.flags.empty())
        m.flags.assign(n, 0);
    m.origin = mesh.origin;
    m.vertex_halfedge.assign(n, kNone);
    const std::size_t nh = 3 * std::size_t(faces);
    m.to.resize(nh);
    m.next.resize(nh);
    m.prev.resize(nh);
    m.opposite.assign(nh, kNone);
    m.face.resize(nh);
    m.face_halfedge.resize(faces);
    for (std::size_t f = 0; f < nf; ++f)
    {
        const std::uint32_t g = new_index[f];
        if (g == kNone)
            continue;
        for (std::uint32_t k = 0; k < 3; ++k)
        {
            const std::uint32_t h = 3 * g + k;
            m.to[h] = mesh.faces[f][(k + 1) % 3];
            m.next[h] = 3 * g + (k + 1) % 3;
            m.prev[h] = 3 * g + (k + 2) % 3;
            m.face[h] = g;
        }
        m.face_halfedge[g] = 3 * g;
    }
    // Twins: the accepted half-edge b -> a of each a -> b.
    for (std::size_t f = 0; f < nf; ++f)
    {
        const std::uint32_t g = new_index[f];
        if (g == kNone)
            continue;
        for (std::uint32_t k = 0; k < 3; ++k)
        {
            const std::uint32_t h = 3 * g + k;
            if (m.opposite[h] != kNone)
                continue;
            const std::uint32_t c = accepted_edge(m.to[h], mesh.faces[f][k]);
            if (c != kNone)
                pair(m, h, 3 * new_index[c / 3] + c % 3);
        }
    }

    // Room for the boundary half-edges and a few split vertices, so growing never copies.
    {
        const std::size_t border =
            std::size_t(std::count(m.opposite.begin(), m.opposite.end(), kNone));
        for (auto* v : {&m.to, &m.next, &m.prev, &m.opposite, &m.face})
            v->reserve(nh + border);
        const std::size_t room = n + n / 64 + 16;
        reserve_channels(m, m, room);
        m.vertex_halfedge.reserve(room);
    }

    // Fans: walk the faces around each vertex; every fan after the first gets its own copy of
    // the vertex (a bow tie becomes two manifold vertices).
    std::vector<std::uint8_t> seen(nh, 0);
    std::vector<std::uint32_t> fan;
    for (std::uint32_t v = 0; v < n; ++v)
    {
        std::size_t fans = 0;
        for (std::uint32_t i = begin[v], e = begin[v] + count[v]; i < e; ++i)
        {
            const std::uint32_t c = accepted[i];
            const std::uint32_t start = 3 * new_index[c / 3] + c % 3;
            if (seen[start])
                continue;
            fan.clear();
            // Counter-clockwise until a border or back at the start, then clockwise.
            std::uint32_t h = start;
            do
            {
                seen[h] = 1;
                fan.push_back(h);
                const std::uint32_t o = m.opposite[m.prev[h]];
                if (o == kNone)
                    break;
                h = o;
            } while (h != start);
            if (h != start || fan.size() == 1)
            {
                h = start;
                while (m.opposite[h] != kNone)
                {
                    h = m.next[m.opposite[h]];
                    if (seen[h])
                        break;
                    seen[h] = 1;
                    fan.push_back(h);
                }
            }
            if (fans++ == 0)
                continue;
            const std::uint32_t w = copy_vertex(m, v);
            for (auto g : fan)
                m.to[m.prev[g]] = w;
        }
        if (fans > 1)
        {
            ++st.non_manifold_vertices;
            st.duplicated_vertices += fans - 1;
        }
    }

    // Boundary half-edges: one twin for each face half-edge without one, linked into loops.
    std::vector<std::uint32_t> boundary_out(m.positions.size(), kNone);
    for (std::uint32_t h = 0; h < nh; ++h)
    {
        if (m.opposite[h] != kNone)
            continue;
        const std::uint32_t b = new_halfedge(m, m.to[m.prev[h]]);
        pair(m, h, b);
        boundary_out[m.to[h]] = b;
    }
    for (std::uint32_t b = static_cast<std::uint32_t>(nh); b < m.to.size(); ++b)
        link(m, b, boundary_out[m.to[b]]);
    for (std::uint32_t h = 0; h < m.to.size(); ++h)
    {
        const std::uint32_t v = m.from(h);
        if (m.vertex_halfedge[v] == kNone || m.is_boundary(h))
            m.vertex_halfedge[v] = h;
    }
    return m;
}

TriMesh to_tri_mesh(const HalfEdgeMesh& m)
{
    TriMesh out;
    out.origin = m.origin;
    copy_shared_channels(out, m); // both mesh kinds hold the same channels
    if (std::all_of(out.flags.begin(), out.flags.end(), [](std::uint8_t f) { return f == 0; }))
        out.flags.clear(); // no algorithm set any: absent, as built from a TriMesh without
    out.faces.reserve(m.face_count());
    for (std::uint32_t f = 0; f < m.face_count(); ++f)
        out.faces.push_back(m.face_vertices(f));
    return out;
}

std::string check_invariants(const HalfEdgeMesh& m)
{
    const std::size_t nh = m.halfedge_count();
    const std::size_t nv = m.vertex_count();
    auto bad = [](std::string what, std::size_t i) { return what + " at " + std::to_string(i); };
    if (m.next.size() != nh || m.prev.size() != nh || m.opposite.size() != nh ||
        m.face.size() != nh)
        return "half-edge arrays differ in size";
    if (m.vertex_halfedge.size() != nv || m.flags.size() != nv || find_bad_channel(m))
        return "vertex arrays differ in size";
    std::vector<std::size_t> outgoing(nv, 0);
    for (std::size_t h = 0; h < nh; ++h)
    {
        const std::uint32_t o = m.opposite[h];
        if (m.next[h] >= nh || m.prev[h] >= nh || o >= nh || m.to[h] >= nv)
            return bad("link out of range", h);
        if (m.prev[m.next[h]] != h || m.next[m.prev[h]] != h)
            return bad("next/prev not inverse", h);
        if (m.opposite[o] != h || o == h)
            return bad("opposite not an involution", h);
        if (m.to[o] == m.to[h])
            return bad("an edge from a vertex to itself", h);
        if (m.to[m.prev[h]] != m.from(static_cast<std::uint32_t>(h)))
            return bad("prev does not end where the half-edge starts", h);
        if (m.face[m.next[h]] != m.face[h])
            return bad("next leaves the face", h);
        if (m.face[h] != kNone)
        {
            if (m.face[h] >= m.face_count())
                return bad("half-edge of a missing face", h);
            if (m.next[m.next[m.next[h]]] != h)
                return bad("face is not a triangle", h);
        }
        else
        {
            std::size_t steps = 0;
            std::uint32_t g = static_cast<std::uint32_t>(h);
            do
                g = m.next[g];
            while (g != h && ++steps <= nh);
            if (g != h)
                return bad("boundary loop does not close", h);
        }
        ++outgoing[m.from(static_cast<std::uint32_t>(h))];
    }
    for (std::size_t f = 0; f < m.face_count(); ++f)
        if (m.face_halfedge[f] >= nh || m.face[m.face_halfedge[f]] != f)
            return bad("face half-edge not in the face", f);
    for (std::uint32_t v = 0; v < nv; ++v)
    {
        const std::uint32_t h = m.vertex_halfedge[v];
        if (h == kNone)
        {
            if (outgoing[v] != 0)
                return bad("vertex with edges but no half-edge", v);
            continue;
        }
        if (h >= nh || m.from(h) != v)
            return bad("vertex half-edge not outgoing", v);
        std::size_t around = 0;
        bool boundary = false;
        std::uint32_t g = h;
        do
        {
            ++around;
            boundary = boundary || m.is_boundary(g);
            g = m.rotate_cw(g);
        } while (g != h && around <= nh);
        if (around != outgoing[v])
            return bad("vertex has several fans (non-manifold)", v);
        if (boundary && !m.is_boundary(h))
            return bad("boundary vertex whose half-edge is not the boundary one", v);
    }
    return {};
}

std::size_t count_boundary_loops(const HalfEdgeMesh& m)
{
    std::vector<std::uint8_t> seen(m.halfedge_count(), 0);
    std::size_t loops = 0;
    for (std::uint32_t h = 0; h < m.halfedge_count(); ++h)
    {
        if (!m.is_boundary(h) || seen[h])
            continue;
        ++loops;
        for (std::uint32_t g = h; !seen[g]; g = m.next[g])
            seen[g] = 1;
    }
    return loops;
}

} // namespace colorsurf
