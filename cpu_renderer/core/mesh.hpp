// mesh: a triangulated surface read from ASCII OFF, with the lab's helpers (lab 2.2.9, 5.4).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "color.hpp"
#include "math.hpp"

namespace cpu_renderer {

// The largest absolute coordinate (and normal component) an OFF file may give: the scene loader's MAX_WORLD
// (scenes/loader.py), small enough that squaring it stays finite in float32 on the GL side.
constexpr double max_world_coordinate = 1e18;

// Geomview's colour of an uncoloured face in a file where other faces have one: grey, R = G = B = 0.666.
constexpr color geomview_default_face_color{170, 170, 170};

class mesh {
public:
    // Reads ASCII OFF (also COFF, NOFF, CNOFF): a UTF-8 byte order mark, '#' comments, blank lines, CRLF, any
    // spacing, the counts on the header line or after it. Coordinates and normals are finite decimal numbers
    // within +-max_world_coordinate. Polygons are fanned into triangles that keep the polygon's colour when the
    // face line has one; where only some faces have one, the others get Geomview's default grey. Errors name the
    // file and line (std::invalid_argument); an unreadable file, or one too big for memory, is a file_error.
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
