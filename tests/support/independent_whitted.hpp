#pragma once
/// \file independent_whitted.hpp
/// Test-only, deliberately separate implementation of SPEC §1–§5, written from the spec
/// text alone and sharing no code with include/gpurt: its own minimal scene-file reading,
/// double precision throughout, the sphere test of §2.2.2, Möller–Trumbore for triangles,
/// the camera of §3, the shading of §4 and a plain recursive ray tree (§5). The golden
/// tests use it to check pixels of the committed reference images, which are otherwise
/// only captured from the code under test.
///
/// The reader here is lenient (it assumes a well-formed file: the strict reader is tested
/// elsewhere); it only has to read the example scenes of scenes/.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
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

struct Mat {
    double shininess, specular, reflection, ior, transparency;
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
};
struct Lamp {
    V3 pos, color;
};
struct Eye {
    V3 pos, d, u, r;  // unit vectors
    double zoom;
    int width, height;
};

struct World {
    Eye eye{};
    int depth = 0;
    std::vector<Ball> balls;
    std::vector<Tri> tris;
    std::vector<Mat> mats;
    std::vector<Lamp> lamps;
    double eps = 0;  // 1e-4 × diagonal of the primitives' bounding box (SPEC §2)
};

namespace detail {
inline std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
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
}  // namespace detail

/// World of a (well-formed) version 1.0 scene text; material indices made 0-based, camera
/// vectors normalized, eps computed. Throws std::runtime_error on what it cannot read.
inline World parse_world(const std::string& text) {
    using namespace detail;
    World w;
    std::istringstream in(text);
    std::string line, tag;
    std::vector<std::pair<std::string, std::string>> kv;
    int line_no = 0;
    auto get = [&](const char* key) {
        for (auto& p : kv)
            if (p.first == key) return numbers(p.second);
        throw std::runtime_error(std::string("independent reader: missing key ") + key + " in " + tag);
    };
    auto flush = [&]() {
        if (tag == "<Camera>") {
            w.eye.pos = v3(get("position"));
            w.eye.d = unit(v3(get("direction")));
            w.eye.u = unit(v3(get("up direction")));
            w.eye.r = unit(v3(get("right direction")));
            w.eye.zoom = get("zoom").at(0);
        } else if (tag == "<Screen>") {
            w.eye.width = static_cast<int>(get("width").at(0));
            w.eye.height = static_cast<int>(get("height").at(0));
            w.depth = static_cast<int>(get("depth").at(0));
        } else if (tag == "<Light>") {
            w.lamps.push_back({v3(get("position")), v3(get("color"))});
        } else if (tag == "<Material>") {
            w.mats.push_back({get("shininess").at(0), get("specular").at(0), get("reflection").at(0),
                              get("refraction").at(0), get("transparency").at(0)});
        } else if (tag == "<Sphere>") {
            w.balls.push_back({v3(get("position")), get("radius").at(0), v3(get("color")),
                               static_cast<int>(get("material").at(0)) - 1});
        } else if (tag == "<Triangle>") {
            const auto p = get("vertices");
            w.tris.push_back(
                {v3(p, 0), v3(p, 3), v3(p, 6), v3(get("color")), static_cast<int>(get("material").at(0)) - 1});
        }
        kv.clear();
    };
    while (std::getline(in, line)) {
        ++line_no;
        line = trim(line);
        if (line_no <= 4 || line.empty()) continue;  // the four header lines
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
            kv.emplace_back(trim(line.substr(0, colon)), trim(line.substr(colon + 1)));
        }
    }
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

inline World load_world(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("independent reader: cannot open " + path);
    std::stringstream ss;
    ss << f.rdbuf();
    return parse_world(ss.str());
}

/// The same view at another image size: zoom scales by new width / old width (CLI --size).
inline World resized(World w, int width, int height) {
    w.eye.zoom *= static_cast<double>(width) / w.eye.width;
    w.eye.width = width;
    w.eye.height = height;
    return w;
}

