// SPDX-License-Identifier: MIT
#include "colorsurf/align/icp.h"

#include "colorsurf/core/cell_index.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/kd_tree.h"
#include "colorsurf/core/spacing.h"
#include "colorsurf/core/transform.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <tbb/parallel_for.h>
#include <vector>

namespace colorsurf::align
{

namespace
{

constexpr std::uint32_t kNone = 0xffff'ffffu;
// Tukey's biweight at this many robust sigmas keeps 95 % efficiency on Gaussian residuals.
constexpr double kTukey = 4.685;
// The color residual's unit in the colored energy: a tenth of the gray range.
constexpr double kColorUnit = 0.1;
// Points per block of the parallel loops; the blocks' sums are added in order, so the result
// does not depend on the thread count.
constexpr std::size_t kBlock = 2048;

using Vec6d = Eigen::Matrix<double, 6, 1>;
using Mat6d = Eigen::Matrix<double, 6, 6>;

double gray(const Rgb8& c)
{
    return (0.299 * c.r + 0.587 * c.g + 0.114 * c.b) / 255.0;
}

/// The nearest point within a radius, for nanoflann's findNeighbors: the search prunes every
/// branch beyond the best distance so far, which starts at the radius.
struct NearestWithin
{
    float best;
    std::uint32_t index = kNone;
    explicit NearestWithin(float radius2)
        : best(radius2)
    {
    }
    bool full() const { return true; }
    float worstDist() const { return best; }
    bool addPoint(float dist, std::uint32_t i)
    {
        if (dist < best || (dist == best && i < index))
        {
            best = dist;
            index = i;
        }
        return true;
    }
};

/// Indices of the first point of each voxel of edge `voxel` (all points for voxel 0), in the
/// points' order. A voxel holding fewer than an eighth of the points a surface sampled at
/// `spacing` puts in it, (voxel / spacing)^2 / 8, is left out: on coarse voxels isolated
/// outliers would each keep a point as a whole stretch of surface does, and outnumber it.
std::vector<std::uint32_t> voxel_sample(const std::vector<Vec3d>& points, double voxel,
                                        double spacing)
{
    std::vector<std::uint32_t> out;
    if (!(voxel > 0.0))
    {
        out.resize(points.size());
        for (std::size_t i = 0; i < points.size(); ++i)
            out[i] = static_cast<std::uint32_t>(i);
        return out;
    }
    CellIndex cells;
    cells.reserve(points.size() / 4 + 16);
    const double inv = 1.0 / voxel;
    std::vector<std::uint32_t> first, count;
    for (std::size_t i = 0; i < points.size(); ++i)
    {
        const Vec3d& p = points[i];
        const Cell c{static_cast<std::int64_t>(std::floor(p.x() * inv)),
                     static_cast<std::int64_t>(std::floor(p.y() * inv)),
                     static_cast<std::int64_t>(std::floor(p.z() * inv))};
        const std::uint32_t id = cells.insert(c);
        if (id == first.size())
        {
            first.push_back(static_cast<std::uint32_t>(i));
            count.push_back(0);
        }
        ++count[id];
    }
    const double ratio = voxel / spacing;
    const std::uint32_t least =
        static_cast<std::uint32_t>(std::clamp(std::floor(ratio * ratio / 8.0), 1.0, 1e6));
    for (std::size_t id = 0; id < first.size(); ++id)
        if (count[id] >= least)
            out.push_back(first[id]);
    return out;
}

/// One level's target: its sample, a k-d tree over it, and the normals (and gray gradients on
/// the tangent planes) of the points paired so far.
class LevelTarget
{
public:
    LevelTarget(const std::vector<Vec3d>& points, const std::vector<double>& gray_values,
                const std::vector<Vec3f>* given_normals, std::vector<std::uint32_t> sample,
                std::uint32_t neighbors, bool gradients)
        : sample_(std::move(sample))
        , neighbors_(std::min<std::uint32_t>(neighbors, std::uint32_t(sample_.size())))
        , gradients_(gradients)
    {
        positions_.resize(sample_.size());
        for (std::size_t i = 0; i < sample_.size(); ++i)
            positions_[i] = points[sample_[i]].cast<float>();
        if (gradients_)
        {
            gray_.resize(sample_.size());
            for (std::size_t i = 0; i < sample_.size(); ++i)
                gray_[i] = gray_values[sample_[i]];
        }
        normals_.assign(sample_.size(), Vec3d::Zero());
        gradient_.assign(gradients_ ? sample_.size() : 0, Vec3d::Zero());
        ready_.assign(sample_.size(), 0);
        if (given_normals && !gradients_)
            for (std::size_t i = 0; i < sample_.size(); ++i)
            {
                const Vec3d n = (*given_normals)[sample_[i]].cast<double>();
                if (n.allFinite() && n.norm() > 0.5)
                {
                    normals_[i] = n.normalized();
                    ready_[i] = 1;
                }
            }
        tree_ = build_kd_tree(adaptor_);
    }

