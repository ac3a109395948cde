// The output merger: the per-fragment operations after the fragment stage (GL spec 17.3), here the depth buffer
// test (17.3.6) and the write of depth; the image writes colour, primitive id and texture coordinates after it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "render_state.hpp"

namespace cpu_renderer {

// The lab's z-buffer (lab 5.1, question 6), optionally with GL's 24-bit keys beside it.
class depth_buffer {
public:
    // +inf everywhere to start with (the lab's initial depth).
    void allocate(std::size_t pixels) { depth_.assign(pixels, inf); }
    bool empty() const { return depth_.empty(); }
    float* data() { return depth_.data(); }
    const float* data() const { return depth_.data(); }

    // What is tested: `window_z` keeps the window z of GL (tested 0 <= z < zbuffer); `unorm24` compares 24-bit
    // quantized keys (for view z the key quantizes z / (z + far), as the GL reference writes it), starting
    // afresh at 2^24. The buffer keeps the unquantized value for reports.
    void set_model(depth_mode mode, depth_format format, double far);

    // The depth test, writing the depth where it passes: the lab's 0 < z < zbuffer(u) (view z) or GL's
    // 0 <= z < zbuffer (window z); equal depths keep the first fragment, like GL_LESS. The depth is stored as
    // float, as in the lab.
    bool test_and_write(std::size_t i, double z) {
        const float zf = static_cast<float>(z);
        const bool in_range = mode_ == depth_mode::view_z ? z > 0.0 : z >= 0.0;
        if (!in_range) return false;
        if (key_.empty()) {
            if (!(zf < depth_[i])) return false;
        } else {
            const std::uint32_t key = depth_key(z);
            if (!(key < key_[i])) return false;
            key_[i] = key;
        }
        depth_[i] = zf;
        return true;
    }

private:
    static constexpr float inf = std::numeric_limits<float>::infinity();
    std::uint32_t depth_key(double z) const {
        double d = mode_ == depth_mode::view_z ? z / (z + far_) : z;
        d = d < 0.0 ? 0.0 : (d > 1.0 ? 1.0 : d);
        return static_cast<std::uint32_t>(d * 16777215.0 + 0.5);
    }

    std::vector<float> depth_;
    std::vector<std::uint32_t> key_;  // the 24-bit keys, when the format is unorm24 (+inf: 2^24)
    depth_mode mode_ = depth_mode::view_z;
    double far_ = 1.0;
};

}  // namespace cpu_renderer
