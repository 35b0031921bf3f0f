#include "engine/vk/shader_compiler.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/io/atomic_file.h"
#include "engine/shipped/shipped.h"
#include "engine/vk/embedded_spirv.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>
#include <glslang/build_info.h>
#include <optional>
#include <sstream>
#include <unistd.h>

namespace fs = std::filesystem;

namespace ag::vk {

namespace {

uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

bool read_text(const fs::path& p, std::string& out) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return false;
    std::ostringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

// Source text of `name` (relative to the shader directory): from disk when a directory is
// given, else from the shaders built into the library.
bool read_shader(const std::string& dir, const std::string& name, std::string& out) {
    if (!dir.empty()) return read_text(fs::path(dir) / name, out);
    const auto text = shipped::shader(name);
    if (!text) return false;
    out.assign(text->begin(), text->end());
    return true;
}

std::string shader_location(const std::string& dir, const std::string& name) {
    return dir.empty() ? "afterglow:shaders/" + name : (fs::path(dir) / name).string();
}

class Includer : public glslang::TShader::Includer {
  public:
    explicit Includer(std::string dir) : dir_(std::move(dir)) {}
    IncludeResult* includeLocal(const char* header, const char*, size_t) override {
        return load(header);
    }
    IncludeResult* includeSystem(const char* header, const char*, size_t) override {
        return load(header);
    }
    void releaseInclude(IncludeResult* r) override {
        if (!r) return;
        delete static_cast<std::string*>(r->userData);
        delete r;
    }

  private:
    IncludeResult* load(const char* header) {
        auto* text = new std::string;
        const std::string name = std::string("include/") + header;
        if (!read_shader(dir_, name, *text)) {
            delete text;
            return nullptr;
        }
        return new IncludeResult(shader_location(dir_, name), text->data(), text->size(), text);
    }
    std::string dir_;
};

// Part of the cache key: SPIR-V cached for another target must not be reused.
const char* const kTargetDescription = " vulkan1.3 spirv1.5 glsl460";

struct GlslangProcess {
    GlslangProcess() { glslang::InitializeProcess(); }
    ~GlslangProcess() { glslang::FinalizeProcess(); }
};

std::string default_cache_dir() {
    if (const char* c = std::getenv("AFTERGLOW_SHADER_CACHE")) return c;
    if (const char* x = std::getenv("XDG_CACHE_HOME")) return std::string(x) + "/afterglow/shaders";
    if (const char* h = std::getenv("HOME")) return std::string(h) + "/.cache/afterglow/shaders";
    return "";
}

// A cache file is this header, then the SPIR-V words. `key` is the hash the file is named
// by (source, defines, includes, compiler identity): a file copied from another shader has
// another key. `spirv_hash` covers the words, so a cut, zeroed or flipped file is caught
// before a driver sees it (lavapipe crashes on some truncated modules).
struct CacheHeader {
    char magic[8];
    uint64_t key, spirv_hash, words;
};
constexpr char kCacheMagic[8] = {'A', 'G', 'S', 'P', 'V', '\0', '\0', '\2'};
// Far above any shader here (the largest is ~60 KiB); a bigger file is not read at all.
constexpr uint64_t kMaxCachedBytes = 16u << 20;

uint64_t hash_words(const std::vector<uint32_t>& w) {
    return fnv1a(std::string(reinterpret_cast<const char*>(w.data()), w.size() * 4));
}

// The cached SPIR-V of `key`, or nullopt when the file is absent or fails any check.
std::optional<std::vector<uint32_t>> read_cached(const fs::path& path, uint64_t key) {
    std::error_code ec;
    const uintmax_t size = fs::file_size(path, ec);
    if (ec || size < sizeof(CacheHeader) + 20 || size > kMaxCachedBytes) return std::nullopt;
    std::ifstream in(path, std::ios::binary);
    CacheHeader h{};
    if (!in.read(reinterpret_cast<char*>(&h), sizeof h)) return std::nullopt;
    // The word count is checked by division: a damaged count times 4 could wrap to the size.
    if (std::memcmp(h.magic, kCacheMagic, sizeof h.magic) != 0 || h.key != key ||
        (size - sizeof h) % 4 != 0 || h.words != (size - sizeof h) / 4)
        return std::nullopt;
    std::vector<uint32_t> spirv(h.words);
    if (!in.read(reinterpret_cast<char*>(spirv.data()), std::streamsize(h.words * 4)) ||
        hash_words(spirv) != h.spirv_hash || spirv[0] != 0x07230203u)
        return std::nullopt;
    return spirv;
}

// Best effort (a cache that cannot be written only costs a recompile), but only a checked,
// complete, synced file is renamed into place: a full disk leaves the old file or none.
void write_cached(const fs::path& path, uint64_t key, const std::vector<uint32_t>& spirv) {
    CacheHeader h{};
    std::memcpy(h.magic, kCacheMagic, sizeof h.magic);
    h.key = key;
    h.spirv_hash = hash_words(spirv);
    h.words = spirv.size();
    std::string bytes(reinterpret_cast<const char*>(&h), sizeof h);
    bytes.append(reinterpret_cast<const char*>(spirv.data()), spirv.size() * 4);
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    try {
        write_file_atomic(path.string(), bytes.data(), bytes.size(), true);
    } catch (const Error&) {
    }
}

std::string default_shader_dir() {
    if (const char* d = std::getenv("AFTERGLOW_SHADER_DIR")) return d;
    return "";
}

ShaderSources default_sources() {
    const char* v = std::getenv("AFTERGLOW_SPIRV");
    const std::string s = v ? v : "";
    if (s.empty() || s == "any") return {};
    if (s == "embedded") return {.embedded = true, .runtime = false};
    if (s == "runtime") return {.embedded = false, .runtime = true};
    fail_config("AFTERGLOW_SPIRV: expected embedded, runtime or any, got '" + config::echo(s) +
                "'");
}

} // namespace

ShaderCompiler::ShaderCompiler()
    : ShaderCompiler(default_shader_dir(), default_cache_dir(), default_sources()) {}

ShaderCompiler::ShaderCompiler(std::string shader_dir, std::string cache_dir, ShaderSources sources)
    : shader_dir_(std::move(shader_dir)), cache_dir_(std::move(cache_dir)), sources_(sources) {
    static GlslangProcess process;
    // Any include may be used by any shader: hash them all (a handful of small files).
    std::vector<std::pair<std::string, std::string>> includes; // name, text
    if (shader_dir_.empty()) {
        for (const shipped::File& f : shipped::shaders())
            if (std::string_view(f.name).starts_with("include/"))
                includes.emplace_back(std::string(f.name).substr(8), std::string(f.text));
    } else {
        std::error_code ec;
        for (auto& e : fs::directory_iterator(fs::path(shader_dir_) / "include", ec)) {
            std::string text;
            read_text(e.path(), text);
            includes.emplace_back(e.path().filename().string(), std::move(text));
        }
    }
    std::sort(includes.begin(), includes.end());
    include_hash_ = fnv1a("glslang " + std::to_string(GLSLANG_VERSION_MAJOR) + "." +
                          std::to_string(GLSLANG_VERSION_MINOR) + "." +
                          std::to_string(GLSLANG_VERSION_PATCH) + kTargetDescription);
    for (auto& [name, text] : includes)
        include_hash_ = fnv1a(name + "\n" + text, include_hash_);
}

std::vector<uint32_t> ShaderCompiler::compile(const std::string& file,
                                              const std::vector<std::string>& defines, bool fresh) {
    std::string source;
    if (!read_shader(shader_dir_, file, source))
        fail_runtime("shader " + shader_location(shader_dir_, file) + " cannot be read");
    return compile_source(file, source, defines, fresh);
}

std::vector<uint32_t> ShaderCompiler::compile_source(const std::string& file,
                                                     const std::string& source,
                                                     const std::vector<std::string>& defines,
                                                     bool fresh) {
    const std::string location = shader_location(shader_dir_, file);
    std::string preamble;
    for (const std::string& d : defines) {
        const size_t eq = d.find('=');
        preamble += "#define " +
                    (eq == std::string::npos ? d : d.substr(0, eq) + " " + d.substr(eq + 1)) + "\n";
    }
    const uint64_t key = fnv1a(file + "\n" + preamble + "\n" + source, include_hash_);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(key));
    const std::string key_text = hex;

