#include "texture.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace cpu_renderer {

texture::texture(const image& source, texture_filter filter, texture_wrap wrap)
    : width_(source.width()),
      height_(source.height()),
      filter_(filter),
      wrap_(wrap),
      texels_(source.data(), source.data() + 3 * static_cast<std::size_t>(source.width()) * source.height()) {}

int texture::wrap_index(long long i, int size) const {
    if (wrap_ == texture_wrap::clamp_to_edge) return static_cast<int>(std::clamp<long long>(i, 0, size - 1));
    const long long m = i % size;
    return static_cast<int>(m < 0 ? m + size : m);
}

color texture::sample(double u, double v, texture_arithmetic arithmetic) const {
    // A NaN coordinate (a degenerate interpolation) samples texel (0, 0) rather than indexing with garbage.
    if (!std::isfinite(u)) u = 0.0;
    if (!std::isfinite(v)) v = 0.0;
    return arithmetic == texture_arithmetic::exact ? sample_exact(u, v)
                                                   : sample_llvmpipe(static_cast<float>(u), static_cast<float>(v));
}

// GL 4.6 spec 8.14.2: nearest takes texel floor(u * size); linear the four texels around u * size - 1/2 with
// weights the fractional parts. Coordinates far outside (|u * size| > 2^52) are clamped first so floor stays exact.
color texture::sample_exact(double u, double v) const {
    const double limit = 4503599627370496.0;
    const double x = std::clamp(u * width_, -limit, limit), y = std::clamp(v * height_, -limit, limit);
    if (filter_ == texture_filter::nearest)
        return texel(wrap_index(static_cast<long long>(std::floor(x)), width_),
                     wrap_index(static_cast<long long>(std::floor(y)), height_));
    const double xs = x - 0.5, ys = y - 0.5;
    const double fx = std::floor(xs), fy = std::floor(ys);
    const double a = xs - fx, b = ys - fy;
    const long long i0 = static_cast<long long>(fx), j0 = static_cast<long long>(fy);
    const int i[2] = {wrap_index(i0, width_), wrap_index(i0 + 1, width_)};
    const int j[2] = {wrap_index(j0, height_), wrap_index(j0 + 1, height_)};
    const color t00 = texel(i[0], j[0]), t10 = texel(i[1], j[0]), t01 = texel(i[0], j[1]), t11 = texel(i[1], j[1]);
    const auto mix = [&](std::uint8_t p00, std::uint8_t p10, std::uint8_t p01, std::uint8_t p11) {
        const double bottom = (1 - a) * p00 + a * p10, top = (1 - a) * p01 + a * p11;
        return to_channel((1 - b) * bottom + b * top);
    };
    return {mix(t00.r, t10.r, t01.r, t11.r), mix(t00.g, t10.g, t01.g, t11.g), mix(t00.b, t10.b, t01.b, t11.b)};
}

namespace {
bool power_of_two(int n) {
    return (n & (n - 1)) == 0;
}
// llvmpipe runs with denormals flushed to zero.
float flush_denormal(float x) {
    return std::fabs(x) < FLT_MIN ? 0.0f : x;
}
// float -> int as cvtps2dq / cvttps2dq do: out-of-range values become INT_MIN.
int to_int_rint(float x) {
    if (!(std::fabs(x) < 2147483520.0f)) return INT32_MIN;
    return static_cast<int>(std::nearbyint(x));
}
int to_int_trunc(float x) {
    if (!(std::fabs(x) < 2147483520.0f)) return INT32_MIN;
    return static_cast<int>(x);
}
// lp_build_lerp on 8-bit values with an 8-bit weight: a + ((w * (b - a) + 128) >> 8).
int lerp8(int a, int b, int w) {
    return a + ((w * (b - a) + 128) >> 8);
}
}  // namespace

// llvmpipe's AoS sampler for 8-bit unorm textures (lp_bld_sample_aos.c), measured against Mesa 22.3 to
// reproduce every pixel: per axis, nearest takes floor(u * size) (repeat: masked for a power of two, else the
// fraction first); linear rounds u * size * 256 to the nearest integer (ties to even), subtracts half a texel
// (128) and splits it into the texel (>> 8) and an 8-bit weight (& 255); each lerp rounds.
color texture::sample_llvmpipe(float u, float v) const {
    u = flush_denormal(u);
    v = flush_denormal(v);
    const bool repeat = wrap_ == texture_wrap::repeat;
    if (filter_ == texture_filter::nearest) {
        const auto index = [&](float c, int size) {
            if (repeat && power_of_two(size)) return to_int_trunc(std::floor(c * float(size))) & (size - 1);
            if (repeat) {
                const float f = std::fmin(c - std::floor(c), 0x1.fffffep-1f);
                return std::clamp(to_int_trunc(f * float(size)), 0, size - 1);
            }
            return std::clamp(to_int_trunc(std::floor(c * float(size))), 0, size - 1);
        };
        return texel(index(u, width_), index(v, height_));
    }
    struct axis {
        int i0, i1, weight;
    };
    const auto split = [&](float c, int size) {
        axis a{};
        if (!repeat || power_of_two(size)) {
            const long long s = static_cast<long long>(to_int_rint(c * float(size * 256))) - 128;
            a.i0 = static_cast<int>(s >> 8);
            a.weight = static_cast<int>(s & 255);
            if (repeat) {
                a.i1 = (a.i0 + 1) & (size - 1);
                a.i0 &= size - 1;
            } else {
                a.i1 = std::clamp(a.i0 + 1, 0, size - 1);
                a.i0 = std::clamp(a.i0, 0, size - 1);
            }
        } else {
            const float f = c - std::floor(c);
            const long long s = static_cast<long long>(to_int_rint((f * float(size)) * 256.0f)) - 128;
            a.weight = static_cast<int>(s & 255);
            a.i0 = static_cast<int>(s >> 8);
            if (a.i0 < 0) a.i0 = size - 1;
            a.i0 = std::min(a.i0, size - 1);
            a.i1 = a.i0 == size - 1 ? 0 : a.i0 + 1;
        }
        return a;
    };
    const axis x = split(u, width_), y = split(v, height_);
    const color t00 = texel(x.i0, y.i0), t10 = texel(x.i1, y.i0), t01 = texel(x.i0, y.i1), t11 = texel(x.i1, y.i1);
    const auto mix = [&](int p00, int p10, int p01, int p11) {
        return static_cast<std::uint8_t>(lerp8(lerp8(p00, p10, x.weight), lerp8(p01, p11, x.weight), y.weight));
    };
    return {mix(t00.r, t10.r, t01.r, t11.r), mix(t00.g, t10.g, t01.g, t11.g), mix(t00.b, t10.b, t01.b, t11.b)};
}

}  // namespace cpu_renderer
