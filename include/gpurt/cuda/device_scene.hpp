#pragma once
/// \file cuda/device_scene.hpp
/// A gpurt::Scene uploaded to the device: its arrays (and its BVH, when it has one) in
/// DeviceBuffers, and the SceneView over them that kernels take by value. Host-only.
#include "gpurt/cuda/device_buffer.hpp"
#include "gpurt/io/scene.hpp"

namespace gpurt::cuda {

class DeviceScene {
public:
    DeviceScene() = default;
    /// Uploads every array of `scene`. Throws CudaError (out of memory, no device).
    explicit DeviceScene(const Scene& scene) { upload(scene); }

    void upload(const Scene& scene) {
        d_spheres_.upload(scene.spheres.data(), scene.spheres.size());
        d_triangles_.upload(scene.triangles.data(), scene.triangles.size());
        d_materials_.upload(scene.materials.data(), scene.materials.size());
        d_lights_.upload(scene.lights.data(), scene.lights.size());
        d_bvh_nodes_.upload(scene.bvh.nodes.data(), scene.bvh.nodes.size());
        d_bvh_prims_.upload(scene.bvh.prim_order.data(), scene.bvh.prim_order.size());
        d_leaf_prims_.upload(scene.bvh.leaf_prims.data(), scene.bvh.leaf_prims.size());
        view_ = make_view(scene);           // counts, epsilon and depth from the host scene ...
        view_.spheres = d_spheres_.data();  // ... pointers to the device copies
        view_.triangles = d_triangles_.data();
        view_.materials = d_materials_.data();
        view_.lights = d_lights_.data();
        view_.bvh.nodes = d_bvh_nodes_.data();  // node_count 0 (no BVH): brute force
        view_.bvh.prim_order = d_bvh_prims_.data();
        view_.bvh.leaf_prims = d_leaf_prims_.data();
    }

    /// The view kernels trace; its pointers are device pointers, valid while *this lives.
    const SceneView& view() const { return view_; }

    /// Device bytes held by the scene arrays.
    std::size_t bytes() const {
        return d_spheres_.bytes() + d_triangles_.bytes() + d_materials_.bytes() + d_lights_.bytes() +
               d_bvh_nodes_.bytes() + d_bvh_prims_.bytes() + d_leaf_prims_.bytes();
    }

private:
    DeviceBuffer<Sphere> d_spheres_;
    DeviceBuffer<Triangle> d_triangles_;
    DeviceBuffer<Material> d_materials_;
    DeviceBuffer<PointLight> d_lights_;
    DeviceBuffer<BvhNode> d_bvh_nodes_;
    DeviceBuffer<std::uint32_t> d_bvh_prims_;
    DeviceBuffer<LeafPrim> d_leaf_prims_;
    SceneView view_{};
};

}  // namespace gpurt::cuda
