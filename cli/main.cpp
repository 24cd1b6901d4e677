// SPDX-License-Identifier: MIT
// colorsurf: the command-line front. Exit codes (DESIGN.md): 0 done, 1 usage error,
// 2 bad input (and out of memory), 3 internal error.
#include "colorsurf/core/error.h"
#include "colorsurf/core/memory.h"
#include "colorsurf/io/file.h"
#include "common.h"

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <new>
#include <string>
#include <tbb/global_control.h>
#include <thread>
#include <unistd.h>

int main(int argc, char** argv)
{
    colorsurf::io::use_huge_pages(argv);
    using namespace colorsurf;
    // The tool owns its process: Ctrl-C removes partial outputs, a shrinking input is an error.
    io::install_signal_handlers();
    CLI::App app{"colorsurf: color 3D laser scans to clean, light, color-faithful meshes"};
    app.set_version_flag("--version", "colorsurf " COLORSURF_VERSION);
    app.require_subcommand(1);
    cli::Context ctx;
    cli::add_info(app, ctx);
    cli::add_convert(app, ctx);
    cli::add_synth(app, ctx);
    cli::add_process(app, ctx);
    cli::add_outliers(app, ctx);
    cli::add_delete(app, ctx);
    cli::add_simplify(app, ctx);
    cli::add_mesh(app, ctx);
    cli::add_merge(app, ctx);
    cli::add_transform(app, ctx);
    cli::add_camera(app, ctx);
    cli::add_compare(app, ctx);
    cli::add_register(app, ctx);
    cli::add_decimate(app, ctx);
    cli::add_fit(app, ctx);
    cli::add_steps(app, ctx);
#ifdef COLORSURF_WITH_RENDER
    cli::add_render(app, ctx);
#endif
    // Every other registered step is a command as it is (despike, smooth, flip-normals, ...).
    for (const auto& step : pipeline::steps())
        if (app.get_subcommands([&](CLI::App* c)
                                { return c->get_name() == cli::command_name(step); })
                .empty())
            cli::add_step_command(app, ctx, step);
    cli::check_option_values(app);

    std::unique_ptr<tbb::global_control> threads;
    app.parse_complete_callback(
        [&]
        {
            // Every output of every command is checked against every file it read.
            io::protect_inputs(!ctx.in_place);
            if (ctx.threads > 0)
                threads = std::make_unique<tbb::global_control>(
                    tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(ctx.threads));
        });
    // CLI11 would say "A subcommand is required" for a misspelt one: name it and the commands.
    if (argc > 1 && argv[1][0] != '-' &&
        app.get_subcommands([&](CLI::App* c) { return c->get_name() == argv[1]; }).empty())
    {
        std::string names;
        for (const CLI::App* c : app.get_subcommands({}))
            names += (names.empty() ? "" : ", ") + c->get_name();
        std::cerr << "colorsurf: error: unknown command '" << argv[1] << "' (commands: " << names
                  << "; colorsurf --help says what each does)\n";
        return 1;
    }
    try
    {
        app.parse(argc, argv);
        return 0;
    }
    catch (const CLI::ParseError& e)
    {
        return app.exit(e) == 0 ? 0 : 1;
    }
    catch (const Cancelled&)
    {
        std::cerr << "colorsurf: cancelled\n";
        return 3;
    }
    catch (const InvalidParameter& e)
    {
        // A value out of its limits is a bad command line, even when only the data shows it.
        std::cerr << "colorsurf: error: " << e.what() << "\n";
        return 1;
    }
    catch (const Error& e)
    {
        std::cerr << "colorsurf: error: " << e.what() << "\n";
        return 2;
    }
    catch (const std::filesystem::filesystem_error& e)
    {
        std::cerr << "colorsurf: error: " << e.what() << "\n";
        return 2;
    }
    catch (const std::bad_alloc&)
    {
        // What the input and parameters ask for does not fit in what this machine (or the
        // process's limit) gives now: bad input for this machine, not a bug. Values that could
        // never fit are refused before the work, naming their flag (TooLarge, exit 1).
        const MemoryLimit limit = memory_limit();
        std::cerr << "colorsurf: error: out of memory (this input with these parameters needs "
                  << (limit.process_limit ? "more than this process's limit of " +
                                                readable_bytes(double(limit.bytes)) + ", ulimit -v"
                                          : "more than this machine has free, of its " +
                                                readable_bytes(double(limit.bytes)))
                  << ")\n";
        return 2;
    }
    catch (const std::exception& e)
    {
        std::cerr << "colorsurf: internal error: " << e.what() << "\n";
        return 3;
    }
}
