// RHI-level conformance tests: sampling the host's depth, HDR float targets and compute, each
// against an exact CPU computation and across backends.
#include "common/reference_math.h"
#include "core/math.h"
#include "cts.h"
#include "rhi/rhi.h"
#include "scene_reference.h"

#include <cmath>
#include <cstring>

namespace opal::cts {
namespace {

using tools::half_to_float;
using tools::integer_hash;

rhi::Pipeline* make_fullscreen_pipeline(TestContext& t, const char* fragment, rhi::Format format,
                                        const rhi::BindingLayout& bindings, rhi::Owned<rhi::Pipeline>* holder) {
    rhi::GraphicsPipelineDesc desc;
    desc.vertex_shader = "diagnostics/shaders/fullscreen.vert";
    desc.fragment_shader = fragment;
    desc.bindings = bindings;
    desc.color_count = 1;
    desc.color_formats[0] = format;
    desc.debug_name = fragment;
    if (!t.check_ok(t.device().create_graphics_pipeline(desc, holder), "create_graphics_pipeline")) return nullptr;
    return holder->get();
}

void hdr_target(TestContext& t, rhi::Format format, const char* name) {
    rhi::Device& device = t.device();
    rhi::HostCallScope scope(device);
    const uint32_t width = 64, height = 32;
    rhi::TextureDesc desc;
    desc.format = format;
    desc.width = width;
    desc.height = height;
    desc.usage = rhi::kTextureColorTarget | rhi::kTextureSampled;
    rhi::Owned<rhi::Texture> target;
    if (!t.check_ok(device.create_texture(desc, nullptr, &target), "create_texture")) return;
    rhi::BindingLayout bindings;
    bindings.push_constant_bytes = 32;
    bindings.push_constant_stages = rhi::kStageFragment;
    rhi::Owned<rhi::Pipeline> pipeline;
    if (!make_fullscreen_pipeline(t, "diagnostics/shaders/hdr_gradient.frag", format, bindings, &pipeline)) return;

    const float constants[8] = {4.5f, 100.25f, -2.0f, 0.5f, 0.25f, -3.0f, 1000.0f, 0.0f};
    rhi::CommandList* commands = nullptr;
    if (!t.check_ok(device.begin_standalone(&commands), "begin_standalone")) return;
    rhi::RenderPassDesc pass;
    pass.color_count = 1;
    pass.colors[0].texture = target.get();
    pass.colors[0].load = rhi::LoadOp::Clear;
    commands->begin_render_pass(pass);
    commands->set_pipeline(*pipeline);
    commands->push_constants(constants, sizeof(constants));
    commands->draw(3, 1, 0, 0);
    commands->end_render_pass();
    t.check_ok(commands->status(), "recording");
    t.check_ok(device.submit_and_wait(), "submit_and_wait");

    const uint32_t texel = rhi::readback_texel_bytes(format);
    std::vector<unsigned char> bytes(size_t(width) * height * texel);
    if (!t.check_ok(device.read_texture(*target, 0, 0, bytes.data(), bytes.size()), "read_texture")) return;
    tools::Image actual(width, height), expected(width, height);
    double max_value = 0, max_relative = 0;
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const size_t i = size_t(y) * width + x;
            const double u = (x + 0.5) / width, v = (y + 0.5) / height;
            for (int c = 0; c < 4; ++c) {
                float value;
                if (format == rhi::Format::RGBA16Float) {
                    uint16_t h;
                    std::memcpy(&h, &bytes[i * 8 + c * 2], 2);
                    value = half_to_float(h);
                } else {
                    std::memcpy(&value, &bytes[i * 16 + c * 4], 4);
                }
                const double reference = constants[c] * (1.0 + 15.0 * u) + constants[4 + c] * v;
                actual.at(x, y)[c] = value;
                expected.at(x, y)[c] = float(reference);
                max_value = std::max(max_value, double(value));
                max_relative = std::max(max_relative, std::fabs(value - reference) / std::max(1.0, std::fabs(reference)));
            }
        }
    // Half floats keep 11 significant bits: relative error <= 2^-11 after rounding, plus the
    // interpolation error of uv, well inside 1e-3. Float targets: 1e-5.
    const double tolerance = format == rhi::Format::RGBA16Float ? 1e-3 : 1e-5;
    t.metric_at_most(std::string(name) + ".max_relative_error", max_relative, tolerance);
    // The largest reference value is 1000 * 31/32 + ...: values far above 1 must survive.
    t.metric_at_least(std::string(name) + ".max_value", max_value, 900.0);
    t.keep_for_cross_backend(name, actual, 4, format == rhi::Format::RGBA16Float ? 1.0 : 0.01, 0.0, 1.0f / 1600.0f);
}

}  // namespace

OPAL_CTS_TEST(hdr_rgba16f, "foundation.hdr_target_rgba16f",
              "RGBA16F off-screen target written with values > 1 and < 0, read back within half precision") {
    hdr_target(t, rhi::Format::RGBA16Float, "rgba16f");
}

