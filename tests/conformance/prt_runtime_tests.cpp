// PrtLighting runtime conformance tests: diffuse PRT drawn by opal_prt_lighting_render on every
// backend, against a CPU reference that shades each vertex with the same transfer (Sloan, Kautz
// & Snyder 2002: L_out = T . l per channel, the light rotated into the object's frame) and
// rasterises the per-vertex colours with the double-precision reference rasteriser; images are
// also compared GL against Vulkan (<= 2/255).
#include "common/reference_raster.h"
#include "core/math.h"
#include "cts.h"
#include "scene_reference.h"

#include <opal/opal_gl.h>
#include <opal/opal_prt.h>
#include <opal/opal_vulkan.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace opal::cts {
namespace {

constexpr uint32_t kSize = 128;
constexpr double kUnormTolerance = 2.0 / 255.0;
constexpr double kEdgeFraction = 0.002;
constexpr double kDepthTolerance = 1e-4;
constexpr double kPi = 3.14159265358979323846;

struct Mesh {
    std::vector<float> positions, normals, albedos;
    std::vector<uint32_t> indices;
    uint32_t vertex_count() const { return uint32_t(positions.size() / 3); }
    uint32_t triangle_count() const { return uint32_t(indices.size() / 3); }
};

// A UV sphere (counter-clockwise seen from outside) with albedos varying over it.
void add_sphere(Mesh* mesh, uint32_t rings, uint32_t segments, float radius, const float center[3],
                const float albedo[3]) {
    const uint32_t base = mesh->vertex_count();
    for (uint32_t r = 0; r <= rings; ++r) {
        const double theta = kPi * r / rings;
        for (uint32_t s = 0; s <= segments; ++s) {
            const double phi = 2 * kPi * s / segments;
            const double n[3] = {std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)};
            for (int k = 0; k < 3; ++k) {
                mesh->positions.push_back(float(center[k] + radius * n[k]));
                mesh->normals.push_back(float(n[k]));
                mesh->albedos.push_back(float(albedo[k] * (0.75 + 0.25 * n[(k + 1) % 3])));
            }
        }
    }
    for (uint32_t r = 0; r < rings; ++r)
        for (uint32_t s = 0; s < segments; ++s) {
            const uint32_t a = base + r * (segments + 1) + s, b = a + segments + 1;
            const uint32_t quad[6] = {a, a + 1, b, a + 1, b + 1, b};
            mesh->indices.insert(mesh->indices.end(), quad, quad + 6);
        }
}

// A square grid in the plane y = height facing +Y.
void add_floor(Mesh* mesh, uint32_t cells, float half_size, float height, const float albedo[3]) {
    const uint32_t base = mesh->vertex_count();
    for (uint32_t z = 0; z <= cells; ++z)
        for (uint32_t x = 0; x <= cells; ++x) {
            const float p[3] = {-half_size + 2 * half_size * x / cells, height, -half_size + 2 * half_size * z / cells};
            mesh->positions.insert(mesh->positions.end(), p, p + 3);
            const float n[3] = {0, 1, 0};
            mesh->normals.insert(mesh->normals.end(), n, n + 3);
            mesh->albedos.insert(mesh->albedos.end(), albedo, albedo + 3);
        }
    for (uint32_t z = 0; z < cells; ++z)
        for (uint32_t x = 0; x < cells; ++x) {
            const uint32_t a = base + z * (cells + 1) + x, b = a + cells + 1;
            const uint32_t quad[6] = {a, b, a + 1, a + 1, b, b + 1};  // counter-clockwise seen from +Y
            mesh->indices.insert(mesh->indices.end(), quad, quad + 6);
        }
}

std::vector<float> bake(TestContext& t, const Mesh& mesh, uint32_t mode, uint32_t order, uint32_t channels) {
    opal_prt_bake_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_BAKE_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.normals = mesh.normals.data();
    desc.albedos = mesh.albedos.data();
    desc.indices = mesh.indices.data();
    desc.vertex_count = mesh.vertex_count();
    desc.triangle_count = mesh.triangle_count();
    desc.order = order;
    desc.mode = mode;
    desc.rays_per_vertex = 144;
    desc.seed = 7;
    desc.channels = channels;
    std::vector<float> transfer(size_t(mesh.vertex_count()) * channels * order * order);
    t.check_ok(opal_prt_bake_diffuse(&desc, transfer.data(), transfer.size()), "opal_prt_bake_diffuse");
    return transfer;
}

// A procedural HDR sky: a blue-to-white gradient, a warm sun lobe and a greenish ground.
std::vector<float> make_equirect(uint32_t width, uint32_t height) {
    std::vector<float> pixels(size_t(width) * height * 3);
    const double sun[3] = {0.48, 0.6, 0.64};
    for (uint32_t row = 0; row < height; ++row)
        for (uint32_t column = 0; column < width; ++column) {
            const double theta = kPi * (row + 0.5) / height, phi = 2 * kPi * (column + 0.5) / width;
            const double d[3] = {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
            const double up = d[2];
            const double s = std::max(0.0, d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]);
            const double lobe = 2.2 * std::pow(s, 12.0);
            float* p = &pixels[(size_t(row) * width + column) * 3];
            if (up > 0) {
                p[0] = float(0.35 + 0.25 * up + lobe);
                p[1] = float(0.45 + 0.2 * up + 0.8 * lobe);
                p[2] = float(0.7 + 0.1 * up + 0.5 * lobe);
            } else {
                p[0] = float(0.12 + 0.05 * d[0]);
                p[1] = float(0.18 + 0.05 * d[1]);
                p[2] = float(0.08);
            }
        }
    return pixels;
}

// A cube map lit mostly from +Y with a coloured side, 6 faces of size^2 RGB texels.
std::vector<float> make_cubemap(uint32_t size) {
    std::vector<float> texels(size_t(6) * size * size * 3);
    for (uint32_t f = 0; f < 6; ++f)
        for (uint32_t row = 0; row < size; ++row)
            for (uint32_t column = 0; column < size; ++column) {
                float* p = &texels[((size_t(f) * size + row) * size + column) * 3];
                const float u = (column + 0.5f) / size, v = (row + 0.5f) / size;
                const float base[6][3] = {{0.9f, 0.3f, 0.2f}, {0.1f, 0.2f, 0.6f}, {1.4f, 1.3f, 1.1f},
                                          {0.05f, 0.05f, 0.05f}, {0.3f, 0.5f, 0.3f}, {0.4f, 0.4f, 0.5f}};
                for (int c = 0; c < 3; ++c) p[c] = base[f][c] * (0.8f + 0.4f * u * v);
            }
    return texels;
}

core::Mat4 rotation_matrix4(const float axis_in[3], float angle) {
    double a[3] = {axis_in[0], axis_in[1], axis_in[2]};
    const double length = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    for (double& x : a) x /= length;
    const double c = std::cos(angle), s = std::sin(angle), k = 1 - c;
    const double r[3][3] = {{c + a[0] * a[0] * k, a[0] * a[1] * k - a[2] * s, a[0] * a[2] * k + a[1] * s},
                            {a[1] * a[0] * k + a[2] * s, c + a[1] * a[1] * k, a[1] * a[2] * k - a[0] * s},
                            {a[2] * a[0] * k - a[1] * s, a[2] * a[1] * k + a[0] * s, c + a[2] * a[2] * k}};
    core::Mat4 m = core::mat4_identity();
    for (int row = 0; row < 3; ++row)
        for (int col = 0; col < 3; ++col) m.m[col * 4 + row] = float(r[row][col]);
    return m;
}

