// SPDX-License-Identifier: MIT
#include "colorsurf/mesh/zip_cracks.h"

#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace colorsurf::mesh::qem
{

std::vector<std::uint32_t> zip_cracks(TriMesh& mesh, Fans& fans,
                                      const std::vector<std::uint8_t>& locked,
                                      std::vector<std::uint8_t>& border, double distance)
{
    std::vector<std::uint32_t> gone;
    const double limit = distance * distance;
    using Tip = std::pair<double, std::uint32_t>; // (squared gap, tip vertex)
    std::priority_queue<Tip, std::vector<Tip>, std::greater<Tip>> tips;
    auto gap = [&](std::uint32_t a, std::uint32_t& next, std::uint32_t& prev)
    {
        if (!border[a] || locked[a] || !border_neighbours(fans, a, next, prev) || locked[next] ||
            locked[prev])
            return std::numeric_limits<double>::infinity();
        return double((mesh.positions[next] - mesh.positions[prev]).squaredNorm());
    };
    for (std::uint32_t a = 0; a < mesh.vertex_count(); ++a)
    {
        std::uint32_t next = 0, prev = 0;
        if (const double g = gap(a, next, prev); g <= limit)
            tips.emplace(g, a);
    }
    std::vector<std::uint32_t> mark(mesh.vertex_count(), 0);
    std::uint32_t stamp = 0;
    std::vector<std::uint32_t> merged_list;
    while (!tips.empty())
    {
        const auto [queued, a] = tips.top();
        tips.pop();
        std::uint32_t next = 0, prev = 0;
        const double g = gap(a, next, prev);
        if (g > limit)
            continue;
        if (g > queued)
        {
            tips.emplace(g, a); // the crack moved on since: in line again
            continue;
        }
        // Their neighbours: a must be the only one they share, and they no edge.
        ++stamp;
        for (const std::uint32_t f : fans.of(next))
            for (const std::uint32_t w : Fans::after(fans.faces[f], next))
                mark[w] = stamp;
        bool ok = mark[prev] != stamp;
        for (const std::uint32_t f : fans.of(prev))
            for (const std::uint32_t w : Fans::after(fans.faces[f], prev))
                ok = ok && (w == a || mark[w] != stamp);
        if (!ok)
            continue;
        const Vec3f mid = 0.5f * (mesh.positions[next] + mesh.positions[prev]);
        for (const std::uint32_t moved : {next, prev})
            for (const std::uint32_t f : fans.of(moved))
            {
                const Face& t = fans.faces[f];
                Vec3f q[3];
                for (int k = 0; k < 3; ++k)
                    q[k] = t[k] == moved ? mid : mesh.positions[t[k]];
                const Vec3d before =
                    face_normal(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]);
                const Vec3d after = face_normal(q[0], q[1], q[2]);
                const double len = before.norm() * after.norm();
                ok = ok && len > 0.0 && before.dot(after) >= kMinCos * len;
            }
        if (!ok)
            continue;
        // next merges into prev.
        merged_list.clear();
        merged_list.insert(merged_list.end(), fans.of(prev).begin(), fans.of(prev).end());
        for (const std::uint32_t f : fans.of(next))
        {
            for (std::uint32_t& w : fans.faces[f])
                w = w == next ? prev : w;
            merged_list.push_back(f);
        }
        fans.first[prev] = static_cast<std::uint32_t>(fans.pool.size());
        fans.count[prev] = static_cast<std::uint32_t>(merged_list.size());
        fans.count[next] = 0;
        fans.pool.insert(fans.pool.end(), merged_list.begin(), merged_list.end());
        mesh.positions[prev] = mid;
        if (mesh.has_colors())
            mesh.colors[prev] = mean_color(mesh.colors[prev], mesh.colors[next]);
        if (mesh.has_flags())
            mesh.flags[prev] |= mesh.flags[next] & vertex_flag::color_boundary;
        gone.push_back(next);
        border[a] = 0; // its two border edges are one inner edge now
        std::uint32_t n2 = 0, p2 = 0;
        if (const double g2 = gap(prev, n2, p2); g2 <= limit)
            tips.emplace(g2, prev); // the crack goes on from the merged vertex
    }
    return gone;
}

} // namespace colorsurf::mesh::qem
