// SPDX-License-Identifier: MIT
// Scan-line simplification (SPEC §5, thesis 3.3-3.4) and the voxel downsample.
//
// Every line is simplified on its own, so lines run in parallel (TBB) and each task writes only
// its own line's part of a preallocated mask or output cloud: results do not depend on the
// thread count. The simplifiers that build a new cloud (height, grid) run a counting pass, lay
// out the output, then a writing pass that repeats the same decisions.
#include "colorsurf/scan/simplify.h"

#include "colorsurf/core/cell_index.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/core/progress_counter.h"
#include "colorsurf/core/spacing.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <utility>
#include <vector>

namespace colorsurf::scan
{
namespace
{

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

void check_scale(double value, const char* field)
{
    if (!(std::isfinite(value) && value >= 0.0))
        throw InvalidInput(std::string(field) +
                           " must be finite and >= 0 (0 = derived from the point spacing), got " +
                           readable_number(value));
}

Vec3d at(const ScanCloud& cloud, std::size_t i)
{
    return cloud.positions[i].cast<double>();
}

using detail::ProgressCounter;

// The points of lines [first, last).
std::size_t points_of(const ScanCloud& cloud, std::size_t first, std::size_t last)
{
    return cloud.line_offsets[last] - cloud.line_offsets[first];
}

// Calls fn(k) for every line, in parallel over blocks of lines; counts each block's points.
template <typename Fn>
void for_each_line(const ScanCloud& cloud, ProgressCounter& progress, Fn&& fn)
{
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.line_count()),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                              fn(k);
                          progress.add(points_of(cloud, range.begin(), range.end()));
                      });
}

// ---- chord (3.3.4) -------------------------------------------------------------------------

