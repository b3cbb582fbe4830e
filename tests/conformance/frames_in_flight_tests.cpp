// Frames in flight (opal_vulkan.h, FRAMES IN FLIGHT AND OBJECT LIFETIME): a host that records
// frame F+1 while the GPU still executes frame F, with Opal's transient targets changing every
// frame. Each case renders a sequence of frames pipelined over the host's three slots (each slot
// its own command buffer, fence and targets; a slot is reused only after its previous frame
// finished), then the same frames one at a time on a fresh renderer, and requires every
// pipelined image to equal its one-at-a-time twin bit for bit, with no validation message
// (the runner counts them; the Vulkan host runs synchronisation validation).
#include "particle_cts_common.h"

#include <opal/opal_particles.h>
#include <opal/opal_prt.h>
#include <opal/opal_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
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

// The frame descs of one host frame's Opal calls: the first call's, and the later calls' (on
// Vulkan each later call finds the images where the previous one left them: layout_before =
// layout_after). Not copyable: `later` points into it.
struct FrameCalls {
    FrameCalls(TestContext& t, const void* targets)
        : first(make_frame_desc(particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f), targets)), later(first) {
        if (!t.is_vulkan()) return;
        chained = *static_cast<const opal_vulkan_frame_targets*>(targets);
        chained.color.layout_before = chained.color.layout_after;
        chained.depth.layout_before = chained.depth.layout_after;
        later.header.next = &chained;
    }
    FrameCalls(const FrameCalls&) = delete;
    FrameCalls& operator=(const FrameCalls&) = delete;
    opal_frame_desc first;
    opal_frame_desc later;
    opal_vulkan_frame_targets chained = {};
};

