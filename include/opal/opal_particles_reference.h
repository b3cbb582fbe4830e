/* opal_particles_reference.h — ParticleFX CPU reference renderers (libopal_reference).
 *
 * WHAT IT IS
 *   The CPU references that the particle renderers of opal_particles.h are tested against:
 *   opal_particle_shade_rays composites a particle system along given rays, and
 *   opal_particle_render_reference does the same for the pixel rays of an image, giving the
 *   premultiplied layer opal_particle_renderer_render blends into the host's target. They are
 *   test oracles, not run-time features: they live in their own library, libopal_reference
 *   (CMake: find_package(Opal) + Opal::reference; pkg-config: opal-reference), which the
 *   conformance runner opal-cts and Opal's tests link. A shipped game links libopal only; no
 *   runtime header includes this one.
 *
 * WHAT A CALLER DOES
 *   Include this header (it includes opal_particles.h), link Opal::reference (it brings
 *   Opal::opal, whose functions a caller needs as well: opal_particle_optics_desc_defaults,
 *   opal_get_last_error_message), fill an opal_particle_optics_desc and the particles as for
 *   the OPTICS section of opal_particles.h, then call either function.
 *
 * THE MODEL
 *   The optical model is that of opal_particles.h's OPTICS section (THE PARTICLE MODEL, RAY
 *   MODELS, SHADING): every particle's opacity on a ray as opal_particle_opacity gives it, its
 *   single-scattered and emitted radiance, composited back to front with premultiplied "over"
 *   (opal_particle_blend_over) into an RGBA layer over transparent black. All arithmetic is in
 *   double precision; inputs and outputs are float.
 *
 * ERRORS
 *   OPAL_ERROR_INVALID_ARGUMENT with a per-thread message naming the argument (for array
 *   elements with its index, e.g. "particles[3].radius") and an opal_message_id, as in the
 *   OPTICS section: NULL_ARGUMENT, WRONG_STRUCT_TYPE / WRONG_STRUCT_SIZE (headers),
 *   UNKNOWN_CHAINED_STRUCT (every `next` here must be NULL), ENUM_OUT_OF_RANGE (enums and
 *   booleans), NOT_FINITE, ZERO_SIZE, RESERVED_NOT_ZERO, PROJECTION_NOT_INVERTIBLE, or the
 *   particle ids of opal_particles.h (PARTICLE_TOO_MANY_PARTICLES, PARTICLE_IMAGE_TOO_LARGE,
 *   PARTICLE_DEPTH_ROW_STRIDE, PARTICLE_RAY_NOT_INTO_VIEW, PARTICLE_SCENE_DEPTH_NEGATIVE,
 *   PARTICLE_OUTPUT_TOO_SMALL and the per-particle ones of opal_particle_opacity); and
 *   OPAL_ERROR_OUT_OF_MEMORY (the sort and ray buffers). The message lands in libopal's
 *   per-thread last error, so opal_get_last_error_message and opal_get_last_message_id report
 *   it as for any Opal call. A failing call writes nothing to its outputs.
 *
 * THREADING AND LIFETIME
 *   Both functions are pure CPU arithmetic: they need no context and no backend, keep no state
 *   between calls, allocate no memory the host sees, read their inputs only during the call
 *   and are THREAD-SAFE. Their cost is rays x particles, with no acceleration structure: they
 *   are meant for test-sized images.
 *
 * The structure type OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC (402) is listed in
 * opal.h with the optics types of opal_particles.h. */
#ifndef OPAL_PARTICLES_REFERENCE_H
#define OPAL_PARTICLES_REFERENCE_H

#include <opal/opal_particles.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Largest particle_count of opal_particle_shade_rays and opal_particle_render_reference. */
#define OPAL_PARTICLE_OPTICS_MAX_PARTICLES 65536u
/** Largest width and height of opal_particle_reference_image_desc. */
#define OPAL_PARTICLE_OPTICS_MAX_IMAGE_SIZE 8192u

