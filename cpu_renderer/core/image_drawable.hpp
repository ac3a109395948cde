// image_drawable: an image the lab's 2D primitives are drawn into (lab 2.2.6, parts I and II), with the
// primitive-id buffer the cross-check needs to classify differences; image_drawable_zbuffer adds the lab's
// depth buffer (lab 2.2.7, question 6).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "clip.hpp"
#include "fragment.hpp"
#include "fragment_program.hpp"
#include "image.hpp"
#include "raster_halfspace.hpp"
#include "raster_lab.hpp"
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

// What a vertex carries into the fragment stage: its colour (channels in 0..255, not yet rounded), its depth
// (the lab's view z; ignored without a z-buffer) and its clip w (the view z in perspective, 1 otherwise), which
// only perspective-correct interpolation uses.
struct fragment_attributes {
    double r = 0.0, g = 0.0, b = 0.0;
    double z = 0.0;
    double w = 1.0;
    // Per-fragment shading only: the normal and the position in the camera's frame (r, g, b then hold the
    // material colour).
    double n[3] = {0.0, 0.0, 0.0};
    double p[3] = {0.0, 0.0, 0.0};
    // Texture coordinates, and 1 - <n, to camera> (the cartoon's silhouette; 0 where there are no normals).
    double uv[2] = {0.0, 0.0};
    double rim = 0.0;

    static fragment_attributes from(const color& c, double z = 0.0) {
        return {double(c.r), double(c.g), double(c.b), z, 1.0};
    }
};

