#include "render_engine.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace cpu_renderer {

render_engine::render_engine(const camera& cam, const render_options& options) : camera_(cam), options_(options) {
    camera_.validate();
}

v3 render_engine::project(const v3& x) {
    if (!(x.z > 0.0)) throw std::invalid_argument("project: z must be positive, got " + std::to_string(x.z));
    return {x.x / x.z, x.y / x.z, x.z};
}

// Sutherland-Hodgman against each plane of the view volume (GL spec 13.7). The lab interpolates colour and
// depth linearly in screen space over the whole triangle, so a new vertex takes the values that
// interpolation gives at its own projection: clipping changes which pixels are drawn, never their values
// (GL's noperspective varyings behave so too). The values are taken at the integer pixel the new vertex is drawn
// at, so the fan's pieces all interpolate the original triangle's one plane. When a vertex lies behind the camera the
// triangle has no screen-space image to interpolate over; the new vertex then takes the values interpolated in the
// camera's frame, where the edge is a straight 3D segment.
namespace {
// sum_k b_k v[k].attributes for every varying but w (which the caller sets); v[2] is unused when b2 is 0.
fragment_attributes weighted(const render_engine_clip_vertex* v, double b0, double b1, double b2) {
    const double b[3] = {b0, b1, b2};
    fragment_attributes f{0.0, 0.0, 0.0, 0.0, 1.0};
    for (int k = 0; k < 3; ++k) {
        if (b[k] == 0.0) continue;
        const fragment_attributes& a = v[k].attributes;
        f.r += b[k] * a.r;
        f.g += b[k] * a.g;
        f.b += b[k] * a.b;
        f.z += b[k] * a.z;
        add_shading_varyings(f, a, b[k]);
    }
    return f;
}
}  // namespace

