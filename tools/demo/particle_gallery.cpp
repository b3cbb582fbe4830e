#include "demo/particle_gallery.h"

#include "common/test_meshes.h"
#include "core/math.h"

#include <opal/opal_particles.h>
#include <opal/opal_prt.h>
#include <opal/opal_vulkan.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

namespace opal::demo {
namespace {

constexpr uint32_t kOrder = 4, kN = kOrder * kOrder;
constexpr double kStep = 1.0 / 60.0;  // the simulation's fixed time step
constexpr float kFov = 0.8f, kNear = 0.3f, kFar = 200.0f;
constexpr float kExposure = 1.6f;     // tone map: 1 - exp(-kExposure x), then sRGB
// Times of the explosion strip.
constexpr double kStripTimes[] = {0.3, 0.8, 1.5, 3.0, 5.0};

// The "engine's" scene: the explosion's ground point is the origin; an opaque box stands beside
// it with a corner inside the fireball. Sun and sky as the C example's (particles_host_gl.c).
constexpr float kBoxMin[3] = {0.0f, 0.0f, 0.35f}, kBoxMax[3] = {1.5f, 1.3f, 1.85f};
constexpr float kSunDirection[3] = {-0.45f, 0.8f, 0.4f};
constexpr float kSunIrradiance[3] = {3.2f, 3.0f, 2.6f};
constexpr float kSky[3] = {0.30f, 0.36f, 0.46f};
constexpr float kGroundAlbedo[3] = {0.30f, 0.33f, 0.28f}, kBoxAlbedo[3] = {0.55f, 0.56f, 0.60f};
// The dust's grey albedo 0.9 is given a sandy colour as a tint of the light it scatters.
constexpr float kSand[3] = {0.75f, 0.52f, 0.30f};

struct Layer {
    uint32_t kind = OPAL_PARTICLE_KIND_SCATTERING;
    std::vector<float> x, y, z, radius, extinction, albedo, temperature, phase;
    uint32_t count() const { return uint32_t(x.size()); }
};

struct Snapshot {
    double time = 0.0;
    std::array<Layer, OPAL_PARTICLE_EXPLOSION_LAYER_COUNT> layers;
};

struct ParticleData {
    tools::TestMesh mesh;
    std::vector<float> albedos, transfer, light;  // per-vertex RGB, order-kOrder transfer, 3 * kN
    std::vector<Snapshot> strip;
    Snapshot cut, single;  // hand-placed smoke for the comparison
};

// A face of the box: (cells + 1)^2 vertices from `origin` along u and v (u x v = the outward
// normal), counter-clockwise seen from outside.
void add_face(tools::TestMesh* m, const float origin[3], const float u[3], const float v[3], const float n[3],
              uint32_t cells) {
    const uint32_t base = m->vertex_count();
    for (uint32_t j = 0; j <= cells; ++j)
        for (uint32_t i = 0; i <= cells; ++i)
            for (int a = 0; a < 3; ++a) {
                m->positions.push_back(origin[a] + u[a] * float(i) / cells + v[a] * float(j) / cells);
                m->normals.push_back(n[a]);
            }
    for (uint32_t j = 0; j < cells; ++j)
        for (uint32_t i = 0; i < cells; ++i) {
            const uint32_t a = base + j * (cells + 1) + i, b = a + cells + 1;
            m->indices.insert(m->indices.end(), {a, a + 1, b + 1, a, b + 1, b});
        }
}

// Ground y = 0 over [-60, 60]^2 with cells graded from 0.19 m at the centre (the box's contact
// shadow) to 3.4 m at the rim, then the box's four sides and top.
tools::TestMesh make_mesh() {
    tools::TestMesh m;
    constexpr uint32_t kCells = 96;
    constexpr float kHalf = 60.0f;
    auto coordinate = [](uint32_t i) {
        const float s = 2.0f * float(i) / kCells - 1.0f;
        return kHalf * (0.15f * s + 0.85f * s * s * s);
    };
    for (uint32_t r = 0; r <= kCells; ++r)
        for (uint32_t c = 0; c <= kCells; ++c) {
            m.positions.insert(m.positions.end(), {coordinate(c), 0.0f, coordinate(r)});
            m.normals.insert(m.normals.end(), {0.0f, 1.0f, 0.0f});
        }
    for (uint32_t r = 0; r < kCells; ++r)
        for (uint32_t c = 0; c < kCells; ++c) {
            const uint32_t a = r * (kCells + 1) + c, b = a + kCells + 1;  // b: +z
            m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});  // CCW from above
        }
    const float* lo = kBoxMin;
    const float* hi = kBoxMax;
    const float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    const uint32_t cells = 12;
    {
        const float o[3] = {hi[0], lo[1], hi[2]}, u[3] = {0, 0, -dz}, v[3] = {0, dy, 0}, n[3] = {1, 0, 0};
        add_face(&m, o, u, v, n, cells);
    }
    {
        const float o[3] = {lo[0], lo[1], lo[2]}, u[3] = {0, 0, dz}, v[3] = {0, dy, 0}, n[3] = {-1, 0, 0};
        add_face(&m, o, u, v, n, cells);
    }
    {
        const float o[3] = {lo[0], lo[1], hi[2]}, u[3] = {dx, 0, 0}, v[3] = {0, dy, 0}, n[3] = {0, 0, 1};
        add_face(&m, o, u, v, n, cells);
    }
    {
        const float o[3] = {hi[0], lo[1], lo[2]}, u[3] = {-dx, 0, 0}, v[3] = {0, dy, 0}, n[3] = {0, 0, -1};
        add_face(&m, o, u, v, n, cells);
    }
    {
        const float o[3] = {lo[0], hi[1], hi[2]}, u[3] = {dx, 0, 0}, v[3] = {0, 0, -dz}, n[3] = {0, 1, 0};
        add_face(&m, o, u, v, n, cells);
    }
    return m;
}

