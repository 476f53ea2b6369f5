#pragma once
/// @file sim/sensor.hpp
/// The camera's sensor model: a slow exposure drift with a little per-frame jitter, a slight
/// separable blur whose strength varies per frame, additive noise, and 8-bit quantisation.
/// Noise comes from an Rng seeded per frame and camera, so any frame can be rendered alone and
/// gives the same bytes.

#include <mlpslam/random.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace mlpslam::sim {

/// Sensor settings.
struct SensorConfig {
    double noise_sigma = 2.0;          ///< grey levels (triangular noise of this standard deviation)
    double exposure_amplitude = 0.08;  ///< relative amplitude of the slow exposure drift
    double exposure_jitter = 0.01;     ///< relative per-frame exposure jitter
    double blur_min = 0.10, blur_max = 0.22;  ///< side weight k of the [k, 1 - 2k, k] blur kernel
    double right_gain = 0.985;         ///< the right camera's gain relative to the left
};

/// Per-frame sensor parameters.
struct FrameExposure {
    double gain = 1.0;
    double blur = 0.15;
};

/// The sensor parameters of frame `frame` (10 Hz) for a sequence seeded with `seed`.
[[nodiscard]] inline FrameExposure frame_exposure(const SensorConfig& c, std::uint64_t seed, std::size_t frame) noexcept {
    Rng phases(seed ^ 0xe7905e11ULL);
    const double p1 = phases.uniform(0, 6.283), p2 = phases.uniform(0, 6.283);
    Rng r(seed * 0x9e3779b97f4a7c15ULL + frame * 0xbf58476d1ce4e5b9ULL + 1);
    const double t = 0.1 * static_cast<double>(frame);
    FrameExposure e;
    e.gain = 1.0 + c.exposure_amplitude * (0.7 * std::sin(2 * std::numbers::pi * t / 7.3 + p1) +
                                           0.3 * std::sin(2 * std::numbers::pi * t / 2.9 + p2)) +
             c.exposure_jitter * r.uniform(-1, 1);
    e.blur = r.uniform(c.blur_min, c.blur_max);
    return e;
}

/// Turns radiance into an 8-bit image: blur, gain, noise, rounding and clamping.
class SensorModel {
public:
    explicit SensorModel(SensorConfig config = {}) : config_(config) {}

    [[nodiscard]] const SensorConfig& config() const noexcept { return config_; }

    /// Exposes `radiance` (w x h) with `gain` and blur weight `blur`, noise from `noise_rng`, into `out`.
    void expose(const std::vector<float>& radiance, int w, int h, double gain, double blur, Rng& noise_rng,
                std::vector<std::uint8_t>& out) {
        const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
        tmp_.resize(n), out.resize(n);
        const float k = static_cast<float>(blur), c = 1.0f - 2.0f * k;
        for (int y = 0; y < h; ++y) {  // horizontal pass, borders replicated
            const float* in = radiance.data() + static_cast<std::size_t>(y) * w;
            float* o = tmp_.data() + static_cast<std::size_t>(y) * w;
            o[0] = c * in[0] + k * (in[0] + in[std::min(1, w - 1)]);
            for (int x = 1; x + 1 < w; ++x) o[x] = c * in[x] + k * (in[x - 1] + in[x + 1]);
            if (w > 1) o[w - 1] = c * in[w - 1] + k * (in[w - 2] + in[w - 1]);
        }
        const float g = static_cast<float>(gain);
        const float scale = static_cast<float>(config_.noise_sigma / 104.5);  // sd of a sum of two uniform bytes
        std::uint64_t bits = 0;
        int left = 0;
        for (int y = 0; y < h; ++y) {  // vertical pass, gain, noise, quantisation
            const float* up = tmp_.data() + static_cast<std::size_t>(std::max(0, y - 1)) * w;
            const float* mid = tmp_.data() + static_cast<std::size_t>(y) * w;
            const float* down = tmp_.data() + static_cast<std::size_t>(std::min(h - 1, y + 1)) * w;
            std::uint8_t* o = out.data() + static_cast<std::size_t>(y) * w;
            for (int x = 0; x < w; ++x) {
                if (left == 0) bits = noise_rng.next(), left = 4;
                const int noise = static_cast<int>(bits & 0xff) + static_cast<int>((bits >> 8) & 0xff) - 255;
                bits >>= 16, --left;
                const float v = g * (c * mid[x] + k * (up[x] + down[x])) + scale * static_cast<float>(noise);
                o[x] = static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f));
            }
        }
    }

private:
    SensorConfig config_;
    std::vector<float> tmp_;
};

}  // namespace mlpslam::sim
