// Scene file version 1.1 (<Mesh>, docs/scene-format.md "Version 1.1: meshes") and the
// quick-look scene of io/quick_look.hpp. Fixtures: tests/unit/data/meshes/ (hand-written OBJ
// and MTL files); every expected value below is worked out by hand from those files.
#include "gpurt/io/quick_look.hpp"
#include "gpurt/io/scene_file.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using gpurt::InputError;
using gpurt::Scene;
using gpurt::Vec3;

const std::string k_dir = std::string(GPURT_SOURCE_DIR) + "/tests/unit/data/meshes";
/// Name given to parse_scene_text: a scene file in the fixture folder (it need not exist;
/// mesh paths are resolved against its folder).
const std::string k_name = k_dir + "/scene.txt";

/// A 1.1 scene (1 light, 2 materials, camera, screen) whose body ends with `tail`, which
/// starts at line 35. `objects` is the header's object count.
std::string scene_with(const std::string& tail, int objects = 1, const char* version = "1.1") {
    return std::string("scene file version ") + version + "\n" +  // 1
           "Number of lights: 1\n"                                // 2
           "Number of objects: " +
           std::to_string(objects) +
           "\n"                          // 3
           "Number of materials: 2\n"    // 4
           "<Camera>\n"                  // 5
           "position: 0, 0, 100\n"       // 6
           "direction: 0, 0, -1\n"       // 7
           "up direction: 0, 1, 0\n"     // 8
           "right direction: 1, 0, 0\n"  // 9
           "zoom: 500\n"                 // 10
           "<end>\n"                     // 11
           "<Screen>\n"                  // 12
           "width: 64\n"                 // 13
           "height: 48\n"                // 14
           "depth: 1\n"                  // 15
           "<end>\n"                     // 16
           "<Light>\n"                   // 17
           "position: 0, 50, 50\n"       // 18
           "color: 1, 1, 1\n"            // 19
           "<end>\n"                     // 20
           "<Material>\n"                // 21
           "shininess: 10\n"             // 22
           "specular: 0.5\n"             // 23
           "reflection: 0\n"             // 24
           "refraction: 1\n"             // 25
           "transparency: 0\n"           // 26
           "<end>\n"                     // 27
           "<Material>\n"                // 28
           "shininess: 20\n"             // 29
           "specular: 0.2\n"             // 30
           "reflection: 0.3\n"           // 31
           "refraction: 1\n"             // 32
           "transparency: 0\n"           // 33
           "<end>\n"                     // 34
           + tail;                       // 35 ...
}

Scene parse(const std::string& text) { return gpurt::parse_scene_text(text, k_name); }

/// The InputError message of parsing `text` ("" when it parses).
std::string error_of(const std::string& text) {
    try {
        parse(text);
    } catch (const InputError& e) { return e.what(); }
    return "";
}

void expect_near(const Vec3& v, float x, float y, float z, float tol = 1e-5f) {
    EXPECT_NEAR(v.x, x, tol);
    EXPECT_NEAR(v.y, y, tol);
    EXPECT_NEAR(v.z, z, tol);
}

}  // namespace

// ---- reading ---------------------------------------------------------------------------

TEST(SceneMesh, TetrahedronWithMtlColoursAndNoTransform) {
    const Scene s = parse(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 2\n<end>\n"));
    ASSERT_EQ(s.triangles.size(), 4u);
    EXPECT_TRUE(s.spheres.empty());
    // Faces in file order, corners in face order: f 1 3 2, f 1 2 4, f 1 4 3, f 2 3 4.
    const Vec3 v[4] = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int f = 0; f < 4; ++f) {
        SCOPED_TRACE(f);
        expect_near(s.triangles[f].a, v[faces[f][0]].x, v[faces[f][0]].y, v[faces[f][0]].z, 0.0f);
        expect_near(s.triangles[f].b, v[faces[f][1]].x, v[faces[f][1]].y, v[faces[f][1]].z, 0.0f);
        expect_near(s.triangles[f].c, v[faces[f][2]].x, v[faces[f][2]].y, v[faces[f][2]].z, 0.0f);
        EXPECT_EQ(s.triangles[f].material, 1u) << "'material: 2' is 0-based index 1";
    }
    // Face 1 has no usemtl: the default 0.8 grey; then tetra.mtl's red and green Kd.
    expect_near(s.triangles[0].color, 0.8f, 0.8f, 0.8f, 0.0f);
    expect_near(s.triangles[1].color, 0.9f, 0.1f, 0.2f, 0.0f);
    expect_near(s.triangles[2].color, 0.1f, 0.8f, 0.3f, 0.0f);
    expect_near(s.triangles[3].color, 0.1f, 0.8f, 0.3f, 0.0f);
    // ε of SPEC §2 over the mesh: box [0, 1]³, diagonal √3.
    EXPECT_NEAR(s.epsilon, 1e-4f * std::sqrt(3.0f), 1e-9f);
}