std::string last_error(const char* call) { return std::string(call) + ": " + opal_get_last_error_message(); }

// Shadowed diffuse transfer of the scene and its light: a sky hemisphere plus the sun.
bool bake_scene(ParticleData* d, std::string* error) {
    d->mesh = make_mesh();
    const uint32_t ground_vertices = 97 * 97;
    for (uint32_t v = 0; v < d->mesh.vertex_count(); ++v)
        for (int a = 0; a < 3; ++a) d->albedos.push_back(v < ground_vertices ? kGroundAlbedo[a] : kBoxAlbedo[a]);
    opal_prt_bake_desc bake;
    std::memset(&bake, 0, sizeof(bake));
    bake.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    bake.header.size = sizeof(bake);
    bake.positions = d->mesh.positions.data();
    bake.normals = d->mesh.normals.data();
    bake.albedos = d->albedos.data();
    bake.indices = d->mesh.indices.data();
    bake.vertex_count = d->mesh.vertex_count();
    bake.triangle_count = d->mesh.triangle_count();
    bake.order = kOrder;
    bake.mode = OPAL_PRT_BAKE_MODE_SHADOWED;
    bake.rays_per_vertex = 256;
    bake.seed = 4;
    bake.channels = 1;
    d->transfer.resize(size_t(d->mesh.vertex_count()) * kN);
    if (opal_prt_bake_diffuse(&bake, d->transfer.data(), d->transfer.size()) != OPAL_OK)
        return *error = last_error("opal_prt_bake_diffuse"), false;
    const float up[3] = {0, 1, 0}, black[3] = {0, 0, 0};
    std::vector<float> sun(3 * kN);
    d->light.resize(3 * kN);
    if (opal_sh_project_hemisphere(kOrder, up, kSky, black, d->light.data(), 3 * kN) != OPAL_OK ||
        opal_sh_project_directional(kOrder, kSunDirection, kSunIrradiance, sun.data(), 3 * kN) != OPAL_OK)
        return *error = last_error("opal_sh_project"), false;
    for (uint32_t i = 0; i < 3 * kN; ++i) d->light[i] += sun[i];
    return true;
}

