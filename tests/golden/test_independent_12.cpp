// gpurt against the independent tracer on random scenes of version 1.2 (issue 12, item 6).
//
// Each seed of tests/support/random_scene_12.hpp gives a small scene TEXT (48×36) using the
// features of SPEC §8; gpurt reads it (gpurt::parse_scene_text) and renders it on the CPU
// (gpurt::render_cpu into a linear gpurt::Film), the independent tracer
// (tests/support/independent_whitted.hpp, double precision, its own reader) renders every
// pixel as the mean of its samples. Both go through clamp · 255 · round; at least 99.9 % of
// the "stable" pixels (every sample's ray tree — objects hit, shadow outcomes, checker squares,
// total internal reflections — the same at ±0.01 pixel) must agree within 1/255, and at least
// half of the pixels must be stable.
//
// The 1.2 tests carry the ctest label `spec12`. The `plain` tests run the same comparison on
// version 1.0 text from the same generator (no §8 keys): the generator, the comparison and the
// stability rule checked against the thesis's format.
#define STB_IMAGE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#include <stb_image.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "independent_whitted.hpp"
#include "random_scene_12.hpp"

#include "gpurt/cpu/render.hpp"
#include "gpurt/error.hpp"
#include "gpurt/film.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

/// stb_image as the independent tracer's texture decoder (8-bit RGB, row 0 at the top).
bool decode_with_stb(const std::string& path, int& w, int& h, std::vector<unsigned char>& rgb) {
    int n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
    if (!data) return false;
    rgb.assign(data, data + static_cast<std::size_t>(w) * h * 3);
    stbi_image_free(data);
    return true;
}

/// Sub-pixel offset of the stability test, per sample: far above where a float and a double
/// tracer part (some 1e-4 pixel at grazing angles), small enough that sample grids of 9 and
/// penumbrae of 9 light points leave most pixels stable at 48×36.
constexpr double k_offset = 0.01;

/// clamp(c, 0, 1) · 255, rounded to nearest (SPEC §5), for both sides.
int to_byte(double c) { return independent::Tracer::to_byte(c); }

/// A folder for the scene's files (mesh, texture), removed afterwards.
class SceneDir {
public:
    SceneDir() {
        char tmpl[] = "/tmp/gpurt_random12_XXXXXX";
        if (const char* d = mkdtemp(tmpl)) path_ = d;
    }
    ~SceneDir() {
        for (const std::string& f : files_) std::remove(f.c_str());
        if (!path_.empty()) rmdir(path_.c_str());
    }
    std::string write(const std::string& name, const std::string& bytes) {
        const std::string p = path_ + "/" + name;
        std::ofstream(p, std::ios::binary) << bytes;
        files_.push_back(p);
        return p;
    }
    bool ok() const { return !path_.empty(); }

private:
    std::string path_;
    std::vector<std::string> files_;
};

struct Outcome {
    long long stable = 0, stable_off = 0, unstable = 0, unstable_off = 0;
    int worst_stable = 0;
    std::vector<std::string> first_off;
};

enum class Mode { v12, v12_mesh, v12_emitters, plain };

