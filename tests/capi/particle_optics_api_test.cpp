// The ParticleFX optics through the C ABI (opal_particles.h, OPTICS section, and the CPU
// reference renderers of opal_particles_reference.h, from libopal_reference): known answers of
// spherical billboards (Umenhoffer et al. 2006; each test names the property it checks) in
// float precision, the reference image against rays the test builds itself, and bad input on
// every function (each error names the argument).
#include <opal/opal_particles.h>
#include <opal/opal_particles_reference.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
const float kNan = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

void expect_rejected(opal_result result, uint32_t id, const char* argument) {
    EXPECT_EQ(result, OPAL_ERROR_INVALID_ARGUMENT) << argument;
    EXPECT_EQ(opal_get_last_message_id(), id) << argument << ": " << opal_get_last_error_message();
    EXPECT_NE(std::strstr(opal_get_last_error_message(), argument), nullptr)
        << "message \"" << opal_get_last_error_message() << "\" does not name " << argument;
}

opal_particle_optics_desc optics_desc() {
    opal_particle_optics_desc desc;
    EXPECT_EQ(opal_particle_optics_desc_defaults(&desc), OPAL_OK);
    return desc;
}

// A particle on the view axis at `depth` emitting `emission` (albedo 0).
opal_particle_sphere_optics particle(float depth, float radius, float density, float r = 0, float g = 0, float b = 0) {
    opal_particle_sphere_optics p{};
    p.center[2] = -depth;
    p.radius = radius;
    p.density = density;
    p.emission[0] = r;
    p.emission[1] = g;
    p.emission[2] = b;
    return p;
}

// The centre ray of the view (the eye looking down -Z), or one parallel to it at (x, y).
opal_particle_ray axis_ray(float x = 0, float y = 0, float scene_depth = kInf) {
    return opal_particle_ray{{x, y, 0}, {0, 0, -1}, scene_depth};
}

// The premultiplied layer of `particles` on the centre ray.
std::vector<float> shade(const opal_particle_optics_desc& desc, const std::vector<opal_particle_sphere_optics>& particles,
                         const opal_particle_ray& ray = axis_ray()) {
    std::vector<float> rgba(4, -1.0f);
    EXPECT_EQ(opal_particle_shade_rays(&desc, particles.data(), uint32_t(particles.size()), &ray, 1, rgba.data()),
              OPAL_OK)
        << opal_get_last_error_message();
    return rgba;
}

// The layer over an opaque background of radiance `background`.
std::vector<float> over(std::vector<float> layer, float background) {
    std::vector<float> destination = {background, background, background, 1.0f};
    EXPECT_EQ(opal_particle_blend_over(layer.data(), 1, destination.data()), OPAL_OK);
    return destination;
}

// Density giving alpha on the centre ray of a radius-1 sphere: 1 - exp(-2 tau) = alpha.
float density_for(double alpha) { return float(-std::log(1.0 - alpha) / 2.0); }

TEST(ParticleOpticsApi, CentreRayAndOpaquePlaneThroughTheAbi) {
    opal_particle_optics_desc desc = optics_desc();
    const opal_particle_sphere_optics p = particle(10, 1, 1);
    const opal_particle_ray rays[3] = {axis_ray(), axis_ray(0, 0, 10.0f), axis_ray(0.5f, 0, 10.0f)};
    float alphas[3];
    for (uint32_t model : {OPAL_PARTICLE_RAY_MODEL_PAPER, OPAL_PARTICLE_RAY_MODEL_PERSPECTIVE}) {
        desc.ray_model = model;
        ASSERT_EQ(opal_particle_opacity(&desc, &p, rays, 3, alphas), OPAL_OK) << opal_get_last_error_message();
        EXPECT_NEAR(alphas[0], 0.864665, 1e-6);
        EXPECT_NEAR(alphas[1], 0.632121, 1e-6);
        EXPECT_NEAR(alphas[2], 0.351448, 1e-6);
    }
}

TEST(ParticleOpticsApi, MissedParticleLeavesThePixelBitForBit) {
    const opal_particle_optics_desc desc = optics_desc();
    const std::vector<opal_particle_sphere_optics> particles = {particle(10, 1, 5, 1, 1, 1)};
    const std::vector<float> layer = shade(desc, particles, axis_ray(1.0f, 0));
    EXPECT_EQ(layer, std::vector<float>(4, 0.0f));
    float destination[4] = {0.1f, 0.7f, 1.0f / 3.0f, 0.9f}, before[4];
    std::memcpy(before, destination, sizeof(before));
    ASSERT_EQ(opal_particle_blend_over(layer.data(), 1, destination), OPAL_OK);
    EXPECT_EQ(std::memcmp(before, destination, sizeof(before)), 0);
}

TEST(ParticleOpticsApi, SortingMatters) {
    opal_particle_optics_desc desc = optics_desc();
    const opal_particle_sphere_optics near_red = particle(5, 1, density_for(0.5), 1, 0, 0);
    const opal_particle_sphere_optics far_blue = particle(10, 1, density_for(0.5), 0, 0, 1);
    const std::vector<float> right = {0.5f, 0.0f, 0.25f, 0.75f}, wrong = {0.25f, 0.0f, 0.5f, 0.75f};
    // Sorted by depth whatever the array order...
    for (const auto& particles : {std::vector<opal_particle_sphere_optics>{near_red, far_blue},
                                  std::vector<opal_particle_sphere_optics>{far_blue, near_red}}) {
        const std::vector<float> layer = shade(desc, particles);
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(layer[c], right[c], 1e-6) << c;
    }
    // ...and in array order on request: drawing the near particle first is the wrong picture.
    desc.keep_order = 1;
    const std::vector<float> layer = shade(desc, {near_red, far_blue});
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(layer[c], wrong[c], 1e-6) << c;
    const float red[4] = {0.5f, 0, 0, 0.5f}, blue[4] = {0, 0, 0.5f, 0.5f};
    float layers[8], black[4] = {0, 0, 0, 1};
    std::memcpy(layers, blue, sizeof(blue));
    std::memcpy(layers + 4, red, sizeof(red));
    ASSERT_EQ(opal_particle_blend_over(layers, 2, black), OPAL_OK);
    EXPECT_NEAR(black[0], 0.5, 1e-7);
    EXPECT_NEAR(black[2], 0.25, 1e-7);
}

