// SPDX-License-Identifier: MIT
// The main of every benchmark binary (ours and the peers'): Google Benchmark's, after telling
// glibc's malloc to keep freed memory. By default glibc hands large freed blocks back to the
// kernel (munmap, or trimming the heap top), so every iteration of a benchmark that returns a
// new cloud pays for the kernel zeroing and mapping the same pages again: on this project's
// VMs about 10 us a 4 KiB page, 12 ms of a 1M-point simplify_grid call. That is the cost of a
// process's first touch of memory, not of the algorithm, and a long-running caller (the
// pipeline, a viewer) does not pay it per call. docs/PERFORMANCE.md quotes both.
// COLORSURF_BENCH_MALLOC=default keeps glibc's behaviour.
#include <benchmark/benchmark.h>
#include <cstdlib>
#include <cstring>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

int main(int argc, char** argv)
{
#if defined(__GLIBC__)
    const char* mode = std::getenv("COLORSURF_BENCH_MALLOC");
    if (mode == nullptr || std::strcmp(mode, "default") != 0)
    {
        mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024); // glibc's largest: blocks up to 32 MiB
        mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
    }
#endif
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
