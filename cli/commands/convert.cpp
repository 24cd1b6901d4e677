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
        CLI::Option* encoding_option = nullptr;
    };
    auto o = std::make_shared<Options>();
    cmd->add_option("IN", o->in, "Input file")->required();
    cmd->add_option("OUT", o->out, "Output file")->required();
    o->encoding_option =
        cmd->add_option("--encoding", o->encoding,
                        "PLY, PCD and STL encoding: binary, ascii, big-endian (PLY only)")
            ->check(CLI::IsMember({"binary", "ascii", "big-endian"}));
    add_common_flags(*cmd, ctx, true);
    cmd->callback(
        [&ctx, o]
        {
            const std::string &in = o->in, &out = o->out, &encoding = o->encoding;
            // An unsupported output type or encoding fails before the input is read.
            const io::FormatInfo& format = io::format_info(io::format_of(out));
            if (encoding == "big-endian" &&
                format.encodings != io::FormatInfo::Encodings::AsciiOrEndians)
                throw CLI::ValidationError("--encoding", "big-endian is for PLY only, not " +
                                                             std::string(format.name));
            const io::Geometry g = read_input(in, ctx);
            require_points(g, in);
            // Only an --encoding given is asked of the writer (a format with one encoding
            // warns that it ignores it).
            const bool given = o->encoding_option->count() > 0;
            const io::WriteOptions options{.encoding = !given                ? io::Encoding::Default
                                                       : encoding == "ascii" ? io::Encoding::Ascii
                                                       : encoding == "big-endian"
                                                           ? io::Encoding::BinaryBigEndian
                                                           : io::Encoding::BinaryLittleEndian};
            auto [written, ms] = pipeline::timed(
                [&] { return write_output(g.points, g.faces, out, in, ctx, options); });
            // What OUT holds: a format that writes a mesh as its faces (STL) loses the vertices
            // no face uses, with a warning.
            const std::size_t faces_out = written.faces;
            nlohmann::json j =
                counts(g.points.size(), written.points, g.faces.size(), faces_out, ms);
            j["params"] = {{"encoding", encoding}};
            j["lines"] = g.points.line_count();
            finish(ctx, j,
                   fmt::format("{} -> {}: {}, {}, {} ({:.0f} ms)\n", in, out,
                               counted(written.points, "point"),
                               counted(g.points.line_count(), "line"), counted(faces_out, "face"),
                               ms));
        });
}

} // namespace colorsurf::cli
