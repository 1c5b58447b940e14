// The input readers against hostile files (issue 10, items 6, 8, 9, 10, 14; issue 11 item 6;
// docs/robustness.md): OBJ face indices checked on their line, byte-order marks and UTF-16,
// NUL bytes, the one rule for OS failures, each file read once however it is named, the
// cancel hook, and "did you mean" for unknown tags and keys.
#include "gpurt/io/obj.hpp"
#include "gpurt/io/quick_look.hpp"
#include "gpurt/io/read_file.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_keys.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <dirent.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

namespace {

using gpurt::InputError;

struct TempDir {
    std::string path;
    TempDir() {
        char tmpl[] = "/tmp/gpurt_readers_XXXXXX";
        path = ::mkdtemp(tmpl);
    }
    ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
    std::string write(const std::string& name, const std::string& text) const {
        const std::string p = path + "/" + name;
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
};

const std::string k_tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

template <class E = InputError>
std::string error_of_obj(const std::string& path) {
    try {
        gpurt::load_obj(path);
    } catch (const E& e) { return e.what(); }
    return "";
}

/// A 1.1 scene with one light, one material, and `objects` objects given as `body` (line 28 on).
std::string scene_of(const std::string& body, int objects = 1) {
    return "scene file version 1.1\nNumber of lights: 1\nNumber of objects: " + std::to_string(objects) +
           "\nNumber of materials: 1\n"
           "<Camera>\nposition: 0, 0, 3\ndirection: 0, 0, -1\nup direction: 0, 1, 0\nright direction: 1, 0, 0\n"
           "zoom: 64\n<end>\n<Screen>\nwidth: 32\nheight: 24\ndepth: 2\n<end>\n"
           "<Light>\nposition: 0, 5, 5\ncolor: 1, 1, 1\n<end>\n"
           "<Material>\nshininess: 20\nspecular: 0.5\nreflection: 0\nrefraction: 1\ntransparency: 0\n<end>\n" +
           body;
}

template <class E = InputError>
std::string error_of_scene(const std::string& text, const std::string& name, const gpurt::SceneReadOptions& o = {}) {
    try {
        gpurt::parse_scene_text(text, name, nullptr, o);
    } catch (const E& e) { return e.what(); }
    return "";
}

/// Bytes this process has read through read(2) so far (Linux /proc/self/io "rchar").
unsigned long long bytes_read_so_far() {
    std::ifstream io("/proc/self/io");
    std::string key;
    unsigned long long value = 0;
    while (io >> key >> value)
        if (key == "rchar:") return value;
    return 0;
}

// ---- item 8: face indices, on their line ------------------------------------------------

TEST(ObjFaceIndices, BadIndicesAreErrorsNamingTheLine) {
    TempDir dir;
    struct Case {
        const char* face;
        const char* message;
    };
    // Before the fix tinyobjloader read each with atoi: 4294967299 wrapped to 3, the 20-digit
    // index became -1, 1e3 was 1, and a bad fourth corner dropped the quad without a word.
    const Case cases[] = {
        {"f 1 2 4294967299",
         "face corner '4294967299': vertex index 4294967299 is out of range: 3 vertices defined "
         "before this line"},
        {"f 1 2 18446744073709551615",
         "face corner '18446744073709551615': vertex index 18446744073709551615 is out of range: 3 vertices "
         "defined before this line"},
        {"f 1 2 1e3",
         "face corner '1e3': the vertex index '1e3' is not an integer (corners are v, v/vt, v//vn or "
         "v/vt/vn, each a non-zero integer)"},
        {"f 0 1 2",
         "face corner '0': vertex index 0: OBJ indices start at 1 (negative ones count back from the "
         "last)"},
        {"f 1 2 3 4", "face corner '4': vertex index 4 is out of range: 3 vertices defined before this line"},
        {"f -1 -2 -4",
         "face corner '-4': vertex index -4 is out of range: 3 vertices defined before this line (a "
         "negative index counts back from the last)"},
        {"f 1/1 2/1 3/1",
         "face corner '1/1': texture coordinate index 1 is out of range: 0 texture coordinates "
         "defined before this line"},
        {"f 1//2 2//2 3//2", "face corner '1//2': normal index 2 is out of range: 0 normals defined before this line"},
        {"f 1/ 2 3",
         "face corner '1/': the texture coordinate index is missing (corners are v, v/vt, v//vn or "
         "v/vt/vn)"},
        {"f 1/1/1/1 2 3", "face corner '1/1/1/1' has more than 3 indices (corners are v, v/vt, v//vn or v/vt/vn)"},
        {"f 1 2 +3",
         "face corner '+3': the vertex index '+3' is not an integer (corners are v, v/vt, v//vn or "
         "v/vt/vn, each a non-zero integer)"},
    };
    for (const Case& c : cases) {
        const std::string path = dir.write("bad.obj", "# a comment\n" + k_tri + c.face + "\n");
        EXPECT_EQ(error_of_obj(path), path + ":5: " + c.message) << c.face;
    }
}

TEST(ObjFaceIndices, AVertexDefinedAfterTheFaceIsOutOfRange) {
    // Indices count the vertices defined before the face (as negative ones do in tinyobjloader).
    TempDir dir;
    const std::string path = dir.write("late.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n");
    EXPECT_EQ(error_of_obj(path),
              path + ":3: face corner '3': vertex index 3 is out of range: 2 vertices defined before this line");
}

TEST(ObjFaceIndices, EveryValidFormReads) {
    TempDir dir;
    const std::string path =
        dir.write("ok.obj", k_tri +
                                "vt 0 0\nvn 0 0 1\nf 1 2 3\nf 1/1 2/1 3/1\nf 1//1 2//1 3//1\nf 1/1/1 2/1/1 3/1/1\n"
                                "f -3 -2 -1\nf -3/-1/-1 -2/-1/-1 -1/-1/-1\n");
    EXPECT_EQ(gpurt::load_obj(path).size(), 6u);
}

TEST(ObjLines, PointAndLineElementsAreIgnored) {
    // gpurt draws neither; tinyobjloader would keep them at ~25 bytes per byte of text.
    TempDir dir;
    const std::string path = dir.write("pl.obj", k_tri + "p 1 2 3\nl 1 2 3 1\nl 1 99\nf 1 2 3\n");
    EXPECT_EQ(gpurt::load_obj(path).size(), 1u);
}

TEST(ObjLines, AnOverlongLineIsRefusedOnItsLine) {
    TempDir dir;
    const std::string path = dir.write("long.obj", k_tri + "# " + std::string(gpurt::k_max_line_bytes, 'x') + "\n");
    EXPECT_EQ(error_of_obj(path), path + ":4: line is longer than the limit of 1048576 bytes");
}

TEST(ObjMaterials, ANonFiniteOrNegativeDiffuseColourIsAnError) {
    // Before the fix the triangle got a NaN (or infinite, or negative) colour without a word.
    // Since MTL values are checked on their line (docs/scene-format.md, "OBJ/MTL materials"),
    // the error names the MTL line, whether a face uses the material or not.
    TempDir dir;
    const std::pair<const char*, const char*> cases[] = {
        {"Kd 0 0 -0.001", "MTL Kd: must be >= 0, got -0.001"},
        {"Kd 1e999 0 0", "MTL Kd: '1e999' is out of the range of a float"},
        {"Kd 1 -1 0", "MTL Kd: must be >= 0, got -1"},
    };
    for (const auto& c : cases) {
        const std::string mtl = dir.write("c.mtl", std::string("newmtl ok\nKd 1 1 1\nnewmtl odd\n") + c.first + "\n");
        for (const char* name : {"odd", "ok"}) {
            const std::string path = dir.write("m.obj", "mtllib c.mtl\n" + k_tri + "usemtl " + name + "\nf 1 2 3\n");
            EXPECT_EQ(error_of_obj(path), mtl + ":4: " + c.second) << name;
        }
    }
    const std::string mtl = dir.write("c.mtl", "newmtl ok\nKd 1 1 1\n");
    const std::string ok = dir.write("ok.obj", "mtllib c.mtl\n" + k_tri + "usemtl ok\nf 1 2 3\n");
    EXPECT_EQ(gpurt::load_obj(ok).size(), 1u);
}

// ---- items 9 and 10: NUL bytes, byte-order marks, UTF-16 -------------------------------

TEST(ObjEncoding, Utf8ByteOrderMarkIsSkipped) {
    // Before the fix: "v" behind the mark was no vertex, so face 1 had no vertices.
    TempDir dir;
    dir.write("c.mtl", "\xEF\xBB\xBFnewmtl red\nKd 1 0 0\n");
    const std::string path = dir.write("bom.obj", "\xEF\xBB\xBFmtllib c.mtl\nusemtl red\n" + k_tri + "f 1 2 3\n");
    const std::vector<gpurt::Triangle> tris = gpurt::load_obj(path);
    ASSERT_EQ(tris.size(), 1u);
    EXPECT_EQ(tris[0].color, gpurt::Vec3(1.0f, 0.0f, 0.0f));
    const std::string first_vertex = dir.write("bom2.obj", "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    EXPECT_EQ(gpurt::load_obj(first_vertex).size(), 1u);
}

std::string utf16le(const std::string& ascii, bool bom) {
    std::string out = bom ? std::string("\xFF\xFE") : std::string();
    for (char c : ascii) {
        out += c;
        out += '\0';
    }
    return out;
}

TEST(ObjEncoding, Utf16IsNamed) {
    // Before the fix: "mesh has no triangles".
    TempDir dir;
    const std::string a = dir.write("le.obj", utf16le(k_tri + "f 1 2 3\n", true));
    EXPECT_EQ(error_of_obj(a), a + ": mesh is UTF-16 (little-endian byte-order mark FF FE): it must be UTF-8 or "
                                   "ASCII text (convert it, e.g. with iconv)");
    const std::string b = dir.write("nobom.obj", utf16le(k_tri + "f 1 2 3\n", false));
    EXPECT_EQ(error_of_obj(b), b + ": mesh is UTF-16 (little-endian: every other byte is NUL): it must be UTF-8 or "
                                   "ASCII text (convert it, e.g. with iconv)");
    std::string be = "\xFE\xFF";
    for (char c : k_tri) be += std::string(1, '\0') + c;
    const std::string c = dir.write("be.obj", be);
    EXPECT_NE(error_of_obj(c).find("mesh is UTF-16 (big-endian byte-order mark FE FF)"), std::string::npos);
    dir.write("w.mtl", utf16le("newmtl red\nKd 1 0 0\n", true));
    const std::string d = dir.write("m.obj", "mtllib w.mtl\n" + k_tri + "f 1 2 3\n");
    EXPECT_EQ(error_of_obj(d), dir.path +
                                   "/w.mtl: material library is UTF-16 (little-endian byte-order mark FF "
                                   "FE): it must be UTF-8 or ASCII text (convert it, e.g. with iconv)");
    EXPECT_EQ(error_of_scene(utf16le(scene_of(""), true), "s.txt"),
              "s.txt: scene file is UTF-16 (little-endian byte-order mark FF FE): it must be UTF-8 or ASCII text "
              "(convert it, e.g. with iconv)");
}

TEST(ObjEncoding, NulByteInAnMtllibNameIsAnErrorOnItsLine) {
    // tinyobjloader ends a line at NUL: "mtllib a.mtl\0x" would open a.mtl.
    TempDir dir;
    dir.write("a.mtl", "newmtl red\nKd 1 0 0\n");
    const std::string path = dir.write("n.obj", k_tri + std::string("mtllib a.mtl\0x.mtl\n", 19) + "f 1 2 3\n");
    EXPECT_EQ(error_of_obj(path),
              path + ":4: line holds a NUL byte: an OBJ file is text, and a NUL would cut it short");
}

TEST(SceneEncoding, NulByteInAMeshFileValueIsAnErrorOnItsLine) {
    // Before the fix "file: tri.obj\0junk" loaded tri.obj.
    TempDir dir;
    dir.write("tri.obj", k_tri + "f 1 2 3\n");
    const std::string text = scene_of(std::string("<Mesh>\nfile: tri.obj\0junk\nmaterial: 1\n<end>\n", 40));
    EXPECT_EQ(error_of_scene(text, dir.path + "/s.txt"),
              dir.path +
                  "/s.txt:29: line holds a NUL byte (\\x00): a scene file is text, and a NUL would cut a "
                  "value short: 'file: tri.obj\\x00junk'");
}

TEST(SceneEncoding, AnOverlongLineIsRefusedOnItsLine) {
    const std::string text = "scene file version 1.0" + std::string(gpurt::k_max_line_bytes, ' ') + "\n";
    EXPECT_EQ(error_of_scene(text, "s.txt"), "s.txt:1: line is longer than the limit of 1048576 bytes");
}

// ---- item 14: the OS refuses (IoError) or gpurt refuses (InputError) -------------------

TEST(ReadFile, OsFailuresAreIoErrorsAndKindsAreInputErrors) {
    TempDir dir;
    const gpurt::InputSpec spec{"scene file", 1024, "file"};
    try {
        gpurt::read_input_file(dir.path + "/none.txt", spec);
        ADD_FAILURE() << "no error";
    } catch (const gpurt::IoError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cannot open scene file '" + dir.path + "/none.txt': No such file or directory");
    }
    const std::string loop = dir.path + "/loop";
    ASSERT_EQ(::symlink("loop", loop.c_str()), 0);
    try {
        gpurt::read_input_file(loop, spec);
        ADD_FAILURE() << "no error";
    } catch (const gpurt::IoError& e) {
        EXPECT_EQ(std::string(e.what()), "cannot open scene file '" + loop + "': Too many levels of symbolic links");
    }
    try {
        gpurt::read_input_file(dir.path, spec);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), dir.path + ": cannot open scene file: is a directory");
    }
    const std::string big = dir.write("big.txt", std::string(1025, 'x'));
    try {
        gpurt::read_input_file(big, spec);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), big + ": file is larger than the limit of 1024 bytes (1025 bytes)");
    }
}

