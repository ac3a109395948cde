#include "mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "image.hpp"

namespace cpu_renderer {

namespace {

// The OFF text as numbered lines of whitespace-separated tokens, comments and blank lines skipped.
class off_lines {
public:
    off_lines(const std::string& text, std::string name) : text_(text), name_(std::move(name)) {
        if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;  // a UTF-8 byte order mark, as Geomview accepts
    }

    // The next line holding a token; false at the end of the file (the line number stays that of the last line
    // holding a token, which is what an error about a missing line names).
    bool next() {
        const int last = number_;
        while (pos_ < text_.size()) {
            const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
            std::string line = text_.substr(pos_, end - pos_);
            pos_ = end + 1;
            ++number_;
            const std::size_t hash = line.find('#');
            if (hash != std::string::npos) line.erase(hash);
            tokens_.clear();
            std::size_t i = 0;
            while (i < line.size()) {
                while (i < line.size() && is_space(line[i])) ++i;
                std::size_t j = i;
                while (j < line.size() && !is_space(line[j])) ++j;
                if (j > i) tokens_.push_back(line.substr(i, j - i));
                i = j;
            }
            if (!tokens_.empty()) return true;
        }
        tokens_.clear();
        number_ = last;
        return false;
    }

    const std::vector<std::string>& tokens() const { return tokens_; }
    int number() const { return number_; }

    [[noreturn]] void fail(const std::string& what) const {
        throw std::invalid_argument(name_ + ":" + std::to_string(number_) + ": " + what);
    }

    // A finite decimal number ([+-]digits[.digits][e[+-]digits]; no hex, no nan or inf).
    double real(std::size_t i, const char* what) const {
        const std::string& t = tokens_[i];
        if (!is_decimal(t)) {
            if (is_non_finite_word(t)) fail(std::string(what) + " is not finite: '" + printable(t) + "'");
            fail(std::string(what) + ": expected a number, got '" + printable(t) + "'");
        }
        const double v = std::strtod(t.c_str(), nullptr);
        if (!std::isfinite(v)) fail(std::string(what) + " is not finite: '" + printable(t) + "'");
        return v;
    }

    // A coordinate or normal component: a finite number within +-max_world_coordinate.
    double coordinate(std::size_t i, const char* what) const {
        const double v = real(i, what);
        if (std::fabs(v) > max_world_coordinate)
            fail(std::string(what) + " '" + printable(tokens_[i]) +
                 "' is out of range: coordinates must be within +-1e18 (as scene coordinates)");
        return v;
    }

    long long integer(std::size_t i, const char* what) const {
        const std::string& t = tokens_[i];
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(t.c_str(), &end, 10);
        if (!is_integer(t) || end != t.c_str() + t.size() || errno == ERANGE)
            fail(std::string(what) + ": expected an integer, got '" + printable(t) + "'");
        return v;
    }

    // [+-]digits, nothing else (strtoll alone would accept leading spaces and stop at a NUL byte).
    static bool is_integer(const std::string& t) {
        const std::size_t start = !t.empty() && (t[0] == '+' || t[0] == '-') ? 1 : 0;
        return t.size() > start && t.find_first_not_of("0123456789", start) == std::string::npos;
    }

private:
    static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

    static bool is_digit(char c) { return c >= '0' && c <= '9'; }

    // The decimal grammar both OFF readers accept (scenes/geometry.py has the same).
    static bool is_decimal(const std::string& t) {
        std::size_t i = 0, n = t.size();
        if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
        std::size_t digits = 0;
        while (i < n && is_digit(t[i])) ++i, ++digits;
        if (i < n && t[i] == '.') {
            ++i;
            while (i < n && is_digit(t[i])) ++i, ++digits;
        }
        if (digits == 0) return false;
        if (i < n && (t[i] == 'e' || t[i] == 'E')) {
            ++i;
            if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
            std::size_t exponent = 0;
            while (i < n && is_digit(t[i])) ++i, ++exponent;
            if (exponent == 0) return false;
        }
        return i == n;
    }

