#pragma once
// What ships inside the library: the GLSL sources of shaders/ (compiled at run time, SPIR-V
// cached on disk) and the graph configs of graph-configs/, embedded at build time by
// cmake/embed_files.cmake. A built, installed or moved program reads neither source directory.
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace ag::shipped {

struct File {
    const char* name;      // relative to its directory: "bloom_down.comp", "include/color.glsl"
    std::string_view text; // the file's bytes
};

std::span<const File> shaders();
std::span<const File> configs();

// The file of that name, if it ships.
std::optional<std::string_view> shader(std::string_view name);
std::optional<std::string_view> config_text(std::string_view name);

// Parsed shipped configs, shipped::load_config, live a layer up: engine/config/shipped_config.h.

} // namespace ag::shipped