/// Open file descriptors of this process.
int open_fds() {
    int n = 0;
    if (DIR* d = ::opendir("/proc/self/fd")) {
        while (::readdir(d)) ++n;
        ::closedir(d);
    }
    return n;
}

TEST(ReadFile, ARefusedFileLeavesNoDescriptorOpen) {
    // Before the fix the descriptor of a refused file (a folder, a FIFO, too large) stayed
    // open: InputFile's constructor threw before a destructor could close it.
    TempDir dir;
    const std::string big = dir.write("big.txt", std::string(100, 'x'));
    const int before = open_fds();
    for (int i = 0; i < 50; ++i) {
        EXPECT_THROW(gpurt::read_input_file(dir.path, gpurt::InputSpec{"scene file", 10, "file"}), InputError);
        EXPECT_THROW(gpurt::read_input_file(big, gpurt::InputSpec{"scene file", 10, "file"}), InputError);
    }
    EXPECT_EQ(open_fds(), before);
}

TEST(ReadFile, AFileWithoutASizeFailsFast) {
    // /proc/self/pagemap says 0 bytes and reads for ever (8 bytes per page of the address
    // space): before the fix a scene read took 24 s and 2 GB before failing. Now a file
    // without a size is read to at most 16 MiB, and any line ends at 1 MiB: pagemap, binary,
    // has no line end and fails after 1 MiB (or the kernel refuses a read: an IoError).
    if (::access("/proc/self/pagemap", R_OK) != 0) GTEST_SKIP() << "no readable /proc/self/pagemap";
    const gpurt::InputSpec spec{"scene file", std::size_t(1) << 30, "file"};
    std::string what;
    try {
        gpurt::read_input_file("/proc/self/pagemap", spec);
    } catch (const InputError& e) { what = e.what(); } catch (const gpurt::IoError& e) {
        what = e.what();
    }
    EXPECT_TRUE(what == "/proc/self/pagemap:1: line is longer than the limit of 1048576 bytes" ||
                what.rfind("cannot read scene file '/proc/self/pagemap': ", 0) == 0)
        << what;
}

