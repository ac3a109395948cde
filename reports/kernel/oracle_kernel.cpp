#include "oracle_kernel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace geometry_oracle {

namespace {

void check_ids(const triangle_boxes& triangles, const std::int64_t* ids, std::size_t id_count, int width, int height) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("the image must have a positive size");
    for (std::size_t i = 0; i < id_count; ++i) {
        const std::int64_t t = ids[i];
        if (t < 0 || static_cast<std::size_t>(t) >= triangles.count)
            throw std::invalid_argument("triangle id " + std::to_string(t) + " is not one of the " +
                                        std::to_string(triangles.count) + " triangles");
        const std::int32_t x0 = triangles.lo[2 * t], y0 = triangles.lo[2 * t + 1];
        const std::int32_t x1 = triangles.hi[2 * t], y1 = triangles.hi[2 * t + 1];
        if (x0 <= x1 && y0 <= y1 && (x0 < 0 || y0 < 0 || x1 >= width || y1 >= height))
            throw std::invalid_argument("the box of triangle " + std::to_string(t) + " leaves the " +
                                        std::to_string(width) + "x" + std::to_string(height) + " image");
    }
}

// Shewchuk's bound on the rounding error of a float64 orientation determinant (the Python module's
// _ORIENT_BOUND): a value farther from zero than this times the sum of the absolute products has the exact sign.
constexpr double orient_bound = 4.0 * 0x1p-53;
// Squares of distances within this relative amount of the least may hold the least hypot; below `tiny`, squares
// lose relative precision to underflow and all count as equal (the Python module's _CLOSE and _TINY).
constexpr double close_enough = 1e-12;
constexpr double tiny = 1e-290;

struct two_terms {
    double high, low;  // high + low exactly
};

two_terms exact_difference(double a, double b) {  // Knuth's two-sum of a and -b
    const double s = a - b;
    const double bv = s - a;
    return {s, (a - (s - bv)) + (-b - bv)};
}

// Appends the exact products of (a.high + a.low) and (b.high + b.low), times `sign`, as eight doubles.
void append_product(const two_terms& a, const two_terms& b, double sign, std::array<double, 16>& terms, int& n) {
    for (double x : {a.high, a.low}) {
        for (double y : {b.high, b.low}) {
            const double p = x * y;
            terms[n++] = sign * p;
            terms[n++] = sign * std::fma(x, y, -p);  // the product's rounding error, exactly
        }
    }
}

double edge_value(const double* a, const double* b, double px, double py, double& left, double& right) {
    const double abx = b[0] - a[0], aby = b[1] - a[1];
    left = abx * (py - a[1]);
    right = aby * (px - a[0]);
    return left - right;
}

struct closest {
    double square;  // float64 square of the offset from the nearest point of an edge
    double dx, dy;
};

closest segment_offset(const double* a, const double* b, double px, double py) {
    const double abx = b[0] - a[0], aby = b[1] - a[1];
    const double length2 = abx * abx + aby * aby;
    double t = (px - a[0]) * abx + (py - a[1]) * aby;
    t = length2 > 0 ? t / length2 : 0.0;
    t = std::min(std::max(t, 0.0), 1.0);
    const double dx = px - (a[0] + t * abx);
    const double dy = py - (a[1] + t * aby);
    double square = dx * dx;
    square += dy * dy;
    return {square, dx, dy};
}

void offer(double distance, std::int32_t id, std::int64_t flat, double* best, std::int32_t* nearest) {
    if (distance < best[flat]) {
        best[flat] = distance;
        nearest[flat] = id;
    } else if (distance == best[flat] && id > nearest[flat]) {
        nearest[flat] = id;  // equal distances: the highest id
    }
}

// Whether a float64 square of an offset exceeds `distance` squared beyond rounding: its hypot then exceeds
// `distance` (squares and hypot are within 1e-15 of the exact values), so it can neither beat nor tie it.
bool beyond(double square, double distance) {
    return square > distance * distance * (1.0 + close_enough) + tiny;
}

double near_limit(double radius) {
    return radius * radius * (1.0 + close_enough) + tiny;
}

}  // namespace

int exact_orientation_sign(double ax, double ay, double bx, double by, double px, double py) {
    // (bx - ax)(py - ay) - (by - ay)(px - ax) as 16 doubles summing to it exactly, then summed exactly into
    // non-overlapping partials (Shewchuk's grow-expansion, as Python's math.fsum): the largest one has the sign.
    std::array<double, 16> terms{};
    int n = 0;
    append_product(exact_difference(bx, ax), exact_difference(py, ay), 1.0, terms, n);
    append_product(exact_difference(by, ay), exact_difference(px, ax), -1.0, terms, n);
    std::array<double, 17> partials{};
    int used = 0;
    for (double x : terms) {
        int kept = 0;
        for (int i = 0; i < used; ++i) {
            double y = partials[i];
            if (std::fabs(x) < std::fabs(y)) std::swap(x, y);
            const double high = x + y;
            const double low = y - (high - x);
            if (low != 0.0) partials[kept++] = low;
            x = high;
        }
        partials[kept++] = x;
        used = kept;
    }
    for (int i = used - 1; i >= 0; --i)
        if (partials[i] != 0.0) return partials[i] > 0 ? 1 : -1;
    return 0;
}

