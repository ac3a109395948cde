// The interpolation of varyings across a primitive: the lab's two successive linear interpolations (lab 4.2,
// second method) and barycentric weights, screen-space or perspective-correct (GL spec 14.6.1, eqs. 14.9, 14.10).
// Every rasterizer computes its weights its own way (the lab's determinant ratios, llvmpipe's plane set-up) and
// hands them to the one function barycentric_varyings().
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "color.hpp"
#include "math.hpp"
#include "varyings.hpp"

namespace cpu_renderer {

// (1 - t) a + t b computed in the scalar type S (the `scalar` knob: float or double); the colour channels as
// the programmable interpolation P blends them (lab 4.2, successive interpolations; lab part 6).
template <typename S, typename P>
fragment_attributes lerp_varyings(const fragment_attributes& a, const fragment_attributes& b, double t_,
                                  const P& program) {
    const S t = static_cast<S>(t_), u = S(1) - t;
    fragment_attributes f;
    for (int i = varying::red; i <= varying::blue; ++i)
        f[i] = static_cast<double>(program.template blend<S>(static_cast<S>(a[i]), static_cast<S>(b[i]), t));
    f[varying::depth] =
        static_cast<double>(u * static_cast<S>(a[varying::depth]) + t * static_cast<S>(b[varying::depth]));
    f.w = static_cast<double>(u * static_cast<S>(a.w) + t * static_cast<S>(b.w));
    add_varyings(f, a, static_cast<double>(u));
    add_varyings(f, b, static_cast<double>(t));
    return f;
}

// The varyings at a fragment of barycentric (screen-space) weights b (GL spec 14.6.1): the lab's attributes in
// S, the others in double; with `perspective` each weight divided by its vertex's clip w and renormalised
// (eq. 14.9, GL's smooth), else affine (eq. 14.10, noperspective). `affine_z` keeps the depth affine whatever
// the colours do (GL's window z).
template <typename S>
fragment_attributes barycentric_varyings(S b[3], const fragment_attributes* const a[3], bool perspective,
                                         bool affine_z) {
    const auto at = [&](int i) {
        return static_cast<double>(b[0] * static_cast<S>((*a[0])[i]) + b[1] * static_cast<S>((*a[1])[i]) +
                                   b[2] * static_cast<S>((*a[2])[i]));
    };
    const double z_affine = at(varying::depth);
    if (perspective) {
        for (int k = 0; k < 3; ++k) b[k] /= static_cast<S>(a[k]->w);
        const S sum = b[0] + b[1] + b[2];
        for (int k = 0; k < 3; ++k) b[k] /= sum;
    }
    fragment_attributes f;
    for (int i = varying::red; i <= varying::blue; ++i) f[i] = at(i);
    f[varying::depth] = affine_z ? z_affine : at(varying::depth);
    for (int k = 0; k < 3; ++k) add_varyings(f, *a[k], static_cast<double>(b[k]));
    return f;
}

// The lab's barycentric weights of the pixels (x, y) of column x in the triangle v = (A, B, C) as (x, y) pairs
// (lab 4.2): determinant ratios over det(A - C, B - C), each computed on its own. The products that hold for the
// whole column are computed once, by the same operations, so each pixel's weights are the same numbers.
template <typename S>
class lab_column_weights {
public:
    lab_column_weights(S x, const S v[6])
        : by_(v[3]),
          cy_(v[5]),
          column_{(x - v[4]) * (v[3] - v[5]), (x - v[4]) * (v[5] - v[1]), (x - v[2]) * (v[1] - v[3])},
          row_{v[2] - v[4], v[4] - v[0], v[0] - v[2]} {}
    void at(S y, S denominator, S b[3]) const {
        b[0] = (column_[0] - (y - cy_) * row_[0]) / denominator;
        b[1] = (column_[1] - (y - cy_) * row_[1]) / denominator;
        b[2] = (column_[2] - (y - by_) * row_[2]) / denominator;
    }

private:
    S by_, cy_;
    S column_[3];  // (x - cx)(by - cy), (x - cx)(cy - ay), (x - bx)(ay - by)
    S row_[3];     // bx - cx, cx - ax, ax - bx: the factors of y - cy, y - cy and y - by
};

// The weights of one pixel (x, y).
template <typename S>
void lab_weights(S x, S y, const S v[6], S denominator, S b[3]) {
    lab_column_weights<S>(x, v).at(y, denominator, b);
}

// llvmpipe's weights of pixel centre (cx, cy) in the unsnapped float triangle v (lp_setup_tri.c's planes): two
// edge-function ratios, the third weight 1 minus their sum.
template <typename S>
void plane_weights(S cx, S cy, const S v[6], S area, S b[3]) {
    const S x0 = v[0], y0 = v[1], x1 = v[2], y1 = v[3], x2 = v[4], y2 = v[5];
    b[0] = ((x1 - cx) * (y2 - cy) - (x2 - cx) * (y1 - cy)) / area;
    b[1] = ((x2 - cx) * (y0 - cy) - (x0 - cx) * (y2 - cy)) / area;
    b[2] = S(1) - b[0] - b[1];
}

// A triangle set up for the lab's weights in S (lab 4.2): A, B, C = u0, u1, u2; the denominator det(A - C, B - C).
template <typename S>
struct lab_setup {
    S v[6];
    S denominator;
    explicit lab_setup(const p2d u[3])
        : v{S(u[0].x), S(u[0].y), S(u[1].x), S(u[1].y), S(u[2].x), S(u[2].y)},
          denominator((v[0] - v[4]) * (v[3] - v[5]) - (v[1] - v[5]) * (v[2] - v[4])) {}
    fragment_attributes at(S x, S y, const fragment_attributes* const a[3], bool perspective, bool affine_z) const {
        S b[3];
        lab_weights(x, y, v, denominator, b);
        return barycentric_varyings(b, a, perspective, affine_z);
    }
};

// A triangle in window coordinates set up for llvmpipe's weights in S: its vertices and twice its signed area.
template <typename S>
struct plane_setup {
    S v[6];
    S area;
    plane_setup(const float x[3], const float y[3])
        : v{S(x[0]), S(y[0]), S(x[1]), S(y[1]), S(x[2]), S(y[2])},
          area((v[2] - v[0]) * (v[5] - v[1]) - (v[4] - v[0]) * (v[3] - v[1])) {}
    fragment_attributes at(S cx, S cy, const fragment_attributes* const a[3], bool perspective, bool affine_z) const {
        S b[3];
        plane_weights(cx, cy, v, area, b);
        return barycentric_varyings(b, a, perspective, affine_z);
    }
};

// The lab's color holds integers: the colour varyings rounded, and an interpolated colour rounded where it is
// stored (the ends of the incremental fill).
color rounded(const fragment_attributes& a);
fragment_attributes stored(const fragment_attributes& a);

// The lab's incremental interpolation on the half-space rasterizer's coverage: in each pixel column, the values
// where the column's centre line crosses the triangle's lowest and highest edges (interpolated along those
// edges, colours stored as the lab's integer colour), then linearly along the column.
struct column_ends {
    bool valid = false;
    double y_low = 0.0, y_high = 0.0;
    fragment_attributes low, high;
};

// The column ends of pixel columns x0..x1 of a triangle in window coordinates x[3], y[3].
template <typename S, typename P>
void incremental_columns(const float x[3], const float y[3], const fragment_attributes* const a[3], std::int64_t x0,
                         std::int64_t x1, const P& program, std::vector<column_ends>& columns) {
    columns.assign(static_cast<std::size_t>(x1 - x0 + 1), column_ends{});
    for (std::int64_t px = x0; px <= x1; ++px) {
        const double cx = px + 0.5;
        column_ends& c = columns[static_cast<std::size_t>(px - x0)];
        for (int i = 0; i < 3; ++i) {
            const int j = (i + 1) % 3;
            const double xa = x[i], xb = x[j];
            if (xa == xb || cx < std::min(xa, xb) || cx > std::max(xa, xb)) continue;
            const double s = (cx - xa) / (xb - xa);
            const double yc = y[i] + s * (y[j] - y[i]);
            const fragment_attributes f = stored(lerp_varyings<S>(*a[i], *a[j], s, program));
            if (!c.valid || yc < c.y_low) c.y_low = yc, c.low = f;
            if (!c.valid || yc > c.y_high) c.y_high = yc, c.high = f;
            c.valid = true;
        }
    }
}

}  // namespace cpu_renderer
