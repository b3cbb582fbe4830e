/*
 * opal_prt.h — Opal PrtLighting: precomputed radiance transfer.
 *
 * WHAT IT IS
 *   Precomputed radiance transfer (Sloan, Kautz & Snyder 2002; the SIGGRAPH 2005 course
 *   "Precomputed Radiance Transfer: Theory and Practice"): a mesh's self-shadowing and
 *   interreflection under distant lighting, baked per vertex into spherical-harmonic (SH)
 *   transfer vectors, then relit every frame by one dot product per vertex with the lighting's
 *   SH coefficients; glossy transfer matrices compressed by clustered PCA (Sloan, Hall, Hart &
 *   Snyder 2003); and irradiance-volume probes for objects that move through the scene.
 *
 * WHAT A HOST CALLS, IN ORDER
 *   Offline (a build step, or the opal-bake tool):
 *     opal_prt_bake_diffuse       per-vertex transfer (unshadowed, shadowed, interreflected);
 *     opal_prt_bake_glossy        per-vertex glossy transfer matrices, then
 *     opal_prt_cpca_compress      their clustered-PCA compression;
 *     opal_prt_bake_probes        a grid of transfer probes for dynamic objects;
 *     opal_prt_asset_create + opal_prt_asset_save_file   all of it as one .opalprt file.
 *   At load time:
 *     opal_prt_asset_load_file, then opal_prt_lighting_create_from_asset(backend, asset, ...)
 *     (or opal_prt_lighting_create from arrays, chaining an opal_prt_host_geometry to draw the
 *     host's own vertex and index buffers in place).
 *   When the environment changes:
 *     opal_prt_lighting_set_equirect / _set_cubemap (projects a radiance map into SH on the CPU)
 *     or opal_prt_lighting_set_sh (the host's own coefficients).
 *   Every frame, for each PRT object:
 *     opal_prt_lighting_render(lighting, &frame, &render) with the object's model matrix
 *     (inside an opal_frame_begin / opal_frame_end scope when the frame makes several Opal
 *     calls, opal.h); opal_prt_sample_probes for dynamic objects' lighting; hosts that shade on
 *     the CPU call opal_prt_relight_vertices instead.
 *   At shutdown: opal_prt_lighting_destroy and opal_prt_asset_destroy, before the backend and
 *   the context.
 *
 * SECTIONS
 *   The SH toolkit (projection, rotation, convolution, windowing, products), diffuse transfer
 *   baking and CPU relighting, glossy transfer and CPCA compression, irradiance-volume probes,
 *   .opalprt assets, and the runtime (PRT lighting on a backend).
 *
 * THE SH TOOLKIT
 *   The light-side maths: project environment maps and analytic lights into SH, rotate SH
 *   vectors, convolve them with the clamped cosine (irradiance, Ramamoorthi & Hanrahan 2001)
 *   and window them against ringing. Every toolkit function is pure CPU maths: it needs no
 *   context and no backend, allocates no memory the host sees, and is THREAD-SAFE (call it from
 *   any thread, at any time).
 *
 * SH CONVENTION (pinned; files and shaders exchanging coefficients must agree)
 *   - Real, orthonormal SH: integral over the sphere of y_i y_j = delta_ij.
 *   - Index i = l*l + l + m for band l >= 0 and -l <= m <= l.
 *   - "Order" n means bands 0..n-1, i.e. n*n coefficients (the D3DX convention): orders 2..6
 *     give 4, 9, 16, 25, 36 coefficients.
 *   - NO Condon-Shortley phase: all the course's constants are positive, e.g.
 *       y_00 = 0.282095, y_1,-1 = 0.488603 y, y_10 = 0.488603 z, y_11 = 0.488603 x,
 *       y_2,-2 = 1.092548 xy, y_2,-1 = 1.092548 yz, y_20 = 0.315392 (3z^2 - 1),
 *       y_21 = 1.092548 xz, y_22 = 0.546274 (x^2 - y^2).
 *     Sloan's "efficient SH evaluation" code and D3DX use the Condon-Shortley phase, which is
 *     -1 on every coefficient with odd |m| (Y_1,-1 = -0.488603 y, Y_11 = -0.488603 x);
 *     opal_sh_convert_phase converts either way.
 *   - Right-handed frame, +Z is the polar axis (theta = 0), phi is measured from +X towards
 *     +Y: direction = (sin theta cos phi, sin theta sin phi, cos theta).
 *   - Multi-channel (RGB) vectors are CHANNEL-MAJOR: v[channel * n*n + i], so red's n*n
 *     coefficients come first, then green's, then blue's.
 *   - Lights and maps are radiance; a coefficient vector l has l_i = integral L(s) y_i(s) ds.
 *
 * DIRECTIONS AND MATRICES
 *   Direction arguments must be finite and non-zero; they are normalised (so (0, 0, 2) is +Z).
 *   A zero or non-finite direction is rejected. Rotation matrices are column-major float[9]
 *   (element [col*3 + row]) applied to column vectors, like opal_frame_desc's matrices; they
 *   must be proper rotations: |R^T R - I| <= 1e-3 per element and det R within 1e-3 of +1.
 *
 * PRECISION
 *   Inputs and outputs are float; every computation runs in double, so results are the
 *   float rounding of the double result.
 *
 * ERRORS
 *   Every function returns OPAL_OK or OPAL_ERROR_INVALID_ARGUMENT (as listed per function),
 *   with a per-thread message naming the argument (opal_get_last_error_message) and an
 *   message id (opal_get_last_message_id). The failures every module shares keep opal.h's
 *   ids: NULL_ARGUMENT, NOT_FINITE (NaN/inf, naming the element or texel), ZERO_SIZE (a zero
 *   image size or a zero direction), ENUM_OUT_OF_RANGE, WRONG_STRUCT_TYPE / WRONG_STRUCT_SIZE
 *   (desc headers), RESERVED_NOT_ZERO, CANCELLED, IO_FAILED. Each failure specific to
 *   PrtLighting has its own opal_prt_message_id (3000..3999, listed under "identifiers"), e.g.
 *   PRT_SH_ORDER (order outside 2..6), PRT_ARRAY_TOO_SMALL (an output or input count too
 *   small), PRT_CHANNELS (a channel count other than 1 or 3), PRT_SH_NOT_ROTATION (a matrix
 *   that is not a proper rotation), PRT_SH_ROW_STRIDE (a stride too small). The Errors
 *   paragraphs below name ids without their OPAL_MESSAGE_ prefix (PRT_SH_ORDER is
 *   OPAL_MESSAGE_PRT_SH_ORDER). When a function fails it writes nothing to its outputs.
 *   Outputs may alias inputs where a function says so.
 *
 * CHANGELOG: docs/CHANGELOG.md.
 */
#ifndef OPAL_PRT_H
#define OPAL_PRT_H

#include "opal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- identifiers -----------------------------------------------------------------------------
 * This header's owner number (opal.h, "identifier ranges"): its structure types lie in
 * 300..399 and its message ids in 3000..3999. */
#define OPAL_PRT_ID_OWNER 3

/** The structure types of PrtLighting (opal_struct_header.type). */
typedef enum opal_prt_structure_type {
    OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC = 300,
    OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC = 301,
    OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC = 302,
    OPAL_STRUCTURE_TYPE_PRT_PROBE_BAKE_DESC = 303,
    OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC = 304,
    OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT = 305,
    OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC = 306,
    /* 307..309: glossy transfer and CPCA; 310..319: assets; 320..329: runtime. */
    OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC = 310,
    OPAL_STRUCTURE_TYPE_PRT_ASSET_SAVE_DESC = 311,
    OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC = 320,
    OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC = 321,
    OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY = 322,
    OPAL_PRT_STRUCTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_prt_structure_type;

/** The message ids of PrtLighting (opal_get_last_message_id), one per distinct failure; the
 *  failures every module shares (a NULL argument, a non-finite float, a wrong struct header, a
 *  zero size, ...) keep opal.h's ids. */
typedef enum opal_prt_message_id {
    /* 3000..3099: the SH toolkit, and rules every part of this header shares. */
    /** An SH order outside OPAL_SH_MIN_ORDER..OPAL_SH_MAX_ORDER. */
    OPAL_MESSAGE_PRT_SH_ORDER = 3000,
    /** A channel count other than 1 or 3. */
    OPAL_MESSAGE_PRT_CHANNELS = 3001,
    /** An array's count or capacity smaller than the call needs (an output, or a named input). */
    OPAL_MESSAGE_PRT_ARRAY_TOO_SMALL = 3002,
    /** A triangle's vertex index not below the vertex count. */
    OPAL_MESSAGE_PRT_TRIANGLE_INDEX = 3003,
    /** An albedo outside its range ([0, 1] for bakes and assets, >= 0 for lighting). */
    OPAL_MESSAGE_PRT_ALBEDO = 3004,
    /** A flags field with a bit this header does not define. */
    OPAL_MESSAGE_PRT_UNKNOWN_FLAGS = 3005,
    /** An image row stride smaller than its row's texels (width x 3 floats). */
    OPAL_MESSAGE_PRT_SH_ROW_STRIDE = 3010,
    /** A cubemap texel column or row not below the face size. */
    OPAL_MESSAGE_PRT_SH_TEXEL_OUT_OF_RANGE = 3011,
    /** A cone light's half angle outside (0, pi]. */
    OPAL_MESSAGE_PRT_SH_HALF_ANGLE = 3012,
    /** A sphere light's radius that is not > 0. */
    OPAL_MESSAGE_PRT_SH_RADIUS = 3013,
    /** A sphere light that contains the receiving point (radius >= |center|). */
    OPAL_MESSAGE_PRT_SH_INSIDE_SPHERE = 3014,
    /** A rotation matrix that is not a proper rotation (not orthonormal, or mirroring). */
    OPAL_MESSAGE_PRT_SH_NOT_ROTATION = 3015,
    /** A negative windowing width. */
    OPAL_MESSAGE_PRT_SH_WINDOW_WIDTH = 3016,
    /* 3100..3199: diffuse transfer baking and relighting. */
    /** Bounces other than 0 with a mode other than OPAL_PRT_BAKE_MODE_INTERREFLECTED. */
    OPAL_MESSAGE_PRT_BAKE_BOUNCES_NOT_INTERREFLECTED = 3100,
    /** More bounces than OPAL_PRT_BAKE_MAX_BOUNCES. */
    OPAL_MESSAGE_PRT_BAKE_TOO_MANY_BOUNCES = 3101,
    /* 3200..3299: glossy transfer and CPCA. */
    /** A CPCA pca_count above its dimension. */
    OPAL_MESSAGE_PRT_CPCA_PCA_COUNT = 3200,
    /** A CPCA cluster id not below the cluster count. */
    OPAL_MESSAGE_PRT_CPCA_CLUSTER_ID = 3201,
    /** A CPCA dimension other than the size of the matrices it holds (channels x rows x cols). */
    OPAL_MESSAGE_PRT_CPCA_DIMENSION = 3202,
    /** A CPCA dimension above OPAL_PRT_CPCA_MAX_DIMENSION. */
    OPAL_MESSAGE_PRT_CPCA_DIMENSION_TOO_LARGE = 3203,
    /** More CPCA clusters than OPAL_PRT_CPCA_MAX_CLUSTERS. */
    OPAL_MESSAGE_PRT_CPCA_TOO_MANY_CLUSTERS = 3204,
    /** More CPCA clusters than samples (vertices). */
    OPAL_MESSAGE_PRT_CPCA_CLUSTERS_ABOVE_SAMPLES = 3205,
    /** More CPCA iterations than OPAL_PRT_CPCA_MAX_ITERATIONS. */
    OPAL_MESSAGE_PRT_CPCA_TOO_MANY_ITERATIONS = 3206,
    /** A glossy transfer order outside OPAL_SH_MIN_ORDER..the light order. */
    OPAL_MESSAGE_PRT_GLOSSY_TRANSFER_ORDER = 3210,
    /** A glossy lobe exponent below 0 or above OPAL_PRT_GLOSSY_MAX_EXPONENT. */
    OPAL_MESSAGE_PRT_GLOSSY_EXPONENT = 3211,
    /** A glossy exponent other than 0 without OPAL_PRT_GLOSSY_APPLY_LOBE. */
    OPAL_MESSAGE_PRT_GLOSSY_EXPONENT_WITHOUT_LOBE = 3212,
    /** A glossy CPCA sample count other than the mesh's vertex count. */
    OPAL_MESSAGE_PRT_GLOSSY_SAMPLE_COUNT = 3213,
    /* 3300..3399: irradiance-volume probes. */
    /** A probe grid cell size that is not > 0. */
    OPAL_MESSAGE_PRT_PROBE_CELL_SIZE = 3300,
    /** A probe grid of more than OPAL_PRT_PROBE_MAX_NODES nodes. */
    OPAL_MESSAGE_PRT_PROBE_GRID_TOO_LARGE = 3301,
    /* 3400..3499: .opalprt assets. */
    /** Quantisation bits other than 0 (lossless) or 4..30. */
    OPAL_MESSAGE_PRT_ASSET_QUANTISATION_BITS = 3400,
    /** Bytes that are not an .opalprt file (shorter than its header, or not its magic). */
    OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET = 3401,
    /** An .opalprt format version or header size this loader does not read. */
    OPAL_MESSAGE_PRT_ASSET_FORMAT_VERSION = 3402,
    /** An .opalprt file failing a check after its version (a CRC, a block, a count, a value). */
    OPAL_MESSAGE_PRT_ASSET_CORRUPT = 3403,
    /** An asset larger than this process can address. */
    OPAL_MESSAGE_PRT_ASSET_TOO_LARGE = 3404,
    /** A vertex or triangle count outside 1..OPAL_PRT_ASSET_MAX_ELEMENTS. */
    OPAL_MESSAGE_PRT_ASSET_ELEMENT_COUNT = 3405,
    /** More probe grids than OPAL_PRT_ASSET_MAX_PROBE_GRIDS. */
    OPAL_MESSAGE_PRT_ASSET_TOO_MANY_PROBE_GRIDS = 3406,
    /** An asset whose glossy light order differs from its diffuse transfer order. */
    OPAL_MESSAGE_PRT_ASSET_MIXED_ORDERS = 3407,
    /** An asset used with a backend of another context. */
    OPAL_MESSAGE_PRT_ASSET_OTHER_CONTEXT = 3408,
    /* 3500..3599: the runtime (PRT lighting on a backend). */
    /** A specular colour component below 0. */
    OPAL_MESSAGE_PRT_SPECULAR_COLOR = 3500,
    /** A glossy band factor other than 0 at or above the glossy order. */
    OPAL_MESSAGE_PRT_BAND_FACTORS = 3501,
    /** More triangles than one draw holds (triangle_count x 3 above UINT32_MAX). */
    OPAL_MESSAGE_PRT_TOO_MANY_TRIANGLES = 3502,
    /** A transfer array length other than vertex_count x channels x order^2. */
    OPAL_MESSAGE_PRT_TRANSFER_COUNT = 3503,
    /** A non-zero field of a transfer the lighting desc does not give (diffuse or glossy). */
    OPAL_MESSAGE_PRT_UNUSED_FIELDS = 3504,
    /** A model matrix whose last row is not (0, 0, 0, 1). */
    OPAL_MESSAGE_PRT_MODEL_NOT_AFFINE = 3505,
    /** A model matrix whose upper 3x3 is not a rotation times a positive per-axis scale. */
    OPAL_MESSAGE_PRT_MODEL_NOT_ROTATION_SCALE = 3506,
    /** A negative exposure. */
    OPAL_MESSAGE_PRT_EXPOSURE = 3507,
    /** opal_prt_lighting_render before any lighting was set. */
    OPAL_MESSAGE_PRT_NO_LIGHT = 3508,
    /** Host geometry that mixes host resources and raw buffers (or gives one resource only). */
    OPAL_MESSAGE_PRT_HOST_GEOMETRY_MIXED = 3510,
    /** A host geometry position stride outside 12..2048 or not a multiple of 4. */
    OPAL_MESSAGE_PRT_HOST_GEOMETRY_STRIDE = 3511,
    /** A host geometry offset not aligned (positions to 4 bytes, indices to the index size). */
    OPAL_MESSAGE_PRT_HOST_GEOMETRY_ALIGNMENT = 3512,
    /** A host geometry index count of 0 or not a multiple of 3. */
    OPAL_MESSAGE_PRT_HOST_GEOMETRY_INDEX_COUNT = 3513,
    /** 16-bit host indices for more than 65536 vertices. */
    OPAL_MESSAGE_PRT_HOST_GEOMETRY_INDEX_TYPE = 3514,
    /** Host geometry whose vertices or indices end past their buffer. */
    OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS = 3515,
    OPAL_PRT_MESSAGE_ID_MAX_ENUM = 0x7FFFFFFF
} opal_prt_message_id;

/** Smallest and largest SH order these functions accept. */
#define OPAL_SH_MIN_ORDER 2
#define OPAL_SH_MAX_ORDER 6
/** Coefficients of one channel at the largest order (6*6). */
#define OPAL_SH_MAX_COEFFICIENTS 36

/** Writes order*order to *count.
 *  order: 2..6. count: required.
 *  Errors: INVALID_ARGUMENT (count NULL, order outside 2..6: PRT_SH_ORDER). Thread-safe, no
 *  context needed. */
OPAL_API opal_result opal_sh_coefficient_count(uint32_t order, uint32_t* count);

/** Evaluates all order*order basis functions at a direction: out[i] = y_i(direction).
 *  order: 2..6. direction: float[3], finite, non-zero, normalised here.
 *  out: receives order*order floats; out_count: its capacity in floats (>= order*order).
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, out_count too small:
 *  PRT_ARRAY_TOO_SMALL, NaN/inf or zero direction). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_evaluate(uint32_t order, const float* direction, float* out, uint32_t out_count);

/** An RGB equirectangular (latitude-longitude) radiance map.
 *  Texel (row, column) covers theta in [pi row / height, pi (row+1) / height] and phi in
 *  [2 pi column / width, 2 pi (column+1) / width]: ROW 0 IS THE +Z POLE (theta = 0, the "up"
 *  of the map), the last row touches -Z, column 0 starts at +X and columns run towards +Y.
 *  Each texel is evaluated at its centre direction and weighted by its exact solid angle
 *  d_omega = (2 pi / width) (cos theta_top - cos theta_bottom), so the weights sum to 4 pi
 *  exactly and a constant map of radiance 1 projects to l_00 = 2 sqrt(pi) = 3.544908. */
typedef struct opal_sh_equirect_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC; next must be NULL */
    /** Texel (row, column) channel c is pixels[row * row_stride + column * 3 + c]: linear RGB
     *  radiance, every value finite. Required. */
    const float* pixels;
    uint32_t width;      /**< texels per row, > 0 */
    uint32_t height;     /**< rows, > 0 */
    uint32_t row_stride; /**< floats from one row to the next, >= width * 3; 0 = width * 3 */
    uint32_t order;      /**< SH order of the result, 2..6 */
} opal_sh_equirect_desc;

