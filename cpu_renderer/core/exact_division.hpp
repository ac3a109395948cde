// Floor division of signed 64-bit integers, once or kept up to date while the dividend grows by a fixed step:
// the rasterizers' exact edge arithmetic (Bresenham's columns, the half-space rows' covered runs).
#pragma once

#include <cstdint>

namespace cpu_renderer::detail {

// floor(n / d) and its remainder in [0, d), for d > 0 and any sign of n. In 32 bits where both fit (the lab's pixel
// coordinates, most faces' edges): on the Xeon measured, a chain of 64-bit divisions took 19 ns each, of 32-bit ones
// 12.4 ns.
inline void floor_div_mod(std::int64_t n, std::int64_t d, std::int64_t* q, std::int64_t* r) {
    if (n == static_cast<std::int32_t>(n) && d == static_cast<std::int32_t>(d)) {
        const std::int32_t n32 = static_cast<std::int32_t>(n), d32 = static_cast<std::int32_t>(d);
        *q = n32 / d32;  // d > 0: no INT32_MIN / -1
        *r = n32 % d32;
    } else {
        *q = n / d;
        *r = n % d;
    }
    if (*r < 0) *r += d, *q -= 1;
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
