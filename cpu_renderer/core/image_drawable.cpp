#include "image_drawable.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "choose.hpp"
#include "fork_join.hpp"
#include "prefetch.hpp"

namespace cpu_renderer {

namespace {
// The programs the specialised fills are compiled for (the pointer wrappers, kept to measure dispatch, and the
// step, always incremental, take the general loops).
template <typename P>
constexpr bool specialisable = std::is_same_v<P, linear_interpolation> || std::is_same_v<P, cartoon_interpolation> ||
                               std::is_same_v<P, posterize_interpolation>;
}  // namespace

image_drawable::image_drawable(int width, int height)
    : image(width, height), primitive_id_(static_cast<std::size_t>(width) * height, -1) {}

// The knobs.

void image_drawable::set_state(const render_state& state) {
    state.validate();
    const bool depth_changed =
        state.depth != state_.depth || state.depth_format != state_.depth_format || state.far != state_.far;
    state_ = state;
    program_ = fragment_program(state_.program);
    shader_.arithmetic = state_.texture_arithmetic;
    if (depth_changed) depth_.set_model(state_.depth, state_.depth_format, state_.far);
}

void image_drawable::set_raster(raster_mode mode, int subpixel_bits) {
    check_subpixel_bits(subpixel_bits);
    state_.raster = mode;
    state_.subpixel_bits = subpixel_bits;
}

void image_drawable::set_depth_model(depth_mode mode, depth_format format, double far) {
    check_depth_far(far, "set_depth_model");
    state_.depth = mode;
    state_.depth_format = format;
    state_.far = far;
    depth_.set_model(mode, format, far);
}

void image_drawable::set_program(const program_settings& settings) {
    program_ = fragment_program(settings);
    state_.program = settings;
}

void image_drawable::set_texture(std::shared_ptr<const texture> tex, texture_arithmetic arithmetic) {
    shader_.tex = std::move(tex);
    shader_.arithmetic = state_.texture_arithmetic = arithmetic;
    if (shader_.tex != nullptr)
        texcoords_.assign(2 * static_cast<std::size_t>(width()) * height(), std::numeric_limits<double>::quiet_NaN());
    else
        texcoords_.clear();
}

void image_drawable::set_fragment_shading(const shading_parameters* sha, const light_parameters& light,
                                          bool orthographic) {
    shader_.per_fragment_lighting = sha != nullptr;
    if (sha != nullptr) shader_.sha = *sha;
    shader_.light = light;
    shader_.orthographic = orthographic;
}

// The lab's 2D calls (questions 1 to 4).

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

// Lines: Bresenham's pixels (lab question 1), the varyings interpolated by alpha (question 2).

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
        // GL spec 14.5.1, eq. 14.4: perspective-correct along the segment.
        if (perspective) t = (t / a1.w) / ((1.0 - t) / a0.w + t / a1.w);
        fragment_attributes f = state_.single_precision ? lerp_varyings<float>(a0, a1, t, program)
                                                        : lerp_varyings<double>(a0, a1, t, program);
        if (affine_depth()) f[varying::depth] = (1.0 - t_affine) * a0[varying::depth] + t_affine * a1[varying::depth];
        shade_and_write(program, p.u.x, p.u.y, f, id);
    }
}

// Triangles: the state's rasterizer.

void image_drawable::raster_triangle(const p2d u[3], const fragment_attributes a[3], triangle_fill fill,
                                     std::int32_t id) {
    const fragment_attributes* const pa[3] = {&a[0], &a[1], &a[2]};
    raster_triangle(u, pa, fill, id);
}

void image_drawable::raster_triangle(const p2d u[3], const fragment_attributes* const a[3], triangle_fill fill,
                                     std::int32_t id) {
    with_program(program_, [&](const auto& program) { raster_triangle_with(program, u, a, fill, id); });
}

template <typename P>
void image_drawable::raster_triangle_with(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                                          triangle_fill fill, std::int32_t id) {
    fill = program_fill(fill, P::successive_only);
    if (state_.raster == raster_mode::halfspace)
        halfspace_triangle_2d(program, u, a, fill, id);
    else
        scanline_triangle(program, u, a, fill, id);
}

// Lab questions 3 and 4: the column scanline between the Bresenham edges, the varyings by direct barycentric
// weights (determinant ratios) or by two successive linear interpolations.
template <typename P>
void image_drawable::scanline_triangle(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                                       triangle_fill fill, std::int32_t id) {
    if (deferring_) {
        if (!deferred_.empty()) fill_deferred_rows();
        deferred_scanlines_.push_back({{u[0], u[1], u[2]}, {*a[0], *a[1], *a[2]}, fill, id});
        return;
    }
    scanline_triangle_columns(program, u, a, fill, id, 0, width() - 1, scanline_);
}

