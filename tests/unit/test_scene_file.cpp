// Scene file v1.0 reader (SPEC §1): valid files in every accepted spelling, and malformed
// files each refused with its exact "FILE:LINE: message".
#include "gpurt/io/scene_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

namespace {

using gpurt::InputError;
using gpurt::IoError;
using gpurt::Scene;

// The thesis example of SPEC §1 completed: camera, screen, 1 light, 2 materials, 3 objects.
// Line numbers matter: the malformed cases below edit lines by number.
const char* const k_valid =
    "scene file version 1.0\n"                                  // 1
    "Number of lights: 1\n"                                     // 2
    "Number of objects: 3\n"                                    // 3
    "Number of materials: 2\n"                                  // 4
    "\n"                                                        // 5
    "<Camera>\n"                                                // 6
    "position: 0, 0, 1000\n"                                    // 7
    "direction: 0, 0, -1\n"                                     // 8
    "up direction: 0, 1, 0\n"                                   // 9
    "right direction: 1, 0, 0\n"                                // 10
    "zoom: 3400\n"                                              // 11
    "<end>\n"                                                   // 12
    "<Triangle>\n"                                              // 13
    "vertices: 30, -100, -150; 100, -100, -100; 30, 0, -150\n"  // 14
    "color: 0.12, 0.57, 0.87\n"                                 // 15
    "material: 2\n"                                             // 16
    "<next>\n"                                                  // 17
    "vertices: 30, 0, -150; 100, -100, -100; 100, 0, -100\n"    // 18
    "color: 0.24, 0.4, 0.5\n"                                   // 19
    "material: 2\n"                                             // 20
    "<end>\n"                                                   // 21
    "<Screen>\n"                                                // 22
    "width: 700\n"                                              // 23
    "height: 500\n"                                             // 24
    "depth: 3\n"                                                // 25
    "<end>\n"                                                   // 26
    "<Light>\n"                                                 // 27
    "position: -200, 300, 1000\n"                               // 28
    "color: 1, 0.9, 0.8\n"                                      // 29
    "<end>\n"                                                   // 30
    "<Material>\n"                                              // 31
    "shininess: 50\n"                                           // 32
    "specular: 1\n"                                             // 33
    "reflection: 0.5\n"                                         // 34
    "refraction: 1\n"                                           // 35
    "transparency: 0\n"                                         // 36
    "<end>\n"                                                   // 37
    "<Material>\n"                                              // 38
    "shininess: 20\n"                                           // 39
    "specular: 0.5\n"                                           // 40
    "reflection: 0.2\n"                                         // 41
    "refraction: 1.5\n"                                         // 42
    "transparency: 0.3\n"                                       // 43
    "<end>\n"                                                   // 44
    "<Sphere>\n"                                                // 45
    "position: -40, -50, -150\n"                                // 46
    "radius: 50\n"                                              // 47
    "color: 0.9, 0.2, 0.1\n"                                    // 48
    "material: 1\n"                                             // 49
    "<end>\n";                                                  // 50

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
    std::string out;
    for (const std::string& l : lines) out += l + "\n";
    return out;
}

/// k_valid with line `n` (1-based) replaced by `text` (which may hold several lines; an
/// empty text leaves a blank line, so later line numbers stay the same).
std::string edit(int n, const std::string& text) {
    std::vector<std::string> lines = split_lines(k_valid);
    lines.at(static_cast<std::size_t>(n - 1)) = text;
    return join_lines(lines);
}

/// k_valid with lines [from, to] blanked (numbers of the others unchanged).
std::string blank(int from, int to) {
    std::vector<std::string> lines = split_lines(k_valid);
    for (int i = from; i <= to; ++i) lines.at(static_cast<std::size_t>(i - 1)).clear();
    return join_lines(lines);
}

/// First `n` lines of k_valid.
std::string first_lines(int n) {
    std::vector<std::string> lines = split_lines(k_valid);
    lines.resize(static_cast<std::size_t>(n));
    return join_lines(lines);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size()) s.replace(p, from.size(), to);
    return s;
}

Scene parse(const std::string& text, std::vector<std::string>* warnings = nullptr) {
    return gpurt::parse_scene_text(text, "scene.txt", warnings);
}

void expect_vec(const gpurt::Vec3& v, float x, float y, float z) {
    EXPECT_FLOAT_EQ(v.x, x);
    EXPECT_FLOAT_EQ(v.y, y);
    EXPECT_FLOAT_EQ(v.z, z);
}

