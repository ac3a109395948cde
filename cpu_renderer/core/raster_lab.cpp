#include "raster_lab.hpp"

#include <algorithm>
#include <cmath>

namespace cpu_renderer {

namespace {
__extension__ typedef __int128 wide;  // 2 * step * d_minor reaches 2^65 for segments spanning the whole int range

// Ceiling of n / d for d > 0 and any sign of n.
wide ceil_div(wide n, wide d) {
    return n >= 0 ? (n + d - 1) / d : -((-n) / d);
}

std::int64_t ceil_div64(std::int64_t n, std::int64_t d) {
    return n >= 0 ? (n + d - 1) / d : -((-n) / d);
}

// Below this major length (2^30) every product of the closed form stays below 2^62: 64 bits are exact.
constexpr std::int64_t narrow_length = std::int64_t{1} << 30;
// Below short_length (2^15 pixels: any segment within an image) the numerators stay below 2^32: unsigned 32-bit
// division, several times quicker than 64-bit division on x86.
std::int64_t div32(std::int64_t n, std::int64_t d) {
    return static_cast<std::uint32_t>(n) / static_cast<std::uint32_t>(d);
}

bool before(const p2d& a, const p2d& b) {
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}
}  // namespace

bresenham_segment::bresenham_segment(const p2d& u0, const p2d& u1)
    : u0_(u0), u1_(u1), start_(before(u1, u0) ? u1 : u0), end_(before(u1, u0) ? u0 : u1) {
    const std::int64_t dx = std::int64_t(end_.x) - start_.x;  // >= 0 by the canonical order
    const std::int64_t dy = std::int64_t(end_.y) - start_.y;
    x_major_ = dx >= std::llabs(dy);
    if (x_major_) {
        major_length_ = dx;
        minor_length_ = std::llabs(dy);
        major_sign_ = 1;
        minor_sign_ = dy < 0 ? -1 : 1;
    } else {
        major_length_ = std::llabs(dy);
        minor_length_ = dx;
        major_sign_ = dy < 0 ? -1 : 1;
        minor_sign_ = 1;
    }
}

std::int64_t bresenham_segment::minor_offset(std::int64_t step) const {
    if (major_length_ == 0) return 0;
    // Nearest integer to step * minor / major, ties towards the start (as the lab's loop breaks them). Exact in
    // 64 bits for a segment shorter than 2^30 pixels (every one within reach of an image); 128 bits otherwise.
    if (major_length_ < short_length) return div32(2 * step * minor_length_ + major_length_ - 1, 2 * major_length_);
    if (major_length_ < narrow_length) return (2 * step * minor_length_ + major_length_ - 1) / (2 * major_length_);
    const wide num = 2 * wide(step) * minor_length_ + major_length_ - 1;
    return static_cast<std::int64_t>(num / (2 * wide(major_length_)));
}

p2d bresenham_segment::pixel(std::int64_t step) const {
    const std::int64_t minor = minor_sign_ * minor_offset(step);
    if (x_major_) return {static_cast<int>(start_.x + step), static_cast<int>(start_.y + minor)};
    return {static_cast<int>(start_.x + minor), static_cast<int>(start_.y + major_sign_ * step)};
}

double bresenham_segment::alpha(const p2d& u) const {
    if (length_ < 0.0) length_ = std::hypot(double(u1_.x) - u0_.x, double(u1_.y) - u0_.y);
    if (length_ == 0.0) return 0.0;
    const double a = std::hypot(double(u.x) - u0_.x, double(u.y) - u0_.y) / length_;
    return std::min(1.0, a);
}

std::pair<std::int64_t, std::int64_t> bresenham_segment::steps_in_column(int x) const {
    const std::int64_t k = std::int64_t(x) - start_.x;
    if (x_major_) {
        if (k < 0 || k > major_length_) return {1, 0};
        return {k, k};
    }
    if (k < 0 || k > minor_length_) return {1, 0};
    if (minor_length_ == 0) return {0, major_length_};
    // Steps j with minor_offset(j) == k: 2Mk - M + 1 <= 2jm  and  2jm < 2Mk + M + 1.
    if (major_length_ < short_length) {
        // ceil(n / d) of a positive n as (n + d - 1) / d; a numerator <= 0 gives a ceiling <= 0, hence step 0.
        const std::int64_t M = major_length_, m = minor_length_, low = 2 * M * k - M + 1;
        const std::int64_t lo = low <= 0 ? 0 : div32(low + 2 * m - 1, 2 * m);
        const std::int64_t hi = std::min<std::int64_t>(M, div32(2 * M * k + M + 1 + 2 * m - 1, 2 * m) - 1);
        return {lo, hi};
    }
    if (major_length_ < narrow_length) {
        const std::int64_t M = major_length_, m = minor_length_;
        const std::int64_t lo = std::max<std::int64_t>(0, ceil_div64(2 * M * k - M + 1, 2 * m));
        const std::int64_t hi = std::min<std::int64_t>(M, ceil_div64(2 * M * k + M + 1, 2 * m) - 1);
        return {lo, hi};
    }
    const wide M = major_length_, m = minor_length_;
    const wide lo = std::max<wide>(0, ceil_div(2 * M * k - M + 1, 2 * m));
    const wide hi = std::min<wide>(M, ceil_div(2 * M * k + M + 1, 2 * m) - 1);
    return {static_cast<std::int64_t>(lo), static_cast<std::int64_t>(hi)};
}

std::pair<std::int64_t, std::int64_t> bresenham_segment::steps_in_window(const pixel_window& w) const {
    std::int64_t lo, hi;
    if (x_major_) {
        lo = std::int64_t(w.x_min) - start_.x;
        hi = std::int64_t(w.x_max) - start_.x;
    } else if (major_sign_ > 0) {
        lo = std::int64_t(w.y_min) - start_.y;
        hi = std::int64_t(w.y_max) - start_.y;
    } else {
        lo = std::int64_t(start_.y) - w.y_max;
        hi = std::int64_t(start_.y) - w.y_min;
    }
    return {std::max<std::int64_t>(0, lo), std::min(major_length_, hi)};
}

namespace algorithm {

namespace {
std::vector<pixel_interp> walk(const bresenham_segment& seg, const p2d& u0, std::int64_t lo, std::int64_t hi,
                               const pixel_window* window) {
    std::vector<pixel_interp> out;
    if (lo > hi) return out;
    out.reserve(static_cast<std::size_t>(hi - lo + 1));
    const bool forward = seg.pixel(0) == u0;  // walk from u0, whichever end the canonical start is
    for (std::int64_t i = 0; i <= hi - lo; ++i) {
        const p2d u = seg.pixel(forward ? lo + i : hi - i);
        if (window && (u.x < window->x_min || u.x > window->x_max || u.y < window->y_min || u.y > window->y_max))
            continue;
        out.push_back({u, seg.alpha(u)});
    }
    return out;
}
}  // namespace

std::vector<pixel_interp> bresenham(const p2d& u0, const p2d& u1) {
    const bresenham_segment seg(u0, u1);
    return walk(seg, u0, 0, seg.size() - 1, nullptr);
}

std::vector<pixel_interp> bresenham(const p2d& u0, const p2d& u1, const pixel_window& window) {
    const bresenham_segment seg(u0, u1);
    const auto [lo, hi] = seg.steps_in_window(window);
    return walk(seg, u0, lo, hi, &window);
}

namespace {
// Widens a column with one edge pixel; ties keep the pixel seen first, as the lab's loop does.
void widen(scanline_column& column, const p2d& u, double alpha, int line_index) {
    scanline_data& low = column.first;
    scanline_data& high = column.second;
    if (low.line_index < 0 || u.y < low.u.y) low = {u, alpha, line_index};
    if (high.line_index < 0 || u.y > high.u.y) high = {u, alpha, line_index};
}
}  // namespace

void scanline_buffer(const std::vector<pixel_interp>& vec, const int& line_number, const int& x_min,
                     std::vector<scanline_column>* buffer) {
    for (const pixel_interp& p : vec) {
        const std::int64_t k = std::int64_t(p.u.x) - x_min;
        if (k < 0 || k >= static_cast<std::int64_t>(buffer->size())) continue;
        widen((*buffer)[static_cast<std::size_t>(k)], p.u, p.alpha, line_number);
    }
}

std::vector<scanline_column> triangle_scanline(const p2d& u0, const p2d& u1, const p2d& u2, int x_first, int x_last) {
    std::vector<scanline_column> buffer;
    triangle_scanline(u0, u1, u2, x_first, x_last, buffer);
    return buffer;
}

namespace {
// widen() with the pixel's alpha computed only where it is kept (a hypot each), and only when asked.
void widen(scanline_column& column, const bresenham_segment& seg, const p2d& u, int line_index, bool alphas) {
    scanline_data& low = column.first;
    scanline_data& high = column.second;
    const bool to_low = low.line_index < 0 || u.y < low.u.y, to_high = high.line_index < 0 || u.y > high.u.y;
    if (!to_low && !to_high) return;
    const double alpha = alphas ? seg.alpha(u) : 0.0;
    if (to_low) low = {u, alpha, line_index};
    if (to_high) high = {u, alpha, line_index};
}
}  // namespace

void triangle_scanline(const p2d& u0, const p2d& u1, const p2d& u2, int x_first, int x_last,
                       std::vector<scanline_column>& buffer, bool alphas) {
    buffer.assign(x_last >= x_first ? static_cast<std::size_t>(x_last - x_first + 1) : 0, scanline_column{});
    const p2d vertices[3] = {u0, u1, u2};
    for (int edge = 0; edge < 3; ++edge) {
        const bresenham_segment seg(vertices[edge], vertices[(edge + 1) % 3]);
        const int from = std::max(x_first, seg.x_min()), to = std::min(x_last, seg.x_max());
        if (from > to) continue;
        seg.for_each_column(from, to, [&](int x, const p2d& a, const p2d& b) {
            scanline_column& column = buffer[static_cast<std::size_t>(x - x_first)];
            // Within one column an edge's pixels are a vertical run: its two ends are its extremes, and they
            // never tie with each other, so only ties between edges remain (the first edge keeps them).
            widen(column, seg, a, edge, alphas);
            if (b != a) widen(column, seg, b, edge, alphas);  // the same pixel would change nothing
        });
    }
}

}  // namespace algorithm
}  // namespace cpu_renderer