// Runs the preset at kStep and copies the particles at every time the gallery shows.
bool simulate(ParticleData* d, std::string* error) {
    opal_context_desc context_desc;
    opal_context_desc_defaults(&context_desc);
    opal_context context = nullptr;
    if (opal_context_create(&context_desc, &context) != OPAL_OK)
        return *error = last_error("opal_context_create"), false;
    opal_particle_explosion_desc desc;
    opal_particle_explosion_desc_defaults(&desc);
    desc.seed = 7;
    opal_particle_system systems[OPAL_PARTICLE_EXPLOSION_LAYER_COUNT] = {};
    bool ok = opal_particle_explosion_create(context, &desc, systems, OPAL_PARTICLE_EXPLOSION_LAYER_COUNT) == OPAL_OK;
    if (!ok) *error = last_error("opal_particle_explosion_create");
    std::vector<std::pair<long, Snapshot*>> wanted;
    d->strip.resize(std::size(kStripTimes));
    for (size_t i = 0; i < std::size(kStripTimes); ++i)
        wanted.push_back({std::lround(kStripTimes[i] / kStep), &d->strip[i]});
    long last = 0;
    for (const auto& w : wanted) last = std::max(last, w.first);
    for (long step = 1; ok && step <= last; ++step) {
        for (opal_particle_system s : systems)
            if (ok && opal_particle_system_step(s, kStep) != OPAL_OK)
                ok = false, *error = last_error("opal_particle_system_step");
        for (const auto& w : wanted) {
            if (!ok || w.first != step) continue;
            w.second->time = step * kStep;
            for (int l = 0; l < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++l) {
                opal_particle_view view;
                std::memset(&view, 0, sizeof(view));
                view.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
                view.header.size = sizeof(view);
                if (opal_particle_system_get_view(systems[l], &view) != OPAL_OK) {
                    ok = false, *error = last_error("opal_particle_system_get_view");
                    break;
                }
                Layer& layer = w.second->layers[l];
                layer.kind = view.kind;
                layer.x.assign(view.position_x, view.position_x + view.count);
                layer.y.assign(view.position_y, view.position_y + view.count);
                layer.z.assign(view.position_z, view.position_z + view.count);
                layer.radius.assign(view.radius, view.radius + view.count);
                layer.extinction.assign(view.extinction, view.extinction + view.count);
                layer.albedo.assign(view.albedo, view.albedo + view.count);
                layer.temperature.assign(view.temperature, view.temperature + view.count);
                layer.phase.assign(view.detail_phase, view.detail_phase + view.count);
            }
        }
    }
    for (opal_particle_system s : systems)
        if (s) opal_particle_system_destroy(s);
    opal_context_destroy(context);
    return ok;
}

// The comparison's smoke, placed by hand where clipping happens: five large particles on the
// ground around and through the box, and one that the camera flies through.
void place_smoke(ParticleData* d) {
    struct Sphere {
        float x, y, z, r;
    };
    const Sphere cut[] = {{-1.3f, 0.2f, 1.2f, 1.6f}, {0.75f, 0.9f, 1.1f, 1.4f}, {2.5f, 0.3f, 0.5f, 1.5f},
                          {0.4f, 0.1f, 3.3f, 1.3f},  {0.2f, 2.3f, -0.8f, 1.7f}};
    const Sphere single[] = {{0.75f, 1.5f, 4.6f, 1.5f}};
    auto fill = [](Layer* layer, const Sphere* spheres, size_t count) {
        for (size_t i = 0; i < count; ++i) {
            layer->x.push_back(spheres[i].x);
            layer->y.push_back(spheres[i].y);
            layer->z.push_back(spheres[i].z);
            layer->radius.push_back(spheres[i].r);
            layer->extinction.push_back(0.9f);
            layer->albedo.push_back(0.45f);
            layer->temperature.push_back(293.15f);
            layer->phase.push_back(0.0f);
        }
    };
    fill(&d->cut.layers[OPAL_PARTICLE_EXPLOSION_SMOKE], cut, std::size(cut));
    fill(&d->single.layers[OPAL_PARTICLE_EXPLOSION_SMOKE], single, std::size(single));
}

