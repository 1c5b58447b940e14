#pragma once
/// \file io/image_write.hpp
/// A linear float film to an output file, the format chosen by the name's extension
/// (docs/cli.md, "Output formats"): one table from extension to encoder, so a new format is
/// one encoder and one entry; every format is written atomically by io/atomic_file.hpp.
/// Host only; throws UsageError for what cannot be written (an unknown extension, a bad
/// option), IoError for the operating system's failures.
#include "gpurt/color.hpp"
#include "gpurt/error.hpp"
#include "gpurt/film.hpp"
#include "gpurt/io/atomic_file.hpp"
#include "gpurt/io/exr.hpp"
#include "gpurt/io/png.hpp"
#include "gpurt/io/stb_image_write.hpp"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace gpurt {

/// How the film becomes the output's values.
struct OutputOptions {
    OutputTransform transform;  ///< exposure (every format) and the 8-bit encoding (PNG, JPEG)
    int jpeg_quality = 90;      ///< 1..100, JPEG only
    bool exr_float = false;     ///< EXR: 32-bit float channels instead of half
};

/// One output format: what the table of output_formats() holds.
struct OutputFormat {
    const char* name;                     ///< "PNG", as --stats prints it
    std::vector<const char*> extensions;  ///< lower case, with the dot
    bool eight_bit;                       ///< --encoding applies (else float values, exposure only)
    std::string (*encode)(const Film&, const OutputOptions&);
    /// 8-bit formats: encodes bytes already converted under the options' transform (a GPU
    /// frame converted on the device); null for float formats.
    std::string (*encode_bytes)(const Image&, const OutputOptions&);
};

