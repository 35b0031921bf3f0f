#include "engine/scene/gltf.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/io/image_limits.h"
#include "engine/io/path_policy.h"
#include "engine/io/read_capped.h"
#include "engine/scene/animation.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/gltf_check.h"
#include "engine/scene/objects.h"
#include "engine/scene/tangents.h"

#include <nlohmann/json.hpp>

// Debian's libtinygltf is a shared library built with its stb_image and nlohmann-json
// defaults: include the declarations only (no TINYGLTF_IMPLEMENTATION, no TINYGLTF_NO_*
// macros, which would change the TinyGLTF class against the library's build).
#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <new>
#include <numbers>
#include <sstream>

#include <sys/stat.h>

namespace ag::scene {

namespace {

namespace tg = tinygltf;

// What extensionsRequired may name. KHR_mesh_quantization only widens the accessor types
// the attribute reader takes, which it takes anyway.
const char* const kSupportedExtensions[] = {"KHR_lights_punctual",
                                            "KHR_materials_emissive_strength",
                                            "KHR_mesh_quantization", "KHR_texture_transform"};

// Textures a scene may use, and their texels together (mip 0): the G-buffer holds them as
// RGBA fp16 with their mips (8 bytes x 4/3 a texel, 171 MiB at the limit) and the loader as
// RGBA fp32 (256 MiB).
constexpr size_t kMaxTextures = 256;
constexpr uint64_t kMaxTextureTexels = uint64_t(1) << 24;

// The default light (no KHR_lights_punctual in the file): a key light from above, left and
// behind the camera, in the camera's frame, at the illuminance the demo scene's sun has.
constexpr Vec3 kDefaultLightDirectionCamera = {0.35f, -0.75f, -0.56f};
constexpr float kDefaultLightLux = 3.0f;

std::string str(size_t i) {
    return std::to_string(i);
}
std::string item(const char* array, size_t i) {
    return std::string(array) + "[" + str(i) + "]";
}

// tinygltf's multi-line messages on one line, each overlong word (tinygltf quotes whole
// data URIs) shortened.
std::string one_line(const std::string& s) {
    std::string out, word;
    auto flush = [&] {
        out += word.size() > 80 ? word.substr(0, 60) + "..." : word;
        word.clear();
    };
    bool line_start = true;
    for (char c : s) {
        if (c == '\n' || c == '\r') {
            flush();
            while (!out.empty() && out.back() == ' ')
                out.pop_back();
            line_start = true;
            continue;
        }
        if (line_start && !out.empty()) out += "; ";
        line_start = false;
        if (c == ' ') {
            flush();
            out += c;
        } else {
            word += c;
        }
    }
    flush();
    while (!out.empty() && (out.back() == ' ' || out.back() == ';'))
        out.pop_back();
    return out;
}

// "%20" and friends in a URI, as tinygltf decodes them before opening the file.
std::string uri_decode(const std::string& uri) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(uint8_t(uri[i + 1])) &&
            std::isxdigit(uint8_t(uri[i + 2]))) {
            out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

std::string num(double v) {
    std::ostringstream o;
    o.precision(6);
    o << v;
    return o.str();
}

std::string vec_text(const double* v, int n) {
    std::string s = "(";
    for (int i = 0; i < n; ++i)
        s += (i ? ", " : "") + num(v[i]);
    return s + ")";
}

const char* component_name(int ct) {
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
        return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
        return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT:
        return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return "FLOAT";
    default:
        return "unknown";
    }
}

size_t component_size(int ct) {
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return 4;
    default:
        return 0;
    }
}

const char* type_name(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR:
        return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
        return "VEC2";
    case TINYGLTF_TYPE_VEC3:
        return "VEC3";
    case TINYGLTF_TYPE_VEC4:
        return "VEC4";
    case TINYGLTF_TYPE_MAT2:
        return "MAT2";
    case TINYGLTF_TYPE_MAT3:
        return "MAT3";
    case TINYGLTF_TYPE_MAT4:
        return "MAT4";
    default:
        return "unknown";
    }
}

int type_components(int type) {
    switch (type) {
    case TINYGLTF_TYPE_SCALAR:
        return 1;
    case TINYGLTF_TYPE_VEC2:
        return 2;
    case TINYGLTF_TYPE_VEC3:
        return 3;
    case TINYGLTF_TYPE_VEC4:
        return 4;
    default:
        return 0;
    }
}

const char* mode_name(int mode) {
    switch (mode) {
    case TINYGLTF_MODE_POINTS:
        return "POINTS";
    case TINYGLTF_MODE_LINE:
        return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
        return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
        return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES:
        return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP:
        return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN:
        return "TRIANGLE_FAN";
    default:
        return "unknown";
    }
}

// One component, normalised integers mapped as the glTF spec's "3.11 Animations" table
// (and KHR_mesh_quantization) define: signed ones by max(c / MAX, -1).
double decode(const unsigned char* p, int ct, bool normalized) {
    switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        int8_t v;
        std::memcpy(&v, p, 1);
        return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return normalized ? v / 4294967295.0 : v;
    }
    default: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    }
}

// IEC 61966-2-1 decode, for colour textures (glTF stores them sRGB-encoded).
float srgb_to_linear(double c) {
    return float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

// Keeps the raw bytes of every image: tinygltf would decode all of them (unused ones too)
// and, for images in a bufferView, hands stb a pointer it never checked against the
// buffer's size. Decoding happens later, for the images a material uses.
bool keep_image_bytes(tg::Image* image, const int image_idx, std::string* err, std::string*, int,
                      int, const unsigned char* bytes, int size, void* user) {
    const auto* model = static_cast<const tg::Model*>(user);
    if (image->bufferView >= 0) {
        const tg::BufferView& bv = model->bufferViews[size_t(image->bufferView)];
        const tg::Buffer& buf = model->buffers[size_t(bv.buffer)];
        if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset) {
            if (err)
                *err += "images[" + str(size_t(image_idx)) + "]: bufferViews[" +
                        str(size_t(image->bufferView)) + "] (byteOffset " + str(bv.byteOffset) +
                        ", byteLength " + str(bv.byteLength) + ") runs past the end of buffers[" +
                        str(size_t(bv.buffer)) + "] (" + str(buf.data.size()) + " bytes)\n";
            return false;
        }
    }
    if (size <= 0) {
        if (err) *err += "images[" + str(size_t(image_idx)) + "]: no image data\n";
        return false;
    }
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
    return true;
}

