// The parallel OBJ reader (io/obj_parallel.hpp) against tinyobjloader's LoadObj, its oracle:
// random numbers in every spelling the number reader handles, random OBJ texts (vertices,
// normals, texture coordinates, triangles and quads in every corner form, negative indices,
// materials switched by usemtl, groups, comments, every line ending) cut into many bands,
// every mesh of ../shared/meshes (skipped where the folder is absent), and the texts it
// must hand to the serial path.
#include "gpurt/io/obj.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <dirent.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

using namespace gpurt;

namespace {

const ReadControl k_no_cancel;  // the material reader keeps a reference to it

struct Parsed {
    bool ok = false;
    std::vector<float> v, vn, vt;
    std::vector<int> corners;    ///< vertex, normal, texcoord index of each triangle corner
    std::vector<int> materials;  ///< of each triangle
    std::vector<std::string> material_names;
};

Parsed flatten(bool ok, const tinyobj::attrib_t& a, const std::vector<tinyobj::shape_t>& shapes,
               const std::vector<tinyobj::material_t>& materials) {
    Parsed p;
    p.ok = ok;
    p.v = a.vertices;
    p.vn = a.normals;
    p.vt = a.texcoords;
    for (const tinyobj::shape_t& s : shapes) {
        for (const tinyobj::index_t& i : s.mesh.indices) {
            p.corners.push_back(i.vertex_index);
            p.corners.push_back(i.normal_index);
            p.corners.push_back(i.texcoord_index);
        }
        for (unsigned n : s.mesh.num_face_vertices) EXPECT_EQ(n, 3u);
        p.materials.insert(p.materials.end(), s.mesh.material_ids.begin(), s.mesh.material_ids.end());
    }
    for (const tinyobj::material_t& m : materials) p.material_names.push_back(m.name);
    return p;
}

// tinyobjloader as io/obj.hpp calls it, through the same material reader.
Parsed reference(const std::string& text, const std::string& folder) {
    detail::MtlCache cache;
    detail::ObjMaterialReader reader(folder, cache, k_no_cancel);
    tinyobj::attrib_t a;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    std::istringstream in(text);
    const bool ok = tinyobj::LoadObj(&a, &shapes, &materials, &warn, &err, &in, &reader, true, false);
    return flatten(ok, a, shapes, materials);
}

Parsed parallel(const std::string& text, const std::string& folder, std::size_t band_bytes, unsigned bands) {
    detail::MtlCache cache;
    detail::ObjMaterialReader reader(folder, cache, k_no_cancel);
    tinyobj::attrib_t a;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    const bool ok = detail::obj_parse_parallel(text, 1u << 24, k_max_face_vertices, k_max_line_bytes, {}, &reader, &a,
                                               &shapes, &materials, &warn, &err, band_bytes, bands);
    return flatten(ok, a, shapes, materials);
}

void expect_same(const Parsed& want, const Parsed& got, const std::string& what) {
    ASSERT_TRUE(want.ok) << what;
    ASSERT_TRUE(got.ok) << what << ": the parallel reader handed it back";
    ASSERT_EQ(want.v.size(), got.v.size()) << what;
    for (std::size_t i = 0; i < want.v.size(); ++i) {
        // Bit for bit, NaN included (both read the same way or neither does).
        ASSERT_EQ(std::memcmp(&want.v[i], &got.v[i], sizeof(float)), 0)
            << what << ": position value " << i << ": " << want.v[i] << " against " << got.v[i];
    }
    // Compared as bytes (NaN included); memcmp only of non-empty arrays (data() may be null).
    const auto same_bytes = [](const std::vector<float>& a, const std::vector<float>& b) {
        return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    };
    EXPECT_EQ(want.vn.size(), got.vn.size()) << what;
    EXPECT_TRUE(same_bytes(want.vn, got.vn)) << what;
    EXPECT_EQ(want.vt.size(), got.vt.size()) << what;
    EXPECT_TRUE(same_bytes(want.vt, got.vt)) << what;
    EXPECT_EQ(want.corners, got.corners) << what;
    EXPECT_EQ(want.materials, got.materials) << what;
    EXPECT_EQ(want.material_names, got.material_names) << what;
}

struct TempFolder {
    std::string path;
    TempFolder() {
        char buf[] = "/tmp/gpurt-objpar-XXXXXX";
        path = mkdtemp(buf);
    }
    ~TempFolder() {
        if (DIR* d = opendir(path.c_str())) {
            while (dirent* e = readdir(d)) {
                const std::string n = e->d_name;
                if (n != "." && n != "..") std::remove((path + "/" + n).c_str());
            }
            closedir(d);
        }
        rmdir(path.c_str());
    }
    std::string file(const std::string& name, const std::string& text) const {
        std::ofstream(path + "/" + name, std::ios::binary) << text;
        return path + "/";
    }
};

// A number in one of the spellings LoadObj's reader meets: signs, leading dots, long
// fractions (beyond its table of eight powers), exponents large and small, empty exponents,
// junk after the number, and no number at all.
std::string random_number(std::mt19937& rng) {
    const auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    const auto digits = [&](int n) {
        std::string s;
        for (int i = 0; i < n; ++i) s += static_cast<char>('0' + pick(10));
        return s;
    };
    std::string s;
    switch (pick(4)) {
        case 0: s += '-'; break;
        case 1: s += '+'; break;
        default: break;
    }
    const int shape = pick(10);
    if (shape == 0) return s + "." + digits(pick(12));
    if (shape == 1) return s + std::string("abc").substr(0, 1 + pick(3));
    s += digits(1 + pick(6));
    if (pick(3) != 0) s += "." + digits(pick(14));
    if (pick(4) == 0) {
        s += pick(2) ? 'e' : 'E';
        switch (pick(5)) {
            case 0: s += '-'; break;
            case 1: s += '+'; break;
            case 2: return s;  // an empty exponent
            default: break;
        }
        s += digits(pick(4) == 0 ? 0 : 1 + pick(3));
    }
    if (pick(8) == 0) s += std::string(",x/").substr(static_cast<std::size_t>(pick(3)), 1) + digits(2);
    return s;
}

const char* random_blank(std::mt19937& rng) {
    static const char* blanks[] = {" ", " ", "\t", "  ", " \t "};
    return blanks[rng() % 5];
}

const char* random_eol(std::mt19937& rng) {
    static const char* eols[] = {"\n", "\n", "\n", "\r\n", "\r"};
    return eols[rng() % 5];
}

// A valid OBJ text (every index in range), with materials from lib.mtl where `materials`.
std::string random_obj(std::mt19937& rng, int lines, bool materials) {
    const auto pick = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    std::string t;
    int v = 0, vn = 0, vt = 0;
    if (materials && pick(4) != 0) t += std::string("mtllib lib.mtl") + random_eol(rng);
    const auto index = [&](int n) {
        const int i = 1 + pick(n);
        return std::to_string(pick(3) == 0 ? i - n - 1 : i);  // negative: counts back from the last
    };
    for (int l = 0; l < lines; ++l) {
        if (pick(6) == 0) t += random_blank(rng);  // leading blanks
        const int kind = pick(20);
        if (kind < 6 || v < 3) {
            t += "v";
            t += random_blank(rng);
            const int n = 2 + pick(3);  // 2 (z defaults), 3, or 4 (w ignored) numbers
            for (int k = 0; k < n; ++k) t += (k ? random_blank(rng) : "") + random_number(rng);
            ++v;
        } else if (kind < 8) {
            t += "vn ";
            for (int k = 0; k < 3; ++k) t += (k ? " " : "") + random_number(rng);
            ++vn;
        } else if (kind < 10) {
            t += "vt ";
            for (int k = 0; k < 2 + pick(2); ++k) t += (k ? " " : "") + random_number(rng);
            ++vt;
        } else if (kind < 16) {
            t += "f";
            const int corners = pick(8) == 0 ? 1 + pick(2) : 3 + pick(2);  // some degenerate faces
            const int form = pick(4);                                       // one form per face
            for (int c = 0; c < corners; ++c) {
                t += random_blank(rng);
                t += index(v);
                if (form == 1 && vt > 0) t += "/" + index(vt);
                if (form == 2 && vn > 0) t += "//" + index(vn);
                if (form == 3 && vt > 0 && vn > 0) t += "/" + index(vt) + "/" + index(vn);
            }
            if (pick(5) == 0) t += random_blank(rng);  // trailing blanks
        } else if (kind == 16 && materials) {
            static const char* names[] = {"red", "green", "missing", "red"};
            t += std::string("usemtl ") + names[pick(4)];
        } else if (kind == 17) {
            t += pick(2) ? "g part" + std::to_string(pick(3)) : "o thing";
        } else if (kind == 18) {
            t += pick(2) ? "# a comment f 1 2 3" : "s 1";
        }  // else a blank line
        t += random_eol(rng);
    }
    return t;
}

const char* k_mtl = "newmtl red\nKd 1 0 0\nnewmtl green\nKd 0 1 0\n";

}  // namespace

