// The clip stage. GL's primitive clipping as Mesa's draw module does it for llvmpipe (draw_pipe_clip.c, do_clip_tri),
// in float32 and in the same order of operations, so that the half-space rasterizer receives the vertices GL's
// rasterizer receives. llvmpipe clips x and y at the viewport (no guard band for these shaders) and z at
// -w <= z <= w.
#pragma once

#include <vector>

namespace cpu_renderer {

// A vertex in clip space with its varyings (colour channels, the lab's view z).
struct clip_space_vertex {
    float pos[4];  // x, y, z, w
    static constexpr int attribute_count = 13;
    // r, g, b in 0..255, depth, then (per-fragment shading) normal and position, texture (u, v), rim
    float attr[attribute_count];
    bool original = true;  // false for a vertex the clipper made
};

// The viewport transform (GL spec 13.8) for a W x H viewport at the origin: GL window coordinates, y up.
struct viewport_transform {
    float scale[3];
    float translate[3];
    static viewport_transform for_size(int width, int height);
    // x * (1/w) * scale + translate. The clipper computes a new vertex's window position so, in C; the vertex
    // pipeline computes the original vertices' in LLVM code with a fused multiply-add where the CPU has one
    // (llvmpipe compiles for the host): `fused` says which.
    void apply(const float pos[4], float window[3], bool fused) const;
};

// The clipper's output: a convex polygon, emitted as triangles (poly[i-1], poly[i], poly[0]) for i = 2..n-1
// (the provoking vertex last, GL's default). Empty when the triangle lies outside. `noperspective`
// interpolates the varyings in screen space at new vertices (GL's noperspective qualifier), else with the
// clip-space parameter (smooth). Positions follow Mesa exactly; the screen-space parameter of noperspective
// varyings avoids Mesa's 0/0 (see interpolate()).
std::vector<clip_space_vertex> clip_triangle_like_mesa(const clip_space_vertex v[3], bool noperspective);

// The clip mask of one vertex: bit i set when it is outside Mesa's plane i: x <= w, -w <= x, y <= w,
// -w <= y, -w <= z, z <= w.
unsigned clip_mask(const float pos[4]);

// Whether this CPU has fused multiply-add, hence whether llvmpipe's vertex pipeline fuses the viewport transform.
bool host_has_fma();

}  // namespace cpu_renderer
