// SPDX-License-Identifier: MIT
// Tests of core/memory.h: the memory a command may take and the refusal (TooLarge) of what
// would not fit in it (issue 27).
#include "colorsurf/core/error.h"
#include "colorsurf/core/memory.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::StartsWith;

TEST(MemoryLimit, IsTheMachinesMemoryOrTheProcesssLimitWhenLower)
{
    const MemoryLimit limit = memory_limit();
    EXPECT_GT(limit.bytes, std::uint64_t(1) << 26); // no machine that builds this has less
    rlimit as{};
    ASSERT_EQ(getrlimit(RLIMIT_AS, &as), 0);
    if (as.rlim_cur != RLIM_INFINITY)
    {
        EXPECT_LE(limit.bytes, std::uint64_t(as.rlim_cur));
    }
}

TEST(ReadableSizes, SayBytesAndCountsInWordsWithThreeDigits)
{
    EXPECT_EQ(readable_bytes(512), "512 bytes");
    EXPECT_EQ(readable_bytes(12'345), "12.3 kB");
    EXPECT_EQ(readable_bytes(640e6), "640 MB");
    EXPECT_EQ(readable_bytes(14.87e9), "14.9 GB");
    EXPECT_EQ(readable_bytes(3e15), "3e+03 TB");
    EXPECT_EQ(readable_count(3'540), "3,540");
    EXPECT_EQ(readable_count(232'005'632), "232 million");
    EXPECT_EQ(readable_count(5.859e9), "5.86 billion");
}

TEST(RequireMemory, RefusesWhatWouldNotFitNamingTheFieldAndTheEstimate)
{
    EXPECT_NO_THROW(require_memory(1e6, "P.n", "n", "2 would make 3 things"));
    try
    {
        require_memory(1e30, "SubdivideParams.steps", "steps", "8 would make 232 million faces");
        FAIL() << "no error";
    }
    catch (const TooLarge& e)
    {
        EXPECT_EQ(e.key(), "steps");
        EXPECT_THAT(e.what(), StartsWith("SubdivideParams.steps: 8 would make 232 million faces "
                                         "(about 1e+18 TB); at most "));
        EXPECT_THAT(e.what(), HasSubstr(" fit in this "));
        EXPECT_THAT(e.named("--steps").what(), StartsWith("--steps: 8 would make"));
        EXPECT_EQ(e.named("--steps").detail(), e.detail());
    }
    EXPECT_NO_THROW(require_vertices(kMaxVertices, "P.n", "n", "x"));
    EXPECT_THAT([] { require_vertices(5e9, "P.n", "n", "9 would make 5 billion vertices"); },
                testing::ThrowsMessage<TooLarge>(
                    "P.n: 9 would make 5 billion vertices; a mesh indexes at most "
                    "4,294,967,295 vertices (32-bit indices)"));
}

} // namespace
} // namespace colorsurf
