#pragma once
/// \file io/texture_file.hpp
/// Image textures of scene file version 1.2 (SPEC §8.5, `<Mesh>` key `texture`): an 8-bit PNG
/// or JPEG read by gpurt's bounded reader (io/read_file.hpp), decoded by stb_image
/// (io/stb_image.hpp) to RGB (alpha ignored, grey expanded), each channel decoded from sRGB to
/// linear (color.hpp: srgb_decode of byte/255), row 0 at the top. Host-only; never prints.
#include "gpurt/color.hpp"
#include "gpurt/error.hpp"
#include "gpurt/io/read_file.hpp"
#include "gpurt/io/stb_image.hpp"
#include "gpurt/texture.hpp"

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace gpurt {

/// Largest texture file read (docs/scene-format.md).
constexpr std::size_t k_max_texture_file_bytes = std::size_t(256) << 20;  ///< 256 MiB
/// Most texels of all the textures of one scene together (16384 × 16384; 3 GiB of floats).
constexpr std::size_t k_max_scene_texels = std::size_t(k_max_texture_side) * k_max_texture_side;

/// A decoded texture: width × height linear RGB texels, row 0 at the top.
struct TextureImage {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::vector<Vec3> texels;
};

/// Decodes the bytes of an 8-bit PNG or JPEG (`path` names it in messages). Throws InputError
/// "PATH: ..." for anything else (another format, a 16-bit PNG, a side over
/// k_max_texture_side, corrupt data).
inline TextureImage decode_texture(const std::string& bytes, const std::string& path) {
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const bool png = bytes.size() >= 8 && std::memcmp(data, "\x89PNG\r\n\x1a\n", 8) == 0;
    const bool jpeg = bytes.size() >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
    if (!png && !jpeg)
        GPURT_THROW(InputError, path, 0, "texture is not a PNG or JPEG file (the first bytes say neither)");
    if (bytes.size() > static_cast<std::size_t>(0x7fffffff))
        GPURT_THROW(InputError, path, 0, "texture file is too large");
    const int len = static_cast<int>(bytes.size());
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(data, len, &w, &h, &comp))
        GPURT_THROW(InputError, path, 0,
                    std::string("cannot decode texture: ") + (stbi_failure_reason() ? stbi_failure_reason() : "corrupt"));
    if (png && stbi_is_16_bit_from_memory(data, len))
        GPURT_THROW(InputError, path, 0, "texture is a 16-bit PNG: textures must be 8-bit PNG or JPEG images");
    if (w < 1 || h < 1 || static_cast<unsigned>(w) > k_max_texture_side || static_cast<unsigned>(h) > k_max_texture_side)
        GPURT_THROW(InputError, path, 0,
                    "texture is " + std::to_string(w) + " x " + std::to_string(h) + " pixels: each side must be 1.." +
                        std::to_string(k_max_texture_side));
    int dw = 0, dh = 0, dc = 0;
    std::unique_ptr<unsigned char, void (*)(void*)> pixels(stbi_load_from_memory(data, len, &dw, &dh, &dc, 3),
                                                           stbi_image_free);
    if (!pixels || dw != w || dh != h)
        GPURT_THROW(InputError, path, 0,
                    std::string("cannot decode texture: ") + (stbi_failure_reason() ? stbi_failure_reason() : "corrupt"));
    float decode[256];
    for (int i = 0; i < 256; ++i) decode[i] = srgb_decode(static_cast<float>(i) / 255.0f);
    TextureImage img;
    img.width = static_cast<std::uint32_t>(w);
    img.height = static_cast<std::uint32_t>(h);
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    img.texels.resize(n);
    const unsigned char* p = pixels.get();
    for (std::size_t i = 0; i < n; ++i) img.texels[i] = Vec3(decode[p[3 * i]], decode[p[3 * i + 1]], decode[p[3 * i + 2]]);
    return img;
}

/// Reads and decodes the texture file at `path`: IoError when the OS refuses it (missing,
/// unreadable), InputError for what gpurt refuses (not a regular file, over
/// k_max_texture_file_bytes, and decode_texture's reasons), Cancelled on cancel.
inline const InputSpec& texture_spec() {
    static const InputSpec spec{"texture", k_max_texture_file_bytes, "texture file", false, true};
    return spec;
}

inline TextureImage read_texture_file(const std::string& path, const ReadControl& control = {}) {
    InputFile file(path, texture_spec());
    return decode_texture(file.read_all(control), path);
}

}  // namespace gpurt
