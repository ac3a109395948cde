#include "clip.hpp"

#include <algorithm>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace cpu_renderer {

// The lab's clipper. The lab interpolates colour and depth linearly in screen space over the whole triangle, so
// a new vertex takes the values that interpolation gives at its own projection: clipping changes which pixels
// are drawn, never their values (GL's noperspective varyings behave so too). The values are taken at the
// integer pixel the new vertex is drawn at, so the fan's pieces all interpolate the original triangle's one
// plane. When a vertex lies behind the camera the triangle has no screen-space image to interpolate over; the
// new vertex then takes the values interpolated in the camera's frame, where the edge is a straight 3D segment.
namespace {
// sum_k b_k v[k].attributes for every varying (w stays 1: the caller sets it); v[2] is unused when b2 is 0.
fragment_attributes weighted(const view_vertex* v, double b0, double b1, double b2) {
    const double b[3] = {b0, b1, b2};
    fragment_attributes f;
    for (int k = 0; k < 3; ++k)
        if (b[k] != 0.0) add_varyings(f, v[k].attributes, b[k], varying::red);
    return f;
}

// The original triangle's values at a point the clipper makes: on its screen-space image (the lab's
// interpolation) or on its 3D plane (perspective-correct).
class triangle_interpolant {
public:
    triangle_interpolant(const view_clipper& clipper, const std::vector<view_vertex>& polygon)
        : c_(clipper), original_{polygon[0], polygon[1], polygon[2]} {
        in_front_ = c_.cam.projection == projection_kind::orthographic;
        if (!in_front_) {
            in_front_ = true;
            for (const view_vertex& v : original_) in_front_ = in_front_ && v.view.z > c_.eye_margin();
        }
        if (in_front_) {
            for (int k = 0; k < 3; ++k) {
                const screen_point u = c_.raster_position(original_[k].view);
                sx_[k] = u.x;
                sy_[k] = u.y;
            }
            area_ = (sx_[1] - sx_[0]) * (sy_[2] - sy_[0]) - (sx_[2] - sx_[0]) * (sy_[1] - sy_[0]);
        }
        edge1_ = original_[1].view - original_[0].view;
        edge2_ = original_[2].view - original_[0].view;
        normal_ = edge1_.cross(edge2_);
        normal2_ = normal_.dot(normal_);
    }

    // The lab's screen-space values at the pixel where p will be drawn, so that every piece of the fan
    // interpolates the one plane of the original triangle; false when the triangle has no screen-space image.
    bool screen(const v3& p, fragment_attributes* out) const {
        if (!in_front_ || area_ == 0.0) return false;
        const screen_point u = c_.raster_position(p);
        const double x = u.x, y = u.y;
        const double b1 = ((x - sx_[0]) * (sy_[2] - sy_[0]) - (sx_[2] - sx_[0]) * (y - sy_[0])) / area_;
        const double b2 = ((sx_[1] - sx_[0]) * (y - sy_[0]) - (x - sx_[0]) * (sy_[1] - sy_[0])) / area_;
        const double b0 = 1.0 - b1 - b2;
        const double w = out->w;
        *out = weighted(original_, b0, b1, b2);
        out->w = w;
        return true;
    }

    // Perspective-correct, that is linear on the triangle's 3D plane: p becomes the point of the plane seen
    // through the centre of the pixel it is drawn at, with the values interpolated there.
    void plane(v3* p, fragment_attributes* out) const {
        if (c_.cam.projection != projection_kind::perspective || !(normal2_ > 0.0)) return;
        const screen_point u = c_.raster_position(*p);
        const double f = c_.cam.focal_pixels(c_.height);
        const v3 ray{(u.x + 0.5 - (0.5 * c_.width + 0.5)) / f, (u.y + 0.5 - (0.5 * c_.height + 0.5)) / f, 1.0};
        const double along = normal_.dot(ray);
        if (along == 0.0) return;
        const double t = normal_.dot(original_[0].view) / along;
        if (!(t > 0.0) || !std::isfinite(t)) return;
        const v3 x = ray * t;
        // Barycentric coordinates of x in the 3D triangle (areas against the normal).
        const v3 d = x - original_[0].view;
        const double b1 = d.cross(edge2_).dot(normal_) / normal2_, b2 = edge1_.cross(d).dot(normal_) / normal2_;
        const double b0 = 1.0 - b1 - b2;
        *out = weighted(original_, b0, b1, b2);
        (*out)[varying::depth] = x.z;
        out->w = x.z;
        *p = x;
    }

private:
    const view_clipper& c_;
    view_vertex original_[3];
    bool in_front_ = false;
    double sx_[3] = {}, sy_[3] = {}, area_ = 0.0;
    v3 edge1_, edge2_, normal_;
    double normal2_ = 0.0;
};

bool inside_every_plane(const std::vector<clip_plane>& planes, const std::vector<view_vertex>& polygon) {
    bool inside = true;
    for (const clip_plane& plane : planes)
        for (const view_vertex& v : polygon) inside = inside && plane.distance(v.view) >= 0.0;
    return inside;
}
}  // namespace

