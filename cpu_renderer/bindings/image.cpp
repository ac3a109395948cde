#include "bindings.hpp"

namespace cpu_renderer::bindings {

void bind_image(nb::module_& m) {
    m.attr("MAX_PPM_PIXELS") = max_ppm_pixels;
    nb::class_<color>(m, "Color", "An (r, g, b) colour, each channel an integer in 0..255 (lab 2.2.4).")
        .def(
            "__init__", [](color* self, int r, int g, int b) { new (self) color(color::from_ints(r, g, b)); }, "r"_a,
            "g"_a, "b"_a)
        .def_prop_ro("r", [](const color& c) { return int(c.r); })
        .def_prop_ro("g", [](const color& c) { return int(c.g); })
        .def_prop_ro("b", [](const color& c) { return int(c.b); })
        .def_static(
            "interpolate_linear",
            [](const rgb& c0, const rgb& c1, double alpha) {
                return color::interpolate_linear(to_color(c0), to_color(c1), alpha);
            },
            "c0"_a, "c1"_a, "alpha"_a, "(1 - alpha) c0 + alpha c1 per channel, rounded to nearest.")
        .def("__len__", [](const color&) { return 3; })
        .def("__getitem__",
             [](const color& c, int i) {
                 if (i < 0) i += 3;
                 if (i < 0 || i > 2) throw nb::index_error("Color index out of range 0..2");
                 return int(i == 0 ? c.r : i == 1 ? c.g : c.b);
             })
        .def("__eq__", [](const color& a, nb::handle b) { return nb::isinstance<color>(b) && a == nb::cast<color>(b); })
        .def("__hash__", [](const color& c) { return (int(c.r) << 16) | (int(c.g) << 8) | int(c.b); })
        .def("__repr__", [](const color& c) {
            return "Color(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
        });

    nb::class_<v3>(m, "V3", "A 3D point or vector of doubles (lab 2.2.2).")
        .def(nb::init<double, double, double>(), "x"_a, "y"_a, "z"_a)
        .def_rw("x", &v3::x)
        .def_rw("y", &v3::y)
        .def_rw("z", &v3::z)
        .def("dot", &v3::dot, "other"_a)
        .def("cross", &v3::cross, "other"_a)
        .def("norm", &v3::norm)
        .def("normalized", &v3::normalized, "The unit vector along this one; the zero vector stays zero.")
        .def("__add__", [](const v3& a, const v3& b) { return a + b; })
        .def("__sub__", [](const v3& a, const v3& b) { return a - b; })
        .def("__mul__", [](const v3& a, double s) { return a * s; })
        .def("__rmul__", [](const v3& a, double s) { return a * s; })
        .def("__neg__", [](const v3& a) { return -a; })
        .def("__repr__", [](const v3& v) {
            return "V3(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
        });

    nb::class_<image>(m, "Image", "An RGB image, row 0 at the top (lab 2.2.5).")
        .def(nb::init<int, int>(), "width"_a, "height"_a)
        .def(nb::init<int>(), "side"_a, "A square image, as the lab's image pic(500).")
        .def_prop_ro("width", &image::width)
        .def_prop_ro("height", &image::height)
        .def(
            "fill",
            [](image& im, const rgb& c) {
                const color cc = to_color(c);
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.fill(cc);
            },
            "color"_a)
        .def(
            "set_pixel",
            [](image& im, const point& u, const rgb& c) {
                const color cc = to_color(c);
                draw_lock lock(im.draw_mutex());
                im.set_pixel(to_p2d(u), cc);
            },
            "u"_a, "color"_a)
        .def(
            "get_pixel",
            [](const image& im, const point& u) {
                draw_lock lock(im.draw_mutex());
                return to_tuple(im.get_pixel(to_p2d(u)));
            },
            "u"_a)
        .def(
            "export_ppm",
            [](const image& im, const std::string& path) {
                nb::gil_scoped_release release;
                draw_lock lock(im.draw_mutex());
                im.export_ppm(path);
            },
            "path"_a,
            "Writes the lab's ASCII PPM (P3); OSError naming the path and the system's reason when the bytes do not\n"
            "reach the disk, ValueError for a path holding a NUL byte.")
        .def_static("import_ppm", &image::import_ppm, "path"_a,
                    "Reads a P3 or P6 PPM file of at most MAX_PPM_PIXELS pixels; ValueError naming the file and line.",
                    nb::call_guard<nb::gil_scoped_release>())
        .def_static(
            "parse_ppm",
            [](const nb::bytes& data, const std::string& name) {
                const std::string text(data.c_str(), data.size());
                nb::gil_scoped_release release;
                return image::parse_ppm(text, name);
            },
            "data"_a, "source_name"_a = "<bytes>", "Parses P3 or P6 PPM data; errors name the source and line.")
        .def_prop_ro(
            "pixels",
            [](image& im) {
                return pixels_view(im.data(), {std::size_t(im.height()), std::size_t(im.width()), 3}, nb::handle());
            },
            nb::rv_policy::reference_internal, "The colour buffer as a writable uint8 [H, W, 3] view (no copy).");
}

}  // namespace cpu_renderer::bindings
