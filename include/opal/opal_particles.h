/* opal_particles.h — ParticleFX: explosions of fire, smoke and dust as spherical billboards
 * (Umenhoffer, Szirmay-Kalos and Szijártó, "Spherical Billboards and their Application to
 * Rendering Explosions", Graphics Interface 2006).
 *
 * The module has three parts, each a section below:
 *   OPTICS      the per-particle optical model on the CPU: opacity of a sphere along a ray
 *               (paper and perspective-exact), phase functions, the black-body colour table,
 *               and depth linearisation (the CPU reference images the renderers are tested
 *               against are opal_particles_reference.h's, in libopal_reference);
 *   SIMULATION  deterministic CPU particle systems: emitters, forces, collisions, the
 *               explosion preset, and back-to-front sorting;
 *   RENDERING   drawing particle batches into the host's targets on a backend.
 *
 * WHAT A HOST CALLS, IN ORDER
 *   At load time: opal_particle_explosion_create (the preset: dust, fire and smoke systems) or
 *   opal_particle_system_create + opal_particle_system_add_emitter for systems of its own;
 *   opal_particle_renderer_create(backend, ...) once per backend, and optionally
 *   opal_particle_renderer_set_detail_volume / _set_detail_texture for animated detail.
 *   Every frame:
 *     opal_particle_system_step(system, dt) for each system (CPU; any thread, see SIMULATION);
 *     opal_particle_system_get_view to read its particles;
 *     opal_particle_renderer_render(renderer, &frame, &draw) for each batch, after the host's
 *     opaque geometry and its depth, in back-to-front order of the batches;
 *     opal_particle_renderer_apply_heat_shimmer(renderer, &frame, &shimmer) when fire wrote
 *     heat, before the host's later passes;
 *   inside one opal_frame_begin / opal_frame_end scope when the frame makes several Opal calls
 *   (opal.h). At shutdown: opal_particle_renderer_destroy and opal_particle_system_destroy,
 *   before the backend and the context.
 *
 * Structure types 400..449 belong to this header (opal.h): 400..409 optics, 410..429
 * simulation, 430..449 rendering.
 *
 * Conventions are opal.h's: right-handed view space looking down -Z, column-major matrices,
 * linear radiance, lengths in the host's world units. */
#ifndef OPAL_PARTICLES_H
#define OPAL_PARTICLES_H

#include <opal/opal.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- identifiers -----------------------------------------------------------------------------
 * This header's owner number (opal.h, "identifier ranges"): its structure types lie in
 * 400..499 and its message ids in 4000..4999. */
#define OPAL_PARTICLE_ID_OWNER 4

