#pragma once
/// \file io/gltf.hpp
/// glTF 2.0 models (`.gltf` with its `.bin` files and images, `.glb`, data URIs) through
/// Debian's tinygltf 2.7 (libtinygltf-dev). Debian ships tinygltf compiled, as libtinygltf.so
/// (CMake: TinyGLTF::TinyGLTF), with its JSON parser and its own stb_image built in: so no
/// translation unit here defines TINYGLTF_IMPLEMENTATION, the header only declares, and no
/// second copy of stb_image or nlohmann::json is compiled. Every file tinygltf opens goes
/// through gpurt's bounded reader (io/read_file.hpp) by tinygltf's file-system hooks, and every
/// image through gpurt's own decoder (io/texture_file.hpp: 8-bit PNG or JPEG, sRGB-decoded)
/// by its image-loader hook.
///
/// What is read: the default scene's node tree (matrix or TRS), triangle primitives (lists,
/// strips and fans; indexed or not) with POSITION, NORMAL and TEXCOORD_0, pbrMetallicRoughness
/// materials with KHR_materials_transmission, _ior, _volume and _emissive_strength (emissive
/// triangles become triangle lights, as MTL Ke faces do), KHR_lights_punctual lights and
/// the first perspective camera. docs/scene-format.md ("glTF 2.0 models") has the mapping onto
/// gpurt's materials and lights. Host-only; never prints (warnings are returned); link
/// TinyGLTF::TinyGLTF.
#include "gpurt/aabb.hpp"
#include "gpurt/error.hpp"
#include "gpurt/io/obj.hpp"
#include "gpurt/io/read_file.hpp"
#include "gpurt/io/texture_file.hpp"
#include "gpurt/light.hpp"
#include "gpurt/scene.hpp"
#include "gpurt/material.hpp"
#include "gpurt/spot_light.hpp"
#include "gpurt/texture.hpp"
#include "gpurt/triangle.hpp"
#include "gpurt/triangle_shading.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <sys/stat.h>
#include <tiny_gltf.h>

namespace gpurt {

/// Largest .gltf, .glb or .bin file read (docs/robustness.md).
constexpr std::size_t k_max_gltf_file_bytes = std::size_t(1) << 30;  ///< 1 GiB
/// Most nodes of one glTF file's default scene that are walked.
constexpr std::size_t k_max_gltf_nodes = std::size_t(1) << 20;

/// Triangle::material of a glTF triangle whose primitive has no material: the caller's own.
constexpr std::uint32_t k_gltf_no_material = 0xffffffffu;

/// A glTF file as tinygltf read it, its images decoded: what a scene that places one file many
/// times keeps once.
struct GltfAsset {
    std::string path;
    tinygltf::Model model;
    std::vector<TextureImage> images;   ///< decoded image of each model.images[i] (empty: none)
    std::vector<std::string> warnings;  ///< "PATH: warning: ..." lines of the read
};

/// How a glTF file is placed in a scene.
struct GltfLoadOptions {
    MeshTransform transform;  ///< applied on top of each node's transform
    bool smooth = true;       ///< vertex normals (the file's NORMAL, else computed); false: flat
    std::size_t max_triangles = 1u << 24;
    ReadControl control;
    std::vector<std::string>* opened_files = nullptr;  ///< every file opened is appended
};

/// The first perspective camera of the default scene, placed.
struct GltfCamera {
    bool set = false;
    Vec3 position{0.0f}, dir{0.0f, 0.0f, -1.0f}, up{0.0f, 1.0f, 0.0f};
    float yfov = 0.0f;    ///< vertical field of view, radians
    float aspect = 0.0f;  ///< width / height, 0 when the file gives none
};

/// A glTF model placed: its triangles and what they index, all numbered from 0 within the
/// model (append_gltf_to_scene renumbers them).
struct GltfModel {
    /// material: index into `materials`, or k_gltf_no_material; shading: 0 or 1 + index into
    /// `shading`, whose `texture` indexes `textures` (offsets into `texels`).
    std::vector<Triangle> triangles;
    std::vector<TriangleShading> shading;
    std::vector<Material> materials;
    std::vector<Texture> textures;
    std::vector<Vec3> texels;
    std::vector<PointLight> point_lights;
    std::vector<SpotLight> spot_lights;
    std::vector<DirectionalLight> directional_lights;
    /// One triangle light per triangle of an emissive material (emissiveFactor > 0), the
    /// lights of OBJ/MTL Ke faces (docs/rendering.md, "Emission and triangle lights").
    std::vector<AreaLight> triangle_lights;
    GltfCamera camera;
    std::vector<std::string> warnings;  ///< the asset's and the placement's
    std::size_t light_count() const {
        return point_lights.size() + spot_lights.size() + directional_lights.size() + triangle_lights.size();
    }
};

namespace detail {

inline const InputSpec& gltf_spec() {
    static const InputSpec spec{"glTF file", k_max_gltf_file_bytes, "glTF file", false, true};
    return spec;
}

/// What the hooks tinygltf calls share: the first gpurt error one of them threw (rethrown
/// once tinygltf returns, so that no exception crosses the library) and the decoded images.
struct GltfHookState {
    std::string path;
    ReadControl control;
    std::vector<std::string>* opened = nullptr;
    std::exception_ptr error;
    std::map<int, TextureImage> images;
    std::vector<int> in_buffers;  ///< images in a bufferView: decoded after the load (gltf_load_image)
    bool ktx2 = false;
};

inline bool gltf_file_exists(const std::string& path, void*) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

inline std::string gltf_expand_path(const std::string& path, void*) { return path; }

inline bool gltf_read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                                 void* user) {
    auto* st = static_cast<GltfHookState*>(user);
    try {
        InputFile file(path, gltf_spec());
        if (st->opened) st->opened->push_back(path);
        const std::string bytes = file.read_all(st->control);
        out->assign(bytes.begin(), bytes.end());
        return true;
    } catch (const std::exception& e) {
        if (!st->error) st->error = std::current_exception();
        if (err) *err += e.what();
        return false;
    }
}

inline bool gltf_no_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "gpurt does not write while reading";
    return false;
}