template <typename P>
void image_drawable::scanline_triangle_columns(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                                               triangle_fill fill, std::int32_t id, int col0, int col1,
                                               std::vector<scanline_column>& buffer) {
    const int x_first = std::max(col0, min3(u[0].x, u[1].x, u[2].x));
    const int x_last = std::min(col1, max3(u[0].x, u[1].x, u[2].x));
    if (x_first > x_last) return;
    // The set-up in the `scalar` knob's type; a zero-area triangle has no barycentric coordinates.
    const lab_setup<double> setup_d(u);
    const lab_setup<float> setup_f(u);
    const bool degenerate = setup_d.denominator == 0.0;
    if ((fill == triangle_fill::barycentric || fill == triangle_fill::perspective) && degenerate)
        fill = triangle_fill::incremental;
    // Perspective-correct weights (GL spec 14.6.1): each screen weight divided by its vertex's w, renormalised.
    const bool perspective = fill == triangle_fill::perspective;
    if (perspective) fill = triangle_fill::barycentric;
    // A flat triangle still needs its depth interpolated: barycentrically, or incrementally when degenerate.
    const bool flat = fill == triangle_fill::flat;
    if (flat) fill = degenerate ? triangle_fill::incremental : triangle_fill::barycentric;
    // Only the incremental fill reads the edges' alphas (a hypot each).
    algorithm::triangle_scanline(u[0], u[1], u[2], x_first, x_last, buffer, fill == triangle_fill::incremental);
    const color flat_color = flat ? rounded(*a[0]) : color{};
    const color* flat_fill = flat ? &flat_color : nullptr;
    const fragment_attributes* const* pa = a;
    if constexpr (specialisable<P>) {
        if (!flat && fill == triangle_fill::barycentric && with_specialisation(perspective, [&](auto kind) {
                if constexpr (std::is_same_v<typename decltype(kind)::scalar, float>)
                    scanline_specialised(program, kind, x_first, setup_f, a, id, buffer);
                else
                    scanline_specialised(program, kind, x_first, setup_d, a, id, buffer);
            }))
            return;
    }

    for (std::size_t k = 0; k < buffer.size(); ++k) {
        const scanline_data& low = buffer[k].first;
        const scanline_data& high = buffer[k].second;
        if (low.line_index < 0) continue;
        const int x = x_first + static_cast<int>(k);
        const int y_first = std::max(0, low.u.y), y_last = std::min(height() - 1, high.u.y);
        if (flat && !has_depth()) {  // the 2D flat fill: nothing to interpolate
            const color c = program.fragment(flat_color, 1.0);
            for (int y = y_first; y <= y_last; ++y) write(x, y, c, id, 0.0);
        } else if (fill == triangle_fill::barycentric) {
            for (int y = y_first; y <= y_last; ++y) {
                const fragment_attributes f = state_.single_precision
                                                  ? setup_f.at(float(x), float(y), pa, perspective, affine_depth())
                                                  : setup_d.at(double(x), double(y), pa, perspective, affine_depth());
                shade_and_write(program, x, y, f, id, flat_fill);
            }
        } else {
            scanline_column_incremental(program, x, low, high, a, id, flat_fill);
        }
    }
}

// Lab 4.2, the second method: first along each end's edge (by its alpha), then along the column between them.
template <typename P>
void image_drawable::scanline_column_incremental(const P& program, int x, const scanline_data& low,
                                                 const scanline_data& high, const fragment_attributes* const a[3],
                                                 std::int32_t id, const color* flat) {
    const auto lerp = [&](const fragment_attributes& p, const fragment_attributes& q, double t) {
        return state_.single_precision ? lerp_varyings<float>(p, q, t, program)
                                       : lerp_varyings<double>(p, q, t, program);
    };
    const auto edge_end = [&](const scanline_data& end) {
        return stored(lerp(*a[end.line_index], *a[(end.line_index + 1) % 3], end.alpha));
    };
    const fragment_attributes f_low = edge_end(low), f_high = edge_end(high);
    const double span = double(high.u.y) - low.u.y;
    const int y_first = std::max(0, low.u.y), y_last = std::min(height() - 1, high.u.y);
    for (int y = y_first; y <= y_last; ++y) {
        const double t = span > 0.0 ? (double(y) - low.u.y) / span : 0.0;
        shade_and_write(program, x, y, lerp(f_low, f_high, t), id, flat);
    }
}

// GL's path for the 2D stages, as the reference's vertex shader feeds it: the lab's pixel (x, y) is the window
// position (x + 1/2, H - y - 1/2), handed over in clip space as window / viewport * 2 - 1.
template <typename P>
void image_drawable::halfspace_triangle_2d(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                                           triangle_fill fill, std::int32_t id) {
    clip_space_vertex v[3];
    const float w = static_cast<float>(width()), h = static_cast<float>(height());
    for (int k = 0; k < 3; ++k) {
        const float wx = static_cast<float>(u[k].x + 0.5), wy = static_cast<float>(height() - u[k].y - 0.5);
        v[k] = {{wx / w * 2.0f - 1.0f, wy / h * 2.0f - 1.0f, 0.0f, 1.0f}, {}};
        for (int i = varying::red; i <= varying::depth; ++i) v[k].attr[i] = static_cast<float>((*a[k])[i]);
    }
    raster_triangle_clip_with(program, v, {fill, state_.subpixel_bits, false, state_.strict_ties}, id, nullptr);
}

void image_drawable::raster_triangle_window(const float x[3], const float y[3], const fragment_attributes a[3],
                                            const triangle_setup& setup, std::int32_t id) {
    with_program(program_, [&](const auto& program) {
        triangle_setup s = setup;
        s.fill = program_fill(s.fill, std::decay_t<decltype(program)>::successive_only);
        // GL's window frame is bottom-up: y_gl = H - y.
        float y_gl[3];
        for (int k = 0; k < 3; ++k) y_gl[k] = static_cast<float>(height()) - y[k];
        const fragment_attributes* const pa[3] = {&a[0], &a[1], &a[2]};
        const color flat_color = rounded(a[0]);
        const halfspace_triangle tri(gl_window_triangle{{x[0], x[1], x[2]}, {y_gl[0], y_gl[1], y_gl[2]}},
                                     s.subpixel_bits, s.strict_ties);
        fill_halfspace(program, tri, x, y_gl, pa, s, id, s.fill == triangle_fill::flat ? &flat_color : nullptr);
    });
}

void image_drawable::raster_triangle_clip(const clip_space_vertex v[3], const triangle_setup& setup, std::int32_t id,
                                          std::vector<float>* clipped) {
    with_program(program_, [&](const auto& program) { raster_triangle_clip_with(program, v, setup, id, clipped); });
}

