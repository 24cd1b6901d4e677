// SPDX-License-Identifier: MIT
#include "colorsurf/core/error.h"
#include "colorsurf/io/camera_json.h"
#include "colorsurf/io/file.h"
#include "colorsurf/io/io.h"
#include "support/test_util.h"

#include <array>
#include <csignal>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace colorsurf
{
namespace
{

using testing::HasSubstr;
using testing::ThrowsMessage;

ScanCloud small_cloud()
{
    ScanCloud c;
    c.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
    c.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
    c.end_line();
    return c;
}

std::size_t files_in(const std::filesystem::path& dir)
{
    return static_cast<std::size_t>(std::distance(std::filesystem::directory_iterator(dir),
                                                  std::filesystem::directory_iterator()));
}

TEST(FormatOf, DispatchesByExtensionInAnyCase)
{
    EXPECT_EQ(io::format_of("a.ASC"), io::Format::Asc);
    EXPECT_EQ(io::format_of("dir.v2/a.PlY"), io::Format::Ply);
    EXPECT_EQ(io::format_of("a.xyzrgb"), io::Format::Xyz);
    EXPECT_EQ(io::format_of("a.pcd"), io::Format::Pcd);
    EXPECT_EQ(io::format_of("a.ptx"), io::Format::Ptx);
    EXPECT_EQ(io::format_of("a.OBJ"), io::Format::Obj);
    EXPECT_EQ(io::format_of("a.Stl"), io::Format::Stl);
    EXPECT_EQ(io::format_of("a.off"), io::Format::Off);
    EXPECT_EQ(io::format_of("a.WRL"), io::Format::Vrml);
    EXPECT_EQ(io::format_of("a.gltf"), io::Format::Gltf);
    EXPECT_EQ(io::format_of("a.GLB"), io::Format::Glb);
    EXPECT_THAT([] { (void)io::format_of("scan.e57"); },
                ThrowsMessage<InvalidInput>(HasSubstr("unsupported file type '.e57'")));
    EXPECT_THROW((void)io::format_of("noextension"), InvalidInput);
}

TEST(FormatOf, MeshFormatsStoreFacesAndPointFormatsDoNot)
{
    for (auto f : {io::Format::Ply, io::Format::Obj, io::Format::Stl, io::Format::Off,
                   io::Format::Vrml, io::Format::Gltf, io::Format::Glb})
        EXPECT_TRUE(io::has_faces(f)) << io::to_string(f);
    for (auto f :
         {io::Format::Asc, io::Format::Xyz, io::Format::Csv, io::Format::Ptx, io::Format::Pcd})
        EXPECT_FALSE(io::has_faces(f)) << io::to_string(f);
    EXPECT_THAT([] { (void)io::format_of("a.e57"); },
                ThrowsMessage<InvalidInput>(HasSubstr(".obj .stl .off .wrl .gltf .glb")));
}

TEST(FormatTable, EveryFormatIsFoundByEachOfItsExtensionsAndEveryPointFormatReadsBack)
{
    ASSERT_EQ(io::formats().size(), std::size_t(io::Format::Dxf) + 1);
    const test::TempDir dir;
    const ScanCloud cloud = small_cloud();
    const std::vector<Face> faces{{0, 1, 2}};
    for (const io::FormatInfo& f : io::formats())
    {
        EXPECT_EQ(&io::format_info(f.format), &f);
        ASSERT_FALSE(f.extensions.empty()) << f.name;
        for (const std::string_view ext : f.extensions)
            EXPECT_EQ(io::format_of("a" + std::string(ext)), f.format) << ext;
        ASSERT_TRUE(f.write) << f.name;
        if (!f.read) // the CAD formats are written only (and checked by OCCT and ezdxf)
            continue;
        // What the table claims is what a round trip keeps.
        const auto path = dir.path() / ("t" + std::string(f.extensions.front()));
        io::write(cloud, faces, path);
        const io::Geometry back = io::read(path);
        EXPECT_EQ(back.faces.size(), f.faces ? 1u : 0u) << f.name;
        EXPECT_EQ(back.points.size(), 3u) << f.name;
    }
}

TEST(FormatTable, WhatAFormatCannotHoldIsDroppedWithAWarning)
{
    const test::TempDir dir;
    BSplineCurve line{.degree = 1, .knots = {0, 0, 1, 1}, .control = {{0, 0, 0}, {1, 0, 0}}};
    const std::vector<BSplineCurve> curves{line};
    Diagnostics d;
    io::write(io::GeometryView(small_cloud(), {}, curves), dir.path() / "c.ply", {}, &d);
    ASSERT_EQ(d.warnings.size(), 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("ply stores no curves; 1 curves not written"));
    line.knots = {0, 1, 0.5, 1};
    EXPECT_THAT(
        [&] {
            io::write(io::GeometryView(small_cloud(), {}, {&line, 1}), dir.path() / "d.ply");
        },
        ThrowsMessage<InvalidInput>(HasSubstr("knot 2 (0.5) is less than")));
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "d.ply"));
}

