#pragma once
/// \file io/scene_keys.hpp
/// The table of the scene file format (SPEC §1, docs/scene-format.md): each block's tag, its
/// keys and their kinds, the range check of each key on its own line, and the lookup of a
/// key by name (so that a key added in the middle of a block shifts nothing). Unknown tags
/// and keys get a "did you mean" from the table (closest by edit distance, any case).
/// Host-only; never prints.
#include "gpurt/area_light.hpp"
#include "gpurt/config.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/scene.hpp"
#include "gpurt/shapes/shape_table.hpp"
#include "gpurt/io/scene_lexer.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace gpurt {
namespace detail {

/// Kind of value a key holds.
enum class SceneKind {
    vec3,
    vertices,  ///< "x, y, z; x, y, z; x, y, z" (triangle vertices, and normals from 1.2)
    number,
    integer,
    text,
    vec3_or_number,
    on_off,        ///< "on" or "off" (1.2)
    word,          ///< one word of a fixed set, checked by scene_check_field (1.2: shadows)
    integer_pair,  ///< "n1, n2" (1.2: area light samples)
};

/// Which form of <Camera> a key belongs to (SPEC §8.0: the two forms don't mix).
enum SceneForm { form_any = 0, form_vectors = 1, form_look_at = 2 };

struct SceneKey {
    const char* name;
    SceneKind kind;
    bool optional = false;  ///< <Mesh> (version 1.1) and every key of version 1.2
    bool v12 = false;       ///< the key needs scene file version 1.2 (SPEC §8)
    int form = form_any;    ///< <Camera> only: the form it belongs to
    bool v13 = false;       ///< the key needs scene file version 1.3 (docs/scene-format.md)
};

/// The block types of SPEC §1 and their keys, in the order the docs list them; <Mesh> from
/// version 1.1, <AreaLight>, <SpotLight> and <DirectionalLight> from 1.2; from 1.3 one block
/// per kind of shapes/shape_table.hpp that has a tag (tag_shape_first + kind), and <CSG>.
enum SceneTag {
    tag_camera,
    tag_screen,
    tag_light,
    tag_material,
    tag_sphere,
    tag_triangle,
    tag_mesh,
    tag_area_light,
    tag_spot_light,
    tag_directional_light,
    tag_shape_first,
    tag_csg = tag_shape_first + k_shape_block_count,
    tag_count
};

/// True for the block of a primitive of the shape table.
inline bool scene_is_shape_tag(int tag) { return tag >= tag_shape_first && tag < tag_csg; }

/// Largest key count of a block.
constexpr int k_scene_max_keys = 12;

struct SceneTagSpec {
    const char* tag;   ///< "<Camera>"
    const char* noun;  ///< "camera", used in messages
    int key_count;
    SceneKey keys[k_scene_max_keys];
};

/// Scene file versions this reader reads, as numbers (1.0 -> 10).
constexpr int k_scene_v10 = 10, k_scene_v11 = 11, k_scene_v12 = 12, k_scene_v13 = 13;

/// The keys every primitive block of 1.3 has after its own: those of <Mesh> (material, color,
/// position, scale, rotation) and `name` (a named object is a CSG operand, not drawn alone).
constexpr int k_shape_common_keys = 6;

/// SceneKind of a shape key.
inline SceneKind scene_kind_of(ShapeKeyKind k) {
    return k == ShapeKeyKind::vec3     ? SceneKind::vec3
           : k == ShapeKeyKind::number ? SceneKind::number
                                       : SceneKind::on_off;
}

/// The table entry of a 1.3 block (made from the shape table once).
inline SceneTagSpec scene_shape_tag_spec(int tag) {
    SceneTagSpec spec{};
    if (tag == tag_csg) {
        spec.tag = "<CSG>";
        spec.noun = "CSG";
        spec.key_count = 3;
        spec.keys[0] = {"operation", SceneKind::word, false, false, form_any, true};
        spec.keys[1] = {"operands", SceneKind::text, false, false, form_any, true};
        spec.keys[2] = {"name", SceneKind::text, true, false, form_any, true};
        return spec;
    }
    const ShapeKindInfo& info = shape_kind_info(static_cast<std::uint32_t>(tag - tag_shape_first));
    spec.tag = info.tag;
    spec.noun = info.noun;
    int k = 0;
    for (int i = 0; i < info.key_count; ++i)
        spec.keys[k++] = {
            info.keys[i].name, scene_kind_of(info.keys[i].kind), info.keys[i].optional, false, form_any, true};
    spec.keys[k++] = {"material", SceneKind::integer, false, false, form_any, true};
    spec.keys[k++] = {"color", SceneKind::vec3, true, false, form_any, true};
    spec.keys[k++] = {"position", SceneKind::vec3, true, false, form_any, true};
    spec.keys[k++] = {"scale", SceneKind::vec3_or_number, true, false, form_any, true};
    spec.keys[k++] = {"rotation", SceneKind::vec3, true, false, form_any, true};
    spec.keys[k++] = {"name", SceneKind::text, true, false, form_any, true};
    spec.key_count = k;
    return spec;
}

inline const SceneTagSpec& scene_tag_spec(int tag) {
    // The vector form of <Camera> is "required" unless a file of version 1.2 uses the look-at
    // form: parse_scene_text decides which form an object uses.
    static const SceneTagSpec specs[tag_count] = {
        {"<Camera>",
         "camera",
         8,
         {{"position", SceneKind::vec3},
          {"direction", SceneKind::vec3, false, false, form_vectors},
          {"up direction", SceneKind::vec3, false, false, form_vectors},
          {"right direction", SceneKind::vec3, false, false, form_vectors},
          {"zoom", SceneKind::number, false, false, form_vectors},
          {"look at", SceneKind::vec3, false, true, form_look_at},
          {"up", SceneKind::vec3, false, true, form_look_at},
          {"fov", SceneKind::number, false, true, form_look_at}}},
        {"<Screen>",
         "screen",
         8,
         {{"width", SceneKind::integer},
          {"height", SceneKind::integer},
          {"depth", SceneKind::integer},
          {"samples", SceneKind::integer, true, true},
          {"jitter", SceneKind::on_off, true, true},
          {"seed", SceneKind::integer, true, true},
          {"background", SceneKind::vec3, true, true},
          {"shadows", SceneKind::word, true, true}}},
        {"<Light>", "light", 2, {{"position", SceneKind::vec3}, {"color", SceneKind::vec3}}},
        {"<Material>",
         "material",
         9,
         {{"shininess", SceneKind::number},
          {"specular", SceneKind::number},
          {"reflection", SceneKind::number},
          {"refraction", SceneKind::number},
          {"transparency", SceneKind::number},
          {"checker", SceneKind::vec3, true, true},
          {"checker size", SceneKind::number, true, true},
          {"fresnel", SceneKind::on_off, true, true},
          {"absorption", SceneKind::vec3, true, true}}},
        {"<Sphere>",
         "sphere",
         5,
         {{"position", SceneKind::vec3},
          {"radius", SceneKind::number},
          {"color", SceneKind::vec3},
          {"material", SceneKind::integer},
          {"name", SceneKind::text, true, false, form_any, true}}},
        {"<Triangle>",
         "triangle",
         4,
         {{"vertices", SceneKind::vertices},
          {"color", SceneKind::vec3},
          {"material", SceneKind::integer},
          {"normals", SceneKind::vertices, true, true}}},
        {"<Mesh>",
         "mesh",
         9,
         {{"file", SceneKind::text},
          {"material", SceneKind::integer},
          {"color", SceneKind::vec3, true},
          {"position", SceneKind::vec3, true},
          {"scale", SceneKind::vec3_or_number, true},
          {"rotation", SceneKind::vec3, true},
          {"smooth", SceneKind::on_off, true, true},
          {"texture", SceneKind::text, true, true},
          {"mtl", SceneKind::on_off, true, true}}},
        {"<AreaLight>",
         "area light",
         6,
         {{"corner", SceneKind::vec3},
          {"edge1", SceneKind::vec3},
          {"edge2", SceneKind::vec3},
          {"color", SceneKind::vec3},
          {"samples", SceneKind::integer_pair},
          {"jitter", SceneKind::on_off, true}}},
        {"<SpotLight>",
         "spot light",
         5,
         {{"position", SceneKind::vec3},
          {"direction", SceneKind::vec3},
          {"color", SceneKind::vec3},
          {"angle", SceneKind::number},
          {"inner angle", SceneKind::number, true}}},
        {"<DirectionalLight>", "directional light", 2, {{"direction", SceneKind::vec3}, {"color", SceneKind::vec3}}},
    };
    static const auto more = [] {
        struct More {
            SceneTagSpec specs[tag_count - tag_shape_first];
        } m{};
        for (int t = tag_shape_first; t < tag_count; ++t) m.specs[t - tag_shape_first] = scene_shape_tag_spec(t);
        return m;
    }();
    return tag < tag_shape_first ? specs[tag] : more.specs[tag - tag_shape_first];
}

/// True when a file of `version` may use key `key` (1.2 keys only in 1.2 files and later, 1.3
/// keys only in 1.3 files).
inline bool scene_key_allowed(const SceneKey& key, int version) {
    return (!key.v12 || version >= k_scene_v12) && (!key.v13 || version >= k_scene_v13);
}

/// The block's keys a file of `version` may use, comma-separated; only the required ones
/// when `required_only` (for <Camera>: those of `form`, with position).
inline std::string scene_key_list(const SceneTagSpec& spec, bool required_only = false, int version = k_scene_v10,
                                  int form = form_vectors) {
    std::string out;
    for (int k = 0; k < spec.key_count; ++k) {
        const SceneKey& key = spec.keys[k];
        if (!scene_key_allowed(key, version)) continue;
        if (required_only && (key.optional || (key.form != form_any && key.form != form))) continue;
        out += (out.empty() ? "" : ", ") + std::string(key.name);
    }
    return out;
}

/// Number of block types a file of this version may use (<Mesh> from 1.1 on, <AreaLight>
/// from 1.2 on, the primitives and <CSG> from 1.3 on).
inline int scene_tag_count(int version) {
    return version >= k_scene_v13   ? tag_count
           : version >= k_scene_v12 ? tag_shape_first
           : version >= k_scene_v11 ? tag_area_light
                                    : tag_mesh;
}

inline std::string scene_tag_list(int version) {
    std::string out;
    for (int t = 0; t < scene_tag_count(version); ++t) out += (t ? ", " : "") + std::string(scene_tag_spec(t).tag);
    return out;
}

/// Folder of scene file `name` ("" for a bare file name), for mesh paths relative to it.

/// One parsed key of the object being read.
struct SceneField {
    bool set = false;
    int line = 0;
    Vec3 v[3];
    float number = 0.0f;
    long long integer = 0;  ///< also 1/0 for on/off, the first of an integer pair
    long long integer2 = 0; ///< the second of an integer pair
    std::string_view text;  ///< the value as written, for messages
};

/// Range checks of one key, made on its own line as soon as it is read.

/// The keys read so far of the object being read, looked up by name in the block's table.
class SceneFields {
public:
    explicit SceneFields(int tag = 0) : tag_(tag) {}
    void reset(int tag) {
        tag_ = tag;
        for (SceneField& f : fields_) f = SceneField{};
    }
    SceneField& at(int k) { return fields_[k]; }
    /// The field of key `name` of this block; a name not in the table is a bug of gpurt.
    const SceneField& operator[](const char* name) const { return fields_[index(name)]; }

private:
    int index(const char* name) const {
        const SceneTagSpec& spec = scene_tag_spec(tag_);
        for (int k = 0; k < spec.key_count; ++k)
            if (std::strcmp(spec.keys[k].name, name) == 0) return k;
        throw std::logic_error(std::string("gpurt: ") + spec.tag + " has no key '" + name + "'");
    }
    int tag_;
    SceneField fields_[k_scene_max_keys];
};

/// Index of key `key` in `spec`, -1 when the block has no such key.
inline int scene_key_index(const SceneTagSpec& spec, const std::string& key) {
    for (int k = 0; k < spec.key_count; ++k)
        if (key == spec.keys[k].name) return k;
    return -1;
}

/// Levenshtein distance of `a` and `b`, letters compared without case.
inline std::size_t scene_edit_distance(std::string_view a, std::string_view b) {
    const auto low = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; };
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (low(a[i - 1]) == low(b[j - 1]) ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

/// "; did you mean 'X'?" for the candidate closest to `word` (edit distance, any case),
/// when it is close: at most a third of the word's length away, and at least one letter;
/// "" otherwise (and for words longer than 64 bytes, which no key or tag is).
inline std::string scene_suggestion(std::string_view word, const std::vector<std::string>& candidates) {
    if (word.size() > 64) return {};
    std::size_t best = static_cast<std::size_t>(-1);
    const std::string* pick = nullptr;
    for (const std::string& c : candidates) {
        const std::size_t d = scene_edit_distance(word, c);
        if (d < best) {
            best = d;
            pick = &c;
        }
    }
    if (!pick || best > std::max<std::size_t>(1, word.size() / 3)) return {};
    return "; did you mean '" + *pick + "'?";
}

inline void scene_check_field(int tag, const std::string& key, const SceneField& f, const SceneCtx& ctx) {
    const std::string got = scene_show(f.text);
    auto nonneg3 = [&](const char* what) {
        const Vec3& c = f.v[0];
        if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f)
            ctx.fail(std::string(what) + " components must be >= 0, got " + got);
    };
    switch (tag) {
        case tag_camera:
            if (key == "zoom") {
                if (!(f.number > 0.0f)) ctx.fail("camera zoom must be > 0, got " + got);
            } else if (key == "fov") {
                if (!(f.number > 0.0f && f.number < 180.0f))
                    ctx.fail("camera fov (vertical field of view in degrees) must be > 0 and < 180, got " + got);
            } else if (key != "position" && key != "look at") {
                const Vec3& v = f.v[0];
                if (v.x == 0.0f && v.y == 0.0f && v.z == 0.0f)
                    ctx.fail("camera " + key + " must be a non-zero vector, got " + got);
            }
            break;
        case tag_screen: {
            const long long lo = key == "depth" ? 0 : 1;
            const long long hi = key == "depth" ? k_max_depth : k_max_image_side;
            if (key == "samples") {
                if (sample_grid_side(static_cast<int>(std::max(-1LL, std::min<long long>(f.integer, k_max_samples + 1)))) == 0)
                    ctx.fail("screen samples must be a square k*k in 1.." + std::to_string(k_max_samples) +
                             " (1, 4, 9, 16, ...), got " + got);
            } else if (key == "seed") {
                if (f.integer < 0 || f.integer > 4294967295LL)
                    ctx.fail("screen seed must be an integer in 0..4294967295, got " + got);
            } else if (key == "background") {
                nonneg3("screen background");
            } else if (key == "shadows") {
                if (f.text != "hard" && f.text != "filtered")
                    ctx.fail("screen shadows must be 'hard' or 'filtered', got " + scene_quote(f.text));
            } else if (key == "width" || key == "height" || key == "depth") {
                if (f.integer < lo || f.integer > hi)
                    ctx.fail("screen " + key + " must be " + std::to_string(lo) + ".." + std::to_string(hi) +
                             ", got " + got);
            }
            break;
        }
        case tag_area_light:
            if (key == "color") nonneg3("area light color");
            if (key == "samples") {
                const long long hi = k_max_area_light_side;
                if (f.integer < 1 || f.integer > hi || f.integer2 < 1 || f.integer2 > hi)
                    ctx.fail("area light samples must be two integers n1, n2 in 1.." + std::to_string(hi) + ", got " +
                             got);
            }
            break;
        case tag_light:
            if (key == "color") nonneg3("light color");
            break;
        case tag_spot_light:
        case tag_directional_light: {
            const char* noun = tag == tag_spot_light ? "spot light" : "directional light";
            if (key == "color") nonneg3(tag == tag_spot_light ? "spot light color" : "directional light color");
            if (key == "direction") {
                const Vec3& v = f.v[0];
                if (v.x == 0.0f && v.y == 0.0f && v.z == 0.0f)
                    ctx.fail(std::string(noun) + " direction must be a non-zero vector, got " + got);
            }
            if ((key == "angle" || key == "inner angle") && !(f.number >= 0.0f && f.number <= 90.0f))
                ctx.fail("spot light " + key + " (degrees from the axis) must be in 0..90, got " + got);
            break;
        }
        case tag_material:
            if (key == "shininess" || key == "specular") {
                if (f.number < 0.0f) ctx.fail("material " + key + " must be >= 0, got " + got);
            } else if (key == "refraction") {
                if (!(f.number > 0.0f)) ctx.fail("material refraction (index of refraction) must be > 0, got " + got);
            } else if (key == "checker") {
                nonneg3("material checker");
            } else if (key == "checker size") {
                if (!(f.number > 0.0f)) ctx.fail("material checker size must be > 0, got " + got);
            } else if (key == "absorption") {
                nonneg3("material absorption");
            } else if (key == "fresnel") {
            } else if (f.number < 0.0f || f.number > 1.0f) {
                ctx.fail("material " + key + " must be in [0, 1], got " + got);
            }
            break;
        case tag_mesh:
            if (key == "color") nonneg3("mesh color");
            if (key == "material" && f.integer < 1)
                ctx.fail("mesh material must be >= 1 (materials are numbered from 1), got " + got);
            if (key == "scale") {
                const Vec3& v = f.v[0];
                if (!(v.x > 0.0f && v.y > 0.0f && v.z > 0.0f)) ctx.fail("mesh scale must be > 0, got " + got);
            }
            if (key == "file" && f.text.empty()) ctx.fail("mesh file must name an OBJ or glTF file");
            if (key == "texture" && f.text.empty()) ctx.fail("mesh texture must name a PNG or JPEG file");
            break;
        case tag_csg:
            if (key == "operation" && f.text != "union" && f.text != "intersection" && f.text != "difference")
                ctx.fail("CSG operation must be 'union', 'intersection' or 'difference', got " + scene_quote(f.text));
            if (key == "name" && f.text.empty()) ctx.fail("CSG name must not be empty");
            break;
        case tag_sphere:
        case tag_triangle: {
            const char* noun = tag == tag_sphere ? "sphere" : "triangle";
            if (key == "radius" && !(f.number > 0.0f)) ctx.fail("sphere radius must be > 0, got " + got);
            if (key == "name" && f.text.empty()) ctx.fail("sphere name must not be empty");
            if (key == "color") nonneg3(tag == tag_sphere ? "sphere color" : "triangle color");
            if (key == "material" && f.integer < 1)
                ctx.fail(std::string(noun) + " material must be >= 1 (materials are numbered from 1), got " + got);
            if (key == "normals") {
                for (int v = 0; v < 3; ++v)
                    if (f.v[v].x == 0.0f && f.v[v].y == 0.0f && f.v[v].z == 0.0f)
                        ctx.fail(std::string("triangle normal ") + static_cast<char>('A' + v) +
                                 " must be a non-zero vector, got " + got);
            }
            if (key == "vertices") {
                const Vec3 n = glm::cross(f.v[1] - f.v[0], f.v[2] - f.v[0]);  // as triangle_normal does
                const float len2 = glm::dot(n, n);
                if (!std::isfinite(len2))
                    ctx.fail("triangle is too large: its normal overflows a float, vertices " + got);
                if (!(len2 > 0.0f))
                    ctx.fail("triangle has zero area (its vertices are collinear or coincide), so it has no normal: " +
                             got);
            }
            break;
        }
        default:
            if (scene_is_shape_tag(tag)) {
                const ShapeKindInfo& info = shape_kind_info(static_cast<std::uint32_t>(tag - tag_shape_first));
                const std::string noun = info.noun;
                if (key == "color") nonneg3((noun + " color").c_str());
                if (key == "material" && f.integer < 1)
                    ctx.fail(noun + " material must be >= 1 (materials are numbered from 1), got " + got);
                if (key == "scale") {
                    const Vec3& v = f.v[0];
                    if (!(v.x > 0.0f && v.y > 0.0f && v.z > 0.0f)) ctx.fail(noun + " scale must be > 0, got " + got);
                }
                if (key == "name" && f.text.empty()) ctx.fail(noun + " name must not be empty");
                for (int i = 0; i < info.key_count; ++i) {
                    const ShapeKeyDef& d = info.keys[i];
                    if (key != d.name) continue;
                    const bool zero = f.v[0].x == 0.0f && f.v[0].y == 0.0f && f.v[0].z == 0.0f;
                    if (d.check == ShapeKeyCheck::positive && !(f.number > 0.0f))
                        ctx.fail(noun + " " + key + " must be > 0, got " + got);
                    if (d.check == ShapeKeyCheck::nonnegative && !(f.number >= 0.0f))
                        ctx.fail(noun + " " + key + " must be >= 0, got " + got);
                    if (d.check == ShapeKeyCheck::nonzero && zero)
                        ctx.fail(noun + " " + key + " must be a non-zero vector, got " + got);
                }
            }
            break;
    }
}

}  // namespace detail
}  // namespace gpurt
