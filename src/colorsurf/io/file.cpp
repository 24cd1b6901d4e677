// SPDX-License-Identifier: MIT
#include "colorsurf/io/file.h"

#include "colorsurf/core/error.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <string>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define COLORSURF_OWN_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define COLORSURF_OWN_ALLOCATOR 1
#endif
#endif

namespace colorsurf::io
{

namespace
{
std::string os_error(const std::string& what, const std::filesystem::path& path)
{
    return "cannot " + what + " " + path.string() + ": " + std::strerror(errno);
}
} // namespace

namespace
{

// The SIGBUS guard: the live mappings, lock-free so the handler can read them. A slot is free
// when its begin is 0.
struct GuardSlot
{
    std::atomic<std::uintptr_t> begin{0};
    std::atomic<std::uintptr_t> end{0};
    std::atomic<bool> changed{false};
};
constexpr std::size_t kGuardSlots = 64;
std::array<GuardSlot, kGuardSlots> g_guard;
struct sigaction g_previous_sigbus
{
};

void on_sigbus(int sig, siginfo_t* info, void* context)
{
    const auto address = reinterpret_cast<std::uintptr_t>(info->si_addr);
    for (GuardSlot& slot : g_guard)
    {
        const std::uintptr_t begin = slot.begin.load(std::memory_order_acquire);
        if (begin == 0 || address < begin || address >= slot.end.load(std::memory_order_acquire))
            continue;
        // The page's file data is gone (the file shrank): put a page of zeros in its place and
        // let the faulting read go on; the reader is told through changed().
        const auto page_size = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
        void* page = reinterpret_cast<void*>(address & ~(page_size - 1));
        if (::mmap(page, page_size, PROT_READ, MAP_FIXED | MAP_PRIVATE | MAP_ANONYMOUS, -1, 0) !=
            MAP_FAILED)
        {
            slot.changed.store(true, std::memory_order_release);
            return;
        }
        break;
    }
    // Not ours: what would have happened without the guard.
    if (g_previous_sigbus.sa_flags & SA_SIGINFO)
    {
        if (g_previous_sigbus.sa_sigaction)
            return g_previous_sigbus.sa_sigaction(sig, info, context);
    }
    else if (g_previous_sigbus.sa_handler != SIG_DFL && g_previous_sigbus.sa_handler != SIG_IGN)
        return g_previous_sigbus.sa_handler(sig);
    ::signal(SIGBUS, SIG_DFL);
    ::raise(SIGBUS);
}

std::atomic<bool> g_guard_installed{false};

void install_guard()
{
    struct sigaction action
    {
    };
    action.sa_sigaction = on_sigbus;
    action.sa_flags = SA_SIGINFO | SA_NODEFER;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGBUS, &action, &g_previous_sigbus);
    g_guard_installed.store(true, std::memory_order_release);
}

int guard_mapping(const void* data, std::size_t size)
{
    static std::mutex mutex; // registrations; the handler only reads
    const std::lock_guard lock(mutex);
    const auto begin = reinterpret_cast<std::uintptr_t>(data);
    for (std::size_t i = 0; i < kGuardSlots; ++i)
    {
        GuardSlot& slot = g_guard[i];
        if (slot.begin.load(std::memory_order_acquire) != 0)
            continue;
        slot.end.store(begin + size, std::memory_order_release);
        slot.changed.store(false, std::memory_order_release);
        slot.begin.store(begin, std::memory_order_release); // live from here on
        return static_cast<int>(i);
    }
    return -1; // more than kGuardSlots files open at once: that one goes unguarded
}

const char* file_kind(mode_t mode)
{
    if (S_ISDIR(mode))
        return "a directory";
    if (S_ISFIFO(mode))
        return "a FIFO (named pipe)";
    if (S_ISCHR(mode))
        return "a character device";
    if (S_ISBLK(mode))
        return "a block device";
    if (S_ISSOCK(mode))
        return "a socket";
    return "not a regular file";
}

// Reads what a file that reports size 0 holds (/proc, /sys), up to `limit` bytes.
std::string read_unsized(int fd, const std::filesystem::path& path)
{
    constexpr std::size_t kLimit = std::size_t{1} << 30;
    std::string out;
    char buffer[1 << 16];
    for (;;)
    {
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n < 0)
        {
            if (errno == EINTR)
                continue;
            throw IoError(os_error("read", path));
        }
        if (n == 0)
            return out;
        out.append(buffer, static_cast<std::size_t>(n));
        if (out.size() > kLimit)
            throw IoError("cannot read " + path.string() + ": it grows past 1 GiB while read");
    }
}

} // namespace