/// Renders seed `seed` both ways and compares.
void compare_seed(std::uint64_t seed, Mode mode) {
    random12::Options opt;
    opt.mesh = mode == Mode::v12_mesh;
    opt.emitters = mode == Mode::v12_emitters;
    opt.plain = mode == Mode::plain;
    const random12::Scene12 generated = random12::random_scene_12(seed, opt);
    SceneDir dir;
    ASSERT_TRUE(dir.ok());
    for (const auto& f : generated.files) dir.write(f.first, f.second);
    const std::string scene_path = dir.write("scene.txt", generated.text);

    gpurt::Scene scene;
    try {
        scene = gpurt::parse_scene_text(generated.text, scene_path);
    } catch (const gpurt::InputError& e) {
        FAIL() << "gpurt refuses random scene " << seed << ": " << e.what() << "\n" << generated.text;
    }
    gpurt::Film film;
    gpurt::CpuRenderOptions ro;
    ro.threads = 2;
    gpurt::render_cpu(gpurt::make_view(scene), scene.camera, scene.settings, film, ro);

    independent::image_decoder() = decode_with_stb;
    const independent::World world = independent::parse_world(generated.text, scene_path);
    independent::image_decoder() = nullptr;
    ASSERT_EQ(film.width, world.eye.width);
    ASSERT_EQ(film.height, world.eye.height);
    const independent::Tracer tracer(world);

    const int threads = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
    std::vector<Outcome> part(threads);
    auto work = [&](int id) {
        Outcome& o = part[id];
        for (int y = id; y < film.height; y += threads) {
            for (int x = 0; x < film.width; ++x) {
                const independent::Tracer::Pixel p = tracer.pixel(x, y, k_offset);
                const int ind[3] = {to_byte(p.color.x), to_byte(p.color.y), to_byte(p.color.z)};
                const float* g = film.pixel(x, y);
                int d = 0;
                for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(to_byte(g[c]) - ind[c]));
                if (p.stable) {
                    ++o.stable;
                    o.worst_stable = std::max(o.worst_stable, d);
                    if (d > 1) {
                        ++o.stable_off;
                        if (o.first_off.size() < 8) {
                            char buf[256];
                            std::snprintf(buf, sizeof buf, "(%d, %d) %s: gpurt %d %d %d, independent %d %d %d", x, y,
                                          independent::kind_name(p.kind), to_byte(g[0]), to_byte(g[1]),
                                          to_byte(g[2]), ind[0], ind[1], ind[2]);
                            o.first_off.push_back(buf);
                        }
                    }
                } else {
                    ++o.unstable;
                    if (d > 1) ++o.unstable_off;
                }
            }
        }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(work, i);
    work(0);
    for (auto& t : pool) t.join();
    Outcome all;
    for (const Outcome& o : part) {
        all.stable += o.stable;
        all.stable_off += o.stable_off;
        all.unstable += o.unstable;
        all.unstable_off += o.unstable_off;
        all.worst_stable = std::max(all.worst_stable, o.worst_stable);
        all.first_off.insert(all.first_off.end(), o.first_off.begin(), o.first_off.end());
    }
    const long long total = all.stable + all.unstable;
    std::printf("[random12] seed %llu%s: %lld stable pixels, %lld off by more than 1/255 (largest %d); %lld on edges, "
                "%lld of them off\n",
                static_cast<unsigned long long>(seed), mode == Mode::plain ? " (1.0)" : "", all.stable,
                all.stable_off, all.worst_stable, all.unstable, all.unstable_off);
    std::string where;
    for (const std::string& s : all.first_off) where += "\n  " + s;
    EXPECT_LE(all.stable_off * 1000, all.stable)
        << "seed " << seed << ": " << all.stable_off << " stable pixels differ by more than 1/255:" << where
        << "\nscene:\n"
        << generated.text;
    EXPECT_GE(all.stable * 2, total) << "seed " << seed << ": too many pixels on edges to check";
}

class Random12 : public ::testing::TestWithParam<int> {};

TEST_P(Random12, gpurt_matches_independent_tracer) { compare_seed(static_cast<std::uint64_t>(GetParam()), Mode::v12); }

TEST_P(Random12, gpurt_matches_independent_tracer_with_mesh) {
    compare_seed(1000u + static_cast<std::uint64_t>(GetParam()), Mode::v12_mesh);
}

// OBJ/MTL materials with `mtl: on`: a Ke lamp (two triangle lights) and a triangle of an MTL
// material (Ks, Ns, illum 3, Ni, d, Tr, Tf, illum 7), on top of the usual scene.
TEST_P(Random12, gpurt_matches_independent_tracer_with_emitters) {
    compare_seed(2000u + static_cast<std::uint64_t>(GetParam()), Mode::v12_emitters);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Random12, ::testing::Range(0, 12));

class Random10 : public ::testing::TestWithParam<int> {};

TEST_P(Random10, gpurt_matches_independent_tracer_plain) {
    compare_seed(static_cast<std::uint64_t>(GetParam()), Mode::plain);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Random10, ::testing::Range(0, 6));

