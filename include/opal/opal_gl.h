/*
 * opal_gl.h — Opal's OpenGL 4.5 core backend on the host's current context.
 *
 * The host creates and owns the GL context, makes it current on the calling thread and keeps it
 * current during every Opal call on a GL backend. Opal loads every GL function it uses through
 * the host's get_proc_address (the library does not link libGL), checks for GL 4.5 core, and
 * compiles its GLSL 4.50 shaders lazily on first use (cached for the backend's lifetime).
 *
 * STATE RESTORE
 *   Every Opal call that issues GL commands saves the GL state it may change and restores it
 *   before returning, unless the backend was created with skip_state_restore = 1. The list:
 *     current program, vertex array, GL_ARRAY_BUFFER, element buffer of the bound VAO,
 *     uniform/shader-storage buffer bindings (generic and indexed 0..15), pixel pack/unpack
 *     buffers, active texture unit, 2D/3D/cube/2D-array texture and sampler bindings on units
 *     0..15, image unit 0..7 bindings, draw and read framebuffers, viewport, depth range, scissor
 *     box and test, blend enable/func/equation (separate) and colour mask per draw buffer 0..3,
 *     blend constant colour, depth test/func/mask, stencil test/func/op/write masks (front and
 *     back), cull face enable/mode, front face, polygon mode, polygon offset fill/line/point
 *     enables, polygon offset factor and units, provoking vertex, primitive restart, primitive restart with fixed index, framebuffer sRGB, rasterizer discard, multisample,
 *     colour logic op enable, depth clamp, sample alpha-to-coverage/alpha-to-one/coverage/mask/
 *     shading enables, clip distance enables 0..7, dither, seamless cube maps, program point
 *     size, point size, line width, line and polygon smooth, clip control (origin, depth mode),
 *     clear colour/depth/stencil values, pack/unpack pixel store (alignment, row length,
 *     image height, skip pixels/rows/images, swap bytes, LSB first).
 *   Opal sets the fixed-function states it depends on for its own work (no logic op, depth
 *   clamp, dither, smoothing, clip distances, polygon offset of any mode (factor and units 0)
 *   or sample coverage/mask; seamless cube maps; the first vertex as provoking vertex, as in
 *   Vulkan; point size and line width 1), so a host's values there do not change Opal's output.
 *
 * ERRORS
 *   Opal checks glGetError after its work; a GL error becomes OPAL_ERROR_BACKEND_ERROR with the
 *   GL call named in the message. Errors the host left pending before the call are not Opal's:
 *   Opal reads and logs them as warnings, then re-raises nothing (GL cannot re-raise).
 *
 * THREADING: as the context; additionally the GL context must be current on the calling thread.
 */
#ifndef OPAL_GL_H
#define OPAL_GL_H

#include "opal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- identifiers -----------------------------------------------------------------------------
 * This header's owner number (opal.h, "identifier ranges"): its structure types lie in
 * 100..199 and its message ids in 1000..1999. */
#define OPAL_GL_ID_OWNER 1

/** The structure types of the GL backend (opal_struct_header.type). */
typedef enum opal_gl_structure_type {
    OPAL_STRUCTURE_TYPE_GL_BACKEND_DESC = 100,
    OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS = 101,
    OPAL_STRUCTURE_TYPE_GL_BUFFER = 102,
    OPAL_STRUCTURE_TYPE_GL_TEXTURE = 103,
    OPAL_GL_STRUCTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_gl_structure_type;

/** Returns the address of a GL entry point by name, or NULL. `user_data` is the desc's. */
typedef void* (*opal_gl_get_proc_address)(const char* name, void* user_data);

typedef struct opal_gl_backend_desc {
    opal_struct_header header;               /**< OPAL_STRUCTURE_TYPE_GL_BACKEND_DESC */
    opal_gl_get_proc_address get_proc_address; /**< required */
    void* user_data;                         /**< passed to get_proc_address; never dereferenced */
    /** 1: do not save/restore GL state (the host re-sets its state itself; saves the queries). */
    uint32_t skip_state_restore;
    uint32_t reserved;                       /**< must be 0 (no implicit tail padding) */
} opal_gl_backend_desc;

/** Writes the header and defaults. Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_gl_backend_desc_defaults(opal_gl_backend_desc* desc);
/** What opal_gl_backend_desc_defaults(desc) calls: size is sizeof(opal_gl_backend_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_gl_backend_desc_defaults_sized(opal_gl_backend_desc* desc, uint32_t size);
#define opal_gl_backend_desc_defaults(desc) opal_gl_backend_desc_defaults_sized((desc), (uint32_t)sizeof(opal_gl_backend_desc))

/** Creates a GL backend on the context current on this thread.
 *  Errors: INVALID_ARGUMENT (NULL, struct type/size), UNSUPPORTED (no current context, version
 *  below 4.5 or not core, missing entry point: the message names it), OUT_OF_MEMORY.
 *  Lifetime: until opal_backend_destroy, which needs the same context current. */
OPAL_API opal_result opal_backend_create_gl(opal_context context, const opal_gl_backend_desc* desc,
                                            opal_backend* out);

/** Host render targets for one GL frame, chained into opal_frame_desc.header.next.
 *  Textures are GL_TEXTURE_2D names the host created with glTexStorage2D/glTextureStorage2D.
 *  Colour formats: GL_RGBA8, GL_SRGB8_ALPHA8, GL_RGBA16F, GL_RGBA32F. Depth formats:
 *  GL_DEPTH_COMPONENT16/24/32F, GL_DEPTH24_STENCIL8, GL_DEPTH32F_STENCIL8. Opal attaches them
 *  to a framebuffer of its own; the host's framebuffer bindings are untouched. */
typedef struct opal_gl_frame_targets {
    opal_struct_header header;  /**< OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS */
    uint32_t color_texture;     /**< required: GL texture name, mip 0 is rendered */
    uint32_t depth_texture;     /**< required: GL texture name of the host's depth buffer */
    uint32_t width;             /**< must equal both textures' mip-0 width (> 0) */
    uint32_t height;            /**< must equal both textures' mip-0 height (> 0) */
} opal_gl_frame_targets;

/** The GL part of an opal_host_buffer (chained into its header.next): a buffer object of the
 *  backend's context (or its share group), made by glCreateBuffers or bound once after
 *  glGenBuffers. An opal_host_buffer.size above the buffer's size is refused
 *  (OPAL_MESSAGE_HOST_BUFFER_TOO_SMALL). */
typedef struct opal_gl_buffer {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_GL_BUFFER; next must be NULL */
    uint32_t name;             /**< required: the buffer name */
    uint32_t reserved;         /**< must be 0 */
} opal_gl_buffer;

/** The GL part of an opal_host_texture: a texture of the host's opal_host_texture.type target
 *  (GL_TEXTURE_2D or GL_TEXTURE_3D), level 0 of a float or normalised colour format, sampling
 *  complete (immutable storage, or GL_TEXTURE_MAX_LEVEL 0, or a full mip chain; base level 0).
 *  Refused otherwise: INVALID_ARGUMENT with OPAL_MESSAGE_HOST_TEXTURE_BASE_LEVEL (base level not
 *  0) or OPAL_MESSAGE_HOST_TEXTURE_INCOMPLETE (a mutable texture not mipmap complete). */
typedef struct opal_gl_texture {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_GL_TEXTURE; next must be NULL */
    uint32_t name;             /**< required: the texture name */
    uint32_t reserved;         /**< must be 0 */
} opal_gl_texture;

#ifdef __cplusplus
}
#endif

#endif /* OPAL_GL_H */