// Plain scalar 3-vectors for the chord's inner loops: Eigen's Vector3d spends more instructions
// shuffling its 2 + 1 SSE lanes than on the arithmetic here.
struct V3
{
    double x, y, z;
};
inline V3 operator-(V3 a, V3 b)
{
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline double dot(V3 a, V3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline double cross2(V3 a, V3 b) // |a x b|²
{
    const double cx = a.y * b.z - a.z * b.y;
    const double cy = a.z * b.x - a.x * b.z;
    const double cz = a.x * b.y - a.y * b.x;
    return cx * cx + cy * cy + cz * cz;
}

#if defined(__GNUC__) // GCC and Clang; other compilers run the scalar loops, same results
#define COLORSURF_VECTOR_EXTENSIONS 1
// Two doubles and a lane mask as GCC and Clang vector extensions (SSE2 or NEON registers), for
// the loops GCC does not vectorize itself (selects, min/max).
using V2 = double __attribute__((vector_size(16)));

inline V2 load2(const double* p)
{
    V2 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
#endif

// A point between the anchor and the chord's end: v = P - A and |v|².
struct ChordPoint
{
    V3 v;
    double r2;
};

// The chord test for one anchor: exact, and O(1) per extension most of the time.
//
// Checking every point between the anchor A and the new end Q costs O(m) per extension and
// O(m²) per chord. Instead, an exact check that succeeds for w_ref = Q - A (direction u) leaves
// a bound. A point between that lies farther than S from A (nearer ones are within S of every
// chord) is at distance d <= D from the line (A, u) and projects at t > 0 on u; for a new end
// whose direction ŵ makes an angle θ < 90° with u, its distance to the line (A, ŵ) is at most
// d + t sin θ (split the point into t u and the rest). So sin θ <= σ = min over the points of
// (S - d) / t puts every point within S of that line, and R = max |P - A| <= |w| puts their
// projections inside the segment. No point crosses to the anchor's back side on the way from u
// to ŵ (sin θ only grows along the way, so the bound holds all along, and crossing would take
// the point farther than S from the line), so that is all. Each point's share of σ is taken as
// (S² - d²) / ((S + D) t) <= (S - d) / t: no square root per point.
//
// The point that joins the points between (the previous end) is covered by its own share of σ
// (when its |v| <= |w|) or else tested exactly, and only then added to σ and R. σ is kept as a
// fraction, so that no test, a branch the processor cannot predict, waits on a division. Only
// when the bound fails do we check every point exactly, which also recomputes σ, D and R at the
// new direction. The bound keeps 4e-9 S for the rounding of its own arithmetic, so what it
// accepts the exact test accepts too: the result is exactly the greedy rule's. A chord with
// fewer than kShort points between is simply checked in full at each extension: on noisy scans
// most chords are that short, and the bound's unpredictable branches cost more than the tests.
class ChordAnchor
{
public:
    // `between` has room for every point of the line.
    ChordAnchor(const Vec3f* points, std::size_t anchor, double tolerance, ChordPoint* between)
        : points_(points)
        , a_(point(anchor))
        , s2_(tolerance * tolerance)
        , bound_s_(tolerance * (1.0 - 4e-9))
        , between_(between)
        , next_(point(anchor + 1) - a_)
        , next_ww_(dot(next_, next_))
    {
    }

    // True when every point strictly between the anchor and q lies within S of segment A q.
    // Calls must come in order, q = anchor + 2, anchor + 3, ...
    bool accepts(std::size_t q)
    {
        const V3 w = point(q) - a_;
        const double ww = dot(w, w);
        // The point that joins the points between: the end of the previous call.
        const V3 v = next_;
        const double r2 = next_ww_;
        const double tv = next_tw_, cv = next_c_;
        between_[count_++] = {v, r2};
        // w against the reference, kept for when w joins the points between.
        const double tw = dot(w, ref_);
        const double c = ww * ref_ww_up_ - tw * tw;
        next_ = w;
        next_ww_ = ww;
        next_tw_ = tw;
        next_c_ = c;
        const bool near = r2 <= s2_;
        if (max_r2_ == 0.0 && near)
            return true; // every point between is within S of A
        if (count_ < kShort)
        {
            max_r2_ = std::max(max_r2_, near ? 0.0 : r2);
            return all_inside(w, ww);
        }
        // The bound covers the points between, and the joining point is within S of A, or its
        // own bound covers w, or the exact test says it is inside: all of it computed without a
        // branch, so that one branch decides.
        const Bound own = bound_of(tv, cv);
        const bool joins = near | ((r2 <= ww) & (c * own.kd <= own.kn * ww)) | inside(v, r2, w, ww);
        if (has_ref_ & (max_r2_ <= ww) & (tw > 0.0) & (c * kd_ <= kn_ * ww) & joins)
        {
            max_r2_ = std::max(max_r2_, near ? 0.0 : r2);
            const bool tighter = !near && own.kn * kd_ < kn_ * own.kd;
            kn_ = tighter ? own.kn : kn_;
            kd_ = tighter ? own.kd : kd_;
            return true;
        }
        max_r2_ = std::max(max_r2_, near ? 0.0 : r2);
        return check_exactly(w, ww);
    }

private:
    V3 point(std::size_t i) const
    {
        const Vec3f& p = points_[i];
        return {p.x(), p.y(), p.z()};
    }

    // The exact test of one point v against the segment from 0 to w, without branches.
    bool inside(V3 v, double r2, V3 w, double ww) const
    {
        const double t = dot(v, w);
        const V3 beyond = v - w;
        const bool before = r2 <= s2_;
        const bool after = dot(beyond, beyond) <= s2_;
        const bool along = cross2(v, w) <= s2_ * ww;
        return t <= 0.0 ? before : t >= ww ? after : along;
    }

    // σ² |w_ref|² as a fraction kn / kd (kd >= 0), so that no division holds up a test: the
    // test sin θ <= σ reads c kd <= kn |w|². 1 / 0 is no limit; -1 / 1 no bound.
    struct Bound
    {
        double kn, kd;
    };

    // The bound of a point farther than S from A, at t = v · w_ref and c >= |v x w_ref|² (see
    // accepts()). Where its d may exceed D it takes 2S for S + D. Below σ = 1e-6 (and where
    // d >= S) there is no bound: it would not survive its rounding.
    Bound bound_of(double t, double c) const
    {
        const double scale = c <= max_c_ ? sd_len_ : ss_len_;
        const double room = bound_s2ww_ - c;
        const double den = scale * t;
        const bool bounded = t > 0.0 && room >= 1e-6 * den;
        return {bounded ? room * room * ref_ww_ : -1.0, bounded ? den * den : 1.0};
    }

    // A short chord: every point tested, no bound kept (its branches would cost more).
    bool all_inside(V3 w, double ww) const
    {
        bool in = true;
        for (std::size_t i = 0; i < count_; ++i)
            in &= inside(between_[i].v, between_[i].r2, w, ww);
        return in;
    }

    bool check_exactly(V3 w, double ww)
    {
        const double s2ww = s2_ * ww;
        const double bound_s2ww = bound_s_ * bound_s_ * ww;
        double max_c = 0.0;
        double min_ratio = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < count_; ++i)
        {
            const ChordPoint& p = between_[i];
            const double t = dot(p.v, w);
            const double c = cross2(p.v, w); // line distance² * ww
            bool in;
            if (t <= 0.0)
                in = p.r2 <= s2_;
            else if (t >= ww)
            {
                const V3 beyond = p.v - w;
                in = dot(beyond, beyond) <= s2_;
            }
            else
                in = c <= s2ww;
            if (!in)
                return false;
            // A point farther than S from A that is inside has t > 0.
            const bool constrained = p.r2 > s2_;
            max_c = constrained ? std::max(max_c, c) : max_c;
            min_ratio = constrained ? std::min(min_ratio, (bound_s2ww - c) / t) : min_ratio;
        }
        has_ref_ = ww > 0.0;
        if (has_ref_)
        {
            ref_ = w;
            ref_ww_ = ww;
            ref_ww_up_ = ww * kRoundingUp;
            bound_s2ww_ = bound_s2ww;
            max_c_ = max_c;
            const double len = std::sqrt(ww);
            sd_len_ = bound_s_ * len + std::sqrt(max_c);
            ss_len_ = 2.0 * bound_s_ * len;
            const double sigma = min_ratio / sd_len_;
            // 1 / 0 when no point is farther than S from A (σ infinite).
            const bool unlimited = !(sigma < std::numeric_limits<double>::infinity());
            kn_ = unlimited ? 1.0 : sigma >= 1e-6 ? sigma * sigma * ww : -1.0;
            kd_ = unlimited ? 0.0 : 1.0;
            next_tw_ = ww; // the end is the next to join
            next_c_ = ww * ref_ww_up_ - ww * ww;
        }
        return true;
    }

    // |v|² |w|² - (v · w)² >= |v x w|² - 16 ulp |v|² |w|²: taking |v|² |w|² (1 + 2^-48) makes
    // the difference an upper bound of |v x w|² however much it cancels, so the bound stays
    // safe (if loose) when S is tiny against the chord.
    static constexpr double kRoundingUp = 1.0 + 0x1p-48;
    // Chords with fewer points between are checked in full each time.
    static constexpr std::size_t kShort = 6;

    const Vec3f* points_; // not the cloud: stores into the mask would make it reload the vector
    V3 a_;
    double s2_, bound_s_;
    ChordPoint* between_; // the points between the anchor and the end
    std::size_t count_ = 0;
    V3 next_;        // the end of the previous call minus the anchor: the next to join; its |v|²,
    double next_ww_; // v · w_ref and upper bound of |v x w_ref|²
    double next_tw_ = 0.0, next_c_ = 0.0;
    double max_r2_ = 0.0; // R² (0: every point between lies within S of A)
    bool has_ref_ = false;
    V3 ref_{0.0, 0.0, 0.0}; // w_ref
    double ref_ww_ = 0.0, ref_ww_up_ = 0.0;
    double bound_s2ww_ = 0.0;            // S² |w_ref|², with the bound's S
    double max_c_ = 0.0;                 // D² |w_ref|²
    double sd_len_ = 0.0, ss_len_ = 0.0; // (S + D) |w_ref| and 2 S |w_ref|
    double kn_ = -1.0, kd_ = 1.0;        // the least σ² |w_ref|², as a Bound
};

// keep holds the forced points of the line on entry (plus its end points). scratch is the
// calling task's, reused across its lines.
// `local` (when not null) holds S for each point of the line, taken at each anchor.
void chord_line(const ScanCloud& cloud, std::size_t b, std::size_t e, double tolerance,
                const float* local, std::uint8_t* keep, std::vector<ChordPoint>& scratch)
{
    keep[b] = keep[e - 1] = 1;
    if (scratch.size() < e - b)
        scratch.resize(e - b);
    // A hair under S, so that the promise holds however a caller rounds the distance.
    const double shave = 1.0 - 1e-9;
    const double s = tolerance * shave;
    std::size_t a = b;
    std::size_t forced = b; // the next kept point after a: a chord never passes it
    while (a < e - 1)
    {
        if (forced <= a)
        {
            forced = a + 1;
            while (!keep[forced])
                ++forced;
        }
        ChordAnchor chord(cloud.positions.data(), a, local ? double(local[a - b]) * shave : s,
                          scratch.data());
        std::size_t k = a + 1;
        while (k < forced && chord.accepts(k + 1))
            ++k;
        keep[k] = 1;
        a = k;
    }
}

// ---- output clouds (height, grid) ----------------------------------------------------------

// Lays out a new cloud with the given point count per line and every channel the input has.
ScanCloud make_output(const ScanCloud& in, const std::vector<std::size_t>& counts, const char* what)
{
    ScanCloud out;
    out.mode = in.mode;
    out.origin = in.origin;
    // Built apart and moved in: resizing the default {0} in place trips a GCC 12
    // -Warray-bounds false positive.
    std::vector<std::uint32_t> offsets;
    offsets.reserve(counts.size() + 1);
    offsets.push_back(0);
    std::size_t total = 0;
    for (const std::size_t count : counts)
    {
        total += count;
        if (total > std::numeric_limits<std::uint32_t>::max())
            throw InvalidInput(std::string(what) + " would create more than " +
                               std::to_string(std::numeric_limits<std::uint32_t>::max()) +
                               " points, more than a ScanCloud can index");
        offsets.push_back(static_cast<std::uint32_t>(total));
    }
    out.line_offsets = std::move(offsets);
    resize_channels(out, in, total);
    return out;
}

// Runs a per-line generator twice: once counting, once writing at the line's output offset.
// gen(k, emit) calls emit.copy(src), emit.lerp(a, r, t) or emit.mean(first, last) in order;
// synthetic (if non-null) marks the lerp points. Every channel is kept in step (DESIGN.md
// "nothing lost", core/channels.h); a point's line break is any break of the input points it
// passes since the previous output point, so no break is lost with the points skipped.
template <typename Gen>
ScanCloud build_output(const ScanCloud& in, const char* what, Gen&& gen, Mask* synthetic,
                       ProgressCounter& progress)
{
    struct Counter
    {
        std::size_t n = 0;
        void copy(std::size_t) { ++n; }
        void lerp(std::size_t, std::size_t, double) { ++n; }
        void mean(std::size_t, std::size_t) { ++n; }
    };
    std::vector<std::size_t> counts(in.line_count(), 0);
    for_each_line(in, progress,
                  [&](std::size_t k)
                  {
                      Counter counter;
                      gen(k, counter);
                      counts[k] = counter.n;
                  });
    ScanCloud out = make_output(in, counts, what);
    if (synthetic)
        synthetic->assign(out.size(), 0);
    struct Writer
    {
        const ScanCloud& in;
        ScanCloud& out;
        std::uint8_t* synthetic;
        std::size_t next;
        std::size_t passed; // the input points of the line before this one are passed
        std::size_t line;
        void copy(std::size_t src)
        {
            set_vertex(out, next, in, src);
            carry_break(src + 1);
        }
        void lerp(std::size_t a, std::size_t r, double t)
        {
            if (synthetic)
                synthetic[next] = 1;
            set_lerp(out, next, in, a, r, t);
            carry_break(a + 1);
        }
        void mean(std::size_t first, std::size_t last)
        {
            set_mean(out, next, in, IndexRange{first, last});
            carry_break(last);
        }
        void carry_break(std::size_t end)
        {
            if (in.has_line_breaks())
            {
                std::uint8_t any = 0;
                for (std::size_t i = passed; i < end; ++i)
                    any |= in.line_break[i];
                out.line_break[next] = next == out.line_offsets[line] ? 0 : any;
            }
            passed = std::max(passed, end);
            ++next;
        }
    };
    std::uint8_t* marks = synthetic ? synthetic->data() : nullptr;
    for_each_line(in, progress,
                  [&](std::size_t k)
                  {
                      Writer emit{in, out, marks, out.line_offsets[k], in.line_offsets[k], k};
                      gen(k, emit);
                  });
    return out;
}

// ---- height decision (3.3.3) ---------------------------------------------------------------

// The unit chord direction of line [b, e): first to last point; for a line that ends where it
// starts, first to the point farthest from the first. Zero for a line of coincident points.
Vec3d chord_direction(const ScanCloud& cloud, std::size_t b, std::size_t e)
{
    Vec3d d = at(cloud, e - 1) - at(cloud, b);
    if (d.squaredNorm() == 0.0)
    {
        double best = 0.0;
        for (std::size_t i = b + 1; i < e; ++i)
        {
            const Vec3d v = at(cloud, i) - at(cloud, b);
            if (v.squaredNorm() > best)
            {
                best = v.squaredNorm();
                d = v;
            }
        }
    }
    const double len = d.norm();
    return len > 0.0 ? Vec3d(d / len) : Vec3d::Zero();
}

// `window` caps how many points one step looks at: on a scan line (x growing) the points within
// 2T are far fewer, but on an unorganized "line" almost every later point can be, and the
// search would turn quadratic.
template <typename Emit>
void height_line(const ScanCloud& cloud, const Mask& forced, std::size_t k, double step,
                 std::size_t window, Emit& emit)
{
    const auto [b, e] = cloud.line_range(k);
    if (e - b <= 2 || step <= 0.0)
    {
        for (std::size_t i = b; i < e; ++i)
            emit.copy(i);
        return;
    }
    const Vec3d dir = chord_direction(cloud, b, e);
    const Vec3d first = at(cloud, b);
    auto x = [&](std::size_t i) { return (at(cloud, i) - first).dot(dir); };

    emit.copy(b);
    std::size_t a = b; // the last real point kept
    double xc = 0.0;   // x of the current point: a, or a point inserted after it
    // Points inserted, and real points passed over: an insertion needs a point passed over
    // before it, so a line never comes out with more points than it went in (a step finer than
    // the spacing would fill every gap between samples).
    std::size_t inserted = 0, passed = 0;
    while (a < e - 1)
    {
        // The point nearest to xc + T within 2T; never past a forced point or the line's end.
        std::size_t best = kNone;
        double best_err = std::numeric_limits<double>::infinity();
        const std::size_t last = std::min(e - 1, a + window);
        for (std::size_t j = a + 1; j <= last; ++j)
        {
            const double xj = x(j);
            if (xj - xc > 2.0 * step)
                break;
            const double err = std::abs(xj - (xc + step));
            if (err < best_err)
            {
                best_err = err;
                best = j;
            }
            if (forced[j])
                break;
        }
        if (best == kNone)
        {
            // Nothing within 2T: insert at xc + T on the segment to the next point (eq. 3.5,
            // which the thesis writes for the midpoint; a step of T keeps the spacing even).
            const double xa = x(a), xr = x(a + 1);
            const double xs = xc + step;
            if (inserted < passed && xs > xc && xs < xr)
            {
                emit.lerp(a, a + 1, (xs - xa) / (xr - xa));
                xc = xs;
                ++inserted;
                continue;
            }
            best = a + 1; // no room for another point, or no progress: the next real one
        }
        passed += best - a - 1;
        emit.copy(best);
        a = best;
        xc = x(best);
    }
}

// ---- grid (3.3.5, 3.4.2) -------------------------------------------------------------------

enum : std::uint8_t
{
    kInside = 0, // averaged (plain) or dropped (color mode)
    kKeep = 1,   // a real point in the output; the value color_boundaries() marks with
    kSplit = 2,  // plain mode: starts a new cell
};

// A function of the curvature angle θ in [0, π] between segments v1 and v2 that grows with it
// (0 .. 2), for comparing angles: sin²θ up to 90°, 2 - sin²θ beyond. No square root, no atan2,
// and as precise as the cross product for small angles. A repeated point (no direction) has no
// curvature: 0.
double curvature_key(V3 v1, V3 v2)
{
    const double lengths = dot(v1, v1) * dot(v2, v2);
    const double sine2 = cross2(v1, v2) / (lengths > 0.0 ? lengths : 1.0);
    return dot(v1, v2) >= 0.0 ? sine2 : 2.0 - sine2;
}

// Per-task scratch for one line at a time, reused across the lines of a block.
struct GridScratch
{
    std::vector<double> x, y, z; // the line's points
    std::vector<double> arc;     // arc length from the line's first point
    // A segment tree of the points' keys, 2 * size: a key is the curvature angle as float bits
    // (curvature_key() >= 0, so the bits order as the values) above the complement of the index,
    // so that the largest key is the largest angle, ties to the lower index, with no branch.
    std::vector<std::uint64_t> tree;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> stack;
};

// Cells of at most this many points are searched by a scan rather than the tree.
constexpr std::size_t kGridScanCell = 32;

std::uint64_t angle_key(double angle, std::size_t j)
{
    return std::uint64_t{std::bit_cast<std::uint32_t>(static_cast<float>(angle))} << 32 |
           (0xFFFFFFFFu - static_cast<std::uint32_t>(j));
}

// Fills s.arc (arc length from the first point) and s.tree (the segment tree of the curvature
// keys; O(log n) per split in 2n entries, where a sparse table would answer in O(1) but take
// n log n, too much for a long line) for the n >= 3 points at p (x, y, z floats). The line is
// first copied to double arrays, one per coordinate, so that the loops after vectorize.
void measure_line(const float* p, std::size_t n, GridScratch& s)
{
    for (std::vector<double>* a : {&s.x, &s.y, &s.z, &s.arc})
        a->resize(n);
    s.tree.resize(2 * n);
    double* x = s.x.data();
    double* y = s.y.data();
    double* z = s.z.data();
    double* arc = s.arc.data();
    std::uint64_t* leaf = s.tree.data() + n;
    for (std::size_t j = 0; j < n; ++j)
    {
        x[j] = p[3 * j];
        y[j] = p[3 * j + 1];
        z[j] = p[3 * j + 2];
    }
    arc[0] = 0.0;
    for (std::size_t j = 0; j < n - 1; ++j)
    {
        const double dx = x[j + 1] - x[j], dy = y[j + 1] - y[j], dz = z[j + 1] - z[j];
        arc[j + 1] = std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    // The running sum two segments a step, which halves its chain of dependent additions (and
    // stays non-decreasing: a + x <= a + (x + y) for y >= 0).
    std::size_t j = 1;
    for (; j + 1 < n; j += 2)
    {
        const double pair = arc[j] + arc[j + 1];
        arc[j] += arc[j - 1];
        arc[j + 1] = arc[j - 1] + pair;
    }
    if (j < n)
        arc[j] += arc[j - 1];
    // The curvature keys two at a time (GCC does not vectorize the selects), then the last.
    leaf[0] = angle_key(0.0, 0);
    j = 1;
#ifdef COLORSURF_VECTOR_EXTENSIONS
    for (; j + 1 < n - 1; j += 2)
    {
        const V2 x0 = load2(x + j - 1), x1 = load2(x + j), x2 = load2(x + j + 1);
        const V2 y0 = load2(y + j - 1), y1 = load2(y + j), y2 = load2(y + j + 1);
        const V2 z0 = load2(z + j - 1), z1 = load2(z + j), z2 = load2(z + j + 1);
        const V2 ax = x1 - x0, ay = y1 - y0, az = z1 - z0;
        const V2 bx = x2 - x1, by = y2 - y1, bz = z2 - z1;
        const V2 lengths = (ax * ax + ay * ay + az * az) * (bx * bx + by * by + bz * bz);
        const V2 cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
        const V2 sine2 = (cx * cx + cy * cy + cz * cz) / (lengths > 0.0 ? lengths : 1.0);
        const V2 cosine = ax * bx + ay * by + az * bz;
        const V2 key = cosine >= 0.0 ? sine2 : 2.0 - sine2;
        leaf[j] = angle_key(key[0], j);
        leaf[j + 1] = angle_key(key[1], j + 1);
    }
#endif
    for (; j < n - 1; ++j)
    {
        const V3 v1{x[j] - x[j - 1], y[j] - y[j - 1], z[j] - z[j - 1]};
        const V3 v2{x[j + 1] - x[j], y[j + 1] - y[j], z[j + 1] - z[j]};
        leaf[j] = angle_key(curvature_key(v1, v2), j);
    }
    leaf[n - 1] = angle_key(0.0, n - 1);
    for (j = n - 1; j >= 1; --j)
        s.tree[j] = std::max(s.tree[2 * j], s.tree[2 * j + 1]);
}

// Marks the cells of line k in codes[b, e), which hold kKeep at the forced points and kInside
// elsewhere on entry (SPEC §5). Within each stretch between kept points
// (line ends, forced points) a cell [l, r] longer than T (arc length L) is split at the interior
// point of largest curvature angle, the split point bounding both halves, until no cell is
// longer than T or has no interior point left. The split point is chosen among the points whose
// arc position lies in the middle half of the cell (and, when L <= 2T, leaves both halves no
// longer than T): taken literally, the rule splits a line whose curvature grows steadily at the
// point next to its end again and again, peeling off one point at a time and keeping them all.
// With the margin, cells end between T/4 and T long, and the depth is logarithmic.
void grid_line(const ScanCloud& cloud, std::size_t k, double cell, bool color_mode,
               std::uint8_t* codes, GridScratch& s)
{
    const auto [b, e] = cloud.line_range(k);
    const std::size_t n = e - b;
    if (n == 0)
        return;
    codes[b] = codes[e - 1] = kKeep;
    if (n <= 2)
        return;

    measure_line(cloud.positions[b].data(), n, s);
    const double* arc = s.arc.data();
    const std::uint64_t* leaf = s.tree.data() + n;
    auto argmax = [&](std::size_t lo, std::size_t hi) // inclusive
    {
        std::uint64_t best = 0;
        for (std::size_t l = lo + n, r = hi + n + 1; l < r; l >>= 1, r >>= 1)
        {
            if (l & 1)
                best = std::max(best, s.tree[l++]);
            if (r & 1)
                best = std::max(best, s.tree[--r]);
        }
        return static_cast<std::size_t>(0xFFFFFFFFu - static_cast<std::uint32_t>(best));
    };

    const std::uint8_t split_code = color_mode ? kKeep : kSplit;
    // Only cells that will be split go on the stack.
    const auto push = [&](std::size_t cl, std::size_t cr)
    {
        if (cr - cl >= 2 && arc[cr] - arc[cl] > cell)
            s.stack.emplace_back(static_cast<std::uint32_t>(cl), static_cast<std::uint32_t>(cr));
    };
    std::size_t l = 0;
    for (std::size_t r = 1; r < n; ++r)
    {
        if (codes[b + r] != kKeep)
            continue;
        s.stack.clear();
        push(l, r);
        while (!s.stack.empty())
        {
            const auto [cl, cr] = s.stack.back();
            s.stack.pop_back();
            const double length = arc[cr] - arc[cl];
            double from = 0.25 * length, to = 0.75 * length;
            if (length <= 2.0 * cell)
            {
                from = std::max(from, length - cell);
                to = std::min(to, cell);
            }
            const double first = arc[cl] + from, last = arc[cl] + to;
            std::size_t m = kNone;
            if (cr - cl <= kGridScanCell)
            {
                // A short cell: one pass over it finds the candidate of largest
                // key (0: none; a key is never 0), as the tree would.
                std::uint64_t best = 0;
                for (std::size_t j = cl + 1; j < cr; ++j)
                    best = std::max(best, arc[j] >= first && arc[j] <= last ? leaf[j] : 0);
                if (best != 0)
                    m = 0xFFFFFFFFu - static_cast<std::uint32_t>(best);
            }
            else
            {
                const std::size_t lo =
                    static_cast<std::size_t>(std::lower_bound(arc + cl + 1, arc + cr, first) - arc);
                const std::size_t hi =
                    static_cast<std::size_t>(std::upper_bound(arc + cl + 1, arc + cr, last) - arc);
                if (lo < hi)
                    m = argmax(lo, hi - 1);
            }
            if (m == kNone)
            {
                // No point that far from both ends (a sparse stretch): the one nearest the middle.
                const double mid = 0.5 * (arc[cl] + arc[cr]);
                m = static_cast<std::size_t>(std::lower_bound(arc + cl + 1, arc + cr, mid) - arc);
                if (m == cr || (m > cl + 1 && mid - arc[m - 1] <= arc[m] - mid))
                    --m;
            }
            codes[b + m] = split_code;
            push(cl, m);
            push(m, cr);
        }
        l = r;
    }
}

// Emits line k from its codes. Color mode: the kept points as they are. Plain mode: each run of
// points from a split point (or after a kept point) up to the next kept or split point is one cell,
// emitted as its mean; the cells are disjoint, so no point counts twice and no mean falls into a
// gap between two cells.
template <typename Emit>
void grid_emit(const ScanCloud& cloud, const std::uint8_t* codes, std::size_t k, bool color_mode,
               Emit& emit)
{
    const auto [b, e] = cloud.line_range(k);
    if (color_mode)
    {
        for (std::size_t i = b; i < e; ++i)
            if (codes[i] == kKeep)
                emit.copy(i);
        return;
    }
    std::size_t open = kNone;
    for (std::size_t i = b; i < e; ++i)
    {
        const std::uint8_t code = codes[i];
        if (code == kInside)
        {
            if (open == kNone)
                open = i;
            continue;
        }
        if (open != kNone)
            emit.mean(open, i);
        open = kNone;
        if (code == kKeep)
            emit.copy(i);
        else
            open = i;
    }
}

// ---- voxel downsample ----------------------------------------------------------------------

} // namespace

namespace
{

// The points every simplifier keeps: the color boundaries, and both ends of every line break,
// so that the runs between breaks keep their ends as lines do and no chord or cell spans a gap.
Mask forced_points(const ScanCloud& cloud, const ColorBoundaryParams& color)
{
    Mask forced = color_boundaries(cloud, color);
    if (cloud.has_line_breaks())
        for (std::size_t k = 0; k < cloud.line_count(); ++k)
        {
            const auto [b, e] = cloud.line_range(k);
            for (std::size_t i = b + 1; i < e; ++i)
                if (cloud.line_break[i])
                    forced[i - 1] = forced[i] = 1;
        }
    return forced;
}

} // namespace

double resolve_scale(double value, double factor, const ScanCloud& cloud)
{
    return value > 0.0 ? value : factor * median_spacing(cloud);
}

Keep simplify_factor(const ScanCloud& cloud, const FactorParams& params, const Progress* progress)
{
    if (params.n < 2)
        throw InvalidInput("FactorParams.n must be >= 2, got " + std::to_string(params.n));
    Keep keep(forced_points(cloud, params.color)); // forced points are kept
    ProgressCounter counter(progress, "simplify_factor", cloud.size());
    const std::size_t n = params.n;
    std::uint8_t* flags = keep.data();
    for_each_line(cloud, counter,
                  [&](std::size_t k)
                  {
                      const auto [b, e] = cloud.line_range(k);
                      if (b == e)
                          return;
                      for (std::size_t i = b; i < e; i += n)
                          flags[i] = 1;
                      flags[e - 1] = 1;
                  });
    counter.finish();
    return keep;
}

Keep simplify_spatial(const ScanCloud& cloud, const SpatialParams& params, const Progress* progress)
{
    check_scale(params.distance, "SpatialParams.distance");
    Keep keep(forced_points(cloud, params.color)); // forced points are kept
    const double d = resolve_scale(params.distance, kSpatialSpacingFactor, cloud);
    const double d2 = d * d;
    ProgressCounter counter(progress, "simplify_spatial", cloud.size());
    std::uint8_t* flags = keep.data();
    for_each_line(cloud, counter,
                  [&](std::size_t k)
                  {
                      const auto [b, e] = cloud.line_range(k);
                      if (b == e)
                          return;
                      flags[b] = flags[e - 1] = 1;
                      Vec3d last = at(cloud, b);
                      for (std::size_t i = b + 1; i + 1 < e; ++i)
                      {
                          const Vec3d p = at(cloud, i);
                          if (flags[i] || (p - last).squaredNorm() >= d2)
                          {
                              flags[i] = 1;
                              last = p;
                          }
                      }
                  });
    counter.finish();
    return keep;
}

double finest_step(const ScanCloud& cloud)
{
    if (cloud.empty())
        return 0.0;
    const BBox box = bounding_box(cloud);
    return 1e-6 * (box.max - box.min).norm();
}

HeightResult simplify_height(const ScanCloud& cloud, const HeightParams& params,
                             const Progress* progress)
{
    check_scale(params.step, "HeightParams.step");
    if (params.step > 0.0 && params.step < finest_step(cloud))
        throw InvalidInput("HeightParams.step " + readable_number(params.step) +
                           " is below what the coordinates resolve (" +
                           readable_number(finest_step(cloud)) + ")");
    const Mask forced = forced_points(cloud, params.color);
    const double spacing = median_spacing(cloud);
    const double step = params.step > 0.0 ? params.step : kHeightSpacingFactor * spacing;
    const double ratio = spacing > 0.0 ? step / spacing : 0.0;
    const std::size_t window =
        ratio < 1e6 ? 64 + 16 * static_cast<std::size_t>(std::ceil(ratio)) : cloud.size();
    ProgressCounter counter(progress, "simplify_height", 2 * cloud.size()); // count, write
    HeightResult result;
    result.cloud = build_output(
        cloud, "simplify_height",
        [&](std::size_t k, auto& emit) { height_line(cloud, forced, k, step, window, emit); },
        &result.synthetic, counter);
    counter.finish();
    return result;
}

void local_chord_tolerance_of_line(const ScanCloud& cloud, const SamplingScale& scale,
                                   std::size_t b, std::size_t e, float* out)
{
    local_roughness(cloud.positions.data() + b, e - b, kChordNoiseWindow, out);
    for (std::size_t i = b; i < e; ++i)
        out[i - b] = float(std::max(kChordSpacingFactor * scale.at(cloud.positions[i]),
                                    kChordNoiseFactor * double(out[i - b])));
}

std::vector<float> local_chord_tolerance(const ScanCloud& cloud)
{
    std::vector<float> out(cloud.size());
    const SamplingScale scale = sampling_scale(cloud);
    tbb::parallel_for(std::size_t(0), cloud.line_count(),
                      [&](std::size_t k)
                      {
                          const auto [b, e] = cloud.line_range(k);
                          local_chord_tolerance_of_line(cloud, scale, b, e, out.data() + b);
                      });
    return out;
}

Keep simplify_chord(const ScanCloud& cloud, const ChordParams& params, const Progress* progress)
{
    check_scale(params.tolerance, "ChordParams.tolerance");
    Keep keep(forced_points(cloud, params.color)); // forced points are kept
    const bool local = params.tolerance == 0.0 && cloud.line_count() > 1;
    const double tolerance =
        local ? 0.0 : resolve_scale(params.tolerance, kChordSpacingFactor, cloud);
    const SamplingScale scale = local ? sampling_scale(cloud) : SamplingScale{};
    ProgressCounter counter(progress, "simplify_chord", cloud.size());
    std::uint8_t* flags = keep.data();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.line_count()),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          std::vector<ChordPoint> scratch;
                          std::vector<float> s;
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                          {
                              const auto [b, e] = cloud.line_range(k);
                              if (b == e)
                                  continue;
                              if (local)
                              {
                                  s.resize(e - b);
                                  local_chord_tolerance_of_line(cloud, scale, b, e, s.data());
                              }
                              chord_line(cloud, b, e, tolerance, local ? s.data() : nullptr, flags,
                                         scratch);
                          }
                          counter.add(points_of(cloud, range.begin(), range.end()));
                      });
    counter.finish();
    return keep;
}

