// `gpurt render` (see render_command.hpp and docs/cli.md).
#include "render_command.hpp"

#include "device_list.hpp"
#include "distributed.hpp"
#include "exit_codes.hpp"
#include "interrupt.hpp"
#include "progress.hpp"

#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/error.hpp"
#include "gpurt/film.hpp"
#include "gpurt/io/image_write.hpp"
#include "gpurt/io/png.hpp"
#include "gpurt/io/quick_look.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/render/renderer.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace gpurt::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }


/// Fails fast, before any rendering, when OUT cannot be written: an unknown extension or an
/// option that does not apply to its format (UsageError), a device, FIFO or socket
/// (UsageError), a missing or unwritable folder or a folder as OUT (IoError); docs/cli.md.
void check_output_path(const RenderOptions& opt) { resolve_output_options(opt.output, opt.output_path); }

/// The output options of OUT's format (resolve_output_options, docs/cli.md).
OutputOptions output_options(const RenderOptions& opt) { return resolve_output_options(opt.output, opt.output_path); }

/// Writes the render to OUT in its format, atomically: the bytes the GPU converted, or the
/// film; a SIGINT/SIGTERM that has arrived by the time the data is on disk abandons the write
/// before the rename (returns the signal; the old OUT stays as it was). 0: written.
int write_image(const RenderOutput& r, const RenderOptions& opt) {
    const OutputOptions o = output_options(opt);
    const auto abandon = [] {
#if GPURT_CLI_TEST_HOOKS
        // tests/cli write_interrupted: a window between fsync and rename to signal into.
        if (const char* ms = std::getenv("GPURT_TEST_PAUSE_BEFORE_RENAME_MS")) {
            std::this_thread::sleep_for(std::chrono::milliseconds(std::min(std::atoi(ms), 10000)));
        }
#endif
        return interrupt_signal() != 0;
    };
    const WriteResult w = r.has_image ? write_output(r.image, opt.output_path, o, abandon)
                                      : write_output(r.film, opt.output_path, o, abandon);
    return w == WriteResult::abandoned ? interrupt_signal() : 0;
}

enum class Device { cpu, gpu };

struct DeviceChoice {
    Device device;
    std::string note;  ///< the fall-back line of `auto`, printed once the image is written
};

/// --device as decided: `gpu` must have a usable GPU; `auto` takes it when there is one.
DeviceChoice choose_device(const std::string& requested) {
    if (requested == "cpu") return {Device::cpu, {}};
    std::string why;
    const bool usable = gpu_usable(why);
    if (requested == "gpu") {
        if (!usable) GPURT_THROW(CudaError, "--device gpu: no usable GPU: " + why);
        return {Device::gpu, {}};
    }
    if (usable) return {Device::gpu, {}};
#if GPURT_CLI_HAS_CUDA
    // Only a build that could have used a GPU says why it did not; in a CPU-only build
    // `auto` simply means the CPU (docs/cli.md).
    return {Device::cpu, "gpurt: no usable GPU (" + why + "), so the CPU rendered; --device cpu silences this note"};
#else
    return {Device::cpu, {}};
#endif
}

int report_interrupt(int sig, const char* what) {
    std::fprintf(stderr, "gpurt: interrupted by %s; %s\n", signal_name(sig), what);
    return exit_for_signal(sig);
}

/// The fall-back note, once a run (docs/cli.md): after the image is written, so that an error
/// before it stays the only line on stderr, and never with -q.
void print_note(const RenderOptions& opt, const std::string& note) {
    if (!opt.quiet && !note.empty()) std::fprintf(stderr, "%s\n", note.c_str());
}

/// True for a path ending in ".obj" (any case): `gpurt render model.obj` renders a quick look.
bool is_obj_path(const std::string& path) {
    if (path.size() < 4) return false;
    std::string ext = path.substr(path.size() - 4);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".obj";
}

