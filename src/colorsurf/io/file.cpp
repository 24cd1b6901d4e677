// SPDX-License-Identifier: MIT
#include "colorsurf/io/file.h"

#include "colorsurf/core/error.h"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace colorsurf::io
{

namespace
{
std::string os_error(const std::string& what, const std::filesystem::path& path)
{
    return "cannot " + what + " " + path.string() + ": " + std::strerror(errno);
}
} // namespace

MappedFile::MappedFile(const std::filesystem::path& path)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw IoError(os_error("open", path));
    struct stat st
    {
    };
    if (::fstat(fd, &st) != 0)
    {
        const auto message = os_error("stat", path);
        ::close(fd);
        throw IoError(message);
    }
    if (S_ISDIR(st.st_mode))
    {
        ::close(fd);
        throw IoError("cannot read " + path.string() + ": it is a directory");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0)
    {
        void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p == MAP_FAILED)
        {
            const auto message = os_error("map", path);
            ::close(fd);
            throw IoError(message);
        }
        ::madvise(p, size_, MADV_SEQUENTIAL);
        data_ = static_cast<const char*>(p);
    }
    ::close(fd);
}

MappedFile::~MappedFile()
{
    if (data_)
        ::munmap(const_cast<char*>(data_), size_);
}

AtomicWriter::AtomicWriter(const std::filesystem::path& target)
    : target_(target)
{
    static std::atomic<unsigned> counter{0};
    const auto dir = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
    temp_ = dir / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                   std::to_string(counter++));
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0)
        throw IoError(os_error("create a file in", dir) + " (writing " + target.string() + ")");
    buffer_.resize(1 << 20);
}

AtomicWriter::~AtomicWriter()
{
    if (fd_ >= 0)
        ::close(fd_);
    if (!committed_)
        ::unlink(temp_.c_str());
}

void AtomicWriter::flush()
{
    std::size_t done = 0;
    while (done < used_)
    {
        const ssize_t n = ::write(fd_, buffer_.data() + done, used_ - done);
        if (n < 0)
        {
            if (errno == EINTR)
                continue;
            throw IoError(os_error("write", target_));
        }
        done += static_cast<std::size_t>(n);
    }
    used_ = 0;
}

char* AtomicWriter::reserve(std::size_t count)
{
    if (used_ + count > buffer_.size())
    {
        flush();
        if (count > buffer_.size())
            buffer_.resize(count);
    }
    return buffer_.data() + used_;
}

void AtomicWriter::write(std::string_view bytes)
{
    if (bytes.size() >= buffer_.size())
    {
        flush();
        std::size_t done = 0;
        while (done < bytes.size())
        {
            const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
            if (n < 0)
            {
                if (errno == EINTR)
                    continue;
                throw IoError(os_error("write", target_));
            }
            done += static_cast<std::size_t>(n);
        }
        return;
    }
    std::memcpy(reserve(bytes.size()), bytes.data(), bytes.size());
    used_ += bytes.size();
}

void AtomicWriter::commit()
{
    flush();
    if (::fsync(fd_) != 0 && errno != EINVAL)
        throw IoError(os_error("sync", target_));
    if (::close(fd_) != 0)
    {
        fd_ = -1;
        throw IoError(os_error("close", target_));
    }
    fd_ = -1;
    if (::rename(temp_.c_str(), target_.c_str()) != 0)
        throw IoError(os_error("rename the finished file to", target_));
    committed_ = true;
}

void check_not_same_file(const std::filesystem::path& input, const std::filesystem::path& output)
{
    std::error_code ec;
    if (std::filesystem::equivalent(input, output, ec))
        throw IoError("refusing to overwrite the input " + input.string() +
                      " (write elsewhere, or pass --in-place)");
}

} // namespace colorsurf::io
