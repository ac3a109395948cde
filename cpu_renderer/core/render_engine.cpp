#include "render_engine.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "choose.hpp"
#include "fork_join.hpp"
#include "prefetch.hpp"
#include "v3_lanes.hpp"

namespace cpu_renderer {

namespace {
v3 read_v3(const double* p) {
    return {p[0], p[1], p[2]};
}
bool finite(const v3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
// The vertex records of face f (prefetch.hpp); the image's pixels under a face, fetched from its (then cached) first
// vertex's position, this far ahead. Inlined by force, as prefetch_record.
constexpr std::size_t pixel_prefetch_distance = 8;
template <typename Vertex>
[[gnu::always_inline]] inline void prefetch_face(const triangle_arrays& arrays, std::size_t f, const Vertex* vertices) {
    if (f >= arrays.face_count) return;
    for (int k = 0; k < 3; ++k) {
        const std::size_t i = static_cast<std::size_t>(arrays.faces[3 * f + k]);
        if (i < arrays.vertex_count) prefetch_record(vertices, i);  // an index out of range is named when drawn
    }
}

// body(first, last) over [0, n) in contiguous runs, one per thread (the calling one takes the first), runs of at
// least min_run items; an exception is rethrown once all have finished, the first run's that threw: the one a serial
// loop would have thrown.
template <typename Body>
void parallel_runs(std::size_t n, int threads, Body&& body, std::size_t min_run = 4096) {
    const std::size_t runs =
        std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), n / min_run));
    if (runs == 1) {
        body(std::size_t{0}, n);
        return;
    }
    fork_join(runs, [&](std::size_t r) { body(n * r / runs, n * (r + 1) / runs); });
}

void set_color(fragment_attributes& a, double r, double g, double b) {
    a[varying::red] = r;
    a[varying::green] = g;
    a[varying::blue] = b;
}
}  // namespace

render_engine::render_engine(const camera& cam, const render_state& state) : camera_(cam), state_(state) {
    camera_.validate();
    state_.validate();
}

void render_engine::set_threads(int threads) {
    if (threads < 0)
        throw std::invalid_argument("threads must be 0 (every core) or positive, got " + std::to_string(threads));
    threads_ = threads;
}

v3 render_engine::project(const v3& x) {
    if (!(x.z > 0.0)) throw std::invalid_argument("project: z must be positive, got " + std::to_string(x.z));
    return {x.x / x.z, x.y / x.z, x.z};
}

void render_engine::begin(const image_drawable_zbuffer& im) {
    clipper_ = view_clipper(camera_, im.width(), im.height(), state_.raster, im.depth_model() == depth_mode::window_z);
    projection_ = camera_.gl_projection(im.width(), im.height());
}

void render_engine::add_outline(const screen_point* points, std::size_t count) {
    if (!record_outlines_) return;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < max_outline; ++k) {
        if (count == 0) {
            outlines_.push_back(nan);
            outlines_.push_back(nan);
        } else {
            const screen_point& p = points[k < count ? k : 0];
            outlines_.push_back(p.x);
            outlines_.push_back(p.y);
        }
    }
}

// Triangles.

void render_engine::render_triangles(image_drawable_zbuffer& im, const triangle_arrays& arrays,
                                     const shading_parameters* sha, const light_parameters& light) {
    begin(im);
    const lighting lit{sha, light};
    const bool per_fragment = state_.shading == shading_mode::per_fragment && sha != nullptr;
    im.set_fragment_shading(per_fragment ? sha : nullptr, light, camera_.projection == projection_kind::orthographic);
    if (record_outlines_) outlines_.reserve(outlines_.size() + 2 * max_outline * arrays.face_count);
    // Faces sharing their vertices' shaded values: each vertex's clip position (or lab pixel) once per draw.
    if (arrays.face_colors == nullptr && state_.raster == raster_mode::halfspace) {
        draw_halfspace_faces(im, arrays, lit, per_fragment);
        return;
    }
    vertex_stage(arrays, lit, per_fragment);
    if (arrays.face_colors == nullptr) {
        draw_lab_faces(im, arrays);
        return;
    }
    for (std::size_t f = 0; f < arrays.face_count; ++f) {
        const std::int32_t id = im.take_primitive_id();
        assemble_face(arrays, vertices_, f, lit, per_fragment, polygon_);
        if (state_.raster == raster_mode::halfspace)
            draw_halfspace(im, polygon_, id);
        else
            draw_lab(im, polygon_, id);
    }
}

const std::int32_t* render_engine::checked_face(const triangle_arrays& arrays, std::size_t f) const {
    const std::int32_t* face = arrays.faces + 3 * f;
    for (int k = 0; k < 3; ++k)
        if (face[k] < 0 || static_cast<std::size_t>(face[k]) >= arrays.vertex_count)
            throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " + std::to_string(face[k]) +
                                        " out of range 0.." + std::to_string(arrays.vertex_count - 1));
    return face;
}

