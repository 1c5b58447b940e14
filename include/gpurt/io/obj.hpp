#pragma once
/// \file io/obj.hpp
/// Wavefront OBJ meshes (thesis §7.2: "loading a standard 3D format") through tinyobjloader:
/// polygons are triangulated (by tinyobjloader: quads split in two, larger ones ear-clipped),
/// MTL diffuse colours (Kd) are kept per face where present — and, on request, the whole MTL
/// material (Ks, Ns, Ni, d/Tr, Tf, illum, map_Kd, and Ke: emissive faces become triangle
/// lights; docs/scene-format.md, "OBJ/MTL materials") —, and a transform (scale, then
/// rotations about x, y, z in degrees, then translation) puts the mesh into the scene. Files
/// are read by gpurt itself, bounded (docs/robustness.md). Host-only; link tinyobjloader.
#include "gpurt/area_light.hpp"
#include "gpurt/error.hpp"
#include "gpurt/io/obj_parallel.hpp"
#include "gpurt/io/parallel_for.hpp"
#include "gpurt/io/read_file.hpp"
#include "gpurt/material.hpp"
#include "gpurt/triangle.hpp"
#include "gpurt/triangle_shading.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <map>
#include <memory>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
// <tiny_obj_loader.h> comes through io/obj_parallel.hpp, once: its implementation part has no
// include guard, so a second include breaks a translation unit that defines
// TINYOBJLOADER_IMPLEMENTATION (the fuzzers compile tinyobjloader that way).

namespace gpurt {

/// Placement of a mesh in the scene: p' = R_z R_y R_x (scale ⊙ p) + position.
struct MeshTransform {
    Vec3 position{0.0f};
    Vec3 scale{1.0f};
    Vec3 rotation_deg{0.0f};  ///< about x, then y, then z, right-handed, degrees

    Vec3 apply(const Vec3& p) const { return rotate(scale * p) + position; }

    /// A normal of the mesh placed: the inverse transpose of p -> R (scale ⊙ p), that is
    /// R (n / scale), not normalized (SPEC §8.5).
    Vec3 normal(const Vec3& n) const { return rotate(n / scale); }