inline bool gltf_load_image(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                            const unsigned char* bytes, int size, void* user) {
    auto* st = static_cast<GltfHookState*>(user);
    image->image.clear();  // gpurt keeps its own decoded copy (linear texels)
    // tinygltf 2.7 hands an image in a bufferView over as &buffer[byteOffset] and byteLength
    // without checking that the view lies within its buffer (fuzz_gltf found the overread):
    // such an image is decoded after the load, from the model, once its view is checked.
    if (image->bufferView >= 0) {
        st->in_buffers.push_back(index);
        return true;
    }
    if (size >= 12 && std::memcmp(bytes, "\xABKTX 20\xBB\r\n\x1A\n", 12) == 0) {
        st->ktx2 = true;  // left out, with the warning of unsupported features
        return true;
    }
    try {
        st->control.check();
        TextureImage img =
            decode_texture(std::string(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(size)),
                           st->path + ": image " + std::to_string(index));
        image->width = static_cast<int>(img.width);
        image->height = static_cast<int>(img.height);
        image->component = 3;
        image->bits = 8;
        st->images[index] = std::move(img);
        return true;
    } catch (const std::exception& e) {
        if (!st->error) st->error = std::current_exception();
        if (err) *err += e.what();
        return false;
    }
}

/// A number of a JSON object (tinygltf::Value), `fallback` where it is absent or no number.
inline double gltf_number(const tinygltf::Value& obj, const char* key, double fallback) {
    if (!obj.IsObject() || !obj.Has(key)) return fallback;
    const tinygltf::Value& v = obj.Get(key);
    return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

inline const tinygltf::Value* gltf_extension(const tinygltf::ExtensionMap& ext, const char* name) {
    const auto it = ext.find(name);
    return it == ext.end() ? nullptr : &it->second;
}

}  // namespace detail

/// Reads glTF file `path` (`.glb` when it starts with the binary magic "glTF", else JSON) with
/// its buffers and images. Throws IoError when the OS refuses a file (missing .bin, missing
/// model), InputError "PATH: message" for what gpurt or tinygltf refuses (a parse error, an
/// image that is not an 8-bit PNG or JPEG, a file over k_max_gltf_file_bytes), Cancelled.
inline GltfAsset parse_gltf_file(InputFile& file, const std::string& path, const ReadControl& control = {},
                                 std::vector<std::string>* opened_files = nullptr) {
    if (opened_files) opened_files->push_back(path);
    const std::string bytes = file.read_all(control);
    detail::GltfHookState st;
    st.path = path;
    st.control = control;
    st.opened = opened_files;
    tinygltf::TinyGLTF loader;
    loader.SetFsCallbacks(tinygltf::FsCallbacks{detail::gltf_file_exists, detail::gltf_expand_path,
                                                detail::gltf_read_whole_file, detail::gltf_no_write, &st});
    loader.SetImageLoader(detail::gltf_load_image, &st);
    GltfAsset asset;
    asset.path = path;
    const std::size_t slash = path.find_last_of('/');
    const std::string base = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
    std::string err, warn;
    const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (bytes.size() > 0xffffffffu) GPURT_THROW(InputError, path, 0, "glTF file is too large");
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const auto len = static_cast<unsigned int>(bytes.size());
    const bool ok = glb ? loader.LoadBinaryFromMemory(&asset.model, &err, &warn, data, len, base)
                        : loader.LoadASCIIFromString(&asset.model, &err, &warn, bytes.data(), len, base);
    if (st.error) {
        try {
            std::rethrow_exception(st.error);
        } catch (const Cancelled&) { throw; } catch (const IoError& e) {
            GPURT_THROW(IoError, path + ": " + e.what());
        } catch (const InputError& e) { GPURT_THROW(InputError, path, 0, e.what()); }
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        for (char& c : err)
            if (c == '\n') c = ';';
        GPURT_THROW(InputError, path, 0,
                    "cannot read glTF: " + (err.empty() ? std::string("parse error") : detail::show_text(err)));
    }
    asset.images.resize(asset.model.images.size());
    for (auto& [index, img] : st.images)
        if (index >= 0 && static_cast<std::size_t>(index) < asset.images.size()) asset.images[index] = std::move(img);
    for (const int index : st.in_buffers) {
        if (index < 0 || static_cast<std::size_t>(index) >= asset.model.images.size()) continue;
        const tinygltf::Image& img = asset.model.images[static_cast<std::size_t>(index)];
        const std::string name = "image " + std::to_string(index);
        if (img.bufferView < 0 || static_cast<std::size_t>(img.bufferView) >= asset.model.bufferViews.size())
            GPURT_THROW(InputError, path, 0, name + " names bufferView " + std::to_string(img.bufferView) + ", out of range");
        const tinygltf::BufferView& v = asset.model.bufferViews[static_cast<std::size_t>(img.bufferView)];
        if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= asset.model.buffers.size())
            GPURT_THROW(InputError, path, 0,
                        "bufferView " + std::to_string(img.bufferView) + " names buffer " + std::to_string(v.buffer) +
                            ", out of range");
        const std::vector<unsigned char>& buf = asset.model.buffers[static_cast<std::size_t>(v.buffer)].data;
        if (v.byteOffset > buf.size() || v.byteLength > buf.size() - v.byteOffset)
            GPURT_THROW(InputError, path, 0,
                        name + ": bufferView " + std::to_string(img.bufferView) + " reaches past the end of buffer " +
                            std::to_string(v.buffer) + " (" + std::to_string(buf.size()) + " bytes)");
        const unsigned char* view = buf.data() + v.byteOffset;
        if (v.byteLength >= 12 && std::memcmp(view, "\xABKTX 20\xBB\r\n\x1A\n", 12) == 0) {
            st.ktx2 = true;
            continue;
        }
        control.check();
        asset.images[static_cast<std::size_t>(index)] =
            decode_texture(std::string(reinterpret_cast<const char*>(view), v.byteLength), path + ": " + name);
    }

    // The features gpurt leaves out, named once.
    const tinygltf::Model& m = asset.model;
    std::vector<std::string> missing;
    const auto used = [&](const char* ext) {
        return std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), ext) != m.extensionsUsed.end() ||
               std::find(m.extensionsRequired.begin(), m.extensionsRequired.end(), ext) != m.extensionsRequired.end();
    };
    if (used("KHR_draco_mesh_compression")) missing.emplace_back("Draco mesh compression");
    if (used("EXT_meshopt_compression") || used("KHR_meshopt_compression")) missing.emplace_back("meshopt compression");
    bool skinned = !m.skins.empty();
    for (const tinygltf::Node& n : m.nodes) skinned = skinned || n.skin >= 0;
    if (skinned) missing.emplace_back("skins");
    bool morphs = false, sparse = false;
    for (const tinygltf::Mesh& mesh : m.meshes)
        for (const tinygltf::Primitive& p : mesh.primitives) morphs = morphs || !p.targets.empty();
    for (const tinygltf::Accessor& a : m.accessors) sparse = sparse || a.sparse.isSparse;
    if (morphs) missing.emplace_back("morph targets");
    if (sparse) missing.emplace_back("sparse accessors");
    bool ktx2 = st.ktx2 || used("KHR_texture_basisu");
    for (const tinygltf::Image& img : m.images) ktx2 = ktx2 || img.mimeType == "image/ktx2";
    if (ktx2) missing.emplace_back("KTX2 images");
    bool emissive_texture = false;  // the emissiveFactor is used, its texture not
    for (const tinygltf::Material& mat : m.materials)
        emissive_texture = emissive_texture || mat.emissiveTexture.index >= 0;
    if (emissive_texture) missing.emplace_back("emissive textures");
    if (!missing.empty()) {
        std::string line = path + ": warning: not supported, left out: ";
        for (std::size_t i = 0; i < missing.size(); ++i) line += (i ? ", " : "") + missing[i];
        asset.warnings.push_back(line);
    }
    return asset;
}

