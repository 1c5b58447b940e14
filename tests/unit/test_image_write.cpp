// The writers of io/image_write.hpp, read back by independent decoders (OpenEXR's reader,
// stb_image, a PFM reader written here) against a float film with values above 1 and
// below 0; the atomic write of io/atomic_file.hpp against planted files and links.
#include "gpurt/io/image_write.hpp"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
// Static, so that it cannot clash with another test's copy of the decoder.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStdIO.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace gpurt {
namespace {

/// 7x5 pixels: a ramp from -0.5 to 3.5 in red, a constant 0.25 green, blue from 0 to 12.
Film test_film() {
    Film f(7, 5);
    for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) {
            float* p = f.pixel(x, y);
            p[0] = -0.5f + 4.0f * static_cast<float>(x + y * f.width) / 34.0f;
            p[1] = 0.25f;
            p[2] = 12.0f * static_cast<float>(y) / 4.0f + 0.1f * static_cast<float>(x);
        }
    }
    return f;
}

/// A fresh folder for one test, removed with its files at the end.
struct TempFolder {
    std::string path;
    TempFolder() {
        char tmpl[] = "/tmp/gpurt-image-write-XXXXXX";
        const char* p = ::mkdtemp(tmpl);
        if (!p) std::abort();
        path = p;
    }
    ~TempFolder() {
        if (DIR* d = ::opendir(path.c_str())) {
            while (const dirent* e = ::readdir(d)) {
                const std::string n = e->d_name;
                if (n != "." && n != "..") ::unlink((path + "/" + n).c_str());
            }
            ::closedir(d);
        }
        ::rmdir(path.c_str());
    }
    std::string operator/(const std::string& name) const { return path + "/" + name; }
    std::vector<std::string> names() const {
        std::vector<std::string> v;
        if (DIR* d = ::opendir(path.c_str())) {
            while (const dirent* e = ::readdir(d)) {
                const std::string n = e->d_name;
                if (n != "." && n != "..") v.push_back(n);
            }
            ::closedir(d);
        }
        return v;
    }
};

std::string read_all(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// A PFM reader after the format's definition: "PF", width, height, a scale whose sign is
/// the byte order (negative: little-endian), rows from the bottom up.
Film read_pfm(const std::string& bytes) {
    std::istringstream in(bytes);
    std::string magic;
    int w = 0, h = 0;
    double scale = 0;
    in >> magic >> w >> h >> scale;
    in.get();  // the single whitespace after the scale
    EXPECT_EQ(magic, "PF");
    EXPECT_LT(scale, 0.0) << "expected little-endian";
    Film f(w, h);
    for (int y = h - 1; y >= 0; --y) {
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < 3; ++c) {
                unsigned char b[4];
                in.read(reinterpret_cast<char*>(b), 4);
                const std::uint32_t u = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
                std::memcpy(&f.pixel(x, y)[c], &u, 4);
            }
        }
    }
    EXPECT_TRUE(in.good());
    EXPECT_EQ(in.peek(), EOF) << "bytes after the last row";
    return f;
}

