// SPDX-License-Identifier: MIT
// colorsurf vs OpenCASCADE 7.6 on the same scan data in one process (issue 14): B-spline
// curves fitted to a 2,000-point scan line at 30 % CPN, and B-spline surfaces fitted to 100×100
// and 200×200 grids of a resampled scan, degree 3 both ways.
//
// OCCT chooses its control points from a tolerance, not a count, so it runs two ways:
//   - `occtPointsToBSpline(Surface)`: the API the issue names, DegMin = DegMax = 3, C2, with a
//     Tol3D searched once (outside the timing) for the pole count closest to ours; the curve
//     gets our parameters through the Init overload that takes them. This is what a user of
//     GeomAPI gets: its AppDef_BSplineCompute adds one knot at a time and re-fits until the
//     tolerance holds, so it solves ~count least-squares problems.
//   - `occtFixedKnots`: the same engine (AppDef_BSplineCompute, plain least squares, C2 cubic,
//     end points interpolated, no cutting) given our parameters and our knots: exactly the
//     problem we solve, solved once — OCCT at its best on equal terms.
// Errors (counters mean_error, max_error) are |C(u_k) − Q_k| at the parameters each fit used,
// computed by one function for every row; rows whose parameters OCCT keeps to itself (the
// GeomAPI surface) report the closest-point distance instead (GeomAPI_ProjectPointOnSurf),
// which is also given for every row as proj_mean_error / proj_max_error.
#include "colorsurf/fit/evaluate.h"
#include "colorsurf/fit/fit_curve.h"
#include "colorsurf/fit/fit_surface.h"
#include "colorsurf/synth/synth.h"

#include <AppDef_BSplineCompute.hxx>
#include <AppDef_MultiLine.hxx>
#include <AppDef_MultiPointConstraint.hxx>
#include <AppParCurves_MultiBSpCurve.hxx>
#include <Extrema_GenLocateExtPS.hxx>
#include <Extrema_LocateExtPC.hxx>
#include <GeomAPI_PointsToBSpline.hxx>
#include <GeomAPI_PointsToBSplineSurface.hxx>
#include <GeomAPI_ProjectPointOnCurve.hxx>
#include <GeomAPI_ProjectPointOnSurf.hxx>
#include <GeomAdaptor_Curve.hxx>
#include <GeomAdaptor_Surface.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <algorithm>
#include <benchmark/benchmark.h>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <tbb/global_control.h>
#include <vector>

