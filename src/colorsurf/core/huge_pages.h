// SPDX-License-Identifier: MIT
// An allocator for an algorithm's big working buffers (a decimation's quadrics, face lists and
// candidate lists): blocks of 4 MiB and more on transparent huge pages, asked for by madvise.
// On the VMs this project runs on, the first touch of a 4 KiB page costs about 5 µs: a process
// that builds a 1M-vertex mesh and decimates it once took 169k page faults, 67k with this
// allocator, and its decimation 2.6 s, 1.8-2.1 s with it; a 2 MiB page is one fault for 512.
// The CLI gets huge pages for every block through glibc's tunable (cli/main.cpp); this is for
// the library's callers, whose process may not have it. Smaller blocks come from operator new.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace colorsurf
{

template <class T>
struct HugePageAllocator
{
    using value_type = T;
    static constexpr std::size_t kPage = std::size_t(2) << 20;  // a huge page
    static constexpr std::size_t kLarge = std::size_t(4) << 20; // the smallest block on them
    // (A smaller block of an over-aligned T comes from the aligned operator new.)
    static constexpr bool kOverAligned = alignof(T) > __STDCPP_DEFAULT_NEW_ALIGNMENT__;

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) noexcept
    {
    }

    T* allocate(std::size_t n)
    {
        if (n > (std::size_t(PTRDIFF_MAX) - kPage) / sizeof(T)) // (so that rounded() fits)
            throw std::bad_array_new_length();
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kLarge)
        {
            if constexpr (kOverAligned)
                return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T))));
            else
                return static_cast<T*>(::operator new(bytes));
        }
        const std::size_t size = rounded(bytes);
        void* p = std::aligned_alloc(kPage, size);
        if (p == nullptr)
            throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
        ::madvise(p, size, MADV_HUGEPAGE); // a hint: without huge pages, plain pages
#endif
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept
    {
        if (n * sizeof(T) >= kLarge)
            std::free(p);
        else if constexpr (kOverAligned)
            ::operator delete(p, std::align_val_t(alignof(T)));
        else
            ::operator delete(p);
    }

    template <class U>
    bool operator==(const HugePageAllocator<U>&) const noexcept
    {
        return true;
    }

private:
    static std::size_t rounded(std::size_t bytes)
    {
        return (bytes + kPage - 1) / kPage * kPage;
    }
};

} // namespace colorsurf
