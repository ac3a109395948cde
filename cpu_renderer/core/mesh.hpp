// mesh: a triangulated surface read from ASCII OFF, with the lab's helpers (lab 2.2.9, 5.4).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "color.hpp"
#include "math.hpp"

namespace cpu_renderer {

class mesh {
public:
    // Reads ASCII OFF (also COFF, NOFF, CNOFF): '#' comments, blank lines, CRLF, any spacing, the counts on the
    // header line or after it. Polygons are fanned into triangles that keep the polygon's colour when the face
    // line has one. Errors name the file and line (std::invalid_argument); an unreadable file is a file_error.
    void load_off(const std::string& path);
    static mesh parse_off(const std::string& contents, const std::string& source_name);

    // Area-weighted vertex normals: each face adds its unnormalised cross product to its three vertices.
    // A vertex of zero total area (unreferenced, or only on degenerate faces) keeps the zero normal.
    void compute_normal();
    void fill_color(const color& c);
    // Centres the bounding box on the origin and scales uniformly so that its largest side is `size`.
    void auto_scale(double size);

    std::vector<v3> vertices;
    std::vector<v3> normals;    // per vertex, empty until compute_normal (or given by NOFF)
    std::vector<color> colors;  // per vertex
    std::vector<std::array<std::int32_t, 3>> faces;
    std::vector<color> face_colors;         // per triangle, when the OFF face lines give colours; else empty
    std::vector<std::int32_t> face_source;  // per triangle: the index of the OFF polygon it was fanned from
};

}  // namespace cpu_renderer
