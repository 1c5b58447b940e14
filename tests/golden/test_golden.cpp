// Golden image tests (issue 2, item 6).
//
// 1. cpu_render_matches_reference: the CPU renderer's image of each scene in golden_cases.hpp
//    equals the committed PNG in tests/golden/ref/ (at least 99.9 % of pixels within 1/255 per
//    channel); cpu_render_with_bvh_matches_reference: the same through the BVH. This only
//    proves that nothing changed since the references were captured...
// 2. ...so the references themselves are checked against an independent tracer
//    (tests/support/independent_whitted.hpp: double precision, own reading of the file, own
//    intersection tests, recursion), which shares no code with include/gpurt:
//    - chosen_pixels_match_independent_tracer: ~50 pixels per scene, a mix of background, lit
//      and shadowed diffuse surfaces, mirrors and glass, each within 1/255;
//    - whole_image_matches_independent_tracer: every pixel whose ray tree is "stable" (the
//      same objects hit and the same shadow outcomes at sub-pixel offsets of ±0.1 pixel) is
//      within 1/255 in the reference, and at least 99.5 % of all pixels are.
//    Pixels that are not stable lie on silhouettes or shadow edges (of the pixel or of any
//    reflected or refracted ray), where a float and a double tracer may legitimately hit
//    different objects; they are excluded from the per-pixel checks, and only from those.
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

#include "golden_cases.hpp"
#include "independent_whitted.hpp"

#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/io/scene_file.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

namespace golden {
// gtest prints the parameter of a failing test with this.
inline void PrintTo(const Case& c, std::ostream* os) { *os << c.name << " " << c.width << "x" << c.height; }
}  // namespace golden

namespace {

const std::string k_source_dir = GPURT_SOURCE_DIR;

struct Png {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;
    const std::uint8_t* pixel(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

bool load_png(const std::string& path, Png& out) {
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
    if (!data) return false;
    out.width = w;
    out.height = h;
    out.rgb.assign(data, data + static_cast<std::size_t>(w) * h * 3);
    stbi_image_free(data);
    return true;
}

int channel_diff(const std::uint8_t* a, const int b[3]) {
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(static_cast<int>(a[c]) - b[c]));
    return d;
}

const std::string k_regen_hint =
    " (if the image changed on purpose: `cmake --build <build> --target golden_refs`, then LOOK at "
    "the PNGs; see tests/golden/README.md)";

class Golden : public ::testing::TestWithParam<golden::Case> {
protected:
    Png reference() const {
        Png ref;
        const std::string path = golden::ref_path(k_source_dir, GetParam());
        if (!load_png(path, ref)) ADD_FAILURE() << "cannot read reference " << path << k_regen_hint;
        return ref;
    }
    independent::World world() const {
        const golden::Case& c = GetParam();
        // Textures (SPEC §8.5) are decoded by stb_image for the independent reader too.
        independent::image_decoder() = [](const std::string& path, int& w, int& h, std::vector<unsigned char>& rgb) {
            int n = 0;
            unsigned char* data = stbi_load(path.c_str(), &w, &h, &n, 3);
            if (!data) return false;
            rgb.assign(data, data + static_cast<std::size_t>(w) * h * 3);
            stbi_image_free(data);
            return true;
        };
        independent::World w = independent::resized(
            independent::load_world(golden::independent_scene_path(k_source_dir, c)), c.width, c.height);
        independent::image_decoder() = nullptr;
        return w;
    }
};

/// Byte colour of the independent tracer at pixel (i, j), and whether the pixel is stable.
struct Probe {
    int rgb[3];
    bool stable;
    independent::Kind kind;
};

Probe probe(const independent::Tracer& t, int i, int j) {
    // The mean of the pixel's samples (SPEC §8.1; one sample at the centre before 1.2).
    // ±0.1 pixel around every sample finds silhouettes and shadow edges, of the pixel's own
    // surface and of every surface its reflected, refracted and shadow rays meet. (Offsets of
    // ±0.002 pixel, some ten float ulps of the ray direction, were tried as well and excluded no
    // further pixel.)
    // Several samples a pixel: ±0.01 pixel per sample (as tests/golden/test_independent_12.cpp),
    // else a 16-sample pixel on a fine checker is almost never stable.
    const independent::Tracer::Pixel px = t.pixel(i, j, t.grid_side() > 1 ? 0.01 : 0.1);
    return Probe{{independent::Tracer::to_byte(px.color.x), independent::Tracer::to_byte(px.color.y),
                  independent::Tracer::to_byte(px.color.z)},
                 px.stable,
                 px.kind};
}

/// Renders the case with the CPU renderer (through a BVH when `bvh`) and compares it with
/// the reference: at least 99.9 % of the pixels within 1/255 per channel.
void expect_matches_reference(const golden::Case& c, const Png& ref, bool bvh) {
    gpurt::Scene scene = gpurt::read_scene_file(golden::scene_path(k_source_dir, c));
    golden::set_image_size(scene, c.width, c.height);
    if (bvh) gpurt::build_scene_bvh(scene);
    gpurt::Image image;
    gpurt::render_cpu(gpurt::make_view(scene), scene.camera, scene.settings, image);

    ASSERT_EQ(ref.width, image.width) << k_regen_hint;
    ASSERT_EQ(ref.height, image.height) << k_regen_hint;
    long long differing = 0, over_one = 0;
    int worst = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const std::uint8_t* a = image.pixel(x, y);
            const int b[3] = {ref.pixel(x, y)[0], ref.pixel(x, y)[1], ref.pixel(x, y)[2]};
            const int d = channel_diff(a, b);
            if (d > 0) ++differing;
            if (d > 1) ++over_one;
            worst = std::max(worst, d);
        }
    }
    const long long total = static_cast<long long>(image.width) * image.height;
    std::printf(
        "[golden] %s%s: %dx%d, %lld of %lld pixels differ from the reference, %lld by more than 1/255 "
        "(largest %d/255)\n",
        c.name, bvh ? " (BVH)" : "", image.width, image.height, differing, total, over_one, worst);
    EXPECT_LE(over_one * 1000, total) << over_one << " pixels differ by more than 1/255" << k_regen_hint;
}

