// load_gltf: the load time of one mesh as OBJ and as glTF 2.0 (issue 14's performance item):
// the OBJ through load_obj, as `gpurt render model.obj` reads it (smooth: normals computed),
// then the same triangles written by tinygltf's writer as a .glb (positions and uint32
// indices, no normals, as the OBJ has none) and read back through load_gltf, as
// `gpurt render model.glb` reads it (normals computed too). Each load is timed whole (file
// read, parse, placement, normals), median and minimum of N runs; both must give the same
// triangles. With --copies K (K > 1) the mesh is first repeated K times side by side (the
// dragon's 871,414 triangles twice make 1.74 million) and written as an OBJ too, so that both
// files hold the same K copies.
//   load_gltf MESH.obj [RUNS] [--copies K] [--keep FILE.glb]   (5 runs; the files go to /tmp)
#include "gpurt/io/gltf.hpp"
#include "gpurt/io/obj.hpp"

#include "bench_util.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

using namespace gpurt;
using namespace gpurt::bench;

namespace {

/// The OBJ's faces as one indexed glTF primitive (positions deduplicated as the OBJ has them).
tinygltf::Model to_gltf(const ObjMesh& mesh) {
    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "gpurt bench/load_gltf.cpp";
    tinygltf::Buffer buf;
    const std::size_t pos_bytes = mesh.positions.size() * 12, idx_bytes = mesh.faces.size() * 12;
    buf.data.resize(pos_bytes + idx_bytes);
    Vec3 lo(infinity_f()), hi(-infinity_f());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        std::memcpy(buf.data.data() + 12 * i, &mesh.positions[i], 12);
        lo = min_v(lo, mesh.positions[i]);
        hi = max_v(hi, mesh.positions[i]);
    }
    for (std::size_t f = 0; f < mesh.faces.size(); ++f)
        std::memcpy(buf.data.data() + pos_bytes + 12 * f, mesh.faces[f].v, 12);
    m.buffers.push_back(std::move(buf));
    tinygltf::BufferView pv, iv;
    pv.buffer = iv.buffer = 0;
    pv.byteLength = pos_bytes;
    pv.target = TINYGLTF_TARGET_ARRAY_BUFFER;
    iv.byteOffset = pos_bytes;
    iv.byteLength = idx_bytes;
    iv.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    m.bufferViews = {pv, iv};
    tinygltf::Accessor pa, ia;
    pa.bufferView = 0;
    pa.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    pa.type = TINYGLTF_TYPE_VEC3;
    pa.count = mesh.positions.size();
    pa.minValues = {lo.x, lo.y, lo.z};
    pa.maxValues = {hi.x, hi.y, hi.z};
    ia.bufferView = 1;
    ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    ia.type = TINYGLTF_TYPE_SCALAR;
    ia.count = 3 * mesh.faces.size();
    m.accessors = {pa, ia};
    tinygltf::Primitive p;
    p.attributes["POSITION"] = 0;
    p.indices = 1;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh gm;
    gm.primitives.push_back(p);
    m.meshes.push_back(gm);
    tinygltf::Node node;
    node.mesh = 0;
    m.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes = {0};
    m.scenes.push_back(scene);
    m.defaultScene = 0;
    return m;
}

struct Timing {
    double median_ms, min_ms, cpu_median_ms;  ///< wall clock, and the process's CPU time
};

double cpu_ms() {
    timespec t{};
    ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

/// Both loaders run on one thread: on a shared machine their CPU time is the steadier figure.
template <class F>
Timing time_runs(int runs, F&& f) {
    std::vector<double> ms, cpu;
    for (int k = 0; k < runs; ++k) {
        const double t0 = now_ms(), c0 = cpu_ms();
        f();
        ms.push_back(now_ms() - t0);
        cpu.push_back(cpu_ms() - c0);
    }
    return {median(ms), *std::min_element(ms.begin(), ms.end()), median(cpu)};
}

/// `mesh` repeated `copies` times, each copy moved along x by 1.1 × the mesh's width.
ObjMesh repeated(const ObjMesh& mesh, int copies) {
    Vec3 lo(infinity_f()), hi(-infinity_f());
    for (const Vec3& p : mesh.positions) lo = min_v(lo, p), hi = max_v(hi, p);
    ObjMesh out;
    for (int k = 0; k < copies; ++k) {
        const auto base = static_cast<std::uint32_t>(out.positions.size());
        const Vec3 shift(1.1f * (hi.x - lo.x) * static_cast<float>(k), 0.0f, 0.0f);
        for (const Vec3& p : mesh.positions) out.positions.push_back(p + shift);
        for (ObjMesh::Face f : mesh.faces) {
            for (std::uint32_t& v : f.v) v += base;
            out.faces.push_back(f);
        }
    }
    return out;
}

void write_obj(const ObjMesh& mesh, const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) GPURT_THROW(IoError, "cannot write " + path);
    for (const Vec3& p : mesh.positions) std::fprintf(f, "v %.9g %.9g %.9g\n", p.x, p.y, p.z);
    for (const ObjMesh::Face& t : mesh.faces) std::fprintf(f, "f %u %u %u\n", t.v[0] + 1, t.v[1] + 1, t.v[2] + 1);
    if (std::fclose(f) != 0) GPURT_THROW(IoError, "cannot write " + path);
}

