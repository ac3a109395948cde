// The only binding file: exposes the C++ core (cpu_renderer/core, free of Python headers) to Python.
// Arrays cross as numpy views owned by the Python object that holds the buffer; the GIL is released while the
// core draws; C++ exceptions become ValueError (invalid_argument), IndexError (out_of_range), OSError (file).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>

#include "core/color.hpp"
#include "core/fragment.hpp"
#include "core/fragment_program.hpp"
#include "core/image.hpp"
#include "core/image_drawable.hpp"
#include "core/math.hpp"
#include "core/mesh.hpp"
#include "core/raster_lab.hpp"
#include "core/render_engine.hpp"
#include "core/texture.hpp"
#include "core/vertex.hpp"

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

// The checked programmable interpolation of the Python arguments: the variant and the dispatch by name.
fragment_program program_from(const std::string& name, int bands, double silhouette = 0.0,
                              const std::string& dispatch = "inlined") {
    program_settings settings;
    settings.kind = interpolator_from_name(name);
    settings.bands = bands;
    settings.silhouette = silhouette;
    if (dispatch == "function_pointer")
        settings.dispatch = program_dispatch::function_pointer;
    else if (dispatch == "std_function")
        settings.dispatch = program_dispatch::std_function;
    else if (dispatch != "inlined")
        throw std::invalid_argument("unknown dispatch '" + dispatch +
                                    "'; expected inlined, function_pointer or std_function");
    return fragment_program(settings);
}

using pixels_view = nb::ndarray<nb::numpy, std::uint8_t, nb::shape<-1, -1, 3>, nb::c_contig>;
using ids_view = nb::ndarray<nb::numpy, std::int32_t, nb::shape<-1, -1>, nb::c_contig>;
using line_xy = nb::ndarray<const std::int32_t, nb::shape<-1, 2, 2>, nb::c_contig, nb::device::cpu>;
using line_rgb = nb::ndarray<const std::uint8_t, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;
using triangle_xy = nb::ndarray<const std::int32_t, nb::shape<-1, 3, 2>, nb::c_contig, nb::device::cpu>;
using triangle_rgb = nb::ndarray<const std::uint8_t, nb::shape<-1, 3, 3>, nb::c_contig, nb::device::cpu>;

using depth_view = nb::ndarray<nb::numpy, float, nb::shape<-1, -1>, nb::c_contig>;
using positions_in = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using colors_in = nb::ndarray<const std::uint8_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using faces_in = nb::ndarray<const std::int32_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using segments_in = nb::ndarray<const double, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;
using uvs_in = nb::ndarray<const double, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;
using texels_in = nb::ndarray<const std::uint8_t, nb::shape<-1, -1, 3>, nb::c_contig, nb::device::cpu>;
using segment_colors_in = nb::ndarray<const std::uint8_t, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;

v3 to_v3(const std::array<double, 3>& p) {
    return {p[0], p[1], p[2]};
}
std::array<double, 3> from_v3(const v3& p) {
    return {p.x, p.y, p.z};
}

// A numpy array that owns a copy of `values` (shape given), freed with the array.
template <typename T>
nb::ndarray<nb::numpy, T> owned_array(std::vector<T> values, std::initializer_list<std::size_t> shape) {
    auto* heap = new std::vector<T>(std::move(values));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), shape.size(), shape.begin(), owner);
}

std::vector<double> flatten_v3(const std::vector<v3>& points) {
    std::vector<double> out;
    out.reserve(points.size() * 3);
    for (const v3& p : points) out.insert(out.end(), {p.x, p.y, p.z});
    return out;
}

std::vector<std::uint8_t> flatten_colors(const std::vector<color>& colors) {
    std::vector<std::uint8_t> out;
    out.reserve(colors.size() * 3);
    for (const color& c : colors) out.insert(out.end(), {c.r, c.g, c.b});
    return out;
}

