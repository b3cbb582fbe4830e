// ParticleFX detail volumes from the host's own GPU texture (opal_particles.h,
// opal_particle_renderer_set_detail_texture): the host's 3D texture against the same texels
// uploaded through opal_particle_renderer_set_detail_volume, neutral and R-only host textures,
// a GL texture deleted under the renderer, and the refusals. Every case runs on each backend.
#include "particle_cts_common.h"

#include <opal/opal_gl.h>
#include <opal/opal_particles.h>
#include <opal/opal_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

namespace opal::cts {
namespace {

using namespace particle_cts;

constexpr uint32_t kW = 16, kH = 8, kD = 4;
// (v, heat x, heat y) per texel, every value a multiple of 1/64 (exact in half precision, so
// the RGBA16F and RGBA32F host textures and Opal's own RGBA16F volume hold the same numbers):
// v in [0.25, 1.75], heat in [-1, 1].
std::vector<float> detail_texels() {
    std::vector<float> texels(size_t(kW) * kH * kD * 3);
    uint32_t state = 2024u;
    auto next = [&state](int range) {
        state = state * 1664525u + 1013904223u;
        return int((state >> 8) % uint32_t(range));
    };
    for (size_t i = 0; i < texels.size(); i += 3) {
        texels[i] = float(16 + next(97)) / 64.0f;
        texels[i + 1] = float(next(129) - 64) / 64.0f;
        texels[i + 2] = float(next(129) - 64) / 64.0f;
    }
    return texels;
}

// `rgb` as RGBA (alpha 1, as Opal's own volume stores it).
std::vector<float> with_alpha(const std::vector<float>& rgb) {
    std::vector<float> rgba(rgb.size() / 3 * 4);
    for (size_t i = 0, j = 0; i < rgb.size(); i += 3, j += 4) {
        rgba[j] = rgb[i];
        rgba[j + 1] = rgb[i + 1];
        rgba[j + 2] = rgb[i + 2];
        rgba[j + 3] = 1.0f;
    }
    return rgba;
}

opal_particle_detail_texture_desc texture_desc(const hosts::HostTexture& texture) {
    opal_particle_detail_texture_desc desc;
    opal_particle_detail_texture_desc_defaults(&desc);
    desc.gl_texture = texture.gl_texture;
    desc.vk_image = texture.vk_image;
    desc.vk_image_view = texture.vk_image_view;
    desc.vk_format = texture.vk_format;
    desc.vk_layout = texture.vk_layout;
    desc.width = texture.width;
    desc.height = texture.height;
    desc.depth = texture.depth;
    return desc;
}

hosts::HostTexture make_texture(TestContext& t, uint32_t w, uint32_t h, uint32_t d, hosts::VolumeFormat format,
                                const std::vector<float>& texels, bool flat = false) {
    hosts::HostTexture texture = t.host().create_texture_3d(w, h, d, format, texels.data(), flat);
    t.check(texture.valid(), "host create_texture_3d: " + t.host().error());
    return texture;
}

// `as_resource`: through desc.texture (an opal_host_texture with the backend's struct chained)
// instead of the desc's own handle fields.
bool set_texture(TestContext& t, opal_particle_renderer renderer, const hosts::HostTexture& texture,
                 bool as_resource = false) {
    opal_particle_detail_texture_desc desc = texture_desc(texture);
    opal_gl_texture gl = {{OPAL_STRUCTURE_TYPE_GL_TEXTURE, sizeof(opal_gl_texture), nullptr}, uint32_t(texture.gl_texture),
                          0};
    opal_vulkan_texture vk = {{OPAL_STRUCTURE_TYPE_VULKAN_TEXTURE, sizeof(opal_vulkan_texture), nullptr},
                              reinterpret_cast<VkImage>(uintptr_t(texture.vk_image)),
                              reinterpret_cast<VkImageView>(uintptr_t(texture.vk_image_view)), VkFormat(texture.vk_format),
                              VkImageLayout(texture.vk_layout)};
    opal_host_texture resource = {{OPAL_STRUCTURE_TYPE_HOST_TEXTURE, sizeof(opal_host_texture),
                                   texture.gl_texture ? static_cast<const void*>(&gl) : &vk},
                                  OPAL_HOST_TEXTURE_TYPE_3D, texture.width, texture.height, texture.depth};
    if (as_resource) {
        opal_particle_detail_texture_desc_defaults(&desc);
        desc.texture = &resource;
    }
    return t.check_ok(opal_particle_renderer_set_detail_texture(renderer, &desc),
                      as_resource ? "opal_particle_renderer_set_detail_texture (host resource)"
                                  : "opal_particle_renderer_set_detail_texture");
}

bool set_volume(TestContext& t, opal_particle_renderer renderer, const std::vector<float>& texels, uint32_t channels,
                uint32_t w = kW, uint32_t h = kH, uint32_t d = kD) {
    return set_volume_texels(t, renderer, texels, channels, w, h, d);
}

// Fraction of the values of `a` and `b` whose bits differ.
double differing_fraction(const tools::Image& a, const tools::Image& b) {
    if (a.rgba.size() != b.rgba.size() || a.rgba.empty()) return 1.0;
    size_t differing = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i) differing += std::memcmp(&a.rgba[i], &b.rgba[i], sizeof(float)) != 0;
    return double(differing) / double(a.rgba.size());
}

Batch fire_batch() {
    Batch batch;
    batch.add(-0.8f, 0.1f, -6.0f, 1.0f, 1.5f, 0.0f, 2600.0f);
    batch.add(0.7f, -0.3f, -5.5f, 0.9f, 1.0f, 0.0f, 2300.0f);
    return batch;
}

// The pictures the detail volume decides: detailed smoke, detailed fire (full and half
// resolution) and a shimmer of the pattern by the volume's heat.
std::vector<tools::Image> detail_pictures(TestContext& t, opal_particle_renderer renderer, const Camera& camera) {
    std::vector<tools::Image> pictures;
    const Batch smoke = smoke_batch(), fire = fire_batch();
    opal_particle_draw_desc desc = draw_desc(smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, Lighting());
    desc.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    desc.detail_opacity = 0.9f;
    desc.detail_time = 0.3f;
    desc.detail_size = 0.7f;
    desc.detail_phase = kPhases;
    pictures.push_back(clear_and_render(t, renderer, camera, desc));
    opal_particle_draw_desc hot = draw_desc(fire, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL_PERSPECTIVE, fire_lighting());
    hot.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    hot.detail_opacity = 0.5f;
    hot.detail_temperature = 600.0f;
    hot.detail_time = 0.61f;
    hot.detail_phase = kPhases;
    pictures.push_back(clear_and_render(t, renderer, camera, hot));
    hot.resolution_divisor = 2;
    pictures.push_back(clear_and_render(t, renderer, camera, hot));
    Batch storage;
    const opal_particle_draw_desc heat = full_view_heat(storage);
    draw_pattern(t, renderer, camera);
    render(t, renderer, camera, heat);
    shimmer(t, renderer, camera, 2.0f);
    pictures.push_back(read_color(t));
    return pictures;
}

const char* const kPictureNames[4] = {"smoke", "fire", "fire_half", "shimmer"};

// The last error's message contains `text`.
bool message_names(TestContext& t, const char* text, const std::string& what) {
    const char* message = opal_get_last_error_message();
    return t.check(message && std::strstr(message, text) != nullptr,
                   what + ": the message \"" + (message ? message : "") + "\" does not name " + text);
}

}  // namespace

