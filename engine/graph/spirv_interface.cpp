#include "engine/graph/spirv_interface.h"

#include "engine/base/error.h"

#include <map>

namespace ag::graph {

namespace {

using vk::Access;
using vk::BindingKind;

// SPIR-V Image Format of a graph format (0: none; a depth image is never a storage image).
uint32_t spirv_format(Format f) {
    switch (f) {
    case Format::RGBA32F:
        return 1;
    case Format::RGBA16F:
        return 2;
    case Format::R32F:
        return 3;
    case Format::RGBA8:
        return 4;
    case Format::RG16F:
        return 7;
    case Format::R16F:
        return 9;
    case Format::RGB10A2:
        return 11;
    default:
        return 0;
    }
}

BindingKind kind_of(Usage u) {
    switch (u) {
    case Usage::Sampled:
        return BindingKind::SampledImage;
    case Usage::StorageRead:
    case Usage::StorageWrite:
    case Usage::ReadWrite:
        return BindingKind::StorageImage;
    case Usage::Uniform:
        return BindingKind::UniformBuffer;
    default:
        return BindingKind::StorageBuffer;
    }
}

// The qualifier a use's access needs in the shader; ReadWrite for a use that both reads
// and writes, or for a kind that has none.
Access access_of(Usage u) {
    switch (u) {
    case Usage::StorageRead:
    case Usage::BufferRead:
        return Access::ReadOnly;
    case Usage::StorageWrite:
    case Usage::BufferWrite:
        return Access::WriteOnly;
    default:
        return Access::ReadWrite;
    }
}

std::string member_type(vk::Scalar s, uint32_t count) {
    return std::string(vk::scalar_name(s)) + " x" + std::to_string(count);
}

class Binder {
  public:
    Binder(const Graph& g, const Pass& pass) : g_(g), pass_(pass) {
        binding_of_.assign(pass.uses.size(), kNoBinding);
        for (uint32_t i = 0; i < pass.uses.size(); ++i)
            if (usage_is_descriptor(pass.uses[i].usage)) {
                by_name_ = by_name_ || !pass.uses[i].binding.empty();
                if (pass.uses[i].binding.empty()) continue;
                if (!named_.emplace(pass.uses[i].binding, i).second)
                    fail_runtime("pass '" + pass.name + "': uses " +
                                 std::to_string(named_[pass.uses[i].binding]) + " and " +
                                 std::to_string(i) + " both bind '" + pass.uses[i].binding + "'");
            }
        if (!by_name_) return;
        for (uint32_t i = 0; i < pass.uses.size(); ++i)
            if (usage_is_descriptor(pass.uses[i].usage) && pass.uses[i].binding.empty())
                fail_runtime("pass '" + pass.name + "': use " + std::to_string(i) + " ('" +
                             g.resource(pass.uses[i].resource).name +
                             "') names no shader variable, its other uses do");
    }

    void stage(const StageInterface& st) {
        const std::string where = "pass '" + pass_.name + "' (" + st.shader + "): ";
        for (const vk::ShaderBinding& b : st.iface.bindings)
            descriptor(where, b);
        push(where, st.iface);
        workgroup(where, st.iface);
    }

    std::vector<uint32_t> finish(const std::vector<StageInterface>& stages) const {
        for (const auto& [name, i] : named_)
            if (binding_of_[i] == kNoBinding) {
                std::string shaders;
                for (const StageInterface& st : stages)
                    shaders += (shaders.empty() ? "" : ", ") + st.shader;
                fail_runtime("pass '" + pass_.name + "' (" + shaders + "): the pass binds '" +
                             g_.resource(pass_.uses[i].resource).name + "' to '" + name +
                             "', the shader declares no descriptor of that name");
            }
        return binding_of_;
    }

  private:
    // The use the shader's descriptor `b` binds, or fails naming both sides.
    uint32_t use_of(const std::string& where, const std::string& what,
                    const vk::ShaderBinding& b) const {
        if (by_name_) {
            const auto it = named_.find(b.name);
            if (it == named_.end())
                fail_runtime(where + what + " in the shader, the pass binds nothing to '" + b.name +
                             "'");
            return it->second;
        }
        if (b.binding >= pass_.uses.size() || !usage_is_descriptor(pass_.uses[b.binding].usage))
            fail_runtime(where + what + " in the shader, the pass binds nothing there (it has " +
                         std::to_string(pass_.uses.size()) + " uses)");
        return b.binding;
    }

