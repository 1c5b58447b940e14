#pragma once
/// \file io/scene_file.hpp
/// Reader of the scene file format version 1.0 (SPEC §1, thesis appendix B), strict:
/// every error is an InputError "FILE:LINE: message" (docs/scene-format.md lists them).
/// Version 1.1 is 1.0 plus the <Mesh> block (an OBJ file placed in the scene); a 1.0 file
/// reads exactly as before, and <Mesh> in it is an unknown tag. Version 1.2 (SPEC §8) adds
/// comments, optional header counts, the look-at camera, samples, jitter, seed, background and
/// filtered shadows in <Screen>, <AreaLight>, the checker, Fresnel and absorption of
/// <Material>, vertex normals on <Triangle>, smooth shading and image textures on <Mesh>; a
/// 1.2 key or block in a 1.0 or 1.1 file is an error that names version 1.2.
/// This is the driver: lines and values come from io/scene_lexer.hpp, the blocks and keys
/// from the table of io/scene_keys.hpp, the file from io/read_file.hpp, meshes from io/obj.hpp.
/// Host-only: it uses std containers and exceptions and never prints.
#include "gpurt/error.hpp"
#include "gpurt/io/gltf.hpp"
#include "gpurt/io/obj.hpp"
#include "gpurt/io/read_file.hpp"
#include "gpurt/scene.hpp"
#include "gpurt/io/scene_keys.hpp"
#include "gpurt/io/scene_lexer.hpp"
#include "gpurt/io/texture_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gpurt {

/// How a scene is read: the cancel hook (asked per MiB of text, per chunk of a mesh, per mesh).
struct SceneReadOptions {
    ReadControl control;
};

/// Parses scene text; `name` is the file name used in error messages. Throws InputError
/// (IoError where the OS refuses a mesh or material file, Cancelled on cancel).
/// The returned scene has 0-based material indices, unit camera vectors and its epsilon set.
/// Non-fatal findings (a mirrored camera) are appended to `*warnings` as "FILE:LINE: warning: ..."
/// when `warnings` is not null; the reader never prints.
namespace detail {
/// True for a tag that version 1.3 adds.
inline bool scene_tag_v13(std::string_view t) {
    for (int k = tag_shape_first; k < tag_count; ++k)
        if (t == scene_tag_spec(k).tag) return true;
    return false;
}
}  // namespace detail

inline Scene parse_scene_text(const std::string& text, const std::string& name,
                              std::vector<std::string>* warnings = nullptr, const SceneReadOptions& options = {});

/// Reads and parses the scene file at `path` (at most k_max_scene_file_bytes; a directory,
/// FIFO or device is refused). Throws IoError (the OS cannot open or read it), InputError
/// (gpurt refuses its kind, size or content) or Cancelled.
inline Scene read_scene_file(const std::string& path, std::vector<std::string>* warnings = nullptr,
                             const SceneReadOptions& options = {});

namespace detail {

/// Largest |cos| between two camera vectors that still counts as perpendicular (SPEC §1).
constexpr double k_camera_max_cos = 1e-3;

inline std::string scene_folder(const std::string& name) {
    const std::size_t slash = name.find_last_of('/');
    return slash == std::string::npos ? std::string() : name.substr(0, slash + 1);
}

inline Vec3 scene_normalize(const Vec3& v) {
    const double x = v.x, y = v.y, z = v.z;
    const double len = std::sqrt(x * x + y * y + z * z);
    return Vec3(static_cast<float>(x / len), static_cast<float>(y / len), static_cast<float>(z / len));
}

inline double scene_abs_cos(const Vec3& a, const Vec3& b) {
    return std::fabs(static_cast<double>(a.x) * b.x + static_cast<double>(a.y) * b.y + static_cast<double>(a.z) * b.z);
}

/// The header's fourth-line-style "Number of NOUN: N"; returns N.
inline unsigned long long scene_header_count(std::string_view raw, int line, const char* noun, unsigned long long limit,
                                             const std::string& file) {
    const std::string expected = std::string("'Number of ") + noun + ": N'";
    const std::size_t colon = raw.find(':');
    if (colon == std::string_view::npos || scene_squeeze(raw.substr(0, colon)) != std::string("Number of ") + noun)
        GPURT_THROW(InputError, file, line,
                    "expected the header line " + expected + ", got " + scene_quote(scene_trim(raw)));
    const std::string_view value = scene_trim(raw.substr(colon + 1));
    bool ok = !value.empty();
    unsigned long long n = 0;
    for (char c : value) {
        if (!scene_is_digit(c)) ok = false;
        else if (n < (1ULL << 40)) n = n * 10 + static_cast<unsigned>(c - '0');
    }
    if (!ok)
        GPURT_THROW(
            InputError, file, line,
            std::string("the number of ") + noun + " must be a decimal integer >= 0, got " + scene_quote(value));
    if (n > limit)
        GPURT_THROW(
            InputError, file, line,
            "header says " + scene_show(value) + " " + noun + ", more than the limit of " + std::to_string(limit));
    return n;
}

/// Material reference whose index could not be checked when it was read.
struct ScenePendingMaterial {
    int line;
    long long index;  ///< saturated for huge values; `text` is what the file says
    std::string_view text;
    const char* noun;
};

}  // namespace detail