/// Every value of k_valid, checked against the literal text above (not against the reader).
void expect_valid_scene(const Scene& s) {
    expect_vec(s.camera.position, 0, 0, 1000);
    expect_vec(s.camera.dir, 0, 0, -1);
    expect_vec(s.camera.up, 0, 1, 0);
    expect_vec(s.camera.right, 1, 0, 0);
    EXPECT_FLOAT_EQ(s.camera.zoom, 3400.0f);
    EXPECT_EQ(s.camera.width, 700);
    EXPECT_EQ(s.camera.height, 500);
    EXPECT_EQ(s.settings.depth, 3);

    ASSERT_EQ(s.lights.size(), 1u);
    expect_vec(s.lights[0].position, -200, 300, 1000);
    expect_vec(s.lights[0].color, 1.0f, 0.9f, 0.8f);

    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_FLOAT_EQ(s.materials[0].shininess, 50.0f);
    EXPECT_FLOAT_EQ(s.materials[0].specular, 1.0f);
    EXPECT_FLOAT_EQ(s.materials[0].reflection, 0.5f);
    EXPECT_FLOAT_EQ(s.materials[0].refraction, 1.0f);
    EXPECT_FLOAT_EQ(s.materials[0].transparency, 0.0f);
    EXPECT_FLOAT_EQ(s.materials[1].shininess, 20.0f);
    EXPECT_FLOAT_EQ(s.materials[1].specular, 0.5f);
    EXPECT_FLOAT_EQ(s.materials[1].reflection, 0.2f);
    EXPECT_FLOAT_EQ(s.materials[1].refraction, 1.5f);
    EXPECT_FLOAT_EQ(s.materials[1].transparency, 0.3f);

    ASSERT_EQ(s.triangles.size(), 2u);
    expect_vec(s.triangles[0].a, 30, -100, -150);
    expect_vec(s.triangles[0].b, 100, -100, -100);
    expect_vec(s.triangles[0].c, 30, 0, -150);
    expect_vec(s.triangles[0].color, 0.12f, 0.57f, 0.87f);
    EXPECT_EQ(s.triangles[0].material, 1u);  // "material: 2" is 0-based index 1
    expect_vec(s.triangles[1].a, 30, 0, -150);
    expect_vec(s.triangles[1].b, 100, -100, -100);
    expect_vec(s.triangles[1].c, 100, 0, -100);
    expect_vec(s.triangles[1].color, 0.24f, 0.4f, 0.5f);
    EXPECT_EQ(s.triangles[1].material, 1u);

    ASSERT_EQ(s.spheres.size(), 1u);
    expect_vec(s.spheres[0].center, -40, -50, -150);
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 50.0f);
    expect_vec(s.spheres[0].color, 0.9f, 0.2f, 0.1f);
    EXPECT_EQ(s.spheres[0].material, 0u);
    EXPECT_EQ(s.object_count(), 3u);

    // Bounding box by hand: sphere x -90..10, y -100..0, z -200..-100; triangles x 30..100,
    // y -100..0, z -150..-100; so the box is 190 × 100 × 100.
    EXPECT_NEAR(s.epsilon, 1e-4 * std::sqrt(190.0 * 190.0 + 100.0 * 100.0 + 100.0 * 100.0), 1e-7);
}

// ---- valid files ---------------------------------------------------------------------

TEST(SceneFile, ReadsTheCompletedThesisExample) {
    std::vector<std::string> warnings;
    const Scene s = parse(k_valid, &warnings);
    expect_valid_scene(s);
    EXPECT_TRUE(warnings.empty());
}

TEST(SceneFile, AcceptsCrlfLineEnds) { expect_valid_scene(parse(replace_all(k_valid, "\n", "\r\n"))); }

TEST(SceneFile, AcceptsUtf8ByteOrderMark) {
    expect_valid_scene(parse(std::string("\xEF\xBB\xBF") + k_valid));
    expect_valid_scene(parse(std::string("\xEF\xBB\xBF") + replace_all(k_valid, "\n", "\r\n")));
}

TEST(SceneFile, AcceptsTabsAndExtraSpacesAroundTokens) {
    std::string t = replace_all(k_valid, ",", " \t ,\t  ");
    t = replace_all(t, ":", "\t : \t");
    t = replace_all(t, ";", "  ;\t");
    t = replace_all(t, "\n", " \t\n\t  ");  // trailing and leading blanks on every line
    t = replace_all(t, "up direction", "up \t direction");
    t = replace_all(t, "scene file version", "scene  file\tversion");
    expect_valid_scene(parse(t));
}

TEST(SceneFile, IgnoresBlankAndWhitespaceOnlyLines) {
    std::string t = "\n  \n" + replace_all(k_valid, "\n", "\n\n \t \n");
    expect_valid_scene(parse(t));
}

TEST(SceneFile, AcceptsExponentsSignsAndBareDots) {
    std::string t = edit(47, "radius: 5e1");
    t = replace_all(t, "position: -40, -50, -150", "position: -4.0E+1, -5e+01, -1.5e2");
    t = replace_all(t, "transparency: 0.3", "transparency: 3e-1");
    t = replace_all(t, "reflection: 0.5", "reflection: .5");
    t = replace_all(t, "zoom: 3400", "zoom: +3.4e3");
    t = replace_all(t, "shininess: 50", "shininess: 50.");
    t = replace_all(t, "color: 1, 0.9, 0.8", "color: 1E0, 9e-1, 0.08e1");
    expect_valid_scene(parse(t));
}