TEST(MeshIo, AMeshKeepsItsIntensityThroughPly)
{
    const test::TempDir dir;
    TriMesh m = to_tri_mesh(small_cloud(), {{0, 1, 2}});
    m.intensity = {0.25f, 0.5f, 0.75f};
    io::write_mesh(m, dir.path() / "m.ply");
    const TriMesh back = io::read_mesh(dir.path() / "m.ply");
    EXPECT_EQ(back.positions, m.positions);
    EXPECT_EQ(back.colors, m.colors);
    EXPECT_EQ(back.intensity, m.intensity);
    EXPECT_EQ(back.faces, m.faces);
}

// Every file in tests/data/bad that io::read dispatches is a ParseError naming the file; the
// format tests check each one's line (or element) and message.
TEST(Read, EveryBadFixtureIsAParseErrorNamingTheFile)
{
    std::size_t checked = 0;
    for (const auto& entry : std::filesystem::directory_iterator(test::data_dir() / "bad"))
    {
        const auto& path = entry.path();
        try
        {
            (void)io::format_of(path);
        }
        catch (const InvalidInput&)
        {
            continue; // not a format io::read reads (camera JSON)
        }
        ++checked;
        EXPECT_THAT([&] { (void)io::read(path); },
                    ThrowsMessage<ParseError>(HasSubstr(path.filename().string() + ":")))
            << path.filename();
    }
    EXPECT_GT(checked, 100u);
}

TEST(Read, EveryGoodMeshFixtureReadsWithoutWarnings)
{
    std::size_t checked = 0;
    for (const auto& entry : std::filesystem::directory_iterator(test::data_dir() / "good"))
    {
        if (entry.path().filename().string().rfind("mesh_", 0) != 0)
            continue;
        ++checked;
        Diagnostics d;
        const io::Geometry g = io::read(entry.path(), {}, &d);
        EXPECT_EQ(d.warning_count, 0u) << entry.path().filename();
        EXPECT_GE(g.faces.size(), 2u) << entry.path().filename();
        EXPECT_NO_THROW(validate(g.points));
    }
    EXPECT_EQ(checked, 7u);
}

TEST(Read, MissingFileAndDirectoryAreIoErrors)
{
    test::TempDir dir;
    EXPECT_THAT([&] { (void)io::read(dir / "nope.asc"); },
                ThrowsMessage<IoError>(HasSubstr("nope.asc: No such file")));
    std::filesystem::create_directory(dir / "d.ply");
    EXPECT_THAT([&] { (void)io::read(dir / "d.ply"); },
                ThrowsMessage<IoError>(HasSubstr("is a directory")));
}

TEST(Read, FifosAndDevicesAreIoErrorsNotHangs)
{
    const test::TempDir dir;
    const auto fifo = dir.path() / "pipe.asc";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // No writer: a blocking open would wait forever.
    EXPECT_THAT([&] { (void)io::read(fifo); },
                ThrowsMessage<IoError>(HasSubstr("a FIFO (named pipe), not a regular file")));
    EXPECT_THAT([] { (void)io::MappedFile("/dev/zero"); },
                ThrowsMessage<IoError>(HasSubstr("a character device")));
}