coverage_samples coverage(const triangle_boxes& triangles, const std::int64_t* ids, std::size_t id_count,
                          const std::uint8_t* exact_float, const std::int8_t* orientation, int width, int height) {
    check_ids(triangles, ids, id_count, width, height);
    coverage_samples out;
    for (std::size_t i = 0; i < id_count; ++i) {
        const std::int64_t t = ids[i];
        const double* c = triangles.corners + 6 * t;
        const double o = orientation[t];
        const bool exact = exact_float[t] != 0;
        const std::int32_t x0 = triangles.lo[2 * t], y0 = triangles.lo[2 * t + 1];
        const std::int32_t x1 = triangles.hi[2 * t], y1 = triangles.hi[2 * t + 1];
        for (std::int32_t y = y0; y <= y1; ++y) {
            for (std::int32_t x = x0; x <= x1; ++x) {
                const double px = x, py = y;
                double value[3], sign[3];
                for (int k = 0; k < 3; ++k) {
                    const double* a = c + 2 * k;
                    const double* b = c + 2 * ((k + 1) % 3);
                    double left, right;
                    value[k] = edge_value(a, b, px, py, left, right);
                    sign[k] = value[k] * o;
                    if (!exact && std::fabs(value[k]) <= orient_bound * (std::fabs(left) + std::fabs(right)))
                        sign[k] = exact_orientation_sign(a[0], a[1], b[0], b[1], px, py) * o;
                }
                const double least = std::min(std::min(sign[0], sign[1]), sign[2]);
                if (least > 0) {
                    out.inside_flat.push_back(std::int64_t(y) * width + x);
                    out.inside_primitive.push_back(static_cast<std::int32_t>(t));
                    out.inside_values.insert(out.inside_values.end(), {value[0], value[1], value[2]});
                } else if (least == 0) {
                    out.tie_x.push_back(x);
                    out.tie_y.push_back(y);
                    out.tie_primitive.push_back(static_cast<std::int32_t>(t));
                    for (int k = 0; k < 3; ++k) out.tie_on.push_back(sign[k] == 0 ? 1 : 0);
                }
            }
        }
    }
    return out;
}

