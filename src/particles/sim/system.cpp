#include "particles/sim/system.h"

#include "particles/sim/collide.h"
#include "particles/sim/radix_sort.h"
#include "particles/sim/work.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace opal::particles::sim {
namespace {

// The per-attribute default of a spawned particle.
float spawn_default(uint32_t attribute, const Dynamics& dynamics) {
    switch (attribute) {
        case kTemperature: return dynamics.ambient_temperature;
        case kLifetime: return std::numeric_limits<float>::infinity();
        default: return 0.0f;
    }
}

// The per-substep constants of the integrator (opal_particles.h, INTEGRATOR).
struct Motion {
    float h;
    float decay, phi1, phi2;  // exp(-k h), (1 - E) / k, (h - phi1) / k
    float cooling;            // exp(-h / cooling_time)
    float fading;             // exp(-h / extinction_time)
    float growth;             // radius_growth * h
    float ambient, buoyancy;
    float gravity[3], up[3];
};

// Advances n particles (block-relative arrays) through one substep with the air velocity u and
// the start positions x0. A plain kernel over restrict pointers and scalar locals, so the
// compiler vectorises it across particles.
void advance(const Motion m, uint32_t n, const float* __restrict ux, const float* __restrict uy,
             const float* __restrict uz, const float* __restrict x0, const float* __restrict y0,
             const float* __restrict z0, float* __restrict px, float* __restrict py, float* __restrict pz,
             float* __restrict vx, float* __restrict vy, float* __restrict vz, float* __restrict temperature,
             float* __restrict radius, float* __restrict extinction, float* __restrict age) {
    const float h = m.h, decay = m.decay, phi1 = m.phi1, phi2 = m.phi2, cooling = m.cooling, growth = m.growth;
    const float fading = m.fading;
    const float ambient = m.ambient, buoyancy = m.buoyancy;
    const float gx = m.gravity[0], gy = m.gravity[1], gz = m.gravity[2];
    const float upx = m.up[0], upy = m.up[1], upz = m.up[2];
    for (uint32_t j = 0; j < n; ++j) {
        const float lift = buoyancy * (temperature[j] - ambient);
        const float ax = gx + lift * upx, ay = gy + lift * upy, az = gz + lift * upz;
        const float wx = vx[j] - ux[j], wy = vy[j] - uy[j], wz = vz[j] - uz[j];
        vx[j] = ux[j] + wx * decay + ax * phi1;
        vy[j] = uy[j] + wy * decay + ay * phi1;
        vz[j] = uz[j] + wz * decay + az * phi1;
        px[j] = x0[j] + ux[j] * h + wx * phi1 + ax * phi2;
        py[j] = y0[j] + uy[j] * h + wy * phi1 + ay * phi2;
        pz[j] = z0[j] + uz[j] * h + wz * phi1 + az * phi2;
        temperature[j] = ambient + (temperature[j] - ambient) * cooling;
        const float grown = radius[j] + growth;
        radius[j] = grown > 0.0f ? grown : 0.0f;
        extinction[j] *= fading;
        age[j] += h;
    }
}

uint32_t turbulence_seed(uint64_t seed) {
    core::Random random{seed ^ 0x7475726275ull};
    return uint32_t(random.next() >> 32);
}

}  // namespace

// Everything a substep's particles share, computed once (double, then rounded to float).
static_assert(kBlock <= kNoiseBlock, "a work block is evaluated as one noise block");

struct System::Substep {
    Motion motion;
    float wind[3];
    bool turbulent;
    TurbulenceField field;
};

System::System(core::Allocator& allocator, const SystemSettings& settings)
    : allocator_(allocator),
      settings_(settings),
      ids_(&allocator),
      emitter_of_(&allocator),
      dead_(&allocator),
      dead_count_(&allocator),
      emitters_(&allocator),
      colliders_(&allocator),
      emissions_(&allocator),
      sort_keys_(&allocator),
      sort_keys_scratch_(&allocator),
      sort_index_scratch_(&allocator),
      sort_histograms_(&allocator) {
    const size_t capacity = settings.capacity;
    for (auto& a : attributes_) {
        a = core::Vector<float>(&allocator);
        a.resize(capacity);
    }
    ids_.resize(capacity);
    emitter_of_.resize(capacity);
    dead_.resize(capacity);
    dead_count_.resize((capacity + kChunkParticles - 1) / kChunkParticles);
    emitters_.reserve(32);
    emissions_.reserve(32);
}

void System::set_colliders(const Collider* colliders, uint32_t count) {
    core::Vector<Collider> copy(colliders, colliders + count, &allocator_);
    colliders_.swap(copy);
}

