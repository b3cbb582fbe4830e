// C ABI of the ParticleFX CPU reference renderers (opal_particles_reference.h), in
// libopal_reference: the optics' argument checks (particle_optics_checks.h) and the reference
// in particles/optics/reference.h.
#include "capi/guard.h"
#include "capi/particle_optics_checks.h"
#include "core/math.h"
#include "particles/optics/reference.h"

#include <opal/opal_particles_reference.h>

#include <cmath>
#include <numeric>
#include <vector>

using namespace opal;
using namespace opal::capi::particle_optics;

namespace {

core::Result read_particles(const opal_particle_sphere_optics* particles, uint32_t count,
                            std::vector<optics::ParticleOptics>* out) {
    if (count > OPAL_PARTICLE_OPTICS_MAX_PARTICLES)
        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_TOO_MANY_PARTICLES,
                          "particle_count is %u; at most %u are accepted", count, OPAL_PARTICLE_OPTICS_MAX_PARTICLES);
    if (count > 0) OPAL_TRY(core::check_not_null(nullptr, particles, "particles"));
    out->resize(count);
    for (uint32_t i = 0; i < count; ++i) OPAL_TRY(read_particle(particles[i], "particles", i, true, &(*out)[i]));
    return OPAL_OK;
}

std::vector<uint32_t> drawing_order(const std::vector<optics::ParticleOptics>& particles, bool keep_order) {
    if (!keep_order) return optics::back_to_front(particles);
    std::vector<uint32_t> order(particles.size());
    std::iota(order.begin(), order.end(), 0u);
    return order;
}

}  // namespace

extern "C" {

OPAL_API opal_result opal_particle_shade_rays(const opal_particle_optics_desc* desc,
                                              const opal_particle_sphere_optics* particles, uint32_t particle_count,
                                              const opal_particle_ray* rays, uint32_t ray_count, float* out_rgba) {
    return capi::guarded("opal_particle_shade_rays", [&]() -> opal_result {
        optics::Lighting lighting;
        bool keep_order;
        OPAL_TRY(read_optics(desc, "desc", &lighting, &keep_order));
        std::vector<optics::ParticleOptics> checked_particles;
        OPAL_TRY(read_particles(particles, particle_count, &checked_particles));
        OPAL_TRY(check_rays(rays, ray_count));
        OPAL_TRY(core::check_not_null(nullptr, out_rgba, "out_rgba"));
        const std::vector<uint32_t> order = drawing_order(checked_particles, keep_order);
        for (uint32_t i = 0; i < ray_count; ++i) {
            double rgba[4];
            optics::shade_ray(lighting, checked_particles, order, to_ray(rays[i]), rgba);
            store_rgba(rgba, out_rgba + size_t(i) * 4);
        }
        return OPAL_OK;
    });
}

OPAL_API opal_result opal_particle_render_reference(const opal_particle_optics_desc* optics_desc,
                                                    const opal_particle_reference_image_desc* image,
                                                    const opal_particle_sphere_optics* particles,
                                                    uint32_t particle_count, float* out_rgba, uint64_t out_count) {
    return capi::guarded("opal_particle_render_reference", [&]() -> opal_result {
        optics::Lighting lighting;
        bool keep_order;
        OPAL_TRY(read_optics(optics_desc, "optics", &lighting, &keep_order));
        opal_particle_reference_image_desc d;
        OPAL_TRY(read_desc(image, OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC, "image", &d));
        OPAL_TRY(core::check_finite(nullptr, d.projection, 16, "image->projection"));
        core::Mat4 inverse_projection;
        if (!core::mat4_invert(core::mat4_from(d.projection), &inverse_projection))
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PROJECTION_NOT_INVERTIBLE,
                              "image->projection is not invertible");
        const uint32_t limit = OPAL_PARTICLE_OPTICS_MAX_IMAGE_SIZE;
        if (d.width == 0 || d.height == 0)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                              "image->width x image->height is %u x %u; both must be > 0", d.width, d.height);
        if (d.width > limit || d.height > limit)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_IMAGE_TOO_LARGE,
                              "image->width x image->height is %u x %u; each must be <= %u", d.width, d.height, limit);
        const uint32_t stride = d.depth_row_stride == 0 ? d.width : d.depth_row_stride;
        if (stride < d.width)
            return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_DEPTH_ROW_STRIDE,
                              "image->depth_row_stride is %u but image->width is %u", d.depth_row_stride, d.width);
        OPAL_TRY(check_reserved(d.reserved, "image->reserved"));
        if (d.scene_depth) {
            for (uint32_t y = 0; y < d.height; ++y)
                for (uint32_t x = 0; x < d.width; ++x) {
                    const float depth = d.scene_depth[size_t(y) * stride + x];
                    if (!(depth >= 0.0f))
                        return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT,
                                          std::isnan(depth) ? uint32_t(OPAL_MESSAGE_NOT_FINITE)
                                                            : uint32_t(OPAL_MESSAGE_PARTICLE_SCENE_DEPTH_NEGATIVE),
                                          "image->scene_depth at row %u, column %u is %g; it must be >= 0 or +infinity",
                                          y, x, double(depth));
                }
        }
        std::vector<optics::ParticleOptics> checked_particles;
        OPAL_TRY(read_particles(particles, particle_count, &checked_particles));
        OPAL_TRY(core::check_not_null(nullptr, out_rgba, "out_rgba"));
        const uint64_t pixels = uint64_t(d.width) * d.height;
        OPAL_TRY(check_capacity(out_count, pixels * 4, "out_count"));

        std::vector<optics::Ray> rays(pixels);
        for (uint32_t y = 0; y < d.height; ++y)
            for (uint32_t x = 0; x < d.width; ++x) {
                optics::Ray& ray = rays[size_t(y) * d.width + x];
                if (!optics::pixel_ray(inverse_projection, x, y, d.width, d.height, &ray))
                    return core::fail(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_RAY_NOT_INTO_VIEW,
                                      "image->projection gives pixel (%u, %u) no ray into the view", x, y);
                ray.scene_depth = d.scene_depth ? double(d.scene_depth[size_t(y) * stride + x]) : INFINITY;
            }
        const std::vector<uint32_t> order = drawing_order(checked_particles, keep_order);
        for (size_t i = 0; i < rays.size(); ++i) {
            double rgba[4];
            optics::shade_ray(lighting, checked_particles, order, rays[i], rgba);
            store_rgba(rgba, out_rgba + i * 4);
        }
        return OPAL_OK;
    });
}

}  // extern "C"