// The objects one gallery image draws with, destroyed with it.
struct Drawers {
    opal_prt_lighting scene = nullptr;
    opal_particle_renderer particles = nullptr;
    ~Drawers() {
        if (particles) opal_particle_renderer_destroy(particles);
        if (scene) opal_prt_lighting_destroy(scene);
    }
    bool create(opal_backend backend, const ParticleData& d, std::string* error) {
        opal_prt_lighting_desc desc;
        std::memset(&desc, 0, sizeof(desc));
        desc.header.type = OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC;
        desc.header.size = sizeof(desc);
        desc.positions = d.mesh.positions.data();
        desc.indices = d.mesh.indices.data();
        desc.transfer = d.transfer.data();
        desc.albedos = d.albedos.data();
        desc.transfer_count = d.transfer.size();
        desc.vertex_count = d.mesh.vertex_count();
        desc.triangle_count = d.mesh.triangle_count();
        desc.order = kOrder;
        desc.channels = 1;
        if (opal_prt_lighting_create(backend, &desc, &scene) != OPAL_OK ||
            opal_prt_lighting_set_sh(scene, kOrder, d.light.data(), 3 * kN) != OPAL_OK)
            return *error = last_error("opal_prt_lighting"), false;
        // An HDR fire table: luminance 1 at 2000 K and the black body's own ratios between
        // temperatures, so the ignition flashes white and cooling fire dims to red.
        opal_particle_renderer_desc r;
        std::memset(&r, 0, sizeof(r));
        r.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC;
        r.header.size = sizeof(r);
        r.max_particles = 1024;
        r.blackbody_scale = OPAL_PARTICLE_BLACKBODY_SCALE_RELATIVE_LUMINANCE;
        r.min_temperature = 1000.0f;
        r.max_temperature = 3500.0f;
        r.reference_temperature = 2000.0f;
        if (opal_particle_renderer_create(backend, &r, &particles) != OPAL_OK)
            return *error = last_error("opal_particle_renderer_create"), false;
        return true;
    }
};

struct Panel {
    int32_t x = 0, y = 0;  // viewport origin (y = 0 is the bottom row)
    uint32_t width = 0, height = 0;
};

opal_frame_desc make_frame(const hosts::Host& host, const void* targets, const Panel& panel, const float eye[3],
                           const float target[3]) {
    const bool zero_to_one = host.type() == OPAL_BACKEND_TYPE_VULKAN;
    const float up[3] = {0.0f, 1.0f, 0.0f};
    const core::Mat4 view = core::mat4_look_at(eye, target, up);
    const core::Mat4 projection = core::mat4_perspective(kFov, float(panel.width) / float(panel.height), kNear, kFar,
                                                         zero_to_one, false, false);
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    frame.header.next = targets;
    std::memcpy(frame.view, view.m, sizeof(frame.view));
    std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
    frame.near_plane = kNear;
    frame.far_plane = kFar;
    frame.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    frame.viewport_x = panel.x;
    frame.viewport_y = panel.y;
    frame.viewport_width = panel.width;
    frame.viewport_height = panel.height;
    return frame;
}

