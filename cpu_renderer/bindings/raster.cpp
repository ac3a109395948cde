#include "bindings.hpp"

namespace cpu_renderer::bindings {

void bind_raster(nb::module_& m) {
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
}

}  // namespace cpu_renderer::bindings