/** The CPU reference of a particle system along rays (opal_particles.h, SHADING): for each ray,
 *  every particle's alpha (as opal_particle_opacity) and source term composited back to front
 *  (or in array order with keep_order) into a premultiplied RGBA layer over transparent black.
 *  desc: required. particles: particle_count particles, 0..OPAL_PARTICLE_OPTICS_MAX_PARTICLES
 *  (NULL allowed when 0: every layer is (0, 0, 0, 0)). rays: ray_count rays, ray_count > 0.
 *  out_rgba: receives 4 floats per ray (r, g, b, a).
 *  Errors: INVALID_ARGUMENT (NULL, headers, enums, any non-finite or out-of-range field named
 *  with its index, zero ray_count (ZERO_SIZE), too many particles
 *  (PARTICLE_TOO_MANY_PARTICLES), a ray not into the view (PARTICLE_RAY_NOT_INTO_VIEW), a
 *  negative scene depth (PARTICLE_SCENE_DEPTH_NEGATIVE), a non-zero irradiance with a zero
 *  light direction (PARTICLE_LIGHT_DIRECTION_ZERO)), OUT_OF_MEMORY. Thread-safe, no context needed; the arrays are read and written
 *  only during the call. Cost: ray_count x particle_count. */
OPAL_API opal_result opal_particle_shade_rays(const opal_particle_optics_desc* desc,
                                              const opal_particle_sphere_optics* particles, uint32_t particle_count,
                                              const opal_particle_ray* rays, uint32_t ray_count, float* out_rgba);

/** An image of pixel rays through a projection, for opal_particle_render_reference. */
typedef struct opal_particle_reference_image_desc {
    opal_struct_header header; /**< OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC; next must be NULL */
    /** View -> clip, column-major (opal_frame_desc's convention), finite and invertible; all
     *  zero = identity (an orthographic view of the unit cube). Pixel
     *  (column x, row y) is the ray of view-space points that project to the NDC point
     *  (2 (x + 0.5) / width - 1, 2 (y + 0.5) / height - 1): ROW 0 IS NDC y = -1, as texel
     *  row 0 of Opal's targets. Any perspective or orthographic projection works; the clip
     *  depth convention does not matter (the ray is the line through two unprojected points,
     *  oriented down -Z). A projection under which a pixel's line does not enter the view
     *  (parallel to the eye plane) is rejected. */
    float projection[16];
    /** Scene depths (see opal_particle_ray.scene_depth), pixel (x, y) at
     *  scene_depth[y * depth_row_stride + x]; NULL = no geometry anywhere. */
    const float* scene_depth;
    uint32_t width;            /**< pixels per row, 1..OPAL_PARTICLE_OPTICS_MAX_IMAGE_SIZE */
    uint32_t height;           /**< rows, 1..OPAL_PARTICLE_OPTICS_MAX_IMAGE_SIZE */
    uint32_t depth_row_stride; /**< floats between rows of scene_depth, >= width; 0 = width */
    uint32_t reserved;         /**< must be 0 */
} opal_particle_reference_image_desc;

/** The CPU reference image of a particle system: opal_particle_shade_rays on the pixel rays of
 *  `image` (the premultiplied layer a renderer writes into its particle target), row 0 first.
 *  optics: required. image: required; scene_depth, when set, is read only during the call.
 *  particles / particle_count: as opal_particle_shade_rays.
 *  out_rgba: receives width * height * 4 floats, pixel (x, y) at 4 (y * width + x);
 *  out_count: its capacity in floats.
 *  Errors: INVALID_ARGUMENT (as opal_particle_shade_rays; a non-finite projection (NOT_FINITE)
 *  or a non-invertible one (PROJECTION_NOT_INVERTIBLE), a zero size (ZERO_SIZE) or one above
 *  the limit (PARTICLE_IMAGE_TOO_LARGE), depth_row_stride < width
 *  (PARTICLE_DEPTH_ROW_STRIDE), reserved != 0 (RESERVED_NOT_ZERO), a NaN (NOT_FINITE) or
 *  negative (PARTICLE_SCENE_DEPTH_NEGATIVE) scene depth named by row and column, a pixel
 *  without a ray into the view (PARTICLE_RAY_NOT_INTO_VIEW), out_count too small
 *  (PARTICLE_OUTPUT_TOO_SMALL)), OUT_OF_MEMORY. Thread-safe,
 *  no context needed. Cost: width x height x particle_count. */
OPAL_API opal_result opal_particle_render_reference(const opal_particle_optics_desc* optics,
                                                    const opal_particle_reference_image_desc* image,
                                                    const opal_particle_sphere_optics* particles,
                                                    uint32_t particle_count, float* out_rgba, uint64_t out_count);

#ifdef __cplusplus
}
#endif

#endif /* OPAL_PARTICLES_REFERENCE_H */
