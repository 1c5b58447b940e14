// Unit tests of glTF 2.0 models (include/gpurt/io/gltf.hpp): the hand-written files of
// tests/unit/data/gltf (make_cases.py writes their JSON key by key), files written by
// tinygltf's own writer here, the quick look (io/quick_look.hpp) and <Mesh> file: x.gltf in
// scene files 1.2 (io/scene_file.hpp). Expected numbers are worked out in the comments.
#include "gpurt/io/gltf.hpp"
#include "gpurt/io/quick_look.hpp"
#include "gpurt/io/scene_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

using namespace gpurt;

namespace {

const std::string k_dir = std::string(GPURT_SOURCE_DIR) + "/tests/unit/data/gltf";

void expect_vec(const Vec3& got, double x, double y, double z, double tol = 1e-5) {
    EXPECT_NEAR(got.x, x, tol);
    EXPECT_NEAR(got.y, y, tol);
    EXPECT_NEAR(got.z, z, tol);
}

Vec3 face_normal(const Triangle& t) { return glm::normalize(glm::cross(t.b - t.a, t.c - t.a)); }

std::string error_of(const std::string& file) {
    try {
        load_gltf(k_dir + "/" + file);
    } catch (const InputError& e) { return e.what(); }
    return "(no error)";
}

struct TempDir {
    std::string path;
    TempDir() {
        char tmpl[] = "/tmp/gpurt-gltf-XXXXXX";
        path = ::mkdtemp(tmpl);
    }
    ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

}  // namespace

// modes.gltf: one non-indexed triangle (z = 0), a strip of 4 indices (2 triangles, z = 1, the
// second turned so that it faces the same way) and a fan of 5 (3 triangles, z = 2): 6 in all,
// every one facing +z; a points and a lines primitive skipped with one warning.
TEST(Gltf, TriangleListsStripsAndFansPointsAndLinesSkipped) {
    const GltfModel m = load_gltf(k_dir + "/modes.gltf");
    ASSERT_EQ(m.triangles.size(), 6u);
    const float z[6] = {0, 1, 1, 2, 2, 2};
    for (std::size_t i = 0; i < 6; ++i) {
        expect_vec(face_normal(m.triangles[i]), 0, 0, 1);
        EXPECT_EQ(m.triangles[i].a.z, z[i]) << i;
        EXPECT_EQ(m.triangles[i].material, k_gltf_no_material);
    }
    // Strip: (0, 1, 2), then (2, 1, 3) turned: B = (1, 0), A = (0, 1), C = (1, 1).
    expect_vec(m.triangles[2].a, 0, 1, 1);
    expect_vec(m.triangles[2].b, 1, 0, 1);
    expect_vec(m.triangles[2].c, 1, 1, 1);
    // Fan: (0, 3, 4) last: (0, 0), (0, 1), (-1, 1).
    expect_vec(m.triangles[5].c, -1, 1, 2);
    ASSERT_EQ(m.warnings.size(), 1u);
    EXPECT_EQ(m.warnings[0],
              k_dir + "/modes.gltf: warning: 2 point and line primitives skipped (gpurt renders triangles)");
    // No NORMAL: smooth normals computed from the faces, here the faces' own.
    ASSERT_NE(m.triangles[0].shading, 0u);
    const TriangleShading& s = m.shading[m.triangles[0].shading - 1];
    EXPECT_TRUE(s.flags & k_shade_normals);
    expect_vec(s.na, 0, 0, 1);
}

TEST(Gltf, FlatWithoutSmooth) {
    GltfLoadOptions opt;
    opt.smooth = false;
    const GltfModel m = load_gltf(k_dir + "/modes.gltf", opt);
    for (const Triangle& t : m.triangles) EXPECT_EQ(t.shading, 0u);
    EXPECT_TRUE(m.shading.empty());
}

// nodes.gltf's default scene (1) has node 0: T (10, 0, 0), R 90° about +z, S 2; its child a
// matrix translating (0, 0, 5), with the triangle (0,0,0), (1,0,0), (0,1,0):
// (1, 0, 0) -> (1, 0, 5) -> ×2 (2, 0, 10) -> Rz (0, 2, 10) -> +T (10, 2, 10);
// (0, 0, 0) -> (10, 0, 10); (0, 1, 0) -> (0, 2, 10) -> (-2, 0, 10) -> (8, 0, 10).
// Scene 0's node (at x = -100) is not drawn.
TEST(Gltf, NodeTreeOfTheDefaultSceneWithMatrixAndTrs) {
    const GltfModel m = load_gltf(k_dir + "/nodes.gltf");
    ASSERT_EQ(m.triangles.size(), 1u);
    expect_vec(m.triangles[0].a, 10, 0, 10);
    expect_vec(m.triangles[0].b, 10, 2, 10);
    expect_vec(m.triangles[0].c, 8, 0, 10);
    // The mesh transform of a scene file comes on top: scale 0.5, then up by (0, 0, 1).
    GltfLoadOptions opt;
    opt.transform.scale = Vec3(0.5f);
    opt.transform.position = Vec3(0.0f, 0.0f, 1.0f);
    const GltfModel placed = load_gltf(k_dir + "/nodes.gltf", opt);
    expect_vec(placed.triangles[0].b, 5, 1, 6);
}

// lights_camera.gltf. The model is one triangle with bounding box centre (0.5, 0.5, 0).
// Point light at (0, 4, 0): color (1, 0.5, 0.25) × 8 / d², d² = 0.25 + 12.25 = 12.5 ->
// (0.64, 0.32, 0.16). Spot at (0, 0, 6) along -z: 2 / d², d² = 0.25 + 0.25 + 36 = 36.5 ->
// 0.0547945; cos 0.5 = 0.8775826, cos 0.25 = 0.9689124. Directional: the node's 90° about +x
// turns -z into +y; color 0.5 × 3 = 1.5, no falloff. Camera at (0, 0, 3) looking down -z.
TEST(Gltf, PunctualLightsAndThePerspectiveCamera) {
    const GltfModel m = load_gltf(k_dir + "/lights_camera.gltf");
    ASSERT_EQ(m.point_lights.size(), 1u);
    expect_vec(m.point_lights[0].position, 0, 4, 0);
    expect_vec(m.point_lights[0].color, 0.64, 0.32, 0.16);
    ASSERT_EQ(m.spot_lights.size(), 1u);
    expect_vec(m.spot_lights[0].position, 0, 0, 6);
    expect_vec(m.spot_lights[0].direction, 0, 0, -1);
    expect_vec(m.spot_lights[0].color, 0.0547945, 0.0547945, 0.0547945);
    EXPECT_NEAR(m.spot_lights[0].cos_outer, 0.8775826, 1e-6);
    EXPECT_NEAR(m.spot_lights[0].cos_inner, 0.9689124, 1e-6);
    ASSERT_EQ(m.directional_lights.size(), 1u);
    expect_vec(m.directional_lights[0].direction, 0, 1, 0);
    expect_vec(m.directional_lights[0].color, 1.5, 1.5, 1.5);
    ASSERT_TRUE(m.camera.set);
    expect_vec(m.camera.position, 0, 0, 3);
    expect_vec(m.camera.dir, 0, 0, -1);
    expect_vec(m.camera.up, 0, 1, 0);
    EXPECT_FLOAT_EQ(m.camera.yfov, 0.8f);
    EXPECT_FLOAT_EQ(m.camera.aspect, 1.5f);
}

// The mapping of docs/scene-format.md ("glTF 2.0 models"): shininess 2/α² − 2 with α =
// roughness² (1..10000), specular 1 − roughness, reflection metallic · (1 − roughness).
TEST(Gltf, MaterialsMapOntoWhittedMaterials) {
    const GltfModel m = load_gltf(k_dir + "/materials.gltf");
    ASSERT_EQ(m.materials.size(), 5u);
    ASSERT_EQ(m.triangles.size(), 6u);
    for (std::uint32_t i = 0; i < 5; ++i) EXPECT_EQ(m.triangles[i].material, i);
    EXPECT_EQ(m.triangles[5].material, k_gltf_no_material);
    // 0: metallic 1, roughness 0: α² below 1e-4 is held there: 2/1e-4 − 2 = 19998 -> 10000.
    const Material& metal = m.materials[0];
    EXPECT_FLOAT_EQ(metal.shininess, 10000.0f);
    EXPECT_FLOAT_EQ(metal.specular, 1.0f);
    EXPECT_FLOAT_EQ(metal.reflection, 1.0f);
    EXPECT_FLOAT_EQ(metal.transparency, 0.0f);
    expect_vec(m.triangles[0].color, 0.9, 0.8, 0.7);
    // 1: roughness 0.5: α² = 0.0625, 2/0.0625 − 2 = 30; specular 0.5; reflection 0.25 · 0.5.
    const Material& plastic = m.materials[1];
    EXPECT_FLOAT_EQ(plastic.shininess, 30.0f);
    EXPECT_FLOAT_EQ(plastic.specular, 0.5f);
    EXPECT_FLOAT_EQ(plastic.reflection, 0.125f);
    expect_vec(m.triangles[1].color, 0.2, 0.4, 0.6);
    // 2: transmission 0.9, ior 1.33, Fresnel; volume: σ = −ln(c)/d, d = 2:
    // −ln 0.5 / 2 = 0.3465736, −ln 1 / 2 = 0, −ln 0.25 / 2 = 0.6931472.
    const Material& glass = m.materials[2];
    EXPECT_FLOAT_EQ(glass.transparency, 0.9f);
    EXPECT_FLOAT_EQ(glass.refraction, 1.33f);
    EXPECT_EQ(glass.flags & k_material_fresnel, k_material_fresnel);
    expect_vec(glass.absorption, 0.3465736, 0.0, 0.6931472);
    EXPECT_FLOAT_EQ(glass.reflection, 0.0f);
    // 3: alphaMode BLEND with alpha 0.4: transparency 0.6, no bending (refraction 1).
    EXPECT_FLOAT_EQ(m.materials[3].transparency, 0.6f);
    EXPECT_FLOAT_EQ(m.materials[3].refraction, 1.0f);
    // 4: the defaults (metallic 1, roughness 1): a matte surface, shininess 2/1 − 2 -> 1.
    EXPECT_FLOAT_EQ(m.materials[4].shininess, 1.0f);
    EXPECT_FLOAT_EQ(m.materials[4].specular, 0.0f);
    EXPECT_FLOAT_EQ(m.materials[4].reflection, 0.0f);
    expect_vec(m.triangles[4].color, 1, 1, 1);
}

// textured.gltf: a 2 × 1 PNG (red, white) times the base color factor (1, 0.5, 1), baked into
// the texture: (1, 0, 0) and (1, 0.5, 1); texture coordinates with v flipped (glTF's v = 0 is
// the image's top, gpurt's the bottom).
TEST(Gltf, BaseColorTextureTimesItsFactor) {
    const GltfModel m = load_gltf(k_dir + "/textured.gltf");
    ASSERT_EQ(m.textures.size(), 1u);
    EXPECT_EQ(m.textures[0].width, 2u);
    EXPECT_EQ(m.textures[0].height, 1u);
    ASSERT_EQ(m.texels.size(), 2u);
    expect_vec(m.texels[0], 1, 0, 0);
    expect_vec(m.texels[1], 1, 0.5, 1);
    ASSERT_EQ(m.triangles.size(), 2u);
    const TriangleShading& s = m.shading.at(m.triangles[0].shading - 1);
    EXPECT_TRUE(s.flags & k_shade_uv);
    EXPECT_EQ(s.texture, 0u);
    // Vertices 0, 1, 2 had glTF (0, 1), (1, 1), (1, 0).
    EXPECT_FLOAT_EQ(s.va, 0.0f);
    EXPECT_FLOAT_EQ(s.ub, 1.0f);
    EXPECT_FLOAT_EQ(s.vc, 1.0f);
    EXPECT_EQ(sample_texture(m.textures[0], m.texels.data(), 0.25f, 0.5f).y, 0.0f);
    EXPECT_EQ(sample_texture(m.textures[0], m.texels.data(), 0.75f, 0.5f).y, 0.5f);
}

TEST(Gltf, UnsupportedFeaturesNamedInOneWarning) {
    const GltfModel m = load_gltf(k_dir + "/unsupported.gltf");
    EXPECT_EQ(m.triangles.size(), 2u);  // the sparse primitive is left out, the others drawn
    ASSERT_EQ(m.warnings.size(), 1u);
    EXPECT_EQ(m.warnings[0], k_dir +
                                 "/unsupported.gltf: warning: not supported, left out: Draco mesh compression, "
                                 "meshopt compression, skins, morph targets, sparse accessors, KTX2 images");
}

TEST(Gltf, MalformedFilesAreInputErrorsNamingTheFile) {
    EXPECT_EQ(error_of("bad_index.gltf"),
              k_dir + "/bad_index.gltf: mesh 0 primitive 0 index 2 is 3, out of range (the primitive has 3 vertices)");
    EXPECT_EQ(error_of("bad_missing_bin.gltf"),
              k_dir + "/bad_missing_bin.gltf: cannot read glTF: File not found : missing.bin");
    EXPECT_EQ(error_of("bad_accessor.gltf"),
              k_dir +
                  "/bad_accessor.gltf: accessor 0 reaches past the end of its bufferView 0 (4 elements of 12 "
                  "bytes, stride 12, from byte 0 of 36)");
    EXPECT_EQ(error_of("bad_nan.gltf"),
              k_dir + "/bad_nan.gltf: mesh 0 primitive 0 has a POSITION that is not finite (NaN or infinity)");
    EXPECT_EQ(error_of("bad_inf.gltf"),
              k_dir + "/bad_inf.gltf: mesh 0 primitive 0 has a POSITION that is not finite (NaN or infinity)");
    EXPECT_EQ(error_of("bad_cycle.gltf"),
              k_dir +
                  "/bad_cycle.gltf: node 0 is reached twice: the node hierarchy has a cycle or a node with two "
                  "parents");
    EXPECT_EQ(error_of("bad_mesh_index.gltf"),
              k_dir + "/bad_mesh_index.gltf: node 0 names mesh 3, out of range (the file has 1 meshes)");
    EXPECT_EQ(error_of("bad_image_view.gltf"),
              k_dir + "/bad_image_view.gltf: image 0: bufferView 1 reaches past the end of buffer 0 (36 bytes)");
    EXPECT_EQ(error_of("bad_json.gltf").rfind(k_dir + "/bad_json.gltf: cannot read glTF: ", 0), 0u)
        << error_of("bad_json.gltf");
    EXPECT_THROW(load_gltf(k_dir + "/no_such_model.glb"), IoError);
}

namespace {

/// A unit quad in the x-y plane as two non-indexed triangles with NORMAL (0, 0, 1), under a
/// node translated by (0, 0, -2) and scaled by 3, built in memory for tinygltf's writer.
tinygltf::Model quad_model() {
    const float pos[18] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0};
    float nrm[18];
    for (int i = 0; i < 6; ++i) nrm[3 * i] = 0, nrm[3 * i + 1] = 0, nrm[3 * i + 2] = 1;
    tinygltf::Model m;
    m.asset.version = "2.0";
    tinygltf::Buffer buf;
    buf.data.resize(sizeof pos + sizeof nrm);
    std::memcpy(buf.data.data(), pos, sizeof pos);
    std::memcpy(buf.data.data() + sizeof pos, nrm, sizeof nrm);
    m.buffers.push_back(buf);
    for (int k = 0; k < 2; ++k) {
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = k * sizeof pos;
        v.byteLength = sizeof pos;
        m.bufferViews.push_back(v);
        tinygltf::Accessor a;
        a.bufferView = k;
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.type = TINYGLTF_TYPE_VEC3;
        a.count = 6;
        a.minValues = {0, 0, k ? 1.0 : 0.0};
        a.maxValues = {k ? 0.0 : 1.0, k ? 0.0 : 1.0, k ? 1.0 : 0.0};
        m.accessors.push_back(a);
    }
    tinygltf::Primitive p;
    p.attributes["POSITION"] = 0;
    p.attributes["NORMAL"] = 1;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.primitives.push_back(p);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.translation = {0, 0, -2};
    node.scale = {3, 3, 3};
    m.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes = {0};
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    return m;
}

}  // namespace