namespace
{

// The files this process has read (MappedFile), by device and inode, while protect_inputs().
struct Inputs
{
    std::mutex mutex;
    std::atomic<bool> on{false};
    std::vector<std::pair<std::pair<dev_t, ino_t>, std::string>> files;
};

Inputs& inputs()
{
    static Inputs g;
    return g;
}

void remember_input(const struct stat& st, const std::filesystem::path& path)
{
    Inputs& in = inputs();
    const std::lock_guard lock(in.mutex);
    in.files.push_back({{st.st_dev, st.st_ino}, path.string()});
}

// The input `st` is, or nullptr.
const std::string* input_named(const struct stat& st)
{
    Inputs& in = inputs();
    if (!in.on.load(std::memory_order_relaxed))
        return nullptr;
    const std::lock_guard lock(in.mutex);
    for (const auto& [id, path] : in.files)
        if (id.first == st.st_dev && id.second == st.st_ino)
            return &path;
    return nullptr;
}

} // namespace

MappedFile::MappedFile(const std::filesystem::path& path)
    : path_(path)
{
    // O_NONBLOCK: opening a FIFO without a writer must not hang; it is refused below.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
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
    if (!S_ISREG(st.st_mode))
    {
        ::close(fd);
        throw IoError("cannot read " + path.string() + ": it is " + file_kind(st.st_mode) +
                      ", not a regular file");
    }
    remember_input(st, path);
    size_ = static_cast<std::size_t>(st.st_size);
    // Without the SIGBUS guard (a host that keeps its own handlers) a file that shrinks under a
    // mapping would kill the host: read it instead.
    if (size_ == 0 || !g_guard_installed.load(std::memory_order_acquire))
    {
        try
        {
            copy_ = read_unsized(fd, path);
        }
        catch (...)
        {
            ::close(fd);
            throw;
        }
        data_ = copy_.data();
        size_ = copy_.size();
    }
    else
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
        guard_ = guard_mapping(p, size_);
    }
    ::close(fd);
}

MappedFile::~MappedFile()
{
    if (guard_ >= 0)
        g_guard[static_cast<std::size_t>(guard_)].begin.store(0, std::memory_order_release);
    if (data_ && copy_.empty())
        ::munmap(const_cast<char*>(data_), size_);
}

bool MappedFile::changed() const
{
    return guard_ >= 0 &&
           g_guard[static_cast<std::size_t>(guard_)].changed.load(std::memory_order_acquire);
}

void MappedFile::check_unchanged() const
{
    if (changed())
        throw IoError("cannot read " + path_.string() +
                      ": the file shrank while it was being read (another program is writing "
                      "it?); read it again once it is complete");
}

