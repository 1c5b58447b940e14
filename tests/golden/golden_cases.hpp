#pragma once
/// \file golden_cases.hpp
/// The golden image cases: which scenes of scenes/ are compared with which committed PNG,
/// at which (reduced) size. Shared by the test binary, the make_golden tool (so that
/// regenerated references always match what the test renders) and the GPU test of the
/// golden set (tests/gpu/test_gpu_render.cu).
#include "gpurt/scene.hpp"

#include <string>

namespace golden {

struct Case {
    const char* name;   ///< scenes/<name>.txt and tests/golden/ref/<name>.png
    int width, height;  ///< render size: half of the scene's own, to keep the test fast
    /// The scene the independent tracer reads instead (tests/golden/twins/<twin>.txt), where
    /// the scene uses what it cannot read: the same picture in the features it can.
    const char* twin = nullptr;
};

inline constexpr Case k_cases[] = {
    {"thesis", 400, 300},
    {"whitted", 400, 300},
    {"many", 350, 350},
    {"refraction", 400, 250},
    // Version 1.2 (SPEC §8): one scene per feature that the independent tracer renders in
    // reasonable time (the bunny scenes are left to the GPU suite).
    {"antialias", 240, 160},
    {"background", 200, 150},
    {"area_light", 200, 150},
    {"checker", 200, 150},
    {"texture", 200, 150},
    {"glass", 240, 150},
    // A glTF 2.0 model (issue 14): the independent tracer reads its twin, the same crate as an
    // OBJ with the texture and the <Material> that the glTF material maps to.
    {"gltf", 200, 150, "gltf"},
    // OBJ/MTL materials: a Cornell box of our own making lit only by its Ke lamp (triangle
    // lights, emission; docs/rendering.md, "Emission and triangle lights").
    {"cornell", 200, 200},
};

/// Version 1.3 (primitives and CSG): compared with their references through brute force and
/// the BVH, but not with the independent tracer, which reads no 1.3 blocks; their pixels are
/// checked against an independent reference by tests/unit/test_shapes.cpp's oracle instead,
/// primitive by primitive, and on the GPU by tests/gpu/test_gpu_primitives.cu.
inline constexpr Case k_cases_13[] = {
    {"dice", 320, 240},
    {"primitives", 320, 200},
    {"csg", 320, 200},
};

/// The scene's view at another image size, as the CLI's --size does it: the zoom (in
/// pixels) scales by new width / old width, so the field of view stays.
inline void set_image_size(gpurt::Scene& scene, int width, int height) {
    scene.camera.zoom *= static_cast<float>(width) / static_cast<float>(scene.camera.width);
    scene.camera.width = width;
    scene.camera.height = height;
}

inline std::string scene_path(const std::string& source_dir, const Case& c) {
    return source_dir + "/scenes/" + c.name + ".txt";
}

/// The scene the independent tracer reads for `c`.
inline std::string independent_scene_path(const std::string& source_dir, const Case& c) {
    return c.twin ? source_dir + "/tests/golden/twins/" + c.twin + ".txt" : scene_path(source_dir, c);
}
inline std::string ref_path(const std::string& source_dir, const Case& c) {
    return source_dir + "/tests/golden/ref/" + c.name + ".png";
}

}  // namespace golden
