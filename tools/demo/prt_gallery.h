// The PrtLighting gallery scenes of opal-demo: the Stanford bunny on a ground plane under a
// Poly Haven HDR environment (tools/data/README.md), baked once on the CPU and drawn through
// opal_prt_lighting_* on every backend.
#pragma once

#include "demo/gallery_scene.h"
#include "hosts/host.h"

#include <opal/opal.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace opal::demo {

// Loads the bunny and the environment from `data_dir` (tools/data/fetch.sh's output), bakes
// the transfer and returns the PRT scenes; false with *error when the data is missing or a
// bake fails. Prints what it baked and how long it took.
bool make_prt_scenes(const std::string& data_dir, std::vector<GalleryScene>* scenes, std::string* error);

}  // namespace opal::demo
