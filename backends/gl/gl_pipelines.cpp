// Shaders, programs and pipelines. GLSL is compiled on first use and cached for the backend's
// lifetime: pipelines that share a stage share its shader object, and pipelines that share both
// stages share one program.
#include "backends/gl/gl_device.h"

#include <algorithm>
#include <new>

namespace opal::backends::gl {
namespace {

// GL guarantees at least 16 vertex attributes, 2047 bytes of relative offset and 2048 of stride.
constexpr uint32_t kMaxAttributeLocation = 16;
constexpr uint32_t kMaxRelativeOffset = 2047;
constexpr uint32_t kMaxStride = 2048;

GLenum shader_type(rhi::ShaderStage stage) {
    switch (stage) {
        case rhi::ShaderStage::Vertex: return GL_VERTEX_SHADER;
        case rhi::ShaderStage::Fragment: return GL_FRAGMENT_SHADER;
        case rhi::ShaderStage::Compute: return GL_COMPUTE_SHADER;
    }
    return GL_VERTEX_SHADER;
}

GLenum compare_func(rhi::CompareOp op) {
    switch (op) {
        case rhi::CompareOp::Never: return GL_NEVER;
        case rhi::CompareOp::Less: return GL_LESS;
        case rhi::CompareOp::LessEqual: return GL_LEQUAL;
        case rhi::CompareOp::Greater: return GL_GREATER;
        case rhi::CompareOp::GreaterEqual: return GL_GEQUAL;
        case rhi::CompareOp::Equal: return GL_EQUAL;
        case rhi::CompareOp::NotEqual: return GL_NOTEQUAL;
        case rhi::CompareOp::Always: return GL_ALWAYS;
    }
    return GL_LESS;
}

GLenum primitive_mode(rhi::Topology topology) {
    switch (topology) {
        case rhi::Topology::TriangleList: return GL_TRIANGLES;
        case rhi::Topology::TriangleStrip: return GL_TRIANGLE_STRIP;
        case rhi::Topology::LineList: return GL_LINES;
        case rhi::Topology::PointList: return GL_POINTS;
    }
    return GL_TRIANGLES;
}

struct AttributeFormat {
    GLint size;
    GLenum type;
    GLboolean normalized;
};

AttributeFormat attribute_format(rhi::VertexFormat format) {
    switch (format) {
        case rhi::VertexFormat::Float1: return {1, GL_FLOAT, GL_FALSE};
        case rhi::VertexFormat::Float2: return {2, GL_FLOAT, GL_FALSE};
        case rhi::VertexFormat::Float3: return {3, GL_FLOAT, GL_FALSE};
        case rhi::VertexFormat::Float4: return {4, GL_FLOAT, GL_FALSE};
        case rhi::VertexFormat::UByte4Norm: return {4, GL_UNSIGNED_BYTE, GL_TRUE};
    }
    return {3, GL_FLOAT, GL_FALSE};
}

}  // namespace

GlPipeline::GlPipeline(GlDevice& device, bool compute, GLuint program, GLuint vertex_array)
    : rhi::Pipeline(compute), device_(device), program_(program), vertex_array_(vertex_array) {}

GlPipeline::~GlPipeline() {
    if (vertex_array_) device_.gl().DeleteVertexArrays(1, &vertex_array_);
}

// ---- shader and program cache -------------------------------------------------------------------

Result GlDevice::shader(const char* name, rhi::ShaderStage stage, const rhi::EmbeddedShader** found, GLuint* out) {
    const core::Context* ctx = &context_;
    const rhi::EmbeddedShader* embedded = nullptr;
    OPAL_TRY(rhi::find_stage_shader(context_, name, stage, &embedded));
    *found = embedded;
    for (const ShaderEntry& entry : shaders_)
        if (entry.shader == embedded) {
            *out = entry.name;
            return OPAL_OK;
        }
    GLuint object = gl_.CreateShader(shader_type(stage));
    gl_.ShaderSource(object, 1, &embedded->glsl, nullptr);
    gl_.CompileShader(object);
    GLint compiled = GL_FALSE;
    gl_.GetShaderiv(object, GL_COMPILE_STATUS, &compiled);
    if (compiled != GL_TRUE) {
        char log[768] = "";
        gl_.GetShaderInfoLog(object, sizeof(log), nullptr, log);
        gl_.DeleteShader(object);
        check_errors("glCompileShader");  // a failed compile raises no GL error; anything else is logged
        return core::fail(ctx, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_SHADER_FAILED, "compiling '%s' failed: %s", name, log);
    }
    if (Result result = check_errors("glCompileShader"); result != OPAL_OK) {
        gl_.DeleteShader(object);
        return result;
    }
    try {
        shaders_.push_back(ShaderEntry{embedded, object});
    } catch (const std::bad_alloc&) {
        gl_.DeleteShader(object);
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory for the shader cache");
    }
    *out = object;
    return OPAL_OK;
}

Result GlDevice::link(const rhi::EmbeddedShader* first, const rhi::EmbeddedShader* second, GLuint* out) {
    for (const ProgramEntry& entry : programs_)
        if (entry.first == first && entry.second == second) {
            *out = entry.program;
            return OPAL_OK;
        }
    GLuint shaders[2] = {0, 0};
    const rhi::EmbeddedShader* unused = nullptr;
    OPAL_TRY(shader(first->name, first->stage, &unused, &shaders[0]));
    if (second) OPAL_TRY(shader(second->name, second->stage, &unused, &shaders[1]));
    const GLuint program = gl_.CreateProgram();
    for (GLuint object : shaders)
        if (object) gl_.AttachShader(program, object);
    gl_.LinkProgram(program);
    for (GLuint object : shaders)
        if (object) gl_.DetachShader(program, object);
    GLint linked = GL_FALSE;
    gl_.GetProgramiv(program, GL_LINK_STATUS, &linked);
    if (linked != GL_TRUE) {
        char log[768] = "";
        gl_.GetProgramInfoLog(program, sizeof(log), nullptr, log);
        gl_.DeleteProgram(program);
        check_errors("glLinkProgram");
        return core::fail(&context_, OPAL_ERROR_BACKEND_ERROR, OPAL_MESSAGE_SHADER_FAILED, "linking '%s'%s%s failed: %s",
                          first->name, second ? " + " : "", second ? second->name : "", log);
    }
    if (Result result = check_errors("glLinkProgram"); result != OPAL_OK) {
        gl_.DeleteProgram(program);
        return result;
    }
    try {
        programs_.push_back(ProgramEntry{first, second, program});
    } catch (const std::bad_alloc&) {
        gl_.DeleteProgram(program);
        return core::fail(&context_, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY,
                          "out of host memory for the program cache");
    }
    *out = program;
    return OPAL_OK;
}

Result GlDevice::graphics_program(const char* vertex_shader, const char* fragment_shader, GLuint* out) {
    const rhi::EmbeddedShader *vertex = nullptr, *fragment = nullptr;
    GLuint unused = 0;
    OPAL_TRY(shader(vertex_shader, rhi::ShaderStage::Vertex, &vertex, &unused));
    OPAL_TRY(shader(fragment_shader, rhi::ShaderStage::Fragment, &fragment, &unused));
    return link(vertex, fragment, out);
}

Result GlDevice::compute_program(const char* compute_shader, GLuint* out) {
    const rhi::EmbeddedShader* compute = nullptr;
    GLuint unused = 0;
    OPAL_TRY(shader(compute_shader, rhi::ShaderStage::Compute, &compute, &unused));
    return link(compute, nullptr, out);
}

// ---- pipelines ----------------------------------------------------------------------------------

// Checks a binding layout against the RHI rules and this context's limits.
static Result check_bindings(const core::Context* ctx, const rhi::BindingLayout& layout, const GlLimits& limits,
                             uint32_t image_units, const char* pipeline) {
    if (layout.slot_count > rhi::kMaxBindings)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "pipeline '%s': %u binding slots; at most %u", pipeline, layout.slot_count, rhi::kMaxBindings);
    if (layout.push_constant_bytes > rhi::kMaxPushConstantBytes || layout.push_constant_bytes % 16 != 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "pipeline '%s': push_constant_bytes %u must be a multiple of 16 and at most %u", pipeline,
                          layout.push_constant_bytes, rhi::kMaxPushConstantBytes);
    bool used[rhi::kMaxBindings] = {};
    for (uint32_t i = 0; i < layout.slot_count; ++i) {
        const rhi::BindingSlot& slot = layout.slots[i];
        if (slot.binding >= rhi::kMaxBindings)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "pipeline '%s': binding %u is outside 0..%u", pipeline, slot.binding, rhi::kMaxBindings - 1);
        if (used[slot.binding])
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "pipeline '%s': binding %u appears twice", pipeline, slot.binding);
        used[slot.binding] = true;
        switch (slot.type) {
            case rhi::BindingType::UniformBuffer:
            case rhi::BindingType::SampledTexture: break;
            case rhi::BindingType::StorageBuffer:
                if (slot.binding >= static_cast<uint32_t>(limits.max_storage_bindings))
                    return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                                      "pipeline '%s': storage buffer binding %u, but this GL has %d", pipeline,
                                      slot.binding, limits.max_storage_bindings);
                break;
            case rhi::BindingType::StorageTexture: {
                // Image units beyond 0..7 are outside the documented state restore.
                if (slot.binding >= image_units)
                    return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                                      "pipeline '%s': storage texture binding %u; the GL backend supports image "
                                      "bindings 0..%u",
                                      pipeline, slot.binding, image_units - 1);
                GlFormat format;
                if (!gl_format(slot.storage_format, &format) || format.image_format == 0)
                    return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                                      "pipeline '%s': storage texture binding %u declares %s, which is not a storage "
                                      "image format (rgba32f, r32f, rgba16f, rgba8)",
                                      pipeline, slot.binding, rhi::format_name(slot.storage_format));
                break;
            }
            default:
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                                  "pipeline '%s': binding %u has type %u, not a BindingType", pipeline, slot.binding,
                                  static_cast<uint32_t>(slot.type));
        }
    }
    return OPAL_OK;
}

