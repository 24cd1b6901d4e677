// SPDX-License-Identifier: MIT
// The adversarial corpus of issue 11: every way a careless or hostile user broke the tool, as a
// generated input with the exit code and message a trusted tool gives, and a time budget.
//
// The budget: no case may take 10x the time of the same command on a normal input of the same
// number of points (plus 1 s for process start-up and a loaded machine), and none may hang
// (each run is killed after 120 s, which the test reports as exit 124).
#include "run_cli.h"
#include "support/test_util.h"

#include <csignal>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <functional>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace colorsurf
{
namespace adversarial
{

using test::quoted;
using testing::HasSubstr;

struct Case
{
    const char* name;
    /// Writes the inputs into the directory; returns the arguments of the command.
    std::function<std::string(const test::TempDir&)> setup;
    int exit_code;
    const char* message; ///< a part of stderr ("" = anything)
    /// Writes a normal input of the same size and returns the same command on it; empty = the
    /// budget is that of a tiny normal file.
    std::function<std::string(const test::TempDir&)> normal = {};
};

std::string repeat(std::string_view line, std::size_t n)
{
    std::string out;
    out.reserve(line.size() * n);
    for (std::size_t i = 0; i < n; ++i)
        out += line;
    return out;
}

template <class T>
void put(std::string& out, T v)
{
    char bytes[sizeof v];
    std::memcpy(bytes, &v, sizeof v);
    out.append(bytes, sizeof v);
}

// A normal scan of about `points` points, written as `name` (its extension picks the format).
std::string normal_scan(const test::TempDir& dir, std::size_t points, const std::string& name)
{
    const std::size_t lines = std::max<std::size_t>(2, points / 400);
    const auto r = test::run_cli("synth " + quoted(dir / name) + " --lines " +
                                     std::to_string(lines) + " --points-per-line 400 -q",
                                 dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return quoted(dir / name);
}

// A normal scan-line mesh of about `faces` triangles, as an OBJ file.
std::string normal_mesh(const test::TempDir& dir, std::size_t faces)
{
    const std::string scan = normal_scan(dir, faces / 2, "m.asc");
    const auto r = test::run_cli("mesh " + scan + " " + quoted(dir / "m.obj") + " -q", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return quoted(dir / "m.obj");
}

// A case that runs `command SCAN OUT FLAGS` on a small normal scan.
std::function<std::string(const test::TempDir&)> on_scan(std::string command, std::string flags)
{
    return [=](const test::TempDir& d)
    {
        normal_scan(d, 2000, "s.ply");
        return command + " " + quoted(d / "s.ply") + " " + quoted(d / "o.ply") + " " + flags;
    };
}

// A case that runs `command MESH OUT FLAGS` on a small normal scan-line mesh.
std::function<std::string(const test::TempDir&)> on_mesh(std::string command, std::string flags)
{
    return [=](const test::TempDir& d)
    { return command + " " + normal_mesh(d, 4000) + " " + quoted(d / "o.ply") + " " + flags; };
}

// A case that runs `synth OUT FLAGS`.
std::function<std::string(const test::TempDir&)> synth_with(std::string flags)
{
    return [=](const test::TempDir& d) { return "synth " + quoted(d / "x.ply") + " " + flags; };
}

// A case that runs `process` on a small normal scan with the pipeline file `json` (p.json).
std::function<std::string(const test::TempDir&)> pipeline_with(std::string json)
{
    return [=](const test::TempDir& d)
    {
        const std::string scan = normal_scan(d, 2000, "s.ply");
        test::write_file(d / "p.json", json);
        return "process " + scan + " -o " + quoted(d / "out") + " --pipeline " +
               quoted(d / "p.json");
    };
}

std::string one_face_obj(std::size_t copies)
{
    return "v 0 0 0\nv 1 0 0\nv 0 1 0\n" + repeat("f 1 2 3\n", copies);
}

// A binary_compressed PCD whose LZF stream repeats one byte: 3 bytes of stream per 264 bytes of
// output (88x), claiming `points` xyz points.
std::string pcd_bomb(std::uint32_t points)
{
    const std::uint32_t raw = points * 12;
    std::string lzf = {'\0', '\0'}; // one literal zero byte
    std::uint32_t made = 1;
    while (made + 264 <= raw)
    {
        lzf += {static_cast<char>(0xE0), static_cast<char>(0xFF), '\0'}; // 264 bytes back 1
        made += 264;
    }
    while (made < raw)
    {
        lzf += {'\0', '\0'};
        ++made;
    }
    std::string out =
        "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        "WIDTH " +
        std::to_string(points) + "\nHEIGHT 1\nPOINTS " + std::to_string(points) +
        "\nDATA binary_compressed\n";
    put(out, static_cast<std::uint32_t>(lzf.size()));
    put(out, raw);
    return out + lzf;
}

// One mesh of `vertices` vertices in a .bin file beside the glTF, drawn by `instances` nodes.
std::string gltf_instances(const test::TempDir& dir, std::size_t vertices, std::size_t instances)
{
    test::write_file(dir / "mesh.bin", std::string(vertices * 12, '\0'));
    nlohmann::json nodes = nlohmann::json::array(), roots = nlohmann::json::array();
    for (std::size_t i = 0; i < instances; ++i)
    {
        nodes.push_back({{"mesh", 0}, {"translation", {i, 0, 0}}});
        roots.push_back(i);
    }
    const nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", roots}}}},
        {"nodes", nodes},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"mode", 0}}}}}}},
        {"buffers", {{{"byteLength", vertices * 12}, {"uri", "mesh.bin"}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteLength", vertices * 12}}}},
        {"accessors",
         {{{"bufferView", 0}, {"componentType", 5126}, {"count", vertices}, {"type", "VEC3"}}}}};
    return j.dump();
}

const std::string kPlyHeader = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                               "property float y\nproperty float z\n";
const std::string kCamera = R"({"view": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,-5,1],
 "projection": [1,0,0,0, 0,1,0,0, 0,0,-1,-1, 0,0,-0.2,0], "viewport": [0,0,640,480]})";