TEST(ReadFile, AOneLineFileFailsAfterTheLineLimitWithoutReadingTheRest) {
    // Before the fix a 1 GiB one-line scene took 3 GB and 29 s; the read now stops at the
    // first line over k_max_line_bytes, its pages of the rest never touched.
    TempDir dir;
    const std::string p = dir.write("one.txt", "");
    ASSERT_EQ(::truncate(p.c_str(), off_t(256) << 20), 0);  // sparse: 256 MiB of NUL bytes, no line end
    int chunks = 0;
    gpurt::ReadControl control;
    control.cancel = [&chunks] { return ++chunks > 1000; };
    try {
        gpurt::read_input_file(p, gpurt::InputSpec{"scene file", std::size_t(1) << 30, "file"}, control);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), p + ":1: line is longer than the limit of 1048576 bytes");
    }
    EXPECT_LE(chunks, 3) << "read " << chunks << " chunks of 1 MiB";
}

// ---- item 6: each file read once; the cancel hook --------------------------------------

TEST(ReadOnce, ManyMeshesNamingOneObjReadItOnce) {
    TempDir dir;
    ::mkdir((dir.path + "/sub").c_str(), 0700);
    // About 1 MB: a comment line pads it out.
    dir.write("big.obj", k_tri + "f 1 2 3\n# " + std::string(1000000, 'x') + "\n");
    const char* names[] = {"big.obj", "./big.obj", "sub/../big.obj"};
    std::string body;
    const int meshes = 30;
    for (int i = 0; i < meshes; ++i)
        body += std::string("<Mesh>\nfile: ") + names[i % 3] + "\nmaterial: 1\nposition: " + std::to_string(i) +
                ", 0, 0\n<end>\n";
    const unsigned long long before = bytes_read_so_far();
    const gpurt::Scene s = gpurt::parse_scene_text(scene_of(body, meshes), dir.path + "/s.txt");
    const unsigned long long read = bytes_read_so_far() - before;
    ASSERT_EQ(s.triangles.size(), static_cast<std::size_t>(meshes));
    for (int i = 0; i < meshes; ++i) EXPECT_EQ(s.triangles[i].a.x, static_cast<float>(i));  // each placed apart
    if (before == 0) GTEST_SKIP() << "no /proc/self/io to count the bytes read";
    EXPECT_LT(read, 2000000u) << "30 meshes of one 1 MB file read " << read << " bytes";
}

