// The only binding file: exposes the C++ core (cpu_renderer/core, free of Python headers) to Python.
// Arrays cross as numpy views owned by the Python object that holds the buffer; the GIL is released while the
// core draws; C++ exceptions become ValueError (invalid_argument), IndexError (out_of_range), OSError (file).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>

#include "core/algorithm.hpp"
#include "core/color.hpp"
#include "core/image.hpp"
#include "core/image_drawable.hpp"
#include "core/math.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using namespace cpu_renderer;

namespace {

using point = std::array<int, 2>;
using rgb = std::array<int, 3>;

p2d to_p2d(const point& u) {
    return {u[0], u[1]};
}
point to_point(const p2d& u) {
    return {u.x, u.y};
}
color to_color(const rgb& c) {
    return color::from_ints(c[0], c[1], c[2]);
}
std::tuple<int, int, int> to_tuple(const color& c) {
    return {c.r, c.g, c.b};
}

using pixels_view = nb::ndarray<nb::numpy, std::uint8_t, nb::shape<-1, -1, 3>, nb::c_contig>;
using ids_view = nb::ndarray<nb::numpy, std::int32_t, nb::shape<-1, -1>, nb::c_contig>;
using line_xy = nb::ndarray<const std::int32_t, nb::shape<-1, 2, 2>, nb::c_contig, nb::device::cpu>;
using line_rgb = nb::ndarray<const std::uint8_t, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;
using triangle_xy = nb::ndarray<const std::int32_t, nb::shape<-1, 3, 2>, nb::c_contig, nb::device::cpu>;
using triangle_rgb = nb::ndarray<const std::uint8_t, nb::shape<-1, 3, 3>, nb::c_contig, nb::device::cpu>;

void check_batch(std::size_t geometry, std::size_t colors, const char* what) {
    if (geometry != colors)
        throw std::invalid_argument(std::string(what) + ": " + std::to_string(geometry) + " primitives but " +
                                    std::to_string(colors) + " colour sets; expected one colour set per primitive");
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "C++ core of the CPU renderer: the lab's classes and 2D stages.";

    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const file_error& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        }
    });

    m.attr("MAX_IMAGE_SIDE") = max_image_side;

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

    nb::class_<pixel_interp>(m, "PixelInterp", "A pixel of a segment and its alpha along it (lab fig. 3).")
        .def_prop_ro("u", [](const pixel_interp& p) { return to_point(p.u); })
        .def_ro("alpha", &pixel_interp::alpha)
        .def("__repr__", [](const pixel_interp& p) {
            return "PixelInterp(u=(" + std::to_string(p.u.x) + ", " + std::to_string(p.u.y) +
                   "), alpha=" + std::to_string(p.alpha) + ")";
        });

    nb::class_<scanline_data>(m, "ScanlineData", "One end of a scanline column: pixel, alpha, edge index.")
        .def_prop_ro("u", [](const scanline_data& d) { return to_point(d.u); })
        .def_ro("alpha", &scanline_data::alpha)
        .def_ro("line_index", &scanline_data::line_index);

    m.def(
        "bresenham",
        [](const point& u0, const point& u1, std::optional<std::array<int, 4>> window) {
            if (!window) return algorithm::bresenham(to_p2d(u0), to_p2d(u1));
            const auto& w = *window;
            return algorithm::bresenham(to_p2d(u0), to_p2d(u1), pixel_window{w[0], w[1], w[2], w[3]});
        },
        "u0"_a, "u1"_a, "window"_a = nb::none(),
        "The pixels of the segment u0-u1 from u0 to u1 with their alpha; window = (x_min, y_min, x_max, y_max)\n"
        "keeps only the pixels inside it.");

    m.def(
        "scanline_buffer",
        [](const point& u0, const point& u1, const point& u2) {
            // The lab's way: three bresenham calls, each widening the columns through scanline_buffer.
            const p2d v[3] = {to_p2d(u0), to_p2d(u1), to_p2d(u2)};
            const int x_min = std::min({v[0].x, v[1].x, v[2].x}), x_max = std::max({v[0].x, v[1].x, v[2].x});
            const std::int64_t columns = std::int64_t(x_max) - x_min + 1;
            if (columns > 4 * max_image_side)
                throw std::invalid_argument("triangle spans " + std::to_string(columns) +
                                            " columns; the lab's buffer is limited to " +
                                            std::to_string(4 * max_image_side));
            std::vector<scanline_column> buffer(static_cast<std::size_t>(columns));
            for (int e = 0; e < 3; ++e)
                algorithm::scanline_buffer(algorithm::bresenham(v[e], v[(e + 1) % 3]), e, x_min, &buffer);
            return std::make_pair(x_min, buffer);
        },
        "u0"_a, "u1"_a, "u2"_a,
        "The lab's scanline buffer of a triangle: (x_min, [(y_min end, y_max end) per column]).");

    m.def(
        "triangle_scanline",
        [](const point& u0, const point& u1, const point& u2, int x_first, int x_last) {
            if (std::int64_t(x_last) - x_first >= 4 * max_image_side)
                throw std::invalid_argument("column range too large: at most " + std::to_string(4 * max_image_side));
            return algorithm::triangle_scanline(to_p2d(u0), to_p2d(u1), to_p2d(u2), x_first, x_last);
        },
        "u0"_a, "u1"_a, "u2"_a, "x_first"_a, "x_last"_a,
        "The scanline buffer for columns x_first..x_last, computed per column in closed form.");

    nb::enum_<triangle_fill>(m, "TriangleFill", "How a triangle with per-vertex colours is filled (lab 4.2).")
        .value("FLAT", triangle_fill::flat, "one colour")
        .value("BARYCENTRIC", triangle_fill::barycentric, "direct barycentric coordinates (determinant ratios)")
        .value("INCREMENTAL", triangle_fill::incremental, "two successive linear interpolations");

    nb::class_<image>(m, "Image", "An RGB image, row 0 at the top (lab 2.2.5).")
        .def(nb::init<int, int>(), "width"_a, "height"_a)
        .def(nb::init<int>(), "side"_a, "A square image, as the lab's image pic(500).")
        .def_prop_ro("width", &image::width)
        .def_prop_ro("height", &image::height)
        .def(
            "fill", [](image& im, const rgb& c) { im.fill(to_color(c)); }, "color"_a)
        .def(
            "set_pixel", [](image& im, const point& u, const rgb& c) { im.set_pixel(to_p2d(u), to_color(c)); }, "u"_a,
            "color"_a)
        .def(
            "get_pixel", [](const image& im, const point& u) { return to_tuple(im.get_pixel(to_p2d(u))); }, "u"_a)
        .def("export_ppm", &image::export_ppm, "path"_a, "Writes the lab's ASCII PPM (P3).",
             nb::call_guard<nb::gil_scoped_release>())
        .def_static("import_ppm", &image::import_ppm, "path"_a, "Reads a P3 or P6 PPM file.",
                    nb::call_guard<nb::gil_scoped_release>())
        .def_prop_ro(
            "pixels",
            [](image& im) {
                return pixels_view(im.data(), {std::size_t(im.height()), std::size_t(im.width()), 3}, nb::handle());
            },
            nb::rv_policy::reference_internal, "The colour buffer as a writable uint8 [H, W, 3] view (no copy).");

    nb::class_<image_drawable, image>(m, "ImageDrawable",
                                      "An image the lab's lines and triangles are drawn into (lab 2.2.6).")
        .def(nb::init<int, int>(), "width"_a, "height"_a)
        .def(nb::init<int>(), "side"_a, "A square image, as the lab's image_drawable im(50).")
        .def(
            "line",
            [](image_drawable& im, const point& u0, const point& u1, const rgb& c) {
                const color cc = to_color(c);
                nb::gil_scoped_release release;
                im.line(to_p2d(u0), to_p2d(u1), cc);
            },
            "u0"_a, "u1"_a, "color"_a, "A Bresenham segment of one colour, both endpoints drawn.")
        .def(
            "line",
            [](image_drawable& im, const point& u0, const point& u1, const rgb& c0, const rgb& c1) {
                const color a = to_color(c0), b = to_color(c1);
                nb::gil_scoped_release release;
                im.line(to_p2d(u0), to_p2d(u1), a, b);
            },
            "u0"_a, "u1"_a, "c0"_a, "c1"_a, "A Bresenham segment, colour interpolated linearly by alpha.")
        .def(
            "triangle",
            [](image_drawable& im, const point& u0, const point& u1, const point& u2, const rgb& c) {
                const color cc = to_color(c);
                nb::gil_scoped_release release;
                im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), cc);
            },
            "u0"_a, "u1"_a, "u2"_a, "color"_a, "A triangle filled by column scanline between its Bresenham edges.")
        .def(
            "triangle",
            [](image_drawable& im, const point& u0, const point& u1, const point& u2, const rgb& c0, const rgb& c1,
               const rgb& c2, triangle_fill fill) {
                const color a = to_color(c0), b = to_color(c1), c = to_color(c2);
                nb::gil_scoped_release release;
                im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), a, b, c, fill);
            },
            "u0"_a, "u1"_a, "u2"_a, "c0"_a, "c1"_a, "c2"_a, "fill"_a = triangle_fill::barycentric,
            "A triangle with per-vertex colours, interpolated barycentrically or incrementally.")
        .def(
            "lines",
            [](image_drawable& im, const line_xy& xy, const line_rgb& colors) {
                check_batch(xy.shape(0), colors.shape(0), "lines");
                nb::gil_scoped_release release;
                im.lines(xy.data(), colors.data(), xy.shape(0));
            },
            "xy"_a.noconvert(), "colors"_a.noconvert(), "Draws n segments: xy int32 [n, 2, 2], colors uint8 [n, 2, 3].")
        .def(
            "triangles",
            [](image_drawable& im, const triangle_xy& xy, const triangle_rgb& colors, triangle_fill fill) {
                check_batch(xy.shape(0), colors.shape(0), "triangles");
                nb::gil_scoped_release release;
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
        .def_prop_ro("next_primitive_id", &image_drawable::next_primitive_id);
}
