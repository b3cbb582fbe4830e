// The fixture of the RHI tests on the real backends: per test, a headless host (GL: EGL or
// OSMesa as OPAL_GL_HOST picks; Vulkan: lavapipe or a GPU, with the validation layer), a
// core::Context and the RHI device created on the host's context or device. Every test ends with
// the device destroyed and no message from the host's debug layer (GL KHR_debug errors, Vulkan
// validation messages).
//
// Tests that are the same on every backend are TEST_P(RhiTest, ...) in rhi_test.cpp, which each
// backend's test binary instantiates for itself (Gl/RhiTest in gl_rhi_test.cpp, Vulkan/RhiTest in
// vulkan_rhi_test.cpp); tests of one backend's own behaviour use GlRhiTest or VulkanRhiTest there,
// this fixture on one backend.
#pragma once

#include "core/context.h"
#include "rhi/rhi.h"

#include "hosts/host.h"

#include <opal/opal_gl.h>
#include <opal/opal_vulkan.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace opal::test {

using core::Owned;

class RhiFixture : public ::testing::Test {
public:
    // The descs the device was created from (the one of this fixture's backend is filled); static
    // so that replacement loaders (captureless lambdas) in a test can reach the real ones.
    static const opal_gl_backend_desc& gl_desc() { return gl_desc_; }
    static const opal_vulkan_backend_desc& vulkan_desc() { return vulkan_desc_; }

protected:
    explicit RhiFixture(rhi::BackendKind kind) : kind_(kind) {}
    void SetUp() override;
    void TearDown() override;

    rhi::BackendKind kind() const { return kind_; }
    rhi::Device& device() { return *device_; }
    hosts::Host& host() { return *host_; }
    core::Context& context() { return *context_; }
    // The ids of every message the context logged since SetUp, in order.
    static const std::vector<uint32_t>& logged_ids() { return logged_ids_; }

    // A texture, expected to be created (nullptr and a test failure otherwise).
    Owned<rhi::Texture> texture(const rhi::TextureDesc& desc, const void* data = nullptr, size_t size = 0);
    // A 2D colour or depth target of `format`, also sampled.
    static rhi::TextureDesc target_desc(rhi::Format format, uint32_t width, uint32_t height);
    // fullscreen.vert + hdr_gradient.frag, optionally writing depth with an ALWAYS test.
    Owned<rhi::Pipeline> gradient_pipeline(rhi::Format format, rhi::CullMode cull = rhi::CullMode::None,
                                           rhi::Format depth = rhi::Format::Undefined);

    // fullscreen.vert + linearize_depth.frag into RGBA32F, sampling binding 1, with a depth
    // attachment of `depth` (Undefined: none).
    static rhi::GraphicsPipelineDesc linearize_pipeline_desc(rhi::Format depth = rhi::Format::Undefined);

    // begin_frame with `next` chained into the frame desc must fail with `result` and message `id`
    // and return no command list.
    void expect_begin_frame_fails(const void* next, core::Result result, uint32_t id, const char* text);
    // A frame in `host_targets` (the host's, from its begin_frame) whose recording fails: a second
    // begin_frame is refused, the colour target is cleared to (0.25, 0.5, 0.75, 1), a draw without
    // a pipeline fails, the pass is ended or (`end_pass` false) left open, and end_frame reports
    // the error, then that the frame is already ended.
    void fail_a_frame(const void* host_targets, bool end_pass);

    // How the host's depth is linearised in LinearizeHostDepth: with rows of the inverse of a
    // [-1, 1] (GL-style) or a [0, 1] (Vulkan-style) perspective projection. The sampled depth is
    // the same either way; the shader maps it to NDC z with the matching scale and offset.
    enum class DepthRange { NegativeOneToOne, ZeroToOne };
    // The host creates its targets (then runs `host_setup`, which may set host state on them) and
    // writes known depths with its own API calls; Opal samples that depth through a read-only
    // depth attachment in a host frame and writes the view distance. Asserts the depth sampled as
    // stored, the distances, and the host's depth left untouched.
    void linearize_host_depth(hosts::DepthFormat depth_format, DepthRange range,
                              const std::function<void()>& host_setup = {});

private:
    rhi::BackendKind kind_;
    std::unique_ptr<hosts::Host> host_;
    std::unique_ptr<core::Context> context_;
    Owned<rhi::Device> device_;
    static opal_gl_backend_desc gl_desc_;
    static opal_vulkan_backend_desc vulkan_desc_;
    static std::vector<uint32_t> logged_ids_;
};

// The fixture of the tests shared by all backends, instantiated once per backend.
class RhiTest : public RhiFixture, public ::testing::WithParamInterface<rhi::BackendKind> {
protected:
    RhiTest() : RhiFixture(GetParam()) {}
};

}  // namespace opal::test