// The same quad through tinygltf's writer as .glb, as .gltf with its buffer in a .bin beside
// it, and as .gltf with the buffer as a data URI: the same six corners, (3, 3, -2) among them.
TEST(Gltf, FilesWrittenByTinygltfReadBackAsGlbGltfAndDataUri) {
    TempDir dir;
    tinygltf::Model model = quad_model();
    tinygltf::TinyGLTF writer;
    ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, dir.path + "/quad.glb", false, true, false, true));
    ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, dir.path + "/quad.gltf", false, false, true, false));
    ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, dir.path + "/inline.gltf", false, true, true, false));
    std::vector<std::string> opened;
    GltfLoadOptions opt;
    opt.opened_files = &opened;
    for (const char* name : {"quad.glb", "quad.gltf", "inline.gltf"}) {
        SCOPED_TRACE(name);
        opened.clear();
        const GltfModel m = load_gltf(dir.path + "/" + name, opt);
        ASSERT_EQ(m.triangles.size(), 2u);
        expect_vec(m.triangles[0].b, 3, 0, -2);
        expect_vec(m.triangles[0].c, 3, 3, -2);
        expect_vec(m.triangles[1].c, 0, 3, -2);
        const TriangleShading& s = m.shading.at(m.triangles[0].shading - 1);
        expect_vec(s.nb, 0, 0, 1);  // the file's normals, through the node's inverse transpose
        EXPECT_TRUE(m.warnings.empty());
        // The .gltf that names a .bin opened two files, the others one.
        EXPECT_EQ(opened.size(), std::string(name) == "quad.gltf" ? 2u : 1u);
    }
}