// One panel: the scene (depth-writing), then dust, fire and smoke, each one render, smoke last.
// `frame` chains targets.get(). `detailed`: every layer perturbed by the renderer's procedural
// detail volume (animated at half a loop per second), the fire writing heat, and the heat
// shimmer applied after the fire, before the smoke.
bool draw_panel(const Drawers& drawers, const opal_frame_desc& frame, FrameTargets* targets, const Snapshot& snapshot,
                uint32_t mode, std::string* error, bool detailed = false) {
    opal_prt_render_desc scene;
    opal_prt_render_desc_defaults(&scene);
    if (opal_prt_lighting_render(drawers.scene, &frame, &scene) != OPAL_OK)
        return *error = last_error("opal_prt_lighting_render"), false;
    targets->recorded();
    for (int l = 0; l < OPAL_PARTICLE_EXPLOSION_LAYER_COUNT; ++l) {
        const Layer& layer = snapshot.layers[l];
        opal_particle_draw_desc desc;
        opal_particle_draw_desc_defaults(&desc);  // fields appended later keep their defaults
        desc.count = layer.count();
        desc.kind = layer.kind;
        desc.billboard_mode = mode;
        desc.phase_function = OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN;
        desc.phase_g = 0.3f;
        desc.position_x = layer.x.data();
        desc.position_y = layer.y.data();
        desc.position_z = layer.z.data();
        desc.radius = layer.radius.data();
        desc.extinction = layer.extinction.data();
        desc.albedo = layer.albedo.data();
        desc.temperature = layer.temperature.data();
        if (detailed) {
            desc.detail_mode = OPAL_PARTICLE_DETAIL_MODE_VOLUME;
            desc.detail_opacity = 1.0f;
            desc.detail_temperature = 700.0f;
            desc.detail_time = float(0.5 * snapshot.time);
            desc.detail_size = 1.5f;
            desc.detail_phase = layer.phase.data();
            if (layer.kind == OPAL_PARTICLE_KIND_FIRE) desc.heat_weight = 1.0f;
        }
        if (layer.kind == OPAL_PARTICLE_KIND_FIRE) {
            desc.emission_scale = 3.0f;
        } else {
            for (int c = 0; c < 3; ++c) {
                const float tint = l == OPAL_PARTICLE_EXPLOSION_DUST ? kSand[c] : 1.0f;
                desc.light_direction[c] = kSunDirection[c];
                desc.light_irradiance[c] = kSunIrradiance[c] * tint;
                desc.ambient_radiance[c] = kSky[c] * tint;
            }
        }
        if (opal_particle_renderer_render(drawers.particles, &frame, &desc) != OPAL_OK)
            return *error = last_error("opal_particle_renderer_render"), false;
        targets->recorded();
        if (detailed && layer.kind == OPAL_PARTICLE_KIND_FIRE) {
            opal_particle_heat_shimmer_desc shimmer;
            opal_particle_heat_shimmer_desc_defaults(&shimmer);
            shimmer.strength = 3.0f;
            if (opal_particle_renderer_apply_heat_shimmer(drawers.particles, &frame, &shimmer) != OPAL_OK)
                return *error = last_error("opal_particle_renderer_apply_heat_shimmer"), false;
            targets->recorded();
        }
    }
    return true;
}

// A camera that frames the particles and the box: the bounding box of every sphere, seen along
// a fixed direction from the distance at which its bounding sphere fills the panel's narrower
// half-angle (times 0.62: the bounding box is looser than the cloud).
void frame_snapshot(const Snapshot& s, float aspect, float eye[3], float target[3]) {
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = kBoxMin[a], hi[a] = kBoxMax[a];
    for (const Layer& layer : s.layers)
        for (uint32_t i = 0; i < layer.count(); ++i) {
            const float p[3] = {layer.x[i], layer.y[i], layer.z[i]};
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], p[a] - layer.radius[i]);
                hi[a] = std::max(hi[a], p[a] + layer.radius[i]);
            }
        }
    lo[1] = std::max(lo[1], 0.0f);  // the ground hides what is below it
    float radius = 0.0f;
    for (int a = 0; a < 3; ++a) {
        target[a] = 0.5f * (lo[a] + hi[a]);
        radius += 0.25f * (hi[a] - lo[a]) * (hi[a] - lo[a]);
    }
    radius = std::sqrt(radius);
    const float half_angle = std::min(0.5f * kFov, std::atan(std::tan(0.5f * kFov) * aspect));
    const float distance = 0.62f * radius / std::sin(half_angle);
    const float direction[3] = {-0.55f, 0.16f, 0.82f};  // unit: from the target to the eye
    for (int a = 0; a < 3; ++a) eye[a] = target[a] + distance * direction[a];
    eye[1] = std::max(eye[1], 0.6f);
}

