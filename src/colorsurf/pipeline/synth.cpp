// SPDX-License-Identifier: MIT
#include "colorsurf/pipeline/synth.h"

#include "colorsurf/pipeline/report.h"

namespace colorsurf::pipeline
{

synth::SynthParams sample_scan_params()
{
    return {.object = synth::SynthObject::Vase,
            .mode = ScanMode::Rotating,
            .lines = 240,
            .points_per_line = 500,
            .size = 100.0,
            .noise = 0.02,
            .spike_rate = 0.002,
            .platform = true,
            .broken_lines = 4,
            .seed = 2026};
}

synth::SynthResult sample_scan()
{
    return synth::synthesize(sample_scan_params());
}

nlohmann::json to_json(const synth::SynthParams& p, const synth::SynthTruth& truth)
{
    auto indices = [](const Mask& m)
    {
        std::vector<std::size_t> out;
        for (std::size_t i = 0; i < m.size(); ++i)
            if (m[i])
                out.push_back(i);
        return out;
    };
    return {{"params",
             {{"object", std::string(synth::to_string(p.object))},
              {"mode", std::string(to_string(p.mode))},
              {"lines", p.lines},
              {"points_per_line", p.points_per_line},
              {"size", p.size},
              {"noise", p.noise},
              {"spike_rate", p.spike_rate},
              {"spike_height", p.spike_height},
              {"platform", p.platform},
              {"broken_lines", p.broken_lines},
              {"seed", p.seed}}},
            {"spacing", truth.spacing},
            {"spikes", indices(truth.spike)},
            {"platform", indices(truth.platform)},
            {"broken_lines", truth.broken_lines}};
}

nlohmann::json to_json(const synth::DepthFrameParams& p, const synth::SynthTruth& truth)
{
    nlohmann::json spikes = nlohmann::json::array();
    for (std::size_t i = 0; i < truth.spike.size(); ++i)
        if (truth.spike[i])
            spikes.push_back(i);
    return {{"params",
             {{"mode", "depth"},
              {"width", p.width},
              {"height", p.height},
              {"fov_deg", p.fov_deg},
              {"focal_length", synth::depth_frame_focal_length(p)},
              {"noise", p.noise},
              {"noise_correlation", p.noise_correlation},
              {"quantization", p.quantization},
              {"dropouts", p.dropouts},
              {"spike_rate", p.spike_rate},
              {"shadow", p.shadow},
              {"seed", p.seed}}},
            {"spacing", truth.spacing},
            {"spikes", std::move(spikes)},
            {"platform", nlohmann::json::array()},
            {"broken_lines", truth.broken_lines}};
}

Synthesized synthesize(const SynthParams& params)
{
    auto [result, ms] = timed([&] { return synth::synthesize(params); });
    return {std::move(result.cloud), to_json(params, result.truth), ms};
}

Synthesized synthesize(const DepthFrameParams& params)
{
    auto [result, ms] = timed([&] { return synth::synthesize_depth_frame(params); });
    return {std::move(result.cloud), to_json(params, result.truth), ms};
}

} // namespace colorsurf::pipeline
