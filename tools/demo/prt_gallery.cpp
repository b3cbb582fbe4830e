#include "demo/prt_gallery.h"

#include "common/exr_io.h"
#include "common/mesh_io.h"
#include "common/test_meshes.h"
#include "core/math.h"

#include <opal/opal_prt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace opal::demo {
namespace {

constexpr uint32_t kOrder = 5, kN = kOrder * kOrder;
constexpr uint32_t kGlossyOrder = 3, kGlossyRows = kGlossyOrder * kGlossyOrder;
constexpr float kGlossyExponent = 24.0f;
constexpr const char* kEnvironment = "hdri/esplanade.exr";
constexpr const char* kMesh = "models/bunny.glb";  // KHR_draco_mesh_compression

// The bunny (scaled to height 1, standing on y = 0, centred) on a ground plane, baked once.
struct Baked {
    std::vector<float> positions, normals, albedos;
    std::vector<uint32_t> indices;
    std::vector<float> unshadowed, shadowed, bounced;  // order kOrder, monochrome, albedo factored out
    std::vector<float> light;                          // 3 * kN, world space (+Y up)
    // Glossy: order-kOrder light -> order-kGlossyOrder exit radiance, lobe baked in, CPCA.
    std::vector<float> cpca_means, cpca_bases, cpca_weights;
    std::vector<uint32_t> cpca_ids;
    uint32_t cpca_clusters = 0, cpca_pca = 0;
    double cpca_relative_error = 0.0;
    float exposure = 1.0f;
    uint32_t vertices() const { return uint32_t(positions.size() / 3); }
    uint32_t triangles() const { return uint32_t(indices.size() / 3); }
};

bool load_scene(const std::string& data_dir, Baked* b, std::string* error) {
    tools::Mesh bunny;
    if (!tools::load_mesh(data_dir + "/" + kMesh, &bunny, error)) return false;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (uint32_t v = 0; v < bunny.vertex_count(); ++v)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], bunny.positions[3 * v + a]);
            hi[a] = std::max(hi[a], bunny.positions[3 * v + a]);
        }
    const float scale = 1.0f / std::max(hi[1] - lo[1], 1e-6f);
    const float offset[3] = {-0.5f * (lo[0] + hi[0]), -lo[1], -0.5f * (lo[2] + hi[2])};
    for (uint32_t v = 0; v < bunny.vertex_count(); ++v)
        for (int a = 0; a < 3; ++a) {
            b->positions.push_back((bunny.positions[3 * v + a] + offset[a]) * scale);
            b->normals.push_back(bunny.normals[3 * v + a]);
            b->albedos.push_back(a == 0 ? 0.82f : a == 1 ? 0.78f : 0.72f);
        }
    b->indices = bunny.indices;
    const tools::TestMesh ground = tools::ground_plane(1.6f, 48, 0.0f);
    const uint32_t base = bunny.vertex_count();
    b->positions.insert(b->positions.end(), ground.positions.begin(), ground.positions.end());
    b->normals.insert(b->normals.end(), ground.normals.begin(), ground.normals.end());
    b->albedos.insert(b->albedos.end(), ground.positions.size(), 0.6f);
    for (uint32_t index : ground.indices) b->indices.push_back(base + index);

    tools::HdrImage environment;
    if (!tools::load_exr(data_dir + "/" + kEnvironment, &environment, error)) return false;
    opal_sh_equirect_desc desc;
    std::memset(&desc, 0, sizeof(desc));
    desc.header.type = OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC;
    desc.header.size = sizeof(desc);
    desc.pixels = environment.rgb.data();
    desc.width = environment.width;
    desc.height = environment.height;
    desc.order = kOrder;
    std::vector<float> projected(3 * kN);
    b->light.resize(3 * kN);
    // The map's top row is Opal's +Z pole; the scene is +Y up: rotate +Z onto +Y (about +X).
    const float z_to_y[9] = {1, 0, 0, 0, 0, -1, 0, 1, 0};
    if (opal_sh_project_equirect(&desc, projected.data(), 3 * kN) != OPAL_OK ||
        opal_sh_rotate(kOrder, z_to_y, 3, projected.data(), b->light.data(), 3 * kN) != OPAL_OK)
        return *error = opal_get_last_error_message(), false;
    // Expose so that an unoccluded white surface facing up shows about 1.1 (the 0.6 ground: 0.66): its
    // exit radiance is the unshadowed transfer of normal +Y (the zonal transfer of normal +Z,
    // rho/pi times the clamped cosine's zonal coefficients, rotated to +Y) dotted with the
    // light, averaged over the channels.
    const float zonal[kOrder] = {0.282095f, 0.325735f, 0.157696f, 0.0f, -0.035262f};
    const float up[3] = {0.0f, 1.0f, 0.0f};
    float transfer[kN];
    if (opal_sh_rotate_zonal(kOrder, zonal, up, transfer, kN) != OPAL_OK) return *error = opal_get_last_error_message(), false;
    double white = 0.0;
    for (uint32_t c = 0; c < 3; ++c)
        for (uint32_t i = 0; i < kN; ++i) white += transfer[i] * b->light[c * kN + i] / 3.0;
    b->exposure = float(1.1 / std::max(white, 1e-6));
    return true;
}