void rotation3(const core::Mat4& m, float out[9]) {
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) out[c * 3 + r] = m.m[c * 4 + r];
}

core::Mat4 transpose(const core::Mat4& a) {
    core::Mat4 t;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) t.m[c * 4 + r] = a.m[r * 4 + c];
    return t;
}

// CPU shading of every vertex: exposure * albedo * T . l' with l' the world light rotated by
// R^T (opal_sh_rotate), as opal_prt.h specifies.
std::vector<double> shade_vertices(TestContext& t, const Mesh& mesh, const std::vector<float>& transfer,
                                   uint32_t order, uint32_t channels, bool use_albedo, const std::vector<float>& light,
                                   const core::Mat4& model, float exposure) {
    const uint32_t n = order * order;
    float r[9], rt[9];
    rotation3(model, r);
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) rt[c * 3 + k] = r[k * 3 + c];
    std::vector<float> object_light(3 * n);
    t.check_ok(opal_sh_rotate(order, rt, 3, light.data(), object_light.data(), 3 * n), "opal_sh_rotate");
    std::vector<double> colors(size_t(mesh.vertex_count()) * 3);
    for (uint32_t v = 0; v < mesh.vertex_count(); ++v)
        for (uint32_t c = 0; c < 3; ++c) {
            const float* tv = &transfer[(size_t(v) * channels + (channels == 3 ? c : 0)) * n];
            double sum = 0;
            for (uint32_t i = 0; i < n; ++i) sum += double(tv[i]) * object_light[c * n + i];
            if (use_albedo) sum *= mesh.albedos[size_t(v) * 3 + c];
            colors[size_t(v) * 3 + c] = sum * exposure;
        }
    return colors;
}

// Rasterises the per-vertex colours over `color` / `depth` (their current contents are the
// host's: the depth test runs against them).
void reference_image(const Camera& camera, const core::Mat4& model, const Mesh& mesh, const std::vector<double>& colors,
                     bool clamp_unorm, tools::Image* color, std::vector<float>* depth) {
    const core::Mat4 mvp = core::mat4_multiply(core::mat4_multiply(camera.projection, camera.view), model);
    std::vector<tools::RasterVertex> vertices(mesh.vertex_count());
    for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
        const float p[4] = {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2], 1.0f};
        float clip[4];
        core::mat4_transform_point(mvp, p, clip);
        for (int k = 0; k < 4; ++k) vertices[v].clip[k] = clip[k];
        for (int k = 0; k < 3; ++k) vertices[v].attributes[k] = colors[size_t(v) * 3 + k];
        vertices[v].attributes[3] = 0;
    }
    std::vector<uint32_t> indices(mesh.indices.begin(), mesh.indices.end());
    tools::RasterState state;
    state.viewport_width = color->width;
    state.viewport_height = color->height;
    state.zero_to_one = camera.zero_to_one;
    state.compare = camera.reversed_z ? tools::DepthCompare::Greater : tools::DepthCompare::Less;
    tools::rasterize_triangles(vertices, indices, state,
                               [&](const double* a, float rgba[4]) {
                                   for (int c = 0; c < 3; ++c)
                                       rgba[c] = float(clamp_unorm ? std::clamp(a[c], 0.0, 1.0) : a[c]);
                                   rgba[3] = 1.0f;
                               },
                               color, depth);
}

tools::Image read_color(TestContext& t) {
    std::vector<float> rgba;
    t.check(t.host().read_color(&rgba), "host read_color: " + t.host().error());
    tools::Image image(t.host().width(), t.host().height());
    if (rgba.size() == image.rgba.size()) image.rgba = rgba;
    return image;
}

std::vector<float> read_depth(TestContext& t) {
    std::vector<float> depth;
    t.check(t.host().read_depth(&depth), "host read_depth: " + t.host().error());
    depth.resize(size_t(t.host().width()) * t.host().height(), NAN);
    return depth;
}

opal_prt_lighting create_lighting(TestContext& t, const Mesh& mesh, const std::vector<float>& transfer,
                                  uint32_t order, uint32_t channels, bool use_albedo) {
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.indices = mesh.indices.data();
    desc.transfer = transfer.data();
    desc.transfer_count = transfer.size();
    desc.albedos = use_albedo ? mesh.albedos.data() : nullptr;
    desc.vertex_count = mesh.vertex_count();
    desc.triangle_count = mesh.triangle_count();
    desc.order = order;
    desc.channels = channels;
    opal_prt_lighting lighting = nullptr;
    t.check_ok(opal_prt_lighting_create(t.backend(), &desc, &lighting), "opal_prt_lighting_create");
    return lighting;
}

// One frame: the host clears (and optionally writes depth), then Opal draws the lighting.
bool draw(TestContext& t, opal_prt_lighting lighting, const Camera& camera, const core::Mat4& model, float exposure,
          const float clear[4], const std::vector<float>* host_depth) {
    hosts::Host& host = t.host();
    if (!t.check(host.clear_targets(clear, camera.reversed_z ? 0.0f : 1.0f), "clear_targets: " + host.error()))
        return false;
    if (host_depth && !t.check(host.write_depth(*host_depth), "write_depth: " + host.error())) return false;
    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return false;
    opal_frame_desc frame = make_frame_desc(camera, targets);
    opal_prt_render_desc desc;
    opal_prt_render_desc_defaults(&desc);
    std::memcpy(desc.model, model.m, sizeof(desc.model));
    desc.exposure = exposure;
    const bool ok = t.check_ok(opal_prt_lighting_render(lighting, &frame, &desc), "opal_prt_lighting_render");
    return t.check(host.end_frame(), "host end_frame: " + host.error()) && ok;
}

Camera sphere_camera(TestContext& t) { return make_camera(t.host().type(), DepthConvention::Standard, kSize, kSize); }

const float kSphereCenter[3] = {0.0f, 0.0f, 0.0f};
const float kWarm[3] = {0.85f, 0.7f, 0.55f};

}  // namespace

