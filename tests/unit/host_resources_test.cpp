// The generic host-resource structs (opal_host_buffer, opal_host_texture) as the RHI reads them
// (rhi::read_host_buffer / read_host_texture): the checks that need no device.
#include "core/context.h"
#include "rhi/host_resources.h"

#include <opal/opal.h>
#include <opal/opal_vulkan.h>

#include <gtest/gtest.h>

#include <cstdint>

namespace opal {
namespace {

// A context of default settings for the reads' messages.
class HostResources : public ::testing::Test {
protected:
    static opal_context_desc default_desc() {
        opal_context_desc desc;
        opal_context_desc_defaults(&desc);
        return desc;
    }
    const core::Context context{default_desc()};
};

TEST_F(HostResources, VulkanBufferWithoutTheUsageOfItsUseIsRefused) {
    opal_vulkan_buffer vk = {};
    vk.header = {OPAL_STRUCTURE_TYPE_VULKAN_BUFFER, sizeof(vk), nullptr};
    vk.buffer = reinterpret_cast<VkBuffer>(uintptr_t(0x100));  // never used
    vk.usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
    opal_host_buffer buffer = {};
    buffer.header = {OPAL_STRUCTURE_TYPE_HOST_BUFFER, sizeof(buffer), &vk};
    buffer.size = 256;
    rhi::HostBufferDesc desc;
    EXPECT_EQ(rhi::read_host_buffer(context, rhi::BackendKind::Vulkan, &buffer, "desc->buffer", rhi::kBufferIndex, &desc),
              OPAL_OK)
        << core::last_error_message();
    EXPECT_EQ(rhi::read_host_buffer(context, rhi::BackendKind::Vulkan, &buffer, "desc->buffer", rhi::kBufferVertex, &desc),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_HOST_BUFFER_USAGE)) << core::last_error_message();
}

TEST_F(HostResources, TextureOfAnotherTypeOrA2DTextureWithDepthIsRefused) {
    opal_host_texture texture = {};
    texture.header = {OPAL_STRUCTURE_TYPE_HOST_TEXTURE, sizeof(texture), nullptr};
    texture.type = OPAL_HOST_TEXTURE_TYPE_2D;
    texture.width = texture.height = 4;
    texture.depth = 1;
    rhi::HostTextureDesc desc;
    EXPECT_EQ(rhi::read_host_texture(context, rhi::BackendKind::Null, &texture, "desc->texture",
                                     rhi::TextureType::Texture3D, &desc),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_HOST_TEXTURE_TYPE)) << core::last_error_message();
    texture.depth = 2;
    EXPECT_EQ(rhi::read_host_texture(context, rhi::BackendKind::Null, &texture, "desc->texture",
                                     rhi::TextureType::Texture2D, &desc),
              OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_HOST_TEXTURE_DEPTH)) << core::last_error_message();
}

}  // namespace
}  // namespace opal
