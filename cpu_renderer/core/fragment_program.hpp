// Programmable interpolation (the lab's part 6): the colour interpolation and the per-fragment colour
// transform as a class handed to the rasterizers as a template parameter, so that each variant is compiled
// into the pixel loops with no indirect call per pixel. The set is fixed at build time (interpolator_kind);
// a function-pointer and a std::function wrapper of the same variants exist to measure what the template buys.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

#include "color.hpp"

namespace cpu_renderer {

struct fragment_attributes;

// linear: the lab's interpolate_linear (the default). step: the lab's `alpha > 0.5 ? c1 : c0` at each of the
// successive interpolations (along a line; along the edges, then down the column of the incremental fill).
// cartoon: the interpolated (shaded) colour's intensity quantised into bands, with an optional dark band at the
// silhouette. posterize: each channel quantised to `bands` levels.
enum class interpolator_kind { linear, step, cartoon, posterize };
// How the rasterizer reaches the variant: inlined (the template), or through a pointer per call.
enum class program_dispatch { inlined, function_pointer, std_function };

struct program_settings {
    interpolator_kind kind = interpolator_kind::linear;
    int bands = 4;            // cartoon, posterize: 2..256
    double silhouette = 0.0;  // cartoon: fragments with <n, to camera> below this take the dark band (0: none)
    program_dispatch dispatch = program_dispatch::inlined;
};

// Throws std::invalid_argument naming the parameter out of range.
void check_program_settings(const program_settings& settings);
interpolator_kind interpolator_from_name(const std::string& name);  // throws, listing the names
const char* interpolator_name(interpolator_kind kind);
program_dispatch dispatch_from_name(const std::string& name);  // throws, listing the names
const char* dispatch_name(program_dispatch dispatch);

// The per-fragment transforms, shared by the variants and their pointer wrappers (inline, so that the template
// variants compile them into the pixel loops). `facing` is the interpolated <n, to camera> (1 where the geometry
// has no normals). Integer arithmetic throughout, so that GLSL, which receives the same integer colour,
// reproduces it exactly: a quotient c * level / intensity of integers below 2^16 is never within float rounding
// of a .5 it does not hit.
inline color cartoon_color(const color& c, int bands, double silhouette, double facing) {
    if (silhouette > 0.0 && facing < silhouette)
        return {std::uint8_t(c.r / 4), std::uint8_t(c.g / 4), std::uint8_t(c.b / 4)};
    const int intensity = std::max({int(c.r), int(c.g), int(c.b)});
    if (intensity == 0) return c;
    const int band = std::min(bands - 1, intensity * bands / 256);
    const int level = 255 * (band + 1) / bands;  // the brightest intensity of the band
    const auto scaled = [&](int channel) {
        return static_cast<std::uint8_t>(std::floor(double(channel) * level / intensity + 0.5));
    };
    return {scaled(c.r), scaled(c.g), scaled(c.b)};
}

inline color posterize_color(const color& c, int bands) {
    const auto level = [&](int channel) {
        return static_cast<std::uint8_t>(255 * (channel * bands / 256) / (bands - 1));
    };
    return {level(c.r), level(c.g), level(c.b)};
}

// Every variant has: `blend(p, q, t)`, one channel of the successive interpolations (in the `scalar` knob's type
// S), `fragment(c, facing)`, the colour written for a fragment whose interpolated colour is c, and the lab's
// signature `operator()(c0, c1, alpha)`. `successive_only`: the variant is defined by the successive
// interpolations, so the rasterizer draws its triangles by the incremental fill. `uses_facing`: fragment() reads
// its `facing` argument, so the rasterizer interpolates the rim varying for it.
struct linear_interpolation {
    static constexpr bool successive_only = false;
    static constexpr bool uses_facing = false;
    template <typename S>
    S blend(S p, S q, S t) const {
        return (S(1) - t) * p + t * q;
    }
    color fragment(const color& c, double) const { return c; }
    color operator()(const color& c0, const color& c1, double alpha) const {
        return color::interpolate_linear(c0, c1, alpha);
    }
};

struct step_interpolation {
    static constexpr bool successive_only = true;
    static constexpr bool uses_facing = false;
    template <typename S>
    S blend(S p, S q, S t) const {
        return t > S(0.5) ? q : p;
    }
    color fragment(const color& c, double) const { return c; }
    color operator()(const color& c0, const color& c1, double alpha) const { return alpha > 0.5 ? c1 : c0; }
};

struct cartoon_interpolation : linear_interpolation {
    static constexpr bool uses_facing = true;
    int bands = 4;
    double silhouette = 0.0;
    color fragment(const color& c, double facing) const { return cartoon_color(c, bands, silhouette, facing); }
    color operator()(const color& c0, const color& c1, double alpha) const {
        return fragment(color::interpolate_linear(c0, c1, alpha), 1.0);
    }
};

struct posterize_interpolation : linear_interpolation {
    int bands = 4;
    color fragment(const color& c, double) const { return posterize_color(c, bands); }
    color operator()(const color& c0, const color& c1, double alpha) const {
        return fragment(color::interpolate_linear(c0, c1, alpha), 1.0);
    }
};

// The same variants reached through function pointers: one indirect call per channel blend and per fragment.
struct function_pointer_interpolation {
    static constexpr bool successive_only = false;  // the rasterizer forces the incremental fill for step itself
    static constexpr bool uses_facing = true;
    double (*blend_fn)(double, double, double);
    color (*fragment_fn)(const program_settings&, const color&, double);
    program_settings settings;
    template <typename S>
    S blend(S p, S q, S t) const {
        return static_cast<S>(blend_fn(p, q, t));
    }
    color fragment(const color& c, double facing) const { return fragment_fn(settings, c, facing); }
    static function_pointer_interpolation of(const program_settings& settings);
};

// And through std::function.
struct std_function_interpolation {
    static constexpr bool successive_only = false;
    static constexpr bool uses_facing = true;
    std::function<double(double, double, double)> blend_fn;
    std::function<color(const color&, double)> fragment_fn;
    template <typename S>
    S blend(S p, S q, S t) const {
        return static_cast<S>(blend_fn(p, q, t));
    }
    color fragment(const color& c, double facing) const { return fragment_fn(c, facing); }
    static std_function_interpolation of(const program_settings& settings);
};

// A program ready to draw with: its settings, checked, and its pointer wrappers, made once (not per primitive).
struct fragment_program {
    program_settings settings;
    function_pointer_interpolation function_pointer;
    std_function_interpolation std_function;

    explicit fragment_program(const program_settings& s = {})
        : settings((check_program_settings(s), s)),
          function_pointer(function_pointer_interpolation::of(s)),
          std_function(std_function_interpolation::of(s)) {}
};

// Calls f with the variant object the program names: the one switch per primitive, outside the pixel loops.
template <typename F>
void with_program(const fragment_program& program, F&& f) {
    const program_settings& settings = program.settings;
    switch (settings.dispatch) {
        case program_dispatch::function_pointer:
            f(program.function_pointer);
            return;
        case program_dispatch::std_function:
            f(program.std_function);
            return;
        case program_dispatch::inlined:
            break;
    }
    switch (settings.kind) {
        case interpolator_kind::linear:
            f(linear_interpolation{});
            return;
        case interpolator_kind::step:
            f(step_interpolation{});
            return;
        case interpolator_kind::cartoon: {
            cartoon_interpolation p;
            p.bands = settings.bands;
            p.silhouette = settings.silhouette;
            f(p);
            return;
        }
        case interpolator_kind::posterize: {
            posterize_interpolation p;
            p.bands = settings.bands;
            f(p);
            return;
        }
    }
}

}  // namespace cpu_renderer
