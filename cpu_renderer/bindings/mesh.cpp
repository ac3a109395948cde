#include "bindings.hpp"

namespace cpu_renderer::bindings {

void bind_mesh(nb::module_& m) {
    m.attr("MAX_WORLD_COORDINATE") = max_world_coordinate;
    nb::class_<mesh>(m, "Mesh", "A triangulated surface read from ASCII OFF (lab 5.4).")
        .def(nb::init<>())
        .def("load_off", &mesh::load_off, "path"_a, nb::call_guard<nb::gil_scoped_release>(),
             "Reads ASCII OFF; errors name the file and line.")
        .def_static("parse_off", &mesh::parse_off, "text"_a, "source_name"_a = "<string>",
                    nb::call_guard<nb::gil_scoped_release>())
        .def_static(
            "parse_off",
            [](const nb::bytes& data, const std::string& name) {
                const std::string text(data.c_str(), data.size());
                nb::gil_scoped_release release;
                return mesh::parse_off(text, name);
            },
            "data"_a, "source_name"_a = "<bytes>", "The same parser on raw bytes.")
        .def_static(
            "from_arrays",
            [](const positions_in& vertices, const faces_in& faces) {
                mesh me;
                const std::size_t nv = vertices.shape(0);
                for (std::size_t i = 0; i < nv; ++i) {
                    const v3 p{vertices(i, 0), vertices(i, 1), vertices(i, 2)};
                    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                        throw std::invalid_argument("vertex " + std::to_string(i) + ": coordinates must be finite");
                    me.vertices.push_back(p);
                }
                for (std::size_t f = 0; f < faces.shape(0); ++f) {
                    std::array<std::int32_t, 3> face{faces(f, 0), faces(f, 1), faces(f, 2)};
                    for (std::int32_t i : face)
                        if (i < 0 || static_cast<std::size_t>(i) >= nv)
                            throw std::invalid_argument("face " + std::to_string(f) + ": vertex index " +
                                                        std::to_string(i) + " out of range 0.." +
                                                        std::to_string(nv - 1));
                    me.faces.push_back(face);
                    me.face_source.push_back(static_cast<std::int32_t>(f));
                }
                me.colors.assign(nv, color{255, 255, 255});
                return me;
            },
            "vertices"_a.noconvert(), "faces"_a.noconvert(),
            "A mesh from float64 [V, 3] vertices and int32 [F, 3] faces.")
        .def("compute_normal", &mesh::compute_normal, "Area-weighted vertex normals.")
        .def(
            "fill_color", [](mesh& me, const rgb& c) { me.fill_color(to_color(c)); }, "color"_a)
        .def("auto_scale", &mesh::auto_scale, "size"_a,
             "Centres the bounding box on the origin; its largest side becomes `size`.")
        .def_prop_ro(
            "vertices", [](const mesh& me) { return v3_array(me.vertices); }, nb::rv_policy::move)
        .def_prop_ro(
            "normals", [](const mesh& me) { return v3_array(me.normals); }, nb::rv_policy::move)
        .def_prop_ro(
            "colors", [](const mesh& me) { return color_array(me.colors); }, nb::rv_policy::move)
        .def_prop_ro(
            "face_colors", [](const mesh& me) { return color_array(me.face_colors); }, nb::rv_policy::move)
        .def_prop_ro(
            "faces",
            [](const mesh& me) {
                std::vector<std::int32_t> out;
                for (const auto& f : me.faces) out.insert(out.end(), f.begin(), f.end());
                return owned_array(std::move(out), {me.faces.size(), 3});
            },
            nb::rv_policy::move)
        .def_prop_ro(
            "face_source",
            [](const mesh& me) {
                return owned_array(std::vector<std::int32_t>(me.face_source), {me.face_source.size()});
            },
            nb::rv_policy::move);
}

}  // namespace cpu_renderer::bindings
