#include "span_fill.hpp"

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "image.hpp"

// No vector crosses a call here (the helpers are inlined into the two levels' functions), so GCC's note that a
// 256-bit vector argument's ABI differs without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace cpu_renderer {

namespace {
// GCC's vector extensions: one body for both levels, on 256-bit vectors for AVX2 and 128-bit ones (two steps) for
// SSE2 (GCC lowers a comparison of vectors wider than the target's lane by lane, with branches). Neither level has
// fused multiply-add (AVX2 does not imply FMA), so a * b - c * d rounds twice, as the scalar path does. A vector
// and a scalar combine lane by lane with the scalar in every lane; a comparison gives -1 (all bits) where true.
typedef float f32x8 __attribute__((vector_size(32)));
typedef float f32x4 __attribute__((vector_size(16)));
typedef std::int32_t i32x8 __attribute__((vector_size(32)));
typedef std::int32_t i32x4 __attribute__((vector_size(16)));
typedef std::int32_t i32x2 __attribute__((vector_size(8)));
typedef double f64x4 __attribute__((vector_size(32)));
typedef double f64x2 __attribute__((vector_size(16)));
typedef std::int64_t i64x4 __attribute__((vector_size(32)));
typedef std::int64_t i64x2 __attribute__((vector_size(16)));

// The vectors of N lanes of S: the values, the comparisons' masks, the channels.
template <typename S, int N>
struct lanes;
template <>
struct lanes<float, 8> {
    using value = f32x8;
    using mask = i32x8;
    using channel = i32x8;
    static constexpr value offsets = {0, 1, 2, 3, 4, 5, 6, 7};
};
template <>
struct lanes<float, 4> {
    using value = f32x4;
    using mask = i32x4;
    using channel = i32x4;
    static constexpr value offsets = {0, 1, 2, 3};
};
template <>
struct lanes<double, 4> {
    using value = f64x4;
    using mask = i64x4;
    using channel = i32x4;
    static constexpr value offsets = {0, 1, 2, 3};
};
template <>
struct lanes<double, 2> {
    using value = f64x2;
    using mask = i64x2;
    using channel = i32x2;
    static constexpr value offsets = {0, 1};
};

// to_channel(double(v)) lane by lane: 0 for NaN and below, 255 from 255, else floor(v + 1/2). Selections by masks,
// not `?:` (also lowered lane by lane for SSE2).
template <typename L>
[[gnu::always_inline]] inline typename L::channel channels(typename L::value v) {
    using M = typename L::mask;
    if constexpr (std::is_same_v<typename L::channel, M>) {
        // float: trunc(v) + (v - trunc(v) >= 1/2), both exact (v - trunc(v) by Sterbenz's lemma), where v + 1/2 in
        // float could round up (0.49999997f + 0.5f is 1).
        const M whole = __builtin_convertvector(v, M);
        const typename L::value fraction = v - __builtin_convertvector(whole, typename L::value);
        const M rounded = whole - (fraction >= 0.5f);
        const M top = v >= 255.0f;
        return (v > 0.0f) & ((top & 255) | (~top & rounded));
    } else {
        // double: v + 1/2 is exact below 255 (v has 53 bits), truncated.
        const M top = v >= 255.0, rounded = reinterpret_cast<M>(v + 0.5);
        const M clamped = (top & reinterpret_cast<M>(v - v + 255.0)) | (~top & rounded);
        // +0.0 is all zeros.
        return __builtin_convertvector(reinterpret_cast<typename L::value>((v > 0.0) & clamped), typename L::channel);
    }
}

// px + k for k < 8 stays below 2^24, where float holds every integer: S(px) + k is S(px + k) exactly.
static_assert(max_image_side + 8 < (1 << 24));

// Lanes lane0 .. lane0 + N - 1 of the step at px.
template <typename S, int N, bool Perspective, bool AffineZ>
[[gnu::always_inline]] inline void span_body(const gouraud_face<S>& face, std::int64_t px, std::int64_t py_gl,
                                             span_fragments<S>& out, int lane0) {
    using L = lanes<S, N>;
    using V = typename L::value;
    // plane_weights at each lane's centre.
    const V cx = (static_cast<S>(px + lane0) + L::offsets) + static_cast<S>(0.5);
    const S cy = static_cast<S>(py_gl) + static_cast<S>(0.5);
    const S* v = face.v;
    const S dy0 = v[1] - cy, dy1 = v[3] - cy, dy2 = v[5] - cy;
    const V dx0 = v[0] - cx, dx1 = v[2] - cx, dx2 = v[4] - cx;
    V b0 = (dx1 * dy2 - dx2 * dy1) / face.area;
    V b1 = (dx2 * dy0 - dx0 * dy2) / face.area;
    V b2 = (static_cast<S>(1) - b0) - b1;
    // barycentric_fragment's at(i): (b0 l0 + b1 l1) + b2 l2.
    const auto at = [&](int i) { return (b0 * face.lab[0][i] + b1 * face.lab[1][i]) + b2 * face.lab[2][i]; };
    constexpr int depth = 3;  // varying::depth
    V z{};
    if constexpr (AffineZ) z = at(depth);
    if constexpr (Perspective) {
        b0 = b0 / face.w[0];
        b1 = b1 / face.w[1];
        b2 = b2 / face.w[2];
        const V sum = (b0 + b1) + b2;
        b0 = b0 / sum;
        b1 = b1 / sum;
        b2 = b2 / sum;
    }
    if constexpr (!AffineZ) z = at(depth);
    for (int c = 0; c < 3; ++c) {
        const typename L::channel channel = channels<L>(at(c));
        std::memcpy(out.channel[c] + lane0, &channel, sizeof channel);
    }
    std::memcpy(out.depth + lane0, &z, sizeof z);
}

template <typename S, bool Perspective, bool AffineZ>
void span_sse2(const gouraud_face<S>& face, std::int64_t px, std::int64_t py_gl, span_fragments<S>& out) {
    constexpr int half = span_lanes<S> / 2;
    span_body<S, half, Perspective, AffineZ>(face, px, py_gl, out, 0);
    span_body<S, half, Perspective, AffineZ>(face, px, py_gl, out, half);
}

template <typename S, bool Perspective, bool AffineZ>
__attribute__((target("avx2"))) void span_avx2(const gouraud_face<S>& face, std::int64_t px, std::int64_t py_gl,
                                               span_fragments<S>& out) {
    span_body<S, span_lanes<S>, Perspective, AffineZ>(face, px, py_gl, out, 0);
}
}  // namespace

