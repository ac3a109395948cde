#include "output_merge.hpp"

namespace cpu_renderer {

void depth_buffer::set_model(depth_mode mode, depth_format format, double far) {
    mode_ = mode;
    far_ = far;
    if (format == depth_format::unorm24 && !depth_.empty())
        key_.assign(depth_.size(), std::uint32_t{1} << 24);
    else
        key_.clear();
}

}  // namespace cpu_renderer