template <typename P>
void image_drawable::raster_triangle_clip_with(const P& program, const clip_space_vertex v[3], triangle_setup setup,
                                               std::int32_t id, std::vector<float>* clipped) {
    setup.fill = program_fill(setup.fill, P::successive_only);
    if (clipped != nullptr) clipped->clear();
    // A triangle inside the view volume (most of them) is its own clipped polygon: no clipping, no copy.
    const clip_space_vertex* polygon = v;
    std::size_t n = 3;
    if ((clip_mask(v[0].pos) | clip_mask(v[1].pos) | clip_mask(v[2].pos)) != 0) {
        clipped_polygon_ = clip_triangle_like_mesa(v, setup.fill != triangle_fill::perspective);
        polygon = clipped_polygon_.data();
        n = clipped_polygon_.size();
    }
    if (n < 3) return;
    // The viewport transform (GL spec 13.8); GL's window z comes from the position.
    const viewport_transform viewport = viewport_transform::for_size(width(), height());
    window_x_.resize(n);
    window_y_.resize(n);
    window_z_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        float window[3];
        viewport.apply(polygon[k].pos, window, polygon[k].original && host_has_fma());
        window_x_[k] = window[0];
        window_y_[k] = window[1];
        window_z_[k] = window[2];
        if (clipped != nullptr) clipped->insert(clipped->end(), {window[0], window[1]});
    }
    // Emitted as Mesa emits a clipped polygon: (poly[i-1], poly[i], poly[0]). A lone triangle is set up (snapped,
    // culled, rejected when of zero area) before its varyings are converted.
    const auto fan = [&](std::size_t i, float x[3], float y[3]) {
        const std::size_t k[3] = {i - 1, i, 0};
        for (int j = 0; j < 3; ++j) x[j] = window_x_[k[j]], y[j] = window_y_[k[j]];
    };
    const auto set_up = [&](const float x[3], const float y[3]) {
        return halfspace_triangle(gl_window_triangle{{x[0], x[1], x[2]}, {y[0], y[1], y[2]}}, setup.subpixel_bits,
                                  setup.strict_ties);
    };
    const auto varyings = [&](std::size_t k, fragment_attributes& a) {
        for (int i = 0; i < varying::count; ++i) a[i] = polygon[k].attr[i];
        if (affine_depth()) a[varying::depth] = window_z_[k];
        a.w = polygon[k].pos[3];
    };
    if (n == 3) {
        float x[3], y[3];
        fan(2, x, y);
        const halfspace_triangle tri = set_up(x, y);
        if (tri.empty() || (setup.cull_back_faces && tri.clockwise())) return;
        fragment_attributes attributes[3];
        for (std::size_t k = 0; k < 3; ++k) varyings(k, attributes[k]);
        const color flat_color = setup.fill == triangle_fill::flat ? rounded(attributes[0]) : color{};
        const fragment_attributes* const pa[3] = {&attributes[1], &attributes[2], &attributes[0]};
        fill_halfspace(program, tri, x, y, pa, setup, id, setup.fill == triangle_fill::flat ? &flat_color : nullptr);
        return;
    }
    window_attributes_.resize(n);
    for (std::size_t k = 0; k < n; ++k) varyings(k, window_attributes_[k]);
    const color flat_color = setup.fill == triangle_fill::flat ? rounded(window_attributes_[0]) : color{};
    const color* flat = setup.fill == triangle_fill::flat ? &flat_color : nullptr;
    for (std::size_t i = 2; i < n; ++i) {
        float x[3], y[3];
        fan(i, x, y);
        const halfspace_triangle tri = set_up(x, y);
        const fragment_attributes* const pa[3] = {&window_attributes_[i - 1], &window_attributes_[i],
                                                  &window_attributes_[0]};
        fill_halfspace(program, tri, x, y, pa, setup, id, flat);
    }
}

void image_drawable::raster_face(const gl_vertex* const v[3], const clip_space_vertex* const c[3],
                                 const triangle_setup& setup, std::int32_t id, std::vector<float>* clipped) {
    if (needs_clipping(v)) {
        const clip_space_vertex copy[3] = {*c[0], *c[1], *c[2]};
        raster_triangle_clip(copy, setup, id, clipped);
        return;
    }
    if (clipped != nullptr) {
        clipped->clear();
        for (int k = 0; k < 3; ++k) clipped->insert(clipped->end(), {v[k]->window[0], v[k]->window[1]});
    }
    // Mesa's fan of a lone triangle: (v1, v2, v0).
    const gl_vertex* const t[3] = {v[1], v[2], v[0]};
    const clip_space_vertex* const tc[3] = {c[1], c[2], c[0]};
    const std::int64_t fx[3] = {t[0]->fx, t[1]->fx, t[2]->fx}, fy[3] = {t[0]->fy, t[1]->fy, t[2]->fy};
    // A triangle whose box holds no pixel centre covers nothing: it is neither set up nor are its varyings read.
    const snapped_box box(fx, fy, setup.subpixel_bits);
    if (box.misses_image(width(), height())) return;
    const halfspace_triangle tri(fx, fy, box, setup.subpixel_bits, setup.strict_ties);
    if (tri.empty() || (setup.cull_back_faces && tri.clockwise())) return;
    const bool extra = reads_extra_varyings();
    if (!extra && !deferring_) {
        fill_face_rows(tri, t, setup, id, 0, height() - 1, columns_);
        return;
    }
    fragment_attributes attributes[3];
    for (int k = 0; k < 3; ++k) {
        if (extra)
            for (int i = varying::first_extra; i < varying::count; ++i) attributes[k][i] = tc[k]->attr[i];
        for (int i = varying::red; i <= varying::depth; ++i) attributes[k][i] = t[k]->lab[i];
        attributes[k].w = t[k]->w;
    }
    const float x[3] = {t[0]->window[0], t[1]->window[0], t[2]->window[0]};
    const float y[3] = {t[0]->window[1], t[1]->window[1], t[2]->window[1]};
    const fragment_attributes* const pa[3] = {&attributes[0], &attributes[1], &attributes[2]};
    const color flat_color = setup.fill == triangle_fill::flat ? rounded(attributes[2]) : color{};
    with_program(program_, [&](const auto& program) {
        triangle_setup s = setup;
        s.fill = program_fill(s.fill, std::decay_t<decltype(program)>::successive_only);
        fill_halfspace(program, tri, x, y, pa, s, id, s.fill == triangle_fill::flat ? &flat_color : nullptr);
    });
}

