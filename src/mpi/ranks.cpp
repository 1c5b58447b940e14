// gpurt::mpi (gpurt/mpi/ranks.hpp): render/ranks.hpp's Ranks over MPI_COMM_WORLD; built into
// the library target gpurt::mpi where CMake finds MPI (docs/multi-gpu.md).
//
// Protocol (rank 0 serves from its calling thread while its own workers render):
//   k_tag_tile  rank r -> 0   int done, then done's pixels (compact linear RGB floats; none when done < 0)
//   k_tag_next  0 -> rank r   int next tile index, -1: stop
//   k_tag_bye   rank r -> 0   int status (0 ok, 1 failed, 2 cancelled), 4 × uint64 ray counts
// A rank's worker threads share one MPI connection under a mutex (MPI_THREAD_SERIALIZED):
// send the finished tile, receive the next index. Each rank says bye once, after all its
// workers have stopped, so rank 0 knows when to stop serving. agree() is an MPI_Allreduce
// and, when some rank failed, two broadcasts of its error from the lowest failing rank.
#include "gpurt/mpi/ranks.hpp"

#include "gpurt/error.hpp"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>

namespace gpurt::mpi {

namespace {

constexpr int k_tag_tile = 1;
constexpr int k_tag_next = 2;
constexpr int k_tag_bye = 3;

/// Throws an error naming the MPI call when it did not succeed.
void check_mpi(int rc, const char* call) {
    if (rc == MPI_SUCCESS) return;
    char text[MPI_MAX_ERROR_STRING] = {};
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string(call) + ": " + text);
}
#define GPURT_MPI(call) check_mpi((call), #call)

/// The kinds of error agree() forwards; each is rethrown as the same type elsewhere.
enum Kind : int { k_usage = 0, k_io = 1, k_cuda = 2, k_gpurt = 3, k_memory = 4, k_other = 5 };

/// The kind and message of `error`.
std::pair<int, std::string> describe(std::exception_ptr error) {
    try {
        std::rethrow_exception(error);
    } catch (const InputError& e) { return {k_usage, e.what()}; } catch (const UsageError& e) {
        return {k_usage, e.what()};
    } catch (const IoError& e) { return {k_io, e.what()}; } catch (const CudaError& e) {
        return {k_cuda, e.what()};
    } catch (const Error& e) { return {k_gpurt, e.what()}; } catch (const std::bad_alloc&) {
        return {k_memory, "out of memory"};
    } catch (const std::exception& e) { return {k_other, e.what()}; } catch (...) {
        return {k_other, "unknown exception"};
    }
}

[[noreturn]] void throw_kind(int kind, const std::string& message) {
    switch (kind) {
        case k_usage: GPURT_THROW(UsageError, message);
        case k_io: GPURT_THROW(IoError, message);
        case k_cuda: GPURT_THROW(CudaError, message);
        case k_gpurt: GPURT_THROW(Error, message);
        case k_memory: throw std::bad_alloc();
        default: throw std::runtime_error(message);
    }
}

/// The source of a rank other than 0: asks rank 0 for each tile.
class RemoteTiles final : public TileSource {
public:
    RemoteTiles(const TileGrid& grid, const std::function<bool()>& cancel)
        : grid_(grid), cancel_(cancel), message_(sizeof(int) + grid.max_tile_values() * sizeof(float)) {}

