// SPDX-License-Identifier: MIT
// ICP registration of two partial scans (issue 31): ours, point-to-plane and colored, and
// CloudCompare's command-line -ICP on the same files (bench/icp_case.h). Open3D and PCL:
// bench/peers/icp_open3d_bench.cpp, icp_pcl_bench.cpp.
#include "bench_data.h"
#include "icp_case.h"

#include <benchmark/benchmark.h>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace colorsurf::bench
{
namespace
{

void report(benchmark::State& state, const Mat4d& transform, double rms, double overlap)
{
    const IcpAccuracy a = icp_accuracy(transform);
    state.counters["deg_err"] = a.degrees;
    state.counters["trans_err"] = a.translation;
    state.counters["true_rms"] = a.rms;
    state.counters["rms"] = rms;
    state.counters["overlap"] = overlap;
    state.counters["points"] = double(icp_case().source.size() + icp_case().target.size());
}

void BM_RegisterIcp(benchmark::State& state, align::IcpMethod method)
{
    const IcpCase& c = icp_case();
    align::IcpResult r;
    for (auto _ : state)
    {
        r = align::register_icp(c.source, c.target, Mat4d::Identity(), {.method = method});
        benchmark::DoNotOptimize(r.transform.data());
    }
    report(state, r.transform, r.rms, r.overlap);
    state.counters["iterations"] = r.iterations;
}
BENCHMARK_CAPTURE(BM_RegisterIcp, plane, align::IcpMethod::Plane)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_RegisterIcp, colored, align::IcpMethod::Colored)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

// CloudCompare 2.11's command line: -ICP on the two PLY files, its matrix read back from the
// _REGISTRATION_MATRIX file it writes. The time includes its start and reading both files
// (about what `colorsurf register` adds too; ours above is the algorithm alone).
void BM_CloudCompareIcp(benchmark::State& state)
{
    const auto dir = bench_dir() / "icp";
    write_icp_case(dir);
    if (std::system("command -v CloudCompare >/dev/null 2>&1") != 0)
    {
        state.SkipWithError("CloudCompare is not installed");
        return;
    }
    const IcpCase& c = icp_case();
    Mat4d m = Mat4d::Identity();
    for (auto _ : state)
    {
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.path().filename().string().find("REGISTRATION_MATRIX") != std::string::npos)
                std::filesystem::remove(e.path());
        std::ostringstream cmd;
        // -MIN_ERROR_DIFF as fine as ours, the overlap told (it trims by it), random sampling
        // limit raised to every point of the source.
        cmd << "cd '" << dir.string() << "' && QT_QPA_PLATFORM=offscreen CloudCompare -SILENT "
            << "-AUTO_SAVE OFF -O icp_source.ply -O icp_target.ply -ICP -MIN_ERROR_DIFF 1e-8 "
            << "-ITER 100 -OVERLAP 60 -RANDOM_SAMPLING_LIMIT " << c.source.size()
            << " >cc_log.txt 2>&1";
        if (std::system(cmd.str().c_str()) != 0)
        {
            state.SkipWithError("CloudCompare -ICP failed (see cc_log.txt)");
            return;
        }
        for (const auto& e : std::filesystem::directory_iterator(dir))
            if (e.path().filename().string().find("REGISTRATION_MATRIX") != std::string::npos)
            {
                std::ifstream in(e.path());
                for (int i = 0; i < 16; ++i)
                    in >> m(i / 4, i % 4);
            }
    }
    report(state, m, 0.0, 0.0);
}
BENCHMARK(BM_CloudCompareIcp)->Unit(benchmark::kMillisecond)->Iterations(1);

} // namespace
} // namespace colorsurf::bench
