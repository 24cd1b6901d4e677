// SPDX-License-Identifier: MIT
#include "colorsurf/scan/spacing.h"

#include <algorithm>
#include <vector>

namespace colorsurf::scan
{

double median_spacing(const ScanCloud& cloud)
{
    constexpr std::size_t kMaxSamples = 200'000;
    const std::size_t stride = std::max<std::size_t>(1, cloud.size() / kMaxSamples);
    std::vector<float> gaps;
    gaps.reserve(std::min(cloud.size(), kMaxSamples + cloud.line_count()));
    for (std::size_t k = 0; k < cloud.line_count(); ++k)
    {
        const auto [begin, end] = cloud.line_range(k);
        for (std::size_t i = begin + 1; i < end; i += stride)
            gaps.push_back((cloud.positions[i] - cloud.positions[i - 1]).norm());
    }
    if (gaps.empty())
        return 0.0;
    const auto mid = gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2);
    std::nth_element(gaps.begin(), mid, gaps.end());
    return *mid;
}

} // namespace colorsurf::scan
