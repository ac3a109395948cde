// Header-only vector types of the lab: p2d (an integer pixel position) and v3 (a point or vector in 3D).
#pragma once

#include <cmath>

namespace cpu_renderer {

// p2d: two integers indexing a pixel (x right, y down, (0, 0) the top-left pixel), as in the lab (2.2.1).
struct p2d {
    int x = 0;
    int y = 0;

    constexpr p2d() = default;
    constexpr p2d(int x_, int y_) : x(x_), y(y_) {}

    constexpr p2d operator+(const p2d& o) const { return {x + o.x, y + o.y}; }
    constexpr p2d operator-(const p2d& o) const { return {x - o.x, y - o.y}; }
    constexpr bool operator==(const p2d& o) const { return x == o.x && y == o.y; }
    constexpr bool operator!=(const p2d& o) const { return !(*this == o); }
};

constexpr p2d operator*(int s, const p2d& u) {
    return {s * u.x, s * u.y};
}

// v3: three doubles with the vector operations the lab's shading and projection need (2.2.2).
struct v3 {
    double x = 0.0;
    double y = 0.0;
    double z = 0.0;

    constexpr v3() = default;
    constexpr v3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}

    constexpr v3 operator+(const v3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr v3 operator-(const v3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr v3 operator-() const { return {-x, -y, -z}; }
    constexpr v3 operator*(double s) const { return {x * s, y * s, z * s}; }
    constexpr v3 operator/(double s) const { return {x / s, y / s, z / s}; }
    v3& operator+=(const v3& o) { return *this = *this + o; }
    v3& operator-=(const v3& o) { return *this = *this - o; }
    v3& operator*=(double s) { return *this = *this * s; }

    constexpr double dot(const v3& o) const { return x * o.x + y * o.y + z * o.z; }
    constexpr v3 cross(const v3& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }
    double norm() const { return std::sqrt(dot(*this)); }
    // The zero vector has no direction: it stays zero rather than becoming NaN.
    v3 normalized() const {
        const double n = norm();
        return n > 0.0 ? *this / n : v3{};
    }
};

constexpr v3 operator*(double s, const v3& v) {
    return v * s;
}

}  // namespace cpu_renderer
