#pragma once
/// \file camera.hpp
/// The pinhole camera of SPEC §3 (our reading of thesis §5.3 and appendix B).
#include "gpurt/math.hpp"
#include "gpurt/ray.hpp"

#include <cmath>

namespace gpurt {

/// Orthonormal camera frame; `zoom` is the eye-to-image-plane distance in pixels.
struct Camera {
    Vec3 position;
    float zoom;
    Vec3 dir;  ///< unit view direction d
    int width;
    Vec3 up;  ///< unit up u
    int height;
    Vec3 right;  ///< unit right r
    float pad;
};
static_assert(sizeof(Camera) == 64, "Camera crosses to the device as 64 bytes");

/// Primary ray through image point (x, y) in pixel units, x to the right from the left
/// edge, y down from the top edge; the centre of pixel (i, j) is (i + 0.5, j + 0.5).
/// D = normalize(zoom·d + (x − W/2)·r + (H/2 − y)·u), O = camera position, t in (0, ∞).
GPURT_HD GPURT_INLINE Ray camera_ray(const Camera& cam, float x, float y) {
    const float half_w = 0.5f * static_cast<float>(cam.width);
    const float half_h = 0.5f * static_cast<float>(cam.height);
    const Vec3 d = cam.zoom * cam.dir + (x - half_w) * cam.right + (half_h - y) * cam.up;
    return Ray{cam.position, 0.0f, glm::normalize(d), infinity_f()};
}

/// `cam` for an image of width × height pixels, its horizontal field of view kept: zoom is
/// in pixels of image width, so it scales with new width / old width (`--size`).
inline Camera camera_with_size(Camera cam, int width, int height) {
    cam.zoom *= static_cast<float>(width) / static_cast<float>(cam.width);
    cam.width = width;
    cam.height = height;
    return cam;
}

/// Why look_at_camera refused its input (SPEC §8.0); `ok` when it did not.
enum class LookAtError { ok, same_point, bad_fov, up_parallel };

/// The look-at camera of SPEC §8.0 for a width × height image: d = normalize(look_at −
/// position), r = normalize(d × up), u = r × d, zoom = (H/2)/tan(fov/2), fov the vertical field
/// of view in degrees (0 < fov < 180). Refuses look_at = position, a fov out of range and an up
/// within |cos(d, up)| > 0.9999 of the view direction (or zero), leaving `out` alone.
inline LookAtError look_at_camera(const Vec3& position, const Vec3& look_at, const Vec3& up, float fov_degrees,
                                  int width, int height, Camera& out) {
    if (!(fov_degrees > 0.0f && fov_degrees < 180.0f)) return LookAtError::bad_fov;
    const Vec3 to = look_at - position;
    const float dist = glm::length(to);
    if (!(dist > 0.0f)) return LookAtError::same_point;
    const Vec3 d = to / dist;
    const float up_len = glm::length(up);
    if (!(up_len > 0.0f) || !(std::fabs(glm::dot(d, up / up_len)) <= 0.9999f)) return LookAtError::up_parallel;
    const Vec3 r = glm::normalize(glm::cross(d, up));
    const Vec3 u = glm::cross(r, d);
    const double half = static_cast<double>(fov_degrees) * (3.14159265358979323846 / 360.0);
    Camera cam{};
    cam.position = position;
    cam.dir = d;
    cam.up = u;
    cam.right = r;
    cam.width = width;
    cam.height = height;
    cam.zoom = static_cast<float>(0.5 * static_cast<double>(height) / std::tan(half));
    out = cam;
    return LookAtError::ok;
}

/// Vertical field of view of `cam` in degrees: 2·atan((H/2)/zoom).
inline float vertical_fov_degrees(const Camera& cam) {
    return static_cast<float>(2.0 * std::atan(0.5 * cam.height / static_cast<double>(cam.zoom)) *
                              (180.0 / 3.14159265358979323846));
}

/// What `--eye`, `--look-at` and `--fov` change of a scene's camera (docs/cli.md).
struct CameraOverride {
    bool has_eye = false, has_look_at = false, has_fov = false;
    Vec3 eye{0.0f}, look_at{0.0f};
    float fov_degrees = 0.0f;
};

/// `cam` with `o` applied, as a look-at camera (SPEC §8.0): the eye moves to o.eye; the view
/// turns toward o.look_at (without it the view direction stays); o.fov sets the vertical field
/// of view (without it the camera's own stays). The camera's up vector keeps the roll; where it
/// is parallel to the new view direction, +y (or +z) stands in. Nothing given: `cam` itself.
inline LookAtError apply_camera_override(const Camera& cam, const CameraOverride& o, Camera& out) {
    if (!o.has_eye && !o.has_look_at && !o.has_fov) {
        out = cam;
        return LookAtError::ok;
    }
    const Vec3 eye = o.has_eye ? o.eye : cam.position;
    const Vec3 target = o.has_look_at ? o.look_at : eye + cam.dir;
    const float fov = o.has_fov ? o.fov_degrees : vertical_fov_degrees(cam);
    const Vec3 to = target - eye;
    const float dist = glm::length(to);
    if (!(dist > 0.0f)) return LookAtError::same_point;
    Vec3 up = cam.up;
    const Vec3 d = to / dist;
    if (!(std::fabs(glm::dot(d, glm::normalize(up))) <= 0.9999f)) up = Vec3(0.0f, 1.0f, 0.0f);
    if (!(std::fabs(glm::dot(d, up)) <= 0.9999f)) up = Vec3(0.0f, 0.0f, 1.0f);
    return look_at_camera(eye, target, up, fov, cam.width, cam.height, out);
}

/// Primary ray through the centre of pixel column i, row j (row 0 at the top).
GPURT_HD GPURT_INLINE Ray camera_ray_pixel(const Camera& cam, int i, int j) {
    return camera_ray(cam, static_cast<float>(i) + 0.5f, static_cast<float>(j) + 0.5f);
}

}  // namespace gpurt
