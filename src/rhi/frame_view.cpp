#include "rhi/frame_view.h"

#include "core/context.h"
#include "core/structs.h"

#include <cmath>

namespace opal::rhi {

Result validate_frame_desc(const core::Context& context, BackendKind kind, const opal_frame_desc* desc,
                           opal_frame_desc* copy, FrameView* view) {
    const core::Context* ctx = &context;
    OPAL_TRY(core::read_struct(ctx, desc, OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_frame_desc), "frame", copy));
    OPAL_TRY(core::check_finite(ctx, copy->view, 16, "frame->view"));
    OPAL_TRY(core::check_finite(ctx, copy->projection, 16, "frame->projection"));
    OPAL_TRY(core::check_finite(ctx, &copy->near_plane, 1, "frame->near_plane"));
    OPAL_TRY(core::check_finite(ctx, &copy->far_plane, 1, "frame->far_plane"));
    OPAL_TRY(core::check_enum(ctx, copy->clip_depth, 3, "frame->clip_depth"));
    OPAL_TRY(core::check_bool(ctx, copy->reversed_z, "frame->reversed_z"));
    OPAL_TRY(core::check_bool(ctx, copy->infinite_far, "frame->infinite_far"));
    if (copy->reserved != 0)
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_RESERVED_NOT_ZERO, "frame->reserved must be 0");

    view->view = core::mat4_from(copy->view);
    view->projection = core::mat4_from(copy->projection);
    view->view_projection = core::mat4_multiply(view->projection, view->view);
    if (!core::mat4_invert(view->projection, &view->inverse_projection))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PROJECTION_NOT_INVERTIBLE,
                          "frame->projection is not invertible");
    core::Mat4 unused;
    if (!core::mat4_invert(view->view, &unused))
        return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_VIEW_NOT_INVERTIBLE, "frame->view is not invertible");

    opal_clip_depth clip = static_cast<opal_clip_depth>(copy->clip_depth);
    if (clip == OPAL_CLIP_DEPTH_BACKEND_DEFAULT)
        clip = kind == BackendKind::Vulkan ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    if (kind == BackendKind::Vulkan && clip == OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE)
        return core::fail(ctx, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE,
                          "frame->clip_depth is NEGATIVE_ONE_TO_ONE, which Vulkan cannot rasterise; use ZERO_TO_ONE");
    view->clip_depth = clip;
    view->reversed_z = copy->reversed_z != 0;
    view->infinite_far = copy->infinite_far != 0;

    const bool planes_given = copy->near_plane != 0.0f || copy->far_plane != 0.0f;
    if (planes_given) {
        if (!(copy->near_plane > 0.0f))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NEAR_PLANE_NOT_POSITIVE,
                              "frame->near_plane is %g; it must be > 0", double(copy->near_plane));
        if (!view->infinite_far && !(copy->far_plane > copy->near_plane))
            return core::fail(ctx, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_FAR_PLANE_NOT_BEYOND_NEAR,
                              "frame->far_plane (%g) must be greater than near_plane (%g)", double(copy->far_plane),
                              double(copy->near_plane));
        view->near_plane = copy->near_plane;
        view->far_plane = view->infinite_far ? INFINITY : copy->far_plane;
    } else {
        // Derive both planes by unprojecting the ends of the depth range.
        const float lo = clip == OPAL_CLIP_DEPTH_ZERO_TO_ONE ? 0.0f : -1.0f;
        auto distance_at = [&](float ndc_z) {
            float ndc[4] = {0, 0, ndc_z, 1}, out[4];
            core::mat4_transform_point(view->inverse_projection, ndc, out);
            return out[3] != 0.0f ? -out[2] / out[3] : INFINITY;
        };
        float a = distance_at(view->reversed_z ? 1.0f : lo);
        float b = distance_at(view->reversed_z ? lo : 1.0f);
        view->near_plane = a;
        view->far_plane = view->infinite_far ? INFINITY : b;
    }
    view->far_depth = view->reversed_z ? 0.0f : 1.0f;
    view->depth_less = view->reversed_z ? CompareOp::Greater : CompareOp::Less;

    // Handedness of the x/y block decides whether the image is mirrored (opal_frame_desc).
    const core::Mat4& p = view->projection;
    view->mirror_winding = (p.m[0] * p.m[5] - p.m[4] * p.m[1]) < 0.0f;
    return OPAL_OK;
}

Result resolve_viewport(const core::Context& context, const opal_frame_desc& desc, FrameView* view) {
    const uint32_t width = view->frame.targets.width, height = view->frame.targets.height;
    if (desc.viewport_width == 0 && desc.viewport_height == 0 && desc.viewport_x == 0 && desc.viewport_y == 0) {
        view->viewport = Viewport{0, 0, float(width), float(height), 0, 1};
        return OPAL_OK;
    }
    const int64_t x = desc.viewport_x, y = desc.viewport_y;
    if (desc.viewport_width == 0 || desc.viewport_height == 0)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE,
                          "frame->viewport is %ux%u; both sides must be > 0 (or all viewport fields 0)",
                          desc.viewport_width, desc.viewport_height);
    if (x < 0 || y < 0 || x + desc.viewport_width > width || y + desc.viewport_height > height)
        return core::fail(&context, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_VIEWPORT_OUTSIDE_TARGETS,
                          "frame->viewport (%d,%d %ux%u) lies outside the %ux%u targets", desc.viewport_x,
                          desc.viewport_y, desc.viewport_width, desc.viewport_height, width, height);
    view->viewport = Viewport{float(x), float(y), float(desc.viewport_width), float(desc.viewport_height), 0, 1};
    return OPAL_OK;
}

}  // namespace opal::rhi
