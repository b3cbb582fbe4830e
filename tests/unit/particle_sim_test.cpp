// The particle simulation (opal_particles.h, SIMULATION) against known answers: closed forms
// of the integrator (ballistic, drag, buoyancy, cooling), the divergence of the curl-noise
// field, collisions, emitter shapes and distributions, determinism across thread counts,
// sub-stepping, host access, the explosion preset (the paper's counts and optics) and the
// depth sort.
#include "particles/sim/curl_noise.h"
#include "prt/bake/bake.h"

#include <opal/opal_particles.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <thread>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEpsilon = 5.9604644775390625e-08;  // 2^-24, float rounding

class ParticleSim : public ::testing::Test {
protected:
    void SetUp() override {
        opal_context_desc desc;
        ASSERT_EQ(opal_context_desc_defaults(&desc), OPAL_OK);
        ASSERT_EQ(opal_context_create(&desc, &context_), OPAL_OK);
    }
    void TearDown() override {
        for (opal_particle_system s : systems_) EXPECT_EQ(opal_particle_system_destroy(s), OPAL_OK);
        EXPECT_EQ(opal_context_destroy(context_), OPAL_OK);
    }

    // Dynamics with nothing on: no gravity, drag, buoyancy, cooling, growth or turbulence.
    static opal_particle_dynamics still() {
        opal_particle_dynamics d;
        opal_particle_dynamics_defaults(&d);
        d.gravity[1] = 0.0f;
        d.drag = 0.0f;
        return d;
    }

    opal_particle_system make(uint32_t capacity, const opal_particle_dynamics& dynamics, float max_substep,
                              uint32_t threads = 1, uint64_t seed = 7) {
        opal_particle_system_desc desc;
        opal_particle_system_desc_defaults(&desc);
        desc.capacity = capacity;
        desc.dynamics = &dynamics;
        desc.max_substep = max_substep;
        desc.thread_count = threads;
        desc.seed = seed;
        opal_particle_system s = nullptr;
        EXPECT_EQ(opal_particle_system_create(context_, &desc, &s), OPAL_OK) << opal_get_last_error_message();
        systems_.push_back(s);
        return s;
    }

    static opal_particle_view view_of(opal_particle_system s) {
        opal_particle_view v;
        std::memset(&v, 0, sizeof v);
        v.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_VIEW;
        v.header.size = sizeof v;
        EXPECT_EQ(opal_particle_system_get_view(s, &v), OPAL_OK);
        return v;
    }

    static const float* attribute(const opal_particle_view& v, int a) {
        const float* arrays[15] = {v.position_x, v.position_y, v.position_z, v.velocity_x, v.velocity_y,
                                   v.velocity_z, v.radius,     v.extinction, v.albedo,     v.temperature,
                                   v.age,        v.lifetime,   v.detail_u,   v.detail_v,   v.detail_phase};
        return arrays[a];
    }

    // Spawns particles at the given positions and velocities (float[3] each).
    static void spawn(opal_particle_system s, const std::vector<float>& positions, const std::vector<float>& velocities,
                      const std::vector<float>* temperatures = nullptr) {
        const uint32_t n = uint32_t(positions.size() / 3);
        std::vector<float> soa[6];
        for (int a = 0; a < 3; ++a)
            for (uint32_t i = 0; i < n; ++i) {
                soa[a].push_back(positions[3 * i + a]);
                soa[3 + a].push_back(velocities[3 * i + a]);
            }
        opal_particle_data data;
        std::memset(&data, 0, sizeof data);
        data.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DATA;
        data.header.size = sizeof data;
        data.position_x = soa[0].data(), data.position_y = soa[1].data(), data.position_z = soa[2].data();
        data.velocity_x = soa[3].data(), data.velocity_y = soa[4].data(), data.velocity_z = soa[5].data();
        if (temperatures) data.temperature = temperatures->data();
        ASSERT_EQ(opal_particle_system_spawn(s, &data, n, nullptr), OPAL_OK) << opal_get_last_error_message();
    }

    static opal_particle_emitter_desc emitter() {
        opal_particle_emitter_desc e;
        opal_particle_emitter_desc_defaults(&e);
        return e;
    }

    opal_context context_ = nullptr;
    std::vector<opal_particle_system> systems_;
};

// ---- integrator closed forms ---------------------------------------------------------------

// Constant acceleration is integrated exactly (k = 0: x1 = x0 + v0 h + a h^2 / 2), so after n
// substeps of any length the state is x0 + v0 t + g t^2 / 2, v0 + g t up to float rounding
// (each substep adds a few roundings of the trajectory's magnitude).
TEST_F(ParticleSim, BallisticMotionFollowsTheClosedForm) {
    for (float max_substep : {0.0f, 1.0f / 240.0f}) {
        opal_particle_dynamics d = still();
        d.gravity[0] = 0.5f, d.gravity[1] = -9.81f, d.gravity[2] = 0.25f;
        opal_particle_system s = make(4, d, max_substep);
        const std::vector<float> x0 = {0, 0, 0, 1, 2, 3, -5, 10, 0.5f};
        const std::vector<float> v0 = {3, 12, -1, 0, 0, 0, -2, 25, 4};
        spawn(s, x0, v0);
        const int steps = 120;
        for (int i = 0; i < steps; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
        const opal_particle_view v = view_of(s);
        ASSERT_EQ(v.count, 3u);
        const double t = v.time;
        EXPECT_NEAR(t, 2.0, 1e-5);
        const int substeps = max_substep > 0.0f ? steps * 4 : steps;
        for (uint32_t p = 0; p < 3; ++p)
            for (int a = 0; a < 3; ++a) {
                const double g = d.gravity[a];
                const double x = x0[3 * p + a] + v0[3 * p + a] * t + 0.5 * g * t * t;
                const double vel = v0[3 * p + a] + g * t;
                const double magnitude = 1.0 + std::fabs(x0[3 * p + a]) + std::fabs(v0[3 * p + a]) * t + 0.5 * 9.81 * t * t;
                EXPECT_NEAR(attribute(v, a)[p], x, 4.0 * substeps * kEpsilon * magnitude) << "particle " << p;
                EXPECT_NEAR(attribute(v, 3 + a)[p], vel, 4.0 * substeps * kEpsilon * (1.0 + std::fabs(vel)));
            }
        EXPECT_NEAR(attribute(v, 10)[0], t, substeps * kEpsilon * t) << "age (a float sum of the substeps)";
    }
}

// Linear drag towards the air velocity w: v(t) = w + (v0 - w) e^{-k t},
// x(t) = x0 + w t + (v0 - w)(1 - e^{-k t}) / k, exact per substep, so stable and accurate even
// when k h >> 1.
TEST_F(ParticleSim, DragDecaysExponentiallyTowardsTheWind) {
    struct Case {
        float k, h;
        float wind[3];
    };
    const Case cases[] = {{2.0f, 1.0f / 60.0f, {0, 0, 0}}, {0.5f, 0.1f, {1.5f, 0, -0.5f}}, {200.0f, 1.0f / 30.0f, {0, 2, 0}},
                          {1e-5f, 1.0f / 60.0f, {0, 0, 0}}};
    for (const Case& c : cases) {
        opal_particle_dynamics d = still();
        d.drag = c.k;
        for (int a = 0; a < 3; ++a) d.wind[a] = c.wind[a];
        opal_particle_system s = make(1, d, 0.0f);
        const float x0[3] = {1, -2, 3}, v0[3] = {3, -1, 2};
        spawn(s, {x0[0], x0[1], x0[2]}, {v0[0], v0[1], v0[2]});
        const int steps = 60;
        for (int i = 0; i < steps; ++i) ASSERT_EQ(opal_particle_system_step(s, c.h), OPAL_OK);
        const opal_particle_view v = view_of(s);
        const double t = v.time, decay = std::exp(-double(c.k) * t);
        for (int a = 0; a < 3; ++a) {
            const double w = c.wind[a];
            const double vel = w + (v0[a] - w) * decay;
            const double x = x0[a] + w * t + (v0[a] - w) * (-std::expm1(-double(c.k) * t)) / c.k;
            EXPECT_NEAR(attribute(v, 3 + a)[0], vel, 4.0 * steps * kEpsilon * (1.0 + std::fabs(v0[a]) + std::fabs(w)))
                << "k " << c.k;
            EXPECT_NEAR(attribute(v, a)[0], x, 6.0 * steps * kEpsilon * (1.0 + std::fabs(x) + std::fabs(w) * t)) << "k " << c.k;
        }
    }
}

// Buoyancy accelerates along `up` by buoyancy * (T - ambient): hot rises, ambient floats, cold
// sinks, with the magnitude of the Boussinesq term.
TEST_F(ParticleSim, BuoyancyLiftsHotParticlesAlongUp) {
    opal_particle_dynamics d = still();
    d.buoyancy = 9.81f / 293.15f;
    d.up[1] = 0.0f;
    d.up[2] = 2.0f;  // normalised to +Z
    opal_particle_system s = make(3, d, 0.0f);
    const std::vector<float> temperatures = {1293.15f, 293.15f, 193.15f};
    spawn(s, {0, 0, 0, 0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 0, 0}, &temperatures);
    for (int i = 0; i < 30; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 30.0f), OPAL_OK);
    const opal_particle_view v = view_of(s);
    const double t = v.time;
    for (uint32_t p = 0; p < 3; ++p) {
        const double a = double(d.buoyancy) * (double(temperatures[p]) - 293.15);
        EXPECT_NEAR(v.velocity_z[p], a * t, 1e-4 * (1.0 + std::fabs(a * t))) << p;
        EXPECT_NEAR(v.position_z[p], 0.5 * a * t * t, 1e-4 * (1.0 + std::fabs(a * t * t))) << p;
        EXPECT_EQ(v.velocity_x[p], 0.0f);
        EXPECT_EQ(v.velocity_y[p], 0.0f);
    }
    EXPECT_GT(v.position_z[0], 0.0f);
    EXPECT_EQ(v.position_z[1], 0.0f);
    EXPECT_LT(v.position_z[2], 0.0f);
}