/** The structure types of ParticleFX (opal_struct_header.type). */
typedef enum opal_particle_structure_type {
    /* 400..409: optics toolkit. */
    OPAL_STRUCTURE_TYPE_PARTICLE_OPTICS_DESC = 400,
    OPAL_STRUCTURE_TYPE_PARTICLE_BILLBOARD = 401,
    OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC = 402,
    OPAL_STRUCTURE_TYPE_PARTICLE_PHASE_TABLE_DESC = 403,
    OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC = 404,
    OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC = 405,
    /* 410..429: simulation. */
    OPAL_STRUCTURE_TYPE_PARTICLE_SYSTEM_DESC = 410,
    OPAL_STRUCTURE_TYPE_PARTICLE_DYNAMICS = 411,
    OPAL_STRUCTURE_TYPE_PARTICLE_EMITTER_DESC = 412,
    OPAL_STRUCTURE_TYPE_PARTICLE_DATA = 413,
    OPAL_STRUCTURE_TYPE_PARTICLE_VIEW = 414,
    OPAL_STRUCTURE_TYPE_PARTICLE_EXPLOSION_DESC = 415,
    /* 430..449: rendering. */
    OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC = 430,
    OPAL_STRUCTURE_TYPE_PARTICLE_DRAW_DESC = 431,
    OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_VOLUME_DESC = 432,
    OPAL_STRUCTURE_TYPE_PARTICLE_HEAT_SHIMMER_DESC = 433,
    OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_TEXTURE_DESC = 434,
    OPAL_PARTICLE_STRUCTURE_TYPE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_structure_type;

/** The message ids of ParticleFX (opal_get_last_message_id), in 4000..4999: one per distinct
 *  failure, whichever function checks it. Failures common to every module (NULL, a wrong
 *  struct header, a non-finite float, an enum out of range, ...) keep opal_message_id's ids.
 *  The "Errors:" paragraphs below name both without the OPAL_MESSAGE_ prefix. */
typedef enum opal_particle_message_id {
    /* 4000..4099: optics toolkit (the particle, ray and lighting fields also in RENDERING). */
    /** A particle radius is not > 0. */
    OPAL_MESSAGE_PARTICLE_RADIUS_NOT_POSITIVE = 4000,
    /** A density (extinction per view unit) is negative. */
    OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE = 4001,
    /** An albedo is outside [0, 1]. */
    OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE = 4002,
    /** A phase-function g is outside (-1, 1). */
    OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE = 4003,
    /** An emitted radiance component, or the scale applied to emission, is negative. */
    OPAL_MESSAGE_PARTICLE_EMISSION_NEGATIVE = 4004,
    /** A ray's direction[2] is not < 0 (the ray does not point into the view). */
    OPAL_MESSAGE_PARTICLE_RAY_NOT_INTO_VIEW = 4005,
    /** A ray's scene_depth is negative. */
    OPAL_MESSAGE_PARTICLE_SCENE_DEPTH_NEGATIVE = 4006,
    /** opal_particle_optics_desc.near_plane is negative. */
    OPAL_MESSAGE_PARTICLE_NEAR_PLANE_NEGATIVE = 4007,
    /** A light_irradiance or ambient_radiance component is negative. */
    OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE = 4008,
    /** light_direction is zero while light_irradiance is not. */
    OPAL_MESSAGE_PARTICLE_LIGHT_DIRECTION_ZERO = 4009,
    /** The alpha of a premultiplied RGBA layer is outside [0, 1]. */
    OPAL_MESSAGE_PARTICLE_ALPHA_OUT_OF_RANGE = 4010,
    /** More particles than OPAL_PARTICLE_OPTICS_MAX_PARTICLES (opal_particles_reference.h). */
    OPAL_MESSAGE_PARTICLE_TOO_MANY_PARTICLES = 4011,
    /** A reference image wider or taller than OPAL_PARTICLE_OPTICS_MAX_IMAGE_SIZE. */
    OPAL_MESSAGE_PARTICLE_IMAGE_TOO_LARGE = 4012,
    /** A reference image's depth_row_stride is below its width. */
    OPAL_MESSAGE_PARTICLE_DEPTH_ROW_STRIDE = 4013,
    /** A cosine of the scattering angle is outside [-1, 1]. */
    OPAL_MESSAGE_PARTICLE_COS_THETA_OUT_OF_RANGE = 4020,
    /** A phase table's cos_count or g_count is outside its range. */
    OPAL_MESSAGE_PARTICLE_PHASE_TABLE_SIZE_OUT_OF_RANGE = 4021,
    /** A phase table's g_max is not above g_min (not equal to it for one g). */
    OPAL_MESSAGE_PARTICLE_PHASE_G_RANGE_INVERTED = 4022,
    /** A black-body temperature is outside [OPAL_PARTICLE_BLACKBODY_MIN/MAX_TEMPERATURE]. */
    OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE = 4030,
    /** A black-body table's texel_count is outside 2..OPAL_PARTICLE_BLACKBODY_MAX_TEXELS. */
    OPAL_MESSAGE_PARTICLE_BLACKBODY_TABLE_SIZE_OUT_OF_RANGE = 4031,
    /** A black-body table's max_temperature is not above its min_temperature. */
    OPAL_MESSAGE_PARTICLE_TEMPERATURE_RANGE_INVERTED = 4032,
    /** reference_temperature is not 0 for a scale other than RELATIVE_LUMINANCE. */
    OPAL_MESSAGE_PARTICLE_REFERENCE_TEMPERATURE_UNUSED = 4033,
    /** opal_particle_depth_desc.near_plane is not > 0. */
    OPAL_MESSAGE_PARTICLE_DEPTH_NEAR_PLANE_NOT_POSITIVE = 4040,
    /** opal_particle_depth_desc.far_plane is not beyond near_plane. */
    OPAL_MESSAGE_PARTICLE_DEPTH_RANGE_INVERTED = 4041,
    /** opal_particle_depth_desc.clip_depth is BACKEND_DEFAULT, which needs a backend to resolve. */
    OPAL_MESSAGE_PARTICLE_CLIP_DEPTH_NEEDS_BACKEND = 4042,
    /** A stored depth lies outside the range its depth convention can store. */
    OPAL_MESSAGE_PARTICLE_STORED_DEPTH_OUT_OF_RANGE = 4043,
    /** A view depth lies outside [near_plane, far_plane]. */
    OPAL_MESSAGE_PARTICLE_VIEW_DEPTH_OUT_OF_RANGE = 4044,
    /** An output array (out_count, order_capacity, ...) is smaller than the result. */
    OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL = 4090,

    /* 4100..4199: simulation. */
    /** opal_particle_system_desc.capacity is 0 or above OPAL_PARTICLE_MAX_CAPACITY. */
    OPAL_MESSAGE_PARTICLE_CAPACITY_OUT_OF_RANGE = 4100,
    /** opal_particle_system_desc.max_substep is negative. */
    OPAL_MESSAGE_PARTICLE_MAX_SUBSTEP_NEGATIVE = 4101,
    /** A time step dt is negative. */
    OPAL_MESSAGE_PARTICLE_DT_NEGATIVE = 4102,
    /** A time step needs more than OPAL_PARTICLE_MAX_SUBSTEPS substeps. */
    OPAL_MESSAGE_PARTICLE_TOO_MANY_SUBSTEPS = 4103,
    /** More particles spawned than the system has room for. */
    OPAL_MESSAGE_PARTICLE_CAPACITY_EXCEEDED = 4104,
    /** A particle index appears twice in one kill list. */
    OPAL_MESSAGE_PARTICLE_KILL_INDEX_REPEATED = 4105,
    /** A field of opal_particle_dynamics that must be >= 0 is negative. */
    OPAL_MESSAGE_PARTICLE_DYNAMICS_NEGATIVE = 4110,
    /** turbulence_octaves is above OPAL_PARTICLE_MAX_OCTAVES. */
    OPAL_MESSAGE_PARTICLE_TURBULENCE_OCTAVES_OUT_OF_RANGE = 4111,
    /** A direction vector (up, an emitter direction) is not zero but too short to normalise. */
    OPAL_MESSAGE_PARTICLE_DIRECTION_TOO_SHORT = 4112,
    /** The system already has OPAL_PARTICLE_MAX_EMITTERS emitters. */
    OPAL_MESSAGE_PARTICLE_TOO_MANY_EMITTERS = 4120,
    /** An emitter index is not below the system's emitter count. */
    OPAL_MESSAGE_PARTICLE_EMITTER_INDEX_OUT_OF_RANGE = 4121,
    /** An emitter transform's last row is not (0, 0, 0, 1). */
    OPAL_MESSAGE_PARTICLE_TRANSFORM_NOT_AFFINE = 4122,
    /** An emitter transform's 3x3 part is singular. */
    OPAL_MESSAGE_PARTICLE_TRANSFORM_SINGULAR = 4123,
    /** A sphere radius or box half extent of an emitter or collider shape is not > 0. */
    OPAL_MESSAGE_PARTICLE_SHAPE_SIZE_NOT_POSITIVE = 4124,
    /** mesh_vertex_count or mesh_triangle_count is outside 1..OPAL_PARTICLE_MAX_MESH_ELEMENTS. */
    OPAL_MESSAGE_PARTICLE_MESH_SIZE_OUT_OF_RANGE = 4125,
    /** A mesh index is not below mesh_vertex_count. */
    OPAL_MESSAGE_PARTICLE_MESH_INDEX_OUT_OF_RANGE = 4126,
    /** A mesh's total area is zero or not finite. */
    OPAL_MESSAGE_PARTICLE_MESH_AREA_INVALID = 4127,
    /** An emitter's start_time is negative. */
    OPAL_MESSAGE_PARTICLE_START_TIME_NEGATIVE = 4128,
    /** An emitter's rate is outside [0, 1e9] per second. */
    OPAL_MESSAGE_PARTICLE_RATE_OUT_OF_RANGE = 4129,
    /** An emitter's duration is negative. */
    OPAL_MESSAGE_PARTICLE_DURATION_NEGATIVE = 4130,
    /** An emitter's cone_angle is outside [0, pi]. */
    OPAL_MESSAGE_PARTICLE_CONE_ANGLE_OUT_OF_RANGE = 4131,
    /** An opal_particle_range has max below min. */
    OPAL_MESSAGE_PARTICLE_RANGE_INVERTED = 4132,
    /** A LOG_UNIFORM opal_particle_range has min not > 0. */
    OPAL_MESSAGE_PARTICLE_LOG_UNIFORM_MIN_NOT_POSITIVE = 4133,
    /** A simulated particle radius (data or emitter range) is negative. */
    OPAL_MESSAGE_PARTICLE_RADIUS_NEGATIVE = 4140,
    /** A particle temperature (data or emitter range) is negative. */
    OPAL_MESSAGE_PARTICLE_TEMPERATURE_NEGATIVE = 4141,
    /** A particle age is negative. */
    OPAL_MESSAGE_PARTICLE_AGE_NEGATIVE = 4142,
    /** A particle lifetime (data or emitter range) is negative. */
    OPAL_MESSAGE_PARTICLE_LIFETIME_NEGATIVE = 4143,
    /** More than OPAL_PARTICLE_MAX_COLLIDERS colliders. */
    OPAL_MESSAGE_PARTICLE_TOO_MANY_COLLIDERS = 4150,
    /** A collider's restitution or friction is outside [0, 1]. */
    OPAL_MESSAGE_PARTICLE_COLLIDER_COEFFICIENT_OUT_OF_RANGE = 4151,
    /** A collider's particle_radius_scale is negative. */
    OPAL_MESSAGE_PARTICLE_COLLIDER_RADIUS_SCALE_NEGATIVE = 4152,
    /** A plane collider's normal is zero. */
    OPAL_MESSAGE_PARTICLE_PLANE_NORMAL_ZERO = 4153,
    /** A box collider's axis_x and axis_y are not orthonormal. */
    OPAL_MESSAGE_PARTICLE_BOX_AXES_NOT_ORTHONORMAL = 4154,
    /** opal_particle_explosion_desc.scale is negative. */
    OPAL_MESSAGE_PARTICLE_EXPLOSION_SCALE_NEGATIVE = 4160,
    /** opal_particle_explosion_desc.count_scale is outside [0, 10000]. */
    OPAL_MESSAGE_PARTICLE_EXPLOSION_COUNT_SCALE_OUT_OF_RANGE = 4161,

    /* 4200..4299: rendering. */
    /** opal_particle_renderer_desc.max_particles is above OPAL_PARTICLE_RENDER_MAX_PARTICLES. */
    OPAL_MESSAGE_PARTICLE_MAX_PARTICLES_OUT_OF_RANGE = 4200,
    /** A batch has more particles than its renderer was made for. */
    OPAL_MESSAGE_PARTICLE_BATCH_TOO_LARGE = 4201,
    /** A per-particle value of a batch has a magnitude above 3e38. */
    OPAL_MESSAGE_PARTICLE_VALUE_TOO_LARGE = 4202,
    /** A draw desc's soft_distance is negative. */
    OPAL_MESSAGE_PARTICLE_SOFT_DISTANCE_NEGATIVE = 4203,
    /** A draw desc's resolution_divisor is not 0, 1, 2 or 4. */
    OPAL_MESSAGE_PARTICLE_RESOLUTION_DIVISOR_INVALID = 4204,
    /** A draw desc's detail_opacity is outside [0, 1]. */
    OPAL_MESSAGE_PARTICLE_DETAIL_OPACITY_OUT_OF_RANGE = 4205,
    /** A draw desc's detail_size is negative. */
    OPAL_MESSAGE_PARTICLE_DETAIL_SIZE_NEGATIVE = 4206,
    /** A draw desc's heat_weight is negative. */
    OPAL_MESSAGE_PARTICLE_HEAT_WEIGHT_NEGATIVE = 4207,
    /** A SCATTERING batch has a non-zero heat_weight (only FIRE and HEAT write heat). */
    OPAL_MESSAGE_PARTICLE_HEAT_WEIGHT_NOT_ZERO = 4208,
    /** A detail volume's width, height or depth is outside 1..OPAL_PARTICLE_DETAIL_MAX_SIZE. */
    OPAL_MESSAGE_PARTICLE_DETAIL_VOLUME_SIZE_OUT_OF_RANGE = 4220,
    /** A detail volume's channels is not 1 or 3. */
    OPAL_MESSAGE_PARTICLE_DETAIL_CHANNELS_INVALID = 4221,
    /** A detail volume's frames_x is above its depth. */
    OPAL_MESSAGE_PARTICLE_DETAIL_FRAMES_X_TOO_LARGE = 4222,
    /** A detail volume's value_count is smaller than its texels need. */
    OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_COUNT_TOO_SMALL = 4223,
    /** A detail texel is beyond the half-float range +/-65504. */
    OPAL_MESSAGE_PARTICLE_DETAIL_TEXEL_OUT_OF_RANGE = 4224,
    /** A detail texel's value v (its first channel) is negative. */
    OPAL_MESSAGE_PARTICLE_DETAIL_VALUE_NEGATIVE = 4225,
    /** A detail texture desc gives `texture` and also another field. */
    OPAL_MESSAGE_PARTICLE_DETAIL_TEXTURE_AMBIGUOUS = 4226,
    /** A Vulkan detail texture's vk_format is VK_FORMAT_UNDEFINED. */
    OPAL_MESSAGE_PARTICLE_DETAIL_TEXTURE_FORMAT_UNDEFINED = 4227,
    /** The detail volume or texture is set while the backend is inside a frame. */
    OPAL_MESSAGE_PARTICLE_DETAIL_SET_IN_FRAME = 4228,
    /** A heat shimmer desc's strength is negative. */
    OPAL_MESSAGE_PARTICLE_SHIMMER_STRENGTH_NEGATIVE = 4240,
    /** Heat is written or shimmered for another viewport, targets or resolution divisor than the
     *  heat pending since the last opal_particle_renderer_apply_heat_shimmer. */
    OPAL_MESSAGE_PARTICLE_HEAT_TARGET_MISMATCH = 4241,
    OPAL_PARTICLE_MESSAGE_ID_MAX_ENUM = 0x7FFFFFFF
} opal_particle_message_id;

/* ==== OPTICS ================================================================================ */

/*
 * The optical model of one particle. (The CPU reference renderers built on it,
 * opal_particle_shade_rays and opal_particle_render_reference, are test oracles in
 * opal_particles_reference.h and libopal_reference, not in libopal.) Every function in
 * this section is pure CPU arithmetic in double precision (inputs and outputs are float): it
 * needs no context and no backend, keeps no state, allocates no memory the host sees and is
 * THREAD-SAFE. Errors are OPAL_ERROR_INVALID_ARGUMENT with a per-thread message naming the
 * argument (for array elements with its index, e.g. "particles[3].radius") and an
 * opal_message_id: NULL_ARGUMENT, WRONG_STRUCT_TYPE / WRONG_STRUCT_SIZE (headers),
 * UNKNOWN_CHAINED_STRUCT (every `next` here must be NULL), ENUM_OUT_OF_RANGE (enums and
 * booleans), NOT_FINITE (NaN or infinity where a finite value is required), ZERO_SIZE (a zero
 * count or size), RESERVED_NOT_ZERO, or an opal_particle_message_id naming the rule a value
 * breaks (PARTICLE_RADIUS_NOT_POSITIVE, PARTICLE_ALBEDO_OUT_OF_RANGE, PARTICLE_OUTPUT_TOO_SMALL
 * for an output too small, ...: each function below lists its own). A failing call writes
 * nothing to its outputs.
 *
 * SPACES AND DEPTHS
 *   Particles and rays live in view space (opal.h: right-handed, the camera looks down -Z).
 *   A DEPTH is a view-space distance in front of the eye plane, depth = -z_view: the paper's
 *   "camera-space z". The scene depth Zs of a pixel and the near-plane distance f are depths;
 *   opal_particle_depth_linearize turns a hardware depth buffer into them.
 *
 * THE PARTICLE MODEL (paper section 3)
 *   A particle is a sphere (centre P, radius r) of homogeneous medium of density tau
 *   (extinction per view unit). Along a pixel ray the segment inside the sphere is clipped to
 *   the depths [f, Zs]: the part in front of the near plane and the part behind the opaque
 *   scene are dropped, which removes both the popping and the clipping artifacts of planar
 *   billboards. With u the length along the ray measured from the point closest to P, d the
 *   ray's distance to P and w = sqrt(r^2 - d^2), the kept segment is [u0, u1] inside [-w, w];
 *   its length s = max(0, u1 - u0) is never negative (the paper's code lacks this clamp and
 *   gives negative opacity for a particle hidden behind geometry). Opacity is
 *       alpha = 1 - exp(-A),
 *   with the optical depth A given by the density profile:
 *     RIM_FADE   A = tau (1 - d/r) s: the paper's eq. 3, constant density along a ray faded
 *                linearly towards the silhouette, so that alpha meets 0 with zero slope at the
 *                rim (no visible outline). Centre ray, nothing clipped: alpha = 1 - e^(-2 tau r).
 *     CONSTANT   A = tau s: piecewise-constant density; the outline is visible (infinite slope).
 *     LINEAR     density tau (1 - |x - P| / r) integrated exactly over the kept segment:
 *                A = tau [s - (G(u1) - G(u0)) / r], G(u) = (u sqrt(d^2 + u^2) + d^2 asinh(u/d)) / 2.
 *                The physical linear element; unclipped A(d) = tau [w - (d^2/r) ln((r + w)/d)],
 *                A(0) = tau r (half of RIM_FADE's centre value).
 *   d < r is a hit; d >= r gives alpha = 0 exactly.
 *
 * RAY MODELS
 *   PAPER        the paper's approximation (rays parallel to view z). The particle is drawn as
 *                a quad perpendicular to z at the sphere's farthest depth z_p + r (so the near
 *                plane clips it only when alpha has already reached 0), and the pixel's point
 *                Q on it carries the xy of the unshifted quad: Q is where the pixel ray meets
 *                the plane at depth z_p + r. Then d = |Q.xy - P.xy|, the sphere spans the
 *                depths z_p -/+ w on that ray, and u = depth - z_p. For a perspective camera
 *                the disc of an off-axis particle is therefore centred r tan(theta) towards
 *                the screen centre from the projection of P, theta being P's angle off the
 *                view axis (0.577 r at 30 degrees).
 *   PERSPECTIVE  the true pixel ray (a perspective-exact variant of the paper's model): with v the unit
 *                ray direction, the ray's closest point to P is at distance t_c, d is the
 *                distance between them, the sphere spans t_c -/+ w along the ray, and the
 *                depth limits f and Zs become distances along the ray. The disc is centred on
 *                the projection of P; an on-axis particle gives exactly the PAPER centre ray.
 *
 * SHADING (paper section 2, eq. 1)
 *   Particles are drawn back to front with premultiplied "over": for particle j
 *       src_j = alpha_j (a_j C_j + (1 - a_j) Le_j),   dst = src_j + (1 - alpha_j) dst,
 *   with albedo a_j, emitted radiance Le_j (fire: albedo 0, Le the black-body colour) and the
 *   single-scattered radiance C_j = E p(mu, g_j) + L_ambient: E the irradiance of one
 *   directional light, p the phase function, L_ambient a uniform ambient radiance (the phase
 *   function integrates to 1, so ambient light scatters unchanged). mu = cos(theta) =
 *   dot(direction to the light, pixel ray direction): mu = 1 when the viewer looks through
 *   the particle straight at the light (forward scattering). No shadowing between particles
 *   and no multiple scattering (the paper's model). The result of a ray is a premultiplied
 *   RGBA layer over transparent black: rgb = the particles' radiance, a = 1 - the product of
 *   the (1 - alpha_j); over a background I the pixel is rgb + (1 - a) I
 *   (opal_particle_blend_over).
 */

typedef enum opal_particle_ray_model {
    OPAL_PARTICLE_RAY_MODEL_PAPER = 0,       /**< rays parallel to view z (see RAY MODELS) */
    OPAL_PARTICLE_RAY_MODEL_PERSPECTIVE = 1, /**< the true pixel ray */
    OPAL_PARTICLE_RAY_MODEL_MAX_ENUM = 0x7FFFFFFF
} opal_particle_ray_model;

typedef enum opal_particle_density_profile {
    OPAL_PARTICLE_DENSITY_PROFILE_RIM_FADE = 0, /**< the paper's eq. 3: tau (1 - d/r) along the ray */
    OPAL_PARTICLE_DENSITY_PROFILE_CONSTANT = 1, /**< tau everywhere inside the sphere */
    OPAL_PARTICLE_DENSITY_PROFILE_LINEAR = 2,   /**< tau (1 - |x - P| / r), integrated exactly */
    OPAL_PARTICLE_DENSITY_PROFILE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_density_profile;

/** Phase functions p(mu, g) in 1/sr, mu = cos(theta) the cosine of the scattering angle
 *  (1 = no deflection), g in (-1, 1). Both integrate to 1 over the sphere for every g. */
typedef enum opal_particle_phase_function {
    /** Henyey-Greenstein: p = (1 - g^2) / (4 pi (1 + g^2 - 2 g mu)^(3/2)). g = 0 is isotropic
     *  (1/(4 pi) = 0.079577); the mean cosine is g. */
    OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN = 0,
    /** Cornette-Shanks, the formula the paper prints (it calls it Henyey-Greenstein):
     *  p = 3 (1 - g^2) (1 + mu^2) / (8 pi (2 + g^2) (1 + g^2 - 2 g mu)^(3/2)). g = 0 is NOT
     *  isotropic but Rayleigh-like, 3 (1 + mu^2) / (16 pi); the mean cosine is
     *  3 g (4 + g^2) / (5 (2 + g^2)). */
    OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS = 1,
    OPAL_PARTICLE_PHASE_FUNCTION_MAX_ENUM = 0x7FFFFFFF
} opal_particle_phase_function;

/** One particle as the optics see it. No header: an array element whose layout is frozen (a
 *  later release adds fields in a new struct). Every function that takes particles checks
 *  every field, whether it uses it or not, so one array is valid for all of them. */
typedef struct opal_particle_sphere_optics {
    float center[3];   /**< P in view space, finite */
    float radius;      /**< r, finite, > 0 */
    float density;     /**< tau: extinction per view unit, finite, >= 0 */
    float albedo;      /**< a: scattering / extinction, in [0, 1] (smoke 0.2, dust 0.9, fire 0) */
    float phase_g;     /**< g of the phase function, in (-1, 1) (the paper uses 0) */
    float emission[3]; /**< Le: emitted linear RGB radiance, finite, >= 0 (used with weight 1 - a) */
} opal_particle_sphere_optics;

/** One pixel ray. No header: an array element whose layout is frozen. */
typedef struct opal_particle_ray {
    float origin[3];    /**< a point of the ray in view space, finite (the eye, 0, for a
                             perspective camera; any point of the line works alike) */
    float direction[3]; /**< view space, finite, any length, direction[2] < 0 (into the view) */
    /** Zs: depth of the opaque scene on this ray (not the distance along it), >= 0; +infinity
     *  means no geometry. NaN is rejected. */
    float scene_depth;
} opal_particle_ray;

/** How rays meet particles and how particles are lit. A desc that is zero apart from its
 *  header is valid: PAPER rays, RIM_FADE density, Henyey-Greenstein, sorted, no near plane,
 *  no light (emission only). */
typedef struct opal_particle_optics_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_OPTICS_DESC; next must be NULL */
    uint32_t ray_model;        /**< opal_particle_ray_model */
    uint32_t density_profile;  /**< opal_particle_density_profile */
    uint32_t phase_function;   /**< opal_particle_phase_function */
    /** Boolean. 0: the CPU reference renderers (opal_particles_reference.h) draw particles
     *  back to front by the depth of their centres (-center[2], largest first; equal depths
     *  keep array order). 1: they draw them in array order (element 0 first, i.e. farthest),
     *  as a renderer fed pre-sorted particles. */
    uint32_t keep_order;
    /** f: depth of the near plane, finite, >= 0 (0: only the eye plane clips). */
    float near_plane;
    /** Direction towards the directional light in view space, finite; normalised here. May be
     *  zero only when light_irradiance is zero. */
    float light_direction[3];
    /** E: the light's irradiance (on a surface facing it), linear RGB, finite, >= 0. */
    float light_irradiance[3];
    /** L_ambient: uniform ambient radiance, linear RGB, finite, >= 0. */
    float ambient_radiance[3];
} opal_particle_optics_desc;

/** Writes the header and the defaults (all other fields zero) into *desc.
 *  Errors: INVALID_ARGUMENT (desc NULL). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_optics_desc_defaults(opal_particle_optics_desc* desc);
/** What opal_particle_optics_desc_defaults(desc) calls: size is sizeof(opal_particle_optics_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_optics_desc_defaults_sized(opal_particle_optics_desc* desc, uint32_t size);
#define opal_particle_optics_desc_defaults(desc) opal_particle_optics_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_optics_desc))

/** The opacity alpha of one particle along each ray (THE PARTICLE MODEL, RAY MODELS); the
 *  per-pixel value a spherical-billboard fragment shader computes. Uses desc->ray_model,
 *  density_profile and near_plane; the lighting fields are checked but not used.
 *  desc: required. particle: required, every field checked. rays: ray_count rays.
 *  ray_count: > 0. alphas: receives ray_count floats in [0, 1].
 *  Errors: INVALID_ARGUMENT (NULL, header type/size, a chained struct, an enum, keep_order not
 *  0/1, a non-finite field, zero ray_count; desc: PARTICLE_NEAR_PLANE_NEGATIVE,
 *  PARTICLE_LIGHT_NEGATIVE (irradiance or ambient), PARTICLE_LIGHT_DIRECTION_ZERO (a non-zero
 *  irradiance with a zero light direction); particle: PARTICLE_RADIUS_NOT_POSITIVE,
 *  PARTICLE_DENSITY_NEGATIVE, PARTICLE_ALBEDO_OUT_OF_RANGE, PARTICLE_PHASE_G_OUT_OF_RANGE,
 *  PARTICLE_EMISSION_NEGATIVE; a ray, named with its index: PARTICLE_RAY_NOT_INTO_VIEW,
 *  PARTICLE_SCENE_DEPTH_NEGATIVE). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_opacity(const opal_particle_optics_desc* desc,
                                           const opal_particle_sphere_optics* particle,
                                           const opal_particle_ray* rays, uint32_t ray_count, float* alphas);

/** Where a billboard quad must be drawn (opal_particle_billboard_bounds). */
typedef enum opal_particle_billboard_coverage {
    /** Draw the rectangle [x_min, x_max] x [y_min, y_max] of the plane at `depth`. */
    OPAL_PARTICLE_BILLBOARD_COVERAGE_RECTANGLE = 0,
    /** The silhouette is unbounded in that plane (the eye is inside or beside the sphere):
     *  cover the whole view. The rectangle fields are 0. */
    OPAL_PARTICLE_BILLBOARD_COVERAGE_FULL_VIEW = 1,
    /** Nothing to draw: the whole sphere lies in front of the near plane (z_p + r <= f), so
     *  alpha is 0 on every ray. The rectangle fields are 0. */
    OPAL_PARTICLE_BILLBOARD_COVERAGE_HIDDEN = 2,
    OPAL_PARTICLE_BILLBOARD_COVERAGE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_billboard_coverage;

/** Output of opal_particle_billboard_bounds; the caller sets the header. */
typedef struct opal_particle_billboard {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_BILLBOARD, set by the caller */
    uint32_t coverage;         /**< written: an opal_particle_billboard_coverage */
    float depth;               /**< written: z_p + r, the depth of the quad's plane */
    float x_min;               /**< written: the rectangle in view-space x and y at that depth */
    float y_min;
    float x_max;
    float y_max;
} opal_particle_billboard;

/** The quad a renderer rasterises for one particle: perpendicular to view z at the sphere's
 *  farthest depth z_p + r, covering every pixel whose ray can have alpha > 0.
 *  PAPER: the square of half-size r about P.xy (where the model's disc lies).
 *  PERSPECTIVE: the bounding rectangle, in that plane, of the sphere's true silhouette cone,
 *  from the tangent lines through the eye (view-space origin) in the xz and yz planes:
 *  depth tan(phi -/+ beta), phi the centre's angle off the view axis in that plane and
 *  beta = asin(r / distance in that plane). On the axis at distance D this is the half-size
 *  (D + r) tan(asin(r/D)), 1.1055 r at D = 10 r, where PAPER's r covers only 0.905 of the
 *  silhouette's angular size.
 *  Uses desc->ray_model and near_plane. desc: required. particle: required, every field
 *  checked. out: required, header set by the caller.
 *  Errors: INVALID_ARGUMENT (NULL, header type/size, bad desc or particle fields, with the ids
 *  of opal_particle_opacity). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_billboard_bounds(const opal_particle_optics_desc* desc,
                                                    const opal_particle_sphere_optics* particle,
                                                    opal_particle_billboard* out);

/** Premultiplied "over" of layers onto a destination, in the order given (layer 0 first, i.e.
 *  farthest): for each layer, dst.rgb = src.rgb + (1 - src.a) dst.rgb and
 *  dst.a = src.a + (1 - src.a) dst.a. A layer with a = 0 and rgb = 0 leaves dst bit for bit.
 *  The order matters unless the layers only absorb (rgb = 0).
 *  layers: layer_count * 4 floats (r, g, b, a), finite, a in [0, 1]; layer_count > 0.
 *  destination: 4 floats, finite, read and overwritten (an opaque background is (I, 1); a
 *  layer to composite later starts as (0, 0, 0, 0)).
 *  Errors: INVALID_ARGUMENT (NULL, zero layer_count, a non-finite value or an alpha outside
 *  [0, 1] (PARTICLE_ALPHA_OUT_OF_RANGE), named by its index). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_blend_over(const float* layers, uint32_t layer_count, float* destination);

/* ---- phase functions ---------------------------------------------------------------------- */

/** Largest cos_count and g_count of opal_particle_phase_table_desc. */
#define OPAL_PARTICLE_PHASE_TABLE_MAX_SIZE 4096u

/** Evaluates a phase function: out[i] = p(cos_theta[i], g).
 *  phase_function: an opal_particle_phase_function. g: finite, in (-1, 1).
 *  cos_theta: count values, finite, in [-1, 1]. count: > 0. out: count floats; may equal
 *  cos_theta.
 *  Errors: INVALID_ARGUMENT (NULL, enum, g (PARTICLE_PHASE_G_OUT_OF_RANGE), a cosine outside
 *  [-1, 1] (PARTICLE_COS_THETA_OUT_OF_RANGE, named by index), zero count).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_phase_evaluate(uint32_t phase_function, float g, const float* cos_theta,
                                                  uint32_t count, float* out);

/** A 2D table of a phase function over (cos theta, g), the paper's lookup texture.
 *  LAYOUT: cos_count columns by g_count rows, row-major, one float per texel:
 *  table[j * cos_count + i] = p(mu_i, g_j) with mu_i = -1 + 2 i / (cos_count - 1) and
 *  g_j = g_min + (g_max - g_min) j / (g_count - 1) (g_j = g_min when g_count = 1). Texel
 *  centres sit on the samples, so a shader with a linear, clamp-to-edge sampler reads
 *  u = (0.5 + (mu + 1) / 2 (cos_count - 1)) / cos_count and
 *  v = (0.5 + (g - g_min) / (g_max - g_min) (g_count - 1)) / g_count. */
typedef struct opal_particle_phase_table_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_PHASE_TABLE_DESC; next must be NULL */
    uint32_t phase_function;   /**< opal_particle_phase_function */
    uint32_t cos_count;        /**< columns, 2..OPAL_PARTICLE_PHASE_TABLE_MAX_SIZE */
    uint32_t g_count;          /**< rows, 1..OPAL_PARTICLE_PHASE_TABLE_MAX_SIZE */
    float g_min;               /**< first row's g, finite, in (-1, 1) */
    float g_max;               /**< last row's g, in (-1, 1); > g_min, or == g_min when g_count = 1 */
    uint32_t reserved;         /**< must be 0 */
} opal_particle_phase_table_desc;

/** Fills a phase table (see opal_particle_phase_table_desc for the layout).
 *  desc: required. out: receives cos_count * g_count floats; out_count: its capacity.
 *  Errors: INVALID_ARGUMENT (NULL, header type/size, a chained struct, enum, reserved; counts
 *  (PARTICLE_PHASE_TABLE_SIZE_OUT_OF_RANGE), g_min or g_max (PARTICLE_PHASE_G_OUT_OF_RANGE),
 *  g_max not above g_min (PARTICLE_PHASE_G_RANGE_INVERTED), out_count too small
 *  (PARTICLE_OUTPUT_TOO_SMALL)). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_phase_table(const opal_particle_phase_table_desc* desc, float* out,
                                               uint32_t out_count);

/* ---- black-body colour (fire) ------------------------------------------------------------
 *
 * Fire is a black-body radiator (paper section 5.2). Its colour is Planck's spectral radiance
 *     L(lambda, T) = 2 h c^2 / (lambda^5 (exp(h c / (lambda k T)) - 1))
 * (exact SI 2019 constants: C1 = h c^2 = 5.9552e-17 W m^2, C2 = h c / k = 1.43878e-2 m K)
 * weighted by the CIE 1931 2-degree colour-matching functions, for which Opal uses the
 * multi-lobe Gaussian fit of Wyman, Sloan & Shirley ("Simple Analytic Approximations to the
 * CIE XYZ Color Matching Functions", JCGT 2(2), 2013, eq. 4), integrated over 360..830 nm in
 * 1 nm steps (trapezoidal rule). XYZ becomes linear sRGB (Rec. 709 primaries, D65 white, the
 * matrix derived from the primaries' chromaticities), and each negative channel (black
 * bodies below about 1900 K lie outside the Rec. 709 gamut) is set to 0. Reference values:
 * 2500 K: xy (0.4755, 0.4151), RGB / max (1, 0.380, 0.068); 3200 K: xy (0.4225, 0.3998),
 * (1, 0.522, 0.195); Y(3200 K) / Y(2500 K) = 9.11; the luminance at 2042 K (platinum's
 * freezing point, the candela's definition before 1979) is 60.0 cd/cm^2.
 * Temperatures start at 500 K: below it a black body shows practically no light, and the
 * fit's tails beyond 750 nm would decide its hue.
 */

/** Temperatures accepted, in kelvin: OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE..MAX. */
#define OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE 500.0f
#define OPAL_PARTICLE_BLACKBODY_MAX_TEMPERATURE 100000.0f
/** Largest opal_particle_blackbody_table_desc.texel_count. */
#define OPAL_PARTICLE_BLACKBODY_MAX_TEXELS 65536u

/** How black-body colours are scaled. */
typedef enum opal_particle_blackbody_scale {
    /** Each colour divided by its largest channel (the paper's normalised table: hue only,
     *  brightness comes from the host's intensity). */
    OPAL_PARTICLE_BLACKBODY_SCALE_MAX_CHANNEL = 0,
    /** Each colour divided by its luminance 0.2126 R + 0.7152 G + 0.0722 B (constant
     *  brightness at every temperature). */
    OPAL_PARTICLE_BLACKBODY_SCALE_UNIT_LUMINANCE = 1,
    /** HDR: one factor for every temperature, so relative luminances are physical
     *  (Y(3200 K) / Y(2500 K) = 9.11): the luminance is 1 at reference_temperature. */
    OPAL_PARTICLE_BLACKBODY_SCALE_RELATIVE_LUMINANCE = 2,
    OPAL_PARTICLE_BLACKBODY_SCALE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_blackbody_scale;

/** A black-body colour table (the paper's 1D texture BBRad) and its scale.
 *  LAYOUT: texel_count RGB texels, 3 floats each; texel i holds the colour of
 *  T_i = min_temperature + (max_temperature - min_temperature) i / (texel_count - 1), so the
 *  first and last texels are exactly the range's ends. With a linear, clamp-to-edge sampler a
 *  temperature T is read at u = (0.5 + (texel_count - 1) (T - min) / (max - min)) / texel_count;
 *  opal_particle_blackbody_table_coordinates turns the paper's T = T0 + T1 v into u = bias + scale v. */
typedef struct opal_particle_blackbody_table_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC; next must be NULL */
    uint32_t scale;            /**< opal_particle_blackbody_scale */
    uint32_t texel_count;      /**< 2..OPAL_PARTICLE_BLACKBODY_MAX_TEXELS */
    float min_temperature;     /**< kelvin, finite, >= OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE */
    float max_temperature;     /**< kelvin, > min_temperature, <= OPAL_PARTICLE_BLACKBODY_MAX_TEMPERATURE */
    /** RELATIVE_LUMINANCE only: the temperature whose luminance is 1, kelvin, finite, in the
     *  accepted range (it need not lie in the table's); 0 = max_temperature. Must be 0 with
     *  the other scales. */
    float reference_temperature;
    uint32_t reserved;         /**< must be 0 */
} opal_particle_blackbody_table_desc;

/** CIE 1931 XYZ of a black body in absolute photometric units (Y = luminance in cd/m^2, with
 *  683 lm/W: 6.00e5 at 2042 K, 5.64e6 at 2500 K) and its chromaticity xy = (X, Y) / (X + Y + Z).
 *  temperature: kelvin, finite, OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE..MAX.
 *  xyz: optional (may be NULL), receives 3 floats. xy: optional, receives 2 floats. At least
 *  one must be given.
 *  Errors: INVALID_ARGUMENT (temperature: NOT_FINITE, PARTICLE_TEMPERATURE_OUT_OF_RANGE; both
 *  outputs NULL). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_blackbody_xyz(float temperature, float* xyz, float* xy);

/** The linear sRGB colour of one temperature, scaled as desc->scale says (the value a table
 *  texel at that temperature holds). desc: required; min/max_temperature and texel_count
 *  are checked as for a table and reference_temperature 0 means max_temperature.
 *  temperature: kelvin, finite, OPAL_PARTICLE_BLACKBODY_MIN_TEMPERATURE..MAX. rgb: 3 floats.
 *  Errors: INVALID_ARGUMENT (NULL, desc fields as for opal_particle_blackbody_table, temperature
 *  (PARTICLE_TEMPERATURE_OUT_OF_RANGE)). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_blackbody_color(const opal_particle_blackbody_table_desc* desc, float temperature,
                                                   float* rgb);

/** Fills a black-body table (see opal_particle_blackbody_table_desc for the layout).
 *  desc: required. out_rgb: receives texel_count * 3 floats; out_count: its capacity.
 *  Errors: INVALID_ARGUMENT (NULL, header type/size, a chained struct, enum, reserved;
 *  texel_count (PARTICLE_BLACKBODY_TABLE_SIZE_OUT_OF_RANGE), a temperature outside the limits
 *  (PARTICLE_TEMPERATURE_OUT_OF_RANGE), max_temperature not above min_temperature
 *  (PARTICLE_TEMPERATURE_RANGE_INVERTED), reference_temperature with another scale
 *  (PARTICLE_REFERENCE_TEMPERATURE_UNUSED), out_count too small (PARTICLE_OUTPUT_TOO_SMALL)).
 *  Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_blackbody_table(const opal_particle_blackbody_table_desc* desc, float* out_rgb,
                                                   uint32_t out_count);

/** Converts the paper's temperature mapping T = T0 + T1 v (kelvin; v the detail texture's
 *  value) into texture coordinates of desc's table: u = coordinate_bias + coordinate_scale v
 *  reads the texel interpolation at T (see the LAYOUT above). E.g. a table over 2500..3200 K
 *  with T0 = 2500 K and T1 = 700 K maps v = 0 to the centre of texel 0 (BBRad(2500 K)) and
 *  v = 1 to the centre of the last texel (BBRad(3200 K)).
 *  desc: required (its table, checked as for opal_particle_blackbody_table).
 *  temperature_bias (T0), temperature_scale (T1): kelvin, finite.
 *  coordinate_bias, coordinate_scale: required, receive one float each.
 *  Errors: INVALID_ARGUMENT (NULL, desc fields as for opal_particle_blackbody_table, a
 *  non-finite T0 or T1). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_blackbody_table_coordinates(const opal_particle_blackbody_table_desc* desc,
                                                               float temperature_bias, float temperature_scale,
                                                               float* coordinate_bias, float* coordinate_scale);

/* ---- depth linearisation ------------------------------------------------------------------- */

/** What the stored depth values are. */
typedef enum opal_particle_depth_encoding {
    /** Depth-buffer values in [0, 1] (the window depth with the default depth range: GL
     *  glDepthRange(0, 1), Vulkan / D3D viewport minDepth 0, maxDepth 1). */
    OPAL_PARTICLE_DEPTH_ENCODING_WINDOW = 0,
    /** Normalised device z = clip.z / clip.w: [-1, 1] with NEGATIVE_ONE_TO_ONE, [0, 1] with
     *  ZERO_TO_ONE (where it equals the window depth). */
    OPAL_PARTICLE_DEPTH_ENCODING_NDC = 1,
    OPAL_PARTICLE_DEPTH_ENCODING_MAX_ENUM = 0x7FFFFFFF
} opal_particle_depth_encoding;

/** A depth buffer's conventions, with opal_frame_desc's meaning of each field, for a
 *  perspective projection: NDC z = a + b / depth with the near plane at the range's near end
 *  (1 with reversed_z, else -1 or 0) and the far plane (or infinity) at the other. E.g. near
 *  0.1, far 100, depth 7: ZERO_TO_ONE stores 0.986701, NEGATIVE_ONE_TO_ONE has NDC z
 *  0.973402 (window 0.986701), reversed ZERO_TO_ONE with infinite far stores near / depth =
 *  0.0142857. */
typedef struct opal_particle_depth_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC; next must be NULL */
    float near_plane;          /**< depth of the near plane, finite, > 0 */
    float far_plane;           /**< depth of the far plane, finite, > near_plane; ignored with infinite_far */
    /** opal_clip_depth of the projection: NEGATIVE_ONE_TO_ONE or ZERO_TO_ONE. BACKEND_DEFAULT
     *  is rejected: there is no backend here to resolve it. */
    uint32_t clip_depth;
    uint32_t reversed_z;       /**< boolean: near maps to 1, far to the other end */
    uint32_t infinite_far;     /**< boolean: no far plane (far_plane ignored, may be 0) */
    uint32_t encoding;         /**< opal_particle_depth_encoding of the stored values */
} opal_particle_depth_desc;

