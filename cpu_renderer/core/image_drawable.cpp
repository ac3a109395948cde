#include "image_drawable.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cpu_renderer {

image_drawable::image_drawable(int width, int height)
    : image(width, height), primitive_id_(static_cast<std::size_t>(width) * height, -1) {}

void image_drawable::line(const p2d& u0, const p2d& u1, const color& c) {
    line(u0, u1, c, c);
}

void image_drawable::set_program(const program_settings& settings) {
    program_ = fragment_program(settings);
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

// (1 - t) a + t b computed in the scalar type S (the `scalar` knob: float or double); the colour channels as
// the programmable interpolation P blends them.
template <typename S, typename P>
fragment_attributes mix_in(const fragment_attributes& a, const fragment_attributes& b, double t_, const P& program) {
    const S t = static_cast<S>(t_), u = S(1) - t;
    const auto m = [&](double p, double q) {
        return static_cast<double>(u * static_cast<S>(p) + t * static_cast<S>(q));
    };
    const auto c = [&](double p, double q) {
        return static_cast<double>(program.template blend<S>(static_cast<S>(p), static_cast<S>(q), t));
    };
    fragment_attributes f{c(a.r, b.r), c(a.g, b.g), c(a.b, b.b), m(a.z, b.z), m(a.w, b.w)};
    add_shading_varyings(f, a, static_cast<double>(u));
    add_shading_varyings(f, b, static_cast<double>(t));
    return f;
}

// The direct barycentric interpolation at pixel (x, y) in S: the lab's determinant ratios, then (perspective)
// each weight divided by its vertex's w and renormalised; z kept affine when the depth is GL's window z.
template <typename S>
fragment_attributes barycentric_at(S x, S y, const S v[6], S denominator, const fragment_attributes a[3],
                                   bool perspective, bool affine_z) {
    const S ax = v[0], ay = v[1], bx = v[2], by = v[3], cx = v[4], cy = v[5];
    S w[3] = {((x - cx) * (by - cy) - (y - cy) * (bx - cx)) / denominator,
              ((x - cx) * (cy - ay) - (y - cy) * (cx - ax)) / denominator,
              ((x - bx) * (ay - by) - (y - by) * (ax - bx)) / denominator};
    const auto at = [&](const S* weights, double fragment_attributes::*channel) {
        return static_cast<double>(weights[0] * static_cast<S>(a[0].*channel) +
                                   weights[1] * static_cast<S>(a[1].*channel) +
                                   weights[2] * static_cast<S>(a[2].*channel));
    };
    const double z_affine = at(w, &fragment_attributes::z);
    if (perspective) {
        for (int i = 0; i < 3; ++i) w[i] /= static_cast<S>(a[i].w);
        const S sum = w[0] + w[1] + w[2];
        for (S& wi : w) wi /= sum;
    }
    fragment_attributes f{at(w, &fragment_attributes::r), at(w, &fragment_attributes::g),
                          at(w, &fragment_attributes::b), affine_z ? z_affine : at(w, &fragment_attributes::z), 1.0};
    for (int i = 0; i < 3; ++i) add_shading_varyings(f, a[i], static_cast<double>(w[i]));
    return f;
}

color rounded(const fragment_attributes& a) {
    return {to_channel(a.r), to_channel(a.g), to_channel(a.b)};
}

// The lab's color holds integers: an interpolated colour is rounded where it is stored.
fragment_attributes stored(const fragment_attributes& a) {
    const color c = rounded(a);
    fragment_attributes f = a;
    f.r = c.r;
    f.g = c.g;
    f.b = c.b;
    return f;
}
}  // namespace

void image_drawable::raster_line(const p2d& u0, const p2d& u1, const fragment_attributes& a0,
                                 const fragment_attributes& a1, std::int32_t id, bool perspective) {
    with_program(program_, [&](const auto& program) { raster_line_with(program, u0, u1, a0, a1, id, perspective); });
}

template <typename P>
void image_drawable::raster_line_with(const P& program, const p2d& u0, const p2d& u1, const fragment_attributes& a0,
                                      const fragment_attributes& a1, std::int32_t id, bool perspective) {
    for (const pixel_interp& p : algorithm::bresenham(u0, u1, window())) {
        double t = std::isnan(p.alpha) ? 0.0 : std::fmin(1.0, std::fmax(0.0, p.alpha));
        const double t_affine = t;
        if (perspective) t = (t / a1.w) / ((1.0 - t) / a0.w + t / a1.w);
        fragment_attributes f =
            single_precision_ ? mix_in<float>(a0, a1, t, program) : mix_in<double>(a0, a1, t, program);
        if (affine_depth()) f.z = (1.0 - t_affine) * a0.z + t_affine * a1.z;
        write(p.u.x, p.u.y, program.fragment(fragment_color(f), 1.0 - f.rim), id, f.z, f.uv);
    }
}