void render_engine::clip(std::vector<clip_vertex>& polygon, bool perspective_fill) const {
    // Most triangles lie inside every plane: nothing to do.
    bool inside = true;
    for (const clip_plane& plane : planes_)
        for (const clip_vertex& v : polygon) inside = inside && plane.distance(v.view) >= 0.0;
    if (inside) return;
    const clip_vertex original[3] = {polygon[0], polygon[1], polygon[2]};
    bool in_front = true;
    for (const clip_vertex& v : original) in_front = in_front && v.view.z > eye_margin();
    in_front = in_front || camera_.projection == projection_kind::orthographic;
    double sx[3] = {}, sy[3] = {}, area = 0.0;
    if (in_front) {
        for (int k = 0; k < 3; ++k) {
            const screen_point u = raster_position(original[k].view);
            sx[k] = u.x;
            sy[k] = u.y;
        }
        area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
    }
    const auto screen_attributes = [&](const v3& p, fragment_attributes* out) {
        if (!in_front || area == 0.0) return false;
        // Where the new vertex will be drawn (the lab: its integer pixel), so that every piece of the fan
        // interpolates the one plane of the original triangle.
        const screen_point u = raster_position(p);
        const double x = u.x, y = u.y;
        const double b1 = ((x - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (y - sy[0])) / area;
        const double b2 = ((sx[1] - sx[0]) * (y - sy[0]) - (x - sx[0]) * (sy[1] - sy[0])) / area;
        const double b0 = 1.0 - b1 - b2;
        const double w = out->w;
        *out = weighted(original, b0, b1, b2);
        out->w = w;
        return true;
    };
    // A triangle crossing the eye plane is interpolated perspective-correctly, that is linearly on its 3D plane:
    // a new vertex becomes the point of the plane seen through the centre of the pixel it is drawn at, with
    // the values interpolated there, so the fan's pieces again all interpolate the one original triangle.
    const v3 edge1 = original[1].view - original[0].view, edge2 = original[2].view - original[0].view;
    const v3 normal = edge1.cross(edge2);
    const double normal2 = normal.dot(normal);
    const auto plane_attributes = [&](v3* p, fragment_attributes* out) {
        if (camera_.projection != projection_kind::perspective || !(normal2 > 0.0)) return;
        const screen_point u = raster_position(*p);
        const double f = camera_.focal_pixels(height_);
        const v3 ray{(u.x + 0.5 - (0.5 * width_ + 0.5)) / f, (u.y + 0.5 - (0.5 * height_ + 0.5)) / f, 1.0};
        const double along = normal.dot(ray);
        if (along == 0.0) return;
        const double t = normal.dot(original[0].view) / along;
        if (!(t > 0.0) || !std::isfinite(t)) return;
        const v3 x = ray * t;
        // Barycentric coordinates of x in the 3D triangle (areas against the normal).
        const v3 d = x - original[0].view;
        const double b1 = d.cross(edge2).dot(normal) / normal2, b2 = edge1.cross(d).dot(normal) / normal2;
        const double b0 = 1.0 - b1 - b2;
        *out = weighted(original, b0, b1, b2);
        out->z = x.z;
        out->w = x.z;
        *p = x;
    };
    std::vector<clip_vertex> next;
    for (const clip_plane& plane : planes_) {
        if (polygon.empty()) return;
        next.clear();
        for (std::size_t i = 0; i < polygon.size(); ++i) {
            const clip_vertex& a = polygon[i];
            const clip_vertex& b = polygon[(i + 1) % polygon.size()];
            const double da = plane.distance(a.view), db = plane.distance(b.view);
            if (da >= 0.0) next.push_back(a);
            if ((da >= 0.0) != (db >= 0.0)) {
                const double t = da / (da - db);
                const v3 p = a.view + (b.view - a.view) * t;
                const clip_vertex ends[2] = {a, b};
                fragment_attributes f = weighted(ends, 1.0 - t, t, 0.0);
                f.z = p.z;
                f.w = camera_.projection == projection_kind::perspective ? p.z : 1.0;
                v3 q = p;
                // Perspective-correct interpolation is linear on the 3D plane: the point seen through the pixel.
                if (perspective_fill || !screen_attributes(p, &f)) plane_attributes(&q, &f);
                if (window_depth_) f.z = camera_.window_z(q, width_, height_);  // exact: a function of the point
                next.push_back({q, f});
            }
        }
        polygon.swap(next);
    }
}

p2d render_engine::to_pixel(const v3& window) const {
    // Inside the guard band, so the floor fits an int.
    return {static_cast<int>(std::floor(window.x)), static_cast<int>(std::floor(window.y))};
}

render_engine::screen_point render_engine::raster_position(const v3& view) const {
    const v3 w = camera_.project(view, width_, height_);
    if (options_.raster == raster_mode::halfspace) return {w.x - 0.5, w.y - 0.5};
    const p2d u = to_pixel(w);
    return {double(u.x), double(u.y)};
}

void render_engine::add_outline(const std::vector<screen_point>& points) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < max_outline; ++k) {
        if (points.empty()) {
            outlines_.push_back(nan);
            outlines_.push_back(nan);
        } else {
            const screen_point& p = points[k < points.size() ? k : 0];
            outlines_.push_back(p.x);
            outlines_.push_back(p.y);
        }
    }
}

