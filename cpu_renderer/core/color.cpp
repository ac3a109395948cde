#include "color.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cpu_renderer {

namespace {
void check_channel(const char* name, int value) {
    if (value < 0 || value > 255) {
        throw std::invalid_argument(std::string("color channel ") + name + "=" + std::to_string(value) +
                                    " is outside 0..255");
    }
}
}  // namespace

color color::from_ints(int r, int g, int b) {
    check_channel("r", r);
    check_channel("g", g);
    check_channel("b", b);
    return {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b)};
}

color color::interpolate_linear(const color& c0, const color& c1, double alpha) {
    const double a = std::isnan(alpha) ? 0.0 : std::fmin(1.0, std::fmax(0.0, alpha));
    const auto mix = [a](std::uint8_t v0, std::uint8_t v1) { return to_channel((1.0 - a) * v0 + a * v1); };
    return {mix(c0.r, c1.r), mix(c0.g, c1.g), mix(c0.b, c1.b)};
}

}  // namespace cpu_renderer
