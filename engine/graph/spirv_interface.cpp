#include "engine/graph/spirv_interface.h"

#include "engine/base/error.h"

#include <map>
#include <utility>

namespace ag::vk {

namespace {

// Opcodes, decorations and enumerants used here (SPIR-V specification, section 3).
enum : uint32_t {
    OpName = 5,
    OpEntryPoint = 15,
    OpExecutionMode = 16,
    OpTypeBool = 20,
    OpTypeInt = 21,
    OpTypeFloat = 22,
    OpTypeVector = 23,
    OpTypeMatrix = 24,
    OpTypeImage = 25,
    OpTypeSampledImage = 27,
    OpTypeArray = 28,
    OpTypeRuntimeArray = 29,
    OpTypeStruct = 30,
    OpTypePointer = 32,
    OpConstant = 43,
    OpConstantComposite = 44,
    OpSpecConstant = 50,
    OpSpecConstantComposite = 51,
    OpVariable = 59,
    OpDecorate = 71,
    OpMemberDecorate = 72,
    OpExecutionModeId = 331,
};
enum : uint32_t {
    DecBufferBlock = 3,
    DecArrayStride = 6,
    DecMatrixStride = 7,
    DecBuiltIn = 11,
    DecBinding = 33,
    DecDescriptorSet = 34,
    DecOffset = 35,
};
constexpr uint32_t kModelGLCompute = 5;
constexpr uint32_t kModeLocalSize = 17, kModeLocalSizeId = 38;
constexpr uint32_t kBuiltInWorkgroupSize = 25;
constexpr uint32_t kUniformConstant = 0, kUniform = 2, kPushConstant = 9, kStorageBuffer = 12;

struct Decorations {
    bool has_binding = false, buffer_block = false, workgroup_size = false;
    uint32_t binding = 0, set = 0, array_stride = 0;
};

struct Member {
    uint32_t offset = 0, matrix_stride = 0;
    bool has_offset = false;
};

struct Variable {
    uint32_t type = 0, id = 0, storage = 0;
};

class Reader {
  public:
    Reader(const std::vector<uint32_t>& w, const std::string& name) : w_(w), name_(name) {}

    ShaderInterface read() {
        if (w_.size() < 5) fail("has " + std::to_string(w_.size()) + " words, under a header");
        if (w_[0] != 0x07230203u) fail("does not start with the SPIR-V magic number");
        for (size_t i = 5; i < w_.size();) {
            const uint32_t count = w_[i] >> 16, op = w_[i] & 0xffffu;
            if (count == 0) fail("has an instruction of zero words at word " + std::to_string(i));
            if (i + count > w_.size())
                fail("is truncated: the instruction at word " + std::to_string(i) + " needs " +
                     std::to_string(count) + " words, " + std::to_string(w_.size() - i) +
                     " are left");
            at_ = i;
            end_ = i + count;
            instruction(op);
            i += count;
        }
        return result();
    }

  private:
    [[noreturn]] void fail(const std::string& what) const {
        fail_runtime("shader " + name_ + ": its SPIR-V " + what);
    }
    // Operand k (word k of the current instruction, the opcode word being 0).
    uint32_t arg(size_t k) const {
        if (at_ + k >= end_)
            fail("has an instruction at word " + std::to_string(at_) + " missing operand " +
                 std::to_string(k));
        return w_[at_ + k];
    }
    // A literal string from operand k, bounded by the instruction.
    std::string text(size_t k) const {
        std::string s;
        for (size_t i = at_ + k; i < end_; ++i)
            for (int b = 0; b < 4; ++b) {
                const char c = char((w_[i] >> (8 * b)) & 0xffu);
                if (c == 0) return s;
                s += c;
            }
        return s; // unterminated: keep what is there (names only label messages)
    }