void image_drawable::set_simd(simd_level level) {
    if (!simd_supported(level)) throw std::invalid_argument("simd: this CPU has no AVX2");
    simd_ = level;
}

bool image_drawable::reads_extra_varyings() const {
    if (shader_.per_fragment_lighting || shader_.tex != nullptr) return true;
    bool facing = false;
    with_program(program_, [&](const auto& program) { facing = std::decay_t<decltype(program)>::uses_facing; });
    return facing;
}

// One triangle in GL window coordinates (y up): coverage from the snapped edge functions (raster_halfspace), the
// varyings from the unsnapped positions (interpolate): barycentric, or the lab's incremental columns.
template <typename P>
void image_drawable::fill_halfspace(const P& program, const halfspace_triangle& tri, const float x[3],
                                    const float y_gl[3], const fragment_attributes* const a[3],
                                    const triangle_setup& setup, std::int32_t id, const color* flat) {
    if (tri.empty() || (setup.cull_back_faces && tri.clockwise())) return;
    if (deferring_) {
        if (!deferred_scanlines_.empty()) fill_deferred_columns();
        deferred_.push_back({tri,
                             {x[0], x[1], x[2]},
                             {y_gl[0], y_gl[1], y_gl[2]},
                             {},
                             setup,
                             id,
                             flat != nullptr,
                             flat != nullptr ? *flat : color{}});
        float(&record)[3][varying::count + 1] = deferred_.back().a;
        for (int k = 0; k < 3; ++k) {
            for (int i = 0; i < varying::count; ++i) record[k][i] = static_cast<float>((*a[k])[i]);
            record[k][varying::count] = static_cast<float>(a[k]->w);
        }
        return;
    }
    fill_halfspace_rows(program, tri, x, y_gl, a, setup, id, flat, 0, height() - 1, columns_);
}

template <typename P>
void image_drawable::fill_halfspace_rows(const P& program, const halfspace_triangle& tri, const float x[3],
                                         const float y_gl[3], const fragment_attributes* const a[3],
                                         const triangle_setup& setup, std::int32_t id, const color* flat,
                                         std::int64_t row0, std::int64_t row1, std::vector<column_ends>& columns) {
    const bool perspective = setup.fill == triangle_fill::perspective;
    if constexpr (specialisable<P>) {
        if (flat == nullptr && (setup.fill == triangle_fill::barycentric || perspective) &&
            with_specialisation(perspective, [&](auto kind) {
                fill_halfspace_specialised(program, kind, tri, x, y_gl, a, id, row0, row1);
            }))
            return;
    }
    const std::int64_t cx0 = std::max<std::int64_t>(0, tri.x_min()),
                       cx1 = std::min<std::int64_t>(width() - 1, tri.x_max());
    const bool incremental = setup.fill == triangle_fill::incremental && cx0 <= cx1;
    if (incremental) {
        if (state_.single_precision)
            incremental_columns<float>(x, y_gl, a, cx0, cx1, program, columns);
        else
            incremental_columns<double>(x, y_gl, a, cx0, cx1, program, columns);
    }
    const plane_setup<double> setup_d(x, y_gl);
    const plane_setup<float> setup_f(x, y_gl);
    tri.rasterize(0, width() - 1, row0, row1, [&](std::int64_t px, std::int64_t py_gl) {
        const int column = static_cast<int>(px), row = height() - 1 - static_cast<int>(py_gl);
        const column_ends* c = incremental ? &columns[static_cast<std::size_t>(px - cx0)] : nullptr;
        if (c != nullptr && c->valid) {
            const double span = c->y_high - c->y_low;
            const double s = span > 0.0 ? (py_gl + 0.5 - c->y_low) / span : 0.0;
            const fragment_attributes f = state_.single_precision ? lerp_varyings<float>(c->low, c->high, s, program)
                                                                  : lerp_varyings<double>(c->low, c->high, s, program);
            shade_and_write(program, column, row, f, id, flat);
            return;
        }
        const fragment_attributes f =
            state_.single_precision ? setup_f.at(float(px) + 0.5f, float(py_gl) + 0.5f, a, perspective, affine_depth())
                                    : setup_d.at(px + 0.5, py_gl + 0.5, a, perspective, affine_depth());
        shade_and_write(program, column, row, f, id, flat);
    });
}

// A specialisation of the barycentric fill: the scalar type S of the lab's attributes, perspective-correct
// weights, GL's affine window z beside them, per-fragment lighting, the texture.
template <typename S, bool Perspective, bool AffineZ, bool Lit, bool Textured>
struct specialisation {
    using scalar = S;
    static constexpr bool perspective = Perspective, affine_z = AffineZ, lit = Lit, textured = Textured;
};

template <typename F>
bool image_drawable::with_specialisation(bool perspective, F&& f) const {
    if (!has_depth()) return false;  // the 2D stages keep the general loop
    choose(state_.single_precision, [&](auto single) {
        choose(perspective, [&](auto persp) {
            choose(perspective && affine_depth(), [&](auto affine) {
                choose(shader_.per_fragment_lighting, [&](auto lit) {
                    choose(shader_.tex != nullptr, [&](auto textured) {
                        using S = std::conditional_t<decltype(single)::value, float, double>;
                        f(specialisation<S, decltype(persp)::value, decltype(affine)::value, decltype(lit)::value,
                                         decltype(textured)::value>{});
                    });
                });
            });
        });
    });
    return true;
}

