// The half-space (edge function) rasterizer: OpenGL's pixel-centre sampling with the fill convention and the
// fixed-point vertex snapping of Mesa's llvmpipe (lp_setup_tri.c), so that its coverage can equal GL's pixel
// for pixel. The lab's rasterizer (Bresenham edges, column scanline) is raster_lab.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "exact_division.hpp"

namespace cpu_renderer {

// The least and the greatest of three values by two selects each, without branches: std::min of an initializer list
// compiles to a loop of branches, which a mesh's faces mispredicted (a quarter of the armadillo's mispredictions).
template <typename T>
constexpr T min3(T a, T b, T c) {
    return std::min(std::min(a, b), c);
}
template <typename T>
constexpr T max3(T a, T b, T c) {
    return std::max(std::max(a, b), c);
}

// floor(v / 2^bits) and ceil(v / 2^bits): GCC and Clang shift signed values arithmetically (C++20's rule), so a
// negative value's shift is its floor too.
constexpr std::int64_t floor_shift(std::int64_t v, int bits) {
    return v >> bits;
}
constexpr std::int64_t ceil_shift(std::int64_t v, int bits) {
    return -((-v) >> bits);
}

// The box of a triangle's snapped vertices (fixed point, 2^bits to the pixel) and the pixel centres it holds, found
// once per face for the culling tests and the set-up: centre i lies at i << bits, so the box holds columns x_min ..
// x_max and rows y_min .. y_max (inclusive, not clipped to an image).
struct snapped_box {
    snapped_box(const std::int64_t fx[3], const std::int64_t fy[3], int bits)
        : lo_x(min3(fx[0], fx[1], fx[2])),
          hi_x(max3(fx[0], fx[1], fx[2])),
          lo_y(min3(fy[0], fy[1], fy[2])),
          hi_y(max3(fy[0], fy[1], fy[2])),
          x_min(ceil_shift(lo_x, bits)),
          x_max(floor_shift(hi_x, bits)),
          y_min(ceil_shift(lo_y, bits)),
          y_max(floor_shift(hi_y, bits)) {}
    // Whether it holds no pixel centre of a W x H image: the triangle then covers nothing there whatever its set-up,
    // which is left undone (a fifth of the 500k-triangle sphere's faces).
    bool misses_image(std::int64_t width, std::int64_t height) const {
        return std::max<std::int64_t>(0, x_min) > std::min(width - 1, x_max) ||
               std::max<std::int64_t>(0, y_min) > std::min(height - 1, y_max);
    }
    std::int64_t lo_x, hi_x, lo_y, hi_y;
    std::int64_t x_min, x_max, y_min, y_max;
};

__extension__ typedef __int128 int128;  // exact edge functions whatever the coordinates (GCC and Clang)

// A triangle in GL window coordinates (x right, y up, pixel (i, j) centred at (i + 1/2, j + 1/2)), float32 as
// GL hands them to the rasterizer.
struct gl_window_triangle {
    float x[3];
    float y[3];
};

// The set-up of one triangle: vertices snapped to 1/2^subpixel_bits pixel, oriented counter-clockwise, and its
// three edge functions E_i(p) = c_i - dcdx_i p.x + dcdy_i p.y with the fill rule folded into c_i, so that a
// pixel centre p (in fixed point) is covered when every E_i(p) > 0.
class halfspace_triangle {
public:
    // Snaps and orients; empty() when it can draw nothing (below). `strict_ties`: no fill rule, a centre exactly on
    // an edge is never covered (render_state::strict_ties, a diagnostic).
    halfspace_triangle(const gl_window_triangle& t, int subpixel_bits, bool strict_ties = false);
    // From vertices already snapped (snap() of window coordinates checked by snappable()): the same set-up.
    halfspace_triangle(const std::int64_t fx[3], const std::int64_t fy[3], int subpixel_bits, bool strict_ties = false);
    // The same, with their box already found (snapped_box(fx, fy, subpixel_bits)).
    halfspace_triangle(const std::int64_t fx[3], const std::int64_t fy[3], const snapped_box& box, int subpixel_bits,
                       bool strict_ties = false);

