#include "bindings.hpp"

namespace cpu_renderer::bindings {

namespace {
// The engine as bound: with a lock, taken before the image's, so that two threads drawing through one engine
// (whose outlines grow with every primitive) take turns.
struct locked_engine : render_engine {
    using render_engine::render_engine;
    locked_engine(const locked_engine& other) : render_engine(other) {}
    mutable std::mutex mutex;
};
}  // namespace

void bind_engine(nb::module_& m) {
    nb::class_<locked_engine>(m, "RenderEngine",
                              "The lab's projective pipeline: shading and projection per vertex, clipping, the\n"
                              "z-buffered scanline fill (lab 2.2.8).")
        .def(
            "__init__",
            [](locked_engine* self, const camera& cam, const render_options& options) {
                new (self) locked_engine(cam, options.state);
            },
            "camera"_a, "options"_a = render_options{})
        .def(
            nb::init<const camera&, const render_state&>(), "camera"_a, "state"_a,
            "An engine drawing with the state's raster, subpixel_bits, fill, cull_back_faces and shading (the image's\n"
            "own state says how depth is tested, in which scalar type, with which program and texture arithmetic).")
        .def_prop_ro(
            "state", [](const locked_engine& e) { return e.state(); }, "The engine's knobs (a copy).")
        .def_static(
            "project", [](const std::array<double, 3>& x) { return from_v3(render_engine::project(to_v3(x))); }, "x"_a,
            "The lab's question 7: (x/z, y/z, z) for z > 0.")
        .def(
            "render_triangles",
            [](locked_engine& engine, image_drawable_zbuffer& im, const positions_in& positions,
               const colors_in& colors, const faces_in& faces, std::optional<positions_in> normals,
               std::optional<colors_in> face_colors, std::optional<shading_parameters> sha,
               std::optional<light_parameters> light, std::optional<uvs_in> uvs) {
                if (colors.shape(0) != positions.shape(0))
                    throw std::invalid_argument("colors: expected one colour per vertex (" +
                                                std::to_string(positions.shape(0)) + "), got " +
                                                std::to_string(colors.shape(0)));
                if (normals && normals->shape(0) != positions.shape(0))
                    throw std::invalid_argument("normals: expected one normal per vertex (" +
                                                std::to_string(positions.shape(0)) + "), got " +
                                                std::to_string(normals->shape(0)));
                if (face_colors && face_colors->shape(0) != faces.shape(0))
                    throw std::invalid_argument("face_colors: expected one colour per face (" +
                                                std::to_string(faces.shape(0)) + "), got " +
                                                std::to_string(face_colors->shape(0)));
                if (sha && !normals) throw std::invalid_argument("shading needs normals");
                if (uvs && uvs->shape(0) != positions.shape(0))
                    throw std::invalid_argument("uvs: expected one (u, v) per vertex (" +
                                                std::to_string(positions.shape(0)) + "), got " +
                                                std::to_string(uvs->shape(0)));
                triangle_arrays arrays;
                arrays.positions = positions.data();
                arrays.normals = normals ? normals->data() : nullptr;
                arrays.colors = colors.data();
                arrays.vertex_count = positions.shape(0);
                arrays.faces = faces.data();
                arrays.face_count = faces.shape(0);
                arrays.face_colors = face_colors ? face_colors->data() : nullptr;
                arrays.uvs = uvs ? uvs->data() : nullptr;
                const light_parameters l = light.value_or(light_parameters{});
                const shading_parameters* s = sha ? &*sha : nullptr;
                nb::gil_scoped_release release;
                draw_lock engine_lock(engine.mutex), lock(im.draw_mutex());
                engine.render_triangles(im, arrays, s, l);
            },
            "image"_a, "positions"_a.noconvert(), "colors"_a.noconvert(), "faces"_a.noconvert(),
            "normals"_a.noconvert() = nb::none(), "face_colors"_a.noconvert() = nb::none(), "shading"_a = nb::none(),
            "light"_a = nb::none(), "uvs"_a.noconvert() = nb::none(),
            "Draws indexed triangles: positions float64 [V, 3] (world), colors uint8 [V, 3], faces int32 [F, 3];\n"
            "lit when `shading` is given (then `normals` float64 [V, 3] is required); `uvs` float64 [V, 2] are the\n"
            "texture coordinates the image's texture is sampled at.")
        .def(
            "render_lines",
            [](locked_engine& engine, image_drawable_zbuffer& im, const segments_in& positions,
               const segment_colors_in& colors) {
                check_batch(positions.shape(0), colors.shape(0), "lines");
                nb::gil_scoped_release release;
                draw_lock engine_lock(engine.mutex), lock(im.draw_mutex());
                engine.render_lines(im, positions.data(), colors.data(), positions.shape(0));
            },
            "image"_a, "positions"_a.noconvert(), "colors"_a.noconvert(),
            "Draws segments: positions float64 [n, 2, 3] (world), colors uint8 [n, 2, 3].")
        .def(
            "clip_coordinates",
            [](const locked_engine& engine, const positions_in& positions, int width, int height) {
                check_image_size(width, height);
                std::vector<float> out(positions.shape(0) * 4);
                engine.clip_coordinates(positions.data(), positions.shape(0), width, height, out.data());
                return owned_array(std::move(out), {positions.shape(0), 4});
            },
            "positions"_a.noconvert(), "width"_a, "height"_a,
            "The float32 clip coordinates [V, 4] of world positions float64 [V, 3] that the half-space path\n"
            "rasterizes (GL's reference draws the same values in that mode).")
        .def(
            "render_mesh",
            [](locked_engine& engine, const mesh& me, const shading_parameters& sha, const light_parameters& light,
               image_drawable_zbuffer& im) {
                nb::gil_scoped_release release;
                draw_lock engine_lock(engine.mutex), lock(im.draw_mutex());
                engine.render_mesh(me, sha, light, &im);
            },
            "mesh"_a, "shading"_a, "light"_a, "image"_a, "The lab's render_mesh (question 9).")
        .def_prop_rw(
            "record_outlines", [](const locked_engine& e) { return e.record_outlines(); },
            [](locked_engine& e, bool record) {
                draw_lock lock(e.mutex);
                e.set_record_outlines(record);
            },
            "Whether each primitive's outline is recorded (False by default: a picture alone does not need them;\n"
            "the comparison turns it on).")
        .def_prop_rw(
            "threads", [](const locked_engine& e) { return e.threads(); },
            [](locked_engine& e, int threads) {
                draw_lock lock(e.mutex);
                e.set_threads(threads);
            },
            "How many threads fill the triangles (in bands of rows, or of columns for the lab's scanline): 1 by\n"
            "default, 0 for every core. The picture is the same for any number.")
        .def_prop_ro(
            "outlines",
            [](const locked_engine& engine) {
                draw_lock lock(engine.mutex);
                const std::vector<double>& o = engine.outlines();
                const std::size_t per = 2 * render_engine::max_outline;
                return owned_array(std::vector<double>(o), {o.size() / per, render_engine::max_outline, 2});
            },
            nb::rv_policy::move,
            "Per primitive drawn, the outline of its clipped part in integer pixel coordinates: float64\n"
            "[P, 9, 2], padded with its first point; NaN where nothing was drawn.");
}

}  // namespace cpu_renderer::bindings