    void instruction(uint32_t op) {
        switch (op) {
        case OpName:
            names_[arg(1)] = text(2);
            break;
        case OpEntryPoint:
            if (arg(1) == kModelGLCompute) compute_ = true;
            break;
        case OpExecutionMode:
        case OpExecutionModeId:
            if (arg(2) == kModeLocalSize || arg(2) == kModeLocalSizeId) {
                for (int d = 0; d < 3; ++d)
                    local_[d] = arg(3 + size_t(d));
                local_is_id_ = arg(2) == kModeLocalSizeId;
            }
            break;
        case OpDecorate: {
            Decorations& d = decorations_[arg(1)];
            const uint32_t what = arg(2);
            if (what == DecBinding) d.has_binding = true, d.binding = arg(3);
            if (what == DecDescriptorSet) d.set = arg(3);
            if (what == DecBufferBlock) d.buffer_block = true;
            if (what == DecArrayStride) d.array_stride = arg(3);
            if (what == DecBuiltIn && arg(3) == kBuiltInWorkgroupSize) d.workgroup_size = true;
            break;
        }
        case OpMemberDecorate: {
            Member& m = members_[{arg(1), arg(2)}];
            if (arg(3) == DecOffset) m.has_offset = true, m.offset = arg(4);
            if (arg(3) == DecMatrixStride) m.matrix_stride = arg(4);
            break;
        }
        case OpTypeBool:
        case OpTypeInt:
        case OpTypeFloat:
        case OpTypeVector:
        case OpTypeMatrix:
        case OpTypeImage:
        case OpTypeSampledImage:
        case OpTypeArray:
        case OpTypeRuntimeArray:
        case OpTypeStruct:
        case OpTypePointer:
            types_[arg(1)] = {w_.begin() + long(at_), w_.begin() + long(end_)};
            break;
        case OpConstant:
        case OpSpecConstant:
            constants_[arg(2)] = arg(3); // the low word: sizes and counts are 32-bit
            break;
        case OpConstantComposite:
        case OpSpecConstantComposite:
            composites_[arg(2)] = {w_.begin() + long(at_) + 3, w_.begin() + long(end_)};
            break;
        case OpVariable:
            variables_.push_back({arg(1), arg(2), arg(3)});
            break;
        default:
            break;
        }
    }

    const std::vector<uint32_t>& type(uint32_t id) const {
        const auto it = types_.find(id);
        if (it == types_.end()) fail("uses type %" + std::to_string(id) + ", never declared");
        return it->second;
    }
    // Operand k of type `t` (its words as stored, opcode first).
    uint32_t field(const std::vector<uint32_t>& t, size_t k) const {
        if (k >= t.size())
            fail("has a type %" + std::to_string(t.size() > 1 ? t[1] : 0) + " missing operand " +
                 std::to_string(k));
        return t[k];
    }
    uint32_t constant(uint32_t id) const {
        const auto it = constants_.find(id);
        if (it == constants_.end()) fail("uses constant %" + std::to_string(id) + ", never set");
        return it->second;
    }

    // Bytes a value of type `id` takes in an explicitly laid out block; `matrix_stride` is
    // that of the member holding it (0: none given). Depth-bounded: a corrupt file may make
    // a type contain itself.
    uint64_t size_of(uint32_t id, uint32_t matrix_stride, int depth = 0) const {
        if (depth > 64) fail("nests types more than 64 deep");
        const std::vector<uint32_t>& t = type(id);
        switch (t[0] & 0xffffu) {
        case OpTypeBool:
            return 4;
        case OpTypeInt:
        case OpTypeFloat:
            return field(t, 2) / 8;
        case OpTypeVector:
            return field(t, 3) * size_of(field(t, 2), 0, depth + 1);
        case OpTypeMatrix:
            return uint64_t(field(t, 3)) *
                   (matrix_stride ? matrix_stride : size_of(field(t, 2), 0, depth + 1));
        case OpTypeArray: {
            const auto d = decorations_.find(id);
            const uint64_t stride = d != decorations_.end() && d->second.array_stride
                                        ? d->second.array_stride
                                        : size_of(field(t, 2), matrix_stride, depth + 1);
            return constant(field(t, 3)) * stride;
        }
        case OpTypeRuntimeArray:
            return 0;
        case OpTypeStruct: {
            uint64_t end = 0;
            for (uint32_t m = 0; m + 2 < t.size(); ++m) {
                const auto it = members_.find({id, m});
                const Member mem = it == members_.end() ? Member{} : it->second;
                end = std::max(end, uint64_t(mem.offset) +
                                        size_of(t[m + 2], mem.matrix_stride, depth + 1));
            }
            return end;
        }
        default:
            fail("has a push-constant member of type %" + std::to_string(id) +
                 " whose size is not known");
        }
    }

