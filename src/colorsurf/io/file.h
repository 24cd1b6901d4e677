// SPDX-License-Identifier: MIT
// Reading whole files fast (mmap) and writing them atomically (temp file + rename).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace colorsurf::io
{

/// A read-only view of a whole file (memory-mapped; an empty file is an empty view).
///
/// Only regular files are read: a FIFO, device or socket is an IoError (never a hang or an
/// endless read). A file whose size the system reports as 0 but that has content (/proc) is
/// read into memory. A file that shrinks while it is mapped would kill the process with
/// SIGBUS: a guard maps zeros over the vanished pages instead and marks the view changed(), so
/// the caller reports "the file changed while being read" (io::read does).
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

/// Writes a file under a temporary name beside the target and renames it over the target in
/// commit(), so a reader never sees a partial file and a failed write leaves nothing behind.
/// Output is buffered; every failure (disk full included) throws IoError naming the target.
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
    /// Flushes, syncs and renames the temporary file over the target.
    void commit();

private:
    void flush();

    std::filesystem::path target_;
    std::filesystem::path temp_;
    int fd_ = -1;
    std::string buffer_;
    std::size_t used_ = 0;
    bool committed_ = false;
};

/// \throws IoError when `output` names the same file as `input` (the input is never overwritten
/// unless the caller asked for it).
void check_not_same_file(const std::filesystem::path& input, const std::filesystem::path& output);

} // namespace colorsurf::io