TEST(ObjParallel, NumbersReadAsTinyobjloaderReadsThem) {
    std::mt19937 rng(12345);
    std::string text;
    for (int i = 0; i < 6000; ++i) {
        text += "v";
        for (int k = 0; k < 3; ++k) text += " " + random_number(rng);
        text += "\n";
    }
    text += "f 1 2 3\n";
    expect_same(reference(text, "./"), parallel(text, "./", 1 << 12, 8), "random numbers");
    // A few spelled out: no digits after the sign, a lone dot, exponents at the edges.
    const std::string edge =
        "v - + .\nv 1e 1e+ 1e-\nv .e5 -.5e-3 +1.e2\nv 1e308 1e-320 123456789012345678901234567890\n"
        "v 0.123456789012 99999999999e-10 1E2147483647\nv 5e2147483648 1,5 0x10\nf 1 2 3\n";
    expect_same(reference(edge, "./"), parallel(edge, "./", 16, 4), "edge numbers");
}

TEST(ObjParallel, RandomTextsInManyBandsMatchTinyobjloader) {
    TempFolder dir;
    const std::string folder = dir.file("lib.mtl", k_mtl);
    std::mt19937 rng(777);
    for (int round = 0; round < 60; ++round) {
        const bool materials = round % 2 == 0;
        const std::string text = random_obj(rng, 50 + static_cast<int>(rng() % 400), materials);
        const Parsed want = reference(text, folder);
        for (const unsigned bands : {1u, 3u, 16u}) {
            const std::string what = "round " + std::to_string(round) + ", " + std::to_string(bands) + " bands";
            expect_same(want, parallel(text, folder, 64, bands), what);
            if (HasFatalFailure()) {
                std::fprintf(stderr, "--- the text:\n%s\n---\n", text.c_str());
                return;
            }
        }
    }
}

