// Scene file version 1.2 (SPEC §8): every new key read into its field, every bad value an
// error on its line, 1.2 keys and blocks refused in 1.0 and 1.1 files naming version 1.2,
// comments, optional header counts, the look-at camera (numbers worked out by hand), OBJ vn
// and vt, computed smooth normals of a tetrahedron, and image textures (a 2 × 2 PNG written
// here) with their sRGB decode.
#include "gpurt/io/png.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using gpurt::InputError;
using gpurt::IoError;
using gpurt::Scene;
using gpurt::Vec3;

const char* const k_look_at_camera =
    "<Camera>\n"
    "position: 0, 0, 0\n"
    "look at: 0, 0, -1\n"
    "up: 0, 1, 0\n"
    "fov: 90\n"
    "<end>\n";

/// A 1.2 scene without counts: the camera, a <Screen> with `screen` added, one material with
/// `material` added, then `tail`.
std::string s12(const std::string& screen = "", const std::string& material = "", const std::string& tail = "",
                const std::string& camera = k_look_at_camera, const std::string& header = "") {
    return "scene file version 1.2\n" + header + camera +
           "<Screen>\nwidth: 100\nheight: 100\ndepth: 2\n" + screen +
           "<end>\n"
           "<Material>\nshininess: 10\nspecular: 0.5\nreflection: 0\nrefraction: 1.5\ntransparency: 0\n" +
           material + "<end>\n" + tail;
}

const char* const k_sphere = "<Sphere>\nposition: 0, 0, -5\nradius: 1\ncolor: 1, 1, 1\nmaterial: 1\n<end>\n";

/// 1-based number of the first line of `text` that contains `needle` (0: none).
int line_of(const std::string& text, const std::string& needle) {
    std::istringstream in(text);
    std::string l;
    for (int n = 1; std::getline(in, l); ++n)
        if (l.find(needle) != std::string::npos) return n;
    return 0;
}

std::string temp_dir() {
    static std::string dir;
    if (dir.empty()) {
        char tmpl[] = "/tmp/gpurt_scene12_XXXXXX";
        const char* d = mkdtemp(tmpl);
        if (!d) std::abort();
        dir = d;
    }
    return dir;
}

void write_file(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

Scene parse(const std::string& text, const std::string& name = "scene.txt") {
    return gpurt::parse_scene_text(text, name);
}

/// What parsing `text` throws (InputError or IoError), "" when it parses.
std::string error_of(const std::string& text, const std::string& name = "scene.txt") {
    try {
        parse(text, name);
    } catch (const InputError& e) {
        return e.what();
    } catch (const IoError& e) {
        return e.what();
    }
    return "";
}

/// `error_of(text)` starts with "scene.txt:LINE: " where LINE is that of `needle`, and holds `part`.
void expect_error_at(const std::string& text, const std::string& needle, const std::string& part) {
    const std::string e = error_of(text);
    const std::string where = "scene.txt:" + std::to_string(line_of(text, needle)) + ": ";
    EXPECT_EQ(e.rfind(where, 0), 0u) << "error: " << e << "\nexpected at: " << where;
    EXPECT_NE(e.find(part), std::string::npos) << "error: " << e << "\nexpected to hold: " << part;
}

void expect_vec(const Vec3& v, float x, float y, float z, float tol = 1e-6f) {
    EXPECT_NEAR(v.x, x, tol);
    EXPECT_NEAR(v.y, y, tol);
    EXPECT_NEAR(v.z, z, tol);
}

float srgb_to_linear(int byte) {  // SPEC §8.5, written out here
    const double c = byte / 255.0;
    return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

/// A 2 × 2 PNG: row 0 (top) red, green; row 1 blue, grey 128.
std::string two_by_two_png() {
    gpurt::Image img(2, 2);
    const std::uint8_t px[4][3] = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {128, 128, 128}};
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) img.rgb[3 * i + c] = px[i][c];
    return gpurt::encode_png(img);
}

}  // namespace

// ---- §8.0 ------------------------------------------------------------------------------

TEST(Scene12, LookAtCameraNumbersByHand) {
    // d = (0,0,-1); r = d x up = (0,0,-1) x (0,1,0) = (1,0,0); u = r x d = (0,1,0);
    // zoom = (100/2)/tan(45°) = 50.
    const Scene s = parse(s12());
    expect_vec(s.camera.position, 0, 0, 0);
    expect_vec(s.camera.dir, 0, 0, -1);
    expect_vec(s.camera.right, 1, 0, 0);
    expect_vec(s.camera.up, 0, 1, 0);
    EXPECT_NEAR(s.camera.zoom, 50.0f, 1e-4f);
    EXPECT_EQ(s.camera.width, 100);
    EXPECT_EQ(s.camera.height, 100);
}

TEST(Scene12, LookAtCameraUpNeedNotBePerpendicularOrUnit) {
    // position 1,2,3 looking along +x; up (0, 3, 5) is not perpendicular to d = (1,0,0):
    // r = normalize(d x up) = normalize((0*5-0*3, 0*0-1*5, 1*3-0*0)) = (0,-5,3)/sqrt(34);
    // u = r x d = (0, 3, 5)/sqrt(34); zoom at height 100, fov 60: 50/tan(30°) = 86.60254.
    const std::string cam = "<Camera>\nposition: 1, 2, 3\nlook at: 11, 2, 3\nup: 0, 3, 5\nfov: 60\n<end>\n";
    const Scene s = parse(s12("", "", "", cam));
    const float k = 1.0f / std::sqrt(34.0f);
    expect_vec(s.camera.dir, 1, 0, 0);
    expect_vec(s.camera.right, 0, -5 * k, 3 * k);
    expect_vec(s.camera.up, 0, 3 * k, 5 * k);
    EXPECT_NEAR(s.camera.zoom, 86.60254f, 1e-3f);
}

TEST(Scene12, LookAtCameraSeesTheScreenWhereverItIs) {
    // <Screen> before <Camera>: the zoom still comes from its height.
    const std::string text = "scene file version 1.2\n<Screen>\nwidth: 10\nheight: 20\ndepth: 0\n<end>\n" +
                             std::string(k_look_at_camera);
    EXPECT_NEAR(parse(text).camera.zoom, 10.0f, 1e-5f);
}

