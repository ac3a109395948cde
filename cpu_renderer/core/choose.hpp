// A run-time choice made a compile-time constant, for code specialised once per draw.
#pragma once

#include <type_traits>
#include <utility>

namespace cpu_renderer {

// next(std::true_type) or next(std::false_type) as value is.
template <typename Next>
void choose(bool value, Next&& next) {
    if (value)
        std::forward<Next>(next)(std::true_type{});
    else
        std::forward<Next>(next)(std::false_type{});
}

}  // namespace cpu_renderer