namespace detail {

/// An accessor's elements as floats (`want` components each), checked against its buffer.
struct GltfAccessorReader {
    const tinygltf::Model& m;
    const std::string& path;

    [[noreturn]] void fail(const std::string& what) const { GPURT_THROW(InputError, path, 0, what); }

    const tinygltf::Accessor& accessor(int index, const std::string& what) const {
        if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size())
            fail(what + " names accessor " + std::to_string(index) + ", out of range (the file has " +
                 std::to_string(m.accessors.size()) + " accessors)");
        return m.accessors[static_cast<std::size_t>(index)];
    }

    /// Pointer to element 0 and the stride; null for an accessor without a bufferView (zeros).
    const unsigned char* locate(const tinygltf::Accessor& a, int index, std::size_t elem_bytes,
                                std::size_t& stride) const {
        const std::string name = "accessor " + std::to_string(index);
        if (a.bufferView < 0) {
            stride = 0;
            return nullptr;
        }
        if (static_cast<std::size_t>(a.bufferView) >= m.bufferViews.size())
            fail(name + " names bufferView " + std::to_string(a.bufferView) + ", out of range");
        const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
        if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= m.buffers.size())
            fail("bufferView " + std::to_string(a.bufferView) + " names buffer " + std::to_string(v.buffer) +
                 ", out of range");
        const std::vector<unsigned char>& data = m.buffers[static_cast<std::size_t>(v.buffer)].data;
        if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
            fail("bufferView " + std::to_string(a.bufferView) + " reaches past the end of buffer " +
                 std::to_string(v.buffer) + " (" + std::to_string(data.size()) + " bytes)");
        stride = v.byteStride > 0 ? v.byteStride : elem_bytes;
        if (a.count == 0) return data.data();
        const unsigned long long need = static_cast<unsigned long long>(a.byteOffset) +
                                        static_cast<unsigned long long>(a.count - 1) * stride + elem_bytes;
        if (a.count > (std::size_t(1) << 40) || need > v.byteLength)
            fail(name + " reaches past the end of its bufferView " + std::to_string(a.bufferView) + " (" +
                 std::to_string(a.count) + " elements of " + std::to_string(elem_bytes) + " bytes, stride " +
                 std::to_string(stride) + ", from byte " + std::to_string(a.byteOffset) + " of " +
                 std::to_string(v.byteLength) + ")");
        return data.data() + v.byteOffset + a.byteOffset;
    }

    /// Float attribute of `comps` components (VEC3 positions and normals; VEC2 texture
    /// coordinates, which may also be normalized unsigned bytes or shorts).
    std::vector<float> floats(int index, int type, int comps, const std::string& what) const {
        const tinygltf::Accessor& a = accessor(index, what);
        if (a.type != type)
            fail(what + " (accessor " + std::to_string(index) + ") must be of type " + (comps == 3 ? "VEC3" : "VEC2"));
        int csize = 0;
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) csize = 4;
        else if (comps == 2 && a.normalized && a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) csize = 1;
        else if (comps == 2 && a.normalized && a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) csize = 2;
        else
            fail(what + " (accessor " + std::to_string(index) + ") has a component type gpurt does not read (" +
                 std::to_string(a.componentType) + "); it reads FLOAT" +
                 (comps == 2 ? " and normalized bytes and shorts" : ""));
        std::size_t stride = 0;
        const unsigned char* p = locate(a, index, static_cast<std::size_t>(csize * comps), stride);
        std::vector<float> out(a.count * static_cast<std::size_t>(comps), 0.0f);
        if (!p) return out;
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* e = p + i * stride;
            for (int c = 0; c < comps; ++c) {
                float f = 0.0f;
                if (csize == 4) {
                    std::memcpy(&f, e + 4 * c, 4);
                } else if (csize == 1) {
                    f = static_cast<float>(e[c]) / 255.0f;
                } else {
                    std::uint16_t s = 0;
                    std::memcpy(&s, e + 2 * c, 2);
                    f = static_cast<float>(s) / 65535.0f;
                }
                out[i * static_cast<std::size_t>(comps) + static_cast<std::size_t>(c)] = f;
            }
        }
        return out;
    }

    std::vector<std::uint32_t> indices(int index, const std::string& what) const {
        const tinygltf::Accessor& a = accessor(index, what);
        int csize = 0;
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) csize = 1;
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) csize = 2;
        if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) csize = 4;
        if (a.type != TINYGLTF_TYPE_SCALAR || csize == 0)
            fail(what + " (accessor " + std::to_string(index) + ") must be SCALAR unsigned bytes, shorts or ints");
        std::size_t stride = 0;
        const unsigned char* p = locate(a, index, static_cast<std::size_t>(csize), stride);
        std::vector<std::uint32_t> out(a.count, 0u);
        if (!p) return out;
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* e = p + i * stride;
            if (csize == 1) {
                out[i] = e[0];
            } else if (csize == 2) {
                std::uint16_t s = 0;
                std::memcpy(&s, e, 2);
                out[i] = s;
            } else {
                std::memcpy(&out[i], e, 4);
            }
        }
        return out;
    }
};