TEST(Read, AFileTheSystemSaysIsEmptyButIsNotIsReadWhole)
{
    // /proc files report size 0.
    const io::MappedFile file("/proc/self/status");
    EXPECT_THAT(std::string(file.data()), HasSubstr("Name:"));
}

TEST(Read, AFileThatShrinksUnderTheMappingIsAnErrorNotASignal)
{
    const test::TempDir dir;
    const auto path = dir.path() / "t.asc";
    {
        std::string text;
        for (int i = 0; i < 20000; ++i)
            text += std::to_string(i) + " 1 2\n";
        io::AtomicWriter w(path);
        w.write(text);
        w.commit();
    }
    // The guard is the command line tool's (install_signal_handlers), so this runs in a child:
    // the test process stays a guest that installed nothing.
    EXPECT_EXIT(
        {
            io::install_signal_handlers();
            const io::MappedFile file(path);
            bool ok = file.data().size() > 3u * 4096 && !file.changed();
            ok = ok && ::truncate(path.c_str(), 100) == 0;
            // Touching the vanished pages would raise SIGBUS: they read as zeros instead.
            std::size_t zeros = 0;
            for (const char c : file.data().substr(8192))
                zeros += c == 0;
            ok = ok && zeros == file.data().size() - 8192 && file.changed();
            try
            {
                file.check_unchanged();
                ok = false;
            }
            catch (const IoError& e)
            {
                ok = ok && std::string(e.what()).find("shrank while it was being read") !=
                               std::string::npos;
            }
            std::exit(ok ? 0 : 1);
        },
        testing::ExitedWithCode(0), "");
}

// Writes and reads `path` as a host would; true when every signal's disposition is still the
// host's (a sanitizer has its own SIGBUS handler) and the read was a copy, not a mapping.
bool library_leaves_signals_alone(const std::filesystem::path& path)
{
    const std::array<int, 5> signals{SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGBUS};
    std::array<struct sigaction, 5> before{};
    for (std::size_t i = 0; i < signals.size(); ++i)
        ::sigaction(signals[i], nullptr, &before[i]);
    {
        io::AtomicWriter w(path);
        w.write(std::string(100000, '1') + " 2 3\n");
        w.commit();
    }
    const io::MappedFile file(path);
    bool ok = file.data().size() > 100000;
    ok = ok && ::truncate(path.c_str(), 10) == 0;
    std::size_t ones = 0;
    for (const char c : file.data())
        ones += c == '1';
    ok = ok && ones == 100000; // a copy: what was read stays
    for (std::size_t i = 0; i < signals.size(); ++i)
    {
        struct sigaction now
        {
        };
        ::sigaction(signals[i], nullptr, &now);
        ok = ok && now.sa_handler == before[i].sa_handler;
    }
    return ok;
}

// The library is a guest (issue 28): reading and writing install no signal handler, so a host
// (Python, a GUI) keeps its own; without the SIGBUS guard a file is read, not mapped, so one
// that shrinks cannot kill the host. In a child, as the test process may have installed them.
TEST(Read, TheLibraryInstallsNoSignalHandlerOfItsOwn)
{
    const test::TempDir dir;
    const auto path = dir.path() / "t.asc";
    EXPECT_EXIT(std::exit(library_leaves_signals_alone(path) ? 0 : 1), testing::ExitedWithCode(0),
                "");
}

TEST(Read, AUtf8ByteOrderMarkIsSkippedByEveryTextFormat)
{
    const test::TempDir dir;
    const ScanCloud cloud = small_cloud();
    const std::vector<Face> faces{{0, 1, 2}};
    for (const io::FormatInfo& f : io::formats())
    {
        if (f.format == io::Format::Glb || !f.read)
            continue;
        const auto plain = dir.path() / ("p" + std::string(f.extensions.front()));
        io::write(cloud, faces, plain, {.encoding = io::Encoding::Ascii});
        const auto bom = dir.path() / ("b" + std::string(f.extensions.front()));
        {
            const io::MappedFile in(plain);
            io::AtomicWriter w(bom);
            w.write("\xEF\xBB\xBF");
            w.write(in.data());
            w.commit();
        }
        const io::Geometry a = io::read(plain);
        io::Geometry b;
        ASSERT_NO_THROW(b = io::read(bom)) << f.name;
        EXPECT_EQ(b.points.positions, a.points.positions) << f.name << ": first point kept";
        EXPECT_EQ(b.faces, a.faces) << f.name;
    }
}