ScanCloud simplify_grid(const ScanCloud& cloud, const GridParams& params, const Progress* progress)
{
    check_scale(params.cell, "GridParams.cell");
    // The forced points (1 = kKeep) become the cells' codes in place.
    Mask codes = forced_points(cloud, params.color);
    const double cell = resolve_scale(params.cell, kGridSpacingFactor, cloud);
    // Three passes over the points: cells, then the output's count and its writing.
    ProgressCounter counter(progress, "simplify_grid", 3 * cloud.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cloud.line_count()),
                      [&](const tbb::blocked_range<std::size_t>& range)
                      {
                          GridScratch scratch;
                          for (std::size_t k = range.begin(); k != range.end(); ++k)
                              grid_line(cloud, k, cell, params.color_mode, codes.data(), scratch);
                          counter.add(points_of(cloud, range.begin(), range.end()));
                      });
    ScanCloud out = build_output(
        cloud, "simplify_grid",
        [&](std::size_t k, auto& emit)
        { grid_emit(cloud, codes.data(), k, params.color_mode, emit); },
        nullptr, counter);
    counter.finish();
    return out;
}

Keep downsample_voxel(const ScanCloud& cloud, const VoxelParams& params, const Progress* progress)
{
    check_scale(params.voxel, "VoxelParams.voxel");
    validate(cloud);
    const std::size_t n = cloud.size();
    const double voxel = resolve_scale(params.voxel, kVoxelSpacingFactor, cloud);
    // Three passes over the points: voxel ids, centroids, nearest points.
    ProgressCounter counter(progress, "downsample_voxel", 3 * n);
    auto step = [&](std::size_t i)
    {
        if ((i + 1) % ProgressCounter::kStep == 0)
            counter.add(ProgressCounter::kStep);
    };
    if (n == 0 || !(voxel > 0.0))
    {
        counter.finish();
        return Keep(n, 1);
    }

    Eigen::Vector3f lo = cloud.positions.front(), hi = lo;
    for (const auto& p : cloud.positions)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    const Vec3d origin = lo.cast<double>();
    const Vec3d cells = (hi.cast<double>() - origin) / voxel;
    if (!(cells.maxCoeff() < static_cast<double>(std::numeric_limits<std::int32_t>::max() - 1)))
        throw InvalidInput("VoxelParams.voxel = " + readable_number(voxel) +
                           " is too small for the cloud's extent (more than 2^31 voxels a side)");

    CellIndex index;
    index.reserve(n / 4 + 16);
    std::vector<std::uint32_t> voxel_of(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        const Vec3d c = (at(cloud, i) - origin) / voxel;
        voxel_of[i] =
            index.insert({static_cast<std::int64_t>(c.x()), static_cast<std::int64_t>(c.y()),
                          static_cast<std::int64_t>(c.z())}); // c >= 0: truncation is floor
        step(i);
    }

    const std::size_t voxels = index.size();
    index = {};
    std::vector<Vec3d> centroid(voxels, Vec3d::Zero());
    std::vector<std::uint32_t> count(voxels, 0);
    for (std::size_t i = 0; i < n; ++i)
    {
        centroid[voxel_of[i]] += at(cloud, i);
        ++count[voxel_of[i]];
        step(i);
    }
    for (std::size_t v = 0; v < voxels; ++v)
        centroid[v] /= static_cast<double>(count[v]);
    std::vector<std::uint32_t> best(voxels, 0); // every voxel holds a point: all are set
    std::vector<double> best_d2(voxels, std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < n; ++i)
    {
        const std::uint32_t v = voxel_of[i];
        const double d2 = (at(cloud, i) - centroid[v]).squaredNorm();
        if (d2 < best_d2[v]) // strict: the lowest index wins a tie
        {
            best_d2[v] = d2;
            best[v] = static_cast<std::uint32_t>(i);
        }
        step(i);
    }
    Keep keep(n, 0);
    for (std::size_t v = 0; v < voxels; ++v)
        keep[best[v]] = 1;
    counter.finish();
    return keep;
}

} // namespace colorsurf::scan
