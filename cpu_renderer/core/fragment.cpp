#include "fragment.hpp"

#include <algorithm>
#include <cmath>

#include "interpolate.hpp"

namespace cpu_renderer {

double specular_term(double reflected, const shading_parameters& sha) {
    // pow(+0, y) is +0 for every y > 0 (C99 F.9.4.4): the part of a mesh that reflects the light away from the camera
    // skips libm's pow, 72 instructions a call (max returns +0, never -0, for a base of -0 or NaN).
    return reflected == 0.0 && sha.specular_exponent > 0.0 ? 0.0 : std::pow(reflected, sha.specular_exponent);
}

double shaded_channel(double material, double diffuse, double specular, double light_channel,
                      const shading_parameters& sha) {
    const double value =
        sha.ambient * material + sha.diffuse * diffuse * material + sha.specular * specular * (light_channel / 255.0);
    if (std::isnan(value)) return 0.0;
    if (!sha.saturate && std::rint(value) > 255.0) return std::fmod(std::rint(value), 256.0);
    return std::clamp(value, 0.0, 255.0);
}

shaded_color shading(const v3& p, const v3& n, const v3& to_camera, const color& c, const shading_parameters& sha,
                     const light_parameters& light) {
    const v3 u_light = (light.light_position - p).normalized();
    const v3 s = n * (2.0 * n.dot(u_light)) - u_light;  // uL mirrored about the normal
    const double diffuse = std::max(0.0, n.dot(u_light));
    const double specular = specular_term(std::max(0.0, s.dot(to_camera)), sha);
    const auto channel = [&](double material, double light_channel) {
        return shaded_channel(material, diffuse, specular, light_channel, sha);
    };
    return {channel(c.r, light.light_color.r), channel(c.g, light.light_color.g), channel(c.b, light.light_color.b)};
}

color fragment_shader::shade(const fragment_attributes& f) const {
    if (per_fragment_lighting) return tex != nullptr ? shade_as<true, true>(f) : shade_as<true, false>(f);
    return tex != nullptr ? shade_as<false, true>(f) : shade_as<false, false>(f);
}

}  // namespace cpu_renderer
