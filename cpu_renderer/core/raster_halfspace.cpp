#include "raster_halfspace.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cpu_renderer {

halfspace_triangle::halfspace_triangle(const gl_window_triangle& t, int subpixel_bits, bool strict_ties)
    : bits_(subpixel_bits) {
    if (subpixel_bits < 0 || subpixel_bits > 16)
        throw std::invalid_argument("subpixel_bits must be in 0..16, got " + std::to_string(subpixel_bits));
    for (int k = 0; k < 3; ++k) {
        if (!snappable(t.x[k], t.y[k]))
            throw std::invalid_argument("halfspace: window coordinates must be finite and within 1e9 pixels");
        // llvmpipe: _mm_cvtps_epi32((v - 0.5f) * FIXED_ONE), float32 arithmetic, rounding to nearest even.
        fx_[k] = snap(t.x[k], bits_);
        fy_[k] = snap(t.y[k], bits_);
    }
    set_up(snapped_box(fx_, fy_, bits_), strict_ties);
}

halfspace_triangle::halfspace_triangle(const std::int64_t fx[3], const std::int64_t fy[3], int subpixel_bits,
                                       bool strict_ties)
    : halfspace_triangle(fx, fy, snapped_box(fx, fy, subpixel_bits), subpixel_bits, strict_ties) {}

halfspace_triangle::halfspace_triangle(const std::int64_t fx[3], const std::int64_t fy[3], const snapped_box& box,
                                       int subpixel_bits, bool strict_ties)
    : bits_(subpixel_bits) {
    // Element by element: GCC made a loop of these two copies into two calls to memcpy.
    fx_[0] = fx[0], fx_[1] = fx[1], fx_[2] = fx[2];
    fy_[0] = fy[0], fy_[1] = fy[1], fy_[2] = fy[2];
    set_up(box, strict_ties);
}

void halfspace_triangle::set_up(const snapped_box& box, bool strict_ties) {
    const std::int64_t lo_x = box.lo_x, hi_x = box.hi_x, lo_y = box.lo_y, hi_y = box.hi_y;
    // 64-bit evaluation is exact when every coordinate (and so every edge delta and pixel position in fixed
    // point) stays below 2^30: products below 2^61, sums of three below 2^63. The set-up's own products (the
    // area, c_i) are then exact in 64 bits too.
    const std::int64_t limit = std::int64_t{1} << 30;
    fits_64_ = std::max(max3(-lo_x, hi_x, -lo_y), hi_y) < limit / 2;
    // An edge function at a point p of the box is dcdx (x_i - p.x) - dcdy (y_i - p.y) (+1), its deltas at most the
    // box's height H and width W: |E| <= 2 W H + 1, in 32 bits while 2 W H < 2^31 - 1 (a dense mesh's faces).
    fits_32_ = fits_64_ && 2 * (hi_x - lo_x) * (hi_y - lo_y) < (std::int64_t{1} << 31) - 1;
    // The signed area of llvmpipe's calc_fixed_position; a clockwise triangle has v0 and v1 swapped.
    if (fits_64_)
        area_ = (fx_[0] - fx_[1]) * (fy_[2] - fy_[0]) - (fx_[2] - fx_[0]) * (fy_[0] - fy_[1]);
    else
        area_ = static_cast<int128>(fx_[0] - fx_[1]) * (fy_[2] - fy_[0]) -
                static_cast<int128>(fx_[2] - fx_[0]) * (fy_[0] - fy_[1]);
    // This area is positive for a clockwise triangle in the bottom-up frame (llvmpipe's "ccw" is y-down).
    clockwise_ = area_ > 0;
    // By selects, not a branch: a mesh's faces wind either way in no order a predictor learns.
    const bool swap = area_ < 0;
    const std::int64_t x0 = fx_[0], x1 = fx_[1], y0 = fy_[0], y1 = fy_[1];
    fx_[0] = swap ? x1 : x0;
    fx_[1] = swap ? x0 : x1;
    fy_[0] = swap ? y1 : y0;
    fy_[1] = swap ? y0 : y1;
    area_ = swap ? -area_ : area_;
    // Edge i runs from vertex i to vertex i + 1 (do_triangle_ccw). GL's fill convention as llvmpipe applies it
    // (bottom_edge_rule 0 in GL's bottom-up window frame, measured): a centre exactly on a left edge, or on a
    // horizontal edge with the triangle above it (our rows: the triangle's bottom edge), is covered.
    std::int64_t c64[3];
    for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        dcdx_[i] = fy_[i] - fy_[j];
        dcdy_[i] = fx_[i] - fx_[j];
        // Bitwise, not short-circuit: a branch here was mispredicted on one face in three of a mesh.
        const int tie = static_cast<int>(!strict_ties & ((dcdx_[i] < 0) | ((dcdx_[i] == 0) & (dcdy_[i] > 0))));
        if (fits_64_) {
            c64[i] = dcdx_[i] * fx_[i] - dcdy_[i] * fy_[i] + tie;
            c_[i] = c64[i];
        } else {
            c_[i] = static_cast<int128>(dcdx_[i]) * fx_[i] - static_cast<int128>(dcdy_[i]) * fy_[i] + tie;
        }
    }
    // Every centre inside lies in the box's ranges.
    x_min_ = box.x_min;
    x_max_ = box.x_max;
    y_min_ = box.y_min;
    y_max_ = box.y_max;
    small_ = fits_64_ && x_max_ - x_min_ <= 1 && y_max_ - y_min_ <= 1;
    if (!small_) return;
    // The edge functions at the box's four centres as walk() evaluates them (exact in 64 bits here), less 1: a
    // centre is covered where every one is >= 0, so the sign bits of their OR tell the centres that are not.
    const std::int64_t one = std::int64_t{1} << bits_;
    const std::int64_t px = x_min_ * one, py = y_min_ * one;
    std::uint64_t outside[4] = {0, 0, 0, 0};  // centres (0, 0), (1, 0), (0, 1), (1, 1) of the box
    for (int i = 0; i < 3; ++i) {
        const std::int64_t e00 = c64[i] - 1 - dcdx_[i] * px + dcdy_[i] * py;
        const std::int64_t e10 = e00 - dcdx_[i] * one, e01 = e00 + dcdy_[i] * one, e11 = e10 + dcdy_[i] * one;
        outside[0] |= static_cast<std::uint64_t>(e00);
        outside[1] |= static_cast<std::uint64_t>(e10);
        outside[2] |= static_cast<std::uint64_t>(e01);
        outside[3] |= static_cast<std::uint64_t>(e11);
    }
    // A centre outside the box is outside the triangle, so no bit of one is set.
    small_mask_ = 15u & ~static_cast<unsigned>((outside[0] >> 63) | (outside[1] >> 63) << 1 | (outside[2] >> 63) << 2 |
                                               (outside[3] >> 63) << 3);
}

}  // namespace cpu_renderer