    // Whether window coordinates are ones the constructor accepts (finite, within 1e9 pixels), and their snapped
    // fixed point (llvmpipe's: (v - 1/2) * 2^bits rounded to nearest even, in float32).
    static bool snappable(float x, float y) {
        return std::isfinite(x) && std::isfinite(y) && std::fabs(x) <= 1e9f && std::fabs(y) <= 1e9f;
    }
    static std::int64_t snap(float v, int bits) {
        const float scaled = (v - 0.5f) * static_cast<float>(std::int64_t{1} << bits);
#if defined(__SSE2__) && defined(__x86_64__)
        // cvtss2si rounds to nearest, ties to even (the default rounding mode), as nearbyint does, in one instruction
        // instead of a call to libm (|scaled| < 2^47 here).
        return _mm_cvtss_si64(_mm_set_ss(scaled));
#else
        return static_cast<std::int64_t>(std::nearbyint(static_cast<double>(scaled)));
#endif
    }

    // Whether it draws nothing: the snapped triangle has zero area (GL draws nothing then), or it is a small face
    // (below) that covers none of its box's centres. Its fill is left undone.
    bool empty() const {
        return area_ == 0 || (small_ && small_mask_ == 0);
    }
    // Whether the snapped triangle winds clockwise in GL's window frame (y up): a back face under GL's default
    // glFrontFace(GL_CCW).
    bool clockwise() const {
        return clockwise_;
    }
    // The inclusive range of GL pixel columns and rows the snapped triangle can cover (not clipped).
    std::int64_t x_min() const {
        return x_min_;
    }
    std::int64_t x_max() const {
        return x_max_;
    }
    std::int64_t y_min() const {
        return y_min_;
    }
    std::int64_t y_max() const {
        return y_max_;
    }

    // Calls fragment(x, y_gl) for every covered pixel with x in [x0, x1], y_gl in [y0, y1], row by row upwards and
    // left to right in each row.
    template <typename Fragment>
    void rasterize(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1, Fragment&& fragment) const;
    // The same pixels a row's run at a time: run(y_gl, first, end) for the covered columns [first, end) of each
    // row that has any (a row crosses a triangle in one run), rows upwards.
    template <typename Run>
    void rasterize_runs(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1, Run&& run) const;

private:
    void set_up(const snapped_box& box, bool strict_ties);
    template <typename Integer, typename Run>
    void walk(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1, Run& run) const;