// What barycentric_varyings computes and shade_and_write does with it, for the varyings the draw reads only, in
// the same order of operations: b are the fragment's screen-space weights, lab[k] vertex k's colour and depth in
// S, w[k] its clip w in S.
template <typename P, typename K>
void image_drawable::barycentric_fragment(const P& program, K, typename K::scalar b[3],
                                          const typename K::scalar lab[3][4], const typename K::scalar w[3],
                                          const fragment_attributes* const a[3], int x, int row, std::int32_t id) {
    using S = typename K::scalar;
    const auto at = [&](int i) { return static_cast<double>(b[0] * lab[0][i] + b[1] * lab[1][i] + b[2] * lab[2][i]); };
    double z_affine = 0.0;
    if constexpr (K::affine_z) z_affine = at(varying::depth);
    if constexpr (K::perspective) {
        for (int k = 0; k < 3; ++k) b[k] /= w[k];
        const S sum = b[0] + b[1] + b[2];
        for (int k = 0; k < 3; ++k) b[k] /= sum;
    }
    if constexpr (!K::lit && !K::textured && !P::uses_facing) {
        // Gouraud: the colour and the depth only, no fragment record.
        write_shaded(x, row, id, K::affine_z ? z_affine : at(varying::depth), nullptr, [&] {
            return program.fragment(
                color{to_channel(at(varying::red)), to_channel(at(varying::green)), to_channel(at(varying::blue))},
                1.0);
        });
        return;
    }
    fragment_attributes f;
    f[varying::depth] = K::affine_z ? z_affine : at(varying::depth);
    const double bd[3] = {static_cast<double>(b[0]), static_cast<double>(b[1]), static_cast<double>(b[2])};
    const auto extra = [&](int i) {
        double sum = 0.0;
        for (int k = 0; k < 3; ++k) sum += bd[k] * (*a[k])[i];
        return sum;
    };
    if constexpr (K::textured)
        for (int i = varying::tex_u; i <= varying::tex_v; ++i) f[i] = extra(i);
    // The varyings only the colour reads, where the depth test passes.
    write_shaded(x, row, id, f[varying::depth], K::textured ? f.uv() : nullptr, [&] {
        for (int i = varying::red; i <= varying::blue; ++i) f[i] = at(i);
        if constexpr (K::lit)
            for (int i = varying::normal_x; i <= varying::position_z; ++i) f[i] = extra(i);
        if constexpr (P::uses_facing) f[varying::rim] = extra(varying::rim);
        return program.fragment(shader_.shade_as<K::lit, K::textured>(f), 1.0 - f[varying::rim]);
    });
}

namespace {
// Each vertex's colour and depth, and its clip w, in the scalar type S.
template <typename S>
void vertex_scalars(const fragment_attributes* const a[3], S lab[3][4], S w[3]) {
    for (int k = 0; k < 3; ++k) {
        for (int i = varying::red; i <= varying::depth; ++i) lab[k][i] = static_cast<S>((*a[k])[i]);
        w[k] = static_cast<S>(a[k]->w);
    }
}
}  // namespace

template <typename P, typename K>
void image_drawable::fill_halfspace_specialised(const P& program, K kind, const halfspace_triangle& tri,
                                                const float x[3], const float y_gl[3],
                                                const fragment_attributes* const a[3], std::int32_t id,
                                                std::int64_t row0, std::int64_t row1) {
    using S = typename K::scalar;
    const plane_setup<S> plane(x, y_gl);
    S lab[3][4], w[3];
    vertex_scalars(a, lab, w);
    const int h = height();
    tri.rasterize(0, width() - 1, row0, row1, [&](std::int64_t px, std::int64_t py_gl) {
        S b[3];
        plane_weights(static_cast<S>(px) + static_cast<S>(0.5), static_cast<S>(py_gl) + static_cast<S>(0.5), plane.v,
                      plane.area, b);
        barycentric_fragment(program, kind, b, lab, w, a, static_cast<int>(px), h - 1 - static_cast<int>(py_gl), id);
    });
}

// The lab's column scanline (scanline_triangle's barycentric fill), its columns already in scanline_.
template <typename P, typename K>
void image_drawable::scanline_specialised(const P& program, K kind, int x_first,
                                          const lab_setup<typename K::scalar>& setup,
                                          const fragment_attributes* const a[3], std::int32_t id,
                                          const std::vector<scanline_column>& buffer) {
    using S = typename K::scalar;
    S lab[3][4], w[3];
    vertex_scalars(a, lab, w);
    for (std::size_t k = 0; k < buffer.size(); ++k) {
        const scanline_data& low = buffer[k].first;
        const scanline_data& high = buffer[k].second;
        if (low.line_index < 0) continue;
        const int x = x_first + static_cast<int>(k);
        const int y_first = std::max(0, low.u.y), y_last = std::min(height() - 1, high.u.y);
        const lab_column_weights<S> column(static_cast<S>(x), setup.v);
        for (int y = y_first; y <= y_last; ++y) {
            S b[3];
            column.at(static_cast<S>(y), setup.denominator, b);
            barycentric_fragment(program, kind, b, lab, w, a, x, y, id);
        }
    }
}