static Result check_graphics_desc(const core::Context* ctx, const rhi::GraphicsPipelineDesc& desc, const char* name) {
    auto bad_enum = [&](const char* field, uint32_t value) {
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE,
                          "pipeline '%s': %s is %u, outside its enum", name, field, value);
    };
    if (uint32_t(desc.topology) > uint32_t(rhi::Topology::PointList)) return bad_enum("topology", uint32_t(desc.topology));
    if (uint32_t(desc.depth_compare) > uint32_t(rhi::CompareOp::Always))
        return bad_enum("depth_compare", uint32_t(desc.depth_compare));
    if (uint32_t(desc.cull) > uint32_t(rhi::CullMode::Front)) return bad_enum("cull", uint32_t(desc.cull));
    if (desc.color_count > rhi::kMaxColorTargets)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "pipeline '%s': color_count %u exceeds %u", name, desc.color_count, rhi::kMaxColorTargets);
    for (uint32_t i = 0; i < desc.color_count; ++i) {
        GlFormat format;
        if (!gl_format(desc.color_formats[i], &format) || rhi::is_depth_format(desc.color_formats[i]))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                              "pipeline '%s': color_formats[%u] (%s) is not a colour format", name, i,
                              rhi::format_name(desc.color_formats[i]));
        const rhi::BlendState& blend = desc.blend[i];
        const uint32_t factors[] = {uint32_t(blend.src_color), uint32_t(blend.dst_color), uint32_t(blend.src_alpha),
                                    uint32_t(blend.dst_alpha)};
        for (uint32_t factor : factors)
            if (factor > uint32_t(rhi::BlendFactor::OneMinusDstAlpha)) return bad_enum("a blend factor", factor);
        if (uint32_t(blend.color_op) > uint32_t(rhi::BlendOp::Max)) return bad_enum("blend color_op", uint32_t(blend.color_op));
        if (uint32_t(blend.alpha_op) > uint32_t(rhi::BlendOp::Max)) return bad_enum("blend alpha_op", uint32_t(blend.alpha_op));
        if (blend.write_mask > rhi::kColorAll) return bad_enum("blend write_mask", blend.write_mask);
    }
    if (desc.depth_format != rhi::Format::Undefined && !rhi::is_depth_format(desc.depth_format))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNSUPPORTED_FORMAT,
                          "pipeline '%s': depth_format %s is not a depth format", name, rhi::format_name(desc.depth_format));
    if ((desc.depth_test || desc.depth_write) && desc.depth_format == rhi::Format::Undefined)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "pipeline '%s': depth test or write without a depth_format", name);
    const rhi::VertexLayout& layout = desc.vertex_layout;
    if (layout.attribute_count > rhi::kMaxVertexAttributes)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "pipeline '%s': %u vertex attributes; at most %u", name, layout.attribute_count,
                          rhi::kMaxVertexAttributes);
    if (layout.attribute_count > 0 && (layout.stride == 0 || layout.stride > kMaxStride))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                          "pipeline '%s': vertex stride %u must be in 1..%u", name, layout.stride, kMaxStride);
    for (uint32_t i = 0; i < layout.attribute_count; ++i) {
        const rhi::VertexAttribute& attribute = layout.attributes[i];
        if (uint32_t(attribute.format) > uint32_t(rhi::VertexFormat::UByte4Norm))
            return bad_enum("a vertex attribute format", uint32_t(attribute.format));
        if (attribute.location >= kMaxAttributeLocation || attribute.offset > kMaxRelativeOffset)
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                              "pipeline '%s': attribute %u has location %u (max %u) and offset %u (max %u)", name, i,
                              attribute.location, kMaxAttributeLocation - 1, attribute.offset, kMaxRelativeOffset);
        for (uint32_t j = 0; j < i; ++j)
            if (layout.attributes[j].location == attribute.location)
                return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INTERNAL_RULE,
                                  "pipeline '%s': vertex location %u appears twice", name, attribute.location);
    }
    return OPAL_OK;
}

