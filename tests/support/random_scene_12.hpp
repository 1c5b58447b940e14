#pragma once
/// \file random_scene_12.hpp
/// Seeded random scene TEXT of version 1.2 (SPEC §8), for tests that render the same file
/// through gpurt and through the independent tracer (independent_whitted.hpp) and compare.
/// Test-only and gpurt-free: its own generator (splitmix64), its own PNG writer (stored,
/// uncompressed deflate) for mesh textures. Every coordinate is a multiple of 1/64 and every
/// colour of 1/256, so that float and double readers see exactly the same numbers.
///
/// A scene has spheres, triangles (some with `normals`), a floor, diffuse / mirror / glass
/// (Fresnel, absorption) / checker materials, point lights and an area light (with and without
/// jitter), 1, 4 or 9 samples with and without jitter, a background, hard or filtered shadows,
/// a look-at (or the 1.0) camera, comments and left-out header counts; with `mesh`, also a
/// <Mesh> (a bumpy grid OBJ with vt / vn, smooth or flat, textured or not), whose files come
/// back in Scene12::files to be written next to the scene file.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace random12 {

class Rng {
public:
    explicit Rng(std::uint64_t seed) : state_(mix(seed ^ 0x1234ABCD9876EF01ull)) {}
    std::uint64_t next() { return mix(state_ += 0x9E3779B97F4A7C15ull); }
    double unit() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
    double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
    int int_in(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
    bool chance(double p) { return unit() < p; }

private:
    static std::uint64_t mix(std::uint64_t z) {
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    std::uint64_t state_;
};

/// `v` rounded to a multiple of 1/`denom` (a power of two), printed exactly.
inline std::string q(double v, double denom = 64) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", std::round(v * denom) / denom);
    return buf;
}
inline double qv(double v, double denom = 64) { return std::round(v * denom) / denom; }

struct P3 {
    double x, y, z;
};
inline std::string vec(P3 p, double denom = 64) { return q(p.x, denom) + ", " + q(p.y, denom) + ", " + q(p.z, denom); }

// ---- a PNG writer (8-bit RGB, deflate "stored" blocks: no compression) -------------------------

namespace detail {
inline std::uint32_t crc32(const unsigned char* p, std::size_t n, std::uint32_t crc = 0xffffffffu) {
    for (std::size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc;
}
inline void put32(std::string& s, std::uint32_t v) {
    for (int i = 3; i >= 0; --i) s += static_cast<char>((v >> (8 * i)) & 0xffu);
}
inline void chunk(std::string& png, const char* type, const std::string& data) {
    put32(png, static_cast<std::uint32_t>(data.size()));
    const std::string body = std::string(type, 4) + data;
    png += body;
    put32(png, crc32(reinterpret_cast<const unsigned char*>(body.data()), body.size()) ^ 0xffffffffu);
}
}  // namespace detail

/// The bytes of a PNG file of `w`×`h` RGB pixels (row 0 at the top).
inline std::string png_bytes(int w, int h, const std::vector<unsigned char>& rgb) {
    std::string raw;
    for (int y = 0; y < h; ++y) {
        raw += '\0';  // filter: none
        raw.append(reinterpret_cast<const char*>(&rgb[static_cast<std::size_t>(y) * w * 3]),
                   static_cast<std::size_t>(w) * 3);
    }
    std::string z = "\x78\x01";
    std::size_t pos = 0;
    do {
        const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
        z += static_cast<char>(pos + n == raw.size() ? 1 : 0);
        z += static_cast<char>(n & 0xff);
        z += static_cast<char>(n >> 8);
        z += static_cast<char>(~n & 0xff);
        z += static_cast<char>((~n >> 8) & 0xff);
        z.append(raw, pos, n);
        pos += n;
    } while (pos < raw.size());
    std::uint32_t a = 1, b = 0;
    for (unsigned char c : raw) {
        a = (a + c) % 65521u;
        b = (b + a) % 65521u;
    }
    detail::put32(z, (b << 16) | a);
    std::string png = "\x89PNG\r\n\x1a\n";
    std::string ihdr;
    detail::put32(ihdr, static_cast<std::uint32_t>(w));
    detail::put32(ihdr, static_cast<std::uint32_t>(h));
    ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, no filter, no interlace
    detail::chunk(png, "IHDR", ihdr);
    detail::chunk(png, "IDAT", z);
    detail::chunk(png, "IEND", "");
    return png;
}

// ---- the scene ----------------------------------------------------------------------------

struct Options {
    int width = 48;
    int height = 36;
    bool mesh = false;  ///< add a <Mesh> (files in Scene12::files)
    /// Add a <Mesh> with `mtl: on` (lamp.obj, lamp.mtl): a ceiling lamp quad whose MTL material
    /// has Ke (two triangle lights) and a triangle of an MTL material with Ks, Ns, Ni, d or Tr,
    /// Tf and illum (docs/scene-format.md, "OBJ/MTL materials").
    bool emitters = false;
    /// Version 1.0 text instead: none of §8's keys, blocks or comments, every header count, the
    /// 1.0 camera (the comparison then runs against a reader that knows only 1.0 and 1.1).
    bool plain = false;
};

struct Scene12 {
    std::string text;
    std::vector<std::pair<std::string, std::string>> files;  ///< name (next to the scene), content
};

inline std::string onoff(bool b) { return b ? "on" : "off"; }

/// The random scene of `seed`.
inline Scene12 random_scene_12(std::uint64_t seed, const Options& opt = {}) {
    Rng rng(seed);
    Scene12 out;
    std::string body;
    const bool v12 = !opt.plain;
    auto comment = [&](const char* what) {
        return rng.chance(0.3) && v12 ? std::string("   # ") + what : std::string();
    };
    auto color = [&](double lo, double hi) {
        return P3{rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi)};
    };