// The generator names its features: a 1.2 scene of the generator holds the keys the
// comparison is meant to exercise (over the seeds of the suite).
TEST(Random12Generator, seeds_cover_the_features_of_section_8) {
    const char* keys[] = {"look at:", "fov:", "samples: 4", "samples: 9", "jitter: on", "jitter: off", "seed:",
                          "background:", "shadows: filtered", "shadows: hard", "<AreaLight>", "checker:",
                          "checker size:", "fresnel: on", "fresnel: off", "absorption:", "normals:", "#",
                          "smooth: on", "smooth: off", "texture:", "direction:"};
    std::string all;
    for (int s = 0; s < 12; ++s) {
        all += random12::random_scene_12(static_cast<std::uint64_t>(s)).text;
        random12::Options o;
        o.mesh = true;
        all += random12::random_scene_12(1000u + static_cast<std::uint64_t>(s), o).text;
    }
    for (const char* k : keys) EXPECT_NE(all.find(k), std::string::npos) << "no seed uses '" << k << "'";
    // Left-out header counts.
    int without_lights = 0;
    for (int s = 0; s < 12; ++s)
        if (random12::random_scene_12(static_cast<std::uint64_t>(s)).text.find("Number of lights") == std::string::npos)
            ++without_lights;
    EXPECT_GT(without_lights, 0);
    // The plain form has none of them.
    random12::Options plain;
    plain.plain = true;
    for (int s = 0; s < 6; ++s) {
        const std::string t = random12::random_scene_12(static_cast<std::uint64_t>(s), plain).text;
        EXPECT_EQ(t.rfind("scene file version 1.0\n", 0), 0u);
        for (const char* k : {"#", "look at", "<AreaLight>", "checker", "fresnel", "absorption", "normals", "samples"})
            EXPECT_EQ(t.find(k), std::string::npos) << k;
    }
}

// The independent side of every 1.2 case works today: finite colours, enough stable pixels
// (so that a failure of the comparison, once gpurt reads 1.2, is about gpurt or the spec).
TEST(Random12Generator, independent_tracer_renders_every_case) {
    independent::image_decoder() = decode_with_stb;
    for (int s = 0; s < 24; ++s) {
        random12::Options opt;
        opt.mesh = s >= 12;
        const std::uint64_t seed = opt.mesh ? 1000u + static_cast<std::uint64_t>(s - 12) : static_cast<std::uint64_t>(s);
        const random12::Scene12 g = random12::random_scene_12(seed, opt);
        SceneDir dir;
        for (const auto& f : g.files) dir.write(f.first, f.second);
        const std::string path = dir.write("scene.txt", g.text);
        const independent::Tracer tracer(independent::parse_world(g.text, path));
        long long stable = 0, total = 0;
        for (int y = 0; y < opt.height; y += 2) {
            for (int x = 0; x < opt.width; x += 2) {
                const independent::Tracer::Pixel p = tracer.pixel(x, y, k_offset);
                ASSERT_TRUE(std::isfinite(p.color.x) && std::isfinite(p.color.y) && std::isfinite(p.color.z))
                    << "seed " << seed << " pixel " << x << ", " << y;
                stable += p.stable;
                ++total;
            }
        }
        EXPECT_GE(stable * 10, total * 6) << "seed " << seed << ": " << stable << " of " << total << " stable";
    }
    independent::image_decoder() = nullptr;
}

// A 1.2 file that uses none of §8.1–§8.6 renders as the same file marked 1.0 (SPEC §8), here
// on the independent side: the plain text with its version line changed.
TEST(Random12Generator, independent_tracer_reads_plain_text_marked_1_2_alike) {
    random12::Options plain;
    plain.plain = true;
    const std::string t10 = random12::random_scene_12(3, plain).text;
    std::string t12 = t10;
    t12.replace(0, std::string("scene file version 1.0").size(), "scene file version 1.2");
    const independent::Tracer a(independent::parse_world(t10)), b(independent::parse_world(t12));
    for (int y = 0; y < plain.height; y += 5)
        for (int x = 0; x < plain.width; x += 5) {
            const independent::V3 ca = a.pixel(x, y).color, cb = b.pixel(x, y).color;
            EXPECT_EQ(ca.x, cb.x);
            EXPECT_EQ(ca.y, cb.y);
            EXPECT_EQ(ca.z, cb.z);
        }
}

// The texture PNG of the generator decodes (stb_image) to the bytes it was written from.
TEST(Random12Generator, png_writer_round_trips_through_stb_image) {
    const std::vector<unsigned char> rgb = {1, 2, 3, 250, 251, 252, 0, 128, 255, 10, 20, 30, 40, 50, 60, 70, 80, 90};
    const std::string png = random12::png_bytes(3, 2, rgb);
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()),
                                                static_cast<int>(png.size()), &w, &h, &n, 3);
    ASSERT_NE(data, nullptr) << stbi_failure_reason();
    EXPECT_EQ(w, 3);
    EXPECT_EQ(h, 2);
    EXPECT_EQ(std::vector<unsigned char>(data, data + 18), rgb);
    stbi_image_free(data);
}

}  // namespace