uint32_t System::add_emitter(const EmitterSettings& settings, const float* mesh_positions, uint32_t mesh_vertex_count,
                             const uint32_t* mesh_indices, uint32_t mesh_triangle_count) {
    Emitter emitter(allocator_, settings, mesh_positions, mesh_vertex_count, mesh_indices, mesh_triangle_count);
    emitter.arm(time_);
    emitters_.push_back(std::move(emitter));  // capacity reserved: no reallocation
    return uint32_t(emitters_.size() - 1);
}

void System::set_emitter(uint32_t index, const EmitterSettings& settings, const float* mesh_positions,
                         uint32_t mesh_vertex_count, const uint32_t* mesh_indices, uint32_t mesh_triangle_count) {
    Emitter& emitter = emitters_[index];
    const bool same = same_schedule(emitter.settings(), settings);
    emitter.replace(settings, mesh_positions, mesh_vertex_count, mesh_indices, mesh_triangle_count);
    if (!same) emitter.arm(time_);
}

void System::set_emitter_transform(uint32_t index, const float transform[16]) {
    emitters_[index].set_transform(transform);
}

void System::emit(uint32_t index, uint32_t count) {
    Emission e{};
    e.emitter = index;
    e.count = count;
    e.birth_time = time_;
    e.first_serial = emitters_[index].take_serials(count);
    place(e, capacity() - count_, time_);
}

double System::substep_count(float dt, float max_substep) {
    if (dt == 0.0f) return 0.0;
    if (max_substep == 0.0f) return 1.0;
    return std::max(1.0, std::ceil(double(dt) / double(max_substep) - 1e-4));
}

void System::step(float dt) {
    const uint32_t n = uint32_t(substep_count(dt, settings_.max_substep));
    if (n == 0) return;
    const float h = dt / float(n);
    for (uint32_t i = 0; i < n; ++i) substep(h);
}

TurbulenceField System::turbulence_at(double time) const {
    const Dynamics& d = settings_.dynamics;
    TurbulenceField field;
    field.seed = turbulence_seed(settings_.seed);
    field.amplitude = d.turbulence_amplitude;
    field.frequency = d.turbulence_frequency;
    field.octaves = d.turbulence_octaves;
    field.set_time(time, d.wind);
    return field;
}

void System::substep(float h) {
    const Dynamics& d = settings_.dynamics;
    const double t0 = time_, t1 = time_ + double(h);

    Substep s;
    Motion& m = s.motion;
    m.h = h;
    const double hd = h, k = d.drag, x = k * hd;
    if (x < 1e-3) {
        // Series of (1 - e^-x) / k and (h - phi1) / k: no cancellation for small k h (exact at k = 0).
        m.phi1 = float(hd * (1.0 - x / 2.0 + x * x / 6.0 - x * x * x / 24.0));
        m.phi2 = float(hd * hd * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0));
    } else {
        const double phi1 = -std::expm1(-x) / k;
        m.phi1 = float(phi1);
        m.phi2 = float((hd - phi1) / k);
    }
    m.decay = float(std::exp(-x));
    m.cooling = d.cooling_time > 0.0f ? float(std::exp(-hd / double(d.cooling_time))) : 1.0f;
    m.growth = float(double(d.radius_growth) * hd);
    m.fading = d.extinction_time > 0.0f ? float(std::exp(-hd / double(d.extinction_time))) : 1.0f;
    m.ambient = d.ambient_temperature;
    m.buoyancy = d.buoyancy;
    for (int a = 0; a < 3; ++a) {
        m.gravity[a] = d.gravity[a];
        m.up[a] = d.up[a];
        s.wind[a] = d.wind[a];
    }
    s.turbulent = d.turbulence_amplitude > 0.0f;
    if (s.turbulent) s.field = turbulence_at(t0);

    // 1. Motion, collisions, cooling, growth, ageing; each chunk lists its dead. A started thread
    // costs about as much as moving 10k particles without turbulence (or 500 with it), so
    // helpers start only when each gets enough particles; results never depend on it.
    const uint32_t per_thread = s.turbulent || !colliders_.empty() ? 4096u : 32768u;
    const uint32_t threads = std::max(1u, std::min(settings_.threads, (count_ + per_thread - 1) / per_thread));
    for_chunks(0, count_, threads, [&](uint32_t begin, uint32_t end) { integrate(s, begin, end); });
    // 2. Removal, in a fixed order.
    remove_dead();
    // 3. Emission of the particles born in [t0, t1), in emitter order.
    emissions_.clear();
    for (uint32_t e = 0; e < emitters_.size(); ++e) {
        Emission emission;
        if (emitters_[e].collect(e, t0, t1, &emission)) emissions_.push_back(emission);
    }
    for (const Emission& emission : emissions_) place(emission, capacity() - count_, t1);
    time_ = t1;
}