TEST_P(Golden, cpu_render_matches_reference) { expect_matches_reference(GetParam(), reference(), false); }

// The references are brute-force renders; the BVH (thesis §7.2) must find the same hits.
TEST_P(Golden, cpu_render_with_bvh_matches_reference) { expect_matches_reference(GetParam(), reference(), true); }

TEST_P(Golden, chosen_pixels_match_independent_tracer) {
    const golden::Case& c = GetParam();
    const Png ref = reference();
    ASSERT_EQ(ref.width, c.width);
    ASSERT_EQ(ref.height, c.height);
    const independent::Tracer tracer(world());

    // Stable pixels from a fixed pseudo-random sequence, sorted by what the primary ray met,
    // then taken round-robin from each kind, so that every kind the scene has is checked.
    constexpr int k_wanted = 50;
    constexpr int k_per_kind_max = 25;
    std::map<independent::Kind, std::vector<std::pair<int, int>>> by_kind;
    std::uint64_t state = 0x9e3779b97f4a7c15ull;
    for (int n = 0; n < 3000; ++n) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        const int i = static_cast<int>((state >> 33) % static_cast<std::uint64_t>(c.width));
        const int j = static_cast<int>((state >> 13) % static_cast<std::uint64_t>(c.height));
        const Probe p = probe(tracer, i, j);
        auto& bucket = by_kind[p.kind];
        if (p.stable && bucket.size() < static_cast<std::size_t>(k_per_kind_max)) bucket.emplace_back(i, j);
    }
    std::vector<std::pair<int, int>> chosen;
    for (std::size_t round = 0; chosen.size() < static_cast<std::size_t>(k_wanted) && round < k_per_kind_max; ++round)
        for (auto& kv : by_kind)
            if (round < kv.second.size() && chosen.size() < static_cast<std::size_t>(k_wanted))
                chosen.push_back(kv.second[round]);
    ASSERT_EQ(chosen.size(), static_cast<std::size_t>(k_wanted)) << "not enough stable pixels found";

    std::map<independent::Kind, int> checked;
    int mismatches = 0;
    for (const auto& ij : chosen) {
        const Probe p = probe(tracer, ij.first, ij.second);
        ++checked[p.kind];
        const std::uint8_t* r = ref.pixel(ij.first, ij.second);
        const int d = channel_diff(r, p.rgb);
        if (d > 1) {
            ++mismatches;
            ADD_FAILURE() << c.name << " pixel (" << ij.first << ", " << ij.second << ") "
                          << independent::kind_name(p.kind) << ": reference " << int(r[0]) << " " << int(r[1]) << " "
                          << int(r[2]) << ", independent " << p.rgb[0] << " " << p.rgb[1] << " " << p.rgb[2];
        }
    }
    std::string mix;
    for (const auto& kv : checked)
        mix += " " + std::string(independent::kind_name(kv.first)) + "=" + std::to_string(kv.second);
    std::printf("[golden] %s: %zu chosen pixels checked (%s ), %d off by more than 1/255\n", c.name, chosen.size(),
                mix.c_str(), mismatches);
    // A scene of objects on black must be checked on objects, not only on the background.
    EXPECT_GE(static_cast<int>(checked.size()), 3) << "too little variety among the chosen pixels";
}