/// What a traced pixel went through: a hash of every node's hit object, every shadow test's
/// outcome and every total internal reflection. Two sub-pixel positions with the same path
/// hash lie in one smooth region of the image.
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
    explicit Tracer(const World& w) : w_(w) {}

    struct Result {
        V3 color;
        std::uint64_t path = 0;
        Kind kind = Kind::background;
    };

    /// Ray through image point (x, y) in pixels (x right from the left edge, y down from the top).
    Result pixel_at(double x, double y) const {
        const Eye& e = w_.eye;
        const V3 dir = unit(e.zoom * e.d + (x - 0.5 * e.width) * e.r + (0.5 * e.height - y) * e.u);
        Path path;
        Result r;
        r.color = trace(e.pos, dir, 0, path, &r.kind);
        r.path = path.hash;
        return r;
    }

    /// Output byte of SPEC §5: clamp to [0, 1], × 255, rounded to nearest.
    static int to_byte(double c) {
        if (!(c > 0.0)) return 0;
        return static_cast<int>(std::floor(std::min(c, 1.0) * 255.0 + 0.5));
    }

private:
    struct Hit {
        double t = 1e300;
        int index = -1;  // spheres 0..S-1, then triangles S..S+T-1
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

    // Möller–Trumbore (1997), two-sided.
    static bool hit_tri(const Tri& tr, V3 o, V3 d, double& t) {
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
        return true;
    }

    Hit nearest(V3 o, V3 d, double t_max) const {
        Hit h;
        h.t = t_max;
        double t;
        for (std::size_t i = 0; i < w_.balls.size(); ++i)
            if (hit_ball(w_.balls[i], o, d, t) && t < h.t) h = {t, static_cast<int>(i)};
        for (std::size_t i = 0; i < w_.tris.size(); ++i)
            if (hit_tri(w_.tris[i], o, d, t) && t < h.t) h = {t, static_cast<int>(w_.balls.size() + i)};
        return h;
    }

    V3 trace(V3 o, V3 d, int level, Path& path, Kind* kind) const {
        const Hit h = nearest(o, d, 1e300);
        path.add(static_cast<std::uint64_t>(h.index + 1));
        if (h.index < 0) return {};  // black background (version 1.0)
        const V3 p = o + h.t * d;
        V3 normal, color;
        int mat;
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
        }
        const Mat& m = w_.mats.at(mat);
        const bool inside = dot(normal, d) > 0;
        const V3 n = inside ? -1.0 * normal : normal;
        const V3 refl = d - (2.0 * dot(n, d)) * n;
        const V3 above = p + w_.eps * n;

        V3 local;
        bool any_shadow = false;
        for (const Lamp& lamp : w_.lamps) {
            const V3 l = unit(lamp.pos - p);
            if (!(dot(n, l) > 0)) continue;
            const V3 to = lamp.pos - above;
            const double dist = len(to);
            const bool blocked = nearest(above, (1.0 / dist) * to, dist).index >= 0;
            path.add(blocked ? 0xB10Cu : 0x11u);
            if (blocked) {
                any_shadow = true;
                continue;
            }
            local = local + dot(n, l) * mul(color, lamp.color) +
                    (m.specular * std::pow(std::max(0.0, dot(refl, l)), m.shininess)) * lamp.color;
        }
        if (kind) {
            *kind = m.transparency > 0    ? Kind::glass
                    : m.reflection >= 0.5 ? Kind::mirror
                    : any_shadow          ? Kind::shadow
                                          : Kind::lit;
        }
        if (level >= w_.depth) return local;
        V3 sum = local;
        if (m.reflection != 0) sum = sum + m.reflection * trace(above, refl, level + 1, path, nullptr);
        if (m.transparency != 0) {
            const double eta = inside ? m.ior : 1.0 / m.ior;
            const double c = -dot(n, d);
            const double k = 1.0 - eta * eta * (1.0 - c * c);
            V3 bent;
            if (k < 0) {  // total internal reflection: the refracted branch follows R
                path.add(0x7152u);
                bent = trace(above, refl, level + 1, path, nullptr);
            } else {
                const V3 t = unit(eta * d + (eta * c - std::sqrt(k)) * n);
                bent = trace(p - w_.eps * n, t, level + 1, path, nullptr);
            }
            sum = sum + m.transparency * bent;
        }
        return sum;
    }

    World w_;
};

}  // namespace independent
