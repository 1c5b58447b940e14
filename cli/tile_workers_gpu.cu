// The GPU half of cli/tile_workers.hpp in a CUDA build: workers over cuda/tile_render.cuh.
#include "tile_workers.hpp"

#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/tile_render.cuh"
#include "gpurt/error.hpp"

namespace gpurt::cli {

static_assert(k_gpu_tile_w == cuda::k_device_tile_w && k_gpu_tile_h == cuda::k_device_tile_h,
              "the CLI's GPU tiles are the library's");

namespace {

class GpuTileWorkers final : public TileWorkers {
public:
    GpuTileWorkers(const Scene& scene, const Camera& camera, const std::vector<int>& devices,
                   std::size_t max_tile_bytes)
        : pool_(scene, camera, devices, max_tile_bytes), devices_(devices) {}
    int count() const override { return pool_.workers(); }
    void render(int worker, const TileRect& rect, std::uint8_t* rgb) override { pool_.render(worker, rect, rgb); }
    RayCounts counts() const override { return pool_.counts(); }
    std::string describe() const override {
        std::string list;
        for (int d : devices_) list += (list.empty() ? "" : ",") + std::to_string(d);
        cudaDeviceProp prop{};
        GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, devices_.front()));
        return "gpu, devices " + list + " (" + prop.name + (devices_.size() > 1 ? ", ..." : "") + "), " +
               std::to_string(count()) + " workers";
    }

private:
    cuda::DeviceTilePool pool_;
    std::vector<int> devices_;
};

}  // namespace

int cuda_device_count(std::string& why) {
    int n = 0;
    const cudaError_t err = cudaGetDeviceCount(&n);
    if (err != cudaSuccess) {
        cudaGetLastError();
        why = cuda::cuda_error_message(err, "cudaGetDeviceCount");
        return 0;
    }
    if (n == 0) why = "no CUDA device found";
    return n;
}

std::unique_ptr<TileWorkers> make_gpu_tile_workers(const Scene& scene, const Camera& camera,
                                                   const std::vector<int>& devices, std::size_t max_tile_bytes) {
    return std::make_unique<GpuTileWorkers>(scene, camera, devices, max_tile_bytes);
}

}  // namespace gpurt::cli