// usemtl before the mtllib that defines its name finds nothing, as in LoadObj; a name
// defined twice keeps the first definition; the material carries over the band edges.
TEST(ObjParallel, MaterialLookupsFollowTheFileOrder) {
    TempFolder dir;
    const std::string folder = dir.file("lib.mtl", std::string(k_mtl) + "newmtl red\nKd 0 0 1\n");
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\nmtllib lib.mtl\nf 1 2 3\nusemtl red\n";
    for (int i = 0; i < 50; ++i) text += "f 1 2 3\n";
    text += "usemtl green\nf 3 2 1\nusemtl nothing\nf 1 2 3\n";
    const Parsed want = reference(text, folder);
    expect_same(want, parallel(text, folder, 32, 8), "material order");
    ASSERT_EQ(want.materials.size(), 54u);
    EXPECT_EQ(want.materials[0], -1);
    EXPECT_EQ(want.materials[1], -1);
    EXPECT_EQ(want.materials[2], 0);
    EXPECT_EQ(want.materials[52], 1);
    EXPECT_EQ(want.materials[53], -1);
}

// What only the serial path takes: the parallel reader hands it back untouched.
TEST(ObjParallel, TextsForTheSerialPathAreHandedBack) {
    const std::string base = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 2 2 0\n";
    const char* serial[] = {
        "f 1 2 3 4 5\n",           // five corners: LoadObj ear-clips it
        "f 1 2 6\n",               // out of range
        "f 1 2 -6\n",              // out of range, counting back
        "f 0 1 2\n",               // index 0
        "f 1/ 2 3\n",              // a missing texture coordinate index
        "f 1/1 2 3\n",             // no vt defined
        "f 1//1 2 3\n",            // no vn defined
        "f 1/2/3/4 2 3\n",         // four indices in a corner
        "f 1.5 2 3\n",             // not an integer
        "f 1 2 99999999999999999999\n",
    };
    for (const char* f : serial) {
        tinyobj::attrib_t a;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> materials;
        detail::MtlCache cache;
        detail::ObjMaterialReader reader("./", cache, k_no_cancel);
        EXPECT_FALSE(detail::obj_parse_parallel(base + f, 1u << 24, k_max_face_vertices, k_max_line_bytes, {}, &reader,
                                                &a, &shapes, &materials, nullptr, nullptr, 8, 4))
            << f;
        EXPECT_TRUE(a.vertices.empty()) << f;
    }
    std::string nul = base + "f 1 2 3\n";
    nul[2] = '\0';
    std::string long_line = base + "v " + std::string(k_max_line_bytes, '1') + "\n";
    for (const std::string& t : {nul, long_line}) {
        tinyobj::attrib_t a;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> materials;
        detail::MtlCache cache;
        detail::ObjMaterialReader reader("./", cache, k_no_cancel);
        EXPECT_FALSE(detail::obj_parse_parallel(t, 1u << 24, k_max_face_vertices, k_max_line_bytes, {}, &reader, &a,
                                                &shapes, &materials, nullptr, nullptr));
    }
    // Bounds: more triangles than allowed go to the serial path, which names the limit.
    tinyobj::attrib_t a;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    detail::MtlCache cache;
    detail::ObjMaterialReader reader("./", cache, k_no_cancel);
    EXPECT_FALSE(detail::obj_parse_parallel(base + "f 1 2 3\nf 1 2 4\n", 1, k_max_face_vertices, k_max_line_bytes, {},
                                            &reader, &a, &shapes, &materials, nullptr, nullptr));
}

