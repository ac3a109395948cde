// The module: the C++ core of the CPU renderer (cpu_renderer/core, free of Python headers) exposed to Python, one
// bind_* function per room (cpu_renderer/bindings). Input is checked in one layer, the core, which throws
// std::invalid_argument with a message; nanobind turns it into ValueError, file_error into OSError here.
#include "bindings/bindings.hpp"

using namespace cpu_renderer;
using namespace cpu_renderer::bindings;

NB_MODULE(_core, m) {
    m.doc() = "C++ core of the CPU renderer: the lab's classes, its 2D stages and its projective pipeline.";

    nb::register_exception_translator([](const std::exception_ptr& p, void*) {
        try {
            std::rethrow_exception(p);
        } catch (const file_error& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        }
    });

    m.attr("MAX_IMAGE_SIDE") = max_image_side;

    bind_image(m);
    bind_raster(m);
    bind_state(m);
    bind_fragment(m);
    bind_drawable(m);
    bind_vertex(m);
    bind_mesh(m);
    bind_engine(m);
}
