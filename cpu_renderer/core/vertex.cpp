#include "vertex.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace cpu_renderer {

namespace {
constexpr double pi = 3.14159265358979323846;

bool finite(const v3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

camera camera::look_at(const v3& eye, const v3& target, const v3& up) {
    if (!finite(eye) || !finite(target) || !finite(up))
        throw std::invalid_argument("look_at: eye, target and up must be finite");
    const v3 forward = (target - eye).normalized();
    if (forward.norm() == 0.0) throw std::invalid_argument("look_at: eye and target are the same point");
    const v3 right = forward.cross(up).normalized();
    if (right.norm() < 1e-12) throw std::invalid_argument("look_at: up is parallel to the view direction");
    camera c;
    c.eye = eye;
    c.forward = forward;
    c.right = right;
    c.down = forward.cross(right);  // right x down = forward: the lab's right-handed frame
    return c;
}

void camera::validate() const {
    if (!(near > 0.0) || !std::isfinite(near))
        throw std::invalid_argument("camera.near must be positive and finite, got " + std::to_string(near));
    if (!(far > near) || !std::isfinite(far))
        throw std::invalid_argument("camera.far must be finite and greater than near, got " + std::to_string(far));
    if (projection == projection_kind::perspective && !(fov_y_degrees > 0.0 && fov_y_degrees < 180.0))
        throw std::invalid_argument("camera.fov_y must be in (0, 180) degrees, got " + std::to_string(fov_y_degrees));
    if (projection == projection_kind::orthographic && !(ortho_height > 0.0 && std::isfinite(ortho_height)))
        throw std::invalid_argument("camera.height must be positive, got " + std::to_string(ortho_height));
}

double camera::focal_pixels(int height) const {
    if (projection == projection_kind::orthographic) return height / ortho_height;
    return 0.5 * height / std::tan(0.5 * fov_y_degrees * pi / 180.0);
}

v3 camera::project(const v3& view, int width, int height) const {
    return project(view, width, height, focal_pixels(height));
}

v3 camera::project(const v3& view, int width, int height, double f) const {
    // The principal point is the centre of pixel (W/2, H/2), not a pixel corner: geometry symmetric about the
    // view axis (x = 0) then lands on pixel centres rather than on the boundaries between pixels, where
    // floor() in float32 (GL) and in double (here) could choose different pixels.
    const double cx = 0.5 * width + 0.5, cy = 0.5 * height + 0.5;
    if (projection == projection_kind::orthographic) return {cx + f * view.x, cy + f * view.y, view.z};
    return {cx + f * view.x / view.z, cy + f * view.y / view.z, view.z};
}

v3 camera::snap_to_pixel(const v3& view, int width, int height) const {
    return snap_to_pixel(view, width, height, focal_pixels(height));
}

v3 camera::snap_to_pixel(const v3& view, int width, int height, double f) const {
    if (projection == projection_kind::perspective && !(view.z > 0.0)) return view;
    const v3 w = project(view, width, height, f);
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || std::fabs(w.x) > 1e15 || std::fabs(w.y) > 1e15) return view;
    const double cx = 0.5 * width + 0.5, cy = 0.5 * height + 0.5;
    const double px = std::floor(w.x) + 0.5, py = std::floor(w.y) + 0.5;
    const double scale = projection == projection_kind::perspective ? view.z / f : 1.0 / f;
    return {(px - cx) * scale, (py - cy) * scale, view.z};
}

std::array<double, 16> camera::gl_projection(int width, int height) const {
    const double aspect = double(width) / height;
    if (projection == projection_kind::perspective) {
        const double f = 1.0 / std::tan(0.5 * fov_y_degrees * pi / 180.0);
        return {f / aspect,
                0,
                -1.0 / width,
                0,  //
                0,
                f,
                1.0 / height,
                0,  //
                0,
                0,
                (far + near) / (near - far),
                2 * far * near / (near - far),
                0,
                0,
                -1,
                0};
    }
    const double half = 0.5 * ortho_height;
    return {1 / (half * aspect),
            0,
            0,
            1.0 / width,  //
            0,
            1 / half,
            0,
            -1.0 / height,  //
            0,
            0,
            -2 / (far - near),
            -(far + near) / (far - near),
            0,
            0,
            0,
            1};
}

std::array<float, 4> camera::clip(const v3& view, int width, int height) const {
    return clip(view, gl_projection(width, height));
}

std::array<float, 4> camera::clip(const v3& view, const std::array<double, 16>& m) {
    const double eye[4] = {view.x, -view.y, -view.z, 1.0};
    std::array<float, 4> out{};
    for (int r = 0; r < 4; ++r)
        out[r] = static_cast<float>(m[4 * r] * eye[0] + m[4 * r + 1] * eye[1] + m[4 * r + 2] * eye[2] +
                                    m[4 * r + 3] * eye[3]);
    return out;
}

double camera::window_z(const v3& view, int width, int height) const {
    return window_z(view, gl_projection(width, height));
}

double camera::window_z(const v3& view, const std::array<double, 16>& m) {
    const double z_clip = m[10] * -view.z + m[11], w_clip = m[14] * -view.z + m[15];
    return 0.5 * (z_clip / w_clip) + 0.5;
}

v3 camera::to_camera(const v3& view) const {
    if (projection == projection_kind::orthographic) return {0.0, 0.0, -1.0};
    return (-view).normalized();
}

std::vector<clip_plane> view_volume(const camera& cam, int width, int height, double guard) {
    const double f = cam.focal_pixels(height);
    const double half_w = 0.5 * width + 0.5 + guard, half_h = 0.5 * height + 0.5 + guard;
    std::vector<clip_plane> planes = {{0, 0, 1, -cam.near}, {0, 0, -1, cam.far}};
    if (cam.projection == projection_kind::perspective) {
        // W/2 + f x/z >= -guard  <=>  f x + (W/2 + guard) z >= 0 for z > 0, and likewise for the other sides.
        planes.push_back({f, 0, half_w, 0});
        planes.push_back({-f, 0, half_w, 0});
        planes.push_back({0, f, half_h, 0});
        planes.push_back({0, -f, half_h, 0});
    } else {
        planes.push_back({f, 0, 0, half_w});
        planes.push_back({-f, 0, 0, half_w});
        planes.push_back({0, f, 0, half_h});
        planes.push_back({0, -f, 0, half_h});
    }
    return planes;
}

}  // namespace cpu_renderer
