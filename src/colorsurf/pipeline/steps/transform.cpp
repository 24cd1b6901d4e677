// SPDX-License-Identifier: MIT
// Step "transform": moves the scan (and its mesh and fitted surfaces) as a whole by a 4x4 matrix
// or a translation and a quaternion, as a registration or a pose file gives them.
#include "colorsurf/core/transform.h"

#include "colorsurf/pipeline/steps/steps.h"

#include <utility>

namespace colorsurf::pipeline
{

namespace
{

struct TransformParams
{
    std::optional<Mat4d> matrix;
    std::optional<Vec3d> translation;
    std::optional<Vec4d> quaternion;
    bool invert = false;
};

template <class V>
void visit_params(TransformParams& p, V&& v)
{
    v(p.matrix, {.key = "matrix",
                 .help = "Move by this 4x4 affine matrix, 16 numbers row by row (last row 0,0,0,1)",
                 .unit = Unit::Length});
    v(p.translation, {.key = "translation",
                      .help = "Translate by tx,ty,tz (after the rotation)",
                      .unit = Unit::Length});
    v(p.quaternion, {.key = "quaternion",
                     .help = "Rotate about the origin by the unit quaternion qw,qx,qy,qz (w first, "
                             "as PCD's VIEWPOINT)"});
    v(p.invert, {.key = "invert",
                 .help = "Move by the inverse (a pose that maps the world into the scanner)"});
}

/// The matrix the parameters say, or nothing when none is given.
std::optional<Mat4d> matrix_of(const TransformParams& p, const StepContext& ctx,
                               const StepParams& params)
{
    auto name = [&](std::string_view key) { return param_names(ctx, "transform", params, {key}); };
    if (p.matrix && (p.translation || p.quaternion))
        throw InvalidParameter("give " + name("matrix") + ", or " + name("translation") +
                               " and/or " + name("quaternion") + ", not both");
    std::optional<Mat4d> m;
    if (p.matrix)
    {
        check_affine(*p.matrix, name("matrix"));
        m = *p.matrix;
    }
    else if (p.translation || p.quaternion)
    {
        const Vec4d q = p.quaternion.value_or(Vec4d(1, 0, 0, 0));
        if (!(q.norm() > 1e-12))
            throw InvalidParameter(name("quaternion") + " must not be 0,0,0,0 (no rotation is "
                                                        "1,0,0,0)");
        m = pose_matrix(p.translation.value_or(Vec3d::Zero()),
                        Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
    }
    if (m && p.invert)
        m = Mat4d(m->inverse());
    return m;
}

/// The fitted curves and surfaces and their sampled mesh, moved with the points.
void transform_fitted(Fitted& fitted, const Mat4d& m)
{
    const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
    const Vec3d t = m.topRightCorner<3, 1>();
    for (BSplineCurve& c : fitted.curves)
        for (Vec3d& p : c.control)
            p = a * p + t;
    for (BSplineSurface& s : fitted.surfaces)
        for (Vec3d& p : s.control)
            p = a * p + t;
    transform_mesh(fitted.sampled, m);
}

} // namespace

Step transform_step()
{
    return {
        .key = "transform",
        .title = "transform",
        .summary = "Move the scan as a whole by a 4x4 matrix, or a translation and a quaternion",
        .details = "--matrix takes 16 numbers row by row (a rigid motion, or any affine map with "
                   "last row 0,0,0,1); --translation and --quaternion qw,qx,qy,qz make a pose "
                   "(rotate, then translate). --pose FILE reads a matrix file, a Stanford .conf "
                   "entry or tx ty tz qx qy qz qw. Scan lines, colors and every channel stay; "
                   "normals turn with the scan; a mesh and fitted surfaces move along (a mirror "
                   "turns the faces' winding so they still face out). PCD files' VIEWPOINT: "
                   "--apply-viewpoint on reading.",
        .on_by_default = false,
        .needs_lines = false,
        .moves_whole = true,
        .defaults = [] { return StepParams(TransformParams{}); },
        .run =
            [](JobState& state, const StepParams& params, const StepContext& ctx)
        {
            const auto& p = params.as<TransformParams>();
            StepOutcome out;
            out.params = params_to_json(params);
            const std::optional<Mat4d> m = matrix_of(p, ctx, params);
            if (!m)
            {
                out.warnings.push_back(
                    "no transform given (" +
                    param_names(ctx, "transform", params, {"matrix", "translation", "quaternion"}) +
                    "): nothing moved");
                return out;
            }
            transform_cloud(state.cloud, *m);
            const double det = m->topLeftCorner<3, 3>().determinant();
            if (det < 0.0 && state.faces)
                for (Face& f : *state.faces)
                    std::swap(f[1], f[2]);
            if (state.fitted)
                transform_fitted(*state.fitted, *m);
            std::vector<double> rows;
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    rows.push_back((*m)(r, c));
            out.extra = {{"matrix", rows}, {"rigid", is_rigid(*m)}, {"determinant", det}};
            return out;
        },
    };
}

} // namespace colorsurf::pipeline
