#include "image_drawable.hpp"

#include <algorithm>
#include <cmath>

namespace cpu_renderer {

image_drawable::image_drawable(int width, int height)
    : image(width, height), primitive_id_(static_cast<std::size_t>(width) * height, -1) {}

void image_drawable::line(const p2d& u0, const p2d& u1, const color& c) {
    line(u0, u1, c, c);
}

void image_drawable::line(const p2d& u0, const p2d& u1, const color& c0, const color& c1) {
    const std::int32_t id = next_id_++;
    for (const pixel_interp& p : algorithm::bresenham(u0, u1, window()))
        write(p.u.x, p.u.y, color::interpolate_linear(c0, c1, p.alpha), id);
}

void image_drawable::triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c) {
    triangle(u0, u1, u2, c, c, c, triangle_fill::flat);
}

namespace {
double det(double ax, double ay, double bx, double by) {
    return ax * by - ay * bx;
}
}  // namespace

void image_drawable::triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1,
                              const color& c2, triangle_fill fill) {
    const std::int32_t id = next_id_++;
    const int x_first = std::max({0, std::min({u0.x, u1.x, u2.x})});
    const int x_last = std::min({width() - 1, std::max({u0.x, u1.x, u2.x})});
    if (x_first > x_last) return;
    const std::vector<scanline_column> buffer = algorithm::triangle_scanline(u0, u1, u2, x_first, x_last);

    // Barycentric set-up (lab 4.2): A, B, C = u0, u1, u2; the denominator det(A - C, B - C).
    const double ax = u0.x, ay = u0.y, bx = u1.x, by = u1.y, cx = u2.x, cy = u2.y;
    const double denominator = det(ax - cx, ay - cy, bx - cx, by - cy);
    if (fill == triangle_fill::barycentric && denominator == 0.0) fill = triangle_fill::incremental;
    const color vertex_colors[3] = {c0, c1, c2};

    for (std::size_t k = 0; k < buffer.size(); ++k) {
        const scanline_data& low = buffer[k].first;
        const scanline_data& high = buffer[k].second;
        if (low.line_index < 0) continue;
        const int x = x_first + static_cast<int>(k);
        const int y_first = std::max(0, low.u.y), y_last = std::min(height() - 1, high.u.y);
        switch (fill) {
            case triangle_fill::flat:
                for (int y = y_first; y <= y_last; ++y) write(x, y, c0, id);
                break;
            case triangle_fill::barycentric:
                for (int y = y_first; y <= y_last; ++y) {
                    const double u = det(x - cx, y - cy, bx - cx, by - cy) / denominator;
                    const double v = det(x - cx, y - cy, cx - ax, cy - ay) / denominator;
                    const double w = det(x - bx, y - by, ax - bx, ay - by) / denominator;
                    const color c{to_channel(u * c0.r + v * c1.r + w * c2.r),
                                  to_channel(u * c0.g + v * c1.g + w * c2.g),
                                  to_channel(u * c0.b + v * c1.b + w * c2.b)};
                    write(x, y, c, id);
                }
                break;
            case triangle_fill::incremental: {
                // First along each end's edge (by its alpha), then along the column between the two ends.
                const auto edge_color = [&](const scanline_data& end) {
                    return color::interpolate_linear(vertex_colors[end.line_index],
                                                     vertex_colors[(end.line_index + 1) % 3], end.alpha);
                };
                const color c_low = edge_color(low), c_high = edge_color(high);
                const double span = double(high.u.y) - low.u.y;
                for (int y = y_first; y <= y_last; ++y) {
                    const double t = span > 0.0 ? (double(y) - low.u.y) / span : 0.0;
                    write(x, y, color::interpolate_linear(c_low, c_high, t), id);
                }
                break;
            }
        }
    }
}

void image_drawable::lines(const std::int32_t* xy, const std::uint8_t* rgb, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i, xy += 4, rgb += 6)
        line({xy[0], xy[1]}, {xy[2], xy[3]}, {rgb[0], rgb[1], rgb[2]}, {rgb[3], rgb[4], rgb[5]});
}

void image_drawable::triangles(const std::int32_t* xy, const std::uint8_t* rgb, std::size_t n, triangle_fill fill) {
    for (std::size_t i = 0; i < n; ++i, xy += 6, rgb += 9)
        triangle({xy[0], xy[1]}, {xy[2], xy[3]}, {xy[4], xy[5]}, {rgb[0], rgb[1], rgb[2]}, {rgb[3], rgb[4], rgb[5]},
                 {rgb[6], rgb[7], rgb[8]}, fill);
}

}  // namespace cpu_renderer
