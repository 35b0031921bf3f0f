#include "engine/vk/spirv_reflect.h"

#include "engine/base/error.h"

#include <memory>
#include <spirv-tools/libspirv.hpp>
#include <spirv_cross_c.h>

namespace ag::vk {

namespace {

// One SPIRV-Cross context per module read; it owns every handle taken from it.
using ContextPtr = std::unique_ptr<spvc_context_s, decltype(&spvc_context_destroy)>;

class Reflector {
  public:
    Reflector(const std::vector<uint32_t>& words, const std::string& name)
        : name_(name), context_(nullptr, spvc_context_destroy) {
        // SPIRV-Cross reads these too; checked here so the message says what is wrong.
        if (words.size() < 5)
            fail("has " + std::to_string(words.size()) + " words, under a header");
        if (words[0] != 0x07230203u) fail("does not start with the SPIR-V magic number");
        // SPIRV-Cross trusts its input (a corrupt word stream can crash it); SPIRV-Tools'
        // validator is made for untrusted modules, so a corrupt cache file stops here.
        validate(words);
        spvc_context c = nullptr;
        if (spvc_context_create(&c) != SPVC_SUCCESS) fail("cannot be read: no SPIRV-Cross context");
        context_.reset(c);
        spvc_parsed_ir ir = nullptr;
        ok(spvc_context_parse_spirv(c, words.data(), words.size(), &ir));
        ok(spvc_context_create_compiler(c, SPVC_BACKEND_NONE, ir, SPVC_CAPTURE_MODE_TAKE_OWNERSHIP,
                                        &compiler_));
    }

    ShaderInterface read() {
        ShaderInterface s;
        s.compute = spvc_compiler_get_execution_model(compiler_) == SpvExecutionModelGLCompute;
        if (s.compute)
            for (unsigned d = 0; d < 3; ++d)
                s.local_size[d] = local_size(d);
        spvc_resources res = nullptr;
        ok(spvc_compiler_create_shader_resources(compiler_, &res));
        descriptors(res, SPVC_RESOURCE_TYPE_STORAGE_IMAGE, BindingKind::StorageImage, s);
        descriptors(res, SPVC_RESOURCE_TYPE_SAMPLED_IMAGE, BindingKind::SampledImage, s);
        descriptors(res, SPVC_RESOURCE_TYPE_UNIFORM_BUFFER, BindingKind::UniformBuffer, s);
        descriptors(res, SPVC_RESOURCE_TYPE_STORAGE_BUFFER, BindingKind::StorageBuffer, s);
        for (const spvc_reflected_resource& r : list(res, SPVC_RESOURCE_TYPE_PUSH_CONSTANT)) {
            spvc_type block = spvc_compiler_get_type_handle(compiler_, r.base_type_id);
            size_t bytes = 0;
            ok(spvc_compiler_get_declared_struct_size(compiler_, block, &bytes));
            s.has_push_constants = true;
            s.push_constant_bytes = uint32_t(bytes);
            s.push_members = members(r.base_type_id);
        }
        return s;
    }

  private:
    void validate(const std::vector<uint32_t>& words) const {
        spvtools::SpirvTools tools(SPV_ENV_VULKAN_1_3);
        std::string first;
        tools.SetMessageConsumer(
            [&](spv_message_level_t, const char*, const spv_position_t& at, const char* what) {
                if (first.empty())
                    first = "word " + std::to_string(at.index) + ": " + (what ? what : "");
            });
        if (!tools.Validate(words)) fail("is not valid (" + first + ")");
    }

    [[noreturn]] void fail(const std::string& what) const {
        fail_runtime("shader " + name_ + ": its SPIR-V " + what);
    }
    void ok(spvc_result r) const {
        if (r != SPVC_SUCCESS)
            fail("cannot be read (SPIRV-Cross: " +
                 std::string(context_ ? spvc_context_get_last_error_string(context_.get()) : "") +
                 ")");
    }

    struct List {
        const spvc_reflected_resource* first = nullptr;
        size_t n = 0;
        const spvc_reflected_resource* begin() const { return first; }
        const spvc_reflected_resource* end() const { return first + n; }
    };
    List list(spvc_resources res, spvc_resource_type type) const {
        List l;
        ok(spvc_resources_get_resource_list_for_type(res, type, &l.first, &l.n));
        return l;
    }

    // A WorkgroupSize built-in overrides the execution mode (SPIR-V 2.16.2); either may be
    // specialisation constants, read at their defaults.
    uint32_t local_size(unsigned d) const {
        spvc_specialization_constant sc[3];
        spvc_compiler_get_work_group_size_specialization_constants(compiler_, &sc[0], &sc[1],
                                                                   &sc[2]);
        if (sc[d].id != 0)
            return spvc_constant_get_scalar_u32(
                spvc_compiler_get_constant_handle(compiler_, sc[d].id), 0, 0);
        return spvc_compiler_get_execution_mode_argument_by_index(compiler_,
                                                                  SpvExecutionModeLocalSize, d);
    }