    // Materials: 1 diffuse, 2 mirror, 3 glass, 4 checker, 5 a second glass (index 1, absorbing).
    std::vector<std::string> mats;
    auto material = [&](double shin, double spec, double refl, double ior, double transp, const std::string& extra) {
        std::string m = "<Material>" + comment("a material") + "\nshininess: " + q(shin, 1) +
                        "\nspecular: " + q(spec, 256) + "\nreflection: " + q(refl, 256) + "\nrefraction: " +
                        q(ior, 256) + "\ntransparency: " + q(transp, 256) + comment("tau") + "\n" + extra + "<end>\n";
        mats.push_back(m);
    };
    material(rng.int_in(1, 60), rng.uniform(0, 0.6), 0, 1, 0, "");
    material(rng.int_in(5, 80), rng.uniform(0, 0.8), rng.uniform(0.3, 0.9), 1, 0, "");
    {
        std::string extra;
        const int f = rng.int_in(0, 2);
        if (f && v12) extra += "fresnel: " + onoff(f == 1) + "\n";
        if (rng.chance(0.6) && v12) extra += "absorption: " + vec(color(0, 0.6), 256) + "\n";
        material(rng.int_in(10, 100), rng.uniform(0, 1), rng.uniform(0, 0.3), rng.uniform(1.2, 1.8),
                 rng.uniform(0.5, 0.95), extra);
    }
    const double checker_size = qv(rng.uniform(0.4, 2), 64);
    material(rng.int_in(1, 30), rng.uniform(0, 0.4), rng.chance(0.3) ? rng.uniform(0, 0.3) : 0, 1, 0,
             v12 ? "checker: " + vec(color(0, 1), 256) + "\nchecker size: " + q(checker_size, 64) + "\n" : "");
    material(rng.int_in(10, 100), rng.uniform(0, 1), 0, 1, rng.uniform(0.6, 1),
             v12 ? "fresnel: on\nabsorption: " + vec(color(0, 0.8), 256) + "\n" : "");
    const int n_mats = static_cast<int>(mats.size());

