/*
 * opal.h — Opal rendering middleware: the core C ABI.
 *
 * WHAT OPAL IS
 *   Opal renders published real-time light-transport effects (precomputed radiance transfer,
 *   shallow water, refractive volumes, spherical-billboard particles) inside a host engine.
 *   The host keeps its own device, meshes, render targets and frame loop. It hands Opal native
 *   handles (a current OpenGL 4.5 context, or a VkDevice plus a VkCommandBuffer per frame) and
 *   calls per-frame functions. Opal records GPU work into the host's frame and never owns the
 *   swapchain, never presents and never submits, except in calls documented as blocking.
 *
 * INTEGRATION IN FIVE STEPS
 *   1. opal_context_desc_defaults(&cd); set cd.log_callback if you want messages;
 *      opal_context_create(&cd, &ctx);
 *   2. create a backend on your device: opal_backend_create_gl (opal_gl.h),
 *      opal_backend_create_vulkan (opal_vulkan.h) or opal_backend_create_null (below);
 *   3. each frame fill an opal_frame_desc (camera, depth conventions) and chain the backend's
 *      target struct (opal_gl_frame_targets or opal_vulkan_frame_targets) into its `next`;
 *   4. call module render functions with that frame (opal_test_scene_render is the built-in
 *      integration check; modules add their own);
 *   5. opal_backend_destroy, opal_context_destroy.
 *
 * STRUCT CONVENTIONS (every input struct)
 *   - Starts with opal_struct_header {type, size, next}. `type` is the struct's
 *     OPAL_STRUCTURE_TYPE_*; `size` is sizeof(the struct) as the caller compiled it. A size
 *     smaller than the library's struct is accepted if it covers at least the fields of the first
 *     public release of that struct: the missing trailing fields take their defaults. A size
 *     larger than the library knows is accepted when the unknown bytes are all zero.
 *   - `next` chains extension structs, each again starting with a header. A chained struct whose
 *     type the receiving function does not accept is REJECTED with OPAL_ERROR_INVALID_ARGUMENT
 *     (message OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT): Opal never silently ignores input.
 *   - A desc that is zero apart from its header means "defaults"; opal_*_defaults() writes
 *     the header and the defaults explicitly. Each opal_X_defaults(desc) is a macro that passes
 *     sizeof(X) as the caller compiled it to opal_X_defaults_sized(desc, size), so Opal writes
 *     exactly the caller's struct: never past the end of an older, shorter one, and zeros past
 *     its own end in a newer, longer one. The function opal_X_defaults (reached by taking its
 *     address, or from binaries built against version 0.1 headers) writes the struct's size in
 *     its first release.
 *   - Versioned structs have no implicit tail padding (explicit `reserved` fields, which must be
 *     0, fill it), so the padding bytes of an older caller's struct can never be mistaken for a
 *     field a newer Opal added there. The C# layout test enforces this.
 *   - Booleans are uint32_t (0 = false, 1 = true; other values are rejected). Enums are 32-bit;
 *     an out-of-range value is rejected. Floats that matter must be finite.
 *
 * RESULTS AND ERRORS
 *   Every function returns opal_result. OPAL_OK is 0, errors are negative. The list is open-ended:
 *   treat any negative code you do not know as an error. On failure, Opal sets a per-thread
 *   message (opal_get_last_error_message) naming the argument and the reason, a stable id
 *   (opal_get_last_message_id), and sends the same to the context's log callback. A failing call
 *   changes nothing the host owns and leaves its output handle NULL.
 *
 * THREADING
 *   One context and everything created from it is externally synchronised: call it from one
 *   thread at a time. Separate contexts may be used from separate threads at once. Functions
 *   that take no context (version, result strings, last error) are thread-safe.
 *
 * CHANGELOG: docs/CHANGELOG.md. This file follows semantic versioning of the ABI.
 */
#ifndef OPAL_H
#define OPAL_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(OPAL_BUILDING_LIBRARY)
#    define OPAL_API __declspec(dllexport)
#  else
#    define OPAL_API __declspec(dllimport)
#  endif
#else
#  define OPAL_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- version ------------------------------------------------------------------------------- */

#define OPAL_VERSION_MAJOR 0
#define OPAL_VERSION_MINOR 2
#define OPAL_VERSION_PATCH 0
/** Packs a version as major << 22 | minor << 12 | patch (10 bits minor, 12 bits patch). */
#define OPAL_MAKE_VERSION(major, minor, patch) \
    ((((uint32_t)(major)) << 22) | (((uint32_t)(minor)) << 12) | ((uint32_t)(patch)))
