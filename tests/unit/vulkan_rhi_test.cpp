// RHI-level tests of the Vulkan backend on the headless Vulkan host (lavapipe where no GPU
// exists) with VK_LAYER_KHRONOS_validation: every test asserts exact known answers and that the
// validation layer said nothing.
#include "backends/vulkan/vulkan_functions.h"
#include "core/context.h"
#include "rhi/rhi.h"

#include "hosts/host.h"

#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace {

using namespace opal;
using core::Owned;

uint32_t hash(uint32_t x) {  // integer_hash.comp's hash
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

class VulkanRhiTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        std::string error;
        host_ = hosts::create_vulkan_host(&error).release();
        ASSERT_NE(host_, nullptr) << error;
        opal_context_desc context_desc = {};
        context_desc.header = {OPAL_STRUCTURE_TYPE_CONTEXT_DESC, sizeof(context_desc), nullptr};
        context_desc.header_version = OPAL_HEADER_VERSION;
        context_ = new core::Context(context_desc);
        ASSERT_TRUE(hosts::vulkan_host_backend_desc(*host_, &desc_));
        Owned<rhi::Device> created;
        ASSERT_EQ(backends::create_vulkan_device(*context_, desc_, &created), OPAL_OK) << core::last_error_message();
        deleter_ = created.get_deleter();
        device_ = created.release();
    }
    static void TearDownTestSuite() {
        if (device_) deleter_(device_);
        device_ = nullptr;
        delete context_;
        delete host_;
    }
    void SetUp() override {
        ASSERT_NE(device_, nullptr);
        host_->clear_debug_messages();
    }
    void TearDown() override {
        EXPECT_EQ(host_->debug_message_count(), 0u) << host_->debug_messages();
    }

    rhi::Device& device() { return *device_; }

    Owned<rhi::Texture> texture(rhi::TextureDesc desc, const void* data = nullptr, size_t size = 0) {
        Owned<rhi::Texture> out;
        rhi::TextureData initial{data, size};
        EXPECT_EQ(device().create_texture(desc, data ? &initial : nullptr, &out), OPAL_OK) << core::last_error_message();
        return out;
    }

    // Fullscreen triangle + hdr_gradient.frag into `target` (RGBA32F or RGBA16F).
    Owned<rhi::Pipeline> gradient_pipeline(rhi::Format format, rhi::CullMode cull = rhi::CullMode::None) {
        rhi::GraphicsPipelineDesc desc;
        desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
        desc.fragment_shader = "diagnostics/shaders/hdr_gradient.frag";
        desc.color_formats[0] = format;
        desc.cull = cull;
        desc.bindings.push_constant_bytes = 32;
        desc.bindings.push_constant_stages = rhi::kStageFragment;
        Owned<rhi::Pipeline> pipeline;
        EXPECT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
        return pipeline;
    }

    static hosts::Host* host_;
    static core::Context* context_;
    static opal_vulkan_backend_desc desc_;
    static rhi::Device* device_;
    static core::OwnedDeleter deleter_;
};

hosts::Host* VulkanRhiTest::host_ = nullptr;
core::Context* VulkanRhiTest::context_ = nullptr;
opal_vulkan_backend_desc VulkanRhiTest::desc_ = {};
rhi::Device* VulkanRhiTest::device_ = nullptr;
core::OwnedDeleter VulkanRhiTest::deleter_;

// Base and offset chosen so every product and sum of the shader's formula is exact in float
// (multiples of 1/128 below 2^10), so the comparison is exact whether or not the GPU fuses.
const float kBase[4] = {1.0f, 2.0f, 0.5f, 4.0f};
const float kOffset[4] = {-3.0f, 0.25f, 8.0f, 1.0f};
float gradient(int channel, uint32_t x, uint32_t y, uint32_t width, uint32_t height) {
    const float u = (float(x) + 0.5f) / float(width), v = (float(y) + 0.5f) / float(height);
    return kBase[channel] * (1.0f + 15.0f * u) + kOffset[channel] * v;
}

TEST_F(VulkanRhiTest, ReportsDeviceInfo) {
    EXPECT_EQ(device().info().kind, rhi::BackendKind::Vulkan);
    EXPECT_GE(device().info().api_version, uint32_t(VK_API_VERSION_1_3));
    EXPECT_NE(host_->description().find(device().info().device_name), std::string::npos);
}

