#include "clip.hpp"

#include <cmath>

namespace cpu_renderer {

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

void viewport_transform::apply(const float pos[4], float window[3], bool fused) const {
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
    unsigned mask = 0;
    for (unsigned i = 0; i < 6; ++i)
        if (dot4(pos, planes[i]) < 0.0f) mask |= 1u << i;
    return mask;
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
