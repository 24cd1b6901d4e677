// SPDX-License-Identifier: MIT
// Read and write throughput of the scan formats (MB/s of file, points/s).
#include "bench_data.h"
#include "colorsurf/io/file.h"

#include <benchmark/benchmark.h>

namespace colorsurf::bench
{
namespace
{

// Files are mapped as the command line tool maps them (the guard is its signal handlers).
const bool kMapped = []
{
    io::install_signal_handlers();
    return true;
}();

void read_format(benchmark::State& state, const std::string& extension)
{
    const auto points = static_cast<std::uint32_t>(state.range(0));
    const auto path = file_of(points, extension);
    const auto bytes = std::filesystem::file_size(path);
    std::size_t n = 0;
    for (auto _ : state)
    {
        const ScanCloud cloud = io::read_scan(path);
        n = cloud.size();
        benchmark::DoNotOptimize(cloud.positions.data());
    }
    state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
    state.counters["points"] = static_cast<double>(n);
}

void write_format(benchmark::State& state, const std::string& extension)
{
    const auto points = static_cast<std::uint32_t>(state.range(0));
    const ScanCloud& cloud = scan_of(points);
    const auto path = bench_dir() / ("write_" + std::to_string(points) + extension);
    for (auto _ : state)
        io::write_scan(cloud, path);
    state.SetBytesProcessed(
        static_cast<int64_t>(state.iterations() * std::filesystem::file_size(path)));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * cloud.size()));
}

void BM_ReadAsc(benchmark::State& s)
{
    read_format(s, ".asc");
}
void BM_ReadXyzrgb(benchmark::State& s)
{
    read_format(s, ".xyzrgb");
}
void BM_ReadPlyBinary(benchmark::State& s)
{
    read_format(s, ".ply");
}
void BM_ReadLas(benchmark::State& s)
{
    read_format(s, ".las");
}
void BM_WriteLas(benchmark::State& s)
{
    write_format(s, ".las");
}
void BM_WriteAsc(benchmark::State& s)
{
    write_format(s, ".asc");
}
void BM_WritePlyBinary(benchmark::State& s)
{
    write_format(s, ".ply");
}

BENCHMARK(BM_ReadAsc)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadXyzrgb)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadPlyBinary)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteAsc)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WritePlyBinary)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLas)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteLas)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

} // namespace
} // namespace colorsurf::bench
