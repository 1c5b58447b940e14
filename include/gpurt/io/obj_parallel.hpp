#pragma once
/// \file io/obj_parallel.hpp
/// The OBJ reader on every core (issue 16, part 4): the geometry lines of an OBJ text (`v`,
/// `vn`, `vt`, `f`) parsed in bands on up to 16 threads into the same arrays tinyobjloader's
/// LoadObj makes, and everything else (mtllib, usemtl, groups, unknown lines) through LoadObj
/// itself, so that materials are looked up exactly as before. Debian has no multi-threaded
/// OBJ library, so this is gpurt's own; tinyobjloader stays the reference: the numbers are
/// read with its rules (obj_parse_double: the same arithmetic, so the same floats), quads are
/// split along its shorter diagonal, and the unit tests compare both on random texts and on
/// every mesh of ../shared/meshes.
///
/// It covers what real meshes hold; anything else makes obj_parse_parallel return false and
/// io/obj.hpp takes the serial path (scan, then LoadObj), which reports errors with their
/// lines as before: a face of more than four corners (tinyobjloader ear-clips those), a line
/// the scan would refuse (too long, a NUL byte, a bad face corner), or a bound exceeded.
#include "gpurt/io/read_file.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <sys/resource.h>

#include <tiny_obj_loader.h>