#define OPAL_VERSION_GET_MAJOR(v) (((uint32_t)(v)) >> 22)
#define OPAL_VERSION_GET_MINOR(v) ((((uint32_t)(v)) >> 12) & 0x3FFu)
#define OPAL_VERSION_GET_PATCH(v) (((uint32_t)(v)) & 0xFFFu)
/** The version of the headers the caller compiled against; pass it in opal_context_desc. */
#define OPAL_HEADER_VERSION OPAL_MAKE_VERSION(OPAL_VERSION_MAJOR, OPAL_VERSION_MINOR, OPAL_VERSION_PATCH)

/** Returns the runtime library's version (OPAL_MAKE_VERSION layout). Thread-safe. */
OPAL_API uint32_t opal_get_version(void);

/* ---- results ------------------------------------------------------------------------------- */

typedef enum opal_result {
    OPAL_OK = 0,
    /** An argument is NULL, out of range, not finite, the wrong struct type or size. */
    OPAL_ERROR_INVALID_ARGUMENT = -1,
    /** The request is valid but this backend, device or build cannot do it. */
    OPAL_ERROR_UNSUPPORTED = -2,
    /** An allocation (host callback or device memory) failed. */
    OPAL_ERROR_OUT_OF_MEMORY = -3,
    /** The caller's OPAL_HEADER_VERSION major differs from the runtime's. */
    OPAL_ERROR_VERSION_MISMATCH = -4,
    /** The graphics API reported an error (GL error, VkResult, shader compile failure). */
    OPAL_ERROR_BACKEND_ERROR = -5,
    /** The device was lost (VK_ERROR_DEVICE_LOST, GL context reset). */
    OPAL_ERROR_DEVICE_LOST = -6,
    /** Input data (a file or memory blob) is truncated, corrupt, oversized or the wrong version. */
    OPAL_ERROR_CORRUPT_DATA = -7,
    /** Reading or writing a file failed. */
    OPAL_ERROR_IO = -8,
    /** A progress callback asked to stop; nothing was half-written. */
    OPAL_ERROR_CANCELLED = -9,
    /** The call is valid but not now: wrong order, or dependent objects are still alive. */
    OPAL_ERROR_INVALID_STATE = -10,
    OPAL_RESULT_MAX_ENUM = 0x7FFFFFFF
} opal_result;

/** Returns a static English name for a result ("OPAL_ERROR_INVALID_ARGUMENT"); unknown codes
 *  give "OPAL_ERROR_UNKNOWN". Never NULL. Thread-safe. */
OPAL_API const char* opal_result_string(opal_result result);

/* ---- identifier ranges -----------------------------------------------------------------------
 *
 * Structure types (opal_struct_header.type) and message ids (opal_get_last_message_id) are
 * 32-bit numbers shared out among the public headers that declare them, so that each module
 * declares its own without touching this header. A header with owner number k (its
 * OPAL_<NAME>_ID_OWNER macro; this header is owner 0) declares its structure types, as the
 * enum opal_<name>_structure_type, in [k * OPAL_STRUCTURE_TYPE_RANGE_SIZE,
 * (k + 1) * OPAL_STRUCTURE_TYPE_RANGE_SIZE), and its message ids, as the enum
 * opal_<name>_message_id, in [k * OPAL_MESSAGE_ID_RANGE_SIZE, (k + 1) * OPAL_MESSAGE_ID_RANGE_SIZE).
 * A released number never changes meaning. The ids of this header are the failures common to
 * every module (a NULL argument, a wrong struct header, a non-finite float, ...); a module's
 * own ids name its specific failures. */
#define OPAL_ID_OWNER 0
#define OPAL_STRUCTURE_TYPE_RANGE_SIZE 100
#define OPAL_MESSAGE_ID_RANGE_SIZE 1000

/** Stable message ids common to every module (a module header adds its own range): tests and
 *  hosts match on these, never on message text. */