std::string file(const test::TempDir& dir, const std::string& name, const std::string& content)
{
    test::write_file(dir / name, content);
    return quoted(dir / name);
}

std::vector<Case> corpus()
{
    using D = const test::TempDir&;
    return {
        // ---- hangs and near-quadratic work ----
        {"copies_info", [](D d) { return "info " + file(d, "c.xyz", repeat("1 2 3\n", 300000)); },
         0, "", [](D d) { return "info " + normal_scan(d, 300000, "n.xyz"); }},
        {"copies_outliers",
         [](D d)
         {
             return "outliers " + file(d, "c.xyz", repeat("1 2 3\n", 100000)) + " " +
                    quoted(d / "o.ply") + " --k 8";
         },
         0, "",
         [](D d) {
             return "outliers " + normal_scan(d, 100000, "n.xyz") + " " + quoted(d / "o.ply") +
                    " --k 8";
         }},
        {"copies_voxel",
         [](D d)
         {
             return "simplify " + file(d, "c.xyz", repeat("1 2 3\n", 100000)) + " " +
                    quoted(d / "o.ply") + " --voxel 0.5";
         },
         0, "",
         [](D d)
         {
             return "simplify " + normal_scan(d, 100000, "n.xyz") + " " + quoted(d / "o.ply") +
                    " --voxel 0.5";
         }},
        {"million_copies_info",
         [](D d) { return "info " + file(d, "c.xyz", repeat("1 2 3\n", 1000000)); }, 0, "",
         [](D d) { return "info " + normal_scan(d, 1000000, "n.xyz"); }},
        {"copies_smooth",
         [](D d) {
             return "smooth " + file(d, "c.xyz", repeat("1 2 3\n", 100000)) + " " +
                    quoted(d / "o.ply");
         },
         0, "",
         [](D d)
         { return "smooth " + normal_scan(d, 100000, "n.xyz") + " " + quoted(d / "o.ply"); }},
        {"five_million_numbers_on_a_line",
         [](D d) { return "info " + file(d, "n.asc", repeat("1 ", 5000000) + "\n"); }, 2,
         "got more than 7 numbers"},
        {"proc_file",
         [](D d)
         {
             std::filesystem::create_symlink("/proc/self/status", d / "s.asc");
             return "info " + quoted(d / "s.asc");
         },
         2, "expected a number"},
        {"box_nan", on_scan("delete", "--box nan,0,0,1,1,1"), 1, "not a finite number"},
        {"frame_plus_zero_rows",
         [](D d)
         {
             normal_scan(d, 100000, "f.xyz");
             std::string text = test::read_file(d / "f.xyz") + repeat("0 0 0 0 0 0\n", 100000);
             return "info " + file(d, "f.xyz", text);
         },
         0, "", [](D d) { return "info " + normal_scan(d, 200000, "n.xyz"); }},
        {"duplicate_faces", [](D d) { return "info " + file(d, "f.obj", one_face_obj(200000)); }, 0,
         "", [](D d) { return "info " + normal_mesh(d, 200000); }},
        {"fifo",
         [](D d)
         {
             ::mkfifo((d / "p.asc").c_str(), 0600);
             return "info " + quoted(d / "p.asc");
         },
         2, "FIFO"},
        {"device",
         [](D d)
         {
             std::filesystem::create_symlink("/dev/zero", d / "z.asc");
             return "info " + quoted(d / "z.asc");
         },
         2, "character device"},
        {"directory",
         [](D d)
         {
             std::filesystem::create_directory(d / "d.asc");
             return "info " + quoted(d / "d.asc");
         },
         2, "directory"},
        {"threads_huge",
         [](D d) { return "info " + file(d, "a.xyz", "1 2 3\n") + " --threads 2147483647"; }, 1,
         "--threads"},
        {"threads_negative",
         [](D d) { return "info " + file(d, "a.xyz", "1 2 3\n") + " --threads -1"; }, 1,
         "not in range 0 to 1024"},
        {"pcd_lzf_bomb", [](D d) { return "info " + file(d, "b.pcd", pcd_bomb(30'000'000)); }, 2,
         "raise the limit with --max-expansion"},
        {"gltf_instancing_bomb",
         [](D d) { return "info " + file(d, "i.gltf", gltf_instances(d, 100000, 250)); }, 2,
         "250 mesh instances decode to 25000000 vertices"},
        // ---- exit codes and messages ----
        {"garbage_as_asc",
         [](D d)
         {
             std::string bytes;
             for (int i = 0; i < 4096; ++i)
                 bytes += static_cast<char>((i * 2654435761u) >> 24);
             return "info " + file(d, "g.asc", bytes);
         },
         2, "binary data"},
        {"non_utf8_name_json",
         [](D d) { return "info " + file(d, "bad\xff\xfe.xyz", "1 2 3\n0 0 0\n") + " --json"; }, 0,
         ""},
        {"bom_obj_keeps_first_vertex",
         [](D d)
         {
             return "info " + file(d, "b.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n") +
                    " --json";
         },
         0, ""},
        {"bom_ascii_stl",
         [](D d)
         {
             return "info " + file(d, "b.stl",
                                   "\xEF\xBB\xBFsolid x\nfacet normal 0 0 1\nouter loop\n"
                                   "vertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                                   "endfacet\nendsolid x\n");
         },
         0, ""},
        {"ply_unknown_scan_mode",
         [](D d)
         {
             return "info " + file(d, "m.ply",
                                   "ply\nformat ascii 1.0\ncomment colorsurf scan_mode sideways\n"
                                   "element vertex 1\nproperty float x\nproperty float y\n"
                                   "property float z\nend_header\n0 0 0\n");
         },
         0, "m.ply:3: "},
        {"asc_too_many_numbers",
         [](D d) { return "info " + file(d, "n.asc", "1 2 3 4 5 6 7 8 9 10 11\n"); }, 2,
         "more than 7 numbers"},
        {"ply_negative_list_length",
         [](D d)
         {
             std::string text = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                                "property float x\nproperty float y\nproperty float z\n"
                                "element face 1\nproperty list char int vertex_indices\n"
                                "end_header\n";
             for (int i = 0; i < 9; ++i)
                 put(text, 0.0f);
             put(text, std::int8_t{-3});
             return "info " + file(d, "l.ply", text);
         },
         2, "negative length"},
        {"pipeline_value_out_of_range",
         [](D d)
         {
             normal_scan(d, 2000, "s.ply");
             return "process " + quoted(d / "s.ply") + " -o " + quoted(d / "out") + " --pipeline " +
                    file(d, "p.json", R"({"despike": {"max_run": 99}})");
         },
         2, "p.json: pipeline: despike.max_run"},
        {"process_one_point_lines",
         [](D d)
         {
             std::string text = "ply\nformat ascii 1.0\nelement vertex 200\nproperty float x\n"
                                "property float y\nproperty float z\nproperty uint scan_line\n"
                                "end_header\n";
             for (int i = 0; i < 200; ++i)
                 text += std::to_string(i) + " 0 0 " + std::to_string(i) + "\n";
             return "process " + file(d, "o.ply", text) + " -o " + quoted(d / "out");
         },
         2, "after step \"delete_broken_lines\" 0 of the input's 200 are left"},
        {"unknown_command", [](D) { return std::string("frobnicate"); }, 1,
         "unknown command 'frobnicate'"},
        {"empty_lines_value", on_scan("delete", "--lines ''"), 1, "an empty value"},
        {"viewpoint_nan", on_scan("mesh", "--viewpoint nan,0,0"), 1, "not a finite number"},
        {"gltf_encoded_parent_uri",
         [](D d)
         {
             return "info " + file(d, "u.gltf",
                                   R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4,
                                   "uri": "..%2F..%2F..%2Fetc%2Fpasswd"}], "bufferViews": [{"buffer": 0,
                                   "byteLength": 4}], "accessors": [{"bufferView": 0,
                                   "componentType": 5126, "count": 1, "type": "SCALAR"}],
                                   "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}]})");
         },
         2, "must lie in the glTF file's folder"},
        {"camera_all_zero",
         [](D d)
         {
             normal_scan(d, 2000, "s.ply");
             nlohmann::json cam = nlohmann::json::parse(kCamera);
             cam["view"] = std::vector<double>(16, 0.0);
             return "delete " + quoted(d / "s.ply") + " " + quoted(d / "o.ply") + " --camera " +
                    file(d, "c.json", cam.dump()) + " --polygon '0,0 10,0 10,10'";
         },
         2, "\"view\" is singular"},
        {"camera_viewport_wraps",
         [](D d)
         {
             normal_scan(d, 2000, "s.ply");
             nlohmann::json cam = nlohmann::json::parse(kCamera);
             cam["viewport"] = {0, 0, 4294967297LL, 480};
             return "delete " + quoted(d / "s.ply") + " " + quoted(d / "o.ply") + " --camera " +
                    file(d, "c.json", cam.dump()) + " --polygon '0,0 10,0 10,10'";
         },
         2, "whole numbers of pixels"},
        {"ptx_zero_matrix",
         [](D d)
         {
             return "info " + file(d, "z.ptx",
                                   "1\n1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 0 0\n0 0 0 0\n"
                                   "0 0 0 0\n0 0 0 1\n1 2 3 0.5\n");
         },
         2, "is singular"},
        {"ply_records_beyond_count",
         [](D d) {
             return "info " +
                    file(d, "x.ply", kPlyHeader + "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n");
         },
         2, "data after the last of the records"},
        {"ply_color_300",
         [](D d)
         {
             return "info " + file(d, "c.ply",
                                   kPlyHeader + "property uchar red\nproperty uchar green\n"
                                                "property uchar blue\nend_header\n"
                                                "0 0 0 300 0 0\n1 0 0 0 0 0\n0 1 0 0 0 0\n");
         },
         2, "300 is not a uchar"},
        {"ply_color_negative",
         [](D d)
         {
             return "info " + file(d, "c.ply",
                                   kPlyHeader + "property uchar red\nproperty uchar green\n"
                                                "property uchar blue\nend_header\n"
                                                "0 0 0 -5 0 0\n1 0 0 0 0 0\n0 1 0 0 0 0\n");
         },
         2, "-5 is not a uchar"},
        {"ply_float_face_index",
         [](D d)
         {
             return "info " + file(d, "f.ply",
                                   kPlyHeader + "element face 1\n"
                                                "property list uchar int vertex_indices\n"
                                                "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n");
         },
         2, "1.5 is not an int"},
        {"ply_count_not_whole",
         [](D d)
         {
             return "info " + file(d, "e.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 4.0\nproperty float x\n"
                                   "property float y\nproperty float z\nend_header\n0 0 0\n");
         },
         2, "expected 'element <name> <count>'"},
        {"lenient_ply_nan_vertex_of_a_mesh",
         [](D d)
         {
             return "info " +
                    file(d, "n.ply",
                         kPlyHeader + "element face 1\n"
                                      "property list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n") +
                    " --lenient";
         },
         0, "skipped"},
        {"encoding_of_a_one_encoding_format",
         [](D d)
         {
             return "convert " + file(d, "a.xyz", "1 2 3\n0 0 0\n") + " " + quoted(d / "a.obj") +
                    " --encoding binary";
         },
         0, "obj has one encoding"},
        {"big_endian_pcd",
         [](D d)
         {
             return "convert " + file(d, "a.xyz", "1 2 3\n0 0 0\n") + " " + quoted(d / "a.pcd") +
                    " --encoding big-endian";
         },
         1, "big-endian is for PLY only"},
        {"long_output_name",
         [](D d)
         {
             return "convert " + file(d, "a.xyz", "1 2 3\n0 0 0\n") + " " +
                    quoted(d / (std::string(250, 'a') + ".ply"));
         },
         0, ""},
        // Issue 27: one limit per parameter, stated once (help, pipeline file, the check), and
        // every value out of it a usage error naming its flag.
        {"smooth_window_beyond_the_old_101", on_scan("smooth", "--window 103"), 0, ""},
        {"smooth_median_window_1001", on_scan("smooth", "--window 1001 --filter median"), 0, ""},
        {"smooth_window_beyond_1001", on_scan("smooth", "--window 1003"), 1,
         "--window: must be odd, in [3, 1001], not 1003"},
        {"smooth_sigma_tiny", on_scan("smooth", "--sigma 1e-300"), 0, ""},
        {"synth_spikes_out_of_range", synth_with("--spikes 3"), 1,
         "--spikes: must be in [0, 0.2], not 3"},
        {"synth_noise_negative", synth_with("--noise -1"), 1, "--noise: must be >= 0, not -1"},
        {"synth_one_line", synth_with("--lines 1"), 1, "--lines: must be >= 2, not 1"},
        {"depth_fov_out_of_range", synth_with("--mode depth --fov 5"), 1,
         "--fov: must be in (10, 150), not 5"},
        {"depth_dropouts_out_of_range", synth_with("--mode depth --dropouts 0.9"), 1,
         "--dropouts: must be in [0, 0.5], not 0.9"},
        {"depth_spikes_beyond_the_frame_limit", synth_with("--mode depth --spikes 0.1"), 1,
         "--spikes: must be in [0, 0.05], not 0.1"},
        {"synth_seed_negative", synth_with("--seed -1"), 1, "--seed: must be an integer in"},
        {"synth_seed_beyond_64_bits", synth_with("--seed 18446744073709551616"), 1,
         "--seed: must be an integer in"},
        {"delete_halfspace_zero_normal", on_scan("delete", "--halfspace 0,0,0,0,0,0"), 1,
         "--halfspace: the plane's normal"},
        {"delete_line_beyond_the_scan", on_scan("delete", "--lines 30"), 1,
         "--lines: line 30 is out of range"},
        {"delete_min_line_length_negative", on_scan("delete", "--min-line-length -1"), 1,
         "--min-line-length: must be >= 0, not -1"},
        {"delete_component_radius_negative", on_scan("delete", "--components --radius -1"), 1,
         "--radius: must be >= 0, not -1"},
        {"smooth_mesh_kpb_tiny", on_mesh("smooth-mesh", "--kpb 1e-300"), 1,
         "--kpb: must be in [1e-06, 1], not 1e-300"},
        {"smooth_mesh_desbrun_explicit_diverges",
         on_mesh("smooth-mesh", "--method desbrun --step 1000"), 1,
         "diverged: vertex"}, // and names --step and --implicit (AdversarialOutputs below)
        {"smooth_mesh_implicit_step_beyond_its_limit",
         on_mesh("smooth-mesh", "--method desbrun --implicit --step 1e308"), 1,
         "--step: must be in [0, 1e+06], not 1e308"},
        {"smooth_mesh_taubin_mu_diverges", on_mesh("smooth-mesh", "--mu -5 --iterations 50"), 1,
         "--mu closer to -lambda"},
        {"max_expansion_zero", on_scan("decimate", "--max-expansion 0"), 1,
         "--max-expansion: must be > 0, not 0"},
        {"first_vertex_beyond_float",
         [](D d) { return "info " + file(d, "a.obj", "v 1e39 0 0\nv 1 0 0\nv 0 1 0\n"); }, 2,
         "a.obj:1: expected finite coordinates"},
        {"pipeline_duplicate_key",
         pipeline_with("{\"decimate\": {\"ratio\": 0.5,\n \"ratio\": 0.3}}"), 2,
         "p.json:2: pipeline: step 'decimate' sets 'ratio' twice"},
        {"pipeline_duplicate_step", pipeline_with("{\"smooth\": true, \"smooth\": false}"), 2,
         "step 'smooth' is given twice"},
        {"pipeline_megabyte_key", pipeline_with("{\"" + std::string(1 << 20, 'k') + "\": 1}"), 2,
         "pipeline: unknown step 'kkkk"},
        {"pipeline_5000_digit_number",
         pipeline_with("{\"decimate\": {\"ratio\": " + std::string(5000, '1') + "}}"), 2,
         "number overflow"},
        // Issue 28: a method's own flag selects it, from the command line as from a file.
        {"outliers_radius_and_k", on_scan("outliers", "--radius 0.5 --k 5"), 1, "give one of them"},
        {"outliers_radius_against_the_method",
         on_scan("outliers", "--method statistical --radius 1"), 1,
         "--radius applies only when method is radius, and --method says statistical"},
        {"simplify_tau_without_boundaries",
         on_scan("simplify", "--color-boundary 30 --no-color-boundary"), 1,
         "--color-boundary applies only when color_boundary is true"},
        {"pipeline_integer_states_both_bounds", pipeline_with("{\"decimate\": {\"faces\": -3}}"), 2,
         "decimate.faces must be an integer in [0, 4e+09], not -3"},
    };
}