    std::size_t size() const { return sample_.size(); }
    const KdTree& tree() const { return *tree_; }
    Vec3d position(std::uint32_t j) const { return positions_[j].cast<double>(); }
    const Vec3d& normal(std::uint32_t j) const { return normals_[j]; }
    const Vec3d& gradient(std::uint32_t j) const { return gradient_[j]; }
    double gray_of(std::uint32_t j) const { return gray_[j]; }

    /// Computes the normals (and gradients) of the paired points that lack them.
    void prepare(const std::vector<std::uint32_t>& pairs)
    {
        todo_.clear();
        for (const std::uint32_t j : pairs)
            if (j != kNone && !ready_[j])
            {
                ready_[j] = 2; // queued
                todo_.push_back(j);
            }
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo_.size(), 256),
                          [&](const tbb::blocked_range<std::size_t>& range)
                          {
                              std::vector<std::uint32_t> idx(neighbors_);
                              std::vector<float> dist(neighbors_);
                              for (std::size_t t = range.begin(); t != range.end(); ++t)
                                  estimate(todo_[t], idx, dist);
                          });
        for (const std::uint32_t j : todo_)
            ready_[j] = 1;
    }

private:
    void estimate(std::uint32_t j, std::vector<std::uint32_t>& idx, std::vector<float>& dist)
    {
        const std::size_t found =
            tree_->knnSearch(positions_[j].data(), neighbors_, idx.data(), dist.data());
        const Vec3d p = position(j);
        Vec3d mean = Vec3d::Zero();
        for (std::size_t k = 0; k < found; ++k)
            mean += position(idx[k]);
        mean /= double(std::max<std::size_t>(found, 1));
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t k = 0; k < found; ++k)
        {
            const Vec3d d = position(idx[k]) - mean;
            cov += d * d.transpose();
        }
        Vec3d n = Vec3d::Zero();
        if (found >= 3)
        {
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
            eig.computeDirect(cov);
            n = eig.eigenvectors().col(0);
        }
        if (!n.allFinite() || n.norm() < 0.5)
            n = Vec3d::Zero(); // no plane here: pairs with it do not count
        else
            n.normalize();
        normals_[j] = n;
        if (!gradients_ || n.isZero())
            return;
        // The gray gradient d on the tangent plane: least squares of
        // g(q) - g(p) = d . (q' - p) over the neighbours q projected on the plane (q'), with
        // d . n = 0 as one more equation of the same weight as the others together.
        Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
        Vec3d b = Vec3d::Zero();
        double weight = 0.0;
        for (std::size_t k = 0; k < found; ++k)
        {
            Vec3d u = position(idx[k]) - p;
            u -= u.dot(n) * n;
            a += u * u.transpose();
            b += u * (gray_[idx[k]] - gray_[j]);
            weight += u.squaredNorm();
        }
        a += weight * n * n.transpose();
        const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
        if (lu.rank() < 3)
            return;
        Vec3d d = lu.solve(b);
        d -= d.dot(n) * n;
        if (d.allFinite())
            gradient_[j] = d;
    }

    std::vector<std::uint32_t> sample_;
    std::uint32_t neighbors_;
    bool gradients_;
    std::vector<Vec3f> positions_;
    PointsAdaptor adaptor_{positions_};
    std::unique_ptr<KdTree> tree_;
    std::vector<double> gray_;
    std::vector<Vec3d> normals_, gradient_;
    std::vector<std::uint8_t> ready_;
    std::vector<std::uint32_t> todo_;
};