OPAL_CTS_TEST(prt_diffuse_unshadowed_sphere, "prt_runtime.diffuse_unshadowed_sphere_equirect",
              "unshadowed order-5 mono transfer of a sphere (opal_prt_bake_diffuse) lit by an equirect HDR map, "
              "rotated, albedo at run time, depth-tested against host depth: vs CPU shading + reference rasteriser") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Mesh mesh;
    add_sphere(&mesh, 20, 40, 0.9f, kSphereCenter, kWarm);
    const uint32_t order = 5;
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_UNSHADOWED, order, 1);
    opal_prt_lighting lighting = create_lighting(t, mesh, transfer, order, 1, true);
    if (!lighting) return;
    const uint32_t map_width = 64, map_height = 32;
    const std::vector<float> map = make_equirect(map_width, map_height);
    opal_sh_equirect_desc env = {};
    env.header = {OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(env), nullptr};
    env.pixels = map.data();
    env.width = map_width;
    env.height = map_height;  // order 0: the transfer's
    t.check_ok(opal_prt_lighting_set_equirect(lighting, &env), "opal_prt_lighting_set_equirect");
    env.order = order;
    std::vector<float> light(3 * order * order);
    t.check_ok(opal_sh_project_equirect(&env, light.data(), uint32_t(light.size())), "opal_sh_project_equirect");

    const Camera camera = sphere_camera(t);
    const float axis[3] = {1.0f, 2.0f, 0.5f};
    core::Mat4 model = core::mat4_multiply(core::mat4_translation(0.0f, 0.35f, 0.0f), rotation_matrix4(axis, 0.9f));
    // The host's own geometry: a wall in front of the sphere over the left 40 % of the image.
    const double wall = window_depth_at(camera, 3.0);
    const uint32_t wall_columns = kSize * 2 / 5;
    std::vector<float> host_depth(size_t(kSize) * kSize, 1.0f);
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < wall_columns; ++x) host_depth[size_t(y) * kSize + x] = float(wall);
    const float clear[4] = {0.1f, 0.2f, 0.3f, 1.0f};
    const float exposure = 0.8f;
    draw(t, lighting, camera, model, exposure, clear, &host_depth);

    const std::vector<double> colors = shade_vertices(t, mesh, transfer, order, 1, true, light, model, exposure);
    tools::Image expected(kSize, kSize);
    for (size_t i = 0; i < size_t(kSize) * kSize; ++i) std::memcpy(&expected.rgba[i * 4], clear, sizeof(clear));
    std::vector<float> expected_depth = host_depth;
    reference_image(camera, model, mesh, colors, true, &expected, &expected_depth);
    const tools::Image actual = read_color(t);
    t.compare_image("color", actual, expected, 4, kUnormTolerance, kEdgeFraction);
    t.keep_for_cross_backend("color", actual, 4, kUnormTolerance, kEdgeFraction);
    const std::vector<float> depth = read_depth(t);
    t.compare_image("depth", tools::image_from_scalar(kSize, kSize, depth, 1, 0),
                    tools::image_from_scalar(kSize, kSize, expected_depth, 1, 0), 1, kDepthTolerance, kEdgeFraction);
    // Without the wall the sphere would show in part of its columns: those pixels prove the
    // depth test against the host's depth.
    tools::Image unwalled(kSize, kSize);
    std::vector<float> unwalled_depth(size_t(kSize) * kSize, 1.0f);
    reference_image(camera, model, mesh, colors, true, &unwalled, &unwalled_depth);
    size_t covered = 0, hidden = 0;
    for (uint32_t y = 0; y < kSize; ++y)
        for (uint32_t x = 0; x < kSize; ++x) {
            const size_t i = size_t(y) * kSize + x;
            covered += expected_depth[i] < host_depth[i];
            hidden += x < wall_columns && unwalled_depth[i] < 1.0f;
        }
    t.metric_at_least("visible_sphere_fraction", double(covered) / (kSize * kSize), 0.1);
    t.metric_at_least("hidden_by_host_depth_fraction", double(hidden) / (kSize * kSize), 0.03);
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
}

namespace {

// A sphere resting on a floor: the floor under it is in its shadow (shadowed transfer).
Mesh sphere_on_floor() {
    Mesh mesh;
    const float center[3] = {0.0f, 0.55f, 0.0f};
    const float red[3] = {0.9f, 0.35f, 0.3f}, grey[3] = {0.7f, 0.7f, 0.7f};
    add_sphere(&mesh, 16, 32, 0.5f, center, red);
    add_floor(&mesh, 24, 1.6f, 0.0f, grey);
    return mesh;
}

struct CubeLight {
    std::vector<float> texels;
    opal_sh_cubemap_desc desc = {};
};

CubeLight cube_light(uint32_t size) {
    CubeLight light;
    light.texels = make_cubemap(size);
    light.desc.header = {OPAL_STRUCTURE_TYPE_SH_CUBEMAP_DESC, sizeof(light.desc), nullptr};
    for (int f = 0; f < 6; ++f) light.desc.faces[f] = &light.texels[size_t(f) * size * size * 3];
    light.desc.size = size;
    return light;
}

}  // namespace

OPAL_CTS_TEST(prt_diffuse_shadowed_rgb, "prt_runtime.diffuse_shadowed_rgb_cubemap",
              "shadowed order-4 RGB transfer of a sphere on a floor lit by a cube map, rotated about Y, into an "
              "RGBA16F target with exposure: vs CPU shading + reference rasteriser") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA16F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    const Mesh mesh = sphere_on_floor();
    const uint32_t order = 4;
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_SHADOWED, order, 3);
    opal_prt_lighting lighting = create_lighting(t, mesh, transfer, order, 3, true);
    if (!lighting) return;
    CubeLight cube = cube_light(8);
    cube.desc.order = 6;  // projected at order 6, truncated to the transfer's 4
    t.check_ok(opal_prt_lighting_set_cubemap(lighting, &cube.desc), "opal_prt_lighting_set_cubemap");
    cube.desc.order = order;
    std::vector<float> light(3 * order * order);
    t.check_ok(opal_sh_project_cubemap(&cube.desc, light.data(), uint32_t(light.size())), "opal_sh_project_cubemap");

    const Camera camera = sphere_camera(t);
    const float y_axis[3] = {0.0f, 1.0f, 0.0f};
    const core::Mat4 model = rotation_matrix4(y_axis, 0.6f);
    const float clear[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const float exposure = 1.7f;
    draw(t, lighting, camera, model, exposure, clear, nullptr);

    const std::vector<double> colors = shade_vertices(t, mesh, transfer, order, 3, true, light, model, exposure);
    tools::Image expected(kSize, kSize);
    for (size_t i = 0; i < size_t(kSize) * kSize; ++i) std::memcpy(&expected.rgba[i * 4], clear, sizeof(clear));
    std::vector<float> expected_depth(size_t(kSize) * kSize, 1.0f);
    reference_image(camera, model, mesh, colors, false, &expected, &expected_depth);
    const tools::Image actual = read_color(t);
    // Half floats hold 11 significant bits: 2e-3 at values near 2.
    t.compare_image("color", actual, expected, 4, 4e-3, kEdgeFraction, 0.5f);
    t.keep_for_cross_backend("color", actual, 4, 4e-3, kEdgeFraction, 0.5f);
    // The floor really is shadowed: its darkest vertex gets well under half its brightest.
    const uint32_t floor_start = 17 * 33;
    double darkest = 1e9, brightest = 0;
    for (uint32_t v = floor_start; v < mesh.vertex_count(); ++v) {
        const double luminance = colors[size_t(v) * 3] + colors[size_t(v) * 3 + 1] + colors[size_t(v) * 3 + 2];
        darkest = std::min(darkest, luminance);
        brightest = std::max(brightest, luminance);
    }
    t.metric_at_most("floor_shadow_contrast", darkest / brightest, 0.5);
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
}

OPAL_CTS_TEST(prt_rotation_invariance, "prt_runtime.rotation_invariance",
              "rotating the object by R and the light by R (camera with them) gives the image of neither "
              "(the light is rotated into the object's frame); the light alone unrotated differs") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    const Mesh mesh = sphere_on_floor();
    const uint32_t order = 5;
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_SHADOWED, order, 1);
    opal_prt_lighting lighting = create_lighting(t, mesh, transfer, order, 1, true);
    if (!lighting) return;
    const std::vector<float> map = make_equirect(48, 24);
    opal_sh_equirect_desc env = {};
    env.header = {OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(env), nullptr};
    env.pixels = map.data();
    env.width = 48;
    env.height = 24;
    env.order = order;
    std::vector<float> light(3 * order * order), rotated(3 * order * order);
    t.check_ok(opal_sh_project_equirect(&env, light.data(), uint32_t(light.size())), "opal_sh_project_equirect");
    const float axis[3] = {0.3f, 1.0f, 0.2f};
    const core::Mat4 r = rotation_matrix4(axis, 1.1f);
    float r3[9];
    rotation3(r, r3);
    t.check_ok(opal_sh_rotate(order, r3, 3, light.data(), rotated.data(), uint32_t(rotated.size())), "opal_sh_rotate");

    const float clear[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const Camera camera = sphere_camera(t);
    Camera rotated_camera = camera;
    rotated_camera.view = core::mat4_multiply(camera.view, transpose(r));  // the camera turns with the scene

    t.check_ok(opal_prt_lighting_set_sh(lighting, order, light.data(), uint32_t(light.size())), "set_sh");
    draw(t, lighting, camera, core::mat4_identity(), 1.0f, clear, nullptr);
    const tools::Image neither = read_color(t);
    t.check_ok(opal_prt_lighting_set_sh(lighting, order, rotated.data(), uint32_t(rotated.size())), "set_sh");
    draw(t, lighting, rotated_camera, r, 1.0f, clear, nullptr);
    const tools::Image both = read_color(t);
    t.compare_image("rotated_object_and_light", both, neither, 4, kUnormTolerance, kEdgeFraction);
    t.keep_for_cross_backend("rotated_object_and_light", both, 4, kUnormTolerance, kEdgeFraction);

    t.check_ok(opal_prt_lighting_set_sh(lighting, order, light.data(), uint32_t(light.size())), "set_sh");
    draw(t, lighting, rotated_camera, r, 1.0f, clear, nullptr);
    const tools::Image object_only = read_color(t);
    const tools::Comparison c = tools::compare_images(object_only, neither, 3, 1.0, 1.0, nullptr, 1.0f);
    t.metric_at_least("object_only_rotation_max_diff", c.max_abs_diff, 0.05);
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
}