bool bake(const Baked& b, opal_prt_bake_mode mode, uint32_t bounces, std::vector<float>* out, std::string* error) {
    opal_prt_bake_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC;
    d.header.size = sizeof(d);
    d.positions = b.positions.data();
    d.normals = b.normals.data();
    d.albedos = b.albedos.data();
    d.indices = b.indices.data();
    d.vertex_count = b.vertices();
    d.triangle_count = b.triangles();
    d.order = kOrder;
    d.mode = mode;
    d.rays_per_vertex = 1024;
    d.bounces = bounces;
    d.seed = 2026;
    d.channels = 1;
    out->resize(size_t(b.vertices()) * kN);
    if (opal_prt_bake_diffuse(&d, out->data(), out->size()) != OPAL_OK)
        return *error = std::string("opal_prt_bake_diffuse: ") + opal_get_last_error_message(), false;
    return true;
}

// Glossy transfer matrices of the whole scene (shadowed, Phong-like lobe baked in), then CPCA.
bool bake_glossy(Baked* b, std::string* error) {
    opal_prt_glossy_bake_desc d;
    std::memset(&d, 0, sizeof(d));
    d.header.type = OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC;
    d.header.size = sizeof(d);
    d.positions = b->positions.data();
    d.normals = b->normals.data();
    d.indices = b->indices.data();
    d.vertex_count = b->vertices();
    d.triangle_count = b->triangles();
    d.light_order = kOrder;
    d.transfer_order = kGlossyOrder;
    d.mode = OPAL_PRT_BAKE_MODE_SHADOWED;
    d.rays_per_vertex = 512;
    d.seed = 2026;
    d.flags = OPAL_PRT_GLOSSY_APPLY_LOBE;
    d.channels = 1;
    d.exponent = kGlossyExponent;
    const uint32_t dimension = kGlossyRows * kN;
    std::vector<float> matrices(size_t(b->vertices()) * dimension);
    if (opal_prt_bake_glossy(&d, matrices.data(), matrices.size()) != OPAL_OK)
        return *error = std::string("opal_prt_bake_glossy: ") + opal_get_last_error_message(), false;
    b->cpca_clusters = 64;
    b->cpca_pca = 6;
    b->cpca_means.resize(size_t(b->cpca_clusters) * dimension);
    b->cpca_bases.resize(size_t(b->cpca_clusters) * b->cpca_pca * dimension);
    b->cpca_weights.resize(size_t(b->vertices()) * b->cpca_pca);
    b->cpca_ids.resize(b->vertices());
    opal_prt_cpca_desc c;
    std::memset(&c, 0, sizeof(c));
    c.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC;
    c.header.size = sizeof(c);
    c.vectors = matrices.data();
    c.sample_count = b->vertices();
    c.dimension = dimension;
    c.cluster_count = b->cpca_clusters;
    c.pca_count = b->cpca_pca;
    c.iterations = 4;
    c.seed = 7;
    opal_prt_cpca_output o;
    std::memset(&o, 0, sizeof(o));
    o.header.type = OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT;
    o.header.size = sizeof(o);
    o.means = b->cpca_means.data();
    o.bases = b->cpca_bases.data();
    o.cluster_ids = b->cpca_ids.data();
    o.weights = b->cpca_weights.data();
    o.means_count = b->cpca_means.size();
    o.bases_count = b->cpca_bases.size();
    o.cluster_ids_count = b->cpca_ids.size();
    o.weights_count = b->cpca_weights.size();
    if (opal_prt_cpca_compress(&c, &o) != OPAL_OK)
        return *error = std::string("opal_prt_cpca_compress: ") + opal_get_last_error_message(), false;
    double energy = 0.0;
    for (float x : matrices) energy += double(x) * x;
    b->cpca_relative_error = energy > 0.0 ? o.total_error / energy : 0.0;
    return true;
}