// GL's path for faces of shared vertices: each vertex in clip space once (float32, as gl_Position), then per face
// what draw_halfspace does.
void render_engine::draw_halfspace_faces(image_drawable_zbuffer& im, const triangle_arrays& arrays, const lighting& lit,
                                         bool per_fragment) {
    const std::size_t n = arrays.vertex_count;
    gl_vertices_.resize(n);
    vertex_flag_.resize(n);
    const bool extra = im.reads_extra_varyings();
    if (extra)
        clip_vertices_.resize(n);
    else
        clip_positions_.resize(n);
    // The varyings beyond colour and depth only where a fragment reads them (a face to clip reads its vertices'
    // clip-space records, but only for what its fragments read).
    gl_vertex_stage(im, arrays, lit, per_fragment, extra);
    if (draw_gl_faces_in_bands(im, arrays)) return;
    std::vector<float>* window = record_outlines_ ? &window_ : nullptr;
    im.begin_deferred(thread_count(), arrays.face_count);
    try {
        draw_gl_faces(im, arrays, window);
    } catch (...) {
        im.end_deferred();  // the faces before the failing one are drawn, as without threads
        throw;
    }
    im.end_deferred();
}

// Every vertex shaded, in clip space and through the viewport (gl_vertices_, vertex_flag_), in contiguous runs on
// the engine's threads: each vertex's values are its own, so the records are the same for any number of threads. A
// non-finite vertex throws, naming the first, as a serial loop would. A face to clip reads its vertices' clip-space
// records: clip_vertices_ with every varying where a fragment reads varyings beyond colour and depth (`extra`), else
// clip_positions_, a third of their size (the records were a third of the stage's memory traffic).
void render_engine::gl_vertex_stage(const image_drawable_zbuffer& im, const triangle_arrays& arrays,
                                    const lighting& lit, bool per_fragment, bool extra) {
    const float margin = static_cast<float>(clipper_.eye_margin());
    std::atomic<bool> to_clip{false};
    const image_drawable::gl_vertex_preparer prepare = im.vertex_preparer(state_.subpixel_bits);
    // The choice of records made once per draw, not per vertex.
    const auto stage = [&](auto every_varying) {
        constexpr bool all = decltype(every_varying)::value;
        // Vertex i's records from its clip position and its varyings (`attr`), in float.
        const auto store = [&](std::size_t i, const float* pos, const float* attr) {
            prepare(pos, attr, gl_vertices_[i]);
            // Rare, so a relaxed store seldom made: a draw with a vertex to clip draws face by face.
            if (!gl_vertices_[i].drawn_unclipped()) to_clip.store(true, std::memory_order_relaxed);
            vertex_flag_[i] = !(pos[3] > margin);
            if constexpr (all) {
                clip_space_vertex& v = clip_vertices_[i];
                std::copy(pos, pos + 4, v.pos);
                std::copy(attr, attr + varying::count, v.attr);
                v.original = true;
            } else {
                clip_position& p = clip_positions_[i];
                std::copy(pos, pos + 4, p.pos);
                std::copy(attr, attr + 4, p.attr);
            }
        };
        parallel_runs(arrays.vertex_count, thread_count(), [&](std::size_t first, std::size_t last) {
            if constexpr (all) {
                shade_vertices(arrays, first, last, lit, per_fragment, [&](std::size_t i, const view_vertex& c) {
                    float attr[clip_space_vertex::attribute_count];
                    for (int k = 0; k < varying::count; ++k) attr[k] = static_cast<float>(c.attributes[k]);
                    store(i, camera::clip(c.view, projection_).data(), attr);
                });
            } else {
                shade_colors_and_depths(arrays, first, last, lit, store);
            }
        });
    };
    choose(extra, stage);
    vertices_to_clip_ = to_clip.load(std::memory_order_relaxed);
}

// Without a record: where no face needs clipping, outlines or varyings beyond colour and depth, each thread sets
// up and fills the faces that reach its bands (image_drawable::raster_faces_in_bands, its fill chosen once per
// draw), one thread too (5% fewer instructions than the serial path). False where it does not apply (a vertex to
// clip, found by the vertex stage). A face with an index out of range is found by the threads' walk, in parallel,
// not by a serial pass before it: the faces before it are drawn, then it is named, as face by face.
bool render_engine::draw_gl_faces_in_bands(image_drawable_zbuffer& im, const triangle_arrays& arrays) {
    const int threads = thread_count();
    if (record_outlines_ || im.reads_extra_varyings() || vertices_to_clip_) return false;
    const triangle_setup setup{state_.fill, state_.subpixel_bits, state_.cull_back_faces, state_.strict_ties};
    const std::size_t stop = im.raster_faces_in_bands(gl_vertices_.data(), arrays.vertex_count, arrays.faces,
                                                      arrays.face_count, vertex_flag_.data(), setup, threads);
    if (stop < arrays.face_count) checked_face(arrays, stop);  // throws, naming it
    return true;
}

int render_engine::thread_count() const {
    if (threads_ > 0) return threads_;
    const unsigned cores = std::thread::hardware_concurrency();
    return cores > 0 ? static_cast<int>(cores) : 1;
}