/** Turns stored depths into view-space depths (the scene depth Zs the particle model takes):
 *  depth = b / (NDC z - a). With infinite_far the far end of the range gives +infinity.
 *  desc: required. depths: count values in the encoding's range ([0, 1] for WINDOW and for NDC
 *  with ZERO_TO_ONE, [-1, 1] for NDC with NEGATIVE_ONE_TO_ONE), finite. count: > 0.
 *  view_depths: receives count floats, in [near, far] (or [near, +infinity]); may equal depths.
 *  Errors: INVALID_ARGUMENT (NULL, header type/size, a chained struct, booleans, enums, zero
 *  count; near_plane not > 0 (PARTICLE_DEPTH_NEAR_PLANE_NOT_POSITIVE), far_plane not beyond it
 *  (PARTICLE_DEPTH_RANGE_INVERTED), clip_depth BACKEND_DEFAULT
 *  (PARTICLE_CLIP_DEPTH_NEEDS_BACKEND), a value outside the stored range
 *  (PARTICLE_STORED_DEPTH_OUT_OF_RANGE, named by index)). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_depth_linearize(const opal_particle_depth_desc* desc, const float* depths,
                                                   uint32_t count, float* view_depths);

/** The inverse of opal_particle_depth_linearize: view-space depths to stored values.
 *  desc: required. view_depths: count values in [near_plane, far_plane] (with infinite_far:
 *  >= near_plane, +infinity allowed and stored as the far end). count: > 0.
 *  depths: receives count floats; may equal view_depths.
 *  Errors: INVALID_ARGUMENT (as opal_particle_depth_linearize for desc; a NaN depth or one
 *  outside the planes (PARTICLE_VIEW_DEPTH_OUT_OF_RANGE), named by index). Thread-safe, no
 *  context needed. */