namespace {
v3 read_v3(const double* p) {
    return {p[0], p[1], p[2]};
}
bool finite(const v3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

void render_engine::render_triangles(image_drawable_zbuffer& im, const triangle_arrays& arrays,
                                     const shading_parameters* sha, const light_parameters& light) {
    width_ = im.width();
    height_ = im.height();
    planes_ = view_volume(camera_, width_, height_);
    window_depth_ = im.depth_model() == depth_mode::window_z;
    const bool per_fragment = options_.shading == shading_mode::per_fragment && sha != nullptr;
    im.set_fragment_shading(per_fragment ? sha : nullptr, light, camera_.projection == projection_kind::orthographic);

    // Vertex stage: each vertex moved into the camera's frame and shaded once.
    std::vector<clip_vertex> vertices(arrays.vertex_count);
    for (std::size_t i = 0; i < arrays.vertex_count; ++i) {
        const v3 world = read_v3(arrays.positions + 3 * i);
        if (!finite(world)) throw std::invalid_argument("vertex " + std::to_string(i) + ": coordinates must be finite");
        const v3 view = camera_.to_view(world);
        const std::uint8_t* c = arrays.colors + 3 * i;
        const double w = camera_.projection == projection_kind::perspective ? view.z : 1.0;
        const double depth = window_depth_ ? camera_.window_z(view, width_, height_) : view.z;
        fragment_attributes a{double(c[0]), double(c[1]), double(c[2]), depth, w};
        if (arrays.uvs != nullptr) {
            a.uv[0] = arrays.uvs[2 * i];
            a.uv[1] = arrays.uvs[2 * i + 1];
            if (!std::isfinite(a.uv[0]) || !std::isfinite(a.uv[1]))
                throw std::invalid_argument("vertex " + std::to_string(i) + ": texture coordinates must be finite");
        }
        if (sha != nullptr && arrays.normals != nullptr) {
            const v3 n = camera_.direction_to_view(read_v3(arrays.normals + 3 * i)).normalized();
            // The cartoon's silhouette term: how far the surface turns away from the camera.
            a.rim = 1.0 - n.dot(camera_.to_camera(view));
            if (per_fragment) {
                // The material colour stays; the normal and position go to the fragments.
                a.n[0] = n.x, a.n[1] = n.y, a.n[2] = n.z;
                a.p[0] = view.x, a.p[1] = view.y, a.p[2] = view.z;
            } else {
                const shaded_color s = shading(view, n, camera_.to_camera(view), {c[0], c[1], c[2]}, *sha, light);
                a.r = s.r, a.g = s.g, a.b = s.b;
            }
        }
        // Shaded where it is; drawn at its lab pixel (GL's reference snaps gl_Position the same way).
        const bool lab = options_.raster == raster_mode::lab;
        vertices[i] = {lab ? camera_.snap_to_pixel(view, width_, height_) : view, a};
    }

    std::vector<clip_vertex> polygon;
    for (std::size_t f = 0; f < arrays.face_count; ++f) {
        const std::int32_t id = im.take_primitive_id();
        const std::int32_t* face = arrays.faces + 3 * f;
        polygon.clear();
        for (int k = 0; k < 3; ++k) {
            if (face[k] < 0 || static_cast<std::size_t>(face[k]) >= arrays.vertex_count)
                throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " + std::to_string(face[k]) +
                                            " out of range 0.." + std::to_string(arrays.vertex_count - 1));
            polygon.push_back(vertices[static_cast<std::size_t>(face[k])]);
        }
        if (arrays.face_colors != nullptr) {
            // The face's colour is the material of its three corners, shaded at each corner when lit.
            const std::uint8_t* c = arrays.face_colors + 3 * f;
            for (int k = 0; k < 3; ++k) {
                clip_vertex& v = polygon[static_cast<std::size_t>(k)];
                v.attributes.r = c[0], v.attributes.g = c[1], v.attributes.b = c[2];
                if (sha != nullptr && arrays.normals != nullptr && !per_fragment) {
                    const std::size_t i = static_cast<std::size_t>(face[k]);
                    const v3 n = camera_.direction_to_view(read_v3(arrays.normals + 3 * i)).normalized();
                    const shaded_color s =
                        shading(v.view, n, camera_.to_camera(v.view), {c[0], c[1], c[2]}, *sha, light);
                    v.attributes.r = s.r, v.attributes.g = s.g, v.attributes.b = s.b;
                }
            }
        }
        if (options_.raster == raster_mode::halfspace) {
            render_halfspace(im, polygon, id);
            continue;
        }
        if (options_.cull_back_faces) {
            // Front faces wind counter-clockwise seen from the camera: their normal points towards it.
            const v3 n = (polygon[1].view - polygon[0].view).cross(polygon[2].view - polygon[0].view);
            const double facing = camera_.projection == projection_kind::orthographic ? -n.z : -n.dot(polygon[0].view);
            if (!(facing > 0.0)) {
                add_outline({});
                continue;
            }
        }
        // A triangle crossing the eye plane has no screen-space image for the lab's interpolation: it is
        // interpolated perspective-correctly, as GL's smooth varyings (the reference does the same).
        bool behind_eye = false;
        for (const clip_vertex& v : polygon)
            behind_eye =
                behind_eye || (camera_.projection == projection_kind::perspective && !(v.view.z > eye_margin()));
        const triangle_fill fill = behind_eye ? triangle_fill::perspective : options_.fill;
        clip(polygon, fill == triangle_fill::perspective);
        outline_.clear();
        for (const clip_vertex& v : polygon) outline_.push_back(raster_position(v.view));
        add_outline(outline_);
        // The clipped polygon is convex: a fan from its first vertex, every piece under the face's id.
        if (options_.raster == raster_mode::halfspace) {
            std::vector<float> wx, wy;
            for (const clip_vertex& v : polygon) {
                const v3 w = camera_.project(v.view, width_, height_);
                wx.push_back(static_cast<float>(w.x));
                wy.push_back(static_cast<float>(w.y));
            }
            for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
                const float x[3] = {wx[0], wx[k], wx[k + 1]}, y[3] = {wy[0], wy[k], wy[k + 1]};
                const fragment_attributes a[3] = {polygon[0].attributes, polygon[k].attributes,
                                                  polygon[k + 1].attributes};
                im.raster_triangle_window(x, y, a, fill, id, options_.subpixel_bits);
            }
            continue;
        }
        // The lab's integer pixels are the outline's points.
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
            const auto pixel = [&](std::size_t i) { return p2d{int(outline_[i].x), int(outline_[i].y)}; };
            const p2d u[3] = {pixel(0), pixel(k), pixel(k + 1)};
            const fragment_attributes a[3] = {polygon[0].attributes, polygon[k].attributes, polygon[k + 1].attributes};
            im.raster_triangle(u, a, fill, id);
        }
    }
}

