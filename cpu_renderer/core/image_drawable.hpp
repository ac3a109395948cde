// image_drawable: the lab's facade (lab 2.2.6, parts I and II) over the pipeline's rooms: an image its 2D
// primitives are drawn into, through a rasterizer (raster_lab, raster_halfspace), the interpolation of the
// varyings (interpolate), the fragment stage (fragment) and the output merger (output_merge), with the
// primitive-id buffer the cross-check needs to classify differences. image_drawable_zbuffer adds the lab's depth
// buffer (lab 2.2.7, question 6). The knobs are one render_state.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "clip.hpp"
#include "fragment.hpp"
#include "fragment_program.hpp"
#include "image.hpp"
#include "interpolate.hpp"
#include "output_merge.hpp"
#include "raster_halfspace.hpp"
#include "raster_lab.hpp"
#include "render_state.hpp"
#include "span_fill.hpp"
#include "texture.hpp"
#include "varyings.hpp"

namespace cpu_renderer {

// The choices of one triangle drawn by the half-space rasterizer: its fill (the state's, or perspective for a
// triangle crossing the eye plane), its fixed point and whether back faces are culled.
struct triangle_setup {
    triangle_fill fill = triangle_fill::barycentric;
    int subpixel_bits = 8;
    bool cull_back_faces = false;
    bool strict_ties = false;  // render_state::strict_ties
};

// A vertex through GL's clip test, viewport transform and snapping once per draw (the engine's indexed faces
// share it): what raster_face needs of its position to set a face up, kept small (a face reads three records in
// any order) apart from its clip-space vertex, read only for a face that covers a pixel centre.
// One cache line holds all a face of a Gouraud draw reads of its vertex (colour, depth and w beside the position):
// the clip-space record is read only by a face that is clipped or needs the other varyings.
struct alignas(64) gl_vertex {
    std::int64_t fx = 0, fy = 0;  // snapped window x, y
    float window[3] = {};         // the viewport transform of an original vertex
    unsigned mask = 0;            // clip_mask of its clip position
    float lab[4] = {};            // red, green, blue and the depth varying (GL's window z where the image tests it)
    float w = 1.0f;               // clip w
    bool snappable = false;       // halfspace_triangle::snappable(window x, y)
    // Whether the vertex lies inside the view volume with window coordinates the half-space set-up takes: a face of
    // three such vertices is rasterized as it is, any other one clipped first.
    bool drawn_unclipped() const { return mask == 0 && snappable; }
};

// Which indices name a vertex of an array of `vertex_count`: compared unsigned against at most 2^31, so that a
// negative index (then at least 2^31) fails the same one test.
class vertex_indices {
public:
    explicit vertex_indices(std::size_t vertex_count)
        : bound_(static_cast<std::uint32_t>(std::min<std::size_t>(vertex_count, std::size_t{1} << 31))) {}
    bool names(std::int32_t i) const { return static_cast<std::uint32_t>(i) < bound_; }
    // All three of a face's, without a branch between them.
    bool name_all(const std::int32_t face[3]) const { return names(face[0]) & names(face[1]) & names(face[2]); }

private:
    std::uint32_t bound_;
};

// Whether face v needs clipping before it is rasterized (a vertex not drawn_unclipped).
inline bool needs_clipping(const gl_vertex* const v[3]) {
    return !(v[0]->drawn_unclipped() && v[1]->drawn_unclipped() && v[2]->drawn_unclipped());
}

class image_drawable : public image {
public:
    image_drawable(int width, int height);
    explicit image_drawable(int side) : image_drawable(side, side) {}

    // Question 1: a segment of one colour; question 2: its colour interpolated linearly by alpha.
    void line(const p2d& u0, const p2d& u1, const color& c);
    void line(const p2d& u0, const p2d& u1, const color& c0, const color& c1);

