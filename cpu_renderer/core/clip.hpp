// The clip stage (GL spec 13.7), twice: the lab's clipper, in the camera's frame in double against the view
// volume with a guard band (view_clipper), and GL's primitive clipping as Mesa's draw module does it for
// llvmpipe (draw_pipe_clip.c, do_clip_tri), in float32 and in the same order of operations, so that the
// half-space rasterizer receives the vertices GL's rasterizer receives. llvmpipe clips x and y at the viewport
// (no guard band for these shaders) and z at -w <= z <= w.
#pragma once

#include <vector>

#include "math.hpp"
#include "render_state.hpp"
#include "varyings.hpp"
#include "vertex.hpp"

namespace cpu_renderer {

// A vertex on its way through the lab's clipper: its point in the camera's frame and its varyings.
struct view_vertex {
    v3 view;
    fragment_attributes attributes;
};

// Where the engine rasterizes a point: the lab's pixel frame, integers at pixel centres.
struct screen_point {
    double x, y;
};

// The lab's clipper for one camera and image size.
struct view_clipper {
    camera cam;
    int width = 0, height = 0;
    raster_mode raster = raster_mode::lab;
    bool window_depth = false;  // new vertices take GL's window z rather than the lab's view z
    std::vector<clip_plane> planes;
    double focal = 1.0;  // cam.focal_pixels(height), computed once

    view_clipper() = default;
    view_clipper(const camera& c, int w, int h, raster_mode r, bool window_z)
        : cam(c),
          width(w),
          height(h),
          raster(r),
          window_depth(window_z),
          planes(view_volume(c, w, h)),
          focal(c.focal_pixels(h)) {}

    // A vertex nearer the eye plane than this (in view z) has no usable screen-space image: it projects more
    // than a thousand times further than a vertex on the near plane, up to infinity. Its triangle is
    // interpolated perspective-correctly, as one with a vertex behind the camera (the GL reference applies the
    // same margin).
    double eye_margin() const { return 1e-3 * cam.near; }
    // The lab's integer pixel of window coordinates (inside the guard band, so the floor fits an int).
    static p2d to_pixel(const v3& window);
    // Where a point of the camera's frame is rasterized: the lab's integer pixel, or (half-space) its exact
    // projection.
    screen_point raster_position(const v3& view) const;
    // Whether a point is inside every plane of the view volume (a triangle of three such points needs no clipping).
    bool inside(const v3& view) const {
        bool in = true;
        for (const clip_plane& plane : planes) in = in && plane.distance(view) >= 0.0;
        return in;
    }

    // Sutherland-Hodgman against each plane of the view volume (GL spec 13.7); new vertices interpolate the
    // original triangle (see clip.cpp), perspective-correctly when `perspective_fill`.
    void clip_polygon(std::vector<view_vertex>& polygon, bool perspective_fill) const;
    // The parameter interval [t0, t1] of segment a-b inside every plane (GL spec 13.7, lines); false when empty.
    bool clip_segment(const v3& a, const v3& b, double* t0, double* t1) const;
};

// A vertex in clip space with its varyings, as floats (GL's vertex shader outputs).
struct clip_space_vertex {
    float pos[4];  // x, y, z, w
    static constexpr int attribute_count = varying::count;
    float attr[attribute_count];  // indexed by varying::index
    bool original = true;         // false for a vertex the clipper made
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
