// The Gouraud fill's fragments a row's run at a time, eight per step in SIMD lanes: what barycentric_fragment
// computes for a face whose fragments read colour and depth alone (the plane weights, perspective division, the
// colour and depth), lane for lane with the same IEEE operations in the same order and no fused multiply-add, so
// that the pictures are the one-fragment-at-a-time path's bit for bit. The depth test and the writes stay with the
// image (in the run's order).
#pragma once

#include <cstdint>

namespace cpu_renderer {

// The instructions the span fill runs on: one fragment at a time (scalar, the reference), SSE2 (every x86-64
// CPU) or AVX2 (where the CPU has it, checked at run time: the library itself is built for SSE2).
enum class simd_level { scalar, sse2, avx2 };

// The widest level this CPU runs.
simd_level best_simd_level();
bool simd_supported(simd_level level);
// A new image's level: the environment's CPU_RENDERER_SIMD (scalar, sse2 or avx2: to compare or time them, as
// numpy's NPY_DISABLE_CPU_FEATURES), else SSE2. Not AVX2 by default: on the Xeon this was measured on, a mesh of
// small faces (the armadillo) drew 15-20% slower with it (24 against 20 ms a frame: sporadic 256-bit
// multiplications lower the core's clock for the whole frame), and large faces drew no faster than in SSE2.
// Throws std::invalid_argument for another value, or avx2 on a CPU without it.
simd_level default_simd_level();

// A face as the Gouraud fill reads it, in the scalar type S: plane_setup's vertices and area, each vertex's colour
// and depth (lab[k][0..3]) and clip w.
template <typename S>
struct gouraud_face {
    S v[6];
    S area;
    S lab[3][4];
    S w[3];
};

// The fragments of one step: eight floats or four doubles (a 256-bit register of either).
template <typename S>
constexpr int span_lanes = 32 / static_cast<int>(sizeof(S));

// One step's fragments: colour channels (0..255) and the depth handed to the depth test, per lane.
template <typename S>
struct span_fragments {
    std::int32_t channel[3][span_lanes<S>];
    S depth[span_lanes<S>];
};

// The fragments at pixel centres (px + k + 1/2, py_gl + 1/2), k = 0..span_lanes<S> - 1, of GL row py_gl (lanes
// past a run's end are computed and ignored). `level` is sse2 or avx2.
template <typename S, bool Perspective, bool AffineZ>
void gouraud_span(simd_level level, const gouraud_face<S>& face, std::int64_t px, std::int64_t py_gl,
                  span_fragments<S>& out);

}  // namespace cpu_renderer
