// Hostile input files, round 2 (issue 29): glTF memory bombs, URIs naming FIFOs, devices,
// directories and files outside the glTF's folder, EXR headers whose attributes claim
// gigabytes, LUT symlinks, text that would reach the terminal raw, and the small file
// items (duplicate keys, glTF 1.0, required extensions, camera fields). Each test makes its
// hostile file itself and asserts the exit code (or error kind), that the message names the
// file and the place, and that no raw control byte is in it.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/io/cube.h"
#include "engine/io/exr.h"
#include "engine/scene/camera_file.h"
#include "engine/scene/gltf.h"
#include "engine/scene/gltf_check.h"
#include "samples/viewer/print_line.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

using namespace ag;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// No byte a terminal would act on: C0 controls other than the line break, DEL, and C1
// controls in their one-byte form.
bool printable(const std::string& s) {
    for (unsigned char c : s)
        if ((c < 0x20 && c != '\n') || c == 0x7f) return false;
    return true;
}

#define EXPECT_HAS(text, part) EXPECT_TRUE(contains(text, part)) << (text)

class HostileFiles : public test::ScratchDir {
  protected:
    // The message of the InputData error `f` throws.
    std::string input_error(const std::function<void()>& f) {
        try {
            f();
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::InputData) << e.what();
            EXPECT_TRUE(printable(e.what())) << e.what();
            return e.what();
        }
        ADD_FAILURE() << "no error";
        return {};
    }
    std::string gltf_error(const json& j, const std::string& name = "scene.gltf") {
        const std::string path = write(name, j.dump());
        const std::string msg = input_error([&] { scene::load_gltf(path); });
        EXPECT_HAS(msg, path);
        return msg;
    }
    // A one-triangle scene with its positions in tri.bin.
    json triangle() {
        const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        std::ofstream(file("tri.bin"), std::ios::binary)
            .write(reinterpret_cast<const char*>(p), sizeof p);
        return json::parse(R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
            "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
            "buffers": [{"uri": "tri.bin", "byteLength": 36}],
            "bufferViews": [{"buffer": 0, "byteLength": 36}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                           "min": [0, 0, 0], "max": [1, 1, 0]}]})");
    }
    static std::string bytes_of(const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        return std::string((std::istreambuf_iterator<char>(in)), {});
    }
    // An EXR whose first header attribute is `name` of `type` claiming `claim` bytes, then
    // a real 1x1 file's header and pixels (332 bytes for a short name).
    std::string exr_claiming(const std::string& path, const std::string& name,
                             const std::string& type, uint32_t claim) {
        const std::string real = file("real-1x1.exr");
        write_exr(real, Image(1, 1, 3, 0.5f), true);
        const std::string bytes = bytes_of(real);
        std::string attr = name + '\0' + type + '\0';
        for (int i = 0; i < 4; ++i)
            attr += char((claim >> (8 * i)) & 0xff);
        return write(fs::path(path).filename().string(),
                     bytes.substr(0, 8) + attr + bytes.substr(8));
    }
};

// ---- glTF memory bombs ----------------------------------------------------------------------

// One accessor of 2^26 - 1 vertices and no buffer (took 58 s and 7.0 GB, then exit 4).
json zero_bomb(size_t nodes, uint64_t count) {
    json j = json::parse(R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"componentType": 5126, "type": "VEC3"}]})");
    j["accessors"][0]["count"] = count;
    for (size_t i = 0; i < nodes; ++i) {
        j["scenes"][0]["nodes"].push_back(i);
        j["nodes"].push_back({{"mesh", 0}});
    }
    return j;
}

TEST_F(HostileFiles, GltfAccessorWithoutBufferIsBounded) {
    for (size_t nodes : {1, 4}) {
        const std::string msg = gltf_error(zero_bomb(nodes, (1u << 26) - 1));
        EXPECT_HAS(msg, ": /accessors/0/count: 67108863 elements without a bufferView");
        EXPECT_HAS(msg, "beyond the limit of 1048576");
    }
}

TEST_F(HostileFiles, GltfCliRefusesTheBombAtOnce) {
    const std::string path = write("bomb.gltf", zero_bomb(4, (1u << 26) - 1).dump());
    EXPECT_LT(fs::file_size(path), 449u); // the issue's file was 449 bytes
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"plan", "--scene", path},
          {"run", "--scene", path, "--output", file("out.png")}}) {
        const test::CommandResult r = test::run_cli(args);
        const std::string& cmd = args[0];
        EXPECT_EQ(r.status, 3) << cmd << ": " << r.out;
        EXPECT_HAS(r.out, path + ": /accessors/0/count");
        EXPECT_TRUE(printable(r.out)) << r.out;
    }
    EXPECT_FALSE(fs::exists(file("out.png")));
}