struct Loader {
    std::string path;
    tg::Model model;
    std::string tinygltf_warnings;
    Scene scene;
    std::map<std::pair<int, bool>, int> textures; // (glTF texture, sRGB) -> Scene texture
    std::map<int, int> materials;                 // glTF material (-1: default) -> Scene
    uint64_t texels = 0;                          // in scene.textures, mip 0
    std::vector<char> visited;
    bool have_camera = false;
    // Animation (read only when the caller asks for it): per glTF node, its index in
    // Animation::nodes (-1: not in the scene), its parent, and whether a channel moves it
    // or an ancestor.
    Animation* animation = nullptr;
    std::vector<int> anim_index, parent_of;
    std::vector<char> targeted, moves;

    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        fail_input(config::echo(path) + ": " + where + ": " + what);
    }
    void warn(const std::string& text) {
        const std::string w = config::echo(text, 1000); // names and URIs come from the file
        if (std::find(scene.warnings.begin(), scene.warnings.end(), w) == scene.warnings.end())
            scene.warnings.push_back(w);
    }

    // ---- reading --------------------------------------------------------------------------

    void load_file() {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (!fs::exists(path, ec)) fail_input(config::echo(path) + ": file not found");
        // Capped (read_capped.h), so /dev/zero or a FIFO ends with a message.
        const std::string text =
            read_file_capped(path, kMaxSceneBytes, "glTF scene", ErrorKind::InputData);
        const std::vector<unsigned char> bytes(text.begin(), text.end());

        std::string ext = fs::path(path).extension().string();
        for (char& c : ext)
            c = char(std::tolower(static_cast<unsigned char>(c)));
        const bool magic = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
        const bool binary = magic || ext == ".glb";
        if (binary) check_glb_header(bytes);
        check_before_tinygltf(bytes, binary);

        tg::TinyGLTF loader;
        loader.SetImageLoader(&keep_image_bytes, &model);
        std::string err;
        const std::string base_dir = fs::path(path).parent_path().string();
        bool ok = false;
        try {
            ok = binary
                     ? loader.LoadBinaryFromMemory(&model, &err, &tinygltf_warnings, bytes.data(),
                                                   unsigned(bytes.size()), base_dir)
                     : loader.LoadASCIIFromString(&model, &err, &tinygltf_warnings,
                                                  reinterpret_cast<const char*>(bytes.data()),
                                                  unsigned(bytes.size()), base_dir);
        } catch (const std::exception& e) {
            // tinygltf 2.7 throws from std::vector::at on, e.g., a GLB buffer of byteLength 0.
            err += std::string("tinygltf failed: ") + e.what();
            ok = false;
        }
        if (!ok) {
            std::string msg = one_line(err);
            const std::string w = one_line(tinygltf_warnings);
            if (msg.empty())
                msg = w.empty() ? "tinygltf could not load the file" : w;
            else if (!w.empty())
                msg += " (warnings: " + w + ")";
            fail_input(config::echo(path) + ": " + config::echo(msg, 1000));
        }
    }

    // Everything tinygltf would act on unchecked, before it runs (the JSON is parsed once
    // more for this, which costs little beside loading): the text's depth and keys, the
    // version and required extensions, the fields' types, the files the URIs name (tinygltf
    // says "File not found" without the element, blocks forever on a FIFO and reads outside
    // the folder), and every size the loader would allocate from (gltf_check.h).
    void check_before_tinygltf(const std::vector<unsigned char>& bytes, bool binary) {
        const char* begin = reinterpret_cast<const char*>(bytes.data());
        size_t size = bytes.size();
        if (binary) {
            uint32_t len;
            std::memcpy(&len, bytes.data() + 12, 4); // checked by check_glb_header
            begin += 20;
            size = len;
        }
        // tinygltf recurses into nested values (extras): 20,000 nested arrays overflowed the
        // stack. Checked before anything parses the JSON.
        check_gltf_text(std::string_view(begin, size), path);
        const nlohmann::json j = nlohmann::json::parse(begin, begin + size, nullptr, false);
        if (j.is_discarded()) return; // a syntax error: tinygltf's message says where
        check_gltf_version_and_extensions(
            j, path, {std::begin(kSupportedExtensions), std::end(kSupportedExtensions)});
        std::vector<std::string> field_warnings;
        check_gltf_fields(j, path, field_warnings);
        for (const std::string& w : field_warnings)
            scene.warnings.push_back(config::echo(w, 1000));
        if (!j.is_object()) return;
        std::vector<uint64_t> buffer_bytes;
        uint64_t external_bytes = 0;
        if (j.contains("buffers"))
            for (size_t i = 0; i < j["buffers"].size(); ++i) {
                const auto& b = j["buffers"][i];
                uint64_t n = 0;
                if (b.contains("uri")) {
                    const std::string uri = b["uri"].get<std::string>();
                    if (uri.rfind("data:", 0) == 0)
                        n = uri.size(); // base64 decodes to fewer bytes than it has
                    else
                        n = external_file(item("buffers", i), uri, true);
                } else if (binary && i == 0) {
                    n = glb_bin_chunk_bytes(bytes);
                }
                external_bytes += b.contains("uri") ? n : 0;
                buffer_bytes.push_back(n);
            }
        if (j.contains("images"))
            for (size_t i = 0; i < j["images"].size(); ++i)
                if (const auto& im = j["images"][i]; im.contains("uri")) {
                    const std::string uri = im["uri"].get<std::string>();
                    if (uri.rfind("data:", 0) != 0)
                        external_bytes += external_file(item("images", i), uri, false);
                }
        if (external_bytes > kMaxSceneBytes)
            fail_input(config::echo(path) + ": the files its buffers and images name hold " +
                       str(external_bytes) + " bytes, more than the " + str(kMaxSceneBytes) +
                       " a scene may have");
        check_gltf_sizes(j, path, buffer_bytes, bytes.size() + external_bytes);
    }

    // The size of the file a buffer or image URI names, after the path policy
    // (path_policy.h) and the checks that keep tinygltf from blocking or failing with a
    // misleading message: a regular file (not a FIFO, device or directory) that exists. A
    // missing image is 0 bytes (tinygltf warns; an unused one is no error).
    uint64_t external_file(const std::string& element, const std::string& uri, bool needed) {
        namespace fs = std::filesystem;
        const std::string where = element + " ('" + config::echo(uri) + "')";
        const std::string decoded = uri_decode(uri);
        const fs::path dir = fs::path(path).parent_path();
        if (const std::string why = path_policy_violation(dir, decoded, "glTF file"); !why.empty())
            fail(where, "the URI" + why +
                            "; URIs in a glTF file are relative to it and stay inside its "
                            "directory (AFTERGLOW_ALLOW_OUTSIDE_PATHS=1 allows others)");
        const fs::path file = dir / decoded;
        struct stat st {};
        if (::stat(file.c_str(), &st) != 0) {
            if (!needed) return 0;
            fail(where, "file not found (looked for " + config::echo(file.string()) + ")");
        }
        if (!S_ISREG(st.st_mode))
            fail(where, std::string("not a regular file (") +
                            (S_ISDIR(st.st_mode)    ? "a directory"
                             : S_ISFIFO(st.st_mode) ? "a FIFO"
                                                    : "a device or socket") +
                            "): " + config::echo(file.string()));
        return uint64_t(st.st_size);
    }

    // The bytes of a GLB's BIN chunk, the data of its first buffer when that has no URI.
    static uint64_t glb_bin_chunk_bytes(const std::vector<unsigned char>& b) {
        uint32_t json_len, bin_len, type;
        std::memcpy(&json_len, b.data() + 12, 4); // checked by check_glb_header
        const size_t at = 20 + size_t(json_len);
        if (b.size() < at + 8) return 0;
        std::memcpy(&bin_len, b.data() + at, 4);
        std::memcpy(&type, b.data() + at + 4, 4);
        if (type != 0x004E4942u) return 0; // "BIN\0"
        return std::min<uint64_t>(bin_len, b.size() - at - 8);
    }

    // The 12-byte GLB header and the first chunk's header, with messages that say what is
    // wrong (tinygltf's are "Invalid magic." and "Invalid glTF binary.").
    void check_glb_header(const std::vector<unsigned char>& b) const {
        auto u32 = [&](size_t at) {
            uint32_t v;
            std::memcpy(&v, b.data() + at, 4);
            return v; // GLB is little-endian, as is every machine this builds for
        };
        if (b.size() < 12)
            fail_input(path + ": GLB header: the file is " + str(b.size()) +
                       " bytes, shorter than the 12-byte header");
        if (std::memcmp(b.data(), "glTF", 4) != 0) {
            std::string m;
            for (int i = 0; i < 4; ++i) {
                const unsigned char c = b[size_t(i)];
                m += c >= 32 && c < 127 ? std::string(1, char(c)) : "?";
            }
            fail_input(path + ": GLB header: magic is '" + m +
                       "', expected 'glTF' (is this a binary glTF file?)");
        }
        if (u32(4) != 2) fail_input(path + ": GLB header: version " + str(u32(4)) + ", expected 2");
        if (u32(8) != b.size())
            fail_input(path + ": GLB header: length " + str(u32(8)) +
                       " does not match the file size " + str(b.size()));
        if (b.size() < 20) fail_input(path + ": GLB: no JSON chunk after the header");
        if (u32(16) != 0x4E4F534Au)
            fail_input(path + ": GLB: the first chunk is not JSON (chunk type 0x" + [&] {
                std::ostringstream o;
                o << std::hex << u32(16);
                return o.str();
            }() + ")");
        if (u32(12) > b.size() - 20)
            fail_input(path + ": GLB: the JSON chunk's length " + str(u32(12)) +
                       " runs past the end of the file");
    }

    // ---- accessors ------------------------------------------------------------------------

    // Accessor `index` as count x (components of want_type) values of T, every byte it reads
    // checked against its bufferView and buffer first.
    template <class T>
    std::vector<T> read_accessor(const std::string& where, int index, int want_type,
                                 std::initializer_list<int> component_types) {
        if (index < 0 || size_t(index) >= model.accessors.size())
            fail(where, "accessor " + std::to_string(index) + " out of range (" +
                            str(model.accessors.size()) + " accessors)");
        const tg::Accessor& a = model.accessors[size_t(index)];
        const std::string aw = where + " (" + item("accessors", size_t(index)) + ")";
        if (a.type != want_type)
            fail(aw, std::string("must be ") + type_name(want_type) + ", is " + type_name(a.type));
        if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
            component_types.end()) {
            std::string allowed;
            for (int ct : component_types)
                allowed += (allowed.empty() ? "" : ", ") + std::string(component_name(ct));
            fail(aw, std::string("componentType ") + component_name(a.componentType) +
                         " is not allowed here (allowed: " + allowed + ")");
        }
        const size_t comps = size_t(type_components(want_type));
        const size_t csize = component_size(a.componentType);
        const size_t elem = comps * csize;
        const size_t count = a.count;

        const unsigned char* base = nullptr;
        size_t stride = elem;
        if (a.bufferView >= 0) {
            base = view_bytes(aw, a.bufferView, a.byteOffset, count, elem, &stride);
        } else if (count > kMaxZeroAccessorCount) {
            fail(aw, "count " + str(count) + " without a bufferView is too large");
        }
        std::vector<T> out(count * comps, T(0));
        if (base)
            for (size_t i = 0; i < count; ++i)
                for (size_t c = 0; c < comps; ++c)
                    out[i * comps + c] =
                        T(decode(base + i * stride + c * csize, a.componentType, a.normalized));

        if (a.sparse.isSparse) {
            const std::string sw = aw + ".sparse";
            const auto& sp = a.sparse;
            if (sp.count < 1 || size_t(sp.count) > count)
                fail(sw,
                     "count " + std::to_string(sp.count) + " must be in [1, " + str(count) + "]");
            const size_t n = size_t(sp.count);
            const int ict = sp.indices.componentType;
            if (ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
                ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
                ict != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                fail(sw + ".indices", std::string("componentType ") + component_name(ict) +
                                          " is not an unsigned integer type");
            if (sp.indices.byteOffset < 0 || sp.values.byteOffset < 0)
                fail(sw, "negative byteOffset");
            size_t istride = 0, vstride = 0;
            const unsigned char* ib =
                view_bytes(sw + ".indices", sp.indices.bufferView, size_t(sp.indices.byteOffset), n,
                           component_size(ict), &istride);
            const unsigned char* vb = view_bytes(sw + ".values", sp.values.bufferView,
                                                 size_t(sp.values.byteOffset), n, elem, &vstride);
            // Sparse data is tightly packed (the spec forbids byteStride on these views).
            istride = component_size(ict);
            vstride = elem;
            for (size_t k = 0; k < n; ++k) {
                const double target = decode(ib + k * istride, ict, false);
                if (target >= double(count))
                    fail(sw + ".indices", "index " + num(target) + " out of range (" + str(count) +
                                              " elements) at [" + str(k) + "]");
                for (size_t c = 0; c < comps; ++c)
                    out[size_t(target) * comps + c] =
                        T(decode(vb + k * vstride + c * csize, a.componentType, a.normalized));
            }
        }
        return out;
    }

    // The bytes of `count` elements of `elem` bytes at `offset` in bufferView `view`.
    const unsigned char* view_bytes(const std::string& where, int view, size_t offset, size_t count,
                                    size_t elem, size_t* stride) {
        if (view < 0 || size_t(view) >= model.bufferViews.size())
            fail(where, "bufferView " + std::to_string(view) + " out of range (" +
                            str(model.bufferViews.size()) + " bufferViews)");
        const tg::BufferView& bv = model.bufferViews[size_t(view)];
        const std::string vw = item("bufferViews", size_t(view));
        if (bv.buffer < 0 || size_t(bv.buffer) >= model.buffers.size())
            fail(vw, "buffer " + std::to_string(bv.buffer) + " out of range (" +
                         str(model.buffers.size()) + " buffers)");
        const size_t size = model.buffers[size_t(bv.buffer)].data.size();
        if (bv.byteOffset > size || bv.byteLength > size - bv.byteOffset)
            fail(vw, "byteOffset " + str(bv.byteOffset) + " + byteLength " + str(bv.byteLength) +
                         " runs past the end of " + item("buffers", size_t(bv.buffer)) + " (" +
                         str(size) + " bytes)");
        *stride = bv.byteStride ? bv.byteStride : elem;
        if (bv.byteStride && bv.byteStride < elem)
            fail(vw, "byteStride " + str(bv.byteStride) + " is smaller than an element (" +
                         str(elem) + " bytes)");
        if (count == 0) return nullptr;
        // offset + stride * (count - 1) + elem <= byteLength, without overflow.
        const size_t len = bv.byteLength;
        if (offset > len || elem > len - offset || (len - offset - elem) / *stride < count - 1)
            fail(where, str(count) + " elements of " + str(elem) + " bytes from byteOffset " +
                            str(offset) + " run past the end of " + vw + " (" + str(len) +
                            " bytes)");
        return model.buffers[size_t(bv.buffer)].data.data() + bv.byteOffset + offset;
    }

    // ---- materials and textures -----------------------------------------------------------

    // A textureInfo (or normal/occlusion textureInfo): its texture, TEXCOORD_n and
    // KHR_texture_transform.
    TextureRef texture_ref(int index, int texcoord, const tg::ExtensionMap& ext, bool srgb,
                           const std::string& where) {
        TextureRef ref;
        if (index < 0) return ref;
        ref.texcoord = texcoord;
        if (auto it = ext.find("KHR_texture_transform"); it != ext.end())
            ref.transform = texture_transform(
                it->second, where + ".extensions.KHR_texture_transform", ref.texcoord);
        if (ref.texcoord != 0 && ref.texcoord != 1)
            fail(where + ".texCoord",
                 std::to_string(ref.texcoord) + " is not supported (TEXCOORD_0 or TEXCOORD_1)");
        ref.texture = texture(index, srgb, where);
        return ref;
    }

    // KHR_texture_transform: uv' = T * R * S * uv, R turning by -rotation (the extension's
    // matrices), as the rows of a 2x3 matrix. Its texCoord, when given, replaces the info's.
    std::array<float, 6> texture_transform(const tg::Value& v, const std::string& where,
                                           int& texcoord) {
        if (!v.IsObject()) fail(where, "expected an object");
        auto number = [&](const tg::Value& n, const std::string& w) {
            if (!n.IsNumber()) fail(w, "expected a number");
            const double d = n.GetNumberAsDouble();
            if (!std::isfinite(d) || std::fabs(d) > 1e6)
                fail(w, num(d) + " is not a finite number within ±1e6");
            return d;
        };
        auto pair = [&](const char* key, double fallback, double out[2]) {
            out[0] = out[1] = fallback;
            if (!v.Has(key)) return;
            const tg::Value& a = v.Get(key);
            if (!a.IsArray() || a.ArrayLen() != 2) fail(where + "." + key, "expected 2 numbers");
            for (int i = 0; i < 2; ++i)
                out[i] = number(a.Get(i), where + "." + key + "[" + std::to_string(i) + "]");
        };
        double offset[2], scale[2];
        pair("offset", 0.0, offset);
        pair("scale", 1.0, scale);
        const double r = v.Has("rotation") ? number(v.Get("rotation"), where + ".rotation") : 0.0;
        if (v.Has("texCoord")) texcoord = int(number(v.Get("texCoord"), where + ".texCoord"));
        const double c = std::cos(r), sn = std::sin(r);
        return {float(c * scale[0]),   float(sn * scale[1]), float(offset[0]),
                float(-sn * scale[0]), float(c * scale[1]),  float(offset[1])};
    }

    Sampler sampler(int index, const std::string& where) {
        Sampler out;
        if (index < 0) return out; // glTF: repeat, filters the renderer's choice
        if (size_t(index) >= model.samplers.size())
            fail(where + ".sampler", "sampler " + std::to_string(index) + " out of range (" +
                                         str(model.samplers.size()) + " samplers)");
        const tg::Sampler& s = model.samplers[size_t(index)];
        const std::string sw = item("samplers", size_t(index));
        auto wrap = [&](int mode, const char* field) {
            switch (mode) {
            case TINYGLTF_TEXTURE_WRAP_REPEAT:
                return Sampler::Wrap::Repeat;
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
                return Sampler::Wrap::ClampToEdge;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
                return Sampler::Wrap::MirroredRepeat;
            default:
                fail(sw + "." + field,
                     std::to_string(mode) + " is not a wrap mode (10497, 33071 or 33648)");
            }
        };
        out.wrap_s = wrap(s.wrapS, "wrapS");
        out.wrap_t = wrap(s.wrapT, "wrapT");
        if (s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST)
            out.mag_linear = false;
        else if (s.magFilter != -1 && s.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR)
            fail(sw + ".magFilter", std::to_string(s.magFilter) + " is not 9728 or 9729");
        switch (s.minFilter) {
        case -1:
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR:
            break;
        case TINYGLTF_TEXTURE_FILTER_NEAREST:
        case TINYGLTF_TEXTURE_FILTER_LINEAR:
            out.min_linear = s.minFilter == TINYGLTF_TEXTURE_FILTER_LINEAR;
            out.mipmaps = false;
            break;
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
        case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
        case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
            out.min_linear = s.minFilter == TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST;
            out.mip_linear = s.minFilter == TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR;
            break;
        default:
            fail(sw + ".minFilter",
                 std::to_string(s.minFilter) + " is not a filter (9728, 9729, 9984-9987)");
        }
        return out;
    }

    // The scene's texture for glTF texture `index`, decoded once per (index, sRGB).
    int texture(int index, bool srgb, const std::string& where) {
        const auto key = std::make_pair(index, srgb);
        if (auto it = textures.find(key); it != textures.end()) return it->second;
        if (scene.textures.size() >= kMaxTextures)
            fail(where, "more than " + str(kMaxTextures) + " textures (the limit a scene may use)");

        if (size_t(index) >= model.textures.size())
            fail(where, "texture " + std::to_string(index) + " out of range (" +
                            str(model.textures.size()) + " textures)");
        const tg::Texture& t = model.textures[size_t(index)];
        const std::string tw = item("textures", size_t(index));
        if (t.source < 0) {
            std::string ext;
            for (const auto& [name, v] : t.extensions)
                ext += (ext.empty() ? "" : ", ") + name;
            fail(tw, "has no source image" +
                         (ext.empty() ? std::string()
                                      : " (its image comes through " + ext +
                                            ", which is not supported: use PNG or JPEG)"));
        }
        if (size_t(t.source) >= model.images.size())
            fail(tw, "source image " + std::to_string(t.source) + " out of range (" +
                         str(model.images.size()) + " images)");
        tg::Image& img = model.images[size_t(t.source)];
        const std::string iw =
            item("images", size_t(t.source)) +
            (img.uri.empty() || img.uri.rfind("data:", 0) == 0 ? "" : " ('" + img.uri + "')");
        if (img.image.empty()) {
            const std::string w = one_line(tinygltf_warnings);
            fail(iw, "image could not be loaded (missing file?)" + (w.empty() ? "" : ": " + w));
        }
        // The header's size first: a small file may claim a huge image (image_limits.h).
        if (const auto hd = peek_image_header(img.image.data(), img.image.size())) {
            check_8bit_image(path, iw, hd->width, hd->height, img.image.size());
            check_texel_budget(iw, hd->width, hd->height);
        }
        // Decode the kept bytes now (stb through tinygltf), expanded to RGBA.
        tg::Image decoded;
        decoded.name = img.name;
        std::string err, warn_text;
        bool ok = false;
        try {
            ok = tg::LoadImageData(&decoded, t.source, &err, &warn_text, 0, 0, img.image.data(),
                                   int(img.image.size()), nullptr);
        } catch (const std::exception& e) {
            err += e.what();
        }
        if (!ok) fail(iw, "cannot decode: " + one_line(err));
        const size_t w = size_t(decoded.width), h = size_t(decoded.height);
        const size_t comp = size_t(decoded.component);
        const size_t bytes_per = decoded.bits == 16 ? 2 : 1;
        if (decoded.width < 1 || decoded.height < 1 || comp < 1 || comp > 4 ||
            (decoded.bits != 8 && decoded.bits != 16) ||
            decoded.image.size() != w * h * comp * bytes_per)
            fail(iw, "decoder returned an unexpected layout (" + std::to_string(decoded.width) +
                         "x" + std::to_string(decoded.height) + ", " + str(comp) + " channels, " +
                         std::to_string(decoded.bits) + " bits)");

        check_texel_budget(iw, w, h);
        texels += uint64_t(w) * h;
        Texture out;
        out.width = uint32_t(w);
        out.height = uint32_t(h);
        out.sampler = sampler(t.sampler, tw);
        out.rgba.resize(w * h * 4);
        // An 8-bit image has 256 possible values per channel: decode each once.
        float lut8[256];
        for (int v = 0; v < 256; ++v)
            lut8[v] = srgb ? srgb_to_linear(v / 255.0) : float(v / 255.0);
        auto value = [&](size_t texel, size_t c) -> double {
            const unsigned char* p = decoded.image.data() + (texel * comp + c) * bytes_per;
            if (bytes_per == 1) return p[0] / 255.0;
            uint16_t v;
            std::memcpy(&v, p, 2);
            return v / 65535.0;
        };
        for (size_t i = 0; i < w * h; ++i) {
            const bool grey = comp <= 2;
            for (size_t c = 0; c < 3; ++c) {
                const size_t src = grey ? 0 : c;
                if (bytes_per == 1)
                    out.rgba[i * 4 + c] = lut8[decoded.image[i * comp + src]];
                else
                    out.rgba[i * 4 + c] =
                        srgb ? srgb_to_linear(value(i, src)) : float(value(i, src));
            }
            const bool has_alpha = comp == 2 || comp == 4;
            out.rgba[i * 4 + 3] = has_alpha ? float(value(i, comp - 1)) : 1.0f; // alpha: linear
        }
        scene.textures.push_back(std::move(out));
        textures[key] = int(scene.textures.size() - 1);
        return textures[key];
    }

    // Every texture's texels together (mip 0) stay within kMaxTextureTexels, checked from the
    // image header before decoding and from the decoded size before converting.
    void check_texel_budget(const std::string& where, uint64_t w, uint64_t h) const {
        if (texels + w * h > kMaxTextureTexels)
            fail(where, str(w) + "x" + str(h) + " texels would bring the scene's textures to " +
                            str(texels + w * h) + " texels, over the limit of " +
                            str(kMaxTextureTexels) + " (four 2048x2048 textures)");
    }

    float unit_factor(double v, const std::string& where) {
        if (!std::isfinite(v)) fail(where, "not a finite number");
        if (v < 0 || v > 1) {
            warn(where + ": " + num(v) + " clamped to [0, 1]");
            v = std::clamp(v, 0.0, 1.0);
        }
        return float(v);
    }

    int material(int index, const std::string& where) {
        if (auto it = materials.find(index); it != materials.end()) return it->second;
        Material out;
        if (index < 0) {
            // glTF's default material: every factor at its default (metallic 1, roughness 1).
            out.name = "default";
            out.metallic = 1.0f;
            out.roughness = 1.0f;
        } else {
            if (size_t(index) >= model.materials.size())
                fail(where, "material " + std::to_string(index) + " out of range (" +
                                str(model.materials.size()) + " materials)");
            const tg::Material& m = model.materials[size_t(index)];
            const std::string mw = item("materials", size_t(index));
            const auto& pbr = m.pbrMetallicRoughness;
            out.name = m.name.empty() ? mw : m.name;
            if (pbr.baseColorFactor.size() != 4)
                fail(mw + ".pbrMetallicRoughness.baseColorFactor",
                     "expected 4 numbers, got " + str(pbr.baseColorFactor.size()));
            for (size_t c = 0; c < 4; ++c)
                out.base_color[c] =
                    unit_factor(pbr.baseColorFactor[c],
                                mw + ".pbrMetallicRoughness.baseColorFactor[" + str(c) + "]");
            out.metallic =
                unit_factor(pbr.metallicFactor, mw + ".pbrMetallicRoughness.metallicFactor");
            out.roughness =
                unit_factor(pbr.roughnessFactor, mw + ".pbrMetallicRoughness.roughnessFactor");
            double strength = 1.0;
            if (auto it = m.extensions.find("KHR_materials_emissive_strength");
                it != m.extensions.end()) {
                const std::string ew = mw + ".extensions.KHR_materials_emissive_strength";
                if (it->second.IsObject() && it->second.Has("emissiveStrength")) {
                    const tg::Value& s = it->second.Get("emissiveStrength");
                    if (!s.IsNumber()) fail(ew + ".emissiveStrength", "expected a number");
                    strength = s.GetNumberAsDouble();
                    if (!std::isfinite(strength) || strength < 0)
                        fail(ew + ".emissiveStrength",
                             num(strength) + " must be a finite number >= 0");
                }
            }
            if (!m.emissiveFactor.empty() && m.emissiveFactor.size() != 3)
                fail(mw + ".emissiveFactor",
                     "expected 3 numbers, got " + str(m.emissiveFactor.size()));
            for (size_t c = 0; c < m.emissiveFactor.size(); ++c)
                out.emissive[c] =
                    float(unit_factor(m.emissiveFactor[c], mw + ".emissiveFactor[" + str(c) + "]") *
                          strength);
            auto ref = [&](const auto& info, bool srgb, const std::string& w) {
                return texture_ref(info.index, info.texCoord, info.extensions, srgb, w);
            };
            out.base_color_texture =
                ref(pbr.baseColorTexture, true, mw + ".pbrMetallicRoughness.baseColorTexture");
            out.metallic_roughness_texture =
                ref(pbr.metallicRoughnessTexture, false,
                    mw + ".pbrMetallicRoughness.metallicRoughnessTexture");
            out.emissive_texture = ref(m.emissiveTexture, true, mw + ".emissiveTexture");
            out.normal_texture = ref(m.normalTexture, false, mw + ".normalTexture");
            out.occlusion_texture = ref(m.occlusionTexture, false, mw + ".occlusionTexture");
            if (!std::isfinite(m.normalTexture.scale))
                fail(mw + ".normalTexture.scale", "not a finite number");
            out.normal_scale = float(m.normalTexture.scale);
            out.occlusion_strength =
                unit_factor(m.occlusionTexture.strength, mw + ".occlusionTexture.strength");
            if (m.alphaMode == "MASK") {
                out.alpha_mode = Material::Alpha::Mask;
                if (!std::isfinite(m.alphaCutoff) || m.alphaCutoff < 0)
                    fail(mw + ".alphaCutoff", num(m.alphaCutoff) + " must be a number >= 0");
                out.alpha_cutoff = float(m.alphaCutoff);
            } else if (m.alphaMode == "BLEND") {
                out.alpha_mode = Material::Alpha::Blend;
                warn(mw + ": alphaMode BLEND is drawn opaque (no sorting, no blending)");
            } else if (m.alphaMode != "OPAQUE") {
                fail(mw + ".alphaMode", "'" + m.alphaMode + "' is not OPAQUE, MASK or BLEND");
            }
        }
        scene.materials.push_back(out);
        materials[index] = int(scene.materials.size() - 1);
        return materials[index];
    }

    // ---- nodes ----------------------------------------------------------------------------

    void check_finite(const std::vector<double>& v, const std::string& where) {
        for (size_t i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i])) fail(where + "[" + str(i) + "]", "not a finite number");
    }

    Mat4 local_matrix(size_t index) {
        const tg::Node& n = model.nodes[index];
        const std::string w = item("nodes", index);
        Mat4 m = identity();
        if (!n.matrix.empty()) {
            if (n.matrix.size() != 16)
                fail(w + ".matrix", "expected 16 numbers, got " + str(n.matrix.size()));
            check_finite(n.matrix, w + ".matrix");
            for (size_t i = 0; i < 16; ++i)
                m[i] = float(n.matrix[i]);
            if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1)
                fail(w + ".matrix", "the last row (elements 3, 7, 11, 15) must be 0 0 0 1");
            return m;
        }
        auto sized = [&](const std::vector<double>& v, size_t n_want, const char* name) {
            if (!v.empty() && v.size() != n_want)
                fail(w + "." + name, "expected " + str(n_want) + " numbers, got " + str(v.size()));
            check_finite(v, w + "." + name);
            return !v.empty();
        };
        double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
        if (sized(n.translation, 3, "translation")) std::copy_n(n.translation.begin(), 3, t);
        if (sized(n.rotation, 4, "rotation")) std::copy_n(n.rotation.begin(), 4, q);
        if (sized(n.scale, 3, "scale")) std::copy_n(n.scale.begin(), 3, s);
        const double ql = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(ql > 1e-6)) fail(w + ".rotation", "a zero quaternion is not a rotation");
        const double x = q[0] / ql, y = q[1] / ql, z = q[2] / ql, qw = q[3] / ql;
        // M = T * R * S (glTF), R from the unit quaternion (x, y, z, w).
        const double r[3][3] = {
            {1 - 2 * (y * y + z * z), 2 * (x * y - z * qw), 2 * (x * z + y * qw)},
            {2 * (x * y + z * qw), 1 - 2 * (x * x + z * z), 2 * (y * z - x * qw)},
            {2 * (x * z - y * qw), 2 * (y * z + x * qw), 1 - 2 * (x * x + y * y)}};
        for (int row = 0; row < 3; ++row) {
            for (int col = 0; col < 3; ++col)
                element(m, row, col) = float(r[row][col] * s[col]);
            element(m, row, 3) = float(t[row]);
        }
        return m;
    }

    void traverse(size_t scene_index) {
        const tg::Scene& sc = model.scenes[scene_index];
        const std::string sw = item("scenes", scene_index);
        visited.assign(model.nodes.size(), 0);
        std::vector<char> on_path(model.nodes.size(), 0);
        struct Frame {
            size_t node;
            Mat4 world;
            size_t next_child;
        };
        std::vector<Frame> stack;
        auto enter = [&](int node, const Mat4& parent, const std::string& ref) {
            if (node < 0 || size_t(node) >= model.nodes.size())
                fail(ref, "node " + std::to_string(node) + " out of range (" +
                              str(model.nodes.size()) + " nodes)");
            const size_t n = size_t(node);
            if (on_path[n]) {
                std::string chain;
                for (const Frame& f : stack)
                    chain += item("nodes", f.node) + " > ";
                fail(item("nodes", n), "recursive node graph: node " + str(n) +
                                           " is its own ancestor (" + chain + item("nodes", n) +
                                           ")");
            }
            if (visited[n])
                fail(item("nodes", n), "has more than one parent (or is listed twice in " + sw +
                                           ".nodes); glTF node hierarchies must be trees");
            visited[n] = on_path[n] = 1;
            stack.push_back({n, mul(parent, local_matrix(n)), 0});
            visit(n, stack.back().world);
        };
        for (size_t r = 0; r < sc.nodes.size(); ++r) {
            enter(sc.nodes[r], identity(), sw + ".nodes[" + str(r) + "]");
            while (!stack.empty()) {
                Frame& f = stack.back();
                const auto& children = model.nodes[f.node].children;
                if (f.next_child < children.size()) {
                    const size_t c = f.next_child++;
                    const Mat4 world = f.world; // `f` dies when the stack grows
                    enter(children[c], world, item("nodes", f.node) + ".children[" + str(c) + "]");
                } else {
                    on_path[f.node] = 0;
                    stack.pop_back();
                }
            }
        }
    }

    void visit(size_t index, const Mat4& world) {
        const tg::Node& n = model.nodes[index];
        const std::string w = item("nodes", index);
        for (float v : world)
            if (!std::isfinite(v)) fail(w, "the world transform overflows (not finite)");
        if (n.skin >= 0) warn(w + ": skin ignored (the mesh is drawn in its bind pose)");
        if (animation) add_anim_node(index);
        const size_t first_mesh = scene.meshes.size();
        const bool had_camera = have_camera;
        if (n.mesh >= 0) {
            if (size_t(n.mesh) >= model.meshes.size())
                fail(w + ".mesh", "mesh " + std::to_string(n.mesh) + " out of range (" +
                                      str(model.meshes.size()) + " meshes)");
            const tg::Mesh& mesh = model.meshes[size_t(n.mesh)];
            for (size_t p = 0; p < mesh.primitives.size(); ++p)
                add_primitive(size_t(n.mesh), p, index, world);
        }
        if (n.camera >= 0) {
            if (size_t(n.camera) >= model.cameras.size())
                fail(w + ".camera", "camera " + std::to_string(n.camera) + " out of range (" +
                                        str(model.cameras.size()) + " cameras)");
            const tg::Camera& cam = model.cameras[size_t(n.camera)];
            const std::string cw = item("cameras", size_t(n.camera));
            if (cam.type != "perspective")
                warn(cw + ": " + cam.type + " cameras are not supported; skipped");
            else if (!have_camera)
                set_camera(cam.perspective, cw, world, w);
        }
        if (auto it = n.extensions.find("KHR_lights_punctual"); it != n.extensions.end()) {
            const std::string lw = w + ".extensions.KHR_lights_punctual";
            const tg::Value& v = it->second;
            if (!v.IsObject() || !v.Has("light") || !v.Get("light").IsNumber())
                fail(lw, "expected {\"light\": <index>}");
            const double li = v.Get("light").GetNumberAsDouble();
            if (!(li >= 0) || li >= double(model.lights.size()) || li != std::floor(li))
                fail(lw + ".light", "light " + num(li) + " out of range (" +
                                        str(model.lights.size()) + " lights)");
            add_light(size_t(li), world);
        }
        if (animation && moves[index]) {
            if (scene.meshes.size() > first_mesh) add_anim_object(index, world, first_mesh);
            if (!had_camera && have_camera) animation->camera_node = anim_index[index];
        }
    }

    void set_camera(const tg::PerspectiveCamera& p, const std::string& cw, const Mat4& world,
                    const std::string& node) {
        Camera c;
        if (!(p.yfov > 0 && p.yfov < std::numbers::pi))
            fail(cw + ".perspective.yfov", num(p.yfov) + " must be in (0, pi) radians");
        if (!(p.znear > 0) || !std::isfinite(p.znear))
            fail(cw + ".perspective.znear", num(p.znear) + " must be > 0");
        if (p.zfar != 0 && !(p.zfar > p.znear))
            fail(cw + ".perspective.zfar", num(p.zfar) + " must be > znear (" + num(p.znear) +
                                               "), or absent for an infinite projection");
        if (!(p.aspectRatio >= 0) || !std::isfinite(p.aspectRatio))
            fail(cw + ".perspective.aspectRatio", num(p.aspectRatio) + " must be > 0");
        c.yfov = float(p.yfov);
        c.znear = float(p.znear);
        if (p.zfar != 0 && std::isfinite(float(p.zfar))) c.zfar = float(p.zfar);
        c.aspect = float(p.aspectRatio);
        // The camera's pose without scale (glTF cameras ignore it): orthonormal axes from the
        // node's -Z (view direction) and +Y (up), translation kept.
        const std::optional<Mat4> pose = camera_pose_from(world);
        if (!pose) fail(node, "the camera node's transform is singular (no view direction)");
        c.world_from_camera = *pose;
        scene.camera = c;
        have_camera = true;
    }

    void add_light(size_t index, const Mat4& world) {
        const tg::Light& l = model.lights[index];
        const std::string lw = "extensions.KHR_lights_punctual.lights[" + str(index) + "]";
        Light out;
        if (l.type == "directional")
            out.type = Light::Type::Directional;
        else if (l.type == "point")
            out.type = Light::Type::Point;
        else if (l.type == "spot")
            out.type = Light::Type::Spot;
        else
            fail(lw + ".type", "'" + l.type + "' is not directional, point or spot");
        if (!l.color.empty()) {
            if (l.color.size() != 3)
                fail(lw + ".color", "expected 3 numbers, got " + str(l.color.size()));
            for (size_t c = 0; c < 3; ++c) {
                if (!std::isfinite(l.color[c]) || l.color[c] < 0)
                    fail(lw + ".color[" + str(c) + "]", num(l.color[c]) + " must be >= 0");
                out.color[c] = float(l.color[c]);
            }
        }
        if (!std::isfinite(l.intensity) || l.intensity < 0)
            fail(lw + ".intensity", num(l.intensity) + " must be a finite number >= 0");
        out.intensity = float(l.intensity);
        if (l.range != 0) {
            if (!(l.range > 0) || !std::isfinite(l.range))
                fail(lw + ".range", num(l.range) + " must be > 0");
            out.range = float(l.range);
        }
        if (out.type == Light::Type::Spot) {
            const double in = l.spot.innerConeAngle, o = l.spot.outerConeAngle;
            if (!(in >= 0) || !(o > in) || !(o <= std::numbers::pi / 2 + 1e-6))
                fail(lw + ".spot", "cone angles must satisfy 0 <= innerConeAngle (" + num(in) +
                                       ") < outerConeAngle (" + num(o) + ") <= pi/2");
            out.inner_cone = float(in);
            out.outer_cone = float(o);
        }
        out.position = {world[12], world[13], world[14]};
        const Vec3 d = normalize(transform_direction(world, Vec3{0, 0, -1}));
        out.direction = std::fabs(length(d) - 1) < 1e-3f ? d : Vec3{0, 0, -1};
        scene.lights.push_back(out);
    }

    // ---- primitives -----------------------------------------------------------------------

    // TANGENT (object space, xyz a direction) into world space: by the node's 3x3 (a
    // tangent lies in the surface, unlike the normal), made orthogonal to the world normal;
    // w flips with a mirroring transform, which flips cross(normal, tangent) against the
    // bitangent. A zero or non-finite tangent becomes any unit vector normal to the normal.
    static std::vector<Vec4> world_tangents(const std::vector<float>& tan, const Mat4& world,
                                            float mirror, const std::vector<Vec3>& normals) {
        std::vector<Vec4> out(normals.size());
        for (size_t i = 0; i < out.size(); ++i) {
            const Vec3& n = normals[i];
            Vec3 t = transform_direction(world, Vec3{tan[i * 4], tan[i * 4 + 1], tan[i * 4 + 2]});
            const float d = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
            t = normalize(Vec3{t[0] - d * n[0], t[1] - d * n[1], t[2] - d * n[2]});
            if (!(std::fabs(length(t) - 1.0f) < 1e-3f))
                t = normalize(std::fabs(n[0]) < 0.9f ? cross(n, Vec3{1, 0, 0})
                                                     : cross(n, Vec3{0, 1, 0}));
            out[i] = {t[0], t[1], t[2], (tan[i * 4 + 3] < 0 ? -1.0f : 1.0f) * mirror};
        }
        return out;
    }

    // The UV sets a material samples (a missing one is all zeros, as glTF viewers do) and,
    // for a normal map, tangents: generated (tangents.h) where the file has none.
    void normal_map_inputs(Mesh& m, const std::string& where) {
        const Material& mat = scene.materials[size_t(m.material)];
        for (const TextureRef* r :
             {&mat.base_color_texture, &mat.metallic_roughness_texture, &mat.emissive_texture,
              &mat.normal_texture, &mat.occlusion_texture})
            if (auto& uvs = r->texcoord == 1 ? m.uvs1 : m.uvs; r->texture >= 0 && uvs.empty()) {
                warn(where + ": material '" + mat.name + "' samples TEXCOORD_" +
                     std::to_string(r->texcoord) + ", which the primitive lacks: (0, 0) is used");
                uvs.assign(m.positions.size(), {0.0f, 0.0f});
            }
        if (mat.normal_texture.texture < 0 || !m.tangents.empty()) return;
        generate_tangents(m, mat.normal_texture.texcoord);
    }

    void add_primitive(size_t mesh_index, size_t prim_index, size_t node, const Mat4& world) {
        const tg::Mesh& gm = model.meshes[mesh_index];
        const tg::Primitive& p = gm.primitives[prim_index];
        const std::string w = item("meshes", mesh_index) + ".primitives[" + str(prim_index) + "]";
        const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode < TINYGLTF_MODE_TRIANGLES || mode > TINYGLTF_MODE_TRIANGLE_FAN)
            fail(w, "mode " + std::to_string(mode) + " (" + mode_name(mode) +
                        ") is not supported: only triangles (TRIANGLES, TRIANGLE_STRIP, "
                        "TRIANGLE_FAN)");
        const auto pos_it = p.attributes.find("POSITION");
        if (pos_it == p.attributes.end()) fail(w, "has no POSITION attribute");
        using CT = std::initializer_list<int>;
        const CT quantized = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
        const std::vector<float> pos = read_accessor<float>(
            w + ".attributes.POSITION", pos_it->second, TINYGLTF_TYPE_VEC3, quantized);
        const size_t nv = pos.size() / 3;
        for (size_t i = 0; i < nv; ++i)
            if (!std::isfinite(pos[i * 3]) || !std::isfinite(pos[i * 3 + 1]) ||
                !std::isfinite(pos[i * 3 + 2])) {
                const double v[3] = {pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]};
                fail(w, "POSITION of vertex " + str(i) + " is not finite " + vec_text(v, 3));
            }

        std::vector<float> nrm, uv;
        if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
            nrm = read_accessor<float>(w + ".attributes.NORMAL", it->second, TINYGLTF_TYPE_VEC3,
                                       {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                        TINYGLTF_COMPONENT_TYPE_SHORT});
            if (nrm.size() != pos.size())
                fail(w, "NORMAL has " + str(nrm.size() / 3) + " elements, POSITION " + str(nv));
        }
        auto texcoords = [&](const std::string& name) {
            std::vector<float> out;
            if (auto it = p.attributes.find(name); it != p.attributes.end()) {
                out = read_accessor<float>(w + ".attributes." + name, it->second,
                                           TINYGLTF_TYPE_VEC2, quantized);
                if (out.size() / 2 != nv)
                    fail(w,
                         name + " has " + str(out.size() / 2) + " elements, POSITION " + str(nv));
                for (float& v : out)
                    if (!std::isfinite(v)) v = 0;
            }
            return out;
        };
        uv = texcoords("TEXCOORD_0");
        const std::vector<float> uv1 = texcoords("TEXCOORD_1");
        std::vector<float> tan;
        if (auto it = p.attributes.find("TANGENT"); it != p.attributes.end() && !nrm.empty()) {
            tan = read_accessor<float>(w + ".attributes.TANGENT", it->second, TINYGLTF_TYPE_VEC4,
                                       {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                        TINYGLTF_COMPONENT_TYPE_SHORT});
            if (tan.size() / 4 != nv)
                fail(w, "TANGENT has " + str(tan.size() / 4) + " elements, POSITION " + str(nv));
        }
        if (!p.targets.empty()) warn(w + ": morph targets ignored");

        std::vector<uint32_t> idx;
        if (p.indices >= 0) {
            idx = read_accessor<uint32_t>(w + ".indices", p.indices, TINYGLTF_TYPE_SCALAR,
                                          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
            for (size_t i = 0; i < idx.size(); ++i)
                if (idx[i] >= nv)
                    fail(w, "index " + str(idx[i]) + " out of range (" + str(nv) +
                                " vertices) at indices[" + str(i) + "]");
        } else {
            idx.resize(nv);
            for (size_t i = 0; i < nv; ++i)
                idx[i] = uint32_t(i);
        }

        // Triangle lists from strips and fans, by the glTF spec's vertex order (3.7.2.1).
        std::vector<uint32_t> tris;
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            if (idx.size() % 3 != 0)
                fail(w, str(idx.size()) + (p.indices >= 0 ? " indices" : " vertices") +
                            " is not a multiple of 3 (mode TRIANGLES)");
            tris = std::move(idx);
        } else {
            for (size_t i = 0; i + 2 < idx.size(); ++i) {
                uint32_t a, b, c;
                if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)
                    a = idx[i], b = idx[i + 1 + i % 2], c = idx[i + 2 - i % 2];
                else
                    a = idx[i + 1], b = idx[i + 2], c = idx[0];
                if (a == b || b == c || a == c) continue; // a strip's restart, no area
                tris.insert(tris.end(), {a, b, c});
            }
        }

        // World transform: positions by M (every one checked: a finite file can still
        // overflow under a huge scale), normals by the inverse transpose of its 3x3, which
        // is cofactor(A) / det(A): columns a1 x a2, a2 x a0, a0 x a1. Scaling by the sign of
        // det keeps them pointing out of a mirrored mesh, whose front faces stay
        // counter-clockwise by swapping two corners of every triangle.
        std::vector<Vec3> wp(nv);
        for (size_t i = 0; i < nv; ++i) {
            wp[i] = transform_point(world, Vec3{pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]});
            if (!std::isfinite(wp[i][0]) || !std::isfinite(wp[i][1]) || !std::isfinite(wp[i][2]))
                fail(w, "POSITION of vertex " + str(i) + " is not finite after the transform of " +
                            item("nodes", node));
        }
        const Vec3 a0{world[0], world[1], world[2]}, a1{world[4], world[5], world[6]},
            a2{world[8], world[9], world[10]};
        const double det = double(a0[0]) * (double(a1[1]) * a2[2] - double(a1[2]) * a2[1]) -
                           double(a0[1]) * (double(a1[0]) * a2[2] - double(a1[2]) * a2[0]) +
                           double(a0[2]) * (double(a1[0]) * a2[1] - double(a1[1]) * a2[0]);
        if (det == 0 || !std::isfinite(det)) {
            warn(item("nodes", node) + ": a singular transform (scale 0) hides " + w);
            return;
        }
        const float sign = det < 0 ? -1.0f : 1.0f;
        // The cofactor columns scaled by 1/cbrt|det| keep them near unit size, so fp32 does
        // not overflow for large (or underflow for tiny) node scales.
        const float ks = float(1.0 / std::cbrt(std::fabs(det)));
        const Vec3 b0{a0[0] * ks, a0[1] * ks, a0[2] * ks}, b1{a1[0] * ks, a1[1] * ks, a1[2] * ks},
            b2{a2[0] * ks, a2[1] * ks, a2[2] * ks};
        const Vec3 c0 = cross(b1, b2), c1 = cross(b2, b0), c2 = cross(b0, b1);
        if (det < 0)
            for (size_t t = 0; t + 2 < tris.size(); t += 3)
                std::swap(tris[t + 1], tris[t + 2]);

        Mesh out;
        out.name = gm.name.empty() ? item("meshes", mesh_index) : gm.name;
        if (gm.primitives.size() > 1) out.name += "#" + str(prim_index);
        out.material = material(p.material, w + ".material");

        auto face_normal = [&](uint32_t a, uint32_t b, uint32_t c) {
            const Vec3& p0 = wp[a];
            const Vec3& p1 = wp[b];
            const Vec3& p2 = wp[c];
            return cross(Vec3{p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]},
                         Vec3{p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]});
        };
        auto unit_or = [](const Vec3& v, const Vec3& fallback) {
            const Vec3 u = normalize(v);
            return std::fabs(length(u) - 1.0f) < 1e-4f ? u : fallback;
        };
        const Vec3 kUp{0, 1, 0}; // for degenerate triangles: any unit vector will do

        if (!nrm.empty()) {
            out.normals.resize(nv);
            std::vector<char> bad(nv, 0);
            bool any_bad = false;
            for (size_t i = 0; i < nv; ++i) {
                const float x = nrm[i * 3], y = nrm[i * 3 + 1], z = nrm[i * 3 + 2];
                const Vec3 n{sign * (x * c0[0] + y * c1[0] + z * c2[0]),
                             sign * (x * c0[1] + y * c1[1] + z * c2[1]),
                             sign * (x * c0[2] + y * c1[2] + z * c2[2])};
                out.normals[i] = normalize(n);
                bad[i] = !(std::fabs(length(out.normals[i]) - 1.0f) < 1e-4f);
                any_bad = any_bad || bad[i];
            }
            if (any_bad) {
                // Zero or non-finite normals in the file: the area-weighted normal of the
                // faces around the vertex instead.
                warn(w + ": zero or non-finite normals replaced by face normals");
                std::vector<Vec3> acc(nv, Vec3{0, 0, 0});
                for (size_t t = 0; t + 2 < tris.size(); t += 3) {
                    const Vec3 fn = face_normal(tris[t], tris[t + 1], tris[t + 2]);
                    for (int k = 0; k < 3; ++k)
                        for (int c = 0; c < 3; ++c)
                            acc[tris[t + size_t(k)]][size_t(c)] += fn[size_t(c)];
                }
                for (size_t i = 0; i < nv; ++i)
                    if (bad[i]) out.normals[i] = unit_or(acc[i], kUp);
            }
            if (!uv.empty()) {
                out.uvs.resize(nv);
                for (size_t i = 0; i < nv; ++i)
                    out.uvs[i] = {uv[i * 2], uv[i * 2 + 1]};
            }
            if (!uv1.empty()) {
                out.uvs1.resize(nv);
                for (size_t i = 0; i < nv; ++i)
                    out.uvs1[i] = {uv1[i * 2], uv1[i * 2 + 1]};
            }
            if (!tan.empty()) out.tangents = world_tangents(tan, world, sign, out.normals);
            out.positions = std::move(wp); // last: face_normal above reads wp
            out.indices = std::move(tris);
        } else {
            // No normals: flat ones, so every triangle gets its own three vertices.
            const size_t n = tris.size();
            out.positions.resize(n);
            out.normals.resize(n);
            if (!uv.empty()) out.uvs.resize(n);
            if (!uv1.empty()) out.uvs1.resize(n);
            out.indices.resize(n);
            for (size_t t = 0; t + 2 < n; t += 3) {
                const Vec3 fn = unit_or(face_normal(tris[t], tris[t + 1], tris[t + 2]), kUp);
                for (size_t k = 0; k < 3; ++k) {
                    const uint32_t v = tris[t + k];
                    out.positions[t + k] = wp[v];
                    out.normals[t + k] = fn;
                    if (!uv.empty()) out.uvs[t + k] = {uv[v * 2], uv[v * 2 + 1]};
                    if (!uv1.empty()) out.uvs1[t + k] = {uv1[v * 2], uv1[v * 2 + 1]};
                    out.indices[t + k] = uint32_t(t + k);
                }
            }
        }
        if (out.indices.empty()) return;
        normal_map_inputs(out, w);
        scene.meshes.push_back(std::move(out));
    }

    // ---- animation ------------------------------------------------------------------------

    // Every channel of every animation (they play together, as one shot), before the scene
    // is traversed: which nodes they move decides which meshes become objects.
    void read_channels() {
        targeted.assign(model.nodes.size(), 0);
        moves.assign(model.nodes.size(), 0);
        anim_index.assign(model.nodes.size(), -1);
        parent_of.assign(model.nodes.size(), -1);
        for (size_t i = 0; i < model.nodes.size(); ++i)
            for (int c : model.nodes[i].children)
                if (c >= 0 && size_t(c) < model.nodes.size()) parent_of[size_t(c)] = int(i);
        std::map<std::pair<int, TrsPath>, std::string> seen; // a second channel would fight
        for (size_t ai = 0; ai < model.animations.size(); ++ai) {
            const tg::Animation& an = model.animations[ai];
            const std::string aw = item("animations", ai);
            if (animation->name.empty()) animation->name = an.name;
            for (size_t ci = 0; ci < an.channels.size(); ++ci) {
                const tg::AnimationChannel& ch = an.channels[ci];
                const std::string cw = aw + ".channels[" + str(ci) + "]";
                if (ch.target_node < 0 || size_t(ch.target_node) >= model.nodes.size())
                    fail(cw + ".target.node", "node " + std::to_string(ch.target_node) +
                                                  " out of range (" + str(model.nodes.size()) +
                                                  " nodes)");
                if (ch.target_path == "weights") {
                    warn(cw + ": morph target weights ignored");
                    continue;
                }
                Channel c;
                c.node = ch.target_node; // a glTF index until the traversal renumbers it
                if (ch.target_path == "translation")
                    c.path = TrsPath::Translation;
                else if (ch.target_path == "rotation")
                    c.path = TrsPath::Rotation;
                else if (ch.target_path == "scale")
                    c.path = TrsPath::Scale;
                else
                    fail(cw + ".target.path", "'" + config::echo(ch.target_path) +
                                                  "' is not translation, rotation, scale or "
                                                  "weights");
                if (model.nodes[size_t(c.node)].matrix.size() == 16)
                    fail(cw + ".target.node", item("nodes", size_t(c.node)) +
                                                  " has a matrix; glTF animates only TRS nodes");
                if (ch.sampler < 0 || size_t(ch.sampler) >= an.samplers.size())
                    fail(cw + ".sampler", "sampler " + std::to_string(ch.sampler) +
                                              " out of range (" + str(an.samplers.size()) +
                                              " samplers)");
                read_sampler(an.samplers[size_t(ch.sampler)],
                             aw + ".samplers[" + str(size_t(ch.sampler)) + "]", c);
                const auto key = std::make_pair(c.node, c.path);
                if (auto it = seen.find(key); it != seen.end())
                    warn(cw + ": drives the same " + ch.target_path + " as " + it->second +
                         "; the later one wins");
                seen[key] = cw;
                targeted[size_t(c.node)] = 1;
                animation->channels.push_back(std::move(c));
            }
        }
    }

    void read_sampler(const tg::AnimationSampler& s, const std::string& sw, Channel& c) {
        if (s.interpolation == "LINEAR" || s.interpolation.empty())
            c.interpolation = Interpolation::Linear;
        else if (s.interpolation == "STEP")
            c.interpolation = Interpolation::Step;
        else if (s.interpolation == "CUBICSPLINE")
            c.interpolation = Interpolation::CubicSpline;
        else
            fail(sw + ".interpolation",
                 "'" + config::echo(s.interpolation) + "' is not LINEAR, STEP or CUBICSPLINE");
        const std::vector<float> times = read_accessor<float>(
            sw + ".input", s.input, TINYGLTF_TYPE_SCALAR, {TINYGLTF_COMPONENT_TYPE_FLOAT});
        // Rotations may be normalised integers (glTF 2.0, and KHR_mesh_quantization).
        const bool rotation = c.path == TrsPath::Rotation;
        const std::vector<float> values = read_accessor<float>(
            sw + ".output", s.output, rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
            rotation ? std::initializer_list<int>{TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                  TINYGLTF_COMPONENT_TYPE_BYTE,
                                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                                  TINYGLTF_COMPONENT_TYPE_SHORT,
                                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT}
                     : std::initializer_list<int>{TINYGLTF_COMPONENT_TYPE_FLOAT});
        c.times.assign(times.begin(), times.end());
        c.values.assign(values.begin(), values.end());
        if (const std::string problem = channel_problem(c); !problem.empty()) fail(sw, problem);
    }

    // Called in traversal order (parents first): the node joins Animation::nodes.
    void add_anim_node(size_t index) {
        const tg::Node& n = model.nodes[index];
        AnimNode a;
        const int parent = parent_of[index];
        a.parent = parent >= 0 ? anim_index[size_t(parent)] : -1;
        moves[index] = targeted[index] || (parent >= 0 && moves[size_t(parent)]);
        if (n.matrix.size() == 16) {
            a.matrix = local_matrix(index);
        } else {
            std::copy_n(n.translation.begin(), std::min<size_t>(n.translation.size(), 3),
                        a.translation.begin());
            std::copy_n(n.rotation.begin(), std::min<size_t>(n.rotation.size(), 4),
                        a.rotation.begin());
            std::copy_n(n.scale.begin(), std::min<size_t>(n.scale.size(), 3), a.scale.begin());
        }
        anim_index[index] = int(animation->nodes.size());
        animation->nodes.push_back(a);
    }

    // The meshes this node added from `first` on move with it: one object.
    void add_anim_object(size_t index, const Mat4& world, size_t first) {
        const std::string w = item("nodes", index);
        const int object = int(animation->objects.size()) + 1; // 0: the still world
        if (size_t(object) >= kMaxObjects)
            fail(w, "more than " + str(kMaxObjects - 1) + " animated nodes draw meshes");
        const std::optional<Mat4> rest_inverse = invert(world);
        if (!rest_inverse)
            fail(w, "an animated node's rest transform is singular (scale 0?); its meshes are "
                    "stored in that pose");
        animation->objects.push_back({object, anim_index[index], *rest_inverse});
        for (size_t m = first; m < scene.meshes.size(); ++m)
            scene.meshes[m].object = object;
    }

    // After the traversal: channels renumbered to Animation::nodes; those on nodes outside
    // the scene drawn are dropped.
    void finish_animation() {
        std::vector<Channel> kept;
        for (Channel& c : animation->channels)
            if (anim_index[size_t(c.node)] >= 0) {
                c.node = anim_index[size_t(c.node)];
                kept.push_back(std::move(c));
            }
        animation->channels = std::move(kept);
    }

    // ---- defaults -------------------------------------------------------------------------

    void default_camera() {
        constexpr float kInf = std::numeric_limits<float>::infinity();
        Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
        for (const Mesh& m : scene.meshes)
            for (const Vec3& p : m.positions)
                for (size_t c = 0; c < 3; ++c) {
                    lo[c] = std::min(lo[c], p[c]);
                    hi[c] = std::max(hi[c], p[c]);
                }
        const Vec3 centre{0.5f * (lo[0] + hi[0]), 0.5f * (lo[1] + hi[1]), 0.5f * (lo[2] + hi[2])};
        float r = 0.5f * length(Vec3{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
        if (!(r > 1e-6f) || !std::isfinite(r)) r = 1.0f;
        Camera c; // looks down -Z, aspect from the image
        // The bounding sphere fits inside the vertical field of view (and the horizontal
        // one, for images at least as wide as tall) from this distance.
        const float d = r / std::sin(0.5f * c.yfov);
        c.znear = 0.5f * (d - r);
        c.zfar = 2.0f * (d + r);
        c.world_from_camera = identity();
        c.world_from_camera[12] = centre[0];
        c.world_from_camera[13] = centre[1];
        c.world_from_camera[14] = centre[2] + d;
        scene.camera = c;
        warn("no perspective camera in the scene: a default camera frames its bounding box");
    }

    void default_light() {
        Light l;
        l.type = Light::Type::Directional;
        l.intensity = kDefaultLightLux;
        l.direction = normalize(transform_direction(scene.camera.world_from_camera,
                                                    normalize(kDefaultLightDirectionCamera)));
        scene.lights.push_back(l);
        warn("no KHR_lights_punctual lights: a default directional light is used");
    }

    void run() {
        load_file();
        for (const std::string& line : [&] {
                 std::vector<std::string> v;
                 std::istringstream in(tinygltf_warnings);
                 for (std::string s; std::getline(in, s);)
                     if (!s.empty()) v.push_back("tinygltf: " + s);
                 return v;
             }())
            warn(line);
        for (const std::string& e : model.extensionsUsed)
            if (std::find_if(std::begin(kSupportedExtensions), std::end(kSupportedExtensions),
                             [&](const char* s) { return e == s; }) ==
                std::end(kSupportedExtensions))
                warn("extension " + e + " is not supported; ignored");
        if (!model.animations.empty() && !animation)
            warn("animations ignored (a sequence, --frames, plays them)");
        if (animation) read_channels();

        if (model.scenes.empty()) fail("scenes", "the file has no scene (nothing to render)");
        size_t si = 0;
        if (model.defaultScene >= 0) {
            if (size_t(model.defaultScene) >= model.scenes.size())
                fail("scene", "scene " + std::to_string(model.defaultScene) + " out of range (" +
                                  str(model.scenes.size()) + " scenes)");
            si = size_t(model.defaultScene);
        }
        scene.name = model.scenes[si].name.empty() ? std::filesystem::path(path).stem().string()
                                                   : model.scenes[si].name;
        traverse(si);
        if (animation) finish_animation();
        if (scene.meshes.empty())
            fail(item("scenes", si), "no meshes with triangles (nothing to render)");
        if (!have_camera) default_camera();
        if (scene.lights.empty()) default_light();
    }
};

} // namespace

Scene load_gltf(const std::string& path, Animation* animation) {
    Loader l;
    l.path = path;
    l.animation = animation;
    if (animation) *animation = Animation();
    try {
        l.run();
    } catch (const Error&) {
        throw;
    } catch (const std::bad_alloc&) {
        fail_input(path + ": out of memory while loading");
    } catch (const std::exception& e) {
        fail_input(path + ": " + e.what());
    }
    return std::move(l.scene);
}

} // namespace ag::scene
