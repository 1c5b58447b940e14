// Writes the scene texts of tests/unit/test_scene_file.cpp (the valid example and every
// malformed case) to files in folder argv[1], as seeds for fuzz_scene. It includes the
// test source itself, so the seeds follow the tests as they change.
#include "../tests/unit/test_scene_file.cpp"

#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: dump_unit_cases FOLDER\n";
        return 2;
    }
    const std::string dir = argv[1];
    std::ofstream(dir + "/unit_valid.txt", std::ios::binary) << k_valid;
    int n = 1;
    for (const BadScene& b : bad_scenes()) {
        std::ofstream(dir + "/unit_" + b.name + ".txt", std::ios::binary) << b.text;
        ++n;
    }
    std::cout << n << " scene texts written to " << dir << "\n";
    return 0;
}