TEST(Read, AGlbUnderTheGltfExtensionIsStillRead)
{
    const test::TempDir dir;
    io::write(small_cloud(), std::vector<Face>{{0, 1, 2}}, dir.path() / "m.glb");
    std::filesystem::copy_file(dir.path() / "m.glb", dir.path() / "m.gltf");
    EXPECT_EQ(io::read(dir.path() / "m.gltf").faces.size(), 1u);
}

TEST(Read, BinaryDataUnderATextExtensionIsAParseErrorAtItsLine)
{
    const test::TempDir dir;
    const auto path = dir.path() / "garbage.asc";
    {
        io::AtomicWriter w(path);
        w.write(std::string_view("1 2 3\n4 5 6\n\x7f\x00\x13\xff", 16));
        w.commit();
    }
    EXPECT_THAT([&] { (void)io::read(path); },
                ThrowsMessage<ParseError>(HasSubstr("garbage.asc:3: binary data")));
}

TEST(Write, IsAtomicAndLeavesNothingBehindOnFailure)
{
    test::TempDir dir;
    io::write_scan(small_cloud(), dir / "a.ply");
    EXPECT_EQ(files_in(dir.path()), 1u); // no temporary left beside it

    ScanCloud broken = small_cloud();
    broken.colors.pop_back(); // invalid: fails before any byte is written
    EXPECT_THROW(io::write_scan(broken, dir / "b.ply"), InvalidInput);
    EXPECT_FALSE(std::filesystem::exists(dir / "b.ply"));

    // An existing target is only replaced by a complete file.
    const auto before = test::read_file(dir / "a.ply");
    EXPECT_THROW(io::write_scan(broken, dir / "a.ply"), InvalidInput);
    EXPECT_EQ(test::read_file(dir / "a.ply"), before);
    EXPECT_EQ(files_in(dir.path()), 1u);
}

TEST(Write, ThroughASymbolicLinkReplacesTheFileItNamesAndKeepsItsPermissions)
{
    test::TempDir dir;
    io::write_scan(small_cloud(), dir / "real.ply");
    ::chmod((dir / "real.ply").c_str(), 0600);
    std::filesystem::create_symlink("real.ply", dir / "link.ply");
    ScanCloud two;
    two.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0)};
    two.end_line();
    io::write_scan(two, dir / "link.ply");
    EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.ply"));
    EXPECT_EQ(io::read(dir / "real.ply").points.size(), 2u);
    struct stat st
    {
    };
    ASSERT_EQ(::stat((dir / "real.ply").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600u);
    // A dangling link: the file it names is created.
    std::filesystem::create_symlink("new.ply", dir / "dangling.ply");
    io::write_scan(small_cloud(), dir / "dangling.ply");
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "new.ply"));
    EXPECT_TRUE(std::filesystem::is_symlink(dir / "dangling.ply"));
}

TEST(Write, ALongFileNameStillGetsATemporaryName)
{
    test::TempDir dir;
    const std::string name = std::string(250, 'a') + ".ply"; // 254 bytes: NAME_MAX is 255
    io::write_scan(small_cloud(), dir / name);
    EXPECT_EQ(io::read(dir / name).points.size(), 3u);
    EXPECT_EQ(files_in(dir.path()), 1u);
}

TEST(Write, ASignalRemovesTheTemporaryFile)
{
    test::TempDir dir;
    const auto target = dir / "out.ply";
    for (const int sig : {SIGINT, SIGTERM})
    {
        EXPECT_EXIT(
            {
                io::install_signal_handlers(); // as the command line tool does
                io::AtomicWriter w(target);
                w.write("partial");
                ::raise(sig);
            },
            testing::KilledBySignal(sig), "");
        EXPECT_EQ(files_in(dir.path()), 0u) << "signal " << sig;
    }
}

