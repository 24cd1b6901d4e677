// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/fans.h"

#include <algorithm>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>

namespace colorsurf::mesh::qem
{

void Fans::compact()
{
    spare.clear();
    spare.reserve(std::max(pool.capacity(), live_entries + live_entries / 2));
    for (std::size_t v = 0; v < first.size(); ++v)
    {
        const auto list = of(std::uint32_t(v));
        first[v] = static_cast<std::uint32_t>(spare.size());
        spare.insert(spare.end(), list.begin(), list.end());
    }
    std::swap(pool, spare);
}

Fans build_fans(std::vector<Face> faces_in, std::size_t vertices)
{
    Fans fans;
    fans.faces = std::move(faces_in);
    const std::vector<Face>& faces = fans.faces;
    fans.first.assign(vertices + 1, 0);
    fans.count.assign(vertices, 0);
    for (const Face& t : faces)
        if (!degenerate(t))
            for (const std::uint32_t v : t)
                ++fans.first[v + 1];
    for (std::size_t v = 0; v < vertices; ++v)
        fans.first[v + 1] += fans.first[v];
    // Room for a pass's lists to be appended or set aside (at most twice the live entries)
    // before the first compaction, so that appending never moves the pool.
    fans.pool.reserve(std::size_t(3) * fans.first[vertices] + 1024);
    fans.pool.resize(fans.first[vertices]);
    fans.live_entries = fans.pool.size();
    for (std::size_t f = 0; f < faces.size(); ++f)
        if (!degenerate(faces[f]))
            for (const std::uint32_t v : faces[f])
                fans.pool[fans.first[v] + fans.count[v]++] = static_cast<std::uint32_t>(f);
    fans.first.pop_back();
    return fans;
}

namespace
{

// Faces the collapses leave alone: degenerate ones, and those on an edge with more than two
// faces or whose direction another face of the edge repeats (orientations that disagree).
std::vector<std::uint8_t> faces_to_keep(const Fans& fans)
{
    // A vertex none of whose faces' next vertices repeat, nor prev vertices, has no such edge:
    // a third face on edge (a, b), or a repeated direction a -> b, would repeat b as a next
    // or a prev of a. Its edges need no count.
    const std::size_t n = fans.first.size();
    std::vector<std::uint8_t> clean(n, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          std::vector<std::uint32_t> nexts, prevs;
                          for (std::size_t v = r.begin(); v != r.end(); ++v)
                          {
                              fans.around(std::uint32_t(v), nexts, prevs);
                              std::sort(nexts.begin(), nexts.end());
                              std::sort(prevs.begin(), prevs.end());
                              clean[v] =
                                  std::adjacent_find(nexts.begin(), nexts.end()) == nexts.end() &&
                                  std::adjacent_find(prevs.begin(), prevs.end()) == prevs.end();
                          }
                      });
    std::vector<std::uint8_t> keep(fans.faces.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, fans.faces.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t f = r.begin(); f != r.end(); ++f)
                          {
                              const Face& t = fans.faces[f];
                              if (degenerate(t))
                              {
                                  keep[f] = 1;
                                  continue;
                              }
                              for (int k = 0; k < 3 && !keep[f]; ++k)
                              {
                                  const std::uint32_t a = t[k], b = t[(k + 1) % 3];
                                  if (clean[a])
                                      continue;
                                  std::uint32_t on_edge = 0, same_way = 0;
                                  for (const std::uint32_t g : fans.of(a))
                                  {
                                      const Face& s = fans.faces[g];
                                      if (Fans::has(s, b))
                                      {
                                          ++on_edge;
                                          same_way += Fans::after(s, a)[0] == b;
                                      }
                                  }
                                  keep[f] = on_edge > 2 || same_way > 1;
                              }
                          }
                      });
    return keep;
}

