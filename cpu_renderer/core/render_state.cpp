#include "render_state.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cpu_renderer {

void check_subpixel_bits(int bits) {
    if (bits < 0 || bits > 16)
        throw std::invalid_argument("subpixel_bits must be in 0..16, got " + std::to_string(bits));
}

void check_depth_far(double far, const char* who) {
    if (!(far > 0.0) || !std::isfinite(far))
        throw std::invalid_argument(std::string(who) + ": far must be positive and finite, got " + std::to_string(far));
}

void render_state::validate() const {
    check_subpixel_bits(subpixel_bits);
    check_depth_far(far, "render_state");
    check_program_settings(program);
}

}  // namespace cpu_renderer