/** Projects an equirectangular map into RGB SH (channel-major, see the top of this file).
 *  desc: required, see opal_sh_equirect_desc. out: receives 3 * order^2 floats;
 *  out_count: its capacity (>= 3 * order^2).
 *  Errors: INVALID_ARGUMENT (NULL, header type/size, a chained struct, order (PRT_SH_ORDER),
 *  zero width or height, row_stride < width * 3 (PRT_SH_ROW_STRIDE), a non-finite texel (the
 *  message names its row, column and channel), out_count too small (PRT_ARRAY_TOO_SMALL)).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_project_equirect(const opal_sh_equirect_desc* desc, float* out, uint32_t out_count);

/** An RGB cube map of radiance. Faces in the order +X, -X, +Y, -Y, +Z, -Z, each size x size
 *  texels, with the OpenGL / Direct3D cube-map orientation: with s = (column + 0.5) / size and
 *  t = (row + 0.5) / size (row 0 first in memory), u = 2s - 1 and v = 2t - 1, the texel centre
 *  looks along
 *    +X: (1, -v, -u)   -X: (-1, -v, u)   +Y: (u, 1, v)
 *    -Y: (u, -1, -v)   +Z: (u, -v, 1)    -Z: (-u, -v, -1)   (then normalised).
 *  Each texel is weighted by its exact solid angle, the signed sum of
 *  atan2(u v, sqrt(u^2 + v^2 + 1)) over its four corners, so the weights sum to 4 pi at every
 *  resolution. */
typedef struct opal_sh_cubemap_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC; next must be NULL */
    /** Face f texel (row, column) channel c is faces[f][row * row_stride + column * 3 + c]:
     *  linear RGB radiance, finite. All six required (they may point into one allocation). */
    const float* faces[6];
    uint32_t size;       /**< texels per face edge, > 0 */
    uint32_t row_stride; /**< floats from one row to the next, >= size * 3; 0 = size * 3 */
    uint32_t order;      /**< SH order of the result, 2..6 */
    uint32_t reserved;   /**< must be 0 (no implicit tail padding) */
} opal_sh_cubemap_desc;

/** Projects a cube map into RGB SH (channel-major).
 *  desc: required, see opal_sh_cubemap_desc. out / out_count: >= 3 * order^2 floats.
 *  Errors: INVALID_ARGUMENT (NULL desc or face, header type/size, a chained struct, order
 *  (PRT_SH_ORDER), zero size, row_stride < size * 3 (PRT_SH_ROW_STRIDE), reserved != 0, a
 *  non-finite texel (the message names the face, row, column and channel), out_count too small
 *  (PRT_ARRAY_TOO_SMALL)). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_project_cubemap(const opal_sh_cubemap_desc* desc, float* out, uint32_t out_count);

/** Writes the exact solid angle (steradians) of texel (column, row) of a size x size cube face
 *  (the same for all six faces), as used by opal_sh_project_cubemap.
 *  size: > 0. column, row: < size. solid_angle: required.
 *  Errors: INVALID_ARGUMENT (NULL, zero size, column or row out of range:
 *  PRT_SH_TEXEL_OUT_OF_RANGE).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_cubemap_texel_solid_angle(uint32_t size, uint32_t column, uint32_t row,
                                                       float* solid_angle);

/** A directional light (a Dirac delta of radiant intensity): out_c = intensity[c] * y(direction).
 *  order: 2..6. direction: towards the light, finite, non-zero (normalised).
 *  intensity: float[3] RGB, finite. out / out_count: >= 3 * order^2 floats (channel-major).
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, NaN/inf, zero direction, out_count:
 *  PRT_ARRAY_TOO_SMALL). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_project_directional(uint32_t order, const float* direction, const float* intensity,
                                                 float* out, uint32_t out_count);

/** A disc (cone, cap) light: constant radiance inside the cone of half-angle `half_angle`
 *  radians about `axis`, zero outside. Exact closed form: the cap's zonal coefficients
 *  z_l = 2 pi sqrt((2l+1)/(4 pi)) integral_{cos half_angle}^1 P_l(t) dt (e.g.
 *  z_0 = sqrt(pi)(1 - cos), z_1 = 1.534990 sin^2), rotated onto the axis with
 *  l_lm = sqrt(4 pi/(2l+1)) z_l y_lm(axis).
 *  order: 2..6. axis: finite, non-zero (normalised). half_angle: finite, in (0, pi] (pi is
 *  the whole sphere). radiance: float[3] RGB, finite. out / out_count: >= 3 * order^2 floats.
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, NaN/inf, zero axis, half_angle out of
 *  range: PRT_SH_HALF_ANGLE, out_count: PRT_ARRAY_TOO_SMALL). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_project_cap(uint32_t order, const float* axis, float half_angle,
                                         const float* radiance, float* out, uint32_t out_count);

/** A spherical light of uniform radiance, seen from the origin: the cap about `center` with
 *  sin(half_angle) = radius / |center|. E.g. radius 1 at distance 3 along +Z with radiance 1
 *  gives l_00 = 0.101368, l_10 = 0.170554.
 *  order: 2..6. center: float[3], position of the sphere's centre relative to the receiving
 *  point, finite. radius: finite, > 0 and < |center| (the point must be outside the sphere).
 *  radiance: float[3] RGB, finite. out / out_count: >= 3 * order^2 floats.
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, NaN/inf, radius <= 0: PRT_SH_RADIUS,
 *  radius >= |center|: PRT_SH_INSIDE_SPHERE, out_count: PRT_ARRAY_TOO_SMALL).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_project_sphere(uint32_t order, const float* center, float radius,
                                            const float* radiance, float* out, uint32_t out_count);

/** A sky / hemisphere light: radiance `sky` over the hemisphere about `up` (a cap of half-angle
 *  pi/2: z = sqrt(pi), 1.534990, 0, -0.586184, 0, ...) plus radiance `ground` over the
 *  opposite one. ground = (0, 0, 0) is the plain sky light.
 *  order: 2..6. up: finite, non-zero (normalised). sky, ground: float[3] RGB, finite.
 *  out / out_count: >= 3 * order^2 floats.
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, NaN/inf, zero up, out_count:
 *  PRT_ARRAY_TOO_SMALL). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_project_hemisphere(uint32_t order, const float* up, const float* sky,
                                                const float* ground, float* out, uint32_t out_count);

/** Rotates `channels` SH vectors by the rotation matrix R with the Ivanic-Ruedenberg recurrence
 *  (a block-diagonal, orthogonal matrix; nothing leaks between bands). The result describes
 *  the rotated function g(s) = f(R^T s): a lobe about direction d becomes the same lobe about
 *  R d. To light an object rotated by R with a world-space light, rotate the light by R^T.
 *  order: 2..6. rotation: column-major float[9], a proper rotation (see DIRECTIONS AND
 *  MATRICES). channels: 1 or 3. in, out: channels * order^2 floats each (channel-major);
 *  out may equal in. count: the number of floats in each of in and out (>= channels*order^2).
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, channels: PRT_CHANNELS, count:
 *  PRT_ARRAY_TOO_SMALL, NaN/inf, not a rotation: PRT_SH_NOT_ROTATION).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_rotate(uint32_t order, const float* rotation, uint32_t channels, const float* in,
                                    float* out, uint32_t count);

/** Rotates a zonal harmonic (a function symmetric about +Z, given by its order m = 0
 *  coefficients zonal[l], l = 0..order-1) onto `axis`:
 *  out[l*l + l + m] = sqrt(4 pi / (2l+1)) * zonal[l] * y_lm(axis). One channel.
 *  order: 2..6. zonal: order floats, finite. axis: finite, non-zero (normalised).
 *  out / out_count: >= order^2 floats.
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, NaN/inf, zero axis, out_count:
 *  PRT_ARRAY_TOO_SMALL). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_rotate_zonal(uint32_t order, const float* zonal, const float* axis, float* out,
                                          uint32_t out_count);

/** Convolves radiance with the clamped cosine max(cos, 0): out_lm = A_l in_lm with
 *  A_l = pi, 2 pi/3, pi/4, 0, -pi/24, 0 for l = 0..5 (A_l = sqrt(4 pi/(2l+1)) h_l, h_l the
 *  clamped cosine's zonal coefficients 0.886227, 1.023327, 0.495416, 0, -0.110778, 0).
 *  Evaluating the result at a normal n gives irradiance E(n) = sum A_l L_lm y_lm(n); divide
 *  by pi (and multiply by the albedo) for diffuse exit radiance.
 *  order: 2..6. channels: 1 or 3. in, out: channels * order^2 floats; out may equal in.
 *  count: floats in each of in and out. Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER,
 *  channels: PRT_CHANNELS, count: PRT_ARRAY_TOO_SMALL, NaN/inf). Thread-safe, no context
 *  needed. */
OPAL_API opal_result opal_sh_convolve_clamped_cosine(uint32_t order, uint32_t channels, const float* in, float* out,
                                                     uint32_t count);

/** Windows against ringing (Gibbs overshoot of truncated SH). Band l is multiplied by w_l. */
typedef enum opal_sh_window {
    /** w_l = 1 (copies in to out). */
    OPAL_SH_WINDOW_NONE = 0,
    /** Hann: w_l = (1 + cos(pi l / width)) / 2 for l < width, 0 beyond. */
    OPAL_SH_WINDOW_HANN = 1,
    /** Lanczos sigma factors: w_l = sin(pi l / width) / (pi l / width), w_0 = 1, 0 for
     *  l >= width. */
    OPAL_SH_WINDOW_LANCZOS = 2,
    /** Deringing by the smallest sufficient smoothing: w_l = 1 / (1 + lambda (l (l+1))^2) (the
     *  minimiser of squared error plus lambda times the squared Laplacian, as in Sloan's
     *  "Stupid Spherical Harmonics Tricks"), with lambda the smallest value (found by
     *  bisection to a relative 1e-6) for which the reconstruction of every channel whose
     *  l_00 > 0 is non-negative at 2048 Fibonacci-sphere directions. An already non-negative
     *  signal is returned unchanged (lambda = 0); channels with l_00 <= 0 cannot be made
     *  non-negative and do not constrain lambda. `width` is ignored. Effect: the negative
     *  lobes a bright small light leaves opposite itself vanish at the cost of some blur. */
    OPAL_SH_WINDOW_DERING = 3,
    OPAL_SH_WINDOW_MAX_ENUM = 0x7FFFFFFF
} opal_sh_window;

