// RHI tests that are the same on every backend: one body each, run on GL (EGL or OSMesa) and on
// Vulkan (with the validation layer) through the instantiations in gl_rhi_test.cpp and
// vulkan_rhi_test.cpp. Every test asserts exact known answers, and the fixture that the host's
// debug layer reported nothing.
#include "rhi_test_fixture.h"
#include "texture_copy_refusals.h"

#include "common/reference_math.h"
#include "core/half.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace opal::test {
namespace {

using tools::half_to_float;
using tools::integer_hash;

// Every product and sum of the gradient is a multiple of 1/128 below 2^10: exact in float, so
// the comparison is exact whether or not the GPU fuses multiply-adds.
const float kBase[4] = {1.0f, 2.0f, 0.5f, 4.0f};
const float kOffset[4] = {-3.0f, 0.25f, 8.0f, 1.0f};
float gradient(int channel, uint32_t x, uint32_t y, uint32_t width, uint32_t height, const float* base = kBase,
               const float* offset = kOffset) {
    const float u = (float(x) + 0.5f) / float(width), v = (float(y) + 0.5f) / float(height);
    return base[channel] * (1.0f + 15.0f * u) + offset[channel] * v;
}

TEST_P(RhiTest, ReportsDeviceInfo) {
    EXPECT_EQ(device().info().kind, kind());
    // GL: llvmpipe offers exactly 4.5, GPUs 4.6. Vulkan: the backend requires 1.3.
    const uint32_t minimum = kind() == rhi::BackendKind::GL ? 450u : uint32_t(VK_API_VERSION_1_3);
    EXPECT_GE(device().info().api_version, minimum);
    EXPECT_NE(host().description().find(device().info().device_name), std::string::npos) << device().info().device_name;
}

TEST_P(RhiTest, BufferRoundTripAndAccounting) {
    const rhi::MemoryUsage before = device().memory_usage();
    std::vector<uint32_t> data(256);
    for (uint32_t i = 0; i < data.size(); ++i) data[i] = integer_hash(i);
    Owned<rhi::Buffer> buffer;
    const rhi::BufferDesc desc{data.size() * 4, rhi::kBufferStorage | rhi::kBufferUniform, "round trip"};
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
    Owned<rhi::Buffer> empty;
    EXPECT_EQ(device().create_buffer({0, rhi::kBufferStorage, "empty"}, nullptr, &empty), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_ZERO_SIZE));
    buffer.reset();
    EXPECT_EQ(device().memory_usage().buffer_bytes, before.buffer_bytes);
    EXPECT_EQ(device().memory_usage().buffer_count, before.buffer_count);
}

TEST_P(RhiTest, TexturesUploadAndReadBackExactly) {
    struct Case {
        rhi::TextureType type;
        rhi::Format format;
        uint32_t width, height, depth, mips;
    } cases[] = {
        {rhi::TextureType::Texture2D, rhi::Format::RGBA8Unorm, 13, 7, 1, 3},
        {rhi::TextureType::Texture2D, rhi::Format::BGRA8Unorm, 5, 3, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA8Srgb, 6, 2, 1, 1},  // raw bytes: no sRGB decode
        {rhi::TextureType::Texture2D, rhi::Format::BGRA8Srgb, 2, 6, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA16Float, 8, 5, 1, 1},
        {rhi::TextureType::Texture2D, rhi::Format::RGBA32Float, 4, 9, 1, 2},
        {rhi::TextureType::Texture2D, rhi::Format::R32Float, 17, 3, 1, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA8Unorm, 5, 4, 3, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA16Float, 3, 2, 5, 1},
        {rhi::TextureType::Texture3D, rhi::Format::RGBA32Float, 2, 3, 2, 1},
        {rhi::TextureType::Texture3D, rhi::Format::R32Float, 4, 4, 4, 3},
        {rhi::TextureType::Cube, rhi::Format::RGBA8Unorm, 3, 3, 1, 1},
        {rhi::TextureType::Cube, rhi::Format::RGBA16Float, 4, 4, 1, 1},
        {rhi::TextureType::Cube, rhi::Format::RGBA32Float, 2, 2, 1, 2},
        {rhi::TextureType::Cube, rhi::Format::R32Float, 5, 5, 1, 1},
    };
    const rhi::MemoryUsage before = device().memory_usage();
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(rhi::format_name(c.format)) + " type " + std::to_string(int(c.type)));
        const uint32_t layers = c.type == rhi::TextureType::Cube ? 6 : 1;
        const size_t layer_bytes = size_t(c.width) * c.height * c.depth * rhi::readback_texel_bytes(c.format);
        // Finite bit patterns for float formats (NaN payloads need not survive), any byte for unorm.
        std::vector<unsigned char> data(layer_bytes * layers);
        for (size_t i = 0; i < data.size(); i += 4) {
            uint32_t word = integer_hash(uint32_t(i) + 11u);
            if (c.format == rhi::Format::RGBA16Float) word &= 0xBBFFBBFFu;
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
        EXPECT_EQ(device().read_texture(*tex, 0, layers, wrong.data(), layer_bytes), OPAL_ERROR_INVALID_ARGUMENT);
        // Accounting: every mip of every layer at storage size.
        uint64_t bytes = 0;
        for (uint32_t m = 0; m < c.mips; ++m)
            bytes += uint64_t(std::max(1u, c.width >> m)) * std::max(1u, c.height >> m) * std::max(1u, c.depth >> m) *
                     layers * rhi::storage_texel_bytes(c.format);
        EXPECT_EQ(device().memory_usage().texture_bytes, before.texture_bytes + bytes);
        EXPECT_EQ(device().memory_usage().texture_count, before.texture_count + 1);
        // A null `out` is refused.
        EXPECT_EQ(device().create_texture(desc, nullptr, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    }
    EXPECT_EQ(device().memory_usage().texture_bytes, before.texture_bytes);
    rhi::TextureDesc bad;
    bad.type = rhi::TextureType::Cube;
    bad.width = 4;
    bad.height = 2;
    Owned<rhi::Texture> none;
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_INVALID_ARGUMENT);
    bad = target_desc(rhi::Format::RGBA8Unorm, 4, 4);
    bad.mip_levels = 4;  // a 4-texel side has 3 levels
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_INVALID_ARGUMENT);
    bad.mip_levels = 1;
    bad.format = rhi::Format::RGBA8Srgb;
    bad.usage = rhi::kTextureStorage;
    EXPECT_EQ(device().create_texture(bad, nullptr, &none), OPAL_ERROR_UNSUPPORTED);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FORMAT));
    EXPECT_EQ(none, nullptr);
}