    // Question 3: a triangle filled by columns between its Bresenham edges.
    void triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c);
    // Question 4: per-vertex colours interpolated inside it. A zero-area triangle has no barycentric
    // coordinates (its determinant is 0), so it falls back to the incremental method.
    void triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1, const color& c2,
                  triangle_fill fill = triangle_fill::barycentric);

    // Lab part 6: the interpolation as a template parameter, one of fragment_program.hpp's variants (the set is
    // instantiated in image_drawable.cpp), e.g. im.line<step_interpolation>(u0, u1, c0, c1). Triangles take the
    // lab's incremental fill (its successive interpolations), or barycentric where the variant allows.
    template <typename INTERP_COLOR>
    void line(const p2d& u0, const p2d& u1, const color& c0, const color& c1, const INTERP_COLOR& interpolation);
    template <typename INTERP_COLOR>
    void triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1, const color& c2,
                  const INTERP_COLOR& interpolation, triangle_fill fill = triangle_fill::incremental);

    // Batches for the renderer: xy holds n segments as (x0, y0, x1, y1), rgb n colour pairs.
    void lines(const std::int32_t* xy, const std::uint8_t* rgb, std::size_t n);
    // xy holds n triangles as (x0, y0, x1, y1, x2, y2), rgb n colour triples.
    void triangles(const std::int32_t* xy, const std::uint8_t* rgb, std::size_t n, triangle_fill fill);

    // The rasterizers behind every call, for a primitive with varyings and a given id (a clipped 3D triangle
    // draws several pieces under its one id). The depth test applies when the image has a z-buffer.
    // `perspective`: alpha corrected by the ends' clip w (GL's smooth varyings along a line).
    void raster_line(const p2d& u0, const p2d& u1, const fragment_attributes& a0, const fragment_attributes& a1,
                     std::int32_t id, bool perspective = false);
    // The state's rasterizer: the lab's scanline, or (half-space) GL's path through raster_triangle_clip.
    void raster_triangle(const p2d u[3], const fragment_attributes a[3], triangle_fill fill, std::int32_t id);
    // The same with the vertices' varyings where they are (the engine's vertex stage output): no copy.
    void raster_triangle(const p2d u[3], const fragment_attributes* const a[3], triangle_fill fill, std::int32_t id);
    // The half-space rasterizer on window coordinates (ours: x right, y down, pixel (i, j) covering
    // [i, i+1) x [j, j+1)), float32 as GL receives them, unclipped.
    void raster_triangle_window(const float x[3], const float y[3], const fragment_attributes a[3],
                                const triangle_setup& setup, std::int32_t id);
    // GL's path from clip space: Mesa's clipper (x, y at the viewport, z at +-w), the viewport transform, then
    // the half-space rasterizer; the culling is llvmpipe's, by the snapped winding in GL's window frame
    // (GL_CULL_FACE, GL_CCW front). `clipped`, when given, receives the clipped polygon's window positions
    // (GL frame).
    void raster_triangle_clip(const clip_space_vertex v[3], const triangle_setup& setup, std::int32_t id,
                              std::vector<float>* clipped = nullptr);
    // A vertex of the draw (not one the clipper made) from its clip position and its colour and depth (varying::red
    // to varying::depth), with what it needs of the image found once per draw (the vertex stage's loop prepares
    // every vertex inline): the viewport, whether llvmpipe fuses it on this host, whether the depth tested is GL's
    // window z.
    class gl_vertex_preparer {
    public:
        gl_vertex_preparer(const image_drawable& im, int subpixel_bits)
            : viewport_(viewport_transform::for_size(im.width(), im.height())),
              fused_(host_has_fma()),
              window_depth_(im.affine_depth()),
              bits_(subpixel_bits) {}
        void operator()(const float pos[4], const float color_and_depth[4], gl_vertex& out) const {
            out.mask = clip_mask(pos);
            viewport_.apply(pos, out.window, fused_);
            for (int i = varying::red; i <= varying::depth; ++i) out.lab[i] = color_and_depth[i];
            if (window_depth_) out.lab[varying::depth] = out.window[2];
            out.w = pos[3];
            out.snappable = halfspace_triangle::snappable(out.window[0], out.window[1]);
            if (out.snappable) {
                out.fx = halfspace_triangle::snap(out.window[0], bits_);
                out.fy = halfspace_triangle::snap(out.window[1], bits_);
            }
        }

    private:
        viewport_transform viewport_;
        bool fused_;
        bool window_depth_;
        int bits_;
    };
    gl_vertex_preparer vertex_preparer(int subpixel_bits) const { return {*this, subpixel_bits}; }
    // The same for vertices so prepared, at this image's size and subpixel bits: a face inside the view volume is
    // snapped from its vertices' fixed point, culled, then filled; the others go through raster_triangle_clip.
    // Identical results.
    void raster_face(const gl_vertex* const v[3], const clip_space_vertex* const c[3], const triangle_setup& setup,
                     std::int32_t id, std::vector<float>* clipped = nullptr);
    // Threads without a record (issue 13, point 4): faces of vertices all inside the view volume (no clipping) and
    // varyings colour and depth only (reads_extra_varyings() false), drawn under ids next_primitive_id() + f.
    // Each of `threads` threads walks every face in draw order and sets up and fills those that reach its bands of
    // rows, so the picture is the same for any number of threads; the vertex records are shared and read only.
    // behind_eye[i]: vertex i is behind the eye margin (the face is then interpolated perspective-correctly).
    // Returns face_count, or the first face with an index outside 0..vertex_count - 1: the faces before it are
    // drawn (and it has taken its id), as one face at a time; the caller names it.
    std::size_t raster_faces_in_bands(const gl_vertex* vertices, std::size_t vertex_count, const std::int32_t* faces,
                                      std::size_t face_count, const unsigned char* behind_eye,
                                      const triangle_setup& setup, int threads);
    // The same for the lab's scanline (issue 13, point 4): faces of vertices all inside the view volume, at their
    // lab pixels (pixels[i], integers at pixel centres) with their varyings (vertices[i].attributes), drawn under
    // ids next_primitive_id() + f with `fill`, perspective-correctly, or not at all as kind[f] says. Each thread
    // walks every face in draw order and fills those that reach its bands of columns.
    enum class lab_face : unsigned char { as_state, perspective, culled };
    void raster_lab_faces_in_bands(const screen_point* pixels, const view_vertex* vertices, const std::int32_t* faces,
                                   std::size_t face_count, const lab_face* kind, triangle_fill fill, int threads);
    // Fetches into the cache the pixel at GL window position (x, y_gl) of the buffers a fragment there tests and
    // writes (depth, primitive id, colour): a face's first vertex, some faces before it is drawn (the faces of a
    // dense mesh land anywhere on the image). Nothing for a position off the image.
    // Inlined by force, as render_engine's prefetch_face: GCC drops a call to a function of prefetches alone.
    [[gnu::always_inline]] void prefetch_pixel(float x, float y_gl) const {
        if (!(x >= 0.0f && y_gl >= 0.0f && x < static_cast<float>(width()) && y_gl < static_cast<float>(height())))
            return;
        const std::size_t i =
            static_cast<std::size_t>(height() - 1 - static_cast<int>(y_gl)) * width() + static_cast<std::size_t>(x);
        if (!depth_.empty()) __builtin_prefetch(depth_.data() + i, 1);
        __builtin_prefetch(primitive_id_.data() + i, 1);
        __builtin_prefetch(data() + 3 * i, 1);
    }
    // Whether a fragment reads varyings beyond colour and depth (per-fragment lighting, a texture, a program that
    // reads the facing term): raster_face then reads the clip-space vertices, else its gl_vertex records only.
    bool reads_extra_varyings() const;

    // Threads (issue 13, point 4): between begin_deferred and end_deferred the half-space rasterizer records each
    // triangle it would fill; end_deferred fills them in bands of rows, each band on one of `threads` threads, every
    // band's triangles in draw order, so the image is the same for any number of threads. One thread draws at once.
    void begin_deferred(int threads, std::size_t expected_triangles = 0);
    void end_deferred();

    // Every knob at once; throws std::invalid_argument naming a knob out of range (render_state::validate).
    // The 24-bit depth keys start afresh when the depth format changes.
    void set_state(const render_state& state);
    const render_state& state() const { return state_; }

    // The single-knob setters, each writing into the state.
    // The rasterizer of the 2D calls (line and triangle); the 3D engine chooses per its own state.
    void set_raster(raster_mode mode, int subpixel_bits);
    raster_mode raster() const { return state_.raster; }
    int subpixel_bits() const { return state_.subpixel_bits; }
    // How depth is tested (see depth_buffer::set_model); the 24-bit keys start afresh.
    void set_depth_model(depth_mode mode, depth_format format, double far);
    depth_mode depth_model() const { return state_.depth; }
    bool affine_depth() const { return state_.depth == depth_mode::window_z; }
    // The programmable interpolation (lab part 6) every later primitive is drawn with; checked.
    void set_program(const program_settings& settings);
    const program_settings& program() const { return state_.program; }
    // The texture every later fragment is modulated by (GL_MODULATE: texel x interpolated colour / 255), sampled
    // at the interpolated (u, v); null for none.
    void set_texture(std::shared_ptr<const texture> tex, texture_arithmetic arithmetic);
    // The `scalar` knob: triangle set-up and interpolation in float (true) or double (the default).
    void set_single_precision(bool single) { state_.single_precision = single; }
    bool single_precision() const { return state_.single_precision; }
    // The instructions the Gouraud fill runs on (default_simd_level(): SSE2 unless the environment says; scalar
    // is the one-fragment reference the SIMD levels equal bit for bit). Not a knob: no picture changes with it.
    // Checked: a level the CPU lacks is refused.
    void set_simd(simd_level level);
    simd_level simd() const { return simd_; }

    // The `shading` knob as the engine applies it: with parameters set, every fragment is shaded from its
    // interpolated normal and position (Phong's interpolation with the lab's model); null returns to colours
    // shaded per vertex.
    void set_fragment_shading(const shading_parameters* sha, const light_parameters& light, bool orthographic);

    // Each primitive drawn takes the next id (0, 1, 2, ...): the buffer holds the id of the primitive that
    // last wrote each pixel, -1 where none did.
    std::int32_t* primitive_ids() { return primitive_id_.data(); }
    const std::int32_t* primitive_ids() const { return primitive_id_.data(); }
    std::int32_t next_primitive_id() const { return next_id_; }
    std::int32_t take_primitive_id() { return next_id_++; }

    bool has_depth() const { return !depth_.empty(); }
    // With a texture: the (u, v) each pixel's fragment sampled, [H][W][2], NaN where none (the comparison uses
    // them to tell texel boundaries); null without a texture.
    const double* texcoords() const { return texcoords_.empty() ? nullptr : texcoords_.data(); }