/** Applies a window to `channels` SH vectors (the same factors to every channel).
 *  order: 2..6. channels: 1 or 3. window: an opal_sh_window. width: HANN and LANCZOS only,
 *  finite and > 0, or 0 for the default width = order (so every kept band is attenuated and
 *  band `order` would be the first zero one). in, out: channels * order^2 floats; out may equal
 *  in. count: floats in each. out_lambda: optional (may be NULL); receives the lambda DERING
 *  used (0 for the other windows).
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, channels: PRT_CHANNELS, count:
 *  PRT_ARRAY_TOO_SMALL, window out of range, NaN/inf or negative width: PRT_SH_WINDOW_WIDTH).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_apply_window(uint32_t order, uint32_t channels, uint32_t window, float width,
                                          const float* in, float* out, uint32_t count, float* out_lambda);

/** Converts SH vectors between this convention and the Condon-Shortley one (Sloan / D3DX):
 *  negates every coefficient with odd |m| (for order 2: indices 1 and 3, i.e. y_1,-1 and y_11).
 *  The conversion is its own inverse, so one function serves both directions.
 *  order: 2..6. channels: 1 or 3. in, out: channels * order^2 floats; out may equal in.
 *  count: floats in each. Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, channels:
 *  PRT_CHANNELS, count: PRT_ARRAY_TOO_SMALL, NaN/inf). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_convert_phase(uint32_t order, uint32_t channels, const float* in, float* out,
                                           uint32_t count);

/* ---- SH products (triple products) ----------------------------------------------------------
 *
 * The product of two functions f = sum a_i y_i and g = sum b_j y_j is not band-limited to
 * their order; its order-n projection is
 *     out_k = integral f g y_k = sum_ij C_ijk a_i b_j,  C_ijk = integral over S^2 y_i y_j y_k,
 * with C the triple-product (Gaunt / Clebsch-Gordan) tensor: symmetric in i, j, k, zero unless
 * |l_i - l_j| <= l_k <= l_i + l_j and l_i + l_j + l_k is even, C_0jk = delta_jk / (2 sqrt(pi)).
 * This turns a probe's visibility T (opal_prt_bake_probes) and distant lighting l into the
 * SH of the shadowed incident radiance L(s) V(p, s). Since f g has bands up to 2(n-1), the
 * order-n result is exact only where the true product has no higher bands (e.g. one factor
 * constant); project the factors to a higher order when that matters.
 */

/** The order-n projection of the product of two order-n SH functions (see above), channel by
 *  channel: out[c n^2 + k] = sum_ij C_ijk a[c n^2 + i] b[c n^2 + j]. The constant function 1
 *  has a = (2 sqrt(pi), 0, ...) (3.544908) and leaves b unchanged. The product is commutative.
 *  order: 2..6. a, b: channels * order^2 floats each (channel-major), finite. channels: 1 or 3
 *  (both factors have the same channel count; replicate a monochrome factor for RGB).
 *  out / out_count: >= channels * order^2 floats; out may equal a or b.
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, channels: PRT_CHANNELS, out_count:
 *  PRT_ARRAY_TOO_SMALL, NaN/inf naming the element). Thread-safe, no context needed. */
OPAL_API opal_result opal_sh_product(uint32_t order, const float* a, const float* b, uint32_t channels, float* out,
                                     uint32_t out_count);

/* ---- diffuse transfer baking (precomputation) ------------------------------------------------
 *
 * opal_prt_bake_diffuse ray-traces a host triangle mesh on the CPU (Embree 3) and writes one
 * diffuse transfer vector per vertex (Sloan, Kautz & Snyder 2002): at run time the exit
 * radiance of vertex v is L_out(v) = sum_i T_i(v) l_i per colour channel, with l the lighting's
 * SH coefficients (radiance, this file's convention, in the mesh's own frame), so a constant
 * environment of radiance 1 (l_00 = 2 sqrt(pi)) gives L_out = albedo on an unoccluded vertex.
 *
 * ESTIMATOR (the units are those of a BRDF times a solid angle, i.e. dimensionless)
 *   Each vertex v with position p, unit normal n and albedo rho draws N = rays_per_vertex
 *   directions s_j uniformly over the hemisphere about n (pdf 1/(2 pi)), jittered-stratified:
 *   with k = floor(sqrt(N)), the first k*k fill a k x k grid in (cos theta, phi), the rest are
 *   plain uniform; every s_j is uniform on its own, so the equal-weight mean is unbiased and
 *   never noisier than plain uniform sampling. Then, with H(s) = max(n.s, 0):
 *     T0_i(v) = (rho/pi) (2 pi / N) sum_j V(p, s_j) H(s_j) y_i(s_j)           (direct)
 *     Tb_i(v) = (rho/pi) (2 pi / N) sum_j (1 - V(p, s_j)) H(s_j) T(b-1)_i(q_j)  (bounce b >= 1)
 *   where V = 1 when the ray escapes, q_j is the first hit and T(b-1)(q_j) is the previous
 *   bounce's transfer interpolated barycentrically over the hit triangle's three vertices
 *   (whichever side was hit). UNSHADOWED uses V = 1, SHADOWED the direct term, INTERREFLECTED
 *   the sum T0 + T1 + ... + T_bounces. The same directions are reused in every pass. Each
 *   vertex has its own random stream seeded from (seed, vertex index): the output does not
 *   depend on thread_count. Ray origins are offset along the normal by 2e-5 times the mesh's
 *   bounding-box diagonal.
 *
 * ALBEDO
 *   albedos (optional, per-vertex linear RGB in [0, 1]; NULL = 1) enters each bounce at the
 *   gather (the hit point's interpolated rho T). By default the vertex's OWN albedo is factored
 *   out: the output is T / rho(v), to be multiplied by an albedo (map) at run time, so for
 *   bounces 0 the output does not depend on albedos at all. OPAL_PRT_BAKE_INCLUDE_ALBEDO
 *   writes T itself. With channels = 1 the albedo used is the mean (r + g + b) / 3.
 *
 * OUTPUT LAYOUT
 *   transfer_out[(v * channels + c) * order^2 + i]: per vertex, channel-major (all of red's
 *   order^2 coefficients, then green's, then blue's), in this file's SH convention.
 *   channels = 1 writes one vector per vertex (monochrome; colour bleeding needs 3).
 */

/** Which light paths the transfer includes. */
typedef enum opal_prt_bake_mode {
    /** V = 1: the clamped cosine only (equivalent to an irradiance map). No rays are cast. */
    OPAL_PRT_BAKE_MODE_UNSHADOWED = 0,
    /** Direct light with visibility (one occlusion ray per sample). */
    OPAL_PRT_BAKE_MODE_SHADOWED = 1,
    /** Shadowed plus `bounces` interreflection passes (bounces = 0 equals SHADOWED). */
    OPAL_PRT_BAKE_MODE_INTERREFLECTED = 2,
    OPAL_PRT_BAKE_MODE_MAX_ENUM = 0x7FFFFFFF
} opal_prt_bake_mode;

/** opal_prt_bake_desc.flags bits. */
typedef enum opal_prt_bake_flag_bits {
    /** Multiply the output by each vertex's own albedo (default: factored out). */
    OPAL_PRT_BAKE_INCLUDE_ALBEDO = 0x1,
    OPAL_PRT_BAKE_FLAG_BITS_MAX_ENUM = 0x7FFFFFFF
} opal_prt_bake_flag_bits;

/** Largest opal_prt_bake_desc.bounces accepted. */
#define OPAL_PRT_BAKE_MAX_BOUNCES 64

/** Progress of a bake: fraction in [0, 1] of the work done. Called on the thread that called
 *  opal_prt_bake_diffuse (never concurrently), at least once at the start (0) and once at the
 *  end (1) before anything is written. Returning non-zero cancels the bake: the call returns
 *  OPAL_ERROR_CANCELLED and leaves transfer_out untouched. Must not call opal_prt_bake_diffuse. */
typedef uint32_t (*opal_prt_bake_progress_callback)(float fraction, void* user_data);

/** A diffuse transfer bake of one triangle mesh. Zero-initialise, then set the fields. */
typedef struct opal_prt_bake_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC; next must be NULL */
    /** float[3] per vertex, finite. Required. */
    const float* positions;
    /** float[3] per vertex, finite and non-zero (normalised here). Required. */
    const float* normals;
    /** float[3] linear RGB albedo per vertex, each in [0, 1]; NULL = white (1, 1, 1). */
    const float* albedos;
    /** uint32_t[3] per triangle, each < vertex_count. Required. Triangles may be degenerate. */
    const uint32_t* indices;
    uint32_t vertex_count;    /**< > 0 */
    uint32_t triangle_count;  /**< > 0 */
    uint32_t order;           /**< SH order of the transfer, 2..6 */
    uint32_t mode;            /**< an opal_prt_bake_mode */
    uint32_t rays_per_vertex; /**< N above, > 0 (the only setting of UNSHADOWED's accuracy too) */
    uint32_t bounces;         /**< INTERREFLECTED: 0..OPAL_PRT_BAKE_MAX_BOUNCES; other modes: 0 */
    uint64_t seed;            /**< any value; the same seed gives bit-identical output */
    uint32_t thread_count;    /**< threads including the caller (at most 256 used); 0 = hardware */
    uint32_t flags;           /**< opal_prt_bake_flag_bits */
    uint32_t channels;        /**< 1 (monochrome) or 3 (RGB) */
    uint32_t reserved;        /**< must be 0 (no implicit tail padding) */
    opal_prt_bake_progress_callback progress; /**< optional */
    void* progress_user_data;                 /**< passed to progress; never dereferenced */
} opal_prt_bake_desc;

/** Bakes per-vertex diffuse transfer (see the section comment above for the estimator, the
 *  albedo convention and the output layout).
 *  desc: required. transfer_out: receives vertex_count * channels * order^2 floats;
 *  transfer_count: its capacity in floats.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL pointers, header type/size, a chained
 *  struct, zero counts, an index out of range (naming the triangle; PRT_TRIANGLE_INDEX),
 *  NaN/inf positions, normals or albedos, a zero normal, an albedo outside [0, 1]
 *  (PRT_ALBEDO), order outside 2..6 (PRT_SH_ORDER), mode out of range, flags out of range
 *  (PRT_UNKNOWN_FLAGS), rays_per_vertex 0, bounces too large (PRT_BAKE_TOO_MANY_BOUNCES) or
 *  non-zero outside INTERREFLECTED (PRT_BAKE_BOUNCES_NOT_INTERREFLECTED), channels other than
 *  1 or 3 (PRT_CHANNELS), reserved != 0, transfer_count too small (PRT_ARRAY_TOO_SMALL));
 *  CANCELLED (the progress callback asked to stop); BACKEND_ERROR (Embree failed);
 *  OUT_OF_MEMORY. On any failure transfer_out is left untouched.
 *  Thread-safe (no shared state), no context needed. Blocks until done. */
OPAL_API opal_result opal_prt_bake_diffuse(const opal_prt_bake_desc* desc, float* transfer_out,
                                           uint64_t transfer_count);

/** Applies diffuse transfer on the CPU ("relighting"): the exit radiance of every vertex,
 *      out[3 v + c] = a_c(v) * sum_i T(v, c)_i l_(c, i)
 *  with T(v, c) = transfer[(v * channels + c) * order^2 ...] for channels = 3, or the single
 *  vector transfer[v * order^2 ...] for every colour channel when channels = 1 (monochrome
 *  transfer, RGB light), l the RGB lighting (channel-major, order^2 coefficients per channel,
 *  in the mesh's frame: rotate it with opal_sh_rotate first for a rotated object) and a(v) the
 *  albedo (albedos[3 v + c], or 1 when albedos is NULL) for transfer baked with the albedo
 *  factored out. This is what the GPU runtime's vertex stage computes, for hosts that shade on
 *  the CPU (or want a reference).
 *  order: 2..6, the order of both transfer and lighting. channels: 1 or 3.
 *  transfer: vertex_count * channels * order^2 floats (opal_prt_bake_diffuse's layout); not
 *  validated value by value (a NaN in it gives a NaN colour, never a failure).
 *  vertex_count: > 0. lighting: 3 * order^2 floats, finite. albedos: optional, 3 per vertex.
 *  thread_count: threads including the caller (at most 256 used); 0 = hardware concurrency.
 *  out: receives 3 * vertex_count floats; out_count: its capacity in floats.
 *  PRECISION: float arithmetic (this is a per-frame path bound by memory bandwidth): each dot
 *  product sums 8 interleaved float partial sums in a fixed order, so the result is the same
 *  for every thread_count, within a few float ulps of the double-precision sum.
 *  Errors: INVALID_ARGUMENT (NULL transfer, lighting or out; order outside 2..6
 *  (PRT_SH_ORDER); channels other than 1 or 3 (PRT_CHANNELS); vertex_count 0; NaN/inf
 *  lighting, naming the coefficient; out_count too small (PRT_ARRAY_TOO_SMALL)). On failure
 *  out is untouched. Thread-safe, no context needed. Blocks until done. */
OPAL_API opal_result opal_prt_relight_vertices(uint32_t order, uint32_t channels, const float* transfer,
                                               uint32_t vertex_count, const float* lighting,
                                               const float* albedos, uint32_t thread_count, float* out,
                                               uint64_t out_count);


/* ---- glossy transfer and CPCA compression -----------------------------------------------------
 */

/** A read-only view of vectors compressed by clustered principal component analysis (CPCA,
 *  Sloan et al. 2003): every sample s (e.g. a vertex) has one vector x_s of `dimension` floats,
 *  approximated by its cluster's affine subspace
 *      x_s ~ mean_c + sum_{i < pca_count} weights[s * pca_count + i] basis_{c,i},  c = cluster_ids[s],
 *  with mean_c at means[c * dimension] and basis_{c,i} at bases[(c * pca_count + i) * dimension];
 *  the basis vectors of one cluster are orthonormal. pca_count = 0 is vector quantisation (the
 *  cluster mean alone; bases and weights are then NULL). No header: it is embedded in, or
 *  pointed to by, the structs that produce and consume CPCA data; the arrays belong to whoever
 *  filled the view and must outlive every call it is passed to. */
