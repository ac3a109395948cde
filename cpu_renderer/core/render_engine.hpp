// render_engine: the lab's facade over the projective pipeline for 3D triangles, lines and meshes (lab 2.2.8,
// part III): per vertex, shading (fragment) and projection (vertex); per triangle, primitive assembly, culling,
// clipping (clip) and the fill through the z-buffer (image_drawable's rasterizers).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "clip.hpp"
#include "fragment.hpp"
#include "image_drawable.hpp"
#include "mesh.hpp"
#include "render_state.hpp"
#include "vertex.hpp"

namespace cpu_renderer {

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

// The lighting of one draw call: the lab's parameters (null: unlit) and its light.
struct lighting {
    const shading_parameters* sha = nullptr;
    light_parameters light{};
};

class render_engine {
public:
    // The most vertices a triangle has after clipping by the six planes of the view volume.
    static constexpr std::size_t max_outline = 9;

    // The engine draws with the state's raster, subpixel_bits, fill, cull_back_faces and shading; the image's own
    // state says how depth is tested, in which scalar type, with which program and texture arithmetic.
    explicit render_engine(const camera& cam, const render_state& state = {});
    const render_state& state() const { return state_; }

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
    // Whether outlines are recorded (the default): a caller that only wants the picture turns it off and the
    // engine skips that work and memory.
    void set_record_outlines(bool record) { record_outlines_ = record; }
    bool record_outlines() const { return record_outlines_; }
    // How many threads rasterize (issue 13, point 4): 1 by default, 0 for every core; the picture is the same for
    // any number. Throws std::invalid_argument for a negative count. One thread draws directly; more record the
    // triangles and fill them in bands, which pays only where filling outweighs setting up (large triangles): on
    // the armadillo's 52k small ones the record costs more than a second core gains.
    void set_threads(int threads);
    int threads() const { return threads_; }

private:
    void begin(const image_drawable_zbuffer& im);
    void vertex_stage(const triangle_arrays& arrays, const lighting& lit, bool per_fragment);
    const std::int32_t* checked_face(const triangle_arrays& arrays, std::size_t f) const;
    void draw_halfspace_faces(image_drawable_zbuffer& im, const triangle_arrays& arrays, const lighting& lit,
                              bool per_fragment);
    void draw_lab_faces(image_drawable_zbuffer& im, const triangle_arrays& arrays);
    void draw_lab_faces_deferred(image_drawable_zbuffer& im, const triangle_arrays& arrays);
    bool draw_lab_faces_in_bands(image_drawable_zbuffer& im, const triangle_arrays& arrays);
    void draw_gl_faces(image_drawable_zbuffer& im, const triangle_arrays& arrays, std::vector<float>* window);
    bool draw_gl_faces_in_bands(image_drawable_zbuffer& im, const triangle_arrays& arrays);
    int thread_count() const;
    // Throws std::invalid_argument, naming vertex i, unless its position and texture coordinates are finite.
    void check_vertex(const triangle_arrays& arrays, std::size_t i) const;
    // Vertex i's position in the camera's frame, checked finite.
    v3 view_position(const triangle_arrays& arrays, std::size_t i) const;
    // The depth varying of a vertex at `view`: GL's window z, or the lab's view z.
    double vertex_depth(const v3& view) const;
    // Vertex i's normal in the camera's frame, as given (not normalised).
    v3 view_normal(const triangle_arrays& arrays, std::size_t i) const;
    // Vertex i in the camera's frame with its varyings.
    view_vertex shade_vertex(const triangle_arrays& arrays, std::size_t i, const lighting& lit,
                             bool per_fragment) const;
    // What shade_vertex computes of a vertex's position, colour and depth, by the same operations, without its record
    // of every varying: all a draw whose fragments read colour and depth alone needs (a quarter of the vertex stage's
    // instructions went to building and copying the record).
    struct shaded_vertex {
        v3 view;
        double color[3];
        double depth;
    };
    shaded_vertex shade_color_and_depth(const triangle_arrays& arrays, std::size_t i, const lighting& lit) const;
    // shade_vertex of vertices first..last - 1, each handed to store(i, record).
    template <typename Store>
    void shade_vertices(const triangle_arrays& arrays, std::size_t first, std::size_t last, const lighting& lit,
                        bool per_fragment, Store&& store) const;
    // The same, and the clip position, of vertices first..last - 1, each handed to store(i, pos, colour and depth).
    template <typename Store>
    void shade_colors_and_depths(const triangle_arrays& arrays, std::size_t first, std::size_t last,
                                 const lighting& lit, Store&& store) const;
    void gl_vertex_stage(const image_drawable_zbuffer& im, const triangle_arrays& arrays, const lighting& lit,
                         bool per_fragment, bool extra);
    void assemble_face(const triangle_arrays& arrays, const std::vector<view_vertex>& vertices, std::size_t f,
                       const lighting& lit, bool per_fragment, std::vector<view_vertex>& polygon) const;
    bool back_facing(const v3& p0, const v3& p1, const v3& p2) const;
    void draw_lab(image_drawable_zbuffer& im, std::vector<view_vertex>& polygon, std::int32_t id);
    void draw_halfspace(image_drawable_zbuffer& im, const std::vector<view_vertex>& triangle, std::int32_t id);
    void draw_line(image_drawable_zbuffer& im, const view_vertex ends[2], std::int32_t id);
    view_vertex line_point(const view_vertex ends[2], double t, bool in_front) const;
    void add_outline(const std::vector<screen_point>& points) { add_outline(points.data(), points.size()); }
    void add_outline(const screen_point* points, std::size_t count);

    camera camera_;
    render_state state_;
    view_clipper clipper_;               // the camera at the current image's size
    std::array<double, 16> projection_;  // camera_.gl_projection at that size
    bool record_outlines_ = false;       // the comparison asks for them; a picture alone does not need them
    int threads_ = 1;
    std::vector<double> outlines_;
    // Scratch reused from draw to draw: one primitive's outline and polygon, and the vertex stage's output (each
    // vertex transformed and shaded once; in clip space for the half-space path, with its lab pixel for the
    // lab's path).
    std::vector<screen_point> outline_;
    std::vector<float> window_;
    std::vector<view_vertex> polygon_;
    std::vector<view_vertex> vertices_;
    std::vector<gl_vertex> gl_vertices_;
    std::vector<clip_space_vertex> clip_vertices_;
    // A vertex's clip position with its colour and depth: what a face of a draw reading no other varying needs to be
    // clipped.
    struct clip_position {
        float pos[4];
        float attr[4];
    };
    std::vector<clip_position> clip_positions_;
    bool vertices_to_clip_ = false;           // gl_vertex_stage's: a vertex of the draw is not drawn_unclipped()
    std::vector<unsigned char> vertex_flag_;  // half-space: behind the eye margin; lab: inside the view volume
    std::vector<screen_point> pixels_;
    std::vector<image_drawable::lab_face> face_kind_;  // the lab's banded path: each face's fill, or culled
};

}  // namespace cpu_renderer
