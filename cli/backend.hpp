#pragma once
/// \file cli/backend.hpp
/// The CLI's view of the GPU renderer. gpu_backend.cu implements it where the build has
/// CUDA; gpu_backend_none.cpp where it does not. Only the CLI and bench programs see this.
#include "gpurt/image.hpp"
#include "gpurt/io/scene.hpp"
#include "gpurt/shading.hpp"

#include <string>

namespace gpurt::cli {

/// True when this build has the CUDA renderer and a CUDA device can be used; otherwise
/// false with the reason in `why` (e.g. "this build has no CUDA", "no CUDA device").
bool gpu_available(std::string& why);

struct GpuRenderResult {
    RayCounts counts{};
    double kernel_ms = 0.0;  ///< CUDA-event time of the render kernel(s)
    double total_ms = 0.0;   ///< upload + kernels + copy of the frame back
    std::string device_name;
};

/// Renders `scene` with `camera` on the GPU into `out`. Throws gpurt::CudaError.
GpuRenderResult render_gpu(const Scene& scene, const Camera& camera, Image& out);

}  // namespace gpurt::cli