TEST(Scene12, LookAtCameraErrors) {
    const auto cam = [](const std::string& look, const std::string& up, const std::string& fov) {
        return "<Camera>\nposition: 1, 1, 1\nlook at: " + look + "\nup: " + up + "\nfov: " + fov + "\n<end>\n";
    };
    expect_error_at(s12("", "", "", cam("1, 1, 1", "0, 1, 0", "45")), "look at:", "camera look at equals position");
    expect_error_at(s12("", "", "", cam("1, 5, 1", "0, 2, 0", "45")), "up:", "camera up is parallel");
    expect_error_at(s12("", "", "", cam("1, 5, 1", "0, 0, 0", "45")), "up:", "camera up must be a non-zero vector");
    expect_error_at(s12("", "", "", cam("0, 0, 0", "0, 1, 0", "0")), "fov:", "camera fov");
    expect_error_at(s12("", "", "", cam("0, 0, 0", "0, 1, 0", "180")), "fov:", "must be > 0 and < 180");
    expect_error_at(s12("", "", "", cam("0, 0, 0", "0, 1, 0", "-3")), "fov:", "must be > 0 and < 180");
    expect_error_at(s12("", "", "", cam("0, 0, 0", "0, 1, 0", "wide")), "fov:", "camera fov must be a decimal");
    // |cos| just inside 0.9999 is fine: up = (0.01, 1, 0) against d = (0, 1, 0) is 0.99995 -> refused,
    // (0.02, 1, 0) is 0.9998 -> taken.
    expect_error_at(s12("", "", "", cam("1, 5, 1", "0.01, 1, 0", "45")), "up:", "parallel");
    EXPECT_EQ(error_of(s12("", "", "", cam("1, 5, 1", "0.02, 1, 0", "45"))), "");
}

TEST(Scene12, CameraFormsDoNotMix) {
    const std::string mixed =
        "<Camera>\nposition: 0, 0, 0\nlook at: 0, 0, -1\ndirection: 0, 0, -1\nup: 0, 1, 0\nfov: 40\n<end>\n";
    expect_error_at(s12("", "", "", mixed), "direction:",
                    "camera 'direction' belongs to the vector form, but 'look at' (line 4) to the look-at form");
}

TEST(Scene12, CameraFormsDoNotMixMessage) {
    const std::string mixed =
        "<Camera>\nposition: 0, 0, 0\nzoom: 40\nfov: 40\n<end>\n";
    const std::string text = s12("", "", "", mixed);
    EXPECT_EQ(error_of(text), "scene.txt:5: camera 'fov' belongs to the look-at form, but 'zoom' (line 4) to the "
                              "vector form: give either position, direction, up direction, right direction, zoom or "
                              "position, look at, up, fov");
}

TEST(Scene12, LookAtCameraMissingKey) {
    const std::string cam = "<Camera>\nposition: 0, 0, 0\nlook at: 0, 0, -1\nfov: 40\n<end>\n";
    EXPECT_EQ(error_of(s12("", "", "", cam)),
              "scene.txt:2: <Camera> is missing key 'up' (required: position, look at, up, fov; or the vector form: "
              "position, direction, up direction, right direction, zoom)");
    const std::string none = "<Camera>\nposition: 0, 0, 0\n<end>\n";
    EXPECT_EQ(error_of(s12("", "", "", none)),
              "scene.txt:2: <Camera> is missing key 'direction' (required: position, direction, up direction, right "
              "direction, zoom; or the look-at form: position, look at, up, fov)");
}

TEST(Scene12, VectorCameraStillReadsIn12) {
    const std::string cam =
        "<Camera>\nposition: 0, 0, 10\ndirection: 0, 0, -2\nup direction: 0, 3, 0\nright direction: 4, 0, 0\n"
        "zoom: 123\n<end>\n";
    const Scene s = parse(s12("", "", "", cam));
    expect_vec(s.camera.dir, 0, 0, -1);
    expect_vec(s.camera.up, 0, 1, 0);
    expect_vec(s.camera.right, 1, 0, 0);
    EXPECT_EQ(s.camera.zoom, 123.0f);
}

TEST(Scene12, Comments) {
    const std::string text =
        "scene file version 1.2\n"
        "# a whole-line comment\n"
        "Number of lights: 0 # after a count\n"
        "   # indented\n"
        "<Camera> # after a tag\n"
        "position: 0, 0, 0   # after a value\n"
        "look at: 0, 0, -1#no space\n"
        "up: 0, 1, 0\n"
        "fov: 90\n"
        "<end>\n"
        "<Screen>\nwidth: 100\nheight: 100\ndepth: 2 #\n<end>\n"
        "#<Sphere>\n";
    const Scene s = parse(text);
    EXPECT_NEAR(s.camera.zoom, 50.0f, 1e-4f);
    EXPECT_EQ(s.settings.depth, 2);
    // The version line stays alone; in 1.1 a '#' is no comment.
    EXPECT_NE(error_of("scene file version 1.2 # x\n").find("scene.txt:1: expected the header line"),
              std::string::npos);
    EXPECT_NE(error_of("scene file version 1.1\n# x\n").find("scene.txt:2: expected the header line 'Number of lights"),
              std::string::npos);
}

