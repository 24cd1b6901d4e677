// SPDX-License-Identifier: MIT
#include "colorsurf/core/bspline.h"
#include "colorsurf/core/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

BSplineCurve cubic_segment()
{
    return {.degree = 3,
            .knots = {0, 0, 0, 0, 1, 1, 1, 1},
            .control = {{0, 0, 0}, {1, 1, 0}, {2, 1, 0}, {3, 0, 0}}};
}

TEST(BSplineData, AWellFormedCurveAndSurfaceValidate)
{
    EXPECT_NO_THROW(validate(cubic_segment()));
    BSplineSurface s{.degree_u = 1,
                     .degree_v = 1,
                     .knots_u = {0, 0, 1, 1},
                     .knots_v = {0, 0, 1, 1},
                     .count_u = 2,
                     .count_v = 2,
                     .control = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 1}}};
    EXPECT_NO_THROW(validate(s));
    EXPECT_EQ(s.at(1, 1), Vec3d(1, 1, 1));
    s.control.pop_back();
    EXPECT_THAT([&] { validate(s); },
                ThrowsMessage<InvalidInput>(HasSubstr("3 control points for a 2 x 2 net")));
}

TEST(BSplineData, EachBrokenInvariantIsNamed)
{
    auto fails = [](auto change, const char* message)
    {
        BSplineCurve c = cubic_segment();
        change(c);
        EXPECT_THAT([&] { validate(c); }, ThrowsMessage<InvalidInput>(HasSubstr(message)));
    };
    fails([](BSplineCurve& c) { c.degree = 0; }, "degree must be at least 1");
    fails([](BSplineCurve& c) { c.control.resize(3); }, "needs at least 4 control points");
    fails([](BSplineCurve& c) { c.knots.pop_back(); }, "need 8 knots, got 7");
    fails([](BSplineCurve& c) { c.knots[4] = -1; }, "knot 4 (-1) is less than");
    fails([](BSplineCurve& c) { c.knots.assign(8, 0.0); }, "empty domain");
    fails([](BSplineCurve& c) { c.weights = {1, 1, 1}; }, "3 weights for 4 control points");
    fails([](BSplineCurve& c) { c.weights = {1, 0, 1, 1}; }, "weight 1 must be positive");
    fails([](BSplineCurve& c) { c.control[2].x() = std::nan(""); }, "control point 2");
}

} // namespace
} // namespace colorsurf