opal_frame_desc panel_frame(hosts::Host& host, const void* targets, uint32_t panel, uint32_t panels) {
    const bool zero_to_one = host.type() == OPAL_BACKEND_TYPE_VULKAN;
    const uint32_t width = host.width() / panels;
    const float eye[3] = {2.2f, 1.45f, 3.0f}, target[3] = {0.0f, 0.4f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    const core::Mat4 view = core::mat4_look_at(eye, target, up);
    // At least 0.62 rad vertically and 0.42 rad horizontally, so narrow panels keep the bunny.
    const float aspect = float(width) / float(host.height());
    const float fovy = std::max(0.62f, 2.0f * std::atan(std::tan(0.21f) / aspect));
    const core::Mat4 projection = core::mat4_perspective(fovy, aspect, 0.2f, 20.0f, zero_to_one, false, false);
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    frame.header.next = targets;
    std::memcpy(frame.view, view.m, sizeof(frame.view));
    std::memcpy(frame.projection, projection.m, sizeof(frame.projection));
    frame.near_plane = 0.2f;
    frame.far_plane = 20.0f;
    frame.clip_depth = zero_to_one ? OPAL_CLIP_DEPTH_ZERO_TO_ONE : OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE;
    frame.viewport_x = int32_t(panel * width);
    frame.viewport_y = 0;
    frame.viewport_width = width;
    frame.viewport_height = host.height();
    return frame;
}

// One lighting object per transfer, alive for one gallery image.
class Lightings {
public:
    ~Lightings() {
        for (opal_prt_lighting l : lightings_) opal_prt_lighting_destroy(l);
    }
    opal_prt_lighting add(opal_backend backend, const Baked& b, const std::vector<float>& transfer, bool glossy,
                          std::string* error) {
        opal_prt_lighting_desc desc;
        std::memset(&desc, 0, sizeof(desc));
        desc.header.type = OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC;
        desc.header.size = sizeof(desc);
        desc.positions = b.positions.data();
        desc.indices = b.indices.data();
        desc.transfer = transfer.data();
        desc.albedos = b.albedos.data();
        desc.transfer_count = transfer.size();
        desc.vertex_count = b.vertices();
        desc.triangle_count = b.triangles();
        desc.order = kOrder;
        desc.channels = 1;
        opal_prt_cpca_view view;
        std::memset(&view, 0, sizeof(view));
        if (glossy) {
            view.dimension = kGlossyRows * kN;
            view.cluster_count = b.cpca_clusters;
            view.pca_count = b.cpca_pca;
            view.sample_count = b.vertices();
            view.means = b.cpca_means.data();
            view.bases = b.cpca_bases.data();
            view.cluster_ids = b.cpca_ids.data();
            view.weights = b.cpca_weights.data();
            desc.normals = b.normals.data();
            desc.glossy = &view;
            desc.glossy_order = kGlossyOrder;
            desc.glossy_channels = 1;
            for (float& k : desc.specular_color) k = 0.35f;  // a varnished bunny
            for (uint32_t l = 0; l < kGlossyOrder; ++l) desc.glossy_band_factors[l] = 1.0f;  // lobe baked in
        }
        opal_prt_lighting lighting = nullptr;
        if (opal_prt_lighting_create(backend, &desc, &lighting) != OPAL_OK) {
            *error = std::string("opal_prt_lighting_create: ") + opal_get_last_error_message();
            return nullptr;
        }
        lightings_.push_back(lighting);
        return lighting;
    }

private:
    std::vector<opal_prt_lighting> lightings_;
};

// Draws one panel per (transfer, lighting) pair side by side.
bool render_panels(hosts::Host& host, opal_backend backend, const Baked& b,
                   const std::vector<const std::vector<float>*>& transfers,
                   const std::vector<std::vector<float>>& lights, std::string* error,
                   const std::vector<bool>& glossy = {}) {
    Lightings objects;
    std::vector<opal_prt_lighting> lightings;
    for (size_t p = 0; p < transfers.size(); ++p) {
        opal_prt_lighting l = objects.add(backend, b, *transfers[p], p < glossy.size() && glossy[p], error);
        if (!l) return false;
        if (opal_prt_lighting_set_sh(l, kOrder, lights[p].data(), 3 * kN) != OPAL_OK)
            return *error = std::string("opal_prt_lighting_set_sh: ") + opal_get_last_error_message(), false;
        lightings.push_back(l);
    }
    const float background[4] = {0.09f, 0.1f, 0.12f, 1.0f};
    if (!host.clear_targets(background, 1.0f)) return *error = host.error(), false;
    const void* targets = host.begin_frame();
    if (!targets) return *error = host.error(), false;
    opal_prt_render_desc draw;
    opal_prt_render_desc_defaults(&draw);
    draw.exposure = b.exposure;
    FrameTargets chained(host, targets);  // each call after the first starts where the last left the images
    for (size_t p = 0; p < lightings.size(); ++p) {
        const opal_frame_desc frame = panel_frame(host, chained.get(), uint32_t(p), uint32_t(lightings.size()));
        if (opal_prt_lighting_render(lightings[p], &frame, &draw) != OPAL_OK) {
            *error = std::string("opal_prt_lighting_render: ") + opal_get_last_error_message();
            host.end_frame();
            return false;
        }
        chained.recorded();
    }
    return host.end_frame() || (*error = host.error(), false);
}

}  // namespace

