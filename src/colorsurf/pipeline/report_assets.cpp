// SPDX-License-Identifier: MIT
// The files are taken in by the assembler (.incbin): no generated source, no string literal
// beyond what compilers must support, and a rebuild when a file changes (OBJECT_DEPENDS).
#include "colorsurf/pipeline/report_assets.h"

// ELF sections and symbol directives: elsewhere the library is built without the 3D view.
#if defined(COLORSURF_THREE_JS) && defined(__ELF__)
#define COLORSURF_HAVE_ASSETS 1
#define COLORSURF_ASSET(name, path)                                                                \
    asm(".pushsection .rodata\n"                                                                   \
        ".globl colorsurf_asset_" #name "\n"                                                       \
        ".hidden colorsurf_asset_" #name "\n"                                                      \
        "colorsurf_asset_" #name ":\n"                                                             \
        ".incbin \"" path "\"\n"                                                                   \
        ".globl colorsurf_asset_" #name "_end\n"                                                   \
        ".hidden colorsurf_asset_" #name "_end\n"                                                  \
        "colorsurf_asset_" #name "_end:\n"                                                         \
        ".byte 0\n"                                                                                \
        ".popsection\n");                                                                          \
    extern "C" __attribute__((visibility("hidden"))) const char colorsurf_asset_##name[];          \
    extern "C" __attribute__((visibility("hidden"))) const char colorsurf_asset_##name##_end[];

COLORSURF_ASSET(three, COLORSURF_THREE_JS)
COLORSURF_ASSET(orbit, COLORSURF_ORBIT_CONTROLS_JS)
#endif

namespace colorsurf::pipeline
{

std::string_view three_js()
{
#ifdef COLORSURF_HAVE_ASSETS
    return {colorsurf_asset_three,
            static_cast<std::size_t>(colorsurf_asset_three_end - colorsurf_asset_three)};
#else
    return {};
#endif
}

std::string_view orbit_controls_js()
{
#ifdef COLORSURF_HAVE_ASSETS
    return {colorsurf_asset_orbit,
            static_cast<std::size_t>(colorsurf_asset_orbit_end - colorsurf_asset_orbit)};
#else
    return {};
#endif
}

} // namespace colorsurf::pipeline