typedef struct opal_prt_cpca_view {
    uint32_t dimension;     /**< floats per vector, > 0 */
    uint32_t cluster_count; /**< clusters, >= 1 */
    uint32_t pca_count;     /**< basis vectors per cluster, 0..dimension */
    uint32_t sample_count;  /**< vectors, > 0 */
    const float* means;     /**< cluster_count * dimension floats */
    const float* bases;     /**< cluster_count * pca_count * dimension floats; NULL when pca_count = 0 */
    const uint32_t* cluster_ids; /**< sample_count ids, each < cluster_count */
    const float* weights;   /**< sample_count * pca_count floats; NULL when pca_count = 0 */
} opal_prt_cpca_view;

/* CPCA COMPRESSION (opal_prt_cpca_compress; usable on any vector data: diffuse transfer
 * vectors, glossy transfer matrices flattened to vectors, anything else)
 *
 *   Input: S = sample_count vectors x_s of D = dimension floats, a cluster count K, a PCA count
 *   N (0..D). Each cluster c has a mean mu_c and N orthonormal basis vectors b_{c,k}; a sample
 *   in cluster c is reconstructed as mu_c + sum_k w_{s,k} b_{c,k} with w_{s,k} = b_{c,k}.(x_s - mu_c)
 *   and its squared error is e_s = |x_s - that|^2. The objective is E = sum_s e_s.
 *
 *   Algorithm (iterative CPCA, Sloan et al. 2003):
 *     1. Initial clustering: desc->initial_cluster_ids when given (used exactly as is);
 *        otherwise K seed vectors are chosen by k-means++ seeding from a splitmix64 stream
 *        seeded with desc->seed (the first seed is a uniformly chosen sample, each further one
 *        a sample chosen with probability proportional to its squared distance to the nearest
 *        seed so far; when every remaining distance is 0 no more seeds are chosen), and each
 *        sample joins its nearest seed (ties: the lowest cluster index).
 *     2. FIT: for every cluster with members, mu_c = the members' mean and b_{c,0..N-1} = the
 *        eigenvectors of the N largest eigenvalues of the cluster's scatter matrix
 *        S_c = sum_{s in c} (x_s - mu_c)(x_s - mu_c)^T (ties by eigenvalue in index order; each
 *        vector's largest-magnitude component, the first one on ties, is made positive). This
 *        is the least-squares optimum for the fixed clustering: cluster c's error is exactly
 *        the sum of the D - N discarded eigenvalues of S_c. A cluster with no member gets
 *        mu_c = 0 and b_{c,k} = the k-th unit vector (its error is 0).
 *     3. ASSIGN (repeated `iterations` times, each followed by FIT): every sample moves to the
 *        cluster whose affine subspace (mean + N-dimensional basis) reconstructs it with the
 *        least squared error (ties: it stays, else the lowest index). Then every empty cluster,
 *        in index order, is re-seeded with the sample of largest error among the clusters
 *        keeping at least two members (ties: the lowest sample index), if that error is > 0.
 *        Both steps, and FIT, never increase E, so E is non-increasing over the iterations. An
 *        ASSIGN that changes no cluster id ends the loop early (a fixed point).
 *   With N = 0 this is Lloyd's k-means (vector quantisation); with K = 1 it is global PCA;
 *   with iterations = 0 and initial_cluster_ids it is "static" per-cluster PCA of the given
 *   clustering. All sums run in double in a fixed order and each cluster's and each sample's
 *   work is independent, so the result is bit-identical for every thread_count.
 *   Cost per iteration: O(S K N D) for ASSIGN plus O(S D^2 + K D^3) for FIT (an eigen-
 *   decomposition of every D x D scatter matrix by Householder tridiagonalisation and implicit
 *   QL, in double).
 */

/** Largest opal_prt_cpca_desc.dimension accepted (a D x D double scatter matrix per thread). */
#define OPAL_PRT_CPCA_MAX_DIMENSION 4096
/** Largest opal_prt_cpca_desc.cluster_count accepted. */
#define OPAL_PRT_CPCA_MAX_CLUSTERS 65536
/** Largest opal_prt_cpca_desc.iterations accepted. */
#define OPAL_PRT_CPCA_MAX_ITERATIONS 1000

/** A CPCA compression of sample_count vectors. Zero-initialise, then set the fields. */
typedef struct opal_prt_cpca_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC; next must be NULL */
    /** Vector s is vectors[s * dimension .. s * dimension + dimension - 1]; every value finite.
     *  Required. */
    const float* vectors;
    /** Optional: sample_count ids, each < cluster_count, the initial clustering (step 1). */
    const uint32_t* initial_cluster_ids;
    uint32_t sample_count;  /**< S, > 0 */
    uint32_t dimension;     /**< D, 1..OPAL_PRT_CPCA_MAX_DIMENSION */
    uint32_t cluster_count; /**< K, 1..OPAL_PRT_CPCA_MAX_CLUSTERS; may exceed sample_count (the
                                 surplus clusters stay empty) */
    uint32_t pca_count;     /**< N, 0..dimension (N = dimension reconstructs exactly) */
    uint32_t iterations;    /**< ASSIGN + FIT rounds after the first FIT, 0..OPAL_PRT_CPCA_MAX_ITERATIONS */
    uint32_t thread_count;  /**< threads including the caller (at most 256 used); 0 = hardware */
    uint64_t seed;          /**< k-means++ seeding stream; ignored with initial_cluster_ids */
    /** Optional; the semantics of opal_prt_bake_diffuse's callback (0 first, 1 last, non-zero
     *  cancels with OPAL_ERROR_CANCELLED and every output untouched). Must not call
     *  opal_prt_cpca_compress. */
    opal_prt_bake_progress_callback progress;
    void* progress_user_data; /**< passed to progress; never dereferenced */
} opal_prt_cpca_desc;

/** Where opal_prt_cpca_compress writes its result: caller-owned arrays, each with its capacity
 *  (in elements), laid out exactly as opal_prt_cpca_view reads them, so a view over these
 *  arrays (with the desc's counts) describes the compression. */
typedef struct opal_prt_cpca_output {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT; next must be NULL */
    float* means;       /**< receives K * D floats (mu_c at means[c * D]). Required. */
    float* bases;       /**< receives K * N * D floats (b_{c,k} at bases[(c * N + k) * D]);
                             required when N > 0, ignored (may be NULL) when N = 0 */
    uint32_t* cluster_ids; /**< receives S cluster ids. Required. */
    float* weights;     /**< receives S * N floats (w_{s,k} at weights[s * N + k]); required
                             when N > 0, ignored when N = 0 */
    double* cluster_errors; /**< optional: receives K doubles, cluster c's squared error */
    uint64_t means_count;       /**< capacity of means, >= K * D */
    uint64_t bases_count;       /**< capacity of bases, >= K * N * D (when N > 0) */
    uint64_t cluster_ids_count; /**< capacity of cluster_ids, >= S */
    uint64_t weights_count;     /**< capacity of weights, >= S * N (when N > 0) */
    uint64_t cluster_errors_count; /**< capacity of cluster_errors, >= K (when given) */
    /** Written: E = sum of the squared errors e_s, computed in double from the double-precision
     *  fit (before its rounding to float). */
    double total_error;
    uint32_t iterations_done; /**< written: the ASSIGN + FIT rounds run (<= iterations) */
    uint32_t reserved;        /**< must be 0 (no implicit tail padding); not written */
} opal_prt_cpca_output;

/** Compresses vectors by iterative CPCA (see CPCA COMPRESSION above).
 *  desc: required. output: required; its header, arrays and capacities are read, and on
 *  success the arrays, total_error and iterations_done are written.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL pointers, header type/size, a chained
 *  struct, sample_count or dimension 0, dimension too large (PRT_CPCA_DIMENSION_TOO_LARGE),
 *  cluster_count too large (PRT_CPCA_TOO_MANY_CLUSTERS), iterations too large
 *  (PRT_CPCA_TOO_MANY_ITERATIONS), cluster_count 0, pca_count > dimension
 *  (PRT_CPCA_PCA_COUNT), a non-finite vector element (naming sample and component), an
 *  initial cluster id >= cluster_count (naming the sample; PRT_CPCA_CLUSTER_ID), a capacity
 *  too small (PRT_ARRAY_TOO_SMALL), output->reserved != 0); CANCELLED (the progress callback
 *  asked to stop);
 *  OUT_OF_MEMORY. On any failure nothing in output is written.
 *  Thread-safe (no shared state), no context needed. Blocks until done. */
OPAL_API opal_result opal_prt_cpca_compress(const opal_prt_cpca_desc* desc, opal_prt_cpca_output* output);

/** Reconstructs every sample of a CPCA view in float: out[s * D + d] =
 *  means[c * D + d] + sum_k weights[s * N + k] bases[(c * N + k) * D + d], c = cluster_ids[s],
 *  summed in double in k order and rounded once.
 *  view: required, dimension > 0, cluster_count > 0, sample_count > 0, pca_count <= dimension,
 *  means / cluster_ids (and bases / weights when pca_count > 0) non-NULL, every id <
 *  cluster_count, every float finite. out / out_count: >= sample_count * dimension floats.
 *  Errors: INVALID_ARGUMENT (as listed, naming the field: pca_count > dimension
 *  PRT_CPCA_PCA_COUNT, a cluster id out of range PRT_CPCA_CLUSTER_ID, out_count too small
 *  PRT_ARRAY_TOO_SMALL). Thread-safe, no context needed. */
OPAL_API opal_result opal_prt_cpca_reconstruct(const opal_prt_cpca_view* view, float* out, uint64_t out_count);

/** The CPU half of CPCA rendering (Sloan et al. 2003, section 4): when every vector of the view is a
 *  stack of `channels` row-major rows x cols matrices (vector element (ch * rows + j) * cols + i
 *  is M[ch][j][i]; dimension must equal channels * rows * cols), multiplies each cluster's mean
 *  and each of its basis matrices by the lighting vector:
 *      out[((c * (N + 1) + k) * C + ch) * rows + j] = sum_i A_k[tc][j][i] lighting[lc * cols + i]
 *  with A_0 = mu_c, A_k = b_{c,k-1} (k = 1..N), C = max(channels, light_channels) output
 *  channels, tc = (channels == 1 ? 0 : ch) and lc = (light_channels == 1 ? 0 : ch) (a
 *  monochrome transfer is applied to every light channel; a monochrome light to every transfer
 *  channel). Summed in double in i order. A sample s of cluster c then has the exit vector
 *      e_s[ch][j] = out[(c (N+1) + 0) ...][ch][j] + sum_k w_{s,k} out[(c (N+1) + k) ...][ch][j],
 *  which equals (reconstructed M_s) l exactly in exact arithmetic.
 *  view: as for opal_prt_cpca_reconstruct. channels, light_channels: 1 or 3 (equal when both
 *  are 3). rows, cols: > 0. lighting: light_channels * cols floats, finite (channel-major, e.g.
 *  RGB SH light of order n with cols = n^2). out / out_count: >= K (N + 1) C rows floats.
 *  Errors: INVALID_ARGUMENT (the view as for opal_prt_cpca_reconstruct, channels or
 *  light_channels (PRT_CHANNELS), zero rows or cols, dimension != channels * rows * cols
 *  (PRT_CPCA_DIMENSION), NaN/inf lighting, out_count too small (PRT_ARRAY_TOO_SMALL)).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_prt_cpca_cluster_products(const opal_prt_cpca_view* view, uint32_t channels, uint32_t rows,
                                                    uint32_t cols, uint32_t light_channels, const float* lighting,
                                                    float* out, uint64_t out_count);

/* GLOSSY TRANSFER (opal_prt_bake_glossy; Sloan, Kautz & Snyder 2002, section 7)
 *
 *   Per vertex v a TRANSFER MATRIX T_v maps the lighting l (order n = light_order, n^2
 *   coefficients, this file's convention, in the mesh's own frame) to the SH coefficients
 *   (order m = transfer_order <= n, m^2 of them) of the TRANSFERRED INCIDENT RADIANCE at v, the
 *   radiance arriving at v from every direction, directly from the environment or via
 *   interreflection:  L_in(v, s) ~ sum_{j < m^2} (T_v l)_j y_j(s).
 *   Light from below the vertex's tangent plane (n.s <= 0) never reaches the surface (the
 *   BRDF times the cosine is 0 there), so it is defined as 0: the visibility is
 *   V(v, s) = [n.s > 0] x (1 when the ray from v along s escapes the mesh, else 0).
 *
 *   DIRECT:  T0_ji(v) = integral over the sphere of V(v, s) y_j(s) y_i(s) ds.
 *     UNSHADOWED drops the ray test: V = [n.s > 0], giving the hemisphere matrix
 *     H_ji(n) = integral_{n.s > 0} y_j y_i (H(n) + H(-n) is the identity by orthonormality).
 *     SHADOWED casts one occlusion ray per sample.
 *   BOUNCES (INTERREFLECTED, bounces = B >= 1): a ray that hits the mesh at q brings q's diffuse
 *     exit radiance, itself linear in the light: q's interreflected diffuse transfer vector
 *     Td(q) (opal_prt_bake_diffuse with the same order n, rays and seed, B - 1 bounces, its
 *     albedo INCLUDED, interpolated barycentrically over the hit triangle, either side), so
 *       T_ji(v) = T0_ji(v) + integral_{n.s > 0} (1 - V(v, s)) y_j(s) Td_i(q(v, s)) ds.
 *     The vertex's OWN albedo never enters T (it is incident radiance); the albedos of the
 *     surfaces light bounces off do, through Td. With channels = 1 the albedo is the mean
 *     (r + g + b) / 3 and one matrix serves every light channel; colour bleeding needs 3.
 *   ESTIMATOR: N = rays_per_vertex directions uniform over the hemisphere about n (pdf 1/(2 pi)),
 *     jittered-stratified like opal_prt_bake_diffuse (the same directions for the same seed and
 *     vertex, up to float rounding: the diffuse bake draws them in float), equal weights
 *     2 pi / N, in double; per-vertex random streams, so the
 *     output does not depend on thread_count. Ray origins are offset like the diffuse bake's.
 *
 *   PHONG-LIKE OUTGOING RADIANCE ([Sloan02, Ramamoorthi01])
 *   The glossy BRDF times the cosine is approximated by a lobe circularly symmetric about the
 *   reflected view direction r, normalised to integrate to 1:
 *       lobe(r.s) = ((e + 1) / (2 pi)) max(r.s, 0)^e,   e = the exponent >= 0,
 *   so L_out = integral lobe(r.s) L_in(v, s) ds. Its convolution factors (opal_prt_glossy_lobe)
 *       G_l = (e + 1) integral_0^1 t^e P_l(t) dt:  G_0 = 1, G_1 = (e+1)/(e+2), G_2 = e/(e+3), ...
 *   (e = 1 gives the normalised clamped cosine 1, 2/3, 1/4, 0, -1/24) make it diagonal in SH:
 *
 *   RUNTIME FORMULA (what a renderer evaluates per pixel or vertex, all in the mesh frame):
 *       e_v[ch] = M_v[tc] l[lc]      (m^2 values: e_j = sum_{i < n^2} M[tc][j][i] l[lc][i])
 *       r       = 2 (n . w_o) n - w_o
 *       L_out(v, w_o)[ch] = k_s[ch] * sum_{j < m^2} g_j y_j(r) e_v[ch][j]
 *   where M_v is the baked matrix, n the unit (interpolated) vertex normal, w_o the unit
 *   direction from the surface point TO the eye, y_j this file's SH basis, ch = 0..2 the output
 *   colour channel, tc = (channels == 1 ? 0 : ch), lc = the light's channel ch (RGB lighting is
 *   channel-major), k_s the specular colour chosen at run time (RGB, 1 = white), and
 *   g_j = G_{l(j)} for the band l(j) = floor(sqrt(j)) of coefficient j (G of the exponent of
 *   the renderer's choice) -- or g_j = 1 when the matrix was baked with
 *   OPAL_PRT_GLOSSY_APPLY_LOBE (M = G T, rows scaled by G_{l(j)}, exponent fixed at bake time).
 *   A diffuse term, if any, is added separately (opal_prt_bake_diffuse times the albedo).
 *   With CPCA (the matrices flattened to vectors of channels * m^2 * n^2 floats and compressed
 *   by opal_prt_cpca_compress), e_v = P_{c,0} + sum_k w_{v,k} P_{c,k} with the per-cluster
 *   products P of opal_prt_cpca_cluster_products(view, channels, m^2, n^2, 3, l, ...).
 *   Check value: a constant environment of radiance 1 (l_00 = 2 sqrt(pi)) over an unoccluded
 *   vertex viewed along its normal (r = n) gives e_j = the sky-hemisphere coefficients about n
 *   (sqrt(pi), 1.534990, 0, -0.586184, 0, 0.367410 zonal, opal_sh_project_hemisphere) and
 *   L_out = k_s sum_{l < m} G_l z_l sqrt((2l+1)/(4 pi)), which is exactly k_s for e = 1 at any
 *   order and tends to k_s (the lobe integral) as m grows for any e.
 *
 *   OUTPUT LAYOUT: out[((v * channels + c) * m^2 + j) * n^2 + i] = M_v[c][j][i]: per vertex,
 *   per channel, a row-major m^2 x n^2 matrix (row j = transferred coefficient, column
 *   i = light coefficient). This is the [channel][row][col] vector layout
 *   opal_prt_cpca_cluster_products reads with rows = m^2 and cols = n^2.
 */