void render_engine::draw_gl_faces(image_drawable_zbuffer& im, const triangle_arrays& arrays,
                                  std::vector<float>* window) {
    const bool extra = im.reads_extra_varyings();
    for (std::size_t f = 0; f < arrays.face_count; ++f) {
        prefetch_face(arrays, f + face_prefetch_distance, gl_vertices_.data());
        if (extra) prefetch_face(arrays, f + face_prefetch_distance, clip_vertices_.data());
        // (Without extra varyings, a face reads its clip-space records only to be clipped: rarely, unprefetched.)
        if (f + pixel_prefetch_distance < arrays.face_count) {
            const std::size_t i = static_cast<std::size_t>(arrays.faces[3 * (f + pixel_prefetch_distance)]);
            if (i < arrays.vertex_count) im.prefetch_pixel(gl_vertices_[i].window[0], gl_vertices_[i].window[1]);
        }
        const std::int32_t id = im.take_primitive_id();
        const std::int32_t* face = checked_face(arrays, f);
        const std::size_t i0 = static_cast<std::size_t>(face[0]), i1 = static_cast<std::size_t>(face[1]),
                          i2 = static_cast<std::size_t>(face[2]);
        const gl_vertex* const v[3] = {&gl_vertices_[i0], &gl_vertices_[i1], &gl_vertices_[i2]};
        clip_space_vertex expanded[3];
        const clip_space_vertex* c[3] = {&expanded[0], &expanded[1], &expanded[2]};
        if (extra) {
            c[0] = &clip_vertices_[i0], c[1] = &clip_vertices_[i1], c[2] = &clip_vertices_[i2];
        } else if (needs_clipping(v)) {
            // Colour and depth are the varyings a face of such a draw reads.
            const std::size_t k[3] = {i0, i1, i2};
            for (int j = 0; j < 3; ++j) {
                const clip_position& p = clip_positions_[k[j]];
                expanded[j] = clip_space_vertex{};
                std::copy(p.pos, p.pos + 4, expanded[j].pos);
                std::copy(p.attr, p.attr + 4, expanded[j].attr);
            }
        }
        const bool behind_eye = vertex_flag_[i0] || vertex_flag_[i1] || vertex_flag_[i2];
        const triangle_setup setup{behind_eye ? triangle_fill::perspective : state_.fill, state_.subpixel_bits,
                                   state_.cull_back_faces, state_.strict_ties};
        im.raster_face(v, c, setup, id, window);
        if (!record_outlines_) continue;
        outline_.clear();
        for (std::size_t k = 0; k + 1 < window_.size(); k += 2)
            outline_.push_back({window_[k] - 0.5, (clipper_.height - double(window_[k + 1])) - 0.5});
        add_outline(outline_);
    }
}

// The lab's path for faces of shared vertices: each vertex's lab pixel once; a face inside the view volume goes
// to the rasterizer without a copy of its vertices, the others through draw_lab.
void render_engine::draw_lab_faces(image_drawable_zbuffer& im, const triangle_arrays& arrays) {
    const std::size_t n = arrays.vertex_count;
    vertex_flag_.resize(n);
    pixels_.resize(n);
    parallel_runs(n, thread_count(), [&](std::size_t first, std::size_t last) {
        for (std::size_t i = first; i < last; ++i) {
            vertex_flag_[i] = clipper_.inside(vertices_[i].view);
            if (vertex_flag_[i]) pixels_[i] = clipper_.raster_position(vertices_[i].view);
        }
    });
    if (draw_lab_faces_in_bands(im, arrays)) return;
    im.begin_deferred(thread_count(), arrays.face_count);
    try {
        draw_lab_faces_deferred(im, arrays);
    } catch (...) {
        im.end_deferred();  // the faces before the failing one are drawn, as without threads
        throw;
    }
    im.end_deferred();
}

// Threads without a record for the lab's scanline (as draw_gl_faces_in_bands): where no face needs clipping or
// outlines, each face's fill (or its culling) is found once, then each thread fills the faces that reach its bands
// of columns. False where it does not apply (one thread; a face to clip, or of an index out of range: the other path
// draws the faces before it and names it), found by the threads that find the faces' fills, not by a serial pass.
bool render_engine::draw_lab_faces_in_bands(image_drawable_zbuffer& im, const triangle_arrays& arrays) {
    const int threads = thread_count();
    if (threads < 2 || record_outlines_) return false;
    const bool perspective = camera_.projection == projection_kind::perspective;
    const vertex_indices indices(arrays.vertex_count);
    std::atomic<bool> face_by_face{false};
    face_kind_.resize(arrays.face_count);
    parallel_runs(arrays.face_count, threads, [&](std::size_t first, std::size_t last) {
        for (std::size_t f = first; f < last; ++f) {
            const std::int32_t* face = arrays.faces + 3 * f;
            const auto inside = [&](int k) { return vertex_flag_[static_cast<std::size_t>(face[k])] != 0; };
            if (!(indices.name_all(face) && inside(0) && inside(1) &&
                  inside(2))) {  // rare: a relaxed store, and the run's other faces are no longer needed
                face_by_face.store(true, std::memory_order_relaxed);
                return;
            }
            const view_vertex* t[3] = {&vertices_[static_cast<std::size_t>(face[0])],
                                       &vertices_[static_cast<std::size_t>(face[1])],
                                       &vertices_[static_cast<std::size_t>(face[2])]};
            bool behind_eye = false;
            for (const view_vertex* v : t)
                behind_eye = behind_eye || (perspective && !(v->view.z > clipper_.eye_margin()));
            face_kind_[f] = state_.cull_back_faces && back_facing(t[0]->view, t[1]->view, t[2]->view)
                                ? image_drawable::lab_face::culled
                            : behind_eye ? image_drawable::lab_face::perspective
                                         : image_drawable::lab_face::as_state;
        }
    });
    if (face_by_face.load(std::memory_order_relaxed)) return false;
    im.raster_lab_faces_in_bands(pixels_.data(), vertices_.data(), arrays.faces, arrays.face_count, face_kind_.data(),
                                 state_.fill, threads);
    return true;
}

