// SPDX-License-Identifier: MIT
#include "colorsurf/core/huge_pages.h"

#include <cstdint>
#include <gtest/gtest.h>
#include <numeric>
#include <vector>

namespace colorsurf
{
namespace
{

using Alloc = HugePageAllocator<std::uint32_t>;

TEST(HugePages, LargeBlocksStartOnAHugePage)
{
    Alloc alloc;
    const std::size_t n = Alloc::kLarge / sizeof(std::uint32_t) + 17; // just over the threshold
    std::uint32_t* p = alloc.allocate(n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % Alloc::kPage, 0u);
    p[0] = 1;
    p[n - 1] = 2; // the whole block is writable
    EXPECT_EQ(p[0] + p[n - 1], 3u);
    alloc.deallocate(p, n);
}

TEST(HugePages, AVectorGrowsThroughTheThresholdKeepingItsValues)
{
    // From operator new's small blocks to huge-page blocks as it grows, and back on a shrink.
    std::vector<std::uint32_t, Alloc> v;
    const std::uint32_t n = 3u << 20; // 12 MiB
    for (std::uint32_t i = 0; i < n; ++i)
        v.push_back(i * 7u);
    bool same = true;
    for (std::uint32_t i = 0; i < n; ++i)
        same = same && v[i] == i * 7u;
    EXPECT_TRUE(same);
    v.resize(100);
    v.shrink_to_fit();
    EXPECT_EQ(std::accumulate(v.begin(), v.end(), std::uint64_t(0)), 7u * 99u * 100u / 2u);
    std::vector<std::uint32_t, Alloc> copy = v; // a small block again
    EXPECT_EQ(copy, v);
}

TEST(HugePages, SmallBlocksKeepAnOverAlignedTypesAlignment)
{
    struct alignas(64) Wide
    {
        double x[8];
    };
    std::vector<Wide, HugePageAllocator<Wide>> v;
    for (int i = 0; i < 100; ++i) // small blocks only (6.4 kB), each growth a new one
    {
        v.push_back({{double(i)}});
        EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % alignof(Wide), 0u);
    }
    EXPECT_EQ(v[99].x[0], 99.0);
}

} // namespace
} // namespace colorsurf
