#pragma once
/// \file io/scene_file.hpp
/// Reader of the scene file format version 1.0 (SPEC §1, thesis appendix B), strict:
/// every error is an InputError "FILE:LINE: message" (docs/scene-format.md lists them).
#include "gpurt/error.hpp"
#include "gpurt/io/scene.hpp"

#include <string>

namespace gpurt {

/// Parses scene text; `name` is the file name used in error messages. Throws InputError.
/// The returned scene has 0-based material indices, unit camera vectors and its epsilon set.
inline Scene parse_scene_text(const std::string& text, const std::string& name);

/// Reads and parses the scene file at `path` (at most k_max_scene_file_bytes; a directory,
/// FIFO or device is refused). Throws InputError (bad content) or IoError (cannot read).
inline Scene read_scene_file(const std::string& path);

}  // namespace gpurt