TEST(ParticleOpticsApi, AbsorbersCommute) {
    opal_particle_optics_desc desc = optics_desc();
    const struct {
        int count;
        double alpha, opacity;
    } cases[] = {{4, 0.25, 0.683594}, {10, 0.1, 0.651322}};
    for (const auto& c : cases) {
        std::vector<opal_particle_sphere_optics> particles;
        for (int i = 0; i < c.count; ++i) particles.push_back(particle(3.0f + 2.5f * i, 1, density_for(c.alpha)));
        const std::vector<float> layer = shade(desc, particles);
        EXPECT_NEAR(layer[3], c.opacity, 1e-6);
        EXPECT_NEAR(over(layer, 1.0f)[0], 1.0 - c.opacity, 1e-6);
    }
    // Distinct absorbers in all 24 drawing orders give the same pixel.
    desc.keep_order = 1;
    std::vector<opal_particle_sphere_optics> particles;
    for (int i = 0; i < 4; ++i) particles.push_back(particle(3.0f + 2.5f * i, 1, density_for(0.1 * (i + 1))));
    const double expected = 0.9 * 0.8 * 0.7 * 0.6;
    std::vector<int> order = {0, 1, 2, 3};
    do {
        std::vector<opal_particle_sphere_optics> drawn;
        for (int i : order) drawn.push_back(particles[i]);
        EXPECT_NEAR(over(shade(desc, drawn), 1.0f)[1], expected, 1e-6);
    } while (std::next_permutation(order.begin(), order.end()));
}

