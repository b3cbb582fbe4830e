// One scene of opal-demo's gallery: a name (the PNG is <name>_<backend>.png), a caption and the
// function that renders it into the host's targets. Each module's gallery file adds its own.
#pragma once

#include "common/image.h"
#include "hosts/host.h"

#include <opal/opal.h>

#include <cstdint>
#include <functional>
#include <string>

namespace opal::demo {

struct GalleryScene {
    std::string name;
    std::string caption;
    // Renders into the host's targets; returns false with a message on failure.
    std::function<bool(hosts::Host&, opal_backend, std::string*)> render;
    // The host's colour target for this scene, and its size (0 = the demo's --width/--height).
    hosts::ColorFormat color_format = hosts::ColorFormat::RGBA8;
    uint32_t width = 0, height = 0;
    // Maps the read-back linear colour to the [0, 1] values the PNG stores (null = as it is).
    std::function<void(tools::Image*)> tone_map;
};

}  // namespace opal::demo