void render_engine::draw_lab_faces_deferred(image_drawable_zbuffer& im, const triangle_arrays& arrays) {
    const bool perspective = camera_.projection == projection_kind::perspective;
    for (std::size_t f = 0; f < arrays.face_count; ++f) {
        prefetch_face(arrays, f + face_prefetch_distance, vertices_.data());
        const std::int32_t id = im.take_primitive_id();
        const std::int32_t* face = checked_face(arrays, f);
        const std::size_t k[3] = {static_cast<std::size_t>(face[0]), static_cast<std::size_t>(face[1]),
                                  static_cast<std::size_t>(face[2])};
        if (!(vertex_flag_[k[0]] && vertex_flag_[k[1]] && vertex_flag_[k[2]])) {
            polygon_.assign({vertices_[k[0]], vertices_[k[1]], vertices_[k[2]]});
            draw_lab(im, polygon_, id);
            continue;
        }
        const view_vertex* t[3] = {&vertices_[k[0]], &vertices_[k[1]], &vertices_[k[2]]};
        if (state_.cull_back_faces && back_facing(t[0]->view, t[1]->view, t[2]->view)) {
            add_outline(nullptr, 0);
            continue;
        }
        bool behind_eye = false;
        for (const view_vertex* v : t) behind_eye = behind_eye || (perspective && !(v->view.z > clipper_.eye_margin()));
        const triangle_fill fill = behind_eye ? triangle_fill::perspective : state_.fill;
        const screen_point outline[3] = {pixels_[k[0]], pixels_[k[1]], pixels_[k[2]]};
        add_outline(outline, 3);
        const p2d u[3] = {{int(outline[0].x), int(outline[0].y)},
                          {int(outline[1].x), int(outline[1].y)},
                          {int(outline[2].x), int(outline[2].y)}};
        const fragment_attributes* const a[3] = {&t[0]->attributes, &t[1]->attributes, &t[2]->attributes};
        im.raster_triangle(u, a, fill, id);
    }
}

// The vertex stage (lab question 8, GL spec 11.1): each vertex moved into the camera's frame and shaded once.
void render_engine::vertex_stage(const triangle_arrays& arrays, const lighting& lit, bool per_fragment) {
    vertices_.resize(arrays.vertex_count);
    parallel_runs(arrays.vertex_count, thread_count(), [&](std::size_t first, std::size_t last) {
        shade_vertices(arrays, first, last, lit, per_fragment,
                       [&](std::size_t i, const view_vertex& record) { vertices_[i] = record; });
    });
}

[[gnu::always_inline]] inline void render_engine::check_vertex(const triangle_arrays& arrays, std::size_t i) const {
    if (!finite(read_v3(arrays.positions + 3 * i)))
        throw std::invalid_argument("vertex " + std::to_string(i) + ": coordinates must be finite");
    if (arrays.uvs != nullptr && !(std::isfinite(arrays.uvs[2 * i]) && std::isfinite(arrays.uvs[2 * i + 1])))
        throw std::invalid_argument("vertex " + std::to_string(i) + ": texture coordinates must be finite");
}

[[gnu::always_inline]] inline v3 render_engine::view_position(const triangle_arrays& arrays, std::size_t i) const {
    check_vertex(arrays, i);
    return camera_.to_view(read_v3(arrays.positions + 3 * i));
}

[[gnu::always_inline]] inline double render_engine::vertex_depth(const v3& view) const {
    return clipper_.window_depth ? camera::window_z(view, projection_) : view.z;
}

[[gnu::always_inline]] inline v3 render_engine::view_normal(const triangle_arrays& arrays, std::size_t i) const {
    return camera_.direction_to_view(read_v3(arrays.normals + 3 * i));
}

view_vertex render_engine::shade_vertex(const triangle_arrays& arrays, std::size_t i, const lighting& lit,
                                        bool per_fragment) const {
    const v3 view = view_position(arrays, i);
    const std::uint8_t* c = arrays.colors + 3 * i;
    fragment_attributes a = fragment_attributes::from({c[0], c[1], c[2]}, vertex_depth(view));
    a.w = camera_.projection == projection_kind::perspective ? view.z : 1.0;
    if (arrays.uvs != nullptr) {
        a[varying::tex_u] = arrays.uvs[2 * i];
        a[varying::tex_v] = arrays.uvs[2 * i + 1];
    }
    if (lit.sha != nullptr && arrays.normals != nullptr) {
        const v3 given = view_normal(arrays, i);
        const v3 unit = given.normalized();
        const v3 n = lit.sha->unit_normals ? unit : given;  // the lighting's normal
        const v3 to_camera = camera_.to_camera(view);
        // The cartoon's silhouette term: how far the surface turns away from the camera.
        a[varying::rim] = 1.0 - unit.dot(to_camera);
        if (per_fragment) {
            // The material colour stays; the normal and position go to the fragments.
            const double np[6] = {n.x, n.y, n.z, view.x, view.y, view.z};
            for (int k = 0; k < 6; ++k) a[varying::normal_x + k] = np[k];
        } else {
            const shaded_color s = shading(view, n, to_camera, {c[0], c[1], c[2]}, *lit.sha, lit.light);
            set_color(a, s.r, s.g, s.b);
        }
    }
    // Shaded where it is; drawn at its lab pixel (GL's reference snaps gl_Position the same way).
    const bool lab = state_.raster == raster_mode::lab;
    return {lab ? camera_.snap_to_pixel(view, clipper_.width, clipper_.height, clipper_.focal) : view, a};
}

