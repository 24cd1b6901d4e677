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
    m.halfedge_deleted.push_back(0);
    return h;
}

std::uint32_t new_face(HalfEdgeMesh& m, std::uint32_t h)
{
    const auto f = static_cast<std::uint32_t>(m.face_halfedge.size());
    m.face_halfedge.push_back(h);
    m.face_deleted.push_back(0);
    return f;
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

// Makes the vertex's half-edge the boundary one if it has one (the invariant that makes
// is_boundary_vertex() O(1)).
void adjust_outgoing(HalfEdgeMesh& m, std::uint32_t v)
{
    m.for_each_outgoing(v,
                        [&](std::uint32_t h)
                        {
                            if (m.is_boundary(h))
                                m.vertex_halfedge[v] = h;
                        });
}

// Copies vertex v's channels into a new vertex and returns it.
std::uint32_t copy_vertex(HalfEdgeMesh& m, std::uint32_t v)
{
    const auto w = static_cast<std::uint32_t>(m.positions.size());
    append_vertex(m, m, v);
    m.vertex_halfedge.push_back(kNone);
    m.vertex_deleted.push_back(0);
    return w;
}

// A face reduced to two half-edges a, b (a collapse removed its third edge): the face goes and
// the twins of a and b become each other's twins.
void remove_two_gon(HalfEdgeMesh& m, std::uint32_t a)
{
    const std::uint32_t b = m.next[a];
    const std::uint32_t oa = m.opposite[a];
    const std::uint32_t ob = m.opposite[b];
    pair(m, oa, ob);
    const std::uint32_t y = m.to[a];
    const std::uint32_t x = m.to[b];
    if (m.vertex_halfedge[y] == b)
        m.vertex_halfedge[y] = oa;
    if (m.vertex_halfedge[x] == a)
        m.vertex_halfedge[x] = ob;
    m.face_deleted[m.face[a]] = 1;
    m.halfedge_deleted[a] = m.halfedge_deleted[b] = 1;
    adjust_outgoing(m, x);
    adjust_outgoing(m, y);
}

Vec3d face_normal(const Vec3f& a, const Vec3f& b, const Vec3f& c)
{
    const Vec3d ad = a.cast<double>();
    return (b.cast<double>() - ad).cross(c.cast<double>() - ad);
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
    m.vertex_deleted.assign(n, 0);
    const std::size_t nh = 3 * std::size_t(faces);
    m.to.resize(nh);
    m.next.resize(nh);
    m.prev.resize(nh);
    m.opposite.assign(nh, kNone);
    m.face.resize(nh);
    m.halfedge_deleted.assign(nh, 0);
    m.face_halfedge.resize(faces);
    m.face_deleted.assign(faces, 0);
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
        m.halfedge_deleted.reserve(nh + border);
        const std::size_t room = n + n / 64 + 16;
        reserve_channels(m, m, room);
        m.vertex_halfedge.reserve(room);
        m.vertex_deleted.reserve(room);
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

TriMesh to_tri_mesh(const HalfEdgeMesh& m, std::vector<std::uint32_t>* birth)
{
    TriMesh out;
    out.origin = m.origin;
    std::vector<std::uint32_t> index(m.vertex_count(), kNone);
    std::vector<std::uint32_t> live;
    live.reserve(m.vertex_count());
    for (std::uint32_t v = 0; v < m.vertex_count(); ++v)
        if (!m.vertex_deleted[v])
        {
            index[v] = static_cast<std::uint32_t>(live.size());
            live.push_back(v);
        }
    gather_vertices(out, m, live); // both mesh kinds hold the same channels
    if (std::all_of(out.flags.begin(), out.flags.end(), [](std::uint8_t f) { return f == 0; }))
        out.flags.clear(); // no algorithm set any: absent, as built from a TriMesh without
    out.faces.reserve(m.face_count());
    for (std::uint32_t f = 0; f < m.face_count(); ++f)
    {
        if (m.face_deleted[f])
            continue;
        const auto t = m.face_vertices(f);
        out.faces.push_back({index[t[0]], index[t[1]], index[t[2]]});
    }
    if (birth)
        *birth = std::move(live);
    return out;
}

std::vector<std::uint32_t> garbage_collection(HalfEdgeMesh& m)
{
    // New index of each kept element (kNone for deleted ones); `count` gets how many are kept.
    auto remap = [](const std::vector<std::uint8_t>& deleted, std::size_t& count)
    {
        std::vector<std::uint32_t> map(deleted.size(), kNone);
        std::uint32_t n = 0;
        for (std::size_t i = 0; i < deleted.size(); ++i)
            if (!deleted[i])
                map[i] = n++;
        count = n;
        return map;
    };
    std::size_t nv = 0, nh = 0, nf = 0;
    const std::vector<std::uint32_t> vmap = remap(m.vertex_deleted, nv);
    const std::vector<std::uint32_t> hmap = remap(m.halfedge_deleted, nh);
    const std::vector<std::uint32_t> fmap = remap(m.face_deleted, nf);
    auto map_of = [](const std::vector<std::uint32_t>& map, std::uint32_t i)
    { return i == kNone ? kNone : map[i]; };
    auto compact = [](auto& values, const std::vector<std::uint32_t>& map, auto&& convert)
    {
        std::size_t n = 0;
        for (std::size_t i = 0; i < map.size(); ++i)
            if (map[i] != kNone)
                values[n++] = convert(values[i]);
        values.resize(n);
    };
    auto same = [](auto x) { return x; };
    auto by_v = [&](std::uint32_t i) { return map_of(vmap, i); };
    auto by_h = [&](std::uint32_t i) { return map_of(hmap, i); };
    auto by_f = [&](std::uint32_t i) { return map_of(fmap, i); };
    compact(m.to, hmap, by_v);
    compact(m.next, hmap, by_h);
    compact(m.prev, hmap, by_h);
    compact(m.opposite, hmap, by_h);
    compact(m.face, hmap, by_f);
    compact(m.face_halfedge, fmap, by_h);
    compact(m.vertex_halfedge, vmap, by_h);
    visit_channels(
        [&](const ChannelInfo&, auto& values)
        {
            if (!values.empty())
                compact(values, vmap, same);
        },
        m);
    std::vector<std::uint32_t> birth;
    birth.reserve(nv);
    for (std::uint32_t v = 0; v < vmap.size(); ++v)
        if (vmap[v] != kNone)
            birth.push_back(v);
    m.vertex_deleted.assign(nv, 0);
    m.halfedge_deleted.assign(nh, 0);
    m.face_deleted.assign(nf, 0);
    return birth;
}

std::string check_invariants(const HalfEdgeMesh& m)
{
    const std::size_t nh = m.halfedge_count();
    const std::size_t nv = m.vertex_count();
    auto bad = [](std::string what, std::size_t i) { return what + " at " + std::to_string(i); };
    if (m.next.size() != nh || m.prev.size() != nh || m.opposite.size() != nh ||
        m.face.size() != nh || m.halfedge_deleted.size() != nh)
        return "half-edge arrays differ in size";
    if (m.vertex_halfedge.size() != nv || m.flags.size() != nv || m.vertex_deleted.size() != nv ||
        find_bad_channel(m))
        return "vertex arrays differ in size";
    if (m.face_deleted.size() != m.face_count())
        return "face arrays differ in size";
    std::vector<std::size_t> outgoing(nv, 0);
    for (std::size_t h = 0; h < nh; ++h)
    {
        if (m.halfedge_deleted[h])
            continue;
        const std::uint32_t o = m.opposite[h];
        if (m.next[h] >= nh || m.prev[h] >= nh || o >= nh || m.to[h] >= nv)
            return bad("link out of range", h);
        if (m.halfedge_deleted[m.next[h]] || m.halfedge_deleted[o])
            return bad("link to a deleted half-edge", h);
        if (m.prev[m.next[h]] != h || m.next[m.prev[h]] != h)
            return bad("next/prev not inverse", h);
        if (m.opposite[o] != h || o == h)
            return bad("opposite not an involution", h);
        if (m.to[o] == m.to[h])
            return bad("an edge from a vertex to itself", h);
        if (m.vertex_deleted[m.to[h]])
            return bad("half-edge to a deleted vertex", h);
        if (m.to[m.prev[h]] != m.from(static_cast<std::uint32_t>(h)))
            return bad("prev does not end where the half-edge starts", h);
        if (m.face[m.next[h]] != m.face[h])
            return bad("next leaves the face", h);
        if (m.face[h] != kNone)
        {
            if (m.face[h] >= m.face_count() || m.face_deleted[m.face[h]])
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
        if (!m.face_deleted[f] && (m.face_halfedge[f] >= nh || m.face[m.face_halfedge[f]] != f))
            return bad("face half-edge not in the face", f);
    for (std::uint32_t v = 0; v < nv; ++v)
    {
        if (m.vertex_deleted[v])
            continue;
        const std::uint32_t h = m.vertex_halfedge[v];
        if (h == kNone)
        {
            if (outgoing[v] != 0)
                return bad("vertex with edges but no half-edge", v);
            continue;
        }
        if (h >= nh || m.halfedge_deleted[h] || m.from(h) != v)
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
        if (m.halfedge_deleted[h] || !m.is_boundary(h) || seen[h])
            continue;
        ++loops;
        for (std::uint32_t g = h; !seen[g]; g = m.next[g])
            seen[g] = 1;
    }
    return loops;
}

bool is_collapse_ok(const HalfEdgeMesh& m, std::uint32_t h)
{
    if (h >= m.halfedge_count() || m.halfedge_deleted[h])
        return false;
    const std::uint32_t o = m.opposite[h];
    const std::uint32_t v0 = m.to[o];
    const std::uint32_t v1 = m.to[h];
    const std::uint32_t left = m.is_boundary(h) ? kNone : m.to[m.next[h]];
    const std::uint32_t right = m.is_boundary(o) ? kNone : m.to[m.next[o]];
    if (left != kNone && left == right)
        return false;
    if (m.is_boundary_vertex(v0) && m.is_boundary_vertex(v1) && !m.is_boundary_edge(h))
        return false;
    // A triangle whose other two edges are both on the border would leave a dangling edge.
    for (std::uint32_t g : {h, o})
        if (!m.is_boundary(g) && m.is_boundary(m.opposite[m.next[g]]) &&
            m.is_boundary(m.opposite[m.prev[g]]))
            return false;
    // Each apex loses an edge: it must keep a valid valence (3 inside, 2 on a border).
    for (std::uint32_t apex : {left, right})
        if (apex != kNone && m.valence(apex) <= (m.is_boundary_vertex(apex) ? 2u : 3u))
            return false;
    // Link condition.
    bool ok = true;
    m.for_each_neighbor(v0,
                        [&](std::uint32_t a)
                        {
                            if (!ok || a == left || a == right || a == v1)
                                return;
                            m.for_each_neighbor(v1,
                                                [&](std::uint32_t b)
                                                {
                                                    if (b == a)
                                                        ok = false;
                                                });
                        });
    return ok;
}

bool collapse_flips(const HalfEdgeMesh& m, std::uint32_t h, const Vec3f& position, double min_cos)
{
    const std::uint32_t o = m.opposite[h];
    const std::uint32_t v0 = m.to[o];
    const std::uint32_t v1 = m.to[h];
    bool flips = false;
    for (std::uint32_t v : {v0, v1})
    {
        m.for_each_face(v,
                        [&](std::uint32_t f)
                        {
                            if (flips || f == m.face[h] || f == m.face[o])
                                return;
                            auto t = m.face_vertices(f);
                            const Vec3d before = face_normal(m.positions[t[0]], m.positions[t[1]],
                                                             m.positions[t[2]]);
                            Vec3f p[3];
                            for (int k = 0; k < 3; ++k)
                                p[k] = (t[k] == v0 || t[k] == v1) ? position : m.positions[t[k]];
                            const Vec3d after = face_normal(p[0], p[1], p[2]);
                            const double len = before.norm() * after.norm();
                            if (!(len > 0.0) || before.dot(after) < min_cos * len)
                                flips = true;
                        });
    }
    return flips;
}

void collapse_edge(HalfEdgeMesh& m, std::uint32_t h)
{
    const std::uint32_t o = m.opposite[h];
    const std::uint32_t v0 = m.to[o];
    const std::uint32_t v1 = m.to[h];
    const std::uint32_t hn = m.next[h];
    const std::uint32_t hp = m.prev[h];
    const std::uint32_t on = m.next[o];
    const std::uint32_t op = m.prev[o];
    const std::uint32_t fh = m.face[h];
    const std::uint32_t fo = m.face[o];

    m.for_each_outgoing(v0, [&](std::uint32_t g) { m.to[m.opposite[g]] = v1; });
    link(m, hp, hn);
    link(m, op, on);
    if (fh != kNone)
        m.face_halfedge[fh] = hn;
    if (fo != kNone)
        m.face_halfedge[fo] = on;
    if (m.vertex_halfedge[v1] == o)
        m.vertex_halfedge[v1] = hn;
    m.vertex_deleted[v0] = 1;
    m.vertex_halfedge[v0] = kNone;
    m.halfedge_deleted[h] = m.halfedge_deleted[o] = 1;
    if (fh != kNone && m.next[m.next[hn]] == hn)
        remove_two_gon(m, hn);
    if (fo != kNone && m.next[m.next[on]] == on)
        remove_two_gon(m, on);
    adjust_outgoing(m, v1);
}

std::uint32_t split_edge(HalfEdgeMesh& m, std::uint32_t h, float t)
{
    const std::uint32_t o = m.opposite[h];
    const std::uint32_t v0 = m.to[o];
    const std::uint32_t v1 = m.to[h];

    // The new vertex, every channel interpolated.
    const auto w = static_cast<std::uint32_t>(m.positions.size());
    append_lerp(m, m, v0, v1, t);
    m.vertex_halfedge.push_back(kNone);
    m.vertex_deleted.push_back(0);

    // h: v0 -> w and its new twin t0: w -> v0; o: v1 -> w and its new twin t1: w -> v1.
    const std::uint32_t t1 = new_halfedge(m, v1);
    const std::uint32_t t0 = new_halfedge(m, v0);
    m.to[h] = w;
    m.to[o] = w;
    pair(m, h, t0);
    pair(m, o, t1);

    // One side: the half-edge `a` (now ending at w) and the new `b` (leaving w) that continues
    // it share a face (split in two) or a boundary loop (lengthened).
    auto split_side = [&](std::uint32_t a, std::uint32_t b)
    {
        const std::uint32_t f = m.face[a];
        if (f == kNone)
        {
            const std::uint32_t an = m.next[a];
            link(m, a, b);
            link(m, b, an);
            return;
        }
        const std::uint32_t a1 = m.next[a]; // old: end of a's edge -> apex
        const std::uint32_t a2 = m.prev[a]; // apex -> start of a
        const std::uint32_t apex = m.to[a1];
        const std::uint32_t s = new_halfedge(m, apex); // w -> apex
        const std::uint32_t s2 = new_halfedge(m, w);   // apex -> w
        pair(m, s, s2);
        link(m, a, s);
        link(m, s, a2);
        link(m, a2, a);
        m.face[s] = f;
        m.face_halfedge[f] = a;
        const std::uint32_t g = new_face(m, b);
        link(m, b, a1);
        link(m, a1, s2);
        link(m, s2, b);
        m.face[b] = m.face[a1] = m.face[s2] = g;
    };
    split_side(h, t1);
    split_side(o, t0);
    m.vertex_halfedge[w] = t1;
    adjust_outgoing(m, w);
    return w;
}

} // namespace colorsurf
