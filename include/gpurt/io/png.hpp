#pragma once
/// \file io/png.hpp
/// PNG output of an 8-bit image, atomically: the image goes to a temporary file beside the
/// target and is renamed over it only when complete, so a failed or interrupted write never
/// leaves a partial file nor clobbers an existing one. The writers of every format, from a
/// float film, are in io/image_write.hpp.
///
/// The encoder is ours, around Debian's libdeflate (libdeflate-dev): a PNG is a signature,
/// an IHDR chunk, the filtered rows as one zlib stream in an IDAT chunk, and IEND; libdeflate
/// does the compression and the CRCs. Each row takes the PNG filter (none, sub, up, average,
/// Paeth) whose output has the smallest sum of absolute signed bytes, the heuristic of the
/// PNG specification and of stb_image_write, which gpurt used before: libdeflate at
/// k_png_level compresses the same rows about 4× faster than stb's own deflate and to a
/// smaller file (docs/performance.md, "PNG output"). libspng would do the same through
/// zlib, which is the slower part.
#include "gpurt/error.hpp"
#include "gpurt/image.hpp"
#include "gpurt/io/atomic_file.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace gpurt {

/// libdeflate's level for PNG output (1 fastest … 12 smallest).
constexpr int k_png_level = 1;

namespace detail {

inline void png_put_u32(std::string& out, std::uint32_t v) {
    const char b[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                       static_cast<char>(v)};
    out.append(b, 4);
}

/// Appends one chunk: length, type, data, CRC-32 of type and data.
inline void png_chunk(std::string& out, const char (&type)[5], const void* data, std::size_t n) {
    png_put_u32(out, static_cast<std::uint32_t>(n));
    const std::size_t start = out.size();
    out.append(type, 4);
    out.append(static_cast<const char*>(data), n);
    png_put_u32(out, static_cast<std::uint32_t>(libdeflate_crc32(0, out.data() + start, n + 4)));
}

inline std::uint8_t png_paeth(int a, int b, int c) {
    const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);  // |p − a|, |p − b|, |p − c|
    return static_cast<std::uint8_t>(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

/// Filters one row of `n` bytes (`bpp` bytes a pixel) with filter `Type` into `out`; `up`
/// is the row above (zeros for the first). Returns the sum of |signed byte|. One loop per
/// filter, so that the compiler vectorises the simple ones.
template <int Type>
unsigned png_filter_row(const std::uint8_t* row, const std::uint8_t* up, std::size_t n, int bpp, std::uint8_t* out) {
    unsigned cost = 0;
    const auto put = [&](std::size_t i, int pred) {
        const std::uint8_t v = static_cast<std::uint8_t>(row[i] - pred);
        out[i] = v;
        const int sv = static_cast<std::int8_t>(v);
        cost += static_cast<unsigned>(sv < 0 ? -sv : sv);
    };
    const std::size_t head = std::min(n, static_cast<std::size_t>(bpp));
    for (std::size_t i = 0; i < head; ++i) {  // no left neighbour: a = c = 0
        const int b = up[i];
        put(i, Type == 2 || Type == 4 ? b : Type == 3 ? b >> 1 : 0);
    }
    for (std::size_t i = head; i < n; ++i) {
        const int a = row[i - bpp], b = up[i];
        int pred = 0;
        if constexpr (Type == 1) pred = a;
        if constexpr (Type == 2) pred = b;
        if constexpr (Type == 3) pred = (a + b) >> 1;
        if constexpr (Type == 4) pred = png_paeth(a, b, up[i - bpp]);
        put(i, pred);
    }
    return cost;
}

/// Filters `rows` rows from `y0` of an image `stride` bytes wide into `filtered` (each row
/// its filter byte, then the filtered bytes), each row with its cheapest filter.
inline void png_filter_rows(const std::uint8_t* rgb, std::size_t stride, int y0, int rows, std::uint8_t* filtered) {
    std::vector<std::uint8_t> zeros(stride, 0), trial(stride);
    using Filter = unsigned (*)(const std::uint8_t*, const std::uint8_t*, std::size_t, int, std::uint8_t*);
    constexpr Filter filters[] = {png_filter_row<1>, png_filter_row<2>, png_filter_row<3>, png_filter_row<4>};
    for (int y = y0; y < y0 + rows; ++y) {
        const std::uint8_t* row = rgb + stride * static_cast<std::size_t>(y);
        const std::uint8_t* up = y > 0 ? row - stride : zeros.data();
        std::uint8_t* out = filtered + (stride + 1) * static_cast<std::size_t>(y);
        unsigned best = png_filter_row<0>(row, up, stride, 3, out + 1);
        out[0] = 0;
        for (int type = 1; type <= 4; ++type) {
            const unsigned cost = filters[type - 1](row, up, stride, 3, trial.data());
            if (cost < best) {
                best = cost;
                out[0] = static_cast<std::uint8_t>(type);
                std::copy(trial.begin(), trial.end(), out + 1);
            }
        }
    }
}

struct DeflateCompressorFree {
    void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace detail

/// Encodes `img` as an 8-bit RGB PNG in memory. Throws IoError for an empty image (PNG has
/// no 0-pixel images) and when memory runs out.
inline std::string encode_png(const Image& img, int level = k_png_level) {
    if (img.width <= 0 || img.height <= 0 ||
        img.rgb.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 3)
        GPURT_THROW(IoError, "PNG encoding failed: an image of " + std::to_string(img.width) + "x" +
                                 std::to_string(img.height) + " pixels");
    const std::size_t stride = static_cast<std::size_t>(img.width) * 3;
    // The filtered image, in bands of rows on up to 8 threads (a row's filter reads only the
    // image, so the bands are independent and the result is the same on any thread count).
    std::vector<std::uint8_t> filtered((stride + 1) * static_cast<std::size_t>(img.height));
    const std::size_t bytes = stride * static_cast<std::size_t>(img.height);
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const int bands = static_cast<int>(std::min<std::size_t>({hw, 8, std::max<std::size_t>(1, bytes >> 18),
                                                              static_cast<std::size_t>(img.height)}));
    std::vector<std::thread> workers;
    for (int b = 1; b < bands; ++b) {
        const int y0 = img.height * b / bands, y1 = img.height * (b + 1) / bands;
        try {
            workers.emplace_back(detail::png_filter_rows, img.rgb.data(), stride, y0, y1 - y0, filtered.data());
        } catch (const std::system_error&) {  // no thread to be had: this band on this thread
            detail::png_filter_rows(img.rgb.data(), stride, y0, y1 - y0, filtered.data());
        }
    }
    detail::png_filter_rows(img.rgb.data(), stride, 0, img.height / bands, filtered.data());
    for (std::thread& t : workers) t.join();
    std::unique_ptr<libdeflate_compressor, detail::DeflateCompressorFree> compressor(
        libdeflate_alloc_compressor(level));
    if (!compressor) GPURT_THROW(IoError, "PNG encoding failed: no memory for the compressor");
    std::vector<std::uint8_t> z(libdeflate_zlib_compress_bound(compressor.get(), filtered.size()));
    const std::size_t zsize =
        libdeflate_zlib_compress(compressor.get(), filtered.data(), filtered.size(), z.data(), z.size());
    if (zsize == 0) GPURT_THROW(IoError, "PNG encoding failed: compression");

    std::string png("\x89PNG\r\n\x1a\n", 8);
    png.reserve(png.size() + zsize + 64);
    std::uint8_t ihdr[13] = {};
    const auto be = [&](int at, std::uint32_t v) {
        for (int k = 0; k < 4; ++k) ihdr[at + k] = static_cast<std::uint8_t>(v >> (24 - 8 * k));
    };
    be(0, static_cast<std::uint32_t>(img.width));
    be(4, static_cast<std::uint32_t>(img.height));
    ihdr[8] = 8;   // bits per channel
    ihdr[9] = 2;   // colour type: RGB
    ihdr[10] = 0;  // deflate
    ihdr[11] = 0;  // adaptive filters
    ihdr[12] = 0;  // no interlace
    detail::png_chunk(png, "IHDR", ihdr, sizeof ihdr);
    detail::png_chunk(png, "IDAT", z.data(), zsize);
    detail::png_chunk(png, "IEND", nullptr, 0);
    return png;
}

/// Writes `img` to `path` as PNG, atomically (io/atomic_file.hpp: a new temporary file
/// beside it, fsync, rename). Throws IoError naming the path and the system's reason
/// (missing folder, read-only, disk full), UsageError for an output gpurt does not write
/// (a device other than /dev/null-like ones, a FIFO, a socket).
inline void write_png(const Image& img, const std::string& path) { write_file_atomically(path, encode_png(img)); }

}  // namespace gpurt