// A camera's projection fields set and checked (std::invalid_argument names the bad field).
camera with_projection(camera c, projection_kind projection, double fov_y, double height, double near, double far) {
    c.projection = projection;
    c.fov_y_degrees = fov_y;
    c.ortho_height = height;
    c.near = near;
    c.far = far;
    c.validate();
    return c;
}

nb::ndarray<nb::numpy, double> v3_array(const std::vector<v3>& points) {
    return owned_array(flatten_v3(points), {points.size(), 3});
}

nb::ndarray<nb::numpy, std::uint8_t> color_array(const std::vector<color>& colors) {
    return owned_array(flatten_colors(colors), {colors.size(), 3});
}

void check_batch(std::size_t geometry, std::size_t colors, const char* what) {
    if (geometry != colors)
        throw std::invalid_argument(std::string(what) + ": " + std::to_string(geometry) + " primitives but " +
                                    std::to_string(colors) + " colour sets; expected one colour set per primitive");
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "C++ core of the CPU renderer: the lab's classes, its 2D stages and its projective pipeline.";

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
        .value("INCREMENTAL", triangle_fill::incremental, "two successive linear interpolations")
        .value("PERSPECTIVE", triangle_fill::perspective, "perspective-correct (GL's smooth); needs clip w");

    nb::enum_<depth_mode>(m, "DepthMode", "What the z-buffer tests.")
        .value("VIEW_Z", depth_mode::view_z, "the lab's: view z, interpolated like colour")
        .value("WINDOW_Z", depth_mode::window_z, "GL's: NDC z mapped to [0, 1], interpolated affinely");
    nb::enum_<depth_format>(m, "DepthFormat", "How the z-buffer stores what it tests.")
        .value("FLOAT32", depth_format::float32, "the lab's float")
        .value("UNORM24", depth_format::unorm24, "GL's usual 24-bit integer");

    nb::enum_<raster_mode>(m, "RasterMode", "Which rasterizer fills triangles.")
        .value("LAB", raster_mode::lab, "the lab's Bresenham edges and column scanline, integer vertices")
        .value("HALFSPACE", raster_mode::halfspace,
               "GL's: edge functions at pixel centres, fixed-point vertices, llvmpipe's fill rule");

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
        .def_prop_ro("next_primitive_id", &image_drawable::next_primitive_id)
        .def(
            "triangle_window",
            [](image_drawable& im, const std::array<std::array<float, 2>, 3>& window, const rgb& c0, const rgb& c1,
               const rgb& c2, int subpixel_bits) {
                if (subpixel_bits < 0 || subpixel_bits > 16)
                    throw std::invalid_argument("subpixel_bits must be in 0..16, got " + std::to_string(subpixel_bits));
                const color cs[3] = {to_color(c0), to_color(c1), to_color(c2)};
                const float x[3] = {window[0][0], window[1][0], window[2][0]};
                const float y[3] = {window[0][1], window[1][1], window[2][1]};
                const fragment_attributes a[3] = {fragment_attributes::from(cs[0]), fragment_attributes::from(cs[1]),
                                                  fragment_attributes::from(cs[2])};
                nb::gil_scoped_release release;
                im.raster_triangle_window(x, y, a, triangle_fill::barycentric, im.take_primitive_id(), subpixel_bits);
            },
            "window"_a, "c0"_a, "c1"_a, "c2"_a, "subpixel_bits"_a = 8,
            "A triangle through the half-space rasterizer at window positions ((x, y) * 3, float32; ours: y down,\n"
            "pixel (i, j) covering [i, i+1) x [j, j+1)), unclipped.")
        .def("set_raster", &image_drawable::set_raster, "mode"_a, "subpixel_bits"_a = 8,
             "The rasterizer of triangle() and triangles(): the lab's, or the half-space one with vertices in\n"
             "fixed point of subpixel_bits fractional bits (llvmpipe uses 8).")
        .def(
            "set_interpolator",
            [](image_drawable& im, const std::string& name, int bands, double silhouette, const std::string& dispatch) {
                im.set_program(program_from(name, bands, silhouette, dispatch).settings);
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
                im.set_texture(std::move(tex), arithmetic);
            },
            "texture"_a.none(), "arithmetic"_a = texture_arithmetic::exact,
            "The texture later fragments are modulated by (texel x colour / 255), sampled at their interpolated\n"
            "(u, v); None for none.")
        .def("set_single_precision", &image_drawable::set_single_precision, "single"_a,
             "The scalar knob: triangle set-up and interpolation in float (True) or double (False, the default).")
        .def_prop_ro("single_precision", &image_drawable::single_precision)
        .def_prop_ro("raster", &image_drawable::raster)
        .def_prop_ro("subpixel_bits", &image_drawable::subpixel_bits);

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
                im.triangle(to_p2d(u0), to_p2d(u1), to_p2d(u2), a, b, c, z0, z1, z2, fill);
            },
            "u0"_a, "u1"_a, "u2"_a, "c0"_a, "c1"_a, "c2"_a, "z0"_a, "z1"_a, "z2"_a,
            "fill"_a = triangle_fill::barycentric,
            "A triangle through the z-buffer: a fragment is kept when 0 < z < zbuffer(u).")
        .def("set_depth_model", &image_drawable_zbuffer::set_depth_model, "mode"_a, "format"_a, "far"_a,
             "What the z-buffer tests (view z or window z) and in which format (float32 or unorm24; for view z\n"
             "the 24-bit key quantizes z / (z + far), as the GL reference writes it).")
        .def_prop_ro(
            "depth",
            [](image_drawable_zbuffer& im) {
                return depth_view(im.depth(), {std::size_t(im.height()), std::size_t(im.width())}, nb::handle());
            },
            nb::rv_policy::reference_internal,
            "The z-buffer as a float32 [H, W] view: the view z of the nearest fragment, +inf where none.");

    nb::class_<shading_parameters>(m, "ShadingParameters",
                                   "The lab's shading_parameters(ambient, diffuse, specular, specular_exponent):\n"
                                   "ka, kd scale the material colour; ks scales the light colour in 0..1, so it is\n"
                                   "in colour units (0..255); ns is the specular exponent.")
        .def(
            "__init__",
            [](shading_parameters* self, double ka, double kd, double ks, double ns) {
                for (double v : {ka, kd, ks, ns})
                    if (!std::isfinite(v) || v < 0.0)
                        throw std::invalid_argument("shading parameters must be finite and >= 0, got " +
                                                    std::to_string(v));
                new (self) shading_parameters{ka, kd, ks, ns};
            },
            "ambient"_a, "diffuse"_a, "specular"_a, "specular_exponent"_a)
        .def_ro("ambient", &shading_parameters::ambient)
        .def_ro("diffuse", &shading_parameters::diffuse)
        .def_ro("specular", &shading_parameters::specular)
        .def_ro("specular_exponent", &shading_parameters::specular_exponent);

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

    nb::enum_<projection_kind>(m, "Projection")
        .value("PERSPECTIVE", projection_kind::perspective, "u = (x/z, y/z), scaled by the field of view")
        .value("ORTHOGRAPHIC", projection_kind::orthographic, "u = (x, y), scaled by the visible height");

    nb::class_<camera>(m, "Camera",
                       "A camera in the lab's frame. The default is the lab's: at the origin, x right, y down,\n"
                       "looking along +z.")
        .def(
            "__init__",
            [](camera* self, projection_kind projection, double fov_y, double height, double near, double far) {
                new (self) camera(with_projection(camera{}, projection, fov_y, height, near, far));
            },
            "projection"_a = projection_kind::perspective, "fov_y"_a = 60.0, "height"_a = 2.0, "near"_a = 0.1,
            "far"_a = 100.0)
        .def_static(
            "look_at",
            [](const std::array<double, 3>& eye, const std::array<double, 3>& target, const std::array<double, 3>& up,
               projection_kind projection, double fov_y, double height, double near, double far) {
                return with_projection(camera::look_at(to_v3(eye), to_v3(target), to_v3(up)), projection, fov_y, height,
                                       near, far);
            },
            "eye"_a, "target"_a, "up"_a, "projection"_a = projection_kind::perspective, "fov_y"_a = 60.0,
            "height"_a = 2.0, "near"_a = 0.1, "far"_a = 100.0, "A camera at eye looking at target, up up in the image.")
        .def_prop_ro("eye", [](const camera& c) { return from_v3(c.eye); })
        .def_prop_ro("right", [](const camera& c) { return from_v3(c.right); })
        .def_prop_ro("down", [](const camera& c) { return from_v3(c.down); })
        .def_prop_ro("forward", [](const camera& c) { return from_v3(c.forward); })
        .def_ro("projection", &camera::projection)
        .def_ro("fov_y", &camera::fov_y_degrees)
        .def_ro("height", &camera::ortho_height)
        .def_ro("near", &camera::near)
        .def_ro("far", &camera::far)
        .def("focal_pixels", &camera::focal_pixels, "image_height"_a)
        .def(
            "to_view", [](const camera& c, const std::array<double, 3>& p) { return from_v3(c.to_view(to_v3(p))); },
            "world"_a, "A world point in the camera's frame.")
        .def(
            "project",
            [](const camera& c, const std::array<double, 3>& view, int width, int height) {
                if (c.projection == projection_kind::perspective && !(view[2] > 0.0))
                    throw std::invalid_argument("project: a perspective projection needs z > 0");
                return from_v3(c.project(to_v3(view), width, height));
            },
            "view"_a, "width"_a, "height"_a,
            "Window coordinates (x, y) and the view z of a point in the camera's frame.");

    nb::enum_<shading_mode>(m, "ShadingMode", "Where the lab's lighting model is evaluated.")
        .value("PER_VERTEX", shading_mode::per_vertex, "Gouraud: at the vertices (the lab)")
        .value("PER_FRAGMENT", shading_mode::per_fragment, "at every fragment, from interpolated normal and position");

    nb::class_<render_options>(m, "RenderOptions")
        .def(
            "__init__",
            [](render_options* self, triangle_fill fill, bool cull, raster_mode raster, int subpixel_bits,
               shading_mode shading) {
                if (subpixel_bits < 0 || subpixel_bits > 16)
                    throw std::invalid_argument("subpixel_bits must be in 0..16, got " + std::to_string(subpixel_bits));
                new (self) render_options{fill, cull, raster, subpixel_bits, shading};
            },
            "fill"_a = triangle_fill::barycentric, "cull_back_faces"_a = false, "raster"_a = raster_mode::lab,
            "subpixel_bits"_a = 8, "shading"_a = shading_mode::per_vertex)
        .def_ro("shading", &render_options::shading)
        .def_ro("fill", &render_options::fill)
        .def_ro("cull_back_faces", &render_options::cull_back_faces)
        .def_ro("raster", &render_options::raster)
        .def_ro("subpixel_bits", &render_options::subpixel_bits);

    nb::class_<mesh>(m, "Mesh", "A triangulated surface read from ASCII OFF (lab 5.4).")
        .def(nb::init<>())
        .def("load_off", &mesh::load_off, "path"_a, nb::call_guard<nb::gil_scoped_release>(),
             "Reads ASCII OFF; errors name the file and line.")
        .def_static("parse_off", &mesh::parse_off, "text"_a, "source_name"_a = "<string>",
                    nb::call_guard<nb::gil_scoped_release>())
        .def_static(
            "parse_off",
            [](const nb::bytes& data, const std::string& name) {
                const std::string text(data.c_str(), data.size());
                nb::gil_scoped_release release;
                return mesh::parse_off(text, name);
            },
            "data"_a, "source_name"_a = "<bytes>", "The same parser on raw bytes.")
        .def_static(
            "from_arrays",
            [](const positions_in& vertices, const faces_in& faces) {
                mesh me;
                const std::size_t nv = vertices.shape(0);
                for (std::size_t i = 0; i < nv; ++i) {
                    const v3 p{vertices(i, 0), vertices(i, 1), vertices(i, 2)};
                    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                        throw std::invalid_argument("vertex " + std::to_string(i) + ": coordinates must be finite");
                    me.vertices.push_back(p);
                }
                for (std::size_t f = 0; f < faces.shape(0); ++f) {
                    std::array<std::int32_t, 3> face{faces(f, 0), faces(f, 1), faces(f, 2)};
                    for (std::int32_t i : face)
                        if (i < 0 || static_cast<std::size_t>(i) >= nv)
                            throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " +
                                                        std::to_string(i) + " out of range 0.." +
                                                        std::to_string(nv - 1));
                    me.faces.push_back(face);
                    me.face_source.push_back(static_cast<std::int32_t>(f));
                }
                me.colors.assign(nv, color{255, 255, 255});
                return me;
            },
            "vertices"_a.noconvert(), "faces"_a.noconvert(),
            "A mesh from float64 [V, 3] vertices and int32 [F, 3] faces.")
        .def("compute_normal", &mesh::compute_normal, "Area-weighted vertex normals.")
        .def(
            "fill_color", [](mesh& me, const rgb& c) { me.fill_color(to_color(c)); }, "color"_a)
        .def("auto_scale", &mesh::auto_scale, "size"_a,
             "Centres the bounding box on the origin; its largest side becomes `size`.")
        .def_prop_ro(
            "vertices", [](const mesh& me) { return v3_array(me.vertices); }, nb::rv_policy::move)
        .def_prop_ro(
            "normals", [](const mesh& me) { return v3_array(me.normals); }, nb::rv_policy::move)
        .def_prop_ro(
            "colors", [](const mesh& me) { return color_array(me.colors); }, nb::rv_policy::move)
        .def_prop_ro(
            "face_colors", [](const mesh& me) { return color_array(me.face_colors); }, nb::rv_policy::move)
        .def_prop_ro(
            "faces",
            [](const mesh& me) {
                std::vector<std::int32_t> out;
                for (const auto& f : me.faces) out.insert(out.end(), f.begin(), f.end());
                return owned_array(std::move(out), {me.faces.size(), 3});
            },
            nb::rv_policy::move)
        .def_prop_ro(
            "face_source",
            [](const mesh& me) {
                return owned_array(std::vector<std::int32_t>(me.face_source), {me.face_source.size()});
            },
            nb::rv_policy::move);

    nb::class_<render_engine>(m, "RenderEngine",
                              "The lab's projective pipeline: shading and projection per vertex, clipping, the\n"
                              "z-buffered scanline fill (lab 2.2.8).")
        .def(nb::init<const camera&, const render_options&>(), "camera"_a, "options"_a = render_options{})
        .def_static(
            "project", [](const std::array<double, 3>& x) { return from_v3(render_engine::project(to_v3(x))); }, "x"_a,
            "The lab's question 7: (x/z, y/z, z) for z > 0.")
        .def(
            "render_triangles",
            [](render_engine& engine, image_drawable_zbuffer& im, const positions_in& positions,
               const colors_in& colors, const faces_in& faces, std::optional<positions_in> normals,
               std::optional<colors_in> face_colors, std::optional<shading_parameters> sha,
               std::optional<light_parameters> light, std::optional<uvs_in> uvs) {
                if (colors.shape(0) != positions.shape(0))
                    throw std::invalid_argument("colors: expected one colour per vertex (" +
                                                std::to_string(positions.shape(0)) + "), got " +
                                                std::to_string(colors.shape(0)));
                if (normals && normals->shape(0) != positions.shape(0))
                    throw std::invalid_argument("normals: expected one normal per vertex (" +
                                                std::to_string(positions.shape(0)) + "), got " +
                                                std::to_string(normals->shape(0)));
                if (face_colors && face_colors->shape(0) != faces.shape(0))
                    throw std::invalid_argument("face_colors: expected one colour per face (" +
                                                std::to_string(faces.shape(0)) + "), got " +
                                                std::to_string(face_colors->shape(0)));
                if (sha && !normals) throw std::invalid_argument("shading needs normals");
                if (uvs && uvs->shape(0) != positions.shape(0))
                    throw std::invalid_argument("uvs: expected one (u, v) per vertex (" +
                                                std::to_string(positions.shape(0)) + "), got " +
                                                std::to_string(uvs->shape(0)));
                triangle_arrays arrays;
                arrays.positions = positions.data();
                arrays.normals = normals ? normals->data() : nullptr;
                arrays.colors = colors.data();
                arrays.vertex_count = positions.shape(0);
                arrays.faces = faces.data();
                arrays.face_count = faces.shape(0);
                arrays.face_colors = face_colors ? face_colors->data() : nullptr;
                arrays.uvs = uvs ? uvs->data() : nullptr;
                const light_parameters l = light.value_or(light_parameters{});
                const shading_parameters* s = sha ? &*sha : nullptr;
                nb::gil_scoped_release release;
                engine.render_triangles(im, arrays, s, l);
            },
            "image"_a, "positions"_a.noconvert(), "colors"_a.noconvert(), "faces"_a.noconvert(),
            "normals"_a.noconvert() = nb::none(), "face_colors"_a.noconvert() = nb::none(), "shading"_a = nb::none(),
            "light"_a = nb::none(), "uvs"_a.noconvert() = nb::none(),
            "Draws indexed triangles: positions float64 [V, 3] (world), colors uint8 [V, 3], faces int32 [F, 3];\n"
            "lit when `shading` is given (then `normals` float64 [V, 3] is required); `uvs` float64 [V, 2] are the\n"
            "texture coordinates the image's texture is sampled at.")
        .def(
            "render_lines",
            [](render_engine& engine, image_drawable_zbuffer& im, const segments_in& positions,
               const segment_colors_in& colors) {
                check_batch(positions.shape(0), colors.shape(0), "lines");
                nb::gil_scoped_release release;
                engine.render_lines(im, positions.data(), colors.data(), positions.shape(0));
            },
            "image"_a, "positions"_a.noconvert(), "colors"_a.noconvert(),
            "Draws segments: positions float64 [n, 2, 3] (world), colors uint8 [n, 2, 3].")
        .def(
            "clip_coordinates",
            [](const render_engine& engine, const positions_in& positions, int width, int height) {
                check_image_size(width, height);
                std::vector<float> out(positions.shape(0) * 4);
                engine.clip_coordinates(positions.data(), positions.shape(0), width, height, out.data());
                return owned_array(std::move(out), {positions.shape(0), 4});
            },
            "positions"_a.noconvert(), "width"_a, "height"_a,
            "The float32 clip coordinates [V, 4] of world positions float64 [V, 3] that the half-space path\n"
            "rasterizes (GL's reference draws the same values in that mode).")
        .def("render_mesh", &render_engine::render_mesh, "mesh"_a, "shading"_a, "light"_a, "image"_a,
             nb::call_guard<nb::gil_scoped_release>(), "The lab's render_mesh (question 9).")
        .def_prop_ro(
            "outlines",
            [](const render_engine& engine) {
                const std::vector<double>& o = engine.outlines();
                const std::size_t per = 2 * render_engine::max_outline;
                return owned_array(std::vector<double>(o), {o.size() / per, render_engine::max_outline, 2});
            },
            nb::rv_policy::move,
            "Per primitive drawn, the outline of its clipped part in integer pixel coordinates: float64\n"
            "[P, 9, 2], padded with its first point; NaN where nothing was drawn.");
}