/** opal_prt_glossy_bake_desc.flags bits. */
typedef enum opal_prt_glossy_flag_bits {
    /** Bake M = G T for desc->exponent (rows scaled by G_l); without it M = T. */
    OPAL_PRT_GLOSSY_APPLY_LOBE = 0x1,
    OPAL_PRT_GLOSSY_FLAG_BITS_MAX_ENUM = 0x7FFFFFFF
} opal_prt_glossy_flag_bits;

/** Largest Phong-like exponent accepted (opal_prt_glossy_lobe, opal_prt_glossy_bake_desc). */
#define OPAL_PRT_GLOSSY_MAX_EXPONENT 100000.0f

/** A glossy transfer bake: the mesh fields mean exactly what they mean in opal_prt_bake_desc.
 *  Zero-initialise, then set the fields. */
typedef struct opal_prt_glossy_bake_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC; next must be NULL */
    const float* positions;    /**< float[3] per vertex, finite. Required. */
    const float* normals;      /**< float[3] per vertex, finite, non-zero (normalised). Required. */
    /** float[3] linear RGB albedo per vertex in [0, 1]; NULL = white. Only bounces use it. */
    const float* albedos;
    const uint32_t* indices;   /**< uint32_t[3] per triangle, each < vertex_count. Required. */
    uint32_t vertex_count;     /**< > 0 */
    uint32_t triangle_count;   /**< > 0 */
    uint32_t light_order;      /**< n: SH order of the lighting (columns), 2..6 */
    uint32_t transfer_order;   /**< m: SH order of the transferred radiance (rows), 2..light_order */
    uint32_t mode;             /**< an opal_prt_bake_mode (see GLOSSY TRANSFER) */
    uint32_t rays_per_vertex;  /**< N, > 0 */
    uint32_t bounces;          /**< INTERREFLECTED: 0..OPAL_PRT_BAKE_MAX_BOUNCES; other modes: 0 */
    uint32_t thread_count;     /**< threads including the caller (at most 256 used); 0 = hardware */
    uint64_t seed;             /**< any value; the same seed gives bit-identical output */
    uint32_t flags;            /**< opal_prt_glossy_flag_bits */
    uint32_t channels;         /**< 1 (monochrome) or 3 (RGB) */
    /** The lobe exponent e with OPAL_PRT_GLOSSY_APPLY_LOBE: finite, 0..OPAL_PRT_GLOSSY_MAX_EXPONENT;
     *  must be 0 without it. */
    float exponent;
    uint32_t reserved;         /**< must be 0 (no implicit padding) */
    /** Optional; the semantics of opal_prt_bake_diffuse's callback (0 first, 1 last, non-zero
     *  cancels with OPAL_ERROR_CANCELLED and out untouched). Must not call opal_prt_bake_glossy. */
    opal_prt_bake_progress_callback progress;
    void* progress_user_data;  /**< passed to progress; never dereferenced */
} opal_prt_glossy_bake_desc;

/** Bakes per-vertex glossy transfer matrices (see GLOSSY TRANSFER above for the definition,
 *  the runtime formula and the output layout).
 *  desc: required. out: receives vertex_count * channels * transfer_order^2 * light_order^2
 *  floats; out_count: its capacity in floats.
 *  Errors: INVALID_ARGUMENT naming the argument (every opal_prt_bake_diffuse mesh and sampling
 *  error, light_order outside 2..6 (PRT_SH_ORDER), transfer_order outside 2..light_order
 *  (PRT_GLOSSY_TRANSFER_ORDER), flags out of range (PRT_UNKNOWN_FLAGS), exponent NaN/inf,
 *  negative or too large (PRT_GLOSSY_EXPONENT) or non-zero without OPAL_PRT_GLOSSY_APPLY_LOBE
 *  (PRT_GLOSSY_EXPONENT_WITHOUT_LOBE), channels (PRT_CHANNELS), reserved != 0, out_count too
 *  small (PRT_ARRAY_TOO_SMALL)); CANCELLED; BACKEND_ERROR (Embree failed);
 *  OUT_OF_MEMORY. On any failure out is left untouched.
 *  Thread-safe (no shared state), no context needed. Blocks until done. */
OPAL_API opal_result opal_prt_bake_glossy(const opal_prt_glossy_bake_desc* desc, float* out, uint64_t out_count);

/** Writes the Phong-like lobe's convolution factors out[l] = G_l, l = 0..order-1 (see GLOSSY
 *  TRANSFER): G_l = (e + 1) integral_0^1 t^e P_l(t) dt, exact (a sum over P_l's monomials,
 *  in double). order: 2..6. exponent: finite, 0..OPAL_PRT_GLOSSY_MAX_EXPONENT.
 *  out / out_count: >= order floats.
 *  Errors: INVALID_ARGUMENT (NULL, order: PRT_SH_ORDER, exponent: NOT_FINITE or
 *  PRT_GLOSSY_EXPONENT, out_count: PRT_ARRAY_TOO_SMALL). Thread-safe, no context needed. */
OPAL_API opal_result opal_prt_glossy_lobe(uint32_t order, float exponent, float* out, uint32_t out_count);


/* ---- irradiance-volume probes (transfer at points in space) ----------------------------------
 *
 * A grid of SH probes for lighting dynamic objects that move through a static scene
 * (irradiance volumes, Greger et al. 1998): opal_prt_bake_probes ray-traces the same kind of
 * host triangle mesh as opal_prt_bake_diffuse and writes, for every node of an axis-aligned
 * grid, ONE well-defined quantity: the SH projection of the node's VISIBILITY function over the
 * whole sphere (no cosine),
 *     T_i(p) = integral over S^2 of V(p, s) y_i(s) ds,
 * with V(p, s) = 1 when the ray from p along s escapes the mesh and 0 when it hits it (either
 * side). Unoccluded, T = (2 sqrt(pi), 0, 0, ...) (3.544908), the projection of a constant 1;
 * fully enclosed, T = 0; above an infinite floor, the hemisphere cap's zonal values
 * (sqrt(pi), 1.534990, 0, -0.586184, 0 for l = 0..4, m = 0).
 * At run time the SH of the incident distant radiance seen at p is the SH PRODUCT of T and the
 * lighting l (the radiance L(s) V(p, s)); its projection onto the clamped cosine
 * (opal_sh_convolve_clamped_cosine) gives shadowed irradiance. This is the visibility alone: no
 * interreflection and no local light.
 *
 * GRID
 *   Node (x, y, z), 0 <= x < count[0] etc., sits at origin + (x cell_size[0], y cell_size[1],
 *   z cell_size[2]) and its vector is out[node * order^2 + i] with
 *   node = x + count[0] (y + count[1] z) (x fastest). One channel (visibility is monochrome).
 *   An axis with count 1 is constant along that axis (no interpolation along it); use at least
 *   2 nodes per axis to interpolate along every axis.
 *
 * ESTIMATOR
 *   N = rays_per_probe directions uniform over the sphere (pdf 1/(4 pi)), jittered-stratified
 *   like opal_prt_bake_diffuse: with k = floor(sqrt(N)), the first k*k fill a k x k grid in
 *   (z = cos theta in [-1, 1], phi), the rest are plain uniform;
 *   T_i = (4 pi / N) sum_j V(p, s_j) y_i(s_j). Rays start exactly at the node (no offset), so a
 *   node lying on a triangle has an undefined visibility there. Each node has its own random
 *   stream seeded from (seed, node index): the output does not depend on thread_count.
 */

/** The shape of a probe grid (no header: it is embedded in opal_prt_probe_bake_desc and passed
 *  as is to opal_prt_sample_probes). */
typedef struct opal_prt_probe_grid_info {
    float origin[3];    /**< position of node (0, 0, 0), finite */
    float cell_size[3]; /**< spacing of the nodes along x, y and z, finite and > 0 */
    uint32_t count[3];  /**< nodes along x, y and z, each >= 1 (>= 2 to interpolate) */
    uint32_t order;     /**< SH order of every node vector, 2..6 */
} opal_prt_probe_grid_info;

/** A probe-grid visibility bake. Zero-initialise, then set the fields. */
typedef struct opal_prt_probe_bake_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_PROBE_BAKE_DESC; next must be NULL */
    /** float[3] per vertex, finite. Required when triangle_count > 0, else ignored. */
    const float* positions;
    /** uint32_t[3] per triangle, each < vertex_count. Required when triangle_count > 0. */
    const uint32_t* indices;
    uint32_t vertex_count;   /**< > 0 when triangle_count > 0 */
    uint32_t triangle_count; /**< 0 = an empty scene (every node unoccluded) */
    opal_prt_probe_grid_info grid; /**< the nodes to bake */
    uint32_t rays_per_probe; /**< N above, > 0 */
    uint32_t thread_count;   /**< threads including the caller (at most 256 used); 0 = hardware */
    uint32_t reserved;       /**< must be 0 (no implicit padding) */
    uint64_t seed;           /**< any value; the same seed gives bit-identical output */
    /** Optional; the semantics of opal_prt_bake_diffuse's callback (0 first, 1 last, non-zero
     *  cancels with OPAL_ERROR_CANCELLED and out untouched). Must not call opal_prt_bake_probes. */
    opal_prt_bake_progress_callback progress;
    void* progress_user_data; /**< passed to progress; never dereferenced */
} opal_prt_probe_bake_desc;

/** Largest count[0] * count[1] * count[2] a probe grid may have. */
#define OPAL_PRT_PROBE_MAX_NODES 16777216

/** Bakes the visibility SH of every grid node (see the section comment above).
 *  desc: required. out: receives count[0] count[1] count[2] order^2 floats; out_count: its
 *  capacity in floats.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL pointers, header type/size, a chained
 *  struct, vertex_count 0 with triangles, an index out of range (naming the triangle;
 *  PRT_TRIANGLE_INDEX), NaN/inf positions, origin or cell_size, cell_size <= 0
 *  (PRT_PROBE_CELL_SIZE), a zero count, more than OPAL_PRT_PROBE_MAX_NODES nodes
 *  (PRT_PROBE_GRID_TOO_LARGE), order outside 2..6 (PRT_SH_ORDER), rays_per_probe 0,
 *  reserved != 0, out_count too small (PRT_ARRAY_TOO_SMALL)); CANCELLED; BACKEND_ERROR
 *  (Embree failed); OUT_OF_MEMORY. On any
 *  failure out is left untouched. Thread-safe (no shared state), no context needed. Blocks. */
OPAL_API opal_result opal_prt_bake_probes(const opal_prt_probe_bake_desc* desc, float* out, uint64_t out_count);

/** Trilinear interpolation of a probe grid's node vectors at `position`:
 *  out[i] = sum over the 8 surrounding nodes of w_node grid[node * order^2 + i], with the
 *  weights the products of (1 - f, f) per axis, f the fractional cell coordinate. The position
 *  is first CLAMPED per axis to the grid's bounds [origin, origin + (count - 1) cell_size], so
 *  outside the grid the nearest boundary value is returned; an axis with count 1 contributes
 *  its single node. At a node the node's vector is reproduced exactly when the position's cell
 *  coordinate (position - origin) / cell_size is an exact integer in double, and a field
 *  linear in position is reproduced exactly up to rounding. Computed in double.
 *  grid: count[0] count[1] count[2] order^2 floats laid out as opal_prt_bake_probes writes them
 *  (any such vectors, e.g. visibility or lighting), finite. info: see opal_prt_probe_grid_info.
 *  position: float[3], finite. out / out_count: >= order^2 floats.
 *  Errors: INVALID_ARGUMENT (NULL, order (PRT_SH_ORDER), a zero count, too many nodes
 *  (PRT_PROBE_GRID_TOO_LARGE), NaN/inf or non-positive (PRT_PROBE_CELL_SIZE) cell_size,
 *  NaN/inf origin or position, out_count too small (PRT_ARRAY_TOO_SMALL)). Only the 8
 *  surrounding nodes are read. Thread-safe, no context needed. */
