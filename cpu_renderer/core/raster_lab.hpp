// The lab's rasterizer (parts I and II): Bresenham segments and the column scanline buffer.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "exact_division.hpp"
#include "math.hpp"

namespace cpu_renderer {

// A pixel of a segment and its relative position alpha in [0, 1] along it (lab fig. 3).
struct pixel_interp {
    p2d u;
    double alpha = 0.0;
};

// One end of a column of the scanline buffer: the pixel, its alpha on its edge and the edge's index (lab 4.1).
struct scanline_data {
    p2d u;
    double alpha = 0.0;
    int line_index = -1;
};

using scanline_column = std::pair<scanline_data, scanline_data>;  // (y_min end, y_max end)

// An inclusive pixel rectangle that drawing is clipped to.
struct pixel_window {
    int x_min, y_min, x_max, y_max;
};

// A Bresenham segment in closed form. Walking the major axis from the canonical endpoint (the smaller in
// (x, y) order), the minor coordinate at step i is the nearest integer to i * d_minor / d_major, ties taken
// towards the start: the pixels of the lab's Bresenham loop run from that endpoint. The canonical start makes
// the pixel set independent of the order the endpoints are given in, and the closed form lets a segment far
// larger than the image be clipped without walking its invisible part.
class bresenham_segment {
public:
    bresenham_segment(const p2d& u0, const p2d& u1);

    // Number of pixels: max(|dx|, |dy|) + 1.
    std::int64_t size() const { return major_length_ + 1; }
    // The step-th pixel from the canonical start, 0 <= step < size().
    p2d pixel(std::int64_t step) const;
    // The lab's alpha: ||u - u0|| / ||u1 - u0|| measured from the endpoint given first (0 for a point).
    double alpha(const p2d& u) const;
    // The range of steps whose pixel lies in the given column, or an empty range (first > last).
    std::pair<std::int64_t, std::int64_t> steps_in_column(int x) const;
    // The range of steps whose major coordinate lies inside the window (the minor one may still be outside).
    std::pair<std::int64_t, std::int64_t> steps_in_window(const pixel_window& w) const;

    // The leftmost and rightmost columns of the segment.
    int x_min() const { return start_.x; }
    int x_max() const { return end_.x; }

    // column(x, a, b) for each column x in [from, to] within x_min()..x_max() (from <= to), left to right, with a
    // and b the segment's pixels there at its lowest and highest step (pixel(steps_in_column(x).first) and
    // .second): the same pixels, found incrementally from one column to the next (Bresenham's error term) instead
    // of by divisions in every column, for segments under 2^15 pixels.
    template <typename Column>
    void for_each_column(int from, int to, Column&& column) const;

private:
    static constexpr std::int64_t short_length = std::int64_t{1} << 15;
    std::int64_t minor_offset(std::int64_t step) const;

    p2d u0_, u1_;                   // as given: alpha is measured from u0
    mutable double length_ = -1.0;  // ||u1 - u0||, alpha's denominator, computed by the first alpha (a hypot)
    p2d start_, end_;               // canonical order: start_ <= end_ in (x, y) order
    bool x_major_;                  // |dx| >= |dy|
    std::int64_t major_length_, minor_length_;
    int major_sign_, minor_sign_;  // the major sign is +1 for x-major segments (start is leftmost)
};

template <typename Column>
void bresenham_segment::for_each_column(int from, int to, Column&& column) const {
    if (major_length_ >= short_length || major_length_ == 0) {
        for (int x = from; x <= to; ++x) {
            const auto [lo, hi] = steps_in_column(x);
            if (lo <= hi) column(x, pixel(lo), pixel(hi));
        }
        return;
    }
    const std::int64_t M = major_length_, m = minor_length_, k0 = std::int64_t(from) - start_.x;
    if (x_major_) {
        // One step per column: minor offset floor((2 k m + M - 1) / 2M) at step k.
        detail::running_quotient minor(2 * k0 * m + M - 1, 2 * M, 2 * m);
        for (int x = from; x <= to; ++x, minor.advance())
            column(x, p2d{x, static_cast<int>(start_.y + minor_sign_ * minor.q)},
                   p2d{x, static_cast<int>(start_.y + minor_sign_ * minor.q)});
        return;
    }
    if (m == 0) {  // vertical: one column, every step
        const p2d a = pixel(0), b = pixel(M);
        for (int x = from; x <= to; ++x) column(x, a, b);
        return;
    }
    // Column k holds steps ceil((2Mk - M + 1) / 2m) .. ceil((2Mk + M + 1) / 2m) - 1 (steps_in_column), clamped to
    // 0..M; ceil(n / d) = floor((n + d - 1) / d).
    detail::running_quotient lo(2 * M * k0 - M + 1 + 2 * m - 1, 2 * m, 2 * M);
    detail::running_quotient hi(2 * M * k0 + M + 1 + 2 * m - 1, 2 * m, 2 * M);
    const auto at = [&](int x, std::int64_t step) { return p2d{x, static_cast<int>(start_.y + major_sign_ * step)}; };
    for (int x = from; x <= to; ++x, lo.advance(), hi.advance()) {
        const std::int64_t first = std::max<std::int64_t>(0, lo.q), last = std::min<std::int64_t>(M, hi.q - 1);
        if (first <= last) column(x, at(x, first), at(x, last));
    }
}

namespace algorithm {

// The lab's bresenham (question 1): every pixel of the segment u0-u1 with its alpha, both endpoints included,
// from u0 to u1. Its pixel set is the same whichever endpoint comes first.
std::vector<pixel_interp> bresenham(const p2d& u0, const p2d& u1);

// The same pixels restricted to a window, without walking what lies outside it.
std::vector<pixel_interp> bresenham(const p2d& u0, const p2d& u1, const pixel_window& window);

// The lab's scanline_buffer (question 3): for each pixel of an edge, widen the [y_min, y_max] of its column.
// buffer[k] covers column x_min + k; columns never touched keep line_index -1.
void scanline_buffer(const std::vector<pixel_interp>& vec, const int& line_number, const int& x_min,
                     std::vector<scanline_column>* buffer);

// The scanline buffer of the triangle u0 u1 u2 (edges 0: u0-u1, 1: u1-u2, 2: u2-u0) for columns
// x_first..x_last only, computed per column from the closed form of each edge: equal to three bresenham calls
// plus scanline_buffer, but its cost grows with the visible columns, not with the triangle's size.
std::vector<scanline_column> triangle_scanline(const p2d& u0, const p2d& u1, const p2d& u2, int x_first, int x_last);
// The same into `buffer` (its storage reused from one triangle to the next); without `alphas` every alpha is left 0
// (a fill of barycentric weights reads none).
void triangle_scanline(const p2d& u0, const p2d& u1, const p2d& u2, int x_first, int x_last,
                       std::vector<scanline_column>& buffer, bool alphas = true);

}  // namespace algorithm
}  // namespace cpu_renderer
