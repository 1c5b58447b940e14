#pragma once
/// \file io/png.hpp
/// PNG output through stb_image_write, atomically: the image goes to a temporary file
/// beside the target and is renamed over it only when complete, so a failed or interrupted
/// write never leaves a partial file nor clobbers an existing one.
#include "gpurt/error.hpp"
#include "gpurt/image.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <unistd.h>

#ifndef GPURT_STB_IMAGE_WRITE_INCLUDED
#define GPURT_STB_IMAGE_WRITE_INCLUDED
// Every translation unit gets its own static copy of the (small) writer, so the
// header-only library needs no separate object file.
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
#endif

namespace gpurt {

namespace detail {
inline void png_append(void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
}
}  // namespace detail

/// Encodes `img` as an 8-bit RGB PNG in memory.
inline std::string encode_png(const Image& img) {
    std::string bytes;
    if (!stbi_write_png_to_func(detail::png_append, &bytes, img.width, img.height, 3, img.rgb.data(), img.width * 3)) {
        GPURT_THROW(IoError, "PNG encoding failed");
    }
    return bytes;
}

/// Writes `img` to `path` as PNG via `path` + ".tmp-<pid>" and rename(2). Throws IoError
/// naming the path and the system's reason (missing folder, read-only, disk full).
inline void write_png(const Image& img, const std::string& path) {
    const std::string bytes = encode_png(img);
    const std::string tmp = path + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) GPURT_THROW(IoError, "cannot write " + path + ": " + std::strerror(errno));
    const bool wrote = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const int write_errno = errno;
    const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    const int flush_errno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!wrote || !flushed || !closed) {
        std::remove(tmp.c_str());
        GPURT_THROW(IoError, "cannot write " + path + ": " + std::strerror(!wrote ? write_errno : flush_errno));
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        std::remove(tmp.c_str());
        GPURT_THROW(IoError, "cannot write " + path + ": " + std::strerror(e));
    }
}

}  // namespace gpurt
