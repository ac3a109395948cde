// color: an (r, g, b) triple of integers in 0..255, as in the lab (2.2.4).
#pragma once

#include <cmath>
#include <cstdint>

namespace cpu_renderer {

struct color {
    std::uint8_t r = 0;
    std::uint8_t g = 0;
    std::uint8_t b = 0;

    constexpr color() = default;
    constexpr color(std::uint8_t r_, std::uint8_t g_, std::uint8_t b_) : r(r_), g(g_), b(b_) {}

    // Checked construction from ints: throws std::invalid_argument naming the channel outside 0..255.
    static color from_ints(int r, int g, int b);

    // (1 - alpha) * c0 + alpha * c1 per channel, alpha clamped to [0, 1], rounded to the nearest integer
    // (OpenGL's conversion of a float to an 8-bit normalised value rounds to nearest too).
    static color interpolate_linear(const color& c0, const color& c1, double alpha);

    constexpr bool operator==(const color& o) const { return r == o.r && g == o.g && b == o.b; }
    constexpr bool operator!=(const color& o) const { return !(*this == o); }
};

// Rounds a channel value to the nearest integer and clamps it to 0..255 (NaN becomes 0). Inline: every fragment
// calls it.
inline std::uint8_t to_channel(double value) {
    if (!(value > 0.0)) return 0;  // also catches NaN
    if (value >= 255.0) return 255;
    // floor(value + 1/2): the sum is positive here, where truncation is the floor (and far cheaper without SSE4.1).
    return static_cast<std::uint8_t>(static_cast<int>(value + 0.5));
}

}  // namespace cpu_renderer
