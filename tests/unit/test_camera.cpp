// Unit tests of the camera of SPEC §3 (include/gpurt/camera.hpp). Expected directions are
// computed here in double from the formula of the spec, on a rotated camera frame.
#include "gpurt/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gpurt;

namespace {

struct Frame {
    double d[3], u[3], r[3];
};

/// A camera turned away from the axes: d, u, r from two rotations, right = d × u.
Frame rotated_frame() {
    const double a = 0.7, b = -0.4;  // yaw and pitch in radians
    Frame f;
    const double d[3] = {std::cos(b) * std::sin(a), std::sin(b), std::cos(b) * std::cos(a)};
    const double u[3] = {-std::sin(b) * std::sin(a), std::cos(b), -std::sin(b) * std::cos(a)};
    // r = d × u
    const double r[3] = {d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]};
    for (int k = 0; k < 3; ++k) {
        f.d[k] = d[k];
        f.u[k] = u[k];
        f.r[k] = r[k];
    }
    return f;
}

Camera make_camera(const Frame& f, int w, int h, float zoom) {
    Camera c{};
    c.position = Vec3(1.0f, -2.0f, 3.5f);
    c.dir = Vec3(float(f.d[0]), float(f.d[1]), float(f.d[2]));
    c.up = Vec3(float(f.u[0]), float(f.u[1]), float(f.u[2]));
    c.right = Vec3(float(f.r[0]), float(f.r[1]), float(f.r[2]));
    c.zoom = zoom;
    c.width = w;
    c.height = h;
    return c;
}

/// SPEC §3 in double.
void expected_dir(const Frame& f, int w, int h, double zoom, double x, double y, double out[3]) {
    double len2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        out[k] = zoom * f.d[k] + (x - w / 2.0) * f.r[k] + (h / 2.0 - y) * f.u[k];
        len2 += out[k] * out[k];
    }
    for (int k = 0; k < 3; ++k) out[k] /= std::sqrt(len2);
}

void expect_dir(const Ray& ray, const double e[3]) {
    EXPECT_NEAR(ray.dir.x, e[0], 2e-6);
    EXPECT_NEAR(ray.dir.y, e[1], 2e-6);
    EXPECT_NEAR(ray.dir.z, e[2], 2e-6);
    EXPECT_NEAR(glm::length(ray.dir), 1.0, 1e-6);
}

}  // namespace

TEST(Camera, FrameIsOrthonormalRightHanded) {
    const Frame f = rotated_frame();
    double dd = 0, uu = 0, du = 0;
    for (int k = 0; k < 3; ++k) {
        dd += f.d[k] * f.d[k];
        uu += f.u[k] * f.u[k];
        du += f.d[k] * f.u[k];
    }
    ASSERT_NEAR(dd, 1.0, 1e-12);
    ASSERT_NEAR(uu, 1.0, 1e-12);
    ASSERT_NEAR(du, 0.0, 1e-12);
}

TEST(Camera, CentrePixelOfOddImageLooksAlongD) {
    const Frame f = rotated_frame();
    const Camera cam = make_camera(f, 101, 81, 120.0f);
    const Ray r = camera_ray_pixel(cam, 50, 40);  // centre (50.5, 40.5) = (W/2, H/2)
    EXPECT_NEAR(r.dir.x, cam.dir.x, 1e-6f);
    EXPECT_NEAR(r.dir.y, cam.dir.y, 1e-6f);
    EXPECT_NEAR(r.dir.z, cam.dir.z, 1e-6f);
    EXPECT_EQ(r.origin, cam.position);
    EXPECT_EQ(r.t_min, 0.0f);
    EXPECT_TRUE(std::isinf(r.t_max));
}

TEST(Camera, CornerPixelsMatchTheFormula) {
    const Frame f = rotated_frame();
    const int w = 64, h = 48;
    const float zoom = 55.0f;
    const Camera cam = make_camera(f, w, h, zoom);
    const int px[][2] = {{0, 0}, {w - 1, 0}, {0, h - 1}, {w - 1, h - 1}, {w / 2, h / 2}, {17, 5}};
    for (const auto& p : px) {
        double e[3];
        expected_dir(f, w, h, zoom, p[0] + 0.5, p[1] + 0.5, e);
        SCOPED_TRACE(testing::Message() << "pixel " << p[0] << "," << p[1]);
        expect_dir(camera_ray_pixel(cam, p[0], p[1]), e);
    }
}

TEST(Camera, PixelZeroZeroIsTopLeft) {
    const Frame f = rotated_frame();
    const Camera cam = make_camera(f, 64, 48, 55.0f);
    const Ray tl = camera_ray_pixel(cam, 0, 0);
    const Ray br = camera_ray_pixel(cam, 63, 47);
    EXPECT_LT(glm::dot(tl.dir, cam.right), 0.0f);  // left
    EXPECT_GT(glm::dot(tl.dir, cam.up), 0.0f);     // top
    EXPECT_GT(glm::dot(br.dir, cam.right), 0.0f);
    EXPECT_LT(glm::dot(br.dir, cam.up), 0.0f);
    // Symmetric pixels are mirror images about the view direction.
    EXPECT_NEAR(glm::dot(tl.dir, cam.dir), glm::dot(br.dir, cam.dir), 1e-6f);
}

TEST(Camera, ZoomIsDistanceToImagePlaneInPixels) {
    // With zoom = W/2 the left and right image edges are 45° off the axis: a 90° field of view.
    const Frame f = rotated_frame();
    const Camera cam = make_camera(f, 200, 100, 100.0f);
    const Ray left = camera_ray(cam, 0.0f, 50.0f);
    const Ray right = camera_ray(cam, 200.0f, 50.0f);
    EXPECT_NEAR(std::acos(double(glm::dot(left.dir, right.dir))), 3.14159265358979 / 2.0, 1e-5);
    EXPECT_NEAR(glm::dot(left.dir, cam.dir), std::sqrt(0.5), 1e-6);
}

TEST(Camera, SubPixelPositionsForAntialiasing) {
    const Frame f = rotated_frame();
    const Camera cam = make_camera(f, 33, 21, 40.0f);
    for (const auto& xy : {std::pair<float, float>{0.0f, 0.0f}, {0.25f, 20.75f}, {32.9f, 10.5f}}) {
        double e[3];
        expected_dir(f, 33, 21, 40.0, xy.first, xy.second, e);
        expect_dir(camera_ray(cam, xy.first, xy.second), e);
    }
}