/// The median of |values| (0 for none), values reordered.
double median_abs(std::vector<double>& values)
{
    if (values.empty())
        return 0.0;
    for (double& v : values)
        v = std::abs(v);
    const auto mid = values.begin() + std::ptrdiff_t(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
}

double tukey(double r, double c)
{
    if (!(std::abs(r) < c))
        return 0.0;
    const double u = r / c;
    return (1.0 - u * u) * (1.0 - u * u);
}

Mat4d rigid(const Eigen::Matrix3d& r, const Vec3d& t)
{
    Mat4d m = Mat4d::Identity();
    m.topLeftCorner<3, 3>() = r;
    m.topRightCorner<3, 1>() = t;
    return m;
}

Mat4d shift(const Vec3d& t)
{
    return rigid(Eigen::Matrix3d::Identity(), t);
}

void check_cloud(const ScanCloud& cloud, std::string_view name)
{
    if (cloud.size() < 6)
        throw InvalidInput("register_icp: the " + std::string(name) + " has " +
                           counted(cloud.size(), "point") + ", needs at least 6");
    for (std::size_t i = 0; i < cloud.size(); ++i)
        if (!cloud.positions[i].allFinite())
            throw InvalidInput("register_icp: the " + std::string(name) + "'s point " +
                               std::to_string(i) + " is not finite");
    if (!cloud.origin.allFinite())
        throw InvalidInput("register_icp: the " + std::string(name) + "'s origin is not finite");
}

void check_rigid(const Mat4d& m)
{
    if (!is_rigid(m))
        throw InvalidInput("register_icp: the initial pose is no rigid motion (a rotation and a "
                           "translation, last row 0 0 0 1)");
}

/// The sums of one block: J^T W J (upper triangle used), J^T W r, and the inlier statistics.
struct Sums
{
    Mat6d h = Mat6d::Zero();
    Vec6d b = Vec6d::Zero();
    double squares = 0.0; // of inlier point-to-plane distances
    std::size_t inliers = 0;

    void add(const Vec6d& j, double r, double w)
    {
        h.noalias() += w * j * j.transpose();
        b.noalias() += w * r * j;
    }
};

/// The source points' pairs of one iteration.
struct Pairs
{
    std::vector<std::uint32_t> target; ///< the paired target point, kNone for none
    std::vector<Vec3d> moved;          ///< the source point at the current pose
    std::vector<double> rg, rc;        ///< point-to-plane and color residuals (rc: colored only)
};

/// The sums of pairs [begin, end): a pair's row is [q × n, n] against its point-to-plane
/// residual (the linearized motion: rotation ω about the local origin, translation t), and
/// [q × d, d] against its color residual (d the gray gradient), Tukey-weighed by the geometry.
Sums block_sums(std::size_t begin, std::size_t end, const Pairs& pairs, const LevelTarget& target,
                double cg, double geometric_scale, double color_scale)
{
    Sums s;
    for (std::size_t i = begin; i < end; ++i)
    {
        const std::uint32_t j = pairs.target[i];
        if (j == kNone)
            continue;
        const double w = tukey(pairs.rg[i], cg);
        if (!(w > 0.0))
            continue;
        const Vec3d& q = pairs.moved[i];
        ++s.inliers;
        s.squares += pairs.rg[i] * pairs.rg[i];
        const Vec3d& n = target.normal(j);
        Vec6d row;
        row << q.cross(n), n;
        s.add(row * geometric_scale, pairs.rg[i] * geometric_scale, w);
        // The color residual of a pair the geometry keeps, with its weight: a color kernel of
        // its own would drop the very pairs that pull (an edge seen where there is none).
        if (!pairs.rc.empty())
        {
            const Vec3d& g = target.gradient(j);
            row << q.cross(g), g;
            s.add(row * color_scale, pairs.rc[i] * color_scale, w);
        }
    }
    return s;
}

} // namespace

