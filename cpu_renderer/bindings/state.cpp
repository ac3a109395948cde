#include "bindings.hpp"

namespace cpu_renderer::bindings {

namespace {
// A read/write property of one knob, checked as a whole state when set.
template <typename T>
void knob(nb::class_<render_state>& cls, const char* name, T render_state::*member, const char* doc) {
    cls.def_prop_rw(
        name, [member](const render_state& s) { return s.*member; },
        [member](render_state& s, T value) {
            render_state next = s;
            next.*member = value;
            next.validate();
            s = next;
        },
        doc);
}
}  // namespace

void bind_state(nb::module_& m) {
    nb::enum_<triangle_fill>(m, "TriangleFill", "How a triangle with per-vertex colours is filled (lab 4.2).")
        .value("FLAT", triangle_fill::flat, "one colour")
        .value("BARYCENTRIC", triangle_fill::barycentric, "direct barycentric coordinates (determinant ratios)")
        .value("INCREMENTAL", triangle_fill::incremental, "two successive linear interpolations")
        .value("PERSPECTIVE", triangle_fill::perspective, "perspective-correct (GL's smooth); needs clip w");

    nb::enum_<depth_mode>(m, "DepthMode", "What the z-buffer tests.")
        .value("VIEW_Z", depth_mode::view_z, "the lab's: view z, interpolated like colour")
        .value("WINDOW_Z", depth_mode::window_z, "GL's: NDC z mapped to [0, 1], interpolated affinely");
    nb::enum_<depth_format>(m, "DepthFormat", "How the z-buffer stores what it tests.")
        .value("FLOAT32", depth_format::float32, "the lab's float")
        .value("UNORM24", depth_format::unorm24, "GL's usual 24-bit integer");

    nb::enum_<raster_mode>(m, "RasterMode", "Which rasterizer fills triangles.")
        .value("LAB", raster_mode::lab, "the lab's Bresenham edges and column scanline, integer vertices")
        .value("HALFSPACE", raster_mode::halfspace,
               "GL's: edge functions at pixel centres, fixed-point vertices, llvmpipe's fill rule");

    nb::enum_<shading_mode>(m, "ShadingMode", "Where the lab's lighting model is evaluated.")
        .value("PER_VERTEX", shading_mode::per_vertex, "Gouraud: at the vertices (the lab)")
        .value("PER_FRAGMENT", shading_mode::per_fragment, "at every fragment, from interpolated normal and position");

    // Every knob, one read/write property each; a value out of range is refused where it is set, by the core's
    // one check (render_state::validate).
    auto state = nb::class_<render_state>(m, "RenderState",
                                          "Every knob of the pipeline (render_state): ImageDrawable.state and\n"
                                          "RenderEngine(camera, state) take it whole.");
    state.def(nb::init<>())
        .def("__copy__", [](const render_state& s) { return s; })
        .def("validate", &render_state::validate, "Raises ValueError naming the first knob out of range.");
    knob(state, "raster", &render_state::raster, "the rasterizer of triangles");
    knob(state, "subpixel_bits", &render_state::subpixel_bits, "the half-space rasterizer's fixed point, 0..16");
    knob(state, "fill", &render_state::fill, "the engine's fill of 3D triangles");
    knob(state, "depth_mode", &render_state::depth, "what the z-buffer tests");
    knob(state, "depth_format", &render_state::depth_format, "how the z-buffer stores it");
    knob(state, "far", &render_state::far, "unorm24 of view z quantizes z / (z + far); positive, finite");
    knob(state, "single_precision", &render_state::single_precision, "set-up and interpolation in float");
    knob(state, "shading", &render_state::shading, "the engine's lighting, per vertex or per fragment");
    knob(state, "cull_back_faces", &render_state::cull_back_faces, "the engine drops clockwise triangles");
    knob(state, "strict_ties", &render_state::strict_ties,
         "a diagnostic, never a mode's: the half-space rasterizer leaves every centre on an edge uncovered (cracks)");
    knob(state, "texture_arithmetic", &render_state::texture_arithmetic, "how the texture is sampled");
    state
        .def_prop_rw(
            "interpolator", [](const render_state& s) { return std::string(interpolator_name(s.program.kind)); },
            [](render_state& s, const std::string& name) { s.program.kind = interpolator_from_name(name); },
            "the programmable interpolation: linear, step, cartoon or posterize")
        .def_prop_rw(
            "bands", [](const render_state& s) { return s.program.bands; },
            [](render_state& s, int bands) {
                program_settings p = s.program;
                p.bands = bands;
                check_program_settings(p);
                s.program = p;
            },
            "cartoon, posterize: 2..256")
        .def_prop_rw(
            "silhouette", [](const render_state& s) { return s.program.silhouette; },
            [](render_state& s, double silhouette) {
                program_settings p = s.program;
                p.silhouette = silhouette;
                check_program_settings(p);
                s.program = p;
            },
            "cartoon: the threshold on <n, to camera> of the dark band, 0..1")
        .def_prop_rw(
            "dispatch", [](const render_state& s) { return std::string(dispatch_name(s.program.dispatch)); },
            [](render_state& s, const std::string& name) { s.program.dispatch = dispatch_from_name(name); },
            "inlined, function_pointer or std_function");

    // The engine's five knobs as they were bound before render_state, for existing callers.
    nb::class_<render_options>(m, "RenderOptions", "The engine's knobs (a part of RenderState).")
        .def(
            "__init__",
            [](render_options* self, triangle_fill fill, bool cull, raster_mode raster, int subpixel_bits,
               shading_mode shading) {
                render_state s;
                s.fill = fill;
                s.cull_back_faces = cull;
                s.raster = raster;
                s.subpixel_bits = subpixel_bits;
                s.shading = shading;
                s.validate();
                new (self) render_options{s};
            },
            "fill"_a = triangle_fill::barycentric, "cull_back_faces"_a = false, "raster"_a = raster_mode::lab,
            "subpixel_bits"_a = 8, "shading"_a = shading_mode::per_vertex)
        .def_prop_ro("shading", [](const render_options& o) { return o.state.shading; })
        .def_prop_ro("fill", [](const render_options& o) { return o.state.fill; })
        .def_prop_ro("cull_back_faces", [](const render_options& o) { return o.state.cull_back_faces; })
        .def_prop_ro("raster", [](const render_options& o) { return o.state.raster; })
        .def_prop_ro("subpixel_bits", [](const render_options& o) { return o.state.subpixel_bits; })
        .def_prop_ro(
            "state", [](const render_options& o) { return o.state; }, "These knobs in a RenderState.");
}

}  // namespace cpu_renderer::bindings