TEST_F(VulkanRhiTest, RejectsNullHandlesMissingFunctionsAndOldDevices) {
    Owned<rhi::Device> other;
    opal_vulkan_backend_desc broken = desc_;
    broken.queue = VK_NULL_HANDLE;
    EXPECT_EQ(backends::create_vulkan_device(*context_, broken, &other), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_NULL_ARGUMENT));
    EXPECT_NE(std::string(core::last_error_message()).find("desc->queue"), std::string::npos);

    // A loader that hides one device function, as a device without VK_KHR_push_descriptor does.
    static PFN_vkGetInstanceProcAddr real_instance = desc_.get_instance_proc_addr;
    static PFN_vkGetDeviceProcAddr real_device = nullptr;
    real_device = reinterpret_cast<PFN_vkGetDeviceProcAddr>(real_instance(desc_.instance, "vkGetDeviceProcAddr"));
    broken = desc_;
    broken.get_instance_proc_addr = [](VkInstance instance, const char* name) -> PFN_vkVoidFunction {
        if (std::strcmp(name, "vkGetDeviceProcAddr") == 0)
            return reinterpret_cast<PFN_vkVoidFunction>(+[](VkDevice device, const char* function) -> PFN_vkVoidFunction {
                return std::strcmp(function, "vkCmdPushDescriptorSetKHR") == 0 ? nullptr : real_device(device, function);
            });
        return real_instance(instance, name);
    };
    EXPECT_EQ(backends::create_vulkan_device(*context_, broken, &other), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_MISSING_FUNCTION));
    EXPECT_NE(std::string(core::last_error_message()).find("vkCmdPushDescriptorSetKHR"), std::string::npos);
    EXPECT_EQ(other, nullptr);

    // A device that reports Vulkan 1.2.
    static PFN_vkGetPhysicalDeviceProperties real_properties = nullptr;
    real_properties = reinterpret_cast<PFN_vkGetPhysicalDeviceProperties>(
        real_instance(desc_.instance, "vkGetPhysicalDeviceProperties"));
    broken.get_instance_proc_addr = [](VkInstance instance, const char* name) -> PFN_vkVoidFunction {
        if (std::strcmp(name, "vkGetPhysicalDeviceProperties") == 0)
            return reinterpret_cast<PFN_vkVoidFunction>(+[](VkPhysicalDevice device, VkPhysicalDeviceProperties* out) {
                real_properties(device, out);
                out->apiVersion = VK_API_VERSION_1_2;
            });
        return real_instance(instance, name);
    };
    EXPECT_EQ(backends::create_vulkan_device(*context_, broken, &other), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FEATURE));
    EXPECT_NE(std::string(core::last_error_message()).find("1.2.0"), std::string::npos) << core::last_error_message();
}

// Counts the host allocator's calls; Opal must route every Vulkan object through it.
struct CountingAllocator {
    std::unordered_map<void*, size_t> sizes;  // live blocks, for reallocation
    int total = 0;
    static void* VKAPI_PTR allocate(void* user, size_t size, size_t alignment, VkSystemAllocationScope) {
        auto* self = static_cast<CountingAllocator*>(user);
        void* memory = std::aligned_alloc(alignment, (size + alignment - 1) / alignment * alignment);
        if (memory) {
            self->sizes[memory] = size;
            ++self->total;
        }
        return memory;
    }
    static void* VKAPI_PTR reallocate(void* user, void* original, size_t size, size_t alignment,
                                      VkSystemAllocationScope scope) {
        auto* self = static_cast<CountingAllocator*>(user);
        if (!original) return allocate(user, size, alignment, scope);
        if (size == 0) {
            release(user, original);
            return nullptr;
        }
        void* moved = allocate(user, size, alignment, scope);
        if (!moved) return nullptr;
        const size_t old_size = self->sizes[original];
        std::memcpy(moved, original, old_size < size ? old_size : size);
        release(user, original);
        return moved;
    }
    static void VKAPI_PTR release(void* user, void* memory) {
        if (!memory) return;
        static_cast<CountingAllocator*>(user)->sizes.erase(memory);
        std::free(memory);
    }
};

