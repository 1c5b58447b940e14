#pragma once
/// \file cuda/check.hpp
/// GPURT_CUDA_CHECK: every CUDA runtime call goes through it. A failure throws
/// gpurt::CudaError "CALL failed: ERROR_NAME: error string (FILE:LINE)"; library code never
/// exits (STYLE.md, Errors). Host-only.
#include "gpurt/error.hpp"

#include <cuda_runtime_api.h>

#include <string>

namespace gpurt::cuda {

/// The message of a failed call: its text, the error's name and description.
inline std::string cuda_error_message(cudaError_t err, const char* call_text) {
    return std::string(call_text) + " failed: " + cudaGetErrorName(err) + ": " + cudaGetErrorString(err);
}

/// Throws CudaError (with `src_file`:`src_line`) when `err` is not cudaSuccess.
inline void check_cuda(cudaError_t err, const char* call_text, const char* src_file, int src_line) {
    if (err != cudaSuccess) {
        // The runtime also keeps a failed call's error as the "last error"; clear it, so a
        // caller that catches this one does not see it again at the next launch check.
        cudaGetLastError();
        throw CudaError(cuda_error_message(err, call_text), src_file, src_line);
    }
}

/// Checks the launch of the kernel just issued (bad configuration, missing image for this
/// card) without waiting for it; faults during its run surface at the next synchronizing call.
inline void check_launch(const char* what, const char* src_file, int src_line) {
    check_cuda(cudaGetLastError(), what, src_file, src_line);
}

}  // namespace gpurt::cuda

/// Evaluates a CUDA runtime call; throws gpurt::CudaError naming the call on failure.
#define GPURT_CUDA_CHECK(call) ::gpurt::cuda::check_cuda((call), #call, __FILE__, __LINE__)

/// After a <<<...>>> launch: throws gpurt::CudaError if the launch was refused.
#define GPURT_CUDA_CHECK_LAUNCH(what) ::gpurt::cuda::check_launch(what, __FILE__, __LINE__)