void PrintTo(const Case& c, std::ostream* os)
{
    *os << c.name;
}

class Adversarial : public testing::TestWithParam<Case>
{
};

TEST_P(Adversarial, ExitsAsATrustedToolWouldWithinItsBudget)
{
    const Case& c = GetParam();
    test::TempDir dir;
    const test::CliRun r = test::run_cli(c.setup(dir), dir);
    EXPECT_NE(r.exit_code, 124) << "a hang";
    EXPECT_LT(r.exit_code, 128) << "killed by signal " << r.exit_code - 128;
    EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message));
    EXPECT_LT(r.err.size(), 2000u) << "a message, not a dump";
    test::TempDir normal_dir;
    const test::CliRun normal = c.normal ? test::run_cli(c.normal(normal_dir) + " -q", normal_dir)
                                         : test::run_cli("--version", normal_dir);
    EXPECT_EQ(normal.exit_code, 0) << normal.err;
    EXPECT_LT(r.seconds, 10.0 * normal.seconds + 1.0)
        << "a normal input of the same size took " << normal.seconds << " s";
}

INSTANTIATE_TEST_SUITE_P(Corpus, Adversarial, testing::ValuesIn(corpus()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// `colorsurf info --json` of a file written with `content`: the JSON, or a discarded value
// (with a failure) when the command fails.
nlohmann::json info_of(const test::TempDir& dir, const std::string& name, std::string_view content)
{
    test::write_file(dir / name, content);
    const auto r = test::run_cli("info " + quoted(dir / name) + " --json", dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out, nullptr, false);
}

// What the corpus cannot say through exit codes alone.
TEST(AdversarialOutputs, ByteOrderMarkKeepsTheFirstObjVertexAndNonUtf8NamesReachTheJson)
{
    test::TempDir dir;
    const auto j = info_of(dir, "b.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(j["points"], 3);
    EXPECT_EQ(j["faces"], 1);
    // Valid UTF-8 (the bad bytes become replacement characters), with the name in it.
    EXPECT_FALSE(info_of(dir, "n\xff.xyz", "1 2 3\n0 0 0\n").is_discarded());
}

TEST(AdversarialOutputs, AEuropeanCsvReadsDecimalCommas)
{
    test::TempDir dir;
    const auto j = info_of(dir, "e.csv", "x;y;z\n1,5;2,5;3,5\n4;5;6\n");
    EXPECT_EQ(j["points"], 2);
    EXPECT_DOUBLE_EQ(j["bbox"]["min"][0].get<double>(), 1.5);
    EXPECT_DOUBLE_EQ(j["bbox"]["min"][2].get<double>(), 3.5);
}

TEST(AdversarialOutputs, OverwritingKeepsPermissionsAndSymbolicLinks)
{
    test::TempDir dir;
    test::write_file(dir / "a.xyz", "1 2 3\n0 0 0\n");
    ASSERT_EQ(
        test::run_cli("convert " + quoted(dir / "a.xyz") + " " + quoted(dir / "real.ply"), dir)
            .exit_code,
        0);
    ::chmod((dir / "real.ply").c_str(), 0600);
    std::filesystem::create_symlink("real.ply", dir / "link.ply");
    const auto r =
        test::run_cli("convert " + quoted(dir / "a.xyz") + " " + quoted(dir / "link.ply"), dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.ply"));
    struct stat st
    {
    };
    ASSERT_EQ(::stat((dir / "real.ply").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600u);
}

TEST(AdversarialOutputs, AProcessWhoseReportCannotBeWrittenLeavesNoNewMesh)
{
    test::TempDir dir;
    ASSERT_EQ(
        test::run_cli("synth " + quoted(dir / "s.asc") + " --lines 20 --points-per-line 40 -q", dir)
            .exit_code,
        0);
    std::filesystem::create_directories(dir / "out" / "report.json"); // in the report's place
    const auto r =
        test::run_cli("process " + quoted(dir / "s.asc") + " -o " + quoted(dir / "out"), dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("report.json: a directory is in its place"));
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "s_processed.ply"));
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir / "out"))
        ++entries;
    EXPECT_EQ(entries, 1u) << "only the directory that was there: no temporary left";
}

// Issue 27: no output replaces an input, a device or another output of the same command, by
// any name or link: checked where every output is written (io::AtomicWriter), not per command.
TEST(AdversarialOutputs, NoOutputReplacesAnInputADeviceOrAnotherOutput)
{
    test::TempDir dir;
    ASSERT_EQ(
        test::run_cli("synth " + quoted(dir / "s.ply") + " --lines 20 --points-per-line 40 -q", dir)
            .exit_code,
        0);
    const std::string scan = test::read_file(dir / "s.ply");
    auto unchanged = [&] { EXPECT_EQ(test::read_file(dir / "s.ply"), scan); };

    // camera IN IN: the camera JSON in the scan's place
    auto r = test::run_cli("camera " + quoted(dir / "s.ply") + " " + quoted(dir / "s.ply"), dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("refusing to overwrite the input"));
    unchanged();

    // process -o o --pipeline o/report.json: the report in the pipeline file's place; and a
    // report.json that links to the input scan
    std::filesystem::create_directories(dir / "o");
    test::write_file(dir / "o" / "report.json", "{}");
    r = test::run_cli("process " + quoted(dir / "s.ply") + " -o " + quoted(dir / "o") +
                          " --pipeline " + quoted(dir / "o" / "report.json"),
                      dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("refusing to overwrite the input"));
    EXPECT_EQ(test::read_file(dir / "o" / "report.json"), "{}");
    EXPECT_FALSE(std::filesystem::exists(dir / "o" / "s_processed.ply")) << "none or all";
    std::filesystem::create_directories(dir / "p");
    std::filesystem::create_symlink(dir / "s.ply", dir / "p" / "report.json");
    r = test::run_cli("process " + quoted(dir / "s.ply") + " -o " + quoted(dir / "p"), dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    unchanged();

    // synth OUT --truth OUT, directly or through a link: one file for two outputs
    std::filesystem::create_symlink("t.ply", dir / "t_link.json");
    for (const char* truth : {"t.ply", "t_link.json"})
    {
        r = test::run_cli("synth " + quoted(dir / "t.ply") + " --truth " + quoted(dir / truth),
                          dir);
        EXPECT_EQ(r.exit_code, 2) << truth << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr("name the same file")) << truth;
        EXPECT_FALSE(std::filesystem::exists(dir / "t.ply")) << truth;
    }

    // a FIFO (or a link to one) in the output's place is not renamed over
    ASSERT_EQ(::mkfifo((dir / "fifo.ply").c_str(), 0600), 0);
    std::filesystem::create_symlink("fifo.ply", dir / "fifo_link.ply");
    for (const char* out : {"fifo.ply", "fifo_link.ply"})
    {
        r = test::run_cli("convert " + quoted(dir / "s.ply") + " " + quoted(dir / out), dir);
        EXPECT_EQ(r.exit_code, 2) << out << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr("not a regular file")) << out;
        struct stat st
        {
        };
        ASSERT_EQ(::stat((dir / "fifo.ply").c_str(), &st), 0);
        EXPECT_TRUE(S_ISFIFO(st.st_mode)) << out;
    }
    // --in-place still replaces the input when asked
    r = test::run_cli("convert " + quoted(dir / "s.ply") + " " + quoted(dir / "s.ply") +
                          " --in-place --encoding ascii",
                      dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
}

// Issue 27: `simplify --method height --step 1e-7` never ended, 1e-3 made 1,600 times the
// points: refused naming the flag (also from a pipeline file), or never more points.
TEST(AdversarialOutputs, AHeightStepFinerThanTheCoordinatesIsRefusedAndNoneMakesPoints)
{
    test::TempDir dir;
    ASSERT_EQ(test::run_cli("synth " + quoted(dir / "t.ply") +
                                " --mode translating --lines 30 --points-per-line 60 -q",
                            dir)
                  .exit_code,
              0);
    for (const char* step : {"1e-7", "1e-12"})
    {
        const auto r = test::run_cli("simplify " + quoted(dir / "t.ply") + " " +
                                         quoted(dir / "o.ply") + " --method height --step " + step,
                                     dir);
        EXPECT_EQ(r.exit_code, 2) << step << ": " << r.err;
        EXPECT_THAT(r.err, HasSubstr("--step")) << step;
    }
    test::write_file(dir / "p.json", R"({"simplify": {"method": "height", "step": 1e-9}})");
    const auto job =
        test::run_cli("process " + quoted(dir / "t.ply") + " -o " + quoted(dir / "out") +
                          " --pipeline " + quoted(dir / "p.json"),
                      dir);
    EXPECT_EQ(job.exit_code, 2) << job.err;
    EXPECT_THAT(job.err, HasSubstr("simplify.step"));
    const auto fine =
        test::run_cli("simplify " + quoted(dir / "t.ply") + " " + quoted(dir / "o.ply") +
                          " --method height --step 1e-3 --json",
                      dir);
    ASSERT_EQ(fine.exit_code, 0) << fine.err;
    const auto j = nlohmann::json::parse(fine.out);
    EXPECT_LE(j["output_points"].get<std::size_t>(), j["input_points"].get<std::size_t>());
}

// Issue 27: concurrent writers into one place: each group (a scan and its truth) lands whole,
// from one writer, never a scan of one run beside the truth of another. A group renames its
// files under an exclusive lock on their folder: while another holds it, nothing lands.
TEST(AdversarialOutputs, ConcurrentGroupsNeverMix)
{
    test::TempDir dir;
    {
        const int folder = ::open(dir.path().c_str(), O_RDONLY | O_DIRECTORY);
        ASSERT_GE(folder, 0);
        ASSERT_EQ(::flock(folder, LOCK_EX), 0);
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0)
        {
            ::close(folder); // the child's copy of the descriptor would hold the lock too
            const auto r = test::run_cli("synth " + quoted(dir / "g.ply") + " --truth " +
                                             quoted(dir / "g.json") + " -q",
                                         dir);
            ::_exit(r.exit_code);
        }
        ::usleep(1'500'000); // the writer has long finished its files by now, and waits
        EXPECT_FALSE(std::filesystem::exists(dir / "g.ply") ||
                     std::filesystem::exists(dir / "g.json"))
            << "a group landed while another writer held the folder";
        ::flock(folder, LOCK_UN);
        ::close(folder);
        int status = 0;
        ::waitpid(pid, &status, 0);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        EXPECT_TRUE(std::filesystem::exists(dir / "g.ply") &&
                    std::filesystem::exists(dir / "g.json"));
    }
    for (int round = 0; round < 3; ++round)
    {
        std::vector<pid_t> children;
        for (int seed = 1; seed <= 4; ++seed)
        {
            const pid_t pid = ::fork();
            ASSERT_GE(pid, 0);
            if (pid == 0)
            {
                const auto r = test::run_cli(
                    "synth " + quoted(dir / "t.ply") + " --truth " + quoted(dir / "t.json") +
                        " --lines 30 --points-per-line 60 --seed " + std::to_string(seed) + " -q",
                    dir);
                ::_exit(r.exit_code);
            }
            children.push_back(pid);
        }
        for (const pid_t pid : children)
        {
            int status = 0;
            ::waitpid(pid, &status, 0);
            EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
        }
        // The truth names its seed; the scan must be that seed's.
        const auto truth = nlohmann::json::parse(test::read_file(dir / "t.json"));
        const auto seed = truth["params"]["seed"].get<int>();
        ASSERT_EQ(test::run_cli("synth " + quoted(dir / "ref.ply") +
                                    " --lines 30 --points-per-line 60 --seed " +
                                    std::to_string(seed) + " -q",
                                dir)
                      .exit_code,
                  0);
        EXPECT_EQ(test::read_file(dir / "t.ply"), test::read_file(dir / "ref.ply"))
            << "round " << round << ": the scan is not from the truth's writer (seed " << seed
            << ")";
    }
}

} // namespace adversarial
} // namespace colorsurf

