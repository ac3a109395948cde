#include "bindings.hpp"

namespace cpu_renderer::bindings {

void bind_fragment(nb::module_& m) {
    m.def(
        "interpolate",
        [](const std::string& name, const rgb& c0, const rgb& c1, double alpha, int bands, double silhouette) {
            const fragment_program program = program_from(name, bands, silhouette);
            const color a = to_color(c0), b = to_color(c1);
            color out;
            with_program(program, [&](const auto& p) {
                using P = std::decay_t<decltype(p)>;
                if constexpr (std::is_same_v<P, function_pointer_interpolation> ||
                              std::is_same_v<P, std_function_interpolation>)
                    out = p.fragment(a, 1.0);
                else
                    out = p(a, b, alpha);
            });
            return to_tuple(out);
        },
        "name"_a, "c0"_a, "c1"_a, "alpha"_a, "bands"_a = 4, "silhouette"_a = 0.0,
        "The variant's lab signature: color operator()(c0, c1, alpha).");
    m.def(
        "cartoon_color",
        [](const rgb& c, int bands, double silhouette, double facing) {
            program_from("cartoon", bands, silhouette);  // checks the parameters
            return to_tuple(cartoon_color(to_color(c), bands, silhouette, facing));
        },
        "color"_a, "bands"_a = 4, "silhouette"_a = 0.0, "facing"_a = 1.0,
        "The cartoon's fragment colour: intensity max(r, g, b) quantised into `bands` (each band at its brightest),\n"
        "a quarter of the colour where <n, to camera> = facing < silhouette.");
    m.def(
        "posterize_color",
        [](const rgb& c, int bands) {
            program_from("posterize", bands);  // checks the parameters
            return to_tuple(posterize_color(to_color(c), bands));
        },
        "color"_a, "bands"_a = 4, "Each channel quantised to `bands` levels 0 .. 255.");

    nb::enum_<texture_filter>(m, "TextureFilter", "GL_NEAREST or GL_LINEAR (no mipmaps).")
        .value("NEAREST", texture_filter::nearest)
        .value("LINEAR", texture_filter::linear);
    nb::enum_<texture_wrap>(m, "TextureWrap", "GL_REPEAT or GL_CLAMP_TO_EDGE.")
        .value("REPEAT", texture_wrap::repeat)
        .value("CLAMP_TO_EDGE", texture_wrap::clamp_to_edge);
    nb::enum_<texture_arithmetic>(m, "TextureArithmetic",
                                  "GL's formulas in double (EXACT) or llvmpipe's 8-bit fixed-point sampler (LLVMPIPE).")
        .value("EXACT", texture_arithmetic::exact)
        .value("LLVMPIPE", texture_arithmetic::llvmpipe);
    nb::class_<texture>(m, "Texture", "An RGB texture: v = 0 at the image's bottom row, as GL uploads it.")
        .def(
            "__init__",
            [](texture* self, const texels_in& pixels, texture_filter filter, texture_wrap wrap) {
                const int h = static_cast<int>(pixels.shape(0)), w = static_cast<int>(pixels.shape(1));
                if (pixels.shape(0) == 0 || pixels.shape(1) == 0 || pixels.shape(0) > std::size_t(max_image_side) ||
                    pixels.shape(1) > std::size_t(max_image_side))
                    throw std::invalid_argument("texture: size " + std::to_string(pixels.shape(1)) + "x" +
                                                std::to_string(pixels.shape(0)) + " outside 1.." +
                                                std::to_string(max_image_side));
                image source(w, h);
                std::copy(pixels.data(), pixels.data() + 3 * std::size_t(w) * h, source.data());
                new (self) texture(source, filter, wrap);
            },
            "pixels"_a.noconvert(), "filter"_a = texture_filter::nearest, "wrap"_a = texture_wrap::repeat,
            "A copy of pixels uint8 [H, W, 3] (row 0 at the top of the image).")
        .def_prop_ro("width", &texture::width)
        .def_prop_ro("height", &texture::height)
        .def(
            "sample",
            [](const texture& t, double u, double v, texture_arithmetic arithmetic) {
                return to_tuple(t.sample(u, v, arithmetic));
            },
            "u"_a, "v"_a, "arithmetic"_a = texture_arithmetic::exact, "The filtered texel at (u, v).");

    nb::class_<shading_parameters>(m, "ShadingParameters",
                                   "The lab's shading_parameters(ambient, diffuse, specular, specular_exponent):\n"
                                   "ka, kd scale the material colour; ks scales the light colour in 0..1, so it is\n"
                                   "in colour units (0..255); ns is the specular exponent.")
        .def(
            "__init__",
            [](shading_parameters* self, double ka, double kd, double ks, double ns, bool unit_normals, bool saturate) {
                for (double v : {ka, kd, ks, ns})
                    if (!std::isfinite(v) || v < 0.0)
                        throw std::invalid_argument("shading parameters must be finite and >= 0, got " +
                                                    std::to_string(v));
                new (self) shading_parameters{ka, kd, ks, ns, unit_normals, saturate};
            },
            "ambient"_a, "diffuse"_a, "specular"_a, "specular_exponent"_a, nb::kw_only(), "unit_normals"_a = true,
            "saturate"_a = true,
            "unit_normals=False (normals never normalised) and saturate=False (channels past 255 wrap modulo 256)\n"
            "are two classic mistakes, drawn only for the diagnoses' pictures.")
        .def_ro("ambient", &shading_parameters::ambient)
        .def_ro("diffuse", &shading_parameters::diffuse)
        .def_ro("specular", &shading_parameters::specular)
        .def_ro("specular_exponent", &shading_parameters::specular_exponent)
        .def_ro("unit_normals", &shading_parameters::unit_normals)
        .def_ro("saturate", &shading_parameters::saturate);

    nb::class_<light_parameters>(m, "LightParameters",
                                 "A point light in the camera's frame (the lab's: x right, y down, z forward).")
        .def(
            "__init__",
            [](light_parameters* self, const std::array<double, 3>& position, const rgb& c) {
                new (self) light_parameters{to_v3(position), to_color(c)};
            },
            "position"_a, "color"_a = rgb{255, 255, 255})
        .def_prop_ro("position", [](const light_parameters& l) { return from_v3(l.light_position); })
        .def_prop_ro("color", [](const light_parameters& l) { return to_tuple(l.light_color); });

    m.def(
        "shading",
        [](const std::array<double, 3>& p, const std::array<double, 3>& n, const std::array<double, 3>& to_camera,
           const rgb& c, const shading_parameters& sha, const light_parameters& light) {
            const shaded_color s = shading(to_v3(p), to_v3(n), to_v3(to_camera), to_color(c), sha, light);
            return std::make_tuple(s.r, s.g, s.b);
        },
        "position"_a, "normal"_a, "to_camera"_a, "color"_a, "shading"_a, "light"_a,
        "The lab's Gouraud colour of one vertex (question 8), channels in 0..255, not rounded.");
}

}  // namespace cpu_renderer::bindings