template <typename P, typename K>
void image_drawable::fill_gouraud(const P& program, K kind, const halfspace_triangle& tri, const gl_vertex* const t[3],
                                  std::int32_t id, std::int64_t row0, std::int64_t row1) {
    using S = typename K::scalar;
    // The face's plane and vertex values, set up at its first covered run: of the faces that reach the fill, 14% of
    // the armadillo's and 46% of the 500k-triangle sphere's cover no pixel centre. The values vertex_scalars reads
    // from the fragment_attributes raster_face would build (floats widened to double, then to S): the same numbers.
    gouraud_face<S> face;
    bool face_ready = false;
    const auto set_up_face = [&] {
        face_ready = true;
        const float x[3] = {t[0]->window[0], t[1]->window[0], t[2]->window[0]};
        const float y_gl[3] = {t[0]->window[1], t[1]->window[1], t[2]->window[1]};
        const plane_setup<S> plane(x, y_gl);
        std::copy(plane.v, plane.v + 6, face.v);
        face.area = plane.area;
        for (int k = 0; k < 3; ++k) {
            for (int i = varying::red; i <= varying::depth; ++i) face.lab[k][i] = static_cast<S>(t[k]->lab[i]);
            face.w[k] = static_cast<S>(t[k]->w);
        }
    };
    const int h = height();
    const fragment_attributes* const none[3] = {nullptr, nullptr, nullptr};  // no extra varyings are read
    const auto one_fragment = [&](std::int64_t px, std::int64_t py_gl) {
        S b[3];
        plane_weights(static_cast<S>(px) + static_cast<S>(0.5), static_cast<S>(py_gl) + static_cast<S>(0.5), face.v,
                      face.area, b);
        barycentric_fragment(program, kind, b, face.lab, face.w, none, static_cast<int>(px),
                             h - 1 - static_cast<int>(py_gl), id);
    };
    if (simd_ == simd_level::scalar) {
        tri.rasterize_runs(0, width() - 1, row0, row1, [&](std::int64_t py_gl, std::int64_t first, std::int64_t end) {
            if (!face_ready) set_up_face();
            for (std::int64_t px = first; px < end; ++px) one_fragment(px, py_gl);
        });
        return;
    }
    // Runs shorter than this cost less a fragment at a time (the armadillo's, mostly 1 to 3 pixels, draw as fast
    // either way from 2 to 4; a step computes all its lanes).
    constexpr std::int64_t min_simd_run = 4;
    tri.rasterize_runs(0, width() - 1, row0, row1, [&](std::int64_t py_gl, std::int64_t first, std::int64_t end) {
        if (!face_ready) set_up_face();
        if (end - first < min_simd_run) {
            for (std::int64_t px = first; px < end; ++px) one_fragment(px, py_gl);
            return;
        }
        const int row = h - 1 - static_cast<int>(py_gl);
        span_fragments<S> out;
        for (std::int64_t px = first; px < end; px += span_lanes<S>) {
            gouraud_span<S, K::perspective, K::affine_z>(simd_, face, px, py_gl, out);
            const int lanes = static_cast<int>(std::min<std::int64_t>(span_lanes<S>, end - px));
            for (int k = 0; k < lanes; ++k) {
                const color c{static_cast<std::uint8_t>(out.channel[0][k]),
                              static_cast<std::uint8_t>(out.channel[1][k]),
                              static_cast<std::uint8_t>(out.channel[2][k])};
                write(static_cast<int>(px) + k, row, program.fragment(c, 1.0), id, static_cast<double>(out.depth[k]));
            }
        }
    });
}

void image_drawable::fill_face_rows(const halfspace_triangle& tri, const gl_vertex* const t[3],
                                    const triangle_setup& setup, std::int32_t id, std::int64_t row0, std::int64_t row1,
                                    std::vector<column_ends>& columns) {
    with_program(program_, [&](const auto& program) {
        using P = std::decay_t<decltype(program)>;
        triangle_setup s = setup;
        s.fill = program_fill(s.fill, P::successive_only);
        const bool perspective = s.fill == triangle_fill::perspective;
        if constexpr (specialisable<P> && !P::uses_facing) {
            bool done = false;
            if ((s.fill == triangle_fill::barycentric || perspective))
                done = with_specialisation(perspective, [&](auto kind) {
                    if constexpr (!decltype(kind)::lit && !decltype(kind)::textured)
                        fill_gouraud(program, kind, tri, t, id, row0, row1);
                });
            if (done) return;
        }
        fragment_attributes attributes[3];
        for (int k = 0; k < 3; ++k) {
            for (int i = varying::red; i <= varying::depth; ++i) attributes[k][i] = t[k]->lab[i];
            attributes[k].w = t[k]->w;
        }
        const float x[3] = {t[0]->window[0], t[1]->window[0], t[2]->window[0]};
        const float y[3] = {t[0]->window[1], t[1]->window[1], t[2]->window[1]};
        const fragment_attributes* const pa[3] = {&attributes[0], &attributes[1], &attributes[2]};
        const color flat_color = s.fill == triangle_fill::flat ? rounded(attributes[2]) : color{};
        fill_halfspace_rows(program, tri, x, y, pa, s, id, s.fill == triangle_fill::flat ? &flat_color : nullptr, row0,
                            row1, columns);
    });
}

// Threads.

void image_drawable::begin_deferred(int threads, std::size_t expected_triangles) {
    deferring_ = threads > 1;
    threads_ = threads;
    deferred_.clear();
    deferred_scanlines_.clear();
    if (deferring_ && raster() == raster_mode::halfspace) deferred_.reserve(expected_triangles);
    if (deferring_ && raster() == raster_mode::lab) deferred_scanlines_.reserve(expected_triangles);
}

void image_drawable::end_deferred() {
    deferring_ = false;
    fill_deferred_rows();
    fill_deferred_columns();
}

// Runs work(thread, threads) on min(threads_, bands) threads (the calling one among them); an exception in any
// is rethrown once all have finished.
template <typename Work>
void image_drawable::run_threads(std::int64_t bands, Work&& work) {
    const std::int64_t threads = std::max<std::int64_t>(1, std::min<std::int64_t>(threads_, bands));
    fork_join(static_cast<std::size_t>(threads), [&](std::size_t t) { work(static_cast<std::int64_t>(t), threads); });
}

