// The module reports._oracle_kernel: the geometric oracle's per-sample passes (reports/kernel, free of Python
// headers) for reports/geometry_oracle.py. Arrays cross as numpy arrays; shapes are checked here, ids and boxes
// by the kernel (std::invalid_argument becomes ValueError); the GIL is released while it runs.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernel/oracle_kernel.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using corners_in = nb::ndarray<const double, nb::shape<-1, 3, 2>, nb::c_contig, nb::device::cpu>;
using boxes_in = nb::ndarray<const std::int32_t, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;
using ids_in = nb::ndarray<const std::int64_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;
using pixel_out = nb::ndarray<std::int32_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>;

template <typename T>
nb::ndarray<nb::numpy, T> owned_array(std::vector<T> values, std::initializer_list<std::size_t> shape) {
    auto* heap = new std::vector<T>(std::move(values));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::ndarray<nb::numpy, T>(heap->data(), shape.size(), shape.begin(), owner);
}

geometry_oracle::triangle_boxes boxes_of(const corners_in& corners, const boxes_in& lo, const boxes_in& hi) {
    if (lo.shape(0) != corners.shape(0) || hi.shape(0) != corners.shape(0))
        throw std::invalid_argument("lo and hi need one box per triangle: " + std::to_string(corners.shape(0)) +
                                    " triangles, " + std::to_string(lo.shape(0)) + " and " +
                                    std::to_string(hi.shape(0)) + " boxes");
    return {corners.data(), lo.data(), hi.data(), corners.shape(0)};
}

void check_per_triangle(std::size_t size, std::size_t triangles, const char* name) {
    if (size != triangles)
        throw std::invalid_argument(std::string(name) + " needs one value per triangle: " + std::to_string(size) +
                                    " for " + std::to_string(triangles));
}

}  // namespace

