#include "bindings.hpp"

namespace cpu_renderer::bindings {

void bind_drawable(nb::module_& m) {
    nb::enum_<simd_level>(m, "SimdLevel",
                          "The instructions the Gouraud fill runs on; every level draws the same pixels bit for bit.")
        .value("scalar", simd_level::scalar, "One fragment at a time (the reference).")
        .value("sse2", simd_level::sse2, "Eight fragments per step in SSE2 (every x86-64 CPU).")
        .value("avx2", simd_level::avx2, "Eight fragments per step in AVX2, where the CPU has it (not the default).");
    m.def("best_simd_level", &best_simd_level, "The widest SimdLevel this CPU runs.");
    m.def("default_simd_level", &default_simd_level,
          "A new image's SimdLevel: the environment's CPU_RENDERER_SIMD (scalar, sse2 or avx2), else sse2 (avx2\n"
          "slowed a mesh of small faces on a Xeon); ValueError for another value or a level this CPU lacks.");

    nb::class_<image_drawable, image>(m, "ImageDrawable",
                                      "An image the lab's lines and triangles are drawn into (lab 2.2.6).")
        .def(nb::init<int, int>(), "width"_a, "height"_a)
        .def(nb::init<int>(), "side"_a, "A square image, as the lab's image_drawable im(50).")
        .def(
            "line",
            [](image_drawable& im, const point& u0, const point& u1, const rgb& c) {
                const color cc = to_color(c);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.line(to_p2d(u0), to_p2d(u1), cc);
            },
            "u0"_a, "u1"_a, "color"_a, "A Bresenham segment of one colour, both endpoints drawn.")
        .def(
            "line",
            [](image_drawable& im, const point& u0, const point& u1, const rgb& c0, const rgb& c1) {
                const color a = to_color(c0), b = to_color(c1);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.line(to_p2d(u0), to_p2d(u1), a, b);
            },
            "u0"_a, "u1"_a, "c0"_a, "c1"_a, "A Bresenham segment, colour interpolated linearly by alpha.")
        .def(
            "triangle",
            [](image_drawable& im, const point& u0, const point& u1, const point& u2, const rgb& c) {
                const color cc = to_color(c);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), cc);
            },
            "u0"_a, "u1"_a, "u2"_a, "color"_a, "A triangle filled by column scanline between its Bresenham edges.")
        .def(
            "triangle",
            [](image_drawable& im, const point& u0, const point& u1, const point& u2, const rgb& c0, const rgb& c1,
               const rgb& c2, triangle_fill fill) {
                const color a = to_color(c0), b = to_color(c1), c = to_color(c2);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), a, b, c, fill);
            },
            "u0"_a, "u1"_a, "u2"_a, "c0"_a, "c1"_a, "c2"_a, "fill"_a = triangle_fill::barycentric,
            "A triangle with per-vertex colours, interpolated barycentrically or incrementally.")
        .def(
            "lines",
            [](image_drawable& im, const line_xy& xy, const line_rgb& colors) {
                check_batch(xy.shape(0), colors.shape(0), "lines");
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.lines(xy.data(), colors.data(), xy.shape(0));
            },
            "xy"_a.noconvert(), "colors"_a.noconvert(), "Draws n segments: xy int32 [n, 2, 2], colors uint8 [n, 2, 3].")
        .def(
            "triangles",
            [](image_drawable& im, const triangle_xy& xy, const triangle_rgb& colors, triangle_fill fill) {
                check_batch(xy.shape(0), colors.shape(0), "triangles");
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.triangles(xy.data(), colors.data(), xy.shape(0), fill);
            },
            "xy"_a.noconvert(), "colors"_a.noconvert(), "fill"_a,
            "Draws n triangles: xy int32 [n, 3, 2], colors uint8 [n, 3, 3].")
        .def_prop_ro(
            "primitive_ids",
            [](image_drawable& im) {
                return ids_view(im.primitive_ids(), {std::size_t(im.height()), std::size_t(im.width())}, nb::handle());
            },
            nb::rv_policy::reference_internal, "The primitive id of each pixel, int32 [H, W], -1 where empty.")
        .def_prop_ro("next_primitive_id", &image_drawable::next_primitive_id)
        .def(
            "triangle_window",
            [](image_drawable& im, const std::array<std::array<float, 2>, 3>& window, const rgb& c0, const rgb& c1,
               const rgb& c2, int subpixel_bits) {
                check_subpixel_bits(subpixel_bits);
                const color cs[3] = {to_color(c0), to_color(c1), to_color(c2)};
                const float x[3] = {window[0][0], window[1][0], window[2][0]};
                const float y[3] = {window[0][1], window[1][1], window[2][1]};
                const fragment_attributes a[3] = {fragment_attributes::from(cs[0]), fragment_attributes::from(cs[1]),
                                                  fragment_attributes::from(cs[2])};
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.raster_triangle_window(x, y, a,
                                          {triangle_fill::barycentric, subpixel_bits, false, im.state().strict_ties},
                                          im.take_primitive_id());
            },
            "window"_a, "c0"_a, "c1"_a, "c2"_a, "subpixel_bits"_a = 8,
            "A triangle through the half-space rasterizer at window positions ((x, y) * 3, float32; ours: y down,\n"
            "pixel (i, j) covering [i, i+1) x [j, j+1)), unclipped.")
        .def("set_raster", locked_setter<image_drawable>(&image_drawable::set_raster), "mode"_a, "subpixel_bits"_a = 8,
             "The rasterizer of triangle() and triangles(): the lab's, or the half-space one with vertices in\n"
             "fixed point of subpixel_bits fractional bits (llvmpipe uses 8).")
        .def(
            "set_interpolator",
            [](image_drawable& im, const std::string& name, int bands, double silhouette, const std::string& dispatch) {
                const program_settings settings = program_from(name, bands, silhouette, dispatch).settings;
                draw_lock lock(im.draw_mutex());
                im.set_program(settings);
            },
            "name"_a, "bands"_a = 4, "silhouette"_a = 0.0, "dispatch"_a = "inlined",
            "The programmable interpolation of every later primitive (lab part 6): linear, step, cartoon or\n"
            "posterize, compiled into the rasterizer as a template ('inlined'), or reached through a function\n"
            "pointer or std::function per call (to measure what the template buys).")
        .def_prop_ro(
            "texcoords",
            [](image_drawable& im) -> std::optional<nb::ndarray<nb::numpy, const double, nb::shape<-1, -1, 2>>> {
                if (im.texcoords() == nullptr) return std::nullopt;
                return nb::ndarray<nb::numpy, const double, nb::shape<-1, -1, 2>>(
                    im.texcoords(), {std::size_t(im.height()), std::size_t(im.width()), 2}, nb::handle());
            },
            nb::rv_policy::reference_internal,
            "With a texture, the (u, v) each pixel sampled, float64 [H, W, 2] (NaN where none); else None.")
        .def(
            "line_with",
            [](image_drawable& im, const std::string& name, const point& u0, const point& u1, const rgb& c0,
               const rgb& c1, int bands) {
                const color a = to_color(c0), b = to_color(c1);
                const fragment_program program = program_from(name, bands);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                // The lab's part 6 signature: the variant as the template argument of line<INTERP_COLOR>.
                with_program(program,
                             [&](const auto& interpolation) { im.line(to_p2d(u0), to_p2d(u1), a, b, interpolation); });
            },
            "interpolator"_a, "u0"_a, "u1"_a, "c0"_a, "c1"_a, "bands"_a = 4,
            "The lab's template line<INTERP_COLOR>(u0, u1, c0, c1) with the named variant, whatever\n"
            "set_interpolator says.")
        .def(
            "triangle_with",
            [](image_drawable& im, const std::string& name, const point& u0, const point& u1, const point& u2,
               const rgb& c0, const rgb& c1, const rgb& c2, triangle_fill fill, int bands) {
                const color a = to_color(c0), b = to_color(c1), c = to_color(c2);
                const fragment_program program = program_from(name, bands);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                with_program(program, [&](const auto& interpolation) {
                    im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), a, b, c, interpolation, fill);
                });
            },
            "interpolator"_a, "u0"_a, "u1"_a, "u2"_a, "c0"_a, "c1"_a, "c2"_a, "fill"_a = triangle_fill::incremental,
            "bands"_a = 4, "The lab's template triangle<INTERP_COLOR>(u0, u1, u2, c0, c1, c2) with the named variant.")
        .def_prop_ro("interpolator",
                     [](const image_drawable& im) { return std::string(interpolator_name(im.program().kind)); })
        .def(
            "set_texture",
            [](image_drawable& im, std::shared_ptr<texture> tex, texture_arithmetic arithmetic) {
                draw_lock lock(im.draw_mutex());  // the GIL kept: the old texture may be a Python object's
                im.set_texture(std::move(tex), arithmetic);
            },
            "texture"_a.none(), "arithmetic"_a = texture_arithmetic::exact,
            "The texture later fragments are modulated by (texel x colour / 255), sampled at their interpolated\n"
            "(u, v); None for none.")
        .def("set_single_precision", locked_setter<image_drawable>(&image_drawable::set_single_precision), "single"_a,
             "The scalar knob: triangle set-up and interpolation in float (True) or double (False, the default).")
        .def_prop_ro("single_precision", &image_drawable::single_precision)
        .def_prop_rw("simd", &image_drawable::simd, locked_setter<image_drawable>(&image_drawable::set_simd),
                     "The SimdLevel of the Gouraud fill (default_simd_level() when made; ValueError for one this CPU\n"
                     "lacks). No picture depends on it.")
        .def_prop_ro("raster", &image_drawable::raster)
        .def_prop_ro("subpixel_bits", &image_drawable::subpixel_bits)
        .def_prop_rw(
            "state",
            [](const image_drawable& im) {
                draw_lock lock(im.draw_mutex());
                return im.state();
            },
            locked_setter<image_drawable>(&image_drawable::set_state),
            "Every knob (a copy; assign a RenderState to change them all, checked). The setters above each write\n"
            "one knob of it.")
        .def("set_state", locked_setter<image_drawable>(&image_drawable::set_state), "state"_a,
             "Every knob at once (as `image.state = state`).");

    nb::class_<image_drawable_zbuffer, image_drawable>(
        m, "ImageDrawableZBuffer", "An image_drawable with the lab's z-buffer (lab 2.2.7, question 6).")
        .def(nb::init<int, int>(), "width"_a, "height"_a)
        .def(nb::init<int>(), "side"_a)
        .def(
            "line",
            [](image_drawable_zbuffer& im, const point& u0, const point& u1, const rgb& c0, const rgb& c1, double z0,
               double z1) {
                const color a = to_color(c0), b = to_color(c1);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.line(to_p2d(u0), to_p2d(u1), a, b, z0, z1);
            },
            "u0"_a, "u1"_a, "c0"_a, "c1"_a, "z0"_a, "z1"_a,
            "A Bresenham segment through the z-buffer, colour and depth interpolated by alpha.")
        .def(
            "triangle",
            [](image_drawable_zbuffer& im, const point& u0, const point& u1, const point& u2, const rgb& c0,
               const rgb& c1, const rgb& c2, double z0, double z1, double z2, triangle_fill fill) {
                const color a = to_color(c0), b = to_color(c1), c = to_color(c2);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), a, b, c, z0, z1, z2, fill);
            },
            "u0"_a, "u1"_a, "u2"_a, "c0"_a, "c1"_a, "c2"_a, "z0"_a, "z1"_a, "z2"_a,
            "fill"_a = triangle_fill::barycentric,
            "A triangle through the z-buffer: a fragment is kept when 0 < z < zbuffer(u).")
        .def("set_depth_model", locked_setter<image_drawable_zbuffer>(&image_drawable_zbuffer::set_depth_model),
             "mode"_a, "format"_a, "far"_a,
             "What the z-buffer tests (view z or window z) and in which format (float32 or unorm24; for view z\n"
             "the 24-bit key quantizes z / (z + far), as the GL reference writes it).")
        .def_prop_ro(
            "depth",
            [](image_drawable_zbuffer& im) {
                return depth_view(im.depth(), {std::size_t(im.height()), std::size_t(im.width())}, nb::handle());
            },
            nb::rv_policy::reference_internal,
            "The z-buffer as a float32 [H, W] view: the view z of the nearest fragment, +inf where none.");
}

}  // namespace cpu_renderer::bindings