OPAL_CTS_TEST(prt_exposure_linearity, "prt_runtime.exposure_linearity",
              "exposure is a linear scale of the radiance (RGBA32F target): exposure 3.5 = 3.5 x exposure 1, and "
              "exposure 0 is the documented default 1") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA32F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Mesh mesh;
    add_sphere(&mesh, 12, 24, 0.9f, kSphereCenter, kWarm);
    const uint32_t order = 3;
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_UNSHADOWED, order, 1);
    opal_prt_lighting lighting = create_lighting(t, mesh, transfer, order, 1, false);
    if (!lighting) return;
    const float up[3] = {0.2f, 1.0f, 0.3f}, sky[3] = {1.2f, 1.0f, 0.8f}, ground[3] = {0.1f, 0.2f, 0.1f};
    std::vector<float> light(3 * 4 * 4);
    t.check_ok(opal_sh_project_hemisphere(4, up, sky, ground, light.data(), uint32_t(light.size())),
               "opal_sh_project_hemisphere");
    t.check_ok(opal_prt_lighting_set_sh(lighting, 4, light.data(), uint32_t(light.size())), "set_sh (order 4 > 3)");
    const Camera camera = sphere_camera(t);
    const float clear[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    draw(t, lighting, camera, core::mat4_identity(), 1.0f, clear, nullptr);
    const tools::Image one = read_color(t);
    draw(t, lighting, camera, core::mat4_identity(), 3.5f, clear, nullptr);
    const tools::Image scaled = read_color(t);
    draw(t, lighting, camera, core::mat4_identity(), 0.0f, clear, nullptr);
    const tools::Image by_default = read_color(t);
    tools::Image expected = one;
    for (size_t i = 0; i < expected.rgba.size(); ++i)
        if (i % 4 != 3) expected.rgba[i] *= 3.5f;
    t.compare_image("exposure_3.5", scaled, expected, 3, 1e-5 * 3.5 * 4, 0.0, 0.25f);
    t.compare_image("exposure_default", by_default, one, 4, 0.0, 0.0);
    float brightest = 0;
    for (float v : one.rgba) brightest = std::max(brightest, v);
    t.metric_at_least("brightest_at_exposure_1", brightest, 0.3);
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
}

OPAL_CTS_TEST(prt_render_errors, "prt_runtime.render_errors_on_backend",
              "on a real backend: render before any lighting is INVALID_STATE, the other backend's targets are "
              "WRONG_BACKEND, a destroyed lighting is INVALID_HANDLE") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(32, 32, hosts::ColorFormat::RGBA8, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Mesh mesh;
    add_sphere(&mesh, 6, 12, 0.9f, kSphereCenter, kWarm);
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_UNSHADOWED, 2, 1);
    opal_prt_lighting lighting = create_lighting(t, mesh, transfer, 2, 1, false);
    if (!lighting) return;
    const Camera camera = make_camera(host.type(), DepthConvention::Standard, 32, 32);
    const float clear[4] = {0.25f, 0.5f, 0.75f, 1.0f};
    t.check(host.clear_targets(clear, 1.0f), "clear_targets");
    opal_prt_render_desc desc;
    opal_prt_render_desc_defaults(&desc);

    const void* targets = host.begin_frame();
    if (!t.check(targets != nullptr, "host begin_frame: " + host.error())) return;
    opal_frame_desc frame = make_frame_desc(camera, targets);
    t.check(opal_prt_lighting_render(lighting, &frame, &desc) == OPAL_ERROR_INVALID_STATE,
            "render before any lighting must be INVALID_STATE");
    const float sh[12] = {3.0f, 0, 0, 0, 3.0f, 0, 0, 0, 3.0f, 0, 0, 0};
    t.check_ok(opal_prt_lighting_set_sh(lighting, 2, sh, 12), "opal_prt_lighting_set_sh");
    opal_gl_frame_targets gl_targets = {};
    gl_targets.header = {OPAL_STRUCTURE_TYPE_GL_FRAME_TARGETS, sizeof(gl_targets), nullptr};
    opal_vulkan_frame_targets vulkan_targets = {};
    vulkan_targets.header = {OPAL_STRUCTURE_TYPE_VULKAN_FRAME_TARGETS, sizeof(vulkan_targets), nullptr};
    opal_frame_desc wrong = frame;
    wrong.header.next = t.is_vulkan() ? static_cast<const void*>(&gl_targets) : static_cast<const void*>(&vulkan_targets);
    t.check(opal_prt_lighting_render(lighting, &wrong, &desc) == OPAL_ERROR_INVALID_ARGUMENT &&
                opal_get_last_message_id() == OPAL_MESSAGE_WRONG_BACKEND,
            "the other backend's targets must be WRONG_BACKEND");
    // The failing calls recorded nothing; a valid draw then ends the frame the host began (the
    // Vulkan host expects its targets in layout_after).
    t.check_ok(opal_prt_lighting_render(lighting, &frame, &desc), "opal_prt_lighting_render after the errors");
    t.check(host.end_frame(), "host end_frame: " + host.error());
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
    t.check(opal_prt_lighting_destroy(lighting) == OPAL_ERROR_INVALID_ARGUMENT &&
                opal_get_last_message_id() == OPAL_MESSAGE_INVALID_HANDLE,
            "destroying twice must be INVALID_HANDLE");
    t.check(opal_prt_lighting_render(lighting, &frame, &desc) == OPAL_ERROR_INVALID_ARGUMENT &&
                opal_get_last_message_id() == OPAL_MESSAGE_INVALID_HANDLE,
            "rendering a destroyed lighting must be INVALID_HANDLE");
}

