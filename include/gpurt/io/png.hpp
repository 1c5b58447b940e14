#pragma once
/// \file io/png.hpp
/// PNG output of an 8-bit image, atomically: the image goes to a temporary file beside the
/// target and is renamed over it only when complete, so a failed or interrupted write never
/// leaves a partial file nor clobbers an existing one. The writers of every format, from a
/// float film, are in io/image_write.hpp.
///
/// The encoder is ours: a PNG is a signature, an IHDR chunk, the filtered rows as one zlib
/// stream in an IDAT chunk, and IEND. Each row takes the PNG filter (none, sub, up, average,
/// Paeth) whose output has the smallest sum of absolute signed bytes, the heuristic of the
/// PNG specification and of stb_image_write, which gpurt used before. The rows are filtered
/// and compressed in bands of k_png_band_bytes on every core (up to 16): each band is a raw
/// deflate stream of Debian's zlib (zlib1g-dev) at k_png_level, ended by a sync flush (an
/// empty stored block, byte-aligned) so that the bands joined in order are one valid deflate
/// stream, the last ended as usual; the zlib header and the Adler-32 of all the rows go
/// around it. This is how pigz compresses in parallel. libdeflate (libdeflate-dev), faster
/// on one core, makes only whole streams, which cannot be joined; it computes the CRCs and
/// the Adler-32 here. The band size is fixed, not the thread count, so a file is the same
/// bytes on any number of threads (with the same zlib: another build of it, zlib-ng's for
/// one, may choose other matches); docs/performance.md, "PNG output". libspng would do the
/// same through zlib on one core.
#include "gpurt/error.hpp"
#include "gpurt/image.hpp"
#include "gpurt/io/atomic_file.hpp"
#include "gpurt/io/parallel_for.hpp"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