namespace colorsurf::bench
{
namespace
{

constexpr int kDegree = 3;
constexpr double kNoise = 0.02; // the built-in sample's noise (pipeline sample_scan_params)
constexpr std::size_t kLinePoints = 2000;
constexpr std::size_t kLineControl = 600; // 30 % CPN

// --- data --------------------------------------------------------------------------------

/// One 2,000-point line of a translating scan of the vase at its belly (z ≈ 0.5 size): the
/// front half of the vase's cross-section, noisy along the view ray; world coordinates.
const std::vector<Vec3d>& scan_line()
{
    static const std::vector<Vec3d> line = []
    {
        const ScanCloud cloud = synth::synthesize({.object = synth::SynthObject::Vase,
                                                   .mode = ScanMode::Translating,
                                                   .lines = 9,
                                                   .points_per_line = 2600,
                                                   .noise = kNoise})
                                    .cloud;
        const auto [begin, end] = cloud.line_range(4);
        if (end - begin < kLinePoints)
            throw std::runtime_error("occt_bench: the scan line has too few points");
        const std::size_t first = begin + (end - begin - kLinePoints) / 2;
        std::vector<Vec3d> out(kLinePoints);
        for (std::size_t i = 0; i < kLinePoints; ++i)
            out[i] = cloud.world(first + i);
        return out;
    }();
    return line;
}

/// A translating scan of the vase with n lines of 500 samples, resampled by arc length to n
/// columns: an n × n grid, world coordinates.
const fit::SurfaceGrid& scan_grid(std::size_t n)
{
    static std::map<std::size_t, fit::SurfaceGrid> cache;
    auto it = cache.find(n);
    if (it == cache.end())
    {
        const ScanCloud cloud = synth::synthesize({.object = synth::SynthObject::Vase,
                                                   .mode = ScanMode::Translating,
                                                   .lines = std::uint32_t(n),
                                                   .points_per_line = 500,
                                                   .noise = kNoise})
                                    .cloud;
        fit::SurfaceGrid grid = fit::resample_lines(cloud, n, false).grid;
        if (grid.rows != n || grid.cols != n)
            throw std::runtime_error("occt_bench: the resampled grid is not " + std::to_string(n) +
                                     " x " + std::to_string(n));
        it = cache.emplace(n, std::move(grid)).first;
    }
    return it->second;
}

std::size_t surface_control(std::size_t n)
{
    return (3 * n + 5) / 10; // 30 % each way
}

fit::CurveFitParams fit_params(std::size_t count)
{
    return {.degree = kDegree,
            .control_count = std::uint32_t(count),
            .param = fit::Parameterization::Chord,
            .knots = fit::KnotPlacement::DeBoor};
}

// --- conversions ---------------------------------------------------------------------------

gp_Pnt to_occt(const Vec3d& p)
{
    return {p.x(), p.y(), p.z()};
}

TColgp_Array1OfPnt occt_points(std::span<const Vec3d> points)
{
    TColgp_Array1OfPnt out(1, int(points.size()));
    for (std::size_t i = 0; i < points.size(); ++i)
        out.SetValue(int(i) + 1, to_occt(points[i]));
    return out;
}

/// rows along OCCT's first index (u), columns along its second (v), as GeomAPI takes them.
TColgp_Array2OfPnt occt_grid(const fit::SurfaceGrid& grid)
{
    TColgp_Array2OfPnt out(1, int(grid.rows), 1, int(grid.cols));
    for (std::size_t r = 0; r < grid.rows; ++r)
        for (std::size_t c = 0; c < grid.cols; ++c)
            out.SetValue(int(r) + 1, int(c) + 1, to_occt(grid.at(r, c)));
    return out;
}

/// A full knot vector as OCCT's distinct knots and multiplicities.
struct KnotsMults
{
    TColStd_Array1OfReal knots;
    TColStd_Array1OfInteger mults;
};

KnotsMults distinct_knots(const std::vector<double>& full)
{
    std::vector<double> k;
    std::vector<int> m;
    for (double u : full)
    {
        if (!k.empty() && u == k.back())
            ++m.back();
        else
        {
            k.push_back(u);
            m.push_back(1);
        }
    }
    KnotsMults out{TColStd_Array1OfReal(1, int(k.size())),
                   TColStd_Array1OfInteger(1, int(k.size()))};
    for (std::size_t i = 0; i < k.size(); ++i)
    {
        out.knots.SetValue(int(i) + 1, k[i]);
        out.mults.SetValue(int(i) + 1, m[i]);
    }
    return out;
}

std::vector<double> full_knots(const TColStd_Array1OfReal& knots,
                               const TColStd_Array1OfInteger& mults)
{
    std::vector<double> out;
    for (int i = knots.Lower(); i <= knots.Upper(); ++i)
        out.insert(out.end(), std::size_t(mults(i)), knots(i));
    return out;
}

BSplineCurve from_occt(const Geom_BSplineCurve& c)
{
    BSplineCurve out;
    out.degree = c.Degree();
    out.knots = full_knots(c.Knots(), c.Multiplicities());
    for (int i = 1; i <= c.NbPoles(); ++i)
    {
        const gp_Pnt& p = c.Pole(i);
        out.control.emplace_back(p.X(), p.Y(), p.Z());
    }
    return out;
}

BSplineSurface from_occt(const Geom_BSplineSurface& s)
{
    BSplineSurface out;
    out.degree_u = s.UDegree();
    out.degree_v = s.VDegree();
    TColStd_Array1OfReal uk(1, s.NbUKnots()), vk(1, s.NbVKnots());
    TColStd_Array1OfInteger um(1, s.NbUKnots()), vm(1, s.NbVKnots());
    s.UKnots(uk);
    s.VKnots(vk);
    s.UMultiplicities(um);
    s.VMultiplicities(vm);
    out.knots_u = full_knots(uk, um);
    out.knots_v = full_knots(vk, vm);
    out.count_u = std::size_t(s.NbUPoles());
    out.count_v = std::size_t(s.NbVPoles());
    for (int i = 1; i <= s.NbUPoles(); ++i)
        for (int j = 1; j <= s.NbVPoles(); ++j)
        {
            const gp_Pnt& p = s.Pole(i, j);
            out.control.emplace_back(p.X(), p.Y(), p.Z());
        }
    return out;
}

Handle(Geom_BSplineCurve) to_occt(const BSplineCurve& c)
{
    const KnotsMults km = distinct_knots(c.knots);
    return new Geom_BSplineCurve(occt_points(c.control), km.knots, km.mults, c.degree);
}

Handle(Geom_BSplineSurface) to_occt(const BSplineSurface& s)
{
    TColgp_Array2OfPnt poles(1, int(s.count_u), 1, int(s.count_v));
    for (std::size_t i = 0; i < s.count_u; ++i)
        for (std::size_t j = 0; j < s.count_v; ++j)
            poles.SetValue(int(i) + 1, int(j) + 1, to_occt(s.at(i, j)));
    const KnotsMults u = distinct_knots(s.knots_u);
    const KnotsMults v = distinct_knots(s.knots_v);
    return new Geom_BSplineSurface(poles, u.knots, v.knots, u.mults, v.mults, s.degree_u,
                                   s.degree_v);
}

// --- the error measures, one for every row -------------------------------------------------

/// |C(u_k) − Q_k| over every data point (end points included: every fit here interpolates them).
fit::FitError error_at(const BSplineCurve& curve, std::span<const Vec3d> points,
                       std::span<const double> params)
{
    fit::FitError e;
    for (std::size_t k = 0; k < points.size(); ++k)
    {
        const double d = (fit::evaluate(curve, params[k]) - points[k]).norm();
        e.mean += d;
        e.max = std::max(e.max, d);
    }
    e.mean /= double(points.size());
    return e;
}

fit::FitError error_at(const BSplineSurface& surface, const fit::SurfaceGrid& grid,
                       std::span<const double> params_u, std::span<const double> params_v)
{
    fit::FitError e;
    for (std::size_t r = 0; r < grid.rows; ++r)
        for (std::size_t c = 0; c < grid.cols; ++c)
        {
            const double d =
                (fit::evaluate(surface, params_u[r], params_v[c]) - grid.at(r, c)).norm();
            e.mean += d;
            e.max = std::max(e.max, d);
        }
    e.mean /= double(grid.points.size());
    return e;
}

/// The distance from each data point to the closest point of the curve: the nearer of OCCT's
/// global projection (GeomAPI_ProjectPointOnCurve) and a local search from the point's own
/// parameter (Extrema_LocateExtPC), never more than the distance at that parameter.
fit::FitError error_closest(const Handle(Geom_BSplineCurve) & curve, std::span<const Vec3d> points,
                            std::span<const double> seeds)
{
    fit::FitError e;
    const double u0 = curve->FirstParameter(), u1 = curve->LastParameter();
    GeomAPI_ProjectPointOnCurve project;
    project.Init(curve, u0, u1);
    const GeomAdaptor_Curve adaptor(curve);
    Extrema_LocateExtPC locate;
    locate.Initialize(adaptor, u0, u1, 1e-12);
    for (std::size_t k = 0; k < points.size(); ++k)
    {
        const gp_Pnt q = to_occt(points[k]);
        double d = q.Distance(curve->Value(seeds[k]));
        project.Perform(q);
        if (project.NbPoints() > 0)
            d = std::min(d, project.LowerDistance());
        locate.Perform(q, seeds[k]);
        if (locate.IsDone())
            d = std::min(d, std::sqrt(locate.SquareDistance()));
        e.mean += d;
        e.max = std::max(e.max, d);
    }
    e.mean /= double(points.size());
    return e;
}

fit::FitError error_closest(const Handle(Geom_BSplineSurface) & surface,
                            const fit::SurfaceGrid& grid, std::span<const double> seeds_u,
                            std::span<const double> seeds_v)
{
    fit::FitError e;
    double u0 = 0, u1 = 0, v0 = 0, v1 = 0;
    surface->Bounds(u0, u1, v0, v1);
    GeomAPI_ProjectPointOnSurf project;
    project.Init(surface, u0, u1, v0, v1, 1e-9, Extrema_ExtAlgo_Tree);
    const GeomAdaptor_Surface adaptor(surface);
    Extrema_GenLocateExtPS locate(adaptor);
    for (std::size_t r = 0; r < grid.rows; ++r)
        for (std::size_t c = 0; c < grid.cols; ++c)
        {
            const gp_Pnt q = to_occt(grid.at(r, c));
            double d = q.Distance(surface->Value(seeds_u[r], seeds_v[c]));
            project.Perform(q);
            if (project.NbPoints() > 0)
                d = std::min(d, project.LowerDistance());
            locate.Perform(q, seeds_u[r], seeds_v[c], Standard_True);
            if (locate.IsDone())
                d = std::min(d, std::sqrt(locate.SquareDistance()));
            e.mean += d;
            e.max = std::max(e.max, d);
        }
    e.mean /= double(grid.points.size());
    return e;
}

/// Parameters as OCCT's multi-line chord parameterization starts them (Approx_BSplComputeLine::
/// Parameters: steps of the root of the summed squared distances across the lines), for seeding
/// the closest-point search on the GeomAPI surface, whose parameters it does not return.
std::vector<double> multiline_chord(std::size_t lines, std::size_t count,
                                    const std::function<const Vec3d&(std::size_t, std::size_t)>& at)
{
    std::vector<double> t(count, 0.0);
    for (std::size_t k = 1; k < count; ++k)
    {
        double sum = 0.0;
        for (std::size_t l = 0; l < lines; ++l)
            sum += (at(l, k) - at(l, k - 1)).squaredNorm();
        t[k] = t[k - 1] + std::sqrt(sum);
    }
    for (double& x : t)
        x /= t.back();
    return t;
}

void error_counters(benchmark::State& state, const fit::FitError& at, const fit::FitError& closest)
{
    state.counters["mean_error"] = at.mean;
    state.counters["max_error"] = at.max;
    state.counters["proj_mean_error"] = closest.mean;
    state.counters["proj_max_error"] = closest.max;
}

/// Searches Tol3D (log scale) for the run whose pole count is closest to `target`: pole
/// counts fall as the tolerance grows. Outside any timing.
template <class PolesOf>
double tolerance_for(std::size_t target, PolesOf poles_of)
{
    double lo = 1e-4, hi = 10.0; // scan units: the data spans ~100
    double best = hi;
    std::size_t best_gap = SIZE_MAX;
    for (int step = 0; step < 14 && best_gap != 0; ++step)
    {
        const double tol = std::sqrt(lo * hi);
        const std::size_t poles = poles_of(tol);
        std::fprintf(stderr, "occt_bench: Tol3D %.6g -> %zu poles (target %zu)\n", tol, poles,
                     target);
        const std::size_t gap = poles > target ? poles - target : target - poles;
        if (gap < best_gap)
        {
            best_gap = gap;
            best = tol;
        }
        if (poles > target)
            lo = tol;
        else
            hi = tol;
    }
    return best;
}

void label_threads(benchmark::State& state)
{
    state.SetLabel(std::to_string(state.range(0)) + (state.range(0) == 1 ? " thread" : " threads"));
}

// --- curves ---------------------------------------------------------------------------------

void BM_FitCurve_colorsurf(benchmark::State& state)
{
    const std::vector<Vec3d>& line = scan_line();
    fit::CurveFit fit;
    for (auto _ : state)
    {
        fit = fit::fit_curve(line, fit_params(kLineControl));
        benchmark::DoNotOptimize(fit.curve.control.data());
    }
    state.counters["poles"] = double(fit.curve.control.size());
    error_counters(state, error_at(fit.curve, line, fit.params),
                   error_closest(to_occt(fit.curve), line, fit.params));
}

/// Our chord parameters in OCCT's array (GeomAPI scales them to [0, 1] as they are).
TColStd_Array1OfReal occt_params(std::span<const double> params)
{
    TColStd_Array1OfReal out(1, int(params.size()));
    for (std::size_t i = 0; i < params.size(); ++i)
        out.SetValue(int(i) + 1, params[i]);
    return out;
}

void BM_FitCurve_occtPointsToBSpline(benchmark::State& state)
{
    const std::vector<Vec3d>& line = scan_line();
    const std::vector<double> params = fit::parameterize(line, fit::Parameterization::Chord);
    const TColgp_Array1OfPnt points = occt_points(line);
    const TColStd_Array1OfReal occ_params = occt_params(params);
    auto run = [&](double tol)
    {
        GeomAPI_PointsToBSpline approx;
        approx.Init(points, occ_params, kDegree, kDegree, GeomAbs_C2, tol);
        return approx.Curve();
    };
    static std::map<std::size_t, double> tolerances; // searched once per process
    auto found = tolerances.find(kLineControl);
    if (found == tolerances.end())
        found =
            tolerances
                .emplace(kLineControl, tolerance_for(kLineControl, [&](double tol)
                                                     { return std::size_t(run(tol)->NbPoles()); }))
                .first;
    const double tol = found->second;
    Handle(Geom_BSplineCurve) curve;
    for (auto _ : state)
    {
        curve = run(tol);
        benchmark::DoNotOptimize(curve.get());
    }
    state.counters["poles"] = double(curve->NbPoles());
    state.counters["tol3d"] = tol;
    error_counters(state, error_at(from_occt(*curve), line, params),
                   error_closest(curve, line, params));
}

/// AppDef_BSplineCompute, the engine under GeomAPI_PointsToBSpline, on our parameters and
/// knots with no knot search: one least-squares solve, end points passed through.
AppParCurves_MultiBSpCurve occt_fixed_fit(const AppDef_MultiLine& line, const math_Vector& params,
                                          const KnotsMults& knots)
{
    AppDef_BSplineCompute compute(kDegree, kDegree, 1e10, 1e10, 0, Standard_False,
                                  Approx_IsoParametric, Standard_True);
    compute.SetParameters(params);
    compute.SetKnotsAndMultiplicities(knots.knots, knots.mults);
    compute.SetContinuity(2);
    compute.Perform(line);
    return compute.Value();
}

math_Vector occt_vector(std::span<const double> values)
{
    math_Vector out(1, int(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i)
        out(int(i) + 1) = values[i];
    return out;
}

void BM_FitCurve_occtFixedKnots(benchmark::State& state)
{
    const std::vector<Vec3d>& line = scan_line();
    const fit::CurveFit ours = fit::fit_curve(line, fit_params(kLineControl));
    const math_Vector params = occt_vector(ours.params);
    const KnotsMults knots = distinct_knots(ours.curve.knots);
    const TColgp_Array1OfPnt points = occt_points(line);
    Handle(Geom_BSplineCurve) curve;
    for (auto _ : state)
    {
        AppDef_MultiLine multi(points);
        const AppParCurves_MultiBSpCurve fitted = occt_fixed_fit(multi, params, knots);
        TColgp_Array1OfPnt poles(1, fitted.NbPoles());
        fitted.Curve(1, poles);
        curve =
            new Geom_BSplineCurve(poles, fitted.Knots(), fitted.Multiplicities(), fitted.Degree());
        benchmark::DoNotOptimize(curve.get());
    }
    state.counters["poles"] = double(curve->NbPoles());
    error_counters(state, error_at(from_occt(*curve), line, ours.params),
                   error_closest(curve, line, ours.params));
}

// --- surfaces -------------------------------------------------------------------------------

void BM_FitSurface_colorsurf(benchmark::State& state)
{
    const std::size_t n = std::size_t(state.range(1));
    const fit::SurfaceGrid& grid = scan_grid(n);
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                std::size_t(state.range(0)));
    fit::SurfaceFit fit;
    for (auto _ : state)
    {
        fit = fit::fit_surface(grid, fit_params(surface_control(n)));
        benchmark::DoNotOptimize(fit.surface.control.data());
    }
    label_threads(state);
    state.counters["poles"] = double(fit.surface.control.size());
    state.counters["poles_u"] = double(fit.surface.count_u);
    state.counters["poles_v"] = double(fit.surface.count_v);
    error_counters(state, error_at(fit.surface, grid, fit.params_u, fit.params_v),
                   error_closest(to_occt(fit.surface), grid, fit.params_u, fit.params_v));
}

/// The part of fit_surface that is not the fit: its error at every grid point
/// (fit::fit_error, which fit_surface computes before it returns), alone.
void BM_FitSurfaceError_colorsurf(benchmark::State& state)
{
    const std::size_t n = std::size_t(state.range(1));
    const fit::SurfaceGrid& grid = scan_grid(n);
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                std::size_t(state.range(0)));
    const fit::SurfaceFit fit = fit::fit_surface(grid, fit_params(surface_control(n)));
    fit::FitError e;
    for (auto _ : state)
    {
        e = fit::fit_error(fit.surface, grid, fit.params_u, fit.params_v);
        benchmark::DoNotOptimize(e);
    }
    label_threads(state);
    state.counters["mean_error"] = e.mean;
    state.counters["max_error"] = e.max;
}

void BM_FitSurface_occtPointsToBSplineSurface(benchmark::State& state)
{
    const std::size_t n = std::size_t(state.range(1));
    const fit::SurfaceGrid& grid = scan_grid(n);
    const TColgp_Array2OfPnt points = occt_grid(grid);
    const std::size_t target = surface_control(n) * surface_control(n);
    auto run = [&](double tol)
    {
        GeomAPI_PointsToBSplineSurface approx;
        approx.Init(points, Approx_ChordLength, kDegree, kDegree, GeomAbs_C2, tol);
        return approx.Surface();
    };
    static std::map<std::size_t, double> tolerances; // searched once per process
    auto found = tolerances.find(n);
    if (found == tolerances.end())
        found = tolerances
                    .emplace(n, tolerance_for(target,
                                              [&](double tol)
                                              {
                                                  const auto s = run(tol);
                                                  return std::size_t(s->NbUPoles()) *
                                                         std::size_t(s->NbVPoles());
                                              }))
                    .first;
    const double tol = found->second;
    Handle(Geom_BSplineSurface) surface;
    for (auto _ : state)
    {
        surface = run(tol);
        benchmark::DoNotOptimize(surface.get());
    }
    label_threads(state);
    state.counters["poles"] = double(surface->NbUPoles() * surface->NbVPoles());
    state.counters["poles_u"] = double(surface->NbUPoles());
    state.counters["poles_v"] = double(surface->NbVPoles());
    state.counters["tol3d"] = tol;
    // Its parameters are its own (chord lengths of the grid, then of the rows' poles): the
    // closest-point distance stands for both measures.
    const std::vector<double> seeds_u = multiline_chord(
        grid.cols, grid.rows,
        [&](std::size_t c, std::size_t r) -> const Vec3d& { return grid.at(r, c); });
    const std::vector<double> seeds_v = multiline_chord(
        grid.rows, grid.cols,
        [&](std::size_t r, std::size_t c) -> const Vec3d& { return grid.at(r, c); });
    const fit::FitError closest = error_closest(surface, grid, seeds_u, seeds_v);
    error_counters(state, closest, closest);
}

void BM_FitSurface_occtFixedKnots(benchmark::State& state)
{
    const std::size_t n = std::size_t(state.range(1));
    const fit::SurfaceGrid& grid = scan_grid(n);
    const fit::SurfaceFit ours = fit::fit_surface(grid, fit_params(surface_control(n)));
    const math_Vector params_u = occt_vector(ours.params_u);
    const math_Vector params_v = occt_vector(ours.params_v);
    const KnotsMults knots_u = distinct_knots(ours.surface.knots_u);
    const KnotsMults knots_v = distinct_knots(ours.surface.knots_v);
    const TColgp_Array2OfPnt points = occt_grid(grid);
    const int rows = int(grid.rows);
    const int cols = int(grid.cols);
    Handle(Geom_BSplineSurface) surface;
    for (auto _ : state)
    {
        // As GeomAPI_PointsToBSplineSurface does it: every row fitted along v at once (one
        // multi-line of the columns), then the rows' poles fitted along u.
        AppDef_MultiLine line(cols);
        for (int j = 1; j <= cols; ++j)
        {
            AppDef_MultiPointConstraint mp(rows, 0);
            for (int i = 1; i <= rows; ++i)
                mp.SetPoint(i, points(i, j));
            line.SetValue(j, mp);
        }
        const AppParCurves_MultiBSpCurve along_v = occt_fixed_fit(line, params_v, knots_v);
        const int count_v = along_v.NbPoles();
        TColgp_Array1OfPnt poles_v(1, count_v);
        AppDef_MultiLine line2(rows);
        for (int i = 1; i <= rows; ++i)
        {
            along_v.Curve(i, poles_v);
            AppDef_MultiPointConstraint mp(count_v, 0);
            for (int j = 1; j <= count_v; ++j)
                mp.SetPoint(j, poles_v(j));
            line2.SetValue(i, mp);
        }
        const AppParCurves_MultiBSpCurve along_u = occt_fixed_fit(line2, params_u, knots_u);
        const int count_u = along_u.NbPoles();
        TColgp_Array2OfPnt poles(1, count_u, 1, count_v);
        TColgp_Array1OfPnt poles_u(1, count_u);
        for (int j = 1; j <= count_v; ++j)
        {
            along_u.Curve(j, poles_u);
            for (int i = 1; i <= count_u; ++i)
                poles(i, j) = poles_u(i);
        }
        surface = new Geom_BSplineSurface(poles, along_u.Knots(), along_v.Knots(),
                                          along_u.Multiplicities(), along_v.Multiplicities(),
                                          along_u.Degree(), along_v.Degree());
        benchmark::DoNotOptimize(surface.get());
    }
    label_threads(state);
    state.counters["poles"] = double(surface->NbUPoles() * surface->NbVPoles());
    state.counters["poles_u"] = double(surface->NbUPoles());
    state.counters["poles_v"] = double(surface->NbVPoles());
    error_counters(state, error_at(from_occt(*surface), grid, ours.params_u, ours.params_v),
                   error_closest(surface, grid, ours.params_u, ours.params_v));
}

void curve_args(benchmark::internal::Benchmark* b)
{
    b->Unit(benchmark::kMillisecond)->UseRealTime();
}

// range(0) = threads (OCCT's fits are single-threaded), range(1) = grid side.
void surface_args(benchmark::internal::Benchmark* b, bool ours)
{
    b->Unit(benchmark::kMillisecond)->UseRealTime()->ArgNames({"threads", "grid"});
    for (int n : {100, 200})
    {
        b->Args({1, n});
        if (ours)
            b->Args({2, n});
    }
}

BENCHMARK(BM_FitCurve_occtPointsToBSpline)->Apply(curve_args);
BENCHMARK(BM_FitCurve_occtFixedKnots)->Apply(curve_args);
BENCHMARK(BM_FitCurve_colorsurf)->Apply(curve_args);
BENCHMARK(BM_FitSurface_occtPointsToBSplineSurface)
    ->Apply([](benchmark::internal::Benchmark* b) { surface_args(b, false); });
BENCHMARK(BM_FitSurface_occtFixedKnots)
    ->Apply([](benchmark::internal::Benchmark* b) { surface_args(b, false); });
BENCHMARK(BM_FitSurface_colorsurf)
    ->Apply([](benchmark::internal::Benchmark* b) { surface_args(b, true); });
BENCHMARK(BM_FitSurfaceError_colorsurf)
    ->Apply([](benchmark::internal::Benchmark* b) { surface_args(b, true); });

} // namespace
} // namespace colorsurf::bench