OPAL_CTS_TEST(hdr_rgba32f, "foundation.hdr_target_rgba32f",
              "RGBA32F off-screen target written with values > 1 and < 0, read back within 1e-5 relative") {
    hdr_target(t, rhi::Format::RGBA32Float, "rgba32f");
}

OPAL_CTS_TEST(compute_hash, "foundation.compute_dispatch",
              "compute dispatch writing a storage buffer and a storage image, bit-exact against the CPU") {
    rhi::Device& device = t.device();
    rhi::HostCallScope scope(device);
    const uint32_t count = 1000, seed = 12345, grid_width = 40, grid_height = 24;
    const float scale = 0.0078125f, bias = -100.5f;  // exact in float with or without FMA
    rhi::BufferDesc buffer_desc;
    buffer_desc.size = count * sizeof(float);
    buffer_desc.usage = rhi::kBufferStorage | rhi::kBufferTransferSource | rhi::kBufferTransferDestination;
    std::vector<float> poison(count, -1.0f);
    rhi::Owned<rhi::Buffer> values;
    if (!t.check_ok(device.create_buffer(buffer_desc, poison.data(), &values), "create_buffer")) return;
    rhi::TextureDesc grid_desc;
    grid_desc.format = rhi::Format::RGBA32Float;
    grid_desc.width = grid_width;
    grid_desc.height = grid_height;
    grid_desc.usage = rhi::kTextureStorage | rhi::kTextureSampled;
    rhi::Owned<rhi::Texture> grid;
    if (!t.check_ok(device.create_texture(grid_desc, nullptr, &grid), "create_texture")) return;

    rhi::ComputePipelineDesc desc;
    desc.compute_shader = "diagnostics/shaders/integer_hash.comp";
    desc.bindings.slot_count = 2;
    desc.bindings.slots[0] = {0, rhi::BindingType::StorageBuffer, rhi::kStageCompute};
    desc.bindings.slots[1] = {1, rhi::BindingType::StorageTexture, rhi::kStageCompute, rhi::Format::RGBA32Float};
    desc.bindings.push_constant_bytes = 32;
    desc.bindings.push_constant_stages = rhi::kStageCompute;
    rhi::Owned<rhi::Pipeline> pipeline;
    if (!t.check_ok(device.create_compute_pipeline(desc, &pipeline), "create_compute_pipeline")) return;

    struct {
        uint32_t counts[4];
        float affine[4];
    } constants = {{count, seed, grid_width, grid_height}, {scale, bias, 0, 0}};
    rhi::CommandList* commands = nullptr;
    if (!t.check_ok(device.begin_standalone(&commands), "begin_standalone")) return;
    commands->transition(*grid, rhi::TextureState::Storage);
    commands->set_pipeline(*pipeline);
    commands->bind_storage_buffer(0, *values, 0, buffer_desc.size);
    commands->bind_storage_texture(1, *grid, 0);
    commands->push_constants(&constants, sizeof(constants));
    commands->dispatch(5, 4, 1);  // 40 x 32 invocations: covers the grid and all 1000 values
    t.check_ok(commands->status(), "recording");
    t.check_ok(device.submit_and_wait(), "submit_and_wait");

    std::vector<float> gpu_values(count);
    if (!t.check_ok(device.read_buffer(*values, 0, gpu_values.data(), buffer_desc.size), "read_buffer")) return;
    uint32_t wrong_values = 0;
    for (uint32_t i = 0; i < count; ++i) {
        const float reference = float(integer_hash(i + seed) & 0xFFFFu) * scale + bias;
        wrong_values += std::memcmp(&reference, &gpu_values[i], 4) != 0;
    }
    t.metric_at_most("buffer_values_not_bit_exact", wrong_values, 0);

    std::vector<float> texels(size_t(grid_width) * grid_height * 4);
    if (!t.check_ok(device.read_texture(*grid, 0, 0, texels.data(), texels.size() * 4), "read_texture")) return;
    uint32_t wrong_texels = 0;
    tools::Image image(grid_width, grid_height);
    for (uint32_t y = 0; y < grid_height; ++y)
        for (uint32_t x = 0; x < grid_width; ++x) {
            const float reference[4] = {float(x), float(y), float(x) * float(y), float(integer_hash(x + grid_width * y) & 0xFFu)};
            const float* texel = &texels[(size_t(y) * grid_width + x) * 4];
            wrong_texels += std::memcmp(reference, texel, sizeof(reference)) != 0;
            std::memcpy(image.at(x, y), texel, sizeof(reference));
        }
    t.metric_at_most("image_texels_not_bit_exact", wrong_texels, 0);
    t.keep_for_cross_backend("grid", image, 4, 0.0, 0.0, 1.0f / 1000.0f);
}