color image_drawable::fragment_color(const fragment_attributes& f) const {
    color c = rounded(f);
    if (fragment_shading_) {
        const v3 position{f.p[0], f.p[1], f.p[2]};
        const v3 normal = v3{f.n[0], f.n[1], f.n[2]}.normalized();
        const v3 to_camera = orthographic_ ? v3{0.0, 0.0, -1.0} : (-position).normalized();
        const shaded_color s = shading(position, normal, to_camera, c, sha_, light_);
        c = {to_channel(s.r), to_channel(s.g), to_channel(s.b)};
    }
    if (texture_ != nullptr) {
        // GL_MODULATE on 8-bit values: texel * colour / 255, rounded.
        const color t = texture_->sample(f.uv[0], f.uv[1], texture_arithmetic_);
        const auto modulate = [](int texel, int channel) { return to_channel(texel * channel / 255.0); };
        c = {modulate(t.r, c.r), modulate(t.g, c.g), modulate(t.b, c.b)};
    }
    return c;
}

void image_drawable::set_depth_model(depth_mode mode, depth_format format, double far) {
    if (!(far > 0.0) || !std::isfinite(far))
        throw std::invalid_argument("set_depth_model: far must be positive and finite, got " + std::to_string(far));
    depth_mode_ = mode;
    depth_far_ = far;
    if (format == depth_format::unorm24 && !depth_.empty())
        key_.assign(depth_.size(), std::uint32_t{1} << 24);
    else
        key_.clear();
}

void image_drawable::set_raster(raster_mode mode, int subpixel_bits) {
    if (subpixel_bits < 0 || subpixel_bits > 16)
        throw std::invalid_argument("subpixel_bits must be in 0..16, got " + std::to_string(subpixel_bits));
    raster_ = mode;
    subpixel_bits_ = subpixel_bits;
}

