// SPDX-License-Identifier: MIT
// Distinct integer grid cells numbered in first-seen order: the spatial hash that voxel
// downsampling and the component grid share.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace colorsurf
{

using Cell = std::array<std::int64_t, 3>;

/// A well-mixed 64-bit hash of a cell (Teschner et al. 2003 primes, then mixed once more so that
/// the low bits, the table index, see every coordinate).
inline std::uint64_t cell_hash(const Cell& c)
{
    std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 73'856'093u ^
                      static_cast<std::uint64_t>(c[1]) * 19'349'663u ^
                      static_cast<std::uint64_t>(c[2]) * 83'492'791u;
    h ^= h >> 29;
    h *= 0xbf58'476d'1ce4'e5b9ull;
    return h ^ (h >> 32);
}

/// Distinct cells in first-seen order: an open-addressing table with the cell inline (one cache
/// miss per probe), grown at half load. Scan lines visit a cell several times in a row, so the
/// last cell is remembered and most points need no probe at all.
class CellIndex
{
public:
    /// Room for about n distinct cells without growing.
    void reserve(std::size_t n)
    {
        if (2 * n > slots_.size())
            rehash(std::bit_ceil(std::max<std::size_t>(1024, 2 * n)));
        cells.reserve(n);
    }

    /// The id of cell c (its index in `cells`), added if new.
    std::uint32_t insert(const Cell& c)
    {
        if (!cells.empty() && c == cells[last_])
            return last_;
        if (2 * (cells.size() + 1) > slots_.size())
            rehash(std::max<std::size_t>(1024, 2 * slots_.size()));
        std::size_t slot = cell_hash(c) & (slots_.size() - 1);
        while (slots_[slot].id != kEmpty)
        {
            if (slots_[slot].cell == c)
                return last_ = slots_[slot].id;
            slot = (slot + 1) & (slots_.size() - 1);
        }
        slots_[slot] = {c, static_cast<std::uint32_t>(cells.size())};
        cells.push_back(c);
        return last_ = slots_[slot].id;
    }

    std::size_t size() const { return cells.size(); }

    std::vector<Cell> cells; ///< by id

private:
    static constexpr std::uint32_t kEmpty = 0xffff'ffffu;
    struct Slot
    {
        Cell cell{};
        std::uint32_t id = kEmpty;
    };

    void rehash(std::size_t capacity)
    {
        std::vector<Slot> old(capacity);
        old.swap(slots_);
        for (const Slot& s : old)
        {
            if (s.id == kEmpty)
                continue;
            std::size_t slot = cell_hash(s.cell) & (slots_.size() - 1);
            while (slots_[slot].id != kEmpty)
                slot = (slot + 1) & (slots_.size() - 1);
            slots_[slot] = s;
        }
    }

    std::vector<Slot> slots_;
    std::uint32_t last_ = 0;
};

} // namespace colorsurf
