// The geometric oracle's per-sample passes (reports/geometry_oracle.py), in plain C++: which samples lie inside or
// on each triangle, and each sample's distance to the nearest triangle edge. Written for the judge alone: it shares
// no code with the CPU renderer (cpu_renderer/core) and no Python header. Every value is the float64 operation of
// the Python definitions, in their order (the build turns floating-point contraction off), so that the results
// are the same bits as the numpy formulation (tests/oracle_reference.py, compared in the tests). Bad ids, boxes
// outside the image or bad sizes throw std::invalid_argument.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace geometry_oracle {

// Triangles as corners [T][3][2] in the lab frame (samples at integer points), and per-triangle sample boxes
// lo..hi [T][2] (inclusive, clipped to the image; empty when lo > hi on an axis).
struct triangle_boxes {
    const double* corners;
    const std::int32_t* lo;
    const std::int32_t* hi;
    std::size_t count;
};

// The samples strictly inside a triangle (every edge function, the triangle turned counter-clockwise, > 0) and
// those on its boundary and nowhere outside (the least is 0): ties.
struct coverage_samples {
    std::vector<std::int64_t> inside_flat;  // row * width + column
    std::vector<std::int32_t> inside_primitive;
    std::vector<double> inside_values;                      // 3 per sample: the edge functions' float64 values
    std::vector<std::int32_t> tie_x, tie_y, tie_primitive;  // by triangle, row, column
    std::vector<std::uint8_t> tie_on;                       // 3 per tie: whether the sample is on edge k
};

// The exact sign of (b - a) x (p - a): +1, 0 or -1, whatever the doubles (no overflow: |values| < 1e150).
int exact_orientation_sign(double ax, double ay, double bx, double by, double px, double py);

// Coverage of triangles `ids` over their boxes. `orientation` is each triangle's exact sign of area (+1 or -1:
// zero-area triangles are not passed); `exact_float` says the float64 edge functions of a triangle are exact
// (integer corners below 2^26), so that no sign needs the exact second look.
coverage_samples coverage(const triangle_boxes& triangles, const std::int64_t* ids, std::size_t id_count,
                          const std::uint8_t* exact_float, const std::int8_t* orientation, int width, int height);

// The least distance from each sample to an edge of triangles `ids` (over the boxes, widened by `radius`), where
// it is within `radius`, and the highest id at that distance: `best` [H*W] starts at +inf, `nearest` at -1.
// Boxes above `large_box` samples are visited only along each edge's band. Ties (samples on a triangle's
// boundary: `tie_flat`, `tie_primitive`) count at distance 0.
void nearest_edges(const triangle_boxes& triangles, const std::int64_t* ids, std::size_t id_count, double radius,
                   std::int64_t large_box, int width, int height, const std::int64_t* tie_flat,
                   const std::int32_t* tie_primitive, std::size_t tie_count, double* best, std::int32_t* nearest);

// The edges shared by usable triangles: edge k of triangle t (row 3 t + k, from corner k to corner k + 1) keyed
// by its endpoints in (x, y) order whichever way it runs, compared as the bytes of their doubles; `shared` [3T]
// says the row's key is another usable row's, and `edges` [S][4] lists each such key once (first x, first y,
// second x, second y), in the order of its first row.
struct shared_edge_rows {
    std::vector<std::uint8_t> shared;
    std::vector<double> edges;
};
shared_edge_rows shared_edges(const double* corners, std::size_t count, const std::uint8_t* usable);

// Per pixel over (flat, value) pairs: count[p] += pairs at p, least[p] = min(least[p], values), greatest[p] =
// max(greatest[p], values) (numpy's bincount and minimum.at / maximum.at); `least` may be null (not wanted).
// Flat indices must lie below `pixels`.
void accumulate(const std::int64_t* flat, const std::int32_t* values, std::size_t n, std::size_t pixels,
                std::int32_t* count, std::int32_t* least, std::int32_t* greatest);

// The depth order of the samples strictly inside triangles (flat, id, the lab's z): per pixel the nearest
// triangle (equal z: the lowest id; `front` starts as the last containing triangle or -1 and is overwritten
// where a sample has a z) and the relative gap (z2 - z1) / max(|z1|, 1e-300) to the nearest other triangle where
// two or more contain the centre (`gap` starts at +inf). NaN propagates as numpy's minimum propagates it.
void depth_order(const std::int64_t* flat, const std::int32_t* ids, const double* z, std::size_t n,
                 const std::int32_t* inside_count, std::size_t pixels, std::int32_t* front, double* gap);

}  // namespace geometry_oracle
