#include "backends/gl/gl_state.h"

#include <algorithm>

namespace opal::backends::gl {
namespace {

struct EntrySpec {
    const char* name;
    const char* description;
    StateQuery query;
    GLenum pname;
    uint32_t components;
    StateRange range;
};

constexpr uint32_t range_count(StateRange range) {
    switch (range) {
        case StateRange::One: return 1;
        case StateRange::Buffers: return kSavedBufferBindings;
        case StateRange::TextureUnits: return kSavedTextureUnits;
        case StateRange::ImageUnits: return kSavedImageUnits;
        case StateRange::DrawBuffers: return kSavedDrawBuffers;
        case StateRange::ClipDistances: return kSavedClipDistances;
    }
    return 1;
}

constexpr EntrySpec kSpecs[] = {
#define OPAL_GL_STATE_SPEC(id, description, query, pname, components, range) \
    {#id, description, StateQuery::query, pname, components, StateRange::range},
    OPAL_GL_STATE_LIST(OPAL_GL_STATE_SPEC)
#undef OPAL_GL_STATE_SPEC
};
static_assert(sizeof(kSpecs) / sizeof(kSpecs[0]) == kStateEntryCount, "one spec per state id");

struct Table {
    StateEntry entries[kStateEntryCount];
    uint32_t value_count;
};

constexpr Table make_table() {
    Table table{};
    uint32_t offset = 0;
    for (uint32_t i = 0; i < kStateEntryCount; ++i) {
        const EntrySpec& spec = kSpecs[i];
        const uint32_t count = range_count(spec.range);
        table.entries[i] = StateEntry{spec.name, spec.description, spec.query, spec.pname, spec.components, spec.range, count, offset};
        offset += spec.components * count;
    }
    table.value_count = offset;
    return table;
}

constexpr Table kTable = make_table();
static_assert(kTable.value_count <= StateSnapshot::kMaxValues, "StateSnapshot::kMaxValues is too small");

uint32_t as_uint(double value) { return static_cast<uint32_t>(static_cast<int64_t>(value)); }
GLint as_int(double value) { return static_cast<GLint>(static_cast<int64_t>(value)); }
GLboolean as_bool(double value) { return value != 0.0 ? GL_TRUE : GL_FALSE; }

void set_enabled(const GlFunctions& gl, GLenum cap, double value) {
    if (value != 0.0)
        gl.Enable(cap);
    else
        gl.Disable(cap);
}

void set_enabled_indexed(const GlFunctions& gl, GLenum cap, GLuint index, double value) {
    if (value != 0.0)
        gl.Enablei(cap, index);
    else
        gl.Disablei(cap, index);
}

// Indexed buffer bindings: a binding made with glBindBufferBase reads back start = size = 0.
void restore_indexed_buffers(const GlFunctions& gl, GLenum target, const StateSnapshot& s, StateId name, StateId start,
                             StateId size, uint32_t count) {
    for (uint32_t i = 0; i < count; ++i) {
        const GLuint buffer = as_uint(s.get(name, i));
        const double range_start = s.get(start, i), range_size = s.get(size, i);
        if (buffer == 0 || (range_start == 0.0 && range_size == 0.0))
            gl.BindBufferBase(target, i, buffer);
        else
            gl.BindBufferRange(target, i, buffer, static_cast<GLintptr>(range_start), static_cast<GLsizeiptr>(range_size));
    }
}

}  // namespace

const StateEntry& state_entry(StateId id) { return kTable.entries[static_cast<uint32_t>(id)]; }

uint32_t state_value_count() { return kTable.value_count; }

uint32_t live_count(const StateEntry& entry, const StateLimits& limits) {
    switch (entry.range) {
        case StateRange::One: return 1;
        case StateRange::Buffers: return std::min(entry.count, limits.buffer_bindings);
        case StateRange::TextureUnits: return std::min(entry.count, limits.texture_units);
        case StateRange::ImageUnits: return std::min(entry.count, limits.image_units);
        case StateRange::DrawBuffers: return std::min(entry.count, limits.draw_buffers);
        case StateRange::ClipDistances: return std::min(entry.count, limits.clip_distances);
    }
    return 1;
}

double StateSnapshot::get(StateId id, uint32_t index, uint32_t component) const {
    const StateEntry& entry = state_entry(id);
    return values[entry.offset + index * entry.components + component];
}

StateLimits query_state_limits(const GlFunctions& gl) {
    GLint ubo = 0, ssbo = 0, units = 0, images = 0, draw = 0, clip = 0;
    gl.GetIntegerv(GL_MAX_UNIFORM_BUFFER_BINDINGS, &ubo);
    gl.GetIntegerv(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS, &ssbo);
    gl.GetIntegerv(GL_MAX_COMBINED_TEXTURE_IMAGE_UNITS, &units);
    gl.GetIntegerv(GL_MAX_IMAGE_UNITS, &images);
    gl.GetIntegerv(GL_MAX_DRAW_BUFFERS, &draw);
    gl.GetIntegerv(GL_MAX_CLIP_DISTANCES, &clip);
    auto clamp = [](GLint value, uint32_t most) { return value <= 0 ? 0u : std::min(static_cast<uint32_t>(value), most); };
    StateLimits limits;
    limits.buffer_bindings = std::min(clamp(ubo, kSavedBufferBindings), clamp(ssbo, kSavedBufferBindings));
    limits.texture_units = clamp(units, kSavedTextureUnits);
    limits.image_units = clamp(images, kSavedImageUnits);
    limits.draw_buffers = clamp(draw, kSavedDrawBuffers);
    limits.clip_distances = clamp(clip, kSavedClipDistances);
    return limits;
}

void capture_state(const GlFunctions& gl, const StateLimits& limits, StateSnapshot* out) {
    std::fill(out->values, out->values + StateSnapshot::kMaxValues, 0.0);
    GLint active_texture = GL_TEXTURE0;
    gl.GetIntegerv(GL_ACTIVE_TEXTURE, &active_texture);
    for (uint32_t e = 0; e < kStateEntryCount; ++e) {
        const StateEntry& entry = kTable.entries[e];
        const uint32_t count = live_count(entry, limits);
        for (uint32_t index = 0; index < count; ++index) {
            double* value = out->values + entry.offset + index * entry.components;
            GLint integers[4] = {0, 0, 0, 0};
            GLint64 integers64[4] = {0, 0, 0, 0};
            GLfloat floats[4] = {0, 0, 0, 0};
            GLdouble doubles[4] = {0, 0, 0, 0};
            GLboolean booleans[4] = {GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE};
            switch (entry.query) {
                case StateQuery::Integer: gl.GetIntegerv(entry.pname, integers); break;
                case StateQuery::IntegerIndexed: gl.GetIntegeri_v(entry.pname, index, integers); break;
                case StateQuery::Integer64Indexed: gl.GetInteger64i_v(entry.pname, index, integers64); break;
                case StateQuery::Float: gl.GetFloatv(entry.pname, floats); break;
                case StateQuery::FloatIndexed: gl.GetFloati_v(entry.pname, index, floats); break;
                case StateQuery::Double: gl.GetDoublev(entry.pname, doubles); break;
                case StateQuery::DoubleIndexed: gl.GetDoublei_v(entry.pname, index, doubles); break;
                case StateQuery::BooleanIndexed: gl.GetBooleani_v(entry.pname, index, booleans); break;
                case StateQuery::Enabled: integers[0] = gl.IsEnabled(entry.pname); break;
                case StateQuery::EnabledIndexed: integers[0] = gl.IsEnabledi(entry.pname, index); break;
                case StateQuery::EnabledConsecutive: integers[0] = gl.IsEnabled(entry.pname + index); break;
                case StateQuery::TextureUnit:
                    gl.ActiveTexture(GL_TEXTURE0 + index);
                    gl.GetIntegerv(entry.pname, integers);
                    break;
            }
            for (uint32_t c = 0; c < entry.components; ++c) {
                switch (entry.query) {
                    case StateQuery::Integer64Indexed: value[c] = static_cast<double>(integers64[c]); break;
                    case StateQuery::Float:
                    case StateQuery::FloatIndexed: value[c] = floats[c]; break;
                    case StateQuery::Double:
                    case StateQuery::DoubleIndexed: value[c] = doubles[c]; break;
                    case StateQuery::BooleanIndexed: value[c] = booleans[c] ? 1.0 : 0.0; break;
                    default: value[c] = integers[c]; break;
                }
            }
        }
    }
    gl.ActiveTexture(static_cast<GLenum>(active_texture));
}

void restore_state(const GlFunctions& gl, const StateLimits& limits, const StateSnapshot& s) {
    using S = StateId;
    // Buffers. Indexed binds also set the generic binding, so the generic one comes last.
    restore_indexed_buffers(gl, GL_UNIFORM_BUFFER, s, S::UniformBufferIndexed, S::UniformBufferStart,
                            S::UniformBufferSize, limits.buffer_bindings);
    restore_indexed_buffers(gl, GL_SHADER_STORAGE_BUFFER, s, S::StorageBufferIndexed, S::StorageBufferStart,
                            S::StorageBufferSize, limits.buffer_bindings);
    gl.BindBuffer(GL_UNIFORM_BUFFER, as_uint(s.get(S::UniformBuffer)));
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, as_uint(s.get(S::StorageBuffer)));
    gl.BindBuffer(GL_ARRAY_BUFFER, as_uint(s.get(S::ArrayBuffer)));
    gl.BindBuffer(GL_PIXEL_PACK_BUFFER, as_uint(s.get(S::PixelPackBuffer)));
    gl.BindBuffer(GL_PIXEL_UNPACK_BUFFER, as_uint(s.get(S::PixelUnpackBuffer)));