    // The type a pointer points at, arrays of descriptors stripped.
    const std::vector<uint32_t>& descriptor_type(uint32_t pointer, uint32_t& id) const {
        id = field(type(pointer), 3);
        for (int depth = 0;; ++depth) {
            if (depth > 64) fail("nests arrays more than 64 deep");
            const std::vector<uint32_t>& t = type(id);
            const uint32_t op = t[0] & 0xffffu;
            if (op != OpTypeArray && op != OpTypeRuntimeArray) return t;
            id = field(t, 2);
        }
    }

    ShaderInterface result() const {
        ShaderInterface s;
        s.compute = compute_;
        for (int d = 0; d < 3; ++d)
            s.local_size[d] = local_is_id_ ? constant(local_[d]) : local_[d];
        // A WorkgroupSize built-in overrides the execution mode (SPIR-V 2.16.2).
        for (auto& [id, dec] : decorations_)
            if (dec.workgroup_size) {
                const auto c = composites_.find(id);
                if (c == composites_.end() || c->second.size() != 3)
                    fail("has a WorkgroupSize that is not a 3-component constant");
                for (int d = 0; d < 3; ++d)
                    s.local_size[d] = constant(c->second[size_t(d)]);
            }
        for (const Variable& v : variables_) {
            if (v.storage == kPushConstant) {
                uint32_t id = 0;
                descriptor_type(v.type, id);
                s.has_push_constants = true;
                s.push_constant_bytes = uint32_t(size_of(id, 0));
                continue;
            }
            if (v.storage != kUniformConstant && v.storage != kUniform &&
                v.storage != kStorageBuffer)
                continue;
            const auto d = decorations_.find(v.id);
            if (d == decorations_.end() || !d->second.has_binding) continue;
            ShaderBinding b;
            b.set = d->second.set;
            b.binding = d->second.binding;
            if (auto n = names_.find(v.id); n != names_.end()) b.name = n->second;
            uint32_t id = 0;
            const std::vector<uint32_t>& t = descriptor_type(v.type, id);
            const uint32_t op = t[0] & 0xffffu;
            if (op == OpTypeImage && field(t, 7) == 2) {
                b.kind = BindingKind::StorageImage;
                b.image_format = field(t, 8);
            } else if (op == OpTypeSampledImage) {
                b.kind = BindingKind::SampledImage;
            } else if (op == OpTypeStruct) {
                const auto sd = decorations_.find(id);
                const bool buffer_block = sd != decorations_.end() && sd->second.buffer_block;
                b.kind = v.storage == kStorageBuffer || buffer_block ? BindingKind::StorageBuffer
                                                                     : BindingKind::UniformBuffer;
            }
            s.bindings.push_back(std::move(b));
        }
        return s;
    }