void nearest_edges(const triangle_boxes& triangles, const std::int64_t* ids, std::size_t id_count, double radius,
                   std::int64_t large_box, int width, int height, const std::int64_t* tie_flat,
                   const std::int32_t* tie_primitive, std::size_t tie_count, double* best, std::int32_t* nearest) {
    check_ids(triangles, ids, id_count, width, height);
    if (!(radius >= 0 && std::isfinite(radius))) throw std::invalid_argument("the radius must be finite and >= 0");
    const std::int64_t pixels = std::int64_t(width) * height;
    for (std::size_t i = 0; i < tie_count; ++i)
        if (tie_flat[i] < 0 || tie_flat[i] >= pixels)
            throw std::invalid_argument("tie sample " + std::to_string(tie_flat[i]) + " is outside the image");
    const double limit = near_limit(radius);
    const double reach = radius + 1.0;  // a band wider than the radius by a pixel: a superset of the samples
    std::vector<std::int64_t> small;    // boxes visited whole, after the large ones' bands
    for (std::size_t i = 0; i < id_count; ++i) {
        const std::int64_t t = ids[i];
        const auto id = static_cast<std::int32_t>(t);
        const double* c = triangles.corners + 6 * t;
        const std::int32_t x0 = triangles.lo[2 * t], y0 = triangles.lo[2 * t + 1];
        const std::int32_t x1 = triangles.hi[2 * t], y1 = triangles.hi[2 * t + 1];
        if (x0 > x1 || y0 > y1) continue;
        const std::int64_t samples = (std::int64_t(x1) - x0 + 1) * (std::int64_t(y1) - y0 + 1);
        if (samples <= large_box) {
            small.push_back(t);
            continue;
        }
        // A large box: only the samples near each edge, row by row.
        for (int k = 0; k < 3; ++k) {
            const double* a = c + 2 * k;
            const double* b = c + 2 * ((k + 1) % 3);
            const double row_lo = std::max<double>(y0, std::ceil(std::min(a[1], b[1]) - reach));
            const double row_hi = std::min<double>(y1, std::floor(std::max(a[1], b[1]) + reach));
            const double dy = b[1] - a[1];
            for (double row = row_lo; row <= row_hi; row += 1.0) {
                const double s0 = dy == 0 ? 0.0 : std::min(std::max((row - reach - a[1]) / dy, 0.0), 1.0);
                const double s1 = dy == 0 ? 1.0 : std::min(std::max((row + reach - a[1]) / dy, 0.0), 1.0);
                const double xa = a[0] + s0 * (b[0] - a[0]), xb = a[0] + s1 * (b[0] - a[0]);
                const double column_lo = std::max<double>(x0, std::ceil(std::min(xa, xb) - reach));
                const double column_hi = std::min<double>(x1, std::floor(std::max(xa, xb) + reach));
                const auto y = static_cast<std::int64_t>(row);
                for (double column = column_lo; column <= column_hi; column += 1.0) {
                    const closest e = segment_offset(a, b, column, row);
                    const std::int64_t flat = y * width + static_cast<std::int64_t>(column);
                    if (!(e.square <= limit) || beyond(e.square, best[flat])) continue;
                    const double distance = std::hypot(e.dx, e.dy);
                    if (distance <= radius) offer(distance, id, flat, best, nearest);
                }
            }
        }
    }
    for (std::size_t i = 0; i < tie_count; ++i) offer(0.0, tie_primitive[i], tie_flat[i], best, nearest);
    // Small boxes: first the samples within each triangle's own box (the nearest ones), which bounds every
    // sample's least distance; then the rest of the widened box, skipping a sample whose distance to the
    // triangle's box (a lower bound of its distance to the edges) exceeds that bound.
    for (int pass = 0; pass < 2; ++pass) {
        for (const std::int64_t t : small) {
            const auto id = static_cast<std::int32_t>(t);
            const double* c = triangles.corners + 6 * t;
            const double min_x = std::min({c[0], c[2], c[4]}), max_x = std::max({c[0], c[2], c[4]});
            const double min_y = std::min({c[1], c[3], c[5]}), max_y = std::max({c[1], c[3], c[5]});
            const double slack = 1e-9 * (1.0 + std::fabs(min_x) + std::fabs(max_x) + std::fabs(min_y) +
                                         std::fabs(max_y) + width + height);
            for (std::int32_t y = triangles.lo[2 * t + 1]; y <= triangles.hi[2 * t + 1]; ++y) {
                for (std::int32_t x = triangles.lo[2 * t]; x <= triangles.hi[2 * t]; ++x) {
                    const double gap = std::max(std::max(min_x - x, x - max_x), std::max(min_y - y, y - max_y));
                    const std::int64_t flat = std::int64_t(y) * width + x;
                    if ((gap > 0) != (pass == 1) || (pass == 1 && gap > best[flat] + slack)) continue;
                    closest edge[3];
                    double least = std::numeric_limits<double>::infinity();
                    for (int k = 0; k < 3; ++k) {
                        edge[k] = segment_offset(c + 2 * k, c + 2 * ((k + 1) % 3), x, y);
                        least = std::min(least, edge[k].square);
                    }
                    if (!(least <= limit) || beyond(least, best[flat])) continue;
                    // hypot only where the square is within rounding of the least (the same least hypot).
                    const double bound = least * (1.0 + close_enough) + tiny;
                    double distance = std::numeric_limits<double>::infinity();
                    for (const closest& e : edge)
                        if (e.square <= bound) distance = std::min(distance, std::hypot(e.dx, e.dy));
                    if (distance <= radius) offer(distance, id, flat, best, nearest);
                }
            }
        }
    }
}

namespace {

// SplitMix64's finaliser: every bit of the word reaches every bit of the hash.
std::uint64_t mix(std::uint64_t word) {
    word = (word ^ (word >> 30)) * 0xBF58476D1CE4E5B9ULL;
    word = (word ^ (word >> 27)) * 0x94D049BB133111EBULL;
    return word ^ (word >> 31);
}

}  // namespace