TEST(SceneMesh, ColorKeyOverridesMtlColours) {
    const Scene s = parse(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\ncolor: 0.25, 0.5, 0.75\n<end>\n"));
    ASSERT_EQ(s.triangles.size(), 4u);
    for (const gpurt::Triangle& t : s.triangles) {
        expect_near(t.color, 0.25f, 0.5f, 0.75f, 0.0f);
        EXPECT_EQ(t.material, 0u);
    }
}

TEST(SceneMesh, TransformScalesThenRotatesAboutXThenYThenZThenTranslates) {
    const Scene s =
        parse(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nposition: 10, 20, 30\n"
                         "scale: 2, 3, 4\nrotation: 90, 90, 90\n<end>\n"));
    ASSERT_EQ(s.triangles.size(), 4u);
    // By hand: Rx(90°)(x, y, z) = (x, −z, y); Ry(90°)(x, y, z) = (z, y, −x); Rz(90°)(x, y, z) =
    // (−y, x, z); so Rz Ry Rx (x, y, z) = (z, y, −x). Corners scaled by (2, 3, 4):
    //   (0,0,0) -> (10, 20, 30); (2,0,0) -> (0,0,−2) + t = (10, 20, 28);
    //   (0,3,0) -> (0,3,0) + t = (10, 23, 30); (0,0,4) -> (4,0,0) + t = (14, 20, 30).
    // (The other orders give different points: z, y, x gives (z, −y, x).)
    const Vec3 w[4] = {Vec3(10, 20, 30), Vec3(10, 20, 28), Vec3(10, 23, 30), Vec3(14, 20, 30)};
    const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int f = 0; f < 4; ++f) {
        SCOPED_TRACE(f);
        expect_near(s.triangles[f].a, w[faces[f][0]].x, w[faces[f][0]].y, w[faces[f][0]].z);
        expect_near(s.triangles[f].b, w[faces[f][1]].x, w[faces[f][1]].y, w[faces[f][1]].z);
        expect_near(s.triangles[f].c, w[faces[f][2]].x, w[faces[f][2]].y, w[faces[f][2]].z);
    }
}

TEST(SceneMesh, RotationIsRightHandedAboutEachAxis) {
    // Corner (0, 1, 0) of the tetrahedron is face 1's second corner (f 1 3 2); (1, 0, 0) its third.
    struct Case {
        const char* rotation;
        Vec3 y_axis_to, x_axis_to;
    };
    const Case cases[] = {
        {"90, 0, 0", Vec3(0, 0, 1), Vec3(1, 0, 0)},   // about x: y -> z
        {"0, 90, 0", Vec3(0, 1, 0), Vec3(0, 0, -1)},  // about y: x -> −z
        {"0, 0, 90", Vec3(-1, 0, 0), Vec3(0, 1, 0)},  // about z: x -> y, y -> −x
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.rotation);
        const Scene s = parse(
            scene_with(std::string("<Mesh>\nfile: tetra.obj\nmaterial: 1\nrotation: ") + c.rotation + "\n<end>\n"));
        ASSERT_EQ(s.triangles.size(), 4u);
        expect_near(s.triangles[0].b, c.y_axis_to.x, c.y_axis_to.y, c.y_axis_to.z);
        expect_near(s.triangles[0].c, c.x_axis_to.x, c.x_axis_to.y, c.x_axis_to.z);
    }
}