simd_level best_simd_level() {
    return __builtin_cpu_supports("avx2") ? simd_level::avx2 : simd_level::sse2;
}

bool simd_supported(simd_level level) {
    return level != simd_level::avx2 || __builtin_cpu_supports("avx2");
}

simd_level default_simd_level() {
    const char* name = std::getenv("CPU_RENDERER_SIMD");
    if (name == nullptr || *name == '\0') return simd_level::sse2;
    const std::string value(name);
    simd_level level;
    if (value == "scalar")
        level = simd_level::scalar;
    else if (value == "sse2")
        level = simd_level::sse2;
    else if (value == "avx2")
        level = simd_level::avx2;
    else
        throw std::invalid_argument("CPU_RENDERER_SIMD must be scalar, sse2 or avx2 (or unset: sse2), got '" +
                                    value.substr(0, 40) + "'");
    if (!simd_supported(level)) throw std::invalid_argument("CPU_RENDERER_SIMD=avx2, but this CPU has no AVX2");
    return level;
}

template <typename S, bool Perspective, bool AffineZ>
void gouraud_span(simd_level level, const gouraud_face<S>& face, std::int64_t px, std::int64_t py_gl,
                  span_fragments<S>& out) {
    if (level == simd_level::avx2)
        span_avx2<S, Perspective, AffineZ>(face, px, py_gl, out);
    else
        span_sse2<S, Perspective, AffineZ>(face, px, py_gl, out);
}

#define CPU_RENDERER_SPAN(S, P, A)                                                                      \
    template void gouraud_span<S, P, A>(simd_level, const gouraud_face<S>&, std::int64_t, std::int64_t, \
                                        span_fragments<S>&);
CPU_RENDERER_SPAN(float, false, false)
CPU_RENDERER_SPAN(float, false, true)
CPU_RENDERER_SPAN(float, true, false)
CPU_RENDERER_SPAN(float, true, true)
CPU_RENDERER_SPAN(double, false, false)
CPU_RENDERER_SPAN(double, false, true)
CPU_RENDERER_SPAN(double, true, false)
CPU_RENDERER_SPAN(double, true, true)
#undef CPU_RENDERER_SPAN

}  // namespace cpu_renderer
