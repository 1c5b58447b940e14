// The options of `gpurt render` (see render_options.hpp and docs/cli.md).
#include "render_options.hpp"

#include "arguments.hpp"
#include "device_list.hpp"

#include "gpurt/error.hpp"
#include "gpurt/render/renderer.hpp"
#include "gpurt/scene.hpp"

#include <cerrno>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace gpurt::cli {

namespace {

constexpr int k_max_threads = 4096;

/// Why `text` is not a --size, or "" (and `out` set) when it is one.
std::string size_problem(const std::string& text, ImageSize& out) {
    const auto bad = [&](const std::string& why) {
        return "expected WIDTHxHEIGHT, each a whole decimal number 1.." + std::to_string(k_max_image_side) + ", got '" +
               text + "' (" + why + ")";
    };
    const std::size_t x = text.find_first_of("xX");
    if (x == std::string::npos) return bad(text.empty() ? "empty" : "no 'x'");
    int sides[2] = {0, 0};
    const std::string parts[2] = {text.substr(0, x), text.substr(x + 1)};
    for (int i = 0; i < 2; ++i) {
        const std::string why = decimal_problem(parts[i], 1, static_cast<std::uint64_t>(k_max_image_side));
        if (!why.empty())
            return bad((parts[i].empty() ? std::string(i ? "no height" : "no width") : "'" + parts[i] + "'") +
                       (parts[i].empty() ? "" : ": " + why));
        sides[i] = std::stoi(parts[i]);
    }
    out = ImageSize{sides[0], sides[1]};
    return {};
}

/// Why `text` is not "X,Y,Z" (three finite numbers), or "" (and `out` set).
std::string point_problem(const std::string& text, Vec3& out) {
    float v[3] = {0, 0, 0};
    std::size_t start = 0;
    for (int k = 0; k < 3; ++k) {
        const std::size_t comma = text.find(',', start);
        if ((k < 2) != (comma != std::string::npos))
            return "expected three numbers X,Y,Z separated by commas, got '" + text + "'";
        const std::string item = text.substr(start, k < 2 ? comma - start : std::string::npos);
        const char* b = item.c_str();
        char* e = nullptr;
        errno = 0;
        const double d = item.empty() || std::isspace(static_cast<unsigned char>(item[0])) ? 0.0 : std::strtod(b, &e);
        if (item.empty() || e != b + item.size() || errno == ERANGE || !std::isfinite(d) ||
            std::fabs(d) > 3.0e38)
            return "expected three finite numbers X,Y,Z, got '" + text + "' ('" + item + "' is not a number)";
        v[k] = static_cast<float>(d);
        start = comma + 1;
    }
    out = Vec3(v[0], v[1], v[2]);
    return {};
}

/// Why `text` is not a field of view in degrees (0 < f < 180), or "".
std::string fov_problem(const std::string& text, float& out) {
    const char* b = text.c_str();
    char* e = nullptr;
    const double d = text.empty() || std::isspace(static_cast<unsigned char>(text[0])) ? 0.0 : std::strtod(b, &e);
    if (text.empty() || e != b + text.size() || !(d > 0.0 && d < 180.0))
        return "expected a vertical field of view in degrees, more than 0 and less than 180, got '" + text + "'";
    out = static_cast<float>(d);
    return {};
}

CLI::Validator checked_by(std::string (*problem)(const std::string&, Vec3&)) {
    return CLI::Validator(
        [problem](std::string& text) {
            Vec3 v;
            return problem(text, v);
        },
        "");
}

}  // namespace

Vec3 parse_point(const std::string& option, const std::string& text) {
    Vec3 v(0.0f);
    const std::string why = point_problem(text, v);
    if (!why.empty()) GPURT_THROW(UsageError, option + ": " + why);
    return v;
}

CameraOverride camera_override(const RenderOptions& opt) {
    CameraOverride o;
    if (!opt.eye.empty()) {
        o.has_eye = true;
        o.eye = parse_point("--eye", opt.eye);
    }
    if (!opt.look_at.empty()) {
        o.has_look_at = true;
        o.look_at = parse_point("--look-at", opt.look_at);
    }
    if (!opt.fov.empty()) {
        o.has_fov = true;
        const std::string why = fov_problem(opt.fov, o.fov_degrees);
        if (!why.empty()) GPURT_THROW(UsageError, "--fov: " + why);
    }
    return o;
}

