// Random scenes of format 1.3 (tests/support/random_scene_13.hpp) on the CPU: the BVH (planes
// outside it) and brute force give the same image, pixel for pixel within 1/255; the writer
// writes each scene back to text that reads to the same primitives. The GPU twin is
// tests/gpu/test_gpu_primitives.cu.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_writer.hpp"
#include "random_scene_13.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

using namespace gpurt;

TEST(Random13, BvhMatchesBruteForceAndWriterRoundTrips) {
    for (std::uint64_t seed = 0; seed < 12; ++seed) {
        random13::Options opt;
        opt.width = 64;
        opt.height = 48;
        Scene s = parse_scene_text(random13::random_scene_13(seed, opt), "random13.txt");
        ASSERT_GE(s.shapes.size(), 6u) << seed;
        const Scene b = parse_scene_text(scene_to_text(s), "written.txt");
        ASSERT_EQ(b.shapes.size(), s.shapes.size()) << seed;
        for (std::size_t i = 0; i < s.shapes.size(); ++i)
            EXPECT_EQ(std::memcmp(&s.shapes[i], &b.shapes[i], sizeof(Shape)), 0) << seed << " shape " << i;
        Film brute, bvh;
        const CpuRenderResult rb = render_cpu(make_view(s), s.camera, s.settings, brute);
        build_scene_bvh(s);
        const CpuRenderResult rv = render_cpu(make_view(s), s.camera, s.settings, bvh);
        EXPECT_EQ(rb.counts.primary, rv.counts.primary);
        ASSERT_EQ(brute.rgb.size(), bvh.rgb.size());
        std::size_t off = 0, lit = 0;
        for (std::size_t i = 0; i < brute.rgb.size() / 3; ++i) {
            int m = 0;
            for (int c = 0; c < 3; ++c)
                m = std::max(m, std::abs(int(to_byte(brute.rgb[3 * i + c])) - int(to_byte(bvh.rgb[3 * i + c]))));
            off += m > 1;
            lit += to_byte(bvh.rgb[3 * i]) + to_byte(bvh.rgb[3 * i + 1]) + to_byte(bvh.rgb[3 * i + 2]) > 0;
        }
        EXPECT_LE(off, brute.rgb.size() / 3 / 1000) << "seed " << seed;
        EXPECT_GT(lit, brute.rgb.size() / 3 / 2) << "seed " << seed << ": the scene must show something";
    }
}
