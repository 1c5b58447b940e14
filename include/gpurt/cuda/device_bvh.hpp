#pragma once
/// \file cuda/device_bvh.hpp
/// A BVH that lives on the device only (made there by cuda/bvh_build.cuh): the arrays of
/// bvh_arrays.hpp's Bvh in DeviceBuffers, its device view, and a host copy for tests and
/// for a CPU that wants the same tree (DeviceScene::adopt_bvh traces it); and a compressed
/// wide BVH uploaded (DeviceCwbvh). Host-only.
#include "gpurt/bvh_arrays.hpp"
#include "gpurt/cpu/cwbvh_builder.hpp"
#include "gpurt/cuda/device_buffer.hpp"

namespace gpurt::cuda {

struct DeviceBvh {
    DeviceBuffer<BvhNode> nodes;  ///< nodes[0 .. node_count); the buffer may hold more slots
    DeviceBuffer<std::uint32_t> prim_order;
    DeviceBuffer<LeafPrim> leaf_prims;
    std::uint32_t node_count = 0;
    int depth = 0;  ///< levels of inner nodes on the deepest path (Bvh::depth)

    /// Device pointers; node_count 0 when the scene had no primitive.
    BvhView view() const {
        return BvhView{nodes.data(),
                       prim_order.data(),
                       leaf_prims.data(),
                       node_count,
                       static_cast<std::uint32_t>(prim_order.size()),
                       nullptr};
    }

    /// The same tree in host memory (its view traces on the CPU with the binary traversal).
    Bvh download() const {
        Bvh b;
        b.nodes.resize(node_count);
        b.prim_order.resize(prim_order.size());
        b.leaf_prims.resize(leaf_prims.size());
        nodes.download(b.nodes.data(), b.nodes.size());
        prim_order.download(b.prim_order.data(), b.prim_order.size());
        leaf_prims.download(b.leaf_prims.data(), b.leaf_prims.size());
        b.depth = depth;
        return b;
    }

    /// Device bytes the tree uses (the kept nodes, the leaf order and records).
    std::size_t bytes() const { return node_count * sizeof(BvhNode) + prim_order.bytes() + leaf_prims.bytes(); }
};

/// A compressed wide BVH (cpu/cwbvh_builder.hpp) uploaded; cuda/trace_rays.cuh traces it.
struct DeviceCwbvh {
    DeviceBuffer<CwbvhNode> nodes;
    DeviceBuffer<LeafPrim> prims;

    DeviceCwbvh() = default;
    explicit DeviceCwbvh(const Cwbvh& host) {
        nodes.upload(host.nodes.data(), host.nodes.size());
        prims.upload(host.prims.data(), host.prims.size());
    }
    CwbvhView view() const {
        return CwbvhView{nodes.data(), prims.data(), static_cast<std::uint32_t>(nodes.size()),
                         static_cast<std::uint32_t>(prims.size())};
    }
    std::size_t bytes() const { return nodes.bytes() + prims.bytes(); }
};

}  // namespace gpurt::cuda