Film read_exr(const std::string& bytes, Imf::PixelType* type) {
    Imf::StdISStream in;
    in.str(bytes);
    Imf::InputFile file(in);
    const Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    *type = file.header().channels().findChannel("R")->type;
    EXPECT_NE(file.header().channels().findChannel("G"), nullptr);
    EXPECT_NE(file.header().channels().findChannel("B"), nullptr);
    EXPECT_EQ(file.header().channels().findChannel("A"), nullptr);
    Film f(w, h);
    Imf::FrameBuffer fb;
    char* base = reinterpret_cast<char*>(f.rgb.data());
    const std::size_t xs = 3 * sizeof(float), ys = xs * static_cast<std::size_t>(w);
    fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
    fb.insert("G", Imf::Slice(Imf::FLOAT, base + 4, xs, ys));
    fb.insert("B", Imf::Slice(Imf::FLOAT, base + 8, xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return f;
}

TEST(ImageWrite, ExrHalfReadsBackWithinHalfPrecision) {
    const Film film = test_film();
    TempFolder dir;
    ASSERT_EQ(write_output(film, dir / "a.exr", {}), WriteResult::written);
    Imf::PixelType type{};
    const Film back = read_exr(read_all(dir / "a.exr"), &type);
    EXPECT_EQ(type, Imf::HALF);
    ASSERT_EQ(back.width, film.width);
    ASSERT_EQ(back.height, film.height);
    for (std::size_t i = 0; i < film.rgb.size(); ++i) {
        // half: 10 mantissa bits, relative error at most 2^-11.
        EXPECT_NEAR(back.rgb[i], film.rgb[i], std::fabs(film.rgb[i]) / 2048.0f + 1e-7f) << i;
    }
    EXPECT_LT(back.pixel(0, 0)[0], 0.0f);  // negative values are kept
}

TEST(ImageWrite, ExrFloatIsExactAndExposureScales) {
    const Film film = test_film();
    TempFolder dir;
    OutputOptions o;
    o.exr_float = true;
    o.transform.scale = 4.0f;  // --exposure 2
    ASSERT_EQ(write_output(film, dir / "a.EXR", o), WriteResult::written);
    Imf::PixelType type{};
    const Film back = read_exr(read_all(dir / "a.EXR"), &type);
    EXPECT_EQ(type, Imf::FLOAT);
    for (std::size_t i = 0; i < film.rgb.size(); ++i) EXPECT_EQ(back.rgb[i], 4.0f * film.rgb[i]) << i;
}

TEST(ImageWrite, PfmIsLittleEndianFloatFromTheBottomRowUp) {
    const Film film = test_film();
    TempFolder dir;
    ASSERT_EQ(write_output(film, dir / "a.pfm", {}), WriteResult::written);
    const std::string bytes = read_all(dir / "a.pfm");
    EXPECT_EQ(bytes.substr(0, 12), "PF\n7 5\n-1.0\n");
    EXPECT_EQ(bytes.size(), 12u + 7 * 5 * 3 * 4);
    const Film back = read_pfm(bytes);
    ASSERT_EQ(back.width, 7);
    ASSERT_EQ(back.height, 5);
    EXPECT_EQ(back.rgb, film.rgb);
}

TEST(ImageWrite, HdrReadsBackWithinRgbePrecisionAndClampsNegatives) {
    const Film film = test_film();
    TempFolder dir;
    ASSERT_EQ(write_output(film, dir / "a.hdr", {}), WriteResult::written);
    const std::string bytes = read_all(dir / "a.hdr");
    ASSERT_EQ(bytes.substr(0, 10), "#?RADIANCE");
    int w = 0, h = 0, n = 0;
    float* px = stbi_loadf_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()),
                                       &w, &h, &n, 3);
    ASSERT_NE(px, nullptr) << stbi_failure_reason();
    ASSERT_EQ(w, 7);
    ASSERT_EQ(h, 5);
    for (int p = 0; p < w * h; ++p) {
        const float* want = &film.rgb[3 * static_cast<std::size_t>(p)];
        const float m = std::max({want[0], want[1], want[2]});
        for (int c = 0; c < 3; ++c) {
            // RGBE: 8 mantissa bits shared by the pixel: error up to max / 128.
            const float expect = std::max(want[c], 0.0f);
            EXPECT_NEAR(px[3 * p + c], expect, m / 128.0f) << p << " " << c;
        }
    }
    stbi_image_free(px);
}

