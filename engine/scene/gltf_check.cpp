#include "engine/scene/gltf_check.h"

#include "engine/base/echo.h"
#include "engine/base/json_depth.h"
#include "engine/base/json_messages.h"
#include "engine/base/error.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace ag::scene {

void check_gltf_text(std::string_view text, const std::string& path) {
    const size_t at = config::first_too_deep(text, kMaxGltfDepth);
    if (at != std::string_view::npos)
        fail_input(config::echo(path) + ":" + config::line_column(std::string(text), at) +
                   ": JSON nested deeper than " + std::to_string(kMaxGltfDepth) + " levels");
    if (const config::DuplicateKey d = config::first_duplicate_key(text);
        d.at != std::string_view::npos)
        fail_input(config::echo(path) + ":" + config::duplicate_key_message(std::string(text), d));
}

namespace {

using nlohmann::json;

enum class Kind { Object, Array, Index, Integer, Number, String, Bool };

const char* kind_text(Kind k) {
    switch (k) {
    case Kind::Object:
        return "an object";
    case Kind::Array:
        return "an array";
    case Kind::Index:
        return "an index (an integer >= 0)";
    case Kind::Integer:
        return "an integer";
    case Kind::Number:
        return "a number";
    case Kind::String:
        return "a string";
    case Kind::Bool:
        return "a boolean";
    }
    return "";
}

std::string pointer_key(const std::string& key) {
    std::string s;
    for (char c : key)
        s += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return s;
}

struct Checker {
    const std::string& path;
    std::vector<std::string>& warnings;

    [[noreturn]] void fail(const std::string& ptr, const std::string& what) const {
        fail_input(config::echo(path) + ": " + config::echo(ptr) + ": " + what);
    }

    bool is(const json& j, Kind k) const {
        switch (k) {
        case Kind::Object:
            return j.is_object();
        case Kind::Array:
            return j.is_array();
        case Kind::Index:
            return (j.is_number_integer() || j.is_number_unsigned()) && j.get<int64_t>() >= 0 &&
                   j.get<int64_t>() <= 0x7fffffff;
        case Kind::Integer:
            return j.is_number_integer() || j.is_number_unsigned();
        case Kind::Number:
            return j.is_number();
        case Kind::String:
            return j.is_string();
        case Kind::Bool:
            return j.is_boolean();
        }
        return false;
    }

    void need(const json& j, const std::string& ptr, Kind k) const {
        if (is(j, k)) return;
        std::string got = config::type_of(j);
        if (j.is_number() || j.is_string())
            got += " (" + config::echo(j.dump(-1, ' ', false, json::error_handler_t::replace), 40) +
                   ")";
        fail(ptr, std::string("expected ") + kind_text(k) + ", got " + got);
    }

    // An object's fields: each named one, when present, has its kind; others are warned
    // about (name, extras and extensions are always allowed).
    struct Field {
        const char* key;
        Kind kind;
    };
    void fields(const json& obj, const std::string& ptr, std::initializer_list<Field> known) const {
        need(obj, ptr, Kind::Object);
        for (const auto& item : obj.items()) {
            // Named copies, not a structured binding: clang 14 cannot capture one in a lambda.
            const std::string& k = item.key();
            const json& v = item.value();
            const std::string p = ptr + "/" + pointer_key(k);
            const auto it = std::find_if(known.begin(), known.end(),
                                         [&](const Field& f) { return k == f.key; });
            if (it != known.end()) {
                need(v, p, it->kind);
            } else if (k == "name") {
                need(v, p, Kind::String);
            } else if (k != "extras" && k != "extensions") {
                warnings.push_back(p + ": unknown field, ignored");
            }
        }
    }