TEST(ParticleOpticsApi, FireIsEmissionOnly) {
    opal_particle_optics_desc desc = optics_desc();
    const std::vector<opal_particle_sphere_optics> fire = {particle(10, 1, density_for(0.5), 1.0f, 0.380f, 0.068f)};
    const double expected[3] = {0.600, 0.290, 0.134};
    std::vector<float> pixel = over(shade(desc, fire), 0.2f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(pixel[c], expected[c], 1e-6) << c;
    // Albedo 0: lights do not change fire.
    desc.light_direction[2] = -1;
    desc.light_irradiance[0] = desc.light_irradiance[1] = desc.light_irradiance[2] = 5;
    desc.ambient_radiance[1] = 2;
    pixel = over(shade(desc, fire), 0.2f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(pixel[c], expected[c], 1e-6) << c;
}

TEST(ParticleOpticsApi, DustAndSmokeScatterOnlyLight) {
    opal_particle_optics_desc desc = optics_desc();
    opal_particle_sphere_optics smoke = particle(10, 1, 0.4f);
    smoke.albedo = 0.2f;
    EXPECT_NEAR(over(shade(desc, {smoke}), 1.0f)[0], 0.449329, 1e-6);

    // Single scattering: a dust particle between the eye and the light (mu = 1) scatters
    // alpha a (E p(1, g) + L_ambient).
    opal_particle_sphere_optics dust = smoke;
    dust.albedo = 0.9f;
    desc.light_direction[2] = -1;  // towards the light: straight ahead
    desc.light_irradiance[0] = 1;
    desc.light_irradiance[1] = 2;
    desc.ambient_radiance[2] = 0.5f;
    const double alpha = 0.550671;
    for (uint32_t phase : {OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN, OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS}) {
        desc.phase_function = phase;
        const double p = phase == OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN ? 0.079577 : 0.119366;
        const std::vector<float> layer = shade(desc, {dust});
        EXPECT_NEAR(layer[0], alpha * 0.9 * p, 1e-6);
        EXPECT_NEAR(layer[1], alpha * 0.9 * 2 * p, 1e-6);
        EXPECT_NEAR(layer[2], alpha * 0.9 * 0.5, 1e-6);
        EXPECT_NEAR(layer[3], alpha, 1e-6);
    }
    // Forward-scattering dust (g = 0.5) against the light is brighter: HG(1, 0.5) = 0.477465.
    desc.phase_function = OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN;
    opal_particle_sphere_optics forward = dust;
    forward.phase_g = 0.5f;
    EXPECT_NEAR(shade(desc, {forward})[0], alpha * 0.9 * 0.477465, 1e-6);
    desc.light_direction[2] = 1;  // the light behind the viewer: back scattering, mu = -1
    EXPECT_NEAR(shade(desc, {forward})[0], alpha * 0.9 * 0.75 / (4 * kPi * 1.5 * 1.5 * 1.5), 1e-6);
    // Seen from the side (light along +X: mu = 0), Cornette-Shanks at g = 0 halves.
    desc.phase_function = OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS;
    desc.light_direction[0] = 1;
    desc.light_direction[2] = 0;
    EXPECT_NEAR(shade(desc, {dust})[0], alpha * 0.9 * 0.059683, 1e-6);
}

// Bilinear sampling of a phase table at (mu, g) with clamp-to-edge, as a shader would.
double sample_table(const std::vector<float>& table, uint32_t columns, uint32_t rows, double mu, double g, double g_min,
                    double g_max) {
    const double u = (mu + 1.0) / 2.0 * (columns - 1), v = (g - g_min) / (g_max - g_min) * (rows - 1);
    const uint32_t i = std::min(uint32_t(u), columns - 2), j = std::min(uint32_t(v), rows - 2);
    const double fu = u - i, fv = v - j;
    auto at = [&](uint32_t a, uint32_t b) { return double(table[size_t(b) * columns + a]); };
    return (1 - fv) * ((1 - fu) * at(i, j) + fu * at(i + 1, j)) + fv * ((1 - fu) * at(i, j + 1) + fu * at(i + 1, j + 1));
}

TEST(ParticleOpticsApi, PhaseFunctionsAndTable) {
    const float mu[3] = {1.0f, -1.0f, 0.0f};
    float out[3];
    ASSERT_EQ(opal_particle_phase_evaluate(OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS, 0.5f, mu, 1, out), OPAL_OK);
    EXPECT_NEAR(out[0], 0.636620, 1e-6);
    ASSERT_EQ(opal_particle_phase_evaluate(OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS, 0.0f, mu, 3, out), OPAL_OK);
    EXPECT_NEAR(out[0], 0.119366, 1e-6);
    EXPECT_NEAR(out[1], 0.119366, 1e-6);
    EXPECT_NEAR(out[2], 0.059683, 1e-6);
    ASSERT_EQ(opal_particle_phase_evaluate(OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN, 0.5f, mu, 1, out), OPAL_OK);
    EXPECT_NEAR(out[0], 0.477465, 1e-6);
    float in_place[3] = {0.3f, -0.7f, 1.0f};
    ASSERT_EQ(opal_particle_phase_evaluate(OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN, 0.0f, in_place, 3, in_place),
              OPAL_OK);
    for (float value : in_place) EXPECT_NEAR(value, 0.079577, 1e-6);

    // Layout: row j is g_j, column i is mu_i, the samples on the texel centres.
    opal_particle_phase_table_desc desc{};
    desc.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_PHASE_TABLE_DESC;
    desc.header.size = sizeof(desc);
    desc.phase_function = OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS;
    desc.cos_count = 5;
    desc.g_count = 3;
    desc.g_min = -0.5f;
    desc.g_max = 0.5f;
    std::vector<float> table(15);
    ASSERT_EQ(opal_particle_phase_table(&desc, table.data(), 15), OPAL_OK) << opal_get_last_error_message();
    EXPECT_NEAR(table[1 * 5 + 4], 0.119366, 1e-6);  // g = 0, mu = 1
    EXPECT_NEAR(table[1 * 5 + 2], 0.059683, 1e-6);  // g = 0, mu = 0
    EXPECT_NEAR(table[2 * 5 + 4], 0.636620, 1e-6);  // g = 0.5, mu = 1
    // The paper's single row g = 0.
    desc.g_count = 1;
    desc.g_min = desc.g_max = 0.0f;
    ASSERT_EQ(opal_particle_phase_table(&desc, table.data(), 5), OPAL_OK);
    EXPECT_NEAR(table[0], 0.119366, 1e-6);

    // Between samples the table matches the analytic function within its interpolation error,
    // which is second order: 4x the resolution, about 1/16 of the error (the worst relative
    // error sits at mu = 1, g = 0.5, where p''/p is largest).
    auto worst_error = [&](uint32_t phase, uint32_t columns, uint32_t rows) {
        opal_particle_phase_table_desc d = desc;
        d.phase_function = phase;
        d.cos_count = columns;
        d.g_count = rows;
        d.g_min = -0.5f;
        d.g_max = 0.5f;
        std::vector<float> t(size_t(columns) * rows);
        EXPECT_EQ(opal_particle_phase_table(&d, t.data(), uint32_t(t.size())), OPAL_OK);
        double worst = 0.0;
        for (int a = 0; a <= 50; ++a)
            for (int b = 0; b <= 20; ++b) {
                const float m = float(-1.0 + 2.0 * (a + 0.37) / 51.0), g = float(-0.5 + (b + 0.41) / 21.0);
                float exact;
                EXPECT_EQ(opal_particle_phase_evaluate(phase, g, &m, 1, &exact), OPAL_OK);
                worst = std::max(worst, std::fabs(sample_table(t, columns, rows, m, g, -0.5, 0.5) - exact) / exact);
            }
        return worst;
    };
    for (uint32_t phase : {OPAL_PARTICLE_PHASE_FUNCTION_HENYEY_GREENSTEIN, OPAL_PARTICLE_PHASE_FUNCTION_CORNETTE_SHANKS}) {
        const double coarse = worst_error(phase, 33, 9), fine = worst_error(phase, 129, 33);
        EXPECT_LT(coarse, 0.06);
        EXPECT_LT(fine, 4e-3);
        EXPECT_GT(coarse / fine, 12.0);
    }
}

opal_particle_blackbody_table_desc blackbody_desc(uint32_t scale, uint32_t texels, float min_t, float max_t) {
    opal_particle_blackbody_table_desc desc{};
    desc.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_BLACKBODY_TABLE_DESC;
    desc.header.size = sizeof(desc);
    desc.scale = scale;
    desc.texel_count = texels;
    desc.min_temperature = min_t;
    desc.max_temperature = max_t;
    return desc;
}

double luminance(const float* rgb) { return 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]; }

TEST(ParticleOpticsApi, BlackbodyTable) {
    float xy[2], xyz[3];
    ASSERT_EQ(opal_particle_blackbody_xyz(2500, nullptr, xy), OPAL_OK);
    EXPECT_NEAR(xy[0], 0.476, 0.005);
    EXPECT_NEAR(xy[1], 0.414, 0.005);
    ASSERT_EQ(opal_particle_blackbody_xyz(3200, xyz, xy), OPAL_OK);
    EXPECT_NEAR(xy[0], 0.423, 0.005);
    EXPECT_NEAR(xy[1], 0.399, 0.005);
    EXPECT_NEAR(xy[0], xyz[0] / (xyz[0] + xyz[1] + xyz[2]), 1e-6);

    const uint32_t n = 71;  // 10 K steps
    std::vector<float> table(n * 3);
    opal_particle_blackbody_table_desc desc = blackbody_desc(OPAL_PARTICLE_BLACKBODY_SCALE_MAX_CHANNEL, n, 2500, 3200);
    ASSERT_EQ(opal_particle_blackbody_table(&desc, table.data(), n * 3), OPAL_OK) << opal_get_last_error_message();
    EXPECT_NEAR(table[1], 0.380, 1.5e-3);
    EXPECT_NEAR(table[2], 0.068, 1.5e-3);
    EXPECT_NEAR(table[(n - 1) * 3 + 1], 0.522, 1.5e-3);
    EXPECT_NEAR(table[(n - 1) * 3 + 2], 0.195, 1.5e-3);
    for (uint32_t i = 0; i < n; ++i) {
        const float* rgb = &table[i * 3];
        EXPECT_EQ(rgb[0], 1.0f);
        EXPECT_GT(rgb[0], rgb[1]);
        EXPECT_GT(rgb[1], rgb[2]);
        EXPECT_GT(rgb[2], 0.0f);
        if (i > 0) {
            EXPECT_GT(rgb[2] / rgb[0], table[(i - 1) * 3 + 2] / table[(i - 1) * 3]);
        }
    }

    desc.scale = OPAL_PARTICLE_BLACKBODY_SCALE_RELATIVE_LUMINANCE;
    ASSERT_EQ(opal_particle_blackbody_table(&desc, table.data(), n * 3), OPAL_OK);
    // (the rounded Rec. 709 luminance weights here agree with the library's to 4e-5)
    EXPECT_NEAR(luminance(&table[(n - 1) * 3]), 1.0, 2e-4);  // reference 0 = the top of the range
    EXPECT_NEAR(luminance(&table[(n - 1) * 3]) / luminance(&table[0]), 9.1, 0.05);
    desc.reference_temperature = 2500;
    ASSERT_EQ(opal_particle_blackbody_table(&desc, table.data(), n * 3), OPAL_OK);
    EXPECT_NEAR(luminance(&table[0]), 1.0, 2e-4);
    EXPECT_NEAR(luminance(&table[(n - 1) * 3]), 9.11, 0.01);

    desc.scale = OPAL_PARTICLE_BLACKBODY_SCALE_UNIT_LUMINANCE;
    desc.reference_temperature = 0;
    ASSERT_EQ(opal_particle_blackbody_table(&desc, table.data(), n * 3), OPAL_OK);
    for (uint32_t i = 0; i < n; ++i) EXPECT_NEAR(luminance(&table[i * 3]), 1.0, 2e-4);
    float color[3];
    ASSERT_EQ(opal_particle_blackbody_color(&desc, 2800, color), OPAL_OK);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(color[c], table[30 * 3 + c]);
}

// Linear sampling of an RGB table at texture coordinate u (clamp to edge), as a shader would.
void sample_rgb(const std::vector<float>& table, uint32_t n, double u, double out[3]) {
    const double x = std::clamp(u * n - 0.5, 0.0, double(n - 1));
    const uint32_t i = std::min(uint32_t(x), n - 2);
    const double f = x - i;
    for (int c = 0; c < 3; ++c) out[c] = (1 - f) * table[i * 3 + c] + f * table[(i + 1) * 3 + c];
}

TEST(ParticleOpticsApi, TemperatureMapping) {
    const struct {
        uint32_t texels;
        float min_t, max_t, v, temperature;
    } cases[] = {{8, 2500, 3200, 0.0f, 2500}, {8, 2500, 3200, 1.0f, 3200}, {61, 1000, 4000, 0.5f, 2850}};
    for (const auto& c : cases) {
        const opal_particle_blackbody_table_desc desc =
            blackbody_desc(OPAL_PARTICLE_BLACKBODY_SCALE_MAX_CHANNEL, c.texels, c.min_t, c.max_t);
        std::vector<float> table(c.texels * 3);
        ASSERT_EQ(opal_particle_blackbody_table(&desc, table.data(), c.texels * 3), OPAL_OK);
        float bias, scale, expected[3];
        ASSERT_EQ(opal_particle_blackbody_table_coordinates(&desc, 2500.0f, 700.0f, &bias, &scale), OPAL_OK);
        ASSERT_EQ(opal_particle_blackbody_color(&desc, c.temperature, expected), OPAL_OK);
        double sampled[3];
        sample_rgb(table, c.texels, bias + scale * c.v, sampled);
        for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(sampled[ch], expected[ch], 1e-5) << c.temperature << " K";
    }
    const opal_particle_blackbody_table_desc desc = blackbody_desc(OPAL_PARTICLE_BLACKBODY_SCALE_MAX_CHANNEL, 8, 2500, 3200);
    float bias, scale;
    ASSERT_EQ(opal_particle_blackbody_table_coordinates(&desc, 2500.0f, 700.0f, &bias, &scale), OPAL_OK);
    EXPECT_NEAR(bias, 0.5 / 8, 1e-7);  // the centre of texel 0
    EXPECT_NEAR(bias + scale, 7.5 / 8, 1e-7);  // the centre of the last texel
}

opal_particle_depth_desc depth_desc(uint32_t clip, uint32_t reversed, uint32_t infinite, uint32_t encoding) {
    opal_particle_depth_desc desc{};
    desc.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC;
    desc.header.size = sizeof(desc);
    desc.near_plane = 0.1f;
    desc.far_plane = 100.0f;
    desc.clip_depth = clip;
    desc.reversed_z = reversed;
    desc.infinite_far = infinite;
    desc.encoding = encoding;
    return desc;
}

TEST(ParticleOpticsApi, DepthLinearisation) {
    const struct {
        opal_particle_depth_desc desc;
        float stored;
    } cases[] = {
        {depth_desc(OPAL_CLIP_DEPTH_ZERO_TO_ONE, 0, 0, OPAL_PARTICLE_DEPTH_ENCODING_WINDOW), 0.986701f},
        {depth_desc(OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE, 0, 0, OPAL_PARTICLE_DEPTH_ENCODING_NDC), 0.973402f},
        {depth_desc(OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE, 0, 0, OPAL_PARTICLE_DEPTH_ENCODING_WINDOW), 0.986701f},
        {depth_desc(OPAL_CLIP_DEPTH_ZERO_TO_ONE, 1, 1, OPAL_PARTICLE_DEPTH_ENCODING_WINDOW), 0.0142857f},
    };
    for (const auto& c : cases) {
        float value = 7.0f;
        ASSERT_EQ(opal_particle_depth_encode(&c.desc, &value, 1, &value), OPAL_OK) << opal_get_last_error_message();
        EXPECT_NEAR(value, c.stored, 1e-6);
        value = c.stored;
        ASSERT_EQ(opal_particle_depth_linearize(&c.desc, &value, 1, &value), OPAL_OK);
        EXPECT_NEAR(value, 7.0, 2e-4);  // 6 printed digits times dz/dd = 489
    }
    // The clear value of an infinite reversed buffer is +infinity: no geometry.
    const opal_particle_depth_desc reversed = cases[3].desc;
    const float ends[2] = {0.0f, 1.0f};
    float depths[2];
    ASSERT_EQ(opal_particle_depth_linearize(&reversed, ends, 2, depths), OPAL_OK);
    EXPECT_EQ(depths[0], kInf);
    EXPECT_NEAR(depths[1], 0.1, 1e-7);
}

// A GL-style perspective projection (column-major).
void perspective(float fovy, float aspect, float near_plane, float far_plane, float m[16]) {
    std::fill(m, m + 16, 0.0f);
    const float f = 1.0f / std::tan(fovy / 2);
    m[0] = f / aspect;
    m[5] = f;
    m[10] = (far_plane + near_plane) / (near_plane - far_plane);
    m[11] = -1.0f;
    m[14] = 2.0f * far_plane * near_plane / (near_plane - far_plane);
}

TEST(ParticleOpticsApi, ReferenceImageMatchesItsPixelRaysWithRowZeroAtTheBottom) {
    const uint32_t width = 33, height = 21;
    const float fovy = float(kPi / 3), aspect = float(width) / height;
    opal_particle_reference_image_desc image{};
    image.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC;
    image.header.size = sizeof(image);
    perspective(fovy, aspect, 0.1f, 100.0f, image.projection);
    image.width = width;
    image.height = height;
    std::vector<float> depth(width * height, 10.3f);  // an opaque wall through the particles
    image.scene_depth = depth.data();
    const std::vector<opal_particle_sphere_optics> particles = {particle(10, 1, 0.5f, 1, 1, 1),
                                                                particle(10.5f, 0.8f, 0.7f, 0, 1, 0)};
    std::vector<opal_particle_sphere_optics> raised = particles;
    raised[1].center[1] = 3.0f;  // above the view axis: in the upper rows
    for (uint32_t model : {OPAL_PARTICLE_RAY_MODEL_PAPER, OPAL_PARTICLE_RAY_MODEL_PERSPECTIVE}) {
        opal_particle_optics_desc desc = optics_desc();
        desc.ray_model = model;
        std::vector<float> pixels(width * height * 4);
        ASSERT_EQ(opal_particle_render_reference(&desc, &image, raised.data(), 2, pixels.data(), pixels.size()), OPAL_OK)
            << opal_get_last_error_message();
        // The same rays built here: through the pixel centre of the view frustum.
        const double tan_half = std::tan(fovy / 2.0);
        std::vector<opal_particle_ray> rays;
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x) {
                const double ndc_x = 2.0 * (x + 0.5) / width - 1.0, ndc_y = 2.0 * (y + 0.5) / height - 1.0;
                rays.push_back({{0, 0, 0}, {float(ndc_x * tan_half * aspect), float(ndc_y * tan_half), -1.0f}, 10.3f});
            }
        std::vector<float> expected(pixels.size());
        ASSERT_EQ(opal_particle_shade_rays(&desc, raised.data(), 2, rays.data(), uint32_t(rays.size()), expected.data()),
                  OPAL_OK);
        for (size_t i = 0; i < pixels.size(); ++i) EXPECT_NEAR(pixels[i], expected[i], 2e-5) << i;
        // The centre pixel looks along the axis: the white particle cut by the wall at depth 10.3.
        const size_t centre = (size_t(height / 2) * width + width / 2) * 4;
        EXPECT_NEAR(pixels[centre + 3], 1.0 - std::exp(-0.5 * 1.3), 1e-5);
        EXPECT_NEAR(pixels[centre + 1], pixels[centre + 0], 1e-7);  // no green: the raised particle is elsewhere
        double green_top = 0, green_bottom = 0;
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x) {
                const double green = pixels[(size_t(y) * width + x) * 4 + 1] - pixels[(size_t(y) * width + x) * 4];
                (y > height / 2 ? green_top : green_bottom) += green;
            }
        EXPECT_GT(green_top, 0.1);
        EXPECT_NEAR(green_bottom, 0.0, 1e-6);
    }
}