    std::lock_guard lock(mutex_);
    if (fresh)
        memory_.erase(key);
    else if (auto it = memory_.find(key); it != memory_.end())
        return it->second;
    // A fresh compile skips the built-in table too: the driver may have refused its module.
    if (sources_.embedded && !fresh)
        if (const embedded::Module* m = embedded::find(key)) {
            ++embedded_hits_;
            return memory_[key] = std::vector<uint32_t>(m->words, m->words + m->count);
        }

    const fs::path cached =
        cache_dir_.empty() ? fs::path() : fs::path(cache_dir_) / (key_text + ".spv");
    if (!cache_dir_.empty() && !fresh) {
        if (std::optional<std::vector<uint32_t>> spirv = read_cached(cached, key)) {
            ++disk_hits_;
            return memory_[key] = std::move(*spirv);
        }
        ++disk_misses_; // absent or damaged: compiled again below and rewritten
    }
    if (!sources_.runtime)
        fail_runtime("shader " + location + " (key " + key_text +
                     ") is not built into the library and runtime compilation is off "
                     "(AFTERGLOW_SPIRV=embedded)");

    // The stage follows the file name: .vert, .frag, else compute.
    const std::string ext = fs::path(file).extension().string();
    const EShLanguage stage = ext == ".vert"   ? EShLangVertex
                              : ext == ".frag" ? EShLangFragment
                                               : EShLangCompute;
    glslang::TShader shader(stage);
    const char* text = source.c_str();
    const char* name = location.c_str();
    shader.setStringsWithLengthsAndNames(&text, nullptr, &name, 1);
    shader.setPreamble(preamble.c_str());
    shader.setEnvInput(glslang::EShSourceGlsl, stage, glslang::EShClientVulkan, 100);
    shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_3);
    shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
    Includer includer(shader_dir_);
    const auto messages = static_cast<EShMessages>(EShMsgSpvRules | EShMsgVulkanRules);
    if (!shader.parse(GetDefaultResources(), 460, false, messages, includer))
        fail_runtime("shader " + location + " does not compile:\n" + shader.getInfoLog());
    glslang::TProgram program;
    program.addShader(&shader);
    if (!program.link(messages))
        fail_runtime("shader " + location + " does not link:\n" + program.getInfoLog());
    std::vector<uint32_t> spirv;
    glslang::SpvOptions options;
    options.validate = false;
    glslang::GlslangToSpv(*program.getIntermediate(stage), spirv, &options);
    ++compiles_;

    if (!cache_dir_.empty()) write_cached(cached, key, spirv);
    return memory_[key] = spirv;
}

std::map<uint64_t, std::vector<uint32_t>> ShaderCompiler::modules() const {
    std::lock_guard lock(mutex_);
    return memory_;
}

} // namespace ag::vk
