#include "image.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <stdexcept>

namespace cpu_renderer {

void check_image_size(int width, int height) {
    if (width < 1 || height < 1 || width > max_image_side || height > max_image_side) {
        throw std::invalid_argument("image size " + std::to_string(width) + "x" + std::to_string(height) +
                                    " is outside 1.." + std::to_string(max_image_side) + " on a side");
    }
}

image::image(int width, int height) : width_(width), height_(height) {
    check_image_size(width, height);
    pixels_.assign(3 * static_cast<std::size_t>(width) * height, 0);
}

void image::fill(const color& c) {
    for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) put(x, y, c);
}

namespace {
std::string describe_pixel(const p2d& u, int w, int h) {
    return "pixel (" + std::to_string(u.x) + ", " + std::to_string(u.y) + ") is outside the " + std::to_string(w) +
           "x" + std::to_string(h) + " image (x in 0.." + std::to_string(w - 1) + ", y in 0.." + std::to_string(h - 1) +
           ")";
}
}  // namespace

void image::set_pixel(const p2d& u, const color& c) {
    if (!check_position(u)) throw std::out_of_range(describe_pixel(u, width_, height_));
    put(u.x, u.y, c);
}

color image::get_pixel(const p2d& u) const {
    if (!check_position(u)) throw std::out_of_range(describe_pixel(u, width_, height_));
    const std::uint8_t* p = &pixels_[3 * (static_cast<std::size_t>(u.y) * width_ + u.x)];
    return {p[0], p[1], p[2]};
}

void check_path(const std::string& path) {
    if (path.find('\0') != std::string::npos)
        throw std::invalid_argument("path '" + printable(path, 80) +
                                    "' holds a NUL byte: a file name cannot contain one");
}

std::string system_reason(int error, const char* fallback) {
    return error != 0 ? std::string(std::strerror(error)) : std::string(fallback);
}

void image::export_ppm(const std::string& path) const {
    check_path(path);
    errno = 0;
    std::ofstream out(path, std::ios::binary);
    if (!out) throw file_error("cannot open '" + path + "' for writing: " + system_reason(errno, "open failed"));
    // The first failure's errno is kept: later calls on a failed stream do nothing and may leave errno stale.
    const auto check = [&](const char* step) {
        if (!out) throw file_error("cannot write '" + path + "' (" + step + "): " + system_reason(errno, "I/O error"));
    };
    errno = 0;
    out << "P3\n" << width_ << " " << height_ << "\n255\n";
    for (int y = 0; y < height_; ++y) {
        for (int x = 0; x < width_; ++x) {
            const std::uint8_t* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
            out << int(p[0]) << " " << int(p[1]) << " " << int(p[2]) << (x + 1 < width_ ? "  " : "\n");
        }
        check("write");
    }
    out.flush();
    check("flush");
    out.close();
    check("close");
}

std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes, const char* what) {
    check_path(path);
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (error || !std::filesystem::exists(status))
        throw file_error("cannot open '" + path +
                         "' for reading: " + (error ? error.message() : std::string("No such file or directory")));
    if (std::filesystem::is_directory(status)) throw file_error("cannot read '" + path + "': it is a directory");
    if (!std::filesystem::is_regular_file(status))
        throw file_error("cannot read '" + path + "': not a regular file (a FIFO, socket or device)");
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (error) throw file_error("cannot read '" + path + "': " + error.message());
    if (size > max_bytes)
        throw std::invalid_argument(path + ": " + std::to_string(size) + " bytes, more than " + what + " takes (" +
                                    std::to_string(max_bytes) + ")");
    errno = 0;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw file_error("cannot open '" + path + "' for reading: " + system_reason(errno, "open failed"));
    try {
        // Read at its known size: a failed allocation throws here (a stream's operator<< would swallow it and
        // leave a silently truncated text).
        std::string contents(static_cast<std::size_t>(size), '\0');
        in.read(contents.data(), static_cast<std::streamsize>(contents.size()));
        if (in.gcount() != static_cast<std::streamsize>(contents.size()))
            throw file_error("cannot read '" + path + "': " + system_reason(errno, "short read"));
        return contents;
    } catch (const std::bad_alloc&) {
        throw file_error("cannot read '" + path + "': out of memory");
    }
}

image image::import_ppm(const std::string& path) {
    // A P3 file within the pixel budget: at most "255 " per channel, plus a header and comments.
    const std::uintmax_t max_bytes = 12 * static_cast<std::uintmax_t>(max_ppm_pixels) + (1 << 20);
    const std::string contents =
        read_regular_file(path, max_bytes, ("a PPM of at most " + std::to_string(max_ppm_pixels) + " pixels").c_str());
    return parse_ppm(contents, path);
}

