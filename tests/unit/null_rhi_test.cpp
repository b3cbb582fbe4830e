// The null backend's command list validates like the real ones (texture_copy_refusals.h).
#include "texture_copy_refusals.h"

#include <gtest/gtest.h>

using namespace opal;

namespace {

opal_context_desc default_context_desc() {
    opal_context_desc desc;
    opal_context_desc_defaults(&desc);
    return desc;
}

class NullRhi : public ::testing::Test {
protected:
    void SetUp() override { ASSERT_EQ(backends::create_null_device(context, &device), OPAL_OK); }

    core::Context context{default_context_desc()};
    core::Owned<rhi::Device> device;
};

TEST_F(NullRhi, CopyTextureValidatesLikeTheRealBackends) {
    test::expect_copy_refusals(*device);
    if (HasFatalFailure()) return;

    // The host's colour target is a source (a scene-colour copy); a host texture is a source only.
    rhi::TextureDesc desc;
    core::Owned<rhi::Texture> copy;
    ASSERT_EQ(device->create_texture(desc, nullptr, &copy), OPAL_OK);
    rhi::HostTextureDesc host_desc;
    host_desc.type = rhi::TextureType::Texture2D;
    host_desc.handle = 1;
    host_desc.width = host_desc.height = host_desc.depth = 1;
    core::Owned<rhi::Texture> host_texture;
    ASSERT_EQ(device->import_texture(host_desc, &host_texture), OPAL_OK) << core::last_error_message();
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), nullptr};
    rhi::Frame frame;
    ASSERT_EQ(device->begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
    frame.commands->copy_texture(*frame.targets.color, *copy, {});
    EXPECT_EQ(device->end_frame(), OPAL_OK) << core::last_error_message();
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device->begin_standalone(&commands), OPAL_OK);
    commands->copy_texture(*copy, *host_texture, {});
    EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE));
    EXPECT_NE(std::string(core::last_error_message()).find("source only"), std::string::npos) << core::last_error_message();
    EXPECT_EQ(device->submit_and_wait(), OPAL_ERROR_INVALID_ARGUMENT);
}

TEST_F(NullRhi, RenderPassesAndGenerateMipsValidateLikeTheRealBackends) {
    test::expect_render_pass_refusals(*device);
    if (HasFatalFailure()) return;
    test::expect_generate_mips_refusals(*device);
    if (HasFatalFailure()) return;

    // The host's targets have only mip 0, layer 0, and no mips to generate.
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), nullptr};
    rhi::Frame frame;
    ASSERT_EQ(device->begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {frame.targets.color, rhi::LoadOp::Clear, {}, 1, 0};
    frame.commands->begin_render_pass(pass);
    frame.commands->end_render_pass();
    EXPECT_EQ(device->end_frame(), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(core::last_error_message()).find("only mip 0, layer 0"), std::string::npos)
        << core::last_error_message();
    ASSERT_EQ(device->begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
    frame.commands->generate_mips(*frame.targets.color);
    EXPECT_EQ(device->end_frame(), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(core::last_error_message()).find("host frame target"), std::string::npos)
        << core::last_error_message();
}

}  // namespace