// Under an address-space limit (RLIMIT_AS) the file goes to the serial path: threads would
// reserve stacks and malloc arenas that a limit sized by the input cannot pay for
// (docs/robustness.md). A soft limit of 2^62 bytes is finite and takes nothing away.
TEST(ObjParallel, AnAddressSpaceLimitSendsTheFileToTheSerialPath) {
    struct rlimit old_limit {};
    ASSERT_EQ(::getrlimit(RLIMIT_AS, &old_limit), 0);
    if (old_limit.rlim_cur != RLIM_INFINITY || old_limit.rlim_max != RLIM_INFINITY)
        GTEST_SKIP() << "the test runs under an address-space limit already";
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 100000; ++i) text += "f 1 2 3\n";
    const auto parse = [&] {
        tinyobj::attrib_t a;
        std::vector<tinyobj::shape_t> shapes;
        std::vector<tinyobj::material_t> materials;
        detail::MtlCache cache;
        detail::ObjMaterialReader reader("./", cache, k_no_cancel);
        return detail::obj_parse_parallel(text, 1u << 24, k_max_face_vertices, k_max_line_bytes, {}, &reader, &a,
                                          &shapes, &materials, nullptr, nullptr);
    };
    EXPECT_TRUE(parse());
    struct rlimit limited = old_limit;
    limited.rlim_cur = rlim_t(1) << 62;
    ASSERT_EQ(::setrlimit(RLIMIT_AS, &limited), 0);
    const bool parallel = parse();
    ASSERT_EQ(::setrlimit(RLIMIT_AS, &old_limit), 0);
    EXPECT_FALSE(parallel);
}