// GL's path: clip coordinates in float32, Mesa's clipper, the half-space rasterizer; the rasterizer culls by the
// snapped winding as llvmpipe does. Colours and the lab's view z are noperspective varyings, but for a triangle
// crossing the eye plane (no screen-space image), which GL's reference interpolates with smooth varyings.
void render_engine::render_halfspace(image_drawable_zbuffer& im, const std::vector<clip_vertex>& triangle,
                                     std::int32_t id) {
    clip_space_vertex v[3];
    bool behind_eye = false;
    for (int k = 0; k < 3; ++k) {
        const clip_vertex& c = triangle[static_cast<std::size_t>(k)];
        const std::array<float, 4> pos = camera_.clip(c.view, width_, height_);
        const fragment_attributes& a = c.attributes;
        v[k] = {{pos[0], pos[1], pos[2], pos[3]},
                {float(a.r), float(a.g), float(a.b), float(a.z), float(a.n[0]), float(a.n[1]), float(a.n[2]),
                 float(a.p[0]), float(a.p[1]), float(a.p[2]), float(a.uv[0]), float(a.uv[1]), float(a.rim)}};
        behind_eye = behind_eye || !(pos[3] > static_cast<float>(eye_margin()));
    }
    const triangle_fill fill = behind_eye ? triangle_fill::perspective : options_.fill;
    std::vector<float> window;
    im.raster_triangle_clip(v, fill, id, options_.subpixel_bits, options_.cull_back_faces, &window);
    outline_.clear();
    for (std::size_t k = 0; k + 1 < window.size(); k += 2)
        outline_.push_back({window[k] - 0.5, (height_ - double(window[k + 1])) - 0.5});
    add_outline(outline_);
}

