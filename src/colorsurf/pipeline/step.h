// SPDX-License-Identifier: MIT
// Steps registered once (DESIGN.md, "Steps"): a step's name, its parameters (their fields, so
// JSON, CLI flags and range checks come from one list) and its run over the job's state. The
// registration is at the same time a pipeline-file step, a CLI command and a report entry.
#pragma once

#include "colorsurf/core/bspline.h"
#include "colorsurf/core/params.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/core/scan_cloud.h"
#include "colorsurf/core/tri_mesh.h"

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

namespace colorsurf::pipeline
{

/// What the fit step made: B-spline curves and surfaces, and the same evaluated (curves at
/// their points' parameters, surfaces on their grid as triangles, with the scan's colors) for
/// the formats that hold no B-splines.
struct Fitted
{
    std::vector<BSplineCurve> curves;
    std::vector<BSplineSurface> surfaces;
    TriMesh sampled;
};

/// What a job has made so far: one geometry. The points with every channel (colors, normals,
/// scan lines, sample indices, line breaks, vertex flags), and once a mesh step ran the faces
/// over them: the points are the mesh's vertices, so there is nothing to keep in step. A step
/// that changes the points (not a mesh step) drops the faces (run_step).
struct JobState
{
    ScanCloud cloud;
    std::optional<std::vector<Face>> faces;
    std::optional<Fitted> fitted;

    bool has_mesh() const { return faces.has_value(); }
    std::size_t face_count() const { return faces ? faces->size() : 0; }
    /// The faces, empty without a mesh.
    std::span<const Face> face_span() const
    {
        return faces ? std::span<const Face>(*faces) : std::span<const Face>();
    }
};

/// The job's mesh for a mesh algorithm, moved (not copied) out of the state: the vertex
/// channels a TriMesh holds and the faces. Until return_mesh() the state keeps only what a
/// mesh does not hold (scan lines, sample indices, line breaks), and run_step refuses a step
/// that does not give the mesh back.
/// \throws InvalidInput if the state has no mesh.
[[nodiscard]] TriMesh lend_mesh(JobState& state);

/// The vertex each mesh vertex was before a step, for return_mesh(): kNewVertex for a vertex the
/// step made.
inline constexpr std::uint32_t kNewVertex = 0xFFFFFFFFu;

/// Gives back what lend_mesh() lent, as the mesh algorithm left it. `birth` is the state's
/// point each vertex was (decimation's kept vertices), empty when the vertices are the same
/// points as lent (moved, recolored, flipped). Kept points, in their order, keep their scan
/// lines, sample indices and line breaks (a removed point's break moves to the next kept point
/// of its line); when a vertex is new or the order changed, the points become one line
/// without scan channels, as vertices on no scan line. The scan mode and origin stay.
void return_mesh(JobState& state, TriMesh&& mesh, std::span<const std::uint32_t> birth = {});

/// The parameters of one step without their type: owned, copied deeply, and seen field by field.
class StepParams
{
public:
    StepParams() = default;
    template <class P>
    explicit StepParams(P value)
        : holder_(std::make_unique<Holder<P>>(std::move(value)))
    {
    }
    StepParams(const StepParams& other)
        : holder_(other.holder_ ? other.holder_->clone() : nullptr)
    {
    }
    StepParams(StepParams&&) noexcept = default;
    StepParams& operator=(const StepParams& other)
    {
        if (this != &other)
            holder_ = other.holder_ ? other.holder_->clone() : nullptr;
        return *this;
    }
    StepParams& operator=(StepParams&&) noexcept = default;

    /// The parameters as their struct; P must be the type the step registered.
    template <class P>
    P& as()
    {
        return checked<P>()->value;
    }
    template <class P>
    const P& as() const
    {
        return const_cast<StepParams*>(this)->checked<P>()->value;
    }
    /// Views into this object's fields (invalidated when it is destroyed or assigned).
    std::vector<ParamField> fields()
    {
        return holder_ ? holder_->fields() : std::vector<ParamField>{};
    }

private:
    struct Base
    {
        virtual ~Base() = default;
        virtual std::unique_ptr<Base> clone() const = 0;
        virtual std::vector<ParamField> fields() = 0;
        virtual const std::type_info& type() const = 0;
    };
    template <class P>
    struct Holder final : Base
    {
        explicit Holder(P v)
            : value(std::move(v))
        {
        }
        std::unique_ptr<Base> clone() const override { return std::make_unique<Holder>(value); }
        std::vector<ParamField> fields() override { return param_fields(value); }
        const std::type_info& type() const override { return typeid(P); }
        P value;
    };
    template <class P>
    Holder<P>* checked()
    {
        if (!holder_ || holder_->type() != typeid(P))
            throw InvalidInput("StepParams::as: not the step's parameter type");
        return static_cast<Holder<P>*>(holder_.get());
    }