TEST(ImageWrite, JpegDecodesToTheRightSizeCloseToTheSource) {
    Film film(32, 16);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x) {
            film.pixel(x, y)[0] = static_cast<float>(x) / 31.0f;
            film.pixel(x, y)[1] = 0.5f;
            film.pixel(x, y)[2] = x < 16 ? -1.0f : 2.0f;  // clamped to 0 and 255
        }
    TempFolder dir;
    OutputOptions o;
    o.jpeg_quality = 95;
    ASSERT_EQ(write_output(film, dir / "a.jpeg", o), WriteResult::written);
    const std::string bytes = read_all(dir / "a.jpeg");
    ASSERT_GE(bytes.size(), 3u);
    EXPECT_EQ(bytes.substr(0, 3), "\xff\xd8\xff");
    int w = 0, h = 0, n = 0;
    stbi_uc* px = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()), static_cast<int>(bytes.size()),
                                        &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    ASSERT_EQ(w, 32);
    ASSERT_EQ(h, 16);
    double err = 0;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 32; ++x)
            for (int c = 0; c < 3; ++c)
                err += std::fabs(px[(y * 32 + x) * 3 + c] - static_cast<double>(encode_byte(film.pixel(x, y)[c], {})));
    stbi_image_free(px);
    EXPECT_LT(err / (32 * 16 * 3), 4.0) << "mean absolute error in bytes";
}

TEST(ImageWrite, PngIsTheFilmsBytesInLinearOrSrgb) {
    const Film film = test_film();
    TempFolder dir;
    for (const Encoding e : {Encoding::linear, Encoding::srgb}) {
        OutputOptions o;
        o.transform.encoding = e;
        ASSERT_EQ(write_output(film, dir / "a.png", o), WriteResult::written);
        const std::string bytes = read_all(dir / "a.png");
        int w = 0, h = 0, n = 0;
        stbi_uc* px = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(bytes.data()),
                                            static_cast<int>(bytes.size()), &w, &h, &n, 3);
        ASSERT_NE(px, nullptr);
        ASSERT_EQ(w * h * 3, static_cast<int>(film.rgb.size()));
        for (std::size_t i = 0; i < film.rgb.size(); ++i) EXPECT_EQ(px[i], encode_byte(film.rgb[i], o.transform)) << i;
        stbi_image_free(px);
    }
}

// The bridge of cli/render_command.cpp (film_from_image: byte / 255) is exact: every byte
// comes back through encode_byte with the default transform.
TEST(ImageWrite, EveryByteOverTwoHundredFiftyFiveComesBackUnderTheDefaultTransform) {
    for (int b = 0; b < 256; ++b) EXPECT_EQ(encode_byte(static_cast<float>(b) / 255.0f, {}), b);
}

// Through the bridge, a scene's PNG is byte-identical to what the 8-bit writer of
// io/png.hpp made of the renderer's bytes before the film existed (golden images hold).
TEST(ImageWrite, PngOfTheBridgedFilmIsByteIdenticalToThePngOfTheImage) {
    Image img(13, 9);
    std::uint32_t x = 12345;
    for (std::uint8_t& b : img.rgb) {
        x = x * 1664525u + 1013904223u;
        b = static_cast<std::uint8_t>(x >> 24);
    }
    Film film(img.width, img.height);
    for (std::size_t i = 0; i < img.rgb.size(); ++i) film.rgb[i] = static_cast<float>(img.rgb[i]) / 255.0f;
    EXPECT_EQ(output_format_for("a.png").encode(film, {}), encode_png(img));
}