    // Program and vertex array. Opal edits only its own VAOs (DSA), so the host VAO's element
    // buffer is normally intact; it is set back anyway, through DSA because core profiles have
    // no VAO to bind it to when the host left VAO 0 bound.
    gl.UseProgram(as_uint(s.get(S::CurrentProgram)));
    const GLuint vertex_array = as_uint(s.get(S::VertexArray));
    gl.BindVertexArray(vertex_array);
    if (vertex_array != 0) gl.VertexArrayElementBuffer(vertex_array, as_uint(s.get(S::ElementBuffer)));

    // Textures and samplers per unit, then the active unit.
    for (uint32_t unit = 0; unit < limits.texture_units; ++unit) {
        gl.ActiveTexture(GL_TEXTURE0 + unit);
        gl.BindTexture(GL_TEXTURE_2D, as_uint(s.get(S::Texture2D, unit)));
        gl.BindTexture(GL_TEXTURE_3D, as_uint(s.get(S::Texture3D, unit)));
        gl.BindTexture(GL_TEXTURE_CUBE_MAP, as_uint(s.get(S::TextureCube, unit)));
        gl.BindTexture(GL_TEXTURE_2D_ARRAY, as_uint(s.get(S::Texture2DArray, unit)));
        gl.BindSampler(unit, as_uint(s.get(S::Sampler, unit)));
    }
    gl.ActiveTexture(static_cast<GLenum>(as_uint(s.get(S::ActiveTexture))));
    for (uint32_t unit = 0; unit < limits.image_units; ++unit)
        gl.BindImageTexture(unit, as_uint(s.get(S::ImageName, unit)), as_int(s.get(S::ImageLevel, unit)),
                            as_bool(s.get(S::ImageLayered, unit)), as_int(s.get(S::ImageLayer, unit)),
                            static_cast<GLenum>(as_uint(s.get(S::ImageAccess, unit))),
                            static_cast<GLenum>(as_uint(s.get(S::ImageFormat, unit))));

