// SPDX-License-Identifier: MIT
// colorsurf: the command-line front. Exit codes (DESIGN.md): 0 done, 1 usage error,
// 2 bad input, 3 internal error.
#include "colorsurf/core/error.h"
#include "common.h"

#include <iostream>
#include <memory>
#include <tbb/global_control.h>
#include <thread>

int main(int argc, char** argv)
{
    using namespace colorsurf;
    CLI::App app{"colorsurf: color 3D laser scans to clean, light, color-faithful meshes"};
    app.set_version_flag("--version", "colorsurf " COLORSURF_VERSION);
    app.require_subcommand(1);
    cli::Context ctx;
    cli::add_info(app, ctx);
    cli::add_convert(app, ctx);
    cli::add_synth(app, ctx);
    cli::add_process(app, ctx);
    cli::add_despike(app, ctx);
    cli::add_smooth(app, ctx);
    cli::add_outliers(app, ctx);
    cli::add_delete(app, ctx);
    cli::add_simplify(app, ctx);
    cli::add_mesh(app, ctx);

    std::unique_ptr<tbb::global_control> threads;
    app.parse_complete_callback(
        [&]
        {
            if (ctx.threads > 0)
                threads = std::make_unique<tbb::global_control>(
                    tbb::global_control::max_allowed_parallelism,
                    static_cast<std::size_t>(ctx.threads));
        });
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
    catch (const std::exception& e)
    {
        std::cerr << "colorsurf: internal error: " << e.what() << "\n";
        return 3;
    }
}