TEST(SceneMesh, ScaleMayBeOneNumber) {
    const Scene s = parse(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nscale: 2.5\n<end>\n"));
    ASSERT_EQ(s.triangles.size(), 4u);
    expect_near(s.triangles[3].a, 2.5f, 0, 0, 0.0f);  // f 2 3 4
    expect_near(s.triangles[3].b, 0, 2.5f, 0, 0.0f);
    expect_near(s.triangles[3].c, 0, 0, 2.5f, 0.0f);
}

TEST(SceneMesh, PolygonsTriangulatedAndZeroAreaFacesDropped) {
    // sub/quad.obj: one 2 × 2 quad in y = 0 and one face of three collinear corners.
    const Scene s = parse(scene_with("<Mesh>\nfile: sub/quad.obj\nmaterial: 1\n<end>\n"));
    ASSERT_EQ(s.triangles.size(), 2u);
    float area = 0.0f;
    for (const gpurt::Triangle& t : s.triangles) {
        for (const Vec3& p : {t.a, t.b, t.c}) {
            EXPECT_EQ(p.y, 0.0f);
            EXPECT_EQ(std::fabs(p.x), 1.0f);
            EXPECT_EQ(std::fabs(p.z), 1.0f);
        }
        area += 0.5f * glm::length(glm::cross(t.b - t.a, t.c - t.a));
    }
    EXPECT_FLOAT_EQ(area, 4.0f);
}

TEST(SceneMesh, EachMeshCountsAsOneObjectInTheHeader) {
    const std::string body =
        "<Mesh>\nfile: tetra.obj\nmaterial: 1\n<next>\nfile: sub/quad.obj\nmaterial: 2\n<end>\n"  // 35-41
        "<Sphere>\nposition: 0, 0, 0\nradius: 1\ncolor: 1, 1, 1\nmaterial: 1\n<end>\n";           // 42-47
    const Scene s = parse(scene_with(body, 3));
    EXPECT_EQ(s.triangles.size(), 6u);
    EXPECT_EQ(s.spheres.size(), 1u);
    EXPECT_EQ(s.triangles[0].material, 0u);
    EXPECT_EQ(s.triangles[5].material, 1u);
    // Counting triangles instead of meshes is refused.
    EXPECT_EQ(error_of(scene_with(body, 7)), k_name + ": header says 7 objects, file defines 3");
}

TEST(SceneMesh, EpsilonCoversMeshTriangles) {
    // A unit sphere at the origin, and the tetrahedron moved out to (10, 20, 30) with corners
    // up to (14, 23, 30) (see the transform test): box [−1, −1, −1] .. [14, 23, 30].
    const std::string body =
        "<Sphere>\nposition: 0, 0, 0\nradius: 1\ncolor: 1, 1, 1\nmaterial: 1\n<end>\n"
        "<Mesh>\nfile: tetra.obj\nmaterial: 1\nposition: 10, 20, 30\nscale: 2, 3, 4\nrotation: 90, 90, 90\n<end>\n";
    const Scene s = parse(scene_with(body, 2));
    const float expected = 1e-4f * std::sqrt(15.0f * 15.0f + 24.0f * 24.0f + 31.0f * 31.0f);
    EXPECT_NEAR(s.epsilon, expected, 1e-6f * expected);
}

TEST(SceneMesh, PathsAreRelativeToTheSceneFilesFolder) {
    // tetra_scene.txt names "tetra.obj" and "sub/quad.obj"; the test runs elsewhere.
    const std::string file = k_dir + "/tetra_scene.txt";
    ASSERT_NE(std::filesystem::current_path(), std::filesystem::path(k_dir));
    const Scene s = gpurt::read_scene_file(file);
    ASSERT_EQ(s.triangles.size(), 6u);  // 4 + 2
    ASSERT_EQ(s.spheres.size(), 1u);
    // The quad: color key, position (0, −1, 0).
    for (int i = 4; i < 6; ++i) {
        expect_near(s.triangles[i].color, 0.5f, 0.25f, 1.0f, 0.0f);
        EXPECT_EQ(s.triangles[i].a.y, -1.0f);
        EXPECT_EQ(s.triangles[i].material, 1u);
    }

    // A relative scene path: the mesh is found relative to the scene's folder, not the
    // working directory.
    const std::filesystem::path cwd = std::filesystem::current_path();
    std::filesystem::current_path(std::string(GPURT_SOURCE_DIR) + "/tests/unit");
    std::string error;
    Scene r;
    try {
        r = gpurt::read_scene_file("data/meshes/tetra_scene.txt");
    } catch (const std::exception& e) { error = e.what(); }
    std::filesystem::current_path(cwd);
    EXPECT_EQ(error, "");
    EXPECT_EQ(r.triangles.size(), 6u);

    // An absolute mesh path is taken as it is.
    const Scene a = parse(scene_with("<Mesh>\nfile: " + k_dir + "/sub/quad.obj\nmaterial: 1\n<end>\n"));
    EXPECT_EQ(a.triangles.size(), 2u);
}

// ---- errors: exact FILE:LINE: message ----------------------------------------------------

TEST(SceneMesh, MeshInVersion10IsAnUnknownTag) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\n<end>\n", 1, "1.0")),
              k_name +
                  ":35: unknown tag '<Mesh>' (expected one of: <Camera>, <Screen>, <Light>, <Material>, "
                  "<Sphere>, <Triangle>); <Mesh> needs 'scene file version 1.1'");
}