    // Framebuffers and the rectangle state of viewport 0 (the only one Opal sets).
    gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, as_uint(s.get(S::DrawFramebuffer)));
    gl.BindFramebuffer(GL_READ_FRAMEBUFFER, as_uint(s.get(S::ReadFramebuffer)));
    gl.ViewportIndexedf(0, static_cast<GLfloat>(s.get(S::Viewport, 0, 0)), static_cast<GLfloat>(s.get(S::Viewport, 0, 1)),
                        static_cast<GLfloat>(s.get(S::Viewport, 0, 2)), static_cast<GLfloat>(s.get(S::Viewport, 0, 3)));
    gl.DepthRangeIndexed(0, s.get(S::DepthRange, 0, 0), s.get(S::DepthRange, 0, 1));
    gl.ScissorIndexed(0, as_int(s.get(S::ScissorBox, 0, 0)), as_int(s.get(S::ScissorBox, 0, 1)),
                      as_int(s.get(S::ScissorBox, 0, 2)), as_int(s.get(S::ScissorBox, 0, 3)));
    set_enabled_indexed(gl, GL_SCISSOR_TEST, 0, s.get(S::ScissorTest));

    // Blending and colour masks per draw buffer.
    for (uint32_t i = 0; i < limits.draw_buffers; ++i) {
        set_enabled_indexed(gl, GL_BLEND, i, s.get(S::Blend, i));
        gl.BlendFuncSeparatei(i, static_cast<GLenum>(as_uint(s.get(S::BlendSrcRgb, i))),
                              static_cast<GLenum>(as_uint(s.get(S::BlendDstRgb, i))),
                              static_cast<GLenum>(as_uint(s.get(S::BlendSrcAlpha, i))),
                              static_cast<GLenum>(as_uint(s.get(S::BlendDstAlpha, i))));
        gl.BlendEquationSeparatei(i, static_cast<GLenum>(as_uint(s.get(S::BlendEquationRgb, i))),
                                  static_cast<GLenum>(as_uint(s.get(S::BlendEquationAlpha, i))));
        gl.ColorMaski(i, as_bool(s.get(S::ColorMask, i, 0)), as_bool(s.get(S::ColorMask, i, 1)),
                      as_bool(s.get(S::ColorMask, i, 2)), as_bool(s.get(S::ColorMask, i, 3)));
    }
    gl.BlendColor(static_cast<GLfloat>(s.get(S::BlendColor, 0, 0)), static_cast<GLfloat>(s.get(S::BlendColor, 0, 1)),
                  static_cast<GLfloat>(s.get(S::BlendColor, 0, 2)), static_cast<GLfloat>(s.get(S::BlendColor, 0, 3)));

