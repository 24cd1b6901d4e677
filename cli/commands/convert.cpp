// SPDX-License-Identifier: MIT
// colorsurf convert IN OUT: change format, keeping lines, colors and faces where OUT can hold them.
#include "../common.h"
#include "colorsurf/pipeline/pipeline.h"

#include <fmt/format.h>
#include <memory>

namespace colorsurf::cli
{

void add_convert(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand("convert", "Convert between formats (chosen by extension)");
    struct Options
    {
        std::string in, out, encoding = "binary";
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input file")->required();
    cmd->add_option("OUT", o->out, "Output file")->required();
    cmd->add_option("--encoding", o->encoding, "PLY/PCD encoding: binary, ascii, big-endian")
        ->check(CLI::IsMember({"binary", "ascii", "big-endian"}));
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            const std::string &in = o->in, &out = o->out, &encoding = o->encoding;
            io::format_of(out); // an unsupported output type fails before the input is read
            const io::Geometry g = read_input(in, ctx);
            require_points(g, in);
            const io::WriteOptions options{.encoding = encoding == "ascii" ? io::Encoding::Ascii
                                                       : encoding == "big-endian"
                                                           ? io::Encoding::BinaryBigEndian
                                                           : io::Encoding::Default};
            auto [ok, ms] = pipeline::timed(
                [&]
                {
                    write_output(g.points, g.faces, out, in, ctx, options);
                    return true;
                });
            const std::size_t faces_out = io::has_faces(io::format_of(out)) ? g.faces.size() : 0;
            nlohmann::json j =
                counts(g.points.size(), g.points.size(), g.faces.size(), faces_out, ms);
            j["params"] = {{"encoding", encoding}};
            j["lines"] = g.points.line_count();
            finish(ctx, j,
                   fmt::format("{} -> {}: {} points, {} lines, {} faces ({:.0f} ms)\n", in, out,
                               g.points.size(), g.points.line_count(), faces_out, ms));
        });
}

} // namespace colorsurf::cli