void System::integrate(const Substep& s, uint32_t begin, uint32_t end) {
    float* px = attributes_[kPositionX].data();
    float* py = attributes_[kPositionY].data();
    float* pz = attributes_[kPositionZ].data();
    float* vx = attributes_[kVelocityX].data();
    float* vy = attributes_[kVelocityY].data();
    float* vz = attributes_[kVelocityZ].data();
    float* radius = attributes_[kRadius].data();
    float* temperature = attributes_[kTemperature].data();
    float* extinction = attributes_[kExtinction].data();
    float* age = attributes_[kAge].data();
    const float* lifetime = attributes_[kLifetime].data();
    const bool colliding = !colliders_.empty();

    uint32_t* dead = dead_.data() + begin;
    uint32_t dead_count = 0;
    for (uint32_t block = begin; block < end; block += kBlock) {
        const uint32_t n = std::min(kBlock, end - block);
        // Air velocity at the start positions, and the start positions for the colliders.
        float ux[kBlock], uy[kBlock], uz[kBlock], x0[kBlock], y0[kBlock], z0[kBlock];
        for (uint32_t j = 0; j < n; ++j) {
            x0[j] = px[block + j];
            y0[j] = py[block + j];
            z0[j] = pz[block + j];
        }
        if (s.turbulent) {
            const float* start[3] = {x0, y0, z0};
            float* air[3] = {ux, uy, uz};
            s.field.evaluate_block(start, n, air);
            for (uint32_t j = 0; j < n; ++j) {
                ux[j] += s.wind[0];
                uy[j] += s.wind[1];
                uz[j] += s.wind[2];
            }
        } else {
            for (uint32_t j = 0; j < n; ++j) {
                ux[j] = s.wind[0];
                uy[j] = s.wind[1];
                uz[j] = s.wind[2];
            }
        }
        advance(s.motion, n, ux, uy, uz, x0, y0, z0, px + block, py + block, pz + block, vx + block, vy + block,
                vz + block, temperature + block, radius + block, extinction + block, age + block);
        if (colliding) {
            for (uint32_t j = 0; j < n; ++j) {
                const uint32_t i = block + j;
                const float start[3] = {x0[j], y0[j], z0[j]};
                float x1[3] = {px[i], py[i], pz[i]}, v[3] = {vx[i], vy[i], vz[i]};
                bool moved = false;
                for (const Collider& c : colliders_) moved |= collide(c, radius[i], start, x1, v);
                if (!moved) continue;
                px[i] = x1[0], py[i] = x1[1], pz[i] = x1[2];
                vx[i] = v[0], vy[i] = v[1], vz[i] = v[2];
            }
        }
        for (uint32_t j = 0; j < n; ++j)
            if (age[block + j] >= lifetime[block + j]) dead[dead_count++] = block + j;
    }
    dead_count_[begin / kChunkParticles] = dead_count;
}

void System::remove(uint32_t index) {
    const uint32_t last = --count_;
    if (index == last) return;
    for (auto& a : attributes_) a[index] = a[last];
    ids_[index] = ids_[last];
    emitter_of_[index] = emitter_of_[last];
}

void System::remove_dead() {
    const uint32_t chunks = (count_ + kChunkParticles - 1) / kChunkParticles;
    // From the highest index down: every slot above the one being removed then holds a live
    // particle, so the last particle moved into it is live.
    for (uint32_t c = chunks; c-- > 0;) {
        const uint32_t* dead = dead_.data() + size_t(c) * kChunkParticles;
        for (uint32_t k = dead_count_[c]; k-- > 0;) remove(dead[k]);
    }
}

void System::place(const Emission& emission, uint64_t available, double now) {
    const uint32_t keep = uint32_t(std::min<uint64_t>(emission.count, available));
    dropped_ += emission.count - keep;
    if (keep > 0) initialise(emission, keep, now);
}