    int n_objects = 0, n_lights = 0;
    std::string objects;
    // Floor: two triangles at y ≈ −1, half-way between two checker planes ⌊y/f⌋ (a floor on a
    // plane y = n·f would take either parity from the last bit of its hit points).
    {
        const double y = v12 ? -(std::floor(1.0 / checker_size) + 0.5) * checker_size : -1.0;
        const std::string fy = q(y, 128);
        const int m = rng.chance(0.7) ? 4 : rng.int_in(1, 2);
        const std::string c = vec(color(0.3, 1), 256);
        objects += "<Triangle>" + comment("floor") + "\nvertices: -8, " + fy + ", 8; 8, " + fy + ", 8; 8, " + fy + ", -8\ncolor: " + c +
                   "\nmaterial: " + std::to_string(m) + "\n<next>\nvertices: -8, " + fy + ", 8; 8, " + fy + ", -8; -8, " +
                   fy + ", -8\ncolor: " +
                   c + "\nmaterial: " + std::to_string(m) + "\n<end>\n";
        n_objects += 2;
    }
    const int n_spheres = rng.int_in(3, 6);
    objects += "<Sphere>\n";
    for (int k = 0; k < n_spheres; ++k) {
        if (k) objects += "<next>\n";
        const P3 c{rng.uniform(-3, 3), rng.uniform(-0.5, 2), rng.uniform(-3, 3)};
        objects += "position: " + vec(c) + comment("centre") + "\nradius: " + q(rng.uniform(0.3, 1.2)) +
                   "\ncolor: " + vec(color(0, 1), 256) + "\nmaterial: " + std::to_string(rng.int_in(1, n_mats)) + "\n";
    }
    objects += "<end>\n";
    n_objects += n_spheres;
    const int n_tris = rng.int_in(0, 3);
    for (int k = 0; k < n_tris; ++k) {
        P3 v[3];
        const P3 centre{rng.uniform(-3, 3), rng.uniform(0, 2.5), rng.uniform(-3, 3)};
        for (P3& p : v)
            p = {qv(centre.x + rng.uniform(-1.5, 1.5)), qv(centre.y + rng.uniform(-1.5, 1.5)),
                 qv(centre.z + rng.uniform(-1.5, 1.5))};
        const P3 e1{v[1].x - v[0].x, v[1].y - v[0].y, v[1].z - v[0].z};
        const P3 e2{v[2].x - v[0].x, v[2].y - v[0].y, v[2].z - v[0].z};
        P3 n{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
        const double l = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
        if (l < 0.2) continue;
        n = {n.x / l, n.y / l, n.z / l};
        const int m = rng.chance(0.25) ? 3 : rng.int_in(1, n_mats);
        objects += "<Triangle>\nvertices: " + vec(v[0]) + "; " + vec(v[1]) + "; " + vec(v[2]) + "\ncolor: " +
                   vec(color(0, 1), 256) + "\nmaterial: " + std::to_string(m) + "\n";
        if (rng.chance(0.5) && v12) {
            // Unit-length-ish corner normals within 0.3 of the geometric one (so that
            // normalize(N + 0.3 r)·N > 0: no flip inside the triangle), rounded to 1/256.
            objects += "normals: ";
            for (int c = 0; c < 3; ++c) {
                P3 s{n.x + rng.uniform(-0.3, 0.3), n.y + rng.uniform(-0.3, 0.3), n.z + rng.uniform(-0.3, 0.3)};
                const double sl = std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
                s = {s.x / sl, s.y / sl, s.z / sl};
                objects += (c ? "; " : "") + vec(s, 256);
            }
            objects += "\n";
        }
        objects += "<end>\n";
        ++n_objects;
    }
    if (opt.mesh && v12) {
        // A bumpy grid over [−1, 1]² in the OBJ's xy plane, laid on the floor by rotation x −90.
        const int n = 6;
        const bool with_vn = rng.chance(0.5), smooth = rng.chance(0.7), textured = rng.chance(0.7);
        std::string obj = "# bumpy grid\n";
        const double amp = rng.uniform(0.1, 0.4), fx = rng.uniform(1, 3), fy = rng.uniform(1, 3);
        const double su = rng.uniform(0.5, 2), sv = rng.uniform(0.5, 2);
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
                obj += "v " + q(x) + " " + q(y) + " " + q(amp * std::sin(fx * x) * std::cos(fy * y)) + "\n";
                obj += "vt " + q((x + 1) / 2 * su, 256) + " " + q((y + 1) / 2 * sv, 256) + "\n";
                obj += "vn " + q(-amp * fx * std::cos(fx * x) * std::cos(fy * y), 256) + " " +
                       q(amp * fy * std::sin(fx * x) * std::sin(fy * y), 256) + " 1\n";
            }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
                auto corner = [&](int idx) {
                    return with_vn ? std::to_string(idx) + "/" + std::to_string(idx) + "/" + std::to_string(idx)
                                   : std::to_string(idx) + "/" + std::to_string(idx);
                };
                obj += "f " + corner(a) + " " + corner(b) + " " + corner(c) + " " + corner(d) + "\n";
            }
        out.files.emplace_back("grid.obj", obj);
        std::string keys = "file: grid.obj\nmaterial: " + std::to_string(rng.chance(0.5) ? 1 : 2) +
                           "\ncolor: " + vec(color(0.2, 1), 256) + "\nposition: " +
                           vec({rng.uniform(-2, 2), rng.uniform(-0.5, 0.5), rng.uniform(-2, 2)}) +
                           "\nscale: " + q(rng.uniform(1, 2.5)) + ", " + q(rng.uniform(1, 2.5)) + ", " +
                           q(rng.uniform(0.5, 1.5)) + "\nrotation: -90, " + q(rng.uniform(-60, 60), 4) + ", 0\n" +
                           "smooth: " + onoff(smooth) + "\n";
        if (textured) {
            const int tw = rng.int_in(2, 5), th = rng.int_in(2, 5);
            std::vector<unsigned char> rgb(static_cast<std::size_t>(tw) * th * 3);
            for (unsigned char& c : rgb) c = static_cast<unsigned char>(rng.int_in(0, 255));
            out.files.emplace_back("tex.png", png_bytes(tw, th, rgb));
            keys += "texture: tex.png\n";
        }
        objects += "<Mesh>" + comment("OBJ") + "\n" + keys + "<end>\n";
        ++n_objects;
    }

