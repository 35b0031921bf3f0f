#include "engine/scene/gltf_check.h"

#include "engine/base/echo.h"
#include "engine/base/json_depth.h"
#include "engine/base/json_messages.h"
#include "engine/base/error.h"

#include <algorithm>
#include <initializer_list>

namespace ag::scene {

void check_gltf_depth(std::string_view text, const std::string& path) {
    const size_t at = config::first_too_deep(text, kMaxGltfDepth);
    if (at != std::string_view::npos)
        fail_input(config::echo(path) + ":" + config::line_column(std::string(text), at) +
                   ": JSON nested deeper than " + std::to_string(kMaxGltfDepth) + " levels");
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
            } else if (k != "name" && k != "extras" && k != "extensions") {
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

} // namespace

void check_gltf_fields(const nlohmann::json& root, const std::string& path,
                       std::vector<std::string>& warnings) {
    Checker{path, warnings}.run(root);
}

} // namespace ag::scene
