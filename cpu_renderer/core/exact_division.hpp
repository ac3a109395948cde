// Floor division of signed 64-bit integers, once or kept up to date while the dividend grows by a fixed step:
// the rasterizers' exact edge arithmetic (Bresenham's columns, the half-space rows' covered runs).
#pragma once

#include <cstdint>

namespace cpu_renderer::detail {

// floor(n / d) and its remainder in [0, d), for d > 0 and any sign of n.
inline void floor_div_mod(std::int64_t n, std::int64_t d, std::int64_t* q, std::int64_t* r) {
    *q = n / d;
    *r = n % d;
    if (*r < 0) *r += d, *q -= 1;
}

// floor(a / d) for d > 0.
inline std::int64_t floor_div(std::int64_t a, std::int64_t d) {
    const std::int64_t q = a / d;
    return (a % d != 0 && a < 0) ? q - 1 : q;
}

// A quotient floor(n / d) kept while n grows by a fixed step (step = step_q d + step_r): exact integers.
struct running_quotient {
    std::int64_t q, r, d, step_q, step_r;
    running_quotient(std::int64_t n, std::int64_t d_, std::int64_t step) : d(d_) {
        floor_div_mod(n, d, &q, &r);
        floor_div_mod(step, d, &step_q, &step_r);
    }
    void advance() {
        q += step_q;
        r += step_r;
        if (r >= d) r -= d, q += 1;
    }
};

}  // namespace cpu_renderer::detail