void System::initialise(const Emission& emission, uint32_t keep, double now) {
    const Emitter& emitter = emitters_[emission.emitter];
    const uint32_t base = count_;
    const uint32_t first_id = next_id_;
    const float ambient = settings_.dynamics.ambient_temperature;
    for_chunks(base, keep, settings_.threads, [&](uint32_t begin, uint32_t end) {
        for (uint32_t i = begin; i < end; ++i) {
            const uint64_t j = i - base;
            Birth b;
            emitter.sample(particle_key(settings_.seed, emission.emitter, emission.first_serial + j), ambient, &b);
            const float age = float(now - emission.birth(j));
            attributes_[kPositionX][i] = b.position[0] + b.velocity[0] * age;
            attributes_[kPositionY][i] = b.position[1] + b.velocity[1] * age;
            attributes_[kPositionZ][i] = b.position[2] + b.velocity[2] * age;
            attributes_[kVelocityX][i] = b.velocity[0];
            attributes_[kVelocityY][i] = b.velocity[1];
            attributes_[kVelocityZ][i] = b.velocity[2];
            attributes_[kRadius][i] = b.radius;
            attributes_[kExtinction][i] = b.extinction;
            attributes_[kAlbedo][i] = b.albedo;
            attributes_[kTemperature][i] = b.temperature;
            attributes_[kAge][i] = age;
            attributes_[kLifetime][i] = b.lifetime;
            attributes_[kDetailU][i] = b.detail_u;
            attributes_[kDetailV][i] = b.detail_v;
            attributes_[kDetailPhase][i] = b.detail_phase;
            ids_[i] = first_id + uint32_t(j);
            emitter_of_[i] = emission.emitter;
        }
    });
    count_ += keep;
    next_id_ += keep;
}

void System::spawn(const HostValues& values, uint32_t count) {
    const uint32_t base = count_;
    for (uint32_t a = 0; a < kAttributeCount; ++a) {
        float* out = attributes_[a].data() + base;
        if (values.arrays[a])
            std::copy(values.arrays[a], values.arrays[a] + count, out);
        else
            std::fill(out, out + count, spawn_default(a, settings_.dynamics));
    }
    for (uint32_t j = 0; j < count; ++j) {
        ids_[base + j] = next_id_ + j;
        emitter_of_[base + j] = kHostEmitter;
    }
    count_ += count;
    next_id_ += count;
}

void System::write(uint32_t first, uint32_t count, const HostValues& values) {
    for (uint32_t a = 0; a < kAttributeCount; ++a)
        if (values.arrays[a]) std::copy(values.arrays[a], values.arrays[a] + count, attributes_[a].data() + first);
}

void System::kill(const uint32_t* indices, uint32_t count) {
    for (uint32_t k = 0; k < count; ++k) remove(indices[k]);
}

void System::reset() {
    count_ = 0;
    next_id_ = 0;
    dropped_ = 0;
    time_ = 0.0;
    for (Emitter& e : emitters_) e.reset();
}

void System::air_velocity(const float* points, uint32_t count, float* out) const {
    const Dynamics& d = settings_.dynamics;
    const bool turbulent = d.turbulence_amplitude > 0.0f;
    const TurbulenceField field = turbulence_at(time_);
    // In blocks, exactly as the integrator evaluates the field.
    for (uint32_t first = 0; first < count; first += kNoiseBlock) {
        const uint32_t n = std::min(kNoiseBlock, count - first);
        float x[3][kNoiseBlock], u[3][kNoiseBlock] = {};
        for (uint32_t j = 0; j < n; ++j)
            for (int a = 0; a < 3; ++a) x[a][j] = points[3 * size_t(first + j) + a];
        if (turbulent) {
            const float* at[3] = {x[0], x[1], x[2]};
            float* air[3] = {u[0], u[1], u[2]};
            field.evaluate_block(at, n, air);
        }
        for (uint32_t j = 0; j < n; ++j)
            for (int a = 0; a < 3; ++a) out[3 * size_t(first + j) + a] = u[a][j] + d.wind[a];
    }
}

void System::sort_by_depth(const float row[4], uint32_t* order) {
    const size_t histograms = size_t(radix_sort_threads(settings_.capacity, settings_.threads)) * kRadixBuckets;
    if (sort_keys_.size() < settings_.capacity) {
        // Allocate everything before keeping any, so a failure leaves the old (empty) scratch.
        core::Vector<uint32_t> keys(settings_.capacity, &allocator_), scratch(settings_.capacity, &allocator_),
            index(settings_.capacity, &allocator_), counts(histograms, &allocator_);
        sort_keys_.swap(keys);
        sort_keys_scratch_.swap(scratch);
        sort_index_scratch_.swap(index);
        sort_histograms_.swap(counts);
    }
    const float* x = attributes_[kPositionX].data();
    const float* y = attributes_[kPositionY].data();
    const float* z = attributes_[kPositionZ].data();
    for (uint32_t i = 0; i < count_; ++i)
        sort_keys_[i] = float_sort_key(((row[0] * x[i] + row[1] * y[i]) + row[2] * z[i]) + row[3]);
    radix_sort(sort_keys_.data(), sort_keys_scratch_.data(), sort_index_scratch_.data(), sort_histograms_.data(),
               count_, settings_.threads, order);
}

}  // namespace opal::particles::sim