// Cooling relaxes T - ambient by exp(-h / cooling_time) per substep (exact); the buoyant
// velocity then sums the temperature at each substep's start: v_n = b dT0 h (1 - c^n) / (1 - c)
// with c = exp(-h / cooling_time), which tends to b dT0 cooling_time (1 - e^{-t / cooling_time}).
TEST_F(ParticleSim, CoolingIsExponentialAndDrivesBuoyancy) {
    opal_particle_dynamics d = still();
    d.buoyancy = 0.01f;
    d.cooling_time = 0.5f;
    d.ambient_temperature = 300.0f;
    const float h = 1.0f / 60.0f;
    opal_particle_system s = make(1, d, 0.0f);
    const std::vector<float> temperature = {2800.0f};
    spawn(s, {0, 0, 0}, {0, 0, 0}, &temperature);
    const int n = 90;
    for (int i = 0; i < n; ++i) ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);
    const opal_particle_view v = view_of(s);
    const double t = v.time, dT0 = 2500.0;
    EXPECT_NEAR(v.temperature[0], 300.0 + dT0 * std::exp(-t / 0.5), 2e-3);
    const double c = std::exp(-double(h) / 0.5);
    const double discrete = 0.01 * dT0 * double(h) * (1.0 - std::pow(c, n)) / (1.0 - c);
    EXPECT_NEAR(v.velocity_y[0], discrete, 1e-4 * discrete);
    const double continuous = 0.01 * dT0 * 0.5 * (1.0 - std::exp(-t / 0.5));
    EXPECT_NEAR(v.velocity_y[0], continuous, 0.02 * continuous);  // first-order in h
}

// Extinction fades by exp(-h / extinction_time) per substep (exact), and is constant with 0;
// an older dynamics struct (ending before extinction_time) keeps it constant.
TEST_F(ParticleSim, ExtinctionFadesExponentially) {
    opal_particle_dynamics d = still();
    d.extinction_time = 0.4f;
    opal_particle_system s = make(2, d, 0.0f);
    const float position[3] = {0, 0, 0}, tau = 0.8f;
    opal_particle_data data;
    std::memset(&data, 0, sizeof data);
    data.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DATA;
    data.header.size = sizeof data;
    data.position_x = &position[0], data.position_y = &position[1], data.position_z = &position[2];
    data.extinction = &tau;
    ASSERT_EQ(opal_particle_system_spawn(s, &data, 1, nullptr), OPAL_OK) << opal_get_last_error_message();
    const double tau0 = tau;
    for (int i = 0; i < 60; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
    const double t = view_of(s).time;
    EXPECT_NEAR(view_of(s).extinction[0], tau0 * std::exp(-t / 0.4), 1e-5 * tau0);
    opal_particle_dynamics old = d;
    old.header.size = uint32_t(offsetof(opal_particle_dynamics, extinction_time));
    ASSERT_EQ(opal_particle_system_set_dynamics(s, &old), OPAL_OK) << opal_get_last_error_message();
    const float before = view_of(s).extinction[0];
    for (int i = 0; i < 30; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
    EXPECT_EQ(view_of(s).extinction[0], before);
    d.extinction_time = -1.0f;
    EXPECT_EQ(opal_particle_system_set_dynamics(s, &d), OPAL_ERROR_INVALID_ARGUMENT);
    d.extinction_time = 0.4f;
    d.reserved2 = 1;
    EXPECT_EQ(opal_particle_system_set_dynamics(s, &d), OPAL_ERROR_INVALID_ARGUMENT);
}

// Radius grows linearly by radius_growth and never goes below 0.
TEST_F(ParticleSim, RadiusGrowsOverLife) {
    opal_particle_dynamics d = still();
    d.radius_growth = 0.25f;
    opal_particle_system s = make(1, d, 0.0f);
    spawn(s, {0, 0, 0}, {0, 0, 0});
    for (int i = 0; i < 60; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
    EXPECT_NEAR(view_of(s).radius[0], 0.25, 1e-5);
    d.radius_growth = -1.0f;
    ASSERT_EQ(opal_particle_system_set_dynamics(s, &d), OPAL_OK);
    for (int i = 0; i < 60; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
    EXPECT_EQ(view_of(s).radius[0], 0.0f);
}

// ---- curl noise ----------------------------------------------------------------------------

// Central differences of a field at p (double), step e: J[i][j] = d u_i / d x_j.
template <typename Field>
void jacobian(const Field& field, const double p[3], double e, double J[3][3]) {
    for (int j = 0; j < 3; ++j) {
        double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]}, ua[3], ub[3];
        a[j] += e;
        b[j] -= e;
        field(a, ua);
        field(b, ub);
        for (int i = 0; i < 3; ++i) J[i][j] = (ua[i] - ub[i]) / (2.0 * e);
    }
}

// The turbulence field is the curl of a C2 potential, so its divergence vanishes: the
// numerical divergence is below 1e-6 of the velocity gradient's size, while the same test on
// the potential itself (a field that is not solenoidal) finds a divergence of the gradient's
// order.
TEST(ParticleSimCurlNoise, DivergenceVanishes) {
    opal::particles::sim::TurbulenceField field;
    field.seed = 1234;
    field.amplitude = 2.0f;
    field.frequency = 1.3f;
    field.octaves = 3;
    const float wind[3] = {1.0f, 0.0f, -0.5f};
    field.set_time(2.5, wind);
    auto curl = [&](const double x[3], double u[3]) { field.evaluate(x, u); };
    auto potential = [&](const double x[3], double u[3]) {
        double gradient[3][3];
        const double p[3] = {x[0] * 1.3, x[1] * 1.3, x[2] * 1.3};
        opal::particles::sim::noise_potential<double>(1234, p, u, gradient);
    };
    opal::prt::bake::Random random{99};
    double worst = 0.0, potential_divergence = 0.0, gradient_scale = 0.0, potential_scale = 0.0, speed = 0.0;
    const int points = 400;
    for (int k = 0; k < points; ++k) {
        const double p[3] = {20.0 * random.uniform() - 10.0, 20.0 * random.uniform() - 10.0, 20.0 * random.uniform() - 10.0};
        double J[3][3], P[3][3], u[3];
        jacobian(curl, p, 1e-5, J);
        jacobian(potential, p, 1e-5, P);
        curl(p, u);
        double norm = 0.0, pnorm = 0.0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) norm += J[i][j] * J[i][j], pnorm += P[i][j] * P[i][j];
        gradient_scale += std::sqrt(norm) / points;
        potential_scale += std::sqrt(pnorm) / points;
        worst = std::max(worst, std::fabs(J[0][0] + J[1][1] + J[2][2]) / std::sqrt(norm));
        potential_divergence += std::fabs(P[0][0] + P[1][1] + P[2][2]) / std::sqrt(pnorm) / points;
        speed += std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) / points;
    }
    EXPECT_LT(worst, 1e-6);
    EXPECT_GT(potential_divergence, 0.1) << "the check would not notice a divergent field";
    EXPECT_GT(speed, 0.5) << "the field is not trivial (amplitude 2)";
    EXPECT_GT(gradient_scale, 0.5);
}

// The field is continuous across lattice cell faces (where the noise switches its corners).
TEST(ParticleSimCurlNoise, ContinuousAcrossCellFaces) {
    for (int face = -3; face <= 3; ++face) {
        const double below[3] = {face - 1e-9, 0.37, 0.81}, above[3] = {face + 1e-9, 0.37, 0.81};
        double a[3], b[3];
        opal::particles::sim::curl_noise<double>(5, below, a);
        opal::particles::sim::curl_noise<double>(5, above, b);
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-7) << "face x = " << face;
    }
}

// The same property through the C API (float evaluation, so a coarser step and bound), and the
// wind carries the pattern: u(x, t) - wind = u(x - wind t, 0) - wind.
TEST_F(ParticleSim, AirVelocityIsSolenoidalAndCarriedByTheWind) {
    opal_particle_dynamics d = still();
    d.drag = 1.0f;
    d.turbulence_amplitude = 1.5f;
    d.turbulence_frequency = 0.5f;
    d.turbulence_octaves = 2;
    d.wind[0] = 2.0f;
    opal_particle_system s = make(1, d, 0.0f);
    auto field = [&](const double x[3], double u[3]) {
        const float p[3] = {float(x[0]), float(x[1]), float(x[2])};
        float out[3];
        ASSERT_EQ(opal_particle_system_sample_air_velocity(s, p, 1, out), OPAL_OK);
        for (int i = 0; i < 3; ++i) u[i] = out[i];
    };
    opal::prt::bake::Random random{3};
    for (int k = 0; k < 100; ++k) {
        const double p[3] = {8.0 * random.uniform(), 8.0 * random.uniform(), 8.0 * random.uniform()};
        double J[3][3], norm = 0.0;
        jacobian(field, p, 2e-2, J);
        for (auto& row : J)
            for (double x : row) norm += x * x;
        EXPECT_LT(std::fabs(J[0][0] + J[1][1] + J[2][2]), 1e-2 * std::sqrt(norm)) << k;
    }
    const float probe[3] = {1.0f, 2.0f, 3.0f};
    float before[3], after[3];
    ASSERT_EQ(opal_particle_system_sample_air_velocity(s, probe, 1, before), OPAL_OK);
    for (int i = 0; i < 30; ++i) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
    const float moved[3] = {probe[0] + 2.0f * float(view_of(s).time), probe[1], probe[2]};
    ASSERT_EQ(opal_particle_system_sample_air_velocity(s, moved, 1, after), OPAL_OK);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(after[i], before[i], 1e-3);
}