render_engine::shaded_vertex render_engine::shade_color_and_depth(const triangle_arrays& arrays, std::size_t i,
                                                                  const lighting& lit) const {
    const v3 view = view_position(arrays, i);
    const std::uint8_t* c = arrays.colors + 3 * i;
    shaded_vertex out{
        view, {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])}, vertex_depth(view)};
    if (lit.sha != nullptr && arrays.normals != nullptr) {
        const v3 given = view_normal(arrays, i);
        const v3 n = lit.sha->unit_normals ? given.normalized() : given;
        const shaded_color s = shading(view, n, camera_.to_camera(view), {c[0], c[1], c[2]}, *lit.sha, lit.light);
        out.color[0] = s.r;
        out.color[1] = s.g;
        out.color[2] = s.b;
    }
    return out;
}

namespace {
// shading() of two vertices in SIMD lanes, with the draw's constants in lanes once: the same operations in the same
// order, so the same values. pow stays scalar; so does each channel's wrap where the colours do not saturate.
class lanes_lighting {
public:
    lanes_lighting(const camera& cam, const lighting& lit)
        : sha_(*lit.sha),
          right_(v3x2::broadcast(cam.right)),
          down_(v3x2::broadcast(cam.down)),
          forward_(v3x2::broadcast(cam.forward)),
          light_(v3x2::broadcast(lit.light.light_position)),
          orthographic_(cam.projection == projection_kind::orthographic),
          view_axis_(v3x2::broadcast(cam.to_camera(v3{}))),  // an orthographic camera's, for every point
          ambient_(broadcast(sha_.ambient)),
          diffuse_(broadcast(sha_.diffuse)),
          specular_(broadcast(sha_.specular)) {
        const color& c = lit.light.light_color;
        const int channels[3] = {c.r, c.g, c.b};
        for (int j = 0; j < 3; ++j) {
            light_channel_[j] = channels[j];
            light_unit_[j] = broadcast(channels[j] / 255.0);
        }
    }

    bool unit_normals() const { return sha_.unit_normals; }
    // A world normal in the camera's frame (as given, not normalised).
    v3x2 view_normal(const v3x2& normal) const { return {normal.dot(right_), normal.dot(down_), normal.dot(forward_)}; }
    // camera::to_camera: the unit vector towards the camera.
    v3x2 to_camera(const v3x2& view) const { return orthographic_ ? view_axis_ : (-view).normalized(); }

    // The colours of the two vertices at `view` of lighting normals `n` (material in, shaded out).
    void shade(const v3x2& view, const v3x2& n, const v3x2& to_camera, double2 color[3]) const {
        const v3x2 u_light = (light_ - view).normalized();
        const double2 n_dot_light = n.dot(u_light);
        const v3x2 mirrored = n * (2.0 * n_dot_light) - u_light;
        const double2 diffuse = max_zero(n_dot_light), reflected = max_zero(mirrored.dot(to_camera));
        const double2 specular{specular_term(reflected[0], sha_), specular_term(reflected[1], sha_)};
        if (!sha_.saturate) {
            for (int k = 0; k < 2; ++k)
                for (int j = 0; j < 3; ++j)
                    color[j][k] = shaded_channel(color[j][k], diffuse[k], specular[k], light_channel_[j], sha_);
            return;
        }
        // shaded_channel's value, NaN as 0, clamped to 0..255.
        const double2 diffuse_factor = diffuse_ * diffuse, specular_factor = specular_ * specular;
        const double2 zero = broadcast(0.0), full = broadcast(255.0);
        for (int j = 0; j < 3; ++j) {
            const double2 value = ambient_ * color[j] + diffuse_factor * color[j] + specular_factor * light_unit_[j];
            const double2 number = value == value ? value : zero;
            color[j] = number < zero ? zero : (full < number ? full : number);
        }
    }

private:
    const shading_parameters& sha_;
    v3x2 right_, down_, forward_, light_;
    bool orthographic_;
    v3x2 view_axis_;
    double2 ambient_, diffuse_, specular_;
    int light_channel_[3];
    double2 light_unit_[3];
};

// The draw's lighting in lanes, where its vertices are lit.
std::optional<lanes_lighting> lighting_in_lanes(const camera& cam, const lighting& lit, const triangle_arrays& arrays) {
    if (lit.sha == nullptr || arrays.normals == nullptr) return std::nullopt;
    return std::optional<lanes_lighting>(std::in_place, cam, lit);
}

// Two vertices in the camera's frame, with their depth varying and material colour, in lanes.
struct vertex_pair {
    v3x2 view;
    double2 depth;
    double2 color[3];
};

// The camera's transforms of two vertices at a time, its constants in lanes once per run.
class lanes_camera {
public:
    lanes_camera(const camera& cam, const std::array<double, 16>& projection, bool window_depth)
        : eye_(v3x2::broadcast(cam.eye)),
          right_(v3x2::broadcast(cam.right)),
          down_(v3x2::broadcast(cam.down)),
          forward_(v3x2::broadcast(cam.forward)),
          m_(projection.data()),
          window_depth_(window_depth) {}

