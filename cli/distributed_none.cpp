// cli/distributed.hpp in a build without MPI: gpurt always renders alone.
#include "distributed.hpp"

#include <cstdio>
#include <cstdlib>

namespace gpurt::cli {

std::unique_ptr<World> join_world() {
    const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
    if (!size) size = std::getenv("PMI_SIZE");
    if (size && std::atoi(size) > 1) {
        std::fprintf(stderr,
                     "gpurt: warning: started by an MPI launcher, but this gpurt was built without MPI "
                     "(GPURT_ENABLE_MPI); every rank renders the whole frame alone\n");
    }
    return nullptr;
}

}  // namespace gpurt::cli