    // Depth and stencil.
    set_enabled(gl, GL_DEPTH_TEST, s.get(S::DepthTest));
    gl.DepthFunc(static_cast<GLenum>(as_uint(s.get(S::DepthFunc))));
    gl.DepthMask(as_bool(s.get(S::DepthMask)));
    set_enabled(gl, GL_STENCIL_TEST, s.get(S::StencilTest));
    // GL reads the stencil reference back clamped to the draw framebuffer's stencil bits, so the
    // saved value can be less than the host's. Opal never sets the stencil function: when the
    // (equally clamped) current value matches, the host's exact setting is left alone.
    const struct {
        GLenum face, func_pname, ref_pname, mask_pname;
        StateId func, ref, mask;
    } stencil_faces[] = {
        {GL_FRONT, GL_STENCIL_FUNC, GL_STENCIL_REF, GL_STENCIL_VALUE_MASK, S::StencilFunc, S::StencilRef, S::StencilValueMask},
        {GL_BACK, GL_STENCIL_BACK_FUNC, GL_STENCIL_BACK_REF, GL_STENCIL_BACK_VALUE_MASK, S::StencilBackFunc,
         S::StencilBackRef, S::StencilBackValueMask},
    };
    for (const auto& face : stencil_faces) {
        GLint func = 0, ref = 0, mask = 0;
        gl.GetIntegerv(face.func_pname, &func);
        gl.GetIntegerv(face.ref_pname, &ref);
        gl.GetIntegerv(face.mask_pname, &mask);
        if (func == as_int(s.get(face.func)) && ref == as_int(s.get(face.ref)) && mask == as_int(s.get(face.mask))) continue;
        gl.StencilFuncSeparate(face.face, static_cast<GLenum>(as_uint(s.get(face.func))), as_int(s.get(face.ref)),
                               as_uint(s.get(face.mask)));
    }
    gl.StencilOpSeparate(GL_FRONT, static_cast<GLenum>(as_uint(s.get(S::StencilFail))),
                         static_cast<GLenum>(as_uint(s.get(S::StencilDepthFail))),
                         static_cast<GLenum>(as_uint(s.get(S::StencilDepthPass))));
    gl.StencilOpSeparate(GL_BACK, static_cast<GLenum>(as_uint(s.get(S::StencilBackFail))),
                         static_cast<GLenum>(as_uint(s.get(S::StencilBackDepthFail))),
                         static_cast<GLenum>(as_uint(s.get(S::StencilBackDepthPass))));
    gl.StencilMaskSeparate(GL_FRONT, as_uint(s.get(S::StencilWriteMask)));
    gl.StencilMaskSeparate(GL_BACK, as_uint(s.get(S::StencilBackWriteMask)));

