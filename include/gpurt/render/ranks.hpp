#pragma once
/// \file render/ranks.hpp
/// The processes of an MPI job rendering one frame together (docs/multi-gpu.md), as the
/// library's renderer sees them: render(…, RenderRequest{backend "mpi", ranks = …}) on every
/// rank. Rank 0 hands out tiles dynamically (to its own workers and, on request, to every
/// other rank's) and assembles the film; the others only render. Every step that can fail on
/// some ranks only ends in a collective agree(), so that a bad scene or a failed GPU ends
/// every rank with an error instead of a hang.
///
/// This header needs no MPI: the implementation over MPI is gpurt::mpi (gpurt/mpi/ranks.hpp,
/// built where MPI is found), and SoloRanks below is the job of one process.
#include "gpurt/error.hpp"
#include "gpurt/film.hpp"
#include "gpurt/render/tile_scheduler.hpp"
#include "gpurt/render/tile_workers.hpp"

#include <cstddef>
#include <cstdlib>
#include <exception>
#include <functional>
#include <vector>

namespace gpurt {

/// What one rank's part of a frame came to.
struct RanksRender {
    std::exception_ptr error;     ///< this rank's error (null: none); call agree() next
    bool cancelled = false;       ///< this rank stopped early (progress or cancel said so)
    RayCounts counts{};           ///< rank 0: every rank's rays; elsewhere this rank's
    std::vector<int> tiles_per_rank;  ///< rank 0: tiles each rank rendered
};

/// The ranks of a job. Every member marked collective must be called by every rank, in the
/// same order.
class Ranks {
public:
    virtual ~Ranks() = default;
    virtual int rank() const = 0;
    virtual int size() const = 0;
    /// This rank's index among the ranks of its host (which of the host's GPUs it takes).
    virtual int local_rank() const = 0;

    /// Collective. Each rank passes the error it met (null: none) and a code (say, the signal
    /// that interrupted it; 0: none). When no rank failed, returns the largest code of any
    /// rank. Otherwise throws on every rank the error of the lowest failing rank: that rank
    /// rethrows its own, the others an error of the same kind (UsageError, IoError,
    /// CudaError or std::runtime_error) with its message prefixed "rank N: ".
    virtual int agree(std::exception_ptr error, int code = 0) = 0;

    /// Collective: every rank gets rank 0's `n` bytes at `bytes` (a trivially copyable value).
    virtual void broadcast(void* bytes, std::size_t n) = 0;

    /// Collective: renders the frame `grid` on every rank's `local` workers; rank 0 fills
    /// `film`. `progress` (rank 0, with tiles placed and tiles in all) returning false and
    /// `cancel` (every rank) returning true stop the frame. Call agree() with the result's
    /// error next.
    virtual RanksRender render_tiles(TileWorkers& local, const TileGrid& grid, Film& film,
                                     const std::function<bool(int, int)>& progress,
                                     const std::function<bool()>& cancel) = 0;
};

/// The job of one process (rank 0 of 1): what the "mpi" backend does without MPI, and a
/// stand-in for tests.
class SoloRanks final : public Ranks {
public:
    int rank() const override { return 0; }
    int size() const override { return 1; }
    int local_rank() const override { return 0; }
    int agree(std::exception_ptr error, int code = 0) override {
        if (error) std::rethrow_exception(error);
        return code;
    }
    void broadcast(void*, std::size_t) override {}
    RanksRender render_tiles(TileWorkers& local, const TileGrid& grid, Film& film,
                             const std::function<bool(int, int)>& progress,
                             const std::function<bool()>& cancel) override {
        RanksRender r;
        FrameTiles tiles(grid, film, local.count());
        tiles.progress = [&](int done, int total) {
            if (cancel && cancel()) return false;
            return !progress || progress(done, total);
        };
        try {
            run_tile_workers(tiles, grid, local.count(),
                             [&local](int w, int, const TileRect& rect, float* rgb) { local.render(w, rect, rgb); });
            r.counts = local.counts();
        } catch (...) { r.error = std::current_exception(); }
        r.cancelled = tiles.cancelled();
        r.tiles_per_rank = {0};
        for (int t : tiles.tiles_per_worker()) r.tiles_per_rank[0] += t;
        return r;
    }
};

/// True when this process was started by an MPI launcher (Open MPI's OMPI_COMM_WORLD_SIZE,
/// or PMI_SIZE / PMIX_RANK): then it should join the job (gpurt::mpi::join()).
inline bool started_by_mpi_launcher() {
    return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

/// The number of ranks the launcher started (1 when not started by one or it does not say).
inline int launched_ranks() {
    const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (!n) n = std::getenv("PMI_SIZE");
    const int k = n ? std::atoi(n) : 1;
    return k > 0 ? k : 1;
}

}  // namespace gpurt
