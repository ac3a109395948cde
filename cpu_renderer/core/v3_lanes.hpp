// v3 two at a time, for the vertex stage: the x, y and z of two points in the two lanes of SSE2 registers (GCC's
// vector extension; plain code on other targets). Each operation is v3's own, in the same order and in double, so
// each lane holds exactly the value v3 gives (no operation is fused: the core builds in ISO C++, fp-contract off).
#pragma once

#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "math.hpp"

namespace cpu_renderer {

using double2 = double __attribute__((vector_size(16)));

inline double2 broadcast(double v) {
    return double2{v, v};
}

inline double2 lanes_sqrt(double2 v) {
#if defined(__SSE2__)
    return _mm_sqrt_pd(v);
#else
    return double2{std::sqrt(v[0]), std::sqrt(v[1])};
#endif
}

// std::max(0.0, v) in each lane: v where 0 < v, else +0 (for NaN and -0 too).
inline double2 max_zero(double2 v) {
    const double2 zero = broadcast(0.0);
    return zero < v ? v : zero;
}

struct v3x2 {
    double2 x, y, z;

    static v3x2 broadcast(const v3& a) {
        return {cpu_renderer::broadcast(a.x), cpu_renderer::broadcast(a.y), cpu_renderer::broadcast(a.z)};
    }
    // Two consecutive v3 of an array of doubles [2][3].
    static v3x2 load(const double* p) { return {double2{p[0], p[3]}, double2{p[1], p[4]}, double2{p[2], p[5]}}; }
    v3 lane(int i) const { return {x[i], y[i], z[i]}; }

    v3x2 operator+(const v3x2& o) const { return {x + o.x, y + o.y, z + o.z}; }
    v3x2 operator-(const v3x2& o) const { return {x - o.x, y - o.y, z - o.z}; }
    v3x2 operator-() const { return {-x, -y, -z}; }
    v3x2 operator*(double2 s) const { return {x * s, y * s, z * s}; }
    v3x2 operator/(double2 s) const { return {x / s, y / s, z / s}; }

    double2 dot(const v3x2& o) const { return x * o.x + y * o.y + z * o.z; }
    double2 dot(const v3& o) const { return x * o.x + y * o.y + z * o.z; }
    // v3::normalized: the zero vector (and a NaN norm) stays zero.
    v3x2 normalized() const {
        const double2 n = lanes_sqrt(dot(*this));
        const double2 zero = cpu_renderer::broadcast(0.0);
        const auto has_direction = n > zero;
        return {has_direction ? x / n : zero, has_direction ? y / n : zero, has_direction ? z / n : zero};
    }
};

}  // namespace cpu_renderer