namespace {

// Per-vertex glossy matrices M_v = a_v diag(g_l) + b_v F (one channel, rows = cols = 9): a
// Phong-like band attenuation plus a fixed mixing matrix, with weights varying over the mesh,
// so two PCA vectors describe them; compressed by opal_prt_cpca_compress.
struct GlossyData {
    std::vector<float> means, bases, weights;
    std::vector<uint32_t> ids;
    std::vector<float> reconstructed;  // the matrices as the view describes them
    opal_prt_cpca_view view = {};
};

GlossyData make_glossy(TestContext& t, const Mesh& mesh, uint32_t order) {
    const uint32_t n = order * order, dimension = n * n, vertices = mesh.vertex_count();
    std::vector<float> matrices(size_t(vertices) * dimension);
    const double band[6] = {0.9, 0.7, 0.4, 0.2, 0.1, 0.05};
    for (uint32_t v = 0; v < vertices; ++v) {
        const double a = 0.4 + 0.3 * mesh.normals[3 * v + 1], b = 0.5 + 0.5 * mesh.normals[3 * v];
        for (uint32_t j = 0; j < n; ++j)
            for (uint32_t i = 0; i < n; ++i) {
                const int l = int(std::sqrt(double(j)));
                matrices[size_t(v) * dimension + j * n + i] =
                    float((i == j ? a * band[l] : 0.0) + b * 0.05 * std::sin(3.0 * j + 7.0 * i));
            }
    }
    GlossyData g;
    const uint32_t clusters = 3, pca = 2;
    g.means.resize(size_t(clusters) * dimension);
    g.bases.resize(size_t(clusters) * pca * dimension);
    g.weights.resize(size_t(vertices) * pca);
    g.ids.resize(vertices);
    opal_prt_cpca_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC, sizeof(desc), nullptr};
    desc.vectors = matrices.data();
    desc.sample_count = vertices;
    desc.dimension = dimension;
    desc.cluster_count = clusters;
    desc.pca_count = pca;
    desc.iterations = 2;
    desc.seed = 3;
    opal_prt_cpca_output out = {};
    out.header = {OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT, sizeof(out), nullptr};
    out.means = g.means.data();
    out.bases = g.bases.data();
    out.cluster_ids = g.ids.data();
    out.weights = g.weights.data();
    out.means_count = g.means.size();
    out.bases_count = g.bases.size();
    out.cluster_ids_count = g.ids.size();
    out.weights_count = g.weights.size();
    t.check_ok(opal_prt_cpca_compress(&desc, &out), "opal_prt_cpca_compress");
    g.view = {dimension, clusters, pca, vertices, g.means.data(), g.bases.data(), g.ids.data(), g.weights.data()};
    g.reconstructed.resize(matrices.size());
    t.check_ok(opal_prt_cpca_reconstruct(&g.view, g.reconstructed.data(), g.reconstructed.size()),
               "opal_prt_cpca_reconstruct");
    return g;
}

// A lighting desc of `mesh` with mono diffuse transfer (albedos at run time) and the glossy
// matrices of `glossy`, both at `order`. Points into its arguments.
opal_prt_lighting_desc diffuse_and_glossy_desc(const Mesh& mesh, const std::vector<float>& transfer,
                                               const GlossyData& glossy, uint32_t order) {
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.indices = mesh.indices.data();
    desc.transfer = transfer.data();
    desc.transfer_count = transfer.size();
    desc.albedos = mesh.albedos.data();
    desc.vertex_count = mesh.vertex_count();
    desc.triangle_count = mesh.triangle_count();
    desc.order = order;
    desc.channels = 1;
    desc.normals = mesh.normals.data();
    desc.glossy = &glossy.view;
    desc.glossy_order = order;
    desc.glossy_channels = 1;
    return desc;
}

// exposure * k_s * sum_j g_l(j) y_j(R^T r) (M_v l')_j per colour, r the world reflected view
// direction, as opal_prt.h's GLOSSY section specifies; M_v from the CPCA view (reconstructed).
void add_glossy_reference(TestContext& t, const Mesh& mesh, const GlossyData& g, uint32_t order,
                          const std::vector<float>& light, const core::Mat4& model, const Camera& camera,
                          float exposure, const float specular[3], const float bands[], std::vector<double>* colors) {
    const uint32_t n = order * order;
    float r3[9], rt[9];
    rotation3(model, r3);
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) rt[c * 3 + k] = r3[k * 3 + c];
    std::vector<float> object_light(3 * n);
    t.check_ok(opal_sh_rotate(order, rt, 3, light.data(), object_light.data(), 3 * n), "opal_sh_rotate");
    core::Mat4 view_inverse, model_inverse;
    core::mat4_invert(camera.view, &view_inverse);
    core::mat4_invert(model, &model_inverse);
    const double eye[3] = {view_inverse.m[12], view_inverse.m[13], view_inverse.m[14]};
    for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
        double p[3], nw[3];
        for (int r = 0; r < 3; ++r) {
            p[r] = model.m[12 + r];
            nw[r] = 0;
            for (int c = 0; c < 3; ++c) {
                p[r] += double(model.m[c * 4 + r]) * mesh.positions[3 * v + c];
                nw[r] += double(model_inverse.m[r * 4 + c]) * mesh.normals[3 * v + c];  // inverse transpose
            }
        }
        double to_eye[3] = {eye[0] - p[0], eye[1] - p[1], eye[2] - p[2]};
        const double le = std::sqrt(to_eye[0] * to_eye[0] + to_eye[1] * to_eye[1] + to_eye[2] * to_eye[2]);
        const double ln = std::sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2]);
        double dot = 0;
        for (int k = 0; k < 3; ++k) {
            to_eye[k] /= le;
            nw[k] /= ln;
            dot += nw[k] * to_eye[k];
        }
        double reflected[3];
        for (int k = 0; k < 3; ++k) reflected[k] = -to_eye[k] + 2 * dot * nw[k];
        float r_object[3];
        for (int k = 0; k < 3; ++k)
            r_object[k] = float(rt[0 * 3 + k] * reflected[0] + rt[1 * 3 + k] * reflected[1] + rt[2 * 3 + k] * reflected[2]);
        float y[36];
        t.check_ok(opal_sh_evaluate(order, r_object, y, 36), "opal_sh_evaluate");
        const float* m = &g.reconstructed[size_t(v) * n * n];
        for (uint32_t ch = 0; ch < 3; ++ch) {
            double sum = 0;
            for (uint32_t j = 0; j < n; ++j) {
                double e = 0;
                for (uint32_t i = 0; i < n; ++i) e += double(m[j * n + i]) * object_light[ch * n + i];
                sum += bands[int(std::sqrt(double(j)))] * y[j] * e;
            }
            (*colors)[size_t(v) * 3 + ch] += exposure * specular[ch] * sum;
        }
    }
}

}  // namespace