TEST(Scene12, HeaderCountsAreOptional) {
    // None given.
    EXPECT_EQ(parse(s12("", "", k_sphere)).spheres.size(), 1u);
    // Only objects.
    EXPECT_EQ(parse(s12("", "", k_sphere, k_look_at_camera, "Number of objects: 1\n")).spheres.size(), 1u);
    // All three, in order.
    EXPECT_EQ(error_of(s12("", "", k_sphere, k_look_at_camera,
                           "Number of lights: 0\nNumber of objects: 1\nNumber of materials: 1\n")),
              "");
    // Lights and materials, objects left out.
    EXPECT_EQ(error_of(s12("", "", k_sphere, k_look_at_camera, "Number of lights: 0\nNumber of materials: 1\n")), "");
    // Those given must equal what the file defines.
    EXPECT_EQ(error_of(s12("", "", k_sphere, k_look_at_camera, "Number of objects: 2\n")),
              "scene.txt: header says 2 objects, file defines 1");
    EXPECT_EQ(error_of(s12("", "", k_sphere, k_look_at_camera, "Number of materials: 3\n")),
              "scene.txt: header says 3 materials, file defines 1");
    // Order kept; a count after the body started is out of place.
    EXPECT_EQ(error_of(s12("", "", k_sphere, k_look_at_camera, "Number of objects: 1\nNumber of lights: 0\n")),
              "scene.txt:3: header line 'Number of lights: 0' is out of order: the count lines that are given come "
              "in the order lights, objects, materials, each at most once");
    const std::string late = s12("", "", k_sphere + std::string("Number of lights: 0\n"));
    expect_error_at(late, "Number of lights", "is out of place");
    // A bad count is still a bad count.
    expect_error_at(s12("", "", "", k_look_at_camera, "Number of objects: many\n"), "Number of objects",
                    "the number of objects must be a decimal integer >= 0, got 'many'");
    // Nothing after the version line but counts: no camera.
    EXPECT_EQ(error_of("scene file version 1.2\nNumber of lights: 0\n"),
              "scene.txt: no <Camera> block: exactly one is required");
}

// ---- §8.1, §8.2, §8.6 <Screen> keys -----------------------------------------------------

TEST(Scene12, ScreenKeys) {
    const Scene d = parse(s12());
    EXPECT_EQ(d.settings.samples, 1);
    EXPECT_FALSE(d.settings.jitter);
    EXPECT_EQ(d.settings.seed, 0u);
    expect_vec(d.settings.background, 0, 0, 0, 0);
    EXPECT_FALSE(d.settings.filtered_shadows);
    const Scene s =
        parse(s12("samples: 16\njitter: on\nseed: 4294967295\nbackground: 0.1, 0.2, 3\nshadows: filtered\n"));
    EXPECT_EQ(s.settings.samples, 16);
    EXPECT_TRUE(s.settings.jitter);
    EXPECT_EQ(s.settings.seed, 4294967295u);
    expect_vec(s.settings.background, 0.1f, 0.2f, 3.0f, 0);
    EXPECT_TRUE(s.settings.filtered_shadows);
    const Scene o = parse(s12("samples: 1024\njitter: off\nseed: 0\nshadows: hard\n"));
    EXPECT_EQ(o.settings.samples, 1024);
    EXPECT_FALSE(o.settings.jitter);
    EXPECT_FALSE(o.settings.filtered_shadows);
}

TEST(Scene12, ScreenKeyErrors) {
    for (const char* bad : {"0", "2", "5", "1025", "2048", "-4", "4.0", "x"}) {
        SCOPED_TRACE(bad);
        const std::string t = s12(std::string("samples: ") + bad + "\n");
        expect_error_at(t, "samples:", "screen samples must");
    }
    expect_error_at(s12("samples: 5\n"), "samples:", "screen samples must be a square k*k in 1..1024 (1, 4, 9, 16, ...), got 5");
    expect_error_at(s12("jitter: yes\n"), "jitter:", "screen jitter must be 'on' or 'off', got 'yes'");
    expect_error_at(s12("seed: 4294967296\n"), "seed:", "screen seed must be an integer in 0..4294967295");
    expect_error_at(s12("seed: -1\n"), "seed:", "screen seed must be an integer in 0..4294967295");
    expect_error_at(s12("seed: 1.5\n"), "seed:", "screen seed must be an integer");
    expect_error_at(s12("background: 0, -0.1, 0\n"), "background:", "screen background components must be >= 0");
    expect_error_at(s12("background: 0, 0\n"), "background:", "must be 3 numbers");
    expect_error_at(s12("shadows: soft\n"), "shadows:", "screen shadows must be 'hard' or 'filtered', got 'soft'");
    EXPECT_NE(error_of(s12("samples: 4\nsamples: 4\n")).find("duplicate key 'samples' in <Screen>"),
              std::string::npos);
    expect_error_at(s12("sample: 4\n"), "sample:", "did you mean 'samples'?");
}

// ---- §8.3 <AreaLight> ---------------------------------------------------------------------

TEST(Scene12, AreaLight) {
    const std::string tail =
        "<Light>\nposition: 0, 9, 0\ncolor: 1, 1, 1\n<end>\n"
        "<AreaLight>\ncorner: -1, 5, -1\nedge1: 2, 0, 0\nedge2: 0, 0, 2\ncolor: 2, 2, 1.5\nsamples: 4, 3\n"
        "<next>\ncorner: 0, 1, 0\nedge1: 0, 1, 0\nedge2: 1, 0, 0\ncolor: 1, 1, 1\nsamples: 1, 64\njitter: on\n<end>\n";
    const Scene s = parse(s12("", "", tail, k_look_at_camera, "Number of lights: 3\n"));
    ASSERT_EQ(s.lights.size(), 1u);
    ASSERT_EQ(s.area_lights.size(), 2u);
    const gpurt::AreaLight& a = s.area_lights[0];
    expect_vec(a.corner, -1, 5, -1, 0);
    expect_vec(a.edge1, 2, 0, 0, 0);
    expect_vec(a.edge2, 0, 0, 2, 0);
    expect_vec(a.color, 2, 2, 1.5f, 0);
    EXPECT_EQ(a.n1, 4u);
    EXPECT_EQ(a.n2, 3u);
    EXPECT_EQ(a.jitter, 0u);
    EXPECT_EQ(s.area_lights[1].n1, 1u);
    EXPECT_EQ(s.area_lights[1].n2, 64u);
    EXPECT_EQ(s.area_lights[1].jitter, 1u);
    // Each area light counts as one light.
    EXPECT_EQ(error_of(s12("", "", tail, k_look_at_camera, "Number of lights: 2\n")),
              "scene.txt: header says 2 lights, file defines 3");
}