TEST_F(VulkanRhiTest, UsesTheHostsAllocationCallbacks) {
    CountingAllocator counter;
    const VkAllocationCallbacks callbacks = {&counter, &CountingAllocator::allocate, &CountingAllocator::reallocate,
                                             &CountingAllocator::release, nullptr, nullptr};
    opal_vulkan_backend_desc desc = desc_;
    desc.allocation_callbacks = &callbacks;
    {
        Owned<rhi::Device> device;
        ASSERT_EQ(backends::create_vulkan_device(*context_, desc, &device), OPAL_OK) << core::last_error_message();
        const int after_device = counter.total;
        EXPECT_GT(after_device, 0);  // the command pool and fence
        Owned<rhi::Buffer> buffer;
        ASSERT_EQ(device->create_buffer({64, rhi::kBufferUniform, nullptr}, nullptr, &buffer), OPAL_OK);
        EXPECT_GT(counter.total, after_device);
        rhi::TextureDesc texture_desc;
        Owned<rhi::Texture> texture;
        const uint32_t texel = 0x11223344u;
        rhi::TextureData data{&texel, 4};
        ASSERT_EQ(device->create_texture(texture_desc, &data, &texture), OPAL_OK);
    }
    EXPECT_TRUE(counter.sizes.empty()) << counter.sizes.size()
                                       << " blocks from the host's allocator were not freed with it";
}

TEST_F(VulkanRhiTest, BufferRoundTripAndAccounting) {
    const rhi::MemoryUsage before = device().memory_usage();
    std::vector<uint32_t> data(256);
    for (uint32_t i = 0; i < data.size(); ++i) data[i] = hash(i);
    Owned<rhi::Buffer> buffer;
    rhi::BufferDesc desc{data.size() * 4, rhi::kBufferStorage | rhi::kBufferUniform, "round trip"};
    ASSERT_EQ(device().create_buffer(desc, data.data(), &buffer), OPAL_OK) << core::last_error_message();
    EXPECT_EQ(device().memory_usage().buffer_bytes, before.buffer_bytes + 1024);
    EXPECT_EQ(device().memory_usage().buffer_count, before.buffer_count + 1);

    std::vector<uint32_t> read(256);
    ASSERT_EQ(device().read_buffer(*buffer, 0, read.data(), 1024), OPAL_OK);
    EXPECT_EQ(read, data);
    const uint32_t patch[3] = {7, 8, 9};
    ASSERT_EQ(device().write_buffer(*buffer, 40, patch, sizeof(patch)), OPAL_OK);
    ASSERT_EQ(device().read_buffer(*buffer, 36, read.data(), 20), OPAL_OK);
    EXPECT_EQ(read[0], data[9]);
    EXPECT_EQ(read[1], 7u);
    EXPECT_EQ(read[3], 9u);
    EXPECT_EQ(read[4], data[13]);

    EXPECT_EQ(device().write_buffer(*buffer, 1020, patch, 8), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(device().read_buffer(*buffer, ~0ull, read.data(), 4), OPAL_ERROR_INVALID_ARGUMENT);
    buffer.reset();
    EXPECT_EQ(device().memory_usage().buffer_bytes, before.buffer_bytes);
    EXPECT_EQ(device().memory_usage().buffer_count, before.buffer_count);
}

struct TextureCase {
    rhi::TextureType type;
    rhi::Format format;
    uint32_t width, height, depth, mips;
};

TEST_F(VulkanRhiTest, TexturesUploadAndReadBackExactly) {
    const TextureCase cases[] = {
        {rhi::TextureType::Texture2D, rhi::Format::RGBA8Unorm, 13, 7, 1, 3},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA16Float, 8, 5, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA32Float, 4, 9, 1, 2},
        {rhi::TextureType::Texture2D, rhi::Format::R32Float, 17, 3, 1, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA8Unorm, 5, 4, 3, 1},
        {rhi::TextureType::Texture3D, rhi::Format::R32Float, 4, 4, 4, 3},
        {rhi::TextureType::Cube, rhi::Format::RGBA16Float, 4, 4, 1, 1},
        {rhi::TextureType::Cube, rhi::Format::RGBA32Float, 2, 2, 1, 2},
    };
    for (const TextureCase& c : cases) {
        SCOPED_TRACE(std::string(rhi::format_name(c.format)) + " type " + std::to_string(int(c.type)));
        const uint32_t layers = c.type == rhi::TextureType::Cube ? 6 : 1;
        const size_t layer_bytes = size_t(c.width) * c.height * c.depth * rhi::readback_texel_bytes(c.format);
        // Finite float bit patterns for float formats (a NaN payload need not survive), any
        // byte for unorm.
        std::vector<unsigned char> data(layer_bytes * layers);
        for (size_t i = 0; i < data.size(); i += 4) {
            uint32_t word = hash(uint32_t(i) + 11u);
            if (c.format == rhi::Format::RGBA16Float) word &= 0xBBFFBBFFu;  // exponents below 31
            if (c.format == rhi::Format::RGBA32Float || c.format == rhi::Format::R32Float) word &= 0xBFFFFFFFu;
            std::memcpy(&data[i], &word, 4);
        }
        rhi::TextureDesc desc;
        desc.type = c.type;
        desc.format = c.format;
        desc.width = c.width;
        desc.height = c.height;
        desc.depth = c.depth;
        desc.mip_levels = c.mips;
        Owned<rhi::Texture> tex = texture(desc, data.data(), data.size());
        ASSERT_NE(tex, nullptr);
        for (uint32_t layer = 0; layer < layers; ++layer) {
            std::vector<unsigned char> read(layer_bytes);
            ASSERT_EQ(device().read_texture(*tex, 0, layer, read.data(), read.size()), OPAL_OK) << core::last_error_message();
            EXPECT_EQ(0, std::memcmp(read.data(), data.data() + layer * layer_bytes, layer_bytes)) << "layer " << layer;
        }
        std::vector<unsigned char> wrong(layer_bytes + 4);
        EXPECT_EQ(device().read_texture(*tex, 0, 0, wrong.data(), wrong.size()), OPAL_ERROR_INVALID_ARGUMENT);
        EXPECT_EQ(device().read_texture(*tex, c.mips, 0, wrong.data(), layer_bytes), OPAL_ERROR_INVALID_ARGUMENT);
    }
    rhi::TextureDesc bad;
    bad.type = rhi::TextureType::Cube;
    bad.width = 4;
    bad.height = 2;
    Owned<rhi::Texture> none;
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_INVALID_ARGUMENT);
}

