// SPDX-License-Identifier: MIT
// Per-vertex channels, written once: what each channel is and how it blends, and the copy,
// gather, interpolate and merge operations that every container of vertices shares.
#pragma once

#include "colorsurf/core/error.h"
#include "colorsurf/core/types.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace colorsurf
{

/// Which channel: the same id names the same data in every container (ScanCloud, TriMesh,
/// HalfEdgeMesh), so channels can follow a vertex from one to another.
enum class ChannelId : std::uint8_t
{
    Position,
    Color,
    Normal,
    Intensity,
    SampleIndex,
    LineBreak,
    Flags,
    GpsTime,
    ScanAngle,
    Classification,
};

/// How a channel's values combine when a vertex is made between two others (lerp) or from
/// several (mean).
enum class Blend : std::uint8_t
{
    Mix,       ///< linear: lerp / mean (colors rounded to the nearest 8-bit value)
    Direction, ///< lerp / sum, then made unit length (normals); the nearer vertex's if zero
    Nearest,   ///< not interpolated: the nearer end's value, the member nearest the mean's
    Flags,     ///< bits: a lerp keeps the bits both ends share, a mean the bits any member has
};

/// What the containers' visit_channels() pass with each channel.
struct ChannelInfo
{
    ChannelId id;
    std::string_view name;
    Blend blend;
};

namespace channel
{
inline constexpr ChannelInfo position{ChannelId::Position, "positions", Blend::Mix};
inline constexpr ChannelInfo color{ChannelId::Color, "colors", Blend::Mix};
inline constexpr ChannelInfo normal{ChannelId::Normal, "normals", Blend::Direction};
inline constexpr ChannelInfo intensity{ChannelId::Intensity, "intensity", Blend::Mix};
inline constexpr ChannelInfo sample_index{ChannelId::SampleIndex, "sample_index", Blend::Nearest};
inline constexpr ChannelInfo line_break{ChannelId::LineBreak, "line_break", Blend::Flags};
inline constexpr ChannelInfo flags{ChannelId::Flags, "flags", Blend::Flags};
inline constexpr ChannelInfo gps_time{ChannelId::GpsTime, "gps_time", Blend::Mix};
inline constexpr ChannelInfo scan_angle{ChannelId::ScanAngle, "scan_angle", Blend::Mix};
inline constexpr ChannelInfo classification{ChannelId::Classification, "classification",
                                            Blend::Nearest};
} // namespace channel

// Each container lists its channels once, beside its definition, as
//   template <class F, class C, class... More> void visit_channels(F&& f, C& c, More&... more)
// calling f(info, c.channel, more.channel...) for each; the operations below find it by ADL.
// An empty channel is absent; a present one holds one value per vertex. Positions come first
// and are always present in a non-empty container.

namespace detail
{
inline std::uint8_t round_color(double value)
{
    return static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
}

template <class T>
T lerp_value(const T& a, const T& b, double t, Blend blend)
{
    if constexpr (std::is_same_v<T, Rgb8>)
        return {round_color(a.r + t * (b.r - a.r)), round_color(a.g + t * (b.g - a.g)),
                round_color(a.b + t * (b.b - a.b))};
    else if constexpr (std::is_same_v<T, Vec3f>)
    {
        const Vec3d n =
            a.template cast<double>() + t * (b.template cast<double>() - a.template cast<double>());
        if (blend != Blend::Direction)
            return n.cast<float>();
        const double len = n.norm();
        return len > 0.0 ? Vec3f((n / len).cast<float>()) : (t < 0.5 ? a : b);
    }
    else if constexpr (std::is_floating_point_v<T>)
        return static_cast<T>(a + t * (double(b) - double(a)));
    else if (blend == Blend::Flags)
        return static_cast<T>(a & b);
    else
        return t < 0.5 ? a : b;
}

/// The mean of values[i] over `members`; `nearest` is the member nearest the mean position.
template <class T, class Members>
T mean_value(const std::vector<T>& values, const Members& members, std::size_t nearest, Blend blend)
{
    if constexpr (std::is_same_v<T, Rgb8>)
    {
        double r = 0.0, g = 0.0, b = 0.0, n = 0.0;
        for (const auto i : members)
        {
            r += values[i].r;
            g += values[i].g;
            b += values[i].b;
            n += 1.0;
        }
        return {round_color(r / n), round_color(g / n), round_color(b / n)};
    }
    else if constexpr (std::is_same_v<T, Vec3f>)
    {
        Vec3d sum = Vec3d::Zero();
        double n = 0.0;
        for (const auto i : members)
        {
            sum += values[i].template cast<double>();
            n += 1.0;
        }
        if (blend != Blend::Direction)
            return (sum / n).cast<float>();
        const double len = sum.norm();
        return len > 0.0 ? Vec3f((sum / len).cast<float>()) : values[nearest];
    }
    else if constexpr (std::is_floating_point_v<T>)
    {
        double sum = 0.0, n = 0.0;
        for (const auto i : members)
        {
            sum += values[i];
            n += 1.0;
        }
        return static_cast<T>(sum / n);
    }
    else if (blend == Blend::Flags)
    {
        T bits = 0;
        for (const auto i : members)
            bits = static_cast<T>(bits | values[i]);
        return bits;
    }
    else
        return values[nearest];
}
} // namespace detail

/// The indices [first, last): the members of a run of consecutive vertices, for set_mean()
/// (std::views::iota without <ranges>, which Clang 14 cannot compile with libstdc++ 12).
struct IndexRange
{
    std::size_t first = 0;
    std::size_t last = 0;

    struct iterator
    {
        std::size_t i;
        std::size_t operator*() const { return i; }
        iterator& operator++()
        {
            ++i;
            return *this;
        }
        bool operator!=(const iterator& other) const { return i != other.i; }
    };
    iterator begin() const { return {first}; }
    iterator end() const { return {last}; }
};

/// Throws InvalidInput naming the first channel whose size is neither 0 nor the vertex count:
/// "<container>.<channel> has N values for M <vertices>".
template <class C>
void check_channel_sizes(const C& c, std::string_view container, std::string_view vertices)
{
    const std::size_t n = c.positions.size();
    visit_channels(
        [&](const ChannelInfo& info, const auto& values)
        {
            if (!values.empty() && values.size() != n)
                throw InvalidInput(std::string(container) + "." + std::string(info.name) + " has " +
                                   std::to_string(values.size()) + " values for " +
                                   std::to_string(n) + " " + std::string(vertices));
        },
        c);
}

/// The first channel whose size is neither 0 nor the vertex count, or nullptr.
template <class C>
const ChannelInfo* find_bad_channel(const C& c)
{
    const std::size_t n = c.positions.size();
    const ChannelInfo* bad = nullptr;
    visit_channels(
        [&](const ChannelInfo& info, const auto& values)
        {
            if (!bad && !values.empty() && values.size() != n)
                bad = &info;
        },
        c);
    return bad;
}

/// Sizes `out`'s channels to n new values: those present in `like`, the others cleared.
template <class C>
void resize_channels(C& out, const C& like, std::size_t n)
{
    visit_channels(
        [n](const ChannelInfo&, auto& o, const auto& l)
        {
            if (l.empty())
                o.clear();
            else
                o = std::decay_t<decltype(o)>(n); // new storage: nothing to move
        },
        out, like);
}

/// Reserves room for n vertices in `out`'s channels that `like` has.
template <class C>
void reserve_channels(C& out, const C& like, std::size_t n)
{
    visit_channels(
        [n](const ChannelInfo&, auto& o, const auto& l)
        {
            if (!l.empty())
                o.reserve(n);
        },
        out, like);
}

/// out vertex dst = in vertex src, every channel in has (out sized by resize_channels).
template <class C>
void set_vertex(C& out, std::size_t dst, const C& in, std::size_t src)
{
    visit_channels(
        [&](const ChannelInfo&, auto& o, const auto& i)
        {
            if (!i.empty())
                o[dst] = i[src];
        },
        out, in);
}

/// Appends in vertex src to out, every channel in has; out may be in.
template <class C>
void append_vertex(C& out, const C& in, std::size_t src)
{
    visit_channels(
        [&](const ChannelInfo&, auto& o, const auto& i)
        {
            if (!i.empty())
            {
                auto value = i[src]; // a copy: growing o may move i when they are the same
                o.push_back(value);
            }
        },
        out, in);
}

/// out vertex dst = the vertex at t in [0, 1] from in vertex a to b, each channel blended
/// by its Blend.
template <class C>
void set_lerp(C& out, std::size_t dst, const C& in, std::size_t a, std::size_t b, double t)
{
    visit_channels(
        [&](const ChannelInfo& info, auto& o, const auto& i)
        {
            if (!i.empty())
                o[dst] = detail::lerp_value(i[a], i[b], t, info.blend);
        },
        out, in);
}

/// Appends the vertex at t from in vertex a to b; out may be in.
template <class C>
void append_lerp(C& out, const C& in, std::size_t a, std::size_t b, double t)
{
    visit_channels(
        [&](const ChannelInfo& info, auto& o, const auto& i)
        {
            if (!i.empty())
            {
                auto value = detail::lerp_value(i[a], i[b], t, info.blend);
                o.push_back(value);
            }
        },
        out, in);
}

/// out vertex dst = the merge of the in vertices `members` (a non-empty range of indices):
/// positions averaged, each channel blended by its Blend. Returns the member nearest the mean
/// position (the vertex the merged one stands for, its birth index).
template <class C, class Members>
std::size_t set_mean(C& out, std::size_t dst, const C& in, const Members& members)
{
    Vec3d p = Vec3d::Zero();
    double count = 0.0;
    for (const auto i : members)
    {
        p += in.positions[i].template cast<double>();
        count += 1.0;
    }
    p /= count;
    std::size_t nearest = *members.begin();
    double best = std::numeric_limits<double>::infinity();
    for (const auto i : members)
    {
        const double d = (in.positions[i].template cast<double>() - p).squaredNorm();
        if (d < best)
        {
            best = d;
            nearest = i;
        }
    }
    visit_channels(
        [&](const ChannelInfo& info, auto& o, const auto& i)
        {
            if (!i.empty())
                o[dst] = detail::mean_value(i, members, nearest, info.blend);
        },
        out, in);
    return nearest;
}

/// out = the in vertices `order` in that order (in's birth indices), every channel in has. Out
/// may be another kind of container with the same channel list (a TriMesh from a HalfEdgeMesh).
template <class Out, class In, class Order>
void gather_vertices(Out& out, const In& in, const Order& order)
{
    const std::size_t n = std::size(order);
    visit_channels(
        [&](const ChannelInfo&, auto& o, const auto& i)
        {
            if (i.empty())
            {
                o.clear();
                return;
            }
            o.resize(n);
            std::size_t k = 0;
            for (const auto src : order)
                o[k++] = i[src];
        },
        out, in);
}

namespace detail
{
// Calls shared(o, i) for each channel of `out` that `in` holds too (same ChannelId and value
// type), and missing(o) for each other channel of `out`.
template <class Out, class In, class Shared, class Missing>
void visit_shared_channels(Out& out, In& in, Shared&& shared, Missing&& missing)
{
    visit_channels(
        [&](const ChannelInfo& o_info, auto& o)
        {
            bool found = false;
            visit_channels(
                [&](const ChannelInfo& i_info, auto& i)
                {
                    if constexpr (std::is_same_v<std::decay_t<decltype(o)>,
                                                 std::decay_t<decltype(i)>>)
                        if (o_info.id == i_info.id)
                        {
                            shared(o, i);
                            found = true;
                        }
                },
                in);
            if (!found)
                missing(o);
        },
        out);
}
} // namespace detail

/// Copies every channel `in` has and `out`'s kind also holds (same ChannelId), whole, from
/// one kind of container to another (a cloud's points to mesh vertices and back). Channels
/// out holds that in lacks are cleared.
template <class Out, class In>
void copy_shared_channels(Out& out, const In& in)
{
    detail::visit_shared_channels(
        out, in, [](auto& o, const auto& i) { o = i; }, [](auto& o) { o.clear(); });
}

/// copy_shared_channels(), moving: in's shared channels are left empty, out's others untouched.
template <class Out, class In>
void move_shared_channels(Out& out, In& in)
{
    detail::visit_shared_channels(
        out, in,
        [](auto& o, auto& i)
        {
            o = std::move(i);
            i.clear();
        },
        [](auto&) {});
}

} // namespace colorsurf