TEST(Scene12, AreaLightErrors) {
    const auto area = [](const std::string& e1, const std::string& e2, const std::string& samples,
                         const std::string& extra = "") {
        return s12("", "", "<AreaLight>\ncorner: 0, 5, 0\nedge1: " + e1 + "\nedge2: " + e2 + "\ncolor: 1, 1, 1\n" +
                               samples + extra + "<end>\n");
    };
    expect_error_at(area("1, 0, 0", "2, 0, 0", "samples: 2, 2\n"), "edge2:", "area light edge1 x edge2 is zero");
    expect_error_at(area("0, 0, 0", "0, 0, 1", "samples: 2, 2\n"), "edge2:", "area light edge1 x edge2 is zero");
    expect_error_at(area("1, 0, 0", "0, 0, 1", "samples: 0, 2\n"), "samples:",
                    "area light samples must be two integers n1, n2 in 1..64, got 0, 2");
    expect_error_at(area("1, 0, 0", "0, 0, 1", "samples: 2, 65\n"), "samples:", "in 1..64");
    expect_error_at(area("1, 0, 0", "0, 0, 1", "samples: 4\n"), "samples:",
                    "area light samples must be 2 integers separated by a comma (n1, n2), got '4'");
    expect_error_at(area("1, 0, 0", "0, 0, 1", "samples: 2, 2.5\n"), "samples:", "area light samples must be an integer");
    expect_error_at(area("1, 0, 0", "0, 0, 1", "samples: 2, 2\n", "jitter: maybe\n"), "jitter:",
                    "area light jitter must be 'on' or 'off'");
    EXPECT_NE(error_of(area("1, 0, 0", "0, 0, 1", "samples: 2, 2\n", "color: 1, 1, 1\n")).find("duplicate key 'color'"),
              std::string::npos);
    const std::string missing = s12("", "", "<AreaLight>\ncorner: 0, 5, 0\nedge1: 1, 0, 0\nedge2: 0, 0, 1\ncolor: 1, 1, 1\n<end>\n");
    expect_error_at(missing, "<AreaLight>",
                    "<AreaLight> is missing key 'samples' (required: corner, edge1, edge2, color, samples)");
}

TEST(Scene12, AreaLightOverflowAndLimit) {
    const std::string far =
        s12("", "", "<AreaLight>\ncorner: 3e38, 0, 0\nedge1: 3e38, 0, 0\nedge2: 0, 0, 1\ncolor: 1, 1, 1\nsamples: 1, 1\n<end>\n");
    expect_error_at(far, "edge2:", "area light reaches beyond the range of a float");
    // Without the count line, more than k_max_lights lights (point and area together) is an error.
    std::string many;
    for (std::uint32_t i = 0; i < gpurt::k_max_lights; ++i) many += "<Light>\nposition: 0, 1, 0\ncolor: 1, 1, 1\n<end>\n";
    EXPECT_EQ(error_of(s12("", "", many)), "");
    const std::string over =
        s12("", "", many + "<AreaLight>\ncorner: 0, 5, 0\nedge1: 1, 0, 0\nedge2: 0, 0, 1\ncolor: 1, 1, 1\nsamples: 1, 1\n<end>\n");
    expect_error_at(
        over, "<AreaLight>",
        "the file defines more lights than the limit of 1024 (point, area, spot and directional lights together)");
}

// ---- §8.4, §8.6 <Material> keys -----------------------------------------------------------

TEST(Scene12, MaterialKeys) {
    const Scene d = parse(s12());
    EXPECT_EQ(d.materials[0].checker_size, 0.0f);
    EXPECT_EQ(d.materials[0].flags, 0u);
    expect_vec(d.materials[0].absorption, 0, 0, 0, 0);
    const Scene s = parse(s12("", "checker: 0.1, 0.2, 0.3\nchecker size: 2.5\nfresnel: on\nabsorption: 0, 0.5, 2\n"));
    const gpurt::Material& m = s.materials[0];
    expect_vec(m.checker, 0.1f, 0.2f, 0.3f, 0);
    EXPECT_EQ(m.checker_size, 2.5f);
    EXPECT_EQ(m.flags, gpurt::k_material_fresnel);
    expect_vec(m.absorption, 0, 0.5f, 2, 0);
    EXPECT_EQ(m.shininess, 10.0f);
    EXPECT_EQ(m.refraction, 1.5f);
    EXPECT_EQ(parse(s12("", "fresnel: off\n")).materials[0].flags, 0u);
}

TEST(Scene12, MaterialKeyErrors) {
    expect_error_at(s12("", "checker: 1, 1, 1\n"), "checker:",
                    "material 'checker' needs 'checker size': give both or neither");
    expect_error_at(s12("", "checker size: 1\n"), "checker size:",
                    "material 'checker size' needs 'checker': give both or neither");
    expect_error_at(s12("", "checker: 1, 1, 1\nchecker size: 0\n"), "checker size:",
                    "material checker size must be > 0, got 0");
    expect_error_at(s12("", "checker: 1, -1, 1\nchecker size: 1\n"), "checker:",
                    "material checker components must be >= 0");
    expect_error_at(s12("", "absorption: -0.5, 0, 0\n"), "absorption:", "material absorption components must be >= 0");
    expect_error_at(s12("", "fresnel: 1\n"), "fresnel:", "material fresnel must be 'on' or 'off', got '1'");
    expect_error_at(s12("", "checker size: nan\n"), "checker size:", "NaN and infinity are refused");
    expect_error_at(s12("", "chequer: 1, 1, 1\n"), "chequer:", "did you mean 'checker'?");
}

// ---- §8.5 <Triangle> normals --------------------------------------------------------------