NB_MODULE(_oracle_kernel, m) {
    m.doc() = "The geometric oracle's per-sample passes (coverage and edge distances), in C++.";

    m.def("exact_orientation_sign", &geometry_oracle::exact_orientation_sign, "ax"_a, "ay"_a, "bx"_a, "by"_a, "px"_a,
          "py"_a, "The exact sign of (b - a) x (p - a): 1, 0 or -1.");

    m.def(
        "coverage",
        [](const corners_in& corners, const boxes_in& lo, const boxes_in& hi, const ids_in& ids,
           const nb::ndarray<const std::uint8_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& exact_float,
           const nb::ndarray<const std::int8_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& orientation, int width,
           int height) {
            const geometry_oracle::triangle_boxes triangles = boxes_of(corners, lo, hi);
            check_per_triangle(exact_float.shape(0), triangles.count, "exact_float");
            check_per_triangle(orientation.shape(0), triangles.count, "orientation");
            geometry_oracle::coverage_samples samples;
            {
                nb::gil_scoped_release released;
                samples = geometry_oracle::coverage(triangles, ids.data(), ids.shape(0), exact_float.data(),
                                                    orientation.data(), width, height);
            }
            const std::size_t inside = samples.inside_flat.size(), ties = samples.tie_x.size();
            return std::make_tuple(owned_array(std::move(samples.inside_flat), {inside}),
                                   owned_array(std::move(samples.inside_primitive), {inside}),
                                   owned_array(std::move(samples.inside_values), {inside, 3}),
                                   owned_array(std::move(samples.tie_x), {ties}),
                                   owned_array(std::move(samples.tie_y), {ties}),
                                   owned_array(std::move(samples.tie_primitive), {ties}),
                                   owned_array(std::move(samples.tie_on), {ties, 3}));
        },
        "corners"_a, "lo"_a, "hi"_a, "ids"_a, "exact_float"_a, "orientation"_a, "width"_a, "height"_a,
        "Samples inside triangles `ids` and on their boundaries, over their boxes lo..hi: (inside_flat,\n"
        "inside_primitive, inside_values [N, 3], tie_x, tie_y, tie_primitive, tie_on [M, 3] as uint8).");

    m.def(
        "nearest_edges",
        [](const corners_in& corners, const boxes_in& lo, const boxes_in& hi, const ids_in& ids, double radius,
           std::int64_t large_box, int width, int height, const ids_in& tie_flat,
           const nb::ndarray<const std::int32_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& tie_primitive) {
            const geometry_oracle::triangle_boxes triangles = boxes_of(corners, lo, hi);
            if (tie_flat.shape(0) != tie_primitive.shape(0))
                throw std::invalid_argument("tie_flat and tie_primitive differ in length");
            if (width <= 0 || height <= 0) throw std::invalid_argument("the image must have a positive size");
            const auto pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
            std::vector<double> best(pixels, std::numeric_limits<double>::infinity());
            std::vector<std::int32_t> nearest(pixels, -1);
            {
                nb::gil_scoped_release released;
                geometry_oracle::nearest_edges(triangles, ids.data(), ids.shape(0), radius, large_box, width, height,
                                               tie_flat.data(), tie_primitive.data(), tie_flat.shape(0), best.data(),
                                               nearest.data());
            }
            return std::make_tuple(owned_array(std::move(best), {pixels}), owned_array(std::move(nearest), {pixels}));
        },
        "corners"_a, "lo"_a, "hi"_a, "ids"_a, "radius"_a, "large_box"_a, "width"_a, "height"_a, "tie_flat"_a,
        "tie_primitive"_a,
        "Per sample (flat, H*W) the least distance within `radius` to an edge of triangles `ids` over their boxes\n"
        "(+inf beyond) and the highest id at it (-1); ties count at distance 0.");
    m.def(
        "shared_edges",
        [](const corners_in& corners,
           const nb::ndarray<const std::uint8_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& usable) {
            check_per_triangle(usable.shape(0), corners.shape(0), "usable");
            geometry_oracle::shared_edge_rows rows;
            {
                nb::gil_scoped_release released;
                rows = geometry_oracle::shared_edges(corners.data(), corners.shape(0), usable.data());
            }
            const std::size_t count = corners.shape(0), shared = rows.edges.size() / 4;
            return std::make_tuple(owned_array(std::move(rows.shared), {count, 3}),
                                   owned_array(std::move(rows.edges), {shared, 2, 2}));
        },
        "corners"_a, "usable"_a,
        "Edge k of each usable triangle (from corner k to k + 1) has the same endpoints, as bytes, as another usable\n"
        "triangle's edge: (shared [T, 3] as uint8, each shared edge once [S, 2, 2], endpoints in (x, y) order, in\n"
        "the order of its first row 3 t + k).");

    m.def(
        "accumulate",
        [](const ids_in& flat,
           const nb::ndarray<const std::int32_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& values, pixel_out count,
           std::optional<pixel_out> least, pixel_out greatest) {
            if (values.shape(0) != flat.shape(0)) throw std::invalid_argument("flat and values differ in length");
            if ((least && least->shape(0) != count.shape(0)) || greatest.shape(0) != count.shape(0))
                throw std::invalid_argument("count, least and greatest differ in length");
            nb::gil_scoped_release released;
            geometry_oracle::accumulate(flat.data(), values.data(), flat.shape(0), count.shape(0), count.data(),
                                        least ? least->data() : nullptr, greatest.data());
        },
        "flat"_a, "values"_a, "count"_a, "least"_a.none(), "greatest"_a,
        "In place, per pixel over the (flat, value) pairs: count += 1, least = min (None: not wanted),\n"
        "greatest = max.");

    m.def(
        "depth_order",
        [](const ids_in& flat, const nb::ndarray<const std::int32_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& ids,
           const nb::ndarray<const double, nb::shape<-1>, nb::c_contig, nb::device::cpu>& z,
           const nb::ndarray<const std::int32_t, nb::shape<-1>, nb::c_contig, nb::device::cpu>& inside_count,
           pixel_out front, nb::ndarray<double, nb::shape<-1>, nb::c_contig, nb::device::cpu> gap) {
            if (ids.shape(0) != flat.shape(0) || z.shape(0) != flat.shape(0))
                throw std::invalid_argument("flat, ids and z differ in length");
            if (front.shape(0) != inside_count.shape(0) || gap.shape(0) != inside_count.shape(0))
                throw std::invalid_argument("inside_count, front and gap differ in length");
            nb::gil_scoped_release released;
            geometry_oracle::depth_order(flat.data(), ids.data(), z.data(), flat.shape(0), inside_count.data(),
                                         inside_count.shape(0), front.data(), gap.data());
        },
        "flat"_a, "ids"_a, "z"_a, "inside_count"_a, "front"_a, "gap"_a,
        "In place: the nearest triangle per pixel (equal z: lowest id) into `front`, and the relative depth gap to\n"
        "the next where two or more contain the centre into `gap`.");
}