TEST(SceneFile, AcceptsBlocksInAnyOrderAndNumbersMaterialsInFileOrder) {
    // Reverse the blocks: the second material block now comes first, so it is material 1.
    const std::string text = k_valid;
    const std::size_t body = text.find("<Camera>");
    std::vector<std::string> blocks;
    for (std::size_t p = body; p < text.size();) {
        const std::size_t e = text.find("<end>\n", p) + 6;
        blocks.push_back(text.substr(p, e - p));
        p = e;
    }
    ASSERT_EQ(blocks.size(), 7u);
    std::string reversed = text.substr(0, body);
    for (auto it = blocks.rbegin(); it != blocks.rend(); ++it) reversed += *it;
    const Scene s = parse(reversed);
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_FLOAT_EQ(s.materials[0].shininess, 20.0f);
    EXPECT_FLOAT_EQ(s.materials[0].refraction, 1.5f);
    EXPECT_FLOAT_EQ(s.materials[1].shininess, 50.0f);
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_EQ(s.spheres[0].material, 0u);  // "material: 1" = the first material in the file
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 50.0f);
    ASSERT_EQ(s.triangles.size(), 2u);
    expect_vec(s.triangles[0].a, 30, -100, -150);  // triangle order within a block is kept
    EXPECT_EQ(s.camera.width, 700);
}

TEST(SceneFile, NextSeparatesObjectsOfOneBlockAndMaterialsCountAcrossBlocks) {
    // Both materials in one block with <next> gives the same scene as two blocks.
    std::string t = k_valid;
    t = replace_all(t, "transparency: 0\n<end>\n<Material>\n", "transparency: 0\n<next>\n");
    ASSERT_NE(t, k_valid);
    expect_valid_scene(parse(t));
    // Triangles split into two blocks, spheres sharing one block with <next>.
    std::string u = replace_all(k_valid, "material: 2\n<next>\n", "material: 2\n<end>\n<Triangle>\n");
    u = replace_all(u, "Number of objects: 3", "Number of objects: 4");
    u = replace_all(u, "material: 1\n<end>\n",
                    "material: 1\n<next>\nposition: 1, 2, 3\nradius: 0.25\ncolor: 0, 0, 1\nmaterial: 2\n<end>\n");
    const Scene s = parse(u);
    ASSERT_EQ(s.triangles.size(), 2u);
    ASSERT_EQ(s.spheres.size(), 2u);
    expect_vec(s.spheres[1].center, 1, 2, 3);
    EXPECT_FLOAT_EQ(s.spheres[1].radius, 0.25f);
    EXPECT_EQ(s.spheres[1].material, 1u);
}

TEST(SceneFile, AcceptsMaterialsDefinedAfterTheObjectsThatUseThem) {
    // k_valid's triangles (material 2) already precede both materials; a sphere at the top
    // referring to material 2 before any material block is fine too.
    std::string t =
        replace_all(k_valid, "<Camera>\n",
                    "<Sphere>\nposition: 0, 0, 0\nradius: 1\ncolor: 1, 1, 1\nmaterial: 2\n<end>\n<Camera>\n");
    t = replace_all(t, "Number of objects: 3", "Number of objects: 4");
    const Scene s = parse(t);
    ASSERT_EQ(s.spheres.size(), 2u);
    EXPECT_EQ(s.spheres[0].material, 1u);
}

TEST(SceneFile, AcceptsLimitValues) {
    std::string t = edit(23, "width: 16384");
    t = replace_all(t, "height: 500", "height: 1");
    t = replace_all(t, "depth: 3", "depth: 16");
    t = replace_all(t, "reflection: 0.5", "reflection: 1");
    t = replace_all(t, "shininess: 50", "shininess: 0");
    t = replace_all(t, "color: 1, 0.9, 0.8", "color: 0, 0, 7.5");  // a light above 1 is brighter
    const Scene s = parse(t);
    EXPECT_EQ(s.camera.width, gpurt::k_max_image_side);
    EXPECT_EQ(s.camera.height, 1);
    EXPECT_EQ(s.settings.depth, gpurt::k_max_depth);
    expect_vec(s.lights[0].color, 0, 0, 7.5f);
    const Scene d0 = parse(edit(25, "depth: 0"));
    EXPECT_EQ(d0.settings.depth, 0);
}