void print_stats(const RenderOptions& opt, const Scene& scene, const Camera& cam, const RenderSettings& settings,
                 const std::string& device_text, double read_ms, double accel_ms, double render_ms, double write_ms,
                 const RayCounts& counts) {
    // With -o - the image is on stdout: the statistics go to stderr.
    std::FILE* out = opt.output_path == "-" ? stderr : stdout;
    const auto print = [out](const char* format, auto... args) { std::fprintf(out, format, args...); };
    const auto count = [](std::size_t n, const char* one, const char* many) {
        return std::to_string(n) + " " + (n == 1 ? one : many);
    };
    print("scene       %s: %s, %s, %s; %dx%d, depth %d\n", opt.scene_path.c_str(),
          count(scene.spheres.size(), "sphere", "spheres").c_str(),
          count(scene.triangles.size(), "triangle", "triangles").c_str(),
          count(scene.lights.size(), "light", "lights").c_str(), cam.width, cam.height, settings.depth);
    print("device      %s\n", device_text.c_str());
    print("output      %s: %s\n", opt.output_path.c_str(), describe_output(opt.output, opt.output_path).c_str());
    print("read        %10.3f ms\n", read_ms);
    print("accel       %10.3f ms (%s%s)\n", accel_ms, opt.accel.c_str(),
          scene.bvh.nodes.empty() ? "" : (", " + std::to_string(scene.bvh.nodes.size()) + " nodes").c_str());
    print("render      %10.3f ms\n", render_ms);
    print("write       %10.3f ms\n", write_ms);
    print("rays        primary     %14llu\n", static_cast<unsigned long long>(counts.primary));
    print("            shadow      %14llu\n", static_cast<unsigned long long>(counts.shadow));
    print("            reflection  %14llu\n", static_cast<unsigned long long>(counts.reflection));
    print("            refraction  %14llu\n", static_cast<unsigned long long>(counts.refraction));
    print("            total       %14llu\n", static_cast<unsigned long long>(counts.total()));
    const double seconds = render_ms / 1000.0;
    if (seconds > 0.0) {
        print("rays/s      %.4g\n", static_cast<double>(counts.total()) / seconds);
    } else {
        print("rays/s      n/a\n");
    }
    std::fflush(out);
}

}  // namespace