TEST_P(RhiTest, HdrGradientRendersExactFloatsWithRowZeroAtNdcMinusOne) {
    const uint32_t width = 16, height = 8;
    for (rhi::Format format : {rhi::Format::RGBA32Float, rhi::Format::RGBA16Float}) {
        SCOPED_TRACE(rhi::format_name(format));
        Owned<rhi::Texture> target = texture(target_desc(format, width, height));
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
            for (size_t i = 0; i < halves.size(); ++i) pixels[i] = half_to_float(halves[i]);
        }
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x)
                for (int c = 0; c < 4; ++c) {
                    const float expected = gradient(c, x, y, width, height);
                    const float got = pixels[(y * width + x) * 4 + c];
                    if (format == rhi::Format::RGBA32Float)
                        ASSERT_EQ(got, expected) << x << "," << y << " channel " << c;
                    else  // 11 significant bits, rounded to nearest: half an ulp
                        ASSERT_NEAR(got, expected, std::fabs(expected) * std::ldexp(1.0f, -11) + 1e-7f)
                            << x << "," << y << " channel " << c;
                }
        EXPECT_GT(pixels[(width - 1) * 4 + 3], 1.0f);  // values above 1 survive
    }
}

TEST_P(RhiTest, FrontFaceIsCounterClockwiseAndMirrorsOnRequest) {
    Owned<rhi::Texture> target = texture(target_desc(rhi::Format::RGBA32Float, 4, 4));
    Owned<rhi::Pipeline> pipeline = gradient_pipeline(rhi::Format::RGBA32Float, rhi::CullMode::Back);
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
        const float constants[8] = {1, 1, 1, 1, 0, 0, 0, 0};
        commands->push_constants(constants, sizeof(constants));
        commands->draw(3, 1, 0, 0);  // fullscreen.vert's triangle is CCW in NDC
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        float pixel[4 * 16];
        ASSERT_EQ(device().read_texture(*target, 0, 0, pixel, sizeof(pixel)), OPAL_OK);
        EXPECT_EQ(pixel[0], mirror ? -1.0f : 1.0f + 15.0f * 0.125f) << "mirror " << mirror;
    }
}

// lit_mesh.vert/.frag with an identity transform and the light along the normal: every covered
// pixel is exactly the base colour. Exercises the vertex layout, base vertex, 16-bit indices and
// a uniform buffer, and on GL the range checks that keep it from reading past buffers.
TEST_P(RhiTest, IndexedDrawsReadVerticesIndicesAndUniforms) {
    Owned<rhi::Texture> target = texture(target_desc(rhi::Format::RGBA32Float, 4, 4));
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "diagnostics/shaders/lit_mesh.vert";
    desc.fragment_shader = "diagnostics/shaders/lit_mesh.frag";
    desc.vertex_layout.stride = 24;
    desc.vertex_layout.attribute_count = 2;
    desc.vertex_layout.attributes[0] = {0, rhi::VertexFormat::Float3, 0};
    desc.vertex_layout.attributes[1] = {1, rhi::VertexFormat::Float3, 12};
    desc.bindings.slots[0] = {0, rhi::BindingType::UniformBuffer, rhi::kStageVertex | rhi::kStageFragment};
    desc.bindings.slot_count = 1;
    desc.color_formats[0] = rhi::Format::RGBA32Float;
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    // Vertex 0 is never drawn (base vertex 1); the triangle covers the viewport.
    const float vertices[4][6] = {{9, 9, 9, 0, 0, 1}, {-1, -1, 0, 0, 0, 1}, {3, -1, 0, 0, 0, 1}, {-1, 3, 0, 0, 0, 1}};
    const uint16_t indices[4] = {7, 0, 1, 2};  // drawn from index 1
    float uniforms[40] = {};
    for (int i = 0; i < 4; ++i) uniforms[i * 5] = uniforms[16 + i * 5] = 1.0f;  // identity MVP and normal matrix
    const float base[4] = {0.25f, 0.5f, 0.75f, 1.0f}, light[4] = {0, 0, 1, 0};
    std::memcpy(uniforms + 32, base, 16);
    std::memcpy(uniforms + 36, light, 16);
    Owned<rhi::Buffer> vertex_buffer, index_buffer, uniform_buffer;
    ASSERT_EQ(device().create_buffer({sizeof(vertices), rhi::kBufferVertex, "vertices"}, vertices, &vertex_buffer), OPAL_OK);
    ASSERT_EQ(device().create_buffer({sizeof(indices), rhi::kBufferIndex, "indices"}, indices, &index_buffer), OPAL_OK);
    ASSERT_EQ(device().create_buffer({sizeof(uniforms), rhi::kBufferUniform, "uniforms"}, uniforms, &uniform_buffer), OPAL_OK);

    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {target.get(), rhi::LoadOp::Clear, {}};
    commands->bind_uniform_buffer(0, *uniform_buffer, 0, 0);  // before set_pipeline: bindings persist
    commands->begin_render_pass(pass);
    commands->set_pipeline(*pipeline);
    commands->bind_vertex_buffer(*vertex_buffer, 0);
    commands->bind_index_buffer(*index_buffer, 0, rhi::IndexType::Uint16);
    commands->draw_indexed(3, 1, 1, 1, 0);
    commands->end_render_pass();
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
    float pixels[16 * 4];
    ASSERT_EQ(device().read_texture(*target, 0, 0, pixels, sizeof(pixels)), OPAL_OK);
    for (int i = 0; i < 16; ++i)
        for (int c = 0; c < 4; ++c) ASSERT_EQ(pixels[i * 4 + c], base[c]) << "pixel " << i << " channel " << c;

    // Reads past the index buffer (4 indices) or the vertex buffer (4 vertices) are refused:
    // neither GL drivers nor Vulkan devices without robustBufferAccess need survive them.
    for (int past = 0; past < 2; ++past) {
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        commands->bind_uniform_buffer(0, *uniform_buffer, 0, 0);
        commands->begin_render_pass(pass);
        commands->set_pipeline(*pipeline);
        commands->bind_vertex_buffer(*vertex_buffer, 0);
        commands->bind_index_buffer(*index_buffer, 0, rhi::IndexType::Uint16);
        if (past == 0)
            commands->draw_indexed(3, 1, 2, 0, 0);
        else
            commands->draw(3, 1, 2, 0);
        EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_ARGUMENT) << past;
        EXPECT_NE(std::string(core::last_error_message()).find("read past"), std::string::npos) << core::last_error_message();
        commands->end_render_pass();
        EXPECT_EQ(device().submit_and_wait(), OPAL_ERROR_INVALID_ARGUMENT);
    }
}

