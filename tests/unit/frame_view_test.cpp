#include "core/context.h"
#include "rhi/frame_view.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

using namespace opal;

namespace {

core::Context make_context() {
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    return core::Context(desc);
}

opal_frame_desc perspective_frame(bool zero_to_one, bool reversed, bool infinite) {
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    const core::Mat4 p = core::mat4_perspective(1.0f, 1.0f, 0.25f, 40.0f, zero_to_one, reversed, infinite);
    std::memcpy(frame.projection, p.m, sizeof(p.m));
    frame.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    frame.reversed_z = reversed;
    frame.infinite_far = infinite;
    return frame;
}

}  // namespace

TEST(FrameView, DerivesPlanesFromTheProjectionInEveryConvention) {
    const core::Context context = make_context();
    const bool conventions[4][2] = {{false, false}, {true, false}, {true, true}, {false, true}};
    for (const auto& c : conventions) {
        const opal_frame_desc frame = perspective_frame(c[0], c[1], false);
        opal_frame_desc copy;
        rhi::FrameView view;
        ASSERT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_OK);
        EXPECT_NEAR(view.near_plane, 0.25f, 1e-4);
        EXPECT_NEAR(view.far_plane, 40.0f, 40 * 1e-3);
        EXPECT_EQ(view.far_depth, c[1] ? 0.0f : 1.0f);
        EXPECT_EQ(view.depth_less, c[1] ? rhi::CompareOp::Greater : rhi::CompareOp::Less);
    }
    opal_frame_desc infinite = perspective_frame(true, true, true);
    opal_frame_desc copy;
    rhi::FrameView view;
    ASSERT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::Vulkan, &infinite, &copy, &view), OPAL_OK);
    EXPECT_TRUE(std::isinf(view.far_plane));
    EXPECT_NEAR(view.near_plane, 0.25f, 1e-5);
}

TEST(FrameView, BackendDefaultClipRangeResolvesPerBackend) {
    const core::Context context = make_context();
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    opal_frame_desc copy;
    rhi::FrameView view;
    ASSERT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_OK);
    EXPECT_EQ(view.clip_depth, OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE);
    ASSERT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::Vulkan, &frame, &copy, &view), OPAL_OK);
    EXPECT_EQ(view.clip_depth, OPAL_CLIP_DEPTH_ZERO_TO_ONE);
    frame.clip_depth = OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::Vulkan, &frame, &copy, &view), OPAL_ERROR_UNSUPPORTED);
}

TEST(FrameView, RejectsNonFiniteSingularAndBadPlanes) {
    const core::Context context = make_context();
    opal_frame_desc copy;
    rhi::FrameView view;
    opal_frame_desc frame = perspective_frame(false, false, false);
    frame.view[3] = NAN;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_NOT_FINITE);
    frame = perspective_frame(false, false, false);
    frame.projection[0] = 0;  // singular
    frame.projection[5] = 0;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_PROJECTION_NOT_INVERTIBLE);
    frame = perspective_frame(false, false, false);
    frame.view[0] = frame.view[5] = frame.view[10] = frame.view[15] = 0;  // all zero except one row: singular
    frame.view[1] = 1;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_VIEW_NOT_INVERTIBLE);
    frame = perspective_frame(false, false, false);
    frame.near_plane = 2;
    frame.far_plane = 1;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_FAR_PLANE_NOT_BEYOND_NEAR);
    frame.near_plane = -1;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_NEAR_PLANE_NOT_POSITIVE);
    frame = perspective_frame(false, false, false);
    frame.reversed_z = 7;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    frame.reversed_z = 0;
    frame.clip_depth = 9;
    EXPECT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::GL, &frame, &copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
}

TEST(FrameView, MirroredProjectionFlipsWindingAndViewportIsChecked) {
    const core::Context context = make_context();
    opal_frame_desc frame = perspective_frame(true, false, false);
    frame.projection[5] = -frame.projection[5];  // a Vulkan host's Y flip
    opal_frame_desc copy;
    rhi::FrameView view;
    ASSERT_EQ(rhi::validate_frame_desc(context, rhi::BackendKind::Vulkan, &frame, &copy, &view), OPAL_OK);
    EXPECT_TRUE(view.mirror_winding);
    view.frame.targets.width = 100;
    view.frame.targets.height = 50;
    ASSERT_EQ(rhi::resolve_viewport(context, copy, &view), OPAL_OK);
    EXPECT_EQ(view.viewport.width, 100);
    copy.viewport_x = 10;
    copy.viewport_width = 91;
    copy.viewport_height = 50;
    EXPECT_EQ(rhi::resolve_viewport(context, copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_VIEWPORT_OUTSIDE_TARGETS);
    copy.viewport_width = 90;
    copy.viewport_height = 0;
    EXPECT_EQ(rhi::resolve_viewport(context, copy, &view), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), OPAL_MESSAGE_ZERO_SIZE);
}