TEST(SceneFile, NormalizesCameraVectors) {
    std::string t = edit(8, "direction: 0, 0, -5");
    t = replace_all(t, "up direction: 0, 1, 0", "up direction: 0, 0.25, 0");
    t = replace_all(t, "right direction: 1, 0, 0", "right direction: 3e2, 0, 0");
    const Scene s = parse(t);
    expect_vec(s.camera.dir, 0, 0, -1);
    expect_vec(s.camera.up, 0, 1, 0);
    expect_vec(s.camera.right, 1, 0, 0);

    // An oblique frame: d = (1,1,0), u = (-1,1,0), d × u = (0,0,2).
    std::string o = edit(8, "direction: 1, 1, 0");
    o = replace_all(o, "up direction: 0, 1, 0", "up direction: -1, 1, 0");
    o = replace_all(o, "right direction: 1, 0, 0", "right direction: 0, 0, 7");
    std::vector<std::string> warnings;
    const Scene q = parse(o, &warnings);
    const float h = static_cast<float>(std::sqrt(0.5));
    expect_vec(q.camera.dir, h, h, 0);
    expect_vec(q.camera.up, -h, h, 0);
    expect_vec(q.camera.right, 0, 0, 1);
    EXPECT_TRUE(warnings.empty());
    // Nearly perpendicular (|cos| = 5e-4 <= 1e-3) is accepted.
    EXPECT_NO_THROW(parse(edit(9, "up direction: 0, 1, 0.0005")));
}

TEST(SceneFile, MirroredRightDirectionIsAcceptedWithAWarning) {
    const std::string t = edit(10, "right direction: -2, 0, 0");
    std::vector<std::string> warnings;
    const Scene s = parse(t, &warnings);
    expect_vec(s.camera.right, -1, 0, 0);  // kept as written: the image is mirrored
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].rfind("scene.txt:10: warning: camera right direction is -(direction x up)", 0), 0u)
        << warnings[0];
    EXPECT_NO_THROW(parse(t));  // no warnings vector: still accepted, nothing printed
}

// ---- malformed files -------------------------------------------------------------------

struct BadScene {
    const char* name;
    std::string text;
    int line;            ///< expected InputError::line(); 0 for the whole file
    std::string prefix;  ///< expected start of what()
};

std::ostream& operator<<(std::ostream& os, const BadScene& b) { return os << b.name; }