// BGRA targets hold blue first in memory, and sRGB targets encode on write (as on Vulkan).
TEST_P(RhiTest, BgraAndSrgbTargetsMatchTheirVulkanMemoryLayout) {
    const struct {
        rhi::Format format;
        float clear[4];
        int expected[4];  // bytes in memory order
    } cases[] = {
        {rhi::Format::BGRA8Unorm, {1.0f, 0.4f, 0.0f, 0.2f}, {0, 102, 255, 51}},
        // linear 0.21586 is sRGB 128/255; unencoded it would be 55
        {rhi::Format::RGBA8Srgb, {0.21586f, 1.0f, 0.0f, 0.2f}, {128, 255, 0, 51}},
        {rhi::Format::BGRA8Srgb, {0.21586f, 1.0f, 0.0f, 0.2f}, {0, 255, 128, 51}},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(rhi::format_name(c.format));
        Owned<rhi::Texture> target = texture(target_desc(c.format, 2, 2));
        ASSERT_NE(target, nullptr);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0].texture = target.get();
        pass.colors[0].load = rhi::LoadOp::Clear;
        std::memcpy(pass.colors[0].clear_color, c.clear, sizeof(c.clear));
        commands->begin_render_pass(pass);
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        unsigned char bytes[16];
        ASSERT_EQ(device().read_texture(*target, 0, 0, bytes, sizeof(bytes)), OPAL_OK);
        for (int i = 0; i < 16; ++i) EXPECT_NEAR(int(bytes[i]), c.expected[i % 4], 1) << "byte " << i;
    }
}

TEST_P(RhiTest, IntegerHashComputeMatchesCpuBitForBit) {
    const uint32_t count = 1000, seed = 12345, grid_width = 20, grid_height = 12;
    const float scale = 0.5f, bias = -3.25f;  // exact with or without fused multiply-add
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
    commands->dispatch(4, 4, 1);  // 32 x 32 invocations: rows of 32 cover the 1000 values and the grid
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();

    std::vector<float> got(count);
    ASSERT_EQ(device().read_buffer(*values, 0, got.data(), count * 4), OPAL_OK);
    for (uint32_t i = 0; i < count; ++i) ASSERT_EQ(got[i], float(integer_hash(i + seed) & 0xFFFFu) * scale + bias) << "value " << i;
    std::vector<float> cells(grid_width * grid_height * 4);
    ASSERT_EQ(device().read_texture(*grid, 0, 0, cells.data(), cells.size() * 4), OPAL_OK);
    for (uint32_t y = 0; y < grid_height; ++y)
        for (uint32_t x = 0; x < grid_width; ++x) {
            const float* cell = &cells[(y * grid_width + x) * 4];
            ASSERT_EQ(cell[0], float(x));
            ASSERT_EQ(cell[1], float(y));
            ASSERT_EQ(cell[2], float(x) * float(y));
            ASSERT_EQ(cell[3], float(integer_hash(x + grid_width * y) & 0xFFu)) << x << "," << y;
        }

    // The same dispatch with the image missing, and with a storage format the texture lacks.
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    commands->set_pipeline(*pipeline);
    commands->bind_storage_buffer(0, *values, 0, 0);
    commands->dispatch(1, 1, 1);
    EXPECT_EQ(commands->status(), OPAL_ERROR_INVALID_STATE);
    EXPECT_NE(std::string(core::last_error_message()).find("binding 1"), std::string::npos) << core::last_error_message();
    EXPECT_EQ(device().submit_and_wait(), OPAL_ERROR_INVALID_STATE);
    // A storage format no storage image can have is refused at pipeline creation.
    desc.bindings.slots[1].storage_format = rhi::Format::RGBA8Srgb;
    Owned<rhi::Pipeline> invalid;
    EXPECT_EQ(device().create_compute_pipeline(desc, &invalid), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_UNSUPPORTED_FORMAT));
}


TEST_P(RhiTest, DepthTargetsClearAndReadBackAsFloat) {
    const struct {
        rhi::Format format;
        float tolerance;  // half a unorm step for unorm formats
    } cases[] = {{rhi::Format::Depth16, 0.5f / 65535}, {rhi::Format::Depth24Stencil8, 0.5f / 16777215},
                 {rhi::Format::Depth32Float, 0}, {rhi::Format::Depth32FloatStencil8, 0}};
    int unsupported_stencil_formats = 0;
    for (const auto& c : cases) {
        SCOPED_TRACE(rhi::format_name(c.format));
        Owned<rhi::Texture> depth;
        const core::Result created = device().create_texture(target_desc(c.format, 6, 3), nullptr, &depth);
        // GL has all four; Vulkan requires D16 and D32F attachments and one of the stencil formats.
        if (kind() == rhi::BackendKind::Vulkan && created == OPAL_ERROR_UNSUPPORTED && rhi::has_stencil(c.format)) {
            ++unsupported_stencil_formats;
            continue;
        }
        ASSERT_EQ(created, OPAL_OK) << core::last_error_message();
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        rhi::RenderPassDesc pass;
        pass.depth = {depth.get(), rhi::LoadOp::Clear, 0.375f, false};
        commands->begin_render_pass(pass);
        commands->end_render_pass();
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        std::vector<float> values(18);
        ASSERT_EQ(device().read_texture(*depth, 0, 0, values.data(), values.size() * 4), OPAL_OK);
        for (float value : values) ASSERT_NEAR(value, 0.375f, c.tolerance);
    }
    EXPECT_LT(unsupported_stencil_formats, 2);
}

// The host's depth (written with host API calls) sampled through a read-only depth attachment in
// a host frame, linearised with the inverse of a [-1, 1] and of a [0, 1] perspective projection.
TEST_P(RhiTest, LinearizesHostDepthInAHostFrame) {
    for (hosts::DepthFormat depth_format : {hosts::DepthFormat::Depth32F, hosts::DepthFormat::Depth24Stencil8})
        for (DepthRange range : {DepthRange::NegativeOneToOne, DepthRange::ZeroToOne}) {
            SCOPED_TRACE(depth_format == hosts::DepthFormat::Depth32F ? "Depth32F" : "Depth24Stencil8");
            SCOPED_TRACE(range == DepthRange::ZeroToOne ? "[0, 1]" : "[-1, 1]");
            linearize_host_depth(depth_format, range);
            if (HasFatalFailure()) return;
        }
}