// ---- collisions ------------------------------------------------------------------------------

struct TestCollider {
    opal_particle_collider c;
    // Signed distance (double) from the collider's surface inflated by `inflate`.
    double distance(const float x[3], double inflate) const {
        switch (c.type) {
            case OPAL_PARTICLE_COLLIDER_PLANE: {
                const double n = std::sqrt(double(c.normal[0]) * c.normal[0] + double(c.normal[1]) * c.normal[1] +
                                           double(c.normal[2]) * c.normal[2]);
                double d = 0.0;
                for (int a = 0; a < 3; ++a) d += (double(x[a]) - c.center[a]) * c.normal[a] / n;
                return d - inflate;
            }
            case OPAL_PARTICLE_COLLIDER_SPHERE: {
                double d2 = 0.0;
                for (int a = 0; a < 3; ++a) d2 += (double(x[a]) - c.center[a]) * (double(x[a]) - c.center[a]);
                return std::sqrt(d2) - c.radius - inflate;
            }
            default: {
                const double axes[3][3] = {{c.axis_x[0], c.axis_x[1], c.axis_x[2]},
                                           {c.axis_y[0], c.axis_y[1], c.axis_y[2]},
                                           {c.axis_x[1] * c.axis_y[2] - c.axis_x[2] * c.axis_y[1],
                                            c.axis_x[2] * c.axis_y[0] - c.axis_x[0] * c.axis_y[2],
                                            c.axis_x[0] * c.axis_y[1] - c.axis_x[1] * c.axis_y[0]}};
                double inside = -HUGE_VAL, outside = 0.0;
                for (int k = 0; k < 3; ++k) {
                    double q = 0.0;
                    for (int a = 0; a < 3; ++a) q += (double(x[a]) - c.center[a]) * axes[k][a];
                    const double g = std::fabs(q) - c.half_extents[k] - inflate;
                    inside = std::max(inside, g);
                    outside += g > 0.0 ? g * g : 0.0;
                }
                return outside > 0.0 ? std::sqrt(outside) : inside;
            }
        }
    }
};

std::vector<TestCollider> scene_colliders(float radius_scale) {
    std::vector<TestCollider> out(3);
    for (auto& t : out) std::memset(&t.c, 0, sizeof t.c);
    opal_particle_collider& ground = out[0].c;
    ground.type = OPAL_PARTICLE_COLLIDER_PLANE;
    ground.normal[1] = 1.0f;
    ground.restitution = 0.4f;
    ground.friction = 0.2f;
    opal_particle_collider& ball = out[1].c;
    ball.type = OPAL_PARTICLE_COLLIDER_SPHERE;
    ball.center[1] = 1.5f;
    ball.radius = 0.5f;
    ball.restitution = 0.8f;
    opal_particle_collider& box = out[2].c;
    box.type = OPAL_PARTICLE_COLLIDER_BOX;
    box.center[0] = 2.0f, box.center[1] = 1.0f;
    box.half_extents[0] = 0.4f, box.half_extents[1] = 0.3f, box.half_extents[2] = 0.5f;
    const float angle = float(kPi / 6.0);
    box.axis_x[0] = std::cos(angle), box.axis_x[1] = std::sin(angle);
    box.axis_y[0] = -std::sin(angle), box.axis_y[1] = std::cos(angle);
    box.restitution = 0.5f;
    box.friction = 0.1f;
    for (auto& t : out) t.c.particle_radius_scale = radius_scale;
    return out;
}