inline Scene parse_scene_text(const std::string& text, const std::string& name, std::vector<std::string>* warnings,
                              const SceneReadOptions& options) {
    using namespace detail;
    check_text_encoding(text, name, "scene file");
    // ---- lines: LF or CRLF, blank lines skipped, 1-based numbers kept -----------------
    SceneLines lines(text, name, options.control);
    int line_no = 0;
    auto next_line = [&](std::string_view& out) {
        const bool got = lines.next(out);
        line_no = lines.line();
        return got;
    };

    // ---- header: four lines ----------------------------------------------------------
    std::string_view l;
    int version_number = k_scene_v10;
    const int& version = version_number;
    if (!next_line(l))
        GPURT_THROW(InputError, name, 0, "file is empty: expected the header line 'scene file version 1.0'");
    {
        const std::string words = scene_squeeze(l);
        const std::string prefix = "scene file version ";
        if (words.rfind(prefix, 0) != 0 || words.size() == prefix.size() ||
            words.find(' ', prefix.size()) != std::string::npos)
            GPURT_THROW(InputError, name, line_no,
                        "expected the header line 'scene file version 1.0', got " + scene_quote(scene_trim(l)));
        const std::string vtext = words.substr(prefix.size());
        int& v = version_number;
        if (vtext != "1.0" && vtext != "1.1" && vtext != "1.2" && vtext != "1.3")
            GPURT_THROW(InputError, name, line_no,
                        "unsupported scene file version " + scene_quote(vtext) +
                            ": this reader reads versions 1.0, 1.1, 1.2 and 1.3");
        v = vtext == "1.3" ? k_scene_v13 : vtext == "1.2" ? k_scene_v12 : vtext == "1.1" ? k_scene_v11 : k_scene_v10;
    }
    const bool v12 = version >= k_scene_v12;
    lines.comments = v12;  // SPEC §8.0: after the version line, '#' starts a comment
    const char* header_nouns[3] = {"lights", "objects", "materials"};
    const unsigned long long header_limits[3] = {k_max_lights, k_max_objects, k_max_materials};
    unsigned long long header[3] = {0, 0, 0};
    bool given[3] = {true, true, true};  // 1.2: each count line may be left out
    bool held = false;                   // 1.2: `l` is the first body line, read looking for counts
    // The noun of a "Number of NOUN: N" line (0..2), -1 for another noun, -2 for no such line.
    const auto header_noun = [&](std::string_view raw) {
        const std::string words = scene_squeeze(raw.substr(0, std::min(raw.find(':'), raw.size())));
        if (words.rfind("Number of ", 0) != 0) return -2;
        for (int h = 0; h < 3; ++h)
            if (words == std::string("Number of ") + header_nouns[h]) return h;
        return -1;
    };
    for (int h = 0; h < 3; ++h) {
        if (!next_line(l)) {
            if (v12) {
                for (int r = h; r < 3; ++r) given[r] = false;
                break;
            }
            GPURT_THROW(InputError, name, 0,
                        std::string("file ends inside the header: expected 'Number of ") + header_nouns[h] + ": N'");
        }
        if (v12) {
            const int noun = header_noun(l);
            if (noun == -2) {  // no more count lines: this is the body
                for (int r = h; r < 3; ++r) given[r] = false;
                held = true;
                break;
            }
            if (noun >= 0 && noun < h)
                GPURT_THROW(InputError, name, line_no,
                            "header line " + scene_quote(scene_trim(l)) +
                                " is out of order: the count lines that are given come in the order lights, "
                                "objects, materials, each at most once");
            if (noun > h) {  // the counts before it are left out
                for (int r = h; r < noun; ++r) given[r] = false;
                h = noun;
            }
        }
        header[h] = scene_header_count(l, line_no, header_nouns[h], header_limits[h], name);
    }
    for (int h = 0; h < 3; ++h)
        if (!given[h]) header[h] = header_limits[h];

    // ---- body: blocks ----------------------------------------------------------------
    Scene scene;
    unsigned long long defined_lights = 0, defined_objects = 0, defined_materials = 0;
    int camera_line = 0, screen_line = 0;
    std::vector<ScenePendingMaterial> pending;  // material indices above the count so far

    int tag = -1;           // block being read, -1 outside blocks
    int block_line = 0;     // line of its tag
    int object_line = 0;    // line of the tag or <next> that opened the current object
    int object_number = 0;  // 1-based within the block
    SceneFields fields;
    std::map<FileId, std::shared_ptr<const ObjMesh>> meshes;  // each OBJ file parsed once
    MtlCache mtl_cache;                                       // and each MTL file
    std::map<FileId, std::uint32_t> texture_ids;              // and each texture (its index)
    std::map<FileId, std::shared_ptr<const GltfAsset>> gltf_assets;  // each glTF file read once
    // The materials of `mtl: on` OBJ meshes (docs/scene-format.md, "OBJ/MTL materials") and of
    // glTF meshes, in the order the meshes come: kept apart and appended after the file's own
    // materials at the end (a <Material> block after a <Mesh> keeps its number); until then a
    // triangle's material is k_mtl_pending | its index in mtl_materials. Each OBJ file's MTL
    // materials are made once.
    constexpr std::uint32_t k_mtl_pending = 0x80000000u;
    std::vector<Material> mtl_materials;
    std::map<FileId, ObjSceneMaterials> mtl_made;
    // The look-at camera (SPEC §8.0) is made at the end, when <Screen> has given the height.
    struct LookAt {
        bool set = false;
        Vec3 position, look_at, up;
        float fov = 0.0f;
        int look_at_line = 0, up_line = 0, fov_line = 0;
    } look_at;
    // Counts an object of header line h defined on `line`; true while the header has room
    // for it (it is then kept). Without the count line (1.2), more than the limit is an error.
    const auto count_defined = [&](unsigned long long& defined, int h, int line) {
        ++defined;
        if (!given[h] && defined > header_limits[h])
            GPURT_THROW(InputError, name, line,
                        std::string("the file defines more ") + header_nouns[h] + " than the limit of " +
                            std::to_string(header_limits[h]) +
                            (h == 0 ? " (point, area, spot and directional lights together)" : ""));
        return defined <= header[h];
    };

    auto open_object = [&](int line) {
        object_line = line;
        ++object_number;
        fields.reset(tag);
        if (tag == tag_camera && camera_line)
            GPURT_THROW(InputError, name, line,
                        "more than one camera: exactly one <Camera> is allowed (the first is at line " +
                            std::to_string(camera_line) + ")");
        if (tag == tag_screen && screen_line)
            GPURT_THROW(InputError, name, line,
                        "more than one screen: exactly one <Screen> is allowed (the first is at line " +
                            std::to_string(screen_line) + ")");
        if (tag == tag_camera) camera_line = line;
        if (tag == tag_screen) screen_line = line;
    };

    auto check_material = [&](const SceneField& f, const char* noun) {
        if (static_cast<unsigned long long>(f.integer) > defined_materials)
            pending.push_back({f.line, f.integer, f.text, noun});
        return static_cast<std::uint32_t>(f.integer - 1);
    };

    // Reads the image file `path` once per file (by identity) into the scene's textures;
    // returns its index. Throws the reader's and decoder's InputError / IoError as they come.
    auto add_texture = [&](const std::string& path) -> std::uint32_t {
        InputFile img(path, texture_spec());
        scene.input_files.push_back(path);
        const auto found = texture_ids.find(img.id());
        if (found != texture_ids.end()) return found->second;
        const TextureImage t = decode_texture(img.read_all(options.control), path);
        if (scene.texels.size() + t.texels.size() > k_max_scene_texels)
            GPURT_THROW(InputError, path, 0,
                    "the textures of the scene have more than " + std::to_string(k_max_scene_texels) +
                        " texels together (the limit)");
        const auto index = static_cast<std::uint32_t>(scene.textures.size());
        scene.textures.push_back(Texture{t.width, t.height, static_cast<std::uint32_t>(scene.texels.size()), 0});
        scene.texels.insert(scene.texels.end(), t.texels.begin(), t.texels.end());
        texture_ids.emplace(img.id(), index);
        return index;
    };

    // A <Mesh>'s texture (SPEC §8.5): read once per file (by identity), however it is spelled;
    // returns its index in scene.textures.
    auto load_texture = [&](const SceneField& tf) -> std::uint32_t {
        options.control.check();
        const std::string file(tf.text);
        const std::string path = !file.empty() && file[0] == '/' ? file : scene_folder(name) + file;
        const std::string where = "cannot load texture " + scene_quote(file) + ": ";
        try {
            return add_texture(path);
        } catch (const InputError& e) {
            GPURT_THROW(InputError, name, tf.line, where + e.what());
        } catch (const IoError& e) {
            GPURT_THROW(IoError, name + ":" + std::to_string(tf.line) + ": " + where + e.what());
        }
    };

    // A <Mesh> of a glTF file (io/gltf.hpp; version 1.2): read once per file, placed by the
    // mesh transform on top of its nodes' transforms, with its own materials, textures and lights.
    auto place_gltf_mesh = [&](std::uint32_t material, const ObjLoadOptions& obj_opt, const std::string& path,
                               const std::string& file) {
        const SceneField& file_field = fields["file"];
        if (version < k_scene_v12)
            GPURT_THROW(InputError, name, file_field.line, "a glTF mesh needs 'scene file version 1.2'");
        if (fields["texture"].set)
            GPURT_THROW(InputError, name, fields["texture"].line,
                        "mesh texture is for OBJ meshes: a glTF model brings its own textures");
        if (fields["mtl"].set)
            GPURT_THROW(InputError, name, fields["mtl"].line,
                        "mesh mtl is for OBJ meshes: a glTF model brings its own materials");
        GltfLoadOptions opt;
        opt.transform = obj_opt.transform;
        opt.smooth = !fields["smooth"].set || fields["smooth"].integer != 0;
        opt.control = options.control;
        opt.max_triangles = k_max_objects - std::min<std::size_t>(k_max_objects, scene.object_count());
        opt.opened_files = &scene.input_files;
        const std::string where = "cannot load mesh " + scene_quote(file) + ": ";
        GltfModel model;
        try {
            InputFile gltf(path, detail::gltf_spec());
            std::shared_ptr<const GltfAsset>& asset = gltf_assets[gltf.id()];
            if (!asset)
                asset =
                    std::make_shared<const GltfAsset>(parse_gltf_file(gltf, path, options.control, opt.opened_files));
            model = place_gltf(*asset, opt);
        } catch (const InputError& e) {
            GPURT_THROW(InputError, name, file_field.line, where + e.what());
        } catch (const IoError& e) {
            GPURT_THROW(IoError, name + ":" + std::to_string(file_field.line) + ": " + where + e.what());
        }
        if (scene.texels.size() + model.texels.size() > k_max_scene_texels)
            GPURT_THROW(InputError, name, file_field.line,
                        where + "the textures of the scene have more than " + std::to_string(k_max_scene_texels) +
                            " texels together (the limit)");
        if (mtl_materials.size() + model.materials.size() > k_max_materials)
            GPURT_THROW(InputError, name, file_field.line,
                        where + "the glTF and MTL meshes have more materials than the limit of " +
                            std::to_string(k_max_materials));
        const auto pending_base = static_cast<std::uint32_t>(mtl_materials.size());
        mtl_materials.insert(mtl_materials.end(), model.materials.begin(), model.materials.end());
        append_gltf_to_scene(scene, model, k_mtl_pending | pending_base, material, obj_opt.color,
                             obj_opt.override_color);
        if (warnings)
            for (const std::string& w : model.warnings)
                warnings->push_back(name + ":" + std::to_string(file_field.line) + ": " + w);
    };

    // The map_Kd texture of an MTL material (`mtl: on`): read once per file like a <Mesh>'s
    // texture; errors name the MTL file and the line of its map_Kd.
    auto load_mtl_texture = [&](const ObjMesh::Material& o) -> std::uint32_t {
        options.control.check();
        const int line = static_cast<int>(std::min<unsigned long long>(o.texture_line, 1u << 30));
        const std::string where = "cannot load texture of material '" + show_text(o.name) + "': ";
        try {
            return add_texture(o.texture);
        } catch (const InputError& e) {
            GPURT_THROW(InputError, o.library, line, where + e.what());
        } catch (const IoError& e) {
            GPURT_THROW(IoError, o.library + ":" + std::to_string(line) + ": " + where + e.what());
        }
    };

    // A <Mesh>: its OBJ file is opened to learn its identity (device and inode), parsed the
    // first time and placed from the parsed copy every time, however it is spelled.
    auto place_mesh = [&](std::uint32_t material) {
        options.control.check();
        const SceneField& file_field = fields["file"];
        ObjLoadOptions opt;
        opt.material = material;
        opt.control = options.control;
        if (fields["color"].set) {
            opt.color = fields["color"].v[0];
            opt.override_color = true;
        }
        if (fields["position"].set) opt.transform.position = fields["position"].v[0];
        if (fields["scale"].set) opt.transform.scale = fields["scale"].v[0];
        if (fields["rotation"].set) opt.transform.rotation_deg = fields["rotation"].v[0];
        opt.smooth = fields["smooth"].set && fields["smooth"].integer != 0;
        const std::string file(file_field.text);
        const std::string path = !file.empty() && file[0] == '/' ? file : scene_folder(name) + file;
        if (is_gltf_path(file)) {
            place_gltf_mesh(material, opt, path, file);
            return;
        }
        if (fields["texture"].set) opt.texture = load_texture(fields["texture"]);
        opt.max_triangles = k_max_objects - std::min<std::size_t>(k_max_objects, scene.object_count());
        const std::string where = "cannot load mesh " + scene_quote(file) + ": ";
        std::vector<Triangle> tris;
        try {
            InputFile obj(path, obj_spec());
            std::shared_ptr<const ObjMesh>& mesh = meshes[obj.id()];
            if (!mesh)
                mesh = std::make_shared<const ObjMesh>(
                    parse_obj_file(obj, path, opt.max_triangles, options.control, mtl_cache, &scene.input_files));
            if (fields["mtl"].set && fields["mtl"].integer != 0) {
                auto made = mtl_made.find(obj.id());
                if (made == mtl_made.end()) {
                    ObjSceneMaterials m = add_mtl_materials(
                        *mesh, mtl_materials, k_mtl_pending | static_cast<std::uint32_t>(mtl_materials.size()),
                        [&](const ObjMesh::Material& o) { return load_mtl_texture(o); });
                    made = mtl_made.emplace(obj.id(), std::move(m)).first;
                }
                opt.mtl = &made->second;
                opt.emitters = &scene.area_lights;
            }
            tris = place_obj_mesh(*mesh, opt, path, &scene.triangle_shading, 0);
        } catch (const InputError& e) {
            GPURT_THROW(InputError, name, file_field.line, where + e.what());
        } catch (const IoError& e) {
            GPURT_THROW(IoError, name + ":" + std::to_string(file_field.line) + ": " + where + e.what());
        }
        if (scene.triangles.empty())
            scene.triangles = std::move(tris);  // the first mesh: no copy (the dragon's 56 MB)
        else
            scene.triangles.insert(scene.triangles.end(), tris.begin(), tris.end());
    };

    // Version 1.3: named objects are CSG operands (each a postfix subtree), drawn only as part
    // of the CSG object that names them; a name may be used by several.
    struct CsgSub {
        std::vector<ShapeDesc> leaves;
        std::vector<std::uint32_t> ops;
        int depth = 0;
        int line = 0;
    };
    std::map<std::string, CsgSub> named;
    // The desc of the current 1.3 primitive object, from its fields (after the range checks).
    auto shape_desc = [&](std::uint32_t kind, std::uint32_t material) {
        const ShapeKindInfo& info = shape_kind_info(kind);
        ShapeDesc d;
        d.kind = kind;
        d.material = material;
        d.color = fields["color"].set ? fields["color"].v[0] : Vec3(0.8f);
        for (int i = 0; i < info.key_count; ++i) {
            const ShapeKeyDef& k = info.keys[i];
            const SceneField& f = fields[k.name];
            switch (k.kind) {
                case ShapeKeyKind::vec3: d.v[k.slot] = f.set ? f.v[0] : Vec3(k.fallback); break;
                case ShapeKeyKind::number: d.n[k.slot] = f.set ? f.number : k.fallback; break;
                case ShapeKeyKind::on_off:
                    if (f.set ? f.integer != 0 : k.fallback != 0.0f) d.on_off |= 1u << k.slot;
                    break;
            }
        }
        if (fields["position"].set) d.position = fields["position"].v[0];
        if (fields["scale"].set) d.scale = fields["scale"].v[0];
        if (fields["rotation"].set) d.rotation_deg = fields["rotation"].v[0];
        return d;
    };
    // A named object: kept for the CSG objects that use it.
    auto keep_named = [&](const SceneField& nf, const ShapeDesc& d, const char* noun) {
        const std::string key(nf.text);
        const auto found = named.find(key);
        if (found != named.end())
            GPURT_THROW(InputError, name, nf.line,
                        std::string(noun) + " name " + scene_quote(key) + " is already used (at line " +
                            std::to_string(found->second.line) + ")");
        Shape s;
        if (const char* e = make_shape(d, s)) GPURT_THROW(InputError, name, object_line, e);
        if (!shape_closed(s))
            GPURT_THROW(InputError, name, nf.line,
                        std::string(noun) + " " + scene_quote(key) +
                            " is named, but only closed primitives are CSG operands (a disc, or a cylinder or cone "
                            "with 'capped: off', bounds no solid)");
        CsgSub sub;
        sub.leaves.push_back(d);
        sub.ops.push_back(k_csg_leaf);
        sub.line = nf.line;
        named.emplace(key, std::move(sub));
    };
    // A <CSG>: its operands combined as its operation says; union and intersection as balanced
    // trees, A − B − C ... as A − (B ∪ C ∪ ...).
    auto close_csg = [&]() {
        const SceneField& opf = fields["operation"];
        const SceneField& of = fields["operands"];
        std::vector<const CsgSub*> subs;
        std::string_view rest = of.text;
        while (true) {
            const std::size_t comma = rest.find(',');
            const std::string item(scene_trim(rest.substr(0, comma)));
            const auto found = named.find(item);
            if (item.empty() || found == named.end()) {
                std::string known;
                for (const auto& n : named) known += (known.empty() ? "" : ", ") + n.first;
                GPURT_THROW(InputError, name, of.line,
                            "CSG operand " + scene_quote(item) + " is not the name of an object defined before it" +
                                (known.empty() ? std::string(" (no named objects yet)") : " (named: " + known + ")"));
            }
            subs.push_back(&found->second);
            if (comma == std::string_view::npos) break;
            rest = rest.substr(comma + 1);
        }
        if (subs.size() < 2)
            GPURT_THROW(InputError, name, of.line,
                        "CSG operands must name at least 2 objects, got " + scene_quote(of.text));
        const std::uint32_t op = opf.text == "union"          ? k_csg_union
                                 : opf.text == "intersection" ? k_csg_intersection
                                                              : k_csg_difference;
        const auto combine = [](const CsgSub& a, const CsgSub& b, std::uint32_t code) {
            CsgSub r = a;
            r.leaves.insert(r.leaves.end(), b.leaves.begin(), b.leaves.end());
            r.ops.insert(r.ops.end(), b.ops.begin(), b.ops.end());
            r.ops.push_back(code);
            r.depth = 1 + std::max(a.depth, b.depth);
            return r;
        };
        const auto balanced = [&](std::size_t lo, std::size_t hi, std::uint32_t code) {
            std::vector<CsgSub> level;
            for (std::size_t i = lo; i < hi; ++i) level.push_back(*subs[i]);
            while (level.size() > 1) {
                std::vector<CsgSub> up;
                for (std::size_t i = 0; i + 1 < level.size(); i += 2)
                    up.push_back(combine(level[i], level[i + 1], code));
                if (level.size() % 2) up.push_back(level.back());
                level.swap(up);
            }
            return level[0];
        };
        CsgSub tree = op == k_csg_difference ? combine(*subs[0], balanced(1, subs.size(), k_csg_union), op)
                                             : balanced(0, subs.size(), op);
        tree.line = object_line;
        if (tree.depth > k_csg_max_depth)
            GPURT_THROW(InputError, name, object_line,
                        "CSG tree is nested " + std::to_string(tree.depth) + " deep, more than the limit of " +
                            std::to_string(k_csg_max_depth));
        if (tree.leaves.size() > static_cast<std::size_t>(k_csg_max_leaves))
            GPURT_THROW(InputError, name, object_line,
                        "CSG object has " + std::to_string(tree.leaves.size()) +
                            " primitives, more than the limit of " + std::to_string(k_csg_max_leaves));
        if (fields["name"].set) {
            const std::string key(fields["name"].text);
            const auto found = named.find(key);
            if (found != named.end())
                GPURT_THROW(InputError, name, fields["name"].line,
                            "CSG name " + scene_quote(key) + " is already used (at line " +
                                std::to_string(found->second.line) + ")");
            tree.line = fields["name"].line;
            named.emplace(key, std::move(tree));
            count_defined(defined_objects, 1, object_line);
            return;
        }
        if (count_defined(defined_objects, 1, object_line))
            if (const char* e = add_csg(scene, tree.leaves, tree.ops)) GPURT_THROW(InputError, name, object_line, e);
    };

    auto close_object = [&]() {
        const SceneTagSpec& spec = scene_tag_spec(tag);
        // <Camera> of 1.2: the look-at form when any of its keys is given (SPEC §8.0).
        int form = form_vectors;
        if (tag == tag_camera)
            for (int k = 0; k < spec.key_count; ++k)
                if (fields.at(k).set && spec.keys[k].form == form_look_at) form = form_look_at;
        for (int k = 0; k < spec.key_count; ++k) {
            const SceneKey& key = spec.keys[k];
            if (fields.at(k).set || key.optional || !scene_key_allowed(key, version)) continue;
            if (key.form != form_any && key.form != form) continue;
            std::string where = spec.tag;
            if (object_number > 1)
                where += " (object " + std::to_string(object_number) + " of the block at line " +
                         std::to_string(block_line) + ")";
            std::string required = scene_key_list(spec, true, version, form);
            if (tag == tag_camera && v12)
                required += form == form_vectors ? "; or the look-at form: " +
                                                       scene_key_list(spec, true, version, form_look_at)
                                                 : "; or the vector form: " +
                                                       scene_key_list(spec, true, version, form_vectors);
            GPURT_THROW(InputError, name, object_line,
                        where + " is missing key '" + key.name + "' (required: " + required + ")");
        }
        switch (tag) {
            case tag_camera: {
                if (form == form_look_at) {
                    look_at.set = true;
                    look_at.position = fields["position"].v[0];
                    look_at.look_at = fields["look at"].v[0];
                    look_at.up = fields["up"].v[0];
                    look_at.fov = fields["fov"].number;
                    look_at.look_at_line = fields["look at"].line;
                    look_at.up_line = fields["up"].line;
                    look_at.fov_line = fields["fov"].line;
                    break;
                }
                Camera& cam = scene.camera;
                cam.position = fields["position"].v[0];
                cam.dir = scene_normalize(fields["direction"].v[0]);
                cam.up = scene_normalize(fields["up direction"].v[0]);
                cam.right = scene_normalize(fields["right direction"].v[0]);
                cam.zoom = fields["zoom"].number;
                cam.pad = 0.0f;
                struct Pair {
                    const Vec3* a;
                    const Vec3* b;
                    int line;
                    const char* text;
                };
                const Pair pairs[3] = {
                    {&cam.dir, &cam.up, fields["up direction"].line,
                     "camera up direction is not perpendicular to direction"},
                    {&cam.dir, &cam.right, fields["right direction"].line,
                     "camera right direction is not perpendicular to direction"},
                    {&cam.up, &cam.right, fields["right direction"].line,
                     "camera right direction is not perpendicular to up direction"},
                };
                for (const Pair& p : pairs) {
                    const double c = scene_abs_cos(*p.a, *p.b);
                    if (c > k_camera_max_cos) {
                        char buf[64];
                        std::snprintf(buf, sizeof buf, " (|cos| = %.3g, must be <= 0.001)", c);
                        GPURT_THROW(InputError, name, p.line, std::string(p.text) + buf);
                    }
                }
                const Vec3 expected_right = glm::cross(cam.dir, cam.up);
                if (glm::dot(expected_right, cam.right) < 0.0f && warnings)
                    warnings->push_back(name + ":" + std::to_string(fields["right direction"].line) +
                                        ": warning: camera right direction is -(direction x up): the image will be "
                                        "mirrored left to right");
                break;
            }
            case tag_screen: {
                scene.camera.width = static_cast<int>(fields["width"].integer);
                scene.camera.height = static_cast<int>(fields["height"].integer);
                RenderSettings& rs = scene.settings;
                rs.depth = static_cast<int>(fields["depth"].integer);
                if (fields["samples"].set) rs.samples = static_cast<int>(fields["samples"].integer);
                if (fields["jitter"].set) rs.jitter = fields["jitter"].integer != 0;
                if (fields["seed"].set) rs.seed = static_cast<std::uint32_t>(fields["seed"].integer);
                if (fields["background"].set) rs.background = fields["background"].v[0];
                if (fields["shadows"].set) rs.filtered_shadows = fields["shadows"].text == "filtered";
                break;
            }
            case tag_light:
                if (count_defined(defined_lights, 0, object_line))
                    scene.lights.push_back(PointLight{fields["position"].v[0], fields["color"].v[0]});
                break;
            case tag_area_light: {
                AreaLight a{};
                a.corner = fields["corner"].v[0];
                a.edge1 = fields["edge1"].v[0];
                a.edge2 = fields["edge2"].v[0];
                a.color = fields["color"].v[0];
                a.n1 = static_cast<std::uint32_t>(fields["samples"].integer);
                a.n2 = static_cast<std::uint32_t>(fields["samples"].integer2);
                a.jitter = fields["jitter"].set && fields["jitter"].integer != 0 ? 1u : 0u;
                const Vec3 c = glm::cross(a.edge1, a.edge2);
                if (c.x == 0.0f && c.y == 0.0f && c.z == 0.0f)
                    GPURT_THROW(InputError, name, fields["edge2"].line,
                                "area light edge1 x edge2 is zero (an edge is zero or the edges are parallel): the "
                                "light has no area");
                const Vec3 far = a.corner + a.edge1 + a.edge2;
                const Vec3 e1 = a.corner + a.edge1, e2 = a.corner + a.edge2;
                for (const Vec3* q : {&far, &e1, &e2})
                    if (!(std::isfinite(q->x) && std::isfinite(q->y) && std::isfinite(q->z)))
                        GPURT_THROW(InputError, name, fields["edge2"].line,
                                    "area light reaches beyond the range of a float (corner + edges overflow)");
                if (count_defined(defined_lights, 0, object_line)) scene.area_lights.push_back(a);
                break;
            }
            case tag_spot_light: {  // spot_light.hpp
                SpotLight spot{};
                spot.position = fields["position"].v[0];
                spot.direction = scene_normalize(fields["direction"].v[0]);
                spot.color = fields["color"].v[0];
                const float outer = fields["angle"].number;
                const float inner = fields["inner angle"].set ? fields["inner angle"].number : outer;
                if (inner > outer)
                    GPURT_THROW(InputError, name, fields["inner angle"].line,
                                "spot light inner angle must be <= angle (the outer cone), got " +
                                    scene_quote(fields["inner angle"].text) + " > " +
                                    scene_quote(fields["angle"].text));
                const double k = 3.14159265358979323846 / 180.0;
                spot.cos_outer = static_cast<float>(std::cos(outer * k));
                spot.cos_inner = static_cast<float>(std::cos(inner * k));
                if (count_defined(defined_lights, 0, object_line)) scene.spot_lights.push_back(spot);
                break;
            }
            case tag_directional_light: {
                DirectionalLight sun{};
                sun.direction = scene_normalize(fields["direction"].v[0]);
                sun.color = fields["color"].v[0];
                if (count_defined(defined_lights, 0, object_line)) scene.directional_lights.push_back(sun);
                break;
            }
            case tag_material: {
                Material m{};
                m.shininess = fields["shininess"].number;
                m.specular = fields["specular"].number;
                m.reflection = fields["reflection"].number;
                m.refraction = fields["refraction"].number;
                m.transparency = fields["transparency"].number;
                const SceneField& checker = fields["checker"];
                const SceneField& size = fields["checker size"];
                if (checker.set != size.set)
                    GPURT_THROW(InputError, name, checker.set ? checker.line : size.line,
                                std::string("material ") + (checker.set ? "'checker' needs 'checker size'"
                                                                        : "'checker size' needs 'checker'") +
                                    ": give both or neither");
                if (checker.set) {
                    m.checker = checker.v[0];
                    m.checker_size = size.number;
                }
                if (fields["fresnel"].set && fields["fresnel"].integer != 0) m.flags |= k_material_fresnel;
                if (fields["absorption"].set) m.absorption = fields["absorption"].v[0];
                if (count_defined(defined_materials, 2, object_line)) scene.materials.push_back(m);
                break;
            }
            case tag_sphere: {
                const std::uint32_t m = check_material(fields["material"], "sphere");
                if (fields["name"].set) {  // 1.3: a CSG operand
                    ShapeDesc d;
                    d.kind = k_shape_kind_ball;
                    d.v[0] = fields["position"].v[0];
                    d.n[0] = fields["radius"].number;
                    d.color = fields["color"].v[0];
                    d.material = m;
                    keep_named(fields["name"], d, "sphere");
                    count_defined(defined_objects, 1, object_line);
                    break;
                }
                if (count_defined(defined_objects, 1, object_line))
                    scene.spheres.push_back(
                        Sphere{fields["position"].v[0], fields["radius"].number, fields["color"].v[0], m});
                break;
            }
            case tag_triangle: {
                const std::uint32_t m = check_material(fields["material"], "triangle");
                if (count_defined(defined_objects, 1, object_line)) {
                    Triangle t{};
                    t.a = fields["vertices"].v[0];
                    t.b = fields["vertices"].v[1];
                    t.c = fields["vertices"].v[2];
                    t.color = fields["color"].v[0];
                    t.material = m;
                    const SceneField& normals = fields["normals"];
                    if (normals.set) {  // SPEC §8.5: vertex normals, normalized
                        TriangleShading sh{};
                        sh.na = scene_normalize(normals.v[0]);
                        sh.nb = scene_normalize(normals.v[1]);
                        sh.nc = scene_normalize(normals.v[2]);
                        sh.flags = k_shade_normals;
                        sh.texture = k_no_texture;
                        scene.triangle_shading.push_back(sh);
                        t.shading = static_cast<std::uint32_t>(scene.triangle_shading.size());
                    }
                    scene.triangles.push_back(t);
                }
                break;
            }
            case tag_mesh: {
                const std::uint32_t m = check_material(fields["material"], "mesh");
                if (count_defined(defined_objects, 1, object_line)) place_mesh(m);
                break;
            }
            case tag_csg: close_csg(); break;
            default:
                if (scene_is_shape_tag(tag)) {
                    const auto kind = static_cast<std::uint32_t>(tag - tag_shape_first);
                    const std::uint32_t m = check_material(fields["material"], shape_kind_info(kind).noun);
                    const ShapeDesc d = shape_desc(kind, m);
                    if (fields["name"].set) {
                        keep_named(fields["name"], d, shape_kind_info(kind).noun);
                        count_defined(defined_objects, 1, object_line);
                    } else if (count_defined(defined_objects, 1, object_line)) {
                        if (const char* e = add_shape(scene, d)) GPURT_THROW(InputError, name, object_line, e);
                    }
                }
                break;
        }
    };

    while (held || next_line(l)) {
        held = false;
        const std::string_view t = scene_trim(l);
        if (t[0] == '<') {
            if (t == "<next>" || t == "<end>") {
                if (tag < 0)
                    GPURT_THROW(InputError, name, line_no,
                                scene_quote(t) + " outside a block: expected a tag such as <Sphere> to open one");
                close_object();
                if (t == "<next>") {
                    open_object(line_no);
                } else {
                    tag = -1;
                }
                continue;
            }
            int found = -1;
            for (int k = 0; k < scene_tag_count(version); ++k)
                if (t == scene_tag_spec(k).tag) found = k;
            if (found < 0) {
                std::vector<std::string> tags = {"<next>", "<end>"};
                for (int k = 0; k < scene_tag_count(version); ++k) tags.emplace_back(scene_tag_spec(k).tag);
                GPURT_THROW(
                    InputError, name, line_no,
                    "unknown tag " + scene_quote(t) + " (expected one of: " + scene_tag_list(version) + ")" +
                        (t == "<Mesh>" && version < k_scene_v11 ? std::string("; <Mesh> needs 'scene file version 1.1'")
                         : (t == "<AreaLight>" || t == "<SpotLight>" || t == "<DirectionalLight>") &&
                                 version < k_scene_v12
                             ? "; " + std::string(t) + " needs 'scene file version 1.2'"
                         : scene_tag_v13(t) && version < k_scene_v13
                             ? "; " + std::string(t) + " needs 'scene file version 1.3'"
                             : scene_suggestion(t, tags)));
            }
            if (tag >= 0)
                GPURT_THROW(InputError, name, line_no,
                            std::string(scene_tag_spec(tag).tag) + " opened at line " + std::to_string(block_line) +
                                " is not closed: expected a key, <next> or <end>, got " + scene_quote(t));
            tag = found;
            block_line = line_no;
            object_number = 0;
            open_object(line_no);
            continue;
        }
        if (tag < 0) {
            if (v12 && header_noun(t) >= 0)
                GPURT_THROW(InputError, name, line_no,
                            "header line " + scene_quote(t) +
                                " is out of place: the count lines that are given come right after the version "
                                "line, in the order lights, objects, materials, each at most once");
            GPURT_THROW(InputError, name, line_no,
                        "expected a tag such as <Sphere> to open a block, got " + scene_quote(t));
        }
        const SceneTagSpec& spec = scene_tag_spec(tag);
        const std::size_t colon = t.find(':');
        if (colon == std::string_view::npos)
            GPURT_THROW(InputError, name, line_no,
                        std::string("expected 'key: value' in ") + spec.tag + ", got " + scene_quote(t));
        const std::string key = scene_squeeze(t.substr(0, colon));
        const std::string_view value = scene_trim(t.substr(colon + 1));
        const int k = scene_key_index(spec, key);
        if (k < 0 || !scene_key_allowed(spec.keys[k], version)) {
            std::vector<std::string> names;
            for (int i = 0; i < spec.key_count; ++i)
                if (scene_key_allowed(spec.keys[i], version)) names.emplace_back(spec.keys[i].name);
            GPURT_THROW(InputError, name, line_no,
                        "unknown key " + scene_quote(key) + " in " + spec.tag +
                            " (expected one of: " + scene_key_list(spec, false, version) + ")" +
                            (k >= 0 ? "; " + scene_quote(key) + " needs 'scene file version " +
                                          (spec.keys[k].v13 ? "1.3'" : "1.2'")
                                    : scene_suggestion(key, names)));
        }
        SceneField& f = fields.at(k);
        if (f.set)
            GPURT_THROW(InputError, name, line_no,
                        "duplicate key " + scene_quote(key) + " in " + spec.tag + " (first at line " +
                            std::to_string(f.line) + ")");
        if (spec.keys[k].form != form_any) {  // <Camera>: the two forms don't mix (SPEC §8.0)
            for (int i = 0; i < spec.key_count; ++i) {
                const SceneKey& other = spec.keys[i];
                if (!fields.at(i).set || other.form == form_any || other.form == spec.keys[k].form) continue;
                const bool look = spec.keys[k].form == form_look_at;
                GPURT_THROW(InputError, name, line_no,
                            "camera " + scene_quote(key) + " belongs to the " + (look ? "look-at" : "vector") +
                                " form, but " + scene_quote(other.name) + " (line " + std::to_string(fields.at(i).line) +
                                ") to the " + (look ? "vector" : "look-at") +
                                " form: give either position, direction, up direction, right direction, zoom or "
                                "position, look at, up, fov");
            }
        }
        f.set = true;
        f.line = line_no;
        f.text = value;
        const std::string what = std::string(spec.noun) + " " + key;
        const SceneCtx ctx{name, line_no, what};
        switch (spec.keys[k].kind) {
            case SceneKind::vec3: f.v[0] = scene_vec3(value, ctx); break;
            case SceneKind::number: f.number = scene_number(value, ctx); break;
            case SceneKind::integer: f.integer = scene_integer(value, ctx); break;
            case SceneKind::text: break;  // f.text holds it
            case SceneKind::word: break;  // f.text holds it; scene_check_field checks it
            case SceneKind::on_off:
                if (value == "on") f.integer = 1;
                else if (value == "off") f.integer = 0;
                else ctx.fail(what + " must be 'on' or 'off', got " + scene_quote(value));
                break;
            case SceneKind::integer_pair: {
                const std::size_t comma = value.find(',');
                if (comma == std::string_view::npos || value.find(',', comma + 1) != std::string_view::npos)
                    ctx.fail(what + " must be 2 integers separated by a comma (n1, n2), got " + scene_quote(value));
                f.integer = scene_integer(scene_trim(value.substr(0, comma)), ctx);
                f.integer2 = scene_integer(scene_trim(value.substr(comma + 1)), ctx);
                break;
            }
            case SceneKind::vec3_or_number:
                if (value.find(',') == std::string_view::npos) {
                    f.v[0] = Vec3(scene_number(value, ctx));
                } else {
                    f.v[0] = scene_vec3(value, ctx);
                }
                break;
            case SceneKind::vertices: {
                const bool normals = key == "normals";
                std::size_t count = 1;
                for (char c : value) count += c == ';';
                if (count != 3)
                    ctx.fail(std::string(normals ? "triangle normals must be 3 vectors" : "triangle vertices must be 3 points") +
                             " separated by ';' (x, y, z; x, y, z; x, y, z), got " + std::to_string(count) + " in " +
                             scene_quote(value));
                std::size_t start = 0;
                for (int v = 0; v < 3; ++v) {
                    const std::size_t semi = value.find(';', start);
                    const std::string vwhat = std::string(normals ? "triangle normal " : "triangle vertex ") +
                                              std::string(1, static_cast<char>('A' + v));
                    const SceneCtx vctx{name, line_no, vwhat};
                    f.v[v] =
                        scene_vec3(value.substr(start, semi == std::string_view::npos ? semi : semi - start), vctx);
                    start = semi + 1;
                }
                break;
            }
        }
        scene_check_field(tag, key, f, ctx);
    }
    if (tag >= 0)
        GPURT_THROW(InputError, name, block_line,
                    std::string(scene_tag_spec(tag).tag) + " is not closed: the file ends (line " +
                        std::to_string(line_no) + ") before its <end>");

    // ---- whole-file checks -----------------------------------------------------------
    const unsigned long long defined[3] = {defined_lights, defined_objects, defined_materials};
    const char* singular[3] = {"light", "object", "material"};
    for (int h = 0; h < 3; ++h)
        if (given[h] && defined[h] != header[h])
            GPURT_THROW(InputError, name, 0,
                        "header says " + scene_plural(header[h], singular[h], header_nouns[h]) + ", file defines " +
                            std::to_string(defined[h]));
    if (!camera_line) GPURT_THROW(InputError, name, 0, "no <Camera> block: exactly one is required");
    if (!screen_line) GPURT_THROW(InputError, name, 0, "no <Screen> block: exactly one is required");
    for (const ScenePendingMaterial& p : pending)
        if (static_cast<unsigned long long>(p.index) > defined_materials)
            GPURT_THROW(InputError, name, p.line,
                        std::string(p.noun) + " material " + scene_show(p.text) +
                            " is out of range: the file defines " +
                            (defined_materials ? scene_plural(defined_materials, "material", "materials") + " (1.." +
                                                     std::to_string(defined_materials) + ")"
                                               : std::string("no materials")));
    // Meshes add many triangles per object; spheres and triangles read after a mesh could
    // still push the total past the limit.
    if (scene.object_count() > k_max_objects)
        GPURT_THROW(InputError, name, 0,
                    "the scene has " + std::to_string(scene.object_count()) +
                        " primitives (spheres + triangles, mesh triangles included), more than the limit of " +
                        std::to_string(k_max_objects));
    {
        // Every light counts against the limit: point, area, spot and directional lights, the
        // triangle lights of emissive `mtl: on` faces and a glTF mesh's lights.
        const std::size_t lights =
            scene.lights.size() + scene.area_lights.size() + scene.spot_lights.size() + scene.directional_lights.size();
        if (lights > k_max_lights)
            GPURT_THROW(InputError, name, 0,
                        "the scene has " + std::to_string(lights) +
                            " lights (point, area, spot and directional, the triangle lights of emissive mesh faces "
                            "and the lights of its glTF meshes together), more than the limit of " +
                            std::to_string(k_max_lights));
    }
    if (!mtl_materials.empty()) {  // `mtl: on` meshes: their materials after the file's own
        if (scene.materials.size() + mtl_materials.size() > k_max_materials)
            GPURT_THROW(InputError, name, 0,
                        "the scene has " + std::to_string(scene.materials.size() + mtl_materials.size()) +
                            " materials (its own and those of its `mtl: on` and glTF meshes), more than the limit "
                            "of " +
                            std::to_string(k_max_materials));
        const auto base = static_cast<std::uint32_t>(scene.materials.size());
        scene.materials.insert(scene.materials.end(), mtl_materials.begin(), mtl_materials.end());
        for (Triangle& t : scene.triangles)
            if (t.material & k_mtl_pending) t.material = base + (t.material & ~k_mtl_pending);
    }
    if (look_at.set) {  // SPEC §8.0
        const Vec3 to = look_at.look_at - look_at.position;
        const float dist = glm::length(to);
        if (!std::isfinite(dist))
            GPURT_THROW(InputError, name, look_at.look_at_line,
                        "camera look at is too far from position: their distance overflows a float");
        Camera cam{};
        const Vec3 up = scene_normalize(look_at.up);  // non-zero (checked on its line); any length
        switch (look_at_camera(look_at.position, look_at.look_at, up, look_at.fov, scene.camera.width,
                               scene.camera.height, cam)) {
            case LookAtError::ok: break;
            case LookAtError::same_point:
                GPURT_THROW(InputError, name, look_at.look_at_line,
                            "camera look at equals position: there is no view direction");
            case LookAtError::bad_fov:  // checked on its line
                GPURT_THROW(InputError, name, look_at.look_at_line, "camera fov must be > 0 and < 180");
            case LookAtError::up_parallel: {
                char buf[96];
                std::snprintf(buf, sizeof buf, " (|cos| = %.6g, must be <= 0.9999)",
                              scene_abs_cos(scene_normalize(to), up));
                GPURT_THROW(InputError, name, look_at.up_line,
                            std::string("camera up is parallel to the view direction (look at - position)") + buf);
            }
        }
        if (!(std::isfinite(cam.zoom) && cam.zoom > 0.0f))
            GPURT_THROW(InputError, name, look_at.fov_line,
                        "camera fov is too small: the zoom it makes, (height/2)/tan(fov/2), overflows a float");
        scene.camera = cam;
    }
    scene.epsilon = scene_epsilon(scene);
    return scene;
}

inline Scene read_scene_file(const std::string& path, std::vector<std::string>* warnings,
                             const SceneReadOptions& options) {
    const std::string text =
        read_input_file(path, InputSpec{"scene file", k_max_scene_file_bytes, "file"}, options.control);
    return parse_scene_text(text, path, warnings, options);
}

}  // namespace gpurt