// The chain of opal_frame_desc is checked before anything is recorded; a valid frame whose
// recording fails still runs what came before and reports at end_frame. The checks of the
// fields of each backend's targets are in that backend's tests.
TEST_P(RhiTest, BeginFrameChecksTheChainAndReportsRecordingErrorsAtEndFrame) {
    ASSERT_TRUE(host().create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F)) << host().error();
    const void* host_targets = host().begin_frame();
    ASSERT_NE(host_targets, nullptr) << host().error();
    const bool gl = kind() == rhi::BackendKind::GL;
    expect_begin_frame_fails(nullptr, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "no targets");
    const std::string own = gl ? "opal_gl_frame_targets" : "opal_vulkan_frame_targets";
    EXPECT_NE(std::string(core::last_error_message()).find(own), std::string::npos) << core::last_error_message();
    opal_gl_frame_targets gl_targets = {{OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS, sizeof(gl_targets), nullptr}, 1, 2, 4, 4};
    opal_vulkan_frame_targets vulkan_targets = {};
    vulkan_targets.header = {OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS, sizeof(vulkan_targets), nullptr};
    expect_begin_frame_fails(gl ? static_cast<const void*>(&vulkan_targets) : &gl_targets, OPAL_ERROR_INVALID_ARGUMENT,
                             OPAL_MESSAGE_WRONG_BACKEND, "the other backend's targets");
    opal_backend_info unrelated = {};
    unrelated.header = {OPAL_STRUCTURE_TYPE_BACKEND_INFO, sizeof(unrelated), nullptr};
    expect_begin_frame_fails(&unrelated, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "unrelated struct");
    // The host's own targets with a size too small for the struct.
    const size_t size = static_cast<const opal_struct_header*>(host_targets)->size;
    std::vector<unsigned char> truncated(static_cast<const unsigned char*>(host_targets),
                                         static_cast<const unsigned char*>(host_targets) + size);
    reinterpret_cast<opal_struct_header*>(truncated.data())->size = 8;
    expect_begin_frame_fails(truncated.data(), OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_STRUCT_SIZE, "truncated struct");

    fail_a_frame(host_targets, true);
    if (HasFatalFailure()) return;
    // GL ran the clear on the host's context as recorded. Vulkan hands the images back to the
    // host in layout_before (VulkanRhiTest.BeginFrameValidatesTheVulkanTargets... goes on from
    // such a frame in the host's command buffer).
    if (!gl) return;
    ASSERT_TRUE(host().end_frame()) << host().error();
    std::vector<float> rgba;
    ASSERT_TRUE(host().read_color(&rgba)) << host().error();
    EXPECT_EQ(rgba[0], 64.0f / 255.0f);  // the clear ran: 0.25 -> 64
    EXPECT_EQ(rgba[2], 191.0f / 255.0f);
}

// Texels of a w x h texture of `format` (bytes as read_texture returns them), finite for floats.
std::vector<unsigned char> hashed_texels(rhi::Format format, uint32_t width, uint32_t height, uint32_t seed) {
    std::vector<unsigned char> data(size_t(width) * height * rhi::readback_texel_bytes(format));
    for (size_t i = 0; i < data.size(); i += 4) {
        uint32_t word = integer_hash(uint32_t(i) + seed);
        if (format == rhi::Format::RGBA16Float) word &= 0xBBFFBBFFu;
        std::memcpy(&data[i], &word, 4);
    }
    return data;
}

// `expected` with the rectangle of `source` (row length source_width) at (sx, sy) put at (dx, dy).
void paste(std::vector<unsigned char>& expected, uint32_t width, const std::vector<unsigned char>& source,
           uint32_t source_width, uint32_t texel, const rhi::TextureCopy& r) {
    for (uint32_t y = 0; y < r.height; ++y)
        std::memcpy(&expected[(size_t(r.dst_y + y) * width + r.dst_x) * texel],
                    &source[(size_t(r.src_y + y) * source_width + r.src_x) * texel], size_t(r.width) * texel);
}

TEST_P(RhiTest, CopiesTextureRectanglesExactly) {
    for (rhi::Format format : {rhi::Format::RGBA8Unorm, rhi::Format::RGBA16Float}) {
        SCOPED_TRACE(rhi::format_name(format));
        const uint32_t texel = rhi::readback_texel_bytes(format);
        const std::vector<unsigned char> src_data = hashed_texels(format, 7, 5, 3), dst_data = hashed_texels(format, 9, 6, 101);
        rhi::TextureDesc desc;
        desc.format = format;
        desc.width = 7;
        desc.height = 5;
        Owned<rhi::Texture> source = texture(desc, src_data.data(), src_data.size());
        desc.width = 9;
        desc.height = 6;
        Owned<rhi::Texture> destination = texture(desc, dst_data.data(), dst_data.size());
        ASSERT_TRUE(source && destination);
        const rhi::TextureCopy region = {2, 1, 4, 2, 5, 4};  // (2, 1) 5x4 to (4, 2), mip 0
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        commands->copy_texture(*source, *destination, region);
        commands->transition(*destination, rhi::TextureState::Sampled);
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        std::vector<unsigned char> expected = dst_data, read(dst_data.size());
        paste(expected, 9, src_data, 7, texel, region);
        ASSERT_EQ(device().read_texture(*destination, 0, 0, read.data(), read.size()), OPAL_OK) << core::last_error_message();
        for (size_t i = 0; i < read.size(); i += texel)
            ASSERT_EQ(0, std::memcmp(&read[i], &expected[i], texel)) << "texel " << (i / texel) % 9 << "," << (i / texel) / 9;
        std::vector<unsigned char> unchanged(src_data.size());
        ASSERT_EQ(device().read_texture(*source, 0, 0, unchanged.data(), unchanged.size()), OPAL_OK);
        EXPECT_EQ(unchanged, src_data);
    }
}

// Initial data fills mip 0 only: mip 0 goes into mip 1 of a 2-mip texture, and that mip 1 into
// mip 0 of a smaller texture.
TEST_P(RhiTest, CopiesBetweenMips) {
    const rhi::Format format = rhi::Format::RGBA8Unorm;
    const std::vector<unsigned char> small_data = hashed_texels(format, 4, 3, 7), big_data = hashed_texels(format, 8, 6, 55);
    rhi::TextureDesc desc;
    desc.width = 4;
    desc.height = 3;
    Owned<rhi::Texture> small = texture(desc, small_data.data(), small_data.size());
    Owned<rhi::Texture> last = texture(desc);
    desc.width = 8;
    desc.height = 6;
    desc.mip_levels = 2;
    Owned<rhi::Texture> big = texture(desc, big_data.data(), big_data.size());
    ASSERT_TRUE(small && last && big);
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    rhi::TextureCopy to_mip1;
    to_mip1.dst_mip = 1;
    commands->copy_texture(*small, *big, to_mip1);
    rhi::TextureCopy from_mip1;
    from_mip1.src_mip = 1;
    commands->copy_texture(*big, *last, from_mip1);
    commands->transition(*big, rhi::TextureState::Sampled);
    commands->transition(*last, rhi::TextureState::Sampled);
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
    std::vector<unsigned char> read(small_data.size()), read_big(big_data.size());
    ASSERT_EQ(device().read_texture(*big, 1, 0, read.data(), read.size()), OPAL_OK) << core::last_error_message();
    EXPECT_EQ(read, small_data);
    ASSERT_EQ(device().read_texture(*last, 0, 0, read.data(), read.size()), OPAL_OK) << core::last_error_message();
    EXPECT_EQ(read, small_data);
    ASSERT_EQ(device().read_texture(*big, 0, 0, read_big.data(), read_big.size()), OPAL_OK);
    EXPECT_EQ(read_big, big_data);
}

