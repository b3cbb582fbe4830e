// The refusals of CommandList::copy_texture, the same on every backend (RhiTest on GL and Vulkan,
// NullRhi on the null backend): each in its own standalone list, which then fails to submit.
#pragma once

#include "core/context.h"
#include "rhi/rhi.h"

#include <gtest/gtest.h>

#include <string>

namespace opal::test {

inline void expect_copy_refusals(rhi::Device& device) {
    auto make = [&](rhi::Format format, uint32_t width, uint32_t height, rhi::TextureType type, uint32_t usage) {
        rhi::TextureDesc desc;
        desc.type = type;
        desc.format = format;
        desc.width = width;
        desc.height = height;
        desc.usage = usage;
        core::Owned<rhi::Texture> texture;
        EXPECT_EQ(device.create_texture(desc, nullptr, &texture), OPAL_OK) << core::last_error_message();
        return texture;
    };
    const auto rgba8 = make(rhi::Format::RGBA8Unorm, 4, 4, rhi::TextureType::Texture2D, rhi::kTextureSampled | rhi::kTextureColorTarget);
    const auto other = make(rhi::Format::RGBA8Unorm, 4, 4, rhi::TextureType::Texture2D, rhi::kTextureSampled);
    const auto half = make(rhi::Format::RGBA16Float, 4, 4, rhi::TextureType::Texture2D, rhi::kTextureSampled);
    const auto volume = make(rhi::Format::RGBA8Unorm, 4, 4, rhi::TextureType::Texture3D, rhi::kTextureSampled);
    ASSERT_TRUE(rgba8 && other && half && volume);
    rhi::TextureCopy outside;
    outside.src_x = 2;
    outside.width = 3;
    outside.height = 1;
    rhi::TextureCopy past_destination;
    past_destination.dst_x = 3;
    past_destination.width = 2;
    rhi::TextureCopy no_such_mip;
    no_such_mip.src_mip = 1;
    struct Case {
        const char* what;
        rhi::Texture* source;
        rhi::Texture* destination;
        rhi::TextureCopy region;
        bool in_pass;
        core::Result result;
        const char* rule;
    } cases[] = {
        {"formats", rgba8.get(), half.get(), {}, false, OPAL_ERROR_INVALID_ARGUMENT, "same format"},
        {"outside the source", rgba8.get(), other.get(), outside, false, OPAL_ERROR_INVALID_ARGUMENT, "inside both mips"},
        {"outside the destination", rgba8.get(), other.get(), past_destination, false, OPAL_ERROR_INVALID_ARGUMENT,
         "inside both mips"},
        {"no such mip", rgba8.get(), other.get(), no_such_mip, false, OPAL_ERROR_INVALID_ARGUMENT, "does not exist"},
        {"same texture", rgba8.get(), rgba8.get(), {}, false, OPAL_ERROR_INVALID_ARGUMENT, "onto itself"},
        {"3D", volume.get(), other.get(), {}, false, OPAL_ERROR_INVALID_ARGUMENT, "only 2D"},
        {"render pass", other.get(), rgba8.get(), {}, true, OPAL_ERROR_INVALID_STATE, "inside a render pass"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device.begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {rgba8.get(), rhi::LoadOp::Clear, {}};
        if (c.in_pass) commands->begin_render_pass(pass);
        commands->copy_texture(*c.source, *c.destination, c.region);
        EXPECT_EQ(commands->status(), c.result);
        EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_INTERNAL_RULE)) << core::last_error_message();
        EXPECT_NE(std::string(core::last_error_message()).find(c.rule), std::string::npos) << core::last_error_message();
        commands->copy_texture(*rgba8, *half, {});  // skipped; the first error is kept
        EXPECT_EQ(commands->status(), c.result);
        if (c.in_pass) commands->end_render_pass();
        EXPECT_EQ(device.submit_and_wait(), c.result);
    }
}

}  // namespace opal::test
