// Bad input on the real backends: host targets that are missing, zero-sized, mismatched, of
// the other backend or unusable. Each call must fail with a named error, trigger no GL error
// or Vulkan validation message, and leave the backend fully usable afterwards.
#include "hosts/host.h"

#include <opal/opal.h>
#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>

namespace {

class BackendBadInput : public ::testing::TestWithParam<opal_backend_type> {
protected:
    void SetUp() override {
        std::string error;
        host_ = GetParam() == OPAL_BACKEND_TYPE_GL ? opal::hosts::create_gl_host(&error)
                                                   : opal::hosts::create_vulkan_host(&error);
        ASSERT_TRUE(host_) << error;
        opal_context_desc desc;
        opal_context_desc_defaults(&desc);
        ASSERT_EQ(opal_context_create(&desc, &context_), OPAL_OK);
        ASSERT_EQ(host_->create_backend(context_, &backend_), OPAL_OK) << opal_get_last_error_message();
        ASSERT_TRUE(host_->create_targets(32, 24, opal::hosts::ColorFormat::RGBA8, opal::hosts::DepthFormat::Depth32F))
            << host_->error();
        opal_frame_desc_defaults(&frame_);
        opal_test_scene_desc_defaults(&scene_);
        scene_.clear = 1;
    }
    void TearDown() override {
        if (backend_) {
            EXPECT_EQ(opal_backend_destroy(backend_), OPAL_OK);
        }
        if (context_) {
            EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
        }
        if (host_) {
            EXPECT_EQ(host_->debug_message_count(), 0u) << host_->debug_messages();
        }
    }

    // Renders the scene with `targets` chained into the frame.
    opal_result render_with(const void* targets) {
        frame_.header.next = targets;
        const opal_result result = opal_test_scene_render(backend_, &frame_, &scene_);
        return result;
    }

    void expect_failure(opal_result result, opal_result expected, uint32_t id) {
        EXPECT_EQ(result, expected) << opal_get_last_error_message();
        if (id != OPAL_MESSAGE_NONE) {
            EXPECT_EQ(opal_get_last_message_id(), id) << opal_get_last_error_message();
        }
        EXPECT_GT(std::strlen(opal_get_last_error_message()), 10u);
    }

    std::unique_ptr<opal::hosts::Host> host_;
    opal_context context_ = nullptr;
    opal_backend backend_ = nullptr;
    opal_frame_desc frame_;
    opal_test_scene_desc scene_;
};

TEST_P(BackendBadInput, TargetsAreValidatedAndTheBackendStaysUsable) {
    const void* targets = host_->begin_frame();
    ASSERT_NE(targets, nullptr) << host_->error();

    expect_failure(render_with(nullptr), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT);

    if (GetParam() == OPAL_BACKEND_TYPE_GL) {
        opal_gl_frame_targets bad = *static_cast<const opal_gl_frame_targets*>(targets);
        bad.width = 0;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE);
        bad = *static_cast<const opal_gl_frame_targets*>(targets);
        bad.width += 1;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_MISMATCH);
        bad = *static_cast<const opal_gl_frame_targets*>(targets);
        bad.color_texture = 987654;  // not a texture name of this context
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE);
        bad = *static_cast<const opal_gl_frame_targets*>(targets);
        bad.header.size = 8;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE);
        opal_vulkan_frame_targets other;
        std::memset(&other, 0, sizeof(other));
        other.header = {OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS, sizeof(other), nullptr};
        expect_failure(render_with(&other), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND);
    } else {
        opal_vulkan_frame_targets bad = *static_cast<const opal_vulkan_frame_targets*>(targets);
        bad.command_buffer = nullptr;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT);
        bad = *static_cast<const opal_vulkan_frame_targets*>(targets);
        bad.color.width = 0;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE);
        bad = *static_cast<const opal_vulkan_frame_targets*>(targets);
        bad.depth.height += 1;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_MISMATCH);
        bad = *static_cast<const opal_vulkan_frame_targets*>(targets);
        bad.color.format = VK_FORMAT_R4G4_UNORM_PACK8;
        expect_failure(render_with(&bad), OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT);
        bad = *static_cast<const opal_vulkan_frame_targets*>(targets);
        bad.color.layout_after = VK_IMAGE_LAYOUT_UNDEFINED;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE);
        bad = *static_cast<const opal_vulkan_frame_targets*>(targets);
        bad.depth.view = VK_NULL_HANDLE;
        expect_failure(render_with(&bad), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT);
        opal_gl_frame_targets other;
        std::memset(&other, 0, sizeof(other));
        other.header = {OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS, sizeof(other), nullptr};
        expect_failure(render_with(&other), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND);
        frame_.clip_depth = OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
        expect_failure(render_with(targets), OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FEATURE);
        frame_.clip_depth = OPAL_CLIP_DEPTH_BACKEND_DEFAULT;
    }
    frame_.viewport_x = 30;
    frame_.viewport_width = 8;
    frame_.viewport_height = 8;
    expect_failure(render_with(targets), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_VIEWPORT_OUTSIDE_TARGETS);
    frame_.viewport_x = 0;
    frame_.viewport_width = frame_.viewport_height = 0;

    // After all that, a valid frame renders: the clear colour fills the target.
    const float clear[4] = {0.25f, 0.5f, 0.75f, 1.0f};
    std::memcpy(scene_.clear_color, clear, sizeof(clear));
    scene_.model[0] = 0.001f;  // shrink the mesh to nothing visible
    scene_.model[5] = 0.001f;
    scene_.model[10] = 0.001f;
    scene_.model[15] = 1.0f;
    scene_.model[14] = -100.0f;  // and push it behind the far plane
    ASSERT_EQ(render_with(targets), OPAL_OK) << opal_get_last_error_message();
    ASSERT_TRUE(host_->end_frame()) << host_->error();
    std::vector<float> rgba;
    ASSERT_TRUE(host_->read_color(&rgba)) << host_->error();
    ASSERT_EQ(rgba.size(), 32u * 24u * 4u);
    for (size_t i = 0; i < rgba.size(); ++i) EXPECT_NEAR(rgba[i], clear[i % 4], 1.0 / 255.0) << i;
}

INSTANTIATE_TEST_SUITE_P(Backends, BackendBadInput, ::testing::Values(OPAL_BACKEND_TYPE_GL, OPAL_BACKEND_TYPE_VULKAN),
                         [](const ::testing::TestParamInfo<opal_backend_type>& param_info) {
                             return std::string(param_info.param == OPAL_BACKEND_TYPE_GL ? "gl" : "vulkan");
                         });

}  // namespace
