// SPDX-License-Identifier: MIT
#include "colorsurf/scan/shapes.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/spacing.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace colorsurf::scan
{

namespace
{

// Derived threshold: this many typical depth steps along the ray, or sample spacings (seen
// from a sensor, where a point's error lies along its ray, one spacing across it).
constexpr double kRangeSteps = 2.0;
constexpr double kSpacings = 3.0;
constexpr double kSensorSpacings = 1.0;
// Points hypotheses are scored on, at most; hypotheses scored in parallel per batch.
constexpr std::size_t kScoringPoints = 10000;
// Every other hypothesis draws its further points near its first one (in scan order: the same
// or the next lines), which lie on the same shape far more often than points anywhere; the
// share of such neighbours assumed on the first one's shape, for the hypotheses needed.
constexpr double kLocalShare = 0.5;
constexpr std::size_t kBatch = 64;
constexpr std::size_t kMinHypotheses = 64;
constexpr int kRefinePasses = 5;

// One point as the scoring sees it: where it is, its ray from the sensor (zero without one),
// how far it may lie off a shape (flat: any way; along: along its ray), its normal (zero
// without one).
struct Sample
{
    Vec3f p;
    Vec3f ray;
    float flat;
    float along;
    Vec3f normal;
};

std::uint64_t splitmix(std::uint64_t& state)
{
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

std::size_t draw(std::uint64_t& state, std::size_t n)
{
    // Lemire's multiply-shift: uniform enough for n far below 2^32, the same on every platform.
    return std::size_t((splitmix(state) >> 32) * std::uint64_t(n) >> 32);
}

// The indices of a minimal sample of `size` distinct points of n (n > size): uniform, or with
// `window` > 0 the further ones within `window` of the first (local sampling).
void draw_sample(std::uint64_t& state, std::size_t n, std::size_t size, std::size_t window,
                 std::array<std::size_t, 4>& idx)
{
    const bool local = window > 0 && n > 2 * size;
    for (std::size_t q = 0; q < size; ++q)
    {
        bool again = true;
        for (int tries = 0; again && tries < 16; ++tries)
        {
            if (q == 0 || !local)
                idx[q] = draw(state, n);
            else
            {
                const std::size_t lo = idx[0] > window ? idx[0] - window : 0;
                const std::size_t hi = std::min(n, idx[0] + window + 1);
                idx[q] = lo + draw(state, hi - lo);
            }
            again = std::find(idx.begin(), idx.begin() + q, idx[q]) != idx.begin() + q;
        }
    }
}

// A hypothesis: a plane n · p + d = 0 or a sphere |p - c| = r, in local coordinates.
struct Model
{
    Vec3d n = Vec3d::UnitZ();
    double d = 0.0;
    Vec3d c = Vec3d::Zero();
    double r = 0.0;
};

// Distance of s to the model and the shape's unit normal there.
inline float distance(ShapeKind kind, const Model& m, const Vec3f& p, Vec3f& g)
{
    if (kind == ShapeKind::Plane)
    {
        g = m.n.cast<float>();
        return g.dot(p) + float(m.d);
    }
    const Vec3f v = p - m.c.cast<float>();
    const float len = v.norm();
    g = len > 0.0f ? Vec3f(v / len) : Vec3f::UnitZ();
    return len - float(m.r);
}

// The inlier distance allowed at a sample for a shape whose normal there is g.
inline float tolerance(const Sample& s, const Vec3f& g)
{
    return std::max(s.flat, s.along * std::abs(g.dot(s.ray)));
}

// Whether s is an inlier; `cost` receives its truncated squared distance (MSAC).
inline bool score(ShapeKind kind, const Model& m, const Sample& s, float cos_normal, float& cost,
                  float& dist)
{
    Vec3f g;
    dist = distance(kind, m, s.p, g);
    const float tol = tolerance(s, g);
    const float e = tol > 0.0f ? dist / tol : (dist == 0.0f ? 0.0f : 2.0f);
    const bool normal_ok =
        cos_normal <= 0.0f || s.normal.isZero() || std::abs(s.normal.dot(g)) >= cos_normal;
    if (std::abs(e) > 1.0f || !normal_ok)
    {
        cost = 1.0f;
        return false;
    }
    cost = e * e;
    return true;
}

// A plane or sphere through the minimal sample; false when it is degenerate or off the axis.
bool minimal_model(ShapeKind kind, const Sample* const* pick, const ShapeParams& params,
                   double cos_axis, double scale, Model& m)
{
    if (kind == ShapeKind::Plane)
    {
        const Vec3d a = pick[0]->p.cast<double>();
        const Vec3d u = pick[1]->p.cast<double>() - a;
        const Vec3d v = pick[2]->p.cast<double>() - a;
        Vec3d n = u.cross(v);
        const double len = n.norm();
        if (!(len > 1e-12 * u.squaredNorm() + 1e-12 * v.squaredNorm()) || len == 0.0)
            return false;
        n /= len;
        if (params.axis && std::abs(n.dot(*params.axis)) < cos_axis)
            return false;
        m.n = n;
        m.d = -n.dot(a);
        return true;
    }
    // Sphere through four points: 2 (p_i - p_0) · c = |p_i|² - |p_0|².
    const Vec3d p0 = pick[0]->p.cast<double>();
    Eigen::Matrix3d A;
    Vec3d b;
    for (int i = 0; i < 3; ++i)
    {
        const Vec3d pi = pick[i + 1]->p.cast<double>() - p0;
        A.row(i) = 2.0 * pi.transpose();
        b[i] = pi.squaredNorm();
    }
    const double det = A.determinant();
    if (!(std::abs(det) > 1e-9 * std::pow(A.norm(), 3)))
        return false;
    const Vec3d c = A.partialPivLu().solve(b);
    const double r = c.norm();
    if (!std::isfinite(r) || r > 1e3 * scale || r <= 0.0)
        return false;
    m.c = c + p0;
    m.r = r;
    return true;
}

// The weighted least-squares shape of the points (weights w, the inverse square of each one's
// tolerance: a sensor's near points, whose noise is small, count most): a plane through their
// weighted centroid along the smallest eigenvector, or the algebraic sphere fit. False when it
// is degenerate.
bool refit(ShapeKind kind, const std::vector<Vec3f>& pts, const std::vector<double>& w, Model& m)
{
    if (pts.size() < (kind == ShapeKind::Plane ? 3u : 4u))
        return false;
    Vec3d mean = Vec3d::Zero();
    double total = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i)
    {
        mean += w[i] * pts[i].cast<double>();
        total += w[i];
    }
    if (!(total > 0.0))
        return false;
    mean /= total;
    if (kind == ShapeKind::Plane)
    {
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t i = 0; i < pts.size(); ++i)
        {
            const Vec3d q = pts[i].cast<double>() - mean;
            cov += w[i] * q * q.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
        Vec3d n = es.eigenvectors().col(0);
        if (!n.allFinite() || n.norm() == 0.0)
            return false;
        n.normalize();
        if (n.dot(m.n) < 0.0)
            n = -n; // keep the hypothesis' orientation
        m.n = n;
        m.d = -n.dot(mean);
        return true;
    }
    // |q|² + D·q + E = 0 over q = p - mean, linear least squares in (D, E).
    Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
    Eigen::Vector4d Atb = Eigen::Vector4d::Zero();
    for (std::size_t i = 0; i < pts.size(); ++i)
    {
        const Vec3d q = pts[i].cast<double>() - mean;
        const Eigen::Vector4d row(q.x(), q.y(), q.z(), 1.0);
        AtA += w[i] * row * row.transpose();
        Atb -= w[i] * row * q.squaredNorm();
    }
    const Eigen::Vector4d x = AtA.ldlt().solve(Atb);
    const Vec3d c = -0.5 * x.head<3>();
    const double r2 = c.squaredNorm() - x[3];
    if (!x.allFinite() || !(r2 > 0.0))
        return false;
    m.c = c + mean;
    m.r = std::sqrt(r2);
    return true;
}

struct Tally
{
    double cost = 0.0;
    std::size_t inliers = 0;
};

Tally tally(ShapeKind kind, const Model& m, const std::vector<Sample>& samples, float cos_normal)
{
    Tally t;
    for (const Sample& s : samples)
    {
        float cost = 0.0f, dist = 0.0f;
        t.inliers += score(kind, m, s, cos_normal, cost, dist);
        t.cost += cost;
    }
    return t;
}

void check(const ShapeParams& params)
{
    ShapeParams copy = params;
    check_param_limits(copy, "ShapeParams");
    if (params.axis)
    {
        if (!params.axis->allFinite() || params.axis->norm() == 0.0)
            throw InvalidParameter("ShapeParams.axis must be a direction, not 0,0,0");
        if (params.shape != ShapeKind::Plane)
            throw InvalidParameter("ShapeParams.axis is for planes only");
    }
}

} // namespace

ShapeResult find_shapes(const ScanCloud& cloud, const ShapeParams& params_in,
                        const Progress* progress)
{
    check(params_in);
    ShapeParams params = params_in;
    if (params.axis)
        params.axis->normalize();
    const std::size_t n = cloud.size();
    ShapeResult result;
    result.label.assign(n, ShapeResult::kNoShape);
    result.selected = Selection(n, 0);
    report(progress, "shapes", 0, params.count);

    // Each point's tolerances: one given distance, or the noise and spacing where it is.
    std::vector<Sample> all(n);
    const bool has_normals = cloud.has_normals() && params.max_angle > 0.0;
    const float cos_normal =
        has_normals ? float(std::cos(params.max_angle * std::numbers::pi / 180.0)) : 0.0f;
    const double cos_axis = std::cos(params.axis_angle * std::numbers::pi / 180.0);
    std::optional<SurfaceSteps> steps;
    std::optional<SamplingScale> scale;
    if (params.threshold == 0.0 && n > 0)
    {
        steps = surface_steps(cloud);
        if (steps)
            scale = sampling_scale(cloud);
        else
            params.threshold = kSpacings * median_spacing(cloud);
    }
    result.by_range = steps.has_value();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<std::size_t>& r)
                      {
                          for (std::size_t i = r.begin(); i < r.end(); ++i)
                          {
                              Sample& s = all[i];
                              s.p = cloud.positions[i];
                              s.normal = has_normals ? cloud.normals[i] : Vec3f::Zero();
                              if (steps)
                              {
                                  const Vec3f v = s.p - steps->scanner;
                                  const float range = v.norm();
                                  s.ray = range > 0.0f ? Vec3f(v / range) : Vec3f::Zero();
                                  s.flat = float(kSensorSpacings * scale->at(s.p));
                                  s.along = float(kRangeSteps * steps->noise.at(range));
                              }
                              else
                              {
                                  s.ray = Vec3f::Zero();
                                  s.flat = float(params.threshold);
                                  s.along = 0.0f;
                              }
                          }
                      });
    {
        std::vector<float> flat(n);
        for (std::size_t i = 0; i < n; ++i)
            flat[i] = std::max(all[i].flat, all[i].along);
        if (n > 0)
        {
            std::nth_element(flat.begin(), flat.begin() + n / 2, flat.end());
            result.median_threshold = flat[n / 2];
        }
    }
    const BBox box = bounding_box(cloud);
    const double extent = box.empty() ? 1.0 : std::max(box.diagonal(), 1e-30);
    const std::size_t m_size = params.shape == ShapeKind::Plane ? 3 : 4;
    const std::size_t min_inliers =
        std::max<std::size_t>({std::size_t(params.min_points),
                               std::size_t(std::ceil(params.min_share * double(n))), m_size});

    std::vector<std::uint32_t> active(n);
    for (std::size_t i = 0; i < n; ++i)
        active[i] = std::uint32_t(i);

    for (std::uint32_t k = 0; k < params.count && active.size() >= min_inliers; ++k)
    {
        report(progress, "shapes", k, params.count);
        // The scoring subset: evenly spread over the remaining points, in order.
        std::vector<Sample> scoring;
        const std::size_t stride = std::max<std::size_t>(1, active.size() / kScoringPoints);
        scoring.reserve(active.size() / stride + 1);
        for (std::size_t j = 0; j < active.size(); j += stride)
            scoring.push_back(all[active[j]]);
        const std::size_t s_n = scoring.size();
        // Local samples: within about two lines of the first point, in the scoring order.
        const double line_points =
            double(active.size()) / double(std::max<std::size_t>(1, cloud.line_count()));
        const std::size_t window =
            std::clamp<std::size_t>(std::size_t(2.5 * line_points / double(stride)), 16,
                                    std::max<std::size_t>(16, s_n / 2));

        Model best;
        double best_cost = std::numeric_limits<double>::infinity();
        std::size_t best_inliers = 0, needed = kMinHypotheses, drawn = 0;
        bool found = false;
        const std::size_t max_h = params.max_iterations;
        while (drawn < std::min(needed, max_h))
        {
            const std::size_t batch = std::min(kBatch, max_h - drawn);
            struct Scored
            {
                Model m;
                Tally t;
                bool ok = false;
            };
            std::vector<Scored> scored(batch);
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, batch, 1),
                [&](const tbb::blocked_range<std::size_t>& r)
                {
                    for (std::size_t b = r.begin(); b < r.end(); ++b)
                    {
                        std::uint64_t state = (std::uint64_t(params.seed) << 32) ^
                                              (std::uint64_t(k) << 48) ^
                                              std::uint64_t(drawn + b) * 0xD1B54A32D192ED03ull;
                        std::array<const Sample*, 4> pick{};
                        std::array<std::size_t, 4> idx{};
                        draw_sample(state, s_n, m_size, (drawn + b) % 2 == 1 ? window : 0, idx);
                        for (std::size_t q = 0; q < m_size; ++q)
                            pick[q] = &scoring[idx[q]];
                        Scored& out = scored[b];
                        out.ok = minimal_model(params.shape, pick.data(), params, cos_axis, extent,
                                               out.m);
                        if (out.ok)
                            out.t = tally(params.shape, out.m, scoring, cos_normal);
                    }
                });
            if (progress && progress->cancelled())
                throw Cancelled();
            for (std::size_t b = 0; b < batch; ++b)
                if (scored[b].ok && scored[b].t.cost < best_cost)
                {
                    best_cost = scored[b].t.cost;
                    best = scored[b].m;
                    best_inliers = scored[b].t.inliers;
                    found = true;
                }
            drawn += batch;
            // Hypotheses for `confidence` that one all-inlier sample was drawn.
            const double w = double(best_inliers) / double(std::max<std::size_t>(1, s_n));
            const double p_good = 0.5 * std::pow(w, double(m_size)) +
                                  0.5 * w * std::pow(kLocalShare, double(m_size - 1));
            if (p_good >= 1.0)
                needed = drawn;
            else if (p_good > 0.0)
            {
                const double h = std::log(1.0 - params.confidence) / std::log1p(-p_good);
                needed =
                    std::max(kMinHypotheses, std::size_t(std::min(std::ceil(h), double(max_h))));
            }
            else
                needed = max_h;
            report(progress, "shapes", k, params.count);
        }
        if (!found)
            break;

        // Local optimization on all remaining points: refit on the inliers while they grow.
        std::vector<std::uint32_t> inliers;
        std::vector<Vec3f> pts;
        std::vector<double> weights;
        double sum_sq = 0.0;
        Model model = best;
        auto collect = [&](const Model& m, std::vector<std::uint32_t>& out, double& sq)
        {
            out.clear();
            sq = 0.0;
            for (const std::uint32_t i : active)
            {
                float cost = 0.0f, dist = 0.0f;
                if (score(params.shape, m, all[i], cos_normal, cost, dist))
                {
                    out.push_back(i);
                    sq += double(dist) * double(dist);
                }
            }
        };
        collect(model, inliers, sum_sq);
        for (int pass = 0; pass < kRefinePasses; ++pass)
        {
            report(progress, "shapes", k, params.count);
            pts.clear();
            weights.clear();
            for (const std::uint32_t i : inliers)
            {
                pts.push_back(all[i].p);
                const double tol = std::max(all[i].flat, all[i].along);
                weights.push_back(tol > 0.0 ? 1.0 / (tol * tol) : 1.0);
            }
            Model next = model;
            if (!refit(params.shape, pts, weights, next))
                break;
            std::vector<std::uint32_t> more;
            double more_sq = 0.0;
            collect(next, more, more_sq);
            if (more.size() < inliers.size())
                break;
            const bool grew = more.size() > inliers.size();
            model = next;
            inliers.swap(more);
            sum_sq = more_sq;
            if (!grew)
                break;
        }
        if (inliers.size() < min_inliers)
            break;

        Shape shape;
        shape.kind = params.shape;
        shape.inliers = inliers.size();
        shape.rms = std::sqrt(sum_sq / double(inliers.size()));
        shape.hypotheses = drawn;
        if (params.shape == ShapeKind::Plane)
        {
            // Facing the sensor where there is one, else the largest component positive.
            Eigen::Index largest = 0;
            model.n.cwiseAbs().maxCoeff(&largest);
            const bool flip = steps ? model.n.dot(steps->scanner.cast<double>()) + model.d < 0.0
                                    : model.n[largest] < 0.0;
            if (flip)
            {
                model.n = -model.n;
                model.d = -model.d;
            }
            shape.normal = model.n;
            shape.d = model.d - model.n.dot(cloud.origin); // n · (x - origin) + d
        }
        else
        {
            shape.center = model.c + cloud.origin;
            shape.radius = model.r;
        }
        const auto label = std::uint32_t(result.shapes.size());
        result.shapes.push_back(shape);
        for (const std::uint32_t i : inliers)
        {
            result.label[i] = label;
            result.selected[i] = 1;
        }
        std::erase_if(active, [&](std::uint32_t i) { return result.label[i] == label; });
    }
    report(progress, "shapes", params.count, params.count);
    result.params = params;
    return result;
}

} // namespace colorsurf::scan