TEST_F(VulkanRhiTest, HdrGradientRendersExactFloatsWithRowZeroAtNdcMinusOne) {
    const uint32_t width = 16, height = 8;
    for (rhi::Format format : {rhi::Format::RGBA32Float, rhi::Format::RGBA16Float}) {
        SCOPED_TRACE(rhi::format_name(format));
        rhi::TextureDesc desc;
        desc.format = format;
        desc.width = width;
        desc.height = height;
        desc.usage = rhi::kTextureColorTarget | rhi::kTextureSampled;
        Owned<rhi::Texture> target = texture(desc);
        Owned<rhi::Pipeline> pipeline = gradient_pipeline(format);
        ASSERT_TRUE(target && pipeline);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {9, 9, 9, 9}};
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        float constants[8];
        std::memcpy(constants, kBase, 16);
        std::memcpy(constants + 4, kOffset, 16);
        commands->push_constants(constants, sizeof(constants));
        commands->draw(3, 1, 0, 0);
        commands->end_render_pass();
        commands->transition(*target, rhi::TextureState::Sampled);
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();

        std::vector<float> pixels(width * height * 4);
        if (format == rhi::Format::RGBA32Float) {
            ASSERT_EQ(device().read_texture(*target, 0, 0, pixels.data(), pixels.size() * 4), OPAL_OK);
        } else {
            std::vector<uint16_t> halves(pixels.size());
            ASSERT_EQ(device().read_texture(*target, 0, 0, halves.data(), halves.size() * 2), OPAL_OK);
            for (size_t i = 0; i < halves.size(); ++i) {
                const uint32_t e = (halves[i] >> 10) & 31, m = halves[i] & 1023;
                const float magnitude = e ? std::ldexp(float(m + 1024), int(e) - 25) : std::ldexp(float(m), -24);
                pixels[i] = (halves[i] & 0x8000) ? -magnitude : magnitude;
            }
        }
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x)
                for (int c = 0; c < 4; ++c) {
                    const float expected = gradient(c, x, y, width, height);
                    const float got = pixels[(y * width + x) * 4 + c];
                    if (format == rhi::Format::RGBA32Float)
                        ASSERT_EQ(got, expected) << x << "," << y << " channel " << c;
                    else  // half precision: 11 significant bits, round to nearest
                        ASSERT_NEAR(got, expected, std::fabs(expected) * std::ldexp(1.0f, -11) + 1e-7f)
                            << x << "," << y << " channel " << c;
                }
    }
}