// Instancing multiplies what the file holds: the scene total is bounded after instancing.
TEST_F(HostileFiles, GltfInstancingIsCountedAgainstTheSceneLimit) {
    // 2^20 - 1 zero vertices are allowed in one accessor, but not in a scene of a few
    // hundred bytes (12 nodes drawing them took 44 s and 1.4 GB in `plan`).
    json j = zero_bomb(12, (1u << 20) - 1);
    const std::string small = write("small.gltf", j.dump());
    std::string msg = input_error([&] { scene::load_gltf(small); });
    EXPECT_HAS(msg, small +
                        ": /nodes/0/mesh: drawing /meshes/0 here brings the scene to "
                        "1048575 vertices and 349525 triangles (1 mesh instances), beyond "
                        "the limit of " +
                        std::to_string(262144 + 32 * fs::file_size(small)) +
                        " vertices and 4194304 triangles for a scene of " +
                        std::to_string(fs::file_size(small)) + " bytes");

    // The issue's 1.2 MB mesh of 99,999 vertices drawn by 1000 nodes (69 s, 10.4 GB).
    const size_t n = 99999;
    std::vector<float> pos(n * 3);
    for (size_t i = 0; i < pos.size(); ++i)
        pos[i] = float(i % 97) * 0.01f;
    std::ofstream(file("mesh.bin"), std::ios::binary)
        .write(reinterpret_cast<const char*>(pos.data()), std::streamsize(pos.size() * 4));
    j = triangle();
    j["buffers"][0] = {{"uri", "mesh.bin"}, {"byteLength", n * 12}};
    j["bufferViews"][0]["byteLength"] = n * 12;
    j["accessors"][0]["count"] = n;
    j["accessors"][0].erase("min");
    j["accessors"][0].erase("max");
    j["scenes"][0]["nodes"] = json::array();
    j["nodes"] = json::array();
    for (int i = 0; i < 1000; ++i) {
        j["scenes"][0]["nodes"].push_back(i);
        j["nodes"].push_back({{"mesh", 0}, {"translation", {i, 0, 0}}});
    }
    msg = gltf_error(j);
    EXPECT_HAS(msg, ": /nodes/125/mesh: drawing /meshes/0 here brings the scene to 12599874 "
                    "vertices and 4199958 triangles");
    EXPECT_HAS(msg, "(126 mesh instances), beyond the limit of 12582912 vertices and 4194304 "
                    "triangles for a scene of ");
    // The same mesh drawn twice is a scene like any other.
    j["scenes"][0]["nodes"] = {0, 1};
    EXPECT_EQ(scene::load_gltf(write("two.gltf", j.dump())).meshes.size(), 2u);
}

TEST_F(HostileFiles, GltfCountsAreBoundedByTheBytesThatExist) {
    json j = triangle();
    j["accessors"][0]["count"] = 0x7fffffff;
    std::string msg = gltf_error(j);
    EXPECT_HAS(msg, ": /accessors/0/count: 2147483647 elements of 12 bytes (stride 12) from "
                    "byteOffset 0 need 25769803764 bytes, but /bufferViews/0 holds 36");
    j = triangle();
    j["bufferViews"][0]["byteLength"] = 1 << 30;
    msg = gltf_error(j);
    EXPECT_HAS(msg, ": /bufferViews/0: byteOffset 0 + byteLength 1073741824 runs past the end "
                    "of /buffers/0 (36 bytes)");
    j = triangle();
    j["buffers"][0]["byteLength"] = 0x7fffffff;
    j["bufferViews"][0]["byteLength"] = 0x7fffffff;
    msg = gltf_error(j);
    EXPECT_HAS(msg, ": /buffers/0/byteLength: 2147483647 bytes claimed, but its data holds 36");
    // The unchanged file loads: the checks take nothing that is there.
    EXPECT_EQ(scene::load_gltf(write("ok.gltf", triangle().dump())).meshes.size(), 1u);
}

// ---- glTF URIs: FIFOs, devices, directories, outside the folder --------------------------------