// out += weight * a for the varyings beyond colour and depth: the normal and position (per-fragment shading),
// the texture coordinates and the rim term.
inline void add_shading_varyings(fragment_attributes& out, const fragment_attributes& a, double weight) {
    for (int i = 0; i < 3; ++i) {
        out.n[i] += weight * a.n[i];
        out.p[i] += weight * a.p[i];
    }
    out.uv[0] += weight * a.uv[0];
    out.uv[1] += weight * a.uv[1];
    out.rim += weight * a.rim;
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

    // The rasterizers behind every call, for a primitive with attributes and a given id (a clipped 3D
    // triangle draws several pieces under its one id). The depth test applies when the image has a z-buffer.
    // `perspective`: alpha corrected by the ends' clip w (GL's smooth varyings along a line).
    void raster_line(const p2d& u0, const p2d& u1, const fragment_attributes& a0, const fragment_attributes& a1,
                     std::int32_t id, bool perspective = false);
    void raster_triangle(const p2d u[3], const fragment_attributes a[3], triangle_fill fill, std::int32_t id);
    // The half-space rasterizer on window coordinates (ours: x right, y down, pixel (i, j) covering
    // [i, i+1) x [j, j+1)), float32 as GL receives them. The lab's incremental interpolation takes, in each
    // column, the values where the column's centre line crosses the triangle's edges (colours rounded there as
    // the lab stores them), then interpolates along the column.
    void raster_triangle_window(const float x[3], const float y[3], const fragment_attributes a[3], triangle_fill fill,
                                std::int32_t id, int subpixel_bits);
    // GL's path from clip space: Mesa's clipper (x, y at the viewport, z at +-w), the viewport transform, then
    // the half-space rasterizer. attr[] of the vertices are (r, g, b in 0..255, view z).
    // `cull_back_faces` drops triangles that wind clockwise in GL's window frame (GL_CULL_FACE, GL_CCW front);
    // `clipped`, when given, receives the clipped polygon's window positions (GL frame).
    void raster_triangle_clip(const clip_space_vertex v[3], triangle_fill fill, std::int32_t id, int subpixel_bits,
                              bool cull_back_faces = false, std::vector<float>* clipped = nullptr);

    // The rasterizer of the 2D calls (line and triangle); the 3D engine chooses per its own options.
    void set_raster(raster_mode mode, int subpixel_bits);
    raster_mode raster() const { return raster_; }
    int subpixel_bits() const { return subpixel_bits_; }

    // Each primitive drawn takes the next id (0, 1, 2, ...): the buffer holds the id of the primitive that
    // last wrote each pixel, -1 where none did.
    std::int32_t* primitive_ids() { return primitive_id_.data(); }
    const std::int32_t* primitive_ids() const { return primitive_id_.data(); }
    std::int32_t next_primitive_id() const { return next_id_; }
    std::int32_t take_primitive_id() { return next_id_++; }

    bool has_depth() const { return !depth_.empty(); }

    // How depth is tested: `window_z` keeps the window z of GL (interpolated affinely whatever the colours do,
    // tested 0 <= z < zbuffer); `unorm24` compares 24-bit quantized keys (for view z the key quantizes
    // z / (z + far), as the GL reference writes it). The buffer keeps the unquantized value for reports.
    void set_depth_model(depth_mode mode, depth_format format, double far);
    // The `shading` knob: with parameters set, every fragment is shaded from its interpolated normal and
    // position (Phong's interpolation with the lab's model); null returns to colours shaded per vertex.
    void set_fragment_shading(const shading_parameters* sha, const light_parameters& light, bool orthographic) {
        fragment_shading_ = sha != nullptr;
        if (sha != nullptr) sha_ = *sha;
        light_ = light;
        orthographic_ = orthographic;
    }
    // The programmable interpolation (lab part 6) every later primitive is drawn with; checked.
    void set_program(const program_settings& settings);
    const program_settings& program() const { return program_.settings; }
    // The texture every later fragment is modulated by (GL_MODULATE: texel x interpolated colour / 255), sampled
    // at the interpolated (u, v); null for none.
    void set_texture(std::shared_ptr<const texture> tex, texture_arithmetic arithmetic) {
        texture_ = std::move(tex);
        texture_arithmetic_ = arithmetic;
        if (texture_ != nullptr)
            texcoords_.assign(2 * static_cast<std::size_t>(width()) * height(),
                              std::numeric_limits<double>::quiet_NaN());
        else
            texcoords_.clear();
    }
    // With a texture: the (u, v) each pixel's fragment sampled, [H][W][2], NaN where none (the comparison uses
    // them to tell texel boundaries); null without a texture.
    const double* texcoords() const { return texcoords_.empty() ? nullptr : texcoords_.data(); }
    // The `scalar` knob: triangle set-up and interpolation in float (true) or double (the default).
    void set_single_precision(bool single) { single_precision_ = single; }
    bool single_precision() const { return single_precision_; }
    depth_mode depth_model() const { return depth_mode_; }
    bool affine_depth() const { return depth_mode_ == depth_mode::window_z; }

protected:
    // The lab's z-buffer (5.1): +inf everywhere to start with.
    void enable_depth() { depth_.assign(static_cast<std::size_t>(width()) * height(), inf); }
    std::vector<float> depth_;

private:
    static constexpr float inf = std::numeric_limits<float>::infinity();
    pixel_window window() const { return {0, 0, width() - 1, height() - 1}; }
    // Writes the fragment when it passes the lab's depth test 0 < z < zbuffer(u) (or always, without a
    // z-buffer). The depth is stored as float, as in the lab; equal depths keep the first fragment, like GL_LESS.
    void write(int x, int y, const color& c, std::int32_t id, double z, const double* uv = nullptr) {
        const std::size_t i = static_cast<std::size_t>(y) * width() + x;
        if (!depth_.empty()) {
            const float zf = static_cast<float>(z);
            const bool in_range = depth_mode_ == depth_mode::view_z ? z > 0.0 : z >= 0.0;
            if (!in_range) return;
            if (key_.empty()) {
                if (!(zf < depth_[i])) return;
            } else {
                const std::uint32_t key = depth_key(z);
                if (!(key < key_[i])) return;
                key_[i] = key;
            }
            depth_[i] = zf;
        }
        put(x, y, c);
        primitive_id_[i] = id;
        if (uv != nullptr && !texcoords_.empty()) {
            texcoords_[2 * i] = uv[0];
            texcoords_[2 * i + 1] = uv[1];
        }
    }
    std::uint32_t depth_key(double z) const {
        double d = depth_mode_ == depth_mode::view_z ? z / (z + depth_far_) : z;
        d = d < 0.0 ? 0.0 : (d > 1.0 ? 1.0 : d);
        return static_cast<std::uint32_t>(d * 16777215.0 + 0.5);
    }

    depth_mode depth_mode_ = depth_mode::view_z;
    bool single_precision_ = false;
    bool fragment_shading_ = false;
    shading_parameters sha_{};
    light_parameters light_{};
    bool orthographic_ = false;

protected:
    // The colour written for a fragment: its interpolated colour, or (per-fragment shading) the lab's model
    // evaluated at its interpolated normal and position; then modulated by the texture.
    color fragment_color(const fragment_attributes& f) const;

    // The rasterizers with the programmable interpolation P compiled in (the public entry points choose P once
    // per primitive).
    template <typename P>
    void raster_line_with(const P& program, const p2d& u0, const p2d& u1, const fragment_attributes& a0,
                          const fragment_attributes& a1, std::int32_t id, bool perspective);
    template <typename P>
    void raster_triangle_with(const P& program, const p2d u[3], const fragment_attributes a[3], triangle_fill fill,
                              std::int32_t id);
    template <typename P>
    void raster_triangle_window_with(const P& program, const float x[3], const float y[3],
                                     const fragment_attributes a[3], triangle_fill fill, std::int32_t id,
                                     int subpixel_bits);
    template <typename P>
    void raster_triangle_clip_with(const P& program, const clip_space_vertex v[3], triangle_fill fill, std::int32_t id,
                                   int subpixel_bits, bool cull_back_faces, std::vector<float>* clipped);
    // The fill a program draws with: its successive interpolations need the incremental fill.
    triangle_fill program_fill(triangle_fill fill, bool successive_only) const {
        const bool successive = successive_only || program_.settings.kind == interpolator_kind::step;
        return successive && fill != triangle_fill::flat ? triangle_fill::incremental : fill;
    }

private:
    fragment_program program_;
    std::shared_ptr<const texture> texture_;
    std::vector<double> texcoords_;
    texture_arithmetic texture_arithmetic_ = texture_arithmetic::exact;
    double depth_far_ = 1.0;
    std::vector<std::uint32_t> key_;  // the 24-bit keys, when the format is unorm24 (+inf: 2^24)

    std::vector<std::int32_t> primitive_id_;
    std::int32_t next_id_ = 0;
    raster_mode raster_ = raster_mode::lab;
    int subpixel_bits_ = 8;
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