/// Column-major 4×4 in double, as glTF stores node matrices.
using GltfMat = glm::dmat4;

inline GltfMat gltf_node_matrix(const tinygltf::Node& n, std::size_t index, const std::string& path) {
    const auto bad = [&](const char* what) {
        GPURT_THROW(InputError, path, 0, "node " + std::to_string(index) + " has " + what);
    };
    GltfMat out(1.0);
    if (!n.matrix.empty()) {
        if (n.matrix.size() != 16) bad("a matrix that is not 16 numbers");
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) out[c][r] = n.matrix[static_cast<std::size_t>(4 * c + r)];
    } else {
        GltfMat t(1.0), r(1.0), s(1.0);
        if (!n.translation.empty()) {
            if (n.translation.size() != 3) bad("a translation that is not 3 numbers");
            t[3] = glm::dvec4(n.translation[0], n.translation[1], n.translation[2], 1.0);
        }
        if (!n.rotation.empty()) {
            if (n.rotation.size() != 4) bad("a rotation that is not 4 numbers (a quaternion x, y, z, w)");
            double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
            const double len = std::sqrt(x * x + y * y + z * z + w * w);
            if (!(len > 0.0) || !std::isfinite(len)) bad("a rotation quaternion of length 0 or not finite");
            x /= len, y /= len, z /= len, w /= len;
            r[0] = glm::dvec4(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0);
            r[1] = glm::dvec4(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0);
            r[2] = glm::dvec4(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0);
        }
        if (!n.scale.empty()) {
            if (n.scale.size() != 3) bad("a scale that is not 3 numbers");
            s[0][0] = n.scale[0], s[1][1] = n.scale[1], s[2][2] = n.scale[2];
        }
        out = t * r * s;
    }
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(out[c][r])) bad("a transform that is not finite");
    return out;
}

/// Material of glTF material `g` (docs/scene-format.md, "glTF 2.0 models"); `color` gets its
/// base color.
inline Material gltf_material(const tinygltf::Material& g, Vec3& color) {
    const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
    const auto factor = [](const std::vector<double>& v, std::size_t i, double fallback) {
        const double x = i < v.size() ? v[i] : fallback;
        return std::isfinite(x) ? x : fallback;
    };
    const auto unit = [](double x) { return static_cast<float>(std::min(1.0, std::max(0.0, x))); };
    color = Vec3(unit(factor(pbr.baseColorFactor, 0, 1.0)), unit(factor(pbr.baseColorFactor, 1, 1.0)),
                 unit(factor(pbr.baseColorFactor, 2, 1.0)));
    const float alpha = unit(factor(pbr.baseColorFactor, 3, 1.0));
    const float metallic = unit(std::isfinite(pbr.metallicFactor) ? pbr.metallicFactor : 1.0);
    const float rough = unit(std::isfinite(pbr.roughnessFactor) ? pbr.roughnessFactor : 1.0);
    Material m{};
    const float a2 = std::max(rough * rough * rough * rough, 1e-4f);  // α = roughness², Blinn-Phong n = 2/α² − 2
    m.shininess = std::min(10000.0f, std::max(1.0f, 2.0f / a2 - 2.0f));
    m.specular = 1.0f - rough;
    m.reflection = metallic * (1.0f - rough);
    m.refraction = 1.0f;
    m.transparency = 0.0f;
    if (g.alphaMode == "BLEND" && alpha < 1.0f) m.transparency = 1.0f - alpha;
    float ior = 1.5f;
    if (const tinygltf::Value* e = detail::gltf_extension(g.extensions, "KHR_materials_ior")) {
        const double v = detail::gltf_number(*e, "ior", 1.5);
        if (std::isfinite(v) && v >= 1.0) ior = static_cast<float>(v);
    }
    if (const tinygltf::Value* e = detail::gltf_extension(g.extensions, "KHR_materials_transmission")) {
        const float t = unit(detail::gltf_number(*e, "transmissionFactor", 0.0));
        if (t > 0.0f) {
            m.transparency = std::max(m.transparency, t);
            m.refraction = ior;
            m.flags |= k_material_fresnel;
        }
    }
    if (const tinygltf::Value* e = detail::gltf_extension(g.extensions, "KHR_materials_volume")) {
        const double d = detail::gltf_number(*e, "attenuationDistance", 0.0);
        if (d > 0.0 && std::isfinite(d) && e->Has("attenuationColor") && e->Get("attenuationColor").IsArray() &&
            e->Get("attenuationColor").ArrayLen() == 3) {
            const tinygltf::Value& c = e->Get("attenuationColor");
            float s[3];
            for (int i = 0; i < 3; ++i) {
                const double ci = c.Get(i).IsNumber() ? c.Get(i).GetNumberAsDouble() : 1.0;
                s[i] = ci > 0.0 && ci <= 1.0 ? static_cast<float>(-std::log(ci) / d) : (ci > 1.0 ? 0.0f : 1e4f);
            }
            m.absorption = Vec3(s[0], s[1], s[2]);
        }
    }
    // Emission: emissiveFactor (radiance, linear) times KHR_materials_emissive_strength.
    double strength = 1.0;
    if (const tinygltf::Value* e = detail::gltf_extension(g.extensions, "KHR_materials_emissive_strength")) {
        const double v = detail::gltf_number(*e, "emissiveStrength", 1.0);
        if (std::isfinite(v) && v >= 0.0) strength = v;
    }
    float em[3];
    for (int i = 0; i < 3; ++i) {
        const double x = factor(g.emissiveFactor, static_cast<std::size_t>(i), 0.0) * strength;
        em[i] = x > 0.0 ? static_cast<float>(std::min(x, 1e30)) : 0.0f;
    }
    m.emission = Vec3(em[0], em[1], em[2]);
    return m;
}

}  // namespace detail