OPAL_API opal_result opal_prt_sample_probes(const float* grid, const opal_prt_probe_grid_info* info,
                                            const float* position, float* out, uint32_t out_count);


/* ---- .opalprt assets ------------------------------------------------------------------------
 *
 * An opal_prt_asset holds everything a host ships for one PRT object: its mesh (positions,
 * normals, triangle indices, optional per-vertex albedo), its per-vertex diffuse transfer,
 * optionally a glossy transfer compressed by CPCA, and optionally irradiance-volume probe grids.
 * It is created from views of host arrays (copied), saved to and loaded from the `.opalprt`
 * file format (a file or a memory buffer), and read back through the same views.
 *
 * LIFETIME AND THREADING
 *   An asset belongs to the context it was created in: its arrays are allocated through the
 *   context's allocation callbacks, and opal_context_destroy returns INVALID_STATE
 *   (OPAL_MESSAGE_OBJECTS_STILL_ALIVE) while the context has live assets. A destroyed asset's
 *   handle is stale: every function given it returns INVALID_ARGUMENT with
 *   OPAL_MESSAGE_INVALID_HANDLE. An asset never changes after creation; the functions reading it
 *   (opal_prt_asset_get_desc, opal_prt_asset_save_*) may be called from several threads at
 *   once, but like every object of a context it must not be destroyed while another thread
 *   uses it. Creation, loading and destruction follow the context's threading rule (externally
 *   synchronised). Not covered by the allocation callbacks: the Draco library's temporary
 *   buffers while saving or loading, and the file bytes read by opal_prt_asset_load_file.
 *
 * THE FILE FORMAT (.opalprt, version 1, little-endian, no alignment padding)
 *   File header, 64 bytes:
 *     bytes  0..7   magic "OPALPRT\0"
 *     u32    8      format version (OPAL_PRT_ASSET_FORMAT_VERSION); any other is rejected
 *     u32   12      header size in bytes (64)
 *     u32   16      SH order of the diffuse transfer (2..6)
 *     u8    20..23  SH convention: normalisation (1 = orthonormal), Condon-Shortley phase
 *                   (0 = none), index order (0 = l*l + l + m), channel layout (0 = channel-major);
 *                   version 1 files hold exactly 1, 0, 0, 0 (the convention of this file)
 *     u32   24      channels (1 or 3)      u32 28  bake mode (opal_prt_bake_mode)
 *     u32   32      bounces                u32 36  transfer flags (OPAL_PRT_TRANSFER_*)
 *     u32   40      sample layout (opal_prt_sample_layout)
 *     u32   44      vertex count           u32 48  triangle count
 *     u32   52      block count            u32 56  reserved, 0
 *     u32   60      CRC-32 (IEEE 802.3, as zlib's crc32) of bytes 0..59
 *   Then `block count` blocks, back to back, each a 24-byte block header
 *     u32 type (fourcc: "MESH", "XFER", "CPCA", "PROB"), u32 reserved 0, u64 payload size,
 *     u32 CRC-32 of the payload, u32 reserved 0
 *   followed by the payload. The file ends exactly after the last block. MESH and XFER appear
 *   exactly once, CPCA at most once, PROB once per probe grid, in that order.
 *     MESH: u32 position bits, u32 normal bits, u32 albedo bits, u32 has albedo (0/1), then a
 *           Draco mesh (sequential connectivity, so the vertex order is the host's) with
 *           attribute 0 = positions, 1 = normals, 2 = albedos when present.
 *     XFER: u32 transfer bits, u32 reserved 0, then a Draco point cloud (sequential encoding)
 *           with one attribute per (channel c, SH band l), c major, holding the 2l+1
 *           coefficients l*l .. l*l + 2l of that channel for every vertex.
 *     CPCA: u32 light order, u32 transferred order, u32 channels, f32 lobe parameter, u32
 *           glossy flags, u32 dimension, u32 cluster count, u32 PCA count, u32 sample count,
 *           then the raw f32
 *           means, f32 bases, u32 cluster ids and f32 weights of opal_prt_cpca_view.
 *     PROB: opal_prt_probe_grid_info as 6 f32 + 4 u32, then the raw f32 node vectors.
 *   Draco bitstream 2.2 (mesh) / 2.3 (point cloud), as Debian 12's libdraco 1.5.5 writes it.
 *   A "bits" value 0 marks a lossless kind: each float's bits, mapped to an order-preserving
 *   integer, are split into their high and low 16 bits, stored as two Draco int32 attributes
 *   (the high halves, sign, exponent and leading mantissa bits, predict well from vertex to
 *   vertex), and decode bit-exactly; so a lossless kind takes two consecutive attribute ids.
 *   4..30 is Draco's quantisation (next paragraph). CPCA and probe data are stored raw (lossless).
 *
 * QUANTISATION (opal_prt_asset_save_desc bits 4..30)
 *   Draco quantises each attribute over its own bounding range: with m_k the minimum of
 *   component k over all vertices and r the largest (max_k - m_k) over the attribute's
 *   components, a value x is stored as round((x - m_k) (2^bits - 1) / r). The attributes are:
 *   positions (3 components), normals (3), albedos (3), and for the transfer one attribute per
 *   channel and SH band (2l+1 components). Every decoded component y of such an attribute obeys
 *       |y - x| <= r / 2^bits + 2^-21 * a,
 *   with a the largest |component| of the attribute (the second term covers float rounding);
 *   e.g. 12 bits on a band whose coefficients span r = 2 keeps every coefficient within
 *   4.9e-4. Albedos are clamped to [0, 1] after decoding. Normals are stored normalised (see
 *   opal_prt_mesh_view); a quantised normal is not renormalised.
 *
 * HOSTILE INPUT
 *   The loaders treat every byte as hostile: a short or over-long file, a wrong magic, version,
 *   header size or convention, a CRC mismatch, a block of unknown type, out of order, missing or
 *   repeated, a payload whose size disagrees with its counts, a Draco stream that does not
 *   decode or whose point, face or attribute counts disagree with the header, an index out of
 *   range, a NaN, infinite or zero normal, a cluster id out of range: each is refused with
 *   OPAL_ERROR_CORRUPT_DATA and a message naming the block and the problem, with the message
 *   id OPAL_MESSAGE_PRT_ASSET_NOT_AN_ASSET (too short for the header, or a wrong magic),
 *   OPAL_MESSAGE_PRT_ASSET_FORMAT_VERSION (a version or header size this loader does not
 *   read) or OPAL_MESSAGE_PRT_ASSET_CORRUPT (everything else, values included). Counts are
 *   checked against the bytes present before anything is allocated: the decoded arrays of a
 *   block are never more than OPAL_PRT_ASSET_MAX_EXPANSION times larger than the block, and
 *   no count may exceed the limits below. The loaders never crash and
 *   leave nothing allocated on failure.
 */

/** The .opalprt format version this library writes and reads. */
#define OPAL_PRT_ASSET_FORMAT_VERSION 1
/** Largest vertex count, triangle count, CPCA sample count of an asset (2^26). */
#define OPAL_PRT_ASSET_MAX_ELEMENTS 67108864
/** Largest ratio of a block's decoded arrays (in bytes) to its payload size that a loader
 *  accepts (see HOSTILE INPUT). Saving pads a Draco block that compresses better than this
 *  (nearly constant data over tens of thousands of vertices) with zero bytes after its stream,
 *  to exactly the limit: at most 1/4096 of the decoded size, so every asset saves. */
#define OPAL_PRT_ASSET_MAX_EXPANSION 4096

/** A PRT asset (opal_prt_asset_create, opal_prt_asset_load_*). */
typedef struct opal_prt_asset_t* opal_prt_asset;

/** How the transfer samples are laid out (version 1 has one layout). */
typedef enum opal_prt_sample_layout {
    /** One transfer vector per mesh vertex, in the mesh's vertex order. */
    OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX = 0,
    OPAL_PRT_SAMPLE_LAYOUT_MAX_ENUM = 0x7FFFFFFF
} opal_prt_sample_layout;

/** opal_prt_transfer_view.flags bits. */
typedef enum opal_prt_transfer_flag_bits {
    /** The transfer has each vertex's own albedo factored out (opal_prt_bake_diffuse's default,
     *  i.e. baked without OPAL_PRT_BAKE_INCLUDE_ALBEDO): multiply by an albedo at run time. */
    OPAL_PRT_TRANSFER_ALBEDO_FACTORED = 0x1,
    OPAL_PRT_TRANSFER_FLAG_BITS_MAX_ENUM = 0x7FFFFFFF
} opal_prt_transfer_flag_bits;

/** A triangle mesh (no header: embedded in opal_prt_asset_desc). */
typedef struct opal_prt_mesh_view {
    /** float[3] per vertex, finite. Required. */
    const float* positions;
    /** float[3] per vertex, finite, non-zero. Required. opal_prt_asset_create stores them
     *  normalised (divided by their length in double, rounded to float). */
    const float* normals;
    /** float[3] linear RGB per vertex in [0, 1], or NULL (none stored). */
    const float* albedos;
    /** uint32_t[3] per triangle, each < vertex_count. Required. */
    const uint32_t* indices;
    uint32_t vertex_count;   /**< 1..OPAL_PRT_ASSET_MAX_ELEMENTS */
    uint32_t triangle_count; /**< 1..OPAL_PRT_ASSET_MAX_ELEMENTS */
} opal_prt_mesh_view;

/** Per-vertex diffuse transfer, as opal_prt_bake_diffuse writes it (no header: embedded in
 *  opal_prt_asset_desc). */
typedef struct opal_prt_transfer_view {
    /** vertex_count * channels * order^2 floats, finite,
     *  coefficients[(v * channels + c) * order^2 + i] (the bake's OUTPUT LAYOUT). Required. */
    const float* coefficients;
    uint32_t order;         /**< SH order, 2..6 */
    uint32_t channels;      /**< 1 (monochrome) or 3 (RGB) */
    uint32_t mode;          /**< the opal_prt_bake_mode it was baked with (metadata) */
    uint32_t bounces;       /**< 0..OPAL_PRT_BAKE_MAX_BOUNCES; 0 unless mode is INTERREFLECTED */
    uint32_t flags;         /**< opal_prt_transfer_flag_bits */
    uint32_t sample_layout; /**< an opal_prt_sample_layout (OPAL_PRT_SAMPLE_LAYOUT_PER_VERTEX) */
} opal_prt_transfer_view;

/** A glossy transfer compressed by CPCA, per vertex (no header: pointed to by
 *  opal_prt_asset_desc). Each vertex's vector x_s (cpca.dimension floats) is its transfer
 *  matrix from order `light_order` lighting to order `transferred_order` incident radiance,
 *  one matrix per channel: dimension = channels * transferred_order^2 * light_order^2 exactly;
 *  the order of the elements within x_s is the producer's (the glossy bake documents it). */
typedef struct opal_prt_glossy_view {
    /** The compressed vectors; sample_count must equal the mesh's vertex_count. Every float
     *  finite, every cluster id < cluster_count, pca_count <= dimension. */
    opal_prt_cpca_view cpca;
    uint32_t light_order;       /**< 2..6 */
    uint32_t transferred_order; /**< 2..6 */
    uint32_t channels;          /**< 1 or 3 */
    /** The BRDF lobe parameter it was baked with (e.g. the Phong-like exponent of
     *  opal_prt_glossy_bake_desc), finite, >= 0. */
    float lobe_parameter;
    /** opal_prt_glossy_flag_bits it was baked with (OPAL_PRT_GLOSSY_APPLY_LOBE: the lobe's
     *  factors are already in the matrices). */
    uint32_t flags;
    uint32_t reserved; /**< must be 0 */
} opal_prt_glossy_view;

/** A probe grid (no header: pointed to by opal_prt_asset_desc). */
typedef struct opal_prt_probe_grid_view {
    /** The grid (opal_prt_bake_probes' GRID): finite origin, finite cell_size > 0, counts >= 1
     *  with at most OPAL_PRT_PROBE_MAX_NODES nodes, order 2..6. */
    opal_prt_probe_grid_info info;
    /** count[0] count[1] count[2] order^2 floats, finite, laid out as opal_prt_bake_probes
     *  writes them (ready for opal_prt_sample_probes). Required. */
    const float* vectors;
} opal_prt_probe_grid_view;

/** Largest opal_prt_asset_desc.probe_grid_count. */
#define OPAL_PRT_ASSET_MAX_PROBE_GRIDS 64

/** The contents of an asset: the input of opal_prt_asset_create and the output of
 *  opal_prt_asset_get_desc. Zero-initialise, then set the fields. */
typedef struct opal_prt_asset_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC; next must be NULL */
    opal_prt_mesh_view mesh;
    opal_prt_transfer_view transfer;
    /** NULL = no glossy transfer. */
    const opal_prt_glossy_view* glossy;
    /** probe_grid_count grids; may be NULL when probe_grid_count is 0. */
    const opal_prt_probe_grid_view* probe_grids;
    uint32_t probe_grid_count; /**< 0..OPAL_PRT_ASSET_MAX_PROBE_GRIDS */
    uint32_t reserved;         /**< must be 0 (no implicit tail padding) */
} opal_prt_asset_desc;

/** How opal_prt_asset_save_* compresses the Draco attributes: per attribute kind, 0 = lossless
 *  (bit-exact) or 4..30 quantisation bits (see QUANTISATION). A NULL desc, or a desc zero apart
 *  from its header, saves everything losslessly. */
typedef struct opal_prt_asset_save_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_ASSET_SAVE_DESC; next must be NULL */
    uint32_t position_bits; /**< 0 or 4..30 */
    uint32_t normal_bits;   /**< 0 or 4..30 */
    uint32_t albedo_bits;   /**< 0 or 4..30 (ignored without albedos) */
    uint32_t transfer_bits; /**< 0 or 4..30 */
} opal_prt_asset_save_desc;

