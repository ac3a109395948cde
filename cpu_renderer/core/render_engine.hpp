// render_engine: the lab's projective pipeline for 3D triangles, lines and meshes (lab 2.2.8, part III):
// per vertex, shading (Gouraud) and projection; per triangle, clipping against the view volume and the
// scanline fill through the z-buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fragment.hpp"
#include "image_drawable.hpp"
#include "mesh.hpp"
#include "vertex.hpp"

namespace cpu_renderer {

// Where the lab's lighting model is evaluated.
enum class shading_mode {
    per_vertex,    // Gouraud: at the vertices, colours interpolated (the lab)
    per_fragment,  // at every fragment, from the interpolated normal and position
};

struct render_options {
    triangle_fill fill = triangle_fill::barycentric;
    bool cull_back_faces = false;  // off by default, as in the lab; front faces wind counter-clockwise
    raster_mode raster = raster_mode::lab;
    int subpixel_bits = 8;  // the half-space rasterizer's fixed point (llvmpipe's: 8)
    shading_mode shading = shading_mode::per_vertex;
};

// Indexed triangles in world coordinates: positions and normals [vertex_count][3], colours
// [vertex_count][3]; faces [face_count][3]. `normals` may be null when unlit; `face_colors`
// [face_count][3], when given, replaces the vertex colours of each face.
struct triangle_arrays {
    const double* positions = nullptr;
    const double* normals = nullptr;
    const std::uint8_t* colors = nullptr;
    std::size_t vertex_count = 0;
    const std::int32_t* faces = nullptr;
    std::size_t face_count = 0;
    const std::uint8_t* face_colors = nullptr;
    const double* uvs = nullptr;  // [vertex_count][2] texture coordinates, or null
};

// A vertex on its way through clipping: its point in the camera's frame and its varyings.
struct render_engine_clip_vertex {
    v3 view;
    fragment_attributes attributes;
};

class render_engine {
public:
    // The most vertices a triangle has after clipping by the six planes of the view volume.
    static constexpr std::size_t max_outline = 9;

    render_engine(const camera& cam, const render_options& options);

    // Question 7: the lab's perspective projection u = (x/z, y/z), z kept (for z > 0).
    static v3 project(const v3& x);

    // Draws each face under the next primitive id of the image. Unlit when `sha` is null (vertex colours
    // as given); otherwise each vertex is shaded once (question 8). Throws std::invalid_argument naming the
    // face for an index out of range and the vertex for a non-finite coordinate.
    void render_triangles(image_drawable_zbuffer& im, const triangle_arrays& arrays, const shading_parameters* sha,
                          const light_parameters& light);
    // Segments in world coordinates: positions [n][2][3], colours [n][2][3]; clipped, then Bresenham.
    void render_lines(image_drawable_zbuffer& im, const double* positions, const std::uint8_t* colors, std::size_t n);
    // The float32 clip coordinates this engine's half-space path hands the rasterizer, for world positions
    // [n][3] and a W x H image: out [n][4]. The GL reference draws these very values (gl_Position).
    void clip_coordinates(const double* positions, std::size_t n, int width, int height, float* out) const;
    // Question 9: the lab's render_mesh, through render_triangles.
    void render_mesh(const mesh& m, const shading_parameters& sha, const light_parameters& light,
                     image_drawable_zbuffer* im);

    // For each primitive drawn so far, in id order, the outline of its visible (clipped) part in the lab's
    // pixel coordinates (integers at pixel centres): max_outline (x, y) points, the polygon padded by repeating its
    // first point; all NaN when nothing of it was drawn (culled, or outside the view volume).
    const std::vector<double>& outlines() const { return outlines_; }

private:
    using clip_vertex = render_engine_clip_vertex;
    void clip(std::vector<clip_vertex>& polygon, bool perspective_fill) const;
    void render_halfspace(image_drawable_zbuffer& im, const std::vector<clip_vertex>& triangle, std::int32_t id);
    // A vertex nearer the eye plane than this (in view z) has no usable screen-space image: it projects more than
    // a thousand times further than a vertex on the near plane, up to infinity. Its triangle is interpolated
    // perspective-correctly, as one with a vertex behind the camera (the GL reference applies the same margin).
    double eye_margin() const { return 1e-3 * camera_.near; }
    struct screen_point {
        double x, y;  // the lab's pixel frame: integers are pixel centres
    };
    // Where a point of the camera's frame is rasterized: the lab's integer pixel, or (half-space) its exact
    // projection.
    screen_point raster_position(const v3& view) const;
    void add_outline(const std::vector<screen_point>& points);
    p2d to_pixel(const v3& window) const;

    camera camera_;
    render_options options_;
    std::vector<clip_plane> planes_;
    int width_ = 0, height_ = 0;
    std::vector<double> outlines_;
    std::vector<screen_point> outline_;  // scratch, one primitive's
    bool window_depth_ = false;          // the image tests GL's window z rather than the lab's view z
};

}  // namespace cpu_renderer