namespace {
// Bands of rows (columns for the lab's scanline) dealt out in turn, so that a mesh covering part of the image
// still keeps every thread busy: band b goes to thread b mod threads. first(b): the first band at or after b that
// thread t owns, by table (two 64-bit divisions per primitive were an eighth of a dense mesh's banded draw).
constexpr std::int64_t band_size = 16;
class thread_bands {
public:
    thread_bands(std::int64_t bands, std::int64_t t, std::int64_t threads) : first_(static_cast<std::size_t>(bands)) {
        for (std::int64_t b = 0; b < bands; ++b)
            first_[static_cast<std::size_t>(b)] = b + ((t - b % threads) + threads) % threads;
    }
    std::int64_t first(std::int64_t band) const { return first_[static_cast<std::size_t>(band)]; }

private:
    std::vector<std::int64_t> first_;
};
}  // namespace

std::size_t image_drawable::raster_faces_in_bands(const gl_vertex* vertices, std::size_t vertex_count,
                                                  const std::int32_t* faces, std::size_t face_count,
                                                  const unsigned char* behind_eye, const triangle_setup& setup,
                                                  int threads) {
    const std::int32_t first_id = next_id_;
    next_id_ += static_cast<std::int32_t>(face_count);
    const int saved_threads = threads_;
    threads_ = threads;
    const int bits = setup.subpixel_bits;
    const std::int64_t rows = height();
    const std::int64_t bands = (rows + band_size - 1) / band_size;
    const vertex_indices indices(vertex_count);
    std::vector<std::size_t> stopped_at(static_cast<std::size_t>(std::max(1, threads)), face_count);
    run_threads(bands, [&](std::int64_t t, std::int64_t count) {
        std::vector<column_ends> columns;
        const thread_bands own(bands, t, count);
        with_face_fill(setup, [&](const auto& fill_rows) {
            for (std::size_t f = 0; f < face_count; ++f) {
                const std::int32_t* face = faces + 3 * f;
                // Every thread checks every face it walks, so each stops at the first face out of range having drawn
                // the faces before it in its bands: the picture one thread draws before it names that face.
                if (!indices.name_all(face)) {
                    stopped_at[static_cast<std::size_t>(t)] = f;
                    break;
                }
                if (f + face_prefetch_distance < face_count)
                    for (int k = 0; k < 3; ++k) {
                        // (Not an index out of range: the walk stops at its face.)
                        const std::int32_t i = faces[3 * (f + face_prefetch_distance) + k];
                        if (indices.names(i)) prefetch_record(vertices, static_cast<std::size_t>(i));
                    }
                // Mesa's fan of a lone triangle: (v1, v2, v0), as raster_face.
                const gl_vertex* const tv[3] = {&vertices[face[1]], &vertices[face[2]], &vertices[face[0]]};
                const std::int64_t fx[3] = {tv[0]->fx, tv[1]->fx, tv[2]->fx}, fy[3] = {tv[0]->fy, tv[1]->fy, tv[2]->fy};
                // The box found once: the rows the face can cover, before its set-up (most faces of a dense mesh
                // reach one band, and the other threads leave them at once), its centres, and the set-up's bounds.
                const snapped_box box(fx, fy, bits);
                const std::int64_t lo = std::max<std::int64_t>(0, box.y_min), hi = std::min(rows - 1, box.y_max);
                if (lo > hi) continue;
                std::int64_t b = own.first(lo / band_size);
                if (b * band_size > hi) continue;
                if (box.misses_image(width(), rows)) continue;
                const halfspace_triangle tri(fx, fy, box, bits, setup.strict_ties);
                if (tri.empty() || (setup.cull_back_faces && tri.clockwise())) continue;
                const bool behind = behind_eye[face[0]] || behind_eye[face[1]] || behind_eye[face[2]];
                const std::int32_t id = first_id + static_cast<std::int32_t>(f);
                for (; b * band_size <= hi; b += count)
                    fill_rows(tri, tv, behind, id, std::max(lo, b * band_size),
                              std::min(hi, b * band_size + band_size - 1), columns);
            }
        });
    });
    threads_ = saved_threads;
    const std::size_t stop = *std::min_element(stopped_at.begin(), stopped_at.end());
    // As one face at a time: the failing face took its id.
    if (stop < face_count) next_id_ = first_id + static_cast<std::int32_t>(stop) + 1;
    return stop;
}

// The fill of raster_faces_in_bands' faces chosen once per draw, not per face: body(fill_rows), where
// fill_rows(tri, t, behind_eye, id, row0, row1, columns) fills one face's rows as fill_face_rows does (a face
// crossing the eye plane perspective-correctly). A Gouraud draw's specialisations are compiled into it.
template <typename Body>
void image_drawable::with_face_fill(const triangle_setup& setup, Body&& body) {
    with_program(program_, [&](const auto& program) {
        using P = std::decay_t<decltype(program)>;
        const triangle_fill fill = program_fill(setup.fill, P::successive_only);
        if constexpr (specialisable<P> && !P::uses_facing) {
            const bool gouraud = has_depth() && !shader_.per_fragment_lighting && shader_.tex == nullptr;
            if (gouraud && (fill == triangle_fill::barycentric || fill == triangle_fill::perspective)) {
                // fill_face_rows' choice (with_specialisation) for the draw's fill, and for perspective.
                const auto gouraud_fill = [&](auto single, auto perspective, auto affine) {
                    using S = std::conditional_t<decltype(single)::value, float, double>;
                    constexpr bool persp = decltype(perspective)::value, window_z = decltype(affine)::value;
                    using K = specialisation<S, persp, persp && window_z, false, false>;
                    using K_behind = specialisation<S, true, window_z, false, false>;
                    body([&](const halfspace_triangle& tri, const gl_vertex* const t[3], bool behind, std::int32_t id,
                             std::int64_t row0, std::int64_t row1, std::vector<column_ends>&) {
                        if (behind)
                            fill_gouraud(program, K_behind{}, tri, t, id, row0, row1);
                        else
                            fill_gouraud(program, K{}, tri, t, id, row0, row1);
                    });
                };
                choose(state_.single_precision, [&](auto single) {
                    choose(fill == triangle_fill::perspective, [&](auto perspective) {
                        choose(affine_depth(), [&](auto affine) { gouraud_fill(single, perspective, affine); });
                    });
                });
                return;
            }
        }
        body([&](const halfspace_triangle& tri, const gl_vertex* const t[3], bool behind, std::int32_t id,
                 std::int64_t row0, std::int64_t row1, std::vector<column_ends>& columns) {
            triangle_setup s = setup;
            if (behind) s.fill = triangle_fill::perspective;
            fill_face_rows(tri, t, s, id, row0, row1, columns);
        });
    });
}

