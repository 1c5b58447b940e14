#pragma once
/// \file mpi/ranks.hpp
/// gpurt::mpi: render/ranks.hpp's Ranks over MPI (MPI_COMM_WORLD). Compiled into the library
/// target gpurt::mpi (src/mpi/ranks.cpp), which a build has where CMake finds MPI; a program
/// that links it renders one frame over every rank of its job with
/// `render(scene, cam, settings, RenderRequest{backend "mpi", ranks = joined.get()})`
/// (docs/multi-gpu.md). This header itself needs no MPI.
#include "gpurt/render/ranks.hpp"

#include <memory>

namespace gpurt::mpi {

/// Joins the MPI job (MPI_Init_thread with MPI_THREAD_SERIALIZED: every worker thread of a
/// rank talks to rank 0 under one lock) when this process was started by an MPI launcher
/// (started_by_mpi_launcher()), and returns its ranks; null otherwise (then the program runs
/// alone, as always). The returned object calls MPI_Finalize when destroyed: join once per
/// process. Throws UsageError where the MPI library cannot serve threads so.
std::unique_ptr<Ranks> join();

}  // namespace gpurt::mpi
