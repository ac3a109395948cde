// The vertex stage: the camera and projection (lab 5.2, question 7; GL spec 13.6-13.8), and the view volume
// the clip stage clips against.
#pragma once

#include <array>
#include <vector>

#include "math.hpp"

namespace cpu_renderer {

enum class projection_kind { perspective, orthographic };

// A camera in the lab's frame: at `eye`, with `right`, `down` and `forward` an orthonormal right-handed basis
// (the lab's camera: the origin, x right, y down, looking along +z). The image maps as follows, in window
// coordinates where pixel (i, j) covers [i, i+1) x [j, j+1) and row 0 is at the top:
//   perspective:  w = (c_x + f x/z, c_y + f y/z) with f = (H/2) / tan(fov_y/2)  (the lab's u = (x/z, y/z))
//   orthographic: w = (c_x + s x, c_y + s y) with s = H / ortho_height        (the lab's u = (x, y))
// where (c_x, c_y) = (W/2 + 1/2, H/2 + 1/2) is the centre of pixel (W/2, H/2),
// and the lab's integer pixel is floor(w), whose centre is the nearest pixel centre to w.
struct camera {
    v3 eye{0.0, 0.0, 0.0};
    v3 right{1.0, 0.0, 0.0};
    v3 down{0.0, 1.0, 0.0};
    v3 forward{0.0, 0.0, 1.0};
    projection_kind projection = projection_kind::perspective;
    double fov_y_degrees = 60.0;
    double ortho_height = 2.0;
    double near = 0.1;
    double far = 100.0;

    // A camera at `eye` looking at `target`, `up` pointing up in the image. Throws std::invalid_argument
    // when eye == target, when up is parallel to the view direction, or when a field is out of range.
    static camera look_at(const v3& eye, const v3& target, const v3& up);
    // Throws std::invalid_argument naming the field unless 0 < near < far, 0 < fov < 180, ortho_height > 0.
    void validate() const;

    v3 to_view(const v3& world) const {
        return {(world - eye).dot(right), (world - eye).dot(down), (world - eye).dot(forward)};
    }
    v3 direction_to_view(const v3& d) const { return {d.dot(right), d.dot(down), d.dot(forward)}; }
    double focal_pixels(int height) const;
    // Window coordinates of a point in the camera's frame; z keeps the view depth for the z-buffer.
    // Perspective needs z > 0: callers clip first.
    v3 project(const v3& view, int width, int height) const;
    // The same with focal_pixels(height) computed once (the clipper's per-draw constant): identical values.
    v3 project(const v3& view, int width, int height, double focal) const;
    // The point moved within its plane z = const so that it projects onto the centre of its lab pixel
    // floor(w): the lab rasterizes integer vertices, and moving the 3D point (rather than rounding after
    // clipping) keeps the clipped edges on the same lines GL clips. Points with z <= 0 (perspective) have no
    // pixel and are returned as they are.
    v3 snap_to_pixel(const v3& view, int width, int height) const;
    // The same with focal_pixels(height) computed once (the engine's vertex stage: a tangent a vertex less).
    v3 snap_to_pixel(const v3& view, int width, int height, double focal) const;
    // GL's projection matrix of this camera (row-major), for GL's eye space, which is the lab's frame with y and
    // z reversed; the principal point at the centre of pixel (W/2, H/2) as in project().
    std::array<double, 16> gl_projection(int width, int height) const;
    // Clip coordinates of a point in the camera's frame: gl_projection * (x, -y, -z, 1), rounded to float32
    // as GL receives gl_Position.
    std::array<float, 4> clip(const v3& view, int width, int height) const;
    // The same with gl_projection computed once per draw (the engine's vertex stage): identical values.
    static std::array<float, 4> clip(const v3& view, const std::array<double, 16>& projection);
    // GL's window z of a point in the camera's frame: NDC z of gl_projection mapped to [0, 1] (glDepthRange).
    double window_z(const v3& view, int width, int height) const;
    static double window_z(const v3& view, const std::array<double, 16>& projection);
    // The unit vector from a point in the camera's frame towards the camera: -p for perspective, the
    // reversed view direction for orthographic (the camera at infinity).
    v3 to_camera(const v3& view) const;
};

// A plane a x + b y + c z + d >= 0 in the camera's frame: the inside of one side of the view volume.
struct clip_plane {
    double a, b, c, d;
    double distance(const v3& p) const { return a * p.x + b * p.y + c * p.z + d; }
};

// The view volume (GL spec 13.7): near and far, and the four sides pushed `guard` pixels beyond the image (a
// guard band, so that the rasterizer, which clips to the image itself, never sees coordinates that overflow).
std::vector<clip_plane> view_volume(const camera& cam, int width, int height, double guard = 65536.0);

}  // namespace cpu_renderer