// emissiveFactor × KHR_materials_emissive_strength is the material's emission, and each
// triangle of an emissive material is a triangle light (the light of an MTL Ke face); the
// quick look then adds no lights of its own. An emissive texture is named in the warning.
TEST(Gltf, EmissiveMaterialsMakeTriangleLights) {
    TempDir dir;
    tinygltf::Model model = quad_model();
    tinygltf::Material mat;
    mat.emissiveFactor = {2.0, 1.0, 0.5};
    mat.extensions["KHR_materials_emissive_strength"] =
        tinygltf::Value(tinygltf::Value::Object{{"emissiveStrength", tinygltf::Value(3.0)}});
    model.extensionsUsed.push_back("KHR_materials_emissive_strength");
    model.materials.push_back(mat);
    model.meshes[0].primitives[0].material = 0;
    tinygltf::TinyGLTF writer;
    ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, dir.path + "/lamp.glb", false, true, false, true));
    const GltfModel m = load_gltf(dir.path + "/lamp.glb");
    ASSERT_EQ(m.materials.size(), 1u);
    expect_vec(m.materials[0].emission, 6.0, 3.0, 1.5);
    ASSERT_EQ(m.triangles.size(), 2u);
    ASSERT_EQ(m.triangle_lights.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
        const AreaLight& l = m.triangle_lights[i];
        const Triangle& t = m.triangles[i];
        EXPECT_EQ(l.shape, k_area_triangle);
        EXPECT_EQ(l.n1, k_triangle_light_side);
        EXPECT_EQ(l.n2, k_triangle_light_side);
        EXPECT_EQ(l.jitter, 0u);
        expect_vec(l.corner, t.a.x, t.a.y, t.a.z);
        expect_vec(l.corner + l.edge1, t.b.x, t.b.y, t.b.z);
        expect_vec(l.corner + l.edge2, t.c.x, t.c.y, t.c.z);
        expect_vec(l.color, 6.0, 3.0, 1.5);
    }
    EXPECT_EQ(m.light_count(), 2u);
    EXPECT_TRUE(m.warnings.empty());

    // The quick look: the model's two triangle lights, none of its own point lights.
    const Scene q = quick_look_scene(dir.path + "/lamp.glb", 64, 48);
    EXPECT_EQ(q.lights.size(), 0u);
    EXPECT_EQ(q.area_lights.size(), 2u);
    EXPECT_FLOAT_EQ(q.materials.at(q.triangles[0].material).emission.x, 6.0f);

    // An emissive texture is not read: named once, the factor still used.
    ASSERT_EQ(std::system(("cp '" + std::string(GPURT_SOURCE_DIR) + "/scenes/meshes/crate.png' '" + dir.path +
                           "/glow.png'")
                              .c_str()),
              0);
    tinygltf::Image image;
    image.uri = "glow.png";
    model.images.push_back(image);
    tinygltf::Texture texture;
    texture.source = 0;
    model.textures.push_back(texture);
    model.materials[0].emissiveTexture.index = 0;
    ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, dir.path + "/lamp2.gltf", false, true, true, false));
    const GltfModel m2 = load_gltf(dir.path + "/lamp2.gltf");
    ASSERT_EQ(m2.warnings.size(), 1u);
    EXPECT_EQ(m2.warnings[0], dir.path + "/lamp2.gltf: warning: not supported, left out: emissive textures");
    EXPECT_EQ(m2.triangle_lights.size(), 2u);
}