TEST_F(VulkanRhiTest, FrontFaceIsCounterClockwiseInNdcAndMirrorsOnRequest) {
    rhi::TextureDesc desc;
    desc.format = rhi::Format::RGBA32Float;
    desc.width = desc.height = 4;
    desc.usage = rhi::kTextureColorTarget;
    Owned<rhi::Texture> target = texture(desc);
    Owned<rhi::Pipeline> pipeline = gradient_pipeline(desc.format, rhi::CullMode::Back);
    ASSERT_TRUE(target && pipeline);
    for (bool mirror : {false, true}) {
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {-1, -1, -1, -1}};
        pass.mirror_winding = mirror;
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        float constants[8] = {1, 1, 1, 1, 0, 0, 0, 0};
        commands->push_constants(constants, sizeof(constants));
        commands->draw(3, 1, 0, 0);  // fullscreen.vert's triangle is CCW in NDC
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        float pixel[4 * 16];
        ASSERT_EQ(device().read_texture(*target, 0, 0, pixel, sizeof(pixel)), OPAL_OK);
        EXPECT_EQ(pixel[0], mirror ? -1.0f : 1.0f + 15.0f * 0.125f) << "mirror " << mirror;
    }
}

TEST_F(VulkanRhiTest, IntegerHashComputeMatchesCpuBitForBit) {
    const uint32_t count = 1000, seed = 12345, grid_width = 20, grid_height = 12;
    // scale is a power of two and bias has few bits: float(h) * scale + bias rounds the same
    // with and without fused multiply-add.
    const float scale = 0.5f, bias = -3.25f;
    Owned<rhi::Buffer> values;
    ASSERT_EQ(device().create_buffer({count * 4, rhi::kBufferStorage, "hash values"}, nullptr, &values), OPAL_OK);
    rhi::TextureDesc grid_desc;
    grid_desc.format = rhi::Format::RGBA32Float;
    grid_desc.width = grid_width;
    grid_desc.height = grid_height;
    grid_desc.usage = rhi::kTextureStorage;
    Owned<rhi::Texture> grid = texture(grid_desc);
    rhi::ComputePipelineDesc desc;
    desc.compute_shader = "diagnostics/shaders/integer_hash.comp";
    desc.bindings.slots[0] = {0, rhi::BindingType::StorageBuffer, rhi::kStageCompute};
    desc.bindings.slots[1] = {1, rhi::BindingType::StorageTexture, rhi::kStageCompute, rhi::Format::RGBA32Float};
    desc.bindings.slot_count = 2;
    desc.bindings.push_constant_bytes = 32;
    desc.bindings.push_constant_stages = rhi::kStageCompute;
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_compute_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    ASSERT_TRUE(grid);

    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    commands->set_pipeline(*pipeline);
    commands->bind_storage_buffer(0, *values, 0, 0);
    commands->bind_storage_texture(1, *grid, 0);
    struct {
        uint32_t counts[4];
        float affine[4];
    } constants = {{count, seed, grid_width, grid_height}, {scale, bias, 0, 0}};
    commands->push_constants(&constants, sizeof(constants));
    commands->dispatch(4, 4, 1);  // 32 x 32 invocations: rows of 32 cover 1000 values, and the grid
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();

    std::vector<float> got(count);
    ASSERT_EQ(device().read_buffer(*values, 0, got.data(), count * 4), OPAL_OK);
    for (uint32_t i = 0; i < count; ++i) {
        const float expected = float(hash(i + seed) & 0xFFFFu) * scale + bias;
        ASSERT_EQ(got[i], expected) << "value " << i;
    }
    std::vector<float> cells(grid_width * grid_height * 4);
    ASSERT_EQ(device().read_texture(*grid, 0, 0, cells.data(), cells.size() * 4), OPAL_OK);
    for (uint32_t y = 0; y < grid_height; ++y)
        for (uint32_t x = 0; x < grid_width; ++x) {
            const float* cell = &cells[(y * grid_width + x) * 4];
            ASSERT_EQ(cell[0], float(x));
            ASSERT_EQ(cell[1], float(y));
            ASSERT_EQ(cell[2], float(x) * float(y));
            ASSERT_EQ(cell[3], float(hash(x + grid_width * y) & 0xFFu)) << x << "," << y;
        }
}