// v's faces form one fan (a disk, or a half-disk at a border), and whether it is on a border.
// v's edges are known to be manifold (faces_to_keep). `by_next` and `by_prev` are scratch.
struct FanShape
{
    bool single = true;
    bool border = false;
};
using FaceAt = std::pair<std::uint32_t, std::uint32_t>; // (a vertex, a face's place in v's list)
FanShape fan_shape(const Fans& fans, std::uint32_t v, std::vector<FaceAt>& by_next,
                   std::vector<FaceAt>& by_prev)
{
    const auto list = fans.of(v);
    FanShape shape;
    if (list.empty())
        return shape;
    by_next.clear();
    by_prev.clear();
    for (std::uint32_t i = 0; i < list.size(); ++i)
    {
        const auto [next, prev] = Fans::after(fans.faces[list[i]], v);
        by_next.emplace_back(next, i);
        by_prev.emplace_back(prev, i);
    }
    // (Each vertex is the next of one face at most, and the prev of one: faces_to_keep.) A
    // small fan is searched through, a large one sorted first.
    constexpr std::size_t kSmall = 16;
    if (list.size() > kSmall)
    {
        std::sort(by_next.begin(), by_next.end());
        std::sort(by_prev.begin(), by_prev.end());
    }
    auto find = [&](const std::vector<FaceAt>& in, std::uint32_t w)
    {
        if (list.size() <= kSmall)
        {
            for (const FaceAt& at : in)
                if (at.first == w)
                    return at.second;
            return Fans::kDead;
        }
        const auto it = std::lower_bound(in.begin(), in.end(), FaceAt(w, 0));
        return it != in.end() && it->first == w ? it->second : Fans::kDead;
    };
    // The face across face i's edge (v, prev): the one whose next vertex that is.
    auto across = [&](std::uint32_t i)
    { return find(by_next, Fans::after(fans.faces[list[i]], v)[1]); };
    std::uint32_t ends = 0, start = 0;
    for (std::uint32_t i = 0; i < list.size(); ++i)
        ends += across(i) == Fans::kDead;
    shape.border = ends > 0;
    if (ends > 1)
    {
        shape.single = false; // two border runs meet at v
        return shape;
    }
    if (ends == 1) // start where the run begins: the face whose next edge is on the border
        for (std::uint32_t i = 0; i < list.size(); ++i)
            if (find(by_prev, Fans::after(fans.faces[list[i]], v)[0]) == Fans::kDead)
                start = i;
    std::uint32_t at = start, steps = 0;
    do
    {
        ++steps;
        at = across(at);
    } while (at != Fans::kDead && at != start && steps <= list.size());
    shape.single = steps == list.size();
    return shape;
}

} // namespace

FanClasses classify_fans(const Fans& fans)
{
    const std::size_t n = fans.first.size();
    const std::vector<std::uint8_t> keep = faces_to_keep(fans);
    FanClasses out;
    out.locked.assign(n, 0);
    out.border.assign(n, 0);
    for (std::size_t f = 0; f < keep.size(); ++f)
        if (keep[f])
        {
            ++out.kept_faces;
            for (const std::uint32_t v : fans.faces[f])
                out.locked[v] = 1;
        }
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, std::uint32_t(n), 4096),
                      [&](const tbb::blocked_range<std::uint32_t>& r)
                      {
                          std::vector<FaceAt> by_next, by_prev;
                          for (std::uint32_t v = r.begin(); v != r.end(); ++v)
                          {
                              if (out.locked[v])
                                  continue;
                              const FanShape shape = fan_shape(fans, v, by_next, by_prev);
                              out.locked[v] = !shape.single;
                              out.border[v] = shape.border;
                          }
                      });
    for (const std::uint8_t l : out.locked)
        out.locked_vertices += l;
    return out;
}

bool border_neighbours(const Fans& fans, std::uint32_t a, std::uint32_t& next, std::uint32_t& prev)
{
    std::uint32_t outs = 0, ins = 0;
    const auto list = fans.of(a);
    for (const std::uint32_t f : list)
    {
        const auto [n, p] = Fans::after(fans.faces[f], a);
        bool n_inner = false, p_inner = false;
        for (const std::uint32_t g : list)
        {
            const auto [gn, gp] = Fans::after(fans.faces[g], a);
            n_inner = n_inner || gp == n;
            p_inner = p_inner || gn == p;
        }
        if (!n_inner)
        {
            next = n;
            ++outs;
        }
        if (!p_inner)
        {
            prev = p;
            ++ins;
        }
    }
    return outs == 1 && ins == 1 && next != prev;
}