    // obj[key], when present, is an array of n numbers (n = 0: any length) / of indices.
    void numbers(const json& obj, const std::string& ptr, const char* key, size_t n) const {
        if (!obj.contains(key)) return;
        const json& a = obj[key];
        const std::string p = ptr + "/" + key;
        need(a, p, Kind::Array);
        if (n && a.size() != n)
            fail(p, "expected " + std::to_string(n) + " numbers, got " + std::to_string(a.size()));
        for (size_t i = 0; i < a.size(); ++i)
            need(a[i], p + "/" + std::to_string(i), Kind::Number);
    }
    void indices(const json& obj, const std::string& ptr, const char* key) const {
        if (!obj.contains(key)) return;
        const std::string p = ptr + "/" + key;
        need(obj[key], p, Kind::Array);
        for (size_t i = 0; i < obj[key].size(); ++i)
            need(obj[key][i], p + "/" + std::to_string(i), Kind::Index);
    }
    template <class F> void each(const json& root, const char* key, F&& check) const {
        if (!root.contains(key)) return;
        const std::string p = std::string("/") + key;
        need(root[key], p, Kind::Array);
        for (size_t i = 0; i < root[key].size(); ++i)
            check(root[key][i], p + "/" + std::to_string(i));
    }
    void texture_info(const json& m, const std::string& ptr, const char* key) const {
        if (!m.contains(key)) return;
        const std::string p = ptr + "/" + key;
        fields(m[key], p,
               {{"index", Kind::Index},
                {"texCoord", Kind::Index},
                {"scale", Kind::Number},
                {"strength", Kind::Number}});
        if (!m[key].contains("index")) fail(p + "/index", "missing (a texture needs an index)");
        if (m[key].contains("extensions") && m[key]["extensions"].is_object() &&
            m[key]["extensions"].contains("KHR_texture_transform")) {
            const json& t = m[key]["extensions"]["KHR_texture_transform"];
            const std::string pt = p + "/extensions/KHR_texture_transform";
            fields(t, pt,
                   {{"offset", Kind::Array},
                    {"rotation", Kind::Number},
                    {"scale", Kind::Array},
                    {"texCoord", Kind::Index}});
            numbers(t, pt, "offset", 2);
            numbers(t, pt, "scale", 2);
        }
    }