// Panels side by side across the whole target, each a snapshot framed by frame_snapshot, in
// SPHERICAL mode, detailed where `detailed[p]` says.
bool snapshot_row(hosts::Host& host, opal_backend backend, const ParticleData& d,
                  const std::vector<std::pair<const Snapshot*, bool>>& panels, std::string* error) {
    Drawers drawers;
    if (!drawers.create(backend, d, error)) return false;
    const float sky[4] = {kSky[0], kSky[1], kSky[2], 1.0f};
    if (!host.clear_targets(sky, 1.0f)) return *error = host.error(), false;
    const void* host_targets = host.begin_frame();
    if (!host_targets) return *error = host.error(), false;
    FrameTargets targets(host, host_targets);
    const uint32_t width = host.width() / uint32_t(panels.size());
    bool ok = true;
    for (uint32_t p = 0; ok && p < panels.size(); ++p) {
        Panel panel{int32_t(p * width), 0, width, host.height()};
        float eye[3], target[3];
        frame_snapshot(*panels[p].first, float(width) / float(host.height()), eye, target);
        ok = draw_panel(drawers, make_frame(host, targets.get(), panel, eye, target), &targets, *panels[p].first,
                        OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL, error, panels[p].second);
    }
    const bool ended = host.end_frame();
    if (ok && !ended) *error = host.error();
    return ok && ended;
}

bool explosion_strip(hosts::Host& host, opal_backend backend, const ParticleData& d, std::string* error) {
    std::vector<std::pair<const Snapshot*, bool>> panels;
    for (const Snapshot& snapshot : d.strip) panels.push_back({&snapshot, true});
    return snapshot_row(host, backend, d, panels, error);
}

// The fireball at 0.3 s and the cloud at 1.5 s, each without and with the detail volume and the
// heat shimmer (plain | detailed | plain | detailed).
bool detail_and_shimmer(hosts::Host& host, opal_backend backend, const ParticleData& d, std::string* error) {
    return snapshot_row(host, backend, d, {{&d.strip[0], false}, {&d.strip[0], true}, {&d.strip[2], false},
                                           {&d.strip[2], true}},
                        error);
}