namespace colorsurf
{
namespace adversarial
{

std::size_t temporaries_in(const std::filesystem::path& dir)
{
    std::size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        n += e.path().filename().string().find(".tmp") != std::string::npos;
    return n;
}

// Starts `colorsurf convert IN OUT -q`, waits until its temporary output appears, sends `sig`.
// Returns the wait status, or -1 when the write finished before it could be caught.
int kill_while_writing(const std::filesystem::path& in, const std::filesystem::path& out, int sig)
{
    const pid_t pid = ::fork();
    if (pid == 0)
    {
        ::execl(COLORSURF_CLI, COLORSURF_CLI, "convert", in.c_str(), out.c_str(), "-q", nullptr);
        ::_exit(127);
    }
    const std::string prefix = "." + out.filename().string() + ".tmp";
    bool seen = false;
    for (int i = 0; i < 60000 && !seen; ++i)
    {
        for (const auto& e : std::filesystem::directory_iterator(out.parent_path()))
            seen = seen || e.path().filename().string().starts_with(prefix);
        if (!seen)
            ::usleep(500);
    }
    if (seen)
        ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    return seen ? status : -1;
}

TEST(KillMidWrite, NoTemporaryFileIsLeftAndTheTargetIsUntouched)
{
    test::TempDir dir;
    const auto in = dir / "big.ply";
    ASSERT_EQ(test::run_cli("synth " + quoted(in) + " --lines 1000 --points-per-line 1000 -q", dir)
                  .exit_code,
              0);
    const auto out = dir / "out.asc";
    test::write_file(out, "the old output\n");
    std::size_t caught = 0;
    for (const int sig : {SIGTERM, SIGINT, SIGHUP})
    {
        const int status = kill_while_writing(in, out, sig);
        if (status == -1 || (WIFEXITED(status) && WEXITSTATUS(status) == 0))
        {
            test::write_file(out, "the old output\n"); // finished first: nothing to check
            continue;
        }
        ++caught;
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "signal " << sig;
        EXPECT_EQ(temporaries_in(dir.path()), 0u) << "signal " << sig;
        EXPECT_EQ(test::read_file(out), "the old output\n") << "signal " << sig;
    }
    EXPECT_GE(caught, 1u) << "no write was caught in progress: make the input larger";

    // SIGKILL cannot be caught: its temporary stays until the next write of the same target.
    const int status = kill_while_writing(in, out, SIGKILL);
    if (status != -1 && WIFSIGNALED(status))
    {
        EXPECT_EQ(temporaries_in(dir.path()), 1u);
        EXPECT_EQ(test::read_file(out), "the old output\n");
        const auto again = test::run_cli("convert " + quoted(in) + " " + quoted(out) + " -q", dir);
        EXPECT_EQ(again.exit_code, 0) << again.err;
        EXPECT_EQ(temporaries_in(dir.path()), 0u);
    }
}

} // namespace adversarial
} // namespace colorsurf
