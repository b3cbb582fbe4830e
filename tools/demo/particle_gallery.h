// The ParticleFX gallery scenes of opal-demo: the explosion preset (opal_particle_explosion_*)
// simulated once on the CPU, drawn with opal_particle_renderer_* over a ground plane and a box
// (the "engine's" geometry, lit by PrtLighting) into RGBA16F targets on every backend, tone
// mapped into the PNGs.
#pragma once

#include "demo/gallery_scene.h"

#include <string>
#include <vector>

namespace opal::demo {

// Simulates the explosion, bakes the ground-and-box scene and appends the particle scenes;
// false with *error when a call fails. Prints what it prepared and how long it took.
bool make_particle_scenes(std::vector<GalleryScene>* scenes, std::string* error);

}  // namespace opal::demo