OPAL_CTS_TEST(prt_glossy_cpca, "prt_runtime.glossy_cpca_two_views",
              "CPCA-compressed glossy matrices plus diffuse transfer, per-cluster products on the CPU and the "
              "weighted sum evaluated in the reflected view direction on the GPU (the CPCA rendering identity), from "
              "two cameras: each vs a CPU reference from the reconstructed matrices; the picture is view dependent") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA16F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Mesh mesh;
    add_sphere(&mesh, 16, 32, 0.9f, kSphereCenter, kWarm);
    const uint32_t order = 3;
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_UNSHADOWED, order, 1);
    GlossyData glossy = make_glossy(t, mesh, order);
    opal_prt_lighting_desc desc = diffuse_and_glossy_desc(mesh, transfer, glossy, order);
    const float specular[3] = {0.9f, 0.75f, 0.6f}, bands[3] = {1.0f, 0.8f, 0.45f};
    std::memcpy(desc.specular_color, specular, sizeof(specular));
    std::memcpy(desc.glossy_band_factors, bands, sizeof(bands));
    opal_prt_lighting lighting = nullptr;
    if (!t.check_ok(opal_prt_lighting_create(t.backend(), &desc, &lighting), "opal_prt_lighting_create")) return;
    const std::vector<float> map = make_equirect(48, 24);
    opal_sh_equirect_desc env = {};
    env.header = {OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(env), nullptr};
    env.pixels = map.data();
    env.width = 48;
    env.height = 24;
    env.order = order;
    std::vector<float> light(3 * order * order);
    t.check_ok(opal_sh_project_equirect(&env, light.data(), uint32_t(light.size())), "opal_sh_project_equirect");
    t.check_ok(opal_prt_lighting_set_sh(lighting, order, light.data(), uint32_t(light.size())), "set_sh");

    const float axis[3] = {0.2f, 1.0f, 0.1f};
    const core::Mat4 model = core::mat4_multiply(core::mat4_translation(0.1f, 0.35f, -0.2f), rotation_matrix4(axis, 0.7f));
    const float exposure = 0.9f;
    const float clear[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    Camera cameras[2] = {sphere_camera(t), sphere_camera(t)};
    const float eye2[3] = {-3.0f, 1.2f, 2.2f}, target[3] = {0.0f, 0.35f, 0.0f}, up[3] = {0.0f, 1.0f, 0.0f};
    cameras[1].view = core::mat4_look_at(eye2, target, up);
    std::vector<double> per_view[2];
    for (int c = 0; c < 2; ++c) {
        draw(t, lighting, cameras[c], model, exposure, clear, nullptr);
        std::vector<double> colors = shade_vertices(t, mesh, transfer, order, 1, true, light, model, exposure);
        add_glossy_reference(t, mesh, glossy, order, light, model, cameras[c], exposure, specular, bands, &colors);
        tools::Image expected(kSize, kSize);
        for (size_t i = 0; i < size_t(kSize) * kSize; ++i) std::memcpy(&expected.rgba[i * 4], clear, sizeof(clear));
        std::vector<float> expected_depth(size_t(kSize) * kSize, 1.0f);
        reference_image(cameras[c], model, mesh, colors, false, &expected, &expected_depth);
        const tools::Image actual = read_color(t);
        const std::string name = c == 0 ? "color.view0" : "color.view1";
        t.compare_image(name, actual, expected, 4, 4e-3, kEdgeFraction, 0.5f);
        t.keep_for_cross_backend(name, actual, 4, 4e-3, kEdgeFraction, 0.5f);
        per_view[c] = colors;
    }
    double change = 0;
    for (size_t i = 0; i < per_view[0].size(); ++i) change = std::max(change, std::fabs(per_view[0][i] - per_view[1][i]));
    t.metric_at_least("vertex_radiance_change_between_views", change, 0.05);
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
}

OPAL_CTS_TEST(prt_glossy_baked, "prt_runtime.glossy_baked_cpca_sphere",
              "glossy-only lighting from opal_prt_bake_glossy matrices (unshadowed, order 3 -> 3) compressed by "
              "opal_prt_cpca_compress, with the lobe factors of opal_prt_glossy_lobe (e = 4) applied at run time: "
              "vs the CPU reference of the GLOSSY runtime formula from the reconstructed matrices") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA16F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Mesh mesh;
    add_sphere(&mesh, 12, 24, 0.9f, kSphereCenter, kWarm);
    const uint32_t order = 3, n = order * order, dimension = n * n;
    opal_prt_glossy_bake_desc bake_desc = {};
    bake_desc.header = {OPAL_STRUCTURE_TYPE_PRT_GLOSSY_BAKE_DESC, sizeof(bake_desc), nullptr};
    bake_desc.positions = mesh.positions.data();
    bake_desc.normals = mesh.normals.data();
    bake_desc.indices = mesh.indices.data();
    bake_desc.vertex_count = mesh.vertex_count();
    bake_desc.triangle_count = mesh.triangle_count();
    bake_desc.light_order = order;
    bake_desc.transfer_order = order;
    bake_desc.mode = OPAL_PRT_BAKE_MODE_UNSHADOWED;
    bake_desc.rays_per_vertex = 64;
    bake_desc.seed = 5;
    bake_desc.channels = 1;
    std::vector<float> matrices(size_t(mesh.vertex_count()) * dimension);
    if (!t.check_ok(opal_prt_bake_glossy(&bake_desc, matrices.data(), matrices.size()), "opal_prt_bake_glossy")) return;

    GlossyData g;
    const uint32_t clusters = 4, pca = 4, vertices = mesh.vertex_count();
    g.means.resize(size_t(clusters) * dimension);
    g.bases.resize(size_t(clusters) * pca * dimension);
    g.weights.resize(size_t(vertices) * pca);
    g.ids.resize(vertices);
    opal_prt_cpca_desc cpca = {};
    cpca.header = {OPAL_STRUCTURE_TYPE_PRT_CPCA_DESC, sizeof(cpca), nullptr};
    cpca.vectors = matrices.data();
    cpca.sample_count = vertices;
    cpca.dimension = dimension;
    cpca.cluster_count = clusters;
    cpca.pca_count = pca;
    cpca.iterations = 2;
    cpca.seed = 9;
    opal_prt_cpca_output out = {};
    out.header = {OPAL_STRUCTURE_TYPE_PRT_CPCA_OUTPUT, sizeof(out), nullptr};
    out.means = g.means.data();
    out.bases = g.bases.data();
    out.cluster_ids = g.ids.data();
    out.weights = g.weights.data();
    out.means_count = g.means.size();
    out.bases_count = g.bases.size();
    out.cluster_ids_count = g.ids.size();
    out.weights_count = g.weights.size();
    if (!t.check_ok(opal_prt_cpca_compress(&cpca, &out), "opal_prt_cpca_compress")) return;
    g.view = {dimension, clusters, pca, vertices, g.means.data(), g.bases.data(), g.ids.data(), g.weights.data()};
    g.reconstructed.resize(matrices.size());
    t.check_ok(opal_prt_cpca_reconstruct(&g.view, g.reconstructed.data(), g.reconstructed.size()),
               "opal_prt_cpca_reconstruct");

    float bands[6] = {};
    t.check_ok(opal_prt_glossy_lobe(order, 4.0f, bands, 6), "opal_prt_glossy_lobe");
    const float specular[3] = {0.8f, 0.8f, 0.9f};
    opal_prt_lighting_desc desc = {};
    desc.header = {OPAL_STRUCTURE_TYPE_PRT_LIGHTING_DESC, sizeof(desc), nullptr};
    desc.positions = mesh.positions.data();
    desc.normals = mesh.normals.data();
    desc.indices = mesh.indices.data();
    desc.vertex_count = vertices;
    desc.triangle_count = mesh.triangle_count();
    desc.order = order;
    desc.glossy = &g.view;
    desc.glossy_order = order;
    desc.glossy_channels = 1;
    std::memcpy(desc.specular_color, specular, sizeof(specular));
    std::memcpy(desc.glossy_band_factors, bands, sizeof(float) * order);
    opal_prt_lighting lighting = nullptr;
    if (!t.check_ok(opal_prt_lighting_create(t.backend(), &desc, &lighting), "opal_prt_lighting_create")) return;
    const std::vector<float> map = make_equirect(48, 24);
    opal_sh_equirect_desc env = {};
    env.header = {OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(env), nullptr};
    env.pixels = map.data();
    env.width = 48;
    env.height = 24;
    t.check_ok(opal_prt_lighting_set_equirect(lighting, &env), "opal_prt_lighting_set_equirect");
    env.order = order;
    std::vector<float> light(3 * n);
    t.check_ok(opal_sh_project_equirect(&env, light.data(), uint32_t(light.size())), "opal_sh_project_equirect");

    const float axis[3] = {1.0f, 0.3f, 0.2f};
    const core::Mat4 model = core::mat4_multiply(core::mat4_translation(0.0f, 0.35f, 0.0f), rotation_matrix4(axis, 0.5f));
    const Camera camera = sphere_camera(t);
    const float clear[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const float exposure = 1.2f;
    draw(t, lighting, camera, model, exposure, clear, nullptr);
    std::vector<double> colors(size_t(vertices) * 3, 0.0);
    add_glossy_reference(t, mesh, g, order, light, model, camera, exposure, specular, bands, &colors);
    tools::Image expected(kSize, kSize);
    for (size_t i = 0; i < size_t(kSize) * kSize; ++i) std::memcpy(&expected.rgba[i * 4], clear, sizeof(clear));
    std::vector<float> expected_depth(size_t(kSize) * kSize, 1.0f);
    reference_image(camera, model, mesh, colors, false, &expected, &expected_depth);
    const tools::Image actual = read_color(t);
    t.compare_image("color", actual, expected, 4, 4e-3, kEdgeFraction, 0.5f);
    t.keep_for_cross_backend("color", actual, 4, 4e-3, kEdgeFraction, 0.5f);
    double brightest = 0;
    for (double c : colors) brightest = std::max(brightest, c);
    t.metric_at_least("brightest_vertex_radiance", brightest, 0.2);
    t.check_ok(opal_prt_lighting_destroy(lighting), "opal_prt_lighting_destroy");
}


