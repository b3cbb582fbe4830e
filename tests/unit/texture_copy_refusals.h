// The refusals of CommandList::copy_texture, of begin_render_pass's attachment rules and of
// generate_mips, the same on every backend (RhiTest on GL and Vulkan, NullRhi on the null
// backend): each in its own standalone list, which then fails to submit.
#pragma once

#include "core/context.h"
#include "rhi/rhi.h"

#include <gtest/gtest.h>

#include <string>

namespace opal::test {

// A texture the refusal lists use, expected to be created.
inline core::Owned<rhi::Texture> refusal_texture(rhi::Device& device, rhi::Format format, uint32_t width, uint32_t height,
                                                 rhi::TextureType type, uint32_t usage, uint32_t mips = 1,
                                                 uint32_t depth = 1) {
    rhi::TextureDesc desc;
    desc.type = type;
    desc.format = format;
    desc.width = width;
    desc.height = height;
    desc.depth = depth;
    desc.mip_levels = mips;
    desc.usage = usage;
    core::Owned<rhi::Texture> texture;
    EXPECT_EQ(device.create_texture(desc, nullptr, &texture), OPAL_OK) << core::last_error_message();
    return texture;
}

// The refused command is the first error of its list: status() and submit_and_wait report it,
// and the thread's last message names `rule`.
inline void expect_refused(rhi::Device& device, rhi::CommandList& commands, core::Result result, const char* rule) {
    EXPECT_EQ(commands.status(), result);
    EXPECT_NE(std::string(core::last_error_message()).find(rule), std::string::npos) << core::last_error_message();
    EXPECT_EQ(device.submit_and_wait(), result);
}

// Records `record(commands)` in a standalone list of its own, inside a render pass into mip 0 of
// `target` when `in_pass`, and expects it refused (expect_refused).
template <typename Record>
void expect_list_refused(rhi::Device& device, rhi::Texture& target, bool in_pass, core::Result result, const char* rule,
                         Record&& record) {
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device.begin_standalone(&commands), OPAL_OK);
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {&target, rhi::LoadOp::Clear, {}};
    if (in_pass) commands->begin_render_pass(pass);
    record(*commands);
    if (in_pass) commands->end_render_pass();
    expect_refused(device, *commands, result, rule);
}

inline void expect_copy_refusals(rhi::Device& device) {
    auto make = [&](rhi::Format format, uint32_t width, uint32_t height, rhi::TextureType type, uint32_t usage) {
        return refusal_texture(device, format, width, height, type, usage);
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
        expect_list_refused(device, *rgba8, c.in_pass, c.result, c.rule, [&](rhi::CommandList& commands) {
            commands.copy_texture(*c.source, *c.destination, c.region);
            commands.copy_texture(*rgba8, *half, {});  // skipped; the first error is kept
        });
    }
}