namespace
{

// The signal cleanup: the live temporary files, in a table the handler can read without locks
// or allocation. A slot's state is 0 (free), 1 (being filled) or 2 (live).
struct TempSlot
{
    std::atomic<int> state{0};
    char path[PATH_MAX];
};
constexpr std::size_t kTempSlots = 64;
std::array<TempSlot, kTempSlots> g_temps;
constexpr std::array<int, 4> kCleanupSignals{SIGINT, SIGTERM, SIGHUP, SIGQUIT};
std::array<struct sigaction, kCleanupSignals.size()> g_previous_actions{};

void on_fatal_signal(int sig)
{
    remove_temporaries();
    for (std::size_t i = 0; i < kCleanupSignals.size(); ++i)
        if (kCleanupSignals[i] == sig)
            ::sigaction(sig, &g_previous_actions[i], nullptr);
    ::raise(sig); // what the signal would have done (delivered once this handler returns)
}

void install_cleanup()
{
    for (std::size_t i = 0; i < kCleanupSignals.size(); ++i)
    {
        struct sigaction previous
        {
        };
        ::sigaction(kCleanupSignals[i], nullptr, &previous);
        g_previous_actions[i] = previous;
        if (previous.sa_handler == SIG_IGN) // nohup: stay ignored
            continue;
        struct sigaction action
        {
        };
        action.sa_handler = on_fatal_signal;
        sigemptyset(&action.sa_mask);
        ::sigaction(kCleanupSignals[i], &action, nullptr);
    }
}

int register_temp(const std::filesystem::path& path)
{
    const std::string& name = path.native();
    if (name.size() >= PATH_MAX)
        return -1;
    for (std::size_t i = 0; i < kTempSlots; ++i)
    {
        int expected = 0;
        if (!g_temps[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel))
            continue;
        std::memcpy(g_temps[i].path, name.c_str(), name.size() + 1);
        g_temps[i].state.store(2, std::memory_order_release);
        return static_cast<int>(i);
    }
    return -1; // more than kTempSlots files written at once: that one goes unguarded
}

void unregister_temp(int slot)
{
    if (slot >= 0)
        g_temps[static_cast<std::size_t>(slot)].state.store(0, std::memory_order_release);
}

// The target a write replaces: symbolic links followed (a dangling one to the file it names).
std::filesystem::path resolve_links(std::filesystem::path target)
{
    for (int hops = 0; hops < 40; ++hops)
    {
        std::error_code ec;
        if (!std::filesystem::is_symlink(std::filesystem::symlink_status(target, ec)))
            return target;
        auto next = std::filesystem::read_symlink(target, ec);
        if (ec)
            return target;
        target = next.is_absolute() ? next : target.parent_path() / next;
    }
    return target; // a loop: the rename will say so
}

// ".NAME.tmp": the start of every temporary name of `target`, NAME cut so that a whole
// temporary name fits in NAME_MAX.
std::string temp_prefix(const std::filesystem::path& target)
{
    constexpr std::size_t kRoom = 255 - 1 - 4 - 24; // '.', ".tmp", "PID_N"
    std::string name = target.filename().string();
    if (name.size() > kRoom)
        name.resize(kRoom);
    return "." + name + ".tmp";
}

// A temporary file of this process's live writers.
bool is_registered(const std::string& path)
{
    for (const TempSlot& slot : g_temps)
        if (slot.state.load(std::memory_order_acquire) == 2 && path == slot.path)
            return true;
    return false;
}

// Removes the temporary files of `target` left by processes that are gone (killed by SIGKILL,
// or a crash): ".NAME.tmpPID_N" whose PID does not run.
void remove_stale_temps(const std::filesystem::path& dir, const std::string& prefix)
{
    std::error_code ec;
    for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0)
            continue;
        const std::size_t underscore = name.find('_', prefix.size());
        if (underscore == std::string::npos || underscore == prefix.size())
            continue;
        long pid = 0;
        bool digits = true;
        for (std::size_t i = prefix.size(); i < underscore && digits; ++i)
        {
            digits = name[i] >= '0' && name[i] <= '9';
            pid = pid * 10 + (name[i] - '0');
            digits = digits && pid < (1L << 30);
        }
        if (!digits)
            continue;
        // This PID's own: stale unless a writer of this process has it (a container's command
        // runs as PID 1 every time, so a killed run's temporary carries our PID).
        const bool stale = pid == ::getpid()
                               ? !is_registered(it->path().native())
                               : ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
        if (stale)
            std::filesystem::remove(it->path(), ec);
    }
}

thread_local CommitGroup* t_group = nullptr;

} // namespace

void remove_temporaries() noexcept
{
    for (TempSlot& slot : g_temps)
        if (slot.state.load(std::memory_order_acquire) == 2)
            ::unlink(slot.path);
}

// With huge pages a `mesh` of 1M points takes a third of the time (docs/PERFORMANCE.md).
void use_huge_pages(char** argv)
{
#ifndef COLORSURF_OWN_ALLOCATOR
    if (const char* off = std::getenv("COLORSURF_HUGE_PAGES"); off && std::strcmp(off, "0") == 0)
        return;
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables && std::strstr(tunables, "glibc.malloc.hugetlb"))
        return; // set already, by the user or by the first run
    std::ifstream mode("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    if (!std::getline(mode, line) || line.find("[madvise]") == std::string::npos)
        return;
    const std::string value =
        tunables ? std::string(tunables) + ":glibc.malloc.hugetlb=1" : "glibc.malloc.hugetlb=1";
    if (setenv("GLIBC_TUNABLES", value.c_str(), 1) != 0)
        return;
    execv("/proc/self/exe", argv);
    // Could not run again: go on as we are, without the tunable.
    if (tunables)
        setenv("GLIBC_TUNABLES", tunables, 1);
    else
        unsetenv("GLIBC_TUNABLES");
#else
    (void)argv; // the sanitizers' allocator is not glibc's
#endif
}

void install_signal_handlers()
{
    static std::once_flag once;
    std::call_once(once,
                   []
                   {
                       install_guard();
                       install_cleanup();
                   });
}

void protect_inputs(bool on)
{
    inputs().on.store(on, std::memory_order_relaxed);
}

