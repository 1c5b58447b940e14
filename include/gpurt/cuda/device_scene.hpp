#pragma once
/// \file cuda/device_scene.hpp
/// A scene uploaded to the device from a host SceneView (scene.hpp's make_view, or any view
/// a program builds over its own arrays): its arrays (and its BVH, when it has one) in
/// DeviceBuffers, and the SceneView over them that kernels take by value. Needs no reader
/// and no Scene. Host-only.
#include "gpurt/cuda/device_buffer.hpp"
#include "gpurt/cuda/device_bvh.hpp"
#include "gpurt/scene_view.hpp"

namespace gpurt::cuda {

class DeviceScene {
public:
    DeviceScene() = default;
    /// Uploads every array `host` points at (host memory). Throws CudaError (out of
    /// memory, no device).
    explicit DeviceScene(const SceneView& host) { upload(host); }

    void upload(const SceneView& host) {
        d_spheres_.upload(host.spheres, host.sphere_count);
        d_triangles_.upload(host.triangles, host.triangle_count);
        d_materials_.upload(host.materials, host.material_count);
        d_lights_.upload(host.lights, host.light_count);
        d_bvh_nodes_.upload(host.bvh.nodes, host.bvh.node_count);
        d_bvh_prims_.upload(host.bvh.prim_order, host.bvh.node_count > 0 ? host.bvh.prim_count : 0);
        d_leaf_prims_.upload(host.bvh.leaf_prims, host.bvh.node_count > 0 ? host.bvh.prim_count : 0);
        d_area_lights_.upload(host.area_lights, host.area_light_count);
        d_triangle_shading_.upload(host.triangle_shading, host.triangle_shading_count);
        d_textures_.upload(host.textures, host.texture_count);
        d_texels_.upload(host.texels, host.texel_count);  // textures are uploaded once, as linear texels
        d_shapes_.upload(host.shapes, host.shape_count);  // every kind of shapes/shape_table.hpp in one array
        d_top_shapes_.upload(host.top_shapes, host.top_shape_count);
        d_csg_ops_.upload(host.csg_ops, host.csg_op_count);
        d_spot_lights_.upload(host.spot_lights, host.spot_light_count);
        d_directional_lights_.upload(host.directional_lights, host.directional_light_count);
        view_ = host;                       // counts and epsilon from the host view ...
        view_.spheres = d_spheres_.data();  // ... pointers to the device copies
        view_.triangles = d_triangles_.data();
        view_.materials = d_materials_.data();
        view_.lights = d_lights_.data();
        view_.bvh.nodes = d_bvh_nodes_.data();  // node_count 0 (no BVH): brute force
        view_.bvh.prim_order = d_bvh_prims_.data();
        view_.bvh.leaf_prims = d_leaf_prims_.data();
        view_.area_lights = d_area_lights_.data();
        view_.triangle_shading = d_triangle_shading_.data();
        view_.textures = d_textures_.data();
        view_.texels = d_texels_.data();
        view_.shapes = d_shapes_.data();
        view_.top_shapes = d_top_shapes_.data();
        view_.csg_ops = d_csg_ops_.data();
        view_.spot_lights = d_spot_lights_.data();
        view_.directional_lights = d_directional_lights_.data();
    }

    /// Traces `bvh` (made on the device, cuda/bvh_build.cuh, over this scene's spheres and
    /// triangles) in place of the uploaded one; the scene keeps it.
    void adopt_bvh(DeviceBvh&& bvh) {
        view_.bvh = bvh.view();
        d_bvh_nodes_ = std::move(bvh.nodes);
        d_bvh_prims_ = std::move(bvh.prim_order);
        d_leaf_prims_ = std::move(bvh.leaf_prims);
    }

    /// The view kernels trace; its pointers are device pointers, valid while *this lives.
    const SceneView& view() const { return view_; }

    /// Device bytes held by the scene arrays.
    std::size_t bytes() const {
        return d_spheres_.bytes() + d_triangles_.bytes() + d_materials_.bytes() + d_lights_.bytes() +
               d_bvh_nodes_.bytes() + d_bvh_prims_.bytes() + d_leaf_prims_.bytes() + d_area_lights_.bytes() +
               d_triangle_shading_.bytes() + d_textures_.bytes() + d_texels_.bytes() + d_shapes_.bytes() +
               d_top_shapes_.bytes() + d_csg_ops_.bytes() + d_spot_lights_.bytes() + d_directional_lights_.bytes();
    }

private:
    DeviceBuffer<Sphere> d_spheres_;
    DeviceBuffer<Triangle> d_triangles_;
    DeviceBuffer<Material> d_materials_;
    DeviceBuffer<PointLight> d_lights_;
    DeviceBuffer<BvhNode> d_bvh_nodes_;
    DeviceBuffer<std::uint32_t> d_bvh_prims_;
    DeviceBuffer<LeafPrim> d_leaf_prims_;
    DeviceBuffer<AreaLight> d_area_lights_;
    DeviceBuffer<TriangleShading> d_triangle_shading_;
    DeviceBuffer<Texture> d_textures_;
    DeviceBuffer<Vec3> d_texels_;
    DeviceBuffer<Shape> d_shapes_;
    DeviceBuffer<std::uint32_t> d_top_shapes_;
    DeviceBuffer<std::uint32_t> d_csg_ops_;
    DeviceBuffer<SpotLight> d_spot_lights_;
    DeviceBuffer<DirectionalLight> d_directional_lights_;
    SceneView view_{};
};

}  // namespace gpurt::cuda