    void descriptors(spvc_resources res, spvc_resource_type type, BindingKind kind,
                     ShaderInterface& s) const {
        for (const spvc_reflected_resource& r : list(res, type)) {
            ShaderBinding b;
            b.kind = kind;
            b.set = spvc_compiler_get_decoration(compiler_, r.id, SpvDecorationDescriptorSet);
            b.binding = spvc_compiler_get_decoration(compiler_, r.id, SpvDecorationBinding);
            b.name = spvc_compiler_get_name(compiler_, r.id);
            if (b.name.empty()) b.name = spvc_compiler_get_name(compiler_, r.base_type_id);
            if (kind == BindingKind::StorageImage) {
                b.image_format = uint32_t(spvc_type_get_image_storage_format(
                    spvc_compiler_get_type_handle(compiler_, r.base_type_id)));
                b.access =
                    access(spvc_compiler_has_decoration(compiler_, r.id, SpvDecorationNonWritable),
                           spvc_compiler_has_decoration(compiler_, r.id, SpvDecorationNonReadable));
            } else if (kind == BindingKind::StorageBuffer) {
                b.access = buffer_access(r.base_type_id);
            }
            s.bindings.push_back(std::move(b));
        }
    }

    static Access access(bool non_writable, bool non_readable) {
        return non_writable   ? Access::ReadOnly
               : non_readable ? Access::WriteOnly
                              : Access::ReadWrite;
    }
    // glslang puts a buffer's readonly / writeonly on each member of its block.
    Access buffer_access(spvc_type_id block) const {
        const unsigned n =
            spvc_type_get_num_member_types(spvc_compiler_get_type_handle(compiler_, block));
        bool all_nw = n > 0, all_nr = n > 0;
        for (unsigned i = 0; i < n; ++i) {
            all_nw = all_nw && spvc_compiler_has_member_decoration(compiler_, block, i,
                                                                   SpvDecorationNonWritable);
            all_nr = all_nr && spvc_compiler_has_member_decoration(compiler_, block, i,
                                                                   SpvDecorationNonReadable);
        }
        return access(all_nw, all_nr);
    }

    static Scalar scalar_of(spvc_basetype t) {
        switch (t) {
        case SPVC_BASETYPE_FP32:
            return Scalar::Float;
        case SPVC_BASETYPE_INT32:
            return Scalar::Int;
        case SPVC_BASETYPE_UINT32:
            return Scalar::Uint;
        default:
            return Scalar::Other;
        }
    }

    std::vector<BlockMember> members(spvc_type_id block_id) const {
        spvc_type block = spvc_compiler_get_type_handle(compiler_, block_id);
        std::vector<BlockMember> out;
        for (unsigned i = 0; i < spvc_type_get_num_member_types(block); ++i) {
            spvc_type t =
                spvc_compiler_get_type_handle(compiler_, spvc_type_get_member_type(block, i));
            BlockMember m;
            m.name = spvc_compiler_get_member_name(compiler_, block_id, i);
            unsigned offset = 0;
            size_t bytes = 0;
            ok(spvc_compiler_type_struct_member_offset(compiler_, block, i, &offset));
            ok(spvc_compiler_get_declared_struct_member_size(compiler_, block, i, &bytes));
            m.offset = offset;
            m.bytes = uint32_t(bytes);
            m.scalar = scalar_of(spvc_type_get_basetype(t));
            m.count = spvc_type_get_vector_size(t) * spvc_type_get_columns(t);
            for (unsigned d = 0; d < spvc_type_get_num_array_dimensions(t); ++d)
                m.count *= spvc_type_array_dimension_is_literal(t, d)
                               ? spvc_type_get_array_dimension(t, d)
                               : 0; // a specialised length: not comparable
            out.push_back(std::move(m));
        }
        return out;
    }

    const std::string& name_;
    ContextPtr context_;
    spvc_compiler compiler_ = nullptr;
};

} // namespace

const char* binding_kind_name(BindingKind k) {
    switch (k) {
    case BindingKind::StorageImage:
        return "storage image";
    case BindingKind::SampledImage:
        return "sampled image";
    case BindingKind::UniformBuffer:
        return "uniform buffer";
    case BindingKind::StorageBuffer:
        return "storage buffer";
    default:
        return "descriptor of another kind";
    }
}

const char* access_name(Access a) {
    switch (a) {
    case Access::ReadOnly:
        return "readonly";
    case Access::WriteOnly:
        return "writeonly";
    default:
        return "read-write";
    }
}

const char* scalar_name(Scalar s) {
    switch (s) {
    case Scalar::Float:
        return "float";
    case Scalar::Int:
        return "int";
    case Scalar::Uint:
        return "uint";
    default:
        return "other";
    }
}

ShaderInterface reflect_spirv(const std::vector<uint32_t>& words, const std::string& name) {
    return Reflector(words, name).read();
}

} // namespace ag::vk