AtomicWriter::AtomicWriter(const std::filesystem::path& target)
    : target_(resolve_links(target))
{
    // What the rename would replace, checked before anything is written.
    struct stat existing
    {
    };
    if (::stat(target_.c_str(), &existing) == 0)
    {
        if (S_ISDIR(existing.st_mode))
            throw IoError("cannot write " + target.string() +
                          ": a directory is in its place (nothing was written)");
        if (!S_ISREG(existing.st_mode))
            throw IoError("refusing to replace " + target.string() + ": it is " +
                          file_kind(existing.st_mode) +
                          ", not a regular file (nothing was written)");
        if (const std::string* input = input_named(existing))
            throw IoError("refusing to overwrite the input " + *input + " with " + target.string() +
                          " (write elsewhere, or pass --in-place)");
    }
    static std::atomic<unsigned> counter{0};
    const auto dir = target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
    const std::string prefix = temp_prefix(target_);
    remove_stale_temps(dir, prefix);
    buffer_.resize(1 << 20); // before the file exists: nothing to clean if this throws
    // Registered before it exists: a signal right after the open still finds it. A name taken
    // (a writer of another PID namespace with our PID) moves on to the next.
    for (int attempt = 0;; ++attempt)
    {
        temp_ = dir / (prefix + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        slot_ = register_temp(temp_);
        fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd_ >= 0)
            break;
        const int error = errno;
        unregister_temp(slot_);
        slot_ = -1;
        errno = error;
        if (error != EEXIST || attempt == 100)
            throw IoError(os_error("create a file in", dir) + " (writing " + target.string() + ")");
    }
    struct stat st
    {
    };
    if (::stat(target_.c_str(), &st) == 0 && S_ISREG(st.st_mode))
        ::fchmod(fd_, st.st_mode & 07777); // an existing file keeps its permissions
}

AtomicWriter::~AtomicWriter()
{
    if (fd_ >= 0)
        ::close(fd_);
    if (!committed_)
    {
        ::unlink(temp_.c_str());
        unregister_temp(slot_);
    }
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
    committed_ = true; // from here on the file is the group's or the target's
    if (t_group)
    {
        t_group->finished_.push_back({temp_, target_, slot_});
        return;
    }
    const int rc = ::rename(temp_.c_str(), target_.c_str());
    const int error = errno;
    unregister_temp(slot_);
    if (rc != 0)
    {
        ::unlink(temp_.c_str());
        errno = error;
        throw IoError(os_error("rename the finished file to", target_));
    }
}

CommitGroup::CommitGroup()
{
    if (t_group)
        throw InvalidInput("CommitGroup: groups do not nest");
    t_group = this;
}

CommitGroup::~CommitGroup()
{
    t_group = nullptr;
    if (committed_)
        return;
    for (const Finished& f : finished_)
    {
        ::unlink(f.temp.c_str());
        unregister_temp(f.slot);
    }
}

void CommitGroup::commit()
{
    t_group = nullptr;
    for (std::size_t i = 0; i < finished_.size(); ++i)
    {
        const Finished& f = finished_[i];
        std::error_code ec;
        if (std::filesystem::is_directory(f.target, ec))
            throw IoError("cannot write " + f.target.string() +
                          ": a directory is in its place (nothing was written)");
        for (std::size_t j = 0; j < i; ++j)
            if (finished_[j].target == f.target ||
                std::filesystem::equivalent(finished_[j].target, f.target, ec))
                throw IoError("two outputs of one command name the same file, " +
                              f.target.string() + " (nothing was written)");
    }
    // Each target's folder locked, in one order (no two groups wait for each other): another
    // process's group renames before or after this one's, never between.
    std::vector<std::filesystem::path> folders;
    for (const Finished& f : finished_)
        folders.push_back(f.target.has_parent_path() ? f.target.parent_path()
                                                     : std::filesystem::path("."));
    std::sort(folders.begin(), folders.end());
    folders.erase(std::unique(folders.begin(), folders.end()), folders.end());
    std::vector<int> locks;
    for (const std::filesystem::path& folder : folders)
        if (const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); fd >= 0)
        {
            while (::flock(fd, LOCK_EX) != 0 && errno == EINTR)
            {
            }
            locks.push_back(fd);
        }
    struct Unlock
    {
        std::vector<int>& fds;
        ~Unlock()
        {
            for (const int fd : fds)
                ::close(fd); // releases the lock
        }
    } unlock{locks};
    committed_ = true;
    std::string failed;
    for (const Finished& f : finished_)
    {
        if (failed.empty() && ::rename(f.temp.c_str(), f.target.c_str()) != 0)
            failed = os_error("rename the finished file to", f.target);
        if (!failed.empty())
            ::unlink(f.temp.c_str()); // not renamed: this one and the ones after it
        unregister_temp(f.slot);
    }
    if (!failed.empty())
        throw IoError(failed);
}

void check_not_same_file(const std::filesystem::path& input, const std::filesystem::path& output)
{
    std::error_code ec;
    if (std::filesystem::equivalent(input, output, ec))
        throw IoError("refusing to overwrite the input " + input.string() +
                      " (write elsewhere, or pass --in-place)");
}

} // namespace colorsurf::io
