#pragma once
// GLSL shaders compiled at run time with the glslang library. The sources are those of
// shaders/ built into the library (engine/shipped), or, with a shader directory given (or
// AFTERGLOW_SHADER_DIR set), the files of that directory. `#include "x.glsl"` resolves
// against include/ of the same place. SPIR-V is cached on disk by a hash of the source, the
// defines, every include file and the glslang version; each file carries that key and a
// hash of its SPIR-V, and one that fails either (cut, damaged, another shader's) is
// compiled again and rewritten. Before either cache, the SPIR-V built into the library at
// build time (engine/vk/embedded_spirv.h) is looked up by the same key.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace ag::vk {

// Where SPIR-V may come from besides the memory and disk caches.
struct ShaderSources {
    bool embedded = true; // the table built into the library (engine/vk/embedded_spirv.h)
    bool runtime = true;  // glslang at run time; off, a module not found is an ag::Error
};

class ShaderCompiler {
  public:
    // shader_dir: AFTERGLOW_SHADER_DIR, else empty: the shaders built into the library.
    // cache_dir: AFTERGLOW_SHADER_CACHE, else $XDG_CACHE_HOME or ~/.cache /afterglow/shaders;
    // an empty string disables the disk cache. sources: AFTERGLOW_SPIRV = "embedded" (no
    // glslang), "runtime" (ignore the built-in table), else both; another value is an
    // ag::Error (Config) naming the variable.
    ShaderCompiler();
    ShaderCompiler(std::string shader_dir, std::string cache_dir, ShaderSources sources = {});

    // Throws ag::Error (Runtime) with glslang's log, naming the file, when compilation fails.
    // fresh: ignore the memory and disk caches, compile, and rewrite the cache file (after
    // a driver refused a cached module).
    std::vector<uint32_t> compile(const std::string& file, const std::vector<std::string>& defines,
                                  bool fresh = false);
    // GLSL given directly (e.g. generated); `name` names it in messages and its extension
    // (.vert, .frag, else compute) gives the stage. Cached like a file.
    std::vector<uint32_t> compile_source(const std::string& name, const std::string& glsl,
                                         const std::vector<std::string>& defines,
                                         bool fresh = false);

    // Empty when the shaders come from the library.
    const std::string& shader_dir() const { return shader_dir_; }
    size_t disk_hits() const { return disk_hits_; }
    size_t embedded_hits() const { return embedded_hits_; }
    size_t compiles() const { return compiles_; }
    // Disk lookups that found no usable file (absent, or rejected by a check).
    size_t disk_misses() const { return disk_misses_; }
    // Every module this compiler holds, by cache key (what samples/spirv_table embeds).
    std::map<uint64_t, std::vector<uint32_t>> modules() const;

  private:
    std::string shader_dir_, cache_dir_;
    ShaderSources sources_;
    uint64_t include_hash_ = 0;
    std::map<uint64_t, std::vector<uint32_t>> memory_;
    mutable std::mutex mutex_;
    size_t disk_hits_ = 0, embedded_hits_ = 0, compiles_ = 0, disk_misses_ = 0;
};

} // namespace ag::vk