OPAL_API opal_result opal_particle_depth_encode(const opal_particle_depth_desc* desc, const float* view_depths,
                                                uint32_t count, float* depths);

/* ==== end of OPTICS ========================================================================= */



/* ==== SIMULATION ============================================================================ */

/* Deterministic CPU particle systems: the particles the renderer draws as spheres.
 *
 * PARTICLE SYSTEMS
 *   An opal_particle_system belongs to a context and holds at most `capacity` particles (fixed
 *   at creation; every array is allocated then, through the context's allocation callbacks).
 *   Particles come from the system's emitters (burst and rate, point / sphere / box /
 *   mesh-surface shapes) as time advances in opal_particle_system_step, or from the host
 *   (opal_particle_system_spawn), which may also overwrite and remove them (write, kill): a host
 *   running its own simulation uses a system as storage only and never steps it.
 *
 * ATTRIBUTES (structure of arrays, one float or uint32_t array per attribute)
 *   position_x/y/z   world units                 velocity_x/y/z  world units per second
 *   radius           sphere radius, >= 0         extinction      tau, 1 / world unit, >= 0
 *   albedo           single-scattering albedo, [0, 1]
 *   temperature      kelvin, >= 0                age, lifetime   seconds (lifetime +inf = immortal)
 *   detail_u/v       origin of the particle's sub-rectangle in the detail texture, [0, 1)
 *   detail_phase     time offset in the detail animation, in loops, [0, 1)
 *   id               spawn serial number in the system (emitted and host-spawned alike, from 0,
 *                    wrapping at 2^32): names a particle across steps, since indices change
 *   emitter          index of the emitter that made it, or OPAL_PARTICLE_EMITTER_HOST
 *   opal_particle_system_get_view returns pointers to the arrays; entries 0 .. count-1 are the
 *   live particles.
 *
 * ORDER OF PARTICLES
 *   New particles are appended. A removed particle's slot receives the current last particle
 *   (removals are applied from the highest index down), so indices change when particles die;
 *   `id` does not.
 *
 * ONE SUBSTEP of length h from system time t0 to t1 = t0 + h, in this order:
 *   1. every particle moves under the dynamics (INTEGRATOR), collides (COLLISIONS), cools,
 *      grows and ages by h;
 *   2. particles whose age >= lifetime are removed (ORDER OF PARTICLES);
 *   3. emitters emit the particles born in [t0, t1) (EMISSION), in emitter order; a particle
 *      born at time b starts with age t1 - b and is moved along its initial velocity for that
 *      time (forces and collisions act from the next substep);
 *   4. the system time becomes t1.
 *   opal_particle_system_step(dt) runs n = max(1, ceil(dt / max_substep - 1e-4)) substeps of
 *   h = dt / n (float division), or one of h = dt when max_substep is 0: one step of dt is
 *   bit-identical to n steps of dt / n. (The 1e-4 keeps a dt that is a decimal multiple of
 *   max_substep, such as 0.1 / 0.02, at that multiple despite float rounding.)
 *
 * INTEGRATOR (exponential, exact for accelerations held constant over a substep)
 *   With the air velocity u = wind + turbulence(x, t0) (TURBULENCE), the drag rate k, and the
 *   acceleration a = gravity + buoyancy * (T - ambient_temperature) * up, all sampled at the
 *   start of the substep, the ODE  v' = a - k (v - u),  x' = v  is integrated exactly:
 *     E = exp(-k h),  phi1 = (1 - E) / k,  phi2 = (h - phi1) / k   (k = 0: phi1 = h, phi2 = h^2/2)
 *     v1 = u + (v0 - u) E + a phi1
 *     x1 = x0 + u h + (v0 - u) phi1 + a phi2
 *   E, phi1 and phi2 are computed once per substep in double (by series for k h < 1e-3) and
 *   rounded to float; particle arithmetic is float. So ballistic motion (k = 0) follows
 *   x0 + v0 t + g t^2 / 2 and pure drag v0 exp(-k t) to float rounding, for any h, and large
 *   drag never goes unstable. Wind and turbulence act only through drag (they are the air's
 *   velocity): with drag 0 they have no effect.
 *   Temperature relaxes exactly towards the ambient: T1 = Ta + (T0 - Ta) exp(-h / cooling_time)
 *   (no cooling when cooling_time is 0). Radius: r1 = max(0, r0 + radius_growth h).
 *   Extinction fades exactly: tau1 = tau0 exp(-h / extinction_time) (constant when 0).
 *
 * BUOYANCY
 *   buoyancy * (T - ambient_temperature) * up (the Boussinesq term of Fedkiw, Stam and Jensen,
 *   "Visual simulation of smoke", 2001): hot particles rise along `up`, cold ones sink. For a
 *   parcel of ideal gas in air (Archimedes, linearised) buoyancy = |g| / ambient_temperature
 *   (0.0335 m s^-2 K^-1 at 293 K); gas particles then take gravity 0, since a parcel at the
 *   ambient temperature floats.
 *
 * TURBULENCE (curl noise; Bridson, Hourihan and Nordenstam, "Curl-noise for procedural fluid
 *   flow", 2007)
 *   turbulence(x, t) = amplitude * sum_{o < octaves} 2^-o curl Psi(2^o frequency (x - wind t) + c_o)
 *   where Psi is a vector of three seeded gradient-noise potentials (quintic fade, so Psi is C2
 *   and the curl is evaluated from Psi's analytic derivatives) and c_o fixed per-octave offsets.
 *   The field is divergence-free (the divergence of a curl vanishes): particles advected by it
 *   neither clump nor spread. It is carried by the wind (frozen turbulence). The noise lattice
 *   repeats every 1024 cells (1024 / frequency world units). The field depends on the system's
 *   seed only; opal_particle_system_sample_air_velocity evaluates u at host points.
 *
 * COLLISIONS (opal_particle_system_set_colliders)
 *   Planes (half-spaces), spheres and oriented boxes are solid; a particle is a point, or a
 *   sphere of radius particle_radius_scale * radius. After the motion of a substep, each
 *   collider in order tests the particle's path x0 -> x1: a particle whose path enters the
 *   collider stops at the entry point, one that started inside is pushed out through the
 *   nearest surface; then the velocity's normal component v_n (into the collider) becomes
 *   -restitution * v_n and its tangential part is multiplied by (1 - friction). A particle ends
 *   a substep outside every collider unless colliders overlap (each is resolved once, in order)
 *   or it was born in that substep.
 *
 * EMISSION (opal_particle_emitter_desc)
 *   BURST emits `count` particles at start_time (birth time: start_time, or the current time for
 *   an emitter added or changed after start_time has passed). RATE emits `rate` particles per
 *   second, the k-th (k = 0, 1, ...) born at origin + k / rate with origin = start_time (or the
 *   time the emitter was added or last changed, if later), while the birth time is before
 *   start_time + duration (duration 0: no end) and, when max_count > 0, k < max_count.
 *   opal_particle_system_emit emits particles at once, born now. A particle that does not fit
 *   in the capacity is dropped (counted in the view's `dropped`). Positions are sampled on the
 *   emitter's shape in its local frame and mapped by its transform; a mesh surface is sampled
 *   area-weighted (triangle chosen with probability proportional to its area, then uniformly on
 *   the triangle), in local space. The initial velocity is speed * direction + velocity_offset:
 *   RADIAL points away from the emitter's origin (uniformly random for a point or at the
 *   origin; the triangle's normal, right-handed winding, for a mesh), CONE is uniform within
 *   cone_angle of `direction`. Attributes are drawn from opal_particle_range distributions.
 *
 * DETERMINISM
 *   The state after any sequence of calls depends only on the calls (their arguments, the
 *   seed, the dt values): never on thread_count or timing. Every random number is a hash of
 *   (seed, emitter index, that emitter's emission serial number, attribute), not a shared
 *   random stream; work is cut into fixed chunks of particles whatever the thread count, and
 *   removals and emission bookkeeping run in a fixed order. Systems with the same seed,
 *   settings and calls are bit-identical on the same build.
 *
 * LIFETIME AND THREADING
 *   A system belongs to its context: opal_context_destroy returns INVALID_STATE
 *   (OPAL_MESSAGE_OBJECTS_STILL_ALIVE) while the context has live systems. A destroyed system's
 *   handle is stale: every function given it returns INVALID_ARGUMENT (OPAL_MESSAGE_INVALID_HANDLE).
 *   A system is externally synchronised like its context: one call at a time on a system.
 *   One relaxation of the context's rule: opal_particle_system_step, _get_view and
 *   _sample_air_velocity allocate nothing and touch no state shared between systems, so
 *   different systems of one context (the explosion's three layers) may be stepped and read on
 *   different threads at once. opal_particle_system_step runs on the calling thread plus up to
 *   thread_count - 1 worker threads it starts and joins before returning. No call keeps a host
 *   pointer after it returns (emitter meshes and colliders are copied).
 *
 * SORTING
 *   opal_particle_system_sort_back_to_front orders the live particles by view depth, farthest
 *   first (the blending order of the renderer), with a stable LSD radix sort on float keys
 *   (three passes of 11, 11 and 10 bits); opal_particle_sort_keys sorts any float keys the same
 *   way (for sorting several systems together). From 2 x 131072 keys on, the passes are split
 *   into contiguous ranges over threads (the system's thread_count, or the hardware
 *   concurrency for opal_particle_sort_keys; at most 16, one per 131072 keys); the order is the
 *   unique stable one whatever the thread count.
 */

/** A particle system (opal_particle_system_create, opal_particle_explosion_create). */
typedef struct opal_particle_system_t* opal_particle_system;

/** Largest opal_particle_system_desc.capacity (2^26 particles). */
#define OPAL_PARTICLE_MAX_CAPACITY 67108864u
/** Largest number of emitters of a system. */
#define OPAL_PARTICLE_MAX_EMITTERS 32u
/** Largest number of colliders of a system. */
#define OPAL_PARTICLE_MAX_COLLIDERS 64u
/** Largest number of substeps one opal_particle_system_step may take. */
#define OPAL_PARTICLE_MAX_SUBSTEPS 4096u
/** Largest opal_particle_dynamics.turbulence_octaves. */
#define OPAL_PARTICLE_MAX_OCTAVES 6u
/** Largest mesh-surface emitter (vertices, triangles). */
#define OPAL_PARTICLE_MAX_MESH_ELEMENTS 16777216u
/** The `emitter` attribute of a particle the host spawned. */
#define OPAL_PARTICLE_EMITTER_HOST 0xFFFFFFFFu

/** Forces and changes over life of a system's particles (see INTEGRATOR, BUOYANCY, TURBULENCE).
 *  A struct zero apart from its header means: no forces, no cooling, no growth, ambient
 *  293.15 K; opal_particle_dynamics_defaults writes the values listed as defaults. */
typedef struct opal_particle_dynamics {
    opal_struct_header header;   /**< OPAL_STRUCTURE_TYPE_PARTICLE_DYNAMICS; next must be NULL */
    float gravity[3];            /**< world units s^-2, finite; default (0, -9.81, 0) */
    float drag;                  /**< k, s^-1, finite, >= 0; default 1 */
    float wind[3];               /**< the air's mean velocity, finite; default 0 */
    /** Boussinesq coefficient (world units s^-2 K^-1), finite, >= 0; default 0 */
    float buoyancy;
    float up[3];                 /**< direction hot particles rise along, finite; all zero = +Y; normalised here */
    float ambient_temperature;   /**< kelvin, finite, >= 0; 0 = 293.15 (the default) */
    float cooling_time;          /**< e-folding time of T - ambient, s, finite, >= 0; 0 = no cooling (default) */
    float radius_growth;         /**< world units s^-1, finite (negative shrinks, down to 0); default 0 */
    float turbulence_amplitude;  /**< world units s^-1, finite, >= 0; 0 = no turbulence (default) */
    float turbulence_frequency;  /**< noise cells per world unit, finite, >= 0; 0 = 1 (default 1) */
    uint32_t turbulence_octaves; /**< 0..OPAL_PARTICLE_MAX_OCTAVES; 0 = 1 (default 1) */
    uint32_t reserved;           /**< must be 0 */
    /* Appended: a struct whose header.size ends here keeps extinction constant. */
    /** e-folding time of the extinction tau, s, finite, >= 0; 0 = constant (default): a fire
     *  that cools into transparent gas instead of black soot. */
    float extinction_time;
    uint32_t reserved2;          /**< must be 0 */
} opal_particle_dynamics;

/** Writes the header and the defaults into *dynamics. Errors: INVALID_ARGUMENT for NULL.
 *  Thread-safe. */
OPAL_API opal_result opal_particle_dynamics_defaults(opal_particle_dynamics* dynamics);
/** What opal_particle_dynamics_defaults(dynamics) calls: size is sizeof(opal_particle_dynamics) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_dynamics_defaults_sized(opal_particle_dynamics* dynamics, uint32_t size);
#define opal_particle_dynamics_defaults(dynamics) opal_particle_dynamics_defaults_sized((dynamics), (uint32_t)sizeof(opal_particle_dynamics))

/** A particle system. Zero-initialise (or call opal_particle_system_desc_defaults), then set the
 *  fields. */
typedef struct opal_particle_system_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_SYSTEM_DESC; next must be NULL */
    uint32_t capacity;         /**< most particles alive at once, 1..OPAL_PARTICLE_MAX_CAPACITY */
    /** How the renderer draws the particles: an opal_particle_kind (RENDERING section),
     *  SCATTERING (smoke, dust; the default) or FIRE. The simulation treats both alike. */
    uint32_t kind;
    uint64_t seed;             /**< any value: the emitters' random numbers and the turbulence field */
    /** Threads opal_particle_system_step uses, including the caller (at most 256 used);
     *  0 = the hardware concurrency. The results do not depend on it. */
    uint32_t thread_count;
    /** Longest substep in seconds, finite, >= 0; 0 = each step is one substep (default 1/60). */
    float max_substep;
    /** The dynamics; NULL = opal_particle_dynamics_defaults' values. Copied. */
    const opal_particle_dynamics* dynamics;
} opal_particle_system_desc;

/** Writes the header and defaults (capacity 4096, kind SCATTERING, seed 0, thread_count 0,
 *  max_substep 1/60, dynamics NULL). Errors: INVALID_ARGUMENT for NULL. Thread-safe. */
OPAL_API opal_result opal_particle_system_desc_defaults(opal_particle_system_desc* desc);
/** What opal_particle_system_desc_defaults(desc) calls: size is sizeof(opal_particle_system_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_system_desc_defaults_sized(opal_particle_system_desc* desc, uint32_t size);
#define opal_particle_system_desc_defaults(desc) opal_particle_system_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_system_desc))

/** Creates an empty system (no particles, no emitters, no colliders, time 0).
 *  context: a live context. desc: required. out: required; receives the handle, NULL on failure.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL or stale context, NULL desc or out, header
 *  type or size, a chained struct, capacity 0 or above the maximum
 *  (PARTICLE_CAPACITY_OUT_OF_RANGE), kind out of range, max_substep not finite or negative
 *  (PARTICLE_MAX_SUBSTEP_NEGATIVE), and for dynamics: header type or size, a chained struct,
 *  a NaN/inf value (naming the element), a negative drag, buoyancy, ambient_temperature,
 *  cooling_time, turbulence_amplitude, turbulence_frequency or extinction_time
 *  (PARTICLE_DYNAMICS_NEGATIVE), an up too short to normalise (PARTICLE_DIRECTION_TOO_SHORT),
 *  too many octaves (PARTICLE_TURBULENCE_OCTAVES_OUT_OF_RANGE), reserved != 0);
 *  OUT_OF_MEMORY (the particle arrays: 72 bytes per particle of capacity).
 *  Threading: the context's. Lifetime: until opal_particle_system_destroy, before the context's. */