// Top half: the five large particles cut by the ground and the box, PLANAR | SPHERICAL.
// Bottom half: the eye flying through one particle, 4 moments (left to right, top to bottom:
// its centre 2.2, 0.9, 0.2 and -0.6 m ahead; the near plane is at 0.3 m), PLANAR | SPHERICAL.
bool planar_vs_spherical(hosts::Host& host, opal_backend backend, const ParticleData& d, std::string* error) {
    Drawers drawers;
    if (!drawers.create(backend, d, error)) return false;
    const float sky[4] = {kSky[0], kSky[1], kSky[2], 1.0f};
    if (!host.clear_targets(sky, 1.0f)) return *error = host.error(), false;
    const void* host_targets = host.begin_frame();
    if (!host_targets) return *error = host.error(), false;
    FrameTargets targets(host, host_targets);
    const uint32_t w = host.width() / 2, h = host.height() / 2;
    const uint32_t modes[2] = {OPAL_PARTICLE_BILLBOARD_MODE_PLANAR, OPAL_PARTICLE_BILLBOARD_MODE_SPHERICAL};
    const float cut_eye[3] = {-2.6f, 3.6f, 7.2f}, cut_target[3] = {0.5f, 0.5f, 1.0f};
    const float ahead[4] = {2.2f, 0.9f, 0.2f, -0.6f};
    const Layer& single = d.single.layers[OPAL_PARTICLE_EXPLOSION_SMOKE];
    bool ok = true;
    for (uint32_t m = 0; ok && m < 2; ++m) {
        const Panel top{int32_t(m * w), int32_t(h), w, h};
        ok = draw_panel(drawers, make_frame(host, targets.get(), top, cut_eye, cut_target), &targets, d.cut, modes[m],
                        error);
        for (uint32_t k = 0; ok && k < 4; ++k) {
            const Panel small{int32_t(m * w + (k % 2) * (w / 2)), int32_t((1 - k / 2) * (h / 2)), w / 2, h / 2};
            const float eye[3] = {single.x[0], single.y[0], single.z[0] + ahead[k]};
            const float target[3] = {eye[0], eye[1] - 0.25f, eye[2] - 1.0f};
            ok = draw_panel(drawers, make_frame(host, targets.get(), small, eye, target), &targets, d.single, modes[m],
                            error);
        }
    }
    const bool ended = host.end_frame();
    if (ok && !ended) *error = host.error();
    return ok && ended;
}

// Linear HDR to display: 1 - exp(-kExposure x) per channel, then the sRGB transfer curve.
void tone_map(tools::Image* image) {
    for (size_t i = 0; i < image->rgba.size(); ++i) {
        if (i % 4 == 3) {
            image->rgba[i] = 1.0f;
            continue;
        }
        const double x = 1.0 - std::exp(-kExposure * std::max(0.0f, image->rgba[i]));
        image->rgba[i] = float(x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
    }
}

}  // namespace

bool make_particle_scenes(std::vector<GalleryScene>* scenes, std::string* error) {
    auto data = std::make_shared<ParticleData>();
    const auto start = std::chrono::steady_clock::now();
    if (!bake_scene(data.get(), error) || !simulate(data.get(), error)) return false;
    place_smoke(data.get());
    uint32_t live = 0;
    for (const Layer& layer : data->strip.back().layers) live += layer.count();
    std::printf("particles: baked the ground and box (%u vertices, order %u), simulated the explosion preset to "
                "%.1f s at 1/60 s (%u particles live at the end): %.1f s\n",
                data->mesh.vertex_count(), kOrder, data->strip.back().time, live,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    using Render = bool (*)(hosts::Host&, opal_backend, const ParticleData&, std::string*);
    auto add = [&](const char* name, const char* caption, Render render, uint32_t width, uint32_t height) {
        GalleryScene scene{name, caption, [data, render](hosts::Host& host, opal_backend backend, std::string* e) {
                               return render(host, backend, *data, e);
                           }};
        scene.color_format = hosts::ColorFormat::RGBA16F;  // tone mapped, as a host would
        scene.width = width;
        scene.height = height;
        scene.tone_map = tone_map;
        scenes->push_back(scene);
    };
    add("particle_explosion_strip",
        "ParticleFX: the explosion preset at t = 0.3, 0.8, 1.5, 3 and 5 s (dust, fire, smoke as spherical billboards "
        "with the procedural detail volume, the fire's heat shimmer; each panel framed to the cloud)",
        explosion_strip, 1280, 400);
    add("particle_detail_shimmer",
        "ParticleFX: the fireball at 0.3 s and the cloud at 1.5 s, each plain and with the detail volume (density and "
        "temperature perturbed) and the fire's heat shimmer",
        detail_and_shimmer, 1280, 400);
    add("particle_planar_vs_spherical",
        "ParticleFX: planar (left) vs spherical (right) billboards of large smoke particles; top: cut by the ground "
        "and the box; bottom: the eye flying through one particle",
        planar_vs_spherical, 0, 0);
    return true;
}

}  // namespace opal::demo
