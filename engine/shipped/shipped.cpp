#include "engine/shipped/shipped.h"

#include "engine/base/error.h"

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

} // namespace ag::shipped