namespace {

/// What run_render has made ready before rendering.
struct Prepared {
    Scene scene;
    Camera camera;            ///< the scene's, --size applied
    RenderSettings settings;  ///< the scene's, --depth applied
    Device device = Device::cpu;
    std::string note;          ///< choose_device's note, for print_note
    std::vector<int> devices;  ///< --devices resolved; empty: the default device (0)
    double read_ms = 0.0;
    double accel_ms = 0.0;
};

/// --devices as given: a device list implies the GPU. Syntax is checked before the GPU is
/// looked for, so that a typo is a bad argument (exit 2) on any machine.
std::vector<int> resolve_devices(const RenderOptions& opt) {
    if (opt.devices.empty()) return {};
    if (opt.device == "cpu") GPURT_THROW(UsageError, "--devices lists GPUs: it cannot be combined with --device cpu");
    if (opt.devices != "all") parse_device_list(opt.devices, 1 << 30);
    std::string why;
    if (!gpu_usable(why)) GPURT_THROW(CudaError, "--devices " + opt.devices + ": no usable GPU: " + why);
    const int count = gpu_backend()->device_count(why);
    return parse_device_list(opt.devices, count);
}

/// Everything before rendering: the fail-fast checks (the output path only where `speaks`:
/// MPI ranks other than 0 write nothing), the device, the scene and its overrides, the BVH.
/// Warnings and the fall-back note are printed only where `speaks`. Returns the signal that
/// interrupted the read (0: none).
int prepare(const RenderOptions& opt, bool speaks, Prepared& p) {
    ImageSize size{0, 0};
    if (!opt.size.empty()) size = parse_size(opt.size);
    if (speaks) check_output_path(opt);
    if (speaks) refuse_output_over_inputs(opt.output_path, {opt.scene_path});
    p.devices = resolve_devices(opt);
    const DeviceChoice choice = p.devices.empty() ? choose_device(opt.device) : DeviceChoice{Device::gpu, {}};
    p.device = choice.device;

    const Clock::time_point t_read = Clock::now();
    std::vector<std::string> warnings;
    // The readers ask the hook per MiB read, scanned or parsed, and per mesh (issue 10, item 6).
    SceneReadOptions read_opt;
    read_opt.control.cancel = [] { return interrupt_signal() != 0; };
    try {
        p.scene = is_obj_path(opt.scene_path) ? quick_look_scene(opt.scene_path, 1280, 720, read_opt.control)
                                              : read_scene_file(opt.scene_path, &warnings, read_opt);
    } catch (const Cancelled&) { return interrupt_signal(); }
    p.read_ms = ms_since(t_read);
    // The reader words its warnings "FILE:LINE: warning: ...", like a compiler.
    for (const std::string& w : warnings) {
        const bool tagged = w.find("warning:") != std::string::npos;
        if (speaks && !opt.quiet) std::fprintf(stderr, "gpurt: %s%s\n", tagged ? "" : "warning: ", w.c_str());
    }
    if (const int sig = interrupt_signal()) return sig;
    // The meshes and MTL libraries the scene named are known only now, still before rendering.
    if (speaks) refuse_output_over_inputs(opt.output_path, p.scene.input_files);
    p.note = choice.note;

    Scene& scene = p.scene;
    p.camera = opt.size.empty() ? scene.camera : camera_with_size(scene.camera, size.width, size.height);
    switch (apply_camera_override(p.camera, camera_override(opt), p.camera)) {
        case LookAtError::ok: break;
        case LookAtError::same_point:
            GPURT_THROW(UsageError, "--eye/--look-at: the camera would look at its own position");
        case LookAtError::bad_fov: GPURT_THROW(UsageError, "--fov: expected more than 0 and less than 180 degrees");
        case LookAtError::up_parallel: GPURT_THROW(UsageError, "--eye/--look-at: no up direction fits this view");
    }
    p.settings = scene.settings;
    if (opt.depth >= 0) p.settings.depth = opt.depth;
    if (opt.spp > 0) p.settings.samples = opt.spp;

    const Clock::time_point t_accel = Clock::now();
    if (opt.accel == "bvh") {
        BvhBuildOptions bvh_opt;
        bvh_opt.threads = opt.threads;  // the CPU threads also build; 0 = all cores
        build_scene_bvh(scene, bvh_opt);
    }
    p.accel_ms = ms_since(t_accel);
    return 0;
}

std::string join_ints(const std::vector<int>& v, const char* sep) {
    std::string s;
    for (int x : v) s += (s.empty() ? "" : sep) + std::to_string(x);
    return s;
}

/// What every rank must agree on before rendering: rank 0's copy is broadcast (one value).
struct SharedFrame {
    int tile_w = 0, tile_h = 0;
    Camera camera{};
    RenderSettings settings{};
};
static_assert(std::is_trivially_copyable<SharedFrame>::value, "broadcast as bytes");

/// `mpirun -n K gpurt render ...`: every rank prepares (each reads the scene), the ranks
/// agree, render their tiles, agree again; rank 0 writes the image (docs/multi-gpu.md).
int run_render_world(const RenderOptions& opt, World& world) {
    const bool root = world.rank() == 0;
    Prepared p;
    int sig = 0, any_sig = 0;
    std::exception_ptr error;
    try {
        sig = prepare(opt, root, p);
    } catch (...) { error = std::current_exception(); }
    if (const int code = world.agree(error, sig, &any_sig)) return code;
    if (any_sig) return root ? report_interrupt(any_sig, "no image written") : exit_for_signal(any_sig);

    // Rank 0 decides the tiles and the settings; every rank must see the same frame.
    const bool gpu = p.device == Device::gpu;
    SharedFrame shared{gpu ? k_gpu_tile_w : k_cpu_tile, gpu ? k_gpu_tile_h : k_cpu_tile, p.camera, p.settings};
    world.broadcast(&shared, sizeof shared);
    std::unique_ptr<TileWorkers> workers;
    const SceneView view = make_view(p.scene);
    try {
        if (shared.camera.width != p.camera.width || shared.camera.height != p.camera.height ||
            shared.settings.depth != p.settings.depth) {
            GPURT_THROW(UsageError, opt.scene_path + ": this rank reads a different frame (size or depth) than rank 0");
        }
        const TileGrid grid(shared.camera.width, shared.camera.height, shared.tile_w, shared.tile_h);
        std::vector<int> devices = p.devices;
        if (gpu && devices.empty()) {
            // Ranks sharing a host share its GPUs out by their local rank.
            std::string why;
            const int count = std::max(gpu_backend()->device_count(why), 1);
            const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_RANK");
            devices.push_back(local ? std::atoi(local) % count : 0);
        }
        workers = make_tile_workers(gpu ? "gpu" : "cpu", view, shared.camera, shared.settings, devices, opt.threads,
                                    grid.max_tile_values());
    } catch (...) { error = std::current_exception(); }
    if (const int code = world.agree(error, 0, nullptr)) return code;

    const TileGrid grid(shared.camera.width, shared.camera.height, shared.tile_w, shared.tile_h);
    ProgressLine progress(root ? ProgressLine::mode_for(opt.quiet, opt.progress) : ProgressLine::Mode::off);
    Film film;
    RayCounts counts{};
    std::vector<int> tiles_per_rank;
    const Clock::time_point t_render = Clock::now();
    error = world.render(
        *workers, grid, film,
        [&progress](int done, int total) {
            progress.update(done, total);
            return interrupt_signal() == 0;
        },
        [] { return interrupt_signal() == 0; }, counts, tiles_per_rank);
    progress.finish();
    const double render_ms = ms_since(t_render);
    if (const int code = world.agree(error, interrupt_signal(), &any_sig)) return code;
    if (any_sig) return root ? report_interrupt(any_sig, "no image written") : exit_for_signal(any_sig);
    if (!root) return k_exit_ok;  // rank 0 alone writes

    const Clock::time_point t_write = Clock::now();
    RenderOutput result;
    result.film = std::move(film);
    if (const int s = write_image(result, opt)) return report_interrupt(s, "no image written");
    const double write_ms = ms_since(t_write);
    if (opt.stats) {
        const std::string text = "mpi, " + std::to_string(world.size()) + " ranks, tiles " +
                                 std::to_string(grid.tile_w) + "x" + std::to_string(grid.tile_h) + " per rank " +
                                 join_ints(tiles_per_rank, " ") + "; rank 0: " + workers->describe();
        print_stats(opt, p.scene, shared.camera, shared.settings, text, p.read_ms, p.accel_ms, render_ms, write_ms,
                    counts);
    }
    if (const int s = interrupt_signal())
        return report_interrupt(s, ("the image was written to " + opt.output_path).c_str());
    print_note(opt, p.note);
    return k_exit_ok;
}

}  // namespace