    /// R_z R_y R_x q.
    Vec3 rotate(Vec3 q) const {
        const float k = 3.14159265358979f / 180.0f;
        const float cx = std::cos(rotation_deg.x * k), sx = std::sin(rotation_deg.x * k);
        const float cy = std::cos(rotation_deg.y * k), sy = std::sin(rotation_deg.y * k);
        const float cz = std::cos(rotation_deg.z * k), sz = std::sin(rotation_deg.z * k);
        q = Vec3(q.x, cx * q.y - sx * q.z, sx * q.y + cx * q.z);
        q = Vec3(cy * q.x + sy * q.z, q.y, -sy * q.x + cy * q.z);
        q = Vec3(cz * q.x - sz * q.y, sz * q.x + cz * q.y, q.z);
        return q;
    }
};

struct ObjSceneMaterials;

struct ObjLoadOptions {
    std::uint32_t material = 0;   ///< 0-based scene material of every triangle
    Vec3 color{0.8f};             ///< colour of faces without an MTL material (or all, if override)
    bool override_color = false;  ///< ignore MTL colours
    MeshTransform transform;
    /// Version 1.2 (SPEC §8.5): smooth shading (the OBJ's vn where a face's three corners carry
    /// one, else normals computed from the faces around each vertex position).
    bool smooth = false;
    /// Version 1.2: the scene texture of faces whose three corners carry vt, or k_no_texture.
    std::uint32_t texture = k_no_texture;
    /// OBJ/MTL materials (docs/scene-format.md, "OBJ/MTL materials"): when set, a face with an
    /// MTL material gets that material's scene material and map_Kd texture (below), and each
    /// emissive face (Ke > 0) a triangle light appended to *emitters (none without it).
    const ObjSceneMaterials* mtl = nullptr;
    std::vector<AreaLight>* emitters = nullptr;
    std::size_t max_triangles = 1u << 24;
    ReadControl control;  ///< cancel hook, asked per MiB read, scanned and parsed
    /// When set, the path of every file load_obj opens (the OBJ, its MTL libraries) is
    /// appended: the program refuses an output that is one of its inputs (docs/cli.md).
    std::vector<std::string>* opened_files = nullptr;
};

/// Largest OBJ or MTL file load_obj reads (docs/robustness.md): the file is read into memory
/// in full, so this bounds what a hostile file can make it allocate.
constexpr std::size_t k_max_mesh_file_bytes = std::size_t(1) << 30;  ///< 1 GiB
/// Most vertices of one OBJ face: tinyobjloader ear-clips polygons in O(n^2) time or worse,
/// so one face of millions of corners would run for hours (docs/robustness.md).
constexpr std::size_t k_max_face_vertices = 1024;
/// Most materials of all the MTL libraries of one OBJ file (each costs about 1 kB).
constexpr std::size_t k_max_mesh_materials = 65536;

namespace detail {

/// Read-only stream over a string's bytes (no copy of a large OBJ text), handed out in
/// chunks of k_read_chunk_bytes: the cancel hook is asked before each, and a cancel ends
/// the stream (`cancelled` is then set; the caller throws Cancelled once the parser returns,
/// so no exception crosses tinyobjloader).
class ObjTextBuf : public std::streambuf {
public:
    ObjTextBuf(std::string& s, const ReadControl& control) : end_(&s[0] + s.size()), control_(control) {
        setg(&s[0], &s[0], &s[0]);
    }
    bool cancelled = false;

protected:
    int_type underflow() override {
        if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
        char* next = egptr();
        if (next >= end_) return traits_type::eof();
        if (control_.cancelled()) {
            cancelled = true;
            return traits_type::eof();
        }
        setg(next, next, next + std::min<std::size_t>(static_cast<std::size_t>(end_ - next), k_read_chunk_bytes));
        return traits_type::to_int_type(*gptr());
    }

private:
    char* end_;
    const ReadControl& control_;
};

/// What the scan of an OBJ text found before tinyobjloader sees it.
struct ObjScan {
    unsigned long long triangles = 0;  ///< that fan triangulation makes of the 'f' lines
    unsigned long long vertices = 0;   ///< 'v' lines
    unsigned long long widest_face = 0;
    unsigned long long widest_face_line = 0;
};

/// One line of an OBJ or MTL text, with tinyobjloader's rules: it ends at \n, \r or \r\n.
/// `for_each_text_line` calls `f(begin, end, line)` for each (begin after leading blanks),
/// refusing a line longer than k_max_line_bytes or one holding a NUL byte (tinyobjloader
/// would end the line there, cutting a file name short), and asking the cancel hook per MiB.
template <class F>
void for_each_text_line(std::string& text, const std::string& path, const char* what, const ReadControl& control,
                        F&& f) {
    const std::size_t n = text.size();
    std::size_t i = 0, checked = 0;
    unsigned long long line = 0;
    while (i < n) {
        ++line;
        if (i - checked >= k_read_chunk_bytes) {
            control.check();
            checked = i;
        }
        std::size_t e = i;
        while (e < n && text[e] != '\n' && text[e] != '\r') ++e;
        if (e - i > k_max_line_bytes)
            GPURT_THROW(InputError, path, static_cast<int>(line),
                        "line is longer than the limit of " + std::to_string(k_max_line_bytes) + " bytes");
        if (e > i && std::memchr(&text[i], '\0', e - i) != nullptr)
            GPURT_THROW(InputError, path, static_cast<int>(line),
                        std::string("line holds a NUL byte: an ") + what + " is text, and a NUL would cut it short");
        std::size_t b = i;
        while (b < e && (text[b] == ' ' || text[b] == '\t')) ++b;
        f(b, e, line);
        i = e;
        if (i < n && text[i] == '\r' && i + 1 < n && text[i + 1] == '\n') ++i;
        ++i;
    }
}

/// Checks one index of face corner `corner` (the token as written): a non-zero decimal
/// integer, positive from 1 up to `defined` (the count of such elements before this line),
/// or negative down to -`defined`. tinyobjloader reads indices with atoi (so 4294967299 is 3
/// and 1e3 is 1) and drops a face with a bad corner: the scan refuses them on their line.
inline void obj_check_index(std::string_view part, std::string_view corner, unsigned long long defined,
                            const char* noun, const char* nouns, const std::string& path, unsigned long long line) {
    const auto fail = [&](const std::string& why) {
        GPURT_THROW(InputError, path, static_cast<int>(line), "face corner '" + show_text(corner) + "': " + why);
    };
    std::size_t i = 0;
    const bool negative = !part.empty() && part[0] == '-';
    if (negative) ++i;
    if (i == part.size())
        fail(std::string("the ") + noun + " index is missing (corners are v, v/vt, v//vn or v/vt/vn)");
    unsigned long long v = 0;
    for (; i < part.size(); ++i) {
        if (part[i] < '0' || part[i] > '9')
            fail(std::string("the ") + noun + " index '" + show_text(part) +
                 "' is not an integer (corners are v, v/vt, v//vn or v/vt/vn, each a non-zero integer)");
        if (v < (1ULL << 50)) v = v * 10 + static_cast<unsigned>(part[i] - '0');
    }
    if (v == 0) fail(std::string(noun) + " index 0: OBJ indices start at 1 (negative ones count back from the last)");
    if (v > defined)
        fail(std::string(noun) + " index " + show_text(part) + " is out of range: " + std::to_string(defined) + " " +
             (defined == 1 ? noun : nouns) + " defined before this line" +
             (negative ? " (a negative index counts back from the last)" : ""));
}

/// Scans the text with tinyobjloader's line rules (lines end at \n or \r; leading spaces and
/// tabs), before it allocates anything, for the bounds load_obj checks, and refuses every
/// face corner that is not a valid index (obj_check_index). It also turns the lines gpurt
/// never uses and tinyobjloader handles unsafely into comments: 't' (tags: each line may
/// make it allocate ~300 kB, whatever its length), 'vw' (vertex weights: a float-to-int
/// conversion without a range check, undefined behaviour found by fuzz_obj), and 'p' and
/// 'l' (points and lines: about 25 bytes of memory per byte of text).
inline ObjScan obj_scan(std::string& text, const std::string& path = "mesh", const ReadControl& control = {}) {
    ObjScan r;
    unsigned long long texcoords = 0, normals = 0;
    const auto blank = [](char c) { return c == ' ' || c == '\t'; };
    for_each_text_line(text, path, "OBJ file", control, [&](std::size_t b, std::size_t e, unsigned long long line) {
        const auto at = [&](std::size_t k) { return b + k < e ? text[b + k] : '\0'; };
        const char c0 = at(0), c1 = at(1), c2 = at(2);
        if ((c0 == 't' || c0 == 'p' || c0 == 'l') && blank(c1)) {
            text[b] = '#';
        } else if (c0 == 'v' && blank(c1)) {
            ++r.vertices;
        } else if (c0 == 'v' && c1 == 'w' && blank(c2)) {
            text[b] = '#';
        } else if (c0 == 'v' && c1 == 't' && blank(c2)) {
            ++texcoords;
        } else if (c0 == 'v' && c1 == 'n' && blank(c2)) {
            ++normals;
        } else if (c0 == 'f' && blank(c1)) {
            unsigned long long tokens = 0;
            std::size_t i = b + 1;
            while (i < e) {
                while (i < e && blank(text[i])) ++i;
                if (i == e) break;
                const std::size_t s = i;
                while (i < e && !blank(text[i])) ++i;
                ++tokens;
                const std::string_view corner(&text[s], i - s);
                std::string_view parts[3];
                std::size_t count = 0, from = 0;
                while (true) {
                    const std::size_t slash = corner.find('/', from);
                    const std::string_view part =
                        corner.substr(from, slash == std::string_view::npos ? slash : slash - from);
                    if (count < 3) parts[count] = part;
                    ++count;
                    if (slash == std::string_view::npos) break;
                    from = slash + 1;
                }
                if (count > 3)
                    GPURT_THROW(InputError, path, static_cast<int>(line),
                                "face corner '" + show_text(corner) +
                                    "' has more than 3 indices (corners are v, v/vt, v//vn or v/vt/vn)");
                obj_check_index(parts[0], corner, r.vertices, "vertex", "vertices", path, line);
                if (count >= 2 && !(count == 3 && parts[1].empty()))
                    obj_check_index(parts[1], corner, texcoords, "texture coordinate", "texture coordinates", path,
                                    line);
                if (count == 3) obj_check_index(parts[2], corner, normals, "normal", "normals", path, line);
            }
            if (tokens >= 3) r.triangles += tokens - 2;
            if (tokens > r.widest_face) {
                r.widest_face = tokens;
                r.widest_face_line = line;
            }
        }
    });
    return r;
}

/// What mtl_scan learns of one material (`newmtl`) that tinyobjloader does not say.
struct MtlScanMaterial {
    bool has_tf = false;                 ///< a `Tf` line (tinyobjloader's default is 0 0 0)
    unsigned long long map_kd_line = 0;  ///< line of its `map_Kd`, 0 for none
};

/// Checks the values of one MTL line `key v...` (the text after the key, `rest`), on its
/// line: each value a decimal number (digits, sign, point, exponent: no inf, nan or hex, which
/// tinyobjloader would read differently), finite, and in the key's range (docs/scene-format.md,
/// "OBJ/MTL materials"): colours Kd, Ks, Ke, Tf 1 to 3 values >= 0; Ns >= 0; Ni >= 0; d and
/// Tr in [0, 1]; illum an integer 0..10.
inline void mtl_check_values(std::string_view key, std::string_view rest, const std::string& path,
                             unsigned long long line) {
    const auto fail = [&](const std::string& why) {
        GPURT_THROW(InputError, path, static_cast<int>(std::min<unsigned long long>(line, 1u << 30)),
                    "MTL " + std::string(key) + ": " + why);
    };
    const bool colour = key == "Kd" || key == "Ks" || key == "Ke" || key == "Tf";
    const std::size_t most = colour ? 3 : 1;
    std::size_t count = 0, i = 0;
    while (true) {
        while (i < rest.size() && (rest[i] == ' ' || rest[i] == '\t')) ++i;
        if (i == rest.size() || rest[i] == '#') break;
        std::size_t e = i;
        while (e < rest.size() && rest[e] != ' ' && rest[e] != '\t') ++e;
        const std::string token(rest.substr(i, e - i));
        i = e;
        if (++count > most)
            fail(std::string("has more than ") + (most == 3 ? "3 values (r g b)" : "one value") + ", got '" +
                 show_text(rest) + "'");
        bool plain = true;
        for (char ch : token)
            if (!((ch >= '0' && ch <= '9') || ch == '+' || ch == '-' || ch == '.' || ch == 'e' || ch == 'E'))
                plain = false;
        char* end = nullptr;
        errno = 0;
        const double v = plain ? std::strtod(token.c_str(), &end) : 0.0;
        if (!plain || end != token.c_str() + token.size())
            fail("'" + show_text(token) + "' is not a number" +
                 (colour ? " (spectral and xyz colours are not read: give r g b)" : ""));
        if (!std::isfinite(v) || errno == ERANGE || std::fabs(v) > 3.0e38)
            fail("'" + show_text(token) + "' is out of the range of a float");
        if (key == "illum") {
            if (v != std::floor(v) || v < 0.0 || v > 10.0) fail("must be an integer 0..10, got " + show_text(token));
        } else if ((key == "d" || key == "Tr") && (v < 0.0 || v > 1.0)) {
            fail("must be in [0, 1], got " + show_text(token));
        } else if (v < 0.0) {
            fail("must be >= 0, got " + show_text(token));
        }
    }
    if (count == 0) fail("has no value");
}

/// The MTL counterpart of obj_scan: returns what it learns of each `newmtl` in order, checks
/// the values of the keys gpurt reads (mtl_check_values, FILE:LINE errors), and turns every
/// line but `newmtl`, `Kd`, `Ks`, `Ns`, `Ni`, `d`, `Tr`, `Tf`, `Ke`, `illum` and `map_Kd` (all
/// gpurt reads of a material) into a comment, so that unknown keys (kept by tinyobjloader in
/// a map, about 20 bytes of memory per byte of text) and the other textures cost nothing.
/// Keys before the first `newmtl` are checked too (tinyobjloader drops them).
///
/// The result has one entry per material LoadMtl makes, with its rules: a `newmtl` line hands
/// on the material before it when that has a name (the first, before any `newmtl`, has none),
/// and the last material is always handed on.
inline std::vector<MtlScanMaterial> mtl_scan(std::string& text, const std::string& path, const ReadControl& control) {
    std::vector<MtlScanMaterial> out;
    MtlScanMaterial cur;
    bool named = false;
    const auto blank = [](char c) { return c == ' ' || c == '\t'; };
    for_each_text_line(text, path, "MTL file", control, [&](std::size_t b, std::size_t e, unsigned long long line) {
        if (b == e || text[b] == '#') return;
        std::size_t k = b;
        while (k < e && !blank(text[k])) ++k;
        const std::string_view key(&text[b], k - b);
        if (k == e) {  // a key alone on its line: tinyobjloader ignores it
            text[b] = '#';
            return;
        }
        if (key == "newmtl") {
            if (named) out.push_back(cur);
            cur = MtlScanMaterial{};
            named = e > k + 1;  // LoadMtl names it by the text after "newmtl" and one blank
        } else if (key == "map_Kd") {
            std::size_t n = k;
            while (n < e && blank(text[n])) ++n;
            if (n == e)
                GPURT_THROW(InputError, path, static_cast<int>(std::min<unsigned long long>(line, 1u << 30)),
                            "MTL map_Kd: names no texture file");
            cur.map_kd_line = line;
        } else if (key == "Kd" || key == "Ks" || key == "Ke" || key == "Tf" || key == "Ns" || key == "Ni" ||
                   key == "d" || key == "Tr" || key == "illum") {
            mtl_check_values(key, std::string_view(&text[k], e - k), path, line);
            if (key == "Tf") cur.has_tf = true;
        } else {
            text[b] = '#';
        }
    });
    out.push_back(cur);
    return out;
}

/// A UTF-8 byte-order mark at the start becomes three spaces (tinyobjloader skips leading
/// blanks; no copy of the text); UTF-16 is refused (check_text_encoding).
inline void obj_prepare_text(std::string& text, const std::string& path, const char* what) {
    check_text_encoding(text, path, what);
    if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.replace(0, 3, "   ");
}

/// A material library as parsed: tinyobjloader's materials and what mtl_scan learnt of each.
struct MtlLibrary {
    std::vector<tinyobj::material_t> materials;
    std::vector<MtlScanMaterial> scan;  ///< one per material, in the same order
};

/// Parsed material libraries by file identity, so that a library named through several
/// spellings (a.mtl, ./a.mtl, x/../a.mtl), or by several OBJ files, is read once.
using MtlCache = std::map<FileId, std::shared_ptr<const MtlLibrary>>;

/// tinyobjloader's material reader, made safe for files from anywhere: an `mtllib` name is
/// read only from the OBJ file's folder, by InputFile (bounded, regular files only; a
/// FIFO or /dev/zero named there is an error, not a hang). A missing library is a warning,
/// as in tinyobjloader: the faces keep the default colour.
class ObjMaterialReader : public tinyobj::MaterialReader {
public:
    ObjMaterialReader(std::string folder, MtlCache& cache, const ReadControl& control,
                      std::vector<std::string>* opened = nullptr)
        : folder_(std::move(folder)), cache_(cache), control_(control), opened_(opened) {}
    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* map, std::string* warn, std::string* err) override {
        const std::string path = folder_ + name;
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0 && errno == ENOENT) {
            if (warn) *warn += "material library " + path + " not found\n";
            return false;
        }
        InputFile file(path, InputSpec{"material library", k_max_mesh_file_bytes, "material library file", true});
        if (opened_) opened_->push_back(path);
        const FileId id = file.id();
        for (const FileId& seen : seen_)
            if (seen == id) return true;  // this OBJ named it before: its materials are in
        seen_.push_back(id);
        auto it = cache_.find(id);
        if (it == cache_.end()) {
            std::string text = file.read_all(control_);
            obj_prepare_text(text, path, "material library");
            auto parsed = std::make_shared<MtlLibrary>();
            parsed->scan = mtl_scan(text, path, control_);
            if (materials_ + parsed->scan.size() > k_max_mesh_materials + 1)
                GPURT_THROW(
                    InputError, path, 0,
                    "material libraries define more than " + std::to_string(k_max_mesh_materials) + " materials");
            std::map<std::string, int> names;
            ObjTextBuf buf(text, control_);
            std::istream in(&buf);
            tinyobj::LoadMtl(&names, &parsed->materials, &in, warn, err);
            if (buf.cancelled) GPURT_THROW(Cancelled, "reading the input was cancelled");
            // mtl_scan follows LoadMtl's rules; kept equal in any case, or map_Kd lines would
            // name the wrong materials.
            parsed->scan.resize(parsed->materials.size());
            it = cache_.emplace(id, std::move(parsed)).first;
        }
        const MtlLibrary& add = *it->second;
        materials_ += add.materials.size();
        if (materials_ > k_max_mesh_materials)
            GPURT_THROW(InputError, path, 0,
                        "material libraries define more than " + std::to_string(k_max_mesh_materials) + " materials");
        for (std::size_t k = 0; k < add.materials.size(); ++k) {
            const tinyobj::material_t& m = add.materials[k];
            map->insert({m.name, static_cast<int>(materials->size())});  // the first definition wins, as in LoadMtl
            materials->push_back(m);
            scan_.push_back(add.scan[k]);
            library_.push_back(path);
        }
        return true;
    }

