// SPDX-License-Identifier: MIT
// What every colorsurf command shares: global flags, reading/writing with the CLI's guarantees,
// the progress bar, and printing results.
#pragma once

#include "colorsurf/core/diagnostics.h"
#include "colorsurf/core/error.h"
#include "colorsurf/core/progress.h"
#include "colorsurf/io/gltf.h"
#include "colorsurf/io/io.h"
#include "colorsurf/pipeline/pipeline.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <deque>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace colorsurf::cli
{

/// Flags every command takes.
struct Context
{
    bool json = false;
    bool quiet = false;
    bool lenient = false;
    bool apply_viewpoint = false; ///< PCD: move points by the file's VIEWPOINT
    double max_expansion = io::ReadOptions{}.max_expansion;
    bool in_place = false;
    int threads = 0; ///< 0 = all cores; at most kMaxThreads
    Diagnostics diagnostics;
};

/// More worker threads than any machine has cores only costs memory (each TBB worker a stack).
inline constexpr int kMaxThreads = 1024;

/// Adds --json, -q, --threads, --lenient, --apply-viewpoint (and --in-place when `writes`) to a
/// command.
void add_common_flags(CLI::App& command, Context& ctx, bool writes);

/// A progress bar on stderr, drawn only on a terminal, only when not quiet, and only once the
/// work has taken more than a second.
class ProgressBar
{
public:
    explicit ProgressBar(const Context& ctx);
    ~ProgressBar();
    const Progress* get() const { return &progress_; }

private:
    void draw(std::string_view stage, std::size_t done, std::size_t total);

    bool enabled_ = false;
    bool drawn_ = false;
    std::chrono::steady_clock::time_point start_, last_;
    Progress progress_;
};

/// Reads a file with the context's options (lenient, apply_viewpoint, progress).
io::Geometry read_input(const std::filesystem::path& path, Context& ctx);
/// Refuses a point-free input with an InvalidInput naming the file (commands that transform
/// points have nothing to do on it).
void require_points(const io::Geometry& geometry, const std::filesystem::path& path);
/// Writes atomically; refuses to overwrite `input` unless --in-place. Returns what the file
/// holds (io::write).
io::WriteSummary write_output(const ScanCloud& points, std::span<const Face> faces,
                              const std::filesystem::path& path, const std::filesystem::path& input,
                              Context& ctx, const io::WriteOptions& options = {});
/// A level of detail's file beside OUT: NAME_lodK.EXT.
std::filesystem::path level_path(const std::filesystem::path& out, std::size_t k);
/// Levels of detail as the nodes of one glTF/GLB file (MSFT_lod: the first node the finest,
/// listing the others), written atomically; refuses to overwrite `input` unless --in-place.
void write_gltf_levels(std::span<const io::GltfMesh> levels, const std::filesystem::path& path,
                       const std::filesystem::path& input, Context& ctx);
/// The same for any geometry (B-spline curves and surfaces too).
io::WriteSummary write_output(const io::GeometryView& geometry, const std::filesystem::path& path,
                              const std::filesystem::path& input, Context& ctx,
                              const io::WriteOptions& options = {});

/// Prints the command's result: JSON on stdout with --json, else `human` unless quiet.
/// Warnings collected in ctx.diagnostics go to stderr unless quiet.
void finish(const Context& ctx, const nlohmann::json& result, const std::string& human);

/// Adds to every option of `app` and its subcommands that takes a value (not the positional
/// files) the checks no flag may skip: a value is not empty ("--lines ''" is no line 0) and no
/// number is NaN or infinite ("--viewpoint nan,0,0"), each element of a list on its own.
void check_option_values(CLI::App& app);

/// JSON as text for stdout and report files. A string that is not valid UTF-8 (a file name in
/// another encoding) has its bad bytes replaced by U+FFFD instead of failing the command.
std::string json_text(const nlohmann::json& j, int indent = 2);

/// A picture or viewport size "WxH" (1..65536 each), or a usage error naming `flag`.
std::pair<int, int> parse_size(const std::string& text, const std::string& flag);

/// Standard JSON fields of a transforming command (DESIGN.md, CLI contract).
nlohmann::json counts(std::size_t input_points, std::size_t output_points, std::size_t input_faces,
                      std::size_t output_faces, double ms);

/// The shape of every scan-line command: read IN, run `step` on the cloud (it returns the
/// cloud to write plus JSON describing what it did and the parameters it used, and its time),
/// write OUT, print the counts. Faces of a mesh input are dropped with a warning, since the
/// points they index change.
struct StepOutput
{
    ScanCloud cloud;
    nlohmann::json params = nlohmann::json::object();
    nlohmann::json extra = nlohmann::json::object();
    double ms = 0;
    std::optional<Keep> kept; ///< which input points stayed, for `removed`
};
/// Refuses a --removed file that cannot be written (its type), is IN (unless --in-place) or is
/// OUT, before any work.
void check_removed_path(const std::string& in, const std::string& out, const std::string& removed,
                        const Context& ctx);
/// `removed`, when not empty, receives the points the step deleted (StepOutput::kept), written
/// with OUT in one io::CommitGroup.
void run_scan_step(Context& ctx, const std::string& name, const std::string& in,
                   const std::string& out, const std::function<StepOutput(const ScanCloud&)>& step,
                   const std::string& removed = {});

/// A flag's value that the input makes too large (TooLarge, named as the flag) as the usage
/// error it is: "--steps: 8 would make ...", exit 1.
CLI::ValidationError usage_error(const TooLarge& error);

/// The CLI flag of a parameter: ParamInfo::flag, or "--" + its key with '-' for '_'.
std::string flag_of(const ParamInfo& info);

/// The check of a flag's value against the limits of its field ("must be in [3, 1001], not
/// 2000"): a number the limits allow (param_info<P>(key) gives them for a flag bound by hand).
CLI::Validator limits_check(const ParamInfo& info);

/// Refuses, as a usage error naming its flag, a value of `params` outside its field's limits
/// when its flag (flag_of) was given: for flags bound to a parameter struct by hand.
template <class P>
void check_given_flags(const CLI::App& cmd, P& params)
{
    for (const ParamField& f : param_fields(params))
    {
        const std::string flag = flag_of(f.info);
        if (cmd.count(flag) == 0)
            continue;
        double value = 0.0;
        if (const auto* number = std::get_if<double*>(&f.ref))
            value = **number;
        else if (const auto* count = std::get_if<std::uint32_t*>(&f.ref))
            value = double(**count);
        else
            continue;
        if (!within_limits(f.info, value))
            throw CLI::ValidationError(flag, "must be " + describe_limits(f.info) + ", not " +
                                                 readable_number(value));
    }
}

/// One flag per field (flag_of, help and limits from ParamInfo), bound to the fields; `choices`
/// holds the words typed for enum fields (it must outlive the command).
void add_param_flags(CLI::App& cmd, std::vector<ParamField>& fields,
                     std::deque<std::string>& choices);

/// The command of a registered step: its key with '-' for '_' ("flip-normals").
std::string command_name(const pipeline::Step& step);

/// What a step's command adds to the generic one (cli/step_command.cpp).
struct StepCommandHooks
{
    std::function<void(CLI::App&)> flags;              ///< more flags
    std::function<void(pipeline::StepParams&)> adjust; ///< applies them before the run
    std::function<void(const pipeline::StepReport&, const pipeline::JobState&, nlohmann::json&,
                       std::string&)>
        report; ///< adds to the JSON and the text printed
    /// Writes the output instead of the plain write of OUT: the state after the step, its
    /// parameters, the state before it (empty unless keep_input() said so: a copy), IN, OUT,
    /// and the JSON and text so far.
    std::function<void(pipeline::JobState&, const pipeline::StepParams&, const pipeline::JobState&,
                       const std::string&, const std::string&, nlohmann::json&, std::string&)>
        write;
    std::function<bool()> keep_input; ///< write needs the state before the step
};

/// Adds the registered `step` as a command named by its key ('-' for '_'): IN OUT, one flag
/// per parameter field (flag_of, help and limits from ParamInfo), the common flags; it reads
/// IN, runs the step through pipeline::run_step and writes OUT.
CLI::App* add_step_command(CLI::App& app, Context& ctx, const pipeline::Step& step,
                           StepCommandHooks hooks = {});

// One registration function per command (cli/commands/<name>.cpp).
void add_info(CLI::App& app, Context& ctx);
void add_convert(CLI::App& app, Context& ctx);
void add_synth(CLI::App& app, Context& ctx);
void add_process(CLI::App& app, Context& ctx);
void add_outliers(CLI::App& app, Context& ctx);
void add_delete(CLI::App& app, Context& ctx);
void add_simplify(CLI::App& app, Context& ctx);
void add_mesh(CLI::App& app, Context& ctx);
void add_merge(CLI::App& app, Context& ctx);
void add_transform(CLI::App& app, Context& ctx);
void add_camera(CLI::App& app, Context& ctx);
void add_compare(CLI::App& app, Context& ctx);
void add_register(CLI::App& app, Context& ctx);
void add_decimate(CLI::App& app, Context& ctx);
void add_fit(CLI::App& app, Context& ctx);
void add_steps(CLI::App& app, Context& ctx);
void add_render(CLI::App& app, Context& ctx); // when built with render/

} // namespace colorsurf::cli