// Heat + shimmer into the targets of `calls` (the frame's own or another slot's): the render at
// `divisor` (the frame's first call when `first`), then the shimmer.
bool heat_and_shimmer(TestContext& t, opal_particle_renderer renderer, const Batch& batch, const FrameCalls& calls,
                      uint32_t divisor, bool first) {
    opal_particle_draw_desc desc = draw_desc(batch, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, fire_lighting());
    desc.heat_weight = 1.0f;
    desc.resolution_divisor = divisor;
    opal_particle_heat_shimmer_desc shimmer;
    opal_particle_heat_shimmer_desc_defaults(&shimmer);
    shimmer.strength = 0.01f;
    return t.check_ok(opal_particle_renderer_render(renderer, first ? &calls.first : &calls.later, &desc),
                      "opal_particle_renderer_render") &&
           t.check_ok(opal_particle_renderer_apply_heat_shimmer(renderer, &calls.later, &shimmer),
                      "opal_particle_renderer_apply_heat_shimmer");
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
    const FrameCalls calls(t, targets);
    bool ok = heat_and_shimmer(t, renderer, batch, calls, spec.divisor, true);
    if (spec.second_divisor) ok = ok && heat_and_shimmer(t, renderer, batch, calls, spec.second_divisor, false);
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
    auto read_slot = [&](size_t frame) { pipelined[frame] = read_color(t); };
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

OPAL_CTS_TEST(frames_in_flight_two_target_sizes, "frames_in_flight.heat_into_two_target_sizes",
              "heat + shimmer into a 160x120 target, then into a 97x61 target, in one command buffer (the first "
              "heat target is still recorded when the second size is needed), at full and 1/2 resolution: both "
              "pictures equal the same work done in separate frames, bit for bit; 0 validation messages") {
    hosts::Host& host = t.host();
    if (!t.check(host.set_slot_count(std::max(2u, host.slot_count())), "set_slot_count: " + host.error())) return;
    const Batch batch = hot_batch();
    const float clear[4] = {0.2f, 0.25f, 0.3f, 1.0f};
    auto prepare = [&](uint32_t slot, uint32_t width, uint32_t height) {
        return t.check(host.select_slot(slot) &&
                           host.create_targets(width, height, hosts::ColorFormat::RGBA16F, hosts::DepthFormat::Depth32F) &&
                           host.clear_targets(clear, 1.0f),
                       "slot targets: " + host.error());
    };
    for (const uint32_t divisor : {1u, 2u}) {
        const std::string suffix = divisor == 1 ? "_full" : "_half";
        opal_particle_renderer renderer = create_renderer(t);
        if (!renderer || !prepare(1, 97, 61) || !prepare(0, 160, 120)) return;
        // Together: one frame of slot 0 that also draws into slot 1's targets.
        const void* own = host.begin_frame();
        if (!t.check(own != nullptr, "host begin_frame: " + host.error())) return;
        bool ok = heat_and_shimmer(t, renderer, batch, FrameCalls(t, own), divisor, true);
        const void* other = host.other_slot_targets(1);
        ok = t.check(other != nullptr, "other_slot_targets: " + host.error()) && ok &&
             heat_and_shimmer(t, renderer, batch, FrameCalls(t, other), divisor, true);
        if (!t.check(host.end_frame(), "host end_frame: " + host.error()) || !ok) return;
        const tools::Image together_large = read_color(t);
        host.select_slot(1);
        const tools::Image together_small = read_color(t);
        // Apart: each target in its own frame.
        opal_particle_renderer single = create_renderer(t);
        if (!single || !prepare(0, 160, 120)) return;
        const void* targets = host.begin_frame();
        ok = targets && heat_and_shimmer(t, single, batch, FrameCalls(t, targets), divisor, true);
        if (!t.check(host.end_frame(), "host end_frame: " + host.error()) || !ok) return;
        const tools::Image apart_large = read_color(t);
        if (!prepare(1, 97, 61)) return;
        targets = host.begin_frame();
        ok = targets && heat_and_shimmer(t, single, batch, FrameCalls(t, targets), divisor, true);
        if (!t.check(host.end_frame(), "host end_frame: " + host.error()) || !ok) return;
        const tools::Image apart_small = read_color(t);
        host.select_slot(0);
        t.metric_at_most("large" + suffix + "_together_vs_apart_max_abs", max_difference(together_large, apart_large), 0.0);
        t.metric_at_most("small" + suffix + "_together_vs_apart_max_abs", max_difference(together_small, apart_small), 0.0);
        t.metric_at_least("small" + suffix + "_differs_from_clear", max_difference(together_small, [&] {
                              tools::Image cleared(97, 61);
                              for (size_t i = 0; i < cleared.rgba.size(); ++i) cleared.rgba[i] = clear[i % 4];
                              return cleared;
                          }()),
                          0.05);
        t.keep_for_cross_backend("small" + suffix, together_small, 4, 4.0 / 255.0, 0.01);
        opal_particle_renderer_destroy(single);
        opal_particle_renderer_destroy(renderer);
    }
}

// ---- frame scopes (opal.h, frame scopes) --------------------------------------------------------

// A lit sphere-ish fan of PRT transfer: a ring of triangles around a centre vertex at z = -6,
// facing the camera, with constant-but-distinct order-2 mono transfer per vertex.
struct PrtFan {
    std::vector<float> positions, transfer;
    std::vector<uint32_t> indices;
};

PrtFan make_fan() {
    PrtFan fan;
    const uint32_t ring = 24;
    fan.positions = {0.0f, 0.0f, -6.0f};
    for (uint32_t i = 0; i < ring; ++i) {
        const float a = 6.2831853f * float(i) / float(ring);
        fan.positions.insert(fan.positions.end(), {1.8f * std::cos(a), 1.4f * std::sin(a), -6.5f});
    }
    for (uint32_t i = 0; i < ring; ++i) fan.indices.insert(fan.indices.end(), {0u, 1 + i, 1 + (i + 1) % ring});
    for (uint32_t v = 0; v <= ring; ++v)
        fan.transfer.insert(fan.transfer.end(), {0.6f + 0.01f * float(v), 0.1f, 0.2f - 0.005f * float(v), 0.05f});
    return fan;
}

opal_prt_lighting create_fan_lighting(TestContext& t, const PrtFan& fan) {
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = fan.positions.data();
    desc.indices = fan.indices.data();
    desc.transfer = fan.transfer.data();
    desc.transfer_count = fan.transfer.size();
    desc.vertex_count = uint32_t(fan.positions.size() / 3);
    desc.triangle_count = uint32_t(fan.indices.size() / 3);
    desc.order = 2;
    desc.channels = 1;
    opal_prt_lighting lighting = nullptr;
    if (!t.check_ok(opal_prt_lighting_create(t.backend(), &desc, &lighting), "opal_prt_lighting_create")) return nullptr;
    const float light[12] = {1.0f, 0.9f, 0.8f, 0.2f, 0.1f, 0.0f, 0.3f, 0.3f, 0.2f, 0.1f, 0.2f, 0.4f};
    t.check_ok(opal_prt_lighting_set_sh(lighting, 2, light, 12), "opal_prt_lighting_set_sh");
    return lighting;
}

// PRT, then particles at 1/2 resolution with heat, then the shimmer: as three one-call frames
// (each chaining the previous call's layout_after on Vulkan) or inside one frame scope.
tools::Image prt_and_particles(TestContext& t, opal_prt_lighting lighting, opal_particle_renderer renderer,
                               bool scoped) {
    hosts::Host& host = t.host();
    const float clear[4] = {0.1f, 0.12f, 0.15f, 1.0f};
    t.check(host.clear_targets(clear, 1.0f), "clear_targets: " + host.error());
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return tools::Image();
    FrameCalls calls(t, targets);
    const opal_frame_desc& frame = calls.first;
    if (scoped) {
        t.check_ok(opal_frame_begin(t.backend(), &frame), "opal_frame_begin");
        calls.later.header.next = nullptr;  // the scope's targets
    }
    opal_prt_render_desc prt;
    opal_prt_render_desc_defaults(&prt);
    t.check_ok(opal_prt_lighting_render(lighting, &frame, &prt), "opal_prt_lighting_render");
    heat_and_shimmer(t, renderer, hot_batch(), calls, 2, false);
    if (scoped) t.check_ok(opal_frame_end(t.backend()), "opal_frame_end");
    t.check(host.end_frame(), "host end_frame: " + host.error());
    return read_color(t);
}

OPAL_CTS_TEST(frame_scope_prt_and_particles, "frame_scope.prt_and_particles",
              "PRT lighting, particles at 1/2 resolution with heat and the heat shimmer in one opal_frame_begin / "
              "opal_frame_end scope equal the same three calls as one-call frames, bit for bit; a scope with a "
              "refused call stays usable; 0 validation messages") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(96, 72, hosts::ColorFormat::RGBA16F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    const PrtFan fan = make_fan();
    opal_prt_lighting lighting = create_fan_lighting(t, fan);
    opal_particle_renderer renderer = create_renderer(t);
    if (!lighting || !renderer) return;
    const tools::Image separate = prt_and_particles(t, lighting, renderer, false);
    const tools::Image scoped = prt_and_particles(t, lighting, renderer, true);
    size_t lit = 0;
    for (size_t i = 0; i < separate.rgba.size(); i += 4) lit += separate.rgba[i] > 0.2f;
    t.metric_at_least("covered_pixels", double(lit), 500.0);
    t.metric_at_most("scoped_vs_separate_max_abs", max_difference(scoped, separate), 0.0);
    t.keep_for_cross_backend("scoped", scoped, 4, 4.0 / 255.0, 0.01);

    // Inside a scope: a refused call records nothing and the scope goes on; other targets are
    // refused; a second begin is refused; after the end there is no scope.
    const void* targets = host.begin_frame();
    const Camera camera = particle_camera(t, DepthConvention::Standard, 0.5f, 20.0f);
    opal_frame_desc frame = make_frame_desc(camera, targets);
    t.check_ok(opal_frame_begin(t.backend(), &frame), "opal_frame_begin");
    t.check(opal_frame_begin(t.backend(), &frame) == OPAL_ERROR_INVALID_STATE &&
                opal_get_last_message_id() == OPAL_MESSAGE_FRAME_SCOPE,
            "a second opal_frame_begin is INVALID_STATE (FRAME_SCOPE)");
    opal_prt_render_desc bad;
    opal_prt_render_desc_defaults(&bad);
    bad.exposure = -1.0f;
    t.check(opal_prt_lighting_render(lighting, &frame, &bad) == OPAL_ERROR_INVALID_ARGUMENT, "a refused render");
    std::vector<unsigned char> other(static_cast<const opal_struct_header*>(targets)->size);
    std::memcpy(other.data(), targets, other.size());
    other[other.size() - 1] ^= 0x01;  // the last byte of the struct (a size or frame field)
    opal_frame_desc moved = frame;
    moved.header.next = other.data();
    opal_prt_render_desc prt;
    opal_prt_render_desc_defaults(&prt);
    t.check(opal_prt_lighting_render(lighting, &moved, &prt) == OPAL_ERROR_INVALID_ARGUMENT &&
                opal_get_last_message_id() == OPAL_MESSAGE_FRAME_SCOPE,
            "other targets inside a scope are FRAME_SCOPE");
    t.check_ok(opal_prt_lighting_render(lighting, &frame, &prt), "opal_prt_lighting_render after refusals");
    t.check(opal_backend_destroy(t.backend()) == OPAL_ERROR_INVALID_STATE, "no backend destruction inside a scope");
    t.check_ok(opal_frame_end(t.backend()), "opal_frame_end");
    t.check(opal_frame_end(t.backend()) == OPAL_ERROR_INVALID_STATE &&
                opal_get_last_message_id() == OPAL_MESSAGE_FRAME_SCOPE,
            "opal_frame_end without a scope is INVALID_STATE (FRAME_SCOPE)");
    t.check(host.end_frame(), "host end_frame: " + host.error());
    opal_particle_renderer_destroy(renderer);
    opal_prt_lighting_destroy(lighting);
}

}  // namespace
}  // namespace opal::cts