int run_render(const RenderOptions& opt) {
    install_interrupt_handlers();
    // Under mpirun (in a build with MPI) the ranks render together; else gpurt renders alone.
    if (const std::unique_ptr<World> world = join_world()) return run_render_world(opt, *world);

    Prepared p;
    if (const int sig = prepare(opt, true, p)) return report_interrupt(sig, "no image written");

    RenderRequest request;
    request.backend = p.device == Device::gpu ? "gpu" : "cpu";
    request.devices = p.devices;
    request.threads = opt.threads;
    {
        // An 8-bit output is converted on the device where it renders whole frames.
        const OutputOptions o = output_options(opt);
        request.bytes = output_format_for(opt.output_path).eight_bit;
        request.transform = o.transform;
    }
    ProgressLine progress(ProgressLine::mode_for(opt.quiet, opt.progress));
    request.progress = [&progress](int done, int total) {
        progress.update(done, total);
        return interrupt_signal() == 0;
    };
    const Clock::time_point t_render = Clock::now();
    const RenderOutput r = render(p.scene, p.camera, p.settings, request);
    progress.finish();
    const double render_ms = ms_since(t_render);
    if (const int sig = interrupt_signal()) return report_interrupt(sig, "no image written");

    const Clock::time_point t_write = Clock::now();
    if (const int sig = write_image(r, opt)) return report_interrupt(sig, "no image written");
    const double write_ms = ms_since(t_write);

    if (opt.stats)
        print_stats(opt, p.scene, p.camera, p.settings, r.description, p.read_ms, p.accel_ms, render_ms, write_ms,
                    r.counts);
    // A signal after the final rename: the image is complete and in place.
    if (const int sig = interrupt_signal()) {
        return report_interrupt(sig, ("the image was written to " + opt.output_path).c_str());
    }
    print_note(opt, p.note);
    return k_exit_ok;
}

}  // namespace gpurt::cli