namespace {

// The mesh laid out as an engine might keep it: one buffer of interleaved 32-byte vertices
// (a float of other data, the position, four more floats) after a 64-byte header, then 16-bit
// indices at a 2-byte-aligned offset. Returns the bytes and fills the geometry's layout.
std::vector<unsigned char> interleave(const Mesh& mesh, opal_prt_host_geometry* geometry) {
    const uint32_t stride = 32, vertices = mesh.vertex_count();
    const size_t vertex_start = 64, index_start = vertex_start + size_t(vertices) * stride + 2;
    std::vector<unsigned char> bytes(index_start + mesh.indices.size() * 2 + 6, 0xA5);
    for (uint32_t v = 0; v < vertices; ++v) {
        const float junk[8] = {-7.0f, mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2],
                               1e30f, -1e30f, 3.0f, 4.0f};
        std::memcpy(&bytes[vertex_start + size_t(v) * stride], junk, sizeof(junk));
    }
    for (size_t i = 0; i < mesh.indices.size(); ++i) {
        const uint16_t index = uint16_t(mesh.indices[i]);
        std::memcpy(&bytes[index_start + 2 * i], &index, 2);
    }
    *geometry = {};
    geometry->header = {OPAL_STRUCTURE_TYPE_PRT_HOST_GEOMETRY, sizeof(*geometry), nullptr};
    geometry->position_buffer_size = bytes.size();
    geometry->position_offset = vertex_start + 4;
    geometry->position_stride = stride;
    geometry->index_type = OPAL_PRT_INDEX_TYPE_UINT16;
    geometry->index_buffer_size = bytes.size();
    geometry->index_offset = index_start;
    geometry->index_count = uint32_t(mesh.indices.size());
    return bytes;
}

double max_difference(const tools::Image& a, const tools::Image& b) {
    double worst = a.rgba.size() == b.rgba.size() ? 0.0 : 1e30;
    for (size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
        worst = std::max(worst, double(std::fabs(a.rgba[i] - b.rgba[i])));
    return worst;
}

}  // namespace

