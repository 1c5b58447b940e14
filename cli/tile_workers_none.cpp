// The GPU half of cli/tile_workers.hpp in a build without CUDA: no device to offer.
#include "tile_workers.hpp"

#include "gpurt/error.hpp"

namespace gpurt::cli {

int cuda_device_count(std::string& why) {
    why = "this gpurt was built without CUDA";
    return 0;
}

std::unique_ptr<TileWorkers> make_gpu_tile_workers(const Scene&, const Camera&, const std::vector<int>&, std::size_t) {
    GPURT_THROW(CudaError, "the GPU renderer is not available: this gpurt was built without CUDA");
}

}  // namespace gpurt::cli