TEST(Gltf, QuickLookTakesTheFilesCameraAndLights) {
    std::vector<std::string> warnings;
    const Scene s = quick_look_scene(k_dir + "/lights_camera.gltf", 64, 48, {}, &warnings);
    EXPECT_TRUE(warnings.empty());
    expect_vec(s.camera.position, 0, 0, 3);
    expect_vec(s.camera.dir, 0, 0, -1);
    expect_vec(s.camera.up, 0, 1, 0);
    expect_vec(s.camera.right, 1, 0, 0);
    EXPECT_NEAR(s.camera.zoom, 24.0 / std::tan(0.4), 1e-3);  // (height/2) / tan(yfov/2)
    EXPECT_EQ(s.lights.size(), 1u);                          // the file's, not the quick look's two
    EXPECT_EQ(s.spot_lights.size(), 1u);
    EXPECT_EQ(s.directional_lights.size(), 1u);
    EXPECT_EQ(s.triangles.size(), 1u + 2u);  // the model and the floor

    // Without camera and lights: the quick look's framing and its two lights; the materials
    // of the file after the quick look's two.
    warnings.clear();
    const Scene q = quick_look_scene(k_dir + "/materials.gltf", 64, 48, {}, &warnings);
    EXPECT_EQ(q.lights.size(), 2u);
    ASSERT_EQ(q.materials.size(), 2u + 5u);
    EXPECT_EQ(q.triangles[0].material, 2u);
    EXPECT_EQ(q.triangles[5].material, 0u);  // no glTF material: the quick look's plastic
    EXPECT_FLOAT_EQ(q.materials[2].reflection, 1.0f);
    const Scene w = quick_look_scene(k_dir + "/modes.gltf", 64, 48, {}, &warnings);
    EXPECT_EQ(w.triangles.size(), 6u + 2u);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_NE(warnings[0].find("2 point and line primitives skipped"), std::string::npos);
}