TEST(ParticleOpticsApi, BillboardBounds) {
    opal_particle_optics_desc desc = optics_desc();
    const opal_particle_sphere_optics p = particle(10, 1, 1);
    opal_particle_billboard quad{};
    quad.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_BILLBOARD;
    quad.header.size = sizeof(quad);
    ASSERT_EQ(opal_particle_billboard_bounds(&desc, &p, &quad), OPAL_OK) << opal_get_last_error_message();
    EXPECT_EQ(quad.coverage, uint32_t(OPAL_PARTICLE_BILLBOARD_COVERAGE_RECTANGLE));
    EXPECT_FLOAT_EQ(quad.depth, 11.0f);
    EXPECT_FLOAT_EQ(quad.x_max, 1.0f);
    EXPECT_FLOAT_EQ(quad.y_min, -1.0f);
    desc.ray_model = OPAL_PARTICLE_RAY_MODEL_PERSPECTIVE;
    ASSERT_EQ(opal_particle_billboard_bounds(&desc, &p, &quad), OPAL_OK);
    EXPECT_NEAR(quad.x_max, 1.1055, 1e-4);
    EXPECT_NEAR(quad.x_min, -1.1055, 1e-4);
    desc.near_plane = 11.0f;
    ASSERT_EQ(opal_particle_billboard_bounds(&desc, &p, &quad), OPAL_OK);
    EXPECT_EQ(quad.coverage, uint32_t(OPAL_PARTICLE_BILLBOARD_COVERAGE_HIDDEN));
    desc.near_plane = 0.0f;
    const opal_particle_sphere_optics around_eye = particle(0.5f, 1, 1);
    ASSERT_EQ(opal_particle_billboard_bounds(&desc, &around_eye, &quad), OPAL_OK);
    EXPECT_EQ(quad.coverage, uint32_t(OPAL_PARTICLE_BILLBOARD_COVERAGE_FULL_VIEW));
}