OPAL_API opal_result opal_particle_system_create(opal_context context, const opal_particle_system_desc* desc,
                                                 opal_particle_system* out);

/** Destroys a system and its arrays (view pointers become invalid; the handle becomes stale).
 *  Errors: INVALID_ARGUMENT for NULL or a stale handle. Threading: the context's (no other call
 *  may be using the system). */
OPAL_API opal_result opal_particle_system_destroy(opal_particle_system system);

/** Removes every particle and returns the system to time 0 with its emission counters, emitter
 *  schedules and `dropped` cleared; emitters, colliders and dynamics stay. The system then
 *  evolves exactly as a new one given the same settings and calls.
 *  Errors: INVALID_ARGUMENT for NULL or a stale handle. Threading: the system's. */
OPAL_API opal_result opal_particle_system_reset(opal_particle_system system);

/** Replaces the dynamics (copied; takes effect at the next substep).
 *  Errors: INVALID_ARGUMENT (NULL or stale system, NULL dynamics, and the dynamics errors of
 *  opal_particle_system_create). On failure nothing changes. Threading: the system's. */
OPAL_API opal_result opal_particle_system_set_dynamics(opal_particle_system system,
                                                       const opal_particle_dynamics* dynamics);

/* ---- emitters ---- */

typedef enum opal_particle_emitter_shape {
    OPAL_PARTICLE_EMITTER_SHAPE_POINT = 0,        /**< the local origin */
    OPAL_PARTICLE_EMITTER_SHAPE_SPHERE = 1,       /**< ball of sphere_radius about the origin */
    OPAL_PARTICLE_EMITTER_SHAPE_BOX = 2,          /**< box of box_half_extents about the origin */
    OPAL_PARTICLE_EMITTER_SHAPE_MESH_SURFACE = 3, /**< the triangles of mesh_positions / mesh_indices */
    OPAL_PARTICLE_EMITTER_SHAPE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_emitter_shape;

/** opal_particle_emitter_desc.flags bits. */
typedef enum opal_particle_emitter_flag_bits {
    /** SPHERE and BOX: on the surface (uniform per area) instead of in the volume. */
    OPAL_PARTICLE_EMITTER_SURFACE_ONLY = 0x1,
    OPAL_PARTICLE_EMITTER_FLAG_BITS_MAX_ENUM = 0x7FFFFFFF
} opal_particle_emitter_flag_bits;

typedef enum opal_particle_emission_mode {
    OPAL_PARTICLE_EMISSION_BURST = 0, /**< `count` particles at start_time */
    OPAL_PARTICLE_EMISSION_RATE = 1,  /**< `rate` per second from start_time (see EMISSION) */
    OPAL_PARTICLE_EMISSION_MAX_ENUM = 0x7FFFFFFF
} opal_particle_emission_mode;

typedef enum opal_particle_direction_mode {
    OPAL_PARTICLE_DIRECTION_RADIAL = 0, /**< away from the emitter's origin / along the triangle normal */
    OPAL_PARTICLE_DIRECTION_CONE = 1,   /**< uniform within cone_angle of `direction` */
    OPAL_PARTICLE_DIRECTION_MAX_ENUM = 0x7FFFFFFF
} opal_particle_direction_mode;

typedef enum opal_particle_distribution {
    /** Uniform in [min, max]. */
    OPAL_PARTICLE_DISTRIBUTION_UNIFORM = 0,
    /** Normal with mean (min + max) / 2 and standard deviation (max - min) / 6, clamped to
     *  [min, max] (0.27 % of the draws land on a bound). */
    OPAL_PARTICLE_DISTRIBUTION_NORMAL = 1,
    /** exp(uniform in [ln min, ln max]); needs min > 0. */
    OPAL_PARTICLE_DISTRIBUTION_LOG_UNIFORM = 2,
    OPAL_PARTICLE_DISTRIBUTION_MAX_ENUM = 0x7FFFFFFF
} opal_particle_distribution;

/** A random attribute of emitted particles. min == max gives that value. */
typedef struct opal_particle_range {
    float min;             /**< finite */
    float max;             /**< finite, >= min */
    uint32_t distribution; /**< an opal_particle_distribution */
    uint32_t reserved;     /**< must be 0 */
} opal_particle_range;

/** One emitter. A desc zero apart from its header is a point at the origin emitting a burst of 0
 *  particles; opal_particle_emitter_desc_defaults writes the values listed as defaults. */
typedef struct opal_particle_emitter_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_EMITTER_DESC; next must be NULL */
    uint32_t shape;            /**< an opal_particle_emitter_shape (default POINT) */
    uint32_t flags;            /**< opal_particle_emitter_flag_bits */
    /** Emitter-local -> world, column-major, affine (last row 0 0 0 1), finite, invertible 3x3
     *  part; all zero = identity (the default). */
    float transform[16];
    float sphere_radius;       /**< SPHERE: finite, > 0 (default 1) */
    float box_half_extents[3]; /**< BOX: finite, each > 0 (default 1) */
    /** MESH_SURFACE: float[3] per vertex, finite (copied). Other shapes: ignored. */
    const float* mesh_positions;
    /** MESH_SURFACE: uint32_t[3] per triangle, each < mesh_vertex_count (copied); the total area
     *  must be > 0 (degenerate triangles are never chosen). */
    const uint32_t* mesh_indices;
    uint32_t mesh_vertex_count;   /**< MESH_SURFACE: 1..OPAL_PARTICLE_MAX_MESH_ELEMENTS */
    uint32_t mesh_triangle_count; /**< MESH_SURFACE: 1..OPAL_PARTICLE_MAX_MESH_ELEMENTS */
    uint32_t mode;             /**< an opal_particle_emission_mode (default BURST) */
    uint32_t count;            /**< BURST: particles emitted (default 16). RATE: ignored. */
    /** RATE: most particles one schedule emits (see EMISSION), 0 = no limit (default). BURST: ignored. */
    uint32_t max_count;
    uint32_t direction_mode;   /**< an opal_particle_direction_mode (default RADIAL) */
    double start_time;         /**< system time in seconds, finite, >= 0 (default 0) */
    float rate;                /**< RATE: particles per second, finite, 0..1e9 (default 0) */
    float duration;            /**< RATE: seconds, finite, >= 0; 0 = no end (default 0) */
    float direction[3];        /**< CONE: axis in local space, finite; all zero = +Y (default) */
    float cone_angle;          /**< CONE: half angle in radians, [0, pi] (default 0.5) */
    float velocity_offset[3];  /**< world units s^-1 added to every initial velocity, finite (default 0) */
    opal_particle_range speed;       /**< world units s^-1, any sign (default 1) */
    opal_particle_range radius;      /**< >= 0 (default 0.5) */
    opal_particle_range extinction;  /**< tau, >= 0 (default 0.4) */
    opal_particle_range albedo;      /**< in [0, 1] (default 0.5) */
    /** Kelvin, >= 0; min = max = 0 means the system's ambient temperature at emission (the
     *  default). */
    opal_particle_range temperature;
    /** Seconds, >= 0; min = max = 0 means immortal (lifetime +inf). Default 2. */
    opal_particle_range lifetime;
    uint32_t reserved;         /**< must be 0 */
} opal_particle_emitter_desc;

/** Writes the header and defaults. Errors: INVALID_ARGUMENT for NULL. Thread-safe. */
OPAL_API opal_result opal_particle_emitter_desc_defaults(opal_particle_emitter_desc* desc);
/** What opal_particle_emitter_desc_defaults(desc) calls: size is sizeof(opal_particle_emitter_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_emitter_desc_defaults_sized(opal_particle_emitter_desc* desc, uint32_t size);
#define opal_particle_emitter_desc_defaults(desc) opal_particle_emitter_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_emitter_desc))

/** Adds an emitter (copied, mesh included) with a fresh schedule (EMISSION).
 *  index: optional; receives the emitter's index (0, 1, ... in the order added).
 *  Errors: INVALID_ARGUMENT naming the argument (NULL or stale system, NULL desc, header type or
 *  size, a chained struct, an enum or flag out of range, reserved != 0, a NaN/inf value, a
 *  transform that is not affine (PARTICLE_TRANSFORM_NOT_AFFINE) or not invertible
 *  (PARTICLE_TRANSFORM_SINGULAR), a non-positive sphere radius or half extent
 *  (PARTICLE_SHAPE_SIZE_NOT_POSITIVE), a mesh with NULL arrays, zero or too large counts
 *  (PARTICLE_MESH_SIZE_OUT_OF_RANGE), an index out of range (PARTICLE_MESH_INDEX_OUT_OF_RANGE,
 *  naming the triangle) or zero area (PARTICLE_MESH_AREA_INVALID), a negative start_time
 *  (PARTICLE_START_TIME_NEGATIVE), a rate outside [0, 1e9] (PARTICLE_RATE_OUT_OF_RANGE), a
 *  negative duration (PARTICLE_DURATION_NEGATIVE), a direction too short to normalise
 *  (PARTICLE_DIRECTION_TOO_SHORT), a cone_angle outside [0, pi]
 *  (PARTICLE_CONE_ANGLE_OUT_OF_RANGE), a range with max < min (PARTICLE_RANGE_INVERTED) or a
 *  LOG_UNIFORM min <= 0 (PARTICLE_LOG_UNIFORM_MIN_NOT_POSITIVE), a radius, extinction,
 *  temperature or lifetime below 0 (PARTICLE_RADIUS_NEGATIVE, PARTICLE_DENSITY_NEGATIVE,
 *  PARTICLE_TEMPERATURE_NEGATIVE, PARTICLE_LIFETIME_NEGATIVE), an albedo outside [0, 1]
 *  (PARTICLE_ALBEDO_OUT_OF_RANGE), the system already has OPAL_PARTICLE_MAX_EMITTERS emitters
 *  (PARTICLE_TOO_MANY_EMITTERS)); OUT_OF_MEMORY. On failure nothing changes.
 *  Threading: the system's. */
OPAL_API opal_result opal_particle_system_add_emitter(opal_particle_system system,
                                                      const opal_particle_emitter_desc* desc, uint32_t* index);

/** Replaces emitter `index`. Its emission serial numbers continue (so its random numbers never
 *  repeat); when mode, count, max_count, start_time, rate or duration differ from the old desc its
 *  schedule restarts (as if added now), else the schedule continues.
 *  Errors: those of opal_particle_system_add_emitter (except the emitter limit);
 *  INVALID_ARGUMENT when index >= the number of emitters (PARTICLE_EMITTER_INDEX_OUT_OF_RANGE,
 *  e.g. before add_emitter). On failure nothing changes. Threading: the system's. */
OPAL_API opal_result opal_particle_system_set_emitter(opal_particle_system system, uint32_t index,
                                                      const opal_particle_emitter_desc* desc);

/** Moves emitter `index`: replaces its transform only (the per-frame call for an emitter
 *  attached to a moving object; schedule and mesh stay).
 *  transform: float[16], as opal_particle_emitter_desc.transform (all zero = identity).
 *  Errors: INVALID_ARGUMENT (NULL or stale system, NULL transform, index out of range
 *  (PARTICLE_EMITTER_INDEX_OUT_OF_RANGE), a NaN/inf, non-affine (PARTICLE_TRANSFORM_NOT_AFFINE)
 *  or singular (PARTICLE_TRANSFORM_SINGULAR) transform). Threading: the system's. */
OPAL_API opal_result opal_particle_system_set_emitter_transform(opal_particle_system system, uint32_t index,
                                                                const float* transform);

/** Emits `count` particles from emitter `index` now (birth at the current time, age 0),
 *  outside its schedule: event-driven spawning such as an explosion trigger. Particles that do
 *  not fit are dropped (view.dropped).
 *  Errors: INVALID_ARGUMENT (NULL or stale system, index out of range
 *  (PARTICLE_EMITTER_INDEX_OUT_OF_RANGE)). Threading: the system's. */
OPAL_API opal_result opal_particle_system_emit(opal_particle_system system, uint32_t index, uint32_t count);

/* ---- colliders ---- */

typedef enum opal_particle_collider_type {
    OPAL_PARTICLE_COLLIDER_PLANE = 0,  /**< solid half-space behind the plane through center along -normal */
    OPAL_PARTICLE_COLLIDER_SPHERE = 1, /**< solid ball */
    OPAL_PARTICLE_COLLIDER_BOX = 2,    /**< solid oriented box */
    OPAL_PARTICLE_COLLIDER_MAX_ENUM = 0x7FFFFFFF
} opal_particle_collider_type;

/** One host collider (no header: an element of the array given to
 *  opal_particle_system_set_colliders). Every float finite. */
typedef struct opal_particle_collider {
    uint32_t type;               /**< an opal_particle_collider_type */
    float restitution;           /**< fraction of the normal speed kept (reflected), [0, 1] */
    float friction;              /**< fraction of the tangential velocity removed at contact, [0, 1] */
    /** The particle collides as a sphere of this times its radius, >= 0 (0: as a point). */
    float particle_radius_scale;
    float center[3];             /**< PLANE: a point on the plane; SPHERE, BOX: the centre */
    float radius;                /**< SPHERE: > 0 */
    float normal[3];             /**< PLANE: non-zero, towards the free side; normalised here */
    float half_extents[3];       /**< BOX: each > 0, along axis_x, axis_y and axis_x x axis_y */
    /** BOX: orthonormal axes (unit length and perpendicular within 1e-3); both all zero = the
     *  world axes. */
    float axis_x[3];
    float axis_y[3];
    uint32_t reserved[2];        /**< must be 0 */
} opal_particle_collider;

/** Replaces the system's colliders with a copy of colliders[0 .. count-1] (count 0 removes them;
 *  colliders may then be NULL). Takes effect at the next substep.
 *  Errors: INVALID_ARGUMENT naming the element and field (NULL or stale system, NULL colliders
 *  with count > 0, count above OPAL_PARTICLE_MAX_COLLIDERS (PARTICLE_TOO_MANY_COLLIDERS), type
 *  out of range, NaN/inf, restitution or friction outside [0, 1]
 *  (PARTICLE_COLLIDER_COEFFICIENT_OUT_OF_RANGE), a negative particle_radius_scale
 *  (PARTICLE_COLLIDER_RADIUS_SCALE_NEGATIVE), a zero plane normal (PARTICLE_PLANE_NORMAL_ZERO),
 *  a non-positive radius or half extent (PARTICLE_SHAPE_SIZE_NOT_POSITIVE), axes not
 *  orthonormal (PARTICLE_BOX_AXES_NOT_ORTHONORMAL), reserved != 0).
 *  On failure nothing changes. Threading: the system's. */
OPAL_API opal_result opal_particle_system_set_colliders(opal_particle_system system,
                                                        const opal_particle_collider* colliders, uint32_t count);

/* ---- stepping ---- */

/** Advances the system by dt seconds (see ONE SUBSTEP). dt = 0 changes nothing.
 *  Errors: INVALID_ARGUMENT (NULL or stale system, dt not finite or negative
 *  (PARTICLE_DT_NEGATIVE), dt needing more than OPAL_PARTICLE_MAX_SUBSTEPS substeps
 *  (PARTICLE_TOO_MANY_SUBSTEPS)). On failure nothing changes.
 *  Threading: the system's; uses thread_count threads (see LIFETIME AND THREADING). */
OPAL_API opal_result opal_particle_system_step(opal_particle_system system, float dt);

/** The air velocity (wind + turbulence) at `count` host points at the system's current time.
 *  points: float[3] per point, finite. out: receives float[3] per point (3 * count floats).
 *  Errors: INVALID_ARGUMENT (NULL or stale system, NULL points or out with count > 0, a NaN/inf
 *  point naming the element). Thread-safe for one system against other reads (it changes
 *  nothing), not against calls that change the system. */
OPAL_API opal_result opal_particle_system_sample_air_velocity(opal_particle_system system, const float* points,
                                                              uint32_t count, float* out);

/* ---- host access ---- */

/** Host particle values: one array per attribute (as in the view), each holding `count`
 *  values; NULL = the default (spawn) or unchanged (write). Values are checked before anything
 *  is written: positions, velocities and detail values finite; radius, extinction,
 *  temperature and age finite and >= 0; albedo in [0, 1]; lifetime >= 0 or +inf. */
