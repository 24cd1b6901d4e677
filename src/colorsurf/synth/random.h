// SPDX-License-Identifier: MIT
// Pieces the synthetic scanners share (synth.cpp, depth_frame.cpp): seeding of independent
// random streams.
#pragma once

#include <cstdint>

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

} // namespace colorsurf::synth