TEST(Scene12, TriangleNormals) {
    const std::string tail =
        "<Triangle>\nvertices: 0, 0, 0; 1, 0, 0; 0, 1, 0\ncolor: 1, 1, 1\nmaterial: 1\n"
        "<next>\nvertices: 0, 0, 0; 1, 0, 0; 0, 1, 0\ncolor: 1, 1, 1\nmaterial: 1\nnormals: 0, 0, 2; 3, 0, 4; 0, -1, 0\n"
        "<end>\n";
    const Scene s = parse(s12("", "", tail));
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(s.triangles[0].shading, 0u);
    ASSERT_EQ(s.triangles[1].shading, 1u);
    ASSERT_EQ(s.triangle_shading.size(), 1u);
    const gpurt::TriangleShading& sh = s.triangle_shading[0];
    EXPECT_EQ(sh.flags, gpurt::k_shade_normals);
    EXPECT_EQ(sh.texture, gpurt::k_no_texture);
    expect_vec(sh.na, 0, 0, 1);
    expect_vec(sh.nb, 0.6f, 0, 0.8f);
    expect_vec(sh.nc, 0, -1, 0);
}

TEST(Scene12, TriangleNormalErrors) {
    const auto tri = [](const std::string& normals) {
        return s12("", "",
                   "<Triangle>\nvertices: 0, 0, 0; 1, 0, 0; 0, 1, 0\ncolor: 1, 1, 1\nmaterial: 1\nnormals: " +
                       normals + "\n<end>\n");
    };
    expect_error_at(tri("0, 0, 1; 0, 0, 0; 0, 0, 1"), "normals:", "triangle normal B must be a non-zero vector");
    expect_error_at(tri("0, 0, 1; 0, 0, 1"), "normals:",
                    "triangle normals must be 3 vectors separated by ';' (x, y, z; x, y, z; x, y, z), got 2");
    expect_error_at(tri("0, 0, 1; 0, 0, 1; 0, 0"), "normals:", "triangle normal C must be 3 numbers");
    expect_error_at(tri("0, 0, 1; 0, 0, 1; 0, 0, inf"), "normals:", "triangle normal C z must be a finite number");
}

// ---- 1.2 in 1.0 and 1.1 files -------------------------------------------------------------

TEST(Scene12, NewKeysAndBlocksNeedVersion12) {
    const std::string head11 =
        "scene file version 1.1\nNumber of lights: 0\nNumber of objects: 0\nNumber of materials: 1\n"
        "<Camera>\nposition: 0, 0, 0\ndirection: 0, 0, -1\nup direction: 0, 1, 0\nright direction: 1, 0, 0\n"
        "zoom: 50\n<end>\n";
    struct Case {
        const char* block;
        const char* key;
    };
    const Case cases[] = {
        {"<Screen>\nwidth: 10\nheight: 10\ndepth: 1\n", "samples: 4"},
        {"<Screen>\nwidth: 10\nheight: 10\ndepth: 1\n", "jitter: on"},
        {"<Screen>\nwidth: 10\nheight: 10\ndepth: 1\n", "seed: 3"},
        {"<Screen>\nwidth: 10\nheight: 10\ndepth: 1\n", "background: 0, 0, 0"},
        {"<Screen>\nwidth: 10\nheight: 10\ndepth: 1\n", "shadows: filtered"},
        {"<Material>\nshininess: 1\nspecular: 1\nreflection: 0\nrefraction: 1\ntransparency: 0\n", "checker: 1, 1, 1"},
        {"<Material>\nshininess: 1\nspecular: 1\nreflection: 0\nrefraction: 1\ntransparency: 0\n", "checker size: 1"},
        {"<Material>\nshininess: 1\nspecular: 1\nreflection: 0\nrefraction: 1\ntransparency: 0\n", "fresnel: on"},
        {"<Material>\nshininess: 1\nspecular: 1\nreflection: 0\nrefraction: 1\ntransparency: 0\n", "absorption: 1, 1, 1"},
        {"<Triangle>\nvertices: 0, 0, 0; 1, 0, 0; 0, 1, 0\ncolor: 1, 1, 1\nmaterial: 1\n", "normals: 0, 0, 1; 0, 0, 1; 0, 0, 1"},
        {"<Mesh>\nfile: a.obj\nmaterial: 1\n", "smooth: on"},
        {"<Mesh>\nfile: a.obj\nmaterial: 1\n", "texture: a.png"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.key);
        const std::string text = head11 + c.block + c.key + "\n<end>\n";
        const std::string key(c.key, std::string(c.key).find(':'));
        const std::string e = error_of(text);
        EXPECT_EQ(e.rfind("scene.txt:" + std::to_string(line_of(text, c.key)) + ": unknown key '" + key + "'", 0), 0u)
            << e;
        EXPECT_NE(e.find("; '" + key + "' needs 'scene file version 1.2'"), std::string::npos) << e;
        EXPECT_EQ(e.find(", samples"), std::string::npos) << "a 1.1 file's key list names no 1.2 key: " << e;
    }
    // The look-at camera.
    const std::string look = "scene file version 1.1\nNumber of lights: 0\nNumber of objects: 0\nNumber of materials: 0\n"
                             "<Camera>\nposition: 0, 0, 0\nlook at: 0, 0, -1\n";
    EXPECT_EQ(error_of(look),
              "scene.txt:7: unknown key 'look at' in <Camera> (expected one of: position, direction, up direction, "
              "right direction, zoom); 'look at' needs 'scene file version 1.2'");
    // <AreaLight> in 1.1 and 1.0.
    EXPECT_EQ(error_of(head11 + "<AreaLight>\n"),
              "scene.txt:12: unknown tag '<AreaLight>' (expected one of: <Camera>, <Screen>, <Light>, <Material>, "
              "<Sphere>, <Triangle>, <Mesh>); <AreaLight> needs 'scene file version 1.2'");
    std::string head10 = head11;
    head10[21] = '0';
    EXPECT_EQ(error_of(head10 + "<AreaLight>\n"),
              "scene.txt:12: unknown tag '<AreaLight>' (expected one of: <Camera>, <Screen>, <Light>, <Material>, "
              "<Sphere>, <Triangle>); <AreaLight> needs 'scene file version 1.2'");
    // Counts stay required before 1.2.
    EXPECT_EQ(error_of("scene file version 1.1\n<Camera>\n"),
              "scene.txt:2: expected the header line 'Number of lights: N', got '<Camera>'");
}

// ---- §8.5 meshes: vn, computed normals, textures ------------------------------------------