protected:
    void enable_depth() { depth_.allocate(static_cast<std::size_t>(width()) * height()); }
    depth_buffer depth_;

private:
    pixel_window window() const { return {0, 0, width() - 1, height() - 1}; }
    // The output merger (GL spec 17.3): the depth test where there is a z-buffer, then colour, id and (u, v).
    void write(int x, int y, const color& c, std::int32_t id, double z, const double* uv = nullptr) {
        write_shaded(x, y, id, z, uv, [&] { return c; });
    }
    // The same with the depth test early (GL spec 14.9): the fragment's colour, shade(), computed only where the
    // test passes. The same pixels as write(x, y, shade(), ...): no fragment program discards a fragment or sets
    // its depth, and shading has no other effect (a third of the armadillo's fragments fail the test).
    template <typename Shade>
    void write_shaded(int x, int y, std::int32_t id, double z, const double* uv, Shade&& shade) {
        const std::size_t i = static_cast<std::size_t>(y) * width() + x;
        if (!depth_.empty() && !depth_.test_and_write(i, z)) return;
        put(x, y, shade());
        primitive_id_[i] = id;
        if (uv != nullptr && !texcoords_.empty()) {
            texcoords_[2 * i] = uv[0];
            texcoords_[2 * i + 1] = uv[1];
        }
    }
    // The fragment stage then the output merger for one fragment: its colour (or the triangle's flat colour)
    // through the program's per-fragment transform.
    template <typename P>
    void shade_and_write(const P& program, int x, int y, const fragment_attributes& f, std::int32_t id,
                         const color* flat = nullptr) {
        write_shaded(x, y, id, f[varying::depth], f.uv(), [&] {
            return program.fragment(flat != nullptr ? *flat : shader_.shade(f), 1.0 - f[varying::rim]);
        });
    }

    // The rasterizers with the programmable interpolation P compiled in (the public entry points choose P once
    // per primitive).
    template <typename P>
    void raster_line_with(const P& program, const p2d& u0, const p2d& u1, const fragment_attributes& a0,
                          const fragment_attributes& a1, std::int32_t id, bool perspective);
    template <typename P>
    void raster_triangle_with(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                              triangle_fill fill, std::int32_t id);
    template <typename P>
    void scanline_triangle(const P& program, const p2d u[3], const fragment_attributes* const a[3], triangle_fill fill,
                           std::int32_t id);
    // The scanline of columns col0..col1 only, into its own buffer.
    template <typename P>
    void scanline_triangle_columns(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                                   triangle_fill fill, std::int32_t id, int col0, int col1,
                                   std::vector<scanline_column>& buffer);
    template <typename P>
    void scanline_column_incremental(const P& program, int x, const scanline_data& low, const scanline_data& high,
                                     const fragment_attributes* const a[3], std::int32_t id, const color* flat);
    template <typename P>
    void halfspace_triangle_2d(const P& program, const p2d u[3], const fragment_attributes* const a[3],
                               triangle_fill fill, std::int32_t id);
    template <typename P>
    void raster_triangle_clip_with(const P& program, const clip_space_vertex v[3], triangle_setup setup,
                                   std::int32_t id, std::vector<float>* clipped);
    template <typename P>
    void fill_halfspace(const P& program, const halfspace_triangle& tri, const float x[3], const float y_gl[3],
                        const fragment_attributes* const a[3], const triangle_setup& setup, std::int32_t id,
                        const color* flat);
    // The fill of GL rows row0..row1 only, with its own scratch for the incremental fill's column ends.
    template <typename P>
    void fill_halfspace_rows(const P& program, const halfspace_triangle& tri, const float x[3], const float y_gl[3],
                             const fragment_attributes* const a[3], const triangle_setup& setup, std::int32_t id,
                             const color* flat, std::int64_t row0, std::int64_t row1,
                             std::vector<column_ends>& columns);
    // The barycentric and perspective fills specialised on what the draw needs (a `specialisation`: the scalar
    // type, perspective-correct weights and GL's affine window z beside them, per-fragment lighting, the
    // texture): only the varyings those read are interpolated, chosen once per triangle (with_specialisation),
    // never per pixel. Both rasterizers' loops end in barycentric_fragment.
    template <typename F>
    bool with_specialisation(bool perspective, F&& f) const;
    template <typename P, typename K>
    void fill_halfspace_specialised(const P& program, K kind, const halfspace_triangle& tri, const float x[3],
                                    const float y_gl[3], const fragment_attributes* const a[3], std::int32_t id,
                                    std::int64_t row0, std::int64_t row1);
    // fill_halfspace_specialised for a Gouraud face of raster_face or raster_faces_in_bands: the vertices' colour,
    // depth and w from their gl_vertex records (t: the face's vertices in Mesa's fan order).
    template <typename P, typename K>
    void fill_gouraud(const P& program, K kind, const halfspace_triangle& tri, const gl_vertex* const t[3],
                      std::int32_t id, std::int64_t row0, std::int64_t row1);
    template <typename Body>
    void with_face_fill(const triangle_setup& setup, Body&& body);
    // One face of raster_faces_in_bands, rows row0..row1 (GL's) only.
    void fill_face_rows(const halfspace_triangle& tri, const gl_vertex* const t[3], const triangle_setup& setup,
                        std::int32_t id, std::int64_t row0, std::int64_t row1, std::vector<column_ends>& columns);
    template <typename P, typename K>
    void scanline_specialised(const P& program, K kind, int x_first, const lab_setup<typename K::scalar>& setup,
                              const fragment_attributes* const a[3], std::int32_t id,
                              const std::vector<scanline_column>& buffer);
    template <typename P, typename K>
    void barycentric_fragment(const P& program, K kind, typename K::scalar b[3], const typename K::scalar lab[3][4],
                              const typename K::scalar w[3], const fragment_attributes* const a[3], int x, int row,
                              std::int32_t id);
    // The fill a program draws with: its successive interpolations need the incremental fill.
    triangle_fill program_fill(triangle_fill fill, bool successive_only) const {
        const bool successive = successive_only || state_.program.kind == interpolator_kind::step;
        return successive && fill != triangle_fill::flat ? triangle_fill::incremental : fill;
    }

    render_state state_;
    simd_level simd_ = default_simd_level();
    fragment_program program_;  // state_.program, with its pointer wrappers made once
    fragment_shader shader_;
    std::vector<double> texcoords_;
    std::vector<std::int32_t> primitive_id_;
    std::int32_t next_id_ = 0;
    // Scratch reused from primitive to primitive (no allocation per triangle once they have grown): the lab's
    // scanline buffer, the incremental fill's column ends, a clipped polygon's vertices and window positions.
    std::vector<scanline_column> scanline_;
    std::vector<column_ends> columns_;
    std::vector<clip_space_vertex> clipped_polygon_;
    std::vector<float> window_x_, window_y_, window_z_;
    std::vector<fragment_attributes> window_attributes_;
    // The triangles recorded between begin_deferred and end_deferred.
    // The half-space path's varyings all come from float32 values (GL's vertex outputs, clipped in float32, and
    // window coordinates), so a record keeps them as floats: exact, and half the memory.
    struct deferred_triangle {
        halfspace_triangle tri;
        float x[3], y_gl[3];
        float a[3][varying::count + 1];  // the varyings, then w
        triangle_setup setup;
        std::int32_t id;
        bool flat;
        color flat_color;
    };
    // The lab's scanline triangles recorded so (filled in bands of columns).
    struct deferred_scanline {
        p2d u[3];
        fragment_attributes a[3];
        triangle_fill fill;
        std::int32_t id;
    };
    bool deferring_ = false;
    int threads_ = 1;
    std::vector<deferred_triangle> deferred_;
    std::vector<deferred_scanline> deferred_scanlines_;
    // Fills what is recorded of either kind (a draw that switched rasterizer fills the earlier kind first).
    void fill_deferred_rows();
    void fill_deferred_columns();
    template <typename Work>
    void run_threads(std::int64_t bands, Work&& work);
};

// Lab 2.2.7: lines and triangles drawn through the z-buffer, so that what is nearer wins whatever the order.
class image_drawable_zbuffer : public image_drawable {
public:
    image_drawable_zbuffer(int width, int height) : image_drawable(width, height) { enable_depth(); }
    explicit image_drawable_zbuffer(int side) : image_drawable_zbuffer(side, side) {}

    using image_drawable::line;
    using image_drawable::triangle;
    // Question 6: depth interpolated like colour, a fragment kept when 0 < z < zbuffer(u).
    void line(const p2d& u0, const p2d& u1, const color& c0, const color& c1, double z0, double z1);
    void triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1, const color& c2,
                  double z0, double z1, double z2, triangle_fill fill = triangle_fill::barycentric);

    // The depth buffer, row 0 at the top: the lab's view z of the nearest fragment, +inf where none.
    float* depth() { return depth_.data(); }
    const float* depth() const { return depth_.data(); }
};

}  // namespace cpu_renderer