namespace {
// Rasterizes one triangle given in GL window coordinates (y up) with its attributes and clip w.
// The varyings at a covered pixel centre in S: barycentric weights of the centre in the unsnapped float
// triangle (as llvmpipe sets up its planes), perspective-corrected when asked.
template <typename S>
fragment_attributes halfspace_at(S cx, S cy, const S v[6], S area, const fragment_attributes* a[3], const double w[3],
                                 bool perspective, bool affine_z) {
    const S x0 = v[0], y0 = v[1], x1 = v[2], y1 = v[3], x2 = v[4], y2 = v[5];
    S b[3] = {((x1 - cx) * (y2 - cy) - (x2 - cx) * (y1 - cy)) / area,
              ((x2 - cx) * (y0 - cy) - (x0 - cx) * (y2 - cy)) / area, S(0)};
    b[2] = S(1) - b[0] - b[1];
    const auto at = [&](double fragment_attributes::*channel) {
        return static_cast<double>(b[0] * static_cast<S>(a[0]->*channel) + b[1] * static_cast<S>(a[1]->*channel) +
                                   b[2] * static_cast<S>(a[2]->*channel));
    };
    const double z_affine = at(&fragment_attributes::z);
    if (perspective) {
        for (int i = 0; i < 3; ++i) b[i] /= static_cast<S>(w[i]);
        const S sum = b[0] + b[1] + b[2];
        for (S& bi : b) bi /= sum;
    }
    fragment_attributes f{at(&fragment_attributes::r), at(&fragment_attributes::g), at(&fragment_attributes::b),
                          affine_z ? z_affine : at(&fragment_attributes::z), 1.0};
    for (int i = 0; i < 3; ++i) add_shading_varyings(f, *a[i], static_cast<double>(b[i]));
    return f;
}

// Rasterizes one triangle given in GL window coordinates (y up) with its attributes and clip w. Coverage comes
// from the snapped edge functions, the varyings from the unsnapped positions.
// The lab's incremental interpolation on the half-space rasterizer's coverage: in each pixel column, the values
// where the column's centre line crosses the triangle's lowest and highest edges (interpolated along those
// edges, colours stored as the lab's integer colour), then linearly along the column.
struct column_ends {
    bool valid = false;
    double y_low = 0.0, y_high = 0.0;
    fragment_attributes low, high;
};

template <typename S, typename P>
std::vector<column_ends> incremental_columns(const gl_window_triangle& t, const fragment_attributes* a[3],
                                             std::int64_t x0, std::int64_t x1, const P& program) {
    std::vector<column_ends> columns(static_cast<std::size_t>(x1 - x0 + 1));
    for (std::int64_t px = x0; px <= x1; ++px) {
        const double cx = px + 0.5;
        column_ends& c = columns[static_cast<std::size_t>(px - x0)];
        for (int e = 0; e < 3; ++e) {
            const int i = e, j = (e + 1) % 3;
            const double xa = t.x[i], xb = t.x[j];
            if (xa == xb || cx < std::min(xa, xb) || cx > std::max(xa, xb)) continue;
            const double s = (cx - xa) / (xb - xa);
            const double y = t.y[i] + s * (t.y[j] - t.y[i]);
            const fragment_attributes f = stored(mix_in<S>(*a[i], *a[j], s, program));
            if (!c.valid || y < c.y_low) c.y_low = y, c.low = f;
            if (!c.valid || y > c.y_high) c.y_high = y, c.high = f;
            c.valid = true;
        }
    }
    return columns;
}

template <typename P, typename Write>
void fill_halfspace(const P& program, const gl_window_triangle& t, const fragment_attributes* a[3], const double w[3],
                    bool perspective, int width, int height, int subpixel_bits, Write&& write,
                    bool cull_back_faces = false, bool affine_z = false, bool single = false,
                    bool incremental = false) {
    const halfspace_triangle tri(t, subpixel_bits);
    if (tri.empty() || (cull_back_faces && tri.clockwise())) return;
    const std::int64_t cx0 = std::max<std::int64_t>(0, tri.x_min()),
                       cx1 = std::min<std::int64_t>(width - 1, tri.x_max());
    std::vector<column_ends> columns;
    if (incremental && cx0 <= cx1)
        columns = single ? incremental_columns<float>(t, a, cx0, cx1, program)
                         : incremental_columns<double>(t, a, cx0, cx1, program);
    const double vd[6] = {t.x[0], t.y[0], t.x[1], t.y[1], t.x[2], t.y[2]};
    const float vf[6] = {t.x[0], t.y[0], t.x[1], t.y[1], t.x[2], t.y[2]};
    const double area_d = (vd[2] - vd[0]) * (vd[5] - vd[1]) - (vd[4] - vd[0]) * (vd[3] - vd[1]);
    const float area_f = (vf[2] - vf[0]) * (vf[5] - vf[1]) - (vf[4] - vf[0]) * (vf[3] - vf[1]);
    tri.rasterize(0, width - 1, 0, height - 1, [&](std::int64_t px, std::int64_t py_gl, const int128*) {
        if (!columns.empty()) {
            const column_ends& c = columns[static_cast<std::size_t>(px - cx0)];
            if (c.valid) {
                const double span = c.y_high - c.y_low;
                const double s = span > 0.0 ? (py_gl + 0.5 - c.y_low) / span : 0.0;
                const fragment_attributes f =
                    single ? mix_in<float>(c.low, c.high, s, program) : mix_in<double>(c.low, c.high, s, program);
                write(static_cast<int>(px), height - 1 - static_cast<int>(py_gl), f);
                return;
            }
        }
        const fragment_attributes f =
            single ? halfspace_at<float>(float(px) + 0.5f, float(py_gl) + 0.5f, vf, area_f, a, w, perspective, affine_z)
                   : halfspace_at<double>(px + 0.5, py_gl + 0.5, vd, area_d, a, w, perspective, affine_z);
        write(static_cast<int>(px), height - 1 - static_cast<int>(py_gl), f);
    });
}
}  // namespace

void image_drawable::raster_triangle_window(const float x[3], const float y[3], const fragment_attributes a[3],
                                            triangle_fill fill, std::int32_t id, int subpixel_bits) {
    with_program(program_,
                 [&](const auto& program) { raster_triangle_window_with(program, x, y, a, fill, id, subpixel_bits); });
}

template <typename P>
void image_drawable::raster_triangle_window_with(const P& program, const float x[3], const float y[3],
                                                 const fragment_attributes a[3], triangle_fill fill, std::int32_t id,
                                                 int subpixel_bits) {
    fill = program_fill(fill, P::successive_only);
    // GL's window frame is bottom-up: y_gl = H - y.
    gl_window_triangle t{};
    const fragment_attributes* pa[3] = {&a[0], &a[1], &a[2]};
    double w[3];
    for (int k = 0; k < 3; ++k) {
        t.x[k] = x[k];
        t.y[k] = static_cast<float>(height()) - y[k];
        w[k] = a[k].w;
    }
    const bool flat = fill == triangle_fill::flat;
    const color flat_color = rounded(a[0]);
    fill_halfspace(
        program, t, pa, w, fill == triangle_fill::perspective, width(), height(), subpixel_bits,
        [&](int column, int row, const fragment_attributes& f) {
            write(column, row, program.fragment(flat ? flat_color : fragment_color(f), 1.0 - f.rim), id, f.z, f.uv);
        },
        false, affine_depth(), single_precision_, fill == triangle_fill::incremental);
}