/// Places `asset`'s default scene (or scene 0, or every root node where the file names no
/// scene) by `opt`: every triangle primitive of every node, in world space through the node
/// tree and then opt.transform; degenerate triangles are dropped. Throws InputError
/// "PATH: message" for a malformed file (an index out of range, an accessor past its buffer,
/// a position that is not finite, a node cycle or a node with two parents), no triangles or
/// more than opt.max_triangles, and Cancelled.
inline GltfModel place_gltf(const GltfAsset& asset, const GltfLoadOptions& opt) {
    const tinygltf::Model& m = asset.model;
    const std::string& path = asset.path;
    const detail::GltfAccessorReader reader{m, path};
    GltfModel out;
    out.warnings = asset.warnings;
    const auto fail = [&](const std::string& what) { GPURT_THROW(InputError, path, 0, what); };

    // Materials, and the texture each textured one needs (base color × its factor, baked).
    std::vector<Vec3> material_color(m.materials.size());
    std::vector<std::uint32_t> material_texture(m.materials.size(), k_no_texture);
    for (std::size_t i = 0; i < m.materials.size(); ++i) {
        const tinygltf::Material& g = m.materials[i];
        out.materials.push_back(detail::gltf_material(g, material_color[i]));
        const tinygltf::TextureInfo& ti = g.pbrMetallicRoughness.baseColorTexture;
        if (ti.index < 0) continue;
        if (static_cast<std::size_t>(ti.index) >= m.textures.size())
            fail("material " + std::to_string(i) + " names texture " + std::to_string(ti.index) +
                 ", out of range (the file has " + std::to_string(m.textures.size()) + " textures)");
        const int source = m.textures[static_cast<std::size_t>(ti.index)].source;
        if (source < 0) continue;  // no image gpurt can read (a KTX2 one through an extension)
        if (static_cast<std::size_t>(source) >= m.images.size())
            fail("texture " + std::to_string(ti.index) + " names image " + std::to_string(source) +
                 ", out of range (the file has " + std::to_string(m.images.size()) + " images)");
        const TextureImage& img = asset.images[static_cast<std::size_t>(source)];
        if (img.texels.empty() || ti.texCoord != 0) continue;
        const Vec3 f = material_color[i];
        material_texture[i] = static_cast<std::uint32_t>(out.textures.size());
        out.textures.push_back(Texture{img.width, img.height, static_cast<std::uint32_t>(out.texels.size()), 0});
        for (const Vec3& t : img.texels) out.texels.push_back(t * f);
    }

    // The node tree of the scene, each node once: a node met twice is a cycle or a second parent.
    std::vector<int> roots;
    const int scene_index = m.defaultScene >= 0 ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
    if (scene_index >= 0) {
        if (static_cast<std::size_t>(scene_index) >= m.scenes.size())
            fail("the default scene " + std::to_string(scene_index) + " is out of range (the file has " +
                 std::to_string(m.scenes.size()) + " scenes)");
        roots = m.scenes[static_cast<std::size_t>(scene_index)].nodes;
    } else {
        std::vector<char> child(m.nodes.size(), 0);
        for (const tinygltf::Node& n : m.nodes)
            for (int c : n.children)
                if (c >= 0 && static_cast<std::size_t>(c) < m.nodes.size()) child[static_cast<std::size_t>(c)] = 1;
        for (std::size_t i = 0; i < m.nodes.size(); ++i)
            if (!child[i]) roots.push_back(static_cast<int>(i));
    }
    struct Visit {
        int node;
        detail::GltfMat world;
    };
    std::vector<Visit> order;
    std::vector<char> seen(m.nodes.size(), 0);
    std::vector<std::pair<int, detail::GltfMat>> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.emplace_back(*it, detail::GltfMat(1.0));
    while (!stack.empty()) {
        const auto [index, parent] = stack.back();
        stack.pop_back();
        if (index < 0 || static_cast<std::size_t>(index) >= m.nodes.size())
            fail("node " + std::to_string(index) + " is out of range (the file has " + std::to_string(m.nodes.size()) +
                 " nodes)");
        if (seen[static_cast<std::size_t>(index)])
            fail("node " + std::to_string(index) +
                 " is reached twice: the node hierarchy has a cycle or a node with two parents");
        seen[static_cast<std::size_t>(index)] = 1;
        const tinygltf::Node& n = m.nodes[static_cast<std::size_t>(index)];
        const detail::GltfMat world = parent * detail::gltf_node_matrix(n, static_cast<std::size_t>(index), path);
        order.push_back({index, world});
        if (order.size() > k_max_gltf_nodes)
            fail("the scene has more than " + std::to_string(k_max_gltf_nodes) + " nodes");
        for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.emplace_back(*c, world);
    }

    const auto place_point = [&](const detail::GltfMat& w, const Vec3& p) {
        const glm::dvec4 q = w * glm::dvec4(p.x, p.y, p.z, 1.0);
        return opt.transform.apply(Vec3(static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)));
    };
    const auto place_dir = [&](const glm::dmat3& w, const Vec3& d) {
        const glm::dvec3 q = w * glm::dvec3(d.x, d.y, d.z);
        return opt.transform.rotate(Vec3(static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)));
    };

    std::size_t lines_skipped = 0;
    for (const Visit& v : order) {
        opt.control.check();
        const tinygltf::Node& n = m.nodes[static_cast<std::size_t>(v.node)];
        const glm::dmat3 w3(v.world);
        const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(w3));
        // Camera: the first perspective one met.
        if (n.camera >= 0) {
            if (static_cast<std::size_t>(n.camera) >= m.cameras.size())
                fail("node " + std::to_string(v.node) + " names camera " + std::to_string(n.camera) + ", out of range");
            const tinygltf::Camera& c = m.cameras[static_cast<std::size_t>(n.camera)];
            if (!out.camera.set && c.type == "perspective") {
                const double yfov = c.perspective.yfov;
                if (!(yfov > 0.0 && yfov < 3.14159265358979))
                    fail("camera " + std::to_string(n.camera) + " has a yfov that is not in (0, pi)");
                GltfCamera& cam = out.camera;
                cam.position = place_point(v.world, Vec3(0.0f));
                const Vec3 d = place_dir(w3, Vec3(0.0f, 0.0f, -1.0f)), u = place_dir(w3, Vec3(0.0f, 1.0f, 0.0f));
                if (!(glm::length(d) > 0.0f) || !(glm::length(glm::cross(d, u)) > 0.0f))
                    fail("camera " + std::to_string(n.camera) + " is placed by a transform without a view direction");
                cam.dir = glm::normalize(d);
                cam.up = glm::normalize(u - glm::dot(u, cam.dir) * cam.dir);
                cam.yfov = static_cast<float>(yfov);
                cam.aspect = c.perspective.aspectRatio > 0.0 && std::isfinite(c.perspective.aspectRatio)
                                 ? static_cast<float>(c.perspective.aspectRatio)
                                 : 0.0f;
                cam.set = true;
            }
        }
        // KHR_lights_punctual.
        if (const tinygltf::Value* e = detail::gltf_extension(n.extensions, "KHR_lights_punctual")) {
            const double li = detail::gltf_number(*e, "light", -1.0);
            if (!(li >= 0.0 && li < static_cast<double>(m.lights.size())))
                fail("node " + std::to_string(v.node) + " names light " + std::to_string(static_cast<long long>(li)) +
                     ", out of range (the file has " + std::to_string(m.lights.size()) + " lights)");
            const tinygltf::Light& l = m.lights[static_cast<std::size_t>(li)];
            Vec3 c(1.0f);
            if (l.color.size() == 3) c = Vec3(l.color[0], l.color[1], l.color[2]);
            c *= static_cast<float>(l.intensity);
            if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z) && c.x >= 0.0f && c.y >= 0.0f &&
                  c.z >= 0.0f))
                fail("light " + std::to_string(static_cast<long long>(li)) +
                     " has a color × intensity that is not finite and >= 0");
            const Vec3 pos = place_point(v.world, Vec3(0.0f));
            Vec3 dir = place_dir(w3, Vec3(0.0f, 0.0f, -1.0f));
            if (l.type != "point") {
                if (!(glm::length(dir) > 0.0f))
                    fail("light " + std::to_string(static_cast<long long>(li)) + " has no direction");
                dir = glm::normalize(dir);
            }
            if (l.type == "point") {
                out.point_lights.push_back(PointLight{pos, c});
            } else if (l.type == "spot") {
                const double outer = std::min(std::max(l.spot.outerConeAngle, 0.0), 1.5707963267948966);
                const double inner = std::min(std::max(l.spot.innerConeAngle, 0.0), outer);
                SpotLight s{};
                s.position = pos;
                s.direction = dir;
                s.color = c;
                s.cos_outer = static_cast<float>(std::cos(outer));
                s.cos_inner = static_cast<float>(std::cos(inner));
                out.spot_lights.push_back(s);
            } else if (l.type == "directional") {
                DirectionalLight d{};
                d.direction = dir;
                d.color = c;
                out.directional_lights.push_back(d);
            } else {
                fail("light " + std::to_string(static_cast<long long>(li)) + " has type '" + detail::show_text(l.type) +
                     "': KHR_lights_punctual knows point, spot and directional");
            }
        }
        if (n.mesh < 0) continue;
        if (static_cast<std::size_t>(n.mesh) >= m.meshes.size())
            fail("node " + std::to_string(v.node) + " names mesh " + std::to_string(n.mesh) +
                 ", out of range (the file has " + std::to_string(m.meshes.size()) + " meshes)");
        const tinygltf::Mesh& mesh = m.meshes[static_cast<std::size_t>(n.mesh)];
        for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            opt.control.check();
            const tinygltf::Primitive& prim = mesh.primitives[pi];
            const std::string what = "mesh " + std::to_string(n.mesh) + " primitive " + std::to_string(pi);
            const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
            if (mode < TINYGLTF_MODE_TRIANGLES) {
                ++lines_skipped;
                continue;
            }
            if (mode > TINYGLTF_MODE_TRIANGLE_FAN) fail(what + " has mode " + std::to_string(mode) + ", not 0..6");
            if (detail::gltf_extension(prim.extensions, "KHR_draco_mesh_compression")) continue;  // warned
            const auto pos_it = prim.attributes.find("POSITION");
            if (pos_it == prim.attributes.end()) fail(what + " has no POSITION attribute");
            const auto is_sparse = [&](int a) {
                return a >= 0 && static_cast<std::size_t>(a) < m.accessors.size() &&
                       m.accessors[static_cast<std::size_t>(a)].sparse.isSparse;
            };
            if (is_sparse(pos_it->second) || is_sparse(prim.indices)) continue;  // warned
            if (prim.material >= 0 && static_cast<std::size_t>(prim.material) >= m.materials.size())
                fail(what + " names material " + std::to_string(prim.material) + ", out of range (the file has " +
                     std::to_string(m.materials.size()) + " materials)");
            const std::vector<float> pos = reader.floats(pos_it->second, TINYGLTF_TYPE_VEC3, 3, what + " POSITION");
            const std::size_t nv = pos.size() / 3;
            for (float f : pos)
                if (!std::isfinite(f)) fail(what + " has a POSITION that is not finite (NaN or infinity)");
            std::vector<float> nrm, uv;
            const auto n_it = prim.attributes.find("NORMAL");
            if (n_it != prim.attributes.end() && opt.smooth && !is_sparse(n_it->second)) {
                nrm = reader.floats(n_it->second, TINYGLTF_TYPE_VEC3, 3, what + " NORMAL");
                if (nrm.size() != pos.size()) fail(what + " has a NORMAL count unlike its POSITION count");
            }
            const int mat = prim.material;
            const bool textured = mat >= 0 && material_texture[static_cast<std::size_t>(mat)] != k_no_texture;
            const auto t_it = prim.attributes.find("TEXCOORD_0");
            if (textured && t_it != prim.attributes.end() && !is_sparse(t_it->second)) {
                uv = reader.floats(t_it->second, TINYGLTF_TYPE_VEC2, 2, what + " TEXCOORD_0");
                if (uv.size() / 2 != nv) fail(what + " has a TEXCOORD_0 count unlike its POSITION count");
            }
            std::vector<std::uint32_t> idx;
            if (prim.indices >= 0) {
                idx = reader.indices(prim.indices, what + " indices");
                for (std::size_t k = 0; k < idx.size(); ++k)
                    if (idx[k] >= nv)
                        fail(what + " index " + std::to_string(k) + " is " + std::to_string(idx[k]) +
                             ", out of range (the primitive has " + std::to_string(nv) + " vertices)");
            } else {
                idx.resize(nv);
                for (std::size_t k = 0; k < nv; ++k) idx[k] = static_cast<std::uint32_t>(k);
            }
            // Corners of each triangle (lists, strips with every other one turned, fans).
            std::vector<std::uint32_t> corners;
            if (mode == TINYGLTF_MODE_TRIANGLES) {
                corners.assign(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(idx.size() / 3 * 3));
            } else {
                for (std::size_t k = 2; k < idx.size(); ++k) {
                    const bool strip = mode == TINYGLTF_MODE_TRIANGLE_STRIP;
                    const std::uint32_t a = strip ? idx[k - 2] : idx[0], b = idx[k - 1], c = idx[k];
                    if (strip && (k % 2) == 1) corners.insert(corners.end(), {b, a, c});
                    else corners.insert(corners.end(), {a, b, c});
                }
            }
            if (corners.size() / 3 > opt.max_triangles - std::min(opt.max_triangles, out.triangles.size()))
                fail("the model has more than " + std::to_string(opt.max_triangles) + " triangles");
            std::vector<Vec3> placed(nv);
            for (std::size_t k = 0; k < nv; ++k)
                placed[k] = place_point(v.world, Vec3(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]));
            // Vertex normals: the file's (by the inverse transpose, then the mesh transform's
            // MeshTransform::normal), else summed from the faces around each vertex.
            std::vector<Vec3> vn;
            if (opt.smooth) {
                vn.assign(nv, Vec3(0.0f));
                if (!nrm.empty()) {
                    for (std::size_t k = 0; k < nv; ++k) {
                        const glm::dvec3 q = normal_matrix * glm::dvec3(nrm[3 * k], nrm[3 * k + 1], nrm[3 * k + 2]);
                        vn[k] = opt.transform.normal(
                            Vec3(static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z)));
                    }
                } else {
                    for (std::size_t k = 0; k + 2 < corners.size(); k += 3) {
                        const Vec3 &a = placed[corners[k]], &b = placed[corners[k + 1]], &c = placed[corners[k + 2]];
                        const Vec3 fn = glm::cross(b - a, c - a);
                        for (int j = 0; j < 3; ++j) vn[corners[k + static_cast<std::size_t>(j)]] += fn;
                    }
                }
            }
            const Vec3 color = mat >= 0 ? material_color[static_cast<std::size_t>(mat)] : Vec3(0.8f);
            // Room for the primitive's triangles at once (at least doubling, so that many small
            // primitives stay linear): not a doubling per push_back, which copies a million
            // triangles' 64 + 80 bytes some 20 times.
            const auto make_room = [](auto& array, std::size_t more) {
                if (array.capacity() < array.size() + more)
                    array.reserve(std::max(array.size() + more, 2 * array.capacity()));
            };
            make_room(out.triangles, corners.size() / 3);
            if (opt.smooth || !uv.empty()) make_room(out.shading, corners.size() / 3);
            for (std::size_t k = 0; k + 2 < corners.size(); k += 3) {
                const std::uint32_t ia = corners[k], ib = corners[k + 1], ic = corners[k + 2];
                Triangle t{};
                t.a = placed[ia];
                t.b = placed[ib];
                t.c = placed[ic];
                const Vec3 fn = glm::cross(t.b - t.a, t.c - t.a);
                const float area2 = glm::length(fn);
                if (!(area2 > 0.0f) || !std::isfinite(area2)) continue;
                t.color = color;
                t.material = mat >= 0 ? static_cast<std::uint32_t>(mat) : k_gltf_no_material;
                TriangleShading s{};
                s.texture = k_no_texture;
                if (opt.smooth) {
                    const Vec3 own = fn / area2;
                    Vec3* dst[3] = {&s.na, &s.nb, &s.nc};
                    const std::uint32_t ids[3] = {ia, ib, ic};
                    for (int j = 0; j < 3; ++j) {
                        const Vec3 q = vn[ids[j]];
                        const float len = glm::length(q);
                        *dst[j] = len > 0.0f && std::isfinite(len) ? q / len : own;
                    }
                    s.flags |= k_shade_normals;
                }
                if (!uv.empty()) {
                    s.ua = uv[2 * ia], s.va = 1.0f - uv[2 * ia + 1];  // glTF's v runs down the image
                    s.ub = uv[2 * ib], s.vb = 1.0f - uv[2 * ib + 1];
                    s.uc = uv[2 * ic], s.vc = 1.0f - uv[2 * ic + 1];
                    for (float f : {s.ua, s.va, s.ub, s.vb, s.uc, s.vc})
                        if (!std::isfinite(f)) fail(what + " has a TEXCOORD_0 that is not finite");
                    s.flags |= k_shade_uv;
                    s.texture = material_texture[static_cast<std::size_t>(mat)];
                }
                if (s.flags != 0) {
                    out.shading.push_back(s);
                    t.shading = static_cast<std::uint32_t>(out.shading.size());
                }
                if (mat >= 0 && emits(out.materials[static_cast<std::size_t>(mat)])) {
                    if (out.triangle_lights.size() >= k_max_triangle_lights)
                        fail("more than " + std::to_string(k_max_triangle_lights) +
                             " emissive triangles (triangles of a material with an emissiveFactor; each is a light)");
                    out.triangle_lights.push_back(
                        triangle_light(t.a, t.b, t.c, out.materials[static_cast<std::size_t>(mat)].emission));
                }
                out.triangles.push_back(t);
                if (out.triangles.size() > opt.max_triangles)
                    fail("the model has more than " + std::to_string(opt.max_triangles) + " triangles");
                if ((out.triangles.size() & 0xFFFFF) == 0) opt.control.check();
            }
        }
    }
    if (lines_skipped > 0)
        out.warnings.push_back(path + ": warning: " + std::to_string(lines_skipped) +
                               " point and line primitives skipped (gpurt renders triangles)");
    if (out.triangles.empty()) fail("the model has no triangles (in its default scene)");

    // Point and spot lights fall off with distance in glTF (intensity in candela); gpurt's do
    // not: the falloff is taken once, at the distance from each light to the model's centre.
    if (!out.point_lights.empty() || !out.spot_lights.empty()) {
        Aabb box = Aabb::empty();
        for (const Triangle& t : out.triangles) {
            box.extend(t.a);
            box.extend(t.b);
            box.extend(t.c);
        }
        const Vec3 centre = box.center();
        const auto falloff = [&](const Vec3& p) {
            const float d = glm::length(p - centre);
            return d > 0.0f && std::isfinite(d * d) ? 1.0f / (d * d) : 1.0f;
        };
        for (PointLight& l : out.point_lights) l.color *= falloff(l.position);
        for (SpotLight& l : out.spot_lights) l.color *= falloff(l.position);
    }
    return out;
}