namespace detail {

inline void check_film(const Film& film) {
    if (film.width <= 0 || film.height <= 0 ||
        film.rgb.size() != static_cast<std::size_t>(film.width) * static_cast<std::size_t>(film.height) * 3)
        GPURT_THROW(UsageError, "film of " + std::to_string(film.width) + "x" + std::to_string(film.height) +
                                    " pixels holds " + std::to_string(film.rgb.size()) + " values");
}

/// The film as 8-bit RGB bytes under the transform (color.hpp's encode_byte).
inline std::vector<std::uint8_t> film_bytes(const Film& film, const OutputTransform& t) {
    std::vector<std::uint8_t> bytes(film.rgb.size());
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = encode_byte(film.rgb[i], t);
    return bytes;
}

/// The film's values under the transform (color.hpp's encode_float).
inline std::vector<float> film_floats(const Film& film, const OutputTransform& t) {
    std::vector<float> v(film.rgb.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = encode_float(film.rgb[i], t);
    return v;
}

inline std::string encode_png_bytes(const Image& img, const OutputOptions&) { return encode_png(img); }

inline std::string encode_jpeg_bytes(const Image& img, const OutputOptions& o) {
    std::string bytes;
    if (!stbi_write_jpg_to_func(stb_append, &bytes, img.width, img.height, 3, img.rgb.data(), o.jpeg_quality))
        GPURT_THROW(IoError, "JPEG encoding failed");
    return bytes;
}

inline std::string encode_png_film(const Film& film, const OutputOptions& o) {
    return encode_png_bytes(to_image(film, o.transform), o);
}

inline std::string encode_jpeg_film(const Film& film, const OutputOptions& o) {
    return encode_jpeg_bytes(to_image(film, o.transform), o);
}

/// Radiance RGBE holds no negative values and no infinities: negatives and NaN become 0,
/// +infinity the largest float.
inline std::string encode_hdr_film(const Film& film, const OutputOptions& o) {
    std::vector<float> v = film_floats(film, o.transform);
    for (float& x : v) {
        if (!(x > 0.0f)) x = 0.0f;
        if (x > std::numeric_limits<float>::max()) x = std::numeric_limits<float>::max();
    }
    std::string bytes;
    if (!stbi_write_hdr_to_func(stb_append, &bytes, film.width, film.height, 3, v.data()))
        GPURT_THROW(IoError, "HDR encoding failed");
    return bytes;
}

inline std::string encode_exr_film(const Film& film, const OutputOptions& o) {
    Film exposed(film.width, film.height);
    exposed.rgb = film_floats(film, o.transform);
    return encode_exr(exposed, o.exr_float);
}

/// Portable float map: "PF", the size, -1 (little-endian), then rows of 32-bit floats from
/// the bottom row up, as the format defines them.
inline std::string encode_pfm_film(const Film& film, const OutputOptions& o) {
    const std::vector<float> v = film_floats(film, o.transform);
    std::string bytes = "PF\n" + std::to_string(film.width) + " " + std::to_string(film.height) + "\n-1.0\n";
    const std::size_t header = bytes.size();
    const std::size_t row = static_cast<std::size_t>(film.width) * 3;
    bytes.resize(header + v.size() * 4);
    std::size_t at = header;
    for (int y = film.height - 1; y >= 0; --y) {
        for (std::size_t i = 0; i < row; ++i) {
            std::uint32_t u;
            std::memcpy(&u, &v[static_cast<std::size_t>(y) * row + i], 4);
            for (int b = 0; b < 4; ++b) bytes[at++] = static_cast<char>((u >> (8 * b)) & 0xffu);
        }
    }
    return bytes;
}

inline std::string lower_extension(const std::string& path) {
    const std::size_t slash = path.find_last_of('/');
    const std::size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
    std::string ext = path.substr(dot);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

}  // namespace detail

/// Every output format, by extension. A new format is one encoder above and one entry here.
inline const std::vector<OutputFormat>& output_formats() {
    static const std::vector<OutputFormat> formats = {
        {"PNG", {".png"}, true, detail::encode_png_film, detail::encode_png_bytes},
        {"JPEG", {".jpg", ".jpeg"}, true, detail::encode_jpeg_film, detail::encode_jpeg_bytes},
        {"Radiance HDR", {".hdr"}, false, detail::encode_hdr_film, nullptr},
        {"OpenEXR", {".exr"}, false, detail::encode_exr_film, nullptr},
        {"PFM", {".pfm"}, false, detail::encode_pfm_film, nullptr},
    };
    return formats;
}

/// "-" (standard output) is PNG.
inline constexpr const char* k_standard_output_format = ".png";

/// The format of output `path` by its extension (any case); "-", and a discard device
/// without an extension (/dev/null), are PNG. Throws UsageError for a missing or unknown
/// extension, listing the supported ones.
inline const OutputFormat& output_format_for(const std::string& path) {
    std::string ext = path == "-" ? std::string(k_standard_output_format) : detail::lower_extension(path);
    struct stat st {};
    if (ext.empty() && ::stat(path.c_str(), &st) == 0 && detail::is_discard_device(st)) ext = k_standard_output_format;
    std::string known;
    for (const OutputFormat& f : output_formats()) {
        for (const char* e : f.extensions) {
            if (ext == e) return f;
            known += (known.empty() ? "" : ", ") + std::string(e);
        }
    }
    GPURT_THROW(UsageError,
                "cannot write " + path + ": " +
                    (ext.empty() ? std::string("the name has no extension") : "unknown extension '" + ext + "'") +
                    "; supported: " + known + ", or - for PNG on standard output");
}

/// Checks, before rendering, that `path` can be written with `opt`: a known extension, the
/// options in range, and an output place inspect_output accepts. Throws as they do.
inline const OutputFormat& check_output(const std::string& path, const OutputOptions& opt) {
    inspect_output(path);
    const OutputFormat& format = output_format_for(path);
    if (opt.jpeg_quality < 1 || opt.jpeg_quality > 100)
        GPURT_THROW(UsageError, "JPEG quality must be 1..100, got " + std::to_string(opt.jpeg_quality));
    if (!std::isfinite(opt.transform.scale) || !(opt.transform.scale > 0.0f))
        GPURT_THROW(UsageError, "the exposure scale must be finite and > 0");
    return format;
}

/// Encodes `film` in the format of `path` (by extension) and writes it atomically
/// (write_file_atomically; `abandon` is asked after the data is on disk, before the rename).
inline WriteResult write_output(const Film& film, const std::string& path, const OutputOptions& opt,
                                const std::function<bool()>& abandon = {}) {
    detail::check_film(film);
    const OutputFormat& format = check_output(path, opt);
    return write_file_atomically(path, format.encode(film, opt), abandon);
}

/// The same for bytes already converted under opt.transform (RenderOutput::image): 8-bit
/// formats only (UsageError for a float format).
inline WriteResult write_output(const Image& img, const std::string& path, const OutputOptions& opt,
                                const std::function<bool()>& abandon = {}) {
    if (img.width <= 0 || img.height <= 0 || img.rgb.size() != static_cast<std::size_t>(img.width) * img.height * 3)
        GPURT_THROW(UsageError, "image of " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                    " pixels holds " + std::to_string(img.rgb.size()) + " bytes");
    const OutputFormat& format = check_output(path, opt);
    if (!format.encode_bytes)
        GPURT_THROW(UsageError, "cannot write " + path + ": " + format.name + " holds floats, not 8-bit bytes");
    return write_file_atomically(path, format.encode_bytes(img, opt), abandon);
}

}  // namespace gpurt
