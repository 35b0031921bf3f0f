// OpenColorIO's GPU shader description turned into the ocio node's compute kernel text
// (passes/ocio_backend.h, OcioShader). OCIO (github.com/AcademySoftwareFoundation/
// OpenColorIO, 2.1) writes a GLSL 4.0 function and lists the LUT textures it samples; the
// graph has no 1D/3D images, so each texture's texels go into one storage buffer and each
// `texture(<sampler>, c)` call becomes a call of a function that does what the sampler
// would (shaders/include/ocio_textures.glsl). Anything else in the text that needs binding
// (a uniform: OCIO's dynamic properties) leaves the shader path to the baked LUT.
#include "passes/ocio_shader.h"

#include <cstddef>
#include <string>

namespace ag::nodes {

namespace OCIO = OCIO_NAMESPACE;

namespace {

// The storage-buffer range every Vulkan device offers (maxStorageBufferRange >= 2^27).
constexpr size_t kMaxLutFloats = (size_t(1) << 27) / sizeof(float);

size_t replace_all(std::string& text, const std::string& from, const std::string& to) {
    size_t n = 0;
    for (size_t at = text.find(from); at != std::string::npos;
         at = text.find(from, at + to.size())) {
        text.replace(at, from.size(), to);
        ++n;
    }
    return n;
}

size_t count(const std::string& text, const std::string& word) {
    size_t n = 0;
    for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1))
        ++n;
    return n;
}

// Replaces `uniform <type> <sampler>;` and every `texture(<sampler>, ` in `text` by a
// call of `<sampler>_ag(`, whose definition goes to `defs`. False when the sampler is used
// in any other way (then the text stays as OCIO wrote it and the caller bakes instead).
bool rebind(std::string& text, std::string& defs, const std::string& sampler,
            const std::string& type, const std::string& body) {
    if (replace_all(text, "uniform " + type + " " + sampler + ";", "") != 1) return false;
    const size_t calls = replace_all(text, "texture(" + sampler + ", ", sampler + "_ag(");
    if (count(text, sampler) != calls) return false;
    defs += body;
    return true;
}

} // namespace

OcioShaderResult ocio_shader(const OCIO::ConstGPUProcessorRcPtr& gpu) {
    OCIO::GpuShaderDescRcPtr desc = OCIO::GpuShaderDesc::CreateShaderDesc();
    desc->setLanguage(OCIO::GPU_LANGUAGE_GLSL_4_0);
    desc->setFunctionName("ag_ocio");
    desc->setResourcePrefix("ag_ocio_");
    // 1D LUTs stay 1D textures (OCIO folds longer ones into 2D images for GL's width limit,
    // which a buffer does not have).
    desc->setTextureMaxWidth(unsigned(kMaxLutFloats));
    gpu->extractGpuShaderInfo(desc);

    OcioShaderResult r;
    if (desc->getNumUniforms() != 0) {
        r.why_not = "the transform has dynamic properties (shader uniforms)";
        return r;
    }
    std::string text = desc->getShaderText(), defs;
    std::vector<float> luts;
    const auto room = [&](size_t floats) {
        if (luts.size() + floats <= kMaxLutFloats) return true;
        r.why_not = "its LUT textures exceed the 128 MiB storage-buffer range";
        return false;
    };
    for (unsigned i = 0; i < desc->getNumTextures(); ++i) {
        const char *tex = nullptr, *sampler = nullptr;
        unsigned width = 0, height = 0;
        OCIO::GpuShaderDesc::TextureType channel{};
        OCIO::Interpolation interp{};
        desc->getTexture(i, tex, sampler, width, height, channel, interp);
        const size_t channels = channel == OCIO::GpuShaderDesc::TEXTURE_RED_CHANNEL ? 1 : 3;
        if (height != 1 || width == 0) {
            r.why_not = "a 2D LUT texture";
            return r;
        }
        if (!room(size_t(width) * channels)) return r;
        const float* values = nullptr;
        desc->getTextureValues(i, values);
        const std::string base = std::to_string(luts.size());
        luts.insert(luts.end(), values, values + size_t(width) * channels);
        const std::string linear = interp == OCIO::INTERP_NEAREST ? "false" : "true";
        if (!rebind(text, defs, sampler, "sampler1D",
                    "vec4 " + std::string(sampler) + "_ag(float u) { return ag_ocio_tex1d(u, " +
                        base + ", " + std::to_string(width) + ", " + std::to_string(channels) +
                        ", " + linear + "); }\n")) {
            r.why_not = std::string("OCIO's text uses texture ") + tex + " in a way not rewritten";
            return r;
        }
    }
    for (unsigned i = 0; i < desc->getNum3DTextures(); ++i) {
        const char *tex = nullptr, *sampler = nullptr;
        unsigned edge = 0;
        OCIO::Interpolation interp{};
        desc->get3DTexture(i, tex, sampler, edge, interp);
        const size_t floats = size_t(edge) * edge * edge * 3;
        if (edge < 2) {
            r.why_not = "a 3D LUT texture of " + std::to_string(edge) + " entries an axis";
            return r;
        }
        if (!room(floats)) return r;
        const float* values = nullptr;
        desc->get3DTextureValues(i, values);
        const std::string base = std::to_string(luts.size());
        luts.insert(luts.end(), values, values + floats);
        // Tetrahedral interpolation is OCIO's own code, sampling texel centres only: the
        // nearest texel is that value exactly, with one fetch instead of a linear tap's 8.
        const bool linear = interp != OCIO::INTERP_NEAREST && interp != OCIO::INTERP_TETRAHEDRAL;
        if (!rebind(text, defs, sampler, "sampler3D",
                    "vec4 " + std::string(sampler) + "_ag(vec3 u) { return ag_ocio_tex3d(u, " +
                        base + ", " + std::to_string(edge) + ", " + (linear ? "true" : "false") +
                        "); }\n")) {
            r.why_not = std::string("OCIO's text uses texture ") + tex + " in a way not rewritten";
            return r;
        }
    }
    if (text.find("uniform") != std::string::npos) {
        r.why_not = "OCIO's text declares a uniform this kernel does not bind";
        return r;
    }
    r.shader.luts = std::move(luts);
    r.shader.glsl = "#version 460\n"
                    "#extension GL_GOOGLE_include_directive : require\n"
                    "// OpenColorIO " +
                    std::string(OCIO::GetVersion()) + "'s GPU shader, texture look-ups rebound\n" +
                    "#include \"common.glsl\"\n" +
                    (r.shader.luts.empty() ? "" : "#include \"ocio_textures.glsl\"\n" + defs) +
                    text + "\n#include \"ocio_main.glsl\"\n";
    return r;
}

} // namespace ag::nodes
