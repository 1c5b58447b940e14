#pragma once
/// \file independent_whitted.hpp
/// Test-only, deliberately separate implementation of SPEC §1–§5 and §8 (scene file versions
/// 1.0, 1.1 and 1.2), written from the spec text (and docs/scene-format.md for the 1.1 <Mesh>
/// keys) alone and sharing no code with include/gpurt: its own minimal scene-file and OBJ
/// reading, double precision throughout, the sphere test of §2.2.2, Möller–Trumbore for
/// triangles, the camera of §3 / §8.0, the shading of §4 and a plain recursive ray tree (§5),
/// with samples per pixel (§8.1), background (§8.2), area lights (§8.3), checker (§8.4), smooth
/// normals and image textures (§8.5), Fresnel, absorption and filtered shadows (§8.6). The golden
/// tests use it to check pixels of the committed reference images, which are otherwise only
/// captured from the code under test, and the 1.2 tests compare gpurt's renders of random
/// scenes with it.
///
/// The reader here is lenient (it assumes a well-formed file: the strict reader is tested
/// elsewhere). Image textures are decoded by a function the including program installs with
/// independent::image_decoder() (the tests use stb_image), so that this header needs nothing
/// but the standard library.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace independent {

struct V3 {
    double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 mul(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double len(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 unit(V3 a) { return (1.0 / len(a)) * a; }

// ---------------------------------------------------------------------------------------------
// SPEC §8.1's fixed random numbers (uint32 arithmetic, wrapping).

inline std::uint32_t hash32(std::uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

/// rnd(i, j, s, d) of SPEC §8.1 under `seed`, in [0, 1) (exact in double).
inline double rnd(std::uint32_t seed, std::uint32_t i, std::uint32_t j, std::uint32_t s, std::uint32_t d) {
    const std::uint32_t h = hash32(hash32(hash32(hash32(hash32(seed) ^ i) ^ j) ^ s) ^ d);
    return static_cast<double>(h >> 8) / 16777216.0;
}

// ---------------------------------------------------------------------------------------------
// SPEC §8.6's Fresnel (Schlick) and §8.5's texture lookup, as free functions the unit tests reach.

/// F of SPEC §8.6 for a ray going from index n1 into n2, c = −(n·D) (clamped to [0, 1] here).
inline double fresnel_schlick(double n1, double n2, double c) {
    c = std::min(1.0, std::max(0.0, c));
    const double r0 = ((n1 - n2) / (n1 + n2)) * ((n1 - n2) / (n1 + n2));
    double cp = c;
    if (n1 > n2) {
        const double k = 1.0 - (n1 / n2) * (n1 / n2) * (1.0 - c * c);
        if (k < 0) return 1.0;  // total internal reflection
        cp = std::sqrt(k);
    }
    return r0 + (1.0 - r0) * std::pow(1.0 - cp, 5.0);
}

/// sRGB byte to linear (SPEC §8.5).
inline double srgb_to_linear(unsigned char byte) {
    const double c = byte / 255.0;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

/// A decoded texture: linear texels, row 0 at the top.
struct Texture {
    int width = 0, height = 0;
    std::vector<V3> texels;
    V3 texel(long long x, long long y) const {
        const long long w = width, h = height;
        x = ((x % w) + w) % w;
        y = ((y % h) + h) % h;
        return texels[static_cast<std::size_t>(y * w + x)];
    }
    /// Bilinear lookup of SPEC §8.5 at (u, v), repeating.
    V3 at(double u, double v) const {
        const double x = u * width - 0.5, y = (1.0 - v) * height - 0.5;
        const double x0 = std::floor(x), y0 = std::floor(y);
        const double fx = x - x0, fy = y - y0;
        const long long ix = static_cast<long long>(x0), iy = static_cast<long long>(y0);
        return ((1 - fx) * (1 - fy)) * texel(ix, iy) + (fx * (1 - fy)) * texel(ix + 1, iy) +
               ((1 - fx) * fy) * texel(ix, iy + 1) + (fx * fy) * texel(ix + 1, iy + 1);
    }
    static Texture from_srgb_bytes(int w, int h, const std::vector<unsigned char>& rgb) {
        Texture t;
        t.width = w;
        t.height = h;
        t.texels.resize(static_cast<std::size_t>(w) * h);
        for (std::size_t k = 0; k < t.texels.size(); ++k)
            t.texels[k] = {srgb_to_linear(rgb[3 * k]), srgb_to_linear(rgb[3 * k + 1]), srgb_to_linear(rgb[3 * k + 2])};
        return t;
    }
};

/// Decodes an 8-bit image file to RGB bytes (row 0 at the top; alpha dropped); false if it cannot.
using ImageDecoder = std::function<bool(const std::string& path, int& width, int& height, std::vector<unsigned char>& rgb)>;
/// The decoder textures are read with; empty until a program installs one.
inline ImageDecoder& image_decoder() {
    static ImageDecoder decoder;
    return decoder;
}

// ---------------------------------------------------------------------------------------------
// The world.

struct Mat {
    double shininess = 0, specular = 0, reflection = 0, ior = 1, transparency = 0;
    bool has_checker = false;
    V3 checker{};
    double checker_size = 1;
    bool fresnel = false;
    V3 absorption{};
    V3 emission{};  // MTL Ke (docs/rendering.md): seen on the front of what has it
};
struct Ball {
    V3 center;
    double radius;
    V3 color;
    int mat;  // 0-based
};
struct Tri {
    V3 a, b, c;
    V3 color;
    int mat;  // 0-based
    bool has_normals = false;  // na, nb, nc: unit shading normals at a, b, c (SPEC §8.5)
    V3 na{}, nb{}, nc{};
    bool has_uv = false;  // texture coordinates at a, b, c
    double ua = 0, va = 0, ub = 0, vb = 0, uc = 0, vc = 0;
    int texture = -1;  // index into World::textures, or -1
};
struct Lamp {
    V3 pos, color;
};
/// docs/scene-format.md, <SpotLight>: a point light times t², t = clamp((cos θ − cos outer) /
/// (cos inner − cos outer), 0, 1), θ the angle between the axis and the way to the point; a
/// hard edge (1 inside, 0 outside) when the angles are equal.
struct SpotLamp {
    V3 pos, axis, color;  // axis unit
    double outer_deg = 45, inner_deg = 45;
};
/// <DirectionalLight>: light travelling along unit `dir`, from infinitely far.
struct SunLamp {
    V3 dir, color;
};
/// SPEC §8.3: shades as n1·n2 point lights of color/(n1·n2).
struct AreaLamp {
    V3 corner, edge1, edge2, color;
    int n1 = 1, n2 = 1;
    bool jitter = false;
};
/// An emissive OBJ face (docs/rendering.md, "Emission and triangle lights"): radiance ke,
/// front where (b − a) × (c − a) points; shades as the centroids of the n² small triangles
/// that cutting each edge in n makes.
struct TriLamp {
    V3 a, b, c, ke;
};
struct Eye {
    V3 pos, d, u, r;  // unit vectors
    double zoom;
    int width, height;
};

struct World {
    Eye eye{};
    int depth = 0;
    int samples = 1;  // k², SPEC §8.1
    bool jitter = false;
    std::uint32_t seed = 0;
    V3 background{};
    bool filtered_shadows = false;  // SPEC §8.6
    std::vector<Ball> balls;
    std::vector<Tri> tris;
    std::vector<Mat> mats;
    std::vector<Lamp> lamps;
    std::vector<AreaLamp> area_lamps;
    std::vector<SpotLamp> spot_lamps;
    std::vector<SunLamp> sun_lamps;
    std::vector<TriLamp> tri_lamps;
    std::vector<Mat> mtl_mats;  // `mtl: on` materials, appended to mats after the file's own
    std::vector<Texture> textures;
    double eps = 0;  // 1e-4 × diagonal of the primitives' bounding box (SPEC §2)
};

namespace detail {
inline std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}
/// Collapses runs of blanks to one space (multi-word keys such as `up  direction`).
inline std::string squeeze(const std::string& s) {
    std::string out;
    bool blank = false;
    for (char c : trim(s)) {
        if (c == ' ' || c == '\t') {
            blank = true;
            continue;
        }
        if (blank && !out.empty()) out += ' ';
        blank = false;
        out += c;
    }
    return out;
}
inline std::vector<double> numbers(const std::string& v) {
    std::vector<double> out;
    std::string cur;
    for (char ch : v + ",") {
        if (ch == ',' || ch == ';') {
            out.push_back(std::stod(trim(cur)));
            cur.clear();
        } else {
            cur += ch;
        }
    }
    return out;
}
inline V3 v3(const std::vector<double>& n, std::size_t i = 0) { return {n.at(i), n.at(i + 1), n.at(i + 2)}; }
inline double deg(double a) { return a * 3.14159265358979323846 / 180.0; }

/// The mesh transform of docs/scene-format.md: p' = Rz·Ry·Rx·(scale ⊙ p) + position.
struct Placement {
    V3 scale{1, 1, 1}, rot{0, 0, 0}, pos{0, 0, 0};
    V3 rotate(V3 p) const {
        const double cx = std::cos(deg(rot.x)), sx = std::sin(deg(rot.x));
        const double cy = std::cos(deg(rot.y)), sy = std::sin(deg(rot.y));
        const double cz = std::cos(deg(rot.z)), sz = std::sin(deg(rot.z));
        p = {p.x, cx * p.y - sx * p.z, sx * p.y + cx * p.z};   // about x: +y to +z
        p = {cy * p.x + sy * p.z, p.y, -sy * p.x + cy * p.z};  // about y: +z to +x
        p = {cz * p.x - sz * p.y, sz * p.x + cz * p.y, p.z};   // about z: +x to +y
        return p;
    }
    V3 point(V3 p) const { return rotate(mul(scale, p)) + pos; }
    /// Inverse transpose of R·S applied to a normal: R·S⁻¹·n, normalized.
    V3 normal(V3 n) const { return unit(rotate({n.x / scale.x, n.y / scale.y, n.z / scale.z})); }
};

inline std::string read_text(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("independent reader: cannot open " + path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

inline std::string folder_of(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}
inline std::string resolve(const std::string& folder, const std::string& p) {
    return (!p.empty() && p[0] == '/') ? p : folder + p;
}

/// MTL `newmtl` / `Kd` only.
/// An MTL material as docs/scene-format.md ("OBJ/MTL materials") maps it.
struct MtlMat {
    V3 kd{};  // a material without Kd is black
    Mat mat;
};

/// newmtl, Kd, Ks, Ns, Ni, d, Tr, Tf, Ke, illum of an MTL file; the first definition of a name wins.
inline std::map<std::string, MtlMat> read_mtl(const std::string& path) {
    std::map<std::string, MtlMat> out;
    std::ifstream f(path, std::ios::binary);
    if (!f) return out;
    struct Raw {
        V3 kd{}, ks{}, tf{1, 1, 1}, ke{};
        double ns = 1, ni = 1, d = -1, tr = -1;
        int illum = 0;
    };
    std::vector<std::pair<std::string, Raw>> raws;
    std::string line;
    auto rgb = [](std::istringstream& ls) {
        V3 c{};
        ls >> c.x >> c.y >> c.z;
        return c;
    };
    while (std::getline(f, line)) {
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream ls(line);
        std::string w;
        if (!(ls >> w)) continue;
        if (w == "newmtl") {
            std::string name;
            std::getline(ls, name);
            raws.emplace_back(trim(name), Raw{});
            continue;
        }
        if (raws.empty()) continue;
        Raw& r = raws.back().second;
        if (w == "Kd") r.kd = rgb(ls);
        else if (w == "Ks") r.ks = rgb(ls);
        else if (w == "Tf") r.tf = rgb(ls);
        else if (w == "Ke") r.ke = rgb(ls);
        else if (w == "Ns") ls >> r.ns;
        else if (w == "Ni") ls >> r.ni;
        else if (w == "d") ls >> r.d;
        else if (w == "Tr") ls >> r.tr;
        else if (w == "illum") ls >> r.illum;
    }
    for (const auto& [name, r] : raws) {
        if (name.empty() || out.count(name)) continue;
        MtlMat m;
        m.kd = r.kd;
        m.mat.specular = std::min(1.0, (r.ks.x + r.ks.y + r.ks.z) / 3.0);
        m.mat.shininess = r.ns;
        m.mat.ior = r.ni > 0 ? r.ni : 1.0;
        m.mat.transparency = r.d >= 0 ? 1.0 - r.d : r.tr >= 0 ? r.tr : 0.0;
        m.mat.reflection = r.illum >= 3 && r.illum <= 9 ? m.mat.specular : 0.0;
        m.mat.fresnel = r.illum == 5 || r.illum == 7;
        auto sigma = [](double t) { return -std::log(std::min(1.0, std::max(1e-4, t))); };
        m.mat.absorption = {sigma(r.tf.x), sigma(r.tf.y), sigma(r.tf.z)};
        m.mat.emission = r.ke;
        out[name] = m;
    }
    return out;
}

/// A tiny OBJ reader: v, vt, vn, f (v, v/vt, v//vn, v/vt/vn; negative indices count back;
/// quads split along the shorter diagonal, larger polygons fan-triangulated), mtllib/usemtl for Kd colours. Appends the placed triangles.
/// With `use_mtl` (the <Mesh> key `mtl: on`), a face of a known MTL material gets that
/// material (its Tri::mat is −2 − its index in w.mtl_mats until parse_world appends them)
/// and, where Ke > 0, a TriLamp.
inline void add_obj_mesh(World& w, const std::string& obj_path, const Placement& place, bool has_color, V3 color,
                         int mat, bool smooth, int texture, bool use_mtl = false) {
    std::ifstream f(obj_path, std::ios::binary);
    if (!f) throw std::runtime_error("independent reader: cannot open mesh " + obj_path);
    std::vector<V3> v, vn;
    std::vector<std::pair<double, double>> vt;
    struct Corner {
        long long v, t, n;  // 0-based, -1 when absent
    };
    struct Face {
        Corner c[3];
        V3 color;
        int mtl_index;  // into w.mtl_mats, -1 for none
    };
    std::vector<Face> faces;
    std::map<std::string, MtlMat> mtl;
    std::map<std::string, int> mtl_index;  // this file's materials in w.mtl_mats
    V3 current{0.8, 0.8, 0.8};
    int current_index = -1;
    const std::string folder = folder_of(obj_path);
    std::string line;
    auto index = [](const std::string& s, std::size_t count) -> long long {
        if (s.empty()) return -1;
        const long long k = std::stoll(s);
        return k > 0 ? k - 1 : static_cast<long long>(count) + k;
    };
    while (std::getline(f, line)) {
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream ls(line);
        std::string word;
        if (!(ls >> word)) continue;
        if (word == "v") {
            V3 p;
            ls >> p.x >> p.y >> p.z;
            v.push_back(p);
        } else if (word == "vn") {
            V3 p;
            ls >> p.x >> p.y >> p.z;
            vn.push_back(p);
        } else if (word == "vt") {
            double a = 0, b = 0;
            ls >> a >> b;
            vt.emplace_back(a, b);
        } else if (word == "mtllib") {
            std::string name;
            std::getline(ls, name);
            const auto m = read_mtl(folder + trim(name));
            mtl.insert(m.begin(), m.end());
        } else if (word == "usemtl") {
            std::string name;
            std::getline(ls, name);
            const auto it = mtl.find(trim(name));
            current = it == mtl.end() ? V3{0.8, 0.8, 0.8} : it->second.kd;
            current_index = -1;
            if (use_mtl && it != mtl.end()) {
                auto k = mtl_index.find(it->first);
                if (k == mtl_index.end()) {
                    k = mtl_index.emplace(it->first, static_cast<int>(w.mtl_mats.size())).first;
                    w.mtl_mats.push_back(it->second.mat);
                }
                current_index = k->second;
            }
        } else if (word == "f") {
            std::vector<Corner> poly;
            std::string tok;
            while (ls >> tok) {
                std::string parts[3];
                int k = 0;
                for (char ch : tok) {
                    if (ch == '/') ++k;
                    else if (k < 3) parts[k] += ch;
                }
                poly.push_back({index(parts[0], v.size()), index(parts[1], vt.size()), index(parts[2], vn.size())});
            }
            const V3 fc_color = has_color ? color : current;
            if (poly.size() == 4) {
                // docs/scene-format.md: a quad is split along its shorter diagonal (object space):
                // 0-2 gives (0, 1, 2), (0, 2, 3); else (0, 1, 3), (1, 2, 3).
                const V3 d02 = v.at(poly[2].v) - v.at(poly[0].v), d13 = v.at(poly[3].v) - v.at(poly[1].v);
                if (dot(d02, d02) < dot(d13, d13)) {
                    faces.push_back({{poly[0], poly[1], poly[2]}, fc_color, current_index});
                    faces.push_back({{poly[0], poly[2], poly[3]}, fc_color, current_index});
                } else {
                    faces.push_back({{poly[0], poly[1], poly[3]}, fc_color, current_index});
                    faces.push_back({{poly[1], poly[2], poly[3]}, fc_color, current_index});
                }
                continue;
            }
            for (std::size_t k = 1; k + 1 < poly.size(); ++k)
                faces.push_back({{poly[0], poly[k], poly[k + 1]}, fc_color, current_index});
        }
    }
    std::vector<V3> world_v(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) world_v[k] = place.point(v[k]);
    // Vertex normals from the faces sharing a position index (for faces without three vn).
    std::vector<V3> vertex_n(v.size());
    for (const Face& fc : faces) {
        const V3 a = world_v[fc.c[0].v], b = world_v[fc.c[1].v], c = world_v[fc.c[2].v];
        const V3 n = cross(b - a, c - a);
        for (const Corner& co : fc.c) vertex_n[co.v] = vertex_n[co.v] + n;
    }
    for (const Face& fc : faces) {
        Tri t;
        t.a = world_v[fc.c[0].v];
        t.b = world_v[fc.c[1].v];
        t.c = world_v[fc.c[2].v];
        if (len(cross(t.b - t.a, t.c - t.a)) == 0) continue;  // can never be hit
        t.color = fc.color;
        t.mat = mat;
        if (fc.mtl_index >= 0) {
            t.mat = -2 - fc.mtl_index;
            const V3 ke = w.mtl_mats[fc.mtl_index].emission;
            if (ke.x > 0 || ke.y > 0 || ke.z > 0) w.tri_lamps.push_back({t.a, t.b, t.c, ke});
        }
        if (smooth) {
            t.has_normals = true;
            if (fc.c[0].n >= 0 && fc.c[1].n >= 0 && fc.c[2].n >= 0) {
                t.na = place.normal(vn[fc.c[0].n]);
                t.nb = place.normal(vn[fc.c[1].n]);
                t.nc = place.normal(vn[fc.c[2].n]);
            } else {
                t.na = unit(vertex_n[fc.c[0].v]);
                t.nb = unit(vertex_n[fc.c[1].v]);
                t.nc = unit(vertex_n[fc.c[2].v]);
            }
        }
        if (texture >= 0 && fc.c[0].t >= 0 && fc.c[1].t >= 0 && fc.c[2].t >= 0) {
            t.has_uv = true;
            t.texture = texture;
            t.ua = vt[fc.c[0].t].first, t.va = vt[fc.c[0].t].second;
            t.ub = vt[fc.c[1].t].first, t.vb = vt[fc.c[1].t].second;
            t.uc = vt[fc.c[2].t].first, t.vc = vt[fc.c[2].t].second;
        }
        w.tris.push_back(t);
    }
}
}  // namespace detail

/// World of a (well-formed) scene text of version 1.0, 1.1 or 1.2; material indices made
/// 0-based, camera vectors normalized, eps computed. `name` is the scene file's path: mesh and
/// texture files are found relative to its folder. Throws std::runtime_error on what it cannot read.
inline World parse_world(const std::string& text, const std::string& name = "") {
    using namespace detail;
    World w;
    const std::string folder = folder_of(name);
    std::istringstream in(text);
    std::string line, tag;
    std::vector<std::pair<std::string, std::string>> kv;
    bool comments = false;
    bool first = true;
    bool look_at = false;
    double fov = 0;
    auto raw = [&](const char* key) -> const std::string* {
        for (auto& p : kv)
            if (p.first == key) return &p.second;
        return nullptr;
    };
    auto get = [&](const char* key) {
        if (const std::string* s = raw(key)) return numbers(*s);
        throw std::runtime_error(std::string("independent reader: missing key ") + key + " in " + tag);
    };
    auto on = [&](const char* key) {
        const std::string* s = raw(key);
        return s && *s == "on";
    };
    auto flush = [&]() {
        if (tag == "<Camera>") {
            w.eye.pos = v3(get("position"));
            if (raw("look at")) {
                look_at = true;
                w.eye.d = unit(v3(get("look at")) - w.eye.pos);
                w.eye.r = unit(cross(w.eye.d, v3(get("up"))));
                w.eye.u = cross(w.eye.r, w.eye.d);
                fov = get("fov").at(0);
            } else {
                w.eye.d = unit(v3(get("direction")));
                w.eye.u = unit(v3(get("up direction")));
                w.eye.r = unit(v3(get("right direction")));
                w.eye.zoom = get("zoom").at(0);
            }
        } else if (tag == "<Screen>") {
            w.eye.width = static_cast<int>(get("width").at(0));
            w.eye.height = static_cast<int>(get("height").at(0));
            w.depth = static_cast<int>(get("depth").at(0));
            if (raw("samples")) w.samples = static_cast<int>(get("samples").at(0));
            w.jitter = on("jitter");
            if (raw("seed")) w.seed = static_cast<std::uint32_t>(std::stoull(*raw("seed")));
            if (raw("background")) w.background = v3(get("background"));
            w.filtered_shadows = raw("shadows") && *raw("shadows") == "filtered";
        } else if (tag == "<Light>") {
            w.lamps.push_back({v3(get("position")), v3(get("color"))});
        } else if (tag == "<SpotLight>") {
            SpotLamp l;
            l.pos = v3(get("position"));
            l.axis = unit(v3(get("direction")));
            l.color = v3(get("color"));
            l.outer_deg = get("angle").at(0);
            l.inner_deg = raw("inner angle") ? get("inner angle").at(0) : l.outer_deg;
            w.spot_lamps.push_back(l);
        } else if (tag == "<DirectionalLight>") {
            w.sun_lamps.push_back({unit(v3(get("direction"))), v3(get("color"))});
        } else if (tag == "<AreaLight>") {
            AreaLamp a;
            a.corner = v3(get("corner"));
            a.edge1 = v3(get("edge1"));
            a.edge2 = v3(get("edge2"));
            a.color = v3(get("color"));
            const auto n = get("samples");
            a.n1 = static_cast<int>(n.at(0));
            a.n2 = static_cast<int>(n.at(1));
            a.jitter = on("jitter");
            w.area_lamps.push_back(a);
        } else if (tag == "<Material>") {
            Mat m;
            m.shininess = get("shininess").at(0);
            m.specular = get("specular").at(0);
            m.reflection = get("reflection").at(0);
            m.ior = get("refraction").at(0);
            m.transparency = get("transparency").at(0);
            if (raw("checker")) {
                m.has_checker = true;
                m.checker = v3(get("checker"));
                m.checker_size = get("checker size").at(0);
            }
            m.fresnel = on("fresnel");
            if (raw("absorption")) m.absorption = v3(get("absorption"));
            w.mats.push_back(m);
        } else if (tag == "<Sphere>") {
            w.balls.push_back({v3(get("position")), get("radius").at(0), v3(get("color")),
                               static_cast<int>(get("material").at(0)) - 1});
        } else if (tag == "<Triangle>") {
            const auto p = get("vertices");
            Tri t;
            t.a = v3(p, 0);
            t.b = v3(p, 3);
            t.c = v3(p, 6);
            t.color = v3(get("color"));
            t.mat = static_cast<int>(get("material").at(0)) - 1;
            if (raw("normals")) {
                const auto n = get("normals");
                t.has_normals = true;
                t.na = unit(v3(n, 0));
                t.nb = unit(v3(n, 3));
                t.nc = unit(v3(n, 6));
            }
            w.tris.push_back(t);
        } else if (tag == "<Mesh>") {
            Placement place;
            if (raw("position")) place.pos = v3(get("position"));
            if (raw("rotation")) place.rot = v3(get("rotation"));
            if (raw("scale")) {
                const auto s = get("scale");
                place.scale = s.size() == 1 ? V3{s[0], s[0], s[0]} : v3(s);
            }
            int texture = -1;
            if (const std::string* tex = raw("texture")) {
                const std::string path = resolve(folder, *tex);
                int tw = 0, th = 0;
                std::vector<unsigned char> rgb;
                if (!image_decoder() || !image_decoder()(path, tw, th, rgb))
                    throw std::runtime_error("independent reader: cannot decode texture " + path);
                w.textures.push_back(Texture::from_srgb_bytes(tw, th, rgb));
                texture = static_cast<int>(w.textures.size()) - 1;
            }
            const bool has_color = raw("color") != nullptr;
            add_obj_mesh(w, resolve(folder, *raw("file")), place, has_color, has_color ? v3(get("color")) : V3{},
                         static_cast<int>(get("material").at(0)) - 1, on("smooth"), texture, on("mtl"));
        }
        kv.clear();
    };
    while (std::getline(in, line)) {
        if (first) {
            if (trim(line).empty()) continue;
            first = false;
            comments = trim(line).find("1.2") != std::string::npos;  // `#` comments are a 1.2 feature
            continue;                                                // the version line
        }
        if (comments) {
            const auto hash = line.find('#');
            if (hash != std::string::npos) line.erase(hash);
        }
        line = trim(line);
        if (line.empty() || line.rfind("Number of", 0) == 0) continue;  // header counts (optional in 1.2)
        if (line == "<end>") {
            flush();
            tag.clear();
        } else if (line == "<next>") {
            flush();
        } else if (line.front() == '<') {
            tag = line;
        } else {
            const auto colon = line.find(':');
            if (colon == std::string::npos) throw std::runtime_error("independent reader: bad line " + line);
            kv.emplace_back(squeeze(line.substr(0, colon)), trim(line.substr(colon + 1)));
        }
    }
    if (look_at) w.eye.zoom = 0.5 * w.eye.height / std::tan(0.5 * deg(fov));
    const int mtl_base = static_cast<int>(w.mats.size());  // `mtl: on` materials follow the file's own
    w.mats.insert(w.mats.end(), w.mtl_mats.begin(), w.mtl_mats.end());
    for (Tri& t : w.tris)
        if (t.mat <= -2) t.mat = mtl_base + (-2 - t.mat);
    V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    auto grow = [&](V3 p) {
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    };
    for (const Ball& b : w.balls) {
        grow(b.center - V3{b.radius, b.radius, b.radius});
        grow(b.center + V3{b.radius, b.radius, b.radius});
    }
    for (const Tri& t : w.tris) {
        grow(t.a);
        grow(t.b);
        grow(t.c);
    }
    w.eps = (w.balls.empty() && w.tris.empty()) ? 0.0 : 1e-4 * len(hi - lo);
    return w;
}

inline World load_world(const std::string& path) { return parse_world(detail::read_text(path), path); }

/// The same view at another image size: zoom scales by new width / old width (CLI --size).
inline World resized(World w, int width, int height) {
    w.eye.zoom *= static_cast<double>(width) / w.eye.width;
    w.eye.width = width;
    w.eye.height = height;
    return w;
}

/// What a traced pixel went through: a hash of every node's hit object, every shadow test's
/// outcome, every total internal reflection, every checker square and every choice of side
/// (light behind the surface, shading normal flipped). Two sub-pixel positions with the same
/// path hash lie in one smooth region of the image.
struct Path {
    std::uint64_t hash = 1469598103934665603ull;
    void add(std::uint64_t v) {
        for (int i = 0; i < 8; ++i) {
            hash ^= (v >> (8 * i)) & 0xffu;
            hash *= 1099511628211ull;
        }
    }
};

/// What the primary ray met, for choosing a mix of test pixels.
enum class Kind { background, lit, shadow, mirror, glass };

inline const char* kind_name(Kind k) {
    switch (k) {
        case Kind::background: return "background";
        case Kind::lit: return "lit";
        case Kind::shadow: return "shadow";
        case Kind::mirror: return "mirror";
        case Kind::glass: return "glass";
    }
    return "?";
}

class Tracer {
public:
    explicit Tracer(const World& w) : w_(w) {
        k_ = 1;
        while (k_ * k_ < w_.samples) ++k_;
    }

    struct Result {
        V3 color;
        std::uint64_t path = 0;
        Kind kind = Kind::background;
    };

    /// Ray through image point (x, y) in pixels (x right from the left edge, y down from the
    /// top), as sample 0 of the pixel that holds the point (for area-light jitter).
    Result pixel_at(double x, double y) const {
        return sample_at(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y)), 0, x, y);
    }

    /// The ray tree through image point (x, y) on behalf of sample s of pixel (i, j): (i, j, s)
    /// pick the area lights' jitter (SPEC §8.3).
    Result sample_at(int i, int j, int s, double x, double y) const {
        const Eye& e = w_.eye;
        const V3 dir = unit(e.zoom * e.d + (x - 0.5 * e.width) * e.r + (0.5 * e.height - y) * e.u);
        Path path;
        Result r;
        const Ctx ctx{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(s)};
        r.color = trace(e.pos, dir, 0, path, &r.kind, ctx);
        r.path = path.hash;
        return r;
    }

    /// k of samples = k² (SPEC §8.1).
    int grid_side() const { return k_; }

    /// Image point of sample s = a·k + b of pixel (i, j) (SPEC §8.1).
    void sample_point(int i, int j, int s, double& x, double& y) const {
        const int a = s / k_, b = s % k_;
        double dx = 0, dy = 0;
        if (w_.jitter) {
            dx = rnd(w_.seed, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
                     static_cast<std::uint32_t>(s), 0) - 0.5;
            dy = rnd(w_.seed, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
                     static_cast<std::uint32_t>(s), 1) - 0.5;
        }
        x = i + (b + 0.5 + dx) / k_;
        y = j + (a + 0.5 + dy) / k_;
    }

    /// The pixel: linear colour (mean of its samples, unclamped), whether it is stable (every
    /// sample has the same path hash at offsets of ±`offset` pixel), and what sample 0 met.
    struct Pixel {
        V3 color;
        bool stable = true;
        Kind kind = Kind::background;
    };
    Pixel pixel(int i, int j, double offset = 0.0) const {
        Pixel p;
        const int n = k_ * k_;
        for (int s = 0; s < n; ++s) {
            double x, y;
            sample_point(i, j, s, x, y);
            const Result r = sample_at(i, j, s, x, y);
            p.color = p.color + r.color;
            if (s == 0) p.kind = r.kind;
            if (offset > 0 && p.stable) {
                const double off[4][2] = {{-offset, -offset}, {offset, -offset}, {-offset, offset}, {offset, offset}};
                for (const auto& o : off) {
                    if (sample_at(i, j, s, x + o[0], y + o[1]).path != r.path) {
                        p.stable = false;
                        break;
                    }
                }
            }
        }
        p.color = (1.0 / n) * p.color;
        return p;
    }

    /// Output byte of SPEC §5: clamp to [0, 1], × 255, rounded to nearest.
    static int to_byte(double c) {
        if (!(c > 0.0)) return 0;
        return static_cast<int>(std::floor(std::min(c, 1.0) * 255.0 + 0.5));
    }

    /// Visibility of `to` from `from` (SPEC §4, §8.6): 1 or 0 with hard shadows; with filtered
    /// shadows the product of the transparency of every surface crossed on the way.
    double visibility(V3 from, V3 to, Path* path = nullptr) const {
        const V3 delta = to - from;
        const double dist = len(delta);
        return visibility_along(from, (1.0 / dist) * delta, dist, path);
    }
    /// From `from` along unit d up to dist (1e300: to infinity, a directional light).
    double visibility_along(V3 from, V3 d, double dist, Path* path = nullptr) const {
        if (!w_.filtered_shadows) {
            const bool blocked = nearest(from, d, dist).index >= 0;
            if (path) path->add(blocked ? 0xB10Cu : 0x11u);
            return blocked ? 0.0 : 1.0;
        }
        double vis = 1.0;
        std::uint64_t crossings = 0;
        auto cross_at = [&](int index, int mat) {
            vis *= w_.mats.at(mat).transparency;
            crossings = crossings * 1000003u + static_cast<std::uint64_t>(index + 1);
        };
        for (std::size_t k = 0; k < w_.balls.size(); ++k) {
            const Ball& b = w_.balls[k];
            const V3 v = b.center - from;
            const double tc = dot(v, d);
            const double th2 = b.radius * b.radius - dot(v, v) + tc * tc;
            if (th2 < 0) continue;
            const double th = std::sqrt(th2);
            if (tc - th > 0 && tc - th < dist) cross_at(static_cast<int>(k), b.mat);
            if (tc + th > 0 && tc + th < dist) cross_at(static_cast<int>(k), b.mat);
        }
        for (std::size_t k = 0; k < w_.tris.size(); ++k) {
            double t, beta, gamma;
            if (hit_tri(w_.tris[k], from, d, t, beta, gamma) && t < dist)
                cross_at(static_cast<int>(w_.balls.size() + k), w_.tris[k].mat);
        }
        if (path) path->add(0xF117u ^ crossings);
        return vis;
    }

private:
    struct Ctx {
        std::uint32_t i, j, s;
    };
    struct Hit {
        double t = 1e300;
        int index = -1;  // spheres 0..S-1, then triangles S..S+T-1
        double beta = 0, gamma = 0;
    };

    // Sphere of §2.2.2 (geometric form): V = S − O, t_c = V·D, t_h² = r² − V·V + t_c².
    static bool hit_ball(const Ball& b, V3 o, V3 d, double& t) {
        const V3 v = b.center - o;
        const double tc = dot(v, d);
        const double th2 = b.radius * b.radius - dot(v, v) + tc * tc;
        if (th2 < 0) return false;
        const double th = std::sqrt(th2);
        if (tc - th > 0) {
            t = tc - th;
            return true;
        }
        if (tc + th > 0) {
            t = tc + th;
            return true;
        }
        return false;
    }

    // Möller–Trumbore (1997), two-sided; (beta, gamma) the barycentrics of B and C.
    static bool hit_tri(const Tri& tr, V3 o, V3 d, double& t, double& beta, double& gamma) {
        const V3 e1 = tr.b - tr.a, e2 = tr.c - tr.a;
        const V3 p = cross(d, e2);
        const double det = dot(e1, p);
        if (std::fabs(det) < 1e-300) return false;
        const double inv = 1.0 / det;
        const V3 s = o - tr.a;
        const double u = dot(s, p) * inv;
        if (u < 0 || u > 1) return false;
        const V3 q = cross(s, e1);
        const double v = dot(d, q) * inv;
        if (v < 0 || u + v > 1) return false;
        const double tt = dot(e2, q) * inv;
        if (!(tt > 0)) return false;
        t = tt;
        beta = u;
        gamma = v;
        return true;
    }

    Hit nearest(V3 o, V3 d, double t_max) const {
        Hit h;
        h.t = t_max;
        double t, beta, gamma;
        for (std::size_t i = 0; i < w_.balls.size(); ++i)
            if (hit_ball(w_.balls[i], o, d, t) && t < h.t) h = {t, static_cast<int>(i), 0, 0};
        for (std::size_t i = 0; i < w_.tris.size(); ++i)
            if (hit_tri(w_.tris[i], o, d, t, beta, gamma) && t < h.t)
                h = {t, static_cast<int>(w_.balls.size() + i), beta, gamma};
        return h;
    }

    /// Adds the light of one point light (position q, colour cl) at p to `local` (SPEC §4).
    void shade_point(V3 q, V3 cl, V3 p, V3 above, V3 ns, V3 refl, V3 color, const Mat& m, V3& local, Path& path,
                     bool& any_shadow) const {
        const V3 l = unit(q - p);
        if (!(dot(ns, l) > 0)) {
            path.add(0xBAC4u);
            return;
        }
        const double vis = visibility(above, q, &path);
        if (vis < 1) any_shadow = true;
        if (vis == 0) return;
        local = local + vis * (dot(ns, l) * mul(color, cl) +
                               (m.specular * std::pow(std::max(0.0, dot(refl, l)), m.shininess)) * cl);
    }

    V3 trace(V3 o, V3 d, int level, Path& path, Kind* kind, const Ctx& ctx) const {
        const Hit h = nearest(o, d, 1e300);
        path.add(static_cast<std::uint64_t>(h.index + 1));
        if (h.index < 0) {  // SPEC §8.2 (black in 1.0)
            if (kind) *kind = Kind::background;
            return w_.background;
        }
        const V3 p = o + h.t * d;
        V3 normal, color;
        int mat;
        bool smooth = false, textured = false;
        V3 shading{};
        const int nb = static_cast<int>(w_.balls.size());
        if (h.index < nb) {
            const Ball& b = w_.balls[h.index];
            normal = (1.0 / b.radius) * (p - b.center);
            color = b.color;
            mat = b.mat;
        } else {
            const Tri& tr = w_.tris[h.index - nb];
            normal = unit(cross(tr.b - tr.a, tr.c - tr.a));
            color = tr.color;
            mat = tr.mat;
            const double wa = 1.0 - h.beta - h.gamma;
            if (tr.has_normals) {
                smooth = true;
                shading = unit(wa * tr.na + h.beta * tr.nb + h.gamma * tr.nc);
            }
            if (tr.has_uv && tr.texture >= 0) {
                color = w_.textures[tr.texture].at(wa * tr.ua + h.beta * tr.ub + h.gamma * tr.uc,
                                                   wa * tr.va + h.beta * tr.vb + h.gamma * tr.vc);
                textured = true;  // a texture wins over the checker (SPEC §8.4)
            }
        }
        const Mat& m = w_.mats.at(mat);
        if (m.has_checker && !textured) {  // SPEC §8.4, world space
            const long long parity = static_cast<long long>(std::floor(p.x / m.checker_size)) +
                                     static_cast<long long>(std::floor(p.y / m.checker_size)) +
                                     static_cast<long long>(std::floor(p.z / m.checker_size));
            const bool odd = (parity % 2) != 0;
            path.add(odd ? 0xC0DDu : 0xE7E7u);
            if (odd) color = m.checker;
        }
        const bool inside = dot(normal, d) > 0;
        const V3 n = inside ? -1.0 * normal : normal;
        V3 ns = n;
        if (smooth) {
            const bool flip = dot(shading, n) < 0;
            path.add(flip ? 0xF11Du : 0x5A5Eu);
            ns = flip ? -1.0 * shading : shading;
        }
        const V3 refl = d - (2.0 * dot(ns, d)) * ns;
        const V3 above = p + w_.eps * n;

        V3 local;
        bool any_shadow = false;
        for (const Lamp& lamp : w_.lamps)
            shade_point(lamp.pos, lamp.color, p, above, ns, refl, color, m, local, path, any_shadow);
        for (const AreaLamp& a : w_.area_lamps) {
            const V3 cl = (1.0 / (a.n1 * a.n2)) * a.color;
            for (int u = 0; u < a.n1; ++u) {
                for (int v = 0; v < a.n2; ++v) {
                    double xu = 0, xv = 0;
                    if (a.jitter) {
                        const std::uint32_t q = static_cast<std::uint32_t>(u * a.n2 + v);
                        xu = rnd(w_.seed, ctx.i, ctx.j, ctx.s, 2 + 2 * q) - 0.5;
                        xv = rnd(w_.seed, ctx.i, ctx.j, ctx.s, 3 + 2 * q) - 0.5;
                    }
                    const V3 q = a.corner + ((u + 0.5 + xu) / a.n1) * a.edge1 + ((v + 0.5 + xv) / a.n2) * a.edge2;
                    shade_point(q, cl, p, above, ns, refl, color, m, local, path, any_shadow);
                }
            }
        }
        const double deg = 3.14159265358979323846 / 180.0;
        for (const SpotLamp& l : w_.spot_lamps) {
            const double c = dot(unit(p - l.pos), l.axis);
            const double co = std::cos(l.outer_deg * deg), ci = std::cos(l.inner_deg * deg);
            double f;
            if (ci > co) {
                const double t = std::min(1.0, std::max(0.0, (c - co) / (ci - co)));
                f = t * t;
            } else {
                f = c >= co ? 1.0 : 0.0;
            }
            path.add(f > 0 ? 0x5907u : 0x5900u);
            if (f > 0) shade_point(l.pos, f * l.color, p, above, ns, refl, color, m, local, path, any_shadow);
        }
        for (const SunLamp& l : w_.sun_lamps) {
            const V3 to = -1.0 * l.dir;
            if (!(dot(ns, to) > 0)) {
                path.add(0xBAC4u);
                continue;
            }
            const double vis = visibility_along(above, to, 1e300, &path);
            if (vis < 1) any_shadow = true;
            if (vis == 0) continue;
            local = local + vis * (dot(ns, to) * mul(color, l.color) +
                                   (m.specular * std::pow(std::max(0.0, dot(refl, to)), m.shininess)) * l.color);
        }

        // Emissive faces: 4 × 4 small triangles each, one point at each centroid (upright ones
        // at ((i + 1/3)/4, (j + 1/3)/4) of the edges from a, i + j ≤ 3; upside-down ones at
        // ((i + 2/3)/4, (j + 2/3)/4), i + j ≤ 2), each of colour ke·(A/16)·cos θ_e/(π r²) from
        // the point itself, lit from the point lifted by eps off the front.
        for (const TriLamp& e : w_.tri_lamps) {
            const int grid = 4;
            const V3 e1 = e.b - e.a, e2 = e.c - e.a, cr = cross(e1, e2);
            const double area = 0.5 * len(cr);
            const V3 ne = unit(cr);
            if (!(dot(ne, p - e.a) > w_.eps)) {  // within eps of the emitter's plane, or behind it: nothing
                path.add(0xBAC8u);
                continue;
            }
            auto sample = [&](double fa, double fb) {
                const V3 q = e.a + fa * e1 + fb * e2;
                const V3 to_p = p - q;
                const double r = len(to_p);
                const double cos_e = dot(ne, to_p) / r;
                if (!(cos_e > 0)) {
                    path.add(0xBAC7u);
                    return;
                }
                const V3 cl = (area / (grid * grid) * cos_e / (3.14159265358979323846 * r * r)) * e.ke;
                shade_point(q + w_.eps * ne, cl, p, above, ns, refl, color, m, local, path, any_shadow);
            };
            for (int i = 0; i < grid; ++i) {
                for (int j = 0; i + j < grid; ++j) {
                    sample((i + 1.0 / 3) / grid, (j + 1.0 / 3) / grid);
                    if (i + j <= grid - 2) sample((i + 2.0 / 3) / grid, (j + 2.0 / 3) / grid);
                }
            }
        }
        if (!inside) local = local + m.emission;

        // Branch weights (SPEC §5, §8.6 Fresnel).
        const double n1 = inside ? m.ior : 1.0, n2 = inside ? 1.0 : m.ior;
        double w_refl = m.reflection, w_trans = m.transparency;
        if (m.fresnel && m.transparency > 0) {
            const double f = fresnel_schlick(n1, n2, -dot(ns, d));
            w_refl = m.reflection + m.transparency * f;
            w_trans = m.transparency * (1.0 - f);
        }
        if (kind) {
            *kind = m.transparency > 0 ? Kind::glass
                    : w_refl >= 0.5    ? Kind::mirror
                    : any_shadow       ? Kind::shadow
                                       : Kind::lit;
        }
        V3 sum = local;
        if (level < w_.depth) {
            if (w_refl != 0) sum = sum + w_refl * trace(above, refl, level + 1, path, nullptr, ctx);
            if (w_trans != 0) {
                const double eta = n1 / n2;
                const double c = -dot(ns, d);
                const double k = 1.0 - eta * eta * (1.0 - c * c);
                V3 bent;
                if (k < 0) {  // total internal reflection: the refracted branch follows R
                    path.add(0x7152u);
                    bent = trace(above, refl, level + 1, path, nullptr, ctx);
                } else {
                    const V3 t = unit(eta * d + (eta * c - std::sqrt(k)) * ns);
                    bent = trace(p - w_.eps * n, t, level + 1, path, nullptr, ctx);
                }
                sum = sum + w_trans * bent;
            }
        }
        if (inside && (m.absorption.x != 0 || m.absorption.y != 0 || m.absorption.z != 0)) {  // Beer–Lambert
            sum = mul(sum, V3{std::exp(-m.absorption.x * h.t), std::exp(-m.absorption.y * h.t),
                              std::exp(-m.absorption.z * h.t)});
        }
        return sum;
    }

    World w_;
    int k_ = 1;
};

}  // namespace independent
