// Frames in flight (opal_vulkan.h, FRAMES IN FLIGHT AND OBJECT LIFETIME): a host that records
// frame F+1 while the GPU still executes frame F, with Opal's transient targets changing every
// frame. Each case renders a sequence of frames pipelined over the host's three slots (each slot
// its own command buffer, fence and targets; a slot is reused only after its previous frame
// finished), then the same frames one at a time on a fresh renderer, and requires every
// pipelined image to equal its one-at-a-time twin bit for bit, with no validation message
// (the runner counts them; the Vulkan host runs synchronisation validation).
#include "particle_cts_common.h"

#include <opal/opal_particles.h>
#include <opal/opal_vulkan.h>

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace opal::cts {
namespace {

using namespace particle_cts;

struct FrameSpec {
    uint32_t width, height;
    uint32_t divisor;
    uint32_t second_divisor = 0;  // non-zero: a second heat render + shimmer into the same command buffer
};

// Fire that writes heat, at the frame's resolution divisor, then the heat shimmer: every
// transient the renderer owns (reduced layers, block depth, heat, scene copy) is in use.
Batch hot_batch() {
    Batch batch;
    batch.add(-0.6f, 0.1f, -6.0f, 1.2f, 1.5f, 0.0f, 2600.0f);
    batch.add(0.7f, -0.3f, -5.5f, 0.9f, 1.0f, 0.0f, 1900.0f);
    batch.add(0.1f, 0.6f, -7.0f, 1.4f, 0.8f, 0.5f, 0.0f);
    return batch;
}

bool record_frame(TestContext& t, opal_particle_renderer renderer, const Batch& batch, const FrameSpec& spec) {
    hosts::Host& host = t.host();
    const float clear[4] = {0.2f, 0.25f, 0.3f, 1.0f};
    if (host.width() != spec.width || host.height() != spec.height) {
        if (!t.check(host.create_targets(spec.width, spec.height, hosts::ColorFormat::RGBA16F,
                                         hosts::DepthFormat::Depth32F),
                     "create_targets: " + host.error()))
            return false;
    }
    if (!t.check(host.clear_targets(clear, 1.0f), "clear_targets: " + host.error())) return false;
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return false;
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    const opal_frame_desc frame = make_frame_desc(camera, targets);
    // Every call into the same Vulkan frame after the first finds the images where the previous
    // one left them.
    opal_vulkan_frame_targets chained = {};
    opal_frame_desc later = frame;
    if (t.is_vulkan()) {
        chained = *static_cast<const opal_vulkan_frame_targets*>(targets);
        chained.color.layout_before = chained.color.layout_after;
        chained.depth.layout_before = chained.depth.layout_after;
        later.header.next = &chained;
    }
    Lighting lighting = fire_lighting();
    opal_particle_draw_desc desc = draw_desc(batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, lighting);
    desc.heat_weight = 1.0f;
    opal_particle_heat_shimmer_desc shimmer;
    opal_particle_heat_shimmer_desc_defaults(&shimmer);
    shimmer.strength = 0.01f;
    bool ok = true;
    const uint32_t divisors[2] = {spec.divisor, spec.second_divisor};
    for (uint32_t pass = 0; pass < 2 && ok && divisors[pass]; ++pass) {
        desc.resolution_divisor = divisors[pass];
        ok = t.check_ok(opal_particle_renderer_render(renderer, pass == 0 ? &frame : &later, &desc),
                        "opal_particle_renderer_render");
        ok = ok && t.check_ok(opal_particle_renderer_apply_heat_shimmer(renderer, &later, &shimmer),
                              "opal_particle_renderer_apply_heat_shimmer");
    }
    return ok;
}

// Renders `frames` pipelined over three slots and one at a time; compares each pair.
void run_sequence(TestContext& t, const std::vector<FrameSpec>& frames, const char* name) {
    hosts::Host& host = t.host();
    const Batch batch = hot_batch();
    if (!t.check(host.set_slot_count(hosts::Host::kMaxSlots), "set_slot_count: " + host.error())) return;
    const uint32_t slots = host.slot_count();

    std::vector<tools::Image> pipelined(frames.size());
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    auto read_slot = [&](size_t frame) {
        std::vector<float> rgba;
        if (!t.check(host.read_color(&rgba), "read_color: " + host.error())) return;
        tools::Image image(host.width(), host.height());
        if (rgba.size() == image.rgba.size()) image.rgba = rgba;
        pipelined[frame] = image;
    };
    bool ok = true;
    for (size_t f = 0; f < frames.size() && ok; ++f) {
        const uint32_t slot = uint32_t(f % slots);
        // Waits for the slot's previous frame (f - slots), whose image is read back first.
        ok = t.check(host.select_slot(slot), "select_slot: " + host.error());
        if (ok && f >= slots) read_slot(f - slots);
        ok = ok && record_frame(t, renderer, batch, frames[f]);
        ok = ok && t.check(host.end_frame_async(), "end_frame_async: " + host.error());
    }
    for (size_t f = frames.size() >= slots ? frames.size() - slots : 0; f < frames.size() && ok; ++f) {
        ok = t.check(host.select_slot(uint32_t(f % slots)), "select_slot: " + host.error());
        if (ok) read_slot(f);
    }
    // Destroyed while the last frames' objects may still wait in the release queue.
    opal_particle_renderer_destroy(renderer);
    host.select_slot(0);
    if (!ok) return;

    opal_particle_renderer single = create_renderer(t);
    if (!single) return;
    double largest = 0;
    for (size_t f = 0; f < frames.size(); ++f) {
        if (!record_frame(t, single, batch, frames[f]) || !t.check(host.end_frame(), "end_frame: " + host.error()))
            break;
        const tools::Image one = read_color(t);
        largest = std::max(largest, max_difference(pipelined[f], one));
        if (f == frames.size() - 1) t.keep_for_cross_backend(std::string(name) + "_last", one, 4, 4.0 / 255.0, 0.01);
    }
    opal_particle_renderer_destroy(single);
    t.metric_at_most(std::string(name) + "_pipelined_vs_one_at_a_time_max_abs", largest, 0.0);
}

OPAL_CTS_TEST(frames_in_flight_divisor_cycle, "frames_in_flight.divisor_cycle",
              "3 frames in flight, resolution divisor 1/2/4 changing every frame, fire with heat and the heat shimmer: "
              "every pipelined image equals the same frame rendered alone (bit for bit), 0 validation messages") {
    std::vector<FrameSpec> frames;
    for (uint32_t f = 0; f < 9; ++f) frames.push_back({160, 120, 1u << (f % 3)});
    run_sequence(t, frames, "divisor_cycle");
}

OPAL_CTS_TEST(frames_in_flight_resize, "frames_in_flight.resize",
              "3 frames in flight with the targets resized mid-run (160x120 -> 97x61) and the divisor cycling: every "
              "transient follows the new size while the old ones may still be in use; images equal the one-at-a-time "
              "frames bit for bit, 0 validation messages") {
    std::vector<FrameSpec> frames;
    for (uint32_t f = 0; f < 10; ++f) {
        const bool small = f >= 4;
        frames.push_back({small ? 97u : 160u, small ? 61u : 120u, 1u << (f % 3)});
    }
    run_sequence(t, frames, "resize");
}

OPAL_CTS_TEST(frames_in_flight_two_heat_sizes, "frames_in_flight.two_heat_sizes_one_command_buffer",
              "heat + shimmer twice into one command buffer, at full resolution (heat the target's size) and at 1/2 or "
              "1/4 (heat the reduced layer's size), 3 frames in flight: the first heat target is still recorded when "
              "the second is needed; images equal the one-at-a-time frames bit for bit, 0 validation messages") {
    std::vector<FrameSpec> frames;
    for (uint32_t f = 0; f < 6; ++f) frames.push_back({160, 120, 1, 2u << (f % 2)});
    run_sequence(t, frames, "two_heat_sizes");
}

}  // namespace
}  // namespace opal::cts