TEST_P(RhiTest, CopyTextureRefusesWhatBreaksItsRules) { expect_copy_refusals(device()); }

// A scene-colour copy: Opal renders into the host's colour target, copies it into its own
// texture in the same frame, and the copy equals what the host reads back.
TEST_P(RhiTest, CopiesTheHostColourTargetInAHostFrame) {
    const uint32_t width = 16, height = 8;
    const rhi::Format format = rhi::Format::RGBA32Float;
    ASSERT_TRUE(host().create_targets(width, height, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F))
        << host().error();
    Owned<rhi::Texture> copy = texture(target_desc(format, width, height));
    Owned<rhi::Pipeline> pipeline = gradient_pipeline(format);
    ASSERT_TRUE(copy && pipeline);
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host().begin_frame()};
    ASSERT_NE(frame_desc.header.next, nullptr) << host().error();
    rhi::Frame frame;
    ASSERT_EQ(device().begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {frame.targets.color, rhi::LoadOp::Clear, {9, 9, 9, 9}};
    frame.commands->begin_render_pass(pass);
    frame.commands->set_pipeline(*pipeline);
    float constants[8];
    std::memcpy(constants, kBase, 16);
    std::memcpy(constants + 4, kOffset, 16);
    frame.commands->push_constants(constants, sizeof(constants));
    frame.commands->draw(3, 1, 0, 0);
    frame.commands->end_render_pass();
    frame.commands->copy_texture(*frame.targets.color, *copy, {});
    frame.commands->transition(*copy, rhi::TextureState::Sampled);
    ASSERT_EQ(device().end_frame(), OPAL_OK) << core::last_error_message();
    ASSERT_TRUE(host().end_frame()) << host().error();
    std::vector<float> host_rgba, copied(width * height * 4);
    ASSERT_TRUE(host().read_color(&host_rgba)) << host().error();
    ASSERT_EQ(device().read_texture(*copy, 0, 0, copied.data(), copied.size() * 4), OPAL_OK) << core::last_error_message();
    EXPECT_EQ(copied, host_rgba);
    EXPECT_EQ(copied[0], gradient(0, 0, 0, width, height));
}

// ---- attachment mips and layers, generated mips ------------------------------------------------

// Bytes of `count` texels of `format` (RGBA8Unorm or RGBA16Float), all equal to `rgba` (RGBA8:
// exact k/255 values).
std::vector<unsigned char> flat_texels(rhi::Format format, size_t count, const float* rgba) {
    std::vector<unsigned char> data(count * rhi::readback_texel_bytes(format));
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 4; ++c) {
            if (format == rhi::Format::RGBA8Unorm) {
                data[i * 4 + c] = static_cast<unsigned char>(std::lround(rgba[c] * 255.0f));
            } else {
                const uint16_t half = core::float_to_half(rgba[c]);
                std::memcpy(&data[i * 8 + c * 2], &half, 2);
            }
        }
    return data;
}

// Reads mip `mip` of layer `layer` (read_texture's size), expected to succeed.
std::vector<unsigned char> read_level(rhi::Device& device, rhi::Texture& texture, uint32_t mip, uint32_t layer) {
    const rhi::TextureDesc& desc = texture.desc();
    const size_t texels = size_t(rhi::mip_extent(desc.width, mip)) * rhi::mip_extent(desc.height, mip) *
                          (desc.type == rhi::TextureType::Texture3D ? rhi::mip_extent(desc.depth, mip) : 1u);
    std::vector<unsigned char> data(texels * rhi::readback_texel_bytes(desc.format));
    EXPECT_EQ(device.read_texture(texture, mip, layer, data.data(), data.size()), OPAL_OK) << core::last_error_message();
    return data;
}

// Push constants that keep the gradient inside [0, 1] for unorm targets.
const float kUnitBase[4] = {1.0f / 32, 1.0f / 64, 1.0f / 48, 1.0f / 40};
const float kUnitOffset[4] = {0.25f, 0.5f, 0.125f, 0.375f};

// One render pass into mip `mip`, layer `layer` of `target`: a clear to `clear`, then, with a
// gradient pipeline, the gradient over the whole attachment (viewport width 0).
void render_into(rhi::CommandList& commands, rhi::Texture& target, uint32_t mip, uint32_t layer, const float* clear,
                 rhi::Pipeline* gradient = nullptr, const float* base = kBase, const float* offset = kOffset) {
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0] = {&target, rhi::LoadOp::Clear, {clear[0], clear[1], clear[2], clear[3]}, mip, layer};
    commands.begin_render_pass(pass);
    if (gradient) {
        commands.set_pipeline(*gradient);
        float constants[8];
        std::memcpy(constants, base, 16);
        std::memcpy(constants + 4, offset, 16);
        commands.push_constants(constants, sizeof(constants));
        commands.draw(3, 1, 0, 0);
    }
    commands.end_render_pass();
}

// `texels` (RGBA8Unorm or RGBA16Float, row length `width`) hold the gradient of a width x height
// attachment: RGBA8 within one step of the rounded value, RGBA16F within half an ulp.
void expect_gradient(rhi::Format format, const std::vector<unsigned char>& texels, uint32_t width, uint32_t height,
                     const float* base, const float* offset) {
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x)
            for (int c = 0; c < 4; ++c) {
                const size_t i = size_t(y) * width + x;
                const float expected = gradient(c, x, y, width, height, base, offset);
                if (format == rhi::Format::RGBA8Unorm) {
                    ASSERT_NEAR(float(texels[i * 4 + c]), expected * 255.0f, 1.0f) << x << "," << y << " channel " << c;
                } else {
                    uint16_t half;
                    std::memcpy(&half, &texels[i * 8 + c * 2], 2);
                    ASSERT_NEAR(half_to_float(half), expected, std::fabs(expected) * std::ldexp(1.0f, -11) + 1e-7f)
                        << x << "," << y << " channel " << c;
                }
            }
}