json with_image(json j, const std::string& uri) {
    j["images"] = {{{"uri", uri}}};
    j["textures"] = {{{"source", 0}}};
    j["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
    j["meshes"][0]["primitives"][0]["material"] = 0;
    return j;
}

TEST_F(HostileFiles, GltfUrisNamingFifosDevicesOrDirectoriesFailAtOnce) {
    ASSERT_EQ(::mkfifo(file("pipe.png").c_str(), 0600), 0);
    fs::create_directories(file("folder.png"));
    // Through the CLI under a time limit: the FIFO blocked tinygltf's read forever, and a
    // hang here should fail the test, not stall the suite.
    const std::string fifo_scene = write("fifo.gltf", with_image(triangle(), "pipe.png").dump());
    const test::CommandResult r =
        test::run_command("timeout 20 " + test::shell_quote(AG_CLI_PATH) + " plan --scene " +
                          test::shell_quote(fifo_scene));
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, fifo_scene + ": images[0] ('pipe.png'): not a regular file (a FIFO)");
    std::string msg = gltf_error(with_image(triangle(), "folder.png"));
    EXPECT_HAS(msg, ": images[0] ('folder.png'): not a regular file (a directory)");
    json j = triangle();
    j["buffers"][0]["uri"] = "pipe.png";
    msg = gltf_error(j);
    EXPECT_HAS(msg, ": buffers[0] ('pipe.png'): not a regular file (a FIFO)");
    // A device, where paths outside are allowed.
    ::setenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS", "1", 1);
    msg = gltf_error(with_image(triangle(), "/dev/zero"));
    ::unsetenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS");
    EXPECT_HAS(msg, ": images[0] ('/dev/zero'): not a regular file (a device or socket)");
}

TEST_F(HostileFiles, GltfUrisStayInsideTheFolder) {
    fs::create_directories(file("outside"));
    const json tri = triangle(); // writes tri.bin
    fs::create_directories(file("scene"));
    fs::copy_file(file("tri.bin"), file("scene/tri.bin")); // for the image cases
    fs::rename(file("tri.bin"), file("outside/tri.bin"));
    fs::create_symlink("/etc/passwd", file("scene/link.bin"));
    const auto buffer_at = [&](const std::string& uri) {
        json j = tri;
        j["buffers"][0]["uri"] = uri;
        return j;
    };
    const std::string policy =
        "; URIs in a glTF file are relative to it and stay inside its directory "
        "(AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 allows others)";
    const std::pair<const char*, const char*> cases[] = {
        {"../../../../etc/passwd", "climbs out of the glTF file's directory"},
        {"%2e%2e/%2e%2e/etc/passwd", "climbs out of the glTF file's directory"},
        {"/etc/passwd", "is an absolute path"},
        {"link.bin", "resolves through a symlink to a file outside the glTF file's directory"},
    };
    for (const auto& [uri, why] : cases) {
        const std::string msg = gltf_error(buffer_at(uri), "scene/s.gltf");
        EXPECT_HAS(msg, std::string(": buffers[0] ('") + uri + "'): the URI " + why + policy);
        EXPECT_FALSE(contains(msg, "root:")) << msg; // nothing of the file's content
        EXPECT_FALSE(contains(msg, "File not found"))
            << msg; // tinygltf's, for a file that is there
        const std::string img = gltf_error(with_image(tri, uri), "scene/i.gltf");
        EXPECT_HAS(img, std::string(": images[0] ('") + uri + "'): the URI " + why);
    }
    // Outside the folder loads where allowed; inside always does.
    const std::string out = write("scene/out.gltf", buffer_at("../outside/tri.bin").dump());
    EXPECT_THROW(scene::load_gltf(out), Error);
    ::setenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS", "1", 1);
    EXPECT_EQ(scene::load_gltf(out).meshes.size(), 1u);
    ::unsetenv("AFTERGLOW_ALLOW_OUTSIDE_PATHS");
    EXPECT_EQ(scene::load_gltf(write("scene/in.gltf", tri.dump())).meshes.size(), 1u);
}