typedef struct opal_particle_data {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_DATA; next must be NULL */
    const float* position_x;   /**< spawn default 0 */
    const float* position_y;   /**< spawn default 0 */
    const float* position_z;   /**< spawn default 0 */
    const float* velocity_x;   /**< spawn default 0 */
    const float* velocity_y;   /**< spawn default 0 */
    const float* velocity_z;   /**< spawn default 0 */
    const float* radius;       /**< spawn default 0 */
    const float* extinction;   /**< spawn default 0 */
    const float* albedo;       /**< spawn default 0 */
    const float* temperature;  /**< spawn default: the ambient temperature */
    const float* age;          /**< spawn default 0 */
    const float* lifetime;     /**< spawn default +inf (immortal) */
    const float* detail_u;     /**< spawn default 0 */
    const float* detail_v;     /**< spawn default 0 */
    const float* detail_phase; /**< spawn default 0 */
} opal_particle_data;

/** Appends `count` particles with the values of *data (NULL data: all defaults); their ids
 *  continue the system's spawn serial numbers and their emitter is OPAL_PARTICLE_EMITTER_HOST.
 *  first: optional; receives the index of the first new particle (the old count).
 *  Errors: INVALID_ARGUMENT naming the argument (NULL or stale system, data's header type or
 *  size, a chained struct, a bad value naming the array and element (NOT_FINITE,
 *  PARTICLE_RADIUS_NEGATIVE, PARTICLE_DENSITY_NEGATIVE, PARTICLE_ALBEDO_OUT_OF_RANGE,
 *  PARTICLE_TEMPERATURE_NEGATIVE, PARTICLE_AGE_NEGATIVE, PARTICLE_LIFETIME_NEGATIVE), count
 *  larger than the free capacity (capacity - count; PARTICLE_CAPACITY_EXCEEDED)). On failure
 *  nothing changes. Threading: the system's. */
OPAL_API opal_result opal_particle_system_spawn(opal_particle_system system, const opal_particle_data* data,
                                                uint32_t count, uint32_t* first);

/** Overwrites the attributes whose arrays are non-NULL for particles first .. first + count - 1
 *  (array element i goes to particle first + i). id and emitter are not writable.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL or stale system, NULL data, header type or
 *  size, a chained struct, a bad value (as opal_particle_system_spawn), first + count beyond the
 *  live count (COUNT_OUT_OF_RANGE)). On failure nothing changes. Threading: the system's. */
OPAL_API opal_result opal_particle_system_write(opal_particle_system system, uint32_t first, uint32_t count,
                                                const opal_particle_data* data);

/** Removes the particles at indices[0 .. count-1] (any order, each once), from the highest
 *  index down: each removed slot receives the current last particle (ORDER OF PARTICLES).
 *  Errors: INVALID_ARGUMENT naming the element (NULL or stale system, NULL indices with
 *  count > 0, an index >= the live count (COUNT_OUT_OF_RANGE), an index given twice
 *  (PARTICLE_KILL_INDEX_REPEATED)); count above the live count is refused before indices is
 *  read (COUNT_OUT_OF_RANGE). On failure nothing changes.
 *  Threading: the system's. */
OPAL_API opal_result opal_particle_system_kill(opal_particle_system system, const uint32_t* indices,
                                               uint32_t count);

/** The system's particles, read-only: an output struct whose header the caller sets
 *  (OPAL_STRUCTURE_TYPE_PARTICLE_VIEW, sizeof). The pointers stay valid, and the values
 *  unchanged, until the next call that changes the system (step, reset, spawn, write, kill,
 *  emit, destroy); entries 0 .. count-1 are the live particles. */
typedef struct opal_particle_view {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_VIEW (set by the caller) */
    uint32_t count;            /**< live particles */
    uint32_t capacity;         /**< the system's capacity */
    double time;               /**< system time in seconds (sum of the substeps taken) */
    uint64_t dropped;          /**< particles emitted without room since creation or reset */
    uint32_t kind;             /**< the system's opal_particle_kind (for opal_particle_draw_desc.kind) */
    uint32_t emitter_count;    /**< emitters added */
    const float* position_x;
    const float* position_y;
    const float* position_z;
    const float* velocity_x;
    const float* velocity_y;
    const float* velocity_z;
    const float* radius;
    const float* extinction;
    const float* albedo;
    const float* temperature;
    const float* age;
    const float* lifetime;
    const float* detail_u;
    const float* detail_v;
    const float* detail_phase;
    const uint32_t* id;
    const uint32_t* emitter;
} opal_particle_view;

/** Fills *view (see opal_particle_view). Errors: INVALID_ARGUMENT (NULL or stale system, NULL
 *  view, header type or size). Thread-safe for one system against other reads. */
OPAL_API opal_result opal_particle_system_get_view(opal_particle_system system, opal_particle_view* view);

/* ---- sorting ---- */

/** Writes the live particles' indices back to front: farthest first along the view's -Z, i.e.
 *  ascending view-space z = ((m[2] x + m[6] y) + m[10] z) + m[14] (float, m = view_matrix),
 *  equal depths in index order (a stable LSD radix sort). view_matrix: world -> view,
 *  column-major float[16], finite (only its third row is used); all zero = identity.
 *  order: receives view.count indices; order_capacity: its length.
 *  Errors: INVALID_ARGUMENT (NULL or stale system, NULL view_matrix, NULL order when particles
 *  are live, a NaN/inf matrix element, order_capacity < count (PARTICLE_OUTPUT_TOO_SMALL));
 *  OUT_OF_MEMORY (the first sort
 *  allocates 12 bytes per particle of capacity and 8 KiB per sort thread, kept until
 *  destruction).
 *  Threading: the system's (it uses the system's scratch memory; it changes no particle and
 *  leaves view pointers valid). */
OPAL_API opal_result opal_particle_system_sort_back_to_front(opal_particle_system system, const float* view_matrix,
                                                             uint32_t* order, uint32_t order_capacity);

/** Stable ascending order of float keys (LSD radix sort, the sort of
 *  opal_particle_system_sort_back_to_front): keys[order[0]] <= keys[order[1]] <= ..., equal keys
 *  (-0 equals +0) in index order, exactly as std::stable_sort by key. Infinities are allowed.
 *  keys: `count` floats (NULL allowed when count is 0). order: receives count indices;
 *  order_capacity: its length.
 *  Errors: INVALID_ARGUMENT (NULL keys or order with count > 0, a NaN key naming the element,
 *  order_capacity < count (PARTICLE_OUTPUT_TOO_SMALL)); OUT_OF_MEMORY. On failure order is
 *  untouched. Thread-safe, no
 *  context needed (its 12 bytes of scratch memory per key come from the C++ heap, not a
 *  context's callbacks); may start worker threads (SORTING), joined before it returns. */
OPAL_API opal_result opal_particle_sort_keys(const float* keys, uint32_t count, uint32_t* order,
                                             uint32_t order_capacity);

/* ---- explosion preset ----
 *
 * The set-up of the paper's explosion (Umenhoffer et al. 2006, section 5): three systems, each
 * its own layer for the renderer (composited dust, fire, smoke), of kind SCATTERING (dust,
 * smoke) or FIRE. The paper gives the counts,
 * albedos, densities and fire temperatures; the motion and timeline are ours. With s = scale
 * (world units per metre) and m = count_scale, counts are max(1, round(m * N)); lengths scale
 * by s, densities tau by 1 / s, times not at all; g = 9.81 s (world units s^-2), and B =
 * g / 293.15 K is the ideal-gas buoyancy (BUOYANCY). Ranges are uniform.
 *   t = 0      ignition: FIRE, N = 135, bursts from a ball of radius 0.4 s centred 0.5 s above
 *              the ground point: albedo 0, tau 1 / s, temperature 2500..3200 K, radius
 *              0.3..0.55 s, radial speed 2..5 s per second, lifetime 0.8..1.6 s. Dynamics: no
 *              gravity, drag 3, buoyancy 0.15 B, cooling time 0.9 s, extinction time 0.5 s,
 *              turbulence 1 s per second, growth 0.7 s per second: a fireball that expands,
 *              rises about 1.5 s in its first 0.75 s, cools, thins out (no black soot) and
 *              burns out by 1.6 s.
 *   t = 0.05   DUST, N = 16 large particles, bursts from a sphere shell of radius 0.5 s at the
 *              ground point, in a cone of 75 degrees about up: albedo 0.9, tau 0.4 / s, radius
 *              1.0..1.6 s, speed 1.5..3 s per second, lifetime 4..6 s, the ambient
 *              temperature. Dynamics: gravity 0.5 s per second^2 down, drag 1.2, no buoyancy,
 *              turbulence 0.8 s per second, growth 0.3 s per second: dust that swirls and
 *              settles.
 *   t = 0.25   rising smoke: SMOKE, N = 112, a RATE emitter of all its particles over one second
 *   ..1.25     from a ball of radius 0.7 s centred 1.2 s above the ground point, in a cone of
 *              35 degrees about up: albedo 0.2, tau 0.4 / s, temperature 600..900 K, radius
 *              0.5..0.8 s, speed 0.5..1.5 s per second, lifetime 4.5..6.5 s. Dynamics: no
 *              gravity, drag 1.5, buoyancy 0.3 B, cooling time 2.5 s, turbulence 0.6 s per
 *              second, growth 0.45 s per second: smoke whose centre rises about 6 s by t = 4 s.
 * Every system: ambient 293.15 K, turbulence of 2 octaves at 0.6 / s cells per world unit,
 * max_substep 1/60 s, capacity = its count, and one collider, the ground plane through
 * `position` with normal `up` (restitution 0.2, friction 0.3, particle centres). The systems
 * are ordinary systems: the host may change their dynamics, replace the colliders (its own
 * scene), move or re-fire their emitters, and must step and destroy each. */

/** Index of each system in opal_particle_explosion_create's output. */
typedef enum opal_particle_explosion_layer {
    OPAL_PARTICLE_EXPLOSION_DUST = 0,
    OPAL_PARTICLE_EXPLOSION_FIRE = 1,
    OPAL_PARTICLE_EXPLOSION_SMOKE = 2,
    OPAL_PARTICLE_EXPLOSION_LAYER_COUNT = 3,
    OPAL_PARTICLE_EXPLOSION_LAYER_MAX_ENUM = 0x7FFFFFFF
} opal_particle_explosion_layer;

typedef struct opal_particle_explosion_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_EXPLOSION_DESC; next must be NULL */
    float position[3];         /**< the ground point under the explosion, world units, finite */
    float scale;               /**< world units per metre, finite, >= 0; 0 = 1 */
    float up[3];               /**< finite; all zero = +Y; normalised here */
    float count_scale;         /**< multiplier of the paper's counts, finite, >= 0, at most 10000; 0 = 1 */
    uint64_t seed;             /**< the three systems use seed, seed + 1, seed + 2 */
    uint32_t thread_count;     /**< as opal_particle_system_desc.thread_count */
    uint32_t reserved;         /**< must be 0 */
} opal_particle_explosion_desc;

/** Writes the header and defaults (position 0, scale 1, up +Y, count_scale 1, seed 0,
 *  thread_count 0). Errors: INVALID_ARGUMENT for NULL. Thread-safe. */
OPAL_API opal_result opal_particle_explosion_desc_defaults(opal_particle_explosion_desc* desc);
/** What opal_particle_explosion_desc_defaults(desc) calls: size is sizeof(opal_particle_explosion_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_explosion_desc_defaults_sized(opal_particle_explosion_desc* desc, uint32_t size);
#define opal_particle_explosion_desc_defaults(desc) opal_particle_explosion_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_explosion_desc))

/** Creates the three systems of the explosion preset at time 0 (nothing emitted yet: the first
 *  step ignites). out: receives OPAL_PARTICLE_EXPLOSION_LAYER_COUNT handles, indexed by
 *  opal_particle_explosion_layer; out_count: its length (>= 3). On failure every out[i] is NULL
 *  and no system is left.
 *  Errors: INVALID_ARGUMENT naming the argument (NULL or stale context, NULL desc or out,
 *  out_count < 3 (PARTICLE_OUTPUT_TOO_SMALL), header type or size, a chained struct, NaN/inf,
 *  a negative scale (PARTICLE_EXPLOSION_SCALE_NEGATIVE), count_scale outside [0, 10000]
 *  (PARTICLE_EXPLOSION_COUNT_SCALE_OUT_OF_RANGE), an up too short to normalise
 *  (PARTICLE_DIRECTION_TOO_SHORT), reserved != 0); OUT_OF_MEMORY. Threading: the context's. */
OPAL_API opal_result opal_particle_explosion_create(opal_context context, const opal_particle_explosion_desc* desc,
                                                    opal_particle_system* out, uint32_t out_count);

/* ==== end of SIMULATION ===================================================================== */



/* ==== RENDERING ============================================================================= */