OPAL_CTS_TEST(particle_host_texture_same_texels, "particle_host_texture.same_texels_as_cpu_volume",
              "a host 3D texture (RGBA16F and RGBA32F, 16x8x4) holding the texels of a CPU volume set through "
              "set_detail_volume renders the same detailed smoke, fire (full and half resolution) and heat "
              "shimmer: RGBA16F bit for bit, RGBA32F <= 1e-3 (the fraction of differing values reported); the "
              "procedural volume's pictures differ by >= 0.005") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const std::vector<float> texels = detail_texels();
    if (!set_volume(t, renderer, texels, 3)) return;
    const std::vector<tools::Image> expected = detail_pictures(t, renderer, camera);
    const std::vector<float> rgba = with_alpha(texels);
    // RGBA16F through the desc's handle fields and as a host resource; RGBA32F as a resource.
    const struct {
        hosts::VolumeFormat format;
        bool as_resource;
        const char* prefix;
    } forms[3] = {{hosts::VolumeFormat::RGBA16F, false, "rgba16f_"},
                  {hosts::VolumeFormat::RGBA16F, true, "rgba16f_resource_"},
                  {hosts::VolumeFormat::RGBA32F, true, "rgba32f_"}};
    for (const auto& form : forms) {
        const hosts::VolumeFormat format = form.format;
        const std::string prefix = form.prefix;
        const hosts::HostTexture texture = make_texture(t, kW, kH, kD, format, rgba);
        if (!texture.valid() || !set_texture(t, renderer, texture, form.as_resource)) return;
        const std::vector<tools::Image> actual = detail_pictures(t, renderer, camera);
        // RGBA16F holds the very bits Opal's own volume holds, sampled the same way: bit for
        // bit. RGBA32F holds the same values; its filtering may round otherwise on some GPUs.
        const bool same_bits = format == hosts::VolumeFormat::RGBA16F;
        for (size_t k = 0; k < actual.size(); ++k) {
            t.compare_image(prefix + kPictureNames[k], actual[k], expected[k], 4, same_bits ? 0.0 : 1e-3, 0.0);
            t.metric_at_most(prefix + kPictureNames[k] + "_differing_bits_fraction",
                             differing_fraction(actual[k], expected[k]), same_bits ? 0.0 : 1.0);
        }
        // Replace it before the host frees it (the renderer must not sample a freed texture).
        if (!set_volume(t, renderer, texels, 3)) return;
        t.host().destroy_texture_3d(texture);
    }
    // The texels decide these pictures: the procedural volume gives other ones (so the
    // comparisons above can fail).
    opal_particle_detail_volume_desc procedural;
    opal_particle_detail_volume_desc_defaults(&procedural);
    if (!t.check_ok(opal_particle_renderer_set_detail_volume(renderer, &procedural),
                    "opal_particle_renderer_set_detail_volume (procedural)"))
        return;
    const std::vector<tools::Image> other = detail_pictures(t, renderer, camera);
    for (size_t k = 0; k < other.size(); ++k)
        t.metric_at_least(std::string("procedural_") + kPictureNames[k] + "_differs_by", max_difference(other[k], expected[k]),
                          0.005);
    t.keep_for_cross_backend("host_texture_smoke", expected[0], 4, kCrossBackendTolerance, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_host_texture_neutral, "particle_host_texture.neutral_and_r_only",
              "a constant v = 1 host texture (R16F, R only) renders smoke (w = 0.7) and fire (detail_temperature "
              "500 K) bit for bit as the CPU constant v = 1 volume and within 1e-6 of no detail; an R-only host "
              "texture (R32F and R16F) reads G = B = 0: heat through it, then a shimmer of strength 5, leaves the "
              "host scene bit for bit, while the procedural volume's heat changes it by >= 0.01") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const Batch smoke = smoke_batch(), fire = fire_batch();
    const std::vector<float> ones(size_t(8) * 8 * 4, 1.0f);
    if (!set_volume(t, renderer, ones, 1, 8, 8, 4)) return;
    std::vector<opal_particle_draw_desc> descs;
    for (int k = 0; k < 2; ++k) {
        opal_particle_draw_desc desc = draw_desc(k == 0 ? smoke : fire, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL,
                                                 k == 0 ? Lighting() : fire_lighting());
        desc.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
        desc.detail_opacity = 0.7f;
        desc.detail_temperature = 500.0f;
        desc.detail_time = 0.37f;
        desc.detail_phase = kPhases;
        descs.push_back(desc);
    }
    std::vector<tools::Image> cpu_neutral, unperturbed;
    for (const opal_particle_draw_desc& desc : descs) {
        cpu_neutral.push_back(clear_and_render(t, renderer, camera, desc));
        opal_particle_draw_desc plain = desc;
        plain.detail_mode = OPAL_PARTICLE_DETAIL_MODE_NONE;
        unperturbed.push_back(clear_and_render(t, renderer, camera, plain));
    }
    const hosts::HostTexture neutral = make_texture(t, 8, 8, 4, hosts::VolumeFormat::R16F, ones);
    if (!neutral.valid() || !set_texture(t, renderer, neutral)) return;
    for (size_t k = 0; k < descs.size(); ++k) {
        const std::string name = k == 0 ? "smoke" : "fire";
        const tools::Image actual = clear_and_render(t, renderer, camera, descs[k]);
        t.compare_image(name + "_neutral_host_vs_cpu_volume", actual, cpu_neutral[k], 4, 0.0, 0.0);
        t.compare_image(name + "_neutral_host_vs_no_detail", actual, unperturbed[k], 4, 1e-6, 0.0);
    }

    // No heat offset from R-only textures: the heat layer is 0, so the shimmer writes nothing.
    Batch storage;
    const opal_particle_draw_desc heat = full_view_heat(storage);
    std::vector<float> varied(size_t(kW) * kH * kD);
    for (size_t i = 0; i < varied.size(); ++i) varied[i] = 0.5f + float(i % 7) / 8.0f;
    const hosts::VolumeFormat formats[2] = {hosts::VolumeFormat::R32F, hosts::VolumeFormat::R16F};
    for (hosts::VolumeFormat format : formats) {
        const std::string name = format == hosts::VolumeFormat::R32F ? "r32f" : "r16f";
        const hosts::HostTexture r_only = make_texture(t, kW, kH, kD, format, varied);
        if (!r_only.valid() || !set_texture(t, renderer, r_only)) return;
        const tools::Image scene = draw_pattern(t, renderer, camera);
        render(t, renderer, camera, heat);
        shimmer(t, renderer, camera, 5.0f);
        t.compare_image(name + "_no_heat_offset", read_color(t), scene, 4, 0.0, 0.0);
        if (!set_texture(t, renderer, neutral)) return;
        t.host().destroy_texture_3d(r_only);
    }
    // The same heat through the procedural volume does move the scene (the test can fail).
    opal_particle_detail_volume_desc procedural;
    opal_particle_detail_volume_desc_defaults(&procedural);
    if (!t.check_ok(opal_particle_renderer_set_detail_volume(renderer, &procedural),
                    "opal_particle_renderer_set_detail_volume (procedural)"))
        return;
    t.host().destroy_texture_3d(neutral);
    const tools::Image scene = draw_pattern(t, renderer, camera);
    render(t, renderer, camera, heat);
    shimmer(t, renderer, camera, 5.0f);
    t.metric_at_least("procedural_heat_changes_scene_by", max_difference(read_color(t), scene), 0.01);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_host_texture_lifetime, "particle_host_texture.lifetime",
              "GL: after the host deletes its texture, every render that reads the volume (detailed at full and "
              "half resolution) returns INVALID_STATE naming the texture and leaves the frame bit for bit (a plain "
              "render still draws), until set_detail_volume replaces it (then the CPU volume's picture, bit for bit). Both "
              "backends: a host texture replaced by set_detail_volume may be freed by the host, and the renderer "
              "draws on") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const std::vector<float> texels = detail_texels();
    const Batch smoke = smoke_batch();
    opal_particle_draw_desc detailed = draw_desc(smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, Lighting());
    detailed.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    detailed.detail_opacity = 0.8f;
    detailed.detail_phase = kPhases;
    if (!set_volume(t, renderer, texels, 3)) return;
    const tools::Image cpu = clear_and_render(t, renderer, camera, detailed);

    hosts::HostTexture texture = make_texture(t, kW, kH, kD, hosts::VolumeFormat::RGBA16F, with_alpha(texels));
    if (!texture.valid() || !set_texture(t, renderer, texture)) return;
    t.metric_at_most("host_texture_vs_cpu_max_diff", max_difference(clear_and_render(t, renderer, camera, detailed), cpu),
                     1e-3);
    if (!t.is_vulkan()) {
        const tools::Image scene = draw_pattern(t, renderer, camera);  // while the texture lives
        t.host().destroy_texture_3d(texture);
        // Every render that reads the detail volume fails now, before it draws (detailed at full
        // and half resolution); a plain render (the lean variant, no volume bound) still draws.
        const opal_particle_draw_desc cases[2] = {detailed, [&] {
                                                      opal_particle_draw_desc d = detailed;
                                                      d.resolution_divisor = 2;
                                                      return d;
                                                  }()};
        const char* const names[2] = {"detailed", "detailed_half"};
        for (int k = 0; k < 2; ++k) {
            in_frame(t, camera, [&](const opal_frame_desc& frame) {
                const opal_result result = opal_particle_renderer_render(renderer, &frame, &cases[k]);
                t.check(result == OPAL_ERROR_INVALID_STATE,
                        std::string(names[k]) + ": a render after the host deleted its detail texture must be "
                        "INVALID_STATE, got " + opal_result_string(result));
                message_names(t, ("GL texture " + std::to_string(texture.gl_texture)).c_str(), names[k]);
                return true;
            });
            t.compare_image(std::string("frame_untouched_") + names[k], read_color(t), scene, 4, 0.0, 0.0);
        }
        opal_particle_draw_desc plain = detailed;
        plain.detail_mode = OPAL_PARTICLE_DETAIL_MODE_NONE;
        in_frame(t, camera, [&](const opal_frame_desc& frame) {
            return t.check_ok(opal_particle_renderer_render(renderer, &frame, &plain),
                              "a plain render after the host deleted its detail texture");
        });
        // set_detail_volume makes the renderer whole again.
        if (!set_volume(t, renderer, texels, 3)) return;
        t.compare_image("after_set_detail_volume", clear_and_render(t, renderer, camera, detailed), cpu, 4, 0.0, 0.0);
    } else {
        if (!set_volume(t, renderer, texels, 3)) return;
        t.host().destroy_texture_3d(texture);
    }
    // Replaced, then freed by the host: the renderer no longer uses it.
    texture = make_texture(t, kW, kH, kD, hosts::VolumeFormat::RGBA32F, with_alpha(texels));
    if (!texture.valid() || !set_texture(t, renderer, texture)) return;
    if (!set_volume(t, renderer, texels, 3)) return;
    t.host().destroy_texture_3d(texture);
    t.compare_image("replaced_then_freed", clear_and_render(t, renderer, camera, detailed), cpu, 4, 0.0, 0.0);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

