#include "particles/render/detail_volume.h"

#include "core/half.h"
#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace opal::particles::render {

namespace {

struct Lattice {
    uint32_t period[3];
    uint64_t seed;
    std::vector<double> gradients;  // 3 per lattice point, (i * py + j) * pz + k (fill_gradients)
};

// The unit gradient at lattice point (i, j, k), each already wrapped into its period: a
// splitmix64 stream keyed by the point and the octave's seed, drawn uniformly on the sphere.
void gradient(const Lattice& lattice, uint32_t i, uint32_t j, uint32_t k, double g[3]) {
    const uint64_t key = (uint64_t(i) * lattice.period[1] + j) * lattice.period[2] + k;
    core::Random random{lattice.seed ^ (key * 0x9E3779B97F4A7C15ull)};
    const double z = 2.0 * random.uniform() - 1.0;
    const double angle = 6.283185307179586 * random.uniform();
    const double ring = std::sqrt(std::max(0.0, 1.0 - z * z));
    g[0] = ring * std::cos(angle);
    g[1] = ring * std::sin(angle);
    g[2] = z;
}

// Every lattice point's gradient, once (at most 16 x 16 x 8 points an octave).
void fill_gradients(Lattice* lattice) {
    const uint32_t px = lattice->period[0], py = lattice->period[1], pz = lattice->period[2];
    lattice->gradients.resize(size_t(px) * py * pz * 3);
    for (uint32_t i = 0; i < px; ++i)
        for (uint32_t j = 0; j < py; ++j)
            for (uint32_t k = 0; k < pz; ++k)
                gradient(*lattice, i, j, k, &lattice->gradients[((size_t(i) * py + j) * pz + k) * 3]);
}

double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// Where a texel centre falls along one axis of a lattice: its cell (wrapped into the period),
// the fraction across it and the fade weight. The noise is separable in these, so each axis's
// samples are computed once per octave, not once per texel.
struct AxisSample {
    uint32_t cell[2];  // the cell's lower lattice point and its upper one, wrapped
    double frac, weight;
};

AxisSample axis_sample(uint32_t texel, uint32_t size, uint32_t period) {
    const double p = (texel + 0.5) / size * period;
    const double base = std::floor(p);
    AxisSample sample;
    sample.frac = p - base;
    sample.weight = fade(sample.frac);
    sample.cell[0] = uint32_t(((int64_t(base) % int64_t(period)) + int64_t(period)) % int64_t(period));
    sample.cell[1] = (sample.cell[0] + 1) % period;
    return sample;
}

// Gradient noise at the point the three axis samples describe, periodic with the lattice.
double noise(const Lattice& lattice, const AxisSample* const axes[3]) {
    double sum = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        const int c[3] = {corner & 1, (corner >> 1) & 1, (corner >> 2) & 1};
        const uint32_t i = axes[0]->cell[c[0]], j = axes[1]->cell[c[1]], k = axes[2]->cell[c[2]];
        const double* g = &lattice.gradients[((size_t(i) * lattice.period[1] + j) * lattice.period[2] + k) * 3];
        double dot = 0.0, w = 1.0;
        for (int a = 0; a < 3; ++a) {
            dot += g[a] * (axes[a]->frac - c[a]);
            w *= c[a] ? axes[a]->weight : 1.0 - axes[a]->weight;
        }
        sum += w * dot;
    }
    return sum;
}

uint64_t seed_key(uint64_t seed, uint64_t octave) {
    core::Random random{seed * 0xD1B54A32D192ED03ull + octave};
    return random.next();
}

}  // namespace

void periodic_noise(uint32_t width, uint32_t height, uint32_t depth, uint64_t seed, float* out) {
    const uint32_t size[3] = {width, height, depth};
    // Octave o has 4 * 2^o lattice cells across the width and the height and 2 * 2^o along
    // the depth, at most one per texel: the lattice wraps with the grid, so the volume tiles.
    const double amplitude[3] = {1.0, 0.5, 0.25};
    Lattice lattices[3];
    for (uint32_t o = 0; o < 3; ++o) {
        for (int a = 0; a < 3; ++a) lattices[o].period[a] = std::max(1u, std::min(size[a], (a == 2 ? 2u : 4u) << o));
        lattices[o].seed = seed_key(seed, o);
        fill_gradients(&lattices[o]);
    }
    std::vector<AxisSample> samples[3][3];  // [octave][axis][texel index along the axis]
    for (int o = 0; o < 3; ++o)
        for (int a = 0; a < 3; ++a)
            for (uint32_t t = 0; t < size[a]; ++t) samples[o][a].push_back(axis_sample(t, size[a], lattices[o].period[a]));
    const size_t count = size_t(width) * height * depth;
    double mean = 0.0;
    size_t index = 0;
    for (uint32_t z = 0; z < depth; ++z)
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x, ++index) {
                double value = 0.0;
                for (int o = 0; o < 3; ++o) {
                    const AxisSample* const axes[3] = {&samples[o][0][x], &samples[o][1][y], &samples[o][2][z]};
                    value += amplitude[o] * noise(lattices[o], axes);
                }
                out[index] = float(value);
                mean += value;
            }
    mean /= double(count);
    double largest = 0.0;
    for (size_t i = 0; i < count; ++i) largest = std::max(largest, std::fabs(out[i] - mean));
    for (size_t i = 0; i < count; ++i) out[i] = largest > 0.0 ? float((out[i] - mean) / largest) : 0.0f;
}

void detail_volume_texels(uint32_t width, uint32_t height, uint32_t depth, uint64_t seed, const float* host,
                          uint32_t channels, uint32_t frames_x, float* scratch, uint16_t* out) {
    const size_t count = size_t(width) * height * depth;
    const uint16_t one = core::float_to_half(1.0f);
    if (!host) {
        periodic_noise(width, height, depth, seed, scratch);
        for (size_t i = 0; i < count; ++i) out[4 * i] = core::float_to_half(1.0f + 0.75f * scratch[i]);
    } else {
        size_t index = 0;
        for (uint32_t z = 0; z < depth; ++z)
            for (uint32_t y = 0; y < height; ++y)
                for (uint32_t x = 0; x < width; ++x, ++index) {
                    size_t source = index;  // slice order
                    if (frames_x > 0) {
                        const size_t row_texels = size_t(frames_x) * width;
                        const size_t column = z % frames_x, row = z / frames_x;
                        source = (row * height + y) * row_texels + column * width + x;
                    }
                    const float* texel = host + source * channels;
                    out[4 * index] = core::float_to_half(texel[0]);
                    if (channels == 3) {
                        out[4 * index + 1] = core::float_to_half(texel[1]);
                        out[4 * index + 2] = core::float_to_half(texel[2]);
                    }
                }
    }
    if (!host || channels == 1)
        for (uint32_t channel = 1; channel <= 2; ++channel) {
            periodic_noise(width, height, depth, seed + channel, scratch);
            for (size_t i = 0; i < count; ++i) out[4 * i + channel] = core::float_to_half(scratch[i]);
        }
    for (size_t i = 0; i < count; ++i) out[4 * i + 3] = one;
}

}  // namespace opal::particles::render