    if (opt.emitters && v12) {
        // The lamp: a quad high up, its front (counter-clockwise seen from below) facing down.
        const double cx = rng.uniform(-2, 2), cz = rng.uniform(-2, 2), y = rng.uniform(3.5, 5.5);
        const double hx = rng.uniform(0.5, 1.2), hz = rng.uniform(0.5, 1.2);
        std::string obj = "# lamp and a triangle\nmtllib lamp.mtl\n";
        obj += "v " + q(cx - hx) + " " + q(y) + " " + q(cz - hz) + "\n";
        obj += "v " + q(cx + hx) + " " + q(y) + " " + q(cz - hz) + "\n";
        obj += "v " + q(cx + hx) + " " + q(y) + " " + q(cz + hz) + "\n";
        obj += "v " + q(cx - hx) + " " + q(y) + " " + q(cz + hz) + "\n";
        obj += "usemtl lamp\nf 1 2 3 4\n";
        const P3 c{rng.uniform(-2, 2), rng.uniform(0, 2), rng.uniform(-2, 2)};
        for (int k = 0; k < 3; ++k)
            obj += "v " + vec({c.x + rng.uniform(-1.5, 1.5), c.y + rng.uniform(-1, 1), c.z + rng.uniform(-1.5, 1.5)}) +
                   "\n";
        obj += "usemtl thing\nf 5 6 7\n";
        // vec() writes "x, y, z": OBJ wants blanks.
        for (char& ch : obj)
            if (ch == ',') ch = ' ';
        std::string mtl = "newmtl lamp\nKd " + vec(color(0, 1), 256) + "\nKe " + vec(color(8, 30), 16) + "\n";
        mtl += "newmtl thing\nKd " + vec(color(0, 1), 256) + "\nKs " + vec(color(0, 0.8), 256) + "\nNs " +
               q(rng.int_in(1, 80), 1) + "\n";
        const int kind = rng.int_in(0, 3);  // 0 plain, 1 mirror (illum 3), 2 glass (d, Ni), 3 Fresnel glass (Tr, Tf)
        if (kind == 1) mtl += "illum 3\n";
        if (kind == 2) mtl += "Ni " + q(rng.uniform(1.2, 1.8), 256) + "\nd " + q(rng.uniform(0.2, 0.8), 256) + "\n";
        if (kind == 3)
            mtl += "Ni " + q(rng.uniform(1.2, 1.8), 256) + "\nTr " + q(rng.uniform(0.3, 0.9), 256) + "\nTf " +
                   vec(color(0.3, 1), 256) + "\nillum 7\n";
        for (char& ch : mtl)
            if (ch == ',') ch = ' ';
        out.files.emplace_back("lamp.obj", obj);
        out.files.emplace_back("lamp.mtl", mtl);
        objects += "<Mesh>" + comment("lamp") + "\nfile: lamp.obj\nmaterial: 1\nmtl: on\n<end>\n";
        ++n_objects;
    }