TEST(Write, ATemporaryFileOfAKilledProcessIsRemovedByTheNextWrite)
{
    test::TempDir dir;
    const pid_t child = ::fork();
    if (child == 0)
        ::_exit(0);
    ASSERT_GT(child, 0);
    ::waitpid(child, nullptr, 0); // gone: its pid runs nothing now
    const auto stale = dir / (".out.ply.tmp" + std::to_string(child) + "_0");
    test::write_file(stale, "what a SIGKILL left");
    // Our PID but no writer of ours has it: a killed run's (a container's command is PID 1 on
    // every run).
    const auto same_pid = dir / (".out.ply.tmp" + std::to_string(::getpid()) + "_999");
    test::write_file(same_pid, "what a SIGKILL of an earlier PID 1 left");
    const auto other = dir / ".other.ply.tmp1_0"; // another target's: not ours to judge
    test::write_file(other, "x");
    auto temporaries = [&]
    {
        std::size_t n = 0;
        for (const auto& e : std::filesystem::directory_iterator(dir.path()))
            n += e.path().filename().string().starts_with(".out.ply.tmp");
        return n;
    };
    {
        io::AtomicWriter live(dir / "out.ply"); // a live write of this process, to the same file
        live.write("unfinished");
        io::write_scan(small_cloud(), dir / "out.ply");
        EXPECT_FALSE(std::filesystem::exists(stale));
        EXPECT_FALSE(std::filesystem::exists(same_pid));
        EXPECT_TRUE(std::filesystem::exists(other));
        EXPECT_EQ(temporaries(), 1u) << "the live writer's temporary stays";
    }
    EXPECT_EQ(temporaries(), 0u);
}

TEST(CommitGroup, CommitsEveryFileTogetherOrNone)
{
    test::TempDir dir;
    test::write_file(dir / "b.txt", "old b");
    {
        io::CommitGroup group;
        io::write_scan(small_cloud(), dir / "a.ply");
        io::AtomicWriter w(dir / "b.txt");
        w.write("new b");
        w.commit();
        EXPECT_FALSE(std::filesystem::exists(dir / "a.ply")); // not before the group commits
        EXPECT_EQ(test::read_file(dir / "b.txt"), "old b");
        group.commit();
    }
    EXPECT_TRUE(std::filesystem::exists(dir / "a.ply"));
    EXPECT_EQ(test::read_file(dir / "b.txt"), "new b");
    EXPECT_EQ(files_in(dir.path()), 2u);

    // A group that ends without commit (an exception) leaves the old files and no temporary.
    try
    {
        io::CommitGroup group;
        io::AtomicWriter w(dir / "b.txt");
        w.write("newer b");
        w.commit();
        throw IoError("the second output failed");
    }
    catch (const IoError&)
    {
    }
    EXPECT_EQ(test::read_file(dir / "b.txt"), "new b");
    EXPECT_EQ(files_in(dir.path()), 2u);

    // A target that cannot be replaced stops the group before anything is renamed (a directory
    // in its place: refused when its writer opens, before any byte is written).
    std::filesystem::create_directory(dir / "c.json");
    {
        io::CommitGroup group;
        io::AtomicWriter b(dir / "b.txt");
        b.write("newest b");
        b.commit();
        EXPECT_THAT([&] { io::AtomicWriter c(dir / "c.json"); },
                    ThrowsMessage<IoError>(HasSubstr("c.json: a directory is in its place")));
    }
    // Two outputs of one group naming one file (one of them through a link): refused whole.
    std::filesystem::create_symlink("b.txt", dir / "link.txt");
    {
        io::CommitGroup group;
        io::AtomicWriter b(dir / "b.txt");
        b.write("one");
        b.commit();
        io::AtomicWriter l(dir / "link.txt");
        l.write("two");
        l.commit();
        EXPECT_THAT([&] { group.commit(); },
                    ThrowsMessage<IoError>(HasSubstr("two outputs of one command name the same")));
    }
    std::filesystem::remove(dir / "link.txt");
    EXPECT_EQ(test::read_file(dir / "b.txt"), "new b");
    EXPECT_EQ(files_in(dir.path()), 3u);
}

