#pragma once
// GLSL compute shaders from shaders/, compiled at run time with the glslang library.
// `#include "x.glsl"` resolves against shaders/include/. SPIR-V is cached on disk by a
// hash of the source, the defines, every include file and the glslang version.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace ag::vk {

class ShaderCompiler {
  public:
    // shader_dir: AFTERGLOW_SHADER_DIR, else the source tree's shaders/.
    // cache_dir: AFTERGLOW_SHADER_CACHE, else $XDG_CACHE_HOME or ~/.cache /afterglow/shaders;
    // an empty string disables the disk cache.
    ShaderCompiler();
    ShaderCompiler(std::string shader_dir, std::string cache_dir);

    // Throws ag::Error (Runtime) with glslang's log, naming the file, when compilation fails.
    std::vector<uint32_t> compile(const std::string& file, const std::vector<std::string>& defines);
    // The same for GLSL made at run time (the compiler's fused kernels); `name` picks the
    // stage by its extension and names it in messages.
    std::vector<uint32_t> compile_source(const std::string& name, const std::string& source,
                                         const std::vector<std::string>& defines);

    const std::string& shader_dir() const { return shader_dir_; }
    size_t disk_hits() const { return disk_hits_; }
    size_t compiles() const { return compiles_; }

  private:
    std::string shader_dir_, cache_dir_;
    uint64_t include_hash_ = 0;
    std::map<std::string, std::vector<uint32_t>> memory_;
    std::mutex mutex_;
    size_t disk_hits_ = 0, compiles_ = 0;
};

} // namespace ag::vk
