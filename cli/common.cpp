// SPDX-License-Identifier: MIT
#include "common.h"

#include "colorsurf/core/error.h"
#include "colorsurf/core/line_breaks.h"
#include "colorsurf/io/file.h"
#include "colorsurf/pipeline/delete.h"

#include <cctype>
#include <cstdio>
#include <fmt/format.h>
#include <iostream>
#include <sstream>
#include <unistd.h>

namespace colorsurf::cli
{

void add_common_flags(CLI::App& command, Context& ctx, bool writes)
{
    command.add_flag("--json", ctx.json, "Print one JSON object with the results to stdout");
    command.add_flag("-q,--quiet", ctx.quiet, "Print nothing but errors");
    command.add_option("--threads", ctx.threads, "Worker threads (0 = all cores)")
        ->check(CLI::Range(0, kMaxThreads));
    command.add_flag("--lenient", ctx.lenient,
                     "Skip malformed records (counted and reported) instead of failing");
    command.add_flag("--apply-viewpoint", ctx.apply_viewpoint,
                     "Move PCD points by the file's VIEWPOINT sensor pose (default: as stored)");
    command
        .add_option("--max-expansion", ctx.max_expansion,
                    "Compressed or instanced data may decode to this many times the file's size "
                    "(or 256 MiB, whichever is more)")
        ->check(limits_check(
            {.key = "max_expansion", .min = 0.0, .min_open = true})) // "> 0", not DBL_MAX in full
        ->capture_default_str();
    if (writes)
        command.add_flag("--in-place", ctx.in_place, "Allow the output to overwrite the input");
}

ProgressBar::ProgressBar(const Context& ctx)
    : enabled_(!ctx.quiet && !ctx.json && ::isatty(STDERR_FILENO))
    , start_(std::chrono::steady_clock::now())
    , last_(start_)
    , progress_([this](std::string_view stage, std::size_t done, std::size_t total)
                { draw(stage, done, total); })
{
}

ProgressBar::~ProgressBar()
{
    if (drawn_)
        std::fputs("\r\033[K", stderr);
}

void ProgressBar::draw(std::string_view stage, std::size_t done, std::size_t total)
{
    if (!enabled_ || total == 0)
        return;
    const auto now = std::chrono::steady_clock::now();
    if (now - start_ < std::chrono::seconds(1) || now - last_ < std::chrono::milliseconds(100))
        return;
    last_ = now;
    drawn_ = true;
    const double f = std::min(1.0, double(done) / double(total));
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(f * kWidth);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\r%-12.*s [%s] %3d%%", static_cast<int>(stage.size()), stage.data(),
                 bar.c_str(), static_cast<int>(f * 100));
    std::fflush(stderr);
}

std::filesystem::path level_path(const std::filesystem::path& out, std::size_t k)
{
    std::filesystem::path p = out;
    p.replace_filename(out.stem().string() + "_lod" + std::to_string(k) + out.extension().string());
    return p;
}

void write_gltf_levels(std::span<const io::GltfMesh> levels, const std::filesystem::path& path,
                       const std::filesystem::path& input, Context& ctx)
{
    if (!ctx.in_place)
        io::check_not_same_file(input, path);
    const ProgressBar bar(ctx);
    io::WriteOptions options;
    options.progress = bar.get();
    io::AtomicWriter writer(path);
    if (io::format_of(path) == io::Format::Glb)
        io::write_glb(levels, writer, options);
    else
        io::write_gltf(levels, writer, options);
    writer.commit();
}

io::Geometry read_input(const std::filesystem::path& path, Context& ctx)
{
    ProgressBar bar(ctx);
    return io::read(path,
                    {.lenient = ctx.lenient,
                     .progress = bar.get(),
                     .apply_viewpoint = ctx.apply_viewpoint,
                     .max_expansion = ctx.max_expansion},
                    &ctx.diagnostics);
}

void require_points(const io::Geometry& geometry, const std::filesystem::path& path)
{
    if (geometry.points.empty())
        throw InvalidInput(path.string() + ": holds no points");
}

io::WriteSummary write_output(const ScanCloud& points, std::span<const Face> faces,
                              const std::filesystem::path& path, const std::filesystem::path& input,
                              Context& ctx, const io::WriteOptions& options)
{
    return write_output(io::GeometryView(points, faces), path, input, ctx, options);
}

io::WriteSummary write_output(const io::GeometryView& geometry, const std::filesystem::path& path,
                              const std::filesystem::path& input, Context& ctx,
                              const io::WriteOptions& options)
{
    if (!ctx.in_place && !input.empty())
        io::check_not_same_file(input, path);
    ProgressBar bar(ctx);
    io::WriteOptions o = options;
    o.progress = bar.get();
    return io::write(geometry, path, o, &ctx.diagnostics);
}