/*
 * Drawing particle batches on a backend. An opal_particle_renderer belongs to one backend (it
 * counts among the backend's live objects: destroy it before the backend). Each opal_particle_renderer_render draws ONE batch of
 * particles, given as structure-of-arrays in WORLD space with the field names of the
 * simulation's particle view (position_x/y/z, radius, extinction, albedo, temperature, count),
 * into the host's colour target of the frame. Threading as opal.h: externally synchronised per
 * backend. Every argument is checked before anything is created or recorded, so a failing
 * call leaves the renderer, the backend and the host's targets as they were.
 *
 * WHAT ONE RENDER DOES
 *   1. Transforms the centres to view space (frame->view) and sorts the particles back to
 *      front by view depth -z_view, largest first, equal depths in array order (the
 *      simulation's stable radix sort, on the CPU each render).
 *   2. Uploads them in command order (update_buffer), so several renders in one frame each
 *      see their own particles.
 *   3. Samples the host's DEPTH target (never attaches it; it may be absent: no geometry) and
 *      linearises it in the shader with the frame's conventions (GL or Vulkan clip range,
 *      reversed Z, infinite far: through the inverse projection, as
 *      opal_particle_depth_linearize). The Vulkan depth image must be sampleable
 *      (VK_IMAGE_USAGE_SAMPLED_BIT) and is left in the frame's layout_after.
 *   4. Draws one quad per particle with the depth test OFF and blends into the host's colour
 *      target at full resolution (resolution_divisor 0 or 1; see REDUCED RESOLUTION for 2
 *      and 4) with premultiplied "over": dst.rgb = src.rgb + (1 - a) dst.rgb,
 *      dst.a = a + (1 - a) dst.a. The result equals opal_particle_render_reference
 *      (opal_particles_reference.h) composited over the target (the OPTICS section's model,
 *      PAPER or PERSPECTIVE rays, near plane f = the frame's near plane, Zs = the host's
 *      linearised depth).
 *
 * BILLBOARD MODES (opal_particle_billboard_mode)
 *   SPHERICAL              the paper's fragment algorithm: the chord of the ray inside the
 *                          sphere clipped by the host depth and the near plane, s clamped to
 *                          >= 0, the quad at depth z_p + r (RAY MODELS: PAPER). No popping at
 *                          the near plane, no hard edge at intersecting geometry.
 *   SPHERICAL_PERSPECTIVE  the same on the true pixel ray (RAY MODELS: PERSPECTIVE); the quad
 *                          is the silhouette's bounding rectangle, or the whole view when the
 *                          eye is inside or beside the sphere.
 *   PLANAR                 the classic camera-facing quad at the centre's depth z_p, hidden
 *                          where the host's depth is in front of it and clipped with the near
 *                          plane. alpha is the unclipped centre-chord profile (SPHERICAL's
 *                          value when nothing clips), so the two differ only where clipping
 *                          happens: kept for comparison (it pops and shows hard edges).
 *   SOFT                   PLANAR with a depth fade ("soft particles"): alpha times
 *                          clamp((Zs - z_p) / soft_distance, 0, 1).
 *
 * KINDS (opal_particle_kind)
 *   SCATTERING  smoke and dust: src = alpha a C with C = E p(mu, g) + L_ambient (SHADING: one
 *               directional light, the phase function evaluated analytically per pixel).
 *   FIRE        emission only (albedo 0): src = alpha emission_scale BBRad(T), BBRad the
 *               renderer's black-body table (opal_particle_blackbody_table with the
 *               renderer desc's range and scale, OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS texels)
 *               read with linear interpolation at u(T) (its LAYOUT), clamped to the range.
 *   HEAT        nothing visible: writes the heat target only (HEAT SHIMMER); albedo and
 *               temperature are ignored (may be NULL).
 *
 * REDUCED RESOLUTION (opal_particle_draw_desc.resolution_divisor k = 2 or 4)
 *   Three passes replace step 4, on targets the renderer owns (created on first use for each
 *   size, kept until the renderer is destroyed, counted in opal_backend_get_memory_usage as
 *   every RHI texture): one R32F "block depth" target and one RGBA16F particle target, each
 *   ceil(viewport width / k) x ceil(viewport height / k) texels (12 bytes a texel).
 *   a. Downsample: each block of k x k host pixels is linearised (as step 3) and its MIN (the
 *      nearest) view depth is written (no host depth: "no geometry").
 *   b. The particles are drawn into the RGBA16F target cleared to 0 with the same blending,
 *      one ray per block (through the block's centre), the chord clipped at the block's
 *      NEAREST depth (min). Nearest, not farthest: the low-resolution layer then never
 *      holds medium that any full-resolution pixel of the block sees as occluded, so nothing
 *      bleeds onto near geometry; the error is medium missing behind the nearest surface for
 *      the far pixels of blocks that straddle a depth edge, which step c hides.
 *   c. Composite into the host's colour target, premultiplied "over" as step 4: a pixel of
 *      linear depth d takes the bilinear weights of its 4 nearest block texels, dropping the
 *      blocks whose min lies behind d (a relative tolerance of 1e-4; its own block is always
 *      kept: d >= its min), each scaled by 1 / (1 + x^2), x = (d - min) / (0.02 d), so that a
 *      block clipped far in front of d (one straddling an edge) yields to its neighbours. With
 *      no weight left (a clamped border), the block whose min is nearest to d.
 *   k = 1 (or 0) is exactly the full-resolution path.
 *
 * DETAIL VOLUME (the paper's section 4: "perturbation" textures)
 *   Every renderer holds one detail volume: a 3D texture of RGBA16F texels, read with
 *   trilinear filtering and REPEAT wrapping on all three axes, so it loops in space and in
 *   time. Its channels are
 *     R  v, the detail value (1 is neutral),
 *     G  the heat offset's x component, B its y component (HEAT SHIMMER).
 *   At creation it is PROCEDURAL (OPAL_PARTICLE_DETAIL_PROCEDURAL_WIDTH x _HEIGHT x _DEPTH,
 *   seed 0): each channel is the sum of three octaves of periodic gradient noise (4, 8 and 16
 *   lattice cells across the width and the height, 2, 4 and 8 along the depth, at most one per
 *   texel; amplitudes 1, 1/2, 1/4), whose mean is then subtracted and which is scaled to a
 *   largest magnitude of 1; R is
 *   then 1 + 0.75 n (in [0.25, 1.75]), G and B are n (in [-1, 1]), each from its own seed.
 *   opal_particle_renderer_set_detail_volume replaces it with the host's data (a 3D texture's
 *   slices or a flipbook of video frames) or with a procedural volume of another size or seed;
 *   opal_particle_renderer_set_detail_texture makes it sample a 3D texture of the host's own
 *   GPU (a GL texture, or a Vulkan image and view) in the same way, where a channel the
 *   texture lacks reads 0 (an R-only texture: G = B = 0, no heat offset; unlike a 1-channel
 *   upload, whose heat channels are procedural noise).
 *   Texture coordinates of a fragment of particle i (centre P, radius r):
 *     x, y  (Q.xy - P.xy) / (2 r): Q is the point of the quad's plane on the pixel ray in
 *           SPHERICAL, PLANAR and SOFT, and the ray's closest point to P in
 *           SPHERICAL_PERSPECTIVE; both lie in [-1/2, 1/2] inside the disc;
 *     uvw = (fract(37 phase_i) + detail_size x, fract(61 phase_i) + detail_size y,
 *            fract(detail_time) + phase_i),
 *   phase_i = detail_phase[i] (0 when detail_phase is NULL): each particle reads its own
 *   sub-rectangle of the volume, at its own time offset (the paper's randomly placed sub-
 *   rectangle of the video). w is in loops: the depth axis of the volume is one loop, and
 *   detail_time and detail_time + 1 give the same picture bit for bit (the CPU reduces
 *   detail_time exactly, in double precision, to [0, 8) loops, and the shader takes its fract,
 *   so a large time loses no precision).
 *   With detail_mode = VOLUME the fragment uses v (the paper leaves the operator open; ours):
 *     every kind  tau' = tau (1 + w (v - 1)), w = detail_opacity in [0, 1], so the rim fade and
 *                 the clipping stay continuous and alpha stays in [0, 1];
 *     FIRE        T' = T_i + detail_temperature (v - 1) before the black-body lookup: with
 *                 T_i = T0 + T1 and detail_temperature = T1 this is the paper's T0 + T1 v.
 *   A volume of constant v = 1 (or w = 0 and detail_temperature = 0) gives the unperturbed
 *   billboard: exactly the same arithmetic, drawn with the renderer's detail shader variant,
 *   whose rounding may differ from the plain one's by an ulp.
 *
 * HEAT SHIMMER (the paper's section 6, after Nguyen)
 *   A FIRE batch with heat_weight h > 0, and every HEAT batch (h: 0 = 1), also writes a heat
 *   layer into a screen-space RGBA16F heat target the renderer owns (MRT with the fire pass;
 *   HEAT batches write only it, nothing visible): with the same alpha as the colour, the
 *   fragment writes (alpha h G, alpha h B, 0, alpha) blended premultiplied "over", G and B the
 *   detail volume's heat channels at the fragment's uvw (whatever detail_mode is). The heat
 *   target has the size of the particle pass: the host colour target's at full resolution
 *   (an attachment beside it), or ceil(width / k) x ceil(height / k) of the viewport with
 *   resolution_divisor k. It is cleared by the first heat-writing render after the renderer's
 *   creation or after the last shimmer, and accumulates every heat-writing render until then;
 *   all of them must use the same viewport, divisor and target size (INVALID_STATE otherwise).
 *   opal_particle_renderer_apply_heat_shimmer then distorts the host's colour target: with H(p)
 *   the heat at the pixel centre p (bilinear at reduced size) and C the colour target as it
 *   was before the call, every pixel p of the viewport becomes
 *       C(p + strength H(p)),
 *   in framebuffer texel coordinates (those of gl_FragCoord; GL's rows count upwards from
 *   the bottom, Vulkan's downwards from the top), read with bilinear interpolation between
 *   texel centres and clamped to the viewport's texels. A pixel whose offset is exactly zero
 *   is not written (it keeps its value bit for bit), and an integer offset (du, dv) moves the
 *   picture by exactly that many texels. The heat is then consumed. Recommended order (the
 *   paper's composition, ours): dust, fire (writing heat), the shimmer, smoke: the shimmer
 *   distorts what lies behind the hot gas, and smoke in front of it stays sharp.
 *
 * DENSITY PROFILES: all three of the OPTICS section, LINEAR integrated exactly in the shader.
 *
 * The phase function is evaluated in closed form per pixel (the paper used a lookup
 * texture; opal_particle_phase_table gives hosts that table).
 */

/** Largest opal_particle_renderer_desc.max_particles (and default). */
#define OPAL_PARTICLE_RENDER_MAX_PARTICLES 65536u
/** Texels of the renderer's black-body table. */
#define OPAL_PARTICLE_RENDER_BLACKBODY_TEXELS 1024u

typedef struct opal_particle_renderer_t* opal_particle_renderer;

typedef enum opal_particle_kind {
    OPAL_PARTICLE_KIND_SCATTERING = 0, /**< smoke and dust: lit by the light and ambient */
    OPAL_PARTICLE_KIND_FIRE = 1,       /**< black-body emission, albedo 0 */
    /** Invisible hot gas: writes only the heat target (HEAT SHIMMER), not the colour target. */
    OPAL_PARTICLE_KIND_HEAT = 2,
    OPAL_PARTICLE_KIND_MAX_ENUM = 0x7FFFFFFF
} opal_particle_kind;

typedef enum opal_particle_billboard_mode {
    OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL = 0,             /**< the paper's algorithm (PAPER rays) */
    OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE = 1, /**< the true pixel ray */
    OPAL_PARTICLE_BILLBOARD_MODE_PLANAR = 2,                /**< classic quad at z_p (comparison) */
    OPAL_PARTICLE_BILLBOARD_MODE_SOFT = 3,                  /**< PLANAR with a depth fade */
    OPAL_PARTICLE_BILLBOARD_MODE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_billboard_mode;

/** A renderer. A desc that is zero apart from its header is valid: 65536 particles, a
 *  black-body table over 1000..3500 K with the MAX_CHANNEL scale. */
typedef struct opal_particle_renderer_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC; next must be NULL */
    /** Most particles one render draws, 1..OPAL_PARTICLE_RENDER_MAX_PARTICLES; 0 = the maximum.
     *  The GPU buffer (64 bytes a particle) is made at creation. */
    uint32_t max_particles;
    uint32_t blackbody_scale;    /**< opal_particle_blackbody_scale */
    /** The fire table's temperature range in kelvin (opal_particle_blackbody_table_desc's
     *  rules); both 0 = 1000..3500 K. */
    float min_temperature;
    float max_temperature;
    /** RELATIVE_LUMINANCE only (as opal_particle_blackbody_table_desc); 0 = max_temperature. */
    float reference_temperature;
    uint32_t reserved;           /**< must be 0 */
} opal_particle_renderer_desc;

/** One batch. Arrays hold `count` floats each, element i of every array is particle i. A desc
 *  that is zero apart from its header, count and the arrays draws SCATTERING particles in
 *  SPHERICAL mode, RIM_FADE density, Henyey-Greenstein g = 0, no light and no ambient (they
 *  only darken). */
typedef struct opal_particle_draw_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_DRAW_DESC; next must be NULL */
    uint32_t count;            /**< particles, 0..the renderer's max_particles (0 draws nothing) */
    uint32_t kind;             /**< opal_particle_kind */
    uint32_t billboard_mode;   /**< opal_particle_billboard_mode */
    uint32_t density_profile;  /**< opal_particle_density_profile */
    uint32_t phase_function;   /**< opal_particle_phase_function (SCATTERING) */
    float phase_g;             /**< g, in (-1, 1) */
    const float* position_x;   /**< world-space centres, finite; required when count > 0 */
    const float* position_y;
    const float* position_z;
    const float* radius;       /**< r, finite, > 0; required */
    const float* extinction;   /**< tau per world unit, finite, >= 0; required */
    /** a in [0, 1]; required for SCATTERING, ignored (may be NULL) for FIRE. */
    const float* albedo;
    /** Kelvin, finite; required for FIRE, ignored (may be NULL) for SCATTERING. Values outside
     *  the renderer's table range read its end texels. */
    const float* temperature;
    /** Direction towards the light in WORLD space, finite; normalised here. May be zero only
     *  when light_irradiance is zero. */
    float light_direction[3];
    float light_irradiance[3];  /**< E, linear RGB, finite, >= 0 */
    float ambient_radiance[3];  /**< L_ambient, linear RGB, finite, >= 0 */
    /** FIRE: Le = emission_scale BBRad(T); finite, >= 0 (0 = 1). */
    float emission_scale;
    /** SOFT: fade distance in world units, finite, >= 0 (0 = each particle's radius). */
    float soft_distance;
    uint32_t reserved;          /**< must be 0 */
    /** Appended (a desc whose header.size ends before this field draws at full resolution).
     *  The particles' resolution divisor: 0 or 1 = full resolution, straight into the host's
     *  colour target; 2 or 4 = off-screen at ceil(width / k) x ceil(height / k) of the
     *  viewport, then composited with a depth-aware upsample (see REDUCED RESOLUTION). */
    uint32_t resolution_divisor;
    uint32_t reserved2;         /**< must be 0 */
    /* Appended (a desc whose header.size ends before detail_mode draws without detail and
     * heat): see DETAIL VOLUME and HEAT SHIMMER. */
    uint32_t detail_mode;       /**< opal_particle_detail_mode */
    /** w: weight of the detail value on the density, in [0, 1] (VOLUME only). */
    float detail_opacity;
    /** FIRE, VOLUME only: kelvin per unit of (v - 1), finite (may be negative). */
    float detail_temperature;
    /** The animation time in loops of the volume's depth axis, finite (only its fraction
     *  counts). */
    float detail_time;
    /** Side of a particle's sub-rectangle in texture widths, finite, >= 0; 0 = 0.5. */
    float detail_size;
    /** Heat written per unit of the volume's heat channels (HEAT SHIMMER), finite, >= 0.
     *  FIRE: 0 writes no heat; HEAT: 0 = 1; SCATTERING: must be 0. */
    float heat_weight;
    /** Per particle time offset in loops (the simulation view's detail_phase), finite;
     *  optional (NULL: 0 for every particle). Read whenever the volume is (VOLUME or heat). */
    const float* detail_phase;
} opal_particle_draw_desc;

typedef enum opal_particle_detail_mode {
    OPAL_PARTICLE_DETAIL_MODE_NONE = 0,   /**< unperturbed billboards */
    OPAL_PARTICLE_DETAIL_MODE_VOLUME = 1, /**< perturbed by the renderer's detail volume */
    OPAL_PARTICLE_DETAIL_MODE_MAX_ENUM = 0x7FFFFFFF
} opal_particle_detail_mode;

/** The procedural detail volume's size at creation. */
#define OPAL_PARTICLE_DETAIL_PROCEDURAL_WIDTH 64u
#define OPAL_PARTICLE_DETAIL_PROCEDURAL_HEIGHT 64u
#define OPAL_PARTICLE_DETAIL_PROCEDURAL_DEPTH 32u
/** Largest width, height and depth of a detail volume. */
#define OPAL_PARTICLE_DETAIL_MAX_SIZE 256u

/** A detail volume (DETAIL VOLUME). A desc that is zero apart from its header is the
 *  procedural volume of creation. */
typedef struct opal_particle_detail_volume_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_VOLUME_DESC; next must be NULL */
    /** Texels per frame across and down, and frames (the loop): each 1..OPAL_PARTICLE_DETAIL_MAX_SIZE;
     *  all three 0 = the procedural size. The texture is width x height x depth. */
    uint32_t width;
    uint32_t height;
    uint32_t depth;
    /** Floats per texel of `texels`: 1 (v only; the heat channels are then the procedural
     *  noise of this size and seed) or 3 (v, heat x, heat y). Ignored when texels is NULL. */
    uint32_t channels;
    /** Layout of `texels`. 0: `depth` slices one after another, each `height` rows of `width`
     *  texels (a 3D texture's order). > 0: a FLIPBOOK, one 2D image of frames_x frames across
     *  and ceil(depth / frames_x) down, each frame width x height, frame k at column
     *  k % frames_x and row k / frames_x, rows of frames_x * width texels top to bottom as the
     *  frames' rows (a video's frames in an atlas); frames_x <= depth. */
    uint32_t frames_x;
    /** Floats readable at `texels`: at least width x height x channels x depth (slices) or
     *  x frames_x x ceil(depth / frames_x) (flipbook). */
    uint32_t value_count;
    /** The host's values, finite; v >= 0; all of magnitude <= 65504 (half-float range); read
     *  during the call only. NULL: a procedural volume of this size from `seed`. */
    const float* texels;
    uint64_t seed;             /**< procedural noise seed (v uses seed, heat x seed + 1, heat y seed + 2) */
} opal_particle_detail_volume_desc;

/** Writes the header and the defaults (all other fields zero) into *desc.
 *  Errors: INVALID_ARGUMENT (desc NULL). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_detail_volume_desc_defaults(opal_particle_detail_volume_desc* desc);
/** What opal_particle_detail_volume_desc_defaults(desc) calls: size is sizeof(opal_particle_detail_volume_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_detail_volume_desc_defaults_sized(opal_particle_detail_volume_desc* desc, uint32_t size);
#define opal_particle_detail_volume_desc_defaults(desc) opal_particle_detail_volume_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_detail_volume_desc))

/** The shimmer composite (HEAT SHIMMER). */
typedef struct opal_particle_heat_shimmer_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_HEAT_SHIMMER_DESC; next must be NULL */
    /** Texels of displacement per unit of heat, finite, >= 0. */
    float strength;
    uint32_t reserved;         /**< must be 0 */
} opal_particle_heat_shimmer_desc;