    // Vertices i and i + 1: camera::to_view, the depth varying (camera::window_z, or the view z) and the colour.
    vertex_pair at(const triangle_arrays& arrays, std::size_t i) const {
        const v3x2 world = v3x2::load(arrays.positions + 3 * i) - eye_;
        vertex_pair p{{world.dot(right_), world.dot(down_), world.dot(forward_)}, {}, {}};
        p.depth = p.view.z;
        if (window_depth_) {
            const double2 z_clip = m_[10] * -p.view.z + m_[11], w_clip = m_[14] * -p.view.z + m_[15];
            p.depth = 0.5 * (z_clip / w_clip) + 0.5;
        }
        const std::uint8_t* c = arrays.colors + 3 * i;
        for (int j = 0; j < 3; ++j) p.color[j] = double2{double(c[j]), double(c[3 + j])};
        return p;
    }
    // camera::clip: the projection times (x, -y, -z, 1).
    void clip(const v3x2& view, double2 out[4]) const {
        for (int r = 0; r < 4; ++r)
            out[r] = m_[4 * r] * view.x + m_[4 * r + 1] * -view.y + m_[4 * r + 2] * -view.z + m_[4 * r + 3] * 1.0;
    }

private:
    v3x2 eye_, right_, down_, forward_;
    const double* m_;
    bool window_depth_;
};
}  // namespace

// shade_color_and_depth and camera::clip of vertices first..last - 1, two at a time in SIMD lanes (v3_lanes.hpp):
// the same values, for about half the instructions. store(i, clip position, colour and depth) takes each in turn,
// in float; a vertex is checked before the next, as one at a time.
template <typename Store>
void render_engine::shade_colors_and_depths(const triangle_arrays& arrays, std::size_t first, std::size_t last,
                                            const lighting& lit, Store&& store) const {
    const lanes_camera lanes(camera_, projection_, clipper_.window_depth);
    const std::optional<lanes_lighting> lighting_lanes = lighting_in_lanes(camera_, lit, arrays);
    std::size_t i = first;
    for (; i + 1 < last; i += 2) {
        for (const std::size_t k : {i, i + 1}) check_vertex(arrays, k);
        vertex_pair pair = lanes.at(arrays, i);
        const v3x2& view = pair.view;
        double2* color = pair.color;
        if (lighting_lanes) {
            const v3x2 given = lighting_lanes->view_normal(v3x2::load(arrays.normals + 3 * i));
            const v3x2 n = lighting_lanes->unit_normals() ? given.normalized() : given;
            lighting_lanes->shade(view, n, lighting_lanes->to_camera(view), color);
        }
        double2 clip[4];
        lanes.clip(view, clip);
        for (int k = 0; k < 2; ++k) {
            const float pos[4] = {static_cast<float>(clip[0][k]), static_cast<float>(clip[1][k]),
                                  static_cast<float>(clip[2][k]), static_cast<float>(clip[3][k])};
            const float attr[4] = {static_cast<float>(color[0][k]), static_cast<float>(color[1][k]),
                                   static_cast<float>(color[2][k]), static_cast<float>(pair.depth[k])};
            store(i + static_cast<std::size_t>(k), pos, attr);
        }
    }
    if (i == last) return;
    const shaded_vertex c = shade_color_and_depth(arrays, i, lit);
    const float attr[4] = {static_cast<float>(c.color[0]), static_cast<float>(c.color[1]),
                           static_cast<float>(c.color[2]), static_cast<float>(c.depth)};
    store(i, camera::clip(c.view, projection_).data(), attr);
}

// shade_vertex of vertices first..last - 1, two at a time in SIMD lanes as shade_colors_and_depths: the same
// records, each handed to store(i, record); a vertex is checked before the next, as one at a time.
template <typename Store>
void render_engine::shade_vertices(const triangle_arrays& arrays, std::size_t first, std::size_t last,
                                   const lighting& lit, bool per_fragment, Store&& store) const {
    const lanes_camera lanes(camera_, projection_, clipper_.window_depth);
    const std::optional<lanes_lighting> lighting_lanes = lighting_in_lanes(camera_, lit, arrays);
    const bool perspective = camera_.projection == projection_kind::perspective;
    const bool lab = state_.raster == raster_mode::lab;
    std::size_t i = first;
    for (; i + 1 < last; i += 2) {
        for (const std::size_t k : {i, i + 1}) check_vertex(arrays, k);
        vertex_pair pair = lanes.at(arrays, i);
        const v3x2& view = pair.view;
        double2* color = pair.color;
        view_vertex record[2];
        for (int k = 0; k < 2; ++k) {
            fragment_attributes& a = record[k].attributes;
            a[varying::depth] = pair.depth[k];
            a.w = perspective ? view.z[k] : 1.0;
            const std::size_t v = i + static_cast<std::size_t>(k);
            if (arrays.uvs != nullptr) {
                a[varying::tex_u] = arrays.uvs[2 * v];
                a[varying::tex_v] = arrays.uvs[2 * v + 1];
            }
        }
        if (lighting_lanes) {
            const v3x2 given = lighting_lanes->view_normal(v3x2::load(arrays.normals + 3 * i));
            const v3x2 unit = given.normalized();
            const v3x2 n = lighting_lanes->unit_normals() ? unit : given;  // the lighting's normal
            const v3x2 to_camera = lighting_lanes->to_camera(view);
            // The cartoon's silhouette term: how far the surface turns away from the camera.
            const double2 rim = 1.0 - unit.dot(to_camera);
            if (!per_fragment) lighting_lanes->shade(view, n, to_camera, color);
            for (int k = 0; k < 2; ++k) {
                fragment_attributes& a = record[k].attributes;
                a[varying::rim] = rim[k];
                if (!per_fragment) continue;
                // The material colour stays; the normal and position go to the fragments.
                const double np[6] = {n.x[k], n.y[k], n.z[k], view.x[k], view.y[k], view.z[k]};
                for (int j = 0; j < 6; ++j) a[varying::normal_x + j] = np[j];
            }
        }
        for (int k = 0; k < 2; ++k) {
            for (int j = 0; j < 3; ++j) record[k].attributes[varying::red + j] = color[j][k];
            // Shaded where it is; drawn at its lab pixel (GL's reference snaps gl_Position the same way).
            const v3 at = view.lane(k);
            record[k].view = lab ? camera_.snap_to_pixel(at, clipper_.width, clipper_.height, clipper_.focal) : at;
            store(i + static_cast<std::size_t>(k), record[k]);
        }
    }
    if (i < last) store(i, shade_vertex(arrays, i, lit, per_fragment));
}

