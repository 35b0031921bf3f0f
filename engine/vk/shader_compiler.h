#pragma once
// GLSL shaders compiled at run time with the glslang library. The sources are those of
// shaders/ built into the library (engine/shipped), or, with a shader directory given (or
// AFTERGLOW_SHADER_DIR set), the files of that directory. `#include "x.glsl"` resolves
// against include/ of the same place. SPIR-V is cached on disk by a hash of the source, the
// defines, every include file and the glslang version; each file carries that key and a
// hash of its SPIR-V, and one that fails either (cut, damaged, another shader's) is
// compiled again and rewritten.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace ag::vk {

class ShaderCompiler {
  public:
    // shader_dir: AFTERGLOW_SHADER_DIR, else empty: the shaders built into the library.
    // cache_dir: AFTERGLOW_SHADER_CACHE, else $XDG_CACHE_HOME or ~/.cache /afterglow/shaders;
    // an empty string disables the disk cache.
    ShaderCompiler();
    ShaderCompiler(std::string shader_dir, std::string cache_dir);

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
    size_t compiles() const { return compiles_; }
    // Disk lookups that found no usable file (absent, or rejected by a check).
    size_t disk_misses() const { return disk_misses_; }

  private:
    std::string shader_dir_, cache_dir_;
    uint64_t include_hash_ = 0;
    std::map<std::string, std::vector<uint32_t>> memory_;
    std::mutex mutex_;
    size_t disk_hits_ = 0, compiles_ = 0, disk_misses_ = 0;
};

} // namespace ag::vk