Result GlDevice::create_graphics_pipeline(const rhi::GraphicsPipelineDesc& desc, Owned<rhi::Pipeline>* out) {
    const core::Context* ctx = &context_;
    if (!out)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "create_graphics_pipeline: out must not be NULL");
    *out = nullptr;
    const char* name = desc.debug_name ? desc.debug_name : "unnamed";
    OPAL_TRY(check_graphics_desc(ctx, desc, name));
    OPAL_TRY(check_bindings(ctx, desc.bindings, limits_, state_limits_.image_units, name));
    drain_host_errors();
    GLuint program = 0;
    OPAL_TRY(graphics_program(desc.vertex_shader, desc.fragment_shader, &program));

    // Core profiles draw only with a VAO bound, so attribute-less pipelines get an empty one.
    GLuint vertex_array = 0;
    gl_.CreateVertexArrays(1, &vertex_array);
    const rhi::VertexLayout& layout = desc.vertex_layout;
    for (uint32_t i = 0; i < layout.attribute_count; ++i) {
        const rhi::VertexAttribute& attribute = layout.attributes[i];
        const AttributeFormat format = attribute_format(attribute.format);
        gl_.EnableVertexArrayAttrib(vertex_array, attribute.location);
        gl_.VertexArrayAttribFormat(vertex_array, attribute.location, format.size, format.type, format.normalized,
                                    attribute.offset);
        gl_.VertexArrayAttribBinding(vertex_array, attribute.location, 0);
    }
    gl_.VertexArrayBindingDivisor(vertex_array, 0, 0);  // per-vertex data; the RHI has no instance rate
    label(GL_VERTEX_ARRAY, vertex_array, desc.debug_name);
    if (Result result = check_errors("glVertexArrayAttribFormat (create_graphics_pipeline)"); result != OPAL_OK) {
        gl_.DeleteVertexArrays(1, &vertex_array);
        return result;
    }

    auto pipeline = core::make_owned<GlPipeline>(context_.allocator(), *this, false, program, vertex_array);
    if (!pipeline) {
        gl_.DeleteVertexArrays(1, &vertex_array);
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory for a pipeline");
    }
    pipeline->topology = primitive_mode(desc.topology);
    pipeline->vertex_stride = layout.stride;
    for (uint32_t i = 0; i < layout.attribute_count; ++i) {
        const AttributeFormat format = attribute_format(layout.attributes[i].format);
        const uint32_t bytes = static_cast<uint32_t>(format.size) * (format.type == GL_FLOAT ? 4u : 1u);
        pipeline->vertex_extent = std::max(pipeline->vertex_extent, layout.attributes[i].offset + bytes);
    }
    pipeline->has_vertex_input = layout.attribute_count > 0;
    pipeline->bindings = desc.bindings;
    pipeline->color_count = desc.color_count;
    for (uint32_t i = 0; i < rhi::kMaxColorTargets; ++i) pipeline->blend[i] = desc.blend[i];
    pipeline->depth_test = desc.depth_test;
    pipeline->depth_write = desc.depth_write;
    pipeline->depth_func = compare_func(desc.depth_compare);
    pipeline->cull = desc.cull;
    *out = core::owned_cast<rhi::Pipeline>(std::move(pipeline));
    return OPAL_OK;
}

Result GlDevice::create_compute_pipeline(const rhi::ComputePipelineDesc& desc, Owned<rhi::Pipeline>* out) {
    const core::Context* ctx = &context_;
    if (!out)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "create_compute_pipeline: out must not be NULL");
    *out = nullptr;
    const char* name = desc.debug_name ? desc.debug_name : "unnamed";
    OPAL_TRY(check_bindings(ctx, desc.bindings, limits_, state_limits_.image_units, name));
    drain_host_errors();
    GLuint program = 0;
    OPAL_TRY(compute_program(desc.compute_shader, &program));
    auto pipeline = core::make_owned<GlPipeline>(context_.allocator(), *this, true, program, 0u);
    if (!pipeline)
        return core::fail(ctx, OPAL_ERROR_OUT_OF_MEMORY, OPAL_MESSAGE_OUT_OF_MEMORY, "out of host memory for a pipeline");
    pipeline->bindings = desc.bindings;
    *out = core::owned_cast<rhi::Pipeline>(std::move(pipeline));
    return OPAL_OK;
}

}  // namespace opal::backends::gl