void image_drawable::raster_triangle_clip(const clip_space_vertex v[3], triangle_fill fill, std::int32_t id,
                                          int subpixel_bits, bool cull_back_faces, std::vector<float>* clipped) {
    with_program(program_, [&](const auto& program) {
        raster_triangle_clip_with(program, v, fill, id, subpixel_bits, cull_back_faces, clipped);
    });
}

template <typename P>
void image_drawable::raster_triangle_clip_with(const P& program, const clip_space_vertex v[3], triangle_fill fill,
                                               std::int32_t id, int subpixel_bits, bool cull_back_faces,
                                               std::vector<float>* clipped) {
    fill = program_fill(fill, P::successive_only);
    const bool perspective = fill == triangle_fill::perspective;
    const std::vector<clip_space_vertex> polygon = clip_triangle_like_mesa(v, !perspective);
    if (clipped != nullptr) clipped->clear();
    if (polygon.size() < 3) return;
    const viewport_transform viewport = viewport_transform::for_size(width(), height());
    std::vector<float> wx(polygon.size()), wy(polygon.size());
    std::vector<fragment_attributes> attributes(polygon.size());
    for (std::size_t k = 0; k < polygon.size(); ++k) {
        float window[3];
        viewport.apply(polygon[k].pos, window, polygon[k].original && host_has_fma());
        wx[k] = window[0];
        wy[k] = window[1];
        if (clipped != nullptr) clipped->insert(clipped->end(), {window[0], window[1]});
        const float* at = polygon[k].attr;
        // GL's window z comes from the position (the viewport maps NDC z to [0, 1]).
        attributes[k] = {at[0], at[1], at[2], affine_depth() ? window[2] : at[3], polygon[k].pos[3]};
        for (int i = 0; i < 3; ++i) {
            attributes[k].n[i] = at[4 + i];
            attributes[k].p[i] = at[7 + i];
        }
        attributes[k].uv[0] = at[10];
        attributes[k].uv[1] = at[11];
        attributes[k].rim = at[12];
    }
    const bool flat = fill == triangle_fill::flat;
    const color flat_color = rounded(attributes[0]);
    // Emitted as Mesa emits a clipped polygon: (poly[i-1], poly[i], poly[0]).
    for (std::size_t i = 2; i < polygon.size(); ++i) {
        const std::size_t k[3] = {i - 1, i, 0};
        gl_window_triangle t{};
        const fragment_attributes* pa[3];
        double w[3];
        for (int j = 0; j < 3; ++j) {
            t.x[j] = wx[k[j]];
            t.y[j] = wy[k[j]];
            pa[j] = &attributes[k[j]];
            w[j] = attributes[k[j]].w;
        }
        fill_halfspace(
            program, t, pa, w, perspective, width(), height(), subpixel_bits,
            [&](int column, int row, const fragment_attributes& f) {
                write(column, row, program.fragment(flat ? flat_color : fragment_color(f), 1.0 - f.rim), id, f.z, f.uv);
            },
            cull_back_faces, affine_depth(), single_precision_, fill == triangle_fill::incremental);
    }
}

void image_drawable::raster_triangle(const p2d u[3], const fragment_attributes a[3], triangle_fill fill,
                                     std::int32_t id) {
    with_program(program_, [&](const auto& program) { raster_triangle_with(program, u, a, fill, id); });
}