// begin_render_pass: every attachment selects a mip and layer it has, all of one extent.
inline void expect_render_pass_refusals(rhi::Device& device) {
    using rhi::TextureType;
    const uint32_t color = rhi::kTextureColorTarget | rhi::kTextureSampled;
    const auto mipped = refusal_texture(device, rhi::Format::RGBA8Unorm, 8, 8, TextureType::Texture2D, color, 2);
    const auto small = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture2D, color);
    const auto sampled = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture2D, rhi::kTextureSampled);
    const auto cube = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Cube, color);
    const auto volume = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture3D, color, 2, 4);
    const auto depth = refusal_texture(device, rhi::Format::Depth32Float, 8, 8, TextureType::Texture2D,
                                       rhi::kTextureDepthTarget | rhi::kTextureSampled, 2);
    ASSERT_TRUE(mipped && small && sampled && cube && volume && depth);
    auto colour = [](rhi::Texture* texture, uint32_t mip, uint32_t layer) {
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0].texture = texture;
        pass.colors[0].mip = mip;
        pass.colors[0].layer = layer;
        return pass;
    };
    rhi::RenderPassDesc two_extents = colour(mipped.get(), 1, 0);  // 4x4
    two_extents.color_count = 2;
    two_extents.colors[1].texture = mipped.get();  // mip 0: 8x8
    rhi::RenderPassDesc depth_extent = colour(small.get(), 0, 0);
    depth_extent.depth.texture = depth.get();  // mip 0: 8x8
    rhi::RenderPassDesc depth_mip = depth_extent;
    depth_mip.depth.mip = 2;
    rhi::RenderPassDesc depth_as_colour = colour(depth.get(), 0, 0);
    rhi::RenderPassDesc cleared_read_only = colour(small.get(), 0, 0);
    cleared_read_only.depth = {depth.get(), rhi::LoadOp::Clear, 1.0f, true, 1, 0};
    rhi::RenderPassDesc none;
    struct Case {
        const char* what;
        rhi::RenderPassDesc pass;
        uint32_t id;
        const char* rule;
    } cases[] = {
        {"mip past the last", colour(mipped.get(), 2, 0), OPAL_MESSAGE_INTERNAL_RULE, "must exist"},
        {"layer of a 2D texture", colour(small.get(), 0, 1), OPAL_MESSAGE_INTERNAL_RULE, "must exist"},
        {"cube face 6", colour(cube.get(), 0, 6), OPAL_MESSAGE_INTERNAL_RULE, "must exist"},
        {"3D slice past the mip's depth", colour(volume.get(), 1, 2), OPAL_MESSAGE_INTERNAL_RULE, "must exist"},
        {"colour extents", two_extents, OPAL_MESSAGE_TARGET_MISMATCH, "same extent"},
        {"depth extent", depth_extent, OPAL_MESSAGE_TARGET_MISMATCH, "same extent"},
        {"depth mip", depth_mip, OPAL_MESSAGE_INTERNAL_RULE, "must exist"},
        {"not a colour target", colour(sampled.get(), 0, 0), OPAL_MESSAGE_INTERNAL_RULE, "not created as a colour target"},
        {"depth as colour", depth_as_colour, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "a colour format is needed"},
        {"read-only depth cleared", cleared_read_only, OPAL_MESSAGE_INTERNAL_RULE, "cannot be cleared"},
        {"no attachment", none, OPAL_MESSAGE_INTERNAL_RULE, "a depth attachment are needed"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        expect_list_refused(device, *small, false, OPAL_ERROR_INVALID_ARGUMENT, c.rule, [&](rhi::CommandList& commands) {
            commands.begin_render_pass(c.pass);
            EXPECT_EQ(core::last_message_id(), uint32_t(c.id)) << core::last_error_message();
            commands.end_render_pass();
        });
    }
    // A pass inside a pass: the open one stays open and is ended.
    expect_list_refused(device, *small, true, OPAL_ERROR_INVALID_STATE, "already open", [&](rhi::CommandList& commands) {
        EXPECT_EQ(commands.status(), OPAL_OK) << core::last_error_message();
        commands.begin_render_pass(colour(cube.get(), 0, 5));
    });
}

// generate_mips: colour textures made for it, with mips, outside render passes.
inline void expect_generate_mips_refusals(rhi::Device& device) {
    using rhi::TextureType;
    const uint32_t generated = rhi::kTextureSampled | rhi::kTextureGenerateMips;
    const auto texture = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture2D, generated, 3);
    const auto one_mip = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture2D, generated);
    const auto not_flagged = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture2D,
                                             rhi::kTextureSampled | rhi::kTextureColorTarget, 3);
    const auto depth = refusal_texture(device, rhi::Format::Depth32Float, 4, 4, TextureType::Texture2D,
                                       rhi::kTextureDepthTarget | rhi::kTextureSampled, 3);
    const auto target = refusal_texture(device, rhi::Format::RGBA8Unorm, 4, 4, TextureType::Texture2D,
                                        rhi::kTextureColorTarget);
    ASSERT_TRUE(texture && one_mip && not_flagged && depth && target);
    struct Case {
        const char* what;
        rhi::Texture* texture;
        bool in_pass;
        core::Result result;
        const char* rule;
    } cases[] = {
        {"one mip", one_mip.get(), false, OPAL_ERROR_INVALID_ARGUMENT, "mip_levels > 1"},
        {"usage", not_flagged.get(), false, OPAL_ERROR_INVALID_ARGUMENT, "kTextureGenerateMips"},
        {"depth", depth.get(), false, OPAL_ERROR_INVALID_ARGUMENT, "depth format"},
        {"render pass", texture.get(), true, OPAL_ERROR_INVALID_STATE, "inside a render pass"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        expect_list_refused(device, *target, c.in_pass, c.result, c.rule,
                            [&](rhi::CommandList& commands) { commands.generate_mips(*c.texture); });
    }
}

}  // namespace opal::test
