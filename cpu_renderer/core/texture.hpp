// texture: an RGB image sampled at (u, v) as OpenGL samples a 2D texture without mipmaps: v = 0 at the image's
// bottom row (GL's first row), nearest or bilinear filtering, repeat or clamp-to-edge wrapping.
#pragma once

#include <cstdint>
#include <vector>

#include "color.hpp"
#include "image.hpp"

namespace cpu_renderer {

enum class texture_filter { nearest, linear };  // GL_NEAREST, GL_LINEAR
enum class texture_wrap { repeat, clamp_to_edge };
// How a sample is computed: the GL specification's formulas in double (the lab's way: exact weights, the result
// rounded once), or llvmpipe's 8-bit fixed-point sampler (coordinates rounded to 1/256 texel, 8-bit weights,
// each lerp rounded), which the half-space (gl-exact) mode uses.
enum class texture_arithmetic { exact, llvmpipe };

class texture {
public:
    texture(const image& source, texture_filter filter, texture_wrap wrap);

    int width() const { return width_; }
    int height() const { return height_; }
    texture_filter filter() const { return filter_; }
    texture_wrap wrap() const { return wrap_; }

    color sample(double u, double v, texture_arithmetic arithmetic) const;
    // GL's texel (i, j): column i, row j counted from the bottom; indices already wrapped.
    color texel(int i, int j) const {
        const std::uint8_t* p = &texels_[3 * (static_cast<std::size_t>(height_ - 1 - j) * width_ + i)];
        return {p[0], p[1], p[2]};
    }

private:
    color sample_exact(double u, double v) const;
    color sample_llvmpipe(float u, float v) const;
    int wrap_index(long long i, int size) const;

    int width_, height_;
    texture_filter filter_;
    texture_wrap wrap_;
    std::vector<std::uint8_t> texels_;  // row 0 at the top, as the image
};

}  // namespace cpu_renderer
