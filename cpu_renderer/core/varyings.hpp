// The varyings: what a vertex carries to its fragments (GL spec 11.1.2.1, the vertex shader's outputs), one
// array indexed by a named enum, so that the clipper, the interpolators and the packing into clip space loop
// over one block (zauonlok/renderer's way) instead of naming each field.
#pragma once

#include "color.hpp"

namespace cpu_renderer {

namespace varying {
enum index : int {
    red,    // the colour channels in 0..255, not yet rounded (with per-fragment shading: the material colour)
    green,  //
    blue,   //
    depth,  // the lab's view z, or GL's window z; ignored without a z-buffer
    // The varyings below colour and depth are interpolated in double whatever the `scalar` knob (the lab's own
    // attributes, above, take the knob's type).
    normal_x,    // per-fragment shading: the normal in the camera's frame
    normal_y,    //
    normal_z,    //
    position_x,  // per-fragment shading: the position in the camera's frame
    position_y,  //
    position_z,  //
    tex_u,       // the texture coordinates
    tex_v,       //
    rim,         // 1 - <n, to camera>, the cartoon's silhouette term (0 where there are no normals)
    count,
    first_extra = normal_x,  // where the double-only varyings start
};
}  // namespace varying

// One vertex's or fragment's varyings, and its clip w (the view z in perspective, 1 otherwise), which only
// perspective-correct interpolation uses.
struct fragment_attributes {
    double v[varying::count] = {};
    double w = 1.0;

    double& operator[](int i) { return v[i]; }
    double operator[](int i) const { return v[i]; }
    const double* uv() const { return &v[varying::tex_u]; }

    static fragment_attributes from(const color& c, double z = 0.0) {
        fragment_attributes f;
        f[varying::red] = c.r;
        f[varying::green] = c.g;
        f[varying::blue] = c.b;
        f[varying::depth] = z;
        return f;
    }
};

// out += weight * a for the varyings from `first` on (by default the double-only ones).
inline void add_varyings(fragment_attributes& out, const fragment_attributes& a, double weight,
                         int first = varying::first_extra) {
    for (int i = first; i < varying::count; ++i) out[i] += weight * a[i];
}

}  // namespace cpu_renderer
