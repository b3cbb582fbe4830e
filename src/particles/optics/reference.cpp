#include "particles/optics/reference.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace opal::particles::optics {

namespace {

// clip -> view of the NDC point (x, y, z); false when it lies at infinity.
bool unproject(const core::Mat4& inverse_projection, double x, double y, double z, Vec3* out) {
    const float* m = inverse_projection.m;
    double h[4];
    for (int row = 0; row < 4; ++row)
        h[row] = double(m[row]) * x + double(m[4 + row]) * y + double(m[8 + row]) * z + double(m[12 + row]);
    if (!(std::fabs(h[3]) > 1e-300) || !std::isfinite(h[3])) return false;
    *out = {h[0] / h[3], h[1] / h[3], h[2] / h[3]};
    return std::isfinite(out->x) && std::isfinite(out->y) && std::isfinite(out->z);
}

}  // namespace

std::vector<uint32_t> back_to_front(const std::vector<ParticleOptics>& particles) {
    std::vector<uint32_t> order(particles.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return particles[a].sphere.center.z < particles[b].sphere.center.z;  // larger depth first
    });
    return order;
}

void shade_ray(const Lighting& lighting, const std::vector<ParticleOptics>& particles,
               const std::vector<uint32_t>& order, const Ray& ray, double rgba[4]) {
    for (int c = 0; c < 4; ++c) rgba[c] = 0.0;
    // mu = cos of the scattering angle: the light travels along -L, the scattered light along
    // -v towards the eye, so mu = dot(L, v).
    const double mu = std::clamp(dot(lighting.light_direction, normalized(ray.direction)), -1.0, 1.0);
    for (uint32_t index : order) {
        const ParticleOptics& particle = particles[index];
        const double alpha = opacity(lighting.ray_model, lighting.profile, particle.sphere, ray, lighting.near_plane);
        if (alpha == 0.0) continue;  // a missed particle leaves the layer bit for bit
        const double phase_value = phase(lighting.phase, mu, particle.phase_g);
        double source[4];
        for (int c = 0; c < 3; ++c) {
            const double in_scattered = lighting.light_irradiance[c] * phase_value + lighting.ambient_radiance[c];
            source[c] = alpha * (particle.albedo * in_scattered + (1.0 - particle.albedo) * particle.emission[c]);
        }
        source[3] = alpha;
        blend_over(source, rgba);
    }
}

bool pixel_ray(const core::Mat4& inverse_projection, uint32_t x, uint32_t y, uint32_t width, uint32_t height,
               Ray* ray) {
    const double ndc_x = 2.0 * (x + 0.5) / width - 1.0, ndc_y = 2.0 * (y + 0.5) / height - 1.0;
    // Two NDC depths inside both clip conventions and away from the ends, where an infinite
    // far plane puts its point at infinity.
    Vec3 a, b;
    if (!unproject(inverse_projection, ndc_x, ndc_y, 0.25, &a) || !unproject(inverse_projection, ndc_x, ndc_y, 0.75, &b))
        return false;
    Vec3 direction = b - a;
    if (!(std::fabs(direction.z) > 1e-12 * std::sqrt(dot(direction, direction)))) return false;
    if (direction.z > 0) direction = direction * -1.0;
    ray->origin = a;
    ray->direction = direction;
    return true;
}

}  // namespace opal::particles::optics
