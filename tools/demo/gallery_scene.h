// One scene of opal-demo's gallery: a name (the PNG is <name>_<backend>.png), a caption and the
// function that renders it into the host's targets. Each module's gallery file adds its own.
#pragma once

#include "common/image.h"
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_vulkan.h>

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

// The host's targets for the many Opal calls of one host frame. On Vulkan each call leaves both
// images in layout_after, so every call after the first must say that they start there (the
// host's begin_frame describes the layouts before the frame). GL has no layouts.
class FrameTargets {
public:
    FrameTargets(const hosts::Host& host, const void* targets)
        : targets_(targets), vulkan_(host.type() == OPAL_BACKEND_TYPE_VULKAN) {
        if (vulkan_) vulkan_targets_ = *static_cast<const opal_vulkan_frame_targets*>(targets);
    }
    // What to chain into the next call's opal_frame_desc.
    const void* get() const { return vulkan_ ? &vulkan_targets_ : targets_; }
    // After a call that succeeded (a failed one leaves the images in layout_before).
    void recorded() {
        if (!vulkan_) return;
        vulkan_targets_.color.layout_before = vulkan_targets_.color.layout_after;
        vulkan_targets_.depth.layout_before = vulkan_targets_.depth.layout_after;
    }

private:
    const void* targets_;
    bool vulkan_;
    opal_vulkan_frame_targets vulkan_targets_ = {};
};

}  // namespace opal::demo
