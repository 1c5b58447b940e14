// The library's "mpi" backend over gpurt::mpi, run as `mpirun -n K gpurt_mpi_render_test`
// (mpi_test.sh): every rank renders the same random scene with RenderRequest{backend "mpi"};
// rank 0's film must equal the one-process CPU film bit for bit, and a failure or a cancel on
// one rank must end every rank (an error thrown on each, no hang). Exit 0 pass, 1 fail, 77
// not started by an MPI launcher.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/mpi/ranks.hpp"
#include "gpurt/render/renderer.hpp"

#include "random_scene.hpp"

#include <cstdio>
#include <numeric>
#include <string>

using namespace gpurt;

namespace {

int failures = 0;
int my_rank = 0;

void check(bool ok, const std::string& what) {
    if (ok) return;
    std::fprintf(stderr, "FAIL (rank %d): %s\n", my_rank, what.c_str());
    ++failures;
}

RenderRequest mpi_request(Ranks& ranks) {
    RenderRequest r;
    r.backend = "mpi";
    r.ranks = &ranks;
    r.rank_backend = "cpu";
    r.threads = 1;  // several ranks on two cores: every rank must still take tiles
    return r;
}

/// Renders with `request` and returns the message of the error every rank must throw.
std::string expect_error_everywhere(const Scene& s, const Camera& cam, const RenderSettings& settings,
                                    const RenderRequest& request, const char* what) {
    try {
        (void)render(s, cam, settings, request);
    } catch (const UsageError& e) { return e.what(); } catch (const std::exception& e) {
        check(false, std::string(what) + ": wrong error type: " + e.what());
        return e.what();
    }
    check(false, std::string(what) + ": no error thrown on this rank");
    return {};
}

}  // namespace

int main() {
    const std::unique_ptr<Ranks> ranks = mpi::join();
    if (!ranks) {
        std::fprintf(stderr, "SKIP: not started by an MPI launcher (run it under mpirun)\n");
        return 77;
    }
    my_rank = ranks->rank();
    const int size = ranks->size();
    const bool root = my_rank == 0;

    Scene s = test::random_scene(21, test::RandomSceneOptions{8, 8, 97, 61, 2, 4});
    build_scene_bvh(s);

    // 1. The frame over every rank equals the one-process film, bit for bit.
    {
        const RenderOutput out = render(s, s.camera, s.settings, mpi_request(*ranks));
        check(!out.cancelled, "an uncancelled render came back cancelled");
        if (root) {
            RenderRequest alone;
            alone.threads = 2;
            const RenderOutput ref = render(s, s.camera, s.settings, alone);
            check(out.film.width == 97 && out.film.height == 61, "rank 0's film has the wrong size");
            check(out.film.rgb == ref.film.rgb, "rank 0's film differs from the one-process film");
            check(out.counts.primary == 97u * 61u, "primary rays do not add up to the pixels");
            check(out.counts.total() == ref.counts.total(), "ray counts differ from the one-process render");
            const TileGrid grid(97, 61, k_cpu_tile, k_cpu_tile);
            check(static_cast<int>(out.tiles_per_worker.size()) == size, "tiles_per_worker is not one entry a rank");
            check(std::accumulate(out.tiles_per_worker.begin(), out.tiles_per_worker.end(), 0) == grid.count(),
                  "tiles per rank do not add up to the grid");
            check(out.description.rfind("mpi, " + std::to_string(size) + " ranks, tiles 32x32", 0) == 0,
                  "description: " + out.description);
        } else {
            check(out.film.rgb.empty(), "a rank other than 0 returned a film");
        }
    }

    // 2. The last rank sees another frame size: every rank throws; rank 0's error names it.
    {
        Camera cam = s.camera;
        if (my_rank == size - 1 && size > 1) cam.width += 1;
        const std::string message = expect_error_everywhere(s, cam, s.settings, mpi_request(*ranks), "other size");
        if (root && size > 1) {
            check(message.find("rank " + std::to_string(size - 1) + ": ") == 0 &&
                      message.find("different frame") != std::string::npos,
                  "rank 0's error does not name the rank and the frame: " + message);
        }
    }

    // 3. Bad settings on one rank only (caught in the render's own agreement, not before it).
    {
        RenderSettings odd = s.settings;
        if (my_rank == size - 1) odd.samples = 3;
        const std::string message = expect_error_everywhere(s, s.camera, odd, mpi_request(*ranks), "bad samples");
        check(message.find("samples per pixel") != std::string::npos, "bad samples: " + message);
    }

    // 4. The last rank cancels: every rank returns cancelled, none hangs.
    {
        RenderRequest r = mpi_request(*ranks);
        if (my_rank == size - 1) r.cancel = [] { return true; };
        const RenderOutput out = render(s, s.camera, s.settings, r);
        check(out.cancelled, "a render cancelled on rank " + std::to_string(size - 1) + " did not come back cancelled");
    }

    // 5. An unknown rank backend is a usage error on every rank.
    {
        RenderRequest r = mpi_request(*ranks);
        if (root) r.rank_backend = "tpu";
        (void)expect_error_everywhere(s, s.camera, s.settings, r, "rank backend tpu");
    }

    // Every rank's verdict: the job passes only if all passed.
    const int any_failed = ranks->agree(nullptr, failures > 0 ? 1 : 0);
    if (root) std::printf("%s: %d ranks\n", any_failed ? "FAIL" : "ok", size);
    return any_failed ? 1 : 0;
}
