// Test helper: `gpurt_png_info FILE [X Y]` checks that FILE is a PNG (signature, an IHDR
// chunk first, and a full decode by stb_image, a decoder independent of the writer) and
// prints "WIDTH HEIGHT", then "R G B" of pixel (X, Y) when asked. Exit 1 when it is not.
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace {

int fail(const std::string& why) {
    std::fprintf(stderr, "png_info: %s\n", why.c_str());
    return 1;
}

unsigned long be32(const unsigned char* p) {
    return (static_cast<unsigned long>(p[0]) << 24) | (static_cast<unsigned long>(p[1]) << 16) |
           (static_cast<unsigned long>(p[2]) << 8) | static_cast<unsigned long>(p[3]);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 && argc != 4) return fail("usage: gpurt_png_info FILE [X Y]");
    std::ifstream in(argv[1], std::ios::binary);
    if (!in) return fail(std::string("cannot open ") + argv[1]);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() < 33 || std::memcmp(b, signature, 8) != 0) return fail("no PNG signature");
    if (be32(b + 8) != 13 || std::memcmp(b + 12, "IHDR", 4) != 0) return fail("first chunk is not IHDR");
    const unsigned long w = be32(b + 16), h = be32(b + 20);

    int dw = 0, dh = 0, channels = 0;
    unsigned char* pixels = stbi_load_from_memory(b, static_cast<int>(bytes.size()), &dw, &dh, &channels, 3);
    if (!pixels) return fail(std::string("decode failed: ") + stbi_failure_reason());
    if (static_cast<unsigned long>(dw) != w || static_cast<unsigned long>(dh) != h) {
        stbi_image_free(pixels);
        return fail("IHDR size differs from the decoded size");
    }
    std::printf("%lu %lu\n", w, h);
    if (argc == 4) {
        const int x = std::atoi(argv[2]), y = std::atoi(argv[3]);
        if (x < 0 || y < 0 || x >= dw || y >= dh) {
            stbi_image_free(pixels);
            return fail("pixel outside the image");
        }
        const unsigned char* p = pixels + (static_cast<std::size_t>(y) * dw + x) * 3;
        std::printf("%d %d %d\n", p[0], p[1], p[2]);
    }
    stbi_image_free(pixels);
    return 0;
}
