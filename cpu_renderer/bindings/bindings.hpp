// The binding layer's shared part: the array types, conversions and checks every room's bindings use, and one
// bind_* function per room of the core (cpu_renderer/core), each in its own file of this folder; _core.cpp is
// the module. Arrays cross as numpy views owned by the Python object that holds the buffer; the GIL is released
// while the core draws; C++ exceptions become ValueError (invalid_argument), IndexError (out_of_range), OSError
// (file_error).
#pragma once

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>

#include "../core/color.hpp"
#include "../core/fragment.hpp"
#include "../core/fragment_program.hpp"
#include "../core/image.hpp"
#include "../core/image_drawable.hpp"
#include "../core/math.hpp"
#include "../core/mesh.hpp"
#include "../core/raster_lab.hpp"
#include "../core/render_engine.hpp"
#include "../core/render_state.hpp"
#include "../core/texture.hpp"
#include "../core/vertex.hpp"

namespace nb = nanobind;

namespace cpu_renderer::bindings {

using namespace nb::literals;

using point = std::array<int, 2>;
using rgb = std::array<int, 3>;

inline p2d to_p2d(const point& u) {
    return {u[0], u[1]};
}
inline point to_point(const p2d& u) {
    return {u.x, u.y};
}
inline color to_color(const rgb& c) {
    return color::from_ints(c[0], c[1], c[2]);
}
inline std::tuple<int, int, int> to_tuple(const color& c) {
    return {c.r, c.g, c.b};
}

// The checked programmable interpolation of the Python arguments: the variant and the dispatch by name.
inline fragment_program program_from(const std::string& name, int bands, double silhouette = 0.0,
                                     const std::string& dispatch = "inlined") {
    program_settings settings;
    settings.kind = interpolator_from_name(name);
    settings.bands = bands;
    settings.silhouette = silhouette;
    settings.dispatch = dispatch_from_name(dispatch);
    return fragment_program(settings);
}

using pixels_view = nb::ndarray<nb::numpy, std::uint8_t, nb::shape<-1, -1, 3>, nb::c_contig>;
using ids_view = nb::ndarray<nb::numpy, std::int32_t, nb::shape<-1, -1>, nb::c_contig>;
using line_xy = nb::ndarray<const std::int32_t, nb::shape<-1, 2, 2>, nb::c_contig, nb::device::cpu>;
using line_rgb = nb::ndarray<const std::uint8_t, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;
using triangle_xy = nb::ndarray<const std::int32_t, nb::shape<-1, 3, 2>, nb::c_contig, nb::device::cpu>;
using triangle_rgb = nb::ndarray<const std::uint8_t, nb::shape<-1, 3, 3>, nb::c_contig, nb::device::cpu>;

using depth_view = nb::ndarray<nb::numpy, float, nb::shape<-1, -1>, nb::c_contig>;
using positions_in = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using colors_in = nb::ndarray<const std::uint8_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using faces_in = nb::ndarray<const std::int32_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using segments_in = nb::ndarray<const double, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;
using uvs_in = nb::ndarray<const double, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;
using texels_in = nb::ndarray<const std::uint8_t, nb::shape<-1, -1, 3>, nb::c_contig, nb::device::cpu>;
using segment_colors_in = nb::ndarray<const std::uint8_t, nb::shape<-1, 2, 3>, nb::c_contig, nb::device::cpu>;

inline v3 to_v3(const std::array<double, 3>& p) {
    return {p[0], p[1], p[2]};
}
inline std::array<double, 3> from_v3(const v3& p) {
    return {p.x, p.y, p.z};
}

// A numpy array that owns a copy of `values` (shape given), freed with the array.
template <typename T>
inline nb::ndarray<nb::numpy, T> owned_array(std::vector<T> values, std::initializer_list<std::size_t> shape) {
    auto* heap = new std::vector<T>(std::move(values));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), shape.size(), shape.begin(), owner);
}

inline std::vector<double> flatten_v3(const std::vector<v3>& points) {
    std::vector<double> out;
    out.reserve(points.size() * 3);
    for (const v3& p : points) out.insert(out.end(), {p.x, p.y, p.z});
    return out;
}

inline std::vector<std::uint8_t> flatten_colors(const std::vector<color>& colors) {
    std::vector<std::uint8_t> out;
    out.reserve(colors.size() * 3);
    for (const color& c : colors) out.insert(out.end(), {c.r, c.g, c.b});
    return out;
}

// A camera's projection fields set and checked (std::invalid_argument names the bad field).
inline camera with_projection(camera c, projection_kind projection, double fov_y, double height, double near,
                              double far) {
    c.projection = projection;
    c.fov_y_degrees = fov_y;
    c.ortho_height = height;
    c.near = near;
    c.far = far;
    c.validate();
    return c;
}

inline nb::ndarray<nb::numpy, double> v3_array(const std::vector<v3>& points) {
    return owned_array(flatten_v3(points), {points.size(), 3});
}

inline nb::ndarray<nb::numpy, std::uint8_t> color_array(const std::vector<color>& colors) {
    return owned_array(flatten_colors(colors), {colors.size(), 3});
}

// Thread safety: a call that writes an image's buffers or its drawing state holds the image's draw lock (and an
// engine's lock, taken first, when an engine draws); a draw takes it after releasing the GIL. A thread holding a
// lock never waits for the GIL, so a thread that waits for a lock while holding the GIL cannot deadlock.
using draw_lock = std::lock_guard<std::mutex>;

// A setter of the image's drawing state, bound so that it runs under the image's draw lock.
template <typename Image, typename Class, typename... Args>
auto locked_setter(void (Class::*set)(Args...)) {
    return [set](Image& im, Args... args) {
        draw_lock lock(im.draw_mutex());
        (im.*set)(std::forward<Args>(args)...);
    };
}

inline void check_batch(std::size_t geometry, std::size_t colors, const char* what) {
    if (geometry != colors)
        throw std::invalid_argument(std::string(what) + ": " + std::to_string(geometry) + " primitives but " +
                                    std::to_string(colors) + " colour sets; expected one colour set per primitive");
}

// RenderOptions: the engine's knobs as bound before render_state, kept for existing callers.
struct render_options {
    render_state state;
};

// One function per room of the core, in the order the module registers them (a type is registered before a
// signature names it as a default).
void bind_image(nb::module_& m);     // Color, V3, Image
void bind_raster(nb::module_& m);    // raster_lab: bresenham, scanline_buffer, triangle_scanline
void bind_state(nb::module_& m);     // render_state: the knobs' enums, RenderState, RenderOptions
void bind_fragment(nb::module_& m);  // fragment: programs, textures, shading
void bind_drawable(nb::module_& m);  // image_drawable: ImageDrawable, ImageDrawableZBuffer
void bind_vertex(nb::module_& m);    // vertex: Projection, Camera
void bind_mesh(nb::module_& m);      // mesh: Mesh
void bind_engine(nb::module_& m);    // render_engine: RenderEngine

}  // namespace cpu_renderer::bindings
