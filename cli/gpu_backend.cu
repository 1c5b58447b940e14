// The GPU of a CUDA build: the library's "gpu" backend (gpurt/cuda/backend.cuh registers
// it for render/renderer.hpp) and cli/backend.hpp's bench over cuda/render.cuh.
#include "backend.hpp"

#include "gpurt/cuda/backend.cuh"
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/cuda/render.cuh"
#include "gpurt/error.hpp"

#include <chrono>
#include <string>

// The architectures this file was compiled for, for the messages (CMAKE_CUDA_ARCHITECTURES).
#ifndef GPURT_CUDA_ARCH_TEXT
#define GPURT_CUDA_ARCH_TEXT "sm_90"
#endif

namespace gpurt::cli {

namespace {

/// Throws CudaError with the reason when no usable device is present.
void require_gpu() {
    std::string why;
    if (!gpurt::cuda::gpu_available(why)) GPURT_THROW(CudaError, "no usable CUDA device: " + why);
}

}  // namespace

std::vector<GpuDeviceInfo> list_gpus(std::string& why) {
    std::vector<GpuDeviceInfo> list;
    int count = 0;
    const cudaError_t err = cudaGetDeviceCount(&count);
    if (err != cudaSuccess || count == 0) {
        gpurt::cuda::gpu_available(why);  // the same reason as render's fall-back
        if (why.empty()) why = "no CUDA device found";
        return list;
    }
    int current = 0;
    cudaGetDevice(&current);
    for (int d = 0; d < count; ++d) {
        GpuDeviceInfo info;
        info.index = d;
        cudaDeviceProp prop{};
        const cudaError_t perr = cudaGetDeviceProperties(&prop, d);
        if (perr != cudaSuccess) {
            cudaGetLastError();
            info.name = "(unknown)";
            info.why_not = gpurt::cuda::cuda_error_message(perr, "cudaGetDeviceProperties");
            list.push_back(info);
            continue;
        }
        info.name = prop.name;
        info.memory_bytes = prop.totalGlobalMem;
        info.major = prop.major;
        info.minor = prop.minor;
        cudaError_t probe = cudaSetDevice(d);
        if (probe == cudaSuccess) probe = gpurt::cuda::probe_render_kernel();
        if (probe != cudaSuccess) {
            cudaGetLastError();
            info.why_not = "the render kernel cannot run on it (this gpurt is built for " GPURT_CUDA_ARCH_TEXT "): " +
                           gpurt::cuda::cuda_error_message(probe, "cudaFuncGetAttributes");
        } else {
            info.usable = true;
        }
        list.push_back(info);
    }
    cudaSetDevice(current);
    why.clear();
    return list;
}

GpuBenchResult bench_gpu(const Scene& scene, const Camera& camera, int warmup, int runs, const GpuVariant& variant) {
    require_gpu();
    GpuBenchResult result;
    result.device_name = gpurt::cuda::device_name_of(0);
    GPURT_CUDA_CHECK(cudaFree(nullptr));  // create the context before measuring free memory
    std::size_t free_before = 0, free_after = 0, total = 0;
    GPURT_CUDA_CHECK(cudaMemGetInfo(&free_before, &total));
    gpurt::cuda::KernelOptions opt;
    opt.stack = variant.full_stack ? gpurt::cuda::StackMode::full : gpurt::cuda::StackMode::by_depth;
    opt.persistent = variant.persistent;
    opt.min_blocks = variant.min_blocks;
    {
        gpurt::cuda::DeviceScene d_scene(make_view(scene));
        gpurt::cuda::FrameRenderer renderer;
        RayCounts counts{};
        for (int i = 0; i < warmup; ++i)
            renderer.render(d_scene.view(), camera, scene.settings, result.image, counts, {}, opt);
        GPURT_CUDA_CHECK(cudaMemGetInfo(&free_after, &total));
        for (int i = 0; i < runs; ++i) {
            const gpurt::cuda::FrameTiming t =
                renderer.render(d_scene.view(), camera, scene.settings, result.image, counts, {}, opt);
            result.frame_ms.push_back(t.total_ms);
            result.kernel_ms.push_back(t.kernel_ms);
        }
        result.counts = counts;
    }
    // What the render took: scene arrays, frame buffer, counters and the local memory the
    // driver reserves for the kernel's stack frames (it keeps that after the first launch).
    result.device_bytes = free_before > free_after ? free_before - free_after : 0;
    const bool shapes = !scene.shapes.empty();  // the shape kernels: full stack capacity (cuda/render.cuh)
    const cudaFuncAttributes attr =
        gpurt::cuda::render_kernel_attributes(scene.settings.depth, scene.bvh.view(), opt, shapes);
    result.registers = attr.numRegs;
    result.local_bytes = attr.localSizeBytes;
    result.stack_capacity = shapes ? gpurt::k_max_depth + 1 : gpurt::cuda::stack_capacity_for(scene.settings.depth, opt.stack);
    return result;
}

}  // namespace gpurt::cli
