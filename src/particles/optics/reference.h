// The CPU reference of a particle system along pixel rays (paper section 2, eq. 1), for
// libopal_reference: each particle's opacity from the spherical-billboard model, its
// single-scattered and emitted radiance, composited back to front with premultiplied "over"
// into an RGBA layer.
#pragma once

#include "core/math.h"
#include "particles/optics/shading.h"

#include <cstdint>
#include <vector>

namespace opal::particles::optics {

// Back-to-front drawing order: by centre depth (-center.z), largest first; equal depths keep
// array order.
std::vector<uint32_t> back_to_front(const std::vector<ParticleOptics>& particles);

// The premultiplied layer (over transparent black) one ray sees through the particles drawn
// in `order` (indices into particles, first drawn first).
void shade_ray(const Lighting& lighting, const std::vector<ParticleOptics>& particles,
               const std::vector<uint32_t>& order, const Ray& ray, double rgba[4]);

// The ray of pixel (x, y) of a width x height image under `inverse_projection` (clip -> view):
// the line of view points that project to the pixel centre's NDC
// (2 (x + 0.5) / width - 1, 2 (y + 0.5) / height - 1), through two unprojected points and
// oriented down -Z. False when the projection gives the pixel no such line (a point at
// infinity, or a line parallel to the eye plane).
bool pixel_ray(const core::Mat4& inverse_projection, uint32_t x, uint32_t y, uint32_t width, uint32_t height,
               Ray* ray);

}  // namespace opal::particles::optics