namespace {

const char* const k_tetra_obj =  // faces as in tests/unit/data/meshes/tetra.obj
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

std::string mesh_scene(const std::string& mesh_keys) {
    return s12("", "", "<Mesh>\n" + mesh_keys + "material: 1\n<end>\n");
}

}  // namespace

TEST(Scene12, SmoothComputedNormalsOfATetrahedron) {
    const std::string dir = temp_dir();
    write_file(dir + "/tetra.obj", k_tetra_obj);
    // (B-A)x(C-A) of the faces: f1 (0,0,-1), f2 (0,-1,0), f3 (-1,0,0), f4 (1,1,1).
    // Vertex 1 (faces 1,2,3): -(1,1,1)/√3; vertex 2 (1,2,4): (1,0,0); vertex 3 (1,3,4): (0,1,0);
    // vertex 4 (2,3,4): (0,0,1). Uniform scale 2 and a translation change none of them.
    const Scene s = parse(mesh_scene("file: tetra.obj\nsmooth: on\nscale: 2\nposition: 5, 0, 0\n"), dir + "/scene.txt");
    ASSERT_EQ(s.triangles.size(), 4u);
    ASSERT_EQ(s.triangle_shading.size(), 4u);
    const float k = 1.0f / std::sqrt(3.0f);
    const Vec3 vn[4] = {Vec3(-k, -k, -k), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int f = 0; f < 4; ++f) {
        SCOPED_TRACE(f);
        ASSERT_EQ(s.triangles[f].shading, static_cast<std::uint32_t>(f + 1));
        const gpurt::TriangleShading& sh = s.triangle_shading[f];
        EXPECT_EQ(sh.flags, gpurt::k_shade_normals);
        EXPECT_EQ(sh.texture, gpurt::k_no_texture);
        const Vec3* n[3] = {&sh.na, &sh.nb, &sh.nc};
        for (int c = 0; c < 3; ++c) expect_vec(*n[c], vn[faces[f][c]].x, vn[faces[f][c]].y, vn[faces[f][c]].z);
    }
    // smooth: off, or no key: a plain mesh, exactly as in 1.1.
    for (const char* keys : {"file: tetra.obj\nsmooth: off\n", "file: tetra.obj\n"}) {
        const Scene p = parse(mesh_scene(keys), dir + "/scene.txt");
        EXPECT_TRUE(p.triangle_shading.empty());
        for (const gpurt::Triangle& t : p.triangles) EXPECT_EQ(t.shading, 0u);
    }
    expect_error_at(mesh_scene("file: tetra.obj\nsmooth: yes\n"), "smooth:", "mesh smooth must be 'on' or 'off'");
}

TEST(Scene12, SmoothUsesObjNormalsTransformedByTheInverseTranspose) {
    const std::string dir = temp_dir();
    // Face 1: all corners carry vn. Face 2: one corner lacks vn -> computed normals.
    write_file(dir + "/vn.obj",
               "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
               "vn 1 0 0\nvn 1 1 0\nvn 0 0 3\n"
               "f 1//1 2//2 3//3\n"
               "f 1//1 2 4//3\n");
    // scale (2,1,1), rotation 90° about z: n -> R(n / scale), (x, y) -> (-y, x).
    // vn 1 (1,0,0) -> (0.5,0,0) -> (0,0.5,0) -> (0,1,0);
    // vn 2 (1,1,0) -> (0.5,1,0) -> (-1,0.5,0) -> (-2,1,0)/√5;  vn 3 (0,0,3) -> (0,0,1).
    const Scene s = parse(mesh_scene("file: vn.obj\nsmooth: on\nscale: 2, 1, 1\nrotation: 0, 0, 90\n"),
                          dir + "/scene.txt");
    ASSERT_EQ(s.triangle_shading.size(), 2u);
    const gpurt::TriangleShading& a = s.triangle_shading[0];
    const float r5 = 1.0f / std::sqrt(5.0f);
    expect_vec(a.na, 0, 1, 0, 1e-6f);
    expect_vec(a.nb, -2 * r5, r5, 0, 1e-6f);
    expect_vec(a.nc, 0, 0, 1, 1e-6f);
    // Face 2 placed: A (0,0,0), B = R(2,0,0) = (0,2,0), C = (0,0,1); (B-A)x(C-A) = (2,0,0).
    // Face 1 placed: A (0,0,0), B (0,2,0), C = R(0,1,0) = (-1,0,0); cross = (0,0,2).
    // Vertex 1 (faces 1, 2): (2,0,2) -> (1,0,1)/√2; vertex 2 (faces 1, 2) the same; vertex 4
    // (face 2 only): (1,0,0).
    const gpurt::TriangleShading& b = s.triangle_shading[1];
    const float r2 = 1.0f / std::sqrt(2.0f);
    expect_vec(b.na, r2, 0, r2, 1e-6f);
    expect_vec(b.nb, r2, 0, r2, 1e-6f);
    expect_vec(b.nc, 1, 0, 0, 1e-6f);
}

TEST(Scene12, PolygonsKeepTheirNormalsAndTexcoordsPerCorner) {
    const std::string dir = temp_dir();
    write_file(dir + "/quad.png", two_by_two_png());
    write_file(dir + "/quad.obj",
               "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
               "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
               "vn 0 0 1\nvn 0 0.6 0.8\nvn 0.6 0 0.8\nvn 0 -0.6 0.8\n"
               "f 1/1/1 2/2/2 3/3/3 4/4/4\n");
    const Scene s = parse(mesh_scene("file: quad.obj\nsmooth: on\ntexture: quad.png\n"), dir + "/scene.txt");
    ASSERT_EQ(s.triangles.size(), 2u);
    ASSERT_EQ(s.triangle_shading.size(), 2u);
    // Whatever way the quad is split, each corner keeps its own vn and vt: u = x, v = y, and
    // vertex k's normal is vn k.
    const Vec3 vns[4] = {Vec3(0, 0, 1), Vec3(0, 0.6f, 0.8f), Vec3(0.6f, 0, 0.8f), Vec3(0, -0.6f, 0.8f)};
    for (int t = 0; t < 2; ++t) {
        const gpurt::Triangle& tri = s.triangles[t];
        const gpurt::TriangleShading& sh = s.triangle_shading[tri.shading - 1];
        EXPECT_EQ(sh.flags, gpurt::k_shade_normals | gpurt::k_shade_uv);
        EXPECT_EQ(sh.texture, 0u);
        const Vec3* p[3] = {&tri.a, &tri.b, &tri.c};
        const Vec3* n[3] = {&sh.na, &sh.nb, &sh.nc};
        const float u[3] = {sh.ua, sh.ub, sh.uc}, v[3] = {sh.va, sh.vb, sh.vc};
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(u[c], p[c]->x);
            EXPECT_EQ(v[c], p[c]->y);
            const int k = p[c]->x == 0 ? (p[c]->y == 0 ? 0 : 3) : (p[c]->y == 0 ? 1 : 2);
            expect_vec(*n[c], vns[k].x, vns[k].y, vns[k].z);
        }
    }
}