p2d view_clipper::to_pixel(const v3& window) {
    return {static_cast<int>(std::floor(window.x)), static_cast<int>(std::floor(window.y))};
}

screen_point view_clipper::raster_position(const v3& view) const {
    const v3 w = cam.project(view, width, height, focal);
    if (raster == raster_mode::halfspace) return {w.x - 0.5, w.y - 0.5};
    const p2d u = to_pixel(w);
    return {double(u.x), double(u.y)};
}

void view_clipper::clip_polygon(std::vector<view_vertex>& polygon, bool perspective_fill) const {
    if (inside_every_plane(planes, polygon)) return;  // most triangles: nothing to do
    const triangle_interpolant original(*this, polygon);
    std::vector<view_vertex> next;
    for (const clip_plane& plane : planes) {
        if (polygon.empty()) return;
        next.clear();
        for (std::size_t i = 0; i < polygon.size(); ++i) {
            const view_vertex& a = polygon[i];
            const view_vertex& b = polygon[(i + 1) % polygon.size()];
            const double da = plane.distance(a.view), db = plane.distance(b.view);
            if (da >= 0.0) next.push_back(a);
            if ((da >= 0.0) == (db >= 0.0)) continue;
            const double t = da / (da - db);
            const v3 p = a.view + (b.view - a.view) * t;
            const view_vertex ends[2] = {a, b};
            fragment_attributes f = weighted(ends, 1.0 - t, t, 0.0);
            f[varying::depth] = p.z;
            f.w = cam.projection == projection_kind::perspective ? p.z : 1.0;
            v3 q = p;
            if (perspective_fill || !original.screen(p, &f)) original.plane(&q, &f);
            if (window_depth) f[varying::depth] = cam.window_z(q, width, height);  // exact: a function of the point
            next.push_back({q, f});
        }
        polygon.swap(next);
    }
}

bool view_clipper::clip_segment(const v3& a, const v3& b, double* t0, double* t1) const {
    *t0 = 0.0;
    *t1 = 1.0;
    for (const clip_plane& plane : planes) {
        const double d0 = plane.distance(a), d1 = plane.distance(b);
        if (d0 < 0.0 && d1 < 0.0)
            *t0 = 1.0, *t1 = 0.0;
        else if (d0 < 0.0)
            *t0 = std::max(*t0, d0 / (d0 - d1));
        else if (d1 < 0.0)
            *t1 = std::min(*t1, d0 / (d0 - d1));
    }
    return !(*t0 > *t1);
}