TEST(ParticleOpticsApi, BadInput) {
    const opal_particle_optics_desc good = optics_desc();
    const opal_particle_sphere_optics p = particle(10, 1, 1);
    const opal_particle_ray ray = axis_ray();
    float out[64];

    expect_rejected(opal_particle_optics_desc_defaults(nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    expect_rejected(opal_particle_opacity(nullptr, &p, &ray, 1, out), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_particle_optics_desc d = good;
    d.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DEPTH_DESC;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");
    d = good;
    d.header.size = 8;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    d = good;
    opal_struct_header chained{OPAL_STRUCTURE_TYPE_FRAME_DESC, sizeof(opal_struct_header), nullptr};
    d.header.next = &chained;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    d = good;
    d.ray_model = 2;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->ray_model");
    d = good;
    d.density_profile = 3;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->density_profile");
    d = good;
    d.phase_function = 0x7FFFFFFF;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->phase_function");
    d = good;
    d.keep_order = 2;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->keep_order");
    d = good;
    d.near_plane = kNan;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_NOT_FINITE, "desc->near_plane");
    d = good;
    d.near_plane = -1;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_PARTICLE_NEAR_PLANE_NEGATIVE, "desc->near_plane");
    d = good;
    d.light_irradiance[1] = 1;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_PARTICLE_LIGHT_DIRECTION_ZERO, "desc->light_direction");
    d.light_direction[0] = kInf;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_NOT_FINITE, "desc->light_direction[0]");
    d = good;
    d.ambient_radiance[2] = -0.5f;
    expect_rejected(opal_particle_opacity(&d, &p, &ray, 1, out), OPAL_MESSAGE_PARTICLE_LIGHT_NEGATIVE, "desc->ambient_radiance[2]");

    // The particle and the rays.
    expect_rejected(opal_particle_opacity(&good, nullptr, &ray, 1, out), OPAL_MESSAGE_NULL_ARGUMENT, "particle");
    opal_particle_sphere_optics bad = p;
    bad.radius = 0;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_PARTICLE_RADIUS_NOT_POSITIVE, "particle->radius");
    bad = p;
    bad.center[1] = kNan;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_NOT_FINITE, "particle->center[1]");
    bad = p;
    bad.density = -0.1f;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_PARTICLE_DENSITY_NEGATIVE, "particle->density");
    bad = p;
    bad.albedo = 1.5f;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE, "particle->albedo");
    bad = p;
    bad.phase_g = 1.0f;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE, "particle->phase_g");
    bad = p;
    bad.emission[2] = kInf;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_NOT_FINITE, "particle->emission[2]");
    bad = p;
    bad.emission[0] = -1.0f;
    expect_rejected(opal_particle_opacity(&good, &bad, &ray, 1, out), OPAL_MESSAGE_PARTICLE_EMISSION_NEGATIVE,
                    "particle->emission[0]");
    expect_rejected(opal_particle_opacity(&good, &p, nullptr, 1, out), OPAL_MESSAGE_NULL_ARGUMENT, "rays");
    expect_rejected(opal_particle_opacity(&good, &p, &ray, 0, out), OPAL_MESSAGE_ZERO_SIZE, "ray_count");
    expect_rejected(opal_particle_opacity(&good, &p, &ray, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "alphas");
    opal_particle_ray rays[3] = {ray, ray, ray};
    rays[2].direction[2] = 0.0f;
    expect_rejected(opal_particle_opacity(&good, &p, rays, 3, out), OPAL_MESSAGE_PARTICLE_RAY_NOT_INTO_VIEW, "rays[2].direction[2]");
    rays[2] = ray;
    rays[1].scene_depth = kNan;
    expect_rejected(opal_particle_opacity(&good, &p, rays, 3, out), OPAL_MESSAGE_NOT_FINITE, "rays[1].scene_depth");
    rays[1].scene_depth = -kInf;
    expect_rejected(opal_particle_opacity(&good, &p, rays, 3, out), OPAL_MESSAGE_PARTICLE_SCENE_DEPTH_NEGATIVE, "rays[1].scene_depth");
    rays[1] = ray;
    rays[0].origin[0] = kNan;
    expect_rejected(opal_particle_opacity(&good, &p, rays, 3, out), OPAL_MESSAGE_NOT_FINITE, "rays[0].origin[0]");
    // A failing call writes nothing.
    out[0] = 42.0f;
    expect_rejected(opal_particle_opacity(&good, &p, rays, 3, out), OPAL_MESSAGE_NOT_FINITE, "rays[0].origin[0]");
    EXPECT_EQ(out[0], 42.0f);

    // Shading: particle arrays name the element.
    std::vector<opal_particle_sphere_optics> particles = {p, p, p};
    particles[2].albedo = -0.5f;
    expect_rejected(opal_particle_shade_rays(&good, particles.data(), 3, &ray, 1, out), OPAL_MESSAGE_PARTICLE_ALBEDO_OUT_OF_RANGE,
                    "particles[2].albedo");
    expect_rejected(opal_particle_shade_rays(&good, nullptr, 3, &ray, 1, out), OPAL_MESSAGE_NULL_ARGUMENT, "particles");
    expect_rejected(opal_particle_shade_rays(&good, particles.data(), OPAL_PARTICLE_OPTICS_MAX_PARTICLES + 1, &ray, 1, out),
                    OPAL_MESSAGE_PARTICLE_TOO_MANY_PARTICLES, "particle_count");
    expect_rejected(opal_particle_shade_rays(&good, nullptr, 0, &ray, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out_rgba");
    ASSERT_EQ(opal_particle_shade_rays(&good, nullptr, 0, &ray, 1, out), OPAL_OK);
    EXPECT_EQ(out[3], 0.0f);

    // Billboard output header.
    opal_particle_billboard quad{};
    expect_rejected(opal_particle_billboard_bounds(&good, &p, &quad), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "out");
    quad.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_BILLBOARD;
    quad.header.size = 12;
    expect_rejected(opal_particle_billboard_bounds(&good, &p, &quad), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "out");
    expect_rejected(opal_particle_billboard_bounds(&good, &p, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");

    // Reference image.
    opal_particle_reference_image_desc image{};
    image.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_REFERENCE_IMAGE_DESC;
    image.header.size = sizeof(image);
    perspective(1.0f, 1.0f, 0.1f, 100.0f, image.projection);
    image.width = 4;
    image.height = 4;
    ASSERT_EQ(opal_particle_render_reference(&good, &image, &p, 1, out, 64), OPAL_OK) << opal_get_last_error_message();
    expect_rejected(opal_particle_render_reference(&good, &image, &p, 1, out, 63), OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL, "out_count");
    expect_rejected(opal_particle_render_reference(&good, nullptr, &p, 1, out, 64), OPAL_MESSAGE_NULL_ARGUMENT, "image");
    expect_rejected(opal_particle_render_reference(nullptr, &image, &p, 1, out, 64), OPAL_MESSAGE_NULL_ARGUMENT, "optics");
    opal_particle_reference_image_desc bad_image = image;
    bad_image.width = 0;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_ZERO_SIZE, "image->width");
    bad_image = image;
    bad_image.height = OPAL_PARTICLE_OPTICS_MAX_IMAGE_SIZE + 1;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_PARTICLE_IMAGE_TOO_LARGE, "image->height");
    bad_image = image;
    bad_image.projection[5] = kNan;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_NOT_FINITE, "image->projection[5]");
    bad_image = image;
    std::fill(bad_image.projection + 4, bad_image.projection + 8, 0.0f);
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_PROJECTION_NOT_INVERTIBLE, "image->projection");
    bad_image = image;
    bad_image.reserved = 1;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_RESERVED_NOT_ZERO, "image->reserved");
    float depth[20];
    std::fill(depth, depth + 20, 5.0f);
    bad_image = image;
    bad_image.scene_depth = depth;
    bad_image.depth_row_stride = 3;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_PARTICLE_DEPTH_ROW_STRIDE, "image->depth_row_stride");
    bad_image.depth_row_stride = 5;
    depth[2 * 5 + 1] = kNan;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_NOT_FINITE,
                    "image->scene_depth at row 2, column 1");
    depth[2 * 5 + 1] = -1.0f;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_PARTICLE_SCENE_DEPTH_NEGATIVE,
                    "image->scene_depth at row 2, column 1");
    depth[2 * 5 + 1] = 5.0f;
    depth[4] = kNan;  // the padding between rows is never read
    ASSERT_EQ(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_OK);
    bad_image = image;  // NDC (x, y, z) = view (z, y, x): every pixel's line runs along view x
    std::fill(bad_image.projection, bad_image.projection + 16, 0.0f);
    bad_image.projection[8] = bad_image.projection[5] = bad_image.projection[2] = bad_image.projection[15] = 1.0f;
    expect_rejected(opal_particle_render_reference(&good, &bad_image, &p, 1, out, 64), OPAL_MESSAGE_PARTICLE_RAY_NOT_INTO_VIEW,
                    "image->projection gives pixel");

    // Blending.
    float layers[8] = {0, 0, 0, 0.5f, 0, 0, 0, 0.5f}, destination[4] = {0, 0, 0, 1};
    expect_rejected(opal_particle_blend_over(nullptr, 1, destination), OPAL_MESSAGE_NULL_ARGUMENT, "layers");
    expect_rejected(opal_particle_blend_over(layers, 0, destination), OPAL_MESSAGE_ZERO_SIZE, "layer_count");
    expect_rejected(opal_particle_blend_over(layers, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "destination");
    layers[7] = 1.5f;
    expect_rejected(opal_particle_blend_over(layers, 2, destination), OPAL_MESSAGE_PARTICLE_ALPHA_OUT_OF_RANGE, "layers[7]");
    layers[5] = kNan;
    expect_rejected(opal_particle_blend_over(layers, 2, destination), OPAL_MESSAGE_NOT_FINITE, "layers[5]");
    destination[0] = kInf;
    expect_rejected(opal_particle_blend_over(layers, 1, destination), OPAL_MESSAGE_NOT_FINITE, "destination[0]");

    // Phase functions.
    const float mu[2] = {0.5f, 1.5f};
    expect_rejected(opal_particle_phase_evaluate(2, 0.0f, mu, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "phase_function");
    expect_rejected(opal_particle_phase_evaluate(0, -1.0f, mu, 1, out), OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE, "g");
    expect_rejected(opal_particle_phase_evaluate(0, kNan, mu, 1, out), OPAL_MESSAGE_NOT_FINITE, "g");
    expect_rejected(opal_particle_phase_evaluate(0, 0.0f, mu, 2, out), OPAL_MESSAGE_PARTICLE_COS_THETA_OUT_OF_RANGE, "cos_theta[1]");
    expect_rejected(opal_particle_phase_evaluate(0, 0.0f, mu, 0, out), OPAL_MESSAGE_ZERO_SIZE, "count");
    expect_rejected(opal_particle_phase_evaluate(0, 0.0f, nullptr, 1, out), OPAL_MESSAGE_NULL_ARGUMENT, "cos_theta");
    expect_rejected(opal_particle_phase_evaluate(0, 0.0f, mu, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    opal_particle_phase_table_desc table{};
    table.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_PHASE_TABLE_DESC;
    table.header.size = sizeof(table);
    table.cos_count = 4;
    table.g_count = 2;
    table.g_min = -0.5f;
    table.g_max = 0.5f;
    ASSERT_EQ(opal_particle_phase_table(&table, out, 8), OPAL_OK);
    expect_rejected(opal_particle_phase_table(&table, out, 7), OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL, "out_count");
    expect_rejected(opal_particle_phase_table(&table, nullptr, 8), OPAL_MESSAGE_NULL_ARGUMENT, "out");
    opal_particle_phase_table_desc bad_table = table;
    bad_table.cos_count = 1;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_PARTICLE_PHASE_TABLE_SIZE_OUT_OF_RANGE, "desc->cos_count");
    bad_table = table;
    bad_table.g_count = 0;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_PARTICLE_PHASE_TABLE_SIZE_OUT_OF_RANGE, "desc->g_count");
    bad_table = table;
    bad_table.g_max = -0.5f;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_PARTICLE_PHASE_G_RANGE_INVERTED, "desc->g_max");
    bad_table.g_count = 1;  // one row: g_max must equal g_min
    ASSERT_EQ(opal_particle_phase_table(&bad_table, out, 8), OPAL_OK);
    bad_table = table;
    bad_table.g_min = -2.0f;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_PARTICLE_PHASE_G_OUT_OF_RANGE, "desc->g_min");
    bad_table = table;
    bad_table.phase_function = 5;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->phase_function");
    bad_table = table;
    bad_table.reserved = 3;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    bad_table = table;
    bad_table.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_OPTICS_DESC;
    expect_rejected(opal_particle_phase_table(&bad_table, out, 8), OPAL_MESSAGE_WRONG_STRUCT_TYPE, "desc");

    // Black body.
    float xy[2];
    expect_rejected(opal_particle_blackbody_xyz(499.0f, nullptr, xy), OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE, "temperature");
    expect_rejected(opal_particle_blackbody_xyz(kNan, nullptr, xy), OPAL_MESSAGE_NOT_FINITE, "temperature");
    expect_rejected(opal_particle_blackbody_xyz(2000.0f, nullptr, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "xyz and xy");
    const opal_particle_blackbody_table_desc bb = blackbody_desc(OPAL_PARTICLE_BLACKBODY_SCALE_MAX_CHANNEL, 4, 1000, 3000);
    ASSERT_EQ(opal_particle_blackbody_table(&bb, out, 12), OPAL_OK);
    expect_rejected(opal_particle_blackbody_table(&bb, out, 11), OPAL_MESSAGE_PARTICLE_OUTPUT_TOO_SMALL, "out_count");
    expect_rejected(opal_particle_blackbody_table(&bb, nullptr, 12), OPAL_MESSAGE_NULL_ARGUMENT, "out_rgb");
    expect_rejected(opal_particle_blackbody_table(nullptr, out, 12), OPAL_MESSAGE_NULL_ARGUMENT, "desc");
    opal_particle_blackbody_table_desc bad_bb = bb;
    bad_bb.scale = 3;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->scale");
    bad_bb = bb;
    bad_bb.texel_count = 1;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_PARTICLE_BLACKBODY_TABLE_SIZE_OUT_OF_RANGE, "desc->texel_count");
    bad_bb = bb;
    bad_bb.max_temperature = 1000;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_PARTICLE_TEMPERATURE_RANGE_INVERTED, "desc->max_temperature");
    bad_bb.max_temperature = 2e5f;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE, "desc->max_temperature");
    bad_bb = bb;
    bad_bb.min_temperature = 0;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE, "desc->min_temperature");
    bad_bb = bb;
    bad_bb.reference_temperature = 2000;  // only with RELATIVE_LUMINANCE
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_PARTICLE_REFERENCE_TEMPERATURE_UNUSED, "desc->reference_temperature");
    bad_bb.scale = OPAL_PARTICLE_BLACKBODY_SCALE_RELATIVE_LUMINANCE;
    ASSERT_EQ(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_OK);
    bad_bb.reference_temperature = kNan;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_NOT_FINITE, "desc->reference_temperature");
    bad_bb = bb;
    bad_bb.reserved = 1;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_RESERVED_NOT_ZERO, "desc->reserved");
    bad_bb = bb;
    bad_bb.header.next = &chained;
    expect_rejected(opal_particle_blackbody_table(&bad_bb, out, 12), OPAL_MESSAGE_UNKNOWN_CHAINED_STRUCT, "desc->header.next");
    expect_rejected(opal_particle_blackbody_color(&bb, 1e6f, out), OPAL_MESSAGE_PARTICLE_TEMPERATURE_OUT_OF_RANGE, "temperature");
    expect_rejected(opal_particle_blackbody_color(&bb, 2000.0f, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "rgb");
    float bias, scale;
    expect_rejected(opal_particle_blackbody_table_coordinates(&bb, kNan, 1.0f, &bias, &scale), OPAL_MESSAGE_NOT_FINITE,
                    "temperature_bias");
    expect_rejected(opal_particle_blackbody_table_coordinates(&bb, 1.0f, kInf, &bias, &scale), OPAL_MESSAGE_NOT_FINITE,
                    "temperature_scale");
    expect_rejected(opal_particle_blackbody_table_coordinates(&bb, 1.0f, 1.0f, nullptr, &scale),
                    OPAL_MESSAGE_NULL_ARGUMENT, "coordinate_bias");
    expect_rejected(opal_particle_blackbody_table_coordinates(&bb, 1.0f, 1.0f, &bias, nullptr),
                    OPAL_MESSAGE_NULL_ARGUMENT, "coordinate_scale");

    // Depth.
    const opal_particle_depth_desc dd = depth_desc(OPAL_CLIP_DEPTH_ZERO_TO_ONE, 0, 0, OPAL_PARTICLE_DEPTH_ENCODING_WINDOW);
    const float values[2] = {0.5f, 1.5f};
    expect_rejected(opal_particle_depth_linearize(&dd, values, 2, out), OPAL_MESSAGE_PARTICLE_STORED_DEPTH_OUT_OF_RANGE, "depths[1]");
    expect_rejected(opal_particle_depth_linearize(&dd, values, 0, out), OPAL_MESSAGE_ZERO_SIZE, "count");
    expect_rejected(opal_particle_depth_linearize(&dd, nullptr, 1, out), OPAL_MESSAGE_NULL_ARGUMENT, "depths");
    expect_rejected(opal_particle_depth_linearize(&dd, values, 1, nullptr), OPAL_MESSAGE_NULL_ARGUMENT, "view_depths");
    const float nan_value = kNan;
    expect_rejected(opal_particle_depth_linearize(&dd, &nan_value, 1, out), OPAL_MESSAGE_NOT_FINITE, "depths[0]");
    const float ndc_low = -0.5f;
    expect_rejected(opal_particle_depth_linearize(&dd, &ndc_low, 1, out), OPAL_MESSAGE_PARTICLE_STORED_DEPTH_OUT_OF_RANGE, "depths[0]");
    const opal_particle_depth_desc gl_ndc =
        depth_desc(OPAL_CLIP_DEPTH_NEGATIVE_ONE_TO_ONE, 0, 0, OPAL_PARTICLE_DEPTH_ENCODING_NDC);
    ASSERT_EQ(opal_particle_depth_linearize(&gl_ndc, &ndc_low, 1, out), OPAL_OK);  // [-1, 1] here
    const float too_far[2] = {5.0f, 101.0f};
    expect_rejected(opal_particle_depth_encode(&dd, too_far, 2, out), OPAL_MESSAGE_PARTICLE_VIEW_DEPTH_OUT_OF_RANGE, "view_depths[1]");
    expect_rejected(opal_particle_depth_encode(&dd, &nan_value, 1, out), OPAL_MESSAGE_NOT_FINITE, "view_depths[0]");
    const float infinite = kInf;
    expect_rejected(opal_particle_depth_encode(&dd, &infinite, 1, out), OPAL_MESSAGE_PARTICLE_VIEW_DEPTH_OUT_OF_RANGE, "view_depths[0]");
    const float too_near = 0.05f;
    expect_rejected(opal_particle_depth_encode(&dd, &too_near, 1, out), OPAL_MESSAGE_PARTICLE_VIEW_DEPTH_OUT_OF_RANGE, "view_depths[0]");
    opal_particle_depth_desc bad_depth = dd;
    bad_depth.clip_depth = OPAL_CLIP_DEPTH_BACKEND_DEFAULT;
    expect_rejected(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_MESSAGE_PARTICLE_CLIP_DEPTH_NEEDS_BACKEND, "desc->clip_depth");
    bad_depth.clip_depth = 3;
    expect_rejected(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->clip_depth");
    bad_depth = dd;
    bad_depth.near_plane = 0;
    expect_rejected(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_MESSAGE_PARTICLE_DEPTH_NEAR_PLANE_NOT_POSITIVE, "desc->near_plane");
    bad_depth = dd;
    bad_depth.far_plane = 0.1f;
    expect_rejected(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_MESSAGE_PARTICLE_DEPTH_RANGE_INVERTED, "desc->far_plane");
    bad_depth.infinite_far = 1;  // then the far plane is ignored
    ASSERT_EQ(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_OK);
    bad_depth = dd;
    bad_depth.reversed_z = 7;
    expect_rejected(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->reversed_z");
    bad_depth = dd;
    bad_depth.encoding = 2;
    expect_rejected(opal_particle_depth_linearize(&bad_depth, values, 1, out), OPAL_MESSAGE_ENUM_OUT_OF_RANGE, "desc->encoding");
    struct {
        opal_particle_depth_desc desc;
        uint32_t newer_field;
    } newer{dd, 1};
    newer.desc.header.size = sizeof(newer);  // a newer caller's unknown tail must be zero
    expect_rejected(opal_particle_depth_linearize(&newer.desc, values, 1, out), OPAL_MESSAGE_WRONG_STRUCT_SIZE, "desc");
    newer.newer_field = 0;
    ASSERT_EQ(opal_particle_depth_linearize(&newer.desc, values, 1, out), OPAL_OK);
}

}  // namespace