PoseError pose_error(const Mat4d& estimate, const Mat4d& truth)
{
    // The nearest rotation first: a matrix printed with a few digits is not quite orthogonal,
    // and its trace alone can say 0 degrees for what is 0.02.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(estimate.topLeftCorner<3, 3>() *
                                                    truth.topLeftCorner<3, 3>().transpose(),
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
    return {Eigen::AngleAxisd(Eigen::Quaterniond(r).normalized()).angle() * 180.0 / M_PI,
            (estimate.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm()};
}

IcpResult register_icp(const ScanCloud& source, const ScanCloud& target, const Mat4d& initial,
                       const IcpParams& params, const Progress* progress)
{
    IcpParams p = params;
    check_param_limits(p, "IcpParams");
    check_cloud(source, "source");
    check_cloud(target, "target");
    check_rigid(initial);
    if (p.method == IcpMethod::Auto)
        p.method =
            source.has_colors() && target.has_colors() ? IcpMethod::Colored : IcpMethod::Plane;
    const bool colored = p.method == IcpMethod::Colored;
    if (colored && (!source.has_colors() || !target.has_colors()))
        throw InvalidInput("register_icp: colored ICP needs colors on both scans (the " +
                           std::string(!source.has_colors() ? "source" : "target") + " has none)");
    report(progress, "register", 0, 1);

    // Everything about the target's centre, in double.
    const BBox target_box = bounding_box(target);
    const Vec3d centre = target_box.center();
    std::vector<Vec3d> dst(target.size());
    const Vec3d dst_shift = target.origin - centre;
    for (std::size_t i = 0; i < target.size(); ++i)
        dst[i] = target.positions[i].cast<double>() + dst_shift;
    // The source as the initial pose places it, in the same frame.
    const Mat4d to_local = shift(-centre) * initial * shift(source.origin);
    std::vector<Vec3d> src(source.size());
    for (std::size_t i = 0; i < source.size(); ++i)
        src[i] = (to_local * source.positions[i].cast<double>().homogeneous()).head<3>();
    std::vector<double> dst_gray, src_gray;
    if (colored)
    {
        dst_gray.resize(target.size());
        for (std::size_t i = 0; i < target.size(); ++i)
            dst_gray[i] = gray(target.colors[i]);
        src_gray.resize(source.size());
        for (std::size_t i = 0; i < source.size(); ++i)
            src_gray[i] = gray(source.colors[i]);
    }

    BBox src_box;
    for (const Vec3d& q : src)
        src_box.add(q);
    const double diagonal = std::max(src_box.diagonal(), 1e-300);
    const Vec3d src_centre = src_box.center();
    double radius = 0.0; // of the source about its centre: how far a rotation moves it
    for (const Vec3d& q : src)
        radius = std::max(radius, (q - src_centre).norm());
    radius = std::max(radius, 1e-300);

    IcpResult result;
    result.method = p.method;
    double spacing = median_spacing(target);
    if (!(spacing > 0.0))
        spacing = median_nearest_distance(target.positions);
    if (!(spacing > 0.0))
        spacing = target_box.diagonal() * 1e-3;
    if (!(spacing > 0.0))
        throw InvalidInput("register_icp: the target's points all coincide");
    result.target_spacing = spacing;
    result.max_distance = p.max_distance > 0.0 ? p.max_distance : 3.0 * spacing;
    result.start_distance =
        std::max(p.start_distance > 0.0 ? p.start_distance : 0.1 * diagonal, result.max_distance);

    // Geometric residuals in spacings, color residuals in tenths of the gray range.
    const double geometric_scale = colored ? std::sqrt(1.0 - p.color_weight) / spacing : 1.0;
    const double color_scale = colored ? std::sqrt(p.color_weight) / kColorUnit : 0.0;

    Mat4d pose = Mat4d::Identity(); // of the placed source, in the local frame
    const std::size_t total = std::size_t(p.levels) * p.max_iterations;
    for (std::uint32_t level = 0; level < p.levels; ++level)
    {
        const bool finest = level + 1 == p.levels;
        const double t = p.levels == 1 ? 1.0 : double(level) / double(p.levels - 1);
        const double distance =
            result.start_distance * std::pow(result.max_distance / result.start_distance, t);
        const double voxel = std::max(distance / 4.0, spacing);
        IcpLevel info{.distance = distance, .voxel = voxel};

        const std::vector<std::uint32_t> src_sample = voxel_sample(src, voxel, spacing);
        LevelTarget dst_level(dst, dst_gray, target.has_normals() ? &target.normals : nullptr,
                              voxel_sample(dst, finest ? 0.0 : voxel, spacing), p.neighbors,
                              colored);
        info.source_points = src_sample.size();
        info.target_points = dst_level.size();
        const std::size_t n = src_sample.size();
        const std::size_t blocks = (n + kBlock - 1) / kBlock;
        Pairs pairs{std::vector<std::uint32_t>(n, kNone), std::vector<Vec3d>(n),
                    std::vector<double>(n), std::vector<double>(colored ? n : 0)};
        std::vector<std::uint32_t>& pair = pairs.target;
        std::vector<Vec3d>& moved = pairs.moved;
        std::vector<double>&rg = pairs.rg, &rc = pairs.rc;
        std::vector<double> scratch;
        std::vector<Sums> sums(blocks);
        const float radius2 = float(distance * distance);
        const double level_tolerance = p.tolerance * diagonal * (distance / result.max_distance);

        for (std::uint32_t it = 0; it < p.max_iterations; ++it)
        {
            report(progress, "register", std::size_t(level) * p.max_iterations + it, total);
            // Pairs: the nearest target point within the level's distance.
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512),
                              [&](const tbb::blocked_range<std::size_t>& range)
                              {
                                  for (std::size_t i = range.begin(); i != range.end(); ++i)
                                  {
                                      const Vec3d q =
                                          (pose * src[src_sample[i]].homogeneous()).head<3>();
                                      moved[i] = q;
                                      const Vec3f qf = q.cast<float>();
                                      NearestWithin nearest(radius2);
                                      dst_level.tree().findNeighbors(nearest, qf.data(),
                                                                     nanoflann::SearchParams());
                                      pair[i] = nearest.index;
                                  }
                              });
            dst_level.prepare(pair);

            // Residuals, then their robust scale.
            std::size_t paired = 0;
            scratch.clear();
            for (std::size_t i = 0; i < n; ++i)
            {
                const std::uint32_t j = pair[i];
                if (j == kNone || dst_level.normal(j).isZero())
                {
                    pair[i] = kNone;
                    continue;
                }
                ++paired;
                const Vec3d d = moved[i] - dst_level.position(j);
                rg[i] = d.dot(dst_level.normal(j));
                scratch.push_back(rg[i]);
                if (colored)
                    rc[i] = dst_level.gray_of(j) + dst_level.gradient(j).dot(d) -
                            src_gray[src_sample[i]];
            }
            if (paired < 6)
                throw InvalidInput("register_icp: " + counted(paired, "source point") +
                                   " lie within " + readable_number(distance) +
                                   " of the target at level " + std::to_string(level + 1) +
                                   " (needs 6): do the scans overlap, is the initial pose "
                                   "near, is start_distance large enough?");
            const double cg =
                std::clamp(kTukey * 1.4826 * median_abs(scratch), 0.01 * spacing, distance);
            // The normal equations of the linearized motion, summed in blocks added in order.
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                              [&](const tbb::blocked_range<std::size_t>& range)
                              {
                                  for (std::size_t blk = range.begin(); blk != range.end(); ++blk)
                                      sums[blk] = block_sums(
                                          blk * kBlock, std::min(n, (blk + 1) * kBlock), pairs,
                                          dst_level, cg, geometric_scale, color_scale);
                              });
            Sums all;
            for (const Sums& s : sums)
            {
                all.h += s.h;
                all.b += s.b;
                all.squares += s.squares;
                all.inliers += s.inliers;
            }
            info.rms = all.inliers ? std::sqrt(all.squares / double(all.inliers)) : 0.0;
            info.correspondences = all.inliers;
            if (finest)
                result.overlap = double(paired) / double(n);
            ++info.iterations;
            ++result.iterations;

            // Rotation in units of the source's radius, so both halves weigh alike; directions
            // the surfaces leave free (a plane's slide) are damped to stay where they are.
            Vec6d scale;
            scale << Vec3d::Constant(1.0 / radius), Vec3d::Ones();
            const Mat6d hs = scale.asDiagonal() * all.h * scale.asDiagonal();
            const double damping = 1e-6 * std::max(hs.diagonal().maxCoeff(), 1e-300);
            const Vec6d xs =
                (hs + damping * Mat6d::Identity()).ldlt().solve(-(scale.asDiagonal() * all.b));
            if (!xs.allFinite())
                break;
            const Vec6d x = scale.asDiagonal() * xs;
            const Vec3d omega = x.head<3>();
            const double angle = omega.norm();
            const Eigen::Matrix3d r =
                angle > 0.0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix()
                            : Eigen::Matrix3d::Identity();
            pose = rigid(r, x.tail<3>()) * pose;
            // How far the step moved any point of the source, at most.
            const double step = angle * (radius + (src_centre).norm()) + x.tail<3>().norm();
            if (step < level_tolerance)
            {
                info.converged = true;
                break;
            }
        }
        result.levels.push_back(info);
        if (finest)
        {
            result.rms = info.rms;
            result.correspondences = info.correspondences;
            result.converged = info.converged;
        }
    }
    report(progress, "register", total, total);
    // Back to world coordinates: source world -> local placed -> moved -> target world.
    result.transform = shift(centre) * pose * shift(-centre) * initial;
    return result;
}

} // namespace colorsurf::align