// Fast particles sprayed over a plane, a sphere and a rotated box never end a step inside any
// of them (as points, and as spheres of their radius), and many do touch them.
TEST_F(ParticleSim, NoParticleEndsInsideACollider) {
    for (float radius_scale : {0.0f, 1.0f}) {
        opal_particle_dynamics d = still();
        d.gravity[1] = -9.81f;
        d.drag = 0.3f;
        opal_particle_system s = make(3000, d, 1.0f / 60.0f, 2);
        const std::vector<TestCollider> colliders = scene_colliders(radius_scale);
        std::vector<opal_particle_collider> raw;
        for (const auto& t : colliders) raw.push_back(t.c);
        ASSERT_EQ(opal_particle_system_set_colliders(s, raw.data(), uint32_t(raw.size())), OPAL_OK)
            << opal_get_last_error_message();
        opal_particle_emitter_desc e = emitter();
        e.shape = OPAL_PARTICLE_EMITTER_SHAPE_SPHERE;
        e.sphere_radius = 0.3f;
        e.transform[12] = 1.0f, e.transform[13] = 3.0f;
        e.mode = OPAL_PARTICLE_EMISSION_RATE;
        e.rate = 1500.0f;
        e.speed = {4.0f, 30.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
        e.radius = {0.01f, 0.1f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
        e.lifetime = {1.0f, 2.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
        ASSERT_EQ(opal_particle_system_add_emitter(s, &e, nullptr), OPAL_OK) << opal_get_last_error_message();
        uint32_t touching[3] = {0, 0, 0};
        for (int step = 0; step < 150; ++step) {
            ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
            const opal_particle_view v = view_of(s);
            for (uint32_t i = 0; i < v.count; ++i) {
                const float x[3] = {v.position_x[i], v.position_y[i], v.position_z[i]};
                if (v.age[i] <= 1.0f / 60.0f) continue;  // born this step: not yet collided (EMISSION)
                for (int c = 0; c < 3; ++c) {
                    const double distance = colliders[c].distance(x, double(radius_scale) * v.radius[i]);
                    ASSERT_GE(distance, 0.0) << "collider " << c << " particle id " << v.id[i] << " step " << step;
                    touching[c] += distance < 0.02;
                }
            }
        }
        for (int c = 0; c < 3; ++c)
            EXPECT_GT(touching[c], 50u) << "collider " << c << " was hardly hit, radius scale " << radius_scale << ": "
                                        << touching[0] << " " << touching[1] << " " << touching[2];
    }
}

// At an impact the normal velocity becomes -restitution times itself and the tangential part
// loses the friction fraction; the particle stops at the surface.
TEST_F(ParticleSim, RestitutionScalesTheNormalVelocity) {
    const std::vector<TestCollider> colliders = scene_colliders(0.0f);
    // Ground (e 0.4, friction 0.2): from 0.1 above with v = (2, -6, 1) over h = 1/30.
    {
        opal_particle_system s = make(1, still(), 0.0f);
        ASSERT_EQ(opal_particle_system_set_colliders(s, &colliders[0].c, 1), OPAL_OK);
        spawn(s, {0, 0.1f, 0}, {2, -6, 1});
        ASSERT_EQ(opal_particle_system_step(s, 1.0f / 30.0f), OPAL_OK);
        const opal_particle_view v = view_of(s);
        EXPECT_FLOAT_EQ(v.velocity_x[0], 2.0f * 0.8f);
        EXPECT_FLOAT_EQ(v.velocity_y[0], 6.0f * 0.4f);
        EXPECT_FLOAT_EQ(v.velocity_z[0], 1.0f * 0.8f);
        EXPECT_GE(v.position_y[0], 0.0f);
        EXPECT_LT(v.position_y[0], 1e-5f);
        EXPECT_NEAR(v.position_x[0], 2.0 * (1.0 / 30.0) * 0.5, 1e-6) << "stops at the entry point";
    }
    // Sphere (e 0.8, no friction): straight down onto its top at 120 units/s, which would pass
    // through the whole sphere within the substep.
    {
        opal_particle_system s = make(1, still(), 0.0f);
        ASSERT_EQ(opal_particle_system_set_colliders(s, &colliders[1].c, 1), OPAL_OK);
        spawn(s, {0, 2.5f, 0}, {0, -120, 0});
        ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
        const opal_particle_view v = view_of(s);
        EXPECT_FLOAT_EQ(v.velocity_y[0], 120.0f * 0.8f);
        EXPECT_NEAR(v.position_y[0], 2.0f, 1e-5f);
    }
    // Box (e 0.5, friction 0.1), rotated 30 degrees: along its -axis_y, onto the +axis_y face.
    {
        opal_particle_system s = make(1, still(), 0.0f);
        ASSERT_EQ(opal_particle_system_set_colliders(s, &colliders[2].c, 1), OPAL_OK);
        const opal_particle_collider& b = colliders[2].c;
        const float start[3] = {b.center[0] + 0.5f * b.axis_y[0], b.center[1] + 0.5f * b.axis_y[1], 0.0f};
        const float speed = 12.0f;
        spawn(s, {start[0], start[1], start[2]}, {-speed * b.axis_y[0], -speed * b.axis_y[1], 0.0f});
        ASSERT_EQ(opal_particle_system_step(s, 1.0f / 30.0f), OPAL_OK);
        const opal_particle_view v = view_of(s);
        const double normal_velocity = v.velocity_x[0] * b.axis_y[0] + v.velocity_y[0] * b.axis_y[1];
        EXPECT_NEAR(normal_velocity, 0.5 * speed, 1e-4);
        const float x[3] = {v.position_x[0], v.position_y[0], v.position_z[0]};
        EXPECT_GE(colliders[2].distance(x, 0.0), 0.0);
        EXPECT_LT(colliders[2].distance(x, 0.0), 1e-5);
    }
}

// ---- emitters ---------------------------------------------------------------------------------

// A transform: rotation of 40 degrees about (1, 1, 0)/sqrt 2, uniform scale 2, translation.
void test_transform(float m[16]) {
    const double angle = 40.0 * kPi / 180.0, c = std::cos(angle), s = std::sin(angle);
    const double axis[3] = {1.0 / std::sqrt(2.0), 1.0 / std::sqrt(2.0), 0.0};
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) {
            double r = (row == col ? c : 0.0) + (1.0 - c) * axis[row] * axis[col];
            const int k = 3 - row - col;  // the third index of (row, col) for the cross term
            if (row != col) {
                const double sign = ((row + 1) % 3 == col) ? -1.0 : 1.0;
                r += sign * s * axis[k];
            }
            m[4 * col + row] = float(2.0 * r);
        }
    m[3] = m[7] = m[11] = 0.0f;
    m[12] = 1.0f, m[13] = -2.0f, m[14] = 0.5f, m[15] = 1.0f;
}

// Local coordinates of a world point under test_transform (inverse of a scaled rotation).
void to_local(const float m[16], const float x[3], double local[3]) {
    const double d[3] = {double(x[0]) - m[12], double(x[1]) - m[13], double(x[2]) - m[14]};
    for (int col = 0; col < 3; ++col) {
        double dot = 0.0;
        for (int row = 0; row < 3; ++row) dot += double(m[4 * col + row]) * d[row];
        local[col] = dot / 4.0;  // columns have length 2
    }
}

// Points, balls, spheres, boxes and box surfaces: every particle lies in or on its shape (in
// the emitter's local frame), the ball is uniform by volume, and RADIAL velocities point away
// from the origin.
TEST_F(ParticleSim, EmittedPositionsLieOnTheirShape) {
    opal_particle_system s = make(20000, still(), 0.0f);
    float m[16];
    test_transform(m);
    const uint32_t n = 4000;
    struct Shape {
        uint32_t shape, flags;
    };
    const Shape shapes[] = {{OPAL_PARTICLE_EMITTER_SHAPE_POINT, 0},
                            {OPAL_PARTICLE_EMITTER_SHAPE_SPHERE, 0},
                            {OPAL_PARTICLE_EMITTER_SHAPE_SPHERE, OPAL_PARTICLE_EMITTER_SURFACE_ONLY},
                            {OPAL_PARTICLE_EMITTER_SHAPE_BOX, 0},
                            {OPAL_PARTICLE_EMITTER_SHAPE_BOX, OPAL_PARTICLE_EMITTER_SURFACE_ONLY}};
    for (const Shape& shape : shapes) {
        ASSERT_EQ(opal_particle_system_reset(s), OPAL_OK);
        opal_particle_emitter_desc e = emitter();
        e.shape = shape.shape;
        e.flags = shape.flags;
        std::memcpy(e.transform, m, sizeof m);
        e.sphere_radius = 1.5f;
        e.box_half_extents[0] = 0.5f, e.box_half_extents[1] = 1.0f, e.box_half_extents[2] = 2.0f;
        e.speed = {1.0f, 3.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
        uint32_t index = 99;
        ASSERT_EQ(opal_particle_system_add_emitter(s, &e, &index), OPAL_OK);
        ASSERT_EQ(opal_particle_system_emit(s, index, n), OPAL_OK);
        const opal_particle_view v = view_of(s);
        ASSERT_EQ(v.count, n);
        uint32_t inner = 0;
        for (uint32_t i = 0; i < n; ++i) {
            const float x[3] = {v.position_x[i], v.position_y[i], v.position_z[i]};
            double q[3];
            to_local(m, x, q);
            const double r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
            const double tolerance = 1e-5;
            EXPECT_EQ(v.emitter[i], index);
            EXPECT_EQ(v.age[i], 0.0f) << "emitted now";
            switch (shape.shape) {
                case OPAL_PARTICLE_EMITTER_SHAPE_POINT: ASSERT_LT(r, tolerance); break;
                case OPAL_PARTICLE_EMITTER_SHAPE_SPHERE:
                    if (shape.flags) {
                        ASSERT_NEAR(r, 1.5, tolerance);
                    } else {
                        ASSERT_LE(r, 1.5 + tolerance);
                    }
                    inner += r < 0.75;
                    break;
                default: {
                    const double h[3] = {0.5, 1.0, 2.0};
                    bool on_face = false;
                    for (int a = 0; a < 3; ++a) {
                        ASSERT_LE(std::fabs(q[a]), h[a] + tolerance);
                        on_face |= std::fabs(std::fabs(q[a]) - h[a]) < tolerance;
                    }
                    if (shape.flags) {
                        ASSERT_TRUE(on_face) << i;
                    }
                }
            }
            // RADIAL: the velocity is along the offset from the emitter's origin (random for a point).
            if (shape.shape != OPAL_PARTICLE_EMITTER_SHAPE_POINT) {
                const double offset[3] = {double(x[0]) - m[12], double(x[1]) - m[13], double(x[2]) - m[14]};
                const double vel[3] = {v.velocity_x[i], v.velocity_y[i], v.velocity_z[i]};
                const double dot = offset[0] * vel[0] + offset[1] * vel[1] + offset[2] * vel[2];
                const double lo = std::sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2]);
                const double lv = std::sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
                ASSERT_GT(dot, (1.0 - 1e-4) * lo * lv);
                ASSERT_GE(lv, 1.0 - 1e-5);
                ASSERT_LE(lv, 3.0 + 1e-5);
            }
        }
        if (shape.shape == OPAL_PARTICLE_EMITTER_SHAPE_SPHERE && !shape.flags) {
            // Uniform by volume: 1/8 of the ball lies within half its radius (binomial sigma 21).
            EXPECT_NEAR(double(inner), n / 8.0, 5.0 * std::sqrt(n * (1.0 / 8.0) * (7.0 / 8.0)));
        }
        // A new emitter for the next shape: systems hold at most 32.
        ASSERT_EQ(opal_particle_system_reset(s), OPAL_OK);
    }
}

// Mesh surfaces are sampled by area: two disjoint triangles of areas 1 and 3 receive 1/4 and
// 3/4 of the particles (chi-square, 1 degree of freedom, below the 0.1 % point 10.83), every
// point lies on one of them, the points of each are centred on its centroid, and RADIAL
// velocities follow the transformed triangle normal.
TEST_F(ParticleSim, MeshSurfaceSamplingIsAreaWeighted) {
    opal_particle_system s = make(40000, still(), 0.0f);
    // Triangle A in z = 0 (area 1), triangle B in z = 5 (area 3), a degenerate one in between.
    const float positions[] = {0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 5, 3, 0, 5, 0, 2, 5, 1, 1, 1};
    const uint32_t indices[] = {0, 1, 2, 6, 6, 6, 3, 4, 5};
    float m[16];
    test_transform(m);
    opal_particle_emitter_desc e = emitter();
    e.shape = OPAL_PARTICLE_EMITTER_SHAPE_MESH_SURFACE;
    e.mesh_positions = positions;
    e.mesh_indices = indices;
    e.mesh_vertex_count = 7;
    e.mesh_triangle_count = 3;
    std::memcpy(e.transform, m, sizeof m);
    ASSERT_EQ(opal_particle_system_add_emitter(s, &e, nullptr), OPAL_OK) << opal_get_last_error_message();
    const uint32_t n = 40000;
    ASSERT_EQ(opal_particle_system_emit(s, 0, n), OPAL_OK);
    const opal_particle_view v = view_of(s);
    ASSERT_EQ(v.count, n);
    uint32_t count[2] = {0, 0};
    double mean[2][2] = {{0, 0}, {0, 0}};
    // World normal of both triangles: the transform maps local +Z (their normal) to column 2.
    double normal[3] = {m[8], m[9], m[10]};
    const double ln = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    for (double& x : normal) x /= ln;
    for (uint32_t i = 0; i < n; ++i) {
        const float x[3] = {v.position_x[i], v.position_y[i], v.position_z[i]};
        double q[3];
        to_local(m, x, q);
        const int t = q[2] > 2.5 ? 1 : 0;
        ASSERT_NEAR(q[2], t == 0 ? 0.0 : 5.0, 1e-5);
        // Inside the right triangle with legs (2, 1) or (3, 2).
        const double a = t == 0 ? 2.0 : 3.0, b = t == 0 ? 1.0 : 2.0;
        ASSERT_GE(q[0], -1e-5);
        ASSERT_GE(q[1], -1e-5);
        ASSERT_LE(q[0] / a + q[1] / b, 1.0 + 1e-5);
        ++count[t];
        mean[t][0] += q[0];
        mean[t][1] += q[1];
        const double vel[3] = {v.velocity_x[i], v.velocity_y[i], v.velocity_z[i]};
        ASSERT_NEAR(vel[0] * normal[0] + vel[1] * normal[1] + vel[2] * normal[2], 1.0, 1e-5);
    }
    const double expected[2] = {n * 0.25, n * 0.75};
    double chi2 = 0.0;
    for (int t = 0; t < 2; ++t) chi2 += (count[t] - expected[t]) * (count[t] - expected[t]) / expected[t];
    EXPECT_LT(chi2, 10.83) << count[0] << " / " << count[1];
    // Centroids (a/3, b/3); the standard error of a mean coordinate is below a / sqrt(18 N).
    for (int t = 0; t < 2; ++t) {
        const double a = t == 0 ? 2.0 : 3.0, b = t == 0 ? 1.0 : 2.0;
        EXPECT_NEAR(mean[t][0] / count[t], a / 3.0, 5.0 * a / std::sqrt(18.0 * count[t]));
        EXPECT_NEAR(mean[t][1] / count[t], b / 3.0, 5.0 * b / std::sqrt(18.0 * count[t]));
    }
}

// CONE directions stay within cone_angle of the axis and are uniform over the cap (mean
// cosine (1 + cos a) / 2).
TEST_F(ParticleSim, ConeDirectionsFillTheCap) {
    opal_particle_system s = make(20000, still(), 0.0f);
    opal_particle_emitter_desc e = emitter();
    e.direction_mode = OPAL_PARTICLE_DIRECTION_CONE;
    e.direction[0] = 1.0f, e.direction[1] = 1.0f, e.direction[2] = 0.0f;
    e.cone_angle = 0.6f;
    ASSERT_EQ(opal_particle_system_add_emitter(s, &e, nullptr), OPAL_OK);
    ASSERT_EQ(opal_particle_system_emit(s, 0, 20000), OPAL_OK);
    const opal_particle_view v = view_of(s);
    double mean = 0.0;
    for (uint32_t i = 0; i < v.count; ++i) {
        const double c = (v.velocity_x[i] + v.velocity_y[i]) / std::sqrt(2.0);
        ASSERT_GE(c, std::cos(0.6) - 1e-6);
        mean += c / v.count;
    }
    const double expected = (1.0 + std::cos(0.6)) / 2.0, sigma = (1.0 - std::cos(0.6)) / std::sqrt(12.0 * v.count);
    EXPECT_NEAR(mean, expected, 5.0 * sigma);
}

// Ranges: uniform (mean and variance), normal (mean, standard deviation (max - min) / 6,
// clamped), log-uniform (uniform logarithm), and the zero conventions of temperature (the
// ambient temperature) and lifetime (immortal).
TEST_F(ParticleSim, AttributeDistributions) {
    opal_particle_dynamics d = still();
    d.ambient_temperature = 280.0f;
    opal_particle_system s = make(30000, d, 0.0f);
    opal_particle_emitter_desc e = emitter();
    e.radius = {1.0f, 3.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
    e.extinction = {0.2f, 0.8f, OPAL_PARTICLE_DISTRIBUTION_NORMAL, 0};
    e.speed = {0.1f, 10.0f, OPAL_PARTICLE_DISTRIBUTION_LOG_UNIFORM, 0};
    e.albedo = {0.3f, 0.3f, OPAL_PARTICLE_DISTRIBUTION_NORMAL, 0};
    e.temperature = {0.0f, 0.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
    e.lifetime = {0.0f, 0.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
    ASSERT_EQ(opal_particle_system_add_emitter(s, &e, nullptr), OPAL_OK);
    const uint32_t n = 30000;
    ASSERT_EQ(opal_particle_system_emit(s, 0, n), OPAL_OK);
    const opal_particle_view v = view_of(s);
    double r_mean = 0, r_var = 0, t_mean = 0, t_var = 0, log_mean = 0, detail = 0;
    for (uint32_t i = 0; i < n; ++i) {
        ASSERT_GE(v.radius[i], 1.0f);
        ASSERT_LE(v.radius[i], 3.0f);
        ASSERT_GE(v.extinction[i], 0.2f);
        ASSERT_LE(v.extinction[i], 0.8f);
        const double speed = std::sqrt(double(v.velocity_x[i]) * v.velocity_x[i] +
                                       double(v.velocity_y[i]) * v.velocity_y[i] +
                                       double(v.velocity_z[i]) * v.velocity_z[i]);
        ASSERT_GE(speed, 0.1 * (1 - 1e-5));
        ASSERT_LE(speed, 10.0 * (1 + 1e-5));
        ASSERT_EQ(v.albedo[i], 0.3f);
        ASSERT_EQ(v.temperature[i], 280.0f);
        ASSERT_TRUE(std::isinf(v.lifetime[i]));
        ASSERT_GE(v.detail_u[i], 0.0f);
        ASSERT_LT(v.detail_phase[i], 1.0f);
        r_mean += v.radius[i] / n;
        t_mean += v.extinction[i] / n;
        log_mean += std::log(speed) / n;
        detail += v.detail_v[i] / n;
    }
    for (uint32_t i = 0; i < n; ++i) {
        r_var += (v.radius[i] - r_mean) * (v.radius[i] - r_mean) / n;
        t_var += (v.extinction[i] - t_mean) * (v.extinction[i] - t_mean) / n;
    }
    EXPECT_NEAR(r_mean, 2.0, 5.0 * std::sqrt(4.0 / 12.0 / n));
    EXPECT_NEAR(r_var, 4.0 / 12.0, 0.02);
    EXPECT_NEAR(t_mean, 0.5, 5.0 * 0.1 / std::sqrt(double(n)));
    EXPECT_NEAR(std::sqrt(t_var), 0.1, 0.003);  // clamping at 3 sigma removes 1.5 % of the variance
    EXPECT_NEAR(log_mean, 0.5 * (std::log(0.1) + std::log(10.0)), 5.0 * std::log(100.0) / std::sqrt(12.0 * n));
    EXPECT_NEAR(detail, 0.5, 5.0 / std::sqrt(12.0 * n));
}

// ---- determinism and sub-stepping ------------------------------------------------------------

// A scene exercising everything at once: rate and burst emitters (one a mesh), gravity, drag,
// wind, buoyancy, cooling, growth, turbulence, colliders, deaths and a full capacity.
class ParticleSimBusy : public ParticleSim {
protected:
    opal_particle_system busy(uint32_t threads, float max_substep, uint64_t seed = 11) {
        opal_particle_dynamics d;
        opal_particle_dynamics_defaults(&d);
        d.drag = 0.8f;
        d.wind[0] = 0.7f;
        d.buoyancy = 0.004f;
        d.cooling_time = 1.2f;
        d.radius_growth = 0.2f;
        d.turbulence_amplitude = 1.2f;
        d.turbulence_frequency = 0.7f;
        d.turbulence_octaves = 2;
        opal_particle_system s = make(18000, d, max_substep, threads, seed);
        const std::vector<TestCollider> colliders = scene_colliders(0.5f);
        std::vector<opal_particle_collider> raw;
        for (const auto& t : colliders) raw.push_back(t.c);
        EXPECT_EQ(opal_particle_system_set_colliders(s, raw.data(), uint32_t(raw.size())), OPAL_OK);
        opal_particle_emitter_desc e = emitter();
        e.shape = OPAL_PARTICLE_EMITTER_SHAPE_SPHERE;
        e.transform[13] = 2.0f;
        e.mode = OPAL_PARTICLE_EMISSION_RATE;
        e.rate = 9000.0f;
        e.speed = {1.0f, 6.0f, OPAL_PARTICLE_DISTRIBUTION_NORMAL, 0};
        e.temperature = {400.0f, 2000.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
        e.lifetime = {0.5f, 1.5f, OPAL_PARTICLE_DISTRIBUTION_LOG_UNIFORM, 0};
        EXPECT_EQ(opal_particle_system_add_emitter(s, &e, nullptr), OPAL_OK);
        static const float positions[] = {-3, 0.5f, -3, 3, 0.5f, -3, 3, 0.5f, 3, -3, 0.5f, 3};
        static const uint32_t indices[] = {0, 2, 1, 0, 3, 2};
        opal_particle_emitter_desc m = emitter();
        m.shape = OPAL_PARTICLE_EMITTER_SHAPE_MESH_SURFACE;
        m.mesh_positions = positions;
        m.mesh_indices = indices;
        m.mesh_vertex_count = 4;
        m.mesh_triangle_count = 2;
        m.count = 12000;
        m.start_time = 0.2;
        m.lifetime = {2.0f, 3.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
        EXPECT_EQ(opal_particle_system_add_emitter(s, &m, nullptr), OPAL_OK);
        return s;
    }

    static void expect_identical(opal_particle_system a, opal_particle_system b, const char* what) {
        const opal_particle_view va = view_of(a), vb = view_of(b);
        ASSERT_EQ(va.count, vb.count) << what;
        EXPECT_EQ(va.time, vb.time) << what;
        EXPECT_EQ(va.dropped, vb.dropped) << what;
        for (int k = 0; k < 15; ++k)
            EXPECT_EQ(std::memcmp(attribute(va, k), attribute(vb, k), va.count * sizeof(float)), 0)
                << what << ": attribute " << k;
        EXPECT_EQ(std::memcmp(va.id, vb.id, va.count * sizeof(uint32_t)), 0) << what;
        EXPECT_EQ(std::memcmp(va.emitter, vb.emitter, va.count * sizeof(uint32_t)), 0) << what;
    }
};

// Fixed seed and dt: 1, 2 and 5 threads give bit-identical particles (several chunks of work,
// deaths and emission every step, a capacity that overflows).
TEST_F(ParticleSimBusy, BitIdenticalForAnyThreadCount) {
    opal_particle_system one = busy(1, 1.0f / 60.0f), two = busy(2, 1.0f / 60.0f), five = busy(5, 1.0f / 60.0f);
    const float dts[] = {1.0f / 60.0f, 1.0f / 30.0f, 0.05f};
    uint32_t most = 0;
    for (int step = 0; step < 75; ++step) {
        const float dt = dts[step % 3];
        for (opal_particle_system s : {one, two, five}) ASSERT_EQ(opal_particle_system_step(s, dt), OPAL_OK);
        most = std::max(most, view_of(one).count);
    }
    EXPECT_GT(most, 3u * 4096u) << "the scene spans several chunks";
    EXPECT_GT(view_of(one).dropped, 0u) << "the capacity overflowed";
    expect_identical(one, two, "1 vs 2 threads");
    expect_identical(one, five, "1 vs 5 threads");
    // And the seed matters.
    opal_particle_system other = busy(2, 1.0f / 60.0f, 12);
    for (int step = 0; step < 3; ++step) ASSERT_EQ(opal_particle_system_step(other, 1.0f / 60.0f), OPAL_OK);
    opal_particle_system same = busy(1, 1.0f / 60.0f, 11);
    for (int step = 0; step < 3; ++step) ASSERT_EQ(opal_particle_system_step(same, 1.0f / 60.0f), OPAL_OK);
    EXPECT_NE(std::memcmp(view_of(other).position_x, view_of(same).position_x, 100 * sizeof(float)), 0);
}

// A step of dt with max_substep h is ceil(dt / h) equal substeps: bit-identical to that many
// host steps of dt / n without sub-stepping, and different from n - 1 or n + 1 of them.
TEST_F(ParticleSimBusy, SubstepsEqualRepeatedShortSteps) {
    const float dt = 0.05f, h = 0.0125f;  // n = 4
    opal_particle_system sub = busy(2, h);
    for (int i = 0; i < 24; ++i) ASSERT_EQ(opal_particle_system_step(sub, dt), OPAL_OK);
    for (int n : {3, 4, 5}) {
        opal_particle_system plain = busy(2, 0.0f);
        for (int i = 0; i < 24 * n; ++i) ASSERT_EQ(opal_particle_system_step(plain, dt / float(n)), OPAL_OK);
        if (n == 4) {
            expect_identical(sub, plain, "4 substeps vs 4 short steps");
        } else {
            const opal_particle_view a = view_of(sub), b = view_of(plain);
            const bool same = a.count == b.count && std::memcmp(a.position_x, b.position_x, a.count * 4) == 0;
            EXPECT_FALSE(same) << n << " short steps should differ from 4 substeps";
        }
    }
    // ceil(dt / h) with dt a decimal multiple of h: 0.1 / 0.02 is 5 substeps, not 6.
    opal_particle_system five = busy(1, 0.02f), plain = busy(1, 0.0f);
    ASSERT_EQ(opal_particle_system_step(five, 0.1f), OPAL_OK);
    for (int i = 0; i < 5; ++i) ASSERT_EQ(opal_particle_system_step(plain, 0.1f / 5.0f), OPAL_OK);
    expect_identical(five, plain, "0.1 with max_substep 0.02");
}

// Different systems of one context may be stepped on different threads at once (the
// documented relaxation): the results equal stepping them one after the other.
TEST_F(ParticleSimBusy, SystemsOfOneContextStepConcurrently) {
    opal_particle_system a = busy(2, 1.0f / 60.0f, 3), b = busy(2, 1.0f / 60.0f, 4);
    opal_particle_system a_serial = busy(1, 1.0f / 60.0f, 3), b_serial = busy(1, 1.0f / 60.0f, 4);
    auto run = [](opal_particle_system s) {
        for (int i = 0; i < 30; ++i) EXPECT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
    };
    std::thread other(run, b);
    run(a);
    other.join();
    run(a_serial);
    run(b_serial);
    expect_identical(a, a_serial, "system a");
    expect_identical(b, b_serial, "system b");
}

// Reset returns the system to its creation state: the same calls then give the same bits.
TEST_F(ParticleSimBusy, ResetReplaysExactly) {
    opal_particle_system a = busy(2, 1.0f / 60.0f), b = busy(2, 1.0f / 60.0f);
    for (int i = 0; i < 20; ++i) ASSERT_EQ(opal_particle_system_step(a, 1.0f / 60.0f), OPAL_OK);
    ASSERT_EQ(opal_particle_system_reset(a), OPAL_OK);
    EXPECT_EQ(view_of(a).count, 0u);
    EXPECT_EQ(view_of(a).time, 0.0);
    for (int i = 0; i < 30; ++i) {
        ASSERT_EQ(opal_particle_system_step(a, 1.0f / 60.0f), OPAL_OK);
        ASSERT_EQ(opal_particle_system_step(b, 1.0f / 60.0f), OPAL_OK);
    }
    expect_identical(a, b, "after reset");
}

// ---- emission schedules --------------------------------------------------------------------

// A rate emitter emits rate * time particles (births at start + k / rate), a burst fires once,
// moving an emitter keeps its schedule, changing its timing restarts it, and particles that do
// not fit are counted as dropped.
TEST_F(ParticleSim, EmissionSchedules) {
    opal_particle_dynamics d = still();
    opal_particle_system s = make(1000, d, 0.0f);
    opal_particle_emitter_desc rate = emitter();
    rate.mode = OPAL_PARTICLE_EMISSION_RATE;
    rate.rate = 80.0f;
    rate.start_time = 0.5;
    rate.lifetime = {0.0f, 0.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
    ASSERT_EQ(opal_particle_system_add_emitter(s, &rate, nullptr), OPAL_OK);
    opal_particle_emitter_desc burst = emitter();
    burst.count = 7;
    burst.start_time = 0.3;
    burst.speed = {2.0f, 2.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
    burst.lifetime = {0.0f, 0.0f, OPAL_PARTICLE_DISTRIBUTION_UNIFORM, 0};
    ASSERT_EQ(opal_particle_system_add_emitter(s, &burst, nullptr), OPAL_OK);
    const float h = 0.125f;  // exact in binary: the step ends fall on 0.125 multiples
    auto count_of = [&](uint32_t emitter_index) {
        const opal_particle_view v = view_of(s);
        uint32_t n = 0;
        for (uint32_t i = 0; i < v.count; ++i) n += v.emitter[i] == emitter_index;
        return n;
    };
    for (int i = 0; i < 2; ++i) ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);  // t = 0.25
    EXPECT_EQ(count_of(1), 0u);
    ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);  // t = 0.375
    EXPECT_EQ(count_of(0), 0u);
    ASSERT_EQ(count_of(1), 7u);
    {
        // Born at 0.3, aged to the step's end and moved by its velocity for that time.
        const opal_particle_view v = view_of(s);
        for (uint32_t i = 0; i < v.count; ++i) {
            EXPECT_NEAR(v.age[i], 0.075f, 1e-6f);
            const double r = std::sqrt(double(v.position_x[i]) * v.position_x[i] +
                                       double(v.position_y[i]) * v.position_y[i] +
                                       double(v.position_z[i]) * v.position_z[i]);
            EXPECT_NEAR(r, 2.0 * 0.075, 1e-5) << "moved 0.075 s at speed 2";
        }
    }
    for (int i = 0; i < 5; ++i) ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);  // t = 1.0
    EXPECT_EQ(count_of(0), 40u) << "80/s over [0.5, 1.0)";
    EXPECT_EQ(count_of(1), 7u) << "a burst fires once";
    // Moving the emitter every step keeps the schedule.
    for (int i = 0; i < 8; ++i) {
        float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(i), 0, 0, 1};
        ASSERT_EQ(opal_particle_system_set_emitter_transform(s, 0, m), OPAL_OK);
        rate.transform[12] = float(i);
        ASSERT_EQ(opal_particle_system_set_emitter(s, 0, &rate), OPAL_OK);  // same timing: continues
        ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);
    }
    EXPECT_EQ(count_of(0), 120u) << "80/s over [0.5, 2.0)";
    // A new rate restarts the schedule at the current time: 20/s from t = 2.0.
    rate.rate = 20.0f;
    ASSERT_EQ(opal_particle_system_set_emitter(s, 0, &rate), OPAL_OK);
    for (int i = 0; i < 8; ++i) ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);
    EXPECT_EQ(count_of(0), 140u);
    // max_count caps a schedule.
    rate.rate = 1000.0f;
    rate.max_count = 5;
    ASSERT_EQ(opal_particle_system_set_emitter(s, 0, &rate), OPAL_OK);
    for (int i = 0; i < 8; ++i) ASSERT_EQ(opal_particle_system_step(s, h), OPAL_OK);
    EXPECT_EQ(count_of(0), 145u);
    // Emitting beyond the capacity drops the rest.
    const opal_particle_view before = view_of(s);
    ASSERT_EQ(opal_particle_system_emit(s, 1, 5000), OPAL_OK);
    const opal_particle_view after = view_of(s);
    EXPECT_EQ(after.count, 1000u);
    EXPECT_EQ(after.dropped, before.dropped + 5000 - (1000 - before.count));
    EXPECT_EQ(count_of(1), 7u + (1000u - before.count));
}

// ---- host access -----------------------------------------------------------------------------

// Spawned particles take the host's values and the documented defaults; write overwrites only
// the given arrays; kill removes from the highest index down, moving the last particle in.
TEST_F(ParticleSim, HostSpawnWriteAndKill) {
    opal_particle_dynamics d = still();
    d.ambient_temperature = 250.0f;
    opal_particle_system s = make(12, d, 0.0f);
    std::vector<float> x(10), radius(10, 0.5f);
    std::iota(x.begin(), x.end(), 0.0f);
    opal_particle_data data;
    std::memset(&data, 0, sizeof data);
    data.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_DATA;
    data.header.size = sizeof data;
    data.position_x = x.data();
    data.radius = radius.data();
    uint32_t first = 99;
    ASSERT_EQ(opal_particle_system_spawn(s, &data, 10, &first), OPAL_OK);
    EXPECT_EQ(first, 0u);
    opal_particle_view v = view_of(s);
    ASSERT_EQ(v.count, 10u);
    for (uint32_t i = 0; i < 10; ++i) {
        EXPECT_EQ(v.position_x[i], float(i));
        EXPECT_EQ(v.position_y[i], 0.0f);
        EXPECT_EQ(v.radius[i], 0.5f);
        EXPECT_EQ(v.temperature[i], 250.0f) << "default: the ambient temperature";
        EXPECT_TRUE(std::isinf(v.lifetime[i])) << "default: immortal";
        EXPECT_EQ(v.id[i], i);
        EXPECT_EQ(v.emitter[i], OPAL_PARTICLE_EMITTER_HOST);
    }
    // Write particles 3 and 4's albedo only.
    const float albedo[2] = {0.25f, 0.75f};
    opal_particle_data w;
    std::memset(&w, 0, sizeof w);
    w.header = data.header;
    w.albedo = albedo;
    ASSERT_EQ(opal_particle_system_write(s, 3, 2, &w), OPAL_OK);
    v = view_of(s);
    EXPECT_EQ(v.albedo[2], 0.0f);
    EXPECT_EQ(v.albedo[3], 0.25f);
    EXPECT_EQ(v.albedo[4], 0.75f);
    EXPECT_EQ(v.radius[3], 0.5f);
    // Kill 2 and 5 (given in any order): 9 moves into 5, then 8 into 2.
    const uint32_t victims[2] = {2, 5};
    ASSERT_EQ(opal_particle_system_kill(s, victims, 2), OPAL_OK);
    v = view_of(s);
    ASSERT_EQ(v.count, 8u);
    const uint32_t ids[8] = {0, 1, 8, 3, 4, 9, 6, 7};
    for (uint32_t i = 0; i < 8; ++i) {
        EXPECT_EQ(v.id[i], ids[i]) << i;
        EXPECT_EQ(v.position_x[i], float(ids[i])) << "attributes move with their particle";
    }
    // No room for 5 more: refused, nothing changes.
    EXPECT_EQ(opal_particle_system_spawn(s, nullptr, 5, nullptr), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(view_of(s).count, 8u);
    ASSERT_EQ(opal_particle_system_spawn(s, nullptr, 4, &first), OPAL_OK);
    EXPECT_EQ(first, 8u);
    v = view_of(s);
    EXPECT_EQ(v.id[8], 10u) << "ids continue";
    // A host particle with a lifetime dies in the step that ends at or after it.
    const float lifetime[1] = {0.5f};
    opal_particle_data l;
    std::memset(&l, 0, sizeof l);
    l.header = data.header;
    l.lifetime = lifetime;
    ASSERT_EQ(opal_particle_system_write(s, 0, 1, &l), OPAL_OK);
    for (int i = 0; i < 4; ++i) ASSERT_EQ(opal_particle_system_step(s, 0.125f), OPAL_OK);
    EXPECT_EQ(view_of(s).count, 11u);
}

// ---- explosion preset ----------------------------------------------------------------------

// The paper's set-up: 16 dust particles (a 0.9, tau 0.4), 135 fire particles at 2500-3200 K,
// 112 smoke particles (a 0.2, tau 0.4); scaled by the count multiplier; a timeline of ignition,
// a rising fireball that burns out, then smoke that rises and cools.
TEST_F(ParticleSim, ExplosionPresetReproducesThePaper) {
    opal_particle_explosion_desc desc;
    ASSERT_EQ(opal_particle_explosion_desc_defaults(&desc), OPAL_OK);
    desc.thread_count = 2;
    opal_particle_system layers[3] = {};
    ASSERT_EQ(opal_particle_explosion_create(context_, &desc, layers, 3), OPAL_OK) << opal_get_last_error_message();
    for (opal_particle_system s : layers) systems_.push_back(s);
    opal_particle_system dust = layers[OPAL_PARTICLE_EXPLOSION_DUST], fire = layers[OPAL_PARTICLE_EXPLOSION_FIRE],
                         smoke = layers[OPAL_PARTICLE_EXPLOSION_SMOKE];
    EXPECT_EQ(view_of(dust).kind, uint32_t(OPAL_PARTICLE_KIND_SCATTERING));
    EXPECT_EQ(view_of(fire).kind, uint32_t(OPAL_PARTICLE_KIND_FIRE));
    EXPECT_EQ(view_of(smoke).kind, uint32_t(OPAL_PARTICLE_KIND_SCATTERING));
    for (opal_particle_system s : layers) EXPECT_EQ(view_of(s).count, 0u) << "nothing before the first step";

    const float dt = 1.0f / 60.0f;
    auto advance = [&](double until) {
        while (view_of(fire).time < until - 1e-9)
            for (opal_particle_system s : layers) ASSERT_EQ(opal_particle_system_step(s, dt), OPAL_OK);
    };
    auto centroid_height = [&](opal_particle_system s) {
        const opal_particle_view v = view_of(s);
        double sum = 0.0;
        for (uint32_t i = 0; i < v.count; ++i) sum += v.position_y[i];
        return v.count ? sum / v.count : 0.0;
    };
    advance(dt);
    {
        // Ignition: every fire particle at 2500-3200 K, spread over the range.
        const opal_particle_view v = view_of(fire);
        ASSERT_EQ(v.count, 135u);
        float lo = 1e9f, hi = 0.0f;
        for (uint32_t i = 0; i < v.count; ++i) {
            EXPECT_GE(v.temperature[i], 2500.0f);
            EXPECT_LE(v.temperature[i], 3200.0f);
            EXPECT_EQ(v.albedo[i], 0.0f);
            lo = std::min(lo, v.temperature[i]);
            hi = std::max(hi, v.temperature[i]);
        }
        EXPECT_LT(lo, 2600.0f);
        EXPECT_GT(hi, 3100.0f);
    }
    advance(0.1);
    EXPECT_EQ(view_of(dust).count, 16u);
    EXPECT_EQ(view_of(smoke).count, 0u) << "smoke follows the fireball";
    const double fire_low = centroid_height(fire);
    advance(0.75);
    EXPECT_GT(centroid_height(fire), fire_low + 0.6) << "the fireball rises";
    advance(1.3);
    const opal_particle_view d = view_of(dust), k = view_of(smoke);
    EXPECT_EQ(d.count, 16u);
    EXPECT_EQ(k.count, 112u);
    for (uint32_t i = 0; i < d.count; ++i) {
        EXPECT_EQ(d.albedo[i], 0.9f);
        EXPECT_EQ(d.extinction[i], 0.4f);
        EXPECT_GE(d.radius[i], 1.0f) << "few large dust particles";
    }
    for (uint32_t i = 0; i < k.count; ++i) {
        EXPECT_EQ(k.albedo[i], 0.2f);
        EXPECT_EQ(k.extinction[i], 0.4f);
    }
    for (opal_particle_system s : layers) EXPECT_EQ(view_of(s).dropped, 0u);
    const double smoke_early = centroid_height(smoke);
    advance(2.0);
    EXPECT_EQ(view_of(fire).count, 0u) << "the fire has burnt out";
    advance(4.0);
    EXPECT_GT(centroid_height(smoke), smoke_early + 2.0) << "the smoke rises";
    EXPECT_EQ(view_of(smoke).count, 112u);
    for (opal_particle_system s : {dust, smoke}) {
        const opal_particle_view v = view_of(s);
        for (uint32_t i = 0; i < v.count; ++i) EXPECT_GE(v.position_y[i], 0.0f) << "above the preset's ground plane";
    }

    // The count multiplier: round(m N), at least 1.
    for (float m : {2.0f, 0.5f, 0.001f}) {
        desc.count_scale = m;
        opal_particle_system scaled[3] = {};
        ASSERT_EQ(opal_particle_explosion_create(context_, &desc, scaled, 3), OPAL_OK);
        for (int i = 0; i < 90; ++i)
            for (opal_particle_system s : scaled) ASSERT_EQ(opal_particle_system_step(s, dt), OPAL_OK);
        const uint32_t paper[3] = {16, 135, 112};
        for (int layer = 0; layer < 3; ++layer) {
            const uint32_t expected = uint32_t(std::max(1.0, std::round(paper[layer] * double(m))));
            EXPECT_EQ(view_of(scaled[layer]).capacity, expected) << "m " << m << " layer " << layer;
            if (layer != OPAL_PARTICLE_EXPLOSION_FIRE) {
                EXPECT_EQ(view_of(scaled[layer]).count, expected) << "m " << m << " layer " << layer;
            }
            EXPECT_EQ(opal_particle_system_destroy(scaled[layer]), OPAL_OK);
        }
    }
}

// The simulation's view is the renderer's batch: the explosion's three layers, stepped for 1.5 s,
// draw through opal_particle_renderer_render on the null backend (which checks every array
// element) with the view's pointers, count and kind as they are.
TEST_F(ParticleSim, ExplosionViewsDrawThroughTheRenderer) {
    opal_null_backend_desc null_desc;
    opal_null_backend_desc_defaults(&null_desc);
    opal_backend backend = nullptr;
    ASSERT_EQ(opal_backend_create_null(context_, &null_desc, &backend), OPAL_OK);
    opal_particle_renderer_desc rd;
    std::memset(&rd, 0, sizeof rd);
    rd.header.type = OPAL_STRUCTURE_TYPE_PARTICLE_RENDERER_DESC;
    rd.header.size = sizeof rd;
    rd.max_particles = 1024;
    opal_particle_renderer renderer = nullptr;
    ASSERT_EQ(opal_particle_renderer_create(backend, &rd, &renderer), OPAL_OK) << opal_get_last_error_message();
    opal_particle_explosion_desc desc;
    opal_particle_explosion_desc_defaults(&desc);
    opal_particle_system layers[3] = {};
    ASSERT_EQ(opal_particle_explosion_create(context_, &desc, layers, 3), OPAL_OK);
    for (opal_particle_system s : layers) systems_.push_back(s);
    opal_frame_desc frame;
    opal_frame_desc_defaults(&frame);
    for (int step = 0; step < 90; ++step) {
        for (opal_particle_system s : layers) ASSERT_EQ(opal_particle_system_step(s, 1.0f / 60.0f), OPAL_OK);
        for (opal_particle_system s : layers) {
            const opal_particle_view v = view_of(s);
            opal_particle_draw_desc draw;
            ASSERT_EQ(opal_particle_draw_desc_defaults(&draw), OPAL_OK);
            draw.count = v.count;
            draw.kind = v.kind;
            draw.position_x = v.position_x, draw.position_y = v.position_y, draw.position_z = v.position_z;
            draw.radius = v.radius;
            draw.extinction = v.extinction;
            draw.albedo = v.albedo;
            draw.temperature = v.temperature;
            ASSERT_EQ(opal_particle_renderer_render(renderer, &frame, &draw), OPAL_OK)
                << "step " << step << ": " << opal_get_last_error_message();
        }
    }
    EXPECT_EQ(opal_particle_renderer_destroy(renderer), OPAL_OK);
    EXPECT_EQ(opal_backend_destroy(backend), OPAL_OK);
}

// ---- sorting --------------------------------------------------------------------------------

// opal_particle_sort_keys is std::stable_sort by key: negative, repeated, signed-zero, infinite
// and subnormal keys included; a NaN is refused and leaves the order untouched.
TEST(ParticleSimSort, RadixSortMatchesStableSort) {
    opal::prt::bake::Random random{2024};
    for (uint32_t n : {1u, 2u, 17u, 1000u, 70000u}) {
        std::vector<float> keys(n);
        for (uint32_t i = 0; i < n; ++i) {
            const uint64_t r = random.next();
            switch (r % 8) {
                case 0: keys[i] = float(int(r >> 8) % 7) - 3.0f; break;     // many repeats
                case 1: keys[i] = (r >> 8) & 1 ? 0.0f : -0.0f; break;         // signed zeros
                case 2: keys[i] = (r >> 8) & 1 ? HUGE_VALF : -HUGE_VALF; break;
                case 3: keys[i] = float((r >> 8) % 100) * 1e-42f; break;    // subnormals
                default: keys[i] = float((random.uniform() - 0.5) * 2000.0); break;
            }
        }
        std::vector<uint32_t> expected(n), order(n);
        std::iota(expected.begin(), expected.end(), 0u);
        std::stable_sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) { return keys[a] < keys[b]; });
        ASSERT_EQ(opal_particle_sort_keys(keys.data(), n, order.data(), n), OPAL_OK);
        EXPECT_EQ(order, expected) << "n " << n;
    }
    std::vector<float> keys = {1.0f, -2.0f, std::nanf(""), 0.5f};
    std::vector<uint32_t> order(4, 7u);
    EXPECT_EQ(opal_particle_sort_keys(keys.data(), 4, order.data(), 4), OPAL_ERROR_INVALID_ARGUMENT);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_NOT_FINITE));
    EXPECT_NE(std::strstr(opal_get_last_error_message(), "keys[2]"), nullptr);
    EXPECT_EQ(order, std::vector<uint32_t>(4, 7u));
    EXPECT_EQ(opal_particle_sort_keys(nullptr, 0, nullptr, 0), OPAL_OK);
}