std::vector<BadScene> bad_scenes() {
    const std::string sph = "(expected one of: position, radius, color, material)";
    return {
        // header
        {"EmptyFile", "", 0, "scene.txt: file is empty: expected the header line 'scene file version 1.0'"},
        {"OnlyBlankLines", "\n \r\n\t\n", 0, "scene.txt: file is empty"},
        {"HeaderCut", first_lines(2), 0, "scene.txt: file ends inside the header: expected 'Number of objects: N'"},
        {"NotASceneFile", edit(1, "hello world"), 1,
         "scene.txt:1: expected the header line 'scene file version 1.0', got 'hello world'"},
        {"VersionWordMissing", edit(1, "scene file 1.0"), 1,
         "scene.txt:1: expected the header line 'scene file version 1.0', got 'scene file 1.0'"},
        {"Version14", edit(1, "scene file version 1.4"), 1,
         "scene.txt:1: unsupported scene file version '1.4': this reader reads versions 1.0, 1.1, 1.2 and 1.3"},
        {"MeshNeedsVersion11", std::string(k_valid) + "<Mesh>\nfile: a.obj\nmaterial: 1\n<end>\n", 51,
         "scene.txt:51: unknown tag '<Mesh>'"},
        {"Version2", edit(1, "scene file version 2"), 1, "scene.txt:1: unsupported scene file version '2'"},
        {"VersionTrailingWord", edit(1, "scene file version 1.0 beta"), 1,
         "scene.txt:1: expected the header line 'scene file version 1.0', got 'scene file version 1.0 beta'"},
        {"HeaderWrongNoun", edit(2, "Number of light: 1"), 2,
         "scene.txt:2: expected the header line 'Number of lights: N', got 'Number of light: 1'"},
        {"HeaderWrongOrder", edit(3, "Number of materials: 2"), 3,
         "scene.txt:3: expected the header line 'Number of objects: N', got 'Number of materials: 2'"},
        {"HeaderNegativeCount", edit(3, "Number of objects: -1"), 3,
         "scene.txt:3: the number of objects must be a decimal integer >= 0, got '-1'"},
        {"HeaderFractionalCount", edit(4, "Number of materials: 2.0"), 4,
         "scene.txt:4: the number of materials must be a decimal integer >= 0, got '2.0'"},
        {"HeaderMissingCount", edit(2, "Number of lights:"), 2,
         "scene.txt:2: the number of lights must be a decimal integer >= 0, got ''"},
        {"TooManyLights", edit(2, "Number of lights: 1025"), 2,
         "scene.txt:2: header says 1025 lights, more than the limit of 1024"},
        {"TooManyObjects", edit(3, "Number of objects: 99999999999999999999999"), 3,
         "scene.txt:3: header says 99999999999999999999999 objects, more than the limit of 16777216"},
        {"TooManyMaterials", edit(4, "Number of materials: 65537"), 4,
         "scene.txt:4: header says 65537 materials, more than the limit of 65536"},
        {"OldMacLineEnds", replace_all(k_valid, "\n", "\r"), 1,
         "scene.txt:1: expected the header line 'scene file version 1.0', got 'scene file version 1.0\\x0DNumber"},
        // counts
        {"HeaderSaysMoreObjects", edit(3, "Number of objects: 4"), 0,
         "scene.txt: header says 4 objects, file defines 3"},
        {"HeaderSaysFewerObjects", edit(3, "Number of objects: 2"), 0,
         "scene.txt: header says 2 objects, file defines 3"},
        {"HeaderSaysMoreLights", edit(2, "Number of lights: 2"), 0, "scene.txt: header says 2 lights, file defines 1"},
        {"HeaderSaysFewerMaterials", edit(4, "Number of materials: 1"), 0,
         "scene.txt: header says 1 material, file defines 2"},
        // block structure
        {"UnknownTag", edit(45, "<Cube>"), 45,
         "scene.txt:45: unknown tag '<Cube>' (expected one of: <Camera>, <Screen>, <Light>, <Material>, <Sphere>, "
         "<Triangle>)"},
        {"LowercaseTag", edit(45, "<sphere>"), 45, "scene.txt:45: unknown tag '<sphere>'"},
        {"TagWithTrailingText", edit(45, "<Sphere> position: 0, 0, 0"), 45,
         "scene.txt:45: unknown tag '<Sphere> position: 0, 0, 0'"},
        {"TagInsideOpenBlock", edit(50, "<Triangle>"), 50,
         "scene.txt:50: <Sphere> opened at line 45 is not closed: expected a key, <next> or <end>, got '<Triangle>'"},
        {"EndOutsideBlock", edit(13, "<end>"), 13,
         "scene.txt:13: '<end>' outside a block: expected a tag such as <Sphere> to open one"},
        {"NextOutsideBlock", edit(5, "<next>"), 5, "scene.txt:5: '<next>' outside a block"},
        {"KeyOutsideBlock", edit(13, "radius: 3"), 13,
         "scene.txt:13: expected a tag such as <Sphere> to open a block, got 'radius: 3'"},
        {"TruncatedBlock", first_lines(49), 45,
         "scene.txt:45: <Sphere> is not closed: the file ends (line 49) before its <end>"},
        {"TruncatedAfterNext", first_lines(17), 13, "scene.txt:13: <Triangle> is not closed: the file ends (line 17)"},
        {"KeyWithoutColon", edit(47, "radius 50"), 47,
         "scene.txt:47: expected 'key: value' in <Sphere>, got 'radius 50'"},
        {"UnknownKey", edit(48, "colour: 1, 0, 0"), 48, "scene.txt:48: unknown key 'colour' in <Sphere> " + sph},
        {"KeyOfAnotherBlock", edit(47, "zoom: 3"), 47, "scene.txt:47: unknown key 'zoom' in <Sphere> " + sph},
        {"CapitalizedKey", edit(47, "Radius: 50"), 47, "scene.txt:47: unknown key 'Radius' in <Sphere>"},
        {"DuplicateKey", edit(48, "radius: 20"), 48,
         "scene.txt:48: duplicate key 'radius' in <Sphere> (first at line 47)"},
        {"MissingKey", blank(47, 47), 45,
         "scene.txt:45: <Sphere> is missing key 'radius' (required: position, radius, color, material)"},
        {"MissingKeyAfterNext", blank(20, 20), 17,
         "scene.txt:17: <Triangle> (object 2 of the block at line 13) is missing key 'material' (required: vertices, "
         "color, material)"},
        {"MissingCameraZoom", blank(11, 11), 6, "scene.txt:6: <Camera> is missing key 'zoom'"},
        {"EmptyBlock", blank(46, 49), 45, "scene.txt:45: <Sphere> is missing key 'position'"},
        {"NoCamera", blank(6, 12), 0, "scene.txt: no <Camera> block: exactly one is required"},
        {"NoScreen", blank(22, 26), 0, "scene.txt: no <Screen> block: exactly one is required"},
        {"TwoCameras", edit(12, "<next>"), 12,
         "scene.txt:12: more than one camera: exactly one <Camera> is allowed (the first is at line 6)"},
        {"TwoScreens", std::string(k_valid) + "<Screen>\nwidth: 1\nheight: 1\ndepth: 0\n<end>\n", 51,
         "scene.txt:51: more than one screen: exactly one <Screen> is allowed (the first is at line 22)"},
        // numbers
        {"NegativeRadius", edit(47, "radius: -3"), 47, "scene.txt:47: sphere radius must be > 0, got -3"},
        {"ZeroRadius", edit(47, "radius: 0"), 47, "scene.txt:47: sphere radius must be > 0, got 0"},
        {"NaN", edit(47, "radius: nan"), 47,
         "scene.txt:47: sphere radius must be a finite number, got 'nan' (NaN and infinity are refused)"},
        {"NegativeNaN", edit(34, "reflection: -NaN"), 34,
         "scene.txt:34: material reflection must be a finite number, got '-NaN'"},
        {"Infinity", edit(11, "zoom: inf"), 11, "scene.txt:11: camera zoom must be a finite number, got 'inf'"},
        {"InfinityInVector", edit(7, "position: 0, -Infinity, 1000"), 7,
         "scene.txt:7: camera position y must be a finite number, got '-Infinity'"},
        {"FloatOverflow", edit(47, "radius: 1e39"), 47,
         "scene.txt:47: sphere radius is out of the range of a float (about 3.4e38), got '1e39'"},
        {"DoubleOverflow", edit(46, "position: 1e999999, 0, 0"), 46,
         "scene.txt:46: sphere position x is out of the range"},
        {"NotANumber", edit(47, "radius: abc"), 47,
         "scene.txt:47: sphere radius must be a decimal number (like -1.5e3), got 'abc'"},
        {"HexNumber", edit(47, "radius: 0x10"), 47,
         "scene.txt:47: sphere radius must be a decimal number (like -1.5e3), got '0x10'"},
        {"DecimalComma", edit(34, "reflection: 0,5"), 34,
         "scene.txt:34: material reflection must be a decimal number (like -1.5e3), got '0,5'"},
        {"ExponentWithoutDigits", edit(47, "radius: 1e"), 47,
         "scene.txt:47: sphere radius must be a decimal number (like -1.5e3), got '1e'"},
        {"LoneDot", edit(47, "radius: ."), 47,
         "scene.txt:47: sphere radius must be a decimal number (like -1.5e3), got '.'"},
        {"TwoNumbers", edit(47, "radius: 5 6"), 47,
         "scene.txt:47: sphere radius must be a decimal number (like -1.5e3), got '5 6'"},
        {"ControlByteShownEscaped", edit(47, std::string("radius: 5\x01", 10)), 47,
         "scene.txt:47: sphere radius must be a decimal number (like -1.5e3), got '5\\x01'"},
        {"EmptyValue", edit(47, "radius:"), 47, "scene.txt:47: sphere radius must be a number, got nothing"},
        {"TwoComponents", edit(46, "position: 1, 2"), 46,
         "scene.txt:46: sphere position must be 3 numbers separated by commas (x, y, z), got 2 in '1, 2'"},
        {"FourComponents", edit(48, "color: 1, 0, 0, 1"), 48,
         "scene.txt:48: sphere color must be 3 numbers separated by commas (x, y, z), got 4"},
        {"EmptyComponent", edit(46, "position: 1, , 3"), 46,
         "scene.txt:46: sphere position y must be a number, got nothing"},
        {"TrailingComma", edit(46, "position: 1, 2, 3,"), 46,
         "scene.txt:46: sphere position must be 3 numbers separated by commas (x, y, z), got 4"},
        {"TwoVertices", edit(14, "vertices: 30, -100, -150; 100, -100, -100"), 14,
         "scene.txt:14: triangle vertices must be 3 points separated by ';' (x, y, z; x, y, z; x, y, z), got 2"},
        {"BadVertexComponent", edit(14, "vertices: 30, -100, -150; 100, x, -100; 30, 0, -150"), 14,
         "scene.txt:14: triangle vertex B y must be a decimal number (like -1.5e3), got 'x'"},
        {"ShortVertex", edit(18, "vertices: 30, 0, -150; 100, -100, -100; 100, 0"), 18,
         "scene.txt:18: triangle vertex C must be 3 numbers separated by commas (x, y, z), got 2"},
        {"ZeroAreaTriangle", edit(14, "vertices: 0, 0, 0; 1, 1, 1; 2, 2, 2"), 14,
         "scene.txt:14: triangle has zero area (its vertices are collinear or coincide), so it has no normal"},
        {"CoincidentVertices", edit(18, "vertices: 1, 2, 3; 1, 2, 3; 4, 5, 6"), 18,
         "scene.txt:18: triangle has zero area"},
        {"HugeTriangle", edit(14, "vertices: 0, 0, 0; 3e38, 0, 0; 0, 3e38, 0"), 14,
         "scene.txt:14: triangle is too large: its normal overflows a float"},
        // integers
        {"FractionalMaterial", edit(49, "material: 1.5"), 49,
         "scene.txt:49: sphere material must be an integer, got '1.5'"},
        {"MaterialZero", edit(49, "material: 0"), 49,
         "scene.txt:49: sphere material must be >= 1 (materials are numbered from 1), got 0"},
        {"MaterialOutOfRange", edit(49, "material: 3"), 49,
         "scene.txt:49: sphere material 3 is out of range: the file defines 2 materials (1..2)"},
        {"TriangleMaterialOutOfRange", edit(20, "material: 99999999999999"), 20,
         "scene.txt:20: triangle material 99999999999999 is out of range: the file defines 2 materials (1..2)"},
        {"WidthZero", edit(23, "width: 0"), 23, "scene.txt:23: screen width must be 1..16384, got 0"},
        {"HeightTooLarge", edit(24, "height: 16385"), 24, "scene.txt:24: screen height must be 1..16384, got 16385"},
        {"WidthNotInteger", edit(23, "width: 700.0"), 23, "scene.txt:23: screen width must be an integer, got '700.0'"},
        {"WidthHuge", edit(23, "width: 123456789012345678901234567890"), 23,
         "scene.txt:23: screen width must be 1..16384, got 123456789012345678901234567890"},
        {"DepthNegative", edit(25, "depth: -1"), 25, "scene.txt:25: screen depth must be 0..16, got -1"},
        {"DepthTooLarge", edit(25, "depth: 17"), 25, "scene.txt:25: screen depth must be 0..16, got 17"},
        // ranges
        {"ReflectionAboveOne", edit(34, "reflection: 1.5"), 34,
         "scene.txt:34: material reflection must be in [0, 1], got 1.5"},
        {"TransparencyNegative", edit(43, "transparency: -0.1"), 43,
         "scene.txt:43: material transparency must be in [0, 1], got -0.1"},
        {"RefractionZero", edit(42, "refraction: 0"), 42,
         "scene.txt:42: material refraction (index of refraction) must be > 0, got 0"},
        {"ShininessNegative", edit(32, "shininess: -1"), 32, "scene.txt:32: material shininess must be >= 0, got -1"},
        {"SpecularNegative", edit(40, "specular: -0.5"), 40, "scene.txt:40: material specular must be >= 0, got -0.5"},
        {"LightColorNegative", edit(29, "color: 1, -0.5, 1"), 29,
         "scene.txt:29: light color components must be >= 0, got 1, -0.5, 1"},
        {"SphereColorNegative", edit(48, "color: -1, 0, 0"), 48,
         "scene.txt:48: sphere color components must be >= 0, got -1, 0, 0"},
        {"TriangleColorNegative", edit(19, "color: 0.24, 0.4, -1e-3"), 19,
         "scene.txt:19: triangle color components must be >= 0, got 0.24, 0.4, -1e-3"},
        // camera
        {"ZoomZero", edit(11, "zoom: 0"), 11, "scene.txt:11: camera zoom must be > 0, got 0"},
        {"ZoomNegative", edit(11, "zoom: -3400"), 11, "scene.txt:11: camera zoom must be > 0, got -3400"},
        {"ZeroDirection", edit(8, "direction: 0, 0, 0"), 8,
         "scene.txt:8: camera direction must be a non-zero vector, got 0, 0, 0"},
        {"ZeroUp", edit(9, "up direction: 0, 0.0, -0"), 9,
         "scene.txt:9: camera up direction must be a non-zero vector, got 0, 0.0, -0"},
        {"UpNotPerpendicular", edit(9, "up direction: 0, 1, 0.1"), 9,
         "scene.txt:9: camera up direction is not perpendicular to direction (|cos| = 0.0995, must be <= 0.001)"},
        {"RightNotPerpendicularToDirection", edit(10, "right direction: 1, 0, 0.5"), 10,
         "scene.txt:10: camera right direction is not perpendicular to direction (|cos| = 0.447"},
        {"RightNotPerpendicularToUp", edit(10, "right direction: 1, 0.01, 0"), 10,
         "scene.txt:10: camera right direction is not perpendicular to up direction (|cos| = 0.01"},
        {"RightEqualsUp", edit(10, "right direction: 0, 1, 0"), 10,
         "scene.txt:10: camera right direction is not perpendicular to up direction (|cos| = 1"},
        // more objects than the header says, stored beyond the header count: still a count error
        {"ExtraObject", edit(50, "<next>\nposition: 0, 0, 0\nradius: 1\ncolor: 1, 1, 1\nmaterial: 1\n<end>"), 0,
         "scene.txt: header says 3 objects, file defines 4"},
        {"ByteOrderMarkMidFile", edit(45, "\xEF\xBB\xBF<Sphere>"), 45,
         "scene.txt:45: expected a tag such as <Sphere> to open a block, got '\xEF\xBB\xBF<Sphere>'"},
    };
}

