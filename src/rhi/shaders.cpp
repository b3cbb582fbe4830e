#include "core/context.h"
#include "rhi/rhi.h"

namespace opal::rhi {

const char* shader_stage_name(ShaderStage stage) {
    switch (stage) {
        case ShaderStage::Vertex: return "vertex";
        case ShaderStage::Fragment: return "fragment";
        case ShaderStage::Compute: return "compute";
    }
    return "unknown";
}

Result find_stage_shader(const core::Context& context, const char* name, ShaderStage stage,
                         const EmbeddedShader** out) {
    *out = nullptr;
    if (!name)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT,
                          "the %s shader name must not be NULL", shader_stage_name(stage));
    const EmbeddedShader* shader = find_shader(name);
    if (!shader || !shader->glsl || !shader->spirv || shader->spirv_words == 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_SHADER_FAILED,
                          "no embedded shader named \"%s\" in this build", name);
    if (shader->stage != stage)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_SHADER_FAILED,
                          "shader \"%s\" is a %s shader, used as the %s stage", name, shader_stage_name(shader->stage),
                          shader_stage_name(stage));
    *out = shader;
    return OPAL_OK;
}

}  // namespace opal::rhi