    /// What mtl_scan learnt of each material handed to tinyobjloader, in its order.
    const std::vector<MtlScanMaterial>& scan() const { return scan_; }
    /// The library (path) each material came from, in the same order.
    const std::vector<std::string>& library() const { return library_; }

private:
    std::string folder_;
    MtlCache& cache_;
    const ReadControl& control_;
    std::vector<std::string>* opened_;
    std::vector<FileId> seen_;   ///< libraries this OBJ file named so far
    std::size_t materials_ = 0;  ///< over every library this OBJ file names
    std::vector<MtlScanMaterial> scan_;
    std::vector<std::string> library_;
};

inline const InputSpec& obj_spec() {
    static const InputSpec spec{"mesh", k_max_mesh_file_bytes, "mesh file", true};
    return spec;
}

}  // namespace detail

/// An OBJ file as parsed, before it is placed in a scene: what a scene that places one file
/// many times keeps once.
struct ObjMesh {
    struct Face {
        std::uint32_t v[3];     ///< 0-based indices into positions
        std::int32_t material;  ///< index into diffuse, -1 for none
        std::int32_t n[3];      ///< 0-based indices into normals, -1 where the corner has no vn
        std::int32_t t[3];      ///< 0-based indices into texcoords, -1 where the corner has no vt
    };
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;      ///< vn
    std::vector<float> texcoords;   ///< vt: u, v pairs
    std::vector<Face> faces;        ///< triangles, in file order
    /// An MTL material as read (docs/scene-format.md, "OBJ/MTL materials", maps it).
    struct Material {
        std::string name;
        Vec3 diffuse{0.0f};       ///< Kd
        Vec3 specular{0.0f};      ///< Ks
        float shininess = 1.0f;   ///< Ns
        float ior = 1.0f;         ///< Ni
        float dissolve = 1.0f;    ///< d, or 1 − Tr (d wins)
        Vec3 transmission{1.0f};  ///< Tf (1 1 1 where not given)
        Vec3 emission{0.0f};      ///< Ke
        int illum = 0;
        std::string texture;                  ///< map_Kd as a path (the library's folder prepended), "" for none
        std::string library;                  ///< the MTL file it came from
        unsigned long long texture_line = 0;  ///< line of map_Kd in `library`
    };
    std::vector<Material> materials;  ///< indexed by Face::material
};

