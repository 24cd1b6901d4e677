// SPDX-License-Identifier: MIT
// The synthesizers' random numbers (synth.cpp, depth_frame.cpp): one engine with distributions
// of its own, and the seeds of independent streams.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>

namespace colorsurf::synth
{

/// The seed of random stream `stream` of a scan seeded `seed`: splitmix64, so that neighbouring
/// seeds and streams give unrelated engines.
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream)
{
    std::uint64_t z = seed + stream * 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/// A std::mt19937_64 with distributions of its own: the standard ones differ between standard
/// libraries, and the same seed must give the same scan everywhere.
class Rng
{
public:
    explicit Rng(std::uint64_t seed)
        : engine_(seed)
    {
    }

    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; } // [0, 1)
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    std::size_t below(std::size_t n) // [0, n), n > 0
    {
        return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n)));
    }
    bool coin() { return (engine_() >> 63) != 0; }

    /// A standard normal by Box-Muller: two uniforms, a logarithm, a sine and a cosine per pair
    /// (the laser scanner's).
    double normal_box_muller()
    {
        if (has_spare_)
        {
            has_spare_ = false;
            return spare_;
        }
        const double radius = std::sqrt(-2.0 * std::log(1.0 - uniform()));
        const double angle = 2.0 * std::numbers::pi * uniform();
        spare_ = radius * std::sin(angle);
        has_spare_ = true;
        return radius * std::cos(angle);
    }

    /// A standard normal by Marsaglia's polar method: Box-Muller without the sine and cosine,
    /// drawing pairs of uniforms until one lies in the unit disc (the depth camera's).
    double normal_polar()
    {
        if (has_spare_)
        {
            has_spare_ = false;
            return spare_;
        }
        double u = 0.0;
        double v = 0.0;
        double r2 = 0.0;
        do
        {
            u = 2.0 * uniform() - 1.0;
            v = 2.0 * uniform() - 1.0;
            r2 = u * u + v * v;
        } while (r2 >= 1.0 || r2 == 0.0);
        const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
        spare_ = v * scale;
        has_spare_ = true;
        return u * scale;
    }

private:
    std::mt19937_64 engine_;
    double spare_ = 0.0; ///< the second normal of the last pair, for the next call of either
    bool has_spare_ = false;
};

} // namespace colorsurf::synth