TEST(ReadOnce, AnMtlNamedThroughManySpellingsIsReadOnce) {
    TempDir dir;
    ::mkdir((dir.path + "/x").c_str(), 0700);
    dir.write("a.mtl", "newmtl red\nKd 1 0 0\n# " + std::string(1000000, 'x') + "\n");
    std::string obj;
    for (int i = 0; i < 10; ++i) obj += "mtllib a.mtl ./a.mtl x/../a.mtl\n";
    const std::string path = dir.write("m.obj", obj + "usemtl red\n" + k_tri + "f 1 2 3\n");
    const unsigned long long before = bytes_read_so_far();
    const std::vector<gpurt::Triangle> tris = gpurt::load_obj(path);
    const unsigned long long read = bytes_read_so_far() - before;
    ASSERT_EQ(tris.size(), 1u);
    EXPECT_EQ(tris[0].color, gpurt::Vec3(1.0f, 0.0f, 0.0f));
    if (before == 0) GTEST_SKIP() << "no /proc/self/io to count the bytes read";
    EXPECT_LT(read, 2000000u) << "30 spellings of one 1 MB MTL read " << read << " bytes";
}

TEST(Cancel, EveryReaderStopsWithCancelled) {
    TempDir dir;
    const std::string obj = dir.write("t.obj", k_tri + "f 1 2 3\n");
    gpurt::ObjLoadOptions opt;
    opt.control.cancel = [] { return true; };
    EXPECT_THROW(gpurt::load_obj(obj, opt), gpurt::Cancelled);
    EXPECT_THROW(gpurt::quick_look_scene(obj, 64, 48, opt.control), gpurt::Cancelled);
    gpurt::SceneReadOptions so;
    so.control = opt.control;
    const std::string scene = dir.write("s.txt", scene_of("<Mesh>\nfile: t.obj\nmaterial: 1\n<end>\n"));
    EXPECT_THROW(gpurt::read_scene_file(scene, nullptr, so), gpurt::Cancelled);
    EXPECT_THROW(gpurt::parse_scene_text(scene_of("<Mesh>\nfile: t.obj\nmaterial: 1\n<end>\n"), scene, nullptr, so),
                 gpurt::Cancelled);
}