    static bool is_non_finite_word(const std::string& t) {
        std::string w;
        for (char c : t.substr(!t.empty() && (t[0] == '+' || t[0] == '-') ? 1 : 0))
            w += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return w == "nan" || w == "inf" || w == "infinity";
    }

    const std::string& text_;
    std::string name_;
    std::size_t pos_ = 0;
    int number_ = 0;
    std::vector<std::string> tokens_;
};

// A colour given as integers 0..255 or as reals 0..1 (both occur in COFF files); alpha, if any, must be a number
// and is ignored.
color parse_color(const off_lines& in, std::size_t first, std::size_t count) {
    if (count != 3 && count != 4) in.fail("expected a colour of 3 or 4 values, got " + std::to_string(count));
    double v[3];
    bool integral = true;
    for (int k = 0; k < 3; ++k) {
        v[k] = in.real(first + k, "colour channel");
        integral = integral && in.tokens()[first + k].find_first_of(".eE") == std::string::npos;
    }
    if (count == 4) in.real(first + 3, "colour alpha");  // read and checked, then ignored
    const double scale = integral ? 1.0 : 255.0;
    for (double& c : v) {
        c *= scale;
        if (c < 0.0 || c > 255.0) in.fail("colour channel outside 0..255 (or 0..1)");
    }
    return {to_channel(v[0]), to_channel(v[1]), to_channel(v[2])};
}

}  // namespace

mesh mesh::parse_off(const std::string& contents, const std::string& name) {
    off_lines in(contents, name);
    if (!in.next()) throw std::invalid_argument(name + ": empty file, expected an OFF header");
    const std::string& keyword = in.tokens()[0];
    const bool has_color = keyword == "COFF" || keyword == "CNOFF";
    const bool has_normal = keyword == "NOFF" || keyword == "CNOFF";
    if (keyword != "OFF" && !has_color && !has_normal) {
        in.fail("bad header: expected 'OFF' (or COFF, NOFF, CNOFF), got '" + printable(keyword, 16) + "'");
    }
    // The counts follow on the header line or on the next line.
    std::vector<std::string> count_tokens(in.tokens().begin() + 1, in.tokens().end());
    if (count_tokens.empty()) {
        if (!in.next()) in.fail("file ends after the header: expected the vertex, face and edge counts");
        count_tokens = in.tokens();
    }
    if (count_tokens.size() < 2 || count_tokens.size() > 3)
        in.fail("expected 'vertices faces [edges]' counts, got " + std::to_string(count_tokens.size()) + " values");
    long long counts[2];
    for (int k = 0; k < 2; ++k) {
        char* end = nullptr;
        errno = 0;
        counts[k] = std::strtoll(count_tokens[k].c_str(), &end, 10);
        if (end != count_tokens[k].c_str() + count_tokens[k].size() || !off_lines::is_integer(count_tokens[k]) ||
            errno == ERANGE || counts[k] < 0 || counts[k] > std::numeric_limits<std::int32_t>::max())
            in.fail(std::string(k == 0 ? "vertex" : "face") + " count: expected an integer in 0..2147483647, got '" +
                    printable(count_tokens[k]) + "'");
    }
    const long long vertex_count = counts[0], face_count = counts[1];

    mesh m;
    // Reserve no more than the text can hold (a line per element), so a huge count in a short file
    // cannot allocate.
    const std::size_t cap = contents.size() / 2 + 1;
    m.vertices.reserve(std::min<std::size_t>(vertex_count, cap));
    for (long long v = 0; v < vertex_count; ++v) {
        if (!in.next())
            throw std::invalid_argument(name + ":" + std::to_string(in.number()) + ": file ends after " +
                                        std::to_string(v) + " of " + std::to_string(vertex_count) + " vertices");
        const std::size_t expected = 3 + (has_normal ? 3 : 0);
        const std::size_t n = in.tokens().size();
        if (n < expected || (!has_color && n != expected))
            in.fail("vertex " + std::to_string(v) + ": expected " + std::to_string(expected) +
                    (has_color ? " coordinates and a colour" : " coordinates") + ", got " + std::to_string(n) +
                    " values");
        m.vertices.push_back({in.coordinate(0, "x"), in.coordinate(1, "y"), in.coordinate(2, "z")});
        if (has_normal) m.normals.push_back({in.coordinate(3, "nx"), in.coordinate(4, "ny"), in.coordinate(5, "nz")});
        if (has_color) m.colors.push_back(parse_color(in, expected, n - expected));
    }
    bool any_colored = false;
    for (long long f = 0; f < face_count; ++f) {
        if (!in.next())
            throw std::invalid_argument(name + ":" + std::to_string(in.number()) + ": file ends after " +
                                        std::to_string(f) + " of " + std::to_string(face_count) + " faces");
        const long long corners = in.integer(0, "face vertex count");
        const std::size_t n = in.tokens().size();
        if (corners < 3)
            in.fail("face " + std::to_string(f) + ": a face needs at least 3 vertices, got " + std::to_string(corners));
        if (static_cast<long long>(n) - 1 < corners)
            in.fail("face " + std::to_string(f) + ": expected " + std::to_string(corners) + " vertex indices, got " +
                    std::to_string(n - 1));
        std::vector<std::int32_t> index(static_cast<std::size_t>(corners));
        for (long long k = 0; k < corners; ++k) {
            const long long i = in.integer(static_cast<std::size_t>(k + 1), "vertex index");
            if (i < 0 || i >= vertex_count)
                in.fail("face " + std::to_string(f) + ": vertex index " + std::to_string(i) + " out of range 0.." +
                        std::to_string(vertex_count - 1));
            index[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
        }
        const std::size_t extra = n - 1 - static_cast<std::size_t>(corners);
        const bool colored = extra > 0;
        const color c = colored ? parse_color(in, n - extra, extra) : geomview_default_face_color;
        // The first coloured face gives every earlier (uncoloured) triangle Geomview's default grey.
        if (colored && !any_colored) m.face_colors.assign(m.faces.size(), geomview_default_face_color);
        any_colored = any_colored || colored;
        for (std::size_t k = 1; k + 1 < index.size(); ++k) {  // a fan from the first corner
            m.faces.push_back({index[0], index[k], index[k + 1]});
            m.face_source.push_back(static_cast<std::int32_t>(f));
            if (any_colored) m.face_colors.push_back(c);
        }
    }
    if (in.next())
        in.fail("unexpected data after the last of " + std::to_string(face_count) +
                " faces (are the header's counts right?)");
    if (m.colors.empty()) m.colors.assign(m.vertices.size(), color{255, 255, 255});
    return m;
}

void mesh::load_off(const std::string& path) {
    const std::string text = read_regular_file(path, std::numeric_limits<std::uintmax_t>::max(), "an OFF file");
    try {
        *this = parse_off(text, path);
    } catch (const std::bad_alloc&) {
        throw file_error("cannot read '" + path + "': out of memory");
    }
}

void mesh::compute_normal() {
    normals.assign(vertices.size(), v3{});
    for (const auto& f : faces) {
        const v3 n = (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]);
        for (std::int32_t i : f) normals[static_cast<std::size_t>(i)] += n;
    }
    for (v3& n : normals) n = n.normalized();
}

void mesh::fill_color(const color& c) {
    colors.assign(vertices.size(), c);
    face_colors.clear();
}

void mesh::auto_scale(double size) {
    if (!(size > 0.0) || !std::isfinite(size))
        throw std::invalid_argument("auto_scale: size must be a positive finite number, got " + std::to_string(size));
    if (vertices.empty()) return;
    v3 lo = vertices[0], hi = vertices[0];
    for (const v3& p : vertices) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    const v3 centre = (lo + hi) * 0.5;
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    const double scale = extent > 0.0 ? size / extent : 1.0;  // a single point is only centred
    for (v3& p : vertices) p = (p - centre) * scale;
}

}  // namespace cpu_renderer