// Primitive assembly (GL spec 10.1): the face's three vertices; a face colour is the material of its three
// corners, shaded at each corner when lit.
void render_engine::assemble_face(const triangle_arrays& arrays, const std::vector<view_vertex>& vertices,
                                  std::size_t f, const lighting& lit, bool per_fragment,
                                  std::vector<view_vertex>& polygon) const {
    const std::int32_t* face = arrays.faces + 3 * f;
    polygon.clear();
    for (int k = 0; k < 3; ++k) {
        if (face[k] < 0 || static_cast<std::size_t>(face[k]) >= arrays.vertex_count)
            throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " + std::to_string(face[k]) +
                                        " out of range 0.." + std::to_string(arrays.vertex_count - 1));
        polygon.push_back(vertices[static_cast<std::size_t>(face[k])]);
    }
    if (arrays.face_colors == nullptr) return;
    const std::uint8_t* c = arrays.face_colors + 3 * f;
    for (int k = 0; k < 3; ++k) {
        view_vertex& v = polygon[static_cast<std::size_t>(k)];
        set_color(v.attributes, c[0], c[1], c[2]);
        if (lit.sha == nullptr || arrays.normals == nullptr || per_fragment) continue;
        const v3 given = camera_.direction_to_view(read_v3(arrays.normals + 3 * static_cast<std::size_t>(face[k])));
        const v3 n = lit.sha->unit_normals ? given.normalized() : given;
        const shaded_color s = shading(v.view, n, camera_.to_camera(v.view), {c[0], c[1], c[2]}, *lit.sha, lit.light);
        set_color(v.attributes, s.r, s.g, s.b);
    }
}

// Face culling (GL spec 14.6.1): front faces wind counter-clockwise seen from the camera, their normal towards it.
bool render_engine::back_facing(const v3& p0, const v3& p1, const v3& p2) const {
    const v3 n = (p1 - p0).cross(p2 - p0);
    const double facing = camera_.projection == projection_kind::orthographic ? -n.z : -n.dot(p0);
    return !(facing > 0.0);
}

// The lab's path: culled, clipped in the camera's frame, then the clipped polygon (convex) as a fan from its
// first vertex at its integer pixels, every piece under the face's id. A triangle crossing the eye plane has no
// screen-space image for the lab's interpolation: it is interpolated perspective-correctly, as GL's smooth
// varyings (the reference does the same).
void render_engine::draw_lab(image_drawable_zbuffer& im, std::vector<view_vertex>& polygon, std::int32_t id) {
    if (state_.cull_back_faces && back_facing(polygon[0].view, polygon[1].view, polygon[2].view)) {
        add_outline({});
        return;
    }
    bool behind_eye = false;
    for (const view_vertex& v : polygon)
        behind_eye =
            behind_eye || (camera_.projection == projection_kind::perspective && !(v.view.z > clipper_.eye_margin()));
    const triangle_fill fill = behind_eye ? triangle_fill::perspective : state_.fill;
    clipper_.clip_polygon(polygon, fill == triangle_fill::perspective);
    outline_.clear();
    for (const view_vertex& v : polygon) outline_.push_back(clipper_.raster_position(v.view));
    add_outline(outline_);
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
        const auto pixel = [&](std::size_t i) { return p2d{int(outline_[i].x), int(outline_[i].y)}; };
        const p2d u[3] = {pixel(0), pixel(k), pixel(k + 1)};
        const fragment_attributes* const a[3] = {&polygon[0].attributes, &polygon[k].attributes,
                                                 &polygon[k + 1].attributes};
        im.raster_triangle(u, a, fill, id);
    }
}

// GL's path: clip coordinates in float32, Mesa's clipper, the half-space rasterizer; the rasterizer culls by the
// snapped winding as llvmpipe does. Colours and the lab's view z are noperspective varyings, but for a triangle
// crossing the eye plane (no screen-space image), which GL's reference interpolates with smooth varyings.
void render_engine::draw_halfspace(image_drawable_zbuffer& im, const std::vector<view_vertex>& triangle,
                                   std::int32_t id) {
    clip_space_vertex v[3];
    bool behind_eye = false;
    for (int k = 0; k < 3; ++k) {
        const view_vertex& c = triangle[static_cast<std::size_t>(k)];
        const std::array<float, 4> pos = camera::clip(c.view, projection_);
        v[k] = {{pos[0], pos[1], pos[2], pos[3]}, {}};
        for (int i = 0; i < varying::count; ++i) v[k].attr[i] = static_cast<float>(c.attributes[i]);
        behind_eye = behind_eye || !(pos[3] > static_cast<float>(clipper_.eye_margin()));
    }
    const triangle_setup setup{behind_eye ? triangle_fill::perspective : state_.fill, state_.subpixel_bits,
                               state_.cull_back_faces, state_.strict_ties};
    im.raster_triangle_clip(v, setup, id, record_outlines_ ? &window_ : nullptr);
    if (!record_outlines_) return;
    outline_.clear();
    for (std::size_t k = 0; k + 1 < window_.size(); k += 2)
        outline_.push_back({window_[k] - 0.5, (clipper_.height - double(window_[k + 1])) - 0.5});
    add_outline(outline_);
}