// The serial path's errors still name their lines: a bad corner found by the bands is
// reported by the scan, as before.
TEST(ObjParallel, ErrorsStillNameTheirLine) {
    TempFolder dir;
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 2000; ++i) text += "f 1 2 3\n";
    text += "f 1 2 7\n";
    dir.file("bad.obj", text);
    try {
        load_obj(dir.path + "/bad.obj", ObjLoadOptions{});
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.obj:2004"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
    }
}

// Smooth shading's records are made on every core (place_obj_mesh): a grid of 2 × 150 × 150
// triangles (several bands of the parallel loop) without vn gets one record per triangle, in
// triangle order (triangle i's index i + 1), each corner's normal the normalized sum of its
// faces' cross products, summed here in double in face order as the one-thread code does.
TEST(ObjParallel, SmoothRecordsOnEveryCoreAreTheOneThreadRecords) {
    TempFolder dir;
    const int n = 150;
    std::string text;
    std::vector<Vec3> v;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float x = i * 0.1f, y = j * 0.1f, z = std::sin(x) * std::cos(y);
            v.emplace_back(x, y, z);
            text += "v " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
        }
    std::vector<std::array<int, 3>> faces;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            faces.push_back({a, b, d});
            faces.push_back({a, d, c});
        }
    for (const auto& f : faces)
        text +=
            "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
    dir.file("grid.obj", text);
    ObjLoadOptions opt;
    opt.smooth = true;
    std::vector<TriangleShading> shading;  // to go after 3 records of the scene's (shading_base)
    const std::vector<Triangle> tris = load_obj(dir.path + "/grid.obj", opt, &shading, 3);
    ASSERT_EQ(tris.size(), faces.size());
    ASSERT_EQ(shading.size(), faces.size());
    // Vertex positions as read (the file's decimal text), to sum the cross products from.
    std::vector<double> sums(3 * v.size(), 0.0);
    for (std::size_t t = 0; t < tris.size(); ++t) {
        const Vec3 c = glm::cross(tris[t].b - tris[t].a, tris[t].c - tris[t].a);
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) sums[3 * static_cast<std::size_t>(faces[t][k]) + a] += c[a];
    }
    std::size_t wrong = 0;
    for (std::size_t t = 0; t < tris.size(); ++t) {
        if (tris[t].shading != 3 + t + 1) {
            ++wrong;
            continue;
        }
        const TriangleShading& s = shading[t];
        const Vec3* got[3] = {&s.na, &s.nb, &s.nc};
        for (int k = 0; k < 3; ++k) {
            const double* p = &sums[3 * static_cast<std::size_t>(faces[t][k])];
            const double len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            const Vec3 want(static_cast<float>(p[0] / len), static_cast<float>(p[1] / len),
                            static_cast<float>(p[2] / len));
            wrong += !(*got[k] == want) || !(s.flags & k_shade_normals);
        }
    }
    EXPECT_EQ(wrong, 0u);
}

TEST(ObjParallel, EveryMeshOfTheSharedFolderMatchesTinyobjloader) {
    const std::string root = GPURT_MESH_DIR;
    std::vector<std::string> files;
    for (const std::string sub : {"", "/cornell"}) {
        DIR* d = opendir((root + sub).c_str());
        if (!d) continue;
        while (dirent* e = readdir(d)) {
            const std::string n = e->d_name;
            if (n.size() > 4 && n.compare(n.size() - 4, 4, ".obj") == 0) files.push_back(root + sub + "/" + n);
        }
        closedir(d);
    }
    if (files.empty()) GTEST_SKIP() << root << " is absent (docs/design.md: meshes that are not in the repository)";
    for (const std::string& rel : files) {
        const std::string& path = rel;
        std::ifstream in(path, std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        std::string text = ss.str();
        detail::obj_prepare_text(text, path, "mesh");
        const std::string folder = path.substr(0, path.find_last_of('/') + 1);
        const Parsed want = reference(text, folder);
        expect_same(want, parallel(text, folder, std::size_t(1) << 16, 16), rel);
        std::printf("%s: %zu vertices, %zu triangles, %zu materials: same\n", rel.c_str(), want.v.size() / 3,
                    want.materials.size(), want.material_names.size());
    }
}