typedef enum opal_message_id {
    OPAL_MESSAGE_NONE = 0,
    OPAL_MESSAGE_NULL_ARGUMENT = 1,
    OPAL_MESSAGE_WRONG_STRUCT_TYPE = 2,
    OPAL_MESSAGE_WRONG_STRUCT_SIZE = 3,
    OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT = 4,
    OPAL_MESSAGE_ENUM_OUT_OF_RANGE = 5,
    OPAL_MESSAGE_NOT_FINITE = 6,
    OPAL_MESSAGE_ZERO_SIZE = 7,
    OPAL_MESSAGE_INVALID_HANDLE = 8,
    OPAL_MESSAGE_WRONG_BACKEND = 9,
    OPAL_MESSAGE_VERSION_MISMATCH = 10,
    OPAL_MESSAGE_OUT_OF_MEMORY = 11,
    OPAL_MESSAGE_BACKEND_CALL_FAILED = 12,
    OPAL_MESSAGE_MISSING_FUNCTION = 13,
    OPAL_MESSAGE_UNSUPPORTED_FORMAT = 14,
    OPAL_MESSAGE_UNSUPPORTED_FEATURE = 15,
    OPAL_MESSAGE_OBJECTS_STILL_ALIVE = 16,
    /** The frame's targets disagree in size (colour vs depth, or the size given vs the texture's). */
    OPAL_MESSAGE_TARGET_MISMATCH = 17,
    OPAL_MESSAGE_SHADER_FAILED = 18,
    /** Retired: no failure reports it any more (each has its own id); kept so that code that
     *  names it still compiles. */
    OPAL_MESSAGE_INVALID_VALUE = 19,
    OPAL_MESSAGE_DEVICE_LOST = 20,
    /** A frame index that breaks the backend's frame pacing (opal_vulkan.h). */
    OPAL_MESSAGE_FRAME_INDEX = 21,
    /** A count or index beyond what the object holds (more indices than live particles, ...). */
    OPAL_MESSAGE_COUNT_OUT_OF_RANGE = 22,
    /** A file could not be opened, read or written (missing, a directory, no permission). */
    OPAL_MESSAGE_IO_FAILED = 23,
    /** A progress callback asked the call to stop (OPAL_ERROR_CANCELLED). */
    OPAL_MESSAGE_CANCELLED = 24,
    /** A frame-scope rule was broken (opal_frame_begin / opal_frame_end). */
    OPAL_MESSAGE_FRAME_SCOPE = 25,
    /** A `reserved` field is not 0. */
    OPAL_MESSAGE_RESERVED_NOT_ZERO = 26,
    /** A float that must be >= 0 is negative (opal_test_scene_desc.ambient, quad_distance). */
    OPAL_MESSAGE_NEGATIVE_VALUE = 27,
    OPAL_MESSAGE_CONTEXT_CREATED = 100,
    OPAL_MESSAGE_BACKEND_CREATED = 101,
    /* frames (opal_frame_desc) */
    /** opal_frame_desc.projection has no inverse (singular, e.g. a zero column). */
    OPAL_MESSAGE_PROJECTION_NOT_INVERTIBLE = 200,
    /** opal_frame_desc.view has no inverse. */
    OPAL_MESSAGE_VIEW_NOT_INVERTIBLE = 201,
    /** opal_frame_desc.near_plane is not > 0 while the planes are given (either not 0). */
    OPAL_MESSAGE_NEAR_PLANE_NOT_POSITIVE = 202,
    /** opal_frame_desc.far_plane is not greater than near_plane (and infinite_far is 0). */
    OPAL_MESSAGE_FAR_PLANE_NOT_BEYOND_NEAR = 203,
    /** opal_frame_desc's viewport does not lie inside the frame's targets. */
    OPAL_MESSAGE_VIEWPORT_OUTSIDE_TARGETS = 204,
    /** A host frame target is not a 2D texture (GL: not GL_TEXTURE_2D). */
    OPAL_MESSAGE_TARGET_NOT_2D = 205,
    /* backend creation */
    /** opal_vulkan_backend_desc.frames_in_flight is above 16. */
    OPAL_MESSAGE_FRAMES_IN_FLIGHT_RANGE = 300,
    /* host resources (opal_host_buffer, opal_host_texture and their backend structs) */
    /** opal_vulkan_buffer.usage lacks a VK_BUFFER_USAGE_* bit the use needs (the message names it). */
    OPAL_MESSAGE_HOST_BUFFER_USAGE = 400,
    /** GL: opal_host_buffer.size is larger than the buffer object holds. */
    OPAL_MESSAGE_HOST_BUFFER_TOO_SMALL = 401,
    /** opal_host_texture.type is not the type the use samples (2D where 3D is needed, or back). */
    OPAL_MESSAGE_HOST_TEXTURE_TYPE = 402,
    /** A 2D opal_host_texture has depth above 1. */
    OPAL_MESSAGE_HOST_TEXTURE_DEPTH = 403,
    /** Vulkan: a host texture's width, height or depth is above the device's image limit. */
    OPAL_MESSAGE_HOST_TEXTURE_EXTENT = 404,
    /** Vulkan: opal_vulkan_texture.format is VK_FORMAT_UNDEFINED (the view's format is required). */
    OPAL_MESSAGE_HOST_TEXTURE_FORMAT_UNDEFINED = 405,
    /** GL: the host texture's GL_TEXTURE_BASE_LEVEL is not 0. */
    OPAL_MESSAGE_HOST_TEXTURE_BASE_LEVEL = 406,
    /** GL: the host texture is mutable and not mipmap complete up to GL_TEXTURE_MAX_LEVEL. */
    OPAL_MESSAGE_HOST_TEXTURE_INCOMPLETE = 407,
    /** GL: the width, height or depth given for a host texture differs from the texture's own. */
    OPAL_MESSAGE_HOST_TEXTURE_SIZE = 408,
    /* the internal render hardware interface */
    /** An Opal module broke an RHI rule: a bug in Opal; please report it (with the message).
     *  The rules a host's input cannot reach, each named by the message: command recording
     *  (render pass open or closed, a bound pipeline, bindings and push constants, buffer and
     *  index ranges of binds, draws, dispatches and updates, layouts and barriers of sampled and
     *  storage textures, texture copies), pipeline descriptions (binding slots, push-constant
     *  size, attachments, vertex layouts), the creation, reading and writing of Opal's own
     *  buffers and textures (extents, mips, layers, sizes, usage, writes to host buffers), and
     *  the order of begin_frame / end_frame and standalone submissions. */
    OPAL_MESSAGE_INTERNAL_RULE = 500,
    /** Logged (severity ERROR) for each command skipped after an earlier command of the same
     *  recording failed; the failure itself carries its own id. */
    OPAL_MESSAGE_COMMAND_SKIPPED = 501,
    OPAL_MESSAGE_MAX_ENUM = 0x7FFFFFFF
} opal_message_id;

