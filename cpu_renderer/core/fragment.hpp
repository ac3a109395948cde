// The fragment stage: the lab's lighting model (lab 5.3, question 8), evaluated per vertex (Gouraud) or per
// fragment; the programmable interpolation (fragment_program.hpp, lab part 6) and the texture (texture.hpp).
#pragma once

#include <memory>

#include "color.hpp"
#include "math.hpp"
#include "texture.hpp"
#include "varyings.hpp"

namespace cpu_renderer {

// The lab's four numbers, shading_parameters(ambient, diffuse, specular, specular_exponent):
// ka and kd scale the material colour c; ks scales the light colour cL taken in 0..1, so it is in colour
// units (the lab's main uses ks = 300: a highlight that saturates); ns is the specular exponent.
struct shading_parameters {
    double ambient = 0.2;
    double diffuse = 0.8;
    double specular = 0.0;
    double specular_exponent = 1.0;
    // Two classic mistakes, for the pictures the diagnoses compare a failing renderer with (crosscheck.hypotheses)
    // and never in a mode: the lighting's normals used as they come (never normalised), and a channel past 255
    // stored in 8 bits (modulo 256) instead of clamped.
    bool unit_normals = true;
    bool saturate = true;
};

// The light: a point at `light_position` in the camera's frame (the lab's frame: the camera at the origin
// looking along +z, x right, y down), of colour `light_color`.
struct light_parameters {
    v3 light_position{0.0, 0.0, 0.0};
    color light_color{255, 255, 255};
};

// Channel values in 0..255, not yet rounded: the colour varyings of the fragment stage.
struct shaded_color {
    double r = 0.0, g = 0.0, b = 0.0;
};

// I = ka c + kd max(0, <n, uL>) c + ks max(0, <s, t>)^ns cL, each channel clamped to 0..255, where p and n
// are the vertex position and unit normal in the camera's frame, uL the unit vector from p to the light, s
// uL mirrored about n and t the unit vector from p to the camera (`to_camera`). A zero normal gives ambient
// only; pow(0, 0) is 1.
shaded_color shading(const v3& p, const v3& n, const v3& to_camera, const color& c, const shading_parameters& sha,
                     const light_parameters& light);
// Its two scalar steps, for a vertex stage that computes the rest in SIMD lanes: the specular factor
// max(0, <s, t>)^ns of `reflected` = max(0, <s, t>), and one channel of the colour from its terms.
double specular_term(double reflected, const shading_parameters& sha);
double shaded_channel(double material, double diffuse, double specular, double light_channel,
                      const shading_parameters& sha);

// The fragment stage's colour of a fragment (GL spec 15.2, the fragment shader's output): its interpolated colour,
// or with per-fragment lighting the lab's model evaluated at its interpolated normal and position; then modulated
// by the texture (GL_MODULATE on 8-bit values, GL 2.1 spec table 3.22: texel x colour / 255, rounded).
struct fragment_shader {
    bool per_fragment_lighting = false;
    shading_parameters sha{};
    light_parameters light{};
    bool orthographic = false;  // the direction to the camera is the view axis, not -position
    std::shared_ptr<const texture> tex;
    texture_arithmetic arithmetic = texture_arithmetic::exact;

    color shade(const fragment_attributes& f) const;
    // The same with the lighting and the texture chosen at compile time (the rasterizer's specialised loops): the
    // fragment needs only the varyings these read (colour; normal and position when Lit; u, v when Textured).
    template <bool Lit, bool Textured>
    color shade_as(const fragment_attributes& f) const;
};

template <bool Lit, bool Textured>
color fragment_shader::shade_as(const fragment_attributes& f) const {
    color c{to_channel(f[varying::red]), to_channel(f[varying::green]), to_channel(f[varying::blue])};
    if constexpr (Lit) {
        const v3 position{f[varying::position_x], f[varying::position_y], f[varying::position_z]};
        const v3 interpolated{f[varying::normal_x], f[varying::normal_y], f[varying::normal_z]};
        const v3 normal = sha.unit_normals ? interpolated.normalized() : interpolated;
        const v3 to_camera = orthographic ? v3{0.0, 0.0, -1.0} : (-position).normalized();
        const shaded_color s = shading(position, normal, to_camera, c, sha, light);
        c = {to_channel(s.r), to_channel(s.g), to_channel(s.b)};
    }
    if constexpr (Textured) {
        const color t = tex->sample(f[varying::tex_u], f[varying::tex_v], arithmetic);
        const auto modulate = [](int texel, int channel) { return to_channel(texel * channel / 255.0); };
        c = {modulate(t.r, c.r), modulate(t.g, c.g), modulate(t.b, c.b)};
    }
    return c;
}

}  // namespace cpu_renderer