namespace {
// A CRC-32 written here (bit by bit, the PNG specification's polynomial), so that the
// chunks' CRCs are not checked by the library that made them.
std::uint32_t crc32_bitwise(const unsigned char* p, std::size_t n) {
    std::uint32_t c = 0xffffffffu;
    for (std::size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}
std::uint32_t be32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
struct PngChunks {
    std::vector<std::string> types;
    std::string idat;
};
// Walks the chunks, checking every CRC; returns their types and the IDAT data.
PngChunks png_chunks(const std::string& png) {
    PngChunks out;
    EXPECT_EQ(png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)), 0);
    const auto* p = reinterpret_cast<const unsigned char*>(png.data());
    std::size_t at = 8;
    while (at + 12 <= png.size()) {
        const std::uint32_t n = be32(p + at);
        EXPECT_LE(at + 12 + n, png.size());
        if (at + 12 + n > png.size()) break;
        EXPECT_EQ(be32(p + at + 8 + n), crc32_bitwise(p + at + 4, n + 4)) << "CRC of chunk at " << at;
        out.types.emplace_back(png.substr(at + 4, 4));
        if (out.types.back() == "IDAT") out.idat += png.substr(at + 8, n);
        at += 12 + n;
    }
    EXPECT_EQ(at, png.size());
    return out;
}
Image lcg_image(int w, int h, std::uint32_t seed, bool smooth) {
    Image img(w, h);
    std::uint32_t x = seed;
    for (int y = 0; y < h; ++y)
        for (int i = 0; i < w; ++i)
            for (int c = 0; c < 3; ++c) {
                x = x * 1664525u + 1013904223u;
                const int noise = static_cast<int>(x >> 29);  // 0..7
                img.pixel(i, y)[c] = static_cast<std::uint8_t>(smooth ? (i * (c + 1) + y * 2 + noise) & 255 : x >> 24);
            }
    return img;
}
/// Decodes `png` with stb_image (an independent decoder) and expects exactly `img` back;
/// `what` names the case in a failure.
void expect_decodes_to(const std::string& png, const Image& img, const std::string& what) {
    int w = 0, h = 0, n = 0;
    stbi_uc* px = stbi_load_from_memory(reinterpret_cast<const stbi_uc*>(png.data()), static_cast<int>(png.size()), &w,
                                        &h, &n, 3);
    ASSERT_NE(px, nullptr) << what;
    EXPECT_EQ(w, img.width) << what;
    EXPECT_EQ(h, img.height) << what;
    EXPECT_EQ(n, 3) << what;
    if (w == img.width && h == img.height) {
        EXPECT_EQ(std::memcmp(px, img.rgb.data(), img.rgb.size()), 0) << what;
    }
    stbi_image_free(px);
}
}  // namespace