    int bits_;
    bool fits_64_ = false;
    bool fits_32_ = false;
    // A box of at most 2 x 2 pixel centres (fits_64_): its centres' coverage found by the set-up, bit 2 j + i for
    // centre (x_min_ + i, y_min_ + j), and no walk. Nine faces in ten of the 500k-triangle sphere, a quarter of the
    // armadillo's: a walk's set-up (its steps, vectors and row loop) cost more than testing their few centres.
    bool small_ = false;
    unsigned small_mask_ = 0;
    std::int64_t fx_[3], fy_[3];  // snapped, oriented vertices
    int128 area_;
    bool clockwise_ = false;
    int128 c_[3];
    std::int64_t dcdx_[3], dcdy_[3];
    std::int64_t x_min_, x_max_, y_min_, y_max_;
};

template <typename Fragment>
void halfspace_triangle::rasterize(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1,
                                   Fragment&& fragment) const {
    rasterize_runs(x0, x1, y0, y1, [&](std::int64_t y, std::int64_t first, std::int64_t end) {
        for (std::int64_t x = first; x < end; ++x) fragment(x, y);
    });
}

template <typename Run>
void halfspace_triangle::rasterize_runs(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1,
                                        Run&& run) const {
    if (empty()) return;
    if (x0 < x_min_) x0 = x_min_;
    if (x1 > x_max_) x1 = x_max_;
    if (y0 < y_min_) y0 = y_min_;
    if (y1 > y_max_) y1 = y_max_;
    if (x0 > x1 || y0 > y1) return;
    if (small_) {
        // Columns x0..x1 of the box's two: bit 0 is column x_min_, bit 1 column x_min_ + 1.
        const unsigned columns = (x0 == x_min_ ? 1u : 0u) | (x1 > x_min_ ? 2u : 0u);
        for (std::int64_t y = y0; y <= y1; ++y) {
            const unsigned covered = (small_mask_ >> (2 * (y - y_min_))) & columns;
            if (covered != 0) run(y, x_min_ + ((covered & 1u) ? 0 : 1), x_min_ + ((covered & 2u) ? 2 : 1));
        }
        return;
    }
    // Snapped coordinates may reach 2^47 (16 subpixel bits, huge coordinates) and their products 2^94: those
    // triangles are evaluated in 128 bits. The usual ones (every coordinate and step below 2^30 in fixed point)
    // fit 64 bits exactly, which is markedly faster.
    if (fits_64_) {
        walk<std::int64_t>(x0, x1, y0, y1, run);
    } else {
        walk<int128>(x0, x1, y0, y1, run);
    }
}

namespace detail {
// The covered runs of rows y0..y1 of a wide box (x1 - x0 columns and more), as run(y, first, end): where every edge
// function e_i - step_i k of row y's steps k in [0, x1 - x0] is positive. Each edge bounds k on one side, exactly:
// e - s k > 0 <=> k <= floor((e - 1) / s) for s > 0, and k >= floor(-e / |s|) + 1 for s < 0; the quotients are kept
// from row to row (the edge functions grow by row_i), with no division per row (a 64-bit division costs tens of
// cycles). So the covered pixels need no test each.
template <typename Run>
void covered_runs(const std::int64_t e[3], const std::int64_t step[3], const std::int64_t row[3], std::int64_t x0,
                  std::int64_t x1, std::int64_t y0, std::int64_t y1, Run& run) {
    const auto bound = [&](int i) {
        if (step[i] > 0) return running_quotient(e[i] - 1, step[i], row[i]);
        if (step[i] < 0) return running_quotient(-e[i], -step[i], -row[i]);
        return running_quotient(0, 1, 0);  // unused: the edge's sign is the same along the row
    };
    running_quotient bounds[3] = {bound(0), bound(1), bound(2)};
    std::int64_t level[3] = {e[0], e[1], e[2]};  // the edge functions, read where step_i is 0
    for (std::int64_t y = y0; y <= y1; ++y) {
        std::int64_t lo = 0, hi = x1 - x0;
        for (int i = 0; i < 3; ++i) {
            if (step[i] > 0)
                hi = std::min(hi, bounds[i].q);
            else if (step[i] < 0)
                lo = std::max(lo, bounds[i].q + 1);
            else if (level[i] <= 0)
                hi = -1;
            bounds[i].advance();
            level[i] += row[i];
        }
        if (lo <= hi) run(y, x0 + lo, x0 + hi + 1);
    }
}

// The covered runs of rows y0..y1 of a box at most 8 columns wide (x1 - x0 < 8) whose edge functions fit 32 bits
// (halfspace_triangle::fits_32_), as run(y, first, end): each row's columns tested at once, four to a vector of 32-bit
// lanes (as llvmpipe evaluates its small triangles), with no branch per pixel; the run spans the covered lanes, since
// a row crosses a triangle in one run. The tiny faces of a dense mesh, whose few pixels a test each made a
// mispredicted branch each (a third of the armadillo's mispredictions).
template <typename Run>
void small_box_runs(const std::int64_t e[3], const std::int64_t step[3], const std::int64_t row[3], std::int64_t x0,
                    std::int64_t x1, std::int64_t y0, std::int64_t y1, Run& run) {
    // Unsigned lanes wrap by definition (the lanes past x1 may); the box's own values fit 32 bits, so their signed
    // reading is exact.
    typedef std::uint32_t u32x4 __attribute__((vector_size(16)));
    typedef std::int32_t i32x4 __attribute__((vector_size(16)));
    const auto covered_bits = [](const u32x4(&lanes)[3]) {
        const i32x4 in = (reinterpret_cast<const i32x4&>(lanes[0]) > 0) &
                         (reinterpret_cast<const i32x4&>(lanes[1]) > 0) &
                         (reinterpret_cast<const i32x4&>(lanes[2]) > 0);
#if defined(__SSE2__)
        return static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(reinterpret_cast<const __m128i&>(in))));
#else
        return static_cast<unsigned>((in[0] & 1) | (in[1] & 2) | (in[2] & 4) | (in[3] & 8));
#endif
    };
    u32x4 left[3], right[3], up[3];  // columns x0 + k and x0 + 4 + k; a row's growth
    for (int i = 0; i < 3; ++i) {
        const std::uint32_t s = static_cast<std::uint32_t>(step[i]), first = static_cast<std::uint32_t>(e[i]);
        left[i] = u32x4{first, first - s, first - 2 * s, first - 3 * s};
        right[i] = left[i] - 4 * s;
        up[i] = u32x4{} + static_cast<std::uint32_t>(row[i]);
    }
    const unsigned inside = (1u << (x1 - x0 + 1)) - 1;  // the box's columns
    const bool wide = x1 - x0 >= 4;
    for (std::int64_t y = y0; y <= y1; ++y) {
        unsigned bits = covered_bits(left);
        if (wide) bits |= covered_bits(right) << 4;
        bits &= inside;
        if (bits != 0) run(y, x0 + __builtin_ctz(bits), x0 + 32 - __builtin_clz(bits));
        for (int i = 0; i < 3; ++i) {
            left[i] += up[i];
            right[i] += up[i];
        }
    }
}
}  // namespace detail