OPAL_CTS_TEST(host_depth_sampling, "foundation.host_depth_sampling",
              "a pass samples the host's depth target and linearises it through the inverse projection") {
    hosts::Host& host = t.host();
    rhi::Device& device = t.device();
    const uint32_t width = 96, height = 64;
    if (!t.check(host.create_targets(width, height, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    const Camera camera = make_camera(host.type(), DepthConvention::Standard, width, height);
    // The host writes depths of known view distances between the planes.
    std::vector<float> host_depth(size_t(width) * height);
    for (uint32_t y = 0; y < height; ++y)
        for (uint32_t x = 0; x < width; ++x) {
            const double distance = 0.6 + 18.0 * (double(x) / (width - 1)) * (0.25 + 0.75 * double(y) / (height - 1));
            const size_t i = size_t(y) * width + x;
            host_depth[i] = float(window_depth_at(camera, distance));
        }
    const float black[4] = {0, 0, 0, 1};
    t.check(host.clear_targets(black, 1.0f), "clear_targets: " + host.error());
    t.check(host.write_depth(host_depth), "write_depth: " + host.error());

    rhi::HostCallScope scope(device);
    rhi::TextureDesc desc;
    desc.format = rhi::Format::R32Float;
    desc.width = width;
    desc.height = height;
    desc.usage = rhi::kTextureColorTarget | rhi::kTextureSampled;
    rhi::Owned<rhi::Texture> output;
    rhi::Owned<rhi::Sampler> sampler;
    if (!t.check_ok(device.create_texture(desc, nullptr, &output), "create_texture")) return;
    rhi::SamplerDesc sampler_desc;
    sampler_desc.min_filter = sampler_desc.mag_filter = rhi::Filter::Nearest;
    if (!t.check_ok(device.create_sampler(sampler_desc, &sampler), "create_sampler")) return;
    rhi::BindingLayout bindings;
    bindings.slot_count = 1;
    bindings.slots[0] = {1, rhi::BindingType::SampledTexture, rhi::kStageFragment};
    bindings.push_constant_bytes = 48;
    bindings.push_constant_stages = rhi::kStageFragment;
    rhi::Owned<rhi::Pipeline> pipeline;
    if (!make_fullscreen_pipeline(t, "diagnostics/shaders/linearize_depth.frag", rhi::Format::R32Float, bindings, &pipeline))
        return;

    core::Mat4 inverse;
    core::mat4_invert(camera.projection, &inverse);
    float constants[12];
    for (int c = 0; c < 4; ++c) {
        constants[c] = inverse.m[c * 4 + 2];
        constants[4 + c] = inverse.m[c * 4 + 3];
    }
    constants[8] = camera.zero_to_one ? 1.0f : 2.0f;
    constants[9] = camera.zero_to_one ? 0.0f : -1.0f;
    constants[10] = constants[11] = 0.0f;

    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return;
    const opal_frame_desc frame_desc = make_frame_desc(camera, targets);
    rhi::Frame frame;
    if (t.check_ok(device.begin_frame(frame_desc, &frame), "begin_frame")) {
        frame.commands->transition(*frame.targets.depth, rhi::TextureState::Sampled);
        rhi::RenderPassDesc pass;
        pass.color_count = 1;
        pass.colors[0].texture = output.get();
        pass.colors[0].load = rhi::LoadOp::Clear;
        frame.commands->begin_render_pass(pass);
        frame.commands->set_pipeline(*pipeline);
        frame.commands->bind_texture(1, *frame.targets.depth, *sampler);
        frame.commands->push_constants(constants, sizeof(constants));
        frame.commands->draw(3, 1, 0, 0);
        frame.commands->end_render_pass();
        t.check_ok(frame.commands->status(), "recording");
        t.check_ok(device.end_frame(), "end_frame");
    }
    t.check(host.end_frame(), "host end_frame: " + host.error());

    std::vector<float> result(size_t(width) * height);
    if (!t.check_ok(device.read_texture(*output, 0, 0, result.data(), result.size() * 4), "read_texture")) return;
    double max_relative = 0;
    for (size_t i = 0; i < result.size(); ++i) {
        // Reference: the float depth the host stored, linearised in double precision.
        const double depth = host_depth[i];
        const double ndc = camera.zero_to_one ? depth : depth * 2.0 - 1.0;
        const double n = camera.near_plane, f = camera.far_plane;
        const double reference = camera.zero_to_one ? (n * f) / (f - ndc * (f - n)) : (2.0 * n * f) / (f + n - ndc * (f - n));
        max_relative = std::max(max_relative, std::fabs(result[i] - reference) / reference);
    }
    // float32 linearisation of a float32 depth: about 1e-4 relative near the far plane.
    t.metric_at_most("linear_depth_max_relative_error", max_relative, 1e-3);
    t.keep_for_cross_backend("linear_depth", tools::image_from_scalar(width, height, result, 1.0f / 20.0f, 0), 1, 1e-3, 0.0);
}

}  // namespace opal::cts