// gpurt's PNG encoder (io/png.hpp) read back by stb_image, for shapes that exercise the row
// filters' edges (one pixel, one row, one column, odd widths), noise and smooth images.
TEST(ImageWrite, PngRoundTripsExactlyThroughAnIndependentDecoder) {
    const int sizes[][2] = {{1, 1}, {1, 7}, {7, 1}, {2, 2}, {13, 9}, {257, 5}, {64, 64}};
    for (const auto& wh : sizes)
        for (const bool smooth : {false, true}) {
            const Image img = lcg_image(wh[0], wh[1], 7u + static_cast<std::uint32_t>(wh[0]), smooth);
            const std::string png = encode_png(img);
            const PngChunks chunks = png_chunks(png);
            EXPECT_EQ(chunks.types, (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
            expect_decodes_to(png, img, std::to_string(wh[0]) + "x" + std::to_string(wh[1]) + " smooth " +
                                            (smooth ? "yes" : "no"));
        }
}

// Each row takes the filter with the smallest sum of |signed byte| (the first of equals): a
// flat black image takes "none", a ramp "sub" or "Paeth" as worked out below, a row that
// repeats the row above "up".
TEST(ImageWrite, PngRowsTakeTheCheapestFilter) {
    const auto filters = [](const Image& img) {
        const PngChunks chunks = png_chunks(encode_png(img));
        std::vector<unsigned char> raw(static_cast<std::size_t>(img.width * 3 + 1) * img.height + 16);
        libdeflate_decompressor* d = libdeflate_alloc_decompressor();
        std::size_t got = 0;
        EXPECT_EQ(libdeflate_zlib_decompress(d, chunks.idat.data(), chunks.idat.size(), raw.data(), raw.size(), &got),
                  LIBDEFLATE_SUCCESS);
        libdeflate_free_decompressor(d);
        EXPECT_EQ(got, static_cast<std::size_t>(img.width * 3 + 1) * img.height);
        std::vector<int> f;
        for (int y = 0; y < img.height; ++y) f.push_back(raw[static_cast<std::size_t>(y) * (img.width * 3 + 1)]);
        return f;
    };
    Image flat(16, 3);
    EXPECT_EQ(filters(flat), (std::vector<int>{0, 0, 0}));
    Image ramp(16, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 16; ++x)
            for (int c = 0; c < 3; ++c) ramp.pixel(x, y)[c] = static_cast<std::uint8_t>(100 + 3 * x + 40 * y);
    // Row 0 has zeros above: sub, up-left and Paeth all leave 100 for the first pixel and 3
    // after it, and the first of equals (sub) is kept. Below it Paeth predicts the left
    // neighbour (3 away against 40 and 43) and the first pixel from above (40 away), so it
    // costs 3·40 + 45·3 = 255 against sub's 3·140 + 135 wrapped as signed bytes (348 + 135).
    EXPECT_EQ(filters(ramp), (std::vector<int>{1, 4, 4}));
    Image noise_rows = lcg_image(16, 3, 99u, false);
    for (int x = 0; x < 16 * 3; ++x) noise_rows.rgb[16 * 3 * 2 + x] = noise_rows.rgb[16 * 3 + x];  // row 2 = row 1
    EXPECT_EQ(filters(noise_rows)[2], 2);
}

// The rows are compressed in bands of k_png_band_bytes on several threads and joined into
// one zlib stream (sync flushes between the bands): libdeflate's strict decoder, which checks
// the Adler-32, reads it back to the filtered rows, stb_image to the image, and the file is
// the same bytes on 1, 2, 3 or 7 threads. Images of several bands, and rows wider than a band.
TEST(ImageWrite, PngInBandsIsOneValidStreamOnAnyThreadCount) {
    const int sizes[][2] = {{700, 450}, {1021, 700}, {90000, 3}};
    for (const auto& wh : sizes)
        for (const bool smooth : {false, true}) {
            const Image img = lcg_image(wh[0], wh[1], 11u + static_cast<std::uint32_t>(wh[1]), smooth);
            const std::size_t row = static_cast<std::size_t>(img.width) * 3 + 1;
            const std::size_t band_rows = std::max<std::size_t>(1, k_png_band_bytes / row);
            ASSERT_GE((static_cast<std::size_t>(img.height) + band_rows - 1) / band_rows, 3u) << "several bands";
            const std::string png = encode_png(img, k_png_level, 1);
            for (int threads : {2, 3, 7}) EXPECT_EQ(encode_png(img, k_png_level, threads), png) << threads;
            const PngChunks chunks = png_chunks(png);
            ASSERT_GE(chunks.idat.size(), 2u);
            const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(chunks.idat[i]); };
            EXPECT_EQ(byte(0), 0x78) << "deflate, 32 KiB window";
            EXPECT_EQ((byte(0) * 256 + byte(1)) % 31, 0) << "zlib header check bits";
            std::vector<unsigned char> raw(row * static_cast<std::size_t>(img.height) + 16);
            libdeflate_decompressor* d = libdeflate_alloc_decompressor();
            std::size_t got = 0;
            EXPECT_EQ(
                libdeflate_zlib_decompress(d, chunks.idat.data(), chunks.idat.size(), raw.data(), raw.size(), &got),
                LIBDEFLATE_SUCCESS)
                << wh[0] << "x" << wh[1];
            libdeflate_free_decompressor(d);
            EXPECT_EQ(got, row * static_cast<std::size_t>(img.height));
            expect_decodes_to(png, img, std::to_string(wh[0]) + "x" + std::to_string(wh[1]));
        }
}

TEST(ImageWrite, PngOfAnEmptyImageIsAnIoError) {
    EXPECT_THROW(encode_png(Image(0, 5)), IoError);
    EXPECT_THROW(encode_png(Image()), IoError);
}

// The file stays within 1.5× of what stb_image_write (gpurt's PNG writer until issue 16)
// makes of the same smooth image; in practice it is smaller.
TEST(ImageWrite, PngIsNoBiggerThanHalfAgainStbsPng) {
    const Image img = lcg_image(320, 200, 5u, true);
    std::string stb;
    ASSERT_TRUE(
        stbi_write_png_to_func(detail::stb_append, &stb, img.width, img.height, 3, img.rgb.data(), img.width * 3));
    const std::string ours = encode_png(img);
    EXPECT_LE(static_cast<double>(ours.size()), 1.5 * static_cast<double>(stb.size()));
}

TEST(ImageWrite, UnknownOrMissingExtensionsAreRefusedListingTheSupportedOnes) {
    const Film film = test_film();
    TempFolder dir;
    for (const char* name : {"a.tiff", "a", "a.png.bak", "a."}) {
        try {
            write_output(film, dir / name, {});
            FAIL() << name << " was accepted";
        } catch (const UsageError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(".png, .jpg, .jpeg, .hdr, .exr, .pfm"), std::string::npos) << m;
        }
    }
    EXPECT_TRUE(dir.names().empty());
    EXPECT_STREQ(output_format_for("-").name, "PNG");
    EXPECT_STREQ(output_format_for("x/y.JPG").name, "JPEG");
}

