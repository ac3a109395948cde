// image: an RGB buffer stored as concatenated bytes (r0, g0, b0, r1, ...), row 0 at the top (lab 2.2.5).
#pragma once

#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "color.hpp"
#include "math.hpp"

namespace cpu_renderer {

// Images are between 1 and this many pixels along each side: larger ones are almost always a unit mistake,
// and 16384 is also the largest viewport OpenGL implementations commonly allow.
constexpr int max_image_side = 16384;

// The most pixels a PPM file may declare (64 Mi pixels, 192 MiB of RGB): checked, with the bytes the file holds,
// before the image is allocated, so a 21-byte file declaring 16384 x 16384 fails at once.
constexpr long long max_ppm_pixels = 8192LL * 8192LL;

// Thrown when a file cannot be opened, read or written (arrives in Python as OSError).
class file_error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class image {
public:
    image(int width, int height);
    explicit image(int side) : image(side, side) {}
    virtual ~image() = default;

    int width() const { return width_; }
    int height() const { return height_; }

    void fill(const color& c);
    bool check_position(const p2d& u) const { return u.x >= 0 && u.y >= 0 && u.x < width_ && u.y < height_; }
    // Checked access: throws std::out_of_range naming the pixel and the image size.
    void set_pixel(const p2d& u, const color& c);
    color get_pixel(const p2d& u) const;

    // The lab's ASCII PPM (P3, maxval 255). A write that does not reach the disk (a full disk, /dev/full, an I/O
    // error at close) is a file_error naming the path and the system's reason.
    void export_ppm(const std::string& path) const;
    // Reads P3 (ASCII) or P6 (binary) PPM with comments and any maxval up to 255; errors name file and line. The
    // declared size is checked against max_ppm_pixels and against the bytes the file holds before allocating;
    // running out of memory anyway is a file_error naming the file.
    static image import_ppm(const std::string& path);
    static image parse_ppm(const std::string& contents, const std::string& source_name);

    std::uint8_t* data() { return pixels_.data(); }
    const std::uint8_t* data() const { return pixels_.data(); }

    // The image's draw lock: the bindings hold it (with the GIL released) in every call that writes the image's
    // buffers or its drawing state, so two threads drawing into one image take turns. A copy gets its own lock.
    std::mutex& draw_mutex() const { return draw_mutex_.mutex; }

protected:
    // Unchecked write for the drawing code, which clips before it writes.
    void put(int x, int y, const color& c) {
        std::uint8_t* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
    }

private:
    struct copyable_mutex {
        mutable std::mutex mutex;
        copyable_mutex() = default;
        copyable_mutex(const copyable_mutex&) {}
        copyable_mutex& operator=(const copyable_mutex&) { return *this; }
    };

    int width_;
    int height_;
    std::vector<std::uint8_t> pixels_;
    copyable_mutex draw_mutex_;
};

// A token of an input file as shown in an error message: printable ASCII kept, any other byte as \xNN (the
// message must be valid text whatever the file holds), at most `max` characters then "...".
std::string printable(const std::string& token, std::size_t max = 24);

// Throws std::invalid_argument unless 1 <= width, height <= max_image_side.
void check_image_size(int width, int height);

// Throws std::invalid_argument when a path holds a NUL byte: the C library would silently open the path's prefix.
void check_path(const std::string& path);

// A regular file's whole contents, for the readers: a NUL byte in the path, a missing file, a folder, a FIFO or a
// device (whose reading may block or never end), one of more than max_bytes, a short read and running out of
// memory each throw (file_error naming the path and the reason; std::invalid_argument for the first and the size).
std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes, const char* what);

// The system's reason for the last failed file operation (strerror of errno), or `fallback` when errno says none.
std::string system_reason(int error, const char* fallback);

}  // namespace cpu_renderer