// A lut symlink inside the config's folder pointing at /etc/passwd printed its first line.
TEST_F(HostileFiles, LutSymlinkOutsideIsRefusedWithoutItsContent) {
    fs::create_symlink("/etc/passwd", file("look.cube"));
    const std::string graph =
        write("g.json", R"({"version": "1.0", "passes": [{"id": "g", "type": "color_grade",
            "inputs": {"color": "scene.color"}, "params": {"lut": "look.cube"}}],
            "outputs": {"final": "g.color"}})");
    try {
        config::load_file(graph);
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_HAS(std::string(e.what()),
                   graph + ": /passes/0/params/lut: 'look.cube' resolves through a symlink to a "
                           "file outside the config's directory");
    }
    const test::CommandResult r = test::run_cli({"validate", graph});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "resolves through a symlink");
    EXPECT_FALSE(contains(r.out, "root:")) << r.out;
    // Where paths outside are allowed, the file is read; its words are still not shown.
    const test::CommandResult allowed =
        test::run_command("AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 " + test::shell_quote(AG_CLI_PATH) +
                          " plan --test-frame --graph " + test::shell_quote(graph));
    EXPECT_EQ(allowed.status, 3) << allowed.out;
    EXPECT_HAS(allowed.out, "look.cube:1: not a .cube keyword or table line");
    EXPECT_FALSE(contains(allowed.out, "root:")) << allowed.out;
    EXPECT_HAS(input_error([&] { parse_cube("SECRET=hunter2\n", "env.cube"); }),
               "env.cube:1: not a .cube keyword or table line");
}

// ---- EXR headers --------------------------------------------------------------------------------

TEST_F(HostileFiles, ExrAttributeClaimingGigabytesFailsFromTheFileSize) {
    for (const auto& [type, name] :
         {std::pair<std::string, std::string>{"string", "comments"}, {"floatvector", "weights"}}) {
        const std::string path = exr_claiming(file(name + ".exr"), name, type, 0x7fffffff);
        const std::string msg = input_error([&] { read_exr(path); });
        EXPECT_HAS(msg, path + ": header attribute '" + name + "' (" + type +
                            ") claims 2147483647 bytes, but the file has ");
    }
    // The same in plan, run and every frame of a --keep-going sequence.
    const std::string one = exr_claiming(file("f.0001.exr"), "comments", "string", 0x7fffffff);
    EXPECT_LT(fs::file_size(one), 400u); // the issue's was 332 bytes
    fs::copy_file(one, file("f.0002.exr"));
    fs::copy_file(one, file("f.0003.exr"));
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"plan", "--input", one},
          {"run", "--input", one, "--output", file("o.png")}}) {
        const test::CommandResult r = test::run_cli(args);
        EXPECT_EQ(r.status, 3) << args[0] << ": " << r.out;
        EXPECT_HAS(r.out, one + ": header attribute 'comments' (string) claims 2147483647");
    }
    const test::CommandResult r = test::run_cli(
        {"run", "--input", file("f.####.exr"), "--output", file("o.####.png"), "--keep-going"});
    EXPECT_EQ(r.status, 3) << r.out;
    for (int f = 1; f <= 3; ++f)
        EXPECT_HAS(r.out,
                   file("f.000" + std::to_string(f) + ".exr") + ": header attribute 'comments'");
    EXPECT_FALSE(fs::exists(file("o.png")));
    // OpenEXR reads a chlist up to its terminator and fixed-size types by their layout,
    // whatever the size field says: the scan follows it there (skipping the size field's
    // bytes instead, it missed a 1.6 GB attribute a fuzzed chlist led OpenEXR to).
    std::string chlist = std::string("xchannels\0chlist\0", 17) + std::string(4, '\0') +
                         std::string("R\0", 2) + std::string(16, '\0') + std::string(1, '\0');
    const std::string desync = exr_claiming(file("desync.exr"), "comments", "string", 0x7fffffff);
    std::string dbytes = bytes_of(desync);
    dbytes.insert(8, chlist);
    EXPECT_HAS(input_error([&] { read_exr(write("desync2.exr", dbytes)); }),
               "header attribute 'comments' (string) claims 2147483647 bytes");
    // A preview's width and height size its pixels.
    std::string preview = std::string("thumb\0preview\0", 14) + std::string("\x08\0\0\0", 4) +
                          std::string("\xff\xff\0\0\xff\xff\0\0", 8);
    dbytes = bytes_of(file("real-1x1.exr"));
    dbytes.insert(8, preview);
    EXPECT_HAS(input_error([&] { read_exr(write("preview.exr", dbytes)); }),
               "header attribute 'thumb' (preview) claims 65535x65535 preview pixels");
    // A negative size is refused the same way; a real file still reads.
    const std::string neg = exr_claiming(file("neg.exr"), "comments", "string", 0xffffff00u);
    EXPECT_HAS(input_error([&] { read_exr(neg); }), "claims -256 bytes");
    EXPECT_EQ(read_exr(file("real-1x1.exr")).width, 1u);
}

// ---- text that reaches the terminal -------------------------------------------------------------