namespace gpurt::detail {

/// tinyobjloader's number reader (its tryParseDouble), rewritten with the same arithmetic:
/// digits accumulated in a double, fraction digits added times 10^-k, the exponent applied as
/// ldexp(m · 5^e, e). Reads [s, e); false where tinyobjloader fails (the caller then keeps
/// its default). Not correctly rounded, like the original, and on purpose: it must give the
/// same floats.
inline bool obj_parse_double(const char* s, const char* e, double* result) {
    if (s >= e) return false;
    const auto digit = [](char c) { return c >= '0' && c <= '9'; };
    double mantissa = 0.0;
    int exponent = 0;
    char sign = '+', exp_sign = '+';
    const char* c = s;
    int read = 0;
    bool leading_dot = false;
    if (*c == '+' || *c == '-') {
        sign = *c++;
        if (c != e && *c == '.') leading_dot = true;
    } else if (digit(*c)) {
    } else if (*c == '.') {
        leading_dot = true;
    } else {
        return false;
    }
    if (!leading_dot) {
        while (c != e && digit(*c)) {
            mantissa *= 10;
            mantissa += static_cast<int>(*c - '0');
            ++c;
            ++read;
        }
        if (read == 0) return false;
    }
    if (c != e) {
        bool exponent_next = false;
        if (*c == '.') {
            ++c;
            read = 1;
            static const double pow_lut[] = {1.0, 0.1, 0.01, 0.001, 0.0001, 0.00001, 0.000001, 0.0000001};
            while (c != e && digit(*c)) {
                mantissa += static_cast<int>(*c - '0') * (read < 8 ? pow_lut[read] : std::pow(10.0, -read));
                ++read;
                ++c;
            }
            exponent_next = c != e;
        } else {
            exponent_next = *c == 'e' || *c == 'E';
        }
        if (exponent_next && (*c == 'e' || *c == 'E')) {
            ++c;
            if (c != e && (*c == '+' || *c == '-')) {
                exp_sign = *c++;
            } else if (!(c != e && digit(*c))) {
                return false;  // an empty exponent
            }
            read = 0;
            while (c != e && digit(*c)) {
                if (exponent > std::numeric_limits<int>::max() / 10) return false;
                // tinyobjloader's int arithmetic wraps past INT_MAX (2147483648 becomes
                // -2147483648); done in unsigned here, where the wrap is defined.
                exponent = static_cast<int>(static_cast<unsigned>(exponent) * 10u + static_cast<unsigned>(*c - '0'));
                ++c;
                ++read;
            }
            if (exp_sign == '-') exponent = static_cast<int>(0u - static_cast<unsigned>(exponent));
            if (read == 0) return false;
        }
    }
    *result = (sign == '+' ? 1 : -1) * (exponent ? std::ldexp(mantissa * std::pow(5.0, exponent), exponent) : mantissa);
    return true;
}

/// tinyobjloader's parseReal: skips blanks, reads the token up to the next blank, the default
/// where it is no number.
inline float obj_real(const char*& p, const char* e, double fallback = 0.0) {
    while (p < e && (*p == ' ' || *p == '\t')) ++p;
    const char* end = p;
    while (end < e && *end != ' ' && *end != '\t' && *end != '\r') ++end;
    double v = fallback;
    obj_parse_double(p, end, &v);
    p = end;
    return static_cast<float>(v);
}

/// What one band of lines holds, counted before any is parsed.
struct ObjBand {
    const char* begin = nullptr;
    const char* end = nullptr;
    std::uint64_t v = 0, vn = 0, vt = 0;  ///< lines of each kind
    std::uint64_t triangles = 0;          ///< that the band's faces make (3 corners: 1, 4: 2)
    std::uint64_t usemtl = 0;             ///< usemtl lines
    std::string other;                    ///< the lines LoadObj reads (markers after usemtl)
    bool unsupported = false;             ///< a line only the serial path takes
};

/// A band asks for the cancel hook once per this many bytes it passes and once at its end.
constexpr std::size_t k_obj_tick_bytes = std::size_t(1) << 18;

/// Calls f(b, e) for each line of [begin, end) with tinyobjloader's rules (ends at \n, \r or
/// \r\n; b after leading blanks), or returns false at once for a line the scan refuses;
/// calls tick() per k_obj_tick_bytes passed and once when all lines are done.
template <class F, class Tick>
bool obj_band_lines(const char* begin, const char* end, std::size_t max_line, F&& f, Tick&& tick) {
    const char* i = begin;
    const char* mark = begin;  // tick() once per k_obj_tick_bytes passed
    while (i < end) {
        if (static_cast<std::size_t>(i - mark) >= k_obj_tick_bytes) {
            mark = i;
            tick();
        }
        const char* e = i;
        while (e < end && *e != '\n' && *e != '\r') ++e;
        if (static_cast<std::size_t>(e - i) > max_line || (e > i && std::memchr(i, '\0', e - i) != nullptr))
            return false;
        const char* b = i;
        while (b < e && (*b == ' ' || *b == '\t')) ++b;
        if (!f(b, e)) return false;
        i = e;
        if (i < end && *i == '\r' && i + 1 < end && i[1] == '\n') ++i;
        ++i;
    }
    tick();
    return true;
}

enum class ObjLine { blank, v, vn, vt, f, dropped, usemtl, other };

inline ObjLine obj_line_kind(const char* b, const char* e) {
    const auto at = [&](std::ptrdiff_t k) { return b + k < e ? b[k] : '\0'; };
    const auto blank = [](char c) { return c == ' ' || c == '\t'; };
    const char c0 = at(0), c1 = at(1), c2 = at(2);
    if (c0 == '\0' || c0 == '#') return ObjLine::blank;
    if (c0 == 'v' && blank(c1)) return ObjLine::v;
    if (c0 == 'v' && c1 == 'n' && blank(c2)) return ObjLine::vn;
    if (c0 == 'v' && c1 == 't' && blank(c2)) return ObjLine::vt;
    if (c0 == 'f' && blank(c1)) return ObjLine::f;
    // What io/obj.hpp's scan turns into comments: tags, vertex weights, points and lines.
    if ((c0 == 't' || c0 == 'p' || c0 == 'l') && blank(c1)) return ObjLine::dropped;
    if (c0 == 'v' && c1 == 'w' && blank(c2)) return ObjLine::dropped;
    if (e - b >= 6 && std::memcmp(b, "usemtl", 6) == 0) return ObjLine::usemtl;
    return ObjLine::other;
}

/// One face corner "v", "v/vt", "v//vn" or "v/vt/vn": its three indices as written (0 where
/// absent), or false for any other form or a number that is not a non-zero integer of at
/// most 18 digits.
inline bool obj_corner(const char* s, const char* e, long long (&idx)[3]) {
    int part = 0;
    idx[0] = idx[1] = idx[2] = 0;
    bool present[3] = {false, false, false};
    const char* p = s;
    while (true) {
        const char* q = p;
        while (q < e && *q != '/') ++q;
        if (part > 2) return false;
        if (q > p) {
            bool neg = *p == '-';
            const char* d = p + (neg ? 1 : 0);
            if (d == q || q - d > 18) return false;
            long long v = 0;
            for (; d < q; ++d) {
                if (*d < '0' || *d > '9') return false;
                v = v * 10 + (*d - '0');
            }
            if (v == 0) return false;
            idx[part] = neg ? -v : v;
            present[part] = true;
        }
        if (q == e) break;
        p = q + 1;
        ++part;
    }
    // v; v/vt; v//vn; v/vt/vn — every written part present, vt empty only in v//vn.
    if (!present[0]) return false;
    if (part == 1 && !present[1]) return false;
    if (part == 2 && !present[2]) return false;
    return true;
}

/// An index as written to a 0-based one, with `defined` elements before the line; -2 when
/// it is out of range (the serial path reports it), -1 when absent.
inline long long obj_fix(long long idx, std::uint64_t defined) {
    if (idx == 0) return -1;
    const long long n = static_cast<long long>(defined);
    const long long r = idx > 0 ? idx - 1 : n + idx;
    return r >= 0 && r < n ? r : -2;
}

/// Parses `text` (prepared by obj_prepare_text) into what tinyobj::LoadObj(triangulate =
/// true) gives: attrib's positions, normals and texture coordinates, one shape of triangles
/// with their material ids, and the materials read through `reader`. Returns false, having
/// changed nothing the caller keeps, where the serial path must take the text (see the file
/// comment); throws what `reader` throws and Cancelled. A band is at least `band_bytes` of
/// text, and there are at most `max_bands` (0: one per hardware thread, at most 16); the
/// tests make many bands of small texts.
inline bool obj_parse_parallel(const std::string& text, std::size_t max_triangles, std::size_t max_face_vertices,
                               std::size_t max_line, const ReadControl& control, tinyobj::MaterialReader* reader,
                               tinyobj::attrib_t* attrib, std::vector<tinyobj::shape_t>* shapes,
                               std::vector<tinyobj::material_t>* materials, std::string* warn, std::string* err,
                               std::size_t band_bytes = std::size_t(1) << 18, unsigned max_bands = 0) {
    (void)max_face_vertices;  // faces of more than 4 corners go to the serial path anyway
    // Under an address-space limit (ulimit -v, RLIMIT_AS) the serial path reads the file: each
    // thread here reserves a stack, and the first allocation on it a malloc arena of 64 MiB of
    // address space, which a limit sized by the input (docs/robustness.md) cannot pay for.
    if (max_bands == 0) {
        struct rlimit as {};
        if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) return false;
    }
    const char* const data = text.data();
    const std::size_t size = text.size();
    const unsigned hw = max_bands > 0 ? max_bands : std::min(16u, std::max(1u, std::thread::hardware_concurrency()));
    const std::size_t band_count =
        std::max<std::size_t>(1, std::min<std::size_t>(hw, size / std::max<std::size_t>(band_bytes, 1)));
    std::vector<ObjBand> bands(band_count);
    // Bands start after a \n (always the end of a line, alone or in \r\n).
    std::size_t from = 0;
    for (std::size_t b = 0; b < band_count; ++b) {
        std::size_t to = b + 1 == band_count ? size : std::max(from, size * (b + 1) / band_count);
        while (to < size && data[to - 1] != '\n') ++to;
        bands[b].begin = data + from;
        bands[b].end = data + to;
        from = to;
    }
    std::atomic<bool> stop{false};
    // Runs job(b, tick) for every band on its own thread while this thread asks the cancel
    // hook once per tick (a band calls tick() per k_obj_tick_bytes it has passed and at its
    // end), so the hook is asked at least as often as the serial reader asks it (per MiB),
    // from this thread only, and as often on any machine; true when every job returned true.
    const auto run_bands = [&](auto&& job) {
        std::vector<char> ok(band_count, 0);
        std::vector<std::thread> workers;
        std::mutex m;
        std::condition_variable wake;
        std::size_t ticks = 0, asked = 0, done = 0;
        std::exception_ptr hook_error;
        const auto tick = [&] {
            {
                std::lock_guard<std::mutex> lock(m);
                ++ticks;
            }
            wake.notify_one();
        };
        const auto run = [&](std::size_t b) {
            try {
                ok[b] = job(b, tick) ? 1 : 0;
            } catch (...) { ok[b] = 0; }
            {
                std::lock_guard<std::mutex> lock(m);
                ++done;
            }
            wake.notify_one();
        };
        workers.reserve(band_count);  // before any thread starts: only a thread's start can fail below
        for (std::size_t b = 0; b < band_count; ++b) {
            try {
                workers.emplace_back(run, b);
            } catch (...) {  // no thread (system_error, or bad_alloc for its state)
                run(b);      // this band here, its ticks asked below
            }
        }
        std::unique_lock<std::mutex> lock(m);
        for (;;) {
            // Once stopped, only the bands' end is waited for.
            wake.wait(lock, [&] { return (asked < ticks && !stop) || done == band_count; });
            while (asked < ticks && !stop) {
                ++asked;
                lock.unlock();
                try {
                    if (control.cancelled()) stop = true;
                } catch (...) {  // a hook that throws: its exception, once the bands stop
                    hook_error = std::current_exception();
                    stop = true;
                }
                lock.lock();
            }
            if (done == band_count) break;
        }
        lock.unlock();
        for (std::thread& t : workers) t.join();
        if (hook_error) std::rethrow_exception(hook_error);
        if (stop) GPURT_THROW(Cancelled, "reading the input was cancelled");
        for (char k : ok)
            if (!k) return false;
        return true;
    };

