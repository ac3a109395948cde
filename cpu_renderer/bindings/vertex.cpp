#include "bindings.hpp"

namespace cpu_renderer::bindings {

void bind_vertex(nb::module_& m) {
    nb::enum_<projection_kind>(m, "Projection")
        .value("PERSPECTIVE", projection_kind::perspective, "u = (x/z, y/z), scaled by the field of view")
        .value("ORTHOGRAPHIC", projection_kind::orthographic, "u = (x, y), scaled by the visible height");

    nb::class_<camera>(m, "Camera",
                       "A camera in the lab's frame. The default is the lab's: at the origin, x right, y down,\n"
                       "looking along +z.")
        .def(
            "__init__",
            [](camera* self, projection_kind projection, double fov_y, double height, double near, double far) {
                new (self) camera(with_projection(camera{}, projection, fov_y, height, near, far));
            },
            "projection"_a = projection_kind::perspective, "fov_y"_a = 60.0, "height"_a = 2.0, "near"_a = 0.1,
            "far"_a = 100.0)
        .def_static(
            "look_at",
            [](const std::array<double, 3>& eye, const std::array<double, 3>& target, const std::array<double, 3>& up,
               projection_kind projection, double fov_y, double height, double near, double far) {
                return with_projection(camera::look_at(to_v3(eye), to_v3(target), to_v3(up)), projection, fov_y, height,
                                       near, far);
            },
            "eye"_a, "target"_a, "up"_a, "projection"_a = projection_kind::perspective, "fov_y"_a = 60.0,
            "height"_a = 2.0, "near"_a = 0.1, "far"_a = 100.0, "A camera at eye looking at target, up up in the image.")
        .def_prop_ro("eye", [](const camera& c) { return from_v3(c.eye); })
        .def_prop_ro("right", [](const camera& c) { return from_v3(c.right); })
        .def_prop_ro("down", [](const camera& c) { return from_v3(c.down); })
        .def_prop_ro("forward", [](const camera& c) { return from_v3(c.forward); })
        .def_ro("projection", &camera::projection)
        .def_ro("fov_y", &camera::fov_y_degrees)
        .def_ro("height", &camera::ortho_height)
        .def_ro("near", &camera::near)
        .def_ro("far", &camera::far)
        .def("focal_pixels", &camera::focal_pixels, "image_height"_a)
        .def(
            "to_view", [](const camera& c, const std::array<double, 3>& p) { return from_v3(c.to_view(to_v3(p))); },
            "world"_a, "A world point in the camera's frame.")
        .def(
            "project",
            [](const camera& c, const std::array<double, 3>& view, int width, int height) {
                if (c.projection == projection_kind::perspective && !(view[2] > 0.0))
                    throw std::invalid_argument("project: a perspective projection needs z > 0");
                return from_v3(c.project(to_v3(view), width, height));
            },
            "view"_a, "width"_a, "height"_a,
            "Window coordinates (x, y) and the view z of a point in the camera's frame.");
}

}  // namespace cpu_renderer::bindings
