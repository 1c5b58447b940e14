#pragma once
/// \file cuda/device_buffer.hpp
/// RAII owner of one cudaMalloc'd array of trivially copyable T (CUB's d_ naming for the
/// raw pointer). Move-only; frees on destruction. Host-only.
#include "gpurt/cuda/check.hpp"

#include <cstddef>
#include <type_traits>
#include <utility>

namespace gpurt::cuda {

template <class T>
class DeviceBuffer {
    static_assert(std::is_trivially_copyable<T>::value, "only trivially copyable data crosses to the device");

public:
    DeviceBuffer() = default;
    /// Allocates `count` elements (uninitialized); count 0 allocates nothing.
    /// Throws CudaError (e.g. cudaErrorMemoryAllocation) on failure.
    explicit DeviceBuffer(std::size_t count) { allocate(count); }
    DeviceBuffer(const DeviceBuffer&) = delete;
    DeviceBuffer& operator=(const DeviceBuffer&) = delete;
    DeviceBuffer(DeviceBuffer&& o) noexcept : d_data_(o.d_data_), count_(o.count_) {
        o.d_data_ = nullptr;
        o.count_ = 0;
    }
    DeviceBuffer& operator=(DeviceBuffer&& o) noexcept {
        if (this != &o) {
            release();
            d_data_ = std::exchange(o.d_data_, nullptr);
            count_ = std::exchange(o.count_, 0);
        }
        return *this;
    }
    ~DeviceBuffer() { release(); }

    /// Frees the old array and allocates `count` new elements.
    void allocate(std::size_t count) {
        release();
        if (count == 0) return;
        void* p = nullptr;
        GPURT_CUDA_CHECK(cudaMalloc(&p, count * sizeof(T)));
        d_data_ = static_cast<T*>(p);
        count_ = count;
    }

    /// Allocates `count` elements and copies them from host memory `h_src`.
    void upload(const T* h_src, std::size_t count) {
        if (count != count_) allocate(count);
        if (count > 0) GPURT_CUDA_CHECK(cudaMemcpy(d_data_, h_src, count * sizeof(T), cudaMemcpyHostToDevice));
    }

    /// Copies the first `count` (≤ size()) elements to host memory `h_dst`.
    void download(T* h_dst, std::size_t count) const {
        if (count > count_) GPURT_THROW(UsageError, "DeviceBuffer::download: more elements than allocated");
        if (count > 0) GPURT_CUDA_CHECK(cudaMemcpy(h_dst, d_data_, count * sizeof(T), cudaMemcpyDeviceToHost));
    }

    /// Sets every byte to `byte` (asynchronously on `stream`).
    void fill_bytes(int byte, cudaStream_t stream = nullptr) {
        if (count_ > 0) GPURT_CUDA_CHECK(cudaMemsetAsync(d_data_, byte, count_ * sizeof(T), stream));
    }

    T* data() { return d_data_; }
    const T* data() const { return d_data_; }
    std::size_t size() const { return count_; }
    std::size_t bytes() const { return count_ * sizeof(T); }

private:
    void release() noexcept {
        if (d_data_) cudaFree(d_data_);  // never throws from a destructor; errors show at the next call
        d_data_ = nullptr;
        count_ = 0;
    }

    T* d_data_ = nullptr;
    std::size_t count_ = 0;
};

}  // namespace gpurt::cuda