    // Rasterisation.
    set_enabled(gl, GL_CULL_FACE, s.get(S::CullFace));
    gl.CullFace(static_cast<GLenum>(as_uint(s.get(S::CullFaceMode))));
    gl.FrontFace(static_cast<GLenum>(as_uint(s.get(S::FrontFace))));
    // Core profiles keep one polygon mode for both faces.
    gl.PolygonMode(GL_FRONT_AND_BACK, static_cast<GLenum>(as_uint(s.get(S::PolygonMode, 0, 0))));
    set_enabled(gl, GL_POLYGON_OFFSET_FILL, s.get(S::PolygonOffsetFill));
    set_enabled(gl, GL_POLYGON_OFFSET_LINE, s.get(S::PolygonOffsetLine));
    set_enabled(gl, GL_POLYGON_OFFSET_POINT, s.get(S::PolygonOffsetPoint));
    gl.PolygonOffset(static_cast<GLfloat>(s.get(S::PolygonOffsetFactor)), static_cast<GLfloat>(s.get(S::PolygonOffsetUnits)));
    gl.ProvokingVertex(static_cast<GLenum>(as_uint(s.get(S::ProvokingVertex))));
    set_enabled(gl, GL_PRIMITIVE_RESTART, s.get(S::PrimitiveRestart));
    set_enabled(gl, GL_PRIMITIVE_RESTART_FIXED_INDEX, s.get(S::PrimitiveRestartFixedIndex));
    set_enabled(gl, GL_FRAMEBUFFER_SRGB, s.get(S::FramebufferSrgb));
    set_enabled(gl, GL_RASTERIZER_DISCARD, s.get(S::RasterizerDiscard));
    set_enabled(gl, GL_MULTISAMPLE, s.get(S::Multisample));
    gl.ClipControl(static_cast<GLenum>(as_uint(s.get(S::ClipOrigin))), static_cast<GLenum>(as_uint(s.get(S::ClipDepthMode))));