class SceneFileRefuses : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneFileRefuses, WithFileLineAndMessage) {
    const BadScene& b = GetParam();
    try {
        parse(b.text);
        FAIL() << "accepted a malformed scene; expected: " << b.prefix;
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(b.prefix, 0), 0u) << "got:      " << what << "\nexpected: " << b.prefix << "...";
        EXPECT_EQ(e.file(), "scene.txt");
        EXPECT_EQ(e.line(), b.line) << what;
    }
}

INSTANTIATE_TEST_SUITE_P(Malformed, SceneFileRefuses, ::testing::ValuesIn(bad_scenes()),
                         [](const ::testing::TestParamInfo<BadScene>& p) { return std::string(p.param.name); });

TEST(SceneFile, HasAtLeast35MalformedCases) { EXPECT_GE(bad_scenes().size(), 35u); }

// ---- read_scene_file -------------------------------------------------------------------

/// A fresh temporary directory, removed (with the files the test made) at scope exit.
struct TempDir {
    std::string path;
    std::vector<std::string> files;
    TempDir() {
        char tmpl[] = "/tmp/gpurt_scene_test_XXXXXX";
        const char* p = ::mkdtemp(tmpl);
        if (p) path = p;
    }
    std::string file(const std::string& name) {
        files.push_back(path + "/" + name);
        return files.back();
    }
    ~TempDir() {
        for (const std::string& f : files) ::unlink(f.c_str());
        if (!path.empty()) ::rmdir(path.c_str());
    }
};