    std::unique_ptr<Base> holder_;
};

/// The fields as a JSON object: one key per field that applies (ParamInfo::applies), enums as
/// their words.
nlohmann::json params_to_json(StepParams params);

/// What a step has to say about one run, besides the counts the registry measures.
struct StepOutcome
{
    std::string name; ///< the report's name for this run when not the step's title
                      ///< ("simplify grid")
    nlohmann::json params = nlohmann::json::object(); ///< the parameters resolved (defaults made
                                                      ///< concrete), as the report prints them
    nlohmann::json extra = nlohmann::json::object();  ///< step-specific counts and quality
    std::vector<std::string> warnings;
    /// A step that deletes points (Step::deletes): 1 for each input point it kept, in order, so
    /// the output's points are select_points(input, *kept) and a front can write the others
    /// (removed_points, pipeline/delete.h). run_step checks it against the counts.
    std::optional<Keep> kept;
};

/// A cleaning step (broken lines, despike, outliers) that removes more than this share of the
/// points gets a warning: its parameters are probably wrong for the data.
inline constexpr double kRemovalWarningShare = 0.10;

/// The warning for a cleaning step that removed more than kRemovalWarningShare of its input,
/// naming the parameters to check; empty otherwise.
std::string removal_warning(std::string_view step, std::size_t input_points,
                            std::size_t output_points, std::string_view check);

/// How a front names a parameter in messages: `--max-height` on the CLI, `despike.max_height`
/// in a pipeline file.
using ParamNamer = std::function<std::string(std::string_view step, const ParamInfo&)>;

/// The pipeline file's way: "despike.max_height".
std::string pipeline_name(std::string_view step, const ParamInfo& info);

/// What a step's run gets besides the state and its parameters.
struct StepContext
{
    const Progress* progress = nullptr;
    ParamNamer name = pipeline_name;
};

/// A registered step.
struct Step
{
    std::string_view key;      ///< pipeline-file key and CLI command ("despike")
    std::string_view title;    ///< report name ("despike", "delete broken lines")
    std::string_view summary;  ///< one line: the CLI command's help
    std::string_view details;  ///< how the parameters combine: the CLI command's --help footer
    bool on_by_default = true; ///< runs in the job unless the pipeline file switches it off
    bool needs_lines = true;   ///< works along scan lines (refuses an unorganized cloud)
    bool needs_mesh = false;   ///< works on the job's mesh (refuses a job without one)
    bool makes_mesh = false;   ///< sets JobState::faces; any other step that is not a mesh step
                               ///< changes the points, and the faces are dropped after it
    bool keeps_points = false; ///< adds to the job (JobState::fitted) and leaves the points
                               ///< and the faces as they are
    bool moves_whole = false;  ///< moves the points (and the mesh and fitted surfaces with
                               ///< them) as one body, so the faces stay valid: transform
    bool deletes = false;      ///< only deletes points, and says which it kept (StepOutcome::kept):
                               ///< its command writes the deleted ones with --removed
    std::function<StepParams()> defaults;
    /// The parameters the step takes in a job (`process`) where the pipeline file leaves them,
    /// when they differ from the command's `defaults` (decimate: a lighter default target).
    std::function<StepParams()> job_defaults;
    std::function<StepOutcome(JobState&, const StepParams&, const StepContext&)> run;
    /// When set, whether a run with these parameters works along scan lines, in place of
    /// needs_lines (simplify: every method but voxel).
    std::function<bool(const StepParams&)> lines_needed;
};

/// Whether `step` run with `params` works along scan lines (Step::lines_needed, else
/// Step::needs_lines).
bool needs_lines(const Step& step, const StepParams& params);

/// Every registered step, in the order the job runs them.
const std::vector<Step>& steps();

/// The whole registry as JSON, for fronts that build panels from it (`colorsurf steps --json`):
/// {"steps": [{key, title, summary, details, on_by_default, needs_lines, needs_mesh,
/// makes_mesh, keeps_points, moves_whole, deletes, job_defaults?, fields: [{key, pipeline_key,
/// help, type (number, integer, bool, choice, point, box, quaternion, matrix), default, unit, size?
/// (point 3, box 6, quaternion 4, matrix 16), words? and word_help? (one line each), min?, max?,
/// min_open, max_open, odd, soft_max?, derived_at_zero, target, applies? {key, words}}]}], "units":
/// [...]}. An end a field leaves open (infinite) is left out.
nlohmann::json registry_json();

/// The step registered under `key`, or nullptr.
const Step* find_step(std::string_view key);

} // namespace colorsurf::pipeline