TEST(ImageWrite, JpegQualityOutOfRangeIsAUsageError) {
    TempFolder dir;
    OutputOptions o;
    o.jpeg_quality = 0;
    EXPECT_THROW(write_output(test_film(), dir / "a.jpg", o), UsageError);
    o.jpeg_quality = 101;
    EXPECT_THROW(write_output(test_film(), dir / "a.jpg", o), UsageError);
    EXPECT_TRUE(dir.names().empty());
}

TEST(AtomicFile, TemporaryNamesAreShortAndDiffer) {
    const std::string a = detail::temporary_name(), b = detail::temporary_name();
    EXPECT_EQ(a.size(), 17u);
    EXPECT_EQ(a.rfind(".gpurt-", 0), 0u);
    EXPECT_NE(a, b);
}

TEST(AtomicFile, APlantedLinkOrFileAtATemporaryNameIsNeverFollowedNorTruncated) {
    TempFolder dir;
    write_text(dir / "precious", "precious");
    ASSERT_EQ(::symlink((dir / "precious").c_str(), (dir / ".gpurt-link").c_str()), 0);
    ASSERT_EQ(::symlink("nowhere", (dir / ".gpurt-dangling").c_str()), 0);
    write_text(dir / ".gpurt-file", "planted");
    const std::vector<std::string> names = {".gpurt-link", ".gpurt-dangling", ".gpurt-file", ".gpurt-free"};
    std::size_t next = 0;
    const int dfd = ::open(dir.path.c_str(), O_RDONLY | O_DIRECTORY);
    ASSERT_GE(dfd, 0);
    std::string name;
    const int fd = detail::create_temporary(
        dfd, [&] { return names.at(next++); }, name);
    ASSERT_GE(fd, 0);
    EXPECT_EQ(name, ".gpurt-free");
    EXPECT_EQ(::write(fd, "x", 1), 1);
    ::close(fd);
    EXPECT_EQ(read_all(dir / "precious"), "precious");
    EXPECT_EQ(read_all(dir / ".gpurt-file"), "planted");
    struct stat st {};
    EXPECT_NE(::stat((dir / "nowhere").c_str(), &st), 0) << "the dangling link was followed";
    // Every name taken: EEXIST, nothing opened.
    next = 0;
    const std::vector<std::string> taken(64, ".gpurt-file");
    EXPECT_EQ(detail::create_temporary(
                  dfd, [&] { return taken.at(next++); }, name),
              -1);
    EXPECT_EQ(errno, EEXIST);
    EXPECT_EQ(read_all(dir / ".gpurt-file"), "planted");
    ::close(dfd);
}

TEST(AtomicFile, ReplacesAnExistingFileAndLeavesNoTemporaryFile) {
    TempFolder dir;
    write_text(dir / "out.png", "old");
    ASSERT_EQ(write_file_atomically(dir / "out.png", "new bytes"), WriteResult::written);
    EXPECT_EQ(read_all(dir / "out.png"), "new bytes");
    EXPECT_EQ(dir.names(), std::vector<std::string>{"out.png"});
}