TEST(SceneMesh, MissingMeshFileNamesTheFileKeyLine) {
    // The OS refuses the file: an IoError (exit 1), still naming the scene's line.
    std::string what;
    try {
        parse(scene_with("<Mesh>\nmaterial: 1\nfile: missing.obj\n<end>\n"));
    } catch (const gpurt::IoError& e) { what = e.what(); }
    EXPECT_EQ(what, k_name + ":37: cannot load mesh 'missing.obj': cannot open mesh '" + k_dir +
                        "/missing.obj': No such file or directory");
}

TEST(SceneMesh, MeshPathThatIsADirectory) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: sub\nmaterial: 1\n<end>\n")),
              k_name + ":36: cannot load mesh 'sub': " + k_dir + "/sub: cannot open mesh: is a directory");
}

TEST(SceneMesh, MalformedObj) {
    // bad_face.obj: "f 0 1 2" (OBJ indices start at 1), refused by gpurt's scan on its line
    // (tinyobjloader would say "Failed parse `f' line" without the corner).
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: bad_face.obj\nmaterial: 1\n<end>\n")),
              k_name + ":36: cannot load mesh 'bad_face.obj': " + k_dir +
                  "/bad_face.obj:4: face corner '0': vertex index 0: OBJ indices start at 1 (negative ones "
                  "count back from the last)");
}

TEST(SceneMesh, MaterialOutOfRange) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 3\n<end>\n")),
              k_name + ":37: mesh material 3 is out of range: the file defines 2 materials (1..2)");
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 0\n<end>\n")),
              k_name + ":37: mesh material must be >= 1 (materials are numbered from 1), got 0");
}

TEST(SceneMesh, ScaleMustBePositive) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nscale: 0\n<end>\n")),
              k_name + ":38: mesh scale must be > 0, got 0");
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nscale: 1, -2, 1\n<end>\n")),
              k_name + ":38: mesh scale must be > 0, got 1, -2, 1");
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nscale: -1\n<end>\n")),
              k_name + ":38: mesh scale must be > 0, got -1");
}

TEST(SceneMesh, UnknownKey) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\ncolour: 1, 0, 0\nmaterial: 1\n<end>\n")),
              k_name +
                  ":37: unknown key 'colour' in <Mesh> (expected one of: file, material, color, position, "
                  "scale, rotation); did you mean 'color'?");
}

TEST(SceneMesh, MissingFileKeyNamesTheBlockTagLine) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nmaterial: 1\nscale: 2\n<end>\n")),
              k_name + ":35: <Mesh> is missing key 'file' (required: file, material)");
    // In the second object of a block, the <next> line (as for the other blocks).
    EXPECT_EQ(
        error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\n<next>\nmaterial: 1\n<end>\n", 2)),
        k_name + ":38: <Mesh> (object 2 of the block at line 35) is missing key 'file' (required: file, material)");
}

TEST(SceneMesh, DuplicateKey) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nscale: 2\nscale: 3\n<end>\n")),
              k_name + ":39: duplicate key 'scale' in <Mesh> (first at line 38)");
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nfile: tetra.obj\nmaterial: 1\n<end>\n")),
              k_name + ":37: duplicate key 'file' in <Mesh> (first at line 36)");
}