TEST_F(VulkanRhiTest, DepthTargetsClearAndReadBackAsFloat) {
    struct Case {
        rhi::Format format;
        float tolerance;  // half a unorm step for unorm formats
    } cases[] = {{rhi::Format::Depth16, 0.5f / 65535}, {rhi::Format::Depth24Stencil8, 0.5f / 16777215},
                 {rhi::Format::Depth32Float, 0}, {rhi::Format::Depth32FloatStencil8, 0}};
    int unsupported_stencil_formats = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(rhi::format_name(c.format));
        rhi::TextureDesc desc;
        desc.format = c.format;
        desc.width = 6;
        desc.height = 3;
        desc.usage = rhi::kTextureDepthTarget | rhi::kTextureSampled;
        Owned<rhi::Texture> depth;
        const core::Result created = device().create_texture(desc, nullptr, &depth);
        // Vulkan requires D16 and D32F depth attachments and at least one of the stencil formats.
        if (created == OPAL_ERROR_UNSUPPORTED && rhi::has_stencil(c.format)) {
            ++unsupported_stencil_formats;
            continue;
        }
        ASSERT_EQ(created, OPAL_OK) << core::last_error_message();
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.depth.texture = depth.get();
        pass.depth.load = rhi::LoadOp::Clear;
        pass.depth.clear_depth = 0.375f;
        commands->begin_render_pass(pass);
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        std::vector<float> values(18);
        ASSERT_EQ(device().read_texture(*depth, 0, 0, values.data(), values.size() * 4), OPAL_OK);
        for (float value : values) ASSERT_NEAR(value, 0.375f, c.tolerance);
    }
    EXPECT_LT(unsupported_stencil_formats, 2);
}