/// Most emissive triangles of one scene: each is a triangle light of
/// k_triangle_light_side² samples, shaded at every hit (docs/scene-format.md).
constexpr std::size_t k_max_triangle_lights = 1024;

/// The scene material of each MTL material of a mesh, and its texture (map_Kd), as
/// add_mtl_materials makes them: what ObjLoadOptions::mtl points at.
struct ObjSceneMaterials {
    std::vector<std::uint32_t> material;  ///< per ObjMesh::materials entry
    std::vector<std::uint32_t> texture;   ///< per entry: a scene texture, or k_no_texture
};

/// The Whitted material of MTL material `o` (docs/scene-format.md, "OBJ/MTL materials"):
/// specular = mean of Ks (at most 1), shininess = Ns, refraction = Ni (0 reads as 1),
/// transparency = 1 − d, reflection = specular for illum 3..9 (ray-traced reflection) and 0
/// otherwise, Fresnel for illum 5 and 7, absorption = −ln(Tf) per channel (Tf clamped to
/// [1e-4, 1]: what one unit of length inside lets through), emission = Ke.
inline Material mtl_material(const ObjMesh::Material& o) {
    Material m{1.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    m.specular = std::min(1.0f, (o.specular.x + o.specular.y + o.specular.z) / 3.0f);
    m.shininess = o.shininess;
    m.refraction = o.ior > 0.0f ? o.ior : 1.0f;
    m.transparency = std::min(1.0f, std::max(0.0f, 1.0f - o.dissolve));
    m.reflection = o.illum >= 3 && o.illum <= 9 ? m.specular : 0.0f;
    if (o.illum == 5 || o.illum == 7) m.flags |= k_material_fresnel;
    const auto sigma = [](float tf) { return -std::log(std::min(1.0f, std::max(1e-4f, tf))); };
    m.absorption = Vec3(sigma(o.transmission.x), sigma(o.transmission.y), sigma(o.transmission.z));
    m.emission = o.emission;
    return m;
}

/// Appends the Whitted material of every MTL material of `mesh` to `materials` (their scene
/// indices numbered from `first_index`) and returns where each went; `texture(o)` gives the
/// scene texture of a material whose `texture` (map_Kd) is not empty (it loads the file, or
/// throws). Materials that no face uses are appended too (a mesh is placed from one parse).
template <class TextureLoader>
ObjSceneMaterials add_mtl_materials(const ObjMesh& mesh, std::vector<Material>& materials, std::uint32_t first_index,
                                    TextureLoader&& texture) {
    ObjSceneMaterials out;
    for (const ObjMesh::Material& o : mesh.materials) {
        out.material.push_back(first_index + static_cast<std::uint32_t>(out.material.size()));
        materials.push_back(mtl_material(o));
        out.texture.push_back(o.texture.empty() ? k_no_texture : texture(o));
    }
    return out;
}

/// Parses the OBJ file opened as `file` (named `path`): the pre-scan, its bounds (at most
/// `max_triangles`, 3 × that many vertices, faces of at most k_max_face_vertices corners),
/// then tinyobjloader. `mtl_cache` keeps the material libraries read. Throws InputError,
/// IoError (an MTL library the OS refuses) or Cancelled.
inline ObjMesh parse_obj_file(InputFile& file, const std::string& path, std::size_t max_triangles,
                              const ReadControl& control, detail::MtlCache& mtl_cache,
                              std::vector<std::string>* opened_files = nullptr) {
    if (opened_files) opened_files->push_back(path);
    std::string text = file.read_all(control);
    detail::obj_prepare_text(text, path, "mesh");
    const std::size_t slash = path.find_last_of('/');
    const std::string obj_folder = slash == std::string::npos ? std::string("./") : path.substr(0, slash + 1);
    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    // On every core where it can (io/obj_parallel.hpp); else the scan and tinyobjloader, with
    // a reader of its own (the first one has counted the libraries it read).
    std::vector<std::string> parallel_opened;
    auto material_reader = std::make_unique<detail::ObjMaterialReader>(obj_folder, mtl_cache, control,
                                                                        opened_files ? &parallel_opened : nullptr);
    bool parsed = detail::obj_parse_parallel(text, max_triangles, k_max_face_vertices, k_max_line_bytes, control,
                                             material_reader.get(), &attrib, &shapes, &materials, &warn, &err);
    if (parsed && opened_files) opened_files->insert(opened_files->end(), parallel_opened.begin(), parallel_opened.end());
    if (!parsed) {
        attrib = tinyobj::attrib_t();
        shapes.clear();
        materials.clear();
        warn.clear();
        err.clear();
        const detail::ObjScan scan = detail::obj_scan(text, path, control);
        if (scan.triangles > max_triangles)
            GPURT_THROW(InputError, path, 0,
                        "mesh has more than " + std::to_string(max_triangles) + " triangles (its faces make " +
                            std::to_string(scan.triangles) + ")");
        if ((scan.vertices + 2) / 3 > max_triangles)  // more than 3 × max_triangles, without overflow
            GPURT_THROW(InputError, path, 0,
                        "mesh has " + std::to_string(scan.vertices) +
                            " vertices, more than 3 per triangle of the limit of " + std::to_string(max_triangles) +
                            " triangles");
        if (scan.widest_face > k_max_face_vertices)
            GPURT_THROW(InputError, path,
                        static_cast<int>(std::min<unsigned long long>(scan.widest_face_line, 1u << 30)),
                        "face has " + std::to_string(scan.widest_face) + " vertices, more than the limit of " +
                            std::to_string(k_max_face_vertices));
        material_reader = std::make_unique<detail::ObjMaterialReader>(obj_folder, mtl_cache, control, opened_files);
        detail::ObjTextBuf buf(text, control);
        std::istream in(&buf);
        parsed = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, material_reader.get(),
                                  /*triangulate=*/true, /*default_vcols_fallback=*/false);
        if (buf.cancelled) GPURT_THROW(Cancelled, "reading the input was cancelled");
    }
    std::string().swap(text);  // the text is no longer needed: free it before the triangles
    if (!parsed) {
        std::string why = err;
        while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
        GPURT_THROW(InputError, path, 0, "cannot read mesh: " + (why.empty() ? std::string("parse error") : why));
    }
    control.check();
    ObjMesh mesh;
    const std::size_t vertex_count = attrib.vertices.size() / 3;
    mesh.positions.reserve(vertex_count);
    for (std::size_t i = 0; i < vertex_count; ++i)
        mesh.positions.emplace_back(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
    tinyobj::attrib_t().vertices.swap(attrib.vertices);
    const std::size_t normal_count = attrib.normals.size() / 3;
    mesh.normals.reserve(normal_count);
    for (std::size_t i = 0; i < normal_count; ++i)
        mesh.normals.emplace_back(attrib.normals[3 * i], attrib.normals[3 * i + 1], attrib.normals[3 * i + 2]);
    tinyobj::attrib_t().normals.swap(attrib.normals);
    const std::size_t texcoord_count = attrib.texcoords.size() / 2;
    mesh.texcoords.assign(attrib.texcoords.begin(), attrib.texcoords.begin() + 2 * texcoord_count);
    tinyobj::attrib_t().texcoords.swap(attrib.texcoords);
    for (std::size_t k = 0; k < materials.size(); ++k) {
        const tinyobj::material_t& m = materials[k];
        ObjMesh::Material o;
        o.name = m.name;
        o.diffuse = Vec3(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
        o.specular = Vec3(m.specular[0], m.specular[1], m.specular[2]);
        o.shininess = m.shininess;
        o.ior = m.ior;
        o.dissolve = m.dissolve;
        o.emission = Vec3(m.emission[0], m.emission[1], m.emission[2]);
        o.illum = m.illum;
        if (k < material_reader->scan().size()) {
            const detail::MtlScanMaterial& scan_info = material_reader->scan()[k];
            o.library = material_reader->library()[k];
            if (scan_info.has_tf) o.transmission = Vec3(m.transmittance[0], m.transmittance[1], m.transmittance[2]);
            if (scan_info.map_kd_line != 0 && !m.diffuse_texname.empty()) {
                std::string name = m.diffuse_texname;
                while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
                std::replace(name.begin(), name.end(), '\\', '/');  // written on Windows
                const std::size_t cut = o.library.find_last_of('/');
                const std::string folder = cut == std::string::npos ? std::string() : o.library.substr(0, cut + 1);
                o.texture = !name.empty() && name[0] == '/' ? name : folder + name;
                o.texture_line = scan_info.map_kd_line;
            }
        }
        mesh.materials.push_back(std::move(o));
    }
    for (const tinyobj::shape_t& shape : shapes) {
        const tinyobj::mesh_t& m = shape.mesh;
        std::size_t offset = 0;
        for (std::size_t f = 0; f < m.num_face_vertices.size(); ++f) {
            const std::size_t fv = m.num_face_vertices[f];
            if (fv == 3) {
                ObjMesh::Face face{};
                for (int k = 0; k < 3; ++k) {
                    const int idx = m.indices[offset + k].vertex_index;
                    // The scan refused every bad index; this is the last line of defence.
                    if (idx < 0 || static_cast<std::size_t>(idx) >= vertex_count)
                        GPURT_THROW(InputError, path, 0,
                                    "face " + std::to_string(f + 1) + " of shape '" + shape.name +
                                        "' has a vertex index out of range");
                    face.v[k] = static_cast<std::uint32_t>(idx);
                    // tinyobjloader triangulates polygons with all three indices of each
                    // corner, so vn and vt follow the same triangles as the positions.
                    const int ni = m.indices[offset + k].normal_index;
                    const int ti = m.indices[offset + k].texcoord_index;
                    face.n[k] = ni >= 0 && static_cast<std::size_t>(ni) < normal_count ? ni : -1;
                    face.t[k] = ti >= 0 && static_cast<std::size_t>(ti) < texcoord_count ? ti : -1;
                }
                const int mat = f < m.material_ids.size() ? m.material_ids[f] : -1;
                face.material = mat >= 0 && static_cast<std::size_t>(mat) < materials.size() ? mat : -1;
                if (face.material >= 0) {
                    // tinyobjloader takes "Kd 1e999 0 0" (infinity) or "Kd 1 -1 0" as they come (seen
                    // writing fuzz_mtl's invariant); the scene reader refuses such colours, so this does.
                    const Vec3& c = mesh.materials[static_cast<std::size_t>(face.material)].diffuse;
                    if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z) && c.x >= 0.0f &&
                          c.y >= 0.0f && c.z >= 0.0f))
                        GPURT_THROW(InputError, path, 0,
                                    "material '" + detail::show_text(materials[face.material].name) +
                                        "' has a diffuse colour (Kd) that is not finite and >= 0: " +
                                        std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z));
                }
                mesh.faces.push_back(face);
            }
            offset += fv;
        }
    }
    return mesh;
}