template <typename Integer, typename Run>
void halfspace_triangle::walk(std::int64_t x0, std::int64_t x1, std::int64_t y0, std::int64_t y1, Run& run) const {
    Integer step[3], row[3], e[3];
    for (int i = 0; i < 3; ++i) {
        // Multiplications by 2^bits, not shifts: the values may be negative.
        const std::int64_t one = std::int64_t{1} << bits_;
        step[i] = static_cast<Integer>(dcdx_[i]) * one;
        row[i] = static_cast<Integer>(dcdy_[i]) * one;
        if constexpr (std::is_same_v<Integer, std::int64_t>)
            e[i] = static_cast<std::int64_t>(c_[i]) - dcdx_[i] * (x0 * one) + dcdy_[i] * (y0 * one);  // fits_64_
        else
            e[i] = c_[i] - static_cast<int128>(dcdx_[i]) * (x0 * one) + static_cast<int128>(dcdy_[i]) * (y0 * one);
    }
    // A wide row's covered run is found from its edges' bounds; a narrow one's by testing its few pixels, stopping
    // where the run ends.
    constexpr std::int64_t narrow = 8;
    if constexpr (std::is_same_v<Integer, std::int64_t>) {
        if (x1 - x0 >= narrow) {
            detail::covered_runs(e, step, row, x0, x1, y0, y1, run);
            return;
        }
        if (fits_32_) {
            detail::small_box_runs(e, step, row, x0, x1, y0, y1, run);
            return;
        }
    }
    for (std::int64_t y = y0; y <= y1; ++y) {
        Integer ex[3] = {e[0], e[1], e[2]};
        std::int64_t first = x1 + 1, end = x1 + 1;
        for (std::int64_t x = x0; x <= x1; ++x) {
            if (ex[0] > 0 && ex[1] > 0 && ex[2] > 0) {
                if (first > x1) first = x;
            } else if (first <= x1) {
                end = x;
                break;
            }
            for (int i = 0; i < 3; ++i) ex[i] -= step[i];
        }
        if (first <= x1) run(y, first, end);
        for (int i = 0; i < 3; ++i) e[i] += row[i];
    }
}

}  // namespace cpu_renderer
