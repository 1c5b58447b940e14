# filled in by the CLI work; see cli/backend.hpp and cli/bench.hpp for the seams