    int exchange(int, int done, const float* rgb) override {
        if (cancel_ && cancel_()) {
            stopped_ = true;
            cancel();
        }
        if (cancelled_.load()) return -1;
        std::lock_guard<std::mutex> lock(mutex_);
        std::memcpy(message_.data(), &done, sizeof done);
        std::size_t n = sizeof done;
        if (done >= 0) {
            const std::size_t bytes = grid_.rect(done).values() * sizeof(float);
            std::memcpy(message_.data() + n, rgb, bytes);
            n += bytes;
        }
        GPURT_MPI(MPI_Send(message_.data(), static_cast<int>(n), MPI_BYTE, 0, k_tag_tile, MPI_COMM_WORLD));
        int next = -1;
        GPURT_MPI(MPI_Recv(&next, 1, MPI_INT, 0, k_tag_next, MPI_COMM_WORLD, MPI_STATUS_IGNORE));
        return next;
    }
    void cancel() override { cancelled_.store(true); }
    /// True when this rank's cancel hook stopped it.
    bool stopped() const { return stopped_.load(); }

private:
    TileGrid grid_;
    std::function<bool()> cancel_;
    std::mutex mutex_;
    std::vector<std::uint8_t> message_;
    std::atomic<bool> cancelled_{false};
    std::atomic<bool> stopped_{false};
};

struct Bye {
    int status;
    std::uint64_t counts[4];
};

class MpiRanks final : public Ranks {
public:
    MpiRanks() {
        int provided = 0;
        GPURT_MPI(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided));
        if (provided < MPI_THREAD_SERIALIZED) {
            MPI_Finalize();
            GPURT_THROW(UsageError, "this MPI library does not offer MPI_THREAD_SERIALIZED");
        }
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
        // The ranks of this host: which of its GPUs this rank takes.
        MPI_Comm host;
        if (MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &host) == MPI_SUCCESS) {
            MPI_Comm_rank(host, &local_rank_);
            MPI_Comm_free(&host);
        }
    }
    ~MpiRanks() override { MPI_Finalize(); }

    int rank() const override { return rank_; }
    int size() const override { return size_; }
    int local_rank() const override { return local_rank_; }

    int agree(std::exception_ptr error, int code) override {
        // MAX over {code, size - rank of a failing rank}: the second gives the lowest failing rank.
        int mine[2] = {code, error ? size_ - rank_ : 0};
        int all[2] = {0, 0};
        GPURT_MPI(MPI_Allreduce(mine, all, 2, MPI_INT, MPI_MAX, MPI_COMM_WORLD));
        if (all[1] == 0) return all[0];
        const int reporter = size_ - all[1];
        int head[2] = {k_other, 0};
        std::string text;
        if (rank_ == reporter) {
            auto [kind, message] = describe(error);
            text = std::move(message);
            head[0] = kind;
            head[1] = static_cast<int>(text.size());
        }
        GPURT_MPI(MPI_Bcast(head, 2, MPI_INT, reporter, MPI_COMM_WORLD));
        text.resize(static_cast<std::size_t>(std::max(head[1], 0)));
        if (head[1] > 0) GPURT_MPI(MPI_Bcast(&text[0], head[1], MPI_CHAR, reporter, MPI_COMM_WORLD));
        if (rank_ == reporter) std::rethrow_exception(error);
        throw_kind(head[0], "rank " + std::to_string(reporter) + ": " + text);
    }

    void broadcast(void* bytes, std::size_t n) override {
        GPURT_MPI(MPI_Bcast(bytes, static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD));
    }

    RanksRender render_tiles(TileWorkers& local, const TileGrid& grid, Film& film,
                             const std::function<bool(int, int)>& progress,
                             const std::function<bool()>& cancel) override {
        const auto render_tile = [&local](int w, int, const TileRect& r, float* rgb) { local.render(w, r, rgb); };
        if (rank_ != 0) return render_remote(local, grid, cancel, render_tile);
        return render_root(local, grid, film, progress, cancel, render_tile);
    }