ImageSize parse_size(const std::string& text) {
    ImageSize size{0, 0};
    const std::string why = size_problem(text, size);
    if (!why.empty()) GPURT_THROW(UsageError, "--size: " + why);
    return size;
}

std::vector<int> parse_device_numbers(const std::string& text) {
    const auto bad = [&](const std::string& why) {
        GPURT_THROW(UsageError, "--devices: expected 'all' or device numbers separated by commas (e.g. 0,1), got '" +
                                    text + "' (" + why + ")");
    };
    if (text.empty()) bad("empty");
    std::vector<int> devices;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const std::string why = decimal_problem(item, 0, 9999);
        if (!why.empty()) bad("'" + item + "' is not a device number: " + why);
        devices.push_back(std::stoi(item));
        if (devices.size() > 64) bad("more than 64 entries");
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return devices;
}

CLI::App* add_render_command(CLI::App& app, RenderOptions& opt) {
    CLI::App* cmd = app.add_subcommand(
        "render", "Render a scene file (format 1.0, 1.1, 1.2 or 1.3) or an OBJ or glTF model to an image");
    cmd->add_option(
           "SCENE", opt.scene_path,
           "Scene file to render (docs/scene-format.md), or an .obj, .gltf or .glb model: a quick look with a default "
           "camera, two lights and a floor")
        ->required()
        ->check(not_empty("the scene file name"))
        ->type_name("FILE");
    cmd->add_option("-o,--output", opt.output_path,
                    "Output file (required), e.g. OUT.png; the extension picks the format: .png, .jpg/.jpeg, "
                    ".hdr, .exr, .pfm; - writes PNG to standard output. Written to a new temporary file beside "
                    "it and renamed when complete, so a failed or interrupted run leaves an existing file "
                    "untouched; an input file, a device (but /dev/null), a FIFO or a socket is refused")
        ->required()
        ->check(not_empty("the output file name"))
        ->type_name("OUT");
    cmd->add_option("--device", opt.device,
                    "Where to render: cpu, gpu, or auto = the GPU when this build has CUDA and a usable "
                    "device, else the CPU (default: auto)")
        ->check(one_of({"cpu", "gpu", "auto"}))
        ->type_name("DEVICE");
    cmd->add_option("--devices", opt.devices,
                    "GPUs to share the frame: 'all' or device numbers, e.g. 0,1 (implies --device gpu). "
                    "Tiles of " +
                        std::to_string(k_gpu_tile_w) + "x" + std::to_string(k_gpu_tile_h) +
                        " pixels are handed out to a host thread per device (two per listed entry), so a "
                        "faster GPU takes more; the image is the same (default: device 0 alone, whole frame)")
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
                if (text == "all") return {};
                try {
                    parse_device_numbers(text);
                } catch (const UsageError& e) {
                    const std::string msg = e.what();
                    return msg.substr(msg.find(": ") + 2);  // CLI11 puts "--devices: " in front
                }
                return {};
            },
            ""))
        ->type_name("LIST");
    cmd->add_option("--threads", opt.threads,
                    "CPU rendering threads 0.." + std::to_string(k_max_threads) +
                        ", 0 = one per core (default: 0); the image is the same for any count; ignored on "
                        "the GPU")
        ->check(decimal(0, k_max_threads))
        ->type_name("N");
    cmd->add_option("--size", opt.size,
                    "Image size, overriding the scene's <Screen> width and height (each 1.." +
                        std::to_string(k_max_image_side) +
                        "); zoom is scaled by new width / old width so the horizontal field of view "
                        "stays (default: the scene's)")
        ->check(CLI::Validator(
            [](std::string& text) {
                ImageSize size{0, 0};
                return size_problem(text, size);
            },
            ""))
        ->type_name("WxH");
    cmd->add_option("--depth", opt.depth,
                    "Maximum reflection/refraction depth 0.." + std::to_string(k_max_depth) +
                        ", overriding the scene's (default: the scene's)")
        ->check(decimal(0, k_max_depth))
        ->type_name("N");
    cmd->add_option("--spp", opt.spp,
                    "Samples per pixel, a square k*k: 1, 4, 9, ... 1024, overriding the scene's <Screen> "
                    "samples in any scene version (antialiasing; jitter and seed still come from the "
                    "file; default: the scene's, 1 before version 1.2)")
        ->check(CLI::Validator(
            [](std::string& text) -> std::string {
                const std::string why = decimal_problem(text, 1, static_cast<std::uint64_t>(k_max_samples));
                if (!why.empty())
                    return "expected a square number 1, 4, 9, ... " + std::to_string(k_max_samples) + ", got '" +
                           text + "' (" + why + ")";
                if (sample_grid_side(std::stoi(text)) == 0)
                    return "expected a square number 1, 4, 9, 16, ... " + std::to_string(k_max_samples) +
                           " (k*k samples on a k x k grid), got '" + text + "'";
                return {};
            },
            ""))
        ->type_name("N");
    cmd->add_option("--eye", opt.eye,
                    "Camera position X,Y,Z, overriding the scene's (the view direction stays unless "
                    "--look-at is given)")
        ->check(checked_by(point_problem))
        ->type_name("X,Y,Z");
    cmd->add_option("--look-at", opt.look_at,
                    "Point X,Y,Z the camera looks at, overriding the scene's view direction; the scene "
                    "camera's up vector keeps the roll")
        ->check(checked_by(point_problem))
        ->type_name("X,Y,Z");
    cmd->add_option("--fov", opt.fov,
                    "Vertical field of view in degrees (0 < DEG < 180), overriding the scene's (applied "
                    "after --size)")
        ->check(CLI::Validator(
            [](std::string& text) {
                float f = 0.0f;
                return fov_problem(text, f);
            },
            ""))
        ->type_name("DEG");
    cmd->add_option("--accel", opt.accel,
                    "Acceleration structure: bvh = a bounding volume hierarchy built on all cores, "
                    "none = test every object for every ray, as the thesis did (default: bvh); the "
                    "image is the same")
        ->check(one_of({"bvh", "none"}))
        ->type_name("ACCEL");
    cmd->add_option("--build", opt.build,
                    "Where the BVH is built: gpu = on each GPU after the upload (PLOC, a few ms), cpu = on all "
                    "cores (binned SAH), auto = gpu when the GPU renders, except for scenes with format 1.3 "
                    "shapes and under mpirun, which build on the CPU (default: auto)")
        ->check(one_of({"gpu", "cpu", "auto"}))
        ->type_name("WHERE");
    add_output_options(cmd, opt.output);
    add_switch(*cmd, "--stats", opt.stats,
               "Print to stdout (stderr with -o -) the time of each stage (read, render, write), the "
               "output's format and encoding, and the rays traced by kind (primary, shadow, reflection, "
               "refraction, total) and rays/s");
    add_switch(*cmd, "--progress", opt.progress,
               "Report progress also where stderr is not a terminal (a log, a pipe): a plain line "
               "every few seconds instead of the rewritten line of a terminal");
    add_switch(*cmd, "-q,--quiet", opt.quiet,
               "Nothing on stderr but errors: no progress line (by default shown only when stderr "
               "is a terminal and the render runs longer than about 1 s), no scene warnings, no "
               "note that the CPU rendered for want of a usable GPU");
    cmd->footer(
        "Exit status: 0 image written; 1 I/O failure (an input the OS cannot open or read: missing,\n"
        "unreadable; output folder missing or not writable, disk full), CUDA error, or --device gpu\n"
        "without a usable GPU; 2 bad input (stderr names FILE:LINE; a folder, FIFO, device or too\n"
        "large a file) or bad arguments; 130 / 143 interrupted by SIGINT / SIGTERM (also during\n"
        "the final write: the old file stays). On any failure nothing is written and an existing\n"
        "OUT is left as it was. With --device auto in a CUDA build that finds no usable GPU, the CPU renders and,\n"
        "once the image is written, one line on stderr says so (not with -q or --device cpu).\n"
        "Numbers are whole decimal numbers: no sign, no leading zeros, no hex. See docs/cli.md.");
    return cmd;
}

}  // namespace gpurt::cli