// GL's clipper, as Mesa's.
namespace {
// Mesa's planes (draw_context.c): dp = dot(pos, plane) >= 0 inside.
constexpr float planes[6][4] = {{-1, 0, 0, 1}, {1, 0, 0, 1}, {0, -1, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {0, 0, -1, 1}};

float dot4(const float* a, const float* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

float linterp(float t, float out, float in) {
    return out + t * (in - out);
}

// interp() of draw_pipe_clip.c: dst between `out` and `in` at clip-space parameter t.
clip_space_vertex interpolate(float t, const clip_space_vertex& out, const clip_space_vertex& in, bool noperspective) {
    clip_space_vertex dst{};
    dst.original = false;
    for (int i = 0; i < 4; ++i) dst.pos[i] = linterp(t, out.pos[i], in.pos[i]);
    float t_attr = t;
    if (noperspective) {
        // The screen-space parameter along the edge, from x or y divided by w. Mesa takes x whenever the clip
        // x differ, and divides 0 by 0 when x/w happen to be equal (NaN varyings; the GL reference therefore
        // interpolates noperspective values itself): the axis where the projected ends are further apart is
        // taken here, and the 3D parameter when they project to one point.
        float best = 0.0f;
        for (int k = 0; k < 2; ++k) {
            const float in_coord = in.pos[k] / in.pos[3];
            const float out_coord = out.pos[k] / out.pos[3];
            const float span = in_coord - out_coord;
            if (std::fabs(span) > best) {
                best = std::fabs(span);
                t_attr = (dst.pos[k] / dst.pos[3] - out_coord) / span;
            }
        }
    }
    for (int i = 0; i < clip_space_vertex::attribute_count; ++i) dst.attr[i] = linterp(t_attr, out.attr[i], in.attr[i]);
    return dst;
}
}  // namespace

viewport_transform viewport_transform::for_size(int width, int height) {
    const float half_w = 0.5f * static_cast<float>(width), half_h = 0.5f * static_cast<float>(height);
    return {{half_w, half_h, 0.5f}, {half_w, half_h, 0.5f}};
}

namespace {
#if defined(__x86_64__) || defined(__i386__)
// The fused transform compiled for FMA (the host has it, or `fused` would be false): std::fmaf is then one
// instruction, not three calls to libm.
[[gnu::target("fma")]] void apply_fused(const float scale[3], const float translate[3], const float pos[4],
                                        float window[3]) {
    const float oow = 1.0f / pos[3];
    for (int i = 0; i < 3; ++i) window[i] = std::fmaf(pos[i] * oow, scale[i], translate[i]);
}
#endif
}  // namespace

void viewport_transform::apply(const float pos[4], float window[3], bool fused) const {
#if defined(__x86_64__) || defined(__i386__)
    if (fused) {
        apply_fused(scale, translate, pos, window);
        return;
    }
#endif
    const float oow = 1.0f / pos[3];
    for (int i = 0; i < 3; ++i) {
        const float divided = pos[i] * oow;
        window[i] = fused ? std::fmaf(divided, scale[i], translate[i]) : divided * scale[i] + translate[i];
    }
}

bool host_has_fma() {
#if defined(__x86_64__) || defined(__i386__)
    static const bool has = __builtin_cpu_supports("fma");
    return has;
#else
    return true;  // AArch64 and POWER have fused multiply-add
#endif
}

unsigned clip_mask(const float pos[4]) {
#if defined(__SSE2__)
    // dot4 of four planes at once, a plane a lane, in dot4's order (so the same sums); then of the last two.
    using float4 = float __attribute__((vector_size(16)));
    const auto column = [](unsigned first, int k) {
        const auto at = [&](unsigned i) { return i < 6 ? planes[i][k] : 0.0f; };
        return float4{at(first), at(first + 1), at(first + 2), at(first + 3)};
    };
    const auto dots = [&](unsigned first) {
        return pos[0] * column(first, 0) + pos[1] * column(first, 1) + pos[2] * column(first, 2) +
               pos[3] * column(first, 3);
    };
    const float4 zero{};
    const unsigned low = static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(__m128i(dots(0) < zero))));
    const unsigned high = static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(__m128i(dots(4) < zero))));
    return low | (high & 3u) << 4;
#else
    unsigned mask = 0;
    for (unsigned i = 0; i < 6; ++i)
        if (dot4(pos, planes[i]) < 0.0f) mask |= 1u << i;
    return mask;
#endif
}

std::vector<clip_space_vertex> clip_triangle_like_mesa(const clip_space_vertex v[3], bool noperspective) {
    const unsigned masks[3] = {clip_mask(v[0].pos), clip_mask(v[1].pos), clip_mask(v[2].pos)};
    std::vector<clip_space_vertex> in = {v[0], v[1], v[2]};
    unsigned clipmask = masks[0] | masks[1] | masks[2];
    if (clipmask == 0) return in;
    if ((masks[0] & masks[1] & masks[2]) != 0) return {};
    std::vector<clip_space_vertex> out;
    while (clipmask && in.size() >= 3) {
        const unsigned plane = static_cast<unsigned>(__builtin_ctz(clipmask));
        clipmask &= ~(1u << plane);
        const std::size_t n = in.size();
        in.push_back(in[0]);  // prevent rotation of vertices
        out.clear();
        const clip_space_vertex* prev = &in[0];
        float dp_prev = dot4(prev->pos, planes[plane]);
        if (std::isnan(dp_prev) || std::isinf(dp_prev)) return {};
        for (std::size_t i = 1; i <= n; ++i) {
            const clip_space_vertex* vert = &in[i];
            const float dp = dot4(vert->pos, planes[plane]);
            if (std::isnan(dp) || std::isinf(dp)) return {};
            bool different_sign;
            if (dp_prev >= 0.0f) {
                out.push_back(*prev);
                different_sign = dp < 0.0f;
            } else {
                different_sign = !(dp < 0.0f);
            }
            if (different_sign) {
                const float denom = dp - dp_prev;
                if (dp < 0.0f) {  // going out
                    if (-dp < dp_prev)
                        out.push_back(interpolate(dp / denom, *vert, *prev, noperspective));
                    else
                        out.push_back(interpolate(-dp_prev / denom, *prev, *vert, noperspective));
                } else {  // coming back in
                    if (-dp_prev < dp)
                        out.push_back(interpolate(-dp_prev / denom, *prev, *vert, noperspective));
                    else
                        out.push_back(interpolate(dp / denom, *vert, *prev, noperspective));
                }
            }
            prev = vert;
            dp_prev = dp;
        }
        in.swap(out);
    }
    if (in.size() < 3) return {};
    return in;
}

}  // namespace cpu_renderer