/// The triangles of `mesh` placed by `opt` (transform, material, colours): faces with a
/// zero-area triangle are dropped (they can never be hit; SPEC §2). Throws InputError
/// naming `path` for no triangles or more than opt.max_triangles, Cancelled on cancel.
///
/// With opt.smooth or a texture (version 1.2, SPEC §8.5) the triangles that get vertex normals
/// or texture coordinates also get a TriangleShading record, appended to `*shading`
/// (required then); a triangle's `shading` is `shading_base` + 1 + its record's index in
/// `*shading`: pass 0 when `shading` is the scene's own triangle_shading (its earlier records
/// are counted by the index already), or the number of records that will precede a separate
/// vector appended to the scene's later. Smooth
/// normals: a face whose three corners carry a usable vn (finite, non-zero once placed) uses
/// them, transformed by the inverse transpose of the placement (MeshTransform::normal) and
/// normalized; the other faces use, per corner, normalize(sum of (B-A)x(C-A) of the placed
/// (world-space) triangles that share the corner's vertex position index), falling back to
/// the face's own normal where that sum is zero. Without smooth and texture no record is made
/// (every `shading` is 0, as in version 1.1).
inline std::vector<Triangle> place_obj_mesh(const ObjMesh& mesh, const ObjLoadOptions& opt, const std::string& path,
                                            std::vector<TriangleShading>* shading = nullptr,
                                            std::size_t shading_base = 0) {
    std::vector<Triangle> out;
    out.reserve(std::min(mesh.faces.size(), opt.max_triangles + 1));
    // A face's texture: the mesh's own (SPEC §8.5) wins over its material's map_Kd.
    const auto face_texture = [&](const ObjMesh::Face& f) {
        if (opt.texture != k_no_texture) return opt.texture;
        if (opt.mtl && f.material >= 0) return opt.mtl->texture[static_cast<std::size_t>(f.material)];
        return k_no_texture;
    };
    bool textured = opt.texture != k_no_texture;
    if (opt.mtl)
        for (std::uint32_t t : opt.mtl->texture) textured = textured || t != k_no_texture;
    const bool records = (opt.smooth || textured) && shading != nullptr;
    std::vector<const ObjMesh::Face*> kept;  // the face of each triangle of `out` (records only)
    std::size_t n = 0;
    for (const ObjMesh::Face& face : mesh.faces) {
        if ((++n & 0xFFFFF) == 0) opt.control.check();
        Vec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = opt.transform.apply(mesh.positions[face.v[k]]);
        Vec3 color = opt.color;
        if (!opt.override_color && face.material >= 0)
            color = mesh.materials[static_cast<std::size_t>(face.material)].diffuse;
        const float area2 = glm::length(glm::cross(v[1] - v[0], v[2] - v[0]));
        if (area2 > 0.0f && std::isfinite(area2)) {
            Triangle t{};
            t.a = v[0];
            t.b = v[1];
            t.c = v[2];
            t.color = color;
            t.material = opt.material;
            if (opt.mtl && face.material >= 0) {
                const auto k = static_cast<std::size_t>(face.material);
                t.material = opt.mtl->material[k];
                const Vec3& ke = mesh.materials[k].emission;
                if (opt.emitters && (ke.x > 0.0f || ke.y > 0.0f || ke.z > 0.0f)) {
                    if (opt.emitters->size() >= k_max_triangle_lights)
                        GPURT_THROW(InputError, path, 0,
                                    "more than " + std::to_string(k_max_triangle_lights) +
                                        " emissive triangles (faces of a material with Ke > 0; each is a light)");
                    opt.emitters->push_back(triangle_light(t.a, t.b, t.c, ke));
                }
            }
            out.push_back(t);
            if (records) kept.push_back(&face);
            if (out.size() > opt.max_triangles)
                GPURT_THROW(InputError, path, 0,
                            "mesh has more than " + std::to_string(opt.max_triangles) + " triangles");
        }
    }
    if (out.empty()) GPURT_THROW(InputError, path, 0, "mesh has no triangles");
    if (!records) return out;

    // Placed vn of each face corner where the face's three corners carry a usable one.
    const auto face_normals = [&](const ObjMesh::Face& f, Vec3 (&nv)[3]) {
        if (f.n[0] < 0 || f.n[1] < 0 || f.n[2] < 0) return false;
        for (int k = 0; k < 3; ++k) {
            const Vec3 w = opt.transform.normal(mesh.normals[static_cast<std::size_t>(f.n[k])]);
            const double x = w.x, y = w.y, z = w.z;
            const double len = std::sqrt(x * x + y * y + z * z);
            if (!(len > 0.0) || !std::isfinite(len)) return false;
            nv[k] = Vec3(static_cast<float>(x / len), static_cast<float>(y / len), static_cast<float>(z / len));
        }
        return true;
    };
    // Computed vertex normals (world space, summed in double), only when some face needs them.
    std::vector<double> sums;
    if (opt.smooth) {
        bool need = false;
        for (const ObjMesh::Face* f : kept) {
            Vec3 nv[3];
            if (!face_normals(*f, nv)) {
                need = true;
                break;
            }
        }
        if (need) {
            sums.assign(3 * mesh.positions.size(), 0.0);
            for (std::size_t i = 0; i < out.size(); ++i) {
                const Triangle& t = out[i];
                const Vec3 c = glm::cross(t.b - t.a, t.c - t.a);
                for (int k = 0; k < 3; ++k) {
                    const std::size_t p = 3 * static_cast<std::size_t>(kept[i]->v[k]);
                    sums[p] += c.x;
                    sums[p + 1] += c.y;
                    sums[p + 2] += c.z;
                }
            }
        }
    }
    // Triangle i's record: its corner normals (smooth) and texture coordinates.
    const auto record = [&](std::size_t i) {
        const ObjMesh::Face& f = *kept[i];
        TriangleShading s{};
        s.texture = k_no_texture;
        if (opt.smooth) {
            Vec3 nv[3];
            if (!face_normals(f, nv)) {
                const Triangle& t = out[i];
                const Vec3 own = glm::normalize(glm::cross(t.b - t.a, t.c - t.a));
                for (int k = 0; k < 3; ++k) {
                    const std::size_t p = 3 * static_cast<std::size_t>(f.v[k]);
                    const double x = sums[p], y = sums[p + 1], z = sums[p + 2];
                    const double len = std::sqrt(x * x + y * y + z * z);
                    nv[k] = len > 0.0 && std::isfinite(len) ? Vec3(static_cast<float>(x / len),
                                                                   static_cast<float>(y / len),
                                                                   static_cast<float>(z / len))
                                                            : own;
                }
            }
            s.na = nv[0];
            s.nb = nv[1];
            s.nc = nv[2];
            s.flags |= k_shade_normals;
        }
        const std::uint32_t texture = face_texture(f);
        if (texture != k_no_texture && f.t[0] >= 0 && f.t[1] >= 0 && f.t[2] >= 0) {
            float* uv[3][2] = {{&s.ua, &s.va}, {&s.ub, &s.vb}, {&s.uc, &s.vc}};
            for (int k = 0; k < 3; ++k) {
                *uv[k][0] = mesh.texcoords[2 * static_cast<std::size_t>(f.t[k])];
                *uv[k][1] = mesh.texcoords[2 * static_cast<std::size_t>(f.t[k]) + 1];
                if (!std::isfinite(*uv[k][0]) || !std::isfinite(*uv[k][1]))
                    GPURT_THROW(InputError, path, 0,
                                "texture coordinate (vt) " + std::to_string(f.t[k] + 1) + " is not finite");
            }
            s.flags |= k_shade_uv;
            s.texture = texture;
        }
        return s;
    };
    if (opt.smooth) {
        // Every triangle gets a record (k_shade_normals), in triangle order: the records are
        // made on every core (io/parallel_for.hpp; the first error in triangle order is the
        // one reported), each at its own place, the same as one thread makes them.
        opt.control.check();
        const std::size_t first = shading->size();
        shading->resize(first + out.size());
        detail::parallel_for(out.size(), std::size_t(1) << 14, [&](std::size_t, std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i < end; ++i) {
                (*shading)[first + i] = record(i);
                out[i].shading = static_cast<std::uint32_t>(shading_base + first + i + 1);
            }
        });
        opt.control.check();
        return out;
    }
    for (std::size_t i = 0; i < out.size(); ++i) {
        if ((i & 0xFFFFF) == 0xFFFFF) opt.control.check();
        const TriangleShading s = record(i);
        if (s.flags == 0) continue;
        shading->push_back(s);
        out[i].shading = static_cast<std::uint32_t>(shading_base + shading->size());
    }
    return out;
}