    void run(const json& root) const {
        if (!root.is_object()) fail("/", "expected an object, got " + config::type_of(root));
        fields(root, "",
               {{"asset", Kind::Object},
                {"scene", Kind::Index},
                {"scenes", Kind::Array},
                {"nodes", Kind::Array},
                {"meshes", Kind::Array},
                {"materials", Kind::Array},
                {"textures", Kind::Array},
                {"images", Kind::Array},
                {"samplers", Kind::Array},
                {"accessors", Kind::Array},
                {"bufferViews", Kind::Array},
                {"buffers", Kind::Array},
                {"cameras", Kind::Array},
                {"animations", Kind::Array},
                {"skins", Kind::Array},
                {"extensionsUsed", Kind::Array},
                {"extensionsRequired", Kind::Array}});
        each(root, "scenes", [&](const json& s, const std::string& p) {
            fields(s, p, {{"nodes", Kind::Array}});
            indices(s, p, "nodes");
        });
        each(root, "nodes", [&](const json& n, const std::string& p) {
            fields(n, p,
                   {{"children", Kind::Array},
                    {"mesh", Kind::Index},
                    {"camera", Kind::Index},
                    {"skin", Kind::Index},
                    {"matrix", Kind::Array},
                    {"translation", Kind::Array},
                    {"rotation", Kind::Array},
                    {"scale", Kind::Array},
                    {"weights", Kind::Array}});
            indices(n, p, "children");
            numbers(n, p, "matrix", 16);
            numbers(n, p, "translation", 3);
            numbers(n, p, "rotation", 4);
            numbers(n, p, "scale", 3);
        });
        each(root, "meshes", [&](const json& m, const std::string& p) {
            fields(m, p, {{"primitives", Kind::Array}, {"weights", Kind::Array}});
            each(m, "primitives", [&](const json& pr, const std::string& pp0) {
                const std::string pp = p + pp0;
                fields(pr, pp,
                       {{"attributes", Kind::Object},
                        {"indices", Kind::Index},
                        {"material", Kind::Index},
                        {"mode", Kind::Integer},
                        {"targets", Kind::Array}});
                if (pr.contains("attributes"))
                    for (auto& [k, v] : pr["attributes"].items())
                        need(v, pp + "/attributes/" + pointer_key(k), Kind::Index);
            });
        });
        each(root, "materials", [&](const json& m, const std::string& p) {
            fields(m, p,
                   {{"pbrMetallicRoughness", Kind::Object},
                    {"normalTexture", Kind::Object},
                    {"occlusionTexture", Kind::Object},
                    {"emissiveTexture", Kind::Object},
                    {"emissiveFactor", Kind::Array},
                    {"alphaMode", Kind::String},
                    {"alphaCutoff", Kind::Number},
                    {"doubleSided", Kind::Bool}});
            numbers(m, p, "emissiveFactor", 3);
            for (const char* t : {"normalTexture", "occlusionTexture", "emissiveTexture"})
                texture_info(m, p, t);
            if (m.contains("pbrMetallicRoughness")) {
                const json& pbr = m["pbrMetallicRoughness"];
                const std::string pp = p + "/pbrMetallicRoughness";
                fields(pbr, pp,
                       {{"baseColorFactor", Kind::Array},
                        {"metallicFactor", Kind::Number},
                        {"roughnessFactor", Kind::Number},
                        {"baseColorTexture", Kind::Object},
                        {"metallicRoughnessTexture", Kind::Object}});
                numbers(pbr, pp, "baseColorFactor", 4);
                texture_info(pbr, pp, "baseColorTexture");
                texture_info(pbr, pp, "metallicRoughnessTexture");
            }
            if (m.contains("extensions") && m["extensions"].is_object() &&
                m["extensions"].contains("KHR_materials_emissive_strength")) {
                const std::string pp = p + "/extensions/KHR_materials_emissive_strength";
                fields(m["extensions"]["KHR_materials_emissive_strength"], pp,
                       {{"emissiveStrength", Kind::Number}});
            }
        });
        each(root, "textures", [&](const json& t, const std::string& p) {
            fields(t, p, {{"source", Kind::Index}, {"sampler", Kind::Index}});
        });
        each(root, "images", [&](const json& t, const std::string& p) {
            fields(
                t, p,
                {{"uri", Kind::String}, {"bufferView", Kind::Index}, {"mimeType", Kind::String}});
        });
        each(root, "samplers", [&](const json& t, const std::string& p) {
            fields(t, p,
                   {{"magFilter", Kind::Integer},
                    {"minFilter", Kind::Integer},
                    {"wrapS", Kind::Integer},
                    {"wrapT", Kind::Integer}});
        });
        each(root, "accessors", [&](const json& a, const std::string& p) {
            fields(a, p,
                   {{"bufferView", Kind::Index},
                    {"byteOffset", Kind::Index},
                    {"componentType", Kind::Integer},
                    {"normalized", Kind::Bool},
                    {"count", Kind::Index},
                    {"type", Kind::String},
                    {"max", Kind::Array},
                    {"min", Kind::Array},
                    {"sparse", Kind::Object}});
            numbers(a, p, "max", 0);
            numbers(a, p, "min", 0);
        });
        each(root, "bufferViews", [&](const json& v, const std::string& p) {
            fields(v, p,
                   {{"buffer", Kind::Index},
                    {"byteOffset", Kind::Index},
                    {"byteLength", Kind::Index},
                    {"byteStride", Kind::Index},
                    {"target", Kind::Integer}});
        });
        each(root, "buffers", [&](const json& b, const std::string& p) {
            fields(b, p, {{"uri", Kind::String}, {"byteLength", Kind::Index}});
        });
        each(root, "cameras", [&](const json& c, const std::string& p) {
            fields(c, p,
                   {{"type", Kind::String},
                    {"perspective", Kind::Object},
                    {"orthographic", Kind::Object}});
            if (c.contains("perspective"))
                fields(c["perspective"], p + "/perspective",
                       {{"yfov", Kind::Number},
                        {"znear", Kind::Number},
                        {"zfar", Kind::Number},
                        {"aspectRatio", Kind::Number}});
            // tinygltf reads an absent aspectRatio as 0: a written 0 would pass unseen.
            if (c.contains("perspective") && c["perspective"].contains("aspectRatio")) {
                const double r = c["perspective"]["aspectRatio"].get<double>();
                if (!(r > 0) || !std::isfinite(r))
                    fail(p + "/perspective/aspectRatio",
                         config::number_text(r) + " must be > 0 (or absent: the image's)");
            }
        });
        each(root, "animations", [&](const json& a, const std::string& p) {
            fields(a, p, {{"channels", Kind::Array}, {"samplers", Kind::Array}});
            each(a, "channels", [&](const json& c, const std::string& cp0) {
                const std::string cp = p + cp0;
                fields(c, cp, {{"sampler", Kind::Index}, {"target", Kind::Object}});
                if (c.contains("target"))
                    fields(c["target"], cp + "/target",
                           {{"node", Kind::Index}, {"path", Kind::String}});
            });
            each(a, "samplers", [&](const json& s, const std::string& sp0) {
                fields(s, p + sp0,
                       {{"input", Kind::Index},
                        {"output", Kind::Index},
                        {"interpolation", Kind::String}});
            });
        });
        if (root.contains("extensions") && root["extensions"].is_object() &&
            root["extensions"].contains("KHR_lights_punctual")) {
            const std::string p = "/extensions/KHR_lights_punctual";
            const json& e = root["extensions"]["KHR_lights_punctual"];
            fields(e, p, {{"lights", Kind::Array}});
            each(e, "lights", [&](const json& l, const std::string& lp0) {
                const std::string lp = p + lp0;
                fields(l, lp,
                       {{"type", Kind::String},
                        {"color", Kind::Array},
                        {"intensity", Kind::Number},
                        {"range", Kind::Number},
                        {"spot", Kind::Object}});
                numbers(l, lp, "color", 3);
            });
        }
    }
};

// ---- sizes ------------------------------------------------------------------------------

uint64_t get(const json& obj, const char* key, uint64_t absent) {
    return obj.contains(key) ? obj[key].get<uint64_t>() : absent; // kinds checked: >= 0
}

uint64_t element_bytes(const json& accessor) {
    static const std::pair<const char*, uint64_t> types[] = {
        {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
        {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
    uint64_t n = 0, size = 0;
    if (accessor.contains("type"))
        for (const auto& [name, c] : types)
            if (accessor["type"] == name) n = c;
    switch (get(accessor, "componentType", 0)) {
    case 5120: // BYTE
    case 5121: // UNSIGNED_BYTE
        size = 1;
        break;
    case 5122: // SHORT
    case 5123: // UNSIGNED_SHORT
        size = 2;
        break;
    case 5125: // UNSIGNED_INT
    case 5126: // FLOAT
        size = 4;
        break;
    }
    return n * size; // 0: unknown, for the loader to report
}

struct Sizes {
    const json& root;
    const std::string& path;

    [[noreturn]] void fail(const std::string& ptr, const std::string& what) const {
        fail_input(config::echo(path) + ": " + ptr + ": " + what);
    }
    const json& array(const char* key) const {
        static const json empty = json::array();
        return root.contains(key) ? root[key] : empty;
    }
    // Accessor i's count, or 0 when there is no such accessor (the loader says so).
    uint64_t count(const json& index) const {
        const json& a = array("accessors");
        return index.is_number() && index.get<uint64_t>() < a.size()
                   ? get(a[index.get<size_t>()], "count", 0)
                   : 0;
    }

    void buffers_and_views(const std::vector<uint64_t>& buffer_bytes) const {
        const json& buffers = array("buffers");
        for (size_t i = 0; i < buffers.size() && i < buffer_bytes.size(); ++i)
            if (const uint64_t n = get(buffers[i], "byteLength", 0); n > buffer_bytes[i])
                fail("/buffers/" + std::to_string(i) + "/byteLength",
                     std::to_string(n) + " bytes claimed, but its data holds " +
                         std::to_string(buffer_bytes[i]));
        const json& views = array("bufferViews");
        for (size_t i = 0; i < views.size(); ++i) {
            const uint64_t b = get(views[i], "buffer", buffers.size());
            if (b >= buffers.size()) continue; // the loader names it
            const uint64_t off = get(views[i], "byteOffset", 0);
            const uint64_t len = get(views[i], "byteLength", 0);
            const uint64_t have = get(buffers[size_t(b)], "byteLength", 0);
            if (off + len > have)
                fail("/bufferViews/" + std::to_string(i),
                     "byteOffset " + std::to_string(off) + " + byteLength " + std::to_string(len) +
                         " runs past the end of /buffers/" + std::to_string(b) + " (" +
                         std::to_string(have) + " bytes)");
        }
    }

    void accessors() const {
        const json& views = array("bufferViews");
        const json& all = array("accessors");
        for (size_t i = 0; i < all.size(); ++i) {
            const json& a = all[i];
            const std::string p = "/accessors/" + std::to_string(i);
            const uint64_t n = get(a, "count", 0);
            if (!a.contains("bufferView")) {
                if (n > kMaxZeroAccessorCount)
                    fail(p + "/count", std::to_string(n) +
                                           " elements without a bufferView (zeros the file does "
                                           "not hold) is beyond the limit of " +
                                           std::to_string(kMaxZeroAccessorCount));
                continue;
            }
            const uint64_t v = get(a, "bufferView", 0), elem = element_bytes(a);
            if (v >= views.size() || elem == 0 || n == 0) continue; // the loader names these
            const uint64_t stride = get(views[size_t(v)], "byteStride", 0);
            const uint64_t step = stride ? stride : elem;
            const uint64_t off = get(a, "byteOffset", 0);
            const uint64_t need = off + step * (n - 1) + elem; // < 2^64: each term < 2^31
            const uint64_t len = get(views[size_t(v)], "byteLength", 0);
            if (need > len)
                fail(p + "/count", std::to_string(n) + " elements of " + std::to_string(elem) +
                                       " bytes (stride " + std::to_string(step) +
                                       ") from byteOffset " + std::to_string(off) + " need " +
                                       std::to_string(need) + " bytes, but /bufferViews/" +
                                       std::to_string(v) + " holds " + std::to_string(len));
        }
    }

    // The default scene's vertices and triangles as the loader will make them, each node
    // once (the loader refuses a node reached twice).
    void scene_totals(uint64_t file_bytes) const {
        const uint64_t max_vertices =
            std::min(kMaxSceneVertices, kFreeSceneVertices + kSceneVerticesPerByte * file_bytes);
        const json& scenes = array("scenes");
        const json& nodes = array("nodes");
        const json& meshes = array("meshes");
        const uint64_t si = get(root, "scene", 0);
        if (si >= scenes.size() || !scenes[size_t(si)].contains("nodes")) return;
        // A stack, filled back to front so nodes are counted in the file's order.
        std::vector<uint64_t> todo;
        const auto push = [&](const json& list) {
            for (auto it = list.rbegin(); it != list.rend(); ++it)
                todo.push_back(it->get<uint64_t>());
        };
        push(scenes[size_t(si)]["nodes"]);
        std::vector<char> seen(nodes.size(), 0);
        uint64_t vertices = 0, triangles = 0, instances = 0;
        while (!todo.empty()) {
            const uint64_t n = todo.back();
            todo.pop_back();
            if (n >= nodes.size() || seen[size_t(n)]) continue;
            seen[size_t(n)] = 1;
            const json& node = nodes[size_t(n)];
            if (node.contains("children")) push(node["children"]);
            const uint64_t m = get(node, "mesh", meshes.size());
            if (m >= meshes.size() || !meshes[size_t(m)].contains("primitives")) continue;
            ++instances;
            for (const json& prim : meshes[size_t(m)]["primitives"]) {
                if (!prim.contains("attributes")) continue;
                const json& attr = prim["attributes"];
                const uint64_t nv = attr.contains("POSITION") ? count(attr["POSITION"]) : 0;
                const uint64_t ni = prim.contains("indices") ? count(prim["indices"]) : nv;
                const uint64_t mode = get(prim, "mode", 4);
                const uint64_t t = mode == 4                ? ni / 3
                                   : mode == 5 || mode == 6 ? ni - (ni > 2 ? 2 : ni)
                                                            : 0;
                vertices += attr.contains("NORMAL") ? nv : 3 * t;
                triangles += t;
            }
            if (vertices > max_vertices || triangles > kMaxSceneTriangles)
                fail("/nodes/" + std::to_string(n) + "/mesh",
                     "drawing /meshes/" + std::to_string(m) + " here brings the scene to " +
                         std::to_string(vertices) + " vertices and " + std::to_string(triangles) +
                         " triangles (" + std::to_string(instances) +
                         " mesh instances), beyond the limit of " + std::to_string(max_vertices) +
                         " vertices and " + std::to_string(kMaxSceneTriangles) +
                         " triangles for a scene of " + std::to_string(file_bytes) +
                         " bytes (each node that draws a mesh counts it once)");
        }
    }
};

} // namespace

void check_gltf_version_and_extensions(const nlohmann::json& root, const std::string& path,
                                       const std::vector<std::string>& supported) {
    const auto fail = [&](const std::string& ptr, const std::string& what) {
        fail_input(config::echo(path) + ": " + ptr + ": " + what);
    };
    if (!root.is_object()) return; // check_gltf_fields says what it is
    // glTF 1.0 keeps its elements in objects keyed by id and may omit the asset.
    const bool has_asset = root.contains("asset") && root["asset"].is_object();
    const json* version =
        has_asset && root["asset"].contains("version") ? &root["asset"]["version"] : nullptr;
    if (version && version->is_string() && version->get<std::string>().rfind("2.", 0) != 0)
        fail("/asset/version", "glTF " + config::echo(version->get<std::string>(), 20) +
                                   " is not supported (only glTF 2.0)");
    if (!version && root.contains("accessors") && root["accessors"].is_object())
        fail("/asset", "glTF 1.0 is not supported (only glTF 2.0)");
    if (!root.contains("extensionsRequired") || !root["extensionsRequired"].is_array()) return;
    const json& req = root["extensionsRequired"];
    for (const json& name : req) {
        if (!name.is_string()) continue; // check_gltf_fields' message
        const std::string e = name.get<std::string>();
        if (std::find(supported.begin(), supported.end(), e) != supported.end()) continue;
        std::string all;
        for (const std::string& s : supported)
            all += (all.empty() ? "" : ", ") + s;
        fail("/extensionsRequired",
             "'" + config::echo(e, 80) + "' is not supported (supported: " + all + ")");
    }
}

void check_gltf_sizes(const nlohmann::json& root, const std::string& path,
                      const std::vector<uint64_t>& buffer_bytes, uint64_t file_bytes) {
    if (!root.is_object()) return;
    const Sizes s{root, path};
    s.buffers_and_views(buffer_bytes);
    s.accessors();
    s.scene_totals(file_bytes);
}

void check_gltf_fields(const nlohmann::json& root, const std::string& path,
                       std::vector<std::string>& warnings) {
    Checker{path, warnings}.run(root);
}

} // namespace ag::scene