// Back to front: ascending view-space z (farthest first), including particles behind the
// camera (positive z), equal depths in index order.
TEST_F(ParticleSim, SortBackToFrontByViewDepth) {
    opal_particle_system s = make(5000, still(), 0.0f);
    opal::prt::bake::Random random{5};
    std::vector<float> positions, velocities(3 * 5000, 0.0f);
    for (int i = 0; i < 5000; ++i)
        for (int a = 0; a < 3; ++a)
            positions.push_back(i % 10 == 0 ? 1.0f : float(random.uniform() * 40.0 - 20.0));  // some equal depths
    spawn(s, positions, velocities);
    // A camera at (3, 4, 12) looking at the origin (a rigid world -> view matrix).
    const double eye[3] = {3, 4, 12};
    double f[3] = {-eye[0], -eye[1], -eye[2]};
    const double lf = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (double& x : f) x /= lf;
    double r[3] = {f[1] * 0 - f[2] * 1, f[2] * 0 - f[0] * 0, f[0] * 1 - f[1] * 0};
    const double lr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (double& x : r) x /= lr;
    const double u[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
    float m[16] = {};
    for (int c = 0; c < 3; ++c) {
        m[4 * c + 0] = float(r[c]);
        m[4 * c + 1] = float(u[c]);
        m[4 * c + 2] = float(-f[c]);
    }
    m[12] = float(-(r[0] * eye[0] + r[1] * eye[1] + r[2] * eye[2]));
    m[13] = float(-(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]));
    m[14] = float(f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]);
    m[15] = 1.0f;
    std::vector<uint32_t> order(5000);
    ASSERT_EQ(opal_particle_system_sort_back_to_front(s, m, order.data(), 5000), OPAL_OK);
    const opal_particle_view v = view_of(s);
    std::vector<float> z(5000);
    bool behind = false;
    for (uint32_t i = 0; i < 5000; ++i) {
        z[i] = ((m[2] * v.position_x[i] + m[6] * v.position_y[i]) + m[10] * v.position_z[i]) + m[14];
        behind |= z[i] > 0.0f;
    }
    EXPECT_TRUE(behind) << "some particles are behind the camera";
    std::vector<uint32_t> expected(5000);
    std::iota(expected.begin(), expected.end(), 0u);
    std::stable_sort(expected.begin(), expected.end(), [&](uint32_t a, uint32_t b) { return z[a] < z[b]; });
    EXPECT_EQ(order, expected);
    // The farthest particle is first: the largest distance along the view direction.
    double farthest = -HUGE_VAL;
    for (uint32_t i = 0; i < 5000; ++i) farthest = std::max(farthest, -double(z[i]));
    EXPECT_EQ(-double(z[order[0]]), farthest);
}