// Mip 2 of a 16x8 target is cleared and mip 1 drawn with the gradient over its own 8x4 extent
// (viewport width 0); mip 0 keeps its initial texels.
TEST_P(RhiTest, RendersIntoTheSelectedMipOnly) {
    for (rhi::Format format : {rhi::Format::RGBA8Unorm, rhi::Format::RGBA16Float}) {
        SCOPED_TRACE(rhi::format_name(format));
        const bool unorm = format == rhi::Format::RGBA8Unorm;
        const float* base = unorm ? kUnitBase : kBase;
        const float* offset = unorm ? kUnitOffset : kOffset;
        const std::vector<unsigned char> initial = hashed_texels(format, 16, 8, 5);
        rhi::TextureDesc desc = target_desc(format, 16, 8);
        desc.mip_levels = 3;
        Owned<rhi::Texture> target = texture(desc, initial.data(), initial.size());
        Owned<rhi::Pipeline> pipeline = gradient_pipeline(format);
        ASSERT_TRUE(target && pipeline);
        // Exact in each format: multiples of 1/255 for RGBA8, of 1/8 for RGBA16F.
        const float clear[4] = {1.0f, 0.0f, unorm ? 0.2f : 0.25f, unorm ? 0.6f : 0.625f};
        const float nine[4] = {9, 9, 9, 9};
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        render_into(*commands, *target, 2, 0, clear);
        render_into(*commands, *target, 1, 0, nine, pipeline.get(), base, offset);
        commands->transition(*target, rhi::TextureState::Sampled);
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();

        EXPECT_EQ(read_level(device(), *target, 0, 0), initial);
        expect_gradient(format, read_level(device(), *target, 1, 0), 8, 4, base, offset);
        EXPECT_EQ(read_level(device(), *target, 2, 0), flat_texels(format, 4 * 2, clear));
    }
}

// Face 3 of a cube is cleared and mip 1 of face 5 drawn; slice 2 of a 3D target is cleared at
// mip 0 and slice 1 at mip 1. Every other face and slice of mip 0 keeps its initial texels.
TEST_P(RhiTest, RendersIntoOneCubeFaceAndOne3DSlice) {
    // A size^2 (cube) or size^3 (3D) colour target with two mips and `initial` in mip 0.
    auto make = [&](rhi::TextureType type, rhi::Format format, uint32_t size, const std::vector<unsigned char>& initial) {
        rhi::TextureDesc desc = target_desc(format, size, size);
        desc.type = type;
        desc.depth = type == rhi::TextureType::Texture3D ? size : 1;
        desc.mip_levels = 2;
        return texture(desc, initial.data(), initial.size());
    };
    {
        SCOPED_TRACE("cube");
        const rhi::Format format = rhi::Format::RGBA16Float;
        const std::vector<unsigned char> initial = hashed_texels(format, 8, 8 * 6, 17);  // six 8x8 faces
        Owned<rhi::Texture> cube = make(rhi::TextureType::Cube, format, 8, initial);
        Owned<rhi::Pipeline> pipeline = gradient_pipeline(format);
        ASSERT_TRUE(cube && pipeline);
        const float clear[4] = {0.25f, 0.5f, 1.0f, 0.0f};
        const float zero[4] = {};
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        render_into(*commands, *cube, 0, 3, clear);
        render_into(*commands, *cube, 1, 5, zero, pipeline.get());
        commands->transition(*cube, rhi::TextureState::Sampled);
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        const size_t face_bytes = 8 * 8 * 8;
        for (uint32_t face = 0; face < 6; ++face) {
            SCOPED_TRACE("face " + std::to_string(face));
            const std::vector<unsigned char> mip0 = read_level(device(), *cube, 0, face);
            if (face == 3)
                EXPECT_EQ(mip0, flat_texels(format, 8 * 8, clear));
            else
                EXPECT_EQ(0, std::memcmp(mip0.data(), initial.data() + face * face_bytes, face_bytes));
        }
        expect_gradient(format, read_level(device(), *cube, 1, 5), 4, 4, kBase, kOffset);
    }
    {
        SCOPED_TRACE("3D");
        const rhi::Format format = rhi::Format::RGBA8Unorm;
        const std::vector<unsigned char> initial = hashed_texels(format, 4, 4 * 4, 29);  // four 4x4 slices
        Owned<rhi::Texture> volume = make(rhi::TextureType::Texture3D, format, 4, initial);
        ASSERT_TRUE(volume);
        const float clear[4] = {0.2f, 0.4f, 0.6f, 0.8f}, other[4] = {1.0f, 0.0f, 0.2f, 0.6f};  // k / 255
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        render_into(*commands, *volume, 0, 2, clear);
        render_into(*commands, *volume, 1, 1, other);
        commands->transition(*volume, rhi::TextureState::Sampled);
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        std::vector<unsigned char> expected = initial;
        const std::vector<unsigned char> slice = flat_texels(format, 4 * 4, clear);
        std::copy(slice.begin(), slice.end(), expected.begin() + 2 * slice.size());
        EXPECT_EQ(read_level(device(), *volume, 0, 0), expected);
        const std::vector<unsigned char> mip1 = read_level(device(), *volume, 1, 0);  // 2x2x2; slice 0 never written
        const std::vector<unsigned char> cleared = flat_texels(format, 2 * 2, other);
        EXPECT_EQ(0, std::memcmp(mip1.data() + cleared.size(), cleared.data(), cleared.size()));
    }
}

