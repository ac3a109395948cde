#include "interpolate.hpp"

namespace cpu_renderer {

color rounded(const fragment_attributes& a) {
    return {to_channel(a[varying::red]), to_channel(a[varying::green]), to_channel(a[varying::blue])};
}

fragment_attributes stored(const fragment_attributes& a) {
    const color c = rounded(a);
    fragment_attributes f = a;
    f[varying::red] = c.r;
    f[varying::green] = c.g;
    f[varying::blue] = c.b;
    return f;
}

}  // namespace cpu_renderer