namespace {
// Reads whitespace-separated header tokens and '#' comments while counting lines, for error messages.
class ppm_reader {
public:
    ppm_reader(const std::string& text, const std::string& name) : text_(text), name_(name) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw std::invalid_argument(name_ + ":" + std::to_string(line_) + ": " + what);
    }

    void skip_space_and_comments() {
        while (pos_ < text_.size()) {
            const char c = text_[pos_];
            if (c == '#') {
                while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
            } else if (std::isspace(static_cast<unsigned char>(c))) {
                if (c == '\n') ++line_;
                ++pos_;
            } else {
                break;
            }
        }
    }

    std::string token() {
        skip_space_and_comments();
        const std::size_t start = pos_;
        while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) && text_[pos_] != '#')
            ++pos_;
        return text_.substr(start, pos_ - start);
    }

    // A decimal integer in [lo, hi]; `what` names the field in the error.
    int integer(const char* what, long lo, long hi) {
        const std::string t = token();
        if (t.empty()) fail(std::string("unexpected end of file, expected ") + what);
        if (t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos)
            fail(std::string("expected ") + what + " (an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                 "), got '" + printable(t) + "'");
        const long v = std::stol(t);
        if (v < lo || v > hi)
            fail(std::string(what) + " " + printable(t) + " is outside " + std::to_string(lo) + ".." +
                 std::to_string(hi));
        return static_cast<int>(v);
    }

    // After maxval a binary PPM has exactly one whitespace byte before the pixel data.
    std::size_t binary_start() {
        if (pos_ >= text_.size() || !std::isspace(static_cast<unsigned char>(text_[pos_])))
            fail("expected one whitespace byte after maxval before the binary pixel data");
        return pos_ + 1;
    }

    std::size_t position() const { return pos_; }

private:
    const std::string& text_;
    const std::string& name_;
    std::size_t pos_ = 0;
    int line_ = 1;
};
}  // namespace

image image::parse_ppm(const std::string& contents, const std::string& source_name) {
    ppm_reader reader(contents, source_name);
    const std::string magic = reader.token();
    if (magic != "P3" && magic != "P6")
        reader.fail("expected the PPM magic 'P3' (ASCII) or 'P6' (binary), got '" + printable(magic, 8) + "'");
    const int width = reader.integer("width", 1, max_image_side);
    const int height = reader.integer("height", 1, max_image_side);
    const long long pixels = static_cast<long long>(width) * height;
    if (pixels > max_ppm_pixels)
        reader.fail("a " + std::to_string(width) + "x" + std::to_string(height) + " image is over the " +
                    std::to_string(max_ppm_pixels) + "-pixel budget of a PPM file");
    const int maxval = reader.integer("maxval", 1, 255);
    const std::size_t count = 3 * static_cast<std::size_t>(pixels);
    // The bytes the raster needs, checked before allocating: one per channel in P6, and in P3 at least a digit
    // and a separator per channel (the last one needs no separator).
    const std::size_t start = magic == "P6" ? reader.binary_start() : reader.position();
    const std::size_t available = contents.size() - std::min(start, contents.size());
    const std::size_t needed = magic == "P6" ? count : 2 * count - 1;
    if (available < needed)
        reader.fail("truncated pixel data: expected " + std::string(magic == "P6" ? "" : "at least ") +
                    std::to_string(needed) + " bytes for " + std::to_string(width) + "x" + std::to_string(height) +
                    (magic == "P6" ? "" : " (P3)") + ", got " + std::to_string(available));
    image im = [&] {
        try {
            return image(width, height);
        } catch (const std::bad_alloc&) {
            throw file_error(source_name + ": out of memory for a " + std::to_string(width) + "x" +
                             std::to_string(height) + " image");
        }
    }();
    // Values are rescaled to 0..255 when maxval is smaller, rounding to nearest.
    const auto scale = [maxval](int v) { return static_cast<std::uint8_t>((v * 255 + maxval / 2) / maxval); };
    if (magic == "P6") {
        for (std::size_t i = 0; i < count; ++i) {
            const int v = static_cast<unsigned char>(contents[start + i]);
            if (v > maxval)
                throw std::invalid_argument(source_name + ": byte " + std::to_string(start + i) + ": value " +
                                            std::to_string(v) + " exceeds maxval " + std::to_string(maxval));
            im.pixels_[i] = scale(v);
        }
    } else {
        for (std::size_t i = 0; i < count; ++i) im.pixels_[i] = scale(reader.integer("a channel value", 0, maxval));
    }
    return im;
}

std::string printable(const std::string& token, std::size_t max) {
    static const char hex[] = "0123456789abcdef";
    std::string out;
    for (std::size_t i = 0; i < token.size() && i < max; ++i) {
        const unsigned char c = static_cast<unsigned char>(token[i]);
        if (c >= 0x20 && c < 0x7f && c != '\\') {
            out += static_cast<char>(c);
        } else {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    if (token.size() > max) out += "...";
    return out;
}

}  // namespace cpu_renderer
