// The GL state Opal saves on entry and restores on exit: the list documented in
// include/opal/opal_gl.h, in exactly one place.
//
// OPAL_GL_STATE_LIST describes how to query every entry. capture_state() walks it generically,
// restore_state() sets every entry back, and tests iterate the same table to compare the host's
// state before and after Opal's calls entry by entry.
#pragma once

#include "backends/gl/gl_functions.h"

#include <cstddef>
#include <cstdint>

namespace opal::backends::gl {

// How an entry is read back.
enum class StateQuery : uint8_t {
    Integer,         // glGetIntegerv(pname), `components` values
    IntegerIndexed,  // glGetIntegeri_v(pname, index) for each index
    Integer64Indexed,// glGetInteger64i_v(pname, index)
    Float,           // glGetFloatv(pname)
    FloatIndexed,    // glGetFloati_v(pname, index)
    Double,          // glGetDoublev(pname)
    DoubleIndexed,   // glGetDoublei_v(pname, index)
    BooleanIndexed,  // glGetBooleani_v(pname, index)
    Enabled,         // glIsEnabled(pname)
    EnabledIndexed,  // glIsEnabledi(pname, index)
    EnabledConsecutive, // glIsEnabled(pname + index): caps with one enum each, e.g. GL_CLIP_DISTANCE0..7
    TextureUnit,     // glActiveTexture(GL_TEXTURE0 + index); glGetIntegerv(pname)
};

// Index ranges: how many units/bindings of each indexed kind are saved (the documented list).
// Where the implementation has fewer, the rest is neither saved nor restored nor used by Opal.
constexpr uint32_t kSavedBufferBindings = 16;   // uniform and shader-storage indexed bindings 0..15
constexpr uint32_t kSavedTextureUnits = 16;     // texture/sampler units 0..15
constexpr uint32_t kSavedImageUnits = 8;        // image units 0..7
constexpr uint32_t kSavedDrawBuffers = 4;       // per-draw-buffer blend and colour mask (= rhi::kMaxColorTargets)
constexpr uint32_t kSavedClipDistances = 8;     // GL_CLIP_DISTANCE0..7 (GL guarantees 8)

// Which indices an entry covers.
enum class StateRange : uint8_t {
    One,           // not indexed
    Buffers,       // uniform/shader-storage bindings 0..15
    TextureUnits,  // texture units 0..15
    ImageUnits,    // image units 0..7
    DrawBuffers,   // draw buffers 0..3
    ClipDistances, // GL_CLIP_DISTANCE0..7
};

// X(id, description, query, pname, components per index, range)
#define OPAL_GL_STATE_LIST(X)                                                                              \
    X(CurrentProgram, "current program", Integer, GL_CURRENT_PROGRAM, 1, One)                                \
    X(VertexArray, "vertex array", Integer, GL_VERTEX_ARRAY_BINDING, 1, One)                                  \
    X(ArrayBuffer, "GL_ARRAY_BUFFER", Integer, GL_ARRAY_BUFFER_BINDING, 1, One)                               \
    X(ElementBuffer, "element buffer of the bound VAO", Integer, GL_ELEMENT_ARRAY_BUFFER_BINDING, 1, One)     \
    X(UniformBuffer, "generic uniform buffer", Integer, GL_UNIFORM_BUFFER_BINDING, 1, One)                    \
    X(UniformBufferIndexed, "uniform buffer binding", IntegerIndexed, GL_UNIFORM_BUFFER_BINDING, 1, Buffers) \
    X(UniformBufferStart, "uniform buffer start", Integer64Indexed, GL_UNIFORM_BUFFER_START, 1, Buffers) \
    X(UniformBufferSize, "uniform buffer size", Integer64Indexed, GL_UNIFORM_BUFFER_SIZE, 1, Buffers) \
    X(StorageBuffer, "generic shader-storage buffer", Integer, GL_SHADER_STORAGE_BUFFER_BINDING, 1, One)      \
    X(StorageBufferIndexed, "shader-storage buffer binding", IntegerIndexed, GL_SHADER_STORAGE_BUFFER_BINDING, 1, Buffers) \
    X(StorageBufferStart, "shader-storage buffer start", Integer64Indexed, GL_SHADER_STORAGE_BUFFER_START, 1, Buffers) \
    X(StorageBufferSize, "shader-storage buffer size", Integer64Indexed, GL_SHADER_STORAGE_BUFFER_SIZE, 1, Buffers) \
    X(PixelPackBuffer, "pixel pack buffer", Integer, GL_PIXEL_PACK_BUFFER_BINDING, 1, One)                    \
    X(PixelUnpackBuffer, "pixel unpack buffer", Integer, GL_PIXEL_UNPACK_BUFFER_BINDING, 1, One)              \
    X(ActiveTexture, "active texture unit", Integer, GL_ACTIVE_TEXTURE, 1, One)                               \
    X(Texture2D, "2D texture binding", TextureUnit, GL_TEXTURE_BINDING_2D, 1, TextureUnits)           \
    X(Texture3D, "3D texture binding", TextureUnit, GL_TEXTURE_BINDING_3D, 1, TextureUnits)           \
    X(TextureCube, "cube texture binding", TextureUnit, GL_TEXTURE_BINDING_CUBE_MAP, 1, TextureUnits) \
    X(Texture2DArray, "2D-array texture binding", TextureUnit, GL_TEXTURE_BINDING_2D_ARRAY, 1, TextureUnits) \
    X(Sampler, "sampler binding", TextureUnit, GL_SAMPLER_BINDING, 1, TextureUnits)                   \
    X(ImageName, "image unit texture", IntegerIndexed, GL_IMAGE_BINDING_NAME, 1, ImageUnits)          \
    X(ImageLevel, "image unit level", IntegerIndexed, GL_IMAGE_BINDING_LEVEL, 1, ImageUnits)          \
    X(ImageLayered, "image unit layered", IntegerIndexed, GL_IMAGE_BINDING_LAYERED, 1, ImageUnits)    \
    X(ImageLayer, "image unit layer", IntegerIndexed, GL_IMAGE_BINDING_LAYER, 1, ImageUnits)          \
    X(ImageAccess, "image unit access", IntegerIndexed, GL_IMAGE_BINDING_ACCESS, 1, ImageUnits)       \
    X(ImageFormat, "image unit format", IntegerIndexed, GL_IMAGE_BINDING_FORMAT, 1, ImageUnits)       \
    X(DrawFramebuffer, "draw framebuffer", Integer, GL_DRAW_FRAMEBUFFER_BINDING, 1, One)                     \
    X(ReadFramebuffer, "read framebuffer", Integer, GL_READ_FRAMEBUFFER_BINDING, 1, One)                     \
    X(Viewport, "viewport", FloatIndexed, GL_VIEWPORT, 4, One)                                                \
    X(DepthRange, "depth range", DoubleIndexed, GL_DEPTH_RANGE, 2, One)                                       \
    X(ScissorBox, "scissor box", IntegerIndexed, GL_SCISSOR_BOX, 4, One)                                      \
    X(ScissorTest, "scissor test", EnabledIndexed, GL_SCISSOR_TEST, 1, One)                                   \
    X(Blend, "blend enable", EnabledIndexed, GL_BLEND, 1, DrawBuffers)                                \
    X(BlendSrcRgb, "blend source RGB", IntegerIndexed, GL_BLEND_SRC_RGB, 1, DrawBuffers)              \
    X(BlendDstRgb, "blend destination RGB", IntegerIndexed, GL_BLEND_DST_RGB, 1, DrawBuffers)         \
    X(BlendSrcAlpha, "blend source alpha", IntegerIndexed, GL_BLEND_SRC_ALPHA, 1, DrawBuffers)        \
    X(BlendDstAlpha, "blend destination alpha", IntegerIndexed, GL_BLEND_DST_ALPHA, 1, DrawBuffers)   \
    X(BlendEquationRgb, "blend equation RGB", IntegerIndexed, GL_BLEND_EQUATION_RGB, 1, DrawBuffers)  \
    X(BlendEquationAlpha, "blend equation alpha", IntegerIndexed, GL_BLEND_EQUATION_ALPHA, 1, DrawBuffers) \
    X(BlendColor, "blend constant colour", Float, GL_BLEND_COLOR, 4, One)                                     \
    X(ColorMask, "colour mask", BooleanIndexed, GL_COLOR_WRITEMASK, 4, DrawBuffers)                   \
    X(DepthTest, "depth test", Enabled, GL_DEPTH_TEST, 1, One)                                                \
    X(DepthFunc, "depth func", Integer, GL_DEPTH_FUNC, 1, One)                                                \
    X(DepthMask, "depth mask", Integer, GL_DEPTH_WRITEMASK, 1, One)                                           \
    X(StencilTest, "stencil test", Enabled, GL_STENCIL_TEST, 1, One)                                          \
    X(StencilFunc, "stencil func", Integer, GL_STENCIL_FUNC, 1, One)                                          \
    X(StencilRef, "stencil ref", Integer, GL_STENCIL_REF, 1, One)                                             \
    X(StencilValueMask, "stencil value mask", Integer, GL_STENCIL_VALUE_MASK, 1, One)                         \
    X(StencilFail, "stencil fail op", Integer, GL_STENCIL_FAIL, 1, One)                                       \
    X(StencilDepthFail, "stencil depth-fail op", Integer, GL_STENCIL_PASS_DEPTH_FAIL, 1, One)                 \
    X(StencilDepthPass, "stencil depth-pass op", Integer, GL_STENCIL_PASS_DEPTH_PASS, 1, One)                 \
    X(StencilWriteMask, "stencil write mask", Integer, GL_STENCIL_WRITEMASK, 1, One)                          \
    X(StencilBackFunc, "back stencil func", Integer, GL_STENCIL_BACK_FUNC, 1, One)                            \
    X(StencilBackRef, "back stencil ref", Integer, GL_STENCIL_BACK_REF, 1, One)                               \
    X(StencilBackValueMask, "back stencil value mask", Integer, GL_STENCIL_BACK_VALUE_MASK, 1, One)           \
    X(StencilBackFail, "back stencil fail op", Integer, GL_STENCIL_BACK_FAIL, 1, One)                         \
    X(StencilBackDepthFail, "back stencil depth-fail op", Integer, GL_STENCIL_BACK_PASS_DEPTH_FAIL, 1, One)   \
    X(StencilBackDepthPass, "back stencil depth-pass op", Integer, GL_STENCIL_BACK_PASS_DEPTH_PASS, 1, One)   \
    X(StencilBackWriteMask, "back stencil write mask", Integer, GL_STENCIL_BACK_WRITEMASK, 1, One)            \
    X(CullFace, "cull face enable", Enabled, GL_CULL_FACE, 1, One)                                            \
    X(CullFaceMode, "cull face mode", Integer, GL_CULL_FACE_MODE, 1, One)                                     \
    X(FrontFace, "front face", Integer, GL_FRONT_FACE, 1, One)                                                \
    X(PolygonMode, "polygon mode", Integer, GL_POLYGON_MODE, 2, One)                                          \
    X(PolygonOffsetFill, "polygon offset fill", Enabled, GL_POLYGON_OFFSET_FILL, 1, One)                      \
    X(PolygonOffsetLine, "polygon offset line", Enabled, GL_POLYGON_OFFSET_LINE, 1, One)                      \
    X(PolygonOffsetPoint, "polygon offset point", Enabled, GL_POLYGON_OFFSET_POINT, 1, One)                   \
    X(PolygonOffsetFactor, "polygon offset factor", Float, GL_POLYGON_OFFSET_FACTOR, 1, One)                  \
    X(PolygonOffsetUnits, "polygon offset units", Float, GL_POLYGON_OFFSET_UNITS, 1, One)                     \
    X(ProvokingVertex, "provoking vertex", Integer, GL_PROVOKING_VERTEX, 1, One)                              \
    X(PrimitiveRestart, "primitive restart", Enabled, GL_PRIMITIVE_RESTART, 1, One)                           \
    X(PrimitiveRestartFixedIndex, "primitive restart (fixed index)", Enabled, GL_PRIMITIVE_RESTART_FIXED_INDEX, 1, One) \
    X(FramebufferSrgb, "framebuffer sRGB", Enabled, GL_FRAMEBUFFER_SRGB, 1, One)                              \
    X(RasterizerDiscard, "rasterizer discard", Enabled, GL_RASTERIZER_DISCARD, 1, One)                        \
    X(Multisample, "multisample", Enabled, GL_MULTISAMPLE, 1, One)                                            \
    X(ColorLogicOp, "colour logic op", Enabled, GL_COLOR_LOGIC_OP, 1, One)                                    \
    X(DepthClamp, "depth clamp", Enabled, GL_DEPTH_CLAMP, 1, One)                                             \
    X(SampleAlphaToCoverage, "sample alpha to coverage", Enabled, GL_SAMPLE_ALPHA_TO_COVERAGE, 1, One)        \
    X(SampleAlphaToOne, "sample alpha to one", Enabled, GL_SAMPLE_ALPHA_TO_ONE, 1, One)                       \
    X(SampleCoverage, "sample coverage", Enabled, GL_SAMPLE_COVERAGE, 1, One)                                 \
    X(SampleMask, "sample mask", Enabled, GL_SAMPLE_MASK, 1, One)                                             \
    X(SampleShading, "sample shading", Enabled, GL_SAMPLE_SHADING, 1, One)                                    \
    X(ClipDistance, "clip distance enable", EnabledConsecutive, GL_CLIP_DISTANCE0, 1, ClipDistances)          \
    X(Dither, "dither", Enabled, GL_DITHER, 1, One)                                                           \
    X(TextureCubeMapSeamless, "seamless cube map filtering", Enabled, GL_TEXTURE_CUBE_MAP_SEAMLESS, 1, One)   \
    X(ProgramPointSize, "program point size", Enabled, GL_PROGRAM_POINT_SIZE, 1, One)                         \
    X(PointSize, "point size", Float, GL_POINT_SIZE, 1, One)                                                  \
    X(LineWidth, "line width", Float, GL_LINE_WIDTH, 1, One)                                                  \
    X(LineSmooth, "line smooth", Enabled, GL_LINE_SMOOTH, 1, One)                                             \
    X(PolygonSmooth, "polygon smooth", Enabled, GL_POLYGON_SMOOTH, 1, One)                                    \
    X(ClipOrigin, "clip control origin", Integer, GL_CLIP_ORIGIN, 1, One)                                     \
    X(ClipDepthMode, "clip control depth mode", Integer, GL_CLIP_DEPTH_MODE, 1, One)                          \
    X(ClearColor, "clear colour", Float, GL_COLOR_CLEAR_VALUE, 4, One)                                        \
    X(ClearDepth, "clear depth", Double, GL_DEPTH_CLEAR_VALUE, 1, One)                                        \
    X(ClearStencil, "clear stencil", Integer, GL_STENCIL_CLEAR_VALUE, 1, One)                                 \
    X(PackAlignment, "GL_PACK_ALIGNMENT", Integer, GL_PACK_ALIGNMENT, 1, One)                                 \
    X(PackRowLength, "GL_PACK_ROW_LENGTH", Integer, GL_PACK_ROW_LENGTH, 1, One)                               \
    X(PackImageHeight, "GL_PACK_IMAGE_HEIGHT", Integer, GL_PACK_IMAGE_HEIGHT, 1, One)                         \
    X(PackSkipPixels, "GL_PACK_SKIP_PIXELS", Integer, GL_PACK_SKIP_PIXELS, 1, One)                            \
    X(PackSkipRows, "GL_PACK_SKIP_ROWS", Integer, GL_PACK_SKIP_ROWS, 1, One)                                  \
    X(PackSkipImages, "GL_PACK_SKIP_IMAGES", Integer, GL_PACK_SKIP_IMAGES, 1, One)                            \
    X(PackSwapBytes, "GL_PACK_SWAP_BYTES", Integer, GL_PACK_SWAP_BYTES, 1, One)                               \
    X(PackLsbFirst, "GL_PACK_LSB_FIRST", Integer, GL_PACK_LSB_FIRST, 1, One)                                  \
    X(UnpackAlignment, "GL_UNPACK_ALIGNMENT", Integer, GL_UNPACK_ALIGNMENT, 1, One)                           \
    X(UnpackRowLength, "GL_UNPACK_ROW_LENGTH", Integer, GL_UNPACK_ROW_LENGTH, 1, One)                         \
    X(UnpackImageHeight, "GL_UNPACK_IMAGE_HEIGHT", Integer, GL_UNPACK_IMAGE_HEIGHT, 1, One)                   \
    X(UnpackSkipPixels, "GL_UNPACK_SKIP_PIXELS", Integer, GL_UNPACK_SKIP_PIXELS, 1, One)                      \
    X(UnpackSkipRows, "GL_UNPACK_SKIP_ROWS", Integer, GL_UNPACK_SKIP_ROWS, 1, One)                            \
    X(UnpackSkipImages, "GL_UNPACK_SKIP_IMAGES", Integer, GL_UNPACK_SKIP_IMAGES, 1, One)                      \
    X(UnpackSwapBytes, "GL_UNPACK_SWAP_BYTES", Integer, GL_UNPACK_SWAP_BYTES, 1, One)                         \
    X(UnpackLsbFirst, "GL_UNPACK_LSB_FIRST", Integer, GL_UNPACK_LSB_FIRST, 1, One)

enum class StateId : uint32_t {
#define OPAL_GL_STATE_ID(id, description, query, pname, components, range) id,
    OPAL_GL_STATE_LIST(OPAL_GL_STATE_ID)
#undef OPAL_GL_STATE_ID
    Count
};

struct StateEntry {
    const char* name;         // the id as written in the table, e.g. "StencilBackRef"
    const char* description;  // the words of the documented list
    StateQuery query;
    GLenum pname;
    uint32_t components;      // values per index
    StateRange range;
    uint32_t count;           // indices of the documented list (units, bindings, draw buffers); 1 when not indexed
    uint32_t offset;          // first value of this entry in StateSnapshot::values
};

constexpr uint32_t kStateEntryCount = static_cast<uint32_t>(StateId::Count);

// The table, with offsets into the snapshot filled in.
const StateEntry& state_entry(StateId id);
inline const StateEntry& state_entry(uint32_t index) { return state_entry(static_cast<StateId>(index)); }
uint32_t state_value_count();

// How many indices of each indexed kind this context has (the implementation may have fewer
// shader-storage bindings or image units than the documented list names).
struct StateLimits {
    uint32_t buffer_bindings = kSavedBufferBindings;  // min(16, MAX_SHADER_STORAGE_BUFFER_BINDINGS, MAX_UNIFORM_BUFFER_BINDINGS)
    uint32_t texture_units = kSavedTextureUnits;      // min(16, MAX_COMBINED_TEXTURE_IMAGE_UNITS)
    uint32_t image_units = kSavedImageUnits;          // min(8, MAX_IMAGE_UNITS)
    uint32_t draw_buffers = kSavedDrawBuffers;        // min(4, MAX_DRAW_BUFFERS)
    uint32_t clip_distances = kSavedClipDistances;    // min(8, MAX_CLIP_DISTANCES)
};
StateLimits query_state_limits(const GlFunctions& gl);
// The indices of `entry` that exist in a context with `limits` (at most entry.count).
uint32_t live_count(const StateEntry& entry, const StateLimits& limits);

// Every value as a double: GL names, enums, sizes below 2^53 and floats all round-trip exactly,
// so one array serves all queries and comparisons are exact.
struct StateSnapshot {
    static constexpr uint32_t kMaxValues = 512;
    double values[kMaxValues];
    double get(StateId id, uint32_t index = 0, uint32_t component = 0) const;
};

// Reads every entry (indices beyond `limits` read as 0). Leaves the active texture unit as found.
void capture_state(const GlFunctions& gl, const StateLimits& limits, StateSnapshot* out);
// Sets every entry back to `snapshot`.
void restore_state(const GlFunctions& gl, const StateLimits& limits, const StateSnapshot& snapshot);

// The listed states no pipeline or pass describes, set to the values Opal's output assumes
// (Vulkan's fixed behaviour): no logic op, depth clamp, dither, smoothing, clip distances,
// polygon offset (of any mode: some drivers apply the line and point offsets to filled
// triangles) or sample coverage/mask/shading tricks; seamless cube maps; the first vertex as
// the provoking vertex (Vulkan's convention); points of size 1 (shaders do not write
// gl_PointSize) and lines of width 1. Render passes and dispatches call it first.
void apply_fixed_state(const GlFunctions& gl, const StateLimits& limits);

}  // namespace opal::backends::gl