/** The message of the last failing Opal call on this thread, UTF-8; "" if none yet. The pointer
 *  stays valid until the next failing Opal call on the same thread. Thread-safe (per thread). */
OPAL_API const char* opal_get_last_error_message(void);

/** The opal_message_id of the last failing Opal call on this thread (OPAL_MESSAGE_NONE if
 *  none). Thread-safe (per thread). */
OPAL_API uint32_t opal_get_last_message_id(void);

/* ---- struct header ------------------------------------------------------------------------- */

typedef enum opal_structure_type {
    OPAL_STRUCTURE_TYPE_UNDEFINED = 0,
    OPAL_STRUCTURE_TYPE_CONTEXT_DESC = 1,
    OPAL_STRUCTURE_TYPE_NULL_BACKEND_DESC = 2,
    OPAL_STRUCTURE_TYPE_FRAME_DESC = 3,
    OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC = 4,
    OPAL_STRUCTURE_TYPE_BACKEND_INFO = 5,
    OPAL_STRUCTURE_TYPE_MEMORY_USAGE = 6,
    OPAL_STRUCTURE_TYPE_HOST_BUFFER = 7,
    OPAL_STRUCTURE_TYPE_HOST_TEXTURE = 8,
    OPAL_STRUCTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_structure_type;

/** First member of every Opal struct. */
typedef struct opal_struct_header {
    uint32_t type;    /**< an opal_structure_type */
    uint32_t size;    /**< sizeof the whole struct as the caller compiled it */
    const void* next; /**< chained extension struct (starting with a header) or NULL */
} opal_struct_header;

/* ---- host resources ------------------------------------------------------------------------
 *
 * A buffer or texture the host owns and Opal only reads (vertex and index data drawn in place,
 * volumes sampled): one generic struct, whose backend specifics chain from header.next:
 * opal_gl_buffer / opal_gl_texture (opal_gl.h) on a GL backend, opal_vulkan_buffer /
 * opal_vulkan_texture (opal_vulkan.h) on a Vulkan backend. The other backend's struct is
 * refused (OPAL_MESSAGE_WRONG_BACKEND); the null backend accepts either and reads nothing.
 * Opal checks the description once, when it imports the resource (the call that takes it), and
 * GL again at each use (a host may delete or redefine its objects). The resource stays the
 * host's: Opal never writes, resizes, transitions or frees it; it must outlive every call that
 * uses it, and the host orders its own writes to it before Opal's work (Vulkan: before the
 * command buffers Opal records into), as for its own draws.
 * Errors of the calls that take one, besides those of every struct: INVALID_ARGUMENT with
 * OPAL_MESSAGE_HOST_TEXTURE_TYPE (a type other than the use samples), HOST_TEXTURE_DEPTH (a 2D
 * texture with depth above 1), HOST_BUFFER_USAGE (a Vulkan buffer's usage without a bit the use
 * needs), and the backend's own (opal_gl.h, opal_vulkan.h). */

typedef struct opal_host_buffer {
    /** OPAL_STRUCTURE_TYPE_HOST_BUFFER; next: the backend's opal_gl_buffer or opal_vulkan_buffer
     *  (required) */
    opal_struct_header header;
    /** Bytes Opal may read from the buffer's start. GL: 0 = the buffer's current size, else at
     *  most it. Vulkan: required (> 0; a VkBuffer's size cannot be queried). */
    uint64_t size;
} opal_host_buffer;

typedef enum opal_host_texture_type {
    OPAL_HOST_TEXTURE_TYPE_2D = 0,
    OPAL_HOST_TEXTURE_TYPE_3D = 1,
    OPAL_HOST_TEXTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_host_texture_type;

typedef struct opal_host_texture {
    /** OPAL_STRUCTURE_TYPE_HOST_TEXTURE; next: the backend's opal_gl_texture or
     *  opal_vulkan_texture (required) */
    opal_struct_header header;
    uint32_t type;   /**< opal_host_texture_type: what the texture is (and is sampled as) */
    /** Level 0's size in texels (depth 1 for 2D). GL: 0 = as GL reports it, else each must
     *  equal it. Vulkan and null: required, each > 0. */
    uint32_t width;
    uint32_t height;
    uint32_t depth;
} opal_host_texture;

/* ---- context ------------------------------------------------------------------------------- */

typedef struct opal_context_t* opal_context;
typedef struct opal_backend_t* opal_backend;

typedef enum opal_log_severity {
    OPAL_LOG_SEVERITY_DEBUG = 0,
    OPAL_LOG_SEVERITY_INFO = 1,
    OPAL_LOG_SEVERITY_WARNING = 2,
    OPAL_LOG_SEVERITY_ERROR = 3,
    OPAL_LOG_SEVERITY_MAX_ENUM = 0x7FFFFFFF
} opal_log_severity;

/** Receives every message at or above the context's minimum severity. `message` is UTF-8 and
 *  valid only during the call; `message_id` is an opal_message_id. Called on the thread that made
 *  the Opal call. Must not call back into the same context. */
typedef void (*opal_log_callback)(uint32_t severity, uint32_t message_id, const char* message,
                                  void* user_data);

/** Returns memory of at least `size` bytes aligned to `alignment` (a power of two, at most 4096),
 *  or NULL on failure (Opal then returns OPAL_ERROR_OUT_OF_MEMORY). */
typedef void* (*opal_allocate_callback)(size_t size, size_t alignment, void* user_data);
/** Frees memory from the allocate callback; `memory` is never NULL, `size` is the requested size. */
typedef void (*opal_free_callback)(void* memory, size_t size, void* user_data);

typedef struct opal_context_desc {
    opal_struct_header header;             /**< OPAL_STRUCTURE_TYPE_CONTEXT_DESC */
    /** Must be OPAL_HEADER_VERSION. A different major version gives OPAL_ERROR_VERSION_MISMATCH;
     *  0 gives OPAL_ERROR_INVALID_ARGUMENT (the caller forgot the handshake). */
    uint32_t header_version;
    /** Minimum severity delivered to log_callback (opal_log_severity). Default 0 = DEBUG. */
    uint32_t log_min_severity;
    opal_log_callback log_callback;        /**< NULL: messages only go to the last-error slot */
    void* log_user_data;                   /**< passed to log_callback; never dereferenced */
    /** Allocation callbacks: both set or both NULL (then malloc/free). Used for every object and
     *  array a context and its backends allocate on the host heap. Not covered: graphics-driver
     *  allocations (Vulkan hosts give VkAllocationCallbacks in opal_vulkan_backend_desc), and two
     *  process-wide items shared by all contexts: the live-handle registry and the per-thread
     *  last-error text. */
    opal_allocate_callback allocate;
    opal_free_callback free;
    void* allocator_user_data;             /**< passed to allocate/free; never dereferenced */
} opal_context_desc;

/** Writes the header and defaults into *desc (header_version = OPAL_HEADER_VERSION).
 *  Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_context_desc_defaults(opal_context_desc* desc);
/** What opal_context_desc_defaults(desc) calls: size is sizeof(opal_context_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_context_desc_defaults_sized(opal_context_desc* desc, uint32_t size);
#define opal_context_desc_defaults(desc) opal_context_desc_defaults_sized((desc), (uint32_t)sizeof(opal_context_desc))

/** Creates a context.
 *  desc: required, see opal_context_desc. out: required; receives the handle, NULL on failure.
 *  Errors: INVALID_ARGUMENT (NULL, wrong type/size, bad severity, one allocation callback
 *  without the other), VERSION_MISMATCH, OUT_OF_MEMORY. Thread-safe (creates independent state).
 *  Lifetime: until opal_context_destroy. Opal copies what it needs from desc. */
OPAL_API opal_result opal_context_create(const opal_context_desc* desc, opal_context* out);

/** Destroys a context. All its backends, PRT assets (opal_prt.h) and particle systems
 *  (opal_particles.h) must have been destroyed first (else
 *  INVALID_STATE, OPAL_MESSAGE_OBJECTS_STILL_ALIVE, and nothing is destroyed).
 *  Errors: INVALID_ARGUMENT for NULL or an already destroyed/unknown handle, INVALID_STATE. */
OPAL_API opal_result opal_context_destroy(opal_context context);

/* ---- backends ------------------------------------------------------------------------------ */

typedef enum opal_backend_type {
    OPAL_BACKEND_TYPE_NULL = 0,
    OPAL_BACKEND_TYPE_GL = 1,
    OPAL_BACKEND_TYPE_VULKAN = 2,
    OPAL_BACKEND_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_backend_type;

/** The null backend accepts every valid call and renders nothing: for API tests and tools. */
typedef struct opal_null_backend_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_NULL_BACKEND_DESC */
    uint32_t reserved[2];      /**< must be 0 */
} opal_null_backend_desc;

/** Writes the header and defaults. Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_null_backend_desc_defaults(opal_null_backend_desc* desc);
/** What opal_null_backend_desc_defaults(desc) calls: size is sizeof(opal_null_backend_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_null_backend_desc_defaults_sized(opal_null_backend_desc* desc, uint32_t size);
#define opal_null_backend_desc_defaults(desc) opal_null_backend_desc_defaults_sized((desc), (uint32_t)sizeof(opal_null_backend_desc))

/** Creates a null backend. Errors: INVALID_ARGUMENT, OUT_OF_MEMORY.
 *  Threading: as the context. Lifetime: until opal_backend_destroy, before the context's. */
OPAL_API opal_result opal_backend_create_null(opal_context context, const opal_null_backend_desc* desc,
                                              opal_backend* out);

/** Destroys a backend of any type and every GPU resource it created. For Vulkan the GPU must
 *  have finished all command buffers Opal recorded into (e.g. after vkDeviceWaitIdle); for GL
 *  the host's context must be current. Module objects made on the backend (opal_prt_lighting,
 *  opal_particle_renderer) must have been destroyed first (else INVALID_STATE,
 *  OPAL_MESSAGE_OBJECTS_STILL_ALIVE naming the kinds and counts still alive, and nothing is
 *  destroyed), and no frame scope may be open (INVALID_STATE, OPAL_MESSAGE_FRAME_SCOPE).
 *  Errors: INVALID_ARGUMENT for NULL or stale handles, INVALID_STATE. */
OPAL_API opal_result opal_backend_destroy(opal_backend backend);

typedef struct opal_backend_info {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_BACKEND_INFO (set by the caller) */
    uint32_t backend_type;     /**< opal_backend_type */
    uint32_t api_version;      /**< GL: major*100+minor*10 (450); Vulkan: VK_MAKE_API_VERSION; null: 0 */
    char device_name[256];     /**< UTF-8, NUL-terminated (renderer string / deviceName) */
} opal_backend_info;

/** Fills *info (caller sets info->header.type and size). Errors: INVALID_ARGUMENT. */
OPAL_API opal_result opal_backend_get_info(opal_backend backend, opal_backend_info* info);

typedef struct opal_memory_usage {
    opal_struct_header header;  /**< OPAL_STRUCTURE_TYPE_MEMORY_USAGE (set by the caller) */
    uint64_t buffer_bytes;      /**< GPU buffers Opal created and still holds */
    uint64_t texture_bytes;     /**< GPU textures Opal created and still holds (all mips/layers) */
    uint64_t buffer_count;
    uint64_t texture_count;
} opal_memory_usage;

/** Reports the GPU memory held by this backend's objects. Errors: INVALID_ARGUMENT. */
OPAL_API opal_result opal_backend_get_memory_usage(opal_backend backend, opal_memory_usage* usage);

/* ---- frames -------------------------------------------------------------------------------- */

typedef enum opal_clip_depth {
    /** The backend's native range: GL [-1, 1], Vulkan [0, 1]. */
    OPAL_CLIP_DEPTH_BACKEND_DEFAULT = 0,
    OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE = 1, /**< GL default; on Vulkan: UNSUPPORTED */
    OPAL_CLIP_DEPTH_ZERO_TO_ONE = 2,         /**< Vulkan, D3D; on GL Opal sets glClipControl */
    OPAL_CLIP_DEPTH_MAX_ENUM = 0x7FFFFFFF
} opal_clip_depth;

/** One view of one frame: the camera, its depth conventions and, chained into header.next, the
 *  host's render targets for the active backend (opal_gl_frame_targets or
 *  opal_vulkan_frame_targets; nothing for the null backend). Chaining the other backend's
 *  target struct gives INVALID_ARGUMENT with OPAL_MESSAGE_WRONG_BACKEND.
 *
 *  Coordinate conventions: world and view space are right-handed; the camera looks down -Z of
 *  view space with +Y up. Matrices are column-major float[16] (element [col*4 + row]), applied
 *  to column vectors: clip = projection * view * world. Opal uses the projection exactly as
 *  given and does not flip Y: a Vulkan host that flips Y in its projection gets the same
 *  picture it gets for its own draws. Front faces are counter-clockwise in normalised device
 *  coordinates with +Y up; when the projection mirrors the image (det of its 2x2 x/y block
 *  negative) Opal mirrors its winding to match. */
typedef struct opal_frame_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_FRAME_DESC; next = backend targets */
    /** world -> view. All zero = identity. Must be invertible (OPAL_MESSAGE_VIEW_NOT_INVERTIBLE). */
    float view[16];
    /** view -> clip. All zero = identity. Must be invertible
     *  (OPAL_MESSAGE_PROJECTION_NOT_INVERTIBLE). */
    float projection[16];
    /** Distances to the near and far planes in view units (> 0, far > near). Both 0 = derive
     *  from the projection. With infinite_far the far value is ignored. Errors:
     *  OPAL_MESSAGE_NEAR_PLANE_NOT_POSITIVE, OPAL_MESSAGE_FAR_PLANE_NOT_BEYOND_NEAR. */
    float near_plane;
    float far_plane;
    uint32_t clip_depth;       /**< opal_clip_depth of the projection's output */
    uint32_t reversed_z;       /**< 1: near maps to depth 1, far to 0 (depth test GREATER) */
    uint32_t infinite_far;     /**< 1: the projection has no far plane */
    /** Viewport in target pixels, origin at texel (0,0) of the targets. width = height = 0:
     *  the whole target. Must lie inside the targets. */
    int32_t viewport_x;
    int32_t viewport_y;
    uint32_t viewport_width;
    uint32_t viewport_height;
    uint32_t reserved;         /**< must be 0 (no implicit tail padding: see STRUCT CONVENTIONS) */
} opal_frame_desc;

/** Writes the header and defaults (identity matrices, whole target, backend clip depth).
 *  Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_frame_desc_defaults(opal_frame_desc* desc);
/** What opal_frame_desc_defaults(desc) calls: size is sizeof(opal_frame_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_frame_desc_defaults_sized(opal_frame_desc* desc, uint32_t size);
#define opal_frame_desc_defaults(desc) opal_frame_desc_defaults_sized((desc), (uint32_t)sizeof(opal_frame_desc))

/* ---- frame scopes ----------------------------------------------------------------------------
 *
 * Every render call (opal_test_scene_render, opal_prt_lighting_render, opal_particle_renderer_*)
 * works on its own: it is then a frame of one call, which wraps the host's targets, saves and
 * restores the GL state (GL) or issues the entry and exit barriers of the host's images
 * (Vulkan). A host that makes several Opal calls into one frame opens a frame scope instead:
 *
 *     opal_frame_begin(backend, &frame);        // targets wrapped, GL state saved, once
 *     opal_prt_lighting_render(lighting, &frame, &prt);
 *     opal_particle_renderer_render(renderer, &frame, &particles);
 *     opal_particle_renderer_apply_heat_shimmer(renderer, &frame, &shimmer);
 *     opal_frame_end(backend);                  // GL state restored, images to layout_after
 *
 * Inside a scope each call still takes its own opal_frame_desc (camera, viewport and depth
 * conventions may differ from call to call), whose header.next must be NULL (the scope's
 * targets) or point to a target struct byte-identical to the one given to opal_frame_begin.
 * On Vulkan the images' layouts are tracked across the calls, so the host declares
 * layout_before and layout_after once, for the scope. On GL the state Opal leaves between calls
 * is Opal's: the host makes no GL calls of its own inside a scope (or sets what they need).
 * Calls that fail their argument checks record nothing and leave the scope usable; a call
 * whose recording failed (BACKEND_ERROR) makes every later render call in the scope fail with
 * INVALID_STATE (OPAL_MESSAGE_FRAME_SCOPE), and opal_frame_end then returns that error with the
 * host's images back in layout_before. Non-render calls (creation, destruction, CPU work) may be
 * made inside a scope; opal_backend_destroy may not. */

/** Opens a frame scope on `backend` with the host targets chained in frame->header.next (as for
 *  a render call). Errors: INVALID_ARGUMENT (NULL, stale backend, the frame's checks as for
 *  opal_test_scene_render, the targets' checks), UNSUPPORTED (target formats), INVALID_STATE (a scope is already open:
 *  OPAL_MESSAGE_FRAME_SCOPE). On failure no scope is open and nothing the host owns changed.
 *  Threading: the backend's. Lifetime: until opal_frame_end on the same backend. */
OPAL_API opal_result opal_frame_begin(opal_backend backend, const opal_frame_desc* frame);

/** Closes the frame scope of `backend`: Vulkan records the images' transitions to layout_after,
 *  GL restores the host's state. Errors: INVALID_ARGUMENT (NULL, stale backend), INVALID_STATE
 *  (no scope open: OPAL_MESSAGE_FRAME_SCOPE), or the first recording failure inside the scope
 *  (the scope is closed either way). Threading: the backend's. */
OPAL_API opal_result opal_frame_end(opal_backend backend);

/* ---- integration test scenes ---------------------------------------------------------------- */

/** Built-in scenes that check an integration end to end: if these look right in your engine,
 *  Opal's modules see your targets, depth and camera correctly. The conformance suite renders
 *  the same scenes against a CPU reference. */
typedef enum opal_test_scene {
    /** A lit, depth-tested mesh (a UV sphere resting on a box) with Lambert shading from a
     *  directional light plus ambient; writes colour and depth. */
    OPAL_TEST_SCENE_LIT_MESH = 0,
    /** A coloured quad at view distance `quad_distance`, depth-tested against the host's depth
     *  target (not written), so host geometry in front of it hides it. */
    OPAL_TEST_SCENE_HOST_DEPTH_TEST = 1,
    OPAL_TEST_SCENE_MAX_ENUM = 0x7FFFFFFF
} opal_test_scene;

typedef struct opal_test_scene_desc {
    opal_struct_header header;  /**< OPAL_STRUCTURE_TYPE_TEST_SCENE_DESC */
    uint32_t scene;             /**< opal_test_scene */
    /** 1: clear colour to clear_color and depth to the far value before drawing. */
    uint32_t clear;
    float clear_color[4];       /**< linear RGBA, finite */
    float model[16];            /**< object -> world for the scene's geometry; all zero = identity */
    float light_direction[3];   /**< world direction towards the light; all zero = (0.3, 0.8, 0.5) */
    float base_color[4];        /**< linear RGBA albedo; all zero = (0.8, 0.8, 0.8, 1) */
    /** ambient term added to Lambert, finite and >= 0 (default 0; negative:
     *  OPAL_MESSAGE_NEGATIVE_VALUE) */
    float ambient;
    /** HOST_DEPTH_TEST: view distance of the quad; 0 = 5 (negative: OPAL_MESSAGE_NEGATIVE_VALUE) */
    float quad_distance;
    uint32_t reserved;          /**< must be 0 (no implicit tail padding) */
} opal_test_scene_desc;

/** Writes the header and defaults. Errors: INVALID_ARGUMENT if desc is NULL. Thread-safe. */
OPAL_API opal_result opal_test_scene_desc_defaults(opal_test_scene_desc* desc);
/** What opal_test_scene_desc_defaults(desc) calls: size is sizeof(opal_test_scene_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_test_scene_desc_defaults_sized(opal_test_scene_desc* desc, uint32_t size);
#define opal_test_scene_desc_defaults(desc) opal_test_scene_desc_defaults_sized((desc), (uint32_t)sizeof(opal_test_scene_desc))

/** Records the scene into the frame's host targets.
 *  The first call on a backend creates the scenes' meshes and uniform buffer: on Vulkan that
 *  call is BLOCKING (it uploads through the backend's queue and waits). Every later call only
 *  records into the host's frame.
 *  On the null backend the frame may chain either backend's target struct (validated as a
 *  struct, then unused), so a host can switch to the null backend without changing its frame
 *  code; any other chained type is rejected.
 *  GL: draws on the current context now and restores every GL state it touched.
 *  Vulkan: records into opal_vulkan_frame_targets.command_buffer (must be recording, outside a
 *  render pass) and leaves the images in their layout_after; submits nothing.
 *  Null: validates and returns OPAL_OK.
 *  Errors: INVALID_ARGUMENT (NULL, struct type/size, enum, NaN/inf, zero-sized or mismatched
 *  targets, wrong backend's targets, the frame's checks: PROJECTION_NOT_INVERTIBLE,
 *  VIEW_NOT_INVERTIBLE, NEAR_PLANE_NOT_POSITIVE, FAR_PLANE_NOT_BEYOND_NEAR; a negative ambient
 *  or quad_distance: NEGATIVE_VALUE), UNSUPPORTED (target format), INVALID_STATE (called while
 *  this backend is already recording a frame for another call: FRAME_SCOPE), BACKEND_ERROR. */
OPAL_API opal_result opal_test_scene_render(opal_backend backend, const opal_frame_desc* frame,
                                            const opal_test_scene_desc* scene);

#ifdef __cplusplus
}
#endif

#endif /* OPAL_H */