/** Creates an asset holding a copy of desc's arrays (normals normalised).
 *  context: a live context. desc: required, see opal_prt_asset_desc and the views.
 *  out: required; receives the handle, NULL on failure.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL or stale context, NULL pointers, header
 *  type/size, a chained struct, reserved != 0, zero or too large vertex or triangle counts
 *  (PRT_ASSET_ELEMENT_COUNT), an index out of range (naming the triangle; PRT_TRIANGLE_INDEX),
 *  NaN/inf values (naming the element), a zero normal, an albedo outside [0, 1] (PRT_ALBEDO),
 *  order (PRT_SH_ORDER), channels (PRT_CHANNELS), mode or sample_layout (ENUM_OUT_OF_RANGE),
 *  bounces (PRT_BAKE_TOO_MANY_BOUNCES, PRT_BAKE_BOUNCES_NOT_INTERREFLECTED) or flags
 *  (PRT_UNKNOWN_FLAGS) out of range, a glossy view whose dimension (PRT_CPCA_DIMENSION),
 *  sample_count (PRT_GLOSSY_SAMPLE_COUNT), cluster_count (PRT_CPCA_CLUSTERS_ABOVE_SAMPLES),
 *  pca_count (PRT_CPCA_PCA_COUNT), orders, channels, lobe_parameter (PRT_GLOSSY_EXPONENT),
 *  flags, reserved or cluster ids (PRT_CPCA_CLUSTER_ID) are wrong, more than
 *  OPAL_PRT_ASSET_MAX_PROBE_GRIDS grids (PRT_ASSET_TOO_MANY_PROBE_GRIDS), a probe grid with a
 *  bad info (as opal_prt_bake_probes: PRT_PROBE_CELL_SIZE, PRT_PROBE_GRID_TOO_LARGE, ...));
 *  OUT_OF_MEMORY. Threading: the context's. Lifetime: until
 *  opal_prt_asset_destroy, before the context's destruction. */
OPAL_API opal_result opal_prt_asset_create(opal_context context, const opal_prt_asset_desc* desc,
                                           opal_prt_asset* out);

/** Destroys an asset; the pointers opal_prt_asset_get_desc gave become invalid.
 *  Errors: INVALID_ARGUMENT for NULL or a stale handle. */
OPAL_API opal_result opal_prt_asset_destroy(opal_prt_asset asset);

/** Describes an asset: fills *out (whose header the caller sets to
 *  OPAL_STRUCTURE_TYPE_PRT_ASSET_DESC and sizeof) with views whose pointers (arrays, glossy,
 *  probe_grids) point into the asset and stay valid, unchanged, until it is destroyed.
 *  albedos is NULL when the asset has none. Passing *out to opal_prt_asset_create makes an
 *  identical asset. out->header.next is set to NULL.
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, out's header type or size). Thread-safe for
 *  one asset (see LIFETIME AND THREADING). */
OPAL_API opal_result opal_prt_asset_get_desc(opal_prt_asset asset, opal_prt_asset_desc* out);

/** Encodes the asset as a .opalprt file into memory. The encoding is deterministic: the same
 *  asset and desc give the same bytes, and a lossless file loaded and saved again losslessly
 *  gives the identical bytes.
 *  desc: NULL or see opal_prt_asset_save_desc. size: required; always receives the file's size
 *  in bytes when the encoding succeeds. buffer: NULL to query the size only, or `capacity`
 *  bytes, which receive the file when capacity >= *size (else INVALID_ARGUMENT and buffer is
 *  untouched). The last encoding is cached in the asset, so a size query followed by the write
 *  with the same desc encodes once.
 *  Errors: INVALID_ARGUMENT (NULL asset or size, stale handle, desc header type/size, a chained
 *  struct, bits outside 0 and 4..30 (PRT_ASSET_QUANTISATION_BITS), capacity too small
 *  (PRT_ARRAY_TOO_SMALL)); BACKEND_ERROR (Draco failed to
 *  encode); OUT_OF_MEMORY.
 *  Thread-safe for one asset. */
OPAL_API opal_result opal_prt_asset_save_memory(opal_prt_asset asset, const opal_prt_asset_save_desc* desc,
                                                void* buffer, uint64_t capacity, uint64_t* size);

/** Encodes the asset (as opal_prt_asset_save_memory) into the file `path` (UTF-8, created or
 *  replaced). The bytes are first written to `path` + ".tmp" in the same directory, which is
 *  then renamed over `path`, so a failed save leaves any previous file intact.
 *  Errors: those of opal_prt_asset_save_memory for asset and desc; INVALID_ARGUMENT (NULL
 *  path); IO (the file cannot be created, written or renamed: the message names the path and
 *  the system's reason). Thread-safe for one asset (two threads must not save to one path). */
OPAL_API opal_result opal_prt_asset_save_file(opal_prt_asset asset, const opal_prt_asset_save_desc* desc,
                                              const char* path);

/** Decodes a .opalprt file held in memory into a new asset (see HOSTILE INPUT).
 *  context: a live context. data: `size` bytes, required (the bytes are not kept).
 *  out: required; receives the handle, NULL on failure.
 *  Errors: INVALID_ARGUMENT (NULL or stale context, NULL data or out); CORRUPT_DATA (anything
 *  wrong with the bytes, named in the message: PRT_ASSET_NOT_AN_ASSET, PRT_ASSET_FORMAT_VERSION
 *  or PRT_ASSET_CORRUPT, see HOSTILE INPUT; more bytes than the process can address:
 *  PRT_ASSET_TOO_LARGE); OUT_OF_MEMORY. Threading: the context's. */
OPAL_API opal_result opal_prt_asset_load_memory(opal_context context, const void* data, uint64_t size,
                                                opal_prt_asset* out);

/** Reads the file `path` (UTF-8) and decodes it as opal_prt_asset_load_memory.
 *  Errors: those of opal_prt_asset_load_memory; INVALID_ARGUMENT (NULL path); IO (the file
 *  cannot be opened or read: the message names the path and the system's reason).
 *  Threading: the context's. */
OPAL_API opal_result opal_prt_asset_load_file(opal_context context, const char* path, opal_prt_asset* out);



/* ---- runtime: PRT lighting on a backend -----------------------------------------------------
 */

/* A PRT lighting object draws one mesh with precomputed diffuse transfer (as written by
 * opal_prt_bake_diffuse) and/or CPCA-compressed glossy transfer matrices on a backend, lit by
 * distant lighting the host sets per frame.
 *
 * WHAT IT DRAWS
 *   The transfer vectors, optional albedos and glossy data are uploaded ONCE, at creation,
 *   into GPU buffers Opal owns. The positions and triangles come either from the desc, uploaded
 *   the same way, or from the HOST'S OWN vertex and index buffers (opal_prt_host_geometry,
 *   below), which Opal then draws from in place. Each opal_prt_lighting_render draws the triangle list into the frame's host
 *   colour target, depth-tested against and writing the host's depth target, with
 *   clip = projection * view * model * position. Per vertex v the VERTEX stage evaluates the
 *   exit radiance
 *       L_c(v) = exposure * albedo_c(v) * sum_{i < n*n} T_{c'}(v)_i l'_{c,i}
 *   for c = red, green, blue, with T the transfer (c' = c for an RGB transfer, c' = 0 for a
 *   monochrome one: one transfer vector dotted with each colour of the light), albedo = 1 when
 *   the lighting has no albedos, and l' the lighting's SH coefficients rotated into the
 *   object's frame (below). The colour is interpolated across each triangle
 *   (perspective-correct) and written as linear RGB with alpha 1: no tone mapping, no sRGB
 *   encoding (an sRGB target encodes it), and an UNORM target clamps it to [0, 1]. No blending,
 *   no face culling (both faces are drawn; the depth test resolves them).
 *
 * GLOSSY (CPCA)
 *   A lighting may also carry glossy transfer (Sloan et al. 2003): per vertex v a stack of
 *   glossy_channels row-major matrices M_v[ch][j][i] (rows j < glossy_order^2: exit-radiance
 *   SH coefficients; columns i < order^2: the lighting's coefficients), compressed by CPCA
 *   (opal_prt_cpca_compress; one CPCA sample per vertex, dimension glossy_channels *
 *   glossy_order^2 * order^2, element (ch * rows + j) * cols + i). Each render multiplies every
 *   cluster's mean and basis matrices by the object-space light on the CPU
 *   (opal_prt_cpca_cluster_products: K (N + 1) products of 3 x rows floats, uploaded in command
 *   order), and the VERTEX stage forms e = (M_C^0 l') + sum_k w_v^k (M_C^k l') and evaluates it
 *   in the reflected view direction r = reflect(-view, n) (view: the unit vector from the
 *   vertex to the camera, n: the vertex normal, both in world space), taken into the object's
 *   frame with R^T:
 *       L_c(v) += exposure * k_s[c] * sum_{j < glossy_order^2} g_{l(j)} y_j(R^T r) e_{c,j}
 *   with k_s = specular_color and g = glossy_band_factors (a monochrome glossy transfer applies
 *   one matrix to each colour of the light). The glossy term is not multiplied by the albedos.
 *   k_s and g scale the cluster products on the CPU. This is the Phong-like glossy PRT of
 *   Sloan et al. 2002 (the lobe is circularly symmetric about the reflected direction, so it is
 *   diagonal in SH) and the RUNTIME FORMULA of opal_prt_bake_glossy's matrices as their
 *   documentation states it (rows: transferred radiance, evaluated at the reflected
 *   direction after the lobe's factors G_l). The normal is transformed with the inverse
 *   transpose of the model matrix and normalised.
 *
 * LIGHTING AND ROTATION
 *   The host's lighting is a world-space RGB SH vector (this file's convention, channel-major,
 *   radiance). It is kept at the transfer's order n: coefficients of bands >= n are dropped
 *   (exactly what an order-n projection gives) and missing bands of a lower-order lighting are
 *   0. The transfer lives in the mesh's object frame, so each render rotates the lighting
 *   into it (the light must be in the rigid object's frame: Sloan, Kautz & Snyder 2002, section 6): with R the
 *   rotation of the model matrix, l' = R_SH(R^T) l, the opal_sh_rotate of l by R^T (the
 *   Ivanic-Ruedenberg recurrence, in double). R is the upper 3x3 of the model matrix with each
 *   column normalised, so a model matrix rotation * (positive per-axis scale) * translation
 *   form is accepted; the transfer is NOT re-baked for the scale. Rotating the object by R and
 *   the lighting by R (and the camera with them) gives the same picture as neither.
 *
 * LIFETIME AND THREADING
 *   A lighting belongs to the backend it was created on and must be destroyed before it
 *   (opal_backend_destroy returns INVALID_STATE while lightings are alive). It is externally
 *   synchronised with its backend's context. Vulkan: creation is BLOCKING (uploads through
 *   the backend's queue and waits); render only records into the frame's command buffer
 *   (vkCmdUpdateBuffer of the per-draw uniforms, and with glossy of the cluster products in
 *   64 KiB pieces, in command order, then one render pass),
 *   so the same lighting may be drawn several times in one frame with different model
 *   matrices. opal_prt_lighting_destroy requires the GPU to have finished every command
 *   buffer that drew it. GL: every call runs on the host's current context and restores the
 *   GL state it touched (opal_gl.h). Null backend: calls validate and return OPAL_OK.
 */

/** A PRT lighting object (opal_prt_lighting_create). */
typedef struct opal_prt_lighting_t* opal_prt_lighting;