    // Fixed-function state outside pipelines (apply_fixed_state's list): plain enables, whose
    // table entry names the cap.
    const StateId caps[] = {S::ColorLogicOp, S::DepthClamp, S::SampleAlphaToCoverage, S::SampleAlphaToOne,
                            S::SampleCoverage, S::SampleMask, S::SampleShading, S::Dither, S::TextureCubeMapSeamless,
                            S::ProgramPointSize, S::LineSmooth, S::PolygonSmooth};
    for (StateId id : caps) set_enabled(gl, state_entry(id).pname, s.get(id));
    for (uint32_t i = 0; i < limits.clip_distances; ++i) set_enabled(gl, GL_CLIP_DISTANCE0 + i, s.get(S::ClipDistance, i));
    gl.PointSize(static_cast<GLfloat>(s.get(S::PointSize)));
    gl.LineWidth(static_cast<GLfloat>(s.get(S::LineWidth)));

    // Clear values.
    gl.ClearColor(static_cast<GLfloat>(s.get(S::ClearColor, 0, 0)), static_cast<GLfloat>(s.get(S::ClearColor, 0, 1)),
                  static_cast<GLfloat>(s.get(S::ClearColor, 0, 2)), static_cast<GLfloat>(s.get(S::ClearColor, 0, 3)));
    gl.ClearDepth(s.get(S::ClearDepth));
    gl.ClearStencil(as_int(s.get(S::ClearStencil)));

    // Pixel store.
    const struct {
        GLenum pname;
        StateId id;
    } pixel_store[] = {
        {GL_PACK_ALIGNMENT, S::PackAlignment},         {GL_PACK_ROW_LENGTH, S::PackRowLength},
        {GL_PACK_IMAGE_HEIGHT, S::PackImageHeight},    {GL_PACK_SKIP_PIXELS, S::PackSkipPixels},
        {GL_PACK_SKIP_ROWS, S::PackSkipRows},          {GL_PACK_SKIP_IMAGES, S::PackSkipImages},
        {GL_PACK_SWAP_BYTES, S::PackSwapBytes},        {GL_PACK_LSB_FIRST, S::PackLsbFirst},
        {GL_UNPACK_ALIGNMENT, S::UnpackAlignment},     {GL_UNPACK_ROW_LENGTH, S::UnpackRowLength},
        {GL_UNPACK_IMAGE_HEIGHT, S::UnpackImageHeight},{GL_UNPACK_SKIP_PIXELS, S::UnpackSkipPixels},
        {GL_UNPACK_SKIP_ROWS, S::UnpackSkipRows},      {GL_UNPACK_SKIP_IMAGES, S::UnpackSkipImages},
        {GL_UNPACK_SWAP_BYTES, S::UnpackSwapBytes},    {GL_UNPACK_LSB_FIRST, S::UnpackLsbFirst},
    };
    for (const auto& entry : pixel_store) gl.PixelStorei(entry.pname, as_int(s.get(entry.id)));
}

void apply_fixed_state(const GlFunctions& gl, const StateLimits& limits) {
    const GLenum off[] = {GL_COLOR_LOGIC_OP,  GL_DEPTH_CLAMP, GL_SAMPLE_ALPHA_TO_COVERAGE, GL_SAMPLE_ALPHA_TO_ONE,
                          GL_SAMPLE_COVERAGE, GL_SAMPLE_MASK, GL_SAMPLE_SHADING,          GL_DITHER,
                          GL_PROGRAM_POINT_SIZE, GL_LINE_SMOOTH, GL_POLYGON_SMOOTH,   GL_POLYGON_OFFSET_FILL,
                          GL_POLYGON_OFFSET_LINE, GL_POLYGON_OFFSET_POINT};
    for (GLenum cap : off) gl.Disable(cap);
    gl.PolygonOffset(0.0f, 0.0f);
    gl.ProvokingVertex(GL_FIRST_VERTEX_CONVENTION);  // Vulkan's
    for (uint32_t i = 0; i < limits.clip_distances; ++i) gl.Disable(GL_CLIP_DISTANCE0 + i);
    gl.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);  // Vulkan always filters across cube faces
    gl.PointSize(1.0f);
    gl.LineWidth(1.0f);
}

}  // namespace opal::backends::gl