template <class E>
std::string expect_throws(const std::string& path) {
    try {
        gpurt::read_scene_file(path);
    } catch (const E& e) { return e.what(); } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type: " << e.what();
        return {};
    }
    ADD_FAILURE() << "read_scene_file(" << path << ") did not throw";
    return {};
}

TEST(SceneFileRead, ReadsAFileAndNamesItInErrors) {
    TempDir dir;
    ASSERT_FALSE(dir.path.empty());
    const std::string good = dir.file("good.txt");
    std::ofstream(good, std::ios::binary) << k_valid;
    expect_valid_scene(gpurt::read_scene_file(good));

    const std::string bad = dir.file("bad.txt");
    std::ofstream(bad, std::ios::binary) << edit(47, "radius: -3");
    EXPECT_EQ(expect_throws<InputError>(bad), bad + ":47: sphere radius must be > 0, got -3");

    const std::string count = dir.file("count.txt");
    std::ofstream(count, std::ios::binary) << edit(3, "Number of objects: 2");
    EXPECT_EQ(expect_throws<InputError>(count), count + ": header says 2 objects, file defines 3");
}

TEST(SceneFileRead, PassesWarningsThrough) {
    TempDir dir;
    const std::string p = dir.file("mirror.txt");
    std::ofstream(p, std::ios::binary) << edit(10, "right direction: -1, 0, 0");
    std::vector<std::string> warnings;
    gpurt::read_scene_file(p, &warnings);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0].rfind(p + ":10: warning:", 0), 0u) << warnings[0];
}

