// SPDX-License-Identifier: MIT
// Point and box fields are parameters like numbers (issue 28): seen through param_fields, set
// from their numbers with the count and finiteness checked, read back as the numbers set.
#include "colorsurf/core/params.h"

#include <gtest/gtest.h>
#include <limits>

namespace colorsurf
{
namespace
{

struct CropParams
{
    std::optional<Vec3d> eye;
    std::optional<BBox> box;
    double margin = 1.0;
};

template <class V>
void visit_params(CropParams& p, V&& v)
{
    v(p.eye, {.key = "eye", .help = "Where the sensor was", .unit = Unit::Length});
    v(p.box, {.key = "box", .help = "What to keep", .unit = Unit::Length});
    v(p.margin, {.key = "margin", .help = "Around the box", .min = 0.0, .unit = Unit::Length});
}

TEST(Params, PointAndBoxFieldsTakeTheirNumbersAndGiveThemBack)
{
    CropParams p;
    const std::vector<ParamField> fields = param_fields(p);
    ASSERT_EQ(fields.size(), 3u);
    EXPECT_EQ(vector_size(fields[0].ref), 3u);
    EXPECT_EQ(vector_size(fields[1].ref), 6u);
    EXPECT_EQ(vector_size(fields[2].ref), 0u) << "a number is no vector";
    EXPECT_TRUE(vector_values(fields[0].ref).empty()) << "unset until given";

    const std::vector<double> eye = {1, -2, 3.5};
    set_vector(fields[0].ref, eye, "crop.eye");
    ASSERT_TRUE(p.eye);
    EXPECT_EQ(*p.eye, Vec3d(1, -2, 3.5));
    EXPECT_EQ(vector_values(fields[0].ref), eye);

    const std::vector<double> box = {0, 0, 0, 1, 2, 3};
    set_vector(fields[1].ref, box, "crop.box");
    ASSERT_TRUE(p.box);
    EXPECT_EQ(p.box->max, Vec3d(1, 2, 3));
    EXPECT_EQ(vector_values(fields[1].ref), box);

    set_vector(fields[0].ref, {}, "crop.eye");
    EXPECT_FALSE(p.eye) << "no numbers unset it";

    // A copy through assign_field, as the fronts copy a typed value into a step's parameters.
    CropParams other;
    assign_field(fields[1], param_fields(other)[1]);
    EXPECT_EQ(vector_values(param_fields(other)[1].ref), box);
}

TEST(Params, APointOrBoxOfTheWrongShapeIsRefusedNamingTheField)
{
    CropParams p;
    const std::vector<ParamField> fields = param_fields(p);
    auto message = [&](std::size_t field, std::vector<double> values)
    {
        try
        {
            set_vector(fields[field].ref, values, "crop.x");
        }
        catch (const InvalidParameter& e)
        {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(message(0, {1, 2}).find("takes 3 numbers"), std::string::npos);
    EXPECT_NE(message(1, {1, 2, 3}).find("takes 6 numbers"), std::string::npos);
    EXPECT_NE(message(0, {1, std::numeric_limits<double>::quiet_NaN(), 3}).find("finite"),
              std::string::npos);
    EXPECT_NE(message(1, {0, 0, 0, 1, -1, 1}).find("min exceeds its max on y"), std::string::npos);
    EXPECT_EQ(message(2, {1, 2, 3}).find("crop.x: not a vector parameter"), 0u);
    EXPECT_FALSE(p.eye) << "a refused value leaves the field as it was";
    EXPECT_FALSE(p.box);
}

struct MoveParams
{
    std::optional<Vec4d> quaternion;
    std::optional<Mat4d> matrix;
};

template <class V>
void visit_params(MoveParams& p, V&& v)
{
    v(p.quaternion, {.key = "quaternion", .help = "qw,qx,qy,qz"});
    v(p.matrix, {.key = "matrix", .help = "row by row"});
}

TEST(Params, QuaternionAndMatrixFieldsKeepTheNumbersInTheOrderTyped)
{
    MoveParams p;
    const std::vector<ParamField> fields = param_fields(p);
    ASSERT_EQ(fields.size(), 2u);
    EXPECT_EQ(vector_type(fields[0].ref), "quaternion");
    EXPECT_EQ(vector_type(fields[1].ref), "matrix");
    EXPECT_EQ(vector_size(fields[1].ref), 16u);
    const std::vector<double> q = {0.5, 0.1, 0.2, 0.3};
    set_vector(fields[0].ref, q, "move.quaternion");
    EXPECT_EQ(vector_values(fields[0].ref), q);
    std::vector<double> rows(16);
    for (std::size_t i = 0; i < 16; ++i)
        rows[i] = double(i) + 0.25;
    set_vector(fields[1].ref, rows, "move.matrix");
    ASSERT_TRUE(p.matrix);
    EXPECT_EQ((*p.matrix)(0, 1), 1.25) << "row by row: the second number is row 0, column 1";
    EXPECT_EQ((*p.matrix)(1, 0), 4.25);
    EXPECT_EQ(vector_values(fields[1].ref), rows);
    try
    {
        set_vector(fields[1].ref, std::vector<double>{1, 2, 3}, "move.matrix");
        ADD_FAILURE() << "3 numbers accepted for a matrix";
    }
    catch (const InvalidParameter& e)
    {
        EXPECT_NE(std::string(e.what()).find("takes 16 numbers (16 numbers, row by row)"),
                  std::string::npos)
            << e.what();
    }
}

} // namespace
} // namespace colorsurf