private:
    RanksRender render_remote(TileWorkers& local, const TileGrid& grid, const std::function<bool()>& cancel,
                              const TileRenderFn& render_tile) {
        RemoteTiles tiles(grid, cancel);
        RanksRender r;
        try {
            run_tile_workers(tiles, grid, local.count(), render_tile);
        } catch (...) { r.error = std::current_exception(); }
        r.cancelled = tiles.stopped();
        Bye bye{r.error ? 1 : r.cancelled ? 2 : 0, {0, 0, 0, 0}};
        try {
            r.counts = local.counts();
            bye.counts[0] = r.counts.primary;
            bye.counts[1] = r.counts.shadow;
            bye.counts[2] = r.counts.reflection;
            bye.counts[3] = r.counts.refraction;
        } catch (...) {
            if (!r.error) r.error = std::current_exception();
            bye.status = 1;
        }
        // Always said, whatever happened above: rank 0 serves until every rank has.
        MPI_Send(&bye, static_cast<int>(sizeof bye), MPI_BYTE, 0, k_tag_bye, MPI_COMM_WORLD);
        return r;
    }

    RanksRender render_root(TileWorkers& local, const TileGrid& grid, Film& film,
                            const std::function<bool(int, int)>& progress, const std::function<bool()>& cancel,
                            const TileRenderFn& render_tile) {
        const int local_workers = local.count();
        FrameTiles tiles(grid, film, local_workers + size_ - 1);  // remote rank r is worker local_workers + r - 1
        tiles.progress = progress;
        std::exception_ptr local_error, server_error;
        std::thread workers([&] {
            try {
                run_tile_workers(tiles, grid, local_workers, render_tile);
            } catch (...) { local_error = std::current_exception(); }
        });
        RayCounts remote{0, 0, 0, 0};
        std::vector<std::uint8_t> message(sizeof(int) + grid.max_tile_values() * sizeof(float));
        try {
            int byes = 0;
            while (byes < size_ - 1) {
                int flag = 0;
                MPI_Status st;
                GPURT_MPI(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st));
                if (!flag) {
                    // MPI's blocking probe spins a core; rank 0's workers need them all.
                    std::this_thread::sleep_for(std::chrono::microseconds(200));
                    continue;
                }
                int n = 0;
                GPURT_MPI(MPI_Get_count(&st, MPI_BYTE, &n));
                if (n < 0 || (st.MPI_TAG != k_tag_tile && st.MPI_TAG != k_tag_bye)) {
                    throw std::runtime_error("unexpected MPI message from rank " + std::to_string(st.MPI_SOURCE));
                }
                if (static_cast<std::size_t>(n) > message.size())
                    message.resize(static_cast<std::size_t>(n));  // refused below
                GPURT_MPI(MPI_Recv(message.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
                                   MPI_STATUS_IGNORE));
                if (st.MPI_TAG == k_tag_bye) {
                    Bye bye{};
                    std::memcpy(&bye, message.data(), std::min(sizeof bye, static_cast<std::size_t>(n)));
                    if (bye.status != 0) tiles.cancel();
                    remote.primary += bye.counts[0];
                    remote.shadow += bye.counts[1];
                    remote.reflection += bye.counts[2];
                    remote.refraction += bye.counts[3];
                    ++byes;
                    continue;
                }
                int next = -1;
                try {
                    int done = -1;
                    std::memcpy(&done, message.data(), sizeof done);
                    if (done >= grid.count() ||
                        (done >= 0 &&
                         static_cast<std::size_t>(n) != sizeof done + grid.rect(done).values() * sizeof(float))) {
                        throw std::runtime_error("malformed tile from rank " + std::to_string(st.MPI_SOURCE));
                    }
                    if (cancel && cancel()) tiles.cancel();
                    next = tiles.exchange(local_workers + st.MPI_SOURCE - 1, done,
                                          reinterpret_cast<const float*>(message.data() + sizeof done));
                } catch (...) {
                    // Keep answering (-1 from now on) until every rank has said bye: no rank may hang.
                    if (!server_error) server_error = std::current_exception();
                    tiles.cancel();
                    next = -1;
                }
                GPURT_MPI(MPI_Send(&next, 1, MPI_INT, st.MPI_SOURCE, k_tag_next, MPI_COMM_WORLD));
            }
        } catch (...) {
            // Nothing more can be served: stop the local workers; the job ends at agree().
            server_error = std::current_exception();
            tiles.cancel();
        }
        workers.join();
        RanksRender r;
        r.error = local_error ? local_error : server_error;
        if (!r.error) {
            try {
                const RayCounts c = local.counts();
                r.counts = RayCounts{c.primary + remote.primary, c.shadow + remote.shadow,
                                     c.reflection + remote.reflection, c.refraction + remote.refraction};
            } catch (...) { r.error = std::current_exception(); }
        }
        const std::vector<int>& per = tiles.tiles_per_worker();
        r.tiles_per_rank.assign(static_cast<std::size_t>(size_), 0);
        for (int w = 0; w < static_cast<int>(per.size()); ++w) {
            r.tiles_per_rank[static_cast<std::size_t>(w < local_workers ? 0 : w - local_workers + 1)] +=
                per[static_cast<std::size_t>(w)];
        }
        r.cancelled = tiles.cancelled();
        if (!r.error && !r.cancelled && !tiles.complete()) {
            r.error = std::make_exception_ptr(std::runtime_error("the MPI render ended with tiles missing"));
        }
        return r;
    }

    int rank_ = 0;
    int size_ = 1;
    int local_rank_ = 0;
};

}  // namespace

std::unique_ptr<Ranks> join() {
    if (!started_by_mpi_launcher()) return nullptr;
    return std::make_unique<MpiRanks>();
}

}  // namespace gpurt::mpi