/// Reads and places glTF file `path` (parse_gltf_file, then place_gltf).
inline GltfModel load_gltf(const std::string& path, const GltfLoadOptions& opt = {}) {
    InputFile file(path, detail::gltf_spec());
    const GltfAsset asset = parse_gltf_file(file, path, opt.control, opt.opened_files);
    return place_gltf(asset, opt);
}

/// Adds `model` to `scene`: its materials at material index `material_base` on (a triangle
/// without a glTF material gets `own_material` and, with `color`, that color), its textures,
/// shading records and lights after the scene's own. With `override_color` every triangle
/// takes `color`.
inline void append_gltf_to_scene(Scene& scene, const GltfModel& model, std::uint32_t material_base,
                                 std::uint32_t own_material, const Vec3& color, bool override_color) {
    const auto tex_base = static_cast<std::uint32_t>(scene.textures.size());
    const auto texel_base = static_cast<std::uint32_t>(scene.texels.size());
    const auto shading_base = static_cast<std::uint32_t>(scene.triangle_shading.size());
    for (Texture t : model.textures) {
        t.offset += texel_base;
        scene.textures.push_back(t);
    }
    scene.texels.insert(scene.texels.end(), model.texels.begin(), model.texels.end());
    for (TriangleShading s : model.shading) {
        if (s.texture != k_no_texture) s.texture += tex_base;
        scene.triangle_shading.push_back(s);
    }
    scene.triangles.reserve(scene.triangles.size() + model.triangles.size());
    for (Triangle t : model.triangles) {
        if (t.material == k_gltf_no_material) {
            t.material = own_material;
            t.color = color;
        } else {
            t.material += material_base;
        }
        if (override_color) t.color = color;
        if (t.shading != 0) t.shading += shading_base;
        scene.triangles.push_back(t);
    }
    scene.lights.insert(scene.lights.end(), model.point_lights.begin(), model.point_lights.end());
    scene.area_lights.insert(scene.area_lights.end(), model.triangle_lights.begin(), model.triangle_lights.end());
    scene.spot_lights.insert(scene.spot_lights.end(), model.spot_lights.begin(), model.spot_lights.end());
    scene.directional_lights.insert(scene.directional_lights.end(), model.directional_lights.begin(),
                                    model.directional_lights.end());
}

/// True for a path ending in ".gltf" or ".glb" (any case).
inline bool is_gltf_path(const std::string& path) {
    std::string ext;
    const std::size_t dot = path.find_last_of('.');
    if (dot != std::string::npos) ext = path.substr(dot);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".gltf" || ext == ".glb";
}

}  // namespace gpurt
