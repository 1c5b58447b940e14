#pragma once
/// \file image.hpp
/// An 8-bit RGB image on the host, row 0 at the top: what renderers produce and io/png.hpp writes.
#include <cstdint>
#include <vector>

namespace gpurt {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgb;  ///< width·height·3 bytes, row-major

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * h * 3, 0) {}
    std::uint8_t* pixel(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
    const std::uint8_t* pixel(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

}  // namespace gpurt