bool make_prt_scenes(const std::string& data_dir, std::vector<GalleryScene>* scenes, std::string* error) {
    auto data = std::make_shared<Baked>();
    const auto start = std::chrono::steady_clock::now();
    if (!load_scene(data_dir, data.get(), error)) {
        *error += " (fetch the data with ./opal.sh demo or tools/data/fetch.sh " + data_dir + ")";
        return false;
    }
    if (!bake(*data, OPAL_PRT_BAKE_MODE_UNSHADOWED, 0, &data->unshadowed, error) ||
        !bake(*data, OPAL_PRT_BAKE_MODE_SHADOWED, 0, &data->shadowed, error) ||
        !bake(*data, OPAL_PRT_BAKE_MODE_INTERREFLECTED, 2, &data->bounced, error) || !bake_glossy(data.get(), error))
        return false;
    std::printf("prt: baked %s + ground (%u vertices, %u triangles) at order %u in 3 modes, 1024 rays/vertex, plus glossy: %.1f s\n",
                kMesh, data->vertices(), data->triangles(), kOrder,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    std::printf("prt: glossy order %u -> %u, exponent %g, CPCA %u clusters x %u vectors: squared error %.3f %% of the "
                "matrices' energy\n",
                kOrder, kGlossyOrder, double(kGlossyExponent), data->cpca_clusters, data->cpca_pca,
                100.0 * data->cpca_relative_error);

    scenes->push_back({"prt_bunny_modes",
                       "PRT bunny under Poly Haven 'esplanade' (order 5): unshadowed | shadowed | 2 bounces",
                       [data](hosts::Host& host, opal_backend backend, std::string* e) {
                           return render_panels(host, backend, *data,
                                                {&data->unshadowed, &data->shadowed, &data->bounced},
                                                {data->light, data->light, data->light}, e);
                       }});
    scenes->push_back({"prt_bunny_glossy",
                       "2-bounce diffuse | the same plus glossy transfer (Phong-like lobe, exponent 24, CPCA-compressed)",
                       [data](hosts::Host& host, opal_backend backend, std::string* e) {
                           return render_panels(host, backend, *data, {&data->bounced, &data->bounced},
                                                {data->light, data->light}, e, {false, true});
                       }});
    scenes->push_back({"prt_light_strip",
                       "the same 2-bounce transfer, environment rotated by 0, 90, 180, 270 degrees about +Y",
                       [data](hosts::Host& host, opal_backend backend, std::string* e) {
                           std::vector<std::vector<float>> lights;
                           for (int k = 0; k < 4; ++k) {
                               const double a = k * 1.5707963267948966, c = std::cos(a), s = std::sin(a);
                               const float r[9] = {float(c), 0, float(-s), 0, 1, 0, float(s), 0, float(c)};
                               std::vector<float> rotated(3 * kN);
                               if (opal_sh_rotate(kOrder, r, 3, data->light.data(), rotated.data(), 3 * kN) != OPAL_OK)
                                   return *e = opal_get_last_error_message(), false;
                               lights.push_back(rotated);
                           }
                           return render_panels(host, backend, *data,
                                                {&data->bounced, &data->bounced, &data->bounced, &data->bounced},
                                                lights, e);
                       }});
    return true;
}

}  // namespace opal::demo