TEST(Scene12, TextureTexelsAreDecodedFromSrgbRowZeroAtTheTop) {
    const std::string dir = temp_dir();
    write_file(dir + "/tex.png", two_by_two_png());
    // Face 1 carries vt on all corners, face 2 on two: it keeps the mesh color.
    write_file(dir + "/uv.obj",
               "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0.25 0.5\nvt 1 0\nvt 0 1\n"
               "f 1/1 2/2 3/3\nf 1/1 2/2 4\n");
    const std::string text = mesh_scene("file: uv.obj\ntexture: tex.png\ncolor: 0.5, 0.25, 1\n");
    const Scene s = parse(text, dir + "/scene.txt");
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 2u);
    EXPECT_EQ(s.textures[0].height, 2u);
    EXPECT_EQ(s.textures[0].offset, 0u);
    ASSERT_EQ(s.texels.size(), 4u);
    expect_vec(s.texels[0], 1, 0, 0, 0);  // top left: red
    expect_vec(s.texels[1], 0, 1, 0, 0);  // top right: green
    expect_vec(s.texels[2], 0, 0, 1, 0);  // bottom left: blue
    const float g = srgb_to_linear(128);  // ((128/255 + 0.055)/1.055)^2.4 = 0.2158605
    EXPECT_NEAR(g, 0.2158605f, 1e-6f);
    expect_vec(s.texels[3], g, g, g, 1e-6f);
    ASSERT_EQ(s.triangles.size(), 2u);
    ASSERT_EQ(s.triangles[0].shading, 1u);
    EXPECT_EQ(s.triangles[1].shading, 0u);
    expect_vec(s.triangles[1].color, 0.5f, 0.25f, 1, 0);
    const gpurt::TriangleShading& sh = s.triangle_shading[0];
    EXPECT_EQ(sh.flags, gpurt::k_shade_uv);
    EXPECT_EQ(sh.texture, 0u);
    EXPECT_EQ(sh.ua, 0.25f);
    EXPECT_EQ(sh.va, 0.5f);
    EXPECT_EQ(sh.ub, 1.0f);
    EXPECT_EQ(sh.vb, 0.0f);
    EXPECT_EQ(sh.uc, 0.0f);
    EXPECT_EQ(sh.vc, 1.0f);
    // The texel lookup at the centre of the top-left texel (u = 0.25, v = 0.75) is red.
    const Vec3 c = gpurt::sample_texture(s.textures[0], s.texels.data(), 0.25f, 0.75f);
    expect_vec(c, 1, 0, 0, 1e-6f);
    // The texture is an input of the scene.
    bool listed = false;
    for (const std::string& f : s.input_files) listed |= f == dir + "/tex.png";
    EXPECT_TRUE(listed);
}

TEST(Scene12, OneTexturePerFileHoweverManyMeshesUseIt) {
    const std::string dir = temp_dir();
    write_file(dir + "/tex.png", two_by_two_png());
    write_file(dir + "/uv1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
    const std::string text = s12("", "",
                                 "<Mesh>\nfile: uv1.obj\ntexture: tex.png\nmaterial: 1\n<next>\nfile: uv1.obj\n"
                                 "texture: ./tex.png\nmaterial: 1\nposition: 0, 0, 1\n<end>\n");
    const Scene s = parse(text, dir + "/scene.txt");
    EXPECT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.texels.size(), 4u);
    ASSERT_EQ(s.triangle_shading.size(), 2u);
    EXPECT_EQ(s.triangles[0].shading, 1u);
    EXPECT_EQ(s.triangles[1].shading, 2u);
    EXPECT_EQ(s.triangle_shading[1].texture, 0u);
}