OPAL_CTS_TEST(particle_host_texture_refusals, "particle_host_texture.refusals",
              "set_detail_texture refuses, with the documented error and a message naming the field: GL a 2D "
              "texture, a name that is no texture, a size other than the texture's, an integer (R32UI) texture, "
              "Vulkan fields on GL; Vulkan a missing image or view, a zero size, a layout other than "
              "SHADER_READ_ONLY_OPTIMAL/GENERAL, a depth, integer, multi-planar or unknown format, a size beyond "
              "the device's 3D limit, a GL name. After each the previous "
              "volume stays: the detailed picture is unchanged bit for bit") {
    if (!make_targets(t, kSize)) return;
    opal_particle_renderer renderer = create_renderer(t);
    if (!renderer) return;
    const Camera camera = standard_camera(t);
    const std::vector<float> texels = detail_texels();
    if (!set_volume(t, renderer, texels, 3)) return;
    const Batch smoke = smoke_batch();
    opal_particle_draw_desc detailed = draw_desc(smoke, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, Lighting());
    detailed.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
    detailed.detail_opacity = 0.8f;
    detailed.detail_phase = kPhases;
    const tools::Image before = clear_and_render(t, renderer, camera, detailed);

    const hosts::HostTexture good = make_texture(t, kW, kH, kD, hosts::VolumeFormat::RGBA16F, with_alpha(texels));
    if (!good.valid()) return;
    uint32_t refusals = 0;
    auto refused = [&](const opal_particle_detail_texture_desc& desc, opal_result expected, uint32_t id,
                       const char* field, const std::string& what) {
        const opal_result result = opal_particle_renderer_set_detail_texture(renderer, &desc);
        const bool ok = t.check(result == expected, what + ": expected " + opal_result_string(expected) + ", got " +
                                                        opal_result_string(result)) &&
                        t.check(opal_get_last_message_id() == id,
                                what + ": message id " + std::to_string(opal_get_last_message_id()) + ", expected " +
                                    std::to_string(id)) &&
                        message_names(t, field, what);
        refusals += ok ? 1u : 0u;
    };
    uint32_t expected_refusals = 0;
    if (!t.is_vulkan()) {
        std::vector<float> flat_texels(size_t(kW) * kH * 4, 1.0f);
        const hosts::HostTexture flat = make_texture(t, kW, kH, 1, hosts::VolumeFormat::RGBA16F, flat_texels, true);
        std::vector<float> integers(size_t(kW) * kH * kD, 3.0f);
        const hosts::HostTexture integer = make_texture(t, kW, kH, kD, hosts::VolumeFormat::R32UI, integers);
        if (!flat.valid() || !integer.valid()) return;
        opal_particle_detail_texture_desc d = texture_desc(flat);
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_TYPE, "GL_TEXTURE_2D", "a 2D texture");
        d = texture_desc(good);
        d.gl_texture = 987654u;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_INVALID_HANDLE, "desc->gl_texture", "not a texture name");
        d = texture_desc(good);
        d.depth = kD + 1;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_SIZE, "16x8x4", "another size");
        d = texture_desc(integer);
        refused(d, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "GL_R32UI", "an integer texture");
        d = texture_desc(good);
        d.vk_image_view = 5;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND, "desc->vk_image_view", "a Vulkan view on GL");
        d = texture_desc(good);
        d.gl_texture = 0;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "desc->gl_texture", "no name");
        expected_refusals = 6;
        t.host().destroy_texture_3d(flat);
        t.host().destroy_texture_3d(integer);
        // Width, height and depth 0 mean "as GL reports": accepted (then replaced below).
        d = texture_desc(good);
        d.width = d.height = d.depth = 0;
        t.check_ok(opal_particle_renderer_set_detail_texture(renderer, &d), "set_detail_texture with size 0 (queried)");
        if (!set_volume(t, renderer, texels, 3)) return;
    } else {
        std::vector<float> integers(size_t(kW) * kH * kD, 3.0f);
        const hosts::HostTexture integer = make_texture(t, kW, kH, kD, hosts::VolumeFormat::R32UI, integers);
        if (!integer.valid()) return;
        opal_particle_detail_texture_desc d = texture_desc(good);
        d.vk_image_view = 0;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "desc->vk_image_view", "no view");
        d = texture_desc(good);
        d.vk_image = 0;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_NULL_ARGUMENT, "desc->vk_image", "no image");
        d = texture_desc(good);
        d.height = 0;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ZERO_SIZE, "desc->height", "zero height");
        d = texture_desc(good);
        d.vk_layout = 7;  // VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->vk_layout", "a transfer layout");
        d = texture_desc(good);
        d.vk_format = 126;  // VK_FORMAT_D32_SFLOAT
        refused(d, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "desc->vk_format", "a depth format");
        d = texture_desc(integer);
        refused(d, OPAL_ERROR_UNSUPPORTED, OPAL_MESSAGE_UNSUPPORTED_FORMAT, "desc->vk_format", "an integer format");
        d = texture_desc(good);
        d.vk_format = 0;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_PARTICLE_DETAIL_TEXTURE_FORMAT_UNDEFINED, "desc->vk_format",
                "VK_FORMAT_UNDEFINED");
        d = texture_desc(good);
        d.vk_format = 1000156000;  // VK_FORMAT_G8B8G8R8_422_UNORM: needs a YCbCr conversion
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->vk_format", "a multi-planar format");
        d.vk_format = 12345;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->vk_format", "no VkFormat");
        d = texture_desc(good);
        d.width = 1u << 20;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_HOST_TEXTURE_EXTENT, "desc->width", "beyond the 3D limit");
        d = texture_desc(good);
        d.gl_texture = 3;
        refused(d, OPAL_ERROR_INVALID_ARGUMENT, OPAL_MESSAGE_WRONG_BACKEND, "desc->gl_texture", "a GL name on Vulkan");
        expected_refusals = 11;
        t.host().destroy_texture_3d(integer);
        // GENERAL is accepted too (the host's image is in SHADER_READ_ONLY_OPTIMAL, so the
        // desc is replaced at once, before anything samples it).
        d = texture_desc(good);
        d.vk_layout = 1;  // VK_IMAGE_LAYOUT_GENERAL
        t.check_ok(opal_particle_renderer_set_detail_texture(renderer, &d), "set_detail_texture with GENERAL");
        if (!set_volume(t, renderer, texels, 3)) return;
    }
    t.metric_at_least("refusals_as_documented", double(refusals), double(expected_refusals));
    t.compare_image("previous_volume_stays", clear_and_render(t, renderer, camera, detailed), before, 4, 0.0, 0.0);
    t.host().destroy_texture_3d(good);
    t.check_ok(opal_particle_renderer_destroy(renderer), "opal_particle_renderer_destroy");
}

}  // namespace opal::cts