void check_option_values(CLI::App& app)
{
    static const CLI::Validator values(
        [](std::string& value) -> std::string
        {
            if (value.empty())
                return "an empty value";
            // Only whole tokens that read as a number: "nan.ply" is a file name.
            std::string word;
            for (const char c : value)
                word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            if (!word.empty() && (word[0] == '+' || word[0] == '-'))
                word.erase(0, 1);
            if (word == "nan" || word == "inf" || word == "infinity" || word.starts_with("nan("))
                return "'" + value + "' is not a finite number";
            return "";
        },
        "");
    for (CLI::Option* option : app.get_options())
        if (option->nonpositional() && option->get_type_size() > 0)
            option->check(values);
    for (CLI::App* sub : app.get_subcommands({}))
        check_option_values(*sub);
}

std::string json_text(const nlohmann::json& j, int indent)
{
    return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

void finish(const Context& ctx, const nlohmann::json& result, const std::string& human)
{
    if (!ctx.quiet)
    {
        for (const auto& w : ctx.diagnostics.warnings)
            std::cerr << "colorsurf: warning: " << w << "\n";
        if (ctx.diagnostics.warning_count > ctx.diagnostics.warnings.size())
            std::cerr << "colorsurf: warning: ... and "
                      << ctx.diagnostics.warning_count - ctx.diagnostics.warnings.size()
                      << " more\n";
    }
    if (ctx.json)
    {
        nlohmann::json j = result;
        j["warnings"] = ctx.diagnostics.warning_count;
        j["skipped"] = ctx.diagnostics.skipped;
        std::cout << json_text(j) << "\n";
    }
    else if (!ctx.quiet)
        std::cout << human;
}

void run_scan_step(Context& ctx, const std::string& name, const std::string& in,
                   const std::string& out, const std::function<StepOutput(const ScanCloud&)>& step,
                   const std::string& removed)
{
    io::format_of(out); // an unsupported output type fails before the work
    if (!ctx.in_place)
        io::check_not_same_file(in, out);
    if (!removed.empty())
        check_removed_path(in, out, removed, ctx);
    io::Geometry g = read_input(in, ctx);
    require_points(g, in);
    if (!g.faces.empty())
        ctx.diagnostics.warn(in + ": " + std::to_string(g.faces.size()) + " faces dropped (" +
                             name + " works on scan points)");
    // Found before anything is removed and written with the result, so a later step (the mesh)
    // tells what this one removed from a real gap.
    ensure_line_breaks(g.points);
    StepOutput result = step(g.points);
    nlohmann::json removed_file;
    if (removed.empty())
        write_output(result.cloud, {}, out, in, ctx);
    else
    {
        if (!result.kept)
            throw InvalidInput("internal error: " + name + " did not say which points it kept");
        const ScanCloud gone = pipeline::removed_points(g.points, *result.kept);
        io::CommitGroup outputs; // OUT and the removed points together, or neither
        write_output(result.cloud, {}, out, in, ctx);
        write_output(gone, {}, removed, in, ctx);
        outputs.commit();
        removed_file = {{"path", removed}, {"points", gone.size()}, {"lines", gone.line_count()}};
    }
    nlohmann::json j = counts(g.points.size(), result.cloud.size(), g.faces.size(), 0, result.ms);
    if (!removed_file.is_null())
        j["removed_file"] = removed_file;
    j["params"] = result.params;
    j["input_lines"] = g.points.line_count();
    j["output_lines"] = result.cloud.line_count();
    j.update(result.extra);
    std::string text = fmt::format(
        "{}: {} -> {} points ({} removed), {} -> {} lines ({:.1f} ms) -> {}\n", name,
        g.points.size(), result.cloud.size(),
        g.points.size() >= result.cloud.size() ? g.points.size() - result.cloud.size() : 0,
        g.points.line_count(), result.cloud.line_count(), result.ms, out);
    if (!removed_file.is_null())
        text += fmt::format("  {} removed points in {} lines -> {}\n",
                            removed_file["points"].get<std::size_t>(),
                            removed_file["lines"].get<std::size_t>(), removed);
    finish(ctx, j, text);
}

CLI::ValidationError usage_error(const TooLarge& error)
{
    return CLI::ValidationError(error.what());
}

std::pair<int, int> parse_size(const std::string& text, const std::string& flag)
{
    int width = 0, height = 0;
    char x = 0;
    std::istringstream size(text);
    if (!(size >> width >> x >> height) || x != 'x' || !size.eof() || width < 1 || height < 1 ||
        width > 65536 || height > 65536)
        throw CLI::ValidationError(flag,
                                   "expected WxH in 1..65536, e.g. 1024x768, got '" + text + "'");
    return {width, height};
}

nlohmann::json counts(std::size_t input_points, std::size_t output_points, std::size_t input_faces,
                      std::size_t output_faces, double ms)
{
    return {{"input_points", input_points},
            {"output_points", output_points},
            {"input_faces", input_faces},
            {"output_faces", output_faces},
            {"ms", ms}};
}

} // namespace colorsurf::cli