    std::string lights;
    const int n_points = rng.int_in(rng.chance(0.3) ? 0 : 1, 2);
    for (int k = 0; k < n_points; ++k) {
        lights += "<Light>\nposition: " + vec({rng.uniform(-6, 6), rng.uniform(3, 8), rng.uniform(-6, 6)}) +
                  "\ncolor: " + vec(color(0.2, 0.9), 256) + "\n<end>\n";
        ++n_lights;
    }
    if (!v12 && n_points == 0) {
        lights += "<Light>\nposition: 0, 8, 0\ncolor: 1, 1, 1\n<end>\n";
        ++n_lights;
    } else if (v12 && (n_points == 0 || rng.chance(0.6))) {
        const int jit = rng.int_in(0, 2);
        lights += "<AreaLight>" + comment("a rectangle") + "\ncorner: " +
                  vec({rng.uniform(-4, 2), rng.uniform(4, 7), rng.uniform(-4, 2)}) + "\nedge1: " +
                  vec({rng.uniform(1, 2.5), 0, rng.uniform(0, 0.5)}) + "\nedge2: " +
                  vec({rng.uniform(0, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(1, 2.5)}) + "\ncolor: " +
                  vec(color(0.5, 1.5), 256) + "\nsamples: " + std::to_string(rng.int_in(1, 3)) + ", " +
                  std::to_string(rng.int_in(1, 3)) + "\n" + (jit ? "jitter: " + onoff(jit == 1) + "\n" : "") +
                  "<end>\n";
        ++n_lights;
    }

    std::string camera;
    const double angle = rng.uniform(0, 6.283185307179586);
    const double dist = rng.uniform(9, 12);
    const P3 eye{qv(dist * std::cos(angle)), qv(rng.uniform(1, 4)), qv(dist * std::sin(angle))};
    const P3 target{qv(rng.uniform(-0.5, 0.5)), qv(rng.uniform(-0.5, 0.5)), qv(rng.uniform(-0.5, 0.5))};
    if (rng.chance(0.8) && v12) {
        camera = "<Camera>" + comment("look-at form") + "\nposition: " + vec(eye) + "\nlook at: " + vec(target) +
                 comment("target") + "\nup: 0, 1, 0\nfov: " + q(rng.uniform(35, 55), 16) + "\n<end>\n";
    } else {
        P3 d{target.x - eye.x, target.y - eye.y, target.z - eye.z};
        const double dl = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        d = {d.x / dl, d.y / dl, d.z / dl};
        P3 r{-d.z, 0, d.x};  // d × (0, 1, 0)
        const double rl = std::sqrt(r.x * r.x + r.z * r.z);
        r = {r.x / rl, 0, r.z / rl};
        const P3 u{r.y * d.z - r.z * d.y, r.z * d.x - r.x * d.z, r.x * d.y - r.y * d.x};
        char buf[512];
        std::snprintf(buf, sizeof buf,
                      "<Camera>\nposition: %s\ndirection: %.17g, %.17g, %.17g\nup direction: %.17g, %.17g, %.17g\n"
                      "right direction: %.17g, %.17g, %.17g\nzoom: %s\n<end>\n",
                      vec(eye).c_str(), d.x, d.y, d.z, u.x, u.y, u.z, r.x, r.y, r.z,
                      q(opt.height * rng.uniform(0.9, 1.4), 16).c_str());
        camera = buf;
    }

    std::string screen = "<Screen>\nwidth: " + std::to_string(opt.width) + "\nheight: " + std::to_string(opt.height) +
                         "\ndepth: " + std::to_string(rng.int_in(0, 3)) + comment("ray-tree depth") + "\n";
    if (v12) {
        const int k = rng.int_in(1, 3);
        if (k > 1 || rng.chance(0.5)) screen += "samples: " + std::to_string(k * k) + "\n";
        const int jit = rng.int_in(0, 2);
        if (jit) screen += "jitter: " + onoff(jit == 1) + "\n";
        if (rng.chance(0.7)) screen += "seed: " + std::to_string(static_cast<std::uint32_t>(rng.next())) + "\n";
        if (rng.chance(0.6)) screen += "background: " + vec(color(0, 0.6), 256) + comment("sky") + "\n";
        const int sh = rng.int_in(0, 2);
        if (sh) screen += "shadows: " + std::string(sh == 1 ? "hard" : "filtered") + "\n";
    }
    screen += "<end>\n";

    // Spot and directional lights (spot_light.hpp), from a generator of their own so that the
    // scenes drawn before these light kinds came stay as they were.
    if (v12) {
        Rng more(seed * 2654435761u + 0x5907u);
        if (more.chance(0.4)) {
            const double outer = more.uniform(15, 60);
            lights += "<SpotLight>\nposition: " + vec({more.uniform(-5, 5), more.uniform(4, 8), more.uniform(-5, 5)}) +
                      "\ndirection: " + vec({more.uniform(-0.5, 0.5), -1, more.uniform(-0.5, 0.5)}) +
                      "\ncolor: " + vec({more.uniform(0.3, 1.2), more.uniform(0.3, 1.2), more.uniform(0.3, 1.2)}, 256) +
                      "\nangle: " + q(outer, 16) +
                      (more.chance(0.7) ? "\ninner angle: " + q(outer * more.uniform(0, 1), 16) : std::string()) +
                      "\n<end>\n";
            ++n_lights;
        }
        if (more.chance(0.3)) {
            lights += "<DirectionalLight>\ndirection: " + vec({more.uniform(-0.6, 0.6), -1, more.uniform(-0.6, 0.6)}) +
                      "\ncolor: " + vec({more.uniform(0.1, 0.6), more.uniform(0.1, 0.6), more.uniform(0.1, 0.6)}, 256) +
                      "\n<end>\n";
            ++n_lights;
        }
    }

    std::string text = v12 ? "scene file version 1.2\n" : "scene file version 1.0\n";
    if (rng.chance(0.5) && v12) text += "# random scene " + std::to_string(seed) + "\n";
    if (rng.chance(0.5) || !v12) text += "Number of lights: " + std::to_string(n_lights) + "\n";
    if (rng.chance(0.5) || !v12)
        text += "Number of objects: " + std::to_string(n_objects) + comment("spheres + triangles") + "\n";
    if (rng.chance(0.5) || !v12) text += "Number of materials: " + std::to_string(n_mats) + "\n";
    text += "\n";
    std::string all_mats;
    for (const std::string& m : mats) all_mats += m;
    if (rng.chance(0.5)) text += camera + screen + all_mats + lights + objects;
    else text += objects + lights + (v12 ? "# the camera comes late\n" : "") + camera + all_mats + screen;
    out.text = text;
    return out;
}

}  // namespace random12