/** Writes the header and the defaults (strength 4 texels) into *desc.
 *  Errors: INVALID_ARGUMENT (desc NULL). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_heat_shimmer_desc_defaults(opal_particle_heat_shimmer_desc* desc);
/** What opal_particle_heat_shimmer_desc_defaults(desc) calls: size is sizeof(opal_particle_heat_shimmer_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_heat_shimmer_desc_defaults_sized(opal_particle_heat_shimmer_desc* desc, uint32_t size);
#define opal_particle_heat_shimmer_desc_defaults(desc) opal_particle_heat_shimmer_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_heat_shimmer_desc))

/** Writes the header and the defaults (all other fields zero) into *desc.
 *  Errors: INVALID_ARGUMENT (desc NULL). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_draw_desc_defaults(opal_particle_draw_desc* desc);
/** What opal_particle_draw_desc_defaults(desc) calls: size is sizeof(opal_particle_draw_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_draw_desc_defaults_sized(opal_particle_draw_desc* desc, uint32_t size);
#define opal_particle_draw_desc_defaults(desc) opal_particle_draw_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_draw_desc))

/** Creates a renderer on `backend` (its black-body table and particle buffer; BLOCKING on
 *  Vulkan, like every creation with initial data).
 *  backend: a live GL, Vulkan or null backend. desc: required. out: required, NULL on failure.
 *  Errors: INVALID_ARGUMENT (NULL, a stale handle, header type/size, a chained struct, an
 *  enum, max_particles (PARTICLE_MAX_PARTICLES_OUT_OF_RANGE), reserved; the black-body table
 *  with the ids of opal_particle_blackbody_table: PARTICLE_TEMPERATURE_OUT_OF_RANGE,
 *  PARTICLE_TEMPERATURE_RANGE_INVERTED, PARTICLE_REFERENCE_TEMPERATURE_UNUSED), OUT_OF_MEMORY,
 *  backend errors. */
OPAL_API opal_result opal_particle_renderer_create(opal_backend backend, const opal_particle_renderer_desc* desc,
                                                   opal_particle_renderer* out);

/** Destroys a renderer (on Vulkan the GPU must be done with the frames that used it).
 *  Errors: INVALID_ARGUMENT (NULL, not a live renderer). */
OPAL_API opal_result opal_particle_renderer_destroy(opal_particle_renderer renderer);

/** Draws one batch into the frame's host colour target (see WHAT ONE RENDER DOES).
 *  renderer: live. frame: an opal_frame_desc with the backend's targets chained (the depth
 *  target, when present, is sampled). desc: required, every array element checked.
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, headers, chained structs, enums, the frame,
 *  reserved, reserved2, a required array NULL, a non-finite value; count over max_particles
 *  (PARTICLE_BATCH_TOO_LARGE); phase_g (PARTICLE_PHASE_G_OUT_OF_RANGE); a negative light
 *  (PARTICLE_LIGHT_NEGATIVE), a non-zero irradiance with a zero light direction
 *  (PARTICLE_LIGHT_DIRECTION_ZERO); a negative emission_scale (PARTICLE_EMISSION_NEGATIVE),
 *  soft_distance (PARTICLE_SOFT_DISTANCE_NEGATIVE), detail_size (PARTICLE_DETAIL_SIZE_NEGATIVE)
 *  or heat_weight (PARTICLE_HEAT_WEIGHT_NEGATIVE); a heat_weight in a SCATTERING batch
 *  (PARTICLE_HEAT_WEIGHT_NOT_ZERO); detail_opacity outside [0, 1]
 *  (PARTICLE_DETAIL_OPACITY_OUT_OF_RANGE); resolution_divisor not 0, 1, 2 or 4
 *  (PARTICLE_RESOLUTION_DIVISOR_INVALID); an array element, named with its index, e.g.
 *  "desc->radius[3]": a radius not > 0 (PARTICLE_RADIUS_NOT_POSITIVE), a negative extinction
 *  (PARTICLE_DENSITY_NEGATIVE), an albedo outside [0, 1] (PARTICLE_ALBEDO_OUT_OF_RANGE), a
 *  magnitude above 3e38 (PARTICLE_VALUE_TOO_LARGE)), INVALID_STATE (the backend is inside
 *  another frame; heat of another viewport, divisor or target size pending
 *  (PARTICLE_HEAT_TARGET_MISMATCH, HEAT SHIMMER); GL: the host's detail texture of
 *  opal_particle_renderer_set_detail_texture is gone or changed and this render reads it),
 *  OUT_OF_MEMORY (also the reduced-resolution targets on first use of a size), backend
 *  errors. */
OPAL_API opal_result opal_particle_renderer_render(opal_particle_renderer renderer, const opal_frame_desc* frame,
                                                   const opal_particle_draw_desc* desc);

/** Replaces the renderer's detail volume (DETAIL VOLUME): the host's slices or flipbook, or a
 *  procedural volume of the desc's size and seed. The new volume is made and filled before the
 *  old one is released (BLOCKING on Vulkan: an upload), so on any failure the old one stays.
 *  Renders recorded before the call used the old volume (Vulkan: the GPU must be done with
 *  them, as for opal_particle_renderer_destroy).
 *  renderer: live. desc: required.
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, header type/size, a chained struct, a size
 *  out of range (PARTICLE_DETAIL_VOLUME_SIZE_OUT_OF_RANGE), channels not 1 or 3
 *  (PARTICLE_DETAIL_CHANNELS_INVALID), frames_x > depth (PARTICLE_DETAIL_FRAMES_X_TOO_LARGE),
 *  value_count too small (PARTICLE_DETAIL_VALUE_COUNT_TOO_SMALL), a texel named with its index,
 *  e.g. "desc->texels[17]": NaN (NOT_FINITE), beyond +/-65504 (PARTICLE_DETAIL_TEXEL_OUT_OF_RANGE)
 *  or a negative v (PARTICLE_DETAIL_VALUE_NEGATIVE)), INVALID_STATE (the backend is inside a
 *  frame: PARTICLE_DETAIL_SET_IN_FRAME), OUT_OF_MEMORY, backend errors. Threading: externally
 *  synchronised per backend. */
OPAL_API opal_result opal_particle_renderer_set_detail_volume(opal_particle_renderer renderer,
                                                              const opal_particle_detail_volume_desc* desc);

/** The host's own GPU 3D texture as the detail volume (opal_particle_renderer_set_detail_texture).
 *  Give it as `texture`, an opal_host_texture of type OPAL_HOST_TEXTURE_TYPE_3D with the
 *  backend's opal_gl_texture or opal_vulkan_texture chained (opal.h, host resources), and leave
 *  every other field 0. The older form, still accepted when `texture` is NULL: fill the fields
 *  of the renderer's backend below and leave the others 0. */
typedef struct opal_particle_detail_texture_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_DETAIL_TEXTURE_DESC; next must be NULL */
    /** GL: the name of a GL_TEXTURE_3D texture of the backend's context (or its share group).
     *  Vulkan: must be 0. Null: this or vk_image must be non-zero (nothing is read). */
    uint64_t gl_texture;
    /** Vulkan: the VkImage (as a 64-bit handle) of a VK_IMAGE_TYPE_3D image of the backend's
     *  VkDevice with VK_IMAGE_USAGE_SAMPLED_BIT, optimal tiling, one sample. GL: must be 0. */
    uint64_t vk_image;
    /** Vulkan: a VkImageView of vk_image, VK_IMAGE_VIEW_TYPE_3D, colour aspect; its mips and
     *  component swizzle are what is sampled. Required on Vulkan; GL: must be 0. */
    uint64_t vk_image_view;
    /** Vulkan: the view's VkFormat, a single-plane format of Vulkan 1.3 this device can sample
     *  with linear filtering in optimal tiling (no integer, depth, stencil or multi-planar
     *  formats). GL: must be 0. */
    int32_t vk_format;
    /** Vulkan: the VkImageLayout the image is in whenever GPU work recorded by the renders
     *  that use it runs: VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL or VK_IMAGE_LAYOUT_GENERAL.
     *  GL: must be 0. */
    int32_t vk_layout;
    /** Size of level 0 in texels. Vulkan and null: required, each > 0 (Opal cannot query a
     *  VkImage; Vulkan: at most maxImageDimension3D). GL: 0 = as GL reports it, else each
     *  must equal it (a check of the host's expectation). */
    uint32_t width;
    uint32_t height;
    uint32_t depth;
    uint32_t reserved; /**< must be 0 */
    /** The host's texture as a host resource, or NULL for the fields above. Added in 0.2. */
    const opal_host_texture* texture;
} opal_particle_detail_texture_desc;

/** Writes the header and the defaults (all other fields zero) into *desc.
 *  Errors: INVALID_ARGUMENT (desc NULL). Thread-safe, no context needed. */
OPAL_API opal_result opal_particle_detail_texture_desc_defaults(opal_particle_detail_texture_desc* desc);
/** What opal_particle_detail_texture_desc_defaults(desc) calls: size is sizeof(opal_particle_detail_texture_desc) as the caller compiled it (see STRUCT
 *  CONVENTIONS in opal.h). */
OPAL_API opal_result opal_particle_detail_texture_desc_defaults_sized(opal_particle_detail_texture_desc* desc, uint32_t size);
#define opal_particle_detail_texture_desc_defaults(desc) opal_particle_detail_texture_desc_defaults_sized((desc), (uint32_t)sizeof(opal_particle_detail_texture_desc))

/** Makes the renderer sample the host's own 3D texture as its detail volume (DETAIL VOLUME)
 *  from now on, until opal_particle_renderer_set_detail_volume or another call of this one
 *  replaces it. Nothing is copied: renders read the host's texels as they are when the GPU
 *  runs them, with the renderer's trilinear REPEAT sampler (mip filter nearest: give the
 *  texture one level to read level 0 exactly). R is v, G and B the heat offset; a channel
 *  the format lacks reads 0 (alpha 1), as GL and Vulkan sample it: an R-only texture gives no
 *  heat offset. Unorm formats read [0, 1], snorm [-1, 1], sRGB ones are decoded; the texture's
 *  own swizzle (GL texture parameters, the Vulkan view's components) applies. Opal cannot
 *  check the values: v should be finite and >= 0 (otherwise the picture, not the call, is
 *  undefined). An RGBA16F texture of the texels a CPU volume holds (v, heat x, heat y, 1)
 *  renders the same picture bit for bit; RGBA32F ones holding the same values within 1e-3
 *  (the particle_host_texture CTS; bit for bit on Mesa).
 *
 *  Ownership and lifetime: the texture stays the host's; Opal never writes, transitions,
 *  reads back or frees it and does not count it in the memory usage. The host keeps it
 *  alive, of the same size and format, while renders may use it: until it is replaced or
 *  the renderer destroyed, and on Vulkan until the GPU is done with the frames that used it
 *  (as for opal_particle_renderer_destroy). The host orders its own writes to the texture
 *  before the renders that read it (GL: implicit on the same context; Vulkan: with its own
 *  barriers, Opal records none).
 *  GL re-checks at every render that reads the volume (VOLUME detail, heat, the LINEAR
 *  profile: the renderer's detail shader variants) that the name is still a GL_TEXTURE_3D
 *  texture of the imported size and internal format that can be sampled: otherwise
 *  opal_particle_renderer_render returns INVALID_STATE (OPAL_MESSAGE_INVALID_HANDLE, naming
 *  the texture) before it draws anything, the frame stays untouched, and so does every later
 *  such render until the volume is replaced. Plain renders go on drawing. Vulkan
 *  cannot check: destroying the image or view, or leaving the image in another layout, while
 *  renders use it is undefined behaviour, as for the host's own draws.
 *
 *  Checks here. GL: the name is a texture (glIsTexture) of target GL_TEXTURE_3D; level 0 has
 *  a non-zero size (equal to width/height/depth where given) and a normalised or float
 *  colour internal format (e.g. GL_R8, GL_RGBA8, GL_R16F, GL_RGBA16F, GL_R32F, GL_RGBA32F,
 *  GL_R11F_G11F_B10F, GL_SRGB8_ALPHA8); GL_TEXTURE_BASE_LEVEL is 0; the texture is mipmap
 *  complete (immutable storage from glTextureStorage3D, or GL_TEXTURE_MAX_LEVEL 0, or every
 *  level defined). Vulkan: the fields as documented above and the format's features (Opal
 *  cannot see the image or the view). Null: a handle and the size.
 *  On any failure the previous detail volume stays. Renders recorded before the call used
 *  the previous one (Vulkan: the GPU must be done with them, as for
 *  opal_particle_renderer_set_detail_volume).
 *  renderer: live. desc: required.
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, header type/size, a chained struct,
 *  reserved; `texture` given with another field (PARTICLE_DETAIL_TEXTURE_AMBIGUOUS); a field
 *  of the other backend set (WRONG_BACKEND, e.g.
 *  "desc->vk_image_view must be 0 on a GL backend"); a required handle 0 (NULL_ARGUMENT); a
 *  size of 0 (ZERO_SIZE) or beyond the device's limit; Vulkan: vk_layout not one of the two,
 *  vk_format VK_FORMAT_UNDEFINED (PARTICLE_DETAIL_TEXTURE_FORMAT_UNDEFINED) or not a
 *  single-plane VkFormat (ENUM_OUT_OF_RANGE); GL: a name that is not a
 *  texture (INVALID_HANDLE), a target other than GL_TEXTURE_3D or a size other than the
 *  given one (TARGET_MISMATCH), a base level other than 0 (HOST_TEXTURE_BASE_LEVEL) or a
 *  mutable texture that is not mipmap complete (HOST_TEXTURE_INCOMPLETE)), UNSUPPORTED (OPAL_MESSAGE_UNSUPPORTED_FORMAT: a format
 *  Opal cannot sample as float with linear filtering, e.g. GL_R32UI, VK_FORMAT_R32_UINT,
 *  depth or stencil formats), INVALID_STATE (the backend is inside a frame:
 *  PARTICLE_DETAIL_SET_IN_FRAME), OUT_OF_MEMORY.
 *  Threading: externally synchronised per backend; on GL the backend's context must be
 *  current, as for every call (the texture may come from its share group). */
OPAL_API opal_result opal_particle_renderer_set_detail_texture(opal_particle_renderer renderer,
                                                               const opal_particle_detail_texture_desc* desc);

/** Distorts the frame's host colour target by the heat written since the last shimmer (HEAT
 *  SHIMMER) and consumes that heat. Without heat written it records nothing and returns
 *  OPAL_OK. Two passes: the viewport of the colour target is copied into a texture the
 *  renderer owns (of the colour target's format and the viewport's size, created on first
 *  use and kept, counted in the memory usage), then drawn back displaced. The host's colour
 *  target is SAMPLED: on Vulkan its image needs VK_IMAGE_USAGE_SAMPLED_BIT; it is left in the
 *  frame's layout_after. The depth target is not used.
 *  renderer: live. frame: as opal_particle_renderer_render, with the viewport (and, at full
 *  resolution, the colour target size) the heat was written with (INVALID_STATE otherwise).
 *  desc: required.
 *  Errors: INVALID_ARGUMENT (NULL, stale handle, headers, the frame, reserved, a negative
 *  strength (PARTICLE_SHIMMER_STRENGTH_NEGATIVE)), INVALID_STATE (the backend inside another
 *  frame, a viewport of another size than the heat's: PARTICLE_HEAT_TARGET_MISMATCH),
 *  OUT_OF_MEMORY, backend errors. */
OPAL_API opal_result opal_particle_renderer_apply_heat_shimmer(opal_particle_renderer renderer,
                                                               const opal_frame_desc* frame,
                                                               const opal_particle_heat_shimmer_desc* desc);

/* ==== end of RENDERING ====================================================================== */

#ifdef __cplusplus
}
#endif

#endif /* OPAL_PARTICLES_H */
