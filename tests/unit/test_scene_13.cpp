// Scene file version 1.3: each primitive block read into its Shape (and drawn where the keys
// say), the range checks on their lines, 1.3 blocks and keys refused in 1.2 files naming 1.3,
// named objects and <CSG> (balanced trees, the nesting limit with FILE:LINE, open operands
// refused), and the writer's round trip, bit for bit.
#include "gpurt/intersect.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_writer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <string>

namespace {

using namespace gpurt;

std::string s13(const std::string& body, const std::string& version = "1.3") {
    return "scene file version " + version +
           "\n<Camera>\nposition: 0, 0, 5\nlook at: 0, 0, 0\nup: 0, 1, 0\nfov: 60\n<end>\n"
           "<Screen>\nwidth: 16\nheight: 16\ndepth: 2\n<end>\n"
           "<Material>\nshininess: 10\nspecular: 0.5\nreflection: 0\nrefraction: 1.5\ntransparency: 0\n<end>\n" +
           body;
}

std::string error_of(const std::string& text) {
    try {
        parse_scene_text(text, "scene.txt");
    } catch (const InputError& e) { return e.what(); }
    return "";
}

int line_of(const std::string& text, const std::string& needle, int nth = 1) {
    std::istringstream in(text);
    std::string l;
    for (int n = 1; std::getline(in, l); ++n)
        if (l.find(needle) != std::string::npos && --nth == 0) return n;
    return 0;
}

void expect_error_at(const std::string& text, int line, const std::string& part) {
    const std::string e = error_of(text);
    EXPECT_NE(e.find("scene.txt:" + std::to_string(line) + ": "), std::string::npos) << e;
    EXPECT_NE(e.find(part), std::string::npos) << e;
}

const char* const k_all =
    "<Plane>\nnormal: 0, 2, 0\npoint: 0, -1, 0\nmaterial: 1\n<end>\n"
    "<Box>\nmin: -1, -1, -1\nmax: 1, 2, 3\nrotation: 0, 30, 0\ncolor: 1, 0, 0\nmaterial: 1\n<end>\n"
    "<Cylinder>\nradius: 0.5\nheight: 2\ncapped: off\nmaterial: 1\n<next>\nradius: 0.3\nheight: 1\nposition: 2, 0, "
    "0\nscale: 2\nmaterial: 1\n<end>\n"
    "<Cone>\nradius: 1\ntop radius: 0.25\nheight: 1.5\nmaterial: 1\n<end>\n"
    "<Disc>\nradius: 1\ninner radius: 0.5\nmaterial: 1\n<end>\n"
    "<Torus>\nmajor radius: 1\nminor radius: 0.25\nrotation: 90, 0, 0\nmaterial: 1\n<end>\n";

}  // namespace

TEST(Scene13, EveryPrimitiveIsRead) {
    const Scene s = parse_scene_text(s13(k_all), "scene.txt");
    ASSERT_EQ(s.shapes.size(), 7u);
    EXPECT_EQ(s.shapes[0].kind, k_shape_kind_plane);
    EXPECT_EQ(s.unbounded_shapes, 1u);
    EXPECT_EQ(s.top_shapes[0], 0u);
    EXPECT_FLOAT_EQ(s.shapes[0].param[0].y, 1.0f);  // normalized
    EXPECT_FLOAT_EQ(s.shapes[0].param[0].w, -1.0f);
    EXPECT_EQ(s.shapes[1].kind, k_shape_kind_box);
    EXPECT_EQ(s.shapes[1].color, Vec3(1, 0, 0));
    EXPECT_EQ(s.shapes[2].kind, k_shape_kind_cylinder);
    EXPECT_EQ(s.shapes[2].flags & k_shape_capped, 0u);
    EXPECT_EQ(s.shapes[3].flags & k_shape_capped, k_shape_capped);  // the default
    EXPECT_EQ(s.shape_descs[3].scale, Vec3(2.0f));
    EXPECT_EQ(s.shape_descs[3].position, Vec3(2, 0, 0));
    EXPECT_EQ(s.shapes[4].kind, k_shape_kind_cone);
    EXPECT_EQ(s.shapes[5].kind, k_shape_kind_disc);
    EXPECT_EQ(s.shapes[6].kind, k_shape_kind_torus);
    EXPECT_EQ(s.shape_descs[6].color, Vec3(0.8f));
    EXPECT_GT(s.epsilon, 0.0f);
    // The placed cylinder (radius 0.3 scaled by 2, at x = 2) is hit from above at its top cap
    const SceneView v = make_view(s);
    const Ray r{Vec3(2, 10, 0), 0.0f, Vec3(0, -1, 0), infinity_f()};
    const Hit h = closest_hit(v, r);
    ASSERT_TRUE(h.found());
    EXPECT_EQ(h.prim, 3u);
    EXPECT_NEAR(h.t, 8.0f, 1e-5);
}