TEST(Write, IntoAMissingDirectoryIsAnIoErrorNamingIt)
{
    test::TempDir dir;
    EXPECT_THAT([&] { io::write_scan(small_cloud(), dir / "no" / "such" / "a.asc"); },
                ThrowsMessage<IoError>(HasSubstr("a.asc")));
}

TEST(Write, FacesToAPointFormatAreDroppedWithAWarning)
{
    test::TempDir dir;
    Diagnostics d;
    const std::vector<Face> faces{{0, 1, 2}};
    io::write(small_cloud(), faces, dir / "a.asc", {}, &d);
    ASSERT_EQ(d.warning_count, 1u);
    EXPECT_THAT(d.warnings[0], HasSubstr("1 faces not written"));
}

TEST(CheckNotSameFile, RefusesTheInputItself)
{
    test::TempDir dir;
    io::write_scan(small_cloud(), dir / "a.asc");
    EXPECT_THROW(io::check_not_same_file(dir / "a.asc", dir / "." / "a.asc"), IoError);
    EXPECT_NO_THROW(io::check_not_same_file(dir / "a.asc", dir / "b.asc"));
}

TEST(CameraJson, RoundTripsAndRejectsMalformedFiles)
{
    test::TempDir dir;
    Camera cam = fit_camera(bounding_box(small_cloud()), 640, 480);
    io::write_camera(cam, dir / "cam.json");
    const Camera back = io::read_camera(dir / "cam.json");
    EXPECT_TRUE(back.view.isApprox(cam.view));
    EXPECT_TRUE(back.projection.isApprox(cam.projection));
    EXPECT_EQ(back.viewport, cam.viewport);

    EXPECT_THAT([] { (void)io::parse_camera("{\"view\": [1,2]}", "c.json"); },
                ThrowsMessage<ParseError>(HasSubstr("c.json: camera: expected \"view\"")));
    // Found by fuzz_camera: a number beyond double range is an error, not a crash.
    EXPECT_THAT(
        [] { (void)io::read_camera(test::data_dir() / "bad" / "camera_number_overflow.json"); },
        ThrowsMessage<ParseError>(HasSubstr("camera_number_overflow.json: camera: ")));
    EXPECT_THAT([] { (void)io::parse_camera("{\n\"view\": [1,2,\n", "c.json"); },
                ThrowsMessage<ParseError>(HasSubstr("c.json:3: camera: malformed JSON")));
}

TEST(CameraJson, RejectsCamerasThatSeeNothing)
{
    const Camera cam = fit_camera(bounding_box(small_cloud()), 640, 480);
    auto with = [&](const std::string& key, const nlohmann::json& value)
    {
        nlohmann::json j = nlohmann::json::parse(io::camera_to_json(cam));
        j[key] = value;
        return j.dump();
    };
    EXPECT_NO_THROW((void)io::parse_camera(with("viewport", {0, 0, 640, 480}), "c.json"));
    EXPECT_THAT([&]
                { (void)io::parse_camera(with("view", std::vector<double>(16, 0.0)), "c.json"); },
                ThrowsMessage<ParseError>(HasSubstr("camera: \"view\" is singular")));
    EXPECT_THAT(
        [&] { (void)io::parse_camera(with("projection", std::vector<double>(16, 0.0)), "c.json"); },
        ThrowsMessage<ParseError>(HasSubstr("camera: \"projection\" is singular")));
    // 4294967297 must not wrap to 1.
    EXPECT_THAT(
        [&] {
            (void)io::parse_camera(with("viewport", {0, 0, 4294967297LL, 480}), "c.json");
        },
        ThrowsMessage<ParseError>(HasSubstr("whole numbers of pixels")));
}

} // namespace
} // namespace colorsurf
