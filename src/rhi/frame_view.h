// A validated view of one opal_frame_desc: what modules read instead of the raw C struct.
#pragma once

#include "core/math.h"
#include "rhi/rhi.h"

#include <opal/opal.h>

namespace opal::rhi {

struct FrameView {
    core::Mat4 view;
    core::Mat4 projection;
    core::Mat4 view_projection;
    core::Mat4 inverse_projection;
    opal_clip_depth clip_depth = OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;  // resolved, never BACKEND_DEFAULT
    bool reversed_z = false;
    bool infinite_far = false;
    float near_plane = 0;
    float far_plane = 0;
    bool mirror_winding = false;
    Viewport viewport;  // resolved against the targets' size
    float far_depth = 1;  // the depth value at the far plane (clear value): 0 with reversed Z
    CompareOp depth_less = CompareOp::Less;  // "closer than": Greater with reversed Z
    Frame frame;        // command list and wrapped host targets
};

// Checks everything in `desc` that does not depend on the backend (struct header, finite
// matrices, enums, planes, an invertible projection). `kind` resolves BACKEND_DEFAULT and rejects
// NEGATIVE_ONE_TO_ONE on Vulkan.
Result validate_frame_desc(const core::Context& context, BackendKind kind, const opal_frame_desc* desc,
                           opal_frame_desc* copy, FrameView* view);

// Resolves the viewport against the targets begin_frame wrapped; rejects one outside them.
Result resolve_viewport(const core::Context& context, const opal_frame_desc& desc, FrameView* view);

}  // namespace opal::rhi