// Large sorts split over threads give the same order as one thread and as std::stable_sort.
TEST_F(ParticleSim, ParallelSortMatchesTheSerialOrder) {
    const uint32_t n = 400000;  // 3 ranges of 131072+ keys
    opal::prt::bake::Random random{77};
    std::vector<float> positions(3 * n), velocities(3 * n, 0.0f);
    for (uint32_t i = 0; i < n; ++i) {
        positions[3 * i] = float(random.uniform());
        positions[3 * i + 2] = i % 3 == 0 ? -2.0f : float(random.uniform() * 100.0 - 50.0);  // ties and both signs
    }
    std::vector<uint32_t> orders[2];
    const uint32_t threads[2] = {1, 3};
    for (int k = 0; k < 2; ++k) {
        opal_particle_system s = make(n, still(), 0.0f, threads[k]);
        spawn(s, positions, velocities);
        orders[k].resize(n);
        const float identity[16] = {};
        ASSERT_EQ(opal_particle_system_sort_back_to_front(s, identity, orders[k].data(), n), OPAL_OK);
    }
    EXPECT_EQ(orders[0], orders[1]);
    std::vector<uint32_t> expected(n);
    std::iota(expected.begin(), expected.end(), 0u);
    std::stable_sort(expected.begin(), expected.end(),
                     [&](uint32_t a, uint32_t b) { return positions[3 * a + 2] < positions[3 * b + 2]; });
    EXPECT_EQ(orders[1], expected);
    std::vector<float> keys(n);
    for (uint32_t i = 0; i < n; ++i) keys[i] = positions[3 * i + 2];
    std::vector<uint32_t> key_order(n);
    ASSERT_EQ(opal_particle_sort_keys(keys.data(), n, key_order.data(), n), OPAL_OK);
    EXPECT_EQ(key_order, expected);
}

// Destroying a context with a live system is refused and destroys nothing.
TEST_F(ParticleSim, ContextOutlivesItsSystems) {
    opal_particle_system s = make(4, still(), 0.0f);
    EXPECT_EQ(opal_context_destroy(context_), OPAL_ERROR_INVALID_STATE);
    EXPECT_EQ(opal_get_last_message_id(), uint32_t(OPAL_MESSAGE_OBJECTS_STILL_ALIVE));
    EXPECT_EQ(opal_particle_system_step(s, 0.1f), OPAL_OK) << "the system still works";
}

}  // namespace