namespace {

const std::string k_head =
    "scene file version 1.2\n<Camera>\nposition: 0, 0, 5\nlook at: 0, 0, 0\nup: 0, 1, 0\nfov: 40\n<end>\n"
    "<Screen>\nwidth: 8\nheight: 6\ndepth: 1\n<end>\n<Light>\nposition: 0, 5, 5\ncolor: 1, 1, 1\n<end>\n"
    "<Material>\nshininess: 1\nspecular: 0\nreflection: 0\nrefraction: 1\ntransparency: 0\n<end>\n";

std::string scene_error(const std::string& text) {
    try {
        parse_scene_text(text, k_dir + "/s.txt");
    } catch (const InputError& e) { return e.what(); }
    return "(no error)";
}

}  // namespace

// <Mesh> file: x.gltf: the glTF's materials join after all of the file's own (here after
// material 2, defined after the mesh), its lights join the scene's, a primitive without a
// material takes the mesh's material and color, and the mesh transform comes on top of the
// nodes' (nodes.gltf's b = (10, 2, 10) moved up by 1 in z).
TEST(Gltf, SceneFileMeshOfAGltfFile) {
    const Scene s = parse_scene_text(k_head +
                                         "<Mesh>\nfile: materials.gltf\nmaterial: 1\ncolor: 0.1, 0.2, 0.3\n<end>\n"
                                         "<Mesh>\nfile: nodes.gltf\nmaterial: 2\nposition: 0, 0, 1\n<end>\n"
                                         "<Mesh>\nfile: lights_camera.gltf\nmaterial: 1\nsmooth: off\n<end>\n"
                                         "<Material>\nshininess: 5\nspecular: 0\nreflection: 0\nrefraction: 1\n"
                                         "transparency: 0\n<end>\n",
                                     k_dir + "/s.txt");
    ASSERT_EQ(s.materials.size(), 2u + 5u);
    EXPECT_FLOAT_EQ(s.materials[1].shininess, 5.0f);
    EXPECT_FLOAT_EQ(s.materials[2].reflection, 1.0f);  // materials.gltf's metal
    ASSERT_EQ(s.triangles.size(), 6u + 1u + 1u);
    for (std::uint32_t i = 0; i < 5; ++i) EXPECT_EQ(s.triangles[i].material, 2u + i);
    EXPECT_EQ(s.triangles[5].material, 0u);
    expect_vec(s.triangles[0].color, 0.1, 0.2, 0.3);  // `color` overrides, as for OBJ meshes
    EXPECT_EQ(s.triangles[6].material, 1u);
    expect_vec(s.triangles[6].b, 10, 2, 11);
    EXPECT_EQ(s.triangles[7].shading, 0u);  // smooth: off
    EXPECT_NE(s.triangles[6].shading, 0u);  // smooth by default
    EXPECT_EQ(s.lights.size(), 2u);
    EXPECT_EQ(s.spot_lights.size(), 1u);
    EXPECT_EQ(s.directional_lights.size(), 1u);
}