bool link_ok(const Fans& fans, std::span<const std::uint8_t> border, std::uint32_t u,
             std::uint32_t v, std::span<std::uint32_t> mark, LinkMarks& marks)
{
    std::uint32_t n = 0, apex[2] = {0, 0};
    for (const std::uint32_t f : fans.of(u))
    {
        const Face& t = fans.faces[f];
        if (!Fans::has(t, v))
            continue;
        if (n == 2)
            return false;
        apex[n++] = t[0] != u && t[0] != v ? t[0] : t[1] != u && t[1] != v ? t[1] : t[2];
    }
    if (n == 0 || (n == 2 && apex[0] == apex[1]))
        return false;
    if (n == 2 && border[u] && border[v])
        return false;
    for (std::uint32_t i = 0; i < n; ++i)
    {
        const std::uint32_t w = apex[i];
        if (fans.edge_faces(w, u) == 1 && fans.edge_faces(w, v) == 1)
            return false; // the face's other two edges are on the border
        const std::uint32_t valence = fans.count[w] + std::uint32_t(border[w]);
        if (valence <= (border[w] ? 2u : 3u))
            return false;
    }
    const std::uint32_t around_u = marks.stamp += marks.step, common = marks.stamp += marks.step;
    for (const std::uint32_t f : fans.of(u))
        for (const std::uint32_t w : Fans::after(fans.faces[f], u))
            mark[w] = around_u;
    std::uint32_t shared = 0;
    for (const std::uint32_t f : fans.of(v))
        for (const std::uint32_t w : Fans::after(fans.faces[f], v))
            if (w != u && mark[w] == around_u)
            {
                mark[w] = common;
                ++shared;
            }
    return shared == n;
}

bool flips(const Fans& fans, std::span<const Vec3f> positions,
           std::span<const Eigen::Vector4d> region, std::uint32_t u, std::uint32_t v,
           const Vec3f& position, const TurnLimits& limits)
{
    const auto& x = positions;
    const std::optional<Vec3d>& eye = limits.viewpoint;
    const Eigen::Vector4d merged = region[u] + region[v];
    for (const std::uint32_t moved : {u, v})
        for (const std::uint32_t f : fans.of(moved))
        {
            const Face& t = fans.faces[f];
            if (Fans::has(t, u) && Fans::has(t, v))
                continue;
            const Vec3d before = face_normal(x[t[0]], x[t[1]], x[t[2]]);
            Vec3f q[3];
            for (int k = 0; k < 3; ++k)
                q[k] = t[k] == moved ? position : x[t[k]];
            const Vec3d after = face_normal(q[0], q[1], q[2]);
            const double after_norm = after.norm();
            const double len = before.norm() * after_norm;
            if (!(len > 0.0) || before.dot(after) < limits.min_cos * len)
                return true;
            // A face seen from the sensor stays seen from it.
            if (eye && before.dot(*eye - x[t[0]].cast<double>()) > 0.0 &&
                !(after.dot(*eye - q[0].cast<double>()) > 0.0))
                return true;
            // Turns add up over collapses: where the input surface the face's corners stand
            // for is about flat (its normals sum to at least half their lengths), the face
            // must also face its way. (Not where it folds: fringes, noise, sharp edges.)
            Eigen::Vector4d sum = Eigen::Vector4d::Zero();
            for (const std::uint32_t w : t)
                sum += w == u || w == v ? merged : region[w];
            const Vec3d mean = sum.head<3>();
            if (mean.norm() >= kFlat * sum[3] &&
                after.dot(mean) < limits.min_cos * after_norm * mean.norm())
                return true;
            // Past the strict limit, no face may turn its back on the surface it stands
            // for, flat or not.
            if (limits.min_cos < kMinCos && !(after.dot(mean) > 0.0))
                return true;
        }
    return false;
}

} // namespace colorsurf::mesh::qem