TEST(SceneFileRead, MissingFileIsAnIoErrorNamingThePath) {
    const std::string what = expect_throws<IoError>("/nonexistent/dir/scene.txt");
    EXPECT_NE(what.find("'/nonexistent/dir/scene.txt'"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
}

// The kind of file is gpurt's refusal, not the OS's: an InputError (exit 2), as for a mesh.
TEST(SceneFileRead, RefusesADirectory) {
    TempDir dir;
    EXPECT_EQ(expect_throws<InputError>(dir.path), dir.path + ": cannot open scene file: is a directory");
}

TEST(SceneFileRead, RefusesACharacterDeviceWithoutReadingIt) {
    EXPECT_EQ(expect_throws<InputError>("/dev/zero"),
              "/dev/zero: cannot open scene file: not a regular file (a character device)");
}

TEST(SceneFileRead, RefusesAFifoWithoutHanging) {
    TempDir dir;
    const std::string fifo = dir.file("pipe");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string what = expect_throws<InputError>(fifo);
    EXPECT_NE(what.find("not a regular file (a FIFO, named pipe)"), std::string::npos) << what;
}

TEST(SceneFileRead, RefusesAFileAboveTheSizeLimitBeforeReadingIt) {
    TempDir dir;
    const std::string big = dir.file("big.txt");
    { std::ofstream(big, std::ios::binary) << k_valid; }
    // Sparse: no disk blocks are used, but stat reports limit + 1 bytes.
    ASSERT_EQ(::truncate(big.c_str(), static_cast<off_t>(gpurt::k_max_scene_file_bytes + 1)), 0);
    EXPECT_EQ(expect_throws<InputError>(big).rfind(big + ": file is larger than the limit of 1073741824 bytes", 0), 0u);
}

TEST(SceneFileRead, ReadsProcFilesWhoseStatSizeIsZero) {
    // /proc files report size 0; the reader must read them in bounded chunks and then
    // refuse the content (it is not a scene) rather than take the size at its word.
    struct stat st {};
    if (::stat("/proc/self/status", &st) != 0) GTEST_SKIP() << "no /proc";
    const std::string what = expect_throws<InputError>("/proc/self/status");
    EXPECT_EQ(what.rfind("/proc/self/status:1: expected the header line 'scene file version 1.0', got 'Name:", 0), 0u)
        << what;
}

}  // namespace