template <typename P>
void image_drawable::raster_triangle_with(const P& program, const p2d u[3], const fragment_attributes a[3],
                                          triangle_fill fill, std::int32_t id) {
    fill = program_fill(fill, P::successive_only);
    if (raster_ == raster_mode::halfspace) {
        // GL's path for the 2D stages, as the reference's vertex shader feeds it: the lab's pixel (x, y) is the
        // window position (x + 1/2, H - y - 1/2), handed over in clip space as window / viewport * 2 - 1.
        clip_space_vertex v[3];
        const float w = static_cast<float>(width()), h = static_cast<float>(height());
        for (int k = 0; k < 3; ++k) {
            const float wx = static_cast<float>(u[k].x + 0.5), wy = static_cast<float>(height() - u[k].y - 0.5);
            v[k] = {{wx / w * 2.0f - 1.0f, wy / h * 2.0f - 1.0f, 0.0f, 1.0f},
                    {static_cast<float>(a[k].r), static_cast<float>(a[k].g), static_cast<float>(a[k].b),
                     static_cast<float>(a[k].z)}};
        }
        raster_triangle_clip_with(program, v, fill, id, subpixel_bits_, false, nullptr);
        return;
    }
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
    const bool affine_z = affine_depth();  // GL's window z is affine in screen space whatever the colours do
    if (perspective) fill = triangle_fill::barycentric;
    // The set-up in the `scalar` knob's type.
    const double setup_d[6] = {ax, ay, bx, by, cx, cy};
    const float setup_f[6] = {float(ax), float(ay), float(bx), float(by), float(cx), float(cy)};
    const float denominator_f =
        (setup_f[0] - setup_f[4]) * (setup_f[3] - setup_f[5]) - (setup_f[1] - setup_f[5]) * (setup_f[2] - setup_f[4]);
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
            const color c = program.fragment(flat_color, 1.0);
            for (int y = y_first; y <= y_last; ++y) write(x, y, c, id, 0.0);
            continue;
        }
        if (fill == triangle_fill::barycentric) {
            for (int y = y_first; y <= y_last; ++y) {
                const fragment_attributes f =
                    single_precision_
                        ? barycentric_at<float>(float(x), float(y), setup_f, static_cast<float>(denominator_f), a,
                                                perspective, affine_z)
                        : barycentric_at<double>(double(x), double(y), setup_d, denominator, a, perspective, affine_z);
                write(x, y, program.fragment(flat ? flat_color : fragment_color(f), 1.0 - f.rim), id, f.z, f.uv);
            }
            continue;
        }
        // Incremental: first along each end's edge (by its alpha), then along the column between the two ends.
        const auto mix_s = [&](const fragment_attributes& p, const fragment_attributes& q, double t) {
            return single_precision_ ? mix_in<float>(p, q, t, program) : mix_in<double>(p, q, t, program);
        };
        const auto edge_end = [&](const scanline_data& end) {
            return stored(mix_s(a[end.line_index], a[(end.line_index + 1) % 3], end.alpha));
        };
        const fragment_attributes f_low = edge_end(low), f_high = edge_end(high);
        const double span = double(high.u.y) - low.u.y;
        for (int y = y_first; y <= y_last; ++y) {
            const double t = span > 0.0 ? (double(y) - low.u.y) / span : 0.0;
            const fragment_attributes f = mix_s(f_low, f_high, t);
            write(x, y, program.fragment(flat ? flat_color : fragment_color(f), 1.0 - f.rim), id, f.z, f.uv);
        }
    }
}

template <typename INTERP_COLOR>
void image_drawable::line(const p2d& u0, const p2d& u1, const color& c0, const color& c1,
                          const INTERP_COLOR& interpolation) {
    raster_line_with(interpolation, u0, u1, fragment_attributes::from(c0), fragment_attributes::from(c1),
                     take_primitive_id(), false);
}

template <typename INTERP_COLOR>
void image_drawable::triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1,
                              const color& c2, const INTERP_COLOR& interpolation, triangle_fill fill) {
    const p2d u[3] = {u0, u1, u2};
    const fragment_attributes a[3] = {fragment_attributes::from(c0), fragment_attributes::from(c1),
                                      fragment_attributes::from(c2)};
    raster_triangle_with(interpolation, u, a, fill, take_primitive_id());
}

// The fixed set of programmable interpolations the template entry points are compiled for.
#define CPU_RENDERER_INSTANTIATE(P)                                                                           \
    template void image_drawable::line<P>(const p2d&, const p2d&, const color&, const color&, const P&);      \
    template void image_drawable::triangle<P>(const p2d&, const p2d&, const p2d&, const color&, const color&, \
                                              const color&, const P&, triangle_fill);
CPU_RENDERER_INSTANTIATE(linear_interpolation)
CPU_RENDERER_INSTANTIATE(step_interpolation)
CPU_RENDERER_INSTANTIATE(cartoon_interpolation)
CPU_RENDERER_INSTANTIATE(posterize_interpolation)
CPU_RENDERER_INSTANTIATE(function_pointer_interpolation)
CPU_RENDERER_INSTANTIATE(std_function_interpolation)
#undef CPU_RENDERER_INSTANTIATE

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