TEST(AtomicFile, NewFileHasTheModeOfTheUmask) {
    TempFolder dir;
    const mode_t old = ::umask(027);
    write_file_atomically(dir / "out.png", "x");
    ::umask(old);
    struct stat st {};
    ASSERT_EQ(::stat((dir / "out.png").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST(AtomicFile, AbandonedWriteLeavesTheOldFileAndNoTemporaryFile) {
    TempFolder dir;
    write_text(dir / "out.png", "old");
    bool asked = false;
    const auto abandon = [&] {
        asked = true;
        // The data is complete on disk when the question comes: one temporary file beside.
        EXPECT_EQ(dir.names().size(), 2u);
        return true;
    };
    EXPECT_EQ(write_file_atomically(dir / "out.png", "new", abandon), WriteResult::abandoned);
    EXPECT_TRUE(asked);
    EXPECT_EQ(read_all(dir / "out.png"), "old");
    EXPECT_EQ(dir.names(), std::vector<std::string>{"out.png"});
}

TEST(AtomicFile, ASymbolicLinkAsOutputIsReplacedNotFollowed) {
    TempFolder dir;
    write_text(dir / "precious", "precious");
    ASSERT_EQ(::symlink((dir / "precious").c_str(), (dir / "out.png").c_str()), 0);
    write_file_atomically(dir / "out.png", "new");
    EXPECT_EQ(read_all(dir / "precious"), "precious");
    struct stat st {};
    ASSERT_EQ(::lstat((dir / "out.png").c_str(), &st), 0);
    EXPECT_TRUE(S_ISREG(st.st_mode));
    EXPECT_EQ(read_all(dir / "out.png"), "new");
}

TEST(AtomicFile, DevicesFifosAndSocketsAreRefusedAndNeverReplaced) {
    TempFolder dir;
    ASSERT_EQ(::mkfifo((dir / "pipe.png").c_str(), 0644), 0);
    EXPECT_THROW(write_file_atomically(dir / "pipe.png", "x"), UsageError);
    ASSERT_EQ(::symlink("/dev/tty", (dir / "tty.png").c_str()), 0);
    EXPECT_THROW(write_file_atomically(dir / "tty.png", "x"), UsageError);
    struct stat st {};
    ASSERT_EQ(::lstat((dir / "pipe.png").c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_EQ(dir.names().size(), 2u);
}

TEST(AtomicFile, DevNullIsWrittenInPlaceAndDevFullIsDiskFull) {
    EXPECT_EQ(write_file_atomically("/dev/null", "discarded"), WriteResult::written);
    struct stat st {};
    ASSERT_EQ(::stat("/dev/null", &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
    if (::access("/dev/full", W_OK) != 0) GTEST_SKIP() << "no writable /dev/full";
    try {
        write_file_atomically("/dev/full", "x");
        FAIL() << "/dev/full accepted the bytes";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
    }
}

TEST(AtomicFile, TheOutputNamingAnInputIsRefusedThroughLinksAndSpellings) {
    TempFolder dir;
    write_text(dir / "scene.txt", "scene");
    ASSERT_EQ(::link((dir / "scene.txt").c_str(), (dir / "hard.png").c_str()), 0);
    ASSERT_EQ(::symlink("scene.txt", (dir / "soft.png").c_str()), 0);
    const std::vector<std::string> inputs = {dir / "scene.txt"};
    EXPECT_THROW(refuse_output_over_inputs(dir / "hard.png", inputs), UsageError);
    EXPECT_THROW(refuse_output_over_inputs(dir / "soft.png", inputs), UsageError);
    EXPECT_THROW(refuse_output_over_inputs(dir.path + "/./scene.txt", inputs), UsageError);
    EXPECT_NO_THROW(refuse_output_over_inputs(dir / "new.png", inputs));
    write_text(dir / "other.png", "other");
    EXPECT_NO_THROW(refuse_output_over_inputs(dir / "other.png", inputs));
}

}  // namespace
}  // namespace gpurt