// Depth clears of mip 0 and (beside a colour target of its extent) mip 1 of a depth target, and
// of one face of a cube depth target.
TEST_P(RhiTest, DepthAttachmentsSelectAMipAndACubeFace) {
    rhi::TextureDesc desc = target_desc(rhi::Format::Depth32Float, 8, 8);
    desc.mip_levels = 2;
    Owned<rhi::Texture> depth = texture(desc);
    Owned<rhi::Texture> color = texture(target_desc(rhi::Format::RGBA8Unorm, 4, 4));
    desc = target_desc(rhi::Format::Depth32Float, 4, 4);
    desc.type = rhi::TextureType::Cube;
    Owned<rhi::Texture> cube = texture(desc);
    ASSERT_TRUE(depth && color && cube);
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    rhi::RenderPassDesc pass;
    pass.depth = {depth.get(), rhi::LoadOp::Clear, 0.25f, false, 0, 0};
    commands->begin_render_pass(pass);
    commands->end_render_pass();
    pass.color_count = 1;
    pass.colors[0] = {color.get(), rhi::LoadOp::Clear, {}};
    pass.depth = {depth.get(), rhi::LoadOp::Clear, 0.75f, false, 1, 0};
    commands->begin_render_pass(pass);
    commands->end_render_pass();
    pass.color_count = 0;
    for (uint32_t face = 0; face < 6; ++face) {
        pass.depth = {cube.get(), rhi::LoadOp::Clear, face == 4 ? 0.5f : 1.0f, false, 0, face};
        commands->begin_render_pass(pass);
        commands->end_render_pass();
    }
    commands->transition(*depth, rhi::TextureState::Sampled);
    commands->transition(*cube, rhi::TextureState::Sampled);
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
    auto expect_depth = [&](rhi::Texture& texture, uint32_t mip, uint32_t layer, float value) {
        SCOPED_TRACE("mip " + std::to_string(mip) + " layer " + std::to_string(layer));
        const std::vector<unsigned char> bytes = read_level(device(), texture, mip, layer);
        std::vector<float> values(bytes.size() / 4);
        std::memcpy(values.data(), bytes.data(), bytes.size());
        for (float got : values) ASSERT_EQ(got, value);
    };
    expect_depth(*depth, 0, 0, 0.25f);
    expect_depth(*depth, 1, 0, 0.75f);
    for (uint32_t face = 0; face < 6; ++face) expect_depth(*cube, 0, face, face == 4 ? 0.5f : 1.0f);
}

TEST_P(RhiTest, RenderPassRefusesAttachmentsThatBreakItsRules) { expect_render_pass_refusals(device()); }