namespace gpurt {

/// zlib's level for PNG output (1 fastest … 9 smallest): 4 is the first with lazy matching,
/// and on gpurt's scenes as small as libdeflate's level 1 was, at its speed on one core
/// (docs/performance.md, "PNG output").
constexpr int k_png_level = 4;
/// Filtered bytes a compressed band holds at most (whole rows, at least one): each band is
/// compressed on its own, so its first 32 KiB find no earlier match, which costs well under
/// 1 % of the file against one stream.
constexpr std::size_t k_png_band_bytes = std::size_t(1) << 18;
/// IDAT chunks hold at most this many bytes (a chunk's length is below 2^31).
constexpr std::size_t k_png_max_chunk = std::size_t(1) << 30;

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

/// Compresses `n` bytes at `in` (n < 2^32) as raw deflate (zlib, `level`) into `out`: ended
/// by a sync flush, so that another band may follow, or as the stream's last (`last`). False
/// when zlib fails; std::bad_alloc when memory runs out.
inline bool png_deflate_band(const std::uint8_t* in, std::size_t n, int level, bool last,
                             std::vector<std::uint8_t>& out) {
    struct Stream {  // deflateEnd on every way out, an exception's included
        z_stream zs{};
        bool open = false;
        ~Stream() {
            if (open) deflateEnd(&zs);
        }
    } st;
    if (deflateInit2(&st.zs, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) return false;
    st.open = true;
    // deflateBound covers the stream ended by Z_FINISH; a sync flush adds an empty stored
    // block (5 bytes) and at most one more of pending bits.
    out.resize(deflateBound(&st.zs, static_cast<uLong>(n)) + 16);
    st.zs.next_in = const_cast<Bytef*>(in);
    st.zs.avail_in = static_cast<uInt>(n);
    st.zs.next_out = out.data();
    st.zs.avail_out = static_cast<uInt>(out.size());
    const int rc = deflate(&st.zs, last ? Z_FINISH : Z_SYNC_FLUSH);
    const bool ok = (last ? rc == Z_STREAM_END : rc == Z_OK) && st.zs.avail_in == 0 && st.zs.avail_out > 0;
    out.resize(st.zs.total_out);
    return ok;
}

}  // namespace detail

/// Encodes `img` as an 8-bit RGB PNG in memory at zlib's `level` (1 … 9), on `threads`
/// threads (0: one a core, at most 16; the bytes are the same for any count). Throws
/// IoError for an empty image (PNG has no 0-pixel images), rows of 4 GiB or more, and when
/// memory runs out; UsageError for a level outside 1 … 9.
inline std::string encode_png(const Image& img, int level = k_png_level, int threads = 0) {
    if (level < 1 || level > 9) GPURT_THROW(UsageError, "PNG compression level must be 1..9");
    if (img.width <= 0 || img.height <= 0 ||
        img.rgb.size() != static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 3)
        GPURT_THROW(IoError, "PNG encoding failed: an image of " + std::to_string(img.width) + "x" +
                                 std::to_string(img.height) + " pixels");
    const std::size_t stride = static_cast<std::size_t>(img.width) * 3;
    if (stride + 1 > 0xFFFFFFFFu)  // a band of one row goes to zlib in one call
        GPURT_THROW(IoError, "PNG encoding failed: rows of " + std::to_string(img.width) + " pixels");
    // Bands of whole rows, each filtered and compressed by whichever thread takes it (a row's
    // filter reads only the image, and a band's deflate only its rows: the bytes are the
    // same on any thread count).
    std::vector<std::uint8_t> filtered((stride + 1) * static_cast<std::size_t>(img.height));
    const int band_rows = static_cast<int>(std::max<std::size_t>(1, k_png_band_bytes / (stride + 1)));
    const int bands = static_cast<int>((static_cast<long long>(img.height) + band_rows - 1) / band_rows);
    std::vector<std::vector<std::uint8_t>> z(static_cast<std::size_t>(bands));
    // Consecutive bands per thread (io/parallel_for.hpp: the lowest band's error is the one
    // reported; one thread under an address-space limit).
    const auto nb = static_cast<std::size_t>(bands);
    const std::size_t parts =
        threads > 0 ? std::min(static_cast<std::size_t>(threads), nb) : detail::parallel_bands(nb, 1);
    detail::parallel_for_bands(nb, parts, [&](std::size_t, std::size_t begin, std::size_t end) {
        for (std::size_t b = begin; b < end; ++b) {
            const int y0 = static_cast<int>(b) * band_rows, rows = std::min(band_rows, img.height - y0);
            bool ok = false;
            try {
                detail::png_filter_rows(img.rgb.data(), stride, y0, rows, filtered.data());
                const std::uint8_t* in = filtered.data() + (stride + 1) * static_cast<std::size_t>(y0);
                ok = detail::png_deflate_band(in, (stride + 1) * static_cast<std::size_t>(rows), level, b + 1 == nb,
                                              z[b]);
            } catch (const std::bad_alloc&) {}
            if (!ok) GPURT_THROW(IoError, "PNG encoding failed: compression (out of memory?)");
        }
    });
    std::size_t zsize = 2 + 4;  // zlib header, Adler-32
    for (const auto& band : z) zsize += band.size();
    std::vector<std::uint8_t> zlib;
    zlib.reserve(zsize);
    // CMF: deflate, 32 KiB window. FLG: the level's class (informative), no dictionary, and
    // the check bits that make CMF·256 + FLG a multiple of 31.
    const int flevel = level <= 1 ? 0 : level <= 5 ? 1 : level == 6 ? 2 : 3;
    const int flg = flevel << 6;
    zlib.push_back(0x78);
    zlib.push_back(static_cast<std::uint8_t>(flg + (31 - (0x78 * 256 + flg) % 31) % 31));
    for (const auto& band : z) zlib.insert(zlib.end(), band.begin(), band.end());
    const std::uint32_t adler = libdeflate_adler32(1, filtered.data(), filtered.size());
    for (int k = 0; k < 4; ++k) zlib.push_back(static_cast<std::uint8_t>(adler >> (24 - 8 * k)));

    std::string png("\x89PNG\r\n\x1a\n", 8);
    png.reserve(png.size() + zlib.size() + 64);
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
    for (std::size_t at = 0; at < zlib.size(); at += k_png_max_chunk)
        detail::png_chunk(png, "IDAT", zlib.data() + at, std::min(k_png_max_chunk, zlib.size() - at));
    detail::png_chunk(png, "IEND", nullptr, 0);
    return png;
}

/// Writes `img` to `path` as PNG, atomically (io/atomic_file.hpp: a new temporary file
/// beside it, fsync, rename). Throws IoError naming the path and the system's reason
/// (missing folder, read-only, disk full), UsageError for an output gpurt does not write
/// (a device other than /dev/null-like ones, a FIFO, a socket).
inline void write_png(const Image& img, const std::string& path) { write_file_atomically(path, encode_png(img)); }

}  // namespace gpurt