// The host's own depth (written with host commands) sampled through a read-only depth
// attachment in a host frame, linearised with the inverse projection.
TEST_F(VulkanRhiTest, LinearizesHostDepthInAHostFrame) {
    const uint32_t width = 8, height = 4;
    const float near_plane = 0.5f, far_plane = 20.0f;
    const float a = far_plane / (near_plane - far_plane), b = near_plane * far_plane / (near_plane - far_plane);
    for (hosts::DepthFormat depth_format : {hosts::DepthFormat::Depth32F, hosts::DepthFormat::Depth24Stencil8}) {
        SCOPED_TRACE(int(depth_format));
        ASSERT_TRUE(host_->create_targets(width, height, hosts::ColorFormat::RGBA32F, depth_format)) << host_->error();
        std::vector<float> written(width * height);
        // Depths below 0.5 keep d + a well away from zero, so the linearisation is well conditioned.
        for (uint32_t i = 0; i < written.size(); ++i) written[i] = 0.05f + 0.0125f * float(i);
        ASSERT_TRUE(host_->write_depth(written)) << host_->error();
        std::vector<float> stored;
        ASSERT_TRUE(host_->read_depth(&stored)) << host_->error();

        const rhi::Format rhi_depth =
            depth_format == hosts::DepthFormat::Depth32F ? rhi::Format::Depth32Float : rhi::Format::Depth24Stencil8;
        rhi::GraphicsPipelineDesc desc;
        desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
        desc.fragment_shader = "diagnostics/shaders/linearize_depth.frag";
        desc.color_formats[0] = rhi::Format::RGBA32Float;
        desc.depth_format = rhi_depth;
        desc.bindings.slots[0] = {1, rhi::BindingType::SampledTexture, rhi::kStageFragment};
        desc.bindings.slot_count = 1;
        desc.bindings.push_constant_bytes = 48;
        desc.bindings.push_constant_stages = rhi::kStageFragment;
        Owned<rhi::Pipeline> pipeline;
        ASSERT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
        Owned<rhi::Sampler> sampler;
        rhi::SamplerDesc nearest;
        nearest.min_filter = nearest.mag_filter = rhi::Filter::Nearest;  // depth need not be filterable
        ASSERT_EQ(device().create_sampler(nearest, &sampler), OPAL_OK);

        opal_frame_desc frame_desc = {};
        frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host_->begin_frame()};
        ASSERT_NE(frame_desc.header.next, nullptr) << host_->error();
        rhi::Frame frame;
        ASSERT_EQ(device().begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
        ASSERT_EQ(frame.targets.width, width);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0] = {frame.targets.color, rhi::LoadOp::DontCare, {}};
        pass.depth.texture = frame.targets.depth;
        pass.depth.read_only = true;
        frame.commands->transition(*frame.targets.depth, rhi::TextureState::DepthReadOnly);
        frame.commands->begin_render_pass(pass);
        frame.commands->set_pipeline(*pipeline);
        frame.commands->bind_texture(1, *frame.targets.depth, *sampler);
        // Rows 2 and 3 of inverse(projection) for a [0,1]-depth perspective, and depth = ndc z.
        const float constants[12] = {0, 0, 0, -1, 0, 0, 1 / b, a / b, 1, 0, 0, 0};
        frame.commands->push_constants(constants, sizeof(constants));
        frame.commands->draw(3, 1, 0, 0);
        frame.commands->end_render_pass();
        ASSERT_EQ(device().end_frame(), OPAL_OK) << core::last_error_message();
        ASSERT_TRUE(host_->end_frame()) << host_->error();

        std::vector<float> rgba;
        ASSERT_TRUE(host_->read_color(&rgba)) << host_->error();
        for (uint32_t i = 0; i < width * height; ++i) {
            // D32F samples the stored float itself; D24 converts unorm to float on the GPU, exact
            // to within the conversion's rounding.
            if (depth_format == hosts::DepthFormat::Depth32F)
                ASSERT_EQ(rgba[i * 4 + 1], stored[i]) << "sampled depth of pixel " << i;
            else
                ASSERT_NEAR(rgba[i * 4 + 1], stored[i], 1e-7f) << "sampled depth of pixel " << i;
            const double distance = double(b) / (double(rgba[i * 4 + 1]) + double(a));
            ASSERT_NEAR(rgba[i * 4 + 0], distance, distance * 2e-6) << "pixel " << i;
        }
    }
}