void render_engine::clip_coordinates(const double* positions, std::size_t n, int width, int height, float* out) const {
    for (std::size_t i = 0; i < n; ++i) {
        const std::array<float, 4> c = camera_.clip(camera_.to_view(read_v3(positions + 3 * i)), width, height);
        for (int k = 0; k < 4; ++k) out[4 * i + k] = c[k];
    }
}

// Lines.

void render_engine::render_lines(image_drawable_zbuffer& im, const double* positions, const std::uint8_t* colors,
                                 std::size_t n) {
    begin(im);
    im.set_fragment_shading(nullptr, light_parameters{}, false);  // lines are unlit
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t id = im.take_primitive_id();
        view_vertex ends[2];
        for (int k = 0; k < 2; ++k) {
            const v3 world = read_v3(positions + 6 * i + 3 * k);
            if (!finite(world))
                throw std::invalid_argument("line " + std::to_string(i) + ": coordinates must be finite");
            const v3 view = camera_.to_view(world);
            const std::uint8_t* c = colors + 6 * i + 3 * k;
            const double depth =
                clipper_.window_depth ? camera_.window_z(view, clipper_.width, clipper_.height) : view.z;
            ends[k] = {view, fragment_attributes::from({c[0], c[1], c[2]}, depth)};
        }
        draw_line(im, ends, id);
    }
}

// A segment clipped by the parametric interval inside every plane, then Bresenham between its lab pixels.
void render_engine::draw_line(image_drawable_zbuffer& im, const view_vertex ends[2], std::int32_t id) {
    double t0 = 0.0, t1 = 1.0;
    if (!clipper_.clip_segment(ends[0].view, ends[1].view, &t0, &t1)) {
        add_outline({});
        return;
    }
    const bool in_front = camera_.projection == projection_kind::orthographic ||
                          (ends[0].view.z > clipper_.eye_margin() && ends[1].view.z > clipper_.eye_margin());
    const view_vertex a = line_point(ends, t0, in_front), b = line_point(ends, t1, in_front);
    const p2d u0 = view_clipper::to_pixel(camera_.project(a.view, clipper_.width, clipper_.height));
    const p2d u1 = view_clipper::to_pixel(camera_.project(b.view, clipper_.width, clipper_.height));
    add_outline({{double(u0.x), double(u0.y)}, {double(u1.x), double(u1.y)}});
    im.raster_line(u0, u1, a.attributes, b.attributes, id, !in_front);
}

// As for triangles: a clipped end takes the values of the screen-space interpolation along the whole segment at
// its projection, when both ends are in front of the camera.
view_vertex render_engine::line_point(const view_vertex ends[2], double t, bool in_front) const {
    const int width = clipper_.width, height = clipper_.height;
    const v3 p = ends[0].view + (ends[1].view - ends[0].view) * t;
    double s = t;
    if (in_front && t > 0.0 && t < 1.0) {
        const v3 w0 = camera_.project(ends[0].view, width, height);
        const v3 w1 = camera_.project(ends[1].view, width, height);
        const v3 w = camera_.project(p, width, height);
        const double dx = w1.x - w0.x, dy = w1.y - w0.y, length2 = dx * dx + dy * dy;
        if (length2 > 0.0) s = ((w.x - w0.x) * dx + (w.y - w0.y) * dy) / length2;
    }
    const fragment_attributes& a = ends[0].attributes;
    const fragment_attributes& b = ends[1].attributes;
    fragment_attributes f;
    for (int i = varying::red; i <= varying::blue; ++i) f[i] = (1 - s) * a[i] + s * b[i];
    f[varying::depth] = clipper_.window_depth ? camera_.window_z(p, width, height)
                                              : (1 - s) * a[varying::depth] + s * b[varying::depth];
    f.w = camera_.projection == projection_kind::perspective ? p.z : 1.0;
    return {p, f};
}

// Meshes.

void render_engine::render_mesh(const mesh& m, const shading_parameters& sha, const light_parameters& light,
                                image_drawable_zbuffer* im) {
    if (im == nullptr) throw std::invalid_argument("render_mesh: no image to draw into");
    if (m.normals.size() != m.vertices.size())
        throw std::invalid_argument("render_mesh: the mesh has no normals; call compute_normal first");
    std::vector<double> positions, normals;
    std::vector<std::uint8_t> colors;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        positions.insert(positions.end(), {m.vertices[i].x, m.vertices[i].y, m.vertices[i].z});
        normals.insert(normals.end(), {m.normals[i].x, m.normals[i].y, m.normals[i].z});
        const color& c = i < m.colors.size() ? m.colors[i] : color{255, 255, 255};
        colors.insert(colors.end(), {c.r, c.g, c.b});
    }
    triangle_arrays arrays;
    arrays.positions = positions.data();
    arrays.normals = normals.data();
    arrays.colors = colors.data();
    arrays.vertex_count = m.vertices.size();
    arrays.faces = m.faces.empty() ? nullptr : m.faces.front().data();
    arrays.face_count = m.faces.size();
    render_triangles(*im, arrays, &sha, light);
}

}  // namespace cpu_renderer