TEST(Cancel, TheHookIsAskedWhileALargeFileIsRead) {
    // A hook that says stop at its 4th question: an 8 MB OBJ must stop part-way, so the hook
    // is asked per chunk, not once per file.
    TempDir dir;
    std::string text = k_tri;
    while (text.size() < (std::size_t(8) << 20)) text += "f 1 2 3\n";
    const std::string obj = dir.write("big.obj", text);
    int asked = 0;
    gpurt::ObjLoadOptions opt;
    opt.control.cancel = [&asked] { return ++asked >= 4; };
    EXPECT_THROW(gpurt::load_obj(obj, opt), gpurt::Cancelled);
    EXPECT_EQ(asked, 4);
    // Stop at the 20th question, after the read (8 per MiB), while the lines are parsed on
    // every core: still exactly 20 questions, and Cancelled.
    asked = 0;
    opt.control.cancel = [&asked] { return ++asked >= 20; };
    EXPECT_THROW(gpurt::load_obj(obj, opt), gpurt::Cancelled);
    EXPECT_EQ(asked, 20);
    asked = 0;
    opt.control.cancel = [&asked] { return ++asked >= 1000000; };  // never, in practice
    EXPECT_EQ(gpurt::load_obj(obj, opt).size(), (text.size() - k_tri.size()) / 8);
    // Per MiB read (8), then per 256 KiB of each of the parallel reader's three passes
    // (at least 3 x 32), on any number of cores: the count does not depend on timing. Under
    // an address-space limit the serial reader parses, asking per MiB scanned and parsed.
    struct rlimit as {};
    const bool limited = ::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY;
    EXPECT_GE(asked, limited ? 8 + 2 * 8 : 8 + 3 * 32) << "the hook was asked only " << asked << " times over 8 MB";
}