/// Loads the triangles of OBJ file `path`. Throws IoError when the OS refuses the file (or
/// an MTL library it names: missing, unreadable), InputError naming the file for what
/// gpurt refuses (a directory or other non-regular file, larger than k_max_mesh_file_bytes,
/// UTF-16, a NUL byte, a line over k_max_line_bytes, a face corner that is not a valid
/// index — on its line —, a parse error, no triangles, more than opt.max_triangles faces,
/// more than 3 × opt.max_triangles vertices or a face of more than k_max_face_vertices —
/// all counted before parsing — or MTL libraries of more than k_max_mesh_materials), and
/// Cancelled when opt.control says stop. Faces with a zero-area triangle are dropped.
/// With `shading`, smooth or textured faces also get their TriangleShading records, appended
/// there and numbered from `shading_base` (place_obj_mesh).
inline std::vector<Triangle> load_obj(const std::string& path, const ObjLoadOptions& opt = {},
                                      std::vector<TriangleShading>* shading = nullptr, std::size_t shading_base = 0) {
    InputFile file(path, detail::obj_spec());
    detail::MtlCache mtl_cache;
    const ObjMesh mesh = parse_obj_file(file, path, opt.max_triangles, opt.control, mtl_cache, opt.opened_files);
    return place_obj_mesh(mesh, opt, path, shading, shading_base);
}

}  // namespace gpurt