shared_edge_rows shared_edges(const double* corners, std::size_t count, const std::uint8_t* usable) {
    using edge_key = std::array<std::uint64_t, 4>;  // the bits of (first x, first y, second x, second y)
    std::vector<edge_key> keys(3 * count);
    std::vector<std::uint64_t> hashes(3 * count);
    std::size_t rows = 0;
    for (std::size_t t = 0; t < count; ++t) {
        if (!usable[t]) continue;
        for (std::size_t k = 0; k < 3; ++k) {
            const double* a = corners + 6 * t + 2 * k;
            const double* b = corners + 6 * t + 2 * ((k + 1) % 3);
            const bool swap = a[0] > b[0] || (a[0] == b[0] && a[1] > b[1]);
            const double* first = swap ? b : a;
            const double* second = swap ? a : b;
            const double values[4] = {first[0], first[1], second[0], second[1]};
            std::uint64_t hash = 0;
            for (std::size_t i = 0; i < 4; ++i) {
                std::memcpy(&keys[3 * t + k][i], &values[i], sizeof(double));
                hash = mix(hash ^ keys[3 * t + k][i]);
            }
            hashes[3 * t + k] = hash;
            ++rows;
        }
    }
    // An open-addressing table (linear probing, at most half full) of the keys, each slot the first row with its
    // key and how many rows have it; rows are inserted in ascending order, so a slot's row is its key's first.
    std::size_t capacity = 1;
    while (capacity < 2 * rows) capacity <<= 1;
    const std::size_t mask = capacity - 1;
    std::vector<std::int64_t> slot_row(capacity, -1);
    std::vector<std::int32_t> slot_count(capacity, 0);
    std::vector<std::size_t> row_slot(3 * count, 0);
    for (std::size_t t = 0; t < count; ++t) {
        if (!usable[t]) continue;
        for (std::size_t row = 3 * t; row < 3 * t + 3; ++row) {
            std::size_t slot = hashes[row] & mask;
            while (slot_row[slot] >= 0 && keys[static_cast<std::size_t>(slot_row[slot])] != keys[row])
                slot = (slot + 1) & mask;
            if (slot_row[slot] < 0) slot_row[slot] = static_cast<std::int64_t>(row);
            ++slot_count[slot];
            row_slot[row] = slot;
        }
    }
    shared_edge_rows out;
    out.shared.assign(3 * count, 0);
    for (std::size_t t = 0; t < count; ++t) {
        if (!usable[t]) continue;
        for (std::size_t row = 3 * t; row < 3 * t + 3; ++row) {
            const std::size_t slot = row_slot[row];
            if (slot_count[slot] < 2) continue;
            out.shared[row] = 1;
            if (slot_row[slot] != static_cast<std::int64_t>(row)) continue;
            for (std::size_t i = 0; i < 4; ++i) {
                double value;
                std::memcpy(&value, &keys[row][i], sizeof(double));
                out.edges.push_back(value);
            }
        }
    }
    return out;
}

void accumulate(const std::int64_t* flat, const std::int32_t* values, std::size_t n, std::size_t pixels,
                std::int32_t* count, std::int32_t* least, std::int32_t* greatest) {
    for (std::size_t i = 0; i < n; ++i)
        if (flat[i] < 0 || static_cast<std::size_t>(flat[i]) >= pixels)
            throw std::invalid_argument("sample " + std::to_string(flat[i]) + " is not one of the " +
                                        std::to_string(pixels) + " pixels");
    for (std::size_t i = 0; i < n; ++i) {
        const auto p = static_cast<std::size_t>(flat[i]);
        count[p] += 1;
        if (least != nullptr) least[p] = std::min(least[p], values[i]);
        greatest[p] = std::max(greatest[p], values[i]);
    }
}

namespace {

// numpy's minimum: NaN when either is.
double nan_min(double a, double b) {
    return std::isnan(a) || std::isnan(b) ? std::numeric_limits<double>::quiet_NaN() : std::min(a, b);
}

}  // namespace

void depth_order(const std::int64_t* flat, const std::int32_t* ids, const double* z, std::size_t n,
                 const std::int32_t* inside_count, std::size_t pixels, std::int32_t* front, double* gap) {
    for (std::size_t i = 0; i < n; ++i)
        if (flat[i] < 0 || static_cast<std::size_t>(flat[i]) >= pixels)
            throw std::invalid_argument("sample " + std::to_string(flat[i]) + " is not one of the " +
                                        std::to_string(pixels) + " pixels");
    constexpr double inf = std::numeric_limits<double>::infinity();
    std::vector<double> nearest_z(pixels, inf), next_z(pixels, inf);
    std::vector<std::int32_t> first(pixels, std::numeric_limits<std::int32_t>::max());
    std::vector<std::uint8_t> seen(pixels, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const auto p = static_cast<std::size_t>(flat[i]);
        nearest_z[p] = nan_min(nearest_z[p], z[i]);
        seen[p] = 1;
    }
    for (std::size_t i = 0; i < n; ++i) {
        const auto p = static_cast<std::size_t>(flat[i]);
        if (z[i] == nearest_z[p]) first[p] = std::min(first[p], ids[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
        const auto p = static_cast<std::size_t>(flat[i]);
        if (ids[i] != first[p]) next_z[p] = nan_min(next_z[p], z[i]);
    }
    for (std::size_t p = 0; p < pixels; ++p) {
        if (!seen[p]) continue;
        front[p] = first[p];
        if (inside_count[p] > 1) {
            const double magnitude = std::abs(nearest_z[p]);
            const double floor = std::isnan(magnitude) ? magnitude : std::max(magnitude, 1e-300);
            gap[p] = (next_z[p] - nearest_z[p]) / floor;
        }
    }
}

}  // namespace geometry_oracle