TEST_P(Golden, whole_image_matches_independent_tracer) {
    const golden::Case& c = GetParam();
    const Png ref = reference();
    ASSERT_EQ(ref.width, c.width);
    ASSERT_EQ(ref.height, c.height);
    const independent::Tracer tracer(world());

    struct Tally {
        long long stable = 0, stable_off = 0, unstable = 0, unstable_off = 0;
        std::vector<std::pair<int, int>> stable_off_at;
    };
    const int threads = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
    std::vector<Tally> tally(threads);
    auto work = [&](int id) {
        Tally& t = tally[id];
        for (int y = id; y < c.height; y += threads) {
            for (int x = 0; x < c.width; ++x) {
                const Probe p = probe(tracer, x, y);
                const bool off = channel_diff(ref.pixel(x, y), p.rgb) > 1;
                if (p.stable) {
                    ++t.stable;
                    if (off) {
                        ++t.stable_off;
                        if (t.stable_off_at.size() < 10) t.stable_off_at.emplace_back(x, y);
                    }
                } else {
                    ++t.unstable;
                    if (off) ++t.unstable_off;
                }
            }
        }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(work, i);
    work(0);
    for (auto& th : pool) th.join();
    Tally all;
    for (const Tally& t : tally) {
        all.stable += t.stable;
        all.stable_off += t.stable_off;
        all.unstable += t.unstable;
        all.unstable_off += t.unstable_off;
        all.stable_off_at.insert(all.stable_off_at.end(), t.stable_off_at.begin(), t.stable_off_at.end());
    }
    const long long total = all.stable + all.unstable;
    std::printf(
        "[golden] %s vs independent tracer: %lld stable pixels, %lld of them off by more than 1/255; "
        "%lld pixels on edges, %lld of them off; %lld of %lld off in all\n",
        c.name, all.stable, all.stable_off, all.unstable, all.unstable_off, all.stable_off + all.unstable_off, total);
    for (const auto& xy : all.stable_off_at) {
        const std::uint8_t* r = ref.pixel(xy.first, xy.second);
        const Probe p = probe(tracer, xy.first, xy.second);
        ADD_FAILURE() << c.name << " stable pixel (" << xy.first << ", " << xy.second << ") "
                      << independent::kind_name(p.kind) << ": reference " << int(r[0]) << " " << int(r[1]) << " "
                      << int(r[2]) << ", independent " << p.rgb[0] << " " << p.rgb[1] << " " << p.rgb[2];
    }
    EXPECT_EQ(all.stable_off, 0);
    // Nearly every pixel is stable and therefore checked: the exclusion does not hide a bug.
    // (scenes/many.txt, with 79 mirror and glass spheres at depth 4, has 83 % stable pixels.)
    EXPECT_GE(all.stable * 100, total * 75) << "too many pixels on edges to check";
    EXPECT_LE((all.stable_off + all.unstable_off) * 200, total) << "more than 0.5 % of all pixels are off";
}

std::string case_name(const ::testing::TestParamInfo<golden::Case>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Scenes, Golden, ::testing::ValuesIn(golden::k_cases), case_name);

// Format 1.3 (golden_cases.hpp, k_cases_13): the references only, brute force and BVH.
class Golden13 : public Golden {};
TEST_P(Golden13, cpu_render_matches_reference) { expect_matches_reference(GetParam(), reference(), false); }
TEST_P(Golden13, cpu_render_with_bvh_matches_reference) { expect_matches_reference(GetParam(), reference(), true); }
INSTANTIATE_TEST_SUITE_P(Scenes13, Golden13, ::testing::ValuesIn(golden::k_cases_13), case_name);

}  // namespace