    const std::vector<uint32_t>& w_;
    const std::string& name_;
    size_t at_ = 0, end_ = 0;
    std::map<uint32_t, std::string> names_;
    std::map<uint32_t, Decorations> decorations_;
    std::map<std::pair<uint32_t, uint32_t>, Member> members_;
    std::map<uint32_t, std::vector<uint32_t>> types_;
    std::map<uint32_t, uint32_t> constants_;
    std::map<uint32_t, std::vector<uint32_t>> composites_;
    std::vector<Variable> variables_;
    bool compute_ = false, local_is_id_ = false;
    uint32_t local_[3] = {0, 0, 0};
};

// SPIR-V Image Format of a graph format (0: none; a depth image is never a storage image).
uint32_t spirv_format(graph::Format f) {
    switch (f) {
    case graph::Format::RGBA32F:
        return 1;
    case graph::Format::RGBA16F:
        return 2;
    case graph::Format::R32F:
        return 3;
    case graph::Format::RGBA8:
        return 4;
    case graph::Format::RG16F:
        return 7;
    case graph::Format::R16F:
        return 9;
    default:
        return 0;
    }
}

BindingKind kind_of(graph::Usage u) {
    switch (u) {
    case graph::Usage::Sampled:
        return BindingKind::SampledImage;
    case graph::Usage::StorageRead:
    case graph::Usage::StorageWrite:
    case graph::Usage::ReadWrite:
        return BindingKind::StorageImage;
    case graph::Usage::Uniform:
        return BindingKind::UniformBuffer;
    default:
        return BindingKind::StorageBuffer;
    }
}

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

// Named by the graph's own table (graph::glsl_format), so the two cannot disagree.
std::string spirv_format_name(uint32_t format) {
    using graph::Format;
    for (Format f : {Format::RGBA16F, Format::RGBA32F, Format::R32F, Format::R16F, Format::RG16F,
                     Format::RGBA8})
        if (format != 0 && spirv_format(f) == format) return graph::glsl_format(f);
    return "format #" + std::to_string(format);
}

ShaderInterface reflect_spirv(const std::vector<uint32_t>& words, const std::string& name) {
    return Reader(words, name).read();
}

void check_shader_interface(const graph::Graph& g, const graph::Pass& pass,
                            const std::string& shader, const ShaderInterface& s) {
    const std::string where = "pass '" + pass.name + "' (" + shader + "): ";
    for (const ShaderBinding& b : s.bindings) {
        const std::string what = "binding " + std::to_string(b.binding) +
                                 (b.name.empty() ? "" : " ('" + b.name + "')") + " is a " +
                                 binding_kind_name(b.kind);
        if (b.set != 0)
            fail_runtime(where + what + " in set " + std::to_string(b.set) +
                         " in the shader; the executor binds set 0 only");
        if (b.binding >= pass.uses.size() ||
            !graph::usage_is_descriptor(pass.uses[b.binding].usage))
            fail_runtime(where + what + " in the shader, the pass binds nothing there (it has " +
                         std::to_string(pass.uses.size()) + " uses)");
        const graph::Use& u = pass.uses[b.binding];
        const graph::Resource& r = g.resource(u.resource);
        const BindingKind want = kind_of(u.usage);
        if (b.kind != want)
            fail_runtime(where + what + " in the shader, the pass binds '" + r.name + "' as a " +
                         binding_kind_name(want) + " (" + graph::usage_name(u.usage) + ")");
        if (b.kind == BindingKind::StorageImage && b.image_format != 0 &&
            b.image_format != spirv_format(r.image.format))
            fail_runtime(where + what + " of format " + spirv_format_name(b.image_format) +
                         " in the shader, the pass binds '" + r.name + "' as " +
                         graph::glsl_format(r.image.format));
    }
    if (s.has_push_constants && s.push_constant_bytes > pass.push_constants.size())
        fail_runtime(where + "its push-constant block is " + std::to_string(s.push_constant_bytes) +
                     " bytes in the shader, the pass pushes " +
                     std::to_string(pass.push_constants.size()));
    const graph::Dispatch& d = pass.dispatch;
    if (s.compute && d.cover != graph::kNoResource) {
        const uint32_t* l = s.local_size;
        if (l[0] == 0 || l[1] == 0 || l[2] != 1 || d.local_x % l[0] != 0 || d.local_y % l[1] != 0)
            fail_runtime(where + "its workgroup is " + std::to_string(l[0]) + "x" +
                         std::to_string(l[1]) + "x" + std::to_string(l[2]) +
                         " in the shader, the pass dispatches over '" + g.resource(d.cover).name +
                         "' in tiles of " + std::to_string(d.local_x) + "x" +
                         std::to_string(d.local_y) +
                         " texels (a whole number of invocations "
                         "per tile side, z = 1)");
    }
}

} // namespace ag::vk
