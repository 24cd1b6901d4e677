// SPDX-License-Identifier: MIT
// Reading whole files fast (mmap) and writing them atomically (temp file + rename).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace colorsurf::io
{

/// For a command-line tool's main(), first thing: big buffers on transparent huge pages. On the
/// VMs this runs on the first touch of a 4 KiB page costs ~25 µs, so the big buffers of one
/// `mesh` of 1M points pay 150-250 ms of it; glibc's malloc asks for huge pages when its tunable
/// glibc.malloc.hugetlb=1 is set, which it reads only at start-up, so the process runs itself
/// again once with it set when the kernel gives huge pages on request only ("madvise" mode).
/// COLORSURF_HUGE_PAGES=0 turns this off; nothing happens under the sanitizers' allocator. A
/// library host (Python, a GUI) does not call it.
void use_huge_pages(char** argv);

/// The process-wide signal handlers a command line tool wants, installed once; the library
/// installs none itself, so a host (Python, a GUI) keeps its own:
/// - SIGINT, SIGTERM, SIGHUP and SIGQUIT remove the live temporary files of AtomicWriter, then
///   the signal does what it would have done (one left ignored by nohup stays ignored);
/// - SIGBUS on a mapped input that shrank maps zeros over the vanished pages, so the read fails
///   as "the file changed" instead of killing the process. Without it MappedFile reads files
///   into memory instead of mapping them.
void install_signal_handlers();

/// Removes the live temporary files of every AtomicWriter (async-signal-safe): for a host's
/// own signal handler. A temporary left anyway is removed by the next write of its target.
void remove_temporaries() noexcept;

/// A read-only view of a whole file (memory-mapped once install_signal_handlers() ran, else
/// read into memory; an empty file is an empty view).
///
/// Only regular files are read: a FIFO, device or socket is an IoError (never a hang or an
/// endless read). A file whose size the system reports as 0 but that has content (/proc) is
/// read into memory. A file that shrinks while it is mapped would kill the process with
/// SIGBUS: the guard of install_signal_handlers() maps zeros over the vanished pages instead
/// and marks the view changed(), so the caller reports "the file changed while being read"
/// (io::read does).
/// \throws IoError when the file cannot be opened or mapped, or is not a regular file.
class MappedFile
{
public:
    explicit MappedFile(const std::filesystem::path& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    std::string_view data() const { return {data_, size_}; }
    /// True once a page of the file vanished under the mapping (it reads as zeros).
    bool changed() const;
    /// Throws IoError naming the file when changed().
    void check_unchanged() const;

private:
    std::filesystem::path path_;
    const char* data_ = nullptr;
    std::size_t size_ = 0;
    std::string copy_; // the content of a file read, not mapped
    int guard_ = -1;   // slot in the SIGBUS guard's table, -1 = none
};

/// While on (a command line tool turns it on; off by default), no AtomicWriter replaces a file
/// this process has read through MappedFile (an input, a pipeline file), whatever name or link
/// reaches it: the one place every output of every command is checked against every input.
/// `--in-place` turns it off.
void protect_inputs(bool on);

/// Writes a file under a temporary name beside the target and renames it over the target in
/// commit(), so a reader never sees a partial file and a failed write leaves nothing behind.
/// Output is buffered; every failure (disk full included) throws IoError naming the target.
///
/// - A target that is a symbolic link is written through it: the link stays, the file it
///   points to is replaced. An existing target keeps its permission bits; a new one gets
///   0666 less the umask, as any tool's output.
/// - An existing target that is not a regular file (a device, a FIFO, a socket; named or
///   through a link) is refused, as is an input while protect_inputs() is on: IoError from the
///   constructor, before anything is written.
/// - Once install_signal_handlers() ran, the temporary file is removed on SIGINT, SIGTERM,
///   SIGHUP and SIGQUIT (the signal then does what it would have done). One left by a killed
///   process (SIGKILL, or a host without the handlers) is removed by the next write of the same
///   target once that process is gone.
/// - While a CommitGroup is open on this thread, commit() only finishes the file; the group
///   renames all of its files together.
class AtomicWriter
{
public:
    explicit AtomicWriter(const std::filesystem::path& target);
    ~AtomicWriter(); ///< removes the temporary file unless committed
    AtomicWriter(const AtomicWriter&) = delete;
    AtomicWriter& operator=(const AtomicWriter&) = delete;

    void write(std::string_view bytes);
    void write(const void* bytes, std::size_t count)
    {
        write(std::string_view(static_cast<const char*>(bytes), count));
    }
    /// Room for at least `count` bytes at the end of the buffer; finish with commit_bytes().
    char* reserve(std::size_t count);
    void commit_bytes(std::size_t count) { used_ += count; }
    /// Flushes, syncs and renames the temporary file over the target (or hands it to the
    /// open CommitGroup).
    void commit();

    /// The temporary file's name (tests; nothing else should need it).
    const std::filesystem::path& temporary_path() const { return temp_; }

private:
    void flush();

    std::filesystem::path target_; // symbolic links resolved
    std::filesystem::path temp_;
    int fd_ = -1;
    int slot_ = -1; // in the signal cleanup's table, -1 = none
    std::string buffer_;
    std::size_t used_ = 0;
    bool committed_ = false;
};

/// All the outputs of one command committed together or none: while a group is open on this
/// thread, AtomicWriter::commit() writes and syncs its file but leaves it under its temporary
/// name; commit() renames every file over its target (after checking that each can be, and
/// that no two name the same file), holding an exclusive lock (flock) on each target's folder
/// meanwhile, so that two processes committing groups into one folder never interleave their
/// renames; a group destroyed without commit() removes them all. Groups do not nest.
class CommitGroup
{
public:
    CommitGroup();
    ~CommitGroup();
    CommitGroup(const CommitGroup&) = delete;
    CommitGroup& operator=(const CommitGroup&) = delete;

    /// Renames every finished file over its target. \throws IoError when a target cannot be
    /// replaced (a directory in its place), before anything is renamed.
    void commit();

private:
    friend class AtomicWriter;
    struct Finished
    {
        std::filesystem::path temp, target;
        int slot;
    };
    std::vector<Finished> finished_;
    bool committed_ = false;
};

/// \throws IoError when `output` names the same file as `input` (the input is never overwritten
/// unless the caller asked for it).
void check_not_same_file(const std::filesystem::path& input, const std::filesystem::path& output);

} // namespace colorsurf::io
