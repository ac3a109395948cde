// render_state: every knob of the pipeline in one struct (the moderngl context's way: one object with
// properties), handed to the image and to the engine; checked in one place (validate()).
#pragma once

#include "fragment_program.hpp"
#include "texture.hpp"

namespace cpu_renderer {

// How a triangle with per-vertex colours is filled (lab 4.2).
enum class triangle_fill {
    flat,         // one colour (the first vertex's in batch calls)
    barycentric,  // direct barycentric coordinates from determinant ratios at each pixel
    incremental,  // two successive linear interpolations: along the edges, then along the column
    perspective,  // barycentric weights corrected by each vertex's clip w: GL's smooth (perspective-correct)
};

// What the z-buffer holds and tests (the lab: view z; GL: window z), and in which format.
enum class depth_mode { view_z, window_z };
enum class depth_format {
    float32,  // the lab's float z-buffer
    unorm24,  // GL's usual 24-bit integer buffer: the tested value quantized to 1/(2^24 - 1), nearest
};

// Which rasterizer fills triangles.
enum class raster_mode {
    lab,        // the lab's: Bresenham edges, filled by columns between them (integer vertices)
    halfspace,  // GL's: pixel centres inside three edge functions, vertices in fixed point, llvmpipe's fill rule
};

// Where the lab's lighting model is evaluated.
enum class shading_mode {
    per_vertex,    // Gouraud: at the vertices, colours interpolated (the lab)
    per_fragment,  // at every fragment, from the interpolated normal and position
};

struct render_state {
    raster_mode raster = raster_mode::lab;
    int subpixel_bits = 8;                            // the half-space rasterizer's fixed point (llvmpipe's: 8)
    triangle_fill fill = triangle_fill::barycentric;  // the engine's fill of 3D triangles
    depth_mode depth = depth_mode::view_z;            // what the z-buffer tests
    cpu_renderer::depth_format depth_format = cpu_renderer::depth_format::float32;
    double far = 1.0;                                 // unorm24 of view z quantizes z / (z + far)
    bool single_precision = false;                    // the `scalar` knob: set-up and interpolation in float
    shading_mode shading = shading_mode::per_vertex;  // the engine's lighting, per vertex or per fragment
    bool cull_back_faces = false;                     // off by default, as in the lab; front faces wind CCW
    cpu_renderer::texture_arithmetic texture_arithmetic = cpu_renderer::texture_arithmetic::exact;
    // The classic crack, for the diagnoses' pictures only (never in a mode): the half-space rasterizer leaves a
    // centre exactly on any edge uncovered, so that a centre on a shared edge belongs to neither triangle.
    bool strict_ties = false;
    program_settings program{};  // the programmable interpolation (lab part 6)

    // Throws std::invalid_argument naming the first knob out of range.
    void validate() const;
};

// Throws std::invalid_argument unless 0 <= bits <= 16.
void check_subpixel_bits(int bits);
// Throws std::invalid_argument unless `far` is positive and finite; `who` prefixes the message.
void check_depth_far(double far, const char* who);

}  // namespace cpu_renderer
