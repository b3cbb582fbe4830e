// The particle renderer's detail volume (opal_particles.h, DETAIL VOLUME): the procedural
// looping noise it starts with, and the conversion of the host's slices or flipbook into the
// RGBA16F texels of its 3D texture.
#pragma once

#include <cstdint>

namespace opal::particles::render {

// One channel of periodic gradient noise on a width x height x depth grid (texel centres):
// three octaves of 4, 8 and 16 lattice cells across the width and the height and 2, 4 and 8
// along the depth (at most one per texel; the lattice wraps with the grid, so the volume
// tiles), amplitudes 1, 1/2, 1/4; then the mean is subtracted and the result scaled to a largest
// magnitude of 1 (all zero stays zero). out: width * height * depth floats, x fastest.
// Deterministic for a seed on every platform (double arithmetic, splitmix64 gradients). Each
// octave's gradients and each axis's cells and fade weights are computed once.
void periodic_noise(uint32_t width, uint32_t height, uint32_t depth, uint64_t seed, float* out);

// The RGBA16F texels (4 halves each, x fastest, then y, then z) of a detail volume:
// R = v, G = heat x, B = heat y, A = 1. `host` NULL: procedural (v = 1 + 0.75 n from `seed`,
// heat from seed + 1 and seed + 2). Otherwise `host` holds `channels` (1 or 3) floats per texel
// in slice order (frames_x == 0) or as a flipbook of frames_x frames across (opal_particles.h
// has the layout); with 1 channel the heat is the procedural noise of `seed` + 1 and + 2.
// `scratch`: width * height * depth floats. out: width * height * depth * 4 halves.
void detail_volume_texels(uint32_t width, uint32_t height, uint32_t depth, uint64_t seed, const float* host,
                          uint32_t channels, uint32_t frames_x, float* scratch, uint16_t* out);

}  // namespace opal::particles::render
