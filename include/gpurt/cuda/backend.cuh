#pragma once
/// \file cuda/backend.cuh
/// The "gpu" backend of render/renderer.hpp: include this from one .cu file of a program
/// and render(..., request with backend "gpu") runs there. It registers itself when the
/// program starts (an inline variable), so the renderer header itself needs no CUDA.
#include "gpurt/cuda/bvh_build.cuh"
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/cuda/tile_render.cuh"
#include "gpurt/render/renderer.hpp"

#include <cuda_runtime.h>

#include <chrono>
#include <string>

namespace gpurt::cuda {

/// Name and compute capability of `device`, e.g. "NVIDIA H100 80GB HBM3 (sm_90)".
inline std::string device_name_of(int device) {
    cudaDeviceProp prop{};
    GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, device));
    return std::string(prop.name) + " (sm_" + std::to_string(prop.major) + std::to_string(prop.minor) + ")";
}

/// True when a CUDA device is present and this build's render kernel runs on it; else false
/// with the reason in `why`. Clears the CUDA error it met, so the CPU path may still run.
inline bool gpu_available(std::string& why) {
    int count = 0;
    const cudaError_t err = cudaGetDeviceCount(&count);
    if (err != cudaSuccess) {
        cudaGetLastError();
        why = err == cudaErrorNoDevice ? std::string("no CUDA device found")
              : err == cudaErrorInsufficientDriver
                  ? std::string("the NVIDIA driver is missing or older than this build's CUDA runtime")
                  : cuda_error_message(err, "cudaGetDeviceCount");
        return false;
    }
    if (count == 0) {
        why = "no CUDA device found";
        return false;
    }
    const cudaError_t probe = probe_render_kernel();
    if (probe != cudaSuccess) {
        cudaGetLastError();
        why = "the render kernel cannot run on this device: " + cuda_error_message(probe, "cudaFuncGetAttributes");
        return false;
    }
    why.clear();
    return true;
}

/// CUDA devices this process sees (0 with the reason in `why`).
inline int device_count(std::string& why) {
    int n = 0;
    const cudaError_t err = cudaGetDeviceCount(&n);
    if (err != cudaSuccess) {
        cudaGetLastError();
        why = cuda_error_message(err, "cudaGetDeviceCount");
        return 0;
    }
    if (n == 0) why = "no CUDA device found";
    return n;
}

namespace detail {

inline RenderOutput backend_render_frame(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                                         const RenderRequest& request) {
    using Clock = std::chrono::steady_clock;
    const auto ms = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double, std::milli>(b - a).count();
    };
    const std::string name = device_name_of(0);
    const Clock::time_point t0 = Clock::now();
    RenderOutput out;
    FrameTiming t;
    Clock::time_point t_uploaded, t_done;
    {
        DeviceScene d_scene(scene);
        t_uploaded = Clock::now();
        if (request.device_bvh && scene.bvh.node_count == 0 && !has_shapes(scene)) {
            GpuBvhBuildTimes bt;
            d_scene.adopt_bvh(DeviceBvhBuilder().build(d_scene.view(), &bt));
            out.device_bvh_ms = bt.total_ms;
            out.device_bvh_nodes = d_scene.view().bvh.node_count;
        }
        FrameRenderer renderer;
        if (request.bytes) {
            t = renderer.render(d_scene.view(), cam, settings, out.image, out.counts, request.transform);
            out.has_image = true;
        } else {
            t = renderer.render(d_scene.view(), cam, settings, out.film, out.counts);
        }
        t_done = Clock::now();
    }  // the scene's and the frame's device memory freed here
    const Clock::time_point t_freed = Clock::now();
    out.kernel_ms = t.kernel_ms;
    char text[320];
    std::snprintf(text, sizeof text,
                  "gpu %s (upload %.1f ms, kernels %.3f ms, with upload and copy back %.3f ms, freeing %.1f ms)",
                  name.c_str(), ms(t0, t_uploaded), t.kernel_ms, ms(t0, t_done), ms(t_done, t_freed));
    out.description = text;
    if (request.progress) request.progress(1, 1);
    return out;
}

inline std::unique_ptr<TileWorkers> backend_tile_workers(const SceneView& scene, const Camera& cam,
                                                         const RenderSettings& settings,
                                                         const std::vector<int>& devices, std::size_t max_tile_values,
                                                         bool device_bvh) {
    return std::make_unique<GpuTileWorkers>(scene, cam, settings, devices, max_tile_values, device_bvh);
}

inline const GpuBackend k_backend{&gpu_available, &device_count, &backend_render_frame, &backend_tile_workers};

inline bool register_backend() {
    gpu_backend() = &k_backend;
    return true;
}

/// Registers the backend before main() in any program that includes this header.
inline const bool k_backend_registered = register_backend();

}  // namespace detail

}  // namespace gpurt::cuda
