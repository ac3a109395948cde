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
    raster_line(u0, u1, fragment_attributes::from(c0), fragment_attributes::from(c1), take_primitive_id());
}

void image_drawable::triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c) {
    triangle(u0, u1, u2, c, c, c, triangle_fill::flat);
}

void image_drawable::triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1,
                              const color& c2, triangle_fill fill) {
    const p2d u[3] = {u0, u1, u2};
    const fragment_attributes a[3] = {fragment_attributes::from(c0), fragment_attributes::from(c1),
                                      fragment_attributes::from(c2)};
    raster_triangle(u, a, fill, take_primitive_id());
}

namespace {
double det(double ax, double ay, double bx, double by) {
    return ax * by - ay * bx;
}

// (1 - t) a + t b for every attribute; colours are rounded only where the lab stores a color.
fragment_attributes mix(const fragment_attributes& a, const fragment_attributes& b, double t) {
    return {(1.0 - t) * a.r + t * b.r, (1.0 - t) * a.g + t * b.g, (1.0 - t) * a.b + t * b.b, (1.0 - t) * a.z + t * b.z,
            (1.0 - t) * a.w + t * b.w};
}

color rounded(const fragment_attributes& a) {
    return {to_channel(a.r), to_channel(a.g), to_channel(a.b)};
}

// The lab's color holds integers: an interpolated colour is rounded where it is stored.
fragment_attributes stored(const fragment_attributes& a) {
    const color c = rounded(a);
    return {double(c.r), double(c.g), double(c.b), a.z, a.w};
}
}  // namespace

void image_drawable::raster_line(const p2d& u0, const p2d& u1, const fragment_attributes& a0,
                                 const fragment_attributes& a1, std::int32_t id, bool perspective) {
    for (const pixel_interp& p : algorithm::bresenham(u0, u1, window())) {
        double t = std::isnan(p.alpha) ? 0.0 : std::fmin(1.0, std::fmax(0.0, p.alpha));
        if (perspective) t = (t / a1.w) / ((1.0 - t) / a0.w + t / a1.w);
        const fragment_attributes f = mix(a0, a1, t);
        write(p.u.x, p.u.y, rounded(f), id, f.z);
    }
}

void image_drawable::raster_triangle(const p2d u[3], const fragment_attributes a[3], triangle_fill fill,
                                     std::int32_t id) {
    const int x_first = std::max({0, std::min({u[0].x, u[1].x, u[2].x})});
    const int x_last = std::min({width() - 1, std::max({u[0].x, u[1].x, u[2].x})});
    if (x_first > x_last) return;
    const std::vector<scanline_column> buffer = algorithm::triangle_scanline(u[0], u[1], u[2], x_first, x_last);

    // Barycentric set-up (lab 4.2): A, B, C = u0, u1, u2; the denominator det(A - C, B - C).
    const double ax = u[0].x, ay = u[0].y, bx = u[1].x, by = u[1].y, cx = u[2].x, cy = u[2].y;
    const double denominator = det(ax - cx, ay - cy, bx - cx, by - cy);
    if ((fill == triangle_fill::barycentric || fill == triangle_fill::perspective) && denominator == 0.0)
        fill = triangle_fill::incremental;
    // Perspective-correct weights (GL spec 14.6.1): each screen weight divided by its vertex's w, renormalised.
    const bool perspective = fill == triangle_fill::perspective;
    const double inv_w[3] = {1.0 / a[0].w, 1.0 / a[1].w, 1.0 / a[2].w};
    if (perspective) fill = triangle_fill::barycentric;
    // A flat triangle still needs its depth interpolated: barycentrically, or incrementally when degenerate.
    const bool flat = fill == triangle_fill::flat;
    if (flat) fill = denominator == 0.0 ? triangle_fill::incremental : triangle_fill::barycentric;
    const color flat_color = rounded(a[0]);
    const bool depth_only_flat = flat && !has_depth();

    for (std::size_t k = 0; k < buffer.size(); ++k) {
        const scanline_data& low = buffer[k].first;
        const scanline_data& high = buffer[k].second;
        if (low.line_index < 0) continue;
        const int x = x_first + static_cast<int>(k);
        const int y_first = std::max(0, low.u.y), y_last = std::min(height() - 1, high.u.y);
        if (depth_only_flat) {  // the 2D flat fill: nothing to interpolate
            for (int y = y_first; y <= y_last; ++y) write(x, y, flat_color, id, 0.0);
            continue;
        }
        if (fill == triangle_fill::barycentric) {
            for (int y = y_first; y <= y_last; ++y) {
                double w0 = det(x - cx, y - cy, bx - cx, by - cy) / denominator;
                double w1 = det(x - cx, y - cy, cx - ax, cy - ay) / denominator;
                double w2 = det(x - bx, y - by, ax - bx, ay - by) / denominator;
                if (perspective) {
                    w0 *= inv_w[0];
                    w1 *= inv_w[1];
                    w2 *= inv_w[2];
                    const double sum = w0 + w1 + w2;
                    w0 /= sum;
                    w1 /= sum;
                    w2 /= sum;
                }
                const fragment_attributes f{
                    w0 * a[0].r + w1 * a[1].r + w2 * a[2].r, w0 * a[0].g + w1 * a[1].g + w2 * a[2].g,
                    w0 * a[0].b + w1 * a[1].b + w2 * a[2].b, w0 * a[0].z + w1 * a[1].z + w2 * a[2].z};
                write(x, y, flat ? flat_color : rounded(f), id, f.z);
            }
            continue;
        }
        // Incremental: first along each end's edge (by its alpha), then along the column between the two ends.
        const auto edge_end = [&](const scanline_data& end) {
            return stored(mix(a[end.line_index], a[(end.line_index + 1) % 3], end.alpha));
        };
        const fragment_attributes f_low = edge_end(low), f_high = edge_end(high);
        const double span = double(high.u.y) - low.u.y;
        for (int y = y_first; y <= y_last; ++y) {
            const double t = span > 0.0 ? (double(y) - low.u.y) / span : 0.0;
            const fragment_attributes f = mix(f_low, f_high, t);
            write(x, y, flat ? flat_color : rounded(f), id, f.z);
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

void image_drawable_zbuffer::line(const p2d& u0, const p2d& u1, const color& c0, const color& c1, double z0,
                                  double z1) {
    raster_line(u0, u1, fragment_attributes::from(c0, z0), fragment_attributes::from(c1, z1), take_primitive_id());
}

void image_drawable_zbuffer::triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1,
                                      const color& c2, double z0, double z1, double z2, triangle_fill fill) {
    const p2d u[3] = {u0, u1, u2};
    const fragment_attributes a[3] = {fragment_attributes::from(c0, z0), fragment_attributes::from(c1, z1),
                                      fragment_attributes::from(c2, z2)};
    raster_triangle(u, a, fill, take_primitive_id());
}

}  // namespace cpu_renderer