TEST_F(VulkanRhiTest, BeginFrameValidatesTheHostTargets) {
    ASSERT_TRUE(host_->create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F));
    const auto* host_targets = static_cast<const opal_vulkan_frame_targets*>(host_->begin_frame());
    ASSERT_NE(host_targets, nullptr);
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), nullptr};
    rhi::Frame frame;
    auto expect = [&](const void* next, core::Result result, opal_message_id id, const char* text) {
        frame_desc.header.next = next;
        EXPECT_EQ(device().begin_frame(frame_desc, &frame), result) << text;
        EXPECT_EQ(core::last_message_id(), uint32_t(id)) << text << ": " << core::last_error_message();
        EXPECT_EQ(frame.commands, nullptr);
    };
    expect(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no targets");
    EXPECT_NE(std::string(core::last_error_message()).find("frame->header.next (opal_vulkan_frame_targets)"),
              std::string::npos);
    opal_gl_frame_targets gl = {{OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS, sizeof(gl), nullptr}, 1, 2, 4, 4};
    expect(&gl, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND, "GL targets");
    opal_vulkan_frame_targets t = *host_targets;
    t.command_buffer = VK_NULL_HANDLE;
    expect(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no command buffer");
    t = *host_targets;
    t.depth.view = VK_NULL_HANDLE;
    expect(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no depth view");
    t = *host_targets;
    t.color.width = 0;
    expect(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "zero width");
    t = *host_targets;
    t.depth.height = 5;
    expect(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_TARGET_MISMATCH, "mismatched sizes");
    t = *host_targets;
    t.color.format = VK_FORMAT_R5G6B5_UNORM_PACK16;
    expect(&t, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "colour format");
    t = *host_targets;
    t.depth.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    expect(&t, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "depth format");
    t = *host_targets;
    t.color.layout_after = VK_IMAGE_LAYOUT_UNDEFINED;
    expect(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "layout_after UNDEFINED");
    t = *host_targets;
    t.depth.layout_before = VkImageLayout(12345);
    expect(&t, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "unknown layout");

    // A frame in which a recording error happens leaves the host's command buffer valid (pass
    // closed) with the images back in layout_before, as after any failing call; so does a frame
    // the caller abandons (the C ABI abandons frames whose later checks failed).
    const opal_frame_desc valid = {{OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host_targets}};
    ASSERT_EQ(device().begin_frame(valid, &frame), OPAL_OK) << core::last_error_message();
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {frame.targets.color, rhi::LoadOp::Clear, {0.25f, 0.5f, 0.75f, 1}};
    frame.commands->begin_render_pass(pass);
    frame.commands->draw(3, 1, 0, 0);  // no pipeline
    EXPECT_EQ(frame.commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(device().end_frame(), OPAL_ERROR_INVALID_STATE);
    ASSERT_EQ(device().begin_frame(valid, &frame), OPAL_OK);
    device().abandon_frame();
    EXPECT_EQ(device().end_frame(), OPAL_OK);
    // The host's next frame (same command buffer) starts from layout_before again and succeeds:
    // a wrong layout anywhere would be a validation error.
    ASSERT_EQ(device().begin_frame(valid, &frame), OPAL_OK);
    pass.colors[0].texture = frame.targets.color;  // this frame's wrapper of the host image
    frame.commands->begin_render_pass(pass);
    frame.commands->end_render_pass();
    EXPECT_EQ(device().end_frame(), OPAL_OK) << core::last_error_message();
    ASSERT_TRUE(host_->end_frame()) << host_->error();
    std::vector<float> rgba;
    ASSERT_TRUE(host_->read_color(&rgba));
    EXPECT_EQ(rgba[0], 64.0f / 255.0f);  // 0.25 -> 64
    EXPECT_EQ(rgba[2], 191.0f / 255.0f);
}

TEST_F(VulkanRhiTest, RecordingErrorsAreReportedAndNothingIsSubmitted) {
    rhi::TextureDesc desc;
    desc.format = rhi::Format::RGBA32Float;
    desc.usage = rhi::kTextureColorTarget;
    Owned<rhi::Texture> target = texture(desc);
    rhi::GraphicsPipelineDesc pipeline_desc;
    pipeline_desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
    pipeline_desc.fragment_shader = "diagnostics/shaders/linearize_depth.frag";
    pipeline_desc.color_formats[0] = desc.format;
    pipeline_desc.bindings.slots[0] = {1, rhi::BindingType::SampledTexture, rhi::kStageFragment};
    pipeline_desc.bindings.slot_count = 1;
    pipeline_desc.bindings.push_constant_bytes = 48;
    pipeline_desc.bindings.push_constant_stages = rhi::kStageFragment;
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_graphics_pipeline(pipeline_desc, &pipeline), OPAL_OK) << core::last_error_message();
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {}};
    commands->begin_render_pass(pass);
    commands->set_pipeline(*pipeline);
    commands->draw(3, 1, 0, 0);  // binding 1 is missing
    EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_NE(std::string(core::last_error_message()).find("binding 1"), std::string::npos) << core::last_error_message();
    commands->end_render_pass();
    EXPECT_EQ(device().submit_and_wait(), OPAL_ERROR_INVALID_STATE);

    Owned<rhi::Pipeline> missing;
    pipeline_desc.fragment_shader = "diagnostics/shaders/no_such_shader.frag";
    EXPECT_EQ(device().create_graphics_pipeline(pipeline_desc, &missing), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_SHADER_FAILED));
    pipeline_desc.fragment_shader = "diagnostics/shaders/fullscreen.vert";  // wrong stage
    EXPECT_EQ(device().create_graphics_pipeline(pipeline_desc, &missing), OPAL_ERROR_INVALID_ARGUMENT);
}

}  // namespace