TEST(Scene13, BlocksAndKeysNeedVersion13) {
    const std::string t12 = s13("<Box>\nmin: 0, 0, 0\nmax: 1, 1, 1\nmaterial: 1\n<end>\n", "1.2");
    expect_error_at(t12, line_of(t12, "<Box>"), "<Box> needs 'scene file version 1.3'");
    const std::string n12 =
        s13("<Sphere>\nposition: 0, 0, 0\nradius: 1\ncolor: 1, 1, 1\nmaterial: 1\nname: a\n<end>\n", "1.2");
    expect_error_at(n12, line_of(n12, "name:"), "'name' needs 'scene file version 1.3'");
    const std::string c12 = s13("<CSG>\noperation: union\n<end>\n", "1.2");
    expect_error_at(c12, line_of(c12, "<CSG>"), "<CSG> needs 'scene file version 1.3'");
}

TEST(Scene13, RangeChecks) {
    const std::string b = s13("<Box>\nmin: 0, 0, 0\nmax: 1, 0, 1\nmaterial: 1\n<end>\n");
    expect_error_at(b, line_of(b, "<Box>"), "box min must be below max in every component");
    const std::string c = s13("<Cylinder>\nradius: 0\nheight: 1\nmaterial: 1\n<end>\n");
    expect_error_at(c, line_of(c, "radius:"), "cylinder radius must be > 0, got 0");
    const std::string t = s13("<Torus>\nmajor radius: 1\nminor radius: 1\nmaterial: 1\n<end>\n");
    expect_error_at(t, line_of(t, "<Torus>"), "torus minor radius must be below major radius");
    const std::string p = s13("<Plane>\nnormal: 0, 0, 0\nmaterial: 1\n<end>\n");
    expect_error_at(p, line_of(p, "normal:"), "plane normal must be a non-zero vector");
    const std::string m = s13("<Disc>\nradius: 1\n<end>\n");
    expect_error_at(m, line_of(m, "<Disc>"), "<Disc> is missing key 'material'");
    const std::string k = s13("<Cone>\nradius: 1\nheight: 1\nmaterial: 1\nsize: 3\n<end>\n");
    expect_error_at(k, line_of(k, "size:"), "unknown key 'size' in <Cone>");
    const std::string s = s13("<Box>\nmin: 0, 0, 0\nmax: 1, 1, 1\nmaterial: 1\nscale: 0\n<end>\n");
    expect_error_at(s, line_of(s, "scale:"), "box scale must be > 0");
}

const char* const k_dice_parts =
    "<Box>\nmin: -1, -1, -1\nmax: 1, 1, 1\nmaterial: 1\nname: cube\n<end>\n"
    "<Sphere>\nposition: 0, 0, 1\nradius: 0.25\ncolor: 0, 0, 0\nmaterial: 1\nname: pip\n<next>\n"
    "position: 0.5, 0.5, 1\nradius: 0.25\ncolor: 0, 0, 0\nmaterial: 1\nname: pip2\n<end>\n";

TEST(Scene13, CsgIsBuiltFromNamedObjects) {
    const Scene s = parse_scene_text(
        s13(std::string(k_dice_parts) + "<CSG>\noperation: difference\noperands: cube, pip, pip2\n<end>\n"),
        "scene.txt");
    ASSERT_EQ(s.shapes.size(), 4u);  // 3 operands and the CSG object
    EXPECT_EQ(s.top_shapes.size(), 1u);
    const Shape& root = s.shapes[3];
    EXPECT_EQ(root.kind, k_shape_kind_csg);
    EXPECT_EQ(csg_leaf_count(root), 3u);
    // cube − (pip ∪ pip2)
    const std::vector<std::uint32_t> ops = {k_csg_leaf, k_csg_leaf, k_csg_leaf, k_csg_union, k_csg_difference};
    EXPECT_EQ(s.csg_ops, ops);
    EXPECT_EQ(s.shapes[0].flags & k_shape_flip, 0u);
    EXPECT_EQ(s.shapes[1].flags & k_shape_flip, k_shape_flip);
    EXPECT_EQ(s.shapes[1].kind, k_shape_kind_ball);
    // the pip is a dimple: a ray down the z axis meets its far side
    const SceneView v = make_view(s);
    const Hit h = closest_hit(v, Ray{Vec3(0, 0, 5), 0.0f, Vec3(0, 0, -1), infinity_f()});
    ASSERT_TRUE(h.found());
    EXPECT_NEAR(h.t, 4.25f, 1e-5);
    EXPECT_EQ(h.prim, 1u);
}

