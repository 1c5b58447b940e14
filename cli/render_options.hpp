#pragma once
/// \file cli/render_options.hpp
/// The options of `gpurt render` and their checks, apart from the render itself, so that the
/// command line can be parsed (and fuzzed: fuzz/fuzz_args.cpp) without rendering.
#include "output_options.hpp"

#include "gpurt/camera.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace gpurt::cli {

struct RenderOptions {
    std::string scene_path;
    std::string output_path;
    std::string device = "auto";  ///< "cpu", "gpu" or "auto"
    std::string devices;          ///< --devices: "all" or "0,1,..."; empty: device 0 alone
    int threads = 0;              ///< CPU threads; 0: all cores
    std::string size;             ///< "WxH" to override the scene's resolution; empty: keep
    int depth = -1;               ///< ray-tree depth override; -1: keep the scene's
    int spp = 0;                  ///< --spp: samples per pixel override (k²); 0: keep the scene's
    std::string eye;              ///< --eye X,Y,Z; empty: the scene camera's position
    std::string look_at;          ///< --look-at X,Y,Z; empty: the scene camera's view direction
    std::string fov;              ///< --fov DEG (vertical); empty: the scene camera's
    std::string accel = "bvh";    ///< "bvh" or "none" (brute force, the thesis's way)
    std::string build = "auto";   ///< where the BVH is built: "gpu", "cpu", or "auto" (gpu when the GPU renders)
    bool stats = false;
    bool quiet = false;
    bool progress = false;  ///< --progress: report progress even where stderr is not a terminal
    OutputFlags output;     ///< --encoding, --exposure, --jpeg-quality, --exr-float
};

struct ImageSize {
    int width;
    int height;
};

/// Parses "WxH" (also "WXH"), each side a whole decimal number in 1..k_max_image_side by the
/// rule of decimal_problem (arguments.hpp). Throws UsageError naming --size and what was found.
ImageSize parse_size(const std::string& text);

/// The device numbers of a --devices list other than "all" ("0,1"; "0,0" lists device 0
/// twice), by syntax alone: whether the machine has them is parse_device_list's question
/// (device_list.hpp). Throws UsageError naming --devices and what was found.
std::vector<int> parse_device_numbers(const std::string& text);

/// Parses "X,Y,Z" (three finite decimal numbers). Throws UsageError naming `option`.
Vec3 parse_point(const std::string& option, const std::string& text);

/// The --eye / --look-at / --fov overrides of `opt` (each checked by its own option already).
CameraOverride camera_override(const RenderOptions& opt);

/// Adds the `render` subcommand to `app`, its options bound to `opt`. Every value is checked
/// while parsing (a bad one is a CLI::ValidationError naming its option and what it allows).
CLI::App* add_render_command(CLI::App& app, RenderOptions& opt);

}  // namespace gpurt::cli