    void descriptor(const std::string& where, const vk::ShaderBinding& b) {
        const std::string what = "binding " + std::to_string(b.binding) +
                                 (b.name.empty() ? "" : " ('" + b.name + "')") + " is a " +
                                 vk::binding_kind_name(b.kind);
        if (b.set != 0)
            fail_runtime(where + what + " in set " + std::to_string(b.set) +
                         " in the shader; the executor binds set 0 only");
        const uint32_t i = use_of(where, what, b);
        const Use& u = pass_.uses[i];
        const Resource& r = g_.resource(u.resource);
        const BindingKind want = kind_of(u.usage);
        if (b.kind != want)
            fail_runtime(where + what + " in the shader, the pass binds '" + r.name + "' as a " +
                         vk::binding_kind_name(want) + " (" + usage_name(u.usage) + ")");
        if (b.kind == BindingKind::StorageImage && b.image_format != 0 &&
            b.image_format != spirv_format(r.image.format))
            fail_runtime(where + what + " of format " + spirv_format_name(b.image_format) +
                         " in the shader, the pass binds '" + r.name + "' as " +
                         glsl_format(r.image.format));
        const Access need = access_of(u.usage);
        if ((b.kind == BindingKind::StorageImage || b.kind == BindingKind::StorageBuffer) &&
            b.access != need)
            fail_runtime(where + what + " declared " + vk::access_name(b.access) +
                         " in the shader, the pass binds '" + r.name + "' " + usage_name(u.usage) +
                         ", which needs it " + vk::access_name(need));
        if (binding_of_[i] != kNoBinding && binding_of_[i] != b.binding)
            fail_runtime(where + what + " in the shader, another stage binds '" + b.name +
                         "' at binding " + std::to_string(binding_of_[i]));
        binding_of_[i] = b.binding;
    }

    void push(const std::string& where, const vk::ShaderInterface& s) const {
        if (!s.has_push_constants) return;
        if (s.push_constant_bytes > pass_.push_constants().size())
            fail_runtime(where + "its push-constant block is " +
                         std::to_string(s.push_constant_bytes) +
                         " bytes in the shader, the pass pushes " +
                         std::to_string(pass_.push_constants().size()));
        const ComputeWork* work = pass_.compute(); // a raster pass has no member table
        if (!work || work->push_members.empty()) return;
        std::map<std::string, const PushMember*> cpp;
        for (const PushMember& m : work->push_members)
            cpp[m.name] = &m;
        for (const vk::BlockMember& m : s.push_members) {
            const auto it = cpp.find(m.name);
            const std::string glsl = "push-constant member '" + m.name + "' (GLSL: offset " +
                                     std::to_string(m.offset) + ", " +
                                     member_type(m.scalar, m.count) + ")";
            if (it == cpp.end())
                fail_runtime(where + glsl + " is not in the pass's C++ push struct");
            const PushMember& c = *it->second;
            if (c.offset != m.offset || c.scalar != m.scalar || c.count != m.count)
                fail_runtime(where + glsl + " differs from the C++ member (offset " +
                             std::to_string(c.offset) + ", " + member_type(c.scalar, c.count) +
                             ")");
            cpp.erase(it);
        }
        if (!cpp.empty())
            fail_runtime(where + "the C++ push struct's member '" + cpp.begin()->first +
                         "' is not in the shader's push-constant block");
    }

    void workgroup(const std::string& where, const vk::ShaderInterface& s) const {
        if (!s.compute || !pass_.compute()) return;
        const Dispatch& d = pass_.compute()->dispatch;
        if (d.cover == kNoResource) return;
        const uint32_t* l = s.local_size;
        if (l[0] == 0 || l[1] == 0 || l[2] != 1 || d.local_x % l[0] != 0 || d.local_y % l[1] != 0)
            fail_runtime(where + "its workgroup is " + std::to_string(l[0]) + "x" +
                         std::to_string(l[1]) + "x" + std::to_string(l[2]) +
                         " in the shader, the pass dispatches over '" + g_.resource(d.cover).name +
                         "' in tiles of " + std::to_string(d.local_x) + "x" +
                         std::to_string(d.local_y) +
                         " texels (a whole number of invocations per tile side, z = 1)");
    }

    const Graph& g_;
    const Pass& pass_;
    bool by_name_ = false;
    std::map<std::string, uint32_t> named_;
    std::vector<uint32_t> binding_of_;
};

} // namespace

// Named by the graph's own table (glsl_format), so the two cannot disagree.
std::string spirv_format_name(uint32_t format) {
    for (Format f : {Format::RGBA16F, Format::RGBA32F, Format::R32F, Format::R16F, Format::RG16F,
                     Format::RGBA8, Format::RGB10A2})
        if (format != 0 && spirv_format(f) == format) return glsl_format(f);
    return "format #" + std::to_string(format);
}

std::vector<std::string> shader_defines(const Graph& g, const Pass& pass) {
    std::vector<std::string> defines = pass.defines();
    for (uint32_t i = 0; i < pass.uses.size(); ++i) {
        const Use& u = pass.uses[i];
        if (!usage_is_descriptor(u.usage) || !usage_is_image(u.usage)) continue;
        defines.push_back("AG_FMT_" + (u.binding.empty() ? std::to_string(i) : u.binding) + "=" +
                          glsl_format(g.resource(u.resource).image.format));
    }
    return defines;
}

std::vector<uint32_t> bind_shader_interface(const Graph& g, const Pass& pass,
                                            const std::vector<StageInterface>& stages) {
    Binder b(g, pass);
    for (const StageInterface& st : stages)
        b.stage(st);
    return b.finish(stages);
}

} // namespace ag::graph