void render_engine::clip_coordinates(const double* positions, std::size_t n, int width, int height, float* out) const {
    for (std::size_t i = 0; i < n; ++i) {
        const std::array<float, 4> c = camera_.clip(camera_.to_view(read_v3(positions + 3 * i)), width, height);
        for (int k = 0; k < 4; ++k) out[4 * i + k] = c[k];
    }
}

void render_engine::render_lines(image_drawable_zbuffer& im, const double* positions, const std::uint8_t* colors,
                                 std::size_t n) {
    width_ = im.width();
    height_ = im.height();
    planes_ = view_volume(camera_, width_, height_);
    window_depth_ = im.depth_model() == depth_mode::window_z;
    im.set_fragment_shading(nullptr, light_parameters{}, false);  // lines are unlit
    for (std::size_t i = 0; i < n; ++i) {
        const std::int32_t id = im.take_primitive_id();
        clip_vertex ends[2];
        for (int k = 0; k < 2; ++k) {
            const v3 world = read_v3(positions + 6 * i + 3 * k);
            if (!finite(world))
                throw std::invalid_argument("line " + std::to_string(i) + ": coordinates must be finite");
            const v3 view = camera_.to_view(world);
            const std::uint8_t* c = colors + 6 * i + 3 * k;
            const double depth = window_depth_ ? camera_.window_z(view, width_, height_) : view.z;
            ends[k] = {view, {double(c[0]), double(c[1]), double(c[2]), depth, 1.0}};
        }
        // Clip the segment by the parametric interval inside every plane.
        double t0 = 0.0, t1 = 1.0;
        for (const clip_plane& plane : planes_) {
            const double d0 = plane.distance(ends[0].view), d1 = plane.distance(ends[1].view);
            if (d0 < 0.0 && d1 < 0.0)
                t0 = 1.0, t1 = 0.0;
            else if (d0 < 0.0)
                t0 = std::max(t0, d0 / (d0 - d1));
            else if (d1 < 0.0)
                t1 = std::min(t1, d0 / (d0 - d1));
        }
        if (t0 > t1) {
            add_outline({});
            continue;
        }
        // As for triangles: a clipped end takes the values of the screen-space interpolation along the whole
        // segment at its projection, when both ends are in front of the camera.
        const bool in_front = camera_.projection == projection_kind::orthographic ||
                              (ends[0].view.z > eye_margin() && ends[1].view.z > eye_margin());
        const auto at = [&](double t) {
            const v3 p = ends[0].view + (ends[1].view - ends[0].view) * t;
            double s = t;
            if (in_front && t > 0.0 && t < 1.0) {
                const v3 w0 = camera_.project(ends[0].view, width_, height_);
                const v3 w1 = camera_.project(ends[1].view, width_, height_);
                const v3 w = camera_.project(p, width_, height_);
                const double dx = w1.x - w0.x, dy = w1.y - w0.y, length2 = dx * dx + dy * dy;
                if (length2 > 0.0) s = ((w.x - w0.x) * dx + (w.y - w0.y) * dy) / length2;
            }
            const fragment_attributes& a = ends[0].attributes;
            const fragment_attributes& b = ends[1].attributes;
            const double w = camera_.projection == projection_kind::perspective ? p.z : 1.0;
            const double depth = window_depth_ ? camera_.window_z(p, width_, height_) : (1 - s) * a.z + s * b.z;
            return clip_vertex{p,
                               {(1 - s) * a.r + s * b.r, (1 - s) * a.g + s * b.g, (1 - s) * a.b + s * b.b, depth, w}};
        };
        const clip_vertex a = at(t0), b = at(t1);
        const p2d u0 = to_pixel(camera_.project(a.view, width_, height_));
        const p2d u1 = to_pixel(camera_.project(b.view, width_, height_));
        add_outline({{double(u0.x), double(u0.y)}, {double(u1.x), double(u1.y)}});
        im.raster_line(u0, u1, a.attributes, b.attributes, id, !in_front);
    }
}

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