OPAL_CTS_TEST(prt_host_geometry, "prt_runtime.host_geometry",
              "the lighting draws from the host's own buffer (interleaved 32-byte vertices at an offset, 16-bit "
              "indices in the same buffer): the same picture, bit for bit, as Opal's own buffers, diffuse + glossy; "
              "a host buffer that is not one, too small or holding a bad index is refused by name") {
    hosts::Host& host = t.host();
    if (!t.check(host.create_targets(kSize, kSize, hosts::ColorFormat::RGBA16F, hosts::DepthFormat::Depth32F),
                 "create_targets: " + host.error()))
        return;
    Mesh mesh;
    add_sphere(&mesh, 16, 32, 0.9f, kSphereCenter, kWarm);
    const float floor_albedo[3] = {0.6f, 0.6f, 0.6f};
    add_floor(&mesh, 6, 2.0f, -0.9f, floor_albedo);
    const uint32_t order = 3;
    const std::vector<float> transfer = bake(t, mesh, OPAL_PRT_BAKE_MODE_SHADOWED, order, 1);
    GlossyData glossy = make_glossy(t, mesh, order);
    opal_prt_lighting_desc desc = diffuse_and_glossy_desc(mesh, transfer, glossy, order);

    opal_prt_host_geometry geometry;
    const std::vector<unsigned char> bytes = interleave(mesh, &geometry);
    const uint64_t buffer = host.create_geometry_buffer(bytes.data(), bytes.size());
    if (!t.check(buffer != 0, "host create_geometry_buffer: " + host.error())) return;
    geometry.position_buffer = geometry.index_buffer = buffer;

    opal_prt_lighting owned = nullptr, hosted = nullptr;
    t.check_ok(opal_prt_lighting_create(t.backend(), &desc, &owned), "opal_prt_lighting_create (Opal's buffers)");
    opal_prt_lighting_desc host_desc = desc;
    host_desc.header.next = &geometry;
    host_desc.positions = nullptr;  // ignored with host geometry: the host's buffer supplies them
    host_desc.indices = nullptr;
    host_desc.triangle_count = 0;
    t.check_ok(opal_prt_lighting_create(t.backend(), &host_desc, &hosted), "opal_prt_lighting_create (host geometry)");
    if (!owned || !hosted) return;

    const std::vector<float> map = make_equirect(48, 24);
    opal_sh_equirect_desc env = {};
    env.header = {OPAL_STRUCTURE_TYPE_SH_EQUIRECT_DESC, sizeof(env), nullptr};
    env.pixels = map.data();
    env.width = 48;
    env.height = 24;
    t.check_ok(opal_prt_lighting_set_equirect(owned, &env), "set_equirect (owned)");
    t.check_ok(opal_prt_lighting_set_equirect(hosted, &env), "set_equirect (hosted)");
    const float axis[3] = {0.3f, 1.0f, 0.0f};
    const core::Mat4 model = rotation_matrix4(axis, 0.5f);
    const float clear[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    const Camera camera = sphere_camera(t);
    draw(t, owned, camera, model, 1.0f, clear, nullptr);
    const tools::Image reference = read_color(t);
    const std::vector<float> reference_depth = read_depth(t);
    draw(t, hosted, camera, model, 1.0f, clear, nullptr);
    const tools::Image actual = read_color(t);
    const std::vector<float> actual_depth = read_depth(t);
    t.metric_at_most("max_abs_diff_host_vs_opal_buffers", max_difference(actual, reference), 0.0);
    double depth_diff = 0;
    for (size_t i = 0; i < actual_depth.size() && i < reference_depth.size(); ++i)
        depth_diff = std::max(depth_diff, double(std::fabs(actual_depth[i] - reference_depth[i])));
    t.metric_at_most("max_depth_diff_host_vs_opal_buffers", depth_diff, 0.0);
    double lit = 0;
    for (size_t i = 0; i < actual.rgba.size(); i += 4) lit = std::max(lit, double(actual.rgba[i]));
    t.metric_at_least("brightest_red", lit, 0.05);  // the picture is not empty
    t.keep_for_cross_backend("color", actual, 4, 4e-3, kEdgeFraction, 0.5f);

    // The same buffer given as a host resource (opal_host_buffer + the backend's struct).
    opal_gl_buffer gl_buffer = {{OPAL_STRUCTURE_TYPE_GL_BUFFER, sizeof(opal_gl_buffer), nullptr}, uint32_t(buffer), 0};
    opal_vulkan_buffer vk_buffer = {{OPAL_STRUCTURE_TYPE_VULKAN_BUFFER, sizeof(opal_vulkan_buffer), nullptr},
                                    reinterpret_cast<VkBuffer>(uintptr_t(buffer)),
                                    VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | VK_BUFFER_USAGE_INDEX_BUFFER_BIT, 0};
    const void* backend_buffer = t.is_vulkan() ? static_cast<const void*>(&vk_buffer) : &gl_buffer;
    opal_host_buffer resource = {{OPAL_STRUCTURE_TYPE_HOST_BUFFER, sizeof(opal_host_buffer), backend_buffer},
                                 bytes.size()};
    opal_prt_host_geometry by_resource = geometry;
    by_resource.position_buffer = by_resource.index_buffer = 0;
    by_resource.position_buffer_size = by_resource.index_buffer_size = 0;
    by_resource.position_resource = by_resource.index_resource = &resource;
    opal_prt_lighting_desc resource_desc = host_desc;
    resource_desc.header.next = &by_resource;
    opal_prt_lighting resourced = nullptr;
    if (t.check_ok(opal_prt_lighting_create(t.backend(), &resource_desc, &resourced),
                   "opal_prt_lighting_create (host resources)")) {
        t.check_ok(opal_prt_lighting_set_equirect(resourced, &env), "set_equirect (resources)");
        draw(t, resourced, camera, model, 1.0f, clear, nullptr);
        t.metric_at_most("max_abs_diff_host_resource_vs_opal_buffers", max_difference(read_color(t), reference), 0.0);
        opal_prt_lighting_destroy(resourced);
    }
    // The other backend's struct, a missing Vulkan usage bit, and both forms at once are refused.
    auto refused_resource = [&](const opal_host_buffer& r, const opal_prt_host_geometry& g, uint32_t id,
                                const char* what) {
        opal_prt_host_geometry with = g;
        with.position_resource = &r;
        opal_prt_lighting_desc d = host_desc;
        d.header.next = &with;
        opal_prt_lighting out = nullptr;
        const opal_result result = opal_prt_lighting_create(t.backend(), &d, &out);
        t.check(result == OPAL_ERROR_INVALID_ARGUMENT && opal_get_last_message_id() == id && out == nullptr,
                std::string(what) + ": got " + std::to_string(int(result)) + " (" + opal_get_last_error_message() + ")");
        if (out) opal_prt_lighting_destroy(out);
    };
    opal_host_buffer other = resource;
    other.header.next = t.is_vulkan() ? static_cast<const void*>(&gl_buffer) : &vk_buffer;
    refused_resource(other, by_resource, OPAL_MESSAGE_WRONG_BACKEND, "the other backend's buffer struct");
    if (t.is_vulkan()) {
        opal_vulkan_buffer no_vertex = vk_buffer;
        no_vertex.usage = VK_BUFFER_USAGE_INDEX_BUFFER_BIT;
        opal_host_buffer without = resource;
        without.header.next = &no_vertex;
        refused_resource(without, by_resource, OPAL_MESSAGE_HOST_BUFFER_USAGE, "a Vulkan buffer without VERTEX_BUFFER usage");
    }
    opal_prt_host_geometry both = by_resource;
    both.position_buffer = buffer;
    refused_resource(resource, both, OPAL_MESSAGE_PRT_HOST_GEOMETRY_MIXED, "a handle and a host resource at once");

    // Refusals, each naming the problem; nothing is created.
    auto refused = [&](const opal_prt_host_geometry& g, opal_result expected, const char* what) {
        opal_prt_lighting_desc d = host_desc;
        d.header.next = &g;
        opal_prt_lighting out = nullptr;
        const opal_result result = opal_prt_lighting_create(t.backend(), &d, &out);
        t.check(result == expected && out == nullptr && std::strstr(opal_get_last_error_message(), "host") != nullptr,
                std::string(what) + ": got " + std::to_string(int(result)) + " (" + opal_get_last_error_message() + ")");
        if (out) opal_prt_lighting_destroy(out);
    };
    opal_prt_host_geometry bad = geometry;
    bad.position_buffer_size = bytes.size() / 2;
    refused(bad, OPAL_ERROR_INVALID_ARGUMENT, "positions past the stated size");
    t.check(opal_get_last_message_id() == uint32_t(OPAL_MESSAGE_PRT_HOST_GEOMETRY_OUT_OF_BOUNDS),
            "positions past the stated size: message id " + std::to_string(opal_get_last_message_id()));
    if (!t.is_vulkan()) {
        bad = geometry;
        bad.position_buffer = 987654;
        refused(bad, OPAL_ERROR_INVALID_ARGUMENT, "a GL name that is no buffer");
        bad = geometry;
        bad.index_buffer_size = bytes.size() + 4;
        refused(bad, OPAL_ERROR_INVALID_ARGUMENT, "a size beyond the GL buffer");
        bad = geometry;
        bad.position_buffer_size = bad.index_buffer_size = 0;  // GL's own size
        opal_prt_lighting_desc fewer = host_desc;
        fewer.header.next = &bad;
        fewer.vertex_count = 40;  // the sphere's indices reach far beyond vertex 40
        fewer.transfer_count = uint64_t(40) * order * order;
        fewer.glossy = nullptr;
        fewer.normals = nullptr;
        fewer.glossy_order = fewer.glossy_channels = 0;
        fewer.albedos = nullptr;
        opal_prt_lighting out = nullptr;
        t.check(opal_prt_lighting_create(t.backend(), &fewer, &out) == OPAL_ERROR_INVALID_ARGUMENT &&
                    std::strstr(opal_get_last_error_message(), "must be < vertex_count 40") != nullptr &&
                    opal_get_last_message_id() == uint32_t(OPAL_MESSAGE_PRT_TRIANGLE_INDEX),
                std::string("an index >= vertex_count in the host's buffer: ") + opal_get_last_error_message());
    } else {
        bad = geometry;
        bad.index_buffer_size = 0;
        refused(bad, OPAL_ERROR_INVALID_ARGUMENT, "Vulkan without a size");
    }

    t.check_ok(opal_prt_lighting_destroy(owned), "opal_prt_lighting_destroy (owned)");
    if (!t.is_vulkan()) {
        // A host that deletes its buffer under a live lighting gets an error at render, not a crash,
        // and its frame is left as it was.
        host.destroy_geometry_buffer(buffer);
        const float grey[4] = {0.25f, 0.5f, 0.75f, 1.0f};
        t.check(host.clear_targets(grey, 1.0f), "clear_targets");
        const void* targets = host.begin_frame();
        if (t.check(targets != nullptr, "host begin_frame: " + host.error())) {
            opal_frame_desc frame = make_frame_desc(camera, targets);
            opal_prt_render_desc render;
            opal_prt_render_desc_defaults(&render);
            t.check(opal_prt_lighting_render(hosted, &frame, &render) == OPAL_ERROR_INVALID_STATE,
                    std::string("render after the host deleted its buffer: ") + opal_get_last_error_message());
            t.check(host.end_frame(), "host end_frame: " + host.error());
            const tools::Image after = read_color(t);
            double off = 0;
            for (size_t i = 0; i < after.rgba.size(); ++i) off = std::max(off, double(std::fabs(after.rgba[i] - grey[i % 4])));
            t.metric_at_most("frame_change_after_refused_render", off, 1e-3);
        }
    }
    t.check_ok(opal_prt_lighting_destroy(hosted), "opal_prt_lighting_destroy (hosted)");
    host.destroy_geometry_buffer(buffer);  // Vulkan: after the lighting that drew from it
}

}  // namespace opal::cts
