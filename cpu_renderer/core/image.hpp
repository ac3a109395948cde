// image: an RGB buffer stored as concatenated bytes (r0, g0, b0, r1, ...), row 0 at the top (lab 2.2.5).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "color.hpp"
#include "math.hpp"

namespace cpu_renderer {

// Images are between 1 and this many pixels along each side: larger ones are almost always a unit mistake,
// and 16384 is also the largest viewport OpenGL implementations commonly allow.
constexpr int max_image_side = 16384;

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

    // The lab's ASCII PPM (P3, maxval 255).
    void export_ppm(const std::string& path) const;
    // Reads P3 (ASCII) or P6 (binary) PPM with comments and any maxval up to 255; errors name file and line.
    static image import_ppm(const std::string& path);
    static image parse_ppm(const std::string& contents, const std::string& source_name);

    std::uint8_t* data() { return pixels_.data(); }
    const std::uint8_t* data() const { return pixels_.data(); }

protected:
    // Unchecked write for the drawing code, which clips before it writes.
    void put(int x, int y, const color& c) {
        std::uint8_t* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
    }

private:
    int width_;
    int height_;
    std::vector<std::uint8_t> pixels_;
};

// A token of an input file as shown in an error message: printable ASCII kept, any other byte as \xNN (the
// message must be valid text whatever the file holds), at most `max` characters then "...".
std::string printable(const std::string& token, std::size_t max = 24);

// Throws std::invalid_argument unless 1 <= width, height <= max_image_side.
void check_image_size(int width, int height);

}  // namespace cpu_renderer