TEST_P(RhiTest, GenerateMipsRefusesWhatBreaksItsRules) {
    expect_generate_mips_refusals(device());
    // Colour formats only, from creation on.
    rhi::TextureDesc desc = target_desc(rhi::Format::Depth32Float, 4, 4);
    desc.mip_levels = 3;
    desc.usage |= rhi::kTextureGenerateMips;
    Owned<rhi::Texture> none;
    EXPECT_EQ(device().create_texture(desc, nullptr, &none), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(none, nullptr);
}

// A host frame's targets have only mip 0, layer 0, and their mips are not generated.
TEST_P(RhiTest, HostFrameTargetsHaveOnlyMipZeroLayerZero) {
    ASSERT_TRUE(host().create_targets(4, 4, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F)) << host().error();
    opal_frame_desc frame_desc = {};
    frame_desc.header = {OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(frame_desc), host().begin_frame()};
    ASSERT_NE(frame_desc.header.next, nullptr) << host().error();
    for (int attempt = 0; attempt < 2; ++attempt) {
        SCOPED_TRACE(attempt == 0 ? "render pass" : "generate_mips");
        rhi::Frame frame;
        ASSERT_EQ(device().begin_frame(frame_desc, &frame), OPAL_OK) << core::last_error_message();
        if (attempt == 0) {
            rhi::RenderPassDesc pass;
            pass.depth = {frame.targets.depth, rhi::LoadOp::Load, 1.0f, true, 0, 1};
            frame.commands->begin_render_pass(pass);
            frame.commands->end_render_pass();
        } else {
            frame.commands->generate_mips(*frame.targets.color);
        }
        device().abandon_frame();
        EXPECT_EQ(device().end_frame(), OPAL_ERROR_INVALID_ARGUMENT);
        EXPECT_NE(std::string(core::last_error_message()).find(attempt == 0 ? "only mip 0, layer 0" : "host frame target"),
                  std::string::npos)
            << core::last_error_message();
    }
    ASSERT_TRUE(host().end_frame()) << host().error();
}

// Mip-generation patterns: channel c of texel (x, y, z) of mip m of layer `layer` is a base plus,
// for each level L >= m of the chain, +-a term per axis (z for 3D textures only) whose sign is bit
// L - m of the coordinate. The terms of the levels below m cancel over each 2x2 (2x2x2) block, so
// every texel of mip m is exactly the box average of the texels of mip m - 1 it covers, and every
// partial average along one axis is an integer too (exact in unorm8 and, scaled by 1/64, in
// float16). `levels` is the chain's number of reductions.
int pattern_value(int channel, uint32_t layer, uint32_t x, uint32_t y, uint32_t z, uint32_t mip, uint32_t levels,
                  int axes) {
    int value = 120 + 2 * int(layer);
    const uint32_t coordinates[3] = {x, y, z};
    for (uint32_t level = mip; level < levels; ++level)
        for (int axis = 0; axis < axes; ++axis) {
            const int amplitude = 1 + 2 * int((uint32_t(channel) * 7 + level * 3 + uint32_t(axis) * 5 + layer * 11) % 7);
            value += ((coordinates[axis] >> (level - mip)) & 1u) ? -amplitude : amplitude;
        }
    return value;  // 120 + 2 * layer +- 3 levels x 3 axes x 13 at most: a byte
}

// Mip `mip` of layer `layer` of the pattern of a size^2 (2D, cube) or size^3 (3D) texture, as
// read_texture returns it: RGBA8 bytes, or RGBA16F halves of value / 64.
std::vector<unsigned char> pattern_level(rhi::Format format, rhi::TextureType type, uint32_t size, uint32_t mip,
                                         uint32_t layer) {
    uint32_t levels = 0;
    while ((size >> levels) > 1) ++levels;
    const uint32_t extent = rhi::mip_extent(size, mip), slices = type == rhi::TextureType::Texture3D ? extent : 1;
    std::vector<unsigned char> data(size_t(extent) * extent * slices * rhi::readback_texel_bytes(format));
    size_t i = 0;
    for (uint32_t z = 0; z < slices; ++z)
        for (uint32_t y = 0; y < extent; ++y)
            for (uint32_t x = 0; x < extent; ++x, ++i)
                for (int c = 0; c < 4; ++c) {
                    const int value = pattern_value(c, layer, x, y, z, mip, levels, type == rhi::TextureType::Texture3D ? 3 : 2);
                    if (format == rhi::Format::RGBA8Unorm) {
                        data[i * 4 + c] = static_cast<unsigned char>(value);
                    } else {
                        const uint16_t half = core::float_to_half(float(value) / 64.0f);
                        std::memcpy(&data[i * 8 + c * 2], &half, 2);
                    }
                }
    return data;
}

// generate_mips fills mips 1..3 of an 8x8 (8x8x8) texture with the exact box averages of the mip
// above, on every cube face; afterwards the texture is sampled (mip 0's red channel, texelFetch)
// after a transition to Sampled.
TEST_P(RhiTest, GeneratesMipsAsExactBoxAverages) {
    const struct {
        rhi::TextureType type;
        rhi::Format format;
    } cases[] = {{rhi::TextureType::Texture2D, rhi::Format::RGBA8Unorm},
                 {rhi::TextureType::Texture2D, rhi::Format::RGBA16Float},
                 {rhi::TextureType::Cube, rhi::Format::RGBA8Unorm},
                 {rhi::TextureType::Texture3D, rhi::Format::RGBA8Unorm}};
    const uint32_t size = 8, mips = 4;
    Owned<rhi::Pipeline> sample;
    ASSERT_EQ(device().create_graphics_pipeline(linearize_pipeline_desc(), &sample), OPAL_OK) << core::last_error_message();
    rhi::SamplerDesc nearest;
    nearest.min_filter = nearest.mag_filter = rhi::Filter::Nearest;
    Owned<rhi::Sampler> sampler;
    ASSERT_EQ(device().create_sampler(nearest, &sampler), OPAL_OK);
    Owned<rhi::Texture> copied = texture(target_desc(rhi::Format::RGBA32Float, size, size));
    ASSERT_TRUE(copied);
    for (const auto& c : cases) {
        SCOPED_TRACE(std::string(rhi::format_name(c.format)) + " type " + std::to_string(int(c.type)));
        const uint32_t layers = c.type == rhi::TextureType::Cube ? 6 : 1;
        std::vector<unsigned char> initial;
        for (uint32_t layer = 0; layer < layers; ++layer) {
            const std::vector<unsigned char> level = pattern_level(c.format, c.type, size, 0, layer);
            initial.insert(initial.end(), level.begin(), level.end());
        }
        rhi::TextureDesc desc;
        desc.type = c.type;
        desc.format = c.format;
        desc.width = desc.height = size;
        desc.depth = c.type == rhi::TextureType::Texture3D ? size : 1;
        desc.mip_levels = mips;
        desc.usage = rhi::kTextureSampled | rhi::kTextureGenerateMips;
        Owned<rhi::Texture> mipped = texture(desc, initial.data(), initial.size());
        ASSERT_TRUE(mipped);
        rhi::CommandList* commands = nullptr;
        ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
        commands->generate_mips(*mipped);
        commands->transition(*mipped, rhi::TextureState::Sampled);
        if (c.type == rhi::TextureType::Texture2D) {
            rhi::RenderPassDesc pass;
            pass.color_count = 1;
            pass.colors[0] = {copied.get(), rhi::LoadOp::Clear, {}};
            commands->begin_render_pass(pass);
            commands->set_pipeline(*sample);
            commands->bind_texture(1, *mipped, *sampler);
            // View z = -depth: the output's x is the sampled red channel.
            const float constants[12] = {0, 0, -1, 0, 0, 0, 0, 1, 1, 0, 0, 0};
            commands->push_constants(constants, sizeof(constants));
            commands->draw(3, 1, 0, 0);
            commands->end_render_pass();
        }
        ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
        for (uint32_t mip = 0; mip < mips; ++mip)
            for (uint32_t layer = 0; layer < layers; ++layer)
                EXPECT_EQ(read_level(device(), *mipped, mip, layer), pattern_level(c.format, c.type, size, mip, layer))
                    << "mip " << mip << " layer " << layer;
        if (c.type != rhi::TextureType::Texture2D) continue;
        std::vector<float> pixels(size * size * 4);
        ASSERT_EQ(device().read_texture(*copied, 0, 0, pixels.data(), pixels.size() * 4), OPAL_OK);
        const float scale = c.format == rhi::Format::RGBA8Unorm ? 255.0f : 64.0f;
        for (uint32_t y = 0; y < size; ++y)
            for (uint32_t x = 0; x < size; ++x)
                ASSERT_NEAR(pixels[(y * size + x) * 4] * scale, float(pattern_value(0, 0, x, y, 0, 0, 3, 2)), 1e-3f)
                    << x << "," << y;
    }
}

// Averages between unorm8 steps are rounded by the filter: within one step of the exact average
// (llvmpipe and lavapipe round each linear step upwards: 0.25, 0.5 and 0.75 all give 1).
TEST_P(RhiTest, GeneratedMipsRoundInexactAveragesWithinOneStep) {
    // Per channel, the four texels of the 2x2 mip 0 average to 0.25, 0.5, 0.75 and 10.25.
    const unsigned char texels[16] = {0, 0, 0, 10, 0, 0, 1, 11, 0, 1, 1, 10, 1, 1, 1, 10};
    const float averages[4] = {0.25f, 0.5f, 0.75f, 10.25f};
    rhi::TextureDesc desc;
    desc.width = desc.height = 2;
    desc.mip_levels = 2;
    desc.usage = rhi::kTextureSampled | rhi::kTextureGenerateMips;
    Owned<rhi::Texture> mipped = texture(desc, texels, sizeof(texels));
    ASSERT_TRUE(mipped);
    rhi::CommandList* commands = nullptr;
    ASSERT_EQ(device().begin_standalone(&commands), OPAL_OK);
    commands->generate_mips(*mipped);
    commands->transition(*mipped, rhi::TextureState::Sampled);
    ASSERT_EQ(device().submit_and_wait(), OPAL_OK) << core::last_error_message();
    const std::vector<unsigned char> mip1 = read_level(device(), *mipped, 1, 0);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(float(mip1[c]), averages[c], 1.0f) << "channel " << c;
}

TEST_P(RhiTest, RecordingErrorsAreReportedAndNothingIsSubmitted) {
    Owned<rhi::Texture> target = texture(target_desc(rhi::Format::RGBA32Float, 1, 1));
    rhi::GraphicsPipelineDesc desc = linearize_pipeline_desc();
    Owned<rhi::Pipeline> pipeline;
    ASSERT_EQ(device().create_graphics_pipeline(desc, &pipeline), OPAL_OK) << core::last_error_message();
    ASSERT_NE(target, nullptr);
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

    // Unknown shader names and shaders of the wrong stage.
    Owned<rhi::Pipeline> invalid;
    desc.fragment_shader = "diagnostics/shaders/no_such_shader.frag";
    EXPECT_EQ(device().create_graphics_pipeline(desc, &invalid), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(core::last_message_id(), uint32_t(OPAL_MESSAGE_SHADER_FAILED));
    desc.fragment_shader = "diagnostics/shaders/fullscreen.vert";
    EXPECT_EQ(device().create_graphics_pipeline(desc, &invalid), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_NE(std::string(core::last_error_message()).find("vertex shader, used as the fragment stage"), std::string::npos)
        << core::last_error_message();
    EXPECT_EQ(invalid, nullptr);
}

}  // namespace
}  // namespace opal::test