/** Index types of a host index buffer (opal_prt_host_geometry). */
typedef enum opal_prt_index_type {
    OPAL_PRT_INDEX_TYPE_UINT32 = 0,
    OPAL_PRT_INDEX_TYPE_UINT16 = 1,
    OPAL_PRT_INDEX_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_prt_index_type;

/** The host's own vertex positions and triangles, drawn in place: chain it into
 *  opal_prt_lighting_desc.header.next and the lighting reads positions from the host's vertex
 *  buffer with the host's stride and offset and triangles from the host's index buffer,
 *  instead of uploading desc->positions and desc->indices (which are then ignored and may be
 *  NULL, with triangle_count 0). Everything per vertex that is Opal's (transfer, albedos,
 *  normals, CPCA data) stays in Opal's buffers, indexed by the vertex index: vertex v of the
 *  transfer is the position at byte position_offset + v * position_stride, as a float[3]
 *  (x, y, z; object space).
 *
 *  Buffers: give each as an opal_host_buffer (opal.h, host resources) in position_resource and
 *  index_resource, with the backend's opal_gl_buffer or opal_vulkan_buffer chained (a Vulkan
 *  position buffer needs VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, an index buffer
 *  VK_BUFFER_USAGE_INDEX_BUFFER_BIT); position_buffer, index_buffer and their _size fields are
 *  then 0. Both may be the same buffer. The older form, still accepted when both resource
 *  pointers are NULL: position_buffer / index_buffer hold a GL buffer NAME or a VkBuffer cast to
 *  uint64_t (null backend: any non-zero value), with the sizes in the _size fields.
 *
 *  What Opal checks at creation: non-zero handles; stride and offsets; that vertex_count
 *  positions and index_count indices fit the buffer sizes; GL: that each name is a buffer of at
 *  least the stated size (a size of 0 takes GL's), and every index value < vertex_count (one
 *  read of the index range, glGetNamedBufferSubData). Vulkan cannot query a VkBuffer, so the
 *  sizes are required and the index VALUES are trusted: Opal's own per-vertex reads are clamped
 *  to the mesh, so a bad index only misplaces a triangle of the host's, as in its own draws.
 *  GL checks again at each render that the buffers still exist with the stated size (a host
 *  that deleted or shrank one gets INVALID_STATE, not a crash).
 *
 *  Lifetime: the buffers stay the HOST'S: Opal never writes, resizes or deletes them. They must
 *  outlive the lighting (or at least every render of it) and keep the layout described here;
 *  the host may change their CONTENTS between frames (e.g. to deform the mesh, at its own risk:
 *  the transfer was baked for the rest pose). Vulkan: the host orders its own writes to them
 *  before the command buffers Opal records into, as for its own draws. */
typedef struct opal_prt_host_geometry {
    opal_struct_header header;     /**< OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY; next must be NULL */
    uint64_t position_buffer;      /**< GL buffer name or (uint64_t)VkBuffer, or 0 with position_resource */
    /** Bytes of position_buffer Opal may read from its start. GL: 0 = the buffer's size, else
     *  at most it. Vulkan: required (> 0). */
    uint64_t position_buffer_size;
    uint64_t position_offset;      /**< bytes from the buffer's start to vertex 0's position; multiple of 4 */
    uint32_t position_stride;      /**< bytes between vertices: 12..2048, multiple of 4 */
    uint32_t index_type;           /**< an opal_prt_index_type */
    uint64_t index_buffer;         /**< GL buffer name or (uint64_t)VkBuffer, or 0 with index_resource */
    uint64_t index_buffer_size;    /**< as position_buffer_size, for index_buffer */
    uint64_t index_offset;         /**< bytes to the first index; a multiple of the index size */
    /** Indices to draw as a triangle list (counter-clockwise triangles, as desc->indices):
     *  > 0 and a multiple of 3. */
    uint32_t index_count;
    uint32_t reserved;             /**< must be 0 */
    /** The position buffer as a host resource (then position_buffer and position_buffer_size
     *  are 0), or NULL for the older handle fields. Added in 0.2. */
    const opal_host_buffer* position_resource;
    /** The index buffer likewise; set both resources or neither. Added in 0.2. */
    const opal_host_buffer* index_resource;
} opal_prt_host_geometry;

/** An in-memory mesh with diffuse transfer. Zero-initialise, then set the fields. */
typedef struct opal_prt_lighting_desc {
    /** OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC; next: NULL or an opal_prt_host_geometry */
    opal_struct_header header;
    /** float[3] per vertex, object space, finite. Required, unless an opal_prt_host_geometry
     *  is chained (then ignored). */
    const float* positions;
    /** uint32_t[3] per counter-clockwise triangle, each < vertex_count. Required, unless an
     *  opal_prt_host_geometry is chained (then ignored). */
    const uint32_t* indices;
    /** vertex_count * channels * order^2 floats, finite, laid out as opal_prt_bake_diffuse
     *  writes them: transfer[(v * channels + c) * order^2 + i]. Required unless `glossy` is
     *  given (then NULL, with transfer_count and channels 0, means no diffuse term). */
    const float* transfer;
    /** float[3] linear RGB per vertex, finite and >= 0, multiplied into the radiance at run
     *  time: pass the bake's albedos when the transfer has them factored out (the bake's
     *  default). NULL = 1 (a transfer baked with OPAL_PRT_BAKE_INCLUDE_ALBEDO). */
    const float* albedos;
    /** Floats in `transfer`; must equal vertex_count * channels * order^2 exactly (a mismatch,
     *  e.g. the wrong order, is rejected). */
    uint64_t transfer_count;
    uint32_t vertex_count;   /**< > 0 */
    uint32_t triangle_count; /**< > 0; ignored with an opal_prt_host_geometry (its index_count counts) */
    uint32_t order;          /**< SH order of the transfer (and of the glossy matrices' columns), 2..6 */
    uint32_t channels;       /**< 1 (monochrome transfer) or 3 (RGB transfer); 0 without transfer */
    /** float[3] per vertex, object space, finite and non-zero (normalised here). Required with
     *  `glossy`; ignored (may be NULL) without. */
    const float* normals;
    /** Optional CPCA-compressed glossy transfer (see GLOSSY above); NULL = diffuse only. The
     *  view must have sample_count = vertex_count and dimension = glossy_channels *
     *  glossy_order^2 * order^2, and be valid as for opal_prt_cpca_reconstruct. Copied. */
    const opal_prt_cpca_view* glossy;
    uint32_t glossy_order;    /**< with glossy: SH order of the exit radiance, 2..6; else 0 */
    uint32_t glossy_channels; /**< with glossy: 1 or 3 matrices per vertex; else 0 */
    /** With glossy: the specular colour k_s (linear RGB, finite, >= 0) multiplying the glossy
     *  term; all zero = (1, 1, 1). Without glossy: must be zero. */
    float specular_color[3];
    /** With glossy: per-band factors g_l (l < glossy_order, finite) multiplying exit
     *  coefficient j of band l = floor(sqrt(j)): the Phong-like lobe's convolution factors G_l
     *  of the exponent of the renderer's choice (opal_prt_glossy_lobe), for matrices baked
     *  without the lobe applied. All zero = 1 (matrices that already include the lobe).
     *  Entries from glossy_order on must be 0. Without glossy: must be zero. */
    float glossy_band_factors[OPAL_SH_MAX_ORDER];
    uint32_t reserved;        /**< must be 0 (no implicit tail padding) */
} opal_prt_lighting_desc;

/** Creates a lighting object on `backend`: validates the mesh and uploads it (see the section
 *  comment; BLOCKING on Vulkan). The lighting starts with NO lighting set: rendering before
 *  one of the opal_prt_lighting_set_* calls is INVALID_STATE.
 *  backend: a live backend. desc: required. out: required; receives the handle, NULL on failure.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL, a stale handle, header type/size, a
 *  chained struct other than one opal_prt_host_geometry, zero counts, more triangles than one
 *  draw holds (PRT_TOO_MANY_TRIANGLES), an index out of range (naming the triangle; with host
 *  geometry on GL, in the host's index buffer; PRT_TRIANGLE_INDEX), a host geometry that
 *  mixes host resources and raw buffers (PRT_HOST_GEOMETRY_MIXED), has a bad stride
 *  (PRT_HOST_GEOMETRY_STRIDE), a misaligned offset (PRT_HOST_GEOMETRY_ALIGNMENT), a bad index
 *  count (PRT_HOST_GEOMETRY_INDEX_COUNT), 16-bit indices for more than 65536 vertices
 *  (PRT_HOST_GEOMETRY_INDEX_TYPE) or does not fit its buffers (PRT_HOST_GEOMETRY_OUT_OF_BOUNDS),
 *  a GL name that is no buffer, NaN/inf positions or transfer values (naming the element), a
 *  negative (PRT_ALBEDO) or non-finite albedo, order outside 2..6 (PRT_SH_ORDER), channels
 *  other than 1 or 3 (PRT_CHANNELS), transfer_count different from
 *  vertex_count * channels * order^2 (PRT_TRANSFER_COUNT); with glossy: NULL or zero normals,
 *  glossy_order outside 2..6 (PRT_SH_ORDER), glossy_channels other than 1 or 3 (PRT_CHANNELS),
 *  a view whose sample_count (PRT_GLOSSY_SAMPLE_COUNT) or dimension (PRT_CPCA_DIMENSION) does
 *  not match, or that opal_prt_cpca_reconstruct would reject (NULL arrays, ids out of range,
 *  NaN/inf), a negative (PRT_SPECULAR_COLOR) or non-finite specular_color, a non-finite band
 *  factor or one at or beyond glossy_order (PRT_BAND_FACTORS); without glossy: non-zero
 *  glossy_order, glossy_channels, specular_color or band factors, and with glossy only a
 *  non-zero transfer_count or channels (PRT_UNUSED_FIELDS); reserved != 0); OUT_OF_MEMORY;
 *  BACKEND_ERROR (buffer or pipeline
 *  creation failed, e.g. a transfer larger than the device's storage-buffer range).
 *  Threading: as the backend's context. Lifetime: until opal_prt_lighting_destroy, which must
 *  come before the backend's destruction. Opal copies everything it needs from desc. */
OPAL_API opal_result opal_prt_lighting_create(opal_backend backend, const opal_prt_lighting_desc* desc,
                                              opal_prt_lighting* out);

/** Fills a lighting desc from a PRT asset, exactly as opal_prt_lighting_create_from_asset
 *  uses it (below): a host that draws from its own buffers takes this desc, chains an
 *  opal_prt_host_geometry into out->header.next and calls opal_prt_lighting_create.
 *  asset: a live asset. specular_color: as for opal_prt_lighting_create_from_asset. out:
 *  required; overwritten entirely (header included, next = NULL).
 *  Lifetime: out's pointers (positions, indices, transfer, albedos, normals, glossy) point into
 *  the asset and stay valid until it is destroyed.
 *  Errors: INVALID_ARGUMENT (NULL out, stale asset, a negative specular_color:
 *  PRT_SPECULAR_COLOR); UNSUPPORTED (glossy matrices whose light order differs from the
 *  diffuse transfer's: PRT_ASSET_MIXED_ORDERS). Thread-safe for distinct
 *  assets; an asset is externally synchronised. */
OPAL_API opal_result opal_prt_asset_lighting_desc(opal_prt_asset asset, const float* specular_color,
                                                  opal_prt_lighting_desc* out);

/** Creates a lighting object from a PRT asset (opal_prt_asset_create / opal_prt_asset_load_*):
 *  opal_prt_lighting_create with the asset's mesh positions and indices, its diffuse transfer
 *  (order, channels), the asset's albedos when the transfer has the albedo factored out
 *  (OPAL_PRT_TRANSFER_ALBEDO_FACTORED; none stored = 1) and none otherwise, and, when the asset
 *  holds glossy transfer, its normals and CPCA block with glossy_order = the transferred order,
 *  glossy_channels = its channels, glossy_band_factors = 1 when it was baked with
 *  OPAL_PRT_GLOSSY_APPLY_LOBE and opal_prt_glossy_lobe(transferred order, lobe_parameter)
 *  otherwise, and specular_color as given. Everything is copied: the asset may be destroyed
 *  right after.
 *  backend: a live backend of the asset's context. asset: a live asset. specular_color:
 *  float[3] RGB k_s, finite and >= 0, or NULL = (1, 1, 1); ignored without glossy transfer.
 *  out: required; receives the handle, NULL on failure.
 *  Errors: INVALID_ARGUMENT (NULL out, stale backend or asset, an asset of another context
 *  (PRT_ASSET_OTHER_CONTEXT), a negative specular_color (PRT_SPECULAR_COLOR)); UNSUPPORTED
 *  (glossy matrices whose light order differs from the diffuse transfer's order, which one
 *  lighting object cannot draw: PRT_ASSET_MIXED_ORDERS); and every error of
 *  opal_prt_lighting_create. Threading: as the backend's context. */
OPAL_API opal_result opal_prt_lighting_create_from_asset(opal_backend backend, opal_prt_asset asset,
                                                         const float* specular_color, opal_prt_lighting* out);

/** Destroys a lighting object and its GPU buffers and pipelines. Vulkan: the GPU must have
 *  finished every command buffer that drew it. GL: the host's context must be current.
 *  Errors: INVALID_ARGUMENT for NULL or a stale handle. */
OPAL_API opal_result opal_prt_lighting_destroy(opal_prt_lighting lighting);

/** Sets the world-space lighting from RGB SH coefficients (channel-major, radiance, this
 *  file's convention) of any order 2..6: bands beyond the transfer's order are dropped,
 *  missing ones are 0 (see LIGHTING AND ROTATION). Takes effect at the next render.
 *  order: 2..6. coefficients: 3 * order^2 floats, finite. count: floats in coefficients
 *  (>= 3 * order^2).
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, order (PRT_SH_ORDER), count
 *  (PRT_ARRAY_TOO_SMALL), NaN/inf naming the element).
 *  On failure the lighting keeps its previous state. Threading: as the backend's context. */
OPAL_API opal_result opal_prt_lighting_set_sh(opal_prt_lighting lighting, uint32_t order, const float* coefficients,
                                              uint32_t count);

/** Sets the world-space lighting from an equirectangular RGB radiance map on the CPU with
 *  opal_sh_project_equirect (its texel layout and axes). desc->order = 0 projects at the
 *  transfer's order; 2..6 projects at that order, then as opal_prt_lighting_set_sh.
 *  Errors: those of opal_sh_project_equirect for desc (NULL, header, texels, ...), and NULL or
 *  stale lighting. On failure the lighting keeps its previous state. Cost: one pass over the
 *  map. Threading: as the backend's context. */
OPAL_API opal_result opal_prt_lighting_set_equirect(opal_prt_lighting lighting, const opal_sh_equirect_desc* desc);

/** Sets the world-space lighting from an RGB cube map on the CPU with opal_sh_project_cubemap
 *  (its face order and orientation). desc->order = 0 projects at the transfer's order; 2..6
 *  at that order, then as opal_prt_lighting_set_sh.
 *  Errors: those of opal_sh_project_cubemap for desc, and NULL or stale lighting. On failure
 *  the lighting keeps its previous state. Threading: as the backend's context. */
OPAL_API opal_result opal_prt_lighting_set_cubemap(opal_prt_lighting lighting, const opal_sh_cubemap_desc* desc);

/** One draw of a lighting object. */
typedef struct opal_prt_render_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PRT_RENDER_DESC; next must be NULL */
    /** Object -> world, column-major like opal_frame_desc's matrices; all zero = identity. Its
     *  upper 3x3 must be a proper rotation times a positive per-axis scale (columns non-zero
     *  and, once normalised, orthonormal within 1e-3 with determinant +1); the last row must
     *  be (0, 0, 0, 1). */
    float model[16];
    /** Linear scale of the radiance, finite and >= 0; 0 = the default 1 (a desc zero apart from
     *  its header means defaults). */
    float exposure;
    uint32_t reserved; /**< must be 0 (no implicit tail padding) */
} opal_prt_render_desc;

/** Writes the header and defaults (identity model, exposure 1). Errors: INVALID_ARGUMENT if
 *  desc is NULL. Thread-safe. */
OPAL_API opal_result opal_prt_render_desc_defaults(opal_prt_render_desc* desc);
/** What opal_prt_render_desc_defaults(desc) calls: size is sizeof(opal_prt_render_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_prt_render_desc_defaults_sized(opal_prt_render_desc* desc, uint32_t size);
#define opal_prt_render_desc_defaults(desc) opal_prt_render_desc_defaults_sized((desc), (uint32_t)sizeof(opal_prt_render_desc))

/** Draws the lighting object into the frame's host targets (see the section comment): the
 *  lighting rotated into the object's frame on the CPU, then one depth-tested, depth-writing
 *  draw. View, projection, depth conventions and viewport come from frame, as for
 *  opal_test_scene_render. The first draw into a new (colour format, depth format, depth
 *  convention) combination creates a pipeline (on Vulkan no queue work; a one-time cost).
 *  GL: draws now on the current context and restores the state it touched. Vulkan: records
 *  into opal_vulkan_frame_targets.command_buffer (recording, outside a render pass), leaves the
 *  images in layout_after, submits nothing. Null: validates and returns OPAL_OK.
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, frame or desc header, NaN/inf, a model matrix
 *  that is not rotation * scale * translation (a last row other than (0, 0, 0, 1):
 *  PRT_MODEL_NOT_AFFINE; an upper 3x3 that is not a rotation times a positive scale:
 *  PRT_MODEL_NOT_ROTATION_SCALE), negative exposure (PRT_EXPOSURE), reserved != 0, targets of
 *  the other backend (WRONG_BACKEND), mismatched or zero-sized targets); INVALID_STATE (no
 *  lighting set yet: PRT_NO_LIGHT; or the backend is inside another frame call); UNSUPPORTED
 *  (target format); BACKEND_ERROR. A failing call changes nothing the host owns. */
OPAL_API opal_result opal_prt_lighting_render(opal_prt_lighting lighting, const opal_frame_desc* frame,
                                              const opal_prt_render_desc* desc);

#ifdef __cplusplus
}
#endif

#endif /* OPAL_PRT_H */