TEST(SceneMesh, OtherValueErrors) {
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile:\nmaterial: 1\n<end>\n")),
              k_name + ":36: mesh file must name an OBJ or glTF file");
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\ncolor: -1, 0, 0\n<end>\n")),
              k_name + ":38: mesh color components must be >= 0, got -1, 0, 0");
    EXPECT_EQ(error_of(scene_with("<Mesh>\nfile: tetra.obj\nmaterial: 1\nrotation: 90, 0\n<end>\n")),
              k_name + ":38: mesh rotation must be 3 numbers separated by commas (x, y, z), got 2 in '90, 0'");
}

// ---- quick look ---------------------------------------------------------------------------

namespace {

/// Checks that every corner of box [lo, hi] projects inside the quick-look image, by the
/// camera of SPEC §3: a point P seen along D = normalize(zoom·d + (i + 0.5 − W/2)·r +
/// (H/2 − j − 0.5)·u) from O lies at i + 0.5 = W/2 + zoom·((P−O)·r)/((P−O)·d) and
/// j + 0.5 = H/2 − zoom·((P−O)·u)/((P−O)·d).
void expect_frames(const Scene& s, const Vec3& lo, const Vec3& hi) {
    const gpurt::Camera& c = s.camera;
    EXPECT_NEAR(glm::length(c.dir), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(c.up), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::length(c.right), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(c.dir, c.up), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(c.dir, c.right), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(c.up, c.right), 0.0f, 1e-5f);
    const float w = static_cast<float>(c.width), h = static_cast<float>(c.height);
    float min_x = w, max_x = 0, min_y = h, max_y = 0;
    for (int k = 0; k < 8; ++k) {
        const Vec3 p((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
        const Vec3 v = p - c.position;
        const float depth = glm::dot(v, c.dir);
        ASSERT_GT(depth, 0.0f) << "corner " << k << " is behind the camera";
        const float x = 0.5f * w + c.zoom * glm::dot(v, c.right) / depth;
        const float y = 0.5f * h - c.zoom * glm::dot(v, c.up) / depth;
        EXPECT_GE(x, 0.0f) << "corner " << k;
        EXPECT_LE(x, w) << "corner " << k;
        EXPECT_GE(y, 0.0f) << "corner " << k;
        EXPECT_LE(y, h) << "corner " << k;
        min_x = std::min(min_x, x), max_x = std::max(max_x, x);
        min_y = std::min(min_y, y), max_y = std::max(max_y, y);
    }
    // Framed, not lost in the distance: the box spans a good part of the smaller side.
    EXPECT_GT(std::max((max_x - min_x) / w, (max_y - min_y) / h), 0.25f);
}

}  // namespace

TEST(SceneMesh, QuickLookFramesTheModel) {
    // tetra.obj's box is [0, 1]³ (from the file's vertices).
    for (const auto& size : {std::pair<int, int>{1280, 720}, {300, 600}, {64, 64}}) {
        SCOPED_TRACE(std::to_string(size.first) + "x" + std::to_string(size.second));
        const Scene s = gpurt::quick_look_scene(k_dir + "/tetra.obj", size.first, size.second);
        EXPECT_EQ(s.camera.width, size.first);
        EXPECT_EQ(s.camera.height, size.second);
        ASSERT_GE(s.triangles.size(), 4u);
        expect_frames(s, Vec3(0.0f), Vec3(1.0f));
    }
    // A flat model: sub/quad.obj, box [−1, 0, −1] .. [1, 0, 1].
    expect_frames(gpurt::quick_look_scene(k_dir + "/sub/quad.obj"), Vec3(-1, 0, -1), Vec3(1, 0, 1));
}

TEST(SceneMesh, QuickLookFramesTheBunny) {
    const std::string file = std::string(GPURT_MESH_DIR) + "/stanford-bunny.obj";
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
    const Scene s = gpurt::quick_look_scene(file);
    // The bunny's box from its own vertex lines, read here without gpurt.
    std::FILE* f = std::fopen(file.c_str(), "r");
    ASSERT_NE(f, nullptr);
    Vec3 lo(1e30f), hi(-1e30f);
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
        float x, y, z;
        if (line[0] == 'v' && line[1] == ' ' && std::sscanf(line + 2, "%f %f %f", &x, &y, &z) == 3) {
            lo = glm::min(lo, Vec3(x, y, z));
            hi = glm::max(hi, Vec3(x, y, z));
        }
    }
    std::fclose(f);
    ASSERT_LT(lo.x, hi.x);
    expect_frames(s, lo, hi);
}
