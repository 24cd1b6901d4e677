// SPDX-License-Identifier: MIT
#include "colorsurf/core/color.h"

#include "colorsurf/core/error.h"

#include <cmath>
#include <cstdlib>
#include <string>

namespace colorsurf
{
namespace
{

double srgb_linear(double c) // c in 0..1 (IEC 61966-2-1)
{
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// A table, because there are only 256 inputs and pow is the expensive part of a conversion.
const std::array<double, 256>& srgb_to_linear()
{
    static const std::array<double, 256> table = []
    {
        std::array<double, 256> t{};
        for (std::size_t i = 0; i < t.size(); ++i)
            t[i] = srgb_linear(static_cast<double>(i) / 255.0);
        return t;
    }();
    return table;
}

// Linear sRGB -> XYZ (D65). The white point is taken as the row sums of this matrix, so that
// sRGB white maps to L* = 100, a* = b* = 0 exactly (ΔE(white, black) = 100).
constexpr double kM[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                             {0.2126729, 0.7151522, 0.0721750},
                             {0.0193339, 0.1191920, 0.9503041}};
constexpr double kWhite[3] = {kM[0][0] + kM[0][1] + kM[0][2], kM[1][0] + kM[1][1] + kM[1][2],
                              kM[2][0] + kM[2][1] + kM[2][2]};

double lab_f(double t)
{
    constexpr double kDelta = 6.0 / 29.0;
    return t > kDelta * kDelta * kDelta ? std::cbrt(t) : t / (3.0 * kDelta * kDelta) + 4.0 / 29.0;
}

Vec3d lab_of_linear(double r, double g, double b)
{
    const double fx = lab_f((kM[0][0] * r + kM[0][1] * g + kM[0][2] * b) / kWhite[0]);
    const double fy = lab_f((kM[1][0] * r + kM[1][1] * g + kM[1][2] * b) / kWhite[1]);
    const double fz = lab_f((kM[2][0] * r + kM[2][1] * g + kM[2][2] * b) / kWhite[2]);
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

[[noreturn]] void bad_metric(ColorMetric metric)
{
    throw InvalidInput("ColorMetric: not a color metric, got " +
                       std::to_string(static_cast<int>(metric)));
}

} // namespace

double default_threshold(ColorMetric metric)
{
    switch (metric)
    {
    case ColorMetric::L1:
        return 75.0;
    case ColorMetric::L2:
        return 45.0;
    case ColorMetric::DeltaE76:
        return 20.0;
    }
    bad_metric(metric);
}

std::array<float, 3> to_lab(Rgb8 color)
{
    const auto& lin = srgb_to_linear();
    const Vec3d lab = lab_of_linear(lin[color.r], lin[color.g], lin[color.b]);
    return {static_cast<float>(lab[0]), static_cast<float>(lab[1]), static_cast<float>(lab[2])};
}

Vec3d to_lab(const Vec3d& rgb)
{
    return lab_of_linear(srgb_linear(rgb[0] / 255.0), srgb_linear(rgb[1] / 255.0),
                         srgb_linear(rgb[2] / 255.0));
}

double color_distance(Rgb8 a, Rgb8 b, ColorMetric metric)
{
    const int dr = a.r - b.r, dg = a.g - b.g, db = a.b - b.b;
    switch (metric)
    {
    case ColorMetric::L1:
        return std::abs(dr) + std::abs(dg) + std::abs(db);
    case ColorMetric::L2:
        return std::sqrt(static_cast<double>(dr * dr + dg * dg + db * db));
    case ColorMetric::DeltaE76:
    {
        const auto la = to_lab(a), lb = to_lab(b);
        const double dl = la[0] - lb[0], da = la[1] - lb[1], dbb = la[2] - lb[2];
        return std::sqrt(dl * dl + da * da + dbb * dbb);
    }
    }
    bad_metric(metric);
}

} // namespace colorsurf