// ---- issue 11 item 6: keys by name; "did you mean" --------------------------------------

TEST(SceneKeys, FieldsAreLookedUpByName) {
    using namespace gpurt::detail;
    SceneFields f(tag_camera);
    f.at(scene_key_index(scene_tag_spec(tag_camera), "zoom")).number = 7.0f;
    EXPECT_EQ(f["zoom"].number, 7.0f);
    EXPECT_EQ(scene_key_index(scene_tag_spec(tag_camera), "up direction"), 2);
    EXPECT_EQ(scene_key_index(scene_tag_spec(tag_camera), "Zoom"), -1);
    EXPECT_THROW(f["radius"], std::logic_error);  // a key the block does not have is gpurt's bug
}

TEST(SceneKeys, UnknownTagsAndKeysGetTheClosestName) {
    const std::string sphere = "<Sphere>\nposition: 0, 0, 0\nradius: 1\ncolor: 1, 1, 1\nmaterial: 1\n<end>\n";
    auto err = [&](const std::string& from, const std::string& to) {
        std::string body = sphere;
        body.replace(body.find(from), from.size(), to);
        return error_of_scene(scene_of(body), "s.txt");
    };
    const std::string tags =
        " (expected one of: <Camera>, <Screen>, <Light>, <Material>, <Sphere>, <Triangle>, <Mesh>)";
    EXPECT_EQ(err("<Sphere>", "<sphere>"), "s.txt:28: unknown tag '<sphere>'" + tags + "; did you mean '<Sphere>'?");
    EXPECT_EQ(err("<end>", "<End>"), "s.txt:33: unknown tag '<End>'" + tags + "; did you mean '<end>'?");
    EXPECT_EQ(err("<Sphere>", "<Sphree>"), "s.txt:28: unknown tag '<Sphree>'" + tags + "; did you mean '<Sphere>'?");
    EXPECT_EQ(err("<Sphere>", "<Cube>"), "s.txt:28: unknown tag '<Cube>'" + tags);  // nothing close
    const std::string keys = " in <Sphere> (expected one of: position, radius, color, material)";
    EXPECT_EQ(err("radius", "Radius"), "s.txt:30: unknown key 'Radius'" + keys + "; did you mean 'radius'?");
    EXPECT_EQ(err("color", "colour"), "s.txt:31: unknown key 'colour'" + keys + "; did you mean 'color'?");
    EXPECT_EQ(err("material", "materail"), "s.txt:32: unknown key 'materail'" + keys + "; did you mean 'material'?");
    EXPECT_EQ(err("radius", "zoom"), "s.txt:30: unknown key 'zoom'" + keys);
}

TEST(SceneKeys, EditDistanceIgnoresCase) {
    using gpurt::detail::scene_edit_distance;
    EXPECT_EQ(scene_edit_distance("<sphere>", "<Sphere>"), 0u);
    EXPECT_EQ(scene_edit_distance("colour", "color"), 1u);
    EXPECT_EQ(scene_edit_distance("", "abc"), 3u);
    EXPECT_EQ(scene_edit_distance("kitten", "sitting"), 3u);
}

}  // namespace