TEST_F(HostileFiles, ExrLayerNamesAreEscapedWhenPrinted) {
    const std::string layer = "\x1b]0;owned\x07\x1b[2J";
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {".Combined.R", ".Combined.G", ".Combined.B"})
        ch[layer + c] = std::vector<float>(4, 0.25f);
    const std::string path = file("esc.exr");
    write_exr_channels(path, 2, 2, ch, false);
    const SceneFrame s = map_exr_channels(read_exr(path), path);
    EXPECT_TRUE(printable(s.mapping)) << s.mapping;
    EXPECT_HAS(s.mapping, "layer '\\x1b]0;owned\\x07\\x1b[2J'");
    const test::CommandResult r = test::run_cli({"plan", "--input", path});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(printable(r.out)) << r.out;
    EXPECT_HAS(r.out, "\\x1b]0;owned");
    // A channel name in an error message.
    ChannelOverrides ov;
    ov.color = {"\x1b[31mR", "G", "B"};
    EXPECT_HAS(input_error([&] { map_exr_channels(read_exr(path), path, ov); }),
               "channel '\\x1b[31mR'");
}

TEST_F(HostileFiles, GltfUrisAndNamesAreEscaped) {
    json j = triangle();
    j["buffers"][0]["uri"] = "\x1b[2Jgone.bin";
    EXPECT_HAS(gltf_error(j), "buffers[0] ('\\x1b[2Jgone.bin'): file not found");
    j = triangle();
    j["extensionsUsed"] = {"\x1b]0;x\x07"};
    const scene::Scene s = scene::load_gltf(write("warn.gltf", j.dump()));
    ASSERT_FALSE(s.warnings.empty());
    for (const std::string& w : s.warnings)
        EXPECT_TRUE(printable(w)) << w;
}

// The viewer prints every line through the CLI's escaping (samples/viewer/print_line.h).
TEST(HostileViewerText, LinesAreEscapedAndKeepTheirBreaks) {
    std::ostringstream out;
    print_line(out, "afterglow-view: error: f.gltf: buffers[0] ('\x1b]0;t\x07.bin')\n  next");
    EXPECT_EQ(out.str(),
              "afterglow-view: error: f.gltf: buffers[0] ('\\x1b]0;t\\x07.bin')\n  next\n");
}

// ---- the small file items -----------------------------------------------------------------------

TEST_F(HostileFiles, DuplicateKeysAreRefused) {
    std::string text = triangle().dump();
    text.replace(text.find("\"mesh\":0"), 8, "\"mesh\":0, \"mesh\":0");
    const std::string path = write("dup.gltf", text);
    std::string msg = input_error([&] { scene::load_gltf(path); });
    EXPECT_HAS(msg, path + ":1:");
    EXPECT_HAS(msg, ": duplicate key 'mesh' (first at 1:");
    msg = input_error([&] {
        scene::parse_camera_json(R"({"yfov": 1.0, "znear": 0.05,
            "yfov": 0.5})",
                                 "cam.json");
    });
    EXPECT_HAS(msg, "cam.json:2:13: duplicate key 'yfov' (first at 1:2)");
}

TEST_F(HostileFiles, GltfFieldsThatPassedSilently) {
    json j = triangle();
    j["cameras"] = {{{"type", "perspective"},
                     {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"aspectRatio", 0}}}}};
    j["nodes"].push_back({{"camera", 0}});
    j["scenes"][0]["nodes"].push_back(1);
    EXPECT_HAS(gltf_error(j), ": /cameras/0/perspective/aspectRatio: 0 must be > 0");
    j = triangle();
    j["nodes"][0]["name"] = 5;
    EXPECT_HAS(gltf_error(j), ": /nodes/0/name: expected a string, got an integer (5)");

    // glTF 1.0: by its version, or by its id-keyed objects when it has no asset.
    j = json::parse(R"({"asset": {"version": "1.0"}, "accessors": {"a": {}}, "meshes": {}})");
    EXPECT_HAS(gltf_error(j), ": /asset/version: glTF 1.0 is not supported (only glTF 2.0)");
    j.erase("asset");
    EXPECT_HAS(gltf_error(j), ": /asset: glTF 1.0 is not supported");

    // A required extension the loader lacks is said first, not the accessor it leaves empty.
    j = triangle();
    j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    j["accessors"][0].erase("bufferView");
    j["accessors"][0]["count"] = 0x7fffffff;
    const std::string msg = gltf_error(j);
    EXPECT_HAS(msg, ": /extensionsRequired: 'KHR_draco_mesh_compression' is not supported");
    EXPECT_FALSE(contains(msg, "accessors")) << msg;
}

} // namespace