long long file_bytes(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : -1;
}

}  // namespace

int main(int argc, char** argv) try {
    std::string obj, keep;
    int runs = 5, copies = 1;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--keep") == 0 && i + 1 < argc) keep = argv[++i];
        else if (std::strcmp(argv[i], "--copies") == 0 && i + 1 < argc) copies = std::max(1, std::atoi(argv[++i]));
        else if (obj.empty()) obj = argv[i];
        else runs = std::max(1, std::atoi(argv[i]));
    }
    if (obj.empty()) {
        std::fprintf(stderr, "usage: load_gltf MESH.obj [RUNS] [--copies K] [--keep FILE.glb]\n");
        return 2;
    }
    const std::string glb = keep.empty() ? "/tmp/gpurt_load_gltf_" + std::to_string(::getpid()) + ".glb" : keep;
    ObjMesh mesh;
    {
        InputFile file(obj, detail::obj_spec());
        detail::MtlCache cache;
        mesh = parse_obj_file(file, obj, k_max_objects, {}, cache);
    }
    std::string made_obj;
    if (copies > 1) {
        mesh = repeated(mesh, copies);
        made_obj = "/tmp/gpurt_load_gltf_" + std::to_string(::getpid()) + ".obj";
        write_obj(mesh, made_obj);
        obj = made_obj;
    }
    {
        tinygltf::Model model = to_gltf(mesh);
        tinygltf::TinyGLTF writer;
        if (!writer.WriteGltfSceneToFile(&model, glb, false, true, false, true))
            GPURT_THROW(IoError, "cannot write " + glb);
    }
    const long long obj_bytes = file_bytes(obj), glb_bytes = file_bytes(glb);
    mesh = ObjMesh{};

    ObjLoadOptions oopt;
    oopt.smooth = true;
    oopt.max_triangles = k_max_objects;
    std::vector<Triangle> obj_tris;
    std::vector<TriangleShading> obj_shading;
    const Timing t_obj = time_runs(runs, [&] {
        obj_shading.clear();
        obj_tris = load_obj(obj, oopt, &obj_shading, 0);
    });

    GltfLoadOptions gopt;
    gopt.max_triangles = k_max_objects;
    GltfModel gltf;
    const Timing t_gltf = time_runs(runs, [&] { gltf = load_gltf(glb, gopt); });
    if (keep.empty()) ::unlink(glb.c_str());
    if (!made_obj.empty()) ::unlink(made_obj.c_str());

    std::size_t differ = obj_tris.size() == gltf.triangles.size() ? 0 : 1;
    for (std::size_t i = 0; differ == 0 && i < obj_tris.size(); ++i)
        if (!(obj_tris[i].a == gltf.triangles[i].a && obj_tris[i].b == gltf.triangles[i].b &&
              obj_tris[i].c == gltf.triangles[i].c)) {
            std::fprintf(stderr, "load_gltf: triangle %zu differs\n", i);
            differ = 1;
        }
    if (obj_tris.size() != gltf.triangles.size())
        std::fprintf(stderr, "load_gltf: %zu OBJ triangles, %zu glTF triangles\n", obj_tris.size(),
                     gltf.triangles.size());
    const bool same = differ == 0;
    std::printf("load_gltf %s: %zu triangles, %d runs, %d hardware threads\n", obj.c_str(), obj_tris.size(), runs,
                hardware_threads());
    std::printf("%-6s %12s %10s %10s %14s\n", "format", "bytes", "median_ms", "min_ms", "cpu_median_ms");
    std::printf("%-6s %12lld %10.1f %10.1f %14.1f\n", "obj", obj_bytes, t_obj.median_ms, t_obj.min_ms,
                t_obj.cpu_median_ms);
    std::printf("%-6s %12lld %10.1f %10.1f %14.1f\n", "glb", glb_bytes, t_gltf.median_ms, t_gltf.min_ms,
                t_gltf.cpu_median_ms);
    std::printf("glb/obj median time: %.3f (CPU time %.3f); the same triangles: %s\n",
                t_gltf.median_ms / t_obj.median_ms, t_gltf.cpu_median_ms / t_obj.cpu_median_ms, same ? "yes" : "NO");
    return same ? 0 : 1;
} catch (const std::exception& e) {
    std::fprintf(stderr, "load_gltf: %s\n", e.what());
    return 1;
}