// A glTF mesh and an `mtl: on` OBJ mesh in one file: both kinds of model material join after
// the file's own, in the order of the meshes (glTF's five, then the MTL's two), and each
// triangle keeps its own: the two kinds share one list, so neither is numbered as the other.
TEST(Gltf, SceneFileGltfAndMtlMaterialsTogether) {
    TempDir dir;
    {
        std::FILE* f = std::fopen((dir.path + "/m.mtl").c_str(), "w");
        ASSERT_NE(f, nullptr);
        std::fputs("newmtl a\nKd 1 0 0\nNs 7\nnewmtl b\nKd 0 1 0\nNs 9\n", f);
        std::fclose(f);
        f = std::fopen((dir.path + "/m.obj").c_str(), "w");
        ASSERT_NE(f, nullptr);
        std::fputs("mtllib m.mtl\nv 0 0 5\nv 1 0 5\nv 0 1 5\nusemtl b\nf 1 2 3\nusemtl a\nf 1 3 2\n", f);
        std::fclose(f);
    }
    const Scene s = parse_scene_text(k_head + "<Mesh>\nfile: materials.gltf\nmaterial: 1\n<end>\n<Mesh>\nfile: " +
                                         dir.path + "/m.obj\nmaterial: 1\nmtl: on\n<end>\n"
                                         "<Mesh>\nfile: materials.gltf\nmaterial: 1\n<end>\n"
                                         "<Material>\nshininess: 5\nspecular: 0\nreflection: 0\nrefraction: 1\n"
                                         "transparency: 0\n<end>\n",
                                     k_dir + "/s.txt");
    // 2 of the file, 5 of the first glTF mesh, 2 of the MTL, 5 of the second glTF mesh.
    ASSERT_EQ(s.materials.size(), 2u + 5u + 2u + 5u);
    EXPECT_FLOAT_EQ(s.materials[1].shininess, 5.0f);
    EXPECT_FLOAT_EQ(s.materials[2].reflection, 1.0f);  // materials.gltf's metal, first copy
    EXPECT_FLOAT_EQ(s.materials[9].reflection, 1.0f);  // and second
    ASSERT_EQ(s.triangles.size(), 6u + 2u + 6u);
    for (std::uint32_t i = 0; i < 5; ++i) EXPECT_EQ(s.triangles[i].material, 2u + i);
    const Triangle& tb = s.triangles[6];  // usemtl b
    const Triangle& ta = s.triangles[7];  // usemtl a
    ASSERT_LT(tb.material, s.materials.size());
    ASSERT_LT(ta.material, s.materials.size());
    EXPECT_FLOAT_EQ(s.materials[ta.material].shininess, 7.0f);
    EXPECT_FLOAT_EQ(s.materials[tb.material].shininess, 9.0f);
    EXPECT_GE(ta.material, 7u);
    EXPECT_LE(ta.material, 8u);
    expect_vec(ta.color, 1, 0, 0);
    expect_vec(tb.color, 0, 1, 0);
    for (std::uint32_t i = 0; i < 5; ++i) EXPECT_EQ(s.triangles[8 + i].material, 9u + i);
}