    // Pass 1: count each band's lines; keep the lines LoadObj reads.
    const bool counted = run_bands([&](std::size_t bi, auto&& tick) {
        ObjBand& band = bands[bi];
        return obj_band_lines(
            band.begin, band.end, max_line,
            [&](const char* b, const char* e) {
                if (stop) return false;
                switch (obj_line_kind(b, e)) {
                    case ObjLine::blank:
                    case ObjLine::dropped: break;
                    case ObjLine::v: ++band.v; break;
                    case ObjLine::vn: ++band.vn; break;
                    case ObjLine::vt: ++band.vt; break;
                    case ObjLine::f: {
                        std::size_t corners = 0;
                        for (const char* p = b + 1; p < e;) {
                            while (p < e && (*p == ' ' || *p == '\t')) ++p;
                            if (p == e) break;
                            while (p < e && *p != ' ' && *p != '\t') ++p;
                            ++corners;
                        }
                        if (corners > 4) return false;
                        if (corners >= 3) band.triangles += corners - 2;
                        break;
                    }
                    case ObjLine::usemtl:
                        ++band.usemtl;
                        band.other.append(b, e);
                        band.other += "\nf 1 1 1\n";  // its material id comes back on this face
                        break;
                    case ObjLine::other:
                        band.other.append(b, e);
                        band.other += '\n';
                        break;
                }
                return true;
            },
            tick);
    });
    if (!counted) return false;
    std::uint64_t v = 0, vn = 0, vt = 0, triangles = 0, usemtl = 0;
    std::vector<std::uint64_t> v0(band_count), vn0(band_count), vt0(band_count), tri0(band_count), mtl0(band_count);
    for (std::size_t b = 0; b < band_count; ++b) {
        v0[b] = v, vn0[b] = vn, vt0[b] = vt, tri0[b] = triangles, mtl0[b] = usemtl;
        v += bands[b].v, vn += bands[b].vn, vt += bands[b].vt, triangles += bands[b].triangles;
        usemtl += bands[b].usemtl;
    }
    if (triangles > max_triangles || (v + 2) / 3 > max_triangles ||
        usemtl > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
        return false;

    // Pass 2: positions, normals and texture coordinates at their bands' offsets.
    std::vector<float> pos(3 * v), nor(3 * vn), tex(2 * vt);
    const bool read_vertices = run_bands([&](std::size_t bi, auto&& tick) {
        const ObjBand& band = bands[bi];
        float* pv = pos.data() + 3 * v0[bi];
        float* pn = nor.data() + 3 * vn0[bi];
        float* pt = tex.data() + 2 * vt0[bi];
        return obj_band_lines(
            band.begin, band.end, max_line,
            [&](const char* b, const char* e) {
                if (stop) return false;
                const ObjLine kind = obj_line_kind(b, e);
                if (kind == ObjLine::v) {
                    const char* p = b + 2;
                    for (int k = 0; k < 3; ++k) *pv++ = obj_real(p, e);
                } else if (kind == ObjLine::vn) {
                    const char* p = b + 3;
                    for (int k = 0; k < 3; ++k) *pn++ = obj_real(p, e);
                } else if (kind == ObjLine::vt) {
                    const char* p = b + 3;
                    for (int k = 0; k < 2; ++k) *pt++ = obj_real(p, e);
                }
                return true;
            },
            tick);
    });
    if (!read_vertices) return false;

    // Pass 3: faces, checked as the scan checks them, quads split as LoadObj splits them.
    tinyobj::shape_t shape;
    shape.mesh.indices.resize(3 * triangles);
    shape.mesh.num_face_vertices.assign(triangles, 3);
    shape.mesh.material_ids.resize(triangles);
    const bool read_faces = run_bands([&](std::size_t bi, auto&& tick) {
        const ObjBand& band = bands[bi];
        std::uint64_t nv = v0[bi], nn = vn0[bi], nt = vt0[bi], mtl = mtl0[bi];
        std::uint64_t t = tri0[bi];
        // Until LoadObj has read the other lines, a face's material is the count of usemtl
        // lines before it (0: none, so no material).
        int material = static_cast<int>(mtl);
        return obj_band_lines(
            band.begin, band.end, max_line,
            [&](const char* b, const char* e) {
                if (stop) return false;
                switch (obj_line_kind(b, e)) {
                    case ObjLine::v: ++nv; break;
                    case ObjLine::vn: ++nn; break;
                    case ObjLine::vt: ++nt; break;
                    case ObjLine::usemtl: material = static_cast<int>(++mtl); break;
                    case ObjLine::f: {
                        tinyobj::index_t c[4];
                        int corners = 0;
                        for (const char* p = b + 1; p < e;) {
                            while (p < e && (*p == ' ' || *p == '\t')) ++p;
                            if (p == e) break;
                            const char* s = p;
                            while (p < e && *p != ' ' && *p != '\t') ++p;
                            long long idx[3];
                            if (!obj_corner(s, p, idx)) return false;
                            const long long vi = obj_fix(idx[0], nv), ti = obj_fix(idx[1], nt),
                                            ni = obj_fix(idx[2], nn);
                            if (vi < 0 || ti == -2 || ni == -2) return false;
                            c[corners].vertex_index = static_cast<int>(vi);
                            c[corners].texcoord_index = static_cast<int>(ti);
                            c[corners].normal_index = static_cast<int>(ni);
                            ++corners;
                        }
                        if (corners < 3) break;  // LoadObj drops it ("degenerated face")
                        tinyobj::index_t* out = shape.mesh.indices.data() + 3 * t;
                        int* mat = shape.mesh.material_ids.data() + t;
                        if (corners == 3) {
                            out[0] = c[0], out[1] = c[1], out[2] = c[2];
                            mat[0] = material;
                            t += 1;
                        } else {
                            // The shorter diagonal, in floats, as LoadObj computes it.
                            const float* a = pos.data() + 3 * c[0].vertex_index;
                            const float* p1 = pos.data() + 3 * c[1].vertex_index;
                            const float* p2 = pos.data() + 3 * c[2].vertex_index;
                            const float* p3 = pos.data() + 3 * c[3].vertex_index;
                            const float e02x = p2[0] - a[0], e02y = p2[1] - a[1], e02z = p2[2] - a[2];
                            const float e13x = p3[0] - p1[0], e13y = p3[1] - p1[1], e13z = p3[2] - p1[2];
                            const float sqr02 = e02x * e02x + e02y * e02y + e02z * e02z;
                            const float sqr13 = e13x * e13x + e13y * e13y + e13z * e13z;
                            if (sqr02 < sqr13) {
                                out[0] = c[0], out[1] = c[1], out[2] = c[2], out[3] = c[0], out[4] = c[2],
                                out[5] = c[3];
                            } else {
                                out[0] = c[0], out[1] = c[1], out[2] = c[3], out[3] = c[1], out[4] = c[2],
                                out[5] = c[3];
                            }
                            mat[0] = mat[1] = material;
                            t += 2;
                        }
                        break;
                    }
                    default: break;
                }
                return true;
            },
            tick);
    });
    if (!read_faces) return false;
    control.check();

    // The other lines through LoadObj, after every check of the serial scan has passed (its
    // errors come first there too): materials as LoadObj loads and looks them up. Each
    // usemtl line is followed by a one-triangle face whose material id is the one LoadObj
    // gives the faces after it.
    std::string rest = "v 0 0 0\n";
    for (const ObjBand& band : bands) rest += band.other;
    tinyobj::attrib_t rest_attrib;
    std::vector<tinyobj::shape_t> rest_shapes;
    std::vector<tinyobj::material_t> rest_materials;
    std::string rest_warn, rest_err;
    std::istringstream rest_in(rest);
    if (!tinyobj::LoadObj(&rest_attrib, &rest_shapes, &rest_materials, &rest_warn, &rest_err, &rest_in, reader, true,
                          false))
        return false;
    std::vector<int> marker_material;
    for (const tinyobj::shape_t& s : rest_shapes)
        marker_material.insert(marker_material.end(), s.mesh.material_ids.begin(), s.mesh.material_ids.end());
    if (marker_material.size() != usemtl) return false;
    for (int& m : shape.mesh.material_ids) m = m == 0 ? -1 : marker_material[static_cast<std::size_t>(m) - 1];
    control.check();

    attrib->vertices = std::move(pos);
    attrib->normals = std::move(nor);
    attrib->texcoords = std::move(tex);
    shapes->clear();
    if (triangles > 0) shapes->push_back(std::move(shape));
    *materials = std::move(rest_materials);
    if (warn) *warn += rest_warn;
    if (err) *err += rest_err;
    return true;
}

}  // namespace gpurt::detail
