// `gpurt render` (see render_command.hpp and docs/cli.md).
#include "render_command.hpp"

#include "device_list.hpp"
#include "exit_codes.hpp"
#include "interrupt.hpp"
#include "progress.hpp"

#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/error.hpp"
#include "gpurt/film.hpp"
#include "gpurt/io/image_write.hpp"
#include "gpurt/io/parallel_for.hpp"
#include "gpurt/io/png.hpp"
#include "gpurt/io/quick_look.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/render/ranks.hpp"
#include "gpurt/render/renderer.hpp"
#if GPURT_CLI_HAS_MPI
#include "gpurt/mpi/ranks.hpp"
#endif

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <future>
#include <memory>
#include <system_error>
#include <thread>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace gpurt::cli {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

/// When the program started, as near as C++ can tell: the static initialisation of this file
/// (after the loader, before main). --stats's `wall` counts from here.
const Clock::time_point g_program_start = Clock::now();

/// Fails fast, before any rendering, when OUT cannot be written: an unknown extension or an
/// option that does not apply to its format (UsageError), a device, FIFO or socket
/// (UsageError), a missing or unwritable folder or a folder as OUT (IoError); docs/cli.md.
void check_output_path(const RenderOptions& opt) { resolve_output_options(opt.output, opt.output_path); }

bool is_obj_path(const std::string& path);

/// The output flags in effect: a quick look (an OBJ or glTF model, no scene file) is written
/// sRGB-encoded unless --encoding says otherwise (a picture for a screen); a scene file keeps
/// the thesis's linear bytes (SPEC §8.7).
OutputFlags output_flags(const RenderOptions& opt) {
    OutputFlags flags = opt.output;
    if (flags.encoding.empty() && is_obj_path(opt.scene_path)) {
        try {
            if (output_format_for(opt.output_path).eight_bit) flags.encoding = "srgb";
        } catch (const UsageError&) {
            // an unknown extension: resolve_output_options reports it, after the folder checks
        }
    }
    return flags;
}

/// The output options of OUT's format (resolve_output_options over output_flags).
OutputOptions output_options(const RenderOptions& opt) {
    return resolve_output_options(output_flags(opt), opt.output_path);
}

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

/// The meshes that are not in the repository and that tools/fetch-meshes.sh puts into
/// scenes/meshes/ (keep the two lists equal; tests/cli/cli_test.sh's missing_big_mesh checks).
constexpr const char* k_fetched_meshes[] = {"dragon_vrip.obj"};

/// When `message` (a failed scene read) is about a mesh of k_fetched_meshes that is missing,
/// the one command that fetches it, as the user can type it from here: the script beside the
/// scene's folder (scenes/../tools/fetch-meshes.sh) if there is one. Empty otherwise.
std::string fetch_hint(const std::string& scene_path, const std::string& message) {
    bool missing = false;
    for (const char* mesh : k_fetched_meshes) {
        if (message.find(mesh) != std::string::npos && message.find("cannot open") != std::string::npos) missing = true;
    }
    if (!missing) return {};
    const std::string::size_type slash = scene_path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : scene_path.substr(0, slash);
    // The scene's folder is the repository's scenes/; the script is in its tools/.
    std::string script = dir + "/../tools/fetch-meshes.sh";
    if (dir == ".") {
        script = "../tools/fetch-meshes.sh";
    } else if (dir == "scenes") {
        script = "tools/fetch-meshes.sh";
    } else if (dir.size() > 7 && dir.compare(dir.size() - 7, 7, "/scenes") == 0) {
        script = dir.substr(0, dir.size() - 6) + "tools/fetch-meshes.sh";
    }
    struct stat st {};
    if (::stat(script.c_str(), &st) != 0)
        return "; this mesh is not in the repository: run tools/fetch-meshes.sh of gpurt's repository to fetch it";
    return "; this mesh is not in the repository: run " + script + " to fetch it";
}

/// True for a path ending in ".obj", ".gltf" or ".glb" (any case): `gpurt render model.obj`
/// (or model.glb) renders a quick look.
bool is_obj_path(const std::string& path) {
    if (is_gltf_path(path)) return true;
    if (path.size() < 4) return false;
    std::string ext = path.substr(path.size() - 4);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".obj";
}