TEST(Gltf, SceneFileErrorsNameTheSceneLineAndTheModel) {
    EXPECT_EQ(
        scene_error(k_head + "<Mesh>\nfile: bad_cycle.gltf\nmaterial: 1\n<end>\n"),
        k_dir + "/s.txt:25: cannot load mesh 'bad_cycle.gltf': " + k_dir +
            "/bad_cycle.gltf: node 0 is reached twice: the node hierarchy has a cycle or a node with two parents");
    EXPECT_EQ(scene_error(k_head + "<Mesh>\nfile: modes.gltf\nmaterial: 1\ntexture: x.png\n<end>\n"),
              k_dir + "/s.txt:27: mesh texture is for OBJ meshes: a glTF model brings its own textures");
    EXPECT_EQ(scene_error(k_head + "<Mesh>\nfile: modes.gltf\nmaterial: 1\nmtl: on\n<end>\n"),
              k_dir + "/s.txt:27: mesh mtl is for OBJ meshes: a glTF model brings its own materials");
    std::string v11 = k_head;
    v11.replace(v11.find("1.2\n"), 4, "1.1\nNumber of lights: 1\nNumber of objects: 1\nNumber of materials: 1\n");
    v11.erase(v11.find("look at"), std::string("look at: 0, 0, 0\nup: 0, 1, 0\nfov: 40\n").size());
    v11.insert(v11.find("<end>"), "direction: 0, 0, -1\nup direction: 0, 1, 0\nright direction: 1, 0, 0\nzoom: 5\n");
    EXPECT_EQ(scene_error(v11 + "<Mesh>\nfile: modes.gltf\nmaterial: 1\n<end>\n"),
              k_dir + "/s.txt:29: a glTF mesh needs 'scene file version 1.2'");
}