TEST(Scene13, CsgErrors) {
    const std::string unknown =
        s13(std::string(k_dice_parts) + "<CSG>\noperation: union\noperands: cube, cub\n<end>\n");
    expect_error_at(unknown, line_of(unknown, "operands:"), "CSG operand 'cub' is not the name of an object");
    const std::string one = s13(std::string(k_dice_parts) + "<CSG>\noperation: union\noperands: cube\n<end>\n");
    expect_error_at(one, line_of(one, "operands:"), "at least 2");
    const std::string op = s13(std::string(k_dice_parts) + "<CSG>\noperation: xor\noperands: cube, pip\n<end>\n");
    expect_error_at(op, line_of(op, "operation:"), "CSG operation must be 'union', 'intersection' or 'difference'");
    const std::string open = s13("<Cylinder>\nradius: 1\nheight: 1\ncapped: off\nmaterial: 1\nname: tube\n<end>\n");
    expect_error_at(open, line_of(open, "name:"), "cylinder 'tube' is named, but only closed primitives");
    const std::string twice =
        s13(std::string(k_dice_parts) + "<Box>\nmin: 0, 0, 0\nmax: 1, 1, 1\nmaterial: 1\nname: cube\n<end>\n");
    expect_error_at(twice, line_of(twice, "name: cube", 2),
                    "box name 'cube' is already used (at line " + std::to_string(line_of(twice, "name: cube")) + ")");
    // 17 nested unions of two operands: one too deep, refused at the 17th <CSG>'s line
    std::string deep = "<Box>\nmin: 0, 0, 0\nmax: 1, 1, 1\nmaterial: 1\nname: n0\n<end>\n";
    for (int i = 1; i <= 17; ++i)
        deep += "<CSG>\noperation: union\noperands: n" + std::to_string(i - 1) + ", n0\nname: n" + std::to_string(i) +
                "\n<end>\n";
    const std::string deep_text = s13(deep);
    expect_error_at(deep_text, line_of(deep_text, "<CSG>", 17),
                    "CSG tree is nested 17 deep, more than the limit of 16");
    // 16 deep is fine
    std::string ok = "<Box>\nmin: 0, 0, 0\nmax: 1, 1, 1\nmaterial: 1\nname: n0\n<end>\n";
    for (int i = 1; i <= 16; ++i)
        ok += "<CSG>\noperation: union\noperands: n" + std::to_string(i - 1) + ", n0" +
              (i < 16 ? "\nname: n" + std::to_string(i) : std::string()) + "\n<end>\n";
    EXPECT_EQ(error_of(s13(ok)), "");
}

TEST(Scene13, WriterRoundTripsBitForBit) {
    const Scene a =
        parse_scene_text(s13(std::string(k_all) + k_dice_parts +
                             "<CSG>\noperation: difference\noperands: cube, pip, pip2\n<end>\n"
                             "<Torus>\nmajor radius: 0.5\nminor radius: 0.1\nmaterial: 1\nname: ring\n<end>\n"
                             "<CSG>\noperation: intersection\noperands: ring, cube\n<end>\n"),
                         "scene.txt");
    const std::string text = scene_to_text(a);
    EXPECT_EQ(text.rfind("scene file version 1.3\n", 0), 0u);
    const Scene b = parse_scene_text(text, "written.txt");
    ASSERT_EQ(a.shapes.size(), b.shapes.size());
    for (std::size_t i = 0; i < a.shapes.size(); ++i)
        EXPECT_EQ(std::memcmp(&a.shapes[i], &b.shapes[i], sizeof(Shape)), 0) << "shape " << i;
    EXPECT_EQ(a.csg_ops, b.csg_ops);
    EXPECT_EQ(a.top_shapes, b.top_shapes);
    EXPECT_EQ(a.epsilon, b.epsilon);
    EXPECT_EQ(scene_to_text(b), text);
}