void print_stats(const RenderOptions& opt, const Scene& scene, const Camera& cam, const RenderSettings& settings,
                 const RenderOutput& r, bool device_bvh, double read_ms, double accel_ms, double render_ms,
                 double write_ms, double wall_ms) {
    const std::string& device_text = r.description;
    const RayCounts& counts = r.counts;
    // With -o - the image is on stdout: the statistics go to stderr.
    std::FILE* out = opt.output_path == "-" ? stderr : stdout;
    const auto print = [out](const char* format, auto... args) { std::fprintf(out, format, args...); };
    const auto count = [](std::size_t n, const char* one, const char* many) {
        return std::to_string(n) + " " + (n == 1 ? one : many);
    };
    print("scene       %s: %s, %s, %s; %dx%d, depth %d\n", opt.scene_path.c_str(),
          count(scene.spheres.size(), "sphere", "spheres").c_str(),
          count(scene.triangles.size(), "triangle", "triangles").c_str(),
          count(scene.lights.size() + scene.area_lights.size() + scene.spot_lights.size() +
                    scene.directional_lights.size(),
                "light", "lights")
              .c_str(),
          cam.width, cam.height, settings.depth);
    print("device      %s\n", device_text.c_str());
    print("output      %s: %s\n", opt.output_path.c_str(), describe_output(output_flags(opt), opt.output_path).c_str());
    print("read        %10.3f ms\n", read_ms);
    if (device_bvh) {  // built on the GPU inside the render: its time is part of render's too
        print("accel       %10.3f ms (bvh built on the gpu%s)\n", r.device_bvh_ms,
              r.device_bvh_nodes == 0 ? "" : (", " + std::to_string(r.device_bvh_nodes) + " nodes").c_str());
    } else {
        print("accel       %10.3f ms (%s%s)\n", accel_ms, opt.accel.c_str(),
              scene.bvh.nodes.empty() ? "" : (", " + std::to_string(scene.bvh.nodes.size()) + " nodes").c_str());
    }
    print("render      %10.3f ms\n", render_ms);
    print("write       %10.3f ms\n", write_ms);
    print("wall        %10.3f ms (from the program's start to the file closed)\n", wall_ms);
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
    bool device_bvh = false;   ///< the GPU builds the BVH (--build); the scene then has none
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
/// Warnings and the fall-back note are printed only where `speaks`; `alone`: not one of
/// several MPI ranks (only then may the GPU build the BVH, --build). Returns the signal that
/// interrupted the read (0: none).
int prepare(const RenderOptions& opt, bool speaks, bool alone, Prepared& p) {
    ImageSize size{0, 0};
    if (!opt.size.empty()) size = parse_size(opt.size);
    if (speaks) check_output_path(opt);
    if (speaks) refuse_output_over_inputs(opt.output_path, {opt.scene_path});
    p.devices = resolve_devices(opt);
    if (opt.build == "gpu" && !alone)
        GPURT_THROW(UsageError, "--build gpu: under mpirun every rank builds its BVH on the CPU (--build cpu)");
    // The device check starts the GPU's driver (cuInit and the context: a few hundred ms in a
    // fresh process), so it runs on a thread of its own while the scene is read; should it fail
    // (--device gpu without a GPU), the read stops at its next MiB and that error is reported.
    // Under an address-space limit (docs/robustness.md), or where no thread starts, it runs
    // here, before the read, as it did before.
    std::shared_future<DeviceChoice> choice_f;
    if (p.devices.empty() && opt.device != "cpu" && !gpurt::detail::address_space_limited()) {
        try {
            choice_f = std::async(std::launch::async, choose_device, opt.device).share();
        } catch (const std::system_error&) {}
    }
    if (!choice_f.valid()) {
        const DeviceChoice now = p.devices.empty() ? choose_device(opt.device) : DeviceChoice{Device::gpu, {}};
        choice_f = std::async(std::launch::deferred, [now] { return now; }).share();
    }
    const auto device_failed = [&choice_f] {
        if (choice_f.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
        try {
            choice_f.get();
            return false;
        } catch (...) { return true; }
    };

    const Clock::time_point t_read = Clock::now();
    std::vector<std::string> warnings;
    // The readers ask the hook per MiB read, scanned or parsed, and per mesh (issue 10, item 6).
    SceneReadOptions read_opt;
    read_opt.control.cancel = [&device_failed] { return interrupt_signal() != 0 || device_failed(); };
    try {
        p.scene = is_obj_path(opt.scene_path) ? quick_look_scene(opt.scene_path, 1280, 720, read_opt.control, &warnings)
                                              : read_scene_file(opt.scene_path, &warnings, read_opt);
    } catch (const Cancelled&) {
        if (device_failed()) choice_f.get();  // rethrows the device check's error
        return interrupt_signal();
    } catch (const IoError& e) {
        const std::string hint = fetch_hint(opt.scene_path, e.what());
        if (hint.empty()) throw;
        GPURT_THROW(IoError, e.what() + hint);
    } catch (const InputError& e) {
        const std::string hint = fetch_hint(opt.scene_path, e.what());
        if (hint.empty()) throw;
        GPURT_THROW(UsageError, e.what() + hint);
    }
    p.read_ms = ms_since(t_read);
    const DeviceChoice choice = choice_f.get();  // rethrows the device check's error
    p.device = choice.device;
    // --build gpu asks for what only the GPU path does.
    if (opt.build == "gpu" && p.device != Device::gpu)
        GPURT_THROW(UsageError, "--build gpu: the BVH is built on the GPU only when the GPU renders (--device gpu)");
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
    // --build: the GPU builds its own tree after the upload (cuda/bvh_build.cuh), where it
    // renders alone (not under mpirun) and the scene has no format 1.3 shapes.
    if (opt.build == "gpu" && !scene.shapes.empty())
        GPURT_THROW(UsageError,
                    "--build gpu: the GPU builder takes spheres and triangles only; this scene has "
                    "format 1.3 shapes (--build cpu)");
    p.device_bvh = opt.accel == "bvh" && opt.build != "cpu" && p.device == Device::gpu && alone && scene.shapes.empty();
    if (opt.accel == "bvh" && !p.device_bvh) {
        BvhBuildOptions bvh_opt;
        bvh_opt.threads = opt.threads;  // the CPU threads also build; 0 = all cores
        // The GPU traces the binary nodes only: collapse to the wide tree for the CPU alone.
        bvh_opt.host_wide = p.device == Device::cpu;
        build_scene_bvh(scene, bvh_opt);
    }
    p.accel_ms = ms_since(t_accel);
    return 0;
}

/// The ranks of `mpirun -n K gpurt render` (docs/multi-gpu.md): null when gpurt was not
/// started by an MPI launcher, and always in a build without MPI (which says so once).
std::unique_ptr<Ranks> join_ranks() {
#if GPURT_CLI_HAS_MPI
    return mpi::join();
#else
    if (started_by_mpi_launcher() && launched_ranks() > 1) {
        std::fprintf(stderr,
                     "gpurt: warning: started by an MPI launcher, but this gpurt was built without MPI "
                     "(GPURT_ENABLE_MPI); every rank renders the whole frame alone\n");
    }
    return nullptr;
#endif
}

/// `mpirun -n K gpurt render ...`: every rank prepares (each reads the scene), the ranks
/// agree, render the frame with the library's "mpi" backend (which agrees again); rank 0
/// writes the image and alone prints. A failure on any rank ends every rank: rank 0 reports
/// it, the others end with its status, silently.
int run_render_ranks(const RenderOptions& opt, Ranks& ranks) {
    const bool root = ranks.rank() == 0;
    try {
        Prepared p;
        int sig = 0;
        std::exception_ptr error;
        try {
            sig = prepare(opt, root, false, p);
        } catch (...) { error = std::current_exception(); }
        if (const int any = ranks.agree(error, sig))
            return root ? report_interrupt(any, "no image written") : exit_for_signal(any);

        RenderRequest request;
        request.backend = "mpi";
        request.ranks = &ranks;
        request.rank_backend = p.device == Device::gpu ? "gpu" : "cpu";
        request.devices = p.devices;
        request.threads = opt.threads;
        ProgressLine progress(root ? ProgressLine::mode_for(opt.quiet, opt.progress) : ProgressLine::Mode::off);
        request.progress = [&progress](int done, int total) {
            progress.update(done, total);
            return interrupt_signal() == 0;
        };
        request.cancel = [] { return interrupt_signal() != 0; };
        const Clock::time_point t_render = Clock::now();
        const RenderOutput r = render(p.scene, p.camera, p.settings, request);
        progress.finish();
        const double render_ms = ms_since(t_render);
        if (const int any = ranks.agree(nullptr, interrupt_signal()))
            return root ? report_interrupt(any, "no image written") : exit_for_signal(any);
        if (!root) return k_exit_ok;  // rank 0 alone writes

        const Clock::time_point t_write = Clock::now();
        if (const int s = write_image(r, opt)) return report_interrupt(s, "no image written");
        const double write_ms = ms_since(t_write);
        if (opt.stats)
            print_stats(opt, p.scene, p.camera, p.settings, r, p.device_bvh, p.read_ms, p.accel_ms, render_ms, write_ms,
                        ms_since(g_program_start));
        if (const int s = interrupt_signal())
            return report_interrupt(s, ("the image was written to " + opt.output_path).c_str());
        print_note(opt, p.note);
        return k_exit_ok;
    } catch (...) {
        if (root) throw;  // main() reports it
        return report_of(std::current_exception()).status;
    }
}

}  // namespace

int run_render(const RenderOptions& opt) {
    install_interrupt_handlers();
    // Under mpirun (in a build with MPI) the ranks render together; else gpurt renders alone.
    if (const std::unique_ptr<Ranks> ranks = join_ranks()) return run_render_ranks(opt, *ranks);

    Prepared p;
    if (const int sig = prepare(opt, true, true, p)) return report_interrupt(sig, "no image written");

    RenderRequest request;
    request.backend = p.device == Device::gpu ? "gpu" : "cpu";
    request.device_bvh = p.device_bvh;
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
    const double wall_ms = ms_since(g_program_start);

    if (opt.stats)
        print_stats(opt, p.scene, p.camera, p.settings, r, p.device_bvh, p.read_ms, p.accel_ms, render_ms, write_ms,
                    wall_ms);
    // A signal after the final rename: the image is complete and in place.
    if (const int sig = interrupt_signal()) {
        return report_interrupt(sig, ("the image was written to " + opt.output_path).c_str());
    }
    print_note(opt, p.note);
    return k_exit_ok;
}

}  // namespace gpurt::cli