void image_drawable::raster_lab_faces_in_bands(const screen_point* pixels, const view_vertex* vertices,
                                               const std::int32_t* faces, std::size_t face_count, const lab_face* kind,
                                               triangle_fill fill, int threads) {
    const std::int32_t first_id = next_id_;
    next_id_ += static_cast<std::int32_t>(face_count);
    const int saved_threads = threads_;
    threads_ = threads;
    const std::int64_t bands = (width() + band_size - 1) / band_size;
    run_threads(bands, [&](std::int64_t t, std::int64_t count) {
        std::vector<scanline_column> buffer;
        const thread_bands own(bands, t, count);
        with_program(program_, [&](const auto& program) {
            using P = std::decay_t<decltype(program)>;
            for (std::size_t f = 0; f < face_count; ++f) {
                if (kind[f] == lab_face::culled) continue;
                const std::int32_t* face = faces + 3 * f;
                const p2d u[3] = {{int(pixels[face[0]].x), int(pixels[face[0]].y)},
                                  {int(pixels[face[1]].x), int(pixels[face[1]].y)},
                                  {int(pixels[face[2]].x), int(pixels[face[2]].y)}};
                const std::int64_t lo = std::max(0, min3(u[0].x, u[1].x, u[2].x));
                const std::int64_t hi = std::min(width() - 1, max3(u[0].x, u[1].x, u[2].x));
                if (lo > hi) continue;
                std::int64_t b = own.first(lo / band_size);
                if (b * band_size > hi) continue;
                const fragment_attributes* const pa[3] = {&vertices[face[0]].attributes, &vertices[face[1]].attributes,
                                                          &vertices[face[2]].attributes};
                // raster_triangle's choices: the engine's fill, then the program's.
                const triangle_fill face_fill = program_fill(
                    kind[f] == lab_face::perspective ? triangle_fill::perspective : fill, P::successive_only);
                const std::int32_t id = first_id + static_cast<std::int32_t>(f);
                for (; b * band_size <= hi; b += count)
                    scanline_triangle_columns(program, u, pa, face_fill, id,
                                              static_cast<int>(std::max(lo, b * band_size)),
                                              static_cast<int>(std::min(hi, b * band_size + band_size - 1)), buffer);
            }
        });
    });
    threads_ = saved_threads;
}

void image_drawable::fill_deferred_rows() {
    if (deferred_.empty()) return;
    const std::int64_t bands = (height() + band_size - 1) / band_size;
    run_threads(bands, [&](std::int64_t t, std::int64_t threads) {
        std::vector<column_ends> columns;
        const thread_bands own(bands, t, threads);
        with_program(program_, [&](const auto& program) {
            for (const deferred_triangle& d : deferred_) {
                const std::int64_t lo = std::max<std::int64_t>(0, d.tri.y_min());
                const std::int64_t hi = std::min<std::int64_t>(height() - 1, d.tri.y_max());
                if (lo > hi) continue;
                std::int64_t b = own.first(lo / band_size);
                if (b * band_size > hi) continue;
                fragment_attributes a[3];
                for (int k = 0; k < 3; ++k) {
                    for (int i = 0; i < varying::count; ++i) a[k][i] = d.a[k][i];
                    a[k].w = d.a[k][varying::count];
                }
                const fragment_attributes* const pa[3] = {&a[0], &a[1], &a[2]};
                for (; b * band_size <= hi; b += threads)
                    fill_halfspace_rows(program, d.tri, d.x, d.y_gl, pa, d.setup, d.id,
                                        d.flat ? &d.flat_color : nullptr, std::max(lo, b * band_size),
                                        std::min(hi, b * band_size + band_size - 1), columns);
            }
        });
    });
    deferred_.clear();
}

void image_drawable::fill_deferred_columns() {
    if (deferred_scanlines_.empty()) return;
    const std::int64_t bands = (width() + band_size - 1) / band_size;
    run_threads(bands, [&](std::int64_t t, std::int64_t threads) {
        std::vector<scanline_column> buffer;
        const thread_bands own(bands, t, threads);
        with_program(program_, [&](const auto& program) {
            for (const deferred_scanline& d : deferred_scanlines_) {
                const std::int64_t lo = std::max(0, min3(d.u[0].x, d.u[1].x, d.u[2].x));
                const std::int64_t hi = std::min(width() - 1, max3(d.u[0].x, d.u[1].x, d.u[2].x));
                if (lo > hi) continue;
                const fragment_attributes* const pa[3] = {&d.a[0], &d.a[1], &d.a[2]};
                for (std::int64_t b = own.first(lo / band_size); b * band_size <= hi; b += threads)
                    scanline_triangle_columns(program, d.u, pa, d.fill, d.id,
                                              static_cast<int>(std::max(lo, b * band_size)),
                                              static_cast<int>(std::min(hi, b * band_size + band_size - 1)), buffer);
            }
        });
    });
    deferred_scanlines_.clear();
}

// Lab part 6: the template signatures.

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
    const fragment_attributes* const pa[3] = {&a[0], &a[1], &a[2]};
    raster_triangle_with(interpolation, u, pa, fill, take_primitive_id());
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

// Batches.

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
