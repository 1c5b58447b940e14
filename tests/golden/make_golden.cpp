// make_golden: renders scene files with the CPU renderer to PNG, for the golden references.
//
//   make_golden SCENE OUT.png [WIDTH HEIGHT]   one scene (default: the scene's own size)
//   make_golden --refs SOURCE_DIR              every case of golden_cases.hpp (both lists) into
//                                              SOURCE_DIR/tests/golden/ref/<name>.png
//
// Regenerating references is a deliberate act: look at every image it writes before
// committing them (tests/golden/README.md).
#include "golden_cases.hpp"

#include "gpurt/cpu/render.hpp"
#include "gpurt/io/png.hpp"
#include "gpurt/io/scene_file.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

void render_to(const std::string& scene_file, const std::string& out, int width, int height) {
    std::vector<std::string> warnings;
    gpurt::Scene scene = gpurt::read_scene_file(scene_file, &warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "%s\n", w.c_str());
    if (width > 0) golden::set_image_size(scene, width, height);
    gpurt::Image image;
    gpurt::render_cpu(gpurt::make_view(scene), scene.camera, scene.settings, image);
    gpurt::write_png(image, out);
    std::printf("%s -> %s (%dx%d, depth %d)\n", scene_file.c_str(), out.c_str(), image.width, image.height,
                scene.settings.depth);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc == 3 && std::string(argv[1]) == "--refs") {
            const std::string dir = argv[2];
            for (const golden::Case& c : golden::k_cases)
                render_to(golden::scene_path(dir, c), golden::ref_path(dir, c), c.width, c.height);
            for (const golden::Case& c : golden::k_cases_13)
                render_to(golden::scene_path(dir, c), golden::ref_path(dir, c), c.width, c.height);
            return 0;
        }
        if (argc == 3 || argc == 5) {
            const int w = argc == 5 ? std::atoi(argv[3]) : 0, h = argc == 5 ? std::atoi(argv[4]) : 0;
            if (argc == 5 && (w <= 0 || h <= 0)) {
                std::fprintf(stderr, "make_golden: bad size\n");
                return 2;
            }
            render_to(argv[1], argv[2], w, h);
            return 0;
        }
        std::fprintf(stderr, "usage: make_golden SCENE OUT.png [WIDTH HEIGHT] | make_golden --refs SOURCE_DIR\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_golden: %s\n", e.what());
        return 2;
    }
}
