#include "fragment_program.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cpu_renderer {

void check_program_settings(const program_settings& settings) {
    if (settings.bands < 2 || settings.bands > 256)
        throw std::invalid_argument("bands must be in 2..256, got " + std::to_string(settings.bands));
    if (!(settings.silhouette >= 0.0 && settings.silhouette <= 1.0))
        throw std::invalid_argument("silhouette must be in 0..1 (a threshold on <n, to camera>), got " +
                                    std::to_string(settings.silhouette));
}

interpolator_kind interpolator_from_name(const std::string& name) {
    if (name == "linear") return interpolator_kind::linear;
    if (name == "step") return interpolator_kind::step;
    if (name == "cartoon") return interpolator_kind::cartoon;
    if (name == "posterize") return interpolator_kind::posterize;
    throw std::invalid_argument("unknown interpolator '" + name + "'; expected linear, step, cartoon or posterize");
}

const char* interpolator_name(interpolator_kind kind) {
    switch (kind) {
        case interpolator_kind::linear:
            return "linear";
        case interpolator_kind::step:
            return "step";
        case interpolator_kind::cartoon:
            return "cartoon";
        case interpolator_kind::posterize:
            return "posterize";
    }
    return "?";
}

program_dispatch dispatch_from_name(const std::string& name) {
    if (name == "inlined") return program_dispatch::inlined;
    if (name == "function_pointer") return program_dispatch::function_pointer;
    if (name == "std_function") return program_dispatch::std_function;
    throw std::invalid_argument("unknown dispatch '" + name + "'; expected inlined, function_pointer or std_function");
}

const char* dispatch_name(program_dispatch dispatch) {
    switch (dispatch) {
        case program_dispatch::inlined:
            return "inlined";
        case program_dispatch::function_pointer:
            return "function_pointer";
        case program_dispatch::std_function:
            return "std_function";
    }
    return "?";
}

namespace {
double blend_linear(double p, double q, double t) {
    return (1.0 - t) * p + t * q;
}
double blend_step(double p, double q, double t) {
    return t > 0.5 ? q : p;
}
color fragment_identity(const program_settings&, const color& c, double) {
    return c;
}
color fragment_cartoon(const program_settings& s, const color& c, double facing) {
    return cartoon_color(c, s.bands, s.silhouette, facing);
}
color fragment_posterize(const program_settings& s, const color& c, double) {
    return posterize_color(c, s.bands);
}
}  // namespace

function_pointer_interpolation function_pointer_interpolation::of(const program_settings& settings) {
    function_pointer_interpolation p{blend_linear, fragment_identity, settings};
    if (settings.kind == interpolator_kind::step) p.blend_fn = blend_step;
    if (settings.kind == interpolator_kind::cartoon) p.fragment_fn = fragment_cartoon;
    if (settings.kind == interpolator_kind::posterize) p.fragment_fn = fragment_posterize;
    return p;
}

std_function_interpolation std_function_interpolation::of(const program_settings& settings) {
    const function_pointer_interpolation f = function_pointer_interpolation::of(settings);
    std_function_interpolation p;
    p.blend_fn = f.blend_fn;
    p.fragment_fn = [f](const color& c, double facing) { return f.fragment(c, facing); };
    return p;
}

}  // namespace cpu_renderer
