#include "engine/shipped/shipped.h"

#include "engine/error.h"

namespace ag::shipped {

namespace {

std::optional<std::string_view> find(std::span<const File> files, std::string_view name) {
    for (const File& f : files)
        if (name == f.name) return f.text;
    return std::nullopt;
}

} // namespace

std::optional<std::string_view> shader(std::string_view name) {
    return find(shaders(), name);
}

std::optional<std::string_view> config_text(std::string_view name) {
    return find(configs(), name);
}

config::GraphConfig load_config(const std::string& name) {
    const auto text = config_text(name);
    if (!text) {
        std::string names;
        for (const File& f : configs())
            names += std::string(names.empty() ? "" : ", ") + f.name;
        fail_config("no shipped graph config '" + name + "' (shipped: " + names + ")");
    }
    return config::parse(std::string(*text), "afterglow:graph-configs/" + name);
}

} // namespace ag::shipped
