// image_drawable: an image the lab's 2D primitives are drawn into (lab 2.2.6, parts I and II), with the
// primitive-id buffer the cross-check needs to classify differences.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "algorithm.hpp"
#include "image.hpp"

namespace cpu_renderer {

// How a triangle with per-vertex colours is filled (lab 4.2).
enum class triangle_fill {
    flat,         // one colour (the first vertex's in batch calls)
    barycentric,  // direct barycentric coordinates from determinant ratios at each pixel
    incremental,  // two successive linear interpolations: along the edges, then along the column
};

class image_drawable : public image {
public:
    image_drawable(int width, int height);
    explicit image_drawable(int side) : image_drawable(side, side) {}

    // Question 1: a segment of one colour; question 2: its colour interpolated linearly by alpha.
    void line(const p2d& u0, const p2d& u1, const color& c);
    void line(const p2d& u0, const p2d& u1, const color& c0, const color& c1);

    // Question 3: a triangle filled by columns between its Bresenham edges.
    void triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c);
    // Question 4: per-vertex colours interpolated inside it. A zero-area triangle has no barycentric
    // coordinates (its determinant is 0), so it falls back to the incremental method.
    void triangle(const p2d& u0, const p2d& u1, const p2d& u2, const color& c0, const color& c1, const color& c2,
                  triangle_fill fill = triangle_fill::barycentric);

    // Batches for the renderer: xy holds n segments as (x0, y0, x1, y1), rgb n colour pairs.
    void lines(const std::int32_t* xy, const std::uint8_t* rgb, std::size_t n);
    // xy holds n triangles as (x0, y0, x1, y1, x2, y2), rgb n colour triples.
    void triangles(const std::int32_t* xy, const std::uint8_t* rgb, std::size_t n, triangle_fill fill);

    // Each primitive drawn takes the next id (0, 1, 2, ...): the buffer holds the id of the primitive that
    // last wrote each pixel, -1 where none did.
    std::int32_t* primitive_ids() { return primitive_id_.data(); }
    const std::int32_t* primitive_ids() const { return primitive_id_.data(); }
    std::int32_t next_primitive_id() const { return next_id_; }

private:
    pixel_window window() const { return {0, 0, width() - 1, height() - 1}; }
    void write(int x, int y, const color& c, std::int32_t id) {
        put(x, y, c);
        primitive_id_[static_cast<std::size_t>(y) * width() + x] = id;
    }

    std::vector<std::int32_t> primitive_id_;
    std::int32_t next_id_ = 0;
};

}  // namespace cpu_renderer