TEST(Scene12, TextureErrors) {
    const std::string dir = temp_dir();
    write_file(dir + "/uv1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
    const auto err = [&](const std::string& tex) {
        const std::string text = mesh_scene("file: uv1.obj\ntexture: " + tex + "\n");
        return std::make_pair(error_of(text, dir + "/scene.txt"),
                              dir + "/scene.txt:" + std::to_string(line_of(text, "texture:")) + ": cannot load texture '" +
                                  tex + "': ");
    };
    {
        const auto [e, where] = err("missing.png");
        EXPECT_EQ(e.rfind(where, 0), 0u) << e;
        EXPECT_NE(e.find("No such file"), std::string::npos) << e;
    }
    write_file(dir + "/text.png", "not an image at all");
    {
        const auto [e, where] = err("text.png");
        EXPECT_EQ(e.rfind(where, 0), 0u) << e;
        EXPECT_NE(e.find("texture is not a PNG or JPEG file"), std::string::npos) << e;
    }
    std::string png = two_by_two_png();
    write_file(dir + "/cut.png", png.substr(0, 40));
    {
        const auto [e, where] = err("cut.png");
        EXPECT_EQ(e.rfind(where, 0), 0u) << e;
        EXPECT_NE(e.find("cannot decode texture"), std::string::npos) << e;
    }
    std::string deep = png;
    deep[24] = 16;  // IHDR bit depth
    write_file(dir + "/deep.png", deep);
    {
        const auto [e, where] = err("deep.png");
        EXPECT_EQ(e.rfind(where, 0), 0u) << e;
        EXPECT_NE(e.find("16-bit PNG"), std::string::npos) << e;
    }
    std::string wide = png;  // IHDR width 20000 (big-endian at bytes 16..19)
    wide[16] = 0;
    wide[17] = 0;
    wide[18] = static_cast<char>(20000 >> 8);
    wide[19] = static_cast<char>(20000 & 0xff);
    write_file(dir + "/wide.png", wide);
    {
        const auto [e, where] = err("wide.png");
        EXPECT_EQ(e.rfind(where, 0), 0u) << e;
        EXPECT_NE(e.find("texture is 20000 x 2 pixels: each side must be 1..16384"), std::string::npos) << e;
    }
    {
        const auto [e, where] = err(".");
        EXPECT_EQ(e.rfind(where, 0), 0u) << e;
        EXPECT_NE(e.find("is a directory"), std::string::npos) << e;
    }
    expect_error_at(mesh_scene("file: uv1.obj\ntexture:\n"), "texture:", "mesh texture must name a PNG or JPEG file");
}

TEST(Scene12, A12FileWithoutFeaturesReadsAs11) {
    const std::string body =
        "<Camera>\nposition: 0, 0, 10\ndirection: 0, 0, -1\nup direction: 0, 1, 0\nright direction: 1, 0, 0\n"
        "zoom: 100\n<end>\n<Screen>\nwidth: 20\nheight: 10\ndepth: 3\n<end>\n"
        "<Light>\nposition: 1, 2, 3\ncolor: 1, 1, 1\n<end>\n"
        "<Material>\nshininess: 10\nspecular: 0.5\nreflection: 0.1\nrefraction: 1.5\ntransparency: 0.2\n<end>\n" +
        std::string(k_sphere);
    const std::string counts = "Number of lights: 1\nNumber of objects: 1\nNumber of materials: 1\n";
    const Scene a = parse("scene file version 1.1\n" + counts + body);
    const Scene b = parse("scene file version 1.2\n# comment\n" + body);
    EXPECT_EQ(gpurt::scene_to_text(a), gpurt::scene_to_text(b));
    EXPECT_TRUE(b.area_lights.empty());
    EXPECT_TRUE(b.triangle_shading.empty());
    EXPECT_TRUE(b.textures.empty());
}

// ---- the writer (io/scene_writer.hpp) -----------------------------------------------------

TEST(Scene12, WriterRoundTripsEvery12Feature) {
    const std::string tail =
        "<Light>\nposition: 0, 9, 0\ncolor: 1, 1, 1\n<end>\n"
        "<AreaLight>\ncorner: -1, 5, -1\nedge1: 2, 0, 0\nedge2: 0, 0, 2\ncolor: 2, 2, 1.5\nsamples: 4, 3\njitter: on\n"
        "<end>\n<Material>\nshininess: 1\nspecular: 0\nreflection: 0.1\nrefraction: 1.33\ntransparency: 0.9\n"
        "fresnel: on\nabsorption: 0.1, 0.2, 0.3\n<end>\n" +
        std::string(k_sphere) +
        "<Triangle>\nvertices: 0, 0, 0; 1, 0, 0; 0, 1, 0\ncolor: 1, 1, 1\nmaterial: 2\nnormals: 0, 0, 2; 3, 0, 4; "
        "0.1, 0.2, 0.3\n<end>\n";
    const Scene a = parse(s12("samples: 9\njitter: on\nseed: 77\nbackground: 0.5, 0.25, 0\nshadows: filtered\n",
                              "checker: 0.1, 0.2, 0.3\nchecker size: 0.5\n", tail));
    const std::string text = gpurt::scene_to_text(a);
    EXPECT_EQ(text.rfind("scene file version 1.2\n", 0), 0u);
    const Scene b = parse(text, "written.txt");
    EXPECT_EQ(gpurt::scene_to_text(b), text);
    EXPECT_EQ(b.settings.samples, 9);
    EXPECT_TRUE(b.settings.jitter);
    EXPECT_EQ(b.settings.seed, 77u);
    expect_vec(b.settings.background, 0.5f, 0.25f, 0, 0);
    EXPECT_TRUE(b.settings.filtered_shadows);
    ASSERT_EQ(b.area_lights.size(), 1u);
    EXPECT_EQ(std::memcmp(&a.area_lights[0], &b.area_lights[0], sizeof(gpurt::AreaLight)), 0);
    ASSERT_EQ(b.materials.size(), 2u);
    for (int m = 0; m < 2; ++m) EXPECT_EQ(std::memcmp(&a.materials[m], &b.materials[m], sizeof(gpurt::Material)), 0);
    ASSERT_EQ(b.triangle_shading.size(), 1u);
    const gpurt::TriangleShading &p = a.triangle_shading[0], &q = b.triangle_shading[0];
    expect_vec(q.na, p.na.x, p.na.y, p.na.z, 1e-7f);
    expect_vec(q.nb, p.nb.x, p.nb.y, p.nb.z, 1e-7f);
    expect_vec(q.nc, p.nc.x, p.nc.y, p.nc.z, 1e-7f);
    EXPECT_EQ(b.triangles[0].shading, 1u);
    expect_vec(b.camera.dir, a.camera.dir.x, a.camera.dir.y, a.camera.dir.z, 0);
    EXPECT_EQ(b.camera.zoom, a.camera.zoom);
    // A scene without 1.2 features is still written as 1.0.
    EXPECT_EQ(gpurt::scene_to_text(parse(s12("", "", k_sphere))).rfind("scene file version 1.0\n", 0), 0u);
}

TEST(Scene12, WriterRefusesTexturedTriangles) {
    const std::string dir = temp_dir();
    write_file(dir + "/tex.png", two_by_two_png());
    write_file(dir + "/uv1.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
    const Scene s = parse(mesh_scene("file: uv1.obj\ntexture: tex.png\n"), dir + "/scene.txt");
    EXPECT_THROW(gpurt::scene_to_text(s), gpurt::UsageError);
}
