// SPDX-License-Identifier: MIT
// libFuzzer target: random small point sets through the B-spline fits (curves with every
// parameterization and knot placement, degrees 1-5, any control-point share; surfaces over
// small grids; scan lines resampled to a grid). A fit that returns must have finite control
// points that validate and evaluate to finite points; only colorsurf::Error may be thrown.
#include "colorsurf/core/error.h"
#include "colorsurf/fit/evaluate.h"
#include "colorsurf/fit/fit_curve.h"
#include "colorsurf/fit/fit_surface.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace
{

struct Bytes
{
    const std::uint8_t* data;
    std::size_t size;
    std::size_t at = 0;
    std::uint8_t next() { return at < size ? data[at++] : 0; }
    bool done() const { return at >= size; }
};

// A point on a coarse lattice: repeats, collinear runs and sharp turns are common.
colorsurf::Vec3d point(Bytes& b)
{
    return {double(b.next() % 16) * 0.5, double(b.next() % 16) * 0.5, double(b.next() % 4)};
}

colorsurf::fit::CurveFitParams params(Bytes& b)
{
    colorsurf::fit::CurveFitParams p;
    p.degree = 1 + b.next() % 5;
    p.control_points = 1.0 + b.next() % 100;
    p.control_count = b.next() % 4 == 0 ? b.next() % 40 : 0;
    p.param = colorsurf::fit::Parameterization(b.next() % 3);
    p.knots = colorsurf::fit::KnotPlacement(b.next() % 3);
    return p;
}

// A fit that returned must be valid (validate() throwing here is a bug: a trap) and evaluate
// to finite points.
void check(const colorsurf::BSplineCurve& c)
{
    try
    {
        colorsurf::validate(c);
    }
    catch (const colorsurf::Error&)
    {
        __builtin_trap();
    }
    const auto [lo, hi] = colorsurf::fit::domain(c);
    for (int s = 0; s <= 8; ++s)
        if (!colorsurf::fit::evaluate(c, lo + (hi - lo) * s / 8.0).allFinite())
            __builtin_trap();
}

void check(const colorsurf::BSplineSurface& s)
{
    try
    {
        colorsurf::validate(s);
    }
    catch (const colorsurf::Error&)
    {
        __builtin_trap();
    }
    for (int i = 0; i <= 4; ++i)
        for (int j = 0; j <= 4; ++j)
            if (!colorsurf::fit::evaluate(s, i / 4.0, j / 4.0).allFinite())
                __builtin_trap();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace colorsurf;
    Bytes b{data, size};
    const std::uint8_t mode = b.next() % 3;
    const fit::CurveFitParams p = params(b);
    if (mode == 0)
    {
        std::vector<Vec3d> points(b.next() % 64);
        for (Vec3d& q : points)
            q = point(b);
        try
        {
            const fit::CurveFit f = fit::fit_curve(points, p);
            check(f.curve);
        }
        catch (const Error&)
        {
        }
        return 0;
    }
    if (mode == 1)
    {
        fit::SurfaceGrid g;
        g.rows = 1 + b.next() % 10;
        g.cols = 1 + b.next() % 10;
        for (std::size_t i = 0; i < g.rows * g.cols; ++i)
            g.points.push_back(point(b));
        try
        {
            const fit::SurfaceFit f = fit::fit_surface(g, p);
            check(f.surface);
        }
        catch (const Error&)
        {
        }
        return 0;
    }
    // Scan lines of different lengths (with sample indices now and then) to a grid, then a fit.
    ScanCloud cloud;
    const bool indexed = b.next() % 2 == 0;
    const std::size_t lines = b.next() % 12;
    for (std::size_t l = 0; l < lines; ++l)
    {
        const std::size_t n = b.next() % 24;
        std::uint32_t sample = b.next() % 4;
        for (std::size_t k = 0; k < n; ++k)
        {
            cloud.positions.push_back(point(b).cast<float>());
            if (indexed)
                cloud.sample_index.push_back(sample += 1 + b.next() % 3);
        }
        cloud.end_line();
    }
    try
    {
        const fit::Resampling r = fit::resample_lines(cloud, b.next() % 12, b.next() % 2 == 0);
        for (const Vec3d& q : r.grid.points)
            if (!q.allFinite())
                __builtin_trap();
        const fit::SurfaceFit f = fit::fit_surface(r.grid, p);
        check(f.surface);
    }
    catch (const Error&)
    {
    }
    return 0;
}
